"""The text tables of ``manipcli.render`` against rich, the library whose look they copy.

* Every table of every example (dimensions, eigenvalues, each assembled matrix) is built again
  as a ``rich.table.Table`` with the same title, headers, justification, rows and sections,
  rendered by rich at a width where nothing wraps, and compared line by line with
  ``Table.lines(None)``; the same for seeded random tables of mixed scripts.
* ``cell_width`` against ``rich.cells.cell_len`` on strings and on whole Unicode blocks; the
  classes of characters where the two disagree are listed in a comment, with the reason.
* Wrapping, checked from the drawn lines alone: no line wider than asked once the table can be
  that narrow, the words of each wrapped cell read back in order, no cell of another column cut.
* ``output_width``, and the text of ``render_tables`` and ``render_matrices``; the numbers in the
  eigenvalue and matrix tables read back and compared with the analysis (numpy.testing).
"""

from __future__ import annotations

import dataclasses
import functools
import io
import itertools
import math
import re
import sys
import unicodedata

import numpy as np
import pytest
import rich.box
from numpy.testing import assert_allclose
from rich.cells import cell_len
from rich.console import Console
from rich.table import Table as RichTable
from rich.text import Text

import manipcli
from manipcli import render
from manipcli.render import (
    INDEX_TITLES,
    MATRIX_TITLES,
    MIN_WRAP,
    Column,
    Table,
    _wrap,
    cell_width,
    dimension_table,
    eigenvalue_table,
    matrix_table,
    output_width,
    render_matrices,
    render_tables,
)
from manipcli.result import matrices_dict

from conftest import SPECS

SPEC_FILES = sorted(SPECS.glob("*.yaml"))
WIDE = 400  # wider than any table here: rich wraps nothing
MATRIX_KEYS = ("J_tilde", "G_tilde", "H", "J_a", "J_p", "G")


@functools.cache
def result(path):
    return manipcli.analyze(path)


@functools.cache
def matrix_data(path):
    loaded = manipcli.load(path)
    return matrices_dict(manipcli.matrices(loaded), loaded.mechanism.name, loaded.file)


# --- rich as the oracle --------------------------------------------------------------------------


def to_rich(table: Table) -> RichTable:
    """``table`` as a default rich table: same title, columns, rows and sections (Text cells, so
    that nothing is read as markup or emoji codes)."""
    rt = RichTable(title=Text(table.title), title_justify="left")
    assert rt.box is rich.box.HEAVY_HEAD
    for col in table.columns:
        rt.add_column(Text(col.header), justify=col.justify)
    for row in table.rows:
        if row is None:
            rt.add_section()
        else:
            rt.add_row(*(Text(c) for c in row))
    return rt


def rich_lines(table: Table, width: int = WIDE) -> list[str]:
    buf = io.StringIO()
    console = Console(file=buf, width=width, color_system=None, force_terminal=False, legacy_windows=False)
    console.print(to_rich(table))
    return [line.rstrip() for line in buf.getvalue().splitlines()]


def ours(table: Table) -> list[str]:
    return [line.rstrip() for line in table.lines(None)]


def assert_same_as_rich(table: Table) -> None:
    """Our lines are rich's, except that rich wraps (and cuts) a title wider than the table to
    the table's width and ours stays on one line (test_long_title_is_not_wrapped_as_rich_does)."""
    got, want = ours(table), rich_lines(table)
    message = "\n".join(["ours:", *got, "rich:", *want])
    titled = len(want) - len(got) + 1
    assert titled >= 1 and got[1:] == want[titled:], message
    if cell_width(table.title) <= cell_width(got[1]):
        assert got[0] == want[0] and titled == 1, message
    else:
        assert "".join("".join(want[:titled]).split()) == "".join(got[0].split()), message


