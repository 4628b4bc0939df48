"""From a file, a string or a dict to a validated :class:`~manipcli.model.Mechanism`.

Every problem found is reported at once, in file order: the reader's (duplicate keys), Pydantic's
(types, unknown and missing keys), the checks across keys of
:func:`~manipcli.semantics.semantic_problems`, and the planarity of the joint axes. When Pydantic
rejects values, each is replaced (by its default, or by a placeholder where the key is required)
and the checks across keys run on the rest of the file, leaving out only what would use a replaced
value; planarity is checked on the limbs and contacts that have no problem of their own.

A file that loads may still carry warnings (:attr:`Loaded.warnings`): angles of a file in radians
that are more than a full turn (:func:`~manipcli.semantics.angle_warnings`).
"""

from __future__ import annotations

import collections
import copy
import datetime
import difflib
import math
import re
import types
import typing
from typing import TYPE_CHECKING, Any, NamedTuple

from pydantic_core import ValidationError

from . import urdf_limbs
from .errors import InputError, Path, Problem
from .kinematics import Kinematics, forward_kinematics
from .model import Mechanism
from .semantics import Known, angle_warnings, limit_warnings, semantic_problems
from .source import ParsedFile, parse, read_text, tidy

if TYPE_CHECKING:  # pragma: no cover
    from pydantic import BaseModel
    from pydantic.fields import FieldInfo


class Loaded(NamedTuple):
    """A validated mechanism with the source it came from and its forward kinematics.

    ``warnings``: what is likely wrong but does not stop the analysis, located in the file like
    problems, in file order (print them with :func:`format_warning`).
    """

    mechanism: Mechanism
    source: ParsedFile
    kinematics: Kinematics
    warnings: tuple[Problem, ...] = ()

    @property
    def file(self) -> str:
        return self.source.file


def format_warning(warning: Problem) -> str:
    """A warning as standard error shows it: ``FILE:LINE:COL: key: warning: message``."""
    return warning._replace(message=f"warning: {warning.message}").format()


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
    return load_source(ParsedFile(file, data))


def load_source(src: ParsedFile) -> Loaded:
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
        unknown: set[Path] = set()
    except ValidationError as exc:
        errors = exc.errors()
        problems += [_pydantic_problem(src, err) for err in errors]
        mech, unknown = _with_placeholders(src.data, errors)
    if mech is None:  # pragma: no cover - every rejected value has a placeholder
        raise InputError(_in_file_order(problems))
    written = mech
    mech, found, unread = urdf_limbs.expand(mech, src.file, Known(unknown))
    unknown |= set(unread)
    found = _in_urdf_limbs(written, mech, found + semantic_problems(mech, unknown=unknown))
    if problems or found:
        found += _in_urdf_limbs(written, mech, _planarity_of_sound_parts(mech, [*unknown, *(p.path for p in problems + found)]))
        raise InputError(_in_file_order(problems + [src.problem(p.path, p.message) for p in found]))
    kin, planar_problems = forward_kinematics(mech)
    if planar_problems:
        planar_problems = _in_urdf_limbs(written, mech, planar_problems)
        raise InputError(_in_file_order([src.problem(p.path, p.message) for p in planar_problems]))
    doubts = angle_warnings(mech)
    said = {w.path for w in doubts}  # an angle in degrees is out of its limit too: said once
    doubts += [w for w in limit_warnings(mech, written) if w.path not in said]
    warnings = [src.problem(p.path, p.message) for p in _in_urdf_limbs(written, mech, doubts)]
    return Loaded(mech, src, kin, tuple(sorted(warnings, key=lambda p: (p.line, p.col))))


def _in_urdf_limbs(written: Mechanism, read: Mechanism, problems: list[Problem]) -> list[Problem]:
    """The problems of joints that a limb read from a URDF file holds (``read``), located at its
    ``urdf`` key in the file (``written``) and naming the joint: the file does not list them."""
    out: list[Problem] = []
    duplicates: dict[int, list[int]] = {}  # limb -> where in `out` its duplicate names are, and how many
    for p in problems:
        if len(p.path) >= 4 and p.path[0] == "limbs" and p.path[2] == "joints" and isinstance(p.path[1], int):
            source = written.limbs[p.path[1]].urdf
            joints = read.limbs[p.path[1]].joints
            k = p.path[3]
            if source is not None and isinstance(k, int) and k < len(joints):
                if "duplicate joint name" in p.message and p.path[4:] == ("name",):
                    if p.path[1] in duplicates:  # one line per limb: a prefix names all its joints
                        duplicates[p.path[1]][1] += 1
                        continue
                    duplicates[p.path[1]] = [len(out), 0]
                detail = "".join(f".{part}" for part in p.path[4:])
                q_key = _in_q(written.limbs[p.path[1]], joints[k].name, p.path[4:])
                if q_key is not None:  # a value the file gives in `q`: located there, in the file's words
                    p = Problem(("limbs", p.path[1], "q", q_key), p.message)
                else:
                    p = Problem(("limbs", p.path[1], "urdf"), f"joint {joints[k].name!r}{detail} of {source.file}: {p.message}")
        out.append(p)
    for at, more in duplicates.values():
        also = f"; {more} more of its joint names are used already too" if more else ""
        out[at] = out[at]._replace(message=f"{out[at].message}{also} (limbs read from one URDF file need a `urdf.prefix` each)")
    return out


