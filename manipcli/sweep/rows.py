"""The row format of a sweep, its writer and its reader side by side.

A row per grid point: ``point``, every joint, ``status``, ``residual``, the reference point,
then the analysis (:func:`columns`); a CSV line or a JSON object each (:func:`chunk_lines`),
a chunk at a time, every cell of a rank group formatted together; the document of each
``--format`` (:func:`sweep_text`). :func:`read_sweep` reads any of them back as rows of the
CSV's columns, and :func:`column_problem` checks the columns a command names against them.
"""

from __future__ import annotations

import csv
import itertools
import math
import os
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from typing import IO, TYPE_CHECKING, Any, NamedTuple

import numpy as np
import orjson

from ..analysis import INDEX_NAMES, Analysis, Group, StackedAnalysis
from ..closure import STATUS_OK
from ..registry import CLOSURE_MEASURES
from ..result import POLYTOPES
from .polytopes import POLYTOPE_MEASURES, PolytopeMeasures
from .statistics import SUMMARY, summaries, summary_json, summary_text

if TYPE_CHECKING:  # pragma: no cover - typing only
    from .run import Sweep

SWEEP_FORMAT = "manipcli.sweep/2"
"""The format of a sweep's JSON; 2: the statistics take every eigenvalue (``inf`` where one is
infinite, 0 where one is zero) and ``isotropy`` is the ratio of the semi-axes (:func:`summaries`)."""

#: The status of a closed point where a joint lies outside its ``position_limit``: analysed, its
#: numbers written, but a configuration the mechanism cannot take.
STATUS_BEYOND_LIMITS = "beyond_limits"
#: The statuses of the points that are analysed (closed on the file's assembly mode).
ANALYSED = (STATUS_OK, STATUS_BEYOND_LIMITS)


@dataclass(frozen=True)
class PointInfo:
    """What a sweep knows of a grid point before its analysis."""

    index: int
    joints: np.ndarray  # all joint variables, file units
    status: str
    residual: float
    object_point: np.ndarray  # (3,)


@dataclass(frozen=True)
class Point(PointInfo):
    """One row of a sweep: the grid point with its analysis (``None`` where it did not close)."""

    analysis: Analysis | None


class Rows(NamedTuple):
    """What a sweep knows of the points of a chunk before their analysis, as arrays (k points)."""

    point: np.ndarray  # (k,) int: grid indices
    joints: np.ndarray  # (k, q): all joint variables, file units
    status: np.ndarray  # (k,) str
    residual: np.ndarray  # (k,)
    object_point: np.ndarray  # (k, 3)

    def info(self, i: int) -> PointInfo:
        """Point ``i`` of the chunk."""
        return PointInfo(int(self.point[i]), self.joints[i], str(self.status[i]), float(self.residual[i]), self.object_point[i])

    def take(self, idx: np.ndarray) -> Rows:
        return Rows(self.point[idx], self.joints[idx], self.status[idx], self.residual[idx], self.object_point[idx])



@dataclass(frozen=True)
class RowFormat:
    """What formatting a row needs to know (small, so that worker processes receive it cheaply)."""

    joint_names: list[str]
    planar: bool
    mobility_keys: list[str]
    statics_keys: list[str]
    varied: tuple[int, ...] = ()  # indices of the varied joints among joint_names
    polytopes: tuple[str, ...] = ()  # the capacity polytopes measured at each point
    compliance: bool = False  # the compliance's columns (the file gives some stiffness)
    varied_object: tuple[int, ...] = ()  # the reference point's coordinates varied (0 x, 1 y, 2 z)
    closure: bool = False  # friction and closure measured at each point (some contact has friction data)


def row_format(sweep: Sweep) -> RowFormat:
    return RowFormat(
        list(sweep.structure.joint_names),
        sweep.mech.planar,
        list(sweep.base.mobility),
        list(sweep.base.statics),
        tuple(sweep.idx),
        tuple(sweep.limits),
        sweep.evaluator.compliance is not None,
        tuple(sorted(c for _, c in sweep.continuation._trans)),
        sweep.evaluator.friction is not None,
    )


def columns(fmt: RowFormat) -> list[str]:
    """CSV header of a sweep."""
    cols = ["point", *fmt.joint_names, "status", "residual", "object.x", "object.y"]
    if not fmt.planar:
        cols.append("object.z")
    cols.append("margin")
    cols += [f"mobility.{k}" for k in fmt.mobility_keys]
    cols += [f"statics.{k}" for k in fmt.statics_keys]
    for name in INDEX_NAMES:
        cols += [f"{name}.{k}" for k in (*SUMMARY, "zero", "infinite", "eigenvalues")]
    for name in fmt.polytopes:
        cols += [f"{name}.{k}" for k in POLYTOPE_MEASURES]
    if fmt.closure:  # written by each rank group's cells, with the polytopes'
        cols += [f"closure.{k}" for k in CLOSURE_MEASURES]
    if fmt.compliance:  # appended to each row's cells, point by point (_with_compliance)
        cols += compliance_columns()
    return cols


# --- compliance (manipcli.compliance): its columns, where the file gives some stiffness --------


def compliance_columns() -> list[str]:
    """The compliance's columns: its index's (``internal_force.min`` ...) then its measures
    (``compliance.stiffness_min`` ...), from the registry."""
    from ..registry import COMPLIANCE_INDICES, COMPLIANCE_MEASURES

    cols = [f"{e.name}.{k}" for e in COMPLIANCE_INDICES for k in (*SUMMARY, "zero", "infinite", "eigenvalues")]
    return cols + [f"compliance.{k}" for k in COMPLIANCE_MEASURES]


