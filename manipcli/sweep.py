"""Sweeps: a grid over some joints, closed by continuation, analysed in stacks, streamed out.

Grid points are closed in breadth-first layers from the grid point nearest the file's
configuration, each point starting from an already closed neighbour. Closed points are then
assembled and analysed in chunks, in grid order, on the stacked pipeline
(:func:`manipcli.assembly.constraint`, :func:`manipcli.analysis.analyze_stack`), and each row
is written as soon as its chunk is done, so memory stays bounded by the chunk size. With
``--polytopes`` and actuator limits in the file, the capacity polytopes of each closed point are
measured too (:func:`polytope_measures`): a chunk's small zonotopes together, the others one
point at a time. One writer, :func:`chunk_lines`, turns a chunk's
stacked results into rows of every format.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, NamedTuple

import numpy as np
import orjson

from .analysis import (
    DEFAULT_TOL,
    INDEX_NAMES,
    Analysis,
    Group,
    Layout,
    StackedAnalysis,
    analyze_assembly,
    analyze_stack,
    moved_reference,
    one_blas_thread,
)
from .assembly import Assembly, assemble, constraint_at
from .closure import (
    STATUS_OK,
    STATUS_OTHER_MODE,
    STATUS_UNREACHABLE,
    Closure,
    Solved,
    State,
    exp_rotation,
    log_rotation,
    require_bilateral,
)
from .errors import AnalysisError
from .kinematics import Structure
from .loader import Loaded
from .model import WeightMatrices
from .result import POLYTOPES, missing_limits_reason, not_computed_reason, polytope_limits

SWEEP_FORMAT = "manipcli.sweep/2"

#: The status of a closed point where a joint lies outside its ``position_limit``: analysed, its
#: numbers written, but a configuration the mechanism cannot take.
STATUS_BEYOND_LIMITS = "beyond_limits"
#: The statuses of the points that are analysed (closed on the file's assembly mode).
ANALYSED = (STATUS_OK, STATUS_BEYOND_LIMITS)
"""The format of a sweep's JSON; 2: the statistics take every eigenvalue (``inf`` where one is
infinite, 0 where one is zero) and ``isotropy`` is the ratio of the semi-axes (:func:`summaries`)."""
_VARY = re.compile(r"^\s*([^=\s]+)\s*=\s*([^:]+):([^:]+):([^:]+)\s*$")
_NUMBER = re.compile(r"[+-]?(?:(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|inf|infinity|nan)", re.IGNORECASE)
"""A number of ``--vary`` (``inf`` and ``nan`` are read, then refused as not finite)."""
_COUNT = re.compile(r"\+?[0-9]+")

MAX_POINTS = 1_000_000
"""Largest grid swept: every point's closed configuration is held until its rows are written
(a 100,489-point five-bar sweep peaks at about 120 MB)."""
MAX_VALUE = 1e12
"""Largest magnitude of a varied joint value, as for every number of a mechanism file."""



class VaryError(AnalysisError):
    """The joints chosen to vary do not fit the mechanism: a joint it does not have or one named
    twice, more joints than its degrees of freedom, or joints whose motions the closure couples.
    A choice of the user's, not a fault of the file (the command line says it as a usage error)."""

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
        # ASCII digits only: float() and int() also read "1_0" as 10 and Arabic-Indic digits
        if not (_NUMBER.fullmatch(a.strip()) and _NUMBER.fullmatch(b.strip())):
            raise ValueError(f"{text!r}: START and STOP must be numbers (digits 0-9, a point, an exponent)")
        start, stop = float(a), float(b)
        if not (math.isfinite(start) and math.isfinite(stop)):
            raise ValueError(f"{text!r}: START and STOP must be finite")
        if max(abs(start), abs(stop)) > MAX_VALUE:
            raise ValueError(f"{text!r}: START and STOP must lie within ±{MAX_VALUE:g}")
        if not _COUNT.fullmatch(n.strip()):
            raise ValueError(f"{text!r}: N must be a whole number (digits 0-9)")
        if len(n.strip().lstrip("+0")) > 100:  # not converted: int() refuses more than 4,300 digits
            raise ValueError(f"{text!r}: N has {len(n.strip())} digits; a sweep has at most {MAX_POINTS:,} points")
        count = int(n)
        if count < 1:
            raise ValueError(f"{text!r}: N must be at least 1")
        if count > MAX_POINTS:
            raise ValueError(f"{text!r}: N is {count}; a sweep has at most {MAX_POINTS:,} points")
        return cls(joint, start, stop, count)

    @property
    def values(self) -> np.ndarray:
        """The ``n`` values, ``start + i (stop - start) / (n - 1)``: each the exact decimal
        value of that formula (``start`` and ``stop`` read as the decimals they print as, the
        shortest that read back the same double: what the user wrote), rounded once to the
        nearest double, so that a decimal step gives decimals (``2.4:-0.6:61`` gives 2.1 and 0,
        not 2.0999999999999996 and -4.4e-16); ``start`` and ``stop`` themselves are the ends."""
        return grid_axis(self.start, self.stop, self.n)


EXACT_AXIS_POINTS = 20_000
"""The longest axis whose values of 16 or more significant digits are rounded exactly (a
fraction each, some 10 microseconds a value); a longer one is spaced in floating point."""


def grid_axis(start: float, stop: float, n: int) -> np.ndarray:
    """``n`` values from ``start`` to ``stop`` (:attr:`Vary.values`).

    With ``start = A / D`` and ``stop = B / D`` exactly (``D`` the power of ten of the more
    decimals of the two), value ``i`` is the rational ``(A (n - 1) + i (B - A)) / (D (n - 1))``;
    where numerator and denominator are integers below 2**53 (every grid a user types), one
    IEEE division rounds it correctly. Otherwise (numbers of 16 or more significant digits) the
    same rational is rounded by :class:`fractions.Fraction`, on axes of at most
    :data:`EXACT_AXIS_POINTS` values; a longer such axis is spaced in floating point, as
    ``numpy.linspace`` does.

    >>> grid_axis(2.4, -0.6, 61)[[6, 48, 60]].tolist()
    [2.1, 0.0, -0.6]
    >>> grid_axis(0.0, 1.0, 4).tolist() == [0.0, 1 / 3, 2 / 3, 1.0]
    True
    """
    if n == 1:
        return np.array([float(start)])
    a, b = Fraction(repr(float(start))), Fraction(repr(float(stop)))
    den = math.lcm(a.denominator, b.denominator)
    A, B, D = int(a * den), int(b * den), den * (n - 1)
    if max(D, abs(A * (n - 1)), abs(B * (n - 1))) < 2**53:
        i = np.arange(n, dtype=np.int64)
        num = A * (n - 1) + i * (B - A)  # exact in int64, and as a double (|num| < 2**53)
        out = num.astype(float) / float(D)
    elif n <= EXACT_AXIS_POINTS:  # long decimals: the same rationals, rounded by Python's Fraction
        out = np.array([float(Fraction(A * (n - 1) + i * (B - A), D)) for i in range(n)])
    else:
        out = np.linspace(start, stop, n)
    out[0], out[-1] = start, stop
    return out


