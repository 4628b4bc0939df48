"""Microseconds a point of the stacked analysis of closed configurations (no directions), as a
sweep's chunk runs it: ``python bench/analysis_stack.py [points] [runs]``.

The five-bar of specs/fivebar_a.yaml and the Stewart platform of specs/stewart.yaml are swept
over two joints, closed once; their matrices are assembled once, and only
:func:`manipcli.analysis.analyze_stack` is timed, in chunks of 2048 points as a sweep analyses
them (the best of ``runs``: this machine's noise only ever slows a run down). Run with
``PYTHONPATH`` at the tree to measure.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent.parent
CHUNK = 2048


def closed(spec: str, joints: tuple[str, str], span: float, n: int) -> tuple[object, np.ndarray, np.ndarray]:
    import manipcli
    from manipcli.closure import STATUS_OK
    from manipcli.sweep import Sweep, Vary

    loaded = manipcli.load(HERE / "specs" / spec)
    ch = loaded.kinematics.structure
    q0 = dict(zip(ch.joint_names, ch.q0, strict=True))
    unit = loaded.mechanism.angle_scale
    vary = []
    for name in joints:
        j = ch.joint_names.index(name)
        c = q0[name] if ch.prismatic[j] else q0[name] / unit
        vary.append(Vary(name, c - span, c + span, n))
    sweep = Sweep(loaded, vary)
    state, _, status = sweep.close()
    ok = np.nonzero(status == STATUS_OK)[0]
    return sweep, state.Q[ok], state.P[ok]


def us_per_point(sweep: object, Q: np.ndarray, P: np.ndarray, runs: int) -> float:
    import inspect

    from manipcli.analysis import analyze_stack
    from manipcli.assembly import constraint_at

    extra = {}
    if "pattern" in inspect.signature(analyze_stack).parameters:  # the structure's zeros, as a sweep passes them
        from manipcli.assembly import structural_pattern

        extra["pattern"] = structural_pattern(sweep.structure)  # type: ignore[attr-defined]

    chunks = []
    for s in range(0, len(Q), CHUNK):
        chunks.append(constraint_at(sweep.structure, Q[s : s + CHUNK], P[s : s + CHUNK]))  # type: ignore[attr-defined]
    best = []
    for _ in range(runs):
        t0 = time.perf_counter()
        for J_a, J_p, G, offset in chunks:
            analyze_stack(J_a, J_p, G, sweep.layout, sweep.weights, offset=offset, tol=sweep.tol, directions=False, **extra)  # type: ignore[attr-defined]
        best.append(time.perf_counter() - t0)
    return min(best) / len(Q) * 1e6


def main() -> int:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 4096
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    side = int(np.ceil(np.sqrt(n)))
    out = {}
    for label, spec, joints, span in (
        ("fivebar", "fivebar_a.yaml", ("j1", "j5"), 0.3),
        ("stewart", "stewart.yaml", ("l1", "l4"), 0.05),
    ):
        sweep, Q, P = closed(spec, joints, span, side)
        out[label] = {"points": len(Q), "us_per_point": round(us_per_point(sweep, Q, P, runs), 2)}
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
