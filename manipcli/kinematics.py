"""Forward kinematics on stacks of configurations: DH chains to joint frames, and contact frames.

A mechanism's :class:`Structure` (DH constants, bases, each contact's frame in its link) is read
from the file once; :meth:`Structure.frames` then evaluates any stack of joint-variable vectors
``Q`` (shape ``(b, q)``) with stacked numpy operations. One configuration is a stack of one:
:func:`forward_kinematics` evaluates the file's configuration this way and returns it as a
:class:`Kinematics` (named joints and contacts in the world), with the planarity problems found.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from .errors import Problem

if TYPE_CHECKING:  # pragma: no cover
    from .model import Base, Mechanism


def as3(v: object) -> np.ndarray:
    """A 2- or 3-vector as a 3-vector (planar vectors get z = 0)."""
    a = np.asarray(v, dtype=float)
    return np.array([a[0], a[1], 0.0]) if a.shape == (2,) else a


def _unit(v: object) -> np.ndarray:
    a = as3(v)
    return a / np.linalg.norm(a)


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rotation ``Rz(yaw) Ry(pitch) Rx(roll)`` about the fixed axes (URDF), shape (3, 3)."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1.0]])
    Ry = np.array([[cp, 0, sp], [0, 1.0, 0], [-sp, 0, cp]])
    Rx = np.array([[1.0, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return Rz @ Ry @ Rx


def dh_standard(theta: np.ndarray, d: np.ndarray, a: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """Standard (distal) DH link transforms ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``.

    The arguments broadcast against each other; the result has their shape followed by (4, 4).
    """
    theta, d, a, alpha = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (theta, d, a, alpha)))
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    A = np.zeros(theta.shape + (4, 4))
    A[..., 0, 0], A[..., 0, 1], A[..., 0, 2], A[..., 0, 3] = ct, -st * ca, st * sa, a * ct
    A[..., 1, 0], A[..., 1, 1], A[..., 1, 2], A[..., 1, 3] = st, ct * ca, -ct * sa, a * st
    A[..., 2, 1], A[..., 2, 2], A[..., 2, 3] = sa, ca, d
    A[..., 3, 3] = 1.0
    return A


def dh_modified(theta: np.ndarray, d: np.ndarray, a: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """Modified (Craig) DH link transforms ``Rx(alpha) Tx(a) Rz(theta) Tz(d)``, as :func:`dh_standard`."""
    theta, d, a, alpha = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (theta, d, a, alpha)))
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    A = np.zeros(theta.shape + (4, 4))
    A[..., 0, 0], A[..., 0, 1], A[..., 0, 3] = ct, -st, a
    A[..., 1, 0], A[..., 1, 1], A[..., 1, 2], A[..., 1, 3] = st * ca, ct * ca, -sa, -sa * d
    A[..., 2, 0], A[..., 2, 1], A[..., 2, 2], A[..., 2, 3] = st * sa, ct * sa, ca, ca * d
    A[..., 3, 3] = 1.0
    return A


def base_transform(base: Base, angle_scale: float = 1.0) -> np.ndarray:
    """Pose ``T_world_base`` of a limb's base, shape (4, 4)."""
    if base.matrix is not None:
        T = np.array(base.matrix, dtype=float)
        U, _, Vt = np.linalg.svd(T[:3, :3])  # the nearest rotation to a block given to few digits
        T[:3, :3] = U @ Vt
        return T
    T = np.eye(4)
    if base.rpy is not None:
        T[:3, :3] = rpy_matrix(*(angle_scale * np.asarray(base.rpy, dtype=float)))
    if base.position is not None:
        T[:3, 3] = as3(base.position)
    return T


class LimbChain(NamedTuple):
    """One limb's fixed data: its base pose and the DH constants of its joints."""

    base: np.ndarray  # T_world_base, shape (4, 4)
    modified: bool
    joints: np.ndarray  # global indices of the limb's joints, in order, shape (n,)
    const: np.ndarray  # DH constants per joint: theta, d, a, alpha (radians), shape (n, 4)
    revolute: np.ndarray  # shape (n,)


