"""The map of a sweep: one scalar over two varied joints, one joint, or the workspace."""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .figure import PlotError, require_matplotlib

if TYPE_CHECKING:  # pragma: no cover - typing only
    from matplotlib.artist import Artist
    from matplotlib.figure import Figure

STATUSES = ("ok", "unreachable", "no_convergence", "other_mode")
SWEEP_STATS = ("min", "max", "isotropy", "volume", "zero", "infinite")

SWEEP_SIZE = (6.0, 4.8)  # inches of `plot_sweep`
STATUS_COLORS = {"unreachable": "#c4c4c4", "no_convergence": "#5a5a5a", "other_mode": "#e8a33d"}
WORKSPACE_STATUS_COLORS = {"unreachable": "#7f7f7f", "no_convergence": "#000000", "other_mode": "#c05000"}


def read_sweep(path: str | os.PathLike[str]) -> list[dict[str, str]]:
    """The rows of a sweep CSV (``manip sweep``) as dictionaries of strings."""
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            rows = list(reader)
            header = reader.fieldnames or []
    except OSError as exc:
        raise PlotError(f"{path}: cannot read the sweep: {exc.strerror or exc}") from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise PlotError(f"{path}: not a CSV file ({exc})") from None
    missing = [c for c in ("point", "status") if c not in header]
    if missing:
        raise PlotError(f"{path}: not a sweep of manip sweep (no {missing[0]!r} column)")
    return rows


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


@dataclass(frozen=True)
class _Sweep:
    columns: list[str]
    joints: list[str]
    status: list[str]
    data: dict[str, np.ndarray]  # every column but status, as numbers (NaN: empty or not a number)
    texts: dict[str, bool]  # whether a column has a non-empty cell that is not a number

    def column(self, name: str) -> np.ndarray:
        return self.data[name]


def _sweep_table(rows_or_path: Any) -> _Sweep:
    if isinstance(rows_or_path, (str, os.PathLike)):
        rows: list[Mapping[str, Any]] = list(read_sweep(rows_or_path))
        where = f"{rows_or_path}: "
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
        c: any(str(r.get(c) or "").strip() and not math.isfinite(_cell(r.get(c))) for r in rows)
        for c in columns
        if c != "status"
    }
    return _Sweep(columns, joints, status, data, texts)


