"""The result of an analysis: numpy arrays for scripts, and the JSON dictionary of ``manip analyze``."""

from __future__ import annotations

import functools
import inspect
import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
import orjson

from . import registry
from .analysis import DEFAULT_TOL, Analysis, Index, Layout
from .assembly import Assembly
from .errors import ManipError, Problem
from .kinematics import Kinematics
from .notices import Notice
from .subspaces import canonical_basis  # noqa: F401  (the basis of the results' subspaces; picture.py and the tests take it from here)

if TYPE_CHECKING:  # pragma: no cover
    from .compliance import Compliance
    from .model import Mechanism
    from .polytope import Polytope
    from .poses import Poses

FORMAT = "manipcli.analysis/1"

# Derived from the registry of analyses (:mod:`manipcli.registry`), for the modules that import them here.
SPACES = registry.SPACES
"""Where each index lives: (task space, joint space) of its principal directions."""

POLYTOPES = registry.POLYTOPE_LIMITS
"""The capacity polytopes, each with the actuator limit it needs on every actuated joint."""


def actuator_limits(mech: Mechanism, key: str) -> tuple[np.ndarray, np.ndarray] | list[str]:
    """The limits ``key`` (``velocity_limit`` or ``torque_limit``) of the actuated joints, in file
    order, as ``(lower, upper)`` in the analysis's units (rad/s for a revolute joint's speed in a
    file in degrees); or the names of the actuated joints that have none. A number ``v`` is the
    range ``[-v, v]``."""
    lo, hi, missing = [], [], []
    for _, _, j in mech.joints:
        if not j.actuated:
            continue
        limit = getattr(j, key)
        if limit is None:
            missing.append(j.name)
            continue
        a, b = (-float(limit), float(limit)) if not isinstance(limit, list) else (float(limit[0]), float(limit[1]))
        unit = mech.angle_scale if key == "velocity_limit" and j.type == "revolute" else 1.0
        lo.append(a * unit)
        hi.append(b * unit)
    return missing if missing else (np.array(lo), np.array(hi))


@dataclass(frozen=True)
class NotComputed:
    """A capacity polytope that was asked for and not computed, and why, in one line: the
    limits it needs are missing, its work was refused as too large, or its geometry failed.
    The rest of the result stands; the JSON holds ``{"not_computed": reason}`` under its key."""

    reason: str
    #: whether it is also a warning: not where the file gives no limit of its kind at all
    warn: bool = True


missing_limits_reason = registry.missing_limit_reason
"""Why a polytope needing the limit ``key`` is not computed: the actuated joints ``missing``
lack it (none listed: no joint of the file has it); :func:`manipcli.registry.missing_limit_reason`."""


def not_computed_reason(exc: BaseException) -> str:
    """One line that says why the computation of a polytope raised ``exc``: the message of the
    package's own errors (a refusal, :class:`~manipcli.polytope.PolytopeNotComputed`, says its
    estimate and the limit), and for anything else what failed in words, never the dump of
    qhull (scipy's ``QhullError``, raised on degenerate input)."""
    if isinstance(exc, ManipError):
        text = str(exc).strip().splitlines()
        return text[0] if text else type(exc).__name__
    if isinstance(exc, MemoryError):
        return "its computation ran out of memory"
    if type(exc).__name__ == "QhullError":
        return "the convex hull of its vertices failed (qhull refused the degenerate input)"
    first = (str(exc).strip().splitlines() or [""])[0]
    first = first if len(first) <= 120 else first[:117] + "..."
    return f"its computation failed ({type(exc).__name__}{': ' + first if first else ''})"


def _takes_progress(build: Callable[..., Any]) -> bool:
    """Whether a polytope function accepts the keyword ``progress``."""
    try:
        return "progress" in inspect.signature(build).parameters
    except (TypeError, ValueError):  # pragma: no cover - a builtin without a signature
        return False


PolytopeProgress = Callable[[str, int, int], None]
"""A progress report of polytope work: ``(polytope name, done, total)``."""


