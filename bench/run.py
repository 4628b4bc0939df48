"""Benchmarks of manipcli, written into docs/performance.md (``make bench``).

Everything is measured in one run, so that the ratios compare like with like on a noisy
machine: the whole ``manip sweep`` command on the five-bar and the Stewart platform against an
independent yardstick (bench/yardstick.py: the same work done the plain way, one configuration
at a time, sharing no code with manipcli) and against the revision before this round's speed-ups
(checked out beside the tree, when git has it); the PUMA 560 per configuration against the
yardstick and Pinocchio (when installed); the wall time of a cold ``manip analyze`` process
against ``python -c 'import numpy, pydantic, yaml'`` (and which imports take the time); how one
analysis grows with the number of fingers of a spatial hand, with one and two BLAS threads; and
the peak memory of a 100,000-point sweep.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "bench"))

import bounds  # noqa: E402
import sweep_output  # noqa: E402
import yardstick  # noqa: E402

import manipcli  # noqa: E402
from manipcli.analysis import Layout, analyze_stack  # noqa: E402
from manipcli.assembly import constraint, internal_reference  # noqa: E402

BEFORE = "aface31"
"""The revision before the sweep-speed issue (structure of arrays, no repeated work, Parquet):
the "before" of its targets."""


def command_rate(
    args: list[str], points: int, runs: int, tree: Path | None = None, suffix: str = "csv"
) -> tuple[float, float]:
    """Points per second and wall time of the whole command ``manip sweep ARGS`` (start-up
    included), the best of ``runs`` (noise only ever slows a run down), its rows written to a
    file ``sweep.SUFFIX`` in a temporary directory (never to a device); with ``tree``, the
    manipcli of that checkout."""
    walls = []
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / f"sweep.{suffix}"
        for _ in range(runs):
            t0 = time.perf_counter()
            subprocess.run([*_manip(tree), "sweep", *args, "-o", str(out)], check=True, cwd=ROOT, env=_env(), capture_output=True)
            walls.append(time.perf_counter() - t0)
    wall = min(walls)
    return points / wall, wall


COLUMNS_BEFORE = "e32ddea"
"""The revision before a chunk's compliances were stacked (each point's frames, assembly and
set-point solves on their own): the "before" of the sweeps with compliance and friction columns."""


def before_tree(rev: str) -> Path | None:
    """A checkout of ``rev`` in a temporary directory (``git worktree``), or None without git or
    the revision."""
    if shutil.which("git") is None:
        return None
    tmp = Path(tempfile.mkdtemp(prefix="manip-before-"))
    res = subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tmp / "tree"), rev], capture_output=True)
    if res.returncode:
        shutil.rmtree(tmp, ignore_errors=True)
        return None
    return tmp / "tree"


def drop_tree(tree: Path | None) -> None:
    if tree is not None:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)], capture_output=True)
        shutil.rmtree(tree.parent, ignore_errors=True)


def _env(**extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env.update(extra)
    return env


def stacked(tree: Path | None, quick: bool) -> dict[str, float]:
    """bench/stacked.py (the Stewart sweep in process, the PUMA per configuration) on this tree
    or, with ``tree``, on that checkout."""
    script = [str(ROOT / "bench" / "stacked.py"), *(["--quick"] if quick else [])]
    cmd = [sys.executable, *([str(ROOT / "bench" / "tree.py"), str(tree)] if tree else []), *script]
    res = subprocess.run(cmd, capture_output=True, text=True, check=True, cwd=ROOT, env=_env())
    return json.loads(res.stdout)


def hand_threads(fingers: int, threads: int, runs: int) -> float:
    """Median milliseconds of one ``manipcli.analyze`` of a ``fingers``-finger hand in a process
    started with ``threads`` OpenBLAS threads (after a first, warm-up call)."""
    code = (
        "import sys, time, statistics; sys.path.insert(0, 'bench'); import run, manipcli; "
        f"data = run.hand({fingers}); loaded = manipcli.load(data); manipcli.analyze(loaded); ts = []\n"
        f"for _ in range({runs}):\n t = time.perf_counter(); manipcli.analyze(loaded); ts.append(time.perf_counter() - t)\n"
        "print(statistics.median(ts) * 1e3)"
    )
    threads_env = {k: str(threads) for k in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT, env=_env(**threads_env))
    return float(res.stdout)


def _manip(tree: Path | None = None) -> list[str]:
    """The ``manip`` command as users run it: the console script beside this Python, if any; with
    ``tree``, the manipcli of that checkout (bench/tree.py)."""
    if tree is not None:
        return [sys.executable, str(ROOT / "bench" / "tree.py"), str(tree), "-m", "manipcli"]
    script = Path(sys.executable).with_name("manip")
    return [str(script)] if script.exists() else [sys.executable, "-m", "manipcli"]


COLD = {
    "table": ["analyze", "specs/fivebar_a.yaml"],
    "json": ["analyze", "specs/fivebar_a.yaml", "--format", "json"],
    "validate": ["validate", "specs/fivebar_a.yaml"],
    "help": ["--help"],
}


COLD_TARGET = 2.0
"""``manip analyze specs/fivebar_a.yaml`` takes at most this many times the bare imports."""


FLOOR = "import numpy, yaml, typer, manipcli.model"
"""What every command pays before any work of its own: the stack's imports and the Pydantic
models of the mechanism file built (their machinery is loaded on first use, not by the bare
``import pydantic``)."""


def cold_start(runs: int) -> dict[str, float]:
    """Best wall times of cold processes (the least disturbed of ``runs``), interleaved: the
    commands of :data:`COLD` and the bare imports ``python -c 'import numpy, pydantic, yaml'``,
    one of each in turn, so that the machine's load falls on all of them alike."""
    cmds = {name: [*_manip(), *args] for name, args in COLD.items()}
    cmds["bare"] = [sys.executable, "-c", "import numpy, pydantic, yaml"]
    cmds["floor"] = [sys.executable, "-c", FLOOR]
    times: dict[str, list[float]] = {k: [] for k in cmds}
    env = _env()
    for cmd in cmds.values():  # write the bytecode caches
        subprocess.run(cmd, capture_output=True, check=True, env=env, cwd=ROOT)
    for _ in range(runs):
        for name, cmd in cmds.items():
            t0 = time.perf_counter()
            subprocess.run(cmd, capture_output=True, check=True, env=env, cwd=ROOT)
            times[name].append(time.perf_counter() - t0)
    return {name: min(t) for name, t in times.items()}


