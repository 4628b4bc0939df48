"""Assembly of the constraint on stacks of configurations: ``J~``, ``G~``, ``H``, then ``J``, ``G``.

Per contact ``i``, the joints ``j`` that move it give the contact frame's velocity
``z_j x (c_i - o_j)`` and angular velocity ``z_j`` (revolute), or ``z_j`` and none (prismatic):
the columns of ``J~``; ``G~`` maps the contact's force and moment to the object wrench about the
reference point ``p``; the selector rows of Tables 1-2 form ``H``. ``J = H J~`` and
``G^T = H G~^T`` are computed contact by contact (``H`` is block diagonal), so a sweep gets them
for every configuration of a stack at once; :func:`assemble` is the stack of one, with labels.

References
----------
A. Bicchi, D. Prattichizzo, ICRA 1998, section 2 and appendix A (with the corrected skew matrix
``S(a) b = a x b`` and ``G^T = H G~^T``, see ``docs/conventions.md``).
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np

from .kinematics import Frames, Kinematics, Structure
from .selectors import selector_labels, selector_rows


def skew(c: np.ndarray) -> np.ndarray:
    """``S(c)`` with ``S(c) b = c x b`` for a stack of vectors (b, 3), shape (b, 3, 3)."""
    S = np.zeros(c.shape[:-1] + (3, 3))
    S[..., 0, 1], S[..., 0, 2], S[..., 1, 0] = -c[..., 2], c[..., 1], c[..., 2]
    S[..., 1, 2], S[..., 2, 0], S[..., 2, 1] = -c[..., 0], -c[..., 1], c[..., 0]
    return S


class Constraint(NamedTuple):
    """``J`` (b, t, q) and ``G`` (b, d, t) of a stack; with ``full``, also ``J~`` (b, n s + n c, q),
    ``G~`` (b, d, n s + n c) and ``H`` (b, t, n s + n c), where ``c`` is 1 planar, 3 spatial."""

    J: np.ndarray
    G: np.ndarray
    J_tilde: np.ndarray | None = None
    G_tilde: np.ndarray | None = None
    H: np.ndarray | None = None


def constraint(
    structure: Structure, frames: Frames, P: np.ndarray, *, z: np.ndarray | None = None, full: bool = False
) -> Constraint:
    """The constraint ``J q' - G^T u' = 0`` of every configuration of a stack.

    Every contact is handled at once (the selectors of a type for all its contacts together),
    so that the cost per configuration does not grow with Python loops over contacts.

    Parameters
    ----------
    structure : the mechanism's structure.
    frames : world frames of the stack (:meth:`~manipcli.kinematics.Structure.frames`).
    P : reference points of the object, shape (b, 3).
    z : contact normals and axes to select with instead of ``frames.z`` (b, n, 3): the closure
        selects with the object's side of each contact.
    full : also return ``J~``, ``G~`` and ``H``.
    """
    planar = structure.planar
    s, ca = (2, 1) if planar else (3, 3)
    b, q = frames.origins.shape[0], frames.origins.shape[1]  # q: the moving joints, until folded below
    n = len(structure.contacts)
    d = s + ca
    if not n:
        qv = len(structure.q0)
        J, GT = np.zeros((b, 0, qv)), np.zeros((b, 0, d))
        if not full:
            return Constraint(J, np.swapaxes(GT, 1, 2))
        return Constraint(J, np.swapaxes(GT, 1, 2), np.zeros((b, 0, qv)), np.zeros((b, d, 0)), np.zeros((b, 0, 0)))
    Z = frames.z if z is None else z
    rev = ~structure.motions.prismatic
    moves = structure.moves  # (n, q)
    # J~ entries: per pair (contact i, joint j) where joint j moves contact i (zero elsewhere),
    # the velocity of the contact frame, z_j x (c_i - o_j) or z_j, and its angular velocity z_j
    pi, pj = np.nonzero(moves)
    rp = rev[pj][None, :, None]
    ax = frames.axes[:, pj]  # (b, pairs, 3)
    r = frames.points[:, pi] - frames.origins[:, pj]
    turn = np.stack(
        [ax[..., 1] * r[..., 2] - ax[..., 2] * r[..., 1], ax[..., 2] * r[..., 0] - ax[..., 0] * r[..., 2], ax[..., 0] * r[..., 1] - ax[..., 1] * r[..., 0]],
        axis=-1,
    )
    lin_p = np.where(rp, turn, ax)[..., :s]  # (b, pairs, s)
    ang_p = (ax * rp)[..., 2:] if planar else ax * rp  # (b, pairs, ca)
    # G^T rows of a selector row a of contact i: [a, rho_i x a] (its force's wrench about p), and
    # [0, a] for a moment row (rho from p)
    rho = frames.points - P[:, None, :]  # (b, n, 3)
    layout = _row_layout(structure)
    J = np.zeros((b, layout.rows, q))
    GT = np.zeros((b, layout.rows, d))
    selectors = []
    for kind, members, f_rows, m_rows in layout.types:
        k = len(members)
        FS, MS = selector_rows(kind, planar, Z[:, members].reshape(b * k, 3), frames.x[:, members].reshape(b * k, 3))
        fk, mk = FS.shape[1], MS.shape[1]
        FS = FS.reshape(b, k, fk, s)
        MS = MS.reshape(b, k, mk, ca)
        local = np.full(n, -1)
        local[members] = np.arange(k)
        at = np.nonzero(local[pi] >= 0)[0]  # the pairs of these contacts
        li = local[pi[at]]
        if fk:
            ro = rho[:, members, None, :]  # (b, k, 1, 3)
            GT[:, f_rows, :s] = FS.reshape(b, k * fk, s)
            if planar:
                GT[:, f_rows, 2] = (ro[..., 0] * FS[..., 1] - ro[..., 1] * FS[..., 0]).reshape(b, k * fk)
            else:
                for a in range(3):
                    u, v = (a + 1) % 3, (a + 2) % 3
                    GT[:, f_rows, s + a] = (ro[..., u] * FS[..., v] - ro[..., v] * FS[..., u]).reshape(b, k * fk)
            if len(at):
                J[:, f_rows.reshape(k, fk)[li], pj[at][:, None]] = _rows_times(FS[:, li], lin_p[:, at])
        if mk:
            GT[:, m_rows, s:] = MS.reshape(b, k * mk, ca)
            if len(at):
                J[:, m_rows.reshape(k, mk)[li], pj[at][:, None]] = _rows_times(MS[:, li], ang_p[:, at])
        selectors.append((members, f_rows, m_rows, FS, MS))
    fold = structure.motions.matrix(len(structure.q0)) if structure.motions.followers else None
    if fold is not None:  # a mimic joint's column goes, times its multiplier, to its leader's
        J = J @ fold
    if not full:
        return Constraint(J, np.swapaxes(GT, 1, 2))
    lin = np.zeros((b, n, s, q))
    ang = np.zeros((b, n, ca, q))
    lin[:, pi, :, pj] = np.swapaxes(lin_p, 0, 1)
    ang[:, pi, :, pj] = np.swapaxes(ang_p, 0, 1)
    J_tilde = np.concatenate([lin.reshape(b, n * s, q), ang.reshape(b, n * ca, q)], axis=1)
    if fold is not None:
        J_tilde = J_tilde @ fold
    Gt_lin = np.zeros((b, n, s, d))
    Gt_lin[:, :, :, :s] = np.eye(s)
    if planar:
        Gt_lin[:, :, 0, 2], Gt_lin[:, :, 1, 2] = -rho[:, :, 1], rho[:, :, 0]  # S(rho) f = rho x f, about z
    else:
        Gt_lin[:, :, :, s:] = -skew(rho)
    Gt_ang = np.zeros((ca, d))
    Gt_ang[:, s:] = np.eye(ca)
    G_tilde = np.concatenate(
        [
            np.swapaxes(Gt_lin, 2, 3).transpose(0, 2, 1, 3).reshape(b, d, n * s),
            np.broadcast_to(Gt_ang.T[None, :, None, :], (b, d, n, ca)).reshape(b, d, n * ca),
        ],
        axis=2,
    )
    H = np.zeros((b, layout.rows, n * d))
    for members, f_rows, m_rows, FS, MS in selectors:
        fk, mk = FS.shape[2], MS.shape[2]
        for j, i in enumerate(members):
            H[:, f_rows[j * fk : (j + 1) * fk], i * s : (i + 1) * s] = FS[:, j]
            H[:, m_rows[j * mk : (j + 1) * mk], n * s + i * ca : n * s + (i + 1) * ca] = MS[:, j]
    return Constraint(J, np.swapaxes(GT, 1, 2), J_tilde, G_tilde, H)


def _rows_times(rows: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``rows @ v`` of stacks of small rows (b, p, r, c) and vectors (b, p, c), a column at a
    time (faster than einsum or matmul on such small matrices)."""
    out = rows[..., 0] * v[:, :, None, 0]
    for a in range(1, rows.shape[-1]):
        out += rows[..., a] * v[:, :, None, a]
    return out


