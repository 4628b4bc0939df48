"""Compliance (manipcli.compliance) against formulas written here afresh: Gosselin's stiffness of a
Stewart platform, SynGrasp's grasp stiffness, series springs, a nonlinear equilibrium solved by
scipy, the internal-force index of a two-finger grasp; the rigid analysis's subspaces; bad input."""

from __future__ import annotations

import copy
import math
import subprocess
import sys

import numpy as np
import pytest
import yaml
from scipy import optimize

import manipcli
from manipcli import analyze

from conftest import SPECS


def spec(name: str) -> dict:
    return yaml.safe_load((SPECS / name).read_text(encoding="utf-8"))


def run(data: dict):
    return analyze(manipcli.load(data))


def two_finger(kc=None, kq=None, contact="hard_finger", preload=None) -> dict:
    """The two 2R fingers of two_finger_frictionless.yaml, with stiffness and preload."""
    m = spec("two_finger_frictionless.yaml")
    for c in m["contacts"]:
        c["type"] = contact
        if kc is not None:
            c["stiffness"] = kc
    for limb in m["limbs"]:
        for j in limb["joints"]:
            if kq is not None:
                j["stiffness"] = kq[j["name"]] if isinstance(kq, dict) else kq
    if preload is not None:
        for c, t0 in zip(m["contacts"], preload, strict=True):
            c["preload"] = t0
    return m


KQ = {"l1": 3.0, "l2": 2.0, "r1": 4.0, "r2": 1.5}  # N m / rad; the file is in degrees


def joint_stiffness_rad(kq: dict) -> np.ndarray:
    return np.diag([kq[n] * 180 / math.pi for n in ("l1", "l2", "r1", "r2")])


def test_syngrasp_formula_fingers_without_passive_joints():
    r = run(two_finger(kc=[800.0, 500.0], kq=KQ))
    asm = r.assembly
    J, G = asm.J, asm.G
    Kc = np.diag([800.0, 500.0, 800.0, 500.0])
    Kq = joint_stiffness_rad(KQ)
    # SynGrasp (Prattichizzo et al. 2013): K = G (Kc^-1 + J Kq^-1 J^T)^-1 G^T
    K = G @ np.linalg.inv(np.linalg.inv(Kc) + J @ np.linalg.inv(Kq) @ J.T) @ G.T
    C = np.array(r.to_dict()["compliance"]["object_compliance"]["matrix"])
    np.testing.assert_allclose(C, np.linalg.inv(K), rtol=1e-9, atol=1e-12 * np.abs(C).max())
    assert r.compliance.symmetric
    np.testing.assert_allclose(C, C.T, atol=1e-12 * np.abs(C).max())
    k = np.sort(np.linalg.eigvalsh(0.5 * (K + K.T)))[::-1]
    np.testing.assert_allclose(r.compliance.stiffnesses, k, rtol=1e-9)


def test_rigid_joints_give_G_Kc_Gt():
    r = run(two_finger(kc=[[900.0, 100.0], [100.0, 400.0]]))
    G = r.assembly.G
    Kc = np.zeros((4, 4))
    rows = r.compliance  # the contact rows: cL.fx, cL.fy? ordered forces of every contact
    labels = r.assembly.row_labels
    blk = np.array([[900.0, 100.0], [100.0, 400.0]])
    for c in ("cL", "cR"):
        idx = [k for k, lb in enumerate(labels) if lb.startswith(c + ".")]
        Kc[np.ix_(idx, idx)] = blk
    K = G @ Kc @ G.T
    np.testing.assert_allclose(rows.C, np.linalg.inv(K), rtol=1e-9, atol=1e-12 * np.abs(rows.C).max())
    assert r.to_dict()["compliance"]["object_compliance"]["rigid"] == 0


def test_series_springs_prismatic_two_finger():
    kc, kq = 100.0, 250.0
    m = {
        "name": "prismatic pair", "planar": True, "object": {"position": [0, 0]},
        "limbs": [
            {"name": "L", "base": {"position": [-2, 0]}, "convention": "urdf",
             "joints": [{"name": "l1", "type": "prismatic", "actuated": True, "axis": [1, 0, 0], "d": 1, "stiffness": kq}]},
            {"name": "R", "base": {"position": [2, 0]}, "convention": "urdf",
             "joints": [{"name": "r1", "type": "prismatic", "actuated": True, "axis": [-1, 0, 0], "d": 1, "stiffness": kq}]},
        ],
        "contacts": [
            {"name": "cL", "limb": "L", "type": "point", "normal": [1, 0], "frame": "world", "stiffness": kc},
            {"name": "cR", "limb": "R", "type": "point", "normal": [-1, 0], "frame": "world", "stiffness": kc},
        ],
    }
    c = run(m).to_dict()["compliance"]
    oc = c["object_compliance"]
    assert oc["stiffnesses"] == pytest.approx([2 * kc * kq / (kc + kq)], rel=1e-12)
    assert oc["free"] == 2 and oc["rigid"] == 0  # y and the spin: frictionless points
    ci = c["controllable_internal_forces"]
    assert ci["dimension"] == 1
    # a unit set-point step of one finger: the object moves half of it, each chain takes half
    ks = kc * kq / (kc + kq)
    assert ci["force_map"][0][0] == pytest.approx(ks / 2)
    assert ci["motion_map"][0] == pytest.approx([0.5, -0.5])
    # both set-points moved together move the object rigidly, no force changes
    (v,) = ci["rigid_setpoints"]
    assert abs(v[0] + v[1]) < 1e-12


