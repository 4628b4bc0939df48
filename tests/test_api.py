"""The Python API: what it accepts, moving a mechanism (``at``), sweeping it into arrays, and the
examples of its docstrings."""

from __future__ import annotations

import csv
import doctest
import io
import math
import subprocess
import sys

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose
from typer.testing import CliRunner

import manipcli
from manipcli.analysis import INDEX_NAMES
from manipcli.cli import app
from manipcli.errors import AnalysisError, InputError
from manipcli.model import Mechanism

from conftest import ROOT, SPECS

FIVEBAR = SPECS / "fivebar_a.yaml"


@pytest.fixture(scope="module")
def fivebar():
    return manipcli.load(FIVEBAR)


# --- the examples of the docstrings ---------------------------------------------------------------


@pytest.mark.parametrize("module", ["manipcli.api", "manipcli.sweep"])
def test_the_docstring_examples_run(module, monkeypatch):
    """Every example of the API's docstrings (and of ``manipcli.sweep.summaries``) gives what it
    shows, run from the repository's root as the examples' paths assume."""
    import importlib

    monkeypatch.chdir(ROOT)
    mod = importlib.import_module(module)
    out = io.StringIO()
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    for test in doctest.DocTestFinder().find(mod, module):
        runner.run(test, out=out.write)
    result = runner.summarize(verbose=False)
    assert result.attempted > 0
    assert result.failed == 0, out.getvalue()


# --- what the API accepts ---------------------------------------------------------------------------


def test_analyze_accepts_a_mechanism_model():
    """A :class:`Mechanism` built in Python is analysed as the file it came from."""
    data = yaml.safe_load(FIVEBAR.read_text())
    mech = Mechanism(**data)
    ref = manipcli.analyze(FIVEBAR)
    got = manipcli.analyze(mech)
    assert got.mobility == ref.mobility and got.file == "<Mechanism>"
    for name in INDEX_NAMES:
        assert np.array_equal(got[name].eigenvalues, ref[name].eigenvalues)
    assert np.array_equal(manipcli.matrices(mech).G, manipcli.matrices(FIVEBAR).G)
    assert manipcli.Mechanism is Mechanism


def test_a_mechanism_model_gets_the_files_checks():
    """Pydantic alone does not see across keys (a contact naming a limb that does not exist):
    the file's checks run on a model too, and say where."""
    data = yaml.safe_load(FIVEBAR.read_text())
    data["contacts"][0]["limb"] = "Z"
    with pytest.raises(InputError) as err:
        manipcli.analyze(Mechanism(**data))
    assert "<Mechanism>" in str(err.value) and "contacts[0].limb" in str(err.value)


def test_what_is_not_a_mechanism_is_refused():
    with pytest.raises(TypeError, match="a file path, a dict, a manipcli.Mechanism"):
        manipcli.analyze(42)  # type: ignore[arg-type]


def test_load_gives_a_configuration(fivebar):
    from manipcli.loader import Loaded, load_file

    assert isinstance(fivebar, manipcli.Configuration) and isinstance(fivebar, Loaded)
    assert isinstance(manipcli.load(load_file(str(FIVEBAR))), manipcli.Configuration)
    assert isinstance(manipcli.load_text(FIVEBAR.read_text()), manipcli.Configuration)
    assert fivebar.joint_values == {"j1": 0.587204, "j2": -0.444875, "j5": 2.399493, "j4": -2.506863, "j3": 3.391292}


def test_dir_lists_the_public_names_only():
    names = dir(manipcli)
    for private in ("Any", "TYPE_CHECKING", "annotations", "_HOME", "_typing"):
        assert private not in names
    for name in manipcli.__all__:
        assert name in names and getattr(manipcli, name) is not None
    assert callable(manipcli.sweep_grid) and "sweep_grid" in names


def test_the_sweep_function_and_the_sweep_module_live_side_by_side():
    """``manipcli.sweep`` stays the module of ``manip sweep`` (and every import of it works), the
    function is ``manipcli.sweep_grid``, in whichever order they are first used."""
    code = (
        "import types, manipcli\n"
        "import manipcli.sweep\n"
        "from manipcli.sweep import Sweep, Vary, summaries\n"
        "from manipcli.cli import app\n"
        "assert isinstance(manipcli.sweep, types.ModuleType)\n"
        "assert callable(manipcli.sweep_grid) and manipcli.sweep_grid.__module__ == 'manipcli.api'\n"
        "import manipcli.sweep as module\n"
        "assert module.Sweep is Sweep\n"
    )
    for first in ("", "manipcli.sweep_grid\n"):
        run = subprocess.run([sys.executable, "-c", "import manipcli\n" + first + code], capture_output=True, text=True)
        assert run.returncode == 0, run.stderr


# --- at(): the same mechanism at new joint values ----------------------------------------------------


