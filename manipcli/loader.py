"""From a file, a string or a dict to a validated :class:`~manipcli.model.Mechanism`.

Every problem found is reported at once, in file order: the reader's (duplicate keys), Pydantic's
(types, unknown and missing keys), and the checks across keys of
:func:`~manipcli.checks.semantic_problems`. When Pydantic rejects a value that has a default, the
cross-key checks still run on the rest of the file, with that value left out.
"""

from __future__ import annotations

import copy
import datetime
import difflib
import math
import re
import types
import typing
from typing import TYPE_CHECKING, Any, NamedTuple

from pydantic_core import ValidationError

from .checks import semantic_problems
from .errors import InputError, Path, Problem
from .kinematics import Kinematics, forward_kinematics
from .model import Mechanism
from .source import Source, parse, read_text, tidy

if TYPE_CHECKING:  # pragma: no cover
    from pydantic import BaseModel
    from pydantic.fields import FieldInfo


class Loaded(NamedTuple):
    """A validated mechanism with the source it came from and its forward kinematics."""

    mechanism: Mechanism
    source: Source
    kinematics: Kinematics

    @property
    def file(self) -> str:
        return self.source.file


def load_file(path: str) -> Loaded:
    """Read, parse and validate a mechanism file (``-``: standard input)."""
    text, shown = read_text(path)
    return load_text(text, shown)


def load_text(text: str, file: str = "<string>") -> Loaded:
    """Parse and validate mechanism YAML text; ``file`` names it in error messages."""
    return load_source(parse(text, file))


def load_data(data: dict[str, Any], file: str = "<dict>") -> Loaded:
    """Validate a mechanism given as plain data (as ``yaml.safe_load`` would return it).

    Problems carry the key path but no position (line and column 0).
    """
    return load_source(Source(file, data))


def load_source(src: Source) -> Loaded:
    """Validate parsed data: Pydantic first, then the checks across keys, then planarity."""
    problems = list(src.problems)
    if not isinstance(src.data, dict):
        root = src.problem(
            (),
            f"the file must be a mapping of keys (name, object, limbs, contacts, ...), not {_describe(src.data)}",
        )
        raise InputError(tidy([*problems, root]))
    mech: Mechanism | None
    try:
        mech = Mechanism.model_validate(src.data)
        pruned: list[Path] = []
    except ValidationError as exc:
        errors = exc.errors()
        problems += [_pydantic_problem(src, err) for err in errors]
        mech, pruned = _without_bad_values(src.data, errors)
    if mech is not None:
        problems += [
            src.problem(p.path, p.message)
            for p in semantic_problems(mech)
            if not any(_related(p.path, q) for q in pruned)
        ]
    if mech is None or problems:
        raise InputError(_in_file_order(problems))
    kin, planar_problems = forward_kinematics(mech)
    if planar_problems:
        raise InputError(_in_file_order([src.problem(p.path, p.message) for p in planar_problems]))
    return Loaded(mech, src, kin)


def _in_file_order(problems: list[Problem]) -> list[Problem]:
    """The problems sorted by position, with over-long keys and values cut (:func:`tidy`)."""
    return tidy(sorted(problems, key=lambda p: (p.line, p.col)))


def _related(a: Path, b: Path) -> bool:
    """Whether one key path lies inside the other."""
    n = min(len(a), len(b))
    return tuple(a[:n]) == tuple(b[:n])


# --- Pydantic errors to problems -------------------------------------------------------------


def _file_path(data: Any, loc: tuple[Any, ...], *, keep_last: bool = False) -> Path:
    """The part of a Pydantic location that is a key path of the data (no union branch names).

    ``keep_last`` keeps a final key that the data lacks (the name of a missing key).
    """
    path: list[str | int] = []
    node = data
    for i, part in enumerate(loc):
        in_dict = isinstance(node, dict) and not isinstance(part, bool) and part in node
        in_list = isinstance(node, list) and type(part) is int and 0 <= part < len(node)
        if in_dict or in_list:
            path.append(part)
            node = node[part]
        elif keep_last and i == len(loc) - 1:
            path.append(part)
    return tuple(path)


def _pydantic_problem(src: Source, err: Any) -> Problem:
    loc = tuple(err["loc"])
    kind = err["type"]
    if kind in ("missing", "extra_forbidden", "invalid_key"):
        path = _file_path(src.data, loc, keep_last=True)
    else:
        path = _file_path(src.data, loc)
    info = _field_at(path)
    if kind == "missing":
        what = f": {info.description}" if info is not None and info.description else ""
        return src.problem(path, f"the required key {path[-1]!r} is missing{what}")
    if kind == "extra_forbidden":
        allowed = _allowed_keys(path[:-1])
        key = str(path[-1])
        close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
        guess = f"; did you mean {close[0]!r}?" if close else ""
        hint = f" (allowed here: {', '.join(allowed)})" if allowed else ""
        return src.problem(path, f"unknown key {key!r}{guess}{hint}", key=True)
    return src.problem(path, _message(err))


