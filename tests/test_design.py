"""``manip design``: global indices of a grid of designs, against a computation written apart
from the package (scipy's quad of the two-link arm's closed form)."""

from __future__ import annotations

import csv
import io
import json
import math
from typing import Any

import numpy as np
import pytest
import yaml
from scipy.integrate import quad
from typer.testing import CliRunner

from manipcli.cli import app
from manipcli.design import MAX_DESIGNS, Param, ParamError, check_params, design_rows, designed
from manipcli.sweep import Vary

from conftest import SPECS

runner = CliRunner()
ARM = SPECS / "two_link_design.yaml"
TURN, HALF = 2 * math.pi, math.pi


def inverse_kappa(theta: float, l1: float, l2: float) -> float:
    """1/κ of the arm's 2x2 translational Jacobian: κ + 1/κ = ‖J‖²_F / |det J|."""
    s = math.sin(theta)
    if s == 0:
        return 0.0
    c = (l1**2 + 2 * l2**2 + 2 * l1 * l2 * math.cos(theta)) / (l1 * l2 * abs(s))
    return 2 / (c + math.sqrt(c * c - 4))  # the root of k + 1/k = c below 1


def gci_closed_form(l1: float, l2: float) -> float:
    """Gosselin and Angeles: ∫ (1/κ) dW / ∫ dW, dW = l1 l2 |sin θ2| dθ1 dθ2, one branch."""
    return 0.5 * quad(lambda t: inverse_kappa(t, l1, l2) * math.sin(t), 0, math.pi, epsabs=1e-13)[0]


def test_the_closed_form_is_the_issue_s_numbers():
    assert gci_closed_form(1, 1) == pytest.approx(0.361095, abs=1e-6)
    assert gci_closed_form(1, 1 / math.sqrt(2)) == pytest.approx(0.436043, abs=1e-6)
    assert gci_closed_form(1, 0.5) == pytest.approx(0.361095, abs=1e-6)
    # the maximum over l2 is at 1/sqrt(2)
    near = [gci_closed_form(1, 1 / math.sqrt(2) * f) for f in (0.95, 1.0, 1.05)]
    assert near[1] > near[0] and near[1] > near[2]


def _rows(n1: int, n2: int, lengths: list[float]):
    data = yaml.safe_load(ARM.read_text())
    params = [Param("A.j2.a", "A", "j2", "a", np.array(lengths))]
    vary = [Vary("j1", 0.0, TURN, n1), Vary("j2", 0.0, HALF, n2)]
    return design_rows(data, str(ARM), params, vary, tol=1e-9, task="translation")


def test_the_gci_and_the_workspace_converge_to_the_closed_form():
    """On one branch (θ2 from 0 to π, θ1 a full turn), with l1 = 1. The package's dW is
    |det ∂x/∂q| by central differences along the grid times the trapezoid weights, so its
    error is O(h²) in the interior and O(h) in the edge cells, where |sin θ2| -> 0: on the
    65 x 129 grid the GCI is within 1e-3 of the closed form and the workspace within 0.5 %
    of 4π l1 l2 (the turn of θ1 by central differences of 64 steps: sin(h)/h = 0.9984), and
    each error is smaller than on the 33 x 33 grid."""
    lengths = [1.0, 1 / math.sqrt(2), 0.5]
    want = [gci_closed_form(1, l2) for l2 in lengths]
    coarse = _rows(33, 33, lengths)
    fine = _rows(65, 129, lengths)
    for l2, w, c, f in zip(lengths, want, coarse, fine, strict=True):
        assert f.closed == f.points
        assert abs(f.gci - w) < 1e-3, (l2, f.gci, w)
        assert abs(f.gci - w) < abs(c.gci - w)
        area = 4 * math.pi * l2
        assert abs(f.workspace - area) < 5e-3 * area, (l2, f.workspace, area)
        assert abs(f.workspace - area) < abs(c.workspace - area)
    assert fine[1].gci > fine[0].gci and fine[1].gci > fine[2].gci  # 1/sqrt(2) the best


