"""The small linear algebra of the analysis against numpy's LAPACK routines: closed-form 2x2
eigenproblems, singular values from Gram matrices, Householder complements, and the bases of a
rank decision (QR where the rank is full, SVD below)."""

from __future__ import annotations

import numpy as np
import pytest

from manipcli.subspaces import complement, decide, eigh_small, eigvalsh_small, reflector, singular_values


def _symmetric(rng: np.random.Generator, b: int, m: int) -> np.ndarray:
    S = rng.standard_normal((b, m, m))
    S = S + np.swapaxes(S, 1, 2)
    S[0] = 0.0  # zero
    S[1] = np.eye(m)  # repeated eigenvalue
    S[2] = np.diag(np.r_[1e-20, np.ones(m - 1)])  # nearly singular
    S[3] = -np.eye(m) + 1e-9  # negative, nearly repeated
    return S


@pytest.mark.parametrize("m", [1, 2, 3])
def test_small_eigenproblems_equal_lapack(m):
    S = _symmetric(np.random.default_rng(m), 5000, m)
    lam, V = eigh_small(S)
    want = np.linalg.eigvalsh(S)
    scale = np.maximum(np.abs(want).max(axis=1, keepdims=True), 1e-300)
    assert np.max(np.abs(lam - want) / scale) < 1e-14
    assert np.max(np.abs(eigvalsh_small(S) - want) / scale) < 1e-14
    assert np.max(np.abs(np.swapaxes(V, 1, 2) @ V - np.eye(m))) < 1e-14  # orthonormal
    assert np.max(np.abs(S @ V - V * lam[:, None, :]) / scale[:, :, None]) < 1e-14  # eigenvectors


@pytest.mark.parametrize("shape", [(6, 8), (6, 5), (6, 2), (18, 30), (30, 12), (1, 6)])
def test_singular_values_equal_the_svd_also_where_the_gram_matrix_cannot_resolve_them(shape):
    rng = np.random.default_rng(sum(shape))
    M = rng.standard_normal((3000, *shape))
    n = min(shape)
    U, s, Vt = np.linalg.svd(M[:1000], full_matrices=False)
    s[:, -1] *= 1e-3  # condition numbers above the Gram limit
    s[500:, -1] = 0.0  # rank deficient
    M[:1000] = (U * s[:, None, :]) @ Vt
    got = singular_values(M)
    want = np.linalg.svd(M, compute_uv=False)
    assert got.shape == (3000, n)
    assert np.max(np.abs(got - want) / np.maximum(want[:, :1], 1e-300)) < 1e-13
    # the smallest to high relative accuracy where it is not round-off
    keep = want[:, -1] > 1e-12 * want[:, 0]
    assert keep.sum() > 1000
    assert np.max(np.abs(got[keep, -1] - want[keep, -1]) / want[keep, -1]) < 1e-9


def test_a_reflector_completes_its_vector_to_an_orthonormal_basis():
    c = np.random.default_rng(0).standard_normal((1000, 4))
    c[0] = [0.0, 0.0, 0.0, 3.0]
    c[1] = [-2.0, 0.0, 0.0, 0.0]
    H = reflector(c)
    assert np.max(np.abs(np.swapaxes(H, 1, 2) @ H - np.eye(4))) < 1e-14
    assert np.max(np.abs(np.einsum("bij,bi->bj", H[:, :, 1:], c))) < 1e-14  # the others are orthogonal to c
    parallel = np.abs(np.einsum("bi,bi->b", H[:, :, 0], c)) - np.linalg.norm(c, axis=1)
    assert np.max(np.abs(parallel)) < 1e-13


@pytest.mark.parametrize("rank", [0, 1, 3, 4])
def test_decided_bases_span_the_kernels(rank):
    """ker M and ker M^T of 4x6 matrices of each rank (full row rank: QR; lower: SVD; none: the
    identity): orthonormal,
    annihilated, and of the dimension the decision gave."""
    rng = np.random.default_rng(rank)
    r = rank
    M = rng.standard_normal((200, 4, r)) @ rng.standard_normal((200, r, 6))
    dec = decide(M, np.full(200, 1e-9), "M")
    assert (dec.rank == r).all()
    idx = np.arange(200)
    K, L = dec.ker(idx, r), dec.coker(idx, r)
    assert K.shape == (200, 6, 6 - r) and L.shape == (200, 4, 4 - r)
    for B in (K, L):
        assert np.max(np.abs(np.swapaxes(B, 1, 2) @ B - np.eye(B.shape[2])), initial=0.0) < 1e-13
    assert np.max(np.abs(M @ K), initial=0.0) < 1e-12
    assert np.max(np.abs(np.swapaxes(M, 1, 2) @ L), initial=0.0) < 1e-12


