"""Generalized eigenproblems of the indices: quadratic forms on quotient spaces, and their pencils.

Every manipulability index is the ratio of two quadratic forms ``num(x) / den(x)`` on a
quotient space, represented by an orthonormal basis ``V`` of a complement; its eigenvalues are
those of the symmetric pencil ``V^T A V x = lambda V^T D V x``. A form minimised over a
subspace ``K`` (``min_{k in K} |M (x + k)|^2``) is the map ``(I - U U^T) M`` with ``U`` an
orthonormal basis of ``M K`` (:meth:`Form.minimised_over`). See ``docs/conventions.md``
("Indices: basis-free generalized eigenproblems") for why no result depends on a basis.

References
----------
A. Bicchi, D. Prattichizzo, "Manipulability of Cooperating Robots with Passive Joints",
ICRA 1998, eqs. (9), (14)-(17) and section 4.3.
"""

from __future__ import annotations

from collections.abc import MutableMapping
from typing import NamedTuple

import numpy as np

from .errors import AnalysisError
from .notices import Notice
from .subspaces import eigh_small, eigvalsh_small, orth, qr_q


def _T(X: np.ndarray) -> np.ndarray:
    return np.swapaxes(X, -1, -2)


class Form(NamedTuple):
    """Stacked quadratic forms ``|M x|^2``; ``L^{-T} M x`` is the physical vector realising it.

    ``M`` has shape (b, k, ambient); ``L_inv_T`` (k, k) is the inverse of ``L^T``, where
    ``W = L L^T`` is the weight of the norm.
    """

    M: np.ndarray
    L_inv_T: np.ndarray

    def minimised_over(self, K: np.ndarray, rank: int) -> Form:
        """``min_{k in span K} |M (x + k)|^2``, where ``M K`` is known to have rank ``rank``
        (the form itself when that is 0)."""
        if rank <= 0:
            return self
        U = orth(self.M @ K, rank)
        return Form(self.M - U @ (_T(U) @ self.M), self.L_inv_T)

    def vectors(self, X: np.ndarray) -> np.ndarray:
        """Physical vectors for the ambient columns of ``X`` (b, ambient, c), shape (b, c, k)."""
        return _T(self.L_inv_T @ (self.M @ X))


def sign_fix(task: np.ndarray, joint: np.ndarray, *, digits: int = 12) -> np.ndarray:
    """Signs (b, c) making the largest component of each task vector (b, c, k) positive, or of
    the joint vector where the task vector is zero (components compared rounded to ``digits``)."""

    def pick(v: np.ndarray) -> np.ndarray:
        if v.shape[-1] == 0:
            return np.zeros(v.shape[:-1])
        k = np.argmax(np.abs(np.round(v, digits)), axis=-1)
        return np.take_along_axis(v, k[..., None], axis=-1)[..., 0]

    t = pick(task)
    j = pick(joint)
    ref = np.where(np.abs(t) > 0, t, j)
    return np.where(ref < 0, -1.0, 1.0)


def sym_pencil(
    A: np.ndarray, D: np.ndarray, *, vectors: bool = True
) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
    """Generalized eigenpairs of stacks of symmetric ``A x = lam D x`` with ``D`` definite.

    ``D`` is whitened through its own eigen-decomposition (``W = V E^{-1/2}``), so that the
    call never fails on a batch; returns ``lam`` ascending (b, m), ``X`` (b, m, m) with
    ``X^T D X = I`` (None without ``vectors``), and the condition number of ``D`` (b,), which
    bounds how many digits the eigenvalues keep (about ``eps * cond`` relative).

    The eigenvalues come from a values-only solver with or without ``vectors``, so that asking
    for the directions changes no eigenvalue by a rounding error. (A Cholesky factor would
    whiten for less, but it depends on the basis of the space: the same pencil written in two
    bases, as a sweep point and ``manip analyze`` of its configuration write it, then differed
    by 5e-12 of the largest eigenvalue, against below 1e-12 with the eigen-decomposition.)
    """
    e, Vd = eigh_small(D)
    top = np.abs(e).max(axis=1, keepdims=True)
    floor = np.finfo(float).tiny + np.finfo(float).eps * top
    safe = np.maximum(e, floor)
    W = Vd / np.sqrt(safe)[:, None, :]
    C = _T(W) @ A @ W
    C = 0.5 * (C + _T(C))
    lam = eigvalsh_small(C)
    X = W @ eigh_small(C)[1] if vectors else None
    return lam, X, top[:, 0] / safe.min(axis=1)


