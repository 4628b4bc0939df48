"""The semantics of a mechanism file beyond each key's type: the checks that span several keys (names,
references, sizes, directions), and the warnings about angles and limits.

They run after Pydantic has checked each key on its own, on a mechanism in which the values it
rejected have been replaced (:class:`Known` says which); each check that would use a replaced
value is left out, so that it reports neither a consequence of that value nor a problem that the
file does not have.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import numpy as np

from .errors import Path, Problem, dotted_path
from .kinematics import as3

if TYPE_CHECKING:  # pragma: no cover
    from .model import Matrix4, Mechanism, WeightSpec


NEEDS_NORMAL_3D = {"point", "soft_finger", "line", "line_friction", "planar"}
NEEDS_NORMAL_2D = {"point", "line", "planar"}
NEEDS_TANGENT_3D = {"line", "line_friction"}
NEEDS_AXIS_3D = {"revolute", "prismatic"}
NEEDS_AXIS_2D = {"prismatic"}


class Known:
    """Which values of a mechanism are the file's own: all but those at the key paths in
    ``unknown`` (values that were rejected, and replaced by a default or a placeholder; keys that
    are not part of the format) and everything inside them."""

    def __init__(self, unknown: Iterable[Path] = ()):
        self.unknown = frozenset(tuple(p) for p in unknown)

    def value(self, path: Path) -> bool:
        """Whether the value at ``path`` is the file's (no key at or around it was replaced)."""
        return not self.unknown or not any(tuple(path[:n]) in self.unknown for n in range(len(path) + 1))

    def whole(self, path: Path) -> bool:
        """Whether the value at ``path`` and everything inside it are the file's."""
        n = len(path)
        return self.value(path) and not any(u[:n] == tuple(path) for u in self.unknown)

    def given(self, path: Path, value: Any) -> bool:
        """Whether the file gives the optional key at ``path``, valid (``value``) or rejected."""
        return value is not None or tuple(path) in self.unknown


def _vector_problems(
    vec: list[float] | None,
    path: Path,
    planar: bool | None,
    direction: bool,
    *,
    along_z: bool | None = False,
    zero_tol: float = 1e-12,
) -> list[Problem]:
    """Problems of one vector: its size for the file, a non-zero z in a planar file, zero length.

    ``along_z``: a planar revolute axis, which must be 3 numbers along z (checked later).
    ``None`` (for ``planar`` or ``along_z``): not known, and what depends on it is not checked.
    """
    if vec is None:
        return []
    if planar is False and len(vec) != 3:
        return [Problem(path, f"a spatial file (planar: false) needs 3 components, got {len(vec)}")]
    if planar and len(vec) == 3 and vec[2] != 0.0 and along_z is False:
        return [Problem(path, f"the third component must be 0 in a planar file, got {vec[2]!r}")]
    if direction and float(np.linalg.norm(vec)) <= zero_tol:
        return [Problem(path, "a direction must not be the zero vector")]
    return []


_SMALL_WEIGHT = "(the eigenvalues would leave the range of floating-point numbers; scale every weight up instead)"