def test_the_complement_inside_a_subspace():
    """The complement of span B in span V: orthonormal, inside V, orthogonal to B, of the right size
    (B with independent columns, one column, and dependent columns)."""
    rng = np.random.default_rng(5)
    V = np.linalg.qr(rng.standard_normal((300, 7, 5)))[0]
    for B, rank in [
        (V @ rng.standard_normal((300, 5, 2)), 2),
        (V @ rng.standard_normal((300, 5, 1)), 1),
        (V @ np.repeat(rng.standard_normal((300, 5, 1)), 3, axis=2), 1),
    ]:
        W = complement(V, B, rank)
        assert W.shape == (300, 7, 5 - rank)
        assert np.max(np.abs(np.swapaxes(W, 1, 2) @ W - np.eye(5 - rank))) < 1e-13
        assert np.max(np.abs(W - V @ (np.swapaxes(V, 1, 2) @ W))) < 1e-13  # inside V
        assert np.max(np.abs(np.swapaxes(W, 1, 2) @ B)) < 1e-12  # orthogonal to B


@pytest.mark.parametrize("passive", [0, 6])
def test_without_passive_or_actuated_joints_the_pairs_take_the_decisions_of_their_blocks(passive):
    """With no passive (or no actuated) joint, ``[J_p -G^T]``, ``J`` and ``[J_a -G^T]`` are
    matrices already decided (beside an empty block): their decisions, as the analysis reports
    them, equal decisions made on the concatenated matrices, rank-deficient ``G`` included."""
    from manipcli.analysis import Layout, analyze_stack
    from manipcli.subspaces import decide as decide_now

    rng = np.random.default_rng(passive)
    b, t, d = 40, 6, 6
    J = rng.standard_normal((b, t, 6))
    J[::4, :, -1] = J[::4, :, 0]  # some rank-deficient limbs
    G = rng.standard_normal((b, d, t))
    G[1::3, -1] = G[1::3, 0]  # and some rank-deficient grasps
    J_a, J_p = (J, J[:, :, :0]) if not passive else (J[:, :, :0], J)
    layout = Layout(False, np.array([not passive] * 6), np.zeros(6, dtype=bool), 0, 1.0)
    out = analyze_stack(J_a, J_p, G, layout, details=True, directions=False)
    GT = np.swapaxes(G, 1, 2)
    C = np.concatenate([J_a, J_p, -GT], axis=2)
    dec_C = decide_now(C, None, "", tol=out.tol)
    want = {
        "[J_p -G^T]": decide_now(np.concatenate([J_p, -GT], axis=2), dec_C.threshold, ""),
        "J = [J_a J_p]": decide_now(np.concatenate([J_a, J_p], axis=2), dec_C.threshold, ""),
        "[J_a -G^T]": decide_now(np.concatenate([J_a, -GT], axis=2), dec_C.threshold, ""),
    }
    seen = 0
    for i in range(b):
        got = {dc.label: dc for dc in out[i].decisions}
        for label, dec in want.items():
            w = dec.decision(i)
            g = got[label]
            assert (g.rank, g.threshold) == (w.rank, w.threshold)
            assert g.smallest_kept == pytest.approx(w.smallest_kept, rel=1e-12)
            assert (g.largest_dropped is None) == (w.largest_dropped is None)
            if w.largest_dropped:
                assert g.largest_dropped == pytest.approx(w.largest_dropped, rel=1e-6, abs=1e-14)
            seen += w.rank < min(dec.rows, dec.cols)
    assert seen > 10  # the rank-deficient cases were met


@pytest.mark.parametrize("size", [1e-300, 1e-160, 1e160, 1e300])
def test_small_eigenproblems_of_tiny_or_huge_entries_neither_overflow_nor_underflow(size):
    S = _symmetric(np.random.default_rng(7), 200, 2)[4:]
    want = np.linalg.eigvalsh(S) * size
    with np.errstate(all="raise"):
        lam, V = eigh_small(S * size)
        values = eigvalsh_small(S * size)
    scale = np.abs(want).max(axis=1, keepdims=True)
    assert np.max(np.abs(lam - want) / scale) < 1e-14 and np.max(np.abs(values - want) / scale) < 1e-14
    assert np.max(np.abs(np.swapaxes(V, 1, 2) @ V - np.eye(2))) < 1e-14


