"""Fuzzing ``manip``: valid mechanism files, mutated, run through the command line in-process.

Used two ways:

* ``tests/test_fuzz.py`` runs a short campaign in the test suite and replays ``tests/fuzz_corpus/``;
* ``python tests/fuzz_campaign.py`` (``make fuzz``) runs the long one: 10 000 cases by default,
  each failing case saved to a directory (``fuzz-failures/``), a summary printed, exit status 1
  if any case failed.

A case is a file (bytes) and a command (``analyze --format json``, ``validate``, ...). It passes
when the command ends by itself (no exception escapes it) with exit code 0 or 1, within
:data:`TIME_LIMIT` seconds (and, in the long campaign, within :data:`MEMORY_LIMIT` of address
space: more is a ``MemoryError``), and

* on exit 1: standard output is empty, standard error is not, and every line of it is
  ``FILE:LINE:COL: message`` (``FILE: error: message`` for an analysis error) with a position inside
  the file, a message of at most :data:`MAX_MESSAGE` characters and no Python internals in it;
* on exit 0: standard error holds only warnings, ``FILE: warning: ...`` (of the analysis) and
  ``FILE:LINE:COL: key: warning: ...`` (of the file, at a position inside it); JSON output is strict
  (RFC 8259, no NaN or Infinity), every eigenvalue and semi-axis is a finite number, eigenvalues are
  descending and non-negative, exactly ``zero`` of them are 0; and unless the analysis warns: no
  dimension is negative, no non-zero eigenvalue is below :data:`ROUND_OFF` times the largest of its
  index, and the indices that coincide in exact arithmetic (:data:`COINCIDENT`) agree to
  :data:`COINCIDENT_RTOL`.

The mutations (see :func:`cases`) start from valid files (the five-bars of ``specs/``, the builders
of ``tests/mechanisms.py`` and, in the long campaign, every example in ``specs/``) and drop, rename or duplicate keys, put values of the wrong type, huge,
tiny, negative, NaN and infinite numbers, long and odd strings, deep nesting, anchors and aliases
(shared and recursive nodes, alias bombs), scale every length, grow lists, truncate the text,
insert YAML snippets, tabs and control characters, and damage the bytes (non-UTF-8 bytes, other
encodings, NUL, line endings, truncation inside a character).
"""

from __future__ import annotations

import argparse
import copy
import hashlib
import json
import math
import re
import resource
import signal
import sys
import tempfile
import time
import warnings
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import seed as hypothesis_seed
from hypothesis import strategies as st
from hypothesis.errors import HypothesisWarning

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:  # run as a script: make `mechanisms` importable
    sys.path.insert(0, str(HERE))

from manipcli.golden import example_files  # noqa: E402

import mechanisms as M  # noqa: E402

SPECS = HERE.parent / "specs"
CORPUS = HERE / "fuzz_corpus"

TIME_LIMIT = 20.0
"""Seconds a single case may take (the machine may be shared; typical cases take 0.05 s)."""
MAX_MESSAGE = 1000
"""Longest message allowed on one line of standard error, in characters."""
MEMORY_LIMIT = 3 * 1024**3
"""Address space of the long campaign's process, in bytes (a case that needs more fails)."""

# Text that must never reach a user: Python internals and Pydantic's or PyYAML's own wording.
LEAKS = (
    "Traceback",
    "internal error",
    "Input should",
    "after validation",
    "function-wrap",
    "instance of",
    "Value error",
    "tag:yaml.org",
    "<class ",
    "object at 0x",
)

COMMANDS: tuple[tuple[str, ...], ...] = (
    ("analyze", "--format", "json"),
    ("analyze", "--format", "json"),
    ("analyze", "--format", "json"),
    ("analyze", "--format", "json", "--directions"),
    ("analyze", "--format", "jsonl"),
    ("analyze",),
    ("analyze", "--format", "json", "--tol", "1e-3"),
    ("analyze", "--format", "json", "--tol", "1e-15"),
    ("validate",),
    ("matrices", "--format", "json"),
    ("matrices",),
)


# --- the valid files the mutations start from -------------------------------------------------


def _seed_mechanisms(all_specs: bool) -> dict[str, Any]:
    """The five-bars and the builders of ``tests/mechanisms.py`` (a fixed set, so that the short
    campaign of the test suite draws the same cases whatever else ``specs/`` holds), and with
    ``all_specs`` every example in ``specs/`` as well."""
    seeds: dict[str, Any] = {}
    for path in (example_files(SPECS) if all_specs else (SPECS / f"fivebar_{c}.yaml" for c in "abc")):
        seeds[path.stem] = yaml.safe_load(path.read_text(encoding="utf-8"))
    seeds["stewart"] = M.stewart()
    seeds["pusher"] = M.pusher()
    seeds["two_fingers"] = M.two_finger_point_grasp(passive_tip=True)
    seeds["arm_4r"] = M.planar_arm([1.0, 0.8, 0.6, 0.5], [0.3, 0.5, -0.4, 0.7], contact="hard_finger")
    for i, mech in enumerate(M.random_spatial_set(3, seed=11)):
        seeds[f"spatial_{i}"] = mech
    for i, mech in enumerate(M.random_planar_set(3, seed=11)):
        seeds[f"planar_{i}"] = mech
    return seeds


