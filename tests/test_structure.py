"""The package's structure: no import circles, each command imports what it needs when it runs, and
the pictures and the command line stay behind their boundaries.

Imports are read from the source with ``ast`` (module-level and inside functions alike), so a
circle that only closes at run time is found too.

The boundaries: matplotlib is imported only by the picture modules (:data:`PICTURE_MODULES`);
typer and rich's console and progress only by the command-line modules
(:data:`COMMAND_LINE_MODULES`; ``render`` draws rich tables into a string at the width it is
given); the terminal (``$COLUMNS``, ``isatty``, the encoding of standard output, its size) is
probed only by the modules that face it (:data:`TERMINAL_MODULES`), which pass what they find
to the library as arguments.
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "manipcli"


def _top_level() -> set[str]:
    """The package's modules and subpackages (``sweep``), by their names under ``manipcli``."""
    return {p.stem for p in PACKAGE.glob("*.py")} | {p.parent.name for p in PACKAGE.glob("*/__init__.py")}


def imports_of(path: Path) -> set[str]:
    """The package modules that a module imports, anywhere in it (``from . import x`` included);
    a module of a subpackage imports the package's modules by ``from ..x``, and its siblings
    count as the subpackage itself."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    top = 1 if path.parent == PACKAGE else 2  # the import level that names the package's modules
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == top:
            if node.module:
                found.add(node.module.split(".")[0])
            else:
                found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("manipcli."):
            found.add(node.module.split(".")[1])
        elif isinstance(node, ast.Import):
            found.update(a.name.split(".")[1] for a in node.names if a.name.startswith("manipcli."))
    own = path.stem if path.parent == PACKAGE else path.parent.name
    return {m for m in found if m in _top_level() and m != own}


def graph() -> dict[str, set[str]]:
    """The import graph of the package's modules; a subpackage (``sweep/``) is one node, the
    union of its modules' imports. ``__init__`` names its submodules only to import them
    lazily; ``__main__`` is the entry point."""
    edges = {p.stem: imports_of(p) for p in PACKAGE.glob("*.py") if p.stem not in ("__init__", "__main__")}
    for init in PACKAGE.glob("*/__init__.py"):
        edges[init.parent.name] = set().union(*(imports_of(p) for p in init.parent.glob("*.py")))
    return edges


def test_a_subpackage_is_one_node_of_the_graph():
    edges = graph()
    assert "sweep" in edges and {"analysis", "closure"} <= edges["sweep"]
    assert "sweep" not in edges["sweep"]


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


PICTURE_MODULES = {"picture", "figure", "sweepmap", "designmap"}
"""The modules that draw: the only ones that import matplotlib."""

TERMINAL_MODULES = {"cli", "usage", "progress", "terminal"}
"""The command-line modules that face the terminal: the only ones that probe it."""

COMMAND_LINE_MODULES = TERMINAL_MODULES | {"render"}
"""The modules that may import typer and rich (``render``: rich tables drawn into a string)."""

RICH_OF_THE_COMMAND_LINE = ("rich.console", "rich.progress", "rich.live")
"""The parts of rich that write to a terminal: only :data:`TERMINAL_MODULES` import them, and
``render`` (its console writes into a string)."""


def modules() -> dict[str, ast.Module]:
    """Every module of the package (subpackages too, as ``sweep.grid``), parsed."""
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        name = ".".join(path.relative_to(PACKAGE).with_suffix("").parts)
        found[name.removesuffix(".__init__")] = ast.parse(path.read_text(encoding="utf-8"))
    return found


def outside_imports(tree: ast.Module) -> set[str]:
    """The modules from outside the package that ``tree`` imports, anywhere in it, in full
    (``matplotlib.figure``), ``from x import y`` giving ``x`` and ``x.y``."""
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module)
            found.update(f"{node.module}.{a.name}" for a in node.names)
    return found


def _is_std_stream(node: ast.AST) -> bool:
    """``sys.stdout``, ``sys.stderr``, ``sys.stdin`` (also ``sys.__stdout__`` ...)."""
    return isinstance(node, ast.Attribute) and node.attr.strip("_") in ("stdout", "stderr", "stdin")


TERMINAL_VARIABLES = ("COLUMNS", "LINES", "TERM")


def terminal_probes(tree: ast.Module) -> list[str]:
    """Where ``tree`` looks at the terminal: ``isatty``, the terminal size, ``$COLUMNS`` (or
    ``$LINES``, ``$TERM``) read in any way, the encoding of a standard stream."""
    found = []
    for node in ast.walk(tree):
        where = f"line {getattr(node, 'lineno', '?')}"
        if isinstance(node, ast.Attribute) and node.attr in ("isatty", "get_terminal_size"):
            found.append(f"{where}: {node.attr}")
        elif isinstance(node, ast.Name) and node.id in ("isatty", "get_terminal_size"):
            found.append(f"{where}: {node.id}")
        elif isinstance(node, ast.Attribute) and node.attr == "encoding" and _is_std_stream(node.value):
            found.append(f"{where}: the encoding of a standard stream")
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id == "getattr"
            and node.args
            and _is_std_stream(node.args[0])
        ):
            found.append(f"{where}: getattr of a standard stream")
        elif isinstance(node, ast.Constant) and node.value in TERMINAL_VARIABLES:
            found.append(f"{where}: ${node.value}")
    return found


def _top(name: str) -> str:
    return name.split(".")[0]


def boundary_violations(parsed: dict[str, ast.Module]) -> list[str]:
    """Every import or probe of a module that its side of the boundaries does not allow."""
    found = []
    for name, tree in parsed.items():
        top = _top(name)
        imported = outside_imports(tree)
        if top not in PICTURE_MODULES:
            found += [f"{name}: imports {m}" for m in sorted(imported) if _top(m) == "matplotlib"]
        if top not in COMMAND_LINE_MODULES:
            found += [f"{name}: imports {m}" for m in sorted(imported) if _top(m) in ("typer", "click", "rich")]
        if top not in TERMINAL_MODULES | {"render"}:
            found += [f"{name}: imports {m}" for m in sorted(imported) if m.startswith(RICH_OF_THE_COMMAND_LINE)]
        if top not in TERMINAL_MODULES:
            found += [f"{name}: {probe}" for probe in terminal_probes(tree)]
    return found


def test_pictures_and_the_command_line_stay_behind_their_boundaries():
    assert boundary_violations(modules()) == []


@pytest.mark.parametrize(
    "code",
    [
        "import matplotlib",
        "from matplotlib.figure import Figure",
        "def f():\n    import matplotlib.pyplot as plt",
        "import typer",
        "from rich.console import Console",
        "import os\nwidth = os.environ['COLUMNS']",
        "import os\nwidth = os.environ.get('COLUMNS', '80')",
        "import os\nwidth = os.getenv('COLUMNS')",
        "import sys\nshown = sys.stdout.isatty()",
        "import os, sys\nsize = os.get_terminal_size(sys.stdout.fileno())",
        "import shutil\nsize = shutil.get_terminal_size()",
        "import sys\nencoding = sys.stdout.encoding",
        "import sys\nencoding = getattr(sys.stdout, 'encoding', None)",
    ],
)
def test_the_boundary_check_finds_a_crossing(code):
    """Each crossing, put into a data module, is found (the check can fail)."""
    assert boundary_violations({"analysis": ast.parse(code)}) != []


def test_the_boundary_check_lets_each_side_do_its_own_work():
    drawing = ast.parse("import matplotlib\nfrom matplotlib.patches import Ellipse")
    terminal = ast.parse("import os, sys\nimport typer\nfrom rich.console import Console\nw = os.environ.get('COLUMNS')\nt = sys.stdout.isatty()")
    tables = ast.parse("from rich.console import Console\nfrom rich.table import Table")
    writer = ast.parse("import sys\nsys.stdout.write('x')\nclass Null:\n    def isatty(self): return False\n")
    assert boundary_violations({"picture": drawing, "cli": terminal, "render": tables, "output": writer}) == []
    assert boundary_violations({"render": ast.parse("import sys\nsys.stdout.isatty()")}) != []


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
        # a sweep in one process starts no process pool: neither multiprocessing nor concurrent.futures
        (
            ["sweep", "specs/fivebar_a.yaml", "--vary", "j1=0.3:0.9:3", "--vary", "j5=2.1:2.7:3", "-o", os.devnull],
            {"matplotlib", "scipy", "rich", "multiprocessing", "concurrent"},
        ),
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


@pytest.mark.parametrize("args", [["--help"], ["analyze", "--help"], ["sweep", "--help"], ["plot", "--help"], ["check", "--help"]])
def test_the_help_imports_no_numpy(args):
    """The help is words only: no numpy, no analysis, no Pydantic model (the defaults it shows
    come from :mod:`manipcli.defaults`)."""
    code = (
        "import contextlib, io\n"
        "from manipcli.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()) as out:\n"
        "    try:\n"
        f"        main({args!r})\n"
        "    except SystemExit:\n"
        "        pass\n"
        "assert 'Usage' in out.getvalue() or 'usage' in out.getvalue(), out.getvalue()"
    )
    modules = loaded_by(code)
    assert "manipcli.cli" in modules
    assert not {m.split(".")[0] for m in modules} & {"numpy", "scipy", "matplotlib"}
    assert "manipcli.analysis" not in modules and "manipcli.model" not in modules


def test_the_defaults_the_help_shows_are_those_the_library_uses():
    import numpy as np

    from manipcli import analysis, defaults, golden

    assert float(np.finfo(float).eps) == defaults.MIN_TOL
    assert (analysis.DEFAULT_TOL, analysis.MIN_TOL, analysis.INDEX_NAMES) == (
        defaults.DEFAULT_TOL, defaults.MIN_TOL, defaults.INDEX_NAMES
    )
    assert (golden.DEFAULT_RTOL, golden.DEFAULT_ATOL) == (defaults.DEFAULT_RTOL, defaults.DEFAULT_ATOL)


def test_the_analysis_of_a_file_loads_neither_numpy_random_nor_numpy_ma():
    """Each costs a cold ``manip analyze`` about a tenth of its start (see docs/performance.md)."""
    root = PACKAGE.parent
    code = (
        f"import os; os.chdir({str(root)!r})\n"
        "import contextlib, io\n"
        "from manipcli.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try:\n"
        "        main(['analyze', 'specs/fivebar_a.yaml'])\n"
        "    except SystemExit:\n"
        "        pass"
    )
    modules = loaded_by(code)
    assert "manipcli.singular" in modules  # the singular configuration was compared with nearby ones
    assert not modules & {"numpy.random", "numpy.ma"}


@pytest.mark.parametrize("n", [1, 2, 5, 36, 64, 65, 100])
def test_the_fixed_direction_is_the_generators(n):
    """The stored draws of :mod:`manipcli.singular` are numpy's, for every length."""
    import numpy as np

    from manipcli import singular

    v = np.random.default_rng(singular._SEED).standard_normal(n)
    assert np.array_equal(singular._direction(n), v / np.linalg.norm(v))
