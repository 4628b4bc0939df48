"""The text tables of ``manip analyze`` and ``manip matrices`` (``manipcli.render``, drawn by rich),
checked from the drawn text alone.

* The numbers of the eigenvalue table and of every matrix table, read back from the text, are the
  analysis's (numpy.testing); the summary line gives the tolerance, scale and margin.
* The dimension table at every width from 40 to 140: no line wider than asked once the table can
  be that narrow (drawn wider, never cut, when it cannot), each key, count and paper symbol whole
  on its row's first line, the words of each wrapped meaning read back in order.
* Names from the file are text: markup-like names are printed as written, characters that are
  not printable are escaped, a long title stays on one line.
* The text does not depend on the terminal (TERM, COLUMNS, NO_COLOR, FORCE_COLOR, a tty): no
  escape codes, the same bytes.
* ``output_width``.
"""

from __future__ import annotations

import functools
import itertools
import math
import os
import pty
import re
import subprocess
import sys
from dataclasses import dataclass, field, replace

import numpy as np
import pytest
from numpy.testing import assert_allclose
from rich.cells import cell_len

import manipcli
from manipcli import terminal
from manipcli.render import (
    INDEX_TITLES,
    MATRIX_TITLES,
    MOBILITY_ROWS,
    STATICS_ROWS,
    dimension_table,
    eigenvalue_table,
    matrix_table,
    render_matrices,
    render_tables,
)
from manipcli.result import matrices_dict
from manipcli.terminal import output_width

from conftest import ROOT, SPEC_FILES, SPECS

MATRIX_KEYS = ("J_tilde", "G_tilde", "H", "J_a", "J_p", "G")
DIMENSION_ROWS = MOBILITY_ROWS + STATICS_ROWS
DIMENSION_HEADERS = ["subspace", "dim", "paper", "meaning"]
EIGENVALUE_HEADERS = ["index", "paper", "λ", "√λ (semi-axis)", "note"]


@functools.cache
def result(path):
    return manipcli.analyze(path)


@functools.cache
def matrix_data(path):
    loaded = manipcli.load(path)
    return matrices_dict(manipcli.matrices(loaded), loaded.mechanism.name, loaded.file)


class Renamed:
    """``result`` under another name (which the file format may not allow)."""

    def __init__(self, result, name: str) -> None:
        self._result = result
        self.name = name

    def __getattr__(self, attr):
        return getattr(self._result, attr)


# --- reading the drawn text back ------------------------------------------------------------------


@dataclass
class Drawn:
    """One table read back from text: its title, header cells, and body lines' cells (stripped);
    ``rows`` groups the body lines into rows (a row starts where its first cell is not empty),
    ``sections`` counts the rules between sections."""

    title: str
    lines: list[str]
    header: list[str] = field(default_factory=list)
    body: list[list[str]] = field(default_factory=list)
    raw: list[list[str]] = field(default_factory=list)  # body cells with their padding
    sections: int = 0

    @property
    def width(self) -> int:
        return cell_len(self.lines[1])

    @property
    def rows(self) -> list[list[list[str]]]:
        rows: list[list[list[str]]] = []
        for cells in self.body:
            if cells[0] or not rows:
                rows.append([])
            rows[-1].append(cells)
        return rows


def split(line: str, edge: str) -> list[str]:
    assert line[0] == edge and line[-1] == edge, line
    parts = line.split(edge)[1:-1]
    assert all(p[:1] == " " and p[-1:] == " " for p in parts), line  # one space of padding
    return parts


@dataclass(frozen=True)
class Box:
    """The characters that start each kind of line of a drawn table."""

    top: str
    head: str
    head_rule: str
    body: str
    rule: str
    bottom: str


UNICODE_BOX = Box("┏", "┃", "┡", "│", "├", "└")
ASCII_BOX = Box("+-", "|", "+=", "|", "+-", "+-")  # rich's ASCII_DOUBLE_HEAD


