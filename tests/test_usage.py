"""Usage errors and help: one form for every command and option, in the project's words.

* a usage error is ``manip COMMAND: error: OPTION VALUE: message``, then a pointer to the help,
  on standard error, exit 2, nothing on standard output;
* the help at 80 columns shows no Python type, cuts and splits no word, reads ``FILE...``;
* ``-h`` is ``--help``; shell completion is on, and the help works where no shell is known.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest
import shellingham
import typer.main
from typer.testing import CliRunner

from manipcli.cli import app
from manipcli.usage import PROG

from conftest import ROOT, SPECS

FIVEBAR = str(SPECS / "fivebar_a.yaml")
STEWART = str(SPECS / "stewart.yaml")
GROUP = typer.main.get_command(app)
COMMANDS = sorted(GROUP.commands)  # type: ignore[attr-defined]


@pytest.fixture
def narrow(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("COLUMNS", "80")


def invoke(*args: str):
    return CliRunner().invoke(app, list(args))


def usage_error(*args: str) -> str:
    """The message of a usage error, after checking its form; ``args[0]`` is the command."""
    out = invoke(*args)
    assert out.exit_code == 2, out.output
    assert isinstance(out.exception, SystemExit)
    assert out.stdout == ""
    command = f"{PROG} {args[0]}" if args[0] in COMMANDS else PROG
    first, second = out.stderr.splitlines()
    assert first.startswith(f"{command}: error: "), first
    assert second == f"Try '{command} --help' for more information."
    return first.removeprefix(f"{command}: error: ")


# --- the form of a usage error, every path ---------------------------------------------------------

PYDANTIC = ("Input should", "Value error", "valid number", "unable to parse", "Invalid value", "Usage:")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        # typer's parsing, in the project's words
        (["analyze", FIVEBAR, "--tol", "abc"], "--tol abc: not a number"),
        (["analyze", FIVEBAR, "--format", "xml"], "--format xml: must be one of table, json, jsonl, csv"),
        (["analyze", FIVEBAR, "--format", "jsn"], "--format jsn: must be one of table, json, jsonl, csv; did you mean json?"),
        (["matrices", FIVEBAR, "-f", "csv"], "--format csv: must be one of table, json"),
        (["sweep", FIVEBAR, "--vary", "j1=0:1:3", "-j", "two"], "--jobs two: not a whole number"),
        (["sweep", FIVEBAR, "--vary", "j1=0:1:3", "-f", "yaml"], "--format yaml: must be one of csv, json, jsonl"),
        (["check", FIVEBAR, "-g", "x.json", "--rtol", "tight"], "--rtol tight: not a number"),
        (["plot", FIVEBAR, "-o", "x.png", "--part", "rot"], "--part rot: must be one of translation, rotation; did you mean rotation?"),
        (["plot", FIVEBAR, "-o", "x.png", "--dpi", "high"], "--dpi high: not a number"),
        (["analyze", FIVEBAR, "--tol"], "--tol needs a value"),
        (["analyze", FIVEBAR, "--directions=yes"], "--directions takes no value"),
        (["analyze", FIVEBAR, "--bogus"], "no option --bogus"),
        (["analyze", FIVEBAR, "--directons"], "no option --directons; did you mean --directions?"),
        (["sweep", FIVEBAR, "-v", "j1=0:1:3"], "no option -v; did you mean --vary?"),
        (["analyze"], "no FILE given"),
        (["check", FIVEBAR], "--golden GOLDEN.json is required"),
        (["sweep", FIVEBAR], "--vary JOINT=START:STOP:N is required"),
        (["plot", FIVEBAR], "--output IMAGE is required"),
        (["sweep", FIVEBAR, STEWART, "--vary", "j1=0:1:3"], f"unexpected argument {STEWART!r} (it takes one FILE)"),
        (["analyze-all"], "no command 'analyze-all'; did you mean analyze? (commands: analyze, validate, matrices,"),
        # the commands' own checks
        (["analyze", FIVEBAR, "--tol", "0"], "--tol 0: must be a number from 2.22e-16 (the machine precision) to below 1"),
        (["check", FIVEBAR, "-g", "x.json", "--tol", "2"], "--tol 2: must be a number from"),
        (["check", FIVEBAR, "-g", "x.json", "--rtol", "-1"], "--rtol -1: must be a non-negative number"),
        (["check", FIVEBAR, "-g", "x.json", "--atol", "nan"], "--atol nan: must be a non-negative number"),
        (["sweep", FIVEBAR, "--vary", "j1=0:1"], "--vary j1=0:1: not JOINT=START:STOP:N"),
        (["sweep", FIVEBAR, "--vary", "j1=a:1:3"], "--vary j1=a:1:3: START and STOP must be numbers"),
        (["sweep", FIVEBAR, "--vary", "j1=0:1:1001", "--vary", "j5=0:1:1000"], "--vary: the grid has 1,001,000 points"),
        (["sweep", FIVEBAR, "--vary", "jx=0:1:3"], f"--vary jx=0:1:3: no joint named 'jx' in {FIVEBAR} (joints: j1, j2, j5, j4, j3)"),
        (["sweep", FIVEBAR, "--vary", "j1=0:1:3", "--vary", "j1=0:2:3"], "--vary j1=0:2:3: the joint 'j1' is varied twice"),
        (["sweep", FIVEBAR, "--vary", "j1=0:1:3", "-j", "0"], "--jobs 0: must be at least 1"),
        (
            ["sweep", FIVEBAR, "--vary", "j1=0:1:2", "--vary", "j5=2:3:2", "--vary", "j2=0:1:2"],
            "--vary: 3 joints varied, but the mechanism has 2 degree(s) of freedom at the file's configuration",
        ),
        (["plot", FIVEBAR, "-o", "x.txt"], "--output x.txt: unknown image format 'txt'"),
        (["plot", FIVEBAR, "-o", "x.png", "--dpi", "0"], "--dpi 0: must be between 1 and 2000"),
        (["plot", FIVEBAR, "-o", "x.png", "--size", "big"], "--size: expected WIDTH,HEIGHT in inches, got 'big'"),
        (["plot", FIVEBAR, "-o", "x.png", "-e", "speed"], "--ellipse: unknown index 'speed'"),
        (["plot", FIVEBAR, "-o", "x.png", "--scale", "0"], "--scale: a scale must be a positive number"),
        (["plot", FIVEBAR, "-o", "x.png", "--part", "rotation"], f"--part rotation: {FIVEBAR} is planar: the rotational part"),
        (["plot-sweep", "s.csv", "-o", "m.png", "--workspace", "--x", "j1"], "--workspace: places points by position"),
        (["plot-sweep", "s.csv", "-o", "m.png", "--x", "j1"], "--x: name the joints of both axes (--x and --y), or of neither"),
        (["plot-sweep", "s.csv", "-o", "m.png", "--x", "j1", "--y", "j1"], "--y j1: the horizontal and the vertical axis"),
        (["plot-sweep", "s.csv", "-o", "m.tiff"], "--output m.tiff: unknown image format 'tiff'"),
    ],
)
def test_usage_errors_have_one_form(tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    got = usage_error(*args)
    assert got.startswith(message), got
    assert not any(p in got for p in PYDANTIC), got
    assert not list(tmp_path.iterdir())  # nothing written


@pytest.mark.parametrize("fmt", ["csv", "json", "jsonl"])
def test_a_value_that_does_not_fit_the_sweep_file_is_a_usage_error(tmp_path, monkeypatch, fmt):
    monkeypatch.chdir(tmp_path)
    sweep = tmp_path / f"s.{fmt}"
    done = invoke("sweep", FIVEBAR, "--vary", "j1=0.5:0.6:2", "--vary", "j5=2.3:2.4:2", "-f", fmt, "-o", str(sweep))
    assert done.exit_code == 0, done.output
    got = usage_error("plot-sweep", str(sweep), "-o", "m.png", "--value", "kinematic.speed")
    assert got.startswith(f"--value kinematic.speed: no such column in {sweep}; choose one of: kinematic.min, ")
    got = usage_error("plot-sweep", str(sweep), "-o", "m.png", "--value", "j1")
    assert got.startswith("--value j1: no such column")
    got = usage_error("plot-sweep", str(sweep), "-o", "m.png", "--x", "j9", "--y", "j5")
    assert got == f"--x j9: not a joint of {sweep} (joints: j1, j2, j5, j4, j3)"
    assert sorted(p.name for p in tmp_path.iterdir()) == [sweep.name]  # nothing drawn


def test_file_problems_keep_their_form_and_exit_1(tmp_path):
    """A file that cannot be used is no usage error: ``FILE: error: ...`` or ``FILE:LINE:COL: ...``."""
    out = invoke("sweep", str(tmp_path / "nope.yaml"), "--vary", "j1=0:1:3")
    assert out.exit_code == 1
    assert out.stderr == f"{tmp_path / 'nope.yaml'}: error: cannot read the file: No such file or directory\n"
    out = invoke("plot-sweep", str(tmp_path / "nope.csv"), "-o", str(tmp_path / "m.png"))
    assert out.exit_code == 1 and out.stderr.startswith(f"{tmp_path / 'nope.csv'}: error: cannot read the sweep")


def test_a_usage_error_in_a_real_process_names_manip(tmp_path):
    """``python -m manipcli`` speaks as ``manip``, on standard error, exit 2."""
    done = subprocess.run(
        [sys.executable, "-m", "manipcli", "analyze", FIVEBAR, "--tol", "abc"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        check=False,
    )
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr == "manip analyze: error: --tol abc: not a number\nTry 'manip analyze --help' for more information.\n"


def test_a_control_character_in_a_value_stays_on_one_line():
    got = usage_error("analyze", FIVEBAR, "--format", "x\nUsage: fake")
    assert got == "--format x\\nUsage: fake: must be one of table, json, jsonl, csv"


# --- help ----------------------------------------------------------------------------------------


def words(text: str) -> set[str]:
    return set(re.sub(r"[│╭╮╰╯─]", " ", text).split())


@pytest.mark.parametrize("command", ["", *COMMANDS])
def test_help_at_80_columns_shows_no_type_and_cuts_no_word(narrow, command):
    out = invoke(*([command] if command else []), "--help")
    assert out.exit_code == 0, out.output
    lines = out.stdout.splitlines()
    assert max(len(line) for line in lines) <= 80
    for bad in ("<bool>", "<str>", "<float>", "<int>", "<path>", "<list", "{FILE", "…", "x>=", "python -m"):
        assert bad not in out.stdout, bad
    cmd = GROUP.commands[command] if command else GROUP  # type: ignore[attr-defined]
    shown = words(out.stdout)
    for param in cmd.params:
        if getattr(param, "hidden", False):  # an old spelling kept (plot's --polytope): not shown
            assert not any(name in shown for name in param.opts), param.opts
            continue
        metavar = getattr(param, "metavar", None) or ""
        names = list(param.opts) + list(getattr(param, "secondary_opts", []))
        if param.param_type_name == "argument":
            names = []  # an argument is shown by its metavariable
            metavar += "..." if param.nargs != 1 else ""
        for text in (param.help or "", metavar, *names):
            missing = [w for w in text.split() if w not in shown]
            assert not missing, (param.name, missing)
    if command:
        usage = next(line for line in lines if "Usage:" in line).split()
        assert usage[:4] == ["Usage:", PROG, command, "[OPTIONS]"]


def test_usage_lines_read_file_dots(narrow):
    for command, tail in (("analyze", "FILE..."), ("plot", "FILE..."), ("sweep", "FILE"), ("plot-sweep", "SWEEP")):
        out = invoke(command, "--help")
        assert re.search(rf"^ *Usage: {PROG} {command} \[OPTIONS\] {re.escape(tail)} *$", out.stdout, re.M), out.stdout


def test_dash_h_is_help(narrow):
    for args in (["-h"], ["analyze", "-h"], ["plot", "-h"]):
        out = invoke(*args)
        assert out.exit_code == 0 and "Usage:" in out.stdout and "-h" in out.stdout, out.output


def test_sweep_has_no_short_v():
    sweep = GROUP.commands["sweep"]  # type: ignore[attr-defined]
    vary = next(p for p in sweep.params if p.name == "vary")
    assert vary.opts == ["--vary"]


def test_help_in_a_real_terminal_of_80_columns():
    env = {**os.environ, "COLUMNS": "80", "NO_COLOR": "1", "TERM": "dumb"}
    env.pop("FORCE_COLOR", None)
    done = subprocess.run(
        [sys.executable, "-m", "manipcli", "plot", "--help"], capture_output=True, text=True, cwd=ROOT, env=env, check=False
    )
    assert done.returncode == 0, done.stderr
    assert "force_worst_optimized," in done.stdout.split() or "force_worst_optimized," in words(done.stdout)
    assert "translation" in words(done.stdout) and "Usage: manip plot [OPTIONS] FILE..." in done.stdout


# --- shell completion ----------------------------------------------------------------------------


def test_completion_options_exist_and_help_works_without_a_known_shell(narrow, monkeypatch):
    def unknown(*args, **kwargs):
        raise shellingham.ShellDetectionFailure()

    monkeypatch.setattr(shellingham, "detect_shell", unknown)
    out = invoke("--help")
    assert out.exit_code == 0, out.output
    assert "--install-completion" in out.stdout and "--show-completion" in out.stdout
    for flag in ("--show-completion", "--install-completion"):
        out = invoke(flag)
        assert out.exit_code == 1, out.output
        assert out.stderr == f"manip: error: {flag}: manip runs in an unknown shell; completion is written for bash, zsh, fish, powershell, pwsh\n"


def test_completion_of_a_known_shell(monkeypatch, tmp_path):
    monkeypatch.setattr(shellingham, "detect_shell", lambda *a, **k: ("bash", "/bin/bash"))
    monkeypatch.setenv("HOME", str(tmp_path))
    out = invoke("--show-completion")
    assert out.exit_code == 0, out.output
    assert "_MANIP_COMPLETE=complete_bash" in out.stdout and out.stdout.rstrip().endswith("manip")
    out = invoke("--install-completion")
    assert out.exit_code == 0, out.output
    assert "_MANIP_COMPLETE" in (tmp_path / ".bash_completions" / "manip.sh").read_text()


def test_completion_completes_commands_and_choices():
    env = {**os.environ, "_MANIP_COMPLETE": "complete_bash", "COMP_WORDS": "manip analyze x --format ", "COMP_CWORD": "4"}
    done = subprocess.run([sys.executable, "-m", "manipcli"], capture_output=True, text=True, cwd=ROOT, env=env, check=False)
    assert done.returncode == 0 and done.stdout.split() == ["table", "json", "jsonl", "csv"]
    env.update(COMP_WORDS="manip pl", COMP_CWORD="1")
    done = subprocess.run([sys.executable, "-m", "manipcli"], capture_output=True, text=True, cwd=ROOT, env=env, check=False)
    assert done.stdout.split() == ["plot", "plot-design", "plot-sweep"]


def test_a_missing_matplotlib_is_said_by_the_command(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # `import matplotlib` now raises ImportError
    out = invoke("plot", FIVEBAR, "-o", str(tmp_path / "x.png"))
    assert out.exit_code == 1
    from manipcli.figure import install_hint

    assert out.stderr == f"manip plot: error: matplotlib is not installed: {install_hint()}\n"


def test_help_paragraphs_wrap_to_the_terminal_not_to_the_source(monkeypatch):
    """A paragraph of a docstring is one paragraph of help, wrapped at the terminal's width."""
    monkeypatch.setenv("COLUMNS", "200")
    out = invoke("analyze", "--help")
    (line,) = [ln for ln in out.stdout.splitlines() if "Every valid file" in ln]
    assert "nothing is written." in line


def test_help_prints_on_a_stream_that_is_not_utf8():
    """Every command's help in a real process whose standard output is ASCII (a C locale; a
    Windows console's cp1252 encodes less than UTF-8 too): no internal error, exit 0."""
    env = {**os.environ, "PYTHONIOENCODING": "ascii", "COLUMNS": "80"}
    for command in ([], *([c] for c in COMMANDS)):
        done = subprocess.run(
            [sys.executable, "-m", "manipcli", *command, "--help"], capture_output=True, env=env, cwd=ROOT, check=False
        )
        assert done.returncode == 0 and b"Usage:" in done.stdout, (command, done.stderr.decode(errors="replace"))
