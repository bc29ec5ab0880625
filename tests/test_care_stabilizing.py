"""Issue 9: the CARE's stabilizing check, relative to the closed loop's scale and
to the sensitivity of its eigenvalues (riccati/stability.rs).

Equations are built backwards from a chosen closed loop A_cl, solution X and B, R:
A = A_cl + B R⁻¹ Bᵀ X, Q = −(AᵀX + XA − X B R⁻¹ Bᵀ X); X is the stabilizing
solution exactly when A_cl is stable (analytic reference), and scipy is the
second opinion."""

import warnings

import numpy as np
import pytest
import scipy.linalg as sl

from gramian import linalg
from gramian.exceptions import LinAlgWarning, SingularEquationError

EPS = np.finfo(float).eps


def _orth(n, seed):
    q, _ = np.linalg.qr(np.random.default_rng(seed).standard_normal((n, n)))
    return q


def _backwards(acl, seed, m=2):
    """(A, B, Q, R, X) with the closed loop A − B R⁻¹ Bᵀ X = acl."""
    n = acl.shape[0]
    rng = np.random.default_rng(seed)
    v = _orth(n, seed + 1)
    x = v @ np.diag(np.linspace(1.0, 3.0, n)) @ v.T
    b = rng.standard_normal((n, m))
    r = np.eye(m)
    a = acl + b @ np.linalg.solve(r, b.T @ x)
    q = -(a.T @ x + x @ a - x @ b @ np.linalg.solve(r, b.T @ x))
    return a, b, (q + q.T) / 2, r, x


def _closed_loop(a, b, r, x):
    return a - b @ np.linalg.solve(r, b.T @ x)


@pytest.mark.parametrize("mu", [1e-3, 1e-6, 1e-8])
def test_well_conditioned_eigenvalue_close_to_the_axis_is_accepted(mu):
    """A normal closed loop (rotated diagonal) with an eigenvalue at −μ, μ down to
    1e-8 (‖A_cl‖ ≈ 10, rounding level ≈ 1e-13; at 1e-9 the Hamiltonian eigenvalue
    test of the Schur method refuses first): stabilizing, accepted, and X is
    the analytic one."""
    n = 6
    u = _orth(n, 3)
    acl = u @ np.diag([-mu, -1.0, -2.0, -3.0, -5.0, -8.0]) @ u.T
    a, b, q, r, x_true = _backwards(acl, 7)
    x = linalg.solve_continuous_are(a, b, q, r)
    # the error is governed by 1/μ (the Lyapunov operator of the closed loop)
    assert np.linalg.norm(x - x_true) <= 1e-13 / mu * np.linalg.norm(x_true)
    assert np.linalg.eigvals(_closed_loop(a, b, r, x)).real.max() < 0
    xs = sl.solve_continuous_are(a, b, q, r)
    assert np.linalg.norm(x - x_true) <= 10 * np.linalg.norm(xs - x_true) + 1e-14


@pytest.mark.parametrize("mu, t, stabilizing", [
    # κ(−μ) ≈ t: the eigenvalue's uncertainty ε‖A_cl‖κ ≈ 2e-10 ≪ μ: accepted
    (1e-3, 1e3, True),
    # κ ≈ 1e8, ‖A_cl‖ ≈ 1e8: uncertainty ≈ 2 ≫ μ = 1e-6; A_cl is within μ/t = 1e-14
    # of a singular matrix: not numerically stabilizing, refused. The old absolute
    # rule (μ > 10 n ε ‖A_cl‖_F ≈ 1e-6·…) did not see the sensitivity.
    (1e-6, 1e8, False),
])
def test_sensitive_eigenvalue_near_the_axis(mu, t, stabilizing):
    n = 4
    acl = np.zeros((n, n))
    acl[:2, :2] = [[-mu, t], [0.0, -1.0]]
    acl[2:, 2:] = [[-2.0, 1.0], [-1.0, -2.0]]
    u = _orth(n, 5)
    acl = u @ acl @ u.T
    a, b, q, r, x_true = _backwards(acl, 11)
    if stabilizing:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", LinAlgWarning)
            x = linalg.solve_continuous_are(a, b, q, r)
        assert np.linalg.eigvals(_closed_loop(a, b, r, x)).real.max() < 0
        xs = sl.solve_continuous_are(a, b, q, r)
        err, err_scipy = (np.linalg.norm(v - x_true) / np.linalg.norm(x_true) for v in (x, xs))
        assert err <= max(10 * err_scipy, 1e-12), (err, err_scipy)
    else:
        with pytest.raises(SingularEquationError, match="stabiliz"):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", LinAlgWarning)
                linalg.solve_continuous_are(a, b, q, r)


