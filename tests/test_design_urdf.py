"""``manip design --param`` on joints of the URDF form: a ``convention: urdf`` limb's
``origin.x|y|z|roll|pitch|yaw`` and ``axis.x|y|z``, and the joints of a limb read from a URDF
file (``urdf:``), by the names the URDF gives them. Checked against the same mechanism written
with DH rows (the same designs, the same rows), against the closed form of the two-link arm's
GCI (Gosselin and Angeles), and for the errors of keys a joint's form does not have."""

from __future__ import annotations

import csv
import io
import math
import pathlib

import pytest
import yaml
from test_design import gci_closed_form
from typer.testing import CliRunner

from manipcli.cli import app
from manipcli.design import Param, ParamError, ParamMismatch, design_rows, designed, urdf_written
from manipcli.sweep import Vary

from conftest import SPECS

runner = CliRunner()
TURN, HALF = 2 * math.pi, math.pi

# the arm of specs/two_link_design.yaml (l1 = 1, l2 = 0.7, at 0.3 and 1.2 rad), its links as
# joint origins: l1 the origin of j2, l2 that of the fixed joint to the hand
URDF_FORM = """\
name: two-link-urdf-form
planar: true
object:
  position: [1.004852530292998, 0.9937666972841777]
limbs:
  - name: A
    convention: urdf
    joints:
      - {name: j1, type: revolute, actuated: true, axis: [0, 0, 1], theta: 0.3}
      - {name: j2, type: revolute, actuated: true, axis: [0, 0, 1], theta: 1.2, origin: {xyz: [1.0, 0, 0]}}
      - {name: tip, type: fixed, origin: {xyz: [0.7, 0, 0]}, child: hand}
contacts:
  - {name: tip, limb: A, link: hand, type: complete}
"""

URDF = """\
<?xml version="1.0"?>
<robot name="two_link">
  <link name="base"/>
  <link name="upper"/>
  <link name="fore"/>
  <link name="hand"/>
  <joint name="shoulder" type="continuous">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="wrist" type="fixed">
    <parent link="fore"/><child link="hand"/>
    <origin xyz="0.7 0 0" rpy="0 0 0"/>
  </joint>
</robot>
"""

FROM_URDF = """\
name: two-link-from-urdf
planar: true
object:
  position: [1.004852530292998, 0.9937666972841777]
limbs:
  - name: A
    urdf: {file: arm/two_link.urdf, base_link: base, tip_link: hand, prefix: r_}
    q: {shoulder: 0.3, elbow: 1.2}
contacts:
  - {name: tip, limb: A, link: hand, type: complete}
"""

FIELDS = ("points", "closed", "gci", "workspace", "good_fraction")


def _files(tmp_path) -> tuple[str, str]:
    form = tmp_path / "form.yaml"
    form.write_text(URDF_FORM)
    (tmp_path / "arm").mkdir()
    (tmp_path / "arm" / "two_link.urdf").write_text(URDF)
    read = tmp_path / "from_urdf.yaml"
    read.write_text(FROM_URDF)
    return str(form), str(read)


def _assert_same_rows(a, b, rel: float) -> None:
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        assert x.values == y.values
        for key in FIELDS:
            assert getattr(x, key) == pytest.approx(getattr(y, key), rel=rel, abs=1e-14), key
        assert x.mean_volume.keys() == y.mean_volume.keys()
        for name in x.mean_volume:
            assert x.mean_volume[name] == pytest.approx(y.mean_volume[name], rel=rel), name


def _data(path: str) -> dict:
    return yaml.safe_load(pathlib.Path(path).read_text())


def _param(text: str) -> Param:
    return Param.parse(text)


def test_a_link_length_as_a_joint_origin_gives_the_dh_design_s_rows(tmp_path):
    """l2 as ``A.tip.origin.x`` (the fixed joint to the hand, URDF form) and as
    ``A.r_wrist.origin.x`` (the same joint read from a URDF file, named with the limb's prefix)
    give the rows of l2 as ``A.j2.a`` in the DH file, design by design (to 1e-12)."""
    form, read = _files(tmp_path)
    vary = [Vary("j1", 0.0, TURN, 17), Vary("j2", 0.0, HALF, 17)]
    lengths = "=0.5:1:3"
    dh = design_rows(yaml.safe_load((SPECS / "two_link_design.yaml").read_text()), str(SPECS / "two_link_design.yaml"),
                     [_param("A.j2.a" + lengths)], vary, tol=1e-9, task="translation")
    urdf_form = design_rows(_data(form), form, [_param("A.tip.origin.x" + lengths)], vary,
                            tol=1e-9, task="translation")
    renamed = [Vary("r_shoulder", 0.0, TURN, 17), Vary("r_elbow", 0.0, HALF, 17)]
    from_urdf = design_rows(_data(read), read, [_param("A.r_wrist.origin.x" + lengths)], renamed,
                            tol=1e-9, task="translation")
    assert [r.closed for r in dh] == [289] * 3
    _assert_same_rows(urdf_form, dh, 1e-12)
    _assert_same_rows(from_urdf, dh, 1e-12)
    # l1 as the origin of j2 (the two parameters together): the DH design of both links
    both = design_rows(_data(form), form, [_param("A.j2.origin.x=0.8:1.2:2"), _param("A.tip.origin.x=0.6:0.9:2")],
                       vary, tol=1e-9, task="translation")
    want = design_rows(yaml.safe_load((SPECS / "two_link_design.yaml").read_text()), "two_link_design.yaml",
                       [_param("A.j1.a=0.8:1.2:2"), _param("A.j2.a=0.6:0.9:2")], vary, tol=1e-9, task="translation")
    _assert_same_rows(both, want, 1e-12)


