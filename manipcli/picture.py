"""The picture of mechanisms with their manipulability ellipses, side by side on shared scales."""

# What is drawn (see ``docs/plots.md``): for an index with principal task vectors ``task_k``
# (``|task_k|_W = sqrt(lambda_k)``), the ellipsoid ``{sum_k c_k task_k : |c| <= 1}`` has the shape
# matrix ``E = sum_k task_k task_k^T`` (shape (d, d)); the picture shows its projection onto the
# translational (or rotational) components, the ellipse or ellipsoid with shape matrix
# ``S = P E P^T``, centred at the reference point and multiplied by a length scale.
#
# Reference: A. Bicchi, D. Prattichizzo, "Manipulability of Cooperating Robots with Passive
# Joints", ICRA 1998, section 5 and Fig. 3.

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from . import registry
from .analysis import INDEX_NAMES, Index
from .figure import PlotError, require_matplotlib
from .result import canonical_basis

if TYPE_CHECKING:  # pragma: no cover - typing only
    from matplotlib.figure import Figure

    from .polytope import Polytope
    from .result import Result

DEFAULT_ELLIPSES = ("kinematic", "active_force", "passive_force")
PARTS = ("translation", "rotation")

PANEL_SIZE = (4.5, 4.8)  # inches per panel of `plot_mechanisms`
AUTO_FRACTION = 0.4  # auto scale: the largest semi-axis is at most this fraction of the mechanism's size

# Colour and line style of each index (the registry's; passive force wide and light, so that an
# active force ellipse drawn dashed on top of it, as they often coincide, stays visible).
STYLE: dict[str, dict[str, Any]] = registry.STYLE

# The compliance's eigen-index lives in the space of contact forces: it is drawn as arrows at the
# contacts (its principal internal forces), not as an ellipse at p (docs/plots.md).
ARROW_INDICES: tuple[str, ...] = tuple(e.name for e in registry.COMPLIANCE_INDICES)
ARROW_STYLE: dict[str, dict[str, Any]] = {e.name: dict(e.style) for e in registry.COMPLIANCE_INDICES}
INFINITE_ARROW = 0.25  # a hyperstatic internal force (no magnitude) is drawn this fraction of the mechanism's size


# --- geometry of the drawn ellipses (numpy only) ----------------------------------------------


def projection(d: int, part: str = "translation") -> np.ndarray:
    """The selector ``P`` of the drawn components of a twist or wrench, shape (2, 3) or (3, 6).

    Planar (``d = 3``, ``[vx, vy, wz]``): the translational part ``[vx, vy]``. Spatial (``d = 6``,
    ``[v; w]``): ``v`` for ``part="translation"``, ``w`` for ``part="rotation"``.
    """
    if part not in PARTS:
        raise PlotError(f"unknown part {part!r}: choose one of {', '.join(PARTS)}")
    if d == 3:
        if part == "rotation":
            raise PlotError(
                "the rotational part of a planar twist or wrench is a single number (wz or mz); "
                "only the translational part is drawn"
            )
        return np.eye(3)[:2]
    if d == 6:
        return np.eye(6)[:3] if part == "translation" else np.eye(6)[3:]
    raise PlotError(f"cannot draw a task space of dimension {d}")


@dataclass(frozen=True)
class EllipseGeometry:
    """The drawn projection of one index's ellipsoid, before scaling, centred at the origin.

    ``shape`` is ``S = P E P^T`` with ``E = task^T task``; ``semi_axes`` and ``axes`` (columns)
    are its principal semi-axis lengths ``sqrt(eig S)``, descending, and directions;
    ``conjugate`` holds the projected principal vectors ``P task_k`` (rows), conjugate semi-diameters
    of the drawn ellipse; ``infinite`` the unit directions of the projected infinite task vectors
    (rows; those that project to zero are left out).
    """

    shape: np.ndarray  # (k, k)
    semi_axes: np.ndarray  # (k,)
    axes: np.ndarray  # (k, k)
    conjugate: np.ndarray  # (m, k)
    infinite: np.ndarray  # (n_inf, k)


def ellipse_geometry(ix: Index, P: np.ndarray, *, tol: float = 1e-9) -> EllipseGeometry:
    """The projection ``S = P E P^T`` of an index's ellipsoid (see :class:`EllipseGeometry`).

    Parameters
    ----------
    ix : the index, with ``task`` shape (m, d) and ``infinite_task`` shape (n, d).
    P : the selector of :func:`projection`, shape (k, d).
    tol : a projected vector shorter than ``tol`` times the vector it comes from is round-off and
        counts as zero (a twist with no translation keeps no ellipse), and so does a semi-axis of
        ``S`` shorter than ``tol`` times the longest task vector.
    """
    task = np.array(ix.task, dtype=float)
    conj = task @ P.T
    lost = np.linalg.norm(conj, axis=1) <= tol * np.linalg.norm(task, axis=1)
    conj[lost] = 0.0
    S = conj.T @ conj
    S = 0.5 * (S + S.T)
    mu, V = np.linalg.eigh(S)
    mu, V = mu[::-1], V[:, ::-1]
    ref = float(np.max(np.sum(task * task, axis=1), initial=0.0))
    mu = np.where(mu > tol * tol * ref, mu, 0.0)
    inf = ix.infinite_task @ P.T
    keep = np.linalg.norm(inf, axis=1) > tol * np.linalg.norm(ix.infinite_task, axis=1)
    inf = inf[keep] / np.linalg.norm(inf[keep], axis=1)[:, None]
    return EllipseGeometry(S, np.sqrt(mu), V, conj, inf.reshape(-1, P.shape[0]))


# The capacity polytope drawn for an index: the velocity polytope with the kinematic ellipse, the
# force polytope with the active force ellipse (the same unit effort: one unit of each actuator's
# limit where the weights are W_q = diag(1/qd_max^2), W_tau = diag(1/tau_max^2)).
POLYTOPE_OF = registry.POLYTOPE_OF


@dataclass(frozen=True)
class PolytopeGeometry:
    """The drawn projection ``P V`` of a capacity polytope, before scaling, about the origin.

    ``vertices`` (n, k) are the vertices of the hull of the projected vertices (a 2D hull in its
    order around the boundary; ``n = 1`` a point, ``n = 2`` a segment); ``dimension`` that of their
    affine span; ``faces`` (m, j, k) and ``edges`` (e, 2, k), in 3D, the hull's triangles (``j = 3``)
    and the edges between its facets, or for a flat hull the polygon as one face and its sides;
    ``unbounded`` an orthonormal basis (rows) of the projection of the directions along which the
    polytope is unbounded (empty when they all project to zero).
    """

    vertices: np.ndarray  # (n, k)
    dimension: int
    faces: np.ndarray  # (m, j, k)
    edges: np.ndarray  # (e, 2, k)
    unbounded: np.ndarray  # (n_u, k)


