"""The ``manip plot`` and ``manip plot-sweep`` commands (matplotlib is imported only when they run)."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from .analysis import INDEX_NAMES
from .errors import ManipError

IMAGE_SUFFIXES = (".png", ".svg", ".pdf")


class Part(StrEnum):
    translation = "translation"
    rotation = "rotation"


def _image_path(output: Path) -> Path:
    if output.suffix.lower() not in IMAGE_SUFFIXES:
        raise typer.BadParameter("the file name must end in .png, .svg or .pdf", param_hint="--output")
    return output


def _size(text: str | None) -> tuple[float, float] | None:
    """``W,H`` or ``WxH`` in inches."""
    if text is None:
        return None
    parts = text.lower().replace("x", ",").split(",")
    try:
        w, h = (float(v) for v in parts)
    except ValueError:
        raise typer.BadParameter(f"expected WIDTH,HEIGHT in inches, got {text!r}", param_hint="--size") from None
    if not (0 < w <= 100 and 0 < h <= 100):
        raise typer.BadParameter("width and height must be between 0 and 100 inches", param_hint="--size")
    return w, h


def _ellipses(values: list[str] | None) -> tuple[str, ...]:
    from .plot import DEFAULT_ELLIPSES

    if not values:
        return DEFAULT_ELLIPSES
    names: list[str] = []
    for value in values:
        for name in filter(None, (v.strip() for v in value.split(","))):
            if name == "all":
                names += INDEX_NAMES
            elif name == "none":
                continue
            elif name in INDEX_NAMES:
                names.append(name)
            else:
                choices = ", ".join((*INDEX_NAMES, "all", "none"))
                raise typer.BadParameter(f"unknown index {name!r}; choose among {choices}", param_hint="--ellipse")
    return tuple(dict.fromkeys(names))


def _scales(values: list[str] | None) -> float | dict[str, float] | None:
    """``--scale 0.5`` (every index) and/or ``--scale kinematic=0.2`` (one index)."""
    if not values:
        return None
    common: float | None = None
    per: dict[str, float] = {}
    for value in values:
        name, _, number = value.rpartition("=")
        try:
            x = float(number)
        except ValueError:
            raise typer.BadParameter(f"expected a number or INDEX=NUMBER, got {value!r}", param_hint="--scale") from None
        if not x > 0 or x == float("inf"):
            raise typer.BadParameter(f"a scale must be a positive number, got {value!r}", param_hint="--scale")
        if not name:
            common = x
        elif name in INDEX_NAMES:
            per[name] = x
        else:
            raise typer.BadParameter(
                f"unknown index {name!r}; choose among {', '.join(INDEX_NAMES)}", param_hint="--scale"
            )
    if common is None:
        return per
    return {name: per.get(name, common) for name in INDEX_NAMES}


def _need_matplotlib() -> None:
    from .plot import PlotError, require_matplotlib

    try:
        require_matplotlib()
    except PlotError as exc:
        typer.echo(f"manip: error: {exc}", err=True)
        raise typer.Exit(1) from None


def plot(
    files: Annotated[list[str], typer.Argument(metavar="FILE...", help="Mechanism files, drawn side by side.")],
    output: Annotated[
        Path, typer.Option("--output", "-o", help="Image to write: .png, .svg or .pdf.", show_default=False)
    ],
    ellipse: Annotated[
        list[str] | None,
        typer.Option(
            "--ellipse",
            "-e",
            help="Index to draw (repeat or comma-separate): "
            + ", ".join(INDEX_NAMES)
            + ", all, none. (default: kinematic, active_force, passive_force)",
            show_default=False,
        ),
    ] = None,
    scale: Annotated[
        list[str] | None,
        typer.Option(
            help="Length units per unit of twist or wrench: NUMBER for every ellipse, or INDEX=NUMBER "
            "(repeatable). (default: a round number per index, shared by all panels)",
            show_default=False,
        ),
    ] = None,
    part: Annotated[
        Part, typer.Option(help="Components drawn of a spatial twist or wrench (planar: translation).")
    ] = Part.translation,
    size: Annotated[
        str | None, typer.Option(help="Figure size WIDTH,HEIGHT in inches. (default: 4.5,4.8 per panel)", show_default=False)
    ] = None,
    dpi: Annotated[float, typer.Option(help="Pixels per inch of a PNG.")] = 150.0,
    labels: Annotated[bool, typer.Option("--labels/--no-labels", help="Write joint names and p.")] = True,
    axes: Annotated[
        bool, typer.Option("--axes/--no-axes", help="Draw the projected principal vectors as diameters.")
    ] = True,
    info: Annotated[bool, typer.Option("--info/--no-info", help="Write the eigenvalues in each panel.")] = True,
    tol: Annotated[float, typer.Option(help="Relative tolerance of the rank decisions.")] = 1e-9,
) -> None:
    """Draw planar or spatial mechanisms with their manipulability ellipses, side by side on shared scales."""
    output = _image_path(output)
    figsize = _size(size)
    names = _ellipses(ellipse)
    scales = _scales(scale)
    if not 1 <= dpi <= 2000:
        raise typer.BadParameter("must be between 1 and 2000", param_hint="--dpi")
    if not 0 < tol < 1:
        raise typer.BadParameter("must be a number between 0 and 1", param_hint="--tol")
    _need_matplotlib()
    from .cli import analyze_all
    from .plot import plot_mechanisms, save_figure

    results = analyze_all(files, tol)
    try:
        fig = plot_mechanisms(
            results, ellipses=names, scale=scales, part=part.value, labels=labels, semi_axes=axes, info=info,
            size=figsize,
        )
        save_figure(fig, output, dpi=dpi)
    except ManipError as exc:
        typer.echo(f"manip: error: {exc}", err=True)
        raise typer.Exit(1) from None


def plot_sweep(
    sweep: Annotated[Path, typer.Argument(metavar="SWEEP.csv", help="The CSV written by manip sweep.")],
    output: Annotated[
        Path, typer.Option("--output", "-o", help="Image to write: .png, .svg or .pdf.", show_default=False)
    ],
    value: Annotated[
        str, typer.Option(help="Column to map: INDEX.STAT, STAT one of min, max, isotropy, volume.")
    ] = "kinematic.isotropy",
    x: Annotated[str | None, typer.Option("--x", help="Varied joint on the horizontal axis.")] = None,
    y: Annotated[str | None, typer.Option("--y", help="Varied joint on the vertical axis.")] = None,
    workspace: Annotated[
        bool, typer.Option("--workspace", help="Place points at the reference point (object.x, object.y).")
    ] = False,
    log: Annotated[bool, typer.Option("--log", help="Logarithmic colour scale.")] = False,
    title: Annotated[str | None, typer.Option(help="Title. (default: the value)", show_default=False)] = None,
    size: Annotated[
        str | None, typer.Option(help="Figure size WIDTH,HEIGHT in inches. (default: 6,4.8)", show_default=False)
    ] = None,
    dpi: Annotated[float, typer.Option(help="Pixels per inch of a PNG.")] = 150.0,
) -> None:
    """Heat map of one scalar of a sweep over two varied joints or the workspace; unreachable points in grey."""
    output = _image_path(output)
    figsize = _size(size)
    if workspace and (x is not None or y is not None):
        raise typer.BadParameter("--workspace places points by position; it takes no --x or --y", param_hint="--workspace")
    if not 1 <= dpi <= 2000:
        raise typer.BadParameter("must be between 1 and 2000", param_hint="--dpi")
    _need_matplotlib()
    from .plot import plot_sweep as draw
    from .plot import save_figure

    try:
        fig = draw(sweep, value=value, x=x, y=y, workspace=workspace, log=log, size=figsize, title=title)
        save_figure(fig, output, dpi=dpi)
    except ManipError as exc:
        typer.echo(f"{sweep}: error: {str(exc).removeprefix(f'{sweep}: ')}", err=True)
        raise typer.Exit(1) from None


def register(app: typer.Typer) -> None:
    """Add ``plot`` and ``plot-sweep`` to the ``manip`` application."""
    app.command("plot")(plot)
    app.command("plot-sweep")(plot_sweep)
