"""manip sweep --scheduler: the chunks analysed on a dask.distributed cluster (a local one here,
bounded: two workers of one thread) give the same bytes as one process."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from manipcli.cli import app

SPECS = Path(__file__).resolve().parent.parent / "specs"
runner = CliRunner()


@pytest.mark.parametrize(
    "args",
    [
        # a polytope sweep: the heavy work per point, in chunks of a few points each
        [str(SPECS / "fivebar_a_limits.yaml"), "--vary", "j1=0.3:0.9:12", "--polytopes"],
        # a compliance sweep of a grasp (sticking contacts), as JSON lines
        [str(SPECS / "two_finger_compliant_preload.yaml"), "--vary", "object.x=-0.01:0.01:5", "--format", "jsonl"],
        # a grid large enough for several closure blocks and chunks
        [str(SPECS / "fivebar_a.yaml"), "--vary", "j1=0.3:0.9:60", "--vary", "j5=2.1:2.7:60"],
    ],
)
def test_a_sweep_on_a_cluster_is_the_same_bytes_as_in_one_process(args):
    distributed = pytest.importorskip("distributed", reason="the extra dask (distributed) is not installed")
    here = runner.invoke(app, ["sweep", *args])
    assert here.exit_code == 0, here.output
    with distributed.LocalCluster(n_workers=2, processes=False, threads_per_worker=1, dashboard_address=None) as cluster:
        there = runner.invoke(app, ["sweep", *args, "--scheduler", cluster.scheduler_address])
        ran = set(cluster.scheduler.task_prefixes)  # the work the cluster was given
    assert there.exit_code == 0, there.output
    # the chunks' rows (Evaluator.text, or .lines), their columns, or the closure's blocks
    assert ran & {"text", "lines", "_chunk_columns", "_chunk_batch", "close_block", "start_and_open_block"}, ran
    assert there.stdout == here.stdout
    assert len(here.stdout.splitlines()) >= 5


def test_scheduler_and_jobs_together_are_a_usage_error():
    out = runner.invoke(app, ["sweep", str(SPECS / "fivebar_a.yaml"), "--vary", "j1=0.3:0.9:3", "--jobs", "2",
                              "--scheduler", "tcp://127.0.0.1:9"])
    assert out.exit_code == 2 and "--scheduler" in out.stderr


def test_an_unreachable_scheduler_is_an_error_not_a_traceback():
    pytest.importorskip("distributed", reason="the extra dask (distributed) is not installed")
    out = runner.invoke(app, ["sweep", str(SPECS / "fivebar_a.yaml"), "--vary", "j1=0.3:0.9:3", "--scheduler", "tcp://127.0.0.1:9"])
    assert out.exit_code == 1 and "--scheduler" in out.stderr and "Traceback" not in out.stderr
    assert out.stdout == ""  # nothing half-written