def spec_tables(path) -> list[Table]:
    r = result(path)
    data = matrix_data(path)
    tables = [dimension_table(r), eigenvalue_table(r)]
    for key in MATRIX_KEYS:
        block = data[key]
        if block["rows"] and block["cols"]:
            tables.append(matrix_table(MATRIX_TITLES[key], block))
    return tables


@pytest.mark.parametrize("spec", SPEC_FILES, ids=lambda p: p.stem)
def test_every_table_of_every_example_is_drawn_as_rich_draws_it(spec):
    tables = spec_tables(spec)
    assert len(tables) >= 6  # two tables of results and at least four non-empty matrices
    for table in tables:
        assert_same_as_rich(table)


def test_the_oracle_sees_a_difference():
    """The comparison is not vacuous: one changed character, width or alignment is caught."""
    table = dimension_table(result(SPECS / "fivebar_a.yaml"))
    assert_same_as_rich(table)
    shifted = dataclasses.replace(table, columns=[*table.columns[:1], Column("dim"), *table.columns[2:]])
    assert ours(shifted) != rich_lines(table)
    assert ours(shifted)[-1] == rich_lines(table)[-1]  # same widths, other alignment
    wider = dataclasses.replace(table, rows=[*table.rows, ["x" * 40, "1", "p", "m"]])
    assert ours(wider) != rich_lines(table)


# rich wraps a title wider than its table (the J~ table of cam_crowned_follower); ours stays
# on one line, and assert_same_as_rich compares such a title by its characters only.


# Characters of the random tables: ASCII, Greek, the symbols of the tables, CJK (2 columns),
# full-width and half-width forms, combining accents (0 columns), math letters. All of them
# measure the same with cell_width and rich.cells.cell_len (test_cell_width_matches_rich...).
# Left out, because the two measure them differently (see the list after the blocks): controls and
# tabs, line separators, the soft hyphen, emoji sequences (skin tones, ZWJ, VS16), Hangul
# conjoining jamo, spacing marks of Indic scripts, and characters newer than Python's Unicode
# database. Also no "│" or "\n": cells are read back by splitting at those.
TOKENS = [
    "",
    "a",
    "x_2",
    "dof",
    "-1.477",
    "0.0746272",
    "Γ_a,r",
    "λ",
    "√λ",
    "∞",
    "–",
    "ker Jᵀ",
    "∩",
    "Ωμ",
    "中文",
    "漢字かな",
    "ＡＢ１",
    "ｶﾀｶﾅ",
    "e\u0301",
    "a\u0308\u0304",
    "Å",
    "𝛌𝛍",
    "ñandú",
    "━┃",
    "→",
]


def random_cell(rng: np.random.Generator, max_words: int = 3) -> str:
    # no trailing space: rich strips it in a right-justified cell (test_table_uses_rich_draws_otherwise)
    return " ".join(
        TOKENS[k] for k in rng.integers(len(TOKENS), size=rng.integers(0, max_words + 1))
    ).rstrip()


def random_table(rng: np.random.Generator) -> Table:
    ncols = int(rng.integers(1, 7))
    columns = [Column(random_cell(rng, 2), str(rng.choice(["left", "right"]))) for _ in range(ncols)]
    table = Table(random_cell(rng) or "t", columns)
    for k in range(int(rng.integers(0, 9))):
        # a section only between two rows: rich ignores one before the first row, after the
        # last, or a second one in a row (test_table_uses_rich_draws_otherwise)
        if k and table.rows[-1] is not None and rng.random() < 0.3:
            table.add_section()
        table.add_row(*(random_cell(rng) for _ in range(ncols)))
    if table.rows and table.rows[-1] is None:
        table.rows.pop()
    return table


def test_random_tables_are_drawn_as_rich_draws_them():
    rng = np.random.default_rng(0)
    tables = [random_table(rng) for _ in range(300)]
    assert sum(any(r is None for r in t.rows) for t in tables) > 50
    assert sum(any(cell_width(c) != len(c) for r in t.rows if r for c in r) for t in tables) > 100
    for table in tables:
        assert_same_as_rich(table)


