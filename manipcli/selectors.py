"""Contact and joint selectors (Tables 1 and 2 of the paper), as stacked rows in the world frame.

Rows follow the corrected tables of ``docs/conventions.md``: ``planar`` selects the moments
about ``x`` and ``y`` (not ``I_6``), and ``line_friction`` transmits all three force components.

References
----------
A. Bicchi, D. Prattichizzo, "Manipulability of Cooperating Robots with Passive Joints",
ICRA 1998, Tables 1 and 2.
"""

from __future__ import annotations

import numpy as np

# Component names of the force and moment rows of each type: (3D force, 3D moment, 2D force, 2D moment).
_LABELS: dict[str, tuple[list[str], list[str], list[str], list[str]]] = {
    "point": (["fn"], [], ["fn"], []),
    "hard_finger": (["fx", "fy", "fz"], [], ["fx", "fy"], []),
    "soft_finger": (["fx", "fy", "fz"], ["mn"], ["fx", "fy"], []),
    "line": (["fn"], ["my"], ["fn"], ["mz"]),
    "line_friction": (["fx", "fy", "fz"], ["my", "mn"], ["fx", "fy"], ["mz"]),
    "planar": (["fn"], ["mx", "my"], ["fn"], ["mz"]),
    "complete": (["fx", "fy", "fz"], ["mx", "my", "mz"], ["fx", "fy"], ["mz"]),
    "revolute": (["fx", "fy", "fz"], ["mx", "my"], ["fx", "fy"], []),
    "prismatic": (["fx", "fy"], ["mx", "my", "mz"], ["fn"], ["mz"]),
    "spherical": (["fx", "fy", "fz"], [], ["fx", "fy"], []),
}


def selector_labels(kind: str, planar: bool) -> tuple[list[str], list[str]]:
    """Names of the force and moment components that a contact of type ``kind`` selects."""
    f3, m3, f2, m2 = _LABELS[kind]
    return (list(f2), list(m2)) if planar else (list(f3), list(m3))


def normal_pairs(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors ``x, y`` with ``(x, y, z)`` right-handed and orthonormal, for a stack of unit
    ``z`` (b, 3)."""
    helper = np.eye(3)[np.argmin(np.abs(z), axis=-1)]
    x = np.cross(helper, z)
    x /= np.linalg.norm(x, axis=-1, keepdims=True)
    return x, np.cross(z, x)


def selector_rows(kind: str, planar: bool, z: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Force and moment selector rows of one contact, for a stack of ``b`` configurations.

    Parameters
    ----------
    kind : contact type (``point`` ... ``spherical``).
    planar : planar system (``s = 2``; moments are about the world z axis only).
    z : unit normal (contact types) or axis (``revolute``, ``prismatic``), shape (b, 3); unused
        (any value) for the types that need none.
    x : unit tangent of a line contact, orthogonal to ``z``, shape (b, 3); unused otherwise.

    Returns
    -------
    FS : shape (b, k, s), rows select components of the relative linear velocity / contact force.
    MS : shape (b, m, 1) planar or (b, m, 3) spatial, rows select angular velocity / moment
        components; the rows are named by :func:`selector_labels`.
    """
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
        if kind == "prismatic":
            normal = np.stack([-zn[:, 1], zn[:, 0]], axis=1)  # in-plane normal to the sliding axis
            return normal[:, None], one
        raise ValueError(f"unknown contact type {kind!r}")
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
    if kind in ("planar", "revolute", "prismatic"):
        xa, ya = normal_pairs(z)
        pair = np.stack([xa, ya], axis=1)
        if kind == "planar":
            return z[:, None], pair
        if kind == "revolute":
            return I3, pair
        return pair, I3
    raise ValueError(f"unknown contact type {kind!r}")
