"""The closure phase of a sweep and the assembly of its closed points, per point:
``python bench/closure.py [--quick]``.

In one process, the best of three runs: the five-bar of ``specs/fivebar_a.yaml`` over
``j1 = 0.3:0.9``, ``j5 = 2.1:2.7`` (300 x 300, the grid of ``make bench``) and the Stewart
platform of ``specs/stewart.yaml`` over ``l1``, ``l4 = 1.10:1.20`` (40 x 40): the microseconds
per grid point of :meth:`Sweep.close <manipcli.sweep.Sweep.close>` (the continuation, with its
Gauss-Newton closure), and per closed point of :func:`manipcli.assembly.constraint_at` (``J``,
``G`` of a chunk, in chunks of 2,048 points), as JSON. CPU time of this process
(``time.process_time``), so that other work on the machine disturbs it less than wall time.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def measure(spec: str, vary: list[tuple[str, float, float, int]], runs: int = 3) -> dict[str, float]:
    import manipcli
    from manipcli.assembly import constraint_at
    from manipcli.closure import STATUS_OK
    from manipcli.sweep import Sweep, Vary

    loaded = manipcli.load(ROOT / "specs" / spec)
    close = assemble = np.inf
    for _ in range(runs):
        sweep = Sweep(loaded, [Vary(*v) for v in vary])
        t0 = time.process_time()
        state, _, status = sweep.close()
        t1 = time.process_time()
        ok = np.nonzero(status == STATUS_OK)[0]
        for start in range(0, len(ok), 2048):
            chunk = ok[start : start + 2048]
            constraint_at(sweep.structure, state.Q[chunk], state.P[chunk])
        t2 = time.process_time()
        close, assemble = min(close, t1 - t0), min(assemble, t2 - t1)
    return {"points": sweep.size, "closed": len(ok), "closure_us": close / sweep.size * 1e6, "assembly_us": assemble / max(1, len(ok)) * 1e6}


def main() -> int:
    n5, ns = (60, 10) if "--quick" in sys.argv else (300, 40)
    out = {
        "fivebar": measure("fivebar_a.yaml", [("j1", 0.3, 0.9, n5), ("j5", 2.1, 2.7, n5)]),
        "stewart": measure("stewart.yaml", [("l1", 1.10, 1.20, ns), ("l4", 1.10, 1.20, ns)]),
    }
    print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
