"""Benchmarks of manipcli, written into docs/performance.md (``make bench``).

Everything is measured in one run, so that the ratios compare like with like on a noisy
machine: sweep throughput batched against a per-point loop (five-bar, Stewart platform), the wall
time of a cold ``manip analyze`` process against ``python -c 'import numpy, pydantic, yaml'``,
how one analysis grows with the number of fingers of a spatial hand, and the peak memory of a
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
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

import manipcli  # noqa: E402
from manipcli.analysis import Layout, analyze_stack  # noqa: E402
from manipcli.chains import Chains  # noqa: E402
from manipcli.closure import State  # noqa: E402
from manipcli.sweep import Point, Sweep, Vary, format_points, row_format  # noqa: E402


def batched_rate(sweep: Sweep, jobs: int = 1) -> tuple[float, float]:
    """Points per second of the whole sweep (closure, analysis, CSV rows), and its wall time;
    with ``jobs`` > 1 the chunks are analysed and formatted in worker processes (``--jobs``)."""
    from concurrent.futures import ProcessPoolExecutor

    pool = ProcessPoolExecutor(jobs) if jobs > 1 else None
    if pool is not None:
        pool.submit(int).result()  # start the workers before the clock
    t0 = time.perf_counter()
    n = sum(1 for _ in sweep.lines("csv", executor=pool))
    dt = time.perf_counter() - t0
    if pool is not None:
        pool.shutdown()
    return n / dt, dt


def per_point_rate(sweep: Sweep, count: int) -> float:
    """Points per second of the same work done one point at a time, in grid order, each point
    closed from the previous one and analysed alone."""
    fmt = row_format(sweep)
    values = sweep.grid_values(np.arange(count))
    st = sweep.closure.initial(sweep.chains.q0[None])
    unit = np.where(sweep.chains.prismatic, 1.0, sweep.mech.angle_scale)
    t0 = time.perf_counter()
    for i in range(count):
        init = State(st.Q.copy(), st.P.copy(), st.R.copy())
        init.Q[0, sweep.idx] = values[i]
        sol = sweep.closure.solve(init)
        an = sweep.analyze_points(sol.state.Q, sol.state.P)[0] if sol.status[0] == "ok" else None
        if an is not None:
            st = sol.state
        format_points("csv", fmt, [Point(i, sol.state.Q[0] / unit, str(sol.status[0]), float(sol.residual[0]), sol.state.P[0], an)])
    return count / (time.perf_counter() - t0)


STACK = "import numpy, yaml, typer, rich.console, rich.table; from pydantic import BaseModel"


def cold_start(runs: int) -> tuple[float, float, float]:
    """Median wall times of a cold `manip analyze`, of the bare imports, and of importing the
    rest of the stack that the command needs (typer, rich, pydantic's BaseModel), interleaved."""
    manip = [sys.executable, "-m", "manipcli", "analyze", str(ROOT / "specs" / "fivebar_a.yaml")]
    bare = [sys.executable, "-c", "import numpy, pydantic, yaml"]
    stack = [sys.executable, "-c", STACK]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    subprocess.run(manip, capture_output=True, check=True, env=env)  # write the bytecode caches
    times: list[list[float]] = [[], [], []]
    for _ in range(runs):
        for cmd, out in zip((manip, bare, stack), times, strict=True):
            t0 = time.perf_counter()
            subprocess.run(cmd, capture_output=True, check=True, env=env)
            out.append(time.perf_counter() - t0)
    return statistics.median(times[0]), statistics.median(times[1]), statistics.median(times[2])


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
        ch = Chains.of(loaded)
        asm = manipcli.matrices(loaded)
        t0 = time.perf_counter()
        reps = 20
        for _ in range(reps):
            manipcli.analyze(loaded)
        single = (time.perf_counter() - t0) / reps
        Q = ch.q0[None] + rng.normal(0, 0.05, (batch, len(ch.q0)))
        J, G = ch.assemble(Q, np.repeat(ch.p0[None], batch, axis=0))
        act = ch.actuated
        t0 = time.perf_counter()
        analyze_stack(J[:, :, act], J[:, :, ~act], G, Layout.of(asm), directions=False)
        batched = (time.perf_counter() - t0) / batch
        rows.append((f, len(ch.q0), asm.t, single * 1e3, batched * 1e6))
    return rows


def peak_memory(points_per_axis: int) -> tuple[float, float, int]:
    """Peak resident memory (MB) and wall time of a `manip sweep` over a square grid."""
    out = os.devnull
    cmd = [
        sys.executable, "-m", "manipcli", "sweep", str(ROOT / "specs" / "fivebar_a.yaml"),
        "--vary", f"j1=0.0:1.5:{points_per_axis}", "--vary", f"j5=1.5:3.0:{points_per_axis}", "-o", out,
    ]
    script = (
        "import resource, subprocess, sys, time; t = time.perf_counter(); "
        f"subprocess.run({cmd!r}, check=True); dt = time.perf_counter() - t; "
        "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, dt)"
    )
    res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    kb, dt = res.stdout.split()
    return int(kb) / 1024, float(dt), points_per_axis**2


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="smaller grids (a smoke run)")
    ap.add_argument("--output", type=Path, default=ROOT / "docs" / "performance.md")
    args = ap.parse_args()
    n5, n_pp, n_st, cold_runs, mem_axis = (30, 60, 10, 3, 50) if args.quick else (100, 400, 40, 15, 317)

    five = manipcli.load(ROOT / "specs" / "fivebar_a.yaml")
    sweep5 = Sweep(five, [Vary("j1", 0.3, 0.9, n5), Vary("j5", 2.1, 2.7, n5)])
    rate5, wall5 = batched_rate(sweep5)
    rate5j, _ = batched_rate(Sweep(five, [Vary("j1", 0.3, 0.9, n5), Vary("j5", 2.1, 2.7, n5)]), jobs=2)
    loop5 = per_point_rate(Sweep(five, [Vary("j1", 0.3, 0.9, n5), Vary("j5", 2.1, 2.7, n5)]), n_pp)

    from mechanisms import stewart

    st = manipcli.load(stewart())
    ch = Chains.of(st)
    legs = [n for n, p in zip(ch.joint_names, ch.prismatic, strict=True) if p]
    q0 = dict(zip(ch.joint_names, ch.q0, strict=True))
    vary = [Vary(legs[0], q0[legs[0]] - 0.05, q0[legs[0]] + 0.05, n_st), Vary(legs[3], q0[legs[3]] - 0.05, q0[legs[3]] + 0.05, n_st)]
    rate_st, wall_st = batched_rate(Sweep(st, vary))
    loop_st = per_point_rate(Sweep(st, vary), min(n_pp // 2, n_st * n_st))

    cold, bare, stack = cold_start(cold_runs)
    scaling = hand_scaling([2, 4, 6, 8, 10], 256)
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
        "## Sweep throughput (closure, full analysis and CSV row per point)",
        "",
        "| mechanism | grid | batched (points/s) | per-point loop (points/s) | ratio |",
        "|---|---|---|---|---|",
        f"| five-bar, case a | {n5}×{n5} | {rate5:,.0f} | {loop5:,.0f} | {rate5 / loop5:.1f}× |",
        f"| five-bar, case a, `--jobs 2` | {n5}×{n5} | {rate5j:,.0f} | {loop5:,.0f} | {rate5j / loop5:.1f}× |",
        f"| Stewart platform | {n_st}×{n_st} (two legs) | {rate_st:,.0f} | {loop_st:,.0f} | {rate_st / loop_st:.1f}× |",
        "",
        "The batched path closes a coarse sub-grid in breadth-first layers, then every other point",
        "in stacked Gauss-Newton solves from its nearest coarse point, then analyses chunks of 2048",
        "points with stacked SVDs and eigen-decompositions grouped by rank, and formats each rank",
        "group's rows with one template. The per-point loop does the same work one configuration at",
        "a time (each point closed from the previous one, analysed alone, its row formatted), on the",
        f"first {n_pp} points of the grid (five-bar) and {min(n_pp // 2, n_st * n_st)} (Stewart).",
        "Another process busy on the second core (the load average above) slows `--jobs 2` most.",
        "",
        "## Cold start of one analysis",
        "",
        "| command | median wall time (s) |",
        "|---|---|",
        f"| `manip analyze specs/fivebar_a.yaml` | {cold:.3f} |",
        f"| `python -c 'import numpy, pydantic, yaml'` | {bare:.3f} |",
        f"| `python -c '{STACK}'` | {stack:.3f} |",
        f"| ratio, manip analyze to the bare imports | {cold / bare:.2f}× |",
        f"| ratio, the stack's imports alone to the bare imports | {stack / bare:.2f}× |",
        "",
        f"Median of {cold_runs} runs each, interleaved, bytecode caches written. `import pydantic`",
        "alone is lazy; building models needs `BaseModel`, which imports pydantic-core and the",
        "plugin loader. The third row is the floor set by the libraries the command needs before",
        "any of manipcli runs; the rest is manipcli's own import, validation, analysis and table.",
        "",
        "## Growth with the number of fingers (spatial hand, soft-finger contacts)",
        "",
        "| fingers | joints | constraint rows | one analysis, cold API call (ms) | batched, per configuration (µs) |",
        "|---|---|---|---|---|",
        *[f"| {f} | {q} | {t} | {a:.2f} | {b:.0f} |" for f, q, t, a, b in scaling],
        "",
        "## Memory",
        "",
        f"A {mem_points:,}-point sweep of the five-bar (`manip sweep ... -o /dev/null`) peaked at",
        f"{mem_mb:.0f} MB resident and took {mem_wall:.1f} s: rows are written chunk by chunk, and only",
        "the closed joint values of the grid are held.",
        "",
    ]
    args.output.write_text("\n".join(lines), encoding="utf-8")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
