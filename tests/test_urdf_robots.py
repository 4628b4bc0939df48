"""Limbs read from URDF files, against Pinocchio, and the examples built on them.

Every limb's Jacobian (the ``J`` of one complete contact at a point of a link: the point's
velocity and the link's angular velocity, in the world) equals Pinocchio's frame Jacobian in
``LOCAL_WORLD_ALIGNED`` at that point, for real robot descriptions (the Panda, the UR5 and others
of example-robot-data) and for ``specs/urdf/panda_arm.urdf``, at random configurations. Pinocchio
reads the URDF with its own parser and computes its own kinematics, so nothing is shared. Then:
Yoshikawa's measure, a limb read from a URDF file against the same limb printed by ``manip
import-urdf``, the two-arm example under a rigid motion of the world, and the gripper's mimic
finger by hand and against Pinocchio's per-finger Jacobians.

Pinocchio (``pin``) and example-robot-data are test dependencies (the extra ``test``); without
them these tests are skipped with a message.
"""

from __future__ import annotations

import copy
import importlib.metadata
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose

import manipcli

import mechanisms as M
from conftest import SPECS
from test_invariance import assert_same_analysis, rigid_motion

pin = pytest.importorskip("pinocchio", reason="Pinocchio (pip install pin) is the independent kinematics here")
pytest.importorskip("yourdfpy", reason="reading URDF files needs yourdfpy (the extra urdf)")

PANDA = SPECS / "urdf" / "panda_arm.urdf"
IIWA = Path(__file__).resolve().parent / "data" / "urdf" / "iiwa14.urdf"  # from the published DH table


def robot_file(relative: str) -> Path:
    """A URDF of example-robot-data (skips the test when the package or the file is absent)."""
    try:
        share = importlib.metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("the package example-robot-data is not installed")
    path = Path(str(share)) / "example-robot-data" / "robots" / relative
    if not path.is_file():
        pytest.skip(f"example-robot-data has no {relative}")
    return path


ROBOTS = {  # name: (URDF in example-robot-data, base link, tip link)
    "panda": ("panda_description/urdf/panda.urdf", "panda_link0", "panda_link8"),
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "base_link", "tool0"),
    "ur10": ("ur_description/urdf/ur10_robot.urdf", "base_link", "tool0"),
    "kinova": ("kinova_description/robots/kinova.urdf", "base", "j2s6s200_end_effector"),
    "so100": ("so_arm_description/urdf/so100.urdf", "base", "jaw"),
}


def single_arm(urdf: Path, base: str, tip: str, q: dict[str, float], point: list[float], base_pose=None) -> dict:
    """One limb from a URDF file, a complete contact at ``point`` of the tip link, p there too."""
    limb = {"name": "arm", "urdf": {"file": str(urdf), "base_link": base, "tip_link": tip}, "q": q}
    if base_pose is not None:
        limb["base"] = base_pose
    mech = {"name": "arm", "object": {"position": [0.0, 0.0, 0.0]}, "limbs": [limb],
            "contacts": [{"name": "c", "limb": "arm", "link": tip, "type": "complete", "position": point}]}
    c = manipcli.load(mech).kinematics.contacts[0].point
    mech["object"]["position"] = c.tolist()
    return mech


