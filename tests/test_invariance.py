"""Every dimension and eigenvalue is a property of the mechanism, not of its description.

Each test describes one mechanism twice and requires equal mobility and statics dimensions and
equal eigenvalues (1e-9 relative) of all six indices:

(a) after one rigid motion of the whole mechanism (bases as ``matrix``, the object point, the
    ``frame: world`` contact data), with twist and wrench weights that the rotation preserves;
(b) with limbs and contacts reordered and every limb, joint and contact renamed (the joint
    weights permuted with the actuated joints);
(c) in standard and in modified DH, the parameters and the link-frame contact data converted by
    hand (both directions, so both a zero and a non-zero first twist/length occur);
(d) in degrees instead of radians.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import manipcli

import mechanisms as M

RTOL = 1e-9


def _mechanisms() -> dict[str, M.Mech]:
    out = {
        "fivebar_a": M.fivebar("a"),
        "fivebar_b": M.fivebar("b"),
        "fivebar_c": M.fivebar("c"),
        "stewart": M.stewart(),
        "redundant_4r": M.planar_arm([1.0, 0.8, 0.6, 0.5], [0.3, 0.5, -0.4, 0.7], offset=(0.3, -0.2)),
        "two_finger_points": M.two_finger_point_grasp(passive_tip=True),
    }
    rng = np.random.default_rng(0)
    out["stewart"]["weights"] = M.random_weights(rng, out["stewart"])
    out["fivebar_c"]["weights"] = M.random_weights(rng, out["fivebar_c"])
    for i, m in enumerate(M.random_spatial_set(6, seed=2)):
        out[f"random_spatial_{i}"] = m
    for i, m in enumerate(M.random_planar_set(6, seed=2)):
        out[f"random_planar_{i}"] = m
    return out


MECHANISMS = _mechanisms()


def assert_same_analysis(r1, r2, label: str = "") -> None:
    assert r1.mobility == r2.mobility, label
    assert r1.statics == r2.statics, label
    for name in M.INDEX_NAMES:
        a, b = r1[name], r2[name]
        assert (a.zero, a.infinite) == (b.zero, b.infinite), f"{label} {name}"
        assert a.eigenvalues.shape == b.eigenvalues.shape, f"{label} {name}"
        assert_allclose(b.eigenvalues, a.eigenvalues, rtol=RTOL, atol=0, err_msg=f"{label} {name}")


def _nontrivial(r) -> bool:
    return sum(len(r[n].eigenvalues) for n in M.INDEX_NAMES) > 0


# --- (a) rigid motion ------------------------------------------------------------------------


def rigid_motion(mech: M.Mech, T: np.ndarray) -> M.Mech:
    """The mechanism moved by ``T_new_old`` (4x4): bases, object point, world-frame contact data."""
    out = M.copy_mech(mech)
    R, t = T[:3, :3], T[:3, 3]

    def point(v):
        w = R @ M.vec3(v) + t
        return w[: len(v)] if len(v) == 2 else w

    def direction(v):
        w = R @ M.vec3(v)
        return w[: len(v)] if len(v) == 2 else w

    for limb in out["limbs"]:
        limb["base"] = {"matrix": T @ M.base_matrix(mech, limb)}
    out["object"]["position"] = point(out["object"]["position"])
    for c in out["contacts"]:
        if c.get("frame", "link") == "world":
            if "position" in c:
                c["position"] = point(c["position"])
            for key in ("normal", "tangent", "axis"):
                if key in c:
                    c[key] = direction(c[key])
    return M.plain(out)


def rotation_invariant_weights(mech: M.Mech, rng) -> M.Mech:
    """Twist/wrench weights that a rotation preserves (isotropic linear and angular blocks);
    joint weights left random."""
    out = M.copy_mech(mech)
    w = dict(out.get("weights", {}) or {})
    for key in ("Wu", "Ww"):
        lin, ang = rng.uniform(0.5, 2.0, 2)
        w[key] = [lin, lin, ang] if out.get("planar") else [lin] * 3 + [ang] * 3
    out["weights"] = M.plain(w)
    return out


@pytest.mark.parametrize("name", list(MECHANISMS))
def test_rigid_motion(name):
    rng = np.random.default_rng(0)
    mech = rotation_invariant_weights(MECHANISMS[name], rng)
    if mech.get("planar"):
        T = M.homogeneous(M.Rz(rng.uniform(-math.pi, math.pi)), [*rng.uniform(-3, 3, 2), 0.0])
    else:
        T = M.homogeneous(M.random_rotation(rng), rng.uniform(-3, 3, 3))
    r1 = manipcli.analyze(mech)
    r2 = manipcli.analyze(rigid_motion(mech, T))
    assert _nontrivial(r1)
    assert_same_analysis(r1, r2, name)


def test_rigid_motion_moves_the_contacts():
    """The transformed description is really moved (guards the helper above)."""
    rng = np.random.default_rng(0)
    mech = MECHANISMS["random_spatial_0"]
    T = M.homogeneous(M.random_rotation(rng), rng.uniform(-3, 3, 3))
    moved = rigid_motion(mech, T)
    for c_old, c_new in zip(mech["contacts"], moved["contacts"], strict=True):
        p_old, z_old, _ = M.contact_frame(mech, c_old)
        p_new, z_new, _ = M.contact_frame(moved, c_new)
        assert_allclose(p_new, T[:3, :3] @ p_old + T[:3, 3], atol=1e-12)
        if z_old is not None:
            assert_allclose(z_new, T[:3, :3] @ z_old, atol=1e-12)


# --- (b) reordering and renaming -------------------------------------------------------------


def relabel(mech: M.Mech, rng) -> M.Mech:
    """Limbs and contacts in a random order; every limb, joint and contact renamed; the joint
    weights permuted to the new order of the actuated joints."""
    out = M.copy_mech(mech)
    W = M.weights_of(mech)
    old_act = M.actuated_names(mech)
    limb_order = rng.permutation(len(out["limbs"]))
    if len(limb_order) > 1 and np.all(limb_order == np.arange(len(limb_order))):
        limb_order = limb_order[::-1]
    out["limbs"] = [out["limbs"][i] for i in limb_order]
    contact_order = rng.permutation(len(out["contacts"]))
    if len(contact_order) > 1 and np.all(contact_order == np.arange(len(contact_order))):
        contact_order = contact_order[::-1]
    out["contacts"] = [out["contacts"][i] for i in contact_order]
    new_act = M.actuated_names(out)
    perm = [old_act.index(n) for n in new_act]
    limb_names = {}
    for k, limb in enumerate(out["limbs"]):
        limb_names[limb["name"]] = f"arm-{k}-{limb['name'][::-1]}"
        limb["name"] = limb_names[limb["name"]]
        for j in limb["joints"]:
            j["name"] = "q_" + j["name"][::-1] + "_" + str(k)
    for k, c in enumerate(out["contacts"]):
        c["name"] = f"touch{k}"
        c["limb"] = limb_names[c["limb"]]
    out["weights"] = {
        "Wu": W["Wu"],
        "Ww": W["Ww"],
        "Wq": W["Wq"][np.ix_(perm, perm)],
        "Wtau": W["Wtau"][np.ix_(perm, perm)],
    }
    return M.plain(out)


@pytest.mark.parametrize("name", list(MECHANISMS))
def test_reorder_and_rename(name):
    rng = np.random.default_rng(0)
    mech = MECHANISMS[name]
    r1 = manipcli.analyze(mech)
    r2 = manipcli.analyze(relabel(mech, rng))
    assert_same_analysis(r1, r2, name)


# --- (c) standard and modified DH ------------------------------------------------------------


def _X(a: float, alpha: float) -> np.ndarray:
    """Tx(a) Rx(alpha) (= Rx(alpha) Tx(a))."""
    return M.homogeneous(M.Rx(alpha), [a, 0.0, 0.0])


def _reexpress(mech: M.Mech, new: M.Mech, limb_name: str, Y: list[np.ndarray]) -> None:
    """Contacts of ``limb_name`` given in link frames: ``F_new_k = F_old_k Y_k^-1``, so data in
    the old link frame k maps to the new one by ``Y_k``. Planar data that would leave the plane
    (a new link frame with z in the plane) is given in the world instead."""
    for c_old, c_new in zip(mech["contacts"], new["contacts"], strict=True):
        if c_old["limb"] != limb_name or c_old.get("frame", "link") != "link":
            continue
        limb = next(lb for lb in mech["limbs"] if lb["name"] == limb_name)
        k = c_old.get("link", len(limb["joints"]))
        Yk = Y[k]
        p = M.vec3(c_old["position"]) if "position" in c_old else np.zeros(3)
        c_new["position"] = Yk[:3, :3] @ p + Yk[:3, 3]
        for key in ("normal", "tangent", "axis"):
            if key in c_old:
                c_new[key] = Yk[:3, :3] @ M.vec3(c_old[key])
        if mech.get("planar"):
            values = [c_new[key] for key in ("position", "normal", "tangent", "axis") if key in c_new]
            if any(abs(v[2]) > 1e-12 for v in values):
                point, z, _ = M.contact_frame(mech, c_old)
                c_new["frame"] = "world"
                c_new["position"] = point[:2]
                for key in ("normal", "tangent", "axis"):
                    if key in c_new:
                        c_new[key] = z[:2]
            else:
                for key in ("position", "normal", "tangent", "axis"):
                    if key in c_new:
                        c_new[key] = np.asarray(c_new[key])[:2]


def other_convention(mech: M.Mech) -> M.Mech:
    """Every limb in the other DH convention.

    standard -> modified: rows (theta_i, d_i, a_i, alpha_i) become (alpha_{i-1}, a_{i-1}, theta_i,
    d_i) with alpha_0 = a_0 = 0; link frame k moves by Y_k = Tx(a_k) Rx(alpha_k).
    modified -> standard: the first row's Rx(alpha_0) Tx(a_0) goes into the base; row i takes
    a_i, alpha_i from modified row i + 1 and the last row has a = alpha = 0; link frames move by
    Y_0 = (Rx(alpha_0) Tx(a_0))^-1, Y_k = (Tx(a_k) Rx(alpha_k))^-1 (0 < k < n), Y_n = I.
    """
    s = M.angle_scale(mech)
    new = M.copy_mech(mech)
    for limb_old, limb in zip(mech["limbs"], new["limbs"], strict=True):
        rows = limb_old["joints"]
        n = len(rows)
        get = lambda j, key: j.get(key, 0.0)  # noqa: E731
        if limb_old.get("convention", "standard") == "standard":
            limb["convention"] = "modified"
            for i, j in enumerate(limb["joints"]):
                j["a"] = get(rows[i - 1], "a") if i else 0.0
                j["alpha"] = get(rows[i - 1], "alpha") if i else 0.0
            Y = [np.eye(4)] + [
                _X(get(rows[k - 1], "a"), s * get(rows[k - 1], "alpha")) for k in range(1, n + 1)
            ]
        else:
            limb["convention"] = "standard"
            X0 = M.homogeneous(M.Rx(s * get(rows[0], "alpha")), [0, 0, 0]) @ M.homogeneous(
                np.eye(3), [get(rows[0], "a"), 0, 0]
            )
            limb["base"] = {"matrix": M.base_matrix(mech, limb_old) @ X0}
            for i, j in enumerate(limb["joints"]):
                j["a"] = get(rows[i + 1], "a") if i + 1 < n else 0.0
                j["alpha"] = get(rows[i + 1], "alpha") if i + 1 < n else 0.0
            Y = [np.linalg.inv(X0)]
            Y += [np.linalg.inv(_X(get(rows[k], "a"), s * get(rows[k], "alpha"))) for k in range(1, n)]
            Y += [np.eye(4)]
        _reexpress(mech, new, limb_old["name"], Y)
    return M.plain(new)


def test_other_convention_keeps_every_contact_frame():
    """The converted description has the same contact points and directions (guards the helper)."""
    for name, mech in MECHANISMS.items():
        new = other_convention(mech)
        assert {lb["convention"] for lb in new["limbs"]} <= {"standard", "modified"}
        for c_old, c_new in zip(mech["contacts"], new["contacts"], strict=True):
            p_old, z_old, x_old = M.contact_frame(mech, c_old)
            p_new, z_new, x_new = M.contact_frame(new, c_new)
            if mech.get("planar"):
                p_old, p_new = p_old[:2], p_new[:2]
            assert_allclose(p_new, p_old, atol=1e-12, err_msg=name)
            for u, v in ((z_old, z_new), (x_old, x_new)):
                if u is not None:
                    assert_allclose(v, u, atol=1e-12, err_msg=name)


@pytest.mark.parametrize("name", list(MECHANISMS))
def test_standard_and_modified_dh(name):
    mech = MECHANISMS[name]
    once = other_convention(mech)
    twice = other_convention(once)
    conventions = lambda m: [lb.get("convention", "standard") for lb in m["limbs"]]  # noqa: E731
    assert all(a != b for a, b in zip(conventions(mech), conventions(once), strict=True))
    r = manipcli.analyze(mech)
    assert_same_analysis(r, manipcli.analyze(once), f"{name} converted")
    assert_same_analysis(r, manipcli.analyze(twice), f"{name} converted back")


def test_convention_cases_include_prismatic_joints_and_offsets():
    rows = [
        j
        for m in MECHANISMS.values()
        for lb in m["limbs"]
        if lb.get("convention", "standard") == "modified"
        for j in lb["joints"]
    ]
    assert any(j["type"] == "prismatic" for j in rows)
    assert any(abs(j.get("alpha", 0.0)) > 0.1 and abs(j.get("d", 0.0)) > 0.1 for j in rows)


# --- (d) degrees -----------------------------------------------------------------------------


def in_degrees(mech: M.Mech) -> M.Mech:
    """Every angle of the file (theta, alpha, rpy) in degrees, ``angle_unit: deg``."""
    assert mech.get("angle_unit", "rad") == "rad"
    out = M.copy_mech(mech)
    out["angle_unit"] = "deg"
    for limb in out["limbs"]:
        base = limb.get("base", {}) or {}
        if "rpy" in base:
            base["rpy"] = [math.degrees(v) for v in base["rpy"]]
        for j in limb["joints"]:
            for key in ("theta", "alpha"):
                if key in j:
                    j[key] = math.degrees(j[key])
    return M.plain(out)


@pytest.mark.parametrize("name", list(MECHANISMS))
def test_degrees_and_radians(name):
    mech = MECHANISMS[name]
    r1 = manipcli.analyze(mech)
    r2 = manipcli.analyze(in_degrees(mech))
    assert_same_analysis(r1, r2, name)
    # and the modified-DH description in degrees too
    assert_same_analysis(r1, manipcli.analyze(in_degrees(other_convention(mech))), f"{name} modified")