def _weight_problems(
    spec: WeightSpec | None,
    path: Path,
    size: int | None,
    *,
    tol: float = 1e-12,
    diag_tol: float = 1e-15,
    min_weight: float = 1e-12,
) -> list[Problem]:
    """Problems of one weight: its size, symmetry and positive definiteness (``tol`` relative
    for a full matrix; ``diag_tol`` for the ratio of a diagonal's entries, which is exact), and a
    smallest eigenvalue of at least ``min_weight`` (with numbers up to 1e12, the eigenvalues of
    the indices then stay far from overflow and underflow). ``size`` ``None``: the size it must
    have is not known (it depends on a rejected value), and only the rest is checked."""
    if spec is None:
        return []
    if isinstance(spec, (int, float)):
        if spec <= 0:
            return [Problem(path, f"a scalar weight must be positive, got {spec}")]
        if spec < min_weight:
            return [Problem(path, f"a scalar weight must be at least {min_weight:g}, got {spec:g} {_SMALL_WEIGHT}")]
        return []
    if spec and isinstance(spec[0], list):
        rows = len(spec)
        if any(len(r) != rows for r in spec):  # type: ignore[arg-type]
            here = f" ({size}x{size} here)" if size is not None else ""
            return [Problem(path, f"a weight matrix must be square{here}")]
        if size is not None and rows != size:
            return [Problem(path, f"the weight matrix is {rows}x{rows}, expected {size}x{size}")]
        W = np.array(spec, dtype=float)
        scale = max(1.0, float(np.abs(W).max()))
        if not np.allclose(W, W.T, rtol=0.0, atol=tol * scale):
            i, j = np.unravel_index(int(np.argmax(np.abs(W - W.T))), W.shape)
            return [
                Problem(
                    path,
                    f"a weight matrix must be symmetric, but row {i + 1}, column {j + 1} is {float(W[i, j])!r} "
                    f"and row {j + 1}, column {i + 1} is {float(W[j, i])!r}",
                )
            ]
        eig = np.linalg.eigvalsh(W)
        if eig[0] <= 0:
            return [Problem(path, f"a weight matrix must be positive definite, but its smallest eigenvalue is {eig[0]:.6g}")]
        if eig[0] <= tol * eig[-1]:
            return [
                Problem(
                    path,
                    f"the weight matrix is numerically singular: its eigenvalues run from {eig[0]:.6g} to "
                    f"{eig[-1]:.6g}, a ratio below {tol:g}",
                )
            ]
        if eig[0] < min_weight:
            return [
                Problem(
                    path,
                    f"the smallest eigenvalue of a weight matrix must be at least {min_weight:g}, "
                    f"got {eig[0]:.6g} {_SMALL_WEIGHT}",
                )
            ]
        return []
    if size is not None and len(spec) != size:
        return [Problem(path, f"the diagonal weight has {len(spec)} entries, expected {size}")]
    diag = [float(v) for v in spec if isinstance(v, (int, float))]  # every item, by the model
    bad = [i for i, v in enumerate(diag) if v <= 0]
    if bad:
        return [Problem((*path, bad[0]), f"every diagonal weight must be positive, got {diag[bad[0]]!r}")]
    if diag and min(diag) < diag_tol * max(diag):
        return [
            Problem(
                path,
                f"the diagonal weight is numerically singular: its entries run from {min(diag):g} to "
                f"{max(diag):g}, a ratio below {diag_tol:g}",
            )
        ]
    small = [i for i, v in enumerate(diag) if v < min_weight]
    if small:
        value = diag[small[0]]
        return [Problem((*path, small[0]), f"every diagonal weight must be at least {min_weight:g}, got {value:g} {_SMALL_WEIGHT}")]
    return []


def _matrix_problems(matrix: Matrix4, path: Path, *, tol: float = 1e-5) -> list[Problem]:
    """Problems of a 4x4 homogeneous transform: its last row, and a rotation block (``tol``)."""
    M = np.array(matrix, dtype=float)
    R = M[:3, :3]
    if not np.allclose(M[3], [0, 0, 0, 1], rtol=0.0, atol=tol):
        return [Problem((*path, 3), f"the last row must be [0, 0, 0, 1], got {M[3].tolist()}")]
    error = float(np.abs(R @ R.T - np.eye(3)).max())
    if error > tol:
        return [
            Problem(
                path,
                f"the upper-left 3x3 block must be a rotation, but its rows are not orthonormal "
                f"(R R^T differs from I by {error:.3g}; allowed {tol:g})",
            )
        ]
    if np.linalg.det(R) < 0:
        return [Problem(path, "the upper-left 3x3 block must be a rotation, but it is a reflection (det -1)")]
    return []


def _duplicates(names: list[str], paths: list[Path], what: str) -> list[Problem]:
    """A problem at each repeated name, naming where it was first given."""
    first: dict[str, Path] = {}
    problems = []
    for name, path in zip(names, paths, strict=True):
        if name in first:
            where = dotted_path(first[name])
            problems.append(Problem(path, f"duplicate {what} name {name!r} (already used at {where}); names must be unique"))
        else:
            first[name] = path
    return problems


