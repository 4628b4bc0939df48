"""Rendering results for people: text tables of dimensions, eigenvalues and matrices.

The tables are rich tables (``rich.table.Table``, its default box: a heavy head, light body),
rendered into a string by a console that ignores the terminal: no colour, style or control codes,
no emoji codes, no highlighting, whatever ``TERM``, ``NO_COLOR``, ``FORCE_COLOR`` or ``COLUMNS``
say, so that the same result always gives the same text. Every cell and title is a
``rich.text.Text``, never console markup, so a name from the file (``[red]x``) is printed as
written; characters that are not printable (a line break or tab in a name) are shown escaped, as
in the error messages, so that a cell stays on its line.

Only the free-text "meaning" column of the dimension table wraps. Keys, symbols and numbers are
never cut, wrapped or ellipsised: a table that cannot be made as narrow as asked is drawn wider,
and a title wider than its table stays on one line. This module imports rich: only the code that
prints tables imports it (``manip analyze`` in JSON, ``manip validate`` do not).
"""

from __future__ import annotations

import io
import os
import sys
from typing import Literal

from rich.cells import cell_len
from rich.console import Console
from rich.table import Table
from rich.text import Text

from .analysis import INDEX_NAMES
from .result import Result
from .source import printable

MOBILITY_ROWS = [
    ("dof", "dim N", "all rigid-body motions"),
    ("redundancy", "Γ_a,r", "actuators move, rest locked"),
    ("indeterminacy", "Γ_i", "motions with actuators locked"),
    ("coordinated", "x_2", "motions driven by actuators"),
    ("passive_free", "Γ_p,r", "passive joints move, rest locked"),
    ("object_free", "Γ_u,i", "object moves, joints locked"),
    ("passive_object_indeterminate", "x_32", "passive + object, actuators locked"),
    ("actuated_passive_coordinated", "x_21", "actuated + passive, object locked"),
    ("actuated_object_coordinated", "x_23", "actuated + object, passive locked"),
    ("all_coordinated", "x_22", "every joint and the object"),
]
STATICS_ROWS = [
    ("internal_forces", "ker G", "no wrench on the object"),
    ("equilibrium_internal", "Γ_h", "internal, balanced at passive joints"),
    ("structural", "ker Jᵀ", "load no joint (Γ_s)"),
    ("hyperstatic", "ker G ∩ ker Jᵀ", "load nothing: hyperstatic if > 0"),
]
INDEX_TITLES = {
    "kinematic": ("kinematic", "(9)"),
    "active_force": ("active_force", "(15)"),
    "passive_force": ("passive_force", "(16)"),
    "kinematic_active": ("kinematic_active", "R_ak"),
    "kinematic_passive": ("kinematic_passive", "R_pk"),
    "force_worst_optimized": ("force_worst_optimized", "(17)"),
}
MATRIX_TITLES = {
    "J_tilde": "J~ (contact frame velocities per joint)",
    "G_tilde": "G~ (object wrench per contact force)",
    "H": "H (selected constraint components)",
    "J_a": "J_a = H J~, actuated columns",
    "J_p": "J_p = H J~, passive columns",
    "G": "G (object wrench per constraint force), G^T = H G~^T",
}


# --- drawing ----------------------------------------------------------------------------------

Justify = Literal["left", "right"]


def _text(text: str) -> Text:
    """``text`` as a plain rich text (no markup, no emoji codes), unprintable characters escaped."""
    return Text(printable(text))


def _new_table(title: str) -> Table:
    """An empty table in rich's default box, its title at the left and on one line (a title
    that overflows with "ignore" is neither wrapped, nor cut, nor padded by rich)."""
    return Table(
        title=Text(printable(title), no_wrap=True, overflow="ignore"),
        title_justify="left",
        highlight=False,
    )


def _add_column(table: Table, header: str, justify: Justify = "left", wrap: bool = False) -> None:
    table.add_column(_text(header), justify=justify, no_wrap=not wrap, overflow="fold")


def _add_row(table: Table, *cells: str) -> None:
    table.add_row(*(_text(c) for c in cells))


def _console(width: int) -> tuple[Console, io.StringIO]:
    """A console that writes plain text of ``width`` columns into a string, whatever the
    terminal and the environment."""
    buf = io.StringIO()
    console = Console(
        file=buf,
        width=width,
        height=25,
        color_system=None,
        force_terminal=False,
        force_jupyter=False,
        force_interactive=False,
        no_color=True,
        highlight=False,
        emoji=False,
        markup=False,
        soft_wrap=False,
        legacy_windows=False,
    )
    return console, buf


def _plain(cell: object) -> str:
    return cell.plain if isinstance(cell, Text) else str(cell)


def _pin(table: Table) -> Table:
    """Make every column that does not wrap at least as wide as its widest cell, so that rich
    never narrows it (by cutting or ellipsising)."""
    for column in table.columns:
        if column.no_wrap:
            column.min_width = max(cell_len(_plain(c)) for c in [column.header, *column.cells])
    return table


