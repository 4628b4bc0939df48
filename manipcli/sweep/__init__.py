"""Sweeps: a grid over some joints, closed by continuation, analysed in stacks, streamed out.

Grid points are closed in breadth-first layers from the grid point nearest the file's
configuration, each point starting from an already closed neighbour
(:mod:`~manipcli.sweep.continuation`). Closed points are then assembled and analysed in chunks,
in grid order, on the stacked pipeline (:func:`manipcli.assembly.constraint`,
:func:`manipcli.analysis.analyze_stack`) by one evaluator (:mod:`~manipcli.sweep.chunk`), and
each row is written as soon as its chunk is done, so memory stays bounded by the chunk size.
With ``--polytopes`` and actuator limits in the file, the capacity polytopes of each closed
point are measured too (:mod:`~manipcli.sweep.polytopes`): a chunk's small zonotopes together,
the others one point at a time. One writer, :func:`~manipcli.sweep.rows.chunk_lines`, turns a
chunk's stacked results into rows of every format, and the reader of those rows is beside it.

The parts, one concept each:

- :mod:`~manipcli.sweep.grid`: the varied joints (:class:`Vary`), their values, and the checks of
  the joints to vary, hold and solve;
- :mod:`~manipcli.sweep.continuation`: the closure of the grid;
- :mod:`~manipcli.sweep.chunk`: the evaluation of a chunk (:class:`ChunkEvaluator`);
- :mod:`~manipcli.sweep.polytopes`: the capacity polytopes' measures of a chunk;
- :mod:`~manipcli.sweep.statistics`: an index's statistics (:func:`summaries`);
- :mod:`~manipcli.sweep.rows`: the row format, its writer and its reader;
- :mod:`~manipcli.sweep.workers`: the worker processes of ``--jobs``;
- :mod:`~manipcli.sweep.run`: :class:`Sweep`, which puts them together.
"""

from __future__ import annotations

import numpy as np  # noqa: F401 - the name the examples of __test__ use

from .chunk import ChunkEvaluator
from .continuation import Continuation, close_block
from .grid import (
    EXACT_AXIS_POINTS,
    MAX_POINTS,
    MAX_VALUE,
    JointChoice,
    Vary,
    VaryError,
    check_grid,
    choose_joints,
    grid_axis,
    grid_points,
    varied_indices,
    vary_list,
)
from .polytopes import (
    POLYTOPE_MEASURES,
    PolytopeMeasures,
    measured_polytopes,
    polytope_measures,
)
from .rows import (
    ANALYSED,
    STATUS_BEYOND_LIMITS,
    STATUSES,
    SWEEP_FORMAT,
    SWEEP_FORMATS,
    SWEEP_STATS,
    Point,
    PointInfo,
    RowFormat,
    Rows,
    SweepFile,
    chunk_lines,
    column_problem,
    columns,
    header_dict,
    number_cells,
    read_sweep,
    row_format,
    sweep_pieces,
    sweep_text,
)
from .rows import _polytope_cells as _polytope_cells
from .rows import _summary_blocks as _summary_blocks
from .rows import _summary_values as _summary_values
from .run import Sweep
from .statistics import INFINITE_TEXT, SUMMARY, summaries, summary_json, summary_text
from .workers import MAX_JOBS, PARENT_POLL, start_workers, usable_cpus, worker_count

__all__ = [
    "ANALYSED",
    "EXACT_AXIS_POINTS",
    "INFINITE_TEXT",
    "MAX_JOBS",
    "MAX_POINTS",
    "MAX_VALUE",
    "PARENT_POLL",
    "POLYTOPE_MEASURES",
    "STATUSES",
    "STATUS_BEYOND_LIMITS",
    "SUMMARY",
    "SWEEP_FORMAT",
    "SWEEP_FORMATS",
    "SWEEP_STATS",
    "ChunkEvaluator",
    "Continuation",
    "JointChoice",
    "Point",
    "PointInfo",
    "PolytopeMeasures",
    "RowFormat",
    "Rows",
    "Sweep",
    "SweepFile",
    "Vary",
    "VaryError",
    "check_grid",
    "choose_joints",
    "chunk_lines",
    "close_block",
    "column_problem",
    "columns",
    "grid_axis",
    "grid_points",
    "header_dict",
    "measured_polytopes",
    "number_cells",
    "polytope_measures",
    "read_sweep",
    "row_format",
    "start_workers",
    "summaries",
    "sweep_pieces",
    "sweep_text",
    "summary_json",
    "summary_text",
    "usable_cpus",
    "varied_indices",
    "vary_list",
    "worker_count",
]

#: The examples of the parts' docstrings, found by ``doctest`` from the package itself (which
#: runs them with the package's names, ``np`` among them).
__test__ = {"grid_axis": grid_axis, "summaries": summaries}
