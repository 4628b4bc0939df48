"""The atlas of a design sweep: a global index over two design parameters (after Liu, Wang
and Pritschow, Mech. Mach. Theory 41(2), 2006, for the five-bar)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .design import DesignTable
from .figure import PlotError, require_matplotlib

if TYPE_CHECKING:  # pragma: no cover - typing only
    from matplotlib.figure import Figure

DESIGN_SIZE = (6.0, 4.8)
TITLES = {"gci": "global conditioning index", "workspace": "workspace", "good_fraction": "good-conditioned fraction"}


def plot_design(table: DesignTable, value: str = "gci", x: str | None = None, y: str | None = None, name: str | None = None) -> Figure:
    """A map of ``value`` over the design parameters ``x`` and ``y`` (default the first two),
    every other parameter taking one value; the best design (the largest value) marked.
    :class:`~manipcli.figure.PlotError` for a choice that does not make a map."""
    require_matplotlib()
    from matplotlib.figure import Figure

    if len(table.params) < 2:
        raise PlotError(f"an atlas needs two design parameters; the file has {len(table.params)}")
    x = x or table.params[0]
    y = y or next(p for p in table.params if p != x)
    for flag, p in (("--x", x), ("--y", y)):
        if p not in table.params:
            raise PlotError(f"{flag} {p}: no such design parameter (parameters: {', '.join(table.params)})")
    if x == y:
        raise PlotError("--x and --y name the same parameter")
    if not table.rows or value not in table.rows[0]:
        raise PlotError(f"--value {value}: no such column (columns: {', '.join(table.rows[0]) if table.rows else 'none'})")
    for p in table.params:
        if p not in (x, y) and len({r[p] for r in table.rows}) > 1:
            raise PlotError(f"the parameter {p} takes more than one value: an atlas is over two parameters")
    xs = np.unique([r[x] for r in table.rows])
    ys = np.unique([r[y] for r in table.rows])
    Z = np.full((len(ys), len(xs)), np.nan)
    for r in table.rows:
        Z[np.searchsorted(ys, r[y]), np.searchsorted(xs, r[x])] = r[value]
    fig = Figure(figsize=DESIGN_SIZE, layout="constrained")
    ax = fig.add_subplot()
    shown = np.ma.masked_invalid(Z)
    mesh = ax.pcolormesh(xs, ys, shown, shading="nearest", cmap="viridis")
    if len(xs) > 2 and len(ys) > 2 and np.isfinite(Z).sum() > 4:
        ax.contour(xs, ys, shown, colors="white", linewidths=0.6, levels=8)
    fig.colorbar(mesh, ax=ax, label=TITLES.get(value, value))
    if np.isfinite(Z).any():
        j, i = np.unravel_index(np.nanargmax(Z), Z.shape)
        ax.plot([xs[i]], [ys[j]], marker="*", color="#d81b60", markersize=14, linestyle="none",
                label=f"best: {x} = {xs[i]:.4g}, {y} = {ys[j]:.4g} ({Z[j, i]:.4g})")
        ax.legend(loc="upper right", fontsize="small")
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    title = TITLES.get(value, value)
    ax.set_title(f"{name}: {title}" if name else title)
    if not math.isfinite(float(np.nanmax(Z))) if np.isfinite(Z).any() else False:
        ax.text(0.02, 0.02, "some values infinite", transform=ax.transAxes)
    return fig