def read_tables(text: str, box: Box = UNICODE_BOX) -> tuple[list[Drawn], list[str]]:
    """The tables drawn in ``text`` and its other lines (explanations, empty matrices)."""
    lines = text.splitlines()
    tables: list[Drawn] = []
    other: list[str] = []
    k = 0
    while k < len(lines):
        if k + 2 >= len(lines) or not lines[k + 1].startswith(box.top) or not lines[k + 2].startswith(box.head):
            other.append(lines[k])
            k += 1
            continue
        start, k = k, k + 2
        table = Drawn(lines[start], [])
        header: list[list[str]] = []
        while lines[k].startswith(box.head):
            header.append([c.strip() for c in split(lines[k], box.head)])
            k += 1
        table.header = [" ".join(c for c in column if c) for column in zip(*header, strict=True)]
        assert lines[k].startswith(box.head_rule), lines[k]
        k += 1
        while True:
            line = lines[k]
            if line.startswith(box.bottom) and (k + 1 == len(lines) or not lines[k + 1].startswith(box.body)):
                break
            if line.startswith(box.rule):
                table.sections += 1
            else:
                table.raw.append(split(line, box.body))
                table.body.append([p.strip() for p in table.raw[-1]])
            k += 1
        table.lines = lines[start : k + 1]
        assert len({cell_len(line) for line in table.lines[1:]}) == 1, table.lines  # all as wide
        assert all(len(cells) == len(table.header) for cells in table.body)
        tables.append(table)
        k += 1
    return tables, other


def paragraphs(lines: list[str]) -> list[str]:
    """Lines of explanation joined into their paragraphs (a continuation line starts with two spaces)."""
    out: list[str] = []
    for line in lines:
        if line.startswith("  ") and out:
            out[-1] += " " + line.strip()
        else:
            out.append(line)
    return out


def drawn_dimensions(r, width) -> Drawn:
    tables, other = read_tables(render_tables(r, width))
    assert len(tables) == 2 + (r.closure is not None) + (r.compliance is not None) and len(paragraphs(other)) >= 4  # the closure and compliance tables
    return tables[0]


@functools.cache
def natural_dimensions(spec) -> Drawn:
    return drawn_dimensions(result(spec), None)


# --- render_tables ---------------------------------------------------------------------------------

NUMBER = r"[-+0-9.e]+"


RANK_DECISIONS = re.compile(
    rf"rank decisions: singular values at or below tolerance ({NUMBER}) × scale ({NUMBER}) = ({NUMBER}) "
    r"count as zero \(scale: the largest singular value of the constraint, at least 1, with lengths in "
    rf"units of the mechanism's size ({NUMBER})( [^ )]+)?\)"
)
MARGIN = re.compile(
    rf"closest decision margin ({NUMBER}): the singular value nearest the threshold is ({NUMBER}) times "
    r"above or below it \(under 100: a warning\)"
)


def summary(text: str) -> tuple[re.Match, re.Match]:
    """The two paragraphs of the rank summary that end the tables, matched."""
    *_, decisions, margin = paragraphs(read_tables(text)[1])
    m, n = RANK_DECISIONS.fullmatch(decisions), MARGIN.fullmatch(margin)
    assert m and n, (decisions, margin)
    return m, n


@pytest.mark.parametrize("spec", SPEC_FILES, ids=lambda p: p.stem)
def test_render_tables(spec):
    r = result(spec)
    text = render_tables(r, 80)
    assert text.endswith("\n") and "\n\n" not in text
    assert not any(line != line.rstrip() for line in text.splitlines())
    (dims, eigen, *more), other = read_tables(text)  # the compliance table, then the closure table
    want = ([] if r.compliance is None else [f"{r.name}: compliance"]) + ([] if r.closure is None else [f"{r.name}: friction and closure"])
    assert [t.title for t in more] == want
    assert dims.title == f"{r.name}: subspace dimensions"
    unit = r.mechanism.length_unit  # only the examples with URDF limbs have one: m
    assert eigen.title == f"{r.name}: manipulability eigenvalues" + ("" if unit is None else f" (lengths in {unit})")
    assert (dims.header, eigen.header) == (DIMENSION_HEADERS, EIGENVALUE_HEADERS)
    assert all(cell_len(line) <= 80 for line in other)  # the explanations wrap
    decisions, margin = summary(text)
    assert decisions[1] == "1e-09"
    assert_allclose(float(decisions[2]), r.analysis.scale, rtol=5e-4)
    assert_allclose(float(decisions[3]), r.analysis.tol * r.analysis.scale, rtol=5e-4)
    assert_allclose(float(decisions[4]), r.assembly.length_scale, rtol=5e-4)
    assert decisions[5] == (None if unit is None else f" {unit}")  # the length unit, where there is one
    assert margin[1] == margin[2]
    assert_allclose(float(margin[1]), r.analysis.margin, rtol=5e-3)
    assert paragraphs(read_tables(render_tables(r, None))[1])[-2:] == [decisions[0], margin[0]]
    # the counts of the dimension table
    counts = {**r.mobility, **r.statics}
    assert [(row[0][0], int(row[0][1])) for row in dims.rows] == [
        (key, counts[key]) for key, _, _ in DIMENSION_ROWS
    ]
    assert [row[0][2] for row in dims.rows] == [symbol for _, symbol, _ in DIMENSION_ROWS]
    assert dims.sections == 1 and eigen.sections == len(INDEX_TITLES) - 1


