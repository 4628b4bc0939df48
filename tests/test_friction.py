"""Friction cones, force closure, the Ferrari-Canny epsilon and loads (manipcli.friction), each
against something computed here apart from the package: closed forms (the antipodal disc,
Nguyen's two-finger test), the facets of scipy's ConvexHull of wrenches built here, the
barycentric test of a simplex, and a second linear program on the halfspace form of the cones.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

import manipcli

from conftest import ROOT, SPECS

# --- mechanisms built here: the grasp depends only on the contacts' points and normals ---------


def grasp(points, normals, *, mu=None, mu_t=None, kind="hard_finger", planar=True, p=(0.0, 0.0, 0.0), passive=False):
    """A grasp of contacts at ``points`` (world) with inward ``normals``, each on a limb of its
    own (a joint or two at a base off to the side: their kinematics do not enter the grasp)."""
    k = 2 if planar else 3
    limbs, contacts = [], []
    for i, (c, n) in enumerate(zip(points, normals, strict=True)):
        c = np.asarray(c, float)
        joints = [{"name": f"j{i}a", "type": "revolute", "actuated": True, "a": 0.5}]
        if not planar:
            joints = [{"name": f"j{i}a", "type": "revolute", "actuated": True, "alpha": math.pi / 2},
                      {"name": f"j{i}b", "type": "revolute", "actuated": True, "a": 0.5},
                      {"name": f"j{i}c", "type": "revolute", "actuated": not passive, "a": 0.3}]
        else:
            joints.append({"name": f"j{i}b", "type": "revolute", "actuated": not passive, "a": 0.3})
        base = (c[:k] - 1.5 * np.asarray(n, float)[:k]).tolist()
        limbs.append({"name": f"L{i}", "base": {"position": base}, "joints": joints})
        contact = {"name": f"c{i}", "limb": f"L{i}", "type": kind, "frame": "world",
                   "position": [float(x) for x in c[:k]], "normal": [float(x) for x in np.asarray(n, float)[:k]]}
        m = mu[i] if isinstance(mu, (list, tuple)) else mu
        if m is not None:
            contact["friction"] = float(m)
        if mu_t is not None:
            contact["torsional_friction"] = float(mu_t)
        contacts.append(contact)
    return {"name": "grasp", "planar": planar, "object": {"position": list(p[:k])}, "limbs": limbs, "contacts": contacts}


def closure(mech, **kw):
    return manipcli.analyze(mech, **kw).to_dict()["closure"]


def disc(angles, r=1.0):
    pts = [(r * math.cos(a), r * math.sin(a)) for a in angles]
    return pts, [(-math.cos(a), -math.sin(a)) for a in angles]


# --- the antipodal disc and Nguyen's test ---------------------------------------------------------


@pytest.mark.parametrize("mu", [0.2, 0.5, 1.0, 2.0])
def test_the_antipodal_disc_has_epsilon_mu_over_root_two_plus_mu_squared(mu):
    pts, ns = disc([math.pi, 0.0], r=0.3)
    c = closure(grasp(pts, ns, mu=mu))
    assert c["force_closure"] and c["cone_edges"] == 2
    assert c["torque_scale"] == pytest.approx(0.3)
    assert c["epsilon"] == pytest.approx(mu / math.sqrt(2 + mu**2), rel=1e-9)
    # the four edge wrenches (+-1, +-mu, +-mu) with two signs tied: a tetrahedron of volume 8 mu^2 / 3
    assert c["gws_volume"] == pytest.approx(8 * mu**2 / 3, rel=1e-9)


def test_the_spec_of_the_antipodal_disc_gives_0_577350():
    c = manipcli.analyze(SPECS / "disc_antipodal.yaml").to_dict()["closure"]
    assert round(c["epsilon"], 6) == 0.577350
    assert c["load"]["feasible"]


def nguyen_angle(pts, ns) -> float:
    """The angle between the line through two contacts and the normal at the first (the same at
    the second on a disc)."""
    d = np.subtract(pts[1], pts[0])
    return math.acos(float(np.dot(d, ns[0]) / np.linalg.norm(d)))


@pytest.mark.parametrize("mu", [0.3, 1.0])
@pytest.mark.parametrize("side", [-1, 1])
def test_two_fingers_on_a_disc_are_force_closure_exactly_when_the_line_through_them_is_inside_both_cones(mu, side):
    # a chord whose ends see it at the cone's half-angle atan(mu), then a little inside or outside
    half = math.atan(mu) * (1 + side * 0.02)
    pts, ns = disc([math.pi, 2 * half], r=0.5)
    alpha = nguyen_angle(pts, ns)
    assert alpha == pytest.approx(half, rel=1e-9)
    c = closure(grasp(pts, ns, mu=mu))
    assert c["force_closure"] is (alpha < math.atan(mu)), (alpha, math.atan(mu), c)
    assert (c["margin"] > 0) is c["force_closure"]
    assert (c["epsilon"] > 0) is c["force_closure"]


# --- epsilon against the hull of wrenches built here -----------------------------------------------


def own_tangents(z):
    helper = np.eye(3)[int(np.argmin(np.abs(z)))]
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return x, np.cross(z, x)


def own_edge_wrenches(pts, ns, mus, p, planar, m=8, mu_t=None):
    """Each cone edge's wrench [f; (c - p) x f / L] (and a torsional edge's moment +-mu_t z / L),
    L the farthest contact from p."""
    p = np.asarray(p, float)
    L = max(np.linalg.norm(np.asarray(c, float) - p[: len(c)]) for c in pts)
    out = []
    for c, n, mu in zip(pts, ns, mus, strict=True):
        c, n = np.asarray(c, float), np.asarray(n, float)
        n = n / np.linalg.norm(n)
        r = c - p[: len(c)]
        if planar:
            e = np.array([-n[1], n[0]])
            for f in (n + mu * e, n - mu * e):
                out.append([f[0], f[1], (r[0] * f[1] - r[1] * f[0]) / L])
        else:
            x, y = own_tangents(n)
            for k in range(m):
                a = 2 * math.pi * k / m
                f = n + mu * (math.cos(a) * x + math.sin(a) * y)
                moment = np.cross(r, f)
                for s in ([1, -1] if mu_t else [0]):
                    out.append([*f, *((moment + s * (mu_t or 0) * n) / L)])
    return np.array(out), L


def hull_epsilon(W):
    hull = ConvexHull(W)
    offsets = -hull.equations[:, -1] / np.linalg.norm(hull.equations[:, :-1], axis=1)
    return max(0.0, float(offsets.min())), float(hull.volume)


@pytest.mark.parametrize("seed", range(6))
def test_planar_epsilon_is_the_distance_to_the_nearest_facet_of_the_hull(seed):
    rng = np.random.default_rng(seed)
    angles = np.sort(rng.uniform(0, 2 * math.pi, 3))
    pts, ns = disc(angles, r=0.2)
    mus = rng.uniform(0.2, 1.0, 3).tolist()
    p = (0.03, -0.02, 0.0)
    c = closure(grasp(pts, ns, mu=mus, p=p))
    W, L = own_edge_wrenches(pts, ns, mus, p, True)
    eps, vol = hull_epsilon(W)
    assert c["torque_scale"] == pytest.approx(L)
    assert c["epsilon"] == pytest.approx(eps, abs=1e-9)
    assert c["gws_volume"] == pytest.approx(vol, rel=1e-9)
    assert c["force_closure"] is (eps > 1e-9)


@pytest.mark.parametrize("edges", [4, 8])
def test_spatial_epsilon_of_three_soft_fingers_with_torsion_against_the_hull(edges):
    mech = yaml.safe_load((SPECS / "three_finger_soft.yaml").read_text())
    for contact in mech["contacts"]:
        contact.update(friction=0.6, torsional_friction=0.004)
    r = manipcli.analyze(mech, cone_edges=edges)
    c = r.to_dict()["closure"]
    pts = [r.poses.contact(n).position for n in ("c1", "c2", "c3")]
    ns = [np.asarray(k["normal"], float) for k in mech["contacts"]]
    W, _ = own_edge_wrenches(pts, ns, [0.6] * 3, mech["object"]["position"], False, m=edges, mu_t=0.004)
    eps, vol = hull_epsilon(W)
    assert c["cone_edges"] == edges and c["force_closure"]
    assert c["epsilon"] == pytest.approx(eps, rel=1e-7)
    assert c["gws_volume"] == pytest.approx(vol, rel=1e-7)


# --- two fingers in space; frictionless form closure ------------------------------------------------


def test_two_spatial_hard_fingers_are_never_force_closure_and_two_soft_fingers_with_torsion_are():
    pts = [(-0.05, 0.0, 0.0), (0.05, 0.0, 0.0)]
    ns = [(1.0, 0.0, 0.0), (-1.0, 0.0, 0.0)]
    for mu in (0.3, 1.0, 5.0):
        hard = closure(grasp(pts, ns, mu=mu, planar=False))
        assert not hard["force_closure"] and hard["wrench_rank"] == 5 and hard["epsilon"] == 0.0
        soft = closure(grasp(pts, ns, mu=mu, mu_t=0.01, kind="soft_finger", planar=False))
        assert soft["force_closure"] and soft["wrench_rank"] == 6 and soft["epsilon"] > 0


def inside_simplex(W) -> bool:
    """Whether the origin is strictly inside the simplex of the rows of W ((d + 1) x d)."""
    A = np.vstack([W.T, np.ones(len(W))])
    lam = np.linalg.solve(A, np.r_[np.zeros(W.shape[1]), 1.0])
    return bool((lam > 1e-9).all())


def test_frictionless_planar_form_closure_needs_four_contacts():
    # a square's four sides, pushed off-centre so that the pairs turn it both ways
    pts = [(-1, 0.5), (1, -0.5), (0.5, -1), (-0.5, 1)]
    ns = [(1, 0), (-1, 0), (0, 1), (0, -1)]
    four = closure(grasp(pts, ns, mu=0.0, kind="point"))
    W = np.array([[n[0], n[1], c[0] * n[1] - c[1] * n[0]] for c, n in zip(pts, ns, strict=True)], float)
    assert inside_simplex(W) and four["force_closure"]
    rng = np.random.default_rng(1)
    for _ in range(5):  # three frictionless contacts never are
        idx = rng.choice(4, 3, replace=False)
        three = closure(grasp([pts[i] for i in idx], [ns[i] for i in idx], mu=0.0, kind="point"))
        assert not three["force_closure"] and three["epsilon"] == 0.0


def cube_contacts(rng, k):
    faces = np.r_[np.arange(6), rng.integers(0, 6, k - 6)]  # every face, then others
    pts, ns = [], []
    for f in faces:
        axis, sign = f // 2, 1 if f % 2 else -1
        c = rng.uniform(-0.9, 0.9, 3)
        c[axis] = sign
        n = np.zeros(3)
        n[axis] = -sign
        pts.append(c)
        ns.append(n)
    return pts, ns


def test_frictionless_spatial_form_closure_needs_seven_contacts():
    rng = np.random.default_rng(7)
    found = 0
    for _ in range(400):
        pts, ns = cube_contacts(rng, 7)
        W = np.array([[*n, *np.cross(c, n)] for c, n in zip(pts, ns, strict=True)])
        if np.linalg.matrix_rank(np.vstack([W.T, np.ones(7)])) < 7:
            continue
        seven = closure(grasp(pts, ns, mu=0.0, kind="point", planar=False))
        assert seven["force_closure"] is inside_simplex(W)
        if not inside_simplex(W):
            continue
        found += 1
        for drop in range(7):  # six frictionless contacts never are
            keep = [i for i in range(7) if i != drop]
            six = closure(grasp([pts[i] for i in keep], [ns[i] for i in keep], mu=0.0, kind="point", planar=False))
            assert not six["force_closure"] and six["epsilon"] == 0.0
        if found == 2:
            break
    assert found == 2


# --- loads against a second linear program ------------------------------------------------------------


def halfspace_load_lp(mech, w, m=8):
    """The least total normal force that bears ``w`` with the passive joints unloaded, on the
    halfspace form of the cones (the faces of each cone's pyramid, written here): None when
    nothing bears it. The matrices are the package's (``manipcli.matrices``), the cones not."""
    M = manipcli.matrices(mech)
    G, J_p = M.G, M.J_p
    planar = mech.get("planar", False)
    t = G.shape[1]
    rows, cost = [], np.zeros(t)
    k = 2 if planar else 3
    for i, c in enumerate(mech["contacts"]):
        n = np.zeros(3)
        n[:k] = c["normal"]
        n /= np.linalg.norm(n)
        mu = c["friction"]
        cols = slice(k * i, k * i + k)  # hard fingers only: k force rows each, in contact order
        if planar:
            e = np.array([-n[1], n[0]])
            faces = [mu * n[:2] - e[:2], mu * n[:2] + e[:2]]  # mu f_n -+ f_t >= 0
        else:
            x, y = own_tangents(n)
            faces = [mu * math.cos(math.pi / m) * n - (math.cos(a) * x + math.sin(a) * y)
                     for a in 2 * math.pi * (np.arange(m) + 0.5) / m]
        for f in faces:
            row = np.zeros(t)
            row[cols] = -f
            rows.append(row)
        if c["type"] == "soft_finger" and not planar:  # its moment row after every force row
            mom = k * len(mech["contacts"]) + i
            for sign in (1, -1):
                row = np.zeros(t)
                row[cols] = -c["torsional_friction"] * n
                row[mom] = sign
                rows.append(row)  # |m_n| <= mu_t f_n
        cost[cols] += n[:k]
    A_eq = np.vstack([G, J_p.T])
    b_eq = np.r_[-np.asarray(w, float), np.zeros(J_p.shape[1])]
    res = linprog(cost, A_ub=np.array(rows), b_ub=np.zeros(len(rows)), A_eq=A_eq, b_eq=b_eq,
                  bounds=[(None, None)] * t, method="highs")
    return None if res.status != 0 else float(res.fun)


@pytest.mark.parametrize("planar", [True, False])
@pytest.mark.parametrize("passive", [False, True])
def test_the_load_agrees_with_a_second_lp_on_random_grasps(planar, passive):
    rng = np.random.default_rng(11 + planar + 2 * passive)
    agreed = {True: 0, False: 0}
    for _ in range(12):
        k = 3 if planar else 3
        if planar:
            pts, ns = disc(np.sort(rng.uniform(0, 2 * math.pi, k)), r=0.1)
        else:
            v = rng.normal(size=(k, 3))
            v /= np.linalg.norm(v, axis=1, keepdims=True)
            pts, ns = (0.1 * v).tolist(), (-v).tolist()
        mus = rng.uniform(0.2, 0.9, k).tolist()
        mech = grasp(pts, ns, mu=mus, planar=planar, passive=passive)
        d = 3 if planar else 6
        w = rng.normal(size=d)
        r = manipcli.analyze(mech, load_wrench=w)
        ld = r.closure.load
        N = halfspace_load_lp(mech, w)
        assert ld.feasible is (N is not None), (ld, N)
        agreed[ld.feasible] += 1
        if not ld.feasible:
            assert ld.failing in ("range", "passive_joints", "friction_cones")
            continue
        M = manipcli.matrices(mech)
        assert_allclose(M.G @ ld.t, -w, atol=1e-8)
        if passive:
            assert_allclose(M.J_p.T @ ld.t, 0, atol=1e-8)
        assert_allclose(ld.torques, -M.J_a.T @ ld.t, atol=1e-12)
        assert min(ld.friction_margins.values()) >= -1e-7
        # within the factor of the least total normal force that bears it
        assert N - 1e-7 <= ld.normal_force <= 2 * N + 1e-7
    assert agreed[False] and (agreed[True] or passive), agreed  # the feasible passive case: the test below


def test_the_three_soft_fingers_bear_loads_with_their_passive_joints_unloaded_as_a_second_lp_says():
    mech = yaml.safe_load((SPECS / "three_finger_soft.yaml").read_text())
    for contact in mech["contacts"]:
        contact.update(friction=0.5, torsional_friction=0.005)
    M = manipcli.matrices(mech)
    rng = np.random.default_rng(5)
    seen = set()
    for _ in range(10):
        w = rng.normal(size=6) * [2, 2, 2, 0.02, 0.02, 0.02]
        ld = manipcli.analyze(mech, load_wrench=w).closure.load
        N = halfspace_load_lp(mech, w)
        assert ld.feasible is (N is not None)
        seen.add(ld.feasible)
        if ld.feasible:
            assert_allclose(M.G @ ld.t, -w, atol=1e-8)
            assert_allclose(M.J_p.T @ ld.t, 0, atol=1e-8)
            assert N - 1e-7 <= ld.normal_force <= 2 * N + 1e-7
    assert True in seen


# --- a quadruped standing (Solo12) -----------------------------------------------------------------------


def test_solo12_standing_bears_its_weight_and_not_a_lateral_load_beyond_its_cones():
    pytest.importorskip("yourdfpy", reason="reading URDF files needs yourdfpy (the extra urdf)")
    from test_urdf_robots import robot_file

    urdf = robot_file("solo_description/robots/solo12.urdf")
    trunk = [0.0, 0.0, 0.3]
    limbs, contacts = [], []
    for leg in ("FL", "FR", "HL", "HR"):
        q = {f"{leg}_HFE": 0.8 if leg[0] == "F" else -0.8, f"{leg}_KFE": -1.6 if leg[0] == "F" else 1.6}
        limbs.append({"name": leg, "base": {"position": trunk},
                      "urdf": {"file": str(urdf), "base_link": "base_link", "tip_link": f"{leg}_FOOT", "prefix": ""}, "q": q})
        # the trunk held, the ground the object: each foot presses it down (the normal into the ground)
        contacts.append({"name": leg, "limb": leg, "link": f"{leg}_FOOT", "type": "hard_finger", "frame": "world",
                         "normal": [0, 0, -1], "friction": 0.6})
    mech = {"name": "solo12-standing", "object": {"position": trunk}, "limbs": limbs, "contacts": contacts}
    weight = 25.0
    # with the trunk held and the ground the object, the ground bears minus the trunk's weight
    up = [0, 0, weight, 0, 0, 0]
    r = manipcli.analyze(mech, load_wrench=up)
    feet = np.array([r.poses.contact(leg).position for leg in ("FL", "FR", "HL", "HR")])
    assert np.ptp(feet[:, 2]) < 1e-9  # on level ground
    ld = r.closure.load
    assert ld.feasible
    M = manipcli.matrices(mech)
    assert_allclose(M.G @ ld.t, -np.asarray(up), atol=1e-8)
    f = ld.t.reshape(4, 3)
    assert_allclose(-f[:, 2].sum(), weight, rtol=1e-9)  # the feet press the ground with the weight
    assert (np.linalg.norm(f[:, :2], axis=1) <= 0.6 * -f[:, 2] + 1e-9).all()
    # a lateral push beyond mu times the weight is not borne, and the cones say so
    lateral = manipcli.analyze(mech, load_wrench=[0.7 * weight, 0, weight, 0, 0, 0]).closure.load
    assert not lateral.feasible and lateral.failing == "friction_cones"
    within = manipcli.analyze(mech, load_wrench=[0.3 * weight, 0, weight, 0, 0, 0]).closure.load
    assert within.feasible


# --- inputs and outputs -----------------------------------------------------------------------------------


def manip(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "manipcli", *args], capture_output=True, text=True, cwd=ROOT)


