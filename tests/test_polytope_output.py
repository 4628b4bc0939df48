"""The capacity polytopes in the results: when they are computed, their JSON and their lines in
the tables, and the units of the limits (the polytopes themselves: tests/test_polytope.py)."""

from __future__ import annotations

import copy
import json
import math
import subprocess
import sys

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose

import manipcli
from manipcli.polytope import force_polytope, velocity_polytope
from manipcli.render import render_tables
from manipcli.result import canonical_basis, polytope_dict

from conftest import SPECS

pytest.importorskip("scipy")

FIVEBAR = SPECS / "fivebar_a_limits.yaml"
TWO_FINGER = SPECS / "two_finger_limits.yaml"


def data(path) -> dict:
    return yaml.safe_load(path.read_text(encoding="utf-8"))


def test_a_file_without_limits_has_no_polytope():
    r = manipcli.analyze(SPECS / "fivebar_a.yaml")
    assert "velocity_polytope" not in r.to_dict() and "force_polytope" not in r.to_dict()
    assert "polytope" not in render_tables(r, 80)


def test_the_polytopes_are_computed_only_when_asked(monkeypatch):
    """Without ``polytopes=True`` a file with limits has no polytope key or line, and no
    polytope function is called; with it, both are there."""
    import manipcli.polytope

    def never(*args, **kwargs):
        raise AssertionError("a polytope computed without being asked for")

    with monkeypatch.context() as m:
        m.setattr(manipcli.polytope, "velocity_polytope", never)
        m.setattr(manipcli.polytope, "force_polytope", never)
        r = manipcli.analyze(FIVEBAR)
        out = r.to_dict()
        assert r.polytopes == {} and not r.polytopes_asked
        assert "velocity_polytope" not in out and "force_polytope" not in out and out["warnings"] == []
        assert "polytope" not in render_tables(r, 80)
    asked = manipcli.analyze(FIVEBAR, polytopes=True)
    assert set(asked.polytopes) == {"velocity_polytope", "force_polytope"}
    assert {k: v for k, v in asked.to_dict().items() if "polytope" not in k} == out  # the rest unchanged
    assert r.with_polytopes().to_dict() == asked.to_dict()


def test_the_json_holds_the_polytopes_of_the_limits():
    r = manipcli.analyze(FIVEBAR, polytopes=True)
    out = r.to_dict()
    asm = r.assembly
    by_hand = velocity_polytope(asm, [-1.0, -1.0], [1.0, 1.0])  # j1, j5: velocity_limit 1
    v = out["velocity_polytope"]
    assert v["task_labels"] == ["vx", "vy", "wz"] and v["dimension"] == by_hand.dimension == 2
    assert_allclose(sorted(map(tuple, v["vertices"])), sorted(map(tuple, by_hand.vertices)), atol=1e-12)
    assert v["volume"] == pytest.approx(by_hand.volume, rel=1e-12)
    f = out["force_polytope"]
    assert_allclose(f["volume"], force_polytope(asm, [-2.0, -2.0], [2.0, 2.0]).volume, rtol=1e-12)
    assert len(f["unbounded"]) == 1 and set(f) == set(v)
    json.dumps(out, allow_nan=False)


def test_a_missing_limit_leaves_its_polytope_out_and_says_which_joint():
    mech = data(FIVEBAR)
    del mech["limbs"][1]["joints"][0]["velocity_limit"]  # j5
    r = manipcli.analyze(mech, polytopes=True)
    why = "the actuated joint 'j5' has no velocity_limit"
    assert r.to_dict()["velocity_polytope"] == {"not_computed": why} and "vertices" in r.to_dict()["force_polytope"]
    assert f"velocity polytope: not computed: {why}" in render_tables(r, None)
    assert r.to_dict()["warnings"] == [f"velocity_polytope: not computed: {why}"]
    assert "velocity_polytope" not in manipcli.analyze(mech).to_dict()  # not asked: not said


def test_limits_in_a_file_in_degrees_are_degrees_per_second():
    """The two-finger file in degrees against the same file in radians (angles and speed limits
    times pi/180, torques as they are): the same polytopes."""
    deg = data(TWO_FINGER)
    rad = copy.deepcopy(deg)
    rad["angle_unit"] = "rad"
    for limb in rad["limbs"]:
        assert "rpy" not in limb.get("base", {})  # no other angles to convert
        for j in limb["joints"]:
            for key in ("theta", "alpha"):
                if key in j:
                    j[key] = math.radians(j[key])
            j["velocity_limit"] = math.radians(j["velocity_limit"])
    a, b = manipcli.analyze(deg, polytopes=True).to_dict(), manipcli.analyze(rad, polytopes=True).to_dict()
    for key in ("velocity_polytope", "force_polytope"):
        assert_allclose(np.array(a[key]["vertices"]), np.array(b[key]["vertices"]), atol=1e-12)
        for part, value in a[key]["inscribed_radius"].items():
            other = b[key]["inscribed_radius"][part]
            assert (value is None and other is None) or value == pytest.approx(other, rel=1e-12), (key, part)


