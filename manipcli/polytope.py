"""Velocity and force polytopes of the actuator limits, for closed chains with passive joints.

Both are images ``P = {A x : lo <= B x <= hi}`` of a box of actuator limits: the velocity
polytope with ``x`` the coordinates of a rigid-body motion ``[q_a'; q_p'; u']`` in a basis of
``N = ker [J_a J_p -G^T]`` (``B`` its actuated rates, ``A`` its object twist), the force polytope
with ``x`` the coordinates of an equilibrium contact force ``t`` in a basis of ``T = ker J_p^T``
(``B`` the actuator torques ``tau_a = -J_a^T t``, ``A`` the wrench ``w = G t``). Motions with
``B x = 0`` cost no actuator effort, so ``P`` is unbounded along ``A ker B``; the rest, its
projection on the complement of those directions, is a bounded polytope of its own dimension.
scipy does the geometry (``linprog``, ``HalfspaceIntersection``, ``ConvexHull``); it is imported
when a polytope is computed.

References
----------
A. Bicchi, D. Prattichizzo, ICRA 1998, eqs. (2) and (12); ``docs/conventions.md`` for the signs.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from .assembly import Assembly, skew
from .errors import AnalysisError
from .subspaces import decide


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
    """

    vertices: np.ndarray
    halfspaces: np.ndarray
    unbounded: np.ndarray
    dimension: int
    volume: float
    inscribed_radius: dict[str, float]
    notes: list[str]


def image_polytope(A, B, lo, hi, *, tol: float = 1e-9, translational: int | None = None) -> Polytope:
    """The polytope ``{A x : lo <= B x <= hi}``.

    Parameters
    ----------
    A : shape (d, m), the map to task coordinates.
    B : shape (k, m), the limited quantities; ``lo``, ``hi`` shape (k,) (or scalars), ``lo <= hi``.
    tol : relative tolerance of the rank decisions (of ``B``, of ``A ker B``, of the affine span of
        the vertices): singular values at or below ``tol * max(1, sigma_max)`` count as zero.
    translational : how many leading task components are translations (default 2 of 3, 3 of 6).

    Notes
    -----
    With ``B = U S V^T`` of rank ``r``, ``x = V_r z + K w``: ``P`` is unbounded along ``A K`` and its
    bounded part is the image of ``Z = {z : lo <= U_r S_r z <= hi}`` under ``(I - Q Q^T) A V_r``
    (``Q`` orthonormal on ``A K``). With ``r = k`` the vertices of ``Z`` are the images of the box's;
    otherwise ``Z`` is the intersection of halfspaces about its Chebyshev centre (``linprog``), in
    the affine span of ``Z`` when it is flat. The hull is taken in the coordinates of the affine
    span of the image (dimensions 0 and 1 by hand), so that a flat polytope has its own volume.

    Examples
    --------
    The square ``[-1, 1]^2`` stretched by 2 along ``y`` (area 8, inscribed radius 1); the square
    with ``|x + y| <= 1`` too, a hexagon (its corners ``(1, 1)`` and ``(-1, -1)`` cut, area 3):

    >>> P = image_polytope([[1.0, 0.0], [0.0, 2.0]], np.eye(2), -1.0, 1.0)
    >>> P.dimension, P.volume, P.inscribed_radius, len(P.vertices)
    (2, 8.0, {'all': 1.0}, 4)
    >>> P = image_polytope(np.eye(2), [[1, 0], [0, 1], [1, 1]], -1.0, [1.0, 1.0, 1.0])
    >>> len(P.vertices), round(P.volume, 12), P.notes
    (6, 3.0, ['the components of B x are coupled (rank 2 of 3)'])
    """
    A, B = np.atleast_2d(np.asarray(A, dtype=float)), np.atleast_2d(np.asarray(B, dtype=float))
    if A.ndim != 2 or B.ndim != 2 or B.shape[1] != A.shape[1]:
        raise AnalysisError(f"A and B need as many columns, got shapes {A.shape} and {B.shape}")
    lo_, hi_ = _limits(lo, hi, B.shape[0], "lo", "hi")
    return _image(A, B, lo_, hi_, tol, translational, ("the image of ker B", "the components of B x"))


