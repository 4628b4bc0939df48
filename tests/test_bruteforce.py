"""The six indices of math.md re-implemented by brute force from the raw ``J_a, J_p, G``.

Nothing from ``manipcli.subspaces`` or ``manipcli.analysis`` is used: the subspaces come from
``scipy.linalg.null_space``, every inner minimisation (worst case over the indeterminacy, optimum
over the redundancy, over structural wrenches, over internal forces) is solved at each point with
``scipy.linalg.lstsq``, and the ratio is then

* maximised and minimised with ``scipy.optimize`` from several random starts, and compared with the
  largest and smallest finite non-zero eigenvalue the package reports (1e-6 relative), and
* turned into Gram matrices by polarisation on a basis of the quotient space (the inner minimum
  of a quadratic form is a quadratic form), whose generalized eigenvalues must match every
  eigenvalue the package reports (1e-8 relative), with the zero and infinite counts.

The mobility and statics dimensions are recomputed from null spaces as well.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize
from numpy.testing import assert_allclose

import manipcli

import mechanisms as M

RCOND = 1e-9  # cut of the null spaces, times max(1, sigma_max) (the mechanisms below are far from singular)


# --- linear algebra, from scratch ------------------------------------------------------------


def ns(A: np.ndarray) -> np.ndarray:
    """Orthonormal basis of ``ker A``, shape (cols, nullity): singular values at or below
    ``RCOND * max(1, sigma_max)`` count as zero, so that a block of an orthonormal basis whose
    entries are all round-off (an actuator that no motion moves) has a kernel."""
    rows, cols = A.shape
    if cols == 0:
        return np.zeros((0, 0))
    if rows == 0 or not np.any(A):
        return np.eye(cols)
    _, s, Vt = scipy.linalg.svd(A)
    rank = int((s > RCOND * max(1.0, s[0])).sum())
    return Vt[rank:].T.conj()


def span(B: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """Orthonormal basis of the column space of ``B``; singular values below ``RCOND * scale``
    (``scale`` is the size of the map that produced ``B`` from orthonormal vectors) are round-off."""
    if B.size == 0:
        return np.zeros((B.shape[0], 0))
    U, s, _ = np.linalg.svd(B, full_matrices=False)
    return U[:, s > RCOND * max(1.0, scale)]


def dim_sum(*bases: np.ndarray) -> int:
    return span(np.hstack(bases)).shape[1]


def min_norm2(x: np.ndarray, K: np.ndarray, L: np.ndarray) -> float:
    """``min_y |L^T (x + K y)|^2`` by least squares (``W = L L^T``, ``K`` orthonormal columns)."""
    b = L.T @ x
    if K.shape[1] == 0:
        return float(b @ b)
    y, *_ = scipy.linalg.lstsq(L.T @ K, -b, check_finite=False)
    r = b + L.T @ (K @ y)
    return float(r @ r)


def norm2(x: np.ndarray, L: np.ndarray) -> float:
    b = L.T @ x
    return float(b @ b)


def chol(W: np.ndarray) -> np.ndarray:
    return np.linalg.cholesky(W) if W.size else W


# --- the six ratios of math.md ---------------------------------------------------------------


class Ratio:
    """One index: ``num(x) / den(x)`` for ``x`` in the span of ``X`` modulo ``span K``, with the
    dimensions of zero and infinite eigenvalues computed from subspaces."""

    def __init__(self, X, K, num, den, zero, infinite):
        self.num, self.den = num, den
        self.zero, self.infinite = zero, infinite
        # quotient X / K as the orthogonal complement of span K in span X
        Kc = span(X.T @ K) if K.shape[1] else np.zeros((X.shape[1], 0))
        self.Q = X @ ns(Kc.T) if Kc.shape[1] else X
        self.m = self.Q.shape[1]

    def grams(self) -> tuple[np.ndarray, np.ndarray]:
        """Gram matrices of both forms on the quotient basis, by polarisation."""
        m, Q = self.m, self.Q
        A, D = np.zeros((m, m)), np.zeros((m, m))
        for F, f in ((A, self.num), (D, self.den)):
            for i in range(m):
                F[i, i] = f(Q[:, i])
            for i in range(m):
                for j in range(i + 1, m):
                    F[i, j] = F[j, i] = 0.5 * (f(Q[:, i] + Q[:, j]) - F[i, i] - F[j, j])
        return A, D


def ratios(J_a, J_p, G, W) -> dict[str, Ratio]:
    """The six indices of math.md on the raw matrices (shapes (t, q_a), (t, q_p), (d, t))."""
    t, q_a = J_a.shape
    q_p = J_p.shape[1]
    L_u, L_q, L_w, L_tau = (chol(W[k]) for k in ("Wu", "Wq", "Ww", "Wtau"))
    scale = max(1.0, np.linalg.norm(np.hstack([J_a, J_p, -G.T]), 2))

    # kinematics: rigid motions n = [qa; qp; u] in N
    N = ns(np.hstack([J_a, J_p, -G.T]))
    qa_of = N[:q_a]
    u_of = N[q_a + q_p :]
    K_a = N @ ns(qa_of)  # actuators locked
    K_u = N @ ns(u_of)  # object locked
    U_a = span(K_a[q_a + q_p :])  # object motions with the actuators locked (indeterminacy)
    Q_u = span(K_u[:q_a])  # actuator motions with the object locked (redundancy)

    def speed(n):
        return norm2(n[q_a + q_p :], L_u)

    def speed_worst(n):
        return min_norm2(n[q_a + q_p :], U_a, L_u)

    def effort(n):
        return norm2(n[:q_a], L_q)

    def effort_best(n):
        return min_norm2(n[:q_a], Q_u, L_q)

    dim_Ka, dim_Ku, dim_sum_k = K_a.shape[1], K_u.shape[1], dim_sum(K_a, K_u)

    # statics: contact forces t in T = ker J_p^T
    T = ns(J_p.T) if q_p else np.eye(t)
    T_s = ns(np.hstack([J_a, J_p]).T)  # structural: no torque
    T_h = ns(np.vstack([J_p.T, G]))  # internal: no wrench
    W_s = span(G @ T_s, scale)  # wrenches of structural forces
    Tau_h = span(J_a.T @ T_h, scale)  # torques of internal forces
    dim_Ts, dim_Th, dim_sum_t = T_s.shape[1], T_h.shape[1], dim_sum(T_h, T_s)

    def wrench(x):
        return norm2(G @ x, L_w)

    def wrench_worst(x):
        return min_norm2(G @ x, W_s, L_w)

    def torque(x):
        return norm2(-J_a.T @ x, L_tau)

    def torque_best(x):
        return min_norm2(-J_a.T @ x, Tau_h, L_tau)

    KaKu = np.hstack([K_a, K_u])
    ThTs = np.hstack([T_h, T_s])
    return {
        "kinematic": Ratio(N, KaKu, speed_worst, effort_best, 0, 0),
        "kinematic_active": Ratio(N, K_a, speed_worst, effort, dim_sum_k - dim_Ka, 0),
        "kinematic_passive": Ratio(N, K_u, speed, effort_best, 0, dim_sum_k - dim_Ku),
        "active_force": Ratio(T, T_s, wrench_worst, torque, dim_sum_t - dim_Ts, 0),
        "passive_force": Ratio(T, T_h, wrench, torque_best, 0, dim_sum_t - dim_Th),
        "force_worst_optimized": Ratio(T, ThTs, wrench_worst, torque_best, 0, 0),
    }


def dimensions(J_a, J_p, G) -> tuple[dict[str, int], dict[str, int]]:
    """math.md's mobility table and interface.md's statics, from null spaces."""
    nul = lambda A: ns(A).shape[1]  # noqa: E731
    dof = nul(np.hstack([J_a, J_p, -G.T]))
    red = nul(J_a)
    indet = nul(np.hstack([J_p, -G.T]))
    pf = nul(J_p)
    of = nul(G.T)
    x21 = nul(np.hstack([J_a, J_p])) - red - pf
    x23 = nul(np.hstack([J_a, -G.T])) - red - of
    coord = dof - red - indet
    # x22: coordinated motions that are not sums of actuator-locked, object-locked and
    # passive-locked ones, dof - dim(K_a + K_u + K_p), all three embedded in (q_a, q_p, u).
    q_a, q_p, d = J_a.shape[1], J_p.shape[1], G.shape[0]
    Ka = ns(np.hstack([J_p, -G.T]))
    Ku = ns(np.hstack([J_a, J_p]))
    Kp = ns(np.hstack([J_a, -G.T]))
    span = np.zeros((q_a + q_p + d, Ka.shape[1] + Ku.shape[1] + Kp.shape[1]))
    span[q_a:, : Ka.shape[1]] = Ka
    span[: q_a + q_p, Ka.shape[1] : Ka.shape[1] + Ku.shape[1]] = Ku
    span[:q_a, Ka.shape[1] + Ku.shape[1] :] = Kp[:q_a]
    span[q_a + q_p :, Ka.shape[1] + Ku.shape[1] :] = Kp[q_a:]
    x22 = dof - (np.linalg.matrix_rank(span, tol=1e-8) if span.size else 0)
    mobility = {
        "dof": dof,
        "redundancy": red,
        "indeterminacy": indet,
        "coordinated": coord,
        "passive_free": pf,
        "object_free": of,
        "passive_object_indeterminate": indet - pf - of,
        "actuated_passive_coordinated": x21,
        "all_coordinated": x22,
        "actuated_object_coordinated": x23,
        "coordinated_overlap": x21 + x22 + x23 - coord,
    }
    J = np.hstack([J_a, J_p])
    statics = {
        "internal_forces": nul(G),
        "equilibrium_internal": nul(np.vstack([J_p.T, G])),
        "structural": nul(J.T),
        "hyperstatic": nul(np.vstack([J.T, G])),
    }
    return mobility, statics


def pencil(A: np.ndarray, D: np.ndarray, zero: int, infinite: int) -> np.ndarray:
    """Finite eigenvalues of ``A x = lambda D x`` (descending), checking the kernel sizes."""
    if infinite == 0:
        lam = scipy.linalg.eigh(A, D, eigvals_only=True)[::-1]
        if zero:
            assert np.all(np.abs(lam[-zero:]) <= 1e-9 * max(1.0, lam[0]))
            lam[-zero:] = 0.0
        assert np.all(lam[: len(lam) - zero] > 1e-9 * max(1.0, lam[0]))
        return lam
    mu = scipy.linalg.eigh(D, A, eigvals_only=True)  # ascending, mu = 1 / lambda
    assert np.all(np.abs(mu[:infinite]) <= 1e-9 * max(1.0, mu[-1]))
    assert np.all(mu[infinite:] > 1e-9 * max(1.0, mu[-1]))
    return np.sort(1.0 / mu[infinite:])[::-1]


def extreme(ratio: Ratio, B: np.ndarray, sign: float, rng, starts: int) -> float:
    """``sign * max_{y} sign * num(B y) / den(B y)`` by BFGS from random starts."""
    if B.shape[1] == 1:
        x = B[:, 0]
        return ratio.num(x) / ratio.den(x)

    def f(y):
        x = B @ (y / np.linalg.norm(y))
        return -sign * ratio.num(x) / ratio.den(x)

    best = np.inf
    for _ in range(starts):
        res = scipy.optimize.minimize(f, rng.normal(size=B.shape[1]), method="BFGS", options={"gtol": 1e-10})
        best = min(best, float(res.fun))
    return -sign * best


def complement_in(F: np.ndarray, Z: np.ndarray) -> np.ndarray:
    """Coordinates of the F-orthogonal complement of ``span Z`` (in quotient coordinates)."""
    if Z.shape[1] == 0:
        return np.eye(F.shape[0])
    return ns((F @ Z).T)


# --- the cases -------------------------------------------------------------------------------


def _weighted(mech, seed):
    mech = M.copy_mech(mech)
    mech["weights"] = M.random_weights(np.random.default_rng(seed), mech)
    return mech


CASES = {
    "fivebar_a": M.fivebar("a"),
    "fivebar_b": M.fivebar("b"),
    "fivebar_c": M.fivebar("c"),
    "fivebar_c_weighted": _weighted(M.fivebar("c"), 1),
    "redundant_4r": _weighted(
        M.planar_arm([1.0, 0.8, 0.6, 0.5], [0.3, 0.5, -0.4, 0.7], offset=(0.3, -0.2)), 2
    ),
    "stewart": M.stewart(),
    "two_finger_points": _weighted(M.two_finger_point_grasp(), 3),
    "two_finger_points_passive_tip": M.two_finger_point_grasp(passive_tip=True),
    "pusher": M.pusher(),
    **{f"random_spatial_{i}": m for i, m in enumerate(M.random_spatial_set(6, seed=0))},
    **{f"random_planar_{i}": m for i, m in enumerate(M.random_planar_set(4, seed=0))},
}


@pytest.fixture(scope="module", params=list(CASES))
def case(request):
    mech = CASES[request.param]
    r = manipcli.analyze(mech)
    A = r.assembly
    W = M.weights_of(mech)
    return request.param, r, ratios(A.J_a, A.J_p, A.G, W), (A.J_a, A.J_p, A.G)


def test_dimensions_match_null_spaces(case):
    name, r, _, (J_a, J_p, G) = case
    mobility, statics = dimensions(J_a, J_p, G)
    assert r.mobility == mobility, name
    assert r.statics == statics, name


def test_dimensions_are_not_negative(case):
    """A dimension is never negative (math.md's all_coordinated = coordinated - x21 - x23 was,
    whenever a coordinated motion is both object-locked and passive-locked modulo the rest)."""
    name, r, _, _ = case
    negative = {k: v for k, v in {**r.mobility, **r.statics}.items() if v < 0}
    assert not negative, f"{name}: negative dimensions {negative}"


def test_zero_and_infinite_counts(case):
    """Counts from subspace dimensions; e.g. active zeros = dim(ker G n ker J_p^T) - hyperstatic."""
    name, r, rat, _ = case
    for index, ratio in rat.items():
        ix = r[index]
        assert (ix.zero, ix.infinite) == (ratio.zero, ratio.infinite), f"{name} {index}"
        assert len(ix.eigenvalues) == ratio.m - ratio.infinite, f"{name} {index}"
    mob, st = r.mobility, r.statics
    assert r["active_force"].zero == st["equilibrium_internal"] - st["hyperstatic"]
    assert r["passive_force"].infinite == st["structural"] - st["hyperstatic"]
    assert r["kinematic_passive"].infinite == mob["indeterminacy"] - mob["passive_free"]
    assert len(r["kinematic"].eigenvalues) == mob["coordinated"] - mob["actuated_passive_coordinated"]
    assert len(r["kinematic"].eigenvalues) == (
        mob["all_coordinated"] + mob["actuated_object_coordinated"] - mob["coordinated_overlap"]
    )


def test_every_eigenvalue_by_polarisation(case):
    name, r, rat, _ = case
    for index, ratio in rat.items():
        if ratio.m == 0:
            assert len(r[index].eigenvalues) == 0
            continue
        A, D = ratio.grams()
        lam = pencil(A, D, ratio.zero, ratio.infinite)
        got = r[index].eigenvalues
        assert_allclose(
            got, lam, rtol=1e-8, atol=1e-10 * max(1.0, lam.max(initial=0)), err_msg=f"{name} {index}"
        )


def test_extremes_by_optimisation(case):
    """max and min of the ratio (inner minimisations by lstsq at every point) over the quotient:
    the largest and the smallest finite non-zero eigenvalue."""
    name, r, rat, _ = case
    rng = np.random.default_rng(0)
    for index, ratio in rat.items():
        got = r[index].eigenvalues
        nonzero = got[got > 0]
        if ratio.m == 0 or nonzero.size == 0:
            continue
        A, D = ratio.grams()
        # the finite non-zero values live off the directions of infinite ratio (den = 0), on
        # their num-orthogonal complement, and off the zero directions (num = 0), on their
        # den-orthogonal complement; there both forms are definite and the ratio is bounded
        inf_dirs = ns(D) if ratio.infinite else np.zeros((ratio.m, 0))
        zero_dirs = ns(A) if ratio.zero else np.zeros((ratio.m, 0))
        assert inf_dirs.shape[1] == ratio.infinite and zero_dirs.shape[1] == ratio.zero
        B = span(complement_in(A, inf_dirs))
        B = B @ span(complement_in(B.T @ D @ B, B.T @ zero_dirs)) if ratio.zero else B
        B = ratio.Q @ B
        assert B.shape[1] == nonzero.size
        hi = extreme(ratio, B, +1.0, rng, starts=4)
        lo = extreme(ratio, B, -1.0, rng, starts=4)
        assert hi == pytest.approx(nonzero[0], rel=1e-6), f"{name} {index} max"
        assert lo == pytest.approx(nonzero[-1], rel=1e-6), f"{name} {index} min"
        # and no point of the whole space beats them
        X = ratio.Q @ rng.normal(size=(ratio.m, 20))
        for x in X.T:
            value = ratio.num(x) / ratio.den(x) if ratio.den(x) > 1e-14 * np.dot(x, x) else np.inf
            if np.isfinite(value) and not ratio.infinite:
                assert value <= nonzero[0] * (1 + 1e-9)
            if not ratio.zero:
                assert value >= nonzero[-1] * (1 - 1e-9)