# Table uses that rich draws otherwise, none of which the tables of manipcli make: rich's
# add_section marks the row before it, so it ignores a section before the first row or after
# the last and draws two in a row as one; it leaves out an empty title and strips the trailing
# whitespace of a right-justified cell. A line break or tab in a cell, which rich would draw
# over several lines or measure as 0, is escaped here (test_unprintable_names_are_escaped).


def test_unprintable_names_are_escaped():
    table = Table("a\nname", [Column("h"), Column("j\t1", "right")])
    table.add_row("c\nA.fx", "1")
    lines = table.lines(None)
    assert lines[0] == "a\\nname"
    assert len(lines) == 6 and len({cell_width(line) for line in lines[1:]}) == 1
    assert "j\\t1" in lines[2] and "c\\nA.fx" in lines[4]
    assert_same_as_rich(table)


# --- cell_width ---------------------------------------------------------------------------------

STRINGS = [
    "",
    "dof",
    "Γ_a,r",
    "ker G ∩ ker Jᵀ",
    "√λ (semi-axis)",
    "∞",
    "–",
    "中文",
    "中文 mixed with ascii",
    "e\u0301",
    "e\u0301\u0302\u0303",
    "\u0301",
    "ｶﾀｶﾅ ＡＢ",
    "안녕하세요",
    "😀",
    "┏━┳┓┃┡╇┩│├┼┤└┴┘",
    "𝛌 ∂ ∇ ∑",
    "x\u200by",
    "\u200e",
    "\ufeff",
]


@pytest.mark.parametrize("text", STRINGS, ids=ascii)
def test_cell_width_matches_rich_on_strings(text):
    assert cell_width(text) == cell_len(text)


BLOCKS = {
    "Basic Latin": (0x20, 0x7F),
    "Latin-1 to Latin Extended-B": (0xA0, 0x250),
    "IPA and modifier letters": (0x250, 0x300),
    "combining diacritics": (0x300, 0x370),
    "Greek and Coptic": (0x370, 0x400),
    "Cyrillic": (0x400, 0x530),
    "phonetic extensions": (0x1D00, 0x1DC0),
    "combining supplement": (0x1DC0, 0x1E00),
    "Latin and Greek extended": (0x1E00, 0x2000),
    "punctuation": (0x2000, 0x2070),
    "super- and subscripts, currency": (0x2070, 0x20D0),
    "combining for symbols": (0x20D0, 0x2100),
    "letterlike, arrows, math": (0x2100, 0x2300),
    "technical": (0x2300, 0x2400),
    "box drawing, shapes": (0x2500, 0x2600),
    "symbols": (0x2600, 0x2700),
    "CJK symbols, kana": (0x3000, 0x3100),
    "CJK ideographs": (0x4E00, 0xA000),
    "Hangul syllables": (0xAC00, 0xD7A4),
    "half- and full-width forms": (0xFF00, 0xFFF0),
    "math alphanumerics": (0x1D400, 0x1D800),
}
# in these blocks, characters that the two measure differently (the list below)
BLOCK_EXCEPTIONS = {0xAD, 0x2028, 0x2029, 0xFFA0} | set(range(0x2630, 0x2638)) | set(range(0x268A, 0x2690))


@pytest.mark.parametrize("block", list(BLOCKS), ids=str)
def test_cell_width_matches_rich_on_every_character_of_a_block(block):
    lo, hi = BLOCKS[block]
    chars = [
        chr(c) for c in range(lo, hi) if c not in BLOCK_EXCEPTIONS and unicodedata.category(chr(c)) != "Cn"
    ]
    assert chars
    wrong = [
        (f"U+{ord(ch):04X}", cell_width(ch), cell_len(ch)) for ch in chars if cell_width(ch) != cell_len(ch)
    ]
    assert not wrong
    assert cell_width("".join(chars)) == cell_len("".join(chars))