def test_render_tables_summary_of_another_tolerance_and_an_infinite_margin():
    r = manipcli.analyze(SPECS / "fivebar_a.yaml", tol=1e-6)
    decisions, _ = summary(render_tables(r))
    assert decisions[1] == "1e-06"
    r = replace(r, analysis=replace(r.analysis, margin=math.inf))
    last = paragraphs(read_tables(render_tables(r))[1])[-1]
    assert last == "closest decision margin ∞: no decision had a singular value other than an exact zero"


@pytest.mark.parametrize("spec", SPEC_FILES, ids=lambda p: p.stem)
def test_eigenvalue_table_numbers(spec):
    r = result(spec)
    eigen = read_tables(render_tables(r, None))[0][1]
    rows = eigen.body
    assert [row[0] for row in rows if row[0]] == [title for title, _ in INDEX_TITLES.values()]
    for name, (title, eq) in INDEX_TITLES.items():
        ix = r.indices[name]
        start = [k for k, row in enumerate(rows) if row[0] == title]
        assert len(start) == 1
        mine = [rows[start[0]], *itertools.takewhile(lambda row: row[0] == "", rows[start[0] + 1 :])]
        assert mine[0][1] == eq and not any(row[1] for row in mine[1:])
        inf = [row for row in mine if row[2] == "∞"]
        assert len(inf) == ix.infinite and all(row[3] == "∞" and row[4] == "infinite" for row in inf)
        finite = [row for row in mine if row[2] not in ("∞", "–")]
        lam = np.array([float(row[2]) for row in finite])
        assert_allclose(lam, ix.eigenvalues, rtol=5e-6, atol=0)
        assert_allclose(
            np.array([float(row[3]) for row in finite]), np.sqrt(ix.eigenvalues), rtol=5e-6, atol=0
        )
        assert [row[4] == "zero" for row in finite] == [v == 0.0 for v in ix.eigenvalues]
        if not inf and not finite:
            assert mine == [[title, eq, "–", "–", "no eigenvalues"]]
    # numbers are right-justified: their cells end one space before the border
    for parts in eigen.raw:
        for part in parts[2:4]:
            assert part == " " * (len(part) - len(part.strip()) - 1) + part.strip() + " "


def test_eigenvalue_and_matrix_tables_do_not_wrap_at_any_width():
    r = result(SPECS / "stewart.yaml")
    eigen = read_tables(render_tables(r, None))[0][1]
    for width in (1, 20, 40, eigen.width - 1, 80):
        assert read_tables(render_tables(r, width))[0][1].lines == eigen.lines


# --- the dimension table at every width ------------------------------------------------------------


def narrowest(table: Drawn) -> int:
    """How narrow the dimension table ``table`` (drawn unwrapped) can get: its meaning column
    down to the longest word of a meaning or of its header."""
    longest_meaning = max(cell_len(row[3]) for row in table.body)
    longest_word = max(cell_len(w) for row in [*table.body, table.header] for w in row[3].split())
    return table.width - longest_meaning + longest_word


def check_dimensions(spec, width: int | None) -> Drawn:
    r = result(spec)
    natural = natural_dimensions(spec)
    assert len(natural.rows) == len(DIMENSION_ROWS) and all(len(row) == 1 for row in natural.rows)
    table = drawn_dimensions(r, width)
    minimum = narrowest(natural)
    assert minimum < natural.width
    want = natural.width if width is None else max(minimum, min(natural.width, width))
    assert table.width == want
    if width is not None and width >= minimum:
        assert all(cell_len(line) <= width for line in table.lines[1:])
    if width is not None and width < minimum:  # drawn wider, never cut
        assert len(table.lines[1]) == minimum
    assert table.title == natural.title and table.header == DIMENSION_HEADERS
    assert len(table.rows) == len(DIMENSION_ROWS) and table.sections == 1
    for (key, symbol, meaning), row in zip(DIMENSION_ROWS, table.rows, strict=True):
        first, *rest = row
        # never cut: the key, its count and symbol whole on the row's first line
        assert first[:3] == [key, str({**r.mobility, **r.statics}[key]), symbol]
        assert not any(cells[:3] != ["", "", ""] for cells in rest)
        # the meaning's words, in order
        assert " ".join(cells[3] for cells in row).split() == meaning.split()
    # the dim column right-justified
    for parts in table.raw:
        if parts[1].strip():
            assert parts[1].endswith(f"{parts[1].strip()} ")
    return table