@pytest.mark.parametrize("shape", [(8, 6), (6, 3), (3, 6), (6, 6), (30, 18), (4, 1)])
def test_the_orthogonal_factor_is_numpys_to_the_bit(shape):
    from manipcli.subspaces import qr_q

    rng = np.random.default_rng(sum(shape))
    M = rng.standard_normal((200, *shape))
    M[0, :, 0] = 0.0  # a zero column
    Mt = np.swapaxes(rng.standard_normal((200, *shape[::-1])), 1, 2)  # not contiguous
    for X in (M, Mt):
        for complete in (False, True):
            want = np.linalg.qr(X, mode="complete" if complete else "reduced")[0]
            got = qr_q(X, complete=complete)
            assert got.shape == want.shape
            assert np.array_equal(got, want)


def test_the_orthogonal_factor_of_non_finite_entries_is_numpys():
    from manipcli.subspaces import qr_q

    M = np.ones((3, 4, 2))
    M[1, 0, 0] = np.nan
    assert np.array_equal(qr_q(M, complete=True), np.linalg.qr(M, mode="complete")[0], equal_nan=True)


def _permuted_blocks(rng: np.random.Generator, b: int, shapes: list[tuple[int, int, int]], zero_rows: int, zero_cols: int):
    """A stack block diagonal up to a permutation: blocks (rows, cols, rank) of random entries,
    zero rows and columns, rows and columns shuffled (the same way at every point)."""
    rows = sum(s[0] for s in shapes) + zero_rows
    cols = sum(s[1] for s in shapes) + zero_cols
    M = np.zeros((b, rows, cols))
    i = j = 0
    for nr, nc, r in shapes:
        M[:, i : i + nr, j : j + nc] = rng.standard_normal((b, nr, r)) @ rng.standard_normal((b, r, nc))
        i, j = i + nr, j + nc
    return M[:, rng.permutation(rows)][:, :, rng.permutation(cols)]


@pytest.mark.parametrize(
    ("shapes", "zero_rows", "zero_cols"),
    [
        ([(3, 1, 1)] * 6, 0, 0),  # a Stewart platform's J_a
        ([(3, 3, 2)] * 6, 0, 0),  # its J_p: each block rank deficient
        ([(3, 4, 3)] * 6, 0, 0),  # its J = [J_a J_p]
        ([(1, 1, 1), (3, 2, 2)], 2, 0),  # a five-bar's J_p
        ([(3, 2, 2), (3, 3, 3)], 0, 0),  # its J
        ([(2, 3, 1), (4, 2, 2), (1, 1, 0)], 1, 2),  # zero blocks, rows and columns
    ],
)
def test_block_diagonal_decisions_equal_those_of_the_whole_matrix(shapes, zero_rows, zero_cols):
    """Singular values and ranks decided block by block equal numpy's SVD of the whole matrix
    (the exactly dropped ones to round-off of the largest), and the kernels are orthonormal,
    annihilated and of the decided dimensions; also at points near the threshold (within a
    factor 2 of it, on either side) and where the blocks' ranks differ from point to point."""
    from manipcli.subspaces import blocks

    rng = np.random.default_rng(len(shapes) + zero_rows)
    b = 400
    M = _permuted_blocks(rng, b, shapes, zero_rows, zero_cols)
    pattern = (M != 0).any(axis=0)
    assert blocks(pattern) is not None
    s_whole = np.linalg.svd(M, compute_uv=False)
    thr = np.full(b, 1e-9)
    # points 0-19: one singular value moved to within a factor 2 of the threshold
    U, s, Vt = np.linalg.svd(M[:20], full_matrices=False)
    for i in range(20):
        kept = int(np.sum(s[i] > 1e-9))
        s[i, kept - 1] = 1e-9 * (0.5 + 0.04 * i if i < 10 else 1.15 + 0.09 * (i - 10))  # 0.5-0.86, 1.15-1.96 times
    near = (U * s[:, None, :]) @ Vt
    near[np.abs(near) < 1e-300] = 0.0
    M[:20] = near * (M[:20] != 0)  # the same zero pattern
    s_whole = np.linalg.svd(M, compute_uv=False)
    dec = decide(M, thr, "M", pattern=pattern)
    assert dec.parts is not None
    assert np.max(np.abs(dec.s - s_whole) / np.maximum(s_whole[:, :1], 1.0)) < 1e-13
    want_rank = np.sum(s_whole > thr[:, None], axis=1)
    assert np.array_equal(dec.rank, want_rank)
    margins = np.array([dec.decision(i).margin for i in range(b)])
    assert np.array_equal(dec.margins(), margins)
    for r in np.unique(dec.rank):
        idx = np.nonzero(dec.rank == r)[0]
        K, L = dec.ker(idx, int(r)), dec.coker(idx, int(r))
        assert K.shape == (len(idx), M.shape[2], M.shape[2] - r) and L.shape == (len(idx), M.shape[1], M.shape[1] - r)
        for B in (K, L):
            assert np.max(np.abs(np.swapaxes(B, 1, 2) @ B - np.eye(B.shape[2])), initial=0.0) < 1e-12
        scale = np.maximum(s_whole[idx, 0], 1.0)[:, None, None]
        assert np.max(np.abs(M[idx] @ K) / scale, initial=0.0) < 1e-8  # the near-threshold values are dropped
        assert np.max(np.abs(np.swapaxes(M[idx], 1, 2) @ L) / scale, initial=0.0) < 1e-8