SEEDS = _seed_mechanisms(all_specs=False)
SEED_TEXTS = {c: (SPECS / f"fivebar_{c}.yaml").read_text(encoding="utf-8") for c in "abc"}


# --- building blocks of the mutations ---------------------------------------------------------

NUMBERS: list[Any] = [
    0, -0.0, 1, -1, 2, 7, -3.5, 0.5, 1e-12, 1e-13, 1e-15, 1e-30, 1e-200, 1e-300, 5e-324, -5e-324,
    2.2250738585072014e-308, 1e11, 1e12, 1.0000001e12, 1e13, 1e100, 1e300, 1.7976931348623157e308,
    -1e300, float("nan"), float("inf"), float("-inf"), 10**12, 10**13, 2**63, 10**30, 10**400,
    -(10**400), math.pi, 123456789.123456789, 0.1 + 0.2, 1 - 2**-53,
]
STRINGS: list[str] = [
    "", " ", "x", "A", "B", "j1", "cA", "limb0", "c0", "L0J0", "revolute", "point", "null", "~", "true",
    "1e3", ".nan", "[/]", "[bold]x", "x [/bold] y", "[red]r[/red]", "[link=http://x]y", "\x1b[31mred",
    "a\nb", "tab\there", "\u202eevil", "é", "日本", "🤖", "\x00", "\ufeff", "\ud7ff", "x" * 300,
    "-", "- x", "a: b", "#", "&a", "*a", "!!str", "'", '"',
]
KEY_NAMES = [
    "name", "type", "actuated", "theta", "d", "a", "alpha", "link", "limb", "normal", "tangent", "axis",
    "position", "frame", "rpy", "matrix", "base", "convention", "joints", "limbs", "contacts", "object",
    "weights", "Wu", "Wq", "Ww", "Wtau", "planar", "angle_unit", "zzz", "", "<<", "1", "Name", "THETA",
]


def _other_values() -> list[Any]:
    return [
        None, True, False, *NUMBERS[:8], "x", "j1", "A", "cA", "", [], {}, [0, 0], [0, 0, 1], [1, 0, 0],
        [1, 2, 3, 4], [[1, 0], [0, 1]], [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
        [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]], [[1.0, 2.0], [3.0]], [float("nan")] * 3,
        "revolute", "prismatic", "point", "line", "soft_finger", "complete", "world", "deg", "modified",
        {"position": [0, 0]}, {"position": [0, 0, 0], "rpy": [0, 0, 0]}, [None], [[[]]], {"a": {"b": {}}},
        [True, False, True], ["1", "2", "3"], -1, 10**9, 3.0,
    ]


OTHER_VALUES = _other_values()

SNIPPETS = [
    "[", "]", "{", "}", ":", ": ", ",", "-", "- ", "&a ", "*a", "*a ", "<<: *a\n", "!!set ", "!x ", "!!python/object:os.system ",
    "!!binary ", "~", "'", '"', "#", "|", ">", "\t", "\n", "  ", "\x00", "\x07", "\x1b", "\x85", "\u2028", "é",
    ".nan", ".inf", "-.inf", "1e999", "0x10", "0o17", "010", "1:30", "2001-12-14", "=", "?", "? x\n", "%YAML 1.1\n",
    "---\n", "...\n", "--- !!map\n", "&a [*a]", "&b {k: *b}", "name: dup\n", "link: 0", "type: point",
    "normal: [0, 0]", "axis: ", "weights: ", "planar: false", "planar: true", "\ufeff", "\r", "\r\n",
]
BAD_BYTES = [
    b"\xff", b"\xfe", b"\xc3", b"\xc3(", b"\xed\xa0\x80", b"\xf4\x90\x80\x80", b"\xc0\xaf", b"\x80", b"\xe2\x82",
    b"\x00", b"\x00\x00\x00", b"\x1a", b"\xef\xbb\xbf",
]
ENCODINGS = ["utf-16", "utf-16-le", "utf-16-be", "utf-32", "latin-1", "cp1252", "utf-8-sig"]


def _nodes(node: Any, path: tuple = ()) -> list[tuple[tuple, Any]]:
    """Every (path, node) of a tree of dicts and lists, the root first (shared nodes once)."""
    out = []
    seen: set[int] = set()

    def walk(n, p):
        if isinstance(n, (dict, list)):
            if id(n) in seen:
                return
            seen.add(id(n))
        out.append((p, n))
        items = list(n.items()) if isinstance(n, dict) else list(enumerate(n)) if isinstance(n, list) else []
        for k, child in items:
            walk(child, (*p, k))

    walk(node, path)
    return out


