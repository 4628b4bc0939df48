"""Closing the chains: the joints and object pose that satisfy every contact.

From the file's configuration the relative pose of each bilateral contact (``complete``,
``revolute``, ``prismatic``, ``spherical``) is kept fixed; a contact of the other types
(:data:`STICKING`) is closed as sticking: the components of the relative displacement that
its type constrains, taken along its frame carried by the object, are kept at zero. For new values of some joints, a damped
Gauss-Newton (Levenberg-Marquardt) iteration on stacks of configurations solves the other joints
and the object pose. The residual of contact ``i`` is its selector rows (Tables 1-2) applied to
the relative displacement ``[c_link - c_object; log(R_link R_object^T)]``, so the Jacobian of
the residual is exactly ``[J  -G^T]`` of the analysis, restricted to the unknowns.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import AnalysisError
from .kinematics import Structure
from .pointwise import (
    Chains,
    Entry,
    Rot,
    Vec,
    add,
    const,
    cross,
    dot,
    matmul,
    matmul_t,
    matvec,
    mul,
    pick,
    stack,
    sub,
    take,
)
from .selectors import selector_labels

BILATERAL = ("complete", "revolute", "prismatic", "spherical")
STICKING = ("point", "hard_finger", "soft_finger", "line", "line_friction", "planar")
"""Contact types closed as sticking: the limb's contact point stays at the same material point
of the limb, its constrained components (the rows of ``H``) along the contact frame carried by
the object are kept; the components the type leaves free (a point contact's slide in the
tangent plane, a finger's turn) are left to the minimum-norm step (``docs/sweeps.md``)."""
STATUS_OK, STATUS_UNREACHABLE, STATUS_NO_CONVERGENCE = "ok", "unreachable", "no_convergence"
STATUS_OTHER_MODE = "other_mode"
"""Closed, but only on another assembly mode than the file's (from every neighbour tried)."""


def log_rotation(R: np.ndarray) -> np.ndarray:
    """Rotation vectors of rotation matrices (b, 3, 3) -> (b, 3), accurate near the identity."""
    skew = 0.5 * np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], axis=1)
    sin = np.linalg.norm(skew, axis=1)
    cos = 0.5 * (np.trace(R, axis1=1, axis2=2) - 1.0)
    angle = np.arctan2(sin, cos)
    with np.errstate(invalid="ignore", divide="ignore"):
        factor = np.where(sin > 1e-12, angle / sin, 1.0 + sin**2 / 6.0)
    return skew * factor[:, None]


def exp_rotation(w: np.ndarray) -> np.ndarray:
    """Rotation matrices of rotation vectors (b, 3) -> (b, 3, 3) (Rodrigues:
    ``I + a K + b K^2 = (1 - b |w|^2) I + a K + b w w^T``)."""
    th2 = np.einsum("bi,bi->b", w, w)
    angle = np.sqrt(th2)
    with np.errstate(invalid="ignore", divide="ignore"):
        a = np.where(angle > 1e-12, np.sin(angle) / angle, 1.0 - th2 / 6.0)
        b = np.where(angle > 1e-12, (1.0 - np.cos(angle)) / th2, 0.5 - th2 / 24.0)
    R = b[:, None, None] * (w[:, :, None] * w[:, None, :])
    diag = 1.0 - b * th2
    aw = a[:, None] * w
    R[:, 0, 0] += diag
    R[:, 1, 1] += diag
    R[:, 2, 2] += diag
    R[:, 0, 1] -= aw[:, 2]
    R[:, 0, 2] += aw[:, 1]
    R[:, 1, 0] += aw[:, 2]
    R[:, 1, 2] -= aw[:, 0]
    R[:, 2, 0] -= aw[:, 1]
    R[:, 2, 1] += aw[:, 0]
    return R


def rotation_entries(R: np.ndarray, planar: bool) -> Rot:
    """Rotations (b, 3, 3) as entries over their points (:mod:`manipcli.pointwise`); planar,
    turns about z, whose other entries are the constants of such a turn."""
    if planar:
        return [R[:, 0, 0].copy(), R[:, 0, 1].copy(), 0.0, R[:, 1, 0].copy(), R[:, 1, 1].copy(), 0.0, 0.0, 0.0, 1.0]
    return [R[:, i, j].copy() for i in range(3) for j in range(3)]


