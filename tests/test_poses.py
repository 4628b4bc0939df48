"""The poses of the output (``manip analyze --poses``, ``manip fk``, ``Result.poses``,
``Configuration.poses``): against positions worked by hand from the DH parameters, under a rigid
motion of the whole mechanism, and the JSON's keys (stored results without them still match).
"""

from __future__ import annotations

import copy
import doctest
import importlib
import json
import subprocess
import sys

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose

import manipcli

import mechanisms as M
from conftest import ROOT, SPECS
from test_invariance import rigid_motion

FIVEBAR = SPECS / "fivebar_a.yaml"


def manip(*args: str, stdin: str | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "manipcli", *args], capture_output=True, text=True, input=stdin, cwd=ROOT)


def test_the_fivebar_by_hand():
    """Standard DH, planar: link k's origin is the base plus a_1 (cos, sin)(θ_1) + ... + a_k (cos, sin)(θ_1 + ... + θ_k);
    joint k sits at link k-1's origin, its axis along z; a contact with no position is at its link's origin."""
    data = yaml.safe_load(FIVEBAR.read_text())
    (t1, a1), (t2, a2) = [(j["theta"], j["a"]) for j in data["limbs"][0]["joints"]]
    (t5, a5), (t4, a4), (t3, a3) = [(j["theta"], j["a"]) for j in data["limbs"][1]["joints"]]
    poses = manipcli.load(FIVEBAR).poses
    pA1 = a1 * np.array([np.cos(t1), np.sin(t1), 0])
    pA2 = pA1 + a2 * np.array([np.cos(t1 + t2), np.sin(t1 + t2), 0])
    pB0 = np.array([2.0, 0, 0])
    pB1 = pB0 + a5 * np.array([np.cos(t5), np.sin(t5), 0])
    pB2 = pB1 + a4 * np.array([np.cos(t5 + t4), np.sin(t5 + t4), 0])
    pB3 = pB2 + a3 * np.array([np.cos(t5 + t4 + t3), np.sin(t5 + t4 + t3), 0])
    assert_allclose(poses.contact("cA").position, pA2, atol=1e-15)
    assert_allclose(poses.contact("cB").position, pB3, atol=1e-15)
    assert [j.name for j in poses.limb("B").joints] == ["j5", "j4", "j3"]
    assert_allclose([j.origin for j in poses.limb("A").joints], [np.zeros(3), pA1], atol=1e-15)
    assert_allclose([j.origin for j in poses.limb("B").joints], [pB0, pB1, pB2], atol=1e-15)
    for limb in poses.limbs:
        for j in limb.joints:
            assert_allclose(j.axis, [0, 0, 1], atol=1e-15)
    B = poses.limb("B")
    assert_allclose(B.tip.position, pB3, atol=1e-15)
    th = t5 + t4 + t3
    assert_allclose(B.tip.rotation, [[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]], atol=1e-15)
    # a complete contact's rows use no direction: none is given
    assert poses.contact("cA").z is None and poses.contact("cA").rotation is None


