"""From a file, a string or a dict to a validated :class:`~manipcli.model.Mechanism`."""

from __future__ import annotations

import types
import typing
from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel, ValidationError

from .errors import InputError, Path, Problem
from .kinematics import Kinematics, forward_kinematics
from .model import Mechanism, semantic_problems
from .source import Source, parse, read_text


@dataclass(frozen=True)
class Loaded:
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
    """Validate a mechanism given as plain data (as ``yaml.safe_load`` would return it)."""
    return load_source(Source(file, data))


def load_source(src: Source) -> Loaded:
    """Validate parsed data: Pydantic first, then the checks across keys, then planarity."""
    if not isinstance(src.data, dict):
        kind = type(src.data).__name__
        raise InputError([src.problem((), f"the file must be a mapping of keys, not a {kind}")])
    try:
        mech = Mechanism.model_validate(src.data)
    except ValidationError as exc:
        raise InputError([_pydantic_problem(src, err) for err in exc.errors()]) from None
    problems = [src.problem(p.path, p.message) for p in semantic_problems(mech)]
    if problems:
        raise InputError(problems)
    kin, planar_problems = forward_kinematics(mech)
    if planar_problems:
        raise InputError([src.problem(p.path, p.message) for p in planar_problems])
    return Loaded(mech, src, kin)


def _clean_loc(src: Source, loc: tuple[Any, ...], *, keep_last: bool = False) -> Path:
    """Drop the parts of a Pydantic location that are not keys of the file (union branches).

    ``keep_last`` keeps a final key that the file lacks (the name of a missing key).
    """
    if not src.keys:  # data without positions: keep the location as Pydantic gives it
        return tuple(p for p in loc if isinstance(p, int) or p in _FIELD_NAMES)
    path: list[str | int] = []
    for i, part in enumerate(loc):
        candidate = (*path, part)
        if isinstance(part, int) or candidate in src.keys or (keep_last and i == len(loc) - 1):
            path.append(part)
    return tuple(path)


def _all_field_names(model: type[BaseModel], seen: set[str]) -> set[str]:
    for name, info in model.model_fields.items():
        seen.add(name)
        sub = _model_of(info.annotation)
        if sub is not None and sub.__name__ not in seen:
            seen.add(sub.__name__)
            _all_field_names(sub, seen)
    return seen


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _pydantic_problem(src: Source, err: Any) -> Problem:
    loc = tuple(err["loc"])
    kind = err["type"]
    if kind == "missing":
        path = _clean_loc(src, loc, keep_last=True)
        return src.problem(path, "this required key is missing")
    if kind == "extra_forbidden":
        path = _clean_loc(src, loc, keep_last=True)
        allowed = _allowed_keys(loc[:-1])
        hint = f" (allowed here: {', '.join(allowed)})" if allowed else ""
        return src.problem(path, f"unknown key{hint}", key=True)
    path = _clean_loc(src, loc)
    message = err["msg"]
    if message.startswith("Value error, "):
        message = message[len("Value error, ") :]
    elif "input" in err and not isinstance(err["input"], (dict, list)):
        message = f"{message}, got {_short(err['input'])}"
    return src.problem(path, message)


def _model_of(annotation: Any) -> type[BaseModel] | None:
    """The model class inside ``Model``, ``Model | None`` or ``list[Model]``."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType, list, typing.Annotated):
        for arg in typing.get_args(annotation):
            found = _model_of(arg)
            if found is not None:
                return found
    return None


def _allowed_keys(loc: tuple[Any, ...]) -> list[str]:
    model: type[BaseModel] | None = Mechanism
    for part in loc:
        if model is None:
            return []
        if isinstance(part, int):
            continue
        field = model.model_fields.get(part)
        model = _model_of(field.annotation) if field is not None else None
    return list(model.model_fields) if model is not None else []


_FIELD_NAMES = _all_field_names(Mechanism, set())
