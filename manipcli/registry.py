"""The registry of analyses: what each analysis gives, and what the outputs need from it.

An analysis is a module that computes from plain matrices (``J_a``, ``J_p``, ``G``, on stacks
of configurations where it can) and returns its own part of the result: the eigen-indices
(:mod:`manipcli.analysis`, eqs. (9), (14)-(17) and section 4.3 of the paper) and the capacity
polytopes of the actuator limits (:mod:`manipcli.polytope`). This module lists them, once, with
what the JSON, the tables, the sweep's columns and the pictures need of each: its keys, its
title, the spaces its vectors live in, its style. The modules that write those outputs read it
here, rather than keeping a list of names of their own or telling analyses apart by their
names. ``docs/architecture.md`` ("Adding an analysis") says how a new one takes its place.

This module is data only: it imports nothing of the package but what an entry names when it
is used (a polytope's function, on first call), so that any module may read it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover
    from .assembly import Assembly

TWIST, WRENCH = "twist", "wrench"
"""The task spaces: object twists (``vx, vy, wz`` or ``vx .. wz``) and object wrenches."""
CONTACT_FORCE = "contact_force"
"""The space of contact forces (the rows of ``H``: ``cA.fn``, ...), of the compliance's ``internal_force``."""
JOINT_SPACE = {TWIST: "velocity", WRENCH: "torque", CONTACT_FORCE: "torque"}
"""The joint space that goes with each task space: actuated joint rates, actuator torques."""


@dataclass(frozen=True)
class IndexEntry:
    """One manipulability index (an eigen-index of :mod:`manipcli.analysis`).

    ``name`` is its JSON key, its ``-e`` name and the prefix of its sweep columns; ``paper``
    the equation or name it has in the paper (the tables' second column); ``task`` the space
    of its task vectors (:data:`TWIST` or :data:`WRENCH`), which also says whether it is a
    kinematic or a force index; ``style`` the matplotlib keywords of its ellipses (data:
    nothing here imports matplotlib).
    """

    name: str
    paper: str
    task: str
    style: Mapping[str, Any] = field(default_factory=dict)

    @property
    def title(self) -> str:
        """Its title in the tables (its name)."""
        return self.name

    @property
    def joint(self) -> str:
        """The space of its joint vectors: ``velocity`` or ``torque``."""
        return JOINT_SPACE[self.task]

    @property
    def kinematic(self) -> bool:
        """Whether it is a kinematic index (twists per joint rate) rather than a force index."""
        return self.task == TWIST

    def task_labels(self, asm: Assembly) -> list[str]:
        """The names of its task components in an assembly."""
        return task_labels(asm, self.task)


@dataclass(frozen=True)
class PolytopeEntry:
    """One capacity polytope of the actuator limits (:mod:`manipcli.polytope`).

    ``name`` is its JSON key and the prefix of its sweep columns; ``kind`` the word for it
    (``velocity polytope``) in the tables and the pictures; ``limit`` the key of the actuator
    limit it needs on every actuated joint; ``task`` the space of its points; ``function`` the
    name of its function in :mod:`manipcli.polytope` (``function(asm, lower, upper, *, tol,
    progress)``); ``drawn_with`` the index whose ellipse it is drawn beside (the same unit
    effort: one unit of each actuator's rate, or of its torque).
    """

    name: str
    kind: str
    limit: str
    task: str
    function: str
    drawn_with: str

    @property
    def build(self) -> Callable[..., Any]:
        """Its function of :mod:`manipcli.polytope` (imported now: scipy is loaded with it)."""
        from . import polytope

        fn: Callable[..., Any] = getattr(polytope, self.function)
        return fn

    def task_labels(self, asm: Assembly) -> list[str]:
        """The names of its task components in an assembly."""
        return task_labels(asm, self.task)

    def missing_reason(self, missing: list[str]) -> str:
        """Why it is not computed when the actuated joints ``missing`` lack its limit (none
        listed: no joint of the file has one)."""
        return missing_limit_reason(self.limit, missing)


