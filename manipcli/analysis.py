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
import scipy.linalg

from .assembly import Assembly
from .errors import AnalysisError
from .model import WeightSpec
from .subspaces import RankDecision, complement, decide, embed, orth

DEFAULT_TOL = 1e-9
WARN_MARGIN = 100.0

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
    """The full result of analysing one configuration."""

    assembly: Assembly
    tol: float
    scale: float
    decisions: list[RankDecision]
    mobility: dict[str, int]
    statics: dict[str, int]
    indices: dict[str, Index]
    bases: dict[str, np.ndarray]
    warnings: list[str] = field(default_factory=list)

    @property
    def margin(self) -> float:
        return min((d.margin for d in self.decisions), default=float("inf"))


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


@dataclass(frozen=True)
class Form:
    """The quadratic form ``|M x|^2``; ``L^{-T} M x`` is the physical vector that realises it."""

    M: np.ndarray  # shape (k, ambient)
    L: np.ndarray  # Cholesky factor of the weight, W = L L^T, shape (k, k)

    def minimised_over(self, K: np.ndarray, rank: int) -> Form:
        """``min_{k in span K} |M (x + k)|^2``, where ``M K`` is known to have rank ``rank``."""
        U = orth(self.M @ K, rank)
        return Form(self.M - U @ (U.T @ self.M), self.L)

    def vectors(self, X: np.ndarray) -> np.ndarray:
        """Physical vectors for the ambient columns of ``X``, one per row, shape (cols, k)."""
        if self.L.size == 0:
            return np.zeros((X.shape[1], 0))
        return scipy.linalg.solve_triangular(self.L.T, self.M @ X, lower=False).T


def _sign_fix(task: np.ndarray, joint: np.ndarray) -> float:
    """+1 or -1 so that the largest component of the task vector (or, if it is 0, of the joint
    vector) is positive."""
    ref = task if task.size and np.abs(task).max() > 1e-12 * max(1.0, np.abs(joint).max(initial=0)) else joint
    if ref.size == 0:
        return 1.0
    k = int(np.argmax(np.abs(np.round(ref, 12))))
    return -1.0 if ref[k] < 0 else 1.0


def solve_pencil(
    V: np.ndarray, num: Form, den: Form, zero: int, infinite: int, warnings: list[str], label: str
) -> Index:
    """Eigenvalues of ``num(x) = lambda den(x)`` for ``x`` in ``span V`` (orthonormal columns).

    ``zero`` and ``infinite`` are the dimensions of the kernels of ``num`` and ``den`` on the
    space, known from the rank decisions; they are imposed, not re-decided. A singular
    denominator is handled by swapping the pencil (``den x = mu num x``, ``lambda = 1/mu``).
    """
    m = V.shape[1]
    d_task = num.M.shape[0]
    d_joint = den.M.shape[0]
    if m == 0:
        empty = np.zeros(0)
        return Index(empty, 0, 0, np.zeros((0, d_task)), np.zeros((0, d_joint)), np.zeros((0, d_task)))
    An = num.M @ V
    Ad = den.M @ V
    A = An.T @ An
    D = Ad.T @ Ad
    A = 0.5 * (A + A.T)
    D = 0.5 * (D + D.T)
    if zero and infinite:
        raise AnalysisError(f"{label}: both forms are singular on the quotient space")
    try:
        if infinite == 0:
            lam, X = scipy.linalg.eigh(A, D)  # ascending; X^T D X = I
            lam = np.maximum(lam, 0.0)
            top = float(lam[zero:].max()) if zero < m else 0.0
            if 0 < zero < m and lam[zero - 1] > 1e-6 * top:
                warnings.append(
                    f"{label}: an eigenvalue expected to vanish is {lam[zero - 1]:.3g} "
                    f"(largest {top:.3g}); a rank decision is close to the tolerance"
                )
            lam[:zero] = 0.0
            order = np.arange(m)[::-1]
            finite_X = X[:, order]
            lam = lam[order]
            inf_X = np.zeros((m, 0))
        else:
            mu, X = scipy.linalg.eigh(D, A)  # ascending; X^T A X = I; mu = 1/lambda
            mu = np.maximum(mu, 0.0)
            top = float(mu[infinite:].max()) if infinite < m else 0.0
            if infinite < m and mu[infinite - 1] > 1e-6 * top:
                warnings.append(
                    f"{label}: an eigenvalue expected to be infinite is {1 / mu[infinite - 1]:.3g}; "
                    "a rank decision is close to the tolerance"
                )
            inf_X = X[:, :infinite]
            fin_mu = mu[infinite:]
            finite_X = X[:, infinite:] / np.sqrt(fin_mu)  # rescale to unit effort
            lam = 1.0 / fin_mu
            order = np.argsort(-lam, kind="stable")
            lam, finite_X = lam[order], finite_X[:, order]
    except (np.linalg.LinAlgError, scipy.linalg.LinAlgError) as exc:
        raise AnalysisError(f"{label}: the eigenproblem failed ({exc})") from None

    task = num.vectors(V @ finite_X)
    joint = den.vectors(V @ finite_X)
    task[lam == 0.0] = 0.0  # the imposed zeros: no performance, by the rank decisions
    for k in range(task.shape[0]):
        sgn = _sign_fix(task[k], joint[k])
        task[k] *= sgn
        joint[k] *= sgn
    inf_task = num.vectors(V @ inf_X)
    for k in range(inf_task.shape[0]):
        inf_task[k] *= _sign_fix(inf_task[k], np.zeros(0))
    return Index(lam, zero, infinite, task, joint, inf_task)