def test_bad_friction_data_is_located_and_refused(tmp_path):
    text = """name: x
planar: true
object: {position: [0, 0], load: [1, 2]}
limbs:
  - name: a
    joints: [{name: j, type: revolute, actuated: true, a: 1}]
contacts:
  - {name: c, limb: a, type: complete, friction: 0.5}
  - {name: d, limb: a, type: hard_finger, normal: [1, 0], friction: -0.1}
  - {name: e, limb: a, type: point, normal: [1, 0], friction: 0.5}
  - {name: f, limb: a, type: hard_finger, friction: 0.5}
"""
    path = tmp_path / "m.yaml"
    path.write_text(text)
    out = manip("analyze", str(path))
    assert out.returncode == 1 and "Traceback" not in out.stderr and out.stdout == ""
    err = out.stderr
    assert f"{path}:8:50: contacts[0].friction: a 'complete' contact has no friction cone" in err
    assert f"{path}:9:69: contacts[1].friction: -0.1: a friction coefficient must be 0 or more" in err
    assert f"{path}:10:63: contacts[2].friction: 0.5: a 'point' contact is frictionless" in err
    assert "contacts[3]: a 'hard_finger' contact with friction needs `normal`" in err
    assert f"{path}:3:34: object.load: a load has 3 components" in err


