"""Rendering results for people: text tables of dimensions, eigenvalues, principal axes and matrices.

The tables are rich tables (``rich.table.Table``, its default box: a heavy head, light body),
rendered into a string by a console that ignores the terminal: no colour, style or control codes,
no emoji codes, no highlighting, whatever ``TERM``, ``NO_COLOR``, ``FORCE_COLOR`` or ``COLUMNS``
say, so that the same result always gives the same text. Every cell and title is a
``rich.text.Text``, never console markup, so a name from the file (``[red]x``) is printed as
written; characters that are not printable (a line break or tab in a name) are shown escaped, as
in the error messages, so that a cell stays on its line.

Text is written for the encoding of the stream it goes to (:class:`Glyphs`): where that
encoding can write every box line and symbol the tables use (UTF-8), they are drawn as they
are; otherwise (``cp1252``, ``ascii``) the whole output is ASCII: ``+-|=`` box lines, ``lambda``,
``sqrt``, ``inf``, ``Gamma``, ``^T``. Names from the file keep the characters the stream can
encode and escape the others (``\\u03bb``).

Only the free-text "meaning" column of the dimension table and the lines of explanation under
the tables wrap. Keys, symbols and numbers are never cut, wrapped or ellipsised: a table that
cannot be made as narrow as asked is drawn wider, and a title wider than its table stays on one
line. This module imports rich: only the code that prints tables imports it (``manip analyze``
in JSON, ``manip validate`` do not).
"""

from __future__ import annotations

import codecs
import io
import math
import textwrap
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np
from rich import box
from rich.cells import cell_len
from rich.console import Console
from rich.table import Table
from rich.text import Text

from . import registry
from .analysis import DEFAULT_TOL, INDEX_NAMES, KINEMATIC_INDICES
from .result import MATRIX_KEYS, Result, clean, escaping_for
from .source import printable

if TYPE_CHECKING:  # pragma: no cover
    from .poses import Poses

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
INDEX_TITLES = registry.INDEX_TITLES  # each index: its title, its name in the paper
EIGENVALUE_HEADERS = ("index", "paper", "λ", "√λ (semi-axis)", "note")
FORCE_INDICES = registry.FORCE_INDICES
MATRIX_TITLES = {
    "J_tilde": "J~ (contact frame velocities per joint)",
    "G_tilde": "G~ (object wrench per contact force)",
    "H": "H (selected constraint components)",
    "J_a": "J_a = H J~, actuated columns (constraint velocities per actuated joint)",
    "J_p": "J_p = H J~, passive columns (constraint velocities per passive joint)",
    "G": "G (object wrench per constraint force), G^T = H G~^T",
}

ASCII_SYMBOLS = (
    ("√λ", "sqrt(lambda)"),
    ("λ", "lambda"),
    ("√", "sqrt"),
    ("∞", "inf"),
    ("–", "-"),
    ("×", "x"),
    ("·", "*"),
    ("Γ", "Gamma"),
    ("ᵀ", "^T"),
    ("∩", "cap"),
    ("²", "^2"),
    ("‖", "|"),
    ("\u0307", "dot"),  # the dot of q̇, u̇
    ("τ", "tau"),
)
"""The symbols of the tables and how they are written in ASCII, in the order they are replaced."""

UNICODE_BOX = box.HEAVY_HEAD
ASCII_BOX = box.ASCII_DOUBLE_HEAD
UNICODE_ALPHABET = "".join(sorted({c for symbol, _ in ASCII_SYMBOLS for c in symbol} | set(str(UNICODE_BOX)) - set(" \n")))
"""Every character other than ASCII that the tables may write of their own (names aside)."""


# --- characters ---------------------------------------------------------------------------------


def _encodes(text: str, encoding: str) -> bool:
    return escaping_for(text, encoding) is None


def to_ascii(text: str) -> str:
    """The tables' own ``text`` in ASCII (:data:`ASCII_SYMBOLS`); anything else escaped."""
    for symbol, plain in ASCII_SYMBOLS:
        text = text.replace(symbol, plain)
    return text.encode("ascii", "backslashreplace").decode("ascii")


