"""Closure by continuation: every point of a grid closed from an already closed neighbour.

The grid point nearest the current configuration is reached from it in small steps
(:meth:`Continuation._seed`); a coarse lattice through it is closed in breadth-first layers, each
point from a closed lattice neighbour (:meth:`~Continuation._close_coarse`); the lattice is then
refined by midpoints until it is the whole grid (:meth:`~Continuation._refine`), and the points
left are tried again from their other closed neighbours (:meth:`~Continuation._repair`). A
point that lands on another assembly mode than the file's is marked so
(:meth:`~Continuation._keep_mode`). A sweep closes its grid with it, and
:meth:`manipcli.Configuration.at` moves one configuration with it (a grid of one point).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from ..analysis import one_blas_thread
from ..closure import (
    STATUS_OK,
    STATUS_OTHER_MODE,
    STATUS_UNREACHABLE,
    Closure,
    Solved,
    State,
    turned_toward,
)
from ..kinematics import Structure
from .grid import Vary
from .task import rotation


@dataclass
class _Grid:
    """The closure of a grid as it proceeds: the states, residuals and statuses of its points
    (status "" while not tried), and the varied joints' values at each (radians / lengths)."""

    state: State
    residual: np.ndarray
    status: np.ndarray
    values: np.ndarray
    pool: Any = None  # the process pool of a run with --jobs: the blocks of the large layers start in it
    #: told ``(state, residual, status)`` after each large layer is stored and before
    #: the repair pass: a point ``ok`` by then keeps its state (the repair tries the others only)
    settled: Callable[[State, np.ndarray, np.ndarray], None] | None = None

    def store(self, pts: np.ndarray, sol: Solved, rows: np.ndarray | None = None) -> None:
        """Keep the solution ``sol`` (its ``rows``, default all) for the grid points ``pts``."""
        r = slice(None) if rows is None else rows
        self.state.Q[pts], self.state.P[pts], self.state.R[pts] = sol.state.Q[r], sol.state.P[r], sol.state.R[r]
        self.residual[pts], self.status[pts] = sol.residual[r], sol.status[r]


