"""Limbs read from URDF files in a mechanism file (``urdf:``, ``q``, ``passive``): what they read
and how their problems are located (the reading itself is checked in tests/test_urdf.py and
against Pinocchio in tests/test_urdf_robots.py)."""

from __future__ import annotations

import shutil
import subprocess
import sys

import pytest

import manipcli
from manipcli.errors import InputError

from conftest import SPECS
from test_loader import assert_located

pytest.importorskip("yourdfpy", reason="reading URDF files needs yourdfpy (the extra urdf)")

ARM = """\
name: arm
object: {position: [0.5, 0, 0.5]}
limbs:
  - name: a
    urdf: {file: panda_arm.urdf, base_link: panda_link0, tip_link: panda_hand}
    q: {panda_joint2: -0.3, panda_joint4: -2.2, panda_joint6: 1.9}
contacts:
  - {name: c, limb: a, link: panda_hand, type: complete}
"""


@pytest.fixture
def here(tmp_path, monkeypatch):
    """A directory holding the Panda's URDF, the working directory of the test."""
    shutil.copy(SPECS / "urdf" / "panda_arm.urdf", tmp_path / "panda_arm.urdf")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def edit(old: str, new: str, text: str = ARM) -> str:
    assert text.count(old) == 1, old
    return text.replace(old, new)


def test_the_arm_reads_its_chain_values_and_actuation(here):
    loaded = manipcli.load_text(edit("    q:", "    passive: [panda_joint7]\n    q:"))
    st = loaded.kinematics.structure
    assert st.joint_names == [f"panda_joint{k}" for k in range(1, 8)]
    assert st.actuated.tolist() == [True] * 6 + [False]
    assert st.q0.tolist() == [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.0]
    limb = loaded.mechanism.limbs[0]
    assert [j.type for j in limb.joints][-2:] == ["fixed", "fixed"] and limb.convention == "urdf"
    assert limb.joints[0].position_limit == [-2.8973, 2.8973] and limb.joints[0].torque_limit == 87.0


def test_a_urdf_path_is_relative_to_the_mechanism_file(here, tmp_path):
    sub = tmp_path / "robots"
    sub.mkdir()
    shutil.move(str(tmp_path / "panda_arm.urdf"), sub / "panda_arm.urdf")
    (sub / "arm.yaml").write_text(ARM, encoding="utf-8")
    assert manipcli.analyze(str(sub / "arm.yaml")).mobility["redundancy"] == 1  # seven joints, six rows
    out = subprocess.run([sys.executable, "-m", "manipcli", "validate", "robots/arm.yaml"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        ("panda_joint2: -0.3", "panda_joint9: -0.3", [("limbs[0].q.panda_joint9", "-0.3", "the limb's chain has no joint 'panda_joint9'")]),
        ("panda_joint2: -0.3", "panda_joint8: -0.3", [("limbs[0].q.panda_joint8", "-0.3", "'panda_joint8' is a fixed joint")]),
        ("    q:", "    passive: [nope]\n    q:", [("limbs[0].passive[0]", "nope", "has no joint 'nope'")]),
        ("    q:", "    joints: []\n    q:", [("limbs[0].joints", "[]", "has no `joints`: its joints are the URDF's")]),
        ("tip_link: panda_hand}", "tip_link: hand}", [("limbs[0].urdf", "{file", "link 'hand' is not in the file")]),
        ("file: panda_arm.urdf", "file: missing.urdf", [("limbs[0].urdf", "{file", "missing.urdf")]),
        ("link: panda_hand, type", "link: panda_tool, type", [("contacts[0].link", "panda_tool", "has no link 'panda_tool' (its links: 'panda_link0', ")]),
    ],
)
def test_problems_of_a_urdf_limb_are_located(here, old, new, expected):
    assert_located(edit(old, new), expected)


def test_q_and_passive_need_urdf(here):
    text = ARM + "  - name: b\n    joints: [{name: k, type: revolute, actuated: true}]\n    q: {k: 1}\n"
    text = text.replace("contacts:\n  - {name: c, limb: a, link: panda_hand, type: complete}\n", "")
    text += "contacts:\n  - {name: c, limb: a, link: panda_hand, type: complete}\n"
    assert_located(text, [("limbs[1].q", "{k: 1}", "`q` goes with `urdf`")])


def test_a_broken_urdf_is_one_problem_naming_its_file_line_and_element(here):
    urdf = (here / "panda_arm.urdf").read_text(encoding="utf-8").replace('xyz="0 -0.316 0"', 'xyz="0 -0.316"')
    (here / "panda_arm.urdf").write_text(urdf, encoding="utf-8")
    line = urdf[: urdf.index('<joint name="panda_joint3"')].count("\n") + 1  # the element's line
    with pytest.raises(InputError) as err:
        manipcli.load_text(ARM, "m.yaml")
    (p,) = err.value.problems  # the contact's link is not looked for in a limb that could not be read
    assert p.format() == (
        f"m.yaml:5:11: limbs[0].urdf: panda_arm.urdf:{line}: <joint name='panda_joint3'>: <origin xyz>: "
        "'0 -0.316' is not three numbers"
    )


def test_two_limbs_of_one_urdf_need_a_prefix_each(here):
    two = ARM.replace("contacts:", "  - name: b\n    urdf: {file: panda_arm.urdf, base_link: panda_link0, tip_link: panda_hand}\ncontacts:")
    with pytest.raises(InputError) as err:
        manipcli.load_text(two, "m.yaml")
    messages = [p.message for p in err.value.problems]
    # seven moving joints and two fixed ones, in one problem
    assert len(messages) == 1 and "urdf.prefix" in messages[0] and "duplicate joint name" in messages[0], messages
    assert "8 more of its joint names are used already too" in messages[0]
    assert {p.dotted for p in err.value.problems} == {"limbs[1].urdf"}
    fixed = two.replace("tip_link: panda_hand}\ncontacts", "tip_link: panda_hand, prefix: b_}\ncontacts")
    assert manipcli.load_text(fixed).kinematics.structure.joint_names[7] == "b_panda_joint1"


def test_a_mimic_finger_without_its_leader_names_the_joint(here):
    text = """\
name: finger
object: {position: [0, 0, 0.1]}
limbs:
  - name: right
    urdf: {file: panda_arm.urdf, base_link: panda_hand, tip_link: panda_rightfinger}
contacts:
  - {name: c, limb: right, type: hard_finger, normal: [0, 1, 0]}
"""
    assert_located(text, [("limbs[0].urdf", "{file", "joint 'panda_finger_joint2'.mimic.joint of panda_arm.urdf: unknown joint 'panda_finger_joint1'")])


def test_without_yourdfpy_the_message_says_how_to_install_it(here, monkeypatch):
    from manipcli.extras import install_hint

    monkeypatch.setitem(sys.modules, "yourdfpy", None)
    with pytest.raises(InputError) as err:
        manipcli.load_text(ARM, "m.yaml")
    (p,) = err.value.problems
    assert p.message == f"panda_arm.urdf: reading URDF files needs the package yourdfpy: {install_hint('urdf', 'yourdfpy')}"
