"""Sweeps of grasps and stances (sticking contacts) and task-space sweeps (``--vary object.*``).

Independent checks: closed forms worked by hand (a planar two-finger grasp moved by its object,
a box turned by two fingertips on its faces, the five-bar's inverse kinematics by two circles
twice), ``manipcli.analyze`` of each row's configuration (the rows of a three-finger grasp and of
a Solo12 stance), the finite differences of the closure's residual against the assembled
``[J  -G^T]`` of the analysis at a moved configuration, and the world positions of the contacts.
"""

from __future__ import annotations

import csv
import importlib.metadata
import io
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import manipcli
from manipcli.analysis import INDEX_NAMES
from manipcli.cli import app
from manipcli.closure import Closure
from manipcli.loader import load_data, load_file
from manipcli.sweep import Sweep, Vary, VaryError, sweep_text

from sweep_rows import assert_row_equals

SPECS = Path(__file__).resolve().parent.parent / "specs"


def rows_of(sw: Sweep) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO("".join(sweep_text("csv", sw, sw.lines("csv"))))))


def assert_rows_equal_analyze_at(conf: manipcli.Configuration, sw: Sweep, at_least: float = 1.0) -> int:
    """Each closed CSV row of ``sw`` against ``manipcli.analyze`` of ``conf.at(q)`` (every joint
    given: only the object's pose is solved, from the file's): the same reference point, the
    same dimensions and eigenvalues (to 1e-9 of the index's largest; the two closures stop at
    residuals of 1e-13, the eigenvalues of a near-singular grasp amplify that). Returns the rows
    checked."""
    rows = rows_of(sw)
    names = sw.structure.joint_names
    k = 2 if sw.mech.planar else 3
    closed = [row for row in rows if row["status"] == "ok"]
    assert len(closed) >= at_least * len(rows)
    for row in closed:
        moved = conf.at([float(row[n]) for n in names])
        p = np.array([float(row[f"object.{a}"]) for a in "xyz"[:k]])
        assert np.allclose(moved.kinematics.object_point[:k], p, atol=1e-10), row["point"]
        assert_row_equals(row, manipcli.analyze(moved), 1e-9)
    return len(closed)


# --- a planar two-finger grasp: closed forms ------------------------------------------------------

L1, L2 = 0.25, 0.20  # the fingers' links (two_finger_frictionless.yaml)
BASE_L, BASE_R = np.array([-0.3, 0.0]), np.array([0.3, 0.0])


def two_finger(kind: str) -> dict:
    """specs/two_finger_frictionless.yaml with contacts of type ``kind``."""
    import yaml

    mech = yaml.safe_load((SPECS / "two_finger_frictionless.yaml").read_text())
    for c in mech["contacts"]:
        c["type"] = kind
    return mech


def tip(base: np.ndarray, t1: float, t2: float) -> np.ndarray:
    return base + L1 * np.array([np.cos(t1), np.sin(t1)]) + L2 * np.array([np.cos(t1 + t2), np.sin(t1 + t2)])


def two_link_ik(base: np.ndarray, target: np.ndarray, elbow: float) -> tuple[float, float]:
    """The planar 2R arm's joint angles placing its tip at ``target``, on the elbow ``sign(t2)``."""
    d = target - base
    c2 = (d @ d - L1**2 - L2**2) / (2 * L1 * L2)
    t2 = elbow * math.acos(c2)
    t1 = math.atan2(d[1], d[0]) - math.atan2(L2 * math.sin(t2), L1 + L2 * math.cos(t2))
    return t1, t2