# Where cell_width and rich (15.0: grapheme rules, Unicode 17 tables) disagree, measured when
# this was written: cell_width goes code point by code point through Python's unicodedata
# (Unicode 14 in 3.11). Emoji sequences (skin tones, VS16, ZWJ families), Hangul conjoining
# jamo and fillers, the spacing marks of Indic scripts, characters made wide or assigned after
# Python's Unicode version, and, before Python 3.12, unassigned code points (gh-96172). Cells
# never hold controls, line separators or format characters: Table escapes them.


def test_cell_width_follows_its_docstring():
    assert cell_width("abc") == 3
    assert cell_width("中") == 2 and cell_width("ｶ") == 1 and cell_width("Ａ") == 2
    assert cell_width("e\u0301") == 1 and cell_width("\u20dd") == 0  # Mn, Me
    assert cell_width("x\u200by") == 2  # Cf


# --- wrapping -----------------------------------------------------------------------------------


def minimum_width(table: Table) -> int:
    """How narrow ``table`` can get: wrapping columns down to their longest word (header
    included), at least MIN_WRAP but never wider than their widest cell."""
    total = 3 * len(table.columns) + 1
    for k, col in enumerate(table.columns):
        cells = [col.header] + [r[k] for r in table.rows if r is not None]
        natural = max(cell_width(c) for c in cells)
        if col.wrap:
            longest = max([cell_width(w) for c in cells for w in c.split()], default=0)
            total += min(natural, max(MIN_WRAP, longest))
        else:
            total += natural
    return total


def natural_width(table: Table) -> int:
    return cell_width(table.lines(None)[1])


def read_back(table: Table, lines: list[str]) -> list[list[list[str]]]:
    """The body of drawn ``lines``, row by row, each a list of its physical lines' cells
    (stripped). A row starts where its first column is not empty: that column must not wrap
    and have no empty cell."""
    assert lines[0] == table.title
    assert lines[1][0] == "┏" and lines[3][0] == "┡" and lines[-1][0] == "└"
    assert all(line.count("┃") == len(table.columns) + 1 for line in lines[2:3])
    rows: list[list[list[str]]] = []
    for line in lines[4:-1]:
        if line[0] == "├":
            continue
        assert line[0] == "│" and line[-1] == "│"
        parts = line.split("│")[1:-1]
        assert len(parts) == len(table.columns)
        assert all(p[0] == " " and p[-1] == " " for p in parts)
        cells = [p.strip() for p in parts]
        if cells[0]:
            rows.append([])
        rows[-1].append(cells)
    return rows


def check_wrapped(table: Table, width: int) -> list[str]:
    """Draw ``table`` at ``width`` and check every cell from the drawn lines alone."""
    lines = table.lines(width)
    drawn = [cell_width(line) for line in lines[1:]]
    assert len(set(drawn)) == 1  # every rule and row as wide as the others
    minimum, natural = minimum_width(table), natural_width(table)
    assert drawn[0] == max(minimum, min(natural, width))
    if width >= minimum:
        assert all(cell_width(line) <= width for line in lines[1:])
    body = [r for r in table.rows if r is not None]
    back = read_back(table, lines)
    assert len(back) == len(body)
    for cells, physical in zip(body, back, strict=True):
        for k, (cell, col) in enumerate(zip(cells, table.columns, strict=True)):
            column = [p[k] for p in physical]
            if col.wrap:
                assert " ".join(column).split() == cell.split()
            else:  # never cut: all of it on the row's first line
                assert column[0] == cell.strip() and not any(column[1:])
    # sections where they were
    rules = [k for k, line in enumerate(lines) if line[0] == "├"]
    assert len(rules) == sum(r is None for r in table.rows)
    return lines


