"""Balanced LQG truncation: characteristic values against scipy, the coprime-factor bound."""

import numpy as np
import pytest
import scipy.linalg as sla

import gramian
from gramian import StateSpace
from gramian.systems import error_system

from conftest import random_matrix, rel


def unstable_system(rng, n=16, m=2, p=2, *, d=False, discrete=False):
    """A random system with a few unstable poles (continuous) or poles outside the circle."""
    a = random_matrix(rng, n) / np.sqrt(n)
    if discrete:
        a *= 1.2 / np.max(np.abs(np.linalg.eigvals(a)))
    dm = random_matrix(rng, p, m) if d else np.zeros((p, m))
    return StateSpace(a, random_matrix(rng, n, m), random_matrix(rng, p, n), dm,
                      dt=1.0 if discrete else None)


def scipy_characteristic_values(g):
    """μ = √eig(XY) with scipy's Riccati solvers (an independent reference)."""
    a, b, c, d = g.A, g.B, g.C, g.D
    solve = sla.solve_discrete_are if g.dt is not None else sla.solve_continuous_are
    x = solve(a, b, c.T @ c, np.eye(g.m) + d.T @ d, s=c.T @ d)
    y = solve(a.T, c.T, b @ b.T, np.eye(g.p) + d @ d.T, s=b @ d.T)
    mu = np.sqrt(np.abs(np.linalg.eigvals(x @ y)))
    return np.sort(mu)[::-1]


def coprime_factors(g):
    """Normalized right coprime factors [N; M] of G (D = 0) from its control Riccati X."""
    x = sla.solve_continuous_are(g.A, g.B, g.C.T @ g.C, np.eye(g.m))
    f = -g.B.T @ x
    return StateSpace(g.A + g.B @ f, g.B, np.vstack([g.C, f]), np.vstack([g.D, np.eye(g.m)]))


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("d", [False, True])
@pytest.mark.parametrize("discrete", [False, True])
def test_characteristic_values_against_scipy(seed, d, discrete):
    g = unstable_system(np.random.default_rng(seed), d=d, discrete=discrete)
    ref = scipy_characteristic_values(g)
    mu = gramian.lqg_characteristic_values(g)
    assert np.all(np.diff(mu) <= 0)
    # eig(XY) of the reference has an absolute error ~ ε‖X‖‖Y‖ in μ², so compare μ²
    assert np.allclose(mu**2, ref**2, rtol=1e-7, atol=1e-12 * ref[0] ** 2)
    red = gramian.lqg_bt(g, 6)
    assert np.array_equal(red.hsv, mu)


@pytest.mark.parametrize("seed", range(3))
def test_reduced_model_is_lqg_balanced_and_bound_holds(seed):
    g = unstable_system(np.random.default_rng(seed))
    r = 6
    red = gramian.lqg_bt(g, r)
    assert red.order == r and red.sys.n == r and red.method == "lqg_bt"
    assert np.allclose(red.Ti @ g.A @ red.T, red.sys.A, atol=1e-10 * np.linalg.norm(g.A))
    mu = red.hsv
    # truncating an LQG-balanced realization gives an LQG-balanced one: X_r = Y_r = diag(μ_1..μ_r)
    xr = sla.solve_continuous_are(red.sys.A, red.sys.B, red.sys.C.T @ red.sys.C, np.eye(g.m))
    yr = sla.solve_continuous_are(red.sys.A.T, red.sys.C.T, red.sys.B @ red.sys.B.T, np.eye(g.p))
    assert np.allclose(xr, np.diag(mu[:r]), atol=1e-7 * mu[0])
    assert np.allclose(yr, np.diag(mu[:r]), atol=1e-7 * mu[0])
    tail = mu[r:]
    assert red.error_bound == pytest.approx(2 * np.sum(tail / np.sqrt(1 + tail**2)))
    # the bound is on the normalized right coprime factors
    err, _ = gramian.hinf_norm(error_system(coprime_factors(g), coprime_factors(red.sys)))
    assert err <= red.error_bound * (1 + 1e-8)


def test_invariant_under_state_transformation(rng):
    g = unstable_system(rng, d=True)
    t = random_matrix(rng, g.n) + 3 * np.eye(g.n)
    h = StateSpace(np.linalg.solve(t, g.A @ t), np.linalg.solve(t, g.B), g.C @ t, g.D)
    mu_g, mu_h = gramian.lqg_characteristic_values(g), gramian.lqg_characteristic_values(h)
    assert np.allclose(mu_g, mu_h, rtol=1e-7)
    w = 1j * np.logspace(-2, 2, 9)
    assert rel(gramian.lqg_bt(g, 5).sys(w), gramian.lqg_bt(h, 5).sys(w)) < 1e-6


def test_unstable_poles_kept_when_order_is_full(rng):
    g = unstable_system(rng)
    red = gramian.lqg_bt(g, g.n)
    w = 1j * np.logspace(-2, 2, 7)
    assert rel(red.sys(w), g(w)) < 1e-9
    assert red.error_bound == 0.0


def test_tol_selection_and_bad_order(rng):
    g = unstable_system(rng)
    red = gramian.lqg_bt(g, tol=1e-2)
    assert red.error_bound <= 1e-2
    if red.order > 0:
        assert gramian.lqg_bt(g, red.order - 1).error_bound > 1e-2
    with pytest.raises(ValueError, match="order"):
        gramian.lqg_bt(g, g.n + 1)
    with pytest.raises(ValueError, match="exactly one"):
        gramian.lqg_bt(g)


def test_discrete_has_no_proven_bound(rng):
    g = unstable_system(rng, discrete=True)
    red = gramian.lqg_bt(g, 5)
    assert red.error_bound is None and red.sys.dt == 1.0
    assert red.info["coprime_factor_bound"] > 0


def test_no_stabilizing_solution_raises():
    # an unstable mode that the input cannot reach
    g = StateSpace(np.diag([1.0, -1.0]), [[0.0], [1.0]], [[1.0, 1.0]])
    with pytest.raises(np.linalg.LinAlgError):
        gramian.lqg_bt(g, 1)