def stewart_gosselin(k: float):
    m = spec("stewart.yaml")
    for limb in m["limbs"]:
        for j in limb["joints"]:
            if j["type"] == "prismatic":
                j["stiffness"] = k
    r = run(m)
    p = np.array(m["object"]["position"], float)
    rows = []
    for limb, c in zip(m["limbs"], m["contacts"], strict=True):
        b = np.array(limb["base"]["position"], float)
        a = np.asarray(r.poses.contact(c["name"]).position)
        n = (a - b) / np.linalg.norm(a - b)
        rows.append(np.concatenate([n, np.cross(a - p, n)]))  # the leg's unit line (Plücker) coordinates
    Jl = np.array(rows)
    return r, k * Jl.T @ Jl


def test_stewart_platform_gosselin():
    r, K = stewart_gosselin(2.0e4)
    C = r.compliance.C
    np.testing.assert_allclose(C @ K, np.eye(6), atol=1e-7)
    np.testing.assert_allclose(np.sort(r.compliance.stiffnesses), np.sort(np.linalg.eigvalsh(K)), rtol=1e-8)
    assert r.to_dict()["compliance"]["controllable_internal_forces"]["dimension"] == 0


def test_stewart_rigid_motion_of_the_whole_mechanism():
    """Moved and turned as a whole, the compliance is the same in the moved task coordinates."""
    r0, _ = stewart_gosselin(1.0e3)
    m = spec("stewart.yaml")
    ang = 0.4
    Rz = np.array([[math.cos(ang), -math.sin(ang), 0], [math.sin(ang), math.cos(ang), 0], [0, 0, 1]])
    shift = np.array([0.3, -0.2, 0.5])
    for limb in m["limbs"]:
        b = np.array(limb["base"]["position"], float)
        limb["base"] = {"position": (Rz @ b + shift).tolist(), "rpy": [0, 0, math.degrees(ang)]}
        for j in limb["joints"]:
            if j["type"] == "prismatic":
                j["stiffness"] = 1.0e3
    m["object"]["position"] = (Rz @ np.array(m["object"]["position"], float) + shift).tolist()
    r1 = run(m)
    T = np.zeros((6, 6))
    T[:3, :3] = T[3:, 3:] = Rz
    np.testing.assert_allclose(r1.compliance.C, T @ r0.compliance.C @ T.T, atol=1e-9 * np.abs(r0.compliance.C).max())


