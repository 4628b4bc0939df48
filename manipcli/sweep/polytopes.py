"""The measures of the capacity polytopes at the points of a sweep (``--polytopes``): a chunk's
small zonotopes together, the others one point at a time, and no point's failure stops a sweep."""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import NamedTuple

import numpy as np

from .. import registry
from ..analysis import DEFAULT_TOL, Layout, moved_reference, one_blas_thread
from ..errors import AnalysisError
from ..result import not_computed_reason

POLYTOPE_MEASURES = registry.POLYTOPE_MEASURES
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
    task: str = "all",
) -> PolytopeMeasures:
    """The measures (:data:`POLYTOPE_MEASURES`) of each capacity polytope of ``limits`` at every
    point of a stack: all at once where the polytope is a zonotope of at most 3 dimensions
    (:func:`manipcli.polytope.stack_measures`), one point at a time elsewhere
    (:func:`manipcli.polytope.velocity_polytope`, :func:`~manipcli.polytope.force_polytope`).
    With a ``task`` other than ``all``, each polytope projected onto those task coordinates as
    ``manip analyze --task`` projects it (:func:`manipcli.polytope.task_polytope`: the velocity
    polytope's shadow, the force polytope's slice), one point at a time; its inscribed radius is
    then the radius in the kept coordinates, all translations or all rotations (the other
    radius is NaN: the projected polytope has no such coordinates).

    Parameters
    ----------
    layout : the rows and columns of the matrices, and the sweep's characteristic length.
    limits : polytope name (:data:`~manipcli.result.POLYTOPES`) to the actuated joints'
        limits ``(lower, upper)``, each shape (q_a,), in the analysis's units.
    J_a, J_p, G : shape (b, t, q_a), (b, t, q_p), (b, d, t); ``G`` about ``centre``.
    centre, P : the centroids and the reference points, shape (b, 3).
    tol : the rank tolerance of the analysis.
    task : ``all``, ``translation`` or ``rotation`` (``--task``).

    Returns
    -------
    PolytopeMeasures
        NaN, and a note saying why, where a polytope could not be computed.
    """
    from ..polytope import Constraint, stack_measures, task_polytope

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
            if task != "all":  # projected: every point on its own (task_polytope)
                rest[name] = np.ones(b, dtype=bool)
                continue
            stacked, done = stack_measures(registry.polytope(name).kind, layout, J, G_p, G, P - centre, lo, hi, tol=tol)
            values[name][done] = stacked[done]
            rest[name] = ~done
        for i in np.nonzero(np.logical_or.reduce(list(rest.values())))[0] if rest else []:
            asm = Constraint(J[i][:, layout.actuated], J[i][:, ~layout.actuated], G_p[i], G[i], P[i] - centre[i], layout)
            for name, (lo, hi) in limits.items():
                if not rest[name][i]:
                    continue
                try:
                    if task != "all":
                        poly = task_polytope(registry.polytope(name).kind, asm, lo, hi, task, tol=tol)
                    else:
                        poly = registry.polytope(name).build(asm, lo, hi, tol=tol)
                except AnalysisError as exc:
                    notes[i].append(f"{name}: not computed: {exc}")
                    continue
                radius = poly.inscribed_radius
                if task != "all":  # the kept coordinates are all translations, or all rotations
                    radius = {task: radius.get("all", math.nan)}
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
    task: str = "all",
) -> PolytopeMeasures:
    """:func:`polytope_measures` of a stack (its polytopes projected onto the task coordinates
    of ``task``), whatever goes wrong at one of its points: where
    their computation raises (an error of the geometry, memory), the stack is measured again a
    point and a polytope at a time, and a polytope that still raises there has no measures
    (NaN) and a note saying why (:func:`~manipcli.result.not_computed_reason`), so that no
    point's polytope stops a sweep. An interruption (Ctrl-C, a stop signal) is not caught."""
    try:
        return polytope_measures(layout, limits, J_a, J_p, G, centre, P, tol=tol, task=task)
    except Exception:  # noqa: BLE001 - found out point by point below
        pass
    b = J_a.shape[0]
    values = {name: np.full((b, len(POLYTOPE_MEASURES)), np.nan) for name in limits}
    notes: list[list[str]] = [[] for _ in range(b)]
    for i in range(b):
        one = slice(i, i + 1)
        for name, limit in limits.items():
            try:
                got = polytope_measures(layout, {name: limit}, J_a[one], J_p[one], G[one], centre[one], P[one], tol=tol, task=task)
            except Exception as exc:  # noqa: BLE001 - the rest of the row stands
                notes[i].append(f"{name}: not computed: {not_computed_reason(exc)}")
                continue
            values[name][i] = got.values[name][0]
            notes[i] += got.notes[0]
    return PolytopeMeasures(values, notes)