def _compliance_values(c: Any) -> tuple[list[float], int, int, list[float], tuple[float, float, int, int, int]]:
    """One point's compliance as the sweep writes it: the internal_force index's statistics,
    zero and infinite counts and eigenvalues, and the measures (:func:`manipcli.compliance.measures`)."""
    from ..compliance import measures

    ix = c.internal_force
    by_key = summaries(ix.eigenvalues[None], ix.zero, ix.infinite)
    return [float(by_key[k][0]) for k in SUMMARY], ix.zero, ix.infinite, ix.eigenvalues.tolist(), measures(c)


def _compliance_csv(c: Any) -> str:
    stats, zero, infinite, lam, m = _compliance_values(c)
    cells = [summary_text(x) for x in stats] + [str(zero), str(infinite), ";".join(_cell(x) for x in lam)]
    cells += [summary_text(m[0]), summary_text(m[1]), *(str(v) for v in m[2:])]
    return ",".join(cells)


def _compliance_json(c: Any) -> dict[str, Any]:
    from ..registry import COMPLIANCE_MEASURES

    stats, zero, infinite, lam, m = _compliance_values(c)
    index = {**{k: summary_json(x) for k, x in zip(SUMMARY, stats, strict=True)}, "zero": zero, "infinite": infinite, "eigenvalues": lam}
    own = {k: (summary_json(v) if isinstance(v, float) else v) for k, v in zip(COMPLIANCE_MEASURES, m, strict=True)}
    return {"internal_force": index, "compliance": own}


# --- friction and closure (manipcli.friction): its columns, where some contact has friction data


def _closure_values(measures: PolytopeMeasures, k: int) -> np.ndarray:
    """The closure's measures of ``k`` points (NaN where not measured), shape (k, 3)."""
    values = measures.values.get("closure")
    return np.full((k, len(CLOSURE_MEASURES)), np.nan) if values is None else values


def _closure_cells(M: np.ndarray) -> list[Iterable[str]]:
    """The closure's measures as CSV cells: force closure 1 or 0, epsilon and the margin as numbers."""
    fc = ["" if math.isnan(x) else str(int(x)) for x in M[:, 0].tolist()]
    return [fc, number_cells(M[:, 1:])]


def _closure_json(m: np.ndarray) -> dict[str, Any]:
    return {
        "force_closure": None if math.isnan(m[0]) else bool(m[0]),
        "epsilon": None if math.isnan(m[1]) else float(m[1]),
        "margin": None if math.isnan(m[2]) else float(m[2]),
    }


def _constant(col: np.ndarray) -> bool:
    """Whether every entry of ``col`` is the same number, or NaN."""
    return bool((col == col[0]).all() or np.isnan(col).all())


def _summary_blocks(S: np.ndarray) -> list[Iterable[str]]:
    """The statistics ``S`` (k, len(SUMMARY)) of a rank group as CSV cells
    (:func:`summary_text`): blocks of cells, each block one cell or more of every row, in column
    order. Within a rank group the counts of zero and infinite eigenvalues are fixed, so a
    column is either numbers, formatted together (:func:`number_cells`), or one value
    throughout (``inf``, 0, undefined), repeated."""
    k, m = S.shape
    if k == 0:
        return [[]]
    if np.isfinite(S).all():
        return [number_cells(S)]
    blocks: list[Iterable[str]] = []
    j = 0
    while j < m:
        if _constant(S[:, j]):
            run = [summary_text(float(S[0, j]))]
            j += 1
            while j < m and _constant(S[:, j]):
                run.append(summary_text(float(S[0, j])))
                j += 1
            blocks.append(itertools.repeat(",".join(run), k))
        else:
            start = j
            while j < m and not _constant(S[:, j]):
                j += 1
            part = S[:, start:j]
            if np.isfinite(part).all():
                blocks.append(number_cells(part))
            else:  # a number too large for a float product, say
                blocks.append([",".join(summary_text(x) for x in row) for row in part.tolist()])
    return blocks


def _summary_values(S: np.ndarray) -> list[tuple[Any, ...]]:
    """Each row of statistics ``S`` (k, len(SUMMARY)) as JSON values (:func:`summary_json`),
    converted a column at a time."""
    cols: list[list[Any]] = []
    for col in S.T:
        if np.isfinite(col).all():
            cols.append(col.tolist())
        elif _constant(col):
            cols.append([summary_json(float(col[0]))] * len(col))
        else:
            cols.append([summary_json(x) for x in col.tolist()])
    return list(zip(*cols, strict=True))


def _head(info: PointInfo, k: int) -> dict[str, Any]:
    return {
        "point": info.index,
        "joints": info.joints.tolist(),
        "status": info.status,
        "residual": info.residual if math.isfinite(info.residual) else None,
        "object": info.object_point[:k].tolist(),
    }


def _named_joints(fmt: RowFormat, head: dict[str, Any]) -> dict[str, Any]:
    """The head of a JSON row, its joint values keyed by joint name."""
    return {**head, "joints": dict(zip(fmt.joint_names, head["joints"], strict=True))}


def _open_head(fmt: RowFormat, info: PointInfo, k: int) -> dict[str, Any]:
    """The head of a point that did not close: its grid values and residual, but not the
    closure's last iterate (the other joints and the object are unknown there)."""
    head = _head(info, k)
    head["joints"] = [v if j in fmt.varied else None for j, v in enumerate(head["joints"])]
    # the coordinates of a task-space sweep's grid only
    head["object"] = [v if a in fmt.varied_object else None for a, v in enumerate(head["object"])] if fmt.varied_object else None
    return head


def _cell(x: float | None) -> str:
    """One number as :func:`number_cells` writes it."""
    return "" if x is None or not math.isfinite(x) else orjson.dumps(x).decode()


def _csv_head(head: dict[str, Any], k: int) -> str:
    place = head["object"] if head["object"] is not None else [None] * k
    cells = [str(head["point"]), *map(_cell, head["joints"]), head["status"], _cell(head["residual"]), *map(_cell, place)]
    return ",".join(cells)