def test_a_load_option_of_the_wrong_size_is_a_usage_error():
    out = manip("analyze", "specs/disc_antipodal.yaml", "--load", "1,2")
    assert out.returncode == 2 and "--load" in out.stderr and "has 3 finite components" in out.stderr
    assert "Traceback" not in out.stderr


def test_a_load_on_a_file_without_friction_data_is_an_error_not_ignored(tmp_path):
    # the option: a usage error naming --load and the file (nothing on standard output)
    out = manip("analyze", "specs/two_finger_frictionless.yaml", "--load", "0,-1,0")
    assert out.returncode == 2 and out.stdout == "" and "Traceback" not in out.stderr
    assert "--load specs/two_finger_frictionless.yaml" in out.stderr and "no contact of this file gives `friction`" in out.stderr
    # the API: an OptionError (a ValueError) naming the option
    with pytest.raises(ValueError, match="no contact of this file gives `friction`") as info:
        manipcli.analyze(SPECS / "two_finger_frictionless.yaml", load_wrench=[0, -1, 0])
    assert info.value.option == "load"
    # the file's object.load: a located error, the file refused
    text = (SPECS / "two_finger_frictionless.yaml").read_text().replace("\nobject:\n", "\nobject:\n  load: [0, -1, 0]\n")
    line = text.splitlines().index("  load: [0, -1, 0]") + 1
    path = tmp_path / "m.yaml"
    path.write_text(text)
    out = manip("analyze", str(path))
    assert out.returncode == 1 and out.stdout == "" and "Traceback" not in out.stderr
    assert f"{path}:{line}:9: object.load: a load is balanced by the friction analysis" in out.stderr
    mech = yaml.safe_load(text)
    # with friction data (even 0) the same load is analysed
    for c in mech["contacts"]:
        c["friction"] = 0.0 if c["type"] == "point" else 0.5
    assert "load" in closure(mech)


