"""``manip sweep --task T --polytopes``: each row's capacity polytopes projected onto the task
coordinates as ``manip analyze --task T --polytopes`` projects them (the velocity polytope's
shadow, the force polytope's slice), checked row by row against the analysis of the row's
configuration, and against a computation written apart from the package: a spatial 4R arm
whose translational and rotational Jacobians come from the test suite's own forward kinematics
(central differences), the shadow the hull of the box's corners mapped by them (scipy's
ConvexHull), the slice the intersection of the halfspaces of the torque limits (scipy's
HalfspaceIntersection)."""

from __future__ import annotations

import csv
import io
import itertools
import json
import math

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose
from scipy.spatial import ConvexHull, HalfspaceIntersection
from typer.testing import CliRunner

import manipcli
from manipcli.cli import app

from conftest import SPECS
from mechanisms import dh_standard
from sweep_rows import assert_row_equals, at_configuration

MEASURES = ("volume", "radius_translation", "radius_rotation", "unbounded")
POLYTOPES = ("velocity_polytope", "force_polytope")

# a spatial 4R arm holding its object rigidly at its tip (p there); standard DH rows
DH = [  # theta, d, a, alpha
    (0.3, 0.4, 0.1, math.pi / 2),
    (0.7, 0.0, 0.5, 0.0),
    (-0.9, 0.1, 0.4, math.pi / 2),
    (0.5, 0.2, 0.25, -math.pi / 3),
]
VEL = [[-1.0, 1.5], [-0.8, 0.6], 1.2, [-2.0, 1.0]]  # velocity_limit of each joint (rad/s)
TORQUE = [3.0, [-2.0, 4.0], 1.5, [-1.0, 0.5]]  # torque_limit (N m)


def _lo_hi(limits) -> tuple[np.ndarray, np.ndarray]:
    lo = np.array([-x if not isinstance(x, list) else x[0] for x in limits], dtype=float)
    hi = np.array([x if not isinstance(x, list) else x[1] for x in limits], dtype=float)
    return lo, hi


def _tip(q: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    for (_, d, a, alpha), t in zip(DH, q, strict=True):
        T = T @ dh_standard(float(t), d, a, alpha)
    return T


def arm() -> dict:
    q0 = np.array([row[0] for row in DH])
    joints = [
        {"name": f"j{i + 1}", "type": "revolute", "actuated": True, "theta": t, "d": d, "a": a, "alpha": al,
         "velocity_limit": v, "torque_limit": f}
        for i, ((t, d, a, al), v, f) in enumerate(zip(DH, VEL, TORQUE, strict=True))
    ]
    return {
        "name": "spatial-4r",
        "angle_unit": "rad",
        "object": {"position": [float(x) for x in _tip(q0)[:3, 3]]},
        "limbs": [{"name": "A", "joints": joints}],
        "contacts": [{"name": "tip", "limb": "A", "type": "complete"}],
    }


def _rotation_vector(R: np.ndarray) -> np.ndarray:
    angle = math.acos(max(-1.0, min(1.0, (np.trace(R) - 1) / 2)))
    if angle < 1e-12:
        return np.zeros(3)
    return angle / (2 * math.sin(angle)) * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])