def chunk_lines(
    kind: str, fmt: RowFormat, rows: Rows, stacked: StackedAnalysis | None, measures: PolytopeMeasures | None = None,
    *, compliance: list[Any] | None = None,
) -> list[str]:
    """The rows of a chunk, in its order: ``csv`` lines or compact JSON objects (no newline).

    ``stacked`` is the analysis of the chunk's closed points, in order, and ``measures`` their
    capacity polytopes' (one per name of ``fmt.polytopes``). Every cell is computed once per
    rank group, as columns; a point that did not close has its analysis cells empty.
    """
    from ..result import dumps

    k = 2 if fmt.planar else 3
    n_empty = 1 + len(fmt.mobility_keys) + len(fmt.statics_keys) + (len(SUMMARY) + 3) * len(INDEX_NAMES)
    n_empty += len(POLYTOPE_MEASURES) * len(fmt.polytopes)
    n_empty += len(compliance_columns()) if fmt.compliance else 0
    n_empty += len(CLOSURE_MEASURES) if fmt.closure else 0
    lines: list[str] = [""] * len(rows.point)
    closed = np.isin(rows.status, ANALYSED)
    for pos in np.nonzero(~closed)[0].tolist():
        head = _open_head(fmt, rows.info(pos), k)
        if kind == "csv":
            lines[pos] = _csv_head(head, k) + "," * n_empty
        else:
            lines[pos] = dumps(_named_joints(fmt, head), indent=None)
    ok_pos = np.nonzero(closed)[0]
    if measures is None:  # none measured: the polytopes' cells are empty
        measures = PolytopeMeasures.unknown(fmt.polytopes, len(ok_pos))
    for g in stacked.groups if stacked is not None else []:
        where = ok_pos[g.idx]
        write = _group_csv if kind == "csv" else _group_json
        for p, line in zip(where.tolist(), write(fmt, g, rows.take(where), k, measures.take(g.idx)), strict=True):
            lines[p] = line
        if fmt.compliance and compliance is not None:  # the compliance's cells, point by point
            for p, i in zip(where.tolist(), g.idx.tolist(), strict=True):
                lines[p] = _with_compliance(kind, lines[p], compliance[i])
    return lines


def _with_compliance(kind: str, line: str, c: Any) -> str:
    """A closed point's row with its compliance: CSV cells at the end, JSON keys before ``warnings``."""
    if kind == "csv":
        return line + "," + _compliance_csv(c)
    from ..result import dumps

    row = orjson.loads(line)
    said = row.pop("warnings", None)
    row.update(_compliance_json(c))
    if c.warnings or said:
        row["warnings"] = list(said or []) + list(c.warnings)
    return dumps(row, indent=None)


def number_cells(M: np.ndarray, sep: str = ",") -> list[str]:
    """Each row of ``M`` (k, m) as its numbers in their shortest round-trip form (orjson, in C),
    separated by ``sep``; a non-finite number gives an empty cell."""
    k, m = M.shape
    if m == 0 or k == 0:
        return [""] * k
    text = orjson.dumps(np.ascontiguousarray(M), option=orjson.OPT_SERIALIZE_NUMPY).decode()[2:-2]
    if "null" in text:
        text = text.replace("null", "")
    if sep == ",":
        return text.split("],[")
    return text.replace("],[", "\n").replace(",", sep).split("\n")


def _group_csv(fmt: RowFormat, g: Group, rows: Rows, k: int, measures: PolytopeMeasures) -> list[str]:
    """CSV rows of one rank group: every block of cells is formatted for the whole group at
    once (:func:`number_cells`), then each row is one join."""
    n = len(rows.point)
    dims = np.column_stack(
        [g.mobility[key] for key in fmt.mobility_keys] + [np.full(n, g.statics[key]) for key in fmt.statics_keys]
    )
    cells: list[Iterable[str]] = [
        [str(i) for i in rows.point.tolist()],
        number_cells(rows.joints),
        [str(x) for x in rows.status.tolist()],  # ok, or beyond_limits
        number_cells(np.column_stack([rows.residual, rows.object_point[:, :k], g.margins.astype(float)])),
        number_cells(dims.astype(np.int64)),
    ]
    for name in INDEX_NAMES:
        ix = g.indices[name]
        stats = summaries(ix.eigenvalues, ix.zero, ix.infinite, *g.lost_counts(name))
        cells += _summary_blocks(np.column_stack([stats[key] for key in SUMMARY]))
        cells.append(itertools.repeat(f"{ix.zero},{ix.infinite}"))
        cells.append(number_cells(ix.eigenvalues, ";"))
    for name in fmt.polytopes:
        cells += _polytope_cells(measures.values[name])
    if fmt.closure:
        cells += _closure_cells(_closure_values(measures, n))
    return [",".join(row) for row in zip(*cells, strict=False)]  # the constant cells repeat


def _polytope_cells(M: np.ndarray) -> list[Iterable[str]]:
    """The measures ``M`` (k, len(POLYTOPE_MEASURES)) of a polytope as CSV cells: the three
    numbers as the statistics are written (``inf``; empty where not computed), the count of
    unbounded directions as a whole number."""
    count = M[:, -1]
    counts = ["" if math.isnan(c) else str(int(c)) for c in count.tolist()]
    return [*_summary_blocks(M[:, :-1]), counts]


