"""The sign-function CARE (issue 14): ``solve_continuous_are(method=...)``.

References: scipy.linalg.solve_continuous_are (QZ on the extended pencil) and
SLICOT SB02MD through python-control, plus the residual of the equation
computed here in numpy. The path that ran is read from the private kernel
``_core.solve_continuous_are_method`` (the public function returns X only,
as scipy's does).
"""

import numpy as np
import pytest
import scipy.linalg as sl

from gramian import _core
from gramian import linalg as gl
from gramian.benchmarks import riccati_problem
from gramian.exceptions import ConvergenceError, LinAlgError, SingularEquationError


def residual(a, b, q, r, x, e=None, s=None):
    """Relative residual of Aᵀ X E + Eᵀ X A − (Eᵀ X B + S) R⁻¹ (Bᵀ X E + Sᵀ) + Q."""
    e = np.eye(a.shape[0]) if e is None else e
    s = np.zeros_like(b) if s is None else s
    atxe = a.T @ x @ e
    nmat = b.T @ x @ e + s.T
    quad = nmat.T @ np.linalg.solve(r, nmat)
    f = atxe + atxe.T - quad + q
    return np.linalg.norm(f) / (2 * np.linalg.norm(atxe) + np.linalg.norm(quad) + np.linalg.norm(q))


def path(a, b, q, r, e=None, s=None, method="auto"):
    """(X, residual, method used, fallback reason, sign iterations)."""
    x, _rcond, _res0, res, _refined, used, fallback, its = _core.solve_continuous_are_method(
        a, b, q, r, e, s, True, method)
    return x, res, used, fallback, its


@pytest.mark.parametrize("n", [50, 120, 250, 400])
def test_sign_schur_scipy_agree_on_random_systems(n):
    a, b, q, r = riccati_problem(n, np.random.default_rng(n))
    x_ref = sl.solve_continuous_are(a, b, q, r)
    x_sign = gl.solve_continuous_are(a, b, q, r, method="sign")
    x_schur = gl.solve_continuous_are(a, b, q, r, method="schur")
    x_auto = gl.solve_continuous_are(a, b, q, r)
    scale = np.abs(x_ref).max()
    for x in (x_sign, x_schur, x_auto):
        assert np.abs(x - x_ref).max() <= 1e-9 * scale
        np.testing.assert_array_equal(x, x.T)
    r_sign, r_schur, r_ref = (residual(a, b, q, r, x) for x in (x_sign, x_schur, x_ref))
    # the sign path is accepted at the Schur path's level, never worse than scipy's
    assert r_sign <= 1e-13 and r_schur <= 1e-13
    assert r_sign <= max(10 * r_schur, r_ref)
    _, _, used, fallback, its = path(a, b, q, r)
    assert used == ("sign" if n >= 200 else "schur") and fallback is None
    if used == "sign":
        assert 1 <= its <= 40


def test_matches_slicot_sb02md():
    control = pytest.importorskip("control")
    pytest.importorskip("slycot")
    a, b, q, r = riccati_problem(300, np.random.default_rng(7), q_identity=True)
    x_ref = control.care(a, b, q, r, method="slycot")[0]
    x, res, used, _, its = path(a, b, q, r, method="sign")
    assert used == "sign" and its > 0
    assert np.abs(x - x_ref).max() <= 1e-9 * np.abs(x_ref).max()
    assert res <= residual(a, b, q, r, x_ref) + 1e-15


