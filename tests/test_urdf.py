"""Chains read from URDF files: the joint dicts, their kinematics against yourdfpy's, the errors, the YAML.

The forward kinematics of a chain is composed here from its dicts alone (``Origin_k`` times the
joint's motion, with scipy's rotations), and held against yourdfpy's scene graph
(``URDF.get_transform``) of the same file at random configurations, on the small files of
``tests/data/urdf`` and on real robots of the example-robot-data package.
"""

from __future__ import annotations

import importlib.metadata
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from manipcli.extras import install_hint
from manipcli.urdf import UrdfChain, UrdfError, limb_yaml, read_chain, rpy_from_matrix

yourdfpy = pytest.importorskip("yourdfpy")

DATA = Path(__file__).resolve().parent / "data" / "urdf"
ARM, GRIPPER = DATA / "arm.urdf", DATA / "gripper.urdf"
DEG = math.pi / 180.0


def robots() -> Path:
    """The robots directory of the example-robot-data package (skips the test when it is absent)."""
    try:
        share = importlib.metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("the package example-robot-data is not installed")
    where = Path(str(share)) / "example-robot-data" / "robots"
    if not where.is_dir():
        pytest.skip(f"example-robot-data has no robots at {where}")
    return where


def rpy_rotation(rpy) -> np.ndarray:
    """``Rz(yaw) Ry(pitch) Rx(roll)``: scipy's extrinsic x-y-z angles."""
    return Rotation.from_euler("xyz", rpy).as_matrix()


def pose(R: np.ndarray, p) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def chain_transform(chain: UrdfChain, angle_scale: float = 1.0, outside=None) -> np.ndarray:
    """``T_base_tip`` composed from the chain's dicts; ``outside``: values of mimicked joints not on the chain."""
    values = dict(outside or {})
    T = np.eye(4)
    for j in chain.joints:
        T = T @ pose(rpy_rotation(np.multiply(j["origin"]["rpy"], angle_scale)), j["origin"]["xyz"])
        if j["type"] == "fixed":
            continue
        if "mimic" in j:
            m = j["mimic"]
            value = m["multiplier"] * values[m["joint"]] + m["offset"]
        else:
            value = j["theta"] if j["type"] == "revolute" else j["d"]
        values[j["name"]] = value
        axis = np.asarray(j["axis"])
        if j["type"] == "revolute":
            T = T @ pose(Rotation.from_rotvec(axis * value * angle_scale).as_matrix(), np.zeros(3))
        else:
            T = T @ pose(np.eye(3), axis * value)
    return T


def scene(path: Path):
    return yourdfpy.URDF.load(
        str(path),
        build_scene_graph=True,
        load_meshes=False,
        build_collision_scene_graph=False,
        load_collision_meshes=False,
    )


def random_configuration(model, rng) -> dict[str, float]:
    """A value for every actuated joint of a yourdfpy model, within its limits where it has them."""
    cfg = {}
    for j in model.actuated_joints:
        if j.type in ("revolute", "prismatic") and j.limit is not None and j.limit.lower is not None:
            cfg[j.name] = float(rng.uniform(j.limit.lower, j.limit.upper))
        elif j.type in ("revolute", "prismatic", "continuous"):
            cfg[j.name] = float(rng.uniform(-math.pi, math.pi))
    return cfg


def assert_kinematics_agree(path: Path, base: str, tip: str, *, seed: int = 0, count: int = 5, passive=()):
    """The chain's kinematics equals yourdfpy's at random configurations, in radians and in degrees."""
    model = scene(path)
    rng = np.random.default_rng(seed)
    for _ in range(count):
        cfg = random_configuration(model, rng)
        model.update_cfg(cfg)
        expected = model.get_transform(tip, base)
        for scale in (1.0, DEG):
            units = {
                n: v / (scale if model.joint_map[n].type != "prismatic" else 1.0) for n, v in cfg.items()
            }
            plain = read_chain(path, base, tip, passive=passive, angle_scale=scale)
            on_chain = {j["name"] for j in plain.joints if "theta" in j or "d" in j}
            chain = read_chain(
                path, base, tip, q={n: units[n] for n in on_chain}, passive=passive, angle_scale=scale
            )
            assert_allclose(chain_transform(chain, scale, outside=units), expected, atol=1e-12)