@dataclass(frozen=True)
class Glyphs:
    """The characters of one text output: ``unicode`` box lines and symbols, or ASCII ones; the
    names from the file keep what ``encoding`` can write and escape the rest."""

    encoding: str = "utf-8"
    unicode: bool = True

    @classmethod
    def of(cls, encoding: str | None) -> Glyphs:
        """The glyphs for a stream of ``encoding`` (``None``: UTF-8): Unicode when it can encode
        all of :data:`UNICODE_ALPHABET`, else ASCII; an encoding Python does not know is ASCII."""
        if encoding is None:
            return cls()
        try:
            codecs.lookup(encoding)
        except LookupError:
            return cls("ascii", False)
        return cls(encoding, _encodes(UNICODE_ALPHABET, encoding))

    @property
    def box(self) -> box.Box:
        return UNICODE_BOX if self.unicode else ASCII_BOX

    def own(self, text: str) -> str:
        """The tables' own words and symbols."""
        return text if self.unicode else to_ascii(text)

    def given(self, text: str) -> str:
        """A name from the file: unprintable characters escaped, and those the stream cannot
        encode (as Python escapes them: ``\\xe9``, ``\\u03bb``)."""
        shown = printable(text)
        if _encodes(shown, self.encoding):
            return shown
        return shown.encode(self.encoding, "backslashreplace").decode(self.encoding)


UNICODE = Glyphs()

# --- drawing ----------------------------------------------------------------------------------

Justify = Literal["left", "right"]


def _new_table(title: str, glyphs: Glyphs) -> Table:
    """An empty table in rich's default box (or its ASCII one), its title (already written for
    the stream) at the left and on one line (a title that overflows with "ignore" is neither
    wrapped, nor cut, nor padded by rich)."""
    return Table(
        title=Text(title, no_wrap=True, overflow="ignore"),
        title_justify="left",
        highlight=False,
        box=glyphs.box,
    )


def _add_column(table: Table, header: str, justify: Justify = "left", wrap: bool = False) -> None:
    table.add_column(Text(header), justify=justify, no_wrap=not wrap, overflow="fold")


def _add_row(table: Table, *cells: str) -> None:
    table.add_row(*(Text(c) for c in cells))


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

    The cells are single-line texts, so their widths are their ``cell_len``.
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


def prose_lines(paragraphs: list[str], width: int | None = None) -> list[str]:
    """Lines of explanation, each paragraph wrapped at ``width`` (``None``: not wrapped), its
    continuation lines indented by two spaces; words are never broken."""
    if width is None:
        return list(paragraphs)
    lines: list[str] = []
    for text in paragraphs:
        lines += textwrap.wrap(
            text, max(width, 20), subsequent_indent="  ", break_long_words=False, break_on_hyphens=False
        ) or [""]
    return lines


# --- the tables of manip analyze ----------------------------------------------------------------


def _num(x: float) -> str:
    return f"{x:.6g}"


def _lengths(unit: str | None, glyphs: Glyphs) -> str:
    """`` (lengths in m)`` after a title when the file names its length unit."""
    return "" if unit is None else f" (lengths in {glyphs.given(unit)})"


def dimension_table(result: Result, glyphs: Glyphs = UNICODE) -> Table:
    """Mobility and statics dimensions, with the paper's symbols (only the meanings wrap)."""
    g = glyphs
    table = _new_table(f"{g.given(result.name)}: subspace dimensions", g)
    for header in ("subspace", "dim", "paper"):
        _add_column(table, header, "right" if header == "dim" else "left")
    _add_column(table, "meaning", wrap=True)
    for key, symbol, meaning in MOBILITY_ROWS:
        _add_row(table, key, str(result.mobility[key]), g.own(symbol), g.own(meaning))
    table.add_section()
    for key, symbol, meaning in STATICS_ROWS:
        _add_row(table, key, str(result.statics[key]), g.own(symbol), g.own(meaning))
    return _pin(table)


