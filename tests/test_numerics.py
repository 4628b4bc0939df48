"""Numerical edge cases, each with the behaviour that docs/numerics.md documents.

* singular configurations: the five-bar with limb B stretched (a serial singularity) and with
  its distal link aligned with the object (a parallel one), and a Stewart platform at Fichter's
  singularity; the dimensions that change, the eigenvalues that vanish or become infinite, with
  closed forms where there is one;
* near-singular configurations: the rank decision flips when ``--tol`` crosses the margin, the
  margin is reported, and a margin under 100 gives a warning;
* hyperstatic systems, mechanisms without actuated, passive or any joints, without contacts,
  with zero-length links;
* length scales: scaling every length by ``s`` (1e-6 .. 1e6) changes no dimension, no decision
  margin, no warning, and scales every eigenvalue by the power of ``s`` its units dictate;
  with identity weights far from ``s = 1`` (units mixed in one norm) no eigenvalue is printed
  that round-off has destroyed, unless a warning says so;
* nearly singular and very small or large weights: accepted and accurate, or refused.
"""

from __future__ import annotations

import copy
import math
import re

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose
from typer.testing import CliRunner

import manipcli
from manipcli.analysis import INDEX_NAMES, MIN_TOL
from manipcli.cli import app
from manipcli.errors import InputError

import fuzz_campaign as FZ
import mechanisms as M
import test_bruteforce as BF
from conftest import SPECS

DEFAULT_TOL = 1e-9


def nonzero_dims(r) -> dict[str, int]:
    return {k: v for k, v in {**r.mobility, **r.statics}.items() if v}


def margin_warnings(r) -> list[str]:
    return [w for w in r.warnings if "with margin" in w]


# --- the five-bar at its singularities ---------------------------------------------------------

P = {k: np.asarray(v) for k, v in M.FIVEBAR_POINTS.items()}


def serial(eps: float) -> M.Mech:
    """Limb B stretched: j4 on the segment j5-j3 (55 % of the way), moved ``eps`` across it."""
    u = (P["j3"] - P["j5"]) / np.linalg.norm(P["j3"] - P["j5"])
    n = np.array([-u[1], u[0]])
    points = {**P, "j4": P["j5"] + 0.55 * np.linalg.norm(P["j3"] - P["j5"]) * u + eps * n}
    return M.fivebar_from_points(points, name=f"serial-{eps:g}")


def parallel(eps: float) -> M.Mech:
    """Link j4-j3 aligned with the object j2-j3 (j4 1.2 beyond j3), moved ``eps`` across."""
    u = (P["j3"] - P["j2"]) / np.linalg.norm(P["j3"] - P["j2"])
    n = np.array([-u[1], u[0]])
    points = {**P, "j4": P["j3"] - 1.2 * u + eps * n}
    return M.fivebar_from_points(points, name=f"parallel-{eps:g}")


GENERIC = {"dof": 2, "coordinated": 2, "all_coordinated": 2, "internal_forces": 3, "structural": 1}


def test_the_builder_gives_the_papers_five_bar():
    r = manipcli.analyze(M.fivebar_from_points(M.FIVEBAR_POINTS))
    assert_allclose(r["kinematic"].eigenvalues, manipcli.analyze(M.fivebar("a"))["kinematic"].eigenvalues, rtol=1e-5)
    assert nonzero_dims(r) == GENERIC


def test_fivebar_serial_singularity():
    """Limb B stretched: j3 can only move across the line j5-j3, whatever j5 and j4 do. The
    actuator j5 gains a motion that moves nothing (x21 = 1, a zero of R_ak), a force along limb B
    loads no joint (structural 2: a second infinite passive eigenvalue), and one kinematic
    eigenvalue is left: the object driven by j1 alone, in closed form below."""
    r = manipcli.analyze(serial(0.0))
    assert nonzero_dims(r) == {
        "dof": 2,
        "coordinated": 2,
        "actuated_passive_coordinated": 1,
        "all_coordinated": 1,
        "internal_forces": 3,
        "structural": 2,
    }
    assert r["kinematic_active"].zero == 1 and len(r["kinematic_active"].eigenvalues) == 2
    assert r["passive_force"].infinite == 2
    # closed form: j2 turns about j1 at unit rate; the object turns at w so that j3 moves across
    # the line j5-j3; the twist at p = (j2 + j3) / 2 is [v_p, w], with identity weights |.|^2.
    j1, j2, j3, j5 = P["j1"], P["j2"], P["j3"], P["j5"]
    perp = lambda v: np.array([-v[1], v[0]])  # noqa: E731  (k x v)
    v2 = perp(j2 - j1)
    e = (j3 - j5) / np.linalg.norm(j3 - j5)
    w = -float(v2 @ e) / float(perp(j3 - j2) @ e)
    v_p = v2 + w * perp(0.5 * (j3 - j2))
    assert r["kinematic"].eigenvalues == pytest.approx([v_p @ v_p + w * w], rel=1e-9)
    # exact: the decision is clear; the one warning says the kinematic index lost a direction
    # that went to 0 (as eps^2 approaching it, test_eigenvalues_approaching_a_singularity)
    assert r.analysis.margin > 1e6 and len(r.warnings) == 1 and "singular configuration" in r.warnings[0]
    assert r.analysis.lost["kinematic"] == (1, 0)


