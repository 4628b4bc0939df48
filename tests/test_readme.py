"""The README as a new user reads it from the top: the commands it gives can be typed as shown."""

from __future__ import annotations

import re

from conftest import ROOT

README = (ROOT / "README.md").read_text(encoding="utf-8")


def _commands() -> list[tuple[int, str]]:
    """Every line of the README's shell blocks, with its offset in the text."""
    out = []
    for block in re.finditer(r"```sh\n(.*?)```", README, flags=re.S):
        start = block.start(1)
        for line in block.group(1).splitlines(keepends=True):
            out.append((start, line.strip()))
            start += len(line)
    return out


def test_the_install_command_runs_manip_from_the_environment_it_made():
    first = _commands()[0][1]
    assert "python3 -m venv .venv" in first and ".venv/bin/manip analyze specs/" in first


def test_a_bare_manip_comes_only_after_saying_how_to_put_it_on_the_path():
    said = README.find("source .venv/bin/activate")
    assert said > 0
    bare = [at for at, line in _commands() if re.match(r"manip\b", line)]
    assert bare and min(bare) > said
    prose = [m.start() for m in re.finditer(r"`manip [a-z]", README)]
    assert prose and min(prose) > said