def eigenvalue_table(result: Result, glyphs: Glyphs = UNICODE) -> Table:
    """Eigenvalues and ellipsoid semi-axes (√λ) of each index; zero and infinite ones noted."""
    g = glyphs
    unit = _lengths(result.mechanism.length_unit, g)
    table = _new_table(f"{g.given(result.name)}: manipulability eigenvalues{unit}", g)
    for header in EIGENVALUE_HEADERS:
        _add_column(table, g.own(header), "right" if "λ" in header else "left")
    inf, dash = g.own("∞"), g.own("–")
    for pos, name in enumerate(INDEX_NAMES):
        ix = result.indices[name]
        title, eq = INDEX_TITLES[name]
        rows: list[tuple[str, str, str]] = [(inf, inf, "infinite") for _ in range(ix.infinite)]
        for lam in ix.eigenvalues:
            rows.append((_num(lam), _num(lam**0.5), "zero" if lam == 0.0 else ""))
        if not rows:
            rows.append((dash, dash, "no eigenvalues"))
        if pos:
            table.add_section()
        for k, (lam_s, axis_s, note) in enumerate(rows):
            first = k == 0
            _add_row(table, title if first else "", eq if first else "", lam_s, axis_s, note)
    return _pin(table)


def _is_identity(W: np.ndarray) -> bool:
    return bool(np.array_equal(W, np.eye(W.shape[0])))


def unit_lines(result: Result, glyphs: Glyphs = UNICODE) -> list[str]:
    """What the eigenvalues of each kind of index are measured in, in words (one paragraph
    each): the squared norms whose ratio they are, with the units of the components."""
    g = glyphs
    asm = result.assembly
    given = result.mechanism.length_unit
    L = "L" if given is None else g.given(given)
    lin, ang = (["x", "y"], ["z"]) if asm.planar else (["x", "y", "z"], ["x", "y", "z"])
    prismatic = asm.prismatic[asm.actuated]

    def per_kind(revolute: str, sliding: str) -> str:
        if not prismatic.size:
            return "none: no actuated joint"
        if prismatic.all():
            return sliding
        if not prismatic.any():
            return revolute
        return f"{revolute} revolute, {sliding} prismatic"

    W = result.mechanism.weight_matrices()
    weighted = {key: not _is_identity(M) for key, M in (("Wu", W.W_u), ("Wq", W.W_q), ("Ww", W.W_w), ("Wtau", W.W_tau))}

    def norm(symbol: str, key: str) -> str:
        return f"‖{symbol}‖²_{key}" if weighted[key] else f"‖{symbol}‖²"

    twist = f"{', '.join('v' + a for a in lin)} in {L}/s; {', '.join('w' + a for a in ang)} in rad/s"
    wrench = f"{', '.join('f' + a for a in lin)} in N; {', '.join('m' + a for a in ang)} in N·{L}"
    lines = [
        f"λ of the kinematic indices: {norm('u̇', 'Wu')} / {norm('q̇_a', 'Wq')}, object twist u̇ ({twist}) "
        f"per actuator rates q̇_a ({per_kind('rad/s', f'{L}/s')})",
        f"λ of the force indices: {norm('w', 'Ww')} / {norm('τ_a', 'Wtau')}, object wrench w ({wrench}) "
        f"per actuator torques τ_a ({per_kind(f'N·{L}', 'N')})",
    ]
    mixed = [f"{L}/s to rad/s" if not weighted["Wu"] else "", f"N to N·{L}" if not weighted["Ww"] else ""]
    mixed = [m for m in mixed if m]
    if mixed:
        lines.append(
            f"identity weights add {' and '.join(mixed)}: the λ of an axis that combines translation and "
            "rotation depends on the length unit"
        )
    if any(weighted.values()):
        keys = ", ".join(k for k, v in weighted.items() if v)
        lines.append(f"{keys}: the file's weights (‖x‖²_W = xᵀ W x); the units they carry multiply these")
    if given is None:
        lines.append("L: the length unit of the file, which does not name it (length_unit: m would)")
    return [g.own(line) for line in lines]


def _axis_cells(values: np.ndarray | None, size: int, glyphs: Glyphs) -> list[str]:
    """The components of a unit vector (round-off as in the JSON: :func:`manipcli.result.clean`),
    or dashes where the axis has none."""
    if values is None:
        return [glyphs.own("–")] * size
    return [_cell(x) for x in clean(values)]


