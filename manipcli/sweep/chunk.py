"""One chunk of a sweep's closed points, evaluated: assembled once, analysed on the stacked
pipeline, the directions lost at singular points counted, the capacity polytopes measured.

:class:`ChunkEvaluator` is small and picklable, so that the command (:meth:`Sweep.lines
<manipcli.sweep.Sweep.lines>`), its worker processes with ``--jobs`` and
:func:`manipcli.sweep_grid` evaluate a chunk with the same code: :meth:`ChunkEvaluator.analyse`
for the arrays, :meth:`ChunkEvaluator.lines` for the rows of the command.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..analysis import Layout, StackedAnalysis, analyze_stack
from ..assembly import constraint_at
from ..kinematics import Structure
from ..model import WeightMatrices
from .polytopes import PolytopeMeasures, measured_polytopes
from .rows import RowFormat, Rows, chunk_lines


@dataclass(frozen=True)
class ChunkEvaluator:
    """What the evaluation of a chunk needs of its sweep (sent to each worker with a chunk).

    ``limits``: the actuator limits ``(lower, upper)`` of each capacity polytope to measure
    (none: no polytopes); ``generic``: the number of eigenvalues of each index at a regular
    configuration next to the file's (:func:`manipcli.singular.generic_dimensions`), against
    which the directions lost at a point are counted.
    """

    structure: Structure
    layout: Layout
    weights: WeightMatrices
    tol: float
    limits: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    generic: dict[str, int] = field(default_factory=dict)
    #: The task coordinates the indices are projected onto (``--task``; ``all``: none).
    task: str = "all"

    def analyse(self, Q: np.ndarray, P: np.ndarray) -> tuple[StackedAnalysis, PolytopeMeasures | None]:
        """The stacked analysis (no principal directions) of closed points (joint variables
        ``Q``, reference points ``P``), its lost directions marked
        (:func:`manipcli.singular.mark_lost`), and, where there are :attr:`limits`, the
        measures of their capacity polytopes (:func:`~manipcli.sweep.polytopes.measured_polytopes`);
        the matrices are assembled once for both."""
        from ..singular import mark_lost

        J_a, J_p, G, offset = constraint_at(self.structure, Q, P)
        if self.task != "all":  # the indices projected (manipcli.taskproj); no lost directions counted
            from ..taskproj import projected_stack

            stacked = projected_stack(J_a, J_p, G, self.layout, self.weights, offset=offset, tol=self.tol, task=self.task)
        else:
            stacked = analyze_stack(J_a, J_p, G, self.layout, self.weights, offset=offset, tol=self.tol, directions=False)
            mark_lost(stacked, self.structure, self.layout, self.weights, self.tol, Q, P, self.generic)
        measures = None
        if self.limits:
            measures = measured_polytopes(self.layout, self.limits, J_a, J_p, G, P - offset, P, tol=self.tol)
        return stacked, measures

    def lines(self, kind: str, fmt: RowFormat, rows: Rows, Q: np.ndarray, P: np.ndarray) -> list[str]:
        """A chunk's rows, ``csv`` or ``json`` (:func:`~manipcli.sweep.rows.chunk_lines`):
        ``rows`` what is known of every point of the chunk, ``Q``, ``P`` its closed points'."""
        stacked = measures = None
        if len(Q):
            stacked, measures = self.analyse(Q, P)
        return chunk_lines(kind, fmt, rows, stacked, measures)