# --- the joints of a chain ----------------------------------------------------------------------


def test_arm_chain_joints_links_and_the_order_of_keys():
    chain = read_chain(ARM, "base", "tool", q={"j1": 0.5, "j3": 0.125}, passive=["j2"], prefix="left/")
    assert chain.file == ARM and (chain.base_link, chain.tip_link) == ("base", "tool")
    assert chain.links == ["base", "l1", "l2", "l2_mount", "l3", "tool"]
    assert [j["name"] for j in chain.joints] == [
        "left/j1",
        "left/j2",
        "left/mount",
        "left/j3",
        "left/tool_joint",
    ]
    j1, j2, mount, j3, tool = chain.joints
    # continuous -> revolute without position limits; velocity 0 is no limit
    assert j1 == {
        "name": "left/j1",
        "type": "revolute",
        "actuated": True,
        "origin": {"xyz": [0.0, 0.0, 0.1], "rpy": [0.0, 0.0, 0.0]},
        "axis": [0.0, 0.0, 1.0],
        "theta": 0.5,
        "child": "l1",
        "velocity_limit": 2.5,
        "torque_limit": 40.0,
    }
    assert list(j3) == [
        "name",
        "type",
        "actuated",
        "origin",
        "axis",
        "d",
        "child",
        "position_limit",
        "velocity_limit",
        "torque_limit",
    ]
    assert j2["actuated"] is False and j2["axis"] == [1.0, 0.0, 0.0]  # URDF's default axis
    assert j2["position_limit"] == [-2.0, 2.5] and "velocity_limit" not in j2 and j2["theta"] == 0.0
    assert j3["axis"] == [0.0, 0.6, 0.8] and j3["d"] == 0.125 and j3["type"] == "prismatic"
    assert mount == {
        "name": "left/mount",
        "type": "fixed",
        "origin": {"xyz": [0.3, 0.0, 0.0], "rpy": [0.0, math.pi / 2, 0.0]},
        "child": "l2_mount",
    }
    assert tool["origin"]["xyz"] == [0.0, 0.0, 1e-05] and list(tool) == ["name", "type", "origin", "child"]


def test_the_file_s_angles_come_back_as_written():
    j2 = read_chain(ARM, "base", "l2").joints[1]
    assert j2["origin"]["rpy"] == [-1.5707963267948966, 0.3, 0.1]
    assert read_chain(ARM, "l2_mount", "l3").joints[0]["origin"]["rpy"] == pytest.approx(
        [0.2, -0.4, 2.5], abs=1e-15
    )


def test_axes_are_made_unit(tmp_path):
    """URDF wants unit axes; a prismatic joint's is made unit too (yourdfpy would move it by d times the axis)."""
    joint = revolute(axis="0 3 4").replace('type="revolute"', 'type="prismatic"')
    assert read_chain(write(tmp_path, joint), "base", "l1").joints[0]["axis"] == [0.0, 0.6, 0.8]


def test_an_empty_chain_and_a_sub_chain():
    empty = read_chain(ARM, "l2", "l2")
    assert empty.joints == [] and empty.links == ["l2"]
    assert [j["name"] for j in read_chain(ARM, "l1", "l2_mount").joints] == ["j2", "mount"]


def test_a_floating_joint_off_the_chain_is_left_alone():
    assert len(read_chain(ARM, "base", "tool").joints) == 5  # camera_joint hangs off the base


def test_angles_in_degrees_convert_rpy_limits_and_velocities_but_not_the_given_values():
    chain = read_chain(ARM, "base", "tool", q={"j1": 30.0, "j3": 0.1}, angle_scale=DEG)
    j1, j2, mount, j3, _ = chain.joints
    assert j1["theta"] == 30.0 and j3["d"] == 0.1
    assert j1["velocity_limit"] == pytest.approx(2.5 / DEG) and j1["torque_limit"] == 40.0
    assert j2["position_limit"] == pytest.approx([-2.0 / DEG, 2.5 / DEG])
    assert mount["origin"]["rpy"] == pytest.approx([0.0, 90.0, 0.0])
    assert j3["position_limit"] == [0.0, 0.25] and j3["velocity_limit"] == 0.1  # lengths as they are
    assert j3["origin"]["rpy"] == pytest.approx([0.2 / DEG, -0.4 / DEG, 2.5 / DEG])


