"""What a sweep's CSV rows are checked against: ``manipcli.analyze`` of each row's
configuration, written as a mechanism file (shared by tests/test_sweep.py and
tests/test_closure.py)."""

from __future__ import annotations

import copy
import csv
import io
from typing import Any

import numpy as np

import manipcli
from manipcli.analysis import INDEX_NAMES
from manipcli.sweep import sweep_text


def at_configuration(mech: dict, names: list[str], q: np.ndarray, p: np.ndarray) -> dict:
    """The mechanism file ``mech`` with its joint variables set to ``q`` (file units, in the
    order of ``names``) and its reference point to ``p``: the configuration of a sweep point,
    written as a file."""
    out = copy.deepcopy(mech)
    for limb in out["limbs"]:
        for joint in limb["joints"]:
            if joint["type"] == "fixed":
                continue
            joint["d" if joint["type"] == "prismatic" else "theta"] = float(q[names.index(joint["name"])])
    out["object"]["position"] = [float(x) for x in p[: len(out["object"]["position"])]]
    return out


def assert_csv_rows_equal_analyze(mech: dict, sw: Any) -> None:
    """Each closed CSV row of the sweep ``sw`` of ``mech`` (at least 80 % of the rows) against
    ``manipcli.analyze`` of its configuration: the same mobility dimensions and infinite
    counts, the eigenvalues (as written, shortest round-trip) to 1e-12 of the index's largest."""
    rows = list(csv.DictReader(io.StringIO("".join(sweep_text("csv", sw, sw.lines("csv"))))))
    names = sw.structure.joint_names
    k = 2 if sw.mech.planar else 3
    closed = [row for row in rows if row["status"] == "ok"]
    assert len(closed) >= 0.8 * len(rows)
    for row in closed:
        q = np.array([float(row[n]) for n in names])
        p = np.array([float(row[f"object.{a}"]) for a in "xyz"[:k]])
        assert_row_equals(row, manipcli.analyze(at_configuration(mech, names, q, p)), 1e-12)


def assert_row_equals(row: dict[str, str], ref: Any, rel: float) -> None:
    """One CSV row of a sweep against the result ``ref`` of its configuration: the same mobility
    dimensions and infinite counts, each index's eigenvalues to ``rel`` of its largest."""
    for key, value in ref.mobility.items():
        assert int(row[f"mobility.{key}"]) == value, (key, row["point"])
    for name in INDEX_NAMES:
        lam = np.array([float(x) for x in row[f"{name}.eigenvalues"].split(";") if x])
        want = ref[name].eigenvalues
        assert lam.shape == want.shape, (name, row["point"])
        if want.size:
            assert np.max(np.abs(lam - want)) <= rel * np.max(np.abs(want)), (name, row["point"])
        assert int(row[f"{name}.infinite"]) == ref[name].infinite