def _needed(type_: str, planar: bool) -> list[str]:
    """The direction keys that a contact type needs (``docs/conventions.md``, "The paper, as implemented")."""
    needs = []
    if type_ in (NEEDS_NORMAL_2D if planar else NEEDS_NORMAL_3D):
        needs.append("normal")
    if not planar and type_ in NEEDS_TANGENT_3D:
        needs.append("tangent")
    if type_ in (NEEDS_AXIS_2D if planar else NEEDS_AXIS_3D):
        needs.append("axis")
    return needs


_MEANING = {
    "normal": "the contact normal z_i",
    "tangent": "the contact line x_i, not parallel to the normal",
    "axis": "the joint axis z_i",
}


def _plain(node: Any) -> Any:
    """A mechanism's values as nested dicts and lists, in field order (``model_dump``)."""
    if hasattr(node, "__pydantic_fields_set__"):
        return {name: _plain(value) for name, value in vars(node).items()}
    if isinstance(node, list):
        return [_plain(v) for v in node]
    return node


def _magnitude_problems(value: Any, path: Path, max_abs: float, min_abs: float = 0.0) -> list[Problem]:
    """A problem at every number whose magnitude is over ``max_abs`` (the analysis would
    overflow) or, not being 0, under ``min_abs`` (it would underflow: the squares of lengths of
    1e-160 are 0)."""
    if isinstance(value, dict):
        return [p for k, v in value.items() for p in _magnitude_problems(v, (*path, k), max_abs, min_abs)]
    if isinstance(value, list):
        return [p for i, v in enumerate(value) for p in _magnitude_problems(v, (*path, i), max_abs, min_abs)]
    if isinstance(value, float) and abs(value) > max_abs:
        return [Problem(path, f"{value:g} is too large: numbers must lie within ±{max_abs:g}")]
    if isinstance(value, float) and 0.0 < abs(value) < min_abs:
        return [Problem(path, f"{value:g} is too small: a number must be 0 or at least {min_abs:g} in magnitude")]
    return []


def _size_problems(mech: Mechanism, known: Known, max_joints: int, max_contacts: int) -> list[Problem]:
    """A problem when the mechanism is too large for the dense analysis, whose time and memory
    grow with the cube of the number of joints and contact rows (500 joints and 100 contacts
    take a few seconds; ten times more, hours and gigabytes). Joints in a list that was
    rejected are not counted: the count is then a lower bound."""
    problems = []
    n_joints = sum(len(limb.joints) for limb in mech.limbs)
    counted = known.value(("limbs",)) and all(known.value(("limbs", i, "joints")) for i in range(len(mech.limbs)))
    if n_joints > max_joints:
        problems.append(
            Problem(
                ("limbs",),
                f"the mechanism has {'' if counted else 'at least '}{n_joints} joints; at most {max_joints} "
                "can be analysed (the cost of the analysis grows with the cube of their number)",
            )
        )
    if len(mech.contacts) > max_contacts:
        problems.append(
            Problem(
                ("contacts",),
                f"the mechanism has {len(mech.contacts)} contacts; at most {max_contacts} can be analysed "
                "(the cost of the analysis grows with the cube of their number)",
            )
        )
    return problems


