"""Mobility and statics subspaces, and the six manipulability indices, on stacks of configurations.

Every index is a ratio of two quadratic forms on a quotient space, so that no result depends on
the choice of bases (``docs/conventions.md``); the pencils are solved in :mod:`manipcli.pencils`.
:func:`analyze_stack` analyses a stack of configurations of one mechanism, grouping the points
that share their rank decisions so that each group is one stacked computation; one
configuration is a stack of one (:func:`analyze_assembly`).

References
----------
A. Bicchi, D. Prattichizzo, "Manipulability of Cooperating Robots with Passive Joints",
ICRA 1998, eqs. (2)-(5), (9)-(10), (12)-(17).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterator
from contextlib import AbstractContextManager
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from . import registry
from .assembly import Assembly
from .defaults import DEFAULT_TOL, MIN_TOL
from .errors import AnalysisError
from .layout import Layout as Layout
from .layout import matrices_layout as matrices_layout
from .layout import moved_reference as moved_reference
from .notices import Notice
from .pencils import Form, Solution, sign_fix, solve_pencil
from .subspaces import Decided, RankDecision, complement, decide, embed, orth

if TYPE_CHECKING:  # pragma: no cover
    from .model import WeightMatrices

WARN_MARGIN = 100.0
"""A rank decision whose singular values clear the threshold by less than this factor is warned of."""

# The indices this module computes, as the registry of analyses lists them (:mod:`manipcli.registry`).
INDEX_NAMES = registry.INDEX_NAMES
KINEMATIC_INDICES = registry.KINEMATIC_INDICES

_EMPTY = np.zeros((0, 0))


class Index(NamedTuple):
    """One manipulability index of one configuration: its eigenvalues and principal directions.

    ``eigenvalues`` holds the finite ones, descending, zeros included (set exactly to 0).
    Row ``k`` of ``task``/``joint`` is the principal direction of ``eigenvalues[k]`` scaled to unit
    effort, so that ``|task[k]|^2_W = eigenvalues[k]`` (the ellipsoid's semi-axis); for the
    ``infinite`` ones, ``infinite_task`` rows have unit performance norm and zero effort.
    Without directions, the three arrays are empty (shape (0, 0)).
    """

    eigenvalues: np.ndarray  # shape (m,)
    zero: int
    infinite: int
    task: np.ndarray  # shape (m, d): object twist or wrench
    joint: np.ndarray  # shape (m, q_a): actuated joint velocity or torque
    infinite_task: np.ndarray  # shape (infinite, d)

    @property
    def semi_axes(self) -> np.ndarray:
        """Ellipsoid semi-axis lengths ``sqrt(eigenvalues)``, shape (m,)."""
        return np.sqrt(self.eigenvalues)


@dataclass
class Analysis:
    """The full result of analysing one configuration.

    ``decisions`` and ``bases`` are filled when details are asked for (a single analysis);
    a sweep keeps only ``margin``, the smallest margin of the rank decisions.
    """

    tol: float
    scale: float
    mobility: dict[str, int]
    statics: dict[str, int]
    indices: dict[str, Index]
    margin: float
    warnings: list[str] = field(default_factory=list)
    decisions: list[RankDecision] = field(default_factory=list)
    bases: dict[str, np.ndarray] = field(default_factory=dict)
    #: Per index, the directions lost at this singular configuration against the regular ones
    #: nearby, ``(to zero, to infinity)`` (:mod:`manipcli.singular`); only the indices that lost some.
    lost: dict[str, tuple[int, int]] = field(default_factory=dict)

    def __getitem__(self, name: str) -> Index:
        """The index ``name`` (``analysis["kinematic"]``), as :class:`~manipcli.result.Result` gives it."""
        return self.indices[name]


class IndexStack(NamedTuple):
    """One index over a group of ``k`` points: eigenvalues (k, m), descending; the number of
    zero and infinite ones (the same for the whole group); directions as in :class:`Index`,
    with a leading axis of ``k``, or ``None`` without directions."""

    eigenvalues: np.ndarray
    zero: int
    infinite: int
    task: np.ndarray | None = None
    joint: np.ndarray | None = None
    infinite_task: np.ndarray | None = None


@dataclass
class RankGroup:
    """The points of a stack that share their rank decisions, analysed together.

    ``idx`` (k,) indexes the stack; every other array has one row per point of the group.
    """

    idx: np.ndarray
    mobility: dict[str, np.ndarray]  # (k,) int each
    statics: dict[str, int]
    indices: dict[str, IndexStack]
    margins: np.ndarray  # (k,)
    scale: np.ndarray  # (k,)
    warnings: list[list[Notice]]
    decisions: list[list[RankDecision]] = field(default_factory=list)  # per point, with details
    bases: dict[str, np.ndarray] = field(default_factory=dict)  # (k, n, m) each, with details
    #: Per index, the directions lost at each point (k,) to zero and to infinity, where some
    #: point of the group lost some (:func:`manipcli.singular.mark_lost`).
    lost: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)

    def lost_counts(self, name: str) -> tuple[np.ndarray | int, np.ndarray | int]:
        """The directions index ``name`` lost at each point, to zero and to infinity (0: none)."""
        return self.lost.get(name, (0, 0))

    def analysis(self, j: int, tol: float) -> Analysis:
        """The :class:`Analysis` of the group's point ``j``."""
        indices = {}
        for name, ix in self.indices.items():
            if ix.task is not None and ix.joint is not None and ix.infinite_task is not None:
                indices[name] = Index(ix.eigenvalues[j], ix.zero, ix.infinite, ix.task[j], ix.joint[j], ix.infinite_task[j])
            else:
                indices[name] = Index(ix.eigenvalues[j], ix.zero, ix.infinite, _EMPTY, _EMPTY, _EMPTY)
        return Analysis(
            tol,
            float(self.scale[j]),
            {key: int(v[j]) for key, v in self.mobility.items()},
            dict(self.statics),
            indices,
            float(self.margins[j]),
            list(self.warnings[j]),
            list(self.decisions[j]) if self.decisions else [],
            {key: basis[j] for key, basis in self.bases.items()},
            {
                name: (int(z[j]), int(i[j]))
                for name, (z, i) in self.lost.items()
                if int(z[j]) or int(i[j])
            },
        )


Group = RankGroup
"""The former name of :class:`RankGroup` (it collided with the command line's ``usage.Group``),
kept for the modules that still import it."""


@dataclass
class StackedAnalysis:
    """The analysis of a stack of ``b`` configurations: item ``i`` is the :class:`Analysis` of
    configuration ``i``; ``groups`` hold the same results as stacked arrays."""

    tol: float
    size: int
    groups: list[RankGroup]

    def __post_init__(self) -> None:
        self._where = np.zeros((self.size, 2), dtype=int)
        for g, group in enumerate(self.groups):
            self._where[group.idx, 0] = g
            self._where[group.idx, 1] = np.arange(len(group.idx))

    def __len__(self) -> int:
        return self.size

    def __getitem__(self, i: int) -> Analysis:
        if not -self.size <= i < self.size:
            raise IndexError(f"configuration {i} of a stack of {self.size}")
        g, j = self._where[i]
        return self.groups[int(g)].analysis(int(j), self.tol)

    def __iter__(self) -> Iterator[Analysis]:
        return (self[i] for i in range(self.size))


_blas: Any = None


def one_blas_thread() -> AbstractContextManager[Any]:
    """A context in which BLAS and LAPACK run on one thread (threadpoolctl).

    The matrices of an analysis are small: a second thread costs more than it saves (a
    16-finger hand analysed in 50 ms with two OpenBLAS threads, 26 ms with one) and competes
    with the worker processes of a sweep, which are how the cores are used.
    """
    global _blas
    if _blas is None:
        from threadpoolctl import ThreadpoolController

        _blas = ThreadpoolController()
    return _blas.limit(limits=1, user_api="blas")


def _chol(W: np.ndarray, name: str) -> np.ndarray:
    if W.size == 0:
        return W
    try:
        return np.linalg.cholesky(0.5 * (W + W.T))
    except np.linalg.LinAlgError:
        raise AnalysisError(f"weight {name} is not positive definite") from None


def _T(X: np.ndarray) -> np.ndarray:
    return np.swapaxes(X, -1, -2)


def analyze_assembly(
    asm: Assembly,
    weights: WeightMatrices | None = None,
    *,
    tol: float = DEFAULT_TOL,
    warn_margin: float = WARN_MARGIN,
) -> Analysis:
    """Mobility and statics dimensions and the six indices of one assembly, with the rank
    decisions and the bases: :func:`analyze_stack` on a stack of one, its ranks decided about
    the mechanism's centroid, its results expressed at the reference point."""
    return analyze_stack(
        asm.J_a[None], asm.J_p[None], asm.G_centre[None], Layout.of(asm), weights,
        offset=(asm.reference_point - asm.centre)[None], tol=tol, warn_margin=warn_margin, details=True,
        pattern=asm.J != 0,
    )[0]


def analyze_stack(
    J_a: np.ndarray,
    J_p: np.ndarray,
    G: np.ndarray,
    layout: Layout,
    weights: WeightMatrices | None = None,
    *,
    offset: np.ndarray | None = None,
    tol: float = DEFAULT_TOL,
    warn_margin: float = WARN_MARGIN,
    details: bool = False,
    directions: bool = True,
    pattern: np.ndarray | None = None,
) -> StackedAnalysis:
    """Mobility and statics dimensions and the six manipulability indices of a stack.

    Ranks are decided with lengths in units of ``layout.length_scale`` (a change of the file's
    length unit changes no decision); the results are returned in the file's units. Points
    are grouped by their rank decisions, and each group is analysed by stacked linear algebra,
    so that every point gets exactly the computation a single analysis would give it.

    Parameters
    ----------
    J_a, J_p, G : shape (b, t, q_a), (b, t, q_p), (b, d, t), in the file's units; ``G`` is
        written about an internal point ``c`` of the mechanism (its centroid), on which every
        rank is decided, so that no decision depends on where the reference point is.
    layout : rows and columns of the matrices, and the mechanism's length.
    weights : ``W_u, W_q, W_w, W_tau`` in the file's units, at the reference point ``p``
        (default identity).
    offset : ``p - c``, shape (3,) or (b, 3) (default 0): the twists, wrenches, eigenvalues
        and bases are those of the object at ``p``.
    tol : relative tolerance of every rank decision: singular values at or below
        ``tol * max(1, sigma_max(C))`` count as zero, ``C = [J_a  J_p  -G^T]`` made
        dimensionless by the characteristic length.
    warn_margin : a rank decision whose singular values clear the threshold by less than this
        factor produces a warning.
    details : also keep the rank decisions and the bases of the subspaces.
    directions : compute the principal directions (a sweep does without).
    pattern : shape (t, q), over the joints in the order of ``layout.actuated``: where ``J``
        may be non-zero at every point of the stack (:func:`manipcli.assembly.structural_pattern`);
        the rank decisions of ``J_a``, ``J_p`` and ``J`` are then made block by block where it
        makes them block diagonal (:func:`manipcli.subspaces.decide`), the same decisions for less.
    """
    if not MIN_TOL <= tol < 1:
        raise AnalysisError(f"the tolerance must be at least {MIN_TOL:.3g} (the machine precision) and below 1, got {tol:g}")
    b, t, q_a = J_a.shape
    d = G.shape[1]
    if weights is None:
        W_u, W_q, W_w, W_tau = np.eye(d), np.eye(q_a), np.eye(d), np.eye(q_a)
    else:
        W_u, W_q, W_w, W_tau = weights.W_u, weights.W_q, weights.W_w, weights.W_tau
    for name, W, size in (("Wu", W_u, d), ("Wq", W_q, q_a), ("Ww", W_w, d), ("Wtau", W_tau, q_a)):
        if W.shape != (size, size):
            raise AnalysisError(f"weight {name} has shape {W.shape}, expected ({size}, {size})")

    # Dimensionless variables (lengths in units of ell), chosen so that power is unchanged:
    # u = Du u_nd, q = Dq q_nd, w = Du^-1 w_nd, tau = Dq^-1 tau_nd, t = R t_nd.
    ell = layout.length_scale
    Du, Dq, R = layout.dimensionless(d, t)
    Dqa, Dqp = Dq[layout.actuated], Dq[~layout.actuated]
    r = np.zeros((b, 3)) if offset is None else np.broadcast_to(np.asarray(offset, dtype=float), (b, 3))
    A_nd, B_nd = moved_reference(r / ell, layout.planar)  # in the dimensionless variables
    with one_blas_thread():
        groups = _analyze(
            R[:, None] * J_a * Dqa,
            R[:, None] * J_p * Dqp,
            Du[:, None] * G * R,
            {
                "Wu": Du[:, None] * W_u * Du,
                "Wq": Dqa[:, None] * W_q * Dqa,
                "Ww": W_w / np.outer(Du, Du),
                "Wtau": W_tau / np.outer(Dqa, Dqa),
            },
            A_nd,
            B_nd,
            tol=tol,
            warn_margin=warn_margin,
            details=details,
            directions=directions,
            pattern=None if pattern is None else np.asarray(pattern, dtype=bool),
            actuated=layout.actuated,
        )
    Dx = np.concatenate([Dqa, Dqp, Du])
    back = {"N": Dx, "K_a": Dx, "K_u": Dx, "ker_J_a": Dqa, "ker_J_p": Dqp, "ker_G_T": Du}
    for g in groups:
        if directions:
            for name, ix in g.indices.items():
                assert ix.task is not None and ix.joint is not None and ix.infinite_task is not None
                kin = name in KINEMATIC_INDICES
                ts, js = (Du, Dqa) if kin else (1.0 / Du, 1.0 / Dqa)
                task, joint, inf_task = ix.task * ts, ix.joint * js, ix.infinite_task * ts
                # the sign convention holds in the file's units (scaling can change the largest component)
                sgn = sign_fix(task, joint)
                task, joint = task * sgn[..., None], joint * sgn[..., None]
                inf_task = inf_task * sign_fix(inf_task, np.zeros(inf_task.shape[:2] + (0,)))[..., None]
                g.indices[name] = IndexStack(ix.eigenvalues, ix.zero, ix.infinite, task, joint, inf_task)
        for key, basis in g.bases.items():
            if not basis.size:
                continue
            if key in ("N", "K_a", "K_u"):  # [q_a; q_p; u]: the twist moved to p
                basis = np.concatenate([basis[:, : q_a + Dqp.size], A_nd[g.idx] @ basis[:, q_a + Dqp.size :]], axis=1)
            elif key == "ker_G_T":
                basis = A_nd[g.idx] @ basis
            D = back.get(key, R)  # the statics subspaces live in t: t = R t_nd
            g.bases[key] = orth(D[:, None] * basis, basis.shape[2])
    return StackedAnalysis(float(tol), b, groups)


def _analyze(
    J_a: np.ndarray,
    J_p: np.ndarray,
    G: np.ndarray,
    W: dict[str, np.ndarray],
    A: np.ndarray,
    B: np.ndarray,
    *,
    tol: float,
    warn_margin: float,
    details: bool,
    directions: bool,
    pattern: np.ndarray | None = None,
    actuated: np.ndarray | None = None,
) -> list[RankGroup]:
    """The analysis of dimensionless stacked matrices with weight matrices ``W`` (at the
    reference point), by group; ``A`` and ``B`` move twists and wrenches to it; ``pattern``
    (t, q): where ``J`` may be non-zero, over the joints, ``actuated`` their mask."""
    GT = _T(G)
    C = np.concatenate([J_a, J_p, -GT], axis=2)
    dec_C = decide(C, None, "[J_a J_p -G^T]", tol=tol)  # its SVD also gives the scale
    thr = dec_C.threshold
    scale = thr / tol
    P_a = P_p = P_u = None
    if pattern is not None and actuated is not None and pattern.shape == (J_a.shape[1], len(actuated)):
        P_a, P_p = pattern[:, actuated], pattern[:, ~actuated]
        P_u = np.concatenate([P_a, P_p], axis=1)
    dec_Ja, dec_GT = decide(J_a, thr, "J_a", pattern=P_a), decide(GT, thr, "G^T")
    dec_Jp = decide(J_p, thr, "J_p", pattern=P_p)
    # Without passive (actuated) joints, the three pairs are matrices decided above, with an
    # empty block beside them (-G^T has the singular values of G^T): their decisions are those.
    if not J_p.shape[2]:
        dec_i = replace(dec_GT, label="[J_p -G^T]", M=-GT, svd=None)
        dec_u = replace(dec_Ja, label="J = [J_a J_p]")
        dec_au = replace(dec_C, label="[J_a -G^T]")
    elif not J_a.shape[2]:
        dec_i = replace(dec_C, label="[J_p -G^T]")
        dec_u = replace(dec_Jp, label="J = [J_a J_p]")
        dec_au = replace(dec_GT, label="[J_a -G^T]", M=-GT, svd=None)
    else:
        dec_i = decide(np.concatenate([J_p, -GT], axis=2), thr, "[J_p -G^T]")
        dec_u = decide(np.concatenate([J_a, J_p], axis=2), thr, "J = [J_a J_p]", pattern=P_u)
        dec_au = decide(np.concatenate([J_a, -GT], axis=2), thr, "[J_a -G^T]")
    decided = [dec_C, dec_Ja, dec_Jp, dec_GT, dec_i, dec_u, dec_au]
    ranks = np.stack([dc.rank for dc in decided], axis=1)  # (b, 7)
    margins = np.min(np.stack([dc.margins() for dc in decided], axis=1), axis=1)

    L = {k: _chol(W[k], k) for k in ("Wu", "Wq", "Ww", "Wtau")}
    L_inv_T = {k: np.linalg.inv(v.T) if v.size else v for k, v in L.items()}
    # one integer per combination of ranks (each is at most the matrices' size), grouped by a 1-D unique
    base = 1 + max(C.shape[1], C.shape[2])
    code = ranks @ (base ** np.arange(ranks.shape[1], dtype=np.int64))
    if len(code) and (code == code[0]).all():  # the usual case: one group
        codes, inverse = code[:1], np.zeros(len(code), dtype=int)
    else:
        codes, inverse = np.unique(code, return_inverse=True)
    stack = _Stack(decided, J_a, G, A, B, L, L_inv_T, margins, scale, tol, warn_margin, details, directions)
    groups = []
    for g in range(len(codes)):
        idx = np.nonzero(inverse == g)[0]
        groups.append(_analyze_group(stack, idx, tuple(int(r) for r in ranks[idx[0]])))
    return groups


class _Stack(NamedTuple):
    """What every group of a stack is analysed from: the seven rank decisions (in the order of
    :func:`_analyze`), the dimensionless ``J_a`` and ``G``, the maps ``A_ref``, ``B_ref`` of twists
    and wrenches to the reference point, the weights' Cholesky factors ``L`` and their
    ``L^{-T}``, and per point the smallest margin of the decisions and the constraint's scale
    (arrays over the whole stack, a group takes its rows); and the options."""

    decided: list[Decided]
    J_a: np.ndarray
    G: np.ndarray
    A_ref: np.ndarray
    B_ref: np.ndarray
    L: dict[str, np.ndarray]
    L_inv_T: dict[str, np.ndarray]
    margins: np.ndarray
    scale: np.ndarray
    tol: float
    warn_margin: float
    details: bool
    directions: bool


class Pencil(NamedTuple):
    """One index's eigenproblem: ``num(x) = lambda den(x)`` on ``span space``, with ``zero`` and
    ``infinite`` eigenvalues known from the rank decisions (:func:`manipcli.pencils.solve_pencil`)."""

    space: np.ndarray
    num: Form
    den: Form
    zero: int
    infinite: int


NEAR_SINGULAR = 1e-4
"""A configuration is taken to be near a singularity when a rank decision keeps a singular value
below this fraction of its matrix's scale (lengths in units of the mechanism's size, so that the
file's units and weights do not enter): the pencils' Gram matrices are then conditioned worse
than 1e8, which is where their warnings start."""


class _Near(NamedTuple):
    """The rank decision of a point that kept its smallest singular value, relative to scale."""

    relative: float  # the kept singular value over the matrix's scale
    label: str
    kept: float
    threshold: float


class _Nearest(NamedTuple):
    """For each point of a group, the rank decision nearest to dropping a rank, as arrays:
    ``relative`` (k,) its kept singular value over the matrix's scale (inf: no decision kept
    one), ``which`` (k,) its position among the decisions, ``kept`` and ``threshold`` (k,)."""

    relative: np.ndarray
    which: np.ndarray
    kept: np.ndarray
    threshold: np.ndarray
    labels: tuple[str, ...]

    def at(self, j: int) -> _Near | None:
        """The nearest decision of point ``j`` (None: none kept a singular value)."""
        if not np.isfinite(self.relative[j]):
            return None
        return _Near(float(self.relative[j]), self.labels[int(self.which[j])], float(self.kept[j]), float(self.threshold[j]))


def _nearest_singularity(decided: list[Decided], idx: np.ndarray, k: int, tol: float) -> _Nearest:
    """For each of the ``k`` points, the decision nearest to dropping a rank: the smallest
    kept singular value relative to its threshold, the first decision on a tie."""
    rels, kepts, thrs, labels = [], [], [], []
    for dc in decided:
        if dc.s.shape[1] == 0:
            continue
        rows = np.arange(k) if len(dc.rank) == k else idx
        r = dc.rank[rows]
        kept = np.where(r > 0, dc.s[rows, np.maximum(r - 1, 0)], np.inf)
        thr = dc.threshold[rows]
        rel = kept * tol / thr
        rels.append(np.where(np.isfinite(rel), rel, np.inf))
        kepts.append(kept)
        thrs.append(thr)
        labels.append(dc.label)
    if not rels:
        inf = np.full(k, np.inf)
        return _Nearest(inf, np.zeros(k, dtype=int), inf, inf, ())
    rel_all = np.stack(rels)  # (decisions, k)
    which = np.argmin(rel_all, axis=0)  # the first of equal ones
    cols = np.arange(k)
    return _Nearest(rel_all[which, cols], which, np.stack(kepts)[which, cols], np.stack(thrs)[which, cols], tuple(labels))


def _one_cause(near: _Near | None, said: list[Notice], margins: dict[str, Notice], point: list[Notice]) -> list[Notice]:
    """The warnings of a point's eigenproblems (``said``, each about its index), or, when the
    configuration is near a singularity (:data:`NEAR_SINGULAR`), one warning that names that
    cause with the singular value that shows it, in place of them; the margin warning of the same
    decision (moved out of the point's warnings ``point``) opens it. Identity weights are then
    not the cause."""
    if near is None or near.relative >= NEAR_SINGULAR:
        return said
    names = list(dict.fromkeys(w.about for w in said))
    decision = margins.get(near.label)
    if decision is not None and decision in point:  # one warning about that decision
        point.remove(decision)
    else:
        decision = None
    return [
        Notice(
            "near_singularity", decision=decision, matrix=near.label, kept=near.kept,
            relative=near.relative, threshold=near.threshold, indices=tuple(names),
        )
    ]


def _join(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """The columns of two stacks of bases side by side (one of them itself when the other has none)."""
    if not B.shape[2]:
        return A
    if not A.shape[2]:
        return B
    return np.concatenate([A, B], axis=2)


def _analyze_group(stack: _Stack, idx: np.ndarray, key: tuple[int, ...]) -> RankGroup:
    """Every point of ``idx`` (of ``stack``) shares the ranks ``key``: one stacked computation
    serves them all."""
    decided, L, L_inv_T = stack.decided, stack.L, stack.L_inv_T
    tol, details, directions = stack.tol, stack.details, stack.directions
    J_a, G, A_ref, B_ref = stack.J_a[idx], stack.G[idx], stack.A_ref[idx], stack.B_ref[idx]
    margins, scale = stack.margins[idx], stack.scale[idx]
    k = len(idx)
    q_a, d = J_a.shape[2], G.shape[1]
    dec_C, dec_Ja, dec_Jp, dec_GT, dec_i, dec_u, dec_au = decided
    rC, rJa, rJp, rGT, ri, ru, rau = key
    q_p = dec_Jp.cols
    nx = q_a + q_p + d
    N = dec_C.ker(idx, rC)
    hyper_basis = dec_C.coker(idx, rC)
    ker_Jp, T = dec_Jp.ker(idx, rJp), dec_Jp.coker(idx, rJp)
    if details:
        ker_Ja = dec_Ja.ker(idx, rJa)
        ker_GT, ker_G = dec_GT.ker(idx, rGT), dec_GT.coker(idx, rGT)
    else:  # placeholders of the right sizes: only their dimensions are used
        ker_Ja = np.zeros((k, 0, dec_Ja.cols - rJa))
        ker_GT, ker_G = np.zeros((k, 0, dec_GT.cols - rGT)), np.zeros((k, 0, dec_GT.rows - rGT))
    M_i, T_h = dec_i.ker(idx, ri), dec_i.coker(idx, ri)
    M_u, T_s = dec_u.ker(idx, ru), dec_u.coker(idx, ru)
    dof, red, pf, of = N.shape[2], ker_Ja.shape[2], ker_Jp.shape[2], ker_GT.shape[2]
    indet, ku, kau = M_i.shape[2], M_u.shape[2], dec_au.cols - rau
    coord = dof - red - indet
    x21 = ku - red - pf
    x23 = kau - red - of
    # The images of K_u (object locked) and K_p (passive joints locked) among the coordinated
    # motions N / (K_a + ker J_a) may intersect; the paper's block form (5) assumes they do not.
    # In actuated-joint space they are A = S_a K_u and B = S_a K_p, both containing ker J_a;
    # dim(A n B) counts the vanishing sines of the principal angles between them (orthonormal
    # bases, so the threshold is tol itself).
    A = orth(M_u[:, :q_a], ku - pf)
    B = orth(dec_au.ker(idx, rau)[:, :q_a], kau - of) if A.shape[2] and kau - of > 0 else np.zeros((k, q_a, 0))
    overlap = np.zeros(k, dtype=int)
    dec_ov = None
    if A.shape[2] and B.shape[2]:
        dec_ov = decide(B - A @ (_T(A) @ B), np.full(k, tol), "S_a K_p against S_a K_u (sines)")
        overlap = B.shape[2] - dec_ov.rank - red
        margins = np.fmin(margins, dec_ov.margins())
    hyp = hyper_basis.shape[2]
    dim_Th, dim_Ts = T_h.shape[2], T_s.shape[2]
    statics = {"internal_forces": ker_G.shape[2], "equilibrium_internal": dim_Th, "structural": dim_Ts, "hyperstatic": hyp}

    base_mobility = {
        "dof": dof,
        "redundancy": red,
        "indeterminacy": indet,
        "coordinated": coord,
        "passive_free": pf,
        "object_free": of,
        "passive_object_indeterminate": indet - pf - of,
        "actuated_passive_coordinated": x21,
    }
    negative = min(base_mobility.values()) < 0 or min(x23, int(overlap.min(initial=0))) < 0
    all_decided = [*decided, dec_ov] if dec_ov is not None else decided
    warnings, margin_said = _rank_warnings(all_decided, idx, stack.warn_margin, negative, hyp)
    near = _nearest_singularity(all_decided, idx, k, tol)

    # --- kinematic indices on quotients of N ------------------------------------------------
    K_a = embed(M_i, nx, q_a)  # actuators locked
    K_u = embed(M_u, nx, 0)  # object locked
    # the norms are those at the reference point: u_p = A_ref u, w_p = B_ref w
    # (the selectors S_u, S_a of u and q_a in [q_a; q_p; u] as placements, not products)
    speed_M = np.zeros((k, d, nx))
    speed_M[:, :, q_a + q_p :] = L["Wu"].T @ A_ref  # L_u^T A_ref S_u
    effort_M = np.zeros((q_a, nx))
    effort_M[:, :q_a] = L["Wq"].T  # L_q^T S_a, the same at every point
    speed = Form(speed_M, L_inv_T["Wu"])
    effort = Form(np.broadcast_to(effort_M, (k, q_a, nx)), L_inv_T["Wq"])
    speed_min = speed.minimised_over(K_a, indet - pf)  # worst case over the indeterminacy
    effort_min = effort.minimised_over(K_u, ku - pf)  # optimal over the redundancy
    # K_a n K_u is the passive-free motions (dimension pf): where the object locked adds no
    # motion beyond them (ku = pf), K_u lies in K_a and N / (K_a + K_u) is N / K_a; where the
    # actuators locked add none (indet = pf), K_a lies in K_u. The quotients are then the same
    # array, and the pencils on them, equal by these dimensions, are solved once.
    V_ak = complement(N, K_a, indet)
    V_pk = V_ak if ku == pf == indet else complement(N, K_u, ku)
    V_kin = V_ak if ku == pf else V_pk if indet == pf else complement(N, _join(K_a, K_u), indet + ku - pf)

    # --- force indices on quotients of T = ker J_p^T ----------------------------------------
    wrench = Form(L["Ww"].T @ (B_ref @ G), L_inv_T["Ww"])
    torque = Form(L["Wtau"].T @ (-_T(J_a)), L_inv_T["Wtau"])
    wrench_min = wrench.minimised_over(T_s, dim_Ts - hyp)
    torque_min = torque.minimised_over(T_h, dim_Th - hyp)
    # T_h n T_s is the hyperstatic forces (dimension hyp): where T_h is no more (dim T_h = hyp)
    # it lies in T_s, T / (T_h + T_s) is T / T_s and eq. (17) is the active force index (its
    # torque minimised over nothing); where T_s is no more, eq. (17) is the passive one.
    V_act = complement(T, T_s, dim_Ts)
    V_pas = V_act if dim_Th == hyp == dim_Ts else complement(T, T_h, dim_Th)
    V_17 = V_act if dim_Th == hyp else V_pas if dim_Ts == hyp else complement(T, _join(T_h, T_s), dim_Th + dim_Ts - hyp)

    pencils = {
        # eq. (9): min over K_a of |u|_Wu^2 / min over K_u of |q_a|_Wq^2 on N / (K_a + K_u)
        "kinematic": Pencil(V_kin, speed_min, effort_min, 0, 0),
        # eqs. (14)-(15): min over T_s of |w|_Ww^2 / |tau_a|_Wtau^2 on T / T_s
        "active_force": Pencil(V_act, wrench_min, torque, dim_Th - hyp, 0),
        # eq. (16): |w|_Ww^2 / min over T_h of |tau_a|_Wtau^2 on T / T_h
        "passive_force": Pencil(V_pas, wrench, torque_min, 0, dim_Ts - hyp),
        # section 4.3, R_ak: no optimisation over the redundancy, on N / K_a
        "kinematic_active": Pencil(V_ak, speed_min, effort, ku - pf, 0),
        # section 4.3, R_pk: no worst case over the indeterminacy, on N / K_u
        "kinematic_passive": Pencil(V_pk, speed, effort_min, 0, indet - pf),
        # eq. (17): both minimisations, on T / (T_h + T_s)
        "force_worst_optimized": Pencil(V_17, wrench_min, torque_min, 0, 0),
    }
    solved, pencil_said = _solve_pencils(pencils, directions)
    for i, pairs in pencil_said.items():
        warnings[i].extend(_one_cause(near.at(i), pairs, margin_said.get(i, {}), warnings[i]))
    mobility = {key_: np.full(k, val) for key_, val in base_mobility.items()}
    mobility["all_coordinated"] = coord - x21 - x23 + overlap + np.zeros(k, dtype=int)
    mobility["actuated_object_coordinated"] = np.full(k, x23)
    mobility["coordinated_overlap"] = np.asarray(overlap) + np.zeros(k, dtype=int)
    group = RankGroup(
        idx,
        mobility,
        statics,
        {
            name: IndexStack(sol.eigenvalues, pencils[name].zero, pencils[name].infinite, sol.task, sol.joint, sol.infinite_task)
            for name, sol in solved.items()
        },
        margins,
        scale,
        warnings,
    )
    if details:
        group.decisions = [
            [dc.decision(int(i)) for dc in decided] + ([dec_ov.decision(j)] if dec_ov is not None else [])
            for j, i in enumerate(idx)
        ]
        group.bases = {
            "N": N,
            "K_a": K_a,
            "K_u": K_u,
            "ker_J_a": ker_Ja,
            "ker_J_p": ker_Jp,
            "ker_G_T": ker_GT,
            "T": T,
            "T_h": T_h,
            "T_s": T_s,
            "ker_G": ker_G,
            "hyperstatic": hyper_basis,
        }
    return group


def _rank_warnings(
    decided: list[Decided], idx: np.ndarray, warn_margin: float, negative: bool, hyperstatic: int
) -> tuple[list[list[Notice]], dict[int, dict[str, Notice]]]:
    """The warnings of each point of a group about its rank decisions: a negative dimension
    (only numerical trouble), each decision whose margin is below ``warn_margin``, and the
    hyperstatic internal forces; and, per point, the margin warning of each decision (by its
    label), which the eigenproblems' warnings may name as their cause."""
    k = len(idx)
    warnings: list[list[Notice]] = [[] for _ in range(k)]
    if negative:
        for w in warnings:
            w.append(Notice("negative_dimension"))
    margin_said: dict[int, dict[str, Notice]] = defaultdict(dict)  # point -> decision label -> its warning
    for dc in decided:
        dm = dc.margins()
        dm = dm if len(dm) == k else dm[idx]
        for j in np.nonzero(dm < warn_margin)[0]:
            gi = j if len(dc.rank) == k else idx[j]
            notice = Notice(
                "rank_margin", matrix=dc.label, rank=int(dc.rank[gi]), margin=float(dm[j]), threshold=float(dc.threshold[gi])
            )
            warnings[j].append(notice)
            margin_said[int(j)][dc.label] = notice
    if hyperstatic:
        for w in warnings:
            w.append(Notice("hyperstatic", count=hyperstatic))
    return warnings, margin_said


def _solve_pencils(
    pencils: dict[str, Pencil], directions: bool
) -> tuple[dict[str, Solution], dict[int, list[Notice]]]:
    """Each index's :class:`Pencil` solved, and each point's warnings about them. Indices that
    are the same pencil (no redundancy, no indeterminacy, ...: the same arrays) are solved once;
    their warnings are the first one's, said of each."""
    solved: dict[str, Solution] = {}
    done: dict[tuple[int, ...], tuple[str, dict[int, list[Notice]]]] = {}
    pencil_said: dict[int, list[Notice]] = defaultdict(list)  # point -> its eigenproblems' warnings
    for name, (V, num, den, zero, inf) in pencils.items():
        key = (id(V), id(num.M), id(num.L_inv_T), id(den.M), id(den.L_inv_T), zero, inf)
        if key in done:
            first, said = done[key]
            solved[name] = solved[first]
        else:
            said = defaultdict(list)  # point -> its warnings about this pencil
            solved[name] = solve_pencil(V, num, den, zero, inf, said, name, directions=directions)
            done[key] = (name, said)
        for i, notices in said.items():
            pencil_said[i].extend(w.renamed(name) for w in notices)
    return solved, pencil_said