def test_fivebar_parallel_singularity():
    """Link j4-j3 along the object: with the actuators locked the object can turn about j2
    (indeterminacy 1 = x32, an infinite eigenvalue of R_pk), and an internal force along the
    aligned links balances the passive joints (equilibrium_internal 1, a zero active force
    eigenvalue); one kinematic eigenvalue is left."""
    r = manipcli.analyze(parallel(0.0))
    assert nonzero_dims(r) == {
        "dof": 2,
        "indeterminacy": 1,
        "coordinated": 1,
        "passive_object_indeterminate": 1,
        "all_coordinated": 1,
        "internal_forces": 3,
        "equilibrium_internal": 1,
        "structural": 1,
    }
    assert r["kinematic_passive"].infinite == 1
    assert r["active_force"].zero == 1
    assert len(r["kinematic"].eigenvalues) == 1
    # the lost kinematic direction went to infinity (as 1/eps^2 approaching it)
    assert r.analysis.margin > 1e6 and len(r.warnings) == 1 and "singular configuration" in r.warnings[0]
    assert r.analysis.lost["kinematic"] == (0, 1)


@pytest.mark.parametrize("build", [serial, parallel], ids=["serial", "parallel"])
def test_eigenvalues_approaching_a_singularity(build):
    """Away from the singularity one kinematic eigenvalue goes as eps^2 (serial: to 0) or as
    1/eps^2 (parallel: to infinity); the other converges to the one left at the singularity."""
    at = manipcli.analyze(build(0.0))["kinematic"].eigenvalues
    values = {eps: manipcli.analyze(build(eps))["kinematic"].eigenvalues for eps in (1e-3, 1e-4, 1e-5)}
    for eps, lam in values.items():
        assert len(lam) == 2
        kept = lam[0] if build is serial else lam[1]
        assert kept == pytest.approx(at[0], rel=10 * eps)
    moving = [lam[1] if build is serial else lam[0] for lam in values.values()]
    power = 2 if build is serial else -2
    for a, b in zip(moving, moving[1:], strict=False):  # eps shrinks tenfold: the power of ten
        assert b / a == pytest.approx(10.0**-power, rel=1e-2)


# --- near-singular: the margin and the tolerance -----------------------------------------------


@pytest.mark.parametrize("eps", [1e-6, 3e-7, 0.0])
@pytest.mark.parametrize("build", [serial, parallel], ids=["serial", "parallel"])
def test_the_margin_is_how_far_the_tolerance_may_move(build, eps):
    """``rank.margin`` is how many times the closest singular value clears the threshold, on
    either side: no dimension changes for any --tol within a tenth of the margin, up or down;
    and moving --tol ten times past the closest kept value (up) or the closest dropped one
    (down) changes a dimension."""
    mech = build(eps)
    r = manipcli.analyze(mech)
    decisions = r.analysis.decisions
    up = min((d.smallest_kept / d.threshold for d in decisions if d.smallest_kept is not None), default=math.inf)
    down = min((d.threshold / d.largest_dropped for d in decisions if d.largest_dropped), default=math.inf)
    assert r.analysis.margin == pytest.approx(min(up, down))
    dims = nonzero_dims(r)
    for tol in (DEFAULT_TOL * 0.1 * r.analysis.margin, DEFAULT_TOL / (0.1 * r.analysis.margin)):
        if MIN_TOL <= tol < 1:  # tolerances below the machine precision are refused
            assert nonzero_dims(manipcli.analyze(mech, tol=tol)) == dims, f"tol {tol:g}"
    for tol in (DEFAULT_TOL * 10 * up, DEFAULT_TOL / (10 * down)):
        if MIN_TOL <= tol < 1:  # tolerances below the machine precision are refused
            assert nonzero_dims(manipcli.analyze(mech, tol=tol)) != dims, f"tol {tol:g}"


