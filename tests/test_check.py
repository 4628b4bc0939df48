"""``manip check`` and the stored results it reads: a golden file is input, validated like a
mechanism file, with located messages and never an internal error (issue "Reliability", item 6)."""

from __future__ import annotations

import copy
import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

import manipcli
from manipcli import golden
from manipcli.cli import app
from manipcli.errors import FileError, InputError, ManipError
from manipcli.golden import Difference, compare, read_stored
from manipcli.result import dumps
from manipcli.source import parse

from conftest import GOLDEN, ROOT, SPECS, spec_file

SPEC = "specs/fivebar_a.yaml"
GOLDEN_TEXT = (GOLDEN / "fivebar_a.json").read_text(encoding="utf-8")


@pytest.fixture(autouse=True)
def _in_root(monkeypatch: pytest.MonkeyPatch) -> None:
    """Run from the repository, so that ``specs/fivebar_a.yaml`` is the path given, as a user would."""
    monkeypatch.chdir(ROOT)


def check(path: Path | str, *extra: str, spec: str = SPEC):
    return CliRunner().invoke(app, ["check", spec, "--golden", str(path), *extra])


def assert_refused(result) -> list[str]:
    """Exit 1 from the command itself (not an exception let through), its messages on stderr."""
    assert result.exit_code == 1, result.output
    assert isinstance(result.exception, SystemExit), repr(result.exception)
    assert "Traceback" not in result.output and "internal error" not in result.output
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert lines, "nothing on stderr"
    return lines


def at(text: str, marker: str, nth: int = 0) -> str:
    """``LINE:COL`` of the ``nth`` occurrence of ``marker`` in ``text`` (1-based, in characters)."""
    offset = -1
    for _ in range(nth + 1):
        offset = text.index(marker, offset + 1)
    line = text.count("\n", 0, offset) + 1
    return f"{line}:{offset - text.rfind(chr(10), 0, offset)}"


def write(tmp_path: Path, text: str | bytes, name: str = "golden.json") -> Path:
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def fresh() -> dict[str, Any]:
    """Today's result of specs/fivebar_a.yaml, as ``manip analyze --format json`` writes it."""
    return json.loads(dumps(manipcli.analyze(SPECS / "fivebar_a.yaml").to_dict()))


# --- each hostile golden file, through the command line -----------------------------------------

EIGENVALUE = json.dumps(json.loads(GOLDEN_TEXT)["kinematic"]["eigenvalues"][0])  # as the file writes it
assert EIGENVALUE in GOLDEN_TEXT


@pytest.mark.parametrize("token", ["NaN", "Infinity", "-Infinity"])
def test_a_non_json_constant_is_refused_at_its_key(tmp_path, token):
    text = GOLDEN_TEXT.replace(EIGENVALUE, token, 1)
    lines = assert_refused(check(write(tmp_path, text)))
    where = at(text, token)
    assert lines == [
        f"{tmp_path / 'golden.json'}:{where}: kinematic.eigenvalues[0]: {token} is not JSON "
        "(a stored result has null where a number is not finite)"
    ]


def test_every_non_json_constant_is_reported_in_file_order(tmp_path):
    text = GOLDEN_TEXT.replace(EIGENVALUE, "NaN").replace('"largest_dropped": null', '"largest_dropped": -Infinity')
    lines = assert_refused(check(write(tmp_path, text)))
    n_nan = text.count("NaN")
    assert len(lines) == n_nan + text.count("-Infinity") and n_nan == 3
    positions = [tuple(map(int, line.split(":")[1:3])) for line in lines]
    assert positions == sorted(positions)
    assert "rank.decisions[4].largest_dropped: -Infinity is not JSON" in lines[-1]


def test_deep_nesting_is_refused_without_a_recursion_error(tmp_path):
    lines = assert_refused(check(write(tmp_path, "[" * 100_000)))
    assert lines == [f"{tmp_path / 'golden.json'}:1:65: not a stored result: the JSON is nested more than 64 levels deep"]


