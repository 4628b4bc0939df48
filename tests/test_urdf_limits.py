"""A ``urdf:`` limb's actuator limits: the URDF's kept, dropped (``urdf.limits: false``) or set
joint by joint in the mechanism file (``velocity_limit``, ``torque_limit`` by the URDF's names).

Solo12 of example-robot-data gives every joint the placeholders ``effort=1000 velocity=1000``
(the issue's "translation 110.9" m/s polytope). The polytopes with the limits set in the file
are checked against those with the URDF's by the polytopes' own scaling: the image of a box
scaled by ``c`` about 0 is the polytope scaled by ``c`` (its radii by ``c``, its volume by
``c^6``), which no part of the override code takes part in.
"""

from __future__ import annotations

import shutil

import pytest
import yaml
from test_polytope_plumbing import robot

import manipcli
from manipcli.errors import InputError

from conftest import SPECS
from test_loader import assert_located

pytest.importorskip("yourdfpy", reason="reading URDF files needs yourdfpy (the extra urdf)")
pytest.importorskip("scipy")

LEGS = ("FL", "FR", "HL", "HR")
JOINTS = ("HAA", "HFE", "KFE")


def solo(limits: bool = True, velocity: float | None = None, torque: float | None = None) -> dict:
    """Solo12 standing on its four feet (hard fingers on the ground, the object), its body held:
    twelve actuators; the URDF's limits read or not, and the file's for every joint."""
    urdf = str(robot("solo_description/robots/solo12.urdf"))
    limbs = []
    for leg in LEGS:
        front = leg[0] == "F"
        limb = {"name": leg, "urdf": {"file": urdf, "base_link": "base_link", "tip_link": f"{leg}_FOOT"},
                "q": {f"{leg}_HFE": 0.8 if front else -0.8, f"{leg}_KFE": -1.6 if front else 1.6}}
        if not limits:
            limb["urdf"]["limits"] = False
        if velocity is not None:
            limb["velocity_limit"] = {f"{leg}_{j}": velocity for j in JOINTS}
        if torque is not None:
            limb["torque_limit"] = {f"{leg}_{j}": [-torque, torque] for j in JOINTS}
        limbs.append(limb)
    contacts = [{"name": f"c{leg}", "limb": leg, "link": f"{leg}_FOOT", "type": "hard_finger", "frame": "world",
                 "normal": [0, 0, 1]} for leg in LEGS]
    return {"name": "solo12", "object": {"position": [0, 0, -0.25]}, "limbs": limbs, "contacts": contacts}


def test_solo12_reads_its_placeholder_limits_from_the_urdf():
    r = manipcli.analyze(solo(), polytopes=True)
    joints = [j for limb in r.mechanism.limbs for j in limb.joints if j.type != "fixed"]
    assert len(joints) == 12 and {(j.velocity_limit, j.torque_limit) for j in joints} == {(1000.0, 1000.0)}
    assert r.polytopes["velocity_polytope"].inscribed_radius["translation"] == pytest.approx(110.9, abs=0.05)


def test_limits_false_drops_the_urdfs_limits():
    """No limit read: the polytopes, asked for, say that no joint has one; the analysis is the
    one with the limits (limits play no part in it)."""
    m = manipcli.load(solo(limits=False)).mechanism
    assert all(j.velocity_limit is None and j.torque_limit is None and j.position_limit is None
               for limb in m.limbs for j in limb.joints)
    r = manipcli.analyze(solo(limits=False), polytopes=True).to_dict()
    assert r["velocity_polytope"] == {"not_computed": "no actuated joint has a velocity_limit"}
    assert r["force_polytope"] == {"not_computed": "no actuated joint has a torque_limit"}
    with_limits = manipcli.analyze(solo()).to_dict()
    assert {k: v for k, v in r.items() if "polytope" not in k and k != "file"} == {
        k: v for k, v in with_limits.items() if k != "file"}


