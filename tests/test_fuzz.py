"""Fuzzing in the test suite: a short campaign, systematic damage, and the corpus of past failures.

The cases and the judge are those of ``tests/fuzz_campaign.py`` (whose docstring says what a case
must do to pass); ``make fuzz`` runs the long campaign with the same code. Every file in
``tests/fuzz_corpus/`` once failed a campaign; each is replayed here with every command.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest
from typer.testing import CliRunner

from manipcli.cli import app

import fuzz_campaign as FZ
from conftest import ROOT, SPECS

SHORT_CAMPAIGN = int(os.environ.get("MANIP_FUZZ_EXAMPLES", "500"))
FIVEBAR = (SPECS / "fivebar_a.yaml").read_bytes()
CORPUS_FILES = sorted(p for p in FZ.CORPUS.iterdir() if p.name != "README.md")
CORPUS_COMMANDS = [
    ("analyze", "--format", "json"),
    ("analyze", "--format", "json", "--directions"),
    ("analyze",),
    ("validate",),
    ("matrices", "--format", "json"),
    ("matrices",),
]


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


def assert_passes(case: FZ.Case, workdir: Path) -> FZ.Outcome:
    outcome = FZ.run(case, workdir)
    assert outcome.failure is None, (
        f"manip {' '.join(case.command)} on a file made by [{' '.join(case.recipe)}]:\n{outcome.failure}"
    )
    return outcome


# --- the short campaign -----------------------------------------------------------------------


@pytest.fixture(scope="module")
def short_campaign() -> FZ.Report:
    """:data:`SHORT_CAMPAIGN` cases of the long campaign's generator, from a fixed seed."""
    return FZ.campaign(SHORT_CAMPAIGN, seed=0, all_specs=False)


def _listed(failures: list[tuple[FZ.Case, FZ.Outcome]]) -> str:
    return "\n".join(
        f"[{' '.join(c.recipe)}] manip {' '.join(c.command)}: {(o.failure or '').splitlines()[0][:300]}"
        for c, o in failures[:10]
    )


def test_short_campaign_ends_cleanly(short_campaign):
    """Exit code 0 or 1, no traceback, in time; one well-formed message per problem; strict JSON."""
    assert short_campaign.cases == SHORT_CAMPAIGN
    bad = [(c, o) for c, o in short_campaign.failures if FZ.kind(o.failure or "") != "unsupported numbers"]
    assert not bad, f"{len(bad)} of {short_campaign.cases} cases failed:\n{_listed(bad)}"
    assert short_campaign.exit_codes[0] > SHORT_CAMPAIGN // 10  # enough cases reach the analysis


def test_short_campaign_prints_only_supported_numbers(short_campaign):
    """No uncounted zero, no unwarned eigenvalue below the round-off of the largest, coincident
    indices that agree (the numerical half of the judge; see tests/test_numerics.py)."""
    bad = [(c, o) for c, o in short_campaign.failures if FZ.kind(o.failure or "") == "unsupported numbers"]
    assert not bad, f"{len(bad)} of {short_campaign.cases} cases failed:\n{_listed(bad)}"


def test_the_judge_takes_a_warning_of_the_file_at_its_place_for_a_warning():
    """``FILE:LINE:COL: key: warning: ...`` (an angle in radians over a full turn) passes on exit 0
    when the position is in the file, and does not excuse the numbers as the analysis's do."""
    case = FZ.Case(FIVEBAR, ("validate",), ("judge",))
    file = "case.yaml"

    def judged(stderr: str) -> str | None:
        return FZ.judge(case, file, SimpleNamespace(exception=None, exit_code=0, stdout="", stderr=stderr))

    assert judged(f"{file}:21:58: limbs[0].joints[0].theta: warning: 33.6 rad is more than a full turn\n") is None
    assert judged(f"{file}: warning: the system is hyperstatic\n") is None
    assert "outside the file" in (judged(f"{file}:999:1: limbs[0].joints[0].theta: warning: x\n") or "")
    assert "not a warning" in (judged(f"{file}:21:58: limbs[0].joints[0].theta: 33.6\n") or "")
    assert FZ._is_warning(file, f"{file}:3:4: rpy[2]: warning: y") and not FZ._is_warning(file, f"{file}:3:4: oops")


# --- systematic damage to the five-bar --------------------------------------------------------


