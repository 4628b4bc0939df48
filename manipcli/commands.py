"""The work of ``manip analyze`` and ``manip validate``, and the output helpers of every command.

Nothing here imports the command-line parser, so that :mod:`manipcli.launch` can run the
common invocations of these two commands without it; :mod:`manipcli.cli` parses everything
else and calls the same functions, so both ways give the same output and exit code.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from .errors import InputError, ManipError

FORMATS = ("table", "json", "jsonl")


class Exit(Exception):
    """Leave the command with this exit code (its messages are already printed)."""

    def __init__(self, code: int):
        super().__init__(code)
        self.code = code


def echo(text: str, err: bool = False) -> None:
    """Print one line to standard output (or error) and flush it."""
    stream = sys.stderr if err else sys.stdout
    stream.write(text + "\n")
    stream.flush()


def shown(file: str) -> str:
    """How a file argument is named in messages (``-`` is standard input)."""
    return "<stdin>" if file == "-" else file


def report(exc: ManipError, file: str) -> None:
    """Print an error to standard error as ``file:line:col: message`` lines."""
    if isinstance(exc, InputError):
        for problem in exc.problems:
            echo(problem.format(), err=True)
    else:
        echo(f"{file}: error: {exc}", err=True)


def warn(file: str, message: str) -> None:
    echo(f"{file}: warning: {message}", err=True)


def umask_mode() -> int:
    """The mode a new file gets from the umask (a temporary file is created 0600)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def cannot_write(output: Path, exc: OSError) -> None:
    """Exit 1 with ``OUT: error: cannot write ...`` (a missing directory, no permission, ...)."""
    echo(f"{output}: error: cannot write the output: {exc.strerror or exc}", err=True)
    raise Exit(1)


def write_output(text: str, output: Path | None) -> None:
    """Write to standard output, or atomically to ``output`` (a temporary file, then a rename);
    an output that cannot be written exits 1 with a message, leaving nothing behind."""
    if output is None:
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    import tempfile

    target = output.resolve()
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
    except OSError as exc:
        cannot_write(output, exc)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.chmod(tmp, umask_mode())
        os.replace(tmp, target)
    except BaseException as exc:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            cannot_write(output, exc)
        raise


def analyze_all(files: list[str], tol: float) -> list:
    """Analyse every file, reporting each one's problems and warnings on standard error; exit 1
    (after all files) if any failed, so that nothing is written for a partial batch."""
    from .api import analyze
    from .loader import load_file

    results = []
    failed = False
    for file in files:
        try:
            result = analyze(load_file(file, records=True), tol=tol)
        except ManipError as exc:
            report(exc, shown(file))
            failed = True
            continue
        for message in result.warnings:
            warn(result.file, message)
        results.append(result)
    if failed:
        raise Exit(1)
    return results


def analyze(files: list[str], format: str, tol: float, directions: bool, output: Path | None) -> None:
    """``manip analyze``: the tables (``table``) or the JSON (``json``, ``jsonl``) of each file."""
    if format not in FORMATS:
        raise ValueError(f"unknown format {format!r}")
    results = analyze_all(files, tol)
    if format == "table":
        from .render import output_width, render_tables

        width = output_width(to_file=output is not None)
        write_output("".join(render_tables(r, width) for r in results), output)
        return
    from .result import dumps

    if format == "jsonl":
        text = "".join(dumps(r.to_dict(directions), indent=None) + "\n" for r in results)
    elif len(results) == 1:
        text = dumps(results[0].to_dict(directions)) + "\n"
    else:
        text = dumps([r.to_dict(directions) for r in results]) + "\n"
    write_output(text, output)


def validate(files: list[str]) -> None:
    """``manip validate``: nothing but the problems of each file; exit 1 if any has one."""
    from .loader import load_file

    failed = False
    for file in files:
        try:
            load_file(file, records=True)
        except ManipError as exc:
            report(exc, shown(file))
            failed = True
    if failed:
        raise Exit(1)


def internal_error(exc: Exception) -> None:
    """Exit 1 with one line for an exception that is a bug (re-raised when ``MANIP_DEBUG`` is set)."""
    if os.environ.get("MANIP_DEBUG"):
        raise exc
    echo(
        f"manip: internal error: {type(exc).__name__}: {exc} (this is a bug; set MANIP_DEBUG=1 to see where)",
        err=True,
    )
    sys.exit(1)