def _tip_frames(conf) -> list[np.ndarray]:
    """``T_world_tip`` of each limb's last link."""
    return [links[-1] for links in conf.kinematics.link_frames]


def test_at_closes_the_chains_and_carries_the_object(fivebar):
    """The five-bar at new actuated angles: the joints named are held, and both limbs' last
    links (each welded to the object) have moved by one and the same rigid motion, which also
    carries the reference point."""
    for q1, q5 in [(0.7, 2.3), (0.4, 2.5), (0.587204, 2.1)]:
        moved = fivebar.at({"j1": q1, "j5": q5})
        assert moved.joint_values["j1"] == q1 and moved.joint_values["j5"] == q5
        (A0, B0), (A1, B1) = _tip_frames(fivebar), _tip_frames(moved)
        motion_A, motion_B = A1 @ np.linalg.inv(A0), B1 @ np.linalg.inv(B0)
        assert_allclose(motion_A, motion_B, atol=1e-12)
        p0 = np.append(fivebar.kinematics.object_point, 1.0)
        assert_allclose(moved.kinematics.object_point, (motion_A @ p0)[:3], atol=1e-12)
        assert moved.mechanism.object.position == moved.kinematics.object_point.tolist()  # 3 numbers, as in the file


def test_at_gives_the_numbers_of_the_sweep(fivebar):
    """``analyze(m.at(q))`` is the sweep's row at ``q``: the same closed joints and reference
    point, eigenvalues and statistics."""
    s = manipcli.sweep_grid(fivebar, {"j1": (0.4, 0.8, 3), "j5": (2.3, 2.5, 3)})
    assert s.ok.all()
    for a, q1 in enumerate(s.values[0]):
        for b, q5 in enumerate(s.values[1]):
            moved = fivebar.at({"j1": float(q1), "j5": float(q5)})
            assert_allclose(list(moved.joint_values.values()), s.q[a, b], rtol=0, atol=1e-10)
            assert_allclose(moved.kinematics.object_point[:2], s.object[a, b], rtol=0, atol=1e-10)
            r = manipcli.analyze(moved)
            for name in INDEX_NAMES:
                lam = r[name].eigenvalues
                assert_allclose(s[name].eigenvalues[a, b, : len(lam)], lam, rtol=1e-9)
                assert s[name].infinite[a, b] == r[name].infinite
                from manipcli.sweep import SUMMARY, summaries

                stats = summaries(lam, r[name].zero, r[name].infinite)
                for key in SUMMARY:
                    assert_allclose(getattr(s[name], key)[a, b], stats[key], rtol=1e-9)


def test_at_with_every_joint_places_the_object_only(fivebar):
    moved = fivebar.at({"j1": 0.7, "j5": 2.3})
    again = fivebar.at(list(moved.joint_values.values()))
    assert again.joint_values == moved.joint_values
    assert_allclose(again.kinematics.object_point, moved.kinematics.object_point, atol=1e-12)
    assert fivebar.at(np.array(list(moved.joint_values.values()))).joint_values == moved.joint_values
    wrong = list(moved.joint_values.values())
    wrong[4] += 0.1  # j3 off: the chain cannot close
    with pytest.raises(AnalysisError, match="do not close the chains"):
        fivebar.at(wrong)


def test_at_continues_from_where_it_is(fivebar):
    """A moved mechanism moves on from its own configuration: there and back, the file's numbers."""
    far = fivebar.at({"j1": 0.4, "j5": 2.5}).at({"j1": 0.7, "j5": 2.3})
    direct = fivebar.at({"j1": 0.7, "j5": 2.3})
    assert_allclose(list(far.joint_values.values()), list(direct.joint_values.values()), atol=1e-10)
    back = far.at({"j1": 0.587204, "j5": 2.399493})
    assert_allclose(list(back.joint_values.values()), list(fivebar.joint_values.values()), atol=1e-9)
    ref, got = manipcli.analyze(fivebar), manipcli.analyze(back)
    for name in INDEX_NAMES:
        assert_allclose(got[name].eigenvalues, ref[name].eigenvalues, rtol=1e-8)