def plot_sweep(
    rows_or_path: str | os.PathLike[str] | Iterable[Mapping[str, Any]],
    *,
    value: str = "kinematic.isotropy",
    x: str | None = None,
    y: str | None = None,
    workspace: bool = False,
    log: bool = False,
    size: tuple[float, float] | None = None,
    title: str | None = None,
    cmap: str = "viridis",
) -> Figure:
    """A heat map of one scalar of a sweep over two varied joints, or over the workspace.

    Parameters
    ----------
    rows_or_path : a sweep CSV file of ``manip sweep``, or its rows as mappings from column name
        to cell (strings as read from the file, or numbers; ``""``, ``None`` or NaN for empty).
    value : the column to show, e.g. ``kinematic.isotropy``, ``active_force.min``,
        ``passive_force.volume``.
    x, y : the joints on the axes (default: the two of :func:`varied_joints`; a sweep of one
        joint is drawn as a curve). Every (x, y) pair must occur once.
    workspace : place each point at the reference point's position ``object.x, object.y``
        instead (failed points with a position are marked, the others counted in a note).
    log : logarithmic colour scale.
    size : figure size in inches (default ``SWEEP_SIZE``).

    Returns
    -------
    matplotlib.figure.Figure: the value is the artist with gid ``value`` (a QuadMesh whose
    masked cells are the points without a value, or a scatter), the non-ok grid points the one
    with gid ``status`` (cell values 1 unreachable, 2 no_convergence).
    """
    mpl = require_matplotlib()
    from matplotlib.colors import LogNorm, Normalize
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    sw = _sweep_table(rows_or_path)
    if value not in sw.data or value in ("point",) or value in sw.joints:
        stats = [c for c in sw.columns if "." in c and c.rsplit(".", 1)[1] in SWEEP_STATS]
        raise PlotError(f"no column {value!r} in the sweep; choose one of: {', '.join(stats) or 'none'}")
    z = sw.column(value)
    if not np.isfinite(z).any() and sw.texts[value]:
        raise PlotError(f"the column {value!r} holds no numbers; choose a scalar such as {value.split('.')[0]}.min")
    status = np.array(sw.status)
    ok = status == "ok"
    good = ok & np.isfinite(z)
    if log:
        good &= z > 0
    norm_cls = LogNorm if log else Normalize
    zmin, zmax = (float(z[good].min()), float(z[good].max())) if good.any() else (1.0, 10.0 if log else 1.0)
    norm = norm_cls(vmin=zmin, vmax=zmax if zmax > zmin else zmin * (1 + 1e-9) + 1e-12)

    with mpl.rc_context({"svg.hashsalt": "manipcli", "font.size": 9}):
        fig = Figure(figsize=size or SWEEP_SIZE, layout="constrained")
        ax = fig.add_subplot(1, 1, 1)
        legend: list[Artist] = []
        counts = {s: int((status == s).sum()) for s in STATUSES}
        if workspace:
            for c in ("object.x", "object.y"):
                if c not in sw.data:
                    raise PlotError(f"the sweep has no {c!r} column: cannot draw the workspace")
            px, py = sw.column("object.x"), sw.column("object.y")
            placed = np.isfinite(px) & np.isfinite(py)
            art = ax.scatter(px[good & placed], py[good & placed], c=z[good & placed], cmap=cmap, norm=norm,
                             s=_marker_size(int((good & placed).sum())), marker="s", linewidths=0)
            art.set_gid("value")
            novalue = ok & ~good & placed
            if novalue.any():
                ax.scatter(px[novalue], py[novalue], facecolors="none", edgecolors="black", s=12, linewidths=0.6)
                legend.append(Patch(facecolor="white", edgecolor="black", label=f"ok, no value ({int(novalue.sum())})"))
            from matplotlib.lines import Line2D

            for s_name, color in WORKSPACE_STATUS_COLORS.items():
                m = (status == s_name) & placed
                if m.any():
                    ax.scatter(px[m], py[m], marker="x", color=color, s=28, linewidths=1.4, gid=f"status:{s_name}")
                    legend.append(Line2D([], [], marker="x", ls="none", color=color, mew=1.4,
                                         label=f"{s_name.replace('_', ' ')} ({int(m.sum())})"))
            counts = dict.fromkeys(STATUSES, 0)  # the legend already lists those drawn
            unplaced = {s: int(((status == s) & ~placed).sum()) for s in STATUS_COLORS}
            note = ", ".join(f"{v} {k.replace('_', ' ')}" for k, v in unplaced.items() if v)
            if note:
                ax.text(0.01, 0.99, f"not shown (no position): {note}", transform=ax.transAxes, va="top",
                        fontsize=7)
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_xlabel("object.x")
            ax.set_ylabel("object.y")
        else:
            varied = varied_joints(sw) if x is None and y is None else []
            if len(varied) == 1:
                art = _sweep_curve(ax, sw, varied[0], z, good, status, value, log)
                ax.set_title(title if title is not None else f"{value}", fontsize=10)
                if any(counts[s] for s in STATUS_COLORS):
                    fig.legend(handles=_status_legend(counts), loc="outside lower center", ncol=3, fontsize=8,
                               frameon=False)
                return fig
            xs_name, ys_name = _grid_axes(sw, x, y)
            art = _sweep_grid(ax, sw, xs_name, ys_name, z, good, status, cmap, norm)
            novalue = ok & ~good
            if novalue.any():
                legend.append(Patch(facecolor="white", edgecolor="black", label=f"ok, no value ({int(novalue.sum())})"))
            ax.set_xlabel(xs_name)
            ax.set_ylabel(ys_name)
        cb = fig.colorbar(art, ax=ax)
        cb.set_label(value)
        legend = _status_legend(counts) + legend
        if legend:
            fig.legend(handles=legend, loc="outside lower center", ncol=3, fontsize=8, frameon=False)
        ax.set_title(title if title is not None else f"{value}", fontsize=10)
    return fig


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
    with a value at every point whose values are all distinct and in order.
    """
    n = len(sw.status)
    cand = [j for j in sw.joints if np.isfinite(sw.column(j)).all() and len(np.unique(sw.column(j))) > 1]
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
    for j in cand:
        v = sw.column(j)
        if counts[j] == n and (np.all(np.diff(v) > 0) or np.all(np.diff(v) < 0)):
            return [j]
    return []


def _grid_axes(sw: _Sweep, x: str | None, y: str | None) -> tuple[str, str]:
    if (x is None) != (y is None):
        raise PlotError("name the joints of both the horizontal and the vertical axis, or of neither")
    if x is None or y is None:
        varied = varied_joints(sw)
        if len(varied) != 2:
            found = f"varies {len(varied)} joint(s) ({', '.join(varied)})" if varied else "is no grid of joints"
            raise PlotError(
                f"the sweep {found}: name the joints of the horizontal and the vertical axis, or map "
                "the workspace instead"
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
        raise PlotError(
            f"several points share the same ({x}, {y}): {also}a heat map needs one point per cell "
            "(map the workspace instead)"
        )
    return x, y


def _edges(v: np.ndarray) -> np.ndarray:
    """Cell edges around sorted unique centres: midpoints, the ends extended by half a step."""
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


def _sweep_grid(ax, sw: _Sweep, xn: str, yn: str, z, good, status, cmap, norm):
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
    if code.any():
        scm = ListedColormap(list(STATUS_COLORS.values()))
        st = ax.pcolormesh(xe, ye, np.ma.masked_equal(code, 0), cmap=scm, vmin=0.5, vmax=len(STATUS_COLORS) + 0.5,
                           shading="flat")
        st.set_gid("status")
    ax.set_xlim(xe[0], xe[-1])
    ax.set_ylim(ye[0], ye[-1])
    return art


def _sweep_curve(ax, sw: _Sweep, xn: str, z, good, status, value: str, log: bool):
    xv = sw.column(xn)
    order = np.argsort(xv, kind="stable")
    xs, zs = xv[order], np.where(good, z, np.nan)[order]
    (art,) = ax.plot(xs, zs, marker="o", ms=3, color="#1f62b4", gid="value")
    for s, color in STATUS_COLORS.items():
        for xbad in xv[status == s]:
            ax.axvline(xbad, color=color, lw=2.5, alpha=0.8, zorder=0)
    if log:
        ax.set_yscale("log")
    ax.set_xlabel(xn)
    ax.set_ylabel(value)
    ax.grid(True, color="#eeeeee", lw=0.6)
    return art



__all__ = [
    "STATUSES",
    "SWEEP_STATS",
    "plot_sweep",
    "read_sweep",
    "varied_joints",
]