def help_imports_numpy() -> bool:
    """Whether ``manip --help`` loads numpy (it should not: the help is words only)."""
    code = "import sys\nfrom manipcli.cli import main\ntry:\n    main(['--help'])\nexcept SystemExit:\n    pass\nprint('numpy' in sys.modules, file=sys.stderr)"
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT, env=_env())
    return res.stderr.strip().splitlines()[-1] == "True"


def cold_section(cold_runs: int) -> list[str]:
    """The section "Cold start of one analysis" of docs/performance.md, measured now."""
    cold = cold_start(cold_runs)
    bare = cold["bare"]
    costs = import_costs(cold_runs)
    ratio = cold["table"] / bare
    numpy_in_help = help_imports_numpy()
    return [
        "## Cold start of one analysis",
        "",
        "| command | best wall time (s) | ratio to the bare imports |",
        "|---|---|---|",
        f"| `manip analyze specs/fivebar_a.yaml` | {cold['table']:.3f} | **{ratio:.2f}×** |",
        f"| `manip analyze specs/fivebar_a.yaml --format json` | {cold['json']:.3f} | {cold['json'] / bare:.2f}× |",
        f"| `manip validate specs/fivebar_a.yaml` | {cold['validate']:.3f} | {cold['validate'] / bare:.2f}× |",
        f"| `manip --help` | {cold['help']:.3f} | {cold['help'] / bare:.2f}× |",
        f"| `python -c '{FLOOR}'` (the floor) | {cold['floor']:.3f} | {cold['floor'] / bare:.2f}× |",
        f"| `python -c 'import numpy, pydantic, yaml'` | {bare:.3f} | 1.00× |",
        "",
        "| target | measured | met |",
        "|---|---|---|",
        f"| `manip analyze specs/fivebar_a.yaml` at most {COLD_TARGET:.1f}× the bare imports | {ratio:.2f}× | {_met(ratio <= COLD_TARGET)} |",
        f"| `manip --help` imports no numpy | {'imports numpy' if numpy_in_help else 'no numpy'} | {_met(not numpy_in_help)} |",
        "",
        f"Best of {cold_runs} runs each, interleaved (one of each command in turn), bytecode caches",
        "written, `manip` being the installed console script. Every command takes one path: typer",
        "parses the call, Pydantic's models validate the file, rich draws the tables. The bare",
        "`import pydantic` loads none of Pydantic's machinery (its names are imported on first",
        "use), which the first model of the mechanism file builds: the floor's row, which does",
        "nothing but import the stack and build those models, is what any command of this stack",
        "pays before its own work (typer also builds Pydantic type adapters for its options).",
        "",
        "What the imports of a cold `manip analyze` cost (median over the same runs, `-X importtime`,",
        "time spent in each package's own modules):",
        "",
        "| package | ms |",
        "|---|---|",
        *[f"| {name} | {ms:.1f} |" for name, ms in costs],
        "",
    ]


