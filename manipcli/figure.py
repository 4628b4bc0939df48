"""matplotlib access and image output shared by the pictures: the optional import, sizes, saving."""

# matplotlib is an optional dependency (the extra ``plot``); it is imported inside the functions
# that draw, never at module import. Figures are built with the object-oriented
# :class:`matplotlib.figure.Figure` API, without pyplot, so nothing here selects or needs a GUI
# backend: saving a figure renders it with Agg (PNG), or matplotlib's SVG and PDF backends.

from __future__ import annotations

import os
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any

from . import extras
from .errors import ManipError
from .output import open_output

if TYPE_CHECKING:  # pragma: no cover - typing only
    from matplotlib.figure import Figure

EXTRA = "plot"  # the optional dependencies of the pictures (pyproject.toml)
FORMATS = ("png", "svg", "pdf")
DEFAULT_DPI = 150
MAX_SIZE = 100.0  # inches, the largest width or height of a figure


class PlotError(ManipError):
    """A picture cannot be drawn as asked (missing matplotlib, a wrong option or sweep file)."""


def require_matplotlib() -> ModuleType:
    """The matplotlib module, or :class:`PlotError` with :func:`install_hint` when it is missing."""
    try:
        import matplotlib
        import matplotlib.figure  # noqa: F401
    except ImportError:
        raise PlotError(f"matplotlib is not installed: {install_hint()}") from None
    return matplotlib


def install_hint(**where: Any) -> str:
    """The shell command that installs matplotlib (the extra ``plot``) for the manipcli that is
    running, as it was installed (:func:`manipcli.extras.install_hint`, which takes ``where``)."""
    return extras.install_hint(EXTRA, "matplotlib", **where)


def parse_size(text: str | None) -> tuple[float, float] | None:
    """A figure size ``W,H`` or ``WxH`` in inches (each in (0, 100]); ``None`` stays ``None``.

    Raises :class:`ValueError` with a message when ``text`` is not two such numbers.
    """
    if text is None:
        return None
    parts = text.lower().replace("x", ",").split(",")
    try:
        w, h = (float(v) for v in parts)
    except ValueError:
        raise ValueError(f"expected WIDTH,HEIGHT in inches, got {text!r}") from None
    if not (0 < w <= MAX_SIZE and 0 < h <= MAX_SIZE):
        raise ValueError(f"width and height must be between 0 and {MAX_SIZE:g} inches")
    return w, h


def image_format(path: str | os.PathLike[str]) -> str:
    """The image format named by a file's suffix (``png``, ``svg`` or ``pdf``)."""
    fmt = Path(path).suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise PlotError(f"{path}: unknown image format {fmt!r}: the name must end in .png, .svg or .pdf")
    return fmt


_METADATA: dict[str, dict[str, str | None]] = {
    "png": {"Software": None},
    "svg": {"Date": None, "Creator": None},
    "pdf": {"CreationDate": None, "ModDate": None, "Producer": None, "Creator": None},
}


def save_figure(fig: Figure, path: str | os.PathLike[str], *, dpi: float = DEFAULT_DPI) -> Path:
    """Write a figure through :func:`~manipcli.output.open_output`, format from the suffix.

    The target is replaced whole, or left untouched when writing fails
    (:class:`~manipcli.errors.OutputError`). The PNG is ``figsize * dpi`` pixels; SVG and PDF
    carry no date, so that the same picture gives the same bytes (for a given matplotlib
    version). Returns the path written.
    """
    mpl = require_matplotlib()
    fmt = image_format(path)
    with open_output(path, binary=True) as fh, mpl.rc_context({"svg.hashsalt": "manipcli"}):
        fig.savefig(fh, format=fmt, dpi=dpi, metadata=_METADATA[fmt])
    return Path(path).resolve()


__all__ = [
    "DEFAULT_DPI",
    "EXTRA",
    "FORMATS",
    "PlotError",
    "image_format",
    "install_hint",
    "parse_size",
    "require_matplotlib",
    "save_figure",
]