def _limb_groups(limbs: list[LimbChain]) -> list[list[int]]:
    """The limbs' indices, grouped by number of joints and DH convention (in order of first appearance)."""
    groups: dict[tuple[int, bool], list[int]] = {}
    for i, limb in enumerate(limbs):
        groups.setdefault((len(limb.joints), limb.modified), []).append(i)
    return list(groups.values())


class ContactSpec(NamedTuple):
    """A contact's frame in the frame of the link it touches (directions unit, or None)."""

    name: str
    type: str
    limb: int
    link: int
    point: np.ndarray  # shape (3,)
    z: np.ndarray | None  # normal (contact types) or axis (revolute, prismatic joint models)
    x: np.ndarray | None  # tangent of a line contact, orthogonal to z


class Frames(NamedTuple):
    """World frames of a stack of ``b`` configurations.

    ``links[i]`` holds ``T_world_link`` of limb ``i``'s links 0..n, shape (b, n + 1, 4, 4);
    joint origins and unit axes have shape (b, q, 3); contact points, ``z`` and ``x`` directions
    (b, n_contacts, 3), with 0 where a contact has no such direction.
    """

    links: list[np.ndarray]
    origins: np.ndarray
    axes: np.ndarray
    points: np.ndarray
    z: np.ndarray
    x: np.ndarray


