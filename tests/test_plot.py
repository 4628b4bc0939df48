"""Pictures, rendered headless: valid images of the expected size, and ellipses that are the
projections of the eigen-decomposition (read back from the drawn artists, not from pixels)."""

from __future__ import annotations

import csv
import importlib.metadata
import io
import itertools
import json
import math
import re
import shlex
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose
from typer.testing import CliRunner

import manipcli
from manipcli.cli import app

from conftest import ROOT, SPEC_FILES, SPECS
from mechanisms import stewart, two_finger_point_grasp

pytest.importorskip("matplotlib")

from matplotlib.image import imread  # noqa: E402

from manipcli.errors import OutputError  # noqa: E402
from manipcli.figure import PlotError, install_hint, parse_size, save_figure  # noqa: E402
from manipcli.picture import DEFAULT_ELLIPSES, label_extent, parse_ellipses, parse_scales, plot_mechanisms  # noqa: E402
from manipcli.sweep import SWEEP_FORMATS  # noqa: E402
from manipcli.sweepmap import plot_sweep, read_sweep, sweep_units  # noqa: E402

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


# --- what the picture shows, read from its artists ------------------------------------------

ALL_SPECS = SPEC_FILES


def drawn(fig):
    """The figure drawn (3D artists projected), and a renderer to measure what was drawn."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw_without_rendering()
    return renderer


def overlap(a, b) -> float:
    return max(0.0, min(a.x1, b.x1) - max(a.x0, b.x0)) * max(0.0, min(a.y1, b.y1) - max(a.y0, b.y0))


def joint_labels(ax) -> dict[str, object]:
    """Each name written in a panel, but for ``p`` and the eigenvalues, with its text (a label
    lists the joints drawn at one point, separated by commas)."""
    out = {}
    for t in ax.texts:
        if t.get_gid() != "eigenvalues" and t.get_text() not in ("", "p"):
            for name in t.get_text().split(", "):
                assert name not in out, f"{name} labelled twice"
                out[name] = t
    return out


@pytest.mark.parametrize("spec", ALL_SPECS, ids=[p.stem for p in ALL_SPECS])
def test_every_joint_is_labelled_in_full_beside_its_marker(spec):
    """Every joint's whole name is written once, next to its marker and not under it nor under
    another joint's, and no two labels run over each other (the Stewart platform's ``l4`` was
    drawn from the marker's centre and read ``4``; co-located joints lost their names)."""
    r = manipcli.analyze(spec)
    fig = plot_mechanisms([r])
    renderer = drawn(fig)
    (ax,) = fig.axes
    labels = joint_labels(ax)
    assert sorted(labels) == sorted(j.name for j in r.kinematics.joints)
    markers = {a.get_gid().removeprefix("joint:"): a.get_window_extent(renderer) for a in ax.get_lines()
               if (a.get_gid() or "").startswith("joint:")}
    boxes = {}
    for t in set(labels.values()):
        box = label_extent(t, renderer)
        boxes[t.get_text()] = box
        for name, m in markers.items():
            assert overlap(box, m) == 0, f"{t.get_text()!r} covers the marker of {name}"
    texts = list(boxes)
    for i, a in enumerate(texts):
        for b in texts[:i]:
            assert overlap(boxes[a], boxes[b]) == 0, f"{a!r} and {b!r} overlap"


def test_co_located_joints_share_one_label_and_show_both_kinds():
    """The PUMA's q1 and q2 (and q5, q6) are drawn at one point: one label names them all; where
    an actuated and a passive joint meet, the marker is half filled, and the legend says so."""
    fig = plot_mechanisms([SPECS / "puma560_standard_deg.yaml"])
    (ax,) = fig.axes
    assert {t.get_text() for t in ax.texts if (t.get_gid() or "").startswith("label:")} == {
        "q1, q2", "q3", "q4", "q5, q6"
    }
    assert by_gid(ax, "joint:q1").get_fillstyle() == "full"
    text = (SPECS / "puma560_standard_deg.yaml").read_text().replace(
        "{name: q2, type: revolute, actuated: true", "{name: q2, type: revolute, actuated: false"
    )
    fig = plot_mechanisms([manipcli.analyze(yaml.safe_load(text))])
    (ax,) = fig.axes
    for name in ("q1", "q2"):
        m = by_gid(ax, f"joint:{name}")
        assert (m.get_fillstyle(), m.get_markerfacecolor(), m.get_markerfacecoloralt()) == ("left", "black", "white")
    assert by_gid(ax, "joint:q3").get_fillstyle() == "full"
    assert "actuated and passive joints at one point" in [t.get_text() for t in fig.legends[0].get_texts()]


def test_a_contact_at_a_joint_frames_it_and_leaves_its_kind_visible(fivebar_results):
    """Five-bar b: the contacts sit on j2 (actuated) and j3 (passive). The diamond is drawn
    beneath the joint's marker and larger, so the joint shows filled or white inside it; a
    contact that is at no joint keeps a small diamond on top."""
    ax = plot_mechanisms([fivebar_results[1]]).axes[0]
    for joint, contact, fill in (("j2", "cA", "black"), ("j3", "cB", "white")):
        j, c = by_gid(ax, f"joint:{joint}"), by_gid(ax, f"contact:{contact}")
        assert_allclose(np.ravel(c.get_data()), np.ravel(j.get_data()), atol=1e-12)
        assert j.get_markerfacecolor() == fill
        assert j.get_zorder() > c.get_zorder()
        assert c.get_markersize() > j.get_markersize() + 2 * j.get_markeredgewidth()
    r = manipcli.analyze(two_finger_point_grasp())
    ax = plot_mechanisms([r]).axes[0]
    for c in r.kinematics.contacts:
        marker = by_gid(ax, f"contact:{c.name}")
        assert marker.get_zorder() > max(a.get_zorder() for a in gids(ax, "joint:"))
        assert marker.get_markersize() < by_gid(ax, "joint:l1").get_markersize()


def with_unit(spec: str, unit: str | None):
    data = yaml.safe_load((SPECS / spec).read_text())
    if unit is not None:
        data["length_unit"] = unit
    return manipcli.analyze(data)


def test_axes_carry_the_length_unit():
    fig = plot_mechanisms([with_unit("fivebar_a.yaml", "m"), with_unit("stewart.yaml", "m")])
    planar, spatial = fig.axes
    assert (planar.get_xlabel(), planar.get_ylabel()) == ("x [m]", "y [m]")
    assert (spatial.get_xlabel(), spatial.get_ylabel(), spatial.get_zlabel()) == ("x [m]", "y [m]", "z [m]")
    ax = plot_mechanisms([with_unit("fivebar_b.yaml", None), with_unit("fivebar_c.yaml", "m")]).axes[0]
    assert ax.get_xlabel() == "x (file's unit)" and ax.get_ylabel() == "y (file's unit)"
    with pytest.raises(PlotError, match=r"different units \(in, mm\): panels side by side share one scale"):
        plot_mechanisms([with_unit("fivebar_b.yaml", "mm"), with_unit("fivebar_c.yaml", "in")])


