"""The command line, command by command, through typer's runner and one real pipeline."""

from __future__ import annotations

import csv
import io
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose
from typer.testing import CliRunner

import manipcli
import manipcli.analysis
from manipcli.cli import app
from manipcli.golden import compare

from conftest import GOLDEN, ROOT, SPECS, spec_file

FIVEBAR_A = str(SPECS / "fivebar_a.yaml")
INTERFACE_KEYS = {
    "format",
    "name",
    "file",
    "planar",
    "sizes",
    "mobility",
    "statics",
    "kinematic",
    "active_force",
    "passive_force",
    "kinematic_active",
    "kinematic_passive",
    "force_worst_optimized",
    "rank",
}
MOBILITY_KEYS = {
    "dof",
    "redundancy",
    "indeterminacy",
    "coordinated",
    "passive_free",
    "object_free",
    "passive_object_indeterminate",
    "actuated_passive_coordinated",
    "all_coordinated",
    "actuated_object_coordinated",
    "coordinated_overlap",
}


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


def _strict_json(text: str):
    def refuse(token: str):
        raise ValueError(f"non-standard JSON token {token}")

    return json.loads(text, parse_constant=refuse)


def test_python_api_on_the_five_bar():
    loaded = manipcli.load(SPECS / "fivebar_a.yaml")
    assert loaded.mechanism.name == "fivebar-a"
    result = manipcli.analyze(loaded)
    assert result.mobility["dof"] == 2
    assert isinstance(result["kinematic"].eigenvalues, np.ndarray)
    assert_allclose(result["kinematic"].eigenvalues, [13.4, 0.6], atol=1e-4)
    asm = manipcli.matrices(loaded)
    assert asm.J_a.shape == (6, 2) and asm.J_p.shape == (6, 3) and asm.G.shape == (3, 6)
    # A rigid motion of the object's velocity is consistent with the constraint: J N_q = G^T N_u.
    N = result.analysis.bases["N"]
    C = np.hstack([asm.J_a, asm.J_p, -asm.G.T])
    assert_allclose(C @ N, 0.0, atol=1e-12)
    # to_dict() is exactly what the command prints.
    assert result.to_dict() == _strict_json(CliRunner().invoke(app, ["analyze", FIVEBAR_A, "-f", "json"]).stdout)


def test_analyze_table_shows_both_tables(runner):
    out = runner.invoke(app, ["analyze", FIVEBAR_A])
    assert out.exit_code == 0, out.output
    assert "subspace dimensions" in out.stdout and "manipulability eigenvalues" in out.stdout
    assert "13.3999" in out.stdout and "∞" in out.stdout


def test_analyze_json_has_the_interface_keys(runner):
    out = runner.invoke(app, ["analyze", FIVEBAR_A, "--format", "json"])
    assert out.exit_code == 0, out.output
    data = _strict_json(out.stdout)
    assert set(data) >= INTERFACE_KEYS
    assert set(data["mobility"]) == MOBILITY_KEYS
    assert set(data["statics"]) == {"internal_forces", "equilibrium_internal", "structural", "hyperstatic"}
    assert data["format"] == "manipcli.analysis/1"
    assert data["sizes"] == {"q_a": 2, "q_p": 3, "d": 3, "t": 6, "contacts": 2}
    for key in ("kinematic", "active_force", "passive_force"):
        assert set(data[key]) >= {"eigenvalues", "zero", "infinite"}
    assert data["passive_force"]["infinite"] == 1
    assert "tol" in data["rank"] and "margin" in data["rank"]


def test_analyze_directions_are_unit_effort_semi_axes(runner):
    out = runner.invoke(app, ["analyze", FIVEBAR_A, "-f", "json", "--directions"])
    data = _strict_json(out.stdout)
    kin = data["kinematic"]
    assert kin["task_labels"] == ["vx", "vy", "wz"] and kin["joint_labels"] == ["j1", "j5"]
    for entry in kin["directions"]:
        assert np.linalg.norm(entry["joint"]) == pytest.approx(1.0)
        assert np.dot(entry["task"], entry["task"]) == pytest.approx(entry["eigenvalue"])
    assert len(data["passive_force"]["infinite_directions"]) == 1