def test_hard_fingers_follow_the_object_by_inverse_kinematics():
    """``--vary object.x`` of a hard-finger grasp: the box translates (y and the turn held), so
    each fingertip, stuck to its point of the box, is at its file position plus the shift, and
    each finger's joints are its 2R inverse kinematics there, on the file's elbow."""
    mech = two_finger("hard_finger")
    conf = manipcli.load(mech)
    sw = Sweep(load_data(mech), [Vary("object.x", -0.03, 0.03, 7)])
    assert sw.held == [] and sw.solved == ["l1", "l2", "r1", "r2"]
    c_l0, c_r0 = tip(BASE_L, math.radians(75), math.radians(-45)), tip(BASE_R, math.radians(105), math.radians(45))
    rows = rows_of(sw)
    assert [r["status"] for r in rows] == ["ok"] * 7
    for row in rows:
        dx = float(row["object.x"])
        assert float(row["object.y"]) == 0.341481
        shift = np.array([dx, 0.0])
        want_l = two_link_ik(BASE_L, c_l0 + shift, -1.0)
        want_r = two_link_ik(BASE_R, c_r0 + shift, +1.0)
        got = [math.radians(float(row[n])) for n in ("l1", "l2", "r1", "r2")]
        assert np.allclose(got, [*want_l, *want_r], atol=1e-10), row["point"]
        # the contacts in the world at the moved configuration: the same points of the box
        moved = conf.at([float(row[n]) for n in ("l1", "l2", "r1", "r2")])
        for name, c0 in (("cL", c_l0), ("cR", c_r0)):
            assert np.allclose(moved.poses.contact(name).position[:2], c0 + shift, atol=1e-10)
    assert_rows_equal_analyze_at(conf, sw)


def test_point_contacts_slide_on_the_faces_as_the_box_turns():
    """Frictionless points (two_finger_frictionless.yaml), ``--vary object.rz``: the box turns
    about its centre p (held, as its position), the four finger joints are solved. Each face
    turns with the box, its normal n(phi) = R(phi) n_0 carried; each fingertip stays on its
    face, sliding along it: the distance from p to the fingertip along the face's normal stays
    the half-width (0.062, as the file places them), while the fingertip moves along the face."""
    path = SPECS / "two_finger_frictionless.yaml"
    conf = manipcli.load(path)
    sw = Sweep(load_file(str(path)), [Vary("object.rz", -12, 12, 7)])
    assert sw.solved == ["l1", "l2", "r1", "r2"]
    p = conf.kinematics.object_point[:2]
    # the half-widths as the file places the fingertips (about 0.062 each)
    h_l = p[0] - tip(BASE_L, math.radians(75), math.radians(-45))[0]
    h_r = tip(BASE_R, math.radians(105), math.radians(45))[0] - p[0]
    slid = []
    for row in rows_of(sw):
        assert row["status"] == "ok"
        assert (float(row["object.x"]), float(row["object.y"])) == (0.0, 0.341481)
        phi = math.radians(-12 + 4 * int(row["point"]))
        q = {n: math.radians(float(row[n])) for n in ("l1", "l2", "r1", "r2")}
        c_l, c_r = tip(BASE_L, q["l1"], q["l2"]), tip(BASE_R, q["r1"], q["r2"])
        n = np.array([math.cos(phi), math.sin(phi)])
        assert n @ (p - c_l) == pytest.approx(h_l, abs=1e-12)
        assert n @ (c_r - p) == pytest.approx(h_r, abs=1e-12)
        slid.append(np.array([-n[1], n[0]]) @ (c_l - p))  # along the face
        # the moved configuration carries the normals with the box (every joint given: only
        # the object is placed, and the box's turn is indeterminate there: it stays at the
        # file's, so the frames are read from the sweep's own closure instead)
    state, _, status = sw.close()
    assert (status == "ok").all()
    for k, R in enumerate(state.R):
        phi = math.radians(-12 + 4 * k)
        assert np.allclose(R[:2, :2], [[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]], atol=1e-12)
    assert np.ptp(slid) > 1e-3  # the fingertips did slide along the faces


def _numeric_jacobian(closure: Closure, state) -> tuple[np.ndarray, np.ndarray]:
    """The residual at ``state`` and its central differences along every unknown."""
    Q, P, R = closure._entries(state)
    r0, A = closure._evaluate(Q, P, R)
    n = A.shape[1]
    out = np.zeros(A.shape[:2])
    h = 1e-6
    for k in range(n):
        dx = np.zeros((n, 1))
        dx[k] = h
        plus, _ = closure._evaluate(*closure._advance(Q, P, R, dx), jacobian=False)
        minus, _ = closure._evaluate(*closure._advance(Q, P, R, -dx), jacobian=False)
        out[:, k] = (plus - minus)[:, 0] / (2 * h)
    return r0[:, 0], out


