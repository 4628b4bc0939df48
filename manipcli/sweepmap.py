"""The map of a sweep: one scalar over two varied joints, one joint, or the workspace."""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .figure import PlotError, require_matplotlib
from .sweep.rows import _OBJECT, STATUSES, SWEEP_STATS, SweepFile, read_sweep

if TYPE_CHECKING:  # pragma: no cover - typing only
    from matplotlib.artist import Artist
    from matplotlib.figure import Figure

    from .model import Mechanism

SWEEP_SIZE = (6.0, 4.8)  # inches of `plot_sweep`
STATUS_COLORS = {"unreachable": "#c4c4c4", "no_convergence": "#5a5a5a", "other_mode": "#e8a33d", "beyond_limits": "#b39ddb"}
VALUE_COLORS = {"infinite": "#d81b60", "zero": "#7fb3d5"}
"""Closed points whose value the colour scale cannot show: infinite (an infinite eigenvalue: the
sweep writes ``inf``), and zero on a logarithmic scale."""
WORKSPACE_STATUS_COLORS = {
    "unreachable": "#7f7f7f", "no_convergence": "#000000", "other_mode": "#c05000", "beyond_limits": "#6a3d9a",
}


def _cell(v: Any) -> float:
    if v is None:
        return math.nan
    if isinstance(v, (int, float, np.floating, np.integer)):
        return float(v)
    text = str(v).strip()
    if not text:
        return math.nan
    try:
        return float(text)
    except ValueError:
        return math.nan


class AxisChoiceError(PlotError):
    """The axes asked for (or not named) do not make a map of the sweep: a matter of the options
    (``flag``, with ``value`` as given), not of the file."""

    def __init__(self, flag: str, value: str | None, message: str):
        super().__init__(message)
        self.flag, self.value = flag, value


def parse_at(texts: Iterable[str] | None) -> dict[str, float]:
    """``--at JOINT=VALUE`` options as ``{joint: value}``; ``ValueError`` names a bad one."""
    out: dict[str, float] = {}
    for text in texts or []:
        joint, eq, number = text.partition("=")
        joint = joint.strip()
        try:
            value = float(number)
        except ValueError:
            value = math.nan
        if not eq or not joint or not math.isfinite(value):
            raise ValueError(f"{text}: not JOINT=VALUE (a joint of the sweep and a number, such as l2=1.15)")
        if joint in out:
            raise ValueError(f"{text}: {joint} is held twice")
        out[joint] = value
    return out


def _held(sw: _Sweep, at: Mapping[str, float]) -> _Sweep:
    """The points of ``sw`` where each joint of ``at`` has its value (to 1e-9 of the joint's
    range, so that a value typed as ``--vary`` spaced it matches)."""
    keep = np.ones(len(sw.status), dtype=bool)
    for joint, value in at.items():
        shown = f"{joint}={value:g}"
        if joint not in sw.joints:
            raise AxisChoiceError("--at", shown, f"not a joint of the sweep (joints: {', '.join(sw.joints)})")
        col = sw.column(joint)
        finite = col[np.isfinite(col)]
        span = float(finite.max() - finite.min()) if len(finite) else 0.0
        here = np.abs(col - value) <= 1e-9 * max(span, abs(value), 1e-300)
        if not (keep & here).any():
            values = ", ".join(f"{v:g}" for v in np.unique(finite)[:12]) + (", ..." if len(np.unique(finite)) > 12 else "")
            raise AxisChoiceError("--at", shown, f"no point of the sweep has {joint} = {value:g} (its values: {values})")
        keep &= here
    idx = np.nonzero(keep)[0]
    return _Sweep(
        sw.columns, sw.joints, [sw.status[i] for i in idx], {c: v[idx] for c, v in sw.data.items()}, sw.texts,
        tuple(j for j in sw.declared if j not in at),
    )


@dataclass(frozen=True)
class _Sweep:
    columns: list[str]
    joints: list[str]
    status: list[str]
    data: dict[str, np.ndarray]  # every column but status, as numbers (NaN: empty or not a number)
    texts: dict[str, bool]  # whether a column has a non-empty cell that is not a number
    declared: tuple[str, ...] = ()  # the varied joints that the file names (a JSON document's header)

    def column(self, name: str) -> np.ndarray:
        return self.data[name]


