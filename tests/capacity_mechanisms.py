"""Mechanisms for the capacity polytopes on real robots (tests/test_polytope_algorithms.py and
bench/polytopes.py): two-arm and three-arm grasps of a box, a quadruped standing on its feet, a
48-actuator hand. Limbs read from URDF files come from example-robot-data (a test dependency);
the others are DH chains written here.

Every mechanism is plain data (the YAML a user would write). Each joint of a DH chain carries
``velocity_limit`` and ``torque_limit``; URDF limbs take their joints' ``<limit>``.
"""

from __future__ import annotations

import importlib.metadata
import math
from pathlib import Path

import numpy as np


def robot_urdf(relative: str) -> Path | None:
    """A URDF of example-robot-data, or None when the package or the file is absent."""
    try:
        share = importlib.metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share")
    except importlib.metadata.PackageNotFoundError:
        return None
    path = Path(str(share)) / "example-robot-data" / "robots" / relative
    return path if path.is_file() else None


def _centred(mech: dict) -> dict:
    """``mech`` with its object's reference point at the mean of its contact points."""
    import manipcli

    points = [c.point for c in manipcli.load(mech).kinematics.contacts]
    mech["object"]["position"] = np.mean(points, axis=0).tolist()
    return mech


def urdf_pair(name: str, urdf: Path, base: str, tips: tuple[str, str], q: tuple[dict, dict], *,
              bases: tuple[dict | None, dict | None] = (None, None), prefixes: tuple[str, str] = ("", "")) -> dict:
    """Two limbs of URDF files holding one box rigidly (``complete`` contacts at their tips)."""
    limbs, contacts = [], []
    for side, tip, qs, pose, prefix in zip(("left", "right"), tips, q, bases, prefixes, strict=True):
        limb: dict = {"name": side, "urdf": {"file": str(urdf), "base_link": base, "tip_link": tip}, "q": qs}
        if prefix:
            limb["urdf"]["prefix"] = prefix
        if pose is not None:
            limb["base"] = pose
        limbs.append(limb)
        contacts.append({"name": f"{side}_grip", "limb": side, "link": tip, "type": "complete"})
    return _centred({"name": name, "object": {"position": [0.0, 0.0, 0.0]}, "limbs": limbs, "contacts": contacts})


UR5_POSES = {
    "bent": {"shoulder_lift_joint": -1.2, "elbow_joint": 1.5, "wrist_1_joint": -1.9, "wrist_2_joint": -1.5708},
    "stretched": {},  # every joint at 0: a singular, stretched pose
    "elbow_up": {"shoulder_pan_joint": 0.3, "shoulder_lift_joint": -0.8, "elbow_joint": 1.1, "wrist_2_joint": 1.5708},
}


def ur5_mirror(pose: str = "bent") -> dict | None:
    """Two UR5s facing each other across the y axis, 1.2 m apart, in the same joint pose (the
    scene is symmetric under the half turn about z), welded to a box."""
    urdf = robot_urdf("ur_description/urdf/ur5_robot.urdf")
    if urdf is None:
        return None
    q = UR5_POSES[pose]
    bases = ({"position": [0.0, 0.6, 0.0], "rpy": [0.0, 0.0, -math.pi / 2]},
             {"position": [0.0, -0.6, 0.0], "rpy": [0.0, 0.0, math.pi / 2]})
    return urdf_pair(f"ur5-mirror-{pose}", urdf, "base_link", ("tool0", "tool0"), (dict(q), dict(q)),
                     bases=bases, prefixes=("l_", "r_"))


def talos_arms() -> dict | None:
    """Talos' two seven-joint arms, from ``torso_2_link`` to the grippers' base links."""
    urdf = robot_urdf("talos_data/robots/talos_reduced.urdf")
    if urdf is None:
        return None
    left = {"arm_left_1_joint": 0.4, "arm_left_2_joint": 0.3, "arm_left_4_joint": -1.2, "arm_left_6_joint": 0.2}
    right = {"arm_right_1_joint": -0.4, "arm_right_2_joint": -0.3, "arm_right_4_joint": -1.2, "arm_right_6_joint": -0.2}
    return urdf_pair("talos-arms", urdf, "torso_2_link", ("gripper_left_base_link", "gripper_right_base_link"), (left, right))


def baxter_arms() -> dict | None:
    """Baxter's two seven-joint arms, from ``torso`` to the hands."""
    urdf = robot_urdf("baxter_description/urdf/baxter.urdf")
    if urdf is None:
        return None
    left = {"left_s0": 0.3, "left_s1": -0.5, "left_e1": 1.2, "left_w1": 0.6}
    right = {"right_s0": -0.3, "right_s1": -0.5, "right_e1": 1.2, "right_w1": 0.6}
    return urdf_pair("baxter-arms", urdf, "torso", ("left_hand_link", "right_hand_link"), (left, right))


