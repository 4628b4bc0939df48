"""Sweeps: closure against the five-bar's inverse kinematics, each point against ``analyze`` of its configuration."""

from __future__ import annotations

import csv
import io
import json

import numpy as np
import pytest
from numpy.testing import assert_allclose
from typer.testing import CliRunner

import manipcli
from manipcli.analysis import INDEX_NAMES
from manipcli.assembly import constraint
from manipcli.cli import app
from manipcli.closure import Closure
from manipcli.errors import AnalysisError
from manipcli.sweep import Sweep, Vary

from conftest import SPECS
from sweep_rows import assert_csv_rows_equal_analyze, at_configuration

FIVEBAR = SPECS / "fivebar_a.yaml"
# The five-bar's geometry (math.md): ground pivots, link lengths, the object j2-j3 and p.
J1, J5 = np.array([0.0, 0.0]), np.array([2.0, 0.0])
L1, L5, L4 = 1.092033, 1.362410, 1.215022
# The file's configuration by hand (planar standard DH: absolute angles add up along a limb).
J2_0 = J1 + L1 * np.array([np.cos(0.587204), np.sin(0.587204)])
J3_0 = J5 + L5 * np.array([np.cos(2.399493), np.sin(2.399493)]) + L4 * np.array(
    [np.cos(2.399493 - 2.506863), np.sin(2.399493 - 2.506863)]
)
P_0 = np.array([1.556485, 0.697793])


