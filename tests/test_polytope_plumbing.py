"""The capacity polytopes around the analysis: asked for, never at its cost, stopped at once.

A polytope that fails (qhull's error on a degenerate one, a refusal of its work, anything) is
``{"not_computed": reason}`` with a warning, and the rest of the result and the exit code stand;
Ctrl-C and SIGTERM stop polytope work at once, with the documented exit code and no output
file; a long polytope on a terminal shows its progress. (The polytopes themselves:
tests/test_polytope.py; their JSON and lines: tests/test_polytope_output.py.)
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

import manipcli
import manipcli.polytope
from manipcli.cli import app
from manipcli.errors import AnalysisError
from manipcli.render import render_tables

from conftest import ROOT, SPECS

pytest.importorskip("scipy")

FIVEBAR = SPECS / "fivebar_a_limits.yaml"
QHULL_DUMP = "QH6271 qhull error (qh_check_maxout): large increase in qh.max_outside during post-processing\n" * 90
REFUSAL = "the work estimate, 2^48 corners of the box of limits, exceeds the limit of 2^22"
#: PolytopeNotComputed where the polytopes define it, else the error it derives from
REFUSED = getattr(manipcli.polytope, "PolytopeNotComputed", AnalysisError)


def _failing(monkeypatch) -> None:
    """The velocity polytope raises qhull's own error (with its dump), the force polytope is
    refused."""
    from scipy.spatial import QhullError

    def degenerate(*args, **kwargs):
        raise QhullError(QHULL_DUMP)

    def refused(*args, **kwargs):
        raise REFUSED(REFUSAL)

    monkeypatch.setattr(manipcli.polytope, "velocity_polytope", degenerate)
    monkeypatch.setattr(manipcli.polytope, "force_polytope", refused)


def test_a_failed_and_a_refused_polytope_leave_the_rest_of_the_result(monkeypatch, tmp_path):
    """``manip analyze --polytopes``: exit 0, the JSON of the analysis as without polytopes,
    each polytope's key ``{"not_computed": reason}`` in one line of words, the reasons as
    warnings on standard error and in ``warnings``; no qhull message, no "bug"; the table
    says the same, and ``-o`` writes the file."""
    plain = json.loads(CliRunner().invoke(app, ["analyze", str(FIVEBAR), "-f", "json"]).stdout)
    _failing(monkeypatch)
    out = CliRunner().invoke(app, ["analyze", str(FIVEBAR), "--polytopes", "-f", "json"])
    assert out.exit_code == 0, out.output
    data = json.loads(out.stdout)
    qhull = "the convex hull of its vertices failed (qhull refused the degenerate input)"
    assert data["velocity_polytope"] == {"not_computed": qhull}
    assert data["force_polytope"] == {"not_computed": REFUSAL}
    said = [f"velocity_polytope: not computed: {qhull}", f"force_polytope: not computed: {REFUSAL}"]
    assert data["warnings"] == said
    rest = {k: v for k, v in data.items() if k not in ("velocity_polytope", "force_polytope", "warnings")}
    assert rest == {k: v for k, v in plain.items() if k != "warnings"} and plain["warnings"] == []
    assert out.stderr.splitlines() == [f"{FIVEBAR}: warning: {w}" for w in said]
    assert "QH" not in out.output and "bug" not in out.output and "Traceback" not in out.output
    table = CliRunner().invoke(app, ["analyze", str(FIVEBAR), "--polytopes"])
    assert table.exit_code == 0 and "kinematic" in table.stdout
    words = " ".join(table.stdout.split())
    assert f"velocity polytope: not computed: {qhull}" in words and f"force polytope: not computed: {REFUSAL}" in words
    target = tmp_path / "out.json"
    assert CliRunner().invoke(app, ["analyze", str(FIVEBAR), "--polytopes", "-f", "json", "-o", str(target)]).exit_code == 0
    assert json.loads(target.read_text()) == data


def test_any_exception_of_a_polytope_is_caught_and_an_interruption_is_not(monkeypatch):
    """In the library: a ``MemoryError`` or a bug's ``ValueError`` in a polytope is a reason,
    the analysis stands; ``KeyboardInterrupt`` goes through (the run stops)."""
    for exc, reason in [
        (MemoryError(), "its computation ran out of memory"),
        (ValueError("array must not contain infs or NaNs"), "its computation failed (ValueError: array must not contain infs or NaNs)"),
    ]:
        def raising(*args, exc=exc, **kwargs):
            raise exc

        monkeypatch.setattr(manipcli.polytope, "velocity_polytope", raising)
        r = manipcli.analyze(FIVEBAR, polytopes=True)
        assert r.to_dict()["velocity_polytope"] == {"not_computed": reason}
        assert "vertices" in r.to_dict()["force_polytope"] and r["kinematic"].eigenvalues.size == 2

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(manipcli.polytope, "velocity_polytope", interrupted)
    with pytest.raises(KeyboardInterrupt):
        manipcli.analyze(FIVEBAR, polytopes=True).to_dict()


def test_plot_skips_a_polytope_not_computed_and_says_why(monkeypatch, tmp_path):
    pytest.importorskip("matplotlib")
    from manipcli.picture import plot_mechanisms

    _failing(monkeypatch)
    fig = plot_mechanisms([manipcli.analyze(FIVEBAR, polytopes=True)], polytope=True)
    (ax,) = fig.axes
    assert not [a for a in ax.get_children() if (a.get_gid() or "").startswith("polytope")]
    text = " ".join(t.get_text() for t in ax.texts)
    assert "velocity polytope: not drawn: the convex hull of its vertices failed" in " ".join(text.split())
    out = CliRunner().invoke(app, ["plot", str(FIVEBAR), "--polytopes", "-o", str(tmp_path / "p.png")])
    assert out.exit_code == 0 and (tmp_path / "p.png").is_file(), out.output
    assert "warning: force_polytope: not computed: " + REFUSAL in out.stderr


def robot(relative: str) -> Path:
    """A URDF of example-robot-data (skips the test when it is absent)."""
    import importlib.metadata

    try:
        share = importlib.metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("the package example-robot-data is not installed")
    path = Path(str(share)) / "example-robot-data" / "robots" / relative
    if not path.is_file():
        pytest.skip(f"example-robot-data has no {relative}")
    return path


def test_two_ur5_in_mirror_symmetric_poses_give_their_analysis(tmp_path):
    """The issue's first case: two UR5s facing each other in mirror-symmetric poses, welded to
    a box. The analysis is printed and the exit code is 0; each polytope is computed or says
    in words why not, never with qhull's message."""
    pytest.importorskip("yourdfpy")
    ur5 = robot("ur_description/urdf/ur5_robot.urdf")
    q = {"shoulder_lift_joint": -1.2, "elbow_joint": 1.5, "wrist_1_joint": -1.87, "wrist_2_joint": -1.5707963267948966}
    mech = {
        "name": "dual-ur5-mirror", "object": {"position": [0, 0, 0.4]},
        "limbs": [
            {"name": side, "base": {"position": [0, y, 0], "rpy": [0, 0, yaw]},
             "urdf": {"file": str(ur5), "base_link": "base_link", "tip_link": "tool0", "prefix": f"{side[0]}_"}, "q": q}
            for side, y, yaw in (("left", 0.7, -1.5707963267948966), ("right", -0.7, 1.5707963267948966))
        ],
        "contacts": [{"name": f"c{s}", "limb": s, "link": "tool0", "type": "complete"} for s in ("left", "right")],
    }
    import yaml

    path = tmp_path / "dual_ur5.yaml"
    path.write_text(yaml.safe_dump(mech), encoding="utf-8")
    out = subprocess.run([sys.executable, "-m", "manipcli", "analyze", str(path), "--polytopes", "-f", "json"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["mobility"]["dof"] == 6 and data["sizes"]["q_a"] == 12
    for name in ("velocity_polytope", "force_polytope"):
        poly = data[name]
        assert "vertices" in poly or (set(poly) == {"not_computed"} and poly["not_computed"]), poly
    assert "QH" not in out.stdout + out.stderr and "bug" not in out.stderr and "Traceback" not in out.stderr


# --- stop and progress -------------------------------------------------------------------------

#: A run of ``manip`` whose velocity polytope is a long computation: the hull of 600,000 random
#: points in 6 dimensions (some 8 s each on a laptop core, in qhull's C code, which lets go of
#: the interpreter), again and again, reporting its progress; it marks the file MARK when it
#: starts. Ctrl-C acts as in a terminal (SIGINT is not ignored).
SLOW = """
import pathlib, signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)
import numpy as np
import manipcli.polytope

def slow(asm, lo, hi, *, tol=1e-9, progress=None, **kwargs):
    from scipy.spatial import ConvexHull
    X = np.random.default_rng(0).normal(size=(600_000, 6))
    pathlib.Path(sys.argv[1]).write_text("started")
    for k in range(100):
        if progress is not None:
            progress(k, 100)
        ConvexHull(X)
    raise AssertionError("not stopped")

manipcli.polytope.velocity_polytope = slow
from manipcli.cli import main
main(sys.argv[2:])
"""


def _run_slow(tmp_path: Path, args: list[str], **popen) -> tuple[subprocess.Popen, Path]:
    mark = tmp_path / "started"
    proc = subprocess.Popen([sys.executable, "-c", SLOW, str(mark), *args], cwd=ROOT, **popen)
    deadline = time.monotonic() + 120
    while not mark.exists():
        assert proc.poll() is None, "the run ended before its polytope work"
        assert time.monotonic() < deadline, "the polytope work did not start"
        time.sleep(0.05)
    time.sleep(1.0)  # well inside the first hull
    return proc, mark


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)], ids=["SIGTERM", "SIGINT"])
def test_a_stop_signal_during_polytope_work_stops_the_run_at_once(tmp_path, signum, code):
    """SIGTERM (exit 143) and Ctrl-C (130) in the middle of a long hull: the run ends within a
    few seconds (the hull alone lasts longer), and ``-o`` leaves no file, not even a temporary one."""
    out = tmp_path / "out" / "result.json"
    out.parent.mkdir()
    proc, _ = _run_slow(tmp_path, ["analyze", str(FIVEBAR), "--polytopes", "-f", "json", "-o", str(out)],
                        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        sent = time.monotonic()
        proc.send_signal(signum)
        stdout, stderr = proc.communicate(timeout=60)
        took = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == code, stderr
    assert took < 4.0, f"stopped {took:.1f} s after the signal"
    assert list(out.parent.iterdir()) == [] and stdout == ""
    assert "Traceback" not in stderr and "not stopped" not in stderr


def test_a_long_polytope_on_a_terminal_shows_its_progress_and_nothing_otherwise(tmp_path):
    """Standard error a terminal (a pseudo-terminal here): the bar names the polytope; a pipe:
    nothing but what the run says without polytopes (here nothing)."""
    import pty

    leader, follower = pty.openpty()
    proc, _ = _run_slow(tmp_path, ["analyze", str(FIVEBAR), "--polytopes"], stdout=subprocess.DEVNULL,
                        stderr=follower, env={**os.environ, "COLUMNS": "100", "TERM": "xterm"})
    os.close(follower)
    try:
        seen = b""
        deadline = time.monotonic() + 30
        while b"velocity polytope" not in seen and time.monotonic() < deadline:
            import select

            if select.select([leader], [], [], 0.5)[0]:
                try:
                    seen += os.read(leader, 4096)
                except OSError:
                    break
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=60)
        os.close(leader)
    assert b"velocity polytope" in seen
    piped, _ = _run_slow(tmp_path, ["analyze", str(FIVEBAR), "--polytopes"], stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE)
    piped.send_signal(signal.SIGTERM)
    _, err = piped.communicate(timeout=60)
    assert err.decode() == "manip: stopped by SIGTERM\n"