def _reference_problems(mech: Mechanism, known: Known) -> list[Problem]:
    """Duplicate names, unknown limbs, and link indices out of range, among the names and
    indices that are known. A limb is unknown only if every limb's name is known."""

    def named(names: list[str], paths: list[Path], what: str) -> list[Problem]:
        kept = [(n, p) for n, p in zip(names, paths, strict=True) if known.value(p)]
        return _duplicates([n for n, _ in kept], [p for _, p in kept], what)

    limb_paths: list[Path] = [("limbs", i, "name") for i in range(len(mech.limbs))]
    problems = named([lb.name for lb in mech.limbs], limb_paths, "limb")
    problems += named(
        [j.name for _, _, j in mech.joints], [("limbs", i, "joints", k, "name") for i, k, _ in mech.joints], "joint"
    )
    problems += named(
        [c.name for c in mech.contacts], [("contacts", i, "name") for i in range(len(mech.contacts))], "contact"
    )
    every_name = known.value(("limbs",)) and all(known.value(p) for p in limb_paths)
    limbs = {lb.name: (i, lb) for i, lb in enumerate(mech.limbs) if known.value(limb_paths[i])}
    for c_idx, c in enumerate(mech.contacts):
        if not known.value(("contacts", c_idx, "limb")):
            continue
        found = limbs.get(c.limb)
        if found is None:
            if every_name:
                names = ", ".join(repr(n) for n in limbs)
                problems.append(Problem(("contacts", c_idx, "limb"), f"unknown limb {c.limb!r} (known: {names})"))
            continue
        i, limb = found
        counted = known.value(("limbs", i, "joints"))
        # a named link is looked for only among joints all read (a rejected joint may be its `child`)
        all_read = counted and known.whole(("limbs", i, "joints"))
        if isinstance(c.link, str) and all_read and known.value(("contacts", c_idx, "link")) and limb.link_index(c.link) is None:
            links = [n for n in limb.link_names if n is not None]
            has = f"its links: {', '.join(repr(n) for n in links)}" if links else (
                "its links have no names (a `child` of a joint names one); give the link's index "
                f"0..{len(limb.joints)}"
            )
            problems.append(Problem(("contacts", c_idx, "link"), f"limb {limb.name!r} has no link {c.link!r} ({has})"))
        if isinstance(c.link, int) and counted and known.value(("contacts", c_idx, "link")) and not 0 <= c.link <= len(limb.joints):
            problems.append(
                Problem(
                    ("contacts", c_idx, "link"),
                    f"link {c.link} is out of range: limb {limb.name!r} has links 0..{len(limb.joints)} "
                    "(0 is its base, k is moved by joints 1..k)",
                )
            )
    return problems


_DH_KEYS = ("a", "alpha")
_URDF_KEYS = ("origin", "axis", "mimic")
_LIMITS = ("position_limit", "velocity_limit", "torque_limit")
_ACTUATED = "true: driven by an actuator; false: passive (free)"


def _joint_problems(mech: Mechanism, known: Known) -> list[Problem]:
    """The keys a joint may and must have for its limb's convention and its type; mimic joints'
    leaders; limits in order."""
    problems: list[Problem] = []
    motions = {j.name: j for _, _, j in mech.joints if j.type != "fixed"}
    # a leader is unknown only if every joint is the file's (a rejected limb may hold it)
    every = known.value(("limbs",)) and all(known.whole(("limbs", i)) for i in range(len(mech.limbs)))
    for i, k, j in mech.joints:
        path: Path = ("limbs", i, "joints", k)
        if known.value(path) and known.value(("limbs", i, "convention")) and known.value((*path, "type")):
            given = {key for key in j.model_fields_set if known.given((*path, key), getattr(j, key))}
            problems += _joint_keys(j, path, mech.limbs[i].convention == "urdf", given, motions, known, every)
    return problems


