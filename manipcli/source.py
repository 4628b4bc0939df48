"""Reading a mechanism file: bytes to YAML data, with the line and column of every key and value.

Refuses quickly, with a position where there is one: unreadable paths, directories, empty files,
files over :data:`MAX_BYTES`, text that is not UTF-8, YAML syntax errors, several documents,
duplicate keys, and aliases that expand beyond :data:`MAX_NODES` nodes ("billion laughs").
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
MAX_NODES = 200_000

_Base = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Loader(_Base):  # type: ignore[misc, valid-type]
    """Safe YAML with ``1e-3`` read as a number (YAML 1.1 wants a dot)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)
_SCALARS = yaml.constructor.SafeConstructor()


@dataclass
class Source:
    """A parsed file: its display name, its data, and the 1-based position of each key path."""

    file: str
    data: Any
    values: dict[Path, tuple[int, int]] = field(default_factory=dict)
    keys: dict[Path, tuple[int, int]] = field(default_factory=dict)

    def position(self, path: Path, *, key: bool = False) -> tuple[int, int]:
        """Position of the value at ``path`` (``key=True``: of its key), or of the deepest
        enclosing node that the file has; the whole file is at 1:1."""
        if key and tuple(path) in self.keys:
            return self.keys[tuple(path)]
        parts = list(path)
        while parts:
            if tuple(parts) in self.values:
                return self.values[tuple(parts)]
            parts.pop()
        return self.values.get((), (1, 1))

    def problem(self, path: Path, message: str, *, key: bool = False) -> Problem:
        line, col = self.position(path, key=key)
        return Problem(path, message, self.file, line, col)


def read_text(path: str, *, max_bytes: int = MAX_BYTES) -> tuple[str, str]:
    """The text of ``path`` (``-``: standard input) and the name to show for it in messages."""
    shown = "<stdin>" if path == "-" else path
    try:
        if path == "-":
            raw = sys.stdin.buffer.read(max_bytes + 1)
        else:
            if os.path.isdir(path):
                raise InputError([Problem((), "is a directory, not a mechanism file", shown, 0, 0)])
            size = os.path.getsize(path)
            if size > max_bytes:
                raise InputError(
                    [Problem((), f"the file is {size} bytes, over the limit of {max_bytes}", shown, 0, 0)]
                )
            with open(path, "rb") as fh:
                raw = fh.read(max_bytes + 1)
    except InputError:
        raise
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise InputError([Problem((), f"cannot read the file: {reason}", shown, 0, 0)]) from None
    if len(raw) > max_bytes:
        raise InputError([Problem((), f"the input is over the limit of {max_bytes} bytes", shown, 0, 0)])
    return decode(raw, shown), shown


def decode(raw: bytes, shown: str) -> str:
    """UTF-8 text (a byte-order mark is dropped), or an error at the first undecodable byte."""
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        before = raw[: exc.start]
        line = before.count(b"\n") + 1
        col = exc.start - (before.rfind(b"\n") + 1) + 1
        raise InputError(
            [Problem((), f"the file is not UTF-8 text (byte 0x{raw[exc.start]:02x})", shown, line, col)]
        ) from None


def parse(text: str, file: str, *, max_nodes: int = MAX_NODES) -> Source:
    """YAML text to plain data with positions; every failure is an :class:`InputError`."""
    if not text.strip() or all(
        not ln.strip() or ln.lstrip().startswith("#") for ln in text.splitlines()
    ):
        raise InputError([Problem((), "the file is empty", file, 1, 1)])
    try:
        node = yaml.compose(text, Loader=_Loader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark else (0, 0)
        what = " ".join(s for s in (exc.context, exc.problem) if s) or "invalid YAML"
        raise InputError([Problem((), f"YAML syntax error: {what}", file, line, col)]) from None
    except yaml.YAMLError as exc:
        raise InputError([Problem((), f"YAML error: {_reader_message(exc, text)}", file, *_reader_pos(exc, text))]) from None
    if node is None:
        raise InputError([Problem((), "the file is empty", file, 1, 1)])
    src = Source(file, None)
    builder = _Builder(src, max_nodes)
    src.data = builder.build(node, ())
    if builder.problems:
        raise InputError(builder.problems)
    return src


def _reader_pos(exc: yaml.YAMLError, text: str) -> tuple[int, int]:
    pos = getattr(exc, "position", None)
    if not isinstance(pos, int):
        return (0, 0)
    before = text[:pos]
    return before.count("\n") + 1, pos - (before.rfind("\n") + 1) + 1


def _reader_message(exc: yaml.YAMLError, text: str) -> str:
    char = getattr(exc, "character", None)
    if char is not None:
        code = ord(char) if isinstance(char, str) else int(char)
        return f"the character U+{code:04X} is not allowed in YAML"
    return str(exc).splitlines()[0] if str(exc) else "invalid YAML"


class _Builder:
    """Walks composed YAML nodes into dicts, lists and scalars, recording positions."""

    def __init__(self, src: Source, max_nodes: int):
        self.src = src
        self.max_nodes = max_nodes
        self.count = 0
        self.active: set[int] = set()
        self.problems: list[Problem] = []

    def _stop(self, node: yaml.Node, path: Path, message: str) -> None:
        line, col = node.start_mark.line + 1, node.start_mark.column + 1
        raise InputError([Problem(path, message, self.src.file, line, col)])

    def build(self, node: yaml.Node, path: Path) -> Any:
        self.count += 1
        if self.count > self.max_nodes:
            self._stop(node, path, f"the document expands to more than {self.max_nodes} nodes (aliases?)")
        self.src.values.setdefault(path, (node.start_mark.line + 1, node.start_mark.column + 1))
        if id(node) in self.active:
            self._stop(node, path, "a recursive alias (an anchor that contains itself)")
        if isinstance(node, yaml.ScalarNode):
            try:
                return _SCALARS.construct_object(node, deep=True)
            except (yaml.YAMLError, ValueError, OverflowError) as exc:
                self._stop(node, path, f"cannot read the value {node.value!r}: {exc}")
        self.active.add(id(node))
        try:
            if isinstance(node, yaml.SequenceNode):
                return [self.build(item, (*path, i)) for i, item in enumerate(node.value)]
            if isinstance(node, yaml.MappingNode):
                out: dict[str, Any] = {}
                for key_node, value_node in node.value:
                    if key_node.tag == "tag:yaml.org,2002:merge":
                        self._stop(key_node, path, "merge keys (<<) are not supported")
                    if not isinstance(key_node, yaml.ScalarNode):
                        self._stop(key_node, path, "a key must be a plain name, not a list or mapping")
                    key = str(key_node.value)
                    kpath = (*path, key)
                    if key in out:
                        first = self.src.keys.get(kpath, (0, 0))
                        self.problems.append(
                            Problem(
                                kpath,
                                f"duplicate key (first given at line {first[0]})",
                                self.src.file,
                                key_node.start_mark.line + 1,
                                key_node.start_mark.column + 1,
                            )
                        )
                        continue
                    self.src.keys[kpath] = (key_node.start_mark.line + 1, key_node.start_mark.column + 1)
                    out[key] = self.build(value_node, kpath)
                return out
            self._stop(node, path, "unsupported YAML node")  # pragma: no cover
        finally:
            self.active.discard(id(node))
        return None  # pragma: no cover