def test_zero_preload_is_symmetric_and_equal_to_no_preload():
    a = run(two_finger(kc=700.0, kq=KQ))
    b = run(two_finger(kc=700.0, kq=KQ, preload=[[0.0, 0.0], [0.0, 0.0]]))
    np.testing.assert_allclose(a.compliance.C, b.compliance.C, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(a.compliance.C, a.compliance.C.T, atol=1e-14)


# --- preload: the nonlinear mechanism, written here, solved by scipy ---------------------------


def cross2(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _rot2(a: float) -> np.ndarray:
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def test_preload_against_finite_differences_of_the_nonlinear_equilibrium():
    kc = 1000.0
    t0 = [[5.0, 1.0], [-5.0, 1.0]]  # a squeeze and a weight of 2 N held
    m = two_finger(kc=kc, kq=KQ, preload=t0)
    r = run(m)
    C_pkg = r.compliance.C
    # planar: the linearised equations are the Hessian of a potential (docs/compliance.md), so
    # the preloaded stiffness is symmetric, and found so numerically (not imposed)
    assert r.compliance.symmetric and r.compliance.asymmetry < 1e-10
    C_bare = run(two_finger(kc=kc, kq=KQ)).compliance.C
    assert np.abs(C_pkg - C_bare).max() > 0.05 * np.abs(C_bare).max()  # the preload matters here

    deg = math.pi / 180
    fingers = []
    for limb in m["limbs"]:
        base = np.array(limb["base"]["position"], float)
        th = np.array([j["theta"] * deg for j in limb["joints"]])
        links = np.array([j["a"] for j in limb["joints"]])
        fingers.append((base, th, links))
    q0 = np.concatenate([f[1] for f in fingers])
    p0 = np.array(m["object"]["position"], float)

    def tip(base, th, links):
        phi = np.cumsum(th)
        return base + links[0] * np.array([math.cos(phi[0]), math.sin(phi[0])]) + links[1] * np.array([math.cos(phi[1]), math.sin(phi[1])])

    def joint_origins(base, th, links):
        phi = np.cumsum(th)
        return [base, base + links[0] * np.array([math.cos(phi[0]), math.sin(phi[0])])]

    c0 = [tip(*f) for f in fingers]
    F0 = [np.array(t, float) for t in t0]
    Kq = joint_stiffness_rad(KQ)

    def perp(v):
        return np.array([-v[1], v[0]])

    def jac_at(base, th, links, c):  # columns z x (c - o_j), revolute about z
        return np.array([perp(c - o) for o in joint_origins(base, th, links)]).T

    tau0 = np.concatenate([jac_at(*f, c).T @ F for f, c, F in zip(fingers, c0, F0, strict=True)])
    w0 = -(F0[0] + F0[1])  # the constant load the preload holds (its moment is zero here)
    assert abs(cross2(c0[0] - p0, F0[0]) + cross2(c0[1] - p0, F0[1])) < 1e-9

    def residual(z, dw):
        q, u = z[:4], z[4:]
        p = p0 + u[:2]
        Ru = _rot2(u[2])
        out_tau, force, moment = [], np.zeros(2), 0.0
        for i, (base, _, links) in enumerate(fingers):
            th = q[2 * i : 2 * i + 2]
            cL = tip(base, th, links)
            cO = p + Ru @ (c0[i] - p0)  # the object's contact point moves with the object
            Rl = _rot2(th.sum() - q0[2 * i : 2 * i + 2].sum())  # the force turns with the fingertip link
            delta = Rl.T @ (cL - cO)  # the spring's deflection along the rows (turned with the link)
            t = F0[i] + kc * delta
            F = Rl @ t  # the force the finger applies to the object, at cO
            out_tau.append(jac_at(base, th, links, cO).T @ F)
            force += F
            moment += cross2(cO - p, F)
        tau = np.concatenate(out_tau)
        tau_act = tau0 + Kq @ (q0 - q)  # servos with the set-points at q0
        return np.concatenate([tau - tau_act, force + w0[:2] + dw[:2], [moment + w0[2] + dw[2]]])

    z0 = np.concatenate([q0, np.zeros(3)])
    w0 = np.array([w0[0], w0[1], 0.0])
    assert np.abs(residual(z0, np.zeros(3))).max() < 1e-9
    eps = 1e-3
    C_fd = np.zeros((3, 3))
    for k in range(3):
        sols = []
        for sgn in (1, -1):
            dw = np.zeros(3)
            dw[k] = sgn * eps
            sol = optimize.root(residual, z0, args=(dw,), method="hybr", tol=1e-13)
            assert np.abs(residual(sol.x, dw)).max() < 1e-11, sol.message
            sols.append(sol.x[4:])
        C_fd[:, k] = (sols[0] - sols[1]) / (2 * eps)
    np.testing.assert_allclose(C_pkg, C_fd, rtol=1e-5, atol=1e-6 * np.abs(C_fd).max())
    np.testing.assert_allclose(C_fd, C_fd.T, atol=1e-6 * np.abs(C_fd).max())


def _rotvec(w: np.ndarray) -> np.ndarray:
    a = float(np.linalg.norm(w))
    if a == 0.0:
        return np.eye(3)
    k = w / a
    S = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(a) * S + (1 - math.cos(a)) * S @ S


def post_and_two_pads() -> dict:
    """A box held in space by three compliant hard-finger contacts: one on a servoed prismatic
    post (along z), two on the ground; a preload whose net moment about p is not zero (a load
    with a moment is held)."""
    return {
        "name": "post-and-pads",
        "object": {"position": [0.0, 0.0, 0.1]},
        "limbs": [{"name": "post", "base": {"position": [0, 0, 0]},
                   "joints": [{"name": "z", "type": "prismatic", "actuated": True, "theta": 0, "d": 0.1, "stiffness": 200.0}]}],
        "contacts": [
            {"name": "c1", "limb": "post", "type": "hard_finger", "frame": "world", "stiffness": [300, 400, 500], "preload": [1.0, 0.5, 2.0]},
            {"name": "c2", "limb": "post", "link": 0, "type": "hard_finger", "frame": "world", "position": [0.08, 0.0, 0.1],
             "stiffness": [600, 300, 800], "preload": [0.0, 1.0, 1.0]},
            {"name": "c3", "limb": "post", "link": 0, "type": "hard_finger", "frame": "world", "position": [0.0, 0.06, 0.12],
             "stiffness": 700, "preload": [-0.5, 0.0, 1.5]},
        ],
    }


def test_preload_in_space_makes_the_compliance_non_symmetric():
    """In space a preload holding a moment is not conservative (a constant moment on a turning
    body): the compliance is not symmetric, decided so by the tool and confirmed by finite
    differences of the nonlinear equilibrium solved by scipy."""
    m = post_and_two_pads()
    r = run(m)
    c = r.compliance
    C_pkg = c.C
    assert not c.symmetric and c.asymmetry > 1e3 * manipcli.compliance.SYMMETRY_TOL
    d = r.to_dict()["compliance"]["object_compliance"]
    assert d["symmetric"] is False and d["asymmetry"] == pytest.approx(c.asymmetry)

    p0 = np.array(m["object"]["position"], float)
    c0 = [np.array([0.0, 0.0, 0.1]), np.array([0.08, 0.0, 0.1]), np.array([0.0, 0.06, 0.12])]
    Kc = [np.diag([300.0, 400.0, 500.0]), np.diag([600.0, 300.0, 800.0]), 700.0 * np.eye(3)]
    F0 = [np.array(ct["preload"], float) for ct in m["contacts"]]
    kq, q0 = 200.0, 0.1
    tau0 = F0[0][2]  # the post's load: the z component of its contact's force
    f_load = -sum(F0)
    m_load = -sum(np.cross(ci - p0, Fi) for ci, Fi in zip(c0, F0, strict=True))
    assert np.linalg.norm(m_load) > 0.05  # the preload holds a moment about p

    def residual(z, dw):
        q, lin, rot = z[0], z[1:4], z[4:7]
        P, Ru = p0 + lin, _rotvec(rot)
        force, moment = np.zeros(3), np.zeros(3)
        tau = 0.0
        for i in range(3):
            cL = np.array([0.0, 0.0, q]) if i == 0 else c0[i]  # the post's tip, or a ground pad
            cO = P + Ru @ (c0[i] - p0)
            F = F0[i] + Kc[i] @ (cL - cO)  # links that do not turn: the force keeps its direction
            if i == 0:
                tau = F[2]
            force += F
            moment += np.cross(cO - P, F)
        return np.concatenate([[tau - (tau0 + kq * (q0 - q))], force + f_load + dw[:3], moment + m_load + dw[3:]])

    z0 = np.concatenate([[q0], np.zeros(6)])
    assert np.abs(residual(z0, np.zeros(6))).max() < 1e-12
    eps = 1e-4
    C_fd = np.zeros((6, 6))
    for k in range(6):
        sols = []
        for sgn in (1, -1):
            dw = np.zeros(6)
            dw[k] = sgn * eps
            sol = optimize.root(residual, z0, args=(dw,), method="hybr", tol=1e-14)
            assert np.abs(residual(sol.x, dw)).max() < 1e-11, sol.message
            sols.append(sol.x[1:])
        C_fd[:, k] = (sols[0] - sols[1]) / (2 * eps)
    np.testing.assert_allclose(C_pkg, C_fd, rtol=1e-5, atol=1e-6 * np.abs(C_fd).max())
    assert np.linalg.norm(C_fd - C_fd.T) > 0.01 * np.linalg.norm(C_fd)  # the non-symmetry is real
    # without the preload the same springs are symmetric
    bare = copy.deepcopy(m)
    for ct in bare["contacts"]:
        del ct["preload"]
    cb = run(bare).compliance
    assert cb.symmetric and cb.asymmetry < 1e-12


def test_the_antisymmetric_part_of_the_geometric_stiffness_is_half_the_net_moment():
    """In space Kg - Kg^T lies in the rotation block and equals [M0]x, M0 the preload's net
    moment about p (the non-conservative part: a constant moment on a turning body)."""
    from manipcli.compliance import geometric_stiffness, preload_of

    r = run(post_and_two_pads())
    asm = r.assembly
    t0 = preload_of(r.mechanism, asm)
    Kg = geometric_stiffness(r.kinematics, asm, t0)
    M0 = asm.G[3:] @ t0
    cross = np.array([[0, -M0[2], M0[1]], [M0[2], 0, -M0[0]], [-M0[1], M0[0], 0]])
    expected = np.zeros_like(Kg)
    expected[-3:, -3:] = 0.5 * cross
    np.testing.assert_allclose(0.5 * (Kg - Kg.T), expected, atol=1e-8 * np.abs(Kg).max())


# --- the rigid analysis's subspaces ----------------------------------------------------------


def test_free_directions_are_the_infinite_eigenvalues_of_kinematic_passive():
    r = run(two_finger(kc=500.0, kq=KQ, contact="point"))
    d = r.to_dict(directions=True)
    kp = d["kinematic_passive"]
    oc = d["compliance"]["object_compliance"]
    assert oc["free"] == kp["infinite"] == 2
    A = np.array(oc["free_directions"]).T
    B = np.array([v["task"] for v in kp["infinite_directions"]]).T
    B = np.linalg.qr(B)[0]
    np.testing.assert_allclose(A @ A.T, B @ B.T, atol=1e-9)  # the same subspace


@pytest.mark.parametrize("name", ["fivebar_a.yaml", "three_finger_soft.yaml", "hyperstatic_parallelogram.yaml", "stewart.yaml"])
def test_controllable_internal_forces_count(name):
    """All contacts and actuators compliant, passive joints free, no preload: the set-points
    control the internal forces with the passive joints unloaded but the hyperstatic ones."""
    m = spec(name)
    for c in m["contacts"]:
        c["stiffness"] = 300.0
    for limb in m["limbs"]:
        for j in limb.get("joints", []):
            if j.get("actuated"):
                j["stiffness"] = 40.0
    r = run(m)
    st = r.statics
    assert r.compliance.dimension == st["equilibrium_internal"] - st["hyperstatic"]
    G, Jp = r.assembly.G, r.assembly.J_p
    F = r.compliance.force_map
    np.testing.assert_allclose(G @ F, 0, atol=1e-8 * max(1, np.abs(F).max()))
    np.testing.assert_allclose(Jp.T @ F, 0, atol=1e-8 * max(1, np.abs(F).max()))


def test_internal_force_index_two_finger_frictionless():
    r = run(two_finger(kc=500.0, contact="point"))
    J = r.assembly.J
    a1 = J[0]  # n_1^T J_1 = (J_1^T n_1)^T
    a2 = J[1]
    lam = r.compliance.internal_force.eigenvalues
    assert lam == pytest.approx([2 / (a1 @ a1 + a2 @ a2)], rel=1e-12)
    ix = r.to_dict()["compliance"]["internal_force"]
    assert ix["infinite"] == 0 and len(ix["eigenvalues"]) == 1


def test_internal_force_index_weights_and_hyperstatic():
    m = spec("hyperstatic_parallelogram.yaml")
    m["contacts"][0]["stiffness"] = 100.0
    r = run(m)
    ix = r.compliance.internal_force
    assert ix.infinite == r.statics["hyperstatic"] > 0
    m["weights"] = {"Wt": 4.0}
    r4 = run(m)
    np.testing.assert_allclose(r4.compliance.internal_force.eigenvalues, 4 * ix.eigenvalues, rtol=1e-12)


def test_reordering_the_limbs_changes_nothing():
    m = two_finger(kc=[800.0, 300.0], kq=KQ, preload=[[5.0, 1.0], [-5.0, 1.0]])
    a = run(m)
    m2 = copy.deepcopy(m)
    m2["limbs"].reverse()
    m2["contacts"].reverse()
    b = run(m2)
    np.testing.assert_allclose(a.compliance.C, b.compliance.C, rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(a.compliance.stiffnesses, b.compliance.stiffnesses, rtol=1e-7)
    assert a.compliance.dimension == b.compliance.dimension


def test_without_stiffness_no_key():
    d = analyze(SPECS / "two_finger_frictionless.yaml").to_dict()
    assert "compliance" not in d


def test_passive_spring_underactuated():
    """A finger of two joints, the distal one passive with a spring: free without it."""
    m = {
        "name": "underactuated", "planar": True, "object": {"position": [0.3, 0.0]},
        "limbs": [{"name": "f", "joints": [
            {"name": "j1", "type": "revolute", "actuated": True, "theta": 0.2, "a": 0.2, "stiffness": 10.0},
            {"name": "j2", "type": "revolute", "actuated": False, "theta": -0.4, "a": 0.1, "stiffness": 2.0},
        ]}],
        "contacts": [{"name": "c", "limb": "f", "type": "hard_finger", "stiffness": 1000.0}],
    }
    r = run(m)
    J, G = r.assembly.J, r.assembly.G
    Kq = np.diag([10.0, 2.0])
    K = G @ np.linalg.inv(np.linalg.inv(1000.0 * np.eye(2)) + J @ np.linalg.inv(Kq) @ J.T) @ G.T  # 2 x 2 of rank 2 in 3
    oc = r.to_dict()["compliance"]["object_compliance"]
    assert oc["free"] == 1  # the spin about the contact point
    ev = np.sort(np.linalg.eigvalsh(K))[::-1]
    assert oc["stiffnesses"] == pytest.approx(list(ev[:2]), rel=1e-8)
    del m["limbs"][0]["joints"][1]["stiffness"]
    assert run(m).to_dict()["compliance"]["object_compliance"]["free"] == 2


# --- bad input -----------------------------------------------------------------------------

BAD = [
    ("{name: cL, limb: left, type: point, normal: [1, 0], frame: world}",
     "{name: cL, limb: left, type: point, normal: [1, 0], frame: world, stiffness: -3}", "stiffness must be positive"),
    ("{name: cL, limb: left, type: point, normal: [1, 0], frame: world}",
     "{name: cL, limb: left, type: hard_finger, normal: [1, 0], frame: world, stiffness: [1, 2, 3]}", "expected 2"),
    ("{name: cL, limb: left, type: point, normal: [1, 0], frame: world}",
     "{name: cL, limb: left, type: hard_finger, frame: world, stiffness: [[1, 2], [2, 1]]}", "positive definite"),
    ("{name: cL, limb: left, type: point, normal: [1, 0], frame: world}",
     "{name: cL, limb: left, type: point, normal: [1, 0], frame: world, preload: [1, 2]}", "preload has 1 number"),
    ("{name: l1, type: revolute, actuated: true, theta: 75, a: 0.25}",
     "{name: l1, type: revolute, actuated: true, theta: 75, a: 0.25, stiffness: -1}", "positive or 0"),
    ("{name: l1, type: revolute, actuated: true, theta: 75, a: 0.25}",
     "{name: l1, type: revolute, actuated: true, theta: 75, a: 0.25, stiffness: [1, 2]}", "stiffness"),
]


@pytest.mark.parametrize("old,new,message", BAD)
def test_bad_input(tmp_path, old, new, message):
    text = (SPECS / "two_finger_frictionless.yaml").read_text(encoding="utf-8")
    assert text.count(old) == 1
    f = tmp_path / "bad.yaml"
    f.write_text(text.replace(old, new), encoding="utf-8")
    proc = subprocess.run([sys.executable, "-m", "manipcli", "analyze", str(f), "--format", "json"], capture_output=True, text=True)
    assert proc.returncode == 1, proc.stderr
    assert proc.stdout == ""
    assert "Traceback" not in proc.stderr
    line = proc.stderr.strip().splitlines()[0]
    assert line.startswith(f"{f}:") and message in line, line
    row = text.replace(old, new).splitlines().index(next(ln for ln in text.replace(old, new).splitlines() if new in ln)) + 1
    assert line.split(":")[1] == str(row)


# --- sweeps: the compliance's columns ------------------------------------------------------


def fivebar_compliant(preload: bool) -> dict:
    m = spec("fivebar_a.yaml")
    m["contacts"][0]["stiffness"] = [2000.0, 1500.0, 80.0]
    m["contacts"][1]["stiffness"] = 1000.0
    for limb in m["limbs"]:
        for j in limb["joints"]:
            if j["actuated"]:
                j["stiffness"] = 50.0
    if preload:
        m["contacts"][0]["preload"] = [1.0, -2.0, 0.1]
    return m


@pytest.mark.parametrize("preload", [False, True])
def test_sweep_rows_equal_analyze(preload):
    import csv
    import io

    from manipcli.compliance import measures
    from manipcli.sweep import Sweep, Vary, sweep_text

    from sweep_rows import at_configuration

    m = fivebar_compliant(preload)
    conf = manipcli.load(m)
    sw = Sweep(conf, [Vary("j1", 0.45, 0.75, 4)])
    rows = list(csv.DictReader(io.StringIO("".join(sweep_text("csv", sw, sw.lines("csv"))))))
    names = sw.structure.joint_names
    assert all(r["status"] == "ok" for r in rows)
    for row in rows:
        q = np.array([float(row[n]) for n in names])
        p = np.array([float(row[f"object.{a}"]) for a in "xy"])
        ref = run(at_configuration(m, names, q, p)).compliance
        lo, hi, free, rigid, dim = measures(ref)
        rel = 1e-9 if preload else 1e-12
        assert float(row["compliance.stiffness_min"]) == pytest.approx(lo, rel=rel)
        assert float(row["compliance.stiffness_max"]) == pytest.approx(hi, rel=rel)
        assert (int(row["compliance.free"]), int(row["compliance.rigid"])) == (free, rigid)
        assert int(row["compliance.controllable_internal_forces"]) == dim
        lam = np.array([float(x) for x in row["internal_force.eigenvalues"].split(";") if x])
        np.testing.assert_allclose(lam, ref.internal_force.eigenvalues, rtol=1e-12)
    # JSON rows carry the same, under their own keys
    line = next(iter(sw.lines("jsonl")))
    import json

    first = json.loads(line)
    assert set(first["compliance"]) == {"stiffness_min", "stiffness_max", "free", "rigid", "controllable_internal_forces"}
    assert "internal_force" in first


def test_sweep_without_stiffness_has_no_compliance_columns():
    from manipcli.sweep import Sweep, Vary
    from manipcli.sweep.rows import columns, row_format

    sw = Sweep(manipcli.load(SPECS / "fivebar_a.yaml"), [Vary("j1", 0.45, 0.75, 2)])
    assert not any(c.startswith(("compliance.", "internal_force.")) for c in columns(row_format(sw)))


def test_sweep_parquet_has_the_compliance_columns(tmp_path):
    pytest.importorskip("pyarrow")
    from manipcli.sweep import read_sweep

    f = tmp_path / "m.yaml"
    f.write_text(yaml.safe_dump(fivebar_compliant(False)), encoding="utf-8")
    out = tmp_path / "s.parquet"
    proc = subprocess.run(
        [sys.executable, "-m", "manipcli", "sweep", str(f), "--vary", "j1=0.45:0.75:3", "--format", "parquet", "-o", str(out)],
        capture_output=True, text=True,
    )
    assert proc.returncode == 0, proc.stderr
    rows = read_sweep(str(out))
    text = subprocess.run(
        [sys.executable, "-m", "manipcli", "sweep", str(f), "--vary", "j1=0.45:0.75:3"], capture_output=True, text=True
    ).stdout
    import csv
    import io

    csv_rows = list(csv.DictReader(io.StringIO(text)))
    assert len(csv_rows) == len(rows.rows) == 3
    for a, b in zip(rows.rows, csv_rows, strict=True):
        for key in ("compliance.stiffness_min", "compliance.stiffness_max"):
            assert float(a[key]) == float(b[key])
        assert int(a["compliance.controllable_internal_forces"]) == int(b["compliance.controllable_internal_forces"])


def test_bad_wt_and_stiffness_on_a_mimic_joint():
    m = two_finger(kc=100.0)
    m["weights"] = {"Wt": [1.0, 2.0, 3.0]}
    with pytest.raises(manipcli.ManipError, match="expected 4"):  # t = 4: two hard fingers
        manipcli.load(m)
    m["weights"] = {"Wt": [[1.0, 2.0, 0, 0], [0.0, 1.0, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1.0]]}
    with pytest.raises(manipcli.ManipError, match="symmetric"):
        manipcli.load(m)
    m = two_finger(kc=100.0)
    m["contacts"][0]["stiffness"] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    with pytest.raises(manipcli.ManipError, match="3x3, expected 2x2"):
        manipcli.load(m)
    m = two_finger(kc=100.0)
    m["contacts"][0]["stiffness"] = float("nan")
    with pytest.raises(manipcli.ManipError, match="finite"):
        manipcli.load(m)


def test_rigid_contacts_servoed_actuators_fivebar():
    """A closed chain with rigid welds and compliant servos: du = M dq_a on its two degrees of
    freedom, dq_a = K_a^-1 tau and tau = M^T dw, so C = M K_a^-1 M^T; the structural wrench is rigid."""
    m = spec("fivebar_a.yaml")
    ka = {"j1": 30.0, "j5": 70.0}
    for limb in m["limbs"]:
        for j in limb["joints"]:
            if j["name"] in ka:
                j["stiffness"] = ka[j["name"]]
    r = run(m)
    asm = r.assembly
    A = np.hstack([asm.J_a, asm.J_p, -asm.G.T])
    _, s, Vt = np.linalg.svd(A)
    N = Vt[int(np.sum(s > 1e-9 * s[0])):].T  # rigid-body motions [dq_a; dq_p; du]
    qa = asm.J_a.shape[1]
    M = N[-3:] @ np.linalg.inv(N[:qa])
    C = M @ np.diag([1 / ka[n] for n in asm.actuated_names]) @ M.T
    np.testing.assert_allclose(r.compliance.C, C, rtol=1e-9, atol=1e-12 * np.abs(C).max())
    d = r.to_dict()["compliance"]["object_compliance"]
    assert d["rigid"] == 1 and d["free"] == 0 and len(d["stiffnesses"]) == 2


@pytest.mark.parametrize("vary", ["object.x=-0.01:0.01:3", "object.y=0.33:0.35:3"])
def test_grasp_sweep_rows_equal_analyze(vary):
    """A grasp (hard fingers, closed as sticking) swept by its object: each row's compliance
    equals manip analyze of the row's configuration (the object translated: no frame turns)."""
    import csv
    import io

    from manipcli.compliance import measures
    from manipcli.sweep import Sweep, Vary, sweep_text

    from sweep_rows import at_configuration

    m = spec("two_finger_compliant_preload.yaml")
    name, grid = vary.split("=")
    start, stop, n = grid.split(":")
    sw = Sweep(manipcli.load(SPECS / "two_finger_compliant_preload.yaml"), [Vary(name, float(start), float(stop), int(n))])
    rows = list(csv.DictReader(io.StringIO("".join(sweep_text("csv", sw, sw.lines("csv"))))))
    names = sw.structure.joint_names
    assert len(rows) == 3 and all(r["status"] == "ok" for r in rows)
    moved = 0
    for row in rows:
        q = np.array([float(row[n]) for n in names])
        p = np.array([float(row[f"object.{a}"]) for a in "xy"])
        moved += not np.allclose(p, m["object"]["position"])
        ref = run(at_configuration(m, names, q, p)).compliance
        lo, hi, free, rigid, dim = measures(ref)
        assert float(row["compliance.stiffness_min"]) == pytest.approx(lo, rel=1e-9)
        assert float(row["compliance.stiffness_max"]) == pytest.approx(hi, rel=1e-9)
        assert (int(row["compliance.free"]), int(row["compliance.rigid"])) == (free, rigid)
        assert int(row["compliance.controllable_internal_forces"]) == dim
    assert moved >= 2  # the rows are not all at the file's configuration


# --- the table of manip analyze ----------------------------------------------------------------


def _table(result, directions=False) -> list[str]:
    from manipcli.render import render_tables

    text = render_tables(result, None, directions=directions)  # nothing wrapped
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.endswith(": compliance"))
    end = next(i for i in range(start + 1, len(lines)) if lines[i].startswith("└"))
    return lines[start : end + 1]


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip("│").split("│")]


def test_the_compliance_table_has_the_json_numbers():
    r = analyze(SPECS / "two_finger_compliant_preload.yaml")
    d = r.to_dict(directions=True)["compliance"]
    table = _table(r, directions=True)
    rows = [_cells(x) for x in table if x.startswith("│")]
    assert rows[0][:3] == ["object stiffness", "symmetry", "symmetric"]
    assert rows[1][:3] == ["", "preload", "given"]
    stiff = [float(c[2]) for c in rows if c[1] == "stiffness"]
    assert stiff == pytest.approx(d["object_compliance"]["stiffnesses"], rel=1e-5)
    assert sum(1 for x in table if x.startswith("├")) == 2  # three sections
    control = next(c for c in rows if c[1] == "controllable")
    assert int(control[2]) == d["controllable_internal_forces"]["dimension"] == 1
    lam = next(c for c in rows if c[0] == "internal_force")
    assert lam[1] == "λ_t" and float(lam[2]) == pytest.approx(d["internal_force"]["eigenvalues"][0], rel=1e-5)
    assert "cL.fx 1.987, cR.fx -1.987" in lam[4]
    first = next(c for c in rows if c[1] == "stiffness")
    assert first[4] == "vx 0.9991, wz -0.04203"  # the direction of the largest stiffness
    # the JSON does not depend on the table
    assert "symmetric" in d["object_compliance"] and "asymmetry" in d["object_compliance"]


def test_the_compliance_table_of_a_non_symmetric_and_a_free_compliance():
    r = run(post_and_two_pads())
    rows = [_cells(x) for x in _table(r) if x.startswith("│")]
    assert rows[0][:3] == ["object stiffness", "symmetry", "not symmetric"]
    assert rows[0][3] == f"asymmetry {r.compliance.asymmetry:.2g}"
    assert len(rows[0]) == 4  # no direction column without --directions
    r = analyze(SPECS / "underactuated_finger_spring.yaml")
    rows = [_cells(x) for x in _table(r, directions=True) if x.startswith("│")]
    free = [c for c in rows if c[1] == "free"]
    assert len(free) == r.compliance.free_directions.shape[0] == 1 and free[0][2] == "0"
    assert next(c for c in rows if c[0] == "internal_force")[2:4] == ["–", "no internal force"]


COMPLIANT_SPECS = ["stewart_leg_stiffness.yaml", "underactuated_finger_spring.yaml"]  # the examples with rigid set-points


@pytest.mark.parametrize("name", COMPLIANT_SPECS)
def test_the_rigid_motions_are_those_of_the_written_setpoints(name):
    """``rigid_motions[i]`` is the object motion of the set-point change ``rigid_setpoints[i]``
    beside it: ``motion_map`` times it (the Stewart platform's legs: every set-point change moves
    the platform rigidly, so the set-points are the unit vectors and the motions the columns of
    ``motion_map``)."""
    out = analyze(SPECS / name).to_dict()["compliance"]["controllable_internal_forces"]
    S, M, motions = (np.array(out[k], dtype=float) for k in ("rigid_setpoints", "motion_map", "rigid_motions"))
    assert S.size, "the example has rigid set-points"
    assert np.allclose(motions, (M @ S.T).T, atol=1e-12)
    if name.startswith("stewart"):
        assert np.allclose(S, np.eye(6), atol=1e-12)
        assert np.allclose(motions, M.T, atol=1e-12)


def test_the_stewart_legs_rigid_motions_are_the_inverse_leg_jacobian():
    """Worked afresh: with no contact force changing, a set-point change is a leg length change,
    and the platform moves by the inverse of the legs' Jacobian (rows ``[n_i; (c_i - p) x n_i]``,
    ``n_i`` the unit leg from its base joint to its platform joint ``c_i``); row ``i`` of
    ``rigid_motions`` is the motion of a unit change of leg ``i``."""
    loaded = manipcli.load(SPECS / "stewart_leg_stiffness.yaml")
    st = loaded.kinematics.structure
    frames = st.frames(st.q0[None])
    p = np.asarray(loaded.kinematics.object_point)
    rows = []
    for i, limb in enumerate(frames.links):
        c = frames.points[0, i]
        n = (c - limb[0, 0, :3, 3]) / np.linalg.norm(c - limb[0, 0, :3, 3])
        rows.append(np.concatenate([n, np.cross(c - p, n)]))
    out = analyze(loaded).to_dict()["compliance"]["controllable_internal_forces"]
    np.testing.assert_allclose(np.array(out["rigid_motions"]), np.linalg.inv(np.array(rows)).T, atol=1e-12)


def test_the_rigid_setpoints_do_not_depend_on_the_decomposition(monkeypatch):
    """The basis of the rigid set-points is the subspace's (:func:`manipcli.subspaces.canonical_basis`),
    whatever orthonormal basis of it the decompositions give, and its motions follow it: the same
    numbers when every basis is turned by a random rotation."""
    from manipcli import compliance as cp

    plain = analyze(SPECS / "stewart_leg_stiffness.yaml").compliance
    real = cp._orth_cols
    rng = np.random.default_rng(7)

    def turned(M):
        U = real(M)
        k = U.shape[1]
        return U @ np.linalg.qr(rng.normal(size=(k, k)))[0] if k else U

    monkeypatch.setattr(cp, "_orth_cols", turned)
    again = analyze(SPECS / "stewart_leg_stiffness.yaml").compliance
    assert np.allclose(again.rigid_setpoints, plain.rigid_setpoints, atol=1e-12)
    assert np.allclose(again.rigid_motions, plain.rigid_motions, atol=1e-12)


@pytest.mark.parametrize("name", ["stewart_leg_stiffness.yaml", "two_finger_compliant_preload.yaml"])
def test_the_preload_loads_of_a_stack_are_those_of_each_displacement(name):
    """The geometric stiffness evaluates its displaced configurations in one stack; each row of
    the stack is what that displacement alone gives (random joint and object displacements, a
    spatial and a planar mechanism, a preload on every contact row)."""
    from manipcli.assembly import assemble
    from manipcli.compliance import preload_loads, preload_loads_stacked

    loaded = manipcli.load(SPECS / name)
    kin = loaded.kinematics
    asm = assemble(kin)
    rng = np.random.default_rng(3)
    t0 = rng.normal(size=asm.t)
    Q = rng.normal(scale=0.05, size=(5, len(kin.structure.q0)))
    U = rng.normal(scale=0.05, size=(5, asm.d))
    tau, w = preload_loads_stacked(kin, asm, t0, Q, U)
    for k in range(5):
        tk, wk = preload_loads(kin, asm, t0, Q[k], U[k])
        np.testing.assert_allclose(tau[k], tk, rtol=1e-13, atol=1e-13 * np.abs(tk).max())
        np.testing.assert_allclose(w[k], wk, rtol=1e-13, atol=1e-13 * np.abs(wk).max())
    assert not np.allclose(tau[0], tau[1])  # the displacements do differ


def test_the_compliances_of_a_stack_are_those_of_each_point():
    """A sweep's chunk takes the frames and assemblies of its points in one stack
    (``ComplianceInputs.at_points``); each point's compliance is what it alone gives (``at``):
    the two preloaded fingers over displaced joint configurations."""
    from manipcli.assembly import assemble
    from manipcli.compliance import ComplianceInputs

    loaded = manipcli.load(SPECS / "two_finger_compliant_preload.yaml")
    st = loaded.kinematics.structure
    inputs = ComplianceInputs.of(loaded.mechanism, assemble(loaded.kinematics), 1e-9)
    rng = np.random.default_rng(5)
    Q = st.q0 + rng.normal(scale=0.02, size=(4, len(st.q0)))
    P = np.broadcast_to(st.p0, (4, 3)).copy()
    many = inputs.at_points(st, Q, P)
    for k in range(4):
        one = inputs.at(st, Q[k], P[k])
        np.testing.assert_allclose(many[k].C, one.C, rtol=1e-13, atol=1e-13 * np.abs(one.C).max())
        np.testing.assert_allclose(many[k].stiffnesses, one.stiffnesses, rtol=1e-13)
        np.testing.assert_allclose(many[k].force_map, one.force_map, rtol=1e-12, atol=1e-12 * np.abs(one.force_map).max())
    assert not np.allclose(many[0].stiffnesses, many[1].stiffnesses)  # the points do differ
