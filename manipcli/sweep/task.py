"""Task-space sweeps: ``--vary object.x|y|z|rx|ry|rz`` fixes the object's pose, and the closure
solves the joints (the inverse kinematics of the closed chains).

The rule (``docs/sweeps.md``, "Task-space sweeps"): where ``--vary`` names a component of the
object's pose, every component it does not name is held at the file's value (the position's
coordinates, and the orientation: ``rx``, ``ry``, ``rz`` are the object's turn from the file's
orientation, ``Rz(rz) Ry(ry) Rx(rx)`` about the world axes, in the file's ``angle_unit``), unless
``--solve object.y`` (say) names it; every joint that ``--vary`` does not name is solved, the
actuated ones included, since the object's pose now fixes them. The varied joints and the
fixed components together must be free to take any values near the file's configuration.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .grid import Vary, VaryError

PREFIX = "object."
SPATIAL = ("x", "y", "z", "rx", "ry", "rz")
PLANAR = ("x", "y", "rz")


def components(planar: bool) -> tuple[str, ...]:
    """The object's pose components a task-space sweep can name, in the closure's order."""
    return PLANAR if planar else SPATIAL


def is_object(name: str) -> bool:
    return name.startswith(PREFIX)


@dataclass(frozen=True)
class ObjectChoice:
    """The object's components of a sweep: ``axes`` per varied component its position among
    the ``--vary`` and its index among :func:`components`; ``free`` the components solved (the
    closure's mask); ``solved`` the names of those that ``--solve`` freed."""

    axes: list[tuple[int, int]]
    free: np.ndarray
    solved: list[str]

    @property
    def varied(self) -> bool:
        return bool(self.axes)


def object_choice(vary: Sequence[Vary], solve: Sequence[str], planar: bool, option: str = "solve") -> ObjectChoice:
    """Read the object's components among ``vary`` and ``solve`` (:class:`VaryError` for an
    unknown one, one named twice, or one both varied and solved)."""
    names = components(planar)
    shown = ", ".join(PREFIX + c for c in names)
    axes: list[tuple[int, int]] = []
    for a, v in enumerate(vary):
        if not is_object(v.joint):
            continue
        comp = v.joint[len(PREFIX):]
        if comp not in names:
            raise VaryError(f"no object component {v.joint!r} to vary ({'planar' if planar else 'spatial'} mechanism: {shown})", a)
        if any(names[c] == comp for _, c in axes):
            raise VaryError(f"the object component {v.joint!r} is varied twice", a)
        axes.append((a, names.index(comp)))
    free = np.ones(len(names), dtype=bool)
    solved: list[str] = []
    for name in solve:
        if not is_object(name):
            continue
        comp = name[len(PREFIX):]
        if comp not in names:
            raise VaryError(f"{option}: no object component {name!r} ({shown})")
        if not axes:
            raise VaryError(f"{option}: {name!r}: the object's pose is solved already; name object components to solve only with --vary object.*")
        if any(names[c] == comp for _, c in axes):
            raise VaryError(f"{option}: the object component {name!r} is varied; it cannot be solved as well")
        if name in solved:
            raise VaryError(f"{option}: the object component {name!r} is named twice")
        solved.append(name)
    if axes:
        free[:] = False
        for name in solved:
            free[names.index(name[len(PREFIX):])] = True
        if not planar and 0 < int(free[3:].sum()) < 3:
            raise VaryError(
                f"{option}: the object's rotation is solved or fixed as a whole: name object.rx, object.ry "
                "and object.rz together, or none of them"
            )
    return ObjectChoice(axes, free, [PREFIX + names[i] for i in np.nonzero(free)[0]] if axes else [])


def object_rows(base: Any, asm: Any, planar: bool) -> np.ndarray:
    """The rows of the motion basis ``N`` (one column per degree of freedom) that give the
    rates of the object's pose components (:func:`components`) at the file's configuration:
    its twist rows, the reference point's velocity and the angular velocity (the analysis
    writes ``N``'s twist about the reference point; the rates of ``rx, ry, rz`` at the file's
    orientation are the angular velocity's components)."""
    N = np.asarray(base.bases["N"])
    return N[len(asm.actuated) :]


def fit_fixed(
    vary: Sequence[Vary],
    idx: list[int],
    joint_rows: np.ndarray,
    obj_rows: np.ndarray,
    choice: ObjectChoice,
    dof: int,
    planar: bool,
    tol: float,
) -> ObjectChoice:
    """The object's components a task-space sweep fixes: the varied ones, which together with
    the varied joints must be free to take any values near the file's configuration (their
    rows of ``N`` independent, at most ``dof``; otherwise :class:`VaryError`: the pose
    over-determines the chains), and of the others not solved by ``--solve`` those that can be
    held at the file's values as well, in the order x, y, z, then the rotation as a whole (a
    five-bar's ``object.x`` and ``object.y`` fix its two degrees of freedom, so the turn of
    its coupler is solved). Returns the choice with its ``free`` mask and ``solved`` names."""
    names = components(planar)
    varied = [c for _, c in choice.axes]
    keep: list[np.ndarray] = [joint_rows[j] for j in idx] + [obj_rows[c] for c in varied]

    def fits(rows: list[np.ndarray]) -> bool:
        return len(rows) <= dof and (not rows or np.linalg.matrix_rank(np.array(rows), tol=tol) == len(rows))

    if not fits(keep):
        shown = ", ".join(v.joint for v in vary)
        why = (
            f"{len(keep)} coordinates varied ({shown}), but the mechanism has {dof} degree(s) of freedom at the file's configuration"
            if len(keep) > dof
            else f"the coordinates {shown} cannot be varied independently at the file's configuration (the chains couple them)"
        )
        raise VaryError(f"{why}: the object's pose over-determines the chains; vary fewer of them")
    free = choice.free.copy()
    n_trans = 2 if planar else 3
    candidates = [[c] for c in range(n_trans) if c not in varied and not free[c]]
    rotation_part = [c for c in range(n_trans, len(names)) if c not in varied and not free[c]]
    if planar:
        candidates += [[c] for c in rotation_part]
    elif rotation_part:
        if any(c in varied for c in range(3, 6)):  # a varied turn fixes the whole rotation
            rotation_part = []
        else:
            candidates.append(rotation_part)
    for group in candidates:
        trial = keep + [obj_rows[c] for c in group]
        if fits(trial):
            keep = trial
        else:
            free[group] = True
    return ObjectChoice(choice.axes, free, [PREFIX + names[i] for i in np.nonzero(free)[0]])


def rotation(rx: np.ndarray, ry: np.ndarray, rz: np.ndarray) -> np.ndarray:
    """``Rz(rz) Ry(ry) Rx(rx)`` for stacks of angles (radians), shape (b, 3, 3)."""
    cx, sx, cy, sy, cz, sz = np.cos(rx), np.sin(rx), np.cos(ry), np.sin(ry), np.cos(rz), np.sin(rz)
    R = np.empty(rx.shape + (3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 0, 2] = cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx
    R[..., 1, 0], R[..., 1, 1], R[..., 1, 2] = sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx
    R[..., 2, 0], R[..., 2, 1], R[..., 2, 2] = -sy, cy * sx, cy * cx
    return R