def grid_points(vary: list[Vary]) -> int:
    """The number of points of the grid over ``vary``."""
    return math.prod(v.n for v in vary)


def check_grid(vary: list[Vary]) -> None:
    """Raise ``ValueError`` when the grid has more than :data:`MAX_POINTS` points."""
    size = grid_points(vary)
    if size > MAX_POINTS:
        shape = " x ".join(str(v.n) for v in vary)
        raise ValueError(f"the grid has {size:,} points ({shape}); a sweep has at most {MAX_POINTS:,}")


@dataclass
class _Grid:
    """The closure of a grid as it proceeds: the states, residuals and statuses of its points
    (status "" while not tried), and the varied joints' values at each (radians / lengths)."""

    state: State
    residual: np.ndarray
    status: np.ndarray
    values: np.ndarray
    pool: Any = None  # the process pool of a run with --jobs: the large layers are closed in it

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

    #: Gauss-Newton iterations for a point started from closed neighbours (from their
    #: interpolation it needs 2 or 3; more means it is out of reach or on another branch).
    layer_iterations = 8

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
    ):
        """``chunk``: points per chunk (default :attr:`chunk_points`, or
        :attr:`polytope_chunk_points` where the rows carry polytopes);
        ``independence_tol``: the held joints' rows of the motions at the file's
        configuration (an orthonormal basis) must have singular values above it;
        ``solve``: actuated joints solved by the closure instead of held; ``solve_option``:
        how the messages name that choice (``--solve`` on the command line);
        ``polytopes``: measure the capacity polytopes of the file's limits at every point."""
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
        self.idx: list[int] = []
        for v in vary:
            if v.joint not in names:
                raise VaryError(f"no joint named {v.joint!r} to vary (joints: {', '.join(names)})")
            if names.index(v.joint) in self.idx:
                raise VaryError(f"the joint {v.joint!r} is varied twice")
            self.idx.append(names.index(v.joint))
        base = analyze_assembly(self.asm, self.weights, tol=tol)
        self.base = base
        from .singular import generic_dimensions

        #: The number of eigenvalues of each index at a regular configuration next to the
        #: file's (:func:`manipcli.singular.generic_dimensions`): a point with fewer lost some.
        self.generic = generic_dimensions(
            self.structure, self.layout, self.weights, tol, self.structure.q0, self.structure.p0
        )
        dof = base.mobility["dof"]
        N = base.bases["N"][: len(names)]  # joint rows of the motions (q_a first, then q_p)
        order = [int(j) for j in np.nonzero(self.structure.actuated)[0]] + [
            int(j) for j in np.nonzero(~self.structure.actuated)[0]
        ]
        rows = [order.index(j) for j in self.idx]
        if len(self.idx) > dof:
            raise VaryError(
                f"{len(self.idx)} joints varied, but the mechanism has {dof} degree(s) of freedom at the "
                "file's configuration: vary at most that many"
            )
        if len(self.idx) and np.linalg.matrix_rank(N[rows], tol=independence_tol) < len(self.idx):
            raise VaryError(
                "the joints " + ", ".join(v.joint for v in vary) + " cannot be varied independently "
                "at the file's configuration (their motions are coupled by the closure)"
            )
        #: The actuated joints solved by the closure (``solve``), file order.
        self.solved = self._solved(list(solve), solve_option)
        free = np.ones(len(names), dtype=bool)
        free[self.idx] = False
        held_actuated = [
            j for j in range(len(names)) if self.structure.actuated[j] and j not in self.idx and names[j] not in self.solved
        ]
        free[held_actuated] = False
        #: The actuated joints held at the file's values (not varied, not solved), file order.
        self.held = [names[j] for j in held_actuated]
        require_bilateral(self.structure)  # before the joints: a closure is impossible anyway
        self._check_held(N, order, held_actuated, dof, independence_tol, solve_option)
        self.closure = Closure(self.structure, free, length_scale=self.asm.length_scale)
        #: The file's assembly mode (the sign of the closure Jacobian's determinant; 0: unknown).
        self.mode = int(self.closure.mode(self.closure.initial(self.structure.q0[None]))[0])
        self.shape = tuple(v.n for v in vary)
        #: Each axis's values as ``--vary`` spaces them (file units, :attr:`Vary.values`).
        self.axis_values = [v.values for v in vary]
        self.size = int(np.prod(self.shape)) if self.shape else 1
        self.scale = np.array([self.mech.angle_scale if not self.structure.prismatic[j] else 1.0 for j in self.idx])

    def _solved(self, solve: list[str], option: str) -> list[str]:
        """The joints of ``solve`` in file order, checked: each an actuated joint, not varied,
        named once (:class:`VaryError`, naming ``option``)."""
        names = self.structure.joint_names
        varied = {v.joint for v in self.vary}
        seen: set[str] = set()
        for name in solve:
            if name not in names:
                raise VaryError(f"{option}: no joint named {name!r} (joints: {', '.join(names)})")
            if name in seen:
                raise VaryError(f"{option}: the joint {name!r} is named twice")
            if name in varied:
                raise VaryError(f"{option}: the joint {name!r} is varied; it cannot be solved as well")
            if not self.structure.actuated[names.index(name)]:
                raise VaryError(
                    f"{option}: the joint {name!r} is passive; the closure solves every passive joint "
                    "already: name actuated joints only"
                )
            seen.add(name)
        return [n for n in names if n in seen]

    def _check_held(
        self, N: np.ndarray, order: list[int], held: list[int], dof: int, tol: float, option: str
    ) -> None:
        """The varied and the held joints together must be free to take any values near the
        file's (their rows of the motion basis ``N`` independent: at most ``dof`` of them):
        otherwise the closure has fewer unknowns than its constraints need, and cannot close.
        The message names ``option`` and a choice of actuated joints to solve that fits."""
        if not held:
            return
        fixed = self.idx + held
        if len(fixed) <= dof and np.linalg.matrix_rank(N[[order.index(j) for j in fixed]], tol=tol) == len(fixed):
            return
        names = self.structure.joint_names
        keep: list[int] = list(self.idx)  # greedy: the held joints that fit, in file order
        for j in held:
            trial = keep + [j]
            if len(trial) <= dof and np.linalg.matrix_rank(N[[order.index(i) for i in trial]], tol=tol) == len(trial):
                keep = trial
        release = [names[j] for j in held if j not in keep]
        varied = ", ".join(v.joint for v in self.vary) or "none"
        count = f"{len(fixed)} joints held (varied: {varied}; actuated, at the file's values: {', '.join(names[j] for j in held)})"
        if len(fixed) > dof:
            why = f"{count}, but the mechanism has {dof} degree(s) of freedom at the file's configuration"
        else:
            why = f"{count}, but the closure couples their motions at the file's configuration"
        joined = ",".join(release)
        hint = f"{option} {joined}" if option.startswith("-") else f"{option}={release!r}"
        raise VaryError(
            f"{why}: the chains cannot close with all of them fixed; name actuated joints to be solved "
            f"as well with {option} (e.g. {hint})"
        )

    # --- closure ------------------------------------------------------------------------------

    def grid_values(self, flat: np.ndarray) -> np.ndarray:
        """Varied joint variables (radians / lengths) of flat grid indices, shape (k, n_vary)."""
        return self.grid_file_values(flat) * self.scale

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

    def grid_file_values(self, flat: np.ndarray) -> np.ndarray:
        """Varied joint values of flat grid indices as ``--vary`` gives them (the file's units)."""
        sub = np.unravel_index(flat, self.shape) if self.shape else ()
        cols = [self.axis_values[a][sub[a]] for a in range(len(self.vary))]
        return np.stack(cols, axis=1) if cols else np.zeros((len(flat), 0))

    def close(
        self, progress: Callable[[int], None] | None = None, executor: Any = None
    ) -> tuple[State, np.ndarray, np.ndarray]:
        """Close every grid point by continuation; returns the states, residuals and statuses
        (on one BLAS thread, as the analysis: the stacked solves are small). With an
        ``executor`` (a process pool), the blocks of each large layer are closed in parallel."""
        if progress is None:
            with one_blas_thread():
                return self._close(None, executor)
        told = [0]
        tell = progress

        def count(k: int) -> None:  # never past the grid's size: the repair pass re-tries points
            k = min(int(k), self.size - told[0])
            if k > 0:
                told[0] += k
                tell(k)

        with one_blas_thread():
            out = self._close(count, executor)
        count(self.size - told[0])  # every point has its status now: the bar ends at its total
        return out

    def _close(self, progress: Callable[[int], None] | None, pool: Any = None) -> tuple[State, np.ndarray, np.ndarray]:
        n = self.size
        q = len(self.structure.q0)
        grid = _Grid(
            State(np.zeros((n, q)), np.zeros((n, 3)), np.zeros((n, 3, 3))),
            np.full(n, np.inf),
            np.full(n, "", dtype=object),
            self.grid_values(np.arange(n)),
            pool,
        )
        grid.state.Q[:, self.idx] = grid.values  # a point never reached still shows its grid values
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
                coords[a] = np.union1d(c, mids)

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
        q0 = self.structure.q0[self.idx]
        unit = np.where(self.structure.prismatic[self.idx], self.asm.length_scale, 1.0)
        with np.errstate(over="ignore", invalid="ignore"):
            distance = np.abs((values - q0) / unit)
        distance = np.where(self.structure.prismatic[self.idx], distance, np.abs(_wrapped(values - q0)))
        seed = int(np.argmin(np.linalg.norm(distance, axis=1)))
        target = values[seed]
        span = target - q0
        span = np.where(self.structure.prismatic[self.idx], span, _wrapped(span))
        steps = int(np.clip(np.ceil(np.abs(span / unit).max(initial=0) / self.seed_step), 1, self.seed_steps))
        stops = [q0 + span * (k / steps) for k in range(1, steps + 1)]
        if np.any(span != target - q0):  # a revolute joint went to an equivalent angle
            stops.append(target)
        st = self.closure.initial(self.structure.q0[None])
        sol = None
        for stop in stops:
            st.Q[0, self.idx] = stop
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

    def _neighbours(self, flat: int) -> Iterator[int]:
        return _grid_neighbours(flat, self.shape)

    def _coarse_stride(self, axis: int) -> int:
        """Grid steps between coarse points along an axis: the largest power of two that is at
        most about 0.1 rad (or 0.1 of the characteristic length), 1 when the grid itself is
        that coarse."""
        v = self.vary[axis]
        if v.n < 3:
            return 1
        unit = self.asm.length_scale if self.structure.prismatic[self.idx[axis]] else 1.0
        step = abs(v.stop - v.start) / (v.n - 1) * abs(self.scale[axis]) / unit
        if not step > 0:
            return 1
        stride = 1
        while stride * 2 * step <= 0.1 and stride * 2 < v.n:
            stride *= 2
        return stride

    #: Points closed together at most (bounds the memory of the stacked solve, and is the
    #: step of the progress bar).
    block = 2048

    def _solve_layer(self, grid: _Grid, pts, near, far, weight, progress=None) -> None:
        """Close the points ``pts`` from the closed points ``near`` (see :meth:`_solve_near`),
        a block at a time, the blocks in the worker processes when there are some (the points
        of a layer are independent); store the results, and tell ``progress`` after each block."""
        blocks = [slice(a, a + self.block) for a in range(0, len(pts), self.block)]
        starts = [self._starts(grid, pts[sl], near[sl], far[sl], weight[sl]) for sl in blocks]
        pool = grid.pool if len(blocks) > 1 else None
        if pool is not None:
            futures = [pool.submit(close_block, self.closure, init, self.layer_iterations) for init, _ in starts]
        for k, (sl, (init, source)) in enumerate(zip(blocks, starts, strict=True)):
            sol = futures[k].result() if pool is not None else close_block(self.closure, init, self.layer_iterations)
            self._keep_mode(sol, source)
            grid.store(pts[sl], sol)
            if progress:
                progress(len(pts[sl]))

    def _starts(self, grid: _Grid, pts, near, far, weight) -> tuple[State, State]:
        """Where the points ``pts`` start, and the closed points ``near`` they start from: each
        is ``near`` moved by ``weight`` times the way to ``far`` where ``far`` is a closed point
        (-1: none), an interpolation (0.5) or a linear extrapolation (-0.5) of the closed
        configurations, with the varied joints at the point's values."""
        source = grid.state.take(near)
        init = source.take(np.arange(len(near)))
        two = np.nonzero(far >= 0)[0]
        if len(two):
            other = grid.state.take(far[two])
            w = weight[two]
            init.Q[two] += w[:, None] * (other.Q - init.Q[two])
            init.P[two] += w[:, None] * (other.P - init.P[two])
            turn = log_rotation(np.swapaxes(init.R[two], 1, 2) @ other.R)
            init.R[two] = init.R[two] @ exp_rotation(w[:, None] * turn)
        init.Q[:, self.idx] = grid.values[pts]
        return init, source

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
            shift = np.linalg.norm(sol.state.P[ok] - source.P[ok], axis=1) / self.asm.length_scale
            other |= (angle > self.max_jump) | (shift > self.max_jump)
        sol.status[ok[other]] = STATUS_OTHER_MODE

        # --- analysis ---------------------------------------------------------------------------------

    def constraint_of(self, Q: np.ndarray, P: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """:func:`constraint_at` of this sweep's mechanism."""
        return constraint_at(self.structure, Q, P)

    def analyze_points(self, Q: np.ndarray, P: np.ndarray) -> StackedAnalysis:
        """The stacked analysis of closed configurations (no principal directions)."""
        from .singular import mark_lost

        J_a, J_p, G, offset = self.constraint_of(Q, P)
        stacked = analyze_stack(J_a, J_p, G, self.layout, self.weights, offset=offset, tol=self.tol, directions=False)
        mark_lost(stacked, self.structure, self.layout, self.weights, self.tol, Q, P, self.generic)
        return stacked

    def measure_points(self, Q: np.ndarray, P: np.ndarray) -> PolytopeMeasures:
        """The measures of the capacity polytopes of :attr:`limits` at closed configurations
        (:func:`polytope_measures`)."""
        J_a, J_p, G, offset = self.constraint_of(Q, P)
        return measured_polytopes(self.layout, self.limits, J_a, J_p, G, P - offset, P, tol=self.tol)

    def watched(self, lines: Iterable[str], kind: str) -> Iterator[str]:
        """The rows ``lines`` of :meth:`lines` (``csv`` or ``json``), passed on as they are;
        where they carry polytopes, the closed points at which one was not computed (empty
        cells) are counted, and :attr:`notes` then says so, once per polytope."""
        if not self.limits:
            yield from lines
            return
        names = list(self.limits)
        missed: dict[str, list[Any]] = {name: [0, None, ""] for name in names}  # count, first point, its reason
        cols = columns(row_format(self))
        status, volume = cols.index("status"), {name: cols.index(f"{name}.volume") for name in names}
        for line in lines:
            yield line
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
    ) -> Iterator[tuple[Rows, np.ndarray, np.ndarray]]:
        """Close the grid, then yield per chunk: what is known of its points, and the closed ones'
        joint variables and reference points."""
        state, residual, status = self.close(progress, executor)
        unit = np.where(self.structure.prismatic, 1.0, self.mech.angle_scale)
        for start in range(0, self.size, self.chunk):
            sl = slice(start, min(start + self.chunk, self.size))
            ok = np.nonzero(status[sl] == STATUS_OK)[0] + start
            joints = state.Q[sl] / unit
            # the varied joints as the grid gives them, in the file's units: no round trip through
            # radians (20 deg would come back as 19.999999999999996)
            joints[:, self.idx] = self.grid_file_values(np.arange(start, sl.stop))
            rows = Rows(np.arange(start, sl.stop), joints, self.beyond_limits(joints, status[sl]), residual[sl], state.P[sl])
            yield rows, state.Q[ok], state.P[ok]

    def points(self, progress: Callable[[int], None] | None = None) -> Iterator[Point]:
        """Every grid point in grid order, with its analysis (``None`` where not closed)."""
        for rows, Q, P in self._chunks(progress):
            analysed = iter(self.analyze_points(Q, P) if len(Q) else [])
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
        """Every grid point as a text line (``csv`` or ``json``), in grid order.

        ``progress`` is told how many points each step of the closure closed, ``analysed`` how
        many rows each chunk gave, as they are made.

        With an ``executor`` (a process pool, e.g. :func:`start_workers`), chunks are analysed
        and formatted in parallel, a few ahead of the one being written. When the lines are not
        all read (an error, an interruption: the generator is closed), the chunks not started
        yet are cancelled.
        """
        fmt = row_format(self)
        pending: list[Any] = []
        window = 2 * max(1, getattr(executor, "_max_workers", 1))

        def done(rows: list[str]) -> list[str]:
            if analysed:
                analysed(len(rows))
            return rows

        try:
            for rows, Q, P in self._chunks(progress, executor):
                args = (kind, fmt, self.structure, self.layout, self.weights, self.tol, Q, P, rows, self.limits, self.generic)
                if executor is None:
                    yield from done(analyse_and_format(*args))
                    continue
                pending.append(executor.submit(analyse_and_format, *args))
                if len(pending) >= window:
                    yield from done(pending.pop(0).result())
            while pending:
                yield from done(pending.pop(0).result())
        finally:
            for fut in pending:
                fut.cancel()