# --- the analysis -----------------------------------------------------------------------------


KINEMATIC_INDICES = ("kinematic", "kinematic_active", "kinematic_passive")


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
    if not tol > 0:
        raise AnalysisError(f"the tolerance must be positive, got {tol}")
    weights = weights or {}
    d, q_a = asm.d, int(asm.actuated.sum())
    W_u = weight_matrix(weights.get("Wu"), d, "Wu")
    W_q = weight_matrix(weights.get("Wq"), q_a, "Wq")
    W_w = weight_matrix(weights.get("Ww"), d, "Ww")
    W_tau = weight_matrix(weights.get("Wtau"), q_a, "Wtau")

    # Dimensionless variables (lengths in units of ell), chosen so that power is unchanged:
    # u = Du u_nd, q = Dq q_nd, w = Du^-1 w_nd, tau = Dq^-1 tau_nd, t = R t_nd.
    ell = asm.length_scale
    s = 2 if asm.planar else 3
    Du = np.where(np.arange(d) < s, ell, 1.0)
    Dq = np.where(asm.prismatic, ell, 1.0)
    R = np.where(np.arange(asm.t) < asm.n_force_rows, 1.0 / ell, 1.0)
    Dqa, Dqp = Dq[asm.actuated], Dq[~asm.actuated]
    J_a = R[:, None] * asm.J_a * Dqa
    J_p = R[:, None] * asm.J_p * Dqp
    G = Du[:, None] * asm.G * R
    scale, decisions, mobility, statics, indices, bases, warnings = _analyze(
        J_a,
        J_p,
        G,
        Du[:, None] * W_u * Du,
        Dqa[:, None] * W_q * Dqa,
        W_w / np.outer(Du, Du),
        W_tau / np.outer(Dqa, Dqa),
        tol=tol,
        warn_margin=warn_margin,
    )

    for name, ix in indices.items():
        task_scale = Du if name in KINEMATIC_INDICES else 1.0 / Du
        joint_scale = Dqa if name in KINEMATIC_INDICES else 1.0 / Dqa
        indices[name] = Index(
            ix.eigenvalues,
            ix.zero,
            ix.infinite,
            ix.task * task_scale,
            ix.joint * joint_scale,
            ix.infinite_task * task_scale,
        )
    Dx = np.concatenate([Dqa, Dqp, Du])
    back = {"N": Dx, "K_a": Dx, "K_u": Dx, "ker_J_a": Dqa, "ker_J_p": Dqp, "ker_G_T": Du}
    for key, basis in bases.items():
        D = back.get(key, R)  # the statics subspaces live in t: t = R t_nd
        bases[key] = orth(D[:, None] * basis, basis.shape[1]) if basis.size else basis
    return Analysis(asm, tol, scale, decisions, mobility, statics, indices, bases, warnings)


