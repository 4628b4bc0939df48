"""Directions an index loses at a singular configuration, counted in its statistics.

At an exact singularity the space on which an index lives can shrink: the five-bar's kinematic
index has two eigenvalues at a regular configuration and one at its serial or parallel
singularity, the lost one having gone to 0 (serial) or to infinity (parallel) on the way. The
statistics of the smaller ellipsoid alone would read 1.0 (a sphere) at the singularity, against
nearly 0 next to it. This module finds the dimensions of the same mechanism at regular
configurations nearby, and where each lost direction went, so that :func:`manipcli.sweep.summaries`
can count it: a lost direction is an eigenvalue 0 or infinite.

How: the configuration is moved by a small step ``eps`` along a fixed pseudo-random direction of
all joint variables (radians, lengths in units of the mechanism's length) and closed again with
every joint free (the minimum-norm correction, so the object's geometry and every bilateral
contact are kept). Where a contact rolls or slides (a point, a finger, a line, a plane), the
configurations nearby are not known from the joints alone (the object's surface is not in the
file), and nothing is counted: the statistics are those of the eigenvalues as they are. The
dimensions there, at two steps
(:data:`STEPS`), are those of a regular configuration; an eigenvalue present there and not here
is lost, and it went to 0 where it shrinks with the step (by more than :data:`TREND` from the
larger step to the smaller), to infinity where it grows.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import NamedTuple

import numpy as np

from .analysis import INDEX_NAMES, Layout, StackedAnalysis, analyze_stack, one_blas_thread
from .assembly import constraint_at
from .closure import BILATERAL, STATUS_OK, Closure
from .errors import AnalysisError
from .kinematics import Structure
from .model import WeightMatrices
from .notices import Notice

STEPS = (1e-4, 1e-3)
"""The two distances (radians, or lengths of the mechanism) of the regular configurations
looked at: far enough from the singularity for the rank decisions (whose tolerance is 1e-10 of
the largest singular value by default), near enough for the eigenvalues kept to stay put."""
TREND = 3.0
"""A lost eigenvalue changes by more than this factor between the two steps (ten times
apart); the ones kept change by a few parts in 1e4."""


class Lost(NamedTuple):
    """The directions an index lost at a configuration: how many went to 0, how many to infinity."""

    zero: int = 0
    infinite: int = 0

    @property
    def total(self) -> int:
        return self.zero + self.infinite


_SEED = 20_260_101
# The first draws of numpy.random.default_rng(_SEED).standard_normal, which fills an array in the
# order of its draws (so n draws are the first n of more): kept here because importing
# numpy.random costs a cold `manip analyze` about a tenth of its start; tests/test_structure.py
# holds the table to the generator.
_NORMALS = (
    1.57786943448994, 1.1786726921402924, 0.31050986547515597, -0.38590017253136755,
    -0.2841664087320641, -2.789177411766445, 0.25076366644517295, -0.5584781217725405,
    0.39990354339118367, 0.45059174380177264, 1.5197018264705269, -0.4332193881608738,
    0.39418394955204866, 1.870412741460103, -0.667010722886452, 0.057395601538380865,
    0.0804429196143366, -1.5069283463340282, 0.44020557888465645, -1.3456146647702805,
    1.613249853783497, -1.5061745438759258, 0.30162518221044904, -0.10625415596795426,
    0.4365559476824748, 0.5518969086958966, -1.024879663004912, 0.4855568657375501,
    -0.7014959165620132, 0.7671477236349066, -1.3737939104733083, -0.8666971156515787,
    -0.0647568563306553, 0.841235245945162, -0.3588946337133977, -0.1556072550762451,
    1.583256271597651, 0.8189935422807902, -0.020253221585394908, -0.6524238303263199,
    -0.7163909497010879, -0.5209127703989876, -0.9379965084402172, 0.38584577800878705,
    0.6392062554763116, 0.877318207143996, -1.1123176131652146, -0.09975257719900103,
    -0.6269708771513897, 2.2519256188969514, 1.2394567624470452, -1.8267241509278842,
    1.3019571562178929, 1.0025970426317778, 0.2776292012214296, 1.1285395627327013,
    1.185421477240801, 0.005155143054114347, 0.7112386281068188, -0.4724569904666384,
    -0.1083354076488415, 0.08406869602197733, 0.6840284727939139, -0.06584936265536086,
)


def _direction(n: int) -> np.ndarray:
    """A fixed pseudo-random unit vector of ``n`` joint variables (the same at every call): the
    first ``n`` standard normal draws of ``numpy.random.default_rng(_SEED)``, normalized."""
    v = np.array(_NORMALS[:n]) if n <= len(_NORMALS) else np.random.default_rng(_SEED).standard_normal(n)
    return v / max(float(np.linalg.norm(v)), 1e-300)


def nearby(structure: Structure, Q: np.ndarray, P: np.ndarray, length_scale: float) -> tuple[np.ndarray, np.ndarray] | None:
    """The configurations :data:`STEPS` away from ``Q`` (q,), ``P`` (3,), closed again:
    joint variables (2, q) and reference points (2, 3); ``None`` where they do not close."""
    unit = np.where(structure.prismatic, length_scale, 1.0)
    step = np.array(STEPS)[:, None] * _direction(len(Q))[None, :] * unit[None, :]
    Qs = Q[None, :] + step
    if not structure.contacts or any(c.type not in BILATERAL for c in structure.contacts):
        return None  # a contact that rolls or slides: its configuration does not follow from the joints
    here = structure._replace(q0=np.array(Q, dtype=float), p0=np.array(P, dtype=float))
    closure = Closure(here, np.ones(len(Q), dtype=bool), length_scale=length_scale)
    with one_blas_thread():  # small matrices, as in every closure
        sol = closure.solve(closure.initial(Qs), max_iter=100)
    if not all(s == STATUS_OK for s in sol.status):
        return None
    return sol.state.Q, sol.state.P


def _counts(eig: np.ndarray, zero: int, infinite: int) -> int:
    return int(np.sum(~np.isnan(eig))) + int(infinite)


def classify(
    here: tuple[np.ndarray, int, int], small: tuple[np.ndarray, int, int], large: tuple[np.ndarray, int, int]
) -> Lost:
    """Where the directions lost ``here`` went, from the index at the two regular
    configurations nearby (``small``: the smaller step): each of ``(eigenvalues, zero,
    infinite)``. Nothing is lost where ``here`` has as many eigenvalues as they; where the two
    do not agree, or the trends do not account for the count, every lost direction is taken
    as a zero eigenvalue (isotropy 0 either way)."""
    lam_h, zero_h, inf_h = here
    lam_s, zero_s, inf_s = small
    lam_l, zero_l, inf_l = large
    n_h, n_s, n_l = len(lam_h) + inf_h, len(lam_s) + inf_s, len(lam_l) + inf_l
    if n_s <= n_h or n_l <= n_h:
        return Lost()
    lost = min(n_s, n_l) - n_h
    if n_s != n_l or len(lam_s) != len(lam_l) or inf_s != inf_l:
        return Lost(lost, 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = lam_s / lam_l
    to_zero = int(np.sum((lam_s == 0) | (ratio < 1.0 / TREND)))
    to_inf = int(np.sum(ratio > TREND)) + inf_s
    lz, li = to_zero - zero_h, to_inf - inf_h
    if lz >= 0 and li >= 0 and lz + li == lost:
        return Lost(lz, li)
    return Lost(lost, 0)


def _index_of(stacked: StackedAnalysis, i: int, name: str) -> tuple[np.ndarray, int, int]:
    g, j = stacked._where[i]
    ix = stacked.groups[int(g)].indices[name]
    return np.asarray(ix.eigenvalues[int(j)], dtype=float), int(ix.zero), int(ix.infinite)


def lost_at(
    structure: Structure,
    layout: Layout,
    weights: WeightMatrices | None,
    tol: float,
    Q: np.ndarray,
    P: np.ndarray,
    here: Mapping[str, tuple[np.ndarray, int, int]],
) -> dict[str, Lost]:
    """The directions each index lost at the closed configuration ``Q``, ``P`` (its index
    ``here``: name to ``(eigenvalues, zero, infinite)``), against regular ones nearby; empty
    where those could not be closed."""
    try:
        moved = nearby(structure, Q, P, layout.length_scale)
        if moved is None:
            return {}
        Qs, Ps = moved
        J_a, J_p, G, offset = constraint_at(structure, Qs, Ps)
        stacked = analyze_stack(J_a, J_p, G, layout, weights, offset=offset, tol=tol, directions=False)
    except (np.linalg.LinAlgError, AnalysisError):  # no regular configuration to compare with
        return {}
    out = {}
    for name in INDEX_NAMES:
        lost = classify(here[name], _index_of(stacked, 0, name), _index_of(stacked, 1, name))
        if lost.total:
            out[name] = lost
    return out


def generic_dimensions(
    structure: Structure, layout: Layout, weights: WeightMatrices | None, tol: float, Q: np.ndarray, P: np.ndarray
) -> dict[str, int]:
    """The number of eigenvalues (finite and infinite) of each index at the regular
    configuration nearest ``Q``, ``P`` of :func:`nearby` (the larger step); empty where it
    could not be closed."""
    try:
        moved = nearby(structure, Q, P, layout.length_scale)
        if moved is None:
            return {}
        Qs, Ps = moved
        J_a, J_p, G, offset = constraint_at(structure, Qs[-1:], Ps[-1:])
        stacked = analyze_stack(J_a, J_p, G, layout, weights, offset=offset, tol=tol, directions=False)
    except (np.linalg.LinAlgError, AnalysisError):
        return {}
    out = {}
    for name in INDEX_NAMES:
        lam, _, infinite = _index_of(stacked, 0, name)
        out[name] = len(lam) + infinite
    return out


def lost_words(lost: Mapping[str, tuple[Lost, int]]) -> Notice:
    """One warning for the indices that lost directions at a configuration: index name to
    what it lost and how many eigenvalues it has here."""
    return Notice(
        "lost_directions",
        indices=tuple((name, int(here), int(what.zero), int(what.infinite)) for name, (what, here) in lost.items()),
    )


def mark_lost(
    stacked: StackedAnalysis,
    structure: Structure,
    layout: Layout,
    weights: WeightMatrices | None,
    tol: float,
    Q: np.ndarray,
    P: np.ndarray,
    generic: Mapping[str, int],
) -> None:
    """Fill :attr:`~manipcli.analysis.RankGroup.lost` of the points of ``stacked`` (closed
    configurations ``Q``, ``P``) where an index has fewer eigenvalues than the ``generic``
    number (:func:`generic_dimensions`), with a warning at each; the other points (nearly all
    of a sweep) are left as they are, at no cost."""
    if not generic:
        return
    for g in stacked.groups:
        short = [name for name in INDEX_NAMES if g.indices[name].eigenvalues.shape[1] + g.indices[name].infinite < generic.get(name, 0)]
        if not short:
            continue
        k = len(g.idx)
        found = {name: (np.zeros(k, dtype=int), np.zeros(k, dtype=int)) for name in INDEX_NAMES}
        for j, i in enumerate(g.idx.tolist()):
            here = {name: _index_of(stacked, i, name) for name in INDEX_NAMES}
            lost = lost_at(structure, layout, weights, tol, Q[i], P[i], here)
            for name, what in lost.items():
                found[name][0][j], found[name][1][j] = what.zero, what.infinite
            if lost:
                sizes = {name: (what, len(here[name][0]) + here[name][2]) for name, what in lost.items()}
                g.warnings[j] = [*g.warnings[j], lost_words(sizes)]
        g.lost = {name: c for name, c in found.items() if c[0].any() or c[1].any()}