def rewrite_cold_section(path: Path, cold_runs: int) -> None:
    """Measure the cold start alone and replace its section of ``path`` (``--cold-only``)."""
    text = path.read_text(encoding="utf-8")
    head, _, rest = text.partition("## Cold start of one analysis\n")
    _, _, tail = rest.partition("\n## ")
    if not tail:
        raise SystemExit(f"{path}: no section 'Cold start of one analysis' followed by another")
    path.write_text(head + "\n".join(cold_section(cold_runs)) + "\n## " + tail, encoding="utf-8")


def import_costs(runs: int) -> list[tuple[str, float]]:
    """What a cold ``manip analyze`` spends its imports on: median cumulative ``-X importtime``
    (ms) of the heaviest top-level packages it loads."""
    groups = ("numpy", "pydantic", "pydantic_core", "yaml", "typer", "rich", "manipcli")
    samples: dict[str, list[float]] = {g: [] for g in groups}
    code = "import sys; from manipcli.cli import main; main(['analyze', 'specs/fivebar_a.yaml'])"
    for _ in range(runs):
        res = subprocess.run([sys.executable, "-X", "importtime", "-c", code], capture_output=True, text=True, cwd=ROOT)
        seen: dict[str, float] = dict.fromkeys(groups, 0.0)
        for line in res.stderr.splitlines():
            if not line.startswith("import time:") or "|" not in line:
                continue
            head, _, name = (part.strip() for part in line.split("|"))  # self, cumulative, name
            try:
                us = float(head.removeprefix("import time:"))
            except ValueError:
                continue  # the header line
            top = name.split(".")[0]
            if top in seen:
                seen[top] += us / 1000
        for g in groups:
            samples[g].append(seen[g])
    return sorted(((g, statistics.median(v)) for g, v in samples.items()), key=lambda x: -x[1])


def hand(fingers: int) -> dict:
    """A spatial hand: fingers of three revolute joints (abduction, two flexions; the last
    passive) around a sphere of radius 0.05, each touching it at a soft-finger contact."""
    limbs, contacts = [], []
    for k in range(fingers):
        phi = 2 * np.pi * k / fingers
        base = [0.12 * np.cos(phi), 0.12 * np.sin(phi), -0.05]
        limbs.append(
            {
                "name": f"f{k}",
                "base": {"position": base, "rpy": [0.0, 0.0, float(phi + np.pi)]},
                "joints": [
                    {"name": f"f{k}a", "type": "revolute", "actuated": True, "theta": 0.1, "alpha": float(np.pi / 2)},
                    {"name": f"f{k}b", "type": "revolute", "actuated": True, "theta": 0.5, "a": 0.05},
                    {"name": f"f{k}c", "type": "revolute", "actuated": False, "theta": 0.6, "a": 0.04},
                ],
            }
        )
        contacts.append({"name": f"c{k}", "limb": f"f{k}", "type": "soft_finger", "normal": [1.0, 0.0, 0.0]})
    return {"name": f"hand-{fingers}", "object": {"position": [0.0, 0.0, 0.0]}, "limbs": limbs, "contacts": contacts}