def _set(data: Any, path: tuple, value: Any) -> None:
    parent = data
    for part in path[:-1]:
        parent = parent[part]
    parent[path[-1]] = value


def _pick(draw, data: Any, want: Callable[[tuple, Any], bool]) -> tuple[tuple, Any] | None:
    nodes = [(p, n) for p, n in _nodes(data) if want(p, n)]
    return draw(st.sampled_from(nodes)) if nodes else None


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _times(v: Any, s: float) -> Any:
    """``v * s`` for a number (an integer too large for a float is left alone), else ``v``."""
    if not _is_number(v):
        return v
    try:
        return v * s
    except OverflowError:
        return v


def scale_lengths(data: Any, s: float) -> None:
    """Multiply every length of a mechanism (in place, as far as its shape allows) by ``s``."""
    if not isinstance(data, dict):
        return
    obj = data.get("object")
    if isinstance(obj, dict) and isinstance(obj.get("position"), list):
        obj["position"] = [_times(v, s) for v in obj["position"]]
    for limb in data.get("limbs", []) if isinstance(data.get("limbs"), list) else []:
        if not isinstance(limb, dict):
            continue
        base = limb.get("base")
        if isinstance(base, dict):
            if isinstance(base.get("position"), list):
                base["position"] = [_times(v, s) for v in base["position"]]
            matrix = base.get("matrix")
            if isinstance(matrix, list):
                for row in matrix[:3]:
                    if isinstance(row, list) and len(row) == 4:
                        row[3] = _times(row[3], s)
        for joint in limb.get("joints", []) if isinstance(limb.get("joints"), list) else []:
            if not isinstance(joint, dict):
                continue
            for key in ("a", "d"):
                if key in joint:
                    joint[key] = _times(joint[key], s)
    for contact in data.get("contacts", []) if isinstance(data.get("contacts"), list) else []:
        if isinstance(contact, dict) and isinstance(contact.get("position"), list):
            contact["position"] = [_times(v, s) for v in contact["position"]]


# --- mutations of the data --------------------------------------------------------------------


def op_drop(draw, data) -> str:
    hit = _pick(draw, data, lambda p, n: isinstance(n, dict) and bool(n))
    if hit is None:
        return "drop:none"
    path, node = hit
    key = draw(st.sampled_from(sorted(node, key=str)))
    del node[key]
    return f"drop:{key}"


def op_rename(draw, data) -> str:
    hit = _pick(draw, data, lambda p, n: isinstance(n, dict) and bool(n))
    if hit is None:
        return "rename:none"
    path, node = hit
    key = draw(st.sampled_from(sorted(node, key=str)))
    how = draw(st.sampled_from(["typo", "upper", "suffix", "other", "number", "long", "unicode"]))
    k = str(key)
    if how == "typo" and len(k) > 1:
        i = draw(st.integers(0, len(k) - 2))
        new: Any = k[:i] + k[i + 1] + k[i] + k[i + 2 :]
    elif how == "upper":
        new = k.upper()
    elif how == "suffix":
        new = k + draw(st.sampled_from(["s", "_", "1", " ", "x"]))
    elif how == "number":
        new = draw(st.sampled_from([0, 1, 2.5, True, None]))
    elif how == "long":
        new = k * draw(st.integers(50, 5000))
    elif how == "unicode":
        new = draw(st.text(min_size=1, max_size=8))
    else:
        new = draw(st.sampled_from(KEY_NAMES))
    value = node.pop(key)
    node[new] = value
    return f"rename:{key}->{str(new)[:20]}"


def op_retype(draw, data) -> str:
    hit = _pick(draw, data, lambda p, n: bool(p))
    if hit is None:
        return "retype:none"
    path, _ = hit
    _set(data, path, copy.deepcopy(draw(st.sampled_from(OTHER_VALUES))))
    return f"retype:{path[-1]}"


def op_number(draw, data) -> str:
    hit = _pick(draw, data, lambda p, n: bool(p) and _is_number(n))
    if hit is None:
        return "number:none"
    path, value = hit
    how = draw(st.sampled_from(["special", "special", "negate", "times"]))
    if how == "special":
        new = draw(st.sampled_from(NUMBERS))
    elif how == "negate":
        new = -value
    else:
        new = _times(value, 10.0 ** draw(st.integers(-320, 300)))
    _set(data, path, new)
    return f"number:{path[-1]}={str(new)[:12]}"


def op_scale(draw, data) -> str:
    exponent = draw(st.integers(-320, 14))
    scale_lengths(data, 10.0**exponent)
    return f"scale:1e{exponent}"


def op_string(draw, data) -> str:
    hit = _pick(draw, data, lambda p, n: bool(p) and isinstance(n, str))
    if hit is None:
        return "string:none"
    path, _ = hit
    how = draw(st.sampled_from(["odd", "odd", "long", "text"]))
    if how == "odd":
        new = draw(st.sampled_from(STRINGS))
    elif how == "long":
        new = draw(st.sampled_from(["x", "é", "[", "ab"])) * draw(st.integers(100, 200_000))
    else:
        new = draw(st.text(max_size=20))
    _set(data, path, new)
    return f"string:{path[-1]}"


