"""Contact and joint selectors (Tables 1 and 2 of the paper), as rows in the world frame.

Rows follow the corrected table of ``math.md``: ``planar`` selects the moments about ``x`` and
``y`` (not ``I_6``), and ``line_friction`` transmits all three force components.

References
----------
A. Bicchi, D. Prattichizzo, "Manipulability of Cooperating Robots with Passive Joints",
ICRA 1998, Tables 1 and 2.
"""

from __future__ import annotations

import numpy as np

E3 = np.eye(3)


def normal_pair(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors ``x, y`` with ``(x, y, z)`` right-handed and orthonormal."""
    helper = E3[int(np.argmin(np.abs(z)))]
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return x, np.cross(z, x)


def selector_rows(
    kind: str, planar: bool, z: np.ndarray | None, x: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray, list[str], list[str]]:
    """Force and moment selector rows of one contact, in the world frame.

    Parameters
    ----------
    kind : contact type (``point`` ... ``spherical``).
    planar : planar system (``s = 2``; moments are about the world z axis only).
    z : unit normal (contact types) or axis (``revolute``, ``prismatic``), shape (3,), or None.
    x : unit tangent of a line contact, orthogonal to ``z``, shape (3,), or None.

    Returns
    -------
    FS : shape (k, s), rows select components of the relative linear velocity / contact force.
    MS : shape (m, 1) planar or (m, 3) spatial, rows select angular velocity / moment components.
    force_labels, moment_labels : component names, e.g. ``fx``, ``fn``, ``mz``.
    """
    if planar:
        return _rows_2d(kind, z)
    return _rows_3d(kind, z, x)


def _rows_3d(kind, z, x):
    I3 = (E3, ["fx", "fy", "fz"])
    none = (np.zeros((0, 3)), [])
    if kind in ("point", "soft_finger", "planar"):
        assert z is not None
    if kind == "point":
        F, M = (z[None, :], ["fn"]), none
    elif kind == "hard_finger" or kind == "spherical":
        F, M = I3, none
    elif kind == "soft_finger":
        F, M = I3, (z[None, :], ["mn"])
    elif kind in ("line", "line_friction"):
        assert z is not None and x is not None
        y = np.cross(z, x)
        if kind == "line":
            F, M = (z[None, :], ["fn"]), (y[None, :], ["my"])
        else:
            F, M = I3, (np.vstack([y, z]), ["my", "mn"])
    elif kind == "planar":
        xa, ya = normal_pair(z)
        F, M = (z[None, :], ["fn"]), (np.vstack([xa, ya]), ["mx", "my"])
    elif kind == "complete":
        F, M = I3, (E3, ["mx", "my", "mz"])
    elif kind == "revolute":
        assert z is not None
        xa, ya = normal_pair(z)
        F, M = I3, (np.vstack([xa, ya]), ["mx", "my"])
    elif kind == "prismatic":
        assert z is not None
        xa, ya = normal_pair(z)
        F, M = (np.vstack([xa, ya]), ["fx", "fy"]), (E3, ["mx", "my", "mz"])
    else:  # pragma: no cover - the model admits only the types above
        raise ValueError(f"unknown contact type {kind!r}")
    return F[0], M[0], F[1], M[1]


def _rows_2d(kind, z):
    I2 = (np.eye(2), ["fx", "fy"])
    m1 = (np.ones((1, 1)), ["mz"])
    none = (np.zeros((0, 1)), [])
    zn = None if z is None else z[:2] / np.linalg.norm(z[:2]) if kind != "revolute" else None
    if kind == "point":
        F, M = (zn[None, :], ["fn"]), none
    elif kind in ("hard_finger", "soft_finger", "spherical", "revolute"):
        F, M = I2, none
    elif kind in ("line", "planar"):
        F, M = (zn[None, :], ["fn"]), m1
    elif kind in ("line_friction", "complete"):
        F, M = I2, m1
    elif kind == "prismatic":
        normal = np.array([-zn[1], zn[0]])  # in-plane normal to the sliding axis
        F, M = (normal[None, :], ["fn"]), m1
    else:  # pragma: no cover
        raise ValueError(f"unknown contact type {kind!r}")
    return F[0], M[0], F[1], M[1]
