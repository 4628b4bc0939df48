"""The grid of a sweep: the varied joints (``--vary``), their values, and the checks of a choice
of joints to vary, hold and solve, each made once (the command, the API and
:meth:`manipcli.Configuration.at` all use them)."""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from ..errors import AnalysisError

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
    A choice of the user's, not a fault of the file (the command line says it as a usage error).
    ``vary``: the position, among the varied joints, of the one at fault (None: the choice as a
    whole)."""

    def __init__(self, message: str, vary: int | None = None):
        super().__init__(message)
        self.vary = vary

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



def finite_number(v: Any, what: str) -> float:
    """``v`` as a finite float (``TypeError`` for what is not a number, ``ValueError`` if not finite)."""
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise TypeError(f"{what} must be a number, not {type(v).__name__}")
    x = float(v)
    if not math.isfinite(x):
        raise ValueError(f"{what} must be finite, not {x}")
    return x


def vary_list(vary: Mapping[str, Sequence[float]] | Iterable[str]) -> list[Vary]:
    """The :class:`Vary` of each varied joint of the API's ``vary``: ``{joint: (start, stop, n)}``,
    or strings ``JOINT=START:STOP:N`` read by :meth:`Vary.parse`; checked as ``--vary`` is (the
    same bounds), ``ValueError`` or ``TypeError`` where malformed."""
    if isinstance(vary, str):
        vary = [vary]
    out = []
    if isinstance(vary, Mapping):
        for joint, spec in vary.items():
            if isinstance(spec, str) or not isinstance(spec, Sequence) or len(spec) != 3:
                raise ValueError(f"{joint!r}: give (start, stop, n), not {spec!r}")
            start, stop, count = spec
            a, b = (finite_number(x, f"{joint!r}: start and stop") for x in (start, stop))
            if max(abs(a), abs(b)) > MAX_VALUE:
                raise ValueError(f"{joint!r}: start and stop must lie within ±{MAX_VALUE:g}")
            if isinstance(count, bool) or not isinstance(count, (int, np.integer)):
                raise ValueError(f"{joint!r}: n must be a whole number, not {count!r}")
            if not 1 <= int(count) <= MAX_POINTS:
                shown = str(count) if abs(int(count)) < 10**20 else "too large"
                raise ValueError(f"{joint!r}: n is {shown}; it must be from 1 to {MAX_POINTS:,}")
            out.append(Vary(str(joint), a, b, int(count)))
    else:
        for text in vary:
            if not isinstance(text, str):
                raise TypeError(f"vary: give {{joint: (start, stop, n)}} or strings JOINT=START:STOP:N, not {text!r}")
            out.append(Vary.parse(text))
    if not out:
        raise ValueError("vary names no joint: give at least one")
    return out


def varied_indices(names: Sequence[str], vary: Sequence[Vary], place: str = "to vary") -> list[int]:
    """The positions among ``names`` (the mechanism's joints, file order) of the varied joints:
    :class:`VaryError` for a joint the mechanism does not have (``place`` says where it was
    looked for) or one varied twice, its :attr:`VaryError.vary` the position of that ``Vary``."""
    idx: list[int] = []
    for k, v in enumerate(vary):
        if v.joint not in names:
            raise VaryError(f"no joint named {v.joint!r} {place} (joints: {', '.join(names)})", k)
        if names.index(v.joint) in idx:
            raise VaryError(f"the joint {v.joint!r} is varied twice", k)
        idx.append(names.index(v.joint))
    return idx


@dataclass(frozen=True)
class JointChoice:
    """The joints of a sweep: varied, actuated solved by the closure, actuated held at the file's
    values; ``free``: the joints the closure solves (the passive ones and those solved)."""

    idx: list[int]  # the varied joints' positions among the joints, in the order of ``vary``
    solved: list[str]  # file order
    held: list[str]  # file order
    free: np.ndarray  # (q,) bool


def choose_joints(
    structure: Any,
    vary: Sequence[Vary],
    idx: list[int],
    N: np.ndarray,
    dof: int,
    *,
    solve: Iterable[str] = (),
    option: str = "solve",
    independence_tol: float = 1e-8,
) -> JointChoice:
    """Check the joints to vary, hold and solve against the mechanism (``structure``) at the
    file's configuration (``idx``: the varied joints' positions, :func:`varied_indices`), where
    ``N`` is an orthonormal basis of the motions (joint rows: the
    actuated joints first, then the passive ones) and ``dof`` its dimension: :class:`VaryError`
    when more joints are varied than ``dof`` or they
    cannot be varied independently (the rows of ``N`` of the varied joints have a singular value
    at or below ``independence_tol``), when a joint of ``solve`` is not an actuated joint left
    free, or when the varied and the held joints cannot all be fixed (the message names
    ``option``, and a choice of joints to solve that fits). ``AnalysisError`` when a contact is
    not bilateral."""
    from ..closure import require_bilateral

    names = structure.joint_names
    order = [int(j) for j in np.nonzero(structure.actuated)[0]] + [int(j) for j in np.nonzero(~structure.actuated)[0]]
    rows = [order.index(j) for j in idx]
    if len(idx) > dof:
        raise VaryError(
            f"{len(idx)} joints varied, but the mechanism has {dof} degree(s) of freedom at the "
            "file's configuration: vary at most that many"
        )
    if len(idx) and np.linalg.matrix_rank(N[rows], tol=independence_tol) < len(idx):
        raise VaryError(
            "the joints " + ", ".join(v.joint for v in vary) + " cannot be varied independently "
            "at the file's configuration (their motions are coupled by the closure)"
        )
    solved = _solved(structure, vary, list(solve), option)
    free = np.ones(len(names), dtype=bool)
    free[idx] = False
    held_actuated = [j for j in range(len(names)) if structure.actuated[j] and j not in idx and names[j] not in solved]
    free[held_actuated] = False
    require_bilateral(structure)  # before the joints: a closure is impossible anyway
    _check_held(structure, vary, idx, N, order, held_actuated, dof, independence_tol, option)
    return JointChoice(idx, solved, [names[j] for j in held_actuated], free)


def _solved(structure: Any, vary: Sequence[Vary], solve: list[str], option: str) -> list[str]:
    """The joints of ``solve`` in file order, checked: each an actuated joint, not varied,
    named once (:class:`VaryError`, naming ``option``)."""
    names = structure.joint_names
    varied = {v.joint for v in vary}
    seen: set[str] = set()
    for name in solve:
        if name not in names:
            raise VaryError(f"{option}: no joint named {name!r} (joints: {', '.join(names)})")
        if name in seen:
            raise VaryError(f"{option}: the joint {name!r} is named twice")
        if name in varied:
            raise VaryError(f"{option}: the joint {name!r} is varied; it cannot be solved as well")
        if not structure.actuated[names.index(name)]:
            raise VaryError(
                f"{option}: the joint {name!r} is passive; the closure solves every passive joint "
                "already: name actuated joints only"
            )
        seen.add(name)
    return [n for n in names if n in seen]


def _check_held(
    structure: Any,
    vary: Sequence[Vary],
    idx: list[int],
    N: np.ndarray,
    order: list[int],
    held: list[int],
    dof: int,
    tol: float,
    option: str,
) -> None:
    """The varied and the held joints together must be free to take any values near the
    file's (their rows of the motion basis ``N`` independent: at most ``dof`` of them):
    otherwise the closure has fewer unknowns than its constraints need, and cannot close.
    The message names ``option`` and a choice of actuated joints to solve that fits."""
    if not held:
        return
    fixed = idx + held
    if len(fixed) <= dof and np.linalg.matrix_rank(N[[order.index(j) for j in fixed]], tol=tol) == len(fixed):
        return
    names = structure.joint_names
    keep: list[int] = list(idx)  # greedy: the held joints that fit, in file order
    for j in held:
        trial = keep + [j]
        if len(trial) <= dof and np.linalg.matrix_rank(N[[order.index(i) for i in trial]], tol=tol) == len(trial):
            keep = trial
    release = [names[j] for j in held if j not in keep]
    varied = ", ".join(v.joint for v in vary) or "none"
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


def motions(asm: Any, weights: Any, tol: float) -> tuple[Any, np.ndarray, int]:
    """The analysis of the assembly ``asm`` at its configuration, without the principal
    directions (its rank decisions and bases are those of :func:`manipcli.analyze`), the joint
    rows of its basis of the motions ``N`` (actuated joints first, then passive) and their
    number, the degrees of freedom: what :func:`choose_joints` checks a choice against."""
    from ..analysis import Layout, analyze_stack

    base = analyze_stack(
        asm.J_a[None], asm.J_p[None], asm.G_centre[None], Layout.of(asm), weights,
        offset=(asm.reference_point - asm.centre)[None], tol=tol, details=True, directions=False,
    )[0]
    q = len(asm.actuated)
    return base, base.bases["N"][:q], int(base.mobility["dof"])
