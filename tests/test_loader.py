"""The loader: every valid spelling of a mechanism loads, positions are right, problems are complete."""

from __future__ import annotations

import contextlib
import copy
import math

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import manipcli
from manipcli.errors import InputError, ManipError
from manipcli.loader import format_warning, load_data, load_text
from manipcli.source import decode, parse

import mechanisms as M
from conftest import SPEC_FILES, SPECS

FIVEBAR = (SPECS / "fivebar_a.yaml").read_text(encoding="utf-8")


def edit(old: str, new: str, text: str = FIVEBAR) -> str:
    assert text.count(old) == 1, f"{old!r} occurs {text.count(old)} times"
    return text.replace(old, new)


def position_of(text: str, needle: str) -> tuple[int, int]:
    assert text.count(needle) == 1, f"{needle!r} is not unique"
    index = text.index(needle)
    before = text[:index]
    return before.count("\n") + 1, index - (before.rfind("\n") + 1) + 1


def joint_frames(loaded) -> tuple[np.ndarray, np.ndarray]:
    """Origins and axes of every joint in the world, shape (n, 3) each."""
    joints = loaded.kinematics.joints
    return np.array([j.origin for j in joints]), np.array([j.axis for j in joints])


def assert_same_kinematics(a, b, *, atol: float = 1e-12) -> None:
    oa, za = joint_frames(a)
    ob, zb = joint_frames(b)
    assert_allclose(oa, ob, atol=atol)
    assert_allclose(za, zb, atol=atol)
    for ca, cb in zip(a.kinematics.contacts, b.kinematics.contacts, strict=True):
        assert_allclose(ca.point, cb.point, atol=atol)


REFERENCE = load_text(FIVEBAR, "fivebar_a.yaml")


# --- valid variants --------------------------------------------------------------------------


def test_the_example_loads_with_its_values():
    mech = REFERENCE.mechanism
    assert mech.name == "fivebar-a" and mech.planar and mech.angle_unit == "rad"
    assert [lb.name for lb in mech.limbs] == ["A", "B"]
    assert [j.name for _, _, j in mech.joints] == ["j1", "j2", "j5", "j4", "j3"]
    assert mech.limbs[1].joints[1].a == 1.215022
    assert mech.contacts[1].link == 3 and mech.contacts[0].link is None


def test_degrees_give_the_same_kinematics():
    text = edit("angle_unit: rad", "angle_unit: deg")
    for rad in ("0.587204", "-0.444875", "2.399493", "-2.506863", "3.391292"):
        text = edit(f"theta: {rad}", f"theta: {math.degrees(float(rad))!r}", text)
    assert_same_kinematics(load_text(text), REFERENCE, atol=1e-9)


def test_the_modified_convention_gives_the_same_kinematics():
    """Craig's rows hold a_{i-1}: shift every link length down by one joint."""
    text = edit("convention: standard", "convention: modified")
    text = edit("theta: 0.587204, a: 1.092033}", "theta: 0.587204, a: 0}", text)
    text = edit("theta: -0.444875, a: 0}", "theta: -0.444875, a: 1.092033}", text)
    text = edit("    joints:\n      - {name: j5", "    convention: modified\n    joints:\n      - {name: j5", text)
    text = edit("theta: 2.399493, a: 1.362410}", "theta: 2.399493, a: 0}", text)
    text = edit("theta: -2.506863, a: 1.215022}", "theta: -2.506863, a: 1.362410}", text)
    text = edit("theta: 3.391292, a: 0}", "theta: 3.391292, a: 1.215022}", text)
    loaded = load_text(text)
    assert {lb.convention for lb in loaded.mechanism.limbs} == {"modified"}
    assert_same_kinematics(loaded, REFERENCE)


def test_a_base_matrix_equals_the_base_position():
    text = edit("base: {position: [2, 0, 0]}", "base: {matrix: [[1, 0, 0, 2], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}")
    assert_same_kinematics(load_text(text), REFERENCE)


def test_a_base_yaw_taken_off_the_first_joint_changes_nothing():
    yaw = 0.3
    text = edit("base: {position: [2, 0, 0]}", f"base: {{position: [2, 0, 0], rpy: [0, 0, {yaw}]}}")
    text = edit("theta: 2.399493", f"theta: {2.399493 - yaw!r}", text)
    assert_same_kinematics(load_text(text), REFERENCE)
    c, s = math.cos(yaw), math.sin(yaw)
    matrix = f"[[{c!r}, {-s!r}, 0, 2], [{s!r}, {c!r}, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]"
    text = edit("base: {position: [2, 0, 0]}", f"base: {{matrix: {matrix}}}")
    text = edit("theta: 2.399493", f"theta: {2.399493 - yaw!r}", text)
    assert_same_kinematics(load_text(text), REFERENCE)
    # the same matrix as people write it, to 6 decimals (R R^T is then off by about 1e-6)
    matrix = f"[[{c:.6f}, {-s:.6f}, 0, 2], [{s:.6f}, {c:.6f}, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]"
    text = edit("base: {position: [2, 0, 0]}", f"base: {{matrix: {matrix}}}")
    text = edit("theta: 2.399493", f"theta: {2.399493 - yaw!r}", text)
    assert_same_kinematics(load_text(text), REFERENCE, atol=1e-5)


