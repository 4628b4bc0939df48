"""The shadow of a velocity polytope on some task coordinates (:func:`manipcli.polytope.shadow`),
against a linear program of its definition: ``max dᵀ S u`` over the twists ``u`` that the
actuated rates within their limits produce, and against the zonotope's area by hand."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import yaml
from test_polytope import definition_lp, planar_3r, random_limits, task_jacobian

import manipcli
from manipcli import polytope

import mechanisms as M
from conftest import SPECS


def _check_support(mech: M.Mech, V: polytope.Polytope, keep: list[int], lo, hi, rng, n: int = 20) -> polytope.Polytope:
    """The shadow's support in ``n`` random directions equals the LP's (to 1e-8)."""
    S = np.eye(V.vertices.shape[1])[keep]
    P = polytope.shadow(V, keep)
    for _ in range(n):
        d = rng.normal(size=len(keep))
        d -= P.unbounded.T @ (P.unbounded @ d)
        d /= np.linalg.norm(d)
        status, want = definition_lp(mech, "velocity", lo, hi, S.T @ d)
        assert status == 0
        assert polytope.support(P, d) == pytest.approx(want, rel=1e-8, abs=1e-9)
    # and every halfspace supports it (its b is the LP's optimum in its normal)
    for row in P.halfspaces:
        a = row[:-1] / np.linalg.norm(row[:-1])
        status, want = definition_lp(mech, "velocity", lo, hi, S.T @ a)
        assert status == 0 and row[-1] / np.linalg.norm(row[:-1]) == pytest.approx(want, rel=1e-8, abs=1e-9)
    return P


@pytest.mark.parametrize("seed", range(4))
def test_a_planar_3r_arm_s_translation_and_rotation_shadows(seed):
    """The arm's twists (vx, vy, wz) = J q̇ over the box: the translation shadow is the zonotope
    of the generators g_i = (S J)_i (hi_i - lo_i), area Σ_{i<j} |det(g_i, g_j)|; the rotation
    shadow the segment of length Σ |J_wz,i| (hi_i - lo_i)."""
    rng = np.random.default_rng(seed)
    mech = planar_3r(rng)
    J = task_jacobian(mech)
    lo, hi = random_limits(rng, 3)
    V = polytope.velocity_polytope(manipcli.matrices(mech), lo, hi)
    P = _check_support(mech, V, [0, 1], lo, hi, rng)
    g = (J[:2] * (hi - lo)).T
    area = sum(abs(np.linalg.det(np.array([g[i], g[j]]))) for i, j in itertools.combinations(range(3), 2))
    assert P.dimension == 2 and P.unbounded.shape == (0, 2)
    assert P.volume == pytest.approx(area, rel=1e-9)
    R = _check_support(mech, V, [2], lo, hi, rng, n=2)
    assert R.dimension == 1 and R.volume == pytest.approx(float(np.sum(np.abs(J[2]) * (hi - lo))), rel=1e-9)


def test_an_unbounded_direction_is_projected():
    """A planar 2R with a pin at its tip: the velocity polytope is unbounded along wz (the
    object spins about the pin). Its rotation shadow is the whole line (a point plus one
    unbounded direction); its translation shadow the bounded parallelogram J [±q̇]."""
    mech = M.planar_2r(1.1, 0.7, 0.35, 1.3)
    qd = np.array([0.8, 1.7])
    V = polytope.velocity_polytope(manipcli.matrices(mech), -qd, qd)
    R = polytope.shadow(V, [2])
    assert R.unbounded.shape == (1, 1) and R.dimension == 0 and R.inscribed_radius["all"] == np.inf
    T = _check_support(mech, V, [0, 1], -qd, qd, np.random.default_rng(0))
    assert T.unbounded.shape == (0, 2) and T.volume == pytest.approx(V.volume, rel=1e-10)


@pytest.mark.parametrize("seed", range(3))
def test_the_five_bar_s_translation_shadow(seed):
    """The five-bar (two actuated rates, twists (vx, vy, wz) of its coupler): the polytope is
    flat (2-D in 3-D) and its translation shadow a full parallelogram of the plane."""
    rng = np.random.default_rng(seed)
    mech = yaml.safe_load((SPECS / "fivebar_a.yaml").read_text())
    lo, hi = random_limits(rng, 2)
    V = polytope.velocity_polytope(manipcli.matrices(mech), lo, hi)
    P = _check_support(mech, V, [0, 1], lo, hi, rng)
    assert P.dimension == 2 and len(P.vertices) == 4
    _check_support(mech, V, [2], lo, hi, rng, n=2)


def test_bad_components_are_refused():
    V = polytope.image_polytope(np.eye(2), np.eye(2), -1.0, 1.0)
    for keep in ([], [0, 0], [2]):
        with pytest.raises(manipcli.errors.AnalysisError, match="keep must name"):
            polytope.shadow(V, keep)


def slice_lp(mech: M.Mech, lo, hi, keep: list[int], d: np.ndarray) -> tuple[int, float]:
    """``max dᵀ S w`` over the force polytope's definition with the other components of ``w``
    zero: contact forces ``t``, ``w = -C_uᵀ t``, ``τ_a = -C_q,aᵀ t`` within ``[lo, hi]``,
    ``C_q,pᵀ t = 0`` (the passive joints unloaded) and ``(C_uᵀ t)_i = 0`` off ``keep``."""
    from scipy.optimize import linprog

    Cq, Cu, act = M.reference_constraint(mech)
    S = np.eye(Cu.shape[1])
    off = [i for i in range(Cu.shape[1]) if i not in keep]
    tau = -Cq[:, act].T
    eq = np.vstack([Cq[:, ~act].T, Cu[:, off].T])
    res = linprog(Cu @ (S[keep].T @ d), A_ub=np.vstack([tau, -tau]), b_ub=np.r_[hi, -np.asarray(lo)],
                  A_eq=eq, b_eq=np.zeros(len(eq)), bounds=[(None, None)] * len(Cq), method="highs")
    return res.status, (-res.fun if res.status == 0 else float("nan"))


def _check_slice(mech: M.Mech, lo, hi, task: str, keep: list[int], rng, n: int = 20) -> polytope.Polytope:
    P = polytope.task_polytope("force", manipcli.matrices(mech), lo, hi, task)
    assert P.vertices.shape[1] == len(keep)
    for _ in range(n):
        d = rng.normal(size=len(keep))
        d -= P.unbounded.T @ (P.unbounded @ d)
        d /= np.linalg.norm(d)
        status, want = slice_lp(mech, lo, hi, keep, d)
        assert status == 0
        assert polytope.support(P, d) == pytest.approx(want, rel=1e-8, abs=1e-9)
    return P


@pytest.mark.parametrize("seed", range(3))
def test_the_force_polytope_under_a_task_is_a_slice(seed):
    """A planar 3R arm welded to the object: the wrenches (fx, fy, mz) = -J⁻ᵀ τ over the box;
    under ``translation`` the forces with mz = 0 (a slice, not the shadow: it is smaller than
    the shadow wherever the polytope leans), under ``rotation`` the moments with no force."""
    rng = np.random.default_rng(seed)
    mech = planar_3r(rng)
    lo, hi = random_limits(rng, 3)
    T = _check_slice(mech, lo, hi, "translation", [0, 1], rng)
    full = polytope.force_polytope(manipcli.matrices(mech), lo, hi)
    assert T.dimension == 2 and T.volume < polytope.shadow(full, [0, 1]).volume
    R = _check_slice(mech, lo, hi, "rotation", [2], rng, n=2)
    assert R.dimension == 1


@pytest.mark.parametrize("seed", range(3))
def test_the_five_bar_s_task_polytopes(seed):
    """The five-bar: its velocity polytope on ``translation`` is the shadow (the LP above), its
    force polytope the slice by mz = 0 (the LP of the definition with that row added)."""
    rng = np.random.default_rng(seed)
    mech = yaml.safe_load((SPECS / "fivebar_a.yaml").read_text())
    lo, hi = random_limits(rng, 2)
    asm = manipcli.matrices(mech)
    V = polytope.task_polytope("velocity", asm, lo, hi, "translation")
    same = polytope.shadow(polytope.velocity_polytope(asm, lo, hi), [0, 1])
    assert V.volume == pytest.approx(same.volume, rel=1e-12)
    _check_support(mech, polytope.velocity_polytope(asm, lo, hi), [0, 1], lo, hi, rng, n=5)
    _check_slice(mech, lo, hi, "translation", [0, 1], rng)


# --- manip analyze --task T --polytopes: the projected polytopes in the result -----------------------


@pytest.mark.parametrize("task, kept", [("translation", ["vx", "vy"]), ("rotation", ["wz"])])
def test_analyze_projects_its_polytopes(task, kept):
    """The result's polytopes under --task are task_polytope's (whose numbers the tests above
    check against linear programs), in the kept coordinates; the command line gives them."""
    import json

    from typer.testing import CliRunner

    import manipcli
    from manipcli.cli import app
    from manipcli.polytope import task_polytope
    from manipcli.result import polytope_limits

    spec = SPECS / "fivebar_a_limits.yaml"
    r = manipcli.analyze(spec, task=task, polytopes=True)
    limits = polytope_limits(r.mechanism)
    d = r.to_dict()
    for name, kind in (("velocity_polytope", "velocity"), ("force_polytope", "force")):
        want = task_polytope(kind, r.assembly, *limits[name], task)
        got = r.polytopes[name]
        assert got.dimension == want.dimension and got.volume == pytest.approx(want.volume, rel=1e-12)
        assert d[name]["task_labels"] == (kept if kind == "velocity" else [{"vx": "fx", "vy": "fy", "wz": "mz"}[k] for k in kept])
        assert len(d[name]["vertices"][0]) == len(kept)
    full = manipcli.analyze(spec, polytopes=True).polytopes["velocity_polytope"]
    assert r.polytopes["velocity_polytope"].vertices.shape[1] < full.vertices.shape[1]
    out = CliRunner().invoke(app, ["analyze", str(spec), "--task", task, "--polytopes", "--format", "json"])
    assert out.exit_code == 0, out.output
    assert json.loads(out.stdout)["velocity_polytope"]["task_labels"] == kept
    # a sweep's rows project them too (tests/test_sweep_task_polytopes.py checks them row by row)
    swept = CliRunner().invoke(app, ["sweep", str(spec), "--vary", "j1=0.587204:0.587204:1", "--task", task, "--polytopes"])
    assert swept.exit_code == 0, swept.output
    row = dict(zip(*[line.split(",") for line in swept.stdout.splitlines()], strict=True))
    assert float(row["velocity_polytope.volume"]) == pytest.approx(r.polytopes["velocity_polytope"].volume, rel=1e-9)