def test_nesting_that_json_reads_but_is_too_deep_is_refused_at_its_key(tmp_path):
    text = GOLDEN_TEXT.replace('"warnings": []', '"warnings": [], "extra": ' + "[" * 70 + "]" * 70, 1)
    (line,) = assert_refused(check(write(tmp_path, text)))
    where = at(text, "[" * 70)
    col = int(where.split(":")[1]) + 63  # the 65th level: the 64th bracket of "extra"
    assert line.startswith(f"{tmp_path / 'golden.json'}:{where.split(':')[0]}:{col}: extra")
    assert line.endswith("nested more than 64 levels deep")


def test_a_5000_digit_integer_is_refused_at_its_key(tmp_path):
    text = GOLDEN_TEXT.replace('"q_a": 2', '"q_a": ' + "9" * 5000, 1)
    (line,) = assert_refused(check(write(tmp_path, text)))
    assert line == (
        f"{tmp_path / 'golden.json'}:{at(text, '9' * 5000)}: sizes.q_a: an integer of 5000 digits, "
        "over the limit of 100 digits"
    )


def test_a_number_beyond_the_range_of_a_double_is_refused(tmp_path):
    text = GOLDEN_TEXT.replace(EIGENVALUE, "1e400", 1)
    (line,) = assert_refused(check(write(tmp_path, text)))
    assert line.endswith(
        f":{at(text, '1e400')}: kinematic.eigenvalues[0]: the number 1e400 is out of the range of a double-precision float"
    )


def test_invalid_utf8_is_refused_at_the_byte(tmp_path):
    raw = GOLDEN_TEXT.encode().replace(b"fivebar-a", b"five\xffbar", 1)
    (line,) = assert_refused(check(write(tmp_path, raw)))
    where = at(GOLDEN_TEXT.replace("fivebar-a", "five?bar", 1), "?")
    assert line == f"{tmp_path / 'golden.json'}:{where}: the file is not UTF-8 text (byte 0xff); save it as UTF-8"


def test_a_file_over_the_size_limit_is_refused_before_it_is_read(tmp_path):
    path = write(tmp_path, b" " * (golden.MAX_BYTES + 1))
    (line,) = assert_refused(check(path))
    assert line == f"{path}: error: the file is {golden.MAX_BYTES + 1} bytes, over the limit of 10485760 bytes of a stored result"
    assert golden.MAX_BYTES == 10 * 1024 * 1024


@pytest.mark.parametrize(
    "content, what",
    [("[1, 2]", "a list"), ('"text"', "the text 'text'"), ("5", "5"), ("null", "null"), ("true", "true")],
)
def test_a_top_level_that_is_not_an_object_is_refused(tmp_path, content, what):
    path = write(tmp_path, "\n  " + content)
    (line,) = assert_refused(check(path))
    assert line == f"{path}:2:3: not a stored result of manip analyze: it holds {what}, not an object"


@pytest.mark.parametrize(
    "content, message",
    [
        ("", "error: the file is empty"),
        (" \n\t\n", "error: the file is empty"),
        ("not json", ":1:1: not a JSON file: Expecting value"),
        ('{"format": "manipcli.analysis/1",}', ":1:34: not a JSON file: Expecting property name enclosed in double quotes"),
        ('{"name": "x"}', ":1:1: not a stored result of manip analyze (no 'format' tag)"),
        ('{"format": 1}', ":1:12: format: not a stored result of manip analyze: must be manipcli.analysis/<version>, got 1"),
        (
            '{"format": "manipcli.matrices/1"}',
            ":1:12: format: not a stored result of manip analyze: must be manipcli.analysis/<version>, "
            "got the text 'manipcli.matrices/1'",
        ),
    ],
)
def test_text_that_is_not_a_stored_result_is_refused(tmp_path, content, message):
    path = write(tmp_path, content)
    (line,) = assert_refused(check(path))
    if message.startswith(":"):
        assert line == f"{path}{message}"
    else:
        assert line.startswith(f"{path}: {message}")


def test_a_missing_file_and_a_directory_are_refused(tmp_path):
    (line,) = assert_refused(check(tmp_path / "nope.json"))
    assert line == f"{tmp_path / 'nope.json'}: error: cannot read the stored result: No such file or directory"
    (line,) = assert_refused(check(tmp_path))
    assert line.startswith(f"{tmp_path}: error: cannot read the stored result: ")


