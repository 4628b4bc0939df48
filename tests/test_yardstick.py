"""The benchmark's yardstick (bench/yardstick.py) computes what manipcli computes: the same points
reached, the same eigenvalues, on small grids. Only then is "manipcli points/s / yardstick
points/s" a ratio of two ways of doing one job."""

from __future__ import annotations

import copy
import math
import sys

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose

import manipcli
from manipcli.loader import load_data, load_file
from manipcli.sweep import Sweep, Vary

import mechanisms as M
from conftest import ROOT, SPECS

sys.path.insert(0, str(ROOT / "bench"))
import yardstick as Y  # noqa: E402

INDICES = ("kinematic", "active_force", "passive_force")


def assert_eigenvalues(expected: np.ndarray, got: np.ndarray, what: str) -> None:
    """Equal to 1e-8 relative (zeros to 1e-12 of the largest)."""
    assert got.shape == expected.shape, what
    assert_allclose(
        got, expected, rtol=1e-8, atol=1e-12 * max(1.0, float(np.abs(expected).max(initial=0))), err_msg=what
    )


def load_yaml(name: str) -> dict:
    with open(SPECS / name, encoding="utf-8") as fh:
        return yaml.safe_load(fh)


GRID = 6
J1, J5 = (0.3, 0.9), (2.1, 2.7)


@pytest.fixture(scope="module")
def fivebar_grid() -> tuple[dict, dict]:
    """The sweep's closed points and the yardstick's result on the same 6x6 grid."""
    sweep = Sweep(load_file(str(SPECS / "fivebar_a.yaml")), [Vary("j1", *J1, GRID), Vary("j5", *J5, GRID)])
    closed = {divmod(p.index, GRID): p for p in sweep.points() if p.status == "ok"}
    got = Y.fivebar_loop(SPECS / "fivebar_a.yaml", np.linspace(*J1, GRID), np.linspace(*J5, GRID))
    return closed, got


def test_fivebar_matches_the_sweep(fivebar_grid):
    closed, got = fivebar_grid
    assert got["points"] == len(got["eigenvalues"]) < GRID * GRID  # the grid meets the unreachable region
    assert got["rate"] > 0
    assert set(closed) <= set(got["eigenvalues"])  # the yardstick skips only points that cannot close
    for ij, point in closed.items():
        mine = got["eigenvalues"][ij]
        turn = np.asarray(mine["joints"]) - point.joints
        assert_allclose(np.angle(np.exp(1j * turn)), 0.0, atol=1e-9, err_msg=f"joints at {ij}")
        assert_allclose(mine["object"], point.object_point[:2], atol=1e-9)
        for name in INDICES:
            assert_eigenvalues(point.analysis.indices[name].eigenvalues, mine[name], f"{name} at {ij}")


def test_the_sweep_closes_every_reachable_point(fivebar_grid):
    """Both count the same points: the circles meet exactly where the sweep closes the loop."""
    closed, got = fivebar_grid
    missed = sorted(set(got["eigenvalues"]) - set(closed))
    assert not missed, f"reachable grid points (j1 index, j5 index) the sweep did not close: {missed}"


def test_fivebar_reproduces_the_file():
    data = load_yaml("fivebar_a.yaml")
    (t1, _), (t5, *_) = ([j["theta"] for j in limb["joints"]] for limb in data["limbs"])
    got = Y.fivebar_loop(SPECS / "fivebar_a.yaml", [t1], [t5])["eigenvalues"][(0, 0)]
    ref = manipcli.analyze(str(SPECS / "fivebar_a.yaml"))
    for name in INDICES:
        assert_eigenvalues(ref[name].eigenvalues, got[name], name)


def puma_at(data: dict, q: np.ndarray) -> dict:
    """The PUMA file at joint angles ``q`` (radians), its tool point carried with the flange
    (computed with the reference kinematics of tests/mechanisms.py)."""
    out = copy.deepcopy(data)
    limb = out["limbs"][0]
    T0 = M.chain(data, data["limbs"][0])[0][-1]
    for joint, value in zip(limb["joints"], q, strict=True):
        joint["theta"] = float(value)
    T = M.chain(out, limb)[0][-1]
    tool = np.linalg.solve(T0, np.append(data["object"]["position"], 1.0))
    out["object"]["position"] = (T @ tool)[:3].tolist()
    return out