def polytope_geometry(poly: Polytope, P: np.ndarray, *, tol: float = 1e-9) -> PolytopeGeometry:
    """The projection of a capacity polytope onto the drawn components (see :class:`PolytopeGeometry`).

    Parameters
    ----------
    poly : a polytope of :mod:`manipcli.polytope`, ``vertices`` shape (v, d), ``unbounded`` (u, d).
    P : the selector of :func:`projection`, shape (k, d).
    tol : the projected vertices' affine span keeps the directions whose singular value exceeds
        ``tol`` times the largest vertex's norm; the projected unbounded directions (unit vectors
        before) span the directions whose singular value exceeds ``sqrt(tol)``, the tolerance
        with which :mod:`manipcli.polytope` decides that pure rotations lie along the unbounded
        directions (its infinite inscribed radius). A file's reference point given to 6 digits
        (the two-finger grasp's) makes the free spin of the object a twist with a ``vx`` of
        ``5e-7`` per rad/s: still the spin, not a translation that reaches every ``vx``.

    Examples
    --------
    The cube ``[-1, 1]^3`` unbounded along ``z``, seen in ``(x, y)``: its square, and no unbounded
    direction (``z`` projects to zero); seen in ``(x, z)``: its square and the ``z`` axis.

    >>> from manipcli.polytope import image_polytope
    >>> cube = image_polytope(np.eye(3), np.eye(3)[:2], -1.0, 1.0)
    >>> g = polytope_geometry(cube, np.eye(3)[:2])
    >>> g.dimension, len(g.vertices), g.unbounded.shape
    (2, 4, (0, 2))
    >>> polytope_geometry(cube, np.eye(3)[[0, 2]]).unbounded
    array([[0., 1.]])
    """
    k = P.shape[0]
    V = np.asarray(poly.vertices, dtype=float) @ P.T
    U = np.asarray(poly.unbounded, dtype=float).reshape(-1, P.shape[1]) @ P.T
    unbounded = np.zeros((0, k))
    if U.size:
        _, s, Vt = np.linalg.svd(U, full_matrices=False)
        unbounded = canonical_basis(Vt[: int(np.sum(s > math.sqrt(tol)))])
    none = np.zeros((0, 3, k)), np.zeros((0, 2, k))
    if not len(V):
        return PolytopeGeometry(V, -1, *none, unbounded)
    c = V.mean(axis=0)
    _, s, Vt = np.linalg.svd(V - c, full_matrices=False)
    ref = float(np.max(np.linalg.norm(np.asarray(poly.vertices, dtype=float), axis=1)))
    r = int(np.sum(s > tol * max(ref, 1e-300)))
    basis = Vt[:r].T  # (k, r): the affine span c + span(basis)
    X = (V - c) @ basis
    if r == 0:
        return PolytopeGeometry(c[None], 0, *none, unbounded)
    if r == 1:
        ends = V[[int(np.argmin(X[:, 0])), int(np.argmax(X[:, 0]))]]
        return PolytopeGeometry(ends, 1, *none, unbounded)
    from scipy.spatial import ConvexHull

    hull = ConvexHull(X)
    if r == 2:  # in 2D, or a flat hull in 3D: its vertices go around the boundary (qhull's order)
        ring = V[hull.vertices]
        if k == 2:
            return PolytopeGeometry(ring, 2, *none, unbounded)
        edges = np.stack([ring, np.roll(ring, -1, axis=0)], axis=1)
        return PolytopeGeometry(ring, 2, ring[None], edges, unbounded)
    triangles = V[hull.simplices]
    # an edge is shared by two triangles; it is one of the drawn hull's edges unless both lie in
    # one facet (qhull splits a facet of more than three vertices into triangles), that is
    # unless their normals agree
    normal = hull.equations[:, :-1] / np.linalg.norm(hull.equations[:, :-1], axis=1)[:, None]
    sides = [
        V[np.delete(simplex, j)]
        for i, simplex in enumerate(hull.simplices)
        for j, other in enumerate(hull.neighbors[i])
        if i < other and float(np.linalg.norm(normal[i] - normal[other])) > math.sqrt(tol)
    ]
    return PolytopeGeometry(V[np.sort(hull.vertices)], 3, triangles, np.array(sides).reshape(-1, 2, k), unbounded)


def nice_scale(x: float) -> float:
    """The largest of 1, 2, 2.5, 5 times a power of ten that is at most ``x`` (``x > 0``)."""
    e = math.floor(math.log10(x))
    for m in (5.0, 2.5, 2.0, 1.0):
        if m * 10.0**e <= x * (1 + 1e-12):
            return m * 10.0**e
    return 10.0 ** (e - 1) * 5.0  # pragma: no cover - unreachable


def _format_value(v: float) -> str:
    return f"{v:.3g}"


# --- the scene of one mechanism ---------------------------------------------------------------


@dataclass(frozen=True)
class _Scene:
    result: Result
    dim: int  # 2 (planar) or 3
    chains: list[np.ndarray]  # per limb, link frame origins (n+1, dim)
    joints: list[tuple[str, np.ndarray, bool, bool, np.ndarray]]  # name, origin, revolute, actuated, axis
    bases: list[np.ndarray]
    contacts: list[tuple[str, str, np.ndarray, np.ndarray | None]]  # name, type, point, normal/axis
    p: np.ndarray

    def points(self) -> np.ndarray:
        pts = list(self.chains) + [self.p[None]]
        pts += [c[2][None] for c in self.contacts]
        return np.vstack(pts)

    def extent(self) -> float:
        pts = self.points()
        size = float((pts.max(axis=0) - pts.min(axis=0)).max())
        return size if size > 0 else 1.0


def _scene(result: Result) -> _Scene:
    kin = result.kinematics
    dim = 2 if result.mechanism.planar else 3
    chains = [np.array([T[:dim, 3] for T in frames]) for frames in kin.link_frames]
    joints = []
    for j in kin.joints:
        where = j.origin[:dim]
        if not j.revolute:  # a slider is drawn midway along the link it moves, not at its frame origin
            ahead = chains[j.limb][j.index + 1]
            where = 0.5 * (where + ahead) if np.linalg.norm(ahead - where) > 0 else where
        joints.append((j.name, where, j.revolute, j.actuated, j.axis[:dim]))
    bases = [frames[0][:dim, 3] for frames in kin.link_frames]
    contacts = [(c.name, c.type, c.point[:dim], None if c.z is None else c.z[:dim]) for c in kin.contacts]
    return _Scene(result, dim, chains, joints, bases, contacts, kin.object_point[:dim])


def _as_result(source: Any, tol: float | None) -> Result:
    from .api import analyze
    from .result import Result

    if isinstance(source, Result):
        return source
    return analyze(source) if tol is None else analyze(source, tol=tol)


def _resolve_scales(
    scale: float | Mapping[str, float] | None,
    names: Sequence[str],
    geoms: list[dict[str, EllipseGeometry]],
    extent: float,
    reach: Sequence[Mapping[str, float]] = (),
) -> dict[str, float]:
    """One length scale per index name, shared by all panels: the given one, else a nice number
    that makes the largest drawn semi-axis, or the farthest vertex from ``p`` of the polytope drawn
    with the index (``reach``, per panel), at most ``AUTO_FRACTION`` of the mechanisms' size,
    over every index of its kind (:data:`KIND_OF`) that has no given scale."""
    given: dict[str, float] = {}
    if isinstance(scale, Mapping):
        given = {str(k): float(v) for k, v in scale.items()}
        unknown = sorted(set(given) - set(INDEX_NAMES))
        if unknown:
            raise PlotError(f"unknown index {unknown[0]!r} in the scales: choose among {', '.join(INDEX_NAMES)}")
    elif scale is not None:
        given = {n: float(scale) for n in names}
    for n, s in given.items():
        if not (math.isfinite(s) and s > 0):
            raise PlotError(f"the scale of {n} must be a positive number, got {s}")
    out: dict[str, float] = {}
    auto = [n for n in names if n not in given]
    for n in names:
        if n in given:
            out[n] = given[n]
            continue
        # one automatic scale for the indices of one kind (twists, or wrenches), so that equal
        # ellipses of two indices (active and passive force, often) are drawn equal
        kin = [m for m in auto if KIND_OF[m] == KIND_OF[n]]
        biggest = max((float(g[m].semi_axes.max(initial=0.0)) for g in geoms for m in kin if m in g), default=0.0)
        biggest = max([biggest, *(far[m] for far in reach for m in kin if m in far)])
        out[n] = nice_scale(AUTO_FRACTION * extent / biggest) if biggest > 0 else 1.0
    return out


KIND_OF = {
    "kinematic": "twist", "kinematic_active": "twist", "kinematic_passive": "twist",
    "active_force": "wrench", "passive_force": "wrench", "force_worst_optimized": "wrench",
}
"""What the task vectors of each index are: the automatic scale is one per kind."""


@dataclass(frozen=True)
class _Shape:
    """The polytope drawn with an index in one panel: the polytope and its drawn projection, or
    (``geometry`` None) why it was not computed."""

    polytope: Polytope | None
    geometry: PolytopeGeometry | None
    reason: str = ""

    @property
    def reach(self) -> float:
        """The largest distance of a drawn vertex from ``p``, before scaling."""
        assert self.geometry is not None
        return float(np.linalg.norm(self.geometry.vertices, axis=1).max(initial=0.0))


def _polytopes(r: Result, names: Sequence[str], P: np.ndarray) -> dict[str, _Shape]:
    """The polytopes of a result to draw, by the drawn index they go with (:data:`POLYTOPE_OF`):
    those its file's limits give, and why the others were not computed (a kind of limit the
    file does not give at all draws nothing, and says nothing)."""
    from .result import NotComputed, polytope_limits

    out = {}
    given = polytope_limits(r.mechanism)
    polytopes = r.with_polytopes().polytopes
    for nm in names:
        if nm not in POLYTOPE_OF:
            continue
        name = f"{POLYTOPE_OF[nm]}_polytope"
        poly = polytopes[name]
        if isinstance(poly, NotComputed):
            if given[name] != []:  # some limits of the kind, or a failure
                out[nm] = _Shape(None, None, poly.reason)
        else:
            out[nm] = _Shape(poly, polytope_geometry(poly, P))
    return out


POLYTOPE_FILL = 0.12  # opacity of a polytope's fill (planar; 3D faces are lighter still)


def _polytope_style(nm: str) -> dict[str, Any]:
    """A polytope's patch keywords: the outline in its index's colour and line style, thinner, on
    a light fill of that colour; beneath the ellipses."""
    from matplotlib.colors import to_rgba

    style = STYLE[nm]
    return {"facecolor": to_rgba(style["color"], POLYTOPE_FILL), "edgecolor": style["color"],
            "linestyle": style["linestyle"], "linewidth": 1.0}