def hyq_standing() -> dict | None:
    """HyQ's four three-joint legs from its trunk (fixed) to its feet, each foot a hard finger
    on the ground, the ground the object."""
    urdf = robot_urdf("hyq_description/robots/hyq_no_sensors.urdf")
    if urdf is None:
        return None
    limbs, contacts = [], []
    for leg in ("lf", "rf", "lh", "rh"):
        knee = -1.4 if leg[1] == "f" else 1.4
        q = {f"{leg}_haa_joint": 0.0, f"{leg}_hfe_joint": 0.6 if leg[1] == "f" else -0.6, f"{leg}_kfe_joint": knee}
        limbs.append({"name": leg, "urdf": {"file": str(urdf), "base_link": "trunk", "tip_link": f"{leg}_foot"}, "q": q})
        contacts.append({"name": f"{leg}_foot", "limb": leg, "link": f"{leg}_foot", "type": "hard_finger"})
    return _centred({"name": "hyq-standing", "object": {"position": [0.0, 0.0, 0.0]}, "limbs": limbs, "contacts": contacts})


def dh_arm(name: str, n: int, rng: np.random.Generator, base: dict, *, velocity: float = 2.0, torque: float = 50.0) -> dict:
    """An ``n``-joint revolute arm of random standard DH parameters (every joint limited)."""
    joints = []
    for i in range(n):
        joints.append({
            "name": f"{name}{i + 1}", "type": "revolute", "actuated": True,
            "theta": float(rng.uniform(-2.5, 2.5)), "d": float(rng.uniform(-0.2, 0.3)),
            "a": float(rng.uniform(0.1, 0.4)), "alpha": float(rng.choice([-1.0, 1.0]) * rng.uniform(0.4, 1.6)),
            "velocity_limit": float(velocity * rng.uniform(0.6, 1.4)), "torque_limit": float(torque * rng.uniform(0.6, 1.4)),
        })
    return {"name": name, "base": base, "joints": joints}


def dh_arms(n_arms: int, n_joints: int, seed: int = 0) -> dict:
    """``n_arms`` DH arms of ``n_joints`` joints around a box, each welded to it at its tip."""
    rng = np.random.default_rng(seed)
    limbs, contacts = [], []
    for k in range(n_arms):
        phi = 2 * math.pi * k / n_arms
        base = {"position": [0.8 * math.cos(phi), 0.8 * math.sin(phi), 0.0], "rpy": [0.0, 0.0, phi + math.pi]}
        limbs.append(dh_arm(f"a{k}_", n_joints, rng, base))
        contacts.append({"name": f"weld{k}", "limb": f"a{k}_", "type": "complete"})
    return _centred({"name": f"{n_arms}x{n_joints}", "object": {"position": [0.0, 0.0, 0.0]}, "limbs": limbs,
                     "contacts": contacts})


def hand(fingers: int = 16, *, contact: str = "hard_finger") -> dict:
    """A spatial hand of ``fingers`` three-joint fingers around a sphere, every joint actuated
    and limited (48 actuators for 16 fingers), each fingertip a contact on the sphere."""
    limbs, contacts = [], []
    for k in range(fingers):
        phi = 2 * np.pi * k / fingers
        base = [0.12 * np.cos(phi), 0.12 * np.sin(phi), -0.05]
        lim = {"actuated": True, "velocity_limit": 1.5, "torque_limit": 2.0}
        limbs.append({
            "name": f"f{k}",
            "base": {"position": base, "rpy": [0.0, 0.0, float(phi + np.pi)]},
            "joints": [
                {"name": f"f{k}a", "type": "revolute", "theta": 0.1, "alpha": float(np.pi / 2), **lim},
                {"name": f"f{k}b", "type": "revolute", "theta": 0.5, "a": 0.05, **lim},
                {"name": f"f{k}c", "type": "revolute", "theta": 0.6, "a": 0.04, **lim},
            ],
        })
        contacts.append({"name": f"c{k}", "limb": f"f{k}", "type": contact, "normal": [1.0, 0.0, 0.0]})
    return {"name": f"hand-{fingers}", "object": {"position": [0.0, 0.0, 0.0]}, "limbs": limbs, "contacts": contacts}


def all_mechanisms() -> dict[str, dict | None]:
    """Every mechanism above by name (None: its URDF is not installed)."""
    return {
        "ur5_mirror_bent": ur5_mirror("bent"),
        "ur5_mirror_stretched": ur5_mirror("stretched"),
        "ur5_mirror_elbow_up": ur5_mirror("elbow_up"),
        "talos_arms": talos_arms(),
        "baxter_arms": baxter_arms(),
        "hyq_standing": hyq_standing(),
        "two_8_joint_arms": dh_arms(2, 8, seed=1),
        "three_6_joint_arms": dh_arms(3, 6, seed=2),
    }


def seven_joint_arm(rng) -> tuple[dict, np.ndarray]:
    """A well-conditioned serial seven-joint DH arm welded to the object at its tip, and its task
    Jacobian (at the tip, computed apart from the package: tests/test_polytope.py)."""
    from test_polytope import task_jacobian

    import mechanisms as M

    while True:
        limb = dh_arm("q", 7, rng, {"position": [0.0, 0.0, 0.0]})
        tip = M.chain({}, limb)[0][-1][:3, 3]
        mech = M.plain({"name": "7r", "object": {"position": tip}, "limbs": [limb],
                        "contacts": [{"name": "weld", "limb": "q", "type": "complete"}]})
        J = task_jacobian(mech)
        if np.linalg.cond(J) < 1e3:
            return mech, J
