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
from .closure import STATUS_OK, Closure, State
from .errors import AnalysisError
from .load import Loaded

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

    def __init__(self, loaded: Loaded, vary: list[Vary], *, tol: float = DEFAULT_TOL, chunk: int = 2048):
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

        # Breadth-first layers over grid neighbours.
        frontier = [seed]
        while frontier:
            cand: dict[int, int] = {}
            for f in frontier:
                for nb in self._neighbours(f):
                    if not done[nb] and (nb not in cand or (status[cand[nb]] != STATUS_OK and status[f] == STATUS_OK)):
                        cand[nb] = f
            if not cand:
                break
            pts = np.fromiter(cand.keys(), dtype=int)
            src = np.fromiter(cand.values(), dtype=int)
            init = State(Q[src].copy(), P[src].copy(), R[src].copy())
            init.Q[:, self.idx] = values[pts]
            sol = self.closure.solve(init, max_iter=self.layer_iterations)
            again = np.nonzero((sol.status != STATUS_OK) & (sol.residual < 1e-6))[0]
            if len(again):  # slow convergence near a singularity: a second, longer attempt
                retry = self.closure.solve(sol.state.take(again))
                sol.state.Q[again], sol.state.P[again], sol.state.R[again] = retry.state.Q, retry.state.P, retry.state.R
                sol.residual[again], sol.status[again] = retry.residual, retry.status
            Q[pts], P[pts], R[pts] = sol.state.Q, sol.state.P, sol.state.R
            residual[pts], status[pts], done[pts] = sol.residual, sol.status, True
            if progress:
                progress(len(pts))
            frontier = list(pts)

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
            init = State(Q[src].copy(), P[src].copy(), R[src].copy())
            init.Q[:, self.idx] = values[pts]
            sol = self.closure.solve(init)
            fixed = sol.status == STATUS_OK
            good = pts[fixed]
            Q[good], P[good], R[good] = sol.state.Q[fixed], sol.state.P[fixed], sol.state.R[fixed]
            residual[good], status[good] = sol.residual[fixed], STATUS_OK
        return State(Q, P, R), residual, status

    def _neighbours(self, flat: int) -> Iterator[int]:
        if not self.shape:
            return
        sub = list(np.unravel_index(flat, self.shape))
        for a, size in enumerate(self.shape):
            for step in (-1, 1):
                k = sub[a] + step
                if 0 <= k < size:
                    s2 = list(sub)
                    s2[a] = k
                    yield int(np.ravel_multi_index(s2, self.shape))

    # --- analysis -----------------------------------------------------------------------------

    def analyze_points(self, Q: np.ndarray, P: np.ndarray) -> list[Analysis]:
        """The batched analysis of closed configurations (no principal directions)."""
        J, G = self.chains.assemble(Q, P)
        act = self.chains.actuated
        return analyze_stack(
            J[:, :, act], J[:, :, ~act], G, self.layout, self.weights, tol=self.tol, directions=False
        )

    def _submit(self, executor, Q: np.ndarray, P: np.ndarray):
        J, G = self.chains.assemble(Q, P)
        act = self.chains.actuated
        return executor.submit(
            analyze_stack, J[:, :, act], J[:, :, ~act], G, self.layout, self.weights, tol=self.tol, directions=False
        )

    def points(
        self,
        progress: Callable[[int], None] | None = None,
        analyze: Callable | None = None,
        executor: Any = None,
    ) -> Iterator[Point]:
        """Every grid point in grid order, analysed chunk by chunk.

        ``analyze`` replaces the batched analysis of a chunk (``(Q, P) -> list[Analysis]``);
        with an ``executor`` (a process pool) chunks are analysed in parallel, a few ahead of
        the one being written.
        """
        state, residual, status = self.close(progress)
        run = analyze or self.analyze_points
        unit = np.where(self.chains.prismatic, 1.0, self.mech.angle_scale)
        chunks = [np.arange(a, min(a + self.chunk, self.size)) for a in range(0, self.size, self.chunk)]
        oks = [sl[status[sl] == STATUS_OK] for sl in chunks]
        pending: dict[int, Any] = {}
        window = 2 * getattr(executor, "_max_workers", 1)
        for c, sl in enumerate(chunks):
            ok = oks[c]
            if executor is not None:
                for ahead in range(c, min(c + window, len(chunks))):
                    if ahead not in pending and len(oks[ahead]):
                        pending[ahead] = self._submit(executor, state.Q[oks[ahead]], state.P[oks[ahead]])
                analysed = pending.pop(c).result() if c in pending else []
            else:
                analysed = run(state.Q[ok], state.P[ok]) if len(ok) else []
            results = dict(zip(ok.tolist(), analysed, strict=True))
            for i in sl:
                yield Point(
                    int(i), state.Q[i] / unit, str(status[i]), float(residual[i]), state.P[i], results.get(int(i))
                )


