"""The critical path of ``manip sweep --jobs N``: per process CPU time, the main process's
phases and the workers' busy and idle time, measured on the five-bar's 300 x 300 grid.

On a machine shared with other work a wall-clock ratio says little; the time each process
spends on the CPU does not depend on the load much. This script runs the command in this
process (``manipcli.cli.main``), with the closure's blocks and the chunks timed where they
run (``time.process_time`` and ``time.perf_counter`` at the start and end of each task, in
every process; the workers are forked, so they run the same timed functions), then prints:

- the main process's phases, wall and CPU: load and set-up, the pool's start, the closure
  (its serial part: the seed, the coarse lattice, the layers of one block, the starts and the
  storing of each layer), the chunks (waiting for workers, formatting and writing), shut-down;
- each worker's CPU time, busy time and idle time from the first task to the last;
- the estimate on an idle machine: every process alone on a core at the CPU rates measured,
  the serial parts of the main process plus, for each parallel stretch, the largest worker's
  share, against the one-process CPU time of the same run.

    .venv/bin/python bench/jobs_profile.py [--n 300] [--jobs 2] [--format csv] [--repeat 5]

``--repeat`` also gives the best wall time of that many runs of the plain command (a
subprocess, with and without ``--jobs``), start-up included.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "specs" / "fivebar_a.yaml"

_LOG: list[dict] = []
os.register_at_fork(after_in_child=_LOG.clear)  # a forked worker records its own tasks only


def _record(kind: str, w0: float, c0: float, **extra) -> None:
    _LOG.append({"pid": os.getpid(), "kind": kind, "w0": w0, "w1": time.perf_counter(),
                 "c0": c0, "c1": time.process_time(), **extra})


def _flush(folder: str) -> None:
    if _LOG:
        with open(os.path.join(folder, f"{os.getpid()}.jsonl"), "a") as fh:
            for rec in _LOG:
                fh.write(json.dumps(rec) + "\n")
        _LOG.clear()


def instrument(folder: str) -> None:
    """Time the closure's blocks and the chunks (in whichever process runs them) and the main
    process's phases."""
    import concurrent.futures

    from manipcli.sweep import chunk, continuation, run, workers

    main_pid = os.getpid()

    def here_flush() -> bool:
        return os.getpid() != main_pid

    # tasks: timed where they run; the module attribute is replaced, so that the pool pickles
    # the timed function by its name
    def task(kind, fn, size=None):
        def wrapper(*args, **kwargs):
            w0, c0 = time.perf_counter(), time.process_time()
            out = fn(*args, **kwargs)
            _record(kind, w0, c0, n=size(args, out) if size else None)
            if here_flush():
                _flush(folder)
            return out

        wrapper.__module__, wrapper.__qualname__, wrapper.__name__ = fn.__module__, fn.__qualname__, fn.__name__
        return wrapper

    continuation.close_block = task("close_block", continuation.close_block, lambda a, o: len(o.residual))
    if hasattr(continuation, "start_and_open_block"):
        continuation.start_and_open_block = task("start_and_open", continuation.start_and_open_block)
    run._chunk_columns = task("chunk_columns", run._chunk_columns, lambda a, o: o.n)
    def method(kind, fn):
        def wrapper(self, *args):
            w0, c0 = time.perf_counter(), time.process_time()
            out = fn(self, *args)
            _record(kind, w0, c0)
            if here_flush():
                _flush(folder)
            return out

        wrapper.__module__, wrapper.__qualname__, wrapper.__name__ = fn.__module__, fn.__qualname__, fn.__name__
        return wrapper

    for name, kind in (("lines", "chunk_lines"), ("text", "chunk_text"), ("warm_up", "warm_up")):
        if hasattr(chunk.ChunkEvaluator, name):
            setattr(chunk.ChunkEvaluator, name, method(kind, getattr(chunk.ChunkEvaluator, name)))

    # main-process phases
    def phase(owner, name, kind):
        fn = getattr(owner, name)

        def wrapper(*args, **kwargs):
            w0, c0 = time.perf_counter(), time.process_time()
            try:
                return fn(*args, **kwargs)
            finally:
                _record(kind, w0, c0)

        setattr(owner, name, wrapper)

    phase(run.Sweep, "__init__", "setup")
    phase(run.Sweep, "close", "close")
    phase(continuation.Continuation, "_solve_layer", "layer")
    phase(continuation.Continuation, "_seed", "seed")
    phase(continuation.Continuation, "_repair", "repair")
    phase(continuation.Continuation, "_close_coarse", "coarse")
    phase(continuation.Continuation, "_refine", "refine")
    phase(continuation.Continuation, "_starts", "starts")
    phase(continuation.Continuation, "_keep_mode", "keep_mode")
    phase(continuation._Grid, "store", "store")
    phase(run.Sweep, "_chunks", "chunks_gen")
    phase(workers, "start_workers", "pool_start")
    import manipcli.sweep as sweep_pkg

    sweep_pkg.start_workers = workers.start_workers
    phase(concurrent.futures.Future, "result", "wait")
    phase(concurrent.futures.ProcessPoolExecutor, "submit", "submit")
    phase(concurrent.futures.ProcessPoolExecutor, "shutdown", "shutdown")
    import manipcli.api as api

    phase(api, "load", "load")