def test_mimic_joints_keep_their_leader_and_take_no_value():
    chain = read_chain(GRIPPER, "palm", "pad_r", prefix="g_")
    finger, pad = chain.joints
    assert finger["mimic"] == {"joint": "g_finger_l_joint", "multiplier": 1.0, "offset": 0.0}
    assert "actuated" not in finger and "d" not in finger and "theta" not in finger
    assert finger["axis"] == [0.0, -1.0, 0.0] and finger["position_limit"] == [0.0, 0.04]
    assert pad["type"] == "fixed" and chain.links == ["palm", "finger_r", "pad_r"]


def test_mimic_offsets_and_multipliers_in_the_file_s_units():
    rad = read_chain(GRIPPER, "palm", "slider").joints
    deg = read_chain(GRIPPER, "palm", "slider", angle_scale=DEG).joints
    assert rad[0]["mimic"] == {"joint": "knuckle_l_joint", "multiplier": -1.5, "offset": 0.2}
    assert deg[0]["mimic"]["multiplier"] == -1.5 and deg[0]["mimic"]["offset"] == pytest.approx(0.2 / DEG)
    # the slider (metres) follows a knuckle (angles): metres per degree, offset in metres
    assert rad[1]["mimic"] == {"joint": "knuckle_l_joint", "multiplier": 0.01, "offset": 0.001}
    assert deg[1]["mimic"]["multiplier"] == pytest.approx(0.01 * DEG) and deg[1]["mimic"]["offset"] == 0.001


# --- kinematics against yourdfpy ----------------------------------------------------------------


def test_arm_kinematics_equals_yourdfpy_s():
    assert_kinematics_agree(ARM, "base", "tool", passive=["j3"])
    assert_kinematics_agree(ARM, "l1", "l3", seed=1)


@pytest.mark.parametrize("tip", ["pad_r", "slider", "finger_l"])
def test_gripper_kinematics_with_leaders_off_the_chain_equals_yourdfpy_s(tip):
    assert_kinematics_agree(GRIPPER, "palm", tip)


def test_xacro_file_gives_the_chain_of_its_expansion():
    pytest.importorskip("xacro")
    expanded = read_chain(DATA / "arm.urdf.xacro", "base", "tool", q={"j1": 0.3})
    assert expanded.joints == read_chain(ARM, "base", "tool", q={"j1": 0.3}).joints


@pytest.mark.parametrize(
    ("robot", "base", "tip", "moving"),
    [
        ("panda_description/urdf/panda.urdf", "panda_link0", "panda_link8", 7),
        ("panda_description/urdf/panda.urdf", "panda_link8", "panda_leftfinger", 1),
        ("panda_description/urdf/panda.urdf", "panda_hand", "panda_rightfinger", 1),
        ("ur_description/urdf/ur5_robot.urdf", "base_link", "tool0", 6),
        ("xarm_description/urdf/xarm7.urdf", "link_base", "link_eef", 7),
        ("z1_description/urdf/z1.urdf", "link00", "link06", 6),
    ],
)
def test_real_robots_kinematics_equals_yourdfpy_s(robot, base, tip, moving):
    path = robots() / robot
    chain = read_chain(path, base, tip)
    assert sum(j["type"] != "fixed" for j in chain.joints) == moving
    assert_kinematics_agree(path, base, tip, count=3)


def test_panda_fingers_one_mimics_the_other():
    path = robots() / "panda_description/urdf/panda.urdf"
    (left,) = [j for j in read_chain(path, "panda_hand", "panda_leftfinger").joints if j["type"] != "fixed"]
    (right,) = read_chain(path, "panda_hand", "panda_rightfinger", prefix="p.").joints
    assert left["actuated"] is True and left["position_limit"] == [0.0, 0.04]
    assert right["mimic"] == {"joint": "p.panda_finger_joint1", "multiplier": 1.0, "offset": 0.0}


