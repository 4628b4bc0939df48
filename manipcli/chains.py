"""Kinematics and assembly for stacks of configurations of one mechanism.

The per-configuration path (:mod:`manipcli.kinematics`, :mod:`manipcli.assembly`) reads the
configuration from the file; this module keeps the file's structure (DH constants, bases,
contacts attached to their links) and evaluates many joint-variable vectors at once, so that a
sweep assembles ``J`` and ``G`` of every grid point with stacked numpy operations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kinematics import base_transform
from .loader import Loaded


@dataclass(frozen=True)
class LimbChain:
    base: np.ndarray  # T_world_base, shape (4, 4)
    modified: bool
    joints: np.ndarray  # global indices of the limb's joints, in order
    const: np.ndarray  # DH constants per joint: theta, d, a, alpha (radians), shape (n, 4)
    revolute: np.ndarray  # shape (n,)


@dataclass(frozen=True)
class ContactSpec:
    name: str
    type: str
    limb: int
    link: int
    point: np.ndarray  # in the link frame, shape (3,)
    z: np.ndarray | None  # normal or axis in the link frame
    x: np.ndarray | None  # tangent in the link frame


@dataclass(frozen=True)
class Chains:
    """The mechanism's structure, ready to evaluate stacks of joint variables ``Q`` (b, q)."""

    planar: bool
    limbs: list[LimbChain]
    contacts: list[ContactSpec]
    q0: np.ndarray  # joint variables of the file (theta or d), radians and file lengths, (q,)
    p0: np.ndarray  # reference point of the file, (3,)
    joint_names: list[str]
    actuated: np.ndarray
    prismatic: np.ndarray
    moves: np.ndarray  # (n_contacts, q): joint j moves contact i
    angle_scale: float

    @classmethod
    def of(cls, loaded: Loaded) -> Chains:
        mech, kin = loaded.mechanism, loaded.kinematics
        s = mech.angle_scale
        limbs, q0, start = [], [], 0
        for i, limb in enumerate(mech.limbs):
            n = len(limb.joints)
            const = np.array([[s * j.theta, j.d, j.a, s * j.alpha] for j in limb.joints]).reshape(n, 4)
            revolute = np.array([j.type == "revolute" for j in limb.joints], dtype=bool)
            q0 += [const[k, 0] if revolute[k] else const[k, 1] for k in range(n)]
            limbs.append(LimbChain(base_transform(mech, i), limb.convention == "modified", np.arange(start, start + n), const, revolute))
            start += n
        contacts = []
        for c in kin.contacts:
            T = kin.link_frames[c.limb][c.link]
            R, o = T[:3, :3], T[:3, 3]
            contacts.append(
                ContactSpec(
                    c.name,
                    c.type,
                    c.limb,
                    c.link,
                    R.T @ (c.point - o),
                    None if c.z is None else R.T @ c.z,
                    None if c.x is None else R.T @ c.x,
                )
            )
        moves = np.array(
            [[jf.limb == c.limb and jf.index < c.link for jf in kin.joints] for c in kin.contacts], dtype=bool
        ).reshape(len(kin.contacts), len(kin.joints))
        return cls(
            mech.planar,
            limbs,
            contacts,
            np.array(q0, dtype=float),
            kin.object_point.copy(),
            [jf.name for jf in kin.joints],
            np.array([jf.actuated for jf in kin.joints], dtype=bool),
            np.array([not jf.revolute for jf in kin.joints], dtype=bool),
            moves,
            s,
        )

    # --- kinematics -----------------------------------------------------------------------

    def frames(self, Q: np.ndarray) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
        """Link frames per limb (b, n + 1, 4, 4), joint origins (b, q, 3) and axes (b, q, 3)."""
        b, q = Q.shape
        origins = np.zeros((b, q, 3))
        axes = np.zeros((b, q, 3))
        links = []
        for limb in self.limbs:
            n = len(limb.joints)
            out = np.empty((b, n + 1, 4, 4))
            out[:, 0] = limb.base
            if n:
                v = Q[:, limb.joints]  # (b, n)
                theta = np.where(limb.revolute, v, limb.const[:, 0])
                d = np.where(limb.revolute, limb.const[:, 1], v)
                A = (_dh_modified if limb.modified else _dh_standard)(theta, d, limb.const[:, 2], limb.const[:, 3])
                for k in range(n):
                    out[:, k + 1] = out[:, k] @ A[:, k]
                F = out[:, 1:] if limb.modified else out[:, :-1]  # the frame whose z is joint k's axis
                origins[:, limb.joints] = F[:, :, :3, 3]
                axes[:, limb.joints] = F[:, :, :3, 2]
            links.append(out)
        return links, origins, axes

    def contact_frames(self, links: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """World contact points, z and x directions (b, n, 3); unused directions are 0."""
        b = links[0].shape[0] if links else 0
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
        return C, Z, X

    # --- assembly -------------------------------------------------------------------------

    def assemble(self, Q: np.ndarray, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``J`` (b, t, q) and ``G`` (b, d, t) at joint variables ``Q`` and reference points ``P``.

        Row order and selector rows follow :func:`manipcli.assembly.assemble`.
        """
        links, origins, Zj = self.frames(Q)
        C, Z, X = self.contact_frames(links)
        return assemble_arrays(self, origins, Zj, C, Z, X, P)


def _dh_standard(theta, d, a, alpha):
    """Stacked ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``: arrays (b, n) and constants (n,) -> (b, n, 4, 4)."""
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    A = np.zeros(theta.shape + (4, 4))
    A[..., 0, 0], A[..., 0, 1], A[..., 0, 2], A[..., 0, 3] = ct, -st * ca, st * sa, a * ct
    A[..., 1, 0], A[..., 1, 1], A[..., 1, 2], A[..., 1, 3] = st, ct * ca, -ct * sa, a * st
    A[..., 2, 1], A[..., 2, 2], A[..., 2, 3] = sa, ca, d
    A[..., 3, 3] = 1.0
    return A


def _dh_modified(theta, d, a, alpha):
    """Stacked ``Rx(alpha) Tx(a) Rz(theta) Tz(d)``: arrays (b, n) and constants (n,) -> (b, n, 4, 4)."""
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    A = np.zeros(theta.shape + (4, 4))
    A[..., 0, 0], A[..., 0, 1], A[..., 0, 3] = ct, -st, a
    A[..., 1, 0], A[..., 1, 1], A[..., 1, 2], A[..., 1, 3] = st * ca, ct * ca, -sa, -sa * d
    A[..., 2, 0], A[..., 2, 1], A[..., 2, 2], A[..., 2, 3] = st * sa, ct * sa, ca, ca * d
    A[..., 3, 3] = 1.0
    return A


def normal_pairs(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Stacked :func:`manipcli.selectors.normal_pair`: unit ``x, y`` normal to each ``z`` (b, 3)."""
    helper = np.eye(3)[np.argmin(np.abs(z), axis=-1)]
    x = np.cross(helper, z)
    x /= np.linalg.norm(x, axis=-1, keepdims=True)
    return x, np.cross(z, x)


def selector_stack(kind: str, planar: bool, z: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Stacked selector rows of one contact: force rows (b, k, s), moment rows (b, m, 1 or 3)."""
    b = z.shape[0]
    if planar:
        zn = z[:, :2] / np.maximum(np.linalg.norm(z[:, :2], axis=1, keepdims=True), 1e-300)
        I2 = np.broadcast_to(np.eye(2), (b, 2, 2))
        one = np.ones((b, 1, 1))
        none = np.zeros((b, 0, 1))
        if kind == "point":
            return zn[:, None], none
        if kind in ("hard_finger", "soft_finger", "spherical", "revolute"):
            return I2, none
        if kind in ("line", "planar"):
            return zn[:, None], one
        if kind in ("line_friction", "complete"):
            return I2, one
        normal = np.stack([-zn[:, 1], zn[:, 0]], axis=1)  # prismatic
        return normal[:, None], one
    I3 = np.broadcast_to(np.eye(3), (b, 3, 3))
    none = np.zeros((b, 0, 3))
    if kind == "point":
        return z[:, None], none
    if kind in ("hard_finger", "spherical"):
        return I3, none
    if kind == "soft_finger":
        return I3, z[:, None]
    if kind == "line":
        return z[:, None], np.cross(z, x)[:, None]
    if kind == "line_friction":
        return I3, np.stack([np.cross(z, x), z], axis=1)
    if kind == "complete":
        return I3, I3
    xa, ya = normal_pairs(z)
    pair = np.stack([xa, ya], axis=1)
    if kind in ("planar", "revolute"):
        return (z[:, None], pair) if kind == "planar" else (I3, pair)
    return pair, I3  # prismatic


def assemble_arrays(chains: Chains, origins, Zj, C, Z, X, P) -> tuple[np.ndarray, np.ndarray]:
    """``J`` and ``G`` from stacked joint frames, contact frames and reference points."""
    planar = chains.planar
    s, ca = (2, 1) if planar else (3, 3)
    b, q = origins.shape[0], origins.shape[1]
    rev = ~chains.prismatic
    force_J, moment_J, force_G, moment_G = [], [], [], []
    for i, c in enumerate(chains.contacts):
        r = C[:, i][:, None, :] - origins  # (b, q, 3)
        v = np.where(rev[None, :, None], np.cross(Zj, r), Zj) * chains.moves[i][None, :, None]
        w = Zj * (rev & chains.moves[i])[None, :, None]
        lin = np.swapaxes(v, 1, 2)[:, :s]  # (b, s, q)
        ang = np.swapaxes(w, 1, 2)[:, 2:] if planar else np.swapaxes(w, 1, 2)
        FS, MS = selector_stack(c.type, planar, Z[:, i], X[:, i])
        rho = C[:, i] - P  # (b, 3)
        if planar:
            Gt_lin = np.concatenate([np.broadcast_to(np.eye(2), (b, 2, 2)), np.stack([-rho[:, 1], rho[:, 0]], 1)[:, :, None]], axis=2)
            Gt_ang = np.broadcast_to(np.array([[0.0, 0.0, 1.0]]), (b, 1, 3))
        else:
            S = np.zeros((b, 3, 3))
            S[:, 0, 1], S[:, 0, 2], S[:, 1, 0] = -rho[:, 2], rho[:, 1], rho[:, 2]
            S[:, 1, 2], S[:, 2, 0], S[:, 2, 1] = -rho[:, 0], -rho[:, 1], rho[:, 0]
            Gt_lin = np.concatenate([np.broadcast_to(np.eye(3), (b, 3, 3)), -S], axis=2)  # v + w x rho
            Gt_ang = np.broadcast_to(np.concatenate([np.zeros((3, 3)), np.eye(3)], axis=1), (b, 3, 6))
        force_J.append(FS @ lin)
        force_G.append(FS @ Gt_lin)
        moment_J.append(MS @ ang)
        moment_G.append(MS @ Gt_ang)
    J = np.concatenate(force_J + moment_J, axis=1) if chains.contacts else np.zeros((b, 0, q))
    GT = np.concatenate(force_G + moment_G, axis=1) if chains.contacts else np.zeros((b, 0, s + ca))
    return J, np.swapaxes(GT, 1, 2)
