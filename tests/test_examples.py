"""The worked examples of ``specs/``, each checked against a result obtained another way.

For every file in ``specs/``:

* it analyses without error, and warns only where it should (the hyperstatic examples);
* its mobility and statics dimensions, and every eigenvalue of the six indices, agree with a brute
  force computation on a constraint assembled from scratch (``mechanisms.reference_constraint``:
  DH, contact frames and Table 1-2 rows written again from math.md), with null spaces from
  ``scipy`` and the inner minimisations by least squares (``test_bruteforce.ratios``);
* it opens with a comment block and is listed in ``docs/examples.md``.

Then each example is held against its own independent result: a closed form derived by hand from
the geometry (four-bar and slider-crank velocity analysis, the legs' inverse Jacobian of the
Stewart platform and of the 3-RPR, arm Jacobians from the reference forward kinematics, the
per-finger inverse of the three-finger hand), or a second model of the same mechanism (Fig. 1(b)
against Fig. 1(d), soft finger against revolute pin, flat against crowned follower, three cranks
against two, standard against modified DH and degrees against radians).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
from numpy.testing import assert_allclose

import manipcli
from manipcli.golden import compare

import mechanisms as M
import test_bruteforce as BF
from conftest import ROOT, SPEC_FILES, SPECS, spec_file
from test_invariance import assert_same_analysis  # same dimensions, eigenvalues to 1e-9

EXAMPLES_MD = ROOT / "docs" / "examples.md"
HYPERSTATIC = {"hyperstatic_parallelogram", "cam_flat_follower"}
RTOL = 1e-9


def spec(stem: str) -> M.Mech:
    """The file as plain data, limbs read from URDF files as their joints (``mechanisms.read_spec``)."""
    return M.read_spec(spec_file(stem))


def analyze(source):
    return manipcli.analyze(spec_file(source) if isinstance(source, str) else source)


def contact_point(mech: M.Mech, name: str) -> np.ndarray:
    contact = next(c for c in mech["contacts"] if c["name"] == name)
    return M.contact_frame(mech, contact)[0]


def limb(mech: M.Mech, name: str) -> dict:
    return next(lb for lb in mech["limbs"] if lb["name"] == name)


def joint_axes(mech: M.Mech, name: str) -> list[tuple[np.ndarray, np.ndarray, bool]]:
    """(origin, unit axis, revolute) of every joint of a limb, world frame (reference kinematics)."""
    return M.chain(mech, limb(mech, name))[1]


def point_jacobian(mech: M.Mech, name: str, point: np.ndarray) -> np.ndarray:
    """Twist ``[v_point; w]`` of a body carried by the limb's last link, per joint rate, shape (6, n)."""
    cols = []
    for o, z, revolute in joint_axes(mech, name):
        cols.append(np.concatenate([np.cross(z, point - o), z]) if revolute else np.concatenate([z, 0 * z]))
    return np.array(cols).T


def cross2(a: np.ndarray, b: np.ndarray) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def perp(v: np.ndarray) -> np.ndarray:
    """``Z x v`` for a planar vector."""
    return np.array([-v[1], v[0]])


def planar_twist_norm2(v_point: np.ndarray, omega: float, point: np.ndarray, p: np.ndarray) -> float:
    """``|u|^2`` of the planar twist at ``p`` of a body whose ``point`` moves at ``v_point``."""
    v_p = v_point + omega * perp(p[:2] - point[:2])
    return float(v_p @ v_p + omega**2)


def descending(values) -> np.ndarray:
    return np.sort(np.asarray(values, dtype=float))[::-1]


def assert_dual(r, rtol: float = 1e-9) -> None:
    """Identity weights (or Ww = Wu^-1, Wtau = Wq^-1): eq. (17) is 1 / eq. (9), and the non-zero
    active and the finite passive eigenvalues coincide with eq. (17)."""
    kin = r["kinematic"].eigenvalues
    worst = r["force_worst_optimized"].eigenvalues
    assert_allclose(np.sort(worst), np.sort(1.0 / kin), rtol=rtol)
    active = r["active_force"].eigenvalues
    assert_allclose(active[active > 0], worst, rtol=rtol)
    assert_allclose(r["passive_force"].eigenvalues, worst, rtol=rtol)


def mobility(**nonzero: int) -> dict[str, int]:
    keys = (
        "dof",
        "redundancy",
        "indeterminacy",
        "coordinated",
        "passive_free",
        "object_free",
        "passive_object_indeterminate",
        "actuated_passive_coordinated",
        "all_coordinated",
        "actuated_object_coordinated",
        "coordinated_overlap",
    )
    assert set(nonzero) <= set(keys)
    return {k: nonzero.get(k, 0) for k in keys}


def statics(internal=0, equilibrium=0, structural=0, hyperstatic=0) -> dict[str, int]:
    return {
        "internal_forces": internal,
        "equilibrium_internal": equilibrium,
        "structural": structural,
        "hyperstatic": hyperstatic,
    }


# --- every example ----------------------------------------------------------------------------


