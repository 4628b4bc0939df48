"""The registry of analyses and the warnings as data.

* the registry lists what the analysis computes and what the outputs show, in their order;
* the names the output modules still keep of their own agree with it (until they read it);
* a warning is a notice: its text made once from a code and numbers, the same text as before,
  carried to worker processes as data, said of another index without rewriting its text.
"""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

import manipcli
from manipcli import registry
from manipcli.notices import TEMPLATES, Notice

SPECS = Path(__file__).resolve().parent.parent / "specs"


def test_the_analysis_computes_the_indices_of_the_registry_in_its_order():
    r = manipcli.analyze(SPECS / "fivebar_a.yaml")
    assert tuple(r.indices) == registry.INDEX_NAMES
    data = r.to_dict()
    keys = [k for k in data if k in registry.INDEX or k in registry.POLYTOPE]
    assert keys == list(registry.INDEX_NAMES)  # no polytope unless asked


def test_the_json_has_the_polytopes_of_the_registry_with_their_task_spaces():
    r = manipcli.analyze(SPECS / "fivebar_a_limits.yaml", polytopes=True)
    data = r.to_dict()
    names = [k for k in data if k in registry.POLYTOPE]
    assert names == [e.name for e in registry.POLYTOPES]
    for entry in registry.POLYTOPES:
        assert data[entry.name]["task_labels"] == entry.task_labels(r.assembly)
        assert entry.build.__name__ == entry.function
    assert data["velocity_polytope"]["task_labels"] == ["vx", "vy", "wz"]
    assert data["force_polytope"]["task_labels"] == ["fx", "fy", "mz"]


def test_each_index_has_its_spaces_and_its_directions_live_there():
    r = manipcli.analyze(SPECS / "fivebar_a.yaml")
    data = r.to_dict(directions=True)
    for entry in registry.INDICES:
        want = r.assembly.twist_labels if entry.kinematic else r.assembly.wrench_labels
        assert data[entry.name]["task_labels"] == list(want)
        assert (entry.task, entry.joint) == (("twist", "velocity") if entry.kinematic else ("wrench", "torque"))
    assert registry.KINEMATIC_INDICES == ("kinematic", "kinematic_active", "kinematic_passive")
    assert set(registry.KINEMATIC_INDICES) | set(registry.FORCE_INDICES) == set(registry.INDEX_NAMES)


def test_the_names_the_output_modules_keep_agree_with_the_registry():
    """The names render.py, picture.py, files_csv.py and sweep.py use are the registry's."""
    from manipcli import analysis, render, result, sweep
    from manipcli import files_csv as batch

    assert analysis.INDEX_NAMES == registry.INDEX_NAMES
    assert analysis.KINEMATIC_INDICES == registry.KINEMATIC_INDICES
    assert result.SPACES == registry.SPACES
    assert result.POLYTOPES == registry.POLYTOPE_LIMITS
    assert render.INDEX_TITLES == registry.INDEX_TITLES
    assert render.FORCE_INDICES == registry.FORCE_INDICES
    assert sweep.SUMMARY == registry.INDEX_STATISTICS
    assert sweep.POLYTOPE_MEASURES == registry.POLYTOPE_MEASURES
    assert batch.INDEX_COLUMNS == registry.INDEX_COUNTS
    picture = pytest.importorskip("manipcli.picture")
    assert {k: dict(v) for k, v in picture.STYLE.items()} == registry.STYLE
    assert picture.POLYTOPE_OF == registry.POLYTOPE_OF


def test_the_sweep_columns_of_each_analysis():
    indices, polytopes, compliance, closure = registry.ANALYSES[:4]
    assert compliance.on_request and compliance.column_names()[0] == "internal_force.min"
    assert closure.on_request and closure.column_names() == ["closure.force_closure", "closure.epsilon", "closure.margin"]
    assert indices.column_names()[:7] == [f"kinematic.{c}" for c in ("min", "max", "isotropy", "volume", "zero", "infinite", "eigenvalues")]
    assert polytopes.on_request and not indices.on_request
    assert polytopes.column_names()[-1] == "force_polytope.unbounded"


def test_an_unknown_name_is_refused_with_the_choices():
    with pytest.raises(KeyError, match="choose among kinematic, active_force"):
        registry.index("kinematics")
    with pytest.raises(KeyError, match="velocity_polytope, force_polytope"):
        registry.polytope("wrench_polytope")


@pytest.mark.parametrize(
    ("missing", "text"),
    [
        ([], "no actuated joint has a velocity_limit"),
        (["j1"], "the actuated joint 'j1' has no velocity_limit"),
        (["j1", "j5"], "the actuated joints 'j1', 'j5' have no velocity_limit"),
    ],
)
def test_the_missing_limit_sentence(missing, text):
    assert registry.polytope("velocity_polytope").missing_reason(missing) == text
    assert manipcli.result.missing_limits_reason("velocity_limit", missing) == text


# --- warnings as data ---------------------------------------------------------------------------