class _RowLayout(NamedTuple):
    """Where the selected rows of each contact go: the contacts grouped by type, with the rows
    of ``J`` (forces of every contact, then moments, in contact order) each group fills."""

    rows: int
    types: list[tuple[str, np.ndarray, np.ndarray, np.ndarray]]  # kind, contacts, force rows, moment rows


def _row_layout(structure: Structure) -> _RowLayout:
    return _layout_of(structure.planar, tuple(c.type for c in structure.contacts))


@functools.lru_cache(maxsize=64)
def _layout_of(planar: bool, kinds_in_order: tuple[str, ...]) -> _RowLayout:
    counts = [selector_labels(kind, planar) for kind in kinds_in_order]
    n_force = sum(len(f) for f, _ in counts)
    f_start = np.cumsum([0] + [len(f) for f, _ in counts])
    m_start = n_force + np.cumsum([0] + [len(m) for _, m in counts])
    kinds: dict[str, list[int]] = {}
    for i, kind in enumerate(kinds_in_order):
        kinds.setdefault(kind, []).append(i)
    types = []
    for kind, members in kinds.items():
        f_rows = np.concatenate([np.arange(f_start[i], f_start[i + 1]) for i in members]).astype(int)
        m_rows = np.concatenate([np.arange(m_start[i], m_start[i + 1]) for i in members]).astype(int)
        types.append((kind, np.array(members), f_rows, m_rows))
    return _RowLayout(int(m_start[-1]), types)


