"""Hostile and huge input: the processes a sweep starts, signals at its start-up, what a xacro
file may read, the sizes of URDF files, ``-o`` onto an input, and the smaller traps of issue 23.

Every run of ``manip`` that may start processes is bounded by the test itself: a new session
(its whole process group killed with ``SIGKILL`` on any failure), ``RLIMIT_NPROC`` where it
applies (not to root), a watch that kills the group as soon as it has more children than the
test allows, and a timeout.
"""

from __future__ import annotations

import contextlib
import os
import resource
import signal
import subprocess
import tempfile
import time
from pathlib import Path

import pytest
from test_faults import _env, _pids, _stat, manip, temp_files

from conftest import ROOT

FIVEBAR = "specs/fivebar_a.yaml"
LONG_SWEEP = ["--vary", "j1=0.3:0.9:300", "--vary", "j5=2.1:2.7:300"]  # 90,000 points: seconds
HAS_PROC = Path("/proc/self/stat").exists()
needs_proc = pytest.mark.skipif(not HAS_PROC, reason="counting the processes of a run reads /proc")
TIMEOUT = 60.0


# --- bounded runs -------------------------------------------------------------------------------


def _bounded_child() -> None:
    """In the child: the signals as a foreground shell gives them, and at most a few dozen
    more processes for this user (not binding for root: the watch of :class:`Bounded` is)."""
    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, signal.SIG_DFL)
    with contextlib.suppress(ValueError, OSError):
        soft, hard = resource.getrlimit(resource.RLIMIT_NPROC)
        mine = sum(1 for p in _pids() if _uid(p) == os.getuid())
        limit = mine + 80
        if hard != resource.RLIM_INFINITY:
            limit = min(limit, hard)
        resource.setrlimit(resource.RLIMIT_NPROC, (limit, hard))


def _uid(pid: int) -> int | None:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("Uid:"):
                return int(line.split()[1])
    except OSError:
        return None
    return None


def _session(pid: int) -> int | None:
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text.rsplit(")", 1)[1].split()
    return int(fields[4]) if fields[0] not in ("Z", "X") else None


def in_session(sid: int) -> list[int]:
    """Live processes of the session ``sid`` (a run started with ``start_new_session``)."""
    return [p for p in _pids() if _session(p) == sid]


class Bounded:
    """``manip ARGS`` in a new session, watched: ``max_children`` more children than allowed,
    or more than ``timeout`` seconds, and the whole group is killed (the test then fails)."""

    def __init__(self, args: list[str], max_children: int, timeout: float = TIMEOUT):
        # files, not pipes: nobody reads a pipe while the run is watched
        self.out, self.err = tempfile.TemporaryFile("w+"), tempfile.TemporaryFile("w+")  # noqa: SIM115 (closed in __exit__)
        self.proc = subprocess.Popen(
            manip(*args), cwd=ROOT, env=_env(), stdout=self.out, stderr=self.err,
            text=True, preexec_fn=_bounded_child, start_new_session=True,
        )
        self.max_children = max_children
        self.deadline = time.monotonic() + timeout
        self.seen: set[int] = set()

    def children(self) -> set[int]:
        now = {p for p in _pids() if (st := _stat(p)) is not None and st[1] == self.proc.pid and st[0] not in ("Z", "X")}
        self.seen |= now
        return now

    def watch(self, until=lambda: False) -> bool:
        """Poll until the run ends or ``until()`` holds (True then); kill the group past a bound."""
        while self.proc.poll() is None:
            self.children()
            if len(self.seen) > self.max_children:
                self.kill()
                raise AssertionError(f"{len(self.seen)} child processes: more than {self.max_children}")
            if time.monotonic() > self.deadline:
                self.kill()
                raise AssertionError("the run did not end in time")
            if until():
                return True
            time.sleep(0.002)
        return False

    def finish(self) -> tuple[int, str, str]:
        self.watch()
        self.proc.wait(10)
        return self.proc.returncode, self.read(self.out), self.read(self.err)

    @staticmethod
    def read(f) -> str:
        f.seek(0)
        return f.read()

    def stderr(self) -> str:
        return self.read(self.err)

    def kill(self) -> None:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(self.proc.pid, signal.SIGKILL)
        with contextlib.suppress(subprocess.TimeoutExpired):
            self.proc.wait(10)

    def __enter__(self) -> Bounded:
        return self

    def __exit__(self, *exc: object) -> None:
        if self.proc.poll() is None or in_session(self.proc.pid):
            self.kill()
        self.out.close()
        self.err.close()