def _in_q(limb: Any, name: str, detail: Path) -> str | None:
    """The key of ``limb.q`` that gave the joint ``name`` (its URDF name after a prefix) the
    value that ``detail`` (``theta``, ``d``) names, if the file gave it there."""
    source = limb.urdf
    if source is None or detail not in (("theta",), ("d",)) or not limb.q or not name.startswith(source.prefix):
        return None
    own = name[len(source.prefix):]
    return own if own in limb.q else None


def _planarity_of_sound_parts(mech: Mechanism, doubtful: list[Path]) -> list[Problem]:
    """The planarity problems of the limbs and contacts with nothing ``doubtful`` in or around
    them (a rejected value or a problem, other than a name's), so that a tilted axis is reported
    with the other problems of the file. A contact is looked at only with its limb."""
    marks = {tuple(p) for p in doubtful if not (p and p[-1] == "name")}

    def sound(path: Path) -> bool:
        return not any(_related(path, m) for m in marks)

    if not mech.planar or not sound(("planar",)) or not sound(("angle_unit",)):
        return []
    limbs = [i for i in range(len(mech.limbs)) if sound(("limbs", i))]
    leaders = {j.name for i in limbs for j in mech.limbs[i].joints if j.type != "fixed" and j.mimic is None}
    limbs = [i for i in limbs if all(j.mimic is None or j.mimic.joint in leaders for j in mech.limbs[i].joints)]
    if not limbs:
        return []
    uses = collections.Counter(lb.name for lb in mech.limbs)
    kept = {mech.limbs[i].name for i in limbs if uses[mech.limbs[i].name] == 1}  # a name that is not ambiguous
    contacts = [k for k, c in enumerate(mech.contacts) if sound(("contacts", k)) and c.limb in kept]
    part = mech.model_copy(update={"limbs": [mech.limbs[i] for i in limbs], "contacts": [mech.contacts[k] for k in contacts]})
    _, found = forward_kinematics(part)
    index = {"limbs": limbs, "contacts": contacts}
    return [Problem((p.path[0], index[str(p.path[0])][int(p.path[1])], *p.path[2:]), p.message) for p in found]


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


def _pydantic_problem(src: ParsedFile, err: Any) -> Problem:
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
        comma = _decimal_comma(src.data, path)
        if comma is not None:
            return src.problem(path, comma, key=True)
        close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
        guess = f"; did you mean {close[0]!r}?" if close else ""
        hint = f" (allowed here: {', '.join(allowed)})" if allowed else ""
        return src.problem(path, f"unknown key {key!r}{guess}{hint}", key=True)
    return src.problem(path, _message(err))


def _decimal_comma(data: Any, path: Path) -> str | None:
    """Why a key of digits with no value follows a whole number in a flow mapping
    (``{a: 1,092033}``): YAML splits a decimal comma into two keys. None when it does not."""
    key = path[-1] if path else None
    parent: Any = data
    for part in path[:-1]:
        parent = parent[part]
    if not (isinstance(key, str) and key.isdigit() and isinstance(parent, dict) and parent.get(key) is None):
        return None
    names = list(parent)
    before = names[names.index(key) - 1] if names.index(key) > 0 else None
    value = parent.get(before) if before is not None else None
    if not isinstance(value, int) or isinstance(value, bool):
        return None
    return (
        f"YAML read `{before}: {value},{key}` as the number {value} and a key {key!r}: a decimal comma? "
        f"write {value}.{key} (YAML numbers take a decimal point)"
    )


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
        if isinstance(value, str) and re.fullmatch(r"[+-]?\d+,\d+", value.strip()):
            return f"must be a number, got {got}: a decimal comma? write {value.strip().replace(',', '.')} (YAML numbers take a decimal point)"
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