@pytest.mark.parametrize("path", SPEC_FILES, ids=lambda p: p.stem)
def test_every_example_against_a_hand_assembly_by_brute_force(path):
    mech = spec(path.stem)
    r = analyze(path.stem)
    Cq, Cu, act = M.reference_constraint(mech)
    J_a, J_p, G = Cq[:, act], Cq[:, ~act], -Cu.T
    mob, sta = BF.dimensions(J_a, J_p, G)
    assert r.mobility == mob
    assert r.statics == sta
    for name, ratio in BF.ratios(J_a, J_p, G, M.weights_of(mech)).items():
        ix = r[name]
        assert (ix.zero, ix.infinite) == (ratio.zero, ratio.infinite), name
        if ratio.m == 0:
            assert len(ix.eigenvalues) == 0, name
            continue
        A, D = ratio.grams()
        lam = BF.pencil(A, D, ratio.zero, ratio.infinite)
        assert_allclose(
            ix.eigenvalues, lam, rtol=1e-8, atol=1e-10 * max(1.0, lam.max(initial=0)), err_msg=name
        )


@pytest.mark.parametrize("path", SPEC_FILES, ids=lambda p: p.stem)
def test_every_example_warns_only_when_hyperstatic(path):
    """Only the hyperstatic examples warn, and the two singular five-bars (the directions their
    indices lost there, counted in the statistics)."""
    r = analyze(path.stem)
    if path.stem in HYPERSTATIC:
        assert r.statics["hyperstatic"] > 0
        assert len(r.warnings) == 1 and "hyperstatic" in r.warnings[0]
    elif path.stem.endswith("_singularity"):
        assert r.statics["hyperstatic"] == 0
        assert len(r.warnings) == 1 and r.warnings[0].startswith("a singular configuration")
    else:
        assert r.statics["hyperstatic"] == 0
        assert r.warnings == []
    assert r.analysis.margin > 1e5  # far from every rank threshold, singular examples included


@pytest.mark.parametrize("path", SPEC_FILES, ids=lambda p: p.stem)
def test_every_example_opens_with_a_comment_block_and_is_in_the_docs(path):
    lines = path.read_text(encoding="utf-8").splitlines()
    head = []
    for line in lines:
        if not line.startswith("#"):
            break
        head.append(line)
    assert len(head) >= 6, "a comment block saying what is modelled and what the numbers mean"
    assert lines[len(head) :][0].startswith("name:")
    assert f"](../{path.relative_to(SPECS.parent).as_posix()})" in EXAMPLES_MD.read_text(encoding="utf-8")


def test_the_examples_cover_every_contact_type_and_joint_model():
    mechs = [spec(p.stem) for p in SPEC_FILES]
    assert len(mechs) >= 15
    kinds = {(bool(m.get("planar")), c["type"]) for m in mechs for c in m["contacts"]}
    assert {k for _, k in kinds} == set(M.CONTACT_TYPES)
    for joint_model in ("revolute", "prismatic"):  # Table 2 in 2D and in 3D
        assert (True, joint_model) in kinds and (False, joint_model) in kinds
    joints = {(bool(m.get("planar")), j["type"]) for m in mechs for lb in m["limbs"] for j in lb["joints"]}
    assert (True, "prismatic") in joints and (False, "prismatic") in joints
    assert {lb.get("convention", "standard") for m in mechs for lb in m["limbs"]} == {"standard", "modified", "urdf"}
    kinds_of_joint = {j["type"] for m in mechs for lb in m["limbs"] for j in lb["joints"]}
    assert "fixed" in kinds_of_joint and any("mimic" in j for m in mechs for lb in m["limbs"] for j in lb["joints"])
    assert {m.get("angle_unit", "rad") for m in mechs} == {"rad", "deg"}
    assert any(m.get("weights") for m in mechs)


def test_the_docs_table_has_the_tools_numbers():
    """Each row of docs/examples.md quotes the kinematic eigenvalues of its file (4 digits)."""
    text = EXAMPLES_MD.read_text(encoding="utf-8")
    for path in SPEC_FILES:
        row = next(line for line in text.splitlines() if line.startswith(f"| [`{path.stem}`]"))
        kin = analyze(path.stem)["kinematic"].eigenvalues
        if not len(kin):
            assert "| none |" in row, path.stem
        for value in (kin[0], kin[-1]) if len(kin) else ():
            assert f"{value:.4g}" in row, (path.stem, f"{value:.4g}")


# --- Fig. 1: the four-bar linkage, in both modellings ---------------------------------------


def fourbar_rates(mech: M.Mech) -> dict[str, float]:
    """Four-bar velocity analysis, crank at 1 rad/s: rocker rate w4, coupler rate w3 and |u|^2."""
    A0 = M.vec3(limb(mech, "A")["base"]["position"])[:2]
    D0 = M.vec3(limb(mech, "B")["base"]["position"])[:2]
    if len(limb(mech, "A")["joints"]) == 1:  # Fig. 1(b): the pins are the contacts
        B, C = contact_point(mech, "j2")[:2], contact_point(mech, "j3")[:2]
    else:  # Fig. 1(c)/(d): the pins are the second joints of the fingers
        B, C = joint_axes(mech, "A")[1][0][:2], joint_axes(mech, "B")[1][0][:2]
    v_B = perp(B - A0)
    # v_C = w4 Z x (C - D0) = v_B + w3 Z x (C - B)
    w4, w3 = np.linalg.solve(np.column_stack([perp(C - D0), -perp(C - B)]), v_B)
    p = M.vec3(mech["object"]["position"])[:2]
    return {"w1": 1.0, "w3": float(w3), "w4": float(w4), "u2": planar_twist_norm2(v_B, w3, B, p)}