@pytest.mark.parametrize("width", range(40, 141))
def test_dimension_table_wraps_its_meanings_only(width):
    table = check_dimensions(SPECS / "fivebar_a.yaml", width)
    natural = natural_dimensions(SPECS / "fivebar_a.yaml")
    assert narrowest(natural) == 69 and natural.width == 94
    if width < natural.width:
        assert len(table.lines) > len(natural.lines)
    else:
        assert table.lines == natural.lines
    for key, _, _ in DIMENSION_ROWS:  # every key on one line
        assert sum(line.startswith(f"│ {key} ") for line in table.lines) == 1


@pytest.mark.parametrize("spec", SPEC_FILES, ids=lambda p: p.stem)
def test_dimension_table_of_every_example(spec):
    for width in (None, 1, 40, 75, 90, 140):
        check_dimensions(spec, width)


def test_dimension_table_is_unchanged_when_wide_enough():
    r = result(SPECS / "stewart.yaml")
    natural = drawn_dimensions(r, None)
    assert drawn_dimensions(r, natural.width).lines == natural.lines
    assert drawn_dimensions(r, natural.width + 50).lines == natural.lines
    assert drawn_dimensions(r, natural.width - 1).lines != natural.lines


def test_the_tables_are_rich_tables():
    r = result(SPECS / "fivebar_a.yaml")
    from rich.table import Table

    tables = [dimension_table(r), eigenvalue_table(r)]
    block = matrix_data(SPECS / "fivebar_a.yaml")["J_a"]
    tables.append(matrix_table(MATRIX_TITLES["J_a"], block))
    assert all(isinstance(t, Table) for t in tables)
    assert [len(t.columns) for t in tables] == [4, 5, len(block["cols"]) + 1]
    assert [t.row_count for t in tables[:2]] == [
        len(DIMENSION_ROWS),
        sum(max(1, r.indices[n].infinite + len(r.indices[n].eigenvalues)) for n in INDEX_TITLES),
    ]


# --- render_matrices -------------------------------------------------------------------------------


@pytest.mark.parametrize("spec", SPEC_FILES, ids=lambda p: p.stem)
def test_render_matrices(spec):
    data = matrix_data(spec)
    text = render_matrices(data)
    assert text.endswith("\n")
    tables, other = read_tables(text)
    assert other[0] == f"{data['name']}: assembled matrices"
    drawn = iter(tables)
    empty = []
    for key in MATRIX_KEYS:
        block = data[key]
        rows, cols = len(block["rows"]), len(block["cols"])
        if not rows or not cols:
            empty.append(f"{MATRIX_TITLES[key]}: empty ({rows}x{cols})")
            continue
        table = next(drawn)
        assert table.title == MATRIX_TITLES[key]
        assert table.header == ["", *block["cols"]]
        assert len(table.body) == rows and table.sections == 0  # one line a row: nothing wraps
        assert [row[0] for row in table.body] == block["rows"]
        values = np.array([[float(c) for c in row[1:]] for row in table.body])
        want = np.array(block["data"], dtype=float)
        assert_allclose(values, want, rtol=5e-4, atol=0)
        assert np.array_equal(values == 0, want == 0)
    assert next(drawn, None) is None and other[1:] == empty
    # narrower than a matrix: in blocks of whole columns, which give the matrix back in order
    narrow, _ = read_tables(render_matrices(data, 30))
    for key in MATRIX_KEYS:
        block = data[key]
        parts = [t for t in narrow if t.title.startswith(MATRIX_TITLES[key])]
        if not block["rows"] or not block["cols"]:
            assert parts == []
            continue
        n = len(block["cols"])
        if len(parts) > 1:
            assert [t.title for t in parts][0] == f"{MATRIX_TITLES[key]}, columns 1-{len(parts[0].header) - 1} of {n}"
        assert sum((t.header[1:] for t in parts), []) == block["cols"]
        for t in parts:
            assert [row[0] for row in t.body] == block["rows"] and t.sections == 0
        values = np.hstack([np.array([[float(c) for c in row[1:]] for row in t.body]) for t in parts])
        assert_allclose(values, np.array(block["data"], dtype=float), rtol=5e-4, atol=0)


