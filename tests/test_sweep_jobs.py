"""Worker processes of a sweep (``--jobs``): the closure's large layers and the chunks done in
them give the same bytes as in one process, their warm-up changes nothing, and a chunk's rows
joined where it is evaluated are the text of the lines."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

import manipcli
from manipcli.cli import app
from manipcli.sweep import Sweep, Vary, start_workers, sweep_pieces, sweep_text, usable_cpus
from manipcli.sweep.rows import ChunkText, text_separator
from manipcli.sweep.workers import sweep_warm_up

from conftest import SPECS

FIVEBAR = SPECS / "fivebar_a.yaml"
TWO = pytest.mark.skipif(usable_cpus() < 2, reason="one CPU to run on: --jobs 2 starts no worker")


def _small_blocks(n: int = 30, block: int = 64) -> Sweep:
    """A five-bar sweep whose closure layers are of several blocks (64 points each)."""
    sw = Sweep(manipcli.load(FIVEBAR), [Vary("j1", 0.3, 0.9, n), Vary("j5", 2.1, 2.7, n)], chunk=100)
    sw.continuation.block = block
    return sw


@TWO
def test_the_closure_layers_in_workers_give_the_same_states_as_in_one_process():
    """The blocks of a large layer, their starts worked out in the workers
    (:func:`~manipcli.sweep.continuation.start_and_open_block`), give every point the very
    doubles of the closure in one process, with the same statuses; several layers have more
    than one block, so the workers do take part."""
    from manipcli.sweep import continuation

    one = _small_blocks().close()
    sw = _small_blocks()
    sent: list[int] = []
    real = continuation.start_and_open_block

    class Counting:
        """A pool that counts the blocks it is sent (and sends them on)."""

        def __init__(self, pool):
            self.pool, self._max_workers = pool, pool._max_workers

        def submit(self, fn, *args):
            if fn is real:
                sent.append(len(args[-2]))
            return self.pool.submit(fn, *args)

    pool = start_workers(2, sweep_warm_up(sw))
    try:
        two = sw.close(executor=Counting(pool))
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    assert len(sent) >= 6 and sum(sent) > sw.size // 2  # most points closed in the workers
    for name in ("Q", "P", "R"):
        assert getattr(one[0], name).tobytes() == getattr(two[0], name).tobytes()
    assert one[1].tobytes() == two[1].tobytes()
    assert one[2].tolist() == two[2].tolist()
    assert {"ok"} < set(one[2].tolist())  # the grid crosses points that do not close


@TWO
@pytest.mark.parametrize("lapack_below", [1, 8, 40, 10**6])
def test_the_stacks_solved_with_workers_are_those_of_one_process(monkeypatch, lapack_below):
    """A point's Gauss-Newton step is solved by LAPACK when fewer than
    ``closure._ENTRYWISE_POINTS`` points of its stack still iterate, entry by entry otherwise
    (the two differ in the last bits): so the workers must solve the very stacks of one process,
    not only the same points. With the threshold moved across the sizes of this grid's stacks
    (the blocks, the points of every block still iterating after the first iterations, the
    second attempts), the states are still those of one process to the bit."""
    from manipcli import closure

    monkeypatch.setattr(closure, "_ENTRYWISE_POINTS", lapack_below)  # the workers are forked after this
    one = _small_blocks(40).close()
    pool = start_workers(2)
    try:
        two = _small_blocks(40).close(executor=pool)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    for name in ("Q", "P", "R"):
        assert getattr(one[0], name).tobytes() == getattr(two[0], name).tobytes(), name
    assert one[1].tobytes() == two[1].tobytes()
    assert one[2].tolist() == two[2].tolist()


@TWO
@pytest.mark.parametrize("fmt", ["csv", "json", "jsonl"])
def test_joined_chunks_from_workers_are_the_text_of_the_lines(fmt):
    """The rows of each chunk joined in a worker (:class:`ChunkText`), written piece by piece,
    are the characters of :func:`sweep_text` of the lines made in this process."""
    kind = "csv" if fmt == "csv" else "json"
    sw = _small_blocks(n=20)
    want = "".join(sweep_text(fmt, sw, sw.lines(kind)))
    sw = _small_blocks(n=20)
    pool = start_workers(2, sweep_warm_up(sw))
    try:
        chunks = list(sw.chunk_rows(kind, executor=pool, joined=text_separator(fmt)))
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    assert len(chunks) == 4 and all(isinstance(c, ChunkText) for c in chunks)
    assert sum(c.n for c in chunks) == 400
    assert "".join(sweep_pieces(fmt, sw, chunks)) == want
    lines = [line for c in chunks for line in c.lines()]
    assert "".join(sweep_text(fmt, sw, lines)) == want


def test_chunk_text_of_no_rows_and_of_rows():
    """A :class:`ChunkText` gives back its lines; an empty chunk writes nothing."""
    for sep in ("\n", ",\n"):
        assert ChunkText.of([], sep).lines() == [] and ChunkText.of([], sep).text == ""
        rows = ["1,2", '{"a":1}', ""]
        assert ChunkText.of(rows, sep).lines() == rows
    assert ChunkText.of(["a", "b"], "\n").text == "a\nb\n"
    assert ChunkText.of(["a", "b"], ",\n").text == "a,\nb"


@TWO
@pytest.mark.parametrize("fmt", ["csv", "json", "jsonl"])
def test_the_command_with_two_jobs_writes_the_bytes_of_one(fmt, tmp_path):
    """``manip sweep --jobs 2`` (in this process: its pool forks from it) writes the file of
    one process, the closure's large layers in the workers (blocks made small here)."""
    from manipcli.sweep import continuation

    outs = []
    for jobs in ("1", "2"):
        target = tmp_path / f"out{jobs}.{fmt}"
        block = continuation.Continuation.block
        try:
            continuation.Continuation.block = 64  # the floor of every continuation's block
            args = ["sweep", str(FIVEBAR), "--vary", "j1=0.3:0.9:30", "--vary", "j5=2.1:2.7:30", "-f", fmt, "-o", str(target), "--jobs", jobs]
            done = CliRunner().invoke(app, args)
        finally:
            continuation.Continuation.block = block
        assert done.exit_code == 0, done.output
        outs.append(target.read_bytes())
    assert outs[0] == outs[1] and len(outs[0]) > 10_000