def test_fourbar_fig1b_closed_form_and_counts():
    """Both cranks actuated, pins as soft-finger contacts: q_a = 2, q_p = 0, t = 4."""
    r = analyze("fourbar_fig1b")
    f = fourbar_rates(spec("fourbar_fig1b"))
    lam = f["u2"] / (f["w1"] ** 2 + f["w4"] ** 2)
    assert_allclose(r["kinematic"].eigenvalues, [lam], rtol=1e-10)
    # no passive joint: the coordinated motion is one of actuators and object only (x23)
    assert r.mobility == mobility(dof=1, coordinated=1, actuated_object_coordinated=1)
    assert r.statics == statics(internal=1, equilibrium=1, structural=2)
    assert r["active_force"].zero == 1 and r["passive_force"].infinite == 2
    assert_dual(r)


def test_fourbar_fig1d_is_fig1b_with_the_pins_as_joints():
    """Same linkage and actuation, modelled as two two-joint fingers welded to the coupler: same
    dof and coordinated motions and the same six indices; the motion now needs the passive joints
    (x22 instead of x23), and the welds add two internal contact moments that the pins cannot
    carry (ker G is 3, not 1; equilibrium internal forces and T = ker J_p^T are the same)."""
    rb, rd = analyze("fourbar_fig1b"), analyze("fourbar_fig1d")
    for key in ("dof", "redundancy", "indeterminacy", "coordinated"):
        assert rd.mobility[key] == rb.mobility[key], key
    assert rd.mobility == mobility(dof=1, coordinated=1, all_coordinated=1)
    assert rd.statics == {**rb.statics, "internal_forces": 3}
    assert rd.assembly.t - rd.assembly.J_p.shape[1] == rb.assembly.t  # dim T = 6 - 2 = 4
    for name in M.INDEX_NAMES:
        a, b = rb[name], rd[name]
        assert (a.zero, a.infinite) == (b.zero, b.infinite), name
        assert_allclose(b.eigenvalues, a.eigenvalues, rtol=RTOL, err_msg=name)
    f = fourbar_rates(spec("fourbar_fig1d"))
    assert_allclose(rd["kinematic"].eigenvalues, [f["u2"] / (1 + f["w4"] ** 2)], rtol=1e-10)


def test_fourbar_planar_soft_finger_is_a_revolute_pin():
    """In 2D a soft finger transmits I2 only: spelled as a planar revolute joint-contact, Fig. 1(b)
    gives identical results, matrices included."""
    mech = spec("fourbar_fig1b")
    pins = M.copy_mech(mech)
    for c in pins["contacts"]:
        c["type"] = "revolute"
    r1, r2 = analyze(mech), analyze(pins)
    assert_same_analysis(r1, r2)
    assert_allclose(r2.assembly.H, r1.assembly.H, atol=0)
    assert_allclose(r2.assembly.G, r1.assembly.G, atol=1e-15)


def test_fourbar_fig1c_middle_joint_actuated():
    """Only j2 (crank-coupler) actuated: its rate is the coupler's rate relative to the crank."""
    r = analyze("fourbar_fig1c")
    f = fourbar_rates(spec("fourbar_fig1c"))
    assert_allclose(r["kinematic"].eigenvalues, [f["u2"] / (f["w3"] - f["w1"]) ** 2], rtol=1e-10)
    assert r.mobility == mobility(dof=1, coordinated=1, all_coordinated=1)
    # the squeeze along the coupler would turn the passive j1: no equilibrium internal force
    assert r.statics == statics(internal=3, equilibrium=0, structural=2)
    assert r["passive_force"].infinite == 2
    assert_dual(r)


# --- the five-bar at its singularities --------------------------------------------------------


def fivebar_points(mech: M.Mech) -> dict[str, np.ndarray]:
    A, B = joint_axes(mech, "A"), joint_axes(mech, "B")
    return {
        "j1": A[0][0][:2],
        "j2": A[1][0][:2],
        "j5": B[0][0][:2],
        "j4": B[1][0][:2],
        "j3": B[2][0][:2],
        "p": M.vec3(mech["object"]["position"])[:2],
    }


def test_singular_fivebars_keep_the_link_lengths_of_fivebar_a():
    ref = fivebar_points(M.fivebar("a"))
    length = lambda P, a, b: float(np.linalg.norm(P[a] - P[b]))  # noqa: E731
    for stem in ("fivebar_a_parallel_singularity", "fivebar_a_serial_singularity"):
        P = fivebar_points(spec(stem))
        for a, b in (("j1", "j2"), ("j2", "j3"), ("j3", "j4"), ("j4", "j5"), ("j5", "j1")):
            assert length(P, a, b) == pytest.approx(length(ref, a, b), abs=1e-6), (stem, a, b)


