"""The mechanism file as validated data: Pydantic models and the checks that span several keys."""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    ValidatorFunctionWrapHandler,
    field_validator,
)

from .errors import Path, Problem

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
WeightSpec = float | list[float] | list[list[float]]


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


class Joint(_Strict):
    """One Denavit-Hartenberg joint; its variable (theta or d) holds the analysed configuration."""

    name: str = Field(min_length=1, description="unique name of the joint in the mechanism")
    type: Literal["revolute", "prismatic"] = Field(description="revolute | prismatic")
    actuated: bool = Field(description="true: driven by an actuator; false: passive (free)")
    theta: float = Field(0.0, description="DH angle about z (the variable of a revolute joint)")
    d: float = Field(0.0, description="DH offset along z (the variable of a prismatic joint)")
    a: float = Field(0.0, description="DH length along x")
    alpha: float = Field(0.0, description="DH twist about x")


class Limb(_Strict):
    """A serial chain of joints from a base; link k is moved by joints 1..k."""

    name: str = Field(min_length=1, description="unique name of the limb")
    base: Base = Field(default_factory=Base, description="pose of the base frame (default identity)")
    convention: Literal["standard", "modified"] = Field(
        "standard",
        description="standard (distal) DH: T = Rz(theta) Tz(d) Tx(a) Rx(alpha); "
        "modified (Craig): T = Rx(alpha) Tx(a) Rz(theta) Tz(d)",
    )
    joints: list[Joint] = Field(default_factory=list, description="joints from base to tip")


class Contact(_Strict):
    """A contact or joint-contact between a limb link and the object (Tables 1 and 2)."""

    name: str = Field(min_length=1, description="unique name of the contact")
    limb: str = Field(min_length=1, description="name of the limb that touches the object")
    link: int | None = Field(
        None, description="link k is moved by joints 1..k of the limb (0: its base); default last"
    )
    type: ContactType = Field(description="contact type of Table 1 or joint model of Table 2")
    frame: Literal["link", "world"] = Field(
        "link", description="frame in which position, normal, tangent and axis are given"
    )
    position: Vector | None = Field(None, description="contact point (default the frame origin)")
    normal: Vector | None = Field(None, description="contact normal z_i")
    tangent: Vector | None = Field(None, description="contact tangent x_i (the line of a line)")
    axis: Vector | None = Field(None, description="joint axis z_i of a revolute or prismatic contact")


class Weights(_Strict):
    """Positive definite weights of the four norms: a scalar, a diagonal list or a full matrix."""

    Wu: WeightSpec | None = Field(None, description="object twist weight, d x d (default identity)")
    Wq: WeightSpec | None = Field(
        None, description="actuated joint velocity weight, q_a x q_a, in file order"
    )
    Ww: WeightSpec | None = Field(None, description="object wrench weight, d x d")
    Wtau: WeightSpec | None = Field(None, description="actuated joint torque weight, q_a x q_a")

    @field_validator("Wu", "Wq", "Ww", "Wtau", mode="wrap")
    @classmethod
    def _one_message(cls, value: Any, handler: ValidatorFunctionWrapHandler, info: ValidationInfo):
        try:
            return handler(value)
        except ValidationError:
            raise ValueError(
                "a weight is a positive number, a list of positive numbers (the diagonal) "
                "or a square matrix (list of rows)"
            ) from None


class ObjectSpec(_Strict):
    """The reference member: the point about which its twist and wrench are taken."""

    position: Vector = Field(description="reference point p, world frame")


class Mechanism(_Strict):
    """A cooperating system: limbs of DH joints touching one object at contacts."""

    name: str = Field(description="free text, echoed in every output")
    planar: bool = Field(False, description="true: planar system in the xy plane (d = 3)")
    angle_unit: Literal["rad", "deg"] = Field("rad", description="unit of every angle in the file")
    object: ObjectSpec = Field(description="the reference member")
    limbs: list[Limb] = Field(min_length=1, description="the limbs (fingers, arms, legs)")
    contacts: list[Contact] = Field(min_length=1, description="contacts with the object")
    weights: Weights = Field(default_factory=Weights, description="weights of the norms")

    # --- derived views -------------------------------------------------------------------

    @property
    def joints(self) -> list[tuple[int, int, Joint]]:
        """Every joint as ``(limb index, joint index, joint)``, limbs then joints in file order."""
        return [(i, k, j) for i, limb in enumerate(self.limbs) for k, j in enumerate(limb.joints)]

    @property
    def angle_scale(self) -> float:
        return math.pi / 180.0 if self.angle_unit == "deg" else 1.0


# --- checks across keys -----------------------------------------------------------------------

NEEDS_NORMAL_3D = {"point", "soft_finger", "line", "line_friction", "planar"}
NEEDS_NORMAL_2D = {"point", "line", "planar"}
NEEDS_TANGENT_3D = {"line", "line_friction"}
NEEDS_AXIS_3D = {"revolute", "prismatic"}
NEEDS_AXIS_2D = {"prismatic"}


def _vector_problems(
    vec: list[float] | None, path: Path, planar: bool, direction: bool
) -> list[Problem]:
    if vec is None:
        return []
    if not planar and len(vec) != 3:
        return [Problem(path, f"a spatial file needs 3 components, got {len(vec)}")]
    if planar and len(vec) == 3 and vec[2] != 0.0:
        return [Problem(path, "the third component must be 0 in a planar file")]
    if direction and float(np.linalg.norm(vec)) <= 1e-12:
        return [Problem(path, "a direction must not be the zero vector")]
    return []


