"""The URDF-style joint form (``convention: urdf``): origin and axis, fixed joints, mimic joints.

Each result is held against something independent of the package's kinematics: the same chain in
standard DH (the rows turned into origins by hand, with scipy's rotations), a closed form of a
mimic-coupled arm by finite differences of its hand-written forward kinematics, and the statics of
a parallel gripper worked by hand. Bad files get located messages.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

import manipcli
from manipcli.errors import InputError

import mechanisms as M
from conftest import SPECS
from test_invariance import assert_same_analysis, rigid_motion
from test_loader import assert_located


def _origin(T: np.ndarray) -> dict:
    """A 4x4 pose as URDF's ``xyz`` and ``rpy`` (fixed x, y, z axes)."""
    return {"xyz": T[:3, 3].tolist(), "rpy": Rotation.from_matrix(T[:3, :3]).as_euler("xyz").tolist()}


def urdf_form(limb: dict) -> dict:
    """A standard-DH limb (angles in radians) written as ``convention: urdf``.

    Row k is ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``: the constant part before the motion (``Rz(theta)``
    of a prismatic joint, ``Tz(d)`` of a revolute one commutes with its motion) goes into the origin of
    joint k, the part after it (``Tx(a) Rx(alpha)``) into the origin of the next joint, and the last
    row's into a fixed joint whose child is the DH limb's last link.
    """
    joints, carry = [], np.eye(4)
    for j in limb["joints"]:
        theta, d = j.get("theta", 0.0), j.get("d", 0.0)
        before = M.homogeneous(Rotation.from_rotvec([0, 0, theta]).as_matrix(), np.zeros(3)) if j["type"] == "prismatic" else (
            M.homogeneous(np.eye(3), np.array([0.0, 0.0, d]))
        )
        out = {"name": j["name"], "type": j["type"], "actuated": j["actuated"], "axis": [0.0, 0.0, 1.0]}
        out["origin"] = _origin(carry @ before)
        out["theta" if j["type"] == "revolute" else "d"] = theta if j["type"] == "revolute" else d
        joints.append(out)
        carry = M.homogeneous(Rotation.from_rotvec([j.get("alpha", 0.0), 0, 0]).as_matrix(), np.array([j.get("a", 0.0), 0.0, 0.0]))
    joints.append({"name": f"{limb['name']}_end", "type": "fixed", "origin": _origin(carry), "child": f"{limb['name']}_end"})
    return {"name": limb["name"], "base": limb.get("base", {}), "convention": "urdf", "joints": joints}


def random_arms(rng: np.random.Generator, spatial: bool = True) -> dict:
    """Two random standard-DH arms with some passive and prismatic joints holding one object."""
    limbs = []
    for name, n in (("A", 4), ("B", 3)):
        joints = []
        for k in range(n):
            kind = "prismatic" if rng.random() < 0.25 else "revolute"
            joints.append(
                {
                    "name": f"{name}{k}", "type": kind, "actuated": bool(rng.random() < 0.6),
                    "theta": float(rng.uniform(-3, 3)), "d": float(rng.uniform(-1, 1)),
                    "a": float(rng.uniform(0.2, 1)), "alpha": float(rng.uniform(-3, 3)),
                }
            )
        base = {"position": rng.normal(size=3).tolist(), "rpy": rng.uniform(-1, 1, size=3).tolist()}
        limbs.append({"name": name, "base": base, "joints": joints})
    return {
        "name": "two-arms", "object": {"position": rng.normal(size=3).tolist()}, "limbs": limbs,
        "contacts": [
            {"name": "cA", "limb": "A", "type": "soft_finger", "normal": M.unit(rng.normal(size=3)).tolist()},
            {"name": "cB", "limb": "B", "type": "complete", "position": rng.normal(size=3).tolist()},
        ],
    }


# --- the same chain in DH and in the URDF form ------------------------------------------------


def test_the_puma_in_urdf_form_equals_the_dh_table():
    assert_same_analysis(manipcli.analyze(SPECS / "puma560_standard_rad.yaml"), manipcli.analyze(SPECS / "puma560_urdf.yaml"))