def test_a_small_margin_is_reported_and_warned():
    """Close to the singularity (eps = 1e-8): the rank is kept, the margin is under 100, and the
    warning names the matrix, the rank, the margin and the threshold; at eps = 1e-6 (margin a
    few hundred) there is no warning; at eps = 1e-10 the rank is dropped, again with a warning."""
    near = manipcli.analyze(serial(1e-8))
    assert near.analysis.margin < 100
    assert nonzero_dims(near) == GENERIC
    (warning,) = margin_warnings(near)
    closest = min(near.analysis.decisions, key=lambda d: d.margin)
    assert f"rank of {closest.label} decided as {closest.rank} with margin" in warning
    assert "may change with another tolerance" in warning
    fine = manipcli.analyze(serial(1e-6))
    assert 100 < fine.analysis.margin < 1e4 and not margin_warnings(fine)
    dropped = manipcli.analyze(serial(1e-10))
    assert nonzero_dims(dropped) == nonzero_dims(manipcli.analyze(serial(0.0)))
    assert margin_warnings(dropped)


def test_margin_and_warning_in_the_json(tmp_path):
    path = tmp_path / "near.yaml"
    path.write_text(__import__("yaml").safe_dump(serial(1e-8)))
    result = CliRunner().invoke(app, ["analyze", str(path), "--format", "json"])
    assert result.exit_code == 0, result.output
    doc = FZ._strict_json(result.stdout)
    rank = doc["rank"]
    assert rank["tol"] == DEFAULT_TOL and rank["margin"] < 100
    assert rank["margin"] == pytest.approx(min(d["margin"] for d in rank["decisions"] if d["margin"] is not None))
    assert all({"matrix", "rank", "smallest_kept", "largest_dropped", "margin"} <= set(d) for d in rank["decisions"])
    assert doc["warnings"] and all(f"{path}: warning: {w}" in result.stderr for w in doc["warnings"])


# --- the Stewart platform at Fichter's singularity --------------------------------------------


def test_stewart_at_fichters_singularity():
    """Platform turned by 90 deg: the leg lines are dependent. With the legs locked the platform
    can still move (indeterminacy = 6 leg spins + 1), one combination of leg forces puts no wrench
    on the platform (equilibrium_internal 1, a zero active force eigenvalue); one kinematic
    eigenvalue (of six) has become infinite, and is counted as such by R_pk."""
    generic = manipcli.analyze(M.stewart(M.stewart_fichter(math.radians(60.0))))
    assert nonzero_dims(generic) == {
        "dof": 12,
        "indeterminacy": 6,
        "coordinated": 6,
        "passive_free": 6,
        "all_coordinated": 6,
        "internal_forces": 12,
    }
    assert len(generic["kinematic"].eigenvalues) == 6
    r = manipcli.analyze(M.stewart(M.stewart_fichter(math.radians(90.0))))
    assert nonzero_dims(r) == {
        "dof": 12,
        "indeterminacy": 7,
        "coordinated": 5,
        "passive_free": 6,
        "passive_object_indeterminate": 1,
        "all_coordinated": 5,
        "internal_forces": 12,
        "equilibrium_internal": 1,
    }
    assert len(r["kinematic"].eigenvalues) == 5
    assert r["kinematic_passive"].infinite == 1
    assert r["active_force"].zero == 1
    # the sixth kinematic eigenvalue is lost here; next to it, it grows as 1/delta^2 (below)
    assert len(r.warnings) == 1 and "kinematic 5 against 6 (1 to infinity)" in r.warnings[0]
    assert r.analysis.lost["kinematic"] == (0, 1)


def test_stewart_near_fichters_singularity():
    """1e-5 deg away: six kinematic eigenvalues, the largest about 1e14 (it grows as 1/delta^2),
    and a warning: the decision that keeps it is within a factor 100 of the threshold."""
    lam = {}
    for delta in (1e-3, 1e-4):
        lam[delta] = manipcli.analyze(M.stewart(M.stewart_fichter(math.radians(90.0 - delta))))["kinematic"].eigenvalues
        assert len(lam[delta]) == 6
    assert lam[1e-4][0] / lam[1e-3][0] == pytest.approx(100.0, rel=1e-2)
    near = manipcli.analyze(M.stewart(M.stewart_fichter(math.radians(90.0 - 1e-5))))
    assert near.analysis.margin < 100 and margin_warnings(near)