def _draw_polytope(ax, sc: _Scene, kind: str, nm: str, pg: PolytopeGeometry, s: float, lo, hi) -> None:
    """The scaled projection of a polytope at ``p``, with dotted lines along its unbounded
    directions across the panel (as the ellipses' infinite directions)."""
    if pg.dimension < 0:  # empty: the limits cannot all hold (the info line says so)
        return
    style = _polytope_style(nm)
    z = STYLE[nm]["zorder"] - 2  # above the links, beneath the ellipses and the joints
    V = sc.p + s * pg.vertices
    cols = [V[:, i] for i in range(sc.dim)]
    line = {"color": style["edgecolor"], "lw": 1.6, "zorder": z, "gid": f"polytope:{kind}"}
    if pg.dimension == 0:
        ax.plot(*cols, marker="o", ms=5, ls="none", mfc=style["facecolor"], mec=style["edgecolor"], **line)
    elif pg.dimension == 1:
        ax.plot(*cols, ls=style["linestyle"], solid_capstyle="butt", **line)
    elif sc.dim == 2:
        from matplotlib.patches import Polygon

        ax.add_patch(Polygon(V, closed=True, zorder=z, gid=f"polytope:{kind}", **style))
    elif pg.dimension >= 2:
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        faces = sc.p + s * pg.faces
        fill = (*style["facecolor"][:3], 0.5 * POLYTOPE_FILL)
        ax.add_collection3d(Poly3DCollection(list(faces), facecolor=fill, edgecolor="none", gid=f"polytope:{kind}"),
                            autolim=False)
        ends = sc.p + s * pg.edges  # (e, 2, 3): one line, the edges apart by a row of NaN
        broken = np.concatenate([ends, np.full((len(ends), 1, 3), np.nan)], axis=1).reshape(-1, 3)
        ax.plot(*(broken[:, i] for i in range(3)), color=style["edgecolor"], ls=style["linestyle"], lw=0.9,
                gid=f"polytope-edges:{kind}")
    for k, u in enumerate(pg.unbounded):
        a, b = _line_in_box(sc.p, u, lo, hi)
        ax.plot(*([a[i], b[i]] for i in range(sc.dim)), color=style["edgecolor"], lw=1.3, ls=(0, (1, 2)),
                zorder=z, gid=f"unbounded:{kind}:{k}")


def _polytope_line(kind: str, sh: _Shape) -> str:
    """The info line of a polytope: its vertices and measure (those of the polytope in its task
    space, not of the drawn projection), or why it is not drawn."""
    if sh.polytope is None:
        return f"{kind} polytope: not drawn: {sh.reason}"
    poly, pg = sh.polytope, sh.geometry
    if poly.dimension < 0:
        return f"{kind} polytope: empty (the actuator limits cannot all hold)"
    n = len(poly.vertices)
    measure = MEASURE_NAMES.get(poly.dimension, f"{poly.dimension}-D volume")
    text = f"{kind} polytope: {n} vert{'ex' if n == 1 else 'ices'}, {measure} {_format_value(poly.volume)}"
    return text + (", unbounded" if pg is not None and pg.unbounded.size else "")


MEASURE_NAMES = {1: "length", 2: "area", 3: "volume"}
"""What a polytope's measure is called in its own dimension (a 2-D polytope's is an area)."""


def _eigen_line(ix: Index) -> str:
    vals = ["∞"] * ix.infinite + [_format_value(float(v)) for v in ix.eigenvalues]
    return ", ".join(vals) if vals else "none"