def structural_pattern(structure: Structure) -> np.ndarray:
    """Where ``J`` (t, q) can be non-zero at any configuration: the rows of each contact in the
    columns of the joints that move it (``structure.moves``, mimic joints folded into their
    leaders as :func:`constraint` folds them); every other entry is exactly zero. The analysis
    decides ranks block by block where this makes ``J`` block diagonal (one block per limb of
    a parallel mechanism: :func:`manipcli.subspaces.decide`)."""
    layout = _row_layout(structure)
    moves = np.asarray(structure.moves, dtype=bool)
    P = np.zeros((layout.rows, moves.shape[1]), dtype=bool)
    for _, members, f_rows, m_rows in layout.types:
        k = len(members)
        fk, mk = len(f_rows) // k, len(m_rows) // k
        for j, i in enumerate(members):
            P[f_rows[j * fk : (j + 1) * fk]] = moves[i]
            P[m_rows[j * mk : (j + 1) * mk]] = moves[i]
    if structure.motions.followers:
        fold = np.asarray(structure.motions.matrix(len(structure.q0))) != 0
        P = (P.astype(float) @ fold.astype(float)) > 0
    return P


def internal_reference(structure: Structure, frames: Frames) -> tuple[np.ndarray, np.ndarray]:
    """The mechanism's own reference point and length, for a stack: the centroid ``c`` (b, 3) of
    the joint origins and contact points, and their largest distance from it (b,).

    Rank decisions are made on the constraint written about ``c`` with lengths in this unit,
    so that they depend neither on where the object's reference point ``p`` is nor on the unit
    of the file; the length is 1 when every point coincides with the centroid.
    """
    k = 2 if structure.planar else 3
    pts = np.concatenate([frames.origins, frames.points], axis=1)
    b = pts.shape[0]
    if pts.shape[1] == 0:
        return np.zeros((b, 3)), np.ones(b)
    centre = pts.mean(axis=1)
    if structure.planar:
        centre[:, 2] = 0.0
    dist = np.linalg.norm(pts[:, :, :k] - centre[:, None, :k], axis=2).max(axis=1)
    return centre, np.where((dist > 0) & np.isfinite(dist), dist, 1.0)


class Assembly(NamedTuple):
    """The assembled matrices of one configuration, with their labels.

    Shapes: ``J_tilde`` (n s + n c, q), ``G_tilde`` (d, n s + n c), ``H`` (t, n s + n c),
    ``J`` (t, q), ``G`` (d, t), ``J_a`` (t, q_a), ``J_p`` (t, q_p), where ``c`` is 1 planar, 3 spatial.
    """

    planar: bool
    J_tilde: np.ndarray
    G_tilde: np.ndarray
    H: np.ndarray
    J: np.ndarray
    G: np.ndarray
    actuated: np.ndarray  # boolean mask over the q joints
    prismatic: np.ndarray  # boolean mask over the q joints
    n_force_rows: int  # the first rows of H, J, G^T select forces (linear velocities)
    length_scale: float  # the mechanism's length: farthest joint or contact from the centroid (1 if none)
    centre: np.ndarray  # the centroid c of joint origins and contact points, shape (3,)
    G_centre: np.ndarray  # G written about c instead of p, shape (d, t): what ranks are decided on
    reference_point: np.ndarray  # the object's reference point p, shape (3,)
    joint_names: list[str]
    twist_labels: list[str]  # object twist components, length d
    wrench_labels: list[str]  # object wrench components, length d
    velocity_labels: list[str]  # rows of J~ (contact frame velocities), e.g. cA.vx, cA.wz
    contact_force_labels: list[str]  # columns of G~ and H (contact forces), e.g. cA.fx, cA.mz
    row_labels: list[str]  # rows of H, J, G^T (selected components), e.g. cA.fn, cB.mz

    @property
    def J_a(self) -> np.ndarray:
        return self.J[:, self.actuated]

    @property
    def J_p(self) -> np.ndarray:
        return self.J[:, ~self.actuated]

    @property
    def actuated_names(self) -> list[str]:
        return [n for n, a in zip(self.joint_names, self.actuated, strict=True) if a]

    @property
    def passive_names(self) -> list[str]:
        return [n for n, a in zip(self.joint_names, self.actuated, strict=True) if not a]

    @property
    def d(self) -> int:
        return self.G.shape[0]

    @property
    def t(self) -> int:
        return self.H.shape[0]