def task_labels(asm: Assembly, task: str) -> list[str]:
    """The names of the components of a task space (:data:`TWIST` or :data:`WRENCH`) in an assembly."""
    if task == TWIST:
        return list(asm.twist_labels)
    if task == WRENCH:
        return list(asm.wrench_labels)
    if task == CONTACT_FORCE:
        return list(asm.row_labels)
    raise ValueError(f"unknown task space {task!r}")


def missing_limit_reason(limit: str, missing: list[str]) -> str:
    """The one sentence that says which actuated joints lack the limit ``limit`` (``missing``;
    none listed: no actuated joint has one)."""
    if not missing:
        return f"no actuated joint has a {limit}"
    joints = ", ".join(repr(n) for n in missing)
    many = len(missing) > 1
    return f"the actuated joint{'s' if many else ''} {joints} {'have' if many else 'has'} no {limit}"


# Colour and line style of each index; passive force wide and light, so that an active force
# ellipse drawn dashed on top of it (they often coincide) stays visible.
INDICES: tuple[IndexEntry, ...] = (
    IndexEntry("kinematic", "(9)", TWIST, {"color": "#1f62b4", "linestyle": "-", "linewidth": 1.8, "zorder": 6}),
    IndexEntry(
        "active_force", "(15)", WRENCH,
        {"color": "#c8102e", "linestyle": (0, (5, 2.5)), "linewidth": 1.6, "zorder": 7},
    ),
    IndexEntry(
        "passive_force", "(16)", WRENCH,
        {"color": "#35a047", "linestyle": "-", "linewidth": 3.2, "alpha": 0.55, "zorder": 5},
    ),
    IndexEntry("kinematic_active", "R_ak", TWIST, {"color": "#7b4fa8", "linestyle": "-.", "linewidth": 1.6, "zorder": 6}),
    IndexEntry(
        "kinematic_passive", "R_pk", TWIST,
        {"color": "#8c5a3c", "linestyle": (0, (1, 1.5)), "linewidth": 1.8, "zorder": 6},
    ),
    IndexEntry(
        "force_worst_optimized", "(17)", WRENCH,
        {"color": "#e07b00", "linestyle": (0, (6, 2, 1, 2)), "linewidth": 1.6, "zorder": 7},
    ),
)
"""The eigen-indices, in the order of the JSON, the tables and the sweep's columns."""

POLYTOPES: tuple[PolytopeEntry, ...] = (
    PolytopeEntry("velocity_polytope", "velocity", "velocity_limit", TWIST, "velocity_polytope", "kinematic"),
    PolytopeEntry("force_polytope", "force", "torque_limit", WRENCH, "force_polytope", "active_force"),
)
"""The capacity polytopes, in the order of the JSON and the sweep's columns."""

@dataclass(frozen=True)
class ClosureEntry:
    """The friction analysis (:mod:`manipcli.friction`): force closure, grasp quality and the
    balance of a load. ``name`` is its JSON key (``closure``) and the prefix of its sweep
    columns; ``on`` the contact keys whose presence on some contact makes it part of the result."""

    name: str
    on: tuple[str, ...]


CLOSURE: tuple[ClosureEntry, ...] = (ClosureEntry("closure", ("friction", "torsional_friction")),)
"""The friction analysis's one part, its key in the JSON (when some contact has friction data)."""
CLOSURE_MEASURES = ("force_closure", "epsilon", "margin")
"""Its columns in a sweep's rows (``closure.force_closure`` ...)."""

INDEX_STATISTICS = ("min", "max", "isotropy", "volume")
"""The statistics of an index in each row of a sweep (:func:`manipcli.sweep.summaries`), in column order."""
INDEX_COUNTS = ("zero", "infinite", "eigenvalues")
"""An index's counts and eigenvalues in each row of a sweep, after its statistics."""
POLYTOPE_MEASURES = ("volume", "radius_translation", "radius_rotation", "unbounded")
"""The measures of a capacity polytope in each row of a sweep (:data:`manipcli.sweep.POLYTOPE_MEASURES`)."""