def test_contact_frames_as_the_analysis_uses_them():
    """A line contact: z its normal, x its tangent (made orthogonal to z), y = z x x; a planar
    contact in a spatial file: the two directions normal to z that its moment rows use."""
    mech = {
        "name": "frames", "object": {"position": [0.3, 0.1, 0.2]},
        "limbs": [{"name": "L", "base": {"rpy": [0.3, -0.2, 0.5]},
                   "joints": [{"name": "j1", "type": "revolute", "actuated": True, "theta": 0.4, "a": 0.5, "alpha": 0.7},
                              {"name": "j2", "type": "prismatic", "actuated": True, "d": 0.2}]}],
        "contacts": [
            {"name": "line", "limb": "L", "type": "line_friction", "position": [0.1, 0.0, 0.05], "normal": [0, 0, 1], "tangent": [1, 0, 0.3]},
            {"name": "plane", "limb": "L", "type": "planar", "normal": [0, 1, 0]},
            {"name": "pt", "limb": "L", "type": "point", "normal": [1, 1, 0]},
        ],
    }
    conf = manipcli.load(mech)
    T = conf.kinematics.link_frames[0][-1]
    R = T[:3, :3]
    line, plane, pt = conf.poses.contacts
    assert_allclose(line.position, T[:3, 3] + R @ [0.1, 0.0, 0.05], atol=1e-15)
    assert_allclose(line.z, R[:, 2], atol=1e-15)
    assert_allclose(line.x, R[:, 0], atol=1e-15)  # [1, 0, 0.3] less its normal part
    assert_allclose(line.y, R[:, 1], atol=1e-15)
    assert_allclose(line.rotation, R, atol=1e-15)
    assert_allclose(plane.z, R[:, 1], atol=1e-15)
    frame = plane.rotation
    assert_allclose(frame.T @ frame, np.eye(3), atol=1e-15)
    assert np.linalg.det(frame) == pytest.approx(1.0)
    assert pt.z is not None and pt.x is None and pt.y is None
    # the rows of H are these axes: the planar contact's fn, mx, my; the line contact's my, mn
    asm = manipcli.matrices(mech)

    def row(label: str, contact: str, part: str) -> np.ndarray:
        cols = [k for k, c in enumerate(asm.contact_force_labels) if c.startswith(f"{contact}.{part}")]
        return asm.H[asm.row_labels.index(label), cols]

    assert_allclose(row("plane.fn", "plane", "f"), plane.z, atol=1e-15)
    assert_allclose(row("plane.mx", "plane", "m"), plane.x, atol=1e-15)
    assert_allclose(row("plane.my", "plane", "m"), plane.y, atol=1e-15)
    assert_allclose(row("line.my", "line", "m"), line.y, atol=1e-15)
    assert_allclose(row("line.mn", "line", "m"), line.z, atol=1e-15)
    assert_allclose(row("pt.fn", "pt", "f"), pt.z, atol=1e-15)
    assert_allclose(pt.z, R @ (np.array([1, 1, 0]) / np.sqrt(2)), atol=1e-15)


def _spatial(name: str) -> dict:
    return yaml.safe_load((SPECS / name).read_text())


@pytest.mark.parametrize("name", ["three_finger_soft.yaml", "stewart.yaml", "rolling_pin.yaml", "puma560_standard_deg.yaml"])
def test_a_rigid_motion_of_everything_moves_every_pose(name):
    mech = _spatial(name)
    rng = np.random.default_rng(7)
    before = manipcli.load(mech).poses
    for _ in range(2):
        T = M.homogeneous(M.random_rotation(rng), rng.normal(size=3))
        R, t = T[:3, :3], T[:3, 3]
        after = manipcli.load(rigid_motion(copy.deepcopy(mech), T)).poses
        assert_allclose(after.object_position, R @ before.object_position + t, atol=1e-12)
        for a, b in zip(before.contacts, after.contacts, strict=True):
            assert_allclose(b.position, R @ a.position + t, atol=1e-12)
            for key in ("x", "y", "z"):
                u, v = getattr(a, key), getattr(b, key)
                assert (u is None) == (v is None)
                if key == "z" and u is not None:
                    assert_allclose(v, R @ u, atol=1e-12)
        for la, lb in zip(before.limbs, after.limbs, strict=True):
            for ka, kb in zip(la.links, lb.links, strict=True):
                assert_allclose(kb.transform, T @ ka.transform, atol=1e-12)
            for ja, jb in zip(la.joints, lb.joints, strict=True):
                assert_allclose(jb.origin, R @ ja.origin + t, atol=1e-12)
                assert_allclose(jb.axis, R @ ja.axis, atol=1e-12)