def test_fivebar_parallel_singularity():
    """Object j2-j3 and link j3-j4 aligned (j4 on the segment j2-j3). With the actuators locked j2
    and j4 stand still and the object can turn about j2 (indeterminacy 1, x32). The actuators must
    keep |j2 j4| fixed to first order, (v4 - v2) . e = 0, so they drive one motion only; the
    kinematic eigenvalue is the worst case over the free turn:
    min_w |v2 + w Z x (p - j2)|^2 + w^2 = |v2|^2 - (v2 . r)^2 / (1 + |r|^2), per |q_a|^2."""
    mech = spec("fivebar_a_parallel_singularity")
    P = fivebar_points(mech)
    e = (P["j3"] - P["j2"]) / np.linalg.norm(P["j3"] - P["j2"])
    assert abs(cross2(P["j4"] - P["j2"], e)) < 1e-14  # aligned to round-off
    g1, g5 = perp(P["j2"] - P["j1"]), perp(P["j4"] - P["j5"])  # v2 = w1 g1, v4 = w5 g5
    w1, w5 = g5 @ e, g1 @ e  # the admissible actuator rates: (w5 g5 - w1 g1) . e = 0
    v2 = w1 * g1
    rr = perp(P["p"] - P["j2"])
    lam = (v2 @ v2 - (v2 @ rr) ** 2 / (1 + rr @ rr)) / (w1**2 + w5**2)
    r = analyze("fivebar_a_parallel_singularity")
    assert_allclose(r["kinematic"].eigenvalues, [lam], rtol=1e-9)
    assert r.mobility == mobility(
        dof=2, indeterminacy=1, coordinated=1, passive_object_indeterminate=1, all_coordinated=1
    )
    assert r.statics == statics(internal=3, equilibrium=1, structural=1)
    # R_pk: the free turn costs no actuator speed; its twist is a rotation about j2
    ix = r["kinematic_passive"]
    assert ix.infinite == 1
    turn = np.array([*perp(P["p"] - P["j2"]), 1.0])
    assert_allclose(np.abs(ix.infinite_task[0]), np.abs(turn) / np.linalg.norm(turn), atol=1e-9)
    # the tension along the aligned links loads no passive joint: a torque that gives no wrench
    assert r["active_force"].zero == 1
    assert_dual(r)
    # what changed from the regular configuration
    a = analyze("fivebar_a")
    assert (a.mobility["indeterminacy"], a.mobility["coordinated"], len(a["kinematic"].eigenvalues)) == (
        0,
        2,
        2,
    )
    assert (a.statics["equilibrium_internal"], a["kinematic_passive"].infinite) == (0, 0)


def test_fivebar_parallel_singularity_needs_its_digits():
    """Rounded to 6 decimals the links miss alignment by ~1e-9 rad: the configuration is then
    regular, and the tool says the decision was close (margin < 100) and what it finds there."""
    mech = spec("fivebar_a_parallel_singularity")
    for lb in mech["limbs"]:
        for j in lb["joints"]:
            j["theta"] = round(j["theta"], 6)
    r = analyze(mech)
    assert r.mobility["indeterminacy"] == 0 and r.analysis.margin < 100
    assert any("may change with another tolerance" in w for w in r.warnings)
    assert r["kinematic"].eigenvalues[0] > 1e12  # the nearly free turn, nearly for free
    assert manipcli.analyze(mech, tol=1e-7).mobility["indeterminacy"] == 1


def test_fivebar_serial_singularity():
    """Limb B folded (theta4 = 180 deg): j5, j4, j3 on one line, so limb B moves j3 only across that
    line. With the object locked j5 can still turn (x21 = 1, the zero of R_ak); the object's motion
    follows from j1 alone: v3 = v2 + w Z x (j3 - j2) with v3 . e = 0, so lambda = |u|^2 at w1 = 1;
    a force along the folded limb loads no joint (a second structural wrench)."""
    mech = spec("fivebar_a_serial_singularity")
    assert limb(mech, "B")["joints"][1]["theta"] == pytest.approx(math.pi, abs=1e-15)
    P = fivebar_points(mech)
    e = (P["j4"] - P["j5"]) / np.linalg.norm(P["j4"] - P["j5"])
    assert abs(cross2(P["j3"] - P["j5"], e)) < 1e-14
    v2 = perp(P["j2"] - P["j1"])
    w = -(v2 @ e) / (perp(P["j3"] - P["j2"]) @ e)
    lam = planar_twist_norm2(v2, w, P["j2"], P["p"])
    r = analyze("fivebar_a_serial_singularity")
    assert_allclose(r["kinematic"].eigenvalues, [lam], rtol=1e-9)
    assert r.mobility == mobility(dof=2, coordinated=2, actuated_passive_coordinated=1, all_coordinated=1)
    assert r.statics == statics(internal=3, structural=2)
    ak = r["kinematic_active"]
    assert ak.zero == 1 and ak.eigenvalues[-1] == 0.0
    assert_allclose(np.abs(ak.joint[-1]), [0.0, 1.0], atol=1e-12)  # j5 alone
    assert r["passive_force"].infinite == 2
    assert_dual(r)


