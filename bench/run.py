"""Benchmarks of manipcli, written into docs/performance.md (``make bench``).

Everything is measured in one run, so that the ratios compare like with like on a noisy
machine: sweep throughput batched against a per-point loop (five-bar, Stewart platform), the wall
time of a cold ``manip analyze`` process against ``python -c 'import numpy, pydantic, yaml'``
(and which imports take the time), how one analysis grows with the number of fingers of a spatial hand, and the peak memory of a
100,000-point sweep.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

import manipcli  # noqa: E402
from manipcli.analysis import Layout, analyze_stack  # noqa: E402
from manipcli.assembly import constraint, internal_reference  # noqa: E402
from manipcli.closure import State  # noqa: E402
from manipcli.sweep import Rows, Sweep, Vary, chunk_lines, row_format  # noqa: E402


def batched_rate(make: Callable[[], Sweep], jobs: int = 1, runs: int = 3) -> tuple[float, float]:
    """Points per second of the whole sweep (closure, analysis, CSV rows), and its wall time,
    the median of ``runs`` sweeps made by ``make``; with ``jobs`` > 1 the chunks are analysed
    and formatted in worker processes (``--jobs``)."""
    from concurrent.futures import ProcessPoolExecutor

    pool = ProcessPoolExecutor(jobs) if jobs > 1 else None
    if pool is not None:
        for f in [pool.submit(int) for _ in range(jobs)]:  # start the workers before the clock
            f.result()
    walls, n = [], 0
    for _ in range(runs):
        sweep = make()
        t0 = time.perf_counter()
        n = sum(1 for _ in sweep.lines("csv", executor=pool))
        walls.append(time.perf_counter() - t0)
    if pool is not None:
        pool.shutdown()
    dt = statistics.median(walls)
    return n / dt, dt


def per_point_rate(sweep: Sweep, count: int) -> float:
    """Points per second of the same work done one point at a time, in grid order, each point
    closed from the previous one and analysed alone."""
    fmt = row_format(sweep)
    values = sweep.grid_values(np.arange(count))
    st = sweep.closure.initial(sweep.structure.q0[None])
    unit = np.where(sweep.structure.prismatic, 1.0, sweep.mech.angle_scale)
    t0 = time.perf_counter()
    for i in range(count):
        init = State(st.Q.copy(), st.P.copy(), st.R.copy())
        init.Q[0, sweep.idx] = values[i]
        sol = sweep.closure.solve(init)
        ok = sol.status[0] == "ok"
        stacked = sweep.analyze_points(sol.state.Q, sol.state.P) if ok else None
        if ok:
            st = sol.state
        rows = Rows(np.array([i]), sol.state.Q / unit, sol.status, sol.residual, sol.state.P)
        chunk_lines("csv", fmt, rows, stacked)
    return count / (time.perf_counter() - t0)



def _manip() -> list[str]:
    """The ``manip`` command as users run it: the console script beside this Python, if any."""
    script = Path(sys.executable).with_name("manip")
    return [str(script)] if script.exists() else [sys.executable, "-m", "manipcli"]


COLD = {
    "table": ["analyze", "specs/fivebar_a.yaml"],
    "json": ["analyze", "specs/fivebar_a.yaml", "--format", "json"],
    "validate": ["validate", "specs/fivebar_a.yaml"],
    "help": ["--help"],
}


def cold_start(runs: int) -> dict[str, float]:
    """Median wall times of cold processes, interleaved: the commands of :data:`COLD` and the
    bare imports ``python -c 'import numpy, pydantic, yaml'``."""
    cmds = {name: [*_manip(), *args] for name, args in COLD.items()}
    cmds["bare"] = [sys.executable, "-c", "import numpy, pydantic, yaml"]
    times: dict[str, list[float]] = {k: [] for k in cmds}
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    for cmd in cmds.values():  # write the bytecode caches
        subprocess.run(cmd, capture_output=True, check=True, env=env, cwd=ROOT)
    for _ in range(runs):
        for name, cmd in cmds.items():
            t0 = time.perf_counter()
            subprocess.run(cmd, capture_output=True, check=True, env=env, cwd=ROOT)
            times[name].append(time.perf_counter() - t0)
    return {name: statistics.median(t) for name, t in times.items()}


def import_costs(runs: int) -> list[tuple[str, float]]:
    """What a cold ``manip analyze`` spends its imports on: median cumulative ``-X importtime``
    (ms) of the heaviest top-level packages it loads."""
    groups = ("numpy", "pydantic", "pydantic_core", "yaml", "typer", "click", "rich", "manipcli")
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


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="smaller grids (a smoke run)")
    ap.add_argument("--output", type=Path, default=ROOT / "docs" / "performance.md")
    args = ap.parse_args()
    n5, n_pp, n_st, cold_runs, mem_axis = (30, 60, 10, 3, 50) if args.quick else (100, 400, 40, 15, 317)

    five = manipcli.load(ROOT / "specs" / "fivebar_a.yaml")

    def sweep_five() -> Sweep:
        return Sweep(five, [Vary("j1", 0.3, 0.9, n5), Vary("j5", 2.1, 2.7, n5)])

    sweep5 = sweep_five()
    rate5, wall5 = batched_rate(sweep_five)
    rate5j, _ = batched_rate(sweep_five, jobs=2)
    loop5 = per_point_rate(sweep_five(), n_pp)

    from mechanisms import stewart

    st = manipcli.load(stewart())
    ch = st.kinematics.structure
    legs = [n for n, p in zip(ch.joint_names, ch.prismatic, strict=True) if p]
    q0 = dict(zip(ch.joint_names, ch.q0, strict=True))
    vary = [Vary(legs[0], q0[legs[0]] - 0.05, q0[legs[0]] + 0.05, n_st), Vary(legs[3], q0[legs[3]] - 0.05, q0[legs[3]] + 0.05, n_st)]
    rate_st, wall_st = batched_rate(lambda: Sweep(st, vary))
    loop_st = per_point_rate(Sweep(st, vary), min(n_pp // 2, n_st * n_st))

    cold = cold_start(cold_runs)
    bare = cold["bare"]
    costs = import_costs(cold_runs)
    scaling = hand_scaling([2, 4, 6, 8, 10], 256)
    big = largest_seconds(1 if args.quick else 3)
    mem_mb, mem_wall, mem_points = peak_memory(mem_axis)

    lines = [
        "# Performance",
        "",
        "Measured by `make bench` (`bench/run.py`), every figure in one run on the same machine, so",
        "that ratios compare like with like. Regenerate with `make bench`; the numbers below are the",
        "last run's.",
        "",
        f"- machine: {os.cpu_count()} cores, {platform.machine()}, Python {platform.python_version()}, "
        f"numpy {np.__version__}; {datetime.date.today().isoformat()}",
        f"- load average during the run: {os.getloadavg()[0]:.2f}",
        "",
        "## Targets",
        "",
        "| target | measured | met |",
        "|---|---|---|",
        f"| five-bar sweep, at least 20× the per-point loop | {rate5 / loop5:.1f}× ({max(rate5, rate5j) / loop5:.1f}× with `--jobs 2`) "
        f"| {_met(rate5 / loop5 >= 20)} |",
        f"| five-bar sweep, at least 10,000 points/s on two cores | {rate5j:,.0f} with `--jobs 2` ({rate5:,.0f} in one process) "
        f"| {_met(max(rate5, rate5j) >= 10_000)} |",
        f"| cold `manip analyze`, at most 2.0× `import numpy, pydantic, yaml` | {cold['table'] / bare:.2f}× "
        f"| {_met(cold['table'] / bare <= 2.0)} |",
        f"| peak memory of a 100,000-point sweep under 500 MB | {mem_mb:.0f} MB | {_met(mem_mb < 500)} |",
        "",
        "## Sweep throughput (closure, full analysis and CSV row per point)",
        "",
        "| mechanism | grid | batched (points/s) | per-point loop (points/s) | ratio |",
        "|---|---|---|---|---|",
        f"| five-bar, case a | {n5}×{n5} | {rate5:,.0f} | {loop5:,.0f} | {rate5 / loop5:.1f}× |",
        f"| five-bar, case a, `--jobs 2` | {n5}×{n5} | {rate5j:,.0f} | {loop5:,.0f} | {rate5j / loop5:.1f}× |",
        f"| Stewart platform | {n_st}×{n_st} (two legs) | {rate_st:,.0f} | {loop_st:,.0f} | {rate_st / loop_st:.1f}× |",
        "",
        "The batched path closes a coarse sub-grid in breadth-first layers, then every other point",
        f"in stacked Gauss-Newton solves from its nearest coarse point, then analyses chunks of {sweep5.chunk}",
        "points with stacked SVDs and eigen-decompositions grouped by rank, and formats each rank",
        "group's rows with one template. The per-point loop does the same work one configuration at",
        "a time (each point closed from the previous one, analysed alone, its row formatted), on the",
        f"first {n_pp} points of the grid (five-bar) and {min(n_pp // 2, n_st * n_st)} (Stewart).",
        "Batched rates are the median of 3 sweeps. With `--jobs 2` the workers analyse and format;",
        "the closure of the whole grid comes first, in the main process. Another process busy on the",
        "second core (the load average above) slows `--jobs 2` most.",
        "",
        "## Cold start of one analysis",
        "",
        "| command | median wall time (s) | ratio to the bare imports |",
        "|---|---|---|",
        f"| `manip analyze specs/fivebar_a.yaml` | {cold['table']:.3f} | **{cold['table'] / bare:.2f}×** |",
        f"| `manip analyze specs/fivebar_a.yaml --format json` | {cold['json']:.3f} | {cold['json'] / bare:.2f}× |",
        f"| `manip validate specs/fivebar_a.yaml` | {cold['validate']:.3f} | {cold['validate'] / bare:.2f}× |",
        f"| `manip --help` | {cold['help']:.3f} | {cold['help'] / bare:.2f}× |",
        f"| `python -c 'import numpy, pydantic, yaml'` | {bare:.3f} | 1.00× |",
        "",
        f"Median of {cold_runs} runs each, interleaved, bytecode caches written, `manip` being the",
        "installed console script. Every command takes one path: typer parses the call, Pydantic's",
        "models validate the file, rich draws the tables. `import pydantic` alone is lazy: it loads",
        "pydantic-core, not the models' machinery, which defining the models adds.",
        "",
        "What the imports of a cold `manip analyze` cost (median over the same runs, `-X importtime`,",
        "time spent in each package's own modules):",
        "",
        "| package | ms |",
        "|---|---|",
        *[f"| {name} | {ms:.1f} |" for name, ms in costs],
        "",
        "## Growth with the number of fingers (spatial hand, soft-finger contacts)",
        "",
        "| fingers | joints | constraint rows | one analysis, cold API call (ms) | batched, per configuration (µs) |",
        "|---|---|---|---|---|",
        *[f"| {f} | {q} | {t} | {a:.2f} | {b:.0f} |" for f, q, t, a, b in scaling],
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
    args.output.write_text("\n".join(lines), encoding="utf-8")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