def test_the_urdf_form_gci_converges_to_the_closed_form(tmp_path):
    """The two-link arm's GCI at l2 = 1 (``A.tip.origin.x=1``), l1 = 1: 0.361095 by the closed
    form (scipy's quad, tests/test_design.py), within 1e-3 on the 65 x 129 grid; the workspace
    within 0.5 % of 4π l1 l2."""
    form, _ = _files(tmp_path)
    row = design_rows(_data(form), form, [_param("A.tip.origin.x=1:1:1")],
                      [Vary("j1", 0.0, TURN, 65), Vary("j2", 0.0, HALF, 129)], tol=1e-9, task="translation")[0]
    want = gci_closed_form(1, 1)
    assert want == pytest.approx(0.361095, abs=1e-6)
    assert row.closed == row.points and abs(row.gci - want) < 1e-3, row.gci
    assert abs(row.workspace - 4 * math.pi) < 5e-3 * 4 * math.pi


def test_a_spatial_arm_s_origin_and_rpy_keys_are_its_dh_rows():
    """The PUMA 560 written in the URDF form (specs/puma560_urdf.yaml: DH row i's fixed part
    Tz(d_i) Tx(a_i) Rx(α_i) is joint i + 1's origin, xyz [a_i, 0, d_i], rpy [α_i, 0, 0]): a design
    over ``q3.origin.x`` and ``q4.origin.roll`` has the rows of the DH file's design over ``q2.a``
    and ``q3.alpha`` (to 1e-9)."""
    vary = [Vary("q2", -0.9, -0.5, 5), Vary("q3", 0.3, 0.7, 5)]
    dh = design_rows(yaml.safe_load((SPECS / "puma560_standard_rad.yaml").read_text()), "puma560_standard_rad.yaml",
                     [_param("puma.q2.a=0.35:0.5:2"), _param("puma.q3.alpha=-1.5707963267948966:-1.2:2")], vary,
                     tol=1e-9, task="translation")
    urdf = design_rows(yaml.safe_load((SPECS / "puma560_urdf.yaml").read_text()), "puma560_urdf.yaml",
                       [_param("puma.q3.origin.x=0.35:0.5:2"), _param("puma.q4.origin.roll=-1.5707963267948966:-1.2:2")], vary,
                       tol=1e-9, task="translation")
    assert all(r.closed == 25 for r in dh)
    assert len({round(r.gci, 9) for r in dh}) == 4  # the four designs differ
    _assert_same_rows(urdf, dh, 1e-9)


def test_designed_sets_the_origin_and_axis_components():
    data = yaml.safe_load(URDF_FORM)
    out = designed(data, [_param("A.j1.origin.y=0.5:0.5:1"), _param("A.j2.origin.yaw=0.2:0.2:1"), _param("A.j2.axis.z=-1:-1:1")],
                   [0.5, 0.2, -1.0])
    j1, j2 = out["limbs"][0]["joints"][:2]
    assert j1["origin"] == {"xyz": [0.0, 0.5, 0.0]}  # from URDF's default origin
    assert j2["origin"] == {"xyz": [1.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.2]}
    assert j2["axis"] == [0.0, 0.0, -1.0]
    assert "origin" not in data["limbs"][0]["joints"][0]  # the file's data unchanged


def test_a_urdf_limb_is_written_out_in_the_urdf_form(tmp_path):
    """``urdf_written``: the limb read from the URDF file as the loader reads it (its joints
    named with the prefix, q in their values), which loads without the URDF file."""
    _, read = _files(tmp_path)
    out = urdf_written(_data(read), read)
    limb = out["limbs"][0]
    assert limb["convention"] == "urdf" and "urdf" not in limb and "q" not in limb
    assert [j["name"] for j in limb["joints"]] == ["r_shoulder", "r_elbow", "r_wrist"]
    assert limb["joints"][1]["theta"] == 1.2 and limb["joints"][2]["origin"]["xyz"] == [0.7, 0.0, 0.0]
    assert out["length_unit"] == "m"
    plain = yaml.safe_load(URDF_FORM)
    assert urdf_written(plain, "x.yaml") is plain  # no URDF limb: the data itself


