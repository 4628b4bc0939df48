"""The mechanism file as Pydantic models: every key, its type, default and description.

The checks that span several keys are in :mod:`manipcli.semantics`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidatorFunctionWrapHandler,
    WrapValidator,
    field_validator,
)

WeightSpec = float | list[float] | list[list[float]]

CONTACT_TYPES = (
    "point",
    "hard_finger",
    "soft_finger",
    "line",
    "line_friction",
    "planar",
    "complete",
    "revolute",
    "prismatic",
    "spherical",
)
ContactType = Literal[
    "point",
    "hard_finger",
    "soft_finger",
    "line",
    "line_friction",
    "planar",
    "complete",
    "revolute",
    "prismatic",
    "spherical",
]

Vector = Annotated[
    list[float],
    Field(min_length=2, max_length=3, description="2 or 3 numbers (3 in a spatial file)"),
]
Matrix4 = Annotated[
    list[Annotated[list[float], Field(min_length=4, max_length=4)]],
    Field(min_length=4, max_length=4, description="4x4 homogeneous transform, rows first"),
]


def _one_message(value: Any, handler: ValidatorFunctionWrapHandler, what: str, message: str) -> Any:
    """``handler(value)``, or one message for a value of a union that no branch accepts, in place
    of the errors of every branch: ``message``, or that the ``what`` must be finite."""
    try:
        return handler(value)
    except ValidationError as exc:
        if any(e["type"] == "finite_number" for e in exc.errors()):
            raise ValueError(f"a {what} must be finite (no .nan or .inf)") from None
        raise ValueError(message) from None


class _Strict(BaseModel):
    model_config = ConfigDict(strict=True, extra="forbid", allow_inf_nan=False, frozen=True)


class Base(_Strict):
    """Pose of a limb's base frame in the world: position and roll-pitch-yaw, or a 4x4 matrix."""

    position: Vector | None = Field(None, description="origin of the base frame, world frame")
    rpy: Annotated[list[float], Field(min_length=3, max_length=3)] | None = Field(
        None,
        description="roll, pitch, yaw about the fixed x, y, z axes: R = Rz(yaw) Ry(pitch) Rx(roll)",
    )
    matrix: Matrix4 | None = Field(
        None, description="4x4 homogeneous transform world <- base; excludes position and rpy"
    )


Triple = Annotated[list[float], Field(min_length=3, max_length=3)]
Limit = float | Annotated[list[float], Field(min_length=2, max_length=2)]


class Origin(_Strict):
    """Pose of a joint frame in the previous link's frame (URDF's ``<origin>``)."""

    xyz: Triple = Field(default_factory=lambda: [0.0, 0.0, 0.0], description="position, previous link frame")
    rpy: Triple = Field(
        default_factory=lambda: [0.0, 0.0, 0.0],
        description="roll, pitch, yaw about the fixed x, y, z axes: R = Rz(yaw) Ry(pitch) Rx(roll)",
    )


class Mimic(_Strict):
    """A joint that moves with another: value = multiplier x leader's value + offset (URDF's ``<mimic>``)."""

    joint: str = Field(min_length=1, description="name of the leading joint")
    multiplier: float = Field(1.0, description="ratio of this joint's motion to the leader's")
    offset: float = Field(0.0, description="value of this joint when the leader's is 0 (file units)")