def polytope_limits(mech: Mechanism) -> dict[str, tuple[np.ndarray, np.ndarray] | list[str]]:
    """For each capacity polytope of :data:`POLYTOPES`, the limits it is computed with
    (:func:`actuator_limits`) when every actuated joint has the one it needs; else the actuated
    joints that lack it (empty: the file gives no limit of that kind)."""
    out: dict[str, tuple[np.ndarray, np.ndarray] | list[str]] = {}
    for entry in registry.POLYTOPES:
        limits = actuator_limits(mech, entry.limit)
        if isinstance(limits, list) and not any(getattr(j, entry.limit) is not None for _, _, j in mech.joints):
            limits = []
        out[entry.name] = limits
    return out


def has_limits(mech: Mechanism) -> bool:
    """Whether some joint of the mechanism has an actuator limit (``velocity_limit`` or
    ``torque_limit``)."""
    return any(getattr(j, e.limit) is not None for _, _, j in mech.joints for e in registry.POLYTOPES)


@dataclass(frozen=True)
class Result:
    """One analysed mechanism. ``to_dict()`` is exactly the JSON of ``manip analyze``.

    ``file_warnings`` are the file's own (:attr:`~manipcli.loader.Loaded.warnings`, located in
    it); :attr:`warnings` are the analysis's (and those of the polytopes not computed). The
    JSON's ``warnings`` lists both, the file's first.

    ``polytopes_asked``: whether the capacity polytopes are part of the result
    (:attr:`polytopes`); they are computed when first used. ``poses_asked``: whether the JSON
    carries the key ``poses`` (:attr:`poses`, which the result has in any case).
    """

    mechanism: Mechanism
    file: str
    kinematics: Kinematics
    assembly: Assembly
    analysis: Analysis
    file_warnings: tuple[Problem, ...] = ()
    polytopes_asked: bool = False
    poses_asked: bool = False
    #: friction and closure (manipcli.friction): cone_edges, torque_scale, load, where given
    closure_options: tuple[tuple[str, Any], ...] = ()
    #: The task coordinates the indices are projected onto (``--task``; ``all``: none).
    task: str = "all"

    @property
    def name(self) -> str:
        return self.mechanism.name

    @property
    def mobility(self) -> dict[str, int]:
        return self.analysis.mobility

    @property
    def statics(self) -> dict[str, int]:
        return self.analysis.statics

    @property
    def indices(self) -> dict[str, Index]:
        return self.analysis.indices

    @property
    def warnings(self) -> list[str]:
        """The analysis's warnings, then one for each polytope asked for and not computed (but
        for the file's lack of any limit of its kind, which its key says)."""
        return list(self.analysis.warnings) + [
            Notice("not_computed", polytope=name, reason=poly.reason)
            for name, poly in self.polytopes.items()
            if isinstance(poly, NotComputed) and poly.warn
        ] + (list(self.compliance.warnings) if self.compliance is not None else []) + (
            [Notice("closure_solver", problem=what, message=message) for what, message in self.closure.trouble]
            if self.closure is not None else []
        )

    @functools.cached_property
    def compliance(self) -> Compliance | None:
        """The compliance analysis (:mod:`manipcli.compliance`) when the file gives some
        stiffness, else None (and the JSON has no key ``compliance``)."""
        from .compliance import compliance_of, has_stiffness

        if not has_stiffness(self.mechanism):
            return None
        return compliance_of(self.mechanism, self.kinematics, self.assembly, self.analysis.tol)

    def __getitem__(self, name: str) -> Index:
        return self.analysis.indices[name]

    def __repr__(self) -> str:
        """One line: the mechanism, its file, its mobility and the kinematic eigenvalues (the whole
        model is in ``mechanism``, the numbers in ``to_dict()``)."""
        kin = self.analysis.indices["kinematic"]
        lam = ", ".join(f"{v:.4g}" for v in kin.eigenvalues[:6]) + (", ..." if len(kin.eigenvalues) > 6 else "")
        inf = f" +{kin.infinite} inf" if kin.infinite else ""
        said = len(self.file_warnings) + len(self.warnings)
        warned = f", {said} warning{'s' if said != 1 else ''}" if said else ""
        return f"<Result {self.mechanism.name!r} from {self.file}: dof {self.mobility['dof']}, kinematic λ [{lam}]{inf}{warned}>"

    @functools.cached_property
    def polytopes(self) -> dict[str, Polytope | NotComputed]:
        """Each capacity polytope (:mod:`manipcli.polytope`), or why it was not computed
        (:class:`NotComputed`), when they are asked for (:attr:`polytopes_asked`); else empty.
        See :meth:`computed_polytopes`."""
        return self._compute_polytopes(None)

    def computed_polytopes(self, progress: PolytopeProgress | None = None) -> dict[str, Polytope | NotComputed]:
        """:attr:`polytopes`, computed now if they are not yet, telling ``progress`` (``(name,
        done, total)``) how the work goes where the polytope functions report it."""
        if "polytopes" not in self.__dict__:
            self.__dict__["polytopes"] = self._compute_polytopes(progress)
        return self.polytopes

    def with_polytopes(self, asked: bool = True) -> Result:
        """This result with the capacity polytopes asked for (or not); the analysis is shared."""
        return self if asked == self.polytopes_asked else replace(self, polytopes_asked=asked)

    @functools.cached_property
    def poses(self) -> Poses:
        """Where each contact, link and joint is in the world (:class:`~manipcli.poses.Poses`).

        >>> from manipcli import analyze
        >>> r = analyze("specs/fivebar_a.yaml")
        >>> [round(float(v), 4) for v in r.poses.contact("cB").position]
        [2.2039, 0.7906, 0.0]
        """
        from .poses import poses_of  # on first use: most results never show their poses

        return poses_of(self.mechanism, self.kinematics)

    def with_poses(self, asked: bool = True) -> Result:
        """This result with the poses in its JSON (or not); the analysis is shared."""
        return self if asked == self.poses_asked else replace(self, poses_asked=asked)

    @functools.cached_property
    def closure(self) -> Any:
        """Force closure, grasp quality and the load's balance (:mod:`manipcli.friction`), when
        some contact has friction data; else None."""
        from . import friction

        if not friction.has_friction(self.mechanism, registry.CLOSURE[0].on):
            return None
        options = dict(self.closure_options)
        load = options.get("load")
        if load is None and self.mechanism.object.load is not None:
            load = self.mechanism.object.load
        limits = actuator_limits(self.mechanism, "torque_limit")
        return friction.analyze_closure(
            self.mechanism, self.kinematics, self.assembly, edges=int(options.get("cone_edges", friction.DEFAULT_CONE_EDGES)),
            torque_scale=options.get("torque_scale"), load=None if load is None else np.asarray(load, dtype=float),
            torque_limits=None if isinstance(limits, list) else limits,
        )

    @functools.cached_property
    def wrench_polytope(self) -> Polytope | NotComputed | None:
        """The loads borne within the friction cones and the torque limits
        (:func:`manipcli.friction.wrench_polytope`), with ``polytopes`` asked, when some contact
        has friction data and every actuated joint a torque limit; else None."""
        from . import friction

        if not self.polytopes_asked or self.closure is None:
            return None
        limits = actuator_limits(self.mechanism, "torque_limit")
        if isinstance(limits, list):
            return None
        asm = self.assembly
        options = dict(self.closure_options)
        cones = friction.cone_edges(friction.contact_cones(self.mechanism, self.kinematics, asm), asm.G.shape[1], asm.planar,
                                    int(options.get("cone_edges", friction.DEFAULT_CONE_EDGES)))
        try:
            return friction.wrench_polytope(asm.G, asm.J_a, asm.J_p, cones, limits, planar=asm.planar, tol=self.analysis.tol)
        except Exception as exc:  # noqa: BLE001 - the analysis never depends on a polytope
            return NotComputed(not_computed_reason(exc))

    def _compute_polytopes(self, progress: PolytopeProgress | None) -> dict[str, Polytope | NotComputed]:
        """The polytopes of the file's limits. Whatever goes wrong in the computation of one
        (an error of its geometry, a refusal of its work, memory) makes it :class:`NotComputed`
        with the reason, and nothing else of the result changes; an interruption (Ctrl-C, a
        stop signal) is not caught."""
        if not self.polytopes_asked:
            return {}
        out: dict[str, Polytope | NotComputed] = {}
        for name, limits in polytope_limits(self.mechanism).items():
            entry = registry.polytope(name)
            if isinstance(limits, list):
                out[name] = NotComputed(entry.missing_reason(limits), warn=bool(limits))
                continue
            build = entry.build
            if self.task != "all":  # projected as the indices are (docs/conventions.md, --task)
                from .polytope import task_polytope

                build = functools.partial(task_polytope, entry.kind, task=self.task)
            extra: dict[str, Any] = {}
            if progress is not None and _takes_progress(build):
                extra["progress"] = functools.partial(progress, name)
            try:
                out[name] = build(self.assembly, *limits, tol=self.analysis.tol, **extra)
            except Exception as exc:  # noqa: BLE001 - the analysis never depends on a polytope
                out[name] = NotComputed(not_computed_reason(exc))
        return out

    def _kept(self, labels: list[str]) -> list[str]:
        """The task components that ``--task`` keeps of ``labels`` (``vx, vy[, vz]`` first, then
        the rotations): all of them, the translations or the rotations."""
        n_t = 2 if self.mechanism.planar else 3
        return {"all": labels, "translation": labels[:n_t], "rotation": labels[n_t:]}[self.task]

    def to_dict(self, directions: bool = False) -> dict[str, Any]:
        """The analysis as JSON-ready data (non-finite numbers become ``null``)."""
        asm = self.assembly
        an = self.analysis
        out: dict[str, Any] = {
            "format": FORMAT,
            "name": self.mechanism.name,
            "file": self.file,
            "planar": self.mechanism.planar,
            **unit_key(self.mechanism.length_unit),
            "sizes": {
                "q_a": int(asm.actuated.sum()),
                "q_p": int((~asm.actuated).sum()),
                "d": asm.d,
                "t": asm.t,
                "contacts": len(self.kinematics.contacts),
            },
            "mobility": dict(an.mobility),
            "statics": dict(an.statics),
        }
        if self.task != "all":
            out["task"] = self.task
        for entry in registry.INDICES:
            out[entry.name] = index_dict(an.indices[entry.name], asm, entry.name, directions)
        for name, poly in self.polytopes.items():
            if isinstance(poly, NotComputed):
                out[name] = {"not_computed": poly.reason}
            else:
                out[name] = polytope_dict(poly, self._kept(registry.polytope(name).task_labels(asm)))
        if self.compliance is not None:  # only when the file gives some stiffness
            out["compliance"] = compliance_dict(self.compliance, asm, directions)
        if self.closure is not None:
            from .friction import closure_dict

            out["closure"] = closure_dict(self.closure, self.mechanism, asm)
        wp = self.wrench_polytope
        if wp is not None:
            out["wrench_polytope"] = ({"not_computed": wp.reason} if isinstance(wp, NotComputed)
                                      else polytope_dict(wp, list(asm.wrench_labels)))
        if self.poses_asked:
            out["poses"] = self.poses.to_dict()
        out["rank"] = {
            "tol": an.tol,
            "length_scale": asm.length_scale,
            "scale": an.scale,
            "threshold": an.tol * an.scale,
            "margin": finite_or_none(an.margin),
            "decisions": [
                {
                    "matrix": d.label,
                    "rank": d.rank,
                    "smallest_kept": d.smallest_kept,
                    "largest_dropped": d.largest_dropped,
                    "margin": finite_or_none(d.margin),
                }
                for d in an.decisions
            ],
        }
        out["warnings"] = [f"{w.dotted}: {w.message}" for w in self.file_warnings] + self.warnings
        return sanitize(out)

    def to_json(self, directions: bool = False, indent: int | None = 2) -> str:
        """Strict RFC 8259 JSON of :meth:`to_dict`."""
        return dumps(self.to_dict(directions), indent=indent)