def velocity_polytope(asm: Assembly, qd_min, qd_max, *, tol: float = 1e-9) -> Polytope:
    """The object twists ``u`` at ``p`` reachable with actuated rates in ``[qd_min, qd_max]``.

    ``V = {u : J_a q_a' + J_p q_p' = G^T u, qd_min <= q_a' <= qd_max}`` (eq. 2): ``image_polytope``
    with ``x`` in a basis of ``N = ker [J_a J_p -G^T]``, ``B`` its rows ``q_a'``, ``A`` its rows ``u``.
    It is unbounded along the indeterminate twists (object motions with the actuators locked).

    Parameters
    ----------
    asm : the assembled constraint (:func:`manipcli.matrices`).
    qd_min, qd_max : limits of the actuated joints' rates in file order, shape (q_a,) or scalars
        (rad/s for revolute, length/s for prismatic joints); a range need not contain 0.
    tol : rank tolerance. ``N`` is decided as the analysis decides it: on the constraint about
        the mechanism's centroid, lengths in units of its size, ``tol`` relative to
        ``max(1, sigma_max)``; the twists are then moved to ``p``.

    Returns
    -------
    Polytope
        In the twist components of ``asm.twist_labels`` (``vx, vy, wz`` or ``vx .. wz``).
    """
    Ja, Jp, _, dec, D = _dimensionless(asm, tol)
    N = dec.ker(np.zeros(1, dtype=int), int(dec.rank[0]))[0]
    r = (asm.reference_point - asm.centre) / asm.length_scale
    move = np.eye(asm.d)  # v_p = v_c + w x r in the dimensionless variables
    if asm.planar:
        move[0, 2], move[1, 2] = -r[1], r[0]
    else:
        move[:3, 3:] = -skew(r[None])[0]
    q = Ja.shape[1] + Jp.shape[1]
    lo, hi = _limits(qd_min, qd_max, Ja.shape[1], "qd_min", "qd_max")
    A = D["u"][:, None] * (move @ N[q:])
    words = ("indeterminate twists (object motions with the actuators locked)", "the actuated rates")
    return _image(A, N[: Ja.shape[1]], lo / D["qa"], hi / D["qa"], tol, 2 if asm.planar else 3, words)


def force_polytope(asm: Assembly, tau_min, tau_max, *, tol: float = 1e-9) -> Polytope:
    """The object wrenches ``w`` about ``p`` the actuators balance within ``[tau_min, tau_max]``.

    ``W = {w = G t : J_p^T t = 0, tau_min <= tau_a <= tau_max}`` with ``tau_a = -J_a^T t``, the sign
    of the analysis (eqs. 12-13, ``docs/conventions.md``): ``tau_a`` the torques the actuators
    exert to balance the contact forces ``t``, ``w`` the wrench the contacts exert on the object.
    The passive joints are unloaded (``t`` in ``T = ker J_p^T``); ``W`` is unbounded along the
    structural wrenches ``G ker J^T`` (borne with no actuator torque). For a serial arm with ``p``
    at its tip, ``W = {w : -J^T w in [tau_min, tau_max]}`` with ``J`` its task Jacobian.

    Parameters
    ----------
    asm : the assembled constraint (:func:`manipcli.matrices`).
    tau_min, tau_max : limits of the actuator torques in file order, shape (q_a,) or scalars
        (force times length for revolute, force for prismatic joints).
    tol : rank tolerance; ``T`` is decided as in the analysis (:func:`velocity_polytope`).

    Returns
    -------
    Polytope
        In the wrench components of ``asm.wrench_labels`` (``fx, fy, mz`` or ``fx .. mz``).
    """
    Ja, Jp, _, dec, D = _dimensionless(asm, tol)
    dec_p = decide(Jp[None], dec.threshold, "J_p")
    T = dec_p.coker(np.zeros(1, dtype=int), int(dec_p.rank[0]))[0]  # t_nd; t = R t_nd
    lo, hi = _limits(tau_min, tau_max, Ja.shape[1], "tau_min", "tau_max")
    A = asm.G @ (D["t"][:, None] * T)
    words = ("structural wrenches (borne with no actuator torque)", "the actuator torques")
    return _image(A, -Ja.T @ T, lo * D["qa"], hi * D["qa"], tol, 2 if asm.planar else 3, words)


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


def _dimensionless(asm: Assembly, tol: float):
    """``J_a``, ``J_p``, ``G_c^T`` in the analysis's dimensionless variables (lengths in units of
    the mechanism's size, ``G`` about its centroid), the decision of ``[J_a J_p -G_c^T]`` and the
    scale factors ``u = Du u_nd``, ``q_a = Dqa q_nd``, ``t = R t_nd`` as ``D["u"], D["qa"], D["t"]``."""
    ell, s = asm.length_scale, 2 if asm.planar else 3
    Du = np.where(np.arange(asm.d) < s, ell, 1.0)
    Dq = np.where(asm.prismatic, ell, 1.0)
    R = np.where(np.arange(asm.t) < asm.n_force_rows, 1.0 / ell, 1.0)
    Ja = R[:, None] * asm.J_a * Dq[asm.actuated]
    Jp = R[:, None] * asm.J_p * Dq[~asm.actuated]
    GT = R[:, None] * asm.G_centre.T * Du
    dec = decide(np.concatenate([Ja, Jp, -GT], axis=1)[None], None, "[J_a J_p -G^T]", tol=tol)
    return Ja, Jp, GT, dec, {"u": Du, "qa": Dq[asm.actuated], "t": R}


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


