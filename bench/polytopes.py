"""Benchmarks of the capacity polytopes (issue 22), beside pycapacity on the same Jacobians.

``python bench/polytopes.py`` measures, in one run: both polytopes of the two-arm, three-arm,
quadruped and hand mechanisms of tests/capacity_mechanisms.py and specs/urdf/dual_panda_box.yaml (best
of a few runs, with the algorithm each took or the refusal); a serial seven-joint arm against
pycapacity's ``velocity_polytope`` and ``force_polytope`` on its Jacobian; the analysis of the
48-actuator hand with its polytopes in a fresh process (wall time and peak memory); and a
10,000-point sweep of the five-bar with limits against the revision before this work (checked
out beside the tree). It writes its section, "Capacity polytopes", into docs/performance.md
(replacing the one there); ``bench/run.py`` calls :func:`section` too.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "bench"))

import manipcli  # noqa: E402
from manipcli import polytope  # noqa: E402
from manipcli.result import polytope_limits  # noqa: E402

import capacity_mechanisms as CM  # noqa: E402

BEFORE = "079495a"
"""The revision before the polytope algorithms of issue 22: the "before" of the sweep target."""

HEADING = "## Capacity polytopes"


def best(fn, runs: int) -> tuple[float, object]:
    """The least wall time of ``runs`` calls of ``fn`` (noise only slows a run down), and its value."""
    times, out = [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        try:
            out = fn()
        except polytope.PolytopeNotComputed as exc:
            out = exc
        times.append(time.perf_counter() - t0)
    return min(times), out


def mechanisms() -> dict[str, tuple[str, object]]:
    """Name: (description, loaded mechanism) of every mechanism measured (None: not installed)."""
    named = {
        "ur5_mirror_bent": "two UR5s facing each other, same pose (bent), welded to a box",
        "ur5_mirror_stretched": "the same, stretched (every joint at 0: singular)",
        "talos_arms": "Talos' arms, torso_2_link to gripper_*_base_link (2 × 7 joints)",
        "baxter_arms": "Baxter's arms, torso to *_hand_link (2 × 7 joints)",
        "hyq_standing": "HyQ on its four feet (hard fingers on the ground)",
        "two_8_joint_arms": "two 8-joint DH arms welded to a box",
        "three_6_joint_arms": "three 6-joint DH arms welded to a box",
    }
    data = CM.all_mechanisms()
    out: dict[str, tuple[str, object]] = {}
    for name, text in named.items():
        out[name] = (text, None if data[name] is None else manipcli.load(data[name]))
    out["dual_panda_box"] = ("specs/urdf/dual_panda_box.yaml (2 × 7 joints)", manipcli.load(ROOT / "specs" / "urdf" / "dual_panda_box.yaml"))
    out["hand_16"] = ("16-finger hand, 48 actuators (hard fingers)", manipcli.load(CM.hand(16)))
    return out


def polytope_rows(runs: int) -> list[str]:
    rows = ["| mechanism | polytope | time (s) | algorithm | vertices | facets | volume |", "|---|---|---:|---|---:|---:|---:|"]
    for name, (text, loaded) in mechanisms().items():
        if loaded is None:
            rows.append(f"| {text} | | n/a (not installed) | | | | |")
            continue
        asm = manipcli.matrices(loaded)
        limits = polytope_limits(loaded.mechanism)
        for kind, build in (("velocity", polytope.velocity_polytope), ("force", polytope.force_polytope)):
            lo, hi = limits[f"{kind}_polytope"]
            n = 1 if name in ("hand_16", "two_8_joint_arms") else runs
            t, P = best(lambda build=build, asm=asm, lo=lo, hi=hi: build(asm, lo, hi), n)
            if isinstance(P, polytope.PolytopeNotComputed):
                rows.append(f"| {text} | {kind} | {t:.2f} | refused: {P} | | | |")
            else:
                assert isinstance(P, polytope.Polytope)
                rows.append(f"| {text} | {kind} | {t:.2f} | {P.method} | {len(P.vertices):,} | {len(P.halfspaces):,} | "
                            f"{P.volume:.4g} |")
    return rows


def serial_arm(runs: int) -> list[str]:
    """A seven-joint arm welded to the object at its tip: ours against pycapacity's."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PendingDeprecationWarning)
        import pycapacity.robot as pyc

    rng = np.random.default_rng(0)
    mech, J = CM.seven_joint_arm(rng)
    asm = manipcli.matrices(mech)
    lo, hi = -rng.uniform(0.5, 2.0, 7), rng.uniform(0.5, 2.0, 7)
    tv, V = best(lambda: polytope.velocity_polytope(asm, lo, hi), runs)
    tf, W = best(lambda: polytope.force_polytope(asm, lo, hi), runs)
    pv, Vp = best(lambda: pyc.velocity_polytope(J, hi, lo), runs)
    pf, Wp = best(lambda: pyc.force_polytope(J, -lo, -hi), runs)
    assert isinstance(V, polytope.Polytope) and isinstance(W, polytope.Polytope)

    def same(X: np.ndarray, Y: np.ndarray, rtol: float) -> bool:
        dist = np.linalg.norm(X[:, None] - Y[None], axis=2)
        scale = max(1.0, float(np.abs(Y).max()))
        return len(X) == len(Y) and dist.min(axis=0).max() <= rtol * scale and dist.min(axis=1).max() <= rtol * scale

    sv = same(V.vertices, Vp.vertices.T, 1e-9)  # type: ignore[union-attr]
    sf = same(W.vertices, Wp.vertices.T, 1e-6)  # type: ignore[union-attr]
    return [
        "| serial 7-joint arm, same Jacobian | manipcli (ms) | pycapacity (ms) | vertices | same vertex set |",
        "|---|---:|---:|---:|---|",
        f"| velocity polytope | {tv * 1e3:.1f} | {pv * 1e3:.1f} | {len(V.vertices)} | {'yes' if sv else 'NO'} |",
        f"| force polytope | {tf * 1e3:.1f} | {pf * 1e3:.1f} | {len(W.vertices)} | {'yes' if sf else 'NO'} (to 1e-6: pycapacity's linear programs) |",
    ]