def test_jsonl_writes_one_line_per_file(runner):
    files = [str(SPECS / f"fivebar_{c}.yaml") for c in "abc"]
    out = runner.invoke(app, ["analyze", *files, "--format", "jsonl"])
    assert out.exit_code == 0, out.output
    lines = out.stdout.splitlines()
    assert [(_strict_json(x)["name"]) for x in lines] == ["fivebar-a", "fivebar-b", "fivebar-c"]


def test_json_of_several_files_is_one_array(runner):
    files = [str(SPECS / f"fivebar_{c}.yaml") for c in "ab"]
    data = _strict_json(runner.invoke(app, ["analyze", *files, "-f", "json"]).stdout)
    assert [d["name"] for d in data] == ["fivebar-a", "fivebar-b"]


def test_standard_input(runner):
    text = (SPECS / "fivebar_b.yaml").read_text()
    out = runner.invoke(app, ["analyze", "-", "-f", "json"], input=text)
    assert out.exit_code == 0, out.output
    data = _strict_json(out.stdout)
    assert data["file"] == "<stdin>" and data["name"] == "fivebar-b"


def test_output_file_is_written_whole(runner, tmp_path):
    target = tmp_path / "out.json"
    out = runner.invoke(app, ["analyze", FIVEBAR_A, "-f", "json", "-o", str(target)])
    assert out.exit_code == 0, out.output
    assert out.stdout == ""
    assert _strict_json(target.read_text())["name"] == "fivebar-a"
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]  # no temporary left behind


def test_tol_is_validated_and_used(runner):
    assert runner.invoke(app, ["analyze", FIVEBAR_A, "--tol", "0"]).exit_code == 2
    data = _strict_json(runner.invoke(app, ["analyze", FIVEBAR_A, "-f", "json", "--tol", "1e-6"]).stdout)
    assert data["rank"]["tol"] == 1e-6


def test_wrong_usage_exits_2(runner):
    assert runner.invoke(app, ["analyze"]).exit_code == 2
    assert runner.invoke(app, ["analyze", FIVEBAR_A, "--format", "xml"]).exit_code == 2
    assert runner.invoke(app, ["no-such-command"]).exit_code == 2


def test_version(runner):
    out = runner.invoke(app, ["--version"])
    assert out.exit_code == 0 and manipcli.__version__ in out.stdout


def test_validate_is_silent_on_success_and_lists_every_bad_file(runner, tmp_path):
    out = runner.invoke(app, ["validate", FIVEBAR_A, str(SPECS / "fivebar_b.yaml")])
    assert out.exit_code == 0 and out.output == ""
    bad1 = tmp_path / "bad1.yaml"
    bad1.write_text((SPECS / "fivebar_a.yaml").read_text().replace("a: 1.092033", "a: wide"))
    bad2 = tmp_path / "bad2.yaml"
    bad2.write_text((SPECS / "fivebar_a.yaml").read_text().replace("limb: A", "limb: Z"))
    out = runner.invoke(app, ["validate", str(bad1), FIVEBAR_A, str(bad2)])
    assert out.exit_code == 1
    assert out.stdout == ""
    assert f"{bad1}:" in out.stderr and f"{bad2}:" in out.stderr
    assert "limbs[0].joints[0].a" in out.stderr and "contacts[0].limb" in out.stderr


