"""Mobility and manipulability of cooperating robots and closed chains with passive joints."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

__all__ = [
    "AnalysisError",
    "InputError",
    "ManipError",
    "__version__",
    "analyze",
    "load",
    "load_text",
    "matrices",
]

# The public names are imported on first use, so that ``import manipcli.errors`` (or the
# command line, which needs only part of the package) does not pay for all of it.
_HOME = {
    "analyze": "api",
    "load": "api",
    "load_text": "api",
    "matrices": "api",
    "AnalysisError": "errors",
    "InputError": "errors",
    "ManipError": "errors",
}

if TYPE_CHECKING:  # pragma: no cover
    from .api import analyze, load, load_text, matrices
    from .errors import AnalysisError, InputError, ManipError


def __getattr__(name: str) -> Any:
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module 'manipcli' has no attribute {name!r}")
    from importlib import import_module

    value = getattr(import_module(f".{home}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