# --- hyperstatic systems ----------------------------------------------------------------------


@pytest.mark.parametrize("n", [2, 3, 4])
def test_hyperstatic_parallelogram(n):
    """Extra cranks add self-stresses (hyperstatic n - 2): a warning, and force indices that
    leave them out: the same eigenvalues as the plain parallelogram, L^2 and 1/L^2 (the coupler
    translates at L w)."""
    r = manipcli.analyze(M.parallelogram(n, length=0.8))
    assert r.statics["hyperstatic"] == n - 2
    hyper = [w for w in r.warnings if "hyperstatic" in w]
    assert len(hyper) == (1 if n > 2 else 0)
    if n > 2:
        assert f"hyperstatic: {n - 2} contact force combination(s)" in hyper[0]
    assert r.mobility["dof"] == r.mobility["coordinated"] == 1
    for name in M.INDEX_NAMES:
        expected = 0.64 if name.startswith("kinematic") else 1 / 0.64
        assert r[name].eigenvalues == pytest.approx([expected], rel=1e-12), name
    assert r["passive_force"].infinite == 2
    assert r["active_force"].zero == 0


def test_limbs_without_joints_weld_the_object():
    """Every limb without joints, touching the object at its base: nothing moves, every
    combination of contact forces beyond the three that hold the object is hyperstatic."""
    mech = M.fivebar("a")
    for limb in mech["limbs"]:
        limb["joints"] = []
    for c in mech["contacts"]:
        c["link"] = 0
    r = manipcli.analyze(mech)
    assert r.mobility["dof"] == 0 and r.statics["hyperstatic"] == 3 and r.statics["structural"] == 6
    assert all(len(r[n].eigenvalues) == 0 for n in M.INDEX_NAMES)
    # every wrench on the object is resisted by the structure alone: infinite passive eigenvalues
    assert [r[n].infinite for n in M.INDEX_NAMES] == [0, 0, 3, 0, 0, 0]
    assert any("hyperstatic: 3" in w for w in r.warnings)


# --- no actuated, no passive joints, no contacts ----------------------------------------------


def test_no_actuated_joints():
    """Nothing is driven: no kinematic eigenvalue; the object's motions with the (absent)
    actuators locked are infinite eigenvalues of R_pk; every wrench the structure resists is an
    infinite passive force eigenvalue."""
    mech = M.fivebar("a")
    for limb in mech["limbs"]:
        for j in limb["joints"]:
            j["actuated"] = False
    r = manipcli.analyze(mech)
    assert r.mobility["redundancy"] == 0 and r.mobility["indeterminacy"] == r.mobility["dof"] == 2
    assert r.assembly.J_a.shape[1] == 0
    for name in M.INDEX_NAMES:
        assert len(r[name].eigenvalues) == 0, name
    assert r["kinematic_passive"].infinite == 2
    assert r["passive_force"].infinite == r.statics["structural"] == 1
    assert not r.warnings
    assert FZ._strict_json(r.to_json())["kinematic"]["eigenvalues"] == []


def test_no_passive_joints():
    """Every joint actuated: case c of the paper, the same numbers as specs/fivebar_c.yaml."""
    mech = M.fivebar("a")
    for limb in mech["limbs"]:
        for j in limb["joints"]:
            j["actuated"] = True
    r = manipcli.analyze(mech)
    c = manipcli.analyze(M.fivebar("c"))
    assert r.mobility == c.mobility and r.statics == c.statics
    for name in M.INDEX_NAMES:
        assert_allclose(r[name].eigenvalues, c[name].eigenvalues, rtol=1e-12, atol=1e-15, err_msg=name)
    assert r.assembly.J_p.shape[1] == 0


def test_no_contacts_is_an_input_error():
    mech = M.fivebar("a")
    mech["contacts"] = []
    with pytest.raises(InputError) as err:
        manipcli.analyze(mech)
    assert [(p.dotted, p.message) for p in err.value.problems] == [("contacts", "needs at least 1 item, got 0")]


# --- zero-length links ------------------------------------------------------------------------