def handles(pid: int, signum: int) -> bool:
    """Whether the process ``pid`` has a handler of ``signum`` (``SigCgt`` of /proc/PID/status)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("SigCgt:"):
                return bool(int(line.split()[1], 16) >> (signum - 1) & 1)
    except OSError:
        return False
    return False


def wait_for(check, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if check():
            return True
        time.sleep(0.01)
    return check()


def _cpus() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


# --- 1. --jobs ----------------------------------------------------------------------------------


@needs_proc
@pytest.mark.parametrize("jobs", ["99999999", "257"])
def test_jobs_beyond_the_bound_is_a_usage_error_before_anything_starts(jobs):
    with Bounded(["sweep", FIVEBAR, "--vary", "j1=0:1:2", "--vary", "j5=2:2.5:2", "--jobs", jobs], max_children=4) as run:
        rc, out, err = run.finish()
    assert rc == 2, err
    assert err.startswith(f"manip sweep: error: --jobs {jobs}: at most 256 ")
    assert out == "" and run.seen == set()


class _Pool:
    """A stand-in for ProcessPoolExecutor that records how many workers were asked for and runs
    each task at once."""

    made: list[int] = []

    def __init__(self, max_workers: int, **kwargs: object):
        self._max_workers = max_workers
        _Pool.made.append(max_workers)

    def submit(self, fn, *args, **kwargs):
        from concurrent.futures import Future

        fut: Future = Future()
        fut.set_result(fn(*args, **kwargs))
        return fut

    def shutdown(self, wait: bool = True, cancel_futures: bool = False) -> None:
        pass


@pytest.mark.parametrize(
    ("vary", "jobs", "cpus", "made"),
    [
        (["j1=0:1:2", "j5=2:2.5:2"], "64", 8, []),  # 4 points, one chunk: no worker at all
        (["j1=0.3:0.9:100", "j5=2.1:2.7:50"], "64", 8, [3]),  # 5,000 points: three chunks of 2,048
        (["j1=0.3:0.9:100", "j5=2.1:2.7:50"], "2", 8, [2]),
        (["j1=0.3:0.9:100", "j5=2.1:2.7:50"], "64", 1, []),  # one CPU to run on
    ],
)
def test_no_more_workers_than_the_chunks_and_the_cpus(monkeypatch, capsys, vary, jobs, cpus, made):
    import concurrent.futures

    import manipcli.sweep.workers
    from manipcli.cli import main

    monkeypatch.setattr(concurrent.futures, "ProcessPoolExecutor", _Pool)
    monkeypatch.setattr(manipcli.sweep.workers, "usable_cpus", lambda: cpus, raising=False)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: set(range(cpus)), raising=False)
    _Pool.made = []
    args = ["sweep", str(ROOT / FIVEBAR), *(a for v in vary for a in ("--vary", v)), "--jobs", jobs]
    with pytest.raises(SystemExit) as stop:
        main(args)
    assert stop.value.code in (0, None), capsys.readouterr().err
    assert _Pool.made == made


def test_usable_cpus_is_the_affinity_mask(monkeypatch):
    import manipcli.sweep as sw

    monkeypatch.delattr(os, "process_cpu_count", raising=False)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 3, 5})
    assert sw.usable_cpus() == 3


@needs_proc
def test_a_small_sweep_with_many_jobs_starts_no_process():
    with Bounded(["sweep", FIVEBAR, "--vary", "j1=0:1:2", "--vary", "j5=2:2.5:2", "--jobs", "64"], max_children=8) as run:
        rc, out, err = run.finish()
    assert rc == 0, err
    assert len(out.splitlines()) == 5
    assert run.seen == set()  # 4 points are one chunk: the work is done in the process itself


@needs_proc
def test_a_large_sweep_starts_at_most_a_worker_per_cpu():
    with Bounded(["sweep", FIVEBAR, "--vary", "j1=0.3:0.9:100", "--vary", "j5=2.1:2.7:50", "--jobs", "64"], max_children=64) as run:
        rc, out, err = run.finish()
    assert rc == 0, err
    assert len(out.splitlines()) == 5001
    expected = min(_cpus(), 3)
    assert 0 < len(run.seen) <= expected if expected > 1 else run.seen == set()


def _first_child(run: Bounded) -> bool:
    return bool(run.seen)


def _two_children(run: Bounded) -> bool:
    return len(run.seen) >= 2


def _handler_set(run: Bounded) -> bool:
    return handles(run.proc.pid, signal.SIGTERM)


MOMENTS = {
    "handler-installed": _handler_set,
    "first-worker-seen": _first_child,
    "second-worker-seen": _two_children,
}


@needs_proc
@pytest.mark.parametrize("jobs", ["2", "64"])
@pytest.mark.parametrize("moment", list(MOMENTS))
def test_sigterm_at_start_up_stops_the_sweep(tmp_path, moment, jobs):
    """SIGTERM when the handler is set, when the first worker appears, when the second does:
    exit 143, the message, no output file, no temporary file, no process left."""
    if moment == "second-worker-seen" and _cpus() < 2:
        pytest.skip("one CPU: a sweep starts no worker")
    target = tmp_path / "out.csv"
    cond = MOMENTS[moment]
    with Bounded(["sweep", FIVEBAR, *LONG_SWEEP, "--jobs", jobs, "-o", str(target)], max_children=66) as run:
        reached = run.watch(until=lambda: cond(run))
        assert reached, f"the run ended ({run.proc.returncode}) before {moment}: {run.stderr()}"
        run.proc.send_signal(signal.SIGTERM)
        rc, out, err = run.finish()
        assert rc == 128 + signal.SIGTERM, err
        assert err == "manip: stopped by SIGTERM\n"
        assert not target.exists() and temp_files(tmp_path) == []
        assert wait_for(lambda: not in_session(run.proc.pid), 5), in_session(run.proc.pid)


@needs_proc
def test_sigterm_a_moment_after_the_workers_start(tmp_path):
    """The same a few milliseconds later, at several moments: each run stops with 143."""
    target = tmp_path / "out.csv"
    for delay in (0.0, 0.005, 0.02, 0.1):
        with Bounded(["sweep", FIVEBAR, *LONG_SWEEP, "--jobs", "2", "-o", str(target)], max_children=4) as run:
            start = None

            def later(run: Bounded = run, delay: float = delay) -> bool:
                nonlocal start
                if start is None and (run.seen or handles(run.proc.pid, signal.SIGTERM) and delay == 0.0):
                    start = time.monotonic()
                return start is not None and time.monotonic() - start >= delay

            assert run.watch(until=later), "the run ended first"
            run.proc.send_signal(signal.SIGTERM)
            rc, out, err = run.finish()
            assert rc == 128 + signal.SIGTERM, (delay, err)
            assert not target.exists() and temp_files(tmp_path) == []
            assert wait_for(lambda: not in_session(run.proc.pid), 5), (delay, in_session(run.proc.pid))


# --- 2. what a xacro file may read --------------------------------------------------------------

SECRET = "SECRET-TOKEN-123"
API_KEY = "KEY-VALUE-987"
XACRO_NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'
ARM_BODY = """\
  <link name="base"/>
  <link name="l1"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <axis xyz="0 0 1"/>
    <origin xyz="0 0 0.5"/>
  </joint>
