"""Design sweeps (``manip design``): a grid of design parameters, a sweep of each design over
its configurations, and one row of global indices per design.

Each design is the mechanism file with some of its geometry changed (:class:`Param`: a DH key
of a joint, a limb's base position); its configurations are the sweep's (``--vary``), closed
and analysed as ``manip sweep`` does (:class:`manipcli.sweep.Sweep`). Over the closed points
``W`` of a design (docs/design.md):

- ``gci``: the global conditioning index of Gosselin and Angeles (ASME J. Mech. Des. 113(3),
  1991), ``∫_W (1/κ) dW / ∫_W dW``, ``κ`` the condition number of the kinematic index
  (``1/κ`` its ``isotropy``, σ_min/σ_max of its semi-axes; with ``--task``, of the projected
  index);
- ``workspace``: ``∫_W dW``, the workspace's area (volume, length) swept by the reference point;
- ``<index>.mean_volume``: ``∫_W volume dW / ∫_W dW`` of each index;
- ``good_fraction``: the share of ``∫_W dW`` where ``1/κ`` exceeds ``threshold``.

``dW``: on a grid of joints, the task-space measure of each point's cell, ``|det ∂x/∂q|`` (for
fewer joints than task coordinates, ``√det(JᵀJ)`` of ``J = ∂x/∂q``: the measure of the image)
times the trapezoid weights of the grid in joint space, ``x`` the reference point's position,
``∂x/∂q`` by central differences along the grid (one-sided at its edges); a point with a
neighbour that did not close has no ``dW`` (it is left out). On a grid of the object's pose
(``object.x``, ...), the points are weighted equally: every closed point's ``dW`` is the cell of
the grid, the product of its steps (a one-value axis counts 1), so the GCI is the mean of
``1/κ`` over the closed points and the workspace their count times the cell.
"""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import AnalysisError, ManipError

MAX_DESIGNS = 10_000
"""Most designs of one ``manip design`` (the product of the ``--param`` grids)."""
MAX_DESIGN_POINTS = 2_000_000
"""Most configurations analysed by one ``manip design``: designs × points of the ``--vary`` grid."""

DH_KEYS = ("a", "d", "alpha", "theta")
BASE_KEYS = ("x", "y", "z")
URDF_KEYS = ("origin.x", "origin.y", "origin.z", "origin.roll", "origin.pitch", "origin.yaw", "axis.x", "axis.y", "axis.z")
"""The keys of a joint in the URDF form (a ``convention: urdf`` limb, or a limb read from a URDF
file): the components of its ``origin``'s ``xyz`` (x, y, z: lengths) and ``rpy`` (roll, pitch,
yaw: angles in the file's ``angle_unit``), and of its ``axis`` (as written; the axis is made a
unit vector)."""
_URDF_PLACES = {"origin.x": ("origin", "xyz", 0), "origin.y": ("origin", "xyz", 1), "origin.z": ("origin", "xyz", 2),
                "origin.roll": ("origin", "rpy", 0), "origin.pitch": ("origin", "rpy", 1), "origin.yaw": ("origin", "rpy", 2),
                "axis.x": ("axis", None, 0), "axis.y": ("axis", None, 1), "axis.z": ("axis", None, 2)}
ANGLE_KEYS = ("alpha", "theta", "origin.roll", "origin.pitch", "origin.yaw")
"""The keys whose values are angles (in the file's ``angle_unit``)."""
_PARAM = re.compile(r"^\s*([^=\s]+)\s*=\s*(.*)$")


class AssemblyError(AnalysisError):
    """A design whose chains cannot close at the file's actuated joint values with the file's
    object: its row has no closed point, and a note says why."""


class ParamError(ValueError):
    """A ``--param`` that cannot be used: its text and what is wrong."""


class ParamMismatch(AnalysisError):
    """A ``--param`` that does not fit the mechanism file (a limb, joint or key it does not have):
    ``path`` the key path in the file where it fails (for a limb read from a URDF file, its
    ``urdf`` key), ``reason`` what is wrong."""

    def __init__(self, path: tuple[str | int, ...], reason: str):
        self.path, self.reason = path, reason
        super().__init__(reason)