def polytope_dict(poly: Polytope, labels: list[str]) -> dict[str, Any]:
    """A capacity polytope as JSON: its vertices, halfspaces ``[a..., b]`` (``a·x <= b``), the
    unit directions along which it is unbounded, and its measures, in the task coordinates ``labels``."""
    def in_order(rows: np.ndarray) -> list[list[float]]:  # the same list whatever order the hull found them in
        cleaned = [clean(r) for r in rows]
        return sorted(cleaned, key=lambda r: [round(x, 9) for x in r])

    out: dict[str, Any] = {
        "task_labels": list(labels),
        "dimension": poly.dimension,
        "vertices": in_order(poly.vertices),
        "halfspaces": in_order(poly.halfspaces),
        "unbounded": [clean(u) for u in canonical_basis(poly.unbounded)],
        "inscribed_radius": {k: float(v) for k, v in poly.inscribed_radius.items()},
        "volume": float(poly.volume),
        "notes": list(poly.notes),
    }
    # how it was computed: exact, or within a distance bound (docs/polytopes.md, "Algorithms")
    out["exact"] = poly.approximation is None
    out["approximation"] = None if poly.approximation is None else float(poly.approximation)
    out["method"] = str(poly.method)
    return out


def unit_key(length_unit: str | None) -> dict[str, str]:
    """``{"length_unit": name}`` when the file names its length unit, else nothing: a result
    of a file without one keeps the keys it always had, so that stored results still match."""
    return {} if length_unit is None else {"length_unit": length_unit}


