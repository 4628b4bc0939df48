"""What a validated mechanism offers besides its keys, shared by the models and the records.

A mechanism is either an instance of the Pydantic models of :mod:`manipcli.model` (the
Python API) or a record made by the compiled validator of :mod:`manipcli.validation` (the
command line, which does not load Pydantic's model machinery). Both hold the same values;
the behaviour they share lives here, in plain Python, so that neither needs the other.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from .model import Joint

WeightSpec = float | list[float] | list[list[float]]


def as3(v) -> np.ndarray:
    """A 2- or 3-vector as a 3-vector (planar vectors get z = 0)."""
    a = np.asarray(v, dtype=float)
    return np.array([a[0], a[1], 0.0]) if a.shape == (2,) else a


class MechanismViews:
    """Derived views of a mechanism (``limbs``, ``angle_unit``)."""

    __slots__ = ()

    @property
    def joints(self) -> list[tuple[int, int, Joint]]:
        """Every joint as ``(limb index, joint index, joint)``, limbs then joints in file order."""
        return [(i, k, j) for i, limb in enumerate(self.limbs) for k, j in enumerate(limb.joints)]  # type: ignore[attr-defined]

    @property
    def angle_scale(self) -> float:
        return math.pi / 180.0 if self.angle_unit == "deg" else 1.0  # type: ignore[attr-defined]


VIEWS: dict[str, type] = {"Mechanism": MechanismViews}


def one_weight_message(value: Any, handler: Any, info: Any = None) -> Any:
    """Validate a weight, replacing the errors of every union branch with one message."""
    from pydantic_core import ValidationError

    try:
        return handler(value)
    except ValidationError as exc:
        if any(e["type"] == "finite_number" for e in exc.errors()):
            raise ValueError("a weight must be finite (no .nan or .inf)") from None
        raise ValueError(
            "a weight is a positive number, a list of positive numbers (the diagonal) "
            "or a square matrix (list of rows)"
        ) from None


# The validators of the models, by (model, method), for records; and the default factories of
# the models, by name, with the model whose every-default instance they make.
METHODS = {("Weights", "_one_message"): one_weight_message}
DEFAULTS = {"_identity_base": "Base", "_default_weights": "Weights"}