def test_at_in_degrees_against_the_slider_cranks_closed_form():
    """specs/slider_crank.yaml (degrees): the wrist pin at the end of the rod slides along the
    rail, the line y = e through its place in the file, so at crank angle theta it is at
    x = r cos(theta) + sqrt(rod^2 - (r sin(theta) - e)^2), the reference point a fixed distance
    from it along the rail, and the kinematic eigenvalue is (dx/dtheta)^2 per (rad/s)^2. The
    crank's value is kept as given, and the rail, given in the world on the ground, stays."""
    m = manipcli.load(SPECS / "slider_crank.yaml")
    r, rod = 0.1, 0.3  # the DH lengths a of the crank and the rod
    end = m.kinematics.link_frames[0][2][:3, 3]  # the rod's end, the wrist pin, in the file
    e, offset = end[1], m.kinematics.object_point[0] - end[0]  # about 1e-7: the file's rounding
    for theta in (20.0, 80.0, 130.0):
        moved = m.at({"crank": theta})
        t = math.radians(theta)
        root = math.sqrt(rod**2 - (r * math.sin(t) - e) ** 2)
        x = r * math.cos(t) + root
        dx = -r * math.sin(t) - (r * math.sin(t) - e) * r * math.cos(t) / root
        assert moved.joint_values["crank"] == theta and moved.mechanism.limbs[0].joints[0].theta == theta
        assert_allclose(moved.kinematics.object_point[:2], [x + offset, m.kinematics.object_point[1]], rtol=0, atol=1e-12)
        assert_allclose(manipcli.analyze(moved)["kinematic"].eigenvalues, [dx**2], rtol=1e-9)
        assert moved.mechanism.contacts[1].position == m.mechanism.contacts[1].position


def test_at_carries_the_contact_data_given_in_the_world():
    """The slider-crank's wrist pin given in the world (on the rod, a moving link): the moved
    model places it with the rod, so that model analysed anew, as a file at the new
    configuration, gives the numbers of the moved mechanism (the pin left where the file had it
    would sit elsewhere on the rod: another mechanism, another eigenvalue)."""
    data = yaml.safe_load((SPECS / "slider_crank.yaml").read_text())
    rod_end = manipcli.load(data).kinematics.link_frames[0][2]
    data["contacts"][0] |= {"frame": "world", "position": rod_end[:2, 3].tolist()}
    m = manipcli.load(data)
    for theta in (20.0, 80.0):
        moved = m.at({"crank": theta})
        assert_allclose(moved.mechanism.contacts[0].position, moved.kinematics.link_frames[0][2][:2, 3], atol=1e-12)
        again, direct = manipcli.analyze(moved.mechanism), manipcli.analyze(moved)
        assert again.mobility == direct.mobility
        for name in INDEX_NAMES:
            assert_allclose(again[name].eigenvalues, direct[name].eigenvalues, rtol=1e-9)


@pytest.mark.parametrize(
    ("q", "error", "message"),
    [
        ({"jx": 0.1}, AnalysisError, "no joint named 'jx'"),
        ({"j1": 0.6, "j5": 2.3, "j2": -0.4}, AnalysisError, "degree"),
        ({"j1": 0.587204, "j5": -0.6}, AnalysisError, "cannot be moved to j1 = 0.587204, j5 = -0.6"),
        ({"j1": float("nan")}, ValueError, "finite"),
        ({"j1": "0.5"}, TypeError, "must be a number"),
        ([0.1, 0.2], ValueError, "one per joint"),
        ([0.0, 0.0, 0.0, 0.0, float("inf")], ValueError, "finite"),
        ("j1=0.5", TypeError, "mapping"),
    ],
)
def test_at_refuses_what_it_cannot_do(fivebar, q, error, message):
    with pytest.raises(error, match=message):
        fivebar.at(q)


def test_at_closes_point_contacts_as_sticking():
    # once refused: the point contacts are closed as sticking, each fingertip kept on its face
    # of the box (the face's normal carried by the box, tests/test_grasp_sweep.py)
    m = manipcli.load(SPECS / "two_finger_frictionless.yaml")
    moved = m.at({"l1": 77.0}, solve=["r1"])
    assert moved.joint_values["l1"] == 77.0 and moved.joint_values["l2"] == -45.0
    n_left, n_right = (moved.poses.contact(c).z for c in ("cL", "cR"))
    assert np.allclose(n_left, -n_right, atol=1e-12)  # the faces stay parallel: one box


# --- sweep_grid(): a sweep as arrays --------------------------------------------------------------


def _csv_rows(path, vary: list[str]) -> list[dict[str, str]]:
    out = CliRunner().invoke(app, ["sweep", str(path)] + [a for v in vary for a in ("--vary", v)])
    assert out.exit_code == 0, out.output
    return list(csv.DictReader(io.StringIO(out.stdout)))


def _number(cell: str) -> float:
    return float(cell) if cell else math.nan