def op_deep(draw, data) -> str:
    hit = _pick(draw, data, lambda p, n: bool(p))
    if hit is None:
        return "deep:none"
    path, node = hit
    depth = draw(st.integers(1, 150))
    value: Any = copy.deepcopy(node) if draw(st.booleans()) else 1
    for k in range(depth):
        value = [value] if (k % 2 == 0) == draw(st.booleans()) else {"k": value}
    _set(data, path, value)
    return f"deep:{depth}"


def op_alias(draw, data) -> str:
    """Share a node between two places (PyYAML writes an anchor and an alias), make a node
    contain itself, or put an alias bomb under a key."""
    how = draw(st.sampled_from(["share", "share", "recursive", "bomb"]))
    containers = [(p, n) for p, n in _nodes(data) if p and isinstance(n, (dict, list))]
    if how == "share" and containers:
        src_path, src = draw(st.sampled_from(containers))
        dst = _pick(draw, data, lambda p, n: bool(p) and p[: len(src_path)] != src_path and src_path[: len(p)] != p)
        if dst is not None:
            _set(data, dst[0], src)
            return "alias:share"
        return "alias:none"
    if how == "recursive" and containers:
        path, node = draw(st.sampled_from(containers))
        if isinstance(node, list):
            node.append(node)
        else:
            node[draw(st.sampled_from(KEY_NAMES))] = node
        return "alias:recursive"
    levels = draw(st.integers(2, 12))
    width = draw(st.integers(2, 10))
    bomb: Any = ["lol"] * width
    for _ in range(levels):
        bomb = [bomb] * width
    where = _pick(draw, data, lambda p, n: bool(p)) or (("zzz",), None)
    if isinstance(data, dict):
        _set(data, where[0], bomb)
    return f"alias:bomb{width}^{levels}"


def op_grow(draw, data) -> str:
    """Repeat an item of a list, renamed when it has a name, so that the file stays valid."""
    hit = _pick(draw, data, lambda p, n: isinstance(n, list) and bool(n) and all(isinstance(x, dict) for x in n))
    if hit is None:
        return "grow:none"
    path, node = hit
    item = draw(st.sampled_from(node))
    # (bounded: grown twice, 2000 limbs of 2000 joints would take the generator's own memory)
    room = MAX_GROWTH // max(1, len(_nodes(data)) + len(_nodes(item)))
    k = min(draw(st.sampled_from([1, 2, 5, 50, 120, 300, 2000])), max(room, 1))
    for i in range(k):
        new = copy.deepcopy(item)
        if isinstance(new.get("name"), str) and draw(st.booleans()) or k > 5:
            new["name"] = f"{new.get('name')}~{i}"
        node.append(new)
    return f"grow:{path[-1] if path else 'root'}x{k}"


def op_shuffle(draw, data) -> str:
    hit = _pick(draw, data, lambda p, n: isinstance(n, list) and len(n) > 1)
    if hit is None:
        return "shuffle:none"
    _, node = hit
    node[:] = draw(st.permutations(node))
    return "shuffle"


def op_flag(draw, data) -> str:
    if not isinstance(data, dict):
        return "flag:none"
    key, values = draw(
        st.sampled_from(
            [("planar", [True, False]), ("angle_unit", ["rad", "deg", "grad"]), ("name", ["", "x"])]
        )
    )
    data[key] = draw(st.sampled_from(values))
    return f"flag:{key}"


MAX_GROWTH = 100_000
"""Most values :func:`op_grow` lets a mechanism grow to (the loader refuses 200 000 anyway)."""

DATA_OPS = [
    op_drop, op_rename, op_retype, op_number, op_number, op_scale, op_string, op_deep, op_alias, op_grow,
    op_shuffle, op_flag,
]


# --- mutations of the text and the bytes ------------------------------------------------------


def text_op(draw, text: str) -> tuple[str, str]:
    how = draw(st.sampled_from(["dup_line", "drop_line", "truncate", "snippet", "snippet", "delete", "tabs", "replace"]))
    lines = text.split("\n")
    if how == "dup_line":
        k = draw(st.integers(0, len(lines) - 1))
        lines[k:k] = [lines[k]] * draw(st.integers(1, 3))
        return "\n".join(lines), how
    if how == "drop_line":
        k = draw(st.integers(0, len(lines) - 1))
        del lines[k]
        return "\n".join(lines), how
    if how == "truncate":
        return text[: draw(st.integers(0, len(text)))], how
    i = draw(st.integers(0, len(text)))
    if how == "snippet":
        return text[:i] + draw(st.sampled_from(SNIPPETS)) + text[i:], how
    if how == "delete":
        return text[:i] + text[i + draw(st.integers(1, 60)) :], how
    if how == "tabs":
        return re.sub(r"(?m)^  ", "\t", text, count=draw(st.integers(1, 5))), how
    return text[:i] + draw(st.text(min_size=1, max_size=4)) + text[i + 1 :], how


