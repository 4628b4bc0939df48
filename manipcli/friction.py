"""Friction cones, force closure, grasp quality and the loads a grasp or mechanism can bear.

A contact with ``friction: mu`` bears a force ``f`` (what the limb applies to the object, the
contact's rows of ``t``, ``w = G t``) with a non-negative normal component ``f_n = z . f`` (``z``
the contact normal, pointing into the object) and a tangential part ``|f_t| <= mu f_n``; a
``soft_finger`` with ``torsional_friction: mu_t`` a moment about its normal ``|m_n| <= mu_t f_n``
(the linear model); ``point`` is unilateral and frictionless (``mu = 0``). A contact without
friction data stays bilateral: its rows are free. The cones are linearised by their edges
(:func:`cone_edges`): ``t = E lam + F s``, ``lam >= 0`` the edge coordinates (each edge has a
unit normal component, so a contact's normal force is the sum of its coordinates) and ``s`` the
free rows. Planar cones have their two edges exactly; spatial ones ``m`` edges on the circle of
radius ``mu`` (an inscribed pyramid: what holds with it holds with the exact cone).

- Force closure (Murray, Li, Sastry 1994, ch. 5): ``G [E F]`` has rank ``d`` and an internal force
  ``G t = 0`` lies strictly inside the cones. The margin is the largest ``delta`` with every
  edge coordinate ``>= delta`` when the coordinates average 1 (``sum lam = m``): 1 when the
  internal force loads every edge evenly, 0 on the boundary (:func:`closure_lp`).
- Mechanism force closure: force closure with an internal force strictly inside the cones that
  also leaves the passive joints unloaded (``J_p^T t = 0``), its actuator torques ``tau_a =
  -J_a^T t`` within the torque limits (they matter only when a limit's range does not hold 0
  inside it: an internal force can be scaled down); the rank on that subspace is said in a note.
- Ferrari-Canny epsilon: the radius of the largest ball about the origin inside the convex hull
  of the edge wrenches ``G e`` (moments divided by ``torque_scale``; a free row counts as the two
  edges +-1), and the hull's volume (:func:`grasp_quality`).
- A load: the external wrench ``w`` on the object at ``p`` is balanced by ``G t = -w`` with
  ``J_p^T t = 0`` and ``t`` in the cones (:func:`bear_load`).

``docs/closure.md`` has the definitions, the conventions and the limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

DEFAULT_CONE_EDGES = 8
"""The edges of a spatial cone's pyramid unless told (``--cone-edges``)."""
MIN_CONE_EDGES, MAX_CONE_EDGES = 3, 64
"""The bounds of ``--cone-edges`` (a planar cone has its two edges whatever is asked)."""
MAX_HULL_POINTS = 2048
"""The most edge wrenches whose convex hull is taken for epsilon (beyond: not computed, said so)."""
LOAD_SQUEEZE = 2.0
"""The load's contact forces keep their total normal force within this factor of the least that bears it."""
MAX_SUM_POINTS = 3000
"""The most support points (the product of the limbs' vertex counts) of a spatial wrench
polytope summed limb by limb (:func:`wrench_polytope`): past it, its hull's memory is refused."""
MARGIN_TOL = 1e-9
"""A margin at most this counts as zero (no force strictly inside the cones)."""

FRICTION_TYPES = ("point", "hard_finger", "soft_finger")
"""The contact types that take friction data."""


class OptionError(ValueError):
    """A friction option out of its range: ``option`` (``cone_edges``, ``torque_scale``, ``load``) and why."""

    def __init__(self, option: str, message: str):
        super().__init__(message)
        self.option = option


@dataclass(frozen=True)
class ContactCone:
    """One contact's friction data in the world: its name, type, ``mu`` (None: bilateral, no
    friction data), ``mu_t`` (None: the torsional moment is free), unit normal ``z`` (into the
    object), point, and its rows of ``t`` (force rows, moment rows)."""

    name: str
    kind: str
    mu: float | None
    mu_t: float | None
    z: np.ndarray
    point: np.ndarray
    force_rows: tuple[int, ...]
    moment_rows: tuple[int, ...]

    @property
    def unilateral(self) -> bool:
        return self.mu is not None


@dataclass(frozen=True)
class Cones:
    """The linearised cones of every contact: ``E`` (t, m) the edges (columns), ``owner`` (m,)
    the contact of each edge, ``F`` (t, f) the free rows (unit columns), ``edges`` the count of a
    spatial cone's pyramid."""

    E: np.ndarray
    owner: np.ndarray
    F: np.ndarray
    contacts: tuple[ContactCone, ...]
    edges: int


