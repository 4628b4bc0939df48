"""Rendering results for people: text tables of dimensions, eigenvalues and matrices.

The tables are drawn here, in the box style of rich's default table (a heavy head, light
body), because importing and running rich would take longer than the analysis it shows.
Cells are never cut: only the free-text columns wrap when a table is wider than the output.
Characters that are not printable (a line break or tab in a name from the file) are shown
escaped, as in the error messages, so that a cell stays on its line.
"""

from __future__ import annotations

import os
import sys
import unicodedata
from dataclasses import dataclass, field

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
MIN_WRAP = 12  # narrowest a wrapping column gets


# --- text tables ------------------------------------------------------------------------------


def cell_width(text: str) -> int:
    """Columns that ``text`` takes in a terminal: 2 for wide East Asian characters, 0 for
    combining marks and format characters, 1 otherwise."""
    if text.isascii():
        return len(text)
    width = 0
    for ch in text:
        if unicodedata.combining(ch) or unicodedata.category(ch) in ("Mn", "Me", "Cf"):
            continue
        width += 2 if unicodedata.east_asian_width(ch) in ("W", "F") else 1
    return width


def _wrap(text: str, width: int) -> list[str]:
    """``text`` broken at spaces into lines of at most ``width`` columns (a longer word is cut)."""
    lines: list[str] = []
    line = ""
    for word in text.split():
        while cell_width(word) > width:
            if line:
                lines.append(line)
                line = ""
            cut = _prefix(word, width)
            lines.append(word[:cut])
            word = word[cut:]
        if not line:
            line = word
        elif cell_width(line) + 1 + cell_width(word) <= width:
            line = f"{line} {word}"
        else:
            lines.append(line)
            line = word
    if line or not lines:
        lines.append(line)
    return lines


def _prefix(word: str, width: int) -> int:
    """The length of the longest prefix of ``word`` that fits in ``width`` columns (at least 1)."""
    n = 1
    while n < len(word) and cell_width(word[: n + 1]) <= width:
        n += 1
    return n


@dataclass
class Column:
    """A column: its header, ``left`` or ``right`` justified; ``wrap`` lets its text wrap."""

    header: str
    justify: str = "left"
    wrap: bool = False


@dataclass
class Table:
    """A titled table of text cells, in sections; :meth:`lines` draws it."""

    title: str
    columns: list[Column]
    rows: list[list[str] | None] = field(default_factory=list)  # None: a section rule

    def __post_init__(self) -> None:
        self.title = printable(self.title)
        self.columns = [Column(printable(c.header), c.justify, c.wrap) for c in self.columns]

    def add_row(self, *cells: str) -> None:
        if len(cells) != len(self.columns):
            raise ValueError(f"a row of {len(cells)} cells in a table of {len(self.columns)} columns")
        self.rows.append([printable(c) for c in cells])

    def add_section(self) -> None:
        self.rows.append(None)

    def widths(self, width: int | None = None) -> list[int]:
        """Each column's width: its widest cell, the wrapping columns narrowed (down to their
        longest word, at least ``MIN_WRAP``) while the table is wider than ``width``."""
        cells = [[self.columns[k].header] + [r[k] for r in self.rows if r is not None] for k in range(len(self.columns))]
        widths = [max(cell_width(c) for c in col) for col in cells]
        if width is None:
            return widths
        excess = sum(widths) + 3 * len(widths) + 1 - width
        for k in reversed(range(len(widths))):
            if excess <= 0:
                break
            if not self.columns[k].wrap:
                continue
            words = [cell_width(w) for c in cells[k] for w in c.split()] or [0]
            floor = min(widths[k], max(MIN_WRAP, max(words)))
            cut = min(excess, widths[k] - floor)
            widths[k] -= cut
            excess -= cut
        return widths

    def lines(self, width: int | None = None) -> list[str]:
        """The title and the drawn table, at most ``width`` columns wide where the free-text
        columns can wrap that far (``None``: no limit)."""
        widths = self.widths(width)

        def rule(left: str, fill: str, mid: str, right: str) -> str:
            return left + mid.join(fill * (w + 2) for w in widths) + right

        def row(cells: list[str], edge: str, wrap: bool) -> list[str]:
            split = [
                _wrap(c, w) if wrap and col.wrap and cell_width(c) > w else [c]
                for c, w, col in zip(cells, widths, self.columns, strict=True)
            ]
            out = []
            for i in range(max(len(s) for s in split)):
                parts = []
                for s, w, col in zip(split, widths, self.columns, strict=True):
                    text = s[i] if i < len(s) else ""
                    pad = " " * max(0, w - cell_width(text))
                    parts.append(f" {pad}{text} " if col.justify == "right" else f" {text}{pad} ")
                out.append(edge + edge.join(parts) + edge)
            return out

        out = [self.title, rule("┏", "━", "┳", "┓")]
        out += row([c.header for c in self.columns], "┃", wrap=True)
        out.append(rule("┡", "━", "╇", "┩"))
        for r in self.rows:
            out += [rule("├", "─", "┼", "┤")] if r is None else row(r, "│", wrap=True)
        out.append(rule("└", "─", "┴", "┘"))
        return out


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
    """Mobility and statics dimensions, with the paper's symbols."""
    table = Table(
        f"{result.name}: subspace dimensions",
        [Column("subspace"), Column("dim", "right"), Column("paper"), Column("meaning", wrap=True)],
    )
    for key, symbol, meaning in MOBILITY_ROWS:
        table.add_row(key, str(result.mobility[key]), symbol, meaning)
    table.add_section()
    for key, symbol, meaning in STATICS_ROWS:
        table.add_row(key, str(result.statics[key]), symbol, meaning)
    return table


def eigenvalue_table(result: Result) -> Table:
    """Eigenvalues and ellipsoid semi-axes (√λ) of each index; zero and infinite ones marked."""
    table = Table(
        f"{result.name}: manipulability eigenvalues",
        [Column("index"), Column("paper"), Column("λ", "right"), Column("√λ (semi-axis)", "right"), Column("")],
    )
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
            table.add_row(title if first else "", eq if first else "", lam_s, axis_s, note)
    return table


def render_tables(result: Result, width: int | None = 80) -> str:
    """Both tables and the rank summary of one result, as text."""
    an = result.analysis
    margin = "∞" if an.margin == float("inf") else f"{an.margin:.3g}"
    summary = f"rank tolerance {an.tol:g} × scale {an.scale:.4g}; closest decision margin {margin}"
    lines = dimension_table(result).lines(width) + eigenvalue_table(result).lines(width) + [summary]
    return "".join(line + "\n" for line in lines)


def _cell(x: float) -> str:
    return "0" if x == 0 else f"{x:.4g}"


def matrix_table(title: str, block: dict) -> Table:
    """One labelled matrix as a table (rows and columns named as in ``manip matrices``)."""
    table = Table(title, [Column("")] + [Column(col, "right") for col in block["cols"]])
    for label, row in zip(block["rows"], block["data"], strict=True):
        table.add_row(label, *(_cell(x) for x in row))
    return table


def render_matrices(data: dict, width: int | None = None) -> str:
    """Every assembled matrix of ``manip matrices``, as text (matrices never wrap)."""
    lines = [f"{data['name']}: assembled matrices"]
    for key, title in MATRIX_TITLES.items():
        block = data[key]
        if not block["rows"] or not block["cols"]:
            lines.append(f"{title}: empty ({len(block['rows'])}x{len(block['cols'])})")
            continue
        lines += matrix_table(title, block).lines(width)
    return "".join(line + "\n" for line in lines)
