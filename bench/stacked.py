"""Stacked throughput of a manipcli tree, printed as JSON: ``python bench/stacked.py [--quick]``.

Run by ``bench/run.py`` with ``PYTHONPATH`` pointing at the tree to measure: the current one, and
a revision checked out beside it (the figures "before" of the targets), so both are measured in
the same run on the same machine. It uses only what both have: ``Sweep`` (its ``lines``, ``close`` and
``constraint_of``) and ``analyze_stack``.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent.parent  # the tree whose specs and tests are read


def stewart_grid(n: int) -> tuple[Any, list[Any]]:
    """The Stewart platform of tests/mechanisms.py, loaded, and the n x n grid over two of its
    legs that :func:`stewart_rate` sweeps."""
    sys.path.insert(0, str(HERE / "tests"))
    import manipcli
    from manipcli.sweep import Vary

    from mechanisms import stewart

    loaded = manipcli.load(stewart())
    ch = loaded.kinematics.structure
    legs = [name for name, p in zip(ch.joint_names, ch.prismatic, strict=True) if p]
    q0 = dict(zip(ch.joint_names, ch.q0, strict=True))
    return loaded, [Vary(legs[k], q0[legs[k]] - 0.05, q0[legs[k]] + 0.05, n) for k in (0, 3)]


def stewart_rate(n: int, runs: int = 5) -> float:
    """Points per second of a whole in-process sweep (closure, analysis, CSV rows) of the Stewart
    platform of tests/mechanisms.py over two legs, n x n (the best of ``runs``: this machine's
    noise only ever slows a run down)."""
    from manipcli.sweep import Sweep

    loaded, vary = stewart_grid(n)
    walls = []
    for _ in range(runs):
        sweep = Sweep(loaded, vary)
        t0 = time.perf_counter()
        count = sum(1 for _ in sweep.lines("csv"))
        walls.append(time.perf_counter() - t0)
    return count / min(walls)


def fivebar_closure_us(n: int, runs: int = 3) -> float:
    """Microseconds per grid point of the closure phase alone (``Sweep.close``: the coarse
    lattice, the refinement, the repair) of the five-bar of specs/ over the bench's n x n grid of
    its actuated joints (the best of ``runs``)."""
    import manipcli
    from manipcli.sweep import Sweep, Vary

    loaded = manipcli.load(HERE / "specs" / "fivebar_a.yaml")
    vary = [Vary("j1", 0.3, 0.9, n), Vary("j5", 2.1, 2.7, n)]
    walls = []
    for _ in range(runs):
        sweep = Sweep(loaded, vary)
        t0 = time.perf_counter()
        sweep.close()
        walls.append(time.perf_counter() - t0)
    return min(walls) / (n * n) * 1e6


def puma_us(n: int, runs: int = 5) -> float:
    """Microseconds per configuration of the PUMA 560 of specs/: kinematics, assembly and the full
    analysis (six indices, no directions) of a stack of ``n`` random configurations (the best
    of ``runs``)."""
    import manipcli
    from manipcli.analysis import analyze_stack
    from manipcli.sweep import Sweep, Vary

    loaded = manipcli.load(HERE / "specs" / "puma560_standard_rad.yaml")
    sweep = Sweep(loaded, [Vary("q2", -0.7, -0.7, 1)])  # for its layout, weights and assembly
    ch = loaded.kinematics.structure
    Q = ch.q0 + np.random.default_rng(0).uniform(-0.5, 0.5, (n, len(ch.q0)))
    flange = ch.frames(ch.q0[None]).links[0][0, -1]
    tool = np.linalg.solve(flange, np.append(ch.p0, 1.0))  # the reference point, carried by the flange
    best = []
    for _ in range(runs):
        t0 = time.perf_counter()
        P = (ch.frames(Q).links[0][:, -1] @ tool)[:, :3]
        J_a, J_p, G, offset = sweep.constraint_of(Q, P)
        analyze_stack(J_a, J_p, G, sweep.layout, sweep.weights, offset=offset, directions=False)
        best.append(time.perf_counter() - t0)
    return min(best) / n * 1e6


def main() -> int:
    quick = "--quick" in sys.argv
    out = {
        "stewart_rate": stewart_rate(10 if quick else 40),
        "puma_us": puma_us(500 if quick else 10_000),
        "fivebar_closure_us": fivebar_closure_us(40 if quick else 300),
    }
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
