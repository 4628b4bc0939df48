"""The friction cones in ``manip plot`` (manipcli.picture.cone_lines): the contacts' cones as
lines along their edges, against the edges worked by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

import manipcli

from conftest import SPECS

pytest.importorskip("matplotlib")

from manipcli.picture import plot_mechanisms  # noqa: E402


def cone_artists(fig, contact: str | None = None) -> list:
    prefix = "cone:" if contact is None else f"cone:{contact}:"
    return [a for ax in fig.axes for a in ax.get_children() if (a.get_gid() or "").startswith(prefix)]


def direction(line) -> np.ndarray:
    data = np.array(line.get_data_3d() if hasattr(line, "get_data_3d") else line.get_data(), dtype=float)
    v = data[:, 1] - data[:, 0]
    return v / np.linalg.norm(v)


def test_the_antipodal_discs_cones_are_two_lines_each_at_45_degrees_to_the_normal():
    import matplotlib.pyplot as plt

    fig = plot_mechanisms([SPECS / "disc_antipodal.yaml"])
    try:
        assert len(cone_artists(fig)) == 4
        # cL at (-0.062, .) with normal +x and mu = 1: its edges (1, +-1)/sqrt(2), from the contact point
        for contact, n in (("cL", np.array([1.0, 0.0])), ("cR", np.array([-1.0, 0.0]))):
            lines = cone_artists(fig, contact)
            got = sorted(tuple(np.round(direction(a), 9)) for a in lines)
            want = sorted(tuple(np.round((n + s * np.array([0.0, 1.0])) / math.sqrt(2), 9)) for s in (1, -1))
            assert got == want
            start = np.array(lines[0].get_data(), dtype=float)[:, 0]
            assert np.allclose(start, [-0.062 if contact == "cL" else 0.062, 0.341481], atol=1e-9)
    finally:
        plt.close(fig)


def test_spatial_cones_are_eight_edges_at_atan_mu_about_the_normal():
    import matplotlib.pyplot as plt

    r = manipcli.analyze(SPECS / "three_finger_friction.yaml")
    fig = plot_mechanisms([r])
    try:
        for c in r.kinematics.contacts:
            lines = cone_artists(fig, c.name)
            assert len(lines) == 8
            z = c.z / np.linalg.norm(c.z)
            angles = [math.degrees(math.acos(np.clip(direction(a) @ z, -1, 1))) for a in lines]
            assert np.allclose(angles, math.degrees(math.atan(0.5)), atol=1e-6)  # mu = 0.5
    finally:
        plt.close(fig)


def test_a_file_without_friction_data_draws_no_cones():
    import matplotlib.pyplot as plt

    fig = plot_mechanisms([SPECS / "two_finger_frictionless.yaml"])
    try:
        assert cone_artists(fig) == []
    finally:
        plt.close(fig)