def byte_op(draw, raw: bytes) -> tuple[bytes, str]:
    how = draw(st.sampled_from(["bad", "bad", "encoding", "random", "truncate", "newlines", "bom"]))
    i = draw(st.integers(0, len(raw)))
    if how == "bad":
        return raw[:i] + draw(st.sampled_from(BAD_BYTES)) + raw[i:], how
    if how == "encoding":
        enc = draw(st.sampled_from(ENCODINGS))
        text = raw.decode("utf-8", errors="replace")
        if draw(st.booleans()):
            text = text.replace("name: ", "name: é", 1)
        return text.encode(enc, errors="replace"), f"{how}:{enc}"
    if how == "random":
        return raw[:i] + draw(st.binary(min_size=1, max_size=16)) + raw[i:], how
    if how == "truncate":
        return raw[:i], how
    if how == "newlines":
        return raw.replace(b"\n", draw(st.sampled_from([b"\r\n", b"\r", b"\n\n", b"\x85"]))), how
    return b"\xef\xbb\xbf" + raw, how


def dump(draw, data: Any) -> str:
    style = draw(st.sampled_from([False, None, True]))
    try:
        return yaml.safe_dump(
            data,
            default_flow_style=style,
            sort_keys=draw(st.booleans()),
            allow_unicode=draw(st.booleans()),
            width=draw(st.sampled_from([80, 20, 10_000])),
        )
    except (yaml.YAMLError, RecursionError, ValueError):
        return yaml.safe_dump({"name": "undumpable", "limbs": 1})


# --- cases ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Case:
    """A file and a command to run on it; ``recipe`` says how the file was made."""

    raw: bytes
    command: tuple[str, ...] = ("analyze", "--format", "json")
    recipe: tuple[str, ...] = ()


@st.composite
def cases(draw, seeds: dict[str, Any] | None = None) -> Case:
    """A mutated mechanism file and a command (``seeds``: the valid mechanisms to start from,
    default :data:`SEEDS`).

    About one case in five keeps its data intact (so that its numbers, once scaled or replaced,
    reach the analysis); the others get up to three mutations of the data, then of the text, then
    of the bytes.
    """
    recipe: list[str] = []
    if draw(st.integers(0, 9)) == 0:  # the shipped text with its comments and flow mappings
        name = draw(st.sampled_from(sorted(SEED_TEXTS)))
        text = SEED_TEXTS[name]
        recipe.append(f"text:{name}")
    else:
        seeds = SEEDS if seeds is None else seeds
        name = draw(st.sampled_from(sorted(seeds)))
        data = copy.deepcopy(seeds[name])
        recipe.append(name)
        for _ in range(draw(st.integers(0, 3))):
            op = draw(st.sampled_from(DATA_OPS))
            try:
                recipe.append(op(draw, data))
            except (RecursionError, MemoryError, OverflowError):  # of the generator, on odd data
                recipe.append(f"{op.__name__}:skipped")
        text = dump(draw, data)
    for _ in range(draw(st.sampled_from([0, 0, 0, 1, 1, 2]))):
        text, what = text_op(draw, text)
        recipe.append(what)
    raw = text.encode("utf-8", errors="surrogatepass")
    for _ in range(draw(st.sampled_from([0, 0, 0, 0, 1]))):
        raw, what = byte_op(draw, raw)
        recipe.append(what)
    command = draw(st.sampled_from(COMMANDS))
    return Case(raw, command, tuple(recipe))


# --- running and judging one case -------------------------------------------------------------


@dataclass
class Outcome:
    """What a case did: its exit code, how long it took, and what was wrong (``None``: nothing)."""

    exit_code: int | None
    seconds: float
    failure: str | None = None
    warnings: int = 0
    analysis_error: bool = False
    stdout: str = ""
    stderr: str = ""


_POSITION = re.compile(r"^(?P<line>\d+):(?P<col>\d+): (?P<message>.+)$")
_LOCATED_WARNING = re.compile(r"^(?P<line>\d+):(?P<col>\d+): (?:\S+: )?warning: \S")
_LINE_BREAK = re.compile("\r\n|[\n\r\x85\u2028\u2029]")


class _Timeout(Exception):
    pass


def _alarm(signum, frame):  # pragma: no cover - only when a case hangs
    raise _Timeout()


