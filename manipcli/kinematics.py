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
    from .model import Base, Joint, Mechanism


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


def axis_rotation(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotations by ``angle`` (any shape) about the unit axes ``axis`` (same shape + (3,)),
    shape ``angle.shape + (3, 3)`` (Rodrigues' formula)."""
    c, s = np.cos(angle)[..., None, None], np.sin(angle)[..., None, None]
    K = np.zeros(angle.shape + (3, 3))
    x, y, z = axis[..., 0], axis[..., 1], axis[..., 2]
    K[..., 0, 1], K[..., 0, 2], K[..., 1, 0] = -z, y, z
    K[..., 1, 2], K[..., 2, 0], K[..., 2, 1] = -x, -y, x
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def origin_transform(xyz: object, rpy: object, angle_scale: float = 1.0) -> np.ndarray:
    """The pose ``Tr(xyz) R(rpy)`` of a URDF-style joint frame in the previous link's frame, (4, 4)."""
    T = np.eye(4)
    T[:3, :3] = rpy_matrix(*(angle_scale * np.asarray(rpy, dtype=float)))
    T[:3, 3] = np.asarray(xyz, dtype=float)
    return T


class LimbChain(NamedTuple):
    """One limb's fixed data: its base pose and the constants of its joints.

    A DH limb (``standard``, ``modified``) keeps its joints' DH constants; a ``urdf`` limb each
    joint's ``origin`` (the pose of its frame in the previous link's) and unit ``axis`` in that
    frame. Fixed joints (``urdf`` only) have no motion, and index -1 in ``joints``.
    """

    base: np.ndarray  # T_world_base, shape (4, 4)
    convention: str  # standard | modified | urdf
    joints: np.ndarray  # index of each joint's motion (Structure.motions), -1 if fixed, shape (n,)
    const: np.ndarray  # DH constants per joint: theta, d, a, alpha (radians), shape (n, 4)
    revolute: np.ndarray  # shape (n,)
    origin: np.ndarray  # urdf: T_previous_joint per joint, shape (n, 4, 4)
    axis: np.ndarray  # urdf: unit axis in the joint frame, shape (n, 3)

    @property
    def modified(self) -> bool:
        return self.convention == "modified"


def _limb_groups(limbs: list[LimbChain]) -> list[list[int]]:
    """The limbs' indices, grouped by number of joints and convention (in order of first
    appearance); urdf limbs also by where their fixed joints are."""
    groups: dict[tuple[int, str, tuple[bool, ...]], list[int]] = {}
    for i, limb in enumerate(limbs):
        fixed = tuple(bool(k < 0) for k in limb.joints) if limb.convention == "urdf" else ()
        groups.setdefault((len(limb.joints), limb.convention, fixed), []).append(i)
    return list(groups.values())


class Motions(NamedTuple):
    """The moving joints of a mechanism (every joint but the fixed ones), in file order.

    A mimic joint moves with a leading joint; every other moving joint is a joint variable of
    its own. Joint variable ``variable[e]`` drives motion ``e`` by
    ``value = multiplier[e] * q[variable[e]] + offset[e]``.
    """

    names: list[str]
    limb: np.ndarray  # shape (m,)
    position: np.ndarray  # 0-based position in its limb (fixed joints counted), shape (m,)
    prismatic: np.ndarray  # shape (m,)
    variable: np.ndarray  # shape (m,)
    multiplier: np.ndarray  # shape (m,)
    offset: np.ndarray  # radians or lengths, shape (m,)

    @property
    def followers(self) -> bool:
        """Whether some motion follows another joint's variable (a mimic joint)."""
        return len(set(self.variable.tolist())) < len(self.variable)  # not np.unique: it imports numpy.ma

    def matrix(self, q: int) -> np.ndarray:
        """``M`` (m, q): the motions' rates are ``M q'``."""
        M = np.zeros((len(self.variable), q))
        M[np.arange(len(self.variable)), self.variable] = self.multiplier
        return M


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
    the origins and unit axes of the moving joints (:class:`Motions`) have shape (b, m, 3), ``m``
    being ``q`` unless joints follow others (mimic); contact points, ``z`` and ``x`` directions
    (b, n_contacts, 3), with 0 where a contact has no such direction.
    """

    links: list[np.ndarray]
    origins: np.ndarray
    axes: np.ndarray
    points: np.ndarray
    z: np.ndarray
    x: np.ndarray


def _urdf_chain(out: np.ndarray, origin: np.ndarray, axis: np.ndarray, revolute: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Fill the link frames ``out`` (b, L, n + 1, 4, 4) of URDF-style limbs from their base
    frames ``out[:, :, 0]``: link k = link k-1 . origin_k . motion_k(v_k), a rotation by
    ``v_k`` about ``axis_k`` (revolute) or a translation along it (prismatic; fixed joints have
    ``v_k`` = 0). Returns the joint frames ``link k-1 . origin_k`` (b, L, n, 4, 4)."""
    b, L, n = v.shape
    motion = np.broadcast_to(np.eye(4), (b, L, n, 4, 4)).copy()
    ax = np.broadcast_to(axis, (b, L, n, 3))
    motion[..., :3, :3] = np.where(revolute[..., None, None], axis_rotation(ax, np.where(revolute, v, 0.0)), np.eye(3))
    motion[..., :3, 3] = np.where(revolute[..., None], 0.0, v[..., None] * ax)
    F = np.empty((b, L, n, 4, 4))
    for k in range(n):
        F[:, :, k] = out[:, :, k] @ origin[:, k]
        out[:, :, k + 1] = F[:, :, k] @ motion[:, :, k]
    return F


class Structure(NamedTuple):
    """What a configuration does not change: limbs, joints, contacts attached to their links."""

    planar: bool
    limbs: list[LimbChain]
    contacts: list[ContactSpec]
    q0: np.ndarray  # joint variables of the file (theta in radians, or d), shape (q,)
    p0: np.ndarray  # reference point of the file, shape (3,)
    joint_names: list[str]
    actuated: np.ndarray  # boolean mask over the joints, shape (q,)
    prismatic: np.ndarray  # boolean mask over the joints, shape (q,)
    moves: np.ndarray  # (n_contacts, m): motion e moves contact i
    angle_scale: float  # radians per unit of the file's angles
    motions: Motions  # the moving joints; the joint variables are the ones that follow no other

    @property
    def revolute(self) -> np.ndarray:
        return ~self.prismatic

    def link_frames(self, Q: np.ndarray) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
        """Link frames per limb (b, n + 1, 4, 4), and the origins and axes (b, m, 3) of the
        moving joints (:attr:`motions`), at joint variables ``Q`` (b, q).

        Limbs with the same number of joints and convention (the legs of a platform, the
        fingers of a hand) are evaluated together, as one stack.
        """
        b = Q.shape[0]
        mo = self.motions
        V = Q[:, mo.variable] * mo.multiplier + mo.offset if mo.followers else Q
        m = V.shape[1]
        origins = np.zeros((b, m, 3))
        axes = np.zeros((b, m, 3))
        links: list[np.ndarray] = [np.empty(0)] * len(self.limbs)
        for members in _limb_groups(self.limbs):
            group = [self.limbs[i] for i in members]
            n = len(group[0].joints)
            out = np.empty((b, len(group), n + 1, 4, 4))
            out[:, :, 0] = np.stack([limb.base for limb in group])
            if n:
                joints = np.stack([limb.joints for limb in group])  # (L, n)
                revolute = np.stack([limb.revolute for limb in group])
                moving = joints >= 0
                v = np.where(moving, V[:, np.maximum(joints, 0)], 0.0)  # (b, L, n)
                if group[0].convention == "urdf":
                    F = _urdf_chain(out, np.stack([limb.origin for limb in group]), np.stack([limb.axis for limb in group]), revolute, v)
                    z = F[..., :3, :3] @ np.stack([limb.axis for limb in group])[..., None]
                    F_axes = z[..., 0]
                else:
                    const = np.stack([limb.const for limb in group])  # (L, n, 4)
                    theta = np.where(revolute, v, const[:, :, 0])
                    d = np.where(revolute, const[:, :, 1], v)
                    A = (dh_modified if group[0].modified else dh_standard)(theta, d, const[:, :, 2], const[:, :, 3])
                    for k in range(n):
                        out[:, :, k + 1] = out[:, :, k] @ A[:, :, k]
                    # the frame whose z is joint k's axis: the one before it (standard), its own (modified)
                    F = out[:, :, 1:] if group[0].modified else out[:, :, :-1]
                    F_axes = F[..., :3, 2]
                flat = joints[moving]
                origins[:, flat] = F[..., :3, 3][:, moving]
                axes[:, flat] = F_axes[:, moving]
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
        limbs = []
        # the moving joints (motions), then the joint variables: the motions that follow no other
        moving = [(i, k, j) for i, k, j in mech.joints if j.type != "fixed"]
        leaders = [(i, k, j) for i, k, j in moving if j.mimic is None]
        variable_at = {(i, k): v for v, (i, k, _) in enumerate(leaders)}
        variable_of: dict[str, int] = {}  # a mimic joint's leader, by name (the first of that name)
        for (i, k), v in variable_at.items():
            variable_of.setdefault(mech.limbs[i].joints[k].name, v)
        motion_at = {(i, k): e for e, (i, k, _) in enumerate(moving)}
        for i, limb in enumerate(mech.limbs):
            n = len(limb.joints)
            const = np.array([[s * j.theta, j.d, j.a, s * j.alpha] for j in limb.joints], dtype=float).reshape(n, 4)
            revolute = np.array([j.type == "revolute" for j in limb.joints], dtype=bool)
            index = np.array([motion_at.get((i, k), -1) for k in range(n)], dtype=int)
            if limb.convention == "urdf":
                origin = np.array(
                    [origin_transform(j.origin.xyz, j.origin.rpy, s) if j.origin else np.eye(4) for j in limb.joints]
                ).reshape(n, 4, 4)
                axis = np.array([_unit(j.axis) if j.axis is not None else (1.0, 0.0, 0.0) for j in limb.joints], dtype=float).reshape(n, 3)
            else:
                origin, axis = np.broadcast_to(np.eye(4), (n, 4, 4)), np.broadcast_to([0.0, 0.0, 1.0], (n, 3))
            limbs.append(LimbChain(base_transform(limb.base, s), limb.convention, index, const, revolute, origin, axis))

        def value(j: Joint, angle: float, length: float) -> float:
            return s * angle if j.type == "revolute" else length

        motions = Motions(
            [j.name for _, _, j in moving],
            np.array([i for i, _, _ in moving], dtype=int),
            np.array([k for _, k, _ in moving], dtype=int),
            np.array([j.type == "prismatic" for _, _, j in moving], dtype=bool),
            np.array([variable_of[j.mimic.joint] if j.mimic else variable_at[i, k] for i, k, j in moving], dtype=int),
            np.array([j.mimic.multiplier if j.mimic else 1.0 for _, _, j in moving], dtype=float),
            np.array([value(j, j.mimic.offset, j.mimic.offset) if j.mimic else 0.0 for _, _, j in moving], dtype=float),
        )
        q0 = np.array([value(j, j.theta, j.d) for _, _, j in leaders], dtype=float)
        shell = cls(
            mech.planar, limbs, [], q0, as3(mech.object.position), [j.name for _, _, j in leaders],
            np.array([bool(j.actuated) for _, _, j in leaders], dtype=bool),
            np.array([j.type == "prismatic" for _, _, j in leaders], dtype=bool),
            np.zeros((0, len(moving)), dtype=bool), s, motions,
        )
        links, _, _ = shell.link_frames(shell.q0[None])
        limb_index = {lb.name: i for i, lb in enumerate(mech.limbs)}
        contacts = []
        for c in mech.contacts:
            i = limb_index[c.limb]
            link = mech.limbs[i].link_index(c.link)
            assert link is not None  # the checks have found every link's name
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
            [(motions.limb == c.limb) & (motions.position < c.link) for c in contacts], dtype=bool
        ).reshape(len(contacts), len(moving))
        return shell._replace(contacts=contacts, moves=moves)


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
        """Every moving joint; a mimic joint is not actuated (it follows its leader)."""
        st, f, mo = self.structure, self.frames, self.structure.motions
        return [
            JointFrame(
                name, int(mo.limb[e]), int(mo.position[e]), not bool(mo.prismatic[e]),
                bool(st.actuated[mo.variable[e]]) and st.joint_names[mo.variable[e]] == name, f.origins[0, e], f.axes[0, e],
            )
            for e, name in enumerate(mo.names)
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
    (joint k-1's in standard DH, joint k's own in modified DH), its own axis or a tilted origin
    (urdf), else the limb's base."""
    limb = mech.limbs[limb_index]
    if limb.convention == "urdf":
        own = limb.joints[k]
        if own.axis is not None and np.linalg.norm(_unit(own.axis)[:2]) > 1e-12:
            return ("limbs", limb_index, "joints", k, "axis")
        for m in range(k, -1, -1):
            origin = limb.joints[m].origin
            if origin is not None and np.abs(np.sin(mech.angle_scale * np.asarray(origin.rpy[:2]))).max() > 1e-12:
                return ("limbs", limb_index, "joints", m, "origin", "rpy")
    else:
        for m in range(k - 1, -1, -1) if limb.convention == "standard" else range(k, -1, -1):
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
    mo, axes = kin.structure.motions, kin.frames.axes[0]
    reported: set[int] = set()
    for j, name in enumerate(mo.names):
        i, k = int(mo.limb[j]), int(mo.position[j])
        if i in reported:
            continue  # the first tilted axis of a limb; later ones follow from it
        revolute = not mo.prismatic[j]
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
                    f"but it is {np.round(axis, 6).tolist()} (check "
                    + ("its axis, the origins' rpy" if mech.limbs[i].convention == "urdf" else "alpha")
                    + " and the base rotation)",
                )
            )
    for c_idx, (c, spec) in enumerate(zip(mech.contacts, kin.structure.contacts, strict=True)):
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