def test_zero_length_links():
    """A link of length 0 makes two joints coincide: an exactly zero column or two equal ones,
    decided as a rank deficiency with no doubt (no warning). Closed forms (2R arm, hard finger at
    the tip, p = tip): L2 = 0: the second joint moves nothing, redundancy 1, kinematic L1^2;
    L1 = 0: both joints turn the tip about the same point, the optimal effort splits the rate,
    kinematic 2 L2^2; both 0: nothing moves the tip, two zero eigenvalues of R_ak."""
    r = manipcli.analyze(M.planar_2r(1.3, 0.0, 0.3, 0.5))
    assert r.mobility["redundancy"] == 1 and not r.warnings
    assert r["kinematic"].eigenvalues == pytest.approx([1.3**2], rel=1e-12)
    assert r["kinematic_active"].zero == 1
    r = manipcli.analyze(M.planar_2r(0.0, 0.7, 0.3, 0.5))
    assert r.mobility["redundancy"] == 1 and not r.warnings
    assert r["kinematic"].eigenvalues == pytest.approx([2 * 0.7**2], rel=1e-12)
    r = manipcli.analyze(M.planar_2r(0.0, 0.0, 0.3, 0.5))
    assert r.mobility["redundancy"] == 2 and not r.warnings
    assert len(r["kinematic"].eigenvalues) == 0
    assert list(r["kinematic_active"].eigenvalues) == [0.0, 0.0] and r["kinematic_active"].zero == 2
    assert r.assembly.length_scale == 1.0  # every point at p: the fallback unit


# --- length scales ----------------------------------------------------------------------------

SCALES = [1e-6, 1e-3, 1e3, 1e6]


def scale_mechanism(mech: M.Mech, s: float) -> M.Mech:
    """Every length times ``s``: DH ``a``, ``d`` (the variable of a prismatic joint and the
    offset of a revolute one), base positions and matrix translations, contact positions (link
    and world frames), the object's position. Directions and angles are unchanged."""
    out = M.copy_mech(mech)
    FZ.scale_lengths(out, s)
    return out


def unit_weights(mech: M.Mech, ell: float) -> dict[str, list]:
    """Weights that make every norm consistent in units with a length ``ell``:
    ``|u|^2 = |v|^2 + ell^2 |w|^2`` (length^2), ``|q|^2 = |q_rev|^2 + |q_pris / ell|^2``
    (dimensionless), ``Ww = Wu^-1``, ``Wtau = Wq^-1``."""
    planar = bool(mech.get("planar"))
    s = 2 if planar else 3
    d = 3 if planar else 6
    wu = [1.0] * s + [ell**2] * (d - s)
    prismatic = [j["type"] == "prismatic" for lb in mech["limbs"] for j in lb["joints"] if j["actuated"]]
    wq = [ell**-2 if p else 1.0 for p in prismatic]
    return {"Wu": wu, "Ww": [1 / v for v in wu], "Wq": wq, "Wtau": [1 / v for v in wq]}


def _with_weights(mech: M.Mech, weights: dict) -> M.Mech:
    out = M.copy_mech(mech)
    out["weights"] = {k: v for k, v in weights.items() if v}
    return out


def _scale_cases() -> dict[str, M.Mech]:
    rng = np.random.default_rng(3)
    spatial = [m for m in M.random_spatial_set(12, seed=4) if any(j["type"] == "prismatic" for lb in m["limbs"] for j in lb["joints"])]
    cases = {
        "fivebar_a": M.fivebar("a"),
        "fivebar_c": M.fivebar("c"),
        "stewart": M.stewart(),
        "serial_near": serial(1e-3),
        "random_spatial": spatial[0],
        "random_planar": M.random_planar(rng, weights=False),
    }
    for mech in cases.values():
        mech.pop("weights", None)
    return cases


SCALE_CASES = _scale_cases()
KINEMATIC = ("kinematic", "kinematic_active", "kinematic_passive")


