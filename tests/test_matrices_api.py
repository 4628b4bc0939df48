"""The matrix-level API ``manipcli.analyze_matrices``: the analysis from ``J_a``, ``J_p``, ``G``.

* against the file-level ``analyze`` on the matrices ``manip matrices`` gives, for many specs;
* against closed forms worked by hand (a 2R planar arm welded at its tip; the same arm with
  its elbow passive);
* bad input is refused with a message.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

import manipcli

SPECS = Path(__file__).resolve().parent.parent / "specs"
FILES = [
    "fivebar_a.yaml",
    "fivebar_b.yaml",
    "fivebar_c.yaml",
    "fourbar_fig1b.yaml",
    "fourbar_fig1d.yaml",
    "redundant_4r.yaml",
    "stewart.yaml",
    "three_finger_soft.yaml",
    "two_finger_frictionless.yaml",
    "hyperstatic_parallelogram.yaml",
    "slider_crank.yaml",
    "puma560_standard_deg.yaml",
    "planar_3rpr.yaml",
]


def _weights(file: Path) -> dict[str, np.ndarray]:
    w = manipcli.load(file).mechanism.weight_matrices()
    return {"Wu": w.W_u, "Wq": w.W_q, "Ww": w.W_w, "Wtau": w.W_tau}


@pytest.mark.parametrize("name", FILES)
def test_the_matrices_of_a_file_give_its_dimensions_and_indices(name):
    """G about p and the matrices as they are (no length scale): the same dimensions, counts and
    eigenvalues as the file-level analysis, which decides ranks about the centroid,
    dimensionless."""
    file = SPECS / name
    r = manipcli.analyze(file)
    asm = manipcli.matrices(file)
    an = manipcli.analyze_matrices(asm.J_a, asm.J_p, asm.G, **_weights(file))
    assert an.mobility == r.mobility
    assert an.statics == r.statics
    for key, ix in r.indices.items():
        got = an[key]
        assert (got.zero, got.infinite, len(got.eigenvalues)) == (ix.zero, ix.infinite, len(ix.eigenvalues)), key
        big = float(np.max(ix.eigenvalues, initial=1.0))
        assert_allclose(got.eigenvalues, ix.eigenvalues, rtol=1e-7, atol=1e-9 * big, err_msg=key)
    dims = {k: v.shape[1] for k, v in an.bases.items()}
    assert dims == {k: v.shape[1] for k, v in r.analysis.bases.items()}


@pytest.mark.parametrize("name", ["fivebar_a.yaml", "stewart.yaml", "slider_crank.yaml", "puma560_standard_deg.yaml"])
def test_the_file_level_analysis_is_the_matrix_level_one(name):
    """With the file's layout (G about the centroid, its length, rows and joints), the matrix-level
    call is the file-level analysis: the same numbers to the last bit, and the same warnings."""
    file = SPECS / name
    r = manipcli.analyze(file)
    asm = manipcli.matrices(file)
    an = manipcli.analyze_matrices(
        asm.J_a, asm.J_p, asm.G_centre, **_weights(file), length_scale=asm.length_scale,
        force_rows=asm.n_force_rows,
        prismatic=np.concatenate([asm.prismatic[asm.actuated], asm.prismatic[~asm.actuated]]),
        offset=asm.reference_point - asm.centre,
    )
    for key, ix in r.indices.items():
        assert np.array_equal(an[key].eigenvalues, ix.eigenvalues), key
        assert np.array_equal(an[key].task, ix.task), key
    assert an.decisions == r.analysis.decisions
    assert an.margin == r.analysis.margin
    assert [str(w) for w in an.warnings] == [str(w) for w in r.analysis.warnings if "singular configuration" not in w]


# --- a 2R planar arm welded to the object at its tip, p at the tip, worked by hand ---------


def _arm(l1: float, l2: float, q1: float, q2: float) -> np.ndarray:
    """The tip Jacobian [vx; vy; wz] of a planar 2R arm, written from the geometry."""
    s1, c1, s12, c12 = math.sin(q1), math.cos(q1), math.sin(q1 + q2), math.cos(q1 + q2)
    return np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12], [1.0, 1.0]])


@pytest.mark.parametrize("q2", [0.3, math.pi / 2, 2.5, -1.2])
def test_a_welded_2r_arm_has_the_eigenvalues_of_its_jacobian(q2):
    """Welded (complete contact, G = I), the object twist is u = J qd: the kinematic index is
    |J qd|^2 / |qd|^2, whose eigenvalues are those of J^T J. By hand, with a = l1^2 + l2^2 +
    2 l1 l2 cos q2 + 1, b = l2^2 + l1 l2 cos q2 + 1, c = l2^2 + 1, J^T J = [[a, b], [b, c]]:
    its eigenvalues are (a + c +- sqrt((a - c)^2 + 4 b^2)) / 2."""
    l1, l2, q1 = 1.3, 0.8, 0.4
    J = _arm(l1, l2, q1, q2)
    an = manipcli.analyze_matrices(J, np.zeros((3, 0)), np.eye(3))
    a = l1**2 + l2**2 + 2 * l1 * l2 * math.cos(q2) + 1
    b = l2**2 + l1 * l2 * math.cos(q2) + 1
    c = l2**2 + 1
    root = math.sqrt((a - c) ** 2 + 4 * b * b)
    expected = [(a + c + root) / 2, (a + c - root) / 2]
    assert an.mobility["dof"] == 2 and an.mobility["redundancy"] == 0 and an.mobility["indeterminacy"] == 0
    assert an.statics == {"internal_forces": 0, "equilibrium_internal": 0, "structural": 1, "hyperstatic": 0}
    assert_allclose(an["kinematic"].eigenvalues, expected, rtol=1e-12)
    # the same pencil without redundancy or indeterminacy: R_ak and R_pk coincide with it
    assert_allclose(an["kinematic_active"].eigenvalues, expected, rtol=1e-12)
    assert_allclose(an["kinematic_passive"].eigenvalues, expected, rtol=1e-12)
    # statics: w = G t = t, tau = -J^T t, t free (no passive joint): the active force index is
    # |w|^2 / |tau|^2 on T / ker J^T, the reciprocals of the kinematic eigenvalues (duality)
    assert_allclose(an["active_force"].eigenvalues, sorted(1 / np.array(expected), reverse=True), rtol=1e-10)
    # weights: Wq = diag(w1, w2) scales the joints; the eigenvalues are those of
    # W_q^(-1/2) J^T J W_q^(-1/2)
    w = np.array([2.0, 0.5])
    weighted = manipcli.analyze_matrices(J, np.zeros((3, 0)), np.eye(3), Wq=w)
    M = J.T @ J / np.sqrt(np.outer(w, w))
    tr, det = M[0, 0] + M[1, 1], M[0, 0] * M[1, 1] - M[0, 1] ** 2
    disc = math.sqrt(tr * tr - 4 * det)
    assert_allclose(weighted["kinematic"].eigenvalues, [(tr + disc) / 2, (tr - disc) / 2], rtol=1e-12)


def test_a_welded_2r_arm_with_a_passive_elbow():
    """The welded arm with its elbow passive: J_a qd_1 + J_p qd_2 = u, dof 2. With the shoulder
    locked the elbow still moves the object (indeterminacy 1), so the kinematic index has one
    eigenvalue, the worst case over the elbow's motion, and R_pk (no worst case) one infinite."""
    J = _arm(1.0, 1.0, 0.0, math.pi / 2)  # [[-1, -1], [1, 0], [1, 1]]
    an = manipcli.analyze_matrices(J[:, :1], J[:, 1:], np.eye(3))
    assert an.mobility["dof"] == 2
    assert an.mobility["indeterminacy"] == 1  # the elbow moves the object with the shoulder locked
    assert an.mobility["redundancy"] == 0
    # the kinematic index on N / (K_a + K_u): one dimension, min over the elbow's motion of
    # |J_a qd_1 + J_p qd_2|^2 / qd_1^2 = the squared distance of J_a from the line of J_p:
    ja, jp = J[:, 0], J[:, 1]
    dist2 = ja @ ja - (ja @ jp) ** 2 / (jp @ jp)  # = 3 - 4/2 = 1
    assert len(an["kinematic"].eigenvalues) == 1
    assert_allclose(an["kinematic"].eigenvalues, [dist2], rtol=1e-12)
    assert an["kinematic_passive"].infinite == 1