# --- Stewart platform ---------------------------------------------------------------------------


def test_stewart_against_the_legs_inverse_jacobian():
    """Leg rates l_dot = J u with rows [n_i^T, ((a_i - p) x n_i)^T]: R = eig((J^T J)^-1), the force
    indices eig(J^T J). Heave is the smallest: every leg at cos(29.53 deg) of the lift speed."""
    mech = spec("stewart")
    p = M.vec3(mech["object"]["position"])
    rows = []
    for i in range(6):
        a = contact_point(mech, f"c{i + 1}")
        b = M.vec3(limb(mech, f"leg{i + 1}")["base"]["position"])
        n = (a - b) / np.linalg.norm(a - b)
        rows.append(np.concatenate([n, np.cross(a - p, n)]))
    J = np.array(rows)
    r = analyze("stewart")
    kin = descending(np.linalg.eigvalsh(np.linalg.inv(J.T @ J)))
    for name in ("kinematic", "kinematic_active", "kinematic_passive"):
        assert_allclose(r[name].eigenvalues, kin, rtol=1e-9, err_msg=name)
    for name in ("active_force", "passive_force", "force_worst_optimized"):
        assert_allclose(r[name].eigenvalues, descending(np.linalg.eigvalsh(J.T @ J)), rtol=1e-9, err_msg=name)
    cos_tilt = J[0, 2]
    assert r["kinematic"].eigenvalues[-1] == pytest.approx(1 / (6 * cos_tilt**2), rel=1e-9)
    # each leg spins freely about its own axis: the passive redundancy of the paper
    assert r.mobility == mobility(dof=12, indeterminacy=6, coordinated=6, passive_free=6, all_coordinated=6)
    assert r.statics == statics(internal=12)


# --- redundant planar 4R ------------------------------------------------------------------------


def test_redundant_4r_against_its_jacobian():
    mech = spec("redundant_4r")
    p = M.vec3(mech["object"]["position"])
    J = point_jacobian(mech, "arm", p)[[0, 1, 5]]  # [vx, vy, wz]
    r = analyze("redundant_4r")
    assert_allclose(r["kinematic"].eigenvalues, descending(np.linalg.eigvalsh(J @ J.T)), rtol=1e-10)
    ak = r["kinematic_active"]  # R_ak = eig(J^T J): the three above and the self-motion's zero
    assert ak.zero == 1 and ak.eigenvalues[-1] == 0.0
    assert_allclose(ak.eigenvalues[:3], r["kinematic"].eigenvalues, rtol=1e-10)
    self_motion = scipy.linalg.null_space(J)[:, 0]
    assert_allclose(np.abs(ak.joint[-1]), np.abs(self_motion), atol=1e-10)
    assert_allclose(J @ ak.joint[-1], 0, atol=1e-12)
    assert r.mobility == mobility(dof=4, redundancy=1, coordinated=3, actuated_object_coordinated=3)
    assert r.statics == statics()
    assert_dual(r)


# --- planar two-finger grasp, frictionless points ------------------------------------------------


def test_two_finger_frictionless_grasp():
    """Antipodal frictionless points on one line through p: the object slides along y and spins
    about p with the fingers locked (2 infinite eigenvalues of R_pk), each fingertip slides along
    its face with the object still (2 zero eigenvalues of R_ak). Pushing along x: a finger's normal
    speed is a_i . q_i with a_i = J_i^T n_i, so min |q|^2 at object speed s is s^2 sum 1/|a_i|^2."""
    mech = spec("two_finger_frictionless")
    p = M.vec3(mech["object"]["position"])
    gains, points, normals = [], [], []
    for name, contact in (("left", "cL"), ("right", "cR")):
        c = contact_point(mech, contact)
        n = M.unit(M.vec3(next(k for k in mech["contacts"] if k["name"] == contact)["normal"]))
        gains.append(point_jacobian(mech, name, c)[:3].T @ n)
        points.append(c[:2])
        normals.append(n[:2])
    assert abs(points[0][1] - points[1][1]) < 1e-12  # antipodal: both normals on one line
    lam = 1.0 / sum(1.0 / (a @ a) for a in gains)
    r = analyze("two_finger_frictionless")
    assert_allclose(r["kinematic"].eigenvalues, [lam], rtol=1e-10)
    pk = r["kinematic_passive"]
    assert pk.infinite == 2
    # the two infinite directions are orthonormal (identity W_u); any basis of their plane will do
    assert_allclose(pk.infinite_task @ pk.infinite_task.T, np.eye(2), atol=1e-12)
    for u in pk.infinite_task:  # no normal speed at either contact: they slide past the fingers
        for c, n in zip(points, normals, strict=True):
            assert abs(n @ (u[:2] + u[2] * perp(c - p[:2]))) < 1e-12
    ak = r["kinematic_active"]
    assert ak.zero == 2 and len(ak.eigenvalues) == 3
    for joint in ak.joint[1:]:  # tangential fingertip motions: no normal speed at either finger
        assert_allclose([gains[0] @ joint[:2], gains[1] @ joint[2:]], 0, atol=1e-12)
    assert r.mobility == mobility(
        dof=5, redundancy=2, indeterminacy=2, coordinated=1, object_free=2, actuated_object_coordinated=1
    )
    assert r.statics == statics(internal=1, equilibrium=1)  # the squeeze
    assert_dual(r)