"""


def xacro_file(directory: Path, inner: str, name: str = "arm.urdf.xacro") -> Path:
    path = directory / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(f'<?xml version="1.0"?>\n<robot name="arm" {XACRO_NS}>\n{inner}{ARM_BODY}</robot>\n', encoding="utf-8")
    return path


@pytest.fixture
def tree(tmp_path):
    """``tmp_path/robot`` holds the xacro files; ``tmp_path/secret.xml`` is outside its tree; a
    package ``mypkg`` is in ``tmp_path/ws/src``."""
    pytest.importorskip("xacro")
    pytest.importorskip("yourdfpy")
    (tmp_path / "secret.xml").write_text(f'<robot {XACRO_NS}><link name="{SECRET}"/></robot>\n', encoding="utf-8")
    (tmp_path / "secret.yaml").write_text(f"name: {SECRET}\n", encoding="utf-8")
    pkg = tmp_path / "ws" / "src" / "mypkg"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "package.xml").write_text("<package format='3'><name>mypkg</name></package>\n", encoding="utf-8")
    (pkg / "urdf" / "part.xacro").write_text(f'<robot {XACRO_NS}><link name="from_pkg"/></robot>\n', encoding="utf-8")
    (tmp_path / "robot").mkdir()
    return tmp_path


def urdf_message(path: Path, tip: str = "nope", **kwargs) -> str:
    from manipcli.urdf import UrdfError, read_chain

    with pytest.raises(UrdfError) as info:
        read_chain(path, "base", tip, **kwargs)
    return str(info.value)


def links(path: Path, **kwargs) -> set[str]:
    """The links of the expansion, as the message of a missing tip link lists them."""
    text = urdf_message(path, **kwargs)
    assert "link 'nope' is not in the file (links: " in text, text
    return set(text.split("(links: ", 1)[1].rstrip(")").split(", "))


@pytest.mark.parametrize(
    "include",
    [
        "{root}/secret.xml",  # absolute
        "../secret.xml",  # relative, out of the tree
        "link.xml",  # a link in the tree to a file outside it
        "sub/../../secret.xml",
        "../*.xml",  # a pattern
    ],
)
def test_an_include_outside_the_file_s_tree_is_refused(tree, include):
    (tree / "robot" / "link.xml").symlink_to(tree / "secret.xml")
    path = xacro_file(tree / "robot", f'  <xacro:include filename="{include.format(root=tree)}"/>\n')
    text = urdf_message(path)
    assert SECRET not in text
    assert "is outside the file's directory and the package paths" in text
    assert "`package_path: [DIR]` under the limb's `urdf:` (manip import-urdf: --package-path DIR)" in text


def test_an_include_inside_the_tree_is_read(tree):
    (tree / "robot" / "parts").mkdir()
    (tree / "robot" / "parts" / "p.xacro").write_text(f'<robot {XACRO_NS}><link name="inside"/></robot>\n')
    path = xacro_file(tree / "robot", '  <xacro:include filename="parts/p.xacro"/>\n')
    assert "inside" in links(path)


def test_load_yaml_outside_the_tree_is_refused(tree):
    path = xacro_file(tree / "robot", '  <xacro:property name="p" value="${xacro.load_yaml(\'../secret.yaml\')}"/>\n'
                      '  <link name="${p[\'name\']}"/>\n')
    text = urdf_message(path)
    assert SECRET not in text and "secret.yaml is outside the file's directory" in text


@pytest.mark.parametrize(
    "use",
    ["$(env MY_API_KEY)", "$(optenv MY_API_KEY)", "$(optenv MY_API_KEY fallback)"],
)
def test_the_environment_is_read_only_where_allowed(tree, monkeypatch, use):
    monkeypatch.setenv("MY_API_KEY", API_KEY)
    path = xacro_file(tree / "robot", f'  <link name="n{use}"/>\n')
    text = urdf_message(path)
    assert API_KEY not in text
    from manipcli.urdf import XacroOptions

    assert "reads the environment variable MY_API_KEY: a xacro file may read only those allowed; allow it with " \
        "`xacro_env: [MY_API_KEY]` under the limb's `urdf:` (manip import-urdf: --xacro-env MY_API_KEY)" in text
    assert API_KEY not in urdf_message(path, xacro=XacroOptions(env=("OTHER",)))
    assert f"n{API_KEY}" in links(path, xacro=XacroOptions(env=("MY_API_KEY",)))


def test_an_arg_needs_a_value_or_a_default(tree):
    from manipcli.urdf import XacroOptions

    path = xacro_file(tree / "robot", '  <link name="a_$(arg side)"/>\n')
    assert urdf_message(path).endswith(
        "xacro cannot expand it: $(arg side) has no value: give it with `xacro_args: {side: VALUE}` under the "
        "limb's `urdf:` (manip import-urdf: --xacro-arg side=VALUE), or a default in the file "
        "(<xacro:arg name='side' default='...'/>)"
    )
    assert "a_left" in links(path, xacro=XacroOptions(args={"side": "left"}))
    defaulted = xacro_file(tree / "robot", '  <xacro:arg name="side" default="right"/>\n  <link name="a_$(arg side)"/>\n', "d.xacro")
    assert "a_right" in links(defaulted)


@pytest.mark.parametrize("how", ["option", "ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH", "none"])
@pytest.mark.parametrize("spec", ["$(find mypkg)/urdf/part.xacro", "package://mypkg/urdf/part.xacro"])
def test_packages_are_found_in_the_paths_given(tree, monkeypatch, how, spec):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    options: dict = {}
    if how == "option":
        from manipcli.urdf import XacroOptions

        options = {"xacro": XacroOptions(package_path=(tree / "ws",))}
    elif how == "ROS_PACKAGE_PATH":
        monkeypatch.setenv("ROS_PACKAGE_PATH", str(tree / "ws" / "src"))
    elif how == "AMENT_PREFIX_PATH":
        share = tree / "install" / "share"
        share.mkdir(parents=True)
        (share / "mypkg").symlink_to(tree / "ws" / "src" / "mypkg")
        monkeypatch.setenv("AMENT_PREFIX_PATH", str(tree / "install"))
    path = xacro_file(tree / "robot", f'  <xacro:include filename="{spec}"/>\n')
    if how == "none":
        text = urdf_message(path)
        assert "no package 'mypkg' in the package paths (none given): name the directory that holds it with " \
            "`package_path: [DIR]` under the limb's `urdf:` (manip import-urdf: --package-path DIR), " \
            "ROS_PACKAGE_PATH or AMENT_PREFIX_PATH" in text
        assert "ament_index_python" not in text
    else:
        assert "from_pkg" in links(path, **options)


def test_a_macro_bomb_is_stopped(tree, monkeypatch):
    import manipcli.urdf

    monkeypatch.setattr(manipcli.urdf, "MAX_XACRO_MACRO_CALLS", 1000)
    macros = '  <xacro:macro name="m0"><link name="x"/></xacro:macro>\n'
    for k in range(1, 16):
        macros += f'  <xacro:macro name="m{k}"><xacro:m{k - 1}/><xacro:m{k - 1}/></xacro:macro>\n'
    path = xacro_file(tree / "robot", macros + "  <xacro:m15/>\n")
    assert urdf_message(path).endswith("xacro cannot expand it: its expansion makes more than 1,000 macro calls")


def test_an_expression_that_computes_for_ever_is_stopped(tree, monkeypatch):
    """xacro evaluates ``${...}`` as Python: ``${9**9**9}`` computes for hours in one step,
    which no check between steps can stop. The expansion runs in a process of its own,
    stopped past the time limit (here lowered to 3 s), with a message that says so."""
    import time

    import manipcli.urdf

    monkeypatch.setattr(manipcli.urdf, "MAX_XACRO_SECONDS", 3.0)
    path = xacro_file(tree / "robot", '  <xacro:property name="big" value="${9**9**9}"/>\n  <link name="l${big}"/>\n')
    start = time.monotonic()
    text = urdf_message(path)
    assert time.monotonic() - start < 20
    assert "xacro cannot expand it within 3 s" in text, text


def test_an_expression_that_fills_the_memory_is_stopped(tree, monkeypatch):
    """``${'x' * 10**11}`` asks for 100 GB: the expanding process has a memory limit (here
    lowered to 1 GiB), and the message says the expansion needs more."""
    import manipcli.urdf

    monkeypatch.setattr(manipcli.urdf, "MAX_XACRO_MEMORY", 1024**3)
    path = xacro_file(tree / "robot", '  <link name="l${len(\'x\' * 10**11)}"/>\n')
    text = urdf_message(path)
    assert text.endswith("xacro cannot expand it: its expansion needs more than 1073.7 MB (1,073,741,824 bytes) of memory"), text


def test_the_limits_of_this_process_reach_the_expanding_one(tree, monkeypatch):
    """The expansion in its own process keeps the limits as set here (a lowered macro-call
    limit is obeyed there), and an ordinary file expands as before."""
    import manipcli.urdf

    path = xacro_file(tree / "robot", '  <link name="plain"/>\n')
    assert "plain" in links(path)
    monkeypatch.setattr(manipcli.urdf, "MAX_XACRO_MACRO_CALLS", 1)
    macros = '  <xacro:macro name="m"><link name="x"/></xacro:macro>\n  <xacro:m/>\n  <xacro:m/>\n'
    assert urdf_message(xacro_file(tree / "robot", macros, "m.xacro")).endswith("more than 1 macro calls")


def _run(args: list[str], cwd: Path, **env: str) -> subprocess.CompletedProcess[str]:
    full = {**_env(), **env}
    return subprocess.run(manip(*args), cwd=cwd, env=full, capture_output=True, text=True, timeout=TIMEOUT, check=False)


MECHANISM = """\
name: arm
object: {{position: [0, 0, 0.5]}}
limbs:
  - name: a
    urdf: {{file: {file}, base_link: base, tip_link: {tip}{extra}}}
