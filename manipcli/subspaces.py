"""Numerical subspaces on stacks of matrices: rank decisions, bases, sums and complements.

Every function takes arrays with a leading batch axis (shape ``(b, ...)``) so that many
configurations are handled by one call of numpy's stacked SVD and eigenvalue routines; one
configuration is a batch of one. A rank is decided once, by singular values against a
threshold; derived subspaces are then built from orthonormal bases with dimensions that follow
from those decisions, never from a second threshold.
"""

from __future__ import annotations

from collections import defaultdict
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
    #: Where ``M`` is block diagonal up to a permutation (:func:`blocks`): each block's rows and
    #: columns with its own decision, against the same thresholds; the bases are then the blocks'
    #: (and unit vectors on the zero rows or columns). None: one block.
    parts: list[tuple[np.ndarray, np.ndarray, Decided]] | None = None

    def _full(self, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``U`` and ``Vt`` of the points ``idx``: from the last full SVDs when they cover them
        (those :func:`decide` made, or the previous call's), else computed now."""
        if self.svd is not None and np.array_equal(self.svd[0], idx):  # the usual case: all of them
            return self.svd[1], self.svd[2]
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
        if self.parts is not None:
            blocked = self._null_by_blocks(idx, r, left=left)
            if blocked is not None:
                return blocked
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

    def _null_by_blocks(self, idx: np.ndarray, r: int, *, left: bool) -> np.ndarray | None:
        """The kernel (``left``: of ``M^T``) as the direct sum of the blocks' kernels and the
        unit vectors of the zero columns (rows); None where the points ``idx`` do not share
        every block's rank (the whole matrix then gives it)."""
        assert self.parts is not None
        n = self.rows if left else self.cols
        k = len(idx)
        ranks = []
        for _, _, part in self.parts:
            rp = part.rank[idx]
            if len(rp) and (rp != rp[0]).any():
                return None
            ranks.append(int(rp[0]) if len(rp) else 0)
        if sum(ranks) != r:
            return None
        out = np.zeros((k, n, n - r))
        used = np.zeros(n, dtype=bool)
        at = 0
        for (rows, cols, part), rp in zip(self.parts, ranks, strict=True):
            lines = rows if left else cols
            used[lines] = True
            basis = part._null(idx, rp, left=left)
            out[:, lines, at : at + basis.shape[2]] = basis
            at += basis.shape[2]
        for j in np.nonzero(~used)[0]:  # a zero row (column): its unit vector
            out[:, j, at] = 1.0
            at += 1
        assert at == n - r
        return out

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


def decide(
    M: np.ndarray, threshold: np.ndarray | None, label: str, *, tol: float = 0.0, pattern: np.ndarray | None = None
) -> Decided:
    """Decide the rank of every matrix of a stack: singular values above ``threshold`` count.

    ``threshold=None`` takes ``tol * max(1, sigma_max)`` of each matrix. Only the singular
    values are computed here (:func:`singular_values`); bases follow on demand
    (:meth:`Decided.ker`, :meth:`Decided.coker`). A matrix whose values come within a factor
    ``1 + 1e-6`` of the threshold gets them from its SVD, so that the decision is the SVD's.

    ``pattern`` (rows, cols): where the entries may be non-zero, the same for every point (the
    mechanism's structure: a joint moves only the contacts of its limb). Where it makes the
    matrices block diagonal up to a permutation of rows and columns (:func:`blocks`: a Stewart
    platform's ``J_p``, one block per limb), the singular values are those of the blocks,
    decided block by block (the blocks of one shape over the stack in one stacked call), and
    the exact zeros of the rest: the same values as the whole matrix's to round-off, for much
    less than a decomposition of the whole matrix; the bases are the blocks' too. The pattern
    is the caller's, not read from the entries, so that a point's decision does not depend on
    the points beside it; a stack with a non-zero entry outside it is decided whole.
    """
    b, rows, cols = M.shape
    parts = None
    if pattern is not None and b and rows and cols:
        pattern = np.asarray(pattern, dtype=bool)
        if pattern.shape == (rows, cols) and not M[:, ~pattern].any():
            parts = blocks(pattern)
    return _decide_blocks(M, threshold, label, tol, parts)


def _decide_blocks(
    M: np.ndarray, threshold: np.ndarray | None, label: str, tol: float, parts: list[tuple[np.ndarray, np.ndarray]] | None
) -> Decided:
    """:func:`decide` of a stack whose points share their blocks ``parts`` (None: one block)."""
    b, rows, cols = M.shape
    if parts is None:
        s, svd = _decided_values(M, threshold, tol)
        threshold = _threshold(s, threshold, tol, b)
        rank = np.sum(s > threshold[:, None], axis=1)
        return Decided(label, M, s, rank, threshold, rows, cols, svd=svd)
    n = min(rows, cols)
    if threshold is None:  # the largest singular value of the whole, to begin with
        top = np.zeros(b)
        for R, C in parts:
            top = np.maximum(top, singular_values(M[:, R][:, :, C])[:, 0])
        threshold = tol * np.maximum(1.0, top)
    threshold = np.asarray(threshold, dtype=float)
    decided_parts: list[tuple[np.ndarray, np.ndarray, Decided]] = [None] * len(parts)  # type: ignore[list-item]
    by_shape: dict[tuple[int, int], list[int]] = defaultdict(list)
    for p, (R, C) in enumerate(parts):
        by_shape[(len(R), len(C))].append(p)
    values = [np.zeros((b, 0))]
    for (nr, nc), which in by_shape.items():  # the blocks of one shape, stacked: (blocks * b, nr, nc)
        X = np.concatenate([M[:, parts[p][0]][:, :, parts[p][1]] for p in which], axis=0)
        thr = np.tile(threshold, len(which))
        sX, svd = _decided_values(X, thr, tol)
        for j, p in enumerate(which):
            lo, hi = j * b, (j + 1) * b
            s_p = sX[lo:hi]
            svd_p = None
            if svd is not None:
                at = (svd[0] >= lo) & (svd[0] < hi)
                svd_p = (svd[0][at] - lo, svd[1][at], svd[2][at]) if at.any() else None
            rank_p = np.sum(s_p > threshold[:, None], axis=1)
            R, C = parts[p]
            decided_parts[p] = (R, C, Decided(label, X[lo:hi], s_p, rank_p, threshold, nr, nc, svd=svd_p))
            values.append(s_p)
    s = np.concatenate(values, axis=1)
    s = -np.sort(-s, axis=1)
    s = np.concatenate([s, np.zeros((b, n - s.shape[1]))], axis=1)  # the zero rows' or columns' values
    rank = np.sum(s > threshold[:, None], axis=1)
    return Decided(label, M, s, rank, threshold, rows, cols, parts=decided_parts)


def _threshold(s: np.ndarray, threshold: np.ndarray | None, tol: float, b: int) -> np.ndarray:
    if threshold is None:
        return tol * np.maximum(1.0, s[:, 0]) if s.shape[1] else np.full(b, tol)
    return np.asarray(threshold, dtype=float)


def _decided_values(
    M: np.ndarray, threshold: np.ndarray | None, tol: float
) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray, np.ndarray] | None]:
    """The singular values of a stack as :func:`decide` takes them (from the SVD where they
    come within a factor ``1 + 1e-6`` of the threshold), and the full SVDs made on the way."""
    b = M.shape[0]
    s, svd = singular_values(M, keep=True)
    threshold = _threshold(s, threshold, tol, b)
    if s.shape[1]:
        near = np.abs(s / np.maximum(threshold, np.finfo(float).tiny)[:, None] - 1.0) <= 1e-6
        close = np.nonzero(near.any(axis=1))[0]
        if len(close):
            s[close] = np.linalg.svd(M[close], compute_uv=False)
    return s, svd


