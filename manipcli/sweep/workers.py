"""The worker processes of a sweep with ``--jobs``: how many, and how they end with their parent
(``prctl(PR_SET_PDEATHSIG)``, a watch thread) and leave the stop signals to it."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover - typing only
    from .run import Sweep

#: Seconds between two looks of a worker process at its parent.
PARENT_POLL = 0.25

MAX_JOBS = 256
"""Largest ``--jobs`` accepted (a usage error beyond). Within it a sweep starts at most
:func:`worker_count` workers: no more than the CPUs it may run on and the chunks it has."""


def usable_cpus() -> int:
    """The CPUs this process may run on (its affinity mask where the system has one)."""
    import os

    counter = getattr(os, "process_cpu_count", None)  # Python 3.13
    if counter is not None:
        return max(1, counter() or 1)
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def worker_count(jobs: int, sweep: Sweep) -> int:
    """The worker processes a sweep uses for ``--jobs jobs``: no more than its chunks of work
    (each closure block of :attr:`Sweep.block` points is within a chunk's points or fewer), nor
    than :func:`usable_cpus`; 1 means none (the work is done in this process)."""
    if not 1 <= jobs <= MAX_JOBS:
        raise ValueError(f"--jobs is {jobs}: it must be from 1 to {MAX_JOBS}")
    chunks = -(-sweep.size // max(1, min(sweep.chunk, sweep.block)))
    return max(1, min(jobs, usable_cpus(), chunks))


def start_workers(jobs: int, warm_up: Callable[[], Any] | None = None) -> Any:
    """A process pool of ``jobs`` workers for :meth:`Sweep.lines` that end with their parent.

    ``warm_up`` (picklable, e.g. :func:`sweep_warm_up`) is called once in each worker as it
    starts, before its first task; what it raises is ignored (it is work done ahead, not
    needed for the results).

    Each worker (:func:`_worker_start`) leaves ``SIGINT`` and ``SIGHUP`` to its parent (which
    cancels the pending chunks and shuts the pool down), and exits by itself as soon as the
    parent is gone, even killed with ``SIGKILL``: on Linux the kernel kills it with the parent
    (``prctl(PR_SET_PDEATHSIG)``), and everywhere a thread watches the parent's process id.
    Call it from the thread that keeps the pool: Linux ties that signal to the thread that
    started the worker; and hold the stop signals while it runs (``pthread_sigmask``): each
    worker starts with them blocked, and unblocks them once its own handlers are set.
    """
    import multiprocessing
    import os
    from concurrent.futures import ProcessPoolExecutor

    if not 1 <= jobs <= MAX_JOBS:
        raise ValueError(f"{jobs} workers asked for: from 1 to {MAX_JOBS}")
    context = multiprocessing.get_context()
    pool = ProcessPoolExecutor(
        max_workers=jobs,
        mp_context=context,
        initializer=_worker_start,
        initargs=(os.getpid(), context.get_start_method(), warm_up),
    )
    # the workers are started here, all at once (one task each), not at the first chunk: the
    # caller holds the stop signals meanwhile (a signal met inside os.fork's hooks is lost)
    for _ in range(jobs):
        pool.submit(os.getpid)
    return pool


def sweep_warm_up(sweep: Sweep) -> Callable[[], Any]:
    """The warm-up of the workers of ``sweep`` (:meth:`ChunkEvaluator.warm_up
    <manipcli.sweep.chunk.ChunkEvaluator.warm_up>` of a chunk's number of points, at most the
    grid's), for :func:`start_workers`."""
    import functools

    return functools.partial(_warm_up, sweep.evaluator, min(sweep.chunk, sweep.size))


def _warm_up(evaluator: Any, points: int) -> None:
    evaluator.warm_up(points)


def _worker_start(parent: int, start_method: str, warm_up: Callable[[], Any] | None = None) -> None:
    """Initializer of a worker process: its signals, then the watch of its parent, then the
    warm-up (its failure ignored)."""
    import os
    import signal
    import threading

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the whole group: the parent decides
    if hasattr(signal, "SIGHUP"):
        signal.signal(signal.SIGHUP, signal.SIG_IGN)  # so does a hang-up of the terminal
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's handler, inherited by fork
    if hasattr(signal, "pthread_sigmask"):  # held by the parent while it started the workers
        held = [s for s in (signal.SIGINT, signal.SIGTERM, getattr(signal, "SIGHUP", None)) if s is not None]
        signal.pthread_sigmask(signal.SIG_UNBLOCK, held)
    _die_with_parent()
    ppid = os.getppid()
    if (start_method == "fork" and ppid != parent) or not _alive(parent):
        os._exit(1)  # the parent died before this worker started
    threading.Thread(target=_watch_parent, args=(parent, ppid), name="manip-parent-watch", daemon=True).start()
    if warm_up is not None:
        import contextlib

        with contextlib.suppress(Exception):  # work done ahead: the real chunks say what is wrong
            warm_up()


def _die_with_parent() -> None:
    """Linux: ask the kernel for ``SIGKILL`` when the parent dies (``prctl(PR_SET_PDEATHSIG)``)."""
    import signal
    import sys

    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # 1: PR_SET_PDEATHSIG
    except (OSError, AttributeError, ValueError):  # no libc, no prctl: the watch thread is enough
        pass


def _alive(pid: int) -> bool:
    """Whether the process ``pid`` exists."""
    import os

    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # EPERM: it exists
        return True
    return True


def _watch_parent(parent: int, ppid: int) -> None:
    """Exit the worker at once (no clean-up: nobody waits for its results) when its parent is gone."""
    import os
    import time

    while True:
        time.sleep(PARENT_POLL)
        if os.getppid() != ppid or not _alive(parent):
            os._exit(1)


class ClusterExecutor:
    """The chunks of a sweep (and the blocks of its large closure layers) on a dask.distributed
    cluster (``manip sweep --scheduler``): what :meth:`Sweep.chunk_rows` asks of a process pool,
    ``submit`` and ``shutdown``, and as many chunks ahead as the cluster has workers. The rows
    are written in grid order whatever order the workers finish in, so that the output is the
    same bytes as in one process."""

    def __init__(self, client: Any) -> None:
        self.client = client
        self._pool = client.get_executor()
        #: the cluster's workers when it was reached (the chunks asked for ahead are twice that)
        self._max_workers = max(1, len(client.scheduler_info().get("workers", {})))

    def submit(self, fn: Any, *args: Any) -> Any:
        return self._pool.submit(fn, *args)

    def shutdown(self, wait: bool = True, cancel_futures: bool = False) -> None:
        """Let go of the cluster: the futures still pending are cancelled by the sweep (it
        cancels what it has not read), the client closed; the cluster itself keeps running."""
        try:
            self._pool.shutdown(wait=wait)
        finally:
            self.client.close()


def cluster_executor(scheduler: str) -> ClusterExecutor:
    """A :class:`ClusterExecutor` on the dask.distributed scheduler at ``scheduler``
    (:func:`dask_client`: a clear error without the extra ``dask``, or when the scheduler
    cannot be reached)."""
    return ClusterExecutor(dask_client(scheduler))


def dask_client(scheduler: str) -> Any:
    """A ``distributed.Client`` of the scheduler at ``scheduler``; ``ManipError`` naming the extra
    ``dask`` when distributed is not installed, or when the scheduler cannot be reached."""
    from ..errors import ManipError

    try:
        from distributed import Client
    except ImportError:
        raise ManipError(
            "--scheduler needs dask.distributed: install the extra dask (pip install 'manipcli[dask]')"
        ) from None
    try:
        return Client(scheduler, timeout=10)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ManipError(f"--scheduler {scheduler}: cannot reach the scheduler ({exc})") from None