@pytest.mark.parametrize(
    "panels",
    [["fivebar_a.yaml"], ["stewart.yaml"], ["three_finger_soft.yaml", "fivebar_b.yaml"],
     ["puma560_standard_deg.yaml", "stewart.yaml", "door.yaml"]],
    ids=["planar", "spatial", "both", "three-spatial"],
)
@pytest.mark.parametrize("ellipses", [DRAWN, INDEX_NAMES], ids=["default", "all"])
def test_the_eigenvalues_are_written_beside_the_drawing_not_on_it(panels, ellipses):
    """The eigenvalue box lies between the panel's title and its drawing: it overlaps no axes'
    area (a 3D drawing fills its axes), no title, no other panel's box, and stays in the figure."""
    fig = plot_mechanisms([SPECS / p for p in panels], ellipses=ellipses)
    renderer = drawn(fig)
    boxes = []
    for ax in fig.axes:
        (info,) = [t for t in ax.texts if t.get_gid() == "eigenvalues"]
        box = info.get_window_extent(renderer)
        assert all(name in info.get_text() for name in ellipses)
        for other in fig.axes:
            assert overlap(box, other.bbox) == 0, f"{ax.get_title()}: the eigenvalues cover a drawing"
            assert overlap(box, other.title.get_window_extent(renderer)) == 0
        assert box.y0 >= ax.bbox.y1 and box.y1 <= ax.title.get_window_extent(renderer).y0 + 1e-6
        assert fig.bbox.x0 <= box.x0 and box.x1 <= fig.bbox.x1 and box.y1 <= fig.bbox.y1
        boxes.append(box)
    for i, a in enumerate(boxes):
        for b in boxes[:i]:
            assert overlap(a, b) == 0


SPATIAL = [p for p in ALL_SPECS if not yaml.safe_load(p.read_text()).get("planar", False)]


@pytest.mark.parametrize("spec", SPATIAL, ids=[p.stem for p in SPATIAL])
def test_3d_tick_labels_keep_apart(spec):
    """Neighbouring tick labels of each 3D axis are at least 3 points apart (they ran into each
    other at 8 to 11 ticks an axis)."""
    fig = plot_mechanisms([spec])
    renderer = drawn(fig)
    (ax,) = fig.axes
    assert ax.name == "3d"
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        lo, hi = sorted(axis.get_view_interval())
        # the labels as drawn (get_ticklabels() would move them back to where a 2D axis has them)
        labels = [t.label1 for t in axis.majorTicks if lo <= t.get_loc() <= hi and t.label1.get_text()]
        assert len(labels) >= 3
        boxes = [t.get_window_extent(renderer) for t in labels]
        for a, b in itertools.pairwise(boxes):
            gap = max(b.x0 - a.x1, a.x0 - b.x1, b.y0 - a.y1, a.y0 - b.y1) * 72 / fig.dpi
            assert gap >= 3, ([t.get_text() for t in labels], gap)


def test_titles_name_the_mechanisms(fivebar_results):
    fig = plot_mechanisms(fivebar_results)
    assert [ax.get_title() for ax in fig.axes] == ["fivebar-a", "fivebar-b", "fivebar-c"]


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
                        if ix == "passive_force":  # one infinite eigenvalue besides the two finite ones
                            cells = (lo, "inf", 0.0, "inf", 0, 1, f"{hi};{lo}")
                        else:
                            cells = (lo, hi, math.sqrt(lo / hi), math.sqrt(lo * hi), 0, 0, f"{hi};{lo}")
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
    # the axes are the user's choice: a usage error (2), which says how to slice
    assert out.exit_code == 2 and "varies 3 joint(s) (j1, j5, j4)" in out.stderr, out.output
    assert "--at JOINT=VALUE" in out.stderr
    out = runner.invoke(app, ["plot-sweep", str(path), "-o", str(tmp_path / "x.png"), "--x", "j1", "--y", "j5"])
    assert out.exit_code == 2 and "several points share the same (j1, j5): the sweep also varies j4" in out.stderr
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


# --- every format that manip sweep writes ------------------------------------------------------

SWEEPS = {
    # two joints across the five-bar's unreachable hole, one joint, and a spatial grid (object.z)
    "grid": ("fivebar_a.yaml", ["--vary", "j1=-1:2.5:8", "--vary", "j5=1.5:3.5:7"]),
    "one": ("fivebar_a.yaml", ["--vary", "j5=3.4:1.2:15"]),
    "spatial": ("stewart.yaml", ["--vary", "l1=1.10:1.30:3", "--vary", "l4=1.10:1.20:2"]),
}


@pytest.fixture(scope="module")
def written_sweeps(tmp_path_factory) -> dict[tuple[str, str], Path]:
    """Each sweep of ``SWEEPS`` as ``manip sweep`` writes it in each of its formats."""
    where = tmp_path_factory.mktemp("sweeps")
    runner = CliRunner()
    out = {}
    for key, (spec, vary) in SWEEPS.items():
        for fmt in SWEEP_FORMATS:
            path = where / f"{key}.{fmt}"
            done = runner.invoke(app, ["sweep", str(SPECS / spec), *vary, "--format", fmt, "-o", str(path)])
            assert done.exit_code == 0, done.output
            out[key, fmt] = path
    return out


def map_data(fig) -> dict:
    """What a sweep map shows, read back from its artists: the values and statuses of the cells
    (or the curve, or the placed points), the axes' labels and the title."""
    ax = fig.axes[0]
    shown = {"labels": (ax.get_xlabel(), ax.get_ylabel()), "title": ax.get_title()}
    for a in ax.get_children():
        gid = a.get_gid() or ""
        if gid in ("value", "status") and hasattr(a, "get_array"):
            arr = a.get_array()
            data = np.ma.getdata(arr).astype(float)
            shown[gid] = (np.where(np.isnan(data), -1.0, data).tolist(), np.ma.getmaskarray(arr).tolist())
            if hasattr(a, "get_offsets") and gid == "value" and len(a.get_offsets()):
                shown["offsets"] = np.asarray(a.get_offsets()).tolist()
        elif gid == "value":
            shown[gid] = [np.nan_to_num(np.asarray(v, dtype=float), nan=-1.0).tolist() for v in a.get_data()]
        elif gid.startswith("status:"):
            shown[gid] = np.asarray(a.get_offsets()).tolist()
    return shown


def test_manip_sweep_writes_the_formats_that_are_read():
    assert set(SWEEP_FORMATS) == {"csv", "json", "jsonl"}  # a new format needs a reader


