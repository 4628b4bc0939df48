"""Limbs read from URDF files: a mechanism file's ``urdf:`` limbs, turned into ``convention: urdf`` joints.

A limb with ``urdf: {file, base_link, tip_link}`` takes the chain of joints of the URDF file
from ``base_link`` to ``tip_link`` (:func:`manipcli.urdf.read_chain`); ``q`` gives joint values
by the URDF's names (missing: 0) and ``passive`` the joints that are passive (every other moving
joint is actuated; mimic joints are neither). The URDF's ``<limit>`` values are kept on the
joints unless ``urdf.limits`` is false; ``velocity_limit`` and ``torque_limit``, maps by the
URDF's names, set a joint's limit in place of the URDF's. The limb then reads as if written by hand in the
``convention: urdf`` form (with ``base_link`` naming link 0), and every check and the analysis
treat it so: the loaded model holds it in that form, which loads again without the URDF file. Problems of the YAML
keys are located in the mechanism file; problems in the URDF name its file, element and attribute.
"""

from __future__ import annotations

import difflib
import os
import pathlib
from typing import Any

from .errors import Path, Problem
from .model import Limb, Mechanism
from .semantics import Known


def expand(mech: Mechanism, file: str, known: Known) -> tuple[Mechanism, list[Problem], list[Path]]:
    """``mech`` with its URDF limbs read (relative paths from the directory of ``file``, the
    mechanism file's name as shown; the working directory for standard input), the problems
    found, and the key paths of the limbs whose joints could not be read (a limb keeps no joints
    then: the checks that need them are left out)."""
    problems: list[Problem] = []
    limbs, unread = [], list[Path]()
    for i, limb in enumerate(mech.limbs):
        found, joints = _limb(mech, i, limb, file, known)
        problems += found
        if limb.urdf is None and known.value(("limbs", i, "urdf")):
            limbs.append(limb)
            continue
        if joints is None or limb.urdf is None:  # not read, or a rejected `urdf`
            limbs.append(limb.model_copy(update={"joints": []}))
            unread.append(("limbs", i, "joints"))
            continue
        # the limb as if written by hand: self-contained, so that its model loads again anywhere
        written = {k: v for k, v in limb.model_dump(exclude_unset=True).items() if k not in _URDF_LIMB_KEYS}
        written.update(convention="urdf", base_link=limb.urdf.base_link, joints=joints)
        limbs.append(Limb.model_validate(written))
    if not any(lb.urdf for lb in mech.limbs) and not unread:
        return mech, problems, unread
    update: dict[str, Any] = {"limbs": limbs}
    first = next((i for i, lb in enumerate(mech.limbs) if lb.urdf is not None), None)
    if first is not None and known.value(("length_unit",)):
        if mech.length_unit is None:
            update["length_unit"] = METRES  # URDF's unit, so every output says it
        elif mech.length_unit != METRES:
            problems.append(
                Problem(
                    ("length_unit",),
                    f"{mech.length_unit!r}: limbs read from URDF files (limbs[{first}]) are in metres, and so "
                    f"is every length of this file: write `length_unit: {METRES}` or leave it out",
                )
            )
    return mech.model_copy(update=update), problems, unread


METRES = "m"
"""The length unit of URDF files, and so of a mechanism file with URDF limbs."""


_URDF_LIMB_KEYS = ("urdf", "q", "passive", "velocity_limit", "torque_limit")
"""The keys of a limb read from a URDF file that the limb written by hand does not have."""

_LIMIT_KEYS = ("velocity_limit", "torque_limit")


