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

from typing import NamedTuple, Union

import numpy as np

from .kinematics import Structure

Entry = Union[float, np.ndarray]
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


def matvec(R: Rot, v: Vec) -> Vec:
    return [add(mul(R[3 * i], v[0]), mul(R[3 * i + 1], v[1]), mul(R[3 * i + 2], v[2])) for i in range(3)]


def matmul(A: Rot, B: Rot) -> Rot:
    return [add(mul(A[3 * i], B[j]), mul(A[3 * i + 1], B[3 + j]), mul(A[3 * i + 2], B[6 + j])) for i in range(3) for j in range(3)]


def matmul_t(A: Rot, B: Rot) -> Rot:
    """``A B^T``."""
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
    c0, c1, c2 = column(R, 0), column(R, 1), column(R, 2)
    n0 = [add(mul(x, c), mul(y, s)) for x, y in zip(c0, c1, strict=True)]
    n1 = [sub(mul(y, c), mul(x, s)) for x, y in zip(c0, c1, strict=True)]
    return _with_columns(R, (n0, n1, c2))


def _turn_x(R: Rot, c: float, s: float) -> Rot:
    """``R Rx`` for the rotation about x with cosine ``c`` and sine ``s``."""
    c0, c1, c2 = column(R, 0), column(R, 1), column(R, 2)
    n1 = [add(mul(y, c), mul(z, s)) for y, z in zip(c1, c2, strict=True)]
    n2 = [sub(mul(z, c), mul(y, s)) for y, z in zip(c1, c2, strict=True)]
    return _with_columns(R, (c0, n1, n2))


def _moved(t: Vec, direction: Vec, amount: Entry) -> Vec:
    return [add(x, mul(u, amount)) for x, u in zip(t, direction, strict=True)]


def axis_rotation(u: list[float], c: Entry, s: Entry) -> Rot:
    """The rotation about the constant unit axis ``u`` with cosine ``c`` and sine ``s``:
    ``c I + s K + (1 - c) u u^T`` (Rodrigues), ``K`` the cross-product matrix of ``u``."""
    omc = sub(1.0, c)
    K = [0.0, -u[2], u[1], u[2], 0.0, -u[0], -u[1], u[0], 0.0]
    return [add(c if i == j else 0.0, mul(s, K[3 * i + j]), mul(omc, u[i] * u[j])) for i in range(3) for j in range(3)]


class PointFrames(NamedTuple):
    """Frames of a stack of ``b`` points, entry by entry: per limb its links' rotations and
    positions (links 0..n), the origins and axes of the moving joints (in the order of
    :class:`~manipcli.kinematics.Motions`), and per contact its point, its link's rotation and its
    ``z`` and ``x`` directions (``None`` where the contact has none)."""

    b: int
    rotations: list[list[Rot]]
    positions: list[list[Vec]]
    origins: list[Vec]
    axes: list[Vec]
    points: list[Vec]
    link_rotations: list[Rot]
    z: list[Vec | None]
    x: list[Vec | None]

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Origins and axes (b, m, 3), contact points, z and x (b, n, 3) (0 where a contact has
        no such direction), as :class:`~manipcli.kinematics.Frames` has them."""
        b = self.b

        def block(vectors: list[Vec | None]) -> np.ndarray:
            out = np.zeros((b, len(vectors), 3))
            for k, v in enumerate(vectors):
                if v is not None:
                    for a in range(3):
                        out[:, k, a] = v[a]
            return out

        return block(list(self.origins)), block(list(self.axes)), block(list(self.points)), block(self.z), block(self.x)


class Chains:
    """A structure's chains, constants folded into Python floats, evaluated entry by entry."""

    def __init__(self, structure: Structure):
        self.structure = structure
        mo = structure.motions
        self.followers = mo.followers
        self.variable, self.multiplier, self.offset = mo.variable, mo.multiplier, mo.offset
        self.m = len(mo.variable)
        self.limbs = []
        for limb in structure.limbs:
            joints = []
            for k in range(len(limb.joints)):
                e = int(limb.joints[k])
                theta, d, a, alpha = (float(x) for x in limb.const[k])
                joints.append(
                    (
                        e,
                        bool(limb.revolute[k]),
                        theta, d, a, float(np.cos(alpha)), float(np.sin(alpha)),
                        constants(limb.origin[k][:3, :3]), constants(limb.origin[k][:3, 3]), constants(limb.axis[k]),
                    )
                )
            self.limbs.append((limb.convention, constants(limb.base[:3, :3]), constants(limb.base[:3, 3]), joints))
        self.contacts = [
            (c.limb, c.link, constants(c.point), None if c.z is None else constants(c.z), None if c.x is None else constants(c.x))
            for c in structure.contacts
        ]

    def motion_values(self, Q: np.ndarray) -> np.ndarray:
        """The moving joints' values (m, b) at joint variables ``Q`` (q, b)."""
        if not self.followers:
            return Q
        return Q[self.variable] * self.multiplier[:, None] + self.offset[:, None]

    def evaluate(self, Q: np.ndarray) -> PointFrames:
        """Every frame at joint variables ``Q``, shape ``(q, b)`` (one column per point)."""
        V = self.motion_values(Q)
        b = Q.shape[1]
        origins: list[Vec] = [[0.0, 0.0, 0.0]] * self.m
        axes: list[Vec] = [[0.0, 0.0, 0.0]] * self.m
        rotations, positions = [], []
        for convention, R0, t0, joints in self.limbs:
            R: Rot = list(R0)
            t: Vec = list(t0)
            Rs, ts = [R], [t]
            for e, revolute, theta, d, a, ca, sa, Ro, to, u in joints:
                v = V[e] if e >= 0 else 0.0
                if convention == "urdf":
                    if any(to):
                        t = [add(x, y) for x, y in zip(t, matvec(R, to), strict=True)]
                    R = matmul(R, Ro)
                    if e >= 0:
                        origins[e], axes[e] = t, matvec(R, u)
                        if revolute:
                            R = matmul(R, axis_rotation(u, np.cos(v), np.sin(v)))
                        else:
                            t = _moved(t, axes[e], v)
                elif convention == "modified":
                    R = _turn_x(R, ca, sa)
                    t = _moved(t, column(R, 0), a)
                    if revolute:
                        R = _turn_z(R, np.cos(v), np.sin(v))
                        t = _moved(t, column(R, 2), d)
                    else:
                        R = _turn_z(R, float(np.cos(theta)), float(np.sin(theta)))
                        t = _moved(t, column(R, 2), v)
                    if e >= 0:
                        origins[e], axes[e] = t, column(R, 2)
                else:  # standard
                    if e >= 0:
                        origins[e], axes[e] = t, column(R, 2)
                    z = column(R, 2)
                    if revolute:
                        R = _turn_z(R, np.cos(v), np.sin(v))
                        t = _moved(t, z, d)
                    else:
                        R = _turn_z(R, float(np.cos(theta)), float(np.sin(theta)))
                        t = _moved(t, z, v)
                    t = _moved(t, column(R, 0), a)
                    R = _turn_x(R, ca, sa)
                Rs.append(R)
                ts.append(t)
            rotations.append(Rs)
            positions.append(ts)
        points, link_rot, zs, xs = [], [], [], []
        for limb, link, point, z, x in self.contacts:
            R, t = rotations[limb][link], positions[limb][link]
            points.append([add(p, q) for p, q in zip(t, matvec(R, point), strict=True)])
            link_rot.append(R)
            zs.append(None if z is None else matvec(R, z))
            xs.append(None if x is None else matvec(R, x))
        return PointFrames(b, rotations, positions, origins, axes, points, link_rot, zs, xs)
