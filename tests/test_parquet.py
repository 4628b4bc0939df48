"""``manip sweep --format parquet``: the CSV's columns, types and numbers in a Parquet file, read
back by ``plot-sweep``; its errors (no pyarrow, a terminal, an unwritable path) leave nothing."""

from __future__ import annotations

import csv
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from manipcli.cli import app
from manipcli.output import TEMP_PREFIX

from conftest import SPECS

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

SWEEPS = {
    # across the five-bar's unreachable hole (empty cells), a passive force index with an
    # infinite eigenvalue (inf cells), and a degree file
    "grid": ("fivebar_a.yaml", ["--vary", "j1=-1:2.5:8", "--vary", "j5=1.5:3.5:7"], []),
    # a spatial grid: object.z
    "spatial": ("stewart.yaml", ["--vary", "l1=1.10:1.30:3", "--vary", "l4=1.10:1.20:2"], []),
    # the capacity polytopes' columns, one point in the hole
    "polytopes": ("fivebar_a_limits.yaml", ["--vary", "j1=0.0:1.5:5", "--vary", "j5=1.5:3.0:5"], ["--polytopes"]),
    # a sweep of one joint of a degree file, solving another actuated joint
    "degrees": ("puma560_standard_deg.yaml", ["--vary", "q2=-30:30:7"], []),
}


@pytest.fixture(scope="module")
def runner() -> CliRunner:
    return CliRunner()


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> dict[tuple[str, str], object]:
    """Each sweep of ``SWEEPS`` as CSV and as Parquet, the CLI's output and standard error."""
    where = tmp_path_factory.mktemp("parquet")
    runner = CliRunner()
    out: dict[tuple[str, str], object] = {}
    for key, (spec, vary, extra) in SWEEPS.items():
        for fmt in ("csv", "parquet"):
            path = where / f"{key}.{fmt}"
            done = runner.invoke(app, ["sweep", str(SPECS / spec), *vary, *extra, "--format", fmt, "-o", str(path)])
            assert done.exit_code == 0, done.output
            out[key, fmt] = path
            out[key, fmt, "stderr"] = done.stderr
    return out


def csv_table(path) -> tuple[list[str], list[list[str]]]:
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def is_int(text: str) -> bool:
    return text.lstrip("-").isdigit()


@pytest.mark.parametrize("key", list(SWEEPS))
def test_a_parquet_sweep_holds_the_csv_sweep(written, key):
    """Every column, in the CSV's order, of the type its cells have (whole numbers int64, other
    numbers float64, status a string, eigenvalues a list of float64), every value equal to the
    CSV's cell read as a number (the CSV prints shortest round-trip floats: equal exactly), null
    exactly where the cell is empty."""
    header, rows = csv_table(written[key, "csv"])
    table = pq.read_table(written[key, "parquet"])
    assert table.column_names == header
    assert table.num_rows == len(rows) > 0
    for j, name in enumerate(header):
        cells = [r[j] for r in rows]
        values = table.column(name).to_pylist()
        kind = table.schema.field(name).type
        if name == "status":
            assert kind == pa.string() and values == cells
        elif name.endswith(".eigenvalues"):
            assert kind == pa.list_(pa.float64())
            for cell, v in zip(cells, values, strict=True):
                if v is None:  # a point that did not close
                    assert cell == ""
                else:
                    assert [float(x) for x in cell.split(";") if cell] == v
        else:
            filled = [c for c in cells if c != ""]
            # integers where (and only where) every filled cell of the column is a whole number
            # written without a point (a float column may hold 0.0, never "0")
            assert (kind == pa.int64()) == (bool(filled) and all(is_int(c) for c in filled)) or not filled, name
            assert kind in (pa.int64(), pa.float64()), name
            for cell, v in zip(cells, values, strict=True):
                if cell == "":
                    assert v is None, (name, v)
                elif kind == pa.int64():
                    assert isinstance(v, int) and v == int(cell), (name, cell, v)
                else:
                    assert isinstance(v, float) and v == float(cell), (name, cell, v)
                    assert math.isinf(v) == (cell == "inf")