def test_every_warning_of_a_hyperstatic_mechanism_is_a_notice_with_its_numbers():
    r = manipcli.analyze(SPECS / "hyperstatic_parallelogram.yaml")
    notices = [w for w in r.warnings if isinstance(w, Notice)]
    assert notices == r.warnings  # every one
    hyper = [w for w in notices if w.code == "hyperstatic"]
    assert len(hyper) == 1 and hyper[0].data["count"] == r.statics["hyperstatic"] > 0
    assert str(hyper[0]).startswith(f"the system is hyperstatic: {r.statics['hyperstatic']} contact force")
    assert r.to_dict()["warnings"][-len(notices):] == [str(w) for w in notices]


def test_a_notice_is_its_text_and_travels_as_its_data():
    w = Notice("not_zero", index="kinematic", value=1.23456e-5, largest=2.5)
    assert w == "kinematic: an eigenvalue expected to vanish is 1.23e-05 (largest 2.5); a rank decision is close to the tolerance"
    back = pickle.loads(pickle.dumps(w))
    assert type(back) is Notice and back == w and back.code == "not_zero" and dict(back.data) == dict(w.data)
    other = w.renamed("kinematic_active")
    assert other == "kinematic_active" + w[len("kinematic"):]
    assert other.about == "kinematic_active" and other.data["value"] == w.data["value"]
    assert w.as_dict() == {"code": "not_zero", "index": "kinematic", "value": 1.23456e-5, "largest": 2.5}
    import orjson

    assert orjson.loads(orjson.dumps([w])) == [str(w)]


def test_every_code_formats():
    """Each template, given its data, makes text (no key missing, no format error)."""
    margin = Notice("rank_margin", matrix="J_a", rank=2, margin=3.0, threshold=1e-9)
    samples = {
        "rank_margin": {"matrix": "J_a", "rank": 2, "margin": 3.0, "threshold": 1e-9},
        "negative_dimension": {},
        "hyperstatic": {"count": 1},
        "not_zero": {"index": "kinematic", "value": 1e-3, "largest": 1.0},
        "not_infinite": {"index": "passive_force", "value": 1e5},
        "wide_span": {"index": "kinematic", "decades": 13, "largest": 1e10, "smallest": 1e-4},
        "ill_conditioned": {"index": "kinematic", "condition": 1e9, "digits": 7},
        "near_singularity": {"decision": margin, "matrix": "J_a", "kept": 1e-8, "relative": 1e-8, "threshold": 1e-9, "indices": ("kinematic",)},
        "lost_directions": {"indices": (("kinematic", 1, 1, 0),)},
        "not_computed": {"polytope": "velocity_polytope", "reason": "no actuated joint has a velocity_limit"},
        # compliance
        "compliance_unstable": {"count": 1},
        "setpoint_locked": {"joint": "j1"},
        "setpoint_free": {},
        "rigid_hyperstatic": {"count": 1},
        "preload_passive": {"joints": ["j2"]},
        "closure_solver": {"problem": "force closure", "message": "numerical difficulties"},
    }
    assert set(samples) == set(TEMPLATES)
    for code, data in samples.items():
        assert str(Notice(code, **data))
    near = Notice("near_singularity", **samples["near_singularity"])
    assert near.startswith(str(margin) + "; the configuration is close to a singularity: J_a keeps")
    alone = Notice("near_singularity", **{**samples["near_singularity"], "decision": None})
    assert "(10 times the rank threshold 1e-09)" in alone


def test_an_eigenproblem_shared_by_indices_warns_of_each_under_its_name():
    """A 2R arm welded at its tip: kinematic, kinematic_active and kinematic_passive are one
    pencil (no redundancy, no indeterminacy), solved once; a joint weight of condition 1e9 makes
    it ill-conditioned, and the warning is said of each index, the same numbers, its own name."""
    J = np.array([[-1.0, -1.0], [1.0, 0.0], [1.0, 1.0]])
    an = manipcli.analyze_matrices(J, np.zeros((3, 0)), np.eye(3), Wq=[1.0, 1e9])
    said = [w for w in an.warnings if w.code == "ill_conditioned"]
    assert [w.about for w in said] == ["kinematic", "kinematic_active", "kinematic_passive"]
    first = said[0]
    assert first.data["condition"] >= 1e9 and first.data["digits"] == 6
    for w in said[1:]:
        assert {k: v for k, v in w.data.items() if k != "index"} == {k: v for k, v in first.data.items() if k != "index"}
        assert w == w.about + first[len("kinematic"):]
    # the force indices use Ww and Wtau (identity): no warning
    assert not [w for w in an.warnings if w.about in registry.FORCE_INDICES]


def test_the_closure_analysis_has_its_entry_and_columns():
    closure = next(a for a in registry.ANALYSES if a.name == "closure")
    assert closure.module == "manipcli.friction" and closure.on_request
    assert closure.column_names() == ["closure.force_closure", "closure.epsilon", "closure.margin"]