def test_the_command_writes_a_row_per_design_in_each_format(tmp_path):
    args = ["design", str(ARM), "--param", "A.j2.a=0.5:1:2", "--vary", "j1=0:6.283185307179586:9",
            "--vary", "j2=0:3.141592653589793:9", "--task", "translation"]
    out = runner.invoke(app, args)
    assert out.exit_code == 0, out.output
    rows = list(csv.DictReader(io.StringIO(out.stdout)))
    assert [r["A.j2.a"] for r in rows] == ["0.5", "1.0"]
    assert {"gci", "workspace", "good_fraction", "kinematic.mean_volume"} <= set(rows[0])
    lines = runner.invoke(app, [*args, "-f", "jsonl"]).stdout.splitlines()
    assert len(lines) == 2
    one = json.loads(lines[1])
    assert one["params"] == {"A.j2.a": 1.0} and one["gci"] == pytest.approx(float(rows[1]["gci"]), rel=1e-15)
    doc = json.loads(runner.invoke(app, [*args, "-f", "json"]).stdout)
    assert doc["format"] == "manipcli.design/1" and len(doc["designs"]) == 2 and doc["task"] == "translation"
    # the good-conditioned fraction is the share of the workspace above the threshold: none above 1
    top = list(csv.DictReader(io.StringIO(runner.invoke(app, [*args, "--threshold", "1"]).stdout)))
    assert all(float(r["good_fraction"]) == 0 for r in top)


@pytest.mark.parametrize(
    "param, words",
    [
        ("A.j2=0:1:2", "name LIMB.JOINT.KEY"),
        ("A.j2.b=0:1:2", "a joint's key is one of a, d, alpha, theta"),
        ("A.base.w=0:1:2", "a base's key is x, y or z"),
        ("A.j2.a=0:1", "not LIMB.JOINT.KEY=START:STOP:N"),
        ("A.j2.a=0:x:2", "START and STOP must be numbers"),
    ],
)
def test_bad_params_are_usage_errors(param, words):
    out = runner.invoke(app, ["design", str(ARM), "--param", param, "--vary", "j2=0:3:5"])
    assert out.exit_code == 2, out.output
    assert words in out.stderr and "Traceback" not in out.stderr


@pytest.mark.parametrize(
    "param, words",
    [
        ("B.j2.a=0.5:1:2", "no limb named 'B'"),
        ("A.j9.a=0.5:1:2", "has no joint 'j9'"),
        ("A.j2.theta=0:1:2", "theta is the joint variable of 'j2'"),
    ],
)
def test_params_that_do_not_fit_the_file_are_errors(param, words):
    out = runner.invoke(app, ["design", str(ARM), "--param", param, "--vary", "j1=0:1:3", "--vary", "j2=0.5:1:3"])
    assert out.exit_code == 1, out.output
    assert words in out.stderr and "Traceback" not in out.stderr


def test_the_work_is_bounded():
    many = Param("A.j2.a", "A", "j2", "a", np.linspace(0.5, 1, MAX_DESIGNS + 1))
    with pytest.raises(ParamError, match="designs"):
        check_params([many], 1)
    some = Param("A.j2.a", "A", "j2", "a", np.linspace(0.5, 1, 100))
    with pytest.raises(ParamError, match="configurations"):
        check_params([some], 30_000)
    out = runner.invoke(app, ["design", str(ARM), "--param", "A.j2.a=0.5:1:100", "--vary", "j1=0:1:200", "--vary", "j2=0:1:200"])
    assert out.exit_code == 2 and "at most" in out.stderr


def test_a_base_parameter_moves_the_base():
    data = yaml.safe_load(ARM.read_text())
    out = designed(data, [Param("A.base.x", "A", None, "x", np.array([2.0]))], [2.0])
    assert out["limbs"][0]["base"]["position"] == [2.0, 0.0, 0.0]
    assert "base" not in data["limbs"][0]  # the file's data unchanged


def test_a_local_dask_cluster_gives_the_same_bytes_as_one_process():
    distributed = pytest.importorskip("distributed", reason="the extra dask (distributed) is not installed")
    args = ["design", str(ARM), "--param", "A.j2.a=0.5:1:2", "--vary", "j1=0:6.283185307179586:9",
            "--vary", "j2=0:3.141592653589793:9", "--task", "translation"]
    here = runner.invoke(app, args)
    assert here.exit_code == 0, here.output
    with distributed.LocalCluster(n_workers=2, processes=False, threads_per_worker=1, dashboard_address=None) as cluster:
        there = runner.invoke(app, [*args, "--scheduler", cluster.scheduler_address])
    assert there.exit_code == 0, there.output
    assert there.stdout == here.stdout


