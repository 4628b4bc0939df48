"""Indices against closed forms derived by hand (not from ``r.assembly``), and duality.

* planar 2R arm, hard finger at the tip, ``p`` = tip: trace and determinant of ``J_v J_v^T``;
* Stewart platform: leg-rate Jacobian ``J_inv`` rows ``[n_i^T, ((a_i - p) x n_i)^T]``;
* redundant planar 4R welded to the object: the 3x4 Jacobian of the object twist at ``p``;
* five-bar with random SPD weights and their inverses: the duality of section 4.3;
* the constraint ``[J  -G^T]`` against an assembly written from math.md (``mechanisms.py``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
from numpy.testing import assert_allclose

import manipcli

import mechanisms as M

# --- planar 2R arm with a hard finger at the tip ---------------------------------------------

L1, L2 = 1.1, 0.7


@pytest.mark.parametrize("q2", [math.pi / 2, 2.2, -1.0, 0.4, 1e-2, 1e-3, math.pi - 1e-3])
def test_planar_2r_kinematic_trace_and_determinant(q2):
    q1 = 0.35
    r = manipcli.analyze(M.planar_2r(L1, L2, q1, q2))
    lam = r["kinematic"].eigenvalues
    assert len(lam) == 2 and r["kinematic"].zero == 0 and r["kinematic"].infinite == 0
    trace = L1**2 + 2 * L2**2 + 2 * L1 * L2 * math.cos(q2)
    det = (L1 * L2 * math.sin(q2)) ** 2
    assert lam.sum() == pytest.approx(trace, rel=1e-12)
    assert lam.prod() == pytest.approx(det, rel=1e-9)
    # active force ellipsoid of the tip force: the inverse, trace/det and 1/det
    f = r["active_force"].eigenvalues
    assert f.sum() == pytest.approx(trace / det, rel=1e-9)
    assert f.prod() == pytest.approx(1 / det, rel=1e-9)
    # R_ak: no redundancy, so no zero; R_pk: the free spin is one infinite eigenvalue
    assert_allclose(r["kinematic_active"].eigenvalues, lam, rtol=1e-10)
    # (R_pk is solved as the swapped pencil, whose error grows with lambda_max / lambda_min,
    # about 2e7 at q2 = 1e-3: hence 1e-8 here)
    assert r["kinematic_passive"].infinite == 1
    assert_allclose(r["kinematic_passive"].eigenvalues, lam, rtol=1e-8)


def test_planar_2r_directions_are_tip_velocities():
    """Eq. (10): each principal twist is the tip velocity J_v q_dot of its unit joint velocity,
    with no rotation (the worst case over the free spin removes it)."""
    q1, q2 = 0.35, 1.3
    r = manipcli.analyze(M.planar_2r(L1, L2, q1, q2))
    s1, c1 = math.sin(q1), math.cos(q1)
    s12, c12 = math.sin(q1 + q2), math.cos(q1 + q2)
    J_v = np.array([[-L1 * s1 - L2 * s12, -L2 * s12], [L1 * c1 + L2 * c12, L2 * c12]])
    ix = r["kinematic"]
    for lam, task, joint in zip(ix.eigenvalues, ix.task, ix.joint, strict=True):
        assert np.linalg.norm(joint) == pytest.approx(1.0, rel=1e-10)
        assert_allclose(task[:2], J_v @ joint, atol=1e-10)
        assert abs(task[2]) < 1e-10
        assert task @ task == pytest.approx(lam, rel=1e-10)


def test_planar_2r_counts():
    """The planar hard finger transmits no moment and p is the contact point, so with every joint
    locked the object still spins about p: object_free = indeterminacy = 1. With no passive joint
    and a regular arm there is no redundancy; the other two object freedoms (x, y) follow the two
    actuators (actuated-object coordinated = 2). Contact forces: 2 rows, G = [I; 0] has no kernel."""
    r = manipcli.analyze(M.planar_2r(L1, L2, 0.35, 1.3))
    assert r.mobility == {
        "dof": 3,
        "redundancy": 0,
        "indeterminacy": 1,
        "coordinated": 2,
        "passive_free": 0,
        "object_free": 1,
        "passive_object_indeterminate": 0,
        "actuated_passive_coordinated": 0,
        "all_coordinated": 0,
        "coordinated_overlap": 0,
        "actuated_object_coordinated": 2,
    }
    assert r.statics == {"internal_forces": 0, "equilibrium_internal": 0, "structural": 0, "hyperstatic": 0}


# --- Stewart platform --------------------------------------------------------------------------


def stewart_J_inv(g) -> np.ndarray:
    """Leg rates l_dot = J_inv [v; w]: rows [n_i^T, ((a_i - p) x n_i)^T]."""
    rows = []
    for a, b in zip(g["a"], g["b"], strict=True):
        n = (a - b) / np.linalg.norm(a - b)
        rows.append(np.concatenate([n, np.cross(a - g["p"], n)]))
    return np.array(rows)


def test_stewart_builder_reaches_the_platform_points():
    g = M.stewart_geometry()
    mech = M.stewart(g)
    for i, contact in enumerate(mech["contacts"]):
        point, _, _ = M.contact_frame(mech, contact)
        assert_allclose(point, g["a"][i], atol=1e-12)


def test_stewart_identity_weights():
    g = M.stewart_geometry()
    r = manipcli.analyze(M.stewart(g))
    J = stewart_J_inv(g)
    assert np.linalg.cond(J) < 1e3  # a generic, regular pose
    kin = np.sort(np.linalg.eigvalsh(np.linalg.inv(J.T @ J)))[::-1]
    force = np.sort(np.linalg.eigvalsh(J.T @ J))[::-1]  # w = J^T f, tau = -f
    for name in ("kinematic", "kinematic_active", "kinematic_passive"):
        ix = r[name]
        assert (ix.zero, ix.infinite) == (0, 0), name
        assert_allclose(ix.eigenvalues, kin, rtol=1e-9, err_msg=name)
    for name in ("active_force", "passive_force", "force_worst_optimized"):
        ix = r[name]
        assert (ix.zero, ix.infinite) == (0, 0), name
        assert_allclose(ix.eigenvalues, force, rtol=1e-9, err_msg=name)


def test_stewart_counts():
    """By hand: 18 contact rows (6 spherical x 3), 6 + 18 joints, d = 6.

    The legs are two-force members: locked actuators make the platform rigid (J_inv regular) except
    for the 6 leg spins about their own axes (axis 3 passes through a_i): indeterminacy =
    passive_free = 6, nothing else indeterminate. [J_a J_p -G^T] has full row rank 18, so dof = 30 -
    18 = 12, coordinated = 12 - 0 - 6 = 6, and all 6 need every joint and the platform (locking the
    platform locks the legs, locking the passive joints locks the legs' directions).
    Statics: T = ker J_p^T is the 6 axial leg forces; no combination of them is free of wrench
    (J_inv regular) or of actuator force; ker G has 18 - 6 = 12 internal forces."""
    r = manipcli.analyze(M.stewart())
    assert r.mobility == {
        "dof": 12,
        "redundancy": 0,
        "indeterminacy": 6,
        "coordinated": 6,
        "passive_free": 6,
        "object_free": 0,
        "passive_object_indeterminate": 0,
        "actuated_passive_coordinated": 0,
        "all_coordinated": 6,
        "coordinated_overlap": 0,
        "actuated_object_coordinated": 0,
    }
    assert r.statics == {"internal_forces": 12, "equilibrium_internal": 0, "structural": 0, "hyperstatic": 0}


def test_stewart_weighted():
    """With weights: u^T Wu u / l^T Wq l with l = J_inv u, and f^T J Ww J^T f / f^T Wtau f."""
    rng = np.random.default_rng(0)
    g = M.stewart_geometry()
    mech = M.stewart(g)
    mech["weights"] = M.random_weights(rng, mech)
    W = M.weights_of(mech)
    r = manipcli.analyze(mech)
    J = stewart_J_inv(g)
    kin = scipy.linalg.eigh(W["Wu"], J.T @ W["Wq"] @ J, eigvals_only=True)[::-1]
    force = scipy.linalg.eigh(J @ W["Ww"] @ J.T, W["Wtau"], eigvals_only=True)[::-1]
    for name in ("kinematic", "kinematic_active", "kinematic_passive"):
        assert_allclose(r[name].eigenvalues, kin, rtol=1e-9, err_msg=name)
    for name in ("active_force", "passive_force", "force_worst_optimized"):
        assert_allclose(r[name].eigenvalues, force, rtol=1e-9, err_msg=name)


# --- redundant planar 4R welded to the object --------------------------------------------------

LENGTHS = [1.0, 0.8, 0.6, 0.5]
ANGLES = [0.3, 0.5, -0.4, 0.7]
BASE = (0.2, -0.1)
OFFSET = (0.3, -0.2)


def planar_object_jacobian() -> np.ndarray:
    """Object twist [v_p; w] at p = tip + OFFSET per joint rate: column j is [Z x (p - o_j); 1]."""
    origins = [np.array(BASE, dtype=float)]
    phi = 0.0
    for L, q in zip(LENGTHS, ANGLES, strict=True):
        phi += q
        origins.append(origins[-1] + L * np.array([math.cos(phi), math.sin(phi)]))
    p = origins[-1] + np.array(OFFSET)
    cols = [[-(p[1] - o[1]), p[0] - o[0], 1.0] for o in origins[:-1]]
    return np.array(cols).T


def test_redundant_4r_identity_weights():
    r = manipcli.analyze(M.planar_arm(LENGTHS, ANGLES, base=BASE, offset=OFFSET))
    J = planar_object_jacobian()
    assert r.mobility["redundancy"] == 1
    kin = np.sort(np.linalg.eigvalsh(J @ J.T))[::-1]
    assert_allclose(r["kinematic"].eigenvalues, kin, rtol=1e-10)
    ak = r["kinematic_active"]
    assert ak.zero == r.mobility["redundancy"] == 1 and ak.infinite == 0
    assert_allclose(ak.eigenvalues[:3], kin, rtol=1e-10)
    assert np.all(ak.eigenvalues[3:] == 0.0) and len(ak.eigenvalues) == 4
    assert_allclose(r["kinematic_passive"].eigenvalues, kin, rtol=1e-10)
    # the minimum-norm joint rate of each principal twist: joint = J^+ task
    ix = r["kinematic"]
    for task, joint in zip(ix.task, ix.joint, strict=True):
        assert_allclose(joint, np.linalg.pinv(J) @ task, atol=1e-10)


def test_redundant_4r_weighted():
    """min_{J q = u} |q|^2_Wq = u^T (J Wq^-1 J^T)^-1 u, so R is the pencil (Wu, (J Wq^-1 J^T)^-1);
    R_ak is (J^T Wu J, Wq), with one zero eigenvalue (the self-motion)."""
    rng = np.random.default_rng(0)
    mech = M.planar_arm(LENGTHS, ANGLES, base=BASE, offset=OFFSET)
    mech["weights"] = M.random_weights(rng, mech)
    W = M.weights_of(mech)
    r = manipcli.analyze(mech)
    J = planar_object_jacobian()
    B = np.linalg.inv(J @ np.linalg.inv(W["Wq"]) @ J.T)
    kin = scipy.linalg.eigh(W["Wu"], B, eigvals_only=True)[::-1]
    assert_allclose(r["kinematic"].eigenvalues, kin, rtol=1e-9)
    ak = scipy.linalg.eigh(J.T @ W["Wu"] @ J, W["Wq"], eigvals_only=True)[::-1]
    assert r["kinematic_active"].zero == 1
    assert_allclose(r["kinematic_active"].eigenvalues[:3], ak[:3], rtol=1e-9)
    assert abs(ak[3]) < 1e-12 * ak[0]


def test_redundant_4r_counts():
    """Welded: the object moves with link 4 (3 rows, rank 3 of 4 joints): dof 4, one self-motion;
    every coordinated motion involves only actuators and object. G is 3x3 regular: no internal
    force; J^T (4x3) has full column rank: no structural force."""
    r = manipcli.analyze(M.planar_arm(LENGTHS, ANGLES, base=BASE, offset=OFFSET))
    assert r.mobility == {
        "dof": 4,
        "redundancy": 1,
        "indeterminacy": 0,
        "coordinated": 3,
        "passive_free": 0,
        "object_free": 0,
        "passive_object_indeterminate": 0,
        "actuated_passive_coordinated": 0,
        "all_coordinated": 0,
        "coordinated_overlap": 0,
        "actuated_object_coordinated": 3,
    }
    assert r.statics == {"internal_forces": 0, "equilibrium_internal": 0, "structural": 0, "hyperstatic": 0}


# --- duality with non-identity weights (section 4.3) -------------------------------------------


def _spd_pair(rng, n):
    W = M.random_spd(rng, n)
    V = np.linalg.inv(W)
    return M.plain(W), M.plain(0.5 * (V + V.T))


@pytest.mark.parametrize("case", "abc")
def test_fivebar_duality_with_inverse_weights(case):
    """With Ww = Wu^-1 and Wtau = Wq^-1, eq. (17) is the inverse of eq. (9); and in any case the
    non-zero active, the finite passive and the eq. (17) eigenvalues coincide."""
    rng = np.random.default_rng(0)
    mech = M.fivebar(case)
    q_a = len(M.actuated_names(mech))
    Wu, Ww = _spd_pair(rng, 3)
    Wq, Wtau = _spd_pair(rng, q_a)
    mech["weights"] = {"Wu": Wu, "Wq": Wq, "Ww": Ww, "Wtau": Wtau}
    r = manipcli.analyze(mech)
    kin = r["kinematic"].eigenvalues
    worst = r["force_worst_optimized"].eigenvalues
    assert len(kin) == 2
    assert_allclose(np.sort(worst), np.sort(1.0 / kin), rtol=1e-9)
    active = r["active_force"].eigenvalues
    assert r["active_force"].zero == (3 if case == "c" else 0)
    assert_allclose(active[active > 0], worst, rtol=1e-9)
    assert r["passive_force"].infinite == 1
    assert_allclose(r["passive_force"].eigenvalues, worst, rtol=1e-9)
    # the identity-weight values differ: the weights do enter
    plain = manipcli.analyze(M.fivebar(case))["kinematic"].eigenvalues
    assert not np.allclose(plain, kin, rtol=1e-3)


@pytest.mark.parametrize("case", "abc")
def test_fivebar_force_indices_agree_with_unrelated_weights(case):
    rng = np.random.default_rng(1)
    mech = M.fivebar(case)
    mech["weights"] = M.random_weights(rng, mech)
    r = manipcli.analyze(mech)
    worst = r["force_worst_optimized"].eigenvalues
    active = r["active_force"].eigenvalues
    assert_allclose(active[active > 0], worst, rtol=1e-9)
    assert_allclose(r["passive_force"].eigenvalues, worst, rtol=1e-9)


# --- the constraint itself, against a hand assembly --------------------------------------------


def _row_space(A: np.ndarray) -> np.ndarray:
    U, s, Vt = np.linalg.svd(A, full_matrices=False)
    return Vt[s > 1e-9 * max(1.0, s[0])]


CONSTRAINT_CASES = {
    "fivebar_a": M.fivebar("a"),
    "planar_2r": M.planar_2r(L1, L2, 0.35, 1.3),
    "redundant_4r": M.planar_arm(LENGTHS, ANGLES, base=BASE, offset=OFFSET),
    "stewart": M.stewart(),
    "two_finger_points": M.two_finger_point_grasp(passive_tip=True),
    **{f"random_spatial_{i}": m for i, m in enumerate(M.random_spatial_set(16, seed=1))},
    **{f"random_planar_{i}": m for i, m in enumerate(M.random_planar_set(16, seed=1))},
}


@pytest.mark.parametrize("name", list(CONSTRAINT_CASES))
def test_constraint_rows_match_a_hand_assembly(name):
    """[J_a J_p -G^T] spans the rows of the constraints written from math.md's table (every contact
    type, both DH conventions, prismatic joints, link and world frames), with as many rows."""
    mech = CONSTRAINT_CASES[name]
    asm = manipcli.analyze(mech).assembly
    Cq, Cu, act = M.reference_constraint(mech)
    ref = np.hstack([Cq[:, act], Cq[:, ~act], Cu])
    got = np.hstack([asm.J_a, asm.J_p, -asm.G.T])
    assert got.shape == ref.shape
    R_ref, R_got = _row_space(ref), _row_space(got)
    assert R_ref.shape == R_got.shape
    assert_allclose(R_got.T @ R_got, R_ref.T @ R_ref, atol=1e-9)


def test_random_sets_cover_every_contact_type():
    kinds = {c["type"] for m in CONSTRAINT_CASES.values() for c in m["contacts"]}
    assert kinds == set(M.CONTACT_TYPES)
    planar_kinds = {c["type"] for m in CONSTRAINT_CASES.values() if m.get("planar") for c in m["contacts"]}
    assert planar_kinds == set(M.CONTACT_TYPES)
    joints = [
        (m.get("planar", False), j["type"])
        for m in CONSTRAINT_CASES.values()
        for lb in m["limbs"]
        for j in lb["joints"]
    ]
    assert (True, "prismatic") in joints and (False, "prismatic") in joints
    conventions = {lb.get("convention", "standard") for m in CONSTRAINT_CASES.values() for lb in m["limbs"]}
    assert conventions == {"standard", "modified"}