def _fails() -> None:
    raise RuntimeError("no warm-up here")


@TWO
def test_a_warm_up_that_fails_leaves_the_workers_working():
    """What a worker's warm-up raises is ignored: the pool runs its tasks."""
    import os

    pool = start_workers(2, _fails)
    try:
        pids = {pool.submit(os.getpid).result(timeout=60) for _ in range(4)}
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    assert pids and os.getpid() not in pids


def test_the_warm_up_analyses_the_file_configuration_without_the_polytopes():
    """:meth:`ChunkEvaluator.warm_up` runs the analysis of copies of the file's configuration
    (here a file with actuator limits: the polytopes are left out) and changes nothing of the
    sweep's rows."""
    limits = SPECS / "fivebar_a_limits.yaml"
    sw = Sweep(manipcli.load(limits), [Vary("j1", 0.3, 0.9, 4)], polytopes=True)
    assert sw.evaluator.limits  # a polytope sweep
    before = list(sw.lines("csv"))
    from manipcli.sweep import chunk

    real = chunk.measured_polytopes
    measured = []
    chunk.measured_polytopes = lambda *a, **k: measured.append(1) or real(*a, **k)
    try:
        sw.evaluator.warm_up(50)
        sweep_warm_up(sw)()
        assert not measured
        assert list(sw.lines("csv")) == before and measured  # the rows do measure them
    finally:
        chunk.measured_polytopes = real


@TWO
@pytest.mark.parametrize("spec", ["fivebar_a.yaml", "fivebar_a_limits.yaml"])
def test_parquet_batches_made_in_workers_write_the_file_of_one_process(spec, tmp_path):
    """``--format parquet --jobs 2``: the record batches made in the workers give the bytes of
    the file written by one process, with polytopes too (whose columns the main process still
    reads for its notes), and the same messages."""
    pytest.importorskip("pyarrow")
    extra = ["--polytopes"] if "limits" in spec else []
    outs = []
    for jobs in ("1", "2"):
        target = tmp_path / f"out{jobs}.parquet"
        args = ["sweep", str(SPECS / spec), "--vary", "j1=0.3:0.9:40", "--vary", "j5=2.1:2.7:60", *extra, "-f", "parquet", "-o", str(target), "--jobs", jobs]
        done = CliRunner().invoke(app, args)
        assert done.exit_code == 0, done.output
        outs.append((target.read_bytes(), done.output))
    assert outs[0] == outs[1]
    from manipcli.sweep import read_sweep

    rows = read_sweep(tmp_path / "out2.parquet").rows
    assert len(rows) == 2400 and {"ok"} <= {r["status"] for r in rows}


@TWO
def test_chunks_closed_for_good_go_to_the_workers_before_the_grid_is_closed():
    """The leading chunks whose points are all closed after a large layer (or
    before the repair pass) are sent to the workers while the grid is still closing, no more
    than the window of chunks ahead; the text is that of one process."""
    from manipcli.sweep import continuation

    want = "".join(sweep_text("csv", _small_blocks(), _small_blocks().lines("csv")))
    sw = _small_blocks()
    log: list[str] = []

    class Logging:
        def __init__(self, pool):
            self.pool, self._max_workers = pool, pool._max_workers

        def submit(self, fn, *args):
            log.append("block" if fn is continuation.start_and_open_block else "chunk")
            return self.pool.submit(fn, *args)

    repair = sw.continuation._repair
    sw.continuation._repair = lambda grid: (log.append("repair"), repair(grid))[1]  # type: ignore[method-assign]
    pool = start_workers(2)
    try:
        chunks = list(sw.chunk_rows("csv", executor=Logging(pool), joined="\n"))
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    early = log[: log.index("repair")].count("chunk")
    assert 1 <= early <= 4, log  # the window: twice the workers
    assert log.index("repair") > log.index("chunk") > 0  # after some blocks
    assert log.count("chunk") == len(chunks) == 9
    assert "".join(sweep_pieces("csv", sw, chunks)) == want
