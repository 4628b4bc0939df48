"""The compiled validator and its cache (:mod:`manipcli.validation`), against Pydantic itself.

The reference is ``Mechanism.model_validate``, the validator that Pydantic builds from the
models in the usual way. On every shipped example and on a few thousand mangled copies of
them, the cached validator gives the same mechanism or the same errors, and records give the
same values, problems and analysis as the models' instances. The cache is checked for what
can go wrong with it: missing, corrupt, stale, naming objects it must not, unwritable, off.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from pydantic import ValidationError

import manipcli
from manipcli import validation
from manipcli.checks import _plain
from manipcli.errors import InputError
from manipcli.loader import load_data
from manipcli.model import Mechanism
from manipcli.validation import validate_mechanism, validate_record

from conftest import SPECS

SPEC_FILES = sorted(SPECS.glob("*.yaml"))


@pytest.fixture(autouse=True)
def _fresh_cache(tmp_path, monkeypatch):
    """Each test starts with an empty cache directory and no compiled validator."""
    monkeypatch.setenv("MANIPCLI_CACHE_DIR", str(tmp_path / "cache"))
    validation._validators.clear()
    yield
    validation._validators.clear()


def _outcome(validate, data):
    """("ok", values) or ("error", Pydantic's errors), comparable across validators."""
    try:
        return "ok", _plain(validate(data))
    except ValidationError as exc:
        errors = exc.errors(include_url=False)
        for err in errors:  # an exception in the context equals only itself: compare its text
            err["ctx"] = {k: f"{type(v).__name__}: {v}" for k, v in err.get("ctx", {}).items()}
        return "error", errors


JUNK = [None, True, -1, 0, 2.5, float("nan"), "text", "", [], [1], [1.0, 2.0], [[1.0]], {}, {"x": 1}, "revolute"]


def _mangle(data: dict, rng: np.random.Generator) -> dict:
    """A copy of ``data`` with a few keys replaced by junk, deleted or added."""
    data = copy.deepcopy(data)
    for _ in range(int(rng.integers(1, 4))):
        node, key = data, None
        while True:  # walk down to a random leaf or inner node
            keys = list(node) if isinstance(node, dict) else list(range(len(node)))
            if not keys:
                break
            pick = keys[int(rng.integers(len(keys)))]
            child = node[pick]
            if not isinstance(child, dict | list) or not child or rng.random() < 0.3:
                key = pick
                break
            node = child
        if key is None:
            continue
        action = rng.random()
        if action < 0.6:
            node[key] = copy.deepcopy(JUNK[int(rng.integers(len(JUNK)))])
        elif action < 0.8 and isinstance(node, dict):
            del node[key]
        elif isinstance(node, dict):
            node["unknown_" + str(key)] = 1
    return data


def _spec_data() -> list[dict]:
    return [yaml.safe_load(path.read_text()) for path in SPEC_FILES]


def test_cached_validator_agrees_with_pydantic_on_every_example():
    for data in _spec_data():
        ok, values = _outcome(validate_mechanism, data)
        assert ok == "ok"
        assert (ok, values) == _outcome(Mechanism.model_validate, data)
        assert (ok, values) == _outcome(validate_record, data)


def test_cached_validator_agrees_with_pydantic_on_mangled_files():
    rng = np.random.default_rng(0)
    base = _spec_data()
    kinds = set()
    for k in range(1500):
        data = _mangle(base[k % len(base)], rng)
        reference = _outcome(Mechanism.model_validate, data)
        kinds.add(reference[0])
        assert _outcome(validate_mechanism, data) == reference, data
        assert _outcome(validate_record, data) == reference, data
    assert kinds == {"ok", "error"}


def _problems_or_result(data: dict, records: bool):
    try:
        loaded = load_data(data, records=records)
    except InputError as exc:
        return "problems", [p.format() for p in exc.problems]
    return "result", manipcli.analyze(loaded).to_dict(directions=True)


def test_records_give_the_same_problems_and_analysis_as_models():
    rng = np.random.default_rng(1)
    base = _spec_data()
    cases = base + [_mangle(base[k % len(base)], rng) for k in range(600)]
    kinds = set()
    for data in cases:
        reference = _problems_or_result(data, records=False)
        kinds.add(reference[0])
        assert _problems_or_result(data, records=True) == reference, data
    assert kinds == {"problems", "result"}


def test_a_record_reads_like_the_model():
    data = yaml.safe_load((SPECS / "stewart.yaml").read_text())
    model, record = validate_mechanism(data), validate_record(data)
    assert type(model) is Mechanism and type(record) is not Mechanism
    assert [j.name for _, _, j in record.joints] == [j.name for _, _, j in model.joints]
    assert record.angle_scale == model.angle_scale
    assert record.limbs[0].base.position == model.limbs[0].base.position
    assert record.weights.Wu == model.weights.Wu
    assert record == validate_record(data) and record != validate_record({**data, "name": "other"})
    with pytest.raises(AttributeError, match="read-only"):
        record.name = "changed"
    assert repr(record).startswith("Mechanism(name=")


def test_defaults_made_by_factories_are_the_same_for_records():
    data = yaml.safe_load((SPECS / "fivebar_a.yaml").read_text())
    data.pop("weights", None)
    for limb in data["limbs"]:
        limb.pop("base", None)
    model, record = validate_mechanism(data), validate_record(data)
    assert _plain(record) == _plain(model)
    assert _plain(record.weights) == {"Wu": None, "Wq": None, "Ww": None, "Wtau": None}
    assert _plain(record.limbs[1].base) == {"position": None, "rpy": None, "matrix": None}
    assert type(record.limbs[0].base).__name__ == "Base" and record.limbs[0].base is not record.limbs[1].base


def test_the_first_validation_writes_the_cache_and_later_ones_read_it(monkeypatch):
    data = yaml.safe_load((SPECS / "fivebar_a.yaml").read_text())
    path = Path(validation.cache_file())
    assert not path.exists()
    validate_record(data)
    stored = json.loads(path.read_text())
    assert stored["format"] == validation.FORMAT
    validation._validators.clear()

    def no_generation():
        raise AssertionError("the schema was generated again instead of read from the cache")

    monkeypatch.setattr(validation, "core_schema", no_generation)
    for validate in (validate_record, validate_mechanism):
        assert _outcome(validate, data)[0] == "ok"
        assert _outcome(validate, {**data, "planar": "yes"})[0] == "error"


@pytest.mark.parametrize(
    "content",
    [
        "not json",
        "[]",
        '{"format": "manipcli.validator/0", "schema": {}, "config": {}}',
        '{"format": "manipcli.validator/1"}',
        '{"format": "manipcli.validator/1", "schema": {"type": "nonsense"}, "config": {}}',
        '{"format": "manipcli.validator/1", "schema": {"type": "model", "cls": {"$model": "Nope"}}, "config": {}}',
        '{"format": "manipcli.validator/1", "schema": {"type": "model", "cls": {"$model": "np"}}, "config": {}}',
        '{"format": "manipcli.validator/1", "schema": {"type": "int"}, "config": {"x": {"$function": "__builtins__"}}}',
    ],
    ids=range(8),
)
def test_a_bad_cache_costs_time_not_correctness(content):
    validation._validators.clear()
    path = Path(validation.cache_file())
    path.parent.mkdir(parents=True)
    path.write_text(content)
    data = yaml.safe_load((SPECS / "fivebar_b.yaml").read_text())
    bad = {**data, "planar": "yes"}
    for validate in (validate_mechanism, validate_record):
        assert _outcome(validate, data) == _outcome(Mechanism.model_validate, data)
        assert _outcome(validate, bad) == _outcome(Mechanism.model_validate, bad)


def test_a_cache_that_names_a_foreign_object_is_not_followed():
    """References resolve only in manipcli.model: a stored import of another module is refused."""
    refs = validation.ModelRefs()
    for node in ({"$model": "BaseModel"}, {"$function": "Field"}, {"$model": "Annotated"}):
        try:
            value = refs.decode(node)
        except (validation.Unsupported, AttributeError):
            continue
        assert getattr(value, "__module__", "").startswith(("manipcli", "pydantic", "typing"))
    with pytest.raises(AttributeError):
        refs.decode({"$function": "os"})
    with pytest.raises(validation.Unsupported):
        validation.RecordRefs().decode({"$function": "Field"})
    with pytest.raises(validation.Unsupported):
        validation.RecordRefs().decode({"$method": ["Weights", "model_validate"]})


def test_the_cache_can_be_off_or_unwritable(monkeypatch, tmp_path):
    data = yaml.safe_load((SPECS / "fivebar_a.yaml").read_text())
    monkeypatch.setenv("MANIPCLI_CACHE_DIR", "")
    assert validation.cache_file() is None
    assert _outcome(validate_record, data)[0] == "ok"
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    monkeypatch.setenv("MANIPCLI_CACHE_DIR", str(blocker / "cache"))
    validation._validators.clear()
    assert _outcome(validate_record, data) == _outcome(Mechanism.model_validate, data)


def test_the_cache_is_named_after_the_models_source_and_versions(monkeypatch, tmp_path):
    before = validation.fingerprint()
    assert before == validation.fingerprint()
    for name in validation.SCHEMA_SOURCES:
        (tmp_path / name).write_bytes((Path(validation.HERE) / name).read_bytes())
    monkeypatch.setattr(validation, "HERE", str(tmp_path))
    assert validation.fingerprint() == before
    (tmp_path / "model.py").write_text((tmp_path / "model.py").read_text() + "\n# an edit\n")
    assert validation.fingerprint() != before
    monkeypatch.setattr(validation.pydantic_core, "__version__", "0.0.0")
    (tmp_path / "model.py").write_bytes((Path(validation.__file__).parent / "model.py").read_bytes())
    assert validation.fingerprint() != before


def test_the_stored_schema_round_trips():
    schema, config = validation.core_schema()
    data = json.loads(json.dumps(validation.encode(schema)))
    assert validation.ModelRefs().decode(data) == schema
    assert validation.encode(config) == config