def test_the_progress_reaches_a_polytope_function_that_takes_it(monkeypatch):
    """``Result.computed_polytopes(progress)`` hands ``progress`` (with the polytope's name) to a
    polytope function that accepts the keyword, and calls one that does not without it."""
    calls = []
    real = manipcli.polytope.velocity_polytope

    def reporting(asm, lo, hi, *, tol=1e-9, progress=None):
        assert progress is not None
        progress(1, 2)
        return real(asm, lo, hi, tol=tol)

    monkeypatch.setattr(manipcli.polytope, "velocity_polytope", reporting)
    r = manipcli.analyze(FIVEBAR, polytopes=True)
    polys = r.computed_polytopes(progress=lambda *a: calls.append(a))
    assert [c for c in calls if c[0] == "velocity_polytope"] == [("velocity_polytope", 1, 2)]
    force = [c for c in calls if c[0] == "force_polytope"]  # the real function reports, up to its total
    assert force and force[-1][1] == force[-1][2] and set(polys) == {"velocity_polytope", "force_polytope"}
    assert r.polytopes is polys and "polytope" in render_tables(r, 80)


def test_the_sweep_of_the_issue_over_two_pandas_goes_to_its_end():
    """The issue's ``manip sweep specs/urdf/dual_panda_box.yaml --vary l_panda_joint1=-0.1:0.1:3
    --polytopes`` stopped at a point whose hull qhull refused: that point (-0.1) and the file's
    (0) give exit 0 and their rows, and at each point each polytope has its measures or the
    row's warnings say why it has none. (The right arm's joints 2-7 are solved, since the
    actuated joints not varied are held.)"""
    pytest.importorskip("yourdfpy")
    out = subprocess.run([sys.executable, "-m", "manipcli", "sweep", str(SPECS / "urdf" / "dual_panda_box.yaml"),
                          "--vary", "l_panda_joint1=-0.1:0:2", "--polytopes", "-f", "jsonl",
                          "--solve", ",".join(f"r_panda_joint{k}" for k in range(2, 8))],
                         capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr
    rows = [json.loads(line) for line in out.stdout.splitlines()]
    assert [r["status"] for r in rows] == ["ok"] * 2
    for r in rows:
        for name in ("velocity_polytope", "force_polytope"):
            said = [w for w in r.get("warnings", []) if w.startswith(f"{name}: not computed: ")]
            assert (r[name]["volume"] is None) == bool(said), (r["point"], name, r[name], said)
    assert "QH" not in out.stdout + out.stderr and "bug" not in out.stderr