def test_files_without_friction_data_have_no_closure_key():
    assert "closure" not in manipcli.analyze(SPECS / "two_finger_frictionless.yaml").to_dict()


def test_a_load_beyond_the_cones_is_not_borne_and_says_which_constraint_fails():
    r = manipcli.analyze(SPECS / "disc_antipodal.yaml", load_wrench=[0, 0, 1.0])  # a spin of 1 N m on a 6 cm disc
    # the fingers' friction resists a moment of at most mu f_n r each: it grows with the squeeze, so
    # this is borne; a pure push along the common normal is not (it is outside the range of the cones)
    assert r.closure.load.feasible
    pushed = manipcli.analyze(SPECS / "disc_antipodal.yaml", load_wrench=[0, 0, 0]).closure.load
    assert pushed.feasible and pushed.normal_force == 0
    one = grasp(*disc([math.pi]), mu=0.5)
    ld = manipcli.analyze(one, load_wrench=[1.0, 0, 0]).closure.load  # pull the disc away from its one finger
    assert not ld.feasible and ld.failing == "friction_cones"
    data = manipcli.analyze(one, load_wrench=[1.0, 0, 0]).to_dict()["closure"]["load"]
    assert data["feasible"] is False and data["contact_forces"] is None and "friction cones" in data["reason"]


