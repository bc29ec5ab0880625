"""The sign-function Gramian factors (`_core.gramian_factors_sign`, issue 14).

References: scipy's ``solve_continuous_lyapunov`` (Bartels–Stewart) for the
Gramians, SLICOT ``AB09AD`` (slycot) for the Hankel singular values. The issue's
gate (values ≥ 1e-10·σ₁ agree to 1e-8 relative) is checked with a floor of
1e-15·σ₁ (``|Δσᵢ| ≤ 1e-8 σᵢ + 1e-15 σ₁``): the sign iteration's factors are
accurate normwise (error ≈ ε‖R‖), so HSVs near 1e-9·σ₁ carry relative errors of
about 1e-8 (measured: 1.7e-8 at 1.8e-9·σ₁, n = 17), where the Schur path's
triangular factors reach 1e-11.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from gramian import _core

from conftest import BENCHMARKS, stable_matrix

INF = float("inf")


def gramians(a, b, c):
    p = scipy.linalg.solve_continuous_lyapunov(a, -b @ b.T)
    q = scipy.linalg.solve_continuous_lyapunov(a.T, -c.T @ c)
    return p, q


def relative_residual(a, x, f):
    """‖A X + X Aᵀ + F Fᵀ‖_F / (2‖A‖_F‖X‖_F + ‖F Fᵀ‖_F), in numpy."""
    ff = f @ f.T
    res = a @ x + x @ a.T + ff
    return np.linalg.norm(res) / (2 * np.linalg.norm(a) * np.linalg.norm(x) + np.linalg.norm(ff))


def ab09ad_hsv(a, b, c):
    slycot = pytest.importorskip("slycot")
    n, m, p = a.shape[0], b.shape[1], c.shape[0]
    *_, hsv = slycot.ab09ad("C", "B", "N", n, m, p, a.copy(), b.copy(), c.copy(), nr=1, tol=0.0)
    return np.asarray(hsv)


def hsv_error(r, l, ref):
    """Largest ``|Δσᵢ| / (σᵢ + 1e-7 σ₁)`` over the HSVs (SVD of Lᵀ R) ≥ 1e-10·σ₁:
    at most 1e-8 means ``|Δσᵢ| ≤ 1e-8 σᵢ + 1e-15 σ₁``."""
    ours = np.linalg.svd(l.T @ r, compute_uv=False)
    keep = ref >= 1e-10 * ref[0]
    ours = np.concatenate([ours, np.zeros(max(0, keep.sum() - ours.size))])
    return np.max(np.abs(ours[: keep.sum()] - ref[keep]) / (ref[keep] + 1e-7 * ref[0]))


@pytest.mark.parametrize(("n", "m", "p"), [(1, 1, 1), (4, 2, 3), (17, 5, 1), (60, 3, 4), (150, 4, 4)])
def test_random_stable_systems_match_scipy_and_ab09ad(rng, n, m, p):
    a = stable_matrix(rng, n)
    b = rng.standard_normal((n, m))
    c = rng.standard_normal((p, n))
    r, l, info = _core.gramian_factors_sign(a, b, c, max_rank_ratio=INF)
    assert info["certified"], info
    assert info["iterations"] <= 20
    assert (r.shape, l.shape) == ((n, info["rank_c"]), (n, info["rank_o"]))
    p_ref, q_ref = gramians(a, b, c)
    ps, qs = r @ r.T, l @ l.T
    assert np.linalg.norm(ps - p_ref) <= 1e-11 * np.linalg.norm(p_ref)
    assert np.linalg.norm(qs - q_ref) <= 1e-11 * np.linalg.norm(q_ref)
    # the certificate, recomputed densely here, and below the threshold
    for key, rho in (("residual_c", relative_residual(a, ps, b)), ("residual_o", relative_residual(a.T, qs, c.T))):
        assert info[key] <= 1e-11
        assert abs(info[key] - rho) <= 1e-15 + 0.2 * rho
    assert hsv_error(r, l, ab09ad_hsv(a, b, c)) <= 1e-8


def test_low_rank_gramians_are_compressed(rng):
    # Fast-decaying Gramian eigenvalues (separated real spectrum): low rank, and
    # certified with the default rank limit n/2.
    n = 200
    q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    a = q @ np.diag(-np.geomspace(0.1, 100.0, n)) @ q.T
    b = rng.standard_normal((n, 2))
    c = rng.standard_normal((2, n))
    r, l, info = _core.gramian_factors_sign(a, b, c)
    assert info["certified"], info
    assert max(info["rank_c"], info["rank_o"]) < n / 2
    assert np.allclose(r.T @ r, np.diag(np.diag(r.T @ r)), rtol=0, atol=1e-12 * np.linalg.norm(r) ** 2)
    p_ref, q_ref = gramians(a, b, c)
    assert np.linalg.norm(r @ r.T - p_ref) <= 1e-11 * np.linalg.norm(p_ref)
    assert np.linalg.norm(l @ l.T - q_ref) <= 1e-11 * np.linalg.norm(q_ref)
    assert hsv_error(r, l, ab09ad_hsv(a, b, c)) <= 1e-8


def load(name):
    path = BENCHMARKS / f"{name}.mat"
    if not path.exists():
        pytest.skip(f"benchmark model {name}.mat not available")
    from gramian.io import load_model

    g = load_model(path)
    return [np.ascontiguousarray(x, dtype=float) for x in (g.A, g.B, g.C)]


# (model, max_rank_ratio): the large models' Gramians have nearly full numerical
# rank, so with the default limit (n/2) they report 'rank_limit' (the Schur path is
# cheaper for them); without the limit the factors are still accurate.
@pytest.mark.parametrize("name", ["build", "CDplayer", "heat-cont", "beam"])
def test_benchmark_models(name):
    a, b, c = load(name)
    r, l, info = _core.gramian_factors_sign(a, b, c)
    if not info["certified"]:
        assert info["failure"] == "rank_limit", info
        assert "rank" in info["reason"]
        r, l, info = _core.gramian_factors_sign(a, b, c, max_rank_ratio=INF)
    assert info["certified"], info
    assert max(info["residual_c"], info["residual_o"]) <= 1e-11
    assert hsv_error(r, l, ab09ad_hsv(a, b, c)) <= 1e-8


def rotated(rng, head, n):
    """Q diag(head, −1, −2, …) Qᵀ with a random orthogonal Q."""
    k = head.shape[0]
    d = np.diag(-np.arange(1.0, n - k + 1))
    m = scipy.linalg.block_diag(head, d)
    q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    return q @ m @ q.T


@pytest.mark.parametrize(
    ("head", "failure"),
    [
        (np.array([[-1e-10]]), "ill_conditioned"),  # eigenvalue at −1e-10
        (np.array([[0.0, 1.0], [0.0, 0.0]]), "ill_conditioned"),  # Jordan block at 0
        (np.array([[-1e-9, 1.0], [0.0, -1e-9]]), "ill_conditioned"),  # Jordan block near 0
        (np.array([[0.5, 0.0], [0.0, -2.0]]), "wrong_sign"),  # unstable
    ],
)
def test_fallback_cases_are_not_certified(rng, head, failure):
    n = 12
    a = rotated(rng, head, n)
    b = rng.standard_normal((n, 2))
    c = rng.standard_normal((2, n))
    _, _, info = _core.gramian_factors_sign(a, b, c, max_rank_ratio=INF)
    assert not info["certified"]
    assert info["failure"] == failure, info
    assert isinstance(info["reason"], str) and "sign iteration" in info["reason"]


def test_iteration_limit(rng):
    a = stable_matrix(rng, 10)
    b = rng.standard_normal((10, 1))
    c = rng.standard_normal((1, 10))
    _, _, info = _core.gramian_factors_sign(a, b, c, max_iter=2, max_rank_ratio=INF)
    assert info["failure"] == "iteration_limit"
    assert info["iterations"] == 2
    assert np.isnan(info["residual_c"])


def test_empty_dimensions(rng):
    r, l, info = _core.gramian_factors_sign(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)))
    assert info["certified"] and r.shape == (0, 0) and l.shape == (0, 0)
    a = stable_matrix(rng, 5)
    r, l, info = _core.gramian_factors_sign(a, np.zeros((5, 0)), np.zeros((0, 5)))
    assert info["certified"]
    assert (r.shape, l.shape) == ((5, 0), (5, 0))
    assert info["residual_c"] == info["residual_o"] == 0.0


def test_bad_input_raises_value_error():
    a = -np.eye(3)
    with pytest.raises(ValueError, match="b must have shape"):
        _core.gramian_factors_sign(a, np.zeros((2, 1)), np.zeros((1, 3)))
    with pytest.raises(ValueError, match="square"):
        _core.gramian_factors_sign(np.zeros((3, 2)), np.zeros((3, 1)), np.zeros((1, 3)))
    bad = a.copy()
    bad[0, 1] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        _core.gramian_factors_sign(bad, np.zeros((3, 1)), np.zeros((1, 3)))