def _sweep_table(rows_or_path: Any) -> tuple[_Sweep, SweepFile | None]:
    sweep: SweepFile | None = None
    if isinstance(rows_or_path, (str, os.PathLike)):
        sweep = read_sweep(rows_or_path)
        rows: list[Mapping[str, Any]] = list(sweep.rows)
        where = f"{rows_or_path}: "
    elif isinstance(rows_or_path, SweepFile):
        sweep = rows_or_path
        rows = list(sweep.rows)
        where = ""
    else:
        rows = list(rows_or_path)
        where = ""
    if not rows:
        raise PlotError(f"{where}the sweep has no points")
    columns = list(rows[0].keys())
    for c in ("point", "status"):
        if c not in columns:
            raise PlotError(f"{where}not a sweep of manip sweep (no {c!r} column)")
    i, j = columns.index("point"), columns.index("status")
    joints = columns[i + 1 : j]
    status = [str(r.get("status", "") or "").strip() for r in rows]
    data = {c: np.array([_cell(r.get(c)) for r in rows]) for c in columns if c != "status"}
    texts = {
        c: any(str(r.get(c) or "").strip() and math.isnan(_cell(r.get(c))) for r in rows)
        for c in columns
        if c != "status"
    }
    declared: tuple[str, ...] = ()
    vary = sweep.header.get("vary") if sweep is not None else None
    if isinstance(vary, list):
        declared = tuple(
            str(v["joint"]) for v in vary if isinstance(v, Mapping) and "joint" in v and v.get("n", 2) != 1
        )
    return _Sweep(columns, joints, status, data, texts, declared), sweep


def plot_sweep(
    rows_or_path: str | os.PathLike[str] | SweepFile | Iterable[Mapping[str, Any]],
    *,
    value: str = "kinematic.isotropy",
    x: str | None = None,
    y: str | None = None,
    workspace: bool = False,
    log: bool = False,
    size: tuple[float, float] | None = None,
    title: str | None = None,
    name: str | None = None,
    units: Mapping[str, str] | None = None,
    cmap: str = "viridis",
    at: Mapping[str, float] | None = None,
) -> Figure:
    """A heat map of one scalar of a sweep over two varied joints, or over the workspace.

    Parameters
    ----------
    rows_or_path : a sweep file of ``manip sweep`` in any of its formats (:func:`read_sweep`),
        a :class:`SweepFile`, or its rows as mappings from column name to cell (strings as read
        from a CSV file, or numbers; ``""``, ``None`` or NaN for empty).
    value : the column to show, e.g. ``kinematic.isotropy``, ``active_force.min``,
        ``passive_force.volume``.
    x, y : the joints on the axes (default: the two of :func:`varied_joints`; a sweep of one
        joint is drawn as a curve). Every (x, y) pair must occur once.
    workspace : place each point at the reference point's position ``object.x, object.y``
        instead (failed points with a position are marked, the others counted in a note).
    log : logarithmic colour scale.
    size : figure size in inches (default ``SWEEP_SIZE``).
    title : the title (default: ``NAME: VALUE``).
    name : the mechanism's name in the default title (default: the one the file holds, which
        only a JSON document does; else the sweep file's name).
    units : the unit of a column, by column name (``{"j1": "deg", "object.x": "m"}``), written
        on its axis as ``j1 [deg]`` (see :func:`sweep_units`); ``object.x`` and ``object.y``
        default to the length unit that the file holds.
    at : joints held at a value, ``{"l2": 1.15}``: only the points where they have it are drawn
        (a slice of a sweep over more joints than the axes); the default title says so.

    Returns
    -------
    matplotlib.figure.Figure: the value is the artist with gid ``value`` (a QuadMesh whose
    masked cells are the points without a value, or a scatter), the non-ok grid points the one
    with gid ``status`` (cell values 1 unreachable, 2 no_convergence).
    """
    mpl = require_matplotlib()
    from matplotlib.figure import Figure

    sw, sweep = _sweep_table(rows_or_path)
    if at:
        sw = _held(sw, at)
    title, unit_of = _labels(rows_or_path, sweep, value, name, units, title, at)
    z = _value_column(sw, value)
    status = np.array(sw.status)
    marks = _value_marks(z, status, value, log)
    norm = _colour_norm(z, marks.good, log)

    with mpl.rc_context({"svg.hashsalt": "manipcli", "font.size": 9}):
        fig = Figure(figsize=size or SWEEP_SIZE, layout="constrained")
        ax = fig.add_subplot(1, 1, 1)
        counts = {s: int((status == s).sum()) for s in STATUSES}
        if workspace:
            art, legend = _draw_workspace(ax, sw, z, status, marks, cmap, norm, unit_of)
            counts = dict.fromkeys(STATUSES, 0)  # the legend already lists those drawn
        else:
            varied = varied_joints(sw) if x is None and y is None else []
            if len(varied) == 1:
                _draw_curve(fig, ax, sw, varied[0], z, status, marks, value, log, unit_of, counts, title)
                return fig
            art, legend = _draw_joint_grid(ax, sw, x, y, z, status, marks, cmap, norm, unit_of)
        _finish(fig, ax, art, value, _status_legend(counts) + legend, title)
    return fig