def as3(v) -> np.ndarray:
    """A 2- or 3-vector as a 3-vector (planar vectors get z = 0)."""
    a = np.asarray(v, dtype=float)
    return np.array([a[0], a[1], 0.0]) if a.shape == (2,) else a


def _weight_problems(spec: WeightSpec | None, path: Path, size: int) -> list[Problem]:
    if spec is None:
        return []
    if isinstance(spec, float):
        return [] if spec > 0 else [Problem(path, f"a scalar weight must be positive, got {spec}")]
    if spec and isinstance(spec[0], list):
        rows = len(spec)
        if any(len(r) != rows for r in spec):  # type: ignore[arg-type]
            return [Problem(path, "a weight matrix must be square")]
        if rows != size:
            return [Problem(path, f"the weight matrix is {rows}x{rows}, expected {size}x{size}")]
        W = np.array(spec, dtype=float)
        scale = max(1.0, float(np.abs(W).max()))
        if not np.allclose(W, W.T, rtol=0.0, atol=1e-12 * scale):
            return [Problem(path, "a weight matrix must be symmetric")]
        if float(np.linalg.eigvalsh(W).min()) <= 1e-12 * scale:
            return [Problem(path, "a weight matrix must be positive definite")]
        return []
    if len(spec) != size:
        return [Problem(path, f"the diagonal weight has {len(spec)} entries, expected {size}")]
    if any(v <= 0 for v in spec):  # type: ignore[operator]
        return [Problem(path, "every diagonal weight must be positive")]
    return []


def semantic_problems(mech: Mechanism) -> list[Problem]:
    """Every problem that involves more than one key: names, references, sizes, directions.

    Planarity of the joint axes, which needs the kinematics, is checked in
    :func:`manipcli.kinematics.forward_kinematics`.
    """
    problems: list[Problem] = []
    planar = mech.planar

    problems += _vector_problems(mech.object.position, ("object", "position"), planar, False)

    def unique(items: list[str], where: str, key_path) -> None:
        seen: dict[str, int] = {}
        for idx, name in enumerate(items):
            if name in seen:
                problems.append(
                    Problem(key_path(idx), f"duplicate {where} name {name!r} (first at #{seen[name] + 1})")
                )
            else:
                seen[name] = idx

    unique([lb.name for lb in mech.limbs], "limb", lambda i: ("limbs", i, "name"))
    joint_names = [j.name for _, _, j in mech.joints]
    joint_paths = [("limbs", i, "joints", k, "name") for i, k, _ in mech.joints]
    unique(joint_names, "joint", lambda i: joint_paths[i])
    unique([c.name for c in mech.contacts], "contact", lambda i: ("contacts", i, "name"))

    for i, limb in enumerate(mech.limbs):
        base = limb.base
        if base.matrix is not None:
            if base.position is not None or base.rpy is not None:
                problems.append(
                    Problem(("limbs", i, "base", "matrix"), "give either matrix or position/rpy, not both")
                )
            else:
                M = np.array(base.matrix, dtype=float)
                R = M[:3, :3]
                if not np.allclose(M[3], [0, 0, 0, 1], atol=1e-9):
                    problems.append(
                        Problem(("limbs", i, "base", "matrix"), "the last row must be [0, 0, 0, 1]")
                    )
                elif not np.allclose(R @ R.T, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
                    problems.append(
                        Problem(
                            ("limbs", i, "base", "matrix"),
                            "the upper-left 3x3 block must be a rotation (orthonormal, det +1)",
                        )
                    )
        problems += _vector_problems(base.position, ("limbs", i, "base", "position"), planar, False)

    limbs = {lb.name: lb for lb in mech.limbs}
    for c_idx, c in enumerate(mech.contacts):
        path = ("contacts", c_idx)
        limb = limbs.get(c.limb)
        if limb is None:
            known = ", ".join(repr(n) for n in limbs)
            problems.append(Problem((*path, "limb"), f"unknown limb {c.limb!r} (known: {known})"))
        elif c.link is not None and not 0 <= c.link <= len(limb.joints):
            problems.append(
                Problem(
                    (*path, "link"),
                    f"link {c.link} is out of range: limb {limb.name!r} has links 0..{len(limb.joints)}",
                )
            )
        problems += _vector_problems(c.position, (*path, "position"), planar, False)
        for key in ("normal", "tangent", "axis"):
            problems += _vector_problems(getattr(c, key), (*path, key), planar, True)
        needs: list[str] = []
        if c.type in (NEEDS_NORMAL_2D if planar else NEEDS_NORMAL_3D):
            needs.append("normal")
        if not planar and c.type in NEEDS_TANGENT_3D:
            needs.append("tangent")
        if c.type in (NEEDS_AXIS_2D if planar else NEEDS_AXIS_3D):
            needs.append("axis")
        for key in needs:
            if getattr(c, key) is None:
                problems.append(Problem(path, f"a {c.type!r} contact needs `{key}`"))
        if c.normal is not None and c.tangent is not None and "tangent" in needs:
            z = np.array(c.normal, dtype=float)
            x = np.array(c.tangent, dtype=float)
            if len(z) == len(x) and np.linalg.norm(z) > 0 and np.linalg.norm(x) > 0:
                sin = np.linalg.norm(np.cross(as3(z), as3(x)))
                if sin <= 1e-6 * np.linalg.norm(z) * np.linalg.norm(x):
                    problems.append(Problem((*path, "tangent"), "the tangent is parallel to the normal"))

    d = 3 if planar else 6
    q_a = sum(1 for _, _, j in mech.joints if j.actuated)
    sizes = {"Wu": d, "Wq": q_a, "Ww": d, "Wtau": q_a}
    for key, size in sizes.items():
        problems += _weight_problems(getattr(mech.weights, key), ("weights", key), size)
    return problems