def test_param_names_with_urdf_keys_parse():
    p = Param.parse("A.j2.origin.x=0.5:1:3")
    assert (p.limb, p.joint, p.key, p.name) == ("A", "j2", "origin.x", "A.j2.origin.x")
    assert Param.parse("A.my.joint.origin.roll=0:1:2").joint == "my.joint"
    assert (Param.parse("A.my.joint.a=0:1:2").joint, Param.parse("A.base.x=0:1:2").joint) == ("my.joint", None)
    assert Param.parse("A.j2.axis.z=0:1:2").key == "axis.z"
    with pytest.raises(ParamError, match="or of the URDF form origin.x"):
        Param.parse("A.j2.origin.w=0:1:2")


@pytest.mark.parametrize(
    "which, param, where, words",
    [
        ("form", "A.j2.a=0.5:1:2", "form.yaml:10:9: limbs[0].joints[1]: ",
         "'j2' is a joint of a `convention: urdf` limb, placed by `origin` and `axis`: its keys are origin.x"),
        ("form", "A.j2.theta=0:1:2", "form.yaml:10:76: limbs[0].joints[1].theta: ", "theta is the joint variable of 'j2'"),
        ("form", "A.tip.axis.z=0:1:2", "form.yaml:11:9: limbs[0].joints[2]: ", "'tip' is a fixed joint, which has no axis"),
        ("form", "A.j9.origin.x=0:1:2", "form.yaml:9:7: limbs[0].joints: ", "limb 'A' has no joint 'j9' (joints: j1, j2, tip)"),
        ("form", "A.j2.axis.y=0:1:2", "form.yaml: error: ", "the design A.j2.axis.y = 1 is not a valid mechanism"),
        ("dh", "A.j2.origin.x=0.5:1:2", "two_link_design.yaml:17:9: limbs[0].joints[1]: ",
         "'j2' is a DH joint (placed by theta, d, a and alpha): its keys are a, d, alpha, not 'origin.x'"),
        ("read", "A.elbow.origin.x=0.5:1:2", "from_urdf.yaml:7:11: limbs[0].urdf: ",
         "limb 'A' has no joint 'elbow' (joints: r_shoulder, r_elbow, r_wrist)"),
        ("read", "A.r_elbow.a=0.5:1:2", "from_urdf.yaml:7:11: limbs[0].urdf: ",
         "'r_elbow' is a joint of a limb read from a URDF file (`urdf`), placed by `origin` and `axis`"),
    ],
)
def test_keys_a_joint_s_form_does_not_have_are_errors_at_their_place(tmp_path, which, param, where, words):
    """Exit 1, ``file:line:col: key: message`` at the joint (its key, for its variable; the
    limb's ``urdf`` for a limb read from a URDF file), and nothing written with -o."""
    form, read = _files(tmp_path)
    file = {"form": form, "read": read, "dh": str(SPECS / "two_link_design.yaml")}[which]
    joint = "r_shoulder" if which == "read" else "j1"
    out_file = tmp_path / "out.csv"
    out = runner.invoke(app, ["design", file, "--param", param, "--vary", f"{joint}=0:1:3", "-o", str(out_file)])
    assert out.exit_code == 1, out.output
    assert "Traceback" not in out.stderr
    line = out.stderr.strip().splitlines()[0]
    assert line.startswith(file.rsplit("/", 1)[0] + "/" + where) and words in line, line
    assert not out_file.exists()


def test_the_command_runs_a_design_of_a_urdf_limb(tmp_path):
    """The URDF path is read against the mechanism file's directory (not the working
    directory); the CSV names the parameter as given."""
    _, read = _files(tmp_path)
    out = runner.invoke(app, ["design", read, "--param", "A.r_wrist.origin.x=0.5:1:2", "--vary", "r_shoulder=0:6.283185307179586:9",
                              "--vary", "r_elbow=0:3.141592653589793:9", "--task", "translation"])
    assert out.exit_code == 0, out.output
    rows = list(csv.DictReader(io.StringIO(out.stdout)))
    assert [r["A.r_wrist.origin.x"] for r in rows] == ["0.5", "1.0"]
    assert all(r["closed"] == "81" for r in rows)
    assert float(rows[1]["workspace"]) > float(rows[0]["workspace"])


def test_param_mismatch_is_an_analysis_error_with_its_path():
    with pytest.raises(ParamMismatch) as info:
        designed(yaml.safe_load(URDF_FORM), [_param("A.j2.d=0:1:2")], [0.5])
    assert info.value.path == ("limbs", 0, "joints", 1) and "not the DH key 'd'" in info.value.reason