@dataclass(frozen=True)
class _Marks:
    """Which points of a map show the value on the colour scale (``good``), which have a colour
    of their own (``special``: ``infinite``, and ``zero`` on a logarithmic scale), and which
    are closed (``ok``)."""

    ok: np.ndarray
    good: np.ndarray
    special: dict[str, np.ndarray]

    def novalue(self) -> np.ndarray:
        """The closed points with no value to show (an undefined statistic: an empty cell)."""
        return self.ok & ~self.good & ~np.logical_or.reduce(list(self.special.values()))


def _labels(
    rows_or_path: Any,
    sweep: SweepFile | None,
    value: str,
    name: str | None,
    units: Mapping[str, str] | None,
    title: str | None,
    at: Mapping[str, float] | None,
) -> tuple[str, dict[str, str]]:
    """The title of a map of ``value`` and the units of its axes (:func:`plot_sweep`)."""
    if name is None and sweep is not None:
        name = sweep.name
    if name is None and isinstance(rows_or_path, (str, os.PathLike)):
        name = os.path.basename(os.fspath(rows_or_path))
    unit_of = dict(units or {})
    if sweep is not None and sweep.length_unit is not None:
        for c in _OBJECT:
            unit_of.setdefault(c, sweep.length_unit)
    if title is None:
        title = f"{name}: {value}" if name else value
        if at:
            title += " at " + ", ".join(f"{j}={v:g}" for j, v in at.items())
    return title, unit_of


def _value_column(sw: _Sweep, value: str) -> np.ndarray:
    """The numbers of column ``value``, or :class:`PlotError` where it is no column to map."""
    if value not in sw.data or value in ("point",) or value in sw.joints:
        stats = [c for c in sw.columns if "." in c and c.rsplit(".", 1)[1] in SWEEP_STATS]
        raise PlotError(f"no column {value!r} in the sweep; choose one of: {', '.join(stats) or 'none'}")
    z = sw.column(value)
    if np.isnan(z).all() and sw.texts[value]:
        raise PlotError(f"the column {value!r} holds no numbers; choose a scalar such as {value.split('.')[0]}.min")
    return z


def _value_marks(z: np.ndarray, status: np.ndarray, value: str, log: bool) -> _Marks:
    """The :class:`_Marks` of the values ``z``; :class:`PlotError` where no closed point has a
    value on the scale but some an infinite one."""
    ok = status == "ok"
    good = ok & np.isfinite(z)
    special = {"infinite": ok & np.isinf(z)}  # drawn in colours of their own, not on the scale
    if log:
        special["zero"] = good & (z <= 0)
        good &= z > 0
    if ok.any() and not good.any() and special["infinite"].any():
        raise PlotError(
            f"every value of {value!r} is infinite or not a number at the closed points (an eigenvalue is "
            f"infinite there); choose another, such as {value.split('.')[0]}.min"
        )
    return _Marks(ok, good, special)


