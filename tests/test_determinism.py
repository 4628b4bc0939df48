"""Determinism: the same file gives the same bytes, and principal directions have a fixed sign.

* ``manip analyze`` gives byte-identical JSON (with and without ``--directions``, ``json`` and
  ``jsonl``) and tables for the same files: twice in one process (with other analyses between),
  in separate processes, under different ``PYTHONHASHSEED`` values and BLAS thread counts;
* the sign convention of docs/conventions.md: the largest component of a principal direction's
  task vector (twist or wrench, in the file's units) is positive, or of its joint vector when
  the task vector is 0; the same for the directions of infinite eigenvalues.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

import manipcli
from manipcli.cli import app

import fuzz_campaign as FZ
import mechanisms as M
from conftest import ROOT, SPECS


def _files(directory: Path) -> list[str]:
    """The shipped five-bars and mechanisms that exercise every part of the output: weights,
    prismatic joints, hyperstatic forces, zero and infinite eigenvalues, warnings."""
    mechs = {
        "stewart": M.stewart(),
        "weighted": M.random_mechanism_set(3, seed=5)[0],
        "spatial": M.random_mechanism_set(3, seed=5)[1],
        "hyperstatic": M.parallelogram(3),
        "near_singular": M.fivebar_from_points({**M.FIVEBAR_POINTS, "j4": (1.42, 0.4)}),
        "two_fingers": M.two_finger_point_grasp(passive_tip=True),
    }
    paths = [str(SPECS / f"fivebar_{c}.yaml") for c in "abc"]
    for name, mech in mechs.items():
        path = directory / f"{name}.yaml"
        path.write_text(yaml.safe_dump(mech, sort_keys=False), encoding="utf-8")
        paths.append(str(path))
    return paths


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> list[str]:
    return _files(tmp_path_factory.mktemp("determinism"))


COMMANDS = [
    ["analyze", "--format", "jsonl", "--directions"],
    ["analyze", "--format", "json"],
    ["analyze"],
]


def run_in_process(args: list[str]) -> bytes:
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    return result.stdout_bytes


def run_in_subprocess(args: list[str], **env: str) -> bytes:
    environ = {k: v for k, v in os.environ.items() if k != "MANIP_DEBUG"}
    environ.update(PYTHONPATH=str(ROOT), COLUMNS="120", NO_COLOR="1", TERM="dumb", **env)
    proc = subprocess.run(
        [sys.executable, "-m", "manipcli", *args], capture_output=True, timeout=120, env=environ, check=False
    )
    assert proc.returncode == 0, proc.stderr.decode()
    return proc.stdout


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: " ".join(c[1:]) or "table")
def test_same_bytes_in_one_process(files, command):
    first = run_in_process([*command, *files])
    for mech in M.random_mechanism_set(5, seed=99):  # other work in between
        manipcli.analyze(mech)
    assert run_in_process([*command, *files]) == first
    assert run_in_process([*command, *reversed(files)]) != first or len(files) == 1  # (the guard works)


def test_same_bytes_across_processes_and_hash_seeds(files):
    """Four processes: two hash seeds, a random one, and one BLAS thread instead of the default."""
    command = COMMANDS[0]
    reference = run_in_process([*command, *files])
    outputs = {
        "PYTHONHASHSEED=0": run_in_subprocess([*command, *files], PYTHONHASHSEED="0"),
        "PYTHONHASHSEED=12345": run_in_subprocess([*command, *files], PYTHONHASHSEED="12345"),
        "PYTHONHASHSEED=random": run_in_subprocess([*command, *files], PYTHONHASHSEED="random"),
        "one BLAS thread": run_in_subprocess(
            [*command, *files], PYTHONHASHSEED="7", OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1"
        ),
    }
    for label, out in outputs.items():
        assert out == reference, f"{label}: the output differs"


def test_the_table_is_the_same_in_a_process(files):
    assert run_in_subprocess([*COMMANDS[2], *files], PYTHONHASHSEED="3") == run_in_process([*COMMANDS[2], *files])


def test_json_is_keyed_in_a_fixed_order(files):
    """The order of keys is the interface's (insertion order), not a hash order."""
    docs = [json.loads(line) for line in run_in_process([*COMMANDS[0], *files]).decode().splitlines()]
    keys = [list(doc) for doc in docs]
    assert all(k == keys[0] for k in keys)
    assert keys[0][:5] == ["format", "name", "file", "planar", "sizes"]


# --- the sign convention ----------------------------------------------------------------------


def _sign_problem(vector: list[float], label: str) -> str | None:
    v = np.asarray(vector, dtype=float)
    if v.size == 0 or not np.any(v):
        return None
    big = np.abs(v).max()
    first = int(np.flatnonzero(np.abs(v) >= big * (1 - 1e-9))[0])  # the first of tied components
    return None if v[first] > 0 else f"{label}: largest component {v[first]:.6g} of {np.round(v, 6).tolist()}"


def sign_problems(doc: dict, label: str) -> tuple[int, list[str]]:
    """How many directions a result has, and those that break the convention."""
    checked, problems = 0, []
    for name in M.INDEX_NAMES:
        ix = doc[name]
        for k, row in enumerate(ix["directions"]):
            task, joint = row["task"], row["joint"]
            if any(task):
                problems.append(_sign_problem(task, f"{label} {name}[{k}] task"))
            else:
                problems.append(_sign_problem(joint, f"{label} {name}[{k}] joint (task 0)"))
            checked += 1
        for k, row in enumerate(ix["infinite_directions"]):
            problems.append(_sign_problem(row["task"], f"{label} {name} infinite[{k}]"))
            checked += 1
    return checked, [p for p in problems if p]


SIGN_CASES = {f"random_{i}": m for i, m in enumerate(M.random_mechanism_set(60, seed=7))}
SIGN_CASES |= {"stewart": M.stewart(), "parallelogram": M.parallelogram(3), "fivebar_c": M.fivebar("c")}


def _assert_convention(results: dict[str, dict], at_least: int = 1) -> None:
    checked, problems = 0, []
    for label, doc in results.items():
        n, found = sign_problems(doc, label)
        checked += n
        problems += found
    assert checked >= at_least
    bad = sorted({p.split(" ")[0] for p in problems})
    assert not problems, (
        f"{len(problems)} of {checked} directions have a negative largest component, in "
        f"{len(bad)} of {len(results)} mechanisms; e.g.\n" + "\n".join(problems[:8])
    )


def test_sign_convention():
    _assert_convention({n: manipcli.analyze(m).to_dict(directions=True) for n, m in SIGN_CASES.items()}, 500)


def test_sign_convention_of_the_five_bar_c():
    """The smallest reproducer: ``manip analyze specs/fivebar_c.yaml --directions``."""
    _assert_convention({"fivebar_c": manipcli.analyze(SPECS / "fivebar_c.yaml").to_dict(directions=True)})


@pytest.mark.parametrize("s", [1e-3, 1e3])
def test_sign_convention_in_other_length_units(s):
    """The convention holds for the vectors as reported, in the file's units, whatever they are."""
    results = {}
    for name in ("fivebar_c", "stewart", "random_3", "random_4"):
        mech = M.copy_mech(SIGN_CASES[name])
        mech.pop("weights", None)
        FZ.scale_lengths(mech, s)
        results[f"{name}x{s:g}"] = manipcli.analyze(mech).to_dict(directions=True)
    _assert_convention(results)