def test_world_frame_contacts():
    x, y, _ = REFERENCE.kinematics.contacts[0].point.tolist()  # the tip of limb A (joint j2)
    text = edit("{name: cA, limb: A, type: complete}", f"{{name: cA, limb: A, type: complete, frame: world, position: [{x!r}, {y!r}]}}")
    loaded = load_text(text)
    assert loaded.mechanism.contacts[0].frame == "world"
    assert_same_kinematics(loaded, REFERENCE)
    # In the link frame the same point is the origin: position [0, 0].
    link = load_text(edit("{name: cA, limb: A, type: complete}", "{name: cA, limb: A, type: complete, position: [0, 0]}"))
    assert_same_kinematics(link, REFERENCE)
    # A normal given in the world stays as given; in the link frame it turns with the link.
    world = load_text(edit("{name: cA, limb: A, type: complete}", "{name: cA, limb: A, type: point, frame: world, normal: [0, 1]}"))
    assert_allclose(world.kinematics.contacts[0].z, [0, 1, 0], atol=1e-12)
    link = load_text(edit("{name: cA, limb: A, type: complete}", "{name: cA, limb: A, type: point, normal: [0, 1]}"))
    R = link.kinematics.link_frames[0][-1][:3, :3]
    assert_allclose(link.kinematics.contacts[0].z, R @ [0, 1, 0], atol=1e-12)


def test_two_component_vectors_in_a_planar_file():
    text = edit("[1.556485, 0.697793, 0]", "[1.556485, 0.697793]")
    text = edit("position: [0, 0, 0]", "position: [0, 0]", text)
    text = edit("position: [2, 0, 0]", "position: [2, 0]", text)
    loaded = load_text(text)
    assert loaded.mechanism.limbs[1].base.position == [2.0, 0.0]
    assert_same_kinematics(loaded, REFERENCE)
    assert_allclose(loaded.kinematics.object_point, [1.556485, 0.697793, 0])


def test_a_planar_revolute_contact_may_give_its_axis_along_z():
    text = edit("{name: cA, limb: A, type: complete}", "{name: cA, limb: A, type: revolute, axis: [0, 0, 1]}")
    assert_allclose(load_text(text).kinematics.contacts[0].z, [0, 0, 1])


@pytest.mark.parametrize(
    ("written", "value"),
    [("1e-3", 1e-3), ("2E+0", 2.0), ("-5e-1", -0.5), (".5", 0.5), ("-.5", -0.5), ("+1.", 1.0), ("1.5e3", 1500.0), ("1_000.5", 1000.5)],
)
def test_numbers_without_a_dot_or_digits_before_it_are_floats(written, value):
    loaded = load_text(edit("theta: 0.587204", f"theta: 0.587204, d: {written}"))
    d = loaded.mechanism.limbs[0].joints[0].d
    assert isinstance(d, float) and d == value


def test_integers_where_floats_are_expected():
    loaded = load_text(edit("a: 1.092033}", "a: 1}"))
    a = loaded.mechanism.limbs[0].joints[0].a
    assert isinstance(a, float) and a == 1.0
    loaded = load_text(FIVEBAR + "weights: {Wu: 2, Wq: [1, 3], Ww: [[2, 0, 0], [0, 2, 0], [0, 0, 2]]}\n")
    assert loaded.mechanism.weights.Wq == [1.0, 3.0]


def test_yaml_1_2_numbers():
    data = parse("v: [0x10, 0o17, 7, -0, 0.0]\nw: [010, 1:30, =]\n", "x").data
    assert data == {"v": [16, 15, 7, 0, 0.0], "w": ["010", "1:30", "="]}


def test_anchors_and_aliases_are_allowed():
    text = edit("base: {position: [0, 0, 0]}", "base: &origin {position: [0, 0, 0]}")
    loaded = load_text(edit("base: {position: [2, 0, 0]}", "base: *origin", text))
    assert loaded.mechanism.limbs[1].base.position == [0.0, 0.0, 0.0]
    line, col = position_of(text, "{position: [0, 0, 0]}")
    assert loaded.source.position(("limbs", 1, "base", "position")) == (line, col + 11)


def test_a_byte_order_mark_is_dropped():
    assert decode(b"\xef\xbb\xbf" + FIVEBAR.encode(), "x") == FIVEBAR


def test_the_shipped_examples_all_load():
    for path in SPEC_FILES:
        assert manipcli.load(path).mechanism.name


# --- positions -------------------------------------------------------------------------------

NESTED = """\
name: x          # a comment
limbs:
  - name: A
    joints:
      - {name: j1, a: 2}
      - name: j2
        a: 3
        alpha: [0.5,
                0.25]
"""