contacts:
  - {{name: c, limb: a, link: l1, type: revolute, axis: [0, 0, 1]}}
"""


def test_nothing_secret_in_any_output_of_the_commands(tree):
    robot = tree / "robot"
    path = xacro_file(robot, f'  <xacro:include filename="{tree}/secret.xml"/>\n  <link name="k$(env MY_API_KEY)"/>\n')
    (robot / "m.yaml").write_text(MECHANISM.format(file=path.name, tip="nope", extra=""), encoding="utf-8")
    runs = [
        _run(["import-urdf", str(path), "--base-link", "base", "--tip-link", "nope"], robot, MY_API_KEY=API_KEY),
        _run(["validate", "m.yaml"], robot, MY_API_KEY=API_KEY),
        _run(["analyze", "m.yaml", "-f", "json"], robot, MY_API_KEY=API_KEY),
    ]
    for out in runs:
        assert out.returncode == 1, out.stderr
        assert SECRET not in out.stdout + out.stderr and API_KEY not in out.stdout + out.stderr
        assert "is outside the file's directory" in out.stderr and "Traceback" not in out.stderr


def test_the_options_of_the_mechanism_file_and_of_import_urdf(tree):
    robot = tree / "robot"
    body = '  <xacro:include filename="$(find mypkg)/urdf/part.xacro"/>\n  <link name="k_$(env MY_API_KEY)_$(arg side)"/>\n'
    path = xacro_file(robot, body)
    extra = ", package_path: [../ws/src], xacro_args: {side: left}, xacro_env: [MY_API_KEY]"
    (robot / "m.yaml").write_text(MECHANISM.format(file=path.name, tip="l1", extra=extra), encoding="utf-8")
    out = _run(["analyze", "m.yaml", "-f", "json"], robot, MY_API_KEY="v1")
    assert out.returncode == 0, out.stderr
    (robot / "bad.yaml").write_text(MECHANISM.format(file=path.name, tip="nope", extra=extra), encoding="utf-8")
    out = _run(["validate", "bad.yaml"], robot, MY_API_KEY="v1")
    assert out.returncode == 1 and "k_v1_left" in out.stderr and "from_pkg" in out.stderr, out.stderr
    (robot / "pkg.yaml").write_text(
        MECHANISM.format(file="package://mypkg/urdf/../../../../robot/arm.urdf.xacro", tip="l1", extra=extra), encoding="utf-8"
    )
    out = _run(["validate", "pkg.yaml"], robot, MY_API_KEY="v1")
    assert out.returncode == 0, out.stderr
    args = ["import-urdf", str(path), "--base-link", "base", "--tip-link", "l1", "--package-path", str(tree / "ws"),
            "--xacro-arg", "side=left", "--xacro-env", "MY_API_KEY"]
    out = _run(args, robot, MY_API_KEY="v1")
    assert out.returncode == 0 and "- name: arm\n" in out.stdout, repr(out.stdout)
    out = _run(args[:-2], robot, MY_API_KEY="v1")
    assert out.returncode == 1 and "v1" not in out.stderr and "--xacro-env MY_API_KEY" in out.stderr


# --- 3. sizes of URDF files ---------------------------------------------------------------------


def test_a_urdf_file_past_the_cap_is_refused_with_its_size(tmp_path):
    pytest.importorskip("yourdfpy")
    path = tmp_path / "big.urdf"
    with open(path, "w") as f:
        f.write(f'<?xml version="1.0"?>\n<robot name="r">\n{ARM_BODY}')
        f.write("<!--" + "x" * 11_000_000 + "-->\n</robot>\n")
    size = path.stat().st_size
    assert urdf_message(path, "l1") == (
        f"{path}: is {size / 1e6:.1f} MB ({size:,} bytes): a URDF file may have at most 10.5 MB (10,485,760 bytes)"
    )


def test_a_xacro_expansion_past_the_cap_is_refused_with_its_size(tree, monkeypatch):
    import manipcli.urdf

    monkeypatch.setattr(manipcli.urdf, "MAX_URDF_BYTES", 1500)
    loop = '  <xacro:macro name="many" params="n"><link name="x${n}"/>' \
        '<xacro:if value="${n > 0}"><xacro:many n="${n - 1}"/></xacro:if></xacro:macro>\n  <xacro:many n="100"/>\n'
    path = xacro_file(tree / "robot", loop)
    text = urdf_message(path, "l1")
    assert "its expansion by xacro is " in text and " bytes: a URDF may have at most 1,500 bytes" in text


# --- 5. smaller ones ----------------------------------------------------------------------------

MIMIC_CYCLE = """\
name: cycle
object: {position: [0, 0, 1]}
limbs:
  - name: a
    convention: urdf
    joints:
      - {name: j0, type: revolute, actuated: true, axis: [0, 0, 1], theta: 0}
      - {name: j1, type: revolute, axis: [0, 0, 1], mimic: {joint: j2}}
      - {name: j2, type: revolute, axis: [0, 0, 1], mimic: {joint: j1}, origin: {xyz: [0, 0, 1]}}