def axes_table(result: Result, kinematic: bool, joint: bool = False, glyphs: Glyphs = UNICODE) -> Table:
    """The principal axes of the kinematic (or force) indices: for each eigenvalue the
    semi-axis ``√λ`` and the unit task-space direction ``u`` (twist or wrench, unit in the
    index's weighted norm), so that ``√λ · u`` is the direction of ``--directions`` in the
    JSON; with ``joint``, also the unit actuator rates (torques) that produce it.

    A zero eigenvalue has no task direction (its actuator effort moves or loads nothing), an
    infinite one no actuator effort (it costs none): dashes. The rows of an index are those
    of :func:`eigenvalue_table`: infinite ones first, then the finite ones, descending.
    """
    g = glyphs
    asm = result.assembly
    names = KINEMATIC_INDICES if kinematic else FORCE_INDICES
    what = "object twists" if kinematic else "object wrenches"
    if joint:
        what += " and actuator rates" if kinematic else " and actuator torques"
    unit = _lengths(result.mechanism.length_unit, g)
    kind = "kinematic" if kinematic else "force"
    table = _new_table(f"{g.given(result.name)}: principal axes of the {kind} indices, unit {what}{unit}", g)
    task_labels = asm.twist_labels if kinematic else asm.wrench_labels
    joint_labels = [f"{g.own('q̇' if kinematic else 'τ')} {g.given(n)}" for n in asm.actuated_names] if joint else []
    _add_column(table, "index")
    _add_column(table, "paper")
    _add_column(table, g.own("√λ"), "right")
    for label in [*task_labels, *joint_labels]:
        _add_column(table, label, "right")
    d, q_a = len(task_labels), len(joint_labels)
    inf, dash = g.own("∞"), g.own("–")
    for pos, name in enumerate(names):
        ix = result.indices[name]
        title, eq = INDEX_TITLES[name]
        rows: list[list[str]] = []
        for k in range(ix.infinite):
            rows.append([inf, *_axis_cells(ix.infinite_task[k], d, g), *_axis_cells(None, q_a, g)])
        for k, lam in enumerate(ix.eigenvalues):
            axis = float(np.sqrt(lam))
            task = ix.task[k] / axis if lam > 0 else None
            rows.append([_num(axis), *_axis_cells(task, d, g), *_axis_cells(ix.joint[k] if joint else None, q_a, g)])
        if not rows:
            rows.append([dash] * (1 + d + q_a))
        if pos:
            table.add_section()
        for k, cells in enumerate(rows):
            _add_row(table, title if k == 0 else "", eq if k == 0 else "", *cells)
    return _pin(table)


def axes_lines(joint: bool, glyphs: Glyphs = UNICODE) -> list[str]:
    """How to read the tables of principal axes."""
    lines = [
        "principal axes: √λ × u, a semi-axis of the index's ellipsoid, is the object twist (wrench) reached "
        "with actuator rates (torques) of unit norm"
        + (", those under q̇ (τ)" if joint else "")
        + "; the unit direction u has norm 1 in the norm of its λ (the Euclidean one with identity weights)",
        "–: no unit direction for a zero λ (the actuators then move or load nothing of the object)"
        + ("; no actuator rates (torques) for an infinite λ (it takes no actuator effort)" if joint else ""),
    ]
    return [glyphs.own(line) for line in lines]


def rank_lines(result: Result, glyphs: Glyphs = UNICODE) -> list[str]:
    """The rank summary in words: the threshold of the decisions and the closest margin."""
    an = result.analysis
    unit = "" if result.mechanism.length_unit is None else f" {glyphs.given(result.mechanism.length_unit)}"
    threshold = an.tol * an.scale
    lines = [
        f"rank decisions: singular values at or below tolerance {an.tol:g} × scale {an.scale:.4g} = "
        f"{threshold:.4g} count as zero (scale: the largest singular value of the constraint, at least 1, "
        f"with lengths in units of the mechanism's size {result.assembly.length_scale:.4g}{unit})",
    ]
    if an.margin == float("inf"):
        lines.append("closest decision margin ∞: no decision had a singular value other than an exact zero")
    else:
        margin = f"{an.margin:.3g}"
        lines.append(
            f"closest decision margin {margin}: the singular value nearest the threshold is {margin} times "
            "above or below it (under 100: a warning)"
        )
    return [glyphs.own(line) for line in lines]