def table_widths(table: Table) -> tuple[int, int]:
    """The narrowest ``table`` can be drawn (the wrapping columns at their longest word, the
    others whole) and its natural width (nothing wrapped), borders and padding included.

    The cells are single-line texts (:func:`_text`), so their widths are their ``cell_len``.
    """
    narrow = wide = len(table.columns) + 1  # the vertical rules
    for column in table.columns:
        cells = [_plain(c) for c in [column.header, *column.cells]]
        full = max(cell_len(c) for c in cells)
        words = max((cell_len(w) for c in cells for w in c.split()), default=0)
        narrow += 2 + (full if column.no_wrap else words)  # 2: a space either side
        wide += 2 + full
    return narrow, wide


def table_lines(table: Table, width: int | None = None) -> list[str]:
    """The title and the drawn ``table``, at most ``width`` columns wide when the table can be
    that narrow, wider otherwise (``None``: as wide as its content). A title wider than the
    table is not wrapped; no line has trailing spaces."""
    narrow, wide = table_widths(table)
    console, buf = _console(wide if width is None else max(width, narrow, 1))
    console.print(table, crop=False)
    return [line.rstrip() for line in buf.getvalue().splitlines()]


def output_width(to_file: bool = False) -> int:
    """The width to draw at: 120 in a file; on standard output ``$COLUMNS``, else the
    terminal's width, else 80."""
    if to_file:
        return 120
    columns = os.environ.get("COLUMNS", "")
    if columns.isdigit() and int(columns) > 0:
        return int(columns)
    if sys.stdout.isatty():
        try:
            return os.get_terminal_size(sys.stdout.fileno()).columns
        except OSError:
            pass
    return 80


# --- the tables of manip analyze and manip matrices ------------------------------------------


def _num(x: float) -> str:
    return f"{x:.6g}"


def dimension_table(result: Result) -> Table:
    """Mobility and statics dimensions, with the paper's symbols (only the meanings wrap)."""
    table = _new_table(f"{result.name}: subspace dimensions")
    _add_column(table, "subspace")
    _add_column(table, "dim", "right")
    _add_column(table, "paper")
    _add_column(table, "meaning", wrap=True)
    for key, symbol, meaning in MOBILITY_ROWS:
        _add_row(table, key, str(result.mobility[key]), symbol, meaning)
    table.add_section()
    for key, symbol, meaning in STATICS_ROWS:
        _add_row(table, key, str(result.statics[key]), symbol, meaning)
    return _pin(table)


def eigenvalue_table(result: Result) -> Table:
    """Eigenvalues and ellipsoid semi-axes (√λ) of each index; zero and infinite ones marked."""
    table = _new_table(f"{result.name}: manipulability eigenvalues")
    _add_column(table, "index")
    _add_column(table, "paper")
    _add_column(table, "λ", "right")
    _add_column(table, "√λ (semi-axis)", "right")
    _add_column(table, "")
    for pos, name in enumerate(INDEX_NAMES):
        ix = result.indices[name]
        title, eq = INDEX_TITLES[name]
        rows: list[tuple[str, str, str]] = [("∞", "∞", "infinite") for _ in range(ix.infinite)]
        for lam in ix.eigenvalues:
            rows.append((_num(lam), _num(lam**0.5), "zero" if lam == 0.0 else ""))
        if not rows:
            rows.append(("–", "–", "no eigenvalues"))
        if pos:
            table.add_section()
        for k, (lam_s, axis_s, note) in enumerate(rows):
            first = k == 0
            _add_row(table, title if first else "", eq if first else "", lam_s, axis_s, note)
    return _pin(table)


def render_tables(result: Result, width: int | None = 80) -> str:
    """Both tables and the rank summary of one result, as text, ``width`` columns wide where
    the meanings can wrap that far (``None``: no limit)."""
    an = result.analysis
    margin = "∞" if an.margin == float("inf") else f"{an.margin:.3g}"
    summary = f"rank tolerance {an.tol:g} × scale {an.scale:.4g}; closest decision margin {margin}"
    lines = table_lines(dimension_table(result), width) + table_lines(eigenvalue_table(result), width)
    return "".join(line + "\n" for line in [*lines, summary])


def _cell(x: float) -> str:
    return "0" if x == 0 else f"{x:.4g}"


def matrix_table(title: str, block: dict) -> Table:
    """One labelled matrix as a table (rows and columns named as in ``manip matrices``)."""
    table = _new_table(title)
    _add_column(table, "")
    for col in block["cols"]:
        _add_column(table, col, "right")
    for label, row in zip(block["rows"], block["data"], strict=True):
        _add_row(table, label, *(_cell(x) for x in row))
    return _pin(table)


def render_matrices(data: dict, width: int | None = None) -> str:
    """Every assembled matrix of ``manip matrices``, as text (matrices never wrap: ``width``
    changes nothing, a matrix is as wide as its numbers)."""
    lines = [printable(f"{data['name']}: assembled matrices")]
    for key, title in MATRIX_TITLES.items():
        block = data[key]
        if not block["rows"] or not block["cols"]:
            lines.append(f"{title}: empty ({len(block['rows'])}x{len(block['cols'])})")
            continue
        lines += table_lines(matrix_table(title, block), width)
    return "".join(line + "\n" for line in lines)