@pytest.mark.parametrize("limits", [True, False], ids=["over-the-urdfs", "after-dropping-them"])
def test_limits_set_in_the_file_replace_the_urdfs(limits):
    """10 rad/s and ±2.5 N·m on every joint, over the URDF's 1000 or after dropping them: the
    polytopes are the placeholders' scaled by 1/100 and 1/400."""
    urdf = manipcli.analyze(solo(), polytopes=True).polytopes
    mine = manipcli.analyze(solo(limits=limits, velocity=10.0, torque=2.5), polytopes=True)
    joints = [j for limb in mine.mechanism.limbs for j in limb.joints if j.type != "fixed"]
    assert {j.velocity_limit for j in joints} == {10.0} and {tuple(j.torque_limit) for j in joints} == {(-2.5, 2.5)}
    for name, c in (("velocity_polytope", 10.0 / 1000.0), ("force_polytope", 2.5 / 1000.0)):
        a, b = urdf[name], mine.polytopes[name]
        for part in ("translation", "rotation"):
            assert b.inscribed_radius[part] == pytest.approx(c * a.inscribed_radius[part], rel=1e-7), (name, part)
        assert b.volume == pytest.approx(c**6 * a.volume, rel=1e-6) and b.dimension == a.dimension == 6
    assert mine.polytopes["velocity_polytope"].inscribed_radius["translation"] == pytest.approx(1.109, abs=5e-4)


def test_a_limit_set_for_some_joints_keeps_the_urdfs_for_the_others():
    data = solo()
    data["limbs"][0]["velocity_limit"] = {"FL_KFE": [-3, 5]}
    data["limbs"][1]["torque_limit"] = {"FR_HAA": 2}
    m = manipcli.load(data).mechanism
    fl, fr = ({j.name: j for j in m.limbs[k].joints} for k in (0, 1))
    assert fl["FL_KFE"].velocity_limit == [-3.0, 5.0] and fl["FL_HFE"].velocity_limit == 1000.0
    assert fr["FR_HAA"].torque_limit == 2.0 and fr["FR_HAA"].velocity_limit == 1000.0 and fr["FR_HFE"].torque_limit == 1000.0


def test_a_prefixed_limb_names_its_joints_by_the_urdfs_names():
    data = solo(velocity=10.0)
    data["limbs"][0]["urdf"]["prefix"] = "a_"
    data["contacts"][0]["link"] = "FL_FOOT"
    m = manipcli.load(data).mechanism
    assert {j.name: j.velocity_limit for j in m.limbs[0].joints if j.type != "fixed"} == {
        "a_FL_HAA": 10.0, "a_FL_HFE": 10.0, "a_FL_KFE": 10.0}


def test_the_limb_loads_again_as_written_by_hand():
    """The loaded model holds the limb in the ``convention: urdf`` form with the file's limits
    on its joints, and no URDF key: it loads again without the URDF file, to the same limits."""
    m = manipcli.load(solo(limits=False, velocity=10.0)).mechanism
    again = manipcli.load(m).mechanism
    assert again == m and all(lb.urdf is None and lb.velocity_limit is None for lb in again.limbs)


# --- problems, located ------------------------------------------------------------------------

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
    shutil.copy(SPECS / "urdf" / "panda_arm.urdf", tmp_path / "panda_arm.urdf")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def with_limits(block: str) -> str:
    return ARM.replace("    q: {", block + "    q: {", 1)


@pytest.mark.parametrize(
    ("block", "expected"),
    [
        ("    velocity_limit: {panda_jiont2: 1}\n",
         [("limbs[0].velocity_limit.panda_jiont2", "1}", "the limb's chain has no joint 'panda_jiont2'; did you mean 'panda_joint2'?")]),
        ("    torque_limit: {panda_joint8: 5}\n",
         [("limbs[0].torque_limit.panda_joint8", "5}", "'panda_joint8' is a fixed joint")]),
        ("    velocity_limit: {panda_joint1: -1}\n",
         [("limbs[0].velocity_limit.panda_joint1", "-1}", "-1: a limit must be positive (or [min, max])")]),
        ("    torque_limit: {panda_joint1: [3, 1]}\n",
         [("limbs[0].torque_limit.panda_joint1", "[3, 1]", "[3, 1]: the first must be less than the second")]),
        ("    torque_limit: {panda_joint1: fast}\n",
         [("limbs[0].torque_limit.panda_joint1", "fast", "a limit is a positive number (the range [-v, v]) or a list [min, max]")]),
        ("    velocity_limit: {panda_joint1: .inf}\n",
         [("limbs[0].velocity_limit.panda_joint1", ".inf", "a limit must be finite")]),
        ("    velocity_limit: [1, 2]\n",
         [("limbs[0].velocity_limit", "[1, 2]", "must be a mapping of keys")]),
    ],
)
def test_a_bad_limit_of_a_urdf_limb_is_located(here, block, expected):
    assert_located(with_limits(block), expected)


