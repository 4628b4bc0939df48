"""Shared fixtures: byte-stable output, paths to the shipped examples."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

# Under CI the property tests draw the same examples on every run (derandomize), so that a pass or a
# failure is the submission's, not the draw's; locally they explore new examples each run.
settings.register_profile("ci", derandomize=True, database=None)
if os.environ.get("CI"):
    settings.load_profile("ci")

ROOT = Path(__file__).resolve().parent.parent
SPECS = ROOT / "specs"
GOLDEN = ROOT / "golden"


def _examples() -> list[Path]:
    from manipcli.golden import example_files

    return example_files(SPECS)


#: Every example mechanism file: specs/*.yaml, then specs/urdf/*.yaml (which need the extra urdf).
SPEC_FILES = _examples()


def spec_file(stem: str) -> Path:
    """The example file named ``stem`` (in specs/ or one of its folders)."""
    (path,) = [p for p in SPEC_FILES if p.stem == stem]
    return path


@pytest.fixture(autouse=True)
def _stable_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    """Fix the width and switch colour off, so rendered text does not depend on the terminal."""
    monkeypatch.setenv("COLUMNS", "120")
    monkeypatch.setenv("NO_COLOR", "1")
    monkeypatch.delenv("FORCE_COLOR", raising=False)
    monkeypatch.setenv("TERM", "dumb")