# --- placeholders for the values Pydantic rejected ------------------------------------------


def _with_placeholders(data: dict[str, Any], errors: list[Any]) -> tuple[Mechanism | None, set[Path]]:
    """The mechanism with every value Pydantic rejected replaced, and the key paths replaced.

    A rejected value is replaced at the deepest key that can take a stand-in: a number in a list
    by 0, an optional key by its default, a required one by a placeholder of its type; an unknown
    key is dropped. The checks across keys leave out what lies at the paths returned.
    """
    data = copy.deepcopy(data)
    replaced: set[Path] = set()
    for _ in range(3):
        targets = [_target(data, err) for err in errors]
        if any(t is None for t in targets):  # pragma: no cover - every path has a stand-in
            return None, replaced
        for target, value in sorted(_unique(t for t in targets if t is not None), key=lambda t: len(t[0])):
            if any(target[:n] in replaced for n in range(len(target))):  # inside one replaced just before
                continue
            parent: Any = data
            for part in target[:-1]:
                parent = parent[part]
            if value is _DROP:
                del parent[target[-1]]
            else:
                parent[target[-1]] = value
            replaced.add(target)
        try:
            return Mechanism.model_validate(data), replaced
        except ValidationError as exc:  # pragma: no cover - placeholders are valid
            errors = exc.errors()
    return None, replaced  # pragma: no cover


def _unique(targets: typing.Iterable[tuple[Path, Any]]) -> list[tuple[Path, Any]]:
    seen: dict[Path, Any] = {}
    for path, value in targets:
        seen.setdefault(path, value)
    return list(seen.items())


_DROP = object()
"""The stand-in of an optional key and of an unknown one: leave the key out."""


def _target(data: dict[str, Any], err: Any) -> tuple[Path, Any] | None:
    """The key path at which the value that ``err`` rejects is replaced, and its stand-in."""
    loc = tuple(err["loc"])
    if err["type"] in ("extra_forbidden", "invalid_key"):
        return _file_path(data, loc, keep_last=True), _DROP
    if err["type"] == "missing":
        path = _file_path(data, loc, keep_last=True)
        info = _field_at(path)
        return (path, _placeholder(info.annotation, _min_length(info.metadata))) if info is not None else None
    path = _file_path(data, loc)
    for n in range(len(path), 0, -1):
        value = _stand_in(path[:n])
        if value is not None:
            return path[:n], value
    return None  # pragma: no cover - each top-level key has a stand-in


def _stand_in(path: Path) -> Any:
    """What replaces the value at ``path``: :data:`_DROP` (the default), a placeholder, or
    ``None`` where nothing can (a list item that is itself a list: the list is replaced)."""
    if isinstance(path[-1], int):
        item = _item_at(path)
        if item is float:
            return 0.0
        model = _model_of(item)
        return _placeholder(model) if model is not None and model is item else None
    info = _field_at(path)
    if info is None:  # pragma: no cover - Pydantic's locations name fields
        return None
    if not info.is_required():
        return _DROP
    return _placeholder(info.annotation, _min_length(info.metadata))


def _item_at(path: Path) -> Any:
    """The type of the list item at ``path`` (its last part is an index), if a list holds it."""
    info = _field_at(path)
    annotation = info.annotation if info is not None else None
    depth = 0
    for part in reversed(path):
        if not isinstance(part, int):
            break
        depth += 1
    for _ in range(depth):
        annotation = _list_item(annotation)
    return annotation


def _list_item(annotation: Any) -> Any:
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _list_item(typing.get_args(annotation)[0])
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        return _list_item(args[0]) if len(args) == 1 else None
    if origin is list:
        return typing.get_args(annotation)[0]
    return None


def _min_length(metadata: list[Any]) -> int:
    return max([int(getattr(m, "min_length", 0) or 0) for m in metadata] + [1])


def _placeholder(annotation: Any, length: int = 1) -> Any:
    """A valid value of a required key's type, which no check looks at."""
    model = _model_of(annotation)
    if model is annotation and model is not None:
        return {
            name: _placeholder(info.annotation, _min_length(info.metadata))
            for name, info in model.model_fields.items()
            if info.is_required()
        }
    origin = typing.get_origin(annotation)
    if origin is typing.Literal:
        return typing.get_args(annotation)[0]
    if origin is list:
        return [_placeholder(typing.get_args(annotation)[0]) for _ in range(length)]
    if origin is typing.Annotated:
        return _placeholder(typing.get_args(annotation)[0], length)
    return {bool: False, float: 0.0, int: 0, str: "?"}[annotation]