@pytest.mark.parametrize("seed", range(12))
def test_random_dh_arms_equal_their_urdf_form(seed):
    mech = random_arms(np.random.default_rng(seed))
    urdf = {**M.copy_mech(mech), "limbs": [urdf_form(lb) for lb in mech["limbs"]]}
    for c in urdf["contacts"]:  # the DH limb's last link is the fixed joint's child
        c["link"] = f"{c['limb']}_end"
    dh, ur = manipcli.analyze(mech), manipcli.analyze(urdf)
    assert_same_analysis(dh, ur, f"seed {seed}")
    assert_allclose(manipcli.matrices(urdf).J, manipcli.matrices(mech).J, atol=1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_a_urdf_form_mechanism_is_invariant_under_a_rigid_motion(seed):
    rng = np.random.default_rng(100 + seed)
    mech = random_arms(rng)
    urdf = {**M.copy_mech(mech), "limbs": [urdf_form(lb) for lb in mech["limbs"]]}
    T = M.homogeneous(M.random_rotation(rng), rng.normal(size=3))
    assert_same_analysis(manipcli.analyze(urdf), manipcli.analyze(rigid_motion(urdf, T)), f"seed {seed}")


def test_links_are_counted_with_the_fixed_joints_and_named_by_their_child():
    mech = random_arms(np.random.default_rng(7))
    urdf = {**M.copy_mech(mech), "limbs": [urdf_form(lb) for lb in mech["limbs"]]}
    named, counted = M.copy_mech(urdf), M.copy_mech(urdf)
    for c in named["contacts"]:
        c["link"] = f"{c['limb']}_end"
    for c, n in zip(counted["contacts"], (5, 4), strict=True):
        c["link"] = n  # 4 (3) moving joints and the fixed one
    assert_same_analysis(manipcli.analyze(named), manipcli.analyze(counted))


# --- mimic joints -----------------------------------------------------------------------------


def mimic_arm(q1: float, multiplier: float, offset: float, L1: float = 1.0, L2: float = 0.8) -> dict:
    """A planar 2R arm whose second joint follows the first, a complete contact at its tip."""
    return {
        "name": "mimic-2r", "planar": True, "object": {"position": [1.5, 0.3]},
        "limbs": [
            {
                "name": "f", "convention": "urdf",
                "joints": [
                    {"name": "j1", "type": "revolute", "actuated": True, "axis": [0, 0, 1], "theta": q1},
                    {"name": "j2", "type": "revolute", "axis": [0, 0, 1], "origin": {"xyz": [L1, 0, 0]},
                     "mimic": {"joint": "j1", "multiplier": multiplier, "offset": offset}},
                    {"name": "end", "type": "fixed", "origin": {"xyz": [L2, 0, 0]}, "child": "tip"},
                ],
            }
        ],
        "contacts": [{"name": "c", "limb": "f", "link": "tip", "type": "complete"}],
    }


@pytest.mark.parametrize(("q1", "multiplier", "offset"), [(0.4, 0.5, 0.2), (-1.1, -2.0, 0.0), (2.0, 1.0, -0.7)])
def test_a_mimic_joint_moves_with_its_leader(q1, multiplier, offset):
    """One joint variable: the kinematic eigenvalue is |u'|^2 per unit rate of j1, where u' is the
    object's twist at p from central differences of the tip pose (hand-written kinematics)."""

    def tip(t: float) -> np.ndarray:
        q2 = multiplier * t + offset
        return np.array([math.cos(t) + 0.8 * math.cos(t + q2), math.sin(t) + 0.8 * math.sin(t + q2), t + q2])

    h = 1e-6
    rate = (tip(q1 + h) - tip(q1 - h)) / (2 * h)
    r = np.array([1.5, 0.3]) - tip(q1)[:2]
    u = np.array([rate[0] - rate[2] * r[1], rate[1] + rate[2] * r[0], rate[2]])
    r_ = manipcli.analyze(mimic_arm(q1, multiplier, offset))
    assert r_.mobility["dof"] == 1 and r_.mobility["coordinated"] == 1
    assert_allclose(r_["kinematic"].eigenvalues, [u @ u], rtol=1e-8)
    assert manipcli.matrices(mimic_arm(q1, multiplier, offset)).J.shape == (3, 1)


def gripper(multiplier: float | None) -> dict:
    """Two fingers sliding along x from either side of an object held by two frictionless points
    at the height of p; the right finger follows the left one (``multiplier``) or is actuated."""
    right = {"name": "r", "type": "prismatic", "axis": [1, 0, 0]}
    if multiplier is None:
        right["actuated"] = True
    else:
        right["mimic"] = {"joint": "l", "multiplier": multiplier}
    return {
        "name": "gripper", "planar": True, "object": {"position": [0, 0]},
        "limbs": [
            {"name": "L", "base": {"position": [-1, 0]}, "convention": "urdf",
             "joints": [{"name": "l", "type": "prismatic", "actuated": True, "axis": [1, 0, 0], "d": 0.0}]},
            {"name": "R", "base": {"position": [1, 0]}, "convention": "urdf", "joints": [right]},
        ],
        "contacts": [
            {"name": "cl", "limb": "L", "type": "point", "normal": [1, 0]},
            {"name": "cr", "limb": "R", "type": "point", "normal": [-1, 0]},
        ],
    }


def test_a_gripper_whose_fingers_are_coupled_by_a_mimic_joint():
    """By hand, the rows n . (v_finger - v_object) = 0 are l' - u_x = 0 and -(r' - u_x) = 0 with
    r' = m l', so J = [1, -m]^T, and G = [[1, -1], [0, 0], [0, 0]] has the squeeze t = (1, 1) in
    its kernel (internal_forces 1), which loads the actuator by J^T t = 1 - m.
    m = -1 (the fingers close together): l' = u_x = 0, the object keeps y and its rotation
    (dof 2 = object_free 2, coordinated 0), and the squeeze loads the actuator: hyperstatic 0.
    m = +1 (they move alike): they carry the object along x (coordinated 1, u_x = l': kinematic
    eigenvalue 1) and the squeeze loads nothing: hyperstatic 1.
    Independent fingers: coordinated 1, and the squeeze is balanced by the actuators."""
    sym = manipcli.analyze(gripper(-1.0))
    assert (sym.mobility["dof"], sym.mobility["coordinated"], sym.mobility["object_free"]) == (2, 0, 2)
    assert (sym.statics["internal_forces"], sym.statics["structural"], sym.statics["hyperstatic"]) == (1, 1, 0)
    assert_allclose(manipcli.matrices(gripper(-1.0)).J, [[1.0], [1.0]], atol=1e-15)
    same = manipcli.analyze(gripper(1.0))
    assert (same.mobility["coordinated"], same.statics["internal_forces"], same.statics["hyperstatic"]) == (1, 1, 1)
    assert_allclose(same["kinematic"].eigenvalues, [1.0], rtol=1e-12)
    free = manipcli.analyze(gripper(None))
    assert (free.mobility["coordinated"], free.statics["structural"], free.statics["hyperstatic"]) == (1, 0, 0)
    sizes = [r.to_dict()["sizes"] for r in (free, same)]
    assert (sizes[0]["q_a"], sizes[1]["q_a"], sizes[1]["q_p"]) == (2, 1, 0)


# --- bad files --------------------------------------------------------------------------------

ARM = """\
name: arm
angle_unit: rad
object: {position: [1, 0, 0]}
limbs:
  - name: A
    convention: urdf
    joints:
      - {name: j1, type: revolute, actuated: true, axis: [0, 0, 1], theta: 0.1, child: l1}
      - {name: j2, type: revolute, actuated: false, origin: {xyz: [1, 0, 0]}, axis: [0, 1, 0], child: l2}
      - {name: tool, type: fixed, origin: {xyz: [0.5, 0, 0]}, child: flange}
  - name: B
    joints:
      - {name: k1, type: revolute, actuated: true, a: 1}
contacts:
  - {name: c, limb: A, link: flange, type: complete}
  - {name: d, limb: B, type: point, normal: [1, 0, 0]}
"""


def edit(old: str, new: str, text: str = ARM) -> str:
    assert text.count(old) == 1, old
    return text.replace(old, new)


def test_the_arm_loads():
    sizes = manipcli.analyze(manipcli.load_text(ARM)).to_dict()["sizes"]
    assert sizes == {"q_a": 2, "q_p": 1, "d": 6, "t": 7, "contacts": 2}


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        ("a: 1}", "a: 1, axis: [0, 0, 1]}", [("limbs[1].joints[0].axis", "[0, 0, 1]}", "`axis` is a key of `convention: urdf`")]),
        ("{name: k1, type: revolute", "{name: k1, type: fixed", [("limbs[1].joints[0].type", "fixed, actuated: true, a", "needs `convention: urdf`")]),
        ("theta: 0.1, child: l1", "theta: 0.1, alpha: 1, child: l1", [("limbs[0].joints[0].alpha", "1, child: l1", "is a DH key")]),
        ("type: fixed, origin", "type: fixed, actuated: true, origin", [("limbs[0].joints[2].actuated", "true, origin", "a fixed joint has no `actuated`")]),
        ("actuated: false, origin", "origin", [("limbs[0].joints[1].actuated", "{name: j2", "the required key 'actuated' is missing")]),
        ("actuated: false, origin", "mimic: {joint: j9}, origin", [("limbs[0].joints[1].mimic.joint", "j9}", "unknown joint 'j9'")]),
        ("actuated: false, origin", "actuated: false, mimic: {joint: j1}, origin", [("limbs[0].joints[1].actuated", "false, mimic", "it has no `actuated` of its own")]),
        ("axis: [0, 1, 0]", "axis: [0, 0, 0]", [("limbs[0].joints[1].axis", "[0, 0, 0]", "must not be the zero vector")]),
        ("theta: 0.1, child", "theta: 0.1, d: 2, child", [("limbs[0].joints[0].d", "2, child", "a revolute joint's value is `theta`")]),
        ("link: flange", "link: hand", [("contacts[0].link", "hand", "limb 'A' has no link 'hand' (its links: 'l1', 'l2', 'flange')")]),
        ("limb: B, type", "limb: B, link: k, type", [("contacts[1].link", "k, type", "its links have no names")]),
        ("link: flange", "link: 4", [("contacts[0].link", "4, type", "has links 0..3")]),
        ("child: l1}", "child: l1, velocity_limit: [2, 1]}", [("limbs[0].joints[0].velocity_limit", "[2, 1]", "the first must be less")]),
        ("child: l1}", "child: l1, torque_limit: -3}", [("limbs[0].joints[0].torque_limit", "-3}", "must be positive")]),
    ],
    ids=lambda v: v if isinstance(v, str) and len(v) < 3 else None,
)
def test_bad_joints_are_located(old, new, expected):
    assert_located(edit(old, new), expected)