def _message(err: Any) -> str:
    """A Pydantic error as a sentence that says what is wrong and what would be right."""
    kind = err["type"]
    ctx = err.get("ctx") or {}
    value = err.get("input")
    got = _describe(value)
    if kind == "value_error":
        msg = str(err["msg"])
        return msg[len("Value error, ") :] if msg.startswith("Value error, ") else msg
    if kind in ("float_type", "float_parsing"):
        if isinstance(value, int) and not isinstance(value, bool):
            return f"must be a finite number, got an integer too large for a float ({_short(value)})"
        return f"must be a number, got {got}"
    if kind == "finite_number":
        return f"must be a finite number, got {got}"
    if kind in ("int_type", "int_parsing", "int_from_float"):
        return f"must be a whole number, got {got}"
    if kind in ("bool_type", "bool_parsing"):
        return f"must be true or false, got {got}"
    if kind == "string_type":
        quote = " (put it in quotes to use it as text)" if isinstance(value, (int, float, bool)) else ""
        return f"must be text, got {got}{quote}"
    if kind == "string_too_short":
        return "must not be empty"
    if kind == "literal_error":
        allowed = re.findall(r"'([^']*)'", str(ctx.get("expected", "")))
        close = difflib.get_close_matches(str(value), allowed, n=1, cutoff=0.6) if isinstance(value, str) else []
        guess = f"; did you mean {close[0]!r}?" if close else ""
        shown = _short(value) if isinstance(value, str) else got
        return f"must be one of {', '.join(allowed)}; got {shown}{guess}"
    if kind == "list_type":
        return f"must be a list, got {got}"
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        return f"must be a mapping of keys (key: value), got {got}"
    if kind in ("too_short", "too_long"):
        bound = ctx.get("min_length") if kind == "too_short" else ctx.get("max_length")
        n = ctx.get("actual_length")
        noun = "item" if bound == 1 else "items"
        return f"needs {'at least' if kind == 'too_short' else 'at most'} {bound} {noun}, got {n}"
    if kind == "invalid_key":
        return f"a key must be text, got {got}"
    return f"{err['msg']}, got {got}"  # pragma: no cover - every type the models produce is above


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _describe(value: Any) -> str:
    """A value as the user wrote it in YAML, with its kind where that helps."""
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
        return repr(value)
    if isinstance(value, int):
        return _short(value)
    if isinstance(value, str):
        return f"the text {_short(value)}"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, (datetime.date, datetime.datetime)):
        return f"the date {value.isoformat()}"
    if isinstance(value, bytes):
        return "binary data"
    return f"a {type(value).__name__}"


# --- the models, walked along a key path -----------------------------------------------------


def _model_of(annotation: Any) -> type[BaseModel] | None:
    """The model class inside ``Model``, ``Model | None`` or ``list[Model]``."""
    from pydantic import BaseModel

    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType, list, typing.Annotated):
        for arg in typing.get_args(annotation):
            found = _model_of(arg)
            if found is not None:
                return found
    return None


def _field_at(path: Path) -> FieldInfo | None:
    """The model field that the key path names (list indices skipped), if any."""
    model: type[BaseModel] | None = Mechanism
    info: FieldInfo | None = None
    for part in path:
        if isinstance(part, int):
            continue
        if model is None:
            return None
        info = model.model_fields.get(part)
        if info is None:
            return None
        model = _model_of(info.annotation)
    return info


def _allowed_keys(path: Path) -> list[str]:
    """The keys that the mapping at ``path`` may have."""
    if all(isinstance(p, int) for p in path):
        model: type[BaseModel] | None = Mechanism
    else:
        info = _field_at(path)
        model = _model_of(info.annotation) if info is not None else None
    return list(model.model_fields) if model is not None else []


# --- validation of what is left when bad values are dropped ----------------------------------

# Keys whose removal would change what the remaining checks see (or shift list indices).
_KEEP = {"planar", "limbs", "joints", "contacts", "object"}


def _without_bad_values(data: dict[str, Any], errors: list[Any]) -> tuple[Mechanism | None, list[Path]]:
    """The mechanism without the keys Pydantic rejected, when each has a default; else ``None``.

    Returns the model and the removed key paths (the cross-key checks skip what lies there).
    """
    data = copy.deepcopy(data)
    removed: list[Path] = []
    for _ in range(3):
        found = [_removable(data, err) for err in errors]
        targets = [t for t in found if t is not None]
        if len(targets) < len(found):
            return None, removed
        for target in sorted(set(targets), key=len):
            if _file_path(data, target) != target:  # inside a key removed just before
                continue
            parent: Any = data
            for part in target[:-1]:
                parent = parent[part]
            del parent[target[-1]]
            removed.append(target)
        try:
            return Mechanism.model_validate(data), removed
        except ValidationError as exc:
            errors = exc.errors()
    return None, removed  # pragma: no cover - removing optional keys cannot add errors


def _removable(data: dict[str, Any], err: Any) -> Path | None:
    """The deepest key around a rejected value that may be left out (it has a default)."""
    loc = tuple(err["loc"])
    if err["type"] == "missing":
        return None
    if err["type"] in ("extra_forbidden", "invalid_key"):
        path = _file_path(data, loc, keep_last=True)
        return path if path and _file_path(data, path) == path else None
    path = _file_path(data, loc)
    for n in range(len(path), 0, -1):
        part = path[n - 1]
        if isinstance(part, int):
            continue
        if part in _KEEP:
            return None
        info = _field_at(path[:n])
        if info is not None and not info.is_required():
            return path[:n]
    return None
