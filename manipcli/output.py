"""Writing a result: to standard output, to a device or pipe as it is, or to a file replaced whole.

Every command that writes (``analyze``, ``matrices``, ``schema``, ``sweep``, ``plot``) goes
through :func:`open_output`:

- ``None`` or ``-``: standard output;
- a path that exists and is not a regular file (``/dev/null``, a FIFO, ``/dev/stdout``, a
  terminal): opened and written as it is, never replaced;
- otherwise a regular file, new or existing: the output is written to a temporary file beside
  it, and renamed onto the target only when everything was written. An existing file keeps its
  permission bits; a new one gets those of the umask. A symbolic link is followed, and its
  target replaced.

Temporary files are named ``.manip-tmp-<pid>-<random>`` (:data:`TEMP_PREFIX`, the id of the
writing process, a random part), so that the leftover of a killed run is recognisable. An
interrupted run (Ctrl-C, ``SIGTERM``, ``SIGHUP``: see :func:`manipcli.cli.main`) removes its own;
only a run that could not clean up (``SIGKILL``, a power cut) leaves one. When :func:`open_output`
starts writing a regular file, it first removes the leftovers in that file's directory: the
regular files whose name is exactly ``.manip-tmp-<pid>-<random>`` and whose ``<pid>`` is no
running process. A temporary file of a process still running (another ``manip`` writing there)
and any other name are never touched.

Any failure to write (a missing or read-only directory, a full disk, a directory as target, a
symbolic link loop, a closed standard output) is an :class:`~manipcli.errors.OutputError`, and
nothing is left behind. A reader of standard output that went away (``manip ... | head``) is
not an error of this module: its :class:`BrokenPipeError` goes to the command line, which ends
quietly.
"""

from __future__ import annotations

import atexit
import contextlib
import errno
import os
import re
import stat
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from .errors import OutputError

TEMP_PREFIX = ".manip-tmp-"
"""Prefix of the temporary files written beside an output before it is renamed; the full name
is ``.manip-tmp-<pid>-<random>``."""

_LEFTOVER = re.compile(re.escape(TEMP_PREFIX) + r"([1-9][0-9]{0,9})-[A-Za-z0-9_]{1,64}")
"""A temporary file's name: the writer's process id, then mkstemp's random part."""

STDOUT = "<stdout>"
"""How standard output is named in messages."""

_LIVE: dict[str, int] = {}
"""The temporary files of this process not yet renamed or removed, with the process that made
each: what :func:`_remove_live` takes away when the process exits (a stop signal whose exception
came where no ``finally`` of the writer could run, such as between a ``with`` statement's
``__enter__`` and its block)."""


_LIVE_DIRS: dict[str, int] = {}
"""The folders this process has made temporary files in, with the process: at exit, any of its
temporary files left there goes too. A folder is noted before the file is made, so that a stop
signal that comes between mkstemp's making the file and :data:`_LIVE`'s noting it leaves
nothing behind either."""


@atexit.register
def _remove_live() -> None:
    for path, pid in list(_LIVE.items()):
        if pid == os.getpid():  # not a forked worker's copy of the parent's list
            with contextlib.suppress(OSError):
                os.unlink(path)
        _LIVE.pop(path, None)
    for folder, pid in list(_LIVE_DIRS.items()):
        if pid == os.getpid():
            with contextlib.suppress(OSError):
                for name in os.listdir(folder):
                    if name.startswith(f"{TEMP_PREFIX}{pid}-"):
                        with contextlib.suppress(OSError):
                            os.unlink(os.path.join(folder, name))
        _LIVE_DIRS.pop(folder, None)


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


# --- standard output ----------------------------------------------------------------------------