def _line_in_box(p: np.ndarray, u: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The two ends of the line ``p + r u`` where it leaves the box ``[lo, hi]`` (``p`` inside it)."""
    back, ahead = -math.inf, math.inf
    for i in range(len(p)):
        if abs(u[i]) > 1e-12:
            r1, r2 = sorted(((lo[i] - p[i]) / u[i], (hi[i] - p[i]) / u[i]))
            back, ahead = max(back, r1), min(ahead, r2)
    back = min(back, 0.0) if math.isfinite(back) else 0.0
    ahead = max(ahead, 0.0) if math.isfinite(ahead) else 0.0
    return p + back * u, p + ahead * u


def plot_mechanisms(
    sources: Iterable[Any],
    *,
    ellipses: Sequence[str] = DEFAULT_ELLIPSES,
    scale: float | Mapping[str, float] | None = None,
    part: str = "translation",
    labels: bool = True,
    semi_axes: bool = True,
    info: bool = True,
    size: tuple[float, float] | None = None,
    tol: float | None = None,
    polytope: bool = False,
    own_scales: bool = False,
    view: tuple[float, float] | None = None,
) -> Figure:
    """The mechanisms side by side with their manipulability ellipses, on shared scales.

    Parameters
    ----------
    sources : results of :func:`manipcli.analyze`, or what it accepts (paths, dicts).
    ellipses : index names to draw (of ``INDEX_NAMES``); empty draws the mechanisms only.
    scale : length units per unit of twist or wrench: one number for every index, or a mapping
        from index name to number; an index without one gets an automatic nice scale shared by
        all panels.
    part : ``"translation"`` or ``"rotation"``: the components of the twist/wrench drawn
        (planar mechanisms: translation only).
    labels : write the joint names (beside their markers, one label for the joints drawn at one
        point) and the reference point ``p``.
    semi_axes : also draw the projected principal vectors ``P task_k`` as diameters.
    info : write each drawn index's eigenvalues above its panel, under its title.
    size : figure size in inches, default ``PANEL_SIZE`` per panel.
    tol : rank tolerance of the analysis of sources that are not results yet.
    polytope : also draw the capacity polytopes of the actuator limits (``Result.polytopes``), in
        projection as the ellipses: the velocity polytope with the ``kinematic`` ellipse, the force
        polytope with the ``active_force`` one, each in its ellipse's colour and on its scale; an
        index not drawn, or a file without the limits, draws none.
    own_scales : give each panel its own limits and its own automatic scales (a small mechanism
        beside a large one is then not a dot); each panel's info then names its scales, and the
        legend none.
    view : the elevation and azimuth (degrees) of the 3D panels' camera (matplotlib's
        ``view_init``); default matplotlib's (30, -60).

    Returns
    -------
    matplotlib.figure.Figure: one axes per mechanism. A planar ellipse is a
    :class:`matplotlib.patches.Ellipse` with the gid ``ellipse:<index>``, a spatial ellipsoid
    three curves in its principal planes, ``ellipse:<index>:<k>`` (and a translucent surface);
    diameters have ``semi-axis:<index>:<k>``, infinite directions ``infinite:<index>:<k>``.
    The axes are labelled in the files' ``length_unit`` (:func:`length_label`). A polytope is
    ``polytope:velocity`` or ``polytope:force``: a filled :class:`matplotlib.patches.Polygon`
    (planar), a :class:`~mpl_toolkits.mplot3d.art3d.Poly3DCollection` of its hull's triangles
    with its edges ``polytope-edges:<kind>`` (one line, broken by NaN), or a line (a segment, a
    point); its unbounded directions are ``unbounded:<kind>:<k>``.

    Raises
    ------
    PlotError
        for an unknown index or part, a planar mechanism's rotational part, or files side by
        side whose ``length_unit`` differ (they would share one scale).
    """
    mpl = require_matplotlib()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the 3d projection)

    results = [_as_result(s, tol) for s in sources]
    names = _checked(results, ellipses)
    arrows = [n for n in names if n in ARROW_INDICES]
    names = [n for n in names if n not in ARROW_INDICES]
    scenes = [_scene(r) for r in results]
    forces = [_arrows_of(sc, arrows) for sc in scenes]
    if isinstance(scale, Mapping):
        arrow_given = {k: float(v) for k, v in scale.items() if k in ARROW_INDICES}
        scale = {k: v for k, v in scale.items() if k not in ARROW_INDICES}
    else:
        arrow_given = {} if scale is None else dict.fromkeys(arrows, float(scale))
    geoms, shapes = _panel_geometry(results, names, part, polytope)
    panel_scales = _panel_scales(scale, names, scenes, geoms, shapes, own_scales)
    arrow_scales = _arrow_scales(arrow_given, arrows, scenes, forces, own_scales)
    for sca, asc in zip(panel_scales, arrow_scales, strict=True):
        sca.update(asc)  # (a copy per panel: the arrows' scales beside the ellipses')
    extra = [[f.tips(sca) for f in fs] for fs, sca in zip(forces, panel_scales, strict=True)]
    limits = _limits(scenes, geoms, shapes, panel_scales, own_scales, extra)
    handles = _legend_handles(names, panel_scales[0], scenes, geoms, shapes, part, own_scales)
    handles += _arrow_handles(arrows, panel_scales[0], forces, own_scales)

    # A fixed layout (margins in inches), not constrained layout: equal-aspect panels, above each
    # its title and the eigenvalues (outside the drawing), the legend in its own band at the
    # bottom, as many columns as fit.
    n = len(scenes)
    W, H = size if size is not None else (PANEL_SIZE[0] * n, PANEL_SIZE[1])
    with mpl.rc_context({"svg.hashsalt": "manipcli", "font.size": 9}):
        fig = Figure(figsize=(W, H))
        renderer = FigureCanvasAgg(fig).get_renderer()  # to measure text; saving picks its own backend
        band = _place_legend(fig, handles, renderer, H)
        left, right = min(0.6 / W, 0.3), 1 - min(0.2 / W, 0.1)
        panel = (right - left) * W / (n + 0.25 * (n - 1))  # inches, as subplots_adjust(wspace=0.25) spaces them
        texts = [
            _info_text(sc, g, shape, names, part, INFO_FONT, 72.0 * (panel + 0.2), renderer,
                       sca if own_scales else None, [f.info(sca if own_scales else None) for f in fs]) if info else ""
            for sc, g, shape, sca, fs in zip(scenes, geoms, shapes, panel_scales, forces, strict=True)
        ]
        info_h = max((_text_height(fig, t, INFO_FONT, renderer) for t in texts if t), default=0.0)  # points
        above = (TITLE_FONT * 1.4 + (info_h + 2 * INFO_GAP if info_h else 0.0) + 8.0) / 72.0  # inches
        fig.subplots_adjust(
            left=left, right=right, top=1 - min(above / H, 0.45),
            bottom=min((band + 0.55) / H, 0.6), wspace=0.25,
        )
        for i, (sc, g, shape) in enumerate(zip(scenes, geoms, shapes, strict=True)):
            lo, hi = limits[(sc.dim, i) if own_scales else sc.dim]
            ax = _draw_panel(fig, i, n, sc, g, shape, panel_scales[i], lo, hi, labels, semi_axes, view)
            for f in forces[i]:
                f.draw(ax, panel_scales[i][f.name], labels)
            gap = info_h + 2 * INFO_GAP if info_h else 6.0
            ax.set_title(sc.result.name, fontsize=TITLE_FONT, fontweight="bold", pad=gap)
            if texts[i]:
                _write_info(fig, ax, texts[i], renderer, W)
        if labels:
            _place_labels(fig, renderer)
    return fig


def _checked(results: list[Result], ellipses: Sequence[str]) -> list[str]:
    """The names of the indices to draw, once each, after checking them and that the mechanisms
    can share one scale (one ``length_unit``)."""
    if not results:
        raise PlotError("no mechanism to draw")
    names = list(dict.fromkeys(ellipses))
    for nm in names:
        if nm not in INDEX_NAMES and nm not in ARROW_INDICES:
            raise PlotError(f"unknown index {nm!r}: choose among {', '.join((*INDEX_NAMES, *ARROW_INDICES))}")
        if nm in ARROW_INDICES:
            for r in results:
                if r.compliance is None:
                    raise PlotError(
                        f"{r.file}: {nm} is an index of the compliance, which needs a stiffness in the file "
                        "(docs/compliance.md)"
                    )
    units = sorted({u for r in results if (u := r.mechanism.length_unit) is not None})
    if len(units) > 1:
        raise PlotError(
            f"the mechanisms' lengths are in different units ({', '.join(units)}): panels side by side share "
            "one scale, draw them apart"
        )
    return names


def _panel_geometry(
    results: list[Result], names: list[str], part: str, polytope: bool
) -> tuple[list[dict[str, EllipseGeometry]], list[dict[str, _Shape]]]:
    """Per panel, each drawn index's ellipse in the projection of ``part``, and the polytope drawn
    with an index (none without ``polytope``)."""
    geoms: list[dict[str, EllipseGeometry]] = []
    shapes: list[dict[str, _Shape]] = []
    for r in results:
        try:
            P = projection(r.assembly.d, part)
        except PlotError as exc:
            raise PlotError(f"{r.file}: {exc}") from None
        geoms.append({n: ellipse_geometry(r[n], P) for n in names})
        shapes.append(_polytopes(r, names, P) if polytope else {})
    return geoms, shapes


def _panel_scales(
    scale: float | Mapping[str, float] | None,
    names: list[str],
    scenes: list[_Scene],
    geoms: list[dict[str, EllipseGeometry]],
    shapes: list[dict[str, _Shape]],
    own_scales: bool,
) -> list[dict[str, float]]:
    """Each panel's scales: shared by all panels, or with ``own_scales`` each panel's own."""
    reach = [{nm: sh.reach for nm, sh in shape.items() if sh.geometry is not None} for shape in shapes]
    if own_scales:  # each panel by itself
        return [
            _resolve_scales(scale, names, [g], sc.extent(), [far]) for sc, g, far in zip(scenes, geoms, reach, strict=True)
        ]
    shared = _resolve_scales(scale, names, geoms, max(sc.extent() for sc in scenes), reach)
    return [shared] * len(scenes)


def _limits(
    scenes: list[_Scene],
    geoms: list[dict[str, EllipseGeometry]],
    shapes: list[dict[str, _Shape]],
    panel_scales: list[dict[str, float]],
    own_scales: bool,
    extra: list[list[np.ndarray]] | None = None,
) -> dict[int | tuple[int, int], tuple[np.ndarray, np.ndarray]]:
    """The limits of the axes, per dimension shared by the panels (with ``own_scales`` each
    panel's own, keyed ``(dim, panel)``): every mechanism, every scaled ellipse's bounding box
    and every scaled polytope's vertices, in a cube 10 % larger than what they span."""
    limits: dict[int | tuple[int, int], tuple[np.ndarray, np.ndarray]] = {}
    for i, (sc, g, shape) in enumerate(zip(scenes, geoms, shapes, strict=True)):
        sca = panel_scales[i]
        pts = [sc.points()]
        for nm, eg in g.items():
            semi = sca[nm] * np.sqrt(np.maximum(np.diag(eg.shape), 0.0))  # half the bounding box
            if semi.size == sc.dim:
                pts += [(sc.p + semi)[None], (sc.p - semi)[None]]
        for nm, sh in shape.items():
            if sh.geometry is not None:
                pts.append(sc.p + sca[nm] * sh.geometry.vertices)
        if extra is not None:  # the tips of the arrows drawn at the contacts
            pts += [e for e in extra[i] if e.size]
        pts_all = np.vstack(pts)
        lo, hi = pts_all.min(axis=0), pts_all.max(axis=0)
        if sc.dim == 2:  # the ground symbols hang below the bases
            lo = np.minimum(lo, np.min(sc.bases, axis=0) - [0.0, 0.07 * sc.extent()])
        key: int | tuple[int, int] = (sc.dim, i) if own_scales else sc.dim
        if key in limits:
            lo, hi = np.minimum(lo, limits[key][0]), np.maximum(hi, limits[key][1])
        limits[key] = (lo, hi)
    for key, (lo, hi) in limits.items():
        centre, half = 0.5 * (lo + hi), 0.5 * float((hi - lo).max())
        half = 1.1 * half if half > 0 else 1.0
        limits[key] = (centre - half, centre + half)
    return limits


def _legend_handles(
    names: list[str],
    scales: dict[str, float],
    scenes: list[_Scene],
    geoms: list[dict[str, EllipseGeometry]],
    shapes: list[dict[str, _Shape]],
    part: str,
    own_scales: bool,
) -> list[Any]:
    """The legend's entries: each index (with its scale unless each panel has its own) and its
    polytope, the kinds of joints drawn, the contacts, ``p``, and the infinite or unbounded
    directions when there are any."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    unit = {"translation": "", "rotation": " (rotational part)"}[part]
    drawn = {nm for shape in shapes for nm, sh in shape.items() if sh.geometry is not None and sh.geometry.dimension >= 0}
    handles: list[Any] = []
    for nm in names:
        times = "" if own_scales else f" ×{scales[nm]:g}"  # each panel's own: in its info
        handles.append(Line2D([], [], **{k: v for k, v in STYLE[nm].items() if k != "zorder"},
                              label=f"{nm}{unit}{times}"))
        if nm in drawn:  # its polytope, on the same scale, beside it
            handles.append(Patch(**_polytope_style(nm), label=f"{POLYTOPE_OF[nm]} polytope{unit}{times}"))
    kinds = set()  # (revolute, frozenset of actuated) of the joints drawn at one point
    for sc in scenes:
        for group in _joint_groups(sc):
            kinds.add((sc.joints[group[0]][2], frozenset(sc.joints[k][3] for k in group)))
    what = {frozenset({True}): "actuated", frozenset({False}): "passive", frozenset({True, False}): "actuated and passive"}
    handles += [
        Line2D([], [], marker="o" if rev else "s", ls="none", mec="black", ms=7, **_joint_fill(set(act)),
               label=f"{what[act]} {'joint' if rev else 'slider'}{'s at one point' if len(act) > 1 else ''}")
        for rev in (True, False)
        for act in what
        if (rev, act) in kinds
    ]
    handles += [
        Line2D([], [], marker="D", ls="none", mfc=CONTACT_COLOR, mec="black", ms=5, label="contact"),
        Line2D([], [], marker="+", ls="none", color="black", ms=9, label="reference point p"),
    ]
    infinite = any(eg.infinite.size for g in geoms for eg in g.values())
    unbounded = any(sh.geometry is not None and sh.geometry.unbounded.size for s in shapes for sh in s.values())
    if infinite or unbounded:
        what_dir = {(True, False): "infinite", (False, True): "unbounded", (True, True): "infinite or unbounded"}
        handles.append(Line2D([], [], color="black", ls=(0, (1, 2)), lw=1,
                              label=f"{what_dir[infinite, unbounded]} direction"))
    return handles


def _place_legend(fig: Figure, handles: list[Any], renderer: Any, H: float) -> float:
    """The legend in its band at the bottom, in as many columns as fit the figure's width; the
    band's height in inches."""
    legend = None
    for ncol in range(len(handles), 0, -1):
        if legend is not None:
            legend.remove()
        legend = fig.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 0.04 / H), ncol=ncol,
                            fontsize=8, frameon=False, columnspacing=1.2)
        if legend.get_window_extent(renderer).width <= 0.98 * fig.bbox.width:
            break
    assert legend is not None
    return float(legend.get_window_extent(renderer).height / fig.dpi)