def test_a_duplicate_key_is_refused_at_its_second_occurrence(tmp_path):
    text = GOLDEN_TEXT.replace('"dof": 2,', '"dof": 2, "dof": 3,', 1)
    (line,) = assert_refused(check(write(tmp_path, text)))
    first, second = at(text, '"dof"').split(":"), at(text, '"dof"', 1)
    assert line == (
        f"{tmp_path / 'golden.json'}:{second}: mobility.dof: duplicate key 'dof' "
        f"(first given at line {first[0]}, column {first[1]}); give each key once"
    )


# --- rank.tol ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "value, shown",
    [
        ("5.0", "5.0"),
        ("1", "1"),
        ("0", "0"),
        ("0.0", "0.0"),
        ("-1e-09", "-1e-09"),
        ("true", "true"),
        ("false", "false"),
        ("null", "null"),
        ('"1e-9"', "the text '1e-9'"),
        ("[1e-9]", "a list"),
        ('{"tol": 1e-9}', "an object"),
    ],
)
def test_a_stored_tol_outside_0_1_or_not_a_number_is_refused(tmp_path, value, shown):
    text = GOLDEN_TEXT.replace('"tol": 1e-09', f'"tol": {value}', 1)
    (line,) = assert_refused(check(write(tmp_path, text)))
    where = at(text, value, text.count(value, 0, text.index('"tol": ')))
    assert line == f"{tmp_path / 'golden.json'}:{where}: rank.tol: must be a number from 2.22e-16 (the machine precision) to below 1, got {shown}"


def test_the_stored_tol_is_used_and_tol_overrides_it(tmp_path):
    out = CliRunner().invoke(app, ["analyze", SPEC, "--format", "json", "--tol", "1e-6"])
    assert out.exit_code == 0, out.output
    path = write(tmp_path, out.stdout)
    assert json.loads(out.stdout)["rank"]["tol"] == 1e-6
    # The stored 1e-6 is used for the re-run: everything agrees, the threshold included.
    passed = check(path)
    assert passed.exit_code == 0, passed.output
    assert passed.stdout.endswith("(rtol 1e-07, atol 1e-10)\n")
    # --tol 1e-9 overrides it; the tolerance chosen for the re-run is no difference of the result.
    overridden = check(path, "--tol", "1e-9")
    assert overridden.exit_code == 0, overridden.output
    assert overridden.stdout.endswith("(rtol 1e-07, atol 1e-10, rank tol 1e-09)\n")
    # ... and --tol is checked as before.
    assert CliRunner().invoke(app, ["check", SPEC, "--golden", str(path), "--tol", "5"]).exit_code == 2


def test_a_tol_chosen_for_the_re_run_passes_against_the_shipped_golden_file():
    """The issue's case: ``manip check --tol`` could not pass, for ``rank.tol: 1e-09 → 1e-06``."""
    out = check(GOLDEN / "fivebar_a.json", "--tol", "1e-6")
    assert out.exit_code == 0, out.output
    assert "rank.tol" not in out.output and "rank.threshold" not in out.output


def test_a_tol_that_changes_the_result_still_fails_on_the_result_alone():
    """A tolerance so coarse that ranks change: the ranks and eigenvalues differ, the tolerance
    and the threshold it sets are not listed among the differences."""
    out = check(GOLDEN / "fivebar_a.json", "--tol", "0.5")
    assert out.exit_code == 1, out.output
    keys = [line.split(":")[0] for line in out.stdout.splitlines()]
    assert "mobility.dof" in keys and "kinematic.eigenvalues (length)" in keys
    assert "rank.tol" not in keys and "rank.threshold" not in keys