class Solution(NamedTuple):
    """The eigenvalues of one index on a stack, with their directions.

    ``eigenvalues`` (b, m - infinite) are the finite ones, descending; ``task`` (b, m - infinite,
    d) and ``joint`` (b, m - infinite, q_a) their directions scaled to unit effort, and
    ``infinite_task`` (b, infinite, d) the directions of the infinite ones; the three are
    ``None`` when directions were not asked for.
    """

    eigenvalues: np.ndarray
    task: np.ndarray | None
    joint: np.ndarray | None
    infinite_task: np.ndarray | None


def solve_pencil(
    V: np.ndarray,
    num: Form,
    den: Form,
    zero: int,
    infinite: int,
    warnings: MutableMapping[int, list[Notice]] | list[list[Notice]],
    label: str,
    *,
    directions: bool = True,
    vanish_tol: float = 1e-6,
    span: float = 1e-13,
    ill_conditioned: float = 1e-8,
) -> Solution:
    """Eigenvalues of ``num(x) = lambda den(x)`` on ``span V`` (b, ambient, m), for a stack.

    ``zero`` and ``infinite`` are the dimensions of the kernels of ``num`` and ``den`` on the
    space, known from the rank decisions; they are imposed, not re-decided. A singular
    denominator is handled by swapping the pencil (``den x = mu num x``, ``lambda = 1/mu``).

    Warnings (:class:`~manipcli.notices.Notice`, about the index ``label``) are appended to
    ``warnings[i]`` for point ``i`` when an eigenvalue imposed as zero
    (infinite) is above ``vanish_tol`` times the largest (below ``1/vanish_tol`` times the
    smallest), when the finite eigenvalues span more than ``1/span`` (the smallest are then at
    the level of round-off), and when the definite form's condition number times the machine
    epsilon exceeds ``ill_conditioned``.
    """
    b, _, m = V.shape
    d_task, d_joint = num.M.shape[1], den.M.shape[1]
    if m == 0:
        empty = np.zeros((b, 0, d_task)) if directions else None
        return Solution(np.zeros((b, 0)), empty, np.zeros((b, 0, d_joint)) if directions else None, empty)
    if zero and infinite:
        raise AnalysisError(f"{label}: both forms are singular on the quotient space")
    An = num.M @ V
    Ad = den.M @ V
    A = _T(An) @ An
    D = _T(Ad) @ Ad
    A = 0.5 * (A + _T(A))
    D = 0.5 * (D + _T(D))
    eps = np.finfo(float).eps
    task_form = num
    if infinite == 0:
        lam, X, cond = sym_pencil(A, D, vectors=directions)  # ascending; X^T D X = I
        # round-off can leave a positive form's eigenvalue at or below 0: hold it at the
        # round-off floor (the imposed zeros are set below; a warning reports the span)
        lam = np.maximum(lam, eps * np.abs(lam).max(axis=1, keepdims=True, initial=0.0))
        if 0 < zero < m:
            top = lam[:, zero:].max(axis=1)
            for i in np.nonzero(lam[:, zero - 1] > vanish_tol * top)[0].tolist():
                warnings[i].append(Notice("not_zero", index=label, value=float(lam[i, zero - 1]), largest=float(top[i])))
        lam[:, :zero] = 0.0
        lam = lam[:, ::-1]
        if X is not None:
            finite_X, inf_X = X[:, :, ::-1], X[:, :, :0]
    else:
        # den vanishes on a subspace Z of the space (its dimension known: ``infinite``). The
        # finite eigenvalues are those of num minimised over Z, against den, on a complement F
        # of Z, where den is definite: solved as the pencils without infinite eigenvalues are,
        # den whitened. (Swapping the pencil, den x = mu num x, whitens num instead, which is
        # nearly singular near a stretched pose: the smallest eigenvalues then lost all their
        # digits, while the index without the infinite ones kept them.)
        if Ad.shape[1] == m - infinite:
            # den's rows span F (its rank is their number): an orthonormal basis of their span
            # and of its complement Z from a QR decomposition, which is cheaper than the SVD
            right = qr_q(_T(Ad), complete=True)  # (b, m, m): F's basis, then Z's
        else:
            _, _, Vt = np.linalg.svd(Ad, full_matrices=True)
            right = _T(Vt)  # (b, m, m): right singular vectors of den on the space, largest first
        F, Z = V @ right[:, :, : m - infinite], V @ right[:, :, m - infinite :]
        num_f = num.minimised_over(Z, infinite)
        Af, Df = num_f.M @ F, den.M @ F
        A_f, D_f = _T(Af) @ Af, _T(Df) @ Df
        A_f = 0.5 * (A_f + _T(A_f))
        D_f = 0.5 * (D_f + _T(D_f))
        if m > infinite:
            lam, Xf, cond = sym_pencil(A_f, D_f, vectors=directions)  # ascending; Xf^T D_f Xf = I
            lam = np.maximum(lam, eps * np.abs(lam).max(axis=1, keepdims=True, initial=0.0))[:, ::-1]
        else:
            lam, Xf, cond = np.zeros((b, 0)), np.zeros((b, 0, 0)), np.ones(b)
        # the largest den / num on Z: 1 / (an eigenvalue imposed as infinite)
        Nz, Dz = num.M @ Z, den.M @ Z
        mu_z, Xz, _ = sym_pencil(_T(Dz) @ Dz, _T(Nz) @ Nz, vectors=directions)  # Xz^T num Xz = I
        if m > infinite:
            top = 1.0 / lam.min(axis=1)
            for i in np.nonzero(mu_z[:, -1] > vanish_tol * top)[0].tolist():
                warnings[i].append(Notice("not_infinite", index=label, value=float(1 / mu_z[i, -1])))
        if Xf is not None and Xz is not None:  # in the coordinates of V (orthonormal columns)
            finite_X = right[:, :, : m - infinite] @ Xf[:, :, ::-1]
            inf_X = right[:, :, m - infinite :] @ Xz
            task_form = num_f  # an eigenvector is x + z, z minimising num over Z: num_f(x) is its num

    # Finite eigenvalues (not imposed zeros) more than 13 decades below the largest are at the
    # level of round-off: say so rather than print them as numbers.
    free = lam[:, : lam.shape[1] - zero] if zero else lam
    if free.shape[1]:
        big = free.max(axis=1)
        for i in np.nonzero(free.min(axis=1) <= span * big)[0].tolist():
            warnings[i].append(
                Notice(
                    "wide_span", index=label, decades=int(-np.log10(span)),
                    largest=float(big[i]), smallest=float(free[i].min()),
                )
            )
    # the weights' own condition numbers bound the digits too (W = L L^T: cond W = cond(L)^2)
    weights_cond = max(float(np.linalg.cond(f.L_inv_T)) ** 2 if f.L_inv_T.size else 1.0 for f in (num, den))
    cond = np.maximum(cond, weights_cond)
    for i in np.nonzero(cond * eps > ill_conditioned)[0].tolist():
        warnings[i].append(
            Notice("ill_conditioned", index=label, condition=float(cond[i]), digits=max(0, int(-np.log10(cond[i] * eps))))
        )
    if not directions:
        return Solution(lam, None, None, None)
    task = task_form.vectors(V @ finite_X)
    joint = den.vectors(V @ finite_X)
    task[lam == 0.0] = 0.0  # the imposed zeros: no performance, by the rank decisions
    sgn = sign_fix(task, joint)
    task *= sgn[..., None]
    joint *= sgn[..., None]
    inf_task = num.vectors(V @ inf_X)
    inf_task *= sign_fix(inf_task, np.zeros(inf_task.shape[:2] + (0,)))[..., None]
    return Solution(lam, task, joint, inf_task)