@dataclass(frozen=True)
class Param:
    """One design parameter: ``limb``, ``joint`` (``None``: the limb's base), ``key`` (a DH key,
    or ``x``/``y``/``z`` of the base position), ``values`` in the file's units (angles in its
    ``angle_unit``)."""

    text: str
    limb: str
    joint: str | None
    key: str  # a DH key, a URDF-form key (URDF_KEYS: "origin.x", ...), or x/y/z of the base
    values: np.ndarray

    @property
    def name(self) -> str:
        return f"{self.limb}.{'base' if self.joint is None else self.joint}.{self.key}"

    @classmethod
    def parse(cls, text: str) -> Param:
        """``LIMB.JOINT.KEY=START:STOP:N`` (``KEY`` one of a, d, alpha, theta, or of the URDF
        form, :data:`URDF_KEYS`: ``origin.x``, ...) or ``LIMB.base.x=START:STOP:N`` (x, y, z);
        ``ParamError`` otherwise. A joint's name may hold dots (the key is the last part, or
        the last two for the URDF form)."""
        from .sweep.grid import Vary

        m = _PARAM.match(text)
        if not m:
            raise ParamError(f"{text!r} is not LIMB.JOINT.KEY=START:STOP:N")
        name, rest = m.groups()
        parts = name.split(".")
        if len(parts) > 3 and parts[-2] in ("origin", "axis"):  # LIMB.JOINT.origin.x
            parts = [parts[0], ".".join(parts[1:-2]), ".".join(parts[-2:])]
        elif len(parts) > 3 and parts[1] != "base":  # a joint named with dots
            parts = [parts[0], ".".join(parts[1:-1]), parts[-1]]
        if len(parts) != 3 or not all(parts):
            raise ParamError(f"{text!r}: name LIMB.JOINT.KEY (e.g. A.j1.a or A.j2.origin.x) or LIMB.base.x")
        try:
            grid = Vary.parse(f"p={rest}")
        except ValueError as exc:
            said = str(exc).replace(repr(f"p={rest}"), repr(text))
            if said == f"{text!r} is not JOINT=START:STOP:N":
                said = f"{text!r} is not LIMB.JOINT.KEY=START:STOP:N"
            raise ParamError(said) from None
        limb, joint, key = parts
        if joint == "base":
            if key not in BASE_KEYS:
                raise ParamError(f"{text!r}: a base's key is x, y or z (its position), not {key!r}")
            return cls(text, limb, None, key, grid.values)
        if key not in DH_KEYS and key not in URDF_KEYS:
            raise ParamError(
                f"{text!r}: a joint's key is one of {', '.join(DH_KEYS)} (DH), or of the URDF form "
                f"{', '.join(URDF_KEYS)}, not {key!r}"
            )
        return cls(text, limb, joint, key, grid.values)


def check_params(params: Sequence[Param], points: int) -> int:
    """The number of designs; ``ParamError`` past :data:`MAX_DESIGNS` or
    :data:`MAX_DESIGN_POINTS`, or for a parameter named twice."""
    seen: set[str] = set()
    for p in params:
        if p.name in seen:
            raise ParamError(f"{p.text!r}: {p.name} is given twice")
        seen.add(p.name)
    designs = math.prod(len(p.values) for p in params)
    if designs > MAX_DESIGNS:
        raise ParamError(f"{designs:,} designs; a design sweep has at most {MAX_DESIGNS:,}")
    if designs * points > MAX_DESIGN_POINTS:
        raise ParamError(
            f"{designs:,} designs of {points:,} points each ({designs * points:,} configurations); "
            f"a design sweep analyses at most {MAX_DESIGN_POINTS:,}"
        )
    return designs