def test_a_dense_stack_has_one_block():
    from manipcli.subspaces import blocks

    M = np.random.default_rng(0).standard_normal((4, 6))
    assert blocks(M != 0) is None
    M[0, 0] = 0.0  # a zero entry does not split it
    assert blocks(M != 0) is None
    M[:, 5] = 0.0  # a zero column is left out
    assert [(list(r), list(c)) for r, c in blocks(M != 0)] == [([0, 1, 2, 3], [0, 1, 2, 3, 4])]


def test_a_pattern_that_misses_a_non_zero_entry_is_not_used():
    rng = np.random.default_rng(3)
    M = _permuted_blocks(rng, 50, [(3, 4, 3)] * 2, 0, 0)
    pattern = (M != 0).any(axis=0)
    assert decide(M, np.full(50, 1e-9), "M", pattern=pattern).parts is not None
    M[7][~pattern] = 1e-3  # one point couples the blocks
    dec = decide(M, np.full(50, 1e-9), "M", pattern=pattern)
    assert dec.parts is None
    assert np.allclose(dec.s, np.linalg.svd(M, compute_uv=False), rtol=0, atol=1e-10)


@pytest.mark.parametrize("spec", ["stewart.yaml", "fivebar_a.yaml", "three_finger_soft.yaml", "planar_3rpr.yaml"])
def test_the_structures_pattern_holds_every_non_zero_and_its_blocks_change_no_result(spec):
    """``structural_pattern`` covers every non-zero entry of ``J`` at perturbed configurations,
    and the analysis decided block by block with it gives the ranks, margins' decisions and
    eigenvalues of the analysis of the whole matrices (eigenvalues to 1e-12 of the largest)."""
    from pathlib import Path

    from manipcli.analysis import Layout, analyze_stack
    from manipcli.assembly import assemble, constraint_at, structural_pattern
    from manipcli.loader import load_file
    from manipcli.registry import INDEX_NAMES

    loaded = load_file(str(Path(__file__).resolve().parent.parent / "specs" / spec))
    st = loaded.kinematics.structure
    asm = assemble(loaded.kinematics)
    weights = loaded.mechanism.weight_matrices()
    rng = np.random.default_rng(0)
    Q = np.asarray(st.q0, dtype=float) + 1e-3 * rng.standard_normal((64, len(st.q0)))
    Q[0] = st.q0
    P = np.broadcast_to(asm.reference_point, (64, 3))
    J_a, J_p, G, offset = constraint_at(st, Q, P)
    pattern = structural_pattern(st)
    act = st.actuated
    assert pattern.shape == (J_a.shape[1], len(act))
    assert not J_a[:, ~pattern[:, act]].any() and not J_p[:, ~pattern[:, ~act]].any()
    layout = Layout.of(asm)
    whole = analyze_stack(J_a, J_p, G, layout, weights, offset=offset, directions=False)
    blocked = analyze_stack(J_a, J_p, G, layout, weights, offset=offset, directions=False, pattern=pattern)
    for i in range(64):
        a, b = whole[i], blocked[i]
        assert a.mobility == b.mobility and a.statics == b.statics
        assert np.isclose(a.margin, b.margin, rtol=1e-6) or min(a.margin, b.margin) > 1e6  # round-off over round-off
        for name in INDEX_NAMES:
            x, y = a.indices[name].eigenvalues, b.indices[name].eigenvalues
            assert x.shape == y.shape
            if x.size:
                assert np.max(np.abs(x - y)) <= 1e-12 * np.max(np.abs(x))