def test_puma_matches_analyze():
    spec = SPECS / "puma560_standard_rad.yaml"
    data = load_yaml("puma560_standard_rad.yaml")
    q0 = [j["theta"] for j in data["limbs"][0]["joints"]]
    configs = np.vstack([q0, np.random.default_rng(3).uniform(-math.pi, math.pi, (3, 6))])
    got = Y.puma_loop(spec, configs, keep=len(configs))
    assert got["configs"] == 4 and got["us_per_config"] > 0
    for k, q in enumerate(configs):
        ref = manipcli.analyze(load_data(puma_at(data, q)))
        assert_eigenvalues(
            ref["kinematic"].eigenvalues, got["eigenvalues"][k]["kinematic"], f"kinematic at {k}"
        )
        for name in ("active_force", "passive_force"):
            assert_eigenvalues(ref[name].eigenvalues, got["eigenvalues"][k]["force"], f"{name} at {k}")


def test_pinocchio_matches_the_numpy_loop():
    pytest.importorskip("pinocchio")
    spec = SPECS / "puma560_standard_rad.yaml"
    configs = np.random.default_rng(5).uniform(-math.pi, math.pi, (4, 6))
    ours = Y.puma_loop(spec, configs, keep=4)["eigenvalues"]
    theirs = Y.puma_pinocchio(spec, configs, keep=4)["eigenvalues"]
    for k in range(4):
        for name in ("kinematic", "force"):
            assert_eigenvalues(ours[k][name], theirs[k][name], f"{name} at {k}")


def stewart_at(data: dict, closed: dict, geometry: dict) -> dict:
    """The Stewart file at a closed pose of the yardstick: each leg's first two angles point it
    at its platform point, its prismatic joint has the closed length."""
    out = copy.deepcopy(data)
    a = closed["p"] + geometry["local"] @ closed["R"].T
    out["object"]["position"] = closed["p"].tolist()
    for limb, b, ai, length in zip(out["limbs"], geometry["b"], a, closed["lengths"], strict=True):
        n = (ai - b) / np.linalg.norm(ai - b)
        limb["joints"][0]["theta"] = math.degrees(math.atan2(n[1], n[0]))
        limb["joints"][1]["theta"] = math.degrees(math.acos(n[2]))
        limb["joints"][3]["d"] = float(length)
    return out


def test_stewart_closes_and_matches_analyze():
    spec = SPECS / "stewart.yaml"
    g = Y.stewart_geometry(spec)
    l1, l4 = g["lengths"][0], g["lengths"][3]
    l1s, l4s = np.linspace(l1 - 0.05, l1 + 0.05, 3), np.linspace(l4 - 0.05, l4 + 0.05, 3)
    got = Y.stewart_loop(spec, l1s, l4s)
    assert got["points"] == 9 and set(got["eigenvalues"]) == {(i, j) for i in range(3) for j in range(3)}
    for (i, j), closed in got["eigenvalues"].items():
        R, lengths = closed["R"], closed["lengths"]
        assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        legs = np.linalg.norm(closed["p"] + g["local"] @ R.T - g["b"], axis=1)
        assert np.abs(legs - lengths).max() < 1e-10
        assert abs(lengths[0] - l1s[i]) < 1e-10 and abs(lengths[3] - l4s[j]) < 1e-10
    # at the file's own leg lengths: the file's configuration, manipcli's eigenvalues
    at_file = Y.stewart_loop(spec, [l1], [l4])["eigenvalues"][(0, 0)]
    assert_allclose(at_file["p"], g["p"], rtol=0, atol=0)
    assert_allclose(at_file["R"], np.eye(3), rtol=0, atol=0)
    ref = manipcli.analyze(str(spec))
    for name in INDICES:
        assert_eigenvalues(ref[name].eigenvalues, at_file[name], f"{name} at the file")
    # and at a closed pose off the file's (the platform turned, the free legs changed)
    data = load_yaml("stewart.yaml")
    corner = got["eigenvalues"][(2, 0)]
    ref = manipcli.analyze(load_data(stewart_at(data, corner, g)))
    for name in INDICES:
        assert_eigenvalues(ref[name].eigenvalues, corner[name], f"{name} at (2, 0)")
