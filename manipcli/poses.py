"""Forward kinematics of one configuration, as the output gives it: where each contact is and
how its frame is turned, and each limb's link frames and joint axes, all in the world frame.

:func:`poses_of` reads them from a configuration's :class:`~manipcli.kinematics.Kinematics`
(the frames the analysis assembles its matrices from), so the numbers are the ones the
analysis used. Lengths are in the file's length unit; directions are unit vectors.
``docs/conventions.md`` ("Poses") documents every key of :meth:`Poses.to_dict`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .selectors import normal_pairs

if TYPE_CHECKING:  # pragma: no cover
    from .kinematics import Kinematics
    from .model import Mechanism

FORMAT = "manipcli.poses/1"
"""The ``format`` of the JSON of ``manip fk``."""

_USES_Z = ("point", "soft_finger", "line", "line_friction", "planar", "revolute", "prismatic")
"""The contact types whose rows use ``z`` (a normal or an axis); the others use the world's axes."""
_TANGENT = ("line", "line_friction")
"""The contact types whose rows, in a spatial file, use the tangent ``x`` (and ``y = z × x``)."""
_COMPLETED = ("planar", "revolute", "prismatic")
"""The contact types whose rows, in a spatial file, use the two directions normal to ``z``
(the analysis chooses them, :func:`~manipcli.selectors.normal_pairs`)."""


@dataclass(frozen=True)
class ContactPose:
    """One contact in the world: its point and the axes of its frame that the analysis uses.

    ``z`` is the normal (contact types) or the axis (joint models ``revolute``, ``prismatic``),
    ``x`` the tangent, ``y = z × x``; an axis the contact's rows do not use is None (a
    ``hard_finger`` uses none, a ``point`` only ``z``).
    """

    name: str
    type: str
    limb: str
    link: int  # the link touched: moved by joints 1..link of the limb (0: the base)
    link_name: str | None
    position: np.ndarray  # shape (3,)
    x: np.ndarray | None
    y: np.ndarray | None
    z: np.ndarray | None

    @property
    def rotation(self) -> np.ndarray | None:
        """``[x y z]`` as columns (3, 3), when the contact's frame has all three axes."""
        if self.x is None or self.y is None or self.z is None:
            return None
        return np.column_stack([self.x, self.y, self.z])


@dataclass(frozen=True)
class JointPose:
    """A moving joint in the world: a point of its axis (its frame's origin) and the unit axis,
    positive in the direction its variable turns (revolute) or slides (prismatic) the links
    after it."""

    name: str
    type: str  # revolute | prismatic
    actuated: bool  # False for passive and mimic joints
    link: int  # the first link it moves (1-based, as a contact's `link`)
    origin: np.ndarray  # shape (3,)
    axis: np.ndarray  # shape (3,)


@dataclass(frozen=True)
class LinkPose:
    """Link ``link`` of a limb (0: the base) in the world: ``T_world_link`` (4, 4)."""

    link: int
    name: str | None
    transform: np.ndarray

    @property
    def position(self) -> np.ndarray:
        return self.transform[:3, 3]

    @property
    def rotation(self) -> np.ndarray:
        return self.transform[:3, :3]


@dataclass(frozen=True)
class LimbPose:
    """One limb: its link frames (base first) and its moving joints, in the limb's order."""

    name: str
    links: tuple[LinkPose, ...]
    joints: tuple[JointPose, ...]

    @property
    def tip(self) -> LinkPose:
        """The last link (the one a contact touches by default)."""
        return self.links[-1]


@dataclass(frozen=True)
class Poses:
    """Where everything is at one configuration, in the world frame.

    ``object_position`` is the file's reference point ``p``; ``contacts`` and ``limbs`` are in
    file order. Lengths are in the file's length unit.
    """

    object_position: np.ndarray
    contacts: tuple[ContactPose, ...]
    limbs: tuple[LimbPose, ...]
    planar: bool = False

    def contact(self, name: str) -> ContactPose:
        """The contact named ``name``."""
        for c in self.contacts:
            if c.name == name:
                return c
        raise KeyError(name)

    def limb(self, name: str) -> LimbPose:
        """The limb named ``name``."""
        for lb in self.limbs:
            if lb.name == name:
                return lb
        raise KeyError(name)

    @property
    def centroid(self) -> np.ndarray:
        """The mean of the contact points (the file's reference point when there is no contact)."""
        if not self.contacts:
            return self.object_position
        return np.mean([c.position for c in self.contacts], axis=0)

    def to_dict(self) -> dict[str, Any]:
        """The JSON of the poses (the ``poses`` key of ``manip analyze --poses``)."""

        def vec(v: np.ndarray | None) -> list[float] | None:
            return None if v is None else _clean(v)

        return {
            "object": {"position": _clean(self.object_position)},
            "contacts": [
                {
                    "name": c.name, "type": c.type, "limb": c.limb, "link": c.link, "link_name": c.link_name,
                    "position": _clean(c.position), "x": vec(c.x), "y": vec(c.y), "z": vec(c.z),
                }
                for c in self.contacts
            ],
            "limbs": [
                {
                    "name": lb.name,
                    "links": [
                        {"link": k.link, "name": k.name, "position": _clean(k.position), "rotation": [_clean(r) for r in k.rotation]}
                        for k in lb.links
                    ],
                    "joints": [
                        {"name": j.name, "type": j.type, "actuated": j.actuated, "link": j.link, "origin": _clean(j.origin), "axis": _clean(j.axis)}
                        for j in lb.joints
                    ],
                }
                for lb in self.limbs
            ],
        }


def _clean(v: np.ndarray) -> list[float]:
    """A vector as a list of floats, with round-off below 1e-15 of its largest component (or of
    1, for a direction) set to 0, and no negative zero."""
    a = np.asarray(v, dtype=float)
    big = max(float(np.abs(a).max()) if a.size else 0.0, 1.0)
    return [0.0 if abs(x) <= 1e-15 * big else float(x) for x in a]


def poses_of(mech: Mechanism, kin: Kinematics) -> Poses:
    """The poses of the configuration whose forward kinematics is ``kin`` (of ``mech``)."""
    st, f = kin.structure, kin.frames
    contacts = []
    for i, (c, spec) in enumerate(zip(mech.contacts, st.contacts, strict=True)):
        z = f.z[0, i].copy() if spec.z is not None and spec.type in _USES_Z else None
        x = None
        if z is not None and not mech.planar:  # a planar file's rows use z alone
            if spec.type in _TANGENT and spec.x is not None:
                x = f.x[0, i].copy()
            elif spec.type in _COMPLETED:
                x = normal_pairs(z[None])[0][0]
        y = None if x is None or z is None else np.cross(z, x)
        limb = mech.limbs[spec.limb]
        contacts.append(
            ContactPose(c.name, c.type, limb.name, spec.link, limb.link_names[spec.link], f.points[0, i].copy(), x, y, z)
        )
    joints = kin.joints
    limbs = []
    for i, limb in enumerate(mech.limbs):
        names = limb.link_names
        links = tuple(LinkPose(k, names[k], T.copy()) for k, T in enumerate(f.links[i][0]))
        own = tuple(
            JointPose(j.name, "revolute" if j.revolute else "prismatic", j.actuated, j.index + 1, j.origin.copy(), j.axis.copy())
            for j in joints
            if j.limb == i
        )
        limbs.append(LimbPose(limb.name, links, own))
    return Poses(kin.object_point.copy(), tuple(contacts), tuple(limbs), mech.planar)
