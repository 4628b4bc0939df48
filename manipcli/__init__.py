"""Mobility and manipulability of cooperating robots and closed chains with passive joints."""

from __future__ import annotations

__version__ = "0.1.0"

from .api import analyze, load, load_text, matrices  # noqa: E402
from .errors import AnalysisError, InputError, ManipError  # noqa: E402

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
