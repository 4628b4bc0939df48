"""The Python API: load a mechanism, analyse it, get a :class:`~manipcli.result.Result`."""

from __future__ import annotations

import os
from typing import Any

from .analysis import DEFAULT_TOL, analyze_assembly
from .assembly import Assembly, assemble
from .loader import Loaded, load_data, load_file, load_text
from .result import Result


def load(source: str | os.PathLike[str] | dict[str, Any]) -> Loaded:
    """A validated mechanism from a file path (``-``: standard input) or a dict.

    Raises :class:`~manipcli.errors.InputError` listing every problem found, each with its
    file, line and column.
    """
    if isinstance(source, dict):
        return load_data(source)
    return load_file(os.fspath(source))


def matrices(source: str | os.PathLike[str] | dict[str, Any] | Loaded) -> Assembly:
    """The assembled ``J~, G~, H, J, G`` (with ``J_a``, ``J_p``) of a mechanism."""
    loaded = source if isinstance(source, Loaded) else load(source)
    return assemble(loaded.kinematics)


def analyze(
    source: str | os.PathLike[str] | dict[str, Any] | Loaded, *, tol: float = DEFAULT_TOL
) -> Result:
    """Analyse a mechanism (a path, a dict, or what :func:`load` returned).

    Examples
    --------
    >>> r = analyze("specs/fivebar_a.yaml")
    >>> [round(v, 1) for v in r["kinematic"].eigenvalues]
    [13.4, 0.6]
    """
    loaded = source if isinstance(source, Loaded) else load(source)
    mech = loaded.mechanism
    asm = assemble(loaded.kinematics)
    an = analyze_assembly(asm, mech.weight_matrices(), tol=tol)
    return Result(mech, loaded.file, loaded.kinematics, asm, an)


__all__ = ["analyze", "load", "load_text", "matrices"]
