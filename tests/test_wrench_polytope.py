"""The wrench polytope under friction and torque limits (manipcli.friction.wrench_polytope,
docs/closure.md): against a linear program of its definition written here, and a hand
calculation of a quadruped's vertical load capacity."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose
from scipy.optimize import linprog

import manipcli
from manipcli.polytope import support

from conftest import SPECS

R = 0.062  # the disc's radius
P = np.array([0.0, 0.341481])  # its centre


def disc_file(mu: float, limits: list[float], *, stretched: bool = False) -> dict:
    """The antipodal disc of specs/disc_antipodal.yaml with friction ``mu`` and the torque limits
    ``limits`` (l1, l2, r1, r2); ``stretched``: each finger straight along the normal instead."""
    mech = yaml.safe_load((SPECS / "disc_antipodal.yaml").read_text())
    for joint, limit in zip([*mech["limbs"][0]["joints"], *mech["limbs"][1]["joints"]], limits, strict=True):
        joint["torque_limit"] = limit
    for c in mech["contacts"]:
        c["friction"] = mu
    if stretched:  # the bases on the normals' line, the links along it
        mech["limbs"][0]["base"]["position"] = [-0.062 - 0.45, 0.341481]
        mech["limbs"][1]["base"]["position"] = [0.062 + 0.45, 0.341481]
        for j, theta in zip(mech["limbs"][0]["joints"], [0, 0], strict=True):
            j["theta"] = theta
        for j, theta in zip(mech["limbs"][1]["joints"], [180, 0], strict=True):
            j["theta"] = theta
    del mech["object"]["load"]
    return mech


def finger_jacobian(base, thetas_deg, point, lengths=(0.25, 0.2)):
    """The planar 2R finger's velocity at ``point`` (its contact) per joint rate, by hand:
    z x (point - joint); and its tip."""
    th = np.cumsum(np.radians(thetas_deg))
    joints = [np.asarray(base, float), np.asarray(base, float) + lengths[0] * np.array([math.cos(th[0]), math.sin(th[0])])]
    tip = joints[1] + lengths[1] * np.array([math.cos(th[1]), math.sin(th[1])])
    return np.array([[-(point - j)[1], (point - j)[0]] for j in joints]).T, tip


def definition_support(d, mu, limits, J, normals, G):
    """max d . w over {w = -G t : t_i in the cone about normal n_i, |(J^T t)_j| <= limit_j}, an
    LP over the contact forces t (x, y per contact) with the cone as its inequalities."""
    A, b = [], []
    for i, n in enumerate(normals):
        e = np.array([-n[1], n[0]])
        for row in (-n, e - mu * n, -e - mu * n):  # n.f >= 0, |e.f| <= mu n.f
            r = np.zeros(2 * len(normals))
            r[2 * i:2 * i + 2] = row
            A.append(r)
            b.append(0.0)
    JT = J.T
    A = np.vstack([np.array(A), JT, -JT])
    b = np.concatenate([b, limits, limits])
    res = linprog(np.asarray(d) @ G, A_ub=A, b_ub=b, bounds=[(None, None)] * G.shape[1], method="highs")
    assert res.status == 0
    return -res.fun


def disc_by_hand():
    JL, tipL = finger_jacobian((-0.3, 0.0), (75, -45), P + [-R, 0])
    JR, tipR = finger_jacobian((0.3, 0.0), (105, 45), P + [R, 0])
    assert_allclose(tipL, P + [-R, 0], atol=1e-4)  # the file's contacts, at the tips to 0.1 mm
    assert_allclose(tipR, P + [R, 0], atol=1e-4)
    J = np.zeros((4, 4))
    J[:2, :2], J[2:, 2:] = JL, JR
    G = np.array([[1, 0, 1, 0], [0, 1, 0, 1], [0, -R, 0, R]], dtype=float)  # moments about the centre
    return J, G, [np.array([1.0, 0.0]), np.array([-1.0, 0.0])]


@pytest.mark.parametrize("mu", [0.3, 1.0])
@pytest.mark.parametrize("seed", [0, 1])
def test_the_antipodal_disc_wrench_polytope_has_the_support_of_its_definition(mu, seed):
    rng = np.random.default_rng(seed)
    limits = rng.uniform(0.5, 2.0, 4).round(3).tolist()
    r = manipcli.analyze(disc_file(mu, limits), polytopes=True)
    poly = r.wrench_polytope
    J, G, normals = disc_by_hand()
    # the package's matrices are the hand ones (J up to the sign of t, which symmetric limits ignore)
    assert_allclose(r.assembly.G, G, atol=1e-6)
    assert_allclose(np.abs(r.assembly.J_a), np.abs(J), atol=1e-5)
    assert poly.dimension == 3 and poly.unbounded.size == 0 and poly.volume > 0
    for d in [*rng.normal(size=(40, 3)), *np.eye(3), *-np.eye(3)]:
        want = definition_support(d, mu, np.array(limits), J, normals, G)
        assert support(poly, d) == pytest.approx(want, rel=1e-6, abs=1e-9)
    # each halfspace supports it: no feasible load beyond a facet
    for h in poly.halfspaces:
        assert definition_support(h[:3], mu, np.array(limits), J, normals, G) == pytest.approx(h[3], rel=1e-6, abs=1e-9)
    # the JSON carries it under its own key, as the force polytope's
    out = r.to_dict()["wrench_polytope"]
    assert out["task_labels"] == ["fx", "fy", "mz"] and len(out["vertices"]) == len(poly.vertices)
    assert out["volume"] == pytest.approx(poly.volume)


def test_the_wrench_polytope_is_there_only_when_asked_with_friction_and_torque_limits():
    mech = disc_file(1.0, [1, 1, 1, 1])
    assert "wrench_polytope" not in manipcli.analyze(mech).to_dict()  # not asked
    assert "wrench_polytope" not in manipcli.analyze(SPECS / "disc_antipodal.yaml", polytopes=True).to_dict()  # no limits
    assert "wrench_polytope" not in manipcli.analyze(SPECS / "fivebar_a_limits.yaml", polytopes=True).to_dict()  # no friction
    del mech["limbs"][0]["joints"][0]["torque_limit"]
    assert "wrench_polytope" not in manipcli.analyze(mech, polytopes=True).to_dict()  # a limit missing


def test_a_stretched_finger_bears_its_normal_force_without_torque_and_the_polytope_says_so():
    r = manipcli.analyze(disc_file(0.5, [1, 1, 1, 1], stretched=True), polytopes=True)
    out = r.to_dict()["wrench_polytope"]
    assert "not_computed" in out and "bears forces without bound within the torque limits" in out["not_computed"]
    assert "closure" in r.to_dict()  # the rest of the analysis stands


def quadruped(mu: float, limit: float) -> dict:
    mech = yaml.safe_load((SPECS / "quadruped_standing.yaml").read_text())
    for limb in mech["limbs"]:
        for j in limb["joints"]:
            if j.get("actuated"):
                j["torque_limit"] = limit
    for c in mech["contacts"]:
        c["friction"] = mu
    return mech


def test_the_quadrupeds_vertical_load_capacity_without_friction_is_its_knees_by_hand():
    # frictionless feet press straight down; a foot's force f loads its knee by f times the foot's
    # horizontal distance from the knee axis, 0.16 sin 0.8 (the shank), its abduction by f 0.06
    # (the hip's sideways offset), its hip flexion not at all (the foot under the hip): each foot
    # bears at most min(1 / (0.16 sin 0.8), 1 / 0.06) with 1 N m limits, and the four together
    # (symmetric about p: no moment) four times that
    poly = manipcli.analyze(quadruped(0.0, 1.0), polytopes=True).wrench_polytope
    f_max = min(1 / (0.16 * math.sin(0.8)), 1 / 0.06)
    up = np.array([0, 0, 1.0, 0, 0, 0])
    assert support(poly, up) == pytest.approx(4 * f_max, rel=1e-7)
    assert support(poly, -up) == pytest.approx(0.0, abs=1e-9)  # feet do not pull the ground
    assert poly.inscribed_radius["translation"] == 0.0  # 0 is on its boundary


def test_the_quadrupeds_load_capacity_with_friction_against_the_lp_of_its_definition():
    r = manipcli.analyze(quadruped(0.6, 1.0), polytopes=True, cone_edges=3)
    poly = r.wrench_polytope
    asm = r.assembly
    from manipcli.friction import cone_edges, contact_cones

    E = cone_edges(contact_cones(r.mechanism, r.kinematics, asm), asm.G.shape[1], asm.planar, 3).E  # the linearised cones
    assert E.shape[1] == 12 and asm.J_p.shape[1] == 0
    rng = np.random.default_rng(3)
    for d in [np.array([0, 0, 1.0, 0, 0, 0]), *rng.normal(size=(15, 6))]:
        # max d . w, w = -G E lam, lam >= 0, |J_a^T E lam| <= 1
        TE = asm.J_a.T @ E
        res = linprog(d @ asm.G @ E, A_ub=np.vstack([TE, -TE]), b_ub=np.ones(2 * TE.shape[0]), bounds=[(0, None)] * E.shape[1],
                      method="highs")
        assert res.status == 0
        assert support(poly, d) == pytest.approx(-res.fun, rel=1e-6, abs=1e-9)
    # friction lets the feet brace against each other: at least the frictionless capacity
    assert support(poly, [0, 0, 1, 0, 0, 0]) >= 4 / (0.16 * math.sin(0.8)) - 1e-9
    # the file's load, 25 N, is inside (the load's balance agrees)
    assert r.closure.load.feasible
    assert np.all(poly.halfspaces[:, :6] @ np.array([0, 0, 25, 0, 0, 0]) <= poly.halfspaces[:, 6] + 1e-9)


def test_three_fingers_with_passive_joints_bear_what_the_lp_with_the_passive_joints_unloaded_says():
    mech = yaml.safe_load((SPECS / "three_finger_friction.yaml").read_text())
    limits = iter(np.random.default_rng(5).uniform(0.3, 1.5, 9))
    for limb in mech["limbs"]:
        for j in limb["joints"]:
            if j.get("actuated"):
                j["torque_limit"] = [-float(next(limits)), 0.5]  # asymmetric: the sign of tau_a = -J_a^T t matters
    r = manipcli.analyze(mech, polytopes=True, cone_edges=4)
    poly, asm = r.wrench_polytope, r.assembly
    from manipcli.friction import cone_edges, contact_cones

    cones = cone_edges(contact_cones(r.mechanism, r.kinematics, asm), asm.G.shape[1], asm.planar, 4)
    E = cones.E
    assert cones.F.shape[1] == 0 and asm.J_p.shape[1] == 3 and poly.dimension == 6
    lo = np.array([j["torque_limit"][0] for limb in mech["limbs"] for j in limb["joints"] if j.get("actuated")])
    TE = -asm.J_a.T @ E  # tau_a = -J_a^T t
    for d in np.random.default_rng(6).normal(size=(15, 6)):
        res = linprog(d @ asm.G @ E, A_ub=np.vstack([TE, -TE]), b_ub=np.concatenate([np.full(9, 0.5), -lo]),
                      A_eq=asm.J_p.T @ E, b_eq=np.zeros(3), bounds=[(0, None)] * E.shape[1], method="highs")
        assert res.status == 0
        assert support(poly, d) == pytest.approx(-res.fun, rel=1e-6, abs=1e-9)


def test_a_spatial_sum_too_large_for_its_hull_is_refused_in_words():
    # four feet with eight-edge cones: 13 vertices a foot, 13^4 support points in 6 dimensions
    out = manipcli.analyze(quadruped(0.6, 1.0), polytopes=True).to_dict()["wrench_polytope"]
    assert out["not_computed"].startswith("the Minkowski sum of 4 limbs' loads (13 x 13 x 13 x 13 vertices) exceeds the limit")
