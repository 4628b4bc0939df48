"""Stored results ("golden" files): reading them as untrusted input, numeric comparison key by
key, and their regeneration.

A stored result is input like a mechanism file, and :func:`read_stored` refuses a bad one with
messages that name the file and, wherever it can, the line, column and key of each problem,
never with an internal error: a file over :data:`MAX_BYTES` or that cannot be read, text that is
not UTF-8, text that is not JSON, the non-JSON tokens ``NaN``, ``Infinity`` and ``-Infinity``
(Python's ``json`` accepts them), numbers out of the range of a double, integers longer than
:data:`MAX_INT_DIGITS` digits, nesting deeper than :data:`MAX_DEPTH`, duplicate keys, a top level
that is not an object or has no ``format`` tag naming ``manipcli.analysis/...``, and keys the
comparison relies on (``mobility``, ``statics``, the six index sections, ``rank``, ...) holding
a type the tool does not write, or a ``rank.tol`` outside [machine precision, 1). Keys it
does not know are left alone (they are compared as they are). Every problem is reported in one
run, in file order (the first :data:`MAX_PROBLEMS`, then a count of the others).

:func:`compare` takes any JSON values: it walks them with its own stack (no recursion limit),
and an integer too large for a float differs from every float instead of overflowing.

``python -m manipcli.golden regenerate SPECS_DIR GOLDEN_DIR`` rewrites ``GOLDEN_DIR/<stem>.json``
for every ``SPECS_DIR/<stem>.yaml``, and the stored design sweeps of ``GOLDEN_DIR/designs``
(:func:`regenerate_designs`); it is what ``make golden`` runs.
"""

from __future__ import annotations

import json
import math
import os
import re
import sys
from collections.abc import Callable, Collection, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .analysis import INDEX_NAMES, MIN_TOL
from .defaults import DEFAULT_ATOL, DEFAULT_RTOL
from .errors import FileError, InputError, Problem
from .errors import Path as KeyPath
from .result import FORMAT
from .source import clip, decode, printable, tidy

# Keys whose values are not results but diagnostics of round-off: compared by presence only.
UNCOMPARED = {"file", "margin"}
RUN_TOLERANCE = ("rank.tol", "rank.threshold")
"""The keys that hold the rank tolerance of a run (and the threshold it gives, ``tol × scale``)
rather than its result: compared by presence only when :func:`check` is given ``tol``."""

MAX_BYTES = 10 * 1024 * 1024
"""Largest stored result read, in bytes (a real one is a few kilobytes)."""
MAX_DEPTH = 64
"""Deepest nesting of JSON arrays and objects accepted (a stored result needs 5)."""
MAX_INT_DIGITS = 100
"""Longest integer accepted, in digits (the integers of a result are counts and ranks)."""
MAX_PROBLEMS = 100
"""Most problems of a stored result listed; one last line counts the others."""

FAMILY = FORMAT.split("/")[0]
"""The ``format`` tag of a stored result without its version: ``manipcli.analysis``."""


@dataclass(frozen=True)
class Difference:
    """One key at which a stored result and a new one differ."""

    key: str
    stored: Any
    now: Any

    def format(self) -> str:
        return f"{printable(self.key)}: {_show(self.stored)} → {_show(self.now)}"


MISSING = object()


