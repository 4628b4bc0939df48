"""Numerical subspaces on stacks of matrices: rank decisions, bases, sums and complements.

Every function takes arrays with a leading batch axis (shape ``(b, ...)``) so that many
configurations are handled by one call of numpy's stacked SVD and eigenvalue routines; one
configuration is a batch of one. A rank is decided once, by singular values against a
threshold; derived subspaces are then built from orthonormal bases with dimensions that follow
from those decisions, never from a second threshold.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np


class RankDecision(NamedTuple):
    """The outcome of one rank decision: how close the nearest singular values came to the cut."""

    label: str
    rank: int
    threshold: float
    smallest_kept: float | None  # None when nothing was kept
    largest_dropped: float | None  # None when nothing was dropped

    @property
    def margin(self) -> float:
        """How many times the singular values clear the threshold on the closer side (>= 1)."""
        return decision_margin(self.threshold, self.smallest_kept, self.largest_dropped)


def decision_margin(threshold: float, kept: float | None, dropped: float | None) -> float:
    ratios = []
    if kept is not None:
        ratios.append(kept / threshold)
    if dropped is not None and dropped > 0:
        ratios.append(threshold / dropped)
    return min(ratios) if ratios else float("inf")


@dataclass
class Decided:
    """A stack of matrices ``M`` (shape ``(b, rows, cols)``) with their SVDs and ranks."""

    label: str
    U: np.ndarray  # (b, rows, rows)
    s: np.ndarray  # (b, min(rows, cols))
    Vt: np.ndarray  # (b, cols, cols)
    rank: np.ndarray  # (b,) int
    threshold: np.ndarray  # (b,)
    rows: int
    cols: int

    M: np.ndarray | None = None  # kept when the bases are computed on demand

    def ker(self, idx: np.ndarray, r: int) -> np.ndarray:
        """Orthonormal ``ker M`` of the points ``idx`` whose rank is ``r``, shape (k, cols, cols - r)."""
        if self.M is not None and self.rows and self.cols:  # bases on demand, for these points only
            _, _, Vt = np.linalg.svd(self.M[idx], full_matrices=True)
            return np.swapaxes(Vt[:, r:, :], 1, 2)
        return np.swapaxes(self.Vt[idx, r:, :], 1, 2)

    def coker(self, idx: np.ndarray, r: int) -> np.ndarray:
        """Orthonormal ``ker M^T``, shape (k, rows, rows - r)."""
        return self.U[idx, :, r:]

    def decision(self, i: int) -> RankDecision:
        """The decision of point ``i`` as a :class:`RankDecision`."""
        r = int(self.rank[i])
        n = len(self.s[i])
        kept = float(self.s[i, r - 1]) if r > 0 else None
        if r < n:
            dropped: float | None = float(self.s[i, r])
        elif r < max(self.rows, self.cols):
            dropped = 0.0
        else:
            dropped = None
        return RankDecision(self.label, r, float(self.threshold[i]), kept, dropped)

    def margins(self) -> np.ndarray:
        """:meth:`RankDecision.margin` of every point, shape (b,)."""
        b = len(self.rank)
        out = np.full(b, np.inf)
        n = self.s.shape[1]
        if n == 0:
            return out
        r = self.rank
        rows = np.arange(b)
        kept = np.where(r > 0, self.s[rows, np.maximum(r - 1, 0)], np.nan)
        dropped = np.where(r < n, self.s[rows, np.minimum(r, n - 1)], 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            out = np.fmin(out, np.where(r > 0, kept / self.threshold, np.inf))
            out = np.fmin(out, np.where(dropped > 0, self.threshold / dropped, np.inf))
        return out


def decide(
    M: np.ndarray,
    threshold: np.ndarray | None,
    label: str,
    *,
    bases: bool | str = True,
    tol: float = 0.0,
) -> Decided:
    """Decide the rank of every matrix of a stack: singular values above ``threshold`` count.

    ``threshold=None`` takes ``tol * max(1, sigma_max)`` of each matrix. ``bases=False``
    computes the singular values only (``ker``/``coker`` are then unavailable);
    ``bases="lazy"`` computes ``ker`` on demand for the points that need it.
    """
    b, rows, cols = M.shape
    if threshold is None:
        if rows and cols:
            U, s, Vt = np.linalg.svd(M, full_matrices=True)
            threshold = tol * np.maximum(1.0, s[:, 0])
            rank = np.sum(s > threshold[:, None], axis=1)
            return Decided(label, U, s, Vt, rank, threshold, rows, cols)
        threshold = np.full(b, tol)
    if bases is not True and rows and cols:
        s = np.linalg.svd(M, compute_uv=False)
        rank = np.sum(s > np.asarray(threshold)[:, None], axis=1)
        empty = np.zeros((b, 0, 0))
        return Decided(
            label, empty, s, empty, rank, np.asarray(threshold, dtype=float), rows, cols, M if bases == "lazy" else None
        )
    if rows == 0 or cols == 0:
        return Decided(
            label,
            np.broadcast_to(np.eye(rows), (b, rows, rows)),
            np.zeros((b, 0)),
            np.broadcast_to(np.eye(cols), (b, cols, cols)),
            np.zeros(b, dtype=int),
            np.asarray(threshold, dtype=float),
            rows,
            cols,
        )
    U, s, Vt = np.linalg.svd(M, full_matrices=True)
    rank = np.sum(s > np.asarray(threshold)[:, None], axis=1)
    return Decided(label, U, s, Vt, rank, np.asarray(threshold, dtype=float), rows, cols)


def orth(B: np.ndarray, rank: int) -> np.ndarray:
    """Orthonormal bases of the column spaces of a stack ``B`` (b, n, k), each of known ``rank``.

    ``B`` may have dependent columns (a basis image such as ``N_u K_a``); the dimension comes
    from earlier rank decisions, so no threshold is applied here.
    """
    b, n, k = B.shape
    if rank <= 0 or k == 0:
        return np.zeros((b, n, 0))
    U, _, _ = np.linalg.svd(B, full_matrices=False)
    return U[:, :, :rank]


def complement(V: np.ndarray, B: np.ndarray, rank_B: int) -> np.ndarray:
    """Orthonormal bases of the orthogonal complement of ``span B`` inside ``span V``.

    ``V`` (b, n, k) has orthonormal columns and ``span B`` (of dimension ``rank_B``) lies in it.
    """
    b, n, k = V.shape
    m = k - rank_B
    if m <= 0:
        return np.zeros((b, n, 0))
    if rank_B == 0:
        return V
    Q = orth(B, rank_B)
    W = V - Q @ (np.swapaxes(Q, 1, 2) @ V)
    return orth(W, m)


def embed(basis: np.ndarray, size: int, start: int) -> np.ndarray:
    """Place the rows of a stack of bases at ``start`` in vectors of length ``size``."""
    b, n, k = basis.shape
    out = np.zeros((b, size, k))
    out[:, start : start + n] = basis
    return out