def _joint_keys(
    j: Any, path: Path, urdf: bool, given: set[str], motions: dict[str, Any], known: Known, every: bool
) -> list[Problem]:
    """The problems of one joint (:func:`_joint_problems`); ``given``: its keys in the file;
    ``every``: whether every joint of the file is known (else an unknown leader is not reported)."""
    problems = []
    if not urdf:
        if j.type == "fixed":
            return [Problem((*path, "type"), "a fixed joint needs `convention: urdf` on its limb (a DH joint is revolute or prismatic)")]
        problems += [
            Problem((*path, key), f"`{key}` is a key of `convention: urdf` limbs; a DH joint is placed by theta, d, a and alpha")
            for key in _URDF_KEYS
            if key in given
        ]
    else:
        problems += [
            Problem((*path, key), f"`{key}` is a DH key; a joint of a `convention: urdf` limb is placed by `origin` and `axis`")
            for key in _DH_KEYS
            if key in given
        ]
    if j.type == "fixed":
        return problems + [
            Problem((*path, key), f"a fixed joint has no `{key}` (it does not move)")
            for key in ("actuated", "theta", "d", "axis", "mimic", *_LIMITS)
            if key in given
        ]
    value, other = ("theta", "d") if j.type == "revolute" else ("d", "theta")
    if urdf and other in given:
        problems.append(Problem((*path, other), f"a {j.type} joint's value is `{value}`; place the joint with `origin`"))
    if j.mimic is not None and known.whole((*path, "mimic")):
        leader = j.mimic.joint
        problems += [
            Problem((*path, key), f"a mimic joint follows {leader!r}: it has no `{key}` of its own")
            for key in ("actuated", value)
            if key in given
        ]
        lead = motions.get(leader)
        where = (*path, "mimic", "joint")
        if lead is None:
            names = ", ".join(repr(n) for n, m in motions.items() if m.mimic is None)
            if every:
                problems.append(Problem(where, f"unknown joint {leader!r} (joints that move on their own: {names})"))
        elif lead.mimic is not None or lead is j:
            from .urdf import mimic_cycle

            cycle = mimic_cycle(j.name, {n: m.mimic.joint for n, m in motions.items() if m.mimic is not None})
            why = f"the mimic joints form a cycle ({' -> '.join(cycle)})" if cycle else f"{leader!r} follows a joint itself"
            problems.append(Problem(where, f"{why}; a mimic joint follows a joint that moves on its own"))
        elif lead.type != j.type:
            problems.append(Problem(where, f"a {j.type} joint cannot follow the {lead.type} joint {leader!r}"))
    elif j.mimic is None and "actuated" not in given and known.value((*path, "actuated")):
        problems.append(Problem((*path, "actuated"), f"the required key 'actuated' is missing: {_ACTUATED}"))
    if known.whole((*path, "axis")):
        problems += _vector_problems(j.axis, (*path, "axis"), None, True)
    return problems + _limit_problems(j, path, known)


def _limit_problems(j: Any, path: Path, known: Known) -> list[Problem]:
    """``position_limit`` ``[lower, upper]`` with lower < upper; the actuator limits a positive
    number or ``[min, max]`` with min < max."""
    problems = []
    for key in _LIMITS:
        limit = getattr(j, key)
        if limit is None or not known.whole((*path, key)):
            continue
        if isinstance(limit, list):
            if not limit[0] < limit[1]:
                problems.append(Problem((*path, key), f"[{limit[0]:g}, {limit[1]:g}]: the first must be less than the second"))
        elif limit <= 0:
            problems.append(Problem((*path, key), f"{limit:g}: a limit must be positive (or [min, max])"))
    return problems


