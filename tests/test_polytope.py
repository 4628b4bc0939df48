"""Velocity and force polytopes of the actuator limits (``manipcli.polytope``).

The references are written here without the module: pycapacity's polytopes of a serial arm's
task Jacobian (computed from ``mechanisms.chain``), closed forms of a planar 2R, 1R and a
parallelogram, linear programs of the definitions over the constraint assembled in
``mechanisms.reference_constraint``, and the kinematic and force ellipsoids of the same
constraint, which bracket the polytopes.

Conventions (docs/conventions.md): ``J_a q_a' + J_p q_p' = G^T u``; statics ``w = G t``,
``tau_a = -J_a^T t``. For a serial arm welded to the object with ``p`` at the tip, ``G = I`` and
``u = J q'`` with ``J`` the task Jacobian, so ``V = J [qd_min, qd_max]`` (pycapacity's
``velocity_polytope(J, qd_max, qd_min)``) and ``W = {w : -J^T w in [tau_min, tau_max]}``, which is
pycapacity's ``force_polytope(J, -tau_min, -tau_max)`` (its ``tau = J^T f``).
"""

from __future__ import annotations

import doctest
import math
import warnings

import numpy as np
import pytest
import scipy.linalg
from numpy.testing import assert_allclose
from scipy.optimize import linprog

import manipcli
from manipcli import polytope
from manipcli.errors import AnalysisError

import mechanisms as M
from conftest import spec_file

with warnings.catch_warnings():  # pycapacity imports numpy.matlib
    warnings.simplefilter("ignore", PendingDeprecationWarning)
    pyc = pytest.importorskip("pycapacity.robot")


# --- references --------------------------------------------------------------------------------


def task_jacobian(mech: M.Mech) -> np.ndarray:
    """The object twist at ``p`` per joint rate of a serial arm (one limb, every joint revolute)."""
    limb = mech["limbs"][0]
    _, axes = M.chain(mech, limb)
    p = M.vec3(mech["object"]["position"])
    cols = [np.r_[np.cross(z, p - o), z] for o, z, _ in axes]
    J = np.array(cols).T
    return J[[0, 1, 5]] if mech.get("planar") else J


def same_points(X: np.ndarray, Y: np.ndarray, rtol: float = 1e-9) -> None:
    """``X`` and ``Y`` (k, d) are the same set of points, in any order."""
    scale = max(1.0, float(np.abs(Y).max()))
    assert len(X) == len(Y), (len(X), len(Y))
    dist = np.linalg.norm(X[:, None, :] - Y[None, :, :], axis=2)
    assert dist.min(axis=1).max() <= rtol * scale
    assert dist.min(axis=0).max() <= rtol * scale


def definition_lp(mech: M.Mech, kind: str, lo, hi, c, *, presolve: bool = True) -> tuple[int, float]:
    """``max c . u`` over the velocity polytope's definition (variables ``q', u``) or ``max c . w``
    over the force polytope's (variables the contact forces ``t``): linprog's status and optimum.
    HiGHS's presolve reports some unbounded programs as infeasible, and without it some
    infeasible ones end in numerical difficulties: feasibility is asked with ``c = 0``,
    unboundedness without presolve."""
    Cq, Cu, act = M.reference_constraint(mech)  # [Cq Cu] = M [J -G^T]: w = -Cu^T t, tau_a = -Cq_a^T t
    free = (None, None)
    if kind == "velocity":
        q, d = Cq.shape[1], Cu.shape[1]
        limits = iter(zip(lo, hi, strict=True))
        bounds = [next(limits) if a else free for a in act] + [free] * d
        res = linprog(np.r_[np.zeros(q), -np.asarray(c)], A_eq=np.hstack([Cq, Cu]), b_eq=np.zeros(len(Cq)),
                      bounds=bounds, method="highs", options={"presolve": presolve})
    else:
        tau = -Cq[:, act].T
        res = linprog(Cu @ np.asarray(c), A_ub=np.vstack([tau, -tau]), b_ub=np.r_[hi, -np.asarray(lo)],
                      A_eq=Cq[:, ~act].T, b_eq=np.zeros(int((~act).sum())), bounds=[free] * len(Cq), method="highs",
                      options={"presolve": presolve})
    return res.status, (-res.fun if res.status == 0 else math.nan)