def _colour_norm(z: np.ndarray, good: np.ndarray, log: bool) -> Any:
    """The colour scale of the values shown (a range of one value widened a little)."""
    from matplotlib.colors import LogNorm, Normalize

    norm_cls = LogNorm if log else Normalize
    zmin, zmax = (float(z[good].min()), float(z[good].max())) if good.any() else (1.0, 10.0 if log else 1.0)
    return norm_cls(vmin=zmin, vmax=zmax if zmax > zmin else zmin * (1 + 1e-9) + 1e-12)


def _draw_workspace(
    ax: Any, sw: _Sweep, z: np.ndarray, status: np.ndarray, marks: _Marks, cmap: str, norm: Any, unit_of: Mapping[str, str]
) -> tuple[Any, list[Artist]]:
    """The points at their reference point's position (``--workspace``): the value's artist
    and the legend's entries (the failed points with a position included)."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    good, special = marks.good, marks.special
    legend: list[Artist] = []
    for c in ("object.x", "object.y"):
        if c not in sw.data:
            raise PlotError(f"the sweep has no {c!r} column: cannot draw the workspace")
    px, py = sw.column("object.x"), sw.column("object.y")
    placed = np.isfinite(px) & np.isfinite(py)
    filled = _workspace_fill(ax, sw, px, py, z, good & placed, cmap, norm)
    dot = _marker_size(int((good & placed).sum())) * (0.15 if filled else 1.0)  # points on the fill
    art = ax.scatter(px[good & placed], py[good & placed], c=z[good & placed], cmap=cmap, norm=norm,
                     s=dot, marker="s", linewidths=0)
    art.set_gid("value")
    novalue = marks.novalue() & placed
    if novalue.any():
        ax.scatter(px[novalue], py[novalue], facecolors="none", edgecolors="black", s=12, linewidths=0.6)
        legend.append(Patch(facecolor="white", edgecolor="black", label=f"ok, no value ({int(novalue.sum())})"))
    for kind, m in special.items():
        if (m & placed).any():
            ax.scatter(px[m & placed], py[m & placed], color=VALUE_COLORS[kind], marker="s",
                       s=_marker_size(int((good & placed).sum())), linewidths=0, gid=kind)
    legend += _value_legend(special)
    for s_name, color in WORKSPACE_STATUS_COLORS.items():
        m = (status == s_name) & placed
        if m.any():
            ax.scatter(px[m], py[m], marker="x", color=color, s=28, linewidths=1.4, gid=f"status:{s_name}")
            legend.append(Line2D([], [], marker="x", ls="none", color=color, mew=1.4,
                                 label=f"{s_name.replace('_', ' ')} ({int(m.sum())})"))
    unplaced = {s: int(((status == s) & ~placed).sum()) for s in STATUS_COLORS}
    note = ", ".join(f"{v} {k.replace('_', ' ')}" for k, v in unplaced.items() if v)
    if note:
        ax.text(0.01, 0.99, f"not shown (no position): {note}", transform=ax.transAxes, va="top",
                fontsize=7)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(axis_label("object.x", unit_of))
    ax.set_ylabel(axis_label("object.y", unit_of))
    return art, legend


def _draw_joint_grid(
    ax: Any, sw: _Sweep, x: str | None, y: str | None, z: np.ndarray, status: np.ndarray, marks: _Marks,
    cmap: str, norm: Any, unit_of: Mapping[str, str],
) -> tuple[Any, list[Artist]]:
    """A cell per point over two varied joints: the value's artist and the legend's entries."""
    from matplotlib.patches import Patch

    xs_name, ys_name = _grid_axes(sw, x, y)
    art = _sweep_grid(ax, sw, xs_name, ys_name, z, marks.good, status, cmap, norm, marks.special)
    legend = _value_legend(marks.special)
    novalue = marks.novalue()
    if novalue.any():
        legend.append(Patch(facecolor="white", edgecolor="black", label=f"ok, no value ({int(novalue.sum())})"))
    ax.set_xlabel(axis_label(xs_name, unit_of))
    ax.set_ylabel(axis_label(ys_name, unit_of))
    return art, legend


def _draw_curve(
    fig: Figure, ax: Any, sw: _Sweep, joint: str, z: np.ndarray, status: np.ndarray, marks: _Marks, value: str,
    log: bool, unit_of: Mapping[str, str], counts: dict[str, int], title: str,
) -> None:
    """The value over the one varied joint, with its title and legend (no colour bar)."""
    _sweep_curve(ax, sw, joint, z, marks.good, status, value, log, marks.special)
    ax.set_xlabel(axis_label(joint, unit_of))
    ax.set_title(title, fontsize=10)
    curve_legend = _status_legend(counts) + _value_legend(marks.special)
    if curve_legend:
        fig.legend(handles=curve_legend, loc="outside lower center", ncol=3, fontsize=8, frameon=False)


def _finish(fig: Figure, ax: Any, art: Any, value: str, legend: list[Artist], title: str) -> None:
    """The colour bar of the value, the legend under the map, the title."""
    cb = fig.colorbar(art, ax=ax)
    cb.set_label(value)
    if legend:
        fig.legend(handles=legend, loc="outside lower center", ncol=3, fontsize=8, frameon=False)
    ax.set_title(title, fontsize=10)


def axis_label(column: str, units: Mapping[str, str]) -> str:
    """The label of an axis that shows a column: ``j1 [deg]`` with its unit, ``j1`` without."""
    unit = units.get(column)
    return f"{column} [{unit}]" if unit else column


def sweep_units(mechanism: Mechanism) -> dict[str, str]:
    """The units of a sweep's columns that a mechanism tells: each revolute joint's in the
    file's ``angle_unit``, each prismatic joint's and the reference point's (``object.x``, ...)
    in its ``length_unit`` (none when the file names none)."""
    units: dict[str, str] = {}
    length = mechanism.length_unit
    for limb in mechanism.limbs:
        for joint in limb.joints:
            if joint.type == "revolute":
                units[joint.name] = mechanism.angle_unit
            elif joint.type == "prismatic" and length:
                units[joint.name] = length
    if length:
        units |= dict.fromkeys(_OBJECT, length)
    return units


def _value_legend(special: dict[str, np.ndarray]) -> list[Artist]:
    from matplotlib.patches import Patch

    return [
        Patch(facecolor=VALUE_COLORS[kind], edgecolor="black", linewidth=0.5, label=f"{kind} ({int(m.sum())})")
        for kind, m in special.items()
        if m.any()
    ]


def _status_legend(counts: dict[str, int]) -> list[Artist]:
    from matplotlib.patches import Patch

    return [
        Patch(facecolor=color, edgecolor="black", linewidth=0.5, label=f"{s.replace('_', ' ')} ({counts[s]})")
        for s, color in STATUS_COLORS.items()
        if counts[s]
    ]


def _marker_size(n: int) -> float:
    return float(np.clip(6000.0 / max(n, 1), 4.0, 80.0))


def varied_joints(sw: _Sweep) -> list[str]:
    """The joints that span a sweep's grid, among its joint columns (a sweep lists every joint,
    the varied ones and those the closure solved for).

    A varied joint has a value at every point, and on a grid of several joints repeats each of
    them: the varied joints are the columns whose numbers of distinct values multiply to the
    number of points, with every combination once. With one varied joint, it is the first column
    with a value at every point whose values are all distinct and in order, in equal steps if
    one is (the joints solved for follow the varied one in order, but not evenly). A sweep that
    names its varied joints (the header of a JSON document) is taken at its word.
    """
    n = len(sw.status)
    cand = [j for j in sw.joints if np.isfinite(sw.column(j)).all() and len(np.unique(sw.column(j))) > 1]
    if sw.declared and all(j in cand for j in sw.declared):
        return list(sw.declared)
    counts = {j: len(np.unique(sw.column(j))) for j in cand}

    def full_grid(names: Sequence[str]) -> bool:
        if math.prod(counts[j] for j in names) != n:
            return False
        return len(np.unique(np.column_stack([sw.column(j) for j in names]), axis=0)) == n

    repeating = [j for j in cand if counts[j] < n]
    if len(repeating) >= 2 and full_grid(repeating):
        return repeating
    for i, a in enumerate(repeating):
        for b in repeating[i + 1 :]:
            if full_grid((a, b)):
                return [a, b]
    monotone = [j for j in cand if counts[j] == n and (np.all(np.diff(sw.column(j)) > 0) or np.all(np.diff(sw.column(j)) < 0))]
    # the varied joint takes evenly spaced values (START:STOP:N); the joints solved for move with
    # it, in order too near the file's configuration, but not in equal steps
    even = [j for j in monotone if _evenly_spaced(sw.column(j))]
    return (even or monotone)[:1]


def _evenly_spaced(v: np.ndarray, *, rtol: float = 1e-9) -> bool:
    """Whether values are ``START + k (STOP - START) / (N - 1)``, to ``rtol`` of their range."""
    span = float(v[-1] - v[0])
    step = span / (len(v) - 1)
    return bool(np.all(np.abs(np.diff(v) - step) <= rtol * abs(span)))


def _grid_axes(sw: _Sweep, x: str | None, y: str | None) -> tuple[str, str]:
    if (x is None) != (y is None):
        raise PlotError("name the joints of both the horizontal and the vertical axis, or of neither")
    if x is None or y is None:
        varied = varied_joints(sw)
        if len(varied) != 2:
            found = f"varies {len(varied)} joint(s) ({', '.join(varied)})" if varied else "is no grid of joints"
            hold = (
                f", and hold the other{'s' if len(varied) > 3 else ''} with --at JOINT=VALUE ({varied[2]}=...)"
                if len(varied) > 2 else ""
            )
            raise AxisChoiceError(
                "--x",
                None,
                f"the sweep {found}: name the joints of the horizontal and the vertical axis (--x, --y){hold}, "
                "or map the workspace instead (--workspace)",
            )
        x, y = varied
    for name in (x, y):
        if name not in sw.joints:
            raise PlotError(f"{name!r} is not a joint of the sweep; choose among {', '.join(sw.joints)}")
    if x == y:
        raise PlotError("the horizontal and the vertical axis name the same joint")
    for name in (x, y):
        if not np.isfinite(sw.column(name)).all():
            raise PlotError(f"the joint {name!r} has no value at some points: it is not a varied joint")
    pairs = np.column_stack([sw.column(x), sw.column(y)])
    if len(np.unique(pairs, axis=0)) != len(pairs):
        others = [j for j in varied_joints(sw) if j not in (x, y)]
        also = f"the sweep also varies {', '.join(others)}; " if others else ""
        hold = f"hold {others[0]} at one of its values (--at {others[0]}=VALUE), or " if others else ""
        raise AxisChoiceError(
            "--at",
            None,
            f"several points share the same ({x}, {y}): {also}a heat map needs one point per cell "
            f"({hold}map the workspace instead)",
        )
    return x, y


def workspace_cells(sw: _Sweep, usable: np.ndarray) -> np.ndarray:
    """The triangles (rows of three point indices) that fill the workspace map of a sweep over
    two joints: each grid cell whose four corners are ``usable`` gives two, so that the map is
    the image of the joint grid's cells, its holes and concave edges kept (empty for a sweep
    that is no grid of two joints)."""
    varied = varied_joints(sw)
    if len(varied) != 2:
        return np.zeros((0, 3), dtype=int)
    xv, yv = sw.column(varied[0]), sw.column(varied[1])
    if not (np.isfinite(xv).all() and np.isfinite(yv).all()):
        return np.zeros((0, 3), dtype=int)
    xs, ys = np.unique(xv), np.unique(yv)
    at = np.full((len(xs), len(ys)), -1)
    at[np.searchsorted(xs, xv), np.searchsorted(ys, yv)] = np.arange(len(xv))
    a, b, c, d = at[:-1, :-1].ravel(), at[1:, :-1].ravel(), at[1:, 1:].ravel(), at[:-1, 1:].ravel()
    corners = np.stack([a, b, c, d], axis=1)
    whole = np.asarray((corners >= 0).all(axis=1))
    whole[whole] = np.asarray(usable)[corners[whole]].all(axis=1)
    cells = corners[whole]
    return np.concatenate([cells[:, [0, 1, 2]], cells[:, [0, 2, 3]]]) if len(cells) else np.zeros((0, 3), dtype=int)


def _workspace_fill(ax, sw: _Sweep, px, py, z, usable, cmap, norm) -> bool:
    """Fill the workspace map between the points (:func:`workspace_cells`), the colour
    interpolated across each cell; gid ``value-fill``. A triangle with a side more than four
    times the median side is left out: a jump of the reference point between two neighbouring
    grid points (across a singularity, or onto another branch) is no area reached. Whether
    anything was filled."""
    from matplotlib.tri import Triangulation

    cells = workspace_cells(sw, usable)
    if len(cells):
        sides = np.stack(
            [np.hypot(px[cells[:, i]] - px[cells[:, j]], py[cells[:, i]] - py[cells[:, j]]) for i, j in ((0, 1), (1, 2), (2, 0))],
            axis=1,
        ).max(axis=1)
        cells = cells[sides <= 4 * np.median(sides)]
    if not len(cells):
        return False
    used = np.unique(cells)
    index = np.full(len(px), -1)
    index[used] = np.arange(len(used))
    tri = Triangulation(px[used], py[used], index[cells])
    ax.tripcolor(tri, z[used], cmap=cmap, norm=norm, shading="gouraud", gid="value-fill", zorder=0.5)
    return True


def _edges(v: np.ndarray) -> np.ndarray:
    """Cell edges around sorted unique centres: midpoints, the ends extended by half a step."""
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


def _sweep_grid(ax, sw: _Sweep, xn: str, yn: str, z, good, status, cmap, norm, special):
    from matplotlib.colors import ListedColormap

    xv, yv = sw.column(xn), sw.column(yn)
    if not (np.isfinite(xv).all() and np.isfinite(yv).all()):
        raise PlotError(f"the joint columns {xn}, {yn} must hold a number at every point")
    xs, ys = np.unique(xv), np.unique(yv)
    ix, iy = np.searchsorted(xs, xv), np.searchsorted(ys, yv)
    Z = np.full((len(ys), len(xs)), np.nan)
    Z[iy[good], ix[good]] = z[good]
    code = np.zeros((len(ys), len(xs)))
    for k, s in enumerate(STATUS_COLORS, start=1):
        m = status == s
        code[iy[m], ix[m]] = k
    xe, ye = _edges(xs), _edges(ys)
    art = ax.pcolormesh(xe, ye, np.ma.masked_invalid(Z), cmap=cmap, norm=norm, shading="flat")
    art.set_gid("value")
    for kind, m in special.items():
        if m.any():
            cells = np.zeros((len(ys), len(xs)))
            cells[iy[m], ix[m]] = 1.0
            ax.pcolormesh(xe, ye, np.ma.masked_equal(cells, 0), cmap=ListedColormap([VALUE_COLORS[kind]]),
                          vmin=0.5, vmax=1.5, shading="flat").set_gid(kind)
    if code.any():
        scm = ListedColormap(list(STATUS_COLORS.values()))
        st = ax.pcolormesh(xe, ye, np.ma.masked_equal(code, 0), cmap=scm, vmin=0.5, vmax=len(STATUS_COLORS) + 0.5,
                           shading="flat")
        st.set_gid("status")
    ax.set_xlim(xe[0], xe[-1])
    ax.set_ylim(ye[0], ye[-1])
    return art


def _sweep_curve(ax, sw: _Sweep, xn: str, z, good, status, value: str, log: bool, special):
    xv = sw.column(xn)
    order = np.argsort(xv, kind="stable")
    xs, zs = xv[order], np.where(good, z, np.nan)[order]
    (art,) = ax.plot(xs, zs, marker="o", ms=3, color="#1f62b4", gid="value")
    marks = [(status == s, color, s) for s, color in STATUS_COLORS.items()]
    marks += [(m, VALUE_COLORS[kind], kind) for kind, m in special.items()]
    for m, color, gid in marks:
        for xbad in xv[m]:
            ax.axvline(xbad, color=color, lw=2.5, alpha=0.8, zorder=0, gid=gid)
    if log:
        ax.set_yscale("log")
    ax.set_ylabel(value)
    ax.grid(True, color="#eeeeee", lw=0.6)
    return art



__all__ = [
    "STATUSES",
    "SWEEP_STATS",
    "SweepFile",
    "axis_label",
    "plot_sweep",
    "read_sweep",
    "sweep_units",
    "varied_joints",
]
