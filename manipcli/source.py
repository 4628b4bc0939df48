"""Reading a mechanism file: bytes to YAML data, with the line and column of every key and value.

Refuses quickly, with a position where there is one: unreadable paths, directories, empty files,
files over :data:`MAX_BYTES`, text that is not UTF-8, YAML syntax errors (tabs used as indentation
are named as such), several documents, merge keys, tags, keys that are not plain names, nesting
deeper than :data:`MAX_DEPTH`, and aliases that expand beyond :data:`MAX_NODES` nodes ("billion
laughs") or contain themselves. Duplicate keys do not stop the reading: they are collected in
:attr:`ParsedFile.problems` so that they are reported with the problems found later.

Numbers follow YAML 1.2 rather than PyYAML's YAML 1.1: ``1e-3`` is a float, ``010`` and ``1:30``
are not numbers (YAML 1.1 reads them as 8 and 90), and ``=`` is plain text.

Messages stay short whatever the file holds: :func:`tidy` cuts keys and quoted values longer than
:data:`MAX_QUOTE` characters, and messages longer than :data:`MAX_MESSAGE`.
"""

from __future__ import annotations

import os
import re
import sys
from dataclasses import dataclass, field
from typing import Any

import yaml

from .errors import InputError, Path, Problem

MAX_BYTES = 10 * 1024 * 1024
"""Largest file read, in bytes."""
MAX_NODES = 200_000
"""Largest number of YAML nodes a document may expand to (after following aliases)."""
MAX_DEPTH = 64
"""Deepest nesting of lists and mappings accepted (a mechanism file needs about 6)."""

MAX_QUOTE = 40
"""Longest key or value of the file quoted in a message, in characters (longer ones are cut)."""
MAX_MESSAGE = 400
"""Longest message, in characters."""
MAX_PROBLEMS = 100
"""Most problems reported for one file; the rest are counted in a last line."""

_Base = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

_INT = "tag:yaml.org,2002:int"
_FLOAT = "tag:yaml.org,2002:float"
_VALUE = "tag:yaml.org,2002:value"
_MERGE = "tag:yaml.org,2002:merge"
_STANDARD_TAGS = {"tag:yaml.org,2002:seq", "tag:yaml.org,2002:map"}
_LINE_BREAK = re.compile("\r\n|[\n\r\x85\u2028\u2029]")  # what YAML counts as a new line


class _Loader(_Base):  # type: ignore[misc, valid-type]
    """Safe YAML with YAML 1.2 numbers (``1e-3`` is a float; no octal ``010``, no ``1:30``)."""