def _friction_problems(mech: Mechanism, known: Known, planar: bool | None, d: int | None) -> list[Problem]:
    """Friction data where it means something (``docs/closure.md``): ``friction`` on the contact
    types with a friction cone (``point`` only 0: it is frictionless), non-negative;
    ``torsional_friction`` on a spatial ``soft_finger``; a normal on a ``hard_finger`` with friction;
    the object's ``load`` of ``d`` components."""
    from .friction import FRICTION_TYPES

    problems: list[Problem] = []
    for c_idx, c in enumerate(mech.contacts):
        path: Path = ("contacts", c_idx)
        if not known.value(path) or not known.value((*path, "type")):
            continue
        for key in ("friction", "torsional_friction"):
            value = getattr(c, key)
            if value is None or not known.value((*path, key)):
                continue
            if value < 0:
                problems.append(Problem((*path, key), f"{value:g}: a friction coefficient must be 0 or more"))
            elif c.type not in FRICTION_TYPES:
                problems.append(Problem(
                    (*path, key), f"a {c.type!r} contact has no friction cone (friction is for "
                    f"{', '.join(FRICTION_TYPES)}; a {c.type!r} contact transmits its rows both ways)"))
            elif key == "friction" and c.type == "point" and value != 0:
                problems.append(Problem((*path, key), f"{value:g}: a 'point' contact is frictionless (0); "
                                        "a contact with friction is a 'hard_finger' (or 'soft_finger')"))
            elif key == "torsional_friction" and (c.type != "soft_finger" or planar):
                problems.append(Problem((*path, key), "torsional friction is for a 'soft_finger' contact of a spatial file "
                                        "(a planar soft finger transmits no torsional moment)"))
        if (c.friction is not None and c.type == "hard_finger" and known.value((*path, "friction"))
                and not known.given((*path, "normal"), c.normal)):
            problems.append(Problem(path, "a 'hard_finger' contact with friction needs `normal` (the contact normal z_i, into the object)"))
    load = mech.object.load if known.value(("object",)) else None
    if load is not None and d is not None and known.whole(("object", "load")) and len(load) != d:
        problems.append(Problem(("object", "load"), f"a load has {d} components (a wrench at p, task coordinates), not {len(load)}"))
    friction_given = any(known.given(("contacts", i, key), getattr(c, key)) for i, c in enumerate(mech.contacts)
                         for key in ("friction", "torsional_friction"))
    if (load is not None and known.value(("object", "load")) and not friction_given
            and all(known.whole(("contacts", i)) for i in range(len(mech.contacts))) and known.whole(("contacts",))):
        problems.append(Problem(("object", "load"), "a load is balanced by the friction analysis, and no contact gives "
                                "`friction` (or `torsional_friction`): give the contacts' friction coefficients "
                                "(0 for frictionless) or remove the load (docs/closure.md)"))
    return problems


