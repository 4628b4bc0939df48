"""What a user meets with a real robot's file: the length unit of URDF limbs, values in `q`,
joint limits, misspelt links, a decimal comma, the help's defaults."""

from __future__ import annotations

import csv
import io
import json
import shutil

import numpy as np
import pytest
from typer.testing import CliRunner

import manipcli
from manipcli.cli import app
from manipcli.errors import InputError

from conftest import SPECS

runner = CliRunner()
FIVEBAR = (SPECS / "fivebar_a.yaml").read_text(encoding="utf-8")
TWO_ARMS = (SPECS / "urdf" / "dual_panda_box.yaml").read_text(encoding="utf-8")


def edit(text: str, old: str, new: str, count: int = 1) -> str:
    assert text.count(old) == count, old
    return text.replace(old, new)


@pytest.fixture
def panda(tmp_path, monkeypatch):
    """A working directory with the Panda's URDF where the two-arm example finds it."""
    pytest.importorskip("yourdfpy", reason="reading URDF files needs yourdfpy (the extra urdf)")
    shutil.copy(SPECS / "urdf" / "panda_arm.urdf", tmp_path / "panda_arm.urdf")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def problems(text: str, file: str = "m.yaml") -> list[str]:
    with pytest.raises(InputError) as err:
        manipcli.load_text(text, file)
    return [p.format() for p in err.value.problems]


def warnings(text: str) -> list[str]:
    from manipcli.loader import format_warning

    return [format_warning(w) for w in manipcli.load_text(text, "m.yaml").warnings]


def line_col(text: str, needle: str, nth: int = 0) -> str:
    """``LINE:COL`` of the ``nth`` occurrence of ``needle`` in ``text`` (1-based)."""
    at = -1
    for _ in range(nth + 1):
        at = text.index(needle, at + 1)
    line = text.count("\n", 0, at) + 1
    return f"{line}:{at - (text.rfind(chr(10), 0, at) + 1) + 1}"


# --- item 3: URDF limbs are in metres ---------------------------------------------------------


def test_a_file_with_urdf_limbs_is_labelled_in_metres_without_saying_so(panda):
    result = manipcli.analyze(manipcli.load_text(TWO_ARMS, "two.yaml"))
    assert result.mechanism.length_unit == "m"
    assert result.to_dict()["length_unit"] == "m"


def test_a_file_with_urdf_limbs_in_another_unit_is_refused_at_the_unit(panda):
    text = edit(TWO_ARMS, "name: dual-panda-box\n", "name: dual-panda-box\nlength_unit: mm\n")
    assert problems(text) == [
        f"m.yaml:{line_col(text, 'mm')}: length_unit: 'mm': limbs read from URDF files (limbs[0]) are in "
        "metres, and so is every length of this file: write `length_unit: m` or leave it out"
    ]
    manipcli.load_text(edit(text, "length_unit: mm", "length_unit: m"))  # metres said: fine


# --- item 5: a value of `q` is located in `q` ---------------------------------------------------


def test_a_degree_value_in_q_is_warned_of_at_that_value(panda):
    text = edit(TWO_ARMS, "panda_joint4: -2.2", "panda_joint4: -126", count=2)
    assert warnings(text) == [
        f"m.yaml:{line_col(text, '-126', k)}: limbs[{k}].q.panda_joint4: warning: -126 rad is more than a "
        "full turn (2π): if the angles of this file are in degrees, write `angle_unit: deg`"
        for k in (0, 1)
    ]


# --- item 6: position limits ----------------------------------------------------------------


def test_a_joint_value_outside_its_urdf_position_limit_is_warned_of_in_q(panda):
    text = edit(TWO_ARMS, "{panda_joint2: -0.3,", "{panda_joint1: 4.0, panda_joint2: -0.3,", count=2)
    said = warnings(text)
    assert said[0] == (
        f"m.yaml:{line_col(text, '4.0')}: limbs[0].q.panda_joint1: warning: 4 rad is outside the joint's "
        "position_limit [-2.8973, 2.8973]: a configuration the joint cannot take (the analysis is done there "
        "all the same)"
    )
    assert len(said) == 2 and said[1].startswith(f"m.yaml:{line_col(text, '4.0', 1)}: limbs[1].q.panda_joint1:")
    out = runner.invoke(app, ["analyze", "-", "--format", "json"], input=text)
    assert out.exit_code == 0
    assert any("outside the joint's position_limit" in w for w in json.loads(out.stdout)["warnings"])


