"""The closure's bookkeeping against doing the same work in one piece: a solve stopped and gone
on with (``Closure.solve``'s ``carry``) against one solve of all its iterations, a layer of many
blocks against the same grid in blocks of its default size, and the starts' turn entry by entry
(``closure.turned_toward``) against the stacked matrix exponential and logarithm (scipy)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.linalg import expm, logm

import manipcli
from manipcli.closure import STATUS_OK, Closure, exp_rotation, turned_toward
from manipcli.sweep import Sweep, Vary

from conftest import SPECS

FIVEBAR = SPECS / "fivebar_a.yaml"


def _stack(b: int = 200) -> tuple[Closure, manipcli.closure.State]:
    """Starts of the five-bar's closure at random actuated joints, some of them out of reach
    (they iterate long, so a solve stopped after a few iterations leaves them open)."""
    st = manipcli.load(FIVEBAR).kinematics.structure
    cl = Closure(st, ~st.actuated, length_scale=1.0)
    rng = np.random.default_rng(3)
    Q = st.q0[None] + rng.uniform(-0.6, 0.6, (b, len(st.q0))) * st.actuated
    return cl, cl.initial(Q)


def test_a_solve_gone_on_with_is_the_solve_of_all_its_iterations():
    """The points open after 3 iterations, gone on with for 5 more from where they stopped (the
    same damping and count), end where 8 iterations in one solve put them: states, residuals,
    statuses, iterations and modes."""
    cl, start = _stack()
    whole = cl.solve(start.take(np.arange(len(start.Q))), max_iter=8)
    first = cl.solve(start.take(np.arange(len(start.Q))), max_iter=3)
    assert first.open is not None
    rest = np.nonzero(first.open)[0]
    assert 0 < len(rest) < len(start.Q)  # some converge in 3, some do not
    done = np.setdiff1d(np.arange(len(start.Q)), rest)
    carry = first.take(rest)
    more = cl.solve(carry.state, max_iter=5, carry=carry)
    first.put(rest, more)
    assert (first.status == whole.status).all()
    assert (first.iterations == whole.iterations).all()
    assert (first.mode == whole.mode).all()
    for got, want in ((first.state.Q, whole.state.Q), (first.state.P, whole.state.P), (first.state.R, whole.state.R)):
        assert_allclose(got, want, rtol=0, atol=1e-12)
    assert_allclose(first.residual[done], whole.residual[done], rtol=0, atol=0)
    assert (whole.status == STATUS_OK).any() and (whole.status != STATUS_OK).any()


def test_a_grid_closed_in_many_blocks_is_the_grid_closed_in_one():
    """Blocks of 64 points (layers of several blocks: each block's first iterations, then the
    open points of all together) against the default block (every layer one block): the same
    statuses, the same closed configurations."""
    loaded = manipcli.load(FIVEBAR)
    vary = [Vary("j1", -0.2, 1.4, 30), Vary("j5", 1.6, 3.0, 30)]  # crosses the unreachable region
    one = Sweep(loaded, vary)
    st1, res1, status1 = one.close()
    many = Sweep(loaded, vary)
    many.continuation.block = 64
    st2, res2, status2 = many.close()
    assert one.continuation.block >= 900  # one block a layer
    assert (status1 == status2).all()
    assert {"ok", "unreachable"} <= set(status1.tolist())
    ok = status1 == STATUS_OK
    assert_allclose(st2.Q[ok], st1.Q[ok], rtol=0, atol=1e-12)
    assert_allclose(st2.P[ok], st1.P[ok], rtol=0, atol=1e-12)
    assert_allclose(res2[ok], res1[ok], rtol=0, atol=1e-12)


@pytest.mark.parametrize("planar", [True, False])
def test_the_starts_turn_is_the_matrix_exponential_of_the_fraction_of_the_logarithm(planar):
    """``turned_toward(A, B, w) = A expm(w logm(A^T B))`` (scipy's matrix exponential and
    logarithm, one matrix at a time), for turns up to 3 rad, fractions -0.5 to 1.5; w = 0 gives
    A and w = 1 gives B."""
    rng = np.random.default_rng(8)
    b = 40
    axis = np.tile([0.0, 0.0, 1.0], (b, 1)) if planar else rng.normal(size=(b, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    A = exp_rotation(axis * rng.uniform(-3, 3, (b, 1)))
    other = np.tile([0.0, 0.0, 1.0], (b, 1)) if planar else rng.normal(size=(b, 3))
    other /= np.linalg.norm(other, axis=1, keepdims=True)
    B = A @ exp_rotation(other * rng.uniform(-3, 3, (b, 1)))
    w = rng.uniform(-0.5, 1.5, b)
    got = turned_toward(A, B, w, planar)
    want = np.stack([a @ np.real(expm(x * logm(a.T @ c))) for a, c, x in zip(A, B, w, strict=True)])
    assert_allclose(got, want, atol=1e-12)
    assert_allclose(turned_toward(A, B, np.zeros(b), planar), A, atol=1e-14)
    assert_allclose(turned_toward(A, B, np.ones(b), planar), B, atol=1e-12)
