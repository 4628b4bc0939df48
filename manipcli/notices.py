"""Warnings of the analysis as data: a code and its numbers, and the one text made of them.

A :class:`Notice` is the text of a warning (a ``str``: it is printed, written to the JSON's
``warnings`` and compared as the text it always was) that also carries what it was made of:
``notice.code`` names the kind of warning and ``notice.data`` holds its numbers and names.
Each code has one template (:data:`TEMPLATES`), the only place its words are written, so that
a warning is formatted once, from its data, wherever it arises. A warning about an eigenproblem
shared by several indices is the same data under each index's name (:meth:`Notice.renamed`),
never its text rewritten.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any


def _rank_margin(d: Mapping[str, Any]) -> str:
    return (
        f"rank of {d['matrix']} decided as {d['rank']} with margin {d['margin']:.3g} "
        f"(threshold {d['threshold']:.3g}): the result may change with another tolerance"
    )


def _negative_dimension(d: Mapping[str, Any]) -> str:
    return (
        "the rank decisions disagree with each other (a negative dimension): the "
        "configuration is within the tolerance of a singularity; try another tolerance"
    )


def _hyperstatic(d: Mapping[str, Any]) -> str:
    return (
        f"the system is hyperstatic: {d['count']} contact force combination(s) load neither the "
        "object nor any joint; they are excluded from the force indices"
    )


def _not_zero(d: Mapping[str, Any]) -> str:
    return (
        f"{d['index']}: an eigenvalue expected to vanish is {d['value']:.3g} "
        f"(largest {d['largest']:.3g}); a rank decision is close to the tolerance"
    )


def _not_infinite(d: Mapping[str, Any]) -> str:
    return (
        f"{d['index']}: an eigenvalue expected to be infinite is {d['value']:.3g}; "
        "a rank decision is close to the tolerance"
    )


def _wide_span(d: Mapping[str, Any]) -> str:
    return (
        f"{d['index']}: its eigenvalues span more than {d['decades']} decades (largest "
        f"{d['largest']:.3g}, smallest {d['smallest']:.3g}): the smallest are at the level of round-off "
        "(identity weights on lengths far from 1 mix units this way; weight the norms)"
    )


def _ill_conditioned(d: Mapping[str, Any]) -> str:
    return (
        f"{d['index']}: the eigenproblem is ill-conditioned (condition number {d['condition']:.3g}); its "
        f"eigenvalues may keep only about {d['digits']} "
        "significant digits (a configuration near a singularity, a reference point far from the "
        "mechanism, or weights of very different sizes can cause this)"
    )


def _near_singularity(d: Mapping[str, Any]) -> str:
    decision = d["decision"]  # the margin warning of the same rank decision, said first, or None
    first = f"{decision}; " if decision is not None else ""
    return (
        f"{first}the configuration is close to a singularity: {d['matrix']} keeps a singular value of "
        f"{d['kept']:.3g}, {d['relative']:.2g} of its scale"
        + ("" if decision is not None else f" ({d['kept'] / d['threshold']:.3g} times the rank threshold {d['threshold']:.3g})")
        + f", so the eigenproblems of {', '.join(d['indices'])} are nearly "
        "singular too (their eigenvalues span many decades, the smallest or the largest keep few "
        "digits); weights do not cause this: move away from the singularity, or, if the singular "
        "configuration was meant, write it exactly (angles rounded to 6 digits leave it about 1e-7 off)"
    )


def _lost_directions(d: Mapping[str, Any]) -> str:
    parts = []
    for name, here, to_zero, to_infinity in d["indices"]:
        went = " and ".join(f"{count} to {where}" for count, where in ((to_zero, "0"), (to_infinity, "infinity")) if count)
        parts.append(f"{name} {here} against {here + to_zero + to_infinity} ({went})")
    return (
        "a singular configuration: indices have fewer eigenvalues here than at the regular "
        f"configurations nearby: {'; '.join(parts)}; their min, max, isotropy and volume count each "
        "lost direction as the eigenvalue it went to (0 or infinity)"
    )


def _not_computed(d: Mapping[str, Any]) -> str:
    return f"{d['polytope']}: not computed: {d['reason']}"


# --- compliance (manipcli.compliance) ---------------------------------------------------------


def _compliance_unstable(d: Mapping[str, Any]) -> str:
    return (
        f"compliance: the preload makes {d['count']} principal stiffness(es) negative: the grasp "
        "is unstable in those directions (a small wrench there is not resisted but amplified)"
    )


def _setpoint_locked(d: Mapping[str, Any]) -> str:
    return (
        f"compliance: the set-point of the rigid actuated joint {d['joint']!r} cannot change without "
        "breaking a rigid contact (a rigid loop): its column of the set-point maps is zero"
    )


def _setpoint_free(d: Mapping[str, Any]) -> str:
    return (
        "compliance: a set-point change moves a free direction of the mechanism (zero stiffness): "
        "the set-point maps give the part of least norm"
    )


def _rigid_hyperstatic(d: Mapping[str, Any]) -> str:
    return (
        f"compliance: the rigid contacts and actuators hold {d['count']} force combination(s) that no "
        "stiffness determines: the set-point maps give the forces of least norm in them"
    )


def _preload_passive(d: Mapping[str, Any]) -> str:
    return (
        f"compliance: the preload loads the free passive joint(s) {', '.join(repr(j) for j in d['joints'])}: "
        "it is not in equilibrium with them (give them a spring, or a preload with J_p^T t0 = 0)"
    )


_COMPLIANCE_TEMPLATES = {
    "compliance_unstable": _compliance_unstable,  # a negative principal stiffness (preload)
    "setpoint_locked": _setpoint_locked,  # a rigid actuator inside a rigid loop
    "setpoint_free": _setpoint_free,  # a set-point change excites a free mode
    "rigid_hyperstatic": _rigid_hyperstatic,  # forces of rigid parts no stiffness determines
    "preload_passive": _preload_passive,  # J_p^T t0 != 0 on a free passive joint
}
def _closure_solver(d: Mapping[str, Any]) -> str:
    return f"closure: the linear program of {d['problem']} did not solve ({d['message']}); its result counts as not holding"


TEMPLATES: Mapping[str, Callable[[Mapping[str, Any]], str]] = MappingProxyType(
    {
        # a rank decision whose singular values clear the threshold by less than the warning margin
        "rank_margin": _rank_margin,
        # rank decisions that give a negative dimension
        "negative_dimension": _negative_dimension,
        # ker G ∩ ker J^T ≠ {0}
        "hyperstatic": _hyperstatic,
        # an eigenvalue imposed as zero (infinite) by the rank decisions that is not small (large)
        "not_zero": _not_zero,
        "not_infinite": _not_infinite,
        # finite eigenvalues more than 13 decades apart
        "wide_span": _wide_span,
        # a definite form (or a weight) conditioned worse than 1e8 / eps
        "ill_conditioned": _ill_conditioned,
        # the eigenproblem warnings of a point near a singularity, said once with their cause
        "near_singularity": _near_singularity,
        # the directions the indices lost at a singular configuration (manipcli.singular)
        "lost_directions": _lost_directions,
        # a capacity polytope asked for and not computed
        "not_computed": _not_computed,
        **_COMPLIANCE_TEMPLATES,
        # friction and closure (manipcli.friction): a linear program that failed other than infeasible
        "closure_solver": _closure_solver,
    }
)
"""Each warning's code and its one template (the data it reads: see each function)."""