@pytest.mark.parametrize("s", SCALES)
@pytest.mark.parametrize("name", list(SCALE_CASES))
def test_every_length_scaled(name, s):
    """The contract of unit-invariant rank decisions. With the weights of :func:`unit_weights`
    for a length ``ell`` (``ell0 = 1/sqrt(s)`` for the reference, ``ell0 s`` for the scaled
    mechanism, so that no weight spans more than a factor ``s``), the scaled mechanism has the same
    dimensions, decisions, margins and warnings, its kinematic eigenvalues are ``s^2`` times and its
    force eigenvalues ``s^-2`` times the reference ones."""
    mech = SCALE_CASES[name]
    ell0 = 1.0 / math.sqrt(s)
    ref = manipcli.analyze(_with_weights(mech, unit_weights(mech, ell0)))
    scaled = manipcli.analyze(_with_weights(scale_mechanism(mech, s), unit_weights(mech, ell0 * s)))
    assert scaled.mobility == ref.mobility and scaled.statics == ref.statics
    assert [d.rank for d in scaled.analysis.decisions] == [d.rank for d in ref.analysis.decisions]
    for a, b in zip(ref.analysis.decisions, scaled.analysis.decisions, strict=True):
        if min(a.margin, b.margin) < 1e5:  # (larger ones compare round-off with the threshold)
            assert b.margin == pytest.approx(a.margin, rel=1e-6), a.label
    assert len(scaled.warnings) == len(ref.warnings)
    for index in M.INDEX_NAMES:
        a, b = ref[index], scaled[index]
        assert (b.zero, b.infinite) == (a.zero, a.infinite), index
        power = 2 if index in KINEMATIC else -2
        expected = a.eigenvalues * s**power
        # (round-off: an absolute error of a few eps times the largest eigenvalue of the index)
        top = float(expected.max(initial=0.0))
        assert_allclose(b.eigenvalues, expected, rtol=1e-7, atol=1e-13 * top, err_msg=index)


@pytest.mark.parametrize("s", SCALES)
@pytest.mark.parametrize("name", list(SCALE_CASES))
def test_dimensions_do_not_depend_on_the_length_unit(name, s):
    """With the default (identity) weights too: only the eigenvalues mix units."""
    mech = SCALE_CASES[name]
    ref = manipcli.analyze(mech)
    scaled = manipcli.analyze(scale_mechanism(mech, s))
    assert scaled.mobility == ref.mobility and scaled.statics == ref.statics
    assert [d.rank for d in scaled.analysis.decisions] == [d.rank for d in ref.analysis.decisions]
    for index in M.INDEX_NAMES:
        assert (scaled[index].zero, scaled[index].infinite) == (ref[index].zero, ref[index].infinite)
        assert len(scaled[index].eigenvalues) == len(ref[index].eigenvalues)


@pytest.mark.parametrize("s", [1e-9, 1e9])
@pytest.mark.parametrize("name", ["fivebar_a", "stewart"])
def test_identity_weights_far_from_unit_lengths(name, s):
    """Identity weights add linear and angular components in one norm; in a file whose lengths
    are far from 1 the eigenvalues then span more decades than double precision holds. The
    analysis must not print the ones round-off has destroyed as if they were numbers: an
    eigenvalue listed as 0 must be counted in ``zero``, one below 1e-13 times the largest of its
    index, or coincident indices that disagree (active / passive / eq. 17), need a warning."""
    r = manipcli.analyze(scale_mechanism(SCALE_CASES[name], s))
    doc = FZ._strict_json(r.to_json())
    assert FZ._judge_analysis(doc, warned=bool(r.warnings)) is None


# --- weights ----------------------------------------------------------------------------------


def _rotated_weight(ratio: float, seed: int = 0) -> list:
    Q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return M.plain(Q @ np.diag([1.0, 0.5, ratio]) @ Q.T)


@pytest.mark.parametrize("ratio", [1e-6, 1e-9, 1e-11])
def test_nearly_singular_weight_matrices_are_accurate(ratio):
    """A full weight whose eigenvalues span up to 1e11 is accepted, and the eigenvalues are those
    of the Gram matrices built by brute force (tests/test_bruteforce.py) to the accuracy that its
    conditioning leaves (about 1e-16 times the ratio of its extreme eigenvalues); when that
    leaves fewer than 8 digits, a warning says how many."""
    mech = M.fivebar("c")
    W = np.array(_rotated_weight(ratio))
    mech["weights"] = {"Wu": M.plain(W), "Ww": M.plain(np.linalg.inv(W))}
    r = manipcli.analyze(mech)
    assert all("ill-conditioned" in w for w in r.warnings), r.warnings
    assert bool(r.warnings) == (ratio < 1e-8)
    ratios = BF.ratios(r.assembly.J_a, r.assembly.J_p, r.assembly.G, M.weights_of(mech))
    for name in ("kinematic", "active_force"):
        A, D = ratios[name].grams()
        expected = BF.pencil(A, D, ratios[name].zero, ratios[name].infinite)
        rtol = max(1e-9, 1e-4 * 1e-11 / ratio) if ratio < 1e-6 else 1e-9
        assert_allclose(r[name].eigenvalues, expected, rtol=rtol, atol=1e-12 * expected.max(), err_msg=name)