class Joint(_Strict):
    """One joint; its variable (theta or d) holds the analysed configuration.

    In a DH limb (``standard``, ``modified``), ``theta, d, a, alpha`` place it; in a ``urdf``
    limb, ``origin`` and ``axis`` do, and a joint may be ``fixed`` or follow another (``mimic``).
    """

    name: str = Field(min_length=1, description="unique name of the joint in the mechanism")
    type: Literal["revolute", "prismatic", "fixed"] = Field(
        description="revolute | prismatic | fixed (fixed: convention urdf only)"
    )
    actuated: bool | None = Field(
        None, description="true: driven by an actuator; false: passive (free); absent for fixed and mimic joints"
    )
    theta: float = Field(0.0, description="DH angle about z; the value of a revolute joint")
    d: float = Field(0.0, description="DH offset along z; the value of a prismatic joint")
    a: float = Field(0.0, description="DH length along x")
    alpha: float = Field(0.0, description="DH twist about x")
    origin: Origin | None = Field(None, description="convention urdf: pose of the joint frame in the previous link's frame")
    axis: Triple | None = Field(
        None, description="convention urdf: the joint's axis in its frame (default [1, 0, 0], as in URDF)"
    )
    child: str | None = Field(None, min_length=1, description="name of the link this joint moves (contacts may name it)")
    mimic: Mimic | None = Field(None, description="convention urdf: this joint moves with another")
    position_limit: Annotated[list[float], Field(min_length=2, max_length=2)] | None = Field(
        None, description="[lower, upper] of the joint's value (file units)"
    )
    velocity_limit: Limit | None = Field(
        None, description="actuator speed limit: a positive number (symmetric) or [min, max]"
    )
    torque_limit: Limit | None = Field(
        None, description="actuator torque (force, prismatic) limit: a positive number or [min, max]"
    )

    # compliance (docs/compliance.md)
    stiffness: float | None = Field(
        None,
        description="compliance: an actuated joint's servo stiffness (absent: rigid), a passive joint's spring "
        "(absent: free); N·length/rad (revolute, per the file's angle unit) or N/length (prismatic)",
    )

    @field_validator("velocity_limit", "torque_limit", mode="wrap")
    @classmethod
    def _one_limit_message(cls, value: Any, handler: ValidatorFunctionWrapHandler) -> Any:
        """One message for a bad limit, in place of the errors of both branches of the union."""
        return _one_message(value, handler, "limit", "a limit is a positive number (the range [-v, v]) or a list [min, max]")


class UrdfSource(_Strict):
    """A limb read from a URDF file: the chain of joints from one link to another."""

    file: str = Field(min_length=1, description="the URDF (or xacro) file, relative to the mechanism file")
    base_link: str = Field(min_length=1, description="the link at the limb's base (placed by `base`)")
    tip_link: str = Field(min_length=1, description="the last link of the limb (above base_link too: the joints are walked up, inverted)")
    through: str | None = Field(
        None,
        min_length=1,
        description="the link where the chain turns, when base_link and tip_link hang from it on different branches "
        "(two arms of one torso read as one limb): up from base_link to it, then down to tip_link",
    )
    prefix: str = Field("", description="put in front of the joint names (two limbs from one file)")
    limits: bool = Field(
        True,
        description="false: the URDF's <limit> values (position, velocity, effort) are not read; "
        "the limb's velocity_limit and torque_limit may still give some",
    )
    package_path: list[Annotated[str, Field(min_length=1)]] = Field(
        [], description="directories of ROS packages (relative to the mechanism file) for $(find PKG), package:// "
        "and the includes of a xacro file, besides ROS_PACKAGE_PATH and AMENT_PREFIX_PATH"
    )
    xacro_args: dict[str, str | float | bool] = Field({}, description="values of a xacro file's $(arg NAME)")
    xacro_env: list[Annotated[str, Field(min_length=1)]] = Field(
        [], description="environment variables a xacro file may read ($(env NAME), $(optenv NAME))"
    )


def _limit_value(value: Any, handler: ValidatorFunctionWrapHandler) -> Any:
    """One message for a bad limit of a limb's ``velocity_limit``/``torque_limit`` map."""
    return _one_message(value, handler, "limit", "a limit is a positive number (the range [-v, v]) or a list [min, max]")


LimitByJoint = dict[str, Annotated[Limit, WrapValidator(_limit_value)]]