def test_an_unreachable_scheduler_is_an_error_not_a_traceback():
    pytest.importorskip("distributed", reason="the extra dask (distributed) is not installed")
    out = runner.invoke(app, ["design", str(ARM), "--param", "A.j2.a=0.5:1:2", "--vary", "j1=0:1:3",
                              "--vary", "j2=0.5:1:3", "--scheduler", "tcp://127.0.0.1:9"])
    assert out.exit_code == 1 and "--scheduler" in out.stderr and "Traceback" not in out.stderr


def test_without_distributed_the_message_names_the_extra(monkeypatch):
    import sys

    from manipcli import ManipError
    from manipcli.design import dask_client

    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(ManipError, match=r"manipcli\[dask\]"):
        dask_client("tcp://127.0.0.1:8786")


# --- the five-bar, against its closed form --------------------------------------------------

FB_BASE, FB_L4, FB_Q1, FB_Q5 = np.array([2.0, 0.0]), 1.215022, 0.587204, 2.399493


def _e(a: float) -> np.ndarray:
    return np.array([math.cos(a), math.sin(a)])


# the file's assembly (math.md's lengths): the coupler j2-j3 and the reference point p on it
FB_J2 = 1.092033 * _e(FB_Q1)
FB_J3 = FB_BASE + 1.362410 * _e(FB_Q5) + FB_L4 * _e(FB_Q5 - 2.506863)
FB_P = np.array([1.556485, 0.697793])
FB_R2 = float(np.linalg.norm(FB_J3 - FB_J2))
FB_A0 = math.atan2(*(FB_J3 - FB_J2)[::-1])
_d0, _v0 = FB_BASE + 1.362410 * _e(FB_Q5) - FB_J2, FB_J3 - FB_J2
FB_SIDE = float(np.sign(_d0[0] * _v0[1] - _d0[1] * _v0[0]))  # the file's assembly mode


def five_bar_p(q1: float, q5: float, l1: float, l5: float) -> np.ndarray | None:
    """p of the design (proximal links l1, l5; the coupler and the distal link the file's) by
    two circles on the file's side of j2 -> j4; None where they do not meet."""
    j2, j4 = l1 * _e(q1), FB_BASE + l5 * _e(q5)
    d = j4 - j2
    dist = float(np.linalg.norm(d))
    if not abs(FB_R2 - FB_L4) < dist < FB_R2 + FB_L4:
        return None
    a = (FB_R2**2 - FB_L4**2 + dist**2) / (2 * dist)
    h = math.sqrt(FB_R2**2 - a**2)
    j3 = j2 + a * d / dist + FB_SIDE * h * np.array([-d[1], d[0]]) / dist
    turn = math.atan2(*(j3 - j2)[::-1]) - FB_A0
    c, s = math.cos(turn), math.sin(turn)
    return j2 + np.array([[c, -s], [s, c]]) @ (FB_P - FB_J2)


def five_bar_gci(l1: float, l5: float, g1: np.ndarray, g5: np.ndarray) -> tuple[float, float, int]:
    """The GCI and workspace of the rule of docs/design.md, written apart: 1/κ by the SVD of
    the closed form's Jacobian (central differences, h = 1e-7), dW by differences of p between
    grid neighbours times the trapezoid weights; and the number of points that close."""
    P = np.full((len(g1), len(g5), 2), np.nan)
    inv = np.full((len(g1), len(g5)), np.nan)
    h = 1e-7
    for i, q1 in enumerate(g1):
        for k, q5 in enumerate(g5):
            p = five_bar_p(q1, q5, l1, l5)
            if p is None:
                continue
            P[i, k] = p
            near = [five_bar_p(q1 + a, q5 + b, l1, l5) for a, b in ((h, 0), (-h, 0), (0, h), (0, -h))]
            if any(x is None for x in near):
                continue
            J = np.c_[(near[0] - near[1]) / (2 * h), (near[2] - near[3]) / (2 * h)]  # type: ignore[operator]
            s = np.linalg.svd(J, compute_uv=False)
            inv[i, k] = s[1] / s[0]

    def along(axis: int, v: np.ndarray) -> np.ndarray:
        out = np.full(P.shape, np.nan)
        for m in range(P.shape[axis]):
            lo, hi = max(m - 1, 0), min(m + 1, P.shape[axis] - 1)
            idx: list[Any] = [slice(None)] * 3
            idx[axis] = m
            out[tuple(idx)] = (np.take(P, hi, axis=axis) - np.take(P, lo, axis=axis)) / (v[hi] - v[lo])
        return out

    def trap(v: np.ndarray) -> np.ndarray:
        w = np.zeros(len(v))
        w[:-1] += np.diff(v) / 2
        w[1:] += np.diff(v) / 2
        return w

    a, b = along(0, g1), along(1, g5)
    dW = np.abs(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]) * trap(g1)[:, None] * trap(g5)[None, :]
    use = np.isfinite(dW) & np.isfinite(inv) & (dW > 0)
    return float(np.sum(inv[use] * dW[use]) / np.sum(dW[use])), float(np.sum(dW[use])), int(np.isfinite(P[..., 0]).sum())