def designed(data: dict[str, Any], params: Sequence[Param], values: Sequence[float]) -> dict[str, Any]:
    """The mechanism data ``data`` (a mechanism file as YAML data) with each parameter set to
    its value; :class:`ParamMismatch` (an ``AnalysisError``) for a limb or joint it does not
    have, a key that is the joint's own variable, a key of the other form (a DH key of a joint
    of the URDF form, or the reverse; an axis of a fixed joint), or a base given as a matrix.
    A limb read from a URDF file (``urdf:``) takes parameters once written in the URDF form
    (:func:`urdf_written`); here it is an error. The design is then assembled by
    :func:`reassembled`."""
    out = copy.deepcopy(data)
    limbs = out.get("limbs") or []
    for p, v in zip(params, values, strict=True):
        at = next((i for i, lb in enumerate(limbs) if isinstance(lb, dict) and lb.get("name") == p.limb), None)
        if at is None:
            names = ", ".join(str(lb.get("name")) for lb in limbs if isinstance(lb, dict))
            raise ParamMismatch(("limbs",), f"--param {p.text}: no limb named {p.limb!r} (limbs: {names})")
        limb = limbs[at]
        if "urdf" in limb:
            raise ParamMismatch(("limbs", at, "urdf"), f"--param {p.text}: limb {p.limb!r} is read from a URDF file: "
                                "write its joints out first (manipcli.design.urdf_written)")
        if p.joint is None:
            base = limb.setdefault("base", {})
            if "matrix" in base:
                raise ParamMismatch(("limbs", at, "base", "matrix"),
                                    f"--param {p.text}: limb {p.limb!r} gives its base as a matrix; give it a position")
            pos = list(base.get("position", [0.0, 0.0, 0.0]))
            pos += [0.0] * (3 - len(pos))
            axis = BASE_KEYS.index(p.key)
            if out.get("planar") and axis == 2 and v != 0:
                raise ParamMismatch(("limbs", at, "base"), f"--param {p.text}: a planar mechanism's base has z = 0")
            pos[axis] = float(v)
            base["position"] = pos
            continue
        joints = limb.get("joints") or []
        k = next((k for k, j in enumerate(joints) if isinstance(j, dict) and j.get("name") == p.joint), None)
        if k is None:
            names = ", ".join(str(j.get("name")) for j in joints if isinstance(j, dict))
            raise ParamMismatch(("limbs", at, "joints"), f"--param {p.text}: limb {p.limb!r} has no joint {p.joint!r} (joints: {names})")
        joint = joints[k]
        _set_key(joint, p, float(v), limb.get("convention") == "urdf", ("limbs", at, "joints", k))
    return out


def _set_key(joint: dict[str, Any], p: Param, v: float, urdf: bool, path: tuple[str | int, ...]) -> None:
    """Set ``p``'s key of ``joint`` (of a limb in the URDF form when ``urdf``) to ``v``."""
    kind = joint.get("type")
    variable = "d" if kind == "prismatic" else "theta"
    if p.key == variable and kind != "fixed":
        raise ParamMismatch((*path, p.key), f"--param {p.text}: {p.key} is the joint variable of {p.joint!r}; vary it with --vary")
    if p.key in DH_KEYS:
        if urdf:
            raise ParamMismatch(path, f"--param {p.text}: {p.joint!r} is {_URDF_FORM_JOINT}, placed by "
                                f"`origin` and `axis`: its keys are {', '.join(_urdf_keys(kind))}, not the DH key {p.key!r}")
        joint[p.key] = v
        return
    if not urdf:
        raise ParamMismatch(path, f"--param {p.text}: {p.joint!r} is a DH joint (placed by theta, d, a and alpha): its keys are "
                            f"{', '.join(k for k in DH_KEYS if k != variable)}, not {p.key!r} of the URDF form")
    if p.key not in _urdf_keys(kind):
        raise ParamMismatch(path, f"--param {p.text}: {p.joint!r} is a fixed joint, which has no axis: its keys are "
                            f"{', '.join(_urdf_keys(kind))}")
    first, second, i = _URDF_PLACES[p.key]
    if second is None:  # the axis, URDF's default [1, 0, 0]
        vec = [float(x) for x in joint.get("axis") or [1.0, 0.0, 0.0]]
        vec[i] = v
        joint["axis"] = vec
        return
    origin = joint.setdefault("origin", {})
    vec = [float(x) for x in origin.get(second) or [0.0, 0.0, 0.0]]
    vec[i] = v
    origin[second] = vec