def semantic_problems(
    mech: Mechanism,
    *,
    unknown: Iterable[Path] = (),
    zero_tol: float = 1e-12,
    parallel_tol: float = 1e-6,
    rotation_tol: float = 1e-5,
    max_abs: float = 1e12,
    min_abs: float = 1e-100,
    max_joints: int = 500,
    max_contacts: int = 100,
) -> list[Problem]:
    """Every problem that involves more than one key: names, references, sizes, directions.

    ``unknown`` lists the key paths whose values were rejected and replaced (see :class:`Known`):
    a check that needs one of them is left out. ``zero_tol`` is the length below which a direction
    counts as zero, ``parallel_tol`` the sine of
    the angle below which a tangent counts as parallel to its normal, ``rotation_tol`` the
    tolerance of the check that a base matrix is a rigid transform (loose enough for entries
    rounded to 6 decimals), and ``max_abs`` the largest
    magnitude of any number (beyond it, products in the analysis overflow), ``min_abs`` the
    smallest magnitude of a number other than 0 and the weights (below it, they underflow; the
    weights have their own lower bound, ``min_weight`` of :func:`_weight_problems`), ``max_joints`` and
    ``max_contacts`` the largest mechanism analysed (in bounded time and memory). Planarity of the joint
    axes, which needs the kinematics, is checked in :func:`manipcli.kinematics.forward_kinematics`.
    """
    known = Known(unknown)
    numbers = _plain(mech)
    weights = numbers.pop("weights", {})
    out_of_range = [
        p
        for p in _magnitude_problems(numbers, (), max_abs, min_abs) + _magnitude_problems(weights, ("weights",), max_abs)
        if known.value(p.path)
    ]
    # the checks below would compute with these numbers: they count as unknown there
    known = Known([*known.unknown, *(p.path for p in out_of_range)])
    problems = out_of_range + _size_problems(mech, known, max_joints, max_contacts) + _reference_problems(mech, known)
    problems += _joint_problems(mech, known)
    planar = mech.planar if known.value(("planar",)) else None

    if known.whole(("object", "position")):
        problems += _vector_problems(mech.object.position, ("object", "position"), planar, False)
    for i, limb in enumerate(mech.limbs):
        base = limb.base
        path: Path = ("limbs", i, "base")
        if not known.value(path):
            continue
        if known.given((*path, "matrix"), base.matrix):
            given = [key for key in ("position", "rpy") if known.given((*path, key), getattr(base, key))]
            if given:
                problems.append(
                    Problem((*path, "matrix"), f"give either matrix or position/rpy, not both (drop `{given[0]}` or `matrix`)")
                )
            elif base.matrix is not None and known.whole((*path, "matrix")):
                problems += _matrix_problems(base.matrix, (*path, "matrix"), tol=rotation_tol)
        if known.whole((*path, "position")):
            problems += _vector_problems(base.position, (*path, "position"), planar, False, zero_tol=zero_tol)

    for c_idx, c in enumerate(mech.contacts):
        path = ("contacts", c_idx)
        if not known.value(path):
            continue
        type_ = c.type if known.value((*path, "type")) else None
        for key in ("position", "normal", "tangent", "axis"):
            if not known.whole((*path, key)):
                continue
            along_z = (type_ == "revolute" if type_ is not None else None) if key == "axis" else False
            problems += _vector_problems(
                getattr(c, key), (*path, key), planar, key != "position", along_z=along_z, zero_tol=zero_tol
            )
        if type_ is None:
            continue
        if planar is None:  # what a planar and a spatial file both need
            needs = [key for key in _needed(type_, True) if key in _needed(type_, False)]
        else:
            needs = _needed(type_, planar)
        for key in needs:
            if not known.given((*path, key), getattr(c, key)):
                problems.append(Problem(path, f"a {c.type!r} contact needs `{key}` ({_MEANING[key]})"))
        whole = known.whole((*path, "normal")) and known.whole((*path, "tangent"))
        if c.normal is not None and c.tangent is not None and "tangent" in needs and whole:
            z = as3(c.normal)
            x = as3(c.tangent)
            nz, nx = float(np.linalg.norm(z)), float(np.linalg.norm(x))
            if nz > zero_tol and nx > zero_tol and float(np.linalg.norm(np.cross(z, x))) <= parallel_tol * nz * nx:
                problems.append(
                    Problem((*path, "tangent"), "the tangent is parallel to the normal; it must lie across it")
                )

    d = None if planar is None else 3 if planar else 6
    problems += _friction_problems(mech, known, planar, d)
    counted = known.value(("limbs",)) and all(known.value(("limbs", i, "joints")) for i in range(len(mech.limbs)))
    if counted and all(known.value(("limbs", i, "joints", k, "actuated")) for i, k, _ in mech.joints):
        q_a: int | None = sum(1 for _, _, j in mech.joints if j.actuated)
    else:
        q_a = None
    sizes = {"Wu": d, "Wq": q_a, "Ww": d, "Wtau": q_a}
    for key, size in sizes.items():
        if known.whole(("weights", key)):
            problems += _weight_problems(getattr(mech.weights, key), ("weights", key), size, tol=zero_tol)
    problems += _compliance_problems(mech, known, planar, zero_tol)
    return problems


# --- compliance (manipcli.compliance): stiffness, preload, Wt ---------------------------------


def _compliance_problems(mech: Mechanism, known: Known, planar: bool | None, zero_tol: float) -> list[Problem]:
    """The stiffnesses and preloads: a contact's sizes (its constrained components), symmetric
    positive definite matrices, joints' stiffnesses not negative and only on joint variables."""
    from .selectors import selector_labels

    problems: list[Problem] = []
    rows: list[int | None] = []
    for c_idx, c in enumerate(mech.contacts):
        path: Path = ("contacts", c_idx)
        size = None
        if planar is not None and known.value(path) and known.value((*path, "type")):
            f, m = selector_labels(c.type, planar)
            size = len(f) + len(m)
        rows.append(size)
        if not known.value(path):
            continue
        if c.stiffness is not None and known.whole((*path, "stiffness")):
            problems += [
                Problem(p.path, p.message.replace("weight", "stiffness"))
                for p in _weight_problems(c.stiffness, (*path, "stiffness"), size, tol=zero_tol)
            ]
        if c.preload is not None and known.whole((*path, "preload")) and size is not None and len(c.preload) != size:
            problems.append(
                Problem(
                    (*path, "preload"),
                    f"a {c.type!r} contact has {size} constrained component(s) "
                    f"({', '.join(sum(selector_labels(c.type, bool(planar)), []))}), so its preload has {size} "
                    f"number(s), got {len(c.preload)}",
                )
            )
    for i, k, j in mech.joints:
        path = ("limbs", i, "joints", k, "stiffness")
        if j.stiffness is None or not known.value(path):
            continue
        if j.stiffness < 0:
            problems.append(Problem(path, f"a joint's stiffness must be positive or 0 (free), got {j.stiffness:g}"))
        elif j.type == "fixed" or j.mimic is not None:
            problems.append(Problem(path, "only a joint with a variable of its own has a stiffness (not a fixed or mimic joint)"))
    if mech.weights.Wt is not None and known.whole(("weights", "Wt")):
        t = None if any(r is None for r in rows) else sum(r for r in rows if r is not None)
        problems += _weight_problems(mech.weights.Wt, ("weights", "Wt"), t, tol=zero_tol)
    return problems