def test_a_urdf_joint_left_at_zero_outside_its_limit_is_warned_of_at_the_urdf_key(panda):
    text = edit(TWO_ARMS, "panda_joint4: -2.2, ", "", count=2)  # the Panda's joint 4 lies in [-3.0718, -0.0698]
    said = warnings(text)
    assert len(said) == 2
    assert said[0].startswith(f"m.yaml:{line_col(text, '{file')}: limbs[0].urdf: warning: joint 'l_panda_joint4'.theta")
    assert "0 rad is outside the joint's position_limit [-3.0718, -0.0698]" in said[0]


def test_a_hand_written_position_limit_is_checked_in_the_file_s_units():
    text = edit(FIVEBAR, "theta: 0.587204, a: 1.092033}", "theta: 0.587204, a: 1.092033, position_limit: [0.6, 0.8]}")
    assert warnings(text) == [
        f"m.yaml:{line_col(text, '0.587204')}: limbs[0].joints[0].theta: warning: 0.587204 rad is outside the "
        "joint's position_limit [0.6, 0.8]: a configuration the joint cannot take (the analysis is done there "
        "all the same)"
    ]
    deg = edit(text, "position_limit: [0.6, 0.8]", "position_limit: [30, 40]")
    deg = edit(deg, "angle_unit: rad", "angle_unit: deg")
    assert len(warnings(deg)) == 1  # 0.587204 deg is not in [30, 40] deg
    assert warnings(edit(text, "[0.6, 0.8]", "[0.5, 0.8]")) == []


def test_a_sweep_marks_the_points_beyond_a_position_limit_and_keeps_their_numbers(tmp_path):
    limited = edit(FIVEBAR, "theta: 0.587204, a: 1.092033}", "theta: 0.587204, a: 1.092033, position_limit: [0.4, 0.8]}")
    (tmp_path / "l.yaml").write_text(limited, encoding="utf-8")
    (tmp_path / "f.yaml").write_text(FIVEBAR, encoding="utf-8")
    vary = ["--vary", "j1=0.3:0.9:7"]
    rows = {}
    for name in ("l", "f"):
        out = runner.invoke(app, ["sweep", str(tmp_path / f"{name}.yaml"), *vary])
        assert out.exit_code == 0, out.output
        rows[name] = list(csv.DictReader(io.StringIO(out.stdout)))
    assert [r["status"] for r in rows["l"]] == ["beyond_limits", "ok", "ok", "ok", "ok", "ok", "beyond_limits"]
    assert [r["status"] for r in rows["f"]] == ["ok"] * 7
    for a, b in zip(rows["l"], rows["f"], strict=True):  # every number as without the limit
        assert {k: v for k, v in a.items() if k != "status"} == {k: v for k, v in b.items() if k != "status"}
    jsonl = runner.invoke(app, ["sweep", str(tmp_path / "l.yaml"), *vary, "-f", "jsonl"]).stdout.splitlines()
    assert [json.loads(line)["status"] for line in jsonl][:2] == ["beyond_limits", "ok"]
    s = manipcli.sweep_grid(str(tmp_path / "l.yaml"), {"j1": (0.3, 0.9, 7)})
    assert s.status.tolist() == [r["status"] for r in rows["l"]]
    assert s.ok.all() and np.isfinite(s["kinematic"].isotropy).all()


# --- item 15: actuator limits on a passive joint ---------------------------------------------


def test_an_actuator_limit_on_a_passive_joint_is_warned_of_at_the_limit():
    text = edit(FIVEBAR, "actuated: false, theta: -0.444875, a: 0}", "actuated: false, theta: -0.444875, a: 0, torque_limit: 2}")
    assert warnings(text) == [
        f"m.yaml:{line_col(text, '2}')}: limbs[0].joints[1].torque_limit: warning: a passive joint (actuated: "
        "false) has no actuator, and its torque_limit is not used (only actuated joints' limits bound the "
        "polytopes): if the joint is driven, write `actuated: true`"
    ]


