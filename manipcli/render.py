"""Rendering results for people: rich tables of dimensions and eigenvalues."""

from __future__ import annotations

from rich.console import Console, Group
from rich.table import Table
from rich.text import Text

from .analysis import INDEX_NAMES
from .result import Result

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


def _num(x: float) -> str:
    return f"{x:.6g}"


def dimension_table(result: Result) -> Table:
    """Mobility and statics dimensions, with the paper's symbols."""
    table = Table(title=Text(f"{result.name}: subspace dimensions"), title_justify="left")
    table.add_column("subspace")
    table.add_column("dim", justify="right")
    table.add_column("paper")
    table.add_column("meaning")
    for key, symbol, meaning in MOBILITY_ROWS:
        table.add_row(key, str(result.mobility[key]), symbol, meaning)
    table.add_section()
    for key, symbol, meaning in STATICS_ROWS:
        table.add_row(key, str(result.statics[key]), symbol, meaning)
    return table


def eigenvalue_table(result: Result) -> Table:
    """Eigenvalues and ellipsoid semi-axes (√λ) of each index; zero and infinite ones marked."""
    table = Table(title=Text(f"{result.name}: manipulability eigenvalues"), title_justify="left")
    table.add_column("index")
    table.add_column("paper")
    table.add_column("λ", justify="right")
    table.add_column("√λ (semi-axis)", justify="right")
    table.add_column("")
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


def render_tables(result: Result, console: Console) -> None:
    """Print both tables and the rank summary of one result."""
    an = result.analysis
    margin = "∞" if an.margin == float("inf") else f"{an.margin:.3g}"
    summary = Text(
        f"rank tolerance {an.tol:g} × scale {an.scale:.4g}; closest decision margin {margin}",
        style="dim",
    )
    console.print(Group(dimension_table(result), eigenvalue_table(result), summary))


def matrix_table(title: str, block: dict) -> Table:
    """One labelled matrix as a table (rows and columns named as in ``manip matrices``)."""
    table = Table(title=title, title_justify="left")
    table.add_column("")
    for col in block["cols"]:  # names come from the file: never read as markup
        table.add_column(Text(col), justify="right")
    for label, row in zip(block["rows"], block["data"], strict=True):
        table.add_row(Text(label), *(_cell(x) for x in row))
    return table


def _cell(x: float) -> str:
    return "0" if x == 0 else f"{x:.4g}"


MATRIX_TITLES = {
    "J_tilde": "J~ (contact frame velocities per joint)",
    "G_tilde": "G~ (object wrench per contact force)",
    "H": "H (selected constraint components)",
    "J_a": "J_a = H J~, actuated columns",
    "J_p": "J_p = H J~, passive columns",
    "G": "G (object wrench per constraint force), G^T = H G~^T",
}


def render_matrices(data: dict, console: Console) -> None:
    """Print every assembled matrix of ``manip matrices``."""
    console.print(Text(f"{data['name']}: assembled matrices", style="bold"))
    for key, title in MATRIX_TITLES.items():
        block = data[key]
        if not block["rows"] or not block["cols"]:
            console.print(Text(f"{title}: empty ({len(block['rows'])}x{len(block['cols'])})", style="dim"))
            continue
        console.print(matrix_table(title, block))