def test_compare_ignores_exactly_the_keys_named_and_still_wants_them_present():
    stored = {"rank": {"tol": 1e-9, "threshold": 2e-9, "scale": 2.0}, "tol": 1.0}
    now = {"rank": {"tol": 1e-6, "threshold": 2e-6, "scale": 2.0}, "tol": 2.0}
    assert [d.key for d in compare(stored, now)] == ["rank.tol", "rank.threshold", "tol"]
    assert [d.key for d in compare(stored, now, ignore=golden.RUN_TOLERANCE)] == ["tol"]
    del now["rank"]["tol"]
    assert [d.format() for d in compare(stored, now, ignore=golden.RUN_TOLERANCE)] == [
        "rank.tol: 1e-09 → (missing)",
        "tol: 1.0 → 2.0",
    ]


def test_tol_overrides_a_stored_tol_only_when_the_stored_one_is_valid(tmp_path):
    """A bad stored tol is refused even when --tol is given: the file is wrong either way."""
    text = GOLDEN_TEXT.replace('"tol": 1e-09', '"tol": 5.0', 1)
    (line,) = assert_refused(check(write(tmp_path, text), "--tol", "1e-9"))
    assert line.endswith("rank.tol: must be a number from 2.22e-16 (the machine precision) to below 1, got 5.0")


# --- the structure the comparison relies on --------------------------------------------------------


def test_every_structural_problem_is_reported_in_one_run_in_file_order(tmp_path, fresh):
    data = copy.deepcopy(fresh)
    data["planar"] = 1
    data["mobility"]["dof"] = "2"
    data["statics"] = [1, 2]
    data["kinematic"]["zero"] = 0.5
    data["active_force"]["eigenvalues"][0] = "x"
    data["passive_force"] = 5
    data["rank"]["decisions"][2]["rank"] = None
    data["warnings"] = [3]
    text = json.dumps(data, indent=2)
    lines = assert_refused(check(write(tmp_path, text)))
    keys = [line.split(": ")[1] for line in lines]
    assert keys == [
        "planar",
        "mobility.dof",
        "statics",
        "kinematic.zero",
        "active_force.eigenvalues[0]",
        "passive_force",
        "rank.decisions[2].rank",
        "warnings[0]",
    ]
    planar = text.index('"planar": ') + len('"planar": ')
    assert lines[0] == f"{tmp_path / 'golden.json'}:{golden._line_col(text, planar)[0]}:{golden._line_col(text, planar)[1]}: planar: must be true or false, got 1"
    assert lines[1].endswith("mobility.dof: must be a whole number, got the text '2'")
    assert lines[2].endswith("statics: must be an object, got a list")
    assert lines[3].endswith("kinematic.zero: must be a whole number, got 0.5")
    assert lines[4].endswith("active_force.eigenvalues[0]: must be a number or null, got the text 'x'")
    assert lines[5].endswith("passive_force: must be an object, got 5")
    assert lines[6].endswith("rank.decisions[2].rank: must be a whole number, got null")
    assert lines[7].endswith("warnings[0]: must be text, got 3")
    positions = [tuple(map(int, line.split(":")[1:3])) for line in lines]
    assert positions == sorted(positions) and all(line > 0 and col > 0 for line, col in positions)


def test_the_problems_are_located_in_the_order_of_the_file_not_of_the_tool(tmp_path, fresh):
    data = copy.deepcopy({"rank": {**fresh["rank"], "tol": 2}, **{k: v for k, v in fresh.items() if k != "rank"}})
    data["mobility"]["dof"] = True
    text = json.dumps(data)  # rank first, on one line
    lines = assert_refused(check(write(tmp_path, text)))
    assert [line.split(": ")[1] for line in lines] == ["rank.tol", "mobility.dof"]
    assert lines[0].startswith(f"{tmp_path / 'golden.json'}:1:{text.index('2, ') + 1}: ")


def test_unknown_keys_are_compared_not_refused(tmp_path, fresh):
    data = copy.deepcopy(fresh)
    data["future"] = {"anything": [1, "x", None, {"deep": True}]}
    data["kinematic"]["future_stat"] = "x"
    data["rank"]["future"] = [None]
    out = check(write(tmp_path, json.dumps(data, indent=2)))
    assert out.exit_code == 1 and isinstance(out.exception, SystemExit)
    assert sorted(out.stdout.splitlines()) == [
        'future: {"anything": [1, "x", null, {"deep": true}]} → (missing)',
        "kinematic.future_stat: 'x' → (missing)",
        "rank.future: [null] → (missing)",
    ]


