"""``manip sweep --points``: listed configurations closed in order and analysed as grid points."""

from __future__ import annotations

import csv
import io
import json
import math

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

import manipcli
from manipcli.cli import app
from manipcli.sweep import Sweep, Vary
from manipcli.sweep.points import MAX_POINT_ROWS, read_points

from conftest import SPECS
from sweep_rows import assert_csv_rows_equal_analyze

runner = CliRunner()
FIVEBAR = str(SPECS / "fivebar_a.yaml")

# a planar two-link arm (l1 = 1, l2 = 0.7) whose tip pins the object's reference point
L1, L2, Q1, Q2 = 1.0, 0.7, 0.3, 1.2
ARM = {
    "name": "two-link",
    "planar": True,
    "object": {"position": [L1 * math.cos(Q1) + L2 * math.cos(Q1 + Q2), L1 * math.sin(Q1) + L2 * math.sin(Q1 + Q2)]},
    "limbs": [{"name": "A", "joints": [
        {"name": "j1", "type": "revolute", "actuated": True, "theta": Q1, "a": L1},
        {"name": "j2", "type": "revolute", "actuated": True, "theta": Q2, "a": L2},
    ]}],
    "contacts": [{"name": "tip", "limb": "A", "type": "revolute"}],
}


def _rows(text: str) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(text)))


def _same_row(a: dict[str, str], b: dict[str, str]) -> None:
    """Two CSV rows of the same configuration: the same statuses and integer cells, the numbers
    equal to 1e-9 of their size (two closures from different starts agree to round-off)."""
    assert a.keys() == b.keys()
    for key in a:
        if key in ("point", "residual", "margin"):
            continue
        if key.endswith("eigenvalues"):
            x = np.array([float(v) for v in a[key].split(";") if v])
            y = np.array([float(v) for v in b[key].split(";") if v])
            assert x.shape == y.shape, key
            if x.size:
                assert np.max(np.abs(x - y)) <= 1e-9 * max(1.0, np.max(np.abs(y))), key
            continue
        try:
            x, y = float(a[key]), float(b[key])
        except ValueError:
            assert a[key] == b[key], key
            continue
        if not (math.isfinite(x) and math.isfinite(y)):
            assert a[key] == b[key], key
            continue
        assert abs(x - y) <= 1e-9 * max(1.0, abs(y)), (key, a[key], b[key])


def test_points_rows_equal_the_grid_rows_at_the_same_configurations(tmp_path):
    """A grid written out as a points file (its rows in grid order) gives the grid's rows."""
    grid = runner.invoke(app, ["sweep", FIVEBAR, "--vary", "j1=0.3:0.7:5", "--vary", "j5=2.1:2.4:4"])
    assert grid.exit_code == 0, grid.output
    rows = _rows(grid.stdout)
    listed = tmp_path / "points.csv"
    listed.write_text("j5, j1\n" + "".join(f"{r['j5']},{r['j1']}\n" for r in rows))
    out = runner.invoke(app, ["sweep", FIVEBAR, "--points", str(listed)])
    assert out.exit_code == 0, out.output
    again = _rows(out.stdout)
    assert len(again) == len(rows) == 20
    assert all(r["status"] == "ok" for r in rows)
    for a, b in zip(again, rows, strict=True):
        _same_row(a, b)


def test_points_in_reverse_order_and_as_json_lines_close_the_same_configurations(tmp_path):
    grid = _rows(runner.invoke(app, ["sweep", FIVEBAR, "--vary", "j1=0.3:0.7:5", "--vary", "j5=2.1:2.4:4"]).stdout)
    listed = "".join(json.dumps({"j1": float(r["j1"]), "j5": float(r["j5"])}) + "\n" for r in reversed(grid))
    out = runner.invoke(app, ["sweep", FIVEBAR, "--points", "-"], input=listed)  # standard input
    assert out.exit_code == 0, out.output
    for a, b in zip(_rows(out.stdout), reversed(grid), strict=True):
        _same_row(a, b)


def test_points_rows_equal_analyze_of_each_configuration():
    """The rows of listed configurations against ``manipcli.analyze`` of each, to 1e-12."""
    loaded = manipcli.load(SPECS / "fivebar_a.yaml")
    data = b"j1,j5\n0.5,2.3\n0.55,2.2\n0.6,2.35\n0.45,2.25\n"
    sw = Sweep(loaded, [], points=read_points(data, "p.csv", loaded.kinematics.structure.joint_names))
    assert_csv_rows_equal_analyze(yaml.safe_load((SPECS / "fivebar_a.yaml").read_text()), sw)