class ClosedOutput:
    """What :data:`sys.stdout` is when standard output was closed (``manip ... >&-``), instead
    of ``None``: not a terminal, and every write is an :class:`~manipcli.errors.OutputError`."""

    closed = False
    encoding = "utf-8"
    errors = "strict"

    def write(self, text: str) -> int:
        raise OutputError(STDOUT, "cannot write the output: standard output is closed")

    def writelines(self, lines: Any) -> None:
        for line in lines:
            self.write(line)

    def flush(self) -> None:
        pass

    def isatty(self) -> bool:
        return False

    def writable(self) -> bool:
        return False

    def fileno(self) -> int:
        raise OSError(errno.EBADF, "standard output is closed")


def _hold_fd(fd: int) -> None:
    """Keep the closed descriptor ``fd`` taken (by a read-only ``/dev/null``), so that no file
    opened later becomes a standard stream by chance; a write to it fails."""
    try:
        os.fstat(fd)
        return  # open after all
    except OSError:
        pass
    with contextlib.suppress(OSError):
        null = os.open(os.devnull, os.O_RDONLY)
        if null != fd:
            os.dup2(null, fd)
            os.close(null)


def guard_standard_streams() -> None:
    """Make closed standard streams harmless: a closed standard output becomes a
    :class:`ClosedOutput` (its writes are output errors), a closed standard error a sink (the
    exit status still tells). Called once by the command line, before any command runs."""
    if sys.stdout is None:
        _hold_fd(1)
        sys.stdout = ClosedOutput()  # type: ignore[assignment]
    if sys.stderr is None:
        _hold_fd(2)
        with contextlib.suppress(OSError):
            sys.stderr = open(os.devnull, "w", encoding="utf-8")  # noqa: SIM115


def _stdout(binary: bool) -> IO[Any]:
    stream = sys.stdout
    if stream is None or isinstance(stream, ClosedOutput):  # ``manip ... >&-``
        raise OutputError(STDOUT, "cannot write the output: standard output is closed")
    return stream.buffer if binary else stream


def _discard_pending(stream: IO[Any]) -> None:
    """After a failed write to standard output, point its descriptor at ``/dev/null``, so that
    what is still buffered is dropped at exit instead of failing again (``Exception ignored``)."""
    with contextlib.suppress(OSError, ValueError):
        fd = stream.fileno()
        null = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(null, fd)
        finally:
            os.close(null)


def discard_stdout() -> None:
    """Drop what standard output still buffers after it failed (see :func:`_discard_pending`)."""
    if sys.stdout is not None and not isinstance(sys.stdout, ClosedOutput):
        _discard_pending(sys.stdout)


def _to_stdout(binary: bool) -> Iterator[IO[Any]]:
    stream = _stdout(binary)
    try:
        yield stream
        stream.flush()
    except BrokenPipeError:
        raise  # the reader went away (``| head``): the command line ends quietly
    except OSError as exc:
        _discard_pending(stream)
        raise _failure(STDOUT, exc) from None


# --- files --------------------------------------------------------------------------------------