def test_matrices_json_is_labelled_and_consistent(runner):
    out = runner.invoke(app, ["matrices", FIVEBAR_A, "--format", "json"])
    assert out.exit_code == 0, out.output
    data = _strict_json(out.stdout)
    assert data["J_a"]["cols"] == ["j1", "j5"] and data["J_p"]["cols"] == ["j2", "j4", "j3"]
    assert data["H"]["rows"] == ["cA.fx", "cA.fy", "cB.fx", "cB.fy", "cA.mz", "cB.mz"]
    assert data["G"]["rows"] == ["fx", "fy", "mz"]
    H = np.array(data["H"]["data"])
    Jt = np.array(data["J_tilde"]["data"])
    Gt = np.array(data["G_tilde"]["data"])
    J = np.hstack([data["J_a"]["data"], data["J_p"]["data"]])
    order = [data["J_tilde"]["cols"].index(n) for n in data["J_a"]["cols"] + data["J_p"]["cols"]]
    assert_allclose(H @ Jt[:, order], J)
    assert_allclose((H @ Gt.T).T, np.array(data["G"]["data"]))
    # By hand: joint j1 at the origin moves contact cA (at j2) with velocity z x (c - o).
    j2 = np.array([0.909110, 0.605026])
    assert_allclose(np.array(data["J_a"]["data"])[:2, 0], [-j2[1], j2[0]], atol=1e-5)


def test_matrices_table(runner):
    out = runner.invoke(app, ["matrices", FIVEBAR_A])
    assert out.exit_code == 0 and "cA.vx" in out.stdout and "j5" in out.stdout


def test_schema_describes_every_field(runner):
    out = runner.invoke(app, ["schema"])
    assert out.exit_code == 0
    schema = _strict_json(out.stdout)
    assert schema["$schema"].startswith("https://json-schema.org/")
    missing = []

    def walk(node, where):
        if isinstance(node, dict):
            for name, prop in node.get("properties", {}).items():
                if "description" not in prop:
                    missing.append(f"{where}.{name}")
            for key, value in node.items():
                walk(value, f"{where}.{key}")
        elif isinstance(node, list):
            for i, value in enumerate(node):
                walk(value, f"{where}[{i}]")

    walk(schema, "$")
    assert not missing
    assert set(schema["properties"]) >= {"name", "planar", "angle_unit", "object", "limbs", "contacts", "weights"}


@pytest.mark.parametrize("golden", sorted(GOLDEN.glob("*.json")), ids=lambda p: p.stem)
def test_check_passes_on_every_golden_file(runner, golden):
    spec = spec_file(golden.stem)
    out = runner.invoke(app, ["check", str(spec), "--golden", str(golden)])
    assert out.exit_code == 0, out.output


def test_check_fails_on_a_perturbed_number_and_reports_it(runner, tmp_path):
    stored = json.loads((GOLDEN / "fivebar_a.json").read_text())
    stored["kinematic"]["eigenvalues"][1] *= 1.001
    bad = tmp_path / "perturbed.json"
    bad.write_text(json.dumps(stored))
    out = runner.invoke(app, ["check", FIVEBAR_A, "--golden", str(bad)])
    assert out.exit_code == 1
    assert "kinematic.eigenvalues[1]: " in out.stdout and "→" in out.stdout
    # ... and passes when the tolerance admits the change.
    assert runner.invoke(app, ["check", FIVEBAR_A, "--golden", str(bad), "--rtol", "0.01"]).exit_code == 0


def test_check_fails_on_missing_and_extra_keys(runner, tmp_path):
    stored = json.loads((GOLDEN / "fivebar_a.json").read_text())
    del stored["statics"]["structural"]
    stored["extra"] = 1
    bad = tmp_path / "keys.json"
    bad.write_text(json.dumps(stored))
    out = runner.invoke(app, ["check", FIVEBAR_A, "--golden", str(bad)])
    assert out.exit_code == 1
    assert "statics.structural: (missing) →" in out.stdout and "extra: 1 → (missing)" in out.stdout


@pytest.mark.parametrize(
    "content, message",
    [
        ('{"name": "x"}', "not a stored result"),
        ("[1, 2]", "not a stored result"),
        ("not json", "not a JSON file"),
    ],
)
def test_check_refuses_files_that_are_not_results(runner, tmp_path, content, message):
    bad = tmp_path / "other.json"
    bad.write_text(content)
    out = runner.invoke(app, ["check", FIVEBAR_A, "--golden", str(bad)])
    assert out.exit_code == 1 and message in out.stderr and "Traceback" not in out.output


