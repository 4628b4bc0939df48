"""The five-bar of section 5: the paper's printed numbers and the structural counts of math.md."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import manipcli

from conftest import SPECS

# Paper, section 5: kinematic eigenvalues, to the printed digits.
PAPER_KINEMATIC = {"a": (13.4, 0.6), "b": (1.55, 0.32), "c": (0.63, 0.17)}


def _digits(x: float) -> int:
    """Decimal places printed in the paper's number."""
    text = repr(x)
    return len(text.split(".")[1]) if "." in text else 0


@pytest.mark.parametrize("case", "abc")
def test_kinematic_eigenvalues_match_the_paper_to_its_digits(case):
    r = manipcli.analyze(SPECS / f"fivebar_{case}.yaml")
    got = r["kinematic"].eigenvalues
    assert len(got) == 2
    for value, printed in zip(got, PAPER_KINEMATIC[case], strict=True):
        assert round(value, _digits(printed)) == printed


@pytest.mark.parametrize("case", "abc")
def test_structural_counts(case):
    r = manipcli.analyze(SPECS / f"fivebar_{case}.yaml")
    assert r.mobility["redundancy"] == 0
    assert r.mobility["indeterminacy"] == 0
    assert r.mobility["dof"] == 2
    assert r.statics["internal_forces"] == 3
    assert r.statics["structural"] == 1
    assert r.statics["hyperstatic"] == 0
    assert r["passive_force"].infinite == 1
    assert len(r["passive_force"].eigenvalues) == 2
    active = r["active_force"]
    if case == "c":
        assert len(active.eigenvalues) == 5 and active.zero == 3
        assert np.all(active.eigenvalues[2:] == 0.0)
    else:
        assert len(active.eigenvalues) == 2 and active.zero == 0


@pytest.mark.parametrize("case", "abc")
def test_duality_with_identity_weights(case):
    """Non-zero active, finite passive and eq. (17) coincide, and are 1/kinematic (section 4.3)."""
    r = manipcli.analyze(SPECS / f"fivebar_{case}.yaml")
    kin = r["kinematic"].eigenvalues
    active = r["active_force"].eigenvalues
    active = active[active > 0]
    passive = r["passive_force"].eigenvalues
    worst = r["force_worst_optimized"].eigenvalues
    assert_allclose(active, passive, rtol=1e-10)
    assert_allclose(worst, passive, rtol=1e-10)
    assert_allclose(np.sort(worst), np.sort(1.0 / kin), rtol=1e-10)


@pytest.mark.parametrize("case", "abc")
def test_infinite_passive_direction_is_a_force_along_the_first_link(case):
    """Section 5: the infinite passive eigenvalue is "a force aligned with the first link".

    Limb A (j1 at the ground, j2 at the object) is a two-force member: a force along j1-j2
    applied at j2 loads neither joint. Its wrench about p is [f, (j2 - p) x f].
    """
    j1 = np.array([0.0, 0.0])
    j2 = np.array([0.909110, 0.605026])
    p = np.array([1.556485, 0.697793])
    f = (j2 - j1) / np.linalg.norm(j2 - j1)
    r = j2 - p
    w = np.array([f[0], f[1], r[0] * f[1] - r[1] * f[0]])
    (v,) = manipcli.analyze(SPECS / f"fivebar_{case}.yaml")["passive_force"].infinite_task
    sine = np.linalg.norm(np.cross(v, w)) / (np.linalg.norm(v) * np.linalg.norm(w))
    assert sine < 1e-5  # the geometry is given to 6 digits