def polytope_lines(result: Result, glyphs: Glyphs = UNICODE) -> list[str]:
    """The capacity polytopes in words: vertices, dimension, volume, the largest ball about 0
    inside and the unbounded directions; or why one was not computed (which actuated joints
    lack the limit it needs, a refusal, a failure). Nothing when they are not asked for."""
    from .result import NotComputed

    lines = []
    for name, poly in result.polytopes.items():
        what = name.replace("_", " ")
        if isinstance(poly, NotComputed):
            lines.append(f"{what}: not computed: {poly.reason}")
            continue
        size = {0: "point", 1: "length", 2: "area"}.get(poly.dimension, "volume")
        radius = ", ".join(f"{k} {'∞' if math.isinf(v) else f'{v:.4g}'}" for k, v in poly.inscribed_radius.items())
        line = (f"{what}: {len(poly.vertices)} vertices, {poly.dimension}-dimensional, {size} {poly.volume:.4g}; "
                f"largest ball about 0 inside: {radius}")
        lines.append(line + "".join(f"; {note}" for note in poly.notes))  # the notes say what is unbounded
    return [glyphs.own(line) for line in lines]


def closure_table(result: Result, glyphs: Glyphs = UNICODE) -> Table | None:
    """Friction and closure (:mod:`manipcli.friction`): force closure and its margin, the
    mechanism's, epsilon, the hull's volume; with a load, each contact's force and friction
    margin and the joint torques, or what fails. None when no contact has friction data."""
    cl = result.closure
    if cl is None:
        return None
    g = glyphs
    unit = _lengths(result.mechanism.length_unit, g)
    table = _new_table(f"{g.given(result.name)}: friction and closure{unit}", g)
    for header in ("quantity", "value"):
        _add_column(table, header)
    _add_column(table, "meaning", wrap=True)

    def yes(b: bool) -> str:
        return "yes" if b else "no"

    def opt(x: float | None) -> str:
        return g.own("–") if x is None else _num(x)

    _add_row(table, "force closure", yes(cl.force_closure), "some internal force lies strictly inside every friction cone, and the cones span every wrench")
    _add_row(table, "margin", _num(cl.margin), "smallest cone-edge coordinate of the best internal force, the coordinates averaging 1 (1: even)")
    _add_row(table, "mechanism force closure", yes(cl.mechanism_force_closure), "the same with the passive joints unloaded, within the torque limits")
    _add_row(table, "mechanism margin", _num(cl.mechanism_margin), "its margin")
    _add_row(table, "epsilon", opt(cl.epsilon), "Ferrari-Canny: radius of the largest ball about 0 in the hull of the edge wrenches")
    _add_row(table, "gws volume", opt(cl.gws_volume), "volume of that hull (moments divided by the torque scale)")
    _add_row(table, "torque scale", _num(cl.torque_scale), "the length that divides the moments")
    _add_row(table, "cone edges", str(cl.cone_edges), "edges of each linearised cone")
    for note in cl.notes:
        _add_row(table, "note", "", g.own(note))
    ld = cl.load
    if ld is not None and cl.load_wrench is not None:
        table.add_section()
        wrench = ", ".join(_num(v) for v in cl.load_wrench)
        if not ld.feasible:
            _add_row(table, "load", "not borne", g.own(f"[{wrench}]: {ld.reason}"))
        else:
            assert ld.t is not None and ld.torques is not None
            _add_row(table, "load", "borne", f"[{wrench}] on the object at p, balanced by the contacts' forces below")
            rows: dict[str, list[int]] = {}
            for k, label in enumerate(result.assembly.row_labels):
                rows.setdefault(label.rpartition(".")[0], []).append(k)
            for c in result.mechanism.contacts:
                labels = [result.assembly.row_labels[k].rpartition(".")[2] for k in rows.get(c.name, [])]
                force = ", ".join(f"{lb} {_num(float(ld.t[k]))}" for lb, k in zip(labels, rows.get(c.name, []), strict=True))
                margin = ld.friction_margins.get(c.name)
                extra = "" if margin is None else f"; friction margin {_num(margin)}"
                _add_row(table, g.given(f"contact {c.name}"), "", g.given(force) + extra)
            torques = ", ".join(f"{n} {_num(float(v))}" for n, v in zip(result.assembly.actuated_names, ld.torques, strict=True))
            _add_row(table, "joint torques", "", g.given(torques) if torques else "none")
    return table