def test_an_infinite_radius_is_null_in_the_json_and_infinite_in_the_table():
    r = manipcli.analyze(TWO_FINGER, polytopes=True)
    assert r.to_dict()["velocity_polytope"]["inscribed_radius"]["rotation"] is None
    assert "rotation ∞" in render_tables(r, None)


def test_the_json_is_the_same_whatever_order_or_basis_the_geometry_gives():
    poly = manipcli.analyze(SPECS / "stewart_limits.yaml", polytopes=True).polytopes["velocity_polytope"]
    rng = np.random.default_rng(1)
    shuffled = type(poly)(**{**poly.__dict__, "vertices": poly.vertices[rng.permutation(len(poly.vertices))],
                             "halfspaces": poly.halfspaces[rng.permutation(len(poly.halfspaces))]})
    labels = ["vx", "vy", "vz", "wx", "wy", "wz"]
    assert polytope_dict(shuffled, labels) == polytope_dict(poly, labels)
    Q, _ = np.linalg.qr(rng.normal(size=(6, 3)))
    R, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    assert_allclose(canonical_basis((Q @ R).T), canonical_basis(Q.T), atol=1e-12)
    assert_allclose(canonical_basis(Q.T) @ canonical_basis(Q.T).T, np.eye(3), atol=1e-12)


def test_the_table_and_the_command_line():
    out = subprocess.run([sys.executable, "-m", "manipcli", "analyze", str(FIVEBAR), "--polytopes"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "velocity polytope: 4 vertices, 2-dimensional, area 11.34" in " ".join(out.stdout.split())
    assert "force polytope: 4 vertices, 2-dimensional, area 5.643" in " ".join(out.stdout.split())
    plain = subprocess.run([sys.executable, "-m", "manipcli", "analyze", str(FIVEBAR)], capture_output=True, text=True)
    assert plain.returncode == 0 and "polytope" not in plain.stdout and plain.stderr == ""
    assert plain.stdout.splitlines()[:20] == out.stdout.splitlines()[:20]  # the tables before the polytopes


def test_a_file_without_limits_asked_for_polytopes_says_why_they_are_not_there():
    out = subprocess.run([sys.executable, "-m", "manipcli", "analyze", str(SPECS / "fivebar_a.yaml"), "--polytopes", "-f", "json"],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["velocity_polytope"] == {"not_computed": "no actuated joint has a velocity_limit"}
    assert data["force_polytope"] == {"not_computed": "no actuated joint has a torque_limit"}
    assert out.stderr == "" and data["warnings"] == []  # the keys say it; the file says nothing of limits


@pytest.mark.parametrize(
    ("bad", "message"),
    [
        ("velocity_limit: x", "a limit is a positive number (the range [-v, v]) or a list [min, max]"),
        ("velocity_limit: [1, 2, 3]", "a limit is a positive number (the range [-v, v]) or a list [min, max]"),
        ("velocity_limit: .inf", "a limit must be finite (no .nan or .inf)"),
        ("velocity_limit: -1", "-1: a limit must be positive (or [min, max])"),
        ("velocity_limit: [2, 1]", "[2, 1]: the first must be less than the second"),
    ],
)
def test_a_bad_limit_is_one_located_message(bad, message):
    text = FIVEBAR.read_text(encoding="utf-8").replace("velocity_limit: 1,", f"{bad},", 1)
    with pytest.raises(manipcli.InputError) as err:
        manipcli.load_text(text, "m.yaml")
    (p,) = err.value.problems
    assert p.dotted == "limbs[0].joints[0].velocity_limit" and p.message == message and p.line == 25


def test_the_csv_of_analyze_has_the_polytope_columns_of_a_sweep():
    """``manip analyze --polytopes --format csv``: the sweep's polytope columns, last, with the
    numbers of a one-point sweep at the file's configuration; empty for a file without limits,
    and no such column without ``--polytopes``."""
    import csv
    import io

    from typer.testing import CliRunner

    from manipcli.cli import app

    bare = SPECS / "fivebar_a.yaml"
    out = CliRunner().invoke(app, ["analyze", str(FIVEBAR), str(bare), "--polytopes", "-f", "csv"])
    assert out.exit_code == 0, out.output
    rows = list(csv.DictReader(io.StringIO(out.stdout)))
    names = [f"{p}.{k}" for p in ("velocity_polytope", "force_polytope")
             for k in ("volume", "radius_translation", "radius_rotation", "unbounded")]
    assert list(rows[0])[-8:] == names
    sweep = CliRunner().invoke(app, ["sweep", str(FIVEBAR), "--vary", "j1=0.587204:0.587204:1", "--polytopes"])
    (point,) = list(csv.DictReader(io.StringIO(sweep.stdout)))
    for c in names:
        assert float(rows[0][c]) == pytest.approx(float(point[c]), rel=1e-9, abs=1e-12), c
    assert rows[0]["force_polytope.unbounded"] == "1" and [rows[1][c] for c in names] == [""] * 8
    plain = CliRunner().invoke(app, ["analyze", str(FIVEBAR), "-f", "csv"])
    assert "polytope" not in plain.stdout