_URDF_FORM_JOINT = "a joint of a `convention: urdf` limb"


def _urdf_keys(kind: Any) -> list[str]:
    """The parameters a joint of the URDF form takes: its origin's, and its axis's unless it is fixed."""
    return [k for k in URDF_KEYS if kind != "fixed" or not k.startswith("axis.")]


def key_value(joint: dict[str, Any], key: str) -> float:
    """The value in the file of a joint's key (DH or URDF form; its default where not given)."""
    if key in DH_KEYS:
        return float(joint.get(key, 0.0))
    first, second, i = _URDF_PLACES[key]
    if second is None:
        return float((joint.get("axis") or [1.0, 0.0, 0.0])[i])
    return float(((joint.get("origin") or {}).get(second) or [0.0, 0.0, 0.0])[i])


def urdf_written(data: dict[str, Any], file: str) -> dict[str, Any]:
    """``data`` with each limb read from a URDF file (``urdf:``) written out as the loader reads
    it: a limb in the ``convention: urdf`` form (``base_link``, its joints named as the URDF
    names them with the limb's ``prefix``, their origins, axes, values, limits and which are
    passive), so that the design parameters of its joints are those of the URDF form
    (``A.l_panda_joint4.origin.x``) and each design loads without the URDF file. ``file``: the
    mechanism file, against which a relative URDF path is read. ``data`` itself if it has no
    such limb; an :class:`~manipcli.errors.InputError` if it does not load."""
    limbs = data.get("limbs") if isinstance(data, dict) else None
    if not isinstance(limbs, list) or not any(isinstance(lb, dict) and "urdf" in lb for lb in limbs):
        return data
    from .loader import load_data

    mech = load_data(data, file).mechanism
    out = copy.deepcopy(data)
    for i, lb in enumerate(limbs):
        if isinstance(lb, dict) and "urdf" in lb:
            out["limbs"][i] = mech.limbs[i].model_dump(exclude_unset=True)
    if mech.length_unit is not None:
        out["length_unit"] = mech.length_unit  # metres, as the URDF limbs said
    return out


class _Assembled:
    """A designed structure seen by :class:`~manipcli.closure.Closure` with the object of
    another (the original file's): its contacts' places on the object and its reference point
    are the original's, everything else the design's."""

    def __init__(self, designed: Any, original: Any):
        self._designed, self._original, self._first = designed, original, True

    def __getattr__(self, name: str) -> Any:
        return getattr(self._designed, name)

    @property
    def p0(self) -> np.ndarray:
        return self._original.p0

    @property
    def q0(self) -> np.ndarray:
        return self._designed.q0

    def link_frames(self, Q: np.ndarray) -> Any:
        if self._first:  # the object's geometry (Closure.__init__): the original file's
            self._first = False
            return self._original.link_frames(self._original.q0[None])
        return self._designed.link_frames(Q)


#: Steps of the parameters from the file's values to a design's (bounds the reassembly's work).
ASSEMBLY_STEPS = 50


