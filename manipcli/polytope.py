"""Velocity and force polytopes of the actuator limits, for closed chains with passive joints.

Both are images ``P = {A x : lo <= B x <= hi}`` of a box of actuator limits: the velocity
polytope with ``x`` the coordinates of a rigid-body motion ``[q_a'; q_p'; u']`` in a basis of
``N = ker [J_a J_p -G^T]`` (``B`` its actuated rates, ``A`` its object twist), the force polytope
with ``x`` the coordinates of an equilibrium contact force ``t`` in a basis of ``T = ker J_p^T``
(``B`` the actuator torques ``tau_a = -J_a^T t``, ``A`` the wrench ``w = G t``). Motions with
``B x = 0`` cost no actuator effort, so ``P`` is unbounded along ``A ker B``; the rest, its
projection on the complement of those directions, is a bounded polytope of its own dimension.

The algorithm follows the structure (``docs/polytopes.md``, "Algorithms and limits"):

- ``B`` of full row rank: a zonotope, its facets by hyperplane shifting from the subsets of its
  generators, its vertices from the facets' sign patterns, its volume from the determinants of
  the full subsets (:func:`_zonotope`), exact and without the ``2^k`` corners of the box;
- ``B`` coupled but the map ``x -> A x`` one-to-one on the limited coordinates: the halfspaces
  are the limits themselves, the vertices their intersection (``method="halfspaces"``);
- otherwise a projection. Limbs that share only the object split it exactly: the velocity
  polytope is the intersection of the limbs' (``"intersection"``), the force polytope their
  Minkowski sum (a zonotope when every limb's is one, else an exact hull grown from support
  points, ``"minkowski sum"``). A single coupled limb falls back to the vertices of the limited
  set (``"vertex enumeration"``).

The work of each stage is estimated before it starts (:data:`MAX_WORK`); past the limit the
polytope is refused with :class:`PolytopeNotComputed`. scipy does the geometry (``linprog``,
``HalfspaceIntersection``, ``ConvexHull``); it is imported when a polytope is computed, and its
failures become :class:`PolytopeNotComputed` with a reason in words.

References
----------
A. Bicchi, D. Prattichizzo, ICRA 1998, eqs. (2) and (12); ``docs/conventions.md`` for the signs.
P. McMullen, The maximum numbers of faces of a convex polytope, Mathematika 17 (1970).
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .assembly import Assembly
from .errors import AnalysisError
from .layout import Layout, matrices_layout, moved_reference
from .subspaces import decide

MAX_WORK = 2_000_000
"""The default limit of the estimated work of one polytope (``max_work=None``), in units of
:func:`estimate` (about a microsecond to a few of them each): past it the polytope is refused."""

CHUNK = 4096
"""Subsets of generators per vectorised step: each numpy call stays well below 0.5 s, so that a
signal handler (Ctrl-C, SIGTERM) acts between them, and ``progress`` is called after each."""

SAMPLES = 20000
"""Random directions whose support points start the hull of a Minkowski sum (:func:`_support_hull`)."""

PARALLEL = 1e-9
"""Two generators of a zonotope are parallel (merged into one) when the sine of their angle is at
most this; a generator lies in a facet when the cosine of its angle with the normal is at most
this; a subset of generators spans no hyperplane when its smallest singular value (unit columns)
is at most this."""


class PolytopeNotComputed(AnalysisError):
    """A polytope refused (its estimated work beyond the limit) or whose geometry failed; the
    message is one line in words, for a user."""


@dataclass(frozen=True)
class Polytope:
    """A polytope ``P = P_b + span(unbounded)``, ``P_b`` bounded and orthogonal to ``unbounded``.

    ``vertices`` (k, d) and ``halfspaces`` (h, d + 1), rows ``[a, b]`` meaning ``a . x <= b`` with
    ``a`` in the span of ``P_b``, describe ``P_b`` in task coordinates; ``unbounded`` (u, d) is an
    orthonormal basis of the directions along which ``P`` is unbounded; ``dimension`` is that of
    ``P_b``'s affine span (-1 when ``P`` is empty) and ``volume`` its measure in that dimension (a
    length for a segment, 0 for a point). ``inscribed_radius`` maps ``"translation"`` and
    ``"rotation"`` (the first 2 of 3 or 3 of 6 components, and the rest; ``"all"`` for another
    size) to the largest ``r`` such that every pure translation (rotation) of norm ``r`` lies in
    ``P``: ``min b / |a_T|`` over the facets, ``inf`` when those components all lie along
    ``unbounded``, 0 when 0 is on or outside the boundary or when some of them lie outside
    ``P``'s span (a flat polytope: a planar hard finger exerts no moment ``mz``, and a radius
    measured within the span alone would call the moment unlimited). ``notes`` says in words which
    degenerate cases occurred.

    ``approximation`` is None when the polytope is exact (every algorithm here is: the vertices
    are points of ``P`` and every halfspace supports it, to rounding); otherwise it would bound
    the Hausdorff distance, in task units (Euclidean norm of the task coordinates), between the
    reported and the true bounded part. ``method`` names the algorithm that computed it:
    ``"zonotope"``, ``"halfspaces"``, ``"intersection"``, ``"minkowski sum"`` or ``"vertex
    enumeration"`` (``docs/polytopes.md``).
    """

    vertices: np.ndarray
    halfspaces: np.ndarray
    unbounded: np.ndarray
    dimension: int
    volume: float
    inscribed_radius: dict[str, float]
    notes: list[str]
    approximation: float | None = None
    method: str = "vertex enumeration"


Progress = Callable[[int, int], None]


class _Budget:
    """The limit of work and the progress callback of one polytope."""

    def __init__(self, max_work: int | None, progress: Progress | None):
        self.limit = MAX_WORK if max_work is None else int(max_work)
        if self.limit < 1:
            raise AnalysisError(f"max_work must be a positive number of work units, got {max_work}")
        self.progress = progress
        self.done = 0
        self.total = 0
        self.pending = 0  # units of the current stage left to the facets (_from_halfspaces)

    def claim(self, work: int, what: str) -> None:
        """Accept the estimated ``work`` of the next stage, or refuse the polytope."""
        if work > self.limit:
            raise PolytopeNotComputed(
                f"{what}: estimated work {work:,} exceeds the limit {self.limit:,} "
                "(raise it with max_work, or see docs/polytopes.md)"
            )
        self.total += work

    def tick(self, work: int) -> None:
        self.done = min(self.done + int(work), self.total)
        if self.progress is not None:
            self.progress(self.done, max(self.total, 1))

    def half(self, work: int) -> None:
        """Count half of a stage's ``work`` done, and leave the rest to its facets."""
        self.tick(work // 2)
        self.pending = work - work // 2

    def finish(self) -> None:
        """The last report: everything claimed is done."""
        self.pending = 0
        self.tick(self.total)


def estimate(kind: str, n: int, e: int) -> int:
    """The work units of a stage, estimated before it starts: for ``"zonotope"`` with ``n``
    merged generators spanning ``e`` dimensions, the ``(e-1)``-subsets (each with up to ``2^e``
    vertex sign patterns) and the ``e``-subsets of the volume; for ``"halfspaces"`` with ``n``
    halfspaces in ``e`` dimensions, McMullen's upper bound on the number of vertices; for
    ``"sum"``, ``n`` is the product of the parts' vertex counts (a bound on the sum's); for
    ``"hull"``, the hull of ``n`` support points of a sum, every one a vertex: qhull's facets,
    time and memory grow with ``n`` and steeply with ``e`` (measured: 794 points in 6 dimensions
    make 80,000 facets in about 3 s, 4,434 points about 970,000 facets, 110 s and 1 GB)."""
    if kind == "zonotope":
        return math.comb(n, max(e - 1, 0)) * (1 + 2**e) + math.comb(n, e) + n
    if kind == "halfspaces":
        return max_vertices(n, e) + n
    if kind == "hull":
        return n if e <= 3 else n * 2 ** (e + 5)
    return n


def max_vertices(m: int, e: int) -> int:
    """McMullen's upper bound: the most vertices of an ``e``-polytope with ``m`` facets."""
    if e <= 0:
        return 1
    if e == 1:
        return 2
    up, down = (e + 1) // 2, e // 2
    return math.comb(max(m - up, 0), down) + math.comb(max(m - down - 1, 0), up - 1)


def image_polytope(
    A,
    B,
    lo,
    hi,
    *,
    tol: float = 1e-9,
    translational: int | None = None,
    max_work: int | None = None,
    progress: Progress | None = None,
) -> Polytope:
    """The polytope ``{A x : lo <= B x <= hi}``.

    Parameters
    ----------
    A : shape (d, m), the map to task coordinates.
    B : shape (k, m), the limited quantities; ``lo``, ``hi`` shape (k,) (or scalars), ``lo <= hi``.
    tol : relative tolerance of the rank decisions (of ``B``, of ``A ker B``, of the affine span of
        the vertices): singular values at or below ``tol * max(1, sigma_max)`` count as zero.
    translational : how many leading task components are translations (default 2 of 3, 3 of 6).
    max_work : the limit of the estimated work (:func:`estimate`), :data:`MAX_WORK` by default.
    progress : called with ``(done, total)`` work units as the work goes on.

    Raises
    ------
    PolytopeNotComputed
        When the estimated work exceeds ``max_work``, or the geometry fails numerically.

    Notes
    -----
    With ``B = U S V^T`` of rank ``r``, ``x = V_r z + K w``: ``P`` is unbounded along ``A K`` and its
    bounded part is the image of ``Z = {z : lo <= U_r S_r z <= hi}`` under ``C = (I - Q Q^T) A V_r``
    (``Q`` orthonormal on ``A K``). With ``r = k`` it is the zonotope ``C (U_r S_r)^-1 [lo, hi]``;
    with ``C`` one-to-one, the image of the halfspaces of ``Z``, whose vertices are found about
    its Chebyshev centre (``linprog``), in the affine span of ``Z`` when it is flat; otherwise
    the image of the vertices of ``Z``. The hull is taken in the coordinates of the affine span
    of the image (dimensions 0 and 1 by hand), so that a flat polytope has its own volume.

    Examples
    --------
    The square ``[-1, 1]^2`` stretched by 2 along ``y`` (area 8, inscribed radius 1); the square
    with ``|x + y| <= 1`` too, a hexagon (its corners ``(1, 1)`` and ``(-1, -1)`` cut, area 3):

    >>> P = image_polytope([[1.0, 0.0], [0.0, 2.0]], np.eye(2), -1.0, 1.0)
    >>> P.dimension, P.volume, P.inscribed_radius, len(P.vertices), P.method
    (2, 8.0, {'all': 1.0}, 4, 'zonotope')
    >>> P = image_polytope(np.eye(2), [[1, 0], [0, 1], [1, 1]], -1.0, [1.0, 1.0, 1.0])
    >>> len(P.vertices), round(P.volume, 12), P.notes, P.method
    (6, 3.0, ['the components of B x are coupled (rank 2 of 3)'], 'halfspaces')
    """
    A, B = np.atleast_2d(np.asarray(A, dtype=float)), np.atleast_2d(np.asarray(B, dtype=float))
    if A.ndim != 2 or B.ndim != 2 or B.shape[1] != A.shape[1]:
        raise AnalysisError(f"A and B need as many columns, got shapes {A.shape} and {B.shape}")
    lo_, hi_ = _limits(lo, hi, B.shape[0], "lo", "hi")
    words = ("the image of ker B", "the components of B x")
    budget = _Budget(max_work, progress)
    out = _image(A, B, lo_, hi_, tol, translational, words, budget)
    budget.finish()
    return out


def shadow(P: Polytope, keep, *, tol: float = 1e-9, translational: int | None = None) -> Polytope:
    """The shadow of ``P`` on the task coordinates ``keep`` (indices of ``P``'s components):
    ``S P`` for ``S`` the rows of the identity that select them (the meaning of a velocity
    polytope under ``--task``: the kept components of the twists the actuators can produce,
    the others whatever they are).

    ``S P = conv(S vertices) + span(S unbounded)``: the unbounded directions projected (an
    orthonormal basis of their span), the vertices projected and moved orthogonal to them, and
    their hull, halfspaces, volume and inscribed radii taken again in the ``len(keep)``
    coordinates (the hull's of :func:`image_polytope`). ``translational``: how many leading
    kept components are translations (default as :class:`Polytope`'s).

    >>> P = image_polytope(np.eye(3), np.eye(3), -1.0, 1.0)  # the cube [-1, 1]^3
    >>> Q = shadow(P, [0, 2], translational=2)
    >>> Q.dimension, Q.volume, len(Q.vertices), Q.inscribed_radius
    (2, 4.0, 4, {'translation': 1.0, 'rotation': inf})
    """
    keep = [int(i) for i in keep]
    d = P.unbounded.shape[1] if P.unbounded.ndim == 2 and P.unbounded.shape[1] else P.vertices.shape[1]
    if not keep or len(set(keep)) != len(keep) or min(keep) < 0 or max(keep) >= d:
        raise AnalysisError(f"keep must name distinct components among 0..{d - 1}, not {keep}")
    S = np.eye(d)[keep]
    words = ("the shadow of the unbounded directions", "")
    if P.dimension < 0:
        return _empty(len(keep), translational, ["empty"], words)
    U = S @ np.asarray(P.unbounded, dtype=float).reshape(-1, d).T
    notes: list[str] = []
    Q = np.zeros((len(keep), 0))
    if U.size:
        Uq, sv, _ = np.linalg.svd(U, full_matrices=False)
        Q = Uq[:, sv > tol * max(1.0, float(sv[0]) if sv.size else 0.0)]
    if Q.shape[1]:
        notes.append(_unbounded_note(Q, words))
    Y = P.vertices @ S.T
    Y = Y - (Y @ Q) @ Q.T
    return _hull(Y, Q, tol, translational, notes)


def task_polytope(kind: str, asm: Assembly | Constraint, lo, hi, task: str, *, tol: float = 1e-9,
                  max_work: int | None = None) -> Polytope:
    """A capacity polytope on the task coordinates that ``task`` keeps (``translation``:
    ``vx, vy[, vz]`` or ``fx, fy[, fz]``; ``rotation``: the rest; ``all``: the polytope itself),
    with the meaning of the indices under ``--task`` (:mod:`manipcli.taskproj`):

    - ``kind="velocity"``: the shadow (:func:`shadow`) of :func:`velocity_polytope`, the kept
      components of the twists the actuators produce, the others whatever they are;
    - ``kind="force"``: the slice of :func:`force_polytope` by the wrenches whose other components
      are zero (forces with no moment about ``p`` for ``translation``), in the kept coordinates:
      the force polytope of the mechanism whose free object coordinates are extra passive
      joints (:func:`manipcli.taskproj.augmented`, which unloads them), its kept components.

    The kept coordinates are all translations or all rotations: the result's
    ``inscribed_radius`` is one radius, ``"all"``, the largest ball about 0 in them.
    """
    c = asm if isinstance(asm, Constraint) else Constraint.of(asm)
    n_t, d = (2, 3) if c.planar else (3, 6)
    if task not in ("all", "translation", "rotation"):
        raise AnalysisError(f"task must be one of all, translation, rotation, not {task!r}")
    free = {"all": [], "translation": list(range(n_t, d)), "rotation": list(range(n_t))}[task]
    keep = [i for i in range(c.d) if i not in free]
    translational = sum(i < n_t for i in keep)
    if kind == "velocity":
        P = velocity_polytope(c, lo, hi, tol=tol, max_work=max_work)
    elif kind == "force":
        if not free:
            return force_polytope(c, lo, hi, tol=tol, max_work=max_work)
        # the free coordinates as extra passive joints: the unit twist e_i at p, moved to c
        # (as manipcli.taskproj.augmented does for the indices), its constraint column G_cᵀ A⁻¹ e_i
        A_inv, _ = moved_reference(-np.asarray(c.offset, dtype=float).reshape(1, 3), c.planar)
        cols = c.G_centre.T @ A_inv[0][:, free]
        wide = Layout(c.layout.planar, np.r_[c.layout.actuated, np.zeros(len(free), dtype=bool)],
                      np.r_[c.layout.prismatic, np.array([i < n_t for i in free], dtype=bool)],
                      c.layout.n_force_rows, c.layout.length_scale)
        P = force_polytope(c._replace(J_p=np.c_[c.J_p, cols], layout=wide), lo, hi, tol=tol, max_work=max_work)
    else:
        raise AnalysisError(f"kind must be velocity or force, not {kind!r}")
    if not free:
        return P
    if len(keep) != 3:  # planar: vx, vy or wz, one radius "all" by default
        return shadow(P, keep, tol=tol)
    # three kept coordinates of one kind (a spatial arm's vx, vy, vz or wx, wy, wz), which the
    # default would split as a planar twist's: one group of all three, one radius "all", as the
    # planar projections have
    group = "translation" if translational else "rotation"
    S = shadow(P, keep, tol=tol, translational=translational)
    return dataclasses.replace(S, inscribed_radius={"all": S.inscribed_radius[group]})


class Constraint(NamedTuple):
    """What the capacity polytopes read of a mechanism at one configuration: plain matrices and
    the layout of their rows and columns (the analysis's :class:`~manipcli.analysis.Layout`).
    :meth:`of` takes them from an assembled constraint, :meth:`from_matrices` from matrices a
    user has from elsewhere (as pycapacity's functions take a Jacobian)."""

    J_a: np.ndarray
    """(t, q_a): constraint velocities per actuated joint rate."""
    J_p: np.ndarray
    """(t, q_p): constraint velocities per passive joint rate."""
    G: np.ndarray
    """(d, t): object wrench about the reference point ``p`` per constraint force."""
    G_centre: np.ndarray
    """(d, t): the same about the point ``c`` on which rank decisions are made (the centroid)."""
    offset: np.ndarray
    """(3,): ``p - c``."""
    layout: Layout
    """Planar or spatial, which joints are actuated and prismatic, the force rows, the length
    of the dimensionless rank decisions."""

    @property
    def d(self) -> int:
        return int(self.G.shape[0])

    @property
    def planar(self) -> bool:
        return bool(self.layout.planar)

    @classmethod
    def of(cls, asm: Assembly) -> Constraint:
        """The constraint of an assembly (:func:`manipcli.matrices`)."""
        return cls(asm.J_a, asm.J_p, asm.G, asm.G_centre, np.asarray(asm.reference_point - asm.centre, dtype=float),
                   Layout.of(asm))

    @classmethod
    def from_matrices(cls, J_a, J_p, G, *, prismatic=None, length_scale: float = 1.0, force_rows: int | None = None,
                      offset=None) -> Constraint:
        """A constraint from plain matrices, checked as :func:`manipcli.analyze_matrices` checks
        them (:func:`~manipcli.analysis.matrices_layout`): ``G`` about the point ``c`` of the
        rank decisions, ``offset`` from ``c`` to the reference point ``p`` of the polytopes
        (none: ``p = c``)."""
        Ja, Jp, Gc, layout, r = matrices_layout(J_a, J_p, G, length_scale=length_scale, force_rows=force_rows,
                                                prismatic=prismatic, offset=offset)
        _, move = moved_reference(r[None], layout.planar)  # m_p = m_c - r x f
        return cls(Ja, Jp, move[0] @ Gc, Gc, r, layout)


def velocity_polytope(
    asm: Assembly | Constraint,
    qd_min,
    qd_max,
    *,
    tol: float = 1e-9,
    max_work: int | None = None,
    progress: Progress | None = None,
) -> Polytope:
    """The object twists ``u`` at ``p`` reachable with actuated rates in ``[qd_min, qd_max]``.

    ``V = {u : J_a q_a' + J_p q_p' = G^T u, qd_min <= q_a' <= qd_max}`` (eq. 2): ``image_polytope``
    with ``x`` in a basis of ``N = ker [J_a J_p -G^T]``, ``B`` its rows ``q_a'``, ``A`` its rows ``u``.
    It is unbounded along the indeterminate twists (object motions with the actuators locked).
    Where the actuated rates are coupled and the map not one-to-one, the limbs (the blocks of
    ``J`` that share no joint) are taken apart: ``V`` is the intersection of each limb's.

    Parameters
    ----------
    asm : the assembled constraint (:func:`manipcli.matrices`), or a :class:`Constraint` of
        plain matrices.
    qd_min, qd_max : limits of the actuated joints' rates in file order, shape (q_a,) or scalars
        (rad/s for revolute, length/s for prismatic joints); a range need not contain 0.
    tol : rank tolerance. ``N`` is decided as the analysis decides it: on the constraint about
        the mechanism's centroid, lengths in units of its size, ``tol`` relative to
        ``max(1, sigma_max)``; the twists are then moved to ``p``.
    max_work, progress : as for :func:`image_polytope`.

    Returns
    -------
    Polytope
        In the twist components of ``asm.twist_labels`` (``vx, vy, wz`` or ``vx .. wz``).

    Raises
    ------
    PolytopeNotComputed
        When the estimated work exceeds ``max_work``, or the geometry fails numerically.
    """
    c = asm if isinstance(asm, Constraint) else Constraint.of(asm)
    Ja, Jp, GT, dec, D = _dimensionless(c, tol)
    N = dec.ker(np.zeros(1, dtype=int), int(dec.rank[0]))[0]
    r = c.offset / c.layout.length_scale
    move = moved_reference(r[None], c.planar)[0][0]  # v_p = v_c + w x r in the dimensionless variables
    q = Ja.shape[1] + Jp.shape[1]
    lo, hi = _limits(qd_min, qd_max, Ja.shape[1], "qd_min", "qd_max")
    lo, hi = lo / D["qa"], hi / D["qa"]
    A = D["u"][:, None] * (move @ N[q:])
    words = ("indeterminate twists (object motions with the actuators locked)", "the actuated rates")
    translational = 2 if c.planar else 3

    def limbs() -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
        for rows, act, pas in _blocks(Ja, Jp)[0]:
            M = np.concatenate([Ja[rows][:, act], Jp[rows][:, pas], -GT[rows]], axis=1)
            dec_i = decide(M[None], dec.threshold, "[J_a J_p -G^T] of a limb")
            N_i = dec_i.ker(np.zeros(1, dtype=int), int(dec_i.rank[0]))[0]
            yield D["u"][:, None] * (move @ N_i[len(act) + len(pas) :]), N_i[: len(act)], lo[act], hi[act]

    split = ("intersection", limbs) if len(_blocks(Ja, Jp)[0]) > 1 else None
    budget = _Budget(max_work, progress)
    out = _image(A, N[: Ja.shape[1]], lo, hi, tol, translational, words, budget, split)
    budget.finish()
    return out


def force_polytope(
    asm: Assembly | Constraint,
    tau_min,
    tau_max,
    *,
    tol: float = 1e-9,
    max_work: int | None = None,
    progress: Progress | None = None,
) -> Polytope:
    """The object wrenches ``w`` about ``p`` the actuators balance within ``[tau_min, tau_max]``.

    ``W = {w = G t : J_p^T t = 0, tau_min <= tau_a <= tau_max}`` with ``tau_a = -J_a^T t``, the sign
    of the analysis (eqs. 12-13, ``docs/conventions.md``): ``tau_a`` the torques the actuators
    exert to balance the contact forces ``t``, ``w`` the wrench the contacts exert on the object.
    The passive joints are unloaded (``t`` in ``T = ker J_p^T``); ``W`` is unbounded along the
    structural wrenches ``G ker J^T`` (borne with no actuator torque). For a serial arm with ``p``
    at its tip, ``W = {w : -J^T w in [tau_min, tau_max]}`` with ``J`` its task Jacobian. Where
    the torques are coupled and the map not one-to-one, the limbs (the blocks of ``J`` that
    share no joint) are taken apart: ``W`` is the Minkowski sum of each limb's.

    Parameters
    ----------
    asm : the assembled constraint (:func:`manipcli.matrices`), or a :class:`Constraint` of
        plain matrices.
    tau_min, tau_max : limits of the actuator torques in file order, shape (q_a,) or scalars
        (force times length for revolute, force for prismatic joints).
    tol : rank tolerance; ``T`` is decided as in the analysis (:func:`velocity_polytope`).
    max_work, progress : as for :func:`image_polytope`.

    Returns
    -------
    Polytope
        In the wrench components of ``asm.wrench_labels`` (``fx, fy, mz`` or ``fx .. mz``).

    Raises
    ------
    PolytopeNotComputed
        When the estimated work exceeds ``max_work``, or the geometry fails numerically.
    """
    c = asm if isinstance(asm, Constraint) else Constraint.of(asm)
    Ja, Jp, _, dec, D = _dimensionless(c, tol)
    dec_p = decide(Jp[None], dec.threshold, "J_p")
    T = dec_p.coker(np.zeros(1, dtype=int), int(dec_p.rank[0]))[0]  # t_nd; t = R t_nd
    lo, hi = _limits(tau_min, tau_max, Ja.shape[1], "tau_min", "tau_max")
    lo, hi = lo * D["qa"], hi * D["qa"]
    A = c.G @ (D["t"][:, None] * T)
    words = ("structural wrenches (borne with no actuator torque)", "the actuator torques")
    blocks, idle = _blocks(Ja, Jp)

    def limbs() -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
        for rows, act, pas in blocks:
            if len(pas):
                dec_i = decide(Jp[rows][:, pas][None], dec.threshold, "J_p of a limb")
                T_i = dec_i.coker(np.zeros(1, dtype=int), int(dec_i.rank[0]))[0]
            else:
                T_i = np.eye(len(rows))
            A_i = c.G[:, rows] @ (D["t"][rows][:, None] * T_i)
            yield A_i, -Ja[rows][:, act].T @ T_i, lo[act], hi[act]
        for j in idle:  # an actuator that bears no contact force: its torque is 0
            yield np.zeros((c.d, 0)), np.zeros((1, 0)), lo[[j]], hi[[j]]

    split = ("minkowski sum", limbs) if len(blocks) + len(idle) > 1 else None
    budget = _Budget(max_work, progress)
    out = _image(A, -Ja.T @ T, lo, hi, tol, 2 if c.planar else 3, words, budget, split)
    budget.finish()
    return out


def support(P: Polytope, c, *, tol: float = 1e-9) -> float:
    """``max c . x`` over ``P``: from the vertices when ``c`` is orthogonal to ``P.unbounded``
    (to ``tol |c|``), ``inf`` otherwise; ``-inf`` for an empty polytope."""
    c = np.asarray(c, dtype=float)
    if not len(P.vertices):
        return -math.inf
    if P.unbounded.size and np.linalg.norm(P.unbounded @ c) > tol * np.linalg.norm(c):
        return math.inf
    return float(np.max(P.vertices @ c))


# --- the computation -------------------------------------------------------------------------


def _dimensionless(c: Constraint, tol: float):
    """``J_a``, ``J_p``, ``G_c^T`` in the analysis's dimensionless variables (lengths in units of
    the mechanism's size, ``G`` about its centroid, :meth:`~manipcli.analysis.Layout.dimensionless`),
    the decision of ``[J_a J_p -G_c^T]`` and the scale factors ``u = Du u_nd``, ``q_a = Dqa q_nd``,
    ``t = R t_nd`` as ``D["u"], D["qa"], D["t"]``."""
    act = c.layout.actuated
    Du, Dq, R = c.layout.dimensionless(c.d, c.G.shape[1])
    Ja = R[:, None] * c.J_a * Dq[act]
    Jp = R[:, None] * c.J_p * Dq[~act]
    GT = R[:, None] * c.G_centre.T * Du
    dec = decide(np.concatenate([Ja, Jp, -GT], axis=1)[None], None, "[J_a J_p -G^T]", tol=tol)
    return Ja, Jp, GT, dec, {"u": Du, "qa": Dq[act], "t": R}


def _blocks(Ja: np.ndarray, Jp: np.ndarray) -> tuple[list[tuple[np.ndarray, np.ndarray, np.ndarray]], list[int]]:
    """The limbs of a constraint: the connected components of the rows of ``[J_a J_p]`` joined
    by the joints (columns) they share, each as ``(rows, actuated columns, passive columns)``;
    rows with no joint form one more block; and the actuated columns that touch no row."""
    J = np.concatenate([Ja, Jp], axis=1) != 0.0
    t, q = J.shape
    parent = list(range(t + q))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in zip(*np.nonzero(J), strict=True):
        a, b = find(int(i)), find(t + int(j))
        if a != b:
            parent[a] = b
    na = Ja.shape[1]
    used = J.any(axis=0)
    roots: dict[int, tuple[list[int], list[int], list[int]]] = {}
    lone: list[int] = []
    for i in range(t):
        if not J[i].any():
            lone.append(i)
        else:
            roots.setdefault(find(i), ([], [], []))[0].append(i)
    for j in range(q):
        if used[j]:
            group = roots[find(t + j)]
            (group[1] if j < na else group[2]).append(j if j < na else j - na)
    out = [(np.array(r_), np.array(a_, dtype=int), np.array(p_, dtype=int)) for r_, a_, p_ in roots.values()]
    if lone:
        out.append((np.array(lone), np.zeros(0, dtype=int), np.zeros(0, dtype=int)))
    return out, [j for j in range(na) if not used[j]]


def _limits(lo, hi, k: int, low: str, high: str) -> tuple[np.ndarray, np.ndarray]:
    try:
        lo_, hi_ = (np.broadcast_to(np.asarray(v, dtype=float), (k,)) for v in (lo, hi))
    except ValueError:
        raise AnalysisError(f"{low} and {high} need {k} values (one per limited quantity)") from None
    if not (np.isfinite(lo_).all() and np.isfinite(hi_).all()) or (lo_ > hi_).any():
        raise AnalysisError(f"{low} and {high} must be finite, with {low} <= {high}")
    return lo_, hi_


def _groups(d: int, translational: int | None) -> dict[str, np.ndarray]:
    """The components of each inscribed radius: translations and rotations, or all."""
    n_t = translational if translational is not None else {3: 2, 6: 3}.get(d)
    if n_t is None:
        return {"all": np.arange(d)}
    return {"translation": np.arange(n_t), "rotation": np.arange(n_t, d)}


@dataclass
class _Form:
    """``{A x : lo <= B x <= hi}`` taken apart: ``B = U S V^T`` of rank ``r``, ``Q`` orthonormal
    on the unbounded directions ``A ker B``, ``BV = U_r S_r`` and ``C = (I - Q Q^T) A V_r``."""

    r: int
    Q: np.ndarray
    BV: np.ndarray
    C: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    thr_A: float = 0.0  # the tolerance of ranks of maps of A: tol * max(1, |A|_2)
    nu: np.ndarray | None = None  # with k = r + 1: the unit normal of the range of B (U's last column)
    cond: float = math.inf  # the condition number of BV

    def zonotope(self) -> tuple[np.ndarray, np.ndarray] | None:
        """With ``r = k``: the centre and the generators (columns) of ``c + G [-1, 1]^k``."""
        k = len(self.lo)
        if self.r != k or k == 0:
            return None
        M = np.linalg.solve(self.BV.T, self.C.T).T  # C BV^-1
        return M @ (0.5 * (self.lo + self.hi)), M * (0.5 * (self.hi - self.lo))


def _form(A: np.ndarray, B: np.ndarray, lo: np.ndarray, hi: np.ndarray, tol: float) -> _Form:
    k = B.shape[0]
    if k == 0 or B.shape[1] == 0:
        U_B, s_B, Vt_B = np.zeros((k, k)), np.zeros(0), np.eye(B.shape[1])
        if k and B.shape[1] == 0:
            U_B = np.eye(k)
    else:
        U_B, s_B, Vt_B = np.linalg.svd(B, full_matrices=True)
    r = int(np.sum(s_B > tol * max(1.0, s_B[0] if s_B.size else 0.0)))
    thr_A = tol * max(1.0, np.linalg.norm(A, 2) if A.size else 0.0)
    if A.size and Vt_B.shape[0] > r:
        Q, s_K, _ = np.linalg.svd(A @ Vt_B[r:].T, full_matrices=False)
        Q = Q[:, : int(np.sum(s_K > thr_A))]
    else:
        Q = np.zeros((A.shape[0], 0))
    C = (A - Q @ (Q.T @ A)) @ Vt_B[:r].T
    nu = U_B[:, r] if k == r + 1 and U_B.shape[1] == k else None
    cond = float(s_B[0] / s_B[r - 1]) if r else math.inf
    return _Form(r, Q, U_B[:, :r] * s_B[:r], C, lo, hi, thr_A, nu, cond)


def _image(
    A: np.ndarray,
    B: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    tol: float,
    translational: int | None,
    words: tuple[str, str],
    budget: _Budget,
    split: tuple[str, Callable[[], Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]]] | None = None,
) -> Polytope:
    """``{A x : lo <= B x <= hi}`` by the algorithm its structure allows (module docstring);
    ``split`` gives the limbs (each ``(A_i, B_i, lo_i, hi_i)``) and how they combine."""
    d, k = A.shape[0], B.shape[0]
    notes: list[str] = []
    f = _form(A, B, lo, hi, tol)
    r, Q = f.r, f.Q
    zono = f.zonotope()
    if zono is not None:
        if Q.shape[1]:
            notes.append(_unbounded_note(Q, words))
        return _zonotope(*zono, Q, tol, translational, notes, budget)
    if r < k:
        notes.append(f"{words[1]} are {'held at 0' if r == 0 else 'coupled'} (rank {r} of {k})")
    thr_A = f.thr_A
    U_C, s_C, Wt = np.linalg.svd(f.C, full_matrices=False) if f.C.size else (None, np.zeros(0), None)
    one_to_one = int(np.sum(s_C > thr_A)) == r
    full: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
    known_volume: float | None = None
    Y: np.ndarray | None
    if one_to_one or split is None:
        H, b = np.vstack([f.BV, -f.BV]), np.concatenate([hi, -lo])
        what = "the limits' vertices" if one_to_one else "the vertices of the limited set before its projection"
        budget.claim(estimate("halfspaces", len(b), r), what)
        Z = _one_coupling_vertices(f, tol) if k == r + 1 else None
        direct = Z is not None
        if Z is None:
            Z = _halfspace_vertices(H, b, tol, notes)
        budget.half(estimate("halfspaces", len(b), r))
        Y = None if Z is None else Z @ f.C.T
        method = "halfspaces" if one_to_one else "vertex enumeration"
        if one_to_one and Z is not None and r >= 2 and (direct or _rank(Z, tol) == r):
            # orthonormal coordinates of the image: y = U_C (S W^T z), facets among the limits
            assert U_C is not None and Wt is not None
            T = s_C[:, None] * Wt
            full = (H @ np.linalg.inv(T), b, Z @ T.T, np.zeros(d), U_C)
            if k == r + 1:  # one coupling: the volume of a section of the box, in closed form
                section = _section_volume(f.BV, lo, hi)
                if section is not None:
                    known_volume = section * float(np.prod(s_C))
    else:
        method, limbs = split
        if method != "intersection":
            return _sum(limbs(), Q, tol, translational, words, notes, budget)
        inter = _intersection(limbs(), Q, tol, budget)
        Y = inter if not isinstance(inter, tuple) else inter[3] + inter[2] @ inter[4].T
        full = inter if isinstance(inter, tuple) else None
    if Y is None:
        return _empty(d, translational, notes, words)
    if Q.shape[1]:
        notes.insert(0, _unbounded_note(Q, words))
    if full is not None:
        return _from_halfspaces(*full, Q, tol, translational, notes, method, budget, known_volume)
    return _hull(Y, Q, tol, translational, notes, method, budget)