def index_dict(ix: Index, asm: Assembly, name: str, directions: bool) -> dict[str, Any]:
    out: dict[str, Any] = {
        "eigenvalues": [float(v) for v in ix.eigenvalues],
        "zero": ix.zero,
        "infinite": ix.infinite,
        "semi_axes": [float(v) for v in ix.semi_axes],
    }
    if directions:
        out["task_labels"] = registry.index(name).task_labels(asm)
        out["joint_labels"] = asm.actuated_names
        out["directions"] = [
            {"eigenvalue": float(lam), "task": clean(ix.task[k]), "joint": clean(ix.joint[k])}
            for k, lam in enumerate(ix.eigenvalues)
        ]
        out["infinite_directions"] = [{"task": clean(v)} for v in ix.infinite_task]
    return out


def clean(v: np.ndarray, rel: float = 1e-12) -> list[float]:
    """A vector as a list, with components below ``rel`` times its largest set to 0."""
    if v.size == 0:
        return []
    big = float(np.abs(v).max())
    return [0.0 if abs(x) <= rel * big else float(x) for x in v]


def finite_or_none(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def sanitize(obj: Any) -> Any:
    """Replace non-finite floats by ``None`` and numpy scalars by Python ones, recursively."""
    if isinstance(obj, dict):
        return {k: sanitize(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [sanitize(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        return finite_or_none(float(obj))
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def dumps(data: Any, indent: int | None = 2, encoding: str | None = None) -> str:
    """Strict JSON, indented by 2 or (``indent=None``) compact: keys in insertion order, numbers
    in their shortest round-trip form (orjson), non-finite ones as ``null``, numpy scalars and
    arrays as numbers and lists, non-ASCII text as it is but for U+2028 and U+2029, which are
    escaped: JavaScript and readers that split lines on them would break a record (a name may
    hold them).

    ``encoding``: the encoding of the stream the text is for (``None``: UTF-8); characters it
    cannot encode (a name in Greek on a cp1252 console) are written as JSON escapes
    (``\\u03bb``), so that the text decodes to the same data.
    """
    if indent not in (None, 2):
        raise ValueError(f"indent must be 2 or None, not {indent!r}")
    option = orjson.OPT_SERIALIZE_NUMPY | (orjson.OPT_INDENT_2 if indent else 0)
    text = orjson.dumps(data, option=option).decode()
    text = text.replace("\u2028", "\\u2028").replace("\u2029", "\\u2029")
    return text if encoding is None else escape_unencodable(text, encoding)


def for_stream(text: str, encoding: str, *, json: bool) -> str:
    """Output text as a stream of ``encoding`` can take it: JSON with JSON escapes
    (:func:`escape_unencodable`), other text (CSV) with Python's backslash escapes (``\\u03bb``)
    for the characters it cannot encode; the text itself where it can (the usual case, UTF-8)."""
    if encoding.lower().replace("-", "").replace("_", "") == "utf8":
        return text
    if json:
        return escape_unencodable(text, encoding)
    short = escaping_for(text, encoding)
    return text if short is None else text.encode(short, "backslashreplace").decode(short)


def escaping_for(text: str, encoding: str) -> str | None:
    """None where ``encoding`` encodes all of ``text``, else the encoding to escape it in (ASCII
    for an encoding Python does not know)."""
    try:
        text.encode(encoding)
        return None
    except LookupError:
        return "ascii"
    except UnicodeEncodeError:
        return encoding


def escape_unencodable(text: str, encoding: str) -> str:
    """JSON ``text`` with every character that ``encoding`` cannot encode written as a JSON
    escape (two, a surrogate pair, beyond U+FFFF); such characters are only ever inside
    strings. An encoding Python does not know is taken as ASCII."""
    short = escaping_for(text, encoding)
    if short is None:
        return text

    def shown(c: str) -> str:
        try:
            c.encode(short)
            return c
        except UnicodeEncodeError:
            units = c.encode("utf-16-be")
            return "".join(f"\\u{units[k]:02x}{units[k + 1]:02x}" for k in range(0, len(units), 2))

    return "".join(shown(c) for c in text)


# --- compliance (manipcli.compliance): the key `compliance` ----------------------------------

def compliance_dict(c: Compliance, asm: Assembly, directions: bool = False) -> dict[str, Any]:
    """The JSON of the compliance (:mod:`manipcli.compliance`, key ``compliance`` of ``manip
    analyze``, present when the file gives some stiffness; ``docs/compliance.md``)."""
    twist, wrench, act = list(asm.twist_labels), list(asm.wrench_labels), asm.actuated_names
    rows = registry.COMPLIANCE_INDICES[0].task_labels(asm)  # internal_force: over contact forces

    def basis(M: np.ndarray) -> list[list[float]]:  # rows: one orthonormal basis per subspace
        return [clean(v) for v in canonical_basis(M)] if M.size else []

    ix = c.internal_force
    internal = {
        "eigenvalues": [float(v) for v in ix.eigenvalues],
        "zero": ix.zero,
        "infinite": ix.infinite,
        "semi_axes": [float(v) for v in ix.semi_axes],
    }
    if directions:
        internal.update(
            task_labels=rows,
            joint_labels=act,
            directions=[
                {"eigenvalue": float(lam), "task": clean(ix.task[k]), "joint": clean(ix.joint[k])}
                for k, lam in enumerate(ix.eigenvalues)
            ],
            infinite_directions=[{"task": clean(v)} for v in ix.infinite_task],
        )

    obj: dict[str, Any] = {
        "task_labels": twist,
        "wrench_labels": wrench,
        "matrix": [clean(r, 1e-13) for r in c.C],
        "symmetric": c.symmetric,
        "asymmetry": float(c.asymmetry),
        "stiffnesses": [float(v) for v in c.stiffnesses],
        "free": int(c.free_directions.shape[0]),
        "rigid": int(c.rigid_directions.shape[0]),
    }
    if directions:
        obj["directions"] = [{"stiffness": float(k), "task": clean(v)} for k, v in zip(c.stiffnesses, c.directions, strict=True)]
        obj["free_directions"] = basis(c.free_directions)
        obj["rigid_directions"] = basis(c.rigid_directions)
    controllable = {
        "dimension": c.dimension,
        "force_labels": rows,
        "setpoint_labels": act,
        "basis": basis(c.controllable.T),
        "force_map": [clean(r, 1e-13) for r in c.force_map],
        "motion_map": [clean(r, 1e-13) for r in c.motion_map],
        "rigid_setpoints": basis(c.rigid_setpoints.T),
        "rigid_motions": [clean(v) for v in c.rigid_motions.T],
    }
    return {
        "preload": c.preloaded,
        "object_compliance": obj,
        "controllable_internal_forces": controllable,
        "internal_force": internal,
    }


MATRICES_FORMAT = "manipcli.matrices/1"
MATRIX_KEYS = ("J_tilde", "G_tilde", "H", "J_a", "J_p", "G")
"""The matrices of ``manip matrices``, in the order they are written."""


def labelled(M: np.ndarray, rows: list[str], cols: list[str]) -> dict[str, Any]:
    """A matrix with its row and column labels, as JSON-ready data."""
    return {"rows": list(rows), "cols": list(cols), "data": [[float(x) for x in r] for r in M]}


def constraint_velocity_labels(asm: Assembly) -> list[str]:
    """Names of the rows of ``J = H J~`` (and of ``J_a``, ``J_p``): the constraint components
    as the relative velocities they constrain, ``cA.vx`` where ``H`` and ``G`` name the force
    ``cA.fx``, ``cA.wz`` for the moment ``cA.mz`` (``fn``, ``mn``: along the normal)."""
    out = []
    for k, label in enumerate(asm.row_labels):
        contact, _, component = label.rpartition(".")
        out.append(f"{contact}.{'v' if k < asm.n_force_rows else 'w'}{component[1:]}")
    return out


def matrices_dict(asm: Assembly, name: str, file: str, length_unit: str | None = None) -> dict[str, Any]:
    """The assembled matrices of ``manip matrices --format json``, each with its labels (and
    the file's ``length_unit`` when it names one)."""
    act, pas = asm.actuated_names, asm.passive_names
    velocity_rows = constraint_velocity_labels(asm)
    return sanitize(
        {
            "format": MATRICES_FORMAT,
            "name": name,
            "file": file,
            "planar": asm.planar,
            **unit_key(length_unit),
            "J_tilde": labelled(asm.J_tilde, asm.velocity_labels, asm.joint_names),
            "G_tilde": labelled(asm.G_tilde, asm.wrench_labels, asm.contact_force_labels),
            "H": labelled(asm.H, asm.row_labels, asm.contact_force_labels),
            "J_a": labelled(asm.J_a, velocity_rows, act),
            "J_p": labelled(asm.J_p, velocity_rows, pas),
            "G": labelled(asm.G, asm.wrench_labels, asm.row_labels),
        }
    )


def dimensionless_scales(asm: Assembly) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """For each matrix ``M`` of :data:`MATRIX_KEYS`, the row and column factors ``(r, c)`` with
    which ``r[:, None] * M * c`` is ``M`` in the analysis's dimensionless variables: lengths in
    units of the mechanism's length ``l`` (``asm.length_scale``), so that a linear velocity
    row is divided by ``l`` and a prismatic joint's or an object translation's column
    multiplied by it (:func:`manipcli.analysis.analyze_stack`; forces and moments dually)."""
    twist, joint, row = Layout.of(asm).dimensionless(asm.d, asm.t)  # object twist, joints, constraint
    n_lin = (2 if asm.planar else 3) * (len(asm.velocity_labels) // asm.d)  # J~'s rows: linear ones first
    contact = np.where(np.arange(len(asm.velocity_labels)) < n_lin, 1.0 / asm.length_scale, 1.0)  # contact frames
    return {
        "J_tilde": (contact, joint),
        "G_tilde": (twist, contact),
        "H": (row, 1.0 / contact),
        "J_a": (row, joint[asm.actuated]),
        "J_p": (row, joint[~asm.actuated]),
        "G": (twist, row),
    }


def round_off(asm: Assembly, tol: float = DEFAULT_TOL) -> dict[str, np.ndarray]:
    """Which entries of each matrix of :data:`MATRIX_KEYS` are zero to the rank tolerance:
    boolean masks of the matrices' shapes.

    An entry is zero to the rank tolerance when its magnitude in the dimensionless variables
    of the analysis (:func:`dimensionless_scales`) is at most ``tol * max(1, sigma_max)``,
    ``sigma_max`` the largest singular value of the whole matrix in those variables: the
    threshold below which the analysis counts a singular value as zero (there of the
    constraint ``C``; here of each matrix). Such an entry is round-off of a zero (``6e-17``
    for a cosine of 90 degrees) or too small to change a rank decision made at ``tol``;
    it does not depend on the file's length unit.
    """
    out = {}
    for key, (r, c) in dimensionless_scales(asm).items():
        M = getattr(asm, key)
        if not M.size:
            out[key] = np.zeros(M.shape, dtype=bool)
            continue
        M_nd = r[:, None] * M * c
        threshold = tol * max(1.0, float(np.linalg.norm(M_nd, 2)))
        out[key] = np.abs(M_nd) <= threshold
    return out