def test_a_mimic_joint_follows_a_joint_of_its_own_type_that_moves_on_its_own():
    text = edit("actuated: false, origin", "mimic: {joint: tool}, origin")
    assert_located(text, [("limbs[0].joints[1].mimic.joint", "tool}", "unknown joint 'tool'")])
    chained = edit("actuated: false, origin", "mimic: {joint: j1}, origin")
    chained = edit("{name: k1, type: revolute, actuated: true, a: 1}", "{name: k1, type: revolute, actuated: true}", chained)
    text = chained.replace("    joints:\n      - {name: k1, type: revolute, actuated: true}", "    convention: urdf\n    joints:\n      - {name: k1, type: revolute, mimic: {joint: j2}}")
    assert_located(text, [("limbs[1].joints[0].mimic.joint", "j2}}", "'j2' follows a joint itself")])
    text = chained.replace("    joints:\n      - {name: k1, type: revolute, actuated: true}", "    convention: urdf\n    joints:\n      - {name: k1, type: prismatic, mimic: {joint: j1}}")
    assert_located(text, [("limbs[1].joints[0].mimic.joint", "j1}}", "a prismatic joint cannot follow the revolute joint 'j1'")])


def test_a_tilted_urdf_axis_in_a_planar_file_names_the_axis():
    text = """\
name: p
planar: true
object: {position: [1, 0]}
limbs:
  - name: A
    convention: urdf
    joints:
      - {name: j1, type: revolute, actuated: true, axis: [0, 1, 1]}
contacts:
  - {name: c, limb: A, type: complete}
"""
    with pytest.raises(InputError) as err:
        manipcli.load_text(text, "p.yaml")
    (p,) = err.value.problems
    assert p.dotted == "limbs[0].joints[0].axis" and "must be along z" in p.message and "its axis" in p.message