def test_null_where_the_tool_writes_null_for_a_non_finite_number_is_accepted(fresh):
    assert any(d["largest_dropped"] is None for d in fresh["rank"]["decisions"])


def test_many_problems_are_cut_with_a_count(tmp_path):
    text = GOLDEN_TEXT.replace('"warnings": []', '"warnings": [], "x": [' + ", ".join(["NaN"] * 250) + "]")
    lines = assert_refused(check(write(tmp_path, text)))
    assert len(lines) == golden.MAX_PROBLEMS + 1
    assert lines[0].endswith("x[0]: NaN is not JSON (a stored result has null where a number is not finite)")
    assert lines[-2].split(": ")[1] == f"x[{golden.MAX_PROBLEMS - 1}]"
    assert lines[-1].endswith(f"150 more problems not shown (the first {golden.MAX_PROBLEMS} are listed above)")


def test_a_huge_key_is_cut_in_the_message(tmp_path):
    key = "k" * 100_000 + "\n"
    text = GOLDEN_TEXT.replace('"warnings": []', f'"warnings": [], {json.dumps(key)}: NaN')
    (line,) = assert_refused(check(write(tmp_path, text)))
    assert len(line) < 400 and "NaN is not JSON" in line


# --- a real process ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "content, message",
    [
        (GOLDEN_TEXT.replace(EIGENVALUE, "NaN", 1), "kinematic.eigenvalues[0]: NaN is not JSON"),
        ("[" * 100_000, ":1:65: not a stored result: the JSON is nested more than 64 levels deep"),
        (GOLDEN_TEXT.replace('"tol": 1e-09', '"tol": 5.0', 1), "rank.tol: must be a number from 2.22e-16 (the machine precision) to below 1, got 5.0"),
    ],
    ids=["nan", "deep", "tol"],
)
def test_a_hostile_golden_file_in_a_real_process(tmp_path, content, message):
    path = write(tmp_path, content)
    env = {k: v for k, v in os.environ.items() if k != "MANIP_DEBUG"}
    env["PYTHONPATH"] = str(ROOT)
    proc = subprocess.run(
        [sys.executable, "-m", "manipcli", "check", SPEC, "--golden", str(path)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 1, proc.stderr
    assert "Traceback" not in proc.stderr and "internal error" not in proc.stderr
    assert proc.stdout == ""
    (line,) = proc.stderr.splitlines()
    assert line.startswith(f"{path}:") and message in line


# --- real results still pass, and differences are still found ----------------------------------


@pytest.mark.parametrize("path", sorted(GOLDEN.glob("*.json")), ids=lambda p: p.stem)
def test_every_golden_file_passes_check_unchanged(path):
    out = check(path, spec=spec_file(path.stem).relative_to(ROOT).as_posix())
    assert out.exit_code == 0, out.output
    assert "matches" in out.stdout


@pytest.mark.parametrize("path", sorted(GOLDEN.glob("*.json")), ids=lambda p: p.stem)
def test_every_golden_file_is_read_as_json_reads_it(path):
    assert read_stored(path) == json.loads(path.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory) -> Path:
    """Today's results of every example, written as ``make golden`` writes them."""
    target = tmp_path_factory.mktemp("golden")
    golden.regenerate(SPECS, target)
    return target


@pytest.mark.parametrize("stem", sorted(p.stem for p in GOLDEN.glob("*.json")))
def test_every_result_written_today_passes_check(regenerated, stem):
    """The same as above, independent of whether golden/ has been regenerated after a change of
    the analysis: what the tool writes, its check accepts."""
    out = check(regenerated / f"{stem}.json", spec=spec_file(stem).relative_to(ROOT).as_posix())
    assert out.exit_code == 0, out.output


def test_a_result_just_written_passes(tmp_path):
    out = CliRunner().invoke(app, ["analyze", SPEC, "--format", "json", "--directions"])
    assert out.exit_code == 0, out.output
    passed = check(write(tmp_path, out.stdout))
    assert passed.exit_code == 0, passed.output


def test_a_perturbed_eigenvalue_fails_with_its_difference(tmp_path, fresh):
    data = copy.deepcopy(fresh)
    before = data["kinematic"]["eigenvalues"][1]
    data["kinematic"]["eigenvalues"][1] = before * 1.001
    out = check(write(tmp_path, json.dumps(data, indent=2)))
    assert out.exit_code == 1 and isinstance(out.exception, SystemExit)
    assert out.stdout.splitlines() == [f"kinematic.eigenvalues[1]: {before * 1.001!r} → {before!r}"]
    assert "1 difference(s) from" in out.stderr
    assert check(write(tmp_path, json.dumps(data)), "--rtol", "0.01").exit_code == 0


# --- compare on any JSON values ------------------------------------------------------------------


def test_compare_a_huge_integer_with_a_float_without_overflow():
    big = 10**400
    (d,) = compare({"x": big}, {"x": 1.0})
    assert d.key == "x" and d.stored == big
    assert d.format() == f"x: {big} → 1.0"
    (huge,) = compare({"x": 10**5000}, {"x": 1.0})  # beyond the digits Python writes
    assert huge.format() == "x: (an integer of about 5000 digits) → 1.0"
    assert compare({"x": 1.0}, {"x": big})[0].key == "x"
    assert compare({"x": big}, {"x": big}) == []
    assert compare({"x": big}, {"x": big + 1})[0].key == "x"
    assert compare([2], [2.0]) == []


def test_compare_non_finite_values_and_mixed_types():
    nan, inf = math.nan, math.inf
    assert [d.key for d in compare([nan, inf, -inf, None, True, "a"], [nan, inf, inf, 0, 1, "a"])] == [
        "[0]",
        "[2]",
        "[3]",
        "[4]",
    ]
    for d in compare({"a": [nan, 10**5000]}, {"a": [inf, 1e308]}):
        assert "\n" not in d.format()


def test_compare_deeply_nested_values_without_recursion():
    a: Any = 1.0
    b: Any = 2.0
    for _ in range(20_000):  # far beyond the recursion limit
        a, b = [a], [b]
    (d,) = compare({"x": a}, {"x": b})
    assert d.key == "x" + "[0]" * 20_000 and (d.stored, d.now) == (1.0, 2.0)
    assert compare(a, a) == []
    (missing,) = compare({"x": a}, {})
    assert "(missing)" in missing.format()


def test_compare_keeps_the_order_of_the_keys():
    stored = {"a": 1, "b": {"c": [1, 2], "d": 3}, "e": 4, "file": "x", "warnings": ["w"]}
    now = {"a": 2, "b": {"c": [1, 3], "z": 0}, "e": 4, "new": 5, "file": "y", "warnings": []}
    assert [d.key for d in compare(stored, now)] == ["a", "b.c[1]", "b.d", "b.z", "warnings (count)", "new"]


def test_a_difference_is_one_printable_line():
    d = Difference("we\nird\u202e\ud800", "a\nb", [math.nan])
    assert d.format().isprintable()


# --- the positions: checked against the mechanism loader, and on random JSON ------------------


def _paths(value: Any, path: tuple = ()):
    yield path, value
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _paths(v, (*path, k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _paths(v, (*path, i))


@pytest.mark.parametrize("path", sorted(GOLDEN.glob("*.json")), ids=lambda p: p.stem)
def test_the_positions_are_those_the_mechanism_loader_finds(path):
    """The YAML reader of mechanism files reads a golden file as YAML: its positions agree."""
    text = path.read_text(encoding="utf-8")
    src = parse(text, str(path))
    data = json.loads(text)
    paths = [p for p, _ in _paths(data)]
    index = golden._Index(text, str(path), set(paths))
    for p in paths:
        assert (index.problem(p, "").line, index.problem(p, "").col) == src.position(p), p


JSON = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(10**30), 10**30)
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.text(max_size=5),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=4), inner, max_size=4),
    max_leaves=25,
)