def test_the_parquet_sweep_has_the_csv_sweeps_special_cells(written):
    """The grids chosen hold what the comparison above must meet: empty cells (the hole), inf
    (the passive force index), the polytopes' counts, and a spatial object.z."""
    header, rows = csv_table(written["grid", "csv"])
    status = [r[header.index("status")] for r in rows]
    assert {"ok", "unreachable"} <= set(status)
    assert "inf" in {r[header.index("passive_force.max")] for r in rows}
    table = pq.read_table(written["grid", "parquet"])
    assert table.column("j3").null_count == status.count("unreachable")
    assert "object.z" in pq.read_table(written["spatial", "parquet"]).column_names
    poly = pq.read_table(written["polytopes", "parquet"])
    assert poly.schema.field("velocity_polytope.unbounded").type == pa.int64()
    assert poly.column("velocity_polytope.volume").null_count == 1  # the point in the hole


def test_the_parquet_metadata_holds_the_json_header(written):
    import json

    meta = pq.ParquetFile(written["degrees", "parquet"]).metadata.metadata
    head = json.loads(meta[b"manipcli.sweep"])
    assert head["format"] == "manipcli.sweep/2" and head["angle_unit"] == "deg"
    assert [v["joint"] for v in head["vary"]] == ["q2"] and head["name"]
    assert json.loads(meta[b"manipcli.notes"]) == []
    # the notes are the warnings of standard error
    meta = pq.ParquetFile(written["polytopes", "parquet"]).metadata.metadata
    notes = json.loads(meta[b"manipcli.notes"])
    said = written["polytopes", "parquet", "stderr"]
    assert all(f"warning: {note}" in said for note in notes)


def test_read_sweep_of_parquet_equals_that_of_csv(written):
    """:func:`read_sweep` gives a Parquet sweep as rows of the CSV's columns: the same columns,
    each cell the number of the CSV's (``None`` where empty), eigenvalues joined by ``;``."""
    from manipcli.sweep import read_sweep

    for key in SWEEPS:
        a, b = read_sweep(written[key, "csv"]), read_sweep(written[key, "parquet"])
        assert b.format == "parquet" and b.name and list(a.rows[0]) == list(b.rows[0])
        for ra, rb in zip(a.rows, b.rows, strict=True):
            for c, cell in ra.items():
                v = rb[c]
                if cell == "":
                    assert v is None
                elif c == "status":
                    assert v == cell
                elif c.endswith(".eigenvalues"):
                    assert [float(x) for x in v.split(";")] == [float(x) for x in cell.split(";")]
                else:
                    assert float(v) == float(cell)


@pytest.mark.parametrize("args", [[], ["--workspace"], ["--value", "passive_force.min", "--log"]])
def test_plot_sweep_of_parquet_draws_the_csv_picture(written, args):
    """The same picture data from either file: the value's cells (or points), the status cells."""
    pytest.importorskip("matplotlib")
    from manipcli.sweepmap import plot_sweep

    value = args[args.index("--value") + 1] if "--value" in args else "kinematic.isotropy"
    kw = {"value": value, "workspace": "--workspace" in args, "log": "--log" in args, "name": "x"}
    figs = [plot_sweep(written["grid", fmt], **kw) for fmt in ("csv", "parquet")]
    for a, b in zip(figs[0].axes[0].get_children(), figs[1].axes[0].get_children(), strict=True):
        assert type(a) is type(b) and a.get_gid() == b.get_gid()
        if hasattr(a, "get_array") and a.get_array() is not None:
            x, y = np.ma.asarray(a.get_array()), np.ma.asarray(b.get_array())
            assert (np.ma.getmaskarray(x) == np.ma.getmaskarray(y)).all()
            assert np.array_equal(x.filled(np.nan), y.filled(np.nan), equal_nan=True)
        if hasattr(a, "get_offsets"):
            assert np.array_equal(np.asarray(a.get_offsets()), np.asarray(b.get_offsets()))