def _running(pid: int) -> bool:
    """Whether a process ``pid`` exists (of any user)."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (OSError, OverflowError):  # EPERM: it exists, another user's
        return True
    return True


def leftovers(directory: str | os.PathLike[str]) -> list[Path]:
    """The temporary files of dead writers in ``directory``: regular files named exactly
    ``.manip-tmp-<pid>-<random>`` whose ``<pid>`` is no running process."""
    found = []
    try:
        entries = list(os.scandir(directory))
    except OSError:
        return []
    for entry in entries:
        match = _LEFTOVER.fullmatch(entry.name)
        if match is None:
            continue
        try:
            if not entry.is_file(follow_symlinks=False):
                continue
        except OSError:
            continue
        if not _running(int(match.group(1))):
            found.append(Path(entry.path))
    return found


def remove_leftovers(directory: str | os.PathLike[str]) -> None:
    """Remove the :func:`leftovers` of ``directory``; a file that cannot be removed stays."""
    for path in leftovers(directory):
        with contextlib.suppress(OSError):
            os.unlink(path)


@contextlib.contextmanager
def open_output(path: str | os.PathLike[str] | None, *, binary: bool = False) -> Iterator[IO[Any]]:
    """A stream to write one output to, committed when the ``with`` block ends without error.

    Raises :class:`~manipcli.errors.OutputError` when the output cannot be written; an
    exception inside the block leaves an existing target untouched and removes the temporary
    file.
    """
    if path is None or os.fspath(path) == "-":
        yield from _to_stdout(binary)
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
        _close_quietly(fh)
        raise _failure(shown, exc) from None
    except BaseException:
        _close_quietly(fh)
        raise
    try:
        fh.close()
    except OSError as exc:
        raise _failure(shown, exc) from None


def _close_quietly(fh: IO[Any]) -> None:
    """Close after a failure: what is still buffered is dropped, not written again."""
    with contextlib.suppress(OSError, ValueError):
        fh.close()
    if not fh.closed:  # close() failed on the buffered data, and keeps the file open
        with contextlib.suppress(OSError, ValueError):
            os.close(fh.fileno())


def _replace(shown: str, binary: bool, mode: int | None) -> Iterator[IO[Any]]:
    """Write a temporary file beside the target, then rename it onto the target.

    The temporary file is made inside the ``try`` whose ``finally`` removes it, so that a stop
    signal (its handler raises) arriving just as it is made leaves nothing behind."""
    tmp: str | None = None
    committed = False
    try:
        try:
            target = Path(shown).resolve()
            remove_leftovers(target.parent)
            import tempfile  # only for a file output: the command's path to standard output skips it

            _LIVE_DIRS[str(target.parent)] = os.getpid()
            fd, tmp = tempfile.mkstemp(prefix=f"{TEMP_PREFIX}{os.getpid()}-", dir=target.parent)
            _LIVE[tmp] = os.getpid()
        except (OSError, RuntimeError) as exc:  # RuntimeError: a symbolic link loop
            raise _failure(shown, exc) from None
        kwargs: dict[str, Any] = {} if binary else {"encoding": "utf-8", "newline": ""}
        fh = os.fdopen(fd, "wb" if binary else "w", **kwargs)
        try:
            yield fh
        except BaseException:
            _close_quietly(fh)  # the block's exception is the one reported, not close()'s
            raise
        fh.close()
        os.chmod(tmp, umask_mode() if mode is None else mode)
        os.replace(tmp, target)
        committed = True
    except OSError as exc:
        raise _failure(shown, exc) from None
    finally:
        if not committed and tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        if tmp is not None:
            _LIVE.pop(tmp, None)


def same_file(a: str | os.PathLike[str], b: str | os.PathLike[str]) -> bool:
    """Whether ``a`` and ``b`` are one existing regular file (the same device and inode, links
    followed); special files (``/dev/stdout``, a terminal) are never the same as an input."""
    try:
        sa, sb = os.stat(a), os.stat(b)
    except (OSError, ValueError):
        return False
    return stat.S_ISREG(sa.st_mode) and (sa.st_dev, sa.st_ino) == (sb.st_dev, sb.st_ino)


def write_output(text: str, path: str | os.PathLike[str] | None) -> None:
    """Write ``text`` whole to ``path`` (``None`` or ``-``: standard output)."""
    with open_output(path) as fh:
        fh.write(text)


_SPECIAL = frozenset(',"\r\n')


def csv_cell(text: str) -> str:
    """A CSV field: quoted (its quotes doubled) when it holds a comma, a quote, a carriage return
    or a line feed. (Python's writer with ``lineterminator="\\n"`` leaves a bare ``\\r`` unquoted,
    and readers then split the row there.)"""
    if _SPECIAL.isdisjoint(text):
        return text
    return '"' + text.replace('"', '""') + '"'


def csv_line(cells: Any) -> str:
    """One CSV row (no line end) of ``cells``, each quoted where it must be (:func:`csv_cell`)."""
    return ",".join(csv_cell(c) for c in cells)