def test_the_json_of_analyze_poses():
    out = manip("analyze", str(FIVEBAR), "--poses", "--format", "json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    plain = json.loads(manip("analyze", str(FIVEBAR), "--format", "json").stdout)
    assert set(data) - set(plain) == {"poses"}
    assert {k: v for k, v in data.items() if k != "poses"} == plain  # nothing else changes
    poses = data["poses"]
    assert set(poses) == {"object", "contacts", "limbs"}
    assert [set(c) for c in poses["contacts"]] == [{"name", "type", "limb", "link", "link_name", "position", "x", "y", "z"}] * 2
    assert set(poses["limbs"][0]) == {"name", "links", "joints"}
    assert set(poses["limbs"][0]["joints"][0]) == {"name", "type", "actuated", "link", "origin", "axis"}
    assert set(poses["limbs"][0]["links"][0]) == {"link", "name", "position", "rotation"}
    result = manipcli.analyze(FIVEBAR, poses=True)
    assert result.to_dict() == data | {"file": result.file}
    assert_allclose(poses["contacts"][1]["position"], result.poses.contact("cB").position, rtol=0, atol=0)


def test_check_compares_the_poses_only_when_the_golden_file_has_them(tmp_path):
    """A stored result without poses still matches (its keys are all there is to compare); one
    with them is compared on them too, and a moved contact is a difference."""
    stored = tmp_path / "with.json"
    stored.write_text(manip("analyze", str(FIVEBAR), "--poses", "-f", "json").stdout)
    assert manip("check", str(FIVEBAR), "--golden", str(stored)).returncode == 0
    old = tmp_path / "without.json"
    old.write_text(manip("analyze", str(FIVEBAR), "-f", "json").stdout)
    assert manip("check", str(FIVEBAR), "--golden", str(old)).returncode == 0
    data = json.loads(stored.read_text())
    data["poses"]["contacts"][0]["position"][0] += 1e-3
    stored.write_text(json.dumps(data))
    out = manip("check", str(FIVEBAR), "--golden", str(stored))
    assert out.returncode == 1 and "poses.contacts[0].position[0]" in out.stdout + out.stderr


def test_fk_prints_where_each_contact_is():
    out = manip("fk", str(FIVEBAR), "--format", "json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["format"] == "manipcli.poses/1" and data["name"] == "fivebar-a"
    poses = manipcli.load(FIVEBAR).poses
    assert data["contacts"][0]["position"] == [float(x) for x in poses.contact("cA").position]
    assert_allclose(data["centroid"], (poses.contact("cA").position + poses.contact("cB").position) / 2, atol=1e-15)
    table = manip("fk", str(FIVEBAR))
    assert table.returncode == 0 and "contact poses" in table.stdout and "joint axes" in table.stdout
    # the line to paste: the file with it has its reference point at the centroid
    (pasted,) = [line for line in table.stdout.splitlines() if line.startswith("  object: ")]
    assert_allclose(yaml.safe_load(pasted)["object"]["position"], data["centroid"], atol=1e-9)
    shown = manip("analyze", str(FIVEBAR), "--poses")
    assert shown.returncode == 0 and "contact poses" in shown.stdout
    assert "contact poses" not in manip("analyze", str(FIVEBAR)).stdout


def test_fk_of_a_bad_file_is_an_error_without_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nobject: {position: [0, 0, 0]}\nlimbs: []\ncontacts:\n  - {name: c, limb: nope, type: complete}\n")
    out = manip("fk", str(bad))
    assert out.returncode == 1 and out.stdout == ""
    assert f"{bad}:3:" in out.stderr and "Traceback" not in out.stderr


@pytest.mark.parametrize("owner", ["manipcli.result.Result", "manipcli.api.Configuration"])
def test_the_docstring_examples_of_the_poses_run(owner, monkeypatch):
    monkeypatch.chdir(ROOT)
    module, name = owner.rsplit(".", 1)
    doc = getattr(importlib.import_module(module), name).__dict__["poses"].__doc__
    test = doctest.DocTestParser().get_doctest(doc, {}, f"{owner}.poses", None, 0)
    assert test.examples
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    runner.run(test)
    assert runner.summarize(verbose=False).failed == 0