@pytest.mark.parametrize("width", [60, 70, 80, 100])
def test_dimension_table_wraps_its_meanings_only(width):
    table = dimension_table(result(SPECS / "fivebar_a.yaml"))
    assert minimum_width(table) == 70 < natural_width(table)
    lines = check_wrapped(table, width)
    if width < natural_width(table):
        assert len(lines) > len(table.lines(None))
    else:
        assert lines == table.lines(None)
    # the right-justified dim column
    for line in lines[4:-1]:
        if line[0] == "│":
            dim = line.split("│")[2]
            assert dim == " " * (len(dim) - len(dim.lstrip())) + dim.lstrip()
            assert not dim.strip() or dim.endswith(f"{dim.strip()} ")


def test_dimension_table_is_unchanged_when_wide_enough():
    table = dimension_table(result(SPECS / "stewart.yaml"))
    natural = natural_width(table)
    assert table.lines(natural) == table.lines(None) == table.lines(natural + 50)
    assert table.lines(natural - 1) != table.lines(None)


WORDS = [t for t in TOKENS if t and " " not in t and "┃" not in t] + [
    "rigid-body",
    "hyperstatic",
    "x" * 15,
    "中文中文中文中文",
]


def random_wrap_table(rng: np.random.Generator) -> Table:
    ncols = int(rng.integers(2, 6))
    # one-word headers: a header that wraps is not drawn wrapped (test_wrapped_header...)
    columns = [Column(f"k{ncols}")] + [
        Column(str(rng.choice(WORDS)), str(rng.choice(["left", "right"])), bool(rng.random() < 0.6))
        for _ in range(ncols - 1)
    ]
    table = Table("wrap", columns)
    for k in range(int(rng.integers(1, 8))):
        if k and rng.random() < 0.2:
            table.add_section()
        words = [[str(w) for w in rng.choice(WORDS, size=rng.integers(0, 9))] for _ in range(ncols - 1)]
        table.add_row(f"r{k}", *(" ".join(w) for w in words))
    return table


def test_random_tables_wrap_without_losing_or_cutting_words():
    rng = np.random.default_rng(0)
    wrapped = 0
    for _ in range(200):
        table = random_wrap_table(rng)
        natural = natural_width(table)
        for width in {int(w) for w in rng.integers(10, natural + 10, size=4)}:
            lines = check_wrapped(table, width)
            wrapped += len(lines) > len(table.lines(None))
    assert wrapped > 100


def test_wrapped_tables_still_match_rich_when_not_narrowed():
    rng = np.random.default_rng(1)
    for _ in range(50):
        table = random_wrap_table(rng)
        assert table.lines(natural_width(table)) == table.lines(None)
        assert_same_as_rich(table)


def test_wrapped_header_stays_inside_its_column():
    table = Table("t", [Column("k"), Column("a rather long header", wrap=True)])
    table.add_row("x", "some words that go on and on and on")
    assert minimum_width(table) == 20
    lines = table.lines(20)
    assert all(cell_width(line) <= 20 for line in lines)


@pytest.mark.parametrize("width", [1, 2, 3, 5, 8, 12, 20, 40])
def test_wrap_keeps_words_and_cuts_only_what_is_too_long(width):
    rng = np.random.default_rng(width)
    for _ in range(200):
        words = [str(w) for w in rng.choice(WORDS, size=rng.integers(0, 12))]
        text = (" " * int(rng.integers(1, 3))).join(words)
        lines = _wrap(text, width)
        assert lines and (lines != [""] or not words)
        if width >= 2:  # a 2-column character cannot fit in 1
            assert all(cell_width(line) <= width for line in lines)
        pieces = [p for line in lines for p in line.split()]
        assert "".join(pieces) == "".join(words)
        # a word that fits stays whole; a longer one becomes pieces of at most width
        k = 0
        for word in words:
            if cell_width(word) <= width:
                assert pieces[k] == word
                k += 1
            else:
                cut = ""
                while cut != word:
                    assert width < 2 or cell_width(pieces[k]) <= width
                    assert len(pieces[k]) == 1 or cell_width(pieces[k]) <= width
                    cut += pieces[k]
                    k += 1
        assert k == len(pieces)
        # greedy: the next line's first word would not have fitted
        for a, b in zip(lines, lines[1:], strict=False):
            assert cell_width(a) + 1 + cell_width(b.split()[0]) > width