def reassembled(data: dict[str, Any], params: Sequence[Param], values: Sequence[float]) -> dict[str, Any]:
    """The design of ``values`` assembled at the file's actuated joint values with the file's
    object: the passive joints and the object's pose solved (by continuation, the parameters
    moved from the file's values to the design's in steps of at most 5 % of the mechanism's
    length, or 0.05 rad), so that each contact keeps its place on the object and the
    reference point its place on it; ``AnalysisError`` where the chains cannot close so."""
    from .api import load
    from .closure import STATUS_OK, Closure

    designed(data, params, values)  # the parameters checked against the file first
    original = load(data)
    st0 = original.kinematics.structure
    from .assembly import assemble

    ell = assemble(original.kinematics).length_scale
    start = []
    for p in params:
        limb = next(lb for lb in data["limbs"] if lb.get("name") == p.limb)
        if p.joint is None:
            pos = list((limb.get("base") or {}).get("position", [0.0, 0.0, 0.0])) + [0.0, 0.0, 0.0]
            start.append(float(pos[BASE_KEYS.index(p.key)]))
        else:
            joint = next(j for j in limb["joints"] if j.get("name") == p.joint)
            start.append(key_value(joint, p.key))
    span = np.array(values, dtype=float) - np.array(start)
    # steps of 5 % of the length, of 0.05 rad, or of 0.05 in an axis's component
    unit = np.array([1.0 / original.mechanism.angle_scale if p.key in ANGLE_KEYS else 1.0 if p.key.startswith("axis.") else ell
                     for p in params])
    steps = int(np.clip(np.ceil(np.abs(span / unit).max(initial=0) / 0.05), 1, ASSEMBLY_STEPS))
    free = ~st0.actuated
    state = None
    for k in range(1, steps + 1):
        here = designed(data, params, list(np.array(start) + span * (k / steps)))
        st = load(here).kinematics.structure
        closure = Closure(_Assembled(st, st0), free, length_scale=ell)  # type: ignore[arg-type]
        if state is None:
            state = closure.initial(st0.q0[None])
        sol = closure.solve(state)
        if sol.status[0] != STATUS_OK:
            shown = ", ".join(f"{p.name} = {v:g}" for p, v in zip(params, values, strict=True))
            raise AssemblyError(
                f"the design {shown} cannot be assembled at the file's actuated joint values with the file's "
                "object (the chains do not close)"
            )
        state = sol.state
    assert state is not None
    out = designed(data, params, values)
    names = st0.joint_names
    unit_q = np.where(st0.prismatic, 1.0, st0.angle_scale)
    for limb in out["limbs"]:
        for joint in limb.get("joints") or []:
            if joint.get("name") in names and joint.get("type") != "fixed" and "mimic" not in joint:
                i = names.index(joint["name"])
                if not st0.actuated[i]:
                    joint["d" if joint.get("type") == "prismatic" else "theta"] = float(state.Q[0, i] / unit_q[i])
    k = len(out["object"]["position"])
    out["object"]["position"] = [float(x) for x in state.P[0, :k]]
    return out


@dataclass(frozen=True)
class DesignRow:
    """The global indices of one design."""

    design: int
    values: tuple[float, ...]
    points: int
    closed: int
    gci: float
    workspace: float
    mean_volume: dict[str, float]
    good_fraction: float
    notes: tuple[str, ...] = ()


def _trapezoid(values: np.ndarray) -> np.ndarray:
    """The trapezoid weights of an axis's values (its cell widths, half at the ends)."""
    if len(values) < 2:
        return np.ones(len(values))
    d = np.abs(np.diff(values))
    w = np.zeros(len(values))
    w[:-1] += d / 2
    w[1:] += d / 2
    return w