def ellipsoid(mech: M.Mech, kind: str, limit) -> tuple[np.ndarray, np.ndarray]:
    """The kinematic (force) ellipsoid of the weight ``diag(1 / limit^2)``: ``M`` with support
    ``sqrt(c^T M c)`` for ``c`` orthogonal to the indeterminate twists (structural wrenches),
    and an orthonormal basis of those, from null spaces of the reference constraint."""
    Cq, Cu, act = M.reference_constraint(mech)
    if kind == "velocity":
        N = scipy.linalg.null_space(np.hstack([Cq, Cu]))
        effort, task = N[: Cq.shape[1]][act], N[Cq.shape[1] :]
    else:
        T = scipy.linalg.null_space(Cq[:, ~act].T) if (~act).any() else np.eye(len(Cq))
        effort, task = -Cq[:, act].T @ T, -Cu.T @ T
    W = np.diag(1.0 / np.asarray(limit) ** 2)
    if not effort.shape[1]:  # no motion (no equilibrium force) at all
        return np.zeros((task.shape[0],) * 2), np.zeros((task.shape[0], 0))
    free = scipy.linalg.null_space(effort) if effort.size else np.eye(task.shape[1])
    U, s, _ = np.linalg.svd(task @ free, full_matrices=False)
    unbounded = U[:, s > 1e-9 * max(1.0, np.linalg.norm(task, 2))]
    lam, V = np.linalg.eigh(effort.T @ W @ effort)
    keep = lam > 1e-10 * lam.max()
    Qpinv = V[:, keep] @ np.diag(1.0 / lam[keep]) @ V[:, keep].T
    return task @ Qpinv @ task.T, unbounded