@pytest.mark.parametrize("failing_call", [0, 1])
def test_a_load_whose_lp_fails_numerically_is_unknown_and_warned_not_called_refused(monkeypatch, failing_call):
    """HiGHS giving up (status 4, numerical trouble) on the load's LP, or on the first LP of the
    diagnosis of an infeasible one, is neither borne nor blamed on a constraint: failing
    ``solver``, the solver's words, and the closure_solver warning."""
    from manipcli import friction

    real = friction._lp
    calls = {"n": 0}

    class Failed:
        status, message, x, fun = 4, "Numerical difficulties encountered", None, None

    def lp(c, A_ub, b_ub, A_eq, b_eq, bounds):
        res = real(c, A_ub, b_ub, A_eq, b_eq, bounds)
        if len(c) == len(bounds) and np.allclose(c, 1.0 * (np.asarray([b[0] for b in bounds]) == 0)) and c.any():
            calls["n"] += 1  # the load's first LP: the least total normal force
            if failing_call == 0:
                return Failed()
            calls["diagnose"] = True
            return type("Infeasible", (), {"status": 2, "message": "infeasible", "x": None, "fun": None})()
        if calls.get("diagnose") and not np.asarray(c).any():
            calls["diagnose"] = False
            return Failed()
        return res

    monkeypatch.setattr(friction, "_lp", lp)
    r = manipcli.analyze(SPECS / "disc_antipodal.yaml", load_wrench=[0, 0, 1.0])
    ld = r.closure.load
    assert calls["n"] == 1
    assert not ld.feasible and ld.failing == "solver" and "Numerical difficulties" in ld.reason
    data = r.to_dict()
    assert data["closure"]["load"]["failing"] == "solver" and data["closure"]["load"]["contact_forces"] is None
    warned = [w for w in data["warnings"] if w.startswith("closure: the linear program of the load's balance")]
    assert len(warned) == 1 and "Numerical difficulties" in warned[0]


