"""Stored results ("golden" files): numeric comparison key by key, and their regeneration.

``python -m manipcli.golden regenerate SPECS_DIR GOLDEN_DIR`` rewrites ``GOLDEN_DIR/<stem>.json``
for every ``SPECS_DIR/<stem>.yaml``; it is what ``make golden`` runs.
"""

from __future__ import annotations

import json
import math
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .errors import FileError
from .result import FORMAT

DEFAULT_RTOL = 1e-7
DEFAULT_ATOL = 1e-10
# Keys whose values are not results but diagnostics of round-off: compared by presence only.
UNCOMPARED = {"file", "margin"}


@dataclass(frozen=True)
class Difference:
    """One key at which a stored result and a new one differ."""

    key: str
    stored: Any
    now: Any

    def format(self) -> str:
        return f"{self.key}: {_show(self.stored)} → {_show(self.now)}"


MISSING = object()


def _show(value: Any) -> str:
    if value is MISSING:
        return "(missing)"
    return json.dumps(value, allow_nan=False) if not isinstance(value, str) else repr(value)


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def compare(
    stored: Any, now: Any, *, rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL, key: str = ""
) -> list[Difference]:
    """Every difference between two JSON values: numbers within ``atol + rtol * |stored|`` agree.

    Missing and extra keys, list lengths, types, strings and booleans are compared exactly;
    ``warnings`` by their number; the keys in :data:`UNCOMPARED` only by presence.
    """
    out: list[Difference] = []
    if isinstance(stored, dict) and isinstance(now, dict):
        for k in stored:
            sub = f"{key}.{k}" if key else k
            if k not in now:
                out.append(Difference(sub, stored[k], MISSING))
            elif k in UNCOMPARED:
                continue
            elif k == "warnings" and isinstance(stored[k], list) and isinstance(now[k], list):
                if len(stored[k]) != len(now[k]):
                    out.append(Difference(f"{sub} (count)", len(stored[k]), len(now[k])))
            else:
                out += compare(stored[k], now[k], rtol=rtol, atol=atol, key=sub)
        for k in now:
            if k not in stored:
                out.append(Difference(f"{key}.{k}" if key else k, MISSING, now[k]))
        return out
    if isinstance(stored, list) and isinstance(now, list):
        if len(stored) != len(now):
            return [Difference(f"{key} (length)", len(stored), len(now))]
        for i, (a, b) in enumerate(zip(stored, now, strict=True)):
            out += compare(a, b, rtol=rtol, atol=atol, key=f"{key}[{i}]")
        return out
    if _is_number(stored) and _is_number(now):
        if isinstance(stored, int) and isinstance(now, int):
            return [] if stored == now else [Difference(key, stored, now)]
        a, b = float(stored), float(now)
        if math.isclose(a, b, rel_tol=rtol, abs_tol=atol):
            return []
        return [Difference(key, stored, now)]
    if type(stored) is not type(now) or stored != now:
        return [Difference(key, stored, now)]
    return []


def is_result(data: Any) -> bool:
    """Whether ``data`` looks like a stored result of this tool (a dict with our format tag)."""
    return isinstance(data, dict) and isinstance(data.get("format"), str) and data["format"].split("/")[0] == FORMAT.split("/")[0]


@dataclass(frozen=True)
class Check:
    """The outcome of :func:`check`: the re-run result's file and every difference found."""

    file: str
    golden: str
    differences: list[Difference]


def read_stored(path: str | os.PathLike[str]) -> dict[str, Any]:
    """A stored result of ``manip analyze``, read from a JSON file.

    Raises :class:`~manipcli.errors.FileError` when the file cannot be read, is not JSON, or is
    not a stored result.
    """
    shown = os.fspath(path)
    try:
        with open(shown, encoding="utf-8") as fh:
            stored = json.load(fh)
    except OSError as exc:
        raise FileError(shown, f"cannot read the stored result: {exc.strerror or exc}") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise FileError(shown, f"not a JSON file ({exc})") from None
    if not is_result(stored):
        raise FileError(shown, "not a stored result of manip analyze (no 'format' tag)")
    return stored


def check(
    file: str,
    golden: str | os.PathLike[str],
    *,
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
    tol: float | None = None,
) -> Check:
    """Re-run the analysis of ``file`` and compare it with the stored result in ``golden``.

    ``tol`` is the rank tolerance of the re-run; by default the one stored in the result (else
    the default tolerance). Principal directions are compared when the stored result has them.
    """
    from .analysis import DEFAULT_TOL
    from .api import analyze

    stored = read_stored(golden)
    rank = stored.get("rank")
    stored_tol = rank.get("tol") if isinstance(rank, dict) else None
    use_tol = tol if tol is not None else stored_tol if isinstance(stored_tol, float) else DEFAULT_TOL
    result = analyze(file, tol=use_tol)
    with_directions = any(isinstance(v, dict) and "directions" in v for v in stored.values())
    diffs = compare(stored, result.to_dict(with_directions), rtol=rtol, atol=atol)
    return Check(result.file, os.fspath(golden), diffs)


def regenerate(specs: Path, golden: Path) -> list[Path]:
    """Analyse every ``specs/*.yaml`` and write ``golden/<stem>.json``; returns the files written."""
    from .api import analyze
    from .output import write_output
    from .result import dumps

    golden.mkdir(parents=True, exist_ok=True)
    written = []
    for spec in sorted(specs.glob("*.yaml")):
        result = analyze(spec)
        target = golden / f"{spec.stem}.json"
        write_output(dumps(result.to_dict()) + "\n", target)
        written.append(target)
    return written


def _main(argv: list[str]) -> int:
    if len(argv) != 3 or argv[0] != "regenerate":
        print("usage: python -m manipcli.golden regenerate SPECS_DIR GOLDEN_DIR", file=sys.stderr)
        return 2
    for path in regenerate(Path(argv[1]), Path(argv[2])):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(_main(sys.argv[1:]))