def test_unstable_closed_loop_is_never_returned():
    """X of a closed loop with an eigenvalue at +1e-6 solves the equation but is not
    the stabilizing solution (the Hamiltonian has the pair ±1e-6; the stabilizing
    solution takes −1e-6 and lies close to X): whatever is returned has a stable
    closed loop (numpy's eigenvalues) and solves the equation, or
    SingularEquationError."""
    n = 5
    u = _orth(n, 9)
    acl = u @ np.diag([1e-6, -1.0, -2.0, -3.0, -4.0]) @ u.T
    a, b, q, r, x_bad = _backwards(acl, 13)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", LinAlgWarning)
            x = linalg.solve_continuous_are(a, b, q, r)
    except SingularEquationError:
        return
    assert np.linalg.eigvals(_closed_loop(a, b, r, x)).real.max() < 0
    res = a.T @ x + x @ a - x @ b @ np.linalg.solve(r, b.T @ x) + q
    assert np.linalg.norm(res) <= 1e-10 * np.linalg.norm(q)


def _nearly_unstabilizable(seed, n, shift, b_scale, m):
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((n, n)) / np.sqrt(n) + shift * np.eye(n)
    b = b_scale * rng.standard_normal((n, m))
    return a, b, np.eye(n), np.eye(m)


def test_issue_case_near_unstabilizable_is_refused():
    """The issue's case (n = 50, all modes unstable, ‖B‖ ≈ 1e-2): scipy returns an X
    whose closed loop is unstable; gramian raises SingularEquationError."""
    a, b, q, r = _nearly_unstabilizable(0, 50, 1.0, 1e-3, 2)
    xs = sl.solve_continuous_are(a, b, q, r)
    assert np.linalg.eigvals(_closed_loop(a, b, r, xs)).real.max() > 0.1
    with pytest.raises(SingularEquationError, match="stabiliz"):
        linalg.solve_continuous_are(a, b, q, r)


def _distance_to_instability(acl):
    """min over a frequency grid (refined at the eigenvalues' imaginary parts) of
    σ_min(A_cl − iωI): an upper estimate of the distance to the nearest matrix with
    an imaginary-axis eigenvalue."""
    n = acl.shape[0]
    lam = np.linalg.eigvals(acl)
    lim = np.abs(lam.imag).max() + 1.0
    grid = np.concatenate([np.linspace(-lim, lim, 801), lam.imag])
    return min(np.linalg.svd(acl - 1j * w * np.eye(n), compute_uv=False)[-1] for w in grid)


def test_truly_stabilizing_ill_conditioned_solution_is_accepted():
    """Barely stabilizable (n = 40, ‖X‖ ≈ 1e11, closed-loop entries ≈ 1e7): the
    closed-loop eigenvalues are sensitive (κ up to 1e7) but their margins exceed
    their uncertainty: accepted, with the warning of the large residual; the
    closed loop is stable by numpy and well away from instability relative to
    ε‖A_cl‖ (balanced), measured on a grid."""
    a, b, q, r = _nearly_unstabilizable(1, 40, 0.8, 4e-2, 3)
    with pytest.warns(LinAlgWarning):
        x = linalg.solve_continuous_are(a, b, q, r)
    acl = _closed_loop(a, b, r, x)
    assert np.linalg.eigvals(acl).real.max() < -1e-3
    bal, _ = sl.matrix_balance(acl, permute=False)
    assert _distance_to_instability(bal) > 10 * EPS * np.linalg.norm(bal)