@pytest.mark.parametrize("tilt", [0.0, 0.3])
def test_mechanism_force_closure_needs_the_squeeze_through_the_passive_joints(tilt):
    # the antipodal disc held by two fingers whose distal joints are passive: the one internal
    # force is the squeeze along the line through the contacts, and it leaves a passive joint
    # unloaded only if that line passes through the joint's axis
    pts, ns = disc([math.pi, 0.0], r=0.2)
    mech = grasp(pts, ns, mu=0.5, passive=True)
    for limb in mech["limbs"]:
        limb["joints"][0]["theta"] = tilt
    r = manipcli.analyze(mech)
    joints = [j for name in ("L0", "L1") for j in r.poses.limb(name).joints if j.name.endswith("b")]
    on_line = all(abs(float(j.origin[1])) < 1e-12 for j in joints)
    assert on_line is (tilt == 0.0)
    c = r.to_dict()["closure"]
    assert c["force_closure"]
    assert c["mechanism_force_closure"] is on_line
    assert (c["mechanism_margin"] > 0) is on_line


def test_a_load_beyond_the_torque_limits_is_not_borne_as_a_second_lp_with_the_limits_says():
    mech = yaml.safe_load((SPECS / "quadruped_standing.yaml").read_text())
    for limb in mech["limbs"]:
        for joint in limb["joints"]:
            if joint["type"] == "revolute":
                joint["torque_limit"] = 2.5
    path = mech
    M = manipcli.matrices(mech)
    for weight in (25.0, 60.0, 120.0):
        w = np.array([0, 0, weight, 0, 0, 0])
        ld = manipcli.analyze(path, load_wrench=w).closure.load
        # the second LP: the least total normal force within the cones and the torque limits
        lim = 2.5
        t = M.G.shape[1]
        faces = []
        for i in range(4):
            n = np.array([0.0, 0.0, -1.0])
            x, y = own_tangents(n)
            for a in 2 * math.pi * (np.arange(8) + 0.5) / 8:
                row = np.zeros(t)
                row[3 * i : 3 * i + 3] = -(0.6 * math.cos(math.pi / 8) * n - (math.cos(a) * x + math.sin(a) * y))
                faces.append(row)
        A_ub = np.vstack([np.array(faces), -M.J_a.T, M.J_a.T])
        b_ub = np.r_[np.zeros(len(faces)), np.full(2 * M.J_a.shape[1], lim)]
        cost = np.tile([0.0, 0.0, -1.0], 4)
        res = linprog(cost, A_ub=A_ub, b_ub=b_ub, A_eq=M.G, b_eq=-w, bounds=[(None, None)] * t, method="highs")
        assert ld.feasible is (res.status == 0), (weight, ld, res.status)
        if ld.feasible:
            assert np.abs(ld.torques).max() <= lim + 1e-9
        else:
            assert ld.failing == "torque_limits"
    assert mech["limbs"][0]["joints"][0]["torque_limit"] == 2.5