def _limb(mech: Mechanism, i: int, limb: Limb, file: str, known: Known) -> tuple[list[Problem], list[dict[str, Any]] | None]:
    """The problems of a limb's URDF keys, and its joints read (None: not read, or not a URDF limb)."""
    path: Path = ("limbs", i)
    given = limb.model_fields_set
    if limb.urdf is None:  # (a rejected `urdf` is no reason to say that q and passive need one)
        return [
            Problem((*path, key), f"`{key}` goes with `urdf` (it names joints of a limb read from a URDF file)")
            for key in _URDF_LIMB_KEYS[1:]
            if key in given and known.value((*path, "urdf"))
        ], None
    problems = [
        Problem((*path, key), f"a limb read from a URDF file (`urdf`) has no `{key}`: its joints are the URDF's")
        for key in ("joints", "convention")
        if key in given
    ]
    if problems or not known.whole((*path, "urdf")) or not known.value(("angle_unit",)):
        return problems, None
    from .urdf import UrdfError, XacroOptions, read_chain, urdf_target  # loaded only when needed

    source = limb.urdf
    where = os.path.dirname(file) if file not in ("<stdin>", "<string>", "<dict>") else ""
    options = XacroOptions(
        package_path=tuple(pathlib.Path(p if os.path.isabs(p) else os.path.join(where, p)) for p in source.package_path),
        args={k: str(v).lower() if isinstance(v, bool) else str(v) for k, v in source.xacro_args.items()},
        env=tuple(source.xacro_env),
    )
    try:
        target = urdf_target(source.file, where, options)
        chain = read_chain(target, source.base_link, source.tip_link, prefix=source.prefix, angle_scale=mech.angle_scale, xacro=options, through=source.through)
    except UrdfError as exc:
        return [Problem((*path, "urdf"), str(exc))], None
    joints = [dict(j) for j in chain.joints]
    own = {j["name"][len(source.prefix):]: j for j in joints}
    movers = [n for n, j in own.items() if j["type"] != "fixed" and "mimic" not in j]
    listed = ", ".join(repr(n) for n in movers) or "none"
    for name, value in (limb.q or {}).items():
        if name not in movers or not known.value((*path, "q", name)):
            problems.append(Problem((*path, "q", name), _not_a_mover(name, own, listed)))
        else:
            own[name]["theta" if own[name]["type"] == "revolute" else "d"] = value
    for k, name in enumerate(limb.passive or []):
        if name not in movers:
            problems.append(Problem((*path, "passive", k), _not_a_mover(name, own, listed)))
        else:
            own[name]["actuated"] = False
    if not source.limits:  # the URDF's <limit> values are not read
        for j in joints:
            for key in ("position_limit", *_LIMIT_KEYS):
                j.pop(key, None)
    for key in _LIMIT_KEYS:
        for name, value in (getattr(limb, key) or {}).items():
            at = (*path, key, name)
            if not known.value(at):  # rejected (its message is Pydantic's)
                continue
            if name not in movers:
                problems.append(Problem(at, _not_a_mover(name, own, listed, guess=difflib.get_close_matches(name, movers, n=1))))
            elif isinstance(value, list) and not value[0] < value[1]:
                problems.append(Problem(at, f"[{value[0]:g}, {value[1]:g}]: the first must be less than the second"))
            elif not isinstance(value, list) and value <= 0:
                problems.append(Problem(at, f"{value:g}: a limit must be positive (or [min, max])"))
            else:
                own[name][key] = value
    return problems, joints


def _not_a_mover(name: str, own: dict[str, Any], listed: str, guess: list[str] | None = None) -> str:
    """Why ``name`` cannot take a value, a limit or be passive: not a joint of the chain (with
    the name ``guess`` holds, if any, as a suggestion), a fixed joint, or a mimic joint."""
    if name not in own:
        hint = f"; did you mean {guess[0]!r}?" if guess else ""
        return f"the limb's chain has no joint {name!r}{hint} (its moving joints: {listed})"
    kind = "a fixed joint" if own[name]["type"] == "fixed" else f"a mimic joint (it follows {own[name]['mimic']['joint']!r})"
    return f"{name!r} is {kind}: it has no value of its own and is neither actuated nor passive (moving joints: {listed})"
