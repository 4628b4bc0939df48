"""What the tables of ``manip analyze`` and ``manip matrices`` say, beyond their layout (test_render):

* On a stream that cannot encode box lines and symbols (``cp1252``, ``ascii``) the output is the
  same tables in ASCII; names keep what the stream can encode. Through the real command line too.
* ``--directions`` (and ``--joint-directions``): tables of principal axes whose numbers, read back,
  are the JSON's directions (the semi-axis times the unit direction).
* The units of the eigenvalues in words, the file's ``length_unit`` in titles and echoed in the
  JSON only when given (stored results without it still match).
* ``manip matrices`` prints round-off as 0 (zero to the rank tolerance, checked against the
  definition written out from the labels), labels the rows of ``J_a``, ``J_p`` as velocities.
"""

from __future__ import annotations

import copy
import csv
import io
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose
from typer.testing import CliRunner

import manipcli
from manipcli.cli import app
from manipcli.golden import MISSING, compare
from manipcli.render import (
    ASCII_SYMBOLS,
    UNICODE_ALPHABET,
    Glyphs,
    render_matrices,
    render_tables,
    to_ascii,
)
from manipcli.result import MATRIX_KEYS, dumps, matrices_dict, round_off
from manipcli.terminal import output_encoding

import fuzz_campaign as FZ
import mechanisms
from conftest import GOLDEN, ROOT, SPEC_FILES, SPECS
from test_render import ASCII_BOX, Renamed, matrix_data, paragraphs, read_tables, result

FIVEBAR = SPECS / "fivebar_a.yaml"
STEWART = SPECS / "stewart.yaml"
KINEMATIC = ("kinematic", "kinematic_active", "kinematic_passive")
FORCE = ("active_force", "passive_force", "force_worst_optimized")


def with_unit(path, unit: str) -> dict:
    mech = yaml.safe_load(path.read_text())
    mech["length_unit"] = unit
    return mech


def full_text(r) -> str:
    return render_tables(r, 80, directions=True, joint=True)


# --- streams that cannot encode Unicode ------------------------------------------------------------


@pytest.mark.parametrize(
    ("encoding", "unicode"),
    [(None, True), ("utf-8", True), ("UTF8", True), ("utf-16", True), ("cp1252", False), ("ascii", False),
     ("latin-1", False), ("cp437", False), ("no-such-codec", False)],
)
def test_the_glyphs_follow_the_encoding(encoding, unicode):
    g = Glyphs.of(encoding)
    assert g.unicode is unicode
    assert g.encoding == ("ascii" if encoding == "no-such-codec" else encoding or "utf-8")


def test_every_symbol_has_an_ascii_spelling():
    assert all(plain.isascii() for _, plain in ASCII_SYMBOLS)
    assert all("\\" not in to_ascii(c) for symbol, _ in ASCII_SYMBOLS for c in symbol)
    assert to_ascii("√λ ‖q̇_a‖² ker G ∩ ker Jᵀ N·m") == "sqrt(lambda) |qdot_a|^2 ker G cap ker J^T N*m"


@pytest.mark.parametrize("spec", SPEC_FILES, ids=lambda p: p.stem)
def test_the_unicode_output_writes_only_the_alphabet(spec):
    """Every character other than ASCII is one the fallback knows: any stream that cannot write
    one of them gets the ASCII tables instead of an error."""
    text = full_text(result(spec)) + render_matrices(matrix_data(spec), zero=round_off(manipcli.matrices(spec)))
    assert {c for c in text if not c.isascii()} <= set(UNICODE_ALPHABET)


def ascii_version(unicode_text: str, ascii_text: str) -> None:
    """``ascii_text`` is ``unicode_text`` with ASCII symbols and box lines, cell by cell."""
    assert ascii_text.isascii()
    tables_u, other_u = read_tables(unicode_text)
    tables_a, other_a = read_tables(ascii_text, ASCII_BOX)
    assert len(tables_a) == len(tables_u) >= 2
    for u, a in zip(tables_u, tables_a, strict=True):
        assert a.title == to_ascii(u.title)
        assert a.header == [to_ascii(c) for c in u.header]
        assert a.sections == u.sections
        # cell by cell, each cell's lines joined (a column of ASCII symbols may wrap elsewhere)
        assert [[" ".join(c for c in col if c) for col in zip(*row, strict=True)] for row in a.rows] == [
            [to_ascii(" ".join(c for c in col if c)) for col in zip(*row, strict=True)] for row in u.rows
        ]
    assert "\\" not in ascii_text  # every symbol has its spelling: nothing escaped
    assert paragraphs(other_a) == [to_ascii(p) for p in paragraphs(other_u)]