def test_a_sweep_chunk_writes_the_closure_columns_as_analyze_computes_them():
    # a sweep closes only bilateral contacts, so no sweep of a grasp with friction runs yet;
    # the evaluation of a chunk and its rows are checked at the file's own configuration
    from manipcli.api import load
    from manipcli.assembly import assemble
    from manipcli.friction import sweep_closure
    from manipcli.layout import Layout
    from manipcli.sweep.chunk import ChunkEvaluator
    from manipcli.sweep.rows import RowFormat, Rows, chunk_columns, columns

    for name in ("disc_antipodal", "three_finger_friction"):
        loaded = load(SPECS / f"{name}.yaml")
        st, asm = loaded.kinematics.structure, assemble(loaded.kinematics)
        ev = ChunkEvaluator(st, Layout.of(asm), loaded.mechanism.weight_matrices(), 1e-9,
                            friction=sweep_closure(loaded.mechanism, loaded.kinematics, asm, None))
        ref = manipcli.analyze(SPECS / f"{name}.yaml").closure
        mob = list(manipcli.analyze(SPECS / f"{name}.yaml").mobility)
        stat = list(manipcli.analyze(SPECS / f"{name}.yaml").statics)
        fmt = RowFormat(list(st.joint_names), asm.planar, mob, stat, (), (), closure=True)
        Q, P = st.q0[None], st.p0[None]
        rows = Rows(np.array([0]), Q.copy(), np.array(["ok"]), np.array([0.0]), P.copy())
        cols = columns(fmt)
        assert cols[-3:] == ["closure.force_closure", "closure.epsilon", "closure.margin"]
        cells = dict(zip(cols, ev.lines("csv", fmt, rows, Q, P)[0].split(","), strict=True))
        assert cells["closure.force_closure"] == ("1" if ref.force_closure else "0")
        assert float(cells["closure.epsilon"]) == pytest.approx(ref.epsilon, rel=1e-12)
        assert float(cells["closure.margin"]) == pytest.approx(ref.margin, rel=1e-9, abs=1e-12)
        line = ev.lines("json", fmt, rows, Q, P)[0]
        assert '"closure":{"force_closure":true' in line
        stacked, measures = ev.analyse(Q, P)
        col = chunk_columns(fmt, rows, stacked, measures).values
        assert col["closure.epsilon"][0] == pytest.approx(ref.epsilon, rel=1e-12)