@pytest.mark.parametrize(
    ("mech", "moves", "solve"),
    [
        (lambda: two_finger("point"), {"l1": 77.0}, ["r2"]),  # the fingertip slid on its face: the normal's turn counts
        (lambda: two_finger("hard_finger"), {"l1": 77.0, "r2": 47.0}, ["r1"]),
        (lambda: two_finger("line_friction"), {"l1": 76.0}, ["l2", "r1", "r2"]),  # a moment row (planar)
        (lambda: two_finger("planar"), {"l1": 76.0}, ["r1", "r2"]),
        (lambda: str(SPECS / "three_finger_hard.yaml"), {"f1_mcp": 61.0, "f1_pip": -48.0, "f1_abd": -64.0}, ["f2_abd", "f2_mcp", "f2_pip", "f3_abd", "f3_mcp", "f3_pip"]),
    ],
    ids=["point", "hard_finger", "line_friction-planar", "planar-planar", "three-finger-hard"],
)
def test_the_residual_is_integrable_to_the_assembled_constraint(mech, moves, solve):
    """The derivative of the sticking residual at a moved configuration (finite differences of
    the residual itself, every joint and the object's pose as unknowns) equals ``[J  -G^T]`` of
    ``manipcli.matrices`` of that configuration: the assembled H-rows of the contact frames
    carried there, the contact at the limb's material point."""
    from manipcli.api import _continued

    conf = manipcli.load(mech())
    # the closed state (joints, reference point, the object's turn) as Configuration.at reaches it
    closed, status = _continued(conf, moves, solve)
    assert status[0] == "ok"
    moved = conf._moved(closed.Q[0], closed.P[0], moves, closed.R[0])
    st = conf.kinematics.structure
    closure = Closure(st, np.ones(len(st.joint_names), dtype=bool))
    state = closed.take(np.array([0]))
    r0, numeric = _numeric_jacobian(closure, state)
    assert np.abs(r0).max() < 1e-10
    asm = manipcli.matrices(moved)
    want = np.hstack([asm.J, -asm.G.T])
    assert numeric.shape == want.shape
    assert np.abs(numeric - want).max() < 1e-7 * max(1.0, np.abs(want).max())


# --- a three-finger grasp: every row equals analyze ----------------------------------------------


