"""How to install an extra (optional dependencies, such as ``plot`` or ``urdf``) for the manipcli that runs."""

from __future__ import annotations

import importlib.metadata
import json
import re
import shlex
import sys
from pathlib import Path
from typing import Any
from urllib.parse import unquote, urlparse


def install_hint(
    extra: str,
    requirement: str,
    *,
    dist: importlib.metadata.Distribution | None = None,
    package: Path | None = None,
    python: str | None = None,
) -> str:
    """The shell command that installs the optional dependencies ``extra`` (of which
    ``requirement`` is the main package, such as ``matplotlib`` of ``plot``) for the manipcli that
    is running, as it was installed.

    The distribution's ``direct_url.json`` (PEP 610) tells how: from a package index (no such
    file), from a local directory (``dir_info``, editable or not), or from a VCS URL or an
    archive. The command installs the extra the same way (``pip install -e
    'CHECKOUT[plot]'``, ``pip install 'CHECKOUT[plot]'``, ``pip install 'manipcli[plot]'``), or
    the requirement alone where that cannot be repeated (a VCS URL or an archive, a checkout that is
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
    installer = "pip"
    target: list[str] | None = None  # what installs the extra; None: the requirement alone
    if dist is not None:
        requirement = _extra_requirement(dist, extra, requirement) or requirement
        installer = (dist.read_text("INSTALLER") or "pip").strip() or "pip"
        where = _direct_url(dist)
        if where is None:  # from a package index
            if _same_file(Path(str(dist.locate_file(f"{package.name}/__init__.py"))), package / "__init__.py"):
                target = [f"{dist.metadata['Name'] or 'manipcli'}[{extra}]"]
        elif "dir_info" in where:
            checkout = _local_path(str(where.get("url", "")))
            editable = bool(where["dir_info"].get("editable")) if isinstance(where["dir_info"], dict) else False
            if checkout is not None and (checkout / "pyproject.toml").is_file():
                if editable and package.is_relative_to(checkout.resolve()):
                    target = ["-e", f"{checkout}[{extra}]"]
                elif not editable and _same_file(
                    Path(str(dist.locate_file(f"{package.name}/__init__.py"))), package / "__init__.py"
                ):
                    target = [f"{checkout}[{extra}]"]
    words = target if target is not None else [requirement]
    if installer == "uv":
        command = ["uv", "pip", "install", "--python", python, *words]
    else:
        command = [python, "-m", "pip", "install", *words]
    return shlex.join(command)


def _extra_requirement(dist: importlib.metadata.Distribution, extra: str, name: str) -> str | None:
    """The requirement on ``name`` in the extra (``matplotlib>=3.7`` in ``plot``), if declared."""
    for line in dist.requires or []:
        spec, _, marker = line.partition(";")
        if re.match(rf"{re.escape(name)}\b", spec.strip(), re.I) and re.search(rf"extra\s*==\s*['\"]{re.escape(extra)}['\"]", marker):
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