def test_the_urdf_s_limits_of_joints_named_passive_are_not_warned_of(panda):
    text = edit(TWO_ARMS, "prefix: l_}", "prefix: l_}\n    passive: [panda_joint7]")
    assert warnings(text) == []


# --- item 16: a misspelt link, a prefix used twice ----------------------------------------------


def test_a_misspelt_tip_link_gets_a_guess_and_every_link(panda):
    text = edit(TWO_ARMS, "tip_link: panda_hand, prefix: l_", "tip_link: panda_hnd, prefix: l_")
    (said,) = problems(text)
    assert said.endswith(
        "link 'panda_hnd' is not in the file; did you mean 'panda_hand'? (links: panda_link0, panda_link1, "
        "panda_link2, panda_link3, panda_link4, panda_link5, panda_link6, panda_link7, panda_link8, panda_hand, "
        "panda_leftfinger, panda_rightfinger)"
    )


def test_a_prefix_used_twice_is_one_problem(panda):
    text = edit(TWO_ARMS, "prefix: r_", "prefix: l_")
    (said,) = problems(text)
    assert said.startswith(f"m.yaml:{line_col(text, '{file', 1)}: limbs[1].urdf: joint 'l_panda_joint1'.name")
    assert "8 more of its joint names are used already too" in said and "need a `urdf.prefix` each" in said


# --- item 17: a decimal comma, the default of --dpi ---------------------------------------------


def test_a_decimal_comma_is_said_to_be_one():
    flow = edit(FIVEBAR, "a: 1.092033}", "a: 1,092033}")
    assert problems(flow) == [
        f"m.yaml:{line_col(flow, '092033')}: limbs[0].joints[0].092033: YAML read `a: 1,092033` as the number 1 "
        "and a key '092033': a decimal comma? write 1.092033 (YAML numbers take a decimal point)"
    ]
    block = edit(FIVEBAR, "{name: j5, type: revolute, actuated: true, theta: 2.399493, a: 1.362410}",
                 "name: j5\n        type: revolute\n        actuated: true\n        theta: 2.399493\n        a: 1,362410")
    block = edit(block, "      - name: j5", "      - name: j5")
    (said,) = problems(block)
    assert said.endswith("must be a number, got the text '1,362410': a decimal comma? write 1.362410 (YAML numbers take a decimal point)")


def test_a_key_of_digits_after_a_text_value_is_still_an_unknown_key():
    text = edit(FIVEBAR, "a: 1.092033}", "a: 1.092033, 7: 1}")
    (said,) = problems(text)
    assert "unknown key '7'" in said


@pytest.mark.parametrize("command", ["plot", "plot-sweep"])
def test_the_default_dpi_reads_as_a_whole_number(command):
    out = runner.invoke(app, [command, "--help"], env={"COLUMNS": "200"})
    assert "(default: 150)" in out.stdout and "150.0" not in out.stdout


# --- item 14: short reprs -------------------------------------------------------------------------


def test_a_configuration_and_a_result_have_a_one_line_repr():
    m = manipcli.load(str(SPECS / "fivebar_a.yaml"))
    assert repr(m) == (
        f"<Configuration 'fivebar-a' from {SPECS / 'fivebar_a.yaml'}: j1=0.587204, j2=-0.444875, j5=2.399493, "
        "j4=-2.506863, j3=3.391292>"
    )
    r = manipcli.analyze(m)
    lam = r["kinematic"].eigenvalues
    assert repr(r) == f"<Result 'fivebar-a' from {SPECS / 'fivebar_a.yaml'}: dof 2, kinematic λ [{lam[0]:.4g}, {lam[1]:.4g}]>"
    assert repr(m.at({"j1": 0.7, "j5": 2.3})).count("\n") == 0
    passive = manipcli.analyze(str(SPECS / "two_finger_frictionless.yaml"))
    assert len(repr(passive)) < 200 and "\n" not in repr(passive)


def test_a_long_configuration_s_repr_shows_eight_joints_and_the_count(panda):
    m = manipcli.load_text(TWO_ARMS, "two.yaml")
    text = repr(m)
    assert text.startswith("<Configuration 'dual-panda-box' from two.yaml: l_panda_joint1=0, l_panda_joint2=-0.3,")
    assert text.endswith("r_panda_joint1=0, ... (14 joints)>") and len(text) < 300