# --- spatial three-finger hand, soft fingers, passive distal joints, weights --------------------


def test_three_finger_soft_against_the_per_finger_inverse():
    """Each finger has 4 joints against its contact's 4 rows (fingertip velocity and the spin
    about the normal), so an object twist u fixes every joint rate: F_i q_i = [v + w x (c_i - p);
    n_i . w] with F_i the finger's 4x4 [J_v; n_i^T J_w]. No redundancy or indeterminacy, so the
    index is the pencil (Wu, A^T Wq A) with q_a = A u."""
    mech = spec("three_finger_soft")
    p = M.vec3(mech["object"]["position"])
    W = M.weights_of(mech)
    rows_a = []
    for k in (1, 2, 3):
        c = contact_point(mech, f"c{k}")
        n = M.unit(mech["contacts"][k - 1]["normal"])
        Jc = point_jacobian(mech, f"f{k}", c)
        F = np.vstack([Jc[:3], n @ Jc[3:]])
        assert np.linalg.cond(F) < 1e3
        S = np.array(
            [[0, -(c - p)[2], (c - p)[1]], [(c - p)[2], 0, -(c - p)[0]], [-(c - p)[1], (c - p)[0], 0]]
        )
        # contact velocity from the object twist: v + w x (c - p) = v - S(c - p) w
        E = np.vstack([np.hstack([np.eye(3), -S]), np.concatenate([np.zeros(3), n])])
        Q = np.linalg.solve(F, E)  # joint rates of finger k per object twist, shape (4, 6)
        rows_a.append(Q[:3])  # abduction, MCP, PIP are actuated; DIP is passive
    A = np.vstack(rows_a)
    kin = scipy.linalg.eigh(W["Wu"], A.T @ W["Wq"] @ A, eigvals_only=True)[::-1]
    r = analyze("three_finger_soft")
    for name in ("kinematic", "kinematic_active", "kinematic_passive"):
        assert_allclose(r[name].eigenvalues, kin, rtol=1e-9, err_msg=name)
    # Ww = Wu^-1 and Wtau = Wq^-1 (= I): the force indices are the reciprocals (section 4.3)
    assert_allclose(W["Ww"] @ W["Wu"], np.eye(6), rtol=1e-12)
    assert_dual(r)
    # the weights enter: with identity weights the eigenvalues differ
    plain = M.copy_mech(mech)
    plain.pop("weights")
    assert not np.allclose(analyze(plain)["kinematic"].eigenvalues, kin, rtol=1e-2)
    assert r.mobility == mobility(dof=6, coordinated=6, all_coordinated=3, actuated_object_coordinated=3)
    assert r.statics == statics(internal=6, equilibrium=3)
    assert r["active_force"].zero == 3


# --- hyperstatic parallelogram --------------------------------------------------------------------


def test_hyperstatic_parallelogram():
    """Three equal parallel cranks: the coupler translates, at L w1 at every point (lambda = L^2).
    Two cranks give the same motion; the third closes a second loop and adds one self-stress."""
    mech = spec("hyperstatic_parallelogram")
    L = limb(mech, "crank1")["joints"][0]["a"]
    r = analyze("hyperstatic_parallelogram")
    assert_allclose(r["kinematic"].eigenvalues, [L**2], rtol=1e-12)
    assert_allclose(r["force_worst_optimized"].eigenvalues, [1 / L**2], rtol=1e-12)
    assert r.mobility == mobility(dof=1, coordinated=1, all_coordinated=1)
    assert r.statics == statics(internal=3, equilibrium=1, structural=3, hyperstatic=1)
    assert r["passive_force"].infinite == 2 and r["active_force"].zero == 0
    # the self-stress by hand: forces f_i along the cranks at the pins, sum f_i = 0 and no moment
    pins = [contact_point(mech, f"pin{i}")[:2] for i in (1, 2, 3)]
    e = np.array([math.cos(math.radians(60)), math.sin(math.radians(60))])
    B = np.array([[1.0, 1.0, 1.0], [cross2(c, e) for c in pins]])
    assert scipy.linalg.null_space(B).shape[1] == 1
    # second model: without the third crank, the same motion and indices, and isostatic
    two = M.copy_mech(mech)
    two["limbs"] = two["limbs"][:2]
    two["contacts"] = two["contacts"][:2]
    r2 = analyze(two)
    assert r2.statics == statics(internal=1, structural=2) and r2.warnings == []
    for name in M.INDEX_NAMES:
        assert_allclose(r2[name].eigenvalues, r[name].eigenvalues, rtol=1e-10, err_msg=name)
        assert (r2[name].zero, r2[name].infinite) == (r[name].zero, r[name].infinite), name


# --- slider-crank ----------------------------------------------------------------------------------