@pytest.mark.parametrize(
    ("path", "key", "needle"),
    [
        (("name",), False, "x "),
        (("name",), True, "name: x"),
        (("limbs",), False, "- name: A"),
        (("limbs", 0), False, "name: A"),
        (("limbs", 0, "name"), False, "A\n"),
        (("limbs", 0, "joints", 0), False, "{name: j1"),
        (("limbs", 0, "joints", 0, "a"), False, "2}"),
        (("limbs", 0, "joints", 0, "a"), True, "a: 2"),
        (("limbs", 0, "joints", 1), False, "name: j2"),
        (("limbs", 0, "joints", 1, "a"), False, "3\n"),
        (("limbs", 0, "joints", 1, "a"), True, "a: 3"),
        (("limbs", 0, "joints", 1, "alpha", 1), False, "0.25"),
        # what the file lacks is placed at the deepest mapping that it has
        (("limbs", 0, "joints", 1, "theta"), False, "name: j2"),
        (("limbs", 0, "joints", 1, "theta"), True, "name: j2"),
        (("limbs", 3, "joints"), False, "- name: A"),
    ],
)
def test_positions_of_nested_keys_and_values(path, key, needle):
    src = parse(NESTED, "nested.yaml")
    assert src.position(path, key=key) == position_of(NESTED, needle)


def test_the_root_is_where_the_first_key_is():
    src = parse("# header\n\nname: x\n", "x")
    assert src.position(()) == (3, 1)
    assert src.position(("contacts",)) == (3, 1)


def test_columns_count_characters_not_bytes():
    text = "name: 'é→😀'\nlimbs: x\n# ü\nfoo: {é: 1, b: 2}\n"
    src = parse(text, "x")
    assert src.position(("foo", "b"), key=True) == position_of(text, "b: 2")
    with pytest.raises(InputError) as err:
        decode("name: 'é→😀'\nfoo: 'aé\udce9'\n".encode("utf-8", errors="surrogateescape"), "x")
    assert (err.value.problems[0].line, err.value.problems[0].col) == (2, 9)
    with pytest.raises(InputError) as err:  # libyaml counts bytes here; the message must not
        parse("a: 1\nname: 'é😀\x07'\n", "x")
    assert (err.value.problems[0].line, err.value.problems[0].col) == (2, 10)


# --- data without positions ------------------------------------------------------------------


def test_load_a_dict():
    data = yaml.safe_load(FIVEBAR)
    loaded = manipcli.load(data)
    assert loaded.file == "<dict>"
    assert_same_kinematics(loaded, REFERENCE)
    eig = manipcli.analyze(data)["kinematic"].eigenvalues
    assert_allclose(eig, manipcli.analyze(SPECS / "fivebar_a.yaml")["kinematic"].eigenvalues)


def test_a_bad_dict_names_the_keys_without_positions():
    data = yaml.safe_load(FIVEBAR)
    data["limbs"][0]["joints"][0]["thetta"] = data["limbs"][0]["joints"][0].pop("theta")
    data["contacts"][1]["limb"] = "C"
    data["weights"] = {"Wu": [1, "x", 1]}
    with pytest.raises(InputError) as err:
        manipcli.load(data)
    got = {(p.dotted, p.line, p.col) for p in err.value.problems}
    assert got == {("limbs[0].joints[0].thetta", 0, 0), ("contacts[1].limb", 0, 0), ("weights.Wu", 0, 0)}
    assert str(err.value).startswith("<dict>: error: limbs[0].joints[0].thetta: unknown key 'thetta'")


def test_a_dict_that_is_not_a_mapping():
    with pytest.raises(InputError, match="must be a mapping of keys"):
        load_data([1, 2])  # type: ignore[arg-type]


# --- every problem at once -------------------------------------------------------------------


def test_every_problem_in_a_file_is_reported_in_file_order():
    text = edit("theta: 0.587204", "thetta: 0.587204")
    text = edit("convention: standard", "convention: standard\n    colour: red", text)
    text = edit("name: B", "name: A", text)
    text = edit("planar: true\n", "planar: true\nplanar: true\n", text)
    text = edit("link: 3", "link: 9", text)
    with pytest.raises(InputError) as err:
        load_text(text, "m.yaml")
    problems = err.value.problems
    expected = [
        ("planar", position_of(text, "planar: true\nangle")),
        ("limbs[0].colour", position_of(text, "colour")),
        ("limbs[0].joints[0].thetta", position_of(text, "thetta")),
        ("limbs[1].name", position_of(text, "A\n    base: {position: [2")),
        ("contacts[1].limb", position_of(text, "B, link")),  # B is gone: a consequence, reported too
    ]
    assert [(p.dotted, (p.line, p.col)) for p in problems] == expected
    # the link index is checked only against a limb that exists
    assert not any("link 9" in p.message for p in problems)