def test_wrap_cuts_a_long_word_into_full_pieces():
    assert _wrap("abcdefghij", 4) == ["abcd", "efgh", "ij"]
    assert _wrap("ab abcdefghij c", 4) == ["ab", "abcd", "efgh", "ij c"]
    assert _wrap("中文中文中", 4) == ["中文", "中文", "中"]
    assert _wrap("中文中文中", 3) == ["中", "文", "中", "文", "中"]
    assert _wrap("e\u0301e\u0301e\u0301", 2) == ["e\u0301e\u0301", "e\u0301"]  # accents stay on their letter
    assert _wrap("", 5) == [""] and _wrap("   ", 5) == [""]


# --- output width -------------------------------------------------------------------------------


class _Pipe:
    def isatty(self) -> bool:
        return False


class _Tty:
    def isatty(self) -> bool:
        return True

    def fileno(self) -> int:
        return 1


def test_output_width_takes_columns(monkeypatch):
    monkeypatch.setenv("COLUMNS", "57")
    assert output_width() == 57
    monkeypatch.setattr(sys, "stdout", _Tty())
    monkeypatch.setattr(
        render.os, "get_terminal_size", lambda fd: pytest.fail("COLUMNS set: no terminal asked")
    )
    assert output_width() == 57


def test_output_width_of_a_file_is_120(monkeypatch):
    for columns in ("57", "300"):
        monkeypatch.setenv("COLUMNS", columns)
        assert output_width(to_file=True) == 120
    monkeypatch.delenv("COLUMNS")
    assert output_width(True) == 120


def test_output_width_of_a_pipe_is_80(monkeypatch):
    monkeypatch.delenv("COLUMNS")
    monkeypatch.setattr(sys, "stdout", _Pipe())
    assert output_width() == 80
    for bad in ("", "0", "-5", "abc", "7.5"):
        monkeypatch.setenv("COLUMNS", bad)
        assert output_width() == 80


def test_output_width_of_a_terminal(monkeypatch):
    monkeypatch.delenv("COLUMNS")
    monkeypatch.setattr(sys, "stdout", _Tty())
    monkeypatch.setattr(render.os, "get_terminal_size", lambda fd: render.os.terminal_size((99, 30)))
    assert output_width() == 99

    def no_terminal(fd):
        raise OSError(25, "Inappropriate ioctl for device")

    monkeypatch.setattr(render.os, "get_terminal_size", no_terminal)
    assert output_width() == 80


# --- render_tables and render_matrices -----------------------------------------------------------

NUMBER = r"[-+0-9.e]+"


@pytest.mark.parametrize("spec", SPEC_FILES, ids=lambda p: p.stem)
def test_render_tables(spec):
    r = result(spec)
    text = render_tables(r, 80)
    assert text.endswith("\n") and "\n\n" not in text
    lines = text.splitlines()
    assert f"{r.name}: subspace dimensions" in lines and f"{r.name}: manipulability eigenvalues" in lines
    assert lines == dimension_table(r).lines(80) + eigenvalue_table(r).lines(80) + [lines[-1]]
    m = re.fullmatch(
        rf"rank tolerance 1e-09 × scale ({NUMBER}); closest decision margin ({NUMBER})", lines[-1]
    )
    assert m, lines[-1]
    assert_allclose(float(m[1]), r.analysis.scale, rtol=5e-4)
    assert_allclose(float(m[2]), r.analysis.margin, rtol=5e-3)
    assert render_tables(r, None).splitlines()[-1] == lines[-1]


