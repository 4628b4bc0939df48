"""Kinematics entry by entry over a stack of points (structure of arrays).

The closure evaluates the same small chain products and solves at thousands of points at
once. Written as stacked 4x4 products, each of them pays LAPACK's and BLAS's cost per small
matrix and multiplies the zeros of a planar chain; here each entry of a vector or matrix is
either one array over the points (shape ``(b,)``) or a Python ``float`` when it is the same at
every point (a DH constant, the 0 and 1 of a planar frame). Products and sums skip the
entries that are exactly 0 (and multiplications by exactly 1), so a planar chain costs what
its plane costs, and constants are folded once per evaluation.

A vector is a list of 3 entries, a rotation a list of 9 (row-major). :class:`Chains` holds a
structure's chains in this form and evaluates, at joint variables ``Q`` given as ``(q, b)``,
every link frame, the joint origins and axes and the contacts' frames (:class:`PointFrames`).
:func:`manipcli.kinematics.Structure.frames` (4x4 transforms, one configuration at a time in
``manip analyze``) is the reference the tests compare it with.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .kinematics import Structure

Entry = float | np.ndarray
Vec = list[Entry]
Rot = list[Entry]


def mul(a: Entry, b: Entry) -> Entry:
    """``a * b``, 0.0 when either is the constant 0, the other when one is the constant 1."""
    if type(a) is float:
        if a == 0.0:
            return 0.0
        if a == 1.0:
            return b
        if a == -1.0:
            return -b
    if type(b) is float:
        if b == 0.0:
            return 0.0
        if b == 1.0:
            return a
        if b == -1.0:
            return -a
    return a * b


def add(*terms: Entry) -> Entry:
    """The sum of ``terms``, the constant zeros skipped."""
    out: Entry = 0.0
    for t in terms:
        if type(t) is float and t == 0.0:
            continue
        out = t if type(out) is float and out == 0.0 else out + t
    return out


def sub(a: Entry, b: Entry) -> Entry:
    """``a - b``, the constant zeros skipped."""
    if type(b) is float and b == 0.0:
        return a
    if type(a) is float and a == 0.0:
        return -b
    return a - b


def dot(u: Vec, v: Vec) -> Entry:
    return add(*(mul(x, y) for x, y in zip(u, v, strict=True)))


def cross(u: Vec, v: Vec) -> Vec:
    return [
        sub(mul(u[1], v[2]), mul(u[2], v[1])),
        sub(mul(u[2], v[0]), mul(u[0], v[2])),
        sub(mul(u[0], v[1]), mul(u[1], v[0])),
    ]


def _turns_z(R: Rot) -> bool:
    """Whether ``R`` is a turn about z by its constants (the third row and column those of
    the identity): the products with them are then the constants they give."""
    r2, r5, r6, r7, r8 = R[2], R[5], R[6], R[7], R[8]
    return (
        type(r2) is float and type(r5) is float and type(r6) is float and type(r7) is float and type(r8) is float
        and r2 == 0.0 and r5 == 0.0 and r6 == 0.0 and r7 == 0.0 and r8 == 1.0
    )


def matvec(R: Rot, v: Vec) -> Vec:
    if _turns_z(R):  # the same sums, without the products of constant zeros
        return [add(mul(R[0], v[0]), mul(R[1], v[1])), add(mul(R[3], v[0]), mul(R[4], v[1])), add(v[2])]
    return [add(mul(R[3 * i], v[0]), mul(R[3 * i + 1], v[1]), mul(R[3 * i + 2], v[2])) for i in range(3)]


def matmul(A: Rot, B: Rot) -> Rot:
    if _turns_z(A) and _turns_z(B):  # the same sums, without the products of constant zeros
        return [
            add(mul(A[0], B[0]), mul(A[1], B[3])), add(mul(A[0], B[1]), mul(A[1], B[4])), 0.0,
            add(mul(A[3], B[0]), mul(A[4], B[3])), add(mul(A[3], B[1]), mul(A[4], B[4])), 0.0,
            0.0, 0.0, 1.0,
        ]
    return [add(mul(A[3 * i], B[j]), mul(A[3 * i + 1], B[3 + j]), mul(A[3 * i + 2], B[6 + j])) for i in range(3) for j in range(3)]


def matmul_t(A: Rot, B: Rot) -> Rot:
    """``A B^T``."""
    if _turns_z(A) and _turns_z(B):
        return [
            add(mul(A[0], B[0]), mul(A[1], B[1])), add(mul(A[0], B[3]), mul(A[1], B[4])), 0.0,
            add(mul(A[3], B[0]), mul(A[4], B[1])), add(mul(A[3], B[3]), mul(A[4], B[4])), 0.0,
            0.0, 0.0, 1.0,
        ]
    return [add(mul(A[3 * i], B[3 * j]), mul(A[3 * i + 1], B[3 * j + 1]), mul(A[3 * i + 2], B[3 * j + 2])) for i in range(3) for j in range(3)]


def column(R: Rot, j: int) -> Vec:
    return [R[j], R[3 + j], R[6 + j]]


def constants(M: np.ndarray) -> list[Entry]:
    """The entries of a constant array as Python floats (row-major)."""
    return [float(x) for x in np.asarray(M, dtype=float).ravel()]


def take(e: Entry, idx: np.ndarray) -> Entry:
    """The entry at the points ``idx`` (a constant stays itself)."""
    return e if type(e) is float else e[idx]  # type: ignore[index]


def full(e: Entry, b: int) -> np.ndarray:
    """The entry as an array over ``b`` points."""
    return np.full(b, e) if type(e) is float else np.asarray(e)


def stack(entries: list[Entry], b: int) -> np.ndarray:
    """Entries as one array ``(len(entries), b)``."""
    out = np.empty((len(entries), b))
    for k, e in enumerate(entries):
        out[k] = e
    return out


def _with_columns(R: Rot, cols: tuple[Vec, Vec, Vec]) -> Rot:
    return [cols[j][i] for i in range(3) for j in range(3)]


def _turn_z(R: Rot, c: Entry, s: Entry) -> Rot:
    """``R Rz`` for the rotation about z with cosine ``c`` and sine ``s``."""
    if type(c) is float and c == 1.0 and type(s) is float and s == 0.0:
        return R  # no turn (the products would give R's entries back)
    if _turns_z(R):  # the same products, without those of constant zeros (they give 0.0)
        return [
            add(mul(R[0], c), mul(R[1], s)), sub(mul(R[1], c), mul(R[0], s)), R[2],
            add(mul(R[3], c), mul(R[4], s)), sub(mul(R[4], c), mul(R[3], s)), R[5],
            0.0, 0.0, R[8],
        ]
    c0, c1, c2 = column(R, 0), column(R, 1), column(R, 2)
    n0 = [add(mul(x, c), mul(y, s)) for x, y in zip(c0, c1, strict=True)]
    n1 = [sub(mul(y, c), mul(x, s)) for x, y in zip(c0, c1, strict=True)]
    return _with_columns(R, (n0, n1, c2))


def _turn_x(R: Rot, c: float, s: float) -> Rot:
    """``R Rx`` for the rotation about x with cosine ``c`` and sine ``s``."""
    if type(c) is float and c == 1.0 and type(s) is float and s == 0.0:
        return R
    c0, c1, c2 = column(R, 0), column(R, 1), column(R, 2)
    n1 = [add(mul(y, c), mul(z, s)) for y, z in zip(c1, c2, strict=True)]
    n2 = [sub(mul(z, c), mul(y, s)) for y, z in zip(c1, c2, strict=True)]
    return _with_columns(R, (c0, n1, n2))


def _moved(t: Vec, direction: Vec, amount: Entry) -> Vec:
    if type(amount) is float and amount == 0.0:
        return t
    return [add(x, mul(u, amount)) for x, u in zip(t, direction, strict=True)]


def axis_rotation(u: Vec, c: Entry, s: Entry) -> Rot:
    """The rotation about the constant unit axis ``u`` with cosine ``c`` and sine ``s``:
    ``c I + s K + (1 - c) u u^T`` (Rodrigues), ``K`` the cross-product matrix of ``u``."""
    omc = sub(1.0, c)
    K: Rot = [0.0, mul(-1.0, u[2]), u[1], u[2], 0.0, mul(-1.0, u[0]), mul(-1.0, u[1]), u[0], 0.0]
    return [add(c if i == j else 0.0, mul(s, K[3 * i + j]), mul(omc, mul(u[i], u[j]))) for i in range(3) for j in range(3)]


def const(values: object) -> Entry:
    """Constants of the members of a group: one float when they are all equal, else a column
    ``(L, 1)`` that broadcasts against entries ``(L, b)``."""
    v = np.asarray(values, dtype=float).ravel()
    return float(v[0]) if np.all(v == v[0]) else v[:, None]


def pick(e: Entry, rows: np.ndarray | int) -> Entry:
    """The rows ``rows`` of a group's entry (a float stays itself, one row of a column of
    constants is a float)."""
    if type(e) is float or e.ndim == 1:  # type: ignore[union-attr]
        return e  # a constant, or an entry of a group of one limb
    if type(rows) is int and e.shape[1] == 1:  # type: ignore[union-attr]
        return float(e[rows, 0])  # type: ignore[index]
    return e[rows]  # type: ignore[index]


def _zero(v: list[Entry]) -> bool:
    return all(type(x) is float and x == 0.0 for x in v)


class GroupFrames(NamedTuple):
    """Frames of one group of limbs (the same convention and joints: the legs of a platform),
    entry by entry, each entry ``(L, b)`` over the group's ``L`` limbs and ``b`` points, ``(b,)``
    in a group of one limb (or a constant, ``(L, 1)`` where the limbs' differ): per link 0..n
    its rotation and position, per joint its origin and axis."""

    members: list[int]  # the limbs, in the order of the rows of the entries
    motions: np.ndarray  # (n, L): each joint's motion (Structure.motions), -1 for a fixed joint
    rotations: list[Rot]
    positions: list[Vec]
    origins: list[Vec]
    axes: list[Vec]


_CHAINS: dict[int, tuple[Structure, Chains]] = {}


class Chains:
    """A structure's chains, constants folded into Python floats, evaluated entry by entry; the
    limbs of the same convention and joints (fixed and prismatic at the same places) are
    evaluated together, their entries stacked ``(L, b)``."""

    def __init__(self, structure: Structure):
        self.structure = structure
        mo = structure.motions
        self.followers = mo.followers
        self.variable, self.multiplier, self.offset = mo.variable, mo.multiplier, mo.offset
        self.m = len(mo.variable)
        groups: dict[tuple[object, ...], list[int]] = {}
        for i, limb in enumerate(structure.limbs):
            key = (limb.convention, len(limb.joints), tuple(bool(k < 0) for k in limb.joints), tuple(bool(r) for r in limb.revolute))
            groups.setdefault(key, []).append(i)
        self.groups = []
        #: per limb: its group and its row in the group's entries
        self.place: dict[int, tuple[int, int]] = {}
        for g, members in enumerate(groups.values()):
            limbs = [structure.limbs[i] for i in members]
            for row, i in enumerate(members):
                self.place[i] = (g, row)
            n = len(limbs[0].joints)
            joints = []
            for k in range(n):
                c = np.array([lb.const[k] for lb in limbs])  # (L, 4)
                alpha = c[:, 3]
                joints.append(
                    (
                        np.array([int(lb.joints[k]) for lb in limbs]),
                        bool(limbs[0].revolute[k]),
                        const(np.cos(c[:, 0])), const(np.sin(c[:, 0])), const(c[:, 1]), const(c[:, 2]),
                        const(np.cos(alpha)), const(np.sin(alpha)),
                        [const([lb.origin[k][a // 3, a % 3] for lb in limbs]) for a in range(9)],
                        [const([lb.origin[k][a, 3] for lb in limbs]) for a in range(3)],
                        [const([lb.axis[k][a] for lb in limbs]) for a in range(3)],
                    )
                )
            base_R = [const([lb.base[a // 3, a % 3] for lb in limbs]) for a in range(9)]
            base_t = [const([lb.base[a, 3] for lb in limbs]) for a in range(3)]
            motions = np.array([j[0] for j in joints], dtype=int).reshape(n, len(members))
            self.groups.append((members, limbs[0].convention, base_R, base_t, joints, motions))

    @classmethod
    def of(cls, structure: Structure) -> Chains:
        """The chains of ``structure``, made once for it (the last few structures are kept:
        a sweep's chunks are assembled from the same one)."""
        key = id(structure)
        hit = _CHAINS.get(key)
        if hit is not None and hit[0] is structure:
            return hit[1]
        chains = cls(structure)
        if len(_CHAINS) >= 8:
            _CHAINS.pop(next(iter(_CHAINS)))
        _CHAINS[key] = (structure, chains)
        return chains

    def motion_values(self, Q: np.ndarray) -> np.ndarray:
        """The moving joints' values (m, b) at joint variables ``Q`` (q, b)."""
        if not self.followers:
            return Q
        return Q[self.variable] * self.multiplier[:, None] + self.offset[:, None]

    def held_turns(self, Q: np.ndarray, free: np.ndarray) -> dict[tuple[int, int], tuple[np.ndarray, np.ndarray]]:
        """The cosines and sines of the revolute joints whose variables are not ``free`` (a mask
        over the joint variables), at joint variables ``Q`` (q, b), keyed by group and joint,
        as :meth:`evaluate` takes them: they stay while only the free variables change."""
        V = self.motion_values(Q)
        out = {}
        for g, (_, _, _, _, joints, _) in enumerate(self.groups):
            for k, (e, revolute, *_) in enumerate(joints):
                if revolute and e[0] >= 0 and not free[self.variable[e]].any():
                    v = V[e[0]] if len(e) == 1 else V[e]
                    out[(g, k)] = (np.cos(v), np.sin(v))
        return out

    def evaluate(self, Q: np.ndarray, turns: dict[tuple[int, int], tuple[Entry, Entry]] | None = None) -> list[GroupFrames]:
        """Every frame at joint variables ``Q``, shape ``(q, b)`` (one column per point), per
        group of limbs; ``turns``: cosines and sines already known (:meth:`held_turns`)."""
        V = self.motion_values(Q)
        out = []
        known = {} if turns is None else turns
        for g, (members, convention, R0, t0, joints, motions) in enumerate(self.groups):
            R: Rot = list(R0)
            t: Vec = list(t0)
            Rs, ts, origins, axes = [R], [t], [], []
            for k, (e, revolute, cth, sth, d, a, ca, sa, Ro, to, u) in enumerate(joints):
                fixed = e[0] < 0
                v: Entry = 0.0 if fixed else V[e[0]] if len(e) == 1 else V[e]  # one limb: entries (b,)
                if revolute:  # (a fixed one too: turned by cos 0 and sin 0, numpy scalars)
                    cs = known.get((g, k))
                    cv, sv = (np.cos(v), np.sin(v)) if cs is None else cs
                if convention == "urdf":
                    if not _zero(to):
                        t = [add(x, y) for x, y in zip(t, matvec(R, to), strict=True)]
                    R = matmul(R, Ro)
                    origins.append(t)
                    axes.append(matvec(R, u))
                    if not fixed:
                        if revolute:
                            R = matmul(R, axis_rotation(u, cv, sv))
                        else:
                            t = _moved(t, axes[-1], v)
                elif convention == "modified":
                    R = _turn_x(R, ca, sa)  # type: ignore[arg-type]
                    t = _moved(t, column(R, 0), a)
                    if revolute:
                        R = _turn_z(R, cv, sv)
                        t = _moved(t, column(R, 2), d)
                    else:
                        R = _turn_z(R, cth, sth)
                        t = _moved(t, column(R, 2), v)
                    origins.append(t)
                    axes.append(column(R, 2))
                else:  # standard
                    origins.append(t)
                    axes.append(column(R, 2))
                    z = column(R, 2)
                    if revolute:
                        R = _turn_z(R, cv, sv)
                        t = _moved(t, z, d)
                    else:
                        R = _turn_z(R, cth, sth)
                        t = _moved(t, z, v)
                    t = _moved(t, column(R, 0), a)
                    R = _turn_x(R, ca, sa)  # type: ignore[arg-type]
                Rs.append(R)
                ts.append(t)
            out.append(GroupFrames(members, motions, Rs, ts, origins, axes))
        return out

    def frames(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Joint origins and axes (b, m, 3), contact points, z and x (b, n, 3) (0 where a
        contact has no such direction) at joint variables ``Q`` (b, q), as
        :meth:`~manipcli.kinematics.Structure.frames` gives them."""
        b = Q.shape[0]
        groups = self.evaluate(np.ascontiguousarray(Q.T))
        st = self.structure
        origins, axes = np.zeros((b, self.m, 3)), np.zeros((b, self.m, 3))
        for gf in groups:
            for k in range(gf.motions.shape[0]):
                for row, e in enumerate(gf.motions[k]):
                    if e >= 0:
                        for a in range(3):
                            origins[:, e, a] = pick(gf.origins[k][a], row)
                            axes[:, e, a] = pick(gf.axes[k][a], row)
        n = len(st.contacts)
        C, Z, X = np.zeros((b, n, 3)), np.zeros((b, n, 3)), np.zeros((b, n, 3))
        for i, c in enumerate(st.contacts):
            g, row = self.place[c.limb]
            R = [pick(x, row) for x in groups[g].rotations[c.link]]
            t = [pick(x, row) for x in groups[g].positions[c.link]]
            for a, v in enumerate(add(x, y) for x, y in zip(t, matvec(R, constants(c.point)), strict=True)):
                C[:, i, a] = v
            if c.z is not None:
                for a, v in enumerate(matvec(R, constants(c.z))):
                    Z[:, i, a] = v
            if c.x is not None:
                for a, v in enumerate(matvec(R, constants(c.x))):
                    X[:, i, a] = v
        return origins, axes, C, Z, X