def test_the_five_bar_gci_equals_a_computation_from_its_closed_form():
    """Two designs of the five-bar's proximal links (the package reassembles each at the file's
    actuated angles with the file's coupler): the points closed are those where the two circles
    meet, and the GCI and the workspace those of the same rule computed from the closed form."""
    data = yaml.safe_load((SPECS / "fivebar_a.yaml").read_text())
    n = 31
    g1, g5 = np.linspace(-0.5, 2.5, n), np.linspace(0.8, 3.8, n)
    params = [Param("A.j1.a", "A", "j1", "a", np.array([0.9, 1.3])), Param("B.j5.a", "B", "j5", "a", np.array([1.2, 1.6]))]
    rows = design_rows(data, "fivebar_a.yaml", params, [Vary("j1", -0.5, 2.5, n), Vary("j5", 0.8, 3.8, n)], tol=1e-9, task="translation")
    for row in (rows[0], rows[3]):  # (0.9, 1.2) and (1.3, 1.6)
        gci, area, closed = five_bar_gci(*row.values, g1, g5)
        assert row.closed == closed
        assert row.gci == pytest.approx(gci, rel=1e-8)
        assert row.workspace == pytest.approx(area, rel=1e-8)


def test_the_atlas_of_the_docs_is_what_the_tool_computes():
    """docs/fivebar_design.csv (written by make docs) against a fresh run of two of its designs,
    numerically (rtol 1e-9: the rows are the tool's own, up to round-off of this machine)."""
    path = SPECS.parent / "docs" / "fivebar_design.csv"
    stored = list(csv.DictReader(io.StringIO(path.read_text())))
    assert len(stored) == 81 and (SPECS.parent / "docs" / "fivebar_atlas.png").exists()
    data = yaml.safe_load((SPECS / "fivebar_a.yaml").read_text())
    for k in (40, 80):
        want = stored[k]
        params = [Param("A.j1.a", "A", "j1", "a", np.array([float(want["A.j1.a"])])),
                  Param("B.j5.a", "B", "j5", "a", np.array([float(want["B.j5.a"])]))]
        row = design_rows(data, "fivebar_a.yaml", params, [Vary("j1", -0.5, 2.5, 31), Vary("j5", 0.8, 3.8, 31)],
                          tol=1e-9, task="translation")[0]
        assert row.closed == int(want["closed"])
        for key, got in (("gci", row.gci), ("workspace", row.workspace), ("good_fraction", row.good_fraction)):
            assert got == pytest.approx(float(want[key]), rel=1e-9), key


# --- a task-space grid: equal weights ------------------------------------------------------------


def _meet(c1: np.ndarray, r1: float, c2: np.ndarray, r2: float, sign: float) -> np.ndarray | None:
    """The intersection x of two circles with _side(c1, c2, x) = ``sign`` (None: they do not meet)."""
    d = c2 - c1
    dist = float(np.linalg.norm(d))
    a = (r1**2 - r2**2 + dist**2) / (2 * dist)
    if not r1**2 - a**2 > 0:
        return None
    return c1 + a * d / dist + sign * math.sqrt(r1**2 - a**2) * np.array([-d[1], d[0]]) / dist


def _side(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    u, v = b - a, c - a
    return float(np.sign(u[0] * v[1] - u[1] * v[0]))


def _p_of(q1: float, q5: float, l1: float, l5: float, sign: float) -> np.ndarray:
    """p of the design at (q1, q5) with j3 on the side ``sign`` of the line j2 -> j4."""
    j2, j4 = l1 * _e(q1), FB_BASE + l5 * _e(q5)
    j3 = _meet(j2, FB_R2, j4, FB_L4, sign)
    assert j3 is not None
    turn = math.atan2(*(j3 - j2)[::-1]) - FB_A0
    return j2 + np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]]) @ (FB_P - FB_J2)


