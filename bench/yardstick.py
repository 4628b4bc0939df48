"""An independent yardstick for the sweep benchmark: the same work as ``manip sweep``, done the
plain way, one configuration at a time.

Each loop closes a configuration with its own closed form or Newton iteration, writes ``J`` and
``G`` by hand and solves the indices of math.md with numpy's SVD (kernels) and a
Cholesky-whitened ``eigvalsh`` (pencils) per point. Nothing here imports ``manipcli``: the mechanism's numbers come
from the YAML file itself, so the ratio "manipcli points/s / yardstick points/s" compares
manipcli with code that shares none of its machinery (tests/test_yardstick.py checks that both
compute the same eigenvalues).

Only identity weights are supported (none of the benchmarked files sets weights).
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml

TOL = 1e-9
"""Relative cut-off of every kernel and absolute cut-off of every range taken
of a block of orthonormal bases."""


# --- the indices of math.md, for one configuration ---------------------------------------------


def _kernel(M: np.ndarray) -> np.ndarray:
    """An orthonormal basis of the kernel of ``M`` (singular values under ``TOL`` times the largest)."""
    rows, cols = M.shape
    if rows == 0 or cols == 0:
        return np.eye(cols)
    _, s, Vt = np.linalg.svd(M)
    return Vt[int(np.sum(s > TOL * s[0])) :].T


def _eigvals(A: np.ndarray, D: np.ndarray) -> np.ndarray:
    """Eigenvalues (ascending) of the symmetric pencil ``A x = lam D x``, ``D`` definite: ``D``
    whitened by its Cholesky factor."""
    if A.shape[0] == 0:
        return np.zeros(0)
    Linv = np.linalg.inv(np.linalg.cholesky(D))
    return np.linalg.eigvalsh(Linv @ A @ Linv.T)


def _range(M: np.ndarray) -> np.ndarray:
    """An orthonormal basis of the range of ``M``, a block of orthonormal bases (so the cut-off
    is absolute: a block that should vanish is round-off, not data)."""
    if M.shape[1] == 0:
        return M
    U, s, _ = np.linalg.svd(M, full_matrices=False)
    return U[:, s > TOL]


def _complement(B: np.ndarray, n: int) -> np.ndarray:
    """An orthonormal basis of the orthogonal complement of the orthonormal columns ``B`` in R^n."""
    return np.eye(n) if B.shape[1] == 0 else _kernel(B.T)


def _minus(M: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """The columns of ``M`` less their projection on the orthonormal columns ``Q``: what a
    minimisation over ``range(Q)`` leaves of a norm."""
    return M if Q.shape[1] == 0 else M - Q @ (Q.T @ M)


def indices(Ja: np.ndarray, Jp: np.ndarray, G: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Finite eigenvalues (descending) of the kinematic (9), active force (14-15) and passive force
    (16) indices of the constraint ``[Ja Jp] q' = G^T u'`` (``G`` about the reference point),
    identity weights, each a generalized eigenproblem on a quotient space represented by the
    orthogonal complement of the subspace quotiented out."""
    q_a, q_p = Ja.shape[1], Jp.shape[1]
    # Kinematics on N / (K_a + K_u), in coordinates of an orthonormal basis of N.
    N = _kernel(np.hstack([Ja, Jp, -G.T]))
    A, U = N[:q_a], N[q_a + q_p :]
    Ka, Ku = _kernel(A), _kernel(U)
    K = np.hstack([Ka, Ku])
    X = _complement(_range(K) if Ka.shape[1] and Ku.shape[1] else K, N.shape[1])  # of K_a + K_u
    num = _minus(U @ X, _range(U @ Ka))  # min over K_a of |u'|
    den = _minus(A @ X, _range(A @ Ku))  # min over K_u of |q_a'|
    kin = _eigvals(num.T @ num, den.T @ den)[::-1]
    # Statics, in coordinates of an orthonormal basis of T = ker Jp^T: w = G t, tau = -Ja^T t.
    T = _kernel(Jp.T)
    W, Tau = G @ T, Ja.T @ T
    Ts, Th = _kernel(Tau), _kernel(W)  # T_s = ker J^T, T_h = T ∩ ker G
    Xs = _complement(Ts, T.shape[1])
    num = _minus(W @ Xs, _range(W @ Ts))  # min over T_s of |w|
    den = Tau @ Xs
    act = _eigvals(num.T @ num, den.T @ den)[::-1]
    Xh = _complement(Th, T.shape[1])
    num = W @ Xh
    den = _minus(Tau @ Xh, _range(Tau @ Th))  # min over T_h of |tau|
    # infinite eigenvalues: dim (T_h + T_s) / T_h
    infinite = _range(np.hstack([Th, Ts])).shape[1] - Th.shape[1] if Th.shape[1] else Ts.shape[1]
    mu = _eigvals(den.T @ den, num.T @ num)  # swapped: the denominator is singular
    return kin, act, 1.0 / mu[infinite:]