@pytest.mark.parametrize("encoding", ["ascii", "cp1252", "latin-1"])
@pytest.mark.parametrize("spec", SPEC_FILES, ids=lambda p: p.stem)
def test_ascii_tables_are_the_unicode_tables_in_ascii(spec, encoding):
    r = result(spec)
    for kwargs in ({}, {"directions": True, "joint": True}):
        ascii_version(render_tables(r, 80, **kwargs), render_tables(r, 80, encoding=encoding, **kwargs))
    zero = round_off(manipcli.matrices(spec))
    data = matrix_data(spec)
    ascii_version(render_matrices(data, zero=zero), render_matrices(data, zero=zero, encoding=encoding))


def test_the_ascii_tables_read():
    text = render_tables(result(FIVEBAR), None, directions=True, joint=True, encoding="cp1252")
    (dims, eigen, kin, force), other = read_tables(text, ASCII_BOX)
    assert text.splitlines()[1].startswith("+---") and text.splitlines()[3].startswith("+===")
    assert eigen.header == ["index", "paper", "lambda", "sqrt(lambda) (semi-axis)", "note"]
    assert [row[0][2] for row in dims.rows][1] == "Gamma_a,r" and dims.rows[-1][0][2] == "ker G cap ker J^T"
    assert ["inf", "inf", "infinite"] in [row[2:] for row in eigen.body]
    assert kin.header[-2:] == ["qdot j1", "qdot j5"] and force.header[-2:] == ["tau j1", "tau j5"]
    assert paragraphs(other)[0].startswith("lambda of the kinematic indices: |udot|^2 / |qdot_a|^2")


NAMES = {  # name -> (as written on cp1252, on ascii)
    "Größe λ 机": ("Größe \\u03bb \\u673a", "Gr\\xf6\\xdfe \\u03bb \\u673a"),
    "tab\there λ": ("tab\\there \\u03bb", "tab\\there \\u03bb"),
}


@pytest.mark.parametrize("name", list(NAMES), ids=ascii)
def test_names_keep_what_the_stream_can_encode(name):
    r = Renamed(result(FIVEBAR), name)
    for encoding, shown in zip(("cp1252", "ascii"), NAMES[name], strict=True):
        text = render_tables(r, 80, directions=True, encoding=encoding)
        text.encode(encoding)
        tables, _ = read_tables(text, ASCII_BOX)
        assert [t.title.split(":")[0] for t in tables] == [shown] * 4
    tables, _ = read_tables(render_tables(r, 80))
    assert tables[0].title == f"{name.replace(chr(9), chr(92) + 't')}: subspace dimensions"
    data = {**matrix_data(FIVEBAR), "name": name}
    assert render_matrices(data, encoding="cp1252").splitlines()[0] == f"{NAMES[name][0]}: assembled matrices"


def test_the_output_encoding_is_that_of_standard_output(monkeypatch):
    monkeypatch.setattr(sys, "stdout", io.TextIOWrapper(io.BytesIO(), encoding="cp1252"))
    assert output_encoding() == "cp1252"
    assert output_encoding(to_file=True) == "utf-8"  # -o writes UTF-8


def test_json_escapes_what_the_stream_cannot_encode():
    data = {"name": "Größe λ \U0001d706", "n": [1.5, None]}
    plain = dumps(data)
    assert "λ" in plain and dumps(data, encoding="utf-8") == plain
    cp = dumps(data, encoding="cp1252")
    assert '"Größe \\u03bb \\ud835\\udf06"' in cp and json.loads(cp) == data
    for encoding in ("ascii", "no-such-codec"):
        text = dumps(data, indent=None, encoding=encoding)
        assert text.isascii() and json.loads(text) == data
    assert dumps({"s": "\u2028"}, encoding="ascii") == '{\n  "s": "\\u2028"\n}'


def run_manip(args: list[str], encoding: str, cwd) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONIOENCODING": encoding, "PYTHONPATH": str(ROOT)}
    env.pop("MANIP_DEBUG", None)
    return subprocess.run(
        [sys.executable, "-m", "manipcli", *args], capture_output=True, env=env, cwd=cwd, timeout=300
    )