def _rank(X: np.ndarray, tol: float) -> int:
    """The dimension of the affine span of the rows of ``X``."""
    if len(X) <= 1:
        return 0
    s = np.linalg.svd(X - X.mean(axis=0), compute_uv=False)
    return int(np.sum(s > tol * max(1.0, s[0])))


def _from_halfspaces(
    H: np.ndarray,
    h: np.ndarray,
    X: np.ndarray,
    c0: np.ndarray,
    Vb: np.ndarray,
    Q: np.ndarray,
    tol: float,
    translational: int | None,
    notes: list[str],
    method: str,
    budget: _Budget | None = None,
    known_volume: float | None = None,
) -> Polytope:
    """The polytope ``{c0 + Vb x : H x <= h}`` (full-dimensional in ``x``, ``Vb`` orthonormal)
    with its vertices ``X``: its facets are the halfspaces holding an ``(e-1)``-dimensional set
    of vertices (one per set), its volume the sum of the pyramids on them."""
    e = H.shape[1]
    nrm = np.linalg.norm(H, axis=1)
    keep = nrm > 0.0
    H, h = H[keep] / nrm[keep, None], h[keep] / nrm[keep]
    scale = max(1.0, float(np.abs(X).max(initial=0.0)))
    on = (h[:, None] - H @ X.T) <= 1e-9 * scale
    cand = np.nonzero(on.sum(axis=1) >= e)[0]
    _, first = np.unique(_row_keys(on[cand]), return_index=True)
    x0 = X.mean(axis=0)
    rows = cand[np.sort(first)]
    facets = rows[_facet_rows(X, on[rows], H[rows], tol * scale)]
    if budget is not None:  # progress: one report per candidate facet, as they are tested
        share = budget.pending // max(1, len(rows))
        for _ in rows:
            budget.tick(share)
    # from 4 dimensions on the facets' areas come from the face lattice (_face_areas), else
    # (or past its memory bound) from a hull of each facet
    areas: np.ndarray | None = None
    if known_volume is None and e >= 4:
        areas = _face_areas(X, on[facets], tol * scale)
    if known_volume is None and areas is None:
        areas = np.array([_facet_area(X[on[f]], H[f], tol * scale) or 0.0 for f in facets])
    if areas is not None:
        volume = float(np.sum((h[facets] - H[facets] @ x0) * areas)) / e
    else:
        assert known_volume is not None
        volume = known_volume
    A = H[facets] @ Vb.T
    hs = np.c_[A, A @ c0 + h[facets]]
    vertices = c0 + X @ Vb.T
    return _finish(vertices, hs, volume, e, Vb, c0 + x0 @ Vb.T, tol * scale, Q, tol, translational, notes, method)


