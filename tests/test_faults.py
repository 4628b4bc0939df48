"""Fault injection: real ``manip`` processes on full disks, read-only directories, closed or
abandoned standard output, and killed sweeps.

Every fault is made inside the test's own temporary directory: a "full disk" is a small tmpfs
mounted in a private mount namespace (``unshare --mount``), or a character device made with
``mknod`` with the numbers of ``/dev/full``; a read-only directory is a read-only tmpfs, mounted
the same way (as root, permission bits do not stop writes). Nothing of the machine's ``/dev`` is
used, nothing is mounted outside a private namespace, and every process started is killed in a
``finally`` (by its id). What the machine cannot do (not root, no ``unshare``, no ``/proc``) is
skipped with the reason.
"""

from __future__ import annotations

import functools
import os
import shlex
import shutil
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from manipcli.output import TEMP_PREFIX

from conftest import ROOT

FIVEBAR = "specs/fivebar_a.yaml"  # relative to ROOT, the working directory of every run
LONG_SWEEP = ["--vary", "j1=0.3:0.9:300", "--vary", "j5=2.1:2.7:300"]  # seconds: still running when a signal comes once the workers run
SHORT_SWEEP = ["--vary", "j1=0.5:0.6:3"]
NO_SPACE = "cannot write the output: No space left on device"
IS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0
HAS_PROC = Path("/proc/self/stat").exists()
TIMEOUT = 60  # seconds, for any one run
LISTING = "--- left in the directory ---"

needs_root = pytest.mark.skipif(not IS_ROOT, reason="making device nodes and mounting need root")
needs_proc = pytest.mark.skipif(not HAS_PROC, reason="finding the workers of a sweep reads /proc")


def _env() -> dict[str, str]:
    """The environment of a run: buffered output (as for a user), no colour, no debug."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONUNBUFFERED", "MANIP_DEBUG", "FORCE_COLOR")}
    env.update(NO_COLOR="1", COLUMNS="120", TERM="dumb")
    return env


def _default_signals() -> None:
    """In the child: the signals a terminal sends, as a shell started in the foreground gives
    them (a shell's background job, where these tests may run, starts with SIGINT ignored)."""
    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, signal.SIG_DFL)


def manip(*args: str) -> list[str]:
    return [sys.executable, "-m", "manipcli", *args]


def run(args: list[str], **kwargs) -> subprocess.CompletedProcess[str]:
    if "stdout" in kwargs or "stderr" in kwargs:
        kwargs.setdefault("stdout", subprocess.PIPE)
        kwargs.setdefault("stderr", subprocess.PIPE)
    else:
        kwargs.setdefault("capture_output", True)
    return subprocess.run(args, cwd=ROOT, env=_env(), text=True, timeout=TIMEOUT, check=False, **kwargs)


def temp_files(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if p.name.startswith(TEMP_PREFIX))


def assert_user_error(out: subprocess.CompletedProcess[str], message: str) -> None:
    """Exit 1 with the one line ``message`` on standard error: no traceback, no "bug"."""
    assert out.returncode == 1, (out.returncode, out.stderr)
    assert out.stderr == message + "\n", out.stderr


# --- a private mount namespace ------------------------------------------------------------------


@functools.lru_cache(maxsize=1)
def _namespace_problem() -> str | None:
    """Why a private mount namespace cannot be had here, or None."""
    if not IS_ROOT:
        return "mounting a tmpfs needs root"
    if shutil.which("unshare") is None:
        return "no unshare(1)"
    probe = subprocess.run(
        ["unshare", "--mount", "--propagation", "private", "true"], capture_output=True, timeout=TIMEOUT, check=False
    )
    if probe.returncode != 0:
        return f"unshare --mount fails here: {probe.stderr.decode(errors='replace').strip()}"
    return None


def in_namespace(mount: Path, options: str, command: list[str]) -> tuple[subprocess.CompletedProcess[str], list[str]]:
    """Run ``command`` with a tmpfs mounted on ``mount`` (options ``options``) in a private mount
    namespace; returns the run and the names found in ``mount`` afterwards (the tmpfs goes with
    the namespace)."""
    problem = _namespace_problem()
    if problem is not None:
        pytest.skip(problem)
    mount.mkdir(exist_ok=True)
    m = shlex.quote(str(mount))
    script = (
        f"mount -t tmpfs -o {shlex.quote(options)} manip-test {m} || exit 99\n"
        f"{shlex.join(command)}\n"
        "rc=$?\n"
        f"echo; echo {LISTING}; ls -A {m}\n"
        "exit $rc\n"
    )
    out = run(["unshare", "--mount", "--propagation", "private", "sh", "-c", script])
    assert out.returncode != 99, f"mounting the tmpfs failed: {out.stderr}"
    stdout, _, listing = out.stdout.rpartition(f"\n{LISTING}\n")
    out.stdout = stdout.removesuffix("\n")
    return out, listing.split()


