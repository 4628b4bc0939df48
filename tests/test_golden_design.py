"""The stored design sweeps (golden/designs): each equals a new run of its arguments, compared
numerically, and the comparison finds a changed number."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from manipcli.golden import check_designs, compare, design_goldens, design_output, read_stored_design

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = ROOT / "golden"


def test_there_are_stored_design_sweeps_with_outputs():
    pairs = design_goldens(GOLDEN)
    assert {a.stem for a, _ in pairs} >= {"two_link_design", "fivebar_design"}
    assert all(out.is_file() for _, out in pairs)


def test_each_stored_design_sweep_equals_a_new_run():
    found = check_designs(GOLDEN, ROOT)
    assert found and all(not diffs for diffs in found.values()), found


def test_a_changed_gci_is_a_difference():
    args, out = design_goldens(GOLDEN)[0]
    stored = read_stored_design(out)
    changed = copy.deepcopy(stored)
    row = next(r for r in changed["designs"] if r["gci"] is not None)
    row["gci"] *= 1 + 1e-5
    assert [d.key for d in compare(changed, design_output(args, ROOT))] == [f"designs[{row['design']}].gci"]


def test_a_failing_run_says_which_file(tmp_path):
    (tmp_path / "bad.args").write_text("specs/fivebar_a.yaml --param A.j1.zz=1:2:2 --vary j1=0:1:3\n")
    with pytest.raises(ValueError, match="bad.args: manip design failed"):
        design_output(tmp_path / "bad.args", ROOT)


def test_the_stored_json_is_the_command_s():
    _, out = design_goldens(GOLDEN)[0]
    assert json.loads(out.read_text())["format"].startswith("manipcli.design/")
