"""Numerical subspaces on stacks of matrices: rank decisions, bases, sums and complements.

Every function takes arrays with a leading batch axis (shape ``(b, ...)``) so that many
configurations are handled by one call of numpy's stacked SVD and eigenvalue routines; one
configuration is a batch of one. A rank is decided once, by singular values against a
threshold; derived subspaces are then built from orthonormal bases with dimensions that follow
from those decisions, never from a second threshold.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

try:  # the stacked LAPACK kernels behind numpy.linalg.qr, called without forming R (see qr_q)
    from numpy.linalg import _umath_linalg as _lapack

    _QR_KERNELS: tuple[Any, Any, Any] | None = (_lapack.qr_r_raw, _lapack.qr_reduced, _lapack.qr_complete)
except (ImportError, AttributeError):  # pragma: no cover - another numpy's layout
    _QR_KERNELS = None


def qr_q(M: np.ndarray, *, complete: bool = False) -> np.ndarray:
    """The orthogonal factor of the QR decompositions of a stack ``M`` (b, m, n), as
    ``numpy.linalg.qr(M, mode="complete" if complete else "reduced")[0]`` gives it (the same
    LAPACK calls, so the same numbers), without the triangular factor, which that also forms
    and which the bases never use (for the small stacked matrices of an analysis, forming it
    cost a third of the decomposition). A stack whose factor is not finite is computed again by
    ``numpy.linalg.qr``, which reports LAPACK's errors as it always did."""
    m, n = M.shape[-2:]
    if _QR_KERNELS is None or not M.size:
        return np.linalg.qr(M, mode="complete" if complete else "reduced")[0]
    raw, reduced, full = _QR_KERNELS
    a = np.array(M, dtype=float, copy=True)  # overwritten by the reflectors
    with np.errstate(all="ignore"):
        tau = raw(a, signature="d->d")
        q = (full if complete and m > n else reduced)(a, tau, signature="dd->d")
    if not np.isfinite(q).all():
        return np.linalg.qr(M, mode="complete" if complete else "reduced")[0]
    return q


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
    """A stack of matrices ``M`` (shape ``(b, rows, cols)``) with their singular values and ranks.

    Bases of ``ker M`` and ``ker M^T`` are computed on demand, for the points that need them
    (:meth:`ker`, :meth:`coker`).
    """

    label: str
    M: np.ndarray  # (b, rows, cols)
    s: np.ndarray  # (b, min(rows, cols)), descending
    rank: np.ndarray  # (b,) int
    threshold: np.ndarray  # (b,)
    rows: int
    cols: int
    svd: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # (points, U, Vt) of the last full SVDs

    def _full(self, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``U`` and ``Vt`` of the points ``idx``: from the last full SVDs when they cover them
        (those :func:`decide` made, or the previous call's), else computed now."""
        if self.svd is not None:
            pos = np.full(len(self.rank), -1)
            pos[self.svd[0]] = np.arange(len(self.svd[0]))
            at = pos[idx]
            if (at >= 0).all():
                return self.svd[1][at], self.svd[2][at]
        U, _, Vt = np.linalg.svd(self.M[idx], full_matrices=True)
        self.svd = (idx, U, Vt)
        return U, Vt

    def ker(self, idx: np.ndarray, r: int) -> np.ndarray:
        """Orthonormal ``ker M`` of the points ``idx`` whose rank is ``r``, shape (k, cols, cols - r).

        With full row rank it is the complement of the row space, from a QR decomposition of
        ``M^T``; with a lower rank, the trailing right singular vectors (those of the singular
        values decided to be zero).
        """
        return self._null(idx, r, left=False)

    def coker(self, idx: np.ndarray, r: int) -> np.ndarray:
        """Orthonormal ``ker M^T``, shape (k, rows, rows - r), as :meth:`ker` for ``M^T``."""
        return self._null(idx, r, left=True)

    def _null(self, idx: np.ndarray, r: int, *, left: bool) -> np.ndarray:
        n, other = (self.rows, self.cols) if left else (self.cols, self.rows)
        k = len(idx)
        if r >= n:
            return np.zeros((k, n, 0))
        if r == 0:
            return np.broadcast_to(np.eye(n), (k, n, n)).copy()
        if r == other:  # the complement of the (column or row) space of full rank
            M = self.M[idx] if left else np.swapaxes(self.M[idx], 1, 2)
            return qr_q(M, complete=True)[:, :, r:]
        U, Vt = self._full(idx)
        return U[:, :, r:] if left else np.swapaxes(Vt[:, r:, :], 1, 2)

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
        """:meth:`RankDecision.margin` of every point, shape (b,) (computed once: the analysis
        reads them for the smallest margin and for the warnings; not to be written to)."""
        cached = self.__dict__.get("_margins")
        if cached is not None:
            return cached
        out = self._margins()
        self.__dict__["_margins"] = out
        return out

    def _margins(self) -> np.ndarray:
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


def decide(M: np.ndarray, threshold: np.ndarray | None, label: str, *, tol: float = 0.0) -> Decided:
    """Decide the rank of every matrix of a stack: singular values above ``threshold`` count.

    ``threshold=None`` takes ``tol * max(1, sigma_max)`` of each matrix. Only the singular
    values are computed here (:func:`singular_values`); bases follow on demand
    (:meth:`Decided.ker`, :meth:`Decided.coker`). A matrix whose values come within a factor
    ``1 + 1e-6`` of the threshold gets them from its SVD, so that the decision is the SVD's.
    """
    b, rows, cols = M.shape
    s, svd = singular_values(M, keep=True)
    if threshold is None:
        threshold = tol * np.maximum(1.0, s[:, 0]) if s.shape[1] else np.full(b, tol)
    threshold = np.asarray(threshold, dtype=float)
    if s.shape[1]:
        near = np.abs(s / np.maximum(threshold, np.finfo(float).tiny)[:, None] - 1.0) <= 1e-6
        close = np.nonzero(near.any(axis=1))[0]
        if len(close):
            s[close] = np.linalg.svd(M[close], compute_uv=False)
    rank = np.sum(s > threshold[:, None], axis=1)
    return Decided(label, M, s, rank, threshold, rows, cols, svd=svd)


GRAM_CONDITION = 1e3
"""Largest condition number for which singular values are taken from the Gram matrix."""


def singular_values(M: np.ndarray, keep: bool = False) -> Any:
    """Singular values (descending) of a stack of matrices (b, rows, cols), shape (b, min(rows, cols)).

    They are the square roots of the eigenvalues of the smaller Gram matrix (``M^T M`` or
    ``M M^T``), which is several times cheaper than an SVD of small matrices, wherever that is
    accurate: where the condition number is at most :data:`GRAM_CONDITION`, the smallest
    value has a relative error of at most ``n eps kappa^2`` (about 1e-10 here). Elsewhere (a
    matrix that is rank deficient or nearly so, whose smallest values the Gram matrix cannot
    resolve below ``sqrt(eps) sigma_max``) they come from the SVD.

    With ``keep``, returns ``(s, svd)``: ``svd`` is ``(points, U, Vt)``, the full SVDs of the
    points that needed one (their bases, most often needed next: such a matrix is usually
    rank deficient), or None.
    """
    b, rows, cols = M.shape
    n = min(rows, cols)
    if n == 0:
        s = np.zeros((b, 0))
        return (s, None) if keep else s
    gram = np.swapaxes(M, 1, 2) @ M if cols <= rows else M @ np.swapaxes(M, 1, 2)
    lam = eigvalsh_small(gram)[:, ::-1]
    top = lam[:, 0]
    s = np.sqrt(np.maximum(lam, 0.0))
    poor = np.nonzero(~(lam[:, -1] >= top / GRAM_CONDITION**2) | ~(top > 0))[0]
    svd = None
    if len(poor) and keep:
        U, s[poor], Vt = np.linalg.svd(M[poor], full_matrices=True)
        svd = (poor, U, Vt)
    elif len(poor):
        s[poor] = np.linalg.svd(M[poor], compute_uv=False)
    return (s, svd) if keep else s


def _eig2(S: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The entries of 2x2 symmetric blocks' eigen-decompositions: the smaller and larger
    eigenvalue, and half the diagonalising angle's ``half``, ``off`` parts (``atan2(off, half) / 2``).

    The entries are scaled by a power of two (exactly) so that the determinant neither
    overflows nor underflows, whatever the size of the entries."""
    a, c, off = S[:, 0, 0], S[:, 1, 1], 0.5 * (S[:, 0, 1] + S[:, 1, 0])
    top = np.maximum(np.maximum(np.abs(a), np.abs(c)), np.abs(off))
    _, e = np.frexp(np.where(np.isfinite(top) & (top > 0), top, 1.0))
    a, c, off = np.ldexp(a, -e), np.ldexp(c, -e), np.ldexp(off, -e)
    mean, half = 0.5 * (a + c), 0.5 * (a - c)
    radius = np.hypot(half, off)
    big = mean + np.where(mean >= 0, radius, -radius)  # the eigenvalue of larger magnitude, no cancellation
    with np.errstate(divide="ignore", invalid="ignore"):
        small = np.where(big != 0, (a * c - off * off) / big, 0.0)
    lo, hi = np.ldexp(np.minimum(small, big), e), np.ldexp(np.maximum(small, big), e)
    return lo, hi, half, off


def eigvalsh_small(S: np.ndarray) -> np.ndarray:
    """Eigenvalues (ascending) of a stack of symmetric matrices, as ``numpy.linalg.eigvalsh``;
    sizes 1 and 2 in closed form."""
    m = S.shape[1]
    if m == 1:
        return S[:, :, 0].copy()
    if m == 2:
        lo, hi, _, _ = _eig2(S)
        return np.stack([lo, hi], axis=1)
    return np.linalg.eigvalsh(S)


def eigh_small(S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (ascending) and orthonormal eigenvectors of a stack of symmetric matrices, as
    ``numpy.linalg.eigh``; sizes 1 and 2 in closed form (a rotation by the angle that
    diagonalises the 2x2 block), which is as accurate as LAPACK's and much cheaper per matrix."""
    b, m, _ = S.shape
    if m == 1:
        return S[:, :, 0].copy(), np.ones((b, 1, 1))
    if m != 2:
        return np.linalg.eigh(S)
    lo, hi, half, off = _eig2(S)
    angle = 0.5 * np.arctan2(off, half)  # (cos, sin) of it is the eigenvector of the larger (mean + radius)
    cos, sin = np.cos(angle), np.sin(angle)
    V = np.empty((b, 2, 2))
    V[:, 0, 0], V[:, 1, 0], V[:, 0, 1], V[:, 1, 1] = -sin, cos, cos, sin  # columns: lo, hi
    return np.stack([lo, hi], axis=1), V


def orth(B: np.ndarray, rank: int) -> np.ndarray:
    """Orthonormal bases of the column spaces of a stack ``B`` (b, n, k), each of known ``rank``.

    ``B`` may have dependent columns (a basis image such as ``N_u K_a``); the dimension comes
    from earlier rank decisions, so no threshold is applied here.
    """
    b, n, k = B.shape
    if rank <= 0 or k == 0:
        return np.zeros((b, n, 0))
    if k == rank == 1:
        return B / np.linalg.norm(B, axis=1, keepdims=True)
    if k == rank:  # independent columns: a QR decomposition spans them (and is cheaper)
        return qr_q(B)
    U, _, _ = np.linalg.svd(B, full_matrices=False)
    return U[:, :, :rank]


def complement(V: np.ndarray, B: np.ndarray, rank_B: int) -> np.ndarray:
    """Orthonormal bases of the orthogonal complement of ``span B`` inside ``span V``.

    ``V`` (b, n, k) has orthonormal columns and ``span B`` (of dimension ``rank_B``) lies in it,
    so that ``B = V C`` with ``C = V^T B``: the complement is ``V`` times the orthogonal
    complement of ``range C`` in ``R^k``, found from a decomposition of the small ``C``.
    """
    b, n, k = V.shape
    m = k - rank_B
    if m <= 0:
        return np.zeros((b, n, 0))
    if rank_B == 0:
        return V
    C = np.swapaxes(V, 1, 2) @ B
    if C.shape[2] == rank_B == 1:
        U = reflector(C[:, :, 0])
    elif C.shape[2] == rank_B:  # independent columns
        U = qr_q(C, complete=True)
    else:
        U = np.linalg.svd(C, full_matrices=True)[0]
    return V @ U[:, :, rank_B:]


def reflector(c: np.ndarray) -> np.ndarray:
    """Householder reflectors ``H`` (b, k, k) of a stack of non-zero vectors ``c`` (b, k): ``H`` is
    orthogonal and symmetric, its first column is ``c`` normalised (up to sign) and the others
    are an orthonormal basis of the complement of ``c``, as a complete QR decomposition of the
    single column ``c`` gives."""
    b, k = c.shape
    v = c.copy()
    v[:, 0] += np.where(c[:, 0] >= 0, 1.0, -1.0) * np.linalg.norm(c, axis=1)
    vv = np.einsum("bi,bi->b", v, v)
    scale = np.divide(2.0, vv, out=np.zeros_like(vv), where=vv > 0)
    return np.eye(k) - scale[:, None, None] * (v[:, :, None] * v[:, None, :])


def embed(basis: np.ndarray, size: int, start: int) -> np.ndarray:
    """Place the rows of a stack of bases at ``start`` in vectors of length ``size``."""
    b, n, k = basis.shape
    out = np.zeros((b, size, k))
    out[:, start : start + n] = basis
    return out
