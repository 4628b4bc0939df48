"""Messages stay short, exact and located whatever the file holds (found by fuzzing).

* a huge list under an unknown key is refused by size, without speaking of aliases it has not;
* thousands of problems are capped, the rest counted in one last line;
* a tolerance below the machine precision is a usage error, with no numpy warning;
* a 250-character output name works (the temporary file's name does not grow with it);
* U+2028 and U+2029 in a name are escaped in JSON, so a JSONL record stays one line.
"""

from __future__ import annotations

import json
import subprocess
import sys

from typer.testing import CliRunner

from manipcli.cli import app
from manipcli.source import MAX_NODES, MAX_PROBLEMS

from conftest import ROOT, SPECS

FIVEBAR = SPECS / "fivebar_a.yaml"


def run(*args: str, stdin: str | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "manipcli", *args], input=stdin, capture_output=True, text=True, cwd=ROOT, timeout=120
    )


def test_a_huge_list_is_refused_by_its_size_not_as_an_alias_bomb(tmp_path):
    path = tmp_path / "huge.yaml"
    items = ", ".join("1" for _ in range(MAX_NODES + 1000))
    path.write_text(FIVEBAR.read_text() + f"\nextra: [{items}]\n", encoding="utf-8")
    out = run("validate", str(path))
    assert out.returncode == 1
    (line,) = out.stderr.splitlines()
    assert f"more than {MAX_NODES} values" in line and "'extra'" in line
    assert "alias" not in line
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text(
        FIVEBAR.read_text()
        + "\nextra:\n  a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n"
        + "".join(f"  {c}{k}: &{c}{k} [{', '.join([f'*{p}'] * 10)}]\n" for k, (c, p) in enumerate(zip("bcdefg", ["a", "b0", "c1", "d2", "e3", "f4"], strict=True))),
        encoding="utf-8",
    )
    out = run("validate", str(bomb))
    assert out.returncode == 1 and "aliases (*name) repeat" in out.stderr


def test_thousands_of_problems_are_capped(tmp_path):
    path = tmp_path / "dups.yaml"
    limbs = "  - {name: L}\n" * 5000
    path.write_text(
        "name: dups\nobject: {position: [0, 0, 0]}\nlimbs:\n" + limbs + "contacts:\n  - {name: c, limb: L, type: complete}\n",
        encoding="utf-8",
    )
    out = run("validate", str(path))
    assert out.returncode == 1
    lines = out.stderr.splitlines()
    assert len(lines) == MAX_PROBLEMS + 1
    assert "duplicate limb name 'L'" in lines[0]
    assert lines[-1].endswith(f"problems not shown (the first {MAX_PROBLEMS} are listed above)")
    assert f"{4999 - MAX_PROBLEMS} more problems" in lines[-1]


def test_a_long_output_name(tmp_path):
    target = tmp_path / ("r" * 245 + ".json")
    out = CliRunner().invoke(app, ["analyze", str(FIVEBAR), "-f", "json", "-o", str(target)])
    assert out.exit_code == 0, out.output
    assert json.loads(target.read_text())["name"] == "fivebar-a"


def test_line_separators_in_names_are_escaped_in_jsonl(tmp_path):
    path = tmp_path / "sep.yaml"
    path.write_text(FIVEBAR.read_text().replace("name: fivebar-a", 'name: "a\\u2028b\\u2029c"'), encoding="utf-8")
    out = run("analyze", str(path), str(FIVEBAR), "--format", "jsonl")
    assert out.returncode == 0, out.stderr
    assert "\u2028" not in out.stdout and "\u2029" not in out.stdout
    records = out.stdout.splitlines()  # str.splitlines splits at U+2028 too
    assert len(records) == 2
    assert json.loads(records[0])["name"] == "a\u2028b\u2029c"


def test_a_tolerance_below_the_machine_precision_is_a_usage_error():
    for command in (["analyze", str(FIVEBAR)], ["sweep", str(FIVEBAR), "--vary", "j1=0.5:0.6:2"], ["plot", str(FIVEBAR), "-o", "x.png"]):
        out = run(*command, "--tol", "1e-320")
        assert out.returncode == 2, out.stderr
        assert "machine precision" in out.stderr and "RuntimeWarning" not in out.stderr and out.stdout == ""
    assert run("analyze", str(FIVEBAR), "--tol", "2.3e-16").returncode == 0