class Structure(NamedTuple):
    """What a configuration does not change: limbs, joints, contacts attached to their links."""

    planar: bool
    limbs: list[LimbChain]
    contacts: list[ContactSpec]
    q0: np.ndarray  # joint variables of the file (theta in radians, or d), shape (q,)
    p0: np.ndarray  # reference point of the file, shape (3,)
    joint_names: list[str]
    joint_limb: np.ndarray  # limb of each joint, shape (q,)
    joint_index: np.ndarray  # 0-based position of each joint in its limb, shape (q,)
    actuated: np.ndarray  # boolean mask over the joints, shape (q,)
    prismatic: np.ndarray  # boolean mask over the joints, shape (q,)
    moves: np.ndarray  # (n_contacts, q): joint j moves contact i
    angle_scale: float  # radians per unit of the file's angles

    @property
    def revolute(self) -> np.ndarray:
        return ~self.prismatic

    def link_frames(self, Q: np.ndarray) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
        """Link frames per limb (b, n + 1, 4, 4), joint origins (b, q, 3) and axes (b, q, 3).

        Limbs with the same number of joints and DH convention (the legs of a platform, the
        fingers of a hand) are evaluated together, as one stack.
        """
        b, q = Q.shape
        origins = np.zeros((b, q, 3))
        axes = np.zeros((b, q, 3))
        links: list[np.ndarray] = [np.empty(0)] * len(self.limbs)
        for members in _limb_groups(self.limbs):
            group = [self.limbs[i] for i in members]
            n = len(group[0].joints)
            out = np.empty((b, len(group), n + 1, 4, 4))
            out[:, :, 0] = np.stack([limb.base for limb in group])
            if n:
                joints = np.stack([limb.joints for limb in group])  # (L, n)
                const = np.stack([limb.const for limb in group])  # (L, n, 4)
                revolute = np.stack([limb.revolute for limb in group])
                v = Q[:, joints]  # (b, L, n)
                theta = np.where(revolute, v, const[:, :, 0])
                d = np.where(revolute, const[:, :, 1], v)
                A = (dh_modified if group[0].modified else dh_standard)(theta, d, const[:, :, 2], const[:, :, 3])
                for k in range(n):
                    out[:, :, k + 1] = out[:, :, k] @ A[:, :, k]
                # the frame whose z is joint k's axis: the one before it (standard), its own (modified)
                F = out[:, :, 1:] if group[0].modified else out[:, :, :-1]
                flat = joints.ravel()
                origins[:, flat] = F[..., :3, 3].reshape(b, len(flat), 3)
                axes[:, flat] = F[..., :3, 2].reshape(b, len(flat), 3)
            for j, i in enumerate(members):
                links[i] = out[:, j]
        return links, origins, axes

    def frames(self, Q: np.ndarray) -> Frames:
        """The world frames of joints and contacts at joint variables ``Q`` (b, q)."""
        links, origins, axes = self.link_frames(Q)
        b = Q.shape[0]
        n = len(self.contacts)
        C, Z, X = np.zeros((b, n, 3)), np.zeros((b, n, 3)), np.zeros((b, n, 3))
        for i, c in enumerate(self.contacts):
            T = links[c.limb][:, c.link]
            R = T[:, :3, :3]
            C[:, i] = T[:, :3, 3] + R @ c.point
            if c.z is not None:
                Z[:, i] = R @ c.z
            if c.x is not None:
                X[:, i] = R @ c.x
        return Frames(links, origins, axes, C, Z, X)

    @classmethod
    def of(cls, mech: Mechanism) -> Structure:
        """The structure of a validated mechanism, its contact data brought into link frames."""
        s = mech.angle_scale
        limbs, q0, names, limb_of, index_of, actuated, prismatic = [], [], [], [], [], [], []
        start = 0
        for i, limb in enumerate(mech.limbs):
            n = len(limb.joints)
            const = np.array([[s * j.theta, j.d, j.a, s * j.alpha] for j in limb.joints], dtype=float).reshape(n, 4)
            revolute = np.array([j.type == "revolute" for j in limb.joints], dtype=bool)
            q0 += [const[k, 0] if revolute[k] else const[k, 1] for k in range(n)]
            names += [j.name for j in limb.joints]
            limb_of += [i] * n
            index_of += list(range(n))
            actuated += [j.actuated for j in limb.joints]
            prismatic += [not r for r in revolute]
            base = base_transform(limb.base, s)
            limbs.append(LimbChain(base, limb.convention == "modified", np.arange(start, start + n), const, revolute))
            start += n
        shell = cls(
            mech.planar, limbs, [], np.array(q0, dtype=float), as3(mech.object.position), names,
            np.array(limb_of, dtype=int), np.array(index_of, dtype=int), np.array(actuated, dtype=bool),
            np.array(prismatic, dtype=bool), np.zeros((0, len(q0)), dtype=bool), s,
        )
        links, _, _ = shell.link_frames(shell.q0[None])
        limb_index = {lb.name: i for i, lb in enumerate(mech.limbs)}
        contacts = []
        for c in mech.contacts:
            i = limb_index[c.limb]
            link = len(mech.limbs[i].joints) if c.link is None else c.link
            T = links[i][0, link]
            R, o = T[:3, :3], T[:3, 3]
            # data given in the world is brought into the link frame at the file's configuration
            to_link = np.eye(3) if c.frame == "link" else R.T
            if c.position is None:
                point = np.zeros(3)
            else:
                point = as3(c.position) if c.frame == "link" else R.T @ (as3(c.position) - o)
            z_src = c.axis if c.type in ("revolute", "prismatic") else c.normal
            z = to_link @ _unit(z_src) if z_src is not None else None
            if mech.planar and c.type == "revolute" and z is None:
                z = R.T @ np.array([0.0, 0.0, 1.0])
            x = None
            if c.tangent is not None and c.type in ("line", "line_friction"):
                x = to_link @ _unit(c.tangent)
                if z is not None:  # the tangent orthogonalised against the normal
                    x = x - z * float(z @ x)
                    x = x / np.linalg.norm(x)
            contacts.append(ContactSpec(c.name, c.type, i, link, point, z, x))
        moves = np.array(
            [[limb_of[j] == c.limb and index_of[j] < c.link for j in range(len(q0))] for c in contacts], dtype=bool
        ).reshape(len(contacts), len(q0))
        return cls(
            shell.planar, limbs, contacts, shell.q0, shell.p0, names, shell.joint_limb, shell.joint_index,
            shell.actuated, shell.prismatic, moves, s,
        )


# --- one configuration, by name ---------------------------------------------------------------


@dataclass(frozen=True)
class JointFrame:
    """A joint in the world: where it is, its axis, and which limb links it moves."""

    name: str
    limb: int
    index: int  # 0-based position in the limb; it moves links index+1 ..
    revolute: bool
    actuated: bool
    origin: np.ndarray  # shape (3,)
    axis: np.ndarray  # shape (3,), unit


class ContactFrame(NamedTuple):
    """A contact in the world: point ``c``, unit normal/axis ``z`` and tangent ``x`` (may be None)."""

    name: str
    type: str
    limb: int
    link: int
    point: np.ndarray  # shape (3,)
    z: np.ndarray | None
    x: np.ndarray | None


