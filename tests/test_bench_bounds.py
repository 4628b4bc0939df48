"""What bench/bounds.py reports of two sweep-speed targets: the share of the work that
``--jobs`` spreads evenly, and the LAPACK time of a sweep's points, counted on the calls on
matrices larger than 3×3 only and with numpy left as it was."""

from __future__ import annotations

import math
import sys
import time

import numpy as np
import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "bench"))
import bounds as B  # noqa: E402


def test_the_share_of_a_perfect_split_is_one_and_the_needed_share_inverts_it():
    """One process 3 s of which 1 s start-up: two workers at 2 s share the rest perfectly;
    at 2.5 s they lose half; 1.5× needs the perfect split, 3× cannot be had (the start-up
    alone is a third of the time)."""
    assert B.jobs_efficiency(3.0, 2.0, 1.0) == pytest.approx(1.0)
    assert B.jobs_efficiency(3.0, 2.5, 1.0) == pytest.approx(2.0 / 3.0)
    assert B.jobs_needed(3.0, 1.0, 1.5) == pytest.approx(1.0)
    assert B.jobs_needed(3.0, 1.0, 1.2) == pytest.approx(B.jobs_efficiency(3.0, 2.5, 1.0))
    assert math.isinf(B.jobs_needed(3.0, 1.0, 3.0))


def test_only_the_calls_on_matrices_larger_than_3x3_are_timed_and_numpy_is_restored():
    from manipcli import subspaces

    real, kernels = np.linalg.eigvalsh, subspaces._QR_KERNELS
    small = np.broadcast_to(np.eye(3), (20_000, 3, 3)).copy()
    large = np.broadcast_to(np.eye(40), (200, 40, 40)).copy()
    spent = [0.0]
    with B._lapack_timed(spent):
        assert np.linalg.eigvalsh is not real
        np.linalg.eigvalsh(small)  # thousands of small matrices: not counted
        assert spent[0] == 0.0
        t0 = time.perf_counter()
        np.linalg.eigvalsh(large)
        whole = time.perf_counter() - t0
    assert 0.0 < spent[0] <= whole
    assert np.linalg.eigvalsh is real and subspaces._QR_KERNELS is kernels


def test_a_stewart_points_lapack_time_is_part_of_its_whole_time():
    """On a small Stewart sweep: some LAPACK time on large matrices, less than the point's
    whole time in the same run; the QR kernels of manipcli.subspaces are put back."""
    from manipcli import subspaces

    kernels = subspaces._QR_KERNELS
    t0 = time.perf_counter()
    us = B.lapack_us(lambda: B.spec_stewart(ROOT, 3), runs=1)
    whole = 1e6 * (time.perf_counter() - t0) / 9 / 2  # two sweeps of 9 points ran
    assert 0.0 < us < whole
    assert subspaces._QR_KERNELS is kernels