@dataclass(frozen=True)
class AnalysisEntry:
    """One analysis: its module, the key of its part of the result, and its parts (the entries
    above), with the columns each part has in a sweep's rows."""

    name: str
    module: str
    parts: tuple[IndexEntry, ...] | tuple[PolytopeEntry, ...] | tuple[ClosureEntry, ...]
    columns: tuple[str, ...]
    #: whether it is computed only when asked (``--polytopes``, ``polytopes=True``)
    on_request: bool = False

    def column_names(self) -> list[str]:
        """The names of its sweep columns, ``part.column``, in order."""
        return [f"{p.name}.{c}" for p in self.parts for c in self.columns]


# --- compliance (manipcli.compliance): computed when the file gives some stiffness -----------

COMPLIANCE_INDICES: tuple[IndexEntry, ...] = (
    IndexEntry(
        "internal_force", "λ_t", CONTACT_FORCE,
        {"color": "#5a5a5a", "linestyle": (0, (3, 1.5)), "linewidth": 1.6, "zorder": 6},
    ),
)
"""The compliance's eigen-index: contact forces per actuator torque over the internal forces."""
COMPLIANCE_MEASURES = ("stiffness_min", "stiffness_max", "free", "rigid", "controllable_internal_forces")
"""The compliance's own columns in a sweep's rows, ``compliance.<measure>``: the smallest and
largest principal stiffness, the free and rigid directions, the controllable internal forces."""

ANALYSES: tuple[AnalysisEntry, ...] = (
    AnalysisEntry("indices", "manipcli.analysis", INDICES, (*INDEX_STATISTICS, *INDEX_COUNTS)),
    AnalysisEntry("polytopes", "manipcli.polytope", POLYTOPES, POLYTOPE_MEASURES, on_request=True),
    AnalysisEntry("compliance", "manipcli.compliance", COMPLIANCE_INDICES, (*INDEX_STATISTICS, *INDEX_COUNTS), on_request=True),
    # friction and closure: when some contact has friction data (docs/closure.md)
    AnalysisEntry("closure", "manipcli.friction", CLOSURE, CLOSURE_MEASURES, on_request=True),
)
"""Every analysis, in the order of the outputs."""

INDEX = MappingProxyType({e.name: e for e in INDICES})
"""The index entries by name."""
POLYTOPE = MappingProxyType({e.name: e for e in POLYTOPES})
"""The polytope entries by name."""

# --- the names the output modules have used (derived here, so that there is one list) --------

INDEX_NAMES = tuple(e.name for e in INDICES)
KINEMATIC_INDICES = tuple(e.name for e in INDICES if e.kinematic)
FORCE_INDICES = tuple(e.name for e in INDICES if not e.kinematic)
SPACES = {e.name: (e.task, e.joint) for e in INDICES}
"""Per index, the (task space, joint space) of its principal directions."""
INDEX_TITLES = {e.name: (e.title, e.paper) for e in INDICES}
"""Per index, its title and its name in the paper, as the tables show them."""
STYLE = {e.name: dict(e.style) for e in INDICES}
"""Per index, the matplotlib keywords of its ellipses."""
POLYTOPE_LIMITS = {e.name: e.limit for e in POLYTOPES}
"""Per capacity polytope, the actuator limit it needs on every actuated joint."""
POLYTOPE_OF = {e.drawn_with: e.kind for e in POLYTOPES}
"""Per index drawn with a polytope, the kind of that polytope."""


def index(name: str) -> IndexEntry:
    """The entry of the index ``name``; a :class:`KeyError` naming the indices otherwise."""
    try:
        return INDEX[name]
    except KeyError:
        raise KeyError(f"unknown index {name!r}: choose among {', '.join(INDEX_NAMES)}") from None


def polytope(name: str) -> PolytopeEntry:
    """The entry of the capacity polytope ``name``; a :class:`KeyError` naming them otherwise."""
    try:
        return POLYTOPE[name]
    except KeyError:
        raise KeyError(f"unknown polytope {name!r}: choose among {', '.join(POLYTOPE)}") from None