def _show(value: Any) -> str:
    """A value on one line: JSON, or a summary of what JSON cannot write (a huge integer, a
    value nested too deeply to encode)."""
    if value is MISSING:
        return "(missing)"
    if isinstance(value, str):
        return repr(value)
    try:
        return json.dumps(value)
    except (ValueError, TypeError, RecursionError):
        if isinstance(value, int):
            return f"(an integer of about {max(1, int(value.bit_length() * math.log10(2)))} digits)"
        if isinstance(value, (list, dict)):
            return f"({'a list' if isinstance(value, list) else 'an object'} of {len(value)} items)"
        return f"(a {type(value).__name__})"


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def compare(
    stored: Any,
    now: Any,
    *,
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
    key: str = "",
    ignore: Collection[str] = (),
) -> list[Difference]:
    """Every difference between two JSON values: numbers within ``atol + rtol * |stored|`` agree.

    Missing and extra keys, list lengths, types, strings and booleans are compared exactly;
    ``warnings`` by their number; the keys named in :data:`UNCOMPARED`, and those whose whole
    dotted key (``rank.tol``) is in ``ignore``, only by presence. Integers are compared exactly
    with integers; an integer too large for a float differs from every float. The walk keeps
    its own stack, so that no nesting depth makes it fail.
    """
    out: list[Difference] = []
    # Depth first, in the order of the keys: each item is a pair still to compare, or a
    # difference to report once everything pushed after it has been handled.
    todo: list[tuple[Any, Any, str] | Difference] = [(stored, now, key)]
    while todo:
        item = todo.pop()
        if isinstance(item, Difference):
            out.append(item)
            continue
        a, b, here = item
        if isinstance(a, dict) and isinstance(b, dict):
            pending: list[tuple[Any, Any, str] | Difference] = []
            for k in a:
                sub = f"{here}.{k}" if here else k
                if k not in b:
                    pending.append(Difference(sub, a[k], MISSING))
                elif k in UNCOMPARED or sub in ignore:
                    continue
                elif k == "warnings" and isinstance(a[k], list) and isinstance(b[k], list):
                    if len(a[k]) != len(b[k]):
                        pending.append(Difference(f"{sub} (count)", len(a[k]), len(b[k])))
                else:
                    pending.append((a[k], b[k], sub))
            pending += [Difference(f"{here}.{k}" if here else k, MISSING, b[k]) for k in b if k not in a]
            todo += reversed(pending)
        elif isinstance(a, list) and isinstance(b, list):
            if len(a) != len(b):
                out.append(Difference(f"{here} (length)", len(a), len(b)))
            else:
                todo += reversed([(x, y, f"{here}[{i}]") for i, (x, y) in enumerate(zip(a, b, strict=True))])
        elif not _same(a, b, rtol, atol):
            out.append(Difference(here, a, b))
    return out


def _same(a: Any, b: Any, rtol: float, atol: float) -> bool:
    """Whether two values that are not both lists or both objects agree."""
    if _is_number(a) and _is_number(b):
        if isinstance(a, int) and isinstance(b, int):
            return a == b
        try:
            x, y = float(a), float(b)
        except OverflowError:  # an integer beyond the range of a float, against a float
            return False
        return math.isclose(x, y, rel_tol=rtol, abs_tol=atol)
    return type(a) is type(b) and a == b


def is_result(data: Any) -> bool:
    """Whether ``data`` looks like a stored result of this tool (a dict with our format tag)."""
    fmt = data.get("format") if isinstance(data, dict) else None
    return isinstance(fmt, str) and fmt.startswith(FAMILY + "/")


@dataclass(frozen=True)
class Check:
    """The outcome of :func:`check`: the re-run result's file and every difference found."""

    file: str
    golden: str
    differences: list[Difference]


# --- reading a stored result ------------------------------------------------------------------


class _Bad:
    """What the JSON decoder returns for a token a stored result cannot hold (NaN, a huge
    integer, ...): the problem is reported at its key path once the whole file is read."""

    __slots__ = ("message",)

    def __init__(self, message: str):
        self.message = message