contacts:
  - {name: c, limb: a, type: complete}
"""


def test_mimic_joints_that_mimic_each_other_are_named_as_a_cycle(tmp_path):
    import manipcli
    from manipcli.errors import InputError

    with pytest.raises(InputError) as info:
        manipcli.load_text(MIMIC_CYCLE, "m.yaml")
    text = "\n".join(p.format() for p in info.value.problems)
    assert "limbs[0].joints[1].mimic.joint: the mimic joints form a cycle (j1 -> j2 -> j1); a mimic joint follows a joint that moves on its own" in text
    assert "limbs[0].joints[2].mimic.joint: the mimic joints form a cycle (j2 -> j1 -> j2)" in text
    pytest.importorskip("yourdfpy")
    from manipcli.urdf import UrdfError, read_chain

    path = tmp_path / "m.urdf"
    joint = '<joint name="{n}" type="revolute"><parent link="{p}"/><child link="{c}"/><axis xyz="0 0 1"/>{m}</joint>'
    path.write_text(
        '<robot name="r"><link name="base"/><link name="l1"/><link name="l2"/>'
        + joint.format(n="j1", p="base", c="l1", m='<mimic joint="j2"/>')
        + joint.format(n="j2", p="l1", c="l2", m='<mimic joint="j1"/>')
        + "</robot>"
    )
    with pytest.raises(UrdfError) as err:
        read_chain(path, "base", "l2")
    assert str(err.value).endswith(
        "<joint name='j1'>: <mimic joint>: 'j2' mimics 'j1': the mimic joints form a cycle (j1 -> j2 -> j1), none of them moves on its own"
    )


# --- 4. -o onto an input ------------------------------------------------------------------------


def _cli(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(manip(*args), cwd=cwd, env=_env(), capture_output=True, text=True, timeout=TIMEOUT, check=False)


@pytest.mark.parametrize(
    ("args", "flag", "target"),
    [
        (["analyze", "in.yaml", "-f", "json", "-o", "{out}"], "--output", "in.yaml"),
        (["analyze", "specs/fivebar_b.yaml", "in.yaml", "-o", "{out}"], "--output", "in.yaml"),
        (["matrices", "in.yaml", "-o", "{out}"], "--output", "in.yaml"),
        (["sweep", "in.yaml", "--vary", "j1=0.5:0.6:3", "-o", "{out}"], "--output", "in.yaml"),
        (["sweep", "in.yaml", "--vary", "j1=0.5:0.6:3", "-o", "rows.csv", "--plot", "{out}"], "--plot", "in.yaml"),
        (["plot", "in.yaml", "-o", "{out}"], "--output", "picture.png"),
        (["plot-sweep", "rows.csv", "-o", "{out}"], "--output", "picture.png"),
    ],
)
@pytest.mark.parametrize("through", ["itself", "a link", "another name"])
def test_an_output_that_is_an_input_is_refused(tmp_path, args, flag, target, through):
    (tmp_path / "specs").mkdir()
    for name in ("fivebar_a.yaml", "fivebar_b.yaml"):
        (tmp_path / "specs" / name).write_bytes((ROOT / "specs" / name).read_bytes())
    (tmp_path / "in.yaml").write_bytes((ROOT / FIVEBAR).read_bytes())
    out = _cli(["sweep", "in.yaml", "--vary", "j1=0.5:0.6:3", "--vary", "j5=2.3:2.4:3", "-o", "rows.csv"], tmp_path)
    assert out.returncode == 0, out.stderr
    if target == "picture.png":  # the image is the input: a file read as a mechanism or a sweep
        (tmp_path / "picture.png").write_bytes((tmp_path / ("rows.csv" if "plot-sweep" in args else "in.yaml")).read_bytes())
        args = [("picture.png" if a in ("in.yaml", "rows.csv") else a) for a in args]
    name = {"itself": target, "a link": "link" + Path(target).suffix, "another name": f"sub/../{target}"}[through]
    (tmp_path / "sub").mkdir()
    if through == "a link":
        (tmp_path / name).symlink_to(tmp_path / target)
    before = (tmp_path / target).read_bytes()
    out = _cli([a.replace("{out}", name) for a in args], tmp_path)
    assert out.returncode == 2, out.stderr
    same = "" if name == target else " (the same file)"
    assert out.stderr.splitlines()[0].endswith(f"error: {flag} {name}: is the input {target}{same}; write the output to another file")
    assert (tmp_path / target).read_bytes() == before


@pytest.mark.parametrize("command", [["analyze", "-f", "json"], ["matrices"]])
def test_an_output_onto_a_urdf_file_the_mechanism_reads_is_refused(tmp_path, command):
    """A URDF file that a ``urdf:`` limb reads is an input too, though the command line does
    not name it: ``-o`` onto it is refused, and it is left as it was."""
    pytest.importorskip("yourdfpy")
    (tmp_path / "urdf").mkdir()
    for name in ("panda_gripper_mimic.yaml", "panda_arm.urdf"):
        (tmp_path / "urdf" / name).write_bytes((ROOT / "specs" / "urdf" / name).read_bytes())
    before = (tmp_path / "urdf" / "panda_arm.urdf").read_bytes()
    out = _cli([command[0], "urdf/panda_gripper_mimic.yaml", *command[1:], "-o", "urdf/panda_arm.urdf"], tmp_path)
    assert out.returncode == 2, out.stderr
    assert "error: --output urdf/panda_arm.urdf: is the input " in out.stderr and "write the output to another file" in out.stderr
    assert (tmp_path / "urdf" / "panda_arm.urdf").read_bytes() == before


def test_the_map_of_a_sweep_is_not_its_rows(tmp_path):
    out = _cli(["sweep", str(ROOT / FIVEBAR), "--vary", "j1=0.5:0.6:3", "-o", "r.png", "--plot", "r.png"], tmp_path)
    assert out.returncode == 2
    assert "error: --plot r.png: is the file of --output too; write the map to another file" in out.stderr


@pytest.mark.parametrize(
    "args",
    [
        ["analyze", FIVEBAR, "-o", ""],
        ["matrices", FIVEBAR, "-o", ""],
        ["schema", "-o", ""],
        ["sweep", FIVEBAR, "--vary", "j1=0.5:0.6:3", "-o", ""],
        ["sweep", FIVEBAR, "--vary", "j1=0.5:0.6:3", "--plot", ""],
        ["plot", FIVEBAR, "-o", ""],
        ["plot-sweep", "x.csv", "-o", ""],
    ],
)
def test_an_empty_output_name_is_said_to_be_empty(args):
    out = _cli(args, ROOT)
    assert out.returncode == 2, out.stderr
    flag = "--plot" if "--plot" in args else "--output"
    assert out.stderr.splitlines()[0] == f"manip {args[0]}: error: {flag} '': the name is empty"


@pytest.mark.parametrize("name", ["five\rbar", "five\nbar", "five,bar", 'five"bar', "five\r\n,\"bar", "plain"])
def test_every_csv_field_reads_back_as_written(tmp_path, name):
    import csv
    import io

    import yaml

    import manipcli
    from manipcli.files_csv import csv_text
    from manipcli.sweep import Sweep, Vary, sweep_text

    data = yaml.safe_load((ROOT / FIVEBAR).read_text())
    data["name"] = name
    data["limbs"][0]["joints"][0]["name"] = name  # a joint's name is a column of the sweep
    text = yaml.safe_dump(data)
    path = tmp_path / "m.yaml"
    path.write_text(text, encoding="utf-8")
    results = [manipcli.analyze(str(path)), manipcli.analyze(str(ROOT / FIVEBAR))]
    rows = list(csv.reader(io.StringIO(csv_text(results), newline="")))
    assert len(rows) == 3 and rows[1][1] == name and len(rows[1]) == len(rows[0]) == len(rows[2])
    sw = Sweep(manipcli.load(str(path)), [Vary.parse("j5=2.3:2.4:3")])
    table = "".join(sweep_text("csv", sw, sw.lines("csv")))
    rows = list(csv.reader(io.StringIO(table, newline="")))
    assert len(rows) == 4 and rows[0][1] == name and all(len(r) == len(rows[0]) for r in rows)


@pytest.mark.parametrize("digits", [4301, 5000, 100_000])
def test_a_number_too_long_is_said_so_at_its_place(digits):
    import manipcli
    from manipcli.errors import InputError

    text = (ROOT / FIVEBAR).read_text().replace("theta: 0.587204", "theta: " + "1" * digits, 1)
    with pytest.raises(InputError) as info:
        manipcli.load_text(text, "m.yaml")
    (problem,) = info.value.problems
    assert problem.format() == f"m.yaml:21:59: limbs[0].joints[0].theta: the number is too long: {digits:,} digits (at most 4,300)"


def test_an_external_entity_is_said_not_to_be_expanded(tmp_path):
    pytest.importorskip("yourdfpy")
    secret = tmp_path / "secret.txt"
    secret.write_text(SECRET)
    path = tmp_path / "x.urdf"
    path.write_text(
        f'<?xml version="1.0"?>\n<!DOCTYPE robot [ <!ENTITY xxe SYSTEM "file://{secret}"> ]>\n'
        f'<robot name="r"><link name="base"/><link name="&xxe;"/>{ARM_BODY}</robot>\n'
    )
    text = urdf_message(path, "l1")
    assert SECRET not in text
    assert text.startswith(f"{path}:3:") and text.endswith(
        "not well-formed XML: the entity &xxe; is external (SYSTEM or PUBLIC): entities that name other files are "
        "not expanded, a URDF file is read alone; write its text in place"
    )


@pytest.mark.parametrize(
    ("text", "why"),
    [
        ("j1=1_0:2:3", "START and STOP must be numbers (digits 0-9, a point, an exponent)"),
        ("j1=0:1_0:3", "START and STOP must be numbers (digits 0-9, a point, an exponent)"),
        ("j1=\u0660:1:3", "START and STOP must be numbers (digits 0-9, a point, an exponent)"),  # Arabic-Indic zero
        ("j1=0:\uff11:3", "START and STOP must be numbers (digits 0-9, a point, an exponent)"),  # fullwidth one
        ("j1=0:1:\u0663", "N must be a whole number (digits 0-9)"),
        ("j1=0:1:1_0", "N must be a whole number (digits 0-9)"),
        ("j1=0:1:" + "1" * 5000, "N has 5000 digits; a sweep has at most 1,000,000 points"),
    ],
)
def test_vary_takes_plain_ascii_numbers_on_the_command_line_and_in_the_api(text, why):
    import manipcli
    from manipcli.sweep import Vary

    with pytest.raises(ValueError) as info:
        Vary.parse(text)
    assert str(info.value) == f"{text!r}: {why}"
    with pytest.raises(ValueError) as info:
        manipcli.sweep_grid(str(ROOT / FIVEBAR), [text])
    assert str(info.value) == f"{text!r}: {why}"
    out = _cli(["sweep", FIVEBAR, "--vary", text], ROOT)
    assert out.returncode == 2 and out.stderr.splitlines()[0] == f"manip sweep: error: --vary {text}: {why}"


def test_vary_still_reads_every_plain_form():
    from manipcli.sweep import Vary

    assert Vary.parse("j1=.5:1e-1:+3") == Vary("j1", 0.5, 0.1, 3)
    assert Vary.parse(" j1 = -2.:+3.25E+0:007 ") == Vary("j1", -2.0, 3.25, 7)


STRETCHED = """\
name: stretched
object: {{position: [3, 0, 0]}}
limbs:
  - name: A
    joints:
      - {{name: j1, type: revolute, actuated: true, theta: 0, a: 1}}
      - {{name: j2, type: revolute, actuated: true, theta: {theta!r}, a: 1}}
      - {{name: j3, type: revolute, actuated: true, theta: 0, a: 1}}
