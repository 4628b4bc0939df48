"""The polytope algorithms on real robots and degenerate input (``manipcli.polytope``).

References written here without the module: the linear program of each definition on the
assembled constraint (``asm.J_a``, ``asm.J_p``, ``asm.G``, whose correctness tests/test_urdf_robots.py
checks against Pinocchio), the hull of every corner of the box (brute force, for zonotopes of
few generators), and pycapacity's polytopes of a serial seven-joint arm. The mechanisms are those
of the issue: two mirror-symmetric UR5s welded to a box (stretched, bent), Talos' and Baxter's
arms, HyQ on its feet, two eight-joint and three six-joint arms, a 48-actuator hand and
``specs/urdf/dual_panda_box.yaml``.
"""

from __future__ import annotations

import itertools
import math
import time
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

import manipcli
from manipcli import polytope
from manipcli.result import polytope_limits

import capacity_mechanisms as CM
import mechanisms as M
from conftest import SPECS

with warnings.catch_warnings():  # pycapacity imports numpy.matlib
    warnings.simplefilter("ignore", PendingDeprecationWarning)
    pyc = pytest.importorskip("pycapacity.robot")


def asm_lp(asm, kind: str, lo, hi, c, *, presolve: bool = True) -> tuple[int, float]:
    """``max c . u`` over ``{u : J_a q_a + J_p q_p = G^T u, lo <= q_a <= hi}`` or ``max c . w`` over
    ``{w = G t : J_p^T t = 0, lo <= -J_a^T t <= hi}``: linprog's status and optimum."""
    Ja, Jp, G = asm.J_a, asm.J_p, asm.G
    t, na, npas, d = Ja.shape[0], Ja.shape[1], Jp.shape[1], G.shape[0]
    free = (None, None)
    opts = {"presolve": presolve}
    if kind == "velocity":
        A_eq = np.hstack([Ja, Jp, -G.T])
        bounds = list(zip(lo, hi, strict=True)) + [free] * (npas + d)
        res = linprog(np.r_[np.zeros(na + npas), -np.asarray(c)], A_eq=A_eq, b_eq=np.zeros(t), bounds=bounds,
                      method="highs", options=opts)
    else:
        tau = -Ja.T
        res = linprog(-(G.T @ np.asarray(c)), A_ub=np.vstack([tau, -tau]), b_ub=np.r_[hi, -np.asarray(lo)],
                      A_eq=Jp.T if npas else None, b_eq=np.zeros(npas) if npas else None, bounds=[free] * t,
                      method="highs", options=opts)
    return res.status, (-res.fun if res.status == 0 else math.nan)