def test_three_finger_grasp_rows_equal_analyze():
    conf = manipcli.load(SPECS / "three_finger_hard.yaml")
    sw = Sweep(load_file(str(SPECS / "three_finger_hard.yaml")), [Vary("object.z", 0.04, 0.06, 6), Vary("object.rz", -10, 10, 3)])
    assert assert_rows_equal_analyze_at(conf, sw, at_least=0.8) == 16
    rows = rows_of(sw)
    # the grid's pose, exactly as --vary spaces it, and the contacts on the ball's points; a
    # point is out of reach exactly where a fingertip's target lies farther from its finger's
    # MCP joint (which the abduction turns about the vertical through it) than the two links,
    # 0.05 + 0.04 (the ball at 5.6 and 6 cm turned by -10 deg: 0.0907 and 0.0932)
    c0 = {f"c{k}": conf.poses.contact(f"c{k}").position for k in (1, 2, 3)}
    mcp = {f"c{k}": conf.poses.limb(f"f{k}").joints[1].origin for k in (1, 2, 3)}
    p0 = conf.kinematics.object_point
    for row in rows:
        k = int(row["point"])
        rz = math.radians(-10 + 10 * (k % 3))
        turn = np.array([[math.cos(rz), -math.sin(rz), 0], [math.sin(rz), math.cos(rz), 0], [0, 0, 1]])
        p = np.array([0.0, 0.0, 0.04 + 0.004 * (k // 3)])
        reach = max(np.linalg.norm(p + turn @ (c - p0) - mcp[name]) for name, c in c0.items())
        assert (row["status"] == "ok") == (reach < 0.09), (k, reach)
        if row["status"] != "ok":
            continue
        assert (float(row["object.x"]), float(row["object.y"]), float(row["object.z"])) == pytest.approx((0.0, 0.0, p[2]), abs=1e-15)
        moved = conf.at([float(row[n]) for n in sw.structure.joint_names])
        for name, c in c0.items():
            assert np.allclose(moved.poses.contact(name).position, p + turn @ (c - p0), atol=1e-10)


def test_soft_finger_rows_equal_analyze():
    """The moment rows of soft fingers (three_finger_soft.yaml): one finger's knuckle turned,
    the third finger solved, the others held."""
    conf = manipcli.load(SPECS / "three_finger_soft.yaml")
    sw = Sweep(
        load_file(str(SPECS / "three_finger_soft.yaml")), [Vary("f1_mcp", 69.5, 72.0, 6)],
        solve=["f3_abd", "f3_mcp", "f3_pip"],
    )
    assert assert_rows_equal_analyze_at(conf, sw) == 6


# --- a quadruped stance (Solo12) --------------------------------------------------------------------


def solo12() -> Path:
    pytest.importorskip("yourdfpy", reason="reading URDF files needs yourdfpy (the extra urdf)")
    try:
        share = importlib.metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("the package example-robot-data is not installed")
    path = Path(str(share)) / "example-robot-data" / "robots" / "solo_description" / "robots" / "solo12.urdf"
    if not path.is_file():
        pytest.skip("example-robot-data has no solo12.urdf")
    return path


LEGS = ("FL", "FR", "HL", "HR")


def stance(urdf: Path) -> dict:
    """Solo12 standing on its four feet, written in the trunk's frame: the legs hang from the
    trunk (held, at 0.25 m), the ground is the object, touched by each foot at a hard-finger
    contact (the foot kept on its point of the ground, free to turn); the ground's reference
    point at the trunk's origin, so that raising the ground (``object.z``) lowers the trunk
    towards it, the relative motion being the same (docs/sweeps.md)."""
    legs = []
    for leg in LEGS:
        sign = 1.0 if leg[0] == "F" else -1.0
        legs.append(
            {
                "name": leg, "base": {"position": [0.0, 0.0, 0.25]},
                "urdf": {"file": str(urdf), "base_link": "base_link", "tip_link": f"{leg}_FOOT"},
                "q": {f"{leg}_HAA": 0.0, f"{leg}_HFE": 0.8 * sign, f"{leg}_KFE": -1.6 * sign},
            }
        )
    return {
        "name": "solo12-stance", "object": {"position": [0.0, 0.0, 0.25]}, "limbs": legs,
        "contacts": [
            {"name": f"{leg}_foot", "limb": leg, "link": f"{leg}_FOOT", "type": "hard_finger", "frame": "world", "normal": [0, 0, 1]}
            for leg in LEGS
        ],
    }


def test_quadruped_lowers_its_trunk_with_the_feet_kept():
    mech = stance(solo12())
    conf = manipcli.load(mech)
    feet0 = {leg: conf.poses.contact(f"{leg}_foot").position for leg in LEGS}
    sw = Sweep(load_data(mech), [Vary("object.z", 0.25, 0.29, 5)])
    assert sw.held == [] and len(sw.solved) == 12
    assert assert_rows_equal_analyze_at(conf, sw) == 5
    for row in rows_of(sw):
        rise = float(row["object.z"]) - 0.25
        moved = conf.at([float(row[n]) for n in sw.structure.joint_names])
        for leg in LEGS:  # each foot on its point of the ground: the ground rose by `rise`, no slip
            assert np.allclose(moved.poses.contact(f"{leg}_foot").position, feet0[leg] + [0, 0, rise], atol=1e-10)
        # the stance is symmetric: each leg's knee bends alike, front and hind mirrored
        knees = [float(row[f"{leg}_KFE"]) for leg in LEGS]
        assert knees[0] == pytest.approx(knees[1], abs=1e-9) and knees[2] == pytest.approx(-knees[0], abs=1e-9)


# --- the five-bar's task-space sweep against its closed form ----------------------------------------


def circles(c1: np.ndarray, r1: float, c2: np.ndarray, r2: float) -> tuple[np.ndarray, np.ndarray] | None:
    """The two intersections of two circles, ordered by the side of the line c1 -> c2 (None:
    they do not meet)."""
    d = c2 - c1
    D = np.linalg.norm(d)
    a = (r1**2 - r2**2 + D**2) / (2 * D)
    if r1**2 - a**2 < 0:
        return None
    h = math.sqrt(r1**2 - a**2)
    mid = c1 + a * d / D
    perp = np.array([-d[1], d[0]]) / D
    return mid + h * perp, mid - h * perp


def side(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    u, v = b - a, c - a
    return float(np.sign(u[0] * v[1] - u[1] * v[0]))


def test_fivebar_task_space_sweep_matches_its_inverse_kinematics():
    """``--vary object.x --vary object.y`` of fivebar_a.yaml (the object: the coupler j2-j3, p a
    point of it): the coupler's turn is solved (two degrees of freedom, fixed by x and y). By
    hand: j2 lies on the circle of radius a1 about A's base and on the circle of radius
    |j2 - p| about p (on the file's side); the coupler's turn then places j3, and j4 lies on
    the circles of radius a5 about B's base and a4 about j3 (the file's elbow)."""
    path = SPECS / "fivebar_a.yaml"
    conf = manipcli.load(path)
    q0 = conf.joint_values
    a1, a5, a4 = 1.092033, 1.362410, 1.215022
    A, B = np.array([0.0, 0.0]), np.array([2.0, 0.0])
    p0 = conf.kinematics.object_point[:2]
    J2_0 = A + a1 * np.array([math.cos(q0["j1"]), math.sin(q0["j1"])])
    J4_0 = B + a5 * np.array([math.cos(q0["j5"]), math.sin(q0["j5"])])
    J3_0 = J4_0 + a4 * np.array([math.cos(q0["j5"] + q0["j4"]), math.sin(q0["j5"] + q0["j4"])])
    side_2, side_4 = side(A, p0, J2_0), side(B, J3_0, J4_0)
    r2, r3 = J2_0 - p0, J3_0 - p0
    out = CliRunner().invoke(app, ["sweep", str(path), "--vary", "object.x=1.40:1.56:5", "--vary", "object.y=0.56:0.80:7"])
    assert out.exit_code == 0, out.output
    rows = list(csv.DictReader(io.StringIO(out.stdout)))
    statuses = []
    for k, row in enumerate(rows):
        p = np.array([1.40 + 0.04 * (k // 7), 0.56 + 0.04 * (k % 7)])
        meet = circles(A, a1, p, float(np.linalg.norm(r2)))
        if meet is not None:
            j2 = meet[0] if side(A, p, meet[0]) == side_2 else meet[1]
            turn = math.atan2(r2[0] * (j2 - p)[1] - r2[1] * (j2 - p)[0], float(r2 @ (j2 - p)))
            rot = np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]])
            j3 = p + rot @ r3
            meet = circles(B, a5, j3, a4)
        # closed exactly where the closed form has a solution (the corner x = 1.56, y = 0.80
        # lies beyond the workspace's edge)
        assert (row["status"] == "ok") == (meet is not None), k
        statuses.append(row["status"])
        if meet is None:
            continue
        assert (float(row["object.x"]), float(row["object.y"])) == pytest.approx(tuple(p), abs=1e-15)
        j4 = meet[0] if side(B, j3, meet[0]) == side_4 else meet[1]
        want_j1 = math.atan2(j2[1], j2[0])
        want_j5 = math.atan2(j4[1] - B[1], j4[0] - B[0])
        want_j4 = math.atan2(j3[1] - j4[1], j3[0] - j4[0]) - want_j5
        got = {n: float(row[n]) for n in ("j1", "j2", "j3", "j4", "j5")}
        for name, want in (("j1", want_j1), ("j5", want_j5), ("j4", want_j4)):
            assert np.exp(1j * got[name]) == pytest.approx(np.exp(1j * want), abs=1e-9), (name, row["point"])
        # the passive pins: each limb's last frame turns with the coupler
        assert np.exp(1j * (got["j1"] + got["j2"])) == pytest.approx(np.exp(1j * (q0["j1"] + q0["j2"] + turn)), abs=1e-9)
        total = got["j5"] + got["j4"] + got["j3"]
        assert np.exp(1j * total) == pytest.approx(np.exp(1j * (q0["j5"] + q0["j4"] + q0["j3"] + turn)), abs=1e-9)
    assert statuses.count("ok") == 34


# --- what a sweep cannot do, said -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--vary", "object.x=1.5:1.6:2", "--vary", "object.y=0.6:0.7:2", "--vary", "j1=0.5:0.6:2"], "over-determines the chains"),
        (["--vary", "object.z=0:1:2"], "no object component 'object.z'"),
        (["--vary", "object.x=1.5:1.6:2", "--vary", "object.x=1.5:1.6:2"], "varied twice"),
        (["--vary", "j1=0.5:0.6:2", "--solve", "object.rz"], "the object's pose is solved already"),
        (["--vary", "object.x=1.5:1.6:2", "--solve", "object.x"], "cannot be solved as well"),
    ],
)
def test_task_space_choices_that_do_not_fit_are_usage_errors(args, message):
    out = CliRunner().invoke(app, ["sweep", str(SPECS / "fivebar_a.yaml"), *args])
    assert out.exit_code == 2, out.output
    assert message in out.stderr and "Traceback" not in out.output


def test_a_spatial_rotation_is_solved_or_fixed_whole():
    with pytest.raises(VaryError, match="as a whole"):
        Sweep(load_file(str(SPECS / "three_finger_hard.yaml")), [Vary("object.z", 0.05, 0.06, 2)], solve=["object.rx"])


def test_a_contact_without_its_frame_cannot_be_closed():
    """The closure says which contact and what would close it (the loader refuses a point
    contact without a normal, so the structure is built without one here)."""
    from manipcli.closure import require_bilateral
    from manipcli.errors import AnalysisError

    st = manipcli.load(two_finger("point")).kinematics.structure
    broken = st._replace(contacts=[st.contacts[0]._replace(z=None), st.contacts[1]])
    with pytest.raises(AnalysisError, match="contact 'cL' .point. as sticking: it lacks a normal") as err:
        require_bilateral(broken)
    assert "spherical" in str(err.value)


@pytest.mark.parametrize(("spec", "joint"), [("fivebar_a.yaml", "j1"), ("three_finger_hard.yaml", "f1_mcp")])
def test_the_pose_rates_that_decide_what_is_held_are_the_object_s(spec, joint):
    """The rows of ``N`` by which a task-space sweep decides which components it can hold give
    the reference point's velocity: against the finite difference of ``Configuration.at``
    along a motion of ``N`` that moves ``joint`` and no other actuated joint."""
    from manipcli.assembly import assemble
    from manipcli.sweep.grid import motions
    from manipcli.sweep.task import object_rows

    m = manipcli.load(SPECS / spec)
    st = m.kinematics.structure
    asm = assemble(m.kinematics)
    base, _, _ = motions(asm, m.mechanism.weight_matrices(), 1e-9)
    N = np.asarray(base.bases["N"])
    order = [int(j) for j in np.nonzero(st.actuated)[0]] + [int(j) for j in np.nonzero(~st.actuated)[0]]
    act = [i for i, j in enumerate(order) if st.actuated[j]]
    target = np.zeros(len(act))
    target[order.index(st.joint_names.index(joint))] = 1.0
    c = np.linalg.lstsq(N[act], target, rcond=None)[0]
    qdot = np.zeros(len(st.joint_names))
    qdot[order] = N[: len(st.joint_names)] @ c
    h = 1e-6
    unit = np.where(st.prismatic, 1.0, st.angle_scale)
    moved = m.at(list((st.q0 + h * qdot) / unit))
    k = 2 if st.planar else 3
    rate = (moved.kinematics.object_point - st.p0)[:k] / h
    assert np.allclose((object_rows(base, asm, st.planar) @ c)[:k], rate, atol=1e-5 * max(1.0, np.abs(rate).max()))


def test_a_point_out_of_reach_keeps_its_task_space_coordinates():
    """As a joint sweep's varied joints, the varied coordinates of the object stay in the rows
    of the points that did not close (here beyond the fingers' reach: see above), in every
    format; the closure's last iterate does not."""
    path = str(SPECS / "three_finger_hard.yaml")
    args = ["sweep", path, "--vary", "object.z=0.052:0.06:3", "--vary", "object.rz=-10:-10:1"]
    out = CliRunner().invoke(app, args)
    rows = list(csv.DictReader(io.StringIO(out.stdout)))
    assert [r["status"] for r in rows] == ["ok", "unreachable", "unreachable"]
    assert [(r["object.x"], r["object.y"], r["object.z"], r["f1_mcp"]) for r in rows[1:]] == [("", "", "0.056", ""), ("", "", "0.06", "")]
    out = CliRunner().invoke(app, [*args, "--format", "jsonl"])
    import json

    last = json.loads(out.stdout.splitlines()[-1])
    assert last["object"] == [None, None, 0.06] and last["joints"]["f1_mcp"] is None


def test_the_header_says_which_components_were_solved():
    import json

    from manipcli.sweep import read_sweep

    out = CliRunner().invoke(app, ["sweep", str(SPECS / "fivebar_a.yaml"), "--vary", "object.x=1.5:1.5:1", "--vary", "object.y=0.7:0.7:1", "-f", "json"])
    doc = json.loads(out.stdout)
    assert doc["object_solved"] == ["object.rz"] and doc["held"] == [] and doc["solved"] == ["j1", "j5"]
    plain = CliRunner().invoke(app, ["sweep", str(SPECS / "fivebar_a.yaml"), "--vary", "j1=0.5:0.6:2", "-f", "json"])
    assert "object_solved" not in json.loads(plain.stdout)  # a joint sweep's header is as it was
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "s.json"
        path.write_text(out.stdout)
        assert len(list(read_sweep(path).rows)) == 1


@pytest.mark.parametrize("frame", ["link", "world"])
def test_the_moved_file_is_the_moved_mechanism(frame):
    """``Configuration.at``'s model (``.mechanism``, what a user would save as a file) carries
    the sticking contacts' normals as its kinematics do, for normals given in the fingertip's
    frame (tests/mechanisms.two_finger_point_grasp) and in the world (three_finger_hard.yaml)."""
    import mechanisms as M

    if frame == "link":
        m = manipcli.load(M.two_finger_point_grasp())
        moved = m.at({"l1": 1.15}, solve=["r1"])
    else:
        m = manipcli.load(SPECS / "three_finger_hard.yaml")
        moved = m.at({"f1_mcp": 61.0, "f1_pip": -48.0, "f1_abd": -64.0}, solve=["f2_abd", "f2_mcp", "f2_pip", "f3_abd", "f3_mcp", "f3_pip"])
    again = manipcli.load(moved.mechanism)
    # the contacts' world frames (the normal, whether the type's rows use it or not)
    assert np.allclose(again.kinematics.frames.z, moved.kinematics.frames.z, atol=1e-12)
    assert np.allclose(again.kinematics.frames.points, moved.kinematics.frames.points, atol=1e-12)
    a, b = manipcli.analyze(again), manipcli.analyze(moved)
    assert a.mobility == b.mobility
    for name in INDEX_NAMES:
        x, y = a[name].eigenvalues, b[name].eigenvalues
        assert (x is None) == (y is None), name
        if x is not None:
            assert np.allclose(x, y, rtol=1e-10, atol=0), name