def jacobians(q: np.ndarray, h: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """The tip's translational and rotational Jacobians by central differences of the forward
    kinematics above (the rotation: the rotation vector of R(q + δ) R(q)ᵀ)."""
    R0 = _tip(q)[:3, :3]
    J_t, J_w = np.zeros((3, 4)), np.zeros((3, 4))
    for i, e in enumerate(np.eye(4)):
        up, down = _tip(q + h * e), _tip(q - h * e)
        J_t[:, i] = (up[:3, 3] - down[:3, 3]) / (2 * h)
        J_w[:, i] = (_rotation_vector(up[:3, :3] @ R0.T) - _rotation_vector(down[:3, :3] @ R0.T)) / (2 * h)
    return J_t, J_w


def shadow_measures(J: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[float, float]:
    """Volume and inscribed radius (about 0) of {J q̇ : lo ≤ q̇ ≤ hi}: the hull of the box's
    corners mapped by J."""
    corners = np.array(list(itertools.product(*zip(lo, hi, strict=True))))
    hull = ConvexHull(corners @ J.T)
    return hull.volume, float(np.min(-hull.equations[:, -1]))  # unit normals, n·x + c ≤ 0 inside


def slice_measures(J: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[float, float]:
    """Volume and inscribed radius (about 0) of {f : lo ≤ Jᵀ f ≤ hi}: the torques of a wrench
    with the other components zero (for the tip's force, no moment; for its moment, no force)."""
    halfspaces = np.r_[np.c_[J.T, -hi], np.c_[-J.T, lo]]  # A f + b ≤ 0
    vertices = HalfspaceIntersection(halfspaces, np.zeros(3)).intersections
    radius = min(float(min(hi[i], -lo[i]) / np.linalg.norm(J[:, i])) for i in range(J.shape[1]))
    return ConvexHull(vertices).volume, radius


def _rows(path, vary: list[str], fmt: str, *extra: str) -> list[dict]:
    out = CliRunner().invoke(app, ["sweep", str(path), *(a for v in vary for a in ("--vary", v)), "-f", fmt, *extra])
    assert out.exit_code == 0, out.output
    if fmt == "csv":
        return list(csv.DictReader(io.StringIO(out.stdout)))
    return [json.loads(line) for line in out.stdout.splitlines()]


def _cell(text: str) -> float:
    return float(text) if text else math.nan


@pytest.mark.parametrize("task", ["translation", "rotation"])
def test_a_spatial_arm_s_projected_polytopes_equal_hulls_of_its_jacobian(task, tmp_path):
    """Each row's projected polytopes: the velocity polytope's shadow is the zonotope J_x [lo, hi]
    (J_x the tip's translational or rotational Jacobian), its volume and inscribed radius those of
    the hull of the 16 mapped corners; the force polytope's slice is {f : lo ≤ J_xᵀ f ≤ hi}, its
    volume that of the halfspaces' intersection and its radius min_i min(hi_i, -lo_i) / ‖J_x,i‖
    (to 1e-6: the Jacobians are central differences). The radius of the coordinates the task
    drops is empty; nothing is unbounded. (The grid keeps j2 + j3 away from 0, where j4's axis
    falls in the plane of j1's and j2's and the rotation shadow is flat.)"""
    path = tmp_path / "arm.yaml"
    path.write_text(yaml.safe_dump(arm()))
    rows = _rows(path, ["j2=0.4:1.0:3", "j3=-2.0:-1.4:3"], "csv", "--polytopes", "--task", task)
    assert [r["status"] for r in rows] == ["ok"] * 9
    v_lo, v_hi = _lo_hi(VEL)
    f_lo, f_hi = _lo_hi(TORQUE)
    kept, dropped = ("radius_translation", "radius_rotation") if task == "translation" else ("radius_rotation", "radius_translation")
    volumes = set()
    for row in rows:
        q = np.array([float(row[f"j{i}"]) for i in range(1, 5)])
        J_t, J_w = jacobians(q)
        J = J_t if task == "translation" else J_w
        for name, want in (("velocity_polytope", shadow_measures(J, v_lo, v_hi)), ("force_polytope", slice_measures(J, f_lo, f_hi))):
            got = (_cell(row[f"{name}.volume"]), _cell(row[f"{name}.{kept}"]))
            assert_allclose(got, want, rtol=1e-6, err_msg=f"{name} at point {row['point']}")
            assert row[f"{name}.{dropped}"] == "" and row[f"{name}.unbounded"] == "0"
            volumes.add(round(got[0], 6))
    assert len(volumes) > 9  # the rows differ from one another (and the two polytopes)


@pytest.mark.parametrize(
    "spec, vary, task",
    [
        ("fivebar_a_limits.yaml", ["j1=0.0:1.5:5", "j5=1.5:3.0:5"], "translation"),
        ("fivebar_a_limits.yaml", ["j1=0.0:1.5:5", "j5=1.5:3.0:5"], "rotation"),
        (None, ["j2=0.4:1.0:3", "j3=-1.2:-0.4:3"], "translation"),
        (None, ["j1=0:1:2", "j4=-0.5:0.5:3"], "rotation"),
    ],
)
def test_rows_equal_analyze_with_the_task_at_each_configuration(spec, vary, task, tmp_path):
    """Each closed row (CSV and JSON lines) against ``manipcli.analyze(..., task=T,
    polytopes=True)`` of its configuration (``manip analyze --task T --polytopes``): the indices
    (tests/sweep_rows.assert_row_equals, 1e-10 of the largest eigenvalue: a projected force index
    of the five-bar reaches 4e6 here) and each polytope's volume, radii and unbounded count
    (1e-9); the row that does not close has empty polytope cells."""
    if spec is None:
        path = tmp_path / "arm.yaml"
        path.write_text(yaml.safe_dump(arm()))
    else:
        path = SPECS / spec
    mech = yaml.safe_load(path.read_text())
    names = manipcli.load(path).kinematics.structure.joint_names
    rows = _rows(path, vary, "csv", "--polytopes", "--task", task)
    objs = _rows(path, vary, "jsonl", "--polytopes", "--task", task)
    closed = 0
    k = 2 if mech.get("planar") else 3
    for row, obj in zip(rows, objs, strict=True):
        if row["status"] != "ok":
            assert all(row[f"{name}.{m}"] == "" for name in POLYTOPES for m in MEASURES)
            continue
        closed += 1
        q = np.array([float(row[n]) for n in names])
        p = np.array([float(row[f"object.{a}"]) for a in "xyz"[:k]])
        ref = manipcli.analyze(at_configuration(mech, names, q, p), task=task, polytopes=True)
        assert_row_equals(row, ref, 1e-10)
        for name in POLYTOPES:
            poly = ref.polytopes[name]
            radius = poly.inscribed_radius["all"]
            want = [poly.volume, radius if task == "translation" else math.nan,
                    radius if task == "rotation" else math.nan, len(poly.unbounded)]
            got = [_cell(row[f"{name}.{m}"]) for m in MEASURES]
            assert_allclose(got, want, rtol=1e-9, atol=1e-12, err_msg=f"{name} at point {row['point']}")
            in_json = [math.nan if obj[name][m] is None else float(obj[name][m]) for m in MEASURES]
            assert_allclose(in_json, got, rtol=0, atol=0)
    assert closed >= 0.8 * len(rows)


def test_all_is_the_sweep_as_it_was():
    """``--task all --polytopes`` writes the rows of ``--polytopes`` byte for byte."""
    args = ["sweep", str(SPECS / "fivebar_a_limits.yaml"), "--vary", "j1=0.0:1.5:5", "--vary", "j5=1.5:3.0:3", "--polytopes"]
    plain = CliRunner().invoke(app, args)
    every = CliRunner().invoke(app, [*args, "--task", "all"])
    assert plain.exit_code == every.exit_code == 0
    assert plain.stdout == every.stdout


def test_the_projected_columns_are_measured_in_the_workers_with_jobs():
    """The rows with ``--jobs 2`` (chunks of a few points in worker processes) are those of one
    process."""
    from manipcli.sweep import Sweep, Vary, start_workers

    L = manipcli.load(SPECS / "fivebar_a_limits.yaml")
    vary = [Vary.parse(v) for v in ("j1=0.0:1.5:5", "j5=1.5:3.0:5")]
    one = list(Sweep(L, vary, chunk=4, polytopes=True, task="translation").lines("csv"))
    pool = start_workers(2)
    try:
        two = list(Sweep(L, vary, chunk=4, polytopes=True, task="translation").lines("csv", executor=pool))
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    assert two == one and len(one) == 25