@settings(max_examples=300, deadline=None)
@given(JSON, st.sampled_from([None, 0, 1, 2, "\t"]), st.booleans())
def test_every_position_holds_its_value(value, indent, ascii_only):
    text = json.dumps(value, indent=indent, ensure_ascii=ascii_only)
    paths = dict(_paths(value))
    index = golden._Index(text, "x.json", set(paths))
    decoder = json.JSONDecoder()
    lines = text.split("\n")
    for p, v in paths.items():
        problem = index.problem(p, "")
        line = lines[problem.line - 1]
        offset = sum(len(s) + 1 for s in lines[: problem.line - 1]) + problem.col - 1
        assert line[problem.col - 1 :].startswith(text[offset : offset + 1])
        assert decoder.raw_decode(text, offset)[0] == v, p


# --- mutations of a real golden file: never an internal error ----------------------------------

BASE = json.loads(GOLDEN_TEXT)
NUMBER = re.compile(r"-?\d[\d.eE+-]*")
KEY_PATHS = [p for p, _ in _paths(BASE) if p]
HOSTILE = (
    JSON
    | st.integers()
    | st.sampled_from([10**200, -(10**200), 1e308, -0.0, 5e-324, "NaN", "", [], {}, 5.0, 0, 1])
)


def _apply(data: Any, path: tuple, change) -> Any:
    out = copy.deepcopy(data)
    parent = out
    for part in path[:-1]:
        parent = parent[part]
    change(parent, path[-1])
    return out


