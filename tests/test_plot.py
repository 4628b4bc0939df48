"""Pictures, rendered headless: valid images of the expected size, and ellipses that are the
projections of the eigen-decomposition (read back from the drawn artists, not from pixels)."""

from __future__ import annotations

import csv
import math
import re
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose
from typer.testing import CliRunner

import manipcli
from manipcli.cli import app

from conftest import ROOT, SPECS
from mechanisms import stewart, two_finger_point_grasp

pytest.importorskip("matplotlib")

from matplotlib.image import imread  # noqa: E402

from manipcli.errors import OutputError  # noqa: E402
from manipcli.figure import MISSING_MATPLOTLIB, PlotError, parse_size, save_figure  # noqa: E402
from manipcli.picture import DEFAULT_ELLIPSES, parse_ellipses, parse_scales, plot_mechanisms  # noqa: E402
from manipcli.sweepmap import plot_sweep  # noqa: E402

FIVEBAR = [str(SPECS / f"fivebar_{c}.yaml") for c in "abc"]
DRAWN = ("kinematic", "active_force", "passive_force")
INDEX_NAMES = (
    "kinematic",
    "active_force",
    "passive_force",
    "kinematic_active",
    "kinematic_passive",
    "force_worst_optimized",
)


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


@pytest.fixture(scope="module")
def fivebar_results():
    return [manipcli.analyze(f) for f in FIVEBAR]


# --- reading pictures back --------------------------------------------------------------------