# --- the mechanism files ----------------------------------------------------------------------


def _spec(path: str | Path) -> dict[str, Any]:
    """The mechanism file as plain data; refuses weights (the yardstick uses identity ones)."""
    with open(path, encoding="utf-8") as fh:
        data = yaml.safe_load(fh)
    if data.get("weights"):
        raise ValueError(f"{path}: the yardstick supports identity weights only")
    return data


def _scale(data: dict[str, Any]) -> float:
    return math.pi / 180.0 if data.get("angle_unit", "rad") == "deg" else 1.0


def _base(limb: dict[str, Any]) -> np.ndarray:
    """The base position of a limb whose base frame is not rotated."""
    base = limb.get("base", {}) or {}
    if "rpy" in base or "matrix" in base:
        raise ValueError(f"limb {limb['name']}: the yardstick supports unrotated bases only")
    p = np.zeros(3)
    given = base.get("position", [0.0, 0.0, 0.0])
    p[: len(given)] = given
    return p


def _dh(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Standard DH ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def _row(joint: dict[str, Any], s: float) -> tuple[float, float, float, float]:
    """``theta, d, a, alpha`` of a DH row, angles in radians."""
    return (
        s * joint.get("theta", 0.0),
        joint.get("d", 0.0),
        joint.get("a", 0.0),
        s * joint.get("alpha", 0.0),
    )


def _rate(points: int, seconds: float) -> float:
    return points / seconds if seconds > 0 else math.inf


# --- the five-bar -------------------------------------------------------------------------------


def _cross2(u: np.ndarray, v: np.ndarray) -> float:
    return float(u[0] * v[1] - u[1] * v[0])


def fivebar_loop(spec_path: str | Path, j1_values, j5_values) -> dict[str, Any]:
    """Sweep the five-bar of ``spec_path`` (limb A: crank, pin; limb B: crank, link, pin; both
    welded to the object) over ``j1_values`` x ``j5_values`` (file units, j1 outer): per point the
    closed-form closure (the moving pins of the cranks, then the intersection of two circles, on
    the file's branch), ``J`` (6x5) and ``G`` (3x6) about the object's reference point, and the
    three indices. Points where the circles do not meet are unreachable and skipped.

    Returns the reachable points, the loop's wall time and rate, and per grid index ``(i, j)``
    the eigenvalues and the joint values (file order, radians) for verification.
    """
    data = _spec(spec_path)
    s = _scale(data)
    (la, lb) = data["limbs"]
    if (
        [len(la["joints"]), len(lb["joints"])] != [2, 3]
        or la["joints"][1].get("a", 0.0)
        or lb["joints"][2].get("a", 0.0)
    ):
        raise ValueError(f"{spec_path}: not a five-bar of the shape of specs/fivebar_a.yaml")
    O1, O5 = _base(la)[:2], _base(lb)[:2]
    (t1, _, L1, _), (t2, *_) = (_row(j, s) for j in la["joints"])
    (t5, _, L5, _), (t4, _, L4, _), (t3, *_) = (_row(j, s) for j in lb["joints"])
    # The file's configuration: the pins, the object's length and branch, and p in the object.
    P2 = O1 + L1 * np.array([math.cos(t1), math.sin(t1)])
    P4 = O5 + L5 * np.array([math.cos(t5), math.sin(t5)])
    P3 = P4 + L4 * np.array([math.cos(t5 + t4), math.sin(t5 + t4)])
    Lo = float(np.linalg.norm(P3 - P2))
    branch = math.copysign(1.0, _cross2(P4 - P2, P3 - P2))
    phi0 = math.atan2(P3[1] - P2[1], P3[0] - P2[0])
    r = np.asarray(data["object"]["position"], dtype=float)[:2] - P2
    px_loc = float(r[0] * math.cos(phi0) + r[1] * math.sin(phi0))
    py_loc = float(-r[0] * math.sin(phi0) + r[1] * math.cos(phi0))
    off2, off3 = t1 + t2 - phi0, t5 + t4 + t3 - phi0  # the welds' angles relative to the object

    ox1, oy1, ox5, oy5 = float(O1[0]), float(O1[1]), float(O5[0]), float(O5[1])
    j1s = [s * float(v) for v in j1_values]
    j5s = [s * float(v) for v in j5_values]
    out: dict[tuple[int, int], dict[str, Any]] = {}
    n = 0
    t0 = time.perf_counter()
    for i, a1 in enumerate(j1s):
        x2, y2 = ox1 + L1 * math.cos(a1), oy1 + L1 * math.sin(a1)
        for j, a5 in enumerate(j5s):
            x4, y4 = ox5 + L5 * math.cos(a5), oy5 + L5 * math.sin(a5)
            dx, dy = x4 - x2, y4 - y2
            d = math.hypot(dx, dy)
            if d > Lo + L4 or d < abs(Lo - L4) or d == 0.0:
                continue
            a = (Lo * Lo - L4 * L4 + d * d) / (2.0 * d)
            h = branch * math.sqrt(max(Lo * Lo - a * a, 0.0))
            ex, ey = dx / d, dy / d
            x3, y3 = x2 + a * ex - h * ey, y2 + a * ey + h * ex
            phi = math.atan2(y3 - y2, x3 - x2)
            a4 = math.atan2(y3 - y4, x3 - x4) - a5
            a2, a3 = phi + off2 - a1, phi + off3 - a5 - a4
            c, sn = math.cos(phi), math.sin(phi)
            px, py = x2 + c * px_loc - sn * py_loc, y2 + sn * px_loc + c * py_loc
            # rows: contact A force x, y; contact B force x, y; moments A, B. J's columns: j1, j5 | j2, j4, j3
            Ja = np.array(
                [[oy1 - y2, 0.0], [x2 - ox1, 0.0], [0.0, oy5 - y3], [0.0, x3 - ox5], [1.0, 0.0], [0.0, 1.0]]
            )
            Jp = np.array(
                [
                    [0.0, 0.0, 0.0],
                    [0.0, 0.0, 0.0],
                    [0.0, y4 - y3, 0.0],
                    [0.0, x3 - x4, 0.0],
                    [1.0, 0.0, 0.0],
                    [0.0, 1.0, 1.0],
                ]
            )
            G = np.array(
                [
                    [1.0, 0.0, 1.0, 0.0, 0.0, 0.0],
                    [0.0, 1.0, 0.0, 1.0, 0.0, 0.0],
                    [py - y2, x2 - px, py - y3, x3 - px, 1.0, 1.0],
                ]
            )
            kin, act, pas = indices(Ja, Jp, G)
            out[(i, j)] = {
                "kinematic": kin,
                "active_force": act,
                "passive_force": pas,
                "joints": (a1, a2, a5, a4, a3),
                "object": (px, py),
            }
            n += 1
    dt = time.perf_counter() - t0
    return {"points": n, "seconds": dt, "rate": _rate(n, dt), "eigenvalues": out}


# --- the Stewart platform -----------------------------------------------------------------------


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Row-wise cross products of (k, 3) arrays (``np.cross`` costs more than the rest of a row)."""
    return u[:, _YZX] * v[:, _ZXY] - u[:, _ZXY] * v[:, _YZX]


_YZX, _ZXY = np.array([1, 2, 0]), np.array([2, 0, 1])


def _rotation(w: np.ndarray) -> np.ndarray:
    """``exp(S(w))`` (Rodrigues)."""
    angle = math.sqrt(float(w @ w))
    if angle < 1e-300:
        return np.eye(3)
    k = w / angle
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


def _stewart_legs(data: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Base points ``b`` (6, 3), platform points ``a`` (world, at the file's configuration), leg
    lengths and leg names of a Stewart file of the shape of specs/stewart.yaml (three revolute
    joints with axes through the base point, twists -90 and 90 deg, then a prismatic joint along
    the leg, a spherical contact at its end)."""
    s = _scale(data)
    b, a, lengths, names = [], [], [], []
    for limb in data["limbs"]:
        rows = [_row(j, s) for j in limb["joints"]]
        kinds = [j["type"] for j in limb["joints"]]
        ok = kinds == ["revolute"] * 3 + ["prismatic"] and all(r[1] == 0 and r[2] == 0 for r in rows[:3])
        ok = ok and math.isclose(rows[0][3], -math.pi / 2) and math.isclose(rows[1][3], math.pi / 2)
        if not ok or rows[2][3] != 0 or rows[3][2] != 0:
            raise ValueError(f"limb {limb['name']}: not a Stewart leg of the shape of specs/stewart.yaml")
        T = np.eye(4)
        T[:3, 3] = _base(limb)
        for r in rows:
            T = T @ _dh(*r)
        b.append(_base(limb))
        a.append(T[:3, 3])
        lengths.append(rows[3][1])
        names.append(limb["joints"][3]["name"])
    return np.array(b), np.array(a), np.array(lengths), names


def _stewart_constraint(
    b: np.ndarray, a: np.ndarray, p: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``Ja`` (18x6), ``Jp`` (18x18) and ``G`` (6x18) of the platform with base points ``b`` and
    platform points ``a``, about ``p``: per leg, three force rows at ``a_i``; columns the six legs,
    then per leg its three revolute joints (axes z, the azimuth's normal, the leg itself)."""
    leg = a - b
    n = leg / np.linalg.norm(leg, axis=1)[:, None]
    az = np.arctan2(n[:, 1], n[:, 0])
    z0 = np.broadcast_to([0.0, 0.0, 1.0], leg.shape)
    z1 = np.column_stack([-np.sin(az), np.cos(az), np.zeros(6)])
    k = np.arange(6)
    Ja = np.zeros((6, 3, 6))
    Ja[k, :, k] = n
    Jp = np.zeros((6, 3, 6, 3))
    Jp[k, :, k, :] = np.stack([_cross(z0, leg), _cross(z1, leg), _cross(n, leg)], axis=2)
    r = a - p
    Gt = np.zeros((6, 3, 6))
    Gt[:, :, :3] = np.eye(3)
    Gt[:, 0, 4], Gt[:, 0, 5] = r[:, 2], -r[:, 1]  # v + w x r = v - S(r) w
    Gt[:, 1, 3], Gt[:, 1, 5] = -r[:, 2], r[:, 0]
    Gt[:, 2, 3], Gt[:, 2, 4] = r[:, 1], -r[:, 0]
    return Ja.reshape(18, 6), Jp.reshape(18, 18), Gt.reshape(18, 6).T


def stewart_loop(
    spec_path: str | Path, l1_values, l4_values, *, max_iter: int = 30, residual_tol: float = 1e-12
) -> dict[str, Any]:
    """Sweep the Stewart platform of ``spec_path`` over the lengths of legs 1 and 4 (l1 outer),
    the other legs free: per point a Gauss-Newton closure (minimum-norm steps) of the six leg
    equations ``|a_i - b_i| = l_i`` in the platform pose and the four free lengths, started from
    the previous point's solution; then ``J``, ``G`` about the platform's reference point and the
    three indices. A point that does not close within ``max_iter`` steps is skipped.

    Returns the closed points, the loop's wall time and rate, and per grid index ``(i, j)`` the
    eigenvalues and the closed pose (``p``, ``R``, leg lengths) for verification.
    """
    data = _spec(spec_path)
    b, a0, lengths, _ = _stewart_legs(data)
    p = np.asarray(data["object"]["position"], dtype=float)
    local = a0 - p  # the platform points in the platform frame (not rotated at the file)
    R = np.eye(3)
    lengths = lengths.copy()
    free = np.array([k not in (0, 3) for k in range(6)])
    slack = -np.eye(6)[:, free]  # d residual / d free length
    out: dict[tuple[int, int], dict[str, Any]] = {}
    n = 0
    t0 = time.perf_counter()
    for i, l1 in enumerate(l1_values):
        for j, l4 in enumerate(l4_values):
            lengths[0], lengths[3] = l1, l4
            pp, RR, ll = p.copy(), R.copy(), lengths.copy()
            for _ in range(max_iter + 1):
                rho = local @ RR.T
                leg = pp + rho - b
                dist = np.sqrt(np.einsum("ij,ij->i", leg, leg))
                res = dist - ll
                if np.abs(res).max() < residual_tol:
                    break
                u = leg / dist[:, None]
                Jr = np.hstack([u, _cross(rho, u), slack])
                step = -np.linalg.lstsq(Jr, res, rcond=None)[0]
                pp += step[:3]
                RR = _rotation(step[3:6]) @ RR
                ll[free] += step[6:]
            else:
                continue
            p, R, lengths = pp, RR, ll
            a = p + local @ R.T
            kin, act, pas = indices(*_stewart_constraint(b, a, p))
            out[(i, j)] = {
                "kinematic": kin,
                "active_force": act,
                "passive_force": pas,
                "p": p.copy(),
                "R": R.copy(),
                "lengths": lengths.copy(),
            }
            n += 1
    dt = time.perf_counter() - t0
    return {"points": n, "seconds": dt, "rate": _rate(n, dt), "eigenvalues": out}


def stewart_geometry(spec_path: str | Path) -> dict[str, Any]:
    """The Stewart file's base points, platform points in the platform frame, reference point and
    leg lengths (joint names included), for checking a closed pose."""
    data = _spec(spec_path)
    b, a0, lengths, names = _stewart_legs(data)
    p = np.asarray(data["object"]["position"], dtype=float)
    return {"b": b, "local": a0 - p, "p": p, "lengths": lengths, "legs": names}


# --- the PUMA 560 ---------------------------------------------------------------------------------


def _puma(data: dict[str, Any]) -> tuple[list[tuple[float, float, float]], np.ndarray, np.ndarray]:
    """``(d, a, alpha)`` of each revolute DH row, the base position and the object's reference
    point in the frame of the last link (from the file's configuration): the tool carried along
    with the flange."""
    (limb,) = data["limbs"]
    if limb.get("convention", "standard") != "standard" or any(
        j["type"] != "revolute" for j in limb["joints"]
    ):
        raise ValueError("the yardstick's PUMA needs a standard-DH all-revolute limb")
    s = _scale(data)
    rows = [_row(j, s) for j in limb["joints"]]
    T = np.eye(4)
    T[:3, 3] = _base(limb)
    for r in rows:
        T = T @ _dh(*r)
    p = np.append(np.asarray(data["object"]["position"], dtype=float), 1.0)
    tool = np.linalg.solve(T, p)[:3]
    return [(d, a, alpha) for _, d, a, alpha in rows], _base(limb), tool


def puma_loop(spec_path: str | Path, configs, *, keep: int = 5) -> dict[str, Any]:
    """Per configuration (rows of ``configs``, radians): DH forward kinematics, the 6x6 geometric
    Jacobian of the tool twist at the object's reference point (carried with the flange), and the
    kinematic eigenvalues ``eig(J J^T)`` with the force ones, their reciprocals.

    Returns the number of configurations, the loop's wall time, microseconds per configuration,
    and the eigenvalues (descending) of the first ``keep`` configurations.
    """
    data = _spec(spec_path)
    rows, base, tool = _puma(data)
    tool_h = np.append(tool, 1.0)
    configs = np.asarray(configs, dtype=float)
    out: dict[int, dict[str, np.ndarray]] = {}
    t0 = time.perf_counter()
    for k, q in enumerate(configs.tolist()):
        T = np.eye(4)
        T[:3, 3] = base
        origins, axes = [], []
        for theta, (d, a, alpha) in zip(q, rows, strict=True):
            origins.append(T[:3, 3])
            axes.append(T[:3, 2])
            T = T @ _dh(theta, d, a, alpha)
        p = (T @ tool_h)[:3]
        Z = np.array(axes)
        J = np.vstack([_cross(Z, p - np.array(origins)).T, Z.T])
        kin = np.linalg.eigvalsh(J @ J.T)[::-1]
        force = 1.0 / kin[::-1]
        if k < keep:
            out[k] = {"kinematic": kin, "force": force}
    dt = time.perf_counter() - t0
    n = len(configs)
    return {"configs": n, "seconds": dt, "us_per_config": 1e6 * dt / n if n else math.nan, "eigenvalues": out}


def puma_pinocchio(spec_path: str | Path, configs, *, keep: int = 5) -> dict[str, Any]:
    """The PUMA of :func:`puma_loop` in Pinocchio: a Model built from the DH table (revolute
    joints about z, each placed by the previous row's ``Tz(d) Tx(a) Rx(alpha)``, and a frame at
    the tool point), then per configuration ``computeJointJacobians``, ``getFrameJacobian`` in
    ``LOCAL_WORLD_ALIGNED`` and ``eigvalsh(J J^T)``. Same return shape as :func:`puma_loop`.

    Raises ImportError when Pinocchio (PyPI ``pin``) is not installed.
    """
    try:
        import pinocchio as pin
    except ImportError as exc:
        raise ImportError("puma_pinocchio needs Pinocchio: pip install pin") from exc
    data = _spec(spec_path)
    rows, base, tool = _puma(data)
    model = pin.Model()
    parent, placement = 0, pin.SE3(np.eye(3), base)
    for k, (d, a, alpha) in enumerate(rows):
        parent = model.addJoint(parent, pin.JointModelRZ(), placement, f"q{k + 1}")
        link = _dh(0.0, d, a, alpha)
        placement = pin.SE3(link[:3, :3], link[:3, 3])
    tip = placement * pin.SE3(np.eye(3), tool)
    frame = model.addFrame(pin.Frame("tool", parent, tip, pin.FrameType.OP_FRAME))
    pdata = model.createData()
    where = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    configs = np.asarray(configs, dtype=float)
    out: dict[int, dict[str, np.ndarray]] = {}
    t0 = time.perf_counter()
    for k, q in enumerate(configs):
        pin.computeJointJacobians(model, pdata, q)
        J = pin.getFrameJacobian(model, pdata, frame, where)
        kin = np.linalg.eigvalsh(J @ J.T)[::-1]
        if k < keep:
            out[k] = {"kinematic": kin, "force": 1.0 / kin[::-1]}
    dt = time.perf_counter() - t0
    n = len(configs)
    return {"configs": n, "seconds": dt, "us_per_config": 1e6 * dt / n if n else math.nan, "eigenvalues": out}


def main() -> None:
    """Print the yardstick's rates on the benchmark's grids."""
    root = Path(__file__).resolve().parent.parent / "specs"
    five = fivebar_loop(root / "fivebar_a.yaml", np.linspace(0.3, 0.9, 300), np.linspace(2.1, 2.7, 300))
    print(
        f"five-bar 300x300: {five['points']} points in {five['seconds']:.2f} s, {five['rate']:,.0f} points/s"
    )
    g = stewart_geometry(root / "stewart.yaml")
    l1, l4 = g["lengths"][0], g["lengths"][3]
    st = stewart_loop(
        root / "stewart.yaml", np.linspace(l1 - 0.05, l1 + 0.05, 40), np.linspace(l4 - 0.05, l4 + 0.05, 40)
    )
    print(f"Stewart 40x40: {st['points']} points in {st['seconds']:.2f} s, {st['rate']:,.0f} points/s")
    configs = np.random.default_rng(0).uniform(-math.pi, math.pi, (10_000, 6))
    pu = puma_loop(root / "puma560_standard_rad.yaml", configs)
    print(f"PUMA numpy: {pu['us_per_config']:.1f} us/config")
    try:
        pp = puma_pinocchio(root / "puma560_standard_rad.yaml", configs)
        print(f"PUMA Pinocchio: {pp['us_per_config']:.1f} us/config")
    except ImportError as exc:
        print(f"PUMA Pinocchio: skipped ({exc})")


if __name__ == "__main__":
    main()