def test_check_refuses_a_missing_golden_file(runner, tmp_path):
    out = runner.invoke(app, ["check", FIVEBAR_A, "--golden", str(tmp_path / "nope.json")])
    assert out.exit_code == 1 and "cannot read" in out.stderr


def test_compare_reports_with_a_readable_key():
    a = {"x": {"y": [1.0, 2.0]}}
    b = {"x": {"y": [1.0, 2.5]}}
    (d,) = compare(a, b)
    assert d.format() == "x.y[1]: 2.0 → 2.5"


def test_real_pipeline_through_standard_input():
    with open(SPECS / "fivebar_a.yaml", "rb") as fh:
        producer = subprocess.run(
            [sys.executable, "-m", "manipcli", "analyze", "-", "--format", "json"],
            stdin=fh,
            capture_output=True,
            cwd=ROOT,
            check=False,
        )
    assert producer.returncode == 0, producer.stderr.decode()
    consumer = subprocess.run(
        [sys.executable, "-c", "import json, sys; d = json.load(sys.stdin); print(d['mobility']['dof'])"],
        input=producer.stdout,
        capture_output=True,
        check=False,
    )
    assert consumer.returncode == 0 and consumer.stdout.strip() == b"2"


# --- several files: every valid one is printed, every bad one reported ------------------------


def _bad_file(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text((SPECS / "fivebar_a.yaml").read_text().replace("limb: A", "limb: Z"))
    return bad


@pytest.mark.parametrize("fmt", ["table", "json", "jsonl", "csv"])
def test_a_bad_file_does_not_suppress_the_results_of_the_good_ones(runner, tmp_path, fmt):
    bad, missing = _bad_file(tmp_path), tmp_path / "missing.yaml"
    files = [FIVEBAR_A, str(bad), str(SPECS / "fivebar_b.yaml"), str(missing)]
    out = runner.invoke(app, ["analyze", *files, "--format", fmt])
    assert out.exit_code == 1, out.output
    assert isinstance(out.exception, SystemExit)
    assert f"{bad}:" in out.stderr and "contacts[0].limb" in out.stderr
    assert f"{missing}: error: cannot read the file" in out.stderr
    if fmt == "table":
        assert out.stdout.count("subspace dimensions") == 2
        assert "fivebar-a" in out.stdout and "fivebar-b" in out.stdout
    elif fmt == "json":
        assert [d["name"] for d in _strict_json(out.stdout)] == ["fivebar-a", "fivebar-b"]
    elif fmt == "jsonl":
        assert [_strict_json(x)["name"] for x in out.stdout.splitlines()] == ["fivebar-a", "fivebar-b"]
    else:
        assert [row["name"] for row in csv.DictReader(io.StringIO(out.stdout))] == ["fivebar-a", "fivebar-b"]


def test_json_is_a_list_when_several_files_are_named_even_if_one_is_valid(runner, tmp_path):
    out = runner.invoke(app, ["analyze", FIVEBAR_A, str(_bad_file(tmp_path)), "-f", "json"])
    assert out.exit_code == 1
    assert [d["name"] for d in _strict_json(out.stdout)] == ["fivebar-a"]
    single = runner.invoke(app, ["analyze", FIVEBAR_A, "-f", "json"])
    assert _strict_json(single.stdout)["name"] == "fivebar-a"  # one file named: an object


def test_nothing_is_printed_when_no_file_is_valid(runner, tmp_path):
    for fmt in ("table", "json", "jsonl", "csv"):
        out = runner.invoke(app, ["analyze", str(_bad_file(tmp_path)), str(tmp_path / "nope.yaml"), "-f", fmt])
        assert out.exit_code == 1 and out.stdout == "", out.output
        assert len(out.stderr.splitlines()) == 2


@pytest.mark.parametrize("fmt", ["table", "json", "jsonl", "csv"])
def test_output_file_stays_all_or_nothing(runner, tmp_path, fmt):
    target = tmp_path / "out.txt"
    target.write_text("before\n")
    out = runner.invoke(app, ["analyze", FIVEBAR_A, str(_bad_file(tmp_path)), "-f", fmt, "-o", str(target)])
    assert out.exit_code == 1 and out.stdout == ""
    assert target.read_text() == "before\n"
    # "-o -" is standard output, which carries the valid results
    out = runner.invoke(app, ["analyze", FIVEBAR_A, str(_bad_file(tmp_path)), "-f", "jsonl", "-o", "-"])
    assert out.exit_code == 1 and _strict_json(out.stdout)["name"] == "fivebar-a"


def test_the_issue_pipeline_writes_the_valid_file_and_reports_the_missing_one(tmp_path):
    """``manip analyze specs/fivebar_a.yaml missing.yaml --format jsonl``, as a shell runs it:
    the line of the valid file on stdout, the missing one on stderr only, exit 1."""
    done = subprocess.run(
        [sys.executable, "-m", "manipcli", "analyze", "specs/fivebar_a.yaml", "missing.yaml", "--format", "jsonl"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        check=False,
    )
    assert done.returncode == 1, done.stderr
    (line,) = done.stdout.splitlines()
    assert _strict_json(line)["file"] == "specs/fivebar_a.yaml"
    assert done.stderr == "missing.yaml: error: cannot read the file: No such file or directory\n"


# --- one CSV row per file ------------------------------------------------------------------------


def _csv_rows(text: str) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(text)))