def test_render_matrices_reports_empty_blocks():
    data = matrix_data(SPECS / "fourbar_fig1b.yaml")  # no passive joint: J_p has no columns
    assert (len(data["J_p"]["rows"]), len(data["J_p"]["cols"])) == (4, 0)
    text = render_matrices(data)
    assert "J_p = H J~, passive columns (constraint velocities per passive joint): empty (4x0)\n" in text
    assert text.count(": empty (") == 1
    no_rows = dict(data, G={**data["G"], "rows": [], "data": []})
    assert (
        render_matrices(no_rows).splitlines()[-1]
        == f"{MATRIX_TITLES['G']}: empty (0x{len(data['G']['cols'])})"
    )


def test_a_title_wider_than_its_table_stays_on_one_line():
    block = {"rows": ["r"], "cols": ["c"], "data": [[1.0]]}
    data = {**{k: {"rows": [], "cols": [], "data": []} for k in MATRIX_KEYS}, "name": "n", "G": block}
    (table,), _ = read_tables(render_matrices(data))
    assert table.title == MATRIX_TITLES["G"] and cell_len(table.title) > table.width
    assert table.body == [["r", "1"]]
    name = "a-very-long-mechanism-name-" * 8
    (dims, eigen), _ = read_tables(render_tables(Renamed(result(SPECS / "fivebar_a.yaml"), name), 80))
    assert dims.title == f"{name}: subspace dimensions" and dims.width == 80
    assert eigen.title == f"{name}: manipulability eigenvalues"


# --- names from the file -------------------------------------------------------------------------

MARKUP = [
    "[red]z",
    "x [/bold] y",
    "[/]",
    "[link=http://x]y[/link]",
    "\\[escaped]",
    "[bold red]a[/]",
    ":smile: :thumbs_up:",
]


@pytest.mark.parametrize("name", MARKUP)
def test_markup_like_names_are_printed_as_written(name):
    r = Renamed(result(SPECS / "fivebar_a.yaml"), name)
    tables, _ = read_tables(render_tables(r, 80))
    assert [t.title for t in tables] == [
        f"{name}: subspace dimensions",
        f"{name}: manipulability eigenvalues",
    ]
    data = matrix_data(SPECS / "fivebar_a.yaml")
    block = data["J_a"]
    renamed = {
        **data,
        "name": name,
        "J_a": {
            **block,
            "rows": [f"{name}{k}" for k in range(len(block["rows"]))],
            "cols": [name] * len(block["cols"]),
        },
    }
    text = render_matrices(renamed)
    assert text.splitlines()[0] == f"{name}: assembled matrices"
    j_a = next(t for t in read_tables(text)[0] if t.title == MATRIX_TITLES["J_a"])
    assert j_a.header == ["", *[name] * len(block["cols"])]
    assert [row[0] for row in j_a.body] == [f"{name}{k}" for k in range(len(block["rows"]))]


def test_markup_like_names_from_a_file(tmp_path):
    text = (SPECS / "fivebar_a.yaml").read_text()
    assert "name: fivebar-a" in text
    path = tmp_path / "markup.yaml"
    path.write_text(text.replace("name: fivebar-a", 'name: "x [/bold] y [red]z"'))
    out = render_tables(manipcli.analyze(path))
    assert out.splitlines()[0] == "x [/bold] y [red]z: subspace dimensions"


UNPRINTABLE = {
    "a\nname": "a\\nname",
    "tab\there": "tab\\there",
    "cr\rlf": "cr\\rlf",
    "esc\x1b[31mred": "esc\\x1b[31mred",
    "bidi\u202eevil\u202c": "bidi\\u202eevil\\u202c",
    "nel\x85ls\u2028": "nel\\x85ls\\u2028",
    "bell\x07nul\x00": "bell\\x07nul\\x00",
}