def test_limits_of_a_urdf_must_be_true_or_false(here):
    text = ARM.replace("tip_link: panda_hand}", "tip_link: panda_hand, limits: drop}")
    assert_located(text, [("limbs[0].urdf.limits", "drop}", "must be true or false")])


def test_a_limit_map_needs_urdf(here):
    text = ARM + "  - name: b\n    joints: [{name: k, type: revolute, actuated: true}]\n    velocity_limit: {k: 1}\n"
    text = text.replace("contacts:\n  - {name: c, limb: a, link: panda_hand, type: complete}\n", "")
    text += "contacts:\n  - {name: c, limb: a, link: panda_hand, type: complete}\n"
    assert_located(text, [("limbs[1].velocity_limit", "{k: 1}", "`velocity_limit` goes with `urdf`")])


def test_the_panda_with_its_limits_dropped_and_one_set(here):
    """The Panda file's limits are the URDF's; dropped, only the one set in the file is left."""
    text = with_limits("    velocity_limit: {panda_joint1: 1.5}\n").replace("tip_link: panda_hand}", "tip_link: panda_hand, limits: false}")
    joints = manipcli.load_text(text).mechanism.limbs[0].joints
    assert [j.velocity_limit for j in joints] == [1.5] + [None] * 8
    assert all(j.torque_limit is None and j.position_limit is None for j in joints)
    assert yaml.safe_load(text)["limbs"][0]["urdf"]["limits"] is False
    with pytest.raises(InputError):
        manipcli.load_text(text.replace("limits: false", "limits: 0"))


def _doc_limb(page: str) -> dict:
    """The limb of the YAML example with ``limits: false`` in ``docs/<page>``."""
    import re

    from conftest import ROOT

    text = (ROOT / "docs" / page).read_text(encoding="utf-8")
    (block,) = [b for b in re.findall(r"```yaml\n(.*?)```", text, flags=re.S) if "limits: false" in b]
    data = yaml.safe_load(block)
    limbs = data["limbs"] if isinstance(data, dict) else data
    return limbs[0]


def test_the_examples_of_the_docs_load_to_the_limits_they_say():
    """docs/urdf.md (the Panda) and docs/polytopes.md (a Solo12 leg), as written."""
    from manipcli.loader import load_data

    arm = _doc_limb("urdf.md")
    arm["urdf"]["file"] = str(SPECS / arm["urdf"]["file"])
    mech = {"name": "doc", "object": {"position": [0.5, 0, 0.5]}, "limbs": [arm],
            "contacts": [{"name": "c", "limb": "arm", "link": "panda_hand", "type": "complete"}]}
    joints = {j.name: j for j in load_data(mech).mechanism.limbs[0].joints}
    assert joints["panda_joint1"].velocity_limit == 1.0 and joints["panda_joint1"].torque_limit == [-40.0, 40.0]
    assert joints["panda_joint2"].velocity_limit == 1.0 and joints["panda_joint2"].torque_limit is None
    assert joints["panda_joint3"].velocity_limit is None and joints["panda_joint3"].position_limit is None
    leg = _doc_limb("polytopes.md")
    leg["urdf"]["file"] = str(robot("solo_description/robots/solo12.urdf"))
    mech = {"name": "doc", "object": {"position": [0, 0, -0.25]}, "limbs": [leg],
            "contacts": [{"name": "c", "limb": "FL", "link": "FL_FOOT", "type": "hard_finger", "frame": "world", "normal": [0, 0, 1]}]}
    joints = [j for j in load_data(mech).mechanism.limbs[0].joints if j.type != "fixed"]
    assert [(j.velocity_limit, j.torque_limit) for j in joints] == [(10.0, 2.5), (10.0, 2.5), (10.0, [-2.0, 3.0])]
