"""The one writer of outputs (:mod:`manipcli.output`), on targets made inside the test's own directory.

Regular files are replaced whole (a temporary file, then a rename) and keep their mode; devices,
FIFOs and other special files are written as they are and never replaced; every failure is an
``OutputError`` that leaves nothing behind. Device nodes are made with ``mknod`` in ``tmp_path``
(as root only), never taken from the machine's ``/dev``.
"""

from __future__ import annotations

import os
import stat
import threading
from pathlib import Path

import pytest
from typer.testing import CliRunner

from manipcli.cli import app
from manipcli.errors import OutputError
from manipcli.output import TEMP_PREFIX, open_output, umask_mode, write_output

from conftest import SPECS

FIVEBAR = str(SPECS / "fivebar_a.yaml")
ROOT = os.geteuid() == 0 if hasattr(os, "geteuid") else False


def leftovers(directory: Path) -> list[str]:
    return [p.name for p in directory.iterdir() if p.name.startswith(TEMP_PREFIX)]


def read_fifo(path: Path) -> tuple[threading.Thread, list[bytes]]:
    """A reader of the FIFO ``path`` in a thread (a FIFO's writer blocks until one opens it)."""
    got: list[bytes] = []

    def run() -> None:
        with open(path, "rb") as fh:
            got.append(fh.read())

    t = threading.Thread(target=run, daemon=True)
    t.start()
    return t, got


def test_a_new_file_is_written_whole_with_the_umask_mode(tmp_path):
    target = tmp_path / "out.txt"
    write_output("hello\n", target)
    assert target.read_text() == "hello\n"
    assert stat.S_IMODE(target.stat().st_mode) == umask_mode()
    assert leftovers(tmp_path) == []


def test_an_existing_file_keeps_its_mode(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    os.chmod(target, 0o600)
    write_output("new", target)
    assert target.read_text() == "new"
    assert stat.S_IMODE(target.stat().st_mode) == 0o600


def test_a_failure_inside_the_block_leaves_the_old_file(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError), open_output(target) as fh:
        fh.write("half")
        raise RuntimeError("stop")
    assert target.read_text() == "old"
    assert leftovers(tmp_path) == []


def test_a_symbolic_link_is_followed_and_its_target_replaced(tmp_path):
    real = tmp_path / "real.txt"
    real.write_text("old")
    link = tmp_path / "link.txt"
    link.symlink_to(real)
    write_output("new", link)
    assert link.is_symlink() and real.read_text() == "new"


@pytest.mark.parametrize("kind", ["missing directory", "directory", "symlink loop"])
def test_targets_that_cannot_be_written_are_output_errors(tmp_path, kind):
    if kind == "missing directory":
        target = tmp_path / "nowhere" / "out.txt"
    elif kind == "directory":
        target = tmp_path
    else:
        target = tmp_path / "loop"
        target.symlink_to(target)
    with pytest.raises(OutputError, match="cannot write the output"):
        write_output("x", target)
    assert leftovers(tmp_path) == []


def test_a_fifo_is_written_as_it_is(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    t, got = read_fifo(fifo)
    write_output("through the pipe\n", fifo)
    t.join(10)
    assert got == [b"through the pipe\n"]
    assert stat.S_ISFIFO(fifo.stat().st_mode)  # still a FIFO, not replaced by a regular file
    assert leftovers(tmp_path) == []


def test_analyze_into_a_fifo(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    t, got = read_fifo(fifo)
    out = CliRunner().invoke(app, ["analyze", FIVEBAR, "-f", "json", "-o", str(fifo)])
    t.join(10)
    assert out.exit_code == 0, out.output
    assert got and got[0].startswith(b"{") and b'"fivebar-a"' in got[0]
    assert stat.S_ISFIFO(fifo.stat().st_mode)


@pytest.mark.skipif(not ROOT, reason="making a device node needs root")
def test_a_null_device_stays_a_device(tmp_path):
    null = tmp_path / "null"
    os.mknod(null, 0o666 | stat.S_IFCHR, os.makedev(1, 3))  # what /dev/null is, in our directory
    for args in (["analyze", FIVEBAR, "-o", str(null)], ["sweep", FIVEBAR, "--vary", "j1=0.5:0.6:3", "-o", str(null)]):
        out = CliRunner().invoke(app, args)
        assert out.exit_code == 0, out.output
        assert stat.S_ISCHR(null.stat().st_mode)
    assert leftovers(tmp_path) == []


@pytest.mark.skipif(not ROOT, reason="making a device node needs root")
def test_a_full_device_is_a_write_error(tmp_path):
    full = tmp_path / "full"
    os.mknod(full, 0o666 | stat.S_IFCHR, os.makedev(1, 7))  # what /dev/full is: every write fails
    out = CliRunner().invoke(app, ["analyze", FIVEBAR, "-o", str(full)])
    assert out.exit_code == 1
    assert "cannot write the output: No space left on device" in out.output
    assert stat.S_ISCHR(full.stat().st_mode)


def test_dash_is_standard_output():
    out = CliRunner().invoke(app, ["analyze", FIVEBAR, "-f", "json", "-o", "-"])
    assert out.exit_code == 0 and out.stdout.startswith("{")


def test_a_link_to_a_pipe_is_written_through(tmp_path):
    """``-o`` naming a pipe through a symbolic link (as a name for standard output does when it
    is a pipe: the rename used to go to the link's ``pipe:[...]`` target and fail). The pipe is a
    FIFO of the test's own directory; nothing outside it is named."""
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    link = tmp_path / "stdout"
    link.symlink_to(fifo)
    t, got = read_fifo(fifo)
    out = CliRunner().invoke(app, ["analyze", FIVEBAR, "-f", "json", "-o", str(link)])
    t.join(10)
    assert out.exit_code == 0, out.output
    assert got and got[0].startswith(b"{") and b'"fivebar-a"' in got[0]
    assert link.is_symlink() and stat.S_ISFIFO(fifo.stat().st_mode) and leftovers(tmp_path) == []


def test_at_exit_the_temporary_files_of_this_process_go_in_every_folder_it_wrote_to(tmp_path):
    """A stop signal can come after mkstemp made the file and before the writer noted it: the
    folder was noted first, so at exit every temporary file of this process there is removed,
    and another process's is left alone."""
    from manipcli import output

    mine = tmp_path / f"{output.TEMP_PREFIX}{os.getpid()}-abc"
    theirs = tmp_path / f"{output.TEMP_PREFIX}{os.getpid() + 1}-abc"
    kept = tmp_path / "out.csv"
    for p in (mine, theirs, kept):
        p.write_text("x")
    output._LIVE_DIRS[str(tmp_path)] = os.getpid()
    output._remove_live()
    assert not mine.exists() and theirs.exists() and kept.exists()
    assert str(tmp_path) not in output._LIVE_DIRS