# --- a private /dev/full -------------------------------------------------------------------------


@pytest.fixture
def full_device(tmp_path: Path) -> Path:
    """A character device like ``/dev/full`` (every write: no space left), in ``tmp_path``."""
    if not IS_ROOT:
        pytest.skip("making a device node needs root")
    path = tmp_path / "full"
    os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(1, 7))
    try:
        fd = os.open(path, os.O_WRONLY)
    except OSError as exc:  # a file system mounted nodev
        pytest.skip(f"device nodes do not work in {tmp_path}: {exc.strerror}")
    try:
        with pytest.raises(OSError):
            os.write(fd, b"x")
    finally:
        os.close(fd)
    return path


# --- full disk -----------------------------------------------------------------------------------


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_sweep_onto_a_full_disk(tmp_path, jobs):
    disk = tmp_path / "disk"
    target = disk / "out.csv"
    out, left = in_namespace(disk, "size=64k", manip("sweep", FIVEBAR, "-j", jobs, *LONG_SWEEP[:2], "-o", str(target)))
    assert_user_error(out, f"{target}: error: {NO_SPACE}")
    assert left == []  # neither the output nor its temporary file


def test_plot_onto_a_full_disk(tmp_path):
    disk = tmp_path / "disk"
    target = disk / "picture.png"
    out, left = in_namespace(disk, "size=16k", manip("plot", FIVEBAR, "-o", str(target)))
    assert_user_error(out, f"{target}: error: {NO_SPACE}")
    assert left == []


@pytest.mark.parametrize("command", ["analyze", "matrices"])
def test_standard_output_on_a_full_device(full_device, command):
    with open(full_device, "wb") as stdout:
        out = run(manip(command, FIVEBAR), stdout=stdout)
    assert_user_error(out, f"<stdout>: error: {NO_SPACE}")


@pytest.mark.parametrize("command", ["sweep", "plot"])
def test_output_option_on_a_full_device(full_device, command):
    if command == "plot":
        target = full_device.with_name("full.png")  # plot takes the format from the name
        full_device.rename(target)
        args = ["plot", FIVEBAR, "-o", str(target)]
    else:
        target = full_device
        args = ["sweep", FIVEBAR, *SHORT_SWEEP, "-o", str(target)]
    out = run(manip(*args))
    assert_user_error(out, f"{target}: error: {NO_SPACE}")
    assert stat.S_ISCHR(target.stat().st_mode)  # written as it is, never replaced
    assert temp_files(target.parent) == []


# --- read-only directory, a directory, a symbolic link loop --------------------------------------


@pytest.mark.parametrize(
    ("command", "name"), [("analyze", "out.txt"), ("plot", "out.png"), ("sweep", "out.csv")]
)
def test_a_read_only_directory(tmp_path, command, name):
    disk = tmp_path / "ro"
    target = disk / name
    extra = SHORT_SWEEP if command == "sweep" else []
    out, left = in_namespace(disk, "ro,size=64k", manip(command, FIVEBAR, *extra, "-o", str(target)))
    assert_user_error(out, f"{target}: error: cannot write the output: Read-only file system")
    assert left == []


def test_output_naming_a_directory(tmp_path):
    out = run(manip("analyze", FIVEBAR, "-o", str(tmp_path)))
    assert_user_error(out, f"{tmp_path}: error: cannot write the output: it is a directory")
    assert list(tmp_path.iterdir()) == []


def test_output_through_a_symbolic_link_loop(tmp_path):
    loop = tmp_path / "loop"
    loop.symlink_to(loop)
    out = run(manip("sweep", FIVEBAR, *SHORT_SWEEP, "-o", str(loop)))
    assert_user_error(out, f"{loop}: error: cannot write the output: Too many levels of symbolic links")
    assert temp_files(tmp_path) == []


# --- standard output closed, or its reader gone --------------------------------------------------


@pytest.mark.parametrize("command", ["analyze", "matrices"])
def test_closed_standard_output(command):
    out = run(["sh", "-c", f"exec {shlex.join(manip(command, FIVEBAR))} >&-"])
    assert_user_error(out, "<stdout>: error: cannot write the output: standard output is closed")