def five_bar_ik(q1: float, q5: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closed form: j2, j4 from the actuated angles; j3 on the two circles, on the file's branch."""
    j2 = J1 + L1 * np.array([np.cos(q1), np.sin(q1)])
    j4 = J5 + L5 * np.array([np.cos(q5), np.sin(q5)])
    r2 = np.linalg.norm(J3_0 - J2_0)  # the object's length
    dvec = j4 - j2
    dist = np.linalg.norm(dvec)
    a = (r2**2 - L4**2 + dist**2) / (2 * dist)
    h = np.sqrt(r2**2 - a**2)
    mid = j2 + a * dvec / dist
    perp = np.array([-dvec[1], dvec[0]]) / dist
    # the file's branch: j3 on the same side of j2->j4 as in the file
    d0 = (J5 + L5 * np.array([np.cos(2.399493), np.sin(2.399493)])) - J2_0
    side = np.sign(d0[0] * (J3_0 - J2_0)[1] - d0[1] * (J3_0 - J2_0)[0])
    side_h = np.sign(dvec[0] * perp[1] - dvec[1] * perp[0])
    j3 = mid + side * side_h * h * perp
    return j2, j3, j4


def angle(v: np.ndarray) -> float:
    return float(np.arctan2(v[1], v[0]))


@pytest.fixture(scope="module")
def loaded():
    return manipcli.load(FIVEBAR)


def reachable(q1: float, q5: float) -> bool:
    """The two circles about j2 and j4 meet: the chain closes."""
    j2 = J1 + L1 * np.array([np.cos(q1), np.sin(q1)])
    j4 = J5 + L5 * np.array([np.cos(q5), np.sin(q5)])
    dist = np.linalg.norm(j4 - j2)
    r2 = np.linalg.norm(J3_0 - J2_0)
    return abs(r2 - L4) < dist < r2 + L4


def test_closure_matches_the_inverse_kinematics(loaded):
    ch = loaded.kinematics.structure
    closure = Closure(ch, ~ch.actuated, length_scale=1.7)
    rng = np.random.default_rng(0)
    Q = np.repeat(ch.q0[None], 20, axis=0)
    Q[:, 0] += rng.uniform(-0.1, 0.1, 20)  # j1
    Q[:, 2] += rng.uniform(-0.1, 0.1, 20)  # j5
    assert all(reachable(Q[k, 0], Q[k, 2]) for k in range(20))
    sol = closure.solve(closure.initial(Q))
    assert set(sol.status) == {"ok"}
    assert sol.residual.max() < 1e-12
    for k in range(20):
        q1, q5 = Q[k, 0], Q[k, 2]
        j2, j3, j4 = five_bar_ik(q1, q5)
        q = sol.state.Q[k]
        # standard DH: the object (welded to limb A's last frame) turns by the change of q1 + q2,
        # and the link j4-j3 lies at the absolute angle q5 + q4
        turn = angle(j3 - j2) - angle(J3_0 - J2_0)
        assert np.exp(1j * turn) == pytest.approx(np.exp(1j * (q1 + q[1] - (0.587204 - 0.444875))), abs=1e-9)
        assert np.exp(1j * angle(j3 - j4)) == pytest.approx(np.exp(1j * (q5 + q[3])), abs=1e-9)
        # the reference point moves rigidly with the link j2-j3
        phi = angle(j3 - j2) - angle(J3_0 - J2_0)
        rot = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
        assert_allclose(sol.state.P[k, :2], j2 + rot @ (P_0 - J2_0), atol=1e-9)


def test_unreachable_points_are_marked_and_the_sweep_goes_on(loaded):
    # j5 from the file's 2.4 rad down to -0.6: j4 swings away from j2 until the chain opens.
    sw = Sweep(loaded, [Vary("j1", 0.587204, 0.587204, 1), Vary("j5", 2.399493, -0.6, 31)])
    pts = list(sw.points())
    status = [p.status for p in pts]
    assert status[0] == "ok" and status[-1] == "unreachable"
    for p in pts:
        feasible = reachable(p.joints[0], p.joints[2])
        if p.status == "ok":
            assert p.residual < 1e-10 and p.analysis is not None
            assert feasible
            j2, j3, j4 = five_bar_ik(p.joints[0], p.joints[2])
            assert np.exp(1j * angle(j3 - j4)) == pytest.approx(np.exp(1j * (p.joints[2] + p.joints[3])), abs=1e-8)
        else:
            assert p.analysis is None and not feasible


def test_sweep_at_the_file_configuration_gives_the_numbers_of_analyze(loaded):
    sw = Sweep(loaded, [Vary("j1", 0.587204, 0.587204, 1), Vary("j5", 2.399493, 2.399493, 1)])
    (pt,) = list(sw.points())
    ref = manipcli.analyze(loaded)
    assert pt.status == "ok"
    assert pt.analysis.mobility == ref.mobility and pt.analysis.statics == ref.statics
    for name in INDEX_NAMES:
        assert_allclose(pt.analysis.indices[name].eigenvalues, ref[name].eigenvalues, rtol=1e-12, atol=0)
        assert pt.analysis.indices[name].infinite == ref[name].infinite


def _at(mech: dict, sw: Sweep, q: np.ndarray, p: np.ndarray) -> dict:
    """The mechanism file ``mech`` at the configuration of a point of ``sw``."""
    return at_configuration(mech, sw.structure.joint_names, q, p)


def test_every_sweep_point_equals_the_analysis_of_its_configuration(loaded):
    """The stacked analysis of a chunk of closed points against ``manipcli.analyze`` of each
    point's configuration written as a mechanism file: the same dimensions and eigenvalues."""
    import yaml

    mech = yaml.safe_load(FIVEBAR.read_text())
    sw = Sweep(loaded, [Vary("j1", 0.2, 1.2, 9), Vary("j5", 2.0, 2.8, 7)])
    points = [pt for pt in sw.points() if pt.status == "ok"]
    assert len(points) > 40
    for pt in points[::3]:
        # the object turns with limb A's last link: p is carried by the closure
        ref = manipcli.analyze(_at(mech, sw, pt.joints, pt.object_point))
        assert pt.analysis.mobility == ref.mobility and pt.analysis.statics == ref.statics
        for name in INDEX_NAMES:
            assert_allclose(pt.analysis.indices[name].eigenvalues, ref[name].eigenvalues, rtol=1e-9, atol=0)
            assert pt.analysis.indices[name].infinite == ref[name].infinite


@pytest.mark.parametrize(
    "spec, vary",
    [
        ("fivebar_a.yaml", [Vary("j1", 0.3, 0.9, 12), Vary("j5", 2.1, 2.7, 11)]),
        ("stewart.yaml", [Vary("l1", 1.10, 1.20, 5), Vary("l4", 1.10, 1.20, 4)]),
        # hyperstatic: T_h is the hyperstatic forces, eq. (17) the active force index's pencil
        ("hyperstatic_parallelogram.yaml", [Vary("j1", 40, 80, 9)]),
    ],
)
def test_the_csv_rows_equal_analyze_of_each_point_to_1e_12(spec, vary):
    """What a user reads: each CSV row's eigenvalues (as written, shortest round-trip) against
    ``manipcli.analyze`` of the row's configuration written as a mechanism file, to 1e-12 of
    the index's largest eigenvalue; the same dimensions and counts."""
    import yaml

    path = SPECS / spec
    sw = Sweep(manipcli.load(path), vary)
    mech = yaml.safe_load(path.read_text())
    assert_csv_rows_equal_analyze(mech, sw)


def test_a_stack_assembles_as_its_configurations_one_by_one():
    """``constraint`` of a stack of random configurations equals that of each configuration
    alone, and ``J = H J~``, ``G^T = H G~^T`` (the blocks assembled contact by contact)."""
    import mechanisms as M

    rng = np.random.default_rng(5)
    for mech in M.random_spatial_set(8, seed=5) + M.random_planar_set(8, seed=6) + [M.stewart()]:
        st = manipcli.load(mech).kinematics.structure
        Q = st.q0[None] + rng.uniform(-0.3, 0.3, (5, len(st.q0)))
        P = st.p0[None] + rng.uniform(-0.2, 0.2, (5, 3)) * (0 if st.planar else 1)
        whole = constraint(st, st.frames(Q), P, full=True)
        assert_allclose(whole.J, whole.H @ whole.J_tilde, atol=1e-12)
        assert_allclose(np.swapaxes(whole.G, 1, 2), whole.H @ np.swapaxes(whole.G_tilde, 1, 2), atol=1e-12)
        for k in range(5):
            one = constraint(st, st.frames(Q[k : k + 1]), P[k : k + 1])
            assert_allclose(one.J[0], whole.J[k], atol=1e-12)
            assert_allclose(one.G[0], whole.G[k], atol=1e-12)


def test_stewart_sweep_closes_the_legs():
    import mechanisms as M

    L = manipcli.load(M.stewart())
    ch = L.kinematics.structure
    legs = [n for n, p in zip(ch.joint_names, ch.prismatic, strict=True) if p]
    q0 = dict(zip(ch.joint_names, ch.q0, strict=True))
    sw = Sweep(L, [Vary(legs[0], q0[legs[0]] - 0.05, q0[legs[0]] + 0.05, 5), Vary(legs[3], q0[legs[3]], q0[legs[3]] + 0.05, 3)])
    pts = list(sw.points())
    assert all(p.status == "ok" and p.residual < 1e-10 for p in pts)
    # the leg lengths are what was asked: |a_i - b_i| = d_i for every leg at every point
    for p in pts:
        assert p.joints[ch.joint_names.index(legs[0])] == pytest.approx(sw.vary[0].values[p.index // 3])


def test_too_many_or_unknown_joints_are_refused(loaded):
    from manipcli.sweep import VaryError  # an AnalysisError that the command line says as a usage error

    with pytest.raises(VaryError, match="degree"):
        Sweep(loaded, [Vary("j1", 0, 1, 2), Vary("j5", 0, 1, 2), Vary("j2", 0, 1, 2)])
    with pytest.raises(VaryError, match="no joint"):
        Sweep(loaded, [Vary("jx", 0, 1, 2)])
    with pytest.raises(VaryError, match="twice"):
        Sweep(loaded, [Vary("j1", 0, 1, 2), Vary("j1", 0, 1, 2)])


def test_vary_parsing():
    assert Vary.parse("j1=0.1:0.5:3") == Vary("j1", 0.1, 0.5, 3)
    for bad in ["j1", "j1=1:2", "j1=a:2:3", "j1=1:2:0", "j1=1:2:x"]:
        with pytest.raises(ValueError):
            Vary.parse(bad)


def test_sweep_command_csv_json_jsonl(tmp_path):
    runner = CliRunner()
    args = ["sweep", str(FIVEBAR), "--vary", "j1=0.4:0.8:3", "--vary", "j5=2.3:2.5:2"]
    out = runner.invoke(app, [*args, "--format", "csv"])
    assert out.exit_code == 0, out.output
    rows = list(csv.DictReader(io.StringIO(out.stdout)))
    assert len(rows) == 6 and rows[0]["status"] == "ok"
    # the ratio of the semi-axes sqrt(lambda): sqrt(min / max) of the eigenvalues
    assert float(rows[0]["kinematic.isotropy"]) == pytest.approx(
        np.sqrt(float(rows[0]["kinematic.min"]) / float(rows[0]["kinematic.max"])), rel=1e-14
    )
    lines = runner.invoke(app, [*args, "-f", "jsonl"]).stdout.splitlines()
    assert len(lines) == 6 and json.loads(lines[5])["point"] == 5
    data = json.loads(runner.invoke(app, [*args, "-f", "json"]).stdout)
    assert data["format"] == "manipcli.sweep/2" and len(data["points"]) == 6
    target = tmp_path / "s.csv"
    assert runner.invoke(app, [*args, "-o", str(target)]).exit_code == 0
    assert target.read_text().startswith("point,j1,")


def test_sweep_command_errors():
    runner = CliRunner()
    out = runner.invoke(app, ["sweep", str(FIVEBAR), "--vary", "j1=0:1"])
    assert out.exit_code == 2
    out = runner.invoke(app, ["sweep", str(FIVEBAR), "--vary", "j9=0:1:3"])
    assert out.exit_code == 2 and "no joint" in out.stderr and "Traceback" not in out.output


def test_sweep_closes_point_contacts_as_sticking(tmp_path):
    # once refused (the relative pose of a point contact is not fixed): now closed as sticking,
    # the file's own point first (tests/test_grasp_sweep.py checks the model itself)
    import mechanisms as M

    L = manipcli.load(M.two_finger_point_grasp())
    joint = L.mechanism.limbs[0].joints[0]
    sw = Sweep(L, [Vary(joint.name, joint.theta, joint.theta, 1)], solve=[j.name for j in L.mechanism.limbs[1].joints])
    _, residual, status = sw.close()
    assert status.tolist() == ["ok"] and residual[0] < 1e-12


def test_grid_status_matches_the_closed_form_workspace(loaded):
    """Every grid point is closed exactly when the two circles about j2 and j4 meet."""
    sw = Sweep(loaded, [Vary("j1", 0.0, 1.5, 30), Vary("j5", 1.5, 3.0, 30)])
    _, residual, status = sw.close()
    values = sw.grid_values(np.arange(sw.size))
    feasible = np.array([reachable(a, b) for a, b in values])
    assert feasible.sum() < sw.size  # the grid crosses the workspace boundary
    assert np.array_equal(status == "ok", feasible)
    assert residual[status == "ok"].max() < 1e-10


def test_sweep_plot_draws_a_map(tmp_path):
    runner = CliRunner()
    png = tmp_path / "map.png"
    args = ["sweep", str(FIVEBAR), "--vary", "j1=0.0:1.5:12", "--vary", "j5=1.5:3.0:12"]
    out = runner.invoke(app, [*args, "-o", str(tmp_path / "s.csv"), "--plot", str(png), "--plot-value", "kinematic.min"])
    assert out.exit_code == 0, out.output
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # from the rows of any format: JSON lines draw the same map
    png2 = tmp_path / "map2.png"
    out = runner.invoke(app, [*args, "-f", "jsonl", "-o", str(tmp_path / "s.jsonl"), "--plot", str(png2), "--plot-value", "kinematic.min"])
    assert out.exit_code == 0, out.output
    assert png2.read_bytes() == png.read_bytes()


# --- bounded work ---------------------------------------------------------------------------


def counting(sw: Sweep) -> list[int]:
    """Count the stacked closure solves of a sweep (the work, not the time)."""
    calls: list[int] = []
    solve = sw.closure.solve

    def counted(*args, **kwargs):
        calls.append(1)
        return solve(*args, **kwargs)

    sw.closure.solve = counted  # type: ignore[method-assign]
    return calls


@pytest.mark.parametrize("turns", [15, 1000, 10**9])
def test_a_far_revolute_target_turns_the_short_way(loaded, turns):
    """j1 at the file's angle plus many turns is the file's configuration: it closes, in the
    few steps of at most half a turn, and gives the file's eigenvalues; its column reads the
    value asked for."""
    target = 0.587204 + 2 * np.pi * turns
    sw = Sweep(loaded, [Vary("j1", target, target, 1), Vary("j5", 2.399493, 2.399493, 1)])
    calls = counting(sw)
    (pt,) = list(sw.points())
    assert pt.status == "ok" and len(calls) <= 4 and sw.notes == []
    assert pt.joints[0] == pytest.approx(target, rel=1e-15)
    ref = manipcli.analyze(loaded)
    assert_allclose(pt.analysis.indices["kinematic"].eigenvalues, ref["kinematic"].eigenvalues, rtol=1e-6)


def test_a_target_out_of_reach_is_said_and_the_work_bounded():
    """A Stewart leg 1e6 long: the continuation stops at its first step that does not close,
    after at most ``seed_steps`` steps; no point is closed, and the sweep says why."""
    import mechanisms as M

    L = manipcli.load(M.stewart())
    leg = next(n for n, p in zip(L.kinematics.structure.joint_names, L.kinematics.structure.prismatic, strict=True) if p)
    sw = Sweep(L, [Vary(leg, 1e6, 1e6 + 1, 3)])
    calls = counting(sw)
    points = list(sw.points())
    assert {p.status for p in points} == {"unreachable"}
    assert len(calls) <= Sweep.seed_steps + 1
    assert sw.notes and "cannot be reached" in sw.notes[0]


@pytest.mark.parametrize(
    ("vary", "message"),
    [
        (["j1=0:1:1000000000"], "N is 1000000000; a sweep has at most 1,000,000 points"),
        (["j1=0:1:1001", "j5=0:1:1000"], "the grid has 1,001,000 points (1001 x 1000); a sweep has at most 1,000,000"),
        (["j1=1e308:-1e308:3"], "START and STOP must lie within ±1e+12"),
        (["j1=nan:1:3"], "START and STOP must be finite"),
    ],
)
def test_grids_too_large_or_not_finite_are_usage_errors(vary, message):
    args = ["sweep", str(FIVEBAR)] + [a for v in vary for a in ("--vary", v)]
    out = CliRunner().invoke(app, args)
    assert out.exit_code == 2, out.output
    assert message in " ".join(out.output.split()) and out.stdout.count("point,") == 0


def test_a_sweep_that_reaches_nothing_warns(tmp_path):
    import yaml

    import mechanisms as M

    path = tmp_path / "stewart.yaml"
    path.write_text(yaml.safe_dump(M.stewart()))
    L = manipcli.load(M.stewart())
    leg = next(n for n, p in zip(L.kinematics.structure.joint_names, L.kinematics.structure.prismatic, strict=True) if p)
    out = CliRunner().invoke(app, ["sweep", str(path), "--vary", f"{leg}=1e6:1e6:2"])
    assert out.exit_code == 0, out.output
    assert "warning: the grid point nearest the file's configuration" in out.stderr


def test_a_point_that_does_not_close_shows_its_grid_values_only(tmp_path):
    """Unreachable points: the varied joints and the residual, the rest empty (null in JSON),
    not the solver's last iterate."""
    args = ["sweep", str(FIVEBAR), "--vary", "j1=0.587204:0.587204:1", "--vary", "j5=2.399493:-0.6:31"]
    rows = list(csv.DictReader(io.StringIO(CliRunner().invoke(app, args).stdout)))
    bad = [r for r in rows if r["status"] != "ok"]
    assert bad and all(r["status"] == "unreachable" for r in bad)
    for r in bad:
        assert r["j1"] == "0.587204" and r["j5"] and float(r["residual"]) > 0
        assert r["j2"] == r["j3"] == r["j4"] == r["object.x"] == r["object.y"] == "" == r["kinematic.min"]
    lines = CliRunner().invoke(app, [*args, "-f", "jsonl"]).stdout.splitlines()
    for obj in (json.loads(line) for line in lines):
        if obj["status"] != "ok":
            assert obj["object"] is None and obj["joints"]["j2"] is None and obj["joints"]["j1"] == 0.587204
            assert "indices" not in obj


# --- the file's assembly mode -------------------------------------------------------------------


def on_file_branch(q1: float, q5: float, q: np.ndarray, p: np.ndarray) -> bool:
    """Whether a closed five-bar configuration is the closed form's on the file's branch."""
    j2, j3, _ = five_bar_ik(q1, q5)
    turn = angle(j3 - j2) - angle(J3_0 - J2_0)
    same_object = abs(np.exp(1j * turn) - np.exp(1j * (q1 + q[1] - (0.587204 - 0.444875)))) < 1e-8
    same_link = abs(np.exp(1j * angle(j3 - (J5 + L5 * np.array([np.cos(q5), np.sin(q5)])))) - np.exp(1j * (q5 + q[3]))) < 1e-8
    rot = np.array([[np.cos(turn), -np.sin(turn)], [np.sin(turn), np.cos(turn)]])
    return bool(same_object and same_link and np.allclose(p[:2], j2 + rot @ (P_0 - J2_0), atol=1e-8))


def test_the_docs_five_bar_sweep_stays_on_the_files_assembly_mode(loaded):
    """The example of docs/sweeps.md, 100 x 100 around the unreachable hole: every point the
    two circles reach is closed, on the file's branch of the closed form (before, 83 of them
    were on the other assembly mode near the rim of the hole), and no other point is."""
    sw = Sweep(loaded, [Vary("j1", 0.3, 0.9, 100), Vary("j5", 2.1, 2.7, 100)])
    state, _, status = sw.close()
    values = sw.grid_values(np.arange(sw.size))
    feasible = np.array([reachable(a, b) for a, b in values])
    assert 400 < (~feasible).sum() < 1000  # the hole is in the grid
    assert np.array_equal(status == "ok", feasible)
    for k in np.nonzero(status == "ok")[0]:
        assert on_file_branch(values[k, 0], values[k, 1], state.Q[k], state.P[k]), k


def test_a_coarse_grid_across_the_hole_stays_on_the_files_mode(loaded):
    """31 x 31 over j1 in [0.3, 2.0]: point 794 (j1 = 2.0, j5 = 2.583) was on the other mode."""
    sw = Sweep(loaded, [Vary("j1", 0.3, 2.0, 31), Vary("j5", 2.1, 2.7, 31)])
    state, _, status = sw.close()
    values = sw.grid_values(np.arange(sw.size))
    for k in np.nonzero(status == "ok")[0]:
        assert on_file_branch(values[k, 0], values[k, 1], state.Q[k], state.P[k]), k
    assert status[794] == "ok"


def test_a_four_bar_driven_across_its_toggle():
    """specs/fourbar_fig1d.yaml (non-Grashof: the crank j1 cannot turn fully) swept over half a
    turn: the rocker angle j4 follows the closed form on the file's branch up to the toggles,
    where coupler and rocker line up, and no point past them is closed."""
    L = manipcli.load(SPECS / "fourbar_fig1d.yaml")
    A, B = np.array([0.0, 0.0]), np.array([2.0, 0.0])
    crank, rocker = 1.0, 1.5
    j2_0 = A + crank * np.array([np.cos(np.radians(60)), np.sin(np.radians(60))])
    j3_0 = B + rocker * np.array([np.cos(np.radians(100)), np.sin(np.radians(100))])
    coupler = np.linalg.norm(j3_0 - j2_0)
    def cross(u: np.ndarray, v: np.ndarray) -> float:
        return float(u[0] * v[1] - u[1] * v[0])

    side0 = np.sign(cross(B - j2_0, j3_0 - j2_0))

    def j4_closed_form(q1: float) -> float | None:
        j2 = A + crank * np.array([np.cos(q1), np.sin(q1)])
        d = np.linalg.norm(B - j2)
        if not abs(coupler - rocker) < d < coupler + rocker:
            return None
        a = (coupler**2 - rocker**2 + d**2) / (2 * d)
        h = np.sqrt(max(coupler**2 - a**2, 0.0))
        u = (B - j2) / d
        j3 = j2 + a * u + side0 * h * np.array([-u[1], u[0]])
        return float(np.arctan2(*(j3 - B)[::-1]))

    sw = Sweep(L, [Vary("j1", 0.0, 180.0, 181)], solve=["j4"])  # dof 1: the actuated j4 follows
    points = list(sw.points())
    assert {p.status for p in points} == {"ok", "unreachable"}
    crossed = 0
    for p in points:
        expected = j4_closed_form(np.radians(p.joints[0]))
        if p.status == "ok":
            assert expected is not None
            assert np.exp(1j * np.radians(p.joints[2])) == pytest.approx(np.exp(1j * expected), abs=1e-8)
        else:
            crossed += 1
            assert expected is None, p.joints[0]  # out of reach past the toggle, by the closed form
    assert crossed > 10  # the sweep runs past the toggle


def test_the_stewart_platform_keeps_its_assembly_mode():
    """A Stewart sweep over two legs: every point closes and the platform's pose moves
    continuously over the grid (neighbouring points' orientations differ by a small rotation):
    its closure has more unknowns than rows (the legs' passive joints), so no determinant tells
    the mode, and the sweep checks that the object does not jump."""
    import mechanisms as M

    L = manipcli.load(M.stewart())
    ch = L.kinematics.structure
    legs = [n for n, p in zip(ch.joint_names, ch.prismatic, strict=True) if p]
    q0 = dict(zip(ch.joint_names, ch.q0, strict=True))
    sw = Sweep(L, [Vary(legs[0], q0[legs[0]] - 0.08, q0[legs[0]] + 0.08, 9), Vary(legs[3], q0[legs[3]] - 0.08, q0[legs[3]] + 0.08, 9)])
    state, _, status = sw.close()
    assert set(status) == {"ok"} and sw.mode == 0
    R = state.R.reshape(9, 9, 3, 3)
    for i in range(9):
        for j in range(8):
            turn = np.arccos(np.clip((np.trace(R[i, j].T @ R[i, j + 1]) - 1) / 2, -1, 1))
            assert turn < 0.05


def test_progress_shows_closure_and_analysis_on_a_terminal_only(tmp_path):
    """On a terminal, two bars run as the work happens, closing and analysing, each with its rate;
    on a pipe, standard error stays empty."""
    import os
    import pty
    import select
    import subprocess
    import sys
    import time

    args = [sys.executable, "-m", "manipcli", "sweep", str(FIVEBAR), "--vary", "j1=0.3:0.9:100", "--vary", "j5=2.1:2.7:100"]
    master, slave = pty.openpty()
    env = {**os.environ, "TERM": "xterm-256color"}  # a terminal that draws (the suite's is "dumb")
    proc = subprocess.Popen(
        [*args, "-o", str(tmp_path / "s.csv")], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=slave, env=env
    )
    os.close(slave)
    seen = b""
    deadline = time.monotonic() + 120
    try:
        while time.monotonic() < deadline:
            ready, _, _ = select.select([master], [], [], 0.5)
            if ready:
                try:
                    chunk = os.read(master, 65536)
                except OSError:
                    break
                if not chunk:
                    break
                seen += chunk
            elif proc.poll() is not None:
                break
        assert proc.wait(timeout=60) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
    text = seen.decode("utf-8", "replace")
    assert "closing" in text and "analysing" in text and "points/s" in text
    assert "left" in text and "10000/10000" in text  # the time left; both bars end at the total
    quiet = subprocess.run([*args, "-o", str(tmp_path / "t.csv")], capture_output=True, text=True, timeout=120)
    assert quiet.returncode == 0 and quiet.stderr == ""


def _on_a_terminal(args: list[str]) -> tuple[int, str]:
    """Run ``args`` with standard error on a pseudo-terminal: the exit code and what it drew."""
    import os
    import pty
    import select
    import subprocess
    import time

    master, slave = pty.openpty()
    env = {**os.environ, "TERM": "xterm-256color"}
    proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=slave, env=env)
    os.close(slave)
    seen = b""
    deadline = time.monotonic() + 120
    try:
        while time.monotonic() < deadline:
            ready, _, _ = select.select([master], [], [], 0.5)
            if ready:
                try:
                    chunk = os.read(master, 65536)
                except OSError:
                    break
                if not chunk:
                    break
                seen += chunk
            elif proc.poll() is not None:
                break
        code = proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
    return code, seen.decode("utf-8", "replace")


def test_a_long_analyze_shows_its_progress_on_a_terminal_only():
    """``manip analyze`` of files that take seconds (every example, six times over) draws a bar
    with the file's name on a terminal; a quick one draws nothing, and on a pipe standard error
    stays empty."""
    import subprocess
    import sys

    files = [str(SPECS / "urdf" / "dual_panda_box.yaml")] + [str(path) for path in sorted(SPECS.glob("*.yaml"))] * 6
    slow = [sys.executable, "-m", "manipcli", "analyze", *files, "-f", "json"]
    code, text = _on_a_terminal(slow)
    assert code == 0
    assert "analysing" in text and ".yaml" in text and f"/{len(files)}" in text
    code, text = _on_a_terminal([sys.executable, "-m", "manipcli", "analyze", str(FIVEBAR)])
    assert code == 0 and "analysing" not in text
    quiet = subprocess.run(slow, capture_output=True, text=True, timeout=120)
    assert quiet.returncode == 0 and quiet.stderr
    assert all(": warning: " in line for line in quiet.stderr.splitlines())  # the files' warnings, no bar


@pytest.mark.parametrize("vary", [["j1=-1:2:50", "j5=0:3:50"], ["j5=2.4:-0.6:61"]])
def test_the_closing_count_reaches_the_grid_size(loaded, vary):
    """The closure tells its progress point by point up to the grid's size exactly, also where
    points are left to the repair pass or never reached (2001 of 2500 and 55 of 61 before)."""
    sw = Sweep(loaded, [Vary.parse(v) for v in vary])
    told: list[int] = []
    _, _, status = sw.close(told.append)
    assert sum(told) == sw.size and min(told) > 0
    assert (status != "ok").any()  # the grid crosses the unreachable region


def test_sweep_grid_progress_and_jobs():
    """``sweep_grid(progress=f)`` calls ``f(stage, done, total)`` with ``done`` rising to the
    total for "closing" and "analysing"; ``jobs=2`` gives the same arrays as one process;
    ``jobs`` above the CPUs available is lowered to them, below 1 refused."""
    from manipcli.sweep import usable_cpus

    calls: list[tuple[str, int, int]] = []
    vary = {"j1": (0.3, 0.9, 30), "j5": (2.1, 2.7, 30)}
    one = manipcli.sweep_grid(FIVEBAR, vary, progress=lambda *a: calls.append(a))
    for stage in ("closing", "analysing"):
        done = [d for s, d, t in calls if s == stage]
        assert done == sorted(done) and done[-1] == 900 and {t for s, _, t in calls if s == stage} == {900}
    two = manipcli.sweep_grid(FIVEBAR, vary, jobs=2)
    assert_allclose(two.q, one.q, rtol=0, atol=0, equal_nan=True)
    assert_allclose(two["kinematic"].eigenvalues, one["kinematic"].eigenvalues, rtol=0, atol=0, equal_nan=True)
    assert (two.status == one.status).all()
    assert usable_cpus() >= 1
    for bad in (0, 257):
        with pytest.raises(ValueError, match="jobs"):
            manipcli.sweep_grid(FIVEBAR, vary, jobs=bad)


# --- statistics ---------------------------------------------------------------------------------

INF, NAN = float("inf"), float("nan")


@pytest.mark.parametrize(
    ("lam", "zero", "infinite", "expected"),
    [
        ([[4.0, 1.0]], 0, 0, (1.0, 4.0, 0.5, 2.0)),  # semi-axes 2 and 1
        ([[9.0, 4.0, 1.0]], 0, 0, (1.0, 9.0, 1 / 3, 6.0)),  # semi-axes 3, 2, 1
        ([[4.0, 0.0]], 1, 0, (0.0, 4.0, 0.0, 0.0)),  # a flat ellipse
        ([[0.0, 0.0]], 2, 0, (0.0, 0.0, 0.0, 0.0)),  # a point
        ([[4.0, 1.0]], 0, 1, (1.0, INF, 0.0, INF)),  # an unbounded cylinder
        (np.zeros((1, 0)), 0, 2, (INF, INF, NAN, INF)),  # the whole space: no ratio of axes
        (np.zeros((1, 0)), 0, 0, (NAN, NAN, NAN, NAN)),  # no ellipsoid at all
        ([[4.0, 0.0]], 1, 1, (0.0, INF, 0.0, NAN)),  # 0 times infinity
    ],
)
def test_summaries_take_every_eigenvalue(lam, zero, infinite, expected):
    from manipcli.sweep import SUMMARY, summaries

    s = summaries(np.array(lam, dtype=float), zero, infinite)
    assert list(s) == list(SUMMARY)
    assert_allclose([s[k][0] for k in SUMMARY], expected, rtol=1e-15)
    one = summaries(np.array(lam, dtype=float)[0], zero, infinite)  # a single point: scalars
    assert_allclose([one[k] for k in SUMMARY], expected, rtol=1e-15)
    assert all(np.shape(one[k]) == () for k in SUMMARY)


def test_summaries_of_a_stack_are_each_points():
    from manipcli.sweep import SUMMARY, summaries

    lam = np.sort(np.random.default_rng(3).uniform(0.1, 10.0, (7, 3)), axis=1)[:, ::-1]
    s = summaries(lam)
    for r in range(7):
        one = summaries(lam[r])
        assert [float(one[k]) for k in SUMMARY] == [float(s[k][r]) for k in SUMMARY]
    assert_allclose(s["isotropy"], np.sqrt(lam[:, -1] / lam[:, 0]), rtol=1e-15)
    assert_allclose(s["volume"], np.sqrt(np.prod(lam, axis=1)), rtol=1e-14)
    with pytest.raises(ValueError):
        summaries(lam, zero=4)


def test_statistic_cells_and_json_values():
    """``inf`` for infinity (float(), numpy and pandas read it), empty (null) where undefined,
    numbers in their shortest round-trip form; a CSV block mixing them row by row."""
    from manipcli.sweep import _summary_blocks, _summary_values, summary_json, summary_text

    assert [summary_text(x) for x in (INF, NAN, 0.0, 0.1)] == ["inf", "", "0.0", "0.1"]
    assert [summary_json(x) for x in (INF, NAN, 0.0, 0.1)] == ["inf", None, 0.0, 0.1]

    def cells(S: np.ndarray) -> list[str]:
        return [",".join(row) for row in zip(*_summary_blocks(S), strict=True)]

    S = np.array([[1.0, INF, 0.0, NAN], [0.5, 2.0, 0.25, 1.5], [0.1, INF, NAN, INF]])
    assert cells(S) == ["1.0,inf,0.0,", "0.5,2.0,0.25,1.5", "0.1,inf,,inf"]
    assert np.array_equal(np.genfromtxt(io.StringIO("\n".join(cells(S))), delimiter=","), S, equal_nan=True)
    assert _summary_values(S) == [(1.0, "inf", 0.0, None), (0.5, 2.0, 0.25, 1.5), (0.1, "inf", None, "inf")]
    # a rank group: numbers in some columns, one value throughout in the others
    G = np.array([[0.3, INF, 0.0, INF], [0.2, INF, 0.0, INF]])
    assert cells(G) == ["0.3,inf,0.0,inf", "0.2,inf,0.0,inf"]
    assert _summary_values(G) == [(0.3, "inf", 0.0, "inf"), (0.2, "inf", 0.0, "inf")]
    assert cells(np.array([[0.5, 2.0, 0.5, 1.0], [0.25, 2.0, 0.35, 0.7]])) == ["0.5,2.0,0.5,1.0", "0.25,2.0,0.35,0.7"]


def _sweep_rows(path, vary: list[str], fmt: str = "csv", *extra: str, solve: str | None = None) -> list[dict]:
    args = ["sweep", str(path)] + [a for v in vary for a in ("--vary", v)] + ["--format", fmt, *extra]
    if solve:
        args += ["--solve", solve]
    out = CliRunner().invoke(app, args)
    assert out.exit_code == 0, out.output
    if fmt == "csv":
        return list(csv.DictReader(io.StringIO(out.stdout)))

    def strict(token: str) -> None:
        raise AssertionError(f"non-standard JSON token {token}")

    return [json.loads(line, parse_constant=strict) for line in out.stdout.splitlines()]


def test_an_infinite_eigenvalue_is_said_in_the_cell():
    """The five-bar's passive force index has an infinite eigenvalue: its largest eigenvalue and
    its volume are infinite and its isotropy 0, written ``inf`` in CSV (read back as infinity)
    and ``"inf"`` in strict JSON; its smallest is the smallest finite one."""
    vary = ["j1=0.4:0.8:3", "j5=2.3:2.5:2"]
    rows = _sweep_rows(FIVEBAR, vary)
    for row in rows:
        lam = [float(x) for x in row["passive_force.eigenvalues"].split(";")]
        assert row["passive_force.infinite"] == "1"
        assert (row["passive_force.max"], row["passive_force.volume"], row["passive_force.isotropy"]) == ("inf", "inf", "0.0")
        assert float(row["passive_force.min"]) == min(lam)
        assert float(row["passive_force.max"]) == INF
        # the kinematic index is finite: its statistics are numbers
        k = [float(x) for x in row["kinematic.eigenvalues"].split(";")]
        assert float(row["kinematic.volume"]) == pytest.approx(np.sqrt(k[0] * k[1]), rel=1e-14)
    for obj in _sweep_rows(FIVEBAR, vary, "jsonl"):
        ix = obj["indices"]["passive_force"]
        assert (ix["max"], ix["volume"], ix["isotropy"], ix["infinite"]) == ("inf", "inf", 0.0, 1)
        assert ix["min"] == min(ix["eigenvalues"])


@pytest.mark.parametrize(
    ("spec", "index", "infinite_index"),
    [
        ("fivebar_a_serial_singularity.yaml", "kinematic_active", "passive_force"),
        ("fivebar_a_parallel_singularity.yaml", "active_force", "kinematic_passive"),
    ],
)
def test_a_zero_eigenvalue_gives_volume_and_isotropy_zero(spec, index, infinite_index):
    """At the five-bar's singularities (the file's configuration, a grid of one point) an index
    has a zero eigenvalue: its smallest eigenvalue, isotropy and volume are 0, not those of the
    other eigenvalues; another index gains an infinite one."""
    path = SPECS / spec
    ref = manipcli.analyze(path)
    j1 = manipcli.load(path).mechanism.limbs[0].joints[0].theta
    vary = [f"j1={j1!r}:{j1!r}:1"]  # j1 and j5 are coupled at the parallel singularity: j5 solved
    (row,) = _sweep_rows(path, vary, solve="j5")
    assert row["status"] == "ok" and int(row[f"{index}.zero"]) == ref[index].zero == 1
    assert [row[f"{index}.{k}"] for k in ("min", "isotropy", "volume")] == ["0.0", "0.0", "0.0"]
    assert float(row[f"{index}.max"]) == pytest.approx(ref[index].eigenvalues[0], rel=1e-12)
    assert int(row[f"{infinite_index}.infinite"]) >= 1
    assert (row[f"{infinite_index}.max"], row[f"{infinite_index}.volume"]) == ("inf", "inf")
    (obj,) = _sweep_rows(path, vary, "jsonl", solve="j5")
    assert [obj["indices"][index][k] for k in ("min", "isotropy", "volume")] == [0.0, 0.0, 0.0]


@pytest.mark.parametrize(
    ("spec", "vary"),
    [
        ("puma560_standard_rad.yaml", ["q2=-0.75:-0.65:3", "q3=0.5:0.55:2"]),
        ("redundant_4r.yaml", ["q1=20:40:3", "q3=-40:-20:2"]),  # degrees, one redundant joint
    ],
)
def test_volume_is_yoshikawas_w_and_isotropy_the_inverse_condition_number(spec, vary):
    """A serial arm welded to the object, identity weights: the kinematic index's volume is
    Yoshikawa's w = sqrt(det(J J^T)) and its isotropy 1/cond(J) = sigma_min / sigma_max (the
    Robotics Toolbox's ``invcondition``), with J = G^-T J_a the arm's Jacobian at p, computed
    here by numpy from the assembled matrices of each row's configuration."""
    import yaml

    path = SPECS / spec
    mech = yaml.safe_load(path.read_text())
    sw = Sweep(manipcli.load(path), [Vary.parse(v) for v in vary])
    rows = _sweep_rows(path, vary)
    assert len(rows) == 6 and {r["status"] for r in rows} == {"ok"}
    k = 2 if sw.mech.planar else 3
    for row in rows:
        q = np.array([float(row[n]) for n in sw.structure.joint_names])
        p = np.array([float(row[f"object.{a}"]) for a in "xyz"[:k]])
        asm = manipcli.matrices(_at(mech, sw, q, p))
        J = np.linalg.solve(asm.G.T, asm.J_a)
        sigma = np.linalg.svd(J, compute_uv=False)
        assert float(row["kinematic.volume"]) == pytest.approx(np.sqrt(np.linalg.det(J @ J.T)), rel=1e-10)
        assert float(row["kinematic.isotropy"]) == pytest.approx(sigma.min() / sigma.max(), rel=1e-10)
        assert float(row["kinematic.max"]) == pytest.approx(sigma.max() ** 2, rel=1e-10)
        assert float(row["kinematic.min"]) == pytest.approx(sigma.min() ** 2, rel=1e-10)


def test_varied_values_are_written_as_the_grid_gives_them_in_the_files_units():
    """A degree file's varied joint is written as ``--vary`` spaced it (20, not the round trip
    through radians 19.999999999999996), in CSV and JSON; the JSON head names the file's units."""
    runner = CliRunner()
    args = ["sweep", str(SPECS / "puma560_standard_deg.yaml"), "--vary", "q2=10:30:3", "--vary", "q3=-7:7:8"]
    rows = list(csv.DictReader(io.StringIO(runner.invoke(app, args).stdout)))
    want = {(repr(float(a)), repr(float(b))) for a in np.linspace(10, 30, 3) for b in np.linspace(-7, 7, 8)}
    assert {(r["q2"], r["q3"]) for r in rows if r["status"] == "ok"} <= want
    assert sum(r["status"] == "ok" for r in rows) > 12
    head, *points = runner.invoke(app, [*args, "-f", "jsonl"]).stdout.splitlines()
    points = [json.loads(p) for p in points]
    assert {(p["joints"]["q2"], p["joints"]["q3"]) for p in points if p["status"] == "ok"} <= {
        (float(a), float(b)) for a, b in want
    }
    grid = manipcli.sweep_grid(SPECS / "puma560_standard_deg.yaml", ["q2=10:30:3", "q3=-7:7:8"])
    names = grid.joints
    assert {(repr(float(a)), repr(float(b))) for a, b in grid.q[..., [names.index("q2"), names.index("q3")]].reshape(-1, 2)} == want
    text = FIVEBAR.read_text(encoding="utf-8").replace("planar: true", "planar: true\nlength_unit: mm", 1)
    for source, units in ((SPECS / "puma560_standard_deg.yaml", {"angle_unit": "deg"}),
                          (text, {"angle_unit": "rad", "length_unit": "mm"}),
                          (FIVEBAR, {"angle_unit": "rad"})):
        loaded = manipcli.load_text(text, "x") if isinstance(source, str) else manipcli.load(source)
        from manipcli.sweep import header_dict

        head = header_dict(Sweep(loaded, [Vary(loaded.kinematics.structure.joint_names[0], 0.1, 0.2, 2)]))
        assert {k: head[k] for k in ("angle_unit", "length_unit") if k in head} == units



@pytest.mark.parametrize(
    "start, stop, n",
    [("2.4", "-0.6", 61), ("0.3", "0.9", 100), ("-1", "1", 201), ("0.1", "0.7", 7), ("10", "30", 3), ("1e-3", "2e-3", 11),
     ("3.041592653589793", "3.241592653589793", 21)],
)
def test_grid_values_are_the_decimals_of_the_step(start, stop, n):
    """Each grid value is the exact rational start + i (stop - start) / (n - 1), start and stop
    read as the decimals typed, rounded once to a double (Fraction arithmetic, independent of
    the code's integer route): a decimal step gives decimals, e.g. 2.1 and 0, not
    2.0999999999999996 and -4.44e-16 (numpy.linspace's)."""
    from fractions import Fraction

    values = Vary.parse(f"j5={start}:{stop}:{n}").values
    a, b = Fraction(start), Fraction(stop)
    exact = [float(a + i * (b - a) / (n - 1)) for i in range(n)]
    assert values.tolist() == exact
    step = (b - a) / (n - 1)
    if step.denominator in (1, 2, 4, 5, 10, 20, 25, 50, 100, 1000, 10000):  # a decimal step
        width = max(len(repr(float(start))), len(repr(float(stop))))
        assert all(len(repr(v)) <= width + 1 for v in values.tolist()), values


def test_the_docs_one_joint_sweep_writes_its_decimals():
    """docs/sweeps.md's ``--vary j5=2.4:-0.6:61`` writes j5 as 2.4, 2.35, ..., 2.1, ..., 0, ...
    -0.6 in CSV, JSON lines and sweep_grid."""
    runner = CliRunner()
    args = ["sweep", str(FIVEBAR), "--vary", "j5=2.4:-0.6:61"]
    rows = list(csv.DictReader(io.StringIO(runner.invoke(app, args).stdout)))
    want = [f"{(240 - 5 * i) / 100!r}" for i in range(61)]
    assert [r["j5"] for r in rows] == want
    assert rows[6]["j5"] == "2.1" and rows[48]["j5"] == "0.0"
    points = runner.invoke(app, [*args, "-f", "jsonl"]).stdout.splitlines()
    assert [json.loads(p)["joints"]["j5"] for p in points] == [float(w) for w in want]
    grid = manipcli.sweep_grid(FIVEBAR, ["j5=2.4:-0.6:61"])
    assert grid.values[0].tolist() == [float(w) for w in want]
    assert grid.q[:, grid.joints.index("j5")].tolist() == [float(w) for w in want]


# --- the capacity polytopes in the rows ---------------------------------------------------------

LIMITS = SPECS / "fivebar_a_limits.yaml"  # fivebar_a.yaml with velocity and torque limits
POLY_VARY = ["j1=0.0:1.5:5", "j5=1.5:3.0:5"]  # 25 points, one of them in the unreachable hole
MEASURES = ("volume", "radius_translation", "radius_rotation", "unbounded")
POLY_COLUMNS = [f"{name}.{k}" for name in ("velocity_polytope", "force_polytope") for k in MEASURES]
# The header of a five-bar sweep as it was before the polytopes: a file without limits keeps it.
FIVEBAR_HEADER = (
    "point,j1,j2,j5,j4,j3,status,residual,object.x,object.y,margin,"
    "mobility.dof,mobility.redundancy,mobility.indeterminacy,mobility.coordinated,mobility.passive_free,"
    "mobility.object_free,mobility.passive_object_indeterminate,mobility.actuated_passive_coordinated,"
    "mobility.all_coordinated,mobility.actuated_object_coordinated,mobility.coordinated_overlap,"
    "statics.internal_forces,statics.equilibrium_internal,statics.structural,statics.hyperstatic,"
    + ",".join(
        f"{ix}.{k}"
        for ix in ("kinematic", "active_force", "passive_force", "kinematic_active", "kinematic_passive", "force_worst_optimized")
        for k in ("min", "max", "isotropy", "volume", "zero", "infinite", "eigenvalues")
    )
)


def _measures(poly) -> list[float]:
    """The measures of a :class:`~manipcli.polytope.Polytope` a sweep row holds, in column order."""
    return [poly.volume, poly.inscribed_radius["translation"], poly.inscribed_radius["rotation"], len(poly.unbounded)]


def _cell_value(text: str) -> float:
    return float(text) if text else np.nan


def test_rows_carry_the_measures_of_the_capacity_polytopes():
    """Each closed row's polytope columns (CSV, after all the others) and keys (JSON lines)
    against ``Result.polytopes`` of ``manipcli.analyze`` at the row's configuration (every joint
    as the row gives it, so that ``at`` only places the object), to 1e-9; the row that did
    not close has them empty (no keys in JSON)."""
    L = manipcli.load(LIMITS)
    rows = _sweep_rows(LIMITS, POLY_VARY, "csv", "--polytopes")
    objs = _sweep_rows(LIMITS, POLY_VARY, "jsonl", "--polytopes")
    assert list(rows[0])[-8:] == POLY_COLUMNS and list(rows[0])[:-8] == FIVEBAR_HEADER.split(",")
    names = L.kinematics.structure.joint_names
    closed = 0
    for row, obj in zip(rows, objs, strict=True):
        assert None not in row and None not in row.values(), row  # as many cells as columns
        if row["status"] != "ok":
            assert [row[c] for c in POLY_COLUMNS] == [""] * 8
            assert "velocity_polytope" not in obj and "force_polytope" not in obj
            continue
        closed += 1
        ref = manipcli.analyze(L.at([float(row[n]) for n in names]), polytopes=True)
        for name in ("velocity_polytope", "force_polytope"):
            want = _measures(ref.polytopes[name])
            got = [float(row[f"{name}.{k}"]) for k in MEASURES]
            assert_allclose(got, want, rtol=1e-9, atol=1e-9, err_msg=f"{name} at point {row['point']}")
            assert row[f"{name}.unbounded"] == str(want[-1])  # a count
            assert [obj[name][k] for k in MEASURES] == got  # the same numbers in JSON
    assert 0 < closed < len(rows)
    # the velocity polytope is flat (2 actuators, 3 twist components): no ball fits in it; the
    # force polytope is unbounded along the structural wrench, a ball of forces fits
    assert {r["velocity_polytope.radius_translation"] for r in rows if r["status"] == "ok"} == {"0.0"}
    assert {r["force_polytope.unbounded"] for r in rows if r["status"] == "ok"} == {"1"}


def test_a_sweep_without_limits_is_as_it_was():
    """fivebar_a.yaml gives no actuator limit: its sweep has the header it had before the
    polytopes (fixed above) and no polytope key in its JSON rows; and its rows are, byte for
    byte, those of the same five-bar with limits and ``--polytopes`` without their last eight
    cells, and those of that five-bar without ``--polytopes``."""
    args = [a for v in POLY_VARY for a in ("--vary", v)]
    for fmt in ("csv", "jsonl"):
        plain = CliRunner().invoke(app, ["sweep", str(FIVEBAR), *args, "-f", fmt])
        limited = CliRunner().invoke(app, ["sweep", str(LIMITS), *args, "-f", fmt, "--polytopes"])
        not_asked = CliRunner().invoke(app, ["sweep", str(LIMITS), *args, "-f", fmt])
        assert plain.exit_code == limited.exit_code == not_asked.exit_code == 0, plain.output + limited.output
        assert not_asked.stdout.replace("fivebar-a-limits", "fivebar-a").replace("fivebar_a_limits", "fivebar_a") == plain.stdout
        assert not_asked.stderr == ""
        if fmt == "csv":
            assert plain.stdout.splitlines()[0] == FIVEBAR_HEADER
            assert plain.stdout.splitlines() == [",".join(line.split(",")[:-8]) for line in limited.stdout.splitlines()]
        else:
            for a, b in zip(plain.stdout.splitlines(), limited.stdout.splitlines(), strict=True):
                with_limits = json.loads(b)
                assert "velocity_polytope" not in json.loads(a)
                with_limits.pop("velocity_polytope", None), with_limits.pop("force_polytope", None)
                assert json.loads(a) == with_limits
    assert manipcli.sweep_grid(FIVEBAR, POLY_VARY).polytopes == {}
    assert manipcli.sweep_grid(LIMITS, POLY_VARY).polytopes == {}  # not asked for


def test_the_polytopes_are_measured_in_the_workers_with_jobs():
    """With worker processes (several chunks of a few points each, as ``--jobs 2``), the rows,
    polytope columns included, are those of one process; and so are the command's."""
    from manipcli.sweep import start_workers

    L = manipcli.load(LIMITS)
    vary = [Vary.parse(v) for v in POLY_VARY]
    one = list(Sweep(L, vary, chunk=4, polytopes=True).lines("csv"))
    pool = start_workers(2)
    try:
        two = list(Sweep(L, vary, chunk=4, polytopes=True).lines("csv", executor=pool))
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    assert two == one and len(one) == 25
    assert sum(line.split(",")[-1] == "1" for line in one) == 24  # the force polytope's unbounded count
    args = ["sweep", str(LIMITS), *(a for v in POLY_VARY for a in ("--vary", v)), "-f", "jsonl", "--polytopes"]
    runs = [CliRunner().invoke(app, [*args, "--jobs", jobs]) for jobs in ("1", "2")]
    assert runs[0].exit_code == runs[1].exit_code == 0, runs[0].output + runs[1].output
    assert runs[0].stdout == runs[1].stdout and '"force_polytope"' in runs[0].stdout


PINNED_ARM = """\
name: pinned-2r
planar: true
object:
  position: [1.135060056902555, 1.160264890642405]   # the arm's tip, where the pin is
limbs:
  - name: A
    joints:
      - {name: j1, type: revolute, actuated: true, theta: 0.4, a: 1.0, velocity_limit: 1, torque_limit: [-1, 2]}
      - {name: j2, type: revolute, actuated: true, theta: 0.9, a: 0.8, velocity_limit: 2, torque_limit: 1}
contacts:
  - {name: c, limb: A, type: revolute, axis: [0, 0, 1]}
"""


def test_an_unbounded_rotation_gives_an_infinite_radius(tmp_path):
    """A 2R arm holding its object by a pin at p: with the actuators locked the object still
    turns about p, so the velocity polytope is unbounded along that rotation and its rotation
    radius is infinite, written as the sweep writes every infinite value (``inf`` in CSV, the
    string ``"inf"`` in JSON); the numbers are those of ``analyze``."""
    path = tmp_path / "pinned.yaml"
    path.write_text(PINNED_ARM)
    L = manipcli.load(path)
    vary = ["j1=0.3:0.5:2", "j2=0.5:0.9:3"]
    rows = _sweep_rows(path, vary, "csv", "--polytopes")
    objs = _sweep_rows(path, vary, "jsonl", "--polytopes")
    assert [r["status"] for r in rows] == ["ok"] * 6
    for row, obj in zip(rows, objs, strict=True):
        assert row["velocity_polytope.radius_rotation"] == "inf" and row["velocity_polytope.unbounded"] == "1"
        assert obj["velocity_polytope"]["radius_rotation"] == "inf"
        ref = manipcli.analyze(L.at([float(row["j1"]), float(row["j2"])]), polytopes=True)
        for name in ("velocity_polytope", "force_polytope"):
            got = [float(row[f"{name}.{k}"]) for k in MEASURES]
            assert_allclose(got, _measures(ref.polytopes[name]), rtol=1e-9, atol=1e-9)
        assert 0 < float(row["velocity_polytope.radius_translation"]) < INF


def test_limits_on_some_actuated_joints_only_give_no_columns_and_a_warning(tmp_path):
    """As ``Result.polytopes``: a polytope needs its limit on every actuated joint. Velocity
    limits on j1 only: no polytope columns, and a warning names j5; the torque limits, given on
    no joint, are said to be given by none."""
    text = LIMITS.read_text().replace(", torque_limit: 2}", "}").replace("a: 1.362410, velocity_limit: 1}", "a: 1.362410}")
    assert text.count("velocity_limit: 1}") == 1 and "torque_limit: 2}" not in text
    path = tmp_path / "partial.yaml"
    path.write_text(text)
    out = CliRunner().invoke(app, ["sweep", str(path), "--vary", "j1=0.5:0.6:2", "--polytopes"])
    assert out.exit_code == 0, out.output
    assert out.stdout.splitlines()[0] == FIVEBAR_HEADER
    assert "warning: the actuated joint 'j5' has no velocity_limit: the rows have no velocity_polytope columns" in out.stderr
    assert "warning: no actuated joint has a torque_limit: the rows have no force_polytope columns" in out.stderr
    assert CliRunner().invoke(app, ["sweep", str(path), "--vary", "j1=0.5:0.6:2"]).stderr == ""  # not asked: not said


def test_sweep_grid_carries_the_polytope_measures():
    """``manipcli.sweep_grid``: each polytope's measures as arrays of the grid's shape, the
    numbers of the CSV rows, NaN where a point did not close."""
    s = manipcli.sweep_grid(LIMITS, POLY_VARY, polytopes=True)
    rows = _sweep_rows(LIMITS, POLY_VARY, "csv", "--polytopes")
    assert set(s.polytopes) == {"velocity_polytope", "force_polytope"}
    for name, grid in s.polytopes.items():
        for k in MEASURES:
            want = np.array([_cell_value(r[f"{name}.{k}"]) for r in rows]).reshape(s.shape)
            np.testing.assert_array_equal(getattr(grid, k), want)
            assert np.isnan(getattr(grid, k)[~s.ok]).all() and not np.isnan(getattr(grid, k)[s.ok]).any()


def test_a_polytope_that_cannot_be_computed_leaves_its_cells_empty(monkeypatch):
    """Where a polytope cannot be computed at a point, its cells are empty (``null`` in JSON)
    and the JSON row's warnings say why; the other polytope and the rest of the row stand."""
    import manipcli.polytope

    def failing(*args, **kwargs):
        raise AnalysisError("the polytope's linear program failed: for the test")

    def none_at_once(kind, layout, J, *args, **kwargs):  # every point through force_polytope
        values, done = stack(kind, layout, J, *args, **kwargs)
        return values, done & (kind == "velocity")

    stack = manipcli.polytope.stack_measures
    monkeypatch.setattr(manipcli.polytope, "force_polytope", failing)
    monkeypatch.setattr(manipcli.polytope, "stack_measures", none_at_once)
    vary = ["j1=0.5:0.6:2"]
    (row, _) = _sweep_rows(LIMITS, vary, "csv", "--polytopes")
    assert row["status"] == "ok" and [row[f"force_polytope.{k}"] for k in MEASURES] == [""] * 4
    assert float(row["velocity_polytope.volume"]) > 0
    obj = _sweep_rows(LIMITS, vary, "jsonl", "--polytopes")[0]
    assert obj["force_polytope"] == dict.fromkeys(MEASURES)
    assert obj["warnings"] == ["force_polytope: not computed: the polytope's linear program failed: for the test"]


def test_a_plot_of_a_json_sweep_reads_the_polytope_columns(tmp_path):
    """``manip plot-sweep`` reads a polytope column from JSON lines as from CSV."""
    from manipcli.sweepmap import read_sweep

    args = ["sweep", str(LIMITS), *(a for v in POLY_VARY for a in ("--vary", v)), "--polytopes"]
    for fmt in ("csv", "jsonl"):
        assert CliRunner().invoke(app, [*args, "-f", fmt, "-o", str(tmp_path / f"s.{fmt}")]).exit_code == 0
    from_csv, from_json = read_sweep(tmp_path / "s.csv"), read_sweep(tmp_path / "s.jsonl")
    assert list(from_json.rows[0]) == list(from_csv.rows[0])
    for a, b in zip(from_csv.rows, from_json.rows, strict=True):
        assert [_cell_value(a[c]) for c in POLY_COLUMNS] == pytest.approx(
            [np.nan if b[c] is None else float(b[c]) for c in POLY_COLUMNS], nan_ok=True, rel=0, abs=0
        )


def _failing_at(monkeypatch, name: str, where: np.ndarray | None, exc: BaseException) -> None:
    """Make ``manipcli.polytope.<name>`` raise ``exc`` at the configuration whose ``J_a`` is
    ``where`` (None: everywhere), and compute the polytope elsewhere. The sweep's measures of
    small zonotopes all at once (``stack_measures``) are left to that function for this
    polytope, point by point."""
    import manipcli.polytope

    real = getattr(manipcli.polytope, name)
    stack = manipcli.polytope.stack_measures
    kind = "velocity" if name == "velocity_polytope" else "force"

    def flaky(asm, *args, **kwargs):
        if where is None or np.allclose(asm.J_a, where, rtol=1e-9, atol=1e-12):
            raise exc
        return real(asm, *args, **kwargs)

    def not_at_once(k, *args, **kwargs):
        values, done = stack(k, *args, **kwargs)
        return values, done & (k != kind)

    monkeypatch.setattr(manipcli.polytope, name, flaky)
    monkeypatch.setattr(manipcli.polytope, "stack_measures", not_at_once)


def test_a_point_whose_polytope_raises_anything_gets_empty_cells_and_the_sweep_goes_on(monkeypatch):
    """qhull's own error (not an error of the package) at the third point of a sweep, as the
    issue found on two Panda arms: that point's velocity cells are empty, its force cells and
    every other point's are those of a sweep without the failure, the command exits 0, and a
    warning says where, with no qhull message; the JSON row says why."""
    from scipy.spatial import QhullError

    vary = ["j1=0.5:0.7:5"]
    want = _sweep_rows(LIMITS, vary, "csv", "--polytopes")
    conf = manipcli.load(LIMITS)
    third = manipcli.matrices(conf.at({j: float(want[2][j]) for j in conf.kinematics.structure.joint_names})).J_a
    with monkeypatch.context() as m:
        _failing_at(m, "velocity_polytope", third, QhullError("QH6271 qhull precision error: a dump of 90 lines"))
        out = CliRunner().invoke(app, ["sweep", str(LIMITS), "--vary", vary[0], "--polytopes"])
    assert out.exit_code == 0, out.output
    rows = list(csv.DictReader(io.StringIO(out.stdout)))
    assert len(rows) == 5 and all(r["status"] == "ok" for r in rows)
    def same(a: dict, b: dict) -> bool:  # the one-point measures may differ from the stacked ones in round-off
        return a.keys() == b.keys() and all(
            a[k] == b[k] or (_cell_value(a[k]) == pytest.approx(_cell_value(b[k]), rel=1e-12, abs=1e-15)) for k in a
        )

    for i, (row, good) in enumerate(zip(rows, want, strict=True)):
        if i == 2:
            assert [row[f"velocity_polytope.{k}"] for k in MEASURES] == [""] * 4
            assert same({k: v for k, v in row.items() if not k.startswith("velocity_polytope.")},
                        {k: v for k, v in good.items() if not k.startswith("velocity_polytope.")})
        else:
            assert same(row, good), (row, good)
    assert "velocity_polytope not computed at 1 closed point, its cells left empty (the first, point 2" in out.stderr
    assert "QH6271" not in out.output and "bug" not in out.output
    with monkeypatch.context() as m:
        _failing_at(m, "velocity_polytope", third, QhullError("QH6271 qhull precision error"))
        objs = _sweep_rows(LIMITS, vary, "jsonl", "--polytopes")
    reason = "velocity_polytope: not computed: the convex hull of its vertices failed (qhull refused the degenerate input)"
    assert objs[2]["warnings"] == [reason] and objs[2]["velocity_polytope"] == dict.fromkeys(MEASURES)
    assert all("warnings" not in o for k, o in enumerate(objs) if k != 2)
    with monkeypatch.context() as m:
        _failing_at(m, "velocity_polytope", third, QhullError("QH6271"))
        s = manipcli.sweep_grid(LIMITS, vary, polytopes=True)
    assert s.warnings == {2: [reason]} and np.isnan(s.polytopes["velocity_polytope"].volume[2])
    assert not np.isnan(s.polytopes["force_polytope"].volume).any()


def test_a_refused_polytope_at_a_point_is_said_with_its_reason(monkeypatch):
    """A polytope refused (``PolytopeNotComputed``, an error of the package) at every point:
    its cells are empty everywhere, the warning gives the refusal's own words."""
    import manipcli.polytope
    from manipcli.errors import AnalysisError

    refused = getattr(manipcli.polytope, "PolytopeNotComputed", AnalysisError)
    _failing_at(monkeypatch, "force_polytope", None, refused("the work estimate 1e12 exceeds the limit 1e8"))
    out = CliRunner().invoke(app, ["sweep", str(LIMITS), "--vary", "j1=0.5:0.7:3", "--polytopes", "-f", "jsonl"])
    assert out.exit_code == 0, out.output
    objs = [json.loads(line) for line in out.stdout.splitlines()]
    assert all(o["warnings"] == ["force_polytope: not computed: the work estimate 1e12 exceeds the limit 1e8"] for o in objs)
    assert ("force_polytope not computed at 3 closed points, its cells left empty (the first, point 0: "
            "the work estimate 1e12 exceeds the limit 1e8)") in out.stderr


# --- what is held -------------------------------------------------------------------------------


def _two_pumas() -> str:
    """Two PUMA 560 (6 actuated joints each) welded to one box: 12 joints, dof 6 (redundant)."""
    import yaml

    arm = yaml.safe_load((SPECS / "puma560_standard_rad.yaml").read_text(encoding="utf-8"))
    limb = arm["limbs"][0]
    limbs, contacts = [], []
    for name, base, turn in (("a", [0.0, 0.0, 0.0], 0.0), ("b", [0.7, 0.1, 0.0], 0.4)):
        joints = [dict(j, name=f"{name}{j['name']}") for j in limb["joints"]]
        joints[0]["theta"] += turn
        limbs.append({"name": name, "base": {"position": base}, "convention": "standard", "joints": joints})
        contacts.append({"name": f"{name}_flange", "limb": name, "link": 6, "type": "complete", "position": [0, 0, 0.1]})
    data = {"name": "two-pumas-box", "angle_unit": "rad", "object": {"position": [0.35, 0.0, 0.3]},
            "limbs": limbs, "contacts": contacts}
    return yaml.safe_dump(data, sort_keys=False)


def _object_point(j2: np.ndarray, j3: np.ndarray) -> list[float]:
    """The reference point carried rigidly with the link j2-j3 from the file's configuration."""
    phi = angle(j3 - j2) - angle(J3_0 - J2_0)
    rot = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
    return (j2 + rot @ (P_0 - J2_0)).tolist()


def test_the_docs_sweep_holds_the_actuated_joint_it_does_not_vary():
    """``manip sweep specs/fivebar_a.yaml --vary j5=2.4:-0.6:61`` (docs/sweeps.md): the actuated
    j1 stays at the file's 0.587204 in every row (to 1e-12), and every closed row is the closed
    form's inverse kinematics at (0.587204, j5) on the file's branch: passive joints solved."""
    out = CliRunner().invoke(app, ["sweep", str(FIVEBAR), "--vary", "j5=2.4:-0.6:61"])
    assert out.exit_code == 0, out.output
    rows = list(csv.DictReader(io.StringIO(out.stdout)))
    ok = [r for r in rows if r["status"] == "ok"]
    assert len(ok) > 30
    for r in ok:
        assert abs(float(r["j1"]) - 0.587204) < 1e-12
        q5 = float(r["j5"])
        j2, j3, j4 = five_bar_ik(0.587204, q5)
        assert np.exp(1j * angle(j3 - j4)) == pytest.approx(np.exp(1j * (q5 + float(r["j4"]))), abs=1e-9)
        assert _object_point(j2, j3) == pytest.approx([float(r["object.x"]), float(r["object.y"])], abs=1e-9)
        assert float(r["residual"]) < 1e-10
    assert {r["status"] for r in rows} == {"ok", "unreachable"}  # j5 down to -0.6 opens the chain
    # with --solve j1 the actuated j1 moves again, as the closure's minimum-norm step takes it
    free = list(csv.DictReader(io.StringIO(CliRunner().invoke(
        app, ["sweep", str(FIVEBAR), "--vary", "j5=2.4:-0.6:61", "--solve", "j1"]).stdout)))
    assert max(abs(float(r["j1"]) - 0.587204) for r in free if r["status"] == "ok") > 0.5


def test_at_holds_the_actuated_joints_it_is_not_given(loaded):
    """``load(...).at({"j1": 3.0})`` keeps j5 at the file's 2.399493 and closes the chains there
    (the closed form's j3 at (3.0, 2.399493)); ``solve=["j5"]`` lets it move."""
    m = manipcli.load(FIVEBAR)
    moved = m.at({"j1": 3.0})
    assert moved.joint_values["j5"] == pytest.approx(2.399493, abs=1e-12)
    j2, j3, j4 = five_bar_ik(3.0, 2.399493)
    q = moved.joint_values
    assert np.exp(1j * angle(j3 - j4)) == pytest.approx(np.exp(1j * (2.399493 + q["j4"])), abs=1e-9)
    assert_allclose(moved.kinematics.object_point[:2], _object_point(j2, j3), atol=1e-9)
    loose = m.at({"j1": 3.0}, solve=["j5"])
    assert abs(loose.joint_values["j5"] - 2.399493) > 0.1
    with pytest.raises(AnalysisError, match=r"solve=\['j5'\]"):
        m.at({"j2": -0.5})  # j2 passive: with j1 and j5 held, three joints fixed for dof 2
    with pytest.raises(AnalysisError, match="passive"):
        m.at({"j1": 0.6}, solve=["j2"])


def test_a_redundant_pair_of_arms_needs_joints_named_to_solve(tmp_path):
    """Two 6-joint arms welded to a box, one joint varied: holding the 11 others cannot close
    (12 joints fixed, dof 6): a usage error naming --solve (solve= in Python), with a choice
    that fits; with that choice the sweep closes, arm a's joints held, arm b's solved."""
    path = tmp_path / "two_pumas.yaml"
    path.write_text(_two_pumas(), encoding="utf-8")
    runner = CliRunner()
    refused = runner.invoke(app, ["sweep", str(path), "--vary", "aq1=0.30:0.40:3"])
    assert refused.exit_code == 2
    assert "--solve bq1,bq2,bq3,bq4,bq5,bq6" in refused.stderr and "6 degree(s) of freedom" in refused.stderr
    assert refused.stdout == ""
    with pytest.raises(AnalysisError, match="solve="):
        manipcli.sweep_grid(path, {"aq1": (0.30, 0.40, 3)})
    solve = ["bq1", "bq2", "bq3", "bq4", "bq5", "bq6"]
    ok = runner.invoke(app, ["sweep", str(path), "--vary", "aq1=0.30:0.40:3", "--solve", ",".join(solve)])
    assert ok.exit_code == 0, ok.output
    rows = list(csv.DictReader(io.StringIO(ok.stdout)))
    assert [r["status"] for r in rows] == ["ok"] * 3
    file_values = manipcli.load(path).joint_values
    for r in rows:
        for j in ("aq2", "aq3", "aq4", "aq5", "aq6"):
            assert float(r[j]) == pytest.approx(file_values[j], abs=1e-12)
        assert float(r["residual"]) < 1e-10
    assert len({r["bq1"] for r in rows}) == 3  # arm b follows the box
    head = json.loads(runner.invoke(app, ["sweep", str(path), "--vary", "aq1=0.30:0.40:3", "--solve", ",".join(solve),
                                          "-f", "json"]).stdout)
    assert head["held"] == ["aq2", "aq3", "aq4", "aq5", "aq6"] and head["solved"] == solve
    grid = manipcli.sweep_grid(path, {"aq1": (0.30, 0.40, 3)}, solve=solve)
    assert grid.ok.all() and grid.held == ["aq2", "aq3", "aq4", "aq5", "aq6"] and grid.solved == solve
    # the closed configuration is that of Configuration.at, and it closes: arm b's flange on the box
    at = manipcli.load(path).at({"aq1": 0.35}, solve=solve)
    assert_allclose(at.joint_values["bq1"], grid.q[1, grid.joints.index("bq1")], atol=1e-9)
    assert_allclose(at.kinematics.object_point, grid.object[1], atol=1e-9)
    # fewer joints solved than needed: still refused, naming the rest
    few = runner.invoke(app, ["sweep", str(path), "--vary", "aq1=0.30:0.40:3", "--solve", "bq1,bq2"])
    assert few.exit_code == 2 and "--solve bq3,bq4,bq5,bq6" in few.stderr


# --- singular configurations: the directions an index loses --------------------------------------


@pytest.mark.parametrize(
    ("spec", "joint", "lost"),
    [
        # limb B folds through theta4 = pi: the kinematic index's lost direction goes to 0
        ("fivebar_a_serial_singularity.yaml", "j4", {"kinematic": "0", "active_force": "inf"}),
        # the object and the link j3-j4 line up at theta3 = pi: the kinematic one goes to infinity
        ("fivebar_a_parallel_singularity.yaml", "j3", {"kinematic": "inf", "force_worst_optimized": "0"}),
    ],
)
def test_isotropy_falls_continuously_to_zero_through_each_singularity(spec, joint, lost):
    """A sweep of a passive joint through pi (j1 held, j5 solved) crosses the five-bar's serial
    and its parallel singularity at its middle point, the file's own configuration: there an
    index has one eigenvalue instead of two, and its isotropy is 0 (it read 1.0, a sphere), the
    limit of the points on either side, whose isotropy falls linearly to it (the linear
    extrapolation of the two nearest on each side lands within 10 % of their spacing of 0);
    its volume is 0 or infinite as it tends to on both sides."""
    s = manipcli.sweep_grid(SPECS / spec, {joint: (3.041592653589793, 3.241592653589793, 21)}, solve=["j5"])
    assert s.ok.all() and s.values[0][10] == np.pi
    for name, where in lost.items():
        ix = s[name]
        assert ix.dimension[10] == ix.dimension[0] - 1 == 1
        iso, vol = ix.isotropy, ix.volume
        assert iso[10] == 0.0 and float(ix.max[10] if where == "inf" else ix.min[10]) == (np.inf if where == "inf" else 0.0)
        left, right = iso[:10], iso[11:][::-1]  # each side, toward the singularity
        for side in (left, right):
            assert (np.diff(side[-5:]) < 0).all()  # falling toward it
            assert abs(2 * side[-1] - side[-2]) < 0.1 * (side[-2] - side[-1])
        if where == "inf":
            assert vol[10] == np.inf and vol[9] > 4 * vol[5] and vol[11] > 4 * vol[15]
        else:
            assert vol[10] == 0.0 and vol[9] < 0.25 * vol[5] and vol[11] < 0.25 * vol[15]
    assert "singular configuration" in " ".join(s.warnings[10]) and set(s.warnings) == {10}


def test_analyze_csv_ranks_a_singular_five_bar_last():
    """``manip analyze --format csv``: the kinematic isotropy of the five-bar at its parallel
    and serial singularities is 0 (the parallel one read 1.0, above the regular pose's 0.21),
    with a warning saying which directions were lost; the regular pose keeps its 0.2116."""
    out = CliRunner().invoke(app, ["analyze", str(FIVEBAR), str(SPECS / "fivebar_a_parallel_singularity.yaml"),
                                   str(SPECS / "fivebar_a_serial_singularity.yaml"), "--format", "csv"])
    assert out.exit_code == 0, out.output
    rows = {r["name"]: r for r in csv.DictReader(io.StringIO(out.stdout))}
    assert float(rows["fivebar-a"]["kinematic.isotropy"]) == pytest.approx(np.sqrt(0.6 / 13.4), rel=1e-4)
    parallel, serial = rows["fivebar-a-parallel-singularity"], rows["fivebar-a-serial-singularity"]
    assert (parallel["kinematic.isotropy"], parallel["kinematic.volume"], parallel["kinematic.max"]) == ("0.0", "inf", "inf")
    assert (serial["kinematic.isotropy"], serial["kinematic.volume"], serial["kinematic.min"]) == ("0.0", "0.0", "0.0")
    assert parallel["kinematic.eigenvalues"] == "0.8323989576145864"[: len(parallel["kinematic.eigenvalues"])]
    assert out.stderr.count("singular configuration") == 2 and "kinematic 1 against 2 (1 to infinity)" in out.stderr


def test_isotropy_is_invcondition_through_a_wrist_singularity():
    """The PUMA 560 swept through its wrist singularity (q5 = 0, the axes of q4 and q6 line
    up): at every row the kinematic isotropy is sigma_min(J) / sigma_max(J) and the volume
    sqrt(det(J J^T)) of the arm's Jacobian J = G^-T J_a at p, computed here by numpy; at q5 = 0
    both are 0, as the Robotics Toolbox's ``invcondition`` and Yoshikawa's w give (the index
    had 5 eigenvalues there, and read 0.04)."""
    import yaml

    path = SPECS / "puma560_standard_rad.yaml"
    mech = yaml.safe_load(path.read_text())
    vary = ["q5=-0.1:0.1:11"]
    sw = Sweep(manipcli.load(path), [Vary.parse(v) for v in vary])
    rows = _sweep_rows(path, vary)
    assert {r["status"] for r in rows} == {"ok"} and rows[5]["q5"] == "0.0"
    for row in rows:
        q = np.array([float(row[n]) for n in sw.structure.joint_names])
        p = np.array([float(row[f"object.{a}"]) for a in "xyz"])
        asm = manipcli.matrices(_at(mech, sw, q, p))
        J = np.linalg.solve(asm.G.T, asm.J_a)
        sigma = np.linalg.svd(J, compute_uv=False)
        assert float(row["kinematic.isotropy"]) == pytest.approx(sigma.min() / sigma.max(), rel=1e-9, abs=1e-12)
        assert float(row["kinematic.volume"]) == pytest.approx(np.prod(sigma), rel=1e-9, abs=1e-12)  # sqrt det(J J^T)
    assert rows[5]["kinematic.isotropy"] == "0.0" and rows[5]["kinematic.volume"] == "0.0"
    assert rows[5]["kinematic.eigenvalues"].count(";") == 4  # five eigenvalues at the singularity itself


# --- one evaluation of a chunk -------------------------------------------------------------------


def _number(cell: str) -> float:
    """A CSV cell as a number: empty is NaN, ``inf`` infinity (the shortest round-trip text
    reads back the very double written)."""
    return float(cell) if cell else np.nan


def test_the_command_its_workers_and_sweep_grid_give_the_same_rows():
    """One grid three ways: ``manip sweep`` in its own process, the same with ``--jobs 2`` (two
    chunks of polytope rows, so two worker processes evaluate them), and ``manipcli.sweep_grid``.
    The two commands write the same bytes; every cell of their rows is the number of the
    arrays (exactly: each cell is the shortest text of its double), for the closed points and
    the others."""
    import subprocess
    import sys

    from manipcli.sweep import usable_cpus

    if usable_cpus() < 2:
        pytest.skip("one CPU to run on: --jobs 2 starts no worker")
    vary = ["j1=0.0:1.5:20", "j5=1.5:3.0:15"]  # 300 points: two chunks of rows with polytopes
    args = [sys.executable, "-m", "manipcli", "sweep", str(LIMITS), *(a for v in vary for a in ("--vary", v)), "--polytopes"]
    one = subprocess.run(args, capture_output=True, text=True, timeout=600)
    two = subprocess.run([*args, "--jobs", "2"], capture_output=True, text=True, timeout=600)
    assert one.returncode == 0 and two.returncode == 0, one.stderr + two.stderr
    assert two.stdout == one.stdout and two.stderr == one.stderr
    rows = list(csv.DictReader(io.StringIO(one.stdout)))
    grid = manipcli.sweep_grid(LIMITS, vary, polytopes=True)
    assert len(rows) == grid.status.size == 300
    flat = {key: np.asarray(v).reshape(300, *np.shape(v)[2:]) for key, v in (("q", grid.q), ("object", grid.object))}
    statuses = grid.status.reshape(-1)
    assert {"ok", "unreachable"} <= set(statuses.tolist())  # the grid crosses the hole
    for i, row in enumerate(rows):
        assert int(row["point"]) == i and row["status"] == statuses[i]
        closed = row["status"] == "ok"
        joints = [_number(row[n]) for n in grid.joints]
        assert_allclose(joints, flat["q"][i], rtol=0, atol=0, equal_nan=True)
        assert_allclose(_number(row["residual"]), grid.residual.reshape(-1)[i], rtol=0, atol=0, equal_nan=True)
        place = [_number(row["object.x"]), _number(row["object.y"])]
        assert_allclose(place, flat["object"][i], rtol=0, atol=0, equal_nan=True)
        margin = grid.margin.reshape(-1)[i]
        assert _number(row["margin"]) == margin if np.isfinite(margin) else row["margin"] == ""
        for group, values in (("mobility", grid.mobility), ("statics", grid.statics)):
            for key, v in values.items():
                assert_allclose(_number(row[f"{group}.{key}"]), v.reshape(-1)[i], rtol=0, atol=0, equal_nan=True)
        for name in INDEX_NAMES:
            ix = grid[name]
            for key in ("min", "max", "isotropy", "volume", "zero", "infinite"):
                want = getattr(ix, key).reshape(-1)[i]
                assert_allclose(_number(row[f"{name}.{key}"]), want, rtol=0, atol=0, equal_nan=True, err_msg=f"{name}.{key} at {i}")
            lam = ix.eigenvalues.reshape(300, -1)[i]
            cells = row[f"{name}.eigenvalues"]
            got = [float(x) for x in cells.split(";")] if cells else []
            assert got == lam[~np.isnan(lam)].tolist() if closed else cells == ""
        for name, poly in grid.polytopes.items():
            for key in MEASURES:
                want = getattr(poly, key).reshape(-1)[i]
                assert_allclose(_number(row[f"{name}.{key}"]), want, rtol=0, atol=0, equal_nan=True, err_msg=f"{name}.{key} at {i}")
    assert set(grid.polytopes) == {"velocity_polytope", "force_polytope"}