@pytest.mark.parametrize(
    ("weights", "message"),
    [
        ({"Wu": _rotated_weight(1e-13)}, "numerically singular: its eigenvalues run from"),
        ({"Wq": [1e-16, 1.0, 1.0, 1.0, 1.0]}, "numerically singular: its entries run from"),
        ({"Wu": 1e-13}, "a scalar weight must be at least 1e-12"),
        ({"Wtau": [1e-13] * 5}, "every diagonal weight must be at least 1e-12"),
        ({"Ww": M.plain(1e-13 * np.eye(3))}, "smallest eigenvalue of a weight matrix must be at least 1e-12"),
        ({"Wq": 5e-324}, "a scalar weight must be at least 1e-12"),
        ({"Wu": 1e13}, "too large"),
    ],
)
def test_weights_out_of_range_are_refused(weights, message):
    """A weight nearly singular in itself (ratio of eigenvalues under 1e-12, or of diagonal
    entries under 1e-15), or smaller than 1e-12 or larger than 1e12: with Wu = 1e12 and
    Wq = 1e-300 the eigenvalues overflowed to NaN (JSON null) before these bounds."""
    mech = M.fivebar("c")
    mech["weights"] = weights
    with pytest.raises(InputError) as err:
        manipcli.analyze(mech)
    assert any(message in p.message for p in err.value.problems), err.value


def test_diagonal_weights_may_span_fifteen_decades():
    """A diagonal weight's Cholesky factor is exact, so it may span 1e15 (docs/conventions.md);
    the eigenvalues are then those of the brute-force Gram matrices."""
    mech = M.fivebar("c")
    mech["weights"] = {"Wu": [1.0, 1e-3, 1e-12], "Wq": [1e3] + [1.0] * 4}
    r = manipcli.analyze(mech)
    ratios = BF.ratios(r.assembly.J_a, r.assembly.J_p, r.assembly.G, M.weights_of(mech))
    A, D = ratios["kinematic"].grams()
    assert_allclose(r["kinematic"].eigenvalues, BF.pencil(A, D, 0, 0), rtol=1e-6)


@pytest.mark.parametrize("value", ["1e-101", "-1e-120", "5e-324"])
def test_numbers_too_small_are_refused(value):
    """Lengths of 1e-160 square to 0 (the characteristic length underflowed, and the rank
    decisions went back to units in which every length is 0: wrong dimensions, no warning); a
    number other than 0 must be at least 1e-100 in magnitude."""
    text = (FZ.SPECS / "fivebar_a.yaml").read_text().replace("a: 1.092033", f"a: {value}")
    with pytest.raises(InputError) as err:
        manipcli.load_text(text)
    assert [p.dotted for p in err.value.problems] == ["limbs[0].joints[0].a"]
    assert "is too small: a number must be 0 or at least 1e-100 in magnitude" in err.value.problems[0].message


# --- a reference point far from the mechanism -------------------------------------------------


def claimed_digits(r, index: str) -> int | None:
    """The significant digits an ill-conditioning warning of ``index`` promises (None: none)."""
    found = [re.search(r"about (\d+) significant digits", w) for w in r.warnings if w.startswith(f"{index}:")]
    digits = [int(m.group(1)) for m in found if m]
    return min(digits) if digits else None


@pytest.mark.parametrize("x", [100.0, 1000.0, 2292.136513717858])
def test_reference_point_far_from_the_mechanism(x):
    """A 4R arm of about 3 units with the object's reference point ``x`` away (found by the
    fuzzer: ``tests/fuzz_corpus/arm-far-reference-point.yaml``). Every eigenvalue of every index
    agrees with the brute-force Gram matrices (computed in the file's units) to 1e-6, plus 1e-13
    of the largest for round-off; or a warning says the index keeps only N digits, and then it
    keeps them (to a factor 10). (Measured before the warning existed: the swapped pencil of
    ``kinematic_passive`` was off by 2e-8 at x = 100, 2e-4 at 1000, 5e-3 at 2292.)"""
    mech = M.planar_arm([1.0, 0.8, 0.6, 0.5], [0.3, 0.5, -0.4, 0.7], contact="hard_finger")
    mech["object"]["position"][0] = x
    r = manipcli.analyze(mech)
    ratios = BF.ratios(r.assembly.J_a, r.assembly.J_p, r.assembly.G, M.weights_of(mech))
    for name, ratio in ratios.items():
        A, D = ratio.grams()
        expected = BF.pencil(A, D, ratio.zero, ratio.infinite)
        top = float(expected.max(initial=0.0))
        digits = claimed_digits(r, name)
        rtol = 1e-6 if digits is None else 10.0 ** (1 - digits)
        assert_allclose(r[name].eigenvalues, expected, rtol=rtol, atol=1e-13 * top, err_msg=f"{name} ({digits} digits)")


