"""Sweeps: a grid over some joints, closed by continuation, analysed in stacks, streamed out.

Grid points are closed in breadth-first layers from the grid point nearest the file's
configuration, each point starting from an already closed neighbour. Closed points are then
analysed in chunks, in grid order, with :func:`manipcli.analysis.analyze_stack`, and each row
is written as soon as its chunk is done, so memory stays bounded by the chunk size.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from .analysis import DEFAULT_TOL, INDEX_NAMES, Analysis, Layout, analyze_assembly, analyze_stack
from .assembly import assemble
from .chains import Chains
from .closure import STATUS_OK, Closure, Solved, State
from .errors import AnalysisError
from .loader import Loaded

SWEEP_FORMAT = "manipcli.sweep/1"
_VARY = re.compile(r"^\s*([^=\s]+)\s*=\s*([^:]+):([^:]+):([^:]+)\s*$")


@dataclass(frozen=True)
class Vary:
    """One varied joint: ``n`` values from ``start`` to ``stop`` (file units: deg or rad)."""

    joint: str
    start: float
    stop: float
    n: int

    @classmethod
    def parse(cls, text: str) -> Vary:
        """``JOINT=START:STOP:N``, e.g. ``j1=0.2:0.9:50``."""
        m = _VARY.match(text)
        if not m:
            raise ValueError(f"{text!r} is not JOINT=START:STOP:N")
        joint, a, b, n = m.groups()
        try:
            start, stop = float(a), float(b)
        except ValueError:
            raise ValueError(f"{text!r}: START and STOP must be numbers") from None
        if not (math.isfinite(start) and math.isfinite(stop)):
            raise ValueError(f"{text!r}: START and STOP must be finite")
        try:
            count = int(n)
        except ValueError:
            raise ValueError(f"{text!r}: N must be a whole number") from None
        if count < 1:
            raise ValueError(f"{text!r}: N must be at least 1")
        return cls(joint, start, stop, count)

    @property
    def values(self) -> np.ndarray:
        return np.linspace(self.start, self.stop, self.n)


@dataclass
class Point:
    """One row of a sweep."""

    index: int
    joints: np.ndarray  # all joint variables, file units
    status: str
    residual: float
    object_point: np.ndarray  # (3,)
    analysis: Analysis | None


class Sweep:
    """A grid over ``vary`` for a loaded mechanism, ready to run.

    Raises :class:`~manipcli.errors.AnalysisError` when a joint is unknown or repeated, when
    more joints are varied than the mechanism's mobility allows or they cannot be varied
    independently, or when a contact is not bilateral.
    """

    #: Gauss-Newton iterations for a point started from a closed neighbour (it needs 3 or 4
    #: from a neighbour on the grid; more means it is out of reach or on another branch).
    layer_iterations = 20

    def __init__(self, loaded: Loaded, vary: list[Vary], *, tol: float = DEFAULT_TOL, chunk: int = 512):
        self.loaded = loaded
        self.mech = loaded.mechanism
        self.vary = vary
        self.tol = tol
        self.chunk = chunk
        self.chains = Chains.of(loaded)
        self.asm = assemble(loaded.kinematics, self.mech.planar)
        self.layout = Layout.of(self.asm)
        self.weights = {k: getattr(self.mech.weights, k) for k in ("Wu", "Wq", "Ww", "Wtau")}
        names = self.chains.joint_names
        self.idx = []
        for v in vary:
            if v.joint not in names:
                raise AnalysisError(f"--vary {v.joint}: no joint of that name (joints: {', '.join(names)})")
            if names.index(v.joint) in self.idx:
                raise AnalysisError(f"--vary {v.joint}: the joint is varied twice")
            self.idx.append(names.index(v.joint))
        base = analyze_assembly(self.asm, self.weights, tol=tol)
        self.base = base
        dof = base.mobility["dof"]
        N = base.bases["N"][: len(names)]  # joint rows of the motions (q_a first, then q_p)
        order = list(np.nonzero(self.chains.actuated)[0]) + list(np.nonzero(~self.chains.actuated)[0])
        rows = [order.index(j) for j in self.idx]
        if len(self.idx) > dof:
            raise AnalysisError(
                f"{len(self.idx)} joints varied, but the mechanism has {dof} degree(s) of freedom at the "
                "file's configuration: vary at most that many"
            )
        if len(self.idx) and np.linalg.matrix_rank(N[rows], tol=1e-8) < len(self.idx):
            raise AnalysisError(
                "the joints " + ", ".join(v.joint for v in vary) + " cannot be varied independently "
                "at the file's configuration (their motions are coupled by the closure)"
            )
        free = np.ones(len(names), dtype=bool)
        free[self.idx] = False
        self.closure = Closure(self.chains, free, length_scale=self.asm.length_scale)
        self.shape = tuple(v.n for v in vary)
        self.size = int(np.prod(self.shape)) if self.shape else 1
        self.scale = np.array([self.mech.angle_scale if not self.chains.prismatic[j] else 1.0 for j in self.idx])

    # --- closure ------------------------------------------------------------------------------

    def grid_values(self, flat: np.ndarray) -> np.ndarray:
        """Varied joint variables (radians / lengths) of flat grid indices, shape (k, n_vary)."""
        sub = np.unravel_index(flat, self.shape) if self.shape else ()
        cols = [self.vary[a].values[sub[a]] * self.scale[a] for a in range(len(self.vary))]
        return np.stack(cols, axis=1) if cols else np.zeros((len(flat), 0))

    def close(self, progress: Callable[[int], None] | None = None) -> tuple[State, np.ndarray, np.ndarray]:
        """Close every grid point by continuation; returns the states, residuals and statuses."""
        n = self.size
        q = len(self.chains.q0)
        Q = np.empty((n, q))
        P = np.empty((n, 3))
        R = np.empty((n, 3, 3))
        residual = np.full(n, np.inf)
        status = np.full(n, "", dtype=object)
        done = np.zeros(n, dtype=bool)

        # Seed: the grid point nearest the file's configuration, reached in small steps.
        target = self.chains.q0[self.idx]
        flat_all = np.arange(n)
        values = self.grid_values(flat_all)
        seed = int(np.argmin(np.linalg.norm((values - target) / np.maximum(np.abs(self.scale), 1e-300), axis=1)))
        st = self.closure.initial(self.chains.q0[None])
        span = values[seed] - target
        steps = max(1, int(np.ceil(np.abs(span / np.where(self.chains.prismatic[self.idx], self.asm.length_scale, 1.0)).max(initial=0) / 0.05)))
        for k in range(1, steps + 1):
            st.Q[0, self.idx] = target + span * (k / steps)
            sol = self.closure.solve(st)
            st = sol.state
        Q[seed], P[seed], R[seed] = st.Q[0], st.P[0], st.R[0]
        residual[seed], status[seed], done[seed] = sol.residual[0], sol.status[0], True
        if progress:
            progress(1)

        # Coarse to fine: close a coarse sub-grid (through the seed) in breadth-first layers,
        # each point starting from a closed coarse neighbour; then every other point at once,
        # from its nearest coarse point (a few grid steps away).
        seed_sub = np.unravel_index(seed, self.shape) if self.shape else ()
        coarse_axes = []
        for a, size in enumerate(self.shape):
            c = self._coarse_stride(a)
            coarse_axes.append(np.array(sorted(set(range(int(seed_sub[a]) % c, size, c)) | {0, size - 1})))
        cshape = tuple(len(ax) for ax in coarse_axes)

        def fine(cflat: np.ndarray) -> np.ndarray:
            sub = np.unravel_index(cflat, cshape)
            return np.ravel_multi_index(tuple(coarse_axes[a][sub[a]] for a in range(len(cshape))), self.shape)

        cseed = int(np.ravel_multi_index(tuple(int(np.searchsorted(coarse_axes[a], seed_sub[a])) for a in range(len(cshape))), cshape)) if cshape else 0
        frontier = [cseed]
        cdone = {cseed}
        while frontier:
            cand: dict[int, int] = {}
            for f in frontier:
                for nb in _grid_neighbours(f, cshape):
                    if nb in cdone:
                        continue
                    if nb not in cand or (status[fine(np.array([cand[nb]]))[0]] != STATUS_OK and status[fine(np.array([f]))[0]] == STATUS_OK):
                        cand[nb] = f
            if not cand:
                break
            cpts = np.fromiter(cand.keys(), dtype=int)
            pts = fine(cpts)
            src = fine(np.fromiter(cand.values(), dtype=int))
            self._solve_from(pts, src, values, Q, P, R, residual, status, done)
            cdone.update(cand.keys())
            if progress:
                progress(len(pts))
            frontier = list(cpts)
        rest = np.nonzero(~done)[0]
        if len(rest):
            sub = np.unravel_index(rest, self.shape)
            near = []
            for a in range(len(self.shape)):
                ax = coarse_axes[a]
                k = np.clip(np.searchsorted(ax, sub[a]), 1, len(ax) - 1) if len(ax) > 1 else np.zeros(len(rest), dtype=int)
                if len(ax) > 1:
                    k = np.where(np.abs(ax[k - 1] - sub[a]) <= np.abs(ax[k] - sub[a]), k - 1, k)
                near.append(ax[k])
            src = np.ravel_multi_index(tuple(near), self.shape)
            self._solve_from(rest, src, values, Q, P, R, residual, status, done)
            if progress:
                progress(len(rest))

        # Repair: a point that failed from one neighbour may close from another closed one
        # (near the workspace boundary the first start can be poor).
        tried: set[tuple[int, int]] = set()
        for _ in range(4):
            cand = {}
            for f in np.nonzero(status != STATUS_OK)[0]:
                for nb in self._neighbours(int(f)):
                    if status[nb] == STATUS_OK and (int(f), nb) not in tried:
                        cand[int(f)] = nb
                        tried.add((int(f), nb))
                        break
            if not cand:
                break
            pts = np.fromiter(cand.keys(), dtype=int)
            src = np.fromiter(cand.values(), dtype=int)
            sol = self._solve_near(pts, src, values, Q, P, R)
            fixed = sol.status == STATUS_OK
            good = pts[fixed]
            Q[good], P[good], R[good] = sol.state.Q[fixed], sol.state.P[fixed], sol.state.R[fixed]
            residual[good], status[good] = sol.residual[fixed], STATUS_OK
        return State(Q, P, R), residual, status

    def _neighbours(self, flat: int) -> Iterator[int]:
        return _grid_neighbours(flat, self.shape)

    def _coarse_stride(self, axis: int) -> int:
        """Grid steps between coarse points along an axis: about 0.1 rad (or 0.1 of the
        characteristic length), at most 8, 1 when the grid itself is that coarse."""
        v = self.vary[axis]
        if v.n < 3:
            return 1
        unit = self.asm.length_scale if self.chains.prismatic[self.idx[axis]] else 1.0
        step = abs(v.stop - v.start) / (v.n - 1) * abs(self.scale[axis]) / unit
        return int(min(8, max(1, np.floor(0.1 / step)))) if step > 0 else 1

    #: Points closed together at most (bounds the memory of the stacked solve).
    block = 8192

    def _solve_from(self, pts, src, values, Q, P, R, residual, status, done) -> None:
        """Close the points ``pts`` starting from the closed points ``src``; store the results."""
        if len(pts) > self.block:
            for a in range(0, len(pts), self.block):
                self._solve_from(pts[a : a + self.block], src[a : a + self.block], values, Q, P, R, residual, status, done)
            return
        sol = self._solve_near(pts, src, values, Q, P, R)
        Q[pts], P[pts], R[pts] = sol.state.Q, sol.state.P, sol.state.R
        residual[pts], status[pts], done[pts] = sol.residual, sol.status, True

    def _solve_near(self, pts, src, values, Q, P, R) -> Solved:
        """Close ``pts`` from the closed points ``src`` a few grid steps away: at most
        ``layer_iterations``, then a second, longer attempt for the points that converge slowly
        (near a singularity); a point still far from closing is out of reach from there."""
        init = State(Q[src].copy(), P[src].copy(), R[src].copy())
        init.Q[:, self.idx] = values[pts]
        sol = self.closure.solve(init, max_iter=self.layer_iterations)
        again = np.nonzero((sol.status != STATUS_OK) & (sol.residual < 1e-6))[0]
        if len(again):
            retry = self.closure.solve(sol.state.take(again))
            sol.state.Q[again], sol.state.P[again], sol.state.R[again] = retry.state.Q, retry.state.P, retry.state.R
            sol.residual[again], sol.status[again] = retry.residual, retry.status
        return sol

    # --- analysis -----------------------------------------------------------------------------

    def analyze_points(self, Q: np.ndarray, P: np.ndarray) -> list[Analysis]:
        """The batched analysis of closed configurations (no principal directions)."""
        J, G = self.chains.assemble(Q, P)
        act = self.chains.actuated
        return analyze_stack(
            J[:, :, act], J[:, :, ~act], G, self.layout, self.weights, tol=self.tol, directions=False
        )

    def _chunks(self, progress):
        """Close the grid, then yield per chunk: the infos of its points and the closed ones."""
        state, residual, status = self.close(progress)
        unit = np.where(self.chains.prismatic, 1.0, self.mech.angle_scale)
        for start in range(0, self.size, self.chunk):
            sl = np.arange(start, min(start + self.chunk, self.size))
            ok = sl[status[sl] == STATUS_OK]
            infos = [
                (int(i), state.Q[i] / unit, str(status[i]), float(residual[i]), state.P[i]) for i in sl
            ]
            yield infos, state.Q[ok], state.P[ok]

    def points(
        self, progress: Callable[[int], None] | None = None, analyze: Callable | None = None
    ) -> Iterator[Point]:
        """Every grid point in grid order, analysed chunk by chunk.

        ``analyze`` replaces the batched analysis of a chunk (``(Q, P) -> list[Analysis]``).
        """
        run = analyze or self.analyze_points
        for infos, Q, P in self._chunks(progress):
            analysed = iter(run(Q, P) if len(Q) else [])
            for i, q, st, res, obj in infos:
                yield Point(i, q, st, res, obj, next(analysed) if st == STATUS_OK else None)

    def lines(self, kind: str, progress: Callable[[int], None] | None = None, executor: Any = None) -> Iterator[str]:
        """Every grid point as a text line (``csv`` or ``json``), in grid order.

        With an ``executor`` (a process pool), chunks are analysed and formatted in parallel,
        a few ahead of the one being written.
        """
        fmt = row_format(self)
        if executor is None:
            act = self.chains.actuated
            for infos, Q, P in self._chunks(progress):
                if kind == "csv":
                    J, G = self.chains.assemble(Q, P) if len(Q) else (None, None)
                    groups = (
                        analyze_stack(J[:, :, act], J[:, :, ~act], G, self.layout, self.weights, tol=self.tol, compact=True)
                        if len(Q)
                        else []
                    )
                    yield from csv_chunk(fmt, infos, groups)
                    continue
                analysed = iter(self.analyze_points(Q, P) if len(Q) else [])
                pts = [Point(i, q, st, res, obj, next(analysed) if st == STATUS_OK else None) for i, q, st, res, obj in infos]
                yield from format_points(kind, fmt, pts)
            return
        act = self.chains.actuated
        pending = []
        window = 2 * max(1, getattr(executor, "_max_workers", 1))
        for infos, Q, P in self._chunks(progress):
            if len(Q):
                J, G = self.chains.assemble(Q, P)
            else:
                J, G = np.zeros((0, self.asm.t, len(act))), np.zeros((0, self.asm.d, self.asm.t))
            pending.append(
                executor.submit(
                    analyse_and_format, kind, fmt, self.layout, self.weights, self.tol, J[:, :, act], J[:, :, ~act], G, infos
                )
            )
            if len(pending) >= window:
                yield from pending.pop(0).result()
        for fut in pending:
            yield from fut.result()


# --- rows ---------------------------------------------------------------------------------------


def summary(eigenvalues: np.ndarray | list[float]) -> dict[str, float | None]:
    """Scalar summaries over the finite non-zero eigenvalues: min, max, isotropy (min/max) and
    volume (product of the semi-axes sqrt(lambda), proportional to the ellipsoid's volume)."""
    values = eigenvalues.tolist() if isinstance(eigenvalues, np.ndarray) else eigenvalues
    nz = [v for v in values if v > 0]
    if not nz:
        return {"min": None, "max": None, "isotropy": None, "volume": None}
    lo, hi = min(nz), max(nz)
    return {"min": lo, "max": hi, "isotropy": lo / hi, "volume": math.sqrt(math.prod(nz))}


@dataclass(frozen=True)
class RowFormat:
    """What formatting a row needs to know (small, so that worker processes receive it cheaply)."""

    joint_names: list[str]
    planar: bool
    mobility_keys: list[str]
    statics_keys: list[str]


def row_format(sweep: Sweep) -> RowFormat:
    return RowFormat(
        list(sweep.chains.joint_names), sweep.mech.planar, list(sweep.base.mobility), list(sweep.base.statics)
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
        cols += [f"{name}.{k}" for k in ("min", "max", "isotropy", "volume", "zero", "infinite", "eigenvalues")]
    return cols


def point_dict(fmt: RowFormat, pt: Point) -> dict[str, Any]:
    """One point as JSON-ready data."""
    k = 2 if fmt.planar else 3
    out: dict[str, Any] = {
        "point": pt.index,
        "joints": dict(zip(fmt.joint_names, pt.joints.tolist(), strict=True)),
        "status": pt.status,
        "residual": pt.residual if math.isfinite(pt.residual) else None,
        "object": pt.object_point[:k].tolist(),
    }
    an = pt.analysis
    if an is not None:
        out["margin"] = an.margin if math.isfinite(an.margin) else None
        out["mobility"] = dict(an.mobility)
        out["statics"] = dict(an.statics)
        out["indices"] = {}
        for name in INDEX_NAMES:
            ix = an.indices[name]
            values = ix.eigenvalues.tolist()
            out["indices"][name] = {**summary(values), "zero": ix.zero, "infinite": ix.infinite, "eigenvalues": values}
        if an.warnings:
            out["warnings"] = list(an.warnings)
    return out


def csv_row(fmt: RowFormat, pt: Point) -> list[str]:
    """One point as CSV cells (empty where the point has no analysis)."""
    k = 2 if fmt.planar else 3
    cells = [str(pt.index), *map(repr, pt.joints.tolist()), pt.status]
    cells.append(repr(pt.residual) if math.isfinite(pt.residual) else "")
    cells += list(map(repr, pt.object_point[:k].tolist()))
    an = pt.analysis
    if an is None:
        return cells + [""] * (1 + len(fmt.mobility_keys) + len(fmt.statics_keys) + 7 * len(INDEX_NAMES))
    cells.append(repr(an.margin) if math.isfinite(an.margin) else "")
    cells += [str(an.mobility[key]) for key in fmt.mobility_keys]
    cells += [str(an.statics[key]) for key in fmt.statics_keys]
    for name in INDEX_NAMES:  # the loop body is summary() inlined: this runs for every point
        ix = an.indices[name]
        values = ix.eigenvalues.tolist()
        nz = [v for v in values if v > 0]
        if nz:
            lo, hi = min(nz), max(nz)
            cells += [repr(lo), repr(hi), repr(lo / hi), repr(math.sqrt(math.prod(nz)))]
        else:
            cells += ["", "", "", ""]
        cells += [str(ix.zero), str(ix.infinite), ";".join(map(repr, values))]
    return cells


def csv_chunk(fmt: RowFormat, infos: list, groups: list) -> list[str]:
    """CSV rows of a chunk from the :class:`~manipcli.analysis.Group` results of its closed
    points: one ``%`` template per group formats every row of the group in one call each
    (the same cells as :func:`csv_row`)."""
    k = 2 if fmt.planar else 3
    rows: list[str | None] = [None] * len(infos)
    ok_pos = [i for i, info in enumerate(infos) if info[2] == STATUS_OK]
    n_dims = len(fmt.mobility_keys) + len(fmt.statics_keys)
    for pos, info in enumerate(infos):
        if info[2] != STATUS_OK:
            rows[pos] = ",".join(csv_row(fmt, Point(*info, None)))
    q = len(fmt.joint_names)
    for g in groups:
        pos = [ok_pos[i] for i in g.idx]
        head = np.array([np.concatenate([infos[p][1], [infos[p][3]], infos[p][4][:k]]) for p in pos]).tolist()
        margins = ["" if not math.isfinite(m) else repr(m) for m in g.margins.tolist()]
        ints = np.column_stack(
            [g.mobility[key] for key in fmt.mobility_keys] + [np.full(len(pos), g.statics[key]) for key in fmt.statics_keys]
        ).tolist()
        parts = ["%d," + ",".join(["%r"] * q) + ",ok,%r," + ",".join(["%r"] * k) + ",%s," + ",".join(["%d"] * n_dims)]
        blocks = []
        for name in INDEX_NAMES:
            lam = g.eigenvalues[name]
            m = lam.shape[1]
            nz = m - g.zero[name]
            if nz > 0:
                lo, hi = lam[:, nz - 1], lam[:, 0]
                blocks += [lo, hi, lo / hi, np.sqrt(np.prod(lam[:, :nz], axis=1))]
                parts.append("%r,%r,%r,%r")
            else:
                parts.append(",,,")
            parts.append(f"{g.zero[name]},{g.infinite[name]}," + ";".join(["%r"] * m))
            blocks += [lam[:, c] for c in range(m)]
        template = ",".join(parts)
        tails = np.column_stack(blocks).tolist() if blocks else [[] for _ in pos]
        for r, p in enumerate(pos):
            rows[p] = template % (infos[p][0], *head[r][:q], *head[r][q:], margins[r], *ints[r], *tails[r])
    return rows  # type: ignore[return-value]


def format_points(kind: str, fmt: RowFormat, points: list[Point]) -> list[str]:
    """Points as text lines (no newline): ``csv`` rows or compact JSON objects."""
    from .result import dumps

    if kind == "csv":  # no cell holds a comma, a quote or a newline
        return [",".join(csv_row(fmt, p)) for p in points]
    return [dumps(point_dict(fmt, p), indent=None) for p in points]


def analyse_and_format(kind, fmt, layout, weights, tol, J_a, J_p, G, infos) -> list[str]:
    """A chunk's rows, for a worker process: analyse the closed points, then format all."""
    if kind == "csv":
        groups = analyze_stack(J_a, J_p, G, layout, weights, tol=tol, compact=True) if len(J_a) else []
        return csv_chunk(fmt, infos, groups)
    analysed = iter(analyze_stack(J_a, J_p, G, layout, weights, tol=tol, directions=False) if len(J_a) else [])
    points = [Point(i, q, st, res, obj, next(analysed) if st == STATUS_OK else None) for i, q, st, res, obj in infos]
    return format_points(kind, fmt, points)


def header_dict(sweep: Sweep) -> dict[str, Any]:
    return {
        "format": SWEEP_FORMAT,
        "name": sweep.mech.name,
        "file": sweep.loaded.file,
        "planar": sweep.mech.planar,
        "vary": [{"joint": v.joint, "start": v.start, "stop": v.stop, "n": v.n} for v in sweep.vary],
        "tol": sweep.tol,
    }


def _grid_neighbours(flat: int, shape: tuple[int, ...]) -> Iterator[int]:
    """Flat indices of the grid points next to ``flat`` along each axis (C order)."""
    stride = 1
    for size in reversed(shape):  # C order: the last axis varies fastest
        k = (flat // stride) % size
        if k > 0:
            yield flat - stride
        if k < size - 1:
            yield flat + stride
        stride *= size