def carex_cases():
    """CAREX-like examples (Benner–Laub–Mehrmann 1995 style): (name, a, b, q, r)."""
    # 1: Laub's 2×2 (CAREX 1.1), solution [[2, 1], [1, 2]] ... checked against scipy
    yield "carex1.1", np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]]), \
        np.eye(2), np.eye(1)
    # 2: unstable, ill-scaled (CAREX 1.2-like)
    yield "carex1.2", np.array([[4.0, 3.0], [-4.5, -3.5]]), np.array([[1.0], [-1.0]]), \
        np.array([[9.0, 6.0], [6.0, 4.0]]), np.eye(1)
    # 3: string of n masses (CAREX 4.4-like, lightly damped), order 2k = 240
    k = 120
    lap = 2 * np.eye(k) - np.eye(k, k=1) - np.eye(k, k=-1)
    a = np.block([[np.zeros((k, k)), np.eye(k)], [-lap, -0.2 * np.eye(k)]])
    b = np.zeros((2 * k, 2))
    b[k, 0] = b[-1, 1] = 1.0
    yield "masses240", a, b, np.eye(2 * k), np.eye(2)
    # 4: heat equation (CAREX 4.1-like), order 250
    n = 250
    h = 1.0 / (n + 1)
    a = (-2 * np.eye(n) + np.eye(n, k=1) + np.eye(n, k=-1)) / h**2 * 1e-3
    b = np.ones((n, 1))
    c = np.zeros((1, n))
    c[0, n // 3:2 * n // 3] = 1.0
    yield "heat250", a, b, c.T @ c, np.eye(1)


@pytest.mark.parametrize("case", list(carex_cases()), ids=lambda c: c[0])
def test_carex_like_examples(case):
    _, a, b, q, r = case
    x_ref = sl.solve_continuous_are(a, b, q, r)
    for method in ("auto", "sign", "schur"):
        try:
            x = gl.solve_continuous_are(a, b, q, r, method=method)
        except LinAlgError:
            assert method == "sign"  # documented: forced sign may refuse
            continue
        assert np.abs(x - x_ref).max() <= 1e-8 * np.abs(x_ref).max()
        assert residual(a, b, q, r, x) <= max(1e-12, 10 * residual(a, b, q, r, x_ref))


def near_axis(delta, n=200):
    """99 damped blocks controllable from B, one at −δ ± i uncontrollable:
    Hamiltonian eigenvalues ±(δ ± i)."""
    a = np.zeros((n, n))
    for k in range(n // 2):
        damp, om = (delta, 1.0) if k == 0 else (1.0, 0.1 * k)
        a[2 * k:2 * k + 2, 2 * k:2 * k + 2] = [[-damp, om], [-om, -damp]]
    b = np.random.default_rng(3).standard_normal((n, 3))
    b[:2] = 0.0
    return a, b, np.eye(n), np.eye(3)


def test_forced_sign_refuses_eigenvalues_near_the_axis_and_auto_falls_back():
    a, b, q, r = near_axis(1e-9)
    # documented: an ill-conditioned iterate (SingularEquationError) or the step
    # limit (ConvergenceError), both LinAlgError
    with pytest.raises((SingularEquationError, ConvergenceError), match="sign iteration"):
        gl.solve_continuous_are(a, b, q, r, method="sign")
    x, res, used, fallback, _ = path(a, b, q, r)
    assert used == "schur" and fallback.startswith("sign iteration (CARE)")
    x_ref = sl.solve_continuous_are(a, b, q, r)
    # the uncontrollable block: Aᵀ X + X A + I = 0 there, X = I / (2δ)
    assert abs(x[0, 0] * 2e-9 - 1) < 1e-6
    # (scipy's X₁₁ is 9.2e6 here, 98 % off); the damped part agrees with scipy
    assert np.abs(x[2:, 2:] - x_ref[2:, 2:]).max() <= 1e-6 * np.abs(x_ref[2:, 2:]).max()
    assert res <= 1e-12 and residual(a, b, q, r, x) <= 1e-12


def test_generalized_e_and_cross_term_s():
    rng = np.random.default_rng(11)
    n, m = 220, 3
    a, b, q, r = riccati_problem(n, rng)
    r = np.array([[2.0, 0.3, 0.0], [0.3, 1.0, 0.1], [0.0, 0.1, 1.5]])
    e = np.eye(n) + 0.02 * rng.standard_normal((n, n)) / np.sqrt(n)
    s = 0.01 * rng.standard_normal((n, m))
    # scipy's X has relative residual 2.6e-2 on this equation, so the reference
    # is the numpy residual and closed-loop spectrum of each solution
    x_schur = None
    for method in ("schur", "sign", "auto"):
        x, res, used, fallback, _ = path(a, b, q, r, e, s, method)
        assert used == ("schur" if method == "schur" else "sign"), fallback
        assert residual(a, b, q, r, x, e, s) <= 1e-13
        k = np.linalg.solve(r, b.T @ x @ e + s.T)
        assert np.linalg.eigvals(np.linalg.solve(e, a - b @ k)).real.max() < 0
        x_schur = x if x_schur is None else x_schur
        assert np.abs(x - x_schur).max() <= 1e-10 * np.abs(x_schur).max()
    assert residual(a, b, q, r, sl.solve_continuous_are(a, b, q, r, e=e, s=s), e, s) > 1e-3


def test_no_stabilizing_solution_forced_sign():
    # unstable mode 1 not reachable from b
    n = 200
    a = -np.eye(n)
    a[0, 0] = 1.0
    b = np.ones((n, 1))
    b[0] = 0.0
    with pytest.raises(LinAlgError):
        gl.solve_continuous_are(a, b, np.eye(n), np.eye(1), method="sign")
    with pytest.raises(LinAlgError):
        gl.solve_continuous_are(a, b, np.eye(n), np.eye(1))


def test_method_keyword_validation_and_scipy_signature():
    a, b, q, r = riccati_problem(20, np.random.default_rng(0))
    with pytest.raises(ValueError, match="method"):
        gl.solve_continuous_are(a, b, q, r, method="qz")
    with pytest.raises(ValueError, match="real equations"):
        gl.solve_continuous_are(a + 0j, b, q, r, method="sign")
    with gl.scipy_backend():
        x = sl.solve_continuous_are(a, b, q, r, None, None, True)
    np.testing.assert_allclose(x, gl.solve_continuous_are(a, b, q, r), rtol=0, atol=0)
