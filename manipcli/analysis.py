"""Mobility and statics subspaces, and the manipulability indices as generalized eigenproblems.

Every index is a ratio of two quadratic forms on a quotient space, so that no result depends on
the choice of bases (``math.md``, "Manipulability as generalized eigenproblems, basis-free").
A form that is minimised over a subspace ``K`` (``min_{k in K} |M (x + k)|^2``) is represented by
the map ``(I - U U^T) M`` with ``U`` an orthonormal basis of ``M K``.

References
----------
A. Bicchi, D. Prattichizzo, "Manipulability of Cooperating Robots with Passive Joints",
ICRA 1998, eqs. (2)-(5), (9)-(10), (12)-(17).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .assembly import Assembly
from .errors import AnalysisError
from .subspaces import Decided, RankDecision, complement, decide, embed, orth, sym_pencil
from .views import WeightSpec

DEFAULT_TOL = 1e-9
WARN_MARGIN = 100.0
#: A generalized eigenproblem whose definite form has ``eps * cond`` above this is reported.
ILL_CONDITIONED = 1e-8
#: Finite eigenvalues of one index spanning more than this ratio are reported.
SPAN = 1e-13

INDEX_NAMES = (
    "kinematic",
    "active_force",
    "passive_force",
    "kinematic_active",
    "kinematic_passive",
    "force_worst_optimized",
)


@dataclass(frozen=True)
class Index:
    """One manipulability index: its eigenvalues and principal directions.

    ``eigenvalues`` holds the finite ones, descending, zeros included (set exactly to 0).
    Row ``k`` of ``task``/``joint`` is the principal direction of ``eigenvalues[k]`` scaled to unit
    effort, so that ``|task[k]|^2_W = eigenvalues[k]`` (the ellipsoid's semi-axis); for the
    ``infinite`` ones, ``infinite_task`` rows have unit performance norm and zero effort.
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


@dataclass
class Group:
    """Points of a stack that share their rank decisions, analysed together (``compact=True``).

    ``idx`` indexes the stack; the other arrays have one row per point of the group.
    """

    idx: np.ndarray  # (k,)
    mobility: dict[str, np.ndarray]  # (k,) int each
    statics: dict[str, int]
    eigenvalues: dict[str, np.ndarray]  # (k, m) per index, descending
    zero: dict[str, int]
    infinite: dict[str, int]
    margins: np.ndarray  # (k,)
    warnings: list[list[str]]


# --- weights ----------------------------------------------------------------------------------


def weight_matrix(spec: WeightSpec | None, size: int, name: str) -> np.ndarray:
    """A weight spec (None, scalar, diagonal list or full matrix) as a ``size x size`` matrix."""
    if spec is None:
        return np.eye(size)
    if isinstance(spec, (int, float)):
        return float(spec) * np.eye(size)
    W = np.array(spec, dtype=float)
    if W.ndim == 1:
        W = np.diag(W)
    if W.shape != (size, size):
        raise AnalysisError(f"weight {name} has shape {W.shape}, expected ({size}, {size})")
    return W


def _chol(W: np.ndarray, name: str) -> np.ndarray:
    if W.size == 0:
        return W
    try:
        return np.linalg.cholesky(0.5 * (W + W.T))
    except np.linalg.LinAlgError:
        raise AnalysisError(f"weight {name} is not positive definite") from None


# --- quadratic forms and pencils --------------------------------------------------------------


def _T(X: np.ndarray) -> np.ndarray:
    return np.swapaxes(X, -1, -2)


@dataclass(frozen=True)
class Form:
    """Stacked quadratic forms ``|M x|^2``; ``L^{-T} M x`` is the physical vector realising it."""

    M: np.ndarray  # shape (b, k, ambient)
    L_inv_T: np.ndarray  # inverse of L^T, W = L L^T, shape (k, k)

    def minimised_over(self, K: np.ndarray, rank: int) -> Form:
        """``min_{k in span K} |M (x + k)|^2``, where ``M K`` is known to have rank ``rank``."""
        U = orth(self.M @ K, rank)
        return Form(self.M - U @ (_T(U) @ self.M), self.L_inv_T)

    def vectors(self, X: np.ndarray) -> np.ndarray:
        """Physical vectors for the ambient columns of ``X`` (b, ambient, c), shape (b, c, k)."""
        return _T(self.L_inv_T @ (self.M @ X))


def _sign_fix(task: np.ndarray, joint: np.ndarray) -> np.ndarray:
    """Signs (b, c) making the largest component of each task vector (b, c, k) positive, or of
    the joint vector where the task vector is zero."""
    def pick(v: np.ndarray) -> np.ndarray:
        if v.shape[-1] == 0:
            return np.zeros(v.shape[:-1])
        k = np.argmax(np.abs(np.round(v, 12)), axis=-1)
        return np.take_along_axis(v, k[..., None], axis=-1)[..., 0]

    t = pick(task)
    j = pick(joint)
    ref = np.where(np.abs(t) > 0, t, j)
    return np.where(ref < 0, -1.0, 1.0)


def solve_pencil(
    V: np.ndarray,
    num: Form,
    den: Form,
    zero: int,
    infinite: int,
    warnings: list[list[str]],
    label: str,
    directions: bool = True,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Eigenvalues of ``num(x) = lambda den(x)`` on ``span V`` (b, ambient, m), for a stack.

    ``zero`` and ``infinite`` are the dimensions of the kernels of ``num`` and ``den`` on the
    space, known from the rank decisions; they are imposed, not re-decided. A singular
    denominator is handled by swapping the pencil (``den x = mu num x``, ``lambda = 1/mu``).
    Returns the finite eigenvalues (b, m - infinite), descending; their task and joint directions
    (b, m - infinite, d), (b, m - infinite, q_a); and the infinite task directions.
    """
    b, _, m = V.shape
    d_task, d_joint = num.M.shape[1], den.M.shape[1]
    if m == 0:
        return (np.zeros((b, 0)), np.zeros((b, 0, d_task)), np.zeros((b, 0, d_joint)), np.zeros((b, 0, d_task)))
    if zero and infinite:
        raise AnalysisError(f"{label}: both forms are singular on the quotient space")
    An = num.M @ V
    Ad = den.M @ V
    A = _T(An) @ An
    D = _T(Ad) @ Ad
    A = 0.5 * (A + _T(A))
    D = 0.5 * (D + _T(D))
    if infinite == 0:
        lam, X, cond = sym_pencil(A, D)  # ascending; X^T D X = I
        # round-off can leave a positive form's eigenvalue at or below 0: hold it at the
        # round-off floor (the imposed zeros are set below; a warning reports the span)
        lam = np.maximum(lam, np.finfo(float).eps * np.abs(lam).max(axis=1, keepdims=True, initial=0.0))
        if 0 < zero < m:
            top = lam[:, zero:].max(axis=1)
            for i in np.nonzero(lam[:, zero - 1] > 1e-6 * top)[0]:
                warnings[i].append(
                    f"{label}: an eigenvalue expected to vanish is {lam[i, zero - 1]:.3g} "
                    f"(largest {top[i]:.3g}); a rank decision is close to the tolerance"
                )
        lam[:, :zero] = 0.0
        lam = lam[:, ::-1]
        finite_X = X[:, :, ::-1]
        inf_X = X[:, :, :0]
    else:
        mu, X, cond = sym_pencil(D, A)  # ascending; X^T A X = I; mu = 1/lambda
        mu = np.maximum(mu, np.finfo(float).eps * np.abs(mu).max(axis=1, keepdims=True, initial=0.0))
        if infinite < m:
            top = mu[:, infinite:].max(axis=1)
            for i in np.nonzero(mu[:, infinite - 1] > 1e-6 * top)[0]:
                warnings[i].append(
                    f"{label}: an eigenvalue expected to be infinite is {1 / mu[i, infinite - 1]:.3g}; "
                    "a rank decision is close to the tolerance"
                )
        inf_X = X[:, :, :infinite]
        fin_mu = mu[:, infinite:]
        with np.errstate(divide="ignore"):
            lam = 1.0 / fin_mu
        finite_X = X[:, :, infinite:] / np.sqrt(fin_mu)[:, None, :]  # rescaled to unit effort
        order = np.argsort(-lam, axis=1, kind="stable")
        lam = np.take_along_axis(lam, order, axis=1)
        finite_X = np.take_along_axis(finite_X, order[:, None, :], axis=2)

    # Finite eigenvalues (not imposed zeros) more than 13 decades below the largest are at the
    # level of round-off: say so rather than print them as numbers.
    free = lam[:, : lam.shape[1] - zero] if zero else lam
    if free.shape[1]:
        big = free.max(axis=1)
        for i in np.nonzero(free.min(axis=1) <= SPAN * big)[0]:
            warnings[i].append(
                f"{label}: its eigenvalues span more than {int(-np.log10(SPAN))} decades (largest "
                f"{big[i]:.3g}, smallest {free[i].min():.3g}): the smallest are at the level of round-off "
                "(identity weights on lengths far from 1 mix units this way; weight the norms)"
            )
    for i in np.nonzero(cond * np.finfo(float).eps > ILL_CONDITIONED)[0]:
        warnings[i].append(
            f"{label}: the eigenproblem is ill-conditioned (condition number {cond[i]:.3g}); its "
            f"eigenvalues may keep only about {max(0, int(-np.log10(cond[i] * np.finfo(float).eps)))} "
            "significant digits (a reference point far from the mechanism, or weights of very "
            "different sizes, can cause this)"
        )
    if not directions:
        return lam, _EMPTY, _EMPTY, _EMPTY
    task = num.vectors(V @ finite_X)
    joint = den.vectors(V @ finite_X)
    task[lam == 0.0] = 0.0  # the imposed zeros: no performance, by the rank decisions
    sgn = _sign_fix(task, joint)
    task *= sgn[..., None]
    joint *= sgn[..., None]
    inf_task = num.vectors(V @ inf_X)
    inf_task *= _sign_fix(inf_task, np.zeros(inf_task.shape[:2] + (0,)))[..., None]
    return lam, task, joint, inf_task


# --- the analysis -----------------------------------------------------------------------------

KINEMATIC_INDICES = ("kinematic", "kinematic_active", "kinematic_passive")
DECISIONS = ("C", "J_a", "J_p", "G^T", "[J_p -G^T]", "J", "[J_a -G^T]")


@dataclass(frozen=True)
class Layout:
    """What the analysis needs to know about the rows and columns of ``J`` and ``G``."""

    planar: bool
    actuated: np.ndarray  # boolean mask over the joints
    prismatic: np.ndarray  # boolean mask over the joints
    n_force_rows: int
    length_scale: float

    @classmethod
    def of(cls, asm: Assembly) -> Layout:
        return cls(asm.planar, asm.actuated, asm.prismatic, asm.n_force_rows, asm.length_scale)


def analyze_assembly(
    asm: Assembly,
    weights: dict[str, WeightSpec | None] | None = None,
    *,
    tol: float = DEFAULT_TOL,
    warn_margin: float = WARN_MARGIN,
) -> Analysis:
    """Mobility and statics dimensions and the six manipulability indices of an assembly.

    Ranks are decided with lengths in units of ``asm.length_scale`` (a change of the file's
    length unit changes no decision); the results are returned in the file's units.

    Parameters
    ----------
    asm : the assembled constraint.
    weights : ``Wu, Wq, Ww, Wtau`` specs (default identity), in the file's units.
    tol : relative tolerance of every rank decision: singular values at or below
        ``tol * max(1, sigma_max(C))`` count as zero, ``C = [J_a  J_p  -G^T]`` made
        dimensionless by the characteristic length.
    warn_margin : a rank decision whose singular values clear the threshold by less than this
        factor produces a warning.
    """
    (result,) = analyze_stack(
        asm.J_a[None], asm.J_p[None], asm.G[None], Layout.of(asm), weights,
        tol=tol, warn_margin=warn_margin, details=True,
    )
    return result


def analyze_stack(
    J_a: np.ndarray,
    J_p: np.ndarray,
    G: np.ndarray,
    layout: Layout,
    weights: dict[str, WeightSpec | None] | None = None,
    *,
    tol: float = DEFAULT_TOL,
    warn_margin: float = WARN_MARGIN,
    details: bool = False,
    directions: bool = True,
    compact: bool = False,
) -> list[Analysis]:
    """:func:`analyze_assembly` for a stack of configurations of one mechanism.

    ``J_a`` (b, t, q_a), ``J_p`` (b, t, q_p) and ``G`` (b, d, t) in the file's units. Points
    are grouped by their rank decisions, and each group is analysed by stacked linear algebra,
    so that every point gets exactly the computation a single analysis would give it.
    ``details`` adds the rank decisions and the bases; ``directions=False`` leaves the
    principal directions empty (faster for sweeps); ``compact=True`` returns the
    :class:`Group` results instead of one :class:`Analysis` per point (no directions).
    """
    if not tol > 0:
        raise AnalysisError(f"the tolerance must be positive, got {tol}")
    weights = weights or {}
    b, t, q_a = J_a.shape
    d = G.shape[1]
    W_u = weight_matrix(weights.get("Wu"), d, "Wu")
    W_q = weight_matrix(weights.get("Wq"), q_a, "Wq")
    W_w = weight_matrix(weights.get("Ww"), d, "Ww")
    W_tau = weight_matrix(weights.get("Wtau"), q_a, "Wtau")

    # Dimensionless variables (lengths in units of ell), chosen so that power is unchanged:
    # u = Du u_nd, q = Dq q_nd, w = Du^-1 w_nd, tau = Dq^-1 tau_nd, t = R t_nd.
    ell = layout.length_scale
    s = 2 if layout.planar else 3
    Du = np.where(np.arange(d) < s, ell, 1.0)
    Dq = np.where(layout.prismatic, ell, 1.0)
    R = np.where(np.arange(t) < layout.n_force_rows, 1.0 / ell, 1.0)
    Dqa, Dqp = Dq[layout.actuated], Dq[~layout.actuated]
    nd = _analyze(
        R[:, None] * J_a * Dqa,
        R[:, None] * J_p * Dqp,
        Du[:, None] * G * R,
        {
            "Wu": Du[:, None] * W_u * Du,
            "Wq": Dqa[:, None] * W_q * Dqa,
            "Ww": W_w / np.outer(Du, Du),
            "Wtau": W_tau / np.outer(Dqa, Dqa),
        },
        tol=tol,
        warn_margin=warn_margin,
        details=details and not compact,
        directions=directions and not compact,
        compact=compact,
    )
    if compact:
        return nd  # type: ignore[return-value]
    Dx = np.concatenate([Dqa, Dqp, Du])
    back = {"N": Dx, "K_a": Dx, "K_u": Dx, "ker_J_a": Dqa, "ker_J_p": Dqp, "ker_G_T": Du}
    for an in nd:
        for name, ix in an.indices.items() if directions else ():
            kin = name in KINEMATIC_INDICES
            ts, js = (Du, Dqa) if kin else (1.0 / Du, 1.0 / Dqa)
            task, joint, inf_task = ix.task * ts, ix.joint * js, ix.infinite_task * ts
            # the sign convention holds in the file's units (scaling can change the largest component)
            sgn = _sign_fix(task[None], joint[None])[0]
            task, joint = task * sgn[:, None], joint * sgn[:, None]
            inf_task = inf_task * _sign_fix(inf_task[None], np.zeros((1, len(inf_task), 0)))[0][:, None]
            an.indices[name] = Index(ix.eigenvalues, ix.zero, ix.infinite, task, joint, inf_task)
        for key, basis in an.bases.items():
            D = back.get(key, R)  # the statics subspaces live in t: t = R t_nd
            an.bases[key] = orth((D[:, None] * basis)[None], basis.shape[1])[0] if basis.size else basis
    return nd


def _analyze(
    J_a: np.ndarray,
    J_p: np.ndarray,
    G: np.ndarray,
    W: dict[str, np.ndarray],
    *,
    tol: float,
    warn_margin: float,
    details: bool,
    directions: bool,
    compact: bool = False,
) -> list[Analysis]:
    """The analysis of dimensionless stacked matrices with weight matrices ``W``."""
    b, t, q_a = J_a.shape
    q_p, d = J_p.shape[2], G.shape[1]
    nx = q_a + q_p + d
    GT = _T(G)
    C = np.concatenate([J_a, J_p, -GT], axis=2)
    dec_C = decide(C, None, "[J_a J_p -G^T]", tol=tol)  # its SVD also gives the scale
    thr = dec_C.threshold
    scale = thr / tol
    decided = [
        dec_C,
        decide(J_a, thr, "J_a", bases=details),  # only its rank is needed unless bases are asked
        decide(J_p, thr, "J_p"),
        decide(GT, thr, "G^T", bases=details),
        decide(np.concatenate([J_p, -GT], axis=2), thr, "[J_p -G^T]"),
        decide(np.concatenate([J_a, J_p], axis=2), thr, "J = [J_a J_p]"),
        # its kernel is needed only where coordinated motions may overlap (see _analyze_group)
        decide(np.concatenate([J_a, -GT], axis=2), thr, "[J_a -G^T]", bases=True if details else "lazy"),
    ]
    ranks = np.stack([dc.rank for dc in decided], axis=1)  # (b, 7)
    margins = np.min(np.stack([dc.margins() for dc in decided], axis=1), axis=1)

    L = {k: _chol(W[k], k) for k in ("Wu", "Wq", "Ww", "Wtau")}
    L_inv_T = {k: np.linalg.inv(v.T) if v.size else v for k, v in L.items()}
    out: list[Analysis | None] = [None] * b
    groups = []
    keys, inverse = np.unique(ranks, axis=0, return_inverse=True)
    for g, key in enumerate(keys):
        idx = np.nonzero(inverse.ravel() == g)[0]
        results = _analyze_group(
            idx, key, decided, J_a[idx], G[idx], L, L_inv_T, nx, q_a, q_p, d, t,
            tol=tol, warn_margin=warn_margin, margins=margins[idx], scale=scale[idx],
            details=details, directions=directions, compact=compact,
        )
        if compact:
            groups.append(results)
            continue
        for i, res in zip(idx, results, strict=True):
            out[i] = res
    return groups if compact else out  # type: ignore[return-value]


def _analyze_group(
    idx, key, decided: list[Decided], J_a, G, L, L_inv_T, nx, q_a, q_p, d, t,
    *, tol, warn_margin, margins, scale, details, directions, compact=False,
) -> list[Analysis] | Group:
    """Every point of ``idx`` shares the ranks ``key``: one stacked computation serves them all."""
    k = len(idx)
    dec_C, dec_Ja, dec_Jp, dec_GT, dec_i, dec_u, dec_au = decided
    rC, rJa, rJp, rGT, ri, ru, rau = (int(r) for r in key)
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

    warnings: list[list[str]] = [[] for _ in range(k)]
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
    if min(base_mobility.values()) < 0 or min(x23, int(overlap.min(initial=0))) < 0:
        for w in warnings:
            w.append(
                "the rank decisions disagree with each other (a negative dimension): the "
                "configuration is within the tolerance of a singularity; try another --tol"
            )
    all_decided = [*decided, dec_ov] if dec_ov is not None else decided
    for dc in all_decided:
        dm = dc.margins()
        dm = dm if len(dm) == k else dm[idx]
        for j in np.nonzero(dm < warn_margin)[0]:
            gi = j if len(dc.rank) == k else idx[j]
            warnings[j].append(
                f"rank of {dc.label} decided as {int(dc.rank[gi])} with margin {dm[j]:.3g} "
                f"(threshold {float(dc.threshold[gi]):.3g}): the result may change with --tol"
            )
    if hyp:
        for w in warnings:
            w.append(
                f"the system is hyperstatic: {hyp} contact force combination(s) load neither the "
                "object nor any joint; they are excluded from the force indices"
            )

    # --- kinematic indices on quotients of N ------------------------------------------------
    eye = np.eye(nx)
    S_a = np.broadcast_to(eye[:q_a], (k, q_a, nx))
    S_u = np.broadcast_to(eye[q_a + q_p :], (k, d, nx))
    K_a = embed(M_i, nx, q_a)  # actuators locked
    K_u = embed(M_u, nx, 0)  # object locked
    speed = Form(L["Wu"].T @ S_u, L_inv_T["Wu"])
    effort = Form(L["Wq"].T @ S_a, L_inv_T["Wq"])
    speed_min = speed.minimised_over(K_a, indet - pf)  # worst case over the indeterminacy
    effort_min = effort.minimised_over(K_u, ku - pf)  # optimal over the redundancy
    V_kin = complement(N, np.concatenate([K_a, K_u], axis=2), indet + ku - pf)
    V_ak = complement(N, K_a, indet)
    V_pk = complement(N, K_u, ku)

    # --- force indices on quotients of T = ker J_p^T ----------------------------------------
    wrench = Form(L["Ww"].T @ G, L_inv_T["Ww"])
    torque = Form(L["Wtau"].T @ (-_T(J_a)), L_inv_T["Wtau"])
    wrench_min = wrench.minimised_over(T_s, dim_Ts - hyp)
    torque_min = torque.minimised_over(T_h, dim_Th - hyp)
    V_act = complement(T, T_s, dim_Ts)
    V_pas = complement(T, T_h, dim_Th)
    V_17 = complement(T, np.concatenate([T_h, T_s], axis=2), dim_Th + dim_Ts - hyp)

    pencils = {
        "kinematic": (V_kin, speed_min, effort_min, 0, 0),
        "active_force": (V_act, wrench_min, torque, dim_Th - hyp, 0),
        "passive_force": (V_pas, wrench, torque_min, 0, dim_Ts - hyp),
        "kinematic_active": (V_ak, speed_min, effort, ku - pf, 0),
        "kinematic_passive": (V_pk, speed, effort_min, 0, indet - pf),
        "force_worst_optimized": (V_17, wrench_min, torque_min, 0, 0),
    }
    solved = {
        name: solve_pencil(V, num, den, zero, inf, warnings, name, directions)
        for name, (V, num, den, zero, inf) in pencils.items()
    }
    if compact:
        mob = {key_: np.full(k, val) for key_, val in base_mobility.items()}
        mob["all_coordinated"] = coord - x21 - x23 + overlap
        mob["actuated_object_coordinated"] = np.full(k, x23)
        mob["coordinated_overlap"] = np.asarray(overlap) + np.zeros(k, dtype=int)
        return Group(
            idx,
            mob,
            dict(statics),
            {name: lam for name, (lam, *_rest) in solved.items()},
            {name: pencils[name][3] for name in solved},
            {name: pencils[name][4] for name in solved},
            margins,
            warnings,
        )
    results = []
    for j in range(k):
        indices = {}
        for name, (lam, task, joint, inf_task) in solved.items():
            zero, inf = pencils[name][3], pencils[name][4]
            if directions:
                indices[name] = Index(lam[j], zero, inf, task[j], joint[j], inf_task[j])
            else:
                indices[name] = Index(lam[j], zero, inf, _EMPTY, _EMPTY, _EMPTY)
        ov = int(overlap[j])
        mobility = {
            **base_mobility,
            "all_coordinated": coord - x21 - x23 + ov,
            "actuated_object_coordinated": x23,
            "coordinated_overlap": ov,
        }
        an = Analysis(float(tol), float(scale[j]), mobility, dict(statics), indices, float(margins[j]), warnings[j])
        if details:
            an.decisions = [dc.decision(idx[j]) for dc in decided]
            if dec_ov is not None:
                an.decisions.append(dec_ov.decision(j))
            an.bases = {
                "N": N[j],
                "K_a": K_a[j],
                "K_u": K_u[j],
                "ker_J_a": ker_Ja[j],
                "ker_J_p": ker_Jp[j],
                "ker_G_T": ker_GT[j],
                "T": T[j],
                "T_h": T_h[j],
                "T_s": T_s[j],
                "ker_G": ker_G[j],
                "hyperstatic": hyper_basis[j],
            }
        results.append(an)
    return results


_EMPTY = np.zeros((0, 0))