def _components(v: np.ndarray, labels: Sequence[str], glyphs: Glyphs) -> str:
    """A vector as its components, ``vx 0.9991, wz -0.04203``, those under 1e-6 of the largest
    left out (round-off, and the mixing of equal eigenvalues' directions: the JSON has them all)."""
    big = float(np.abs(v).max()) if v.size else 0.0
    return ", ".join(f"{glyphs.given(lb)} {x:.4g}" for lb, x in zip(labels, v, strict=True) if abs(x) > 1e-6 * big)


def compliance_table(result: Result, directions: bool = False, glyphs: Glyphs = UNICODE) -> Table:
    """The compliance (:mod:`manipcli.compliance`) as a table of three sections: the object's
    stiffness at ``p`` (its symmetry, principal stiffnesses, free and rigid directions, the
    preload), the internal forces the set-points control, and the ``internal_force`` index
    (``λ_t``, infinite ones first, as :func:`eigenvalue_table`); with ``directions`` a column of
    each one's direction (task coordinates, contact forces)."""
    from .compliance import SYMMETRY_TOL

    g = glyphs
    c = result.compliance
    assert c is not None
    asm = result.assembly
    unit = _lengths(result.mechanism.length_unit, g)
    table = _new_table(f"{g.given(result.name)}: compliance{unit}", g)
    _add_column(table, "part")
    _add_column(table, "quantity")
    _add_column(table, "value", "right")
    _add_column(table, "note", wrap=True)
    if directions:
        _add_column(table, "direction", wrap=True)
    twist, forces = list(asm.twist_labels), list(asm.row_labels)
    inf = g.own("∞")

    def row(part: str, quantity: str, value: str, note: str = "", direction: str = "") -> None:
        _add_row(table, part, g.own(quantity), value, g.own(note), *([direction] if directions else []))

    sym = "symmetric" if c.symmetric else "not symmetric"
    note = f"asymmetry at most {SYMMETRY_TOL:g}" if c.symmetric else f"asymmetry {c.asymmetry:.2g}"
    row("object stiffness", "symmetry", sym, note)
    row("", "preload", "given" if c.preloaded else "none")
    for k, v in zip(c.stiffnesses, c.directions, strict=True):
        row("", "stiffness", _num(float(k)), "negative: unstable" if k < 0 else "", _components(v, twist, g))
    for v in c.free_directions:
        row("", "free", "0", "zero stiffness", _components(v, twist, g))
    for v in c.rigid_directions:
        row("", "rigid", inf, "infinite stiffness", _components(v, twist, g))
    table.add_section()
    row("internal forces", "controllable", str(c.dimension), "by the set-points")
    if directions:
        for v in c.controllable.T:
            row("", "", "", "", _components(v, forces, g))
    row("", "rigid set-points", str(c.rigid_setpoints.shape[1]), "move the object rigidly")
    table.add_section()
    ix = c.internal_force
    title, eq = "internal_force", "λ_t"
    rows: list[tuple[str, str, str]] = []
    for v in ix.infinite_task:
        rows.append((inf, "hyperstatic", _components(v, forces, g)))
    for lam, v in zip(ix.eigenvalues, ix.task if ix.task.size else [None] * len(ix.eigenvalues), strict=True):
        rows.append((_num(float(lam)), f"semi-axis {_num(float(lam) ** 0.5)}", "" if v is None else _components(v, forces, g)))
    if not rows:
        rows.append((g.own("–"), "no internal force", ""))
    for k, (value, note, direction) in enumerate(rows):
        row(title if k == 0 else "", eq if k == 0 else "", value, note, direction)
    return _pin(table)