def test_slider_crank_against_the_textbook_formula():
    mech = spec("slider_crank")
    rows = limb(mech, "crank")["joints"]
    r_c, l_r = rows[0]["a"], rows[1]["a"]
    th = math.radians(rows[0]["theta"])
    s = r_c * math.sin(th)
    x_dot = -r_c * math.sin(th) - r_c * s * math.cos(th) / math.sqrt(l_r**2 - s**2)
    # and from the joint positions: v_pin = Z x B + w Z x (pin - B), with v_pin . y = 0
    (o1, _, _), (o2, _, _) = joint_axes(mech, "crank")
    B, pin = o2[:2], contact_point(mech, "wrist_pin")[:2]
    w = -perp(B - o1[:2])[1] / perp(pin - B)[1]
    v_pin = perp(B - o1[:2]) + w * perp(pin - B)
    assert v_pin[0] == pytest.approx(x_dot, rel=1e-7)
    r = analyze("slider_crank")
    assert_allclose(r["kinematic"].eigenvalues, [v_pin[0] ** 2], rtol=1e-10)
    assert r.mobility == mobility(dof=1, coordinated=1, all_coordinated=1)
    assert r.statics == statics(internal=1, structural=2)
    assert r["passive_force"].infinite == 2
    assert_dual(r)


# --- planar 3-RPR ----------------------------------------------------------------------------------


def test_planar_3rpr_against_the_legs_inverse_jacobian():
    mech = spec("planar_3rpr")
    p = M.vec3(mech["object"]["position"])[:2]
    rows = []
    for i in (1, 2, 3):
        a = contact_point(mech, f"pin{i}")[:2]
        o, z, revolute = joint_axes(mech, f"leg{i}")[1]
        assert not revolute and abs(z[2]) < 1e-12  # the prismatic joint slides in the plane
        b = M.vec3(limb(mech, f"leg{i}")["base"]["position"])[:2]
        n = (a - b) / np.linalg.norm(a - b)
        assert_allclose(z[:2], n, atol=1e-12)
        rows.append([n[0], n[1], cross2(a - p, n)])
    J = np.array(rows)
    r = analyze("planar_3rpr")
    assert_allclose(
        r["kinematic"].eigenvalues, descending(np.linalg.eigvalsh(np.linalg.inv(J.T @ J))), rtol=1e-9
    )
    assert_allclose(r["active_force"].eigenvalues, descending(np.linalg.eigvalsh(J.T @ J)), rtol=1e-9)
    assert r.mobility == mobility(dof=3, coordinated=3, all_coordinated=3)
    assert r.statics == statics(internal=3)


# --- block on a frictionless table ------------------------------------------------------------------


def test_block_on_table():
    """The fingertip point c moves horizontally at v (2 components, q = J_v^-1 [v; 0]); the block
    follows with any spin w about the vertical: u = [v + w Z x (p - c); 0, 0, w]. Worst case over
    w: |u|^2 = v^T (I - rr^T / (1 + |r|^2)) v with r = Z x (p - c)."""
    mech = spec("block_on_table")
    p = M.vec3(mech["object"]["position"])
    c = contact_point(mech, "fingertip")
    J_v = point_jacobian(mech, "arm", c)[:3]
    rr = np.cross([0.0, 0.0, 1.0], p - c)[:2]
    num = np.eye(2) - np.outer(rr, rr) / (1 + rr @ rr)
    Jinv = np.linalg.inv(J_v)[:, :2]
    lam = scipy.linalg.eigh(num, Jinv.T @ Jinv, eigvals_only=True)[::-1]
    r = analyze("block_on_table")
    assert_allclose(r["kinematic"].eigenvalues, lam, rtol=1e-9)
    assert r.mobility == mobility(
        dof=3, indeterminacy=1, coordinated=2, object_free=1, actuated_object_coordinated=2
    )
    assert r.statics == statics(internal=1, equilibrium=1, structural=3)
    assert r["passive_force"].infinite == 3 and r["active_force"].zero == 1
    assert r["kinematic_passive"].infinite == 1  # the spin about the fingertip
    assert_dual(r)


# --- rolling pin ---------------------------------------------------------------------------------------


def test_rolling_pin():
    """Rolling about the contact line at w: the axis moves at r w, so does the pusher; u = [r w, 0,
    0, 0, w, 0] at p on the axis: lambda = (r^2 + 1) / r^2 (m/s and rad/s per m/s)."""
    mech = spec("rolling_pin")
    radius = mech["object"]["position"][2] - mech["contacts"][1]["position"][2]
    r = analyze("rolling_pin")
    assert_allclose(r["kinematic"].eigenvalues, [(radius**2 + 1) / radius**2], rtol=1e-10)
    assert r.mobility == mobility(dof=1, coordinated=1, actuated_object_coordinated=1)
    assert r.statics == statics(structural=5)
    assert r["passive_force"].infinite == 5
    assert_dual(r)


# --- cam and follower: a flat face is hyperstatic, a crowned one is not ----------------------------