def test_plot_sweep_command_reads_parquet(written, runner, tmp_path):
    pytest.importorskip("matplotlib")
    for fmt in ("csv", "parquet"):
        out = runner.invoke(app, ["plot-sweep", str(written["grid", fmt]), "-o", str(tmp_path / f"{fmt}.svg")])
        assert out.exit_code == 0, out.output
    # the Parquet file names its mechanism (the CSV does not: the file's name is the title)
    assert "fivebar-a: kinematic.isotropy" in (tmp_path / "parquet.svg").read_text()
    out = runner.invoke(app, ["plot-sweep", str(written["grid", "parquet"]), "-o", str(tmp_path / "x.png"), "--value", "nope"])
    assert out.exit_code == 2 and "no such column" in out.output
    # --plot of the sweep command draws from the Parquet rows it writes the map of the CSV's
    spec, vary, _ = SWEEPS["grid"]
    for fmt in ("csv", "parquet"):
        args = ["sweep", str(SPECS / spec), *vary, "-f", fmt, "-o", str(tmp_path / f"s.{fmt}"), "--plot", str(tmp_path / f"map-{fmt}.svg")]
        out = runner.invoke(app, args)
        assert out.exit_code == 0, out.output
    assert (tmp_path / "map-csv.svg").read_text() == (tmp_path / "map-parquet.svg").read_text()


def test_a_parquet_sweep_streams_row_groups(tmp_path, monkeypatch, runner):
    """Row groups of :attr:`ParquetRows.row_group` rows at most (the memory held is one of
    them), in grid order, with the same rows as one group."""
    from manipcli.sweep.rows import ParquetRows

    args = ["sweep", str(SPECS / "fivebar_a.yaml"), "--vary", "j1=0.3:0.9:10", "--vary", "j5=2.1:2.7:10", "-f", "parquet"]
    assert runner.invoke(app, [*args, "-o", str(tmp_path / "one.parquet")]).exit_code == 0
    monkeypatch.setattr(ParquetRows, "row_group", 30)
    monkeypatch.setattr("manipcli.sweep.run.Sweep.chunk_points", 16)
    assert runner.invoke(app, [*args, "-o", str(tmp_path / "many.parquet")]).exit_code == 0
    many = pq.ParquetFile(tmp_path / "many.parquet")
    sizes = [many.metadata.row_group(i).num_rows for i in range(many.num_row_groups)]
    assert sizes == [32, 32, 32, 4]  # chunks of 16 gathered until 30 rows or more
    assert many.read().equals(pq.read_table(tmp_path / "one.parquet"))
    assert pq.read_table(tmp_path / "one.parquet").column("point").to_pylist() == list(range(100))


def test_parquet_to_a_pipe(tmp_path):
    """Standard output that is a pipe takes the file as it is."""
    done = subprocess.run(
        [sys.executable, "-m", "manipcli", "sweep", str(SPECS / "fivebar_a.yaml"), "--vary", "j1=0.3:0.9:4", "-f", "parquet"],
        capture_output=True, check=False,
    )
    assert done.returncode == 0, done.stderr
    table = pq.read_table(pa.BufferReader(done.stdout))
    assert table.num_rows == 4 and table.column("status").to_pylist() == ["ok"] * 4


# --- errors: exit 1, a message, nothing written ----------------------------------------------------


def no_leftovers(folder) -> None:
    assert not [p for p in os.listdir(folder) if p.startswith(TEMP_PREFIX)]


def test_parquet_to_a_terminal_is_refused(tmp_path):
    """On a terminal (a pseudo-terminal here) the binary is refused before the sweep runs."""
    import pty

    main, child = pty.openpty()
    try:
        done = subprocess.run(
            [sys.executable, "-m", "manipcli", "sweep", str(SPECS / "fivebar_a.yaml"), "--vary", "j1=0.3:0.9:4", "-f", "parquet"],
            stdout=child, stderr=subprocess.PIPE, check=False, cwd=tmp_path,
        )
        os.set_blocking(main, False)
        try:
            shown = os.read(main, 65536)
        except BlockingIOError:
            shown = b""
    finally:
        os.close(main)
        os.close(child)
    assert done.returncode == 1
    said = done.stderr.decode()
    assert "--format parquet is binary and the output is a terminal" in said and "Traceback" not in said
    assert shown == b""  # nothing reached the terminal
    # `-o` naming the terminal is refused too; csv to it is fine
    main, child = pty.openpty()
    try:
        tty = os.ttyname(child)
        out = CliRunner().invoke(app, ["sweep", str(SPECS / "fivebar_a.yaml"), "--vary", "j1=0.3:0.9:4", "-f", "parquet", "-o", tty])
    finally:
        os.close(main)
        os.close(child)
    assert out.exit_code == 1 and "is a terminal" in out.stderr


