"""One CSV row per analysed file, to compare designs: ``manip analyze FILE... --format csv``.

The columns are ``file`` and ``name``, the other scalars at the top of the JSON result
(``planar``, ...), ``sizes.*``, ``mobility.*`` and ``statics.*`` as in the JSON, then for each
index of :data:`~manipcli.analysis.INDEX_NAMES` the columns of a sweep's CSV
(:func:`manipcli.sweep.columns`): ``INDEX.min``, ``.max``, ``.isotropy``, ``.volume`` (the
statistics :data:`~manipcli.sweep.SUMMARY`, computed by the sweep's own function, so that both
CSVs say the same of the same eigenvalues), ``.zero``, ``.infinite`` and ``.eigenvalues`` (the
finite ones, descending, separated by ``;``). Numbers are written as the sweep writes them
(:func:`~manipcli.sweep.number_cells`: the shortest text that reads back the same double).

Files of different kinds (planar or spatial, other joints, other contacts) share one header:
no column depends on the joints or the task space, and a key that only some results have
is a column of them all, in the order first met, left empty where a result lacks it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from .analysis import INDEX_NAMES

if TYPE_CHECKING:  # pragma: no cover
    from .analysis import Index
    from .result import Result

GROUPS = ("sizes", "mobility", "statics")
"""The objects of the JSON result whose integers are columns, as ``GROUP.KEY``."""

INDEX_COLUMNS = ("zero", "infinite", "eigenvalues")
"""The columns of an index after its statistics, as in the sweep CSV."""


def _text(value: Any) -> str:
    """One cell's text (the CSV writer quotes it where it must)."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        from .sweep import number_cells

        return number_cells(np.array([[value]]))[0]
    return str(value)


def index_cells(ix: Index) -> dict[str, str]:
    """The sweep's columns of one index, keyed by their name after ``INDEX.``."""
    from .sweep import SUMMARY, number_cells, summaries, summary_text

    lam = np.asarray(ix.eigenvalues, dtype=float).reshape(1, -1)
    stats = summaries(lam, ix.zero, ix.infinite)
    out = {key: summary_text(float(stats[key][0])) for key in SUMMARY}
    out.update(zero=str(ix.zero), infinite=str(ix.infinite), eigenvalues=number_cells(lam, ";")[0])
    return out


def row(result: Result) -> dict[str, str]:
    """The cells of one result, keyed by column."""
    data = result.to_dict()
    out = {"file": _text(data["file"]), "name": _text(data["name"])}
    for key, value in data.items():
        if key not in out and key != "format" and (value is None or isinstance(value, (str, bool, int, float))):
            out[key] = _text(value)
    for group in GROUPS:
        for key, value in data.get(group, {}).items():
            out[f"{group}.{key}"] = _text(value)
    for name in INDEX_NAMES:
        for key, cell in index_cells(result[name]).items():
            out[f"{name}.{key}"] = cell
    return out


def header(rows: list[dict[str, str]]) -> list[str]:
    """Every column of ``rows``: the index columns last, the others in the order first met."""
    from .sweep import SUMMARY

    last = [f"{name}.{k}" for name in INDEX_NAMES for k in (*SUMMARY, *INDEX_COLUMNS)]
    seen = dict.fromkeys(c for r in rows for c in r if c not in last)
    return [*seen, *last]


def csv_text(results: list[Result]) -> str:
    """The CSV of ``results``: a header, then one line per result."""
    from .output import csv_line

    rows = [row(r) for r in results]
    columns = header(rows)
    lines = [csv_line(columns), *(csv_line(r.get(c, "") for c in columns) for r in rows)]
    return "\n".join(lines) + "\n"
