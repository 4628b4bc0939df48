"""A sweep ready to run: the grid and the joints checked, closed by continuation, its chunks
evaluated (in worker processes with ``--jobs``) and streamed out as rows in grid order."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from typing import Any

import numpy as np
import orjson

from ..analysis import DEFAULT_TOL, Layout, StackedAnalysis
from ..assembly import assemble, constraint_at
from ..closure import STATUS_OK, STICKING, State
from ..errors import AnalysisError
from ..loader import Loaded
from ..result import POLYTOPES, missing_limits_reason, polytope_limits
from .chunk import ChunkEvaluator
from .continuation import Continuation
from .grid import Vary, VaryError, check_grid, choose_joints, motions, varied_indices
from .rows import (
    ANALYSED,
    STATUS_BEYOND_LIMITS,
    ChunkColumns,
    ChunkText,
    Point,
    RowFormat,
    Rows,
    chunk_columns,
    columns,
    header_dict,
    row_format,
)
from .task import fit_fixed, is_object, object_choice, object_rows


class Sweep:
    """A grid over ``vary`` for a loaded mechanism, ready to run.

    The actuated joints that ``vary`` does not name are held at the file's values, unless
    ``solve`` names them: the closure solves the passive joints, the actuated joints of
    ``solve`` and the object's pose (docs/sweeps.md, "What is held").

    Raises :class:`~manipcli.errors.AnalysisError` when a joint is unknown or repeated, when
    more joints are varied than the mechanism's mobility allows or they cannot be varied
    independently, when the joints held (varied, and actuated not solved) cannot all be held
    (:class:`VaryError`, naming ``solve_option``), or when a contact is not bilateral.
    """


    #: Gauss-Newton iterations per point, seed steps, points closed together: those of the
    #: closure (:class:`~manipcli.sweep.continuation.Continuation`).
    layer_iterations = Continuation.layer_iterations
    seed_step = Continuation.seed_step
    seed_steps = Continuation.seed_steps
    block = Continuation.block

    #: Points analysed per chunk (stacked; the rows are written a chunk at a time) ...
    chunk_points = 2048
    #: ... and where the rows carry capacity polytopes, measured a point at a time (a few
    #: milliseconds each): smaller chunks share them out among the workers of ``--jobs``.
    polytope_chunk_points = 256

    def __init__(
        self,
        loaded: Loaded,
        vary: list[Vary],
        *,
        tol: float = DEFAULT_TOL,
        chunk: int | None = None,
        independence_tol: float = 1e-8,
        solve: Iterable[str] = (),
        solve_option: str = "solve",
        polytopes: bool = False,
        points: Any = None,
        task: str = "all",
    ):
        """``chunk``: points per chunk (default :attr:`chunk_points`, or
        :attr:`polytope_chunk_points` where the rows carry polytopes);
        ``independence_tol``: the held joints' rows of the motions at the file's
        configuration (an orthonormal basis) must have singular values above it;
        ``solve``: actuated joints solved by the closure instead of held; ``solve_option``:
        how the messages name that choice (``--solve`` on the command line);
        ``polytopes``: measure the capacity polytopes of the file's limits at every point;
        ``points``: listed configurations (:class:`~manipcli.sweep.points.Points`) swept
        instead of a grid (``vary`` is then ignored: the listed joints are the varied ones);
        ``task``: the task coordinates the indices are projected onto (:mod:`manipcli.taskproj`;
        ``all``: none), and the polytopes (:func:`manipcli.polytope.task_polytope`, as
        ``manip analyze --task``)."""
        from ..taskproj import free_coordinates

        try:
            free_coordinates(True, task)
        except ValueError as exc:
            raise AnalysisError(str(exc)) from None
        #: The task coordinates the indices are projected onto (``all``: none).
        self.task = task
        if points is not None:
            vary = points.vary()
        #: The listed configurations swept instead of a grid (``--points``), or None.
        self.listed = points
        try:
            check_grid(vary)
        except ValueError as exc:
            raise AnalysisError(str(exc)) from None
        self.loaded = loaded
        self.mech = loaded.mechanism
        self.vary = vary
        #: What a run found that a user should hear of (a target that cannot be reached).
        self.notes: list[str] = []
        self.tol = tol
        #: The actuator limits ``(lower, upper)`` of each capacity polytope that every row
        #: carries, when they are asked for: those whose limit every actuated joint has (as
        #: :attr:`Result.polytopes`).
        self.limits: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        for name, limits in polytope_limits(self.mech).items() if polytopes else ():
            if not isinstance(limits, list):
                self.limits[name] = limits
            else:  # the limits of the kind missing on some joints, or on all: say so
                self.notes.append(f"{missing_limits_reason(POLYTOPES[name], limits)}: the rows have no {name} columns")
        if chunk is None:
            chunk = self.polytope_chunk_points if self.limits else self.chunk_points
        self.chunk = chunk
        self.structure = loaded.kinematics.structure
        self.asm = assemble(loaded.kinematics)
        self.layout = Layout.of(self.asm)
        self.weights = self.mech.weight_matrices()
        names = self.structure.joint_names
        solve = [solve] if isinstance(solve, str) else list(solve)
        #: The object's components varied and solved (a task-space sweep, :mod:`.task`).
        self.objects = object_choice(vary, solve, self.mech.planar, solve_option)
        joint_axes = [a for a, v in enumerate(vary) if not is_object(v.joint)]
        try:
            self.idx: list[int] = varied_indices(names, [vary[a] for a in joint_axes])
        except VaryError as exc:
            raise VaryError(str(exc), None if exc.vary is None else joint_axes[exc.vary]) from None
        base, N, dof = motions(self.asm, self.weights, tol)
        #: The mobility and statics dimensions at the file's configuration (their keys are the
        #: rows' columns).
        self.base = base
        from ..singular import generic_dimensions

        #: The number of eigenvalues of each index at a regular configuration next to the
        #: file's (:func:`manipcli.singular.generic_dimensions`): a point with fewer lost some.
        self.generic = generic_dimensions(
            self.structure, self.layout, self.weights, tol, self.structure.q0, self.structure.p0
        )
        joint_vary = [vary[a] for a in joint_axes]
        joint_solve = [name for name in solve if not is_object(name)]
        if self.objects.varied:  # the object's pose fixes the joints: every one not varied is solved
            self.objects = fit_fixed(
                vary, self.idx, N, object_rows(base, self.asm, self.mech.planar), self.objects, dof,
                self.mech.planar, independence_tol,
            )
            rest = [n for n in names if self.structure.actuated[names.index(n)] and n not in {v.joint for v in joint_vary}]
            joint_solve += [n for n in rest if n not in joint_solve]  # the ones named are checked as ever
        choice = choose_joints(
            self.structure, joint_vary, self.idx, N, dof,
            solve=joint_solve, option=solve_option, independence_tol=independence_tol,
        )
        #: The actuated joints solved by the closure (``solve``), file order.
        self.solved = choice.solved
        #: The actuated joints held at the file's values (not varied, not solved), file order.
        self.held = choice.held
        self.scale = np.ones(len(vary))
        self.scale[joint_axes] = [self.mech.angle_scale if not self.structure.prismatic[j] else 1.0 for j in self.idx]
        n_trans = 2 if self.mech.planar else 3
        for a, c in self.objects.axes:
            if c >= n_trans:
                self.scale[a] = self.mech.angle_scale
        #: The closure of the grid (it adds its notes to :attr:`notes`).
        if points is not None:
            from .points import PointsContinuation

            self.continuation: Continuation = PointsContinuation(
                self.structure, points, self.idx, choice.free, self.asm.length_scale, self.scale, self.notes,
                objects=self.objects.axes, free_object=self.objects.free if self.objects.varied else None,
            )
        else:
            self.continuation = Continuation(
                self.structure, vary, self.idx, choice.free, self.asm.length_scale, self.scale, self.notes,
                objects=self.objects.axes, free_object=self.objects.free if self.objects.varied else None,
            )
        self.closure = self.continuation.closure
        #: Whether a contact's frame is carried by the object (a sticking contact): the rows'
        #: analysis then needs the object's orientation at each point.
        self.carries = any(c.type in STICKING for c in self.structure.contacts)
        #: The file's assembly mode (the sign of the closure Jacobian's determinant; 0: unknown).
        self.mode = self.continuation.mode
        self.shape = self.continuation.shape
        #: Each axis's values as ``--vary`` spaces them (file units, :attr:`Vary.values`).
        self.axis_values = self.continuation.axis_values
        self.size = self.continuation.size
        #: The evaluation of a chunk, the same in this process and in the workers.
        # friction and closure (manipcli.friction): measured at every point when some contact has friction data
        from ..friction import sweep_closure
        from ..result import actuator_limits

        torque = actuator_limits(self.mech, "torque_limit")
        friction = sweep_closure(self.mech, loaded.kinematics, self.asm, None if isinstance(torque, list) else torque)
        self.evaluator = ChunkEvaluator(
            self.structure, self.layout, self.weights, tol, self.limits, self.generic,
            compliance=_compliance(self.mech, self.asm, tol), friction=friction, task=task,
        )

    # --- closure ------------------------------------------------------------------------------

    def grid_values(self, flat: np.ndarray) -> np.ndarray:
        """Varied joint variables (radians / lengths) of flat grid indices, shape (k, n_vary)."""
        return self.continuation.grid_values(flat)

    def grid_file_values(self, flat: np.ndarray) -> np.ndarray:
        """Varied joint values of flat grid indices as ``--vary`` gives them (the file's units)."""
        return self.continuation.grid_file_values(flat)

    def close(
        self, progress: Callable[[int], None] | None = None, executor: Any = None, settled: Any = None
    ) -> tuple[State, np.ndarray, np.ndarray]:
        """Close every grid point by continuation (:meth:`Continuation.close
        <manipcli.sweep.continuation.Continuation.close>`); returns the states, residuals and
        statuses. With an ``executor`` (a process pool), the blocks of each large layer take
        their first iterations in parallel, and ``settled(state, residual, status)`` is told when more points
        are closed for good (those ``ok`` then)."""
        return self.continuation.close(progress, executor, settled)

    def beyond_limits(self, joints: np.ndarray, status: np.ndarray) -> np.ndarray:
        """``status`` with :data:`STATUS_BEYOND_LIMITS` at the closed points (``ok``) where a
        joint value (``joints``, (k, q) in the file's units) lies outside its ``position_limit``."""
        limited = {j.name: j.position_limit for _, _, j in self.mech.joints if j.position_limit is not None}
        out = np.asarray(status).copy()
        if not limited:
            return out
        names = self.structure.joint_names
        lower = np.array([limited.get(n, (-np.inf, np.inf))[0] for n in names])
        upper = np.array([limited.get(n, (-np.inf, np.inf))[1] for n in names])
        slack = 1e-12 * np.maximum(1.0, np.maximum(np.abs(np.where(np.isfinite(lower), lower, 0)), np.abs(np.where(np.isfinite(upper), upper, 0))))
        with np.errstate(invalid="ignore"):
            outside = ((joints < lower - slack) | (joints > upper + slack)).any(axis=1)
        out[(out == STATUS_OK) & outside] = STATUS_BEYOND_LIMITS
        return out


    # --- analysis ---------------------------------------------------------------------------------

    def constraint_of(
        self, Q: np.ndarray, P: np.ndarray, R: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """:func:`constraint_at` of this sweep's mechanism."""
        return constraint_at(self.structure, Q, P, R)

    def analyze_points(self, Q: np.ndarray, P: np.ndarray, R: np.ndarray | None = None) -> StackedAnalysis:
        """The stacked analysis of closed configurations (no principal directions), as a chunk's
        (:meth:`ChunkEvaluator.analyse <manipcli.sweep.chunk.ChunkEvaluator.analyse>`)."""
        return self.evaluator.analyse(Q, P, R)[0]

    def watched(self, chunks: Iterable[Any], kind: str) -> Iterator[Any]:
        """The chunks of rows of :meth:`chunk_rows` (``csv``, ``json`` or ``parquet``), passed
        on as they are; where they carry polytopes, the closed points at which one was not
        computed (empty cells) are counted, and :attr:`notes` then says so, once per polytope."""
        if not self.limits:
            yield from chunks
            return
        names = list(self.limits)
        missed: dict[str, list[Any]] = {name: [0, None, ""] for name in names}  # count, first point, its reason
        cols = columns(row_format(self))
        status, volume = cols.index("status"), {name: cols.index(f"{name}.volume") for name in names}
        for chunk in chunks:
            yield chunk
            if kind == "parquet":
                ok = chunk.values["status"] == STATUS_OK
                for name in names:
                    for point in chunk.values["point"][ok & np.isnan(chunk.values[f"{name}.volume"])].tolist():
                        _count(missed[name], int(point), "")
                continue
            for line in chunk.lines() if isinstance(chunk, ChunkText) else chunk:
                if kind == "csv":
                    cells = line.split(",")
                    if cells[status] == STATUS_OK:
                        for name in names:
                            if cells[volume[name]] == "":
                                _count(missed[name], int(cells[0]), "")
                elif '"warnings"' in line:
                    row = orjson.loads(line)
                    for said in row.get("warnings", []):
                        for name in names:
                            if said.startswith(f"{name}: not computed: "):
                                _count(missed[name], row["point"], said.removeprefix(f"{name}: not computed: "))
        for name, (count, first, reason) in missed.items():
            if count:
                why = f": {reason}" if reason else "; the rows of --format jsonl say why"
                self.notes.append(
                    f"{name} not computed at {count} closed point{'s' if count > 1 else ''}, its cells left "
                    f"empty (the first, point {first}{why})"
                )

    def _chunks(
        self, progress: Callable[[int], None] | None, executor: Any = None
    ) -> Iterator[tuple[Rows, np.ndarray, np.ndarray, np.ndarray | None]]:
        """Close the grid, then yield per chunk: what is known of its points, and the closed ones'
        joint variables, reference points and (where a sticking contact's frame turns with the
        object) object orientations."""
        state, residual, status = self.close(progress, executor)
        for start in range(0, self.size, self.chunk):
            yield self._chunk_at(start, state, residual, status)

    def _chunk_at(
        self, start: int, state: State, residual: np.ndarray, status: np.ndarray
    ) -> tuple[Rows, np.ndarray, np.ndarray, np.ndarray | None]:
        """The chunk from grid point ``start`` (:meth:`_chunks`), copied out of the closure's arrays."""
        unit = np.where(self.structure.prismatic, 1.0, self.mech.angle_scale)
        sl = slice(start, min(start + self.chunk, self.size))
        ok = np.nonzero(status[sl] == STATUS_OK)[0] + start
        joints = state.Q[sl] / unit
        # the varied joints as the grid gives them, in the file's units: no round trip through
        # radians (20 deg would come back as 19.999999999999996)
        values = self.grid_file_values(np.arange(start, sl.stop))
        joints[:, self.idx] = values[:, self.continuation.joint_axes]
        rows = Rows(np.arange(start, sl.stop), joints, self.beyond_limits(joints, status[sl]), residual[sl].copy(), state.P[sl].copy())
        return rows, state.Q[ok], state.P[ok], state.R[ok] if self.carries else None

    def points(self, progress: Callable[[int], None] | None = None) -> Iterator[Point]:
        """Every grid point in grid order, with its analysis (``None`` where not closed)."""
        for rows, Q, P, R in self._chunks(progress):
            analysed = iter(self.evaluator.analyse(Q, P, R)[0] if len(Q) else [])
            for i in range(len(rows.point)):
                info = rows.info(i)
                analysis = next(analysed) if info.status in ANALYSED else None
                yield Point(info.index, info.joints, info.status, info.residual, info.object_point, analysis)

    def lines(
        self,
        kind: str,
        progress: Callable[[int], None] | None = None,
        executor: Any = None,
        analysed: Callable[[int], None] | None = None,
    ) -> Iterator[str]:
        """Every grid point as a text line (``csv`` or ``json``), in grid order: the lines of
        :meth:`chunk_rows`, one by one."""
        for chunk in self.chunk_rows(kind, progress, executor, analysed):
            yield from chunk

    def chunk_rows(
        self,
        kind: str,
        progress: Callable[[int], None] | None = None,
        executor: Any = None,
        analysed: Callable[[int], None] | None = None,
        joined: str | None = None,
    ) -> Iterator[Any]:
        """Every chunk of the grid's points, in grid order: its rows as text lines (``csv`` or
        ``json``, a list of str) or as columns (``parquet``, :class:`~manipcli.sweep.rows.ChunkColumns`).
        With ``joined`` (``csv`` or ``json``), the lines of a chunk come as one text, each
        followed or joined by ``joined`` (:class:`~manipcli.sweep.rows.ChunkText`): joined where
        the chunk is evaluated, in a worker with an ``executor``, so that this process only
        writes it.

        ``progress`` is told how many points each step of the closure closed, ``analysed`` how
        many rows each chunk gave, as they are made.

        With an ``executor`` (a process pool, e.g. :func:`start_workers`), chunks are analysed
        and formatted in parallel, a few ahead of the one being written. When the chunks are
        not all read (an error, an interruption: the generator is closed), those not started
        yet are cancelled.
        """
        fmt = row_format(self)
        pending: list[Any] = []
        window = 2 * max(1, getattr(executor, "_max_workers", 1))
        work: Callable[..., Any] = self.evaluator.lines
        args: tuple[Any, ...] = (kind, fmt)
        if kind == "parquet" and executor is not None:  # the record batch made in the worker too
            work, args = _chunk_batch, (self.evaluator, fmt, header_dict(self))
        elif kind == "parquet":
            work, args = _chunk_columns, (self.evaluator, fmt)
        elif joined is not None:
            work, args = self.evaluator.text, (kind, joined, fmt)

        def done(rows: Any) -> Any:
            if analysed:
                analysed(rows.n if isinstance(rows, (ChunkColumns, ChunkText)) else len(rows))
            return rows

        chunks = -(-self.size // self.chunk)
        sent = 0  # the chunks sent to the executor, in grid order

        def settled(state: State, residual: np.ndarray, status: np.ndarray) -> None:
            """While the grid is still closing: send the next chunks whose points are all closed
            for good, as many as the window takes (the workers would wait for the repair pass
            and the last blocks otherwise)."""
            nonlocal sent
            while len(pending) < window and sent < chunks:
                start = sent * self.chunk
                if not (status[start : start + self.chunk] == STATUS_OK).all():
                    return
                pending.append(executor.submit(work, *args, *self._chunk_at(start, state, residual, status)))
                sent += 1

        try:
            state, residual, status = self.close(progress, executor, settled if executor is not None else None)
            for k in range(sent, chunks):
                chunk = self._chunk_at(k * self.chunk, state, residual, status)
                if executor is None:
                    yield done(work(*args, *chunk))
                    continue
                pending.append(executor.submit(work, *args, *chunk))
                if len(pending) >= window:
                    yield done(pending.pop(0).result())
            while pending:
                yield done(pending.pop(0).result())
        finally:
            for fut in pending:
                fut.cancel()


def _chunk_columns(
    evaluator: ChunkEvaluator, fmt: RowFormat, rows: Rows, Q: np.ndarray, P: np.ndarray, R: np.ndarray | None = None
) -> ChunkColumns:
    """A chunk's rows as columns (:func:`~manipcli.sweep.rows.chunk_columns`), evaluated as
    :meth:`ChunkEvaluator.lines` evaluates them for the text formats (in a worker with ``--jobs``)."""
    stacked = measures = None
    if len(Q):
        stacked, measures = evaluator.analyse(Q, P, R)
    return chunk_columns(fmt, rows, stacked, measures, compliance=evaluator.compliances(Q, P, R))


def _chunk_batch(
    evaluator: ChunkEvaluator, fmt: RowFormat, header: dict[str, Any],
    rows: Rows, Q: np.ndarray, P: np.ndarray, R: np.ndarray | None = None,
) -> ChunkColumns:
    """:func:`_chunk_columns` with its Arrow record batch (:func:`~manipcli.sweep.rows.parquet_batch`
    of the sweep's schema, ``header`` its metadata), made in a worker so that the main process
    only writes it."""
    from .rows import column_kinds, parquet_batch, parquet_schema

    chunk = _chunk_columns(evaluator, fmt, rows, Q, P, R)
    batch = parquet_batch(parquet_schema(fmt, header), column_kinds(fmt), chunk)
    return ChunkColumns(chunk.n, chunk.values, batch)


def _compliance(mech: Any, asm: Any, tol: float) -> Any:
    """The compliance's inputs where the file gives some stiffness (its sweep columns), else None."""
    from ..compliance import ComplianceInputs, has_stiffness

    return ComplianceInputs.of(mech, asm, tol) if has_stiffness(mech) else None


def _count(missed: list[Any], point: int, reason: str) -> None:
    """Count a point at which a polytope was not computed (:meth:`Sweep.watched`)."""
    if not missed[0]:
        missed[1], missed[2] = point, reason
    missed[0] += 1