contacts:
  - {{name: c, limb: A, type: point, frame: world, normal: [1, 0, 0]}}
"""


@pytest.mark.parametrize("theta", [1e-5, 1e-6, 3e-8, 1e-8])
def test_kinematic_passive_near_a_stretched_pose_is_as_accurate_as_kinematic(theta):
    """A spatial arm of three unit links, the middle joint ``theta`` from straight, pushing at
    its tip with a frictionless point contact along the arm: the contact force ``n`` spans T, so
    every kinematic index has the one finite eigenvalue ``|J_a^T n|^2 / |G n|^2`` (identity
    weights), with five infinite ones for ``kinematic_passive`` (the
    object's five free motions). ``J_a^T n`` by hand: each joint's ``(z x (tip - o_i)) . x``."""
    import math

    import manipcli

    tip_y = math.sin(theta) * 2  # the tip, two unit links past the bent joint at (1, 0, 0)
    o3_y = math.sin(theta)
    Ja_n = [-tip_y, -tip_y, -(tip_y - o3_y)]
    Gn = [1.0, 0, 0, 0, 0, -tip_y]  # the force n at the tip, as a wrench at p = (3, 0, 0): moment (tip - p) x n
    closed = sum(v * v for v in Ja_n) / sum(v * v for v in Gn)
    result = manipcli.load_text(STRETCHED.format(theta=theta), "m.yaml")
    r = manipcli.analyze(result)
    (kin,) = r["kinematic"].eigenvalues
    (passive,) = r["kinematic_passive"].eigenvalues
    assert r["kinematic_passive"].infinite == 5
    assert kin == pytest.approx(closed, rel=1e-7)
    assert passive == pytest.approx(closed, rel=1e-7)
    assert passive == pytest.approx(kin, rel=1e-12)
    assert not any("ill-conditioned" in w for w in r.warnings)