@pytest.mark.parametrize("encoding", ["cp1252", "ascii"])
def test_non_utf8_standard_output_through_the_command_line(tmp_path, encoding):
    """``PYTHONIOENCODING=cp1252 manip analyze`` used to end in an internal UnicodeEncodeError."""
    done = run_manip(["analyze", str(FIVEBAR), "--joint-directions"], encoding, tmp_path)
    assert done.returncode == 0 and done.stderr == b"", done.stderr.decode(errors="replace")
    text = done.stdout.decode("ascii")
    tables, other = read_tables(text, ASCII_BOX)
    assert [t.title for t in tables] == [
        "fivebar-a: subspace dimensions",
        "fivebar-a: manipulability eigenvalues",
        "fivebar-a: principal axes of the kinematic indices, unit object twists and actuator rates",
        "fivebar-a: principal axes of the force indices, unit object wrenches and actuator torques",
    ]
    assert tables[1].rows[0][0][:4] == ["kinematic", "(9)", "13.3999", "3.66059"]
    assert paragraphs(other)[-1].startswith("closest decision margin ")
    done = run_manip(["matrices", str(STEWART)], encoding, tmp_path)
    assert done.returncode == 0 and done.stderr == b""
    assert read_tables(done.stdout.decode("ascii"), ASCII_BOX)[0][0].title.startswith("J~ ")
    # a name the stream cannot write, in JSON: escaped, the same data
    greek = tmp_path / "greek.yaml"
    greek.write_text(FIVEBAR.read_text().replace("name: fivebar-a", "name: πέντε-bar"), encoding="utf-8")
    for args in (["analyze", str(greek), "-f", "json"], ["matrices", str(greek), "-f", "json"]):
        done = run_manip(args, encoding, tmp_path)
        assert done.returncode == 0 and done.stderr == b"", done.stderr
        assert json.loads(done.stdout.decode(encoding))["name"] == "πέντε-bar"
    # and in sweeps (JSON escapes) and CSV (backslash escapes): every output the stream can take
    for fmt in ("json", "jsonl"):
        done = run_manip(["sweep", str(greek), "--vary", "j1=0.5:0.6:2", "-f", fmt], encoding, tmp_path)
        assert done.returncode == 0 and done.stderr == b"", done.stderr
        first = json.loads(done.stdout.decode(encoding)) if fmt == "json" else None
        assert first is None or first["name"] == "πέντε-bar"
    for args in (["analyze", str(greek), "-f", "csv"], ["sweep", str(greek), "--vary", "j1=0.5:0.6:2"]):
        done = run_manip(args, encoding, tmp_path)
        assert done.returncode == 0 and done.stderr == b"", done.stderr
        rows = list(csv.DictReader(io.StringIO(done.stdout.decode(encoding))))
        assert len(rows) == (1 if args[0] == "analyze" else 2)
        assert args[0] == "sweep" or rows[0]["name"] == "\\u03c0\\u03ad\\u03bd\\u03c4\\u03b5-bar"
    done = run_manip(["analyze", str(greek)], encoding, tmp_path)
    assert done.returncode == 0 and done.stderr == b""
    assert done.stdout.decode(encoding).splitlines()[0] == "\\u03c0\\u03ad\\u03bd\\u03c4\\u03b5-bar: subspace dimensions"
    # a file is UTF-8 whatever the terminal: the Unicode tables
    out = tmp_path / "tables.txt"
    done = run_manip(["analyze", str(greek), "-o", str(out)], encoding, tmp_path)
    assert done.returncode == 0 and done.stdout == b""
    tables, _ = read_tables(out.read_text(encoding="utf-8"))
    assert tables[1].title == "πέντε-bar: manipulability eigenvalues" and tables[1].header[2] == "λ"


# --- principal axes ---------------------------------------------------------------------------------


def axes_tables(r, joint: bool):
    tables, _ = read_tables(render_tables(r, None, directions=True, joint=joint))
    assert len(tables) == 4 + (r.closure is not None) + (r.compliance is not None)  # with friction data, with stiffness
    axes = [t for t in tables if ": principal axes of the " in t.title]
    assert len(axes) == 2
    return axes[0], axes[1]


def numbers(cells: list[str]) -> np.ndarray:
    return np.array([float(c) for c in cells])