def _draw_panel(
    fig: Figure,
    i: int,
    n: int,
    sc: _Scene,
    g: dict[str, EllipseGeometry],
    shape: dict[str, _Shape],
    sca: dict[str, float],
    lo: np.ndarray,
    hi: np.ndarray,
    labels: bool,
    semi_axes: bool,
    view: tuple[float, float] | None,
) -> Any:
    """Panel ``i`` of ``n``: the mechanism, its ellipses and polytopes, its axes' labels; its axes."""
    if sc.dim == 2:
        ax = fig.add_subplot(1, n, i + 1)
        _draw_planar(ax, sc, g, sca, lo, hi, labels, semi_axes)
    else:
        ax = fig.add_subplot(1, n, i + 1, projection="3d")
        if view is not None:
            ax.view_init(elev=view[0], azim=view[1])
        _draw_spatial(ax, sc, g, sca, lo, hi, labels, semi_axes)
    for nm, sh in shape.items():
        if sh.geometry is not None:
            _draw_polytope(ax, sc, POLYTOPE_OF[nm], nm, sh.geometry, sca[nm], lo, hi)
    for axis, name in zip(("x", "y", "z")[: sc.dim], ("x", "y", "z"), strict=False):
        getattr(ax, f"set_{axis}label")(length_label(name, sc.result.mechanism.length_unit))
    return ax


def _write_info(fig: Figure, ax: Any, text: str, renderer: Any, W: float) -> None:
    """The eigenvalues above the drawing, at the left of the panel (the axes' box, shrunk to the
    data's aspect, may be narrower than the text), INFO_GAP points above the axes' top."""
    from matplotlib.transforms import blended_transform_factory, offset_copy
    from mpl_toolkits.mplot3d import Axes3D

    ax.apply_aspect()
    box = ax.get_position()
    wide = max(_text_width(line, INFO_FONT, renderer) for line in text.split("\n")) > 72.0 * box.width * W
    spec = ax.get_subplotspec()
    x0 = spec.get_position(fig).x0 if wide and spec is not None else box.x0
    where = offset_copy(blended_transform_factory(fig.transFigure, ax.transAxes), fig=fig, y=INFO_GAP,
                        units="points")
    write = ax.text2D if isinstance(ax, Axes3D) else ax.text
    write(x0, 1.0, text, transform=where, fontsize=INFO_FONT, va="bottom", ha="left",
          linespacing=1.25, clip_on=False, gid="eigenvalues")

TITLE_FONT = 11.0  # points, the mechanism's name above each panel
INFO_FONT = 7.0  # points, the eigenvalues between the title and the drawing
INFO_GAP = 3.0  # points between the eigenvalues and the drawing, and the title


def length_label(axis: str, unit: str | None) -> str:
    """The label of an axis of lengths: ``x [m]`` in the file's ``length_unit``, or, when the file
    names none, ``x (file's unit)``: lengths are drawn as the file gives them."""
    return f"{axis} [{unit}]" if unit else f"{axis} (file's unit)"


def _info_text(
    sc: _Scene, g, shape, names: Sequence[str], part: str, font: float, width: float, renderer,
    scales: Mapping[str, float] | None = None, extra: Sequence[str] = (),
) -> str:
    """The eigenvalues of the drawn indices, one index a line, then a line for each polytope
    (:func:`_polytope_line`), and, with the panel's own ``scales``, a line of them, then the
    ``extra`` lines (the arrows' indices); wrapped after a comma into lines at most ``width``
    points wide."""
    lines = []
    entries = []
    for nm in names:
        note = (
            "" if g[nm].semi_axes.any() or g[nm].infinite.size or not sc.result[nm].eigenvalues.size
            else f" (no {part}al part: not drawn)"
        )
        entries.append(f"{nm}: λ = {_eigen_line(sc.result[nm])}{note}")
    entries += [_polytope_line(POLYTOPE_OF[nm], shape[nm]) for nm in names if nm in shape]
    if scales is not None and names:
        entries.append("scales: " + ", ".join(f"{nm} ×{scales[nm]:g}" for nm in names))
    entries += list(extra)
    for entry in entries:
        words = entry.split(", ")
        line = words[0]
        for word in words[1:]:
            if _text_width(f"{line}, {word}", font, renderer) <= width:
                line = f"{line}, {word}"
            else:
                lines.append(line + ",")
                line = "    " + word
        lines.append(line)
    return "\n".join(lines)


def _text_width(text: str, font: float, renderer) -> float:
    from matplotlib.font_manager import FontProperties

    w, _, _ = renderer.get_text_width_height_descent(text, FontProperties(size=font), ismath=False)
    return float(w) * 72.0 / renderer.dpi


def _text_height(fig, text: str, font: float, renderer) -> float:
    """Points of height of a text of several lines as :func:`plot_mechanisms` writes it."""
    t = fig.text(0, 0, text, fontsize=font, linespacing=1.25)
    height = float(t.get_window_extent(renderer).height) * 72.0 / fig.dpi
    t.remove()
    return height


JOINT_SIZE = {2: 8.0, 3: 6.0}  # marker size (points) of a joint, planar and spatial
CONTACT_COLOR = "#f2a900"
LABEL_BOX = {"boxstyle": "round,pad=0.12", "facecolor": "white", "edgecolor": "none", "alpha": 0.75}


def _joint_groups(sc: _Scene, *, tol: float = 1e-6) -> list[list[int]]:
    """The joints drawn at one point with one marker shape (the revolute joints of a spherical
    joint, say), as lists of indices into ``sc.joints`` in the order of their first joint; points
    closer than ``tol`` times the mechanism's size are one."""
    groups: list[list[int]] = []
    eps = tol * sc.extent()
    for k, (_, o, revolute, _, _) in enumerate(sc.joints):
        for group in groups:
            first = sc.joints[group[0]]
            if first[2] == revolute and float(np.linalg.norm(first[1] - o)) <= eps:
                group.append(k)
                break
        else:
            groups.append([k])
    return groups


def _joint_fill(actuated: set[bool]) -> dict[str, Any]:
    """The marker fill of joints at one point: black when all are actuated, white when all are
    passive, the left half black when some are each."""
    if actuated == {True}:
        return {"mfc": "black"}
    if actuated == {False}:
        return {"mfc": "white"}
    return {"mfc": "black", "mfcalt": "white", "fillstyle": "left"}


def _contact_style(sc: _Scene, c: np.ndarray, dim: int, *, tol: float = 1e-6) -> dict[str, Any]:
    """A contact's diamond: small on top where no joint is; where a joint's marker is, a larger
    one beneath it, so that the joint shows (filled or white) framed by the diamond."""
    at_joint = any(float(np.linalg.norm(j[1] - c)) <= tol * sc.extent() for j in sc.joints)
    size = 1.6 * JOINT_SIZE[dim] if at_joint else 0.75 * JOINT_SIZE[dim]
    return {"marker": "D", "ms": size, "mfc": CONTACT_COLOR, "mec": "black", "mew": 0.8,
            "zorder": 8 if at_joint else 10}


