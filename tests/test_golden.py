"""Stored results of specs/: every example has one, and today's analysis agrees with it."""

from __future__ import annotations

import copy
import json

import pytest

import manipcli
from manipcli.golden import DEFAULT_ATOL, DEFAULT_RTOL, compare, is_result
from manipcli.result import POLYTOPES, has_limits

from conftest import GOLDEN, SPEC_FILES, SPECS


def test_every_spec_has_a_golden_file_and_back():
    specs = {p.stem for p in SPEC_FILES}
    golden = {p.stem for p in GOLDEN.glob("*.json")}
    assert specs == golden


@pytest.mark.parametrize("spec", SPEC_FILES, ids=lambda p: p.stem)
def test_analysis_agrees_with_stored_result(spec):
    """As ``manip check`` compares: with the polytopes where the stored result has them. Those
    that have them are the files that give an actuator limit (the rule of ``make golden``)."""
    stored = json.loads((GOLDEN / f"{spec.stem}.json").read_text())
    assert is_result(stored)
    with_polytopes = any(name in stored for name in POLYTOPES)
    assert with_polytopes == has_limits(manipcli.load(spec).mechanism)
    now = manipcli.analyze(spec, polytopes=with_polytopes).to_dict()
    diffs = compare(stored, now, rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL)
    assert not diffs, "\n".join(d.format() for d in diffs)


def test_regenerate_writes_the_polytopes_of_the_files_with_limits(tmp_path):
    """``make golden`` on two examples, with and without limits: the stored results have the
    polytopes where the file gives limits, and they are the stored ones."""
    from manipcli.golden import regenerate

    specs = tmp_path / "specs"
    specs.mkdir()
    for stem in ("fivebar_a", "fivebar_a_limits"):
        (specs / f"{stem}.yaml").write_text((SPECS / f"{stem}.yaml").read_text())
    regenerate(specs, tmp_path / "golden")
    bare, limits = (json.loads((tmp_path / "golden" / f"{s}.json").read_text()) for s in ("fivebar_a", "fivebar_a_limits"))
    assert not any(name in bare for name in POLYTOPES) and all(name in limits for name in POLYTOPES)
    stored = json.loads((GOLDEN / "fivebar_a_limits.json").read_text())
    assert compare(stored, limits) == []


def test_compare_finds_a_perturbed_number_a_missing_key_and_a_changed_count():
    stored = manipcli.analyze(SPECS / "fivebar_a.yaml").to_dict()
    now = copy.deepcopy(stored)
    assert compare(stored, now) == []
    now["kinematic"]["eigenvalues"][0] *= 1 + 10 * DEFAULT_RTOL
    now["mobility"]["dof"] = 3
    del now["statics"]["structural"]
    now["passive_force"]["eigenvalues"].append(1.0)
    keys = {d.key for d in compare(stored, now)}
    assert keys == {
        "kinematic.eigenvalues[0]",
        "mobility.dof",
        "statics.structural",
        "passive_force.eigenvalues (length)",
    }


def test_compare_accepts_a_change_within_tolerance():
    stored = manipcli.analyze(SPECS / "fivebar_b.yaml").to_dict()
    now = copy.deepcopy(stored)
    now["kinematic"]["eigenvalues"][1] *= 1 + 0.1 * DEFAULT_RTOL
    assert compare(stored, now) == []


@pytest.mark.parametrize("spec", SPEC_FILES, ids=lambda p: p.stem)
def test_stored_length_scale_is_the_spread_about_the_centroid(spec):
    """``rank.length_scale`` of every golden file against the reference kinematics of
    ``tests/mechanisms.py`` (DH chains and contact frames written from the interface, not the
    package's): the largest distance of a joint origin or contact point from their centroid.
    The eigenvalues of the same files are held against brute force in test_examples."""
    import numpy as np

    import mechanisms as M

    mech = M.read_spec(spec)
    points = [o for limb in mech["limbs"] for o, _, _ in M.chain(mech, limb)[1]]
    points += [M.contact_frame(mech, c)[0] for c in mech["contacts"]]
    P = np.array(points)
    k = 2 if mech.get("planar") else 3
    centre = P.mean(axis=0)
    spread = float(np.linalg.norm(P[:, :k] - centre[:k], axis=1).max())
    stored = json.loads((GOLDEN / f"{spec.stem}.json").read_text())
    assert stored["rank"]["length_scale"] == pytest.approx(spread if spread > 0 else 1.0, rel=1e-12)