@pytest.mark.parametrize("key", list(SWEEPS))
def test_every_format_of_a_sweep_reads_the_same(written_sweeps, key):
    tables = {fmt: read_sweep(written_sweeps[key, fmt]) for fmt in SWEEP_FORMATS}
    assert {fmt: t.format for fmt, t in tables.items()} == {fmt: fmt for fmt in SWEEP_FORMATS}
    csv_rows = tables["csv"].rows
    assert csv_rows and "point" in csv_rows[0] and "status" in csv_rows[0]
    for fmt in ("json", "jsonl"):
        rows = tables[fmt].rows
        assert [list(r) for r in rows] == [list(r) for r in csv_rows], fmt  # the same columns, in order
        for a, b in zip(csv_rows, rows, strict=True):
            for column, text in a.items():
                if column == "status" or column.endswith(".eigenvalues"):
                    assert (b[column] or "") == text or [float(v) for v in b[column].split(";")] == [
                        float(v) for v in text.split(";")
                    ], (fmt, column)
                elif text == "":
                    assert b[column] is None, (fmt, column)
                else:
                    assert b[column] == float(text), (fmt, column)  # the same number, bit for bit


@pytest.mark.parametrize(
    ("key", "options"),
    [
        ("grid", {"value": "kinematic.isotropy"}),
        ("grid", {"value": "passive_force.min", "log": True}),
        ("grid", {"value": "kinematic.max", "workspace": True}),
        ("one", {"value": "active_force.isotropy"}),
        ("spatial", {"value": "kinematic.min"}),
        ("spatial", {"value": "kinematic.min", "workspace": True}),
    ],
)
def test_every_format_of_a_sweep_gives_the_same_map(written_sweeps, key, options):
    shown = {fmt: map_data(plot_sweep(written_sweeps[key, fmt], **options, title="map")) for fmt in SWEEP_FORMATS}
    assert "value" in shown["csv"]
    if not options.get("workspace"):  # the joints that were varied, not those solved with them
        x = shown["csv"]["labels"][0]
        assert x == {"grid": "j1", "one": "j5", "spatial": "l1"}[key]
    if key == "grid" and not options.get("workspace"):
        assert "status" in shown["csv"]  # the hole is drawn
    for fmt in ("json", "jsonl"):
        assert shown[fmt] == shown["csv"], fmt


def test_sweep_titles_name_the_mechanism(written_sweeps):
    """The title is ``NAME: VALUE``: the mechanism's name where the file holds it (a JSON
    document), else the sweep file's name; ``name`` and ``title`` say otherwise."""
    title = {fmt: plot_sweep(written_sweeps["grid", fmt]).axes[0].get_title() for fmt in SWEEP_FORMATS}
    assert title == {"csv": "grid.csv: kinematic.isotropy", "json": "fivebar-a: kinematic.isotropy",
                     "jsonl": "grid.jsonl: kinematic.isotropy"}
    path = written_sweeps["one", "csv"]
    assert plot_sweep(path, value="kinematic.min", name="fivebar-a").axes[0].get_title() == "fivebar-a: kinematic.min"
    assert plot_sweep(path, title="mine").axes[0].get_title() == "mine"
    assert plot_sweep(sweep_rows()).axes[0].get_title() == "kinematic.isotropy"  # rows without a name
    assert read_sweep(written_sweeps["grid", "json"]).name == "fivebar-a"


def test_a_json_sweep_names_its_varied_joints(written_sweeps):
    """The header's ``vary`` says which joints were varied: taken at its word (here altered to
    name j3, which the values alone would not pick, as the closure solved it, not in order; the
    actuated j1 is held, constant, and the point where the chain opens is left out, so that j3
    has a value at every point)."""
    doc = json.loads(written_sweeps["one", "json"].read_text())
    assert [v["joint"] for v in doc["vary"]] == ["j5"]
    assert plot_sweep(read_sweep(io.StringIO(json.dumps(doc)))).axes[0].get_xlabel() == "j5"
    doc["points"] = [p for p in doc["points"] if p["status"] == "ok"]
    assert plot_sweep(read_sweep(io.StringIO(json.dumps(doc)))).axes[0].get_xlabel() == "j5"
    doc["vary"][0]["joint"] = "j3"
    assert plot_sweep(read_sweep(io.StringIO(json.dumps(doc)))).axes[0].get_xlabel() == "j3"


def test_sweep_axes_carry_units(written_sweeps):
    fivebar = manipcli.load(SPECS / "fivebar_a.yaml").mechanism
    assert fivebar.length_unit is None
    units = sweep_units(fivebar)
    assert units == dict.fromkeys(["j1", "j2", "j5", "j4", "j3"], "rad")
    ax = plot_sweep(written_sweeps["grid", "csv"], units=units).axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("j1 [rad]", "j5 [rad]")
    ax = plot_sweep(written_sweeps["one", "jsonl"], units=units).axes[0]
    assert ax.get_xlabel() == "j5 [rad]"
    data = yaml.safe_load((SPECS / "stewart.yaml").read_text()) | {"length_unit": "m"}
    stewart_units = sweep_units(manipcli.load(data).mechanism)
    assert stewart_units["s1a"] == "deg" and stewart_units["l1"] == "m" and stewart_units["object.z"] == "m"
    ax = plot_sweep(written_sweeps["spatial", "json"], units=stewart_units).axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("l1 [m]", "l4 [m]")
    ax = plot_sweep(written_sweeps["spatial", "json"], units=stewart_units, workspace=True).axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("object.x [m]", "object.y [m]")
    # a JSON document that names its length unit labels the workspace with it
    doc = json.loads(written_sweeps["grid", "json"].read_text()) | {"length_unit": "mm"}
    sweep = read_sweep(io.StringIO(json.dumps(doc)), name="doc.json")
    ax = plot_sweep(sweep, workspace=True).axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("object.x [mm]", "object.y [mm]")
    assert plot_sweep(sweep).axes[0].get_xlabel() == "j1"  # a joint's unit is not in the file


def test_plot_sweep_draws_json_sweeps(tmp_path, runner, written_sweeps):
    """The issue's case: a map of ``manip sweep --format jsonl`` (or json), whatever the name."""
    for fmt in ("json", "jsonl"):
        renamed = tmp_path / f"sweep-{fmt}.txt"  # the content tells the format, not the suffix
        renamed.write_bytes(written_sweeps["grid", fmt].read_bytes())
        out = runner.invoke(app, ["plot-sweep", str(renamed), "-o", str(tmp_path / f"{fmt}.png")])
        assert out.exit_code == 0, out.output
        assert_png(tmp_path / f"{fmt}.png", (900, 720))


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('{"point": 0, "status": "ok"}\n{"point": 1, "status"\n', "line 2: not a JSON object of a sweep"),
        ('{"point": 0, "status": "ok"}\n[1, 2]\n', "point 1: not a JSON object of a sweep"),
        ('{"point": 0}\n', "point 0: not a sweep of manip sweep (no 'status')"),
        ('{"format": "manipcli.sweep/1", "points": [\n{"point": 0, "status": "ok"}', "not a JSON document of a sweep"),
        ('{"format": "manipcli.sweep/1", "name": "x",\n"points": 3}', "not a sweep of manip sweep (no list of 'points')"),
        ("point,j1\n0,1\n", "not a sweep of manip sweep (no 'status' column)"),
    ],
)
def test_a_broken_sweep_file_is_a_message(tmp_path, runner, text, message):
    path = tmp_path / "broken.jsonl"
    path.write_text(text, encoding="utf-8")
    out = runner.invoke(app, ["plot-sweep", str(path), "-o", str(tmp_path / "x.png")])
    assert out.exit_code == 1, out.output
    assert out.stderr.startswith(f"{path}: error: ") and message in out.stderr, out.stderr
    assert "Traceback" not in out.output and not (tmp_path / "x.png").exists()