def test_cam_followers():
    flat, crowned = analyze("cam_flat_follower"), analyze("cam_crowned_follower")
    mech = spec("cam_flat_follower")
    c = contact_point(mech, "face")
    o, z, _ = joint_axes(mech, "cam")[0]
    assert_allclose(z, [1, 0, 0], atol=1e-15)  # the shaft along x
    lift = np.cross(z, c - o)[2]  # follower speed per rad/s of the shaft
    for r in (flat, crowned):
        assert_allclose(r["kinematic"].eigenvalues, [lift**2], rtol=1e-10)
        assert r.mobility == mobility(dof=1, coordinated=1, actuated_object_coordinated=1)
        assert_dual(r)
    assert flat.statics == statics(internal=1, equilibrium=1, structural=6, hyperstatic=1)
    assert crowned.statics == statics(structural=5)
    for name in M.INDEX_NAMES:
        assert_allclose(flat[name].eigenvalues, crowned[name].eigenvalues, rtol=1e-10, err_msg=name)
        assert flat[name].infinite == crowned[name].infinite, name


# --- door ----------------------------------------------------------------------------------------------


def test_door_against_the_arm_jacobian():
    """The door turns at w about its hinge axis; the fingertip at c moves at w z x (c - h) and the
    arm needs q = J_v^-1 of that; with p on the hinge axis |u| = |w|."""
    mech = spec("door")
    c = contact_point(mech, "handle")
    hinge = mech["contacts"][1]
    h, z = M.vec3(hinge["position"]), M.unit(hinge["axis"])
    J_v = point_jacobian(mech, "arm", c)[:3]
    q = np.linalg.solve(J_v, np.cross(z, c - h))
    r = analyze("door")
    assert_allclose(r["kinematic"].eigenvalues, [1 / (q @ q)], rtol=1e-10)
    assert r.mobility == mobility(dof=1, coordinated=1, actuated_object_coordinated=1)
    assert r.statics == statics(internal=2, equilibrium=2, structural=5)
    assert r["active_force"].zero == 2 and r["passive_force"].infinite == 5
    assert_dual(r)


# --- PUMA 560: standard and modified DH, degrees and radians -----------------------------------------

PUMA = ("puma560_standard_deg", "puma560_modified_deg", "puma560_standard_rad")


def test_puma_descriptions_place_every_frame_alike():
    ref = spec(PUMA[0])
    links_ref, axes_ref = M.chain(ref, ref["limbs"][0])
    for stem in PUMA[1:]:
        mech = spec(stem)
        links, axes = M.chain(mech, mech["limbs"][0])
        assert_allclose(links[-1], links_ref[-1], atol=1e-15, err_msg=stem)  # the flange frame
        for (o, z, _), (o_ref, z_ref, _) in zip(axes, axes_ref, strict=True):
            assert_allclose(z, z_ref, atol=1e-15, err_msg=stem)  # the same joint axis line:
            assert_allclose(np.cross(o - o_ref, z), 0, atol=1e-15, err_msg=stem)  # (origins slide on it)


def test_puma_descriptions_give_identical_results():
    results = [analyze(stem).to_dict() for stem in PUMA]
    for d in results:
        for key in ("name", "file", "rank"):
            d.pop(key)
    for stem, d in zip(PUMA[1:], results[1:], strict=True):
        diffs = compare(results[0], d, rtol=1e-10, atol=1e-12)
        assert not diffs, stem + "\n" + "\n".join(x.format() for x in diffs)


def test_puma_against_its_jacobian():
    mech = spec(PUMA[0])
    J = point_jacobian(mech, "puma", M.vec3(mech["object"]["position"]))
    r = analyze(PUMA[0])
    assert_allclose(r["kinematic"].eigenvalues, descending(np.linalg.eigvalsh(J @ J.T)), rtol=1e-9)
    assert r.mobility == mobility(dof=6, coordinated=6, actuated_object_coordinated=6)
    assert r.statics == statics()
    assert_dual(r)


# --- data that must not matter -----------------------------------------------------------------


def test_contact_data_that_do_not_matter():
    """A weld is the same weld at any point of the tool, a hinge at any point of its axis, a rail
    at any point of its line; a ground contact may sit on a limb of its own, and link-0 data may
    be given in the (rotated) base frame instead of the world."""
    variants = []
    puma = spec("puma560_standard_deg")
    alt = M.copy_mech(puma)
    alt["contacts"][0]["position"] = [0.3, -0.2, 0.5]
    variants.append((puma, alt))
    door = spec("door")
    alt = M.copy_mech(door)
    alt["contacts"][1]["position"] = [0, 0, 0.3]
    variants.append((door, alt))
    alt = M.copy_mech(door)
    alt["limbs"].append({"name": "floor", "joints": []})
    alt["contacts"][1]["limb"] = "floor"
    variants.append((door, alt))
    crank = spec("slider_crank")
    alt = M.copy_mech(crank)
    alt["contacts"][1]["position"] = [1.5, 0]
    variants.append((crank, alt))
    pin = spec("rolling_pin")
    T = M.base_matrix(pin, pin["limbs"][0])
    R, o = T[:3, :3], T[:3, 3]
    alt = M.copy_mech(pin)
    table = alt["contacts"][1]
    table["frame"] = "link"
    table["position"] = M.plain(R.T @ (np.array(table["position"]) - o))
    for key in ("normal", "tangent"):
        table[key] = M.plain(R.T @ np.array(table[key]))
    variants.append((pin, alt))
    for original, variant in variants:
        assert_same_analysis(analyze(original), analyze(variant), original["name"])