def _closed_at(grid: _Grid, flat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``flat`` (-1: off the grid), and where it is a closed point."""
    ok = flat >= 0
    ok[ok] = grid.status[flat[ok]] == STATUS_OK
    return flat, ok

class Continuation:
    """The closure of the grid over ``vary`` (the joints ``idx`` of ``structure``) by
    continuation from the structure's configuration, the joints ``free`` solved (the passive
    ones and the actuated joints solved), the others held.

    ``length_scale``: the mechanism's characteristic length; ``scale``: per varied joint, the
    factor from the file's units to radians or lengths; ``notes``: where what a user should
    hear of is said (a target that cannot be reached).
    """

    #: Gauss-Newton iterations for a point started from closed neighbours (from their
    #: interpolation it needs 2 or 3; more means it is out of reach or on another branch).
    layer_iterations = 8

    def __init__(
        self,
        structure: Structure,
        vary: Sequence[Vary],
        idx: Sequence[int],
        free: np.ndarray,
        length_scale: float,
        scale: np.ndarray,
        notes: list[str] | None = None,
        objects: Sequence[tuple[int, int]] = (),
        free_object: np.ndarray | None = None,
    ):
        self.structure = structure
        self.vary = list(vary)
        self.idx = list(idx)
        self.length_scale = length_scale
        self.scale = scale
        self.notes: list[str] = [] if notes is None else notes
        # The axes of the grid: the varied joints (``idx``, in the order of ``vary``) and the
        # object's components (``objects``: (axis, component of manipcli.sweep.task.components)).
        taken = {a for a, _ in objects}
        self.joint_axes = [a for a in range(len(self.vary)) if a not in taken]
        self.planar = structure.planar
        n_trans = 2 if structure.planar else 3
        self._trans = [(a, c) for a, c in objects if c < n_trans]
        self._rot = [(a, 2 if structure.planar else c - 3) for a, c in objects if c >= n_trans]
        start = np.zeros(len(self.vary))
        length = np.zeros(len(self.vary), dtype=bool)
        turn = np.zeros(len(self.vary), dtype=bool)  # a revolute joint: its angle wraps
        start[self.joint_axes] = structure.q0[self.idx]
        length[self.joint_axes] = structure.prismatic[self.idx]
        turn[self.joint_axes] = ~structure.prismatic[self.idx]
        for a, c in self._trans:
            start[a], length[a] = structure.p0[c], True
        self._start, self._length, self._turn = start, length, turn
        self.closure = Closure(structure, free, length_scale=length_scale, free_object=free_object)
        #: Points closed together here: larger blocks where the closure's Jacobian is small
        #: (each operation of the closure is one over a block's points: the fewer blocks, the
        #: less Python per point), up to about 8 MB per array of Jacobians.
        size = max(1, len(self.closure.row_scale) * len(self.closure.col_scale))
        self.block = max(Continuation.block, min(4 * Continuation.block, 2**20 // size))
        #: The file's assembly mode (the sign of the closure Jacobian's determinant; 0: unknown).
        self.mode = int(self.closure.mode(self.closure.initial(structure.q0[None]))[0])
        self.shape = tuple(v.n for v in self.vary)
        #: Each axis's values as ``--vary`` spaces them (file units, :attr:`Vary.values`).
        self.axis_values = [v.values for v in self.vary]
        self.size = int(np.prod(self.shape)) if self.shape else 1

    def grid_values(self, flat: np.ndarray) -> np.ndarray:
        """Varied joint variables (radians / lengths) of flat grid indices, shape (k, n_vary)."""
        return self.grid_file_values(flat) * self.scale


    def grid_file_values(self, flat: np.ndarray) -> np.ndarray:
        """Varied joint values of flat grid indices as ``--vary`` gives them (the file's units)."""
        sub = np.unravel_index(flat, self.shape) if self.shape else ()
        cols = [self.axis_values[a][sub[a]] for a in range(len(self.vary))]
        return np.stack(cols, axis=1) if cols else np.zeros((len(flat), 0))

    def close(
        self, progress: Callable[[int], None] | None = None, executor: Any = None, settled: Any = None
    ) -> tuple[State, np.ndarray, np.ndarray]:
        """Close every grid point by continuation; returns the states, residuals and statuses
        (on one BLAS thread, as the analysis: the stacked solves are small). With an
        ``executor`` (a process pool), the blocks of each large layer take their first iterations in parallel,
        and ``settled`` (see :class:`_Grid`) is told of the points closed for good as they are,
        so that their analysis may start while the rest is closed."""
        if progress is None:
            with one_blas_thread():
                return self._close(None, executor, settled)
        told = [0]
        tell = progress

        def count(k: int) -> None:  # never past the grid's size: the repair pass re-tries points
            k = min(int(k), self.size - told[0])
            if k > 0:
                told[0] += k
                tell(k)

        with one_blas_thread():
            out = self._close(count, executor, settled)
        count(self.size - told[0])  # every point has its status now: the bar ends at its total
        return out

    def _close(
        self, progress: Callable[[int], None] | None, pool: Any = None, settled: Any = None
    ) -> tuple[State, np.ndarray, np.ndarray]:
        n = self.size
        q = len(self.structure.q0)
        grid = _Grid(
            State(np.zeros((n, q)), np.zeros((n, 3)), np.zeros((n, 3, 3))),
            np.full(n, np.inf),
            np.full(n, "", dtype=object),
            self.grid_values(np.arange(n)),
            pool,
            settled,
        )
        grid.state.Q[:, self.idx] = grid.values[:, self.joint_axes]  # a point never reached still shows its grid values
        grid.state.P[:] = self.structure.p0
        grid.state.R[:] = np.eye(3)
        self.place(grid.state, grid.values)
        seed, st, sol = self._seed(grid.values)
        grid.store(np.array([seed]), sol)
        if progress:
            progress(1)
        if grid.status[seed] != STATUS_OK:  # no closed point to continue from: none is reached
            grid.status[:] = grid.status[seed]
            if progress:
                progress(n - 1)
            return grid.state, grid.residual, grid.status
        # The coarse lattice: every `stride` grid steps from the seed along each axis, and the
        # ends of the axis.
        seed_sub = np.unravel_index(seed, self.shape) if self.shape else ()
        coords = []
        for a, size in enumerate(self.shape):
            c = self._coarse_stride(a)
            coords.append(np.array(sorted(set(range(int(seed_sub[a]) % c, size, c)) | {0, size - 1})))
        self._close_coarse(grid, seed, seed_sub, coords, progress)
        self._refine(grid, coords, progress)
        if grid.settled is not None:
            grid.settled(grid.state, grid.residual, grid.status)
        self._repair(grid)
        return grid.state, grid.residual, grid.status

    def _flat(self, coords: list[np.ndarray]) -> np.ndarray:
        """Flat indices (C order) of the grid points whose coordinates along each axis are in ``coords``."""
        mesh = np.meshgrid(*coords, indexing="ij")
        return np.ravel_multi_index(tuple(m.ravel() for m in mesh), self.shape)

    def _offset(self, flat: np.ndarray, axis: int, steps: np.ndarray | int) -> np.ndarray:
        """The grid points ``steps`` along ``axis`` from ``flat``; -1 where that is off the grid."""
        stride = math.prod(self.shape[axis + 1 :])
        at = (flat // stride) % self.shape[axis] + steps
        return np.where((at >= 0) & (at < self.shape[axis]), flat + steps * stride, -1)

    def _close_coarse(self, grid: _Grid, seed: int, seed_sub: tuple[Any, ...], coords: list[np.ndarray], progress) -> None:
        """Close the coarse lattice through the seed in breadth-first layers, each point from a
        closed lattice neighbour, extrapolated along the line from the neighbour's own source
        (the lattice point one step further back) where that closed too."""
        cshape = tuple(len(c) for c in coords)

        def fine(csub: tuple[int, ...]) -> int:
            return int(np.ravel_multi_index(tuple(int(coords[a][csub[a]]) for a in range(len(cshape))), self.shape))

        start = tuple(int(np.searchsorted(coords[a], seed_sub[a])) for a in range(len(cshape)))
        frontier = [start]
        seen = {start}
        while frontier:
            cand: dict[tuple[int, ...], tuple[int, int, float]] = {}
            for f in frontier:
                ff = fine(f)
                if grid.status[ff] != STATUS_OK:
                    continue
                for a in range(len(cshape)):
                    for sign in (-1, 1):
                        nb = f[:a] + (f[a] + sign,) + f[a + 1 :]
                        if not 0 <= nb[a] < cshape[a] or nb in seen or nb in cand:
                            continue
                        back = f[:a] + (f[a] - sign,) + f[a + 1 :]
                        far, weight = -1, 0.0
                        if 0 <= back[a] < cshape[a] and grid.status[fine(back)] == STATUS_OK:
                            far = fine(back)
                            weight = -abs(coords[a][nb[a]] - coords[a][f[a]]) / abs(coords[a][f[a]] - coords[a][back[a]])
                        cand[nb] = (ff, far, weight)
            if not cand:
                break
            pts = np.array([fine(c) for c in cand], dtype=int)
            starts = list(cand.values())
            near = np.array([v[0] for v in starts], dtype=int)
            behind = np.array([v[1] for v in starts], dtype=int)
            share = np.array([v[2] for v in starts], dtype=float)
            self._solve_layer(grid, pts, near, behind, share, progress)
            seen.update(cand)
            frontier = list(cand)

    def _refine(self, grid: _Grid, coords: list[np.ndarray], progress) -> None:
        """Refine the lattice, an axis at a time, by the midpoints of its gaps until it is the
        whole grid. Each added point lies between two lattice points along that axis and
        starts from their interpolation (a second-order predictor); at the edge of the grid,
        or where one of the two did not close, it is extrapolated from the two closed lattice
        points on one side."""
        coords = list(coords)
        while any(len(c) < size for c, size in zip(coords, self.shape, strict=True)):
            for a in range(len(self.shape)):
                c = coords[a]
                gap = np.diff(c)
                i = np.nonzero(gap > 1)[0]
                if not len(i):
                    continue
                mids = c[i] + gap[i] // 2
                sub = list(coords)
                sub[a] = mids
                pts = self._flat(sub)
                # per added point: its mid's index k among `mids`, the same for every point of a line
                k = np.broadcast_to(
                    np.arange(len(mids)).reshape([-1 if b == a else 1 for b in range(len(self.shape))]),
                    [len(x) for x in sub],
                ).ravel()
                m = mids[k]
                lo, hi = c[i[k]], c[i[k] + 1]
                lo2 = np.where(i[k] > 0, c[np.maximum(i[k] - 1, 0)], -1)
                hi2 = np.where(i[k] + 2 < len(c), c[np.minimum(i[k] + 2, len(c) - 1)], -1)

                step = math.prod(self.shape[a + 1 :])
                (f_lo, ok_lo), (f_hi, ok_hi), (f_lo2, ok_lo2), (f_hi2, ok_hi2) = (
                    _closed_at(grid, np.where(x >= 0, pts + (x - m) * step, -1)) for x in (lo, hi, lo2, hi2)
                )
                with np.errstate(divide="ignore", invalid="ignore"):
                    t_mid = (m - lo) / (hi - lo)
                    t_lo = -(m - lo) / (lo - lo2)
                    t_hi = -(hi - m) / (hi2 - hi)
                both, only_lo, only_hi = ok_lo & ok_hi, ok_lo & ~ok_hi, ok_hi & ~ok_lo
                near = np.select([ok_lo, ok_hi], [f_lo, f_hi], -1)
                far = np.select([both, only_lo & ok_lo2, only_hi & ok_hi2], [f_hi, f_lo2, f_hi2], -1)
                weight = np.select([both, only_lo & ok_lo2, only_hi & ok_hi2], [t_mid, t_lo, t_hi], 0.0)
                has = near >= 0
                self._solve_layer(grid, pts[has], near[has], far[has], weight[has], progress)
                if progress and (~has).any():
                    progress(int((~has).sum()))  # left to the repair pass
                coords[a] = np.sort(np.concatenate([c, mids]))  # mids lie strictly inside the gaps (np.union1d imports numpy.ma)

    def _repair(self, grid: _Grid) -> None:
        """Close the points left: a point that failed from one neighbour may close from another
        closed one (near the workspace boundary the first start can be poor), and a point that
        had no closed lattice neighbour is reached from the closed points around it. Each round
        tries every point not closed from one more closed grid neighbour, extrapolated along the
        line through it where the next point on that line closed too; a point fixed in one
        round serves its neighbours in the next. Each pair of neighbours is tried once, so the
        rounds end; the points never closed are out of reach. On a grid of one axis, a stretch
        where the chain does not close is crossed (see below)."""
        directions = [(a, sign) for a in range(len(self.shape)) for sign in (-1, 1)]
        line = sum(size > 1 for size in self.shape) == 1
        tried = np.zeros((self.size, len(directions)), dtype=bool)
        across = np.zeros(self.size, dtype=bool)
        while True:
            pending = np.nonzero(grid.status != STATUS_OK)[0]
            near = np.full(len(pending), -1)
            far = np.full(len(pending), -1)
            for d, (a, sign) in enumerate(directions):
                nb = self._offset(pending, a, sign)
                use = (near < 0) & (nb >= 0) & ~tried[pending, d]
                use[use] = grid.status[nb[use]] == STATUS_OK
                near[use] = nb[use]
                tried[pending[use], d] = True
                beyond = self._offset(nb[use], a, sign)
                beyond[beyond >= 0] = np.where(grid.status[beyond[beyond >= 0]] == STATUS_OK, beyond[beyond >= 0], -1)
                far[use] = beyond
            has = near >= 0
            if not has.any() and line:
                # Across a gap of a line: a point never tried starts from the last iterate of a
                # neighbour that failed (the chain may close again past a stretch where it
                # opens); it counts only if it lands on the file's mode. On a grid of more
                # axes, the closed points around such a stretch reach past it.
                for a, sign in directions:
                    nb = self._offset(pending, a, sign)
                    use = (near < 0) & (nb >= 0) & (grid.status[pending] == "") & ~across[pending]
                    use[use] = ~np.isin(grid.status[nb[use]], (STATUS_OK, ""))
                    near[use] = nb[use]
                across[pending[near >= 0]] = True
                has = near >= 0
            if not has.any():
                break
            pts = pending[has]
            sol = self._solve_near(grid, pts, near[has], far[has], np.full(len(pts), -1.0))
            fixed = np.nonzero(sol.status == STATUS_OK)[0]
            grid.store(pts[fixed], sol, fixed)
            failed = np.nonzero(sol.status != STATUS_OK)[0]
            untried = grid.status[pts[failed]] == ""
            grid.store(pts[failed[untried]], sol, failed[untried])  # tried now: keep why it failed
        grid.status[grid.status == ""] = STATUS_UNREACHABLE


    #: The seed is reached from the file's configuration in steps of this size (radians, or
    #: lengths in units of the mechanism's length) ...
    seed_step = 0.05
    #: ... and in at most this many steps: a prismatic target further than
    #: ``seed_step * seed_steps`` lengths away is approached in longer steps, or not reached.
    seed_steps = 200

    def _seed(self, values: np.ndarray) -> tuple[int, State, Solved]:
        """Close the grid point nearest the file's configuration, by continuation from it.

        A revolute joint turns the short way to an angle equivalent to its target (at most half
        a turn), so the work is bounded whatever the target; the last step puts it at the
        target itself. A step that does not close stops the continuation: the point is then
        out of reach from the file's configuration, and :attr:`notes` says so.
        """
        q0 = self._start
        unit = np.where(self._length, self.length_scale, 1.0)
        with np.errstate(over="ignore", invalid="ignore"):
            distance = np.abs((values - q0) / unit)
        distance = np.where(self._turn, np.abs(_wrapped(values - q0)), distance)
        seed = int(np.argmin(np.linalg.norm(distance, axis=1)))
        target = values[seed]
        span = target - q0
        span = np.where(self._turn, _wrapped(span), span)
        steps = int(np.clip(np.ceil(np.abs(span / unit).max(initial=0) / self.seed_step), 1, self.seed_steps))
        stops = [q0 + span * (k / steps) for k in range(1, steps + 1)]
        if np.any(span != target - q0):  # a revolute joint went to an equivalent angle
            stops.append(target)
        st = self.closure.initial(self.structure.q0[None])
        sol = None
        for stop in stops:
            self.place(st, np.asarray(stop)[None])
            sol = self.closure.solve(st)
            st = sol.state
            if sol.status[0] != STATUS_OK:
                shown = ", ".join(
                    f"{v.joint} = {target[a] / self.scale[a]:g}" for a, v in enumerate(self.vary)
                )
                self.notes.append(
                    f"the grid point nearest the file's configuration ({shown}) cannot be reached from "
                    "it by a continuous motion of the varied joints; no point of the grid was closed"
                )
                break
        assert sol is not None
        if sol.status[0] == STATUS_OK:
            self._keep_mode(sol)
            if sol.status[0] == STATUS_OTHER_MODE:
                self.notes.append(
                    "the continuation from the file's configuration reached the nearest grid point only on "
                    "another assembly mode; no point of the grid was closed on the file's"
                )
        return seed, st, sol


    def _coarse_stride(self, axis: int) -> int:
        """Grid steps between coarse points along an axis: the largest power of two that is at
        most about 0.1 rad (or 0.1 of the characteristic length), 1 when the grid itself is
        that coarse."""
        v = self.vary[axis]
        if v.n < 3:
            return 1
        unit = self.length_scale if self._length[axis] else 1.0
        step = abs(v.stop - v.start) / (v.n - 1) * abs(self.scale[axis]) / unit
        if not step > 0:
            return 1
        stride = 1
        while stride * 2 * step <= 0.1 and stride * 2 < v.n:
            stride *= 2
        return stride

    #: Iterations of each block of a layer of several blocks before the points still iterating
    #: are gathered from every block (points started between closed neighbours close in 2 or 3).
    first_iterations = 3

    #: Points closed together at least (bounds the memory of the stacked solve, and is the
    #: step of the progress bar); each continuation's :attr:`block` may be larger.
    block = 2048

    def _solve_layer(self, grid: _Grid, pts, near, far, weight, progress=None) -> None:
        """Close the points ``pts`` from the closed points ``near`` (see :meth:`_solve_near`),
        a block at a time, the blocks in the worker processes when there are some (the points
        of a layer are independent); store the results, and tell ``progress`` after each block.

        With workers, the blocks of a layer of several are started and take their first
        iterations there (:meth:`_solve_layer_in`); the blocks, every stack solved, and so the
        numbers, are the same either way."""
        blocks = [slice(a, a + self.block) for a in range(0, len(pts), self.block)]
        pool = grid.pool if len(blocks) > 1 else None
        if pool is not None:
            self._solve_layer_in(pool, grid, blocks, pts, near, far, weight, progress)
            return
        starts = [self._starts(grid, pts[sl], near[sl], far[sl], weight[sl]) for sl in blocks]
        if len(blocks) == 1:
            (init, source), = starts
            self._stored(grid, pts, close_block(self.closure, init, self.layer_iterations), source, progress)
            return
        # Several blocks: each is closed for its first iterations, then the points of every
        # block still iterating are closed together, and so are the second attempts
        # (close_block): the few points that converge slowly cost their iterations once a layer,
        # not once a block.
        first = min(self.first_iterations, self.layer_iterations)
        sols = [open_block(self.closure, init, first) for init, _ in starts]
        self._layer_rest(grid, blocks, pts, sols, [source for _, source in starts], first, progress)

    def _solve_layer_in(self, pool: Any, grid: _Grid, blocks: list[slice], pts, near, far, weight, progress) -> None:
        """:meth:`_solve_layer` with worker processes: each block is sent as soon as its closed
        neighbours are picked out, its starts worked out and its first iterations run in the
        worker (:func:`start_and_open_block`), so that the workers are not kept waiting for this
        process; the rest is this process's, as without workers (:meth:`_layer_rest`). The
        blocks and every step are the same either way, and so are the numbers (a point's step
        may depend on how many points of its stack are still iterating: LAPACK's solve below
        ``closure._ENTRYWISE_POINTS``, so the stacks must be the same, not only the points)."""
        sent: list[tuple[State | None, Any]] = []
        placing = _Placing(self)
        keep = self.mode == 0  # the sources that _keep_mode reads
        first = min(self.first_iterations, self.layer_iterations)
        for sl in blocks:
            source, two, other = self._neighbours(grid, near[sl], far[sl])
            args = (placing, self.closure, source, two, other, weight[sl][two], grid.values[pts[sl]], first)
            sent.append((source if keep else None, pool.submit(start_and_open_block, *args)))
        sols = [future.result() for _, future in sent]
        self._layer_rest(grid, blocks, pts, sols, [source for source, _ in sent], first, progress)

    def _layer_rest(self, grid: _Grid, blocks: list[slice], pts, sols: list[Solved], sources: list[State | None],
                    first: int, progress) -> None:
        """A layer of several blocks after each block's ``first`` iterations (``sols``): the
        points still iterating in every block closed together, then the second attempts
        together; each block's points on another mode marked (from ``sources``) and stored."""
        rows = []
        for sl, sol in zip(blocks, sols, strict=True):
            assert sol.open is not None
            rows.append(np.nonzero(sol.open)[0])
            if progress:
                progress(len(pts[sl]) - len(rows[-1]))
        left = sum(len(at) for at in rows)
        if self.layer_iterations > first:
            _go_on(self.closure, sols, rows, self.layer_iterations - first)
        _second_attempt(self.closure, sols)
        for sl, sol, source in zip(blocks, sols, sources, strict=True):
            self._keep_mode(sol, source)
            grid.store(pts[sl], sol)
        if progress and left:
            progress(left)
        if grid.settled is not None:
            grid.settled(grid.state, grid.residual, grid.status)

    def _stored(self, grid: _Grid, pts, sol: Solved, source: State | None, progress) -> None:
        """Keep a block's solution (its points on another mode marked) and tell ``progress``."""
        self._keep_mode(sol, source)
        grid.store(pts, sol)
        if progress:
            progress(len(pts))

    def _neighbours(self, grid: _Grid, near, far) -> tuple[State, np.ndarray, State | None]:
        """The closed points ``near`` that points start from, where ``far`` is a closed point
        (-1: none), and those closed points ``far`` (:meth:`_starts`)."""
        source = grid.state.take(near)
        two = np.nonzero(far >= 0)[0]
        return source, two, grid.state.take(far[two]) if len(two) else None

    def _starts(self, grid: _Grid, pts, near, far, weight) -> tuple[State, State | None]:
        """Where the points ``pts`` start, and the closed points ``near`` they start from (None
        where the file's assembly mode is known: :meth:`_keep_mode` then reads no source): each
        is ``near`` moved by ``weight`` times the way to ``far`` where ``far`` is a closed point
        (-1: none), an interpolation (0.5) or a linear extrapolation (-0.5) of the closed
        configurations, with the varied joints at the point's values."""
        source, two, other = self._neighbours(grid, near, far)
        keep = self.mode == 0
        init = self._started(source, two, other, weight[two], np.take(grid.values, pts, axis=0), copy=keep)
        return init, source if keep else None

    def _started(self, source: State, two: np.ndarray, other: State | None, w: np.ndarray, values: np.ndarray,
                 copy: bool = True) -> State:
        """The starts of :meth:`_starts` from the closed points ``source`` (changed in place
        unless ``copy``), those of rows ``two`` moved by ``w`` times the way to ``other``, the
        grid's ``values`` put in."""
        init = State(source.Q.copy(), source.P.copy(), source.R.copy()) if copy else source
        if len(two):
            assert other is not None
            # (the rows picked out once, with np.take: the same entries as indexing, copied faster)
            Q2, P2, R2 = (np.take(x, two, axis=0) for x in (init.Q, init.P, init.R))
            init.Q[two] = Q2 + w[:, None] * (other.Q - Q2)
            init.P[two] = P2 + w[:, None] * (other.P - P2)
            init.R[two] = turned_toward(R2, other.R, w, self.planar)
        self.place(init, values)
        return init

    def place(self, st: State, values: np.ndarray) -> None:
        """Put the grid's values (k, n_vary; radians / lengths) into the states ``st`` (k
        points): the varied joints, and the object's varied components (its held ones stay
        where the state has them: the file's)."""
        st.Q[:, self.idx] = values[:, self.joint_axes]
        for a, c in self._trans:
            st.P[:, c] = values[:, a]
        if self._rot:
            angles = np.zeros((3, len(values)))
            for a, which in self._rot:
                angles[which] = values[:, a]
            st.R[...] = rotation(angles[0], angles[1], angles[2])

    def _solve_near(self, grid: _Grid, pts, near, far, weight) -> Solved:
        """Close ``pts`` in this process from where :meth:`_starts` puts them (see
        :func:`close_block`), and mark those that land on another assembly mode."""
        init, source = self._starts(grid, pts, near, far, weight)
        sol = close_block(self.closure, init, self.layer_iterations)
        self._keep_mode(sol, source)
        return sol

    #: Where no determinant tells the mode: the largest motion of the object from the
    #: neighbour a point is closed from, in radians and in units of the mechanism's length; a
    #: larger one is taken for a jump to another assembly.
    max_jump = 0.5

    def _keep_mode(self, sol: Solved, source: State | None = None) -> None:
        """Mark the closed points of ``sol`` that lie on another assembly mode than the file's
        (the solver can jump to another branch near a singularity): where the closure's
        Jacobian is square, by the sign of its determinant, which changes only through a
        singularity; elsewhere, by a jump of the object of more than :attr:`max_jump` from the
        closed ``source`` it started from (near a singularity a point on the same branch can
        move further than that per grid step, so the determinant is preferred). The repair pass
        tries them again from their other neighbours."""
        ok = np.nonzero(sol.status == STATUS_OK)[0]
        if not len(ok):
            return
        other = np.zeros(len(ok), dtype=bool)
        if self.mode != 0:
            mode = sol.mode[ok]  # at the final state, from the solver's own last Jacobian
            other |= (mode != 0) & (mode != self.mode)
        elif source is not None:
            turn = np.swapaxes(source.R[ok], 1, 2) @ sol.state.R[ok]
            angle = np.arccos(np.clip((np.trace(turn, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0))
            shift = np.linalg.norm(sol.state.P[ok] - source.P[ok], axis=1) / self.length_scale
            other |= (angle > self.max_jump) | (shift > self.max_jump)
        sol.status[ok[other]] = STATUS_OTHER_MODE



class _Placing:
    """What :meth:`Continuation._started` needs of a continuation (its grid's joints and the
    object's components), small enough to go with each block to a worker process."""

    def __init__(self, of: Continuation):
        self.idx, self.joint_axes, self._trans, self._rot = of.idx, of.joint_axes, of._trans, of._rot
        self.planar = of.planar

    place = Continuation.place


def start_and_open_block(
    placing: _Placing, closure: Closure, source: State, two: np.ndarray, other: State | None,
    w: np.ndarray, values: np.ndarray, iterations: int,
) -> Solved:
    """A block of a large layer in a worker process: its starts (:meth:`Continuation._started`),
    then its first ``iterations`` (:func:`open_block`)."""
    # _Placing has what Continuation._started and Continuation.place read of a continuation
    init = Continuation._started(cast(Continuation, placing), source, two, other, w, values, copy=False)
    return open_block(closure, init, iterations)


def close_block(closure: Closure, init: State, iterations: int) -> Solved:
    """Close a block of points from their starts ``init``: at most ``iterations``, then a
    second, longer attempt for the points that converge slowly (near a singularity) or met the
    ``ok`` residual but not the tolerance; a point still far from closing is out of reach from
    there."""
    sol = closure.solve(init, max_iter=iterations)
    _second_attempt(closure, [sol])
    return sol


def open_block(closure: Closure, init: State, iterations: int) -> Solved:
    """The first ``iterations`` of a block (in a worker process with ``--jobs``); its points
    still iterating (``Solved.open``) go on with :func:`_go_on`."""
    return closure.solve(init, max_iter=iterations)


def _gathered(sols: list[Solved], rows: list[np.ndarray]) -> Solved:
    """The points ``rows[k]`` of each ``sols[k]``, as one stack."""
    parts = [sol.take(at) for sol, at in zip(sols, rows, strict=True)]
    cat = np.concatenate

    def joined(name: str) -> np.ndarray | None:
        got = [getattr(p, name) for p in parts]
        return None if any(g is None for g in got) else cat(got)

    return Solved(
        State(cat([p.state.Q for p in parts]), cat([p.state.P for p in parts]), cat([p.state.R for p in parts])),
        cat([p.residual for p in parts]), cat([p.status for p in parts]), cat([p.iterations for p in parts]), cat([p.mode for p in parts]),
        joined("damping"), joined("stalled"), joined("open"),
    )


def _scattered(sols: list[Solved], rows: list[np.ndarray], got: Solved) -> None:
    """Put the points of ``got`` (gathered by :func:`_gathered`) back."""
    start = 0
    for sol, at in zip(sols, rows, strict=True):
        sol.put(at, got.take(np.arange(start, start + len(at))))
        start += len(at)


def _go_on(closure: Closure, sols: list[Solved], rows: list[np.ndarray], iterations: int) -> None:
    """The points ``rows[k]`` of each ``sols[k]`` (still iterating) closed together, for
    ``iterations`` more, as if each solve had gone on."""
    if not sum(len(at) for at in rows):
        return
    carry = _gathered(sols, rows)
    _scattered(sols, rows, closure.solve(carry.state, max_iter=iterations, carry=carry))


def _second_attempt(closure: Closure, sols: list[Solved]) -> None:
    """The second, longer attempt of :func:`close_block` for the points of every ``sols[k]``
    that converge slowly, together (from where the first stopped, afresh)."""
    rows = [np.nonzero((sol.residual > closure.tol) & (sol.residual < 1e-6))[0] for sol in sols]
    if not sum(len(at) for at in rows):
        return
    again = _gathered(sols, rows)
    retry = closure.solve(again.state)
    retry.iterations = again.iterations  # the count of the first attempt, as before
    _scattered(sols, rows, retry)



def _wrapped(angle: np.ndarray) -> np.ndarray:
    """Angles brought into [-pi, pi] (those already there are returned as they are)."""
    return np.where(np.abs(angle) <= np.pi, angle, np.pi - np.mod(np.pi - angle, 2 * np.pi))