# Where a joint's label goes, beside its marker (offset in points, alignment), in order of preference.
_NEAR = (
    (6.0, 5.0, "left", "bottom"), (-6.0, 5.0, "right", "bottom"), (6.0, -5.0, "left", "top"),
    (-6.0, -5.0, "right", "top"), (8.0, 0.0, "left", "center"), (-8.0, 0.0, "right", "center"),
    (0.0, 7.0, "center", "bottom"), (0.0, -7.0, "center", "top"),
)
# the same directions farther out, for crowded pictures (two arms: many joints close on the screen)
LABEL_PLACES = _NEAR + tuple((f * dx, f * dy, ha, va) for f in (2.0, 3.0) for dx, dy, ha, va in _NEAR)


def _label_place(ax, k: int) -> dict[str, Any]:
    """The keywords of a label text in the ``k``-th place of ``LABEL_PLACES``."""
    from matplotlib.transforms import offset_copy

    dx, dy, ha, va = LABEL_PLACES[k]
    where = offset_copy(ax.transData, fig=ax.get_figure(), x=dx, y=dy, units="points")
    return {"transform": where, "ha": ha, "va": va}


def _place_labels(fig, renderer) -> None:
    """Move each joint label to the first place beside its marker where it covers no label
    placed before it and no other joint's marker (the fewest, where every place covers some):
    labels of joints drawn close together on the screen would otherwise run over each other."""
    fig.draw_without_rendering()  # the 3D projections, so that window extents are those drawn
    for ax in fig.axes:
        texts = [t for t in ax.texts if (t.get_gid() or "").startswith("label:")]
        markers = {
            a.get_gid(): a.get_window_extent(renderer)
            for a in ax.get_lines()
            if (a.get_gid() or "").startswith("joint:")
        }
        placed = [label_extent(t, renderer) for t in ax.texts if t.get_gid() == "reference-label"]
        for t in texts:
            own = {f"joint:{name}" for name in t.get_gid().removeprefix("label:").split(", ")}
            others = [b for gid, b in markers.items() if gid not in own]
            best, best_cost = 0, math.inf
            for k in range(len(LABEL_PLACES)):
                t.update(_label_place(ax, k))
                box = label_extent(t, renderer).padded(1.0)
                # what it covers of earlier labels and of other joints, and what sticks out of the panel
                cost = sum(_overlap(box, b) for b in placed + others) + box.width * box.height - _overlap(box, ax.bbox)
                if cost < best_cost:
                    best, best_cost = k, cost
                if cost == 0:
                    break
            t.update(_label_place(ax, best))
            placed.append(label_extent(t, renderer))


def label_extent(t, renderer):
    """The window extent of a text as drawn, also of a text in 3D (whose position matplotlib
    projects only while drawing it): call it after the figure was drawn."""
    from mpl_toolkits.mplot3d.art3d import Text3D

    if not isinstance(t, Text3D):
        return t.get_window_extent(renderer)
    from mpl_toolkits.mplot3d import proj3d

    xyz = t.get_position_3d()
    x, y, _ = proj3d.proj_transform(*([v] for v in xyz), t.axes.M)
    t.set_position((float(x[0]), float(y[0])))
    try:
        return t.get_window_extent(renderer)
    finally:
        t.set_position_3d(xyz)


def _overlap(a, b) -> float:
    """The area common to two boxes (display units)."""
    w = min(a.x1, b.x1) - max(a.x0, b.x0)
    h = min(a.y1, b.y1) - max(a.y0, b.y0)
    return max(w, 0.0) * max(h, 0.0)


def _draw_planar(ax, sc: _Scene, g, scales, lo, hi, labels: bool, semi_axes: bool) -> None:
    from matplotlib.patches import Ellipse, Polygon

    ext = sc.extent()
    _draw_object(ax, sc)
    for base in sc.bases:  # ground symbol: a hatched triangle under the base
        w = 0.045 * ext
        tri = Polygon(
            [base, base + [-w, -1.4 * w], base + [w, -1.4 * w]], closed=True, facecolor="#d9d9d9",
            edgecolor="black", linewidth=1, hatch="////", zorder=2,
        )
        ax.add_patch(tri)
    for chain in sc.chains:
        ax.plot(chain[:, 0], chain[:, 1], color="black", lw=2.4, solid_capstyle="round", zorder=3)
    for group in _joint_groups(sc):
        members = [sc.joints[k] for k in group]
        o, fill = members[0][1], _joint_fill({m[3] for m in members})
        for name, _, revolute, _actuated, _axis in members:
            ax.plot([o[0]], [o[1]], marker="o" if revolute else "s", ms=JOINT_SIZE[2], ls="none", mec="black",
                    mew=1.4, zorder=9, gid=f"joint:{name}", **fill)
        if labels:
            names = ", ".join(m[0] for m in members)
            ax.text(o[0], o[1], names, fontsize=8, zorder=12, bbox=LABEL_BOX, gid=f"label:{names}",
                    **_label_place(ax, 0))
    for name, kind, c, z in sc.contacts:
        ax.plot([c[0]], [c[1]], ls="none", gid=f"contact:{name}", **_contact_style(sc, c, 2))
        if z is not None and kind not in ("revolute",) and np.linalg.norm(z) > 1e-9:
            u = 0.12 * ext * z / np.linalg.norm(z)
            ax.annotate("", c + u, c, arrowprops={"arrowstyle": "->", "color": CONTACT_COLOR, "lw": 1.2}, zorder=10)
    _draw_cones(ax, sc)
    ax.plot([sc.p[0]], [sc.p[1]], marker="+", ms=11, mew=1.6, color="black", ls="none", zorder=11, gid="reference")
    if labels:
        ax.annotate("p", sc.p, xytext=(5, -11), textcoords="offset points", fontsize=8, zorder=11,
                    gid="reference-label")

    for nm, eg in g.items():
        s = scales[nm]
        style = STYLE[nm]
        if eg.semi_axes.size and eg.semi_axes[0] > 0:
            angle = math.degrees(math.atan2(eg.axes[1, 0], eg.axes[0, 0]))
            ax.add_patch(
                Ellipse(
                    tuple(sc.p), 2 * s * eg.semi_axes[0], 2 * s * eg.semi_axes[1], angle=angle, fill=False,
                    gid=f"ellipse:{nm}", **style,
                )
            )
        if semi_axes:
            for k, v in enumerate(eg.conjugate):
                if np.linalg.norm(v) > 0:
                    a, b = sc.p - s * v, sc.p + s * v
                    ax.plot([a[0], b[0]], [a[1], b[1]], color=style["color"], lw=0.8, alpha=0.8,
                            zorder=style["zorder"], gid=f"semi-axis:{nm}:{k}")
        for k, u in enumerate(eg.infinite):
            a, b = _line_in_box(sc.p, u, lo, hi)
            ax.plot([a[0], b[0]], [a[1], b[1]], color=style["color"], lw=1.3, ls=(0, (1, 2)),
                    zorder=style["zorder"], gid=f"infinite:{nm}:{k}")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_autoscale_on(False)
    ax.set_aspect("equal", adjustable="box")
    ax.grid(True, color="#eeeeee", lw=0.6, zorder=0)
    ax.set_axisbelow(True)


CONE_EDGES_DRAWN = 8
"""The edges of a spatial friction cone in a picture (a planar cone is its two edges)."""


def cone_lines(sc: _Scene) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """The friction cones of the contacts with friction data (``docs/closure.md``), each as lines
    ``(contact, start, end)`` from the contact point along the cone's edges (``z +- mu e`` planar,
    ``z + mu (cos a x + sin a y)`` spatial, into the object), of length 0.15 of the picture's
    extent; none for a file without friction data."""
    from . import friction

    r = sc.result
    if r.closure is None:
        return []
    out: list[tuple[str, np.ndarray, np.ndarray]] = []
    length = 0.15 * sc.extent()
    for c in friction.contact_cones(r.mechanism, r.kinematics, r.assembly):
        if c.mu is None or np.linalg.norm(c.z) == 0:
            continue
        z = c.z / np.linalg.norm(c.z)
        if sc.dim == 2:
            n = z[:2] / np.linalg.norm(z[:2])
            tang = np.array([-n[1], n[0]])
            edges = [n] if c.mu == 0 else [n + c.mu * tang, n - c.mu * tang]
        else:
            x, y = friction.tangents(z)
            a = 2 * np.pi * np.arange(CONE_EDGES_DRAWN) / CONE_EDGES_DRAWN
            edges = [z] if c.mu == 0 else [z + c.mu * (math.cos(ak) * x + math.sin(ak) * y) for ak in a]
        start = c.point[: sc.dim]
        out += [(c.name, start, start + length * e / np.linalg.norm(e)) for e in edges]
    return out


