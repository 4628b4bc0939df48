"""Compliance: the stiffness of contacts and joints, the internal forces it makes controllable,
preload. Plain matrices in, plain matrices out (``docs/compliance.md``).

The model, linearised about the configuration (``t``: the forces the limbs apply to the
object, in the rows of ``H``; ``x = [dq_a; dq_p; du]``; ``A = [J_a  J_p  -G^T]``):

- contact springs ``dt = K_c A x`` on the compliant contacts; ``A_R x = 0`` on the rigid ones
  (their forces are multipliers);
- joints: ``J^T dt + Kg_q x = dtau``, the torque of the joint's drive: a servo
  ``K_a (dr - dq_a)`` (``dr`` the set-point change; a rigid actuator has ``dq_a = dr``), a
  passive spring ``-K_p dq_p``, or 0 (a free passive joint). In the words of
  ``math.md`` (``tau_a = -J_a^T t``, the load of the contact forces on the joints) the servo is
  ``dtau_a = -J_a^T dt = -K_a (dr - dq_a) - Kg_a x``;
- the object: ``G dt + d(G t0) x = -dw``, ``dw`` a small external wrench at ``p``;
- ``Kg``: the geometric stiffness of a preload ``t0`` (the derivatives of ``J^T t0`` and
  ``G t0``, :func:`geometric_stiffness`).

Stacked, ``K x + A_R^T lam + E^T mu = f`` with ``K = A_S^T K_S A_S + K_joints + Kg`` and
``f = [K_a dr; 0; dw]``. Rigid parts are constraints: ``x = x_p + Z y`` with ``Z`` an
orthonormal basis of the kernel of the rigid rows, and ``Z^T K Z y = Z^T (f - K x_p)``; no
stiffness is ever inverted or replaced by a large number. Rank decisions are made in the
analysis's dimensionless variables (:meth:`manipcli.layout.Layout.dimensionless`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .analysis import Index
from .notices import Notice
from .subspaces import canonical_basis

if TYPE_CHECKING:  # pragma: no cover
    from .assembly import Assembly
    from .kinematics import Kinematics
    from .model import Mechanism

SYMMETRY_TOL = 1e-7
"""The relative tolerance of the symmetry of the object's stiffness: symmetric when
``|K - K^T|_F <= SYMMETRY_TOL |K|_F``, ``K`` the object stiffness in the analysis's
dimensionless variables (the central differences of the preload's geometric stiffness are good
to about 1e-10 relative, ``docs/compliance.md``)."""

FD_STEP = 1e-5
"""The relative step of the central differences of the geometric stiffness (of a radian, and
of the mechanism's length for translations)."""


def _null(M: np.ndarray, tol: float, cols: int) -> np.ndarray:
    """An orthonormal basis (cols, k) of the kernel of ``M`` (rows, cols), the rank decided at
    ``tol * max(1, sigma_max)``."""
    if M.shape[0] == 0:
        return np.eye(cols)
    _, s, Vt = np.linalg.svd(M)
    rank = int(np.sum(s > tol * max(1.0, float(s[0]) if s.size else 0.0)))
    return Vt[rank:].T.copy()


def _range(M: np.ndarray, threshold: float) -> np.ndarray:
    """An orthonormal basis of the range of ``M``, singular values above ``threshold`` kept."""
    if M.size == 0:
        return np.zeros((M.shape[0], 0))
    U, s, _ = np.linalg.svd(M, full_matrices=False)
    return U[:, : int(np.sum(s > threshold))].copy()


def _rank(M: np.ndarray, threshold: float) -> int:
    if M.size == 0:
        return 0
    return int(np.sum(np.linalg.svd(M, compute_uv=False) > threshold))


@dataclass(frozen=True)
class Springs:
    """The stiffnesses of a mechanism, in the analysis's order.

    ``contact_rows[i]``: the rows of ``J`` (and ``t``) of contact ``i``; ``contact[i]``: its
    stiffness matrix over those rows, or ``None`` (rigid). ``actuated[k]``: the servo stiffness
    of actuated joint ``k``, ``None`` (rigid); ``passive[k]``: the spring of passive joint
    ``k``, ``None`` (free)."""

    contact_rows: list[np.ndarray]
    contact: list[np.ndarray | None]
    actuated: list[float | None]
    passive: list[float | None]

    @property
    def given(self) -> bool:
        return any(k is not None for k in (*self.contact, *self.actuated, *self.passive))


@dataclass
class Compliance:
    """The compliance analysis of one configuration (physical units of the file).

    ``C`` (d, d): ``du = C dw`` at ``p`` (on the wrenches the grasp resists when some directions
    are free). ``stiffnesses`` (descending) and ``directions`` (rows, unit, task coordinates):
    the principal stiffnesses, eigenvalues of the symmetric part of the object stiffness on the
    object motions that are neither rigid nor free; ``free_directions`` (zero stiffness) and
    ``rigid_directions`` (infinite) counted apart. ``force_map`` (t, q_a): ``dr -> dt``;
    ``motion_map`` (d, q_a): ``dr -> du``; ``controllable`` (t, k): an orthonormal basis of the
    range of ``force_map``; ``rigid_setpoints`` (q_a, m): the set-point changes that change no
    contact force, ``rigid_motions`` (d, m) the object motions they make.
    """

    C: np.ndarray
    symmetric: bool
    stiffnesses: np.ndarray
    directions: np.ndarray
    free_directions: np.ndarray
    rigid_directions: np.ndarray
    force_map: np.ndarray
    motion_map: np.ndarray
    controllable: np.ndarray
    rigid_setpoints: np.ndarray
    rigid_motions: np.ndarray
    internal_force: Index
    preloaded: bool
    warnings: list[str] = field(default_factory=list)
    asymmetry: float = 0.0
    """``|K - K^T|_F / |K|_F`` of the object stiffness ``K`` (dimensionless variables);
    ``symmetric`` is ``asymmetry <= SYMMETRY_TOL``."""

    @property
    def dimension(self) -> int:
        """The number of controllable internal forces."""
        return int(self.controllable.shape[1])


def analyze_compliance(
    J_a: np.ndarray,
    J_p: np.ndarray,
    G: np.ndarray,
    springs: Springs,
    *,
    geometric: np.ndarray | None = None,
    W_t: np.ndarray | None = None,
    W_tau: np.ndarray | None = None,
    tol: float = 1e-9,
    Dx: np.ndarray | None = None,
    R: np.ndarray | None = None,
) -> Compliance:
    """The compliance of the plain matrices ``J_a`` (t, q_a), ``J_p`` (t, q_p), ``G`` (d, t)
    with the stiffnesses ``springs`` and the geometric stiffness ``geometric`` ((n + d) square
    in the order ``[q_a, q_p, u]``: rows the joint torques and minus the object wrench).

    ``Dx`` (q_a + q_p + d,) and ``R`` (t,): the dimensionless variables ``x = Dx x_nd``,
    ``t = R t_nd`` of the rank decisions (default: the file's units).
    """
    t, qa = J_a.shape
    qp, d = J_p.shape[1], G.shape[0]
    n = qa + qp
    Dx = np.ones(n + d) if Dx is None else np.asarray(Dx, float)
    R = np.ones(t) if R is None else np.asarray(R, float)
    W_t = np.eye(t) if W_t is None else W_t
    W_tau = np.eye(qa) if W_tau is None else W_tau
    notices: list[str] = []

    # --- everything dimensionless: x = Dx x_nd, t = R t_nd, so A_nd = R A Dx (docs/compliance.md)
    A = np.hstack([J_a, J_p, -G.T])
    A_nd = A * R[:, None] * Dx[None, :] if t else np.zeros((0, n + d))
    rigid_rows = np.concatenate([r for r, k in zip(springs.contact_rows, springs.contact, strict=True) if k is None] or [np.zeros(0, int)]).astype(int)
    soft = [(r, k) for r, k in zip(springs.contact_rows, springs.contact, strict=True) if k is not None]
    K_nd = np.zeros((n + d, n + d))
    for rows, Kc in soft:
        Kc_nd = Kc / np.outer(R[rows], R[rows])  # dt_nd = R^-1 K_c R^-1 (A_nd x_nd)
        K_nd += A_nd[rows].T @ Kc_nd @ A_nd[rows]
    joint_k = [*springs.actuated, *springs.passive]
    for j, k in enumerate(joint_k):
        if k is not None:
            K_nd[j, j] += k * Dx[j] ** 2
    preloaded = geometric is not None and bool(np.any(geometric))
    if geometric is not None:
        K_nd += geometric * np.outer(Dx, Dx)
    rigid_act = [j for j, k in enumerate(springs.actuated) if k is None]
    E = np.eye(n + d)[rigid_act]
    Cons = np.vstack([A_nd[rigid_rows], E])
    Z = _null(Cons, tol, n + d)  # (n + d, m): the motions the rigid parts allow
    Kr = Z.T @ K_nd @ Z
    k_scale = max(float(np.abs(K_nd).max()) if K_nd.size else 0.0, np.finfo(float).tiny)
    k_thr = tol * k_scale

    # --- object stiffness: Schur complement of the motions with the object locked
    U = Z[n:]  # (d, m)
    Ub = _range(U, tol)  # the object motions the rigid parts allow (orthonormal, nd)
    r = Ub.shape[1]
    Yc = _range(U.T, tol)  # (m, r): complement of ker U
    Nu = _null(U, tol, Z.shape[1]) if U.size else np.eye(Z.shape[1])
    T = Ub.T @ U @ Yc  # (r, r), invertible
    Kaa, Kab = Yc.T @ Kr @ Yc, Yc.T @ Kr @ Nu
    Kba, Kbb = Nu.T @ Kr @ Yc, Nu.T @ Kr @ Nu
    if Kbb.size:
        Kbb_pinv = np.linalg.pinv(Kbb, rcond=max(tol * k_scale / max(np.abs(Kbb).max(), k_thr), 1e-15))
        S = Kaa - Kab @ Kbb_pinv @ Kba
    else:
        S = Kaa
    Tinv = np.linalg.solve(T, np.eye(r)) if r else np.zeros((0, 0))
    Kobj_nd = Tinv.T @ S @ Tinv  # in the coordinates Ub^T du_nd
    k_norm = float(np.linalg.norm(Kobj_nd)) if Kobj_nd.size else 0.0
    asymmetry = float(np.linalg.norm(Kobj_nd - Kobj_nd.T)) / k_norm if k_norm > 0 else 0.0
    symmetric = asymmetry <= SYMMETRY_TOL
    if symmetric:
        Kobj_nd = 0.5 * (Kobj_nd + Kobj_nd.T)
    Du = Dx[n:]
    # free directions: the kernel of the object stiffness (nd), then in the task coordinates
    if r:
        _, sv, Vt = np.linalg.svd(Kobj_nd)
        n_free = int(np.sum(sv <= k_thr))
        free_nd = Ub @ Vt[r - n_free :].T if n_free else np.zeros((d, 0))
        keep = Vt[: r - n_free].T  # (r, r - free)
        C_nd = Ub @ keep @ np.linalg.solve(keep.T @ Kobj_nd @ keep, keep.T) @ Ub.T if r - n_free else np.zeros((d, d))
    else:
        n_free, free_nd, C_nd = 0, np.zeros((d, 0)), np.zeros((d, d))
    C = C_nd * np.outer(Du, Du)  # du = Du du_nd, dw_nd = Du dw
    free = _orth_cols(free_nd * Du[:, None])
    rigid = _null((Ub * Du[:, None]).T, 1e-12, d) if r < d else np.zeros((d, 0))
    rigid = rigid[:, : d - r]
    # principal stiffnesses: on the motions allowed and not free, in task coordinates
    moving = _orth_cols(Ub * Du[:, None])  # physical span of the allowed motions
    if moving.shape[1] - free.shape[1] > 0:
        Q = _orth_cols(moving - free @ (free.T @ moving)) if free.size else moving
        Q = Q[:, : moving.shape[1] - free.shape[1]]
        # the object stiffness in task coordinates on span Q: invert C there
        Cq = Q.T @ C @ Q
        Kq = np.linalg.solve(Cq, np.eye(Cq.shape[0]))
        ev, EV = np.linalg.eigh(0.5 * (Kq + Kq.T))
        order = np.argsort(-ev)
        stiff, dirs = ev[order], (Q @ EV[:, order]).T
        dirs = np.array([_sign(v) for v in dirs]).reshape(dirs.shape)
    else:
        stiff, dirs = np.zeros(0), np.zeros((0, d))
    if preloaded and np.any(stiff < 0):
        notices.append(Notice("compliance_unstable", count=int(np.sum(stiff < 0))))

    # --- set-points: dr -> x -> dt (Delta w = 0), every actuator's unit set-point change at
    # once (a column each: the least-squares solves take them as one right-hand side matrix)
    force_map = np.zeros((t, qa))
    motion_map = np.zeros((d, qa))
    rigid_cols = np.vstack([A_nd[rigid_rows], E]).T  # generalised forces of the multipliers
    undetermined = False
    F = np.zeros((n + d, qa))
    rhs = np.zeros((Cons.shape[0], qa))
    for k in range(qa):
        if springs.actuated[k] is None:
            rhs[len(rigid_rows) + rigid_act.index(k), k] = 1.0 / Dx[k]
        else:
            F[k, k] = springs.actuated[k] * Dx[k]  # K_a dr, as a dimensionless generalised force
    X_p = np.linalg.lstsq(Cons, rhs, rcond=None)[0] if Cons.shape[0] else np.zeros((n + d, qa))
    moves = np.ones(qa, dtype=bool)  # the set-points the rigid parts let change
    if Cons.shape[0] and qa:
        missed = np.linalg.norm(Cons @ X_p - rhs, axis=0)
        moves = missed <= 1e-8 * np.maximum(1.0, np.linalg.norm(rhs, axis=0))
        notices.extend(Notice("setpoint_locked", joint=k) for k in np.flatnonzero(~moves).tolist())
    B = Z.T @ (F - K_nd @ X_p)
    Y = np.linalg.lstsq(Kr, B, rcond=None)[0] if Kr.size else np.zeros((0, qa))
    if Kr.size and qa:
        left = np.linalg.norm(Kr @ Y - B, axis=0)
        undetermined = bool((moves & (left > 1e-8 * np.maximum(np.linalg.norm(B, axis=0), k_thr))).any())
    X = X_p + Z @ Y
    DT = np.zeros((t, qa))
    for rows, Kc in soft:
        DT[rows] = (Kc / np.outer(R[rows], R[rows])) @ (A_nd[rows] @ X)
    if rigid_cols.size and qa:
        mult = np.linalg.lstsq(rigid_cols, F - K_nd @ X, rcond=None)[0]
        DT[rigid_rows] = mult[: len(rigid_rows)]
    force_map[:, moves] = (DT * R[:, None])[:, moves]
    motion_map[:, moves] = (X[n:] * Du[:, None])[:, moves]
    if undetermined:
        notices.append(Notice("setpoint_free"))
    rigid_rank = _rank(A_nd[rigid_rows].T, tol) if len(rigid_rows) else 0
    if rigid_rank < len(rigid_rows):
        notices.append(Notice("rigid_hyperstatic", count=len(rigid_rows) - rigid_rank))
    Dqa = Dx[:qa]
    F_nd = force_map / R[:, None] * Dqa[None, :]
    f_thr = tol * max(1.0, float(np.linalg.norm(F_nd, 2)) if F_nd.size else 0.0)
    # the internal forces among them: range(F) ∩ ker G (all of range(F) without preload, where
    # G dt = 0 for every set-point change; with preload G dt = -d(G t0) x need not vanish)
    Bf = _range(F_nd, f_thr)
    G_nd = G * Du[:, None] * R[None, :]
    inside = Bf @ _null(G_nd @ Bf, tol, Bf.shape[1]) if Bf.size else Bf
    controllable = _orth_cols(inside * R[:, None])
    setp_nd = _null(F_nd, tol, qa) if F_nd.size else np.eye(qa)
    rigid_setpoints = _orth_cols(setp_nd * Dqa[:, None])
    if rigid_setpoints.size:  # the subspace's own basis, not the decomposition's (see canonical_basis) ...
        rigid_setpoints = canonical_basis(rigid_setpoints.T).T
    rigid_motions = motion_map @ rigid_setpoints  # ... and the motions of that very basis

    internal = internal_force_index(J_a, J_p, G, W_t, W_tau, tol=tol, R=R, Dq_a=Dx[:qa], Dq_p=Dx[qa:n], Du=Du)
    return Compliance(
        C, symmetric, stiff, dirs, free.T, rigid.T, force_map, motion_map, controllable,
        rigid_setpoints, rigid_motions, internal, preloaded, notices, asymmetry,
    )


def _orth_cols(M: np.ndarray) -> np.ndarray:
    """An orthonormal basis of the span of the columns of ``M`` (nearly dependent ones dropped)."""
    if M.size == 0:
        return M.reshape(M.shape[0], 0)
    U, s, _ = np.linalg.svd(M, full_matrices=False)
    return U[:, : int(np.sum(s > 1e-10 * max(float(s[0]), np.finfo(float).tiny)))]


def _sign(v: np.ndarray) -> np.ndarray:
    """``v`` with its largest component (to 12 digits, the first of equals) positive."""
    k = int(np.argmax(np.abs(np.round(v, 12)))) if v.size else 0
    return -v if v.size and v[k] < 0 else v


def internal_force_index(
    J_a: np.ndarray, J_p: np.ndarray, G: np.ndarray, W_t: np.ndarray, W_tau: np.ndarray, *,
    tol: float, R: np.ndarray, Dq_a: np.ndarray, Dq_p: np.ndarray, Du: np.ndarray,
) -> Index:
    """``lambda = |t|^2_Wt / |J_a^T t|^2_Wtau`` on the internal forces with the passive joints
    unloaded, ``T_h = ker G ∩ ker J_p^T``; the hyperstatic ones (``J_a^T t = 0`` too) are its
    infinite eigenvalues. Solved as ``D x = mu N x`` (``N`` definite), ``lambda = 1/mu``."""
    t, qa = J_a.shape
    M_nd = np.vstack([G * Du[:, None] * R[None, :], J_p.T * Dq_p[:, None] * R[None, :]])  # w_nd = Du w, tau_nd = Dq tau
    B = _null(M_nd, tol, t) * R[:, None]  # physical basis of T_h
    h = B.shape[1]
    if h == 0:
        z = np.zeros((0, t))
        return Index(np.zeros(0), 0, 0, z, np.zeros((0, qa)), z)
    Ja_nd = J_a.T * Dq_a[:, None]
    n_inf = h - _rank(Ja_nd @ (B / R[:, None]), tol * max(1.0, float(np.linalg.norm(Ja_nd * R[None, :], 2)) if qa else 1.0))
    N = B.T @ W_t @ B
    D = B.T @ J_a @ W_tau @ J_a.T @ B
    e, V = np.linalg.eigh(0.5 * (N + N.T))
    W = V / np.sqrt(e)[None, :]
    mu, X = np.linalg.eigh(0.5 * (W.T @ D @ W + (W.T @ D @ W).T))
    order = np.argsort(mu)  # ascending mu: the infinite lambdas first
    mu, X = mu[order], W @ X[:, order]
    fin = order.size - n_inf
    lam = 1.0 / mu[n_inf:][::-1] if fin else np.zeros(0)
    Xf = X[:, n_inf:][:, ::-1]
    task = (B @ Xf).T  # |t|_Wt^2 = 1/mu: scale to unit effort |J_a^T t|_Wtau = 1
    task = task / np.sqrt(np.maximum(mu[n_inf:][::-1], np.finfo(float).tiny))[:, None]
    task = np.array([_sign(v) for v in task]).reshape(fin, t)
    joint = task @ J_a
    inf_task = (B @ X[:, :n_inf]).T
    inf_task = np.array([_sign(v) for v in inf_task]).reshape(n_inf, t)
    return Index(lam, 0, n_inf, task, joint, inf_task)


# --- the file's side: the springs and the preload of a mechanism ----------------------------


def contact_rows(asm: Assembly, names: list[str]) -> list[np.ndarray]:
    """The rows of ``J`` of each contact (its force rows, then its moment rows)."""
    return [np.array([k for k, lb in enumerate(asm.row_labels) if lb.rpartition(".")[0] == c], dtype=int) for c in names]


def _matrix(spec: Any, size: int) -> np.ndarray:
    if isinstance(spec, (int, float)):
        return float(spec) * np.eye(size)
    M = np.array(spec, dtype=float)
    return np.diag(M) if M.ndim == 1 else M


def has_stiffness(mech: Mechanism) -> bool:
    """Whether the file gives some stiffness (the JSON then has the key ``compliance``)."""
    return any(c.stiffness is not None for c in mech.contacts) or any(j.stiffness is not None for _, _, j in mech.joints)


def springs_of(mech: Mechanism, asm: Assembly) -> Springs:
    """The stiffnesses of a validated file, in the analysis's units (a revolute joint's stiffness
    per radian, in a file in degrees: N·length/deg times 180/pi)."""
    rows = contact_rows(asm, [c.name for c in mech.contacts])
    contact = [None if c.stiffness is None else _matrix(c.stiffness, len(r)) for c, r in zip(mech.contacts, rows, strict=True)]
    by_name = {j.name: j for _, _, j in mech.joints}
    per_rad = 1.0 / mech.angle_scale

    def k_of(name: str) -> float | None:
        j = by_name[name]
        if j.stiffness is None:
            return None
        return float(j.stiffness) * (per_rad if j.type == "revolute" else 1.0)

    return Springs(rows, contact, [k_of(n) for n in asm.actuated_names], [k_of(n) for n in asm.passive_names])


def preload_of(mech: Mechanism, asm: Assembly) -> np.ndarray | None:
    """The preload ``t0`` (t,) of the file, or None when no contact has one."""
    if all(c.preload is None for c in mech.contacts):
        return None
    t0 = np.zeros(asm.t)
    for c, rows in zip(mech.contacts, contact_rows(asm, [c.name for c in mech.contacts]), strict=True):
        if c.preload is not None:
            t0[rows] = np.array(c.preload, dtype=float)
    return t0


def _rotation(w: np.ndarray) -> np.ndarray:
    """``exp(S(w))`` by Rodrigues' formula."""
    a = float(np.linalg.norm(w))
    if a == 0.0:
        return np.eye(3)
    k = w / a
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


def preload_loads(
    kin: Kinematics, asm: Assembly, t0: np.ndarray, q: np.ndarray, u: np.ndarray, q0: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The joint torques ``J^T t0`` (every joint variable) and the object wrench ``G t0`` of the
    preload when the joints are at ``q0 + q`` and the object at ``u`` from the configuration
    (``q0``: its joint variables, default the file's).

    The model of the preload (``docs/compliance.md``, "Preload"): each contact's force and moment
    ``H^T t0`` keep their directions in the link the contact is attached to (they turn with it),
    and act at the object's contact point, which moves with the object (``c = p + R(u) (c0 - p)``);
    the reference point ``p`` moves with the object. One configuration of
    :func:`preload_loads_stacked`.
    """
    tau, w = preload_loads_stacked(kin, asm, t0, np.asarray(q, float)[None], np.asarray(u, float)[None], q0)
    return tau[0], w[0]


def preload_loads_stacked(
    kin: Kinematics, asm: Assembly, t0: np.ndarray, Q: np.ndarray, U: np.ndarray, q0: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`preload_loads` of ``b`` displacements at once: the joints at ``q0 + Q[k]`` (``Q``
    (b, joints)) and the object at ``U[k]`` (``U`` (b, d)); returns the torques (b, joints) and
    the wrenches (b, d). The frames and the constraint of every displaced configuration come
    from one stacked evaluation."""
    from .assembly import constraint
    from .kinematics import Frames

    st = kin.structure
    s, ca = (2, 1) if st.planar else (3, 3)
    nc = len(st.contacts)
    b = len(Q)
    f0 = asm.H.T @ t0  # world forces (all contacts) then moments
    fr = st.frames((st.q0 if q0 is None else q0) + Q)
    lin = np.zeros((b, 3))
    rot = np.zeros((b, 3))
    if st.planar:
        lin[:, :2], rot[:, 2] = U[:, :2], U[:, 2]
    else:
        lin, rot = U[:, :3], U[:, 3:]
    p0 = kin.object_point
    c0 = kin.frames.points[0]
    P = p0 + lin  # (b, 3)
    points = P[:, None, :] + np.stack([(c0 - p0) @ _rotation(r).T for r in rot])
    frames = Frames(fr.links, fr.origins, fr.axes, points, fr.z, fr.x)
    con = constraint(st, frames, P, full=True)
    assert con.J_tilde is not None and con.G_tilde is not None
    f = np.broadcast_to(f0, (b, len(f0))).copy()
    for i, c in enumerate(st.contacts):
        R0 = kin.frames.links[c.limb][0, c.link, :3, :3]
        Rr = fr.links[c.limb][:, c.link, :3, :3] @ R0.T  # (b, 3, 3): how the contact's link turned
        f[:, i * s : (i + 1) * s] = Rr[:, :s, :s] @ f0[i * s : (i + 1) * s]
        if not st.planar:
            f[:, nc * s + i * ca : nc * s + (i + 1) * ca] = Rr @ f0[nc * s + i * ca : nc * s + (i + 1) * ca]
    tau = np.einsum("bij,bi->bj", con.J_tilde, f)
    w = np.einsum("bij,bj->bi", con.G_tilde, f)
    return tau, w


def geometric_stiffness(
    kin: Kinematics, asm: Assembly, t0: np.ndarray, *, step: float = FD_STEP, q0: np.ndarray | None = None
) -> np.ndarray:
    """``Kg`` ((q_a + q_p + d) square, order ``[q_a, q_p, u]``): the derivatives of the preload's
    joint torques (rows of the joints) and of minus its object wrench (rows of ``u``) with respect
    to the joints and the object's pose, by central differences of :func:`preload_loads` (step
    ``step`` radians, ``step`` times the mechanism's length for translations and prismatic
    joints; the error is of order ``step^2`` relative, ``docs/compliance.md``), every displaced
    configuration evaluated in one stack (:func:`preload_loads_stacked`)."""
    st = kin.structure
    nq = len(st.q0)
    d = asm.d
    s = 2 if st.planar else 3
    ell = asm.length_scale
    hq = np.where(st.prismatic, step * ell, step)
    hu = np.where(np.arange(d) < s, step * ell, step)
    h = np.concatenate([hq, hu])  # one step per column of [q; u]
    steps = np.diag(h)  # row k: the displacement of column k
    D = np.concatenate([steps, -steps])  # (2 (nq + d), nq + d): each column forward, then back
    tau, w = preload_loads_stacked(kin, asm, t0, D[:, :nq], D[:, nq:], q0)
    m = nq + d
    Kfull = (np.concatenate([tau[:m] - tau[m:], -(w[:m] - w[m:])], axis=1) / (2 * h[:, None])).T
    # rows [tau (joint order); -w], columns [q (joint order); u]
    order = np.concatenate([np.flatnonzero(st.actuated), np.flatnonzero(~st.actuated), nq + np.arange(d)])
    return Kfull[np.ix_(order, order)]


@dataclass(frozen=True)
class ComplianceInputs:
    """What the compliance of a file needs at any configuration: its springs (the rows of each
    contact do not change with the configuration), its preload and weights; small and
    picklable, for the sweep's chunks (:class:`manipcli.sweep.chunk.ChunkEvaluator`)."""

    springs: Springs
    preload: np.ndarray | None
    W_t: np.ndarray
    W_tau: np.ndarray
    tol: float

    @classmethod
    def of(cls, mech: Mechanism, asm: Assembly, tol: float) -> ComplianceInputs:
        from .model import weight_matrix

        return cls(springs_of(mech, asm), preload_of(mech, asm), weight_matrix(mech.weights.Wt, asm.t), mech.weight_matrices().W_tau, tol)

    def analyse(self, kin: Kinematics, asm: Assembly, q0: np.ndarray | None = None) -> Compliance:
        """The compliance of one configuration (:func:`analyze_compliance`), its warnings named
        (``q0``: its joint variables, default the file's)."""
        from .layout import Layout

        springs, t0 = self.springs, self.preload
        Kg = None if t0 is None else geometric_stiffness(kin, asm, t0, q0=q0)
        Du, Dq, R = Layout.of(asm).dimensionless(asm.d, asm.t)
        Dx = np.concatenate([Dq[asm.actuated], Dq[~asm.actuated], Du])
        out = analyze_compliance(
            asm.J_a, asm.J_p, asm.G, springs, geometric=Kg, W_t=self.W_t, W_tau=self.W_tau, tol=self.tol, Dx=Dx, R=R
        )
        if t0 is not None and asm.J_p.size:
            free = [k for k, v in enumerate(springs.passive) if v is None]
            tau_p = asm.J_p.T @ t0
            scale = max(float(np.abs(t0).max()), np.finfo(float).tiny) * asm.length_scale
            bad = [asm.passive_names[k] for k in free if abs(tau_p[k]) > 1e-9 * scale]
            if bad:
                out.warnings.append(Notice("preload_passive", joints=bad))
        named: list[str] = []
        for w in out.warnings:
            if isinstance(w, Notice) and w.code == "setpoint_locked":
                named.append(Notice("setpoint_locked", joint=asm.actuated_names[w.data["joint"]]))
            else:
                named.append(w)
        out.warnings = named
        return out

    def at(self, structure: Any, q: np.ndarray, p: np.ndarray, R: np.ndarray | None = None) -> Compliance:
        """The compliance at the closed configuration of joint variables ``q`` and reference
        point ``p``; ``R`` (3, 3): the object's orientation relative to the file's, which carries
        the frames of the sticking contacts (:func:`manipcli.closure.carried_frames`)."""
        turns = None if R is None else np.asarray(R, float)[None]
        return self.at_points(structure, np.asarray(q, float)[None], np.asarray(p, float)[None], turns)[0]

    def at_points(self, structure: Any, Q: np.ndarray, P: np.ndarray, R: np.ndarray | None = None) -> list[Compliance]:
        """:meth:`at` of each closed configuration of a stack (joint variables ``Q`` (b, joints),
        reference points ``P`` (b, 3), orientations ``R`` (b, 3, 3) or None): the frames and the
        assemblies of all of them from one stacked evaluation, then each one's compliance."""
        from .assembly import assemble_stacked
        from .kinematics import Frames, Kinematics

        Q, P = np.asarray(Q, float), np.asarray(P, float)
        frames = structure.frames(Q)
        if R is not None:
            from .closure import carried_frames

            idx, Z, X = carried_frames(structure, np.asarray(R, float))
            if idx:
                frames.z[:, idx], frames.x[:, idx] = Z, X
        out = []
        for k, asm in enumerate(assemble_stacked(structure, frames, P)):
            one = Frames([L[k : k + 1] for L in frames.links], *(a[k : k + 1] for a in frames[1:]))
            out.append(self.analyse(Kinematics(structure, one, P[k]), asm, q0=Q[k]))
        return out


def compliance_of(mech: Mechanism, kin: Kinematics, asm: Assembly, tol: float) -> Compliance:
    """The compliance of a validated file's configuration (:func:`analyze_compliance` with the
    file's springs, preload and weights ``Wt``, ``Wtau``)."""
    return ComplianceInputs.of(mech, asm, tol).analyse(kin, asm)


MEASURES = ("stiffness_min", "stiffness_max", "free", "rigid", "controllable_internal_forces")
"""The measures of the compliance in a sweep's rows (:data:`manipcli.registry.COMPLIANCE_MEASURES`)."""


def measures(c: Compliance) -> tuple[float, float, int, int, int]:
    """A sweep row's measures of a compliance (:data:`MEASURES`): the smallest and largest
    principal stiffness (NaN where there is none), the free and rigid directions, the
    controllable internal forces."""
    k = c.stiffnesses
    lo = float(k.min()) if k.size else math.nan
    hi = float(k.max()) if k.size else math.nan
    return lo, hi, int(c.free_directions.shape[0]), int(c.rigid_directions.shape[0]), c.dimension
