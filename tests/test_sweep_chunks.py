"""A sweep's row of a point does not depend on the points analysed beside it: the chunks (the
stacks the analysis takes at once) may be cut anywhere and every row keeps its bytes.

The analysis is stacked, and a stacked computation could let one point's numbers depend on the
others (a decision made for the whole stack, a kernel chosen by the stack's size). These tests
cut the same grids into chunks of their default size, of a few points and of one point, and
compare the bytes of the output: the polytopes, the friction and closure measures, the
compliance, JSON lines, points that do not close and varied object coordinates included."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from manipcli.cli import app
from manipcli.sweep.run import Sweep

from conftest import SPECS

CASES = [
    # the five-bar over a wide grid: points out of reach (their rows without analysis) among closed ones
    ("fivebar_a.yaml", ["--vary", "j1=-0.5:2.5:13", "--vary", "j5=0.8:3.8:13"]),
    ("fivebar_a.yaml", ["--vary", "j1=0.3:0.9:6", "--vary", "j5=2.1:2.7:6", "--format", "jsonl"]),
    ("fivebar_a.yaml", ["--vary", "object.x=-0.5:1.5:7", "--vary", "object.y=0.5:2:7"]),
    ("fivebar_a_limits.yaml", ["--vary", "j1=0.3:0.9:5", "--vary", "j5=2.1:2.7:5", "--polytopes"]),
    ("fivebar_a_limits.yaml", ["--vary", "j1=0.3:0.9:4", "--vary", "j5=2.1:2.7:4", "--polytopes", "--task", "translation"]),
    ("stewart.yaml", ["--vary", "l1=1.10:1.20:5", "--vary", "l4=1.10:1.20:5"]),
    ("stewart_leg_stiffness.yaml", ["--vary", "l1=1.10:1.20:4", "--vary", "l4=1.10:1.20:4"]),
    ("planar_3rpr.yaml", ["--vary", "object.x=-0.2:0.2:5", "--vary", "object.rz=-0.3:0.3:5"]),
    ("three_finger_friction.yaml", ["--vary", "object.x=-0.02:0.02:4", "--vary", "object.y=-0.02:0.02:4"]),
    ("quadruped_standing.yaml", ["--vary", "object.z=-0.05:0.05:7"]),
]


def _rows(spec: str, args: list[str], out, monkeypatch, points: int, polytope_points: int) -> bytes:
    monkeypatch.setattr(Sweep, "chunk_points", points)
    monkeypatch.setattr(Sweep, "polytope_chunk_points", polytope_points)
    result = CliRunner().invoke(app, ["sweep", str(SPECS / spec), *args, "-o", str(out)])
    assert result.exit_code == 0, result.output
    return out.read_bytes()


@pytest.mark.parametrize(("spec", "args"), CASES, ids=[f"{s}-{i}" for i, (s, _) in enumerate(CASES)])
def test_a_row_keeps_its_bytes_whatever_the_chunks(spec, args, tmp_path, monkeypatch):
    whole = _rows(spec, args, tmp_path / "whole", monkeypatch, Sweep.chunk_points, Sweep.polytope_chunk_points)
    few = _rows(spec, args, tmp_path / "few", monkeypatch, 7, 3)
    one = _rows(spec, args, tmp_path / "one", monkeypatch, 1, 1)
    assert whole.count(b"\n") > 7  # rows enough for the chunks to differ
    assert few == whole
    assert one == whole


def test_the_chunks_do_cut_the_stacks(tmp_path, monkeypatch):
    """The cut is real: with chunks of 7 points the analysis takes stacks of at most 7."""
    from manipcli.sweep.chunk import ChunkEvaluator

    sizes: list[int] = []
    real = ChunkEvaluator.analyse

    def analyse(self, Q, P, R=None):
        sizes.append(len(Q))
        return real(self, Q, P, R)

    monkeypatch.setattr(ChunkEvaluator, "analyse", analyse)
    _rows("fivebar_a.yaml", ["--vary", "j1=0.3:0.9:6", "--vary", "j5=2.1:2.7:6"], tmp_path / "out", monkeypatch, 7, 3)
    assert len(sizes) == 6 and max(sizes) == 7  # 36 points in chunks of 7 (a point that does not close is not analysed)
