"""Forward kinematics: Denavit-Hartenberg chains to joint origins and axes, and contact frames."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .errors import Problem
from .views import as3

if TYPE_CHECKING:  # pragma: no cover
    from .model import Mechanism


def rot_x(angle: float) -> np.ndarray:
    """Homogeneous rotation about x, shape (4, 4)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rot_z(angle: float) -> np.ndarray:
    """Homogeneous rotation about z, shape (4, 4)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def trans(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> np.ndarray:
    """Homogeneous translation, shape (4, 4)."""
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rotation ``Rz(yaw) Ry(pitch) Rx(roll)`` about the fixed axes (URDF), shape (3, 3)."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1.0]])
    Ry = np.array([[cp, 0, sp], [0, 1.0, 0], [-sp, 0, cp]])
    Rx = np.array([[1.0, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return Rz @ Ry @ Rx


def dh_standard(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Standard (distal) DH link transform ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``, shape (4, 4)."""
    return rot_z(theta) @ trans(z=d) @ trans(x=a) @ rot_x(alpha)


def dh_modified(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Modified (Craig) DH link transform ``Rx(alpha) Tx(a) Rz(theta) Tz(d)``, shape (4, 4)."""
    return rot_x(alpha) @ trans(x=a) @ rot_z(theta) @ trans(z=d)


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


@dataclass(frozen=True)
class ContactFrame:
    """A contact in the world: point ``c``, unit normal/axis ``z`` and tangent ``x`` (may be None)."""

    name: str
    type: str
    limb: int
    link: int
    point: np.ndarray  # shape (3,)
    z: np.ndarray | None
    x: np.ndarray | None


@dataclass(frozen=True)
class Kinematics:
    """Everything the assembly needs from the configuration."""

    joints: list[JointFrame]
    contacts: list[ContactFrame]
    link_frames: list[list[np.ndarray]]  # per limb, T_world_link for links 0..n, shape (4, 4)
    object_point: np.ndarray  # shape (3,)


def base_transform(mech: Mechanism, limb_index: int) -> np.ndarray:
    """Pose ``T_world_base`` of a limb, shape (4, 4)."""
    base = mech.limbs[limb_index].base
    if base.matrix is not None:
        T = np.array(base.matrix, dtype=float)
        U, _, Vt = np.linalg.svd(T[:3, :3])  # the nearest rotation to a block given to few digits
        T[:3, :3] = U @ Vt
        return T
    T = np.eye(4)
    if base.rpy is not None:
        T[:3, :3] = rpy_matrix(*(mech.angle_scale * np.asarray(base.rpy, dtype=float)))
    if base.position is not None:
        T[:3, 3] = as3(base.position)
    return T


def limb_frames(mech: Mechanism, limb_index: int) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Link frames ``T_world_k`` (k = 0..n) and joint frames (the frame whose z is joint i's axis)."""
    limb = mech.limbs[limb_index]
    s = mech.angle_scale
    T = base_transform(mech, limb_index)
    links = [T]
    joint_frames = []
    for joint in limb.joints:
        args = (s * joint.theta, joint.d, joint.a, s * joint.alpha)
        if limb.convention == "standard":
            joint_frames.append(T)
            T = T @ dh_standard(*args)
        else:
            T = T @ dh_modified(*args)
            joint_frames.append(T)
        links.append(T)
    return links, joint_frames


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


def _unit(v) -> np.ndarray:
    a = as3(v)
    return a / np.linalg.norm(a)


def forward_kinematics(mech: Mechanism, *, planar_tol: float = 1e-9) -> tuple[Kinematics, list[Problem]]:
    """Joint origins and axes and contact frames in the world, with the planarity problems found.

    In a planar file every revolute axis must be along the world z axis and every prismatic axis,
    normal and tangent in the xy plane; each violation is returned as a :class:`Problem`.
    """
    problems: list[Problem] = []
    joints: list[JointFrame] = []
    all_links: list[list[np.ndarray]] = []
    for i, limb in enumerate(mech.limbs):
        links, jframes = limb_frames(mech, i)
        all_links.append(links)
        reported = False
        for k, (joint, F) in enumerate(zip(limb.joints, jframes, strict=True)):
            axis = F[:3, 2].copy()
            jf = JointFrame(joint.name, i, k, joint.type == "revolute", joint.actuated, F[:3, 3].copy(), axis)
            joints.append(jf)
            if mech.planar and not reported:
                ok = abs(abs(axis[2]) - 1.0) <= planar_tol if jf.revolute else abs(axis[2]) <= planar_tol
                if not ok:
                    reported = True  # the first tilted axis of a limb; later ones follow from it
                    want = "be along z" if jf.revolute else "lie in the xy plane"
                    problems.append(
                        Problem(
                            _tilt_cause(mech, i, k),
                            f"joint {joint.name!r}: a {joint.type} axis in a planar file must {want}, "
                            f"but it is {np.round(axis, 6).tolist()} (check alpha and the base rotation)",
                        )
                    )

    limb_index = {lb.name: i for i, lb in enumerate(mech.limbs)}
    contacts: list[ContactFrame] = []
    for c_idx, c in enumerate(mech.contacts):
        i = limb_index[c.limb]
        link = len(mech.limbs[i].joints) if c.link is None else c.link
        T = all_links[i][link]
        R = T[:3, :3] if c.frame == "link" else np.eye(3)
        origin = T[:3, 3] if c.frame == "link" else np.zeros(3)
        point = T[:3, 3].copy() if c.position is None else origin + R @ as3(c.position)
        z_src = c.axis if c.type in ("revolute", "prismatic") else c.normal
        z = R @ _unit(z_src) if z_src is not None else None
        x = None
        if c.tangent is not None and c.type in ("line", "line_friction"):
            x = R @ _unit(c.tangent)
            if z is not None:  # orthogonalise the tangent against the normal
                x = x - z * float(z @ x)
                x = x / np.linalg.norm(x)
        if mech.planar and c.type == "revolute" and z is None:
            z = np.array([0.0, 0.0, 1.0])
        if mech.planar and z is not None:
            path = ("contacts", c_idx, "axis" if c.type in ("revolute", "prismatic") else "normal")
            if c.type == "revolute":
                if abs(abs(z[2]) - 1.0) > planar_tol:
                    problems.append(Problem(path, f"contact {c.name!r}: a revolute axis in a planar file must be along z"))
            elif abs(z[2]) > planar_tol:
                problems.append(Problem(path, f"contact {c.name!r}: the direction must lie in the xy plane"))
        contacts.append(ContactFrame(c.name, c.type, i, link, point, z, x))

    kin = Kinematics(joints, contacts, all_links, as3(mech.object.position))
    return kin, problems