@pytest.mark.parametrize(
    "robot",
    [
        "panda_description/urdf/panda.urdf",
        "ur_description/urdf/ur5_robot.urdf",
        "z1_description/urdf/z1.urdf",
    ],
)
def test_every_origin_reproduces_the_file_s_rotation(robot):
    """Each joint's xyz and rpy give yourdfpy's origin matrix to 1e-15 (UR5's pitches are 1.57079632679)."""
    path = robots() / robot
    model = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
    for j in model.robot.joints:
        if j.type not in ("revolute", "continuous", "prismatic", "fixed"):
            continue
        (got,) = read_chain(path, j.parent, j.child).joints
        T = pose(rpy_rotation(got["origin"]["rpy"]), got["origin"]["xyz"])
        assert_allclose(T, np.eye(4) if j.origin is None else j.origin, rtol=0, atol=1e-15, err_msg=j.name)


# --- roll, pitch, yaw of a rotation -------------------------------------------------------------


def test_rpy_from_matrix_round_trip_at_random():
    rng = np.random.default_rng(0)
    for _ in range(200):
        rpy = rng.uniform([-math.pi, -math.pi / 2, -math.pi], [math.pi, math.pi / 2, math.pi])
        R = rpy_rotation(rpy)
        got = rpy_from_matrix(R)
        assert_allclose(rpy_rotation(got), R, rtol=0, atol=1e-15)
        assert_allclose(got, rpy, atol=1e-12)  # inside the ranges, the angles themselves


@pytest.mark.parametrize(
    "pitch", [math.pi / 2, -math.pi / 2, 1.57079632679, math.pi / 2 - 1e-9, -math.pi / 2 + 1e-12]
)
def test_rpy_from_matrix_near_the_poles(pitch):
    for roll, yaw in [(0.3, -1.2), (-2.9, 2.0), (0.0, 0.0), (math.pi, -math.pi / 3)]:
        R = rpy_rotation([roll, pitch, yaw])
        got = rpy_from_matrix(R)
        assert_allclose(rpy_rotation(got), R, rtol=0, atol=1e-15)
        assert abs(got[1]) <= math.pi / 2 and abs(abs(got[1]) - abs(pitch)) < 1e-6


def test_rpy_from_matrix_exactly_at_the_pole():
    """With the first column exactly (0, 0, -+1) the yaw is 0 and the roll carries the rest."""
    for sign in (1.0, -1.0):
        for roll in (0.4, -2.0, 3.0):
            cr, sr = math.cos(roll), math.sin(roll)
            R = np.array([[0.0, sign * sr, sign * cr], [0.0, cr, -sr], [-sign, 0.0, 0.0]])
            got = rpy_from_matrix(R)
            assert got[2] == 0.0 and got[1] == sign * math.pi / 2
            assert_allclose(rpy_rotation(got), R, rtol=0, atol=1e-15)


# --- what cannot be read ------------------------------------------------------------------------


def write(tmp_path: Path, joints: str, links: str = "base l1", name: str = "case.urdf") -> Path:
    path = tmp_path / name
    body = "".join(f'  <link name="{n}"/>\n' for n in links.split())
    path.write_text(f'<?xml version="1.0"?>\n<robot name="case">\n{body}{joints}</robot>\n', encoding="utf-8")
    return path


def revolute(name="j1", parent="base", child="l1", extra="", axis="0 0 1") -> str:
    return (
        f'  <joint name="{name}" type="revolute">\n    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
        f'    <axis xyz="{axis}"/>\n    <limit lower="-1" upper="1" effort="1" velocity="1"/>\n{extra}  </joint>\n'
    )


def message(*args, **kwargs) -> str:
    with pytest.raises(UrdfError) as info:
        read_chain(*args, **kwargs)
    return str(info.value)


def test_malformed_xml_names_the_line_and_column():
    assert message(DATA / "malformed.urdf", "base", "l1").startswith(
        f"{DATA / 'malformed.urdf'}:9:9: not well-formed XML: "
    )


def test_a_malformed_number_names_the_file_line_element_and_attribute():
    assert message(DATA / "bad_number.urdf", "base", "l1") == (
        f"{DATA / 'bad_number.urdf'}:5: <joint name='j1'>: <origin xyz>: '0 0 abc' is not three numbers"
    )