def profile(n: int, jobs: int, fmt: str, folder: str) -> dict:
    out = os.path.join(folder, f"out.{fmt}")
    w0, c0 = time.perf_counter(), time.process_time()
    from manipcli.cli import main

    _record("imports", w0, c0)
    instrument(folder)
    args = ["sweep", str(SPEC), "--vary", f"j1=0.3:0.9:{n}", "--vary", f"j5=2.1:2.7:{n}", "-o", out, "--jobs", str(jobs)]
    if fmt != "csv":
        args += ["--format", fmt]
    w1, c1 = time.perf_counter(), time.process_time()
    try:
        main(args)
    except SystemExit as exc:
        if exc.code not in (0, None):
            raise
    _record("command", w1, c1)
    _flush(folder)
    return {"out": out}


def _union(intervals):
    total, end = 0.0, -1e300
    for a, b in sorted(intervals):
        if b > end:
            total += b - max(a, end)
            end = b
    return total


def report(folder: str, jobs: int) -> dict:
    recs = []
    for name in os.listdir(folder):
        if name.endswith(".jsonl"):
            with open(os.path.join(folder, name)) as fh:
                recs += [json.loads(line) for line in fh]
    main_pid = next(r["pid"] for r in recs if r["kind"] == "command")
    main = [r for r in recs if r["pid"] == main_pid]
    by = defaultdict(list)
    for r in main:
        by[r["kind"]].append(r)

    def span(kind):
        rs = by.get(kind, [])
        return sum(r["w1"] - r["w0"] for r in rs), sum(r["c1"] - r["c0"] for r in rs)

    cmd = by["command"][0]
    print(f"main process (pid {main_pid}): wall {cmd['w1'] - cmd['w0']:.3f} s, CPU {cmd['c1'] - cmd['c0']:.3f} s "
          f"(imports before: wall {by['imports'][0]['w1'] - by['imports'][0]['w0']:.3f} s)")
    for kind in ("load", "setup", "pool_start", "close", "seed", "coarse", "refine", "layer", "starts", "keep_mode",
                 "store", "repair", "submit", "wait", "shutdown"):
        w, c = span(kind)
        print(f"  {kind:12s} wall {w:7.3f} s  CPU {c:7.3f} s  ({len(by.get(kind, []))} calls)")
    close = by["close"][0]
    # the closure's tasks run in this process (serial) or in workers (parallel)
    tasks = [r for r in recs if r["kind"] in ("close_block", "chunk_lines", "chunk_columns", "chunk_text", "warm_up")]
    in_main = [r for r in tasks if r["pid"] == main_pid]
    for kind in sorted({r["kind"] for r in in_main}):
        rs = [r for r in in_main if r["kind"] == kind]
        print(f"  {kind} in the main process: {len(rs)} tasks, CPU {sum(r['c1'] - r['c0'] for r in rs):.3f} s"
              + (f" ({sum(r['n'] or 0 for r in rs)} points)" if kind == "close_block" else ""))
    after_close = cmd["w1"] - close["w1"]
    waits_after = [r for r in by.get("wait", []) if r["w0"] >= close["w1"]]
    w_after = sum(r["w1"] - r["w0"] for r in waits_after)
    print(f"  after the closure: wall {after_close:.3f} s, of which waiting for chunks {w_after:.3f} s")
    workers = sorted({r["pid"] for r in recs} - {main_pid})
    est = {}
    for pid in workers:
        rs = sorted((r for r in recs if r["pid"] == pid), key=lambda r: r["w0"])
        busy = _union([(r["w0"], r["w1"]) for r in rs])
        first, last = rs[0]["w0"], rs[-1]["w1"]
        cpu = rs[-1]["c1"]
        kinds = defaultdict(float)
        for r in rs:
            kinds[r["kind"]] += r["c1"] - r["c0"]
        busy_close = _union([(r["w0"], r["w1"]) for r in rs if r["w1"] <= close["w1"]])
        print(f"worker {pid}: CPU {cpu:.3f} s by its end of last task; tasks {len(rs)}, busy {busy:.3f} s, "
              f"idle {last - first - busy:.3f} s between {first - cmd['w0']:.3f} and {last - cmd['w0']:.3f} s; "
              f"closure busy {busy_close:.3f} s; " + ", ".join(f"{k} CPU {v:.3f} s" for k, v in kinds.items()))
        est[pid] = cpu
    # The estimate on an idle machine (two cores, each process alone on one when it runs):
    # the main process's CPU up to the closure and in it, where it waits for a layer's blocks
    # the largest worker's CPU in that layer, then the chunks: the largest worker's CPU, or
    # the workers' and this process's together shared by the cores, whichever is more.
    main_cpu = cmd["c1"] - cmd["c0"]
    before = close["c0"] - cmd["c0"]
    in_close = close["c1"] - close["c0"]
    waits = 0.0
    for layer in by.get("layer", []):
        sent = [r for r in recs if r["pid"] != main_pid and layer["w0"] <= r["w0"] <= layer["w1"]
                and r["kind"] in ("close_block", "start_and_open")]
        if sent:
            per = defaultdict(float)
            for r in sent:
                if r["kind"] == "start_and_open" or not any(x["kind"] == "start_and_open" for x in sent):
                    per[r["pid"]] += r["c1"] - r["c0"]
            waits += max(per.values())
    after_main = cmd["c1"] - close["c1"]
    after_workers = []
    for pid in workers:
        rs = sorted((r for r in recs if r["pid"] == pid), key=lambda r: r["w0"])
        done_before = [r["c1"] for r in rs if r["w1"] <= close["w1"]]
        after_workers.append(rs[-1]["c1"] - (max(done_before) if done_before else 0.0))
    chunks = max([max(after_workers, default=0.0), (sum(after_workers) + after_main) / max(1, len(workers) or 1)])
    if not workers:
        chunks = after_main
    estimate = before + in_close + waits + chunks
    print(f"estimate without start-up, idle machine: {estimate:.3f} s = set-up {before:.3f} + closure "
          f"{in_close:.3f} (this process) + {waits:.3f} (waiting for blocks) + chunks {chunks:.3f} "
          f"(workers' CPU after the closure {', '.join(f'{x:.3f}' for x in after_workers) or '-'}, this process's {after_main:.3f})")
    return {"estimate": estimate, "main_cpu": main_cpu}