@pytest.mark.parametrize(
    "vary",
    [
        ["j1=0.3:0.9:4", "j5=2.1:2.7:3"],  # one point on another assembly mode
        ["j1=0.587204:0.587204:1", "j5=2.4:-0.6:6"],  # the chain opens: unreachable points
    ],
)
def test_sweep_grid_holds_the_rows_of_manip_sweep(vary):
    """Every array against the CSV of the same sweep: NaN for an empty cell, ``inf`` for inf."""
    s = manipcli.sweep_grid(FIVEBAR, vary)
    rows = _csv_rows(FIVEBAR, vary)
    assert len(rows) == s.status.size and s.shape == tuple(int(v.rsplit(":", 1)[1]) for v in vary)
    assert (~s.ok).any() and s.ok.any()
    flat = np.arange(s.status.size).reshape(s.shape)
    for idx in np.ndindex(*s.shape):
        row = rows[int(flat[idx])]
        assert row["status"] == s.status[idx]
        assert_allclose(s.q[idx], [_number(row[j]) for j in s.joints], rtol=1e-15)
        assert_allclose(s.object[idx], [_number(row[f"object.{a}"]) for a in "xy"], rtol=1e-15)
        assert_allclose(s.residual[idx], _number(row["residual"]), rtol=1e-15)
        assert_allclose(s.margin[idx], _number(row["margin"]), rtol=1e-15)
        for key, v in s.mobility.items():
            assert_allclose(v[idx], _number(row[f"mobility.{key}"]))
        for key, v in s.statics.items():
            assert_allclose(v[idx], _number(row[f"statics.{key}"]))
        for name in INDEX_NAMES:
            ix = s[name]
            for key in ("min", "max", "isotropy", "volume", "zero", "infinite"):
                assert_allclose(getattr(ix, key)[idx], _number(row[f"{name}.{key}"]), rtol=1e-15)
            lam = [float(x) for x in row[f"{name}.eigenvalues"].split(";") if x]
            got = ix.eigenvalues[idx]
            assert_allclose(got[: len(lam)], lam, rtol=1e-15) and np.isnan(got[len(lam) :]).all()
    # the varied joints keep their grid values at every point, closed or not
    for axis, name in enumerate(s.varied):
        grid = np.meshgrid(*s.values, indexing="ij")[axis]
        assert_allclose(s.q[..., s.joints.index(name)], grid, rtol=0, atol=0)


def test_sweep_grid_pads_eigenvalues_where_an_index_loses_a_dimension():
    """The five-bar at its serial singularity and past it: the kinematic index has one
    eigenvalue there and two beyond; the arrays pad the missing one with NaN, ``dimension``
    counts them, and the statistics count the lost direction as the zero it went to (the
    isotropy is 0 there, as next to it: it read 1.0, the smaller ellipsoid's)."""
    s = manipcli.sweep_grid(SPECS / "fivebar_a_serial_singularity.yaml", {"j1": (0.587204, 0.587204, 1), "j5": (0.694395, 0.894395, 3)})
    ix = s["kinematic"]
    assert s.ok.all() and ix.eigenvalues.shape == (1, 3, 2)
    assert np.isnan(ix.eigenvalues[0, 0, 1]) and not np.isnan(ix.eigenvalues[0, 1:]).any()
    assert ix.dimension.tolist() == [[1.0, 2.0, 2.0]]
    assert ix.isotropy[0, 0] == 0.0 and ix.volume[0, 0] == 0.0 and ix.min[0, 0] == 0.0 and 0 < ix.isotropy[0, 1] < 0.05
    assert ix.max[0, 0] == ix.eigenvalues[0, 0, 0] and ix.zero[0, 0] == 0  # the analysis's own eigenvalue
    assert s.mobility["actuated_passive_coordinated"].tolist() == [[1.0, 0.0, 0.0]]
    assert s["kinematic_active"].volume[0, 0] == 0.0  # its zero eigenvalue


def test_sweep_grid_starts_from_a_moved_mechanism(fivebar):
    moved = fivebar.at({"j1": 0.7, "j5": 2.3})
    s = manipcli.sweep_grid(moved, {"j1": (0.7, 0.7, 1), "j5": (2.3, 2.3, 1)})
    assert s.ok.all()
    assert_allclose(s.q[0, 0], list(moved.joint_values.values()), atol=1e-12)


@pytest.mark.parametrize(
    ("vary", "error", "message"),
    [
        ({}, ValueError, "at least one"),
        ({"j1": (0.1, 0.5)}, ValueError, "start, stop, n"),
        ({"j1": (0.1, 0.5, 0)}, ValueError, "n is 0"),
        ({"j1": (0.1, 0.5, 2.5)}, ValueError, "whole number"),
        ({"j1": (0.1, float("inf"), 3)}, ValueError, "finite"),
        ({"j1": (0.1, 0.5, 1001), "j5": (2.0, 2.5, 1000)}, ValueError, "1,001,000 points"),
        (["j1=0.1:0.5"], ValueError, "JOINT=START:STOP:N"),
        ([("j1", 0.1, 0.5, 3)], TypeError, "strings"),
        ({"jx": (0.1, 0.5, 3)}, AnalysisError, "no joint named"),
    ],
)
def test_sweep_grid_checks_its_grid(vary, error, message):
    with pytest.raises(error, match=message):
        manipcli.sweep_grid(FIVEBAR, vary)