def random_limits(rng: np.random.Generator, k: int, *, exclude_zero: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Ranges containing 0 (asymmetric), each excluding 0 with probability ``exclude_zero``."""
    lo, hi = -rng.uniform(0.3, 2.0, k), rng.uniform(0.3, 2.0, k)
    for i in np.nonzero(rng.random(k) < exclude_zero)[0]:
        a, b = sorted(rng.uniform(0.1, 2.0, 2))
        lo[i], hi[i] = (a, b + 0.2) if rng.random() < 0.5 else (-b - 0.2, -a)
    return lo, hi


def random_direction(rng: np.random.Generator, P: polytope.Polytope, d: int) -> np.ndarray:
    c = rng.normal(size=d)
    c -= P.unbounded.T @ (P.unbounded @ c)
    return c / np.linalg.norm(c)


def planar_3r(rng: np.random.Generator) -> M.Mech:
    while True:
        mech = M.planar_arm(rng.uniform(0.3, 1.2, 3), rng.uniform(-2.5, 2.5, 3))
        if np.linalg.cond(task_jacobian(mech)) < 1e3:
            return mech


def spatial_6r(rng: np.random.Generator) -> M.Mech:
    """A random 6R arm (standard DH) welded (``complete``) to the object, ``p`` at the tip."""
    while True:
        joints = [
            {"name": f"q{i + 1}", "type": "revolute", "actuated": True, "theta": float(th), "d": float(d),
             "a": float(a), "alpha": float(al)}
            for i, (th, d, a, al) in enumerate(
                zip(rng.uniform(-3, 3, 6), rng.uniform(-0.4, 0.4, 6), rng.uniform(0.1, 0.8, 6), rng.uniform(-2, 2, 6),
                    strict=True)
            )
        ]
        limb = {"name": "arm", "joints": joints}
        tip = M.chain({}, limb)[0][-1][:3, 3]
        mech = M.plain({"name": "6r", "object": {"position": tip}, "limbs": [limb],
                        "contacts": [{"name": "weld", "limb": "arm", "type": "complete"}]})
        if np.linalg.cond(task_jacobian(mech)) < 1e3:
            return mech


def test_the_docstring_examples_run():
    runner = doctest.DocTestRunner()
    for test in doctest.DocTestFinder().find(polytope, "manipcli.polytope"):
        runner.run(test, out=lambda _: None)
    assert runner.summarize(verbose=False) == (0, 7)  # image_polytope's 4, shadow's 3


# --- serial arms against pycapacity --------------------------------------------------------------


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("arm", ["planar_3r", "spatial_6r"])
def test_serial_arm_polytopes_are_pycapacitys(arm, seed):
    rng = np.random.default_rng(seed)
    mech = planar_3r(rng) if arm == "planar_3r" else spatial_6r(rng)
    J = task_jacobian(mech)
    n = J.shape[1]
    asm = manipcli.matrices(mech)
    lo, hi = random_limits(rng, n)
    V = polytope.velocity_polytope(asm, lo, hi)
    same_points(V.vertices, pyc.velocity_polytope(J, hi, lo).vertices.T)
    assert V.dimension == J.shape[0] and V.unbounded.shape == (0, J.shape[0]) and V.notes == []
    assert V.volume == pytest.approx(abs(np.linalg.det(J)) * np.prod(hi - lo), rel=1e-9)
    W = polytope.force_polytope(asm, lo, hi)
    # pycapacity enumerates the force vertices by linear programs, to about 1e-7; the box's
    # image J^-T (-box) is exact
    same_points(W.vertices, pyc.force_polytope(J, -lo, -hi).vertices.T, rtol=1e-6)
    box = np.array(np.meshgrid(*zip(lo, hi, strict=True))).reshape(n, -1).T
    same_points(W.vertices, np.linalg.solve(J.T, -box.T).T)
    assert W.volume == pytest.approx(np.prod(hi - lo) / abs(np.linalg.det(J)), rel=1e-9)
    # inscribed radii: V = {u : lo <= J^-1 u <= hi}, W = {w : -hi <= J^T w <= -lo}
    s = 2 if arm == "planar_3r" else 3
    for P, rows, bound in ((V, np.linalg.inv(J), np.minimum(hi, -lo)), (W, J.T, np.minimum(hi, -lo))):
        for name, idx in (("translation", slice(0, s)), ("rotation", slice(s, None))):
            expected = np.min(bound / np.linalg.norm(rows[:, idx], axis=1))
            assert P.inscribed_radius[name] == pytest.approx(expected, rel=1e-9), name
        assert set(P.inscribed_radius) == {"translation", "rotation"}


# --- closed forms --------------------------------------------------------------------------------


def jacobian_2r(L1: float, L2: float, q1: float, q2: float) -> np.ndarray:
    s1, c1, s12, c12 = math.sin(q1), math.cos(q1), math.sin(q1 + q2), math.cos(q1 + q2)
    return np.array([[-L1 * s1 - L2 * s12, -L2 * s12], [L1 * c1 + L2 * c12, L2 * c12]])


def corners(*half) -> np.ndarray:
    return np.array([[a, b] for a in (-half[0], half[0]) for b in (-half[1], half[1])])


@pytest.mark.parametrize(("q1", "q2"), [(0.35, 1.3), (-1.0, 2.4), (2.0, -0.5)])
def test_planar_2r_parallelograms(q1, q2):
    """A hard finger at the tip of a planar 2R, ``p`` at the tip: the contact passes ``fx, fy``
    and no moment, so ``G = [I2; 0]`` (about the tip ``rho = 0``) and every wrench has
    ``mz = 0``: the force polytope is the parallelogram ``J^-T [+-1, +-1]`` in the plane
    ``mz = 0``, flat (2-D in the 3-D wrench space) and bounded, since ``ker J^T = 0``; no pure
    moment is balanced, so its rotation radius is 0. The twist's ``wz`` is free (the object
    spins about the finger): the velocity polytope is unbounded along ``wz`` and its bounded
    part the parallelogram ``J [+-qd1, +-qd2]`` in ``(vx, vy)``."""
    J = jacobian_2r(1.1, 0.7, q1, q2)
    asm = manipcli.matrices(M.planar_2r(1.1, 0.7, q1, q2))
    qd = np.array([0.8, 1.7])
    V = polytope.velocity_polytope(asm, -qd, qd)
    same_points(V.vertices, np.c_[corners(*qd) @ J.T, np.zeros(4)])
    assert_allclose(np.abs(V.unbounded), [[0.0, 0.0, 1.0]], atol=1e-12)
    assert V.dimension == 2 and V.volume == pytest.approx(4 * qd.prod() * abs(np.linalg.det(J)), rel=1e-10)
    assert V.inscribed_radius["translation"] == pytest.approx(np.min(qd / np.linalg.norm(np.linalg.inv(J), axis=1)))
    assert V.inscribed_radius["rotation"] == math.inf
    W = polytope.force_polytope(asm, -1.0, 1.0)
    same_points(W.vertices, np.c_[corners(1.0, 1.0) @ np.linalg.inv(J), np.zeros(4)])
    assert W.unbounded.shape == (0, 3) and W.dimension == 2
    assert W.volume == pytest.approx(4 / abs(np.linalg.det(J)), rel=1e-10)
    assert any(n.startswith("flat: 2-dimensional in a 3-dimensional") for n in W.notes)
    assert W.inscribed_radius["translation"] == pytest.approx(np.min(1 / np.linalg.norm(J, axis=0)))
    assert W.inscribed_radius["rotation"] == 0.0
    assert_allclose(W.halfspaces[:, 2], 0.0, atol=1e-12)  # facet normals in the plane mz = 0


def test_one_actuator_gives_a_segment_and_a_slab():
    """A 1R arm welded to the object, ``p`` at the tip: ``u = J q'`` with ``J = (-L s, L c, 1)``.
    V is the segment ``J [lo, hi]`` (flat in 3-D); W is ``{w : lo <= -J . w <= hi}``, a slab:
    unbounded along the plane ``J . w = 0`` and the segment ``-J [lo, hi] / |J|^2`` across it."""
    L, th = 0.8, 0.4
    J = np.array([-L * math.sin(th), L * math.cos(th), 1.0])
    asm = manipcli.matrices(M.planar_arm([L], [th]))
    V = polytope.velocity_polytope(asm, -0.5, 1.5)
    same_points(V.vertices, np.outer([-0.5, 1.5], J))
    assert V.dimension == 1 and V.volume == pytest.approx(2.0 * np.linalg.norm(J))
    assert "flat: 1-dimensional (a segment) in a 3-dimensional subspace" in V.notes
    assert V.inscribed_radius == {"translation": 0.0, "rotation": 0.0}
    W = polytope.force_polytope(asm, -0.5, 1.5)
    same_points(W.vertices, -np.outer([-0.5, 1.5], J) / (J @ J))
    assert_allclose(W.unbounded @ J, 0.0, atol=1e-12)
    assert W.unbounded.shape == (2, 3) and W.dimension == 1
    assert_allclose(W.unbounded @ W.unbounded.T, np.eye(2), atol=1e-12)
    # -J . w <= 1.5 and J . w <= 0.5: a pure force up to 0.5 / L, a pure moment up to 0.5
    assert W.inscribed_radius["translation"] == pytest.approx(0.5 / L)
    assert W.inscribed_radius["rotation"] == pytest.approx(0.5)
    assert polytope.support(W, W.unbounded[0]) == math.inf


@pytest.mark.parametrize(
    ("limits", "segment"),
    [
        (([-1.0, -0.5], [2.0, 3.0]), (-0.5, 2.0)),
        (([0.5, 1.0], [2.0, 3.0]), (1.0, 2.0)),  # 0 outside
        (([0.0, -1.0], [1.0, 0.0]), (0.0, 0.0)),  # one point
        (([0.5, 2.0], [1.0, 3.0]), None),  # empty
    ],
)
def test_coupled_actuators_of_a_parallelogram(limits, segment):
    """Two actuated cranks of a parallelogram turn together (``q1' = q2'``): ``B`` has rank 1 of 2
    and the coupler translates by ``L q' (-sin a, cos a, 0)`` with ``q'`` in the intersection of
    the two ranges: a segment, a point where they touch, nothing where they miss."""
    mech = M.parallelogram(2, length=0.8, angle=math.pi / 3)
    for limb in mech["limbs"]:
        limb["joints"][0]["actuated"] = True
    direction = 0.8 * np.array([-math.sin(math.pi / 3), math.cos(math.pi / 3), 0.0])
    V = polytope.velocity_polytope(manipcli.matrices(mech), *limits)
    assert "the actuated rates are coupled (rank 1 of 2)" in V.notes
    if segment is None:
        assert V.dimension == -1 and V.vertices.shape == (0, 3) and V.volume == 0.0
        assert any(n.startswith("empty") for n in V.notes)
        assert polytope.support(V, [1.0, 0.0, 0.0]) == -math.inf
        return
    expected = np.unique(np.outer(segment, direction), axis=0)
    same_points(V.vertices, expected)
    assert V.dimension == len(expected) - 1
    assert V.volume == pytest.approx((segment[1] - segment[0]) * 0.8)
    if segment[0] >= 0:  # 0 outside, or the polytope the point 0: no ball in it
        assert V.inscribed_radius == {"translation": 0.0, "rotation": 0.0}
        assert any(n.startswith("0 is outside") if segment[0] > 0 else "(a point)" in n for n in V.notes)


def test_limits_meeting_in_a_flat_set_of_the_constraint_space():
    """``B`` of rank 3 with 4 rows whose limits leave only a face of the cube: ``x1 + x2 >= 2``
    forces ``x1 = x2 = 1`` (a segment along ``x3``); ``x1 >= 1`` leaves the square ``x1 = 1``."""
    B = np.vstack([np.eye(3), [1.0, 1.0, 0.0]])
    P = polytope.image_polytope(np.eye(3), B, [0, 0, 0, 2], [1, 1, 1, 3])
    same_points(P.vertices, np.array([[1.0, 1.0, 0.0], [1.0, 1.0, 1.0]]))
    assert P.dimension == 1 and P.volume == pytest.approx(1.0)
    assert "the limits meet in a 1-dimensional set only (of 3 dimensions)" in P.notes
    B = np.vstack([np.eye(3), [1.0, 0.0, 0.0]])
    P = polytope.image_polytope(2.0 * np.eye(3), B, [0, 0, 0, 1], [1, 1, 1, 2])
    same_points(P.vertices, np.array([[2.0, a, b] for a in (0, 2) for b in (0, 2)]))
    assert P.dimension == 2 and P.volume == pytest.approx(4.0)
    assert_allclose(np.abs(P.halfspaces[:, 0]), 0.0, atol=1e-12)


def test_limits_of_nothing_leave_every_direction_unbounded():
    """``B = 0``: every ``x`` meets the limits if they contain 0 (``P`` is the whole image of
    ``A``, bounded part the point 0) and none otherwise."""
    P = polytope.image_polytope(np.eye(2), np.zeros((1, 2)), -1.0, 1.0)
    assert P.unbounded.shape == (2, 2) and P.dimension == 0 and P.volume == 0.0
    assert_allclose(P.vertices, [[0.0, 0.0]])
    assert P.inscribed_radius == {"all": math.inf}
    assert polytope.support(P, [1.0, 0.0]) == math.inf
    E = polytope.image_polytope(np.eye(2), np.zeros((1, 2)), 0.5, 1.0)
    assert E.dimension == -1 and E.vertices.shape == (0, 2) and E.unbounded.shape == (0, 2)


@pytest.mark.parametrize(("low", "note"), [(0.2, "0 is outside"), (0.0, "0 is on the boundary")])
def test_a_range_without_0_inside_has_inscribed_radius_0(low, note):
    rng = np.random.default_rng(5)
    mech = planar_3r(rng)
    J = task_jacobian(mech)
    lo, hi = np.array([low, -1.0, -1.0]), np.array([1.0, 1.0, 1.0])
    V = polytope.velocity_polytope(manipcli.matrices(mech), lo, hi)
    assert V.inscribed_radius == {"translation": 0.0, "rotation": 0.0}
    assert any(n.startswith(note) for n in V.notes)
    same_points(V.vertices, pyc.velocity_polytope(J, hi, lo).vertices.T)


def test_limits_are_checked():
    asm = manipcli.matrices(M.planar_2r(1.1, 0.7, 0.35, 1.3))
    with pytest.raises(AnalysisError, match="qd_min <= qd_max"):
        polytope.velocity_polytope(asm, [1.0, -1.0], [0.5, 1.0])
    with pytest.raises(AnalysisError, match="need 2 values"):
        polytope.force_polytope(asm, [-1.0, -1.0, -1.0], 1.0)
    with pytest.raises(AnalysisError, match="finite"):
        polytope.force_polytope(asm, -1.0, [1.0, math.inf])


# --- the definitions, by linear programs -----------------------------------------------------


def mechanisms_with_passive_joints() -> list[tuple[str, M.Mech]]:
    cases = [(f"fivebar_{c}", M.fivebar(c)) for c in "abc"]
    cases.append(("stewart.yaml", M.spec_data(M.SPECS / "stewart.yaml")))
    cases.append(("stewart", M.stewart()))
    cases.append(("parallelogram3", M.parallelogram(3)))
    cases.append(("two_fingers", M.two_finger_point_grasp(passive_tip=True)))
    cases += [(f"random{i}", m) for i, m in enumerate(M.random_mechanism_set(14, seed=11))]
    return cases


CASES = mechanisms_with_passive_joints()


def check_consistent(P: polytope.Polytope, d: int) -> None:
    """Vertices satisfy every halfspace, each facet holds ``dimension`` of them, ``unbounded`` is
    orthonormal and orthogonal to the vertices and facet normals."""
    scale = max(1.0, float(np.abs(P.vertices).max()))
    slack = P.halfspaces[:, -1][None, :] - P.vertices @ P.halfspaces[:, :d].T
    assert (slack >= -1e-9 * scale).all()
    assert ((np.abs(slack) <= 1e-8 * scale).sum(axis=0) >= max(P.dimension, 1)).all()
    assert len(P.halfspaces) >= (P.dimension + 1 if P.dimension >= 1 else 0)
    assert_allclose(P.unbounded @ P.unbounded.T, np.eye(len(P.unbounded)), atol=1e-10)
    assert_allclose(P.vertices @ P.unbounded.T, 0.0, atol=1e-9 * scale)
    assert_allclose(P.halfspaces[:, :d] @ P.unbounded.T, 0.0, atol=1e-9)


@pytest.mark.parametrize("kind", ["velocity", "force"])
@pytest.mark.parametrize(("name", "mech"), CASES, ids=[n for n, _ in CASES])
def test_support_is_the_optimum_of_the_definitions_lp(name, mech, kind):
    rng = np.random.default_rng([sum(map(ord, name)), kind == "force"])
    asm = manipcli.matrices(mech)
    k, d = asm.J_a.shape[1], asm.d
    lo, hi = random_limits(rng, k, exclude_zero=0.3)
    P = (polytope.velocity_polytope if kind == "velocity" else polytope.force_polytope)(asm, lo, hi)
    assert definition_lp(mech, kind, lo, hi, np.zeros(d))[0] == (2 if P.dimension < 0 else 0)  # (in)feasible
    if P.dimension < 0:
        return
    check_consistent(P, d)
    scale = max(1.0, float(np.abs(P.vertices).max()))
    for _ in range(6 if len(P.unbounded) < d else 0):
        c = random_direction(rng, P, d)
        status, value = definition_lp(mech, kind, lo, hi, c)
        assert status == 0, (status, P.notes)
        assert polytope.support(P, c) == pytest.approx(value, rel=1e-7, abs=1e-8 * scale)
    for e in P.unbounded:
        assert definition_lp(mech, kind, lo, hi, e, presolve=False)[0] == 3
        assert definition_lp(mech, kind, lo, hi, -e, presolve=False)[0] == 3


@pytest.mark.parametrize("kind", ["velocity", "force"])
@pytest.mark.parametrize(("name", "mech"), CASES, ids=[n for n, _ in CASES])
def test_ellipsoids_bracket_the_polytopes(name, mech, kind):
    """With symmetric limits ``l`` and the weight ``diag(1 / l^2)`` the unit ball of the weight
    lies in the box, and the box in ``sqrt(n_a)`` times the ball: ``h_E <= h_P <= sqrt(n_a) h_E``
    for the ellipsoid ``E`` of the same constraint, in directions orthogonal to ``unbounded``,
    whose span is the ellipsoid's (indeterminate twists, structural wrenches)."""
    rng = np.random.default_rng(sum(map(ord, name)))
    asm = manipcli.matrices(mech)
    k, d = asm.J_a.shape[1], asm.d
    limit = rng.uniform(0.3, 2.0, k)
    P = (polytope.velocity_polytope if kind == "velocity" else polytope.force_polytope)(asm, -limit, limit)
    Mq, unbounded = ellipsoid(mech, kind, limit)
    assert_allclose(P.unbounded.T @ P.unbounded, unbounded @ unbounded.T, atol=1e-8)
    for _ in range(6 if len(P.unbounded) < d else 0):
        c = random_direction(rng, P, d)
        h_E, h_P = math.sqrt(max(c @ Mq @ c, 0.0)), polytope.support(P, c)
        assert h_E <= h_P * (1 + 1e-9) + 1e-12
        assert h_P <= math.sqrt(k) * h_E * (1 + 1e-9) + 1e-12


