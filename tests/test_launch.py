"""The quick start of ``manip``: the calls that :mod:`manipcli.launch` runs without the full parser.

Checked against the full parser itself: every argument list that the quick path accepts is
parsed by typer into the same parameters (over hand-picked cases and random token lists),
and the quick and full paths print the same bytes and exit with the same code on real
files, good and bad. The quick path's point, not loading the parser or Pydantic's model
machinery, is checked by what a real process has imported, never by timing it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import typer.main

from manipcli.cli import app
from manipcli.launch import fast_call

from conftest import ROOT, SPECS

FIVEBAR_A = str(SPECS / "fivebar_a.yaml")


def _typer_params(args: list[str]) -> tuple[str, dict] | None:
    """The command and parameters that typer parses from ``args``, or ``None`` if it refuses."""
    group = typer.main.get_command(app)
    if not args or args[0] not in group.commands:
        return None
    command = group.commands[args[0]]
    try:
        ctx = command.make_context(args[0], list(args[1:]))
    except Exception:  # a usage error, --help, ...
        return None
    params = dict(ctx.params)
    if args[0] == "analyze":
        params["format"] = params["format"].value
        if not 0 < params["tol"] < 1:  # refused by the command itself
            return None
    params["files"] = list(params["files"])
    return args[0], params


ACCEPTED = [
    ["analyze", "a.yaml"],
    ["analyze", "a.yaml", "b.yaml", "-"],
    ["analyze", "a.yaml", "--format", "json"],
    ["analyze", "--format=jsonl", "a.yaml"],
    ["analyze", "-f", "table", "a.yaml", "-o", "out.txt"],
    ["analyze", "a.yaml", "--tol", "1e-6", "--directions"],
    ["analyze", "a.yaml", "--tol=0.5", "--output=x.json", "-f", "json", "-f", "jsonl"],
    ["analyze", "", "--tol", " 1e-3 "],
    ["validate", "a.yaml"],
    ["validate", "a.yaml", "-", "b.yaml"],
]
REFUSED = [
    [],
    ["--version"],
    ["analyze"],
    ["analyze", "--help"],
    ["analyze", "a.yaml", "--format", "JSON"],
    ["analyze", "a.yaml", "-f=json"],
    ["analyze", "a.yaml", "-fjson"],
    ["analyze", "a.yaml", "--tol", "2"],
    ["analyze", "a.yaml", "--tol", "nan"],
    ["analyze", "a.yaml", "--tol", "abc"],
    ["analyze", "a.yaml", "--tol"],
    ["analyze", "a.yaml", "--directions=1"],
    ["analyze", "a.yaml", "--", "-b.yaml"],
    ["analyze", "a.yaml", "-o", "-"],
    ["analyze", "a.yaml", "--unknown"],
    ["validate"],
    ["validate", "a.yaml", "--help"],
    ["matrices", "a.yaml"],
    ["sweep", "a.yaml", "--vary", "j1=0:1:3"],
]


@pytest.mark.parametrize("args", ACCEPTED, ids=" ".join)
def test_quick_path_parses_as_typer_does(args):
    call = fast_call(args)
    assert call is not None, args
    assert call == _typer_params(args)


@pytest.mark.parametrize("args", REFUSED, ids=lambda a: " ".join(a) or "(none)")
def test_quick_path_leaves_the_rest_to_typer(args):
    assert fast_call(args) is None


TOKENS = [
    "a.yaml", "b.yaml", "-", "", "--format", "-f", "json", "jsonl", "table", "JSON", "--format=json",
    "-f=json", "-fjson", "--tol", "1e-3", "0.5", "2", "0", "nan", "inf", "-1e-3", "1_0e-4", "--tol=1e-4",
    "--directions", "--directions=1", "-o", "--output", "out.json", "--output=o.txt", "--", "--help", "-h",
    "-x", "--forma", "-1",
]  # fmt: skip


def test_random_argument_lists_parse_as_typer_does():
    """Any list the quick path accepts, typer parses into the same parameters."""
    rng = np.random.default_rng(0)
    accepted = 0
    for _ in range(3000):
        n = int(rng.integers(0, 7))
        args = [str(rng.choice(["analyze", "validate"]))] + [str(t) for t in rng.choice(TOKENS, size=n)]
        call = fast_call(args)
        if call is not None:
            accepted += 1
            assert call == _typer_params(args), args
    assert accepted > 300  # the check above ran on many lists


def _run(args: list[str], *, full: bool, cwd: Path, stdin: str | None = None) -> subprocess.CompletedProcess:
    """``manip ARGS`` in a process, by the quick entry point or by the full parser."""
    entry = "manipcli.cli" if full else "manipcli.launch"
    code = f"import sys; from {entry} import main; main(sys.argv[1:])"
    env = {**os.environ, "COLUMNS": "100"}
    return subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, cwd=cwd, input=stdin, env=env,
    )


BAD = "name: bad\nobject: {position: [0, 0]}\nplanar: true\nlimbs: []\ncontacts: [{name: c, limb: x, type: point}]\n"


@pytest.mark.parametrize(
    "args",
    [
        ["analyze", FIVEBAR_A],
        ["analyze", FIVEBAR_A, "-f", "json", "--directions"],
        ["analyze", FIVEBAR_A, str(SPECS / "stewart.yaml"), "-f", "jsonl"],
        ["analyze", FIVEBAR_A, "bad.yaml"],
        ["analyze", "missing.yaml"],
        ["analyze", "-", "-f", "json"],
        ["validate", FIVEBAR_A, "bad.yaml"],
        ["validate", "-"],
    ],
    ids=lambda a: " ".join(Path(x).name for x in a),
)
def test_quick_and_full_paths_print_the_same(args, tmp_path):
    (tmp_path / "bad.yaml").write_text(BAD)
    stdin = Path(FIVEBAR_A).read_text()
    assert fast_call(args) is not None
    quick = _run(args, full=False, cwd=tmp_path, stdin=stdin)
    full = _run(args, full=True, cwd=tmp_path, stdin=stdin)
    assert (quick.returncode, quick.stdout, quick.stderr) == (full.returncode, full.stdout, full.stderr)
    assert "Traceback" not in quick.stderr


def test_quick_and_full_paths_write_the_same_file(tmp_path):
    outs = []
    for full in (False, True):
        out = tmp_path / f"out-{full}.txt"
        done = _run(["analyze", FIVEBAR_A, "-o", str(out)], full=full, cwd=tmp_path)
        assert done.returncode == 0, done.stderr
        assert done.stdout == ""
        outs.append(out.read_text())
    assert outs[0] == outs[1]
    assert "subspace dimensions" in outs[0]


HEAVY = ("typer", "click", "rich", "pydantic.main", "pydantic.fields", "scipy", "matplotlib")


def _imported(args: list[str], cache: Path) -> tuple[set[str], subprocess.CompletedProcess]:
    """The heavy modules that ``python -m manipcli ARGS`` has imported when it exits."""
    code = (
        "import atexit, sys\n"
        f"atexit.register(lambda: sys.stderr.write('\\nMODULES ' + ' '.join(m for m in {HEAVY!r} if m in sys.modules)))\n"
        "sys.argv[0] = 'manip'\n"
        "from manipcli.launch import main\n"
        "main(sys.argv[1:])\n"
    )
    env = {**os.environ, "MANIPCLI_CACHE_DIR": str(cache)}
    done = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, cwd=ROOT, env=env)
    line = done.stderr.rsplit("MODULES", 1)[1]
    return set(line.split()), done


def test_quick_path_loads_neither_the_parser_nor_the_model_machinery(tmp_path):
    cache = tmp_path / "cache"
    first, done = _imported(["analyze", FIVEBAR_A, "-f", "json"], cache)
    assert done.returncode == 0, done.stderr
    assert "pydantic.main" in first  # the first run generates the schema, and caches it
    assert len(list(cache.glob("validator-*.json"))) == 1
    for args in (["analyze", FIVEBAR_A, "-f", "json"], ["analyze", FIVEBAR_A], ["validate", FIVEBAR_A]):
        loaded, done = _imported(args, cache)
        assert done.returncode == 0, done.stderr
        assert loaded == set(), args
    data = json.loads(_imported(["analyze", FIVEBAR_A, "-f", "json"], cache)[1].stdout)
    assert data["mobility"]["dof"] == 2


def test_other_calls_still_go_to_typer(tmp_path):
    loaded, done = _imported(["--version"], tmp_path / "cache")
    assert done.returncode == 0 and done.stdout.startswith("manip ")
    assert "typer" in loaded
    loaded, done = _imported(["analyze", FIVEBAR_A, "--tol", "2"], tmp_path / "cache")
    assert done.returncode == 2 and "between 0 and 1" in done.stderr


def test_a_closed_pipe_ends_both_paths_quietly_with_1():
    """``manip analyze f | head`` with the reader gone: exit 1, no message, no traceback."""
    outcomes = []
    for entry in ("manipcli.launch", "manipcli.cli"):
        read, write = os.pipe()
        os.close(read)
        code = f"import sys; from {entry} import main; main(sys.argv[1:])"
        try:
            done = subprocess.run(
                [sys.executable, "-c", code, "analyze", FIVEBAR_A], stdout=write, stderr=subprocess.PIPE, text=True
            )
        finally:
            os.close(write)
        outcomes.append((done.returncode, done.stderr))
    assert outcomes == [(1, ""), (1, "")]


@pytest.mark.parametrize(
    "args",
    [
        ["analyze", FIVEBAR_A, "-o", "{missing}/out.txt"],
        ["analyze", FIVEBAR_A, "-f", "json", "-o", "{dir}"],
        ["validate", FIVEBAR_A],  # nothing to write: passes
        ["matrices", FIVEBAR_A, "-o", "{missing}/m.txt"],
        ["schema", "-o", "{dir}"],
        ["sweep", FIVEBAR_A, "--vary", "j1=0.3:0.4:3", "-o", "{missing}/s.csv"],
        ["sweep", FIVEBAR_A, "--vary", "j1=0.3:0.4:3", "-o", "{dir}"],
    ],
    ids=lambda a: " ".join(Path(x).name for x in a),
)
def test_an_output_that_cannot_be_written_is_an_error_not_a_bug(args, tmp_path):
    """A missing directory or a directory in the way: ``OUT: error: ...``, exit 1, no file left."""
    (tmp_path / "a-dir").mkdir()
    args = [a.format(missing=tmp_path / "missing", dir=tmp_path / "a-dir") for a in args]
    for full in (False, True):
        done = _run(args, full=full, cwd=tmp_path)
        if args[0] == "validate":
            assert done.returncode == 0, done.stderr
            continue
        assert done.returncode == 1, done.stderr
        assert done.stderr.startswith(f"{args[-1]}: error: cannot write the output: "), done.stderr
        assert "internal error" not in done.stderr and "Traceback" not in done.stderr
        assert sorted(p.name for p in tmp_path.iterdir()) == ["a-dir"]
        assert list((tmp_path / "a-dir").iterdir()) == []
