"""Bad input: every kind ends in ``FILE:LINE:COL: path: message`` on stderr, exit 1, no traceback.

Most cases are the five-bar file with one thing edited. A case names where the problem must be
reported by a *needle*, a piece of the edited text that occurs in it exactly once and starts at
the offending key or value, so that the expected line and column do not depend on the comments
at the top of the example file.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest
from typer.testing import CliRunner

import manipcli.source
from manipcli.cli import app

from conftest import ROOT, SPECS

FIVEBAR = (SPECS / "fivebar_a.yaml").read_text(encoding="utf-8")
SPATIAL = FIVEBAR.replace("planar: true", "planar: false")
assert SPATIAL != FIVEBAR


def edit(old: str, new: str, text: str = FIVEBAR) -> str:
    """``text`` with the single occurrence of ``old`` replaced by ``new``."""
    assert text.count(old) == 1, f"{old!r} occurs {text.count(old)} times"
    return text.replace(old, new)


def contact_a(spec: str, text: str = FIVEBAR) -> str:
    """``text`` with contact cA replaced by the flow mapping ``{spec}``."""
    return edit("{name: cA, limb: A, type: complete}", "{" + spec + "}", text)


def with_weights(spec: str, text: str = FIVEBAR) -> str:
    return text + f"weights: {spec}\n"


def position_of(text: str, needle: str, nth: int = 1) -> tuple[int, int]:
    """1-based line and column (in characters) of the ``nth`` occurrence of ``needle``."""
    index = -1
    for _ in range(nth):
        index = text.index(needle, index + 1)
    before = text[:index]
    return before.count("\n") + 1, index - (before.rfind("\n") + 1) + 1


# lol1 holds 9 strings, lolk 9 aliases of lol(k-1): lol6 alone expands to about 600 000 values.
LAUGHS = f"lol1: &lol1 [{', '.join(['lol'] * 9)}]\n" + "".join(
    f"lol{k}: &lol{k} [{', '.join([f'*lol{k - 1}'] * 9)}]\n" for k in range(2, 10)
)


@dataclass(frozen=True)
class Case:
    id: str
    text: str | bytes
    where: str | tuple[int, int]  # a needle, or (line, col)
    path: str | None  # the dotted key path; None for a problem of the whole file
    message: str  # a fragment of the expected message
    at: int = 0  # where in the needle the reported position is

    def position(self) -> tuple[int, int]:
        if isinstance(self.where, tuple):
            return self.where
        text = self.text if isinstance(self.text, str) else self.text.decode("utf-8", errors="replace")
        assert text.count(self.where) == 1, f"needle {self.where!r} is not unique"
        line, col = position_of(text, self.where)
        return line, col + self.at


CASES = [
    # --- reading and YAML ------------------------------------------------------------------
    Case("yaml-unclosed-flow", edit("limbs:\n", "limbs: [\n"), "- name: A", None, "YAML syntax error"),
    Case("yaml-missing-colon", edit("planar: true", "planar true"), "angle_unit", None, "could not find expected ':'"),
    Case("yaml-bad-indent", edit("  - name: B", "   - name: B"), "- name: B", None, "expected '-' indicator"),
    Case("yaml-reserved-character", edit("name: fivebar-a", "name: @fivebar"), "@fivebar", None, "'@' cannot start a value; put the value in quotes"),
    Case("yaml-colon-in-value", edit("name: fivebar-a", "name: fivebar: a"), ": a\n", None, "a ': ' inside a value"),
    Case("yaml-undefined-alias", edit("position: [2, 0, 0]", "position: *p2"), "*p2", None, "the alias *p2 has no anchor"),
    Case("tab-indentation", edit("  position: [1.556485", "\tposition: [1.556485"), "\tposition", None, "tab"),
    Case(
        "duplicate-yaml-key",
        edit("planar: true\n", "planar: true\nplanar: false\n"),
        "planar: false",
        "planar",
        "duplicate key 'planar' (first given at line",
    ),
    Case(
        "duplicate-yaml-key-nested",
        edit("a: 1.092033}", "a: 1.092033, a: 2}"),
        "a: 2}",
        "limbs[0].joints[0].a",
        "duplicate key 'a'",
    ),
    Case("several-documents", FIVEBAR + "---\nname: second\n", "---", None, "more than one YAML document"),
    Case("top-level-list", "- name: A\n- name: B\n", (1, 1), None, "must be a mapping of keys"),
    Case("top-level-scalar", "fivebar\n", (1, 1), None, "not the text 'fivebar'"),
    Case("empty-file", "", (1, 1), None, "the file is empty"),
    Case("blank-file", "  \n\n   \n", (1, 1), None, "the file is empty"),
    Case("comment-only-file", "# a mechanism\n  # to come\n", (1, 1), None, "only comments"),
    Case("nul-character", edit("name: fivebar-a", "name: five\x00bar-a"), "\x00", None, "U+0000"),
    Case("control-character", edit("name: fivebar-a", "name: five\x1bbar-a"), "\x1b", None, "U+001B"),
    Case(
        "non-utf8-byte",
        edit("name: fivebar-a", "name: fivebar-\udce9").encode("utf-8", errors="surrogateescape"),
        "\ufffd",
        None,
        "not UTF-8 text (byte 0xe9)",
    ),
    Case("utf16-file", FIVEBAR.encode("utf-16"), (1, 1), None, "not UTF-8 text (byte 0xff)"),
    Case("billion-laughs", LAUGHS, "lol6:", "lol6", "expands to more than"),
    Case(
        "recursive-alias",
        edit("object:\n  position: [1.556485, 0.697793, 0]", "object: &o\n  position: *o"),
        "&o",
        "object.position",
        "recursive alias",
    ),
    Case(
        "merge-key",
        edit("base: {position: [2, 0, 0]}", "base: {<<: *b0}", edit("base: {position: [0, 0, 0]}", "base: &b0 {position: [0, 0, 0]}")),
        "<<",
        "limbs[1].base",
        "merge keys (<<) are not supported",
    ),
    Case(
        "python-tag",
        edit("a: 1.092033", "a: !!python/object/apply:os.system [echo]"),
        "!!python",
        "limbs[0].joints[0].a",
        "the tag !!python/object/apply:os.system is not supported",
    ),
    Case("custom-tag", edit("a: 1.092033", "a: !meters 1.092033"), "!meters", "limbs[0].joints[0].a", "tag !meters"),
    Case("set-tag", edit("a: 1.092033", "a: !!set {x}"), "!!set", "limbs[0].joints[0].a", "tag !!set"),
    Case("key-is-a-list", edit("planar: true", "[planar]: true"), "[planar]", None, "a key must be a plain name"),
    Case("nested-too-deep", "name: " + "[" * 80 + "]" * 80 + "\n", (1, 6 + 65), "name", "nested more than 64 levels"),
    Case("octal-looking-number", edit("a: 1.092033", "a: 010"), "010", "limbs[0].joints[0].a", "must be a number, got the text '010'"),
    Case("sexagesimal-number", edit("a: 1.092033", "a: 1:30"), "1:30", "limbs[0].joints[0].a", "got the text '1:30'"),
    # --- keys and types (Pydantic) -----------------------------------------------------------
    Case(
        "unknown-key-joint",
        edit("theta: 0.587204", "thetta: 0.587204"),
        "thetta",
        "limbs[0].joints[0].thetta",
        "unknown key 'thetta'; did you mean 'theta'? (allowed here: name, type, actuated, theta, d, a, alpha, origin, axis, child, ",
    ),
    Case(
        "unknown-key-top",
        edit("planar: true\n", "planar: true\nunits: SI\n"),
        "units",
        "units",
        "unknown key 'units' (allowed here: name, planar, angle_unit, length_unit, object, limbs, contacts, weights)",
    ),
    Case(
        "unknown-key-contact",
        contact_a("name: cA, limb: A, type: point, normals: [0, 1]"),
        "normals",
        "contacts[0].normals",
        "did you mean 'normal'?",
    ),
    Case(
        "unknown-key-base",
        edit("base: {position: [0, 0, 0]}", "base: {position: [0, 0, 0], rotation: [0, 0, 0]}"),
        "rotation",
        "limbs[0].base.rotation",
        "(allowed here: position, rpy, matrix)",
    ),
    Case("string-for-number", edit("a: 1.092033", "a: 'abc'"), "'abc'", "limbs[0].joints[0].a", "must be a number, got the text 'abc'"),
    Case("quoted-number", edit("theta: 0.587204", "theta: '0.587204'"), "'0.587204'", "limbs[0].joints[0].theta", "must be a number"),
    Case("null-for-number", edit("a: 1.092033", "a: ~"), "~", "limbs[0].joints[0].a", "must be a number, got nothing (null)"),
    Case("bool-for-number", edit("a: 1.092033", "a: true"), "true}", "limbs[0].joints[0].a", "must be a number, got true"),
    Case(
        "number-for-bool",
        edit("actuated: true, theta: 0.587204", "actuated: 1, theta: 0.587204"),
        "1, theta",
        "limbs[0].joints[0].actuated",
        "must be true or false, got 1",
    ),
    Case("string-for-bool", edit("planar: true", "planar: 'yes'"), "'yes'", "planar", "must be true or false"),
    Case("list-for-scalar", edit("a: 1.092033", "a: [1, 2]"), "[1, 2]", "limbs[0].joints[0].a", "must be a number, got a list"),
    Case("mapping-for-scalar", edit("theta: 0.587204", "theta: {deg: 30}"), "{deg: 30}", "limbs[0].joints[0].theta", "got a mapping"),
    Case("scalar-for-list", edit("position: [2, 0, 0]", "position: 2"), "2}\n    joints:", "limbs[1].base.position", "must be a list, got 2"),
    Case("string-for-list", edit("position: [2, 0, 0]", "position: '2, 0, 0'"), "'2, 0, 0'", "limbs[1].base.position", "must be a list"),
    Case("list-for-mapping", edit("base: {position: [2, 0, 0]}", "base: [2, 0, 0]"), "[2, 0, 0]", "limbs[1].base", "must be a mapping of keys"),
    Case("number-for-name", edit("name: fivebar-a", "name: 5"), "5\n", "name", "must be text, got 5 (put it in quotes"),
    Case("empty-joint-name", edit("{name: j1,", "{name: '',"), "'',", "limbs[0].joints[0].name", "must not be empty"),
    Case("float-link", edit("link: 3", "link: 3.0"), "3.0", "contacts[1].link", "must be a whole number (the link's index) or a link's name, got 3.0"),
    Case("string-in-vector", edit("position: [2, 0, 0]", "position: [2, x, 0]"), "x, 0]", "limbs[1].base.position[1]", "must be a number, got the text 'x'"),
    Case("vector-too-long", edit("position: [2, 0, 0]", "position: [2, 0, 0, 0]"), "[2, 0, 0, 0]", "limbs[1].base.position", "at most 3 items, got 4"),
    Case("vector-too-short", edit("position: [2, 0, 0]", "position: [2]"), "[2]", "limbs[1].base.position", "at least 2 items, got 1"),
    Case("rpy-two-angles", edit("position: [2, 0, 0]}", "position: [2, 0, 0], rpy: [0, 0]}"), "[0, 0]}", "limbs[1].base.rpy", "at least 3 items, got 2"),
    Case(
        "matrix-three-rows",
        edit("base: {position: [2, 0, 0]}", "base: {matrix: [[1, 0, 0, 2], [0, 1, 0, 0], [0, 0, 1, 0]]}"),
        "[[1, 0",
        "limbs[1].base.matrix",
        "at least 4 items, got 3",
    ),
    Case("no-contacts", FIVEBAR[: FIVEBAR.index("contacts:")] + "contacts: []\n", "[]", "contacts", "at least 1 item, got 0"),
    Case(
        "missing-actuated",
        edit("type: revolute, actuated: true, theta: 0.587204", "type: revolute, theta: 0.587204"),
        "{name: j1",
        "limbs[0].joints[0].actuated",
        "the required key 'actuated' is missing: true: driven by an actuator",
    ),
    Case("missing-name", edit("name: fivebar-a\n", ""), "planar: true", "name", "the required key 'name' is missing"),
    Case("missing-contact-type", edit("limb: A, type: complete}", "limb: A}"), "{name: cA", "contacts[0].type", "required key 'type'"),
    Case(
        "missing-object-position",
        edit("  position: [1.556485, 0.697793, 0]", "  point: [1.556485, 0.697793, 0]"),
        "point:",
        "object.position",
        "the required key 'position' is missing",
    ),
    Case(
        "bad-joint-type",
        edit("{name: j1, type: revolute", "{name: j1, type: revolut"),
        "revolut,",
        "limbs[0].joints[0].type",
        "must be one of revolute, prismatic, fixed; got 'revolut'; did you mean 'revolute'?",
    ),
    Case(
        "bad-contact-type",
        edit("link: 3, type: complete}", "link: 3, type: welded}"),
        "welded}",
        "contacts[1].type",
        "must be one of point, hard_finger, soft_finger, line, line_friction, planar, complete, revolute",
    ),
    Case("bad-convention", edit("convention: standard", "convention: craig"), "craig", "limbs[0].convention", "must be one of standard, modified"),
    Case("bad-angle-unit", edit("angle_unit: rad", "angle_unit: degree"), "degree", "angle_unit", "did you mean 'deg'?"),
    Case("bad-frame", contact_a("name: cA, limb: A, type: complete, frame: global"), "global", "contacts[0].frame", "must be one of link, world"),
    # --- across keys -------------------------------------------------------------------------
    Case("duplicate-limb", edit("name: B", "name: A"), "A\n    base: {position: [2", "limbs[1].name", "duplicate limb name 'A' (already used at limbs[0].name)"),
    Case("duplicate-joint", edit("name: j4", "name: j1"), "j1, type: revolute, actuated: false, theta: -2.5", "limbs[1].joints[1].name", "duplicate joint name 'j1'"),
    Case("duplicate-contact", edit("name: cB", "name: cA"), "cA, limb: B", "contacts[1].name", "duplicate contact name 'cA'"),
    Case("unknown-limb", edit("limb: B", "limb: C"), "C, link", "contacts[1].limb", "unknown limb 'C' (known: 'A', 'B')"),
    Case("link-out-of-range", edit("link: 3", "link: 4"), "link: 4", "contacts[1].link", "link 4 is out of range: limb 'B' has links 0..3", at=6),
    Case("negative-link", edit("link: 3", "link: -1"), "-1", "contacts[1].link", "link -1 is out of range"),
    Case("zero-normal", contact_a("name: cA, limb: A, type: point, normal: [0, 0]"), "[0, 0]}", "contacts[0].normal", "must not be the zero vector"),
    Case(
        "zero-axis",
        contact_a("name: cA, limb: A, type: revolute, axis: [0, 0, 0]", SPATIAL),
        "axis: [0, 0, 0]",
        "contacts[0].axis",
        "must not be the zero vector",
        at=6,
    ),
    Case("nan", edit("a: 1.092033", "a: .nan"), ".nan", "limbs[0].joints[0].a", "must be a finite number, got .nan"),
    Case("inf-in-vector", edit("position: [2, 0, 0]", "position: [2, .inf, 0]"), ".inf", "limbs[1].base.position[1]", "finite number, got .inf"),
    Case("minus-inf", edit("theta: 0.587204", "theta: -.Inf"), "-.Inf", "limbs[0].joints[0].theta", "got -.inf"),
    Case("overflow-to-inf", edit("a: 1.092033", "a: 1e400"), "1e400", "limbs[0].joints[0].a", "must be a finite number"),
    Case(
        "tangent-parallel-to-normal",
        contact_a("name: cA, limb: A, type: line, normal: [0, 0, 1], tangent: [0, 0, -2]", SPATIAL),
        "[0, 0, -2]",
        "contacts[0].tangent",
        "the tangent is parallel to the normal",
    ),
    Case("point-without-normal", contact_a("name: cA, limb: A, type: point"), "{name: cA", "contacts[0]", "a 'point' contact needs `normal`"),
    Case(
        "soft-finger-without-normal-3d",
        contact_a("name: cA, limb: A, type: soft_finger", SPATIAL),
        "{name: cA",
        "contacts[0]",
        "a 'soft_finger' contact needs `normal`",
    ),
    Case(
        "line-without-tangent-3d",
        contact_a("name: cA, limb: A, type: line, normal: [0, 0, 1]", SPATIAL),
        "{name: cA",
        "contacts[0]",
        "a 'line' contact needs `tangent`",
    ),
    Case(
        "revolute-without-axis-3d",
        contact_a("name: cA, limb: A, type: revolute", SPATIAL),
        "{name: cA",
        "contacts[0]",
        "a 'revolute' contact needs `axis`",
    ),
    Case("prismatic-without-axis", contact_a("name: cA, limb: A, type: prismatic"), "{name: cA", "contacts[0]", "a 'prismatic' contact needs `axis`"),
    Case("planar-nonzero-z", edit("position: [2, 0, 0]", "position: [2, 0, 1]"), "[2, 0, 1]", "limbs[1].base.position", "the third component must be 0 in a planar file"),
    Case(
        "planar-nonzero-z-object",
        edit("[1.556485, 0.697793, 0]", "[1.556485, 0.697793, 0.1]"),
        "[1.556485",
        "object.position",
        "the third component must be 0",
    ),
    Case(
        "spatial-two-components",
        edit("[1.556485, 0.697793, 0]", "[1.556485, 0.697793]", SPATIAL),
        "[1.556485",
        "object.position",
        "a spatial file (planar: false) needs 3 components, got 2",
    ),
    Case(
        "out-of-plane-joint-alpha",
        edit("a: 1.092033}", "a: 1.092033, alpha: 0.3}"),
        "0.3}",
        "limbs[0].joints[0].alpha",
        "joint 'j2': a revolute axis in a planar file must be along z",
    ),
    Case(
        "out-of-plane-base-rpy",
        edit("base: {position: [0, 0, 0]}", "base: {position: [0, 0, 0], rpy: [0.2, 0, 0]}"),
        "[0.2, 0, 0]",
        "limbs[0].base.rpy",
        "joint 'j1': a revolute axis in a planar file must be along z",
    ),
    Case("out-of-plane-normal", contact_a("name: cA, limb: A, type: point, normal: [1, 0, 0.5]"), "[1, 0, 0.5]", "contacts[0].normal", "third component must be 0"),
    Case(
        "planar-revolute-contact-axis-in-plane",
        contact_a("name: cA, limb: A, type: revolute, axis: [1, 0]"),
        "[1, 0]",
        "contacts[0].axis",
        "a revolute axis in a planar file must be along z",
    ),
    Case(
        "base-matrix-not-rotation",
        edit("base: {position: [2, 0, 0]}", "base: {matrix: [[2, 0, 0, 2], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}"),
        "[[2, 0",
        "limbs[1].base.matrix",
        "must be a rotation, but its rows are not orthonormal",
    ),
    Case(
        "base-matrix-reflection",
        edit("base: {position: [2, 0, 0]}", "base: {matrix: [[1, 0, 0, 2], [0, -1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}"),
        "[[1, 0",
        "limbs[1].base.matrix",
        "a reflection (det -1)",
    ),
    Case(
        "base-matrix-last-row",
        edit("base: {position: [2, 0, 0]}", "base: {matrix: [[1, 0, 0, 2], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]}"),
        "[0, 0, 1, 1]",
        "limbs[1].base.matrix[3]",
        "the last row must be [0, 0, 0, 1]",
    ),
    Case(
        "base-matrix-and-position",
        edit("base: {position: [2, 0, 0]}", "base: {position: [2, 0, 0], matrix: [[1, 0, 0, 2], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}"),
        "[[1, 0",
        "limbs[1].base.matrix",
        "give either matrix or position/rpy, not both",
    ),
    Case(
        "weights-not-symmetric",
        with_weights("{Wu: [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]}"),
        "[[1, 0.5",
        "weights.Wu",
        "must be symmetric, but row 1, column 2 is 0.5",
    ),
    Case(
        "weights-indefinite",
        with_weights("{Ww: [[1, 2, 0], [2, 1, 0], [0, 0, 1]]}"),
        "[[1, 2",
        "weights.Ww",
        "must be positive definite, but its smallest eigenvalue is -1",
    ),
    Case("weights-wrong-size", with_weights("{Wu: [[1, 0], [0, 1]]}"), "[[1, 0]", "weights.Wu", "is 2x2, expected 3x3"),
    Case("weights-diagonal-wrong-size", with_weights("{Wq: [1, 2, 3]}"), "[1, 2, 3]", "weights.Wq", "3 entries, expected 2"),
    Case("weights-not-square", with_weights("{Wu: [[1, 0], [0, 1], [0, 0]]}"), "[[1, 0]", "weights.Wu", "must be square"),
    Case("weights-negative-scalar", with_weights("{Wtau: -1}"), "-1}", "weights.Wtau", "a scalar weight must be positive, got -1"),
    Case("weights-zero-scalar", with_weights("{Wq: 0}"), "Wq: 0}", "weights.Wq", "must be positive", at=4),
    Case("weights-negative-diagonal", with_weights("{Wq: [1, -2]}"), "Wq: [1, -2]", "weights.Wq[1]", "every diagonal weight must be positive, got -2", at=8),
    Case("weights-non-numeric", with_weights("{Wq: heavy}"), "heavy", "weights.Wq", "a weight is a positive number, a list of positive numbers"),
    Case("weights-nan", with_weights("{Wu: [1, .nan, 1]}"), "[1, .nan", "weights.Wu", "must be finite"),
    Case(
        "weights-numerically-singular",
        with_weights("{Wq: [1e-300, 1]}"),
        "[1e-300",
        "weights.Wq",
        "numerically singular: its entries run from 1e-300 to 1",
    ),
    Case("huge-length", edit("a: 1.092033", "a: 1e300"), "1e300", "limbs[0].joints[0].a", "1e+300 is too large: numbers must lie within ±1e+12"),
    Case("huge-weight", with_weights("{Ww: 1e200}"), "1e200", "weights.Ww", "too large"),
    Case("weights-a-list", with_weights("[1, 1]"), "[1, 1]", "weights", "must be a mapping of keys"),
    Case("weights-unknown", with_weights("{Wv: 1}"), "Wv", "weights.Wv", "unknown key 'Wv'"),
]


def run(args: list[str], **kwargs):
    return CliRunner().invoke(app, args, **kwargs)


def assert_clean_failure(result) -> list[str]:
    """Exit 1 from the command itself (not an exception it let through), nothing on stdout."""
    assert result.exit_code == 1, result.output
    assert isinstance(result.exception, SystemExit), repr(result.exception)
    assert result.stdout == ""
    assert "Traceback" not in result.output
    lines = result.stderr.splitlines()
    assert lines, "nothing on stderr"
    return lines


def test_the_table_is_large_and_its_ids_unique():
    assert len(CASES) >= 35
    assert len({c.id for c in CASES}) == len(CASES)


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_input_is_reported_at_its_position(case: Case, tmp_path: Path):
    path = tmp_path / "mech.yaml"
    if isinstance(case.text, bytes):
        path.write_bytes(case.text)
    else:
        path.write_text(case.text, encoding="utf-8")
    lines = assert_clean_failure(run(["analyze", str(path)]))
    for line in lines:
        assert line.startswith(f"{path}:"), line
    line, col = case.position()
    prefix = f"{path}:{line}:{col}: " + (f"{case.path}: " if case.path else "")
    matching = [ln for ln in lines if ln.startswith(prefix) and case.message in ln]
    assert matching, f"expected {prefix}...{case.message}... in:\n" + "\n".join(lines)
    if case.path is None:  # a problem of the whole file carries no key path
        assert len(lines) == 1


def test_the_alias_bomb_is_refused_quickly(tmp_path: Path):
    path = tmp_path / "lol.yaml"
    path.write_text(LAUGHS)
    start = time.perf_counter()
    lines = assert_clean_failure(run(["analyze", str(path)]))
    assert time.perf_counter() - start < 0.25
    assert "expands to more than" in lines[0]


def test_a_directory(tmp_path: Path):
    lines = assert_clean_failure(run(["analyze", str(tmp_path)]))
    assert lines == [f"{tmp_path}: error: is a directory, not a mechanism file"]


def test_a_missing_path(tmp_path: Path):
    missing = tmp_path / "nope.yaml"
    lines = assert_clean_failure(run(["analyze", str(missing)]))
    assert lines == [f"{missing}: error: cannot read the file: No such file or directory"]


def test_a_file_over_the_size_limit(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    monkeypatch.setattr(manipcli.source, "MAX_BYTES", 100)
    path = tmp_path / "big.yaml"
    path.write_text(FIVEBAR)
    lines = assert_clean_failure(run(["analyze", str(path)]))
    assert lines == [f"{path}:1:1: the file is {path.stat().st_size} bytes, over the limit of 100 bytes for a mechanism file"]


def test_standard_input_over_the_size_limit(monkeypatch: pytest.MonkeyPatch):
    monkeypatch.setattr(manipcli.source, "MAX_BYTES", 100)
    lines = assert_clean_failure(run(["analyze", "-"], input=FIVEBAR))
    assert lines == ["<stdin>:1:1: the input is more than 100 bytes, the limit for a mechanism file"]


def test_bad_standard_input_is_named_stdin():
    text = edit("theta: 0.587204", "thetta: 0.587204")
    lines = assert_clean_failure(run(["analyze", "-"], input=text))
    line, col = position_of(text, "thetta")
    assert lines[0].startswith(f"<stdin>:{line}:{col}: limbs[0].joints[0].thetta: unknown key")


def test_validate_reports_like_analyze(tmp_path: Path):
    path = tmp_path / "mech.yaml"
    path.write_text(edit("limb: B", "limb: C"))
    assert run(["validate", str(path)]).stderr == run(["analyze", str(path)]).stderr


def test_one_bad_file_among_good_ones_fails_and_writes_nothing(tmp_path: Path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(edit("link: 3", "link: 7"))
    out = tmp_path / "out.json"
    good = str(SPECS / "fivebar_a.yaml")
    lines = assert_clean_failure(run(["analyze", good, str(bad), "--format", "json", "-o", str(out)]))
    line, col = position_of(bad.read_text(), "7, type")
    assert lines == [
        f"{bad}:{line}:{col}: contacts[1].link: link 7 is out of range: limb 'B' has links 0..3 "
        "(0 is its base, k is moved by joints 1..k)"
    ]
    assert not out.exists()
    assert os.listdir(tmp_path) == ["bad.yaml"]  # no temporary file left behind either


def test_python_m_manipcli_reports_without_traceback(tmp_path: Path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(edit("a: 1.092033", "a: 'long'"))
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    env.pop("MANIP_DEBUG", None)
    proc = subprocess.run(
        [sys.executable, "-m", "manipcli", "analyze", str(bad)],
        capture_output=True,
        text=True,
        timeout=60,
        env=env,
        cwd=tmp_path,
    )
    assert proc.returncode == 1, proc.stderr
    assert proc.stdout == ""
    assert "Traceback" not in proc.stderr
    line, col = position_of(bad.read_text(), "'long'")
    assert proc.stderr == f"{bad}:{line}:{col}: limbs[0].joints[0].a: must be a number, got the text 'long'\n"
