"""``--task translation|rotation``: the indices projected onto some task coordinates, against
Jacobians computed apart from the package (closed forms, finite differences of an independent
forward kinematics)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

import manipcli
from manipcli.cli import app

from conftest import SPECS
from mechanisms import chain

L1, L2, Q1, Q2 = 1.0, 0.7, 0.3, 1.2


def two_link(contact: str = "complete") -> dict:
    tip = [L1 * math.cos(Q1) + L2 * math.cos(Q1 + Q2), L1 * math.sin(Q1) + L2 * math.sin(Q1 + Q2)]
    return {
        "name": "two-link", "planar": True, "object": {"position": tip},
        "limbs": [{"name": "A", "joints": [
            {"name": "j1", "type": "revolute", "actuated": True, "theta": Q1, "a": L1},
            {"name": "j2", "type": "revolute", "actuated": True, "theta": Q2, "a": L2},
        ]}],
        "contacts": [{"name": "tip", "limb": "A", "type": contact}],
    }


def test_a_planar_arm_translation_and_rotation_are_its_jacobian_rows():
    """vx, vy: eig(J_t J_tᵀ) of the closed-form 2x2 Jacobian; wz: J_r J_rᵀ = 2; the force
    indices the reciprocals (the wrenches with zero moment, or zero force)."""
    J_t = np.array([[-L1 * math.sin(Q1) - L2 * math.sin(Q1 + Q2), -L2 * math.sin(Q1 + Q2)],
                    [L1 * math.cos(Q1) + L2 * math.cos(Q1 + Q2), L2 * math.cos(Q1 + Q2)]])
    lam = np.sort(np.linalg.eigvalsh(J_t @ J_t.T))[::-1]
    r = manipcli.analyze(two_link(), task="translation")
    for name in ("kinematic", "kinematic_active", "kinematic_passive"):
        np.testing.assert_allclose(r[name].eigenvalues, lam, rtol=1e-12)
    for name in ("active_force", "passive_force", "force_worst_optimized"):
        np.testing.assert_allclose(np.sort(r[name].eigenvalues), np.sort(1 / lam), rtol=1e-12)
        assert r[name].infinite == 0
    rot = manipcli.analyze(two_link(), task="rotation")
    np.testing.assert_allclose(rot["kinematic"].eigenvalues, [2.0], rtol=1e-12)
    np.testing.assert_allclose(rot["active_force"].eigenvalues, [0.5], rtol=1e-12)
    # the mobility and statics are the mechanism's, projected or not
    plain = manipcli.analyze(two_link())
    assert r.mobility == plain.mobility and r.statics == plain.statics


def test_all_changes_nothing():
    for spec in ("fivebar_a.yaml", "puma560_standard_rad.yaml", "stewart.yaml"):
        a = manipcli.analyze(SPECS / spec, task="all").to_dict()
        assert a == manipcli.analyze(SPECS / spec).to_dict() and "task" not in a


def _numeric_jacobian(f, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    cols = [(f(q + h * e) - f(q - h * e)) / (2 * h) for e in np.eye(len(q))]
    return np.stack(cols, axis=1)


def _rotation_vector(R: np.ndarray) -> np.ndarray:
    angle = math.acos(max(-1.0, min(1.0, (np.trace(R) - 1) / 2)))
    if angle < 1e-12:
        return np.zeros(3)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return angle / (2 * math.sin(angle)) * w


@pytest.mark.parametrize("spec", ["puma560_standard_rad.yaml", "puma560_modified_deg.yaml"])
def test_a_serial_arm_translation_equals_the_translational_rows_of_an_independent_jacobian(spec):
    """√det(J_t J_tᵀ) (the Robotics Toolbox's manipulability(axes="trans")) and 1/cond(J_t),
    J_t the velocity of the reference point by central differences of the test suite's own
    forward kinematics (tests/mechanisms.py); the rotational rows likewise."""
    mech = yaml.safe_load((SPECS / spec).read_text())
    limb = mech["limbs"][0]
    names = [j["name"] for j in limb["joints"] if j["type"] != "fixed"]
    scale = math.pi / 180 if mech.get("angle_unit") == "deg" else 1.0
    q0 = np.array([next(j for j in limb["joints"] if j["name"] == n).get("theta", 0.0) * scale for n in names])
    T0 = chain(mech, limb)[0][-1]
    p_local = np.linalg.solve(T0, np.r_[np.asarray(mech["object"]["position"], dtype=float), 1.0])

    def at(q: np.ndarray) -> np.ndarray:
        m = yaml.safe_load((SPECS / spec).read_text())
        for j in m["limbs"][0]["joints"]:
            if j["name"] in names:
                j["theta"] = float(q[names.index(j["name"])] / scale)
        return chain(m, m["limbs"][0])[0][-1]

    J_t = _numeric_jacobian(lambda q: (at(q) @ p_local)[:3], q0)
    J_r = _numeric_jacobian(lambda q: _rotation_vector(at(q)[:3, :3] @ T0[:3, :3].T), q0)
    for task, Jx in (("translation", J_t), ("rotation", J_r)):
        r = manipcli.analyze(SPECS / spec, task=task)
        lam = np.asarray(r["kinematic"].eigenvalues)
        assert len(lam) == 3
        s = np.linalg.svd(Jx, compute_uv=False)
        assert math.sqrt(np.prod(lam)) == pytest.approx(math.sqrt(np.linalg.det(Jx @ Jx.T)), rel=1e-7)
        assert math.sqrt(lam[-1] / lam[0]) == pytest.approx(s[-1] / s[0], rel=1e-7)


def test_the_five_bar_translation_and_rotation_against_its_closed_form():
    """The planar closed chain: the velocity of p and the turn of the coupler by central
    differences of the five-bar's closed-form inverse kinematics (two circles, the file's
    branch), against the projected kinematic index."""
    from test_sweep import J2_0, J3_0, P_0, five_bar_ik

    a0 = math.atan2(*(J3_0 - J2_0)[::-1])

    def pose(q: np.ndarray) -> np.ndarray:
        j2, j3, _ = five_bar_ik(q[0], q[1])
        a = math.atan2(*(j3 - j2)[::-1])
        c, s = math.cos(a - a0), math.sin(a - a0)
        p = j2 + np.array([[c, -s], [s, c]]) @ (P_0 - J2_0)
        return np.r_[p, a]

    J = _numeric_jacobian(pose, np.array([0.587204, 2.399493]))
    for task, rows in (("translation", [0, 1]), ("rotation", [2])):
        r = manipcli.analyze(SPECS / "fivebar_a.yaml", task=task)
        Jx = J[rows]
        want = np.sort(np.linalg.eigvals(Jx @ Jx.T).real)[::-1]
        np.testing.assert_allclose(r["kinematic"].eigenvalues, want, rtol=1e-6)
        np.testing.assert_allclose(np.sort(r["active_force"].eigenvalues), np.sort(1 / want), rtol=1e-6)


def test_the_command_line_option():
    runner = CliRunner()
    out = runner.invoke(app, ["analyze", str(SPECS / "fivebar_a.yaml"), "--task", "translation", "--format", "json"])
    assert out.exit_code == 0, out.output
    assert '"task": "translation"' in out.stdout
    bad = runner.invoke(app, ["analyze", str(SPECS / "fivebar_a.yaml"), "--task", "trans"])
    assert bad.exit_code == 2
    both = runner.invoke(app, ["analyze", str(SPECS / "fivebar_a.yaml"), "--task", "rotation", "--polytopes"])
    assert both.exit_code == 0, both.output  # projected polytopes (tests/test_polytope_task.py)


@pytest.mark.parametrize("task", ["translation", "rotation"])
def test_sweep_rows_with_a_task_equal_analyze_with_it(task):
    """Each row of ``manip sweep --task`` against ``manipcli.analyze(..., task=)`` of the row's
    configuration, to 1e-10 of the largest eigenvalue (a projected force index of the five-bar
    reaches 4e6 here, whose pencil is solved to some 1e-12 relative by either path: the
    unprojected rows are held to 1e-12); the dimensions the mechanism's."""
    import csv
    import io

    from manipcli.analysis import INDEX_NAMES
    from manipcli.sweep import Sweep, Vary, sweep_text

    from sweep_rows import at_configuration

    path = SPECS / "fivebar_a.yaml"
    mech = yaml.safe_load(path.read_text())
    sw = Sweep(manipcli.load(path), [Vary("j1", 0.4, 0.8, 5), Vary("j5", 2.2, 2.5, 4)], task=task)
    rows = list(csv.DictReader(io.StringIO("".join(sweep_text("csv", sw, sw.lines("csv"))))))
    names = sw.structure.joint_names
    assert sum(r["status"] == "ok" for r in rows) == 20
    for row in rows:
        q = np.array([float(row[n]) for n in names])
        p = np.array([float(row["object.x"]), float(row["object.y"])])
        ref = manipcli.analyze(at_configuration(mech, names, q, p), task=task)
        for key, value in ref.mobility.items():
            assert int(row[f"mobility.{key}"]) == value
        for name in INDEX_NAMES:
            lam = np.array([float(x) for x in row[f"{name}.eigenvalues"].split(";") if x])
            want = ref[name].eigenvalues
            assert lam.shape == want.shape
            if want.size:
                assert np.max(np.abs(lam - want)) <= 1e-10 * np.max(np.abs(want)), name
    plain = Sweep(manipcli.load(path), [Vary("j1", 0.4, 0.8, 5)])
    assert "".join(sweep_text("csv", plain, plain.lines("csv"))) == "".join(
        sweep_text("csv", Sweep(manipcli.load(path), [Vary("j1", 0.4, 0.8, 5)], task="all"), plain.lines("csv"))
    )


def test_sweep_task_option_on_the_command_line():
    runner = CliRunner()
    out = runner.invoke(app, ["sweep", str(SPECS / "fivebar_a.yaml"), "--vary", "j1=0.5:0.6:2", "--task", "translation", "-f", "json"])
    assert out.exit_code == 0, out.output
    assert '"task":"translation"' in out.stdout
    both = runner.invoke(app, ["sweep", str(SPECS / "fivebar_a_limits.yaml"), "--vary", "j1=0.5:0.6:2", "--task", "rotation", "--polytopes"])
    assert both.exit_code == 0, both.output  # the polytope columns projected (tests/test_sweep_task_polytopes.py)
    assert "velocity_polytope.volume" in both.stdout.splitlines()[0]