@pytest.mark.parametrize("name", list(UNPRINTABLE), ids=ascii)
def test_unprintable_names_are_escaped(name):
    shown = UNPRINTABLE[name]
    r = Renamed(result(SPECS / "fivebar_a.yaml"), name)
    text = render_tables(r, 80)
    assert all(line.isprintable() for line in text.splitlines())
    tables, _ = read_tables(text)
    assert [t.title for t in tables] == [
        f"{shown}: subspace dimensions",
        f"{shown}: manipulability eigenvalues",
    ]
    data = matrix_data(SPECS / "fivebar_a.yaml")
    block = data["G"]
    rows = [name, *block["rows"][1:]]
    cols = [f"{name}{k}" for k in range(len(block["cols"]))]
    text = render_matrices({**data, "name": name, "G": {**block, "rows": rows, "cols": cols}})
    assert all(line.isprintable() for line in text.splitlines())
    assert text.splitlines()[0] == f"{shown}: assembled matrices"
    g = next(t for t in read_tables(text)[0] if t.title == MATRIX_TITLES["G"])
    assert g.header == ["", *(f"{shown}{k}" for k in range(len(cols)))]
    assert [row[0] for row in g.body] == [shown, *block["rows"][1:]]
    assert len(g.body) == len(rows)


# --- the terminal does not matter ----------------------------------------------------------------

ENVIRONMENTS = [
    {},
    {"TERM": "xterm-256color", "COLORTERM": "truecolor", "NO_COLOR": None},
    {"FORCE_COLOR": "1", "TERM": "xterm-256color", "NO_COLOR": None},
    {"FORCE_COLOR": "", "TERM": "dumb"},
    {"TTY_COMPATIBLE": "1", "TTY_INTERACTIVE": "1", "CLICOLOR_FORCE": "1", "NO_COLOR": None},
    {"COLUMNS": "20", "LINES": "5", "TERM": "unknown"},
    {"COLUMNS": "300", "TERM": None, "NO_COLOR": None},
    {"JUPYTER_COLUMNS": "30", "FORCE_COLOR": "3"},
]


def outputs() -> str:
    """Tables of two examples at several widths, their matrices, a name with markup and emoji codes."""
    fivebar, stewart = SPECS / "fivebar_a.yaml", SPECS / "stewart.yaml"
    parts = [render_tables(result(fivebar), w) for w in (None, 50, 80)]
    parts.append(render_tables(Renamed(result(stewart), "[bold]b[/bold] :smile:"), 120))
    parts += [render_matrices(matrix_data(fivebar)), render_matrices(matrix_data(stewart))]
    return "\f".join(parts)


reference_outputs = functools.cache(outputs)  # in the environment of conftest


@pytest.mark.parametrize(
    "env", ENVIRONMENTS, ids=lambda e: " ".join(f"{k}={v}" for k, v in e.items()) or "conftest"
)
def test_the_output_does_not_depend_on_the_terminal(monkeypatch, env):
    reference = reference_outputs()
    assert "\x1b" not in reference and "😄" not in reference and ":smile:" in reference
    for key, value in env.items():
        if value is None:
            monkeypatch.delenv(key, raising=False)
        else:
            monkeypatch.setenv(key, value)
    assert outputs() == reference


def test_the_output_does_not_depend_on_a_real_terminal(tmp_path):
    """In another process whose standard output is a pseudo-terminal, with colour forced."""
    out = tmp_path / "tables.txt"
    code = (
        "import sys\n"
        "sys.path[:0] = [sys.argv[2], sys.argv[2] + '/tests']\n"
        "import test_render\n"
        "open(sys.argv[1], 'w', encoding='utf-8').write(test_render.outputs())\n"
    )
    env = {
        **os.environ,
        "FORCE_COLOR": "1",
        "TERM": "xterm-256color",
        "COLORTERM": "truecolor",
        "PYTHONPATH": str(ROOT),
    }
    env.pop("NO_COLOR", None)
    env.pop("COLUMNS", None)
    leader, follower = pty.openpty()
    try:
        done = subprocess.run(
            [sys.executable, "-c", code, str(out), str(ROOT)],
            stdin=subprocess.DEVNULL,
            stdout=follower,
            stderr=subprocess.PIPE,
            env=env,
            text=True,
            timeout=120,
        )
    finally:
        os.close(follower)
        os.close(leader)
    assert done.returncode == 0, done.stderr
    assert out.read_text(encoding="utf-8") == reference_outputs()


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
        terminal.os, "get_terminal_size", lambda fd: pytest.fail("COLUMNS set: no terminal asked")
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
    monkeypatch.setattr(terminal.os, "get_terminal_size", lambda fd: terminal.os.terminal_size((99, 30)))
    assert output_width() == 99

    def no_terminal(fd):
        raise OSError(25, "Inappropriate ioctl for device")

    monkeypatch.setattr(terminal.os, "get_terminal_size", no_terminal)
    assert output_width() == 80
