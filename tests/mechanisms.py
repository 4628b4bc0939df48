"""Mechanism builders for the tests, and a reference assembly of the constraint written from math.md.

Every builder returns plain data, exactly what ``yaml.safe_load`` of a mechanism file would give
(Python floats, ints, bools, strings, lists and dicts; no numpy types), so a test may edit it before
calling ``manipcli.analyze``. The kinematics here (DH, base poses, contact frames, Table 1-2 rows) is
written again from ``interface.md`` and ``math.md`` without importing ``manipcli``, so that it can
serve as an independent reference.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from scipy.spatial.transform import Rotation

SPECS = Path(__file__).resolve().parent.parent / "specs"

CONTACT_TYPES = (
    "point",
    "hard_finger",
    "soft_finger",
    "line",
    "line_friction",
    "planar",
    "complete",
    "revolute",
    "prismatic",
    "spherical",
)
INDEX_NAMES = (
    "kinematic",
    "active_force",
    "passive_force",
    "kinematic_active",
    "kinematic_passive",
    "force_worst_optimized",
)

Mech = dict[str, Any]


# --- small geometry, written out here on purpose ----------------------------------------------


def Rx(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def Ry(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def Rz(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """``Rz(yaw) Ry(pitch) Rx(roll)``, fixed axes (URDF)."""
    return Rz(yaw) @ Ry(pitch) @ Rx(roll)


def homogeneous(R: np.ndarray, p) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = np.asarray(p, dtype=float)
    return T


def dh_standard(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """``Rz(theta) Tz(d) Tx(a) Rx(alpha)``, with the translations written out."""
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def dh_modified(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """``Rx(alpha) Tx(a) Rz(theta) Tz(d)`` (Craig), with the translations written out."""
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st, 0.0, a],
            [st * ca, ct * ca, -sa, -sa * d],
            [st * sa, ct * sa, ca, ca * d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    if np.linalg.det(Q) < 0:
        Q[:, 0] = -Q[:, 0]
    return Q


def random_spd(rng: np.random.Generator, n: int, spread: float = 3.0) -> np.ndarray:
    """A symmetric positive definite matrix with eigenvalues in [1/spread, spread]."""
    Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    ev = np.exp(rng.uniform(-math.log(spread), math.log(spread), size=n))
    W = Q @ np.diag(ev) @ Q.T
    return 0.5 * (W + W.T)


def unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def plain(x: Any) -> Any:
    """numpy arrays and scalars as plain Python lists and floats, recursively."""
    if isinstance(x, dict):
        return {k: plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return plain(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x)
    return x


def weight_matrix(spec, size: int) -> np.ndarray:
    """A weight spec of the file (None, scalar, diagonal list, full matrix) as a matrix."""
    if spec is None:
        return np.eye(size)
    if isinstance(spec, (int, float)):
        return float(spec) * np.eye(size)
    W = np.array(spec, dtype=float)
    return np.diag(W) if W.ndim == 1 else W


def weights_of(mech: Mech) -> dict[str, np.ndarray]:
    """The four weights of a mechanism dict as matrices."""
    d = 3 if mech.get("planar", False) else 6
    q_a = len(actuated_names(mech))
    spec = mech.get("weights", {}) or {}
    sizes = {"Wu": d, "Wq": q_a, "Ww": d, "Wtau": q_a}
    return {k: weight_matrix(spec.get(k), n) for k, n in sizes.items()}


def actuated_names(mech: Mech) -> list[str]:
    return [j["name"] for limb in mech["limbs"] for j in limb.get("joints", []) if j.get("actuated")]


def random_weights(rng: np.random.Generator, mech: Mech) -> dict[str, list]:
    d = 3 if mech.get("planar", False) else 6
    q_a = len(actuated_names(mech))
    return plain(
        {
            "Wu": random_spd(rng, d),
            "Wq": random_spd(rng, q_a),
            "Ww": random_spd(rng, d),
            "Wtau": random_spd(rng, q_a),
        }
    )


# --- reference forward kinematics --------------------------------------------------------------


def angle_scale(mech: Mech) -> float:
    return math.pi / 180.0 if mech.get("angle_unit", "rad") == "deg" else 1.0


def vec3(v) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    return np.array([a[0], a[1], 0.0]) if a.shape == (2,) else a


def base_matrix(mech: Mech, limb: dict) -> np.ndarray:
    """``T_world_base`` of a limb, shape (4, 4)."""
    base = limb.get("base", {}) or {}
    if "matrix" in base:
        return np.array(base["matrix"], dtype=float)
    s = angle_scale(mech)
    R = rpy(*(s * np.asarray(base["rpy"], dtype=float))) if "rpy" in base else np.eye(3)
    p = vec3(base["position"]) if "position" in base else np.zeros(3)
    return homogeneous(R, p)


def joint_value(mech: Mech, j: dict) -> float:
    """A moving joint's value in radians or length units; a mimic joint's from its leader's."""
    s = angle_scale(mech)
    if "mimic" in j:
        m = j["mimic"]
        lead = next(x for lb in mech["limbs"] for x in lb.get("joints", []) if x["name"] == m["joint"])
        offset = m.get("offset", 0.0) * (s if j["type"] == "revolute" else 1.0)
        return m.get("multiplier", 1.0) * joint_value(mech, lead) + offset
    return s * j.get("theta", 0.0) if j["type"] == "revolute" else j.get("d", 0.0)