# --- sweeps of grasps with friction: the contacts closed as sticking -------------------------------


@pytest.mark.parametrize(
    "spec, vary",
    [("disc_antipodal.yaml", ("object.rz", -20.0, 20.0, 5)), ("three_finger_friction.yaml", ("object.z", 0.045, 0.055, 3))],
)
def test_sweep_rows_equal_analyze_of_each_configuration(spec, vary):
    """A grasp with friction swept by its object (the disc turned, the ball lifted): each row's
    closure columns equal ``manip analyze`` of the configuration the row closed to
    (``Configuration.at``, whose contact normals are carried by the object as the sweep's)."""
    import csv
    import io

    from manipcli.sweep import Sweep, Vary, sweep_text

    conf = manipcli.load(SPECS / spec)
    sw = Sweep(conf, [Vary(*vary)])
    rows = list(csv.DictReader(io.StringIO("".join(sweep_text("csv", sw, sw.lines("csv"))))))
    names = sw.structure.joint_names
    assert len(rows) == vary[3] and all(r["status"] == "ok" for r in rows)
    for row in rows:
        ref = manipcli.analyze(conf.at([float(row[n]) for n in names])).closure
        assert ref is not None
        assert int(row["closure.force_closure"]) == int(ref.force_closure)
        assert float(row["closure.margin"]) == pytest.approx(ref.margin, rel=1e-9, abs=1e-12)
        assert float(row["closure.epsilon"]) == pytest.approx(ref.epsilon, rel=1e-9, abs=1e-12)
        if spec == "disc_antipodal.yaml":  # a turned disc is the same antipodal grasp: eps = mu / sqrt(2 + mu^2)
            assert float(row["closure.epsilon"]) == pytest.approx(1.0 / math.sqrt(3.0), rel=1e-9)
