"""Assembly of the constraint: ``J~``, ``G~``, ``H`` and from them ``J_a``, ``J_p``, ``G``.

References
----------
A. Bicchi, D. Prattichizzo, ICRA 1998, section 2 and appendix A (with the corrected skew matrix
``S(a) b = a x b`` and ``G^T = H G~^T``, see ``math.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kinematics import Kinematics
from .selectors import selector_rows


def skew(c: np.ndarray) -> np.ndarray:
    """``S(c)`` with ``S(c) b = c x b``, shape (3, 3)."""
    return np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])


def skew2(c: np.ndarray) -> np.ndarray:
    """Planar ``S(c) = [-c_y, c_x]``: the moment about z of a force ``f`` at ``c`` is ``S(c) f``."""
    return np.array([[-c[1], c[0]]])


@dataclass(frozen=True)
class Assembly:
    """The assembled matrices with their labels.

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
    length_scale: float  # characteristic length: farthest joint or contact from p (1 if none)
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


def characteristic_length(kin: Kinematics, planar: bool) -> float:
    """The largest distance from the reference point to a joint origin or contact point.

    Rank decisions are made with lengths measured in this unit, so that they do not depend on
    the unit of the file; 1 when every point coincides with the reference point.
    """
    p = kin.object_point
    points = [jf.origin for jf in kin.joints] + [c.point for c in kin.contacts]
    k = 2 if planar else 3
    dist = max((float(np.linalg.norm((x - p)[:k])) for x in points), default=0.0)
    return dist if dist > 0 and np.isfinite(dist) else 1.0


def assemble(kin: Kinematics, planar: bool) -> Assembly:
    """Build ``J~``, ``G~`` and ``H`` from the world frames of joints and contacts.

    A joint moves a contact when it belongs to the contact's limb and precedes the touched link.
    Revolute joint j at ``o_j`` about ``z_j`` gives the point ``c`` the velocity ``z_j x (c - o_j)``
    and the angular velocity ``z_j``; prismatic joint j gives ``z_j`` and no rotation.
    """
    s, ca = (2, 1) if planar else (3, 3)
    n = len(kin.contacts)
    q = len(kin.joints)
    p = kin.object_point
    J_lin = np.zeros((n * s, q))
    J_ang = np.zeros((n * ca, q))
    G_lin = np.zeros((s + ca, n * s))
    G_ang = np.zeros((s + ca, n * ca))
    for i, c in enumerate(kin.contacts):
        for j, jf in enumerate(kin.joints):
            if jf.limb != c.limb or jf.index >= c.link:
                continue
            if jf.revolute:
                v = np.cross(jf.axis, c.point - jf.origin)
                w = jf.axis
            else:
                v = jf.axis
                w = np.zeros(3)
            J_lin[i * s : (i + 1) * s, j] = v[:s]
            J_ang[i * ca : (i + 1) * ca, j] = w[2:] if planar else w
        r = c.point - p
        G_lin[:s, i * s : (i + 1) * s] = np.eye(s)
        G_lin[s:, i * s : (i + 1) * s] = skew2(r) if planar else skew(r)
        G_ang[s:, i * ca : (i + 1) * ca] = np.eye(ca)
    J_tilde = np.vstack([J_lin, J_ang])
    G_tilde = np.hstack([G_lin, G_ang])

    force_blocks, moment_blocks = [], []
    force_labels, moment_labels = [], []
    for c in kin.contacts:
        FS, MS, fl, ml = selector_rows(c.type, planar, c.z, c.x)
        force_blocks.append(FS)
        moment_blocks.append(MS)
        force_labels += [f"{c.name}.{lb}" for lb in fl]
        moment_labels += [f"{c.name}.{lb}" for lb in ml]
    H = np.zeros((len(force_labels) + len(moment_labels), n * (s + ca)))
    row = 0
    for i, FS in enumerate(force_blocks):
        H[row : row + FS.shape[0], i * s : (i + 1) * s] = FS
        row += FS.shape[0]
    for i, MS in enumerate(moment_blocks):
        H[row : row + MS.shape[0], n * s + i * ca : n * s + (i + 1) * ca] = MS
        row += MS.shape[0]

    J = H @ J_tilde
    G = (H @ G_tilde.T).T
    lin = ["x", "y"] if planar else ["x", "y", "z"]
    ang = ["z"] if planar else ["x", "y", "z"]
    twist = [f"v{a}" for a in lin] + [f"w{a}" for a in ang]
    wrench = [f"f{a}" for a in lin] + [f"m{a}" for a in ang]
    velocity = [f"{c.name}.v{a}" for c in kin.contacts for a in lin] + [
        f"{c.name}.w{a}" for c in kin.contacts for a in ang
    ]
    contact_force = [f"{c.name}.f{a}" for c in kin.contacts for a in lin] + [
        f"{c.name}.m{a}" for c in kin.contacts for a in ang
    ]
    return Assembly(
        planar=planar,
        J_tilde=J_tilde,
        G_tilde=G_tilde,
        H=H,
        J=J,
        G=G,
        actuated=np.array([jf.actuated for jf in kin.joints], dtype=bool),
        prismatic=np.array([not jf.revolute for jf in kin.joints], dtype=bool),
        n_force_rows=len(force_labels),
        length_scale=characteristic_length(kin, planar),
        joint_names=[jf.name for jf in kin.joints],
        twist_labels=twist,
        wrench_labels=wrench,
        velocity_labels=velocity,
        contact_force_labels=contact_force,
        row_labels=force_labels + moment_labels,
    )