def _group_json(fmt: RowFormat, g: Group, rows: Rows, k: int, measures: PolytopeMeasures) -> list[str]:
    """Compact JSON objects of one rank group's points."""
    from ..result import dumps

    columns: dict[str, tuple[list[tuple[Any, ...]], int, int, list[list[float]]]] = {}
    for name in INDEX_NAMES:
        ix = g.indices[name]
        by_key = summaries(ix.eigenvalues, ix.zero, ix.infinite, *g.lost_counts(name))
        stats = _summary_values(np.column_stack([by_key[key] for key in SUMMARY]))  # "inf", null
        columns[name] = (stats, ix.zero, ix.infinite, ix.eigenvalues.tolist())
    mobility = {key: g.mobility[key].tolist() for key in fmt.mobility_keys}
    joints, residuals, places = rows.joints.tolist(), rows.residual.tolist(), rows.object_point[:, :k].tolist()
    margins = g.margins.tolist()
    lines = []
    for r, index in enumerate(rows.point.tolist()):
        out: dict[str, Any] = {
            "point": index,
            "joints": dict(zip(fmt.joint_names, joints[r], strict=True)),
            "status": str(rows.status[r]),  # ok, or beyond_limits
            "residual": residuals[r],
            "object": places[r],
            "margin": margins[r],  # null where infinite
        }
        out["mobility"] = {key: mobility[key][r] for key in fmt.mobility_keys}
        out["statics"] = {key: g.statics[key] for key in fmt.statics_keys}
        indices = {}
        for name, (stats, zero, infinite, lam) in columns.items():
            indices[name] = {**dict(zip(SUMMARY, stats[r], strict=True)), "zero": zero, "infinite": infinite, "eigenvalues": lam[r]}
        out["indices"] = indices
        for name in fmt.polytopes:
            out[name] = _polytope_json(measures.values[name][r])
        if fmt.closure:
            out["closure"] = _closure_json(_closure_values(measures, len(rows.point))[r])
        said = list(g.warnings[r]) + measures.notes[r]
        if said:
            out["warnings"] = said
        lines.append(dumps(out, indent=None))
    return lines


def _polytope_json(m: np.ndarray) -> dict[str, Any]:
    """The measures of a polytope at one point as JSON values: the numbers as the statistics
    are (``"inf"``; ``null`` where not computed), the count of unbounded directions a whole number."""
    out: dict[str, Any] = {key: summary_json(float(x)) for key, x in zip(POLYTOPE_MEASURES[:-1], m[:-1].tolist(), strict=True)}
    out[POLYTOPE_MEASURES[-1]] = None if math.isnan(m[-1]) else int(m[-1])
    return out



# --- the rows as columns (``--format parquet``) ---------------------------------------------------

#: The kind of each column of a sweep in a Parquet file: ``int`` where the CSV writes whole
#: numbers, ``float`` (float64) where it writes other numbers (``inf`` an infinity), ``string``
#: for ``status``, ``list`` for an index's ``eigenvalues`` (a list of float64, the CSV's cell
#: joined by ``;``); any of them null where the CSV's cell is empty.
INT_STATS = ("zero", "infinite", "unbounded")


def column_kinds(fmt: RowFormat) -> dict[str, str]:
    """The kind (``int``, ``float``, ``string``, ``list``) of each column of :func:`columns` in
    a Parquet file, in column order: every joint a float, the others by :func:`column_kind`."""
    joints = set(fmt.joint_names)
    return {c: "float" if c in joints else column_kind(c) for c in columns(fmt)}


def column_kind(column: str) -> str:
    """The kind of a column of :func:`columns` other than a joint in a Parquet file."""
    if column == "point":
        return "int"
    if column == "status":
        return "string"
    group, _, stat = column.rpartition(".")
    if group in ("mobility", "statics") or stat in INT_STATS or column == "closure.force_closure":
        return "int"
    if stat == "eigenvalues":
        return "list"
    return "float"


class ChunkColumns(NamedTuple):
    """The rows of a chunk as columns (:func:`chunk_columns`): each column of :func:`columns`
    an array over the chunk's points, NaN where the CSV's cell is empty (a whole number held
    as a float, exactly), ``status`` strings, and each ``eigenvalues`` column as ``(offsets,
    values, valid)``: row ``i``'s numbers are ``values[offsets[i]:offsets[i + 1]]``, none
    where ``valid[i]`` is false."""

    n: int
    values: dict[str, Any]
    #: The rows as an Arrow record batch of :func:`parquet_schema` (:func:`parquet_batch`),
    #: where it was made with the chunk (in a worker with ``--jobs``), else None.
    batch: Any = None