def _draw_cones(ax, sc: _Scene) -> None:
    """The friction cones (:func:`cone_lines`), thin lines of the contacts' colour."""
    counts: dict[str, int] = {}
    for name, a, b in cone_lines(sc):
        k = counts[name] = counts.get(name, -1) + 1
        ax.plot(*[[a[i], b[i]] for i in range(sc.dim)], color=CONTACT_COLOR, lw=0.9, alpha=0.8, zorder=8,
                gid=f"cone:{name}:{k}")


def _object_polygon(sc: _Scene) -> np.ndarray:
    """The object as the polygon of its contact points and reference point, ordered around their
    centroid in their best-fitting plane (in 2D: the convex hull); shape (k, dim)."""
    pts = np.vstack([sc.p[None]] + [c[2][None] for c in sc.contacts])
    pts = np.unique(np.round(pts, 12), axis=0)
    if len(pts) < 3:
        return pts
    centre = pts.mean(axis=0)
    _, sv, Vt = np.linalg.svd(pts - centre)
    if sv[1] <= 1e-2 * sv[0]:  # (nearly) collinear: a bar between the extremes
        t = (pts - centre) @ Vt[0]
        return pts[[int(np.argmin(t)), int(np.argmax(t))]]
    if sc.dim == 2:
        from scipy.spatial import ConvexHull

        return pts[ConvexHull(pts).vertices]
    xy = (pts - centre) @ Vt[:2].T
    return pts[np.argsort(np.arctan2(xy[:, 1], xy[:, 0]))]


def _draw_object(ax, sc: _Scene) -> None:
    poly = _object_polygon(sc)
    if len(poly) == 2:
        cols = [poly[:, i] for i in range(sc.dim)]
        ax.plot(*cols, color="#9bb7d4", lw=9, solid_capstyle="round", alpha=0.9, zorder=1, gid="object")
    elif len(poly) >= 3:
        if sc.dim == 2:
            from matplotlib.patches import Polygon

            ax.add_patch(Polygon(poly, closed=True, facecolor="#9bb7d4", edgecolor="#6d8fb3", alpha=0.8,
                                 zorder=1, gid="object"))
        else:
            from mpl_toolkits.mplot3d.art3d import Poly3DCollection

            ax.add_collection3d(Poly3DCollection([poly], facecolor="#9bb7d4", edgecolor="#6d8fb3", alpha=0.5))


def _ellipsoid_points(p: np.ndarray, s: float, eg: EllipseGeometry, n: int = 49) -> list[np.ndarray]:
    """Three closed curves on the scaled ellipsoid, one in each plane of two principal axes."""
    t = np.linspace(0.0, 2.0 * np.pi, n)
    A = eg.axes * eg.semi_axes  # columns: principal semi-axes
    curves = []
    for i, j in ((0, 1), (1, 2), (0, 2)):
        if eg.semi_axes[i] <= 0:
            continue
        curves.append(p + s * (np.outer(np.cos(t), A[:, i]) + np.outer(np.sin(t), A[:, j])))
    return curves


def _draw_spatial(ax, sc: _Scene, g, scales, lo, hi, labels: bool, semi_axes: bool) -> None:
    _draw_object(ax, sc)
    for base in sc.bases:
        ax.plot([base[0]], [base[1]], [base[2]], marker="^", ms=9, color="#9a9a9a", mec="black", ls="none")
    for chain in sc.chains:
        ax.plot(chain[:, 0], chain[:, 1], chain[:, 2], color="black", lw=2.0)
    for group in _joint_groups(sc):
        members = [sc.joints[k] for k in group]
        o, fill = members[0][1], _joint_fill({m[3] for m in members})
        for name, _, revolute, _actuated, _axis in members:
            ax.plot([o[0]], [o[1]], [o[2]], marker="o" if revolute else "s", ms=JOINT_SIZE[3], ls="none",
                    mec="black", mew=1.2, zorder=9, gid=f"joint:{name}", **fill)
        if labels:  # beside the marker, not on it; co-located joints (a spherical joint) in one label
            names = ", ".join(m[0] for m in members)
            ax.text(o[0], o[1], o[2], names, fontsize=6, zorder=12, bbox=LABEL_BOX, gid=f"label:{names}",
                    **_label_place(ax, 0))
    for name, _kind, c, _z in sc.contacts:
        ax.plot([c[0]], [c[1]], [c[2]], ls="none", gid=f"contact:{name}", **_contact_style(sc, c, 3))
    _draw_cones(ax, sc)
    ax.plot([sc.p[0]], [sc.p[1]], [sc.p[2]], marker="+", ms=10, mew=1.5, color="black", ls="none", gid="reference")
    for nm, eg in g.items():
        s = scales[nm]
        style = {k: v for k, v in STYLE[nm].items() if k != "zorder"}
        for k, curve in enumerate(_ellipsoid_points(sc.p, s, eg)):
            ax.plot(curve[:, 0], curve[:, 1], curve[:, 2], gid=f"ellipse:{nm}:{k}", **style)
        if eg.semi_axes.size and eg.semi_axes[0] > 0:
            u, v = np.mgrid[0 : 2 * np.pi : 25j, 0 : np.pi : 13j]
            sphere = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], axis=-1)
            X = sc.p + s * sphere @ (eg.axes * eg.semi_axes).T
            ax.plot_surface(X[..., 0], X[..., 1], X[..., 2], color=style["color"], alpha=0.12, linewidth=0,
                            shade=False)
        if semi_axes:
            for k, vec in enumerate(eg.conjugate):
                if np.linalg.norm(vec) > 0:
                    a, b = sc.p - s * vec, sc.p + s * vec
                    ax.plot([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], color=style["color"], lw=0.8,
                            gid=f"semi-axis:{nm}:{k}")
        for k, u_dir in enumerate(eg.infinite):
            a, b = _line_in_box(sc.p, u_dir, lo, hi)
            ax.plot([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], color=style["color"], lw=1.3, ls=(0, (1, 2)),
                    gid=f"infinite:{nm}:{k}")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect((1, 1, 1))
    for axis, a, b in zip((ax.xaxis, ax.yaxis, ax.zaxis), lo, hi, strict=True):
        axis.set_major_locator(_tick_locator(float(a), float(b)))
    ax.tick_params(labelsize=7, pad=0)


def _tick_locator(lo: float, hi: float) -> Any:
    """Few enough ticks on a 3D axis that their labels do not run together: up to 5, or 3 when
    the labels are long (six characters or more, such as ``−0.025``)."""
    from matplotlib.ticker import MaxNLocator

    steps = [1, 2, 2.5, 5, 10]
    ticks = MaxNLocator(nbins=5, steps=steps).tick_values(lo, hi)
    step = float(ticks[1] - ticks[0]) if len(ticks) > 1 else 1.0
    decimals = max(0, -math.floor(math.log10(step) + 1e-9)) + (1 if f"{step:.1e}".startswith("2.5") else 0)
    widest = max(len(f"{abs(t):.{decimals}f}") + (t < 0) for t in ticks)
    return MaxNLocator(nbins=5 if widest < 6 else 3, steps=steps)



# --- the compliance's internal forces: arrows at the contacts ----------------------------------