def turned_toward(A: np.ndarray, B: np.ndarray, w: np.ndarray, planar: bool) -> np.ndarray:
    """``A exp(w log(A^T B))`` for rotations ``A``, ``B`` (b, 3, 3) and weights ``w`` (b,):
    ``A`` turned by the fraction ``w`` of the way to ``B`` (0: ``A``, 1: ``B``, -0.5: half the
    way back), entry by entry (as :func:`log_rotation` and :func:`exp_rotation` on the
    stacked matrices); planar, turns about z."""
    a, b = rotation_entries(A, planar), rotation_entries(B, planar)
    turn = _log(matmul([a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]], b))
    M = matmul(a, _exp([mul(w, x) for x in turn]))
    out = np.empty((len(w), 3, 3))
    for k, e in enumerate(M):
        out[:, k // 3, k % 3] = e
    return out


@dataclass
class State:
    """Configurations of a stack: joint variables (b, q), reference points (b, 3), object
    orientations (b, 3, 3) relative to the file's."""

    Q: np.ndarray
    P: np.ndarray
    R: np.ndarray

    def take(self, idx: np.ndarray) -> State:
        """The points ``idx`` (copies; np.take: the same entries as indexing, copied faster)."""
        return State(np.take(self.Q, idx, axis=0), np.take(self.P, idx, axis=0), np.take(self.R, idx, axis=0))


@dataclass
class Solved:
    state: State
    residual: np.ndarray  # (b,) largest dimensionless residual component
    status: np.ndarray  # (b,) object: STATUS_*
    iterations: np.ndarray  # (b,)
    mode: np.ndarray  # (b,) int: the assembly mode (Closure.mode) at the last Jacobian evaluated: the
    # final state, or one Gauss-Newton step before it where that step closed the chain
    damping: np.ndarray | None = None  # (b,) the damping each point's next step would take
    stalled: np.ndarray | None = None  # (b,) bool: no step can close the chain there
    open: np.ndarray | None = None  # (b,) bool: still iterating when the iterations ran out

    def take(self, idx: np.ndarray) -> Solved:
        """The points ``idx`` (copies), to go on with (:meth:`Closure.solve`'s ``carry``)."""
        def at(x: np.ndarray | None) -> np.ndarray | None:
            return None if x is None else x[idx]

        return Solved(self.state.take(idx), self.residual[idx], self.status[idx], self.iterations[idx], self.mode[idx], at(self.damping), at(self.stalled), at(self.open))

    def put(self, idx: np.ndarray, other: Solved) -> None:
        """Put the points of ``other`` at the points ``idx`` of this one."""
        self.state.Q[idx], self.state.P[idx], self.state.R[idx] = other.state.Q, other.state.P, other.state.R
        self.residual[idx], self.status[idx], self.iterations[idx], self.mode[idx] = other.residual, other.status, other.iterations, other.mode
        for name in ("damping", "stalled", "open"):
            mine, theirs = getattr(self, name), getattr(other, name)
            if mine is not None and theirs is not None:
                mine[idx] = theirs


def require_bilateral(structure: Structure) -> None:
    """Raise :class:`AnalysisError` when a contact cannot be closed: one of a type that is
    neither bilateral nor sticking, or a sticking contact without the frame its rows need (a
    normal, but for a hard finger; a line's tangent too), so that the closure cannot tell what it keeps."""
    known = set(BILATERAL) | set(STICKING)
    others = [c for c in structure.contacts if c.type not in known]
    if others:
        raise AnalysisError(
            f"the closure cannot keep contact {others[0].name!r} of type {others[0].type!r}: it closes "
            "the bilateral types (complete, revolute, prismatic, spherical) and, as sticking, "
            "point, hard_finger, soft_finger, line, line_friction and planar"
        )
    for c in structure.contacts:
        needs_x = c.type in ("line", "line_friction") and not structure.planar
        needs_z = c.type != "hard_finger"  # a hard finger keeps every translation, in any frame
        if c.type in STICKING and ((needs_z and c.z is None) or (needs_x and c.x is None)):
            what = "a normal and a tangent" if needs_x else "a normal"
            raise AnalysisError(
                f"the closure cannot keep contact {c.name!r} ({c.type}) as sticking: it lacks "
                f"{what}, along which its constrained components are taken; give it {what}, or "
                "make it spherical (the point kept, every turn free)"
            )


def carried_frames(structure: Structure, R: np.ndarray) -> tuple[list[int], np.ndarray, np.ndarray]:
    """The sticking contacts (their indices) and their normals and tangents (b, k, 3) in the
    world with the object turned by ``R`` (b, 3, 3) from the file's orientation: the contact
    frame is carried by the object (0 where a contact has no such direction)."""
    idx = [i for i, c in enumerate(structure.contacts) if c.type in STICKING]
    b = R.shape[0]
    Z, X = np.zeros((b, len(idx), 3)), np.zeros((b, len(idx), 3))
    if not idx:
        return idx, Z, X
    links, _, _ = structure.link_frames(structure.q0[None])
    for k, i in enumerate(idx):
        c = structure.contacts[i]
        R0 = links[c.limb][0, c.link][:3, :3]
        if c.z is not None:
            Z[:, k] = R @ (R0 @ c.z)
        if c.x is not None:
            X[:, k] = R @ (R0 @ c.x)
    return idx, Z, X


class Closure:
    """The closure constraints of a mechanism, with the joints in ``free`` as unknowns.

    The residual, its Jacobian and the Gauss-Newton steps are evaluated entry by entry over the
    points of a stack (:mod:`manipcli.pointwise`): each entry of a frame, of the Jacobian and of
    the small normal equations is one array over the points (or a constant), so that the work
    per point is that of the mechanism's own entries, with no per-matrix call to LAPACK or BLAS;
    only where the normal equations are large (a Stewart platform's 18 x 24) or the points few
    (a few hundred) are they solved matrix by matrix (:func:`_dense_step`).

    Parameters
    ----------
    structure : the mechanism's structure.
    free : boolean mask over the joints solved for (the others are held at their given values).
    length_scale : lengths are divided by it in the residual and the step (as in the analysis).
    tol : convergence: largest dimensionless residual component.
    ok_tol : a point counts as closed (status ``ok``) below this residual.
    max_iter : iteration limit.
    """

    def __init__(
        self,
        structure: Structure,
        free: np.ndarray,
        *,
        length_scale: float = 1.0,
        tol: float = 1e-13,
        ok_tol: float = 1e-10,
        max_iter: int = 60,
        free_object: np.ndarray | None = None,
    ):
        require_bilateral(structure)
        self.structure = structure
        self.free = np.asarray(free, dtype=bool)
        self.ell = float(length_scale)
        self.tol, self.ok_tol, self.max_iter = tol, ok_tol, max_iter
        self.chains = Chains(structure)
        links, _, _ = structure.link_frames(structure.q0[None])
        # Each contact's frame on the object, in the object frame (origin p0, orientation I).
        self.c_obj = []  # contact point minus p0, object frame
        self.R_obj = []  # orientation of the link at the file's configuration
        for c in structure.contacts:
            T = links[c.limb][0, c.link]
            self.c_obj.append(T[:3, :3] @ c.point + T[:3, 3] - structure.p0)
            self.R_obj.append(T[:3, :3].copy())
        self.planar = structure.planar
        s = 2 if self.planar else 3
        self.s = s
        # Scaling of rows and unknowns (dimensionless, as in the analysis).
        self.col_scale = np.concatenate(
            [np.where(structure.prismatic[self.free], self.ell, 1.0), np.where(np.arange(s + (1 if self.planar else 3)) < s, self.ell, 1.0)]
        )
        n_force = sum(len(selector_labels(c.type, self.planar)[0]) for c in structure.contacts)
        n_rows = n_force + sum(len(selector_labels(c.type, self.planar)[1]) for c in structure.contacts)
        self.row_scale = np.where(np.arange(n_rows) < n_force, 1.0 / self.ell, 1.0)
        self._n_force = n_force
        # the same, entry by entry: the contacts grouped as their limbs are (the same link of limbs
        # evaluated together, of the same type), each group's rows and the unknowns' columns
        mo = structure.motions
        self._revolute = [not bool(p) for p in mo.prismatic]
        col_of = {int(v): col for col, v in enumerate(np.nonzero(self.free)[0])}
        self._nf = len(col_of)
        self._free_rows = np.nonzero(self.free)[0]
        f_start = np.cumsum([0] + [len(selector_labels(c.type, self.planar)[0]) for c in structure.contacts])
        m_start = n_force + np.cumsum([0] + [len(selector_labels(c.type, self.planar)[1]) for c in structure.contacts])
        groups: dict[tuple[int, int, str, bool, bool], list[int]] = {}
        for i, c in enumerate(structure.contacts):
            groups.setdefault((self.chains.place[c.limb][0], c.link, c.type, c.z is None, c.x is None), []).append(i)
        self._groups = []
        for (g, link, kind, _, _), members in groups.items():
            rows = np.array([self.chains.place[structure.contacts[i].limb][1] for i in members])
            cs = [structure.contacts[i] for i in members]
            nf_rows, nm_rows = (len(x) for x in selector_labels(kind, self.planar))
            f_rows = [np.array([f_start[i] + k for i in members]) for k in range(nf_rows)]
            m_rows = [np.array([m_start[i] + k for i in members]) for k in range(nm_rows)]
            slots = []
            motions = self.chains.groups[g][5]  # (n, L)
            for j in range(link):
                es = motions[j][rows]
                if es[0] < 0:
                    continue  # a fixed joint
                cols = np.array([col_of.get(int(mo.variable[e]), -1) for e in es])
                valid = cols >= 0
                if valid.any():
                    slots.append((j, bool(self._revolute[es[0]]), valid, cols, const(mo.multiplier[es])))
            identity = np.array_equal(rows, np.arange(len(self.chains.groups[g][0])))
            if len(members) == 1:  # one row each: plain indices
                f_rows, m_rows = [int(x[0]) for x in f_rows], [int(x[0]) for x in m_rows]  # type: ignore[misc]
                slots = [(j, rev, valid, int(cols[0]), mult) for j, rev, valid, cols, mult in slots]  # type: ignore[misc]
            picked = None if identity else int(rows[0]) if len(members) == 1 else rows
            self._groups.append(
                (
                    g, link, kind, picked, f_rows, m_rows, slots,
                    [const([c.point[a] for c in cs]) for a in range(3)],
                    None if cs[0].z is None else [const([c.z[a] for c in cs]) for a in range(3)],  # type: ignore[index]
                    [const([self.c_obj[i][a] for i in members]) for a in range(3)],
                    [const([self.R_obj[i][a // 3, a % 3] for i in members]) for a in range(9)],
                    None if cs[0].x is None else [const([c.x[a] for c in cs]) for a in range(3)],  # type: ignore[index]
                )
            )
        self._scale2d = self.row_scale[:, None] * self.col_scale[None, :]
        self._twist = (list(range(s)), [2] if self.planar else [0, 1, 2])  # the object's linear and angular axes
        self._nz: np.ndarray | None = None  # the Jacobian's entries that are not zero by structure
        #: The object's pose components solved for (x, y, z, then the rotation's; planar: x, y,
        #: rz); those not free are held where the state puts them (a task-space sweep).
        n_obj = len(self.col_scale) - self._nf
        self.free_object = np.ones(n_obj, dtype=bool) if free_object is None else np.asarray(free_object, dtype=bool)
        self._keep: np.ndarray | None = None
        if not self.free_object.all():
            self._keep = np.concatenate([np.arange(self._nf), self._nf + np.nonzero(self.free_object)[0]])

    def initial(self, Q: np.ndarray) -> State:
        """The file's object pose for each row of ``Q``."""
        b = Q.shape[0]
        return State(Q.copy(), np.broadcast_to(self.structure.p0, (b, 3)).copy(), np.broadcast_to(np.eye(3), (b, 3, 3)).copy())

    # --- a stack entry by entry: joint variables (q, b), reference points (3, b), orientations (9 entries)

    def _entries(self, st: State) -> tuple[np.ndarray, np.ndarray, Rot]:
        """A state as entries over its points. A planar closure turns the object about z only,
        so the other entries of its orientation are the constants of that rotation."""
        return st.Q.T.copy(), st.P.T.copy(), rotation_entries(st.R, self.planar)

    def _evaluate(self, Q: np.ndarray, P: np.ndarray, R: Rot, jacobian: bool = True, turns: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The scaled residuals (rows, b) of a stack and, with ``jacobian``, their Jacobians on
        the unknowns (rows, unknowns, b) (:meth:`_residual`, :meth:`_jacobian`)."""
        r, ctx = self._residual(Q, P, R, turns)
        return r, self._jacobian(ctx) if jacobian else np.zeros((0, 0, 0))

    def _residual(self, Q: np.ndarray, P: np.ndarray, R: Rot, turns: dict | None = None) -> tuple[np.ndarray, tuple]:
        """The scaled residuals (rows, b) of a stack, and what its Jacobian needs of the frames
        (for :meth:`_jacobian`): the residual of contact ``i`` is its selector rows (Tables
        1-2), taken with the object's side of its axis, applied to its relative displacement.
        ``turns``: the held joints' cosines and sines at these points
        (:meth:`~manipcli.pointwise.Chains.held_turns`)."""
        b = Q.shape[1]
        frames = self.chains.evaluate(Q, turns)
        Pv: Vec = [P[0], P[1], P[2]]
        r = np.empty((len(self.row_scale), b))
        parts = []
        for g, link, kind, rows, f_rows, m_rows, slots, point, z_link, c_obj, R_obj, x_link in self._groups:
            gf = frames[g]
            Rl = [pick(x, rows) for x in gf.rotations[link]] if rows is not None else gf.rotations[link]
            C = [add(x, y) for x, y in zip(gf.positions[link] if rows is None else (pick(x, rows) for x in gf.positions[link]), matvec(Rl, point), strict=True)]
            R_o = matmul(R, R_obj)
            c_o = [add(p, x) for p, x in zip(Pv, matvec(R, c_obj), strict=True)]
            e_p = [sub(x, y) for x, y in zip(C, c_o, strict=True)]
            e_r = _log(matmul_t(Rl, R_o))
            fs, ms = self._selectors(
                kind,
                None if z_link is None else matvec(R_o, z_link),
                None if x_link is None or kind not in STICKING else matvec(R_o, x_link),
            )
            for at, sel in zip(f_rows + m_rows, fs + ms, strict=True):
                value = dot(sel, e_p if type(at) is int and at < self._n_force or type(at) is not int and at[0] < self._n_force else e_r)
                r[at] = value[0] if type(at) is int and type(value) is not float and np.ndim(value) == 2 else value
            joints = [
                (
                    gf.axes[j] if rows is None else [pick(x, rows) for x in gf.axes[j]],
                    None if not revolute else gf.origins[j] if rows is None else [pick(x, rows) for x in gf.origins[j]],
                )
                for j, revolute, _, _, _ in slots
            ]
            parts.append((C, fs, ms, joints))
        r *= self.row_scale[:, None]
        return r, (b, Pv, parts)

    def _jacobian(self, ctx: tuple, at: np.ndarray | None = None) -> np.ndarray:
        """The scaled Jacobians (rows, unknowns, b) of the residuals of :meth:`_residual` (its
        ``ctx``), at its points ``at`` (default all): ``[J -G^T]`` of the analysis restricted to
        the unknowns, per contact the velocity ``z_j x (c - o_j)`` (revolute) or ``z_j``
        (prismatic) of its point and ``z_j`` of its frame, and the object's twist about ``p``."""
        b, Pv, parts = ctx
        if at is not None:
            parts = _subset(parts, at, b)
            Pv = _subset(Pv, at, b)
            b = len(at)
        m, n = len(self.row_scale), len(self.col_scale)
        A = np.zeros((m, n, b))
        # the entries not zero by structure, marked on the first evaluation only (the same each time)
        nz = np.zeros((m, n), dtype=bool) if self._nz is None else None
        lin, ang = self._twist
        nf = self._nf
        for (_, _, _, _, f_rows, m_rows, slots, *_), (C, fs, ms, joints) in zip(self._groups, parts, strict=True):
            k = 1 if type((f_rows + m_rows)[0]) is int else len((f_rows + m_rows)[0])
            for (_, revolute, valid, cols, mult), (z, o) in zip(slots, joints, strict=True):
                v = cross(z, [sub(x, y) for x, y in zip(C, o, strict=True)]) if revolute else z
                for at_rows, sel in zip(f_rows, fs, strict=True):
                    _scatter(A, nz, at_rows, cols, mul(mult, dot(sel, v)), valid, k, b)
                if revolute:
                    for at_rows, sel in zip(m_rows, ms, strict=True):
                        _scatter(A, nz, at_rows, cols, mul(mult, dot(sel, z)), valid, k, b)
            # rho x e_k for the object's angular axes k (planar: z alone, from rho's x and y)
            rho = {c: sub(C[c], Pv[c]) for c in sorted({c for axis in ang for c in _ACROSS[axis]})}
            turn = {axis: _turn_of(rho, axis) for axis in ang}
            for at_rows, sel in zip(f_rows, fs, strict=True):
                for a, axis in enumerate(lin):
                    _put(A, nz, at_rows, nf + a, mul(-1.0, sel[axis]))
                for a, axis in enumerate(ang):
                    _put(A, nz, at_rows, nf + len(lin) + a, dot(sel, turn[axis]))
            for at_rows, sel in zip(m_rows, ms, strict=True):
                for a, axis in enumerate(ang):
                    _put(A, nz, at_rows, nf + len(lin) + a, mul(-1.0, sel[axis]))
        A *= self._scale2d[:, :, None]
        if self._keep is not None:  # the object's held components are no unknowns
            A = A[:, self._keep]
            if nz is not None:
                nz = nz[:, self._keep]
        if nz is not None:
            self._nz = nz
        return A

    def _selectors(self, kind: str, zo: Vec | None, xo: Vec | None = None) -> tuple[list[Vec], list[Vec]]:
        """The force and moment selector rows of a contact as world vectors
        (:func:`~manipcli.selectors.selector_rows`, entry by entry), ``zo`` and ``xo`` its
        normal (or axis) and tangent carried by the object."""
        ex: Vec = [1.0, 0.0, 0.0]
        ey: Vec = [0.0, 1.0, 0.0]
        ez: Vec = [0.0, 0.0, 1.0]
        if kind in STICKING:
            return _sticking_selectors(kind, self.planar, zo, xo)
        if self.planar:
            if kind == "prismatic":
                assert zo is not None
                norm = np.maximum(np.sqrt(add(mul(zo[0], zo[0]), mul(zo[1], zo[1]))), 1e-300)
                return [[-zo[1] / norm, zo[0] / norm, 0.0]], [ez]  # type: ignore[operator]
            return [ex, ey], ([ez] if kind == "complete" else [])
        if kind in ("revolute", "prismatic"):
            assert zo is not None
            pair = _normal_pair(zo)
            return ([ex, ey, ez], pair) if kind == "revolute" else (pair, [ex, ey, ez])
        return [ex, ey, ez], ([ex, ey, ez] if kind == "complete" else [])

    def _advance(self, Q: np.ndarray, P: np.ndarray, R: Rot, dx: np.ndarray) -> tuple[np.ndarray, np.ndarray, Rot]:
        """The state moved by the scaled step ``dx`` (unknowns, b): the joints added to, the
        reference point moved, the object turned by ``exp(w)`` on the left."""
        if self._keep is not None:
            whole = np.zeros((len(self.col_scale), dx.shape[1]))
            whole[self._keep] = dx
            dx = whole
        dx = dx * self.col_scale[:, None]
        nf = self._nf
        Q = Q.copy()
        Q[self._free_rows] += dx[:nf]
        P = P.copy()
        w: Vec
        if self.planar:
            P[:2] += dx[nf : nf + 2]
            w = [0.0, 0.0, dx[nf + 2]]
        else:
            P += dx[nf : nf + 3]
            w = [dx[nf + 3], dx[nf + 4], dx[nf + 5]]
        return Q, P, matmul(_exp(w), R)

    def _step(self, A: np.ndarray, r: np.ndarray, mu: np.ndarray) -> np.ndarray:
        """The damped Gauss-Newton step (unknowns, b) of Jacobians ``A`` and residuals ``r``."""
        m, n, b = A.shape
        if m == 0:
            return np.zeros((n, b))
        if m * m * n > _ENTRYWISE or b < _ENTRYWISE_POINTS:
            return _dense_step(A, r, mu)
        assert self._nz is not None
        rows = [[A[i, k] if self._nz[i, k] else 0.0 for k in range(n)] for i in range(m)]
        return _step(rows, r, mu, b)

    def mode(self, st: State) -> np.ndarray:
        """The assembly mode of each configuration of a stack, as the sign (+1 or -1) of the
        determinant of the closure's Jacobian on the unknowns, where it is square; 0 where it is
        not square or is singular (the mode cannot be told there). Two configurations on one
        continuous branch between singularities have the same sign."""
        Q, P, R = self._entries(st)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            _, A = self._evaluate(Q, P, R)
            return _mode_of(A)

    def solve(self, st: State, max_iter: int | None = None, carry: Solved | None = None) -> Solved:
        """Close every configuration of the stack, starting from ``st`` (changed in place).

        ``carry``: the points of an earlier solve whose iterations ran out (``Solved.open``),
        ``st`` their states: they go on as if the earlier solve had gone on (the same damping,
        the same count of iterations), for ``max_iter`` more; so the few points that iterate
        long in several stacks can be closed together."""
        b = st.Q.shape[0]
        limit = self.max_iter if max_iter is None else max_iter
        Q, P, R = self._entries(st)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            # the held joints' turns, worked out once: only the unknowns change below
            turns = self.chains.held_turns(Q, self.free)
            r, A = self._evaluate(Q, P, R, turns=turns)
            res = np.abs(r).max(axis=0, initial=0.0)
            if carry is None or carry.damping is None or carry.stalled is None:
                mu = np.full(b, 1e-12)
                iters = np.zeros(b, dtype=int)
                stalled = np.zeros(b, dtype=bool)
            else:
                mu, iters, stalled = carry.damping.copy(), carry.iterations.copy(), carry.stalled.copy()
            active = (res > self.tol) & ~stalled
            for _ in range(limit):
                idx = np.nonzero(active)[0]
                if len(idx) == 0:
                    break
                whole = len(idx) == b
                # the points tried picked out with np.take (the same entries as indexing, copied
                # faster, into C order; what reads them is entrywise or makes its own copy)
                dx = self._step(A if whole else np.take(A, idx, axis=2), r if whole else np.take(r, idx, axis=1), mu[idx])
                Rn = R if whole else [take(e, idx) for e in R]
                tQ, tP, tR = self._advance(Q if whole else np.take(Q, idx, axis=1), P if whole else np.take(P, idx, axis=1), Rn, dx)
                held = turns if whole else {k: (np.take(c, idx, axis=-1), np.take(s, idx, axis=-1)) for k, (c, s) in turns.items()}
                r_new, ctx = self._residual(tQ, tP, tR, held)
                res_new = np.abs(r_new).max(axis=0, initial=0.0)
                better = res_new < res[idx]
                # The Jacobian where the next step needs it: not where the step was refused, nor
                # where it closed the chain (the mode is then read one step before the solution).
                needed = better & (res_new > self.tol)
                need = np.nonzero(needed)[0]
                if whole and len(need) == b:
                    A = self._jacobian(ctx)
                elif whole and 2 * len(need) > b:  # most points: the new entries put in by a mask
                    A = np.where(needed, self._jacobian(ctx), A)
                elif len(need) == len(idx):
                    A[:, :, idx] = self._jacobian(ctx)
                elif len(need):
                    # at few points, or most of them, the Jacobian at every point tried is the
                    # cheaper (each point's entries are its own: the same numbers at ``need``)
                    few = len(idx) <= _JACOBIAN_SUBSET or 2 * len(need) > len(idx)
                    A[:, :, idx[need]] = np.take(self._jacobian(ctx), need, axis=2) if few else self._jacobian(ctx, need)
                acc = idx[better]
                if whole and len(acc) == b:  # every step taken: the trial is the state
                    Q, P, R, r, res = tQ, tP, tR, r_new, res_new
                elif whole:  # the steps taken put in by a mask (the same entries, copied faster)
                    np.copyto(Q, tQ, where=better)
                    np.copyto(P, tP, where=better)
                    for e, x in zip(R, tR, strict=True):
                        if type(e) is not float:
                            np.copyto(e, x, where=better)  # type: ignore[arg-type]
                    np.copyto(r, r_new, where=better)
                    np.copyto(res, res_new, where=better)
                else:
                    Q[:, acc], P[:, acc] = np.compress(better, tQ, axis=1), np.compress(better, tP, axis=1)
                    for e, x in zip(R, tR, strict=True):
                        if type(e) is not float:
                            e[acc] = x[better]  # type: ignore[index]
                    r[:, acc], res[acc] = np.compress(better, r_new, axis=1), res_new[better]
                iters[idx] += 1
                mu[acc] = np.maximum(mu[acc] * 0.1, 1e-15)
                rej = idx[~better]
                mu[rej] *= 100.0
                stalled[rej] = mu[rej] > 1e4
                # A stationary point of |r|^2 that is not a solution: no step can close the chain.
                far = idx[res[idx] > self.ok_tol]
                if len(far):
                    g, size = _gradient(A, r, far)
                    stalled[far] |= g <= 1e-7 * size
                active = (res > self.tol) & ~stalled
            status = np.full(b, STATUS_OK, dtype=object)
            status[~(res <= self.ok_tol)] = STATUS_NO_CONVERGENCE
            # A least-squares minimum that is not a solution: the configuration is out of reach.
            bad = np.nonzero(res > self.ok_tol)[0]
            if len(bad):
                g, scale = _gradient(A, r, bad)
                # stationary, stalled, or still far from closing after the iterations: out of reach
                out = (g <= 1e-6 * np.maximum(scale, 1e-300)) | stalled[bad] | (res[bad] > 1e-6)
                status[bad[out]] = STATUS_UNREACHABLE
            mode = _mode_of(A)
        st.Q[...], st.P[...] = Q.T, P.T
        for k, e in enumerate(R):
            st.R[:, k // 3, k % 3] = e
        return Solved(st, res, status, iters, mode, mu, stalled, active)


def _sticking_selectors(kind: str, planar: bool, zo: Vec | None, xo: Vec | None) -> tuple[list[Vec], list[Vec]]:
    """:meth:`Closure._selectors` of a sticking contact (its rows as
    :func:`~manipcli.selectors.selector_rows` has them, entry by entry)."""
    ex: Vec = [1.0, 0.0, 0.0]
    ey: Vec = [0.0, 1.0, 0.0]
    ez: Vec = [0.0, 0.0, 1.0]
    if kind == "hard_finger":  # every translation kept: no frame needed
        return ([ex, ey] if planar else [ex, ey, ez]), []
    assert zo is not None
    if planar:
        norm = np.maximum(np.sqrt(add(mul(zo[0], zo[0]), mul(zo[1], zo[1]))), 1e-300)
        zn: Vec = [zo[0] / norm, zo[1] / norm, 0.0]  # type: ignore[operator]
        force = [zn] if kind in ("point", "line", "planar") else [ex, ey]
        return force, ([ez] if kind in ("line", "planar", "line_friction") else [])
    full = [ex, ey, ez]
    if kind == "point":
        return [zo], []
    if kind == "soft_finger":
        return full, [zo]
    if kind in ("line", "line_friction"):
        assert xo is not None
        across = cross(zo, xo)
        return ([zo], [across]) if kind == "line" else (full, [across, zo])
    return [zo], _normal_pair(zo)  # planar


def _subset(tree: object, at: np.ndarray, b: int) -> object:
    """The entries of nested lists and tuples at the points ``at`` of ``b`` (a constant, or a
    column of constants ``(L, 1)``, stays itself)."""
    if isinstance(tree, (list, tuple)):
        return type(tree)(_subset(x, at, b) for x in tree)
    if tree is None or type(tree) is float:
        return tree
    e = np.asarray(tree)
    if e.ndim == 1:
        return e[at]
    return e if e.shape[1] == 1 and b != 1 else e[:, at]


def _scatter(A: np.ndarray, nz: np.ndarray | None, rows: np.ndarray, cols: np.ndarray, value: Entry, valid: np.ndarray, k: int, b: int) -> None:
    """Add a group's entry (one row per member, ``valid`` the members with a column) to ``A``
    (and mark it in ``nz``, unless None)."""
    if type(value) is float and value == 0.0:
        return
    if type(rows) is int:  # one member
        A[rows, cols] += value[0] if type(value) is not float and np.ndim(value) == 2 else value  # type: ignore[index]
        if nz is not None:
            nz[rows, cols] = True
    else:
        A[rows[valid], cols[valid]] += np.broadcast_to(value, (k, b))[valid]
        if nz is not None:
            nz[rows[valid], cols[valid]] = True


def _put(A: np.ndarray, nz: np.ndarray | None, rows: np.ndarray, col: int, value: Entry) -> None:
    if type(value) is float and value == 0.0:
        return
    A[rows, col] = value[0] if type(rows) is int and type(value) is not float and np.ndim(value) == 2 else value  # type: ignore[index]
    if nz is not None:
        nz[rows, col] = True


_ACROSS = {0: (1, 2), 1: (0, 2), 2: (0, 1)}  # the components of rho in rho x e_k


def _turn_of(rho: dict[int, Entry], axis: int) -> Vec:
    """``rho x e_axis`` from the components of ``rho`` it needs (:data:`_ACROSS`)."""
    if axis == 0:
        return [0.0, rho[2], -rho[1]]  # type: ignore[operator]
    if axis == 1:
        return [-rho[2], 0.0, rho[0]]  # type: ignore[operator]
    return [rho[1], -rho[0], 0.0]  # type: ignore[operator]


def _log(M: Rot) -> Vec:
    """Rotation vector of the rotation ``M``, entry by entry (as :func:`log_rotation`)."""
    skew = [mul(0.5, sub(M[7], M[5])), mul(0.5, sub(M[2], M[6])), mul(0.5, sub(M[3], M[1]))]
    sin = np.sqrt(dot(skew, skew))
    cos = 0.5 * (add(M[0], M[4], M[8]) - 1.0)
    angle = np.arctan2(sin, cos)
    with np.errstate(invalid="ignore", divide="ignore"):
        factor = np.where(sin > 1e-12, angle / sin, 1.0 + sin**2 / 6.0)
    return [mul(x, factor) for x in skew]


def _exp(w: Vec) -> Rot:
    """Rotation of the rotation vector ``w``, entry by entry (as :func:`exp_rotation`)."""
    planar = type(w[0]) is float and w[0] == 0.0 and type(w[1]) is float and w[1] == 0.0 and type(w[2]) is not float
    angle = np.sqrt(mul(w[2], w[2]) if planar else dot(w, w))
    th2, turned = angle**2, angle > 1e-12
    with np.errstate(invalid="ignore", divide="ignore"):
        a = np.where(turned, np.sin(angle) / angle, 1.0 - th2 / 6.0)
        b = np.where(turned, (1.0 - np.cos(angle)) / th2, 0.5 - th2 / 24.0)
    if planar:  # a turn about z: the products below that are not of zeros, in their order
        k1, k3 = -w[2], w[2]  # K[1], K[3]
        return [1.0 + b * (k1 * k3), a * k1, 0.0, a * k3, 1.0 + b * (k3 * k1), 0.0, 0.0, 0.0, 1.0]  # type: ignore[operator]
    K: Rot = [0.0, -w[2], w[1], w[2], 0.0, -w[0], -w[1], w[0], 0.0]  # type: ignore[operator]
    K = [0.0 if type(k) is float else k for k in K]
    KK = matmul(K, K)
    return [add(1.0 if i % 4 == 0 else 0.0, mul(a, K[i]), mul(b, KK[i])) for i in range(9)]


def _normal_pair(z: Vec) -> list[Vec]:
    """Unit ``x, y`` with ``(x, y, z)`` right-handed and orthonormal
    (:func:`~manipcli.selectors.normal_pairs`, entry by entry)."""
    zx, zy, zz = (np.asarray(c, dtype=float) for c in z)
    ax, ay, az = np.abs(zx), np.abs(zy), np.abs(zz)
    first = (ax <= ay) & (ax <= az)
    second = ~first & (ay <= az)
    # e_k x z for the axis e_k along the smallest component of z
    x = [
        np.where(first, 0.0, np.where(second, zz, -zy)),
        np.where(first, -zz, np.where(second, 0.0, zx)),
        np.where(first, zy, np.where(second, -zx, 0.0)),
    ]
    norm = np.sqrt(x[0] ** 2 + x[1] ** 2 + x[2] ** 2)
    x = [c / norm for c in x]
    return [list(x), cross(list(z), list(x))]


def _step(A: list[list[Entry]], r: np.ndarray, mu: np.ndarray, b: int) -> np.ndarray:
    """The damped minimum-norm Gauss-Newton step ``-A^T (A A^T + mu (1 + tr A A^T) I)^-1 r``
    (unknowns, b), entry by entry (``A`` as rows of entries, 0.0 where zero by structure): the
    normal equations are solved by Cholesky's method (they are symmetric and positive
    definite); a point where they are not numerically gets NaN, which no residual accepts, and
    its damping grows."""
    m, n = len(A), len(A[0])
    N = [[add(*(mul(A[i][k], A[j][k]) for k in range(n))) if j >= i else 0.0 for j in range(m)] for i in range(m)]
    lam = mu * (1.0 + add(*(N[i][i] for i in range(m))))
    L: list[list[Entry]] = [[0.0] * m for _ in range(m)]
    inv: list[Entry] = [0.0] * m
    for j in range(m):
        L[j][j] = np.sqrt(sub(add(N[j][j], lam), add(*(mul(L[j][k], L[j][k]) for k in range(j)))))
        inv[j] = 1.0 / L[j][j]
        for i in range(j + 1, m):
            L[i][j] = mul(sub(N[j][i], add(*(mul(L[i][k], L[j][k]) for k in range(j)))), inv[j])
    y: list[Entry] = []
    for i in range(m):
        y.append(mul(sub(r[i], add(*(mul(L[i][k], y[k]) for k in range(i)))), inv[i]))
    for i in reversed(range(m)):
        y[i] = mul(sub(y[i], add(*(mul(L[k][i], y[k]) for k in range(i + 1, m)))), inv[i])
    return -stack([add(*(mul(A[i][k], y[i]) for i in range(m))) for k in range(n)], b)


#: The size ``m^2 n`` of the normal equations of ``m`` rows and ``n`` unknowns above which the
#: step is solved matrix by matrix (LAPACK) rather than entry by entry: the Python work of the
#: elimination grows as ``m^2 n``, LAPACK's per matrix slowly (measured: the five-bar's
#: 6 x 6, 216, is faster entry by entry; the Stewart platform's 18 x 24, 7776, matrix by matrix).
_ENTRYWISE = 512
#: Below this many points the step is solved matrix by matrix too: entry by entry, the Python
#: work per operation is then most of the cost (measured on the five-bar: 280 us entry by entry
#: against 50 us matrix by matrix at 16 points, 545 us against 1,900 us at 2,048).
_ENTRYWISE_POINTS = 384


#: Up to this many points tried, the Jacobian is evaluated at all of them even where only some
#: need it: picking out the others' entries costs more than evaluating them.
_JACOBIAN_SUBSET = 1024


def _dense_step(A: np.ndarray, r: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """:func:`_step` solved matrix by matrix (``A`` (rows, unknowns, b)), for normal equations
    too large to be eliminated entry by entry quickly (a singular matrix falls back to least
    squares)."""
    Ad = np.ascontiguousarray(A.transpose(2, 0, 1))
    lhs = Ad @ np.swapaxes(Ad, 1, 2)
    b, m = lhs.shape[:2]
    # the damping added to the diagonal in place (no temporary matrices: the same numbers)
    lhs.reshape(b, m * m)[:, :: m + 1] += (mu * (1.0 + np.trace(lhs, axis1=1, axis2=2)))[:, None]
    rt = np.ascontiguousarray(r.T)
    try:
        y = np.linalg.solve(lhs, rt[:, :, None])
    except np.linalg.LinAlgError:
        y = np.stack([np.linalg.lstsq(L_, r_, rcond=None)[0] for L_, r_ in zip(lhs, rt, strict=True)])[:, :, None]
    return -(np.swapaxes(Ad, 1, 2) @ y)[:, :, 0].T


def _gradient(A: np.ndarray, r: np.ndarray, at: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``|A^T r|`` and ``|A|_F |r|`` at the points ``at``."""
    most = 4 * len(at) > A.shape[2]  # most points: over all of them, then those (no copy of A)
    Aa, ra = (A, r) if most else (A[:, :, at], r[:, at])
    g = np.einsum("ikb,ib->kb", Aa, ra)
    g, size = np.sqrt((g**2).sum(axis=0)), np.sqrt((Aa**2).sum(axis=(0, 1))) * np.sqrt((ra**2).sum(axis=0))
    return (g[at], size[at]) if most else (g, size)


def _mode_of(A: np.ndarray) -> np.ndarray:
    """:meth:`Closure.mode` from the closure's Jacobians (rows, unknowns, b): the sign of the
    determinant by Gaussian elimination with partial pivoting, on every point at once."""
    rows, cols, b = A.shape
    if rows == 0 or rows != cols:
        return np.zeros(b, dtype=int)
    if b < 1024:  # few points: matrix by matrix is cheaper (LU with partial pivoting, LAPACK)
        sign, logdet = np.linalg.slogdet(A.transpose(2, 0, 1))
        return np.where(np.isfinite(logdet), sign, 0.0).astype(int)
    M = A.copy()
    sign = np.ones(b)
    # Step k reads column k only, and later steps only the columns after it: the columns
    # before k are neither swapped nor eliminated (the others' entries are the same numbers).
    for k in range(rows):
        # the pivot: the largest entry of the column on or below the diagonal (the first of equal ones)
        for i in range(k + 1, rows):
            swap = np.abs(M[i, k]) > np.abs(M[k, k])
            if swap.all():  # at every point (often so: the Jacobians of a stack are alike)
                top = M[i, k:].copy()
                M[i, k:] = M[k, k:]
                M[k, k:] = top
                sign = -sign
            elif swap.any():
                top = np.where(swap, M[i, k:], M[k, k:])
                M[i, k:] = np.where(swap, M[k, k:], M[i, k:])
                M[k, k:] = top
                sign = np.where(swap, -sign, sign)
        pivot = M[k, k]
        sign = sign * np.sign(pivot)
        if k + 1 < rows:
            M[k + 1 :, k + 1 :] -= (M[k + 1 :, k] / pivot)[:, None, :] * M[k, k + 1 :][None]
    return np.where(np.isfinite(sign), sign, 0.0).astype(int)
