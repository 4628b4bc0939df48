"""Writing a result: to standard output, to a device or pipe as it is, or to a file replaced whole.

Every command that writes (``analyze``, ``matrices``, ``schema``, ``sweep``, ``plot``) goes
through :func:`open_output`:

- ``None`` or ``-``: standard output;
- a path that exists and is not a regular file (``/dev/null``, a FIFO, ``/dev/stdout``, a
  terminal): opened and written as it is, never replaced;
- otherwise a regular file, new or existing: the output is written to a temporary file beside
  it, named ``.manip-tmp-*`` so that a leftover of a killed run is recognisable, and renamed onto
  the target only when everything was written. An existing file keeps its permission bits; a
  new one gets those of the umask. A symbolic link is followed, and its target replaced.

Any failure to write (a missing or read-only directory, a full disk, a directory as target, a
symbolic link loop) is an :class:`~manipcli.errors.OutputError`, and nothing is left behind.
"""

from __future__ import annotations

import contextlib
import os
import stat
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from .errors import OutputError

TEMP_PREFIX = ".manip-tmp-"
"""Prefix of the temporary files written beside an output before it is renamed."""


def umask_mode() -> int:
    """The permission bits a new file gets from the umask."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _reason(exc: BaseException) -> str:
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror
    return str(exc) or type(exc).__name__


def _failure(shown: str, exc: BaseException) -> OutputError:
    return OutputError(shown, f"cannot write the output: {_reason(exc)}")


def _stdout(binary: bool) -> IO[Any]:
    stream = sys.stdout
    if stream is None:  # standard output was closed (``manip ... >&-``)
        raise OutputError("<stdout>", "cannot write the output: standard output is closed")
    return stream.buffer if binary else stream


@contextlib.contextmanager
def open_output(path: str | os.PathLike[str] | None, *, binary: bool = False) -> Iterator[IO[Any]]:
    """A stream to write one output to, committed when the ``with`` block ends without error.

    Raises :class:`~manipcli.errors.OutputError` when the output cannot be written; an
    exception inside the block leaves an existing target untouched and removes the temporary
    file.
    """
    if path is None or os.fspath(path) == "-":
        stream = _stdout(binary)
        yield stream
        try:
            stream.flush()
        except OSError as exc:
            if isinstance(exc, BrokenPipeError):
                raise
            raise _failure("<stdout>", exc) from None
        return
    shown = os.fspath(path)
    try:
        info = os.stat(shown)  # follows symbolic links (``/dev/stdout`` to a pipe)
    except FileNotFoundError:
        info = None
    except OSError as exc:  # a symbolic link loop, a name too long, no permission
        raise _failure(shown, exc) from None
    if info is not None and stat.S_ISDIR(info.st_mode):
        raise OutputError(shown, "cannot write the output: it is a directory")
    if info is not None and not stat.S_ISREG(info.st_mode):
        yield from _direct(shown, binary)
        return
    yield from _replace(shown, binary, None if info is None else stat.S_IMODE(info.st_mode))


def _direct(shown: str, binary: bool) -> Iterator[IO[Any]]:
    """Write to a device, FIFO or other special file as it is."""
    try:
        fh: IO[Any] = open(shown, "wb") if binary else open(shown, "w", encoding="utf-8", newline="")  # noqa: SIM115
    except OSError as exc:
        raise _failure(shown, exc) from None
    try:
        yield fh
        fh.flush()
    except OSError as exc:
        with contextlib.suppress(OSError):
            fh.close()
        raise _failure(shown, exc) from None
    except BaseException:
        with contextlib.suppress(OSError):
            fh.close()
        raise
    try:
        fh.close()
    except OSError as exc:
        raise _failure(shown, exc) from None


def _replace(shown: str, binary: bool, mode: int | None) -> Iterator[IO[Any]]:
    """Write a temporary file beside the target, then rename it onto the target."""
    try:
        target = Path(shown).resolve()
        fd, tmp = tempfile.mkstemp(prefix=TEMP_PREFIX, dir=target.parent)
    except (OSError, RuntimeError) as exc:  # RuntimeError: a symbolic link loop
        raise _failure(shown, exc) from None
    committed = False
    try:
        kwargs: dict[str, Any] = {} if binary else {"encoding": "utf-8", "newline": ""}
        with os.fdopen(fd, "wb" if binary else "w", **kwargs) as fh:
            yield fh
        os.chmod(tmp, umask_mode() if mode is None else mode)
        os.replace(tmp, target)
        committed = True
    except OSError as exc:
        raise _failure(shown, exc) from None
    finally:
        if not committed:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


def write_output(text: str, path: str | os.PathLike[str] | None) -> None:
    """Write ``text`` whole to ``path`` (``None`` or ``-``: standard output)."""
    with open_output(path) as fh:
        fh.write(text)