@dataclass(frozen=True)
class _Arrows:
    """The principal internal forces of an index of contact forces (``internal_force``) in one
    panel: per direction ``k`` and contact, the force the limb applies to the object there (the
    force rows of ``H^T task_k``, world frame; moments are not drawn), ending at the contact point, with
    the sign of a squeeze (``sum_i (p - c_i) . f_i >= 0``: a direction's opposite is the same).
    ``finite``: (k, contact, point, force) scaled to unit actuator torque, ``|task_k|_Wt^2 =
    lambda_k``; ``infinite``: the hyperstatic ones (no actuator torque), of unit largest force."""

    name: str
    index: Index
    dim: int
    finite: list[tuple[int, str, np.ndarray, np.ndarray]]
    infinite: list[tuple[int, str, np.ndarray, np.ndarray]]
    moments: bool  # some direction has a moment at a contact (not drawn)
    extent: float

    def biggest(self) -> float:
        return max((float(np.linalg.norm(v)) for *_, v in self.finite), default=0.0)

    def tips(self, scales: Mapping[str, float]) -> np.ndarray:
        s = scales.get(self.name, 1.0)
        pts = [c - s * v for _, _, c, v in self.finite] + [c - INFINITE_ARROW * self.extent * v for _, _, c, v in self.infinite]
        return np.array(pts).reshape(-1, self.dim)

    def info(self, scales: Mapping[str, float] | None) -> str:
        text = f"{self.name}: λ = {_eigen_line(self.index)} (internal forces, arrows at the contacts"
        text += "; moments not drawn)" if self.moments else ")"
        return text + (f", scale ×{scales[self.name]:g}" if scales is not None else "")

    def draw(self, ax: Any, s: float, labels: bool) -> None:
        style = ARROW_STYLE[self.name]
        several = len({k for k, *_ in self.finite} | {-1 - k for k, *_ in self.infinite}) > 1
        for kind, items, length in (("", self.finite, s), ("-infinite", self.infinite, INFINITE_ARROW * self.extent)):
            ls = style["linestyle"] if not kind else (0, (1, 2))
            for k, contact, c, v in items:
                tail = c - length * v  # the force acts on the object at c: the arrow ends there
                gid = f"internal-force{kind}:{k}:{contact}"
                if self.dim == 2:
                    ax.annotate("", c, tail, zorder=style["zorder"], gid=gid, arrowprops={
                        "arrowstyle": "-|>", "color": style["color"], "lw": style["linewidth"], "linestyle": ls,
                        "shrinkA": 0, "shrinkB": 4, "mutation_scale": 12})  # the head just off the contact marker
                else:
                    d = c - tail
                    q = ax.quiver(tail[0], tail[1], tail[2], d[0], d[1], d[2], color=style["color"], linewidth=style["linewidth"],
                                  linestyle=ls, arrow_length_ratio=0.2)
                    q.set_gid(gid)
                if labels and several:
                    ax.text(*tail, f"{'h' if kind else 't'}{k + 1}", fontsize=7, color=style["color"], zorder=12,
                            gid=f"internal-force-label{kind}:{k}:{contact}")


def _arrows_of(sc: _Scene, names: Sequence[str]) -> list[_Arrows]:
    """The arrows of the indices ``names`` (of :data:`ARROW_INDICES`) of one panel's mechanism."""
    out: list[_Arrows] = []
    r = sc.result
    if not names:
        return out
    c = r.compliance
    assert c is not None  # checked by _checked
    asm = r.assembly
    H = asm.H if asm.H.ndim == 2 else asm.H[0]
    nc = len(sc.contacts)
    s = 2 if sc.dim == 2 else 3
    for nm in names:
        ix = c.internal_force
        finite: list[tuple[int, str, np.ndarray, np.ndarray]] = []
        infinite: list[tuple[int, str, np.ndarray, np.ndarray]] = []
        moments = False
        for items, vecs, unit in ((finite, ix.task, False), (infinite, ix.infinite_task, True)):
            for k, t in enumerate(vecs):
                f = H.T @ t
                if f.size > nc * s and np.abs(f[nc * s :]).max() > 1e-12 * max(np.abs(f).max(), 1e-300):
                    moments = True
                forces = f[: nc * s].reshape(nc, s)[:, : sc.dim]
                points = np.array([ct[2] for ct in sc.contacts]).reshape(nc, sc.dim)
                if float(np.sum((sc.p - points) * forces)) < 0:  # drawn as a squeeze: towards p on the whole
                    forces = -forces
                big = float(np.linalg.norm(forces, axis=1).max(initial=0.0))
                if unit and big > 0:
                    forces = forces / big
                for (name, _kind, point, _z), v in zip(sc.contacts, forces, strict=True):
                    if np.linalg.norm(v) > 1e-9 * max(big, 1e-300):
                        items.append((k, name, point, v))
        out.append(_Arrows(nm, ix, sc.dim, finite, infinite, moments, sc.extent()))
    return out


def _arrow_scales(
    given: Mapping[str, float], names: Sequence[str], scenes: list[_Scene], forces: list[list[_Arrows]], own_scales: bool
) -> list[dict[str, float]]:
    """Per panel, the length scale of each arrows' index: the given one, else a nice number that
    makes the longest arrow ``AUTO_FRACTION`` of the mechanisms' size at most (shared by the
    panels, or each panel's own)."""
    for n, v in given.items():
        if not (math.isfinite(v) and v > 0):
            raise PlotError(f"the scale of {n} must be a positive number, got {v}")

    def auto(nm: str, panels: list[int]) -> float:
        biggest = max((f.biggest() for i in panels for f in forces[i] if f.name == nm), default=0.0)
        ext = max(scenes[i].extent() for i in panels)
        return nice_scale(AUTO_FRACTION * ext / biggest) if biggest > 0 else 1.0

    every = list(range(len(scenes)))
    return [
        {nm: given[nm] if nm in given else auto(nm, [i] if own_scales else every) for nm in names} for i in every
    ]


def _arrow_handles(names: Sequence[str], scales: Mapping[str, float], forces: list[list[_Arrows]], own_scales: bool) -> list[Any]:
    """The legend's entries of the arrows: each index (with its scale), and the hyperstatic
    internal forces when there are any."""
    from matplotlib.lines import Line2D

    handles: list[Any] = []
    for nm in names:
        style = {k: v for k, v in ARROW_STYLE[nm].items() if k != "zorder"}
        times = "" if own_scales else f" ×{scales[nm]:g}"
        handles.append(Line2D([], [], marker=">", ms=5, **style, label=f"{nm}: internal contact forces{times}"))
        if any(f.infinite for fs in forces for f in fs if f.name == nm):
            handles.append(Line2D([], [], color=style["color"], ls=(0, (1, 2)), lw=1, marker=">", ms=5,
                                  label=f"{nm}: hyperstatic internal forces (direction)"))
    return handles


# --- the ellipses and scales given as text ------------------------------------------------------


def parse_ellipses(values: list[str] | None) -> tuple[str, ...]:
    """The index names to draw from names, repeated or comma-separated, ``all`` or ``none``;
    ``DEFAULT_ELLIPSES`` when none is given.

    Raises :class:`ValueError` with a message for an unknown name.
    """
    if not values:
        return DEFAULT_ELLIPSES
    names: list[str] = []
    for value in values:
        for name in filter(None, (v.strip() for v in value.split(","))):
            if name == "all":
                names += INDEX_NAMES
            elif name == "none":
                continue
            elif name in INDEX_NAMES or name in ARROW_INDICES:
                names.append(name)
            else:
                choices = ", ".join((*INDEX_NAMES, *ARROW_INDICES, "all", "none"))
                raise ValueError(f"unknown index {name!r}; choose among {choices}")
    return tuple(dict.fromkeys(names))


def parse_scales(values: list[str] | None) -> dict[str, float] | None:
    """The length scales of the ellipses from ``NUMBER`` (every index) and/or ``INDEX=NUMBER``
    (one index, over the common number); ``None`` when none is given (automatic scales).

    Raises :class:`ValueError` with a message for a value that is not a positive number or names
    an unknown index.
    """
    if not values:
        return None
    common: float | None = None
    per: dict[str, float] = {}
    for value in values:
        name, _, number = value.rpartition("=")
        try:
            x = float(number)
        except ValueError:
            raise ValueError(f"expected a number or INDEX=NUMBER, got {value!r}") from None
        if not x > 0 or x == float("inf"):
            raise ValueError(f"a scale must be a positive number, got {value!r}")
        if not name:
            common = x
        elif name in INDEX_NAMES or name in ARROW_INDICES:
            per[name] = x
        else:
            raise ValueError(f"unknown index {name!r}; choose among {', '.join((*INDEX_NAMES, *ARROW_INDICES))}")
    if common is None:
        return per
    # a common number is the ellipses' (twists, wrenches); the arrows of contact forces keep their own
    return {name: per.get(name, common) for name in INDEX_NAMES} | {n: per[n] for n in ARROW_INDICES if n in per}


def parse_view(text: str | None) -> tuple[float, float] | None:
    """The camera of the 3D panels, ``ELEV,AZIM`` in degrees (elevation in [-90, 90]); ``None``
    stays ``None``. Raises :class:`ValueError` with a message otherwise."""
    if text is None:
        return None
    try:
        elev, azim = (float(v) for v in text.split(","))
    except ValueError:
        raise ValueError(f"expected ELEVATION,AZIMUTH in degrees, such as 30,-60, got {text!r}") from None
    if not (math.isfinite(elev) and math.isfinite(azim) and -90 <= elev <= 90):
        raise ValueError(f"the elevation must be between -90 and 90 degrees and the azimuth a number, got {text!r}")
    return elev, azim


__all__ = [
    "DEFAULT_ELLIPSES",
    "PARTS",
    "POLYTOPE_OF",
    "EllipseGeometry",
    "PolytopeGeometry",
    "ellipse_geometry",
    "nice_scale",
    "parse_ellipses",
    "parse_scales",
    "parse_view",
    "plot_mechanisms",
    "polytope_geometry",
    "projection",
]