def blocks(pattern: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]] | None:
    """The blocks of a matrix that is block diagonal up to a permutation, from its ``pattern``
    (rows, cols) of non-zero entries: the connected parts ``(rows, cols)``, the zero rows and
    columns left out; None when there is one block of every row and column (nothing to gain)."""
    rows, cols = pattern.shape
    live_r, live_c = pattern.any(axis=1), pattern.any(axis=0)
    if live_r.all() and live_c.all() and (pattern.all() or rows == 1 or cols == 1):
        return None
    seen_r = np.zeros(rows, dtype=bool)
    parts = []
    for start in np.nonzero(live_r)[0]:
        if seen_r[start]:
            continue
        R: np.ndarray = np.zeros(rows, dtype=bool)
        R[start] = True
        while True:  # grow the part: its columns, then every row that meets them
            C = np.asarray(pattern[R].any(axis=0))
            grown = np.asarray(pattern[:, C].any(axis=1))
            if (grown == R).all():
                break
            R = grown
        seen_r |= R
        parts.append((np.nonzero(R)[0], np.nonzero(C)[0]))
    if len(parts) == 1 and len(parts[0][0]) == rows and len(parts[0][1]) == cols:
        return None
    return parts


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


def canonical_basis(U: np.ndarray) -> np.ndarray:
    """The orthonormal basis of the span of the rows of ``U`` (orthonormal, (k, d)) that
    Gram-Schmidt makes of the coordinate axes projected on it, taking at each step the axis whose
    projection is largest (the first of equals, to 9 digits), with its sign: one basis per
    subspace, whichever basis of it ``U`` is."""
    k, d = U.shape
    P = U.T @ U  # the projection on the span; column i: axis i projected
    out: list[np.ndarray] = []
    for _ in range(k):
        R = P - sum((np.outer(w, w) @ P for w in out), np.zeros_like(P))
        norms = np.round(np.linalg.norm(R, axis=0), 9)
        i = int(np.argmax(norms))
        out.append(R[:, i] / np.linalg.norm(R[:, i]))
    return np.array(out).reshape(k, d)
