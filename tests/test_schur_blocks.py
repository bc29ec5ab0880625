"""Reducible matrices: the Schur form computed block by block (a symmetric
permutation to block upper triangular form) against scipy, slycot and the dense path."""

import numpy as np
import pytest
import scipy.linalg as sl
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

import gramian
from gramian import linalg
from gramian.exceptions import LinAlgError
from gramian.reduction import balanced_truncation
from gramian.systems import StateSpace

from conftest import BENCHMARKS, layouts, rel
from test_schur import assert_real_schur


def block_matrix(rng, sizes, *, coupled, stable=False):
    """Random diagonal blocks of the given sizes (coupled to the later ones when
    `coupled`; Hurwitz and well conditioned when `stable`), hidden by a random
    symmetric permutation; returns (A, permutation)."""
    n = sum(sizes)
    b = np.zeros((n, n))
    start = 0
    for s in sizes:
        blk = rng.standard_normal((s, s))
        if stable:  # eigenvalues near −c, c ∈ [1, 3]: well conditioned
            blk = 0.5 * blk / np.sqrt(s) - rng.uniform(1.0, 3.0) * np.eye(s)
        b[start : start + s, start : start + s] = blk
        if coupled:
            b[start : start + s, start + s :] = 0.1 * rng.standard_normal((s, n - start - s))
        start += s
    p = rng.permutation(n)
    a = np.empty_like(b)
    a[np.ix_(p, p)] = b
    return a, p


def strong_components(a):
    """(count, label per state) of the strongly connected components of A's graph."""
    return connected_components(sp.csr_matrix(a), directed=True, connection="strong")


def n_strong_components(a):
    return strong_components(a)[0]


def eig_error(ours, ref):
    """Largest distance of each reference eigenvalue to its nearest unmatched one of
    `ours` (greedy matching: robust to the near-ties that defeat sorting)."""
    left = list(ours)
    worst = 0.0
    for x in ref:
        j = int(np.argmin(np.abs(np.array(left) - x)))
        worst = max(worst, abs(left.pop(j) - x))
    return worst


def ab09ad(g, r):
    slycot = pytest.importorskip("slycot")
    nr, ar, br, cr, hsv = slycot.ab09ad("C", "B", "N", g.n, g.m, g.p, g.A.copy(), g.B.copy(),
                                        g.C.copy(), nr=r, tol=0.0)
    assert nr == r
    return StateSpace(ar, br, cr), hsv


def frequency_response(g, w):
    return np.array([g.C @ np.linalg.solve(1j * x * np.eye(g.n) - g.A, g.B) + g.D for x in w])


def assert_hsv_close(ours, ref, rtol=1e-8):
    k = ref > 1e-10 * ref[0]  # the numerically meaningful part
    assert np.max(np.abs(ours[k] - ref[k]) / ref[k]) <= rtol


SIZES = [1, 2, 2, 5, 1, 3, 90, 2, 1, 2, 4]


@pytest.mark.parametrize("coupled", [False, True], ids=["diagonal", "triangular"])
def test_schur_of_permuted_blocks(rng, coupled):
    a, _ = block_matrix(rng, SIZES, coupled=coupled)
    assert n_strong_components(a) == len(SIZES)
    t, z = linalg.schur(a)
    assert_real_schur(a, t, z)
    ref = sl.eigvals(a)
    assert eig_error(sl.eigvals(t), ref) <= 1e-10 * np.abs(ref).max()


@pytest.mark.parametrize("layout", ["C", "F", "strided"])
def test_layouts_give_the_same_blocks(rng, layout):
    a, _ = block_matrix(rng, SIZES, coupled=True)
    t0, z0 = linalg.schur(a)
    t, z = linalg.schur(layouts(a)[layout])
    assert np.array_equal(t, t0) and np.array_equal(z, z0)


def test_diagonal_and_zero_lines(rng):
    d = np.diag(rng.standard_normal(12))
    t, z = linalg.schur(d)
    assert_real_schur(d, t, z)
    assert np.array_equal(np.sort(np.diag(t)), np.sort(np.diag(d)))  # exact: nothing to compute
    a = rng.standard_normal((40, 40))
    a[7, :] = 0.0
    a[:, 23] = 0.0
    a[23, 23] = 2.0
    t, z = linalg.schur(a)
    assert_real_schur(a, t, z)
    assert eig_error(sl.eigvals(t), sl.eigvals(a)) <= 1e-10 * np.abs(np.diag(t)).max()


def test_sorted_schur_of_blocks(rng):
    a, _ = block_matrix(rng, SIZES, coupled=True)
    t, z, sdim = linalg.schur(a, sort="lhp")
    assert sdim == np.sum(np.linalg.eigvals(a).real < 0)
    assert_real_schur(a, t, z, tol=1e-12)
    assert np.all(sl.eigvals(t[:sdim, :sdim]).real < 0)


def test_non_finite_sparse_matrix_is_rejected():
    a = np.diag([1.0, 2.0, 3.0])
    a[0, 2] = np.nan
    with pytest.raises((ValueError, LinAlgError)):
        linalg.schur(a, check_finite=False)


def test_random_block_system_against_slycot(rng):
    a, p = block_matrix(rng, [2] * 60 + [1] * 10 + [6, 3], coupled=False, stable=True)
    n = a.shape[0]
    g = StateSpace(a, rng.standard_normal((n, 3)), rng.standard_normal((2, n)))
    ref_red, ref_hsv = ab09ad(g, 10)
    assert_hsv_close(gramian.hsv(g), ref_hsv)
    red = balanced_truncation(g, 10)
    assert_hsv_close(red.hsv, ref_hsv)
    w = np.geomspace(1e-2, 1e2, 15)
    assert rel(frequency_response(red.sys, w), frequency_response(ref_red, w)) < 1e-8
    # The same system behind a dense orthogonal change of basis (dense Schur path).
    q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    dense = StateSpace(q.T @ g.A @ q, q.T @ g.B, g.C @ q)
    assert_hsv_close(gramian.hsv(dense), gramian.hsv(g))


def iss1r():
    path = BENCHMARKS / "iss1R.mat"
    if not path.exists():
        pytest.skip("benchmark model iss1R.mat not available")
    from gramian.io import load_model

    return load_model(path)


def test_iss1r_schur():
    g = iss1r()
    k, label = strong_components(g.A)
    assert k == 135  # 135 decoupled 2×2 modal blocks
    t, z = linalg.schur(g.A)
    assert_real_schur(g.A, t, z)
    # Reference: the eigenvalues of each modal block on its own (numpy).
    ref = np.concatenate([np.linalg.eigvals(g.A[np.ix_(label == c, label == c)]) for c in range(k)])
    assert eig_error(sl.eigvals(t), ref) <= 1e-13 * np.abs(ref).max()
    # T is block diagonal here: the coupling of the modes is exactly zero.
    assert not np.any(np.triu(t, 2))


def test_iss1r_balanced_truncation_against_slycot():
    g = iss1r()
    ref_red, ref_hsv = ab09ad(g, 10)
    assert_hsv_close(gramian.hsv(g), ref_hsv)
    red = balanced_truncation(g, 10)
    assert_hsv_close(red.hsv, ref_hsv)
    w = np.geomspace(0.1, 100.0, 25)
    assert rel(frequency_response(red.sys, w), frequency_response(ref_red, w)) < 1e-6