# --- rows ---------------------------------------------------------------------------------------


def summary(eigenvalues: np.ndarray) -> dict[str, float | None]:
    """Scalar summaries over the finite non-zero eigenvalues: min, max, isotropy (min/max) and
    volume (product of the semi-axes sqrt(lambda), proportional to the ellipsoid's volume)."""
    nz = eigenvalues[eigenvalues > 0]
    if len(nz) == 0:
        return {"min": None, "max": None, "isotropy": None, "volume": None}
    lo, hi = float(nz.min()), float(nz.max())
    return {"min": lo, "max": hi, "isotropy": lo / hi, "volume": float(np.prod(np.sqrt(nz)))}


def columns(sweep: Sweep) -> list[str]:
    """CSV header of a sweep."""
    cols = ["point", *sweep.chains.joint_names, "status", "residual", "object.x", "object.y"]
    if not sweep.mech.planar:
        cols.append("object.z")
    cols.append("margin")
    cols += [f"mobility.{k}" for k in sweep.base.mobility]
    cols += [f"statics.{k}" for k in sweep.base.statics]
    for name in INDEX_NAMES:
        cols += [f"{name}.{k}" for k in ("min", "max", "isotropy", "volume", "zero", "infinite", "eigenvalues")]
    return cols


def point_dict(sweep: Sweep, pt: Point) -> dict[str, Any]:
    """One point as JSON-ready data."""
    k = 2 if sweep.mech.planar else 3
    out: dict[str, Any] = {
        "point": pt.index,
        "joints": {n: float(v) for n, v in zip(sweep.chains.joint_names, pt.joints, strict=True)},
        "status": pt.status,
        "residual": pt.residual if math.isfinite(pt.residual) else None,
        "object": [float(x) for x in pt.object_point[:k]],
    }
    an = pt.analysis
    if an is not None:
        out["margin"] = an.margin if math.isfinite(an.margin) else None
        out["mobility"] = dict(an.mobility)
        out["statics"] = dict(an.statics)
        out["indices"] = {
            name: {
                **summary(an.indices[name].eigenvalues),
                "zero": an.indices[name].zero,
                "infinite": an.indices[name].infinite,
                "eigenvalues": [float(v) for v in an.indices[name].eigenvalues],
            }
            for name in INDEX_NAMES
        }
        if an.warnings:
            out["warnings"] = list(an.warnings)
    return out


def csv_row(sweep: Sweep, pt: Point) -> list[str]:
    """One point as CSV cells (empty where the point has no analysis)."""
    k = 2 if sweep.mech.planar else 3
    cells = [str(pt.index), *(repr(float(v)) for v in pt.joints), pt.status]
    cells.append(repr(pt.residual) if math.isfinite(pt.residual) else "")
    cells += [repr(float(x)) for x in pt.object_point[:k]]
    an = pt.analysis
    n_dims = len(sweep.base.mobility) + len(sweep.base.statics)
    if an is None:
        return cells + [""] * (1 + n_dims + 7 * len(INDEX_NAMES))
    cells.append(repr(an.margin) if math.isfinite(an.margin) else "")
    cells += [str(an.mobility[key]) for key in sweep.base.mobility]
    cells += [str(an.statics[key]) for key in sweep.base.statics]
    for name in INDEX_NAMES:
        ix = an.indices[name]
        sm = summary(ix.eigenvalues)
        cells += ["" if sm[key] is None else repr(sm[key]) for key in ("min", "max", "isotropy", "volume")]
        cells += [str(ix.zero), str(ix.infinite), ";".join(repr(float(v)) for v in ix.eigenvalues)]
    return cells


def header_dict(sweep: Sweep) -> dict[str, Any]:
    return {
        "format": SWEEP_FORMAT,
        "name": sweep.mech.name,
        "file": sweep.loaded.file,
        "planar": sweep.mech.planar,
        "vary": [{"joint": v.joint, "start": v.start, "stop": v.stop, "n": v.n} for v in sweep.vary],
        "tol": sweep.tol,
    }