class _Decoder:
    """The hooks of ``json.loads`` for a stored result, and what they saw."""

    def __init__(self) -> None:
        self.bad = False  # a _Bad value somewhere
        self.duplicates = False  # an object with a key given twice
        self.constants: dict[str, _Bad] = {}  # one for each of NaN, Infinity, -Infinity

    def parse_constant(self, name: str) -> _Bad:
        self.bad = True
        if name not in self.constants:
            message = f"{name} is not JSON (a stored result has null where a number is not finite)"
            self.constants[name] = _Bad(message)
        return self.constants[name]

    def parse_int(self, text: str) -> int | _Bad:
        digits = len(text.lstrip("-"))
        if digits <= MAX_INT_DIGITS:
            try:
                return int(text)
            except ValueError:  # an int_max_str_digits lower than MAX_INT_DIGITS
                pass
        self.bad = True
        return _Bad(f"an integer of {digits} digits, over the limit of {MAX_INT_DIGITS} digits")

    def parse_float(self, text: str) -> float | _Bad:
        value = float(text)
        if math.isfinite(value):
            return value
        self.bad = True
        return _Bad(f"the number {clip(text)} is out of the range of a double-precision float")

    def object_pairs_hook(self, pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        out = dict(pairs)
        if len(out) != len(pairs):
            self.duplicates = True
        return out

    def loads(self, text: str) -> Any:
        return json.loads(
            text,
            parse_constant=self.parse_constant,
            parse_int=self.parse_int,
            parse_float=self.parse_float,
            object_pairs_hook=self.object_pairs_hook,
        )


def read_stored(path: str | os.PathLike[str]) -> dict[str, Any]:
    """A stored result of ``manip analyze``, read from a JSON file and validated.

    Raises :class:`~manipcli.errors.FileError` when the file cannot be read, is empty or is over
    :data:`MAX_BYTES`, and :class:`~manipcli.errors.InputError` with the position of every
    problem (the first :data:`MAX_PROBLEMS`, in file order) when its text is not strict JSON or
    is not a stored result (see the module).
    """
    shown = os.fspath(path)
    text = decode(_read_bytes(shown), shown)
    if not text.strip(" \t\n\r"):
        raise FileError(shown, "the file is empty: expected the JSON written by manip analyze --format json")
    decoder = _Decoder()
    try:
        data = decoder.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError([Problem((), f"not a JSON file: {exc.msg}", shown, exc.lineno, exc.colno)]) from None
    except RecursionError:
        line, col = _line_col(text, _too_deep(text))
        raise InputError([Problem((), _DEEP, shown, line, col)]) from None
    # Each kind of problem is found in file order, so that the first of each are the first.
    values, structure = _Found(), _Found()
    if decoder.bad or _deeper_than(data, MAX_DEPTH):
        _bad_values(data, values)
    _structure(data, structure)
    if values.count or structure.count or decoder.duplicates:
        # Positions are looked for only now: indexing a text costs more than decoding it.
        found = values.kept + structure.kept
        index = _Index(text, shown, {p for p, _ in found}, full=decoder.duplicates)
        problems = index.duplicates + [index.problem(p, message) for p, message in found]
        problems.sort(key=lambda p: (p.line, p.col))
        total = values.count + structure.count + index.duplicate_count
        if total <= MAX_PROBLEMS:
            raise InputError(tidy(problems))
        rest = problems[MAX_PROBLEMS]
        more = f"{total - MAX_PROBLEMS} more problems not shown (the first {MAX_PROBLEMS} are listed above)"
        raise InputError([*tidy(problems[:MAX_PROBLEMS]), Problem((), more, shown, rest.line, rest.col)])
    return data


class _Found:
    """Problems (key path, message) found in file order: all counted, the first
    ``MAX_PROBLEMS + 1`` kept."""

    def __init__(self) -> None:
        self.kept: list[tuple[KeyPath, str]] = []
        self.count = 0

    def add(self, path: KeyPath, message: str) -> None:
        self.count += 1
        if len(self.kept) <= MAX_PROBLEMS:
            self.kept.append((path, message))


def _read_bytes(shown: str) -> bytes:
    def too_big(size: str) -> FileError:
        return FileError(shown, f"the file is {size}, over the limit of {MAX_BYTES} bytes of a stored result")

    try:
        with open(shown, "rb") as fh:
            size = os.fstat(fh.fileno()).st_size
            if size > MAX_BYTES:
                raise too_big(f"{size} bytes")
            raw = fh.read(MAX_BYTES + 1)
    except OSError as exc:
        raise FileError(shown, f"cannot read the stored result: {exc.strerror or exc}") from None
    except ValueError as exc:  # a path with a NUL character
        raise FileError(shown, f"cannot read the stored result: {exc}") from None
    if len(raw) > MAX_BYTES:  # a file whose size the system does not tell (a pipe, /dev/zero)
        raise too_big("longer")
    return raw


_DEEP = f"not a stored result: the JSON is nested more than {MAX_DEPTH} levels deep"
_BRACKET = re.compile(r'"[^"\\]*(?:\\.[^"\\]*)*"|[\[\]{}]', re.S)


def _too_deep(text: str) -> int:
    """The offset of the first array or object nested more than :data:`MAX_DEPTH` deep."""
    depth = 0
    for m in _BRACKET.finditer(text):
        c = m.group()
        if c in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                return m.start()
        elif c in "]}":
            depth -= 1
    return 0


def _deeper_than(data: Any, limit: int) -> bool:
    """Whether arrays and objects are nested more than ``limit`` deep in ``data``."""
    level = [data] if isinstance(data, (dict, list)) else []
    for _ in range(limit):
        level = [
            child
            for node in level
            for child in (node.values() if isinstance(node, dict) else node)
            if isinstance(child, (dict, list))
        ]
        if not level:
            return False
    return True


def _line_col(text: str, offset: int) -> tuple[int, int]:
    """1-based line and column of a character, counted as the JSON decoder counts them."""
    return text.count("\n", 0, offset) + 1, offset - text.rfind("\n", 0, offset)


def _items(node: dict[str, Any] | list[Any]) -> Iterator[tuple[str | int, Any]]:
    return iter(node.items()) if isinstance(node, dict) else enumerate(node)


def _bad_values(data: Any, found: _Found) -> None:
    """The tokens the decoder refused, and the arrays and objects nested too deeply, in file
    order (a walk with its own stack of iterators: no recursion, no copy of a long list)."""
    if isinstance(data, _Bad):
        found.add((), data.message)
    if not isinstance(data, (dict, list)):
        return
    stack: list[tuple[KeyPath, Iterator[tuple[str | int, Any]]]] = [((), _items(data))]
    while stack:
        path, items = stack[-1]
        for k, v in items:
            if isinstance(v, _Bad):
                found.add((*path, k), v.message)
            elif isinstance(v, (dict, list)):
                if len(path) + 1 >= MAX_DEPTH:
                    found.add((*path, k), _DEEP)
                else:
                    stack.append(((*path, k), _items(v)))
                    break
        else:
            stack.pop()


# Tokens of a JSON text, blanks left out: strings, punctuation, and the rest (numbers, literals).
_TOKEN = re.compile(r'"[^"\\]*(?:\\.[^"\\]*)*"|[{}\[\],:]|[^ \t\n\r{}\[\],:"]+', re.S)


class _Frame:
    __slots__ = ("path", "is_object", "index", "key")

    def __init__(self, path: KeyPath, is_object: bool):
        self.path = path
        self.is_object = is_object
        self.index = 0
        self.key = ""


class _Index:
    """Where the values at the paths ``wanted`` are in a JSON text that ``json.loads`` accepted:
    one pass over its tokens, without recursion, that stops once they have all been seen, unless
    ``full``, which goes to the end to collect the duplicate keys in :attr:`duplicates`."""

    def __init__(self, text: str, file: str, wanted: set[KeyPath], *, full: bool = False):
        self.file = file
        self.values: dict[KeyPath, int] = {}  # path -> offset of its value, for the wanted paths
        self.duplicates: list[Problem] = []  # the first MAX_PROBLEMS + 1 (when full)
        self.duplicate_count = 0
        keep = {path[:n] for path in wanted for n in range(len(path) + 1)}
        missing = set(wanted)
        keys: dict[KeyPath, int] = {}  # every key path (when full) -> offset of its first key
        dups: list[tuple[KeyPath, int, int]] = []  # (path, offset, offset of the first)
        stack: list[_Frame] = []
        want_key = False
        for m in _TOKEN.finditer(text):
            tok = m.group()
            c = tok[0]
            if c == ",":
                want_key = stack[-1].is_object
            elif c in "]}":
                stack.pop()
                want_key = False
            elif c == ":":
                pass
            elif want_key:
                top = stack[-1]
                top.key = json.loads(tok) if "\\" in tok else tok[1:-1]
                want_key = False
                if full:
                    kpath = (*top.path, top.key)
                    first = keys.setdefault(kpath, m.start())
                    if first != m.start():
                        self.duplicate_count += 1
                        if len(dups) <= MAX_PROBLEMS:
                            dups.append((kpath, m.start(), first))
            else:
                if not stack:
                    path: KeyPath = ()
                elif stack[-1].is_object:
                    path = (*stack[-1].path, stack[-1].key)
                else:
                    path = (*stack[-1].path, stack[-1].index)
                    stack[-1].index += 1
                if path in keep:
                    self.values[path] = m.start()
                    missing.discard(path)
                if c in "[{":
                    stack.append(_Frame(path, c == "{"))
                    want_key = c == "{"
                if not missing and not full:
                    break
        self._where = _positions(text, [*self.values.values(), *(o for d in dups for o in d[1:])])
        for kpath, offset, first in dups:
            line, col = self._where[first]
            first_at = f"first given at line {line}, column {col}"
            message = f"duplicate key {kpath[-1]!r} ({first_at}); give each key once"
            self.duplicates.append(Problem(kpath, message, file, *self._where[offset]))

    def problem(self, path: KeyPath, message: str) -> Problem:
        """A problem at the value at ``path``, or at the deepest enclosing value the text has."""
        parts = list(path)
        while parts and tuple(parts) not in self.values:
            parts.pop()
        offset = self.values.get(tuple(parts))
        line, col = self._where[offset] if offset is not None else (0, 0)
        return Problem(path, message, self.file, line, col)


def _positions(text: str, offsets: list[int]) -> dict[int, tuple[int, int]]:
    """The 1-based line and column of each offset, in one pass over the text."""
    out: dict[int, tuple[int, int]] = {}
    line, start, last = 1, 0, 0
    for offset in sorted(set(offsets)):
        breaks = text.count("\n", last, offset)
        if breaks:
            line += breaks
            start = text.rfind("\n", last, offset) + 1
        out[offset] = (line, offset - start + 1)
        last = offset
    return out


# --- the structure the comparison relies on ---------------------------------------------------

Rule = Callable[[Any], str | None]
"""A check of one value: ``None`` when it is right, else what is wrong with it."""


def _describe(value: Any) -> str:
    """A JSON value as the file writes it."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return clip(repr(value))
    if isinstance(value, str):
        return f"the text {clip(repr(value))}"
    return "a list" if isinstance(value, list) else "an object"


def _kind(test: Callable[[Any], bool], what: str) -> Rule:
    return lambda v: None if test(v) else f"must be {what}, got {_describe(v)}"


INTEGER = _kind(lambda v: isinstance(v, int) and not isinstance(v, bool), "a whole number")
NUMBER = _kind(_is_number, "a number")
# The tool writes null for a number that is not finite.
NUMBER_OR_NULL = _kind(lambda v: v is None or _is_number(v), "a number or null")
TEXT = _kind(lambda v: isinstance(v, str), "text")
BOOLEAN = _kind(lambda v: isinstance(v, bool), "true or false")
TOL = _kind(lambda v: _is_number(v) and MIN_TOL <= v < 1, f"a number from {MIN_TOL:.3g} (the machine precision) to below 1")

# What the comparison relies on, shaped as the data: {key: rule or shape} checks the keys that are
# present (others are left alone); [shape] checks every item; ("each", shape) every value.
_DECISION = {
    "matrix": TEXT,
    "rank": INTEGER,
    "smallest_kept": NUMBER_OR_NULL,
    "largest_dropped": NUMBER_OR_NULL,
    "margin": NUMBER_OR_NULL,
}
_INDEX = {
    "eigenvalues": [NUMBER_OR_NULL],
    "zero": INTEGER,
    "infinite": INTEGER,
    "semi_axes": [NUMBER_OR_NULL],
    "task_labels": [TEXT],
    "joint_labels": [TEXT],
    "directions": [{"eigenvalue": NUMBER_OR_NULL, "task": [NUMBER_OR_NULL], "joint": [NUMBER_OR_NULL]}],
    "infinite_directions": [{"task": [NUMBER_OR_NULL]}],
}
SHAPE: dict[str, Any] = {
    "name": TEXT,
    "file": TEXT,
    "planar": BOOLEAN,
    "sizes": ("each", INTEGER),
    "mobility": ("each", INTEGER),
    "statics": ("each", INTEGER),
    **dict.fromkeys(INDEX_NAMES, _INDEX),
    "rank": {
        "tol": TOL,
        "length_scale": NUMBER_OR_NULL,
        "scale": NUMBER_OR_NULL,
        "threshold": NUMBER_OR_NULL,
        "margin": NUMBER_OR_NULL,
        "decisions": [_DECISION],
    },
    "warnings": [TEXT],
}
"""The types of the keys of a stored result that :func:`read_stored` checks."""


_Children = Iterator[tuple[KeyPath, Any, Any]]


def _structure(data: Any, found: _Found) -> None:
    """Problems of the top level, the ``format`` tag and the keys in :data:`SHAPE`, in file order."""
    if isinstance(data, _Bad):  # reported already
        return
    if not isinstance(data, dict):
        found.add((), f"not a stored result of manip analyze: it holds {_describe(data)}, not an object")
        return
    fmt = data.get("format", MISSING)
    if fmt is MISSING:
        found.add((), "not a stored result of manip analyze (no 'format' tag)")
        return
    if isinstance(fmt, _Bad):
        return
    if not isinstance(fmt, str) or not fmt.startswith(FAMILY + "/"):
        got = _describe(fmt)
        found.add(("format",), f"not a stored result of manip analyze: must be {FAMILY}/<version>, got {got}")
        return
    stack: list[_Children] = []
    top = _inside((), data, SHAPE, found)
    if top is not None:
        stack.append(top)
    while stack:
        for path, value, shape in stack[-1]:
            inner = _inside(path, value, shape, found)
            if inner is not None:
                stack.append(inner)
                break
        else:
            stack.pop()


def _inside(path: KeyPath, value: Any, shape: Any, found: _Found) -> _Children | None:
    """Check ``value`` against ``shape``: ``None`` when done, else what to check inside it."""
    if isinstance(value, _Bad):  # reported already
        return None
    if callable(shape):
        message = shape(value)
        if message is not None:
            found.add(path, message)
        return None
    if isinstance(shape, list):
        if not isinstance(value, list):
            found.add(path, f"must be a list, got {_describe(value)}")
            return None
        return (((*path, i), v, shape[0]) for i, v in enumerate(value))
    if not isinstance(value, dict):
        found.add(path, f"must be an object, got {_describe(value)}")
        return None
    if isinstance(shape, dict):
        return (((*path, k), v, shape[k]) for k, v in value.items() if k in shape)
    return (((*path, k), v, shape[1]) for k, v in value.items())  # ("each", rule)


# --- checking and regenerating -----------------------------------------------------------------


def check(
    file: str,
    golden: str | os.PathLike[str],
    *,
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
    tol: float | None = None,
) -> Check:
    """Re-run the analysis of ``file`` and compare it with the stored result in ``golden``.

    ``tol`` is the rank tolerance of the re-run; by default the one stored in the result (which
    :func:`read_stored` has checked is a number from the machine precision to below 1), else the default tolerance.
    A ``tol`` chosen for the re-run is not a difference of the result: the keys of
    :data:`RUN_TOLERANCE` are then compared by presence only (the ranks, eigenvalues and scale
    it decides are compared as ever).
    Principal directions are compared when the stored result has them, and the capacity
    polytopes are computed when it has one of their keys (:data:`~manipcli.result.POLYTOPES`),
    and the poses (``poses``, of ``manip analyze --poses``) are compared when it has them.
    """
    from .analysis import DEFAULT_TOL
    from .api import analyze
    from .result import POLYTOPES

    stored = read_stored(golden)
    stored_tol = stored.get("rank", {}).get("tol")
    use_tol = tol if tol is not None else float(stored_tol) if stored_tol is not None else DEFAULT_TOL
    result = analyze(file, tol=use_tol, polytopes=any(name in stored for name in POLYTOPES), poses="poses" in stored)
    with_directions = any(isinstance(v, dict) and "directions" in v for v in stored.values())
    ignore = RUN_TOLERANCE if tol is not None else ()
    diffs = compare(stored, result.to_dict(with_directions), rtol=rtol, atol=atol, ignore=ignore)
    return Check(result.file, os.fspath(golden), diffs)


def example_files(specs: Path) -> list[Path]:
    """The example mechanism files of ``specs``: ``specs/*.yaml``, then those of its folders
    (``specs/urdf/*.yaml``, which need the extra ``urdf``), each name once."""
    files = sorted(specs.glob("*.yaml")) + sorted(specs.glob("*/*.yaml"))
    stems = [f.stem for f in files]
    twice = sorted({s for s in stems if stems.count(s) > 1})
    if twice:
        raise ValueError(f"example names must be unique (their stored results are named by them): {', '.join(twice)}")
    return files


def regenerate(specs: Path, golden: Path) -> list[Path]:
    """Analyse every example of ``specs`` (:func:`example_files`) and write
    ``golden/<stem>.json``; returns the files written. The capacity polytopes are part of the
    result of a file that gives an actuator limit (``velocity_limit`` or ``torque_limit``, its
    own or its URDF's), as ``--polytopes`` would give them, and not of the others."""
    from .api import analyze, load
    from .output import write_output
    from .result import dumps, has_limits

    golden.mkdir(parents=True, exist_ok=True)
    written = []
    for spec in example_files(specs):
        loaded = load(spec)
        result = analyze(loaded, polytopes=has_limits(loaded.mechanism))
        target = golden / f"{spec.stem}.json"
        write_output(dumps(result.to_dict()) + "\n", target)
        written.append(target)
    return written


DESIGNS = "designs"
"""The folder of ``GOLDEN_DIR`` that holds the stored design sweeps: ``<name>.args``, the
arguments of a ``manip design`` run (one line, as a shell splits it, file paths relative to the
folder above ``GOLDEN_DIR``), and ``<name>.json``, its output (``--format json``)."""
DESIGN_TIMEOUT = 600.0
"""Longest a stored design sweep may run when it is regenerated or checked, in seconds."""


def design_goldens(golden: Path) -> list[tuple[Path, Path]]:
    """The stored design sweeps of ``golden`` (:data:`DESIGNS`): pairs of their arguments and
    their output, by name."""
    return [(a, a.with_suffix(".json")) for a in sorted((golden / DESIGNS).glob("*.args"))]


def design_output(args: Path, root: Path) -> dict[str, Any]:
    """The JSON output of the ``manip design`` run that ``args`` holds, run from ``root`` (in a
    process of its own, bounded by :data:`DESIGN_TIMEOUT`); a :class:`ValueError` saying why
    when it fails."""
    import shlex
    import subprocess

    argv = shlex.split(args.read_text(encoding="utf-8"), comments=True)
    done = subprocess.run(
        [sys.executable, "-m", "manipcli", "design", *argv, "--format", "json"],
        cwd=root, capture_output=True, text=True, timeout=DESIGN_TIMEOUT, check=False,
    )
    if done.returncode != 0:
        raise ValueError(f"{args}: manip design failed (exit {done.returncode}): {done.stderr.strip()}")
    data: dict[str, Any] = json.loads(done.stdout)
    return data


def regenerate_designs(golden: Path, root: Path) -> list[Path]:
    """Run every stored design sweep of ``golden`` again and write its output; returns the
    files written."""
    from .output import write_output

    written = []
    for args, target in design_goldens(golden):
        write_output(json.dumps(design_output(args, root), indent=2) + "\n", target)
        written.append(target)
    return written


def check_designs(
    golden: Path, root: Path, *, rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL
) -> dict[str, list[Difference]]:
    """Each stored design sweep of ``golden`` against a new run of its arguments, numerically
    (:func:`compare`, the key ``file`` by presence): its name -> its differences."""
    return {
        args.stem: compare(read_stored_design(target), design_output(args, root), rtol=rtol, atol=atol)
        for args, target in design_goldens(golden)
    }


def read_stored_design(path: Path) -> Any:
    """A stored design sweep's JSON (a file this project writes; a missing or bad one is a
    :class:`ValueError` that names it)."""
    try:
        return json.loads(_read_bytes(str(path)).decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: not a stored design sweep: {exc}") from None


def _main(argv: list[str]) -> int:
    if len(argv) != 3 or argv[0] != "regenerate":
        print("usage: python -m manipcli.golden regenerate SPECS_DIR GOLDEN_DIR", file=sys.stderr)
        return 2
    golden = Path(argv[2])
    for path in regenerate(Path(argv[1]), golden) + regenerate_designs(golden, golden.resolve().parent):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(_main(sys.argv[1:]))