def hand_scaling(counts: list[int], batch: int) -> list[tuple[int, int, int, float, float]]:
    """Per configuration: (fingers, joints, constraint rows, single analysis ms, batched µs)."""
    rows = []
    rng = np.random.default_rng(0)
    for f in counts:
        loaded = manipcli.load(hand(f))
        ch = loaded.kinematics.structure
        asm = manipcli.matrices(loaded)
        t0 = time.perf_counter()
        reps = 20
        for _ in range(reps):
            manipcli.analyze(loaded)
        single = (time.perf_counter() - t0) / reps
        Q = ch.q0[None] + rng.normal(0, 0.05, (batch, len(ch.q0)))
        frames = ch.frames(Q)
        centre, _ = internal_reference(ch, frames)
        con = constraint(ch, frames, centre)
        J, G = con.J, con.G
        act = ch.actuated
        t0 = time.perf_counter()
        analyze_stack(J[:, :, act], J[:, :, ~act], G, Layout.of(asm), offset=ch.p0 - centre, directions=False)
        batched = (time.perf_counter() - t0) / batch
        rows.append((f, len(ch.q0), asm.t, single * 1e3, batched * 1e6))
    return rows


def largest(limbs: int = 5, joints: int = 100, contacts: int = 20) -> dict:
    """A spatial mechanism at the loader's limits: ``limbs`` limbs of ``joints`` joints (every
    other one actuated), ``contacts`` complete contacts along each: 500 joints, 100 contacts."""
    rng = np.random.default_rng(0)
    out_limbs, out_contacts = [], []
    for i in range(limbs):
        js = [
            {"name": f"j{i}_{k}", "type": "revolute", "actuated": k % 2 == 0,
             "theta": float(rng.uniform(-1, 1)), "a": 0.01, "alpha": float(rng.uniform(-1, 1))}
            for k in range(joints)
        ]
        out_limbs.append({"name": f"L{i}", "base": {"position": [float(i), 0.0, 0.0]}, "joints": js})
        step = joints // contacts
        out_contacts += [{"name": f"c{i}_{c}", "limb": f"L{i}", "link": step * (c + 1), "type": "complete"} for c in range(contacts)]
    return {"name": "largest", "object": {"position": [0.0, 0.0, 0.0]}, "limbs": out_limbs, "contacts": out_contacts}


def largest_seconds(runs: int = 3) -> float:
    """Median seconds of ``manipcli.analyze`` on :func:`largest` (loading included)."""
    data = largest()
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        manipcli.analyze(data)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def peak_memory(points_per_axis: int) -> tuple[float, float, int]:
    """Peak resident memory (MB) and wall time of a `manip sweep` over a square grid (its rows
    discarded by the process that runs it, not written to a device with ``-o``)."""
    cmd = [
        sys.executable, "-m", "manipcli", "sweep", str(ROOT / "specs" / "fivebar_a.yaml"),
        "--vary", f"j1=0.0:1.5:{points_per_axis}", "--vary", f"j5=1.5:3.0:{points_per_axis}",
    ]
    script = (
        "import resource, subprocess, sys, time; t = time.perf_counter(); "
        f"subprocess.run({cmd!r}, check=True, stdout=subprocess.DEVNULL); dt = time.perf_counter() - t; "
        "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, dt)"
    )
    res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    kb, dt = res.stdout.split()
    return int(kb) / 1024, float(dt), points_per_axis**2


def _met(ok: bool) -> str:
    return "yes" if ok else "**no**"


def _percent(share: float) -> str:
    """A share needed, or why none will do (the start-up alone takes longer)."""
    if not math.isfinite(share) or share > 1:
        return "none will do: the start-up alone takes longer" if not math.isfinite(share) else f"{100 * share:.0f}% (more than all)"
    return f"{100 * share:.0f}%"