def chain(mech: Mech, limb: dict) -> tuple[list[np.ndarray], list[tuple[np.ndarray, np.ndarray, bool]]]:
    """Link frames ``T_world_k`` (k = 0..n) and, per moving joint, (origin, unit axis, revolute).

    A ``convention: urdf`` joint is the pose of its frame (``origin``: a translation, then
    roll-pitch-yaw about fixed axes), then its motion about the unit axis of that frame: a
    rotation (scipy's rotation vector) or a translation; a fixed joint has no motion and no axis.
    """
    s = angle_scale(mech)
    T = base_matrix(mech, limb)
    links = [T]
    axes = []
    convention = limb.get("convention", "standard")
    for j in limb.get("joints", []):
        if convention == "urdf":
            origin = j.get("origin", {})
            roll, pitch, yaw = (s * np.asarray(origin.get("rpy", [0.0, 0.0, 0.0]), dtype=float)).tolist()
            R0 = Rotation.from_euler("xyz", [roll, pitch, yaw]).as_matrix()  # extrinsic x, y, z: Rz Ry Rx
            T = T @ homogeneous(R0, np.asarray(origin.get("xyz", [0.0, 0.0, 0.0]), dtype=float))
            if j["type"] != "fixed":
                a = unit(j.get("axis", [1.0, 0.0, 0.0]))
                axes.append((T[:3, 3].copy(), T[:3, :3] @ a, j["type"] == "revolute"))
                v = joint_value(mech, j)
                motion = (
                    homogeneous(Rotation.from_rotvec(v * a).as_matrix(), np.zeros(3))
                    if j["type"] == "revolute"
                    else homogeneous(np.eye(3), v * a)
                )
                T = T @ motion
        else:
            args = (s * j.get("theta", 0.0), j.get("d", 0.0), j.get("a", 0.0), s * j.get("alpha", 0.0))
            if convention == "modified":
                T = T @ dh_modified(*args)
                axes.append((T[:3, 3].copy(), T[:3, 2].copy(), j["type"] == "revolute"))
            else:
                axes.append((T[:3, 3].copy(), T[:3, 2].copy(), j["type"] == "revolute"))
                T = T @ dh_standard(*args)
        links.append(T)
    return links, axes


def link_number(limb: dict, link: Any) -> int:
    """A contact's ``link``: an index, a joint's ``child`` (its index + 1), or absent (the last)."""
    if link is None:
        return len(limb.get("joints", []))
    if isinstance(link, str):
        if link == limb.get("urdf", {}).get("base_link"):
            return 0
        return 1 + [j.get("child") for j in limb["joints"]].index(link)
    return int(link)


def contact_frame(mech: Mech, contact: dict) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """World point, unit ``z`` (normal or axis) and unit ``x`` (tangent, orthogonalised) of a contact."""
    limb = next(lb for lb in mech["limbs"] if lb["name"] == contact["limb"])
    links, _ = chain(mech, limb)
    T = links[link_number(limb, contact.get("link"))]
    world = contact.get("frame", "link") == "world"
    R = np.eye(3) if world else T[:3, :3]
    o = np.zeros(3) if world else T[:3, 3]
    c = T[:3, 3].copy() if "position" not in contact else o + R @ vec3(contact["position"])
    key = "axis" if contact["type"] in ("revolute", "prismatic") else "normal"
    z = R @ unit(vec3(contact[key])) if key in contact else None
    x = None
    if "tangent" in contact and contact["type"] in ("line", "line_friction"):
        x = R @ unit(vec3(contact["tangent"]))
        x = unit(x - z * (z @ x))
    return c, z, x