def test_csv_has_one_row_per_file_with_dimensions_and_statistics(runner):
    files = [str(SPECS / f"{s}.yaml") for s in ("fivebar_a", "stewart", "door")]
    out = runner.invoke(app, ["analyze", *files, "--format", "csv"])
    assert out.exit_code == 0, out.output
    rows = _csv_rows(out.stdout)
    assert [r["file"] for r in rows] == files
    data = [manipcli.analyze(f).to_dict() for f in files]
    for row, d in zip(rows, data, strict=True):
        assert row["name"] == d["name"] and row["planar"] == ("true" if d["planar"] else "false")
        for group in ("sizes", "mobility", "statics"):
            for key, value in d[group].items():
                assert int(row[f"{group}.{key}"]) == value, (group, key)
        for name in manipcli.analysis.INDEX_NAMES:
            lam = np.array(d[name]["eigenvalues"])
            zero = d[name]["zero"]
            assert row[f"{name}.zero"] == str(zero) and row[f"{name}.infinite"] == str(d[name]["infinite"])
            assert [float(x) for x in row[f"{name}.eigenvalues"].split(";") if x] == lam.tolist()
            inf = d[name]["infinite"]
            if len(lam):  # by hand, every eigenvalue counted: zeros make isotropy and volume 0,
                # an infinite one makes max and volume infinite and isotropy 0
                assert float(row[f"{name}.min"]) == pytest.approx(lam.min(), rel=1e-14)
                assert float(row[f"{name}.max"]) == (math.inf if inf else pytest.approx(lam.max(), rel=1e-14))
                isotropy = 0.0 if zero or inf else math.sqrt(lam.min() / lam.max())
                assert float(row[f"{name}.isotropy"]) == pytest.approx(isotropy, rel=1e-14)
                volume = math.inf if inf else 0.0 if zero else np.prod(np.sqrt(lam))
                assert float(row[f"{name}.volume"]) == pytest.approx(volume, rel=1e-13)
    # five-bar case a: the paper's kinematic eigenvalues 13.4 and 0.6
    assert float(rows[0]["kinematic.max"]) == pytest.approx(13.4, abs=1e-4)
    assert float(rows[0]["kinematic.min"]) == pytest.approx(0.6, abs=1e-4)