@pytest.mark.parametrize(
    ("element", "said"),
    [
        ('<origin xyz="1 2 3 4"/>', "<origin xyz>: '1 2 3 4' is not three numbers"),
        ('<origin rpy="0 0"/>', "<origin rpy>: '0 0' is not three numbers"),
        ('<mimic joint="j0" multiplier="two"/>', "<mimic multiplier>: 'two' is not a number"),
    ],
)
def test_numbers_that_yourdfpy_would_misread(tmp_path, element, said):
    path = write(tmp_path, revolute(extra=f"    {element}\n"))
    assert message(path, "base", "l1") == f"{path}:5: <joint name='j1'>: {said}"


@pytest.mark.parametrize(
    ("extra", "axis", "said"),
    [
        ('    <origin xyz="0 nan 0"/>\n', "0 0 1", "<origin xyz>: '0 nan 0' is not three finite numbers"),
        ('    <origin rpy="0 inf 0"/>\n', "0 0 1", "<origin rpy>: '0 inf 0' is not three finite numbers"),
        ('    <origin xyz=""/>\n', "0 0 1", "<origin xyz>: '' is not three numbers"),
        ("", "1 -inf 0", "<axis xyz>: '1 -inf 0' is not three finite numbers"),
        ('    <mimic joint="j0" offset="nan"/>\n', "0 0 1", "<mimic offset>: 'nan' is not a finite number"),
    ],
)
def test_numbers_that_are_not_finite_anywhere_in_the_file(tmp_path, extra, axis, said):
    path = write(tmp_path, revolute("j2", "base", "l2") + revolute(extra=extra, axis=axis), "base l1 l2")
    assert message(path, "base", "l2") == f"{path}:12: <joint name='j1'>: {said}"


@pytest.mark.parametrize(
    ("extra", "axis", "said"),
    [
        ("", "0 0 0", "<axis xyz>: is zero, not a direction"),
        ('    <mimic joint="nobody"/>\n', "0 0 1", "<mimic joint>: 'nobody' is not a joint of the file"),
        ('    <mimic joint="j0"/>\n', "0 0 1", "<mimic joint>: 'j0' is a fixed joint"),
        ('    <mimic joint="j2"/>\n', "0 0 1", "<mimic joint>: 'j2' mimics 'j1': the mimic joints form a cycle (j1 -> j2 -> j1), none of them moves on its own"),
    ],
)
def test_joints_on_the_chain_that_cannot_be_joints_of_a_limb(tmp_path, extra, axis, said):
    j0 = '  <joint name="j0" type="fixed">\n    <parent link="base"/>\n    <child link="l0"/>\n  </joint>\n'
    j2 = revolute("j2", "base", "l2", extra='    <mimic joint="j1"/>\n')
    path = write(tmp_path, revolute(extra=extra, axis=axis) + j0 + j2, "base l1 l0 l2")
    assert message(path, "base", "l1") == f"{path}:7: <joint name='j1'>: {said}"
    assert read_chain(path, "base", "l0").links == ["base", "l0"]  # off the chain it is not read


def test_an_unknown_link_lists_the_file_s_links(tmp_path):
    assert message(ARM, "base", "hand") == (
        f"{ARM}: link 'hand' is not in the file (links: base, l1, l2, l2_mount, l3, tool, camera)"
    )
    many = write(tmp_path, "", " ".join(f"l{i}" for i in range(14)))
    assert message(many, "l0", "hand").endswith(  # every link: the one meant may be any of them
        "(links: " + ", ".join(f"l{i}" for i in range(14)) + ")"
    )
    assert message(ARM, "base", "toll") == (
        f"{ARM}: link 'toll' is not in the file; did you mean 'tool'? (links: base, l1, l2, l2_mount, l3, tool, camera)"
    )


def test_links_of_different_trees_have_no_chain():
    path = DATA / "disconnected.urdf"
    assert message(path, "base", "l2") == (
        f"{path}: no chain of joints leads from link 'base' to link 'l2': they are in different trees "
        "('base' is a root, 'l2' hangs from the root 'island')"
    )
    assert "('island' is a root, 'base' is a root)" in message(path, "island", "base")


