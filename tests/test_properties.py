"""Properties of the analysis over hundreds of random mechanisms.

:func:`mechanisms.random_mechanism_set` draws :data:`N_MECHANISMS` valid mechanisms, planar and
spatial, with every contact type, both DH conventions, prismatic and revolute joints, random
actuation (sometimes every joint, sometimes a single one), sometimes a limb of the ground (no
joints: hyperstatic systems), and random SPD, diagonal, scalar or no weights. On each:

* every reported basis is orthonormal, has the reported dimension, and is annihilated by the
  blocks of ``[J_a J_p -G^T]`` that define it;
* the dimensions add up (the mobility table, rank-nullity of ``C``, ``G`` and ``J``, the number of
  eigenvalues, zero and infinite ones of every index);
* every eigenvalue of every index agrees with the Gram matrices built by polarisation, and the
  largest and the smallest finite non-zero one with a brute-force optimisation of its ratio
  (``tests/test_bruteforce.py``, whose inner minimisations are solved by least squares at every
  point);
* every dimension and eigenvalue is invariant under a rigid motion of the world, a reordering of
  the limbs (hence of the joints' order in ``q``) and the contacts with every name changed, and a
  change of DH convention (``tests/test_invariance.py``);
* the relations of math.md: the non-zero active, finite passive and eq. (17) eigenvalues coincide;
  so do the finite non-zero eigenvalues of ``kinematic``, ``kinematic_active`` and
  ``kinematic_passive``; and with ``Ww = Wu^-1``, ``Wtau = Wq^-1`` eq. (17) is the reciprocal of
  eq. (9).

Comparisons of eigenvalues are skipped, and counted, where a rank decision has a margin under
:data:`ROBUST_MARGIN` (the dimensions may then legitimately differ between two descriptions).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize
from numpy.testing import assert_allclose

import manipcli

import mechanisms as M
import test_bruteforce as BF
import test_invariance as INV

N_MECHANISMS = 240
SEED = 20
ROBUST_MARGIN = 1e4
RTOL = 1e-7

MECHANISMS = M.random_mechanism_set(N_MECHANISMS, seed=SEED)
IDS = [f"{i:03d}-{m['name'].split('-')[1]}" for i, m in enumerate(MECHANISMS)]


@functools.cache
def result(i: int):
    return manipcli.analyze(MECHANISMS[i])


def robust(r) -> bool:
    return r.analysis.margin >= ROBUST_MARGIN


def assert_same_eigenvalues(got: np.ndarray, want: np.ndarray, label: str, *, rtol: float = RTOL) -> None:
    assert got.shape == want.shape, f"{label}: {got} vs {want}"
    top = max(float(np.max(want, initial=0.0)), float(np.max(got, initial=0.0)))
    assert_allclose(got, want, rtol=rtol, atol=1e-12 * top, err_msg=label)


# --- the set itself ---------------------------------------------------------------------------


def test_the_set_is_large_and_varied():
    assert len(MECHANISMS) >= 200
    kinds = {(bool(m.get("planar")), c["type"]) for m in MECHANISMS for c in m["contacts"]}
    assert kinds == {(p, k) for p in (False, True) for k in M.CONTACT_TYPES}
    joints = {(bool(m.get("planar")), j["type"], j["actuated"]) for m in MECHANISMS for lb in m["limbs"] for j in lb["joints"]}
    assert joints == {(p, t, a) for p in (False, True) for t in ("revolute", "prismatic") for a in (False, True)}
    results = [result(i) for i in range(N_MECHANISMS)]
    assert sum(r.statics["hyperstatic"] > 0 for r in results) >= 10
    assert sum(int(r.assembly.actuated.all()) for r in results) >= 10  # no passive joint
    assert sum(r.mobility["redundancy"] > 0 for r in results) >= 10
    assert sum(r.mobility["indeterminacy"] > 0 for r in results) >= 10
    assert sum(r.mobility["coordinated_overlap"] > 0 for r in results) >= 1
    assert sum(len(r["kinematic"].eigenvalues) > 0 for r in results) >= 100
    # and most decisions are far from the tolerance, so that the comparisons below do happen
    assert sum(robust(r) for r in results) >= 0.9 * N_MECHANISMS


# --- bases and dimensions ---------------------------------------------------------------------


def _zero(A: np.ndarray, scale: float, label: str) -> None:
    if A.size:
        assert float(np.abs(A).max()) <= 1e-9 * max(1.0, scale), f"{label}: {np.abs(A).max():.3g}"


@pytest.mark.parametrize("i", range(N_MECHANISMS), ids=IDS)
def test_bases_are_the_null_spaces(i):
    r = result(i)
    A = r.assembly
    J_a, J_p, G = A.J_a, A.J_p, A.G
    q_a, q_p, d = J_a.shape[1], J_p.shape[1], A.d
    C = np.hstack([J_a, J_p, -G.T])
    J = np.hstack([J_a, J_p])
    size = float(np.linalg.norm(C, 2)) if C.size else 1.0
    B = r.analysis.bases
    mob, st = r.mobility, r.statics
    dims = {
        "N": mob["dof"],
        "K_a": mob["indeterminacy"],
        "ker_J_a": mob["redundancy"],
        "ker_J_p": mob["passive_free"],
        "ker_G_T": mob["object_free"],
        "T": A.t - (q_p - mob["passive_free"]),
        "T_h": st["equilibrium_internal"],
        "T_s": st["structural"],
        "ker_G": st["internal_forces"],
        "hyperstatic": st["hyperstatic"],
    }
    for key, dim in dims.items():
        assert B[key].shape[1] == dim, f"{key}: {B[key].shape} for dimension {dim}"
    for key, basis in B.items():
        k = basis.shape[1]
        assert_allclose(basis.T @ basis, np.eye(k), atol=1e-10, err_msg=f"{key} is not orthonormal")
    for key in ("N", "K_a", "K_u"):
        _zero(C @ B[key], size, f"C {key}")
    _zero(B["K_a"][:q_a], 1.0, "the actuators of K_a")
    _zero(B["K_u"][q_a + q_p :], 1.0, "the object of K_u")
    _zero(J_a @ B["ker_J_a"], size, "J_a ker J_a")
    _zero(J_p @ B["ker_J_p"], size, "J_p ker J_p")
    _zero(G.T @ B["ker_G_T"], size, "G^T ker G^T")
    _zero(J_p.T @ B["T"], size, "J_p^T T")
    _zero(J_p.T @ B["T_h"], size, "J_p^T T_h")
    _zero(G @ B["T_h"], size, "G T_h")
    _zero(J.T @ B["T_s"], size, "J^T T_s")
    _zero(G @ B["ker_G"], size, "G ker G")
    _zero(J.T @ B["hyperstatic"], size, "J^T hyperstatic")
    _zero(G @ B["hyperstatic"], size, "G hyperstatic")
    assert B["N"].shape[0] == q_a + q_p + d


def _rank(A: np.ndarray) -> int:
    if A.size == 0:
        return 0
    s = np.linalg.svd(A, compute_uv=False)
    return int(np.sum(s > 1e-9 * max(1.0, s[0])))


@pytest.mark.parametrize("i", range(N_MECHANISMS), ids=IDS)
def test_dimensions_add_up(i):
    r = result(i)
    A = r.assembly
    mob, st = r.mobility, r.statics
    assert min(mob.values()) >= 0 and min(st.values()) >= 0, (mob, st)
    q_a, q_p, d, t = A.J_a.shape[1], A.J_p.shape[1], A.d, A.t
    assert mob["dof"] == mob["redundancy"] + mob["indeterminacy"] + mob["coordinated"]
    assert mob["indeterminacy"] == mob["passive_free"] + mob["object_free"] + mob["passive_object_indeterminate"]
    assert mob["coordinated"] == (
        mob["actuated_passive_coordinated"]
        + mob["all_coordinated"]
        + mob["actuated_object_coordinated"]
        - mob["coordinated_overlap"]
    )
    assert st["hyperstatic"] <= min(st["internal_forces"], st["structural"], st["equilibrium_internal"])
    if robust(r):  # rank-nullity, with an independent rank
        C = np.hstack([A.J_a, A.J_p, -A.G.T])
        assert mob["dof"] == q_a + q_p + d - _rank(C)
        assert st["internal_forces"] == t - _rank(A.G)
        assert st["structural"] == t - _rank(A.J)
        assert st["hyperstatic"] == t - _rank(C)
    dim_T = t - (q_p - mob["passive_free"])
    ku = mob["redundancy"] + mob["passive_free"] + mob["actuated_passive_coordinated"]  # dim K_u
    Th, Ts, hyp = st["equilibrium_internal"], st["structural"], st["hyperstatic"]
    expected = {  # index: (number of finite eigenvalues, zero, infinite)
        "kinematic": (mob["coordinated"] - mob["actuated_passive_coordinated"], 0, 0),
        "kinematic_active": (mob["dof"] - mob["indeterminacy"], ku - mob["passive_free"], 0),
        "kinematic_passive": (
            mob["dof"] - ku - (mob["indeterminacy"] - mob["passive_free"]),
            0,
            mob["indeterminacy"] - mob["passive_free"],
        ),
        "active_force": (dim_T - Ts, Th - hyp, 0),
        "passive_force": (dim_T - Th - (Ts - hyp), 0, Ts - hyp),
        "force_worst_optimized": (dim_T - Th - Ts + hyp, 0, 0),
    }
    for name, (n, zero, infinite) in expected.items():
        ix = r[name]
        assert (len(ix.eigenvalues), ix.zero, ix.infinite) == (n, zero, infinite), name
        assert np.all(ix.eigenvalues[: n - zero] > 0) and np.all(ix.eigenvalues[n - zero :] == 0), name
    # statics and kinematics are dual: as many force as kinematic eigenvalues
    assert len(r["force_worst_optimized"].eigenvalues) == len(r["kinematic"].eigenvalues)


# --- against brute-force optimisation -----------------------------------------------------------


def null_space(A: np.ndarray) -> np.ndarray:
    """``ker A`` with singular values up to ``BF.RCOND * max(1, sigma_max)`` dropped.

    ``BF.ns`` cuts relative to ``sigma_max`` alone, so a block that is pure round-off (the object
    part of the motions of a mechanism whose object cannot move, entries of 1e-16) comes out of
    full rank there; the floor of 1 is the convention of ``BF.span`` and of the package.
    """
    rows, cols = A.shape
    if cols == 0 or rows == 0:
        return np.eye(cols)
    _, s, Vt = np.linalg.svd(A, full_matrices=True)
    rank = int(np.sum(s > BF.RCOND * max(1.0, s[0])))
    return Vt[rank:].T.copy()


def extreme(ratio, basis: np.ndarray, sign: float, starts: list[np.ndarray]) -> float:
    """``sign * max sign * num / den`` over ``span basis`` by BFGS from each start (``BF.extreme``
    with given starts: BFGS on a ratio of quadratic forms sometimes stops short of the optimum, so
    one start is the extreme eigenvector of the brute-force Gram matrices, which the optimiser
    can only improve on, and the others are random)."""
    if basis.shape[1] == 1:
        x = basis[:, 0]
        return ratio.num(x) / ratio.den(x)

    def f(y):
        x = basis @ (y / np.linalg.norm(y))
        return -sign * ratio.num(x) / ratio.den(x)

    best = min(float(scipy.optimize.minimize(f, y0, method="BFGS", options={"gtol": 1e-10}).fun) for y0 in starts)
    return -sign * best


@pytest.mark.parametrize("i", range(N_MECHANISMS), ids=IDS)
def test_extremes_agree_with_brute_force(i, monkeypatch):
    """Every index: its Gram matrices by polarisation give every eigenvalue, and its ratio,
    maximised and minimised by BFGS from random starts (inner minima by least squares at every
    point), the largest and the smallest finite non-zero one."""
    monkeypatch.setattr(BF, "ns", null_space)
    r = result(i)
    if not robust(r):
        pytest.skip(f"margin {r.analysis.margin:.3g}: the brute force would decide other ranks")
    A = r.assembly
    rng = np.random.default_rng(i)
    for name, ratio in BF.ratios(A.J_a, A.J_p, A.G, M.weights_of(MECHANISMS[i])).items():
        ix = r[name]
        assert (ix.zero, ix.infinite) == (ratio.zero, ratio.infinite), name
        assert len(ix.eigenvalues) == ratio.m - ratio.infinite, name
        got = ix.eigenvalues
        nonzero = got[got > 0]
        if nonzero.size == 0:
            continue
        Ag, Dg = ratio.grams()
        assert_same_eigenvalues(got, BF.pencil(Ag, Dg, ratio.zero, ratio.infinite), f"{name} polarisation", rtol=1e-6)
        inf_dirs = BF.ns(Dg) if ratio.infinite else np.zeros((ratio.m, 0))
        zero_dirs = BF.ns(Ag) if ratio.zero else np.zeros((ratio.m, 0))
        basis = BF.span(BF.complement_in(Ag, inf_dirs))
        if ratio.zero:
            basis = basis @ BF.span(BF.complement_in(basis.T @ Dg @ basis, basis.T @ zero_dirs))
        basis = ratio.Q @ basis
        assert basis.shape[1] == nonzero.size, name
        # the Gram pencil on span(basis), in the basis' coordinates: its extreme eigenvectors
        Ab = basis.T @ ratio.Q @ Ag @ ratio.Q.T @ basis
        Db = basis.T @ ratio.Q @ Dg @ ratio.Q.T @ basis
        _, vectors = scipy.linalg.eigh(Ab, Db)
        randoms = [rng.normal(size=basis.shape[1]) for _ in range(2)]
        hi = extreme(ratio, basis, +1.0, [vectors[:, -1], *randoms])
        lo = extreme(ratio, basis, -1.0, [vectors[:, 0], *randoms])
        assert hi == pytest.approx(nonzero[0], rel=1e-6), f"{name} max"
        assert lo == pytest.approx(nonzero[-1], rel=1e-6), f"{name} min"


# --- invariance -------------------------------------------------------------------------------


def _same_or_skip(r1, r2, label: str) -> None:
    if not (robust(r1) and robust(r2)):
        pytest.skip("a rank decision is close to the tolerance")
    INV.assert_same_analysis(r1, r2, label)


@pytest.mark.parametrize("i", range(N_MECHANISMS), ids=IDS)
def test_invariant_under_a_rigid_motion(i):
    rng = np.random.default_rng(1000 + i)
    mech = INV.rotation_invariant_weights(MECHANISMS[i], rng)
    if mech.get("planar"):
        T = M.homogeneous(M.Rz(rng.uniform(-np.pi, np.pi)), [*rng.uniform(-3, 3, 2), 0.0])
    else:
        T = M.homogeneous(M.random_rotation(rng), rng.uniform(-3, 3, 3))
    _same_or_skip(manipcli.analyze(mech), manipcli.analyze(INV.rigid_motion(mech, T)), "rigid motion")


@pytest.mark.parametrize("i", range(N_MECHANISMS), ids=IDS)
def test_invariant_under_reordering_and_renaming(i):
    mech = MECHANISMS[i]
    rng = np.random.default_rng(2000 + i)
    _same_or_skip(result(i), manipcli.analyze(INV.relabel(mech, rng)), "reordered")


@pytest.mark.parametrize("i", range(N_MECHANISMS), ids=IDS)
def test_invariant_under_a_change_of_dh_convention(i):
    _same_or_skip(result(i), manipcli.analyze(INV.other_convention(MECHANISMS[i])), "other convention")


# --- the relations of math.md -----------------------------------------------------------------


@pytest.mark.parametrize("i", range(N_MECHANISMS), ids=IDS)
def test_indices_that_coincide(i):
    r = result(i)
    if not robust(r):
        pytest.skip("a rank decision is close to the tolerance")
    worst = r["force_worst_optimized"].eigenvalues
    active = r["active_force"].eigenvalues
    assert_same_eigenvalues(active[active > 0], worst, "active / (17)")
    assert_same_eigenvalues(r["passive_force"].eigenvalues, worst, "passive / (17)")
    kin = r["kinematic"].eigenvalues
    ak = r["kinematic_active"].eigenvalues
    assert_same_eigenvalues(ak[ak > 0], kin, "R_ak / (9)")
    assert_same_eigenvalues(r["kinematic_passive"].eigenvalues, kin, "R_pk / (9)")


def _inverse(W: np.ndarray) -> list:
    V = np.linalg.inv(W) if W.size else W
    return M.plain(0.5 * (V + V.T))


@pytest.mark.parametrize("i", range(N_MECHANISMS), ids=IDS)
def test_duality_with_inverse_weights(i):
    """Section 4.3: with Ww = Wu^-1 and Wtau = Wq^-1, eq. (17) is the reciprocal of eq. (9)."""
    mech = M.copy_mech(MECHANISMS[i])
    W = M.weights_of(mech)
    mech["weights"] = {"Wu": M.plain(W["Wu"]), "Wq": M.plain(W["Wq"]), "Ww": _inverse(W["Wu"]), "Wtau": _inverse(W["Wq"])}
    if not W["Wq"].size:
        del mech["weights"]["Wq"], mech["weights"]["Wtau"]
    r = manipcli.analyze(mech)
    if not robust(r):
        pytest.skip("a rank decision is close to the tolerance")
    kin = r["kinematic"].eigenvalues
    worst = r["force_worst_optimized"].eigenvalues
    assert_same_eigenvalues(np.sort(worst), np.sort(1.0 / kin), "(17) = 1 / (9)")