def render_tables(
    result: Result,
    width: int | None = 80,
    *,
    directions: bool = False,
    joint: bool = False,
    encoding: str | None = None,
) -> str:
    """The tables of one result as text, ``width`` columns wide where the meanings and the
    explanations can wrap that far (``None``: no limit): dimensions, eigenvalues with their
    units, with ``directions`` the principal axes (with ``joint`` their actuator rates and
    torques too), and the rank summary; for a stream of ``encoding`` (:class:`Glyphs`)."""
    g = Glyphs.of(encoding)
    lines = table_lines(dimension_table(result, g), width) + table_lines(eigenvalue_table(result, g), width)
    lines += prose_lines(unit_lines(result, g), width)
    lines += prose_lines(polytope_lines(result, g), width)
    if result.compliance is not None:  # only when the file gives some stiffness
        lines += table_lines(compliance_table(result, directions, g), width)
    if directions or joint:
        for kinematic in (True, False):
            lines += table_lines(axes_table(result, kinematic, joint, g), width)
        lines += prose_lines(axes_lines(joint, g), width)
    closure = closure_table(result, g)
    if closure is not None:
        lines += table_lines(closure, width)
    if result.poses_asked:
        lines += pose_lines(result.poses, result.name, result.mechanism.length_unit, width, g)
    lines += prose_lines(rank_lines(result, g), width)
    return "".join(line + "\n" for line in lines)


# --- the poses (manip analyze --poses, manip fk) ------------------------------------------------------


def _vec(v: np.ndarray | None, glyphs: Glyphs) -> str:
    """A vector as ``[x, y, z]`` (6 significant digits), or a dash."""
    if v is None:
        return glyphs.own("–")
    return "[" + ", ".join("0" if abs(float(x)) < 5e-16 else _num(float(x)) for x in v) + "]"


def contact_pose_table(poses: Poses, name: str, unit: str | None, glyphs: Glyphs = UNICODE) -> Table:
    """Each contact's point and frame axes in the world (a dash: an axis the contact's rows do
    not use)."""
    g = glyphs
    table = _new_table(f"{g.given(name)}: contact poses in the world{_lengths(unit, g)}", g)
    for header in ("contact", "type", "limb", "link", "position", "z (normal/axis)", "x (tangent)", "y = z × x"):
        _add_column(table, g.own(header))
    for c in poses.contacts:
        link = str(c.link) if c.link_name is None else f"{g.given(c.link_name)} ({c.link})"
        _add_row(table, g.given(c.name), c.type, g.given(c.limb), link, *(_vec(v, g) for v in (c.position, c.z, c.x, c.y)))
    return _pin(table)


def joint_pose_table(poses: Poses, name: str, unit: str | None, glyphs: Glyphs = UNICODE) -> Table:
    """Each limb's moving joints in the world, in the limb's order, and each limb's last link."""
    g = glyphs
    table = _new_table(f"{g.given(name)}: joint axes in the world{_lengths(unit, g)}", g)
    for header in ("limb", "joint", "type", "actuated", "origin", "axis"):
        _add_column(table, header)
    for pos, limb in enumerate(poses.limbs):
        if pos:
            table.add_section()
        for k, j in enumerate(limb.joints):
            _add_row(table, g.given(limb.name) if k == 0 else "", g.given(j.name), j.type, "yes" if j.actuated else "no",
                     _vec(j.origin, g), _vec(j.axis, g))
        tip = limb.tip
        _add_row(table, g.given(limb.name) if not limb.joints else "", f"(tip: link {tip.link})", "", "", _vec(tip.position, g), "")
    return _pin(table)


def pose_lines(poses: Poses, name: str, unit: str | None, width: int | None, glyphs: Glyphs = UNICODE) -> list[str]:
    """The poses' tables, and the line to paste into the file to put the object's reference
    point at the contacts' centroid."""
    lines = table_lines(contact_pose_table(poses, name, unit, glyphs), width)
    lines += table_lines(joint_pose_table(poses, name, unit, glyphs), width)

    def exact(v: np.ndarray) -> str:  # ten digits, to paste into the file
        return "[" + ", ".join("0" if abs(float(x)) < 5e-16 else f"{float(x):.10g}" for x in v) + "]"

    said = (
        f"object.position is {exact(poses.object_position)}; the contacts' centroid is {exact(poses.centroid)}. "
        "To put the reference point there, write in the file:"
    )
    return lines + prose_lines([glyphs.own(said)], width) + [f"  object: {{position: {exact(poses.centroid)}}}"]