def run(case: Case, workdir: Path, *, time_limit: float = TIME_LIMIT) -> Outcome:
    """Run ``manip COMMAND FILE`` in-process on the case's bytes and judge the result."""
    from typer.testing import CliRunner

    from manipcli.cli import app

    path = workdir / "case.yaml"
    path.write_bytes(case.raw)
    args = [*case.command[:1], str(path), *case.command[1:]]
    use_alarm = hasattr(signal, "setitimer") and _main_thread()
    if use_alarm:
        old = signal.signal(signal.SIGALRM, _alarm)
        signal.setitimer(signal.ITIMER_REAL, 2 * time_limit)
    start = time.perf_counter()
    try:
        result = CliRunner().invoke(app, args, catch_exceptions=True)
    except _Timeout:  # raised outside the command (the runner catches it inside)
        return Outcome(None, time.perf_counter() - start, "no result in twice the time limit (stopped)")
    finally:
        if use_alarm:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old)
    seconds = time.perf_counter() - start
    outcome = Outcome(result.exit_code, seconds, stdout=result.stdout, stderr=result.stderr)
    outcome.failure = judge(case, str(path), result)
    outcome.warnings = sum(1 for ln in result.stderr.splitlines() if _is_warning(str(path), ln))
    outcome.analysis_error = any(ln.startswith(f"{path}: error: ") for ln in result.stderr.splitlines())
    if outcome.failure is None and seconds > time_limit:
        outcome.failure = f"took {seconds:.1f} s (limit {time_limit:g} s)"
    return outcome


def _main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


def judge(case: Case, file: str, result: Any) -> str | None:
    """What is wrong with the result of running ``case`` on ``file``, or ``None``."""
    exc = result.exception
    if isinstance(exc, _Timeout):
        return "no result in twice the time limit (stopped)"
    if exc is not None and not isinstance(exc, SystemExit):
        import traceback

        tb = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
        return f"exception {type(exc).__name__}: {exc}\n{tb}"
    if result.exit_code not in (0, 1):
        return f"exit code {result.exit_code}"
    out, err = result.stdout, result.stderr
    for leak in LEAKS:
        if leak in err or leak in out[:10_000]:
            return f"{leak!r} in the output:\n{err[:2000]}"
    lines = err.splitlines()
    if result.exit_code == 1:
        if out:
            return "exit 1 with something on standard output"
        if not lines:
            return "exit 1 without a message"
        return _judge_messages(case, file, lines)
    for ln in lines:
        if not _is_warning(file, ln):
            return f"exit 0 with a line on standard error that is not a warning: {ln[:300]!r}"
        if not ln.startswith(f"{file}: warning: ") and _outside(case, ln[len(file) + 1 :]):
            return f"a warning placed outside the file: {ln[:300]!r}"
    warned = any(ln.startswith(f"{file}: warning: ") for ln in lines)  # the analysis's, not the file's
    command = case.command
    if command[0] == "validate":
        return "validate printed something on success" if out else None
    if "--format" not in command:
        return None if out.strip() else "no output"
    try:
        docs = [_strict_json(out)] if "jsonl" not in command else [_strict_json(ln) for ln in out.splitlines()]
    except ValueError as exc:
        return f"output is not strict JSON: {exc}"
    if command[0] == "matrices":
        return _judge_matrices(docs[0])
    for doc in docs:
        problem = _judge_analysis(doc, warned)
        if problem:
            return problem
    return None


def _is_warning(file: str, line: str) -> bool:
    """Whether a line of standard error is a warning: the analysis's or, at its place, the file's."""
    if line.startswith(f"{file}: warning: "):
        return True
    return line.startswith(f"{file}:") and _LOCATED_WARNING.match(line[len(file) + 1 :]) is not None


def _outside(case: Case, located: str) -> bool:
    """Whether ``LINE:COL: ...`` names a position that the case's text does not have."""
    found = _POSITION.match(located)
    if found is None:
        return True
    try:
        n_lines = len(_LINE_BREAK.split(case.raw.decode("utf-8-sig")))
    except UnicodeDecodeError:  # a file that loads is text
        return False
    line, col = int(found["line"]), int(found["col"])
    return line > n_lines + 1 or (line == 0) != (col == 0)


def _judge_messages(case: Case, file: str, lines: list[str]) -> str | None:
    try:
        text = case.raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = None
    n_lines = len(_LINE_BREAK.split(text)) if text is not None else None
    for ln in lines:
        if ln.startswith(f"{file}: warning: "):
            continue
        if ln.startswith(f"{file}: error: "):
            message = ln[len(f"{file}: error: ") :]
        elif ln.startswith(f"{file}:"):
            found = _POSITION.match(ln[len(file) + 1 :])
            if not found:
                return f"a message line without FILE:LINE:COL: {ln[:300]!r}"
            line, col, message = int(found["line"]), int(found["col"]), found["message"]
            if n_lines is not None and (line > n_lines + 1 or (line == 0) != (col == 0)):
                return f"position {line}:{col} outside the file ({n_lines} lines): {ln[:300]!r}"
        else:
            return f"a message line that does not name the file: {ln[:300]!r}"
        if not message.strip():
            return f"an empty message: {ln!r}"
        if len(message) > MAX_MESSAGE:
            return f"a message of {len(message)} characters: {message[:200]!r}..."
    return None