class Limb(_Strict):
    """A serial chain of joints from a base; link k is moved by joints 1..k."""

    name: str = Field(min_length=1, description="unique name of the limb")
    base: Base = Field(default_factory=Base, description="pose of the base frame (default identity)")
    convention: Literal["standard", "modified", "urdf"] = Field(
        "standard",
        description="standard (distal) DH: T = Rz(theta) Tz(d) Tx(a) Rx(alpha); "
        "modified (Craig): T = Rx(alpha) Tx(a) Rz(theta) Tz(d); "
        "urdf: T = origin, then the motion about (along) axis",
    )
    joints: list[Joint] = Field(default_factory=list, description="joints from base to tip")
    base_link: str | None = Field(None, min_length=1, description="the name of link 0, the base (contacts may name it)")
    urdf: UrdfSource | None = Field(None, description="read the joints from a URDF file (in place of `joints`)")
    q: dict[str, float] | None = Field(
        None, description="with urdf: joint values by the URDF's joint names (file units); missing: 0"
    )
    passive: list[str] | None = Field(
        None, description="with urdf: the URDF's joints that are passive (default: every moving joint actuated)"
    )
    velocity_limit: LimitByJoint | None = Field(
        None,
        description="with urdf: actuator speed limits by the URDF's joint names, in place of the URDF's "
        "(file units): a positive number or [min, max]",
    )
    torque_limit: LimitByJoint | None = Field(
        None,
        description="with urdf: actuator torque (force) limits by the URDF's joint names, in place of "
        "the URDF's effort: a positive number or [min, max]",
    )

    @property
    def link_names(self) -> list[str | None]:
        """The name of each link 0..n, where it has one: ``base_link`` (the URDF's, for a limb
        read from one) for link 0, and each joint's ``child`` for the link it moves."""
        base = self.base_link or (self.urdf.base_link if self.urdf else None)
        return [base, *(j.child for j in self.joints)]

    def link_index(self, link: int | str | None) -> int | None:
        """A contact's ``link`` as an index 0..n (None: the last link; a name the limb does not
        have: None)."""
        if link is None:
            return len(self.joints)
        if isinstance(link, int):
            return link
        names = self.link_names
        return names.index(link) if link in names else None


class Contact(_Strict):
    """A contact or joint-contact between a limb link and the object (Tables 1 and 2)."""

    name: str = Field(min_length=1, description="unique name of the contact")
    limb: str = Field(min_length=1, description="name of the limb that touches the object")
    link: int | str | None = Field(
        None,
        description="link k is moved by joints 1..k of the limb (0: its base), or a link's name "
        "(a URDF link, a joint's child); default last",
    )
    type: ContactType = Field(description="contact type of Table 1 or joint model of Table 2")
    frame: Literal["link", "world"] = Field(
        "link", description="frame in which position, normal, tangent and axis are given"
    )
    position: Vector | None = Field(None, description="contact point (default the frame origin)")
    normal: Vector | None = Field(None, description="contact normal z_i")
    tangent: Vector | None = Field(None, description="contact tangent x_i (the line of a line)")
    axis: Vector | None = Field(None, description="joint axis z_i of a revolute or prismatic contact")
    # compliance (docs/compliance.md)
    stiffness: WeightSpec | None = Field(
        None,
        description="compliance: the contact's stiffness over its constrained components (in the order of its rows "
        "in `manip matrices`): a positive number, a list (one per component) or a symmetric positive definite "
        "matrix; absent: rigid",
    )
    preload: list[float] | None = Field(
        None,
        description="compliance: the force (and moment) the limb applies to the object here, one number per "
        "constrained component, in the order of its rows in `manip matrices`",
    )

    @field_validator("stiffness", mode="wrap")
    @classmethod
    def _one_stiffness_message(cls, value: Any, handler: ValidatorFunctionWrapHandler) -> Any:
        """One message for a bad stiffness, in place of the errors of every branch of the union."""
        return _one_message(
            value, handler, "stiffness",
            "a stiffness is a positive number, a list of positive numbers (one per constrained component) "
            "or a symmetric positive definite matrix (list of rows)",
        )
    # friction (docs/closure.md): a contact with either key is unilateral, inside its cone
    friction: float | None = Field(
        None, description="Coulomb friction coefficient mu >= 0 (point, hard_finger, soft_finger): the contact "
        "is unilateral, its tangential force at most mu times the normal one (normal into the object)"
    )
    torsional_friction: float | None = Field(
        None, description="soft_finger, spatial: the torsional moment about the normal at most mu_t times the "
        "normal force (a length; absent: free)"
    )

    @field_validator("link", mode="wrap")
    @classmethod
    def _one_link_message(cls, value: Any, handler: ValidatorFunctionWrapHandler) -> Any:
        """One message for a bad link, in place of the errors of both branches of the union."""
        try:
            return handler(value)
        except ValidationError:
            shown = repr(value) if isinstance(value, (int, float, str, bool)) else type(value).__name__
            raise ValueError(f"must be a whole number (the link's index) or a link's name, got {shown}") from None