# --- errors and the optional dependency -------------------------------------------------------


def test_missing_matplotlib_is_a_message(monkeypatch, tmp_path, runner, sweep_csv):
    hint = install_hint()
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # `import matplotlib` now raises ImportError
    for args in (["plot", FIVEBAR[0], "-o", str(tmp_path / "x.png")], ["plot-sweep", str(sweep_csv), "-o", str(tmp_path / "y.png")]):
        out = runner.invoke(app, args)
        assert out.exit_code == 1, out.output
        assert f"matplotlib is not installed: {hint}\n" in out.stderr and "Traceback" not in out.output
    # the command runs the pip of this interpreter, never a bare `pip` of whatever is on the PATH
    assert shlex.split(hint)[:4] == [sys.executable, "-m", "pip", "install"]
    with pytest.raises(PlotError, match="matplotlib is not installed"):
        plot_sweep(sweep_csv)


def fake_install(tmp_path: Path, direct_url: dict | None, *, installer: str = "pip") -> importlib.metadata.Distribution:
    """A manipcli distribution in a site directory of its own, installed as ``direct_url`` says
    (PEP 610; ``None``: from a package index), with the package's files next to it."""
    site = tmp_path / "site"
    info = site / "manipcli-0.1.0.dist-info"
    info.mkdir(parents=True)
    (site / "manipcli").mkdir()
    (site / "manipcli" / "__init__.py").write_text("")
    (info / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: manipcli\nVersion: 0.1.0\nRequires-Dist: numpy>=1.26\n"
        'Requires-Dist: matplotlib>=3.7; extra == "plot"\nRequires-Dist: pytest>=8.0; extra == "test"\n'
    )
    (info / "INSTALLER").write_text(installer + "\n")
    if direct_url is not None:
        (info / "direct_url.json").write_text(json.dumps(direct_url))
    return importlib.metadata.PathDistribution(info)


def checkout(tmp_path: Path, name: str = "manipcli") -> Path:
    root = tmp_path / name
    (root / "manipcli").mkdir(parents=True)
    (root / "pyproject.toml").write_text("[project]\nname = 'manipcli'\n")
    return root


PY = "/opt/py/bin/python3"


def test_install_hint_from_a_package_index(tmp_path):
    dist = fake_install(tmp_path, None)
    assert install_hint(dist=dist, package=tmp_path / "site" / "manipcli", python=PY) == (
        f"{PY} -m pip install 'manipcli[plot]'"
    )
    # the manipcli that runs is another copy (a source tree on PYTHONPATH): matplotlib alone
    other = checkout(tmp_path, "elsewhere") / "manipcli"
    assert install_hint(dist=dist, package=other, python=PY) == f"{PY} -m pip install 'matplotlib>=3.7'"


def test_install_hint_from_a_checkout(tmp_path):
    root = checkout(tmp_path, "my checkout")  # a space in the path: quoted for the shell
    editable = fake_install(tmp_path, {"url": root.as_uri(), "dir_info": {"editable": True}})
    hint = install_hint(dist=editable, package=root / "manipcli", python=PY)
    assert hint == f"{PY} -m pip install -e '{root}[plot]'"
    assert shlex.split(hint) == [PY, "-m", "pip", "install", "-e", f"{root}[plot]"]
    other = checkout(tmp_path, "another") / "manipcli"
    assert install_hint(dist=editable, package=other, python=PY) == f"{PY} -m pip install 'matplotlib>=3.7'"


def test_install_hint_from_a_directory_copied_in(tmp_path):
    root = checkout(tmp_path)
    dist = fake_install(tmp_path, {"url": root.as_uri(), "dir_info": {}})
    installed = tmp_path / "site" / "manipcli"
    assert install_hint(dist=dist, package=installed, python=PY) == f"{PY} -m pip install '{root}[plot]'"
    (root / "pyproject.toml").unlink()  # the checkout is gone: it cannot be installed again
    assert install_hint(dist=dist, package=installed, python=PY) == f"{PY} -m pip install 'matplotlib>=3.7'"


@pytest.mark.parametrize(
    "direct_url",
    [
        {"url": "https://github.com/o/manipcli.git", "vcs_info": {"vcs": "git", "commit_id": "ab12"}},
        {"url": "file:///tmp/manipcli-0.1.0-py3-none-any.whl", "archive_info": {}},
        {"url": "https://example.org/manipcli", "dir_info": {}},
    ],
    ids=["vcs", "archive", "remote-dir"],
)
def test_install_hint_where_the_install_cannot_be_repeated(tmp_path, direct_url):
    dist = fake_install(tmp_path, direct_url)
    hint = install_hint(dist=dist, package=tmp_path / "site" / "manipcli", python=PY)
    assert hint == f"{PY} -m pip install 'matplotlib>=3.7'"


def test_install_hint_with_uv_and_without_an_installed_manipcli(tmp_path, monkeypatch):
    root = checkout(tmp_path)
    dist = fake_install(tmp_path, {"url": root.as_uri(), "dir_info": {"editable": True}}, installer="uv")
    hint = install_hint(dist=dist, package=root / "manipcli", python=PY)
    assert hint == f"uv pip install --python {PY} -e '{root}[plot]'"

    monkeypatch.setattr(importlib.metadata, "distributions", lambda **kw: iter(()))  # not installed
    assert install_hint(package=root / "manipcli", python=PY) == f"{PY} -m pip install matplotlib"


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
        (["speed=1"], "unknown index 'speed'; choose among " + ", ".join((*INDEX_NAMES, "internal_force"))),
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