def test_a_rejected_value_does_not_also_count_as_missing():
    text = edit("{name: cA, limb: A, type: complete}", "{name: cA, limb: A, type: point, normal: [0, x]}")
    text = edit("name: cB", "name: cA", text)
    with pytest.raises(InputError) as err:
        load_text(text)
    assert [(p.dotted, p.message[:26]) for p in err.value.problems] == [
        ("contacts[0].normal[1]", "must be a number, got the "),
        ("contacts[1].name", "duplicate contact name 'cA"),
    ]


def test_planarity_is_checked_once_the_rest_is_valid():
    text = edit("a: 1.092033}", "a: 1.092033, alpha: 0.3}")
    with pytest.raises(InputError) as err:
        load_text(text)
    assert [p.dotted for p in err.value.problems] == ["limbs[0].joints[0].alpha"]


# --- no input, however mangled, produces anything but an InputError ---------------------------

SNIPPETS = [
    "[", "]", "{", "}", ":", ": ", ",", "-", "- ", "&a ", "*a", "<<: ", "!!set ", "!x ", "~", "'", '"', "#",
    "|", ">", "\t", "\n", "  ", "\x00", "\x07", "é", ".nan", ".inf", "-1", "1e999", "0", "3", "true", "null",
    "name: ", "link: ", "type: point", "normal: [0, 0]", "axis: ", "weights: ", "planar: false", "---\n",
]


@st.composite
def mangled(draw) -> str:
    text = FIVEBAR
    for _ in range(draw(st.integers(1, 5))):
        i = draw(st.integers(0, len(text)))
        op = draw(st.sampled_from(["insert", "delete", "replace", "line"]))
        if op == "insert":
            text = text[:i] + draw(st.sampled_from(SNIPPETS)) + text[i:]
        elif op == "delete":
            text = text[:i] + text[i + draw(st.integers(1, 40)) :]
        elif op == "replace":
            text = text[:i] + draw(st.text(min_size=1, max_size=3)) + text[i + 1 :]
        else:  # duplicate or drop a whole line
            lines = text.split("\n")
            k = draw(st.integers(0, len(lines) - 1))
            lines[k : k + 1] = [lines[k]] * draw(st.integers(0, 2))
            text = "\n".join(lines)
    return text


LEAKS = ("Input should", "after validation", "list[", "function-wrap", "instance of", "Value error", "tag:yaml.org")


def assert_input_error_or_analysis(load) -> None:
    """``load()`` raises a well-formed InputError, or gives a mechanism that analyses or fails cleanly."""
    try:
        loaded = load()
    except InputError as exc:
        assert exc.problems
        for p in exc.problems:
            assert p.line >= 0 and p.col >= 0 and p.message
            assert "\n" not in p.format()
            assert not any(leak in p.message for leak in LEAKS), p.format()
        return
    with contextlib.suppress(ManipError):  # what loads analyses, or fails with a message
        manipcli.analyze(loaded)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mangled())
def test_mangled_text_gives_input_errors_only(text):
    assert_input_error_or_analysis(lambda: load_text(text, "m.yaml"))