@pytest.mark.parametrize("spec", SPEC_FILES, ids=lambda p: p.stem)
def test_principal_axes_are_the_json_directions(spec):
    r = result(spec)
    data = r.to_dict(directions=True)
    weights = r.mechanism.weight_matrices()
    for table, names in zip(axes_tables(r, joint=True), (KINEMATIC, FORCE), strict=True):
        kinematic = names is KINEMATIC
        W = weights.W_u if kinematic else weights.W_w
        task_labels = data[names[0]]["task_labels"]
        joints = data[names[0]]["joint_labels"]
        symbol = "q̇" if kinematic else "τ"
        assert table.header == ["index", "paper", "√λ", *task_labels, *(f"{symbol} {n}" for n in joints)]
        d = len(task_labels)
        assert [row[0][0] for row in table.rows] == list(names)
        for name, rows in zip(names, table.rows, strict=True):
            ix = data[name]
            assert len(rows) == max(1, ix["infinite"] + len(ix["eigenvalues"]))
            if not ix["infinite"] + len(ix["eigenvalues"]):  # an empty index: one row of dashes
                assert rows[0][2:] == ["–"] * (1 + d + len(joints)), rows
                continue
            for line, direction in zip(rows, ix["infinite_directions"], strict=False):
                assert line[2] == "∞" and line[3 + d :] == ["–"] * len(joints)
                assert_allclose(numbers(line[3 : 3 + d]), direction["task"], rtol=5e-4, atol=0)
            for line, direction in zip(rows[ix["infinite"] :], ix["directions"], strict=True):
                axis = float(line[2])
                assert_allclose(axis, np.sqrt(direction["eigenvalue"]), rtol=5e-6, atol=0)
                assert_allclose(numbers(line[3 + d :]), direction["joint"], rtol=5e-4, atol=0)
                if direction["eigenvalue"] == 0:
                    assert line[3 : 3 + d] == ["–"] * d
                    continue
                u = numbers(line[3 : 3 + d])
                assert_allclose(axis * u, direction["task"], rtol=6e-4, atol=0)  # the JSON's numbers
                assert u @ W @ u == pytest.approx(1.0, rel=2e-3)  # a unit vector in the index's norm
            if not ix["eigenvalues"] and not ix["infinite"]:
                assert rows == [[name, rows[0][1], *["–"] * (1 + d + len(joints))]]


def test_the_axes_of_a_zero_and_of_an_infinite_eigenvalue():
    r = result(SPECS / "fivebar_c.yaml")  # three zero active force eigenvalues, an infinite passive one
    _, force = axes_tables(r, joint=True)
    active, passive, _ = force.rows
    zeros = [line for line in active if line[2] == "0"]
    assert len(zeros) == r["active_force"].zero == 3
    assert all(line[3:6] == ["–"] * 3 and all(c != "–" for c in line[6:]) for line in zeros)
    assert passive[0][2] == "∞" and passive[0][6:] == ["–"] * 5 and "–" not in passive[0][3:6]


def test_the_axes_without_the_joint_space():
    r = result(FIVEBAR)
    kin, force = axes_tables(r, joint=False)
    assert kin.title == "fivebar-a: principal axes of the kinematic indices, unit object twists"
    assert force.title == "fivebar-a: principal axes of the force indices, unit object wrenches"
    assert kin.header == ["index", "paper", "√λ", "vx", "vy", "wz"]
    assert force.header == ["index", "paper", "√λ", "fx", "fy", "mz"]
    assert render_tables(r, 80, joint=True) == render_tables(r, 80, directions=True, joint=True)


def test_directions_in_the_table_from_the_command_line():
    runner = CliRunner()
    plain = runner.invoke(app, ["analyze", str(FIVEBAR)])
    task = runner.invoke(app, ["analyze", str(FIVEBAR), "--directions"])
    joint = runner.invoke(app, ["analyze", str(FIVEBAR), "--joint-directions"])
    assert plain.exit_code == task.exit_code == joint.exit_code == 0, joint.output
    assert "principal axes" not in plain.stdout
    assert "principal axes of the kinematic indices, unit object twists\n" in task.stdout
    assert "q̇ j1" not in task.stdout and "q̇ j1" in joint.stdout and "τ j5" in joint.stdout
    assert task.stdout == render_tables(result(FIVEBAR), 120, directions=True)
    as_json = [runner.invoke(app, ["analyze", str(FIVEBAR), "-f", "json", flag]).stdout for flag in ("--directions", "--joint-directions")]
    assert as_json[0] == as_json[1] and '"directions"' in as_json[0]


