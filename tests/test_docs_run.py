"""Every example of the README and of docs/*.md, run as written and in order, in a copy of the
checkout, after the README's first command: a fresh virtual environment with `pip install .`
(no extra; the extras are installed where the README and the docs say so, by their own
commands). Each command must exit 0, and none may change a file of the checkout.

The copy holds the files git tracks (those a clone gets). Shell blocks run line by line (a line
ending in a backslash continues), with the environment's bin/ first on the path, as after
`source .venv/bin/activate`; Python blocks run whole with its interpreter. `make test` is the
suite itself and is not run again.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT

DOCS = ["README.md", *sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "docs").glob("*.md"))]
SKIPPED = {"make test"}  # the test suite itself


def examples(text: str) -> list[tuple[str, str]]:
    """The runnable examples of a Markdown text, in order: ``("sh", command)`` for each command of
    its shell blocks (comment lines left out, continued lines joined) and ``("python", code)``
    for each Python block."""
    out: list[tuple[str, str]] = []
    for block in re.finditer(r"^```(sh|python)\n(.*?)^```", text, flags=re.S | re.M):
        kind, body = block.group(1), block.group(2)
        if kind == "python":
            out.append(("python", body))
            continue
        command = ""
        for line in body.splitlines():
            if not command and (not line.strip() or line.lstrip().startswith("#")):
                continue
            command += line.rstrip()
            if command.endswith("\\"):
                command = command[:-1] + " "
                continue
            out.append(("sh", " ".join(command.split())))
            command = ""
    return out


def tracked_files() -> list[str]:
    done = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True)
    return [f for f in done.stdout.decode().split("\0") if f and (ROOT / f).is_file()]


def digests(root: Path, files: list[str]) -> dict[str, str]:
    return {f: hashlib.sha256((root / f).read_bytes()).hexdigest() for f in files}


def test_the_examples_are_found():
    """The parser finds what a reader sees: the README's install line first, the docs' commands,
    a command continued over two lines as one, and the Python blocks."""
    readme = examples((ROOT / "README.md").read_text(encoding="utf-8"))
    assert readme[0][1].startswith("python3 -m venv .venv && .venv/bin/pip install . ")
    assert ("sh", "manip validate specs/*.yaml # silent when valid; every problem of every file otherwise") in readme
    plots = examples((ROOT / "docs" / "plots.md").read_text(encoding="utf-8"))
    assert any(c.startswith("manip plot specs/fivebar_a_limits.yaml") and "--polytopes -o fivebar_polytopes.png" in c for _, c in plots)
    assert sum(kind == "python" for kind, _ in readme) == 1
    every = [c for doc in DOCS for c in examples((ROOT / doc).read_text(encoding="utf-8"))]
    assert len(every) > 30


@pytest.mark.slow
def test_every_example_runs_as_written_after_the_readme_s_install(tmp_path):
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("needs the git checkout (the files a clone holds)")
    files = tracked_files()
    copy = tmp_path / "manipcli"
    for f in files:
        (copy / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / f, copy / f)
    before = digests(copy, files)
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH", "PYTHONHOME", "MANIP_DEBUG")}
    env["PATH"] = os.pathsep.join([str(copy / ".venv" / "bin"), str(Path(sys.executable).parent), env.get("PATH", "")])
    env["VIRTUAL_ENV"] = str(copy / ".venv")
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    ran = []
    for doc in DOCS:
        for kind, code in examples((ROOT / doc).read_text(encoding="utf-8")):
            if kind == "sh" and code.split(" #")[0].strip() in SKIPPED:
                continue
            if kind == "sh":
                args: list[str] = ["bash", "-c", code]
            else:
                args = [str(copy / ".venv" / "bin" / "python"), "-c", code]
            done = subprocess.run(args, cwd=copy, env=env, capture_output=True, text=True, timeout=900)
            assert done.returncode == 0, f"{doc}: {code}\nexit {done.returncode}\n{done.stderr[-3000:]}"
            ran.append((doc, code))
    assert ran[0][0] == "README.md" and ran[0][1].startswith("python3 -m venv .venv")
    assert not (copy / ".venv" / "bin" / "manip").is_symlink()  # a real environment was made
    after = digests(copy, files)
    changed = [f for f in files if before[f] != after[f]]
    assert not changed, f"the examples changed files of the checkout: {changed}"