def test_no_pyarrow_is_a_message_naming_the_extra(tmp_path, monkeypatch, written):
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # `import pyarrow` now raises ImportError
    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)
    target = tmp_path / "s.parquet"
    runner = CliRunner()
    out = runner.invoke(app, ["sweep", str(SPECS / "fivebar_a.yaml"), "--vary", "j1=0.3:0.9:4", "-f", "parquet", "-o", str(target)])
    assert out.exit_code == 1, out.output
    assert "--format parquet needs pyarrow, which is not installed: " in out.stderr and "[parquet]" in out.stderr
    assert "pip install" in out.stderr and "Traceback" not in out.output
    assert not target.exists()
    no_leftovers(tmp_path)
    # reading one: the same hint, exit 1
    out = runner.invoke(app, ["plot-sweep", str(written["grid", "parquet"]), "-o", str(tmp_path / "x.png")])
    assert out.exit_code == 1, out.output
    assert "reading a Parquet sweep needs pyarrow" in out.stderr and "[parquet]" in out.stderr
    assert not (tmp_path / "x.png").exists()
    # the text formats need no pyarrow
    out = runner.invoke(app, ["sweep", str(SPECS / "fivebar_a.yaml"), "--vary", "j1=0.3:0.9:4", "-o", str(tmp_path / "s.csv")])
    assert out.exit_code == 0, out.output


def test_an_unwritable_parquet_path_is_a_message(tmp_path, runner):
    """A missing folder, a folder as the target, and (as a user that permissions bind) a
    read-only folder: exit 1, the reason, nothing made."""
    args = ["sweep", str(SPECS / "fivebar_a.yaml"), "--vary", "j1=0.3:0.9:4", "-f", "parquet", "-o"]
    for target in (tmp_path / "missing" / "s.parquet", tmp_path):
        out = runner.invoke(app, [*args, str(target)])
        assert out.exit_code == 1 and "cannot write the output" in out.stderr and "Traceback" not in out.output
    assert os.listdir(tmp_path) == []
    folder = tmp_path / "ro"
    folder.mkdir()
    os.chmod(folder, 0o500)
    try:
        if not os.access(folder, os.W_OK):  # root writes anywhere
            out = runner.invoke(app, [*args, str(folder / "s.parquet")])
            assert out.exit_code == 1 and "cannot write the output" in out.stderr and "Traceback" not in out.output
            assert os.listdir(folder) == []
    finally:
        os.chmod(folder, 0o700)


def test_a_failure_midway_leaves_no_parquet_file(tmp_path, monkeypatch, runner):
    """An error after the first chunk: the target is not made (an old one stays), no temporary
    file is left, and no footer is written at exit."""
    from manipcli.errors import AnalysisError
    from manipcli.sweep import run

    target = tmp_path / "s.parquet"
    target.write_bytes(b"old")
    real = run._chunk_columns
    calls = []

    def failing(*args):
        calls.append(1)
        if len(calls) > 1:
            raise AnalysisError("broken on purpose")
        return real(*args)

    monkeypatch.setattr(run, "_chunk_columns", failing)
    monkeypatch.setattr(run.Sweep, "chunk_points", 4)
    out = runner.invoke(app, ["sweep", str(SPECS / "fivebar_a.yaml"), "--vary", "j1=0.3:0.9:10", "-f", "parquet", "-o", str(target)])
    assert out.exit_code == 1 and "broken on purpose" in out.stderr, out.output
    assert target.read_bytes() == b"old"
    no_leftovers(tmp_path)