def png_size(path: Path) -> tuple[int, int]:
    """Width and height from the IHDR chunk (after the 8-byte signature, length and type)."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG file"
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def assert_png(path: Path, size: tuple[int, int]) -> None:
    assert png_size(path) == size
    pixels = imread(path)
    assert pixels.shape[:2] == (size[1], size[0])
    assert float(pixels[..., :3].var()) > 0, "the image is blank"


def by_gid(ax, gid: str):
    found = [a for a in ax.get_children() if a.get_gid() == gid]
    assert len(found) == 1, f"{len(found)} artists with gid {gid!r}"
    return found[0]


def gids(ax, prefix: str) -> list:
    return [a for a in ax.get_children() if (a.get_gid() or "").startswith(prefix)]


def drawn_shape(ellipse) -> np.ndarray:
    """The shape matrix ``R diag(a^2, b^2) R^T`` of a matplotlib Ellipse patch."""
    a, b = ellipse.get_width() / 2, ellipse.get_height() / 2
    t = math.radians(ellipse.get_angle())
    R = np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])
    return R @ np.diag([a * a, b * b]) @ R.T


def projected(ix, rows: slice) -> np.ndarray:
    """``P E P^T`` with ``E = sum_k task_k task_k^T``, written out again here."""
    E = sum((np.outer(v, v) for v in ix.task), np.zeros((ix.task.shape[1],) * 2))
    return E[rows, rows]


# --- the mechanism with its ellipses ----------------------------------------------------------


@pytest.mark.parametrize("case", [0, 1, 2], ids=["a", "b", "c"])
def test_planar_ellipses_are_the_projected_eigen_decomposition(fivebar_results, case):
    r = fivebar_results[case]
    scales = {"kinematic": 0.3, "active_force": 0.2, "passive_force": 0.15}
    fig = plot_mechanisms([r], ellipses=DRAWN, scale=scales)
    (ax,) = fig.axes
    p = r.kinematics.object_point[:2]
    for name in DRAWN:
        ix, s = r[name], scales[name]
        # the principal directions carry the eigenvalues (identity weights): |task_k| = sqrt(lambda_k)
        assert_allclose(np.linalg.norm(ix.task, axis=1), np.sqrt(ix.eigenvalues), rtol=1e-9, atol=1e-12)
        ell = by_gid(ax, f"ellipse:{name}")
        assert_allclose(ell.get_center(), p, atol=1e-12)
        S = projected(ix, slice(0, 2))
        assert_allclose(drawn_shape(ell), s * s * S, rtol=1e-9, atol=1e-12)
        mu = np.linalg.eigvalsh(S)[::-1]
        assert_allclose(sorted([ell.get_width() / 2, ell.get_height() / 2], reverse=True), s * np.sqrt(mu), rtol=1e-9)
        # each principal vector's translational part, drawn as a diameter through p
        for k, v in enumerate(ix.task):
            if not np.any(v):
                continue
            xs, ys = by_gid(ax, f"semi-axis:{name}:{k}").get_data()
            ends = np.column_stack([xs, ys])
            assert_allclose(0.5 * (ends[0] + ends[1]), p, atol=1e-12)
            assert_allclose(np.abs(0.5 * (ends[1] - ends[0])), s * np.abs(v[:2]), rtol=1e-9, atol=1e-12)
    # the infinite passive direction: a line through p along the translational part of infinite_task
    (u,) = r["passive_force"].infinite_task
    assert r["passive_force"].infinite == 1
    xs, ys = by_gid(ax, "infinite:passive_force:0").get_data()
    d = np.array([xs[1] - xs[0], ys[1] - ys[0]])
    assert abs(d[0] * u[1] - d[1] * u[0]) <= 1e-9 * np.linalg.norm(d) * np.linalg.norm(u[:2])
    assert abs((xs[0] - p[0]) * u[1] - (ys[0] - p[1]) * u[0]) <= 1e-9
    lo, hi = np.array(ax.get_xlim()), np.array(ax.get_ylim())
    assert lo[0] - 1e-9 <= min(xs) and max(xs) <= lo[1] + 1e-9 and hi[0] - 1e-9 <= min(ys) <= max(ys) <= hi[1] + 1e-9
    assert not gids(ax, "infinite:kinematic") and not gids(ax, "infinite:active_force")


def test_side_by_side_panels_share_scales_and_limits(fivebar_results):
    fig = plot_mechanisms(fivebar_results)
    axes = fig.axes
    assert len(axes) == 3
    assert all(ax.get_xlim() == axes[0].get_xlim() and ax.get_ylim() == axes[0].get_ylim() for ax in axes)
    for name in DRAWN:
        scales = []
        for ax, r in zip(axes, fivebar_results, strict=True):
            S = projected(r[name], slice(0, 2))
            scales.append(math.sqrt(np.linalg.eigvalsh(drawn_shape(by_gid(ax, f"ellipse:{name}")))[-1] / np.linalg.eigvalsh(S)[-1]))
        assert_allclose(scales, scales[0], rtol=1e-9)
        assert f"{name} ×{scales[0]:g}" in [t.get_text() for t in fig.legends[0].get_texts()]
    # actuated joints are filled, passive ones white (case a: j1 and j5 actuated)
    ax = axes[0]
    assert by_gid(ax, "joint:j1").get_markerfacecolor() == "black"
    assert by_gid(ax, "joint:j2").get_markerfacecolor() == "white"
    assert by_gid(axes[2], "joint:j2").get_markerfacecolor() == "black"


def test_spatial_ellipsoids_lie_on_the_projected_ellipsoid():
    r = manipcli.analyze(stewart())
    for part, rows in (("translation", slice(0, 3)), ("rotation", slice(3, 6))):
        fig = plot_mechanisms([r], ellipses=("kinematic", "active_force"), scale=0.25, part=part)
        (ax,) = fig.axes
        assert ax.name == "3d"
        p = r.kinematics.object_point
        for name in ("kinematic", "active_force"):
            S = 0.25**2 * projected(r[name], rows)
            mu = np.linalg.eigvalsh(S)
            curves = gids(ax, f"ellipse:{name}:")
            assert len(curves) == 3
            for line in curves:
                pts = np.column_stack(line.get_data_3d()) - p
                q = np.einsum("ij,jk,ik->i", pts, np.linalg.inv(S), pts)
                assert_allclose(q, 1.0, rtol=1e-8)  # every drawn point is on the ellipsoid's surface
            radii = np.linalg.norm(np.vstack([np.column_stack(c.get_data_3d()) for c in curves]) - p, axis=1)
            assert_allclose([radii.min(), radii.max()], np.sqrt([mu[0], mu[-1]]), rtol=1e-6)


def test_degenerate_and_infinite_ellipses_in_a_grasp():
    """Two fingers with points contacts: one finite kinematic eigenvalue (a segment) and two
    infinite directions of kinematic_passive, drawn as lines through p."""
    r = manipcli.analyze(two_finger_point_grasp(passive_tip=True))
    fig = plot_mechanisms([r], ellipses=("kinematic", "kinematic_passive"), scale=1.0)
    (ax,) = fig.axes
    ell = by_gid(ax, "ellipse:kinematic")
    S = projected(r["kinematic"], slice(0, 2))
    assert_allclose(drawn_shape(ell), S, rtol=1e-9, atol=1e-12)
    # a segment: the minor axis is the square root of a round-off eigenvalue, about sqrt(eps)
    assert min(ell.get_width(), ell.get_height()) <= 1e-7 * max(ell.get_width(), ell.get_height())
    lines = gids(ax, "infinite:kinematic_passive:")
    assert len(lines) == r["kinematic_passive"].infinite == 2
    for line, u in zip(lines, r["kinematic_passive"].infinite_task, strict=True):
        xs, ys = line.get_data()
        d = np.array([xs[1] - xs[0], ys[1] - ys[0]])
        assert abs(d[0] * u[1] - d[1] * u[0]) <= 1e-9 * np.linalg.norm(d)


def test_mechanism_pictures_in_three_formats(tmp_path, runner):
    png, svg, pdf = tmp_path / "five.png", tmp_path / "one.svg", tmp_path / "one.pdf"
    out = runner.invoke(app, ["plot", *FIVEBAR, "-o", str(png)])
    assert out.exit_code == 0, out.output
    assert_png(png, (3 * 675, 720))  # 4.5 x 4.8 inches per panel at 150 dpi
    out = runner.invoke(app, ["plot", FIVEBAR[1], "-o", str(svg), "--ellipse", "all", "--scale", "0.2"])
    assert out.exit_code == 0, out.output
    text = svg.read_text(encoding="utf-8")
    assert text.lstrip().startswith("<?xml") and "<svg" in text and "<path" in text
    assert 'width="324pt" height="345.6pt"' in text  # 4.5 x 4.8 inches
    out = runner.invoke(app, ["plot", FIVEBAR[2], "-o", str(pdf), "--size", "5,4", "--no-labels", "--no-info"])
    assert out.exit_code == 0, out.output
    data = pdf.read_bytes()
    assert data.startswith(b"%PDF-") and re.search(rb"/MediaBox \[ ?0 0 360 288 ?\]", data) and len(data) > 2000
    png2 = tmp_path / "small.png"
    out = runner.invoke(app, ["plot", FIVEBAR[0], "-o", str(png2), "--size", "4x3", "--dpi", "80", "-e", "none"])
    assert out.exit_code == 0, out.output
    assert_png(png2, (320, 240))


def test_spatial_picture(tmp_path):
    fig = plot_mechanisms([stewart(), two_finger_point_grasp()], ellipses=("kinematic", "passive_force"))
    out = save_figure(fig, tmp_path / "mixed.png", dpi=60)
    assert_png(out, (round(9 * 60), round(4.8 * 60)))
    assert [ax.name for ax in fig.axes] == ["3d", "rectilinear"]


def test_the_readme_picture_is_the_tools_output():
    image = ROOT / "docs" / "fivebar_cases.png"
    assert_png(image, (3 * 675, 720))
    assert "docs/fivebar_cases.png" in (ROOT / "README.md").read_text(encoding="utf-8")
    assert "docs/fivebar_cases.png" in (ROOT / "Makefile").read_text(encoding="utf-8")


# --- sweeps -----------------------------------------------------------------------------------

NX, NY = 6, 4
UNREACHABLE = {(4, 2), (5, 2), (4, 3), (5, 3)}
NO_CONVERGENCE = {(1, 3)}
STATS = ("min", "max", "isotropy", "volume", "zero", "infinite", "eigenvalues")


def sweep_rows(joints=("j1", "j5"), *, solved: tuple[str, ...] = (), layers: int = 1) -> list[dict[str, str]]:
    """A synthetic sweep in the format of ``manip sweep``: a grid of two joints (of three with
    ``layers > 1``), a corner of unreachable points and one that did not converge (empty numeric
    cells). With ``solved``, the joint columns also hold passive joints that the closure solved
    for (a distinct value at every point), and the failed points keep the closure's last
    iterate (joint values and position), as ``manip sweep`` writes them."""
    rows = []
    for c in range(layers):
        for b in range(NY):
            for a in range(NX):
                bad = (a, b) in UNREACHABLE or (a, b) in NO_CONVERGENCE
                status = "unreachable" if (a, b) in UNREACHABLE else "no_convergence" if bad else "ok"
                k = len(rows)
                row = {"point": str(k)}
                values = (0.3 + 0.1 * a, 2.2 + 0.05 * b, 0.0 + c)
                for name, v in zip(joints, values, strict=False):
                    row[name] = f"{v:.6g}"
                for i, name in enumerate(solved):
                    row[name] = repr(math.sin(1.0 + k + 0.37 * i))
                row |= {"status": status, "residual": "", "object.x": "", "object.y": ""}
                position = {"object.x": f"{math.cos(values[0]):.6g}", "object.y": f"{values[1] - 2 + c:.6g}"}
                if bad and solved:
                    row |= {"residual": "0.01", **position}
                lam = (2.0 + a + b, 0.5 + 0.25 * a * b)
                for ix in INDEX_NAMES:
                    for stat in STATS:
                        row[f"{ix}.{stat}"] = ""
                if status == "ok":
                    row |= {"residual": "1e-14", **position}
                    for ix in INDEX_NAMES:
                        hi, lo = max(lam), min(lam)
                        cells = (lo, hi, lo / hi, math.sqrt(lo * hi), 0, int(ix == "passive_force"), f"{hi};{lo}")
                        row |= {f"{ix}.{stat}": str(cell) for stat, cell in zip(STATS, cells, strict=True)}
                rows.append(row)
    return rows


def write_sweep(path: Path, rows: list[dict[str, str]]) -> Path:
    with open(path, "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return path


@pytest.fixture
def sweep_csv(tmp_path) -> Path:
    return write_sweep(tmp_path / "sweep.csv", sweep_rows())


def test_heat_map_over_two_joints(tmp_path, runner, sweep_csv):
    out_png = tmp_path / "map.png"
    out = runner.invoke(app, ["plot-sweep", str(sweep_csv), "-o", str(out_png), "--value", "kinematic.isotropy"])
    assert out.exit_code == 0, out.output
    assert_png(out_png, (900, 720))  # 6 x 4.8 inches at 150 dpi

    fig = plot_sweep(sweep_csv, value="active_force.min")
    ax = fig.axes[0]
    Z = by_gid(ax, "value").get_array()
    status = by_gid(ax, "status").get_array()
    assert Z.shape == (NY, NX) and status.shape == (NY, NX)
    rows = sweep_rows()
    for row in rows:
        k = int(row["point"])
        a, b = k % NX, k // NX
        if row["status"] == "ok":
            assert not np.ma.is_masked(Z[b, a]) and Z[b, a] == pytest.approx(float(row["active_force.min"]))
            assert np.ma.is_masked(status[b, a])
        else:
            assert np.ma.is_masked(Z[b, a])
            assert status[b, a] == (1 if (a, b) in UNREACHABLE else 2)
    assert ax.get_xlabel() == "j1" and ax.get_ylabel() == "j5"
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == ["unreachable (4)", "no convergence (1)"]


def test_heat_map_from_rows_in_memory_and_swapped_axes():
    rows = [{k: (None if v == "" else v) for k, v in row.items()} for row in sweep_rows()]
    fig = plot_sweep(rows, value="kinematic.volume", x="j5", y="j1", log=True)
    ax = fig.axes[0]
    Z = by_gid(ax, "value").get_array()
    assert Z.shape == (NX, NY)
    assert Z[0, 0] == pytest.approx(float(sweep_rows()[0]["kinematic.volume"]))
    assert ax.get_xlabel() == "j5"


def test_workspace_map(tmp_path, runner, sweep_csv):
    out_svg = tmp_path / "ws.svg"
    out = runner.invoke(app, ["plot-sweep", str(sweep_csv), "-o", str(out_svg), "--workspace", "--value", "passive_force.isotropy"])
    assert out.exit_code == 0, out.output
    assert "<svg" in out_svg.read_text(encoding="utf-8")
    fig = plot_sweep(sweep_csv, value="passive_force.isotropy", workspace=True)
    ax = fig.axes[0]
    art = by_gid(ax, "value")
    ok = [r for r in sweep_rows() if r["status"] == "ok"]
    assert_allclose(art.get_offsets(), [[float(r["object.x"]), float(r["object.y"])] for r in ok])
    assert_allclose(art.get_array(), [float(r["passive_force.isotropy"]) for r in ok])
    note = [t.get_text() for t in ax.texts]
    assert note == ["not shown (no position): 4 unreachable, 1 no convergence"]


def test_sweep_of_one_joint_is_a_curve(tmp_path):
    rows = [r for r in sweep_rows(joints=("j1",)) if int(r["point"]) < NX]
    fig = plot_sweep(rows, value="kinematic.max")
    out = save_figure(fig, tmp_path / "curve.pdf")
    assert out.read_bytes().startswith(b"%PDF-")
    xs, ys = by_gid(fig.axes[0], "value").get_data()
    assert_allclose(xs, [0.3 + 0.1 * a for a in range(NX)])


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--value", "kinematic.speed"], "--value kinematic.speed: no such column"),
        (["--value", "kinematic.eigenvalues"], "holds no numbers"),
        (["--x", "j1", "--y", "j9"], "--y j9: not a joint of"),
        (["--x", "j1"], "--x: name the joints of both axes (--x and --y), or of neither"),
        (["--x", "j1", "--y", "j1"], "--y j1: the horizontal and the vertical axis name the same joint"),
    ],
)
def test_sweep_errors_are_messages(tmp_path, runner, sweep_csv, args, message):
    out = runner.invoke(app, ["plot-sweep", str(sweep_csv), "-o", str(tmp_path / "x.png"), *args])
    # a value that names no column or joint of the sweep is a usage error (2), the rest the file's (1)
    usage = message.startswith("--")
    assert out.exit_code == (2 if usage else 1), out.output
    prefix = "manip plot-sweep: error: " if usage else f"{sweep_csv}: error: "
    assert message in out.stderr and out.stderr.startswith(prefix)
    assert "Traceback" not in out.output and not (tmp_path / "x.png").exists()


def test_a_sweep_of_three_joints_needs_axes(tmp_path, runner):
    path = write_sweep(tmp_path / "three.csv", sweep_rows(joints=("j1", "j5", "j4"), layers=2))
    out = runner.invoke(app, ["plot-sweep", str(path), "-o", str(tmp_path / "x.png")])
    assert out.exit_code == 1 and "varies 3 joint(s) (j1, j5, j4)" in out.stderr, out.output
    out = runner.invoke(app, ["plot-sweep", str(path), "-o", str(tmp_path / "x.png"), "--x", "j1", "--y", "j5"])
    assert out.exit_code == 1 and "several points share the same (j1, j5): the sweep also varies j4" in out.stderr
    out = runner.invoke(app, ["plot-sweep", str(path), "-o", str(tmp_path / "x.png"), "--workspace"])
    assert out.exit_code == 0, out.output
    path = write_sweep(tmp_path / "flat.csv", sweep_rows(joints=("j1", "j5", "j4")))  # j4 constant
    out = runner.invoke(app, ["plot-sweep", str(path), "-o", str(tmp_path / "y.png")])
    assert out.exit_code == 0, out.output


def test_the_varied_joints_are_found_among_the_solved_ones(tmp_path):
    """``manip sweep`` lists every joint (varied and solved) between ``point`` and ``status``,
    and keeps the last iterate of points that failed: the grid is found, and failed points with
    a position are marked in the workspace."""
    rows = sweep_rows(joints=("j1", "j5"), solved=("j2", "j4", "j3"))
    path = write_sweep(tmp_path / "full.csv", [{k: r[k] for k in ("point", "j1", "j2", "j5", "j4", "j3")} | r for r in rows])
    with open(path, newline="", encoding="utf-8") as fh:
        assert next(csv.reader(fh))[:7] == ["point", "j1", "j2", "j5", "j4", "j3", "status"]
    ax = plot_sweep(path, value="kinematic.max").axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("j1", "j5")
    assert by_gid(ax, "value").get_array().shape == (NY, NX)
    fig = plot_sweep(path, value="kinematic.max", workspace=True)
    ax = fig.axes[0]
    (marks,) = gids(ax, "status:unreachable")
    assert len(marks.get_offsets()) == len(UNREACHABLE) and not ax.texts
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["unreachable (4)", "no convergence (1)"]
    one = [r for r in sweep_rows(joints=("j1",), solved=("j2",)) if int(r["point"]) < NX]
    xs, _ = by_gid(plot_sweep(one).axes[0], "value").get_data()
    assert_allclose(xs, [0.3 + 0.1 * a for a in range(NX)])


# --- errors and the optional dependency -------------------------------------------------------


def test_missing_matplotlib_is_a_message(monkeypatch, tmp_path, runner, sweep_csv):
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # `import matplotlib` now raises ImportError
    for args in (["plot", FIVEBAR[0], "-o", str(tmp_path / "x.png")], ["plot-sweep", str(sweep_csv), "-o", str(tmp_path / "y.png")]):
        out = runner.invoke(app, args)
        assert out.exit_code == 1, out.output
        assert MISSING_MATPLOTLIB in out.stderr and "Traceback" not in out.output
    assert MISSING_MATPLOTLIB == "matplotlib is not installed: pip install 'manipcli[plot]'"
    with pytest.raises(PlotError, match="matplotlib is not installed"):
        plot_sweep(sweep_csv)


@pytest.mark.parametrize(
    ("args", "code", "message"),
    [
        (["-o", "x.jpg"], 2, ".png, .svg or .pdf"),
        (["-o", "x.png", "--ellipse", "kinematics"], 2, "unknown index 'kinematics'"),
        (["-o", "x.png", "--scale", "kinematic=-1"], 2, "positive"),
        (["-o", "x.png", "--size", "big"], 2, "WIDTH,HEIGHT"),
        (["-o", "x.png", "--part", "rotation"], 2, "rotational part of a planar twist"),
        (["-o", "nowhere/x.png"], 1, "nowhere/x.png: error: cannot write the output: No such file or directory"),
    ],
)
def test_plot_errors(tmp_path, runner, monkeypatch, args, code, message):
    monkeypatch.chdir(tmp_path)
    out = runner.invoke(app, ["plot", FIVEBAR[0], *args])
    assert out.exit_code == code, out.output
    assert message in out.output and "Traceback" not in out.output


@pytest.mark.parametrize(
    ("text", "size"),
    [(None, None), ("5,4", (5.0, 4.0)), ("4x3", (4.0, 3.0)), ("4X3.5", (4.0, 3.5)), (" 6 , 4.8 ", (6.0, 4.8)),
     ("100,0.5", (100.0, 0.5))],
)
def test_parse_size(text, size):
    assert parse_size(text) == size


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("big", "expected WIDTH,HEIGHT in inches, got 'big'"),
        ("5", "expected WIDTH,HEIGHT in inches, got '5'"),
        ("1,2,3", "expected WIDTH,HEIGHT in inches, got '1,2,3'"),
        ("", "expected WIDTH,HEIGHT in inches, got ''"),
        ("0,4", "width and height must be between 0 and 100 inches"),
        ("5,-1", "width and height must be between 0 and 100 inches"),
        ("101,4", "width and height must be between 0 and 100 inches"),
        ("nan,4", "width and height must be between 0 and 100 inches"),
        ("inf,4", "width and height must be between 0 and 100 inches"),
    ],
)
def test_parse_size_rejects(text, message):
    with pytest.raises(ValueError, match=re.escape(message)) as info:
        parse_size(text)
    assert str(info.value) == message


def test_parse_ellipses():
    assert parse_ellipses(None) == parse_ellipses([]) == DEFAULT_ELLIPSES == DRAWN
    assert parse_ellipses(["none"]) == ()
    assert parse_ellipses(["all"]) == INDEX_NAMES
    assert parse_ellipses(["passive_force, kinematic", "kinematic", ",active_force,"]) == (
        "passive_force",
        "kinematic",
        "active_force",
    )
    assert parse_ellipses(["kinematic_passive", "all"])[:2] == ("kinematic_passive", "kinematic")
    assert parse_ellipses(["none,kinematic"]) == ("kinematic",)


@pytest.mark.parametrize("values", [["kinematics"], ["kinematic", "Kinematic"], ["all,speed"]])
def test_parse_ellipses_rejects(values):
    with pytest.raises(ValueError, match=r"^unknown index '\w+'; choose among kinematic, .*, all, none$") as info:
        parse_ellipses(values)
    assert "--" not in str(info.value)


def test_parse_scales():
    assert parse_scales(None) is None and parse_scales([]) is None
    assert parse_scales(["kinematic=0.2", "active_force=3"]) == {"kinematic": 0.2, "active_force": 3.0}
    assert parse_scales(["0.5"]) == dict.fromkeys(INDEX_NAMES, 0.5)
    both = parse_scales(["kinematic=0.2", "0.5", "1e-3"])  # the last common number wins
    assert both == {**dict.fromkeys(INDEX_NAMES, 1e-3), "kinematic": 0.2}


@pytest.mark.parametrize(
    ("values", "message"),
    [
        (["big"], "expected a number or INDEX=NUMBER, got 'big'"),
        (["kinematic="], "expected a number or INDEX=NUMBER, got 'kinematic='"),
        (["kinematic=-1"], "a scale must be a positive number, got 'kinematic=-1'"),
        (["0"], "a scale must be a positive number, got '0'"),
        (["inf"], "a scale must be a positive number, got 'inf'"),
        (["nan"], "a scale must be a positive number, got 'nan'"),
        (["speed=1"], "unknown index 'speed'; choose among " + ", ".join(INDEX_NAMES)),
    ],
)
def test_parse_scales_rejects(values, message):
    with pytest.raises(ValueError) as info:
        parse_scales(values)
    assert str(info.value) == message


@pytest.mark.parametrize(
    ("args", "flag"), [(["--size", "big"], "--size"), (["-e", "speed"], "--ellipse"), (["--scale", "0"], "--scale")]
)
def test_the_cli_names_the_option_of_a_bad_value(tmp_path, runner, args, flag):
    out = runner.invoke(app, ["plot", FIVEBAR[0], "-o", str(tmp_path / "x.png"), *args])
    assert out.exit_code == 2, out.output
    assert out.stderr.startswith(f"manip plot: error: {flag}: ")
    assert not (tmp_path / "x.png").exists()


def test_a_missing_directory_is_an_output_error(tmp_path):
    fig = plot_sweep(sweep_rows(), value="kinematic.min")
    with pytest.raises(OutputError, match="cannot write the output: No such file or directory"):
        save_figure(fig, tmp_path / "nowhere" / "map.svg")
    assert not (tmp_path / "nowhere").exists()


@pytest.mark.parametrize("fmt", ["svg", "pdf"])
def test_saved_vector_images_are_reproducible(tmp_path, fmt):
    one, two = tmp_path / f"one.{fmt}", tmp_path / f"two.{fmt}"
    assert save_figure(plot_sweep(sweep_rows()), one) == one.resolve()
    save_figure(plot_sweep(sweep_rows()), two)
    assert one.read_bytes() == two.read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == [one.name, two.name]  # no temporary file left


def test_an_invalid_mechanism_file_is_reported_at_its_position(tmp_path, runner):
    bad = tmp_path / "bad.yaml"
    bad.write_text((SPECS / "fivebar_a.yaml").read_text().replace("a: 1.092033", "a: oops"))
    out = runner.invoke(app, ["plot", str(bad), FIVEBAR[1], "-o", str(tmp_path / "x.png")])
    assert out.exit_code == 1 and f"{bad}:" in out.stderr and "limbs[0].joints[0].a" in out.stderr
    assert not (tmp_path / "x.png").exists()


def test_the_cli_does_not_import_matplotlib():
    code = "import sys, manipcli.cli; print('matplotlib' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "False"
