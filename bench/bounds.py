"""What two sweep-speed targets ask of the work (``make bench``, bench/run.py).

- ``--jobs 2``: how evenly two worker processes share out what comes after the start-up
  (:func:`jobs_efficiency`; the start-up is bench/run.py's, the whole command on a 2×2 grid),
  against what the target needs (:func:`jobs_needed`).
- The Stewart platform: the LAPACK calls that its analysis makes on matrices larger than 3×3,
  timed as they are made (``numpy.linalg`` and the QR kernels of :mod:`manipcli.subspaces`
  wrapped for the run: :func:`lapack_us`), against the time a point may take at twice
  the rate before. No closed form is offered for them (1×1 and 2×2 matrices have theirs), and
  compiled kernels are ruled out by the issue.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

import manipcli
from manipcli import subspaces
from manipcli.sweep import Sweep, Vary


def _timed(spent: list[float], fn: Callable[..., Any], large: Callable[[Any], bool]) -> Callable[..., Any]:
    def call(*args: Any, **kwargs: Any) -> Any:
        t0 = time.perf_counter()
        out = fn(*args, **kwargs)
        if large(args[0]):
            spent[0] += time.perf_counter() - t0
        return out

    return call


def _larger_than_3(M: Any) -> bool:
    shape = np.shape(M)
    return len(shape) >= 2 and min(shape[-2:]) > 3


@contextmanager
def _lapack_timed(spent: list[float]) -> Iterator[None]:
    """Add to ``spent[0]`` the seconds of every LAPACK call on matrices larger than 3×3."""
    names = ("eigvalsh", "eigh", "svd", "qr", "solve", "lstsq", "slogdet")
    saved = {name: getattr(np.linalg, name) for name in names}
    kernels = subspaces._QR_KERNELS
    try:
        for name in names:
            setattr(np.linalg, name, _timed(spent, saved[name], _larger_than_3))
        if kernels is not None:
            subspaces._QR_KERNELS = tuple(_timed(spent, k, _larger_than_3) for k in kernels)  # type: ignore[assignment]
        yield
    finally:
        for name in names:
            setattr(np.linalg, name, saved[name])
        subspaces._QR_KERNELS = kernels


def lapack_us(make: Callable[[], Sweep], runs: int = 3) -> float:
    """Microseconds a grid point of the sweep ``make()`` spends in LAPACK calls on matrices
    larger than 3×3 while its rows are made, closure included (the least of ``runs``)."""
    best, points = np.inf, 1
    for _ in range(runs + 1):  # the first run warms the caches up
        sw = make()
        points = sw.size
        spent = [0.0]
        with _lapack_timed(spent):
            for _chunk in sw.chunk_rows("csv", joined="\n"):
                pass
        best = min(best, spent[0])
    return 1e6 * best / points


def spec_stewart(root: Path, n: int) -> Sweep:
    """bench/run.py's sweep of specs/stewart.yaml, ``n``×``n``."""
    return Sweep(manipcli.load(root / "specs" / "stewart.yaml"), [Vary("l1", 1.10, 1.20, n), Vary("l4", 1.10, 1.20, n)])


def mechanisms_stewart(n: int) -> Sweep:
    """bench/stacked.py's in-process sweep of the Stewart platform of tests/mechanisms.py, ``n``×``n``."""
    from stacked import stewart_grid

    return Sweep(*stewart_grid(n))


def jobs_efficiency(one_process: float, jobs: float, start: float, workers: int = 2) -> float:
    """How well ``--jobs workers`` shares out what comes after the start-up: the one-process
    run's seconds past the ``start`` over ``workers`` times the ``jobs`` run's (1: evenly
    split, nothing lost to sending work between processes or to their sharing the cores)."""
    return (one_process - start) / (workers * max(jobs - start, 1e-9))


def jobs_needed(one_process: float, start: float, ratio: float, workers: int = 2) -> float:
    """The :func:`jobs_efficiency` that a ``--jobs workers`` run ``ratio`` times faster than
    one process needs (infinite where the start-up alone takes longer than that run may)."""
    if one_process / ratio <= start:
        return float("inf")
    return jobs_efficiency(one_process, one_process / ratio, start, workers)