class Kinematics(NamedTuple):
    """One configuration: the structure with its frames (a stack of one) and the reference point."""

    structure: Structure
    frames: Frames
    object_point: np.ndarray  # shape (3,)

    @property
    def joints(self) -> list[JointFrame]:
        st, f = self.structure, self.frames
        return [
            JointFrame(
                name, int(st.joint_limb[j]), int(st.joint_index[j]), not bool(st.prismatic[j]),
                bool(st.actuated[j]), f.origins[0, j], f.axes[0, j],
            )
            for j, name in enumerate(st.joint_names)
        ]

    @property
    def contacts(self) -> list[ContactFrame]:
        f = self.frames
        return [
            ContactFrame(
                c.name, c.type, c.limb, c.link, f.points[0, i],
                None if c.z is None else f.z[0, i], None if c.x is None else f.x[0, i],
            )
            for i, c in enumerate(self.structure.contacts)
        ]

    @property
    def link_frames(self) -> list[list[np.ndarray]]:
        """Per limb, ``T_world_link`` of links 0..n, each shape (4, 4)."""
        return [list(links[0]) for links in self.frames.links]


def _tilt_cause(mech: Mechanism, limb_index: int, k: int) -> tuple[str | int, ...]:
    """The key that most likely tilted joint k's axis: the twist alpha that places its frame
    (joint k-1's in standard DH, joint k's own in modified DH), else the limb's base."""
    limb = mech.limbs[limb_index]
    candidates = range(k - 1, -1, -1) if limb.convention == "standard" else range(k, -1, -1)
    for m in candidates:
        alpha = mech.angle_scale * limb.joints[m].alpha
        if abs(np.sin(alpha)) > 1e-12:
            return ("limbs", limb_index, "joints", m, "alpha")
    base = limb.base
    key = "matrix" if base.matrix is not None else "rpy" if base.rpy is not None else None
    return ("limbs", limb_index, "base", key) if key else ("limbs", limb_index, "base")


def planarity_problems(mech: Mechanism, kin: Kinematics, *, planar_tol: float = 1e-9) -> list[Problem]:
    """In a planar file, every revolute axis along the world z axis, and every prismatic axis
    and contact normal in the xy plane; one problem per tilted limb and per contact."""
    if not mech.planar:
        return []
    problems: list[Problem] = []
    st, axes = kin.structure, kin.frames.axes[0]
    reported: set[int] = set()
    for j, name in enumerate(st.joint_names):
        i, k = int(st.joint_limb[j]), int(st.joint_index[j])
        if i in reported:
            continue  # the first tilted axis of a limb; later ones follow from it
        revolute = not st.prismatic[j]
        axis = axes[j]
        ok = abs(abs(axis[2]) - 1.0) <= planar_tol if revolute else abs(axis[2]) <= planar_tol
        if not ok:
            reported.add(i)
            kind = "revolute" if revolute else "prismatic"
            want = "be along z" if revolute else "lie in the xy plane"
            problems.append(
                Problem(
                    _tilt_cause(mech, i, k),
                    f"joint {name!r}: a {kind} axis in a planar file must {want}, "
                    f"but it is {np.round(axis, 6).tolist()} (check alpha and the base rotation)",
                )
            )
    for c_idx, (c, spec) in enumerate(zip(mech.contacts, st.contacts, strict=True)):
        if spec.z is None:
            continue
        z = kin.frames.z[0, c_idx]
        joint_model = c.type in ("revolute", "prismatic")
        path = ("contacts", c_idx, "axis" if joint_model else "normal")
        if c.type == "revolute":
            if abs(abs(z[2]) - 1.0) > planar_tol:
                problems.append(Problem(path, f"contact {c.name!r}: a revolute axis in a planar file must be along z"))
        elif abs(z[2]) > planar_tol:
            problems.append(Problem(path, f"contact {c.name!r}: the direction must lie in the xy plane"))
    return problems


def forward_kinematics(mech: Mechanism, *, planar_tol: float = 1e-9) -> tuple[Kinematics, list[Problem]]:
    """The file's configuration in the world, with the planarity problems found
    (:func:`planarity_problems`)."""
    structure = Structure.of(mech)
    kin = Kinematics(structure, structure.frames(structure.q0[None]), structure.p0)
    return kin, planarity_problems(mech, kin, planar_tol=planar_tol)