def measure(res: Any, threshold: float, task_grid: bool) -> tuple[float, float, dict[str, float], float, int]:
    """``(gci, workspace, mean volumes, good fraction, points measured)`` of a
    :class:`manipcli.api.SweepResult` (definitions: the module's)."""
    from .analysis import INDEX_NAMES

    ok = np.asarray(res.ok, dtype=bool)
    axes = [np.asarray(v, dtype=float) for v in res.values]
    cell = np.ones(ok.shape)
    if task_grid:  # every closed point weighs its cell, the product of the grid's steps
        for v in axes:
            cell = cell * (abs(float(v[-1] - v[0])) / (len(v) - 1) if len(v) > 1 else 1.0)
        element = np.where(ok, 1.0, np.nan)
    else:
        for a, v in enumerate(axes):
            shape = [1] * len(axes)
            shape[a] = len(v)
            cell = cell * _trapezoid(v).reshape(shape)
        s = res.object.shape[-1]
        X = np.where(ok[..., None], res.object, np.nan)
        grads = []
        for a, v in enumerate(axes):
            if len(v) < 2:
                raise AnalysisError(f"the joint {res.varied[a]!r} takes one value: a workspace needs two or more per varied joint")
            grads.append(np.gradient(X, v, axis=a))
        J = np.stack(grads, axis=-1)  # (..., s, n)
        if J.shape[-1] > s:
            raise AnalysisError(
                f"{J.shape[-1]} joints varied for {s} task coordinates: a joint-space grid of a design "
                "varies at most as many joints as the task has coordinates"
            )
        with np.errstate(invalid="ignore"):
            element = np.sqrt(np.abs(np.linalg.det(np.swapaxes(J, -1, -2) @ J)))
    dW = np.where(ok & np.isfinite(element), element * cell, 0.0)
    area = float(dW.sum())
    inv = np.asarray(res["kinematic"].isotropy, dtype=float)
    # a point where the kinematic index has fewer eigenvalues than it has at most over the grid
    # lost some at a singularity: 1/κ = 0 there
    kin = res["kinematic"]
    count = np.sum(~np.isnan(np.asarray(kin.eigenvalues, dtype=float)), axis=-1) + np.nan_to_num(np.asarray(kin.infinite, dtype=float)).astype(int)
    if ok.any():
        inv = np.where(ok & (count < count[ok].max()), 0.0, inv)
    used = dW > 0
    if not area > 0:
        return math.nan, area, dict.fromkeys(INDEX_NAMES, math.nan), math.nan, int(used.sum())
    gci = float(np.sum(np.where(used, inv, 0.0) * dW) / area)
    means = {}
    for name in INDEX_NAMES:
        vol = np.asarray(res[name].volume, dtype=float)
        with np.errstate(invalid="ignore"):
            means[name] = float(np.sum(np.where(used, vol, 0.0) * dW) / area) if np.isfinite(vol[used]).all() else math.inf
    good = float(np.sum(np.where(used & (inv > threshold), dW, 0.0)) / area)
    return gci, area, means, good, int(used.sum())


def run_design(
    data: dict[str, Any],
    file: str,
    params: Sequence[Param],
    values: Sequence[float],
    vary: Sequence[Any],
    *,
    design: int,
    tol: float,
    solve: Iterable[str],
    task: str,
    threshold: float,
) -> DesignRow:
    """One design: the mechanism changed and assembled (:func:`reassembled`), swept over
    ``vary`` (closed from the design's own file configuration), measured (:func:`measure`)."""
    from .api import _sweep_arrays, load
    from .sweep import Sweep

    try:
        mech = reassembled(data, params, values)
    except AssemblyError as exc:
        from .analysis import INDEX_NAMES

        points = math.prod(v.n for v in vary)
        return DesignRow(design, tuple(float(v) for v in values), points, 0, math.nan, 0.0,
                         dict.fromkeys(INDEX_NAMES, math.nan), math.nan, (str(exc),))
    loaded = load(mech)
    sw = Sweep(loaded, list(vary), tol=tol, solve=list(solve), solve_option="--solve", task=task)
    res = _sweep_arrays(sw, loaded, list(vary), {}, None)
    task_grid = all(str(v.joint).startswith("object.") for v in vary)
    gci, area, means, good, used = measure(res, threshold, task_grid)
    return DesignRow(design, tuple(float(v) for v in values), sw.size, int(np.asarray(res.ok).sum()), gci, area, means, good, tuple(sw.notes))


def design_values(params: Sequence[Param]) -> list[tuple[float, ...]]:
    """Every design's parameter values, the last parameter fastest (C order)."""
    import itertools

    return [tuple(float(x) for x in combo) for combo in itertools.product(*(p.values for p in params))]