# --- the tables of manip matrices ---------------------------------------------------------------


def _cell(x: float) -> str:
    return "0" if x == 0 else f"{x:.4g}"


def matrix_table(title: str, block: dict, zero: np.ndarray | None = None, glyphs: Glyphs = UNICODE) -> Table:
    """One labelled matrix as a table (rows and columns named as in ``manip matrices``); the
    entries where ``zero`` is true are printed as 0."""
    g = glyphs
    table = _new_table(g.own(title), g)
    _add_column(table, "")
    for col in block["cols"]:
        _add_column(table, g.given(col), "right")
    mask = np.zeros((len(block["rows"]), len(block["cols"])), dtype=bool) if zero is None else np.asarray(zero)
    for k, (label, row) in enumerate(zip(block["rows"], block["data"], strict=True)):
        _add_row(table, g.given(label), *("0" if mask[k, j] else _cell(x) for j, x in enumerate(row)))
    return _pin(table)


def _column_parts(table: Table, width: int | None) -> list[tuple[int, int]]:
    """The ranges ``[a, b)`` of a matrix table's data columns (its first column is the row
    labels) that are drawn together so that each drawing fits ``width``: all of them when the
    table fits or ``width`` is None, else as many whole columns as fit beside the labels (at
    least one)."""
    n = len(table.columns) - 1
    if width is None or table_widths(table)[0] <= width:
        return [(0, n)]
    widths = [2 + max(cell_len(_plain(c)) for c in [col.header, *col.cells]) for col in table.columns]
    room = width - 2 - widths[0]  # the outer rules and the labels
    parts, a, used = [], 0, 0
    for j in range(n):
        w = widths[j + 1] + 1  # its cells and the rule before it
        if j > a and used + w > room:
            parts.append((a, j))
            a, used = j, 0
        used += w
    parts.append((a, n))
    return parts


def render_matrices(
    data: dict,
    width: int | None = None,
    *,
    zero: Mapping[str, np.ndarray] | None = None,
    tol: float = DEFAULT_TOL,
    encoding: str | None = None,
) -> str:
    """Every assembled matrix of ``manip matrices``, as text: a matrix wider than ``width`` is
    drawn in blocks of whole columns, one under the other, each titled with its columns
    (``J~, columns 1-9 of 24``); no cell is cut or wrapped. ``zero`` (:func:`manipcli.result.round_off` at
    the rank tolerance ``tol``) marks the entries printed as 0; for a stream of ``encoding``."""
    g = Glyphs.of(encoding)
    unit = data.get("length_unit")
    lines = [f"{g.given(data['name'])}: assembled matrices{_lengths(unit, g)}"]
    for key in MATRIX_KEYS:
        title, block = MATRIX_TITLES[key], data[key]
        if not block["rows"] or not block["cols"]:
            lines.append(f"{title}: empty ({len(block['rows'])}x{len(block['cols'])})")
            continue
        mask = None if zero is None else np.asarray(zero[key])
        parts = _column_parts(matrix_table(title, block, mask, g), width)
        n = len(block["cols"])
        for a, b in parts:  # a matrix wider than the output: in blocks of whole columns, in order
            part = {**block, "cols": block["cols"][a:b], "data": [row[a:b] for row in block["data"]]}
            shown = title if len(parts) == 1 else f"{title}, columns {a + 1}-{b} of {n}"
            lines += table_lines(matrix_table(shown, part, None if mask is None else mask[:, a:b], g), width)
    if zero is not None:
        note = (
            f"0: an entry zero to the rank tolerance, at most {tol:g} × the largest singular value of its "
            "matrix (at least 1), both with lengths in units of the mechanism's size as the analysis "
            "decides ranks (round-off such as 6e-17 included); --format json keeps every value as computed"
        )
        lines += prose_lines([g.own(note)], width)
    return "".join(line + "\n" for line in lines)