def pinocchio_jacobian(urdf: Path, tip: str, q: dict[str, float], point: np.ndarray, base: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """Pinocchio's 6 x nv Jacobian [v; w] of the point ``point`` (in the tip link's frame) in the
    world (``base``: the pose of the URDF's root in the world), and the names of its columns."""
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    qv = pin.neutral(model)
    for name, value in q.items():
        j = model.joints[model.getJointId(name)]
        if j.nq == 2:  # a continuous joint: cos, sin
            qv[j.idx_q : j.idx_q + 2] = [np.cos(value), np.sin(value)]
        else:
            qv[j.idx_q] = value
    fid = model.getFrameId(tip)
    frame = model.frames[fid]
    placement = frame.placement * pin.SE3(np.eye(3), np.asarray(point, dtype=float))
    fid = model.addFrame(pin.Frame("contact", frame.parentJoint, fid, placement, pin.FrameType.OP_FRAME))
    data = model.createData()
    J = pin.computeFrameJacobian(model, data, qv, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    # the world of manipcli puts the URDF's root at `base`: rotate both halves
    R = base[:3, :3]
    J = np.vstack([R @ J[:3], R @ J[3:]])
    names = [""] * model.nv
    for j in range(1, model.njoints):
        if model.joints[j].nv:
            names[model.joints[j].idx_v] = model.names[j]
    return J, names


def root_pose(urdf: Path, link: str) -> np.ndarray:
    """Where a link is in the URDF's root frame with every joint at 0 (Pinocchio's)."""
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    return data.oMf[model.getFrameId(link)].homogeneous


def moving_joints(urdf: Path, base: str, tip: str) -> list[str]:
    from manipcli.urdf import read_chain

    return [j["name"] for j in read_chain(urdf, base, tip).joints if j["type"] != "fixed" and "mimic" not in j]


OWN = {"specs-panda": (PANDA, "panda_link0", "panda_hand"), "iiwa14": (IIWA, "iiwa_link_0", "iiwa_flange")}


@pytest.mark.parametrize("robot", [*ROBOTS, *OWN])
def test_each_limb_jacobian_equals_pinocchios(robot):
    urdf, base, tip = OWN[robot] if robot in OWN else (robot_file(ROBOTS[robot][0]), *ROBOTS[robot][1:])
    names = moving_joints(urdf, base, tip)
    rng = np.random.default_rng(abs(hash(robot)) % 2**32)
    for _ in range(4):
        q = {n: float(v) for n, v in zip(names, rng.uniform(-2.5, 2.5, len(names)), strict=True)}
        point = rng.uniform(-0.1, 0.1, 3).tolist()
        pose = {"position": rng.normal(size=3).tolist(), "rpy": rng.uniform(-1, 1, 3).tolist()}
        mech = single_arm(urdf, base, tip, q, point, pose)
        J = manipcli.matrices(mech).J
        # manipcli's world holds the base link at T_base; Pinocchio's, the URDF's root, and the base
        # link sits where the joints above it (none of the chain's, all at 0) put it
        T_base = manipcli.load(mech).kinematics.link_frames[0][0]
        J_pin, columns = pinocchio_jacobian(urdf, tip, q, np.array(point), T_base @ np.linalg.inv(root_pose(urdf, base)))
        assert_allclose(J, J_pin[:, [columns.index(n) for n in names]], atol=1e-12, err_msg=robot)


def test_the_kinematic_eigenvalues_of_one_arm_multiply_to_yoshikawas_measure():
    urdf, base, tip = robot_file(ROBOTS["panda"][0]), "panda_link0", "panda_link8"
    names = moving_joints(urdf, base, tip)
    rng = np.random.default_rng(5)
    for _ in range(3):
        q = {n: float(v) for n, v in zip(names, rng.uniform(-2, 2, len(names)), strict=True)}
        mech = single_arm(urdf, base, tip, q, [0.0, 0.0, 0.1])
        J_pin, columns = pinocchio_jacobian(urdf, tip, q, np.array([0.0, 0.0, 0.1]), np.eye(4))
        J = J_pin[:, [columns.index(n) for n in names]]
        lam = manipcli.analyze(mech)["kinematic"].eigenvalues
        assert_allclose(np.prod(lam), np.linalg.det(J @ J.T), rtol=1e-9)


def test_a_limb_printed_by_import_urdf_gives_the_same_results(tmp_path):
    text = (SPECS / "urdf" / "dual_panda_box.yaml").read_text(encoding="utf-8")
    mech = yaml.safe_load(text)
    for limb in mech["limbs"]:
        out = subprocess.run(
            [sys.executable, "-m", "manipcli", "import-urdf", str(PANDA), "--base-link", "panda_link0",
             "--tip-link", "panda_hand", "--prefix", limb["urdf"]["prefix"], "--name", limb["name"]],
            capture_output=True, text=True, check=True,
        ).stdout
        (printed,) = yaml.safe_load(out)
        for j in printed["joints"]:
            own = j["name"][len(limb["urdf"]["prefix"]):]
            if own in limb["q"]:
                j["theta"] = limb["q"][own]
        limb.clear()
        limb.update({**printed, "base": yaml.safe_load(text)["limbs"][mech["limbs"].index(limb)]["base"]})
    by_hand = manipcli.analyze(mech)
    assert_same_analysis(manipcli.analyze(SPECS / "urdf" / "dual_panda_box.yaml"), by_hand)


def test_two_urdf_arms_are_invariant_under_a_rigid_motion_of_the_world():
    mech = yaml.safe_load((SPECS / "urdf" / "dual_panda_box.yaml").read_text(encoding="utf-8"))
    for limb in mech["limbs"]:
        limb["urdf"]["file"] = str(SPECS / "urdf" / limb["urdf"]["file"])
    rng = np.random.default_rng(3)
    before = manipcli.analyze(mech)
    for _ in range(3):
        T = M.homogeneous(M.random_rotation(rng), rng.normal(size=3))
        assert_same_analysis(before, manipcli.analyze(rigid_motion(copy.deepcopy(mech), T)))


def test_the_gripper_by_hand_and_against_pinocchio():
    """The mimic finger's column: each pad's rows of J are Pinocchio's Jacobian of that pad's point
    on its finger, the right finger's column times the mimic's multiplier 1, both in the one
    column of panda_finger_joint1. By hand (the spec's comment): J is (6, 1) with the left pad's
    rows the hand's +y and the right pad's its -y; the box may spin about the line through the
    pads (dof 1 = indeterminacy 1) and the squeeze is the one internal force."""
    r = manipcli.analyze(SPECS / "urdf" / "panda_gripper_mimic.yaml")
    assert (r.mobility["dof"], r.mobility["indeterminacy"], r.mobility["coordinated"]) == (1, 1, 0)
    assert (r.statics["internal_forces"], r.statics["structural"], r.statics["hyperstatic"]) == (1, 5, 0)
    asm = manipcli.matrices(SPECS / "urdf" / "panda_gripper_mimic.yaml")
    # rows: the three force rows of each pad, in contact order (the hand frame is the world's)
    assert_allclose(asm.J[:, 0], [0, 1, 0, 0, -1, 0], atol=1e-12)
    point = np.array([0.0, 0.0, 0.045])
    q = {"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02}
    hand = root_pose(PANDA, "panda_hand")
    left, cl = pinocchio_jacobian(PANDA, "panda_leftfinger", q, point, np.linalg.inv(hand))
    right, cr = pinocchio_jacobian(PANDA, "panda_rightfinger", q, point, np.linalg.inv(hand))
    column = np.concatenate([left[:3, cl.index("panda_finger_joint1")], 1.0 * right[:3, cr.index("panda_finger_joint2")]])
    assert_allclose(asm.J[:, 0], column, atol=1e-12)


def test_the_iiwa_read_from_its_urdf_equals_its_dh_table():
    """The iiwa's URDF was written from its standard DH table; the table itself, as a DH limb,
    gives the same analysis (a second path from the published numbers to the results)."""
    rng = np.random.default_rng(11)
    d = [0.36, 0, 0.42, 0, 0.4, 0, 0.126]
    alpha = [-np.pi / 2, np.pi / 2, np.pi / 2, -np.pi / 2, -np.pi / 2, np.pi / 2, 0]
    for _ in range(3):
        q = rng.uniform(-2, 2, 7)
        urdf = single_arm(IIWA, "iiwa_link_0", "iiwa_flange", {f"iiwa_joint_{k + 1}": float(v) for k, v in enumerate(q)}, [0.0, 0.0, 0.05])
        dh = {
            "name": "iiwa-dh", "object": urdf["object"],
            "limbs": [{"name": "arm", "joints": [
                {"name": f"j{k + 1}", "type": "revolute", "actuated": True, "theta": float(q[k]), "d": d[k], "alpha": alpha[k]}
                for k in range(7)
            ]}],
            "contacts": [{"name": "c", "limb": "arm", "type": "complete", "position": [0.0, 0.0, 0.05]}],
        }
        assert_same_analysis(manipcli.analyze(dh), manipcli.analyze(urdf))


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "manipcli", *args], capture_output=True, text=True)


def test_import_urdf_prints_a_limb_in_the_files_angle_unit_or_writes_it(tmp_path):
    rad = yaml.safe_load(run("import-urdf", str(IIWA), "--base-link", "iiwa_link_0", "--tip-link", "iiwa_flange").stdout)
    deg = yaml.safe_load(run("import-urdf", str(IIWA), "--base-link", "iiwa_link_0", "--tip-link", "iiwa_flange", "--angle-unit", "deg").stdout)
    assert rad[0]["name"] == "iiwa14" and len(rad[0]["joints"]) == 8 and rad[0]["joints"][-1]["type"] == "fixed"
    assert_allclose(deg[0]["joints"][1]["origin"]["rpy"], np.degrees(rad[0]["joints"][1]["origin"]["rpy"]), rtol=1e-15)
    assert_allclose(deg[0]["joints"][0]["position_limit"], [-170.0, 170.0], rtol=1e-12)
    out = tmp_path / "limb.yaml"
    done = run("import-urdf", str(IIWA), "--base-link", "iiwa_link_0", "--tip-link", "iiwa_flange", "--name", "arm", "-o", str(out))
    assert done.returncode == 0 and done.stdout == "" and yaml.safe_load(out.read_text())[0]["name"] == "arm"


def test_import_urdf_errors():
    bad = run("import-urdf", str(IIWA), "--base-link", "iiwa_link_0", "--tip-link", "hand")
    assert bad.returncode == 1 and bad.stdout == ""
    assert bad.stderr.startswith(f"{IIWA}: link 'hand' is not in the file (links: iiwa_link_0, ")
    missing = run("import-urdf", "nowhere.urdf", "--base-link", "a", "--tip-link", "b")
    assert missing.returncode == 1 and missing.stderr.startswith("nowhere.urdf") and "Traceback" not in missing.stderr
    usage = run("import-urdf", str(IIWA), "--base-link", "iiwa_link_0")
    assert usage.returncode == 2 and "--tip-link LINK is required" in usage.stderr
