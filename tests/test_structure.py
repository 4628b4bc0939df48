"""The package's structure: no import circles, and each command imports what it needs when it runs.

Imports are read from the source with ``ast`` (module-level and inside functions alike), so a
circle that only closes at run time is found too.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "manipcli"


def imports_of(path: Path) -> set[str]:
    """The package modules that a module imports, anywhere in it (``from . import x`` included)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            if node.module:
                found.add(node.module.split(".")[0])
            else:
                found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("manipcli."):
            found.add(node.module.split(".")[1])
        elif isinstance(node, ast.Import):
            found.update(a.name.split(".")[1] for a in node.names if a.name.startswith("manipcli."))
    modules = {p.stem for p in PACKAGE.glob("*.py")}
    return {m for m in found if m in modules and m != path.stem}


def graph() -> dict[str, set[str]]:
    # __init__ names its submodules only to import them lazily; __main__ is the entry point
    return {p.stem: imports_of(p) for p in PACKAGE.glob("*.py") if p.stem not in ("__init__", "__main__")}


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Every circle of the import graph, as a list of modules (depth-first search)."""
    found: list[list[str]] = []
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for n in sorted(edges.get(m, ())):
            if state.get(n) == 1:
                found.append(stack[stack.index(n) :] + [n])
            elif n not in state:
                visit(n)
        stack.pop()
        state[m] = 2

    for m in sorted(edges):
        if m not in state:
            visit(m)
    return found


def test_the_import_graph_has_no_circle():
    assert cycles(graph()) == []


def test_the_circle_finder_finds_a_circle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c", "a"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_kinematics_does_not_reach_up_into_the_loader_or_the_command_line():
    edges = graph()

    def below(m: str, seen: set[str] | None = None) -> set[str]:
        seen = set() if seen is None else seen
        for n in edges.get(m, ()):
            if n not in seen:
                seen.add(n)
                below(n, seen)
        return seen

    for low in ("kinematics", "selectors", "assembly", "subspaces", "pencils", "analysis", "closure"):
        assert not below(low) & {"loader", "source", "cli", "api", "sweep", "render"}, low


def loaded_by(code: str) -> set[str]:
    out = subprocess.run(
        [sys.executable, "-c", code + "\nimport sys; print(' '.join(sorted(sys.modules)))"],
        capture_output=True, text=True, check=True,
    )
    return set(out.stdout.split())


@pytest.mark.parametrize(
    ("args", "absent"),
    [
        (["analyze", "specs/fivebar_a.yaml", "--format", "json"], {"matplotlib", "scipy", "rich"}),
        (["validate", "specs/fivebar_a.yaml"], {"matplotlib", "scipy", "rich"}),
        (["analyze", "specs/fivebar_a.yaml"], {"matplotlib", "scipy"}),
    ],
)
def test_a_command_imports_what_it_needs_when_it_runs(args, absent):
    root = PACKAGE.parent
    code = (
        f"import os; os.chdir({str(root)!r})\n"
        "from manipcli.cli import main\n"
        "try:\n"
        f"    main({args!r})\n"
        "except SystemExit:\n"
        "    pass"
    )
    modules = loaded_by(code)
    assert "manipcli.api" in modules  # the command ran
    assert not {m.split(".")[0] for m in modules} & absent
