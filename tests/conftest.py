"""Shared fixtures: byte-stable output, a private validator cache, paths to the shipped examples."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SPECS = ROOT / "specs"
GOLDEN = ROOT / "golden"


@pytest.fixture(scope="session", autouse=True)
def _private_cache(tmp_path_factory: pytest.TempPathFactory):
    """The compiled validator is cached in a directory of the test run, not the user's own
    (the processes that tests start inherit it)."""
    before = os.environ.get("MANIPCLI_CACHE_DIR")
    os.environ["MANIPCLI_CACHE_DIR"] = str(tmp_path_factory.mktemp("manipcli-cache"))
    yield
    if before is None:
        os.environ.pop("MANIPCLI_CACHE_DIR", None)
    else:
        os.environ["MANIPCLI_CACHE_DIR"] = before


@pytest.fixture(autouse=True)
def _stable_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    """Fix the width and switch colour off, so rendered text does not depend on the terminal."""
    monkeypatch.setenv("COLUMNS", "120")
    monkeypatch.setenv("NO_COLOR", "1")
    monkeypatch.delenv("FORCE_COLOR", raising=False)
    monkeypatch.setenv("TERM", "dumb")