def test_infinite_and_zero_values_have_colours_of_their_own():
    """A statistic that is infinite (``inf``, an infinite eigenvalue) or zero on a logarithmic
    scale is drawn in a colour of its own and counted in the legend, not left as "no value"."""
    rows = sweep_rows()
    ok = [r for r in rows if r["status"] == "ok"]
    for r in ok[:3]:
        r["kinematic.max"] = "inf"
    for r in ok[3:5]:
        r["kinematic.max"] = "0.0"
    for log, kinds in ((False, {"infinite": 3}), (True, {"infinite": 3, "zero": 2})):
        fig = plot_sweep(rows, value="kinematic.max", log=log)
        ax = fig.axes[0]
        Z = by_gid(ax, "value").get_array()
        for kind, n in kinds.items():
            cells = by_gid(ax, kind).get_array()
            assert int((~np.ma.getmaskarray(cells)).sum()) == n
            assert (np.ma.getmaskarray(Z) | np.ma.getmaskarray(cells)).all()  # never both
        labels = [t.get_text() for t in fig.legends[0].get_texts()]
        assert [f"{k} ({n})" for k, n in kinds.items()] == [t for t in labels if t.split(" (")[0] in kinds]
        assert not any(t.startswith("ok, no value") for t in labels)
    curve = plot_sweep([r for r in rows if int(r["point"]) < NX], value="kinematic.max")
    assert len(gids(curve.axes[0], "infinite")) == 3


def test_a_statistic_infinite_everywhere_is_refused_in_words():
    with pytest.raises(PlotError, match="every value of 'passive_force.max' is infinite"):
        plot_sweep(sweep_rows(), value="passive_force.max")


def test_install_hint_prefers_the_installed_metadata_to_a_checkouts_own_build_metadata(tmp_path, monkeypatch):
    """Run from a checkout in which ``pip install .`` left ``manipcli.egg-info``, Python finds that
    metadata too (the working directory is on the path): it does not say how manipcli was
    installed, the editable install's ``direct_url.json`` does."""
    root = checkout(tmp_path)
    egg = root / "manipcli.egg-info"
    egg.mkdir()
    (egg / "PKG-INFO").write_text("Metadata-Version: 2.1\nName: manipcli\nVersion: 0.1.0\n")
    editable = fake_install(tmp_path, {"url": root.as_uri(), "dir_info": {"editable": True}})
    found = [importlib.metadata.PathDistribution(egg), editable]
    monkeypatch.setattr(importlib.metadata, "distributions", lambda **kw: iter(found))
    assert install_hint(package=root / "manipcli", python=PY) == f"{PY} -m pip install -e '{root}[plot]'"


def test_install_hint_names_the_extra_and_its_requirement(tmp_path):
    """The same rules for another extra: ``urdf``, whose main package is yourdfpy."""
    from manipcli import extras

    dist = fake_install(tmp_path, None)
    site = tmp_path / "site" / "manipcli"
    assert extras.install_hint("urdf", "yourdfpy", dist=dist, package=site, python=PY) == f"{PY} -m pip install 'manipcli[urdf]'"
    other = checkout(tmp_path, "elsewhere") / "manipcli"  # not declared in the extra: the bare name
    assert extras.install_hint("urdf", "yourdfpy", dist=dist, package=other, python=PY) == f"{PY} -m pip install yourdfpy"
    assert extras.install_hint("plot", "matplotlib", dist=dist, package=other, python=PY) == f"{PY} -m pip install 'matplotlib>=3.7'"


# --- capacity polytopes (--polytope) ------------------------------------------------------------

LIMITS = [SPECS / f"fivebar_{c}_limits.yaml" for c in "abc"]
KIND_OF = {"kinematic": "velocity", "active_force": "force"}


def json_polytope(r, kind: str) -> tuple[np.ndarray, np.ndarray]:
    """The vertices and unbounded directions of a polytope as ``manip analyze --format json`` writes them."""
    data = json.loads(r.with_polytopes().to_json())[f"{kind}_polytope"]
    d = len(data["task_labels"])
    return np.array(data["vertices"], dtype=float).reshape(-1, d), np.array(data["unbounded"], dtype=float).reshape(-1, d)


def hull_of(points: np.ndarray) -> np.ndarray:
    """The vertices of the convex hull of points (rows), sorted, written out again here."""
    from scipy.spatial import ConvexHull

    return np.array(sorted(map(tuple, points[ConvexHull(points).vertices])))


def dotted(line) -> tuple:
    """What tells a line's dots: its style and width, and its dash pattern where matplotlib
    keeps one (``get_linestyle`` says ``--`` for every pattern given as numbers)."""
    return line.get_linestyle(), line.get_linewidth(), getattr(line, "_unscaled_dash_pattern", None)


def legend_texts(fig) -> list[str]:
    return [t.get_text() for t in fig.legends[0].get_texts()]


def info_text(ax) -> str:
    (info,) = [t for t in ax.texts if t.get_gid() == "eigenvalues"]
    return info.get_text()


def test_the_docstring_examples_of_the_picture_run():
    import doctest

    from manipcli import picture

    out = io.StringIO()
    runner = doctest.DocTestRunner()
    for test in doctest.DocTestFinder().find(picture, "manipcli.picture"):
        runner.run(test, out=out.write)
    result = runner.summarize(verbose=False)
    assert result.attempted > 0 and result.failed == 0, out.getvalue()


@pytest.mark.parametrize("case", [0, 1, 2], ids=["a", "b", "c"])
def test_planar_polytopes_are_the_hull_of_the_projected_vertices(case):
    """The five-bar's polygons are the hull of the JSON vertices' (vx, vy) or (fx, fy), times the
    scale of the ellipse of the same kind, about p; the force polytope's structural wrench is a
    dotted line through p along its (fx, fy)."""
    r = manipcli.analyze(LIMITS[case])
    scales = {"kinematic": 0.3, "active_force": 0.07}
    fig = plot_mechanisms([r], ellipses=("kinematic", "active_force", "passive_force"), scale=scales | {"passive_force": 1},
                          polytope=True)
    (ax,) = fig.axes
    p = r.kinematics.object_point[:2]
    infinite = by_gid(ax, "infinite:passive_force:0")
    for name, kind in KIND_OF.items():
        V, U = json_polytope(r, kind)
        poly = by_gid(ax, f"polytope:{kind}")
        assert type(poly).__name__ == "Polygon"
        xy = poly.get_xy()
        assert_allclose(xy[0], xy[-1])  # closed
        assert_allclose(np.array(sorted(map(tuple, xy[:-1]))), hull_of(p + scales[name] * V[:, :2]), atol=1e-12)
        assert poly.get_edgecolor()[:3] == by_gid(ax, f"ellipse:{name}").get_edgecolor()[:3]
        assert 0 < poly.get_facecolor()[3] < 0.5  # a light fill
        assert f"{kind} polytope ×{scales[name]:g}" in legend_texts(fig)
        lines = gids(ax, f"unbounded:{kind}:")
        assert len(lines) == len(U) == (1 if kind == "force" else 0)
        for line, u in zip(lines, U, strict=True):
            xs, ys = line.get_data()
            d = np.array([xs[1] - xs[0], ys[1] - ys[0]])
            assert abs(d[0] * u[1] - d[1] * u[0]) <= 1e-9 * np.linalg.norm(d)
            assert abs((xs[0] - p[0]) * u[1] - (ys[0] - p[1]) * u[0]) <= 1e-9  # through p
            assert dotted(line) == dotted(infinite)  # as an infinite direction of an ellipse
    assert "infinite or unbounded direction" in legend_texts(fig)


