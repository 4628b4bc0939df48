"""Exceptions: one base class, with the location of each problem in the input file."""

from __future__ import annotations

from typing import NamedTuple

Path = tuple[str | int, ...]


class Problem(NamedTuple):
    """One thing wrong with an input, at a key path such as ``("limbs", 0, "joints", 1, "a")``.

    ``line`` and ``col`` are 1-based positions in the source text, or 0 when unknown (a file
    that cannot be read, data that did not come from a file).
    """

    path: Path
    message: str
    file: str = "<input>"
    line: int = 0
    col: int = 0

    @property
    def dotted(self) -> str:
        """The key path as ``limbs[0].joints[1].a``."""
        return dotted_path(self.path)

    def format(self) -> str:
        """``file:line:col: path.to.key: message`` (the key path is left out at the top level);
        ``file: error: ...`` without a position, as every message of a file as a whole reads."""
        where = f"{self.file}:{self.line}:{self.col}" if self.line > 0 else f"{self.file}: error"
        key = self.dotted
        return f"{where}: {key}: {self.message}" if key else f"{where}: {self.message}"


def dotted_path(path: Path) -> str:
    """Render a key path as ``limbs[0].joints[1].a``."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


class ManipError(Exception):
    """Base class of every error this package raises on purpose."""


class InputError(ManipError):
    """An input file is unreadable or invalid; ``problems`` lists every problem found."""

    def __init__(self, problems: list[Problem]):
        self.problems = list(problems)
        super().__init__("\n".join(p.format() for p in self.problems))


class AnalysisError(ManipError):
    """The analysis cannot be carried out (for example, a weight of the wrong size)."""


class FileError(ManipError):
    """A file other than a mechanism file cannot be used; ``target`` names it, ``message`` says why."""

    def __init__(self, target: str, message: str):
        self.target = target
        self.message = message
        super().__init__(f"{target}: {message}")


class OutputError(FileError):
    """An output cannot be written (a missing directory, a full disk, no permission, ...)."""