def chunk_columns(
    fmt: RowFormat, rows: Rows, stacked: StackedAnalysis | None, measures: PolytopeMeasures | None = None,
    *, compliance: list[Any] | None = None,
) -> ChunkColumns:
    """The rows of a chunk (:func:`chunk_lines`) as columns, the same numbers as the CSV's
    cells: each rank group's arrays are put at its points' places, nothing is formatted."""
    n, k = len(rows.point), 2 if fmt.planar else 3
    closed = np.isin(rows.status, ANALYSED)
    out: dict[str, Any] = {"point": rows.point.astype(float)}
    joints = np.where(np.isfinite(rows.joints), rows.joints, np.nan)
    held = np.ones(len(fmt.joint_names), dtype=bool)
    held[list(fmt.varied)] = False
    joints[np.ix_(~closed, held)] = np.nan  # a point that did not close: its grid values only
    out |= {name: joints[:, j] for j, name in enumerate(fmt.joint_names)}
    out["status"] = rows.status.astype(str)
    out["residual"] = np.where(np.isfinite(rows.residual), rows.residual, np.nan)
    shown = closed[:, None] | np.isin(np.arange(k), fmt.varied_object)[None, :]  # a task-space grid's coordinates
    place = np.where(np.isfinite(rows.object_point[:, :k]) & shown, rows.object_point[:, :k], np.nan)
    out |= {c: place[:, i] for i, c in enumerate(_OBJECT[:k])}
    cols = columns(fmt)
    rest = cols[cols.index("margin") :]
    out |= {c: np.full(n, np.nan) for c in rest if column_kind(c) != "list"}
    ok_pos = np.nonzero(closed)[0]
    if measures is None:
        measures = PolytopeMeasures.unknown(fmt.polytopes, len(ok_pos))
    lists: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {name: [] for name in INDEX_NAMES}
    if fmt.compliance:
        lists["internal_force"] = []
    for g in stacked.groups if stacked is not None else []:
        where = ok_pos[g.idx]
        out["margin"][where] = np.where(np.isfinite(g.margins), g.margins, np.nan)
        for key in fmt.mobility_keys:
            out[f"mobility.{key}"][where] = g.mobility[key]
        for key in fmt.statics_keys:
            out[f"statics.{key}"][where] = g.statics[key]
        for name in INDEX_NAMES:
            ix = g.indices[name]
            stats = summaries(ix.eigenvalues, ix.zero, ix.infinite, *g.lost_counts(name))
            for key in SUMMARY:
                out[f"{name}.{key}"][where] = stats[key]  # NaN: undefined (empty), inf kept
            out[f"{name}.zero"][where] = ix.zero
            out[f"{name}.infinite"][where] = ix.infinite
            lists[name].append((where, ix.eigenvalues))
        part = measures.take(g.idx)
        for name in fmt.polytopes:
            for j, key in enumerate(POLYTOPE_MEASURES):
                out[f"{name}.{key}"][where] = part.values[name][:, j]
        if fmt.compliance and compliance is not None:  # point by point: its eigenvalues' count varies
            from ..registry import COMPLIANCE_MEASURES

            for p, i in zip(where.tolist(), g.idx.tolist(), strict=True):
                c_stats, c_zero, c_inf, c_lam, c_measures = _compliance_values(compliance[i])
                for c_key, c_x in zip(SUMMARY, c_stats, strict=True):
                    out[f"internal_force.{c_key}"][p] = c_x
                out["internal_force.zero"][p], out["internal_force.infinite"][p] = c_zero, c_inf
                lists["internal_force"].append((np.array([p]), np.array([c_lam], dtype=float).reshape(1, len(c_lam))))
                for c_key, c_v in zip(COMPLIANCE_MEASURES, c_measures, strict=True):
                    out[f"compliance.{c_key}"][p] = c_v
        if fmt.closure:
            values = _closure_values(part, len(where))
            for j, key in enumerate(CLOSURE_MEASURES):
                out[f"closure.{key}"][where] = values[:, j]
    for name, parts in lists.items():
        lengths = np.zeros(n, dtype=np.int64)
        for where, lam in parts:
            lengths[where] = lam.shape[1]
        offsets = np.concatenate([[0], np.cumsum(lengths)])
        values = np.empty(int(offsets[-1]))
        for where, lam in parts:
            values[offsets[where][:, None] + np.arange(lam.shape[1])] = lam
        out[f"{name}.eigenvalues"] = (offsets, values, closed)
    return ChunkColumns(n, {c: out[c] for c in cols})


def require_pyarrow(purpose: str = "--format parquet") -> tuple[Any, Any]:
    """The modules ``pyarrow`` and ``pyarrow.parquet``, or a :class:`~manipcli.errors.ManipError`
    saying that ``purpose`` needs them and how to install the extra ``parquet``."""
    try:
        import pyarrow
        import pyarrow.parquet
    except ImportError:
        from ..errors import ManipError
        from ..extras import install_hint

        raise ManipError(
            f"{purpose} needs pyarrow, which is not installed: {install_hint('parquet', 'pyarrow')}"
        ) from None
    return pyarrow, pyarrow.parquet


#: The key of a Parquet sweep's key-value metadata that holds the header of the JSON document
#: (:func:`header_dict`: name, file, units, the varied, held and solved joints, tol), as JSON ...
PARQUET_HEADER = "manipcli.sweep"
#: ... and the key of what the run found that a user should hear of (the warnings of standard
#: error, a JSON list of strings), written with the file's footer.
PARQUET_NOTES = "manipcli.notes"


def parquet_schema(fmt: RowFormat, header: Mapping[str, Any] | None = None) -> Any:
    """The Arrow schema of a sweep's Parquet file: :func:`columns` with their :func:`column_kind`."""
    pa, _ = require_pyarrow()
    types = {"int": pa.int64(), "float": pa.float64(), "string": pa.string(), "list": pa.list_(pa.float64())}
    meta = {PARQUET_HEADER: orjson.dumps(dict(header)).decode()} if header is not None else None
    return pa.schema([pa.field(c, types[kind]) for c, kind in column_kinds(fmt).items()], metadata=meta)


class ParquetRows:
    """A sweep's rows written to a binary stream as a Parquet file (zstd), chunk by chunk
    (:meth:`write`), a row group every :attr:`row_group` rows at most: the memory held is
    that of one row group, whatever the size of the grid. :meth:`close` writes the footer."""

    #: Rows per row group (about 30 MB of columns for the five-bar before compression).
    row_group = 65536

    def __init__(self, stream: IO[bytes], fmt: RowFormat, header: Mapping[str, Any]):
        self._pa, pq = require_pyarrow()
        self.schema = parquet_schema(fmt, header)
        self._kinds = column_kinds(fmt)
        # dictionary encoding where it pays (a few distinct values: the statuses, the counts);
        # on the other numbers it would cost more than the rest of the writing, for no gain
        coded = [c for c, kind in self._kinds.items() if kind in ("string", "int") and c != "point"]
        self._writer = pq.ParquetWriter(stream, self.schema, compression="zstd", use_dictionary=coded)
        self._pending: list[Any] = []
        self._count = 0

    def write(self, chunk: ChunkColumns) -> None:
        """Add a chunk's rows (:func:`chunk_columns`)."""
        if chunk.n == 0:
            return
        self._pending.append(self._batch(chunk))
        self._count += chunk.n
        if self._count >= self.row_group:
            self._flush()

    def _batch(self, chunk: ChunkColumns) -> Any:
        if chunk.batch is not None:  # made with the chunk
            return chunk.batch
        return parquet_batch(self.schema, self._kinds, chunk)

    def _flush(self) -> None:
        if self._pending:
            self._writer.write_table(self._pa.Table.from_batches(self._pending, schema=self.schema), row_group_size=self._count)
        self._pending, self._count = [], 0

    def close(self, notes: Iterable[str] = ()) -> None:
        """Write what is pending and the footer, with ``notes`` (:data:`PARQUET_NOTES`)."""
        self._flush()
        self._writer.add_key_value_metadata({PARQUET_NOTES: orjson.dumps(list(notes)).decode()})
        self._writer.close()

    def abandon(self) -> None:
        """Drop the file unfinished (an error: its stream is discarded), writing no footer."""
        self._pending = []
        self._writer.is_open = False  # its finaliser would otherwise write the footer