@pytest.mark.parametrize("case", [0, 1, 2], ids=["a", "b", "c"])
def test_the_velocity_ellipse_lies_in_its_polytope_on_the_shared_scale(case):
    """Limits of 1 rad/s and identity weights: the unit ball of rates lies in the box of limits,
    so the drawn kinematic ellipse lies in the drawn velocity polygon with the automatic scales
    (one for both), and the legend names the same scale for both."""
    r = manipcli.analyze(LIMITS[case])
    fig = plot_mechanisms([r], polytope=True)
    (ax,) = fig.axes
    ell, poly = by_gid(ax, "ellipse:kinematic"), by_gid(ax, "polytope:velocity")
    t = np.linspace(0, 2 * np.pi, 721)
    a, b, phi = ell.get_width() / 2, ell.get_height() / 2, math.radians(ell.get_angle())
    R = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
    rim = np.array(ell.get_center()) + np.column_stack([a * np.cos(t), b * np.sin(t)]) @ R.T
    from scipy.spatial import ConvexHull

    eq = ConvexHull(poly.get_xy()[:-1]).equations
    assert (rim @ eq[:, :2].T + eq[:, 2] <= 1e-9).all()
    (s,) = {float(x.split("×")[1]) for x in legend_texts(fig) if x.startswith(("kinematic ", "velocity polytope"))}
    assert_allclose(drawn_shape(ell), s * s * projected(r["kinematic"], slice(0, 2)), rtol=1e-9, atol=1e-12)
    V, _ = json_polytope(r, "velocity")
    assert_allclose(np.array(sorted(map(tuple, poly.get_xy()[:-1]))), hull_of(r.kinematics.object_point[:2] + s * V[:, :2]),
                    atol=1e-12)


def test_the_automatic_scale_keeps_the_polytopes_in_the_picture():
    """The automatic scale of an index counts its polytope: the farthest drawn vertex from p is
    at most 40 % of the largest mechanism, as the largest semi-axis of an ellipse is (the force
    polytope of case c is 4.5 times its ellipse: on the ellipse's scale it left the panel)."""
    fig = plot_mechanisms(LIMITS, polytope=True)
    size = max(float(np.ptp(np.vstack([f.origin[:2] for f in manipcli.analyze(x).kinematics.joints]), axis=0).max())
               for x in LIMITS)
    for kind in ("velocity", "force"):
        far = max(float(np.linalg.norm(by_gid(ax, f"polytope:{kind}").get_xy() - np.array(r.kinematics.object_point[:2]),
                                       axis=1).max())
                  for ax, r in zip(fig.axes, map(manipcli.analyze, LIMITS), strict=True))
        assert 0.4 * size / 2.5 / 1.01 <= far <= 0.4 * size * 1.01, (kind, far, size)
    assert all(ax.get_xlim() == fig.axes[0].get_xlim() for ax in fig.axes)
    # a scale given large: the shared limits grow to hold every polygon
    fig = plot_mechanisms(LIMITS, scale={"active_force": 0.3}, polytope=True)
    widest = 0.0
    for ax in fig.axes:
        xy = by_gid(ax, "polytope:force").get_xy()
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        assert x0 <= xy[:, 0].min() and xy[:, 0].max() <= x1 and y0 <= xy[:, 1].min() and xy[:, 1].max() <= y1
        widest = max(widest, float(np.ptp(xy, axis=0).max()))
    assert widest > 1.5 * size  # case c's, larger than the mechanisms


@pytest.mark.parametrize("part", ["translation", "rotation"])
def test_spatial_polytopes_are_the_hull_of_the_projected_vertices(part):
    """The Stewart platform's 64-vertex polytopes seen in (vx, vy, vz) or (wx, wy, wz): the hull's
    triangles as a translucent collection, its edges one line whose points are the hull's vertices."""
    r = manipcli.analyze(SPECS / "stewart_limits.yaml")
    cols = slice(0, 3) if part == "translation" else slice(3, 6)
    scales = {"kinematic": 2.0, "active_force": 5e-4}
    fig = plot_mechanisms([r], ellipses=("kinematic", "active_force"), scale=scales, part=part, polytope=True)
    (ax,) = fig.axes
    fig.draw_without_rendering()
    p = r.kinematics.object_point
    from scipy.spatial import ConvexHull

    for name, kind in KIND_OF.items():
        V, U = json_polytope(r, kind)
        assert not U.size
        W = p + scales[name] * V[:, cols]
        edges = np.column_stack(by_gid(ax, f"polytope-edges:{kind}").get_data_3d())
        ends = edges[~np.isnan(edges).any(axis=1)]
        assert_allclose(np.unique(np.round(ends, 9), axis=0), np.unique(np.round(hull_of(W), 9), axis=0), atol=1e-9)
        faces = by_gid(ax, f"polytope:{kind}")
        assert type(faces).__name__ == "Poly3DCollection"
        hull = ConvexHull(W)
        assert len(faces.get_paths()) == len(hull.simplices)
        # the edges are those of the facets, not the diagonals qhull cuts facets into: each lies
        # in two facets' planes, and there are V + F - 2 of them (Euler)
        planes = np.unique(np.round(hull.equations / np.abs(hull.equations).max(axis=1)[:, None], 6), axis=0)
        mids = 0.5 * (ends[0::2] + ends[1::2])
        on = np.abs(mids @ planes[:, :3].T + planes[:, 3]) <= 1e-6 * np.abs(W).max()
        assert (on.sum(axis=1) >= 2).all()
        assert len(mids) == len(hull.vertices) + len(planes) - 2
        assert 0 < faces.get_facecolor()[0][3] < 0.2
    assert "unbounded direction" not in " ".join(legend_texts(fig))


def test_a_flat_spatial_polytope_is_one_face():
    """A spatial arm of two actuated joints in the xy plane holding the object: its velocity
    polytope is a parallelogram, flat in (vx, vy, vz), drawn as one face and its four sides."""
    arm = {
        "name": "two-joint arm", "object": {"position": [1.2, 0.9, 0]},
        "limbs": [{"name": "A", "joints": [
            {"name": "q1", "type": "revolute", "actuated": True, "theta": 0.3, "a": 1.0, "velocity_limit": 1},
            {"name": "q2", "type": "revolute", "actuated": True, "theta": 0.9, "a": 0.8, "velocity_limit": 2},
        ]}],
        "contacts": [{"name": "c", "limb": "A", "type": "complete"}],
    }
    r = manipcli.analyze(arm)
    fig = plot_mechanisms([r], ellipses=("kinematic",), scale=0.2, polytope=True)
    (ax,) = fig.axes
    fig.draw_without_rendering()
    V, _ = json_polytope(r, "velocity")
    assert len(V) == 4
    assert len(by_gid(ax, "polytope:velocity").get_paths()) == 1
    edges = np.column_stack(by_gid(ax, "polytope-edges:velocity").get_data_3d())
    ends = edges[~np.isnan(edges).any(axis=1)]
    assert len(ends) == 8  # four sides
    expected = r.kinematics.object_point + 0.2 * V[:, :3]
    assert_allclose(np.unique(np.round(ends, 9), axis=0), np.unique(np.round(expected, 9), axis=0), atol=1e-9)