def test_the_matrix_api_refuses_bad_input_with_a_message():
    J = _arm(1.0, 1.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="do not fit"):
        manipcli.analyze_matrices(J, np.zeros((2, 0)), np.eye(3))
    with pytest.raises(ValueError, match="G has 4 rows"):
        manipcli.analyze_matrices(np.zeros((4, 1)), np.zeros((4, 0)), np.eye(4))
    with pytest.raises(ValueError, match="not finite"):
        manipcli.analyze_matrices(J * np.nan, np.zeros((3, 0)), np.eye(3))
    with pytest.raises(ValueError, match="Wq: .*symmetric"):
        manipcli.analyze_matrices(J, np.zeros((3, 0)), np.eye(3), Wq=[[1.0, 0.5], [0.0, 1.0]])
    with pytest.raises(ValueError, match="Wu: the diagonal weight has 2 entries, expected 3"):
        manipcli.analyze_matrices(J, np.zeros((3, 0)), np.eye(3), Wu=[1.0, 2.0])
    with pytest.raises(ValueError, match="Wtau: a scalar weight must be positive"):
        manipcli.analyze_matrices(J, np.zeros((3, 0)), np.eye(3), Wtau=-1.0)
    with pytest.raises(ValueError, match="force_rows"):
        manipcli.analyze_matrices(J, np.zeros((3, 0)), np.eye(3), length_scale=2.0)
    with pytest.raises(ValueError, match="prismatic needs one entry per column"):
        manipcli.analyze_matrices(J, np.zeros((3, 0)), np.eye(3), prismatic=[True])
    with pytest.raises(manipcli.AnalysisError, match="tolerance"):
        manipcli.analyze_matrices(J, np.zeros((3, 0)), np.eye(3), tol=2.0)


def test_a_length_scale_changes_no_decision_and_no_number_in_the_file_units():
    """Lengths in units of l: a nearly stretched arm written in millimetres (its linear rows
    times 1000) with its length given decides the ranks the arm in metres does."""
    J = _arm(1.3, 0.8, 0.4, 1e-4)  # nearly stretched
    big = J.copy()
    big[:2] *= 1000.0  # linear velocities in mm/s
    a = manipcli.analyze_matrices(J, np.zeros((3, 0)), np.eye(3), tol=1e-6)
    b = manipcli.analyze_matrices(big, np.zeros((3, 0)), np.eye(3), tol=1e-6, length_scale=1000.0, force_rows=2)
    assert a.mobility == b.mobility and [d.rank for d in a.decisions] == [d.rank for d in b.decisions]