def assert_no_internal_error(result) -> None:
    assert result.exit_code in (0, 1), result.output
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    assert "Traceback" not in result.output and "internal error" not in result.output
    for line in result.stderr.splitlines():
        assert line.isprintable()


def _mutation_settings(n: int):
    return settings(max_examples=n, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@_mutation_settings(60)
@given(st.lists(st.sampled_from(KEY_PATHS), min_size=1, max_size=3))
def test_dropping_keys_never_gives_an_internal_error(tmp_path, paths):
    data = BASE
    for p in paths:
        try:
            data = _apply(data, p, lambda parent, k: parent.pop(k))
        except (KeyError, IndexError, TypeError, AttributeError):  # under a key dropped already
            continue
    assert_no_internal_error(check(write(tmp_path, json.dumps(data))))


@_mutation_settings(120)
@given(st.lists(st.tuples(st.sampled_from(KEY_PATHS), HOSTILE), min_size=1, max_size=3))
def test_changing_types_never_gives_an_internal_error(tmp_path, changes):
    data = BASE
    for p, value in changes:
        try:
            data = _apply(data, p, lambda parent, k, v=value: parent.__setitem__(k, v))
        except (KeyError, IndexError, TypeError, AttributeError):  # under a value changed already
            continue
    text = json.dumps(data)  # may hold NaN, Infinity and long integers: json.dumps writes them
    assert_no_internal_error(check(write(tmp_path, text)))


@_mutation_settings(120)
@given(
    st.lists(
        st.tuples(
            st.integers(0, len(GOLDEN_TEXT)),
            st.sampled_from(["NaN", "Infinity", "-Infinity", "1e999", "9" * 400, "[" * 80, '"', ",", "\x00", "\udcff"]),
            st.booleans(),
        ),
        min_size=1,
        max_size=4,
    )
)
def test_inserting_tokens_in_the_text_never_gives_an_internal_error(tmp_path, edits):
    text = GOLDEN_TEXT
    for offset, token, replace_number in edits:
        offset = min(offset, len(text))
        if replace_number:  # replace the number that starts at or after the offset, if any
            m = NUMBER.search(text, offset)
            if m:
                text = text[: m.start()] + token + text[m.end() :]
                continue
        text = text[:offset] + token + text[offset:]
    raw = text.encode("utf-8", errors="surrogateescape")  # "\udcff" becomes the byte 0xff
    assert_no_internal_error(check(write(tmp_path, raw)))


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=200) | st.text(max_size=200).map(str.encode))
def test_read_stored_on_any_bytes_raises_only_its_own_errors(tmp_path_factory, raw):
    path = tmp_path_factory.mktemp("any") / "golden.json"
    path.write_bytes(raw)
    try:
        data = read_stored(path)
    except (InputError, FileError) as exc:
        problems = exc.problems if isinstance(exc, InputError) else []
        assert all(p.file == str(path) and p.format().isprintable() for p in problems)
    else:
        assert golden.is_result(data)