def test_a_trajectory_through_a_singularity_shows_isotropy_falling_to_zero(tmp_path):
    """The arm stretched out (j2 = 0) is singular: the isotropy of its kinematic index,
    sigma_min / sigma_max of the tip's 2x2 Jacobian, falls to 0 there, as the closed form says."""
    spec = tmp_path / "arm.yaml"
    spec.write_text(yaml.safe_dump(ARM))
    q2 = np.linspace(0.6, -0.6, 13)  # through 0 at the 7th row
    text = "j1,j2\n" + "".join(f"0.3,{float(x)!r}\n" for x in q2)
    out = runner.invoke(app, ["sweep", str(spec), "--points", "-"], input=text)
    assert out.exit_code == 0, out.output
    rows = _rows(out.stdout)
    assert [r["status"] for r in rows] == ["ok"] * 13
    iso = np.array([float(r["kinematic.isotropy"]) for r in rows])
    for x, got in zip(q2, iso, strict=True):
        J = np.array([[-L1 * math.sin(Q1) - L2 * math.sin(Q1 + x), -L2 * math.sin(Q1 + x)],
                      [L1 * math.cos(Q1) + L2 * math.cos(Q1 + x), L2 * math.cos(Q1 + x)]])
        s = np.linalg.svd(J, compute_uv=False)
        assert got == pytest.approx(s[-1] / s[0], abs=1e-9)
    assert iso[6] == pytest.approx(0.0, abs=1e-9)
    assert np.all(np.diff(iso[:7]) < 0) and np.all(np.diff(iso[6:]) > 0)


def test_object_points_rows_equal_the_task_space_grid_rows(tmp_path):
    """A task-space grid (``--vary object.x --vary object.y``) written out as a points file of
    the object's coordinates gives the grid's rows: every joint solved, the coupler's turn
    solved as the grid solves it; the point in the workspace's hole is unreachable in both."""
    grid = runner.invoke(app, ["sweep", FIVEBAR, "--vary", "object.x=1.40:1.56:5", "--vary", "object.y=0.56:0.80:7"])
    assert grid.exit_code == 0, grid.output
    rows = _rows(grid.stdout)
    assert len(rows) == 35 and sum(r["status"] == "ok" for r in rows) == 34  # one in the hole of the workspace
    listed = "object.y,object.x\n" + "".join(f"{r['object.y']},{r['object.x']}\n" for r in rows)
    out = runner.invoke(app, ["sweep", FIVEBAR, "--points", "-"], input=listed)
    assert out.exit_code == 0, out.output
    again = _rows(out.stdout)
    assert len(again) == 35
    for a, b in zip(again, rows, strict=True):
        _same_row(a, b)
    head = runner.invoke(app, ["sweep", FIVEBAR, "--points", "-", "--format", "json"], input=listed)
    assert json.loads(head.stdout)["object_solved"] == ["object.rz"]


def test_an_object_trajectory_to_the_stretched_out_singularity_and_back(tmp_path):
    """The arm's tip (the object's point) driven out along a ray to the workspace's edge
    (r = l1 + l2, the arm stretched out) and back: the joints solved equal the closed-form
    inverse kinematics (cos q2 = (r^2 - l1^2 - l2^2) / (2 l1 l2), the file's elbow), and the
    isotropy of the tip's Jacobian falls to 0 at the edge and rises again."""
    spec = tmp_path / "arm.yaml"
    spec.write_text(yaml.safe_dump(ARM))
    x0, y0 = ARM["object"]["position"]
    phi = math.atan2(y0, x0)
    r = np.concatenate([np.linspace(1.2, L1 + L2, 11), np.linspace(1.65, 1.2, 10)])
    text = "object.x,object.y\n" + "".join(f"{float(x * math.cos(phi))!r},{float(x * math.sin(phi))!r}\n" for x in r)
    out = runner.invoke(app, ["sweep", str(spec), "--points", "-"], input=text)
    assert out.exit_code == 0, out.output
    rows = _rows(out.stdout)
    assert [row["status"] for row in rows] == ["ok"] * len(r)
    iso = np.array([float(row["kinematic.isotropy"]) for row in rows])
    for x, row, got in zip(r, rows, iso, strict=True):
        q2 = math.acos(min(1.0, (x * x - L1 * L1 - L2 * L2) / (2 * L1 * L2)))
        q1 = phi - math.atan2(L2 * math.sin(q2), L1 + L2 * math.cos(q2))
        if x == L1 + L2:  # the edge: Gauss-Newton meets the tolerance with q2 ~ its square root
            assert abs(float(row["j2"])) < 1e-5 and got < 1e-6
            continue
        assert float(row["j2"]) == pytest.approx(q2, abs=1e-9)
        assert float(row["j1"]) == pytest.approx(q1, abs=1e-9)
        J = np.array([[-L1 * math.sin(q1) - L2 * math.sin(q1 + q2), -L2 * math.sin(q1 + q2)],
                      [L1 * math.cos(q1) + L2 * math.cos(q1 + q2), L2 * math.cos(q1 + q2)]])
        s = np.linalg.svd(J, compute_uv=False)
        assert got == pytest.approx(s[-1] / s[0], abs=1e-9)
    assert np.all(np.diff(iso[:11]) < 0) and np.all(np.diff(iso[10:]) > 0)


