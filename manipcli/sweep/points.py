"""Listed configurations (``manip sweep --points FILE``): rows of joint values read from CSV or
JSON lines, closed in order, each from the previous row's closed configuration (the first from
the file's), and analysed as a sweep's grid points are.

A points file is bounded (:data:`MAX_POINT_ROWS` rows, :data:`MAX_POINTS_BYTES` bytes), and a
bad row is reported at its line and column (``file:line:col: key: what is wrong``) before any
row is closed, so that nothing is half-written.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import orjson

from ..analysis import one_blas_thread
from ..closure import STATUS_OK, State
from ..errors import InputError, Problem
from ..kinematics import Structure
from .continuation import Continuation, _wrapped
from .grid import _NUMBER, MAX_VALUE, Vary

MAX_POINT_ROWS = 100_000
"""Most rows of a points file (each closed one after the other, from the previous row)."""
MAX_POINTS_BYTES = 16 * 2**20
"""Largest points file, in bytes (16 MiB: some 100,000 rows of a dozen joints)."""


@dataclass(frozen=True)
class Points:
    """The rows of a points file: ``columns`` the joints named (the header's order), ``values``
    (k, len(columns)) in the mechanism file's units, ``lines`` the line of each row in the file."""

    file: str
    columns: list[str]
    values: np.ndarray
    lines: list[int]

    def vary(self) -> list[Vary]:
        """One :class:`~manipcli.sweep.grid.Vary` per column, for the checks of the joints a sweep
        varies, holds and solves (their names only; the values are the rows')."""
        return [Vary(name, 0.0, 0.0, 1) for name in self.columns]


def _problem(file: str, line: int, col: int, key: str, message: str) -> InputError:
    return InputError([Problem((key,) if key else (), message, file, line, col)])


def _number(text: str, file: str, line: int, col: int, key: str) -> float:
    cell = text.strip()
    if not _NUMBER.fullmatch(cell):
        shown = cell if len(cell) <= 40 else cell[:37] + "..."
        raise _problem(file, line, col, key, f"{shown!r} is not a number (digits 0-9, a point, an exponent)")
    return _checked(float(cell), file, line, col, key)


def _checked(x: float, file: str, line: int, col: int, key: str) -> float:
    if not math.isfinite(x):
        raise _problem(file, line, col, key, f"must be finite, not {x}")
    if abs(x) > MAX_VALUE:
        raise _problem(file, line, col, key, f"must lie within ±{MAX_VALUE:g}")
    return x


def read_points(data: bytes, file: str, joints: Sequence[str], objects: Sequence[str] = ()) -> Points:
    """The rows of a points file's bytes ``data`` (named ``file`` in messages), for a mechanism
    whose joints are ``joints`` and whose object's pose components are ``objects``
    (``object.x``, ...: a task-space listing, as ``--vary object.*``; none: joints only): CSV
    with a header of joint or object names, or JSON lines (an object of values per line, every
    line the same keys). Blank lines and, in CSV, lines starting with ``#`` are skipped.
    :class:`~manipcli.errors.InputError` at the first problem."""
    if len(data) > MAX_POINTS_BYTES:
        raise _problem(file, 0, 0, "", f"the points file has more than {MAX_POINTS_BYTES:,} bytes; give at most that")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise _problem(file, line, 1, "", "is not UTF-8 text") from None
    lines = text.splitlines()
    first = next((i for i, s in enumerate(lines) if s.strip() and not s.lstrip().startswith("#")), None)
    if first is None:
        raise _problem(file, 1, 1, "", "no rows: give a header of joint names and a row per configuration, or JSON lines")
    if lines[first].lstrip().startswith("{"):
        return _read_jsonl(lines, first, file, (joints, objects))
    return _read_csv(lines, first, file, (joints, objects))


_Names = tuple[Sequence[str], Sequence[str]]


def _check_name(name: str, seen: list[str], file: str, line: int, col: int, known: _Names) -> None:
    joints, objects = known
    if not name:
        raise _problem(file, line, col, "", "an empty column name: name a joint")
    if name.startswith("object."):
        if name not in objects:
            shown = ", ".join(objects) if objects else "none"
            raise _problem(file, line, col, name, f"no such component of the object's pose (components: {shown})")
    elif name not in joints:
        raise _problem(file, line, col, name, f"no such joint (joints: {', '.join(joints)})")
    if name in seen:
        raise _problem(file, line, col, name, "named twice")


def _too_many(file: str, line: int) -> InputError:
    return _problem(file, line, 1, "", f"more than {MAX_POINT_ROWS:,} rows; a points file has at most that many")


def _read_csv(lines: list[str], first: int, file: str, joints: _Names) -> Points:
    header = lines[first]
    names: list[str] = []
    starts = _cell_starts(header)
    for cell, col in zip(header.split(","), starts, strict=True):
        name = cell.strip()
        _check_name(name, names, file, first + 1, col, joints)
        names.append(name)
    rows: list[list[float]] = []
    where: list[int] = []
    for i in range(first + 1, len(lines)):
        s = lines[i]
        if not s.strip() or s.lstrip().startswith("#"):
            continue
        if len(rows) >= MAX_POINT_ROWS:
            raise _too_many(file, i + 1)
        cells = s.split(",")
        if len(cells) != len(names):
            raise _problem(file, i + 1, 1, "", f"{len(cells)} cells, but the header names {len(names)} joints")
        rows.append([
            _number(c, file, i + 1, col, name)
            for c, col, name in zip(cells, _cell_starts(s), names, strict=True)
        ])
        where.append(i + 1)
    if not rows:
        raise _problem(file, first + 1, 1, "", "a header but no rows: give a row per configuration")
    return Points(file, names, np.array(rows, dtype=float), where)


def _cell_starts(line: str) -> list[int]:
    """The 1-based column of each comma-separated cell's first character."""
    out, at = [], 1
    for cell in line.split(","):
        out.append(at)
        at += len(cell) + 1
    return out


def _read_jsonl(lines: list[str], first: int, file: str, joints: _Names) -> Points:
    names: list[str] | None = None
    rows: list[list[float]] = []
    where: list[int] = []
    for i in range(first, len(lines)):
        s = lines[i]
        if not s.strip():
            continue
        if len(rows) >= MAX_POINT_ROWS:
            raise _too_many(file, i + 1)
        try:
            obj = orjson.loads(s)
        except orjson.JSONDecodeError as exc:
            raise _problem(file, i + 1, int(getattr(exc, "colno", 1) or 1), "", f"not JSON: {exc.msg}") from None
        if not isinstance(obj, dict):
            raise _problem(file, i + 1, 1, "", "a line must be an object of joint values, e.g. {\"j1\": 0.5}")

        def col(key: str, line: str = s) -> int:
            return max(1, line.find(orjson.dumps(key).decode()) + 1)

        if names is None:
            names = []
            for key in obj:
                _check_name(key, names, file, i + 1, col(key), joints)
                names.append(key)
            if not names:
                raise _problem(file, i + 1, 1, "", "an empty object: name the joints to set")
        else:
            for key in obj:
                if key not in names:
                    raise _problem(file, i + 1, col(key), key, f"not in the first row's joints ({', '.join(names)})")
            for key in names:
                if key not in obj:
                    raise _problem(file, i + 1, 1, key, "missing: every row names the first row's joints")
        row = []
        for key in names:
            v = obj[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise _problem(file, i + 1, col(key), key, f"must be a number, not {type(v).__name__}")
            row.append(_checked(float(v), file, i + 1, col(key), key))
        rows.append(row)
        where.append(i + 1)
    assert names is not None
    return Points(file, names, np.array(rows, dtype=float), where)


class PointsContinuation(Continuation):
    """The closure of listed configurations: the joints ``idx`` (and the object's components
    ``objects``, as a task-space grid's: (column, component), ``free_object`` the components
    solved) set to each row's ``values`` (file units) in turn, the row closed from the previous
    row's closed configuration (the first from the structure's), in steps of at most
    :attr:`seed_step` as the grid's seed is reached (:attr:`seed_steps` at most per row); a row
    that does not close, or closes on another assembly mode, is marked so and the next row
    continues from the last closed one."""

    def __init__(
        self,
        structure: Structure,
        points: Points,
        idx: Sequence[int],
        free: np.ndarray,
        length_scale: float,
        scale: np.ndarray,
        notes: list[str] | None = None,
        objects: Sequence[tuple[int, int]] = (),
        free_object: np.ndarray | None = None,
    ):
        super().__init__(
            structure, points.vary(), idx, free, length_scale, scale, notes, objects=objects, free_object=free_object
        )
        self.points = points
        self.shape = (len(points.values),)
        self.size = len(points.values)
        self.axis_values = [points.values[:, a] for a in range(points.values.shape[1])]

    def grid_file_values(self, flat: np.ndarray) -> np.ndarray:
        """The listed joints' values of rows ``flat``, as the file gives them."""
        return self.points.values[np.asarray(flat, dtype=int)]

    def close(
        self, progress: Callable[[int], None] | None = None, executor: Any = None, settled: Any = None
    ) -> tuple[State, np.ndarray, np.ndarray]:
        """Close every row in order (in this process: each row starts from the one before;
        ``settled`` is not told, the rows are analysed once all are closed)."""
        with one_blas_thread():
            return self._close_rows(progress)

    def _close_rows(self, progress: Callable[[int], None] | None) -> tuple[State, np.ndarray, np.ndarray]:
        n, q = self.size, len(self.structure.q0)
        state = State(np.zeros((n, q)), np.zeros((n, 3)), np.zeros((n, 3, 3)))
        residual = np.full(n, np.inf)
        status = np.full(n, "", dtype=object)
        values = self.grid_values(np.arange(n))
        state.Q[:, self.idx] = values[:, self.joint_axes]
        current = self.closure.initial(self.structure.q0[None])
        here = self._start.copy()  # the listed coordinates at `current` (radians / lengths)
        for i in range(n):
            sol = self._reach(current, here, values[i])
            state.Q[i], state.P[i], state.R[i] = sol.state.Q[0], sol.state.P[0], sol.state.R[0]
            residual[i], status[i] = sol.residual[0], sol.status[0]
            if status[i] == STATUS_OK:
                current, here = sol.state, values[i]
            else:  # the row keeps its listed values (the joints', the object's varied components)
                row = State(state.Q[i : i + 1], state.P[i : i + 1], state.R[i : i + 1])
                self.place(row, values[i : i + 1])
            if progress:
                progress(1)
        return state, residual, status

    def _reach(self, start: State, here: np.ndarray, target: np.ndarray) -> Any:
        """Close the configuration with the listed coordinates at ``target`` (radians /
        lengths) by continuation from the closed ``start``, where they are at ``here``: a
        revolute joint turns the short way to an equivalent angle, the last step puts it at the
        target."""
        unit = np.where(self._length, self.length_scale, 1.0)
        span = np.where(self._turn, _wrapped(target - here), target - here)
        steps = int(np.clip(np.ceil(np.abs(span / unit).max(initial=0) / self.seed_step), 1, self.seed_steps))
        stops = [here + span * (k / steps) for k in range(1, steps + 1)]
        if np.any(here + span != target):
            stops.append(target)
        st = State(start.Q.copy(), start.P.copy(), start.R.copy())
        sol = None
        for stop in stops:
            self.place(st, np.asarray(stop)[None])
            source = st
            sol = self.closure.solve(st)
            if sol.status[0] != STATUS_OK:
                break
            self._keep_mode(sol, source)
            if sol.status[0] != STATUS_OK:
                break
            st = sol.state
        assert sol is not None
        return sol