def test_csv_cells_are_the_sweep_csv_cells_of_the_same_configuration(runner):
    """A sweep of one point at the file's own configuration writes the same cells, under the
    same column names, as the per-file CSV: one definition of the statistics for both."""
    analysed = _csv_rows(runner.invoke(app, ["analyze", FIVEBAR_A, "-f", "csv"]).stdout)[0]
    swept = runner.invoke(app, ["sweep", FIVEBAR_A, "--vary", "j1=0.587204:0.587204:1", "--vary", "j5=2.399493:2.399493:1"])
    assert swept.exit_code == 0, swept.output
    point = _csv_rows(swept.stdout)[0]
    shared = [c for c in point if c.split(".")[0] in manipcli.analysis.INDEX_NAMES or c.startswith(("mobility.", "statics."))]
    assert len(shared) > 40
    assert set(shared) <= set(analysed)
    for c in shared:
        if c.endswith((".eigenvalues", ".min", ".max", ".isotropy", ".volume")):
            got = [float(x) for x in analysed[c].split(";") if x]
            want = [float(x) for x in point[c].split(";") if x]
            assert got == pytest.approx(want, rel=1e-9), c  # the sweep closes the chain anew
        else:
            assert analysed[c] == point[c], c


def test_csv_of_different_kinds_shares_one_header(runner, tmp_path):
    """Planar and spatial files, other joints: one header, no column of one joint or one
    task space; a name with a comma and a quote is quoted as CSV asks."""
    quoted = tmp_path / "quoted.yaml"
    quoted.write_text((SPECS / "fivebar_a.yaml").read_text().replace("name: fivebar-a", "name: 'five, \"a\"'"))
    files = [str(SPECS / "stewart.yaml"), str(quoted), str(SPECS / "puma560_standard_deg.yaml")]
    out = runner.invoke(app, ["analyze", *files, "-f", "csv"])
    assert out.exit_code == 0, out.output
    lines = out.stdout.splitlines()
    assert len(lines) == 4
    rows = _csv_rows(out.stdout)
    assert [r["name"] for r in rows] == ["stewart", 'five, "a"', rows[2]["name"]]
    assert all(None not in r and all(v is not None for v in r.values()) for r in rows)  # no ragged row
    header = next(csv.reader(io.StringIO(out.stdout)))
    assert header[:3] == ["file", "name", "planar"]
    assert not any(c.startswith(("j", "object.")) for c in header)
    assert [r["planar"] for r in rows] == ["false", "true", "false"]


def test_csv_header_is_the_union_of_the_columns():
    from manipcli import files_csv as batch

    rows = [{"file": "a", "name": "x", "mobility.dof": "1"}, {"file": "b", "name": "y", "length_unit": "mm"}]
    assert batch.header(rows)[:4] == ["file", "name", "mobility.dof", "length_unit"]


def test_a_likely_degree_value_in_a_radian_file_is_warned_of_at_its_place_by_every_command(runner, tmp_path):
    """The file's own warnings (an angle over a full turn in a radian file) go to standard error
    as FILE:LINE:COL: key: warning: ..., and into the JSON's warnings, by every command that reads
    the file; the commands still succeed."""
    from pathlib import Path

    text = Path(FIVEBAR_A).read_text(encoding="utf-8")
    assert text.count("theta: 0.587204") == 1
    text = text.replace("theta: 0.587204", "theta: 33.6")
    bad = tmp_path / "deg.yaml"
    bad.write_text(text, encoding="utf-8")
    at = text.index("theta: 33.6") + len("theta: ")
    line, col = text[:at].count("\n") + 1, at - text.rfind("\n", 0, at)
    where = f"{bad}:{line}:{col}: limbs[0].joints[0].theta: warning: 33.6 rad is more than a full turn"
    for args in (
        ["validate", str(bad)],
        ["analyze", str(bad)],
        ["analyze", str(bad), "-f", "json"],
        ["matrices", str(bad)],
        ["sweep", str(bad), "--vary", "j1=33.6:33.7:2"],
    ):
        out = runner.invoke(app, args)
        assert out.exit_code == 0, (args, out.output)
        assert out.stderr.count(where) == 1, (args, out.stderr)
    data = _strict_json(runner.invoke(app, ["analyze", str(bad), "-f", "json"]).stdout)
    assert data["warnings"][0].startswith("limbs[0].joints[0].theta: 33.6 rad is more than a full turn")
    clean = runner.invoke(app, ["analyze", FIVEBAR_A, "-f", "json"])
    assert "warning" not in clean.stderr