def parquet_batch(schema: Any, kinds: Mapping[str, str], chunk: ChunkColumns) -> Any:
    """The rows of ``chunk`` as an Arrow record batch of ``schema`` (:func:`parquet_schema`),
    each column of its :func:`column_kinds` ``kinds``: null where the CSV's cell is empty."""
    pa, _ = require_pyarrow()
    arrays = []
    for field in schema:
        v = chunk.values[field.name]
        kind = kinds[field.name]
        if kind == "list":
            offsets, values, valid = v
            arrays.append(
                pa.ListArray.from_arrays(pa.array(offsets, pa.int32()), pa.array(values, pa.float64()), mask=pa.array(~valid))
            )
        elif kind == "string":
            arrays.append(pa.array(v, pa.string()))
        else:
            null = np.isnan(v)
            data = v.astype(np.int64) if kind == "int" and not null.any() else v
            if kind == "int" and null.any():
                data = np.where(null, 0, v).astype(np.int64)
            arrays.append(pa.array(data, field.type, mask=null if null.any() else None))
    return pa.RecordBatch.from_arrays(arrays, schema=schema)


def header_dict(sweep: Sweep) -> dict[str, Any]:
    """The head of a JSON sweep: what was swept, with the file's units (``length_unit`` only
    where the file names one, as ``manip analyze`` writes it)."""
    from ..result import unit_key

    head = {
        "format": SWEEP_FORMAT,
        "name": sweep.mech.name,
        "file": sweep.loaded.file,
        "planar": sweep.mech.planar,
        "angle_unit": sweep.mech.angle_unit,
        **unit_key(sweep.mech.length_unit),
        **_swept(sweep),
        "held": list(sweep.held),
        "solved": list(sweep.solved),
        "tol": sweep.tol,
    }
    if sweep.objects.varied:  # a task-space sweep: the object's components it solved (the others fixed)
        head["object_solved"] = list(sweep.objects.solved)
    return head



def _swept(sweep: Sweep) -> dict[str, Any]:
    """What the head says was swept: the grid (``vary``), or the listed configurations
    (``listed``: the points file, its joints, its number of rows); and ``task`` where the
    indices are projected."""
    points = getattr(sweep, "listed", None)
    task = getattr(sweep, "task", "all")
    out: dict[str, Any] = {} if task == "all" else {"task": task}
    if points is not None:
        return {"listed": {"file": points.file, "joints": list(points.columns), "rows": len(points.values)}, **out}
    return {"vary": [{"joint": v.joint, "start": v.start, "stop": v.stop, "n": v.n} for v in sweep.vary], **out}


SWEEP_FORMATS = ("csv", "json", "jsonl")
"""The text formats of a sweep (:func:`sweep_text`); ``parquet`` is binary (:class:`ParquetRows`)."""


def sweep_text(format: str, sweep: Sweep, lines: Iterable[str]) -> Iterator[str]:
    """The text of a sweep in ``format`` (``csv``: a header and a row per point; ``jsonl``: an
    object per point; ``json``: one object, the sweep's header with its points), piece by piece.

    ``lines`` are the rows of :meth:`Sweep.lines`, made with kind ``csv`` for ``csv`` and
    ``json`` otherwise.
    """
    return sweep_pieces(format, sweep, ([line] for line in lines))


class ChunkText(NamedTuple):
    """A chunk's rows as one text (:meth:`Sweep.chunk_rows` with ``joined``): its ``n`` lines
    each followed by ``sep`` (CSV, JSON lines: a newline) or joined by it (the JSON document's
    ``,`` and a newline), made where the chunk was evaluated (in a worker with ``--jobs``), so
    that this process only writes it."""

    n: int
    text: str
    sep: str

    @classmethod
    def of(cls, lines: list[str], sep: str) -> ChunkText:
        if sep == "\n":
            return cls(len(lines), "\n".join(lines) + "\n" if lines else "", sep)
        return cls(len(lines), sep.join(lines), sep)

    def lines(self) -> list[str]:
        """The rows, as :func:`chunk_lines` made them."""
        if not self.n:
            return []
        return self.text.split(self.sep)[: self.n]


def text_separator(format: str) -> str:
    """What follows or joins the rows of a chunk in ``format`` (:class:`ChunkText`)."""
    return ",\n" if format == "json" else "\n"


def sweep_pieces(format: str, sweep: Sweep, chunks: Iterable[list[str] | ChunkText]) -> Iterator[str]:
    """The text of :func:`sweep_text`, one piece per chunk of rows (:meth:`Sweep.chunk_rows`),
    so that a chunk is one write: the same characters, in fewer pieces. A chunk is a list of
    lines, or a :class:`ChunkText` of ``format``'s :func:`text_separator`."""
    if format not in SWEEP_FORMATS:
        raise ValueError(f"unknown sweep format {format!r}")
    if format == "csv":
        from ..output import csv_line

        yield csv_line(columns(row_format(sweep))) + "\n"
    elif format == "json":
        from ..result import dumps

        head = dumps(header_dict(sweep), indent=None)
        yield head[:-1] + ', "points": [\n'
    first = True
    for lines in chunks:
        if isinstance(lines, ChunkText):
            if not lines.n:
                continue
            yield ("" if first or format != "json" else ",\n") + lines.text
            first = False
            continue
        if not lines:
            continue
        if format == "json":
            yield ("" if first else ",\n") + ",\n".join(lines)
        else:
            yield "\n".join(lines) + "\n"
        first = False
    if format == "json":
        yield "\n]}\n"