def test_a_tip_above_the_base_is_walked_up():
    """Each joint walked up is the same joint at its child's origin, its axis negated, then a
    fixed joint whose origin is the inverse of the URDF's (tests/test_urdf_reverse.py checks the
    Jacobians against Pinocchio's)."""
    down, up = read_chain(ARM, "l1", "l3"), read_chain(ARM, "l3", "l1")
    moving = [j["name"] for j in down.joints if j["type"] != "fixed"]
    assert [j["name"] for j in up.joints if j["type"] != "fixed"] == moving[::-1]
    assert up.links[0] == "l3" and up.links[-1] == "l1"
    for j in up.joints:
        if j["type"] != "fixed":
            (same,) = [k for k in down.joints if k["name"] == j["name"]]
            assert j["axis"] == [-a + 0.0 for a in same["axis"]] and j["origin"] == {"xyz": [0.0] * 3, "rpy": [0.0] * 3}


def test_a_floating_joint_on_the_chain_is_refused():
    path = DATA / "floating.urdf"
    assert message(path, "world", "l1") == (
        f"{path}:7: <joint name='free'>: type 'floating' cannot be a joint of a limb "
        "(revolute, continuous, prismatic or fixed only)"
    )
    assert len(read_chain(path, "body", "l1").joints) == 1


def test_a_link_with_two_parents_and_a_loop(tmp_path):
    two = write(tmp_path, revolute("a", "base", "l2") + revolute("b", "l1", "l2"), "base l1 l2")
    assert message(two, "base", "l2").endswith(
        "link 'l2' is the child of several joints (a, b): a URDF is a tree"
    )
    loop = write(tmp_path, revolute("a", "l1", "l2") + revolute("b", "l2", "l1"), "base l1 l2", "loop.urdf")
    assert "form a loop" in message(loop, "base", "l2")


def test_missing_names_and_ends(tmp_path):
    path = write(tmp_path, '  <joint name="j1" type="revolute">\n    <parent link="base"/>\n  </joint>\n')
    assert (
        message(path, "base", "l1")
        == f"{path}:5: <joint name='j1'>: needs a <parent link> and a <child link>"
    )
    path = write(tmp_path, revolute().replace(' type="revolute"', ""))
    assert message(path, "base", "l1").endswith(
        "<joint name='j1'>: has no type (revolute, continuous, prismatic or fixed only)"
    )
    bare = tmp_path / "bare.urdf"
    bare.write_text("<robot><link/></robot>", encoding="utf-8")
    assert message(bare, "base", "l1") == f"{bare}:1: <robot> has no name"
    assert message(tmp_path / "none.urdf", "base", "l1").startswith(
        f"{tmp_path / 'none.urdf'}: cannot be read: "
    )


def test_q_and_passive_name_the_joint_and_list_the_moving_ones():
    moving = "(the chain's moving joints: j1, j2, j3)"
    assert (
        message(ARM, "base", "tool", q={"j9": 1.0})
        == f"{ARM}: q: joint 'j9' is not a joint of the chain {moving}"
    )
    assert message(ARM, "base", "tool", q={"mount": 1.0}) == f"{ARM}: q: joint 'mount' is fixed {moving}"
    assert message(ARM, "base", "tool", passive=["camera_joint"]).startswith(
        f"{ARM}: passive: joint 'camera_joint' is not"
    )
    assert (
        message(ARM, "base", "tool", passive=["tool_joint"])
        == f"{ARM}: passive: joint 'tool_joint' is fixed {moving}"
    )
    assert (
        message(ARM, "base", "tool", q={"j1": math.nan})
        == f"{ARM}: q: joint 'j1': nan is not a finite number"
    )
    assert message(GRIPPER, "palm", "finger_r", q={"finger_r_joint": 0.01}) == (
        f"{GRIPPER}: q: joint 'finger_r_joint' mimics 'finger_l_joint' (the chain's moving joints: none)"
    )
    assert "passive: joint 'finger_r_joint' mimics" in message(
        GRIPPER, "palm", "finger_r", passive=iter(["finger_r_joint"])
    )


def test_meshes_are_never_looked_for(monkeypatch):
    """arm.urdf names a package:// mesh of a package that exists nowhere; no file name is resolved."""

    def resolve(*args, **kwargs):
        raise AssertionError(f"a mesh file name was resolved: {args} {kwargs}")

    monkeypatch.setattr(yourdfpy, "filename_handler_null", resolve)
    monkeypatch.setattr(yourdfpy.urdf, "filename_handler_magic", resolve)
    assert len(read_chain(ARM, "base", "tool").joints) == 5