# The first call copies the inherited resolvers into _Loader; then drop YAML 1.1's numbers and `=`.
_Loader.add_implicit_resolver(_FLOAT, re.compile(r"^[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+$"), list("-+0123456789"))
_Loader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers if tag not in (_INT, _FLOAT, _VALUE)]
    for first, resolvers in _Loader.yaml_implicit_resolvers.items()
}
_Loader.add_implicit_resolver(
    _INT,
    re.compile(r"^(?:[-+]?(?:0|[1-9][0-9_]*)|0x[0-9a-fA-F_]+|0o[0-7_]+)$"),
    list("-+0123456789"),
)
_Loader.add_implicit_resolver(
    _FLOAT,
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*\.[0-9_]*|\.[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)?
            |[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+
            |[-+]?\.(?:inf|Inf|INF)
            |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


@dataclass
class ParsedFile:
    """A parsed file: its display name, its data, and the 1-based position of each key path.

    ``problems`` holds what was wrong but did not stop the reading (duplicate keys).
    """

    file: str
    data: Any
    values: dict[Path, tuple[int, int]] = field(default_factory=dict)
    keys: dict[Path, tuple[int, int]] = field(default_factory=dict)
    problems: list[Problem] = field(default_factory=list)

    def position(self, path: Path, *, key: bool = False) -> tuple[int, int]:
        """Position of the value at ``path`` (``key=True``: of its key), or of the deepest
        enclosing node that the file has; the whole file is at 1:1, and data that did not come
        from a file has no positions (0:0)."""
        if key and tuple(path) in self.keys:
            return self.keys[tuple(path)]
        parts = list(path)
        while parts:
            if tuple(parts) in self.values:
                return self.values[tuple(parts)]
            parts.pop()
        return self.values.get((), (0, 0))

    def problem(self, path: Path, message: str, *, key: bool = False) -> Problem:
        line, col = self.position(path, key=key)
        return Problem(path, message, self.file, line, col)


def read_text(path: str, *, max_bytes: int | None = None) -> tuple[str, str]:
    """The text of ``path`` (``-``: standard input) and the name to show for it in messages.

    ``max_bytes`` defaults to :data:`MAX_BYTES` (read when called).
    """
    limit = MAX_BYTES if max_bytes is None else max_bytes
    shown = "<stdin>" if path == "-" else path

    def fail(message: str, where: tuple[int, int] = (0, 0)) -> InputError:
        return InputError([Problem((), message, shown, *where)])

    try:
        if path == "-":
            raw = sys.stdin.buffer.read(limit + 1)
        else:
            if os.path.isdir(path):
                raise fail("is a directory, not a mechanism file")
            size = os.path.getsize(path)
            if size > limit:
                raise fail(f"the file is {size} bytes, over the limit of {limit} bytes for a mechanism file", (1, 1))
            with open(path, "rb") as fh:
                raw = fh.read(limit + 1)
    except InputError:
        raise
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise fail(f"cannot read the file: {reason}") from None
    except ValueError as exc:  # a path with a NUL character
        raise fail(f"cannot read the file: {exc}") from None
    if len(raw) > limit:
        raise fail(f"the input is more than {limit} bytes, the limit for a mechanism file", (1, 1))
    return decode(raw, shown), shown


def decode(raw: bytes, shown: str) -> str:
    """UTF-8 text (a byte-order mark is dropped), or an error at the first undecodable byte."""
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        before = raw[: exc.start]
        line_start = before.rfind(b"\n") + 1
        line = before.count(b"\n") + 1
        # Columns count characters, as YAML's do; the line is valid UTF-8 up to the bad byte.
        col = len(before[line_start:].decode("utf-8-sig", errors="replace")) + 1
        raise InputError(
            [
                Problem(
                    (),
                    f"the file is not UTF-8 text (byte 0x{raw[exc.start]:02x}); save it as UTF-8",
                    shown,
                    line,
                    col,
                )
            ]
        ) from None


def clip(text: str, limit: int = MAX_QUOTE) -> str:
    """``text`` cut to ``limit`` characters, ending in ``...`` when it was longer."""
    return text if len(text) <= limit else text[: max(limit - 3, 1)] + "..."


_QUOTED = re.compile(r"'(?:[^'\\\n]|\\.)*'" + r'|"(?:[^"\\\n]|\\.)*"')  # Python's repr of a string


def printable(text: str) -> str:
    """``text`` with every character that is not printable (line breaks, tabs, controls, the
    bidirectional overrides) written as its Python escape, so that a message stays one line."""
    return text if text.isprintable() else "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def tidy(
    problems: list[Problem],
    *,
    max_quote: int = MAX_QUOTE,
    max_message: int = MAX_MESSAGE,
    max_problems: int = MAX_PROBLEMS,
) -> list[Problem]:
    """The problems with every key of their path, and every quoted value in a long message, cut
    to ``max_quote`` characters, each message to ``max_message``, and characters that are not
    printable escaped: a file may hold a key of a million characters or with a line break in
    it, and its message must still be one readable line. Beyond ``max_problems``, the rest are
    summarised in one last problem, placed at the first of them."""
    if len(problems) > max_problems:
        rest = problems[max_problems]
        summary = Problem(
            (),
            f"{len(problems) - max_problems} more problems not shown (the first {max_problems} are listed above)",
            rest.file,
            rest.line,
            rest.col,
        )
        problems = [*problems[:max_problems], summary]
    out = []
    for p in problems:
        path = tuple(clip(printable(part), max_quote) if isinstance(part, str) else part for part in p.path)
        message = printable(p.message)
        if len(message) > max_message // 2:
            message = _QUOTED.sub(lambda m: clip(m.group(0)[:-1], max_quote + 1) + m.group(0)[-1], message)
        message = clip(message, max_message)
        out.append(p if (path, message) == (p.path, p.message) else Problem(path, message, p.file, p.line, p.col))
    return out


def parse(text: str, file: str, *, max_nodes: int | None = None, max_depth: int | None = None) -> ParsedFile:
    """YAML text to plain data with positions; every failure is an :class:`InputError`.

    ``max_nodes`` and ``max_depth`` default to :data:`MAX_NODES` and :data:`MAX_DEPTH`.
    """
    try:
        return _parse(text, file, max_nodes=max_nodes, max_depth=max_depth)
    except InputError as exc:
        raise InputError(tidy(exc.problems)) from None


def _parse(text: str, file: str, *, max_nodes: int | None, max_depth: int | None) -> ParsedFile:
    if all(not ln.strip() or ln.lstrip().startswith("#") for ln in text.splitlines()):
        what = "has only comments" if text.strip() else "is empty"
        raise InputError([Problem((), f"the file {what}: expected a mapping with name, object, limbs, contacts", file, 1, 1)])
    try:
        node = yaml.compose(text, Loader=_Loader)
    except yaml.MarkedYAMLError as exc:
        raise InputError([_syntax_problem(exc, text, file)]) from None
    except yaml.YAMLError as exc:
        line, col = _reader_pos(exc, text)
        raise InputError([Problem((), f"YAML error: {_reader_message(exc)}", file, line, col)]) from None
    except RecursionError:  # the pure-Python parser on deeply nested input
        raise InputError([Problem((), "YAML error: the document is nested too deeply", file, 1, 1)]) from None
    if node is None:
        raise InputError([Problem((), "the file holds no YAML document", file, 1, 1)])
    src = ParsedFile(file, None)
    builder = _Builder(src)
    builder.check_size(node, MAX_NODES if max_nodes is None else max_nodes, MAX_DEPTH if max_depth is None else max_depth)
    src.data = builder.build(node, ())
    return src


def _syntax_problem(exc: yaml.MarkedYAMLError, text: str, file: str) -> Problem:
    mark = exc.problem_mark or exc.context_mark
    line, col = (mark.line + 1, mark.column + 1) if mark else (0, 0)
    problem = (exc.problem or "invalid YAML").strip()
    lines = _LINE_BREAK.split(text)
    if mark is not None and mark.line < len(lines):
        here = lines[mark.line]
        indent = here[: len(here) - len(here.lstrip(" \t"))]
        if here[mark.column : mark.column + 1] == "\t" or ("\t" in indent and mark.column <= len(indent)):
            return Problem((), "YAML syntax error: a tab character; YAML indentation must use spaces", file, line, col)
    here = lines[mark.line] if mark is not None and mark.line < len(lines) else ""
    at = here[mark.column :] if mark is not None else ""
    if "cannot start any token" in problem and at:
        return Problem(
            (), f"YAML syntax error: {at[0]!r} cannot start a value; put the value in quotes", file, line, col
        )
    if "mapping values are not allowed" in problem:
        return Problem(
            (), "YAML syntax error: a ': ' inside a value; put the value in quotes, or start a new line", file, line, col
        )
    if "undefined alias" in problem:
        name = re.match(r"\*[^\s,\[\]{}]*", at)
        shown = f" {name.group(0)}" if name else ""
        return Problem((), f"YAML error: the alias{shown} has no anchor (&name) before it", file, line, col)
    if exc.context and "duplicate anchor" in exc.context and exc.context_mark is not None:
        first = exc.context_mark
        return Problem(
            (),
            f"YAML error: the anchor is defined twice (first at line {first.line + 1}, column {first.column + 1}); "
            "give each anchor its own name",
            file,
            line,
            col,
        )
    if "expected a single document" in problem or "but found another document" in problem:
        return Problem(
            (),
            "the file holds more than one YAML document (a second starts here); a mechanism file holds one",
            file,
            line,
            col,
        )
    where = ""
    cm = exc.context_mark
    if exc.context and cm is not None and (cm.line, cm.column) != (getattr(mark, "line", -1), getattr(mark, "column", -1)):
        where = f" ({exc.context.strip()} that starts at line {cm.line + 1}, column {cm.column + 1})"
    elif exc.context:
        where = f" ({exc.context.strip()})"
    return Problem((), f"YAML syntax error: {problem}{where}", file, line, col)


def _reader_pos(exc: yaml.YAMLError, text: str) -> tuple[int, int]:
    """Where the reader stopped: at the first character YAML does not allow (libyaml reports a
    byte offset, the Python reader a character index, so the character is looked for instead)."""
    found = yaml.reader.Reader.NON_PRINTABLE.search(text)
    if found is not None:
        pos = found.start()
    else:
        pos = getattr(exc, "position", None)
        if not isinstance(pos, int):
            return (0, 0)
    before = text[:pos]
    line_start = max(before.rfind("\n"), before.rfind("\r")) + 1
    return len(_LINE_BREAK.findall(before)) + 1, pos - line_start + 1


def _reader_message(exc: yaml.YAMLError) -> str:
    char = getattr(exc, "character", None)
    if char is not None:
        code = ord(char) if isinstance(char, str) else int(char)
        return f"the control character U+{code:04X} is not allowed in YAML; remove it"
    text = str(exc)
    return text.splitlines()[0] if text else "invalid YAML"


def _tag(tag: str) -> str:
    """A tag as written in YAML (``!!set``, ``!custom``)."""
    return "!!" + tag[len("tag:yaml.org,2002:") :] if tag.startswith("tag:yaml.org,2002:") else tag


def _mark(node: yaml.Node) -> tuple[int, int]:
    return node.start_mark.line + 1, node.start_mark.column + 1


class _Builder:
    """Walks composed YAML nodes into dicts, lists and scalars, recording positions."""

    def __init__(self, src: ParsedFile):
        self.src = src
        self.constructor = yaml.constructor.SafeConstructor()

    def _stop(self, node: yaml.Node, path: Path, message: str) -> None:
        line, col = _mark(node)
        raise InputError([Problem(path, message, self.src.file, line, col)])

    def check_size(self, root: yaml.Node, max_nodes: int, max_depth: int) -> None:
        """Refuse recursive aliases, deep nesting and documents that expand beyond ``max_nodes``.

        Sizes are memoised per node, so an alias bomb is measured without being expanded; the
        message names the top-level key under which the expansion passes the limit.
        """
        sizes: dict[int, int] = {}
        active: set[int] = set()
        aliased = False  # a node met a second time is an alias of its anchor

        def children(node: yaml.Node) -> list[tuple[str | int, yaml.Node, yaml.Node]]:
            if isinstance(node, yaml.SequenceNode):
                return [(i, item, item) for i, item in enumerate(node.value)]
            if isinstance(node, yaml.MappingNode):
                return [(str(getattr(k, "value", "?")), v, k) for k, v in node.value]
            return []

        def size(node: yaml.Node, path: Path, depth: int) -> int:
            nonlocal aliased
            if id(node) in sizes:
                aliased = True
                return sizes[id(node)]
            if id(node) in active:
                self._stop(node, path, "a recursive alias: the anchored node contains an alias to itself")
            if depth > max_depth:
                self._stop(node, path[:1], f"the document is nested more than {max_depth} levels deep")
            total = 1
            active.add(id(node))
            for part, child, _ in children(node):
                total += size(child, (*path, part), depth + 1)
                if total > max_nodes:
                    return total
            active.discard(id(node))
            sizes[id(node)] = total
            return total

        total = 1
        for part, child, key_node in children(root):
            total += size(child, (part,), 1)
            if total > max_nodes:
                why = (
                    f"the document expands to more than {max_nodes} values: aliases (*name) repeat "
                    "anchored nodes too many times"
                    if aliased
                    else f"the document holds more than {max_nodes} values (keys, list items and "
                    f"numbers), the limit of a mechanism file; the values under {str(part)[:MAX_QUOTE]!r} "
                    "pass it"
                )
                self._stop(key_node, (part,), why)

    def build(self, node: yaml.Node, path: Path) -> Any:
        self.src.values.setdefault(path, _mark(node))
        if isinstance(node, yaml.ScalarNode):
            try:
                return self.constructor.construct_object(node, deep=True)
            except yaml.constructor.ConstructorError:
                self._stop(node, path, f"the tag {_tag(node.tag)} is not supported; remove it")
            except (yaml.YAMLError, ValueError, OverflowError) as exc:
                digits = sum(c.isdigit() for c in str(node.value))
                if isinstance(exc, ValueError) and digits > sys.get_int_max_str_digits() > 0:
                    # Python's limit of int(): its message would tell to call sys.set_int_max_str_digits()
                    self._stop(node, path, f"the number is too long: {digits:,} digits (at most {sys.get_int_max_str_digits():,})")
                reason = str(exc).split("\n")[0]
                self._stop(node, path, f"cannot read the value {node.value!r} as {_tag(node.tag)}: {reason}")
        if node.tag not in _STANDARD_TAGS:
            self._stop(node, path, f"the tag {_tag(node.tag)} is not supported; write a plain list or mapping")
        if isinstance(node, yaml.SequenceNode):
            return [self.build(item, (*path, i)) for i, item in enumerate(node.value)]
        if isinstance(node, yaml.MappingNode):
            out: dict[str, Any] = {}
            for key_node, value_node in node.value:
                if key_node.tag == _MERGE:
                    self._stop(key_node, path, "merge keys (<<) are not supported; write the keys out")
                if not isinstance(key_node, yaml.ScalarNode):
                    self._stop(key_node, path, "a key must be a plain name, not a list or mapping")
                key = str(key_node.value)
                kpath = (*path, key)
                if key in out:
                    first = self.src.keys.get(kpath, (0, 0))
                    self.src.problems.append(
                        Problem(
                            kpath,
                            f"duplicate key {key!r} (first given at line {first[0]}, column {first[1]}); "
                            "give each key once",
                            self.src.file,
                            *_mark(key_node),
                        )
                    )
                    continue
                self.src.keys[kpath] = _mark(key_node)
                out[key] = self.build(value_node, kpath)
            return out
        self._stop(node, path, "unsupported YAML node")  # pragma: no cover
        return None  # pragma: no cover