def row_labels(structure: Structure) -> tuple[list[str], int]:
    """Names of the rows of ``H``, ``J`` and ``G^T`` (forces of every contact, then moments),
    and the number of force rows."""
    force, moment = [], []
    for c in structure.contacts:
        fl, ml = selector_labels(c.type, structure.planar)
        force += [f"{c.name}.{lb}" for lb in fl]
        moment += [f"{c.name}.{lb}" for lb in ml]
    return force + moment, len(force)


def assemble(kin: Kinematics) -> Assembly:
    """``J~``, ``G~``, ``H``, ``J`` and ``G`` of one configuration, with their labels."""
    return assemble_stacked(kin.structure, kin.frames, kin.object_point[None])[0]


def assemble_stacked(st: Structure, frames: Frames, P: np.ndarray) -> list[Assembly]:
    """:func:`assemble` of each configuration of a stack: the frames ``frames`` of ``b``
    configurations and their reference points ``P`` (b, 3), the matrices of all of them from
    one stacked evaluation."""
    con = constraint(st, frames, P, full=True)
    assert con.J_tilde is not None and con.G_tilde is not None and con.H is not None
    centre, length = internal_reference(st, frames)
    G_centre = constraint(st, frames, centre).G
    planar = st.planar
    lin = ["x", "y"] if planar else ["x", "y", "z"]
    ang = ["z"] if planar else ["x", "y", "z"]
    names = [c.name for c in st.contacts]
    rows, n_force = row_labels(st)
    twist = [f"v{a}" for a in lin] + [f"w{a}" for a in ang]
    wrench = [f"f{a}" for a in lin] + [f"m{a}" for a in ang]
    velocity = [f"{c}.v{a}" for c in names for a in lin] + [f"{c}.w{a}" for c in names for a in ang]
    force = [f"{c}.f{a}" for c in names for a in lin] + [f"{c}.m{a}" for c in names for a in ang]
    return [
        Assembly(
            planar=planar,
            J_tilde=con.J_tilde[k],
            G_tilde=con.G_tilde[k],
            H=con.H[k],
            J=con.J[k],
            G=con.G[k],
            actuated=st.actuated.copy(),
            prismatic=st.prismatic.copy(),
            n_force_rows=n_force,
            length_scale=float(length[k]),
            centre=centre[k],
            G_centre=G_centre[k],
            reference_point=np.array(P[k], dtype=float),
            joint_names=list(st.joint_names),
            twist_labels=list(twist),
            wrench_labels=list(wrench),
            velocity_labels=list(velocity),
            contact_force_labels=list(force),
            row_labels=list(rows),
        )
        for k in range(len(P))
    ]


def constraint_at(
    structure: Structure, Q: np.ndarray, P: np.ndarray, R: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``J_a``, ``J_p`` and ``G`` of closed configurations (joint variables ``Q``, reference
    points ``P``), ``G`` written about each configuration's centroid, and ``P`` minus it.

    The frames are evaluated entry by entry (:class:`manipcli.pointwise.Chains`, as the closure
    evaluates them), not as stacked 4x4 transforms: only the joints' and contacts' frames are
    needed, not every link's. ``R`` (b, 3, 3): the object's orientations relative to the
    file's, by which the frames of the sticking contacts are carried
    (:func:`manipcli.closure.carried_frames`); without it they turn with their links (the
    same at the file's configuration)."""
    from .pointwise import Chains

    frames = Frames([], *Chains.of(structure).frames(Q))
    if R is not None:
        from .closure import carried_frames

        idx, Z, X = carried_frames(structure, R)
        if idx:
            frames.z[:, idx], frames.x[:, idx] = Z, X
    centre, _ = internal_reference(structure, frames)
    con = constraint(structure, frames, centre)
    act = structure.actuated
    return con.J[:, :, act], con.J[:, :, ~act], con.G, P - centre
