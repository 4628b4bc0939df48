"""The output of a sweep: the five-bar's 300 x 300 grid written as CSV and as Parquet, in one
process, best of a few runs.

Two measures per format: the whole command (``manip sweep ... -o FILE``, run in this process)
and the output phase alone (the rows of chunks analysed beforehand formatted and written to a
file: :func:`~manipcli.sweep.rows.chunk_lines` and one write per chunk for CSV,
:func:`~manipcli.sweep.rows.chunk_columns` and :class:`~manipcli.sweep.rows.ParquetRows` for
Parquet), in microseconds per point.

    .venv/bin/python bench/sweep_output.py [--n 300] [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "specs" / "fivebar_a.yaml"


def whole_command(n: int, fmt: str, target: str) -> float:
    from typer.testing import CliRunner

    from manipcli.cli import app

    args = ["sweep", str(SPEC), "--vary", f"j1=0.3:0.9:{n}", "--vary", f"j5=2.1:2.7:{n}", "-f", fmt, "-o", target]
    start = time.perf_counter()
    done = CliRunner().invoke(app, args)
    seconds = time.perf_counter() - start
    assert done.exit_code == 0, done.output
    return seconds


def output_phase(n: int, repeat: int, folder: str) -> dict[str, float]:
    """Seconds (best of ``repeat``) to format and write the analysed chunks, per format."""
    import manipcli
    from manipcli.sweep import Sweep, Vary
    from manipcli.sweep.rows import (
        ParquetRows,
        chunk_columns,
        chunk_lines,
        header_dict,
        row_format,
        sweep_pieces,
    )

    sw = Sweep(manipcli.load(SPEC), [Vary("j1", 0.3, 0.9, n), Vary("j5", 2.1, 2.7, n)])
    fmt = row_format(sw)
    chunks = []
    for rows, Q, P, R in sw._chunks(None):
        stacked, measures = sw.evaluator.analyse(Q, P, R) if len(Q) else (None, None)
        chunks.append((rows, stacked, measures))
    best = {"csv": float("inf"), "parquet": float("inf")}
    for _ in range(repeat):  # interleaved
        start = time.perf_counter()
        with open(os.path.join(folder, "phase.csv"), "w", encoding="utf-8", newline="") as fh:
            for piece in sweep_pieces("csv", sw, (chunk_lines("csv", fmt, *c) for c in chunks)):
                fh.write(piece)
        best["csv"] = min(best["csv"], time.perf_counter() - start)
        start = time.perf_counter()
        with open(os.path.join(folder, "phase.parquet"), "wb") as fh:
            writer = ParquetRows(fh, fmt, header_dict(sw))
            for c in chunks:
                writer.write(chunk_columns(fmt, *c))
            writer.close()
        best["parquet"] = min(best["parquet"], time.perf_counter() - start)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=300, help="points per axis (default 300)")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each measure, the best kept (default 3)")
    args = parser.parse_args()
    points = args.n * args.n
    print(f"five-bar {args.n}x{args.n} ({points:,} points), one process, best of {args.repeat}; load {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory() as folder:
        whole = {"csv": float("inf"), "parquet": float("inf")}
        sizes = {}
        for _ in range(args.repeat):  # interleaved, so that a change of the machine's load meets both
            for fmt in ("csv", "parquet"):
                target = os.path.join(folder, f"sweep.{fmt}")
                whole[fmt] = min(whole[fmt], whole_command(args.n, fmt, target))
                sizes[fmt] = os.path.getsize(target)
        phase = output_phase(args.n, args.repeat, folder)
    for fmt in ("csv", "parquet"):
        print(
            f"{fmt:8s} whole command {whole[fmt]:6.2f} s ({points / whole[fmt]:8,.0f} points/s), "
            f"output phase {1e6 * phase[fmt] / points:5.2f} us/point, file {sizes[fmt] / 1e6:5.1f} MB"
        )
    print(
        f"parquet against csv: whole command {whole['csv'] / whole['parquet']:.2f}x, "
        f"output phase {phase['csv'] / phase['parquet']:.2f}x"
    )


if __name__ == "__main__":
    main()
