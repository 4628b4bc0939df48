"""Shared fixtures: byte-stable output, paths to the shipped examples."""

from __future__ import annotations

from pathlib import Path

import pytest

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