# --- dimensions do not depend on where the reference point is ----------------------------------

FAR = [2.0, 100.0, -3.7e4, 1e8, 1e11, -9.9e11]  # inside the input limit of ±1e12


def dimensions(r) -> tuple:
    return tuple(sorted(r.mobility.items())), tuple(sorted(r.statics.items())), tuple(
        (name, len(r[name].eigenvalues), r[name].zero, r[name].infinite) for name in INDEX_NAMES
    )


def moved(mech: dict, x: float, axis: int = 0) -> dict:
    out = copy.deepcopy(mech)
    position = list(out["object"]["position"]) + [0.0] * (3 - len(out["object"]["position"]))
    position[axis] = x
    if out.get("planar"):
        position = position[:2]
    out["object"]["position"] = position
    return out


def test_the_issues_five_bar_with_p_far_away():
    """``fivebar_a.yaml`` with only ``object.position`` moved to x = 1e11: dof 2, hyperstatic 0,
    two kinematic eigenvalues (before, the decisions were made about p: dof 4, hyperstatic 2)."""
    mech = yaml.safe_load((SPECS / "fivebar_a.yaml").read_text())
    near = manipcli.analyze(mech)
    far = manipcli.analyze(moved(mech, 1e11))
    assert far.mobility["dof"] == 2 and far.statics["hyperstatic"] == 0
    assert len(far["kinematic"].eigenvalues) == 2
    assert dimensions(far) == dimensions(near)
    assert far.analysis.scale == pytest.approx(near.analysis.scale, rel=1e-12)  # the decisions are the same ones


@pytest.mark.parametrize("i", range(60))
def test_moving_the_reference_point_changes_no_dimension(i):
    """Random mechanisms (planar and spatial, every contact type) with ``p`` moved along each
    axis as far as the input allows: the same dimensions, counts of eigenvalues, zero and
    infinite ones, and the same rank decisions (the singular values they were made on)."""
    mech = M.random_mechanism_set(60, seed=11)[i]
    ref = manipcli.analyze(mech)
    for axis in (0, 1) if mech.get("planar") else (0, 1, 2):
        for x in FAR:
            r = manipcli.analyze(moved(mech, x, axis))
            assert dimensions(r) == dimensions(ref), (axis, x)
            for a, b in zip(r.analysis.decisions, ref.analysis.decisions, strict=True):
                assert a.rank == b.rank and a.label == b.label


def test_eigenvalues_follow_the_reference_point():
    """What does depend on p does so as it must: the kinematic eigenvalues of the five-bar with
    p moved are those of the twist at the new point, u_p = A u_c, computed here from the
    file's assembly at the new p by brute force."""
    mech = yaml.safe_load((SPECS / "fivebar_a.yaml").read_text())
    for x in (0.3, 5.0, 40.0):
        m = moved(mech, x)
        r = manipcli.analyze(m)
        ratios = BF.ratios(r.assembly.J_a, r.assembly.J_p, r.assembly.G, M.weights_of(m))
        A, D = ratios["kinematic"].grams()
        expected = BF.pencil(A, D, ratios["kinematic"].zero, ratios["kinematic"].infinite)
        assert_allclose(r["kinematic"].eigenvalues, expected, rtol=1e-8)


def test_the_analysis_and_the_closure_run_blas_on_one_thread(monkeypatch):
    """The matrices are small: BLAS runs on one thread inside the analysis and the closure
    (a second one doubled the time of a 16-finger hand), and the process's setting is back
    afterwards."""
    import threadpoolctl

    from manipcli import analysis, closure

    def blas_threads() -> set[int]:
        return {i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"}

    before = blas_threads()
    seen: list[set[int]] = []
    for module, name in ((analysis, "_analyze"), (closure.Closure, "solve")):
        real = getattr(module, name)

        def spy(*args, _real=real, **kwargs):
            seen.append(blas_threads())
            return _real(*args, **kwargs)

        monkeypatch.setattr(module, name, spy)
    from manipcli.sweep import Sweep, Vary

    manipcli.analyze(SPECS / "fivebar_a.yaml")
    sw = Sweep(manipcli.load(SPECS / "fivebar_a.yaml"), [Vary("j1", 0.5, 0.6, 3)])
    list(sw.points())
    assert seen and all(s == {1} for s in seen)
    assert blas_threads() == before