def test_unbounded_directions_of_a_grasp_are_dotted_lines():
    """The frictionless two-finger grasp: the velocity polytope is a segment along vx, unbounded
    along vy (the box slides) and wz (it spins); vy is drawn through p, wz projects to nothing
    (the spin's vx of 5e-7 per rad/s, from p given to 6 digits, is not a direction of its own).
    The force polytope is a segment along fx, bounded."""
    r = manipcli.analyze(SPECS / "two_finger_limits.yaml")
    fig = plot_mechanisms([r], ellipses=("kinematic", "active_force"), scale=0.5, polytope=True)
    (ax,) = fig.axes
    p = r.kinematics.object_point[:2]
    for kind in ("velocity", "force"):
        V, _ = json_polytope(r, kind)
        seg = by_gid(ax, f"polytope:{kind}")
        ends = np.column_stack(seg.get_data())
        assert len(ends) == 2
        assert_allclose(np.array(sorted(map(tuple, ends))), np.array(sorted(map(tuple, p + 0.5 * V[:, :2]))), atol=1e-12)
    (line,) = gids(ax, "unbounded:velocity:")
    xs, ys = line.get_data()
    assert line.get_linestyle() != "-" and abs(xs[1] - xs[0]) <= 1e-9 * abs(ys[1] - ys[0])
    assert_allclose(xs, p[0], atol=1e-12)
    assert (min(ys), max(ys)) == pytest.approx(ax.get_ylim())  # across the panel
    assert not gids(ax, "unbounded:force")
    text = info_text(ax)
    assert "velocity polytope: 2 vertices, length 1.39, unbounded" in text
    assert "force polytope: 2 vertices, length 5.86" in text and "5.86, unbounded" not in text
    assert "unbounded direction" in legend_texts(fig)


def test_the_info_box_gives_each_polytopes_vertices_and_volume():
    r = manipcli.analyze(LIMITS[2], polytopes=True)
    fig = plot_mechanisms([r], polytope=True)
    text = info_text(fig.axes[0])
    data = json.loads(r.to_json())
    for kind in ("velocity", "force"):
        poly = data[f"{kind}_polytope"]
        measure = {1: "length", 2: "area", 3: "volume"}.get(poly["dimension"], f"{poly['dimension']}-D volume")
        line = f"{kind} polytope: {len(poly['vertices'])} vertices, {measure} {poly['volume']:.3g}"
        assert line in text
    assert text.index("kinematic: λ") < text.index("velocity polytope") < text.index("force polytope")
    assert "force polytope: 10 vertices, area 136, unbounded" in text


def test_nothing_is_drawn_without_limits_or_without_the_index():
    """A file without limits draws no polytope and says nothing of one; an index not drawn draws
    no polytope either; a file with limits beside one without draws its own only."""
    bare = manipcli.analyze(FIVEBAR[0])
    fig = plot_mechanisms([bare], polytope=True)
    (ax,) = fig.axes
    assert not gids(ax, "polytope") and not gids(ax, "unbounded")
    assert not any("polytope" in t for t in legend_texts(fig)) and "polytope" not in info_text(ax)
    assert legend_texts(fig) == legend_texts(plot_mechanisms([bare]))
    limited = manipcli.analyze(LIMITS[0])
    ax = plot_mechanisms([limited], ellipses=("passive_force",), polytope=True).axes[0]
    assert not gids(ax, "polytope") and "polytope" not in info_text(ax)
    ax = plot_mechanisms([limited], ellipses=("active_force",), polytope=True).axes[0]
    assert gids(ax, "polytope:force") and not gids(ax, "polytope:velocity")
    fig = plot_mechanisms([bare, limited], polytope=True)
    assert not gids(fig.axes[0], "polytope") and len(gids(fig.axes[1], "polytope:")) == 2
    assert not gids(plot_mechanisms([limited]).axes[0], "polytope")  # off by default


def test_a_limit_missing_on_some_joints_is_said_not_drawn():
    data = yaml.safe_load(LIMITS[0].read_text())
    del data["limbs"][1]["joints"][0]["velocity_limit"]  # j5
    ax = plot_mechanisms([manipcli.analyze(data)], polytope=True).axes[0]
    assert not gids(ax, "polytope:velocity") and gids(ax, "polytope:force")
    assert "velocity polytope: not drawn: the actuated joint 'j5' has no velocity_limit" in info_text(ax)


def test_an_empty_polytope_is_said_and_a_point_is_a_marker():
    """Five-bar c with every rate in [0.5, 1] rad/s: no motion keeps all five within (the rates
    are coupled), nothing is drawn and the info line says why. A one-joint arm holding the object
    at its axis moves p not at all: its velocity polytope (a segment along wz) is a point at p."""
    data = yaml.safe_load(LIMITS[2].read_text())
    for limb in data["limbs"]:
        for joint in limb["joints"]:
            joint["velocity_limit"] = [0.5, 1]
    ax = plot_mechanisms([manipcli.analyze(data)], polytope=True).axes[0]
    assert not gids(ax, "polytope:velocity") and gids(ax, "polytope:force")
    assert "velocity polytope: empty (the actuator limits cannot all hold)" in info_text(ax)
    arm = {
        "name": "one joint", "planar": True, "object": {"position": [0, 0]},
        "limbs": [{"name": "A", "joints": [{"name": "q", "type": "revolute", "actuated": True, "a": 1.0,
                                            "velocity_limit": 1}]}],
        "contacts": [{"name": "c", "limb": "A", "type": "complete"}],
    }
    fig = plot_mechanisms([manipcli.analyze(arm)], polytope=True)
    ax = fig.axes[0]
    marker = by_gid(ax, "polytope:velocity")
    assert_allclose(np.column_stack(marker.get_data()), [[0.0, 0.0]], atol=1e-12)
    assert marker.get_marker() == "o" and marker.get_linestyle() == "None"
    assert "velocity polytope ×1" in legend_texts(fig)


def test_plot_polytope_option(tmp_path, runner):
    with_p, without = tmp_path / "with.png", tmp_path / "without.png"
    out = runner.invoke(app, ["plot", str(LIMITS[0]), "--polytopes", "-o", str(with_p)])
    assert out.exit_code == 0, out.output
    assert_png(with_p, (675, 720))
    out = runner.invoke(app, ["plot", str(LIMITS[0]), "--no-polytopes", "-o", str(without)])
    assert out.exit_code == 0, out.output
    assert with_p.read_bytes() != without.read_bytes()
    svg = tmp_path / "x.svg"
    out = runner.invoke(app, ["plot", FIVEBAR[0], str(LIMITS[1]), "--polytopes", "-o", str(svg)])
    assert out.exit_code == 0 and not out.stderr, out.output
    shown = runner.invoke(app, ["plot", "--help"]).output
    assert "--polytopes" in shown and "--polytope " not in shown and "--no-polytope " not in shown


