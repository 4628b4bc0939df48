"""One CSV row per analysed file, to compare designs: ``manip analyze FILE... --format csv``.

The columns are ``file`` and ``name``, the other scalars at the top of the JSON result
(``planar``, ...), ``sizes.*``, ``mobility.*`` and ``statics.*`` as in the JSON, then for each
index of :data:`~manipcli.analysis.INDEX_NAMES` the columns of a sweep's CSV
(:func:`manipcli.sweep.columns`): ``INDEX.min``, ``.max``, ``.isotropy``, ``.volume`` (the
statistics :data:`~manipcli.sweep.SUMMARY`, computed by the sweep's own function, so that both
CSVs say the same of the same eigenvalues), ``.zero``, ``.infinite`` and ``.eigenvalues`` (the
finite ones, descending, separated by ``;``); with the polytopes asked for (``--polytopes``),
last, each polytope's measures as the sweep's CSV has them (``velocity_polytope.volume``,
``.radius_translation``, ``.radius_rotation``, ``.unbounded``: :data:`~manipcli.sweep.POLYTOPE_MEASURES`),
empty where it was not computed. Numbers are written as the sweep writes them
(:func:`~manipcli.sweep.number_cells`: the shortest text that reads back the same double).

Files of different kinds (planar or spatial, other joints, other contacts) share one header:
no column depends on the joints or the task space, and a key that only some results have
is a column of them all, in the order first met, left empty where a result lacks it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from . import registry
from .analysis import INDEX_NAMES

if TYPE_CHECKING:  # pragma: no cover
    from .analysis import Index
    from .result import Result

GROUPS = ("sizes", "mobility", "statics")
"""The objects of the JSON result whose integers are columns, as ``GROUP.KEY``."""

INDEX_COLUMNS = registry.INDEX_COUNTS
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


def index_cells(ix: Index, lost: tuple[int, int] = (0, 0)) -> dict[str, str]:
    """The sweep's columns of one index, keyed by their name after ``INDEX.``; ``lost``: the
    directions it lost at a singular configuration, to zero and to infinity, which the
    statistics count (:attr:`manipcli.analysis.Analysis.lost`)."""
    from .sweep import SUMMARY, number_cells, summaries, summary_text

    lam = np.asarray(ix.eigenvalues, dtype=float).reshape(1, -1)
    stats = summaries(lam, ix.zero, ix.infinite, *lost)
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
        for key, cell in index_cells(result[name], result.analysis.lost.get(name, (0, 0))).items():
            out[f"{name}.{key}"] = cell
    for name, poly in result.polytopes.items():
        out.update({f"{name}.{key}": cell for key, cell in polytope_cells(poly).items()})
    return out


def polytope_cells(poly: Any) -> dict[str, str]:
    """The sweep's columns of one polytope (or of one not computed: empty), keyed by their name
    after ``POLYTOPE.``, computed by the sweep's own formatter."""
    import math

    from .result import NotComputed
    from .sweep import POLYTOPE_MEASURES, _polytope_cells

    if isinstance(poly, NotComputed):
        return dict.fromkeys(POLYTOPE_MEASURES, "")
    radius = poly.inscribed_radius
    M = np.array([[poly.volume, radius.get("translation", math.nan), radius.get("rotation", math.nan), len(poly.unbounded)]])
    row = ",".join(next(iter(block)) for block in _polytope_cells(M))  # one row: a cell or more per block
    return dict(zip(POLYTOPE_MEASURES, row.split(","), strict=True))


def header(rows: list[dict[str, str]]) -> list[str]:
    """Every column of ``rows``: the index columns, then the polytopes', last; the others in the
    order first met."""
    from .result import POLYTOPES
    from .sweep import POLYTOPE_MEASURES, SUMMARY

    last = [f"{name}.{k}" for name in INDEX_NAMES for k in (*SUMMARY, *INDEX_COLUMNS)]
    polytopes = [f"{name}.{k}" for name in POLYTOPES for k in POLYTOPE_MEASURES]
    present = [c for c in polytopes if any(c in r for r in rows)]
    seen = dict.fromkeys(c for r in rows for c in r if c not in last and c not in polytopes)
    return [*seen, *last, *present]


def csv_text(results: list[Result]) -> str:
    """The CSV of ``results``: a header, then one line per result."""
    from .output import csv_line

    rows = [row(r) for r in results]
    columns = header(rows)
    lines = [csv_line(columns), *(csv_line(r.get(c, "") for c in columns) for r in rows)]
    return "\n".join(lines) + "\n"
