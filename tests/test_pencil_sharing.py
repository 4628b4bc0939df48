"""Indices whose quotient spaces coincide share one eigenproblem: checked against the indices
computed from their definitions, with scipy's null spaces and its generalized eigensolver, on
random mechanisms where the spaces coincide and where they do not."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from manipcli import analyze_matrices


def _ortho(X: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """An orthonormal basis of the columns of X, singular values below 1e-9 scale dropped (a
    column that is round-off, such as G of a hyperstatic force, spans nothing)."""
    if not X.shape[1]:
        return X
    U, sv, _ = np.linalg.svd(X, full_matrices=False)
    return U[:, sv > 1e-9 * scale]


def _quotient(V: np.ndarray, K: np.ndarray) -> np.ndarray:
    """An orthonormal basis of the complement of span K inside span V (K in span V)."""
    if not K.shape[1]:
        return V
    C = V.T @ _ortho(K)
    return V @ sla.null_space(C.T)


def _minimised(M: np.ndarray, K: np.ndarray) -> np.ndarray:
    """The map x -> M x projected off M K: |.|^2 of it is min over k in K of |M (x + k)|^2."""
    if not K.shape[1]:
        return M
    U = _ortho(M @ K, max(1.0, float(np.linalg.norm(M, 2))))
    return M - U @ (U.T @ M)


def _finite(num: np.ndarray, den: np.ndarray, V: np.ndarray) -> np.ndarray:
    """The finite eigenvalues of |num x|^2 = lambda |den x|^2 on span V, descending: where den
    vanishes (on Z, the infinite ones), the finite ones are those of num minimised over Z
    against den on a complement of Z."""
    if not V.shape[1]:
        return np.zeros(0)
    Z = V @ sla.null_space(den @ V, rcond=1e-9)
    F = _quotient(V, Z)
    An, Ad = _minimised(num, Z) @ F, den @ F
    lam = sla.eigh(An.T @ An, Ad.T @ Ad, eigvals_only=True)
    return np.sort(np.where(np.abs(lam) < 1e-9 * max(1.0, np.abs(lam).max(initial=0.0)), 0.0, lam))[::-1]


def _definitions(J_a: np.ndarray, J_p: np.ndarray, G: np.ndarray) -> dict[str, np.ndarray]:
    """The finite eigenvalues of the six indices from their definitions (math.md), identity weights."""
    q_a, q_p, d = J_a.shape[1], J_p.shape[1], G.shape[0]
    nx = q_a + q_p + d
    S_a, S_u = np.eye(nx)[:q_a], np.eye(nx)[q_a + q_p :]
    N = sla.null_space(np.hstack([J_a, J_p, -G.T]))
    K_a = N @ sla.null_space(S_a @ N)  # actuators locked
    K_u = N @ sla.null_space(S_u @ N)  # object locked
    T = sla.null_space(J_p.T)
    T_h = T @ sla.null_space(G @ T)
    T_s = T @ sla.null_space(J_a.T @ T)
    speed_min, effort_min = _minimised(S_u, K_a), _minimised(S_a, K_u)
    wrench, torque = G, -J_a.T
    wrench_min, torque_min = _minimised(wrench, T_s), _minimised(torque, T_h)
    return {
        "kinematic": _finite(speed_min, effort_min, _quotient(N, np.hstack([K_a, K_u]))),
        "kinematic_active": _finite(speed_min, S_a, _quotient(N, K_a)),
        "kinematic_passive": _finite(S_u, effort_min, _quotient(N, K_u)),
        "active_force": _finite(wrench_min, torque, _quotient(T, T_s)),
        "passive_force": _finite(wrench, torque_min, _quotient(T, T_h)),
        "force_worst_optimized": _finite(wrench_min, torque_min, _quotient(T, np.hstack([T_h, T_s]))),
    }


def _random(rng: np.random.Generator, t: int, q_a: int, q_p: int, d: int, spin: int = 0, hyper: int = 0):
    J_a, J_p, G = rng.standard_normal((t, q_a)), rng.standard_normal((t, q_p)), rng.standard_normal((d, t))
    if spin:  # passive joints that move nothing: a kernel of J_p inside K_a and K_u
        J_p[:, -spin:] = J_p[:, :spin] @ rng.standard_normal((spin, spin))
    if hyper:  # contact forces in ker J^T n ker G: hyperstatic
        H = np.linalg.qr(rng.standard_normal((t, hyper)))[0]
        P = np.eye(t) - H @ H.T
        J_a, J_p, G = P @ J_a, P @ J_p, G @ P
    return J_a, J_p, G


# (t, q_a, q_p, d, spin, hyper): dim T = t - q_p (J_p of full rank); without spins or hyperstatic
# forces, dim T_h = dim T - d, dim T_s = dim T - q_a where positive
CASES = {
    "T_h in T_s (the five-bar's sizes): eq. (17) is the active force index": (6, 2, 3, 3, 0, 0),
    "T_s in T_h: eq. (17) is the passive force index": (6, 5, 1, 3, 0, 0),
    "T_h and T_s both non-zero: three force pencils": (6, 3, 2, 3, 0, 0),
    "T_h = T_s = 0: one force pencil": (6, 3, 3, 3, 0, 0),
    "hyperstatic: T_h = T_s = the hyperstatic forces": (6, 2, 3, 3, 0, 1),
    "passive spins (K_a n K_u = ker J_p): one kinematic pencil": (6, 2, 4, 3, 1, 0),
    "redundant actuators: K_u beyond K_a": (3, 3, 1, 3, 0, 0),
    "indeterminate object: K_a beyond K_u": (3, 1, 3, 3, 0, 0),
}


@pytest.mark.parametrize("case", list(CASES))
def test_every_index_equals_its_definition_where_pencils_are_shared_and_where_not(case):
    rng = np.random.default_rng(len(case))
    seen = 0
    for _ in range(20):
        J_a, J_p, G = _random(rng, *CASES[case])
        an = analyze_matrices(J_a, J_p, G)
        want = _definitions(J_a, J_p, G)
        for name, lam in want.items():
            got = an[name].eigenvalues
            assert got.shape == lam.shape, (name, got, lam)
            scale = max(1.0, float(np.abs(lam).max(initial=0.0)))
            assert np.allclose(got, lam, rtol=1e-7, atol=1e-9 * scale), (name, got, lam)
        seen += 1
    assert seen == 20


def test_the_shared_pencils_are_those_the_dimensions_make_equal():
    """Where the dimensions make two quotients equal, the indices are the same eigenvalues
    (one array); where they do not, they differ."""
    rng = np.random.default_rng(3)
    J_a, J_p, G = _random(rng, *CASES["T_h in T_s (the five-bar's sizes): eq. (17) is the active force index"])
    an = analyze_matrices(J_a, J_p, G)
    assert an.statics["equilibrium_internal"] == an.statics["hyperstatic"] == 0
    assert np.array_equal(an["force_worst_optimized"].eigenvalues, an["active_force"].eigenvalues)
    J_a, J_p, G = _random(rng, *CASES["T_s in T_h: eq. (17) is the passive force index"])
    an = analyze_matrices(J_a, J_p, G)
    assert an.statics["structural"] == 0 < an.statics["equilibrium_internal"]
    assert np.array_equal(an["force_worst_optimized"].eigenvalues, an["passive_force"].eigenvalues)
    J_a, J_p, G = _random(rng, *CASES["T_h and T_s both non-zero: three force pencils"])
    an = analyze_matrices(J_a, J_p, G)
    hyp = an.statics["hyperstatic"]
    assert an.statics["equilibrium_internal"] > hyp and an.statics["structural"] > hyp  # no shortcut
    assert an["passive_force"].infinite == an.statics["structural"] - hyp > 0
    assert an["active_force"].zero == an.statics["equilibrium_internal"] - hyp > 0