def design_columns(params: Sequence[Param]) -> list[str]:
    from .analysis import INDEX_NAMES

    return [
        "design", *(p.name for p in params), "points", "closed", "gci", "workspace",
        *(f"{name}.mean_volume" for name in INDEX_NAMES), "good_fraction",
    ]


def _num(x: float) -> float | None:
    return x if math.isfinite(x) else None


def row_dict(row: DesignRow, params: Sequence[Param]) -> dict[str, Any]:
    """One design as JSON-ready data (a non-finite number: ``null``; an infinite mean ``"inf"``
    as in the sweep's statistics)."""
    return {
        "design": row.design,
        "params": {p.name: v for p, v in zip(params, row.values, strict=True)},
        "points": row.points,
        "closed": row.closed,
        "gci": _num(row.gci),
        "workspace": _num(row.workspace),
        "mean_volume": {k: ("inf" if v == math.inf else _num(v)) for k, v in row.mean_volume.items()},
        "good_fraction": _num(row.good_fraction),
    }


def _cell(x: float) -> str:
    if math.isnan(x):
        return ""
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(float(x))


def row_csv(row: DesignRow) -> str:
    cells = [str(row.design), *(_cell(v) for v in row.values), str(row.points), str(row.closed), _cell(row.gci), _cell(row.workspace)]
    cells += [_cell(v) for v in row.mean_volume.values()]
    cells.append(_cell(row.good_fraction))
    return ",".join(cells)


def design_header(file: str, name: str, params: Sequence[Param], vary: Sequence[Any], task: str, threshold: float) -> dict[str, Any]:
    return {
        "format": DESIGN_FORMAT,
        "name": name,
        "file": file,
        "params": [{"name": p.name, "values": [float(v) for v in p.values]} for p in params],
        "vary": [{"joint": v.joint, "start": v.start, "stop": v.stop, "n": v.n} for v in vary],
        "task": task,
        "threshold": threshold,
    }


DESIGN_FORMAT = "manipcli.design/1"


def design_rows(
    data: dict[str, Any],
    file: str,
    params: Sequence[Param],
    vary: Sequence[Any],
    *,
    tol: float,
    solve: Iterable[str] = (),
    task: str = "all",
    threshold: float = 0.5,
    scheduler: str | None = None,
    progress: Callable[[int], None] | None = None,
) -> list[DesignRow]:
    """Every design's row, in design order (:func:`design_values`); on a dask.distributed
    cluster at ``scheduler`` when one is given (the same rows: each design is computed by the
    same code, wherever it runs)."""
    combos = design_values(params)
    solve = list(solve)
    data = checked_designs(data, file, params, combos)
    if scheduler is None:
        rows = []
        for k, values in enumerate(combos):
            rows.append(run_design(data, file, params, values, vary, design=k, tol=tol, solve=solve, task=task, threshold=threshold))
            if progress:
                progress(1)
        return rows
    client = dask_client(scheduler)
    try:
        futures = [
            client.submit(
                run_design, data, file, params, values, vary,
                design=k, tol=tol, solve=solve, task=task, threshold=threshold, pure=False,
            )
            for k, values in enumerate(combos)
        ]
        return list(client.gather(futures))
    finally:
        client.close()


def checked_designs(data: dict[str, Any], file: str, params: Sequence[Param], combos: Sequence[Sequence[float]]) -> dict[str, Any]:
    """The data the designs are made of (:func:`urdf_written`), checked before any work: the
    parameters against the file (:class:`ParamMismatch`, its path in ``data``: for a limb read
    from a URDF file, its ``urdf`` key), and the first and last designs load
    (``AnalysisError`` naming the design otherwise: a planar file's joint origin moved out of
    the plane, ...)."""
    from .errors import InputError
    from .loader import load_data

    written = urdf_written(data, file)
    for values in dict.fromkeys([tuple(combos[0]), tuple(combos[-1])]):
        try:
            here = designed(written, params, values)
        except ParamMismatch as exc:
            limb = exc.path[1] if len(exc.path) > 1 else None
            if isinstance(limb, int) and "urdf" in data["limbs"][limb]:  # its joints are the URDF file's
                reason = exc.reason.replace(_URDF_FORM_JOINT, "a joint of a limb read from a URDF file (`urdf`)")
                raise ParamMismatch(("limbs", limb, "urdf"), reason) from None
            raise
        try:
            load_data(here, file)
        except InputError as exc:
            shown = ", ".join(f"{p.name} = {v:g}" for p, v in zip(params, values, strict=True))
            said = "; ".join(f"{q.dotted}: {q.message}" if q.dotted else q.message for q in exc.problems[:3])
            raise AnalysisError(f"the design {shown} is not a valid mechanism: {said}") from None
    return written