def _facet_rows(X: np.ndarray, on: np.ndarray, H: np.ndarray, thr: float) -> np.ndarray:
    """Which rows of ``on`` (vertex sets, each on the hyperplane of the unit normal in the same
    row of ``H``) span an ``(e-1)``-dimensional set: the ``(e-1)``-th singular value of the
    centred vertices, projected on the hyperplane, above ``thr`` (as :func:`_facet_area` decides).
    The sets are taken by chunks of similar size, padded with zero rows (no singular value
    changes)."""
    e = X.shape[1]
    out = np.zeros(len(on), dtype=bool)
    if e < 2 or not len(on):
        return out
    size = on.sum(axis=1)
    order = np.argsort(size, kind="stable")
    order = order[size[order] >= e - 1]
    step = max(1, min(256, CHUNK * 64 // max(1, int(size.max()) * e)))
    for at in range(0, len(order), step):
        sel = order[at : at + step]
        width = int(size[sel].max())
        valid = np.arange(width) < size[sel][:, None]  # (c, width): the places of vertices
        idx = np.zeros((len(sel), width), dtype=np.intp)
        idx[valid] = np.nonzero(on[sel])[1]
        P = X[idx]
        m = (valid[:, None, :].astype(float) @ P)[:, 0] / size[sel][:, None]
        D = np.where(valid[:, :, None], P - m[:, None, :], 0.0)
        n = H[sel]
        D -= (D @ n[:, :, None]) * n[:, None, :]
        # clear cases from the Gram matrix (its eigenvalues to about eps |D|^2), the others
        # from the singular values
        lam = np.linalg.eigvalsh(np.swapaxes(D, 1, 2) @ D)
        clear = lam[:, 1] > np.maximum(1e-10 * lam[:, -1], 1e6 * thr * thr)
        out[sel[clear]] = True
        if not clear.all():
            sv = np.linalg.svd(D[~clear], compute_uv=False)
            out[sel[~clear]] = sv[:, e - 2] > thr
    return out


def _facet_area(pts: np.ndarray, n: np.ndarray, thr: float, measure: bool = True) -> float | None:
    """The ``(e-1)``-volume of the convex hull of ``pts``, points of the hyperplane of unit normal
    ``n``, or None when they span less than it (the halfspace is no facet); 0 without
    ``measure`` (only the test)."""
    e = len(n)
    # an orthonormal basis of the hyperplane: the columns but the first of the Householder
    # reflection that maps n to an axis
    v = n.copy()
    v[0] += math.copysign(1.0, n[0]) * float(np.linalg.norm(n))
    W = (np.eye(e) - (2.0 / float(v @ v)) * np.outer(v, v))[:, 1:]
    Z = (pts - pts.mean(axis=0)) @ W
    s = np.linalg.svd(Z, compute_uv=False)
    if len(s) < e - 1 or s[e - 2] <= thr:
        return None
    if not measure:
        return 0.0
    if e == 2:
        return float(Z.max() - Z.min())
    if e == 3:  # a polygon: its points in angular order about their centroid (all are vertices)
        ring = Z[np.argsort(np.arctan2(Z[:, 1], Z[:, 0]))]
        return 0.5 * abs(float(np.sum(ring[:, 0] * np.roll(ring[:, 1], -1) - np.roll(ring[:, 0], -1) * ring[:, 1])))
    return float(_convex_hull(Z).volume)


LATTICE_ENTRIES = 20_000_000
"""The most (face, vertex) entries :func:`_face_areas` holds on one level of the face lattice
(about 16 bytes each); past it the facets' areas come from a hull of each (:func:`_facet_area`)."""


def _face_areas(X: np.ndarray, on: np.ndarray, thr: float) -> np.ndarray | None:
    """The ``(e-1)``-volumes of the facets of the ``e``-polytope with vertices ``X`` (n, e),
    the facets given by their vertices (``on`` (f, n), boolean), from its face lattice; None
    past :data:`LATTICE_ENTRIES`.

    A ``j``-face ``F`` is the union of the pyramids from its first vertex ``v`` (the lowest
    index) on its facets that do not hold ``v`` (a pulling triangulation):
    ``vol_j(F) = sum_R dist(v, aff R) vol_(j-1)(R) / j``, down to the edges' lengths. The
    facets ``R`` of ``F`` are the vertex sets ``F & G`` (``G`` a facet of the polytope) of
    dimension ``j - 1``: each such set is a face of ``F`` of that dimension, and every facet
    of ``F`` is one of them (of at most ``j - 1`` dimensions, a face of ``F`` and of ``G``: it is
    one when its ``(j-1)``-th singular value, centred, is above ``thr``, as the facets are
    decided, :func:`_facet_area`; :func:`_face_spans`). A set is kept once per
    face that holds it and measured once: sets are grouped by a random 64-bit sum of their
    vertices, and every member of a group is checked equal to its first (None otherwise)."""
    from scipy.sparse import csr_matrix, vstack

    n, e = X.shape
    F = csr_matrix(on.astype(np.int32))  # (f, n): the facets' vertices, sorted
    F.sort_indices()
    G = F.T.tocsr()
    w = np.asarray(np.random.default_rng(0).integers(0, 2**63, size=n, dtype=np.uint64))
    M = F  # the faces of the current level (dimension j), as rows of vertices
    levels: list[tuple[np.ndarray, np.ndarray, np.ndarray, int]] = []
    length = np.zeros(0)
    for j in range(e - 1, 1, -1):
        size = np.diff(M.indptr)
        cnt = (M @ G).tocoo()
        apex = M.indices[M.indptr[:-1]]
        pick = (cnt.data >= j) & (cnt.data < size[cnt.row]) & ~on[cnt.col, apex[cnt.row]]
        par, fac = cnt.row[pick].astype(np.int64), cnt.col[pick].astype(np.int64)
        if int(cnt.data[pick].sum()) > LATTICE_ENTRIES:
            return None
        if not len(par):
            return None
        # each face's intersection with each facet, by chunks (the rows gathered stay small)
        parts = [M[par[at : at + CHUNK]].multiply(F[fac[at : at + CHUNK]]).tocsr() for at in range(0, len(par), CHUNK)]
        C = parts[0] if len(parts) == 1 else vstack(parts, format="csr")
        C.sort_indices()
        sizes = np.diff(C.indptr)
        keys = np.add.reduceat(w[C.indices], C.indptr[:-1])  # modulo 2^64
        _, rep, inv = np.unique(keys, return_index=True, return_inverse=True)
        inv = inv.ravel()
        if (sizes[rep[inv]] != sizes).any():
            return None  # two sets with equal sums (about one chance in 2^64 / pairs^2)
        shift = np.repeat(C.indptr[rep[inv]] - C.indptr[:-1], sizes)
        if (C.indices[np.arange(len(C.indices)) + shift] != C.indices).any():
            return None
        K = len(rep)
        pair = np.unique(par * K + inv)  # each set once per face
        par, child = pair // K, pair % K
        kids = C[rep]
        good, span, mean, length = _face_spans(X, kids, j - 1, thr)
        keep = np.nonzero(good)[0]
        renum = np.full(K, -1, dtype=np.int64)
        renum[keep] = np.arange(len(keep))
        ok = good[child]
        par, child = par[ok], child[ok]
        w_ = X[apex[par]] - mean[child]  # from the face's centroid to the apex, then off its span
        w_ -= (np.swapaxes(span[child], 1, 2) @ (span[child] @ w_[:, :, None]))[:, :, 0]
        dist = np.linalg.norm(w_, axis=1)
        levels.append((par, renum[child], dist, M.shape[0]))
        M, length = kids[keep], length[keep]
    vol = length
    for j, (par, child, dist, count) in zip(range(2, e), reversed(levels), strict=True):
        vol = np.bincount(par, weights=dist * vol[child], minlength=count) / j
    return vol


def _face_spans(X: np.ndarray, M, dim: int, thr: float):
    """For each row of vertices of the sparse ``M`` (a face of a ``(dim + 1)``-face and of a
    hyperplane, so of at most ``dim`` dimensions): whether it spans ``dim`` dimensions (its
    ``dim``-th singular value, centred, above ``thr``), its ``dim`` principal directions (rows,
    orthonormal), its centroid, and (for ``dim = 1``) its length along its direction. A segment
    of two points is measured directly; otherwise the eigenvectors of the Gram matrix give them
    where its eigenvalues are well apart (the ``dim``-th above 1e-4 of the largest: the basis
    then to about 1e-12), the singular value decomposition elsewhere."""
    k, e = M.shape[0], X.shape[1]
    full = np.zeros(k, dtype=bool)
    span = np.zeros((k, dim, e))
    mean = np.zeros((k, e))
    length = np.zeros(k)
    size = np.diff(M.indptr)
    for s in np.unique(size):
        sel_all = np.nonzero(size == s)[0]
        for at in range(0, len(sel_all), CHUNK):
            sel = sel_all[at : at + CHUNK]
            P = X[M.indices[M.indptr[sel][:, None] + np.arange(s)]]
            m = P.mean(axis=1)
            D = P - m[:, None]
            if dim == 1 and s == 2:  # an edge: its singular value is |d| / sqrt(2)
                d = P[:, 1] - P[:, 0]
                size_d = np.linalg.norm(d, axis=1)
                full[sel] = size_d / math.sqrt(2.0) > thr
                span[sel, 0] = d / np.where(size_d > 0, size_d, 1.0)[:, None]
                mean[sel], length[sel] = m, size_d
                continue
            lam, vec = np.linalg.eigh(np.swapaxes(D, 1, 2) @ D)  # ascending
            clear = (lam[:, e - dim] > 1e-4 * lam[:, -1]) & (lam[:, e - dim] > 1e6 * thr * thr)
            full[sel] = clear
            basis = np.swapaxes(vec[:, :, ::-1], 1, 2)  # rows: the principal directions first
            if not clear.all():
                Dn = D[~clear]
                if s < e:  # zero rows: the same singular values, and a whole basis
                    Dn = np.concatenate([Dn, np.zeros((len(Dn), e - s, e))], axis=1)
                _, sv, Vt = np.linalg.svd(Dn, full_matrices=False)
                full[sel[~clear]] = sv[:, dim - 1] > thr
                basis[~clear] = Vt
            span[sel] = basis[:, :dim]
            mean[sel] = m
            if dim == 1:
                proj = (D @ basis[:, 0, :, None])[:, :, 0]
                length[sel] = proj.max(axis=1) - proj.min(axis=1)
    return full, span, mean, length


ONE_COUPLING_RANK = 12
"""The largest rank ``r`` whose ``(r + 1) 2^r`` candidate vertices :func:`_one_coupling_vertices`
enumerates (53,248 at 12); above it the vertices come from qhull."""


def _one_coupling_vertices(f: _Form, tol: float) -> np.ndarray | None:
    """The vertices of ``Z = {z : lo <= BV z <= hi}`` for ``BV`` (r + 1, r), directly, or None
    (then qhull takes them) when ``Z`` is not full-dimensional, a range is a point, ``r`` is
    outside ``[2, ONE_COUPLING_RANK]`` or a system below would be ill-conditioned.

    A vertex makes ``r`` independent rows of ``BV z`` reach a limit, so it is, for some row
    ``i`` left out (the others independent), the solution with the others at a corner of their
    limits that keeps row ``i`` within its own (to ``tol``): ``(r + 1) 2^r`` candidates, no
    interior point needed. Repeats (a vertex on more limits) are dropped as qhull's are. The
    rows but ``i`` are independent unless ``nu_i = 0`` (``nu`` the unit normal of the range of
    ``BV``: the smallest singular value of ``U_r`` without row ``i`` is ``|nu_i|``); every
    system is solved, so the direct way is taken only where all are well-conditioned."""
    BV, lo, hi, nu = f.BV, f.lo, f.hi, f.nu
    k, r = BV.shape
    if nu is None or k != r + 1 or not 2 <= r <= ONE_COUPLING_RANK or not (hi > lo).all():
        return None
    if float(np.abs(nu).min()) <= 1e-8 * f.cond:
        return None
    nrm = np.linalg.norm(BV, axis=1)
    scale = max(1.0, float(np.abs(np.r_[lo, hi] / np.r_[nrm, nrm]).max()))
    thr = tol * scale
    bits = _corners(r).astype(bool)  # (2^r, r)
    rest = np.array([np.delete(np.arange(k), i) for i in range(k)])  # (k, r): the rows kept
    Y = np.where(bits[None], hi[rest][:, None, :], lo[rest][:, None, :])  # the corners
    Z = np.linalg.solve(BV[rest], np.swapaxes(Y, 1, 2))  # (k, r, 2^r)
    row = ((BV / nrm[:, None])[:, None, :] @ Z)[:, 0]
    top, bottom = (hi / nrm)[:, None], (lo / nrm)[:, None]
    ok = (row <= top + thr) & (row >= bottom - thr)
    found = np.swapaxes(Z, 1, 2)[ok]
    # a vertex on r limits is found once; one on more (its left-out row at a limit too) again
    near = (row >= top - thr) | (row <= bottom + thr)
    Z = _distinct(found, thr) if (near & ok).any() else found
    if len(Z) <= r or _rank(Z, tol) < r:
        return None
    return Z


@functools.lru_cache(maxsize=32)
def _corners(m: int) -> np.ndarray:
    """The ``2^m`` corners of the unit cube ``{0, 1}^m``, as rows (float; read only)."""
    S = np.array(list(itertools.product((0, 1), repeat=m)), dtype=float).reshape(2**m, m)
    S.flags.writeable = False
    return S


def _section_volume(BV: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float | None:
    """The volume of ``Z = {z : lo <= BV z <= hi}`` for ``BV`` (r + 1, r) of full column rank, in
    closed form, or None where that form loses precision.

    ``BV Z`` is the section of the box by the hyperplane ``nu . y = 0`` (``nu`` the unit normal
    of the range of ``BV``), so ``vol Z = vol(box) p(0) / sqrt(det(BV^T BV))`` with ``p`` the
    density of ``nu . y`` for ``y`` uniform in the box: a sum of independent uniform variables,
    whose density is the box spline ``sum_S (-1)^|S| (t - a - w_S)_+^(m-1) / ((m-1)! prod w)``
    over the subsets ``S`` of the ``m`` terms of widths ``w > 0``. The alternating sum is kept
    only where it cancels less than a factor 1e6 (at most 1e-10 relative error)."""
    U, s, _ = np.linalg.svd(BV, full_matrices=True)
    nu = U[:, -1]
    width = hi - lo
    if (width <= 0).any():
        return None
    w = np.abs(nu) * width
    live = w > 1e-12 * w.max()
    m = int(live.sum())
    if m < 2 or m > 16:
        return None
    a = float(np.minimum(nu * lo, nu * hi)[live].sum())
    wl = w[live]
    S = _corners(m)  # (2^m, m)
    shift = -a - S @ wl
    terms = np.where(shift > 0, shift, 0.0) ** (m - 1) * (-1.0) ** S.sum(axis=1)
    total, biggest = float(terms.sum()), float(np.abs(terms).max())
    if not biggest or abs(total) < 1e-6 * biggest:
        return None
    density = total / (math.factorial(m - 1) * float(np.prod(wl)))
    return float(np.prod(width)) * density / float(np.prod(s))


def _unbounded_note(Q: np.ndarray, words: tuple[str, str]) -> str:
    return f"unbounded along {Q.shape[1]} direction{'s' if Q.shape[1] > 1 else ''}: {words[0]}"


def _empty(d: int, translational: int | None, notes: list[str], words: tuple[str, str]) -> Polytope:
    notes.append(f"empty: {words[1]} cannot all lie within their limits")
    radii = dict.fromkeys(_groups(d, translational), 0.0)
    return Polytope(np.zeros((0, d)), np.zeros((0, d + 1)), np.zeros((0, d)), -1, 0.0, radii, notes)


def _complement(Q: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """An orthonormal basis (d, d - u) of the orthogonal complement of the columns of ``Q``."""
    d = Q.shape[0]
    if not Q.shape[1]:
        return np.eye(d)
    U, s, _ = np.linalg.svd(Q, full_matrices=True)
    return U[:, int(np.sum(s > tol * max(1.0, s[0]))) :]


def _span(P: Polytope, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """The centroid of the vertices of ``P`` and an orthonormal basis of their affine span."""
    c = P.vertices.mean(axis=0)
    if P.dimension <= 0:
        return c, np.zeros((len(c), 0))
    _, _, Vt = np.linalg.svd(P.vertices - c, full_matrices=False)
    return c, Vt[: P.dimension].T


# --- zonotopes -------------------------------------------------------------------------------


def _merge(X: np.ndarray, tol: float) -> np.ndarray:
    """The generators (columns of ``X``) of the zonotope ``X [-1, 1]^n`` without the zero ones
    (at most ``tol`` times the longest) and with the parallel ones (sine of their angle at most
    :data:`PARALLEL`) merged into one, of the summed length: the same zonotope."""
    L = np.linalg.norm(X, axis=0)
    keep = tol * max(1.0, float(L.max(initial=0.0))) < L
    X, L = X[:, keep], L[keep]
    if X.shape[1] <= 1:
        return X
    U = X / L
    first = np.argmax(np.abs(U), axis=0)
    U = U * np.sign(U[first, np.arange(U.shape[1])])
    dots = U.T @ U  # (n, n)
    # the sine of each angle, from the rejection (accurate for small angles, unlike 1 - cos^2)
    sine = np.linalg.norm(U[:, :, None] - U[:, None, :] * dots[None], axis=0)
    group = np.full(U.shape[1], -1)
    out: list[np.ndarray] = []
    for i in range(U.shape[1]):
        if group[i] >= 0:
            continue
        members = np.nonzero((group < 0) & (sine[:, i] <= PARALLEL))[0]
        group[members] = len(out)
        out.append(U[:, i] * float(L[members].sum()))
    return np.array(out).T


def _subsets(n: int, size: int) -> Iterator[np.ndarray]:
    """The ``size``-subsets of ``range(n)`` in chunks of at most :data:`CHUNK`, shape (c, size)."""
    it = itertools.combinations(range(n), size)
    while True:
        chunk = list(itertools.islice(it, CHUNK))
        if not chunk:
            return
        yield np.array(chunk, dtype=np.intp).reshape(len(chunk), size)


def _unique_rows(S: np.ndarray) -> np.ndarray:
    """The distinct sign rows of ``S`` (entries -1, 0, 1), in order of first occurrence."""
    if len(S) <= 1:
        return S
    _, first = np.unique(_row_keys(np.c_[S > 0, S < 0]), return_index=True)
    return S[np.sort(first)]


def _row_keys(mask: np.ndarray) -> np.ndarray:
    """One hashable, sortable value per row of a boolean matrix (its bits packed)."""
    packed = np.ascontiguousarray(np.packbits(mask, axis=1))
    return packed.view(np.dtype((np.void, packed.shape[1]))).ravel()


def _zonotope_faces(X: np.ndarray, budget: _Budget) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The vertices and facets of the zonotope ``X [-1, 1]^n`` (``X`` (e, n): merged generators
    spanning ``R^e``): the sign patterns ``S`` (v, n) of its vertices ``X s``, and its facets
    ``a . y <= b`` as unit normals (f, e) and offsets (f,).

    Hyperplane shifting: each ``(e-1)``-subset of generators that spans a hyperplane gives a
    normal ``a`` (both signs); the generators in that hyperplane (``a . x_i = 0``) span the
    facet, a zonotope of one dimension less, shifted by ``sum sign(a . x_i) x_i`` over the others,
    and ``b = sum |a . x_i|``. Subsets of one hyperplane give one facet (by its set of generators).
    The facet's vertices are those of the lower zonotope: every sign pattern of its generators
    when there are ``e - 1`` of them (a parallelotope), else found the same way, one dimension
    down. A vertex lies on several facets; its sign pattern is its one name."""
    e, n = X.shape
    if e == 1:
        s = np.sign(X[0]).astype(np.int8)
        return np.array([s, -s]), np.array([[1.0], [-1.0]]), np.full(2, float(np.abs(X).sum()))
    U = X / np.linalg.norm(X, axis=0)
    masks: list[np.ndarray] = []
    normals: list[np.ndarray] = []
    per = 1 + 2**e
    for idx in _subsets(n, e - 1):
        Us, s, _ = np.linalg.svd(np.swapaxes(U[:, idx], 0, 1), full_matrices=True)  # (c, e, e-1)
        a, smin = Us[:, :, -1], s[:, -1]
        ok = smin > PARALLEL
        a, smin, idx_ok = a[ok], smin[ok], idx[ok]
        mask = np.abs(a @ U) <= PARALLEL + 1e-15 / smin[:, None]
        mask[np.arange(len(a))[:, None], idx_ok] = True
        masks.append(mask)
        normals.append(a)
        budget.tick(len(idx) * per)
    mask = np.concatenate(masks) if masks else np.zeros((0, n), dtype=bool)
    a = np.concatenate(normals) if normals else np.zeros((0, e))
    if len(mask):
        _, first = np.unique(_row_keys(mask), return_index=True)
        first = np.sort(first)
        mask, a = mask[first], a[first]
    proj = a @ X  # (f, n)
    sigma = np.where(mask, 0, np.sign(proj)).astype(np.int8)
    offset = np.where(mask, 0.0, np.abs(proj)).sum(axis=1)
    count = mask.sum(axis=1)
    rows: list[np.ndarray] = []
    general = np.nonzero(count == e - 1)[0]
    if len(general):
        corners = np.array(list(itertools.product((-1, 1), repeat=e - 1)), dtype=np.int8)
        pos = np.nonzero(mask[general])[1].reshape(len(general), e - 1)
        S = np.repeat(sigma[general], len(corners), axis=0)
        S[np.arange(len(S))[:, None], np.repeat(pos, len(corners), axis=0)] = np.tile(corners, (len(general), 1))
        rows.append(S)
    for i in np.nonzero(count > e - 1)[0]:
        members = np.nonzero(mask[i])[0]
        W = np.linalg.svd(a[i][None], full_matrices=True)[2][1:].T  # (e, e-1): the hyperplane
        sub = _zonotope_faces(W.T @ X[:, members], budget)[0]
        S = np.repeat(sigma[i][None], len(sub), axis=0)
        S[:, members] = sub
        rows.append(S)
    S = np.concatenate(rows) if rows else np.zeros((0, n), dtype=np.int8)
    S = _unique_rows(np.concatenate([S, -S]))
    return S, np.concatenate([a, -a]), np.concatenate([offset, offset])


def _zonotope_volume(X: np.ndarray, budget: _Budget) -> float:
    """The volume of ``X [-1, 1]^n`` in ``R^e``: ``2^e`` times the sum of ``|det|`` over the
    ``e``-subsets of generators (the parallelotopes of a tiling of the zonotope)."""
    e, n = X.shape
    total = 0.0
    for idx in _subsets(n, e):
        total += float(np.abs(np.linalg.det(np.swapaxes(X[:, idx], 0, 1))).sum())
        budget.tick(len(idx))
    return total * 2.0**e


def _zonotope(
    c: np.ndarray,
    G: np.ndarray,
    Q: np.ndarray,
    tol: float,
    translational: int | None,
    notes: list[str],
    budget: _Budget,
    method: str = "zonotope",
) -> Polytope:
    """The polytope ``c + G [-1, 1]^n`` (``G`` (d, n), orthogonal to ``Q``), exactly, in the
    coordinates of its own span: see :func:`_zonotope_faces` and :func:`_zonotope_volume`."""
    d = len(c)
    if G.size:
        Ug, s, _ = np.linalg.svd(G, full_matrices=False)
        e = int(np.sum(s > tol * max(1.0, s[0])))
        scale = float(s[0])
    else:
        e, scale, Ug = 0, 0.0, np.zeros((d, 0))
    V = Ug[:, :e]
    X = _merge(V.T @ G, tol)
    n = X.shape[1]
    work = estimate("zonotope", n, e)
    budget.claim(work, f"the zonotope of {n} generators in {e} dimensions")
    if e == 0:
        vertices, hs, volume = c[None], np.zeros((0, d + 1)), 0.0
    elif e == 1:
        half, v = float(np.abs(X).sum()), V[:, 0]
        vertices, volume = np.array([c - half * v, c + half * v]), 2.0 * half
        hs = np.array([np.r_[v, v @ c + half], np.r_[-v, -(v @ c) + half]])
    else:
        S, a, b = _zonotope_faces(X, budget)
        vertices = c + (S @ X.T) @ V.T
        A = a @ V.T
        hs = np.c_[A, A @ c + b]
        volume = _zonotope_volume(X, budget)
    budget.tick(n)
    return _finish(vertices, hs, volume, e, V, c, tol * max(1.0, scale), Q, tol, translational, notes, method)


# --- limbs taken apart -----------------------------------------------------------------------

Limbs = Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]


def _intersection(limbs: Limbs, Q: np.ndarray, tol: float, budget: _Budget):
    """The vertices (n, d) of the bounded part of the intersection of the limbs' polytopes
    ``{A_i x : lo_i <= B_i x <= hi_i}`` (each unbounded along ``Q`` at least), or None when it is
    empty: each limb's halfspaces and the equations of its affine span, then their vertices in
    the complement of ``Q``. Where they are full-dimensional in the space the equations leave,
    ``(H, h, X, c0, Vb)`` instead, for :func:`_from_halfspaces`."""
    d = Q.shape[0]
    Qp = _complement(Q)
    Hs, bs, Es, es = [], [], [], []
    for A_i, B_i, lo_i, hi_i in limbs:
        P_i = _image(A_i, B_i, lo_i, hi_i, tol, None, ("", ""), budget)
        if P_i.dimension < 0:
            return None
        c_i, V_i = _span(P_i, tol)
        Hs.append(P_i.halfspaces[:, :d] @ Qp)
        bs.append(P_i.halfspaces[:, d])
        W = _complement(np.c_[V_i, P_i.unbounded.T])
        Es.append(W.T @ Qp)
        es.append(W.T @ c_i)
    H, b = np.concatenate(Hs), np.concatenate(bs)
    E, e = np.concatenate(Es), np.concatenate(es)
    y0, Ny = np.zeros(Qp.shape[1]), np.eye(Qp.shape[1])
    if len(E):
        U, s, Vt = np.linalg.svd(E, full_matrices=True)
        rk = int(np.sum(s > tol * max(1.0, s[0] if s.size else 0.0)))
        y0 = Vt[:rk].T @ ((U[:, :rk].T @ e) / s[:rk])
        scale = max(1.0, float(np.abs(e).max(initial=0.0)), float(np.abs(b).max(initial=0.0)))
        if np.abs(E @ y0 - e).max(initial=0.0) > max(tol, 1e-7) * scale:
            return None
        Ny = Vt[rk:].T
    work = estimate("halfspaces", len(b), Ny.shape[1])
    budget.claim(work, f"the intersection of {len(b)} halfspaces of the limbs in {Ny.shape[1]} dimensions")
    W_v = _halfspace_vertices(H @ Ny, b - H @ y0, tol, [])
    budget.half(work)
    if W_v is None:
        return None
    if Ny.shape[1] >= 2 and _rank(W_v, tol) == Ny.shape[1]:
        return H @ Ny, b - H @ y0, W_v, Qp @ y0, Qp @ Ny
    return (y0 + W_v @ Ny.T) @ Qp.T


def _sum(
    limbs: Limbs,
    Q: np.ndarray,
    tol: float,
    translational: int | None,
    words: tuple[str, str],
    notes: list[str],
    budget: _Budget,
) -> Polytope:
    """The bounded part of the Minkowski sum of the limbs' polytopes, on the complement of
    ``Q``: a zonotope when every limb's is one, else the exact hull grown from support points
    (:func:`_support_hull`)."""
    d = Q.shape[0]
    P = np.eye(d) - Q @ Q.T
    centre, gens, parts = np.zeros(d), [np.zeros((d, 0))], []
    for A_i, B_i, lo_i, hi_i in limbs:
        z = _form(A_i, B_i, lo_i, hi_i, tol).zonotope()
        if z is not None:
            centre, gens = centre + P @ z[0], [*gens, P @ z[1]]
            continue
        P_i = _image(A_i, B_i, lo_i, hi_i, tol, None, words, budget)
        if P_i.dimension < 0:
            return _empty(d, translational, notes, words)
        parts.append(P_i)
    if Q.shape[1]:
        notes.insert(0, _unbounded_note(Q, words))
    G = np.concatenate(gens, axis=1)
    if not parts:
        return _zonotope(centre, G, Q, tol, translational, notes, budget)
    if G.shape[1]:
        parts.append(_zonotope(centre, G, np.zeros((d, 0)), tol, None, [], budget))
        centre, G = np.zeros(d), np.zeros((d, 0))
    # the facet normals of a part are those of its projection only where its span is
    # orthogonal to Q (else the sum is grown from support points, which needs none)
    square = all(np.linalg.norm(Q.T @ _span(P_i, tol)[1]) <= math.sqrt(tol) for P_i in parts)
    parts = [_projected(P_i, P) for P_i in parts]
    if len(parts) == 2 and square:
        pair = _sum_of_two(parts[0], parts[1], Q, tol, translational, notes, budget)
        if pair is not None:
            return pair
    return _support_hull(centre, G, [P_i.vertices for P_i in parts], Q, tol, translational, notes, budget)


def _projected(P_i: Polytope, P: np.ndarray) -> Polytope:
    """``P_i`` projected by ``P`` (orthogonal, onto the complement of directions along which
    ``P_i`` is unbounded): its vertices and halfspace normals."""
    hs = np.c_[P_i.halfspaces[:, :-1] @ P, P_i.halfspaces[:, -1]]
    return Polytope(P_i.vertices @ P, hs, P_i.unbounded, P_i.dimension, P_i.volume, P_i.inscribed_radius, [])


def _sum_of_two(
    P1: Polytope,
    P2: Polytope,
    Q: np.ndarray,
    tol: float,
    translational: int | None,
    notes: list[str],
    budget: _Budget,
) -> Polytope | None:
    """``P1 + P2`` exactly, from its facet normals: a facet of the sum is the sum of a face of
    each whose normal cones meet in a ray, so its normal spans the intersection of the spans
    of the normals of the two faces. It is found among the 1-dimensional intersections
    ``span(S1) & span(S2)`` of independent sets of facet normals (and normals of the flat
    directions) of each, with ``|S1| + |S2| <= e + 1``; each such line gives two supporting
    halfspaces (the support of the sum), their intersection is the sum, and those whose face
    (the sum of the limbs' faces in that direction) is ``(e-1)``-dimensional are its facets.
    The vertices are the sums of a vertex of each that lie on facets spanning the space
    (:func:`_pair_vertices`). The volume is summed over the facets (pyramids from the centre);
    a facet's area is the product of its two faces' measures where it is their direct sum
    (the generic case), else that of the hull of its vertices. None when the sets are too
    many (:func:`_support_hull` then)."""
    c = P1.vertices.mean(axis=0) + P2.vertices.mean(axis=0)
    D = np.concatenate([(P1.vertices - P1.vertices.mean(axis=0)).T, (P2.vertices - P2.vertices.mean(axis=0)).T], axis=1)
    Ud, s, _ = np.linalg.svd(D, full_matrices=False)
    scale = float(s[0]) if s.size else 0.0
    e = int(np.sum(s > tol * max(1.0, scale)))
    if e < 2:
        return None
    V = Ud[:, :e]
    lines = [_normal_lines(P_i, V, tol) for P_i in (P1, P2)]
    sets = [_independent_sets(L, e) for L in lines]
    pairs = sum(len(a) * len(b) for i, a in sets[0].items() for j, b in sets[1].items() if i + j <= e + 1)
    work = 3 * pairs
    if pairs > MAX_PAIRS:
        return None
    budget.claim(work, f"the sum of two limbs' polytopes in {e} dimensions")
    normals = [np.eye(e)]
    for a, S1 in sets[0].items():
        for b, S2 in sets[1].items():
            if a + b > e + 1:
                continue
            for at in range(0, len(S1) * len(S2), CHUNK):
                i1, i2 = np.divmod(np.arange(at, min(at + CHUNK, len(S1) * len(S2))), len(S2))
                M = np.concatenate([lines[0][S1[i1]], lines[1][S2[i2]]], axis=1)  # (c, a + b, e)
                Um, sm, _ = np.linalg.svd(M, full_matrices=True)
                thr = PARALLEL
                rank = np.sum(sm > thr, axis=1)
                ok = rank == a + b - 1
                n = np.einsum("ci,cie->ce", Um[ok, :a, -1], lines[0][S1[i1[ok]]])
                normals.append(n / np.linalg.norm(n, axis=1)[:, None])
                budget.tick(len(i1))
    Nn = np.concatenate(normals)
    Nn *= np.sign(Nn[np.arange(len(Nn)), np.argmax(np.abs(Nn), axis=1)])[:, None]
    Nn = _distinct(Nn, 1e-10)
    Nn = np.concatenate([Nn, -Nn])
    X1, X2 = (P1.vertices - P1.vertices.mean(axis=0)) @ V, (P2.vertices - P2.vertices.mean(axis=0)) @ V
    h = np.empty(len(Nn))
    for at in range(0, len(Nn), CHUNK):
        blk = Nn[at : at + CHUNK]
        h[at : at + CHUNK] = (X1 @ blk.T).max(axis=0) + (X2 @ blk.T).max(axis=0)
    thr = tol * max(1.0, scale)
    if h.min() <= thr:  # c in the span's interior: the centroids' sum is; only rounding
        return None
    # the candidates whose face (the sum of the two limbs' faces) is (e-1)-dimensional: the
    # scatter of the faces' vertices about their centroids has rank e - 1
    keep = np.zeros(len(Nn), dtype=bool)
    for at in range(0, len(Nn), CHUNK):
        blk = Nn[at : at + CHUNK]
        S = np.zeros((len(blk), e, e))
        count = np.zeros(len(blk))
        for Xi in (X1, X2):
            vals = blk @ Xi.T  # (c, v)
            act = (vals >= vals.max(axis=1)[:, None] - 1e-9 * max(1.0, scale)).astype(float)
            cnt = act.sum(axis=1)
            m = act @ Xi / cnt[:, None]
            S += (act @ np.einsum("vi,vj->vij", Xi, Xi).reshape(len(Xi), e * e)).reshape(-1, e, e)
            S -= cnt[:, None, None] * np.einsum("ci,cj->cij", m, m)
            count += cnt
        lam = np.linalg.eigvalsh(S)
        keep[at : at + CHUNK] = lam[:, 1] > 1e-13 * count * max(1.0, scale) ** 2
        budget.tick(len(blk))
    Nn, h = Nn[keep], h[keep]
    unit = max(1, len(Nn) // PAIR_FACETS)
    work = len(X1) * len(X2) * unit + FACET_WORK * len(Nn)
    budget.claim(work, f"the sum of two limbs' polytopes, {len(Nn):,} facets in {e} dimensions")
    eps = 1e-9 * max(1.0, scale)
    T1, T2 = _faces(Nn, X1, eps), _faces(Nn, X2, eps)
    X, on = _pair_vertices(Nn, X1, X2, T1, T2, budget, unit)
    # one normal per facet: two candidates a rounding apart (split by the grid of _distinct)
    # hold the same vertices
    _, first = np.unique(_row_keys(on.T), return_index=True)
    one = np.sort(first)
    Nn, h, T1, T2, on = Nn[one], h[one], T1[one], T2[one], on[:, one]
    x0 = X.mean(axis=0)
    volume = 0.0
    faces1: dict[bytes, tuple[np.ndarray, float]] = {}
    faces2: dict[bytes, tuple[np.ndarray, float]] = {}
    for f in range(len(Nn)):
        if f % 256 == 0:
            budget.tick(256 * FACET_WORK)
        U1, v1 = _face_measure(X1, T1[f], faces1, thr)
        U2, v2 = _face_measure(X2, T2[f], faces2, thr)
        area: float | None = None
        if U1.shape[1] + U2.shape[1] == e - 1:  # the facet is the direct sum of the two faces
            M = np.concatenate([U1, U2], axis=1)
            gram = float(np.linalg.det(M.T @ M)) if M.shape[1] else 1.0
            if gram > PARALLEL:
                area = v1 * v2 * math.sqrt(gram)
        if area is None:  # the faces' spans meet: the hull of the sum's vertices on the facet
            area = _facet_area(X[on[:, f]], Nn[f], thr)
            if area is None:
                raise PolytopeNotComputed(f"a facet of the sum of two limbs' polytopes in {e} dimensions is degenerate")
        volume += (h[f] - Nn[f] @ x0) * area / e
    A = Nn @ V.T
    hs = np.c_[A, A @ c + h]
    return _finish(c + X @ V.T, hs, float(volume), e, V, c + x0 @ V.T, thr, Q, tol, translational, notes, "minkowski sum")


def _faces(N: np.ndarray, X: np.ndarray, eps: float) -> np.ndarray:
    """``T[f, v]``: the point ``X[v]`` maximises ``N[f] . x`` over the rows of ``X`` (to ``eps``),
    that is, it is a vertex of the face of ``conv X`` in the direction ``N[f]``."""
    T = np.empty((len(N), len(X)), dtype=bool)
    for at in range(0, len(N), CHUNK):
        vals = N[at : at + CHUNK] @ X.T
        T[at : at + CHUNK] = vals >= vals.max(axis=1)[:, None] - eps
    return T


def _pair_vertices(
    N: np.ndarray, X1: np.ndarray, X2: np.ndarray, T1: np.ndarray, T2: np.ndarray, budget: _Budget, unit: int
) -> tuple[np.ndarray, np.ndarray]:
    """The vertices of ``conv X1 + conv X2`` whose facets are the unit normals ``N`` (every one of
    them), and ``on[v, f]``: vertex ``v`` lies on facet ``f``. A vertex of the sum is a sum of a
    vertex of each (``X1[i] + X2[j]``); such a sum lies on facet ``f`` exactly when ``X1[i]`` and
    ``X2[j]`` both lie on the limbs' faces in that direction (the support of a sum is the sum of
    the supports), and it is a vertex exactly when the normals of the facets it lies on span the
    space. Their Gram matrix ``sum n n^T`` is summed over those facets for every pair at once."""
    e = N.shape[1]
    iu = np.triu_indices(e)
    F1, F2 = T1.astype(float), T2.astype(float)
    count = F1.T @ F2  # (V1, V2): the facets each pair lies on
    points, incid = [], []
    step = max(1, PAIR_BLOCK // max(1, len(X2)))
    for at in range(0, len(X1), step):
        rows = slice(at, min(at + step, len(X1)))
        gram = np.empty((rows.stop - at, len(X2), e, e))
        for a, b in zip(*iu, strict=True):
            gram[:, :, a, b] = gram[:, :, b, a] = (F1[:, rows] * (N[:, a] * N[:, b])[:, None]).T @ F2
        lam = np.linalg.eigvalsh(gram)[:, :, 0]
        ii, jj = np.nonzero((count[rows] >= e - 0.5) & (lam > VERTEX_SPAN))
        ii += at
        points.append(X1[ii] + X2[jj])
        incid.append(T1[:, ii].T & T2[:, jj].T)
        budget.tick((rows.stop - at) * len(X2) * unit)
    X = np.concatenate(points) if points else np.zeros((0, e))
    on = np.concatenate(incid) if incid else np.zeros((0, len(N)), dtype=bool)
    return X, on


def _face_measure(X: np.ndarray, row: np.ndarray, cache: dict[bytes, tuple[np.ndarray, float]], thr: float) -> tuple[np.ndarray, float]:
    """An orthonormal basis (e, a) of the span of the face ``X[row]`` of a limb's polytope and its
    ``a``-dimensional volume (1 for a vertex), cached by the face."""
    key = np.packbits(row).tobytes()
    if key not in cache:
        P = X[row]
        Z = P - P.mean(axis=0)
        _, s, Vt = np.linalg.svd(Z, full_matrices=False)
        a = int(np.sum(s > thr))
        U = Vt[:a].T
        Y = Z @ U
        if a == 0:
            vol = 1.0
        elif a == 1:
            vol = float(Y.max() - Y.min())
        elif a == 2:  # a polygon: its vertices in angular order about their centroid
            ring = Y[np.argsort(np.arctan2(Y[:, 1], Y[:, 0]))]
            vol = 0.5 * abs(float(np.sum(ring[:, 0] * np.roll(ring[:, 1], -1) - np.roll(ring[:, 0], -1) * ring[:, 1])))
        else:
            vol = float(_convex_hull(Y).volume)
        cache[key] = (U, vol)
    return cache[key]


PAIR_BLOCK = 65_536
"""Pairs of limbs' vertices tested together by :func:`_pair_vertices` (a few MB of Gram matrices)."""

VERTEX_SPAN = 1e-12
"""A sum of two limbs' vertices is a vertex of their sum when the smallest eigenvalue of the Gram
matrix of the unit normals of the facets it lies on exceeds this (they span the space)."""

FACET_WORK = 200
"""The work units of one facet of a sum of two limbs' polytopes (its area from the measures of
the two limbs' faces it is the sum of): the measured cost, per facet, of about 0.2 ms."""

PAIR_FACETS = 400
"""A pair of limbs' vertices tested against ``PAIR_FACETS`` facets is one work unit (the Gram
matrices of :func:`_pair_vertices`: about a microsecond)."""

MAX_PAIRS = 500_000
"""The most pairs of normal sets :func:`_sum_of_two` takes; past it the sum is grown from
support points (:func:`_support_hull`)."""


def _normal_lines(P_i: Polytope, V: np.ndarray, tol: float) -> np.ndarray:
    """The distinct lines (unit rows, one sign) of the facet normals of ``P_i`` and of the
    directions of the span ``V`` in which it is flat, in the coordinates of ``V``."""
    e = V.shape[1]
    a = P_i.halfspaces[:, :-1] @ V
    a = a[np.linalg.norm(a, axis=1) > PARALLEL]
    c, S = _span(P_i, tol)
    flat = _complement(V.T @ S) if S.shape[1] else np.eye(e)
    L = np.concatenate([a / np.linalg.norm(a, axis=1)[:, None], flat.T]) if len(a) or flat.size else np.zeros((0, e))
    L = L * np.sign(L[np.arange(len(L)), np.argmax(np.abs(L), axis=1)])[:, None]
    return _distinct(L, 1e-10)


def _independent_sets(L: np.ndarray, e: int) -> dict[int, np.ndarray]:
    """The linearly independent sets of rows of ``L``, by size 1..e, as index arrays (c, size)."""
    out: dict[int, np.ndarray] = {}
    for size in range(1, min(e, len(L)) + 1):
        keep = []
        for idx in _subsets(len(L), size):
            sm = np.linalg.svd(L[idx], compute_uv=False)
            keep.append(idx[sm[:, -1] > PARALLEL])
        out[size] = np.concatenate(keep) if keep else np.zeros((0, size), dtype=np.intp)
    return out


def _support_hull(
    c0: np.ndarray,
    G: np.ndarray,
    vsets: list[np.ndarray],
    Q: np.ndarray,
    tol: float,
    translational: int | None,
    notes: list[str],
    budget: _Budget,
) -> Polytope:
    """The polytope ``c0 + G [-1, 1]^n + conv(vsets[0]) + conv(vsets[1]) + ...``, exactly, from its
    support points: start from those in the coordinate directions and a few more, take their
    hull, and add the support point of every facet that does not support the sum, until each
    one does (then the hull is the sum: it lies inside, and the sum inside its facets)."""
    d = len(c0)
    spread = [G] + [(V - V.mean(axis=0)).T for V in vsets]
    D = np.concatenate(spread, axis=1)
    Ud, s, _ = np.linalg.svd(D, full_matrices=False)
    scale = float(s[0]) if s.size else 0.0
    e = int(np.sum(s > tol * max(1.0, scale)))
    V = Ud[:, :e]
    c = c0 + sum((Vs.mean(axis=0) for Vs in vsets), np.zeros(d))
    G = G[:, np.linalg.norm(G, axis=0) > 0.0]
    bound = math.prod([len(Vs) for Vs in vsets]) * (max_vertices(2 * G.shape[1], e) if G.shape[1] else 1)
    budget.claim(estimate("sum", bound, e), f"the Minkowski sum of {len(vsets) + (G.shape[1] > 0)} limbs' polytopes in {e} dimensions")

    def points(Nrm: np.ndarray) -> np.ndarray:  # support points (f, e) in the span coordinates
        out = np.empty((len(Nrm), e))
        for at in range(0, len(Nrm), CHUNK):
            Dd = Nrm[at : at + CHUNK] @ V.T  # (c, d)
            p = c0 + np.sign(Dd @ G) @ G.T
            for Vs in vsets:
                p = p + Vs[np.argmax(Dd @ Vs.T, axis=1)]
            out[at : at + CHUNK] = (p - c) @ V
        return out

    if e <= 1:
        X = points(np.array([[1.0], [-1.0]]))[:, :e] if e else np.zeros((1, 0))
        return _hull(c + X @ V.T, Q, tol, translational, notes, "minkowski sum", budget)
    # many directions first (cheap: one product each), so that the hulls below are few
    rng = np.random.default_rng(0)
    start = np.vstack([np.eye(e), -np.eye(e), rng.normal(size=(min(SAMPLES, 40 * max(bound, 1)), e))])
    X = _distinct(points(start / np.linalg.norm(start, axis=1)[:, None]), tol * max(1.0, scale))
    eps = 1e-9 * max(1.0, scale)
    what = f"the hull of the Minkowski sum of {len(vsets) + (G.shape[1] > 0)} limbs' polytopes in {e} dimensions"
    while True:
        budget.claim(estimate("hull", len(X), e), f"{what}, {len(X):,} support points")
        hull = _convex_hull(X)
        eq = hull.equations
        out = np.einsum("ij,ij->i", points(eq[:, :e]), eq[:, :e]) + eq[:, e] > eps
        budget.tick(len(X))
        if not out.any():
            break
        new = _distinct(points(eq[out, :e]), tol * max(1.0, scale))
        # a point already taken (a sliver facet's normal, off by rounding) is not added twice
        far = np.ones(len(new), dtype=bool)
        for at in range(0, len(new), 256):
            gap = np.linalg.norm(new[at : at + 256, None, :] - X[None, :, :], axis=2).min(axis=1)
            far[at : at + 256] = gap > eps
        if not far.any():
            break
        if len(X) + int(far.sum()) > bound + 2 * e:
            raise PolytopeNotComputed(f"the Minkowski sum of the limbs' polytopes did not close after {len(X):,} support points")
        X = np.vstack([X, new[far]])
    Y = c + X[hull.vertices] @ V.T
    eq = _distinct(eq, tol * max(1.0, float(np.abs(X).max())))
    A = eq[:, :e] @ V.T
    hs = np.c_[A, A @ c - eq[:, e]]
    thr = tol * max(1.0, scale)
    return _finish(Y, hs, float(hull.volume), e, V, c, thr, Q, tol, translational, notes, "minkowski sum")


# --- halfspaces and hulls --------------------------------------------------------------------


def _halfspace_vertices(H: np.ndarray, b: np.ndarray, tol: float, notes: list[str]) -> np.ndarray | None:
    """Vertices (n, r) of ``{z : H z <= b}`` (bounded), or None when it is empty; a flat one in its
    affine span, found by linear programs (its dimension goes into ``notes``)."""
    from scipy.optimize import linprog

    r = H.shape[1]
    nrm = np.linalg.norm(H, axis=1)
    zero = nrm <= tol * max(1.0, float(nrm.max(initial=0.0)))
    H, b, b_zero = H[~zero] / nrm[~zero, None], b[~zero] / nrm[~zero], b[zero]
    scale = max(1.0, float(np.abs(b).max(initial=0.0)), float(np.abs(b_zero).max(initial=0.0)))
    thr, slack = tol * scale, max(tol, 1e-7) * scale  # slack: linprog's feasibility tolerance
    if (b_zero < -slack).any():
        return None
    if r == 0:
        return np.zeros((1, 0))
    if r == 1:  # an interval
        low, up = np.max(b[H[:, 0] < 0] / H[H[:, 0] < 0, 0]), np.min(b[H[:, 0] > 0] / H[H[:, 0] > 0, 0])
        if low > up + slack:
            return None
        if up - low <= thr:
            notes.append("the limits meet in a single point")
            return np.array([[0.5 * (low + up)]])
        return np.array([[low], [up]])

    if (b > thr).all():  # 0 inside, clear of every halfspace: no centre to look for
        return _distinct(_intersect(H, b, np.zeros(r)), thr)

    def lp(c: np.ndarray, A_ub: np.ndarray, bounds: list) -> np.ndarray | None:
        res = linprog(c, A_ub=A_ub, b_ub=b, bounds=bounds, method="highs")
        if res.status not in (0, 2):
            raise PolytopeNotComputed(f"a linear program of the polytope failed ({_first_line(res.message)})")
        return res.x if res.status == 0 else None

    cheb = lp(np.r_[np.zeros(r), -1.0], np.c_[H, np.ones(len(b))], [(None, None)] * r + [(0.0, None)])
    if cheb is None:
        return None
    z0, rho = cheb[:r], cheb[r]
    if rho > thr:
        return _distinct(_intersect(H, b, z0), thr)
    D = np.zeros((r, 0))  # the affine span z0 + span D: directions along which the set extends
    while D.shape[1] < r:
        C = np.linalg.svd(np.eye(r) - D @ D.T)[0][:, : r - D.shape[1]]
        for e in C.T:
            lo_z, hi_z = (lp(s * e, H, [(None, None)] * r) for s in (1, -1))
            if lo_z is None or hi_z is None:  # the set holds z0: only numerical trouble
                raise PolytopeNotComputed("a linear program of the polytope found no point in a nonempty set")
            if abs(e @ (hi_z - lo_z)) > thr:
                v = (hi_z - lo_z) - D @ (D.T @ (hi_z - lo_z))
                D = np.c_[D, v / np.linalg.norm(v)]
                break
        else:
            break
    if D.shape[1] == r:
        return _distinct(_intersect(H, b, z0), thr)
    notes.append(f"the limits meet in a {D.shape[1]}-dimensional set only (of {r} dimensions)")
    W = _halfspace_vertices(H @ D, b - H @ z0, tol, [])
    return None if W is None else z0 + W @ D.T


def _first_line(message: object) -> str:
    return str(message).strip().splitlines()[0][:120] if str(message).strip() else "no message"


QHULL_RETRIES = (None, "Qs Qx", "Qs Qx Q12", "Qx Q12")
"""The options qhull is tried with in turn (None: scipy's default): ``Qs`` (the initial simplex
from all points) avoids most failures of degenerate input (qhull's QH6271), ``Q12`` accepts
wide merges; each result is checked (every point within every facet) before it is kept.
Joggling (``QJ``) is never used: it would move the points."""


def _intersect(H: np.ndarray, b: np.ndarray, z0: np.ndarray) -> np.ndarray:
    """The vertices of ``{z : H z <= b}`` about an interior point ``z0`` (qhull's halfspace
    intersection), or PolytopeNotComputed when qhull cannot take them. A result is kept only
    if every vertex satisfies every halfspace (a wide merge that moved one is tried again)."""
    from scipy.spatial import HalfspaceIntersection, QhullError

    slack = 1e-9 * max(1.0, float(np.abs(b).max(initial=0.0)))
    for options in QHULL_RETRIES:
        try:
            X = HalfspaceIntersection(np.c_[H, -b], z0, qhull_options=options).intersections
        except (QhullError, ValueError):
            continue
        if np.isfinite(X).all() and (X @ H.T - b).max(initial=0.0) <= slack * max(1.0, float(np.abs(X).max(initial=0.0))):
            return X
    raise PolytopeNotComputed(f"qhull could not intersect {len(b)} halfspaces in {H.shape[1]} dimensions")


def _convex_hull(X: np.ndarray):
    """scipy's ConvexHull of the points ``X`` (full-dimensional), or PolytopeNotComputed. A hull
    is kept only if every point lies within every facet (a wide merge can leave some out)."""
    from scipy.spatial import ConvexHull, QhullError

    tol = 1e-9 * max(1.0, float(np.abs(X).max(initial=0.0)))
    for options in QHULL_RETRIES:
        try:
            hull = ConvexHull(X, qhull_options=options)
        except (QhullError, ValueError):
            continue
        eq = hull.equations
        # the points against the facets a block at a time (the whole product can be gigabytes)
        step = max(1, (1 << 22) // max(1, len(X)))
        if all((X @ eq[at : at + step, :-1].T + eq[at : at + step, -1]).max(initial=0.0) <= tol for at in range(0, len(eq), step)):
            return hull
    raise PolytopeNotComputed(f"qhull could not take the hull of {len(X)} points in {X.shape[1]} dimensions")


def _distinct(X: np.ndarray, thr: float) -> np.ndarray:
    """The rows of ``X`` without repeats: rows equal on a grid of ``10 thr`` count as one (the
    first is kept, in order). qhull gives a facet once per simplex of it, and vertices twice."""
    if len(X) == 0:
        return X
    _, first = np.unique(np.round(X / (10.0 * max(thr, 1e-300))), axis=0, return_index=True)
    return X[np.sort(first)]


def _hull(
    Y: np.ndarray,
    Q: np.ndarray,
    tol: float,
    translational: int | None,
    notes: list[str],
    method: str = "vertex enumeration",
    budget: _Budget | None = None,
) -> Polytope:
    """The polytope of the points ``Y`` (n, d), orthogonal to ``Q`` (d, u), in their affine span."""
    d = Y.shape[1]
    c = Y.mean(axis=0)
    _, s, Vt = np.linalg.svd(Y - c, full_matrices=False)
    thr = tol * max(1.0, s[0] if s.size else 0.0)
    k = int(np.sum(s > thr))
    V = Vt[:k].T
    X = (Y - c) @ V
    if k == 0:
        vertices, hs, volume = c[None], np.zeros((0, d + 1)), 0.0
    elif k == 1:
        i, j = int(np.argmin(X[:, 0])), int(np.argmax(X[:, 0]))
        v, lo, hi = V[:, 0], X[i, 0], X[j, 0]
        vertices, volume = Y[[i, j]], float(hi - lo)
        hs = np.array([np.r_[v, v @ c + hi], np.r_[-v, -(v @ c) - lo]])
    else:
        hull = _convex_hull(X)
        vertices, volume = Y[hull.vertices], float(hull.volume)
        eq = _distinct(hull.equations, tol * max(1.0, float(np.abs(X).max())))
        a = eq[:, :k] @ V.T
        hs = np.c_[a, a @ c - eq[:, k]]
    return _finish(vertices, hs, volume, k, V, c, thr, Q, tol, translational, notes, method)


def _finish(
    vertices: np.ndarray,
    hs: np.ndarray,
    volume: float,
    k: int,
    V: np.ndarray,
    c: np.ndarray,
    thr: float,
    Q: np.ndarray,
    tol: float,
    translational: int | None,
    notes: list[str],
    method: str,
) -> Polytope:
    """The polytope of its vertices and facets, with its radii and notes: ``k`` the dimension of
    its affine span ``c + span V``, ``thr`` the tolerance of distances to that span."""
    d = len(c)
    if k < d - Q.shape[1]:
        shape = {0: " (a point)", 1: " (a segment)"}.get(k, "")
        notes.append(f"flat: {k}-dimensional{shape} in a {d - Q.shape[1]}-dimensional subspace")
    groups = _groups(d, translational)
    radii: dict[str, float] = {}
    outside: list[str] = []
    off_span = np.linalg.norm(c - V @ (V.T @ c)) > thr
    b_min = float(hs[:, -1].min()) if len(hs) else math.inf
    b_thr = tol * max(1.0, float(np.abs(hs[:, -1]).max()) if len(hs) else 0.0)
    for name, idx in groups.items():
        E = np.eye(d)[:, idx]
        if off_span or b_min <= b_thr:
            radii[name] = 0.0
        elif np.linalg.norm(E - Q @ (Q.T @ E)) <= math.sqrt(tol):
            radii[name] = math.inf
        elif np.linalg.norm(E - V @ (V.T @ E) - Q @ (Q.T @ E)) > math.sqrt(tol):
            radii[name] = 0.0
            outside.append({"all": "directions"}.get(name, f"{name}s"))
        else:
            g = np.linalg.norm(hs[:, idx], axis=1)
            ok = g > math.sqrt(tol)
            radii[name] = float(np.min(hs[ok, -1] / g[ok])) if ok.any() else math.inf
    if outside:
        notes.append(f"some pure {' and '.join(outside)} lie outside its span: inscribed radius 0")
    if off_span or b_min < -b_thr:
        notes.append("0 is outside the polytope: inscribed radius 0")
    elif b_min <= b_thr:
        notes.append("0 is on the boundary of the polytope: inscribed radius 0")
    return Polytope(vertices, hs, Q.T.copy(), k, volume, radii, notes, None, method)


# --- the measures of many small polytopes at once (sweeps) ------------------------------------


def stack_measures(
    kind: str,
    layout,
    J: np.ndarray,
    G_p: np.ndarray,
    G_c: np.ndarray,
    offset: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    *,
    tol: float = 1e-9,
) -> tuple[np.ndarray, np.ndarray]:
    """The measures ``(volume, radius of translations, radius of rotations, unbounded count)`` of
    the velocity (``kind="velocity"``) or force polytope at every point of a stack, computed
    together for the points where the polytope is a zonotope spanning at most 3 dimensions, as
    :func:`velocity_polytope` and :func:`force_polytope` would give them; NaN elsewhere.

    Parameters
    ----------
    layout : the :class:`~manipcli.analysis.Layout` of the stack (joints, rows, length scale).
    J : (b, t, q); ``G_p``, ``G_c`` : (b, d, t), the grasp matrices about ``p`` and about the
        centroid; ``offset`` : (b, 3), ``p`` minus the centroid.
    lo, hi : the actuated joints' limits (q_a,), in the analysis's units.

    Returns
    -------
    values (b, 4), and done (b,): where the values were computed here (the others need the
    polytope one point at a time).
    """
    b, t, _ = J.shape
    d = G_p.shape[1]
    act = np.asarray(layout.actuated)
    Du, Dq, R = layout.dimensionless(d, t)
    Ja = R[:, None] * J[:, :, act] * Dq[act]
    Jp = R[:, None] * J[:, :, ~act] * Dq[~act]
    GT = R[:, None] * np.swapaxes(G_c, 1, 2) * Du
    values = np.full((b, 4), np.nan)
    done = np.zeros(b, dtype=bool)
    if not b:
        return values, done
    dec = decide(np.concatenate([Ja, Jp, -GT], axis=2), None, "[J_a J_p -G^T]", tol=tol)
    na, q = Ja.shape[2], Ja.shape[2] + Jp.shape[2]
    if kind == "velocity":
        lo_, hi_ = lo / Dq[act], hi / Dq[act]
        r = offset / layout.length_scale
        move = moved_reference(r, layout.planar)[0]  # v_p = v_c + w x r
        groups = [(np.nonzero(dec.rank == rk)[0], int(rk)) for rk in np.unique(dec.rank)]
        parts = []
        for idx, rk in groups:
            N = dec.ker(idx, rk)
            parts.append((idx, Du[:, None] * (move[idx] @ N[:, q:]), N[:, :na]))
    else:
        lo_, hi_ = lo * Dq[act], hi * Dq[act]
        dec_p = decide(Jp, dec.threshold, "J_p")
        parts = []
        for rk in np.unique(dec_p.rank):
            idx = np.nonzero(dec_p.rank == rk)[0]
            T = dec_p.coker(idx, int(rk))
            parts.append((idx, G_p[idx] @ (R[:, None] * T), -np.swapaxes(Ja[idx], 1, 2) @ T))
    groups_t = _groups(d, 2 if layout.planar else 3)
    for idx, A, B in parts:
        k, m = B.shape[1], B.shape[2]
        if k == 0 or m < k:
            continue
        U_B, s_B, Vt_B = np.linalg.svd(B, full_matrices=True)
        full = np.sum(s_B > tol * np.maximum(1.0, s_B[:, :1]), axis=1) == k
        thr_A = tol * np.maximum(1.0, np.linalg.norm(A, 2, axis=(1, 2)))
        K = np.swapaxes(Vt_B[:, k:], 1, 2)  # (p, m, m - k)
        if m > k:
            Uq, s_q, _ = np.linalg.svd(A @ K, full_matrices=False)
            u = np.sum(s_q > thr_A[:, None], axis=1)
        else:
            Uq, u = np.zeros((len(idx), d, 0)), np.zeros(len(idx), dtype=int)
        for uu in np.unique(u[full]):
            sel = np.nonzero(full & (u == uu))[0]
            Q = Uq[sel, :, :uu]
            A_s = A[sel] - Q @ (np.swapaxes(Q, 1, 2) @ A[sel])
            C = A_s @ np.swapaxes(Vt_B[sel, :k], 1, 2)  # (p, d, k)
            M = C @ np.swapaxes(U_B[sel] / s_B[sel][:, None, :], 1, 2)  # C S^-1 U^T
            centre = M @ (0.5 * (lo_ + hi_))
            gens = M * (0.5 * (hi_ - lo_))
            vals, ok = _zonotope_measures(centre, gens, Q, tol, groups_t)
            values[idx[sel[ok]]] = np.c_[vals[ok], np.full(int(ok.sum()), uu)]
            done[idx[sel[ok]]] = True
    return values, done


def _zonotope_measures(c: np.ndarray, G: np.ndarray, Q: np.ndarray, tol: float, groups: dict[str, np.ndarray]):
    """Volume and radii (p, 3) of the zonotopes ``c + G [-1, 1]^n`` (p, d, n) orthogonal to ``Q``
    (p, d, u), as :func:`_zonotope` and :func:`_finish` compute them, where they span at most 3
    dimensions (``ok``)."""
    p, d, n = G.shape
    out = np.full((p, 3), np.nan)
    ok = np.zeros(p, dtype=bool)
    Ug, s, _ = np.linalg.svd(G, full_matrices=False)
    scale = s[:, 0] if s.shape[1] else np.zeros(p)
    e_all = np.sum(s > tol * np.maximum(1.0, scale)[:, None], axis=1)
    for e in np.unique(e_all):
        if e > 3:
            continue
        sel = np.nonzero(e_all == e)[0]
        V = Ug[sel, :, :e]
        X = np.swapaxes(V, 1, 2) @ G[sel]  # (s, e, n)
        L = np.linalg.norm(X, axis=1)
        X = np.where(L[:, None, :] > tol * np.maximum(1.0, L.max(axis=1))[:, None, None], X, 0.0)
        if e == 0:
            vol = np.zeros(len(sel))
            a = np.zeros((len(sel), 0, 0))
        elif e == 1:
            vol = 2.0 * np.abs(X[:, 0]).sum(axis=1)
            a = np.broadcast_to(np.array([[1.0], [-1.0]]), (len(sel), 2, 1))
        else:
            subs = np.array(list(itertools.combinations(range(n), int(e))), dtype=np.intp)
            vol = np.abs(np.linalg.det(np.moveaxis(X[:, :, subs], 2, 1))).sum(axis=1) * 2.0**e
            if e == 2:
                a = np.stack([-X[:, 1], X[:, 0]], axis=2)  # (s, n, 2): normal to each generator
            else:
                pairs = np.array(list(itertools.combinations(range(n), 2)), dtype=np.intp)
                a = np.cross(np.swapaxes(X[:, :, pairs[:, 0]], 1, 2), np.swapaxes(X[:, :, pairs[:, 1]], 1, 2))
            na = np.linalg.norm(a, axis=2)
            Ln = np.linalg.norm(X, axis=1)
            ref = Ln.max(axis=1)[:, None] ** (e - 1)
            a = np.where((na > PARALLEL * ref)[:, :, None], a / np.where(na > 0, na, 1.0)[:, :, None], np.nan)
            a = np.concatenate([a, -a], axis=1)
        # facets a . y <= b in span coordinates (about the centre), then in task coordinates
        b_rel = np.abs(a @ X).sum(axis=2) if e else np.zeros((len(sel), 0))
        A_task = a @ np.swapaxes(V, 1, 2)  # (s, f, d)
        cs = c[sel]
        b_task = np.einsum("sfd,sd->sf", A_task, cs) + b_rel
        thr = tol * np.maximum(1.0, scale[sel])
        off_span = np.linalg.norm(cs - np.einsum("sde,se->sd", V, np.einsum("sde,sd->se", V, cs)), axis=1) > thr
        valid = ~np.isnan(b_task)
        b_min = np.where(valid, b_task, np.inf).min(axis=1, initial=np.inf)
        b_thr = tol * np.maximum(1.0, np.where(valid, np.abs(b_task), 0.0).max(axis=1, initial=0.0))
        radii = np.full((len(sel), 2), np.nan)
        for col, (_name, gidx) in enumerate(groups.items()):
            E = np.eye(d)[:, gidx]
            Qs = Q[sel]
            inQ = np.linalg.norm(E - Qs @ (np.swapaxes(Qs, 1, 2) @ E), axis=(1, 2)) <= math.sqrt(tol)
            rest = E - V @ (np.swapaxes(V, 1, 2) @ E) - Qs @ (np.swapaxes(Qs, 1, 2) @ E)
            outside = np.linalg.norm(rest, axis=(1, 2)) > math.sqrt(tol)
            g = np.linalg.norm(A_task[:, :, gidx], axis=2)
            good = valid & (g > math.sqrt(tol))
            ratio = np.where(good, b_task / np.where(good, g, 1.0), np.inf).min(axis=1, initial=np.inf)
            radius = np.where(inQ, np.inf, np.where(outside, 0.0, ratio))
            radii[:, col] = np.where(off_span | (b_min <= b_thr), 0.0, radius)
        out[sel] = np.c_[vol, radii]
        ok[sel] = True
    return out, ok