def _analyze(J_a, J_p, G, W_u, W_q, W_w, W_tau, *, tol: float, warn_margin: float):
    """The analysis on given matrices and weight matrices (see :func:`analyze_assembly`)."""
    q_a, q_p, d = J_a.shape[1], J_p.shape[1], G.shape[0]
    nx = q_a + q_p + d
    C = np.hstack([J_a, J_p, -G.T])
    scale = max(1.0, float(np.linalg.norm(C, 2))) if C.size else 1.0
    thr = tol * scale

    N, hyper_basis, dec_C = decide(C, thr, "[J_a J_p -G^T]")
    ker_Ja, _, dec_Ja = decide(J_a, thr, "J_a")
    ker_Jp, T, dec_Jp = decide(J_p, thr, "J_p")
    ker_GT, ker_G, dec_GT = decide(G.T, thr, "G^T")
    M_i, T_h, dec_i = decide(np.hstack([J_p, -G.T]), thr, "[J_p -G^T]")
    M_u, T_s, dec_u = decide(np.hstack([J_a, J_p]), thr, "J = [J_a J_p]")
    M_au, _, dec_au = decide(np.hstack([J_a, -G.T]), thr, "[J_a -G^T]")
    decisions = [dec_C, dec_Ja, dec_Jp, dec_GT, dec_i, dec_u, dec_au]

    dof = N.shape[1]
    red = ker_Ja.shape[1]
    pf = ker_Jp.shape[1]
    of = ker_GT.shape[1]
    indet = M_i.shape[1]
    ku = M_u.shape[1]  # dim ker [J_a J_p]
    kau = M_au.shape[1]
    coord = dof - red - indet
    x21 = ku - red - pf
    x23 = kau - red - of
    # The images of K_u (object locked) and K_p (passive joints locked) among the coordinated
    # motions N / (K_a + ker J_a) may intersect; the paper's block form (5) assumes they do not.
    # In actuated-joint space they are A = S_a K_u and B = S_a K_p, both containing ker J_a.
    # dim(A n B) counts the sines of the principal angles between them that vanish; the
    # sines are dimensionless (orthonormal bases), so the threshold is tol itself.
    A = orth(M_u[:q_a], ku - pf)
    B = orth(M_au[:q_a], kau - of)
    overlap = 0
    if A.shape[1] and B.shape[1]:
        _, _, dec_ov = decide(B - A @ (A.T @ B), tol, "S_a K_p against S_a K_u (sines)")
        overlap = B.shape[1] - dec_ov.rank - red
        decisions.append(dec_ov)
    mobility = {
        "dof": dof,
        "redundancy": red,
        "indeterminacy": indet,
        "coordinated": coord,
        "passive_free": pf,
        "object_free": of,
        "passive_object_indeterminate": indet - pf - of,
        "actuated_passive_coordinated": x21,
        "all_coordinated": coord - x21 - x23 + overlap,
        "actuated_object_coordinated": x23,
        "coordinated_overlap": overlap,
    }
    hyp = hyper_basis.shape[1]
    dim_Th, dim_Ts = T_h.shape[1], T_s.shape[1]
    statics = {
        "internal_forces": ker_G.shape[1],
        "equilibrium_internal": dim_Th,
        "structural": dim_Ts,
        "hyperstatic": hyp,
    }

    warnings: list[str] = []
    if min(mobility.values()) < 0 or min(statics.values()) < 0:
        warnings.append(
            "the rank decisions disagree with each other (a negative dimension): the configuration "
            "is within the tolerance of a singularity; try another --tol"
        )
    for dec in decisions:
        if dec.margin < warn_margin:
            warnings.append(
                f"rank of {dec.label} decided as {dec.rank} with margin {dec.margin:.3g} "
                f"(threshold {dec.threshold:.3g}): the result may change with --tol"
            )
    if hyp:
        warnings.append(
            f"the system is hyperstatic: {hyp} contact force combination(s) load neither the object "
            "nor any joint; they are excluded from the force indices"
        )

    # --- kinematic indices on quotients of N ------------------------------------------------
    L_u, L_q, L_w, L_tau = _chol(W_u, "Wu"), _chol(W_q, "Wq"), _chol(W_w, "Ww"), _chol(W_tau, "Wtau")

    S_a = np.eye(nx)[:q_a]
    S_u = np.eye(nx)[q_a + q_p :]
    K_a = embed(M_i, nx, q_a)  # actuators locked
    K_u = embed(M_u, nx, 0)  # object locked
    speed = Form(L_u.T @ S_u, L_u)
    effort = Form(L_q.T @ S_a, L_q)
    speed_min = speed.minimised_over(K_a, indet - pf)  # worst case over the indeterminacy
    effort_min = effort.minimised_over(K_u, ku - pf)  # optimal over the redundancy
    V_kin = complement(N, np.hstack([K_a, K_u]), indet + ku - pf)
    V_ak = complement(N, K_a, indet)
    V_pk = complement(N, K_u, ku)

    # --- force indices on quotients of T = ker J_p^T ----------------------------------------
    wrench = Form(L_w.T @ G, L_w)
    torque = Form(L_tau.T @ (-J_a.T), L_tau)
    wrench_min = wrench.minimised_over(T_s, dim_Ts - hyp)
    torque_min = torque.minimised_over(T_h, dim_Th - hyp)
    V_act = complement(T, T_s, dim_Ts)
    V_pas = complement(T, T_h, dim_Th)
    V_17 = complement(T, np.hstack([T_h, T_s]), dim_Th + dim_Ts - hyp)

    indices = {
        "kinematic": solve_pencil(V_kin, speed_min, effort_min, 0, 0, warnings, "kinematic"),
        "active_force": solve_pencil(
            V_act, wrench_min, torque, dim_Th - hyp, 0, warnings, "active_force"
        ),
        "passive_force": solve_pencil(
            V_pas, wrench, torque_min, 0, dim_Ts - hyp, warnings, "passive_force"
        ),
        "kinematic_active": solve_pencil(
            V_ak, speed_min, effort, ku - pf, 0, warnings, "kinematic_active"
        ),
        "kinematic_passive": solve_pencil(
            V_pk, speed, effort_min, 0, indet - pf, warnings, "kinematic_passive"
        ),
        "force_worst_optimized": solve_pencil(
            V_17, wrench_min, torque_min, 0, 0, warnings, "force_worst_optimized"
        ),
    }
    bases = {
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
    return scale, decisions, mobility, statics, indices, bases, warnings
