"""One chunk of a sweep's closed points, evaluated: assembled once, analysed on the stacked
pipeline, the directions lost at singular points counted, the capacity polytopes measured.

:class:`ChunkEvaluator` is small and picklable, so that the command (:meth:`Sweep.lines
<manipcli.sweep.Sweep.lines>`), its worker processes with ``--jobs`` and
:func:`manipcli.sweep_grid` evaluate a chunk with the same code: :meth:`ChunkEvaluator.analyse`
for the arrays, :meth:`ChunkEvaluator.lines` for the rows of the command.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..analysis import Layout, StackedAnalysis, analyze_stack
from ..assembly import constraint_at, structural_pattern
from ..compliance import Compliance, ComplianceInputs
from ..friction import SweepClosure
from ..kinematics import Structure
from ..model import WeightMatrices
from .polytopes import PolytopeMeasures, measured_polytopes
from .rows import ChunkText, RowFormat, Rows, chunk_lines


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
    #: the compliance's inputs, where the file gives some stiffness (its columns: docs/compliance.md)
    compliance: ComplianceInputs | None = None
    #: friction and closure (manipcli.friction): measured at every point when some contact has friction data
    friction: SweepClosure | None = None
    #: The task coordinates the indices and the polytopes are projected onto (``--task``; ``all``: none).
    task: str = "all"

    def compliances(self, Q: np.ndarray, P: np.ndarray, R: np.ndarray | None = None) -> list[Compliance] | None:
        """The compliance of each closed point (joint variables ``Q``, reference points ``P``,
        object orientations ``R`` relative to the file's, which carry the frames of sticking
        contacts), the frames and assemblies of all of them stacked
        (:meth:`~manipcli.compliance.ComplianceInputs.at_points`); None without :attr:`compliance`."""
        if self.compliance is None:
            return None
        return self.compliance.at_points(self.structure, Q, P, R) if len(Q) else []

    def analyse(
        self, Q: np.ndarray, P: np.ndarray, R: np.ndarray | None = None
    ) -> tuple[StackedAnalysis, PolytopeMeasures | None]:
        """The stacked analysis (no principal directions) of closed points (joint variables
        ``Q``, reference points ``P``), its lost directions marked
        (:func:`manipcli.singular.mark_lost`), and, where there are :attr:`limits`, the
        measures of their capacity polytopes (:func:`~manipcli.sweep.polytopes.measured_polytopes`);
        the matrices are assembled once for both. ``R``: the object's orientations relative to
        the file's, which carry the frames of sticking contacts (:func:`constraint_at`)."""
        from ..singular import mark_lost

        J_a, J_p, G, offset = constraint_at(self.structure, Q, P, R)
        if self.task != "all":  # the indices projected (manipcli.taskproj); no lost directions counted
            from ..taskproj import projected_stack

            stacked = projected_stack(J_a, J_p, G, self.layout, self.weights, offset=offset, tol=self.tol, task=self.task)
        else:
            stacked = analyze_stack(
                J_a, J_p, G, self.layout, self.weights, offset=offset, tol=self.tol, directions=False,
                pattern=structural_pattern(self.structure),
            )
            mark_lost(stacked, self.structure, self.layout, self.weights, self.tol, Q, P, self.generic)
        measures = None
        if self.limits:
            measures = measured_polytopes(self.layout, self.limits, J_a, J_p, G, P - offset, P, tol=self.tol, task=self.task)
        if self.friction is not None:
            measures = self._with_closure(measures, Q, P, R, J_a, J_p, G, offset)
        return stacked, measures

    def _with_closure(self, measures: PolytopeMeasures | None, Q, P, R, J_a, J_p, G, offset) -> PolytopeMeasures:
        """The closure's measures (:data:`manipcli.registry.CLOSURE_MEASURES`) beside the
        polytopes', under the key ``closure``; the normals of the sticking contacts carried by
        the object's orientations ``R`` (as :func:`constraint_at` carries them)."""
        from ..analysis import moved_reference
        from ..kinematics import Frames
        from ..pointwise import Chains

        assert self.friction is not None
        frames = Frames([], *Chains(self.structure).frames(Q))
        if R is not None:
            from ..closure import carried_frames

            idx, Z, X = carried_frames(self.structure, R)
            if idx:
                frames.z[:, idx], frames.x[:, idx] = Z, X
        _, move = moved_reference(offset, self.layout.planar)
        values = self.friction.measures(self.layout.planar, self.layout.n_force_rows, frames.z, frames.points,
                                        J_a, J_p, move @ G, P, tol=self.tol)
        if measures is None:
            measures = PolytopeMeasures({}, [[] for _ in range(len(Q))])
        return PolytopeMeasures({**measures.values, "closure": values}, measures.notes)

    def lines(self, kind: str, fmt: RowFormat, rows: Rows, Q: np.ndarray, P: np.ndarray, R: np.ndarray | None = None) -> list[str]:
        """A chunk's rows, ``csv`` or ``json`` (:func:`~manipcli.sweep.rows.chunk_lines`):
        ``rows`` what is known of every point of the chunk, ``Q``, ``P`` its closed points'."""
        stacked = measures = None
        if len(Q):
            stacked, measures = self.analyse(Q, P, R)
        return chunk_lines(kind, fmt, rows, stacked, measures, compliance=self.compliances(Q, P, R))

    def text(
        self, kind: str, sep: str, fmt: RowFormat, rows: Rows, Q: np.ndarray, P: np.ndarray, R: np.ndarray | None = None
    ) -> ChunkText:
        """The rows of :meth:`lines` as one text, each followed by (or joined by) ``sep``
        (:class:`~manipcli.sweep.rows.ChunkText`)."""
        return ChunkText.of(self.lines(kind, fmt, rows, Q, P, R), sep)

    def warm_up(self, points: int) -> None:
        """Analyse ``points`` copies of the file's configuration and drop the result: a worker
        process's first chunk is much slower than the others (its memory is first touched
        then), so each worker does this once when it starts (:func:`~manipcli.sweep.start_workers`),
        while this process is still closing the grid. The indices only, neither the
        polytopes nor friction (a few milliseconds a point)."""
        import warnings

        from ..analysis import one_blas_thread

        plain = replace(self, limits={}, friction=None, compliance=None)
        n = max(1, int(points))
        Q = np.broadcast_to(self.structure.q0, (n, len(self.structure.q0))).copy()
        P = np.broadcast_to(self.structure.p0, (n, 3)).copy()
        with warnings.catch_warnings(), np.errstate(all="ignore"), one_blas_thread():
            warnings.simplefilter("ignore")
            plain.analyse(Q, P)
