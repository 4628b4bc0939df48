"""The result of an analysis: numpy arrays for scripts, and the JSON dictionary of ``manip analyze``."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import orjson

from .analysis import INDEX_NAMES, Analysis, Index
from .assembly import Assembly
from .kinematics import Kinematics

if TYPE_CHECKING:  # pragma: no cover
    from .model import Mechanism

FORMAT = "manipcli.analysis/1"

# Where each index lives: (task space, joint space) of its principal directions.
SPACES = {
    "kinematic": ("twist", "velocity"),
    "kinematic_active": ("twist", "velocity"),
    "kinematic_passive": ("twist", "velocity"),
    "active_force": ("wrench", "torque"),
    "passive_force": ("wrench", "torque"),
    "force_worst_optimized": ("wrench", "torque"),
}


@dataclass(frozen=True)
class Result:
    """One analysed mechanism. ``to_dict()`` is exactly the JSON of ``manip analyze``."""

    mechanism: Mechanism
    file: str
    kinematics: Kinematics
    assembly: Assembly
    analysis: Analysis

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
        return self.analysis.warnings

    def __getitem__(self, name: str) -> Index:
        return self.analysis.indices[name]

    def to_dict(self, directions: bool = False) -> dict[str, Any]:
        """The analysis as JSON-ready data (non-finite numbers become ``null``)."""
        asm = self.assembly
        an = self.analysis
        out: dict[str, Any] = {
            "format": FORMAT,
            "name": self.mechanism.name,
            "file": self.file,
            "planar": self.mechanism.planar,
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
        for name in INDEX_NAMES:
            out[name] = index_dict(an.indices[name], asm, name, directions)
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
        out["warnings"] = list(an.warnings)
        return sanitize(out)

    def to_json(self, directions: bool = False, indent: int | None = 2) -> str:
        """Strict RFC 8259 JSON of :meth:`to_dict`."""
        return dumps(self.to_dict(directions), indent=indent)


def index_dict(ix: Index, asm: Assembly, name: str, directions: bool) -> dict[str, Any]:
    out: dict[str, Any] = {
        "eigenvalues": [float(v) for v in ix.eigenvalues],
        "zero": ix.zero,
        "infinite": ix.infinite,
        "semi_axes": [float(v) for v in ix.semi_axes],
    }
    if directions:
        task_space, joint_space = SPACES[name]
        out["task_labels"] = asm.twist_labels if task_space == "twist" else asm.wrench_labels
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


def dumps(data: Any, indent: int | None = 2) -> str:
    """Strict JSON, indented by 2 or (``indent=None``) compact: keys in insertion order, numbers
    in their shortest round-trip form (orjson), non-finite ones as ``null``, numpy scalars and
    arrays as numbers and lists, non-ASCII text as it is but for U+2028 and U+2029, which are
    escaped: JavaScript and readers that split lines on them would break a record (a name may
    hold them)."""
    if indent not in (None, 2):
        raise ValueError(f"indent must be 2 or None, not {indent!r}")
    option = orjson.OPT_SERIALIZE_NUMPY | (orjson.OPT_INDENT_2 if indent else 0)
    text = orjson.dumps(data, option=option).decode()
    return text.replace("\u2028", "\\u2028").replace("\u2029", "\\u2029")


MATRICES_FORMAT = "manipcli.matrices/1"


def labelled(M: np.ndarray, rows: list[str], cols: list[str]) -> dict[str, Any]:
    """A matrix with its row and column labels, as JSON-ready data."""
    return {"rows": list(rows), "cols": list(cols), "data": [[float(x) for x in r] for r in M]}


def matrices_dict(asm: Assembly, name: str, file: str) -> dict[str, Any]:
    """The assembled matrices of ``manip matrices --format json``, each with its labels."""
    act, pas = asm.actuated_names, asm.passive_names
    return sanitize(
        {
            "format": MATRICES_FORMAT,
            "name": name,
            "file": file,
            "planar": asm.planar,
            "J_tilde": labelled(asm.J_tilde, asm.velocity_labels, asm.joint_names),
            "G_tilde": labelled(asm.G_tilde, asm.wrench_labels, asm.contact_force_labels),
            "H": labelled(asm.H, asm.row_labels, asm.contact_force_labels),
            "J_a": labelled(asm.J_a, asm.row_labels, act),
            "J_p": labelled(asm.J_p, asm.row_labels, pas),
            "G": labelled(asm.G, asm.wrench_labels, asm.row_labels),
        }
    )