def check_against_lp(asm, P: polytope.Polytope, kind: str, lo, hi, rng, n: int = 8) -> None:
    d = asm.d
    scale = max(1.0, float(np.abs(P.vertices).max()))
    rows = rng.permutation(len(P.halfspaces))[:400]  # a sample of the facets (there can be thousands)
    slack = P.halfspaces[rows, -1][None, :] - P.vertices @ P.halfspaces[rows, :d].T
    assert (slack >= -1e-8 * scale).all()
    assert ((np.abs(slack) <= 1e-7 * scale).sum(axis=0) >= max(P.dimension, 1)).all()  # each a facet
    on_all = np.abs(P.halfspaces[:, -1][None, :] - P.vertices @ P.halfspaces[:, :d].T) <= 1e-7 * scale
    assert len(np.unique(np.packbits(on_all.T, axis=1), axis=0)) == len(P.halfspaces)  # each facet once
    if P.method == "minkowski sum":  # each vertex is one: the facets it lies on span the space
        A = P.halfspaces[:, :d] / np.linalg.norm(P.halfspaces[:, :d], axis=1)[:, None]
        on = np.abs(P.halfspaces[:, -1][None, :] - P.vertices @ P.halfspaces[:, :d].T) <= 1e-7 * scale
        for v in range(0, len(P.vertices), max(1, len(P.vertices) // 300)):
            assert np.linalg.matrix_rank(A[on[v]], tol=1e-6) == P.dimension
    assert_allclose(P.unbounded @ P.unbounded.T, np.eye(len(P.unbounded)), atol=1e-10)
    assert P.approximation is None
    for _ in range(n if len(P.unbounded) < d else 0):
        c = rng.normal(size=d)
        c -= P.unbounded.T @ (P.unbounded @ c)
        c /= np.linalg.norm(c)
        status, value = asm_lp(asm, kind, lo, hi, c)
        assert status == 0
        assert polytope.support(P, c) == pytest.approx(value, rel=1e-6, abs=1e-7 * scale)
    for e in P.unbounded:
        assert asm_lp(asm, kind, lo, hi, e, presolve=False)[0] == 3


MECHANISMS = {**CM.all_mechanisms(), "dual_panda_box": M.spec_data(SPECS / "urdf" / "dual_panda_box.yaml")}


def robot(name: str, kind: str):
    """The assembled constraint of the mechanism ``name``, its limits of ``kind`` and the
    function of that polytope (skipped when example-robot-data lacks the robot)."""
    mech = MECHANISMS[name]
    if mech is None:
        pytest.skip("example-robot-data does not have this robot")
    loaded = manipcli.load(mech) if name != "dual_panda_box" else manipcli.load(SPECS / "urdf" / "dual_panda_box.yaml")
    lo, hi = polytope_limits(loaded.mechanism)[f"{kind}_polytope"]
    build = polytope.velocity_polytope if kind == "velocity" else polytope.force_polytope
    return manipcli.matrices(loaded), lo, hi, build


@pytest.mark.parametrize("kind", ["velocity", "force"])
@pytest.mark.parametrize("name", list(MECHANISMS))
def test_real_robots_polytopes_are_the_linear_programs_of_the_definitions(name, kind):
    asm, lo, hi, build = robot(name, kind)
    P = build(asm, lo, hi)
    assert P.method in {"zonotope", "halfspaces", "intersection", "minkowski sum"}
    check_against_lp(asm, P, kind, lo, hi, np.random.default_rng(sum(map(ord, name + kind))))


def test_mirror_symmetric_ur5s_with_random_limits():
    """The stretched pose (singular, symmetric): random limits, one of them excluding 0."""
    mech = CM.ur5_mirror("stretched")
    if mech is None:
        pytest.skip("example-robot-data has no UR5")
    asm = manipcli.matrices(manipcli.load(mech))
    rng = np.random.default_rng(3)
    for kind, build in (("velocity", polytope.velocity_polytope), ("force", polytope.force_polytope)):
        lo, hi = -rng.uniform(0.3, 2.0, 12), rng.uniform(0.3, 2.0, 12)
        lo[0], hi[0] = 0.2, 0.9
        P = build(asm, lo, hi)
        check_against_lp(asm, P, kind, lo, hi, rng)


def test_the_48_actuator_hand_is_refused_quickly_or_within_its_limit():
    mech = CM.hand(16)
    loaded = manipcli.load(mech)
    asm = manipcli.matrices(loaded)
    limits = polytope_limits(loaded.mechanism)
    t0 = time.process_time()
    with pytest.raises(polytope.PolytopeNotComputed) as err:
        polytope.force_polytope(asm, *limits["force_polytope"])
    assert time.process_time() - t0 < 5.0  # refused before the work, not after it
    message = str(err.value)
    assert "zonotope of 48 generators in 6 dimensions" in message and "\n" not in message
    assert "exceeds the limit 2,000,000" in message and "max_work" in message
    V = polytope.velocity_polytope(asm, *limits["velocity_polytope"])  # 96 halfspaces in 6 dimensions
    check_against_lp(asm, V, "velocity", *limits["velocity_polytope"], np.random.default_rng(1), n=4)
    # the volume summed over the facets (some of whose hulls qhull takes only with Qs) is the hull's
    X = V.vertices - V.vertices.mean(axis=0)
    hull = ConvexHull(X, qhull_options="Qx Q12")
    assert (X @ hull.equations[:, :-1].T + hull.equations[:, -1]).max() <= 1e-9  # a sound hull
    assert V.dimension == 6 and V.volume == pytest.approx(hull.volume, rel=1e-9)


# --- zonotopes against the hull of every corner --------------------------------------------------


def corners_hull(G: np.ndarray, lo, hi):
    """Every corner of the box mapped by ``G`` (d, k), and the hull in their affine span."""
    box = np.array(list(itertools.product(*zip(lo, hi, strict=True))))
    Y = box @ G.T
    c = Y.mean(axis=0)
    U, s, _ = np.linalg.svd((Y - c).T, full_matrices=False)
    k = int(np.sum(s > 1e-9 * max(1.0, s[0])))
    X = (Y - c) @ U[:, :k]
    hull = ConvexHull(X, qhull_options="Qx Q12") if k >= 2 else None
    return Y, hull, k, X


@pytest.mark.parametrize("seed", range(8))
def test_zonotopes_with_parallel_repeated_zero_and_flat_generators_are_the_hull_of_the_corners(seed):
    rng = np.random.default_rng(seed)
    d = [3, 4, 6, 3, 6, 5, 4, 6][seed]
    e = d if seed % 2 == 0 else d - 1  # even seeds full, odd seeds flat in their span
    base = rng.normal(size=(d, e)) @ rng.normal(size=(e, 6))
    G = np.c_[base, base[:, 0] * -2.5, base[:, 1], np.zeros(d)]  # parallel, repeated, zero generators
    k = G.shape[1]
    lo, hi = -rng.uniform(0.2, 1.5, k), rng.uniform(0.2, 1.5, k)
    P = polytope.image_polytope(G, np.eye(k), lo, hi)
    assert P.method == "zonotope" and P.dimension == e
    Y, hull, kk, X = corners_hull(G, lo, hi)
    assert kk == e
    scale = np.abs(Y).max()
    # every reported vertex is a corner's image, and extreme: no convex combination of the others
    assert np.linalg.norm(P.vertices[:, None] - Y[None], axis=2).min(axis=1).max() <= 1e-9 * scale
    n = len(P.vertices)
    for i in range(n):
        others = np.delete(P.vertices, i, axis=0)
        res = linprog(np.zeros(n - 1), A_eq=np.vstack([others.T, np.ones(n - 1)]), b_eq=np.r_[P.vertices[i], 1.0],
                      bounds=[(0, None)] * (n - 1), method="highs")
        assert res.status == 2
    # every corner's image within the halfspaces, and the same volume and support as their hull
    assert (P.halfspaces[:, -1] + 1e-9 * scale - Y @ P.halfspaces[:, :d].T >= 0).all()
    assert P.volume == pytest.approx(hull.volume, rel=1e-9)
    for c in rng.normal(size=(20, d)):
        assert polytope.support(P, c) == pytest.approx(float((Y @ c).max()), rel=1e-10, abs=1e-12)


def test_a_zonotope_of_one_generator_or_none():
    P = polytope.image_polytope([[1.0, 2.0], [2.0, 4.0], [0.0, 0.0]], np.eye(2), [-1.0, 0.0], [1.0, 0.5])
    assert P.dimension == 1 and P.volume == pytest.approx(2 * math.sqrt(5) + 0.5 * math.sqrt(20))
    P = polytope.image_polytope(np.zeros((3, 2)), np.eye(2), -1.0, 1.0)
    assert P.dimension == 0 and len(P.vertices) == 1 and P.volume == 0.0


# --- a serial seven-joint arm against pycapacity ---------------------------------------------------


@pytest.mark.parametrize("seed", range(3))
def test_a_serial_seven_joint_arm_has_pycapacitys_vertex_sets(seed):
    from test_polytope import same_points

    rng = np.random.default_rng(seed)
    mech, J = CM.seven_joint_arm(rng)
    asm = manipcli.matrices(mech)
    lo, hi = -rng.uniform(0.3, 2.0, 7), rng.uniform(0.3, 2.0, 7)
    V = polytope.velocity_polytope(asm, lo, hi)
    assert V.method == "zonotope"
    same_points(V.vertices, pyc.velocity_polytope(J, hi, lo).vertices.T)
    W = polytope.force_polytope(asm, lo, hi)
    assert W.method == "halfspaces"
    same_points(W.vertices, pyc.force_polytope(J, -lo, -hi).vertices.T, rtol=1e-6)


# --- the limit of work, progress -----------------------------------------------------------------


def test_the_hull_of_three_seven_joint_arms_force_sum_is_refused_before_qhull_runs():
    """Three redundant arms on a box: each limb's force polytope is a coupled 6-D polytope (118,
    102 and 118 vertices), so the sum is grown from support points. The first hull would take
    about 4,400 of them (qhull: about 970,000 facets, two minutes, and a 32 GB containment check
    in one product); it is refused in words at once, its estimate in the message."""
    loaded = manipcli.load(CM.dh_arms(3, 7))
    asm = manipcli.matrices(loaded)
    t0 = time.process_time()
    with pytest.raises(polytope.PolytopeNotComputed) as err:
        polytope.force_polytope(asm, *polytope_limits(loaded.mechanism)["force_polytope"])
    assert time.process_time() - t0 < 20.0  # before the hull, not after it
    message = str(err.value)
    assert message.startswith("the hull of the Minkowski sum of 3 limbs' polytopes in 6 dimensions, ")
    points = int(message.split(", ")[1].split(" support points")[0].replace(",", ""))
    assert points > 1000  # every one a vertex of the sum
    assert f"estimated work {polytope.estimate('hull', points, 6):,} exceeds the limit 2,000,000" in message
    assert "max_work" in message and "\n" not in message


def test_the_hull_estimate_admits_the_sums_computed_here_and_grows_with_the_dimension():
    # the largest 6-D hull of a sum in this test suite has 794 points (about 3 s of qhull)
    assert polytope.estimate("hull", 794, 6) < polytope.MAX_WORK < polytope.estimate("hull", 1000, 6)
    assert polytope.estimate("hull", 100_000, 3) < polytope.MAX_WORK  # 3-D hulls are cheap
    assert all(polytope.estimate("hull", 500, e) < polytope.estimate("hull", 500, e + 1) for e in range(3, 8))


def test_max_work_refuses_before_the_work_and_progress_counts_up():
    rng = np.random.default_rng(0)
    G = rng.normal(size=(6, 14))
    seen: list[tuple[int, int]] = []
    P = polytope.image_polytope(G, np.eye(14), -1.0, 1.0, progress=lambda done, total: seen.append((done, total)))
    work = polytope.estimate("zonotope", 14, 6)
    assert seen and seen[-1] == (work, work)
    assert all(a[0] <= b[0] for a, b in itertools.pairwise(seen)) and all(d <= t for d, t in seen)
    with pytest.raises(polytope.PolytopeNotComputed, match=f"estimated work {work:,} exceeds the limit {work - 1:,}"):
        polytope.image_polytope(G, np.eye(14), -1.0, 1.0, max_work=work - 1)
    Q = polytope.image_polytope(G, np.eye(14), -1.0, 1.0, max_work=work)
    assert_allclose(Q.volume, P.volume)
    with pytest.raises(manipcli.errors.AnalysisError, match="max_work"):
        polytope.image_polytope(G, np.eye(14), -1.0, 1.0, max_work=0)


def test_the_vertex_bound_is_mcmullens():
    # the known closed forms: a polygon m vertices, a 3-polytope 2m - 4, a 4-polytope m (m - 3) / 2
    for m in range(5, 12):
        assert polytope.max_vertices(m, 2) == m and polytope.max_vertices(m, 3) == 2 * m - 4
        assert polytope.max_vertices(m, 4) == m * (m - 3) // 2


# --- the measures of a sweep, all points at once ---------------------------------------------------


def test_the_stacked_measures_are_those_of_the_polytopes_one_at_a_time():
    """``stack_measures`` (the sweeps' path for small zonotopes) against ``velocity_polytope`` and
    ``force_polytope`` point by point, on mechanisms with passive joints and random limits (some
    excluding 0); the points it leaves (coupled actuators, zonotopes of more than 3 dimensions)
    are marked, and there the sweep calls the polytope functions."""
    from manipcli.analysis import Layout

    rng = np.random.default_rng(4)
    cases = [M.fivebar(c) for c in "abc"] + [M.planar_2r(1.1, 0.7, 0.35, 1.3), M.two_finger_point_grasp(passive_tip=True),
                                            M.parallelogram(3), M.stewart()] + M.random_mechanism_set(14, seed=11)
    computed = 0
    for mech in cases:
        asm = manipcli.matrices(mech)
        k = int(asm.actuated.sum())
        J = np.empty((asm.t, len(asm.actuated)))
        J[:, asm.actuated], J[:, ~asm.actuated] = asm.J_a, asm.J_p
        for kind, build in (("velocity", polytope.velocity_polytope), ("force", polytope.force_polytope)):
            lo, hi = -rng.uniform(0.3, 2.0, k), rng.uniform(0.3, 2.0, k)
            if rng.random() < 0.3:
                lo[0], hi[0] = 0.1, 0.9
            values, done = polytope.stack_measures(kind, Layout.of(asm), J[None], asm.G[None], asm.G_centre[None],
                                                   (asm.reference_point - asm.centre)[None], lo, hi)
            P = build(asm, lo, hi)
            if not done[0]:
                assert P.method != "zonotope" or P.dimension > 3
                continue
            computed += 1
            assert P.method == "zonotope"
            expected = [P.volume, P.inscribed_radius.get("translation", math.nan),
                        P.inscribed_radius.get("rotation", math.nan), len(P.unbounded)]
            assert_allclose(values[0], expected, rtol=1e-9, atol=1e-12)
    assert computed >= 15


def test_progress_of_an_intersection_and_a_sum_counts_up_to_its_total():
    loaded = manipcli.load(SPECS / "urdf" / "dual_panda_box.yaml")
    asm = manipcli.matrices(loaded)
    limits = polytope_limits(loaded.mechanism)
    for kind, build in (("velocity", polytope.velocity_polytope), ("force", polytope.force_polytope)):
        seen: list[tuple[int, int]] = []
        build(asm, *limits[f"{kind}_polytope"], progress=lambda done, total, seen=seen: seen.append((done, total)))
        assert len(seen) > 10 and seen[-1][0] == seen[-1][1] > 0
        assert all(a[0] <= b[0] for a, b in itertools.pairwise(seen)) and all(d <= t for d, t in seen)


def test_the_closed_form_volume_of_one_coupling_is_the_hulls():
    """``k = r + 1`` limits on an ``r``-dimensional set (a redundant serial arm's force polytope):
    the section of the box in closed form against the hull of the vertices."""
    rng = np.random.default_rng(1)
    for _ in range(60):
        e = int(rng.integers(2, 7))
        B = rng.normal(size=(e + 1, e)) @ np.diag(rng.uniform(0.2, 3.0, e))
        lo, hi = -rng.uniform(0.2, 2.0, e + 1), rng.uniform(0.2, 2.0, e + 1)
        if rng.random() < 0.3:
            lo[0], hi[0] = 0.1, 1.5
        A = rng.normal(size=(e, e))
        P = polytope.image_polytope(A, B, lo, hi)
        assert P.method == "halfspaces"
        assert P.volume == pytest.approx(ConvexHull(P.vertices).volume, rel=1e-9)


# --- the sum of two limbs' polytopes, against the hull of all sums of their vertices -----------


def _cloud(rng, n: int, e: int) -> np.ndarray:
    return rng.normal(size=(n, e))


def _cut_box(e: int) -> np.ndarray:
    """The corners of the unit box with one corner cut off (not a zonotope; parallel facets)."""
    corners = np.array(list(itertools.product((0.0, 1.0), repeat=e)))
    keep = corners[corners.sum(axis=1) < e]
    cut = np.array([np.where(np.arange(e) == i, 0.6, 1.0) for i in range(e)])
    return np.vstack([keep, cut])


def _cross(e: int, r: float = 0.7) -> np.ndarray:
    return np.vstack([r * np.eye(e), -r * np.eye(e)])


@pytest.mark.parametrize("case", ["clouds", "clouds_5d", "box_and_cross", "box_and_box", "mirror"])
def test_the_sum_of_two_polytopes_is_the_hull_of_the_sums_of_their_vertices(case):
    """``_sum_of_two`` (facets from the limbs' normals, vertices from pairs, areas from the limbs'
    faces) against brute force: qhull's hull of every sum of a vertex of each, its vertices,
    facets and volume. Clouds are generic (every facet a direct sum of two faces); boxes and
    crosses have parallel faces (facets whose faces' spans meet); the mirror case sums a polytope
    and its reflection."""
    rng = np.random.default_rng(sum(map(ord, case)))
    e = 5 if case == "clouds_5d" else 4
    if case == "clouds":
        Y1, Y2 = _cloud(rng, 7, e), _cloud(rng, 6, e)
    elif case == "clouds_5d":
        Y1, Y2 = _cloud(rng, 7, e), _cloud(rng, 7, e)
    elif case == "box_and_cross":
        Y1, Y2 = _cut_box(e) - 0.5, _cross(e)
    elif case == "box_and_box":
        Y1, Y2 = _cut_box(e) - 0.5, 0.5 * (_cut_box(e) - 0.5) @ np.diag([1.0, 2.0, 1.0, 0.5])
    else:
        Y1 = _cloud(rng, 7, e)
        Y2 = Y1 * np.r_[-1.0, np.ones(e - 1)]
    none = np.zeros((e, 0))
    P1, P2 = (polytope._hull(Y, none, 1e-9, None, []) for Y in (Y1, Y2))
    S = polytope._sum_of_two(P1, P2, none, 1e-9, None, [], polytope._Budget(10**9, None))
    assert S is not None and S.method == "minkowski sum" and S.dimension == e
    pairs = (Y1[:, None, :] + Y2[None, :, :]).reshape(-1, e)
    hull = ConvexHull(pairs)
    X = pairs[hull.vertices]
    dist = np.linalg.norm(S.vertices[:, None] - X[None], axis=2)
    assert len(S.vertices) == len(X)
    assert dist.min(axis=0).max() < 1e-9 and dist.min(axis=1).max() < 1e-9
    assert S.volume == pytest.approx(hull.volume, rel=1e-9)
    # the facets: the distinct planes of qhull's (triangulated) facets
    eq = np.round(hull.equations / np.linalg.norm(hull.equations[:, :e], axis=1)[:, None], 8)
    assert len(S.halfspaces) == len(np.unique(eq, axis=0))
    # every halfspace supports the sum: its offset is the largest value over the pair sums
    a = S.halfspaces[:, :e]
    assert_allclose((pairs @ a.T).max(axis=0), S.halfspaces[:, e], atol=1e-9)

def halfspace_polytope(H: np.ndarray, h: np.ndarray):
    """``{x : H x <= h}`` (0 inside) by scipy's halfspace intersection, on its own: its vertices
    without repeats, and the hull of them."""
    from scipy.spatial import HalfspaceIntersection

    X = HalfspaceIntersection(np.c_[H, -h], np.zeros(H.shape[1])).intersections
    X = X[np.unique(np.round(X, 9), axis=0, return_index=True)[1]]
    return X, ConvexHull(X)


def from_halfspaces(H: np.ndarray, h: np.ndarray, X: np.ndarray) -> polytope.Polytope:
    e = H.shape[1]
    return polytope._from_halfspaces(H, h, X, np.zeros(e), np.eye(e), np.zeros((e, 0)), 1e-9, None, [], "halfspaces")


@pytest.mark.parametrize("e", [4, 5, 6])
def test_the_face_lattice_volume_is_the_hulls_for_random_halfspaces(e):
    """Random halfspaces about 0 and a box (simple polytopes): the volume and every facet's area
    from the face lattice against qhull's hull of the vertices and of each facet."""
    rng = np.random.default_rng(e)
    for _ in range(4):
        m = int(rng.integers(2 * e, 4 * e))
        H = rng.normal(size=(m, e))
        H /= np.linalg.norm(H, axis=1)[:, None]
        H = np.vstack([H, np.eye(e), -np.eye(e)])  # and a box, so that it is bounded
        h = np.r_[rng.uniform(0.5, 1.5, m), rng.uniform(1.0, 3.0, 2 * e)]
        X, hull = halfspace_polytope(H, h)
        P = from_halfspaces(H, h, X)
        assert P.volume == pytest.approx(hull.volume, rel=1e-9)
        on = (h[:, None] - H @ X.T) <= 1e-9
        facets = np.nonzero(on.sum(axis=1) >= e)[0]
        areas = polytope._face_areas(X, on[facets], 1e-9)
        assert areas is not None
        expected = [polytope._facet_area(X[on[f]], H[f], 1e-9) or 0.0 for f in facets]
        assert_allclose(areas, expected, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("e", [4, 5, 6])
def test_the_face_lattice_volume_of_a_cube_cut_through_its_corners_is_2_to_the_e(e):
    """``[-1, 1]^e`` with ``|x_i + x_j| <= 2`` for every pair: those planes hold 2-codimensional
    faces only, and every corner lies on all of them (far from simple); the volume is ``2^e``,
    the facets are the cube's ``2e``."""
    pairs = [np.eye(e)[i] + np.eye(e)[j] for i, j in itertools.combinations(range(e), 2)]
    H = np.vstack([np.eye(e), -np.eye(e), pairs, -np.array(pairs)])
    h = np.r_[np.ones(2 * e), 2.0 * np.ones(2 * len(pairs))]
    X = np.array(list(itertools.product((-1.0, 1.0), repeat=e)))
    P = from_halfspaces(H, h, X)
    assert P.volume == pytest.approx(2.0**e, rel=1e-12)
    assert len(P.halfspaces) == 2 * e


LATTICE_CASES = [("dual_panda_box", "velocity"), ("dual_panda_box", "force"), ("ur5_mirror_stretched", "velocity"),
                 ("ur5_mirror_stretched", "force"), ("hyq_standing", "velocity"), ("three_6_joint_arms", "velocity")]


@pytest.mark.parametrize(("name", "kind"), LATTICE_CASES)
def test_the_face_lattice_volume_is_that_of_a_hull_per_facet_on_real_robots(monkeypatch, name, kind):
    """6-dimensional intersections, sums and halfspaces of real robots (vertices on many facets,
    the mirror-symmetric UR5s among them): the face lattice against the hull of each facet (the
    lattice's memory bound at 0), with the same vertices and facets."""
    asm, lo, hi, build = robot(name, kind)
    P = build(asm, lo, hi)
    assert P.method in {"halfspaces", "intersection", "minkowski sum"} and P.dimension >= 4
    monkeypatch.setattr(polytope, "LATTICE_ENTRIES", 0)
    Q = build(asm, lo, hi)
    assert P.volume == pytest.approx(Q.volume, rel=1e-9)
    assert_allclose(P.vertices, Q.vertices, rtol=0, atol=0)
    assert_allclose(P.halfspaces, Q.halfspaces, rtol=0, atol=0)


def test_the_volume_of_two_8_joint_arms_velocity_polytope_by_monte_carlo():
    """The largest lattice of the benchmarks (4,332 vertices, 158 facets, where qhull's hull of
    all the vertices fails): the fraction of uniform points of the bounding box in both arms'
    polytopes, each the hull of the 2^8 corners of its box mapped by its Jacobian (brute force,
    from the assembled constraint), within 5 standard deviations of the volume (the estimate's
    standard deviation is about 1%)."""
    mech = CM.all_mechanisms()["two_8_joint_arms"]
    loaded = manipcli.load(mech)
    asm = manipcli.matrices(loaded)
    lo, hi = polytope_limits(loaded.mechanism)["velocity_polytope"]
    P = polytope.velocity_polytope(asm, lo, hi)
    assert P.dimension == asm.d and not len(P.unbounded) and asm.J_p.shape[1] == 0
    tests = []  # each arm: J_i q_i = G_i^T u with q_i within its box, as facets of the hull in u
    for cols in (np.arange(8), np.arange(8, 16)):
        rows = np.nonzero(np.abs(asm.J_a[:, cols]).sum(axis=1) > 0)[0]
        assert len(rows) == 6
        corners = np.array(list(itertools.product(*zip(lo[cols], hi[cols], strict=True))))
        hull = ConvexHull(corners @ asm.J_a[np.ix_(rows, cols)].T)
        eq = hull.equations[np.unique(np.round(hull.equations, 9), axis=0, return_index=True)[1]]
        tests.append((eq[:, :-1] @ asm.G[:, rows].T, eq[:, -1]))
    c = P.vertices.mean(axis=0)  # the bounding box along the vertices' principal axes
    Vt = np.linalg.svd(P.vertices - c)[2]
    Y = (P.vertices - c) @ Vt.T
    low, high = Y.min(axis=0), Y.max(axis=0)
    rng = np.random.default_rng(8)
    n, inside = 400_000, 0
    for _ in range(8):
        U = c + rng.uniform(low, high, size=(n // 8, asm.d)) @ Vt
        ok = np.ones(len(U), dtype=bool)
        for A, b in tests:
            ok &= (U @ A.T + b <= 1e-12).all(axis=1)
        inside += int(ok.sum())
    p = inside / n
    box = float(np.prod(high - low))
    assert 0.01 < p < 0.99
    assert abs(box * p - P.volume) <= 5 * box * math.sqrt(p * (1 - p) / n)


def test_one_couplings_vertices_are_qhulls_and_the_linear_programs():
    """``k = r + 1`` limits (a redundant arm's force polytope): the vertices enumerated directly
    against qhull's halfspace intersection, and the support against linprog, with random limits
    (some excluding 0) and with a section through corners of the box (vertices on ``k`` limits)."""
    rng = np.random.default_rng(22)
    cases = []
    for _ in range(30):
        r = int(rng.integers(2, 8))
        B = rng.normal(size=(r + 1, r))
        lo, hi = -rng.uniform(0.2, 2.0, r + 1), rng.uniform(0.2, 2.0, r + 1)
        if rng.random() < 0.3:
            lo[0], hi[0] = 0.1, 1.5
        cases.append((B, lo, hi))
    for r in (3, 5):  # nu = (1, ..., 1): the corners with as many +1 as -1 lie on the section
        nu = np.ones(r + 1) / math.sqrt(r + 1)
        basis = np.linalg.svd(np.eye(r + 1) - np.outer(nu, nu))[0][:, :r]
        cases.append((basis @ rng.normal(size=(r, r)), -np.ones(r + 1), np.ones(r + 1)))
    for B, lo, hi in cases:
        r = B.shape[1]
        f = polytope._form(np.eye(r), B, lo, hi, 1e-9)
        Z = polytope._one_coupling_vertices(f, 1e-9)
        H, b = np.vstack([f.BV, -f.BV]), np.r_[hi, -lo]
        ref = polytope._halfspace_vertices(H, b, 1e-9, [])
        assert Z is not None and ref is not None
        assert len(Z) == len(ref)
        dist = np.linalg.norm(Z[:, None] - ref[None], axis=2)
        assert dist.min(axis=1).max() <= 1e-9 and dist.min(axis=0).max() <= 1e-9
        for _ in range(5):
            c = rng.normal(size=r)
            res = linprog(-c, A_ub=H, b_ub=b, bounds=[(None, None)] * r, method="highs")
            assert res.status == 0
            assert float(np.max(Z @ c)) == pytest.approx(-res.fun, rel=1e-7, abs=1e-9)


def test_one_coupling_falls_back_to_qhull_where_its_systems_are_ill_conditioned():
    """A limited quantity almost uncoupled from the others (``nu_i`` about 1e-12): no direct
    enumeration; the polytope is still computed (by qhull) and equals the linear programs."""
    rng = np.random.default_rng(5)
    nu = np.r_[1e-12, rng.normal(size=4)]  # the normal of the range of B: row 0 almost free
    nu /= np.linalg.norm(nu)
    basis = np.linalg.svd(np.eye(5) - np.outer(nu, nu))[0][:, :4] @ rng.normal(size=(4, 4))
    lo, hi = -np.ones(5), np.ones(5)
    f = polytope._form(np.eye(4), basis, lo, hi, 1e-9)
    assert polytope._one_coupling_vertices(f, 1e-9) is None
    P = polytope.image_polytope(np.eye(4), basis, lo, hi)
    H, b = np.vstack([basis, -basis]), np.r_[hi, -lo]
    for _ in range(5):
        c = rng.normal(size=4)
        res = linprog(-c, A_ub=H, b_ub=b, bounds=[(None, None)] * 4, method="highs")
        assert polytope.support(P, c) == pytest.approx(-res.fun, rel=1e-7)


# --- the polytopes of plain matrices ---------------------------------------------------------------


@pytest.mark.parametrize("spec", ["fivebar_a_limits", "stewart_limits", "two_finger_limits"])
def test_the_polytopes_of_plain_matrices_are_those_of_the_file(spec):
    """``Constraint.from_matrices`` on a file's matrices (about its centroid, with its offset,
    prismatic joints, force rows and size) gives the polytopes of the assembly itself."""
    loaded = manipcli.load(SPECS / f"{spec}.yaml")
    asm = manipcli.matrices(loaded)
    limits = polytope_limits(loaded.mechanism)
    prismatic = np.r_[asm.prismatic[asm.actuated], asm.prismatic[~asm.actuated]]
    plain = polytope.Constraint.from_matrices(asm.J_a, asm.J_p, asm.G_centre, prismatic=prismatic,
                                              length_scale=asm.length_scale, force_rows=asm.n_force_rows,
                                              offset=asm.reference_point - asm.centre)
    assert_allclose(plain.G, asm.G, atol=1e-12)
    for kind, build in (("velocity", polytope.velocity_polytope), ("force", polytope.force_polytope)):
        P, Q = build(asm, *limits[f"{kind}_polytope"]), build(plain, *limits[f"{kind}_polytope"])
        assert_allclose(Q.vertices, P.vertices, atol=1e-12)
        assert_allclose(Q.halfspaces, P.halfspaces, atol=1e-12)
        assert Q.volume == pytest.approx(P.volume, rel=1e-12) and Q.method == P.method


def test_a_serial_arms_jacobian_gives_pycapacitys_polytopes():
    """A task Jacobian alone (``G = I``, no passive joints): pycapacity's velocity and force
    polytopes of the same Jacobian, vertex for vertex."""
    rng = np.random.default_rng(7)
    J = rng.normal(size=(6, 7))
    lo, hi = -rng.uniform(0.5, 2.0, 7), rng.uniform(0.5, 2.0, 7)
    arm = polytope.Constraint.from_matrices(J, np.zeros((6, 0)), np.eye(6))
    V, W = polytope.velocity_polytope(arm, lo, hi), polytope.force_polytope(arm, lo, hi)
    for ours, theirs, rtol in ((V, pyc.velocity_polytope(J, hi, lo), 1e-9), (W, pyc.force_polytope(J, -lo, -hi), 1e-6)):
        X, Y = ours.vertices, theirs.vertices.T
        dist = np.linalg.norm(X[:, None] - Y[None], axis=2)
        scale = max(1.0, float(np.abs(Y).max()))
        assert len(X) == len(Y) and dist.min(axis=0).max() <= rtol * scale and dist.min(axis=1).max() <= rtol * scale


def test_plain_matrices_that_do_not_fit_are_refused_in_words():
    with pytest.raises(ValueError, match="do not fit"):
        polytope.Constraint.from_matrices(np.ones((3, 2)), np.zeros((2, 0)), np.eye(3))
    with pytest.raises(ValueError, match="force_rows"):
        polytope.Constraint.from_matrices(np.ones((3, 2)), np.zeros((3, 0)), np.eye(3), length_scale=2.0)
    with pytest.raises(ValueError, match="finite"):
        polytope.Constraint.from_matrices(np.full((3, 2), np.nan), np.zeros((3, 0)), np.eye(3))