@pytest.mark.parametrize(
    "text, where",
    [
        ("j1,j5\n0.5,2.3\n0.5,abc\n", "p.csv:3:5: j5: 'abc' is not a number"),
        ("j1,j5\n0.5,2.3\n0.5\n", "p.csv:3:1: 1 cells, but the header names 2 joints"),
        ("j1,jx\n0.5,2.3\n", "p.csv:1:4: jx: no such joint"),
        ("j1,j1\n0.5,2.3\n", "p.csv:1:4: j1: named twice"),
        ("j1,j5\n0.5,inf\n", "p.csv:2:5: j5: must be finite"),
        ("j1,j5\n", "p.csv:1:1: a header but no rows"),
        ("", "p.csv:1:1: no rows"),
        ('{"j1": 0.5, "j5": 2.3}\n{"j1": 0.5, "j5": "x"}\n', "p.csv:2:13: j5: must be a number, not str"),
        ('{"j1": 0.5, "j5": 2.3}\n{"j1": 0.5}\n', "p.csv:2:1: j5: missing"),
        ('{"j1": 0.5, "j5": 2.3}\n[1, 2]\n', "p.csv:2:1: a line must be an object"),
        ('{"j1": 0.5, "j5": 2.3\n', "p.csv:1:"),
        ("object.q,j1\n1,2\n", "p.csv:1:1: object.q: no such component of the object's pose"),
        ("j1,object.z\n1,2\n", "p.csv:1:4: object.z: no such component of the object's pose (components: object.x, object.y, object.rz)"),
    ],
)
def test_bad_points_files_are_located_and_nothing_is_written(tmp_path, text, where):
    path = tmp_path / "p.csv"
    path.write_bytes(text.encode())
    target = tmp_path / "out.csv"
    out = runner.invoke(app, ["sweep", FIVEBAR, "--points", str(path), "-o", str(target)])
    assert out.exit_code == 1
    assert out.stderr.startswith(str(path) + where.removeprefix("p.csv")), out.stderr
    assert "Traceback" not in out.stderr
    assert not target.exists()


def test_the_points_file_is_bounded():
    rows = "j1,j5\n" + "0.5,2.3\n" * (MAX_POINT_ROWS + 1)
    with pytest.raises(manipcli.ManipError, match="at most"):
        read_points(rows.encode(), "p.csv", ["j1", "j5"])
    with pytest.raises(manipcli.ManipError, match="bytes"):
        read_points(b"j1\n" + b"0" * (17 * 2**20), "p.csv", ["j1"])


def test_points_and_vary_together_or_neither_are_usage_errors(tmp_path):
    both = runner.invoke(app, ["sweep", FIVEBAR, "--vary", "j1=0:1:2", "--points", "-"], input="j1\n0.5\n")
    assert both.exit_code == 2 and "not both" in both.stderr
    neither = runner.invoke(app, ["sweep", FIVEBAR])
    assert neither.exit_code == 2 and "--points" in neither.stderr


def test_the_json_head_names_the_points_file(tmp_path):
    out = runner.invoke(app, ["sweep", FIVEBAR, "--points", "-", "--format", "json"], input="j1,j5\n0.5,2.3\n")
    doc = json.loads(out.stdout)
    assert doc["listed"] == {"file": "<stdin>", "joints": ["j1", "j5"], "rows": 1}
    assert "vary" not in doc and len(doc["points"]) == 1


def test_a_grid_sweep_is_unchanged_by_the_points_code():
    sw = Sweep(manipcli.load(SPECS / "fivebar_a.yaml"), [Vary("j1", 0.3, 0.9, 3)])
    assert sw.listed is None