HAND_SCRIPT = """
import json, resource, sys, time
sys.path.insert(0, {tests!r})
t0 = time.perf_counter()
import capacity_mechanisms as CM, manipcli
from manipcli import polytope
from manipcli.result import polytope_limits
loaded = manipcli.load(CM.hand(16))
r = manipcli.analyze(loaded)
r.indices  # the analysis itself
lim = polytope_limits(loaded.mechanism)
out = {{}}
for kind, build in (("velocity", polytope.velocity_polytope), ("force", polytope.force_polytope)):
    try:
        P = build(r.assembly, *lim[kind + "_polytope"])
        out[kind] = f"{{P.method}}, {{len(P.vertices):,}} vertices"
    except polytope.PolytopeNotComputed as exc:
        out[kind] = "refused"
json.dump({{"wall": time.perf_counter() - t0, "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, **out}}, sys.stdout)
"""


def hand_process() -> dict:
    script = HAND_SCRIPT.format(tests=str(ROOT / "tests"))
    res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True, cwd=ROOT)
    return json.loads(res.stdout)


def sweep_rate(tree: Path | None, runs: int) -> tuple[float, float]:
    """Points per second and wall time of ``manip sweep`` over a 100 × 100 grid of the five-bar
    with limits (its CSV to a temporary file), the best of ``runs``; ``tree``: that checkout's."""
    import tempfile

    spec = ROOT / "specs" / "fivebar_a_limits.yaml"
    args = ["sweep", str(spec), "--vary", "j1=0.4:0.8:100", "--vary", "j5=2.2:2.6:100"]
    walls = []
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "s.csv"
        for _ in range(runs):
            cmd = [sys.executable, *([str(ROOT / "bench" / "tree.py"), str(tree)] if tree else []), "-m", "manipcli", *args, "-o", str(out)]
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, cwd=ROOT, capture_output=True)
            walls.append(time.perf_counter() - t0)
        closed = sum(1 for line in out.read_text().splitlines()[1:] if ",ok," in line)
    return closed / min(walls), min(walls)


def section(quick: bool = False, before: str | None = BEFORE) -> list[str]:
    """The markdown lines of the polytope section of docs/performance.md."""
    import os

    from run import before_tree, drop_tree

    runs = 1 if quick else 3
    load_before = os.getloadavg()[0]
    rows = polytope_rows(runs)
    arm = serial_arm(5 if not quick else 2)
    hand = hand_process()
    now_rate, now_wall = sweep_rate(None, 1 if quick else 2)
    tree = before_tree(before) if before else None
    try:
        then = sweep_rate(tree, 1) if tree is not None else None
    finally:
        drop_tree(tree)
    ratio = f"{now_rate / then[0]:.1f}×" if then else "n/a"
    load_after = os.getloadavg()[0]
    then_text = f"{then[0]:,.0f} ({then[1]:.1f} s)" if then else "n/a (revision not available)"
    return [
        HEADING,
        "",
        "Measured by `bench/polytopes.py` (also run by `make bench`), in one run. Times are the best of",
        f"{runs} calls of `velocity_polytope` / `force_polytope` on the assembled constraint, with the",
        "limits of the files (URDF `<limit>`s, or the DH arms' own). \"Refused\" is the default",
        "`max_work` at work: the estimate made before the work, in the message a user sees.",
        f"Load average (1 min) at the start and the end: {load_before:.2f}, {load_after:.2f} (on a shared",
        "machine the times vary by a factor of up to 3 between runs).",
        "",
        *rows,
        "",
        *arm,
        "",
        f"The 16-finger hand (48 actuators) in a fresh process, loaded, analysed and both polytopes "
        f"asked for: {hand['wall']:.1f} s, {hand['rss_mb']:.0f} MB peak; velocity polytope: {hand['velocity']}, "
        f"force polytope: {hand['force']}.",
        "",
        "| sweep with limits: five-bar, 100 × 100 grid, whole `manip sweep` command | points/s |",
        "|---|---:|",
        f"| now | {now_rate:,.0f} ({now_wall:.1f} s) |",
        f"| before (revision {before}) | {then_text} |",
        f"| ratio | {ratio} |",
        "",
    ]


def write(lines: list[str], output: Path) -> None:
    """Replace (or append) the polytope section of ``output``."""
    text = output.read_text(encoding="utf-8") if output.exists() else ""
    if HEADING in text:
        head, rest = text.split(HEADING, 1)
        nxt = rest.find("\n## ")
        tail = rest[nxt + 1 :] if nxt >= 0 else ""
        text = head + "\n".join(lines) + ("\n" + tail if tail else "")
    else:
        text = text.rstrip("\n") + "\n\n" + "\n".join(lines)
    output.write_text(text, encoding="utf-8")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="fewer runs (a smoke run)")
    ap.add_argument("--output", type=Path, default=ROOT / "docs" / "performance.md")
    ap.add_argument("--before", default=BEFORE, help="revision measured as 'before' ('' to skip)")
    args = ap.parse_args()
    lines = section(args.quick, args.before or None)
    write(lines, args.output)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