def _perp_pair(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    helper = np.eye(3)[int(np.argmin(np.abs(z)))]
    x = unit(np.cross(z, helper))
    return x, np.cross(z, x)


def constraint_rows(kind: str, planar: bool, z, x) -> list[tuple[np.ndarray, np.ndarray]]:
    """Constrained components of one contact, as (linear row, angular row) pairs in the world.

    A pair ``(f, m)`` means ``f . (v_limb - v_object) + m . (w_limb - w_object) = 0`` at the point.
    Written from the table of ``math.md``: spatial rows are 3-vectors; planar linear rows are
    2-vectors and the angular row is the scalar coefficient of ``w_z``.
    """
    if planar:
        zero_l, zero_m = np.zeros(2), np.zeros(1)
        E = [np.array([1.0, 0.0]), np.array([0.0, 1.0])]
        forces = {
            "point": "n",
            "hard_finger": "I",
            "soft_finger": "I",
            "line": "n",
            "line_friction": "I",
            "planar": "n",
            "complete": "I",
            "revolute": "I",
            "prismatic": "axis_normal",
            "spherical": "I",
        }[kind]
        moment = kind in ("line", "line_friction", "planar", "complete", "prismatic")
        rows = []
        if forces == "I":
            rows += [(e, zero_m) for e in E]
        elif forces == "n":
            rows.append((unit(z[:2]), zero_m))
        else:
            a = unit(z[:2])
            rows.append((np.array([-a[1], a[0]]), zero_m))
        if moment:
            rows.append((zero_l, np.ones(1)))
        return rows
    zero = np.zeros(3)
    I3 = list(np.eye(3))
    if kind in ("revolute", "prismatic", "planar"):
        xa, ya = _perp_pair(z)
    if kind == "point":
        f, m = [z], []
    elif kind in ("hard_finger", "spherical"):
        f, m = I3, []
    elif kind == "soft_finger":
        f, m = I3, [z]
    elif kind == "line":
        f, m = [z], [np.cross(z, x)]
    elif kind == "line_friction":
        f, m = I3, [np.cross(z, x), z]
    elif kind == "planar":
        f, m = [z], [xa, ya]
    elif kind == "complete":
        f, m = I3, I3
    elif kind == "revolute":
        f, m = I3, [xa, ya]
    elif kind == "prismatic":
        f, m = [xa, ya], I3
    else:
        raise ValueError(kind)
    return [(r, zero) for r in f] + [(zero, r) for r in m]


def reference_constraint(mech: Mech) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The constraint ``C_q q_dot + C_u u_dot = 0`` assembled from scratch.

    Returns ``C_q`` (rows, q) with joint columns in file order (limbs, then joints), ``C_u``
    (rows, d) and the boolean actuation mask over the q joints. The rows span the same space as
    those of ``[J  -G^T]`` of the package (the row basis of a contact is a free choice).
    """
    planar = bool(mech.get("planar", False))
    p = vec3(mech["object"]["position"])
    joint_info = []  # (limb name, index, origin, axis, revolute, actuated, variable, multiplier)
    variables = [j["name"] for lb in mech["limbs"] for j in lb.get("joints", []) if j["type"] != "fixed" and "mimic" not in j]
    for limb in mech["limbs"]:
        _, axes = chain(mech, limb)
        moving = [(k, j) for k, j in enumerate(limb.get("joints", [])) if j["type"] != "fixed"]
        for (k, j), (o, z, rev) in zip(moving, axes, strict=True):
            mimic = j.get("mimic")
            var = variables.index(mimic["joint"] if mimic else j["name"])
            mult = mimic.get("multiplier", 1.0) if mimic else 1.0
            joint_info.append((limb["name"], k, o, z, rev, bool(j.get("actuated")), var, mult))
    Cq_rows, Cu_rows = [], []
    for contact in mech["contacts"]:
        limb = next(lb for lb in mech["limbs"] if lb["name"] == contact["limb"])
        link = link_number(limb, contact.get("link"))
        c, z, x = contact_frame(mech, contact)
        if planar and z is None and contact["type"] == "revolute":
            z = np.array([0.0, 0.0, 1.0])
        r = c - p
        for f, m in constraint_rows(contact["type"], planar, z, x):
            row_q = [0.0] * len(variables)  # a mimic joint's term goes, times its multiplier, to its leader
            for name, k, o, ax, rev, _, var, mult in joint_info:
                if name != contact["limb"] or k >= link:
                    continue
                v = np.cross(ax, c - o) if rev else ax
                w = ax if rev else np.zeros(3)
                if planar:
                    row_q[var] += mult * float(f @ v[:2] + m[0] * w[2])
                else:
                    row_q[var] += mult * float(f @ v + m @ w)
            # object point velocity v + w x r: f.(w x r) = w.(r x f)
            if planar:
                coeff_w = r[0] * f[1] - r[1] * f[0] + m[0]
                row_u = -np.array([f[0], f[1], coeff_w])
            else:
                row_u = -np.concatenate([f, np.cross(r, f) + m])
            Cq_rows.append(row_q)
            Cu_rows.append(row_u)
    q = len(variables)
    d = 3 if planar else 6
    Cq = np.array(Cq_rows, dtype=float).reshape(-1, q)
    Cu = np.array(Cu_rows, dtype=float).reshape(-1, d)
    act = np.array(
        [bool(j["actuated"]) for lb in mech["limbs"] for j in lb.get("joints", []) if j["type"] != "fixed" and "mimic" not in j],
        dtype=bool,
    )
    return Cq, Cu, act


# --- the paper's five-bar --------------------------------------------------------------------


def spec_data(path: Path) -> Mech:
    """A file of ``specs/`` as ``yaml.safe_load`` gives it, the URDF files of its limbs named by
    absolute paths (the data then loads from any directory, as a dict)."""
    mech = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    for limb in mech["limbs"]:
        if "urdf" in limb:
            limb["urdf"]["file"] = str(Path(path).parent / limb["urdf"]["file"])
    return mech


def read_spec(path: Path) -> Mech:
    """:func:`spec_data`, with each limb read from a URDF file (``urdf``) turned into the joints
    the loader read (``convention: urdf``), for the reference assembly here. That reading is
    checked against yourdfpy's and Pinocchio's kinematics in tests/test_urdf.py and
    tests/test_urdf_robots.py."""
    import manipcli

    mech = spec_data(path)
    read = None
    for i, limb in enumerate(mech["limbs"]):
        if "urdf" in limb:
            read = read or manipcli.load(mech).mechanism
            limb["convention"] = "urdf"
            limb["joints"] = [j.model_dump(exclude_none=True, exclude_unset=True) for j in read.limbs[i].joints]
    return mech


def fivebar(case: str) -> Mech:
    """``specs/fivebar_{case}.yaml`` as ``yaml.safe_load`` gives it."""
    with open(SPECS / f"fivebar_{case}.yaml", encoding="utf-8") as fh:
        return yaml.safe_load(fh)


# --- closed-form cases -----------------------------------------------------------------------


def planar_2r(L1: float, L2: float, q1: float, q2: float) -> Mech:
    """A planar 2R arm from the origin with a hard-finger contact at the tip; ``p`` = tip."""
    tip = [L1 * math.cos(q1) + L2 * math.cos(q1 + q2), L1 * math.sin(q1) + L2 * math.sin(q1 + q2)]
    return plain(
        {
            "name": "planar-2r",
            "planar": True,
            "object": {"position": tip},
            "limbs": [
                {
                    "name": "arm",
                    "joints": [
                        {"name": "q1", "type": "revolute", "actuated": True, "theta": q1, "a": L1},
                        {"name": "q2", "type": "revolute", "actuated": True, "theta": q2, "a": L2},
                    ],
                }
            ],
            "contacts": [{"name": "tip", "limb": "arm", "type": "hard_finger"}],
        }
    )


def planar_arm(
    lengths, angles, *, base=(0.0, 0.0), offset=(0.0, 0.0), contact: str = "complete", actuated=None
) -> Mech:
    """A planar nR arm welded (``complete``) to the object at its tip; ``p`` = tip + ``offset``."""
    lengths = [float(v) for v in lengths]
    angles = [float(v) for v in angles]
    actuated = [True] * len(lengths) if actuated is None else list(actuated)
    x, y, phi = float(base[0]), float(base[1]), 0.0
    for L, q in zip(lengths, angles, strict=True):
        phi += q
        x, y = x + L * math.cos(phi), y + L * math.sin(phi)
    joints = [
        {"name": f"q{i + 1}", "type": "revolute", "actuated": bool(act), "theta": q, "a": L}
        for i, (L, q, act) in enumerate(zip(lengths, angles, actuated, strict=True))
    ]
    return plain(
        {
            "name": f"planar-{len(lengths)}r",
            "planar": True,
            "object": {"position": [x + offset[0], y + offset[1]]},
            "limbs": [{"name": "arm", "base": {"position": list(base)}, "joints": joints}],
            "contacts": [{"name": "weld", "limb": "arm", "type": contact}],
        }
    )


def stewart_geometry() -> dict[str, np.ndarray]:
    """A generic (non-singular, non-symmetric) 6-6 Stewart pose: base points ``b``, platform
    points ``a`` (world), platform reference point ``p``."""
    rng = np.random.default_rng(12345)
    ang_b = np.deg2rad([-15.0, 15.0, 105.0, 135.0, 225.0, 255.0]) + rng.uniform(-0.05, 0.05, 6)
    ang_a = np.deg2rad([-45.0, 45.0, 75.0, 165.0, 195.0, 285.0]) + rng.uniform(-0.05, 0.05, 6)
    b = np.column_stack([np.cos(ang_b), np.sin(ang_b), rng.uniform(-0.05, 0.05, 6)])
    a_local = 0.6 * np.column_stack([np.cos(ang_a), np.sin(ang_a), np.zeros(6)])
    p = np.array([0.06, -0.04, 0.95])
    R = rpy(0.12, -0.09, 0.2)
    a = p + a_local @ R.T
    return {"b": b, "a": a, "p": p}


def stewart(geometry: dict[str, np.ndarray] | None = None, *, seed: int = 7) -> Mech:
    """Six legs: a spherical joint at ``b_i`` made of three passive revolute joints with
    intersecting axes (standard DH twists -90, 90, 0 deg), an actuated prismatic joint along the
    leg, and a ``spherical`` joint-contact at the platform point ``a_i``.

    Each base frame has a random rotation ``R0`` (given as ``matrix`` for even legs and as
    ``position``/``rpy`` for odd ones). With ``n`` the leg direction in the base frame, the third
    axis is ``z2 = (cos th1 sin th2, sin th1 sin th2, cos th2) = n``, so the prismatic joint slides
    along the leg and the third revolute joint spins the leg about its own axis.
    """
    g = stewart_geometry() if geometry is None else geometry
    rng = np.random.default_rng(seed)
    limbs = []
    for i in range(6):
        angles = rng.uniform(-0.6, 0.6, 3)
        R0 = rpy(*angles)
        leg = g["a"][i] - g["b"][i]
        ell = float(np.linalg.norm(leg))
        n_base = R0.T @ (leg / ell)
        th1 = math.atan2(n_base[1], n_base[0])
        th2 = math.acos(max(-1.0, min(1.0, float(n_base[2]))))
        base = (
            {"matrix": homogeneous(R0, g["b"][i])} if i % 2 == 0 else {"position": g["b"][i], "rpy": angles}
        )
        joints = [
            {"name": f"s{i}x", "type": "revolute", "actuated": False, "theta": th1, "alpha": -math.pi / 2},
            {"name": f"s{i}y", "type": "revolute", "actuated": False, "theta": th2, "alpha": math.pi / 2},
            {"name": f"s{i}z", "type": "revolute", "actuated": False, "theta": float(rng.uniform(-3, 3))},
            {
                "name": f"l{i}",
                "type": "prismatic",
                "actuated": True,
                "d": ell,
                "theta": float(rng.uniform(-3, 3)),
            },
        ]
        limbs.append({"name": f"leg{i}", "base": base, "joints": joints})
    contacts = [{"name": f"c{i}", "limb": f"leg{i}", "type": "spherical"} for i in range(6)]
    return plain({"name": "stewart", "object": {"position": g["p"]}, "limbs": limbs, "contacts": contacts})


def two_finger_point_grasp(passive_tip: bool = False) -> Mech:
    """Two planar fingers pushing an object at frictionless ``point`` contacts (normals given in
    the fingertip frame). Finger L: 2R actuated; finger R: 3R, its third joint passive if
    ``passive_tip``. Two contact rows against three object freedoms: kinematic indeterminacy (a
    free object motion) and actuator redundancy."""
    return plain(
        {
            "name": "two-finger-points",
            "planar": True,
            "object": {"position": [0.05, 1.35]},
            "limbs": [
                {
                    "name": "L",
                    "base": {"position": [-0.8, 0.0]},
                    "joints": [
                        {"name": "l1", "type": "revolute", "actuated": True, "theta": 1.1, "a": 0.9},
                        {"name": "l2", "type": "revolute", "actuated": True, "theta": -0.7, "a": 0.6},
                    ],
                },
                {
                    "name": "R",
                    "base": {"position": [0.9, 0.0], "rpy": [0.0, 0.0, 0.4]},
                    "joints": [
                        {"name": "r1", "type": "revolute", "actuated": True, "theta": 1.3, "a": 0.7},
                        {"name": "r2", "type": "revolute", "actuated": True, "theta": 0.6, "a": 0.5},
                        {
                            "name": "r3",
                            "type": "revolute",
                            "actuated": not passive_tip,
                            "theta": 0.5,
                            "a": 0.25,
                        },
                    ],
                },
            ],
            "contacts": [
                {"name": "cL", "limb": "L", "type": "point", "normal": [0.8, 0.6]},
                {"name": "cR", "limb": "R", "type": "point", "normal": [0.3, -1.0, 0.0]},
            ],
        }
    )


def pusher() -> Mech:
    """A planar finger pushing an object at a frictionless ``point`` contact: actuated shoulder,
    passive elbow. One contact row; the pushing motion of the shoulder can be absorbed by the elbow
    (object locked) or passed to the object (elbow locked)."""
    return plain(
        {
            "name": "pusher",
            "planar": True,
            "object": {"position": [2.0, 0.5]},
            "limbs": [
                {
                    "name": "f",
                    "joints": [
                        {"name": "j1", "type": "revolute", "actuated": True, "theta": 0.3, "a": 1.0},
                        {"name": "j2", "type": "revolute", "actuated": False, "theta": 0.4, "a": 0.8},
                    ],
                }
            ],
            "contacts": [{"name": "c", "limb": "f", "type": "point", "normal": [0.6, 0.8]}],
        }
    )


# --- random mechanisms -----------------------------------------------------------------------


def random_spatial(rng: np.random.Generator, *, n_limbs: int | None = None, weights: bool = True) -> Mech:
    """A random spatial mechanism: random DH (standard or modified, prismatic and revolute, non-zero
    twists and offsets), random bases (``matrix`` or ``position``/``rpy``), random actuation,
    contacts of random type on random links, with data in the link or the world frame."""
    n_limbs = int(rng.choice([2, 2, 3])) if n_limbs is None else n_limbs
    limbs, contacts = [], []
    for i in range(n_limbs):
        n_j = int(rng.integers(2, 6))
        joints = []
        for k in range(n_j):
            prismatic = rng.random() < 0.25
            joints.append(
                {
                    "name": f"L{i}J{k}",
                    "type": "prismatic" if prismatic else "revolute",
                    "actuated": bool(rng.random() < 0.55),
                    "theta": float(rng.uniform(-math.pi, math.pi)),
                    "d": float(rng.uniform(0.2, 0.9) if prismatic else rng.uniform(-0.4, 0.4)),
                    "a": float(rng.uniform(0.0, 0.8)),
                    "alpha": float(rng.uniform(-math.pi, math.pi)),
                }
            )
        if rng.random() < 0.5:
            base = {"matrix": homogeneous(random_rotation(rng), rng.uniform(-1, 1, 3))}
        else:
            base = {"position": rng.uniform(-1, 1, 3), "rpy": rng.uniform(-math.pi, math.pi, 3)}
        limb = {
            "name": f"limb{i}",
            "base": base,
            "convention": "modified" if rng.random() < 0.4 else "standard",
            "joints": joints,
        }
        limbs.append(limb)
        links = [n_j] + ([int(rng.integers(1, n_j))] if n_j > 1 and rng.random() < 0.35 else [])
        for link in links:
            contacts.append(_random_contact(rng, f"c{len(contacts)}", limb["name"], link))
    if not any(j["actuated"] for lb in limbs for j in lb["joints"]):
        limbs[0]["joints"][0]["actuated"] = True
    mech = {
        "name": "random-spatial",
        "object": {"position": rng.uniform(-1, 1, 3)},
        "limbs": limbs,
        "contacts": contacts,
    }
    if weights:
        mech["weights"] = random_weights(rng, mech)
    return plain(mech)


# contact types drawn with these probabilities (types with few rows more often, so that the
# random mechanisms keep some mobility)
TYPE_ODDS = {
    "point": 0.16,
    "hard_finger": 0.14,
    "soft_finger": 0.12,
    "line": 0.1,
    "line_friction": 0.08,
    "planar": 0.08,
    "complete": 0.06,
    "revolute": 0.1,
    "prismatic": 0.06,
    "spherical": 0.1,
}


def _random_contact(rng, name, limb, link, world_dirs=None, kind=None) -> dict:
    if kind is None:
        kind = str(rng.choice(list(TYPE_ODDS), p=list(TYPE_ODDS.values())))
    c: dict[str, Any] = {"name": name, "limb": limb, "link": link, "type": kind}
    if world_dirs is None:  # spatial: anything goes, in either frame
        c["frame"] = "world" if rng.random() < 0.4 else "link"
        c["position"] = rng.uniform(-0.4, 0.4, 3)
        c["normal"] = rng.normal(size=3)
        c["tangent"] = rng.normal(size=3)
        c["axis"] = rng.normal(size=3)
        keep = {"name", "limb", "link", "type", "frame", "position"}
        keep |= {
            "point": {"normal"},
            "soft_finger": {"normal"},
            "line": {"normal", "tangent"},
            "line_friction": {"normal", "tangent"},
            "planar": {"normal"},
            "revolute": {"axis"},
            "prismatic": {"axis"},
        }.get(kind, set())
        return {k: v for k, v in c.items() if k in keep}
    # planar: world_dirs = (T_world_link, point offset, in-plane direction), both in the world
    # (a link frame whose z lies in the plane cannot carry planar data: the file's third
    # components must be 0, so such contacts use the world frame)
    T, offset, direction = world_dirs
    z_along_Z = abs(abs(T[2, 2]) - 1.0) < 1e-9
    frame = "link" if z_along_Z and rng.random() < 0.5 else "world"
    point_w = T[:3, 3] + offset
    if frame == "world":
        c["position"] = point_w[:2] if rng.random() < 0.5 else np.append(point_w[:2], 0.0)
        dvec = direction[:2]
    else:
        c["position"] = (T[:3, :3].T @ (point_w - T[:3, 3]))[:2]
        dvec = (T[:3, :3].T @ direction)[:2]
    c["frame"] = frame
    if kind in ("point", "line", "planar"):
        c["normal"] = dvec
    elif kind == "prismatic":
        c["axis"] = dvec
    return c


def random_planar(rng: np.random.Generator, *, n_limbs: int | None = None, weights: bool = True) -> Mech:
    """A random planar mechanism: revolute joints (twist 0 or 180 deg) and prismatic joints sliding
    in the plane (a 90 deg twist before, -90 deg on the prismatic row), random bases and actuation,
    contacts of every planar type with data in the link or the world frame."""
    n_limbs = int(rng.integers(2, 4)) if n_limbs is None else n_limbs
    limbs, contacts = [], []
    for i in range(n_limbs):
        n_j = int(rng.integers(2, 5))
        yaw = float(rng.uniform(-math.pi, math.pi))
        pos = rng.uniform(-1, 1, 2)
        base: dict[str, Any] = {"position": pos, "rpy": [0.0, 0.0, yaw]}
        joints: list[dict[str, Any]] = []
        for k in range(n_j):
            # (no prismatic joint right after another: its -90 deg row has put z back along Z)
            prismatic = rng.random() < 0.3 and not (joints and joints[-1]["type"] == "prismatic")
            act = bool(rng.random() < 0.55)
            if prismatic:
                if k == 0:
                    base["rpy"] = [math.pi / 2, 0.0, yaw]
                else:
                    joints[-1]["alpha"] = math.pi / 2
                joints.append(
                    {
                        "name": f"L{i}J{k}",
                        "type": "prismatic",
                        "actuated": act,
                        "theta": float(rng.choice([0.0, math.pi])),
                        "d": float(rng.uniform(0.2, 0.8)),
                        "a": float(rng.uniform(0.0, 0.6)),
                        "alpha": -math.pi / 2,
                    }
                )
            else:
                joints.append(
                    {
                        "name": f"L{i}J{k}",
                        "type": "revolute",
                        "actuated": act,
                        "theta": float(rng.uniform(-math.pi, math.pi)),
                        "d": float(rng.uniform(-0.3, 0.3)),
                        "a": float(rng.uniform(0.2, 0.8)),
                        "alpha": float(rng.choice([0.0, math.pi])),
                    }
                )
        if rng.random() < 0.4:
            base = {"matrix": homogeneous(rpy(*base["rpy"]), vec3(pos))}
        limb = {"name": f"limb{i}", "base": base, "joints": joints}
        limbs.append(limb)
        links_T, _ = chain({"planar": True}, plain(limb))
        links = [n_j] + ([int(rng.integers(1, n_j))] if rng.random() < 0.35 else [])
        for link in links:
            phi = rng.uniform(-math.pi, math.pi)
            direction = np.array([math.cos(phi), math.sin(phi), 0.0])
            offset = np.append(rng.uniform(-0.3, 0.3, 2), 0.0)
            contacts.append(
                _random_contact(
                    rng, f"c{len(contacts)}", limb["name"], link, (links_T[link], offset, direction)
                )
            )
    if not any(j["actuated"] for lb in limbs for j in lb["joints"]):
        limbs[0]["joints"][0]["actuated"] = True
    mech = {
        "name": "random-planar",
        "planar": True,
        "object": {"position": rng.uniform(-1, 1, 2)},
        "limbs": limbs,
        "contacts": contacts,
    }
    if weights:
        mech["weights"] = random_weights(rng, mech)
    return plain(mech)


def random_spatial_set(n: int, seed: int = 0) -> list[Mech]:
    rng = np.random.default_rng(seed)
    return [random_spatial(rng) for _ in range(n)]


def random_planar_set(n: int, seed: int = 0) -> list[Mech]:
    rng = np.random.default_rng(seed)
    return [random_planar(rng) for _ in range(n)]


def copy_mech(mech: Mech) -> Mech:
    return copy.deepcopy(mech)


# --- random mechanisms for the property suite (tests/test_properties.py) ----------------------


def _ground_limb(rng: np.random.Generator, name: str, planar: bool, contact: str) -> tuple[dict, dict]:
    """A limb without joints whose base touches the object: a piece of the ground (it makes the
    system hyperstatic as soon as another limb constrains the same object motions)."""
    if planar:
        yaw = float(rng.uniform(-math.pi, math.pi))
        pos = rng.uniform(-1, 1, 2)
        limb = {"name": name, "base": {"position": pos, "rpy": [0.0, 0.0, yaw]}, "joints": []}
        T = homogeneous(rpy(0.0, 0.0, yaw), vec3(pos))
        phi = rng.uniform(-math.pi, math.pi)
        direction = np.array([math.cos(phi), math.sin(phi), 0.0])
        offset = np.append(rng.uniform(-0.3, 0.3, 2), 0.0)
        c = _random_contact(rng, contact, name, 0, (T, offset, direction))
    else:
        limb = {"name": name, "base": {"position": rng.uniform(-1, 1, 3), "rpy": rng.uniform(-3, 3, 3)}, "joints": []}
        c = _random_contact(rng, contact, name, 0)
    return limb, c


def random_mechanism(rng: np.random.Generator, *, planar: bool | None = None) -> Mech:
    """A random valid mechanism: :func:`random_planar` or :func:`random_spatial`, then, each with
    some probability, every joint actuated or a single one, a limb of the ground touching the
    object (no joints), and weights that are random SPD matrices, diagonal lists, scalars or none."""
    planar = bool(rng.random() < 0.5) if planar is None else planar
    mech = random_planar(rng, weights=False) if planar else random_spatial(rng, weights=False)
    joints = [j for lb in mech["limbs"] for j in lb["joints"]]
    pattern = rng.random()
    if pattern < 0.12:
        for j in joints:
            j["actuated"] = True
    elif pattern < 0.24:
        k = int(rng.integers(len(joints)))
        for i, j in enumerate(joints):
            j["actuated"] = i == k
    if rng.random() < 0.15:
        limb, contact = _ground_limb(rng, "ground", planar, f"c{len(mech['contacts'])}")
        mech["limbs"].append(plain(limb))
        mech["contacts"].append(plain(contact))
    style = rng.random()
    if style < 0.55:
        mech["weights"] = random_weights(rng, mech)
    elif style < 0.75:
        d = 3 if planar else 6
        q_a = len(actuated_names(mech))
        mech["weights"] = {
            "Wu": rng.uniform(0.3, 3.0, d),
            "Wq": rng.uniform(0.3, 3.0, q_a),
            "Ww": float(rng.uniform(0.3, 3.0)),
        }
    mech["name"] = f"random-{'planar' if planar else 'spatial'}"
    return plain(mech)


def random_mechanism_set(n: int, seed: int = 0) -> list[Mech]:
    """``n`` random mechanisms, planar and spatial alternately, from one seeded generator."""
    rng = np.random.default_rng(seed)
    return [random_mechanism(rng, planar=bool(i % 2)) for i in range(n)]


# --- singular configurations (tests/test_numerics.py) ---------------------------------------

FIVEBAR_POINTS = {
    "j1": (0.0, 0.0),
    "j2": (0.909110, 0.605026),
    "j3": (2.203859, 0.790561),
    "j4": (0.995834, 0.920767),
    "j5": (2.0, 0.0),
}
"""The joints of the paper's five-bar (math.md): the object is the link j2-j3."""


def fivebar_from_points(points: dict[str, Any], actuated=("j1", "j5"), name: str = "fivebar") -> Mech:
    """The five-bar of math.md with its joints at ``points`` (``j1`` .. ``j5``, planar): limb A is
    j1, j2 from j1; limb B is j5, j4, j3 from j5; both welded to the object (``complete``), whose
    reference point is the midpoint of j2-j3. The DH rows are computed from the points."""
    P = {k: np.asarray(v, dtype=float) for k, v in points.items()}

    def angle(u):
        return math.atan2(float(u[1]), float(u[0]))

    t1 = angle(P["j2"] - P["j1"])
    t5 = angle(P["j4"] - P["j5"])
    t4 = angle(P["j3"] - P["j4"]) - t5
    joint = lambda n, th, a: {"name": n, "type": "revolute", "actuated": n in actuated, "theta": th, "a": a}  # noqa: E731
    limbs = [
        {
            "name": "A",
            "base": {"position": P["j1"]},
            "joints": [joint("j1", t1, float(np.linalg.norm(P["j2"] - P["j1"]))), joint("j2", 0.0, 0.0)],
        },
        {
            "name": "B",
            "base": {"position": P["j5"]},
            "joints": [
                joint("j5", t5, float(np.linalg.norm(P["j4"] - P["j5"]))),
                joint("j4", t4, float(np.linalg.norm(P["j3"] - P["j4"]))),
                joint("j3", 0.0, 0.0),
            ],
        },
    ]
    return plain(
        {
            "name": name,
            "planar": True,
            "object": {"position": 0.5 * (P["j2"] + P["j3"])},
            "limbs": limbs,
            "contacts": [
                {"name": "cA", "limb": "A", "type": "complete"},
                {"name": "cB", "limb": "B", "type": "complete"},
            ],
        }
    )


def stewart_fichter(psi: float, *, height: float = 1.0) -> dict[str, np.ndarray]:
    """A symmetric 6-6 Stewart geometry (base radius 1, hexagon angles 120k -+ 10 deg; platform
    radius 0.6, 120k -+ 50 deg) with the platform turned by ``psi`` about the vertical: Fichter's
    singularity at ``psi = 90 deg``, where the six leg lines are linearly dependent."""
    ab = np.deg2rad([120.0 * k + s * 10.0 for k in range(3) for s in (-1, 1)])
    ap = np.deg2rad([120.0 * k + s * 50.0 for k in range(3) for s in (-1, 1)])
    b = np.column_stack([np.cos(ab), np.sin(ab), np.zeros(6)])
    p = np.array([0.0, 0.0, height])
    a = p + 0.6 * np.column_stack([np.cos(ap), np.sin(ap), np.zeros(6)]) @ Rz(psi).T
    return {"b": b, "a": a, "p": p}


def parallelogram(n_cranks: int = 3, *, length: float = 0.8, angle: float = math.pi / 3) -> Mech:
    """Equal cranks from ground pivots at x = 0, 1, 2.5, ... (first actuated, the others passive),
    pinned to one coupler bar (the object) by planar ``revolute`` joint-contacts; ``p`` at the
    second pin. Two cranks make a parallelogram with one motion (the coupler translates); each
    further crank adds a loop that statics cannot resolve: ``hyperstatic = n_cranks - 2``."""
    xs = [0.0, 1.0, 2.5, 3.1, 4.4][:n_cranks]
    limbs = [
        {
            "name": f"crank{k}",
            "base": {"position": [x, 0.0]},
            "joints": [{"name": f"q{k}", "type": "revolute", "actuated": k == 0, "theta": angle, "a": length}],
        }
        for k, x in enumerate(xs)
    ]
    contacts = [{"name": f"pin{k}", "limb": f"crank{k}", "type": "revolute"} for k in range(n_cranks)]
    tip = [xs[1] + length * math.cos(angle), length * math.sin(angle)]
    return plain({"name": "parallelogram", "planar": True, "object": {"position": tip}, "limbs": limbs, "contacts": contacts})
