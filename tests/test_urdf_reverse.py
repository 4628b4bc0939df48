"""URDF chains walked in either direction: a tip above the base (a leg read from the foot to the
trunk), and a chain through a common ancestor (``through``: one foot to another through the
trunk, one finger to the other through the hand).

Pinocchio (``pin``) computes the independent kinematics: the Jacobian of a walked-up chain is
Pinocchio's relative Jacobian of its two frames (the tip frame's motion with the base frame held),
with its own parser and its own kinematics. A leg read from the foot gives the analysis of the
same leg read from the trunk, with the foot held in place of the trunk (the relative motion of
two bodies is the opposite of the other's: every result equals).
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose

import manipcli

from conftest import ROOT, SPECS

pin = pytest.importorskip("pinocchio", reason="Pinocchio (pip install pin) is the independent kinematics here")
pytest.importorskip("yourdfpy", reason="reading URDF files needs yourdfpy (the extra urdf)")

from test_urdf_robots import robot_file  # noqa: E402 (after the skips: it needs Pinocchio too)

PANDA = SPECS / "urdf" / "panda_arm.urdf"
SOLO = "solo_description/robots/solo12.urdf"
ANYMAL = "anymal_b_simple_description/robots/anymal.urdf"
BASE_POSE = {"position": [0.3, -0.2, 0.1], "rpy": [0.2, -0.4, 0.7]}


def one_limb(urdf, base: str, tip: str, q: dict, point, through: str | None = None, passive=()) -> dict:
    source = {"file": str(urdf), "base_link": base, "tip_link": tip}
    if through is not None:
        source["through"] = through
    limb = {"name": "leg", "urdf": source, "q": q, "base": BASE_POSE}
    if passive:
        limb["passive"] = list(passive)
    return {
        "name": "limb", "object": {"position": [0.0, 0.0, 0.0]}, "limbs": [limb],
        "contacts": [{"name": "c", "limb": "leg", "link": tip, "type": "complete", "position": list(point)}],
    }


def relative_jacobian(urdf, base: str, tip: str, q: dict, point, T_base: np.ndarray, names: list[str], mimic: dict):
    """Pinocchio's Jacobian [v; w] of the point ``point`` of ``tip`` relative to the frame ``base``
    (the tip's velocity field less the base's), in the world where ``base`` sits at ``T_base``;
    columns ``names``, a mimic joint's column (``mimic``: name -> (leader, multiplier, offset)) added
    to its leader's times the multiplier."""
    model = pin.buildModelFromUrdf(str(urdf))
    values = dict(q)
    for name, (leader, k, offset) in mimic.items():
        values[name] = k * q.get(leader, 0.0) + offset
    qv = pin.neutral(model)
    for name, value in values.items():
        j = model.joints[model.getJointId(name)]
        if j.nq == 2:
            qv[j.idx_q : j.idx_q + 2] = [np.cos(value), np.sin(value)]
        else:
            qv[j.idx_q] = value
    ft, fb = model.getFrameId(tip), model.getFrameId(base)
    frame = model.frames[ft]
    fc = model.addFrame(pin.Frame("c", frame.parentJoint, ft, frame.placement * pin.SE3(np.eye(3), np.asarray(point, float)), pin.FrameType.OP_FRAME))
    data = model.createData()
    pin.computeJointJacobians(model, data, qv)
    pin.updateFramePlacements(model, data)
    Jc = pin.getFrameJacobian(model, data, fc, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    Jb = pin.getFrameJacobian(model, data, fb, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    r = data.oMf[fc].translation - data.oMf[fb].translation
    v = Jc[:3] - (Jb[:3] + np.cross(Jb[3:].T, r).T)
    w = Jc[3:] - Jb[3:]
    R = T_base[:3, :3] @ data.oMf[fb].rotation.T
    J = np.vstack([R @ v, R @ w])

    def column(name: str) -> np.ndarray:
        return J[:, model.joints[model.getJointId(name)].idx_v]

    out = np.column_stack([column(n) for n in names])
    for name, (leader, k, _) in mimic.items():
        out[:, names.index(leader)] += k * column(name)
    point_world = T_base[:3, 3] + R @ r
    return out, point_world


CASES = {  # name: (URDF, base link, tip link, through)
    "solo-foot-to-trunk": (SOLO, "FL_FOOT", "base_link", None),
    "solo-trunk-to-foot": (SOLO, "base_link", "HR_FOOT", None),
    "solo-foot-to-foot": (SOLO, "FL_FOOT", "HR_FOOT", "base_link"),
    "solo-knee-to-hip": (SOLO, "FL_LOWER_LEG", "FR_UPPER_LEG", "base_link"),
    "anymal-foot-to-trunk": (ANYMAL, "LF_FOOT", "base", None),
    "panda-flange-to-base": ("panda", "panda_link8", "panda_link0", None),
    "panda-finger-to-finger": ("panda", "panda_leftfinger", "panda_rightfinger", "panda_hand"),
    "panda-finger-to-base": ("panda", "panda_leftfinger", "panda_link0", None),
}


@pytest.mark.parametrize("case", list(CASES))
def test_the_jacobian_of_a_chain_walked_up_is_pinocchios_relative_jacobian(case):
    urdf, base, tip, through = CASES[case]
    urdf = PANDA if urdf == "panda" else robot_file(urdf)
    from manipcli.urdf import read_chain

    chain = read_chain(urdf, base, tip, through=through)
    names = [j["name"] for j in chain.joints if j["type"] != "fixed" and "mimic" not in j]
    mimic = {j["name"]: (j["mimic"]["joint"], j["mimic"]["multiplier"], j["mimic"]["offset"]) for j in chain.joints if "mimic" in j}
    rng = np.random.default_rng(sum(map(ord, case)))
    for _ in range(3):
        q = {n: float(v) for n, v in zip(names, rng.uniform(-1.5, 1.5, len(names)), strict=True)}
        if "finger" in case:
            q.update({n: float(rng.uniform(0.0, 0.04)) for n in names if "finger" in n})
        point = rng.uniform(-0.05, 0.05, 3)
        mech = one_limb(urdf, base, tip, q, point, through)
        conf = manipcli.load(mech)
        assert conf.kinematics.structure.joint_names == names
        T_base = conf.kinematics.link_frames[0][0]
        J_pin, c_pin = relative_jacobian(urdf, base, tip, q, point, T_base, names, mimic)
        assert_allclose(manipcli.matrices(mech).J, J_pin, atol=1e-12, err_msg=case)
        assert_allclose(conf.poses.contact("c").position, c_pin, atol=1e-12, err_msg=case)


LEG = ["FL_HAA", "FL_HFE", "FL_KFE"]


def leg_pair(point_on_foot, kind: str = "complete"):
    """The front left leg of Solo12 between a held body and the object, read from the trunk
    (the trunk held, the foot the object) and from the foot (the foot held where the first puts
    it, the trunk the object): the same bodies in the same places, the contact at the same point
    of the world with the same frame, the same reference point."""
    urdf = robot_file(SOLO)
    q = {"FL_HAA": 0.3, "FL_HFE": 0.8, "FL_KFE": -1.6}
    contact = {"name": "c", "limb": "leg", "type": kind, "position": list(point_on_foot)}
    if kind in ("soft_finger", "point"):
        contact["normal"] = [0.2, 0.3, 1.0]
    forward = {
        "name": "leg", "object": {"position": [0.0, 0.0, 0.0]},
        "limbs": [{"name": "leg", "urdf": {"file": str(urdf), "base_link": "base_link", "tip_link": "FL_FOOT"}, "q": q,
                   "passive": ["FL_KFE"], "base": BASE_POSE}],
        "contacts": [{**contact, "link": "FL_FOOT"}],
    }
    conf = manipcli.load(forward)
    foot = conf.poses.limb("leg").tip.transform
    c = conf.poses.contact("c").position
    forward["object"]["position"] = (c + [0.05, -0.02, 0.1]).tolist()
    world = {**contact, "link": "base_link", "frame": "world", "position": c.tolist()}
    if "normal" in contact:
        world["normal"] = (foot[:3, :3] @ np.asarray(contact["normal"], float)).tolist()
    from manipcli.urdf import rpy_from_matrix

    reversed_ = {
        "name": "leg", "object": {"position": forward["object"]["position"]},
        "limbs": [{"name": "leg", "urdf": {"file": str(urdf), "base_link": "FL_FOOT", "tip_link": "base_link"}, "q": q,
                   "passive": ["FL_KFE"], "base": {"position": foot[:3, 3].tolist(), "rpy": list(rpy_from_matrix(foot[:3, :3]))}}],
        "contacts": [world],
    }
    return forward, reversed_


def assert_same_json(a: dict, b: dict) -> None:
    """Every key and value equal, as ``manip check`` compares results (``margin``, a ratio to
    round-off, by presence), numbers to 1e-9 relative."""
    from manipcli.golden import compare

    differences = compare(a, b, rtol=1e-9, atol=1e-12)
    assert not differences, [d.format() for d in differences]


@pytest.mark.parametrize("kind", ["complete", "soft_finger", "point"])
def test_a_leg_read_from_the_foot_gives_every_result_of_the_leg_read_from_the_trunk(kind):
    forward, reversed_ = leg_pair([0.01, -0.02, 0.005], kind)
    a, b = manipcli.analyze(forward), manipcli.analyze(reversed_)
    assert b.kinematics.structure.joint_names == LEG[::-1]
    # J of the leg read from the foot is minus that of the leg read from the trunk (joints in the
    # opposite order): the trunk moves relative to the foot as the foot does relative to the trunk, reversed
    Ja, Jb = manipcli.matrices(forward).J, manipcli.matrices(reversed_).J
    assert_allclose(Jb, -Ja[:, ::-1], atol=1e-13)
    assert_same_json(a.to_dict(), b.to_dict())
    assert a.to_dict()["warnings"] == b.to_dict()["warnings"] == []
    # the poses: the same contact, the joints at the same places, their axes opposite
    pa, pb = a.poses, b.poses
    assert_allclose(pb.contact("c").position, pa.contact("c").position, atol=1e-13)
    for ja, jb in zip(pa.limb("leg").joints, pb.limb("leg").joints[::-1], strict=True):
        assert ja.name == jb.name
        assert_allclose(jb.origin, ja.origin, atol=1e-13)
        assert_allclose(jb.axis, -ja.axis, atol=1e-13)
    assert_allclose(pb.limb("leg").tip.transform, BASE_POSE_T(), atol=1e-13)


def BASE_POSE_T() -> np.ndarray:  # noqa: N802 - the trunk's pose in the world of leg_pair
    from manipcli.kinematics import rpy_matrix

    T = np.eye(4)
    T[:3, :3] = rpy_matrix(*BASE_POSE["rpy"])
    T[:3, 3] = BASE_POSE["position"]
    return T


def manip(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "manipcli", *args], capture_output=True, text=True, cwd=ROOT)


def write(tmp_path, urdf: dict) -> str:
    text = (
        "name: t\nobject: {position: [0, 0, 0]}\nlimbs:\n  - name: L\n"
        f"    urdf: {yaml.safe_dump(urdf, default_flow_style=True, width=10**6).strip()}\n"
        "contacts:\n  - {name: c, limb: L, type: complete}\n"
    )
    path = tmp_path / "m.yaml"
    path.write_text(text)
    return str(path)


def test_a_chain_across_branches_needs_through_and_says_so(tmp_path):
    urdf = str(robot_file(SOLO))
    out = manip("validate", write(tmp_path, {"file": urdf, "base_link": "FL_FOOT", "tip_link": "HR_FOOT"}))
    assert out.returncode == 1 and "Traceback" not in out.stderr
    assert f"{tmp_path / 'm.yaml'}:5:11: limbs[0].urdf: {urdf}: no chain of joints leads down from link 'FL_FOOT' to link 'HR_FOOT'" in out.stderr
    assert "write `through: base_link`" in out.stderr
    out = manip("validate", write(tmp_path, {"file": urdf, "base_link": "FL_FOOT", "tip_link": "HR_FOOT", "through": "FL_SHOULDER"}))
    assert out.returncode == 1 and "turns at link 'base_link', not at 'FL_SHOULDER'" in out.stderr
    out = manip("validate", write(tmp_path, {"file": urdf, "base_link": "FL_FOOT", "tip_link": "base_link", "through": "FL_SHOULDER"}))
    assert out.returncode == 1 and "turns at link 'base_link', not at 'FL_SHOULDER'" in out.stderr
    out = manip("validate", write(tmp_path, {"file": urdf, "base_link": "FL_FOOT", "tip_link": "HR_FOOT", "through": "torso"}))
    assert out.returncode == 1 and "through: link 'torso' is not in the file" in out.stderr
    ok = manip("validate", write(tmp_path, {"file": urdf, "base_link": "FL_FOOT", "tip_link": "HR_FOOT", "through": "base_link"}))
    assert ok.returncode == 0, ok.stderr


def test_import_urdf_prints_a_reversed_chain_that_loads_alone():
    urdf = robot_file(SOLO)
    out = manip("import-urdf", str(urdf), "--base-link", "FL_FOOT", "--tip-link", "HR_FOOT", "--through", "base_link", "--name", "L")
    assert out.returncode == 0, out.stderr
    (limb,) = yaml.safe_load(out.stdout)
    assert [j["name"] for j in limb["joints"] if j["type"] != "fixed"] == ["FL_KFE", "FL_HFE", "FL_HAA", "HR_HAA", "HR_HFE", "HR_KFE"]
    assert "FL_KFE.inverse_origin" in [j["name"] for j in limb["joints"]]
    mech = {"name": "x", "object": {"position": [0, 0, 0]}, "limbs": [limb], "contacts": [{"name": "c", "limb": "L", "type": "complete", "link": "HR_FOOT"}]}
    by_urdf = one_limb(urdf, "FL_FOOT", "HR_FOOT", {}, [0, 0, 0], "base_link")
    by_urdf["limbs"][0].pop("base")
    by_urdf["contacts"][0]["position"] = None
    del by_urdf["contacts"][0]["position"]
    assert_allclose(manipcli.matrices(mech).J, manipcli.matrices(by_urdf).J, atol=1e-12)
    assert_allclose(manipcli.load(mech).poses.contact("c").position, manipcli.load(by_urdf).poses.contact("c").position, atol=1e-12)