# --- the reader ---------------------------------------------------------------------------------

STATUSES = ("ok", "unreachable", "no_convergence", "other_mode", "beyond_limits")
SWEEP_STATS = ("min", "max", "isotropy", "volume", "zero", "infinite", "radius_translation", "radius_rotation", "unbounded")


@dataclass(frozen=True)
class SweepFile:
    """A sweep as ``manip sweep`` writes it, in any of its formats, as rows of the CSV's columns.

    ``rows`` map each column (``point``, the joints, ``status``, ``residual``, ``object.x``, ...,
    ``<index>.<stat>``) to a cell: a string as read from a CSV file, or a number or ``None``
    (empty) from JSON or Parquet, whose ``<index>.eigenvalues`` are joined by ``;`` as in the CSV.
    ``format`` is ``csv``, ``json``, ``jsonl`` or ``parquet``; ``header`` the JSON document's
    fields other than its points (``name``, ``file``, ``vary``, ...), or a Parquet file's
    (:data:`PARQUET_HEADER`, with ``notes``); empty for the other formats.
    """

    rows: list[dict[str, Any]]
    format: str
    header: dict[str, Any]

    @property
    def name(self) -> str | None:
        """The mechanism's name, where the file holds it (the JSON document's header)."""
        name = self.header.get("name")
        return name if isinstance(name, str) and name.strip() else None

    @property
    def length_unit(self) -> str | None:
        """The mechanism's length unit, where the file holds it (the JSON document's header)."""
        unit = self.header.get("length_unit")
        return unit if isinstance(unit, str) and unit.strip() else None


def _unreadable(message: str) -> Exception:
    """The error of a sweep that cannot be read (:class:`~manipcli.figure.PlotError`: the reader
    serves the maps of a sweep; imported here, so that writing a sweep does not load it)."""
    from ..figure import PlotError

    return PlotError(message)


