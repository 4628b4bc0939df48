"""The indices projected onto some task coordinates (``--task translation|rotation``).

Let ``S`` select the task coordinates kept (translation: ``vx, vy[, vz]``; rotation: ``wz`` in
the plane, ``wx, wy, wz`` in space) and ``S⊥`` the others, at the reference point ``p``. The
projection treats the object's other coordinates as free: each becomes an extra passive joint
of the closure, the unit twist ``S⊥ᵀ e_i`` at ``p``, so that the constraint reads
``J_a q̇_a + J_p q̇_p + Gᵀ S⊥ᵀ z = Gᵀ Sᵀ v``. Every index of math.md's generalized-eigenvalue
formulation, applied to this augmented mechanism, is then

- for the kinematic indices: the ratio with ``|u̇|²`` minimised over the free coordinates ``z``
  (with diagonal ``W_u``: ``|S u̇|²``), and the joint rates minimised over the motions that keep
  ``S u̇ = 0`` (``z`` free): the shadow of the velocity ellipsoid on the kept coordinates. For a
  serial arm of Jacobian ``J`` at ``p`` its eigenvalues are those of ``S J Jᵀ Sᵀ`` (the Robotics
  Toolbox's ``manipulability(axes="trans")`` is the square root of their product);
- for the force indices: the equilibria ``t`` with ``S⊥ G t = 0``, i.e. the wrenches restricted
  to the kept components with the others zero (forces with zero moment about ``p`` for
  ``translation``, moments with zero force for ``rotation``), and ``|w|²`` of those: for a serial
  arm the eigenvalues of ``(S J Jᵀ Sᵀ)⁻¹``, the reciprocals of the kinematic ones, so that the
  duality of section 4.3 holds for the projected indices as well (exactly so for weights that
  do not couple kept and free coordinates; otherwise the kept block's norm is the Schur
  complement of ``W_u`` and ``W_w`` is used on the wrenches with zero free components).

The mobility and statics dimensions are those of the mechanism itself (the extra joints only
serve the indices). The directions lost at a singular configuration are not counted against
the regular configurations nearby for a projected index (docs/conventions.md).
"""

from __future__ import annotations

import numpy as np

from .layout import Layout, moved_reference

TASKS = ("all", "translation", "rotation")
"""The values of ``--task``: ``all`` (every task coordinate; the default, no projection)."""


def free_coordinates(planar: bool, task: str) -> list[int]:
    """The task coordinates (rows of the object's twist at ``p``) that ``task`` leaves free."""
    if task not in TASKS:
        raise ValueError(f"task must be one of {', '.join(TASKS)}, not {task!r}")
    s, d = (2, 3) if planar else (3, 6)
    if task == "translation":
        return list(range(s, d))
    if task == "rotation":
        return list(range(s))
    return []


def augmented(
    J_a: np.ndarray, J_p: np.ndarray, G: np.ndarray, offset: np.ndarray, layout: Layout, task: str
) -> tuple[np.ndarray, Layout]:
    """The passive Jacobian and the layout of the mechanism whose object coordinates left free
    by ``task`` are extra passive joints (stacks: ``J_p`` (b, t, q_p), ``G`` (b, d, t) about the
    centroid ``c``, ``offset`` = ``p - c`` (b, 3)). The unit twist ``e_i`` at ``p`` is
    ``A⁻¹ e_i`` at ``c`` (:func:`~manipcli.layout.moved_reference`), its constraint column
    ``Gᵀ A⁻¹ e_i``; the extra translational joints count as prismatic for the rank decisions."""
    free = free_coordinates(layout.planar, task)
    b = J_a.shape[0]
    off = np.broadcast_to(np.asarray(offset, dtype=float).reshape(-1, 3), (b, 3))
    A_inv, _ = moved_reference(-off, layout.planar)  # moving back from p to c
    cols = np.swapaxes(G, 1, 2) @ A_inv[:, :, free]
    s = 2 if layout.planar else 3
    extra = len(free)
    out = Layout(
        layout.planar,
        np.concatenate([layout.actuated, np.zeros(extra, dtype=bool)]),
        np.concatenate([layout.prismatic, np.array([i < s for i in free], dtype=bool)]),
        layout.n_force_rows,
        layout.length_scale,
    )
    return np.concatenate([J_p, cols], axis=2), out


def projected_stack(J_a: np.ndarray, J_p: np.ndarray, G: np.ndarray, layout: Layout, weights, *, offset, tol: float, task: str):
    """The stacked analysis of a sweep's chunk with its indices projected onto ``task``: the
    mobility and statics dimensions, margins and warnings of the mechanism itself
    (:func:`~manipcli.analysis.analyze_stack` of ``J_a``, ``J_p``, ``G``), the indices of the
    mechanism whose free object coordinates are extra passive joints (:func:`augmented`); the
    points grouped by both analyses' rank decisions."""
    from .analysis import IndexStack, RankGroup, StackedAnalysis, analyze_stack

    plain = analyze_stack(J_a, J_p, G, layout, weights, offset=offset, tol=tol, directions=False)
    wide_p, wide = augmented(J_a, J_p, G, offset, layout, task)
    proj = analyze_stack(J_a, wide_p, G, wide, weights, offset=offset, tol=tol, directions=False)
    n = plain.size
    groups = []
    for gp in plain.groups:
        at_p = np.full(n, -1)
        at_p[gp.idx] = np.arange(len(gp.idx))
        for gq in proj.groups:
            common = gq.idx[at_p[gq.idx] >= 0]
            if not len(common):
                continue
            at_q = np.full(n, -1)
            at_q[gq.idx] = np.arange(len(gq.idx))
            rp, rq = at_p[common], at_q[common]
            groups.append(RankGroup(
                common,
                {key: v[rp] for key, v in gp.mobility.items()},
                dict(gp.statics),
                {name: IndexStack(ix.eigenvalues[rq], ix.zero, ix.infinite) for name, ix in gq.indices.items()},
                gp.margins[rp],
                gp.scale[rp],
                [gp.warnings[int(r)] for r in rp],
            ))
    return StackedAnalysis(plain.tol, n, groups)