VALUES = [
    None, True, 0, 1, -1, 3, 2.5, 1e300, float("nan"), "x", "A", "j1", "cA", "", [], {}, [0, 0], [0, 0, 1],
    [1, 0, 0], [1, 2, 3, 4], [[1, 0], [0, 1]], [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
    "revolute", "prismatic", "point", "line", "soft_finger", "world", "deg", "modified", {"position": [0, 0]},
]
KEYS = [
    "name", "type", "actuated", "theta", "a", "alpha", "link", "limb", "normal", "tangent", "axis", "position",
    "frame", "rpy", "matrix", "base", "convention", "joints", "Wu", "Wq", "weights", "planar", "zzz",
]


def _nodes(node, path=()):
    yield path, node
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for key, child in items:
        yield from _nodes(child, (*path, key))


@st.composite
def mutated(draw) -> dict:
    """The five-bar as data, with values replaced, keys dropped or added, list items repeated."""
    data = yaml.safe_load(FIVEBAR)
    data["planar"] = draw(st.booleans())
    for _ in range(draw(st.integers(1, 4))):
        path, node = draw(st.sampled_from(list(_nodes(data))))
        op = draw(st.sampled_from(["set", "drop", "add", "repeat"]))
        if op == "set" and path:
            parent = data
            for part in path[:-1]:
                parent = parent[part]
            parent[path[-1]] = copy.deepcopy(draw(st.sampled_from(VALUES)))
        elif op == "drop" and isinstance(node, dict) and node:
            del node[draw(st.sampled_from(sorted(node)))]
        elif op == "add" and isinstance(node, dict):
            node[draw(st.sampled_from(KEYS))] = copy.deepcopy(draw(st.sampled_from(VALUES)))
        elif op == "repeat" and isinstance(node, list) and node:
            node.append(copy.deepcopy(draw(st.sampled_from(node))))
    return data


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_mutated_mechanisms_give_input_errors_only(data):
    assert_input_error_or_analysis(lambda: load_text(yaml.safe_dump(data), "m.yaml"))
    assert_input_error_or_analysis(lambda: load_data(data))


@settings(max_examples=100, deadline=None)
@given(st.binary(max_size=200))
def test_random_bytes_give_input_errors_only(raw):
    assert_input_error_or_analysis(lambda: load_text(decode(raw, "b.yaml"), "b.yaml"))


@pytest.mark.parametrize("written", ["m", "mm", "µm", "in"])
def test_a_length_unit_is_kept_as_written(written):
    assert load_text(edit("planar: true", f"planar: true\nlength_unit: {written}"), "x").mechanism.length_unit == written
    assert load_text(FIVEBAR, "x").mechanism.length_unit is None


@pytest.mark.parametrize("written", ["''", "3", "'metres, or the like'", '"a\\x01"', "' m'", "[m]"])
def test_a_length_unit_that_is_not_a_short_name_is_refused_at_its_place(written):
    text = edit("planar: true", f"planar: true\nlength_unit: {written}")
    with pytest.raises(InputError) as err:
        load_text(text, "x")
    (problem,) = err.value.problems
    line, col = position_of(text, "length_unit: ")
    assert (problem.dotted, problem.line, problem.col) == ("length_unit", line, col + len("length_unit: "))


# --- every problem, whatever else is wrong (issue "Validation", item 11) ---------------------


def located(text: str) -> list[tuple[str, tuple[int, int], str]]:
    """The problems of a file that does not load: key path, position and message, in the order given."""
    with pytest.raises(InputError) as err:
        load_text(text, "m.yaml")
    return [(p.dotted, (p.line, p.col), p.message) for p in err.value.problems]


def assert_located(text: str, expected: list[tuple[str, str, str]]) -> None:
    """Exactly the ``expected`` problems, once each and in this order: a key path, the text at
    which the problem is placed (unique in ``text``) and a part of its message."""
    got = located(text)
    assert [(d, at) for d, at, _ in got] == [(d, position_of(text, needle)) for d, needle, _ in expected], got
    for (_, _, message), (_, _, part) in zip(got, expected, strict=True):
        assert part in message, (message, part)


ISSUE_EXAMPLE = """\
name: every-problem
planar: true
object:
  position: [1, 0]
limbs:
  - name: A
    joints:
      - {name: j1, type: revolute, actuated: true, theta: 0.5, a: 1, alfa: 0}
      - {name: j2, type: helical, actuated: false, theta: x, a: 1}
      - {name: j1, type: revolute, actuated: true, a: 1}
contacts:
  - {name: c1, limb: A, type: sticky}
  - {name: c2, limb: Z, type: complete}
weights:
  Wq: [1, 2, 3]
"""


def test_the_problems_of_each_kind_are_all_reported_in_one_run():
    """An unknown key, an unknown joint type, a text angle and an unknown contact type do not
    hide the duplicate name, the unknown limb and the weight of the wrong size."""
    assert_located(
        ISSUE_EXAMPLE,
        [
            ("limbs[0].joints[0].alfa", "alfa", "unknown key 'alfa'; did you mean 'alpha'?"),
            ("limbs[0].joints[1].type", "helical", "must be one of revolute, prismatic"),
            ("limbs[0].joints[1].theta", "x, a: 1}", "must be a number, got the text 'x'"),
            ("limbs[0].joints[2].name", "j1, type: revolute, actuated: true, a", "duplicate joint name 'j1'"),
            ("contacts[0].type", "sticky", "must be one of point, hard_finger"),
            ("contacts[1].limb", "Z", "unknown limb 'Z' (known: 'A')"),
            ("weights.Wq", "[1, 2, 3]", "the diagonal weight has 3 entries, expected 2"),
        ],
    )


CONTACTS = "contacts:\n  - {name: cA, limb: A, type: complete}\n  - {name: cB, limb: B, link: 3, type: complete}\n"

# (id, edits of the five-bar, the problems expected: key path, where, part of the message)
EVERY_PROBLEM = [
    (
        "a-limb-that-is-not-a-mapping",
        [("  - name: B\n", "  - 3\n  - name: B\n"), ("name: cB", "name: cA"), ("link: 3", "link: 4")],
        [
            ("limbs[1]", "3\n  - name: B", "must be a mapping"),
            ("contacts[1].name", "cA, limb: B", "duplicate contact name 'cA'"),
            ("contacts[1].link", "4, type: complete", "link 4 is out of range: limb 'B' has links 0..3"),
        ],
    ),
    (
        "joints-that-are-not-a-list",  # limb A's links and the actuated joints cannot be counted
        [
            ("    joints:\n      - {name: j1", "    joints: 5\n    jointz:\n      - {name: j1"),
            ("limb: A, type", "limb: A, link: 7, type"),
            ("link: 3", "link: 9"),
            ("limbs:\n", "weights: {Wq: [1, 2, 3]}\nlimbs:\n"),
        ],
        [
            ("limbs[0].joints", "5\n", "must be a list"),
            ("limbs[0].jointz", "jointz", "unknown key 'jointz'"),
            ("contacts[1].link", "9, type", "link 9 is out of range"),
        ],
    ),
    (
        "a-limb-name-that-is-not-text",  # a limb may be any name then: no limb is unknown
        [("name: B", "name: [B]"), ("name: j4", "name: j5"), ("limb: A, type", "limb: C, type")],
        [
            ("limbs[1].name", "[B]", "must be text, got a list"),
            ("limbs[1].joints[1].name", "j5, type: revolute, actuated: false", "duplicate joint name 'j5'"),
        ],
    ),
    (
        "an-actuated-that-is-not-a-boolean",  # the size of Wq is not known, that of Wu is
        [("actuated: true, theta: 0.587204", "actuated: maybe, theta: 0.587204"), ("limbs:\n", "weights: {Wq: [1, 2, 3], Wu: [1, 2]}\nlimbs:\n")],
        [
            ("weights.Wu", "[1, 2]}", "the diagonal weight has 2 entries, expected 3"),
            ("limbs[0].joints[0].actuated", "maybe", "must be true or false"),
        ],
    ),
    (
        "a-planar-that-is-not-a-boolean",  # what a planar and a spatial file both need is checked
        [
            ("planar: true", "planar: 3"),
            ("position: [2, 0, 0]", "position: [2, 0]"),
            ("{name: cA, limb: A, type: complete}", "{name: cA, limb: A, type: point, normal: [0, 0.0, 0]}"),
            ("link: 3, type: complete", "link: 3, type: line"),
            ("limbs:\n", "weights: {Wu: [1, 2]}\nlimbs:\n"),
        ],
        [
            ("planar", "3\n", "must be true or false"),
            ("contacts[0].normal", "[0, 0.0, 0]", "a direction must not be the zero vector"),
            ("contacts[1]", "{name: cB", "a 'line' contact needs `normal`"),
        ],
    ),
    (
        "an-angle-unit-that-is-not-rad-or-deg",  # the axes are not computed: no planarity
        [("angle_unit: rad", "angle_unit: radians"), ("a: 1.092033}", "a: 1.092033, alpha: 0.3}"), ("name: cB", "name: cA")],
        [
            ("angle_unit", "radians", "must be one of rad, deg"),
            ("contacts[1].name", "cA, limb: B", "duplicate contact name 'cA'"),
        ],
    ),
    (
        "a-tilted-axis-among-other-problems",  # limb A is checked; limb B, with a rejected value, is not
        [
            ("a: 1.092033}", "a: 1.092033, alpha: 0.3}"),
            ("theta: 2.399493, a: 1.362410}", "theta: 2.399493, a: 1.362410, alpha: 0.2}"),
            ("theta: -2.506863", "theta: x"),
            ("name: cB", "name: cA"),
        ],
        [
            ("limbs[0].joints[0].alpha", "0.3}", "joint 'j2': a revolute axis in a planar file must be along z"),
            ("limbs[1].joints[1].theta", "x, a: 1.215022", "must be a number"),
            ("contacts[1].name", "cA, limb: B", "duplicate contact name 'cA'"),
        ],
    ),
    (
        "tilts-of-the-second-limb-and-contact-among-other-problems",  # found on the sound parts alone
        [
            ("theta: 0.587204", "theta: x"),
            ("theta: 2.399493, a: 1.362410}", "theta: 2.399493, a: 1.362410, alpha: 0.2}"),
            ("{name: cA, limb: A, type: complete}", "{name: cA, limb: A, type: sticky}"),
            ("link: 3, type: complete}", "link: 3, type: revolute, axis: [0, 0, 1]}"),
        ],
        [
            ("limbs[0].joints[0].theta", "x, a: 1.092033", "must be a number"),
            ("limbs[1].joints[0].alpha", "0.2}", "joint 'j4': a revolute axis in a planar file must be along z"),
            ("contacts[0].type", "sticky", "must be one of point"),
            ("contacts[1].axis", "[0, 0, 1]", "contact 'cB': a revolute axis in a planar file must be along z"),
        ],
    ),
    (
        "a-contact-on-an-ambiguous-limb-name-is-not-placed-on-either",
        [
            ("name: B", "name: A"),
            ("theta: 2.399493, a: 1.362410}", "theta: 2.399493, a: 1.362410, alpha: 0.2}"),
            ("{name: cA, limb: A, type: complete}", "{name: cA, limb: A, type: revolute, axis: [0, 0, 1]}"),
        ],
        [
            ("limbs[1].name", "A\n    base: {position: [2", "duplicate limb name 'A'"),
            ("limbs[1].joints[0].alpha", "0.2}", "joint 'j4': a revolute axis in a planar file must be along z"),
            ("contacts[1].limb", "B, link", "unknown limb 'B'"),
        ],
    ),
    (
        "a-rejected-position-does-not-hide-a-missing-normal",
        [("{name: cA, limb: A, type: complete}", "{name: cA, limb: A, type: point, position: [0, x]}")],
        [
            ("contacts[0]", "{name: cA", "a 'point' contact needs `normal`"),
            ("contacts[0].position[1]", "x]", "must be a number"),
        ],
    ),
    (
        "a-rejected-matrix-given-with-a-position",
        [("base: {position: [2, 0, 0]}", "base: {position: [2, 0, 0], matrix: [[1, 0, 0, 2], [0, x, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}")],
        [
            ("limbs[1].base.matrix", "[[1, 0, 0, 2]", "give either matrix or position/rpy, not both"),
            ("limbs[1].base.matrix[1][1]", "x, 0, 0]", "must be a number"),
        ],
    ),
    (
        "a-number-out-of-range-does-not-stop-the-other-checks",
        [("a: 1.092033}", "a: 1.0e+300}"), ("{name: cA, limb: A, type: complete}", "{name: cA, limb: A, type: point}"), ("name: j4", "name: j5")],
        [
            ("limbs[0].joints[0].a", "1.0e+300", "1e+300 is too large"),
            ("limbs[1].joints[1].name", "j5, type: revolute, actuated: false", "duplicate joint name 'j5'"),
            ("contacts[0]", "{name: cA", "a 'point' contact needs `normal`"),
        ],
    ),
    (
        "a-rejected-link-does-not-hide-another-contact's",
        [("link: 3", "link: 3.5"), ("limb: A, type", "limb: A, link: 7, type")],
        [
            ("contacts[0].link", "7, type", "link 7 is out of range"),
            ("contacts[1].link", "3.5", "must be a whole number (the link's index) or a link's name, got 3.5"),
        ],
    ),
    (
        "a-contact-of-unknown-type-has-its-vectors-checked",
        [("{name: cA, limb: A, type: complete}", "{name: cA, limb: A, type: sticky, normal: [0, 0]}")],
        [
            ("contacts[0].type", "sticky", "must be one of point"),
            ("contacts[0].normal", "[0, 0]}", "a direction must not be the zero vector"),
        ],
    ),
    (
        "a-missing-required-key-among-other-problems",
        [("type: revolute, actuated: true, theta: 0.587204", "actuated: true, theta: 0.587204"), ("name: cB", "name: cA")],
        [
            ("limbs[0].joints[0].type", "{name: j1", "the required key 'type' is missing"),
            ("contacts[1].name", "cA, limb: B", "duplicate contact name 'cA'"),
        ],
    ),
    (
        "contacts-that-are-not-a-list",
        [(CONTACTS, "contacts: nothing\n"), ("name: B", "name: A")],
        [
            ("limbs[1].name", "A\n    base: {position: [2", "duplicate limb name 'A'"),
            ("contacts", "nothing", "must be a list"),
        ],
    ),
]


@pytest.mark.parametrize(("edits", "expected"), [c[1:] for c in EVERY_PROBLEM], ids=[c[0] for c in EVERY_PROBLEM])
def test_a_rejected_value_hides_only_the_checks_that_need_it(edits, expected):
    text = FIVEBAR
    for old, new in edits:
        text = edit(old, new, text)
    assert_located(text, expected)


def _valid_seeds() -> dict[str, dict]:
    seeds = {path.stem: M.spec_data(path) for path in SPEC_FILES}
    seeds["stewart"] = M.stewart()
    seeds["two_fingers"] = M.two_finger_point_grasp(passive_tip=True)
    seeds["pusher"] = M.pusher()
    return seeds


SEEDS = _valid_seeds()


@st.composite
def one_value_rejected(draw) -> tuple[dict, tuple]:
    """A valid mechanism with a wrongly sized ``Ww`` (a problem of its own) and one value, list
    or mapping replaced by one of the wrong type."""
    data = copy.deepcopy(SEEDS[draw(st.sampled_from(sorted(SEEDS)))])
    data.setdefault("weights", {})["Ww"] = [1, 2]
    path, node = draw(st.sampled_from([(p, n) for p, n in _nodes(data) if p]))
    parent = data
    for part in path[:-1]:
        parent = parent[part]
    parent[path[-1]] = [1] if isinstance(node, str) else "x"
    return data, path


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(one_value_rejected())
def test_one_rejected_value_gives_its_own_problem_and_no_consequence(case):
    """The value's problem, at its key (or at the weight it lies in), and the other problem of
    the file, unless it needs the rejected value: nothing less, nothing more."""
    data, path = case
    with pytest.raises(InputError) as err:
        load_data(data)
    problems = err.value.problems
    own = [p for p in problems if p.path != ("weights", "Ww") or path[:2] == ("weights", "Ww")]
    assert len(own) == 1, [p.format() for p in problems]
    (p,) = own
    assert path[: len(p.path)] == p.path and len(p.path) >= min(len(path), 2), (path, p.format())
    needs = path in (("planar",), ("weights",)) or path[:2] == ("weights", "Ww")
    assert len(problems) == (1 if needs else 2), [p.format() for p in problems]
    if not needs:
        (ww,) = [p for p in problems if p.path == ("weights", "Ww")]
        assert "the diagonal weight has 2 entries" in ww.message


# --- angles of a file in radians that look like degrees (issue "Validation", item 17) ----------

SLIDER = """\
name: slider
object: {position: [0, 0, 1]}
limbs:
  - name: L
    base: {rpy: [0, 0, 0.5]}
    joints:
      - {name: s, type: prismatic, actuated: true, theta: 0.25, d: 1, alpha: 1.5}
      - {name: r, type: revolute, actuated: true, theta: 0.5, a: 1}
contacts:
  - {name: c, limb: L, type: complete}
"""


@pytest.mark.parametrize(
    ("old", "new", "dotted", "needle", "shown"),
    [
        ("theta: 0.5", "theta: 33.6", "limbs[0].joints[1].theta", "33.6", "33.6"),  # a revolute joint's variable
        ("theta: 0.25", "theta: 90", "limbs[0].joints[0].theta", "90", "90"),  # a prismatic joint's constant angle
        ("alpha: 1.5", "alpha: -90.0", "limbs[0].joints[0].alpha", "-90.0", "-90"),
        ("0, 0.5]", "0, -400]", "limbs[0].base.rpy[2]", "-400", "-400"),
    ],
)
def test_an_angle_over_a_full_turn_in_a_radian_file_is_warned_of_at_its_place(old, new, dotted, needle, shown):
    text = edit(old, new, SLIDER)
    loaded = load_text(text, "m.yaml")
    (warning,) = loaded.warnings
    assert (warning.dotted, (warning.line, warning.col)) == (dotted, position_of(text, needle))
    assert warning.message.startswith(f"{shown} rad is more than a full turn (2π)")
    assert "angle_unit: deg" in warning.message
    line, col = position_of(text, needle)
    assert format_warning(warning) == f"m.yaml:{line}:{col}: {dotted}: warning: {warning.message}"
    assert manipcli.analyze(loaded).mobility["dof"] == manipcli.analyze(load_text(SLIDER)).mobility["dof"]


def test_the_warnings_are_in_file_order_and_the_file_says_rad_or_nothing():
    text = edit("theta: 0.25, d: 1, alpha: 1.5", "alpha: 100, d: 1, theta: 7", edit("0, 0.5]", "0, 45]", SLIDER))
    in_order = ["limbs[0].base.rpy[2]", "limbs[0].joints[0].alpha", "limbs[0].joints[0].theta"]
    assert [w.dotted for w in load_text(text).warnings] == in_order
    assert [w.dotted for w in load_text("angle_unit: rad\n" + text).warnings] == in_order
    assert load_text(SLIDER).warnings == ()
    # data without positions: in the order of the keys
    dotted = [(w.dotted, w.line, w.col) for w in load_data(yaml.safe_load(text)).warnings]
    assert sorted(dotted) == sorted((d, 0, 0) for d in in_order)


@pytest.mark.parametrize("value", [repr(2 * math.pi), "6.2832", "-6.2832", "-6.28", "3.141593"])
def test_a_full_turn_written_to_a_few_digits_is_not_warned_of(value):
    assert load_text(edit("theta: 0.5", f"theta: {value}", SLIDER)).warnings == ()


def test_a_degree_file_is_not_warned_of_even_beyond_a_full_turn():
    text = edit("theta: 0.5", "theta: 400", "angle_unit: deg\n" + SLIDER)
    assert load_text(text).warnings == ()


def test_an_invalid_file_reports_its_problems_not_its_warnings():
    text = edit("name: r", "name: s", edit("theta: 0.5", "theta: 33.6", SLIDER))
    assert [dotted for dotted, _, _ in located(text)] == ["limbs[0].joints[1].name"]


def test_a_joint_count_with_a_list_rejected_is_a_lower_bound():
    joints = [{"name": f"j{k}", "type": "revolute", "actuated": False, "a": 0.1} for k in range(501)]
    data = {
        "name": "long",
        "object": {"position": [0, 0, 0]},
        "limbs": [{"name": "A", "joints": joints}, {"name": "B", "joints": 5}],
        "contacts": [{"name": "c", "limb": "A", "type": "complete"}],
    }
    with pytest.raises(InputError) as err:
        load_data(data)
    assert [(p.dotted, p.message[:40]) for p in err.value.problems] == [
        ("limbs[1].joints", "must be a list, got 5"),
        ("limbs", "the mechanism has at least 501 joints; a"),
    ]
    data["limbs"][1]["joints"] = []
    with pytest.raises(InputError, match="the mechanism has 501 joints; at most 500"):
        load_data(data)
