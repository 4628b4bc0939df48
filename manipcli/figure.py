"""matplotlib access and image output shared by the pictures: the optional import, sizes, saving."""

# matplotlib is an optional dependency (the extra ``plot``); it is imported inside the functions
# that draw, never at module import. Figures are built with the object-oriented
# :class:`matplotlib.figure.Figure` API, without pyplot, so nothing here selects or needs a GUI
# backend: saving a figure renders it with Agg (PNG), or matplotlib's SVG and PDF backends.

from __future__ import annotations

import importlib.metadata
import json
import os
import re
import shlex
import sys
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any
from urllib.parse import unquote, urlparse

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


def install_hint(
    *, dist: importlib.metadata.Distribution | None = None, package: Path | None = None, python: str | None = None
) -> str:
    """The shell command that installs matplotlib for the manipcli that is running, as it was installed.

    The distribution's ``direct_url.json`` (PEP 610) tells how: from a package index (no such
    file), from a local directory (``dir_info``, editable or not), or from a VCS URL or an
    archive. The command installs the extra ``plot`` the same way (``pip install -e
    'CHECKOUT[plot]'``, ``pip install 'CHECKOUT[plot]'``, ``pip install 'manipcli[plot]'``), or
    matplotlib alone where that cannot be repeated (a VCS URL or an archive, a checkout that is
    gone, a manipcli that runs from a source tree other than the one installed, or none
    installed). It always runs ``python -m pip`` of the running interpreter (``uv pip install
    --python`` when uv installed manipcli, as its environments have no pip), so that it installs
    where manipcli runs.

    Parameters
    ----------
    dist : the installed distribution (default: the one named ``manipcli``, if any).
    package : the directory of the imported package (default: this package's).
    python : the interpreter (default: ``sys.executable``).
    """
    python = python or sys.executable or "python3"
    package = (package or Path(__file__).parent).resolve()
    if dist is None:
        # the installed one first: run from a checkout, its own build metadata (manipcli.egg-info,
        # left by `pip install .`) is found too, and it says nothing of how manipcli was installed
        found = list(importlib.metadata.distributions(name="manipcli"))
        dist = next((d for d in found if _direct_url(d) is not None), found[0] if found else None)
    requirement = "matplotlib"
    installer = "pip"
    target: list[str] | None = None  # what installs the extra; None: matplotlib alone
    if dist is not None:
        requirement = _extra_requirement(dist) or requirement
        installer = (dist.read_text("INSTALLER") or "pip").strip() or "pip"
        where = _direct_url(dist)
        if where is None:  # from a package index
            if _same_file(Path(str(dist.locate_file(f"{package.name}/__init__.py"))), package / "__init__.py"):
                target = [f"{dist.metadata['Name'] or 'manipcli'}[{EXTRA}]"]
        elif "dir_info" in where:
            checkout = _local_path(str(where.get("url", "")))
            editable = bool(where["dir_info"].get("editable")) if isinstance(where["dir_info"], dict) else False
            if checkout is not None and (checkout / "pyproject.toml").is_file():
                if editable and package.is_relative_to(checkout.resolve()):
                    target = ["-e", f"{checkout}[{EXTRA}]"]
                elif not editable and _same_file(
                    Path(str(dist.locate_file(f"{package.name}/__init__.py"))), package / "__init__.py"
                ):
                    target = [f"{checkout}[{EXTRA}]"]
    words = target if target is not None else [requirement]
    if installer == "uv":
        command = ["uv", "pip", "install", "--python", python, *words]
    else:
        command = [python, "-m", "pip", "install", *words]
    return shlex.join(command)


def _extra_requirement(dist: importlib.metadata.Distribution) -> str | None:
    """matplotlib's requirement in the extra ``plot`` (``matplotlib>=3.7``), if declared."""
    for line in dist.requires or []:
        spec, _, marker = line.partition(";")
        if re.match(r"matplotlib\b", spec.strip(), re.I) and re.search(rf"extra\s*==\s*['\"]{EXTRA}['\"]", marker):
            return spec.strip().replace(" ", "")
    return None


def _direct_url(dist: importlib.metadata.Distribution) -> dict[str, Any] | None:
    """The distribution's PEP 610 ``direct_url.json``, or ``None`` (installed from an index)."""
    text = dist.read_text("direct_url.json")
    if not text:
        return None
    try:
        data = json.loads(text)
    except ValueError:
        return {}
    return data if isinstance(data, dict) else {}


def _local_path(url: str) -> Path | None:
    """The directory of a ``file://`` URL, or ``None`` for any other URL."""
    parsed = urlparse(url)
    if parsed.scheme != "file":
        return None
    return Path(unquote(parsed.path))


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.exists() and a.samefile(b)
    except OSError:
        return False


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