@pytest.mark.parametrize("cut", range(0, len(FIVEBAR), 17))
def test_every_truncation(workdir, cut):
    assert_passes(FZ.Case(FIVEBAR[:cut], ("analyze", "--format", "json"), ("truncate",)), workdir)


@pytest.mark.parametrize("byte", range(256))
def test_every_byte_inserted_in_a_value(workdir, byte):
    at = FIVEBAR.index(b"a: 1.092033") + 4
    raw = FIVEBAR[:at] + bytes([byte]) + FIVEBAR[at:]
    assert_passes(FZ.Case(raw, ("validate",), (f"byte 0x{byte:02x}",)), workdir)


@pytest.mark.parametrize("encoding", FZ.ENCODINGS)
def test_other_encodings(workdir, encoding):
    raw = FIVEBAR.decode("utf-8").replace("name: fivebar-a", "name: fivebar-é").encode(encoding)
    outcome = assert_passes(FZ.Case(raw, ("analyze", "--format", "json"), (encoding,)), workdir)
    assert outcome.exit_code == (0 if encoding == "utf-8-sig" else 1)


@pytest.mark.parametrize("k", [0, 1, 2, 3, 5, 8, 13])
def test_every_line_dropped_or_doubled(workdir, k):
    lines = FIVEBAR.split(b"\n")
    for i in range(k, len(lines), 7):
        for new in ([], [lines[i], lines[i]]):
            raw = b"\n".join(lines[:i] + new + lines[i + 1 :])
            assert_passes(FZ.Case(raw, ("analyze", "--format", "json"), (f"line {i}",)), workdir)


# --- the corpus of cases that once failed -----------------------------------------------------


def test_the_corpus_is_described():
    readme = (FZ.CORPUS / "README.md").read_text(encoding="utf-8")
    assert CORPUS_FILES
    for path in CORPUS_FILES:
        assert f"`{path.name}`" in readme, f"{path.name} is not described in fuzz_corpus/README.md"


@pytest.mark.parametrize("command", CORPUS_COMMANDS, ids=lambda c: "-".join(c).replace("--", ""))
@pytest.mark.parametrize("path", CORPUS_FILES, ids=lambda p: p.name)
def test_corpus(workdir, path, command):
    assert_passes(FZ.Case(path.read_bytes(), command, (f"corpus/{path.name}",)), workdir)


@pytest.mark.parametrize("name", ["[red]r[/red]", "x [/bold] y", "[link=http://x]y[/link]", "\\[escaped]"])
def test_names_are_shown_verbatim_in_tables(workdir, name):
    """A mechanism's or a joint's name is text, not console markup: the tables print it as written."""
    text = FIVEBAR.decode().replace("name: fivebar-a", f"name: {json.dumps(name)}").replace("name: j1,", f"name: {json.dumps(name)},")
    for command in (["analyze"], ["matrices"]):
        path = workdir / "markup.yaml"
        path.write_text(text, encoding="utf-8")
        result = CliRunner().invoke(app, [command[0], str(path)])
        assert result.exit_code == 0 and result.exception is None, f"{command}: {result.exception!r} {result.stderr}"
        assert name in result.stdout, f"{command}: {name!r} is not in the output"


def test_corpus_in_a_real_process():
    """``python -m manipcli`` on all the corpus files at once: exit 1 (some are invalid), one
    message per problem, never a traceback."""
    env = {k: v for k, v in os.environ.items() if k != "MANIP_DEBUG"}
    env["PYTHONPATH"] = str(ROOT)
    for command in (["validate"], ["analyze", "--format", "jsonl"]):
        proc = subprocess.run(
            [sys.executable, "-m", "manipcli", *command, *map(str, CORPUS_FILES)],
            capture_output=True,
            text=True,
            timeout=120,
            env=env,
        )
        assert proc.returncode == 1, proc.stderr
        assert "Traceback" not in proc.stderr and "internal error" not in proc.stderr, proc.stderr
        if command == ["validate"]:
            assert proc.stdout == ""
            continue
        # the valid files are analysed all the same, and only they: a line each
        errors = [ln for ln in proc.stderr.splitlines() if ": warning: " not in ln]
        bad = {str(p) for p in CORPUS_FILES if any(ln.startswith(f"{p}:") for ln in errors)}
        printed = [json.loads(line)["file"] for line in proc.stdout.splitlines()]
        assert bad and printed == [str(p) for p in CORPUS_FILES if str(p) not in bad]