# --- units of the eigenvalues and the length unit -------------------------------------------------


def explanations(r) -> list[str]:
    """The paragraphs between the eigenvalue table and the rank summary."""
    tables, other = read_tables(render_tables(r, 80))
    return paragraphs(other)[:-2]


def test_the_units_of_a_planar_file_with_revolute_actuators():
    assert explanations(result(FIVEBAR)) == [
        "λ of the kinematic indices: ‖u̇‖² / ‖q̇_a‖², object twist u̇ (vx, vy in L/s; wz in rad/s) per "
        "actuator rates q̇_a (rad/s)",
        "λ of the force indices: ‖w‖² / ‖τ_a‖², object wrench w (fx, fy in N; mz in N·L) per actuator "
        "torques τ_a (N·L)",
        "identity weights add L/s to rad/s and N to N·L: the λ of an axis that combines translation and "
        "rotation depends on the length unit",
        "L: the length unit of the file, which does not name it (length_unit: m would)",
    ]


def test_the_units_of_a_spatial_file_in_millimetres_with_prismatic_actuators():
    r = manipcli.analyze(with_unit(STEWART, "mm"))
    lines = explanations(r)
    assert lines[0].endswith("object twist u̇ (vx, vy, vz in mm/s; wx, wy, wz in rad/s) per actuator rates q̇_a (mm/s)")
    assert lines[1].endswith("object wrench w (fx, fy, fz in N; mx, my, mz in N·mm) per actuator torques τ_a (N)")
    assert lines[2].startswith("identity weights add mm/s to rad/s and N to N·mm: ")
    assert len(lines) == 3  # the unit is named
    tables, other = read_tables(render_tables(r, 80, directions=True))
    assert [t.title for t in tables[1:]] == [
        "stewart: manipulability eigenvalues (lengths in mm)",
        "stewart: principal axes of the kinematic indices, unit object twists (lengths in mm)",
        "stewart: principal axes of the force indices, unit object wrenches (lengths in mm)",
    ]
    assert tables[0].title == "stewart: subspace dimensions"
    decisions = paragraphs(other)[-2]
    assert decisions.endswith(f"mechanism's size {r.assembly.length_scale:.4g} mm)")
    data = matrices_dict(manipcli.matrices(with_unit(STEWART, "mm")), "stewart", "x", "mm")
    assert render_matrices(data).splitlines()[0] == "stewart: assembled matrices (lengths in mm)"


def test_the_units_of_mixed_actuators_and_of_none():
    mech = yaml.safe_load((SPECS / "planar_3rpr.yaml").read_text())
    mech["limbs"][0]["joints"][0]["actuated"] = True  # a revolute among the prismatic actuators
    lines = explanations(manipcli.analyze(mech))
    assert lines[0].endswith("per actuator rates q̇_a (rad/s revolute, L/s prismatic)")
    assert lines[1].endswith("per actuator torques τ_a (N·L revolute, N prismatic)")
    mech = yaml.safe_load(FIVEBAR.read_text())
    for limb in mech["limbs"]:
        for joint in limb["joints"]:
            joint["actuated"] = False
    lines = explanations(manipcli.analyze(mech))
    assert lines[0].endswith("per actuator rates q̇_a (none: no actuated joint)")


def test_the_units_with_weights():
    lines = explanations(result(SPECS / "three_finger_soft.yaml"))  # Wu and Ww given
    assert lines[0].startswith("λ of the kinematic indices: ‖u̇‖²_Wu / ‖q̇_a‖², ")
    assert lines[1].startswith("λ of the force indices: ‖w‖²_Ww / ‖τ_a‖², ")
    assert lines[2] == "Wu, Ww: the file's weights (‖x‖²_W = xᵀ W x); the units they carry multiply these"
    assert not any(line.startswith("identity weights") for line in lines)


def test_the_length_unit_is_echoed_in_the_json_only_when_given():
    r = manipcli.analyze(with_unit(FIVEBAR, "m"))
    data = r.to_dict()
    assert list(data)[:6] == ["format", "name", "file", "planar", "length_unit", "sizes"]
    assert data["length_unit"] == "m"
    assert "length_unit" not in result(FIVEBAR).to_dict()
    asm = manipcli.matrices(with_unit(FIVEBAR, "m"))
    assert matrices_dict(asm, "n", "f", "m")["length_unit"] == "m"
    assert "length_unit" not in matrices_dict(asm, "n", "f")