def read_sweep(source: str | os.PathLike[str] | IO[str] | IO[bytes], *, name: str | None = None) -> SweepFile:
    """A sweep written by ``manip sweep``, CSV (``--format csv``), a JSON document (``json``),
    JSON lines (``jsonl``) or Parquet (``parquet``, with pyarrow), told apart by the content (the
    file's name may end in anything).

    ``source`` is a path or an open file (text, or binary); ``name`` names it in messages (default: the path).
    Raises :class:`~manipcli.figure.PlotError` for a file that cannot be read or is no sweep.
    """
    if name is not None:
        where = name
    elif isinstance(source, (str, os.PathLike)):
        where = os.fspath(source)  # a Path's .name would be its last component only
    else:
        where = str(getattr(source, "name", "<stream>"))
    try:
        if isinstance(source, (str, os.PathLike)):
            with open(source, "rb") as raw:
                binary = raw.read(len(PARQUET_MAGIC))
                if binary == PARQUET_MAGIC:
                    binary += raw.read()
            if binary.startswith(PARQUET_MAGIC):
                return _read_parquet(binary, where)
            with open(source, encoding="utf-8", newline="") as fh:  # text: read once, as text
                data: str | bytes = fh.read()
        else:
            data = source.read()
        if isinstance(data, bytes):
            if data.startswith(PARQUET_MAGIC):
                return _read_parquet(data, where)
            data = data.decode("utf-8")
        text = data
    except OSError as exc:
        raise _unreadable(f"{where}: cannot read the sweep: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise _unreadable(f"{where}: not a sweep of manip sweep: not UTF-8 text ({exc.reason})") from None
    text = text.removeprefix("\ufeff")
    sweep = _read_json(text, where) if text.lstrip().startswith("{") else _read_csv(text, where)
    header = list(sweep.rows[0]) if sweep.rows else []
    for column in ("point", "status"):
        if sweep.rows and column not in header:
            raise _unreadable(f"{where}: not a sweep of manip sweep (no {column!r} column)")
    return sweep


PARQUET_MAGIC = b"PAR1"
"""The first bytes of a Parquet file (and its last)."""


def _read_parquet(data: bytes, where: str) -> SweepFile:
    """A Parquet sweep (:class:`ParquetRows`) as rows of the CSV's columns: numbers, ``None``
    where null, each ``eigenvalues`` list joined by ``;`` as in the CSV, and its header from the
    key-value metadata (:data:`PARQUET_HEADER`, with the notes under ``notes``)."""
    from ..errors import ManipError

    try:
        pa, pq = require_pyarrow("reading a Parquet sweep")
    except ManipError as exc:
        raise _unreadable(f"{where}: {exc}") from None
    try:
        parquet = pq.ParquetFile(pa.BufferReader(data))
        table = parquet.read()
        meta = parquet.metadata.metadata or {}
    except (pa.ArrowException, OSError, ValueError) as exc:
        raise _unreadable(f"{where}: not a Parquet file of a sweep ({exc})") from None
    header: dict[str, Any] = {}
    for key, name in ((PARQUET_HEADER, None), (PARQUET_NOTES, "notes")):
        text = meta.get(key.encode())
        if text is None:
            continue
        try:
            value = orjson.loads(text)
        except orjson.JSONDecodeError:
            raise _unreadable(f"{where}: the Parquet metadata {key!r} is not JSON") from None
        if name is None and isinstance(value, dict):
            header |= value
        elif name is not None:
            header[name] = value
    names = table.column_names
    for column in ("point", "status"):
        if column not in names:
            raise _unreadable(f"{where}: not a sweep of manip sweep (no {column!r} column)")
    cells = []
    for name in names:
        values = table.column(name).to_pylist()
        if pa.types.is_list(table.schema.field(name).type):
            values = [None if v is None else ";".join(repr(float(x)) for x in v) for v in values]
        cells.append(values)
    rows = [dict(zip(names, row, strict=True)) for row in zip(*cells, strict=True)]
    return SweepFile(rows, "parquet", header)


def _read_csv(text: str, where: str) -> SweepFile:
    import io

    try:
        reader = csv.DictReader(io.StringIO(text, newline=""))
        rows = list(reader)
        header = reader.fieldnames or []
    except csv.Error as exc:
        raise _unreadable(f"{where}: not a CSV file ({exc})") from None
    for column in ("point", "status"):
        if column not in header:
            raise _unreadable(f"{where}: not a sweep of manip sweep (no {column!r} column)")
    return SweepFile(rows, "csv", {})


def _read_json(text: str, where: str) -> SweepFile:
    """A JSON document ``{"format": "manipcli.sweep/1", ..., "points": [...]}`` or JSON lines,
    one point per line."""
    import orjson

    first, _, _ = text.lstrip().partition("\n")
    try:
        head = orjson.loads(first)
    except orjson.JSONDecodeError:
        head = None
    if isinstance(head, dict) and "points" not in head:  # JSON lines: every line an object
        points: list[Any] = []
        for number, line in enumerate(text.splitlines(), start=1):
            if not line.strip():
                continue
            try:
                points.append(orjson.loads(line))
            except orjson.JSONDecodeError as exc:
                raise _unreadable(f"{where}: line {number}: not a JSON object of a sweep ({exc})") from None
        header: dict[str, Any] = {}
        fmt = "jsonl"
    else:
        try:
            doc = orjson.loads(text)
        except orjson.JSONDecodeError as exc:
            raise _unreadable(f"{where}: not a JSON document of a sweep ({exc})") from None
        if not isinstance(doc, dict) or not isinstance(doc.get("points"), list):
            raise _unreadable(f"{where}: not a sweep of manip sweep (no list of 'points')")
        points = doc["points"]
        header = {k: v for k, v in doc.items() if k != "points"}
        fmt = "json"
    rows = []
    for k, point in enumerate(points):
        if not isinstance(point, dict):
            raise _unreadable(f"{where}: point {k}: not a JSON object of a sweep")
        for key in ("point", "status"):
            if key not in point:
                raise _unreadable(f"{where}: point {k}: not a sweep of manip sweep (no {key!r})")
        rows.append(_flat_point(point))
    _fill_columns(rows)
    return SweepFile(rows, fmt, header)


_OBJECT = ("object.x", "object.y", "object.z")


def _flat_point(point: Mapping[str, Any]) -> dict[str, Any]:
    """One JSON point of a sweep as a row of the CSV's columns (see :class:`SweepFile`)."""
    row: dict[str, Any] = {"point": point["point"]}
    joints = point.get("joints")
    if isinstance(joints, Mapping):
        row |= {str(k): v for k, v in joints.items()}
    row["status"] = point["status"]
    row["residual"] = point.get("residual")
    place = point.get("object")
    if isinstance(place, list):
        row |= dict(zip(_OBJECT, place, strict=False))
    else:
        row |= dict.fromkeys(_OBJECT[:2])
    if "margin" in point:
        row["margin"] = point["margin"]
    for group in ("mobility", "statics"):
        values = point.get(group)
        if isinstance(values, Mapping):
            row |= {f"{group}.{k}": v for k, v in values.items()}
    indices = point.get("indices")
    if isinstance(indices, Mapping):
        for ix, stats in indices.items():
            if not isinstance(stats, Mapping):
                continue
            for stat, v in stats.items():
                if v == "inf":  # strict JSON's infinite statistic (docs/sweeps.md)
                    v = math.inf
                elif isinstance(v, list):
                    v = ";".join(repr(float(x)) if isinstance(x, (int, float)) else str(x) for x in v)
                row[f"{ix}.{stat}"] = v
    for name in POLYTOPES:  # a capacity polytope's measures, where the file gives its limits
        measures = point.get(name)
        if isinstance(measures, Mapping):
            row |= {f"{name}.{k}": math.inf if v == "inf" else v for k, v in measures.items()}
    return row


def _fill_columns(rows: list[dict[str, Any]]) -> None:
    """Give every row the columns of all (in their first order, the joints before ``status``),
    empty where a row has none: the points that did not close have no analysis in JSON."""
    joints: dict[str, None] = {}
    rest: dict[str, None] = {}
    for row in rows:
        keys = list(row)
        i = keys.index("status")
        joints |= dict.fromkeys(keys[1:i])
        rest |= dict.fromkeys(keys[i + 1 :])
    # the head as in the CSV; a spatial sweep's points that closed give the third coordinate
    head = ["residual", *(c for c in _OBJECT if c in rest)]
    order = ["point", *joints, "status", *head, *(c for c in rest if c not in head)]
    for k, row in enumerate(rows):
        rows[k] = {c: row.get(c) for c in order}



def column_problem(header: list[str], value: str, x: str | None, y: str | None, where: str) -> tuple[str, str, str] | None:
    """Whether ``value``, ``x`` and ``y`` name columns of a sweep (``header``: its columns, as
    :func:`read_sweep` gives them for every format; ``where``: the sweep's name in messages):
    ``None``, or the option at fault (``--value``, ``--x``, ``--y``), what it said, and why."""
    joints = header[header.index("point") + 1 : header.index("status")]
    if value not in header or value == "point" or value in joints:
        stats = [c for c in header if "." in c and c.rsplit(".", 1)[1] in SWEEP_STATS]
        return "--value", value, f"no such column in {where}; choose one of: {', '.join(stats) or 'none'}"
    for flag, name in (("--x", x), ("--y", y)):
        if name is not None and name not in joints:
            return flag, name, f"not a joint of {where} (joints: {', '.join(joints)})"
    return None