def tangents(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit ``x, y`` across a unit normal ``z`` (3,), ``(x, y, z)`` right-handed: the same pair as
    the selectors' (:func:`manipcli.selectors.normal_pairs`)."""
    from .selectors import normal_pairs

    x, y = normal_pairs(np.asarray(z, dtype=float)[None])
    return x[0], y[0]


def cone_edges(contacts: list[ContactCone], t: int, planar: bool, edges: int = DEFAULT_CONE_EDGES) -> Cones:
    """The edges of the linearised cones in the space of ``t`` (each with unit normal component).

    Planar: ``n +- mu e`` (``e`` the in-plane tangent), exact. Spatial: ``z + mu (cos a_k x +
    sin a_k y)``, ``a_k = 2 pi k / edges``, ``x, y`` of :func:`tangents`; a soft finger with
    ``mu_t`` doubles them with the torsional moment ``+- mu_t``. ``mu = 0``: the one edge ``z``.
    """
    cols: list[np.ndarray] = []
    owner: list[int] = []
    free: list[int] = []
    for i, c in enumerate(contacts):
        if c.mu is None:
            free += [*c.force_rows, *c.moment_rows]
            continue
        if c.kind == "point":  # its one row is the normal force
            e = np.zeros(t)
            e[c.force_rows[0]] = 1.0
            cols.append(e)
            owner.append(i)
            free += list(c.moment_rows)
            continue
        z = c.z / np.linalg.norm(c.z)
        if planar:
            n = z[:2] / np.linalg.norm(z[:2])
            tang = np.array([-n[1], n[0]])
            forces = [n] if c.mu == 0 else [n + c.mu * tang, n - c.mu * tang]
        else:
            x, y = tangents(z)
            if c.mu == 0:
                forces = [z]
            else:
                a = 2 * np.pi * np.arange(edges) / edges
                forces = [z + c.mu * (math.cos(ak) * x + math.sin(ak) * y) for ak in a]
        torsion: list[float | None] = [None]
        if c.moment_rows:
            torsion = [c.mu_t, -c.mu_t] if c.mu_t is not None and c.mu_t > 0 else ([0.0] if c.mu_t == 0 else [None])
            if torsion == [None]:
                free += list(c.moment_rows)
        for f in forces:
            for m in torsion:
                e = np.zeros(t)
                e[list(c.force_rows)] = f
                if m is not None and c.moment_rows:
                    e[c.moment_rows[0]] = m
                cols.append(e)
                owner.append(i)
    E = np.array(cols).T.reshape(t, len(cols))
    F = np.eye(t)[:, sorted(free)] if free else np.zeros((t, 0))
    return Cones(E, np.array(owner, dtype=int), F, tuple(contacts), edges)


def _rank(M: np.ndarray, tol: float) -> int:
    if M.size == 0:
        return 0
    s = np.linalg.svd(M, compute_uv=False)
    return int((s > tol * max(1.0, float(s[0]))).sum())


def _null(M: np.ndarray, tol: float) -> np.ndarray:
    """An orthonormal basis of ``ker M`` (columns)."""
    n = M.shape[1]
    if M.shape[0] == 0:
        return np.eye(n)
    _, s, Vt = np.linalg.svd(M)
    r = int((s > tol * max(1.0, float(s[0]) if s.size else 0.0)).sum())
    return Vt[r:].T


def wrench_scale(d: int, torque_scale: float) -> np.ndarray:
    """The factors of the task components that divide the moments by ``torque_scale``."""
    s = 2 if d == 3 else 3
    return np.concatenate([np.ones(s), np.full(d - s, 1.0 / torque_scale)])


def free_scale(cones: Cones, n_force_rows: int, torque_scale: float) -> np.ndarray:
    """The size of each free column: a unit force, or the moment ``torque_scale`` of a unit
    force (so that a free row, like an edge, carries a unit of force)."""
    rows = np.argmax(cones.F, axis=0) if cones.F.size else np.zeros(0, dtype=int)
    return np.where(rows < n_force_rows, 1.0, torque_scale)


@dataclass(frozen=True)
class ClosureLP:
    """The result of the margin LP: ``margin`` (0 when infeasible), the internal force ``t``, and
    whether the LP solved (``status`` 0) or why not."""

    margin: float
    t: np.ndarray | None
    status: int
    message: str


def closure_lp(
    G: np.ndarray, cones: Cones, *, extra: np.ndarray | None = None, torque: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
) -> ClosureLP:
    """The largest ``delta`` with ``G t = 0`` (and ``extra t = 0``: ``J_p^T``), ``t = E lam + F s``,
    every ``lam_k >= delta`` and ``sum lam = m`` (the coordinates average 1). ``torque``:
    ``(A, lo, hi)`` with ``lo <= A t <= hi`` (``A = -J_a^T``); then the sum is not fixed but
    bounded by ``m`` (the torques give the force its scale)."""
    from scipy.optimize import linprog

    E, F = cones.E, cones.F
    m, f = E.shape[1], F.shape[1]
    if m == 0:
        return ClosureLP(0.0, None, 2, "no contact is unilateral")
    rows = G if extra is None else np.vstack([G, extra])
    A_eq = np.hstack([rows @ E, rows @ F, np.zeros((rows.shape[0], 1))])
    b_eq = np.zeros(rows.shape[0])
    A_ub = np.hstack([-np.eye(m), np.zeros((m, f)), np.ones((m, 1))])  # delta - lam_k <= 0
    b_ub = np.zeros(m)
    total = np.concatenate([np.ones(m), np.zeros(f), [0.0]])
    if torque is None:
        A_eq = np.vstack([A_eq, total])
        b_eq = np.append(b_eq, float(m))
    else:
        A, lo, hi = torque
        AT = np.hstack([A @ E, A @ F, np.zeros((A.shape[0], 1))])
        A_ub = np.vstack([A_ub, total, AT, -AT])
        b_ub = np.concatenate([b_ub, [float(m)], hi, -lo])
    c = np.zeros(m + f + 1)
    c[-1] = -1.0
    bounds = [(0, None)] * m + [(None, None)] * f + [(None, 1.0)]
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs")
    if res.status != 0:
        return ClosureLP(0.0, None, int(res.status), str(res.message))
    x = res.x
    return ClosureLP(max(0.0, float(x[-1])), E @ x[:m] + F @ x[m:m + f], 0, "")


@dataclass(frozen=True)
class Quality:
    """Ferrari-Canny epsilon and the volume of the hull of the edge wrenches (None: not
    computed), the dimension the wrenches span, and notes in words."""

    epsilon: float | None
    volume: float | None
    span: int
    notes: tuple[str, ...] = ()


def edge_wrenches(G: np.ndarray, cones: Cones, n_force_rows: int, torque_scale: float) -> np.ndarray:
    """The wrenches (d, k) of every edge and of each free row both ways, moments divided by
    ``torque_scale``."""
    S = wrench_scale(G.shape[0], torque_scale)[:, None]
    Fs = cones.F * free_scale(cones, n_force_rows, torque_scale)
    return S * (G @ np.hstack([cones.E, Fs, -Fs]))


def grasp_quality(G: np.ndarray, cones: Cones, n_force_rows: int, torque_scale: float, tol: float = 1e-9) -> Quality:
    """Epsilon: the distance from the origin to the nearest facet of the convex hull of
    :func:`edge_wrenches` (0 when the origin is not strictly inside), and the hull's volume; a
    hull that is not full-dimensional has epsilon 0 and volume 0."""
    from scipy.spatial import ConvexHull

    W = edge_wrenches(G, cones, n_force_rows, torque_scale)
    d = W.shape[0]
    span = _rank(W, tol)
    if span < d:
        return Quality(0.0, 0.0, span, (f"the edge wrenches span {span} of the {d} dimensions of the wrench space: epsilon is 0",))
    points = np.unique(np.round(W.T, 12), axis=0)
    flat = _rank(points[1:] - points[0], tol) if len(points) > 1 else 0
    if flat < d:  # spanning, but too few points for a body: the origin is on its boundary at best
        return Quality(0.0, 0.0, span, (f"the hull of the {len(points)} edge wrenches is flat ({flat} of {d} dimensions): epsilon is 0",))
    if len(points) > MAX_HULL_POINTS:
        return Quality(None, None, span, (f"{len(points)} edge wrenches exceed the {MAX_HULL_POINTS} whose hull is taken",))
    try:
        hull = ConvexHull(points)
    except Exception as exc:  # noqa: BLE001 - qhull's errors on degenerate input, said in words
        return Quality(None, None, span, (f"the convex hull of the edge wrenches failed ({type(exc).__name__})",))
    offsets = -hull.equations[:, -1] / np.linalg.norm(hull.equations[:, :-1], axis=1)
    eps = float(offsets.min())
    notes: tuple[str, ...] = ()
    if eps <= tol * float(np.abs(points).max()):
        eps = 0.0
        notes = ("the origin is not strictly inside the hull of the edge wrenches: epsilon is 0",)
    return Quality(eps, float(hull.volume), span, notes)


@dataclass(frozen=True)
class Load:
    """A load's balance: ``feasible``; the contact forces ``t`` (None when not), the joint torques
    ``tau_a = -J_a^T t``, each unilateral contact's friction margin, the total normal force, the
    edge margin; or the constraint that fails (``failing``) and why (``reason``)."""

    feasible: bool
    t: np.ndarray | None = None
    torques: np.ndarray | None = None
    friction_margins: dict[str, float] = field(default_factory=dict)
    normal_force: float | None = None
    margin: float | None = None
    failing: str | None = None
    reason: str | None = None
    solver_message: str | None = None  # the LP's message when it failed other than by infeasibility


def friction_margin(c: ContactCone, t: np.ndarray, planar: bool, edges: int) -> float:
    """How far a contact's force is inside its linearised cone, scale-free: 1 along the normal,
    0 on the boundary, negative outside. Planar ``1 - |f_t| / (mu f_n)``; spatial ``1 -
    max_j u_j . f_t / (mu cos(pi/m) f_n)`` over the pyramid's faces ``u_j``; a soft finger with
    ``mu_t`` also ``1 - |m_n| / (mu_t f_n)``; a frictionless contact 1 when pressed, 0 when not."""
    z = c.z / np.linalg.norm(c.z)
    if c.kind == "point":
        fn = float(t[c.force_rows[0]])
        return 1.0 if fn > 0 else 0.0
    f = np.zeros(3)
    f[: len(c.force_rows)] = t[list(c.force_rows)]
    if planar:
        n = z[:2] / np.linalg.norm(z[:2])
        fn = float(f[:2] @ n)
        ft = abs(float(f[:2] @ np.array([-n[1], n[0]])))
        ratios = [ft / c.mu if c.mu else (0.0 if ft == 0 else math.inf)]
    else:
        fn = float(f @ z)
        x, y = tangents(z)
        tangential = np.array([f @ x, f @ y])
        if c.mu:
            a = 2 * np.pi * (np.arange(edges) + 0.5) / edges
            u = np.stack([np.cos(a), np.sin(a)], axis=1)
            ratios = [float((u @ tangential).max()) / (c.mu * math.cos(math.pi / edges))]
        else:
            ratios = [0.0 if np.linalg.norm(tangential) == 0 else math.inf]
        if c.moment_rows and c.mu_t is not None:
            mn = abs(float(t[c.moment_rows[0]]))
            ratios.append(mn / c.mu_t if c.mu_t else (0.0 if mn == 0 else math.inf))
    if fn <= 1e-12 * max(1.0, float(np.abs(t).max())):
        return 0.0  # an unloaded contact is at the apex of its cone
    return 1.0 - max(ratios) / fn


def _lp(c, A_ub, b_ub, A_eq, b_eq, bounds) -> Any:
    from scipy.optimize import linprog

    return linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs")


def bear_load(
    G: np.ndarray, J_a: np.ndarray, J_p: np.ndarray, cones: Cones, w: np.ndarray, *, planar: bool,
    torque_limits: tuple[np.ndarray, np.ndarray] | None = None, tol: float = 1e-9,
) -> Load:
    """The contact forces that bear the external wrench ``w`` (on the object, at ``p``).

    ``G t = -w``, ``J_p^T t = 0``, ``t = E lam + F s``, ``lam >= 0``, and ``lo <= -J_a^T t <= hi``
    with ``torque_limits``. First the least total normal force ``N* = min sum lam``; then the
    largest ``delta`` with every ``lam_k >= delta`` and ``sum lam <= LOAD_SQUEEZE N*``. Infeasible:
    the first of (the range of ``G``, the passive joints, the cones, the torque limits) that
    cannot be met, in that order.
    """
    E, F = cones.E, cones.F
    m, f = E.shape[1], F.shape[1]
    w = np.asarray(w, dtype=float)
    eq_rows = np.vstack([G, J_p.T])
    b_eq = np.concatenate([-w, np.zeros(J_p.shape[1])])
    A_t = -J_a.T
    torque_rows = np.zeros((0, m + f))
    torque_b = np.zeros(0)
    if torque_limits is not None:
        lo, hi = torque_limits
        T = np.hstack([A_t @ E, A_t @ F])
        torque_rows = np.vstack([T, -T])
        torque_b = np.concatenate([hi, -lo])
    A_eq = np.hstack([eq_rows @ E, eq_rows @ F])
    cost = np.concatenate([np.ones(m), np.zeros(f)])
    bounds = [(0, None)] * m + [(None, None)] * f
    res = _lp(cost, torque_rows if len(torque_b) else None, torque_b if len(torque_b) else None, A_eq, b_eq, bounds)
    if res.status != 0:
        if res.status != 2:  # not infeasible: the solver gave up (numerical trouble, a limit of its own)
            return _unsolved(res)
        return _diagnose(G, J_p, cones, w, A_t, torque_limits)
    N = float(res.fun)
    x = res.x
    delta = 0.0
    if m and tol * max(1.0, float(np.abs(w).max())) < N:
        # the largest delta: maximise delta over (lam, s, delta)
        A2_eq = np.hstack([A_eq, np.zeros((A_eq.shape[0], 1))])
        A2_ub = np.vstack([
            np.hstack([-np.eye(m), np.zeros((m, f)), np.ones((m, 1))]),
            np.concatenate([np.ones(m), np.zeros(f), [0.0]])[None],
        ])
        b2_ub = np.concatenate([np.zeros(m), [LOAD_SQUEEZE * N]])
        if len(torque_b):
            A2_ub = np.vstack([A2_ub, np.hstack([torque_rows, np.zeros((len(torque_b), 1))])])
            b2_ub = np.concatenate([b2_ub, torque_b])
        c2 = np.zeros(m + f + 1)
        c2[-1] = -1.0
        res2 = _lp(c2, A2_ub, b2_ub, A2_eq, b_eq, [*bounds, (None, None)])
        if res2.status == 0:
            x = res2.x[:-1]
            delta = max(0.0, float(res2.x[-1]))
    t = E @ x[:m] + F @ x[m:]
    margins = {
        c.name: friction_margin(c, t, planar, cones.edges) for c in cones.contacts if c.unilateral
    }
    return Load(True, t, A_t @ t, margins, float(x[:m].sum()), delta)


def wrench_polytope(
    G: np.ndarray, J_a: np.ndarray, J_p: np.ndarray, cones: Cones, torque_limits: tuple[np.ndarray, np.ndarray], *,
    planar: bool, tol: float = 1e-9, max_work: int | None = None,
) -> Any:
    """The loads the mechanism bears within its friction cones and torque limits, a
    :class:`~manipcli.polytope.Polytope` in the wrench components at ``p``.

    ``W = {w : G t = -w, J_p^T t = 0, t = E lam + F s, lam >= 0, lo <= -J_a^T t <= hi}`` (``w``
    the external wrench on the object, as a load; ``tau_a = -J_a^T t``). It is the image of a
    polyhedron, computed as :func:`manipcli.polytope.image_polytope` computes one, on ``x = (lam, s)`` in
    ``ker J_p^T [E F]``: ``A = -G [E F]``, the limited quantities ``lam`` (``[0, lam_max]``) and
    the torques (``[lo, hi]``), where ``lam_max`` is the largest ``lam_k`` of the polyhedron (a
    linear program: the bound changes nothing of ``W``). Free rows of ``t`` that no torque sees
    make ``W`` unbounded along their wrenches (``unbounded``). A cone edge that grows without
    bound within the limits (forces that load no actuator: a singular or braced configuration)
    makes ``W`` a polyhedral cone, not a polytope plus a subspace: refused in words
    (:class:`~manipcli.polytope.PolytopeNotComputed`).
    """
    from .polytope import PolytopeNotComputed, _Budget, _image, image_polytope

    E, F = cones.E, cones.F
    m = E.shape[1]
    X = np.hstack([E, F])
    n = X.shape[1]
    lo, hi = (np.asarray(v, dtype=float) for v in torque_limits)
    if J_p.shape[1]:
        scale_p = 1.0 / max(1.0, float(np.abs(J_p).max()))
        N = _null(scale_p * J_p.T @ X, tol)
    else:
        N = np.eye(n)
    if N.shape[1] == 0:
        raise PolytopeNotComputed("no contact force leaves the passive joints unloaded: the mechanism bears only the zero load")
    T = -J_a.T @ X @ N  # the torques of x = N z
    L = np.eye(n)[:m] @ N  # the cone coordinates lam of x = N z
    lam_max = np.zeros(m)
    A_ub = np.vstack([T, -T, -L])
    b_ub = np.concatenate([hi, -lo, np.zeros(m)])
    for k in range(m):
        res = _lp(-L[k], A_ub, b_ub, None, None, [(None, None)] * N.shape[1])
        if res.status == 3:
            raise PolytopeNotComputed(
                f"the cone of contact {cones.contacts[int(cones.owner[k])].name!r} bears forces without bound within the torque "
                "limits (they load no actuator): the loads borne form a cone, not a polytope")
        if res.status != 0:
            raise PolytopeNotComputed(f"the bound of a cone coordinate failed: {_first_line(res.message)}")
        lam_max[k] = max(0.0, -float(res.fun))
    B = np.vstack([L, T])
    words = ("wrenches the free contact rows bear with no actuator torque", "the cone coordinates and the actuator torques")
    budget = _Budget(max_work, None)
    split = _limbs_of(G, J_a, J_p, X, m, lam_max, lo, hi, tol)
    if split is not None and not planar:
        # a spatial sum's hull grows with the product of the limbs' vertex counts (memory):
        # bounded before it starts
        counts = [len(image_polytope(*limb, tol=tol, max_work=max_work).vertices) for limb in split[1]() if limb[0].shape[1]]
        if math.prod(counts) > MAX_SUM_POINTS:
            raise PolytopeNotComputed(
                f"the Minkowski sum of {len(counts)} limbs' loads ({' x '.join(map(str, counts))} vertices) exceeds the limit "
                f"of {MAX_SUM_POINTS:,} support points in 6 dimensions (fewer cone edges: --cone-edges)")
    out = _image(-G @ X @ N, B, np.concatenate([np.zeros(m), lo]), np.concatenate([lam_max, hi]), tol,
                 2 if planar else 3, words, budget, split)
    budget.finish()
    return out


def _limbs_of(G, J_a, J_p, X, m, lam_max, lo, hi, tol):
    """The limbs of :func:`wrench_polytope` (the blocks of rows of ``t`` that share no joint, each
    with its cone coordinates, free rows and joints), whose polytopes sum to it, as the force
    polytope's (:func:`manipcli.polytope.force_polytope`); None when there is one, or when a
    column of ``[E F]`` spans two."""
    from .polytope import _blocks

    blocks, idle = _blocks(J_a, J_p)
    if len(blocks) + len(idle) < 2:
        return None
    cols = [np.flatnonzero(np.abs(X[rows]).sum(axis=0) > 0) for rows, _, _ in blocks]
    if sum(len(c) for c in cols) != len({int(j) for c in cols for j in c}):
        return None
    d = G.shape[0]

    def limbs():
        for (rows, act, pas), c in zip(blocks, cols, strict=True):
            Xi = X[np.ix_(rows, c)]
            if len(pas):
                Jp_i = J_p[np.ix_(rows, pas)]
                Ni = _null(Jp_i.T @ Xi / max(1.0, float(np.abs(Jp_i).max())), tol)
            else:
                Ni = np.eye(len(c))
            edges = c < m
            Li = np.eye(len(c))[edges] @ Ni
            Ti = -J_a[np.ix_(rows, act)].T @ Xi @ Ni
            yield (-G[:, rows] @ Xi @ Ni, np.vstack([Li, Ti]), np.concatenate([np.zeros(int(edges.sum())), lo[act]]),
                   np.concatenate([lam_max[c[edges]], hi[act]]))
        for j in idle:  # an actuator that bears no contact force: its torque is 0
            yield np.zeros((d, 0)), np.zeros((1, 0)), lo[[j]], hi[[j]]

    return ("minkowski sum", limbs)


def _first_line(message: object) -> str:
    return str(message).strip().splitlines()[0] if str(message).strip() else "no message"


def _unsolved(res: Any) -> Load:
    """A load whose linear program failed other than by being infeasible: neither borne nor
    refused, said so (``failing`` ``solver``, and the ``closure_solver`` warning)."""
    message = _first_line(res.message)
    return Load(False, failing="solver", reason=f"the linear program did not solve ({message}): not known whether it is borne",
                solver_message=message)


def _diagnose(G, J_p, cones: Cones, w, A_t, torque_limits) -> Load:
    """Which constraint makes a load impossible: the first whose addition makes the LP infeasible
    (or the solver's failure, when one of these LPs fails other than by being infeasible)."""
    t_n = G.shape[1]
    free = [(None, None)] * t_n

    def solve(rows: np.ndarray, b: np.ndarray) -> Any:
        return _lp(np.zeros(t_n), None, None, rows, b, free)

    res = solve(G, -w)
    if res.status not in (0, 2):
        return _unsolved(res)
    if res.status != 0:
        return Load(False, failing="range", reason="the contacts cannot exert this wrench on the object (it is outside the range of G)")
    if J_p.shape[1]:
        res = solve(np.vstack([G, J_p.T]), np.concatenate([-w, np.zeros(J_p.shape[1])]))
        if res.status not in (0, 2):
            return _unsolved(res)
        if res.status != 0:
            return Load(False, failing="passive_joints", reason="no contact forces balance it with the passive joints unloaded")
    E, F = cones.E, cones.F
    m, f = E.shape[1], F.shape[1]
    rows = np.vstack([G, J_p.T])
    res = _lp(np.zeros(m + f), None, None, np.hstack([rows @ E, rows @ F]),
              np.concatenate([-w, np.zeros(J_p.shape[1])]), [(0, None)] * m + [(None, None)] * f)
    if res.status not in (0, 2):
        return _unsolved(res)
    if res.status != 0:
        unloaded = " with the passive joints unloaded" if J_p.shape[1] else ""
        return Load(False, failing="friction_cones", reason=f"no contact forces inside the friction cones balance it{unloaded}")
    return Load(False, failing="torque_limits", reason="the contact forces that bear it need torques beyond the actuators' limits")


# --- the analysis of an assembly ------------------------------------------------------------------


@dataclass(frozen=True)
class Closure:
    """The closure analysis of one configuration (``docs/closure.md``): the JSON's ``closure``."""

    force_closure: bool
    margin: float
    mechanism_force_closure: bool
    mechanism_margin: float
    epsilon: float | None
    torque_scale: float
    cone_edges: int
    gws_volume: float | None
    rank: int
    d: int
    notes: tuple[str, ...]
    load: Load | None = None
    load_wrench: np.ndarray | None = None
    #: the linear programs that failed other than as infeasible: (which, solver's message)
    trouble: tuple[tuple[str, str], ...] = ()


def contact_cones(mech: Any, kin: Any, asm: Any) -> list[ContactCone]:
    """Each contact's friction data and rows of ``t`` (from the assembly's row labels)."""
    rows: dict[str, tuple[list[int], list[int]]] = {c.name: ([], []) for c in mech.contacts}
    for k, label in enumerate(asm.row_labels):
        name = label.rpartition(".")[0]
        rows[name][0 if k < asm.n_force_rows else 1].append(k)
    frames = {c.name: c for c in kin.contacts}
    out = []
    for c in mech.contacts:
        fr = frames[c.name]
        z = np.zeros(3) if fr.z is None else np.asarray(fr.z, dtype=float)
        mu = c.friction
        if c.type == "point" and (mu is not None or c.torsional_friction is not None):
            mu = 0.0 if mu is None else mu
        out.append(ContactCone(c.name, c.type, mu, c.torsional_friction, z, np.asarray(fr.point, dtype=float),
                               tuple(rows[c.name][0]), tuple(rows[c.name][1])))
    return out


def has_friction(mech: Any, keys: tuple[str, ...] = ("friction", "torsional_friction")) -> bool:
    """Whether some contact of the mechanism has friction data, one of ``keys`` (the JSON then has ``closure``)."""
    return any(getattr(c, key, None) is not None for c in mech.contacts for key in keys)


def default_torque_scale(asm: Any, cones: list[ContactCone]) -> float:
    """The largest distance from ``p`` to a contact point (1 when every contact is at ``p``)."""
    k = 2 if asm.planar else 3
    dist = [float(np.linalg.norm((c.point - asm.reference_point)[:k])) for c in cones]
    big = max(dist, default=0.0)
    return big if big > 0 and math.isfinite(big) else 1.0


def analyze_closure(
    mech: Any, kin: Any, asm: Any, *, edges: int = DEFAULT_CONE_EDGES, torque_scale: float | None = None,
    load: np.ndarray | None = None, torque_limits: tuple[np.ndarray, np.ndarray] | None = None, tol: float = 1e-9,
    cc: list[ContactCone] | None = None,
) -> Closure:
    """Force closure, its margin, mechanism force closure, epsilon and the hull volume of one
    configuration, and the balance of ``load`` (a wrench at ``p`` in task coordinates) if given.

    ``asm`` needs ``planar, G, J_a, J_p, n_force_rows, reference_point`` (an assembly, or
    :class:`PlainConstraint`); ``cc`` the contacts' cones (default: :func:`contact_cones`)."""
    if cc is None:
        cc = contact_cones(mech, kin, asm)
    cones = cone_edges(cc, asm.G.shape[1], asm.planar, edges)
    ell = default_torque_scale(asm, cc) if torque_scale is None else float(torque_scale)
    d = asm.G.shape[0]
    S = wrench_scale(d, ell)[:, None]
    Gs = S * asm.G  # moments in units of force (about p)
    notes: list[str] = []
    basis = np.hstack([cones.E, cones.F * free_scale(cones, asm.n_force_rows, ell)])
    rank = _rank(Gs @ basis, tol)
    grasp = closure_lp(Gs, cones)
    fc = rank == d and grasp.status == 0 and grasp.margin > MARGIN_TOL
    if rank < d:
        notes.append(f"the contacts' cones span {rank} of the {d} dimensions of the wrench space")
    # the mechanism: J_p^T t = 0, its rank on that subspace, the torque limits that exclude 0
    J_p, J_a = asm.J_p, asm.J_a
    if J_p.shape[1]:
        scale_p = 1.0 / max(1.0, float(np.abs(J_p).max()))
        extra = scale_p * J_p.T
        Nsub = _null(extra @ basis, tol)
        mrank = _rank(Gs @ basis @ Nsub, tol) if Nsub.size else 0
    else:
        extra, mrank = None, rank
    torque = None
    if torque_limits is not None:
        lo, hi = torque_limits
        if np.any(lo >= 0) or np.any(hi <= 0):
            torque = (-J_a.T, lo, hi)
    mech_lp = closure_lp(Gs, cones, extra=extra, torque=torque) if (extra is not None or torque is not None) else grasp
    # the grasp's force closure, squeezed by what drives it (the definition): the
    # restricted rank is said, not required (the passive joints may leave wrenches unresisted)
    mfc = fc and mech_lp.status == 0 and mech_lp.margin > MARGIN_TOL
    if fc and not mfc:
        notes.append("the grasp is force closure but no squeeze inside the cones leaves the passive joints unloaded "
                     "within the torque limits")
    if mrank < rank:
        notes.append(f"with the passive joints unloaded the contacts' forces span {mrank} of the {d} dimensions of the wrench space")
    trouble = tuple((what, lp.message) for what, lp in (("force closure", grasp), ("mechanism force closure", mech_lp))
                    if lp.status not in (0, 2))
    quality = grasp_quality(asm.G, cones, asm.n_force_rows, ell, tol)
    notes += quality.notes
    out_load = None
    if load is not None:
        out_load = bear_load(asm.G, J_a, J_p, cones, np.asarray(load, dtype=float), planar=asm.planar,
                             torque_limits=torque_limits, tol=tol)
    if out_load is not None and out_load.solver_message is not None:
        trouble += (("the load's balance", out_load.solver_message),)
    return Closure(fc, grasp.margin if rank == d else 0.0, mfc, mech_lp.margin if rank == d else 0.0,
                   quality.epsilon, ell, 2 if asm.planar else edges, quality.volume, rank, d, tuple(notes),
                   out_load, None if load is None else np.asarray(load, dtype=float), trouble)


def closure_dict(cl: Closure, mech: Any, asm: Any) -> dict[str, Any]:
    """The JSON's ``closure``."""
    out: dict[str, Any] = {
        "force_closure": cl.force_closure,
        "margin": cl.margin,
        "mechanism_force_closure": cl.mechanism_force_closure,
        "mechanism_margin": cl.mechanism_margin,
        "epsilon": cl.epsilon,
        "torque_scale": cl.torque_scale,
        "cone_edges": cl.cone_edges,
        "gws_volume": cl.gws_volume,
        "wrench_rank": cl.rank,
        "notes": list(cl.notes),
    }
    if cl.load is not None:
        ld = cl.load
        assert cl.load_wrench is not None
        load: dict[str, Any] = {"wrench": [float(v) for v in cl.load_wrench], "task_labels": list(asm.wrench_labels),
                                "feasible": ld.feasible}
        if ld.feasible and ld.t is not None and ld.torques is not None:
            rows: dict[str, list[float]] = {}
            for k, label in enumerate(asm.row_labels):
                rows.setdefault(label.rpartition(".")[0], []).append(_zeroed(float(ld.t[k]), ld.t))
            load["contact_forces"] = {c.name: rows.get(c.name, []) for c in mech.contacts}
            load["friction_margins"] = {k: _zeroed(v, np.ones(1)) for k, v in ld.friction_margins.items()}
            load["joint_torques"] = {n: _zeroed(float(v), ld.torques) for n, v in zip(asm.actuated_names, ld.torques, strict=True)}
            load["total_normal_force"] = ld.normal_force
            load["margin"] = ld.margin
        else:
            load.update(contact_forces=None, friction_margins=None, joint_torques=None, failing=ld.failing, reason=ld.reason)
        out["load"] = load
    return out


def _zeroed(x: float, of: np.ndarray, rel: float = 1e-10) -> float:
    """``x``, or 0 when it is round-off against the largest entry of ``of``."""
    big = float(np.abs(of).max()) if of.size else 0.0
    return 0.0 if abs(x) <= rel * max(big, 1e-300) else x


class PlainConstraint(NamedTuple):
    """What :func:`analyze_closure` reads of an assembly, for a point of a sweep."""

    planar: bool
    G: np.ndarray  # (d, t), about the reference point
    J_a: np.ndarray
    J_p: np.ndarray
    n_force_rows: int
    reference_point: np.ndarray


@dataclass(frozen=True)
class SweepClosure:
    """What a sweep needs to measure the closure at its points (small, picklable): the file's
    contacts' cones (their points and normals replaced at each point), the edges, the torque
    limits."""

    cones: tuple[ContactCone, ...]
    edges: int = DEFAULT_CONE_EDGES
    torque_limits: tuple[np.ndarray, np.ndarray] | None = None

    def measures(self, planar: bool, n_force_rows: int, Z: np.ndarray, points: np.ndarray, J_a: np.ndarray,
                 J_p: np.ndarray, G_p: np.ndarray, P: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        """``(force_closure, epsilon, margin)`` at each point of a stack, shape (b, 3) (NaN where
        it failed): the normals ``Z`` and points (b, n, 3), the matrices ``J_a, J_p`` and ``G_p``
        (about the reference points ``P``)."""
        from dataclasses import replace

        out = np.full((len(P), 3), np.nan)
        for i in range(len(P)):
            cc = [replace(c, z=np.asarray(Z[i, k], dtype=float), point=np.asarray(points[i, k], dtype=float))
                  for k, c in enumerate(self.cones)]
            plain = PlainConstraint(planar, G_p[i], J_a[i], J_p[i], n_force_rows, np.asarray(P[i], dtype=float))
            try:
                cl = analyze_closure(None, None, plain, edges=self.edges, torque_limits=self.torque_limits, tol=tol, cc=cc)
            except Exception:  # noqa: BLE001 - no point's closure stops a sweep; its cells stay empty
                continue
            out[i] = (1.0 if cl.force_closure else 0.0, np.nan if cl.epsilon is None else cl.epsilon, cl.margin)
        return out


def sweep_closure(mech: Any, kin: Any, asm: Any, torque_limits: tuple[np.ndarray, np.ndarray] | None) -> SweepClosure | None:
    """The closure a sweep measures at its points, when some contact has friction data; else None."""
    if not has_friction(mech):
        return None
    return SweepClosure(tuple(contact_cones(mech, kin, asm)), DEFAULT_CONE_EDGES, torque_limits)