def test_stored_results_keep_matching(tmp_path):
    """No stored result has the key (no example names its unit) but those of the examples with
    URDF limbs, which are in metres; a result stored with a unit is checked against it, and a unit
    added later is a difference."""
    units = {p.stem: json.loads(p.read_text()).get("length_unit") for p in GOLDEN.glob("*.json")}
    assert {k: u for k, u in units.items() if u is not None} == {"dual_panda_box": "m", "panda_gripper_mimic": "m"}
    stored = json.loads((GOLDEN / "fivebar_a.json").read_text())
    assert compare(stored, result(FIVEBAR).to_dict()) == []
    now = manipcli.analyze(with_unit(FIVEBAR, "m")).to_dict()
    assert [(d.key, d.stored, d.now) for d in compare(stored, now)] == [("length_unit", MISSING, "m")]
    spec = tmp_path / "fivebar_m.yaml"
    spec.write_text("length_unit: m\n" + FIVEBAR.read_text())
    runner = CliRunner()
    golden = tmp_path / "fivebar_m.json"
    assert runner.invoke(app, ["analyze", str(spec), "-f", "json", "-o", str(golden)]).exit_code == 0
    assert json.loads(golden.read_text())["length_unit"] == "m"
    check = runner.invoke(app, ["check", str(spec), "--golden", str(golden)])
    assert check.exit_code == 0, check.output
    check = runner.invoke(app, ["check", str(spec), "--golden", str(GOLDEN / "fivebar_a.json")])
    assert check.exit_code == 1 and "length_unit: (missing) → 'm'" in check.stdout


# --- manip matrices ----------------------------------------------------------------------------------


def factor(label: str, prismatic: dict[str, bool], ell: float) -> float:
    """How a row or column of a matrix is scaled into the analysis's dimensionless variables,
    from its label alone: a linear velocity over ell, a force (dual: power unchanged) times ell,
    angular velocities and moments as they are; a joint rate over ell when it slides."""
    if label in prismatic:
        return 1 / ell if prismatic[label] else 1.0
    kind = label.rpartition(".")[2][0]
    return {"v": 1 / ell, "f": ell, "w": 1.0, "m": 1.0}[kind]


@pytest.mark.parametrize("spec", SPEC_FILES, ids=lambda p: p.stem)
def test_round_off_is_zero_to_the_rank_tolerance(spec):
    """The definition, from the labels: ``|M_nd[i, j]| <= tol * max(1, sigma_max(M_nd))``, with
    ``M_nd[i, j] = M[i, j] * factor(row i) / factor(column j)``."""
    mech = mechanisms.read_spec(spec)
    prismatic = {j["name"]: j.get("type") == "prismatic" for limb in mech["limbs"] for j in limb["joints"]}
    asm = manipcli.matrices(spec)
    data = matrix_data(spec)
    masks = round_off(asm)
    assert set(masks) == set(MATRIX_KEYS)
    for key in MATRIX_KEYS:
        block = data[key]
        M = np.array(block["data"], dtype=float).reshape(len(block["rows"]), len(block["cols"]))
        r = np.array([factor(x, prismatic, asm.length_scale) for x in block["rows"]])
        c = np.array([factor(x, prismatic, asm.length_scale) for x in block["cols"]])
        M_nd = M * r[:, None] / c
        sigma = np.linalg.norm(M_nd, 2) if M.size else 0.0
        assert np.array_equal(masks[key], np.abs(M_nd) <= 1e-9 * max(1.0, sigma)), key
        assert np.all(masks[key][M == 0])
    # the edge: an entry just below the threshold is zero, one just above is not
    ell = asm.length_scale
    J_nd_a = asm.J_a * np.array([factor(x, prismatic, ell) for x in data["J_a"]["rows"]])[:, None]
    J_nd_a = J_nd_a / np.array([factor(x, prismatic, ell) for x in data["J_a"]["cols"]])
    threshold = 1e-9 * max(1.0, np.linalg.norm(J_nd_a, 2)) if J_nd_a.size else 0.0
    zero = np.argwhere(asm.J_a == 0)
    if J_nd_a.size and zero.size:
        i, j = zero[0]
        col = np.flatnonzero(asm.actuated)[j]
        scale = factor(data["J_a"]["cols"][j], prismatic, ell) / factor(data["J_a"]["rows"][i], prismatic, ell)
        for value, expected in ((0.5 * threshold * scale, True), (2 * threshold * scale, False)):
            J = asm.J.copy()
            J[i, col] = value
            assert round_off(asm._replace(J=J))["J_a"][i, j] == expected