def test_the_old_spelling_of_the_option_still_draws_and_says_it_is_deprecated(tmp_path, runner):
    """``--polytope`` (an earlier version's) is a hidden alias of ``--polytopes``."""
    old, new = tmp_path / "old.png", tmp_path / "new.png"
    out = runner.invoke(app, ["plot", str(LIMITS[0]), "--polytope", "-o", str(old)])
    assert out.exit_code == 0, out.output
    assert "warning: --polytope is deprecated: use --polytopes" in out.stderr
    assert runner.invoke(app, ["plot", str(LIMITS[0]), "--polytopes", "-o", str(new)]).exit_code == 0
    assert old.read_bytes() == new.read_bytes()


def test_the_polytope_picture_is_the_tools_output():
    image = ROOT / "docs" / "fivebar_polytopes.png"
    assert_png(image, (3 * 675, 720))
    assert "docs/fivebar_polytopes.png" in (ROOT / "Makefile").read_text(encoding="utf-8")
    assert "docs/fivebar_polytopes.png" in (ROOT / "docs" / "plots.md").read_text(encoding="utf-8")


# --- the compliance's internal_force index: arrows at the contacts ------------------------------


def _stiff(name: str) -> dict:
    m = yaml.safe_load((SPECS / name).read_text(encoding="utf-8"))
    for c in m["contacts"]:
        c["stiffness"] = 300.0
    return m


def _arrow_ends(artist) -> tuple[np.ndarray, np.ndarray]:
    return np.array(artist.xyann, float), np.array(artist.xy, float)  # tail (text point), head (the contact)


def test_internal_forces_are_arrows_ending_at_the_contacts():
    """Planar: one arrow per contact and principal internal force, ending at the contact, along the
    force rows of H^T task (the JSON's direction), scale x |f|, drawn as a squeeze."""
    r = manipcli.analyze(SPECS / "two_finger_compliant_preload.yaml")
    fig = plot_mechanisms([r], ellipses=("kinematic", "internal_force"), scale={"internal_force": 0.05})
    (ax,) = fig.axes
    assert by_gid(ax, "ellipse:kinematic") is not None
    arrows = gids(ax, "internal-force:")
    assert sorted(a.get_gid() for a in arrows) == ["internal-force:0:cL", "internal-force:0:cR"]
    d = r.to_dict(directions=True)["compliance"]["internal_force"]
    task = np.array(d["directions"][0]["task"])  # rows cL.fx, cL.fy, cR.fx, cR.fy (world frame)
    points = {c.name: c.point[:2] for c in r.kinematics.contacts}
    signs = set()
    for a in arrows:
        contact = a.get_gid().rsplit(":", 1)[1]
        tail, head = _arrow_ends(a)
        assert_allclose(head, points[contact], atol=1e-12)
        f = task[:2] if contact == "cL" else task[2:]
        drawn = (head - tail) / 0.05
        signs.add(round(float(drawn @ f / (f @ f)), 9))
        assert_allclose(np.abs(drawn), np.abs(f), rtol=1e-9)
    assert len(signs) == 1 and abs(signs.pop()) == 1.0  # one sign for the direction
    # a squeeze: each arrow points from outside towards p
    for a in arrows:
        tail, head = _arrow_ends(a)
        assert (head - tail) @ (r.kinematics.object_point[:2] - head) > 0
    (info,) = [t for t in ax.texts if t.get_gid() == "eigenvalues"]
    assert "internal_force: λ = 7.9 (internal forces, arrows at the contacts)" in info.get_text()
    assert any("internal_force: internal contact forces ×0.05" in t.get_text() for t in fig.legends[0].get_texts())


def test_internal_forces_in_space_and_hyperstatic_ones():
    fig = plot_mechanisms([manipcli.analyze(manipcli.load(_stiff("three_finger_soft.yaml")))], ellipses=("internal_force",))
    (ax,) = fig.axes
    arrows = gids(ax, "internal-force:")
    assert len(arrows) == 3 * 3  # three directions, a force at each of the three contacts
    assert {a.get_gid().split(":")[1] for a in arrows} == {"0", "1", "2"}
    assert len(gids(ax, "internal-force-label:")) == 9  # t1 .. t3 beside the tails
    r = manipcli.analyze(manipcli.load(_stiff("hyperstatic_parallelogram.yaml")))
    fig = plot_mechanisms([r], ellipses=("internal_force",))
    (ax,) = fig.axes
    assert gids(ax, "internal-force:") == []
    hyper = gids(ax, "internal-force-infinite:0:")  # one hyperstatic force: no magnitude, a fixed length
    assert len(hyper) >= 2
    points = {c.name: c.point[:2] for c in r.kinematics.contacts}
    longest = 0.0
    for a in hyper:
        tail, head = _arrow_ends(a)
        assert_allclose(head, points[a.get_gid().rsplit(":", 1)[1]], atol=1e-12)
        longest = max(longest, float(np.linalg.norm(head - tail)))
    from manipcli.picture import INFINITE_ARROW, _scene

    assert longest == pytest.approx(INFINITE_ARROW * _scene(r).extent(), rel=1e-12)
    assert any("hyperstatic internal forces" in t.get_text() for t in fig.legends[0].get_texts())


def test_internal_force_needs_a_stiffness(tmp_path, runner):
    with pytest.raises(PlotError, match="internal_force is an index of the compliance, which needs a stiffness"):
        plot_mechanisms([SPECS / "fivebar_a.yaml"], ellipses=("internal_force",))
    out = runner.invoke(app, ["plot", str(SPECS / "fivebar_a.yaml"), "-e", "internal_force", "-o", str(tmp_path / "x.png")])
    assert out.exit_code == 1 and "needs a stiffness in the file" in out.output
    assert not (tmp_path / "x.png").exists()
    png = tmp_path / "two.png"
    out = runner.invoke(app, ["plot", str(SPECS / "two_finger_compliant_preload.yaml"), "-e", "internal_force",
                              "--scale", "0.5", "--scale", "internal_force=0.02", "-o", str(png)])
    assert out.exit_code == 0, out.output
    assert_png(png, (675, 720))
    assert parse_scales(["0.5"]) == dict.fromkeys(INDEX_NAMES, 0.5)  # a common number: the ellipses'
    assert parse_scales(["0.5", "internal_force=2"])["internal_force"] == 2.0
    assert parse_ellipses(["kinematic,internal_force"]) == ("kinematic", "internal_force")