def _image(A, B, lo, hi, tol: float, translational: int | None, words: tuple[str, str]) -> Polytope:
    d, k = A.shape[0], B.shape[0]
    notes: list[str] = []
    U_B, s_B, Vt_B = np.linalg.svd(B, full_matrices=True)
    r = int(np.sum(s_B > tol * max(1.0, s_B[0] if s_B.size else 0.0)))
    thr_A = tol * max(1.0, np.linalg.norm(A, 2) if A.size else 0.0)
    Q, s_K, _ = np.linalg.svd(A @ Vt_B[r:].T, full_matrices=False)
    Q = Q[:, : int(np.sum(s_K > thr_A))]
    BV = U_B[:, :r] * s_B[:r]  # B V_r, full column rank
    if r == k and k:
        box = np.array(list(itertools.product(*zip(lo, hi, strict=True))))
        Z: np.ndarray | None = np.linalg.solve(BV, box.T).T
    else:
        if r < k:
            notes.append(f"{words[1]} are {'held at 0' if r == 0 else 'coupled'} (rank {r} of {k})")
        Z = _halfspace_vertices(np.vstack([BV, -BV]), np.concatenate([hi, -lo]), tol, notes)
    if Z is None:
        notes.append(f"empty: {words[1]} cannot all lie within their limits")
        radii = dict.fromkeys(_groups(d, translational), 0.0)
        return Polytope(np.zeros((0, d)), np.zeros((0, d + 1)), np.zeros((0, d)), -1, 0.0, radii, notes)
    if Q.shape[1]:
        notes.insert(0, f"unbounded along {Q.shape[1]} direction{'s' if Q.shape[1] > 1 else ''}: {words[0]}")
    Y = Z @ ((A - Q @ (Q.T @ A)) @ Vt_B[:r].T).T
    return _hull(Y, Q, tol, translational, notes)


def _halfspace_vertices(H: np.ndarray, b: np.ndarray, tol: float, notes: list[str]) -> np.ndarray | None:
    """Vertices (n, r) of ``{z : H z <= b}`` (bounded), or None when it is empty; a flat one in its
    affine span, found by linear programs (its dimension goes into ``notes``)."""
    from scipy.optimize import linprog
    from scipy.spatial import HalfspaceIntersection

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
    def lp(c: np.ndarray, A_ub: np.ndarray, bounds: list) -> np.ndarray | None:
        res = linprog(c, A_ub=A_ub, b_ub=b, bounds=bounds, method="highs")
        if res.status not in (0, 2):
            raise AnalysisError(f"the polytope's linear program failed: {res.message}")
        return res.x if res.status == 0 else None

    cheb = lp(np.r_[np.zeros(r), -1.0], np.c_[H, np.ones(len(b))], [(None, None)] * r + [(0.0, None)])
    if cheb is None:
        return None
    z0, rho = cheb[:r], cheb[r]
    if rho > thr:
        return _distinct(HalfspaceIntersection(np.c_[H, -b], z0).intersections, thr)
    D = np.zeros((r, 0))  # the affine span z0 + span D: directions along which the set extends
    while D.shape[1] < r:
        C = np.linalg.svd(np.eye(r) - D @ D.T)[0][:, : r - D.shape[1]]
        for e in C.T:
            lo_z, hi_z = (lp(s * e, H, [(None, None)] * r) for s in (1, -1))
            assert lo_z is not None and hi_z is not None  # the set holds z0
            if abs(e @ (hi_z - lo_z)) > thr:
                v = (hi_z - lo_z) - D @ (D.T @ (hi_z - lo_z))
                D = np.c_[D, v / np.linalg.norm(v)]
                break
        else:
            break
    if D.shape[1] == r:
        return _distinct(HalfspaceIntersection(np.c_[H, -b], z0).intersections, thr)
    notes.append(f"the limits meet in a {D.shape[1]}-dimensional set only (of {r} dimensions)")
    W = _halfspace_vertices(H @ D, b - H @ z0, tol, [])
    return None if W is None else z0 + W @ D.T


def _distinct(X: np.ndarray, thr: float) -> np.ndarray:
    """The rows of ``X`` without repeats: rows equal on a grid of ``10 thr`` count as one (the
    first is kept, in order). qhull gives a facet once per simplex of it, and vertices twice."""
    if len(X) == 0:
        return X
    _, first = np.unique(np.round(X / (10.0 * max(thr, 1e-300))), axis=0, return_index=True)
    return X[np.sort(first)]


def _hull(Y: np.ndarray, Q: np.ndarray, tol: float, translational: int | None, notes: list[str]) -> Polytope:
    """The polytope of the points ``Y`` (n, d), orthogonal to ``Q`` (d, u), in their affine span."""
    from scipy.spatial import ConvexHull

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
        hull = ConvexHull(X)
        vertices, volume = Y[hull.vertices], float(hull.volume)
        eq = _distinct(hull.equations, tol * max(1.0, float(np.abs(X).max())))
        a = eq[:, :k] @ V.T
        hs = np.c_[a, a @ c - eq[:, k]]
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
    return Polytope(vertices, hs, Q.T.copy(), k, volume, radii, notes)