class Notice(str):
    """A warning: its text (this ``str``), its ``code`` (a key of :data:`TEMPLATES`) and its
    ``data``, from which the text was made."""

    code: str
    data: Mapping[str, Any]

    def __new__(cls, code: str, **data: Any) -> Notice:
        self = super().__new__(cls, TEMPLATES[code](data))
        self.code = code
        self.data = MappingProxyType(dict(data))
        return self

    def __reduce__(self) -> tuple[Any, ...]:  # pickled as its data (to and from the worker processes)
        return (_rebuild, (self.code, dict(self.data)))

    @property
    def about(self) -> str | None:
        """The index the warning is about, for an eigenproblem's warning (else None)."""
        value = self.data.get("index")
        return value if isinstance(value, str) else None

    def renamed(self, index: str) -> Notice:
        """The same warning about the index ``index`` (an eigenproblem several indices share)."""
        return self if self.about == index else Notice(self.code, **{**self.data, "index": index})

    def as_dict(self) -> dict[str, Any]:
        """The warning as data: ``{"code": ..., **numbers}`` (a notice it holds, as its text)."""
        return {"code": self.code, **{k: str(v) if isinstance(v, Notice) else v for k, v in self.data.items()}}


def _rebuild(code: str, data: dict[str, Any]) -> Notice:
    return Notice(code, **data)
