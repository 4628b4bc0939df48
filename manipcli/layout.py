"""The layout of a mechanism's matrices: which rows and columns of ``J`` and ``G`` are what
(:class:`Layout`), plain matrices given without a file checked into one
(:func:`matrices_layout`), and the maps that move twists and wrenches to another point
(:func:`moved_reference`). numpy only: the analysis and the polytopes both read it."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from .assembly import Assembly


class Layout(NamedTuple):
    """What the analysis needs to know about the rows and columns of ``J`` and ``G``."""

    planar: bool
    actuated: np.ndarray  # boolean mask over the joints
    prismatic: np.ndarray  # boolean mask over the joints
    n_force_rows: int
    length_scale: float

    @classmethod
    def of(cls, asm: Assembly) -> Layout:
        return cls(asm.planar, asm.actuated, asm.prismatic, asm.n_force_rows, asm.length_scale)

    def dimensionless(self, d: int, t: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The analysis's dimensionless variables, lengths in units of ``length_scale``: the
        factors ``Du`` (d,), ``Dq`` (joints,) and ``R`` (t,) of ``u = Du u_nd``, ``q = Dq q_nd``
        and ``t = R t_nd`` (wrenches and torques dually, so that power is unchanged)."""
        ell = self.length_scale
        s = 2 if self.planar else 3
        Du = np.where(np.arange(d) < s, ell, 1.0)
        Dq = np.where(self.prismatic, ell, 1.0)
        R = np.where(np.arange(t) < self.n_force_rows, 1.0 / ell, 1.0)
        return Du, Dq, R


def matrices_layout(
    J_a: Any,
    J_p: Any,
    G: Any,
    *,
    length_scale: Any = 1.0,
    force_rows: int | None = None,
    prismatic: Any = None,
    offset: Any = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, Layout, np.ndarray]:
    """Plain matrices given without a file, checked (``ValueError`` in words otherwise): ``J_a``
    (t, q_a), ``J_p`` (t, q_p) and ``G`` (3 or 6, t) as float arrays, their :class:`Layout`
    (``prismatic`` a flag per column of ``[J_a J_p]``, ``force_rows`` the rows of ``J`` that are
    linear velocities, all of them by default, ``length_scale`` the length of the dimensionless
    rank decisions) and the ``offset`` (3,) from the point of ``G`` to the reference point."""
    Ja, Jp, Gm = (_plain_matrix(M, name) for M, name in ((J_a, "J_a"), (J_p, "J_p"), (G, "G")))
    t, q_a = Ja.shape
    q_p, d = Jp.shape[1], Gm.shape[0]
    if Jp.shape[0] != t or Gm.shape[1] != t:
        raise ValueError(
            f"J_a {Ja.shape}, J_p {Jp.shape} and G {Gm.shape} do not fit: J_a and J_p need t rows "
            "and G t columns (one per constraint component)"
        )
    if d not in (3, 6):
        raise ValueError(f"G has {d} rows: 3 for a planar mechanism (vx, vy, wz), 6 for a spatial one")
    if isinstance(length_scale, bool) or not isinstance(length_scale, (int, float, np.integer, np.floating)):
        raise TypeError(f"length_scale must be a number, not {type(length_scale).__name__}")
    ell = float(length_scale)
    if not math.isfinite(ell):
        raise ValueError(f"length_scale must be finite, not {ell}")
    if ell <= 0:
        raise ValueError(f"length_scale must be positive, not {ell:g}")
    if force_rows is None:
        if ell != 1.0:
            raise ValueError("with a length_scale other than 1, give force_rows (the rows of J that are linear velocities)")
        force_rows = t
    if isinstance(force_rows, bool) or not isinstance(force_rows, (int, np.integer)) or not 0 <= force_rows <= t:
        raise ValueError(f"force_rows must be a whole number from 0 to {t}, not {force_rows!r}")
    mask = np.zeros(q_a + q_p, dtype=bool) if prismatic is None else np.asarray(prismatic, dtype=bool).reshape(-1)
    if mask.shape != (q_a + q_p,):
        raise ValueError(f"prismatic needs one entry per column of [J_a J_p] ({q_a + q_p}), got {mask.size}")
    r = np.zeros(3)
    if offset is not None:
        o = np.asarray(offset, dtype=float).reshape(-1)
        if o.shape not in ((2,), (3,)) or not np.isfinite(o).all():
            raise ValueError(f"offset must be 2 or 3 finite numbers, not {np.asarray(offset).tolist()!r}")
        r[: o.size] = o
    return Ja, Jp, Gm, Layout(d == 3, np.arange(q_a + q_p) < q_a, mask, int(force_rows), ell), r


def _plain_matrix(M: Any, name: str) -> np.ndarray:
    A = np.asarray(M, dtype=float)
    if A.ndim != 2:
        raise ValueError(f"{name} must be a matrix (2 dimensions), not of shape {A.shape}")
    if not np.isfinite(A).all():
        raise ValueError(f"{name} has entries that are not finite numbers")
    return A


def moved_reference(offset: np.ndarray, planar: bool) -> tuple[np.ndarray, np.ndarray]:
    """The maps that move twists and wrenches from a point ``c`` to ``p = c + r``, for a stack
    of offsets ``r`` (b, 3): ``u_p = A u_c`` (``v_p = v_c + w x r``) and ``w_p = B w_c``
    (``m_p = m_c - r x f``), with ``B = A^-T`` so that power is unchanged; shapes (b, d, d)."""
    b = offset.shape[0]
    if planar:
        A = np.broadcast_to(np.eye(3), (b, 3, 3)).copy()
        A[:, 0, 2], A[:, 1, 2] = -offset[:, 1], offset[:, 0]
        B = np.broadcast_to(np.eye(3), (b, 3, 3)).copy()
        B[:, 2, 0], B[:, 2, 1] = offset[:, 1], -offset[:, 0]
        return A, B
    S = np.zeros((b, 3, 3))
    S[:, 0, 1], S[:, 0, 2], S[:, 1, 0] = -offset[:, 2], offset[:, 1], offset[:, 2]
    S[:, 1, 2], S[:, 2, 0], S[:, 2, 1] = -offset[:, 0], -offset[:, 1], offset[:, 0]
    A = np.broadcast_to(np.eye(6), (b, 6, 6)).copy()
    A[:, :3, 3:] = -S
    B = np.broadcast_to(np.eye(6), (b, 6, 6)).copy()
    B[:, 3:, :3] = -S
    return A, B