# --- item 13: wide matrices -----------------------------------------------------------------------


def test_a_wide_matrix_is_drawn_in_blocks_of_whole_columns_that_fit(panda):
    (panda / "two.yaml").write_text(TWO_ARMS, encoding="utf-8")
    out = runner.invoke(app, ["matrices", "two.yaml"])
    assert out.exit_code == 0
    lines = out.stdout.splitlines()
    assert max(len(line) for line in lines) <= 120  # conftest's COLUMNS
    data = json.loads(runner.invoke(app, ["matrices", "two.yaml", "-f", "json"]).stdout)
    # J~ (12 x 14): its blocks, read back, give every column once, in order, with its entries
    titles = [k for k, line in enumerate(lines) if line.startswith("J~ (") and "columns" in line]
    assert len(titles) > 1
    cols, entries = [], {}
    for k in titles:
        header = [c.strip() for c in lines[k + 2].strip("┃").split("┃")][1:]
        cols += header
        for row in lines[k + 4 : k + 4 + len(data["J_tilde"]["rows"])]:
            cells = [c.strip() for c in row.strip("│").split("│")]
            for c, v in zip(header, cells[1:], strict=True):
                entries[(cells[0], c)] = v
    assert cols == data["J_tilde"]["cols"]
    assert "columns 1-" in lines[titles[0]] and all(lines[k].endswith(" of 14") for k in titles)
    J = np.array(data["J_tilde"]["data"])
    for i, r in enumerate(data["J_tilde"]["rows"]):
        for j, c in enumerate(cols):
            assert entries[(r, c)] == "0" or abs(float(entries[(r, c)]) - J[i, j]) <= 1e-3 * abs(J[i, j])


def test_a_matrix_that_fits_is_one_table():
    out = runner.invoke(app, ["matrices", str(SPECS / "fivebar_a.yaml")])
    assert out.exit_code == 0 and " of " not in out.stdout.split("0: an entry")[0]  # no "columns 1-4 of 5"


# --- item 12: a sweep over three joints, sliced --------------------------------------------------


@pytest.fixture(scope="module")
def three_joint_sweep(tmp_path_factory):
    """The Stewart platform over three legs (4 x 3 x 2 points), and the two sweeps of two legs
    at each value of the third, as ``manip sweep`` writes them."""
    where = tmp_path_factory.mktemp("three")
    grid = ["--vary", "l1=1.10:1.20:4", "--vary", "l4=1.10:1.20:3"]
    out = {}
    for name, extra in (("all", ["--vary", "l2=1.10:1.20:2"]), ("low", ["--vary", "l2=1.10:1.10:1"])):
        path = where / f"{name}.csv"
        done = runner.invoke(app, ["sweep", str(SPECS / "stewart.yaml"), *grid, *extra, "-o", str(path)])
        assert done.exit_code == 0, done.output
        out[name] = path
    return out


def test_a_sweep_over_three_joints_without_a_slice_is_a_usage_error(three_joint_sweep, tmp_path):
    pytest.importorskip("matplotlib")
    out = runner.invoke(app, ["plot-sweep", str(three_joint_sweep["all"]), "-o", str(tmp_path / "x.png")])
    assert out.exit_code == 2 and out.stderr.startswith("manip plot-sweep: error: --x: the sweep varies 3 joint(s)")
    assert "--at JOINT=VALUE" in out.stderr and not (tmp_path / "x.png").exists()
    out = runner.invoke(app, ["plot-sweep", str(three_joint_sweep["all"]), "-o", str(tmp_path / "x.png"), "--at", "l2=1.13"])
    assert out.exit_code == 2 and "--at l2=1.13: no point of the sweep has l2 = 1.13 (its values: 1.1, 1.2)" in out.stderr
    out = runner.invoke(app, ["plot-sweep", str(three_joint_sweep["all"]), "-o", str(tmp_path / "x.png"), "--at", "l2"])
    assert out.exit_code == 2 and "not JOINT=VALUE" in out.stderr