# --- rows ---------------------------------------------------------------------------------------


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


SUMMARY = ("min", "max", "isotropy", "volume")
"""The statistics of an index in every row of a sweep, in column order; :func:`summaries`
defines them."""

INFINITE_TEXT = "inf"
"""How a sweep writes an infinite statistic, in a CSV cell and as a JSON string (strict JSON has
no token for it): ``float("inf")``, numpy and pandas read it back as infinity."""


def summaries(
    lam: np.ndarray,
    zero: int = 0,
    infinite: int = 0,
    lost_zero: int | np.ndarray = 0,
    lost_infinite: int | np.ndarray = 0,
) -> dict[str, np.ndarray]:
    """The statistics of one index over a stack of points: ``min``, ``max``, ``isotropy``, ``volume``.

    The index has ``n = m + infinite`` eigenvalues ``lambda_i`` at each point: the ``m`` finite
    ones in ``lam``, descending, the last ``zero`` of them zero, then ``infinite`` infinite ones
    (the counts, as the analysis gives them, are the same for every point of the stack). The
    ellipsoid of the index has semi-axes ``sigma_i = sqrt(lambda_i)``. Every eigenvalue takes
    part; none is left out:

    - ``min``: the smallest eigenvalue, 0 when one is zero, ``inf`` when all are infinite.
    - ``max``: the largest eigenvalue, ``inf`` when one is infinite.
    - ``isotropy``: ``sigma_min / sigma_max = sqrt(lambda_min / lambda_max)``, in [0, 1], 1 for
      a sphere: the inverse condition number ``1/kappa`` of the ellipsoid (for the unweighted
      kinematic index of a serial arm, ``sigma_min(J) / sigma_max(J)``, the Robotics Toolbox's
      ``invcondition``). It is 0 when an eigenvalue is zero (a flat ellipsoid) or infinite (an
      unbounded one).
    - ``volume``: ``prod_i sigma_i = sqrt(prod_i lambda_i)`` over all ``n`` eigenvalues,
      Yoshikawa's measure ``w = sqrt(det(J J^T))`` in that same case; the ellipsoid's volume is
      ``pi^(n/2) / Gamma(n/2 + 1)`` times it. It is 0 when an eigenvalue is zero, ``inf`` when
      one is infinite.

    A statistic that is not defined is NaN: all four for an index without eigenvalues, the
    isotropy when every eigenvalue is infinite, the volume when one is zero and another
    infinite (the analysis never gives such an index). Where the index's own dimension ``n``
    drops (at a singularity the quotient space it lives on can shrink, as the five-bar's
    kinematic index does at a serial or parallel singularity), these are the statistics of
    the lower-dimensional ellipsoid.

    Parameters
    ----------
    lam : array, shape (k, m), or (m,) for a single point
        Finite eigenvalues, descending, as :attr:`manipcli.analysis.Index.eigenvalues`
        (one point) or :attr:`manipcli.analysis.IndexStack.eigenvalues` (a stack).
    zero, infinite : int
        How many of ``lam`` are zero, and how many infinite eigenvalues the index has besides.
    lost_zero, lost_infinite : int or array of shape (k,)
        Directions lost at each point that went to 0 and to infinity (default none).

    Returns
    -------
    dict
        :data:`SUMMARY` name to an array of shape (k,) (shape () for a 1-D ``lam``).

    Examples
    --------
    Semi-axes 2 and 1; a zero eigenvalue; an infinite one:

    >>> s = summaries(np.array([[4.0, 1.0]]))
    >>> [float(s[k][0]) for k in SUMMARY]
    [1.0, 4.0, 0.5, 2.0]
    >>> s = summaries(np.array([[4.0, 0.0]]), zero=1)
    >>> [float(s[k][0]) for k in SUMMARY]
    [0.0, 4.0, 0.0, 0.0]
    >>> s = summaries(np.array([4.0, 1.0]), infinite=1)
    >>> [float(s[k]) for k in SUMMARY]
    [1.0, inf, 0.0, inf]

    One eigenvalue at a singularity where the regular configurations have two, the lost one
    gone to infinity (the five-bar's kinematic index at its parallel singularity):

    >>> s = summaries(np.array([[0.8324]]), lost_infinite=1)
    >>> [float(s[k][0]) for k in SUMMARY]
    [0.8324, inf, 0.0, inf]
    """
    lam = np.asarray(lam, dtype=float)
    if lam.ndim not in (1, 2):
        raise ValueError(f"eigenvalues of shape {lam.shape}: expected (m,) or (k, m)")
    stack = lam if lam.ndim == 2 else lam[None]
    k, m = stack.shape
    if not 0 <= zero <= m or infinite < 0:
        raise ValueError(f"{zero} zero and {infinite} infinite eigenvalues do not fit {m} finite ones")
    lz = np.broadcast_to(np.asarray(lost_zero, dtype=int), (k,))
    li = np.broadcast_to(np.asarray(lost_infinite, dtype=int), (k,))
    if (lz < 0).any() or (li < 0).any():
        raise ValueError("the counts of lost directions must be 0 or more")
    if zero:
        stack = stack.copy()
        stack[:, m - zero :] = 0.0
    n_zero, n_inf, n_finite = zero + lz, infinite + li, m + lz  # per point, every eigenvalue counted
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        own_lo = stack[:, -1] if m else np.full(k, np.inf)
        own_hi = stack[:, 0] if m else np.full(k, np.nan)
        finite_volume = np.sqrt(stack).prod(axis=1)
        ratio = np.sqrt(own_lo / own_hi)
    lo = np.where(n_finite == 0, np.inf, np.where(n_zero > 0, 0.0, own_lo))
    hi = np.where(n_inf > 0, np.inf, np.where(m > 0, own_hi, 0.0))
    isotropy = np.where(
        (n_finite == 0) & (n_inf > 0), np.nan, np.where((n_zero > 0) | (n_inf > 0), 0.0, ratio)
    )
    volume = np.where(
        (n_zero > 0) & (n_inf > 0), np.nan, np.where(n_inf > 0, np.inf, np.where(n_zero > 0, 0.0, finite_volume))
    )
    out = {"min": lo, "max": hi, "isotropy": isotropy, "volume": volume}
    none = (n_finite + n_inf) == 0  # no ellipsoid at all
    if none.any():
        out = {key: np.where(none, np.nan, v) for key, v in out.items()}
    out = {key: np.asarray(v, dtype=float) for key, v in out.items()}
    if lam.ndim == 1:
        return {key: v[0] for key, v in out.items()}
    return out