@settings(max_examples=200, deadline=None)
@given(HOSTILE, HOSTILE)
def test_compare_never_fails_on_json_values(a, b):
    for d in compare({"k": a}, {"k": b}):
        assert "\n" not in d.format()


def test_a_golden_file_that_validates_runs_the_check(tmp_path, fresh):
    """Everything read_stored accepts is compared: no error comes from the comparison."""
    data = copy.deepcopy(fresh)
    data["kinematic"]["eigenvalues"] = [None, 10**90]
    data["sizes"]["q_a"] = 10**99
    out = check(write(tmp_path, json.dumps(data)))
    assert_no_internal_error(out)
    assert out.exit_code == 1
    assert {line.split(": ")[0] for line in out.stdout.splitlines()} == {
        "sizes.q_a",
        "kinematic.eigenvalues[0]",
        "kinematic.eigenvalues[1]",
    }


def test_manip_errors_only(tmp_path):
    """The library raises ManipError subclasses for every bad golden file, as the CLI expects."""
    for content in ["[" * 100_000, "NaN", '{"format": 5}', "\xff"]:
        path = write(tmp_path, content.encode("latin-1") if content == "\xff" else content)
        with pytest.raises(ManipError):
            read_stored(path)


# --- the capacity polytopes: recomputed when the stored result holds them ----------------------


def test_check_recomputes_the_polytopes_only_when_the_stored_result_has_them(tmp_path, monkeypatch):
    """A stored result with polytopes is checked with them (a changed vertex is a difference);
    the same file's result stored without them is checked without computing any."""
    spec = "specs/fivebar_a_limits.yaml"
    stored = json.loads((GOLDEN / "fivebar_a_limits.json").read_text(encoding="utf-8"))
    assert "velocity_polytope" in stored and "force_polytope" in stored
    assert check(GOLDEN / "fivebar_a_limits.json", spec=spec).exit_code == 0
    moved = copy.deepcopy(stored)
    moved["velocity_polytope"]["vertices"][0][0] += 0.01
    out = check(write(tmp_path, json.dumps(moved), "moved.json"), spec=spec)
    assert out.exit_code == 1 and "velocity_polytope.vertices[0][0]" in out.stdout
    bare = {k: v for k, v in stored.items() if k not in ("velocity_polytope", "force_polytope")}
    import manipcli.polytope

    def never(*args, **kwargs):
        raise AssertionError("a polytope computed that the stored result does not hold")

    monkeypatch.setattr(manipcli.polytope, "velocity_polytope", never)
    monkeypatch.setattr(manipcli.polytope, "force_polytope", never)
    out = check(write(tmp_path, json.dumps(bare), "bare.json"), spec=spec)
    assert out.exit_code == 0 and "matches" in out.stdout, out.output


def test_a_stored_not_computed_polytope_is_checked_as_one(tmp_path):
    """A stored ``{"not_computed": ...}`` (a limit missing on j5) is what the re-run gives; the
    same result stored with another reason differs at that key."""
    text = (SPECS / "fivebar_a_limits.yaml").read_text(encoding="utf-8").replace("a: 1.362410, velocity_limit: 1,", "a: 1.362410,")
    spec = write(tmp_path, text, "m.yaml")
    out = CliRunner().invoke(app, ["analyze", str(spec), "--polytopes", "--format", "json"])
    assert out.exit_code == 0, out.output
    data = json.loads(out.stdout)
    assert data["velocity_polytope"] == {"not_computed": "the actuated joint 'j5' has no velocity_limit"}
    assert check(write(tmp_path, out.stdout), spec=str(spec)).exit_code == 0
    data["velocity_polytope"]["not_computed"] = "something else"
    out = check(write(tmp_path, json.dumps(data)), spec=str(spec))
    assert out.exit_code == 1 and "velocity_polytope.not_computed" in out.stdout