def located(exc: ParamMismatch, file: str) -> ManipError:
    """``exc`` with its place in the mechanism file ``file`` (``file:line:col: key: ...``), as
    the loader's problems are given; ``exc`` itself where the file cannot be read again."""
    from .errors import InputError
    from .source import parse

    try:
        with open(file, encoding="utf-8") as fh:
            parsed = parse(fh.read(), file)
    except (OSError, UnicodeDecodeError, ManipError):
        return exc
    return InputError([parsed.problem(exc.path, exc.reason)])


def dask_client(scheduler: str) -> Any:
    """A ``distributed.Client`` of the scheduler at ``scheduler``
    (:func:`manipcli.sweep.workers.dask_client`, which a sweep's ``--scheduler`` uses too)."""
    from .sweep.workers import dask_client as client_of

    return client_of(scheduler)


DESIGN_VALUES_FIXED = ("gci", "workspace", "good_fraction", "points", "closed")


@dataclass(frozen=True)
class DesignTable:
    """A file written by ``manip design``, read back: the parameters' names and, per design,
    its parameter values and its numbers (NaN where empty), by column name as in the CSV."""

    params: list[str]
    rows: list[dict[str, float]]
    name: str | None = None


def _float(v: Any) -> float:
    if v is None or v == "":
        return math.nan
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def read_design(text: str, where: str) -> DesignTable:
    """The rows of a design file's text (CSV, JSON lines or a JSON document); ``ManipError``
    naming ``where`` for what is not such a file."""
    import csv
    import io

    import orjson

    stripped = text.lstrip()
    if not stripped:
        raise ManipError(f"{where}: empty: not a file of manip design")
    objs: list[dict[str, Any]] = []
    name = None
    if stripped.startswith("{"):
        try:
            doc = orjson.loads(stripped)
            if isinstance(doc, dict) and "designs" in doc:
                objs, name = list(doc["designs"]), doc.get("name")
            else:
                objs = [doc]
        except orjson.JSONDecodeError:
            try:
                objs = [orjson.loads(line) for line in stripped.splitlines() if line.strip()]
            except orjson.JSONDecodeError as exc:
                raise ManipError(f"{where}: not JSON of manip design ({exc.msg})") from None
        if not objs or not all(isinstance(o, dict) and isinstance(o.get("params"), dict) for o in objs):
            raise ManipError(f"{where}: no designs (objects with params) in it")
        params = list(objs[0]["params"])
        rows = []
        for o in objs:
            row = {p: _float(o["params"].get(p)) for p in params}
            for key in DESIGN_VALUES_FIXED:
                row[key] = _float(o.get(key))
            for index, v in (o.get("mean_volume") or {}).items():
                row[f"{index}.mean_volume"] = math.inf if v == "inf" else _float(v)
            rows.append(row)
        return DesignTable(params, rows, name)
    reader = csv.DictReader(io.StringIO(text))
    header = list(reader.fieldnames or [])
    if not header or header[0] != "design" or "points" not in header:
        raise ManipError(f"{where}: not a CSV of manip design (its header starts with design, the parameters, points)")
    params = header[1 : header.index("points")]
    return DesignTable(params, [{k: _float(v) for k, v in r.items() if k != "design"} for r in reader], None)
