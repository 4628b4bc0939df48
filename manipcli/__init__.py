"""Mobility and manipulability of cooperating robots and closed chains with passive joints."""

import typing as _typing

__version__ = "0.1.0"

__all__ = [
    "AnalysisError",
    "Configuration",
    "InputError",
    "ManipError",
    "Mechanism",
    "SweepResult",
    "__version__",
    "analyze",
    "analyze_matrices",
    "load",
    "load_text",
    "matrices",
    "sweep_grid",
]

# The public names are imported on first use, so that ``import manipcli.errors`` (or the
# command line, which needs only part of the package) does not pay for all of it. The sweep of
# the Python API is ``sweep_grid``: ``manipcli.sweep`` is the module of ``manip sweep``.
_HOME = {
    "analyze": "api",
    "analyze_matrices": "api",
    "load": "api",
    "load_text": "api",
    "matrices": "api",
    "sweep_grid": "api",
    "Configuration": "api",
    "SweepResult": "api",
    "Mechanism": "model",
    "AnalysisError": "errors",
    "InputError": "errors",
    "ManipError": "errors",
}

if _typing.TYPE_CHECKING:  # pragma: no cover
    from .api import (
        Configuration,
        SweepResult,
        analyze,
        analyze_matrices,
        load,
        load_text,
        matrices,
        sweep_grid,
    )
    from .errors import AnalysisError, InputError, ManipError
    from .model import Mechanism


def __getattr__(name: str) -> object:
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module 'manipcli' has no attribute {name!r}")
    from importlib import import_module

    value = getattr(import_module(f".{home}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """The public names, the submodules imported so far and the module's own attributes."""
    shown = {n for n in globals() if not n.startswith("_") or (n.startswith("__") and n.endswith("__"))}
    return sorted(shown | set(__all__))