def _strict_json(text: str) -> Any:
    def refuse(token: str):
        raise ValueError(f"non-standard token {token}")

    return json.loads(text, parse_constant=refuse)


def _finite_numbers(x: Any) -> bool:
    if isinstance(x, list):
        return all(_finite_numbers(v) for v in x)
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _judge_matrices(doc: Any) -> str | None:
    for key in ("J_tilde", "G_tilde", "H", "J_a", "J_p", "G"):
        if not _finite_numbers(doc[key]["data"]):
            return f"matrices: {key} holds a number that is not finite"
    return None


INDEX_NAMES = M.INDEX_NAMES
ROUND_OFF = 1e-13
"""A non-zero eigenvalue below ``ROUND_OFF`` times the largest of its index carries no digits."""


def _judge_analysis(doc: Any, warned: bool) -> str | None:
    dims = {**doc["mobility"], **doc["statics"]}
    negative = {k: v for k, v in dims.items() if v < 0}
    if negative and not warned:
        return f"negative dimensions without a warning: {negative}"
    for name in INDEX_NAMES:
        ix = doc[name]
        lam = ix["eigenvalues"]
        if not _finite_numbers(lam) or not _finite_numbers(ix["semi_axes"]):
            return f"{name}: an eigenvalue or semi-axis that is not a finite number: {lam}"
        if any(v < 0 for v in lam):
            return f"{name}: a negative eigenvalue {lam}"
        if any(a < b for a, b in zip(lam, lam[1:], strict=False)):
            return f"{name}: eigenvalues not descending {lam}"
        if not 0 <= ix["zero"] <= len(lam) or ix["infinite"] < 0:
            return f"{name}: zero {ix['zero']} / infinite {ix['infinite']} do not fit {lam}"
        if sum(1 for v in lam if v == 0.0) != ix["zero"]:
            return f"{name}: {ix['zero']} zero eigenvalue(s) counted, but the list is {lam}"
        nonzero = [v for v in lam if v > 0]
        if nonzero and nonzero[-1] < ROUND_OFF * nonzero[0] and not warned:
            return f"{name}: eigenvalue {nonzero[-1]:.3g} below the round-off of {nonzero[0]:.3g}, no warning"
        for row in ix.get("directions", []):
            if not _finite_numbers(row["task"]) or not _finite_numbers(row["joint"]):
                return f"{name}: a direction that is not finite"
    if not warned:  # math.md: these coincide in exact arithmetic
        for group in COINCIDENT:
            values = [[v for v in doc[name]["eigenvalues"] if v > 0] for name in group]
            for name, other in zip(group[1:], values[1:], strict=True):
                if not _close(values[0], other):
                    return f"{group[0]} {values[0]} and {name} {other} differ, without a warning"
    return None


COINCIDENT = (
    ("force_worst_optimized", "active_force", "passive_force"),
    ("kinematic", "kinematic_active", "kinematic_passive"),
)
"""Indices whose non-zero finite eigenvalues coincide (math.md)."""
COINCIDENT_RTOL = 1e-6


def _close(a: list[float], b: list[float]) -> bool:
    if len(a) != len(b):
        return False
    top = max([*a, *b], default=0.0)
    return all(abs(x - y) <= COINCIDENT_RTOL * max(abs(x), abs(y)) + 1e-12 * top for x, y in zip(a, b, strict=True))


# --- the campaign -----------------------------------------------------------------------------


@dataclass
class Report:
    cases: int = 0
    exit_codes: Counter = field(default_factory=Counter)
    warned: int = 0
    analysis_errors: int = 0
    failures: list[tuple[Case, Outcome]] = field(default_factory=list)
    slowest: tuple[float, tuple[str, ...]] = (0.0, ())
    seconds: float = 0.0
    aborted: str | None = None

    def add(self, case: Case, outcome: Outcome) -> None:
        self.cases += 1
        self.exit_codes[outcome.exit_code] += 1
        self.warned += outcome.warnings > 0
        self.analysis_errors += outcome.analysis_error
        if outcome.seconds > self.slowest[0]:
            self.slowest = (outcome.seconds, case.recipe)
        if outcome.failure is not None:
            self.failures.append((case, outcome))

    def summary(self) -> str:
        kinds = Counter(kind(o.failure or "") for _, o in self.failures)
        detail = ", ".join(f"{kinds[k]} {k}" for k in KINDS)
        return (
            f"{self.cases} cases in {self.seconds:.0f} s: {self.exit_codes[0]} exit 0 "
            f"({self.warned} of them with warnings), {self.exit_codes[1]} exit 1 with a message "
            f"({self.analysis_errors} of them from the analysis, the others from the loader); "
            f"{len(self.failures)} failures ({detail}); slowest case "
            f"{self.slowest[0]:.2f} s ({' '.join(self.slowest[1])})"
        )

    @property
    def tracebacks(self) -> int:
        return sum(1 for _, o in self.failures if kind(o.failure or "") == "tracebacks")


KINDS = ("tracebacks", "over time", "bad messages", "bad output", "unsupported numbers")