class Weights(_Strict):
    """Positive definite weights of the four norms: a scalar, a diagonal list or a full matrix."""

    Wu: WeightSpec | None = Field(None, description="object twist weight, d x d (default identity)")
    Wq: WeightSpec | None = Field(
        None, description="actuated joint velocity weight, q_a x q_a, in file order"
    )
    Ww: WeightSpec | None = Field(None, description="object wrench weight, d x d")
    Wtau: WeightSpec | None = Field(None, description="actuated joint torque weight, q_a x q_a")
    Wt: WeightSpec | None = Field(
        None, description="contact force weight, t x t, in the order of the rows of `manip matrices` (the internal_force index)"
    )

    @field_validator("Wu", "Wq", "Ww", "Wtau", "Wt", mode="wrap")
    @classmethod
    def _one_weight_message(cls, value: Any, handler: ValidatorFunctionWrapHandler) -> Any:
        """One message for a bad weight, in place of the errors of every branch of the union."""
        return _one_message(
            value, handler, "weight",
            "a weight is a positive number, a list of positive numbers (the diagonal) or a square matrix (list of rows)",
        )


class ObjectSpec(_Strict):
    """The reference member: the point about which its twist and wrench are taken."""

    position: Vector = Field(description="reference point p, world frame")
    load: list[float] | None = Field(
        None, description="an external wrench on the object at p, task coordinates (fx, fy, mz or fx .. mz): "
        "the contacts' forces that bear it (docs/closure.md)"
    )


@dataclass(frozen=True)
class WeightMatrices:
    """The weights of the four norms as matrices: ``W_u`` and ``W_w`` (d, d), ``W_q`` and
    ``W_tau`` (q_a, q_a), in the file's units."""

    W_u: np.ndarray
    W_q: np.ndarray
    W_w: np.ndarray
    W_tau: np.ndarray


def weight_matrix(spec: WeightSpec | None, size: int) -> np.ndarray:
    """A weight as given in the file (None, scalar, diagonal list or full matrix), ``size x size``."""
    if spec is None:
        return np.eye(size)
    if isinstance(spec, (int, float)):
        return float(spec) * np.eye(size)
    W = np.array(spec, dtype=float)
    return np.diag(W) if W.ndim == 1 else W


class Mechanism(_Strict):
    """A cooperating system: limbs of DH joints touching one object at contacts."""

    name: str = Field(description="free text, echoed in every output")
    planar: bool = Field(False, description="true: planar system in the xy plane (d = 3)")
    angle_unit: Literal["rad", "deg"] = Field("rad", description="unit of every angle in the file")
    length_unit: str | None = Field(
        None,
        min_length=1,
        description="name of the unit of every length in the file (such as m or mm), echoed in the output",
    )
    object: ObjectSpec = Field(description="the reference member")
    limbs: list[Limb] = Field(min_length=1, description="the limbs (fingers, arms, legs)")
    contacts: list[Contact] = Field(min_length=1, description="contacts with the object")
    weights: Weights = Field(default_factory=Weights, description="weights of the norms")

    @field_validator("length_unit")
    @classmethod
    def _unit_name(cls, value: str | None) -> str | None:
        """A unit's name is a short word on one line, as it is printed in headers and on axes."""
        if value is not None and (len(value) > 16 or not value.isprintable() or value != value.strip()):
            raise ValueError("must be the short name of a unit on one line (such as m or mm), at most 16 characters")
        return value

    @property
    def joints(self) -> list[tuple[int, int, Joint]]:
        """Every joint as ``(limb index, joint index, joint)``, limbs then joints in file order."""
        return [(i, k, j) for i, limb in enumerate(self.limbs) for k, j in enumerate(limb.joints)]

    @property
    def angle_scale(self) -> float:
        """Radians per unit of the file's angles."""
        return math.pi / 180.0 if self.angle_unit == "deg" else 1.0

    def weight_matrices(self) -> WeightMatrices:
        """The four weights as matrices of the sizes the analysis needs."""
        d = 3 if self.planar else 6
        q_a = sum(1 for _, _, j in self.joints if j.actuated)
        w = self.weights
        return WeightMatrices(
            weight_matrix(w.Wu, d), weight_matrix(w.Wq, q_a), weight_matrix(w.Ww, d), weight_matrix(w.Wtau, q_a)
        )