def test_closed_standard_output_does_not_stop_writing_a_file(tmp_path):
    target = tmp_path / "out.json"
    out = run(["sh", "-c", f"exec {shlex.join(manip('analyze', FIVEBAR, '-f', 'json', '-o', str(target)))} >&-"])
    assert out.returncode == 0, out.stderr
    assert target.read_text().startswith("{")


@pytest.mark.parametrize("args", [["analyze", FIVEBAR], ["sweep", FIVEBAR, "-j", "2", *SHORT_SWEEP]])
def test_reader_of_standard_output_gone(args):
    """``manip ... | head -c 10``, made certain: the pipe's reading end is closed before the start."""
    r, w = os.pipe()
    os.close(r)
    try:
        out = run(manip(*args), stdout=w)
    finally:
        os.close(w)
    assert out.returncode == 1
    assert out.stderr == ""


# --- killed sweeps --------------------------------------------------------------------------------


def _stat(pid: int) -> tuple[str, int, int] | None:
    """State, parent and start time of a process (None when there is none)."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text.rsplit(")", 1)[1].split()
    return fields[0], int(fields[1]), int(fields[19])


def _pids() -> list[int]:
    return [int(name) for name in os.listdir("/proc") if name.isdigit()]


def children(pid: int) -> dict[int, int]:
    """The children of ``pid``: process id -> start time."""
    found = {}
    for p in _pids():
        st = _stat(p)
        if st is not None and st[1] == pid:
            found[p] = st[2]
    return found


def running(pid: int, start: int) -> bool:
    st = _stat(pid)
    return st is not None and st[0] not in ("Z", "X") and st[2] == start


def mentioning(text: str) -> list[int]:
    """Live processes (not this one) whose command line contains ``text``."""
    found = []
    for p in _pids():
        if p == os.getpid():
            continue
        try:
            cmdline = Path(f"/proc/{p}/cmdline").read_bytes()
        except OSError:
            continue
        st = _stat(p)
        if text.encode() in cmdline and st is not None and st[0] not in ("Z", "X"):
            found.append(p)
    return found


def wait_until(check, timeout: float, what: str, proc: subprocess.Popen | None = None) -> None:
    deadline = time.monotonic() + timeout
    while not check():
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"manip ended ({proc.returncode}) before {what}")
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.02)


def kill_all(proc: subprocess.Popen, workers: dict[int, int]) -> None:
    """The clean-up of a test: SIGKILL to what it started and is still running, by id."""
    if proc.poll() is None:
        proc.kill()
    for pid, start in workers.items():
        if running(pid, start):
            os.kill(pid, signal.SIGKILL)
    proc.wait(10)
    if proc.stderr is not None:
        proc.stderr.close()


def start_sweep(directory: Path, jobs: str, command: list[str] | None = None) -> tuple[subprocess.Popen, dict[int, int]]:
    """A long sweep into ``directory/out.csv``, running: its temporary file made, and with
    ``jobs`` > 1 all its workers started (recorded: pid -> start time)."""
    args = command or manip()
    proc = subprocess.Popen(
        [*args, "sweep", FIVEBAR, "-j", jobs, *LONG_SWEEP, "-o", str(directory / "out.csv")],
        cwd=ROOT, env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        preexec_fn=_default_signals,
    )
    workers: dict[int, int] = {}
    try:
        wait_until(lambda: temp_files(directory), 30, "the temporary file", proc)

        def all_started() -> bool:
            workers.update(children(proc.pid))
            return len(workers) >= int(jobs)

        if int(jobs) > 1:
            wait_until(all_started, 30, "the workers", proc)
    except BaseException:
        kill_all(proc, workers)
        raise
    return proc, workers


STOPS = [(signal.SIGTERM, "1"), (signal.SIGTERM, "2"), (signal.SIGHUP, "1"), (signal.SIGHUP, "2"), (signal.SIGINT, "2")]


@needs_proc
@pytest.mark.parametrize(("signum", "jobs"), STOPS, ids=[f"{s.name}-j{j}" for s, j in STOPS])
def test_a_stopped_sweep_cleans_up(tmp_path, signum, jobs):
    target = tmp_path / "out.csv"
    target.write_text("old\n")
    proc, workers = start_sweep(tmp_path, jobs)
    try:
        proc.send_signal(signum)
        rc = proc.wait(20)
        stderr = proc.stderr.read() if proc.stderr else ""
        assert rc == 128 + signum, stderr
        if signum == signal.SIGINT:
            assert stderr == ""
        else:
            assert stderr == f"manip: stopped by {signum.name}\n"
        assert target.read_text() == "old\n"  # untouched, not half-written
        assert temp_files(tmp_path) == []
        wait_until(lambda: not any(running(p, s) for p, s in workers.items()), 5, "the workers' end")
        assert mentioning(str(tmp_path)) == []
    finally:
        kill_all(proc, workers)


@needs_proc
@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_killed_sweep_leaves_no_worker_and_its_leftover_goes_next_time(tmp_path, jobs):
    proc, workers = start_sweep(tmp_path, jobs)
    try:
        proc.send_signal(signal.SIGKILL)
        assert proc.wait(20) == -signal.SIGKILL
        wait_until(lambda: not any(running(p, s) for p, s in workers.items()), 5, "the workers' end")
        wait_until(lambda: not mentioning(str(tmp_path)), 5, "no process of the sweep")
    finally:
        kill_all(proc, workers)
    leftover = temp_files(tmp_path)
    assert leftover and all(name.startswith(f"{TEMP_PREFIX}{proc.pid}-") for name in leftover)
    out = run(manip("sweep", FIVEBAR, *SHORT_SWEEP, "-o", str(tmp_path / "out.csv")))
    assert out.returncode == 0, out.stderr
    assert temp_files(tmp_path) == []
    assert (tmp_path / "out.csv").read_text().startswith("point,")


@needs_proc
def test_workers_notice_a_killed_parent_without_the_kernel_s_help(tmp_path):
    """The watch of the parent alone (PR_SET_PDEATHSIG switched off) ends the workers too."""
    code = (
        "import sys, manipcli.sweep.workers as s; s._die_with_parent = lambda: None; "
        "from manipcli.cli import main; main(sys.argv[1:])"
    )
    proc, workers = start_sweep(tmp_path, "2", [sys.executable, "-c", code])
    try:
        proc.send_signal(signal.SIGKILL)
        proc.wait(20)
        wait_until(lambda: not any(running(p, s) for p, s in workers.items()), 5, "the workers' end")
    finally:
        kill_all(proc, workers)


def test_only_leftovers_of_dead_writers_are_removed(tmp_path):
    dead = subprocess.Popen(["true"])
    dead.wait(10)
    sleeper = subprocess.Popen(["sleep", "60"])
    try:
        gone = f"{TEMP_PREFIX}{dead.pid}-abcd_123"
        keep = [
            f"{TEMP_PREFIX}{sleeper.pid}-abcd_123",  # a live process's
            f"{TEMP_PREFIX}{os.getpid()}-abcd_123",  # this one's
            f"{TEMP_PREFIX}{dead.pid}-abc.d",  # not the pattern exactly
            f"{TEMP_PREFIX}{dead.pid}",
            f"{TEMP_PREFIX}x{dead.pid}-abcd",
            f"{TEMP_PREFIX}{dead.pid}-",
            f"x{TEMP_PREFIX}{dead.pid}-abcd",
        ]
        for name in [gone, *keep]:
            (tmp_path / name).write_text("x")
        (tmp_path / f"{TEMP_PREFIX}{dead.pid}-adir").mkdir()  # not a regular file
        (tmp_path / f"{TEMP_PREFIX}{dead.pid}-alink").symlink_to(tmp_path / keep[0])
        out = run(manip("analyze", FIVEBAR, "-o", str(tmp_path / "out.txt")))
        assert out.returncode == 0, out.stderr
        names = {p.name for p in tmp_path.iterdir()}
        assert gone not in names
        assert names == {*keep, f"{TEMP_PREFIX}{dead.pid}-adir", f"{TEMP_PREFIX}{dead.pid}-alink", "out.txt"}
    finally:
        sleeper.kill()
        sleeper.wait(10)


@needs_proc
def test_a_killed_worker_ends_the_sweep_with_an_error_and_nothing_written(tmp_path):
    """A worker killed from outside (the OOM killer, ``kill -9``): the sweep says so, exits 1,
    leaves the target as it was and no temporary file, and its other worker ends too."""
    target = tmp_path / "out.csv"
    target.write_text("old\n")
    proc, workers = start_sweep(tmp_path, "2")
    try:
        victim = min(workers)
        os.kill(victim, signal.SIGKILL)
        rc = proc.wait(30)
        stderr = proc.stderr.read() if proc.stderr else ""
        assert rc == 1, stderr
        assert "error: a worker process of the sweep ended abruptly" in stderr
        assert "Traceback" not in stderr
        assert target.read_text() == "old\n"
        assert temp_files(tmp_path) == []
        wait_until(lambda: not any(running(p, s) for p, s in workers.items()), 5, "the workers' end")
    finally:
        kill_all(proc, workers)
