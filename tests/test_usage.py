"""Help: the same layout for every command.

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

from conftest import ROOT

GROUP = typer.main.get_command(app)
COMMANDS = sorted(GROUP.commands)  # type: ignore[attr-defined]


@pytest.fixture
def narrow(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("COLUMNS", "80")


def invoke(*args: str):
    return CliRunner().invoke(app, list(args))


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
    for command, tail in (("analyze", "FILE..."), ("plot", "FILE..."), ("sweep", "FILE"), ("plot-sweep", "SWEEP.csv")):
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
    assert done.stdout.split() == ["plot", "plot-sweep"]


def test_help_paragraphs_wrap_to_the_terminal_not_to_the_source(monkeypatch):
    """A paragraph of a docstring is one paragraph of help, wrapped at the terminal's width."""
    monkeypatch.setenv("COLUMNS", "200")
    out = invoke("analyze", "--help")
    (line,) = [ln for ln in out.stdout.splitlines() if "Every valid file" in ln]
    assert "nothing is written." in line
