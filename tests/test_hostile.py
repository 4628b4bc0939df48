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

from conftest import ROOT
from test_faults import _env, _pids, _stat, manip, temp_files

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
        self.out, self.err = tempfile.TemporaryFile("w+"), tempfile.TemporaryFile("w+")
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

    import manipcli.sweep
    from manipcli.cli import main

    monkeypatch.setattr(concurrent.futures, "ProcessPoolExecutor", _Pool)
    monkeypatch.setattr(manipcli.sweep, "usable_cpus", lambda: cpus, raising=False)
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

            def later() -> bool:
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