def summary_text(x: float) -> str:
    """One statistic as a CSV cell: its shortest round-trip form, ``inf``, or empty when undefined."""
    if math.isnan(x):
        return ""
    return INFINITE_TEXT if math.isinf(x) else orjson.dumps(float(x)).decode()


def summary_json(x: float) -> float | str | None:
    """One statistic as a value of strict JSON: a number, ``"inf"``, or ``null`` when undefined."""
    if math.isnan(x):
        return None
    return INFINITE_TEXT if math.isinf(x) else float(x)


@dataclass(frozen=True)
class RowFormat:
    """What formatting a row needs to know (small, so that worker processes receive it cheaply)."""

    joint_names: list[str]
    planar: bool
    mobility_keys: list[str]
    statics_keys: list[str]
    varied: tuple[int, ...] = ()  # indices of the varied joints among joint_names
    polytopes: tuple[str, ...] = ()  # the capacity polytopes measured at each point


def row_format(sweep: Sweep) -> RowFormat:
    return RowFormat(
        list(sweep.structure.joint_names),
        sweep.mech.planar,
        list(sweep.base.mobility),
        list(sweep.base.statics),
        tuple(sweep.idx),
        tuple(sweep.limits),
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
    return cols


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
    head["object"] = None
    return head


def _cell(x: float | None) -> str:
    """One number as :func:`number_cells` writes it."""
    return "" if x is None or not math.isfinite(x) else orjson.dumps(x).decode()


def _csv_head(head: dict[str, Any], k: int) -> str:
    place = head["object"] if head["object"] is not None else [None] * k
    cells = [str(head["point"]), *map(_cell, head["joints"]), head["status"], _cell(head["residual"]), *map(_cell, place)]
    return ",".join(cells)


def chunk_lines(
    kind: str, fmt: RowFormat, rows: Rows, stacked: StackedAnalysis | None, measures: PolytopeMeasures | None = None
) -> list[str]:
    """The rows of a chunk, in its order: ``csv`` lines or compact JSON objects (no newline).

    ``stacked`` is the analysis of the chunk's closed points, in order, and ``measures`` their
    capacity polytopes' (one per name of ``fmt.polytopes``). Every cell is computed once per
    rank group, as columns; a point that did not close has its analysis cells empty.
    """
    from .result import dumps

    k = 2 if fmt.planar else 3
    n_empty = 1 + len(fmt.mobility_keys) + len(fmt.statics_keys) + (len(SUMMARY) + 3) * len(INDEX_NAMES)
    n_empty += len(POLYTOPE_MEASURES) * len(fmt.polytopes)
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
    return lines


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
        number_cells(np.column_stack([rows.residual, rows.object_point[:, :k]])),
        number_cells(g.margins.astype(float).reshape(n, 1)),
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
    from .result import dumps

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


def close_block(closure: Closure, init: State, iterations: int) -> Solved:
    """Close a block of points from their starts ``init`` (in a worker process with
    ``--jobs``): at most ``iterations``, then a second, longer attempt for the points that
    converge slowly (near a singularity) or met the ``ok`` residual but not the tolerance; a
    point still far from closing is out of reach from there."""
    sol = closure.solve(init, max_iter=iterations)
    again = np.nonzero((sol.residual > closure.tol) & (sol.residual < 1e-6))[0]
    if len(again):
        retry = closure.solve(sol.state.take(again))
        sol.state.Q[again], sol.state.P[again], sol.state.R[again] = retry.state.Q, retry.state.P, retry.state.R
        sol.residual[again], sol.status[again], sol.mode[again] = retry.residual, retry.status, retry.mode
    return sol


def analyse_and_format(
    kind: str,
    fmt: RowFormat,
    structure: Structure,
    layout: Layout,
    weights: WeightMatrices,
    tol: float,
    Q: np.ndarray,
    P: np.ndarray,
    rows: Rows,
    limits: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
    generic: dict[str, int] | None = None,
) -> list[str]:
    """A chunk's rows (in a worker process with ``--jobs``): assemble and analyse the closed
    points (joint variables ``Q``, reference points ``P``), count the directions lost where an
    index has fewer eigenvalues than its ``generic`` number (:func:`manipcli.singular.mark_lost`),
    measure their capacity polytopes of ``limits`` (:func:`polytope_measures`), then format
    every row."""
    from .singular import mark_lost

    stacked = measures = None
    if len(Q):
        J_a, J_p, G, offset = constraint_at(structure, Q, P)
        stacked = analyze_stack(J_a, J_p, G, layout, weights, offset=offset, tol=tol, directions=False)
        mark_lost(stacked, structure, layout, weights, tol, Q, P, generic or {})
        if limits:
            measures = measured_polytopes(layout, limits, J_a, J_p, G, P - offset, P, tol=tol)
    return chunk_lines(kind, fmt, rows, stacked, measures)


def analyse_chunk(
    structure: Structure,
    layout: Layout,
    weights: WeightMatrices,
    tol: float,
    Q: np.ndarray,
    P: np.ndarray,
    limits: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
    generic: dict[str, int] | None = None,
) -> tuple[StackedAnalysis, PolytopeMeasures | None]:
    """The stacked analysis of closed points (joint variables ``Q``, reference points ``P``),
    the directions lost where an index has fewer eigenvalues than its ``generic`` number, and,
    with ``limits``, the measures of their capacity polytopes: a chunk of
    :func:`manipcli.sweep_grid` (in a worker process with ``jobs``)."""
    from .singular import mark_lost

    J_a, J_p, G, offset = constraint_at(structure, Q, P)
    stacked = analyze_stack(J_a, J_p, G, layout, weights, offset=offset, tol=tol, directions=False)
    mark_lost(stacked, structure, layout, weights, tol, Q, P, generic or {})
    measures = measured_polytopes(layout, limits, J_a, J_p, G, P - offset, P, tol=tol) if limits else None
    return stacked, measures


POLYTOPE_MEASURES = ("volume", "radius_translation", "radius_rotation", "unbounded")
"""The measures of a capacity polytope in each row of a sweep whose file gives its limits, in
column order: the volume of its bounded part in that part's own dimension (an area where it is
flat in 2 dimensions), its inscribed radii of pure translations and of pure rotations (``inf``
where they are all unbounded), and the number of directions along which it is unbounded
(:class:`~manipcli.polytope.Polytope`)."""


class PolytopeMeasures(NamedTuple):
    """The measures of the capacity polytopes at the points of a stack."""

    values: dict[str, np.ndarray]  # polytope name -> (k, len(POLYTOPE_MEASURES)), NaN where not computed
    notes: list[list[str]]  # per point: why a polytope was not computed there

    def take(self, idx: np.ndarray) -> PolytopeMeasures:
        return PolytopeMeasures({k: v[idx] for k, v in self.values.items()}, [self.notes[i] for i in idx.tolist()])

    @classmethod
    def unknown(cls, names: Iterable[str], k: int) -> PolytopeMeasures:
        """No measure of the polytopes ``names`` at ``k`` points (NaN)."""
        return cls({name: np.full((k, len(POLYTOPE_MEASURES)), np.nan) for name in names}, [[] for _ in range(k)])


def point_assembly(layout: Layout, J: np.ndarray, G: np.ndarray, G_centre: np.ndarray, centre: np.ndarray, p: np.ndarray) -> Assembly:
    """The :class:`~manipcli.assembly.Assembly` of one configuration of a stack, with what the
    polytopes read: ``J`` (t, q), ``G`` about ``p`` and about the centroid ``centre``, and the
    characteristic length of ``layout`` (the sweep's, on which its rank decisions are made).
    The contact-frame matrices ``J~``, ``G~`` and ``H``, which a sweep does not assemble, have
    no columns, and there are no labels."""
    t, q = J.shape
    d = G.shape[0]
    return Assembly(
        planar=layout.planar,
        J_tilde=np.zeros((0, q)),
        G_tilde=np.zeros((d, 0)),
        H=np.zeros((t, 0)),
        J=J,
        G=G,
        actuated=layout.actuated,
        prismatic=layout.prismatic,
        n_force_rows=layout.n_force_rows,
        length_scale=layout.length_scale,
        centre=centre,
        G_centre=G_centre,
        reference_point=p,
        joint_names=[],
        twist_labels=[],
        wrench_labels=[],
        velocity_labels=[],
        contact_force_labels=[],
        row_labels=[],
    )


def polytope_measures(
    layout: Layout,
    limits: dict[str, tuple[np.ndarray, np.ndarray]],
    J_a: np.ndarray,
    J_p: np.ndarray,
    G: np.ndarray,
    centre: np.ndarray,
    P: np.ndarray,
    *,
    tol: float = DEFAULT_TOL,
) -> PolytopeMeasures:
    """The measures (:data:`POLYTOPE_MEASURES`) of each capacity polytope of ``limits`` at every
    point of a stack: all at once where the polytope is a zonotope of at most 3 dimensions
    (:func:`manipcli.polytope.stack_measures`), one point at a time elsewhere
    (:func:`manipcli.polytope.velocity_polytope`, :func:`~manipcli.polytope.force_polytope`).

    Parameters
    ----------
    layout : the rows and columns of the matrices, and the sweep's characteristic length.
    limits : polytope name (:data:`~manipcli.result.POLYTOPES`) to the actuated joints'
        limits ``(lower, upper)``, each shape (q_a,), in the analysis's units.
    J_a, J_p, G : shape (b, t, q_a), (b, t, q_p), (b, d, t); ``G`` about ``centre``.
    centre, P : the centroids and the reference points, shape (b, 3).
    tol : the rank tolerance of the analysis.

    Returns
    -------
    PolytopeMeasures
        NaN, and a note saying why, where a polytope could not be computed.
    """
    from .polytope import force_polytope, stack_measures, velocity_polytope

    b, t, _ = J_a.shape
    J = np.empty((b, t, len(layout.actuated)))
    J[:, :, layout.actuated], J[:, :, ~layout.actuated] = J_a, J_p
    _, move = moved_reference(P - centre, layout.planar)
    G_p = move @ G  # wrenches about p
    values = {name: np.full((b, len(POLYTOPE_MEASURES)), np.nan) for name in limits}
    notes: list[list[str]] = [[] for _ in range(b)]
    with one_blas_thread():
        # the points whose polytope is a small zonotope, all at once; the others one at a time
        rest: dict[str, np.ndarray] = {}
        for name, (lo, hi) in limits.items():
            kind = "velocity" if name == "velocity_polytope" else "force"
            stacked, done = stack_measures(kind, layout, J, G_p, G, P - centre, lo, hi, tol=tol)
            values[name][done] = stacked[done]
            rest[name] = ~done
        for i in np.nonzero(np.logical_or.reduce(list(rest.values())))[0] if rest else []:
            asm = point_assembly(layout, J[i], G_p[i], G[i], centre[i], P[i])
            for name, (lo, hi) in limits.items():
                if not rest[name][i]:
                    continue
                build = velocity_polytope if name == "velocity_polytope" else force_polytope
                try:
                    poly = build(asm, lo, hi, tol=tol)
                except AnalysisError as exc:
                    notes[i].append(f"{name}: not computed: {exc}")
                    continue
                radius = poly.inscribed_radius
                values[name][i] = (
                    poly.volume,
                    radius.get("translation", math.nan),
                    radius.get("rotation", math.nan),
                    len(poly.unbounded),
                )
    return PolytopeMeasures(values, notes)


def measured_polytopes(
    layout: Layout,
    limits: dict[str, tuple[np.ndarray, np.ndarray]],
    J_a: np.ndarray,
    J_p: np.ndarray,
    G: np.ndarray,
    centre: np.ndarray,
    P: np.ndarray,
    *,
    tol: float = DEFAULT_TOL,
) -> PolytopeMeasures:
    """:func:`polytope_measures` of a stack, whatever goes wrong at one of its points: where
    their computation raises (an error of the geometry, memory), the stack is measured again a
    point and a polytope at a time, and a polytope that still raises there has no measures
    (NaN) and a note saying why (:func:`~manipcli.result.not_computed_reason`), so that no
    point's polytope stops a sweep. An interruption (Ctrl-C, a stop signal) is not caught."""
    try:
        return polytope_measures(layout, limits, J_a, J_p, G, centre, P, tol=tol)
    except Exception:  # noqa: BLE001 - found out point by point below
        pass
    b = J_a.shape[0]
    values = {name: np.full((b, len(POLYTOPE_MEASURES)), np.nan) for name in limits}
    notes: list[list[str]] = [[] for _ in range(b)]
    for i in range(b):
        one = slice(i, i + 1)
        for name, limit in limits.items():
            try:
                got = polytope_measures(layout, {name: limit}, J_a[one], J_p[one], G[one], centre[one], P[one], tol=tol)
            except Exception as exc:  # noqa: BLE001 - the rest of the row stands
                notes[i].append(f"{name}: not computed: {not_computed_reason(exc)}")
                continue
            values[name][i] = got.values[name][0]
            notes[i] += got.notes[0]
    return PolytopeMeasures(values, notes)


def _count(missed: list[Any], point: int, reason: str) -> None:
    """Count a point at which a polytope was not computed (:meth:`Sweep.watched`)."""
    if not missed[0]:
        missed[1], missed[2] = point, reason
    missed[0] += 1


def header_dict(sweep: Sweep) -> dict[str, Any]:
    """The head of a JSON sweep: what was swept, with the file's units (``length_unit`` only
    where the file names one, as ``manip analyze`` writes it)."""
    from .result import unit_key

    return {
        "format": SWEEP_FORMAT,
        "name": sweep.mech.name,
        "file": sweep.loaded.file,
        "planar": sweep.mech.planar,
        "angle_unit": sweep.mech.angle_unit,
        **unit_key(sweep.mech.length_unit),
        "vary": [{"joint": v.joint, "start": v.start, "stop": v.stop, "n": v.n} for v in sweep.vary],
        "held": list(sweep.held),
        "solved": list(sweep.solved),
        "tol": sweep.tol,
    }


def _wrapped(angle: np.ndarray) -> np.ndarray:
    """Angles brought into [-pi, pi] (those already there are returned as they are)."""
    return np.where(np.abs(angle) <= np.pi, angle, np.pi - np.mod(np.pi - angle, 2 * np.pi))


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


SWEEP_FORMATS = ("csv", "json", "jsonl")


def sweep_text(format: str, sweep: Sweep, lines: Iterable[str]) -> Iterator[str]:
    """The text of a sweep in ``format`` (``csv``: a header and a row per point; ``jsonl``: an
    object per point; ``json``: one object, the sweep's header with its points), piece by piece.

    ``lines`` are the rows of :meth:`Sweep.lines`, made with kind ``csv`` for ``csv`` and
    ``json`` otherwise.
    """
    if format not in SWEEP_FORMATS:
        raise ValueError(f"unknown sweep format {format!r}")
    if format == "csv":
        from .output import csv_line

        yield csv_line(columns(row_format(sweep))) + "\n"
        for line in lines:
            yield line + "\n"
    elif format == "jsonl":
        for line in lines:
            yield line + "\n"
    else:
        from .result import dumps

        head = dumps(header_dict(sweep), indent=None)
        yield head[:-1] + ', "points": [\n'
        for k, line in enumerate(lines):
            yield ("" if k == 0 else ",\n") + line
        yield "\n]}\n"


# --- worker processes ---------------------------------------------------------------------------

#: Seconds between two looks of a worker process at its parent.
PARENT_POLL = 0.25

MAX_JOBS = 256
"""Largest ``--jobs`` accepted (a usage error beyond). Within it a sweep starts at most
:func:`worker_count` workers: no more than the CPUs it may run on and the chunks it has."""


def usable_cpus() -> int:
    """The CPUs this process may run on (its affinity mask where the system has one)."""
    import os

    counter = getattr(os, "process_cpu_count", None)  # Python 3.13
    if counter is not None:
        return max(1, counter() or 1)
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def worker_count(jobs: int, sweep: Sweep) -> int:
    """The worker processes a sweep uses for ``--jobs jobs``: no more than its chunks of work
    (each closure block of :attr:`Sweep.block` points is within a chunk's points or fewer), nor
    than :func:`usable_cpus`; 1 means none (the work is done in this process)."""
    if not 1 <= jobs <= MAX_JOBS:
        raise ValueError(f"--jobs is {jobs}: it must be from 1 to {MAX_JOBS}")
    chunks = -(-sweep.size // max(1, min(sweep.chunk, sweep.block)))
    return max(1, min(jobs, usable_cpus(), chunks))


def start_workers(jobs: int) -> Any:
    """A process pool of ``jobs`` workers for :meth:`Sweep.lines` that end with their parent.

    Each worker (:func:`_worker_start`) leaves ``SIGINT`` and ``SIGHUP`` to its parent (which
    cancels the pending chunks and shuts the pool down), and exits by itself as soon as the
    parent is gone, even killed with ``SIGKILL``: on Linux the kernel kills it with the parent
    (``prctl(PR_SET_PDEATHSIG)``), and everywhere a thread watches the parent's process id.
    Call it from the thread that keeps the pool: Linux ties that signal to the thread that
    started the worker; and hold the stop signals while it runs (``pthread_sigmask``): each
    worker starts with them blocked, and unblocks them once its own handlers are set.
    """
    import multiprocessing
    import os
    from concurrent.futures import ProcessPoolExecutor

    if not 1 <= jobs <= MAX_JOBS:
        raise ValueError(f"{jobs} workers asked for: from 1 to {MAX_JOBS}")
    context = multiprocessing.get_context()
    pool = ProcessPoolExecutor(
        max_workers=jobs,
        mp_context=context,
        initializer=_worker_start,
        initargs=(os.getpid(), context.get_start_method()),
    )
    # the workers are started here, all at once (one task each), not at the first chunk: the
    # caller holds the stop signals meanwhile (a signal met inside os.fork's hooks is lost)
    for _ in range(jobs):
        pool.submit(os.getpid)
    return pool


def _worker_start(parent: int, start_method: str) -> None:
    """Initializer of a worker process: its signals, then the watch of its parent."""
    import os
    import signal
    import threading

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the whole group: the parent decides
    if hasattr(signal, "SIGHUP"):
        signal.signal(signal.SIGHUP, signal.SIG_IGN)  # so does a hang-up of the terminal
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's handler, inherited by fork
    if hasattr(signal, "pthread_sigmask"):  # held by the parent while it started the workers
        held = [s for s in (signal.SIGINT, signal.SIGTERM, getattr(signal, "SIGHUP", None)) if s is not None]
        signal.pthread_sigmask(signal.SIG_UNBLOCK, held)
    _die_with_parent()
    ppid = os.getppid()
    if (start_method == "fork" and ppid != parent) or not _alive(parent):
        os._exit(1)  # the parent died before this worker started
    threading.Thread(target=_watch_parent, args=(parent, ppid), name="manip-parent-watch", daemon=True).start()


def _die_with_parent() -> None:
    """Linux: ask the kernel for ``SIGKILL`` when the parent dies (``prctl(PR_SET_PDEATHSIG)``)."""
    import signal
    import sys

    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # 1: PR_SET_PDEATHSIG
    except (OSError, AttributeError, ValueError):  # no libc, no prctl: the watch thread is enough
        pass


def _alive(pid: int) -> bool:
    """Whether the process ``pid`` exists."""
    import os

    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # EPERM: it exists
        return True
    return True


def _watch_parent(parent: int, ppid: int) -> None:
    """Exit the worker at once (no clean-up: nobody waits for its results) when its parent is gone."""
    import os
    import time

    while True:
        time.sleep(PARENT_POLL)
        if os.getppid() != ppid or not _alive(parent):
            os._exit(1)