def five_bar_task_gci(l1: float, l5: float, gx: np.ndarray, gy: np.ndarray) -> tuple[float, float, int]:
    """The GCI and workspace over a grid of p, written apart from the package with equal
    weights: at each p the closed-form inverse kinematics on the design's working modes (j2 on
    the circles of radius l1 about A's base and |j2 - p| about p, the coupler's turn placing j3,
    j4 on the circles of radius l5 about B's base and l4 about j3, each on the side the design
    has at the file's actuated angles; a task-space sweep follows these, across the parallel
    singularities where the assembly mode changes); 1/κ by the SVD of ∂p/∂(q1, q5) (central
    differences of the forward closed form on that point's assembly mode); the workspace the
    count of such points times the cell."""
    A = np.zeros(2)
    r2, r3 = FB_J2 - FB_P, FB_J3 - FB_P
    p0 = five_bar_p(FB_Q1, FB_Q5, l1, l5)
    assert p0 is not None
    j2_0 = l1 * _e(FB_Q1)
    t0 = math.atan2(*(j2_0 - p0)[::-1]) - math.atan2(*r2[::-1])
    j3_0 = p0 + np.array([[math.cos(t0), -math.sin(t0)], [math.sin(t0), math.cos(t0)]]) @ r3
    side2, side4 = _side(A, p0, j2_0), _side(FB_BASE, j3_0, FB_BASE + l5 * _e(FB_Q5))
    inv, h = [], 1e-7
    for x in gx:
        for y in gy:
            p = np.array([x, y])
            j2 = _meet(A, l1, p, float(np.linalg.norm(r2)), side2)
            if j2 is None:
                continue
            turn = math.atan2(*(j2 - p)[::-1]) - math.atan2(*r2[::-1])
            j3 = p + np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]]) @ r3
            j4 = _meet(FB_BASE, l5, j3, FB_L4, side4)
            if j4 is None:
                continue
            q1, q5 = math.atan2(j2[1], j2[0]), math.atan2(*(j4 - FB_BASE)[::-1])
            sign = _side(j2, j4, j3)
            assert np.linalg.norm(_p_of(q1, q5, l1, l5, sign) - p) < 1e-9  # the closed forms agree
            near = [_p_of(q1 + a, q5 + b, l1, l5, sign) for a, b in ((h, 0), (-h, 0), (0, h), (0, -h))]
            J = np.c_[(near[0] - near[1]) / (2 * h), (near[2] - near[3]) / (2 * h)]
            s = np.linalg.svd(J, compute_uv=False)
            inv.append(s[1] / s[0])
    cell = (gx[1] - gx[0]) * (gy[1] - gy[0])
    return float(np.mean(inv)), len(inv) * cell, len(inv)


def test_a_task_space_design_grid_weights_the_points_equally():
    """Two designs of the five-bar over a grid of its point p (``--vary object.x --vary
    object.y``): the closed points are those of the closed-form inverse kinematics on the
    design's working and assembly modes, the GCI their mean 1/κ, the workspace their count
    times the grid's cell, as computed apart from the package."""
    data = yaml.safe_load((SPECS / "fivebar_a.yaml").read_text())
    gx, gy = np.linspace(0.9, 2.1, 25), np.linspace(0.3, 1.5, 25)
    params = [Param("A.j1.a", "A", "j1", "a", np.array([0.9, 1.092033])), Param("B.j5.a", "B", "j5", "a", np.array([1.2, 1.36241]))]
    rows = design_rows(data, "fivebar_a.yaml", params, [Vary("object.x", 0.9, 2.1, 25), Vary("object.y", 0.3, 1.5, 25)],
                       tol=1e-9, task="translation")
    for row in rows:
        gci, area, closed = five_bar_task_gci(*row.values, gx, gy)
        assert closed > 100
        assert row.closed == closed, row.values
        assert row.gci == pytest.approx(gci, rel=1e-6), row.values
        assert row.workspace == pytest.approx(area, rel=1e-12), row.values
        assert row.workspace == pytest.approx(closed * 0.05 * 0.05, rel=1e-12)