def test_a_broken_parquet_file_is_a_message(tmp_path, runner, written):
    path = tmp_path / "broken.parquet"
    path.write_bytes(written["grid", "parquet"].read_bytes()[:200])  # the magic, no footer
    out = runner.invoke(app, ["plot-sweep", str(path), "-o", str(tmp_path / "x.png")])
    assert out.exit_code == 1 and "not a Parquet file of a sweep" in out.stderr and "Traceback" not in out.output
    other = tmp_path / "other.parquet"
    pq.write_table(pa.table({"a": [1, 2]}), other)
    out = runner.invoke(app, ["plot-sweep", str(other), "-o", str(tmp_path / "x.png")])
    assert out.exit_code == 1 and "no 'point' column" in out.stderr
    assert not (tmp_path / "x.png").exists()


def test_text_formats_are_one_write_per_chunk(monkeypatch):
    """:func:`sweep_pieces` gives the characters of :func:`sweep_text` in a piece per chunk."""
    import manipcli
    from manipcli.sweep import Sweep, Vary, sweep_pieces, sweep_text

    loaded = manipcli.load(SPECS / "fivebar_a.yaml")
    sw = Sweep(loaded, [Vary("j1", -1, 2.5, 6), Vary("j5", 1.5, 3.5, 5)], chunk=7)
    for fmt in ("csv", "json", "jsonl"):
        kind = "csv" if fmt == "csv" else "json"
        pieces = list(sweep_pieces(fmt, sw, sw.chunk_rows(kind)))
        assert "".join(pieces) == "".join(sweep_text(fmt, sw, sw.lines(kind)))
        assert len(pieces) == 5 + (fmt != "jsonl") + (fmt == "json")  # 30 points in chunks of 7


def test_a_polytope_not_computed_is_null_and_noted(monkeypatch, tmp_path):
    """A point whose velocity polytope fails: its cells null, the warning of standard error
    that the CSV sweep gives, and the same words in the file's notes."""
    import json

    from scipy.spatial import QhullError

    import manipcli
    from manipcli.sweep import read_sweep

    from test_sweep import _failing_at

    spec, vary = SPECS / "fivebar_a_limits.yaml", "j1=0.5:0.7:5"
    conf = manipcli.load(spec)
    runner = CliRunner()
    assert runner.invoke(app, ["sweep", str(spec), "--vary", vary, "-o", str(tmp_path / "good.csv")]).exit_code == 0
    third = read_sweep(tmp_path / "good.csv").rows[2]
    J_a = manipcli.matrices(conf.at({j: float(third[j]) for j in conf.kinematics.structure.joint_names})).J_a
    said = {}
    with monkeypatch.context() as m:
        _failing_at(m, "velocity_polytope", J_a, QhullError("QH6271 qhull precision error"))
        for fmt in ("csv", "parquet"):
            out = runner.invoke(app, ["sweep", str(spec), "--vary", vary, "--polytopes", "-f", fmt, "-o", str(tmp_path / f"s.{fmt}")])
            assert out.exit_code == 0, out.output
            said[fmt] = out.stderr
    assert said["csv"] == said["parquet"]
    assert "velocity_polytope not computed at 1 closed point, its cells left empty (the first, point 2" in said["parquet"]
    table = pq.read_table(tmp_path / "s.parquet")
    assert [v is None for v in table.column("velocity_polytope.volume").to_pylist()] == [False, False, True, False, False]
    assert table.column("force_polytope.volume").null_count == 0
    notes = json.loads(pq.ParquetFile(tmp_path / "s.parquet").metadata.metadata[b"manipcli.notes"])
    assert len(notes) == 1 and notes[0] in said["parquet"]


def test_parquet_with_workers_is_the_same_file(monkeypatch, tmp_path):
    """With ``--jobs 2`` the chunks' columns come from the worker processes: the same table."""
    monkeypatch.setattr("manipcli.sweep.run.Sweep.chunk_points", 16)
    runner = CliRunner()
    args = ["sweep", str(SPECS / "fivebar_a.yaml"), "--vary", "j1=-1:2.5:8", "--vary", "j5=1.5:3.5:7", "-f", "parquet"]
    for jobs in ("1", "2"):
        out = runner.invoke(app, [*args, "--jobs", jobs, "-o", str(tmp_path / f"j{jobs}.parquet")])
        assert out.exit_code == 0, out.output
    assert pq.read_table(tmp_path / "j2.parquet").equals(pq.read_table(tmp_path / "j1.parquet"))