def angle_warnings(mech: Mechanism, *, max_angle: float = 2 * math.pi, rtol: float = 1e-5) -> list[Problem]:
    """The angles of a file in radians that are more than a full turn in magnitude: likely
    degrees (a unit slip). The angles are the DH ``theta`` and ``alpha`` of every joint and the
    base ``rpy``; ``rtol`` lets a full turn written to a few digits (6.2832) pass. A file in
    degrees is not looked at: there, any value may be meant."""
    if mech.angle_unit != "rad":
        return []
    angles: list[tuple[Path, float]] = []
    for i, limb in enumerate(mech.limbs):
        if limb.base.rpy is not None:
            angles += [(("limbs", i, "base", "rpy", k), v) for k, v in enumerate(limb.base.rpy)]
        for k, j in enumerate(limb.joints):
            angles += [(("limbs", i, "joints", k, "theta"), j.theta), (("limbs", i, "joints", k, "alpha"), j.alpha)]
            if j.origin is not None:
                angles += [(("limbs", i, "joints", k, "origin", "rpy", m), v) for m, v in enumerate(j.origin.rpy)]
    return [
        Problem(
            path,
            f"{value:.10g} rad is more than a full turn (2π): if the angles of this file are in degrees, "
            "write `angle_unit: deg`",
        )
        for path, value in angles
        if abs(value) > max_angle * (1 + rtol)
    ]


def limit_warnings(mech: Mechanism, written: Mechanism | None = None) -> list[Problem]:
    """What a joint's limits make doubtful, in file units: a joint value outside its
    ``position_limit`` (a configuration the joint cannot take), and, in ``written`` (the file as
    written, before its URDF limbs were read: their limits are the URDF's), a
    ``velocity_limit`` or ``torque_limit`` on a passive joint, which no polytope uses (only
    actuators' limits bound them), so that a joint wrongly marked passive shows."""
    problems = []
    for i, k, j in mech.joints:
        if j.position_limit is None or j.type == "fixed" or j.mimic is not None:
            continue
        key, value = ("theta", j.theta) if j.type == "revolute" else ("d", j.d)
        lower, upper = j.position_limit
        slack = 1e-12 * max(1.0, abs(lower), abs(upper))
        if not lower - slack <= value <= upper + slack:
            unit = f" {mech.angle_unit}" if j.type == "revolute" else ""
            problems.append(
                Problem(
                    ("limbs", i, "joints", k, key),
                    f"{value:.10g}{unit} is outside the joint's position_limit [{lower:.10g}, {upper:.10g}]: "
                    "a configuration the joint cannot take (the analysis is done there all the same)",
                )
            )
    for i, k, j in (written or mech).joints:
        if j.actuated is False:
            problems += [
                Problem(
                    ("limbs", i, "joints", k, key),
                    f"a passive joint (actuated: false) has no actuator, and its {key} is not used (only "
                    "actuated joints' limits bound the polytopes): if the joint is driven, write `actuated: true`",
                )
                for key in ("velocity_limit", "torque_limit")
                if getattr(j, key) is not None
            ]
    return problems