def test_without_yourdfpy_or_xacro_the_message_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "xacro", None)
    xacro_file = DATA / "arm.urdf.xacro"
    hint = install_hint("urdf", "xacro")  # how this manipcli was installed: tests/test_plot.py tests the cases
    assert hint.endswith("[urdf]'") or "xacro" in hint
    assert message(xacro_file, "base", "tool") == (
        f"{xacro_file}: expanding a .xacro file needs the package xacro ({hint}); or expand it "
        f"first: xacro {xacro_file} > arm.urdf"
    )
    monkeypatch.setitem(sys.modules, "yourdfpy", None)
    assert (
        message(ARM, "base", "tool")
        == f"{ARM}: reading URDF files needs the package yourdfpy: {install_hint('urdf', 'yourdfpy')}"
    )


def test_a_xacro_error_is_a_urdf_error(tmp_path):
    pytest.importorskip("xacro")
    path = tmp_path / "bad.xacro"
    path.write_text(
        '<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"><link name="${1/}"/></robot>'
    )
    assert message(path, "base", "l1").startswith(f"{path}: xacro cannot expand it: ")


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.data())
def test_a_mangled_file_is_read_or_refused_with_a_urdf_error(tmp_path_factory, data):
    text = ARM.read_text(encoding="utf-8")
    for _ in range(data.draw(st.integers(1, 4))):
        at = data.draw(st.integers(0, len(text) - 1))
        cut = data.draw(st.integers(0, 12))
        text = (
            text[:at]
            + data.draw(st.sampled_from(["", "x", "<", '"', " nan", "-", "0 0", "/>", "é"]))
            + text[at + cut :]
        )
    path = tmp_path_factory.mktemp("mangled") / "arm.urdf"
    path.write_text(text, encoding="utf-8")
    try:
        chain = read_chain(path, "base", "tool")
    except UrdfError as e:
        assert str(e).startswith(str(path))
    else:
        assert yaml.safe_load(limb_yaml(chain, limb_name="arm"))[0]["joints"] == chain.joints


# --- the limb as YAML ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("path", "base", "tip", "options"),
    [
        (ARM, "base", "tool", {"q": {"j1": 0.1 + 0.2, "j3": 1e-7}, "passive": ["j2"], "prefix": "left_"}),
        (GRIPPER, "palm", "slider", {"angle_scale": DEG, "prefix": "yes"}),
        (GRIPPER, "palm", "pad_r", {"prefix": "on: [x] # "}),
        (ARM, "l2", "l2", {}),
    ],
)
def test_limb_yaml_reads_back_as_the_chain(path, base, tip, options):
    chain = read_chain(path, base, tip, **options)
    text = limb_yaml(chain, limb_name="null", angle_unit="deg")
    assert text.startswith(f'# {path}: link {base!r} to link {tip!r} (angles in deg)\n- name: "null"\n')
    assert yaml.safe_load(text) == [{"name": "null", "convention": "urdf", "joints": chain.joints}]
    lines = text.splitlines()
    assert lines[2:4] == ["  convention: urdf", "  joints:" + (" []" if not chain.joints else "")]
    assert len(lines) == 4 + len(chain.joints) and all(line.startswith("    - {") for line in lines[4:])


def test_limb_yaml_writes_numbers_in_their_shortest_form():
    text = limb_yaml(read_chain(ARM, "base", "tool", q={"j1": 0.1 + 0.2}), limb_name="arm")
    assert "theta: 0.30000000000000004" in text and "xyz: [0.0, 0.0, 1.0e-05]" in text
    assert "- name: arm\n" in text and "name: j1, type: revolute, actuated: true" in text


def test_importing_the_module_imports_none_of_the_urdf_packages():
    code = "import sys, manipcli.urdf; print(' '.join(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    loaded = {m.split(".")[0] for m in out.stdout.split()}
    assert "manipcli" in loaded and not loaded & {"yourdfpy", "lxml", "xacro", "trimesh", "yaml"}