def _start_up() -> float:
    """CPU seconds of a fresh process importing what ``manip sweep`` imports before its work."""
    code = ("import time; t = time.process_time(); import manipcli.cli, manipcli.api, manipcli.sweep, "
            "manipcli.sweep.run, manipcli.output; print(time.process_time() - t)")
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True) for _ in range(3)]
    return min(float(r.stdout) for r in runs)


def best_wall(n: int, jobs: int, fmt: str, repeat: int) -> float:
    best = float("inf")
    exe = Path(sys.executable).with_name("manip")
    with tempfile.TemporaryDirectory() as folder:
        target = os.path.join(folder, f"out.{fmt}")
        for _ in range(repeat):
            args = [str(exe), "sweep", str(SPEC), "--vary", f"j1=0.3:0.9:{n}", "--vary", f"j5=2.1:2.7:{n}",
                    "-o", target, "--jobs", str(jobs), "--format", fmt]
            start = time.perf_counter()
            subprocess.run(args, check=True)
            best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=300)
    parser.add_argument("--jobs", type=int, default=2, choices=(1, 2))
    parser.add_argument("--format", default="csv", choices=("csv", "parquet"))
    parser.add_argument("--repeat", type=int, default=0, help="also the best wall time of this many plain runs")
    parser.add_argument("--keep", help="folder for the timing records (default: a temporary one)")
    opts = parser.parse_args()
    folder = opts.keep or tempfile.mkdtemp(prefix="jobs_profile.")
    os.makedirs(folder, exist_ok=True)
    for name in os.listdir(folder):
        if name.endswith(".jsonl"):
            os.remove(os.path.join(folder, name))
    print(f"load average {os.getloadavg()[0]:.2f}; {opts.n}x{opts.n} five-bar, --jobs {opts.jobs}, {opts.format}")
    start_up = _start_up()
    print(f"start-up (imports of manip sweep, fresh process, best of 3): {start_up:.3f} s")
    profile(opts.n, opts.jobs, opts.format, folder)
    est = report(folder, opts.jobs)["estimate"]
    print(f"estimated whole command on an idle machine: {start_up + est:.3f} s")
    if opts.repeat:
        for j in (1, opts.jobs) if opts.jobs > 1 else (1,):
            print(f"best wall of {opts.repeat} plain runs, --jobs {j}: {best_wall(opts.n, j, opts.format, opts.repeat):.3f} s")


if __name__ == "__main__":
    main()