def kind(failure: str) -> str:
    """The kind of a failure, for the summary: an exception, time, the messages of exit 1, the
    output of exit 0 (JSON, exit code, stray lines), or numbers the numerics do not support."""
    if failure.startswith(("exception", "'Traceback'", "'internal error'")):
        return "tracebacks"
    if failure.startswith(("took", "no result")):
        return "over time"
    if any(w in failure for w in ("message", "position", "does not name the file", "in the output")):
        return "bad messages"
    if any(w in failure for w in ("eigenvalue", "differ", "negative dimensions", "not finite", "descending")):
        return "unsupported numbers"
    return "bad output"


def save(case: Case, outcome: Outcome, directory: Path) -> Path:
    """Write a failing case as ``<digest>.yaml`` and its diagnosis next to it (``.txt``)."""
    directory.mkdir(parents=True, exist_ok=True)
    digest = hashlib.sha1(case.raw + " ".join(case.command).encode()).hexdigest()[:12]
    path = directory / f"{digest}.yaml"
    path.write_bytes(case.raw)
    (directory / f"{digest}.txt").write_text(
        f"command: manip {case.command[0]} FILE {' '.join(case.command[1:])}\n"
        f"recipe: {' '.join(case.recipe)}\nexit code: {outcome.exit_code}\n"
        f"seconds: {outcome.seconds:.2f}\n\n{outcome.failure}\n\nstderr:\n{outcome.stderr[:5000]}\n",
        encoding="utf-8",
    )
    return path


#: Cases generated by one run of the generator: hypothesis keeps what it generated during a run
#: (megabytes a case, for these files), so a long campaign is a sequence of runs, each with its
#: own seed drawn from the campaign's, and the memory stays bounded.
BATCH = 200


def campaign(
    n: int, seed: int, *, time_limit: float = TIME_LIMIT, progress: bool = False, all_specs: bool = True
) -> Report:
    """Run ``n`` generated cases (hypothesis, generation only: no shrinking, no database),
    starting from :data:`SEEDS` and, with ``all_specs``, every example in ``specs/``; in runs of
    at most :data:`BATCH` cases, the ``k``-th seeded with ``seed`` and ``k`` (the first with
    ``seed`` alone, so that a short campaign is the run it always was)."""
    report = Report()
    seeds = _seed_mechanisms(all_specs=all_specs)
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="manip-fuzz-") as tmp:
        workdir = Path(tmp)
        for k, first in enumerate(range(0, n, BATCH)):
            size = min(BATCH, n - first)

            @hypothesis_seed(seed if k == 0 else hash((seed, k)) & 0xFFFFFFFF)
            @settings(
                max_examples=size,
                deadline=None,
                database=None,
                phases=[Phase.generate],
                suppress_health_check=list(HealthCheck),
            )
            @given(cases(seeds))
            def one(case: Case) -> None:
                report.add(case, run(case, workdir, time_limit=time_limit))
                if progress and report.cases % 500 == 0:
                    print(f"  {report.cases} cases, {len(report.failures)} failures", file=sys.stderr, flush=True)

            try:
                one()
            except Exception as exc:  # the generator itself failed: report what ran, and why it stopped
                report.aborted = f"{type(exc).__name__}: {exc}"
                break
    report.seconds = time.perf_counter() - start
    return report


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Long fuzzing campaign of the manip command line.")
    parser.add_argument("--cases", type=int, default=10_000, help="number of cases (default 10000)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the generator (default 0)")
    parser.add_argument(
        "--save", type=Path, default=Path("fuzz-failures"), help="directory for failing cases (default fuzz-failures)"
    )
    parser.add_argument("--time-limit", type=float, default=TIME_LIMIT, help="seconds per case")
    parser.add_argument("--memory-limit", type=float, default=MEMORY_LIMIT / 1024**3, help="GiB of address space")
    args = parser.parse_args(argv)
    limit = int(args.memory_limit * 1024**3)
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    warnings.simplefilter("error")  # as the test suite does: a numpy warning is a failure
    warnings.simplefilter("default", HypothesisWarning)  # (about the generator, not about manip)
    report = campaign(args.cases, args.seed, time_limit=args.time_limit, progress=True)
    print(f"fuzz: {report.summary()}")
    saved: set[Path] = set()
    for case, outcome in report.failures:
        path = save(case, outcome, args.save)
        if path in saved:  # hypothesis may generate a case twice
            continue
        saved.add(path)
        first = (outcome.failure or "").splitlines()[0]
        print(f"  FAIL {path} [{' '.join(case.recipe)}] manip {' '.join(case.command)}: {first[:300]}")
    if report.cases < args.cases:
        why = f": the generator failed ({report.aborted})" if report.aborted else ""
        print(f"fuzz: only {report.cases} of {args.cases} cases ran{why}", file=sys.stderr)
        return 1
    return 1 if report.failures else 0


if __name__ == "__main__":
    sys.exit(main())