def stored_limits(mech: M.Mech, key: str) -> tuple[np.ndarray, np.ndarray]:
    """The limits ``key`` of the actuated joints of a file's data, in file order, in radians (a
    revolute speed limit of a file in degrees is converted), read from the data directly."""
    scale = M.angle_scale(mech)
    lo, hi = [], []
    for limb in mech["limbs"]:
        for j in limb["joints"]:
            if j.get("actuated"):
                v = j[key]
                a, b = (-v, v) if not isinstance(v, list) else v
                unit = scale if key == "velocity_limit" and j["type"] == "revolute" else 1.0
                lo.append(a * unit)
                hi.append(b * unit)
    return np.array(lo, dtype=float), np.array(hi, dtype=float)


STORED = sorted(p for p in (M.SPECS.parent / "golden").glob("*.json") if "velocity_polytope" in p.read_text())


@pytest.mark.parametrize("kind", ["velocity", "force"])
@pytest.mark.parametrize("golden", STORED, ids=[p.stem for p in STORED])
def test_every_stored_polytope_is_the_optimum_of_the_definitions_lp(golden, kind):
    """The golden files' polytopes, read back as stored, against the linear program of the
    definition on the constraint assembled from scratch (``mechanisms.reference_constraint``):
    the support over the stored vertices in random directions orthogonal to the stored unbounded
    ones, and unboundedness along those."""
    import json

    stored = json.loads(golden.read_text())[f"{kind}_polytope"]
    mech = M.read_spec(spec_file(golden.stem))
    lo, hi = stored_limits(mech, "velocity_limit" if kind == "velocity" else "torque_limit")
    V, U = np.array(stored["vertices"]), np.array(stored["unbounded"]).reshape(-1, len(stored["task_labels"]))
    rng = np.random.default_rng(sum(map(ord, golden.stem)))
    scale = max(1.0, float(np.abs(V).max()))
    for _ in range(4 if len(U) < V.shape[1] else 0):
        c = rng.normal(size=V.shape[1])
        c -= U.T @ (U @ c)
        status, value = definition_lp(mech, kind, lo, hi, c)
        assert status == 0
        assert float((V @ c).max()) == pytest.approx(value, rel=1e-7, abs=1e-8 * scale)
    for e in U:
        assert definition_lp(mech, kind, lo, hi, e, presolve=False)[0] == 3
