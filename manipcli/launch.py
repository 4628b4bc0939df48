"""The ``manip`` entry point, quick to start for the common calls of ``analyze`` and ``validate``.

Loading the command-line parser (typer with its click and rich) takes longer than analysing
a small mechanism. :func:`fast_call` recognises the plain invocations of ``manip analyze``
and ``manip validate`` (files; ``--format``, ``--tol``, ``--directions``, ``--output`` with
valid values) and runs them directly through :mod:`manipcli.commands`; anything else (help,
``--version``, other commands, a value the parser would reject or that this module does not
read exactly as it would) goes to the full parser in :mod:`manipcli.cli`. Both ways call the
same functions, so they print the same and exit with the same code.
"""

from __future__ import annotations

import errno
import os
import sys
from pathlib import Path
from typing import Any

from . import commands

_VALUED = {"--format": "format", "-f": "format", "--tol": "tol", "--output": "output", "-o": "output"}


def fast_call(args: list[str]) -> tuple[str, dict[str, Any]] | None:
    """The command and its parameters, when ``args`` is a plain call of ``analyze`` or
    ``validate`` that the full parser would accept with these same parameters; else ``None``."""
    if not args:
        return None
    command, rest = args[0], args[1:]
    if command == "validate":
        if not rest or any(_is_option(a) for a in rest):
            return None
        return "validate", {"files": list(rest)}
    if command != "analyze":
        return None
    params: dict[str, Any] = {"files": [], "format": "table", "tol": 1e-9, "directions": False, "output": None}
    i = 0
    while i < len(rest):
        arg = rest[i]
        i += 1
        if not _is_option(arg):
            params["files"].append(arg)
            continue
        if arg == "--directions":
            params["directions"] = True
            continue
        name, eq, value = arg.partition("=")
        key = _VALUED.get(name)
        if key is None or (eq and not name.startswith("--")):
            return None  # unknown, or a short option with "=" (which the parser keeps in the value)
        if not eq:
            if i == len(rest):
                return None
            value = rest[i]
            i += 1
        parsed = _value(key, value)
        if parsed is None:
            return None
        params[key] = parsed
    if not params["files"]:
        return None
    return "analyze", params


def _is_option(arg: str) -> bool:
    return arg.startswith("-") and arg != "-"


def _value(key: str, value: str) -> Any:
    """An option's value as the parser would read it, or ``None`` to leave it to the parser."""
    if not value or value.startswith("-"):
        return None
    if key == "format":
        return value if value in commands.FORMATS else None
    if key == "tol":
        try:
            tol = float(value)
        except ValueError:
            return None
        return tol if 0 < tol < 1 else None
    # --output: a path the parser takes as it is (it checks only one that exists and is unreadable)
    if os.path.exists(value) and not os.access(value, os.R_OK):
        return None
    return Path(value)


def main(argv: list[str] | None = None) -> None:
    """Entry point of ``manip``: no traceback reaches the user unless ``MANIP_DEBUG`` is set."""
    args = sys.argv[1:] if argv is None else list(argv)
    call = fast_call(args)
    if call is None:
        from .cli import main as full

        full(args)
        return
    command, params = call
    try:
        if command == "analyze":
            commands.analyze(**params)
        else:
            commands.validate(**params)
    except commands.Exit as exc:
        sys.exit(exc.code)
    except KeyboardInterrupt:
        sys.exit(130)
    except OSError as exc:
        if exc.errno != errno.EPIPE:
            commands.internal_error(exc)
        _quiet_broken_pipe()
    except Exception as exc:
        commands.internal_error(exc)


def _quiet_broken_pipe() -> None:
    """The reader of standard output has gone (``manip analyze f | head``): exit 1 quietly, as
    the full parser does, without a second error when Python flushes the streams at exit."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    sys.exit(1)