def test_round_off_does_not_depend_on_the_length_unit():
    mech = yaml.safe_load(STEWART.read_text())
    scaled = copy.deepcopy(mech)
    FZ.scale_lengths(scaled, 1000.0)
    a, b = round_off(manipcli.matrices(mech)), round_off(manipcli.matrices(scaled))
    assert all(np.array_equal(a[key], b[key]) for key in MATRIX_KEYS)


def test_the_matrices_print_round_off_as_zero():
    asm = manipcli.matrices(STEWART)
    data = matrix_data(STEWART)
    masks = round_off(asm)
    text = render_matrices(data, zero=masks)
    tables, other = read_tables(text)
    rounded = 0
    for table, key in zip(tables, MATRIX_KEYS, strict=True):
        want = np.array(data[key]["data"], dtype=float)
        printed = np.array([[float(c) for c in row[1:]] for row in table.body])
        assert np.array_equal(printed == 0, masks[key])
        assert_allclose(printed[~masks[key]], want[~masks[key]], rtol=5e-4, atol=0)
        assert np.all(np.abs(want[masks[key]]) < 1e-15)  # what is rounded here is round-off
        rounded += int(np.count_nonzero(masks[key] & (want != 0)))
    assert rounded > 0
    assert "e-1" not in "".join(line for t in tables for line in t.lines)
    (note,) = paragraphs(other[1:])
    assert note.startswith("0: an entry zero to the rank tolerance, at most 1e-09 × the largest singular value")
    # from the command line; the JSON keeps the values
    runner = CliRunner()
    out = runner.invoke(app, ["matrices", str(STEWART)])
    assert out.exit_code == 0 and out.stdout == render_matrices(data, 120, zero=masks)
    raw = json.loads(runner.invoke(app, ["matrices", str(STEWART), "-f", "json"]).stdout)
    tiny = [x for key in MATRIX_KEYS for row in raw[key]["data"] for x in row if 0 < abs(x) < 1e-15]
    assert len(tiny) == rounded


def velocity_name(label: str, force: bool) -> str:
    contact, _, component = label.rpartition(".")
    return f"{contact}.{'v' if force else 'w'}{component[1:]}"


@pytest.mark.parametrize("spec", SPEC_FILES, ids=lambda p: p.stem)
def test_velocity_maps_are_labelled_by_constraint_velocity(spec):
    data = matrix_data(spec)
    asm = manipcli.matrices(spec)
    rows = data["H"]["rows"]  # the constraint components, named as forces
    want = [velocity_name(x, k < asm.n_force_rows) for k, x in enumerate(rows)]
    assert data["J_a"]["rows"] == data["J_p"]["rows"] == want
    assert data["G"]["cols"] == rows
    assert not any(x.rpartition(".")[2][0] in "fm" for x in data["J_a"]["rows"])


def test_velocity_labels_of_the_examples():
    assert matrix_data(FIVEBAR)["J_a"]["rows"] == matrix_data(FIVEBAR)["J_tilde"]["rows"] == [
        "cA.vx", "cA.vy", "cB.vx", "cB.vy", "cA.wz", "cB.wz"
    ]
    assert matrix_data(SPECS / "two_finger_frictionless.yaml")["J_a"]["rows"][0].endswith(".vn")
    soft = matrix_data(SPECS / "three_finger_soft.yaml")["J_p"]["rows"]
    assert soft[-3:] == ["c1.wn", "c2.wn", "c3.wn"]


def test_the_sample_in_the_docs_is_the_output():
    """docs/examples.md shows parts of ``manip analyze`` of the five-bar with ``length_unit: m``:
    each of its lines is a line of today's output at 80 columns, in order."""
    text = (ROOT / "docs" / "examples.md").read_text(encoding="utf-8")
    sample = text.split("## Reading the output", 1)[1].split("```text\n", 1)[1].split("```", 1)[0].splitlines()
    output = iter(render_tables(manipcli.analyze(with_unit(FIVEBAR, "m")), 80, directions=True).splitlines())
    assert len(sample) >= 20
    assert all(any(line == out for out in output) for line in sample), "the sample in docs/examples.md is stale"