def test_a_slice_at_a_value_of_the_third_joint_is_the_map_of_that_two_joint_sweep(three_joint_sweep, tmp_path):
    pytest.importorskip("matplotlib")
    from manipcli.sweepmap import plot_sweep

    out = runner.invoke(app, ["plot-sweep", str(three_joint_sweep["all"]), "-o", str(tmp_path / "x.png"), "--at", "l2=1.1"])
    assert out.exit_code == 0, out.output
    sliced = plot_sweep(three_joint_sweep["all"], at={"l2": 1.1}, value="kinematic.min").axes[0]
    alone = plot_sweep(three_joint_sweep["low"], value="kinematic.min").axes[0]
    (a,) = [c for c in sliced.get_children() if c.get_gid() == "value"]
    (b,) = [c for c in alone.get_children() if c.get_gid() == "value"]
    assert a.get_array().shape == (3, 4) and np.array_equal(a.get_array(), b.get_array())
    assert (sliced.get_xlabel(), sliced.get_ylabel()) == ("l1", "l4")
    assert sliced.get_title() == "all.csv: kinematic.min at l2=1.1"


# --- item 11: the workspace filled, --log of sweep --plot -------------------------------------------


def test_the_workspace_of_a_grid_is_filled_cell_by_cell(tmp_path):
    pytest.importorskip("matplotlib")
    from manipcli.sweepmap import _sweep_table, plot_sweep, workspace_cells

    path = tmp_path / "ws.csv"
    done = runner.invoke(app, ["sweep", str(SPECS / "fivebar_a.yaml"), "--vary", "j1=0.5:0.7:30", "--vary", "j5=2.3:2.5:30", "-o", str(path)])
    assert done.exit_code == 0
    with open(path, encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert all(r["status"] == "ok" for r in rows)
    sw, _ = _sweep_table(path)
    cells = workspace_cells(sw, np.ones(len(rows), dtype=bool))
    assert len(cells) == 2 * 29 * 29  # two triangles a grid cell
    ax = plot_sweep(path, workspace=True).axes[0]
    (fill,) = [c for c in ax.get_children() if c.get_gid() == "value-fill"]
    tri = fill._triangulation
    # the filled area is the image of the grid cells: each cell's quadrilateral of reference
    # points, split along its diagonal from its first corner, computed here from the rows
    x = np.array([float(r["object.x"]) for r in rows]).reshape(30, 30)
    y = np.array([float(r["object.y"]) for r in rows]).reshape(30, 30)
    quads = 0.0
    for i in range(29):
        for j in range(29):
            px = [x[i, j], x[i + 1, j], x[i + 1, j + 1], x[i, j + 1]]
            py = [y[i, j], y[i + 1, j], y[i + 1, j + 1], y[i, j + 1]]
            for u, v in ((1, 2), (2, 3)):
                quads += 0.5 * abs((px[u] - px[0]) * (py[v] - py[0]) - (px[v] - px[0]) * (py[u] - py[0]))
    t = tri.triangles
    area = 0.5 * np.abs(
        (tri.x[t[:, 1]] - tri.x[t[:, 0]]) * (tri.y[t[:, 2]] - tri.y[t[:, 0]])
        - (tri.x[t[:, 2]] - tri.x[t[:, 0]]) * (tri.y[t[:, 1]] - tri.y[t[:, 0]])
    ).sum()
    assert len(t) == 2 * 29 * 29 and area == pytest.approx(quads, rel=1e-9)
    hull = (x.max() - x.min()) * (y.max() - y.min())
    assert area > 0.3 * hull  # filled, not a scatter of points


def test_sweep_plot_takes_a_logarithmic_scale(tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib.colors

    from manipcli import sweepmap

    seen = []
    real = sweepmap.plot_sweep

    def spy(*args, **kwargs):
        fig = real(*args, **kwargs)
        seen.append(fig)
        return fig

    sweepmap.plot_sweep = spy
    try:
        for flag in ("--log",):
            out = runner.invoke(app, ["sweep", str(SPECS / "fivebar_a.yaml"), "--vary", "j1=0.3:0.9:4", "--vary", "j5=2.1:2.7:3",
                                      "-o", str(tmp_path / "s.csv"), "--plot", str(tmp_path / "m.png"), "--plot-value", "kinematic.min", flag])
            assert out.exit_code == 0, out.output
    finally:
        sweepmap.plot_sweep = real
    for fig in seen:
        (art,) = [c for c in fig.axes[0].get_children() if c.get_gid() == "value"]
        assert isinstance(art.norm, matplotlib.colors.LogNorm)


# --- item 7: a near-singular configuration is said to be one, once ---------------------------------


def rounded_parallel_singularity() -> str:
    """The five-bar's parallel singularity with its angles rounded to 6 digits, as a user copies
    them: about 1e-7 off the singularity."""
    text = (SPECS / "fivebar_a_parallel_singularity.yaml").read_text(encoding="utf-8")
    for exact, six in (("0.12528133362806726", "0.125281"), ("2.527368922491623", "2.527369"),
                       ("-1.687087588863556", "-1.687088"), ("3.141592653589793", "3.141593")):
        text = edit(text, exact, six)
    return text


NEAR_CONCURRENT = """\
name: three-finger-frictionless
planar: true
angle_unit: deg
object: {position: [0, 0.341481]}
limbs:
  - name: left
    base: {position: [-0.3, 0]}
    joints:
      - {name: l1, type: revolute, actuated: true, theta: 75, a: 0.25}
      - {name: l2, type: revolute, actuated: true, theta: -45, a: 0.2}
  - name: right
    base: {position: [0.3, 0]}
    joints:
      - {name: r1, type: revolute, actuated: true, theta: 105, a: 0.25}
      - {name: r2, type: revolute, actuated: true, theta: 45, a: 0.2}
  - name: bottom
    base: {position: [OFFSET, 0]}
    joints:
      - {name: b1, type: revolute, actuated: true, theta: 90, a: 0.1}
      - {name: b2, type: revolute, actuated: true, theta: 0, a: 0.1}
contacts:
  - {name: cL, limb: left, type: point, normal: [1, 0.5], frame: world}
  - {name: cR, limb: right, type: point, normal: [-1, 0.5], frame: world}
  - {name: cB, limb: bottom, type: point, normal: [0, 1], frame: world}
"""


def test_a_rounded_singular_five_bar_gets_one_warning_with_the_singular_value():
    r = manipcli.analyze(manipcli.load_text(rounded_parallel_singularity()))
    (warning,) = r.warnings
    assert warning.startswith("rank of [J_p -G^T] decided as 6 with margin 2.04 (threshold 2.61e-09)")
    assert "close to a singularity: [J_p -G^T] keeps a singular value of 5.33e-09, 2e-09 of its scale" in warning
    assert "identity weights" not in warning and "weights do not cause this" in warning
    # the number is that of the rank decision, read independently from the JSON
    (d,) = [d for d in r.to_dict()["rank"]["decisions"] if d["matrix"] == "[J_p -G^T]"]
    assert f"{d['smallest_kept']:.3g}" == "5.33e-09"


def test_near_concurrent_normals_of_a_frictionless_grasp_get_one_warning():
    r = manipcli.analyze(manipcli.load_text(NEAR_CONCURRENT.replace("OFFSET", "0.000001")))
    (warning,) = r.warnings
    assert warning.startswith("the configuration is close to a singularity: G^T keeps a singular value of")
    assert "times the rank threshold" in warning and "kinematic" in warning
    # the singular value is G's own: the normals' lines miss one point by 1e-6, so the moment
    # arm of the third contact about the meeting point of the other two is 1e-6
    G = r.assembly.G
    s = np.linalg.svd(G, compute_uv=False)
    assert s.min() < 1e-5 * s.max()
    far = manipcli.analyze(manipcli.load_text(NEAR_CONCURRENT.replace("OFFSET", "0.05")))
    assert far.warnings == []


def test_units_far_from_one_still_blame_the_weights():
    """A five-bar in nanometres written as metres: a regular configuration, its rank decisions
    clear (they are dimensionless), and the eigenvalues' spread is the units' doing."""
    r = manipcli.analyze(str(SPECS.parent / "tests" / "fuzz_corpus" / "fivebar-nanometres.yaml"))
    assert r.warnings and all("identity weights" in w for w in r.warnings if "span more than" in w)
    assert not any("close to a singularity" in w for w in r.warnings)


# --- item 11: pictures ------------------------------------------------------------------------------


def legend(fig) -> list[str]:
    return [t.get_text() for t in fig.legends[0].get_texts()]


def test_equal_force_ellipses_get_one_scale_beside_a_polytope():
    """The Stewart platform's active and passive force ellipses are the same (no passive joint
    moves the platform on its own); its force polytope sets the scale of active_force, and
    passive_force takes the same one."""
    pytest.importorskip("matplotlib")
    from manipcli.picture import plot_mechanisms

    r = manipcli.analyze(str(SPECS / "stewart_limits.yaml"))
    assert np.allclose(r["active_force"].eigenvalues, r["passive_force"].eigenvalues)
    fig = plot_mechanisms([r], polytope=True)
    scale = {t.split(" ×")[0]: float(t.split(" ×")[1]) for t in legend(fig) if " ×" in t}
    assert scale["active_force"] == scale["passive_force"] == scale["force polytope"]
    ax = fig.axes[0]
    curves = {nm: [c for c in ax.get_children() if (c.get_gid() or "").startswith(f"ellipse:{nm}:")] for nm in ("active_force", "passive_force")}
    for a, b in zip(curves["active_force"], curves["passive_force"], strict=True):
        assert np.allclose(np.array(a.get_data_3d()), np.array(b.get_data_3d()))  # drawn the same


def test_own_scales_give_each_panel_its_limits_and_scales(tmp_path):
    pytest.importorskip("matplotlib")
    from manipcli.picture import nice_scale, plot_mechanisms

    big, small = str(SPECS / "fivebar_a.yaml"), str(SPECS / "two_finger_frictionless.yaml")
    shared = plot_mechanisms([big, small])
    own = plot_mechanisms([big, small], own_scales=True)
    assert shared.axes[0].get_xlim() == shared.axes[1].get_xlim()
    width = [np.diff(ax.get_xlim())[0] for ax in own.axes]
    assert width[1] < 0.3 * width[0]  # the small grasp fills its panel
    assert all(" ×" not in t for t in legend(own))  # no one scale for the figure
    info = [c.get_text() for c in own.axes[1].texts if c.get_gid() == "eigenvalues"][0]
    r = manipcli.analyze(small)
    from manipcli.picture import AUTO_FRACTION, _scene, ellipse_geometry, projection

    biggest = max(float(ellipse_geometry(r[n], projection(3)).semi_axes.max()) for n in ("active_force", "passive_force"))
    s = nice_scale(AUTO_FRACTION * _scene(r).extent() / biggest)
    assert f"active_force ×{s:g}, passive_force ×{s:g}" in info.replace("\n    ", " ")
    out = runner.invoke(app, ["plot", big, small, "--own-scales", "-o", str(tmp_path / "o.png")])
    assert out.exit_code == 0, out.output


def test_the_view_of_a_3d_panel_can_be_set(tmp_path):
    pytest.importorskip("matplotlib")
    from manipcli.picture import plot_mechanisms

    ax = plot_mechanisms([str(SPECS / "stewart.yaml")], view=(60, 20)).axes[0]
    assert (ax.elev, ax.azim) == (60, 20)
    out = runner.invoke(app, ["plot", str(SPECS / "stewart.yaml"), "--view", "10,-100", "-o", str(tmp_path / "v.png")])
    assert out.exit_code == 0, out.output
    out = runner.invoke(app, ["plot", str(SPECS / "stewart.yaml"), "--view", "high", "-o", str(tmp_path / "w.png")])
    assert out.exit_code == 2 and "--view" in out.stderr and not (tmp_path / "w.png").exists()


def test_a_flat_polytope_s_measure_is_an_area():
    pytest.importorskip("matplotlib")
    from manipcli.picture import plot_mechanisms

    ax = plot_mechanisms([str(SPECS / "fivebar_a_limits.yaml")], polytope=True).axes[0]
    (info,) = [c.get_text() for c in ax.texts if c.get_gid() == "eigenvalues"]
    assert "velocity polytope: 4 vertices, area 11.3" in info and "2-D volume" not in info