def test_render_tables_summary_of_another_tolerance_and_an_infinite_margin():
    r = manipcli.analyze(SPECS / "fivebar_a.yaml", tol=1e-6)
    assert render_tables(r).splitlines()[-1].startswith("rank tolerance 1e-06 × scale ")
    r = dataclasses.replace(r, analysis=dataclasses.replace(r.analysis, margin=math.inf))
    assert render_tables(r).splitlines()[-1].endswith("; closest decision margin ∞")


def body_cells(lines: list[str]) -> list[list[str]]:
    return [[c.strip() for c in line.split("│")[1:-1]] for line in lines[4:-1] if line[0] == "│"]


@pytest.mark.parametrize("spec", SPEC_FILES, ids=lambda p: p.stem)
def test_eigenvalue_table_numbers(spec):
    r = result(spec)
    rows = body_cells(eigenvalue_table(r).lines(None))
    for name, (title, eq) in INDEX_TITLES.items():
        ix = r.indices[name]
        start = [k for k, row in enumerate(rows) if row[0] == title]
        assert len(start) == 1
        mine = [rows[start[0]], *itertools.takewhile(lambda row: row[0] == "", rows[start[0] + 1 :])]
        assert mine[0][1] == eq
        inf = [row for row in mine if row[2] == "∞"]
        assert len(inf) == ix.infinite and all(row[3] == "∞" and row[4] == "infinite" for row in inf)
        finite = [row for row in mine if row[2] not in ("∞", "–")]
        lam = np.array([float(row[2]) for row in finite])
        assert_allclose(lam, ix.eigenvalues, rtol=5e-6, atol=0)
        assert_allclose(
            np.array([float(row[3]) for row in finite]), np.sqrt(ix.eigenvalues), rtol=5e-6, atol=0
        )
        assert [row[4] == "zero" for row in finite] == [v == 0.0 for v in ix.eigenvalues]
        if not mine[1:] and not inf and not finite:
            assert mine[0][2:] == ["–", "–", "no eigenvalues"]


@pytest.mark.parametrize("spec", SPEC_FILES, ids=lambda p: p.stem)
def test_render_matrices(spec):
    data = matrix_data(spec)
    text = render_matrices(data)
    assert text.endswith("\n")
    lines = text.splitlines()
    assert lines[0] == f"{data['name']}: assembled matrices"
    k = 1
    for key in MATRIX_KEYS:
        block = data[key]
        rows, cols = len(block["rows"]), len(block["cols"])
        if not rows or not cols:
            assert lines[k] == f"{MATRIX_TITLES[key]}: empty ({rows}x{cols})"
            k += 1
            continue
        drawn = lines[k : k + rows + 5]
        assert drawn == matrix_table(MATRIX_TITLES[key], block).lines(None)
        assert [c.strip() for c in drawn[2].split("┃")[1:-1]] == ["", *block["cols"]]
        cells = body_cells(drawn)
        assert [row[0] for row in cells] == block["rows"]
        values = np.array([[float(c) for c in row[1:]] for row in cells])
        want = np.array(block["data"], dtype=float)
        assert_allclose(values, want, rtol=5e-4, atol=0)
        assert np.array_equal(values == 0, want == 0)
        k += rows + 5
    assert k == len(lines)
    assert render_matrices(data, 30) == text  # matrices never wrap


def test_render_matrices_reports_empty_blocks():
    data = matrix_data(SPECS / "fourbar_fig1b.yaml")  # no passive joint: J_p has no columns
    assert (len(data["J_p"]["rows"]), len(data["J_p"]["cols"])) == (4, 0)
    text = render_matrices(data)
    assert "J_p = H J~, passive columns: empty (4x0)\n" in text
    assert text.count(": empty (") == 1
    no_rows = dict(data, G={**data["G"], "rows": [], "data": []})
    assert (
        render_matrices(no_rows).splitlines()[-1]
        == f"{MATRIX_TITLES['G']}: empty (0x{len(data['G']['cols'])})"
    )
