"""Numerical subspaces: null spaces with recorded rank decisions, sums and complements.

Every rank decision is made once, by singular values against ``tol * scale`` where ``scale`` is
the mechanism's (``max(1, sigma_max)`` of the whole constraint matrix); derived subspaces are then
built from orthonormal bases with dimensions that follow from those decisions, never from a second
threshold.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RankDecision:
    """The outcome of one rank decision: how close the nearest singular values came to the cut."""

    label: str
    rank: int
    threshold: float
    smallest_kept: float | None  # None when nothing was kept
    largest_dropped: float | None  # None when nothing was dropped

    @property
    def margin(self) -> float:
        """How many times the singular values clear the threshold on the closer side (>= 1)."""
        ratios = []
        if self.smallest_kept is not None:
            ratios.append(self.smallest_kept / self.threshold)
        if self.largest_dropped is not None and self.largest_dropped > 0:
            ratios.append(self.threshold / self.largest_dropped)
        return min(ratios) if ratios else float("inf")


def decide(
    M: np.ndarray, threshold: float, label: str
) -> tuple[np.ndarray, np.ndarray, RankDecision]:
    """Decide the rank of ``M`` (shape (rows, cols)) once and return both null spaces.

    Returns ``ker M`` (shape (cols, cols - rank)) and ``ker M^T`` (shape (rows, rows - rank)),
    each with orthonormal columns, and the :class:`RankDecision`.
    """
    rows, cols = M.shape
    if rows == 0 or cols == 0:
        dropped = 0.0 if max(rows, cols) > 0 else None
        return np.eye(cols), np.eye(rows), RankDecision(label, 0, threshold, None, dropped)
    U, sv, Vt = np.linalg.svd(M, full_matrices=True)
    rank = int(np.sum(sv > threshold))
    kept = float(sv[rank - 1]) if rank > 0 else None
    if rank < len(sv):
        dropped: float | None = float(sv[rank])
    elif rank < max(rows, cols):
        dropped = 0.0
    else:
        dropped = None
    return Vt[rank:].T.copy(), U[:, rank:].copy(), RankDecision(label, rank, threshold, kept, dropped)


def orth(B: np.ndarray, rank: int) -> np.ndarray:
    """Orthonormal basis of the column space of ``B`` whose dimension is known to be ``rank``.

    ``B`` may have dependent columns (a basis image such as ``N_u K_a``); the dimension comes
    from earlier rank decisions, so no threshold is applied here.
    """
    if rank <= 0 or B.size == 0:
        return np.zeros((B.shape[0], 0))
    U, _, _ = np.linalg.svd(B, full_matrices=False)
    return U[:, :rank].copy()


def complement(V: np.ndarray, B: np.ndarray, rank_B: int) -> np.ndarray:
    """Orthonormal basis of the orthogonal complement of ``span B`` inside ``span V``.

    ``V`` has orthonormal columns and ``span B`` (of dimension ``rank_B``) lies inside it.
    """
    k = V.shape[1] - rank_B
    if k <= 0:
        return np.zeros((V.shape[0], 0))
    if rank_B == 0:
        return V
    Q = orth(B, rank_B)
    W = V - Q @ (Q.T @ V)
    return orth(W, k)


def embed(basis: np.ndarray, size: int, start: int) -> np.ndarray:
    """Place the rows of ``basis`` at ``start`` in vectors of length ``size`` (zeros elsewhere)."""
    out = np.zeros((size, basis.shape[1]))
    out[start : start + basis.shape[0]] = basis
    return out