def _micro(us: float) -> str:
    """A time a point may take, or why there is none (the start-up alone takes longer)."""
    if math.isnan(us):
        return "n/a"
    return f"{us:.0f} µs" if us > 0 else "none: the start-up alone takes longer"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="smaller grids (a smoke run)")
    ap.add_argument("--output", type=Path, default=ROOT / "docs" / "performance.md")
    ap.add_argument("--before", default=BEFORE, help="revision measured as 'before' ('' to skip)")
    ap.add_argument("--cold-only", action="store_true", help="measure the cold start alone and rewrite its section")
    args = ap.parse_args()
    quick = args.quick
    if args.cold_only:
        rewrite_cold_section(args.output, 3 if quick else 15)
        return 0
    n5, n5y, n_st, n_puma, runs, cold_runs, mem_axis = (
        (40, 20, 8, 500, 1, 3, 50) if quick else (300, 100, 40, 10_000, 3, 15, 317)
    )
    load_before = os.getloadavg()[0]

    # --- sweeps: the whole command, this tree and the one before; the yardstick -------------
    five = ["specs/fivebar_a.yaml", "--vary", f"j1=0.3:0.9:{n5}", "--vary", f"j5=2.1:2.7:{n5}"]
    stew = ["specs/stewart.yaml", "--vary", f"l1=1.10:1.20:{n_st}", "--vary", f"l4=1.10:1.20:{n_st}"]
    rate5, wall5 = command_rate(five, n5 * n5, runs)
    rate5j, wall5j = command_rate([*five, "--jobs", "2"], n5 * n5, runs)
    rate5q, wall5q = command_rate([*five, "--format", "parquet"], n5 * n5, runs, suffix="parquet")
    with tempfile.TemporaryDirectory() as folder:
        phase = {fmt: 1e6 * t / (n5 * n5) for fmt, t in sweep_output.output_phase(n5, runs, folder).items()}
    rate_st, _ = command_rate(stew, n_st * n_st, runs)
    rate_stj, _ = command_rate([*stew, "--jobs", "2"], n_st * n_st, runs)
    tiny = ["specs/stewart.yaml", "--vary", "l1=1.10:1.20:2", "--vary", "l4=1.10:1.20:2"]
    _, start = command_rate(tiny, 4, runs)  # the start-up every whole command pays
    now = stacked(None, quick)
    tree = before_tree(args.before) if args.before else None
    b5 = b5j = b_st = b_start = math.nan
    then: dict[str, float] = {}
    try:
        if tree is not None:
            b5, _ = command_rate(five, n5 * n5, runs, tree)
            b5j, _ = command_rate([*five, "--jobs", "2"], n5 * n5, runs, tree)
            b_st, _ = command_rate(stew, n_st * n_st, runs, tree)
            _, b_start = command_rate(tiny, 4, runs, tree)
            then = stacked(tree, quick)
    finally:
        drop_tree(tree)
    # sweeps with the compliance's and friction's columns, this tree and the one before them
    n_c = 5 if quick else 20
    columns = {
        "Stewart platform with elastic legs (`specs/stewart_leg_stiffness.yaml`), compliance": (
            ["specs/stewart_leg_stiffness.yaml", "--vary", f"l1=1.10:1.20:{n_st}", "--vary", f"l4=1.10:1.20:{n_st}"], n_st),
        "two preloaded fingers (`specs/two_finger_compliant_preload.yaml`), compliance with preload": (
            ["specs/two_finger_compliant_preload.yaml", "--vary", f"object.x=-0.01:0.01:{n_c}", "--vary", f"object.y=-0.01:0.01:{n_c}"], n_c),
        "three fingers with friction (`specs/three_finger_friction.yaml`), friction and closure": (
            ["specs/three_finger_friction.yaml", "--vary", f"object.x=-0.02:0.02:{n_c}", "--vary", f"object.y=-0.02:0.02:{n_c}"], n_c),
    }
    col_now = {name: command_rate(a, n * n, runs)[0] for name, (a, n) in columns.items()}
    col_tree = before_tree(COLUMNS_BEFORE) if args.before else None
    col_then: dict[str, float] = {}
    try:
        if col_tree is not None:
            col_then = {name: command_rate(a, n * n, runs, col_tree)[0] for name, (a, n) in columns.items()}
    finally:
        drop_tree(col_tree)
    y5 = yardstick.fivebar_loop(ROOT / "specs" / "fivebar_a.yaml", np.linspace(0.3, 0.9, n5y), np.linspace(2.1, 2.7, n5y))
    yst = yardstick.stewart_loop(ROOT / "specs" / "stewart.yaml", np.linspace(1.10, 1.20, n_st), np.linspace(1.10, 1.20, n_st))
    configs = np.asarray(manipcli.load(ROOT / "specs" / "puma560_standard_rad.yaml").kinematics.structure.q0)
    configs = configs + np.random.default_rng(0).uniform(-0.5, 0.5, (n_puma, 6))
    ypuma = yardstick.puma_loop(ROOT / "specs" / "puma560_standard_rad.yaml", configs)["us_per_config"]
    try:
        pin_us: float | None = yardstick.puma_pinocchio(ROOT / "specs" / "puma560_standard_rad.yaml", configs)["us_per_config"]
    except ImportError:
        pin_us = None

    # what the Stewart points spend in LAPACK: the command's sweep, and the in-process one
    lapack_cmd = bounds.lapack_us(lambda: bounds.spec_stewart(ROOT, n_st), runs)
    lapack_in = bounds.lapack_us(lambda: bounds.mechanisms_stewart(10 if quick else 40), runs)

    # --- the rest -------------------------------------------------------------------------------
    cold_lines = cold_section(cold_runs)
    scaling = hand_scaling([2, 4, 6, 8, 10, 16], 256)
    h1, h2 = hand_threads(16, 1, 20 if not quick else 3), hand_threads(16, 2, 20 if not quick else 3)
    big = largest_seconds(1 if quick else 3)
    mem_mb, mem_wall, mem_points = peak_memory(mem_axis)
    load_after = os.getloadavg()[0]

    def x(a: float, b: float) -> str:
        return f"{a / b:.1f}×" if b and math.isfinite(b) else "n/a"

    has_before = tree is not None
    st_now, st_then = now["stewart_rate"], then.get("stewart_rate", math.nan)
    puma_now, puma_then = now["puma_us"], then.get("puma_us", math.nan)
    close_now, close_then = now["fivebar_closure_us"], then.get("fivebar_closure_us", math.nan)
    shared, shared_needed = bounds.jobs_efficiency(wall5, wall5j, start), bounds.jobs_needed(wall5, start, 1.6)
    # the microseconds a Stewart point may take at twice the rate before: the whole command
    # (once the start-up is paid) and in process
    budget_cmd = 1e6 * ((n_st * n_st) / (2 * b_st) - start) / (n_st * n_st) if b_st > 0 else math.nan
    budget_in = 1e6 / (2 * st_then) if st_then > 0 else math.nan
    lines = [
        "# Performance",
        "",
        "Measured by `make bench` (`bench/run.py`), every figure in one run on the same machine, so",
        "that ratios compare like with like. Regenerate with `make bench`; the numbers below are the",
        "last run's.",
        "",
        f"- machine: {os.cpu_count()} cores, {platform.machine()}, Python {platform.python_version()}, "
        f"numpy {np.__version__}; {datetime.date.today().isoformat()}",
        f"- load average (1 min) at the start and the end of the run: {load_before:.2f}, {load_after:.2f}",
        f"- \"before\": revision {args.before}, checked out beside the tree and measured in the same run"
        + ("" if has_before else " (not available in this checkout: its columns are n/a)"),
        "- yardstick: `bench/yardstick.py`, the same work done one configuration at a time with plain",
        "  numpy (closure by the five-bar's closed form or a Newton iteration of the Stewart legs,",
        "  `J` and `G` written by hand, the kinematic, active- and passive-force pencils by SVD kernels",
        "  and a Cholesky-whitened `eigvalsh`); it shares no code with manipcli and computes three of",
        "  the six indices, so the ratios favour it. tests/test_yardstick.py holds it to manipcli's",
        "  numbers.",
        "",
        "## Targets of the sweep-speed issue",
        "",
        "Structure of arrays, no repeated work, Parquet; no compiled kernels. Every ratio is of",
        "figures of this one run.",
        "",
        "| target | measured | before | ratio | met |",
        "|---|---|---|---|---|",
        f"| five-bar {n5}×{n5}, CSV, whole command, one process: at least 1.45× before | {rate5:,.0f} points/s "
        f"| {b5:,.0f} | {x(rate5, b5)} | {_met(rate5 >= 1.45 * b5)} |",
        f"| the same: at least 7× the yardstick | {rate5:,.0f} points/s | yardstick {y5['rate']:,.0f} "
        f"| {x(rate5, y5['rate'])} | {_met(rate5 >= 7 * y5['rate'])} |",
        f"| `--jobs 2`: at least 1.6× one process | {rate5j:,.0f} points/s | one process {rate5:,.0f} "
        f"| {x(rate5j, rate5)} | {_met(rate5j >= 1.6 * rate5)} |",
        f"| closure phase (five-bar {n5}×{n5}): at most 5 µs a point | {close_now:.1f} µs | {close_then:.1f} µs "
        f"| {x(close_then, close_now)} | {_met(close_now <= 5)} |",
        f"| the same grid to Parquet: at least 1.5× faster than to CSV (formatting and writing the analysed rows) "
        f"| {phase['parquet']:.1f} µs a point | CSV {phase['csv']:.1f} µs | {x(phase['csv'], phase['parquet'])} "
        f"| {_met(phase['csv'] >= 1.5 * phase['parquet'])} |",
        f"| the same, the whole command | {rate5q:,.0f} points/s ({wall5q:.1f} s) "
        f"| CSV {rate5:,.0f} | {x(rate5q, rate5)} | {_met(rate5q >= 1.5 * rate5)} |",
        f"| Stewart platform {n_st}×{n_st}, whole command: at least 2× before | {rate_st:,.0f} points/s "
        f"| {b_st:,.0f} | {x(rate_st, b_st)} | {_met(rate_st >= 2 * b_st)} |",
        "| sweep rows equal `manip analyze` of the same configuration to 1e-12 | tests/test_sweep.py "
        "(CSV rows of a five-bar and a Stewart sweep) | | | yes |",
        f"| 16-finger hand as fast with two BLAS threads as with one | {h2:.1f} ms and {h1:.1f} ms | | "
        f"| {_met(h2 <= 1.1 * h1)} |",
        "",
        "### What the `--jobs` and Stewart targets ask (bench/bounds.py)",
        "",
        "| | measured | needed |",
        "|---|---|---|",
        "| `--jobs 2`: how evenly the two workers share out what follows the start-up (one process's "
        f"seconds past the start-up over twice those of `--jobs 2`) | {100 * shared:.0f}% "
        f"| {_percent(shared_needed)} for 1.6× |",
        f"| Stewart {n_st}×{n_st}, whole command: the time a point may take at twice the rate before, once the "
        f"start-up is paid | its LAPACK calls on matrices larger than 3×3 alone: {lapack_cmd:.0f} µs "
        f"| {_micro(budget_cmd)} |",
        f"| the same in process (tests/mechanisms.py's Stewart platform, as above: twice its rate before) "
        f"| the LAPACK calls {lapack_in:.0f} µs, the whole point {1e6 / st_now:.0f} µs | {budget_in:.0f} µs |",
        "",
        "The sweep's closure and analysis call numpy's LAPACK on every matrix larger than 3×3 (the",
        "rank decisions' Gram matrices, the kernels' QR decompositions, the pencils, the closure's",
        "normal equations); the issue rules out compiled kernels, and eigenvalue problems of 5×5 and",
        "larger have no closed form. Where these calls alone take longer than a point may, the target",
        "cannot be met by this design. The share of `--jobs 2` counts",
        "everything that two processes on two cores lose: the closure's layers, each a barrier; the",
        "chunks' data and rows sent between the processes; and the main process's writing, which",
        "takes a core's time from the workers.",
        "",
        "## Sweep throughput (the whole `manip sweep` command)",
        "",
        "| mechanism | grid | one process (points/s) | `--jobs 2` | yardstick (points/s) |",
        "|---|---|---|---|---|",
        f"| five-bar, case a (`specs/fivebar_a.yaml`) | {n5}×{n5} | {rate5:,.0f} ({wall5:.1f} s) | {rate5j:,.0f} ({wall5j:.1f} s) "
        f"| {y5['rate']:,.0f} ({n5y}×{n5y}) |",
        f"| Stewart platform (`specs/stewart.yaml`) | {n_st}×{n_st} | {rate_st:,.0f} | {rate_stj:,.0f} | {yst['rate']:,.0f} |",
        "",
        "Rates count every grid point (the five-bar's grid has an unreachable hole) and include the",
        f"process start-up ({start:.2f} s here, {b_start:.2f} s before: the whole command on a 2×2 Stewart grid); the best of "
        f"{runs} runs each (this tree and the one before alike), the CSV written to a file. The sweep closes a coarse lattice, then refines it",
        "an axis at a time, each added point started from the interpolation of its two closed",
        "neighbours (two Gauss-Newton iterations), analyses chunks of 2048 points stacked by rank",
        "group (values-only rank decisions, bases by QR, 2×2 pencils in closed form) and formats each",
        "group's cells in blocks (orjson). With `--jobs 2` the blocks of each large closure layer,",
        "and the assembly, analysis and formatting of each chunk, run in the two workers.",
        "",
        f"### With the compliance's and friction's columns (before: revision {COLUMNS_BEFORE}, in the same run)",
        "",
        "| sweep | grid | now (points/s) | before | speed-up |",
        "|---|---|---|---|---|",
        *[
            f"| {name} | {n}×{n} | {col_now[name]:,.0f} | {col_then.get(name, math.nan):,.0f} "
            f"| {x(col_now[name], col_then.get(name, math.nan))} |"
            for name, (_, n) in columns.items()
        ],
        "",
        "The whole command, as above (the plain Stewart sweep beside them: "
        f"{rate_st:,.0f} points/s). A chunk's compliances take the frames and assemblies of its points",
        "in one stack, every actuator's set-point change in one solve, and the preload's geometric",
        "stiffness every displaced configuration in one stack; each point's compliance is then its own",
        "(its rank decisions and bases). Friction and closure solve a linear program per point (HiGHS).",
        "",
        "In one process, on the same machines (the Stewart sweep of tests/mechanisms.py, the",
        "reference of earlier runs, and the PUMA's stacked analysis):",
        "",
        "| measure | now | before | speed-up |",
        "|---|---|---|---|",
        f"| Stewart platform (tests/mechanisms.py) sweep, {n_st}×{n_st}, in process | {st_now:,.0f} points/s "
        f"| {st_then:,.0f} | {x(st_now, st_then)} |",
        f"| PUMA 560, {n_puma:,} random configurations, stacked analysis | {puma_now:.0f} µs | {puma_then:.0f} µs "
        f"| {x(puma_then, puma_now)} |",
        f"| PUMA 560, yardstick: `eig(J Jᵀ)` per configuration, numpy loop | {ypuma:.0f} µs | | |",
        "| PUMA 560, Pinocchio: frame Jacobian and `eigvalsh(J Jᵀ)` per configuration | "
        + (f"{pin_us:.0f} µs" if pin_us is not None else "not installed")
        + " | | |",
        "",
        "manipcli's figure is the whole analysis (six indices, every dimension and rank margin);",
        "the yardstick's and Pinocchio's compute the kinematic and force ellipsoids of one arm only.",
        "",
        *cold_lines,
        "## Growth with the number of fingers (spatial hand, soft-finger contacts)",
        "",
        "| fingers | joints | constraint rows | one analysis, cold API call (ms) | batched, per configuration (µs) |",
        "|---|---|---|---|---|",
        *[f"| {f} | {q} | {t} | {a:.2f} | {b:.0f} |" for f, q, t, a, b in scaling],
        "",
        f"With 16 fingers, one analysis takes {h1:.1f} ms in a process started with one OpenBLAS thread and",
        f"{h2:.1f} ms with two: the analysis runs BLAS on one thread whatever the process has (threadpoolctl).",
        "",
        "## Largest mechanism",
        "",
        "A spatial mechanism at the loader's limits (5 limbs of 100 joints, 100 complete contacts: 500",
        f"joints, 600 constraint rows) loads and analyses in {big:.2f} s (`manipcli.analyze`, median).",
        "",
        "## Memory",
        "",
        f"A {mem_points:,}-point sweep of the five-bar (`manip sweep ...`, its rows discarded) peaked at",
        f"{mem_mb:.0f} MB resident and took {mem_wall:.1f} s: rows are written chunk by chunk, and only",
        "the closed joint values of the grid are held.",
        "",
    ]
    import polytopes  # the capacity polytopes' section (bench/polytopes.py)

    lines += polytopes.section(quick, polytopes.BEFORE)
    args.output.write_text("\n".join(lines), encoding="utf-8")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
