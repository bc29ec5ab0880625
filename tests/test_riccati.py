"""Continuous and discrete algebraic Riccati equations against scipy.linalg.

References: scipy.linalg.solve_continuous_are / solve_discrete_are (QZ on the
extended pencils), residuals of the original equations, closed-loop stability
of the returned solution, and closed-form scalar solutions.
"""

import warnings

import numpy as np
import pytest
import scipy.linalg as sl
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import gramian
from gramian import linalg
from gramian.exceptions import LinAlgError, LinAlgWarning, SingularEquationError

from conftest import rel


def _fro(m):
    """Frobenius norm without overflow in its sum of squares (X may be ~1e157)."""
    big = np.abs(m).max(initial=0.0)
    return float(np.linalg.norm(m / big) * big) if big > 0 else 0.0


def care_parts(a, b, q, r, x, e=None, s=None):
    """Residual of the CARE over the sum of its terms, and the gain K."""
    n, m = b.shape
    e = np.eye(n) if e is None else e
    s = np.zeros((n, m)) if s is None else s
    xe = x @ e
    nmat = b.conj().T @ xe + s.conj().T
    k = np.linalg.solve(r, nmat)
    atxe = a.conj().T @ xe
    quad = nmat.conj().T @ k
    f = atxe + atxe.conj().T - quad + q
    terms = 2 * _fro(atxe) + _fro(quad) + _fro(q)
    return _fro(f) / (terms if terms else 1.0), k


def dare_parts(a, b, q, r, x, e=None, s=None):
    n, m = b.shape
    e = np.eye(n) if e is None else e
    s = np.zeros((n, m)) if s is None else s
    atxa = a.conj().T @ x @ a
    etxe = e.conj().T @ x @ e
    nmat = b.conj().T @ x @ a + s.conj().T
    k = np.linalg.solve(r + b.conj().T @ x @ b, nmat)
    quad = nmat.conj().T @ k
    f = atxa - etxe - quad + q
    terms = _fro(atxa) + _fro(etxe) + _fro(quad) + _fro(q)
    return _fro(f) / (terms if terms else 1.0), k


def closed_loop_eigenvalues(a, b, k, e=None):
    acl = a - b @ k
    return np.linalg.eigvals(acl if e is None else np.linalg.solve(e, acl))


def random_problem(rng, n, m, *, complex_=False, shift=0.8, with_e=False, with_s=False):
    """A has a few unstable modes (Gaussian / √n − shift·I); Q = CᵀC + I/10, R SPD."""

    def g(*shape):
        z = rng.standard_normal(shape)
        return z + 1j * rng.standard_normal(shape) if complex_ else z

    a = g(n, n) / np.sqrt(max(n, 1)) - shift * np.eye(n)
    b = g(n, m)
    c = g(2, n)
    q = c.conj().T @ c + 0.1 * np.eye(n)
    rr = g(m, m)
    r = rr @ rr.conj().T + m * np.eye(m)
    e = np.eye(n) + 0.2 * g(n, n) / np.sqrt(max(n, 1)) if with_e else None
    s = 0.1 * g(n, m) if with_s else None
    return a, b, q, r, e, s


def scipy_reference(solve, a, b, q, r, e=None, s=None):
    """scipy's solution; when its generalized (E ≠ I) solver gives up, scipy on the
    congruent E = I equation (Â = A E⁻¹, Q̂ = E⁻ᴴ Q E⁻¹, Ŝ = E⁻ᴴ S), same X."""
    try:
        return solve(a, b, q, r, e, s)
    except np.linalg.LinAlgError:
        if e is None:
            raise
    ei = np.linalg.inv(e)
    qh = ei.conj().T @ q @ ei
    return solve(a @ ei, b, (qh + qh.conj().T) / 2, r, None, None if s is None else ei.conj().T @ s)


def check_care(a, b, q, r, e=None, s=None, *, tol=1e-11, balanced=True):
    x = linalg.solve_continuous_are(a, b, q, r, e, s, balanced=balanced)
    assert x.shape == a.shape
    np.testing.assert_array_equal(x, x.conj().T)
    res, k = care_parts(a, b, q, r, x, e, s)
    assert res < tol, res
    assert np.all(closed_loop_eigenvalues(a, b, k, e).real < 0)
    return x


def check_dare(a, b, q, r, e=None, s=None, *, tol=1e-11, balanced=True):
    x = linalg.solve_discrete_are(a, b, q, r, e, s, balanced=balanced)
    assert x.shape == a.shape
    np.testing.assert_array_equal(x, x.conj().T)
    res, k = dare_parts(a, b, q, r, x, e, s)
    assert res < tol, res
    assert np.all(np.abs(closed_loop_eigenvalues(a, b, k, e)) < 1)
    return x


# ------------------------------------------------------------------ continuous


@pytest.mark.parametrize("n", [1, 2, 3, 5, 10, 40, 150])
@pytest.mark.parametrize("m", [1, 3])
def test_care_matches_scipy(rng, n, m):
    a, b, q, r, _, _ = random_problem(rng, n, m)
    x = check_care(a, b, q, r)
    xs = sl.solve_continuous_are(a, b, q, r)
    assert rel(x, xs) < 1e-8


@pytest.mark.parametrize("n", [1, 4, 30])
@pytest.mark.parametrize("with_e, with_s", [(True, False), (False, True), (True, True)])
def test_care_generalized_matches_scipy(rng, n, with_e, with_s):
    a, b, q, r, e, s = random_problem(rng, n, 2, with_e=with_e, with_s=with_s)
    x = check_care(a, b, q, r, e, s)
    assert rel(x, scipy_reference(sl.solve_continuous_are, a, b, q, r, e, s)) < 1e-8


@pytest.mark.parametrize("n", [1, 3, 20])
@pytest.mark.parametrize("generalized", [False, True])
def test_care_complex_matches_scipy(rng, n, generalized):
    a, b, q, r, e, s = random_problem(rng, n, 2, complex_=True, with_e=generalized,
                                      with_s=generalized)
    x = check_care(a, b, q, r, e, s)
    assert x.dtype == np.complex128
    assert rel(x, scipy_reference(sl.solve_continuous_are, a, b, q, r, e, s)) < 1e-8


def test_care_scalar_closed_form():
    # a x + x a − x² b²/r + q = 0, stabilizing root x = r (a + √(a² + b² q / r)) / b².
    a, b, q, r = 2.0, 3.0, 5.0, 7.0
    x = linalg.solve_continuous_are(a, b, q, r)
    expected = r * (a + np.sqrt(a * a + b * b * q / r)) / (b * b)
    assert x.shape == (1, 1)
    assert abs(x[0, 0] - expected) < 1e-13 * expected


def test_care_scipy_docstring_example():
    a = np.array([[4, 3], [-4.5, -3.5]])
    b = np.array([[1], [-1]])
    q = np.array([[9, 6], [6, 4.0]])
    x = linalg.solve_continuous_are(a, b, q, 1)
    expected = [[21.72792206, 14.48528137], [14.48528137, 9.65685425]]
    np.testing.assert_allclose(x, expected, rtol=1e-8)


def test_care_empty():
    x = linalg.solve_continuous_are(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((0, 0)), np.eye(2))
    assert x.shape == (0, 0)


@pytest.mark.parametrize("balanced", [True, False])
def test_care_badly_scaled(rng, balanced):
    """A diagonal similarity with entries over 10 decades: same equation up to scaling."""
    n = 12
    a, b, q, r, _, _ = random_problem(rng, n, 2)
    t = np.logspace(-5, 5, n)
    a2, b2, q2 = a * (t[None, :] / t[:, None]), b / t[:, None], q * np.outer(t, t)
    x2 = linalg.solve_continuous_are(a2, b2, q2, r, balanced=balanced)
    # X₂ = T X T solves the transformed equation.
    res, k = care_parts(a2, b2, q2, r, x2)
    assert np.all(closed_loop_eigenvalues(a2, b2, k).real < 0)
    x = sl.solve_continuous_are(a, b, q, r)
    back = x2 / np.outer(t, t)
    if balanced:
        assert res < 1e-12
        assert rel(back, x) < 1e-7
    else:
        assert res < 1e-8


def test_care_large_norm_disparity(rng):
    n = 20
    a, b, q, r, _, _ = random_problem(rng, n, 2)
    # ‖G‖‖Q‖ = 1e20: the Schur solution is poor (LAPACK's too), Newton steps fix it.
    x = check_care(a, 1e4 * b, 1e6 * q, r, tol=1e-8)
    xs = sl.solve_continuous_are(a, 1e4 * b, 1e6 * q, r)
    assert care_parts(a, 1e4 * b, 1e6 * q, r, x)[0] <= care_parts(a, 1e4 * b, 1e6 * q, r, xs)[0]
    check_care(a, 1e-4 * b, 1e-6 * q, r)


def test_care_uncontrollable_unstable_mode_raises():
    a = np.diag([1.0, -1.0])
    b = np.array([[0.0], [1.0]])
    with pytest.raises(LinAlgError, match="stabiliz"):
        linalg.solve_continuous_are(a, b, np.eye(2), 1.0)
    with pytest.raises(np.linalg.LinAlgError):
        sl.solve_continuous_are(a, b, np.eye(2), 1.0)


def test_care_hamiltonian_eigenvalues_on_axis_raise():
    # Q = 0 and A with eigenvalues ±i: the Hamiltonian keeps ±i.
    a = np.array([[0.0, 1.0], [-1.0, 0.0]])
    b = np.array([[0.0], [1.0]])
    with pytest.raises(LinAlgError, match="imaginary axis"):
        linalg.solve_continuous_are(a, b, np.zeros((2, 2)), 1.0)
    with pytest.raises(LinAlgError, match="imaginary axis"):
        linalg.solve_continuous_are(a, np.zeros((2, 1)), np.eye(2), 1.0)


def test_care_indefinite_r(rng):
    """R only needs to be nonsingular; compare with scipy."""
    a = -np.eye(2) + 0.1 * rng.standard_normal((2, 2))
    b = rng.standard_normal((2, 2))
    q = np.eye(2)
    r = np.diag([1.0, -50.0])
    try:
        xs = sl.solve_continuous_are(a, b, q, r)
    except np.linalg.LinAlgError:
        pytest.skip("scipy finds no solution either")
    x = linalg.solve_continuous_are(a, b, q, r)
    assert rel(x, xs) < 1e-8


# ------------------------------------------------------------------ discrete


@pytest.mark.parametrize("n", [1, 2, 3, 5, 10, 40, 150])
@pytest.mark.parametrize("m", [1, 3])
def test_dare_matches_scipy(rng, n, m):
    a, b, q, r, _, _ = random_problem(rng, n, m, shift=0.0)
    a = 1.1 * a  # spectral radius above 1: unstable modes present
    x = check_dare(a, b, q, r)
    assert rel(x, sl.solve_discrete_are(a, b, q, r)) < 1e-8


@pytest.mark.parametrize("n", [1, 4, 30])
@pytest.mark.parametrize("with_e, with_s", [(True, False), (False, True), (True, True)])
def test_dare_generalized_matches_scipy(rng, n, with_e, with_s):
    a, b, q, r, e, s = random_problem(rng, n, 2, shift=0.0, with_e=with_e, with_s=with_s)
    x = check_dare(a, b, q, r, e, s)
    assert rel(x, scipy_reference(sl.solve_discrete_are, a, b, q, r, e, s)) < 1e-8


@pytest.mark.parametrize("n", [1, 3, 20])
@pytest.mark.parametrize("generalized", [False, True])
def test_dare_complex_matches_scipy(rng, n, generalized):
    a, b, q, r, e, s = random_problem(rng, n, 2, complex_=True, shift=0.0, with_e=generalized,
                                      with_s=generalized)
    x = check_dare(a, b, q, r, e, s)
    assert rel(x, scipy_reference(sl.solve_discrete_are, a, b, q, r, e, s)) < 1e-8


def test_dare_singular_a(rng):
    a = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])  # nilpotent
    b = np.array([[0.0], [0.0], [1.0]])
    x = check_dare(a, b, np.eye(3), np.eye(1))
    assert rel(x, sl.solve_discrete_are(a, b, np.eye(3), np.eye(1))) < 1e-10
    a2 = rng.standard_normal((6, 6))
    a2[:, 0] = 0.0  # singular, unstable
    b2 = rng.standard_normal((6, 2))
    x2 = check_dare(a2, b2, np.eye(6), np.eye(2))
    assert rel(x2, sl.solve_discrete_are(a2, b2, np.eye(6), np.eye(2))) < 1e-8


def test_dare_scalar_closed_form():
    # x = a² x − a² b² x² / (r + b² x) + q, i.e.
    # b² x² + (r − a² r − q b²) x − q r = 0.
    a, b, q, r = 1.5, 2.0, 3.0, 4.0
    c1 = r - a * a * r - q * b * b
    expected = (-c1 + np.sqrt(c1 * c1 + 4 * b * b * q * r)) / (2 * b * b)
    x = linalg.solve_discrete_are(a, b, q, r)
    assert abs(x[0, 0] - expected) < 1e-13 * expected


def test_dare_scipy_docstring_example():
    a = np.array([[0, 1], [0, -1]])
    b = np.array([[1, 0], [2, 1]])
    q = np.array([[-4, -4], [-4, 7]])
    r = np.array([[9, 3], [3, 1]])
    x = linalg.solve_discrete_are(a, b, q, r)
    np.testing.assert_allclose(x, [[-4.0, -4.0], [-4.0, 7.0]], atol=1e-10)


def test_dare_uncontrollable_unstable_mode_raises():
    a = np.diag([2.0, 0.5])
    b = np.array([[0.0], [1.0]])
    with pytest.raises(LinAlgError, match="stabiliz"):
        linalg.solve_discrete_are(a, b, np.eye(2), 1.0)


def test_dare_eigenvalues_on_unit_circle_raise():
    c, s_ = np.cos(0.3), np.sin(0.3)
    a = np.array([[c, -s_], [s_, c]])  # rotation: eigenvalues on the unit circle
    with pytest.raises(LinAlgError, match="unit circle"):
        linalg.solve_discrete_are(a, np.zeros((2, 1)), np.eye(2), 1.0)


def test_dare_ill_conditioned_r_is_solved_not_refused():
    """A filter DARE with cond(R) ≈ 2e10 (R = I + D Dᵀ, ‖D‖ ≈ 1.5e5): both Cayley maps of
    its pencil are ill conditioned (rcond ≈ 1e-14) although no eigenvalue is near ±1.
    It used to be refused ("eigenvalues at both ±1"); scipy solves it, and so must we:
    a stabilizing X with a small residual, close to scipy's within the conditioning."""
    from strategies import build_case

    c = build_case(seed=6854, n=16, m=2, p=3, kind="defective", discrete=True, with_d=True,
                   exp_b=3, exp_c=2, order="F")
    a, b, q, r, s = c.A.T, c.C.T, c.B @ c.B.T, np.eye(3) + c.D @ c.D.T, c.B @ c.D.T
    ref = sl.solve_discrete_are(a, b, q, r, s=s)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LinAlgWarning)
        x = linalg.solve_discrete_are(a, b, q, r, s=s)
    k = np.linalg.solve(r + b.T @ x @ b, b.T @ x @ a + s.T)
    residual = a.T @ x @ a - x - (a.T @ x @ b + s) @ k + q
    terms = sum(np.linalg.norm(t) for t in (a.T @ x @ a, x, q, (a.T @ x @ b + s) @ k))
    assert np.linalg.norm(residual) / terms < 1e-11
    assert np.abs(np.linalg.eigvals(a - b @ k)).max() < 0.5  # scipy's loop: 0.4686
    assert rel(x, ref) < 1e-3


def test_dare_wide_b_closed_form():
    """n = 1, m = 4, ‖B‖ ≈ 1e7 (issue 9): R + Bᵀ X B = I + X b bᵀ has rcond 3e-16, and
    it used to be refused as singular, but the gain it defines is well determined.
    Scalar closed form with β = bᵀ R⁻¹ b: β x² + (1 − a² − q β) x − q = 0."""
    from strategies import build_case

    c = build_case(seed=237129307, n=1, m=4, p=1, kind="unstable", discrete=True, exp_b=7, order="F")
    a, b, q, r = c.A, c.B, c.C.T @ c.C, np.eye(4)
    x = linalg.solve_discrete_are(a, b, q, r)
    a0, q0, beta = a[0, 0], q[0, 0], float((b @ b.T)[0, 0])
    p = a0**2 - 1 + q0 * beta
    exact = (p + np.sqrt(p**2 + 4 * beta * q0)) / (2 * beta)
    assert x[0, 0] == pytest.approx(exact, rel=1e-13)
    assert x[0, 0] == pytest.approx(sl.solve_discrete_are(a, b, q, r)[0, 0], rel=1e-12)


def test_dare_large_b_and_c_is_solved_not_refused():
    """B ≈ 1e75, C ≈ 1e37 (issue 9): refused as "R + Bᵀ X B is singular" (rcond 3.5e-17)
    where scipy's X is accurate and stabilizing. The closed loop (I + G X)⁻¹ A,
    G = B R⁻¹ Bᵀ, is formed independently of the gain the solver uses."""
    from strategies import build_case

    c = build_case(seed=55199, n=3, m=3, p=4, kind="unstable", discrete=True, with_d=True,
                   exp_b=75, exp_c=37, order="F")
    a, b, q, r = c.A, c.B, c.C.T @ c.C, np.eye(3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LinAlgWarning)  # ‖X‖ ≈ 4e74: U₁ badly scaled
        x = linalg.solve_discrete_are(a, b, q, r)
    ref = sl.solve_discrete_are(a, b, q, r)
    assert rel(x, ref) < 1e-10
    g = b @ b.T
    loop = np.linalg.solve(np.eye(3) + g @ x, a)
    assert np.abs(np.linalg.eigvals(loop)).max() < 1e-6  # nearly deadbeat: B is huge


def test_dare_with_e_ill_conditioned_r_plus_btxb():
    """The last "R + Bᵀ X B is singular" row of the campaign (rcond 5.5e-15, with E)."""
    from strategies import build_case
    from test_campaign import build_are

    c = build_case(seed=155737354, n=5, m=4, p=2, kind="on_axis", discrete=True,
                   structure="unobservable", with_d=True, exp_b=3, exp_c=3, time_exp=2,
                   order="strided")
    a, b, q, r, e, _ = build_are(c, seed=646, r_exp=-2, use_e=True, use_s=False, discrete=True)
    x = linalg.solve_discrete_are(a, b, q, r, e=e)
    ref = sl.solve_discrete_are(a, b, q, r, e=e)
    assert rel(x, ref) < 1e-8
    k = np.linalg.solve(r + b.T @ x @ b, b.T @ x @ a)
    assert np.abs(sl.eigvals(a - b @ k, e)).max() < 1 - 1e-6


def test_dare_empty():
    x = linalg.solve_discrete_are(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((0, 0)), np.eye(1))
    assert x.shape == (0, 0)


# ------------------------------------------------------------------ validation

BAD_INPUTS = [
    ("a not square", dict(a=np.ones((2, 3)))),
    ("q not square", dict(q=np.ones((2, 3)))),
    ("r not square", dict(r=np.ones((1, 2)))),
    ("b rows", dict(b=np.ones((3, 1)))),
    ("q shape", dict(q=np.eye(3))),
    ("r cols", dict(r=np.eye(2))),
    ("q symmetric", dict(q=np.array([[1.0, 2.0], [0.0, 1.0]]))),
    ("r symmetric", dict(b=np.ones((2, 2)), r=np.array([[1.0, 2.0], [0.0, 1.0]]))),
    ("e square", dict(e=np.ones((2, 3)))),
    ("e shape", dict(e=np.eye(3))),
    ("e singular", dict(e=np.zeros((2, 2)))),
    ("s shape", dict(s=np.ones((2, 2)))),
    ("nan", dict(a=np.array([[np.nan, 0.0], [0.0, -1.0]]))),
    ("inf q", dict(q=np.array([[np.inf, 0.0], [0.0, 1.0]]))),
]


@pytest.mark.parametrize("label, change", BAD_INPUTS, ids=[b[0] for b in BAD_INPUTS])
@pytest.mark.parametrize("which", ["continuous", "discrete"])
def test_bad_input_like_scipy(label, change, which):
    args = dict(a=-np.eye(2), b=np.ones((2, 1)), q=np.eye(2), r=np.eye(1), e=None, s=None)
    args.update(change)
    ours = linalg.solve_continuous_are if which == "continuous" else linalg.solve_discrete_are
    ref = sl.solve_continuous_are if which == "continuous" else sl.solve_discrete_are
    with pytest.raises(ValueError) as ref_err:
        ref(**args)
    with pytest.raises(ValueError) as our_err:
        ours(**args)
    if "nan" not in label and "inf" not in label:
        # scipy's message, possibly followed by details (" (reciprocal condition …)")
        assert str(our_err.value).startswith(str(ref_err.value).rstrip("."))


def test_care_singular_r_like_scipy():
    with pytest.raises(ValueError, match="Matrix r is numerically singular"):
        linalg.solve_continuous_are(-np.eye(2), np.ones((2, 2)), np.eye(2), np.ones((2, 2)))


@pytest.mark.parametrize("n, m", [(2, 1), (5, 2), (30, 3)])
def test_dare_singular_r_matches_scipy(rng, n, m):
    """The DARE only needs R + BᵀXB nonsingular; R = 0 (and a singular R ≠ 0)."""
    a, b, q, _, _, _ = random_problem(rng, n, m, shift=0.0)
    a = 1.1 * a
    for r in (np.zeros((m, m)), np.diag(np.r_[np.ones(m - 1), 0.0])):
        x = check_dare(a, b, q, r)
        assert rel(x, sl.solve_discrete_are(a, b, q, r)) < 1e-8


def test_dare_singular_r_and_dependent_b_raises():
    """R = 0 and B = [b, b]: R + BᵀXB is singular for every X."""
    a = np.array([[0.5, 1.0], [0.0, 1.2]])
    b = np.array([[0.0, 0.0], [1.0, 1.0]])
    with pytest.raises(LinAlgError, match="singular"):
        linalg.solve_discrete_are(a, b, np.eye(2), np.zeros((2, 2)))


def test_scipy_backend_routes_riccati(rng):
    a, b, q, r, _, _ = random_problem(rng, 4, 1)
    with gramian.scipy_backend():
        assert sl.solve_continuous_are is linalg.solve_continuous_are
        assert sl.solve_discrete_are is linalg.solve_discrete_are
        x = sl.solve_continuous_are(a, b, q, r)
    assert sl.solve_continuous_are is not linalg.solve_continuous_are
    assert care_parts(a, b, q, r, x)[0] < 1e-12


@pytest.mark.parametrize("layout", ["F", "strided"])
def test_layouts(rng, layout):
    a, b, q, r, e, s = random_problem(rng, 6, 2, with_e=True, with_s=True)
    expected = linalg.solve_continuous_are(a, b, q, r, e, s)

    def lay(m):
        if layout == "F":
            return np.asfortranarray(m)
        big = np.zeros((2 * m.shape[0], 2 * m.shape[1]))
        big[::2, ::2] = m
        return big[::2, ::2]

    got = linalg.solve_continuous_are(*(lay(m) for m in (a, b, q, r, e, s)))
    assert rel(got, expected) < 1e-13


# ------------------------------------------------------------------ robustness

SETTINGS = settings(max_examples=60, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])
ENTRIES = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


@SETTINGS
@given(
    n=st.integers(0, 5),
    m=st.integers(1, 3),
    data=st.data(),
    discrete=st.booleans(),
    balanced=st.booleans(),
)
def test_never_crashes(n, m, data, discrete, balanced):
    """Every outcome is a documented exception or a checked stabilizing solution;
    without a LinAlgWarning the residual is small."""
    a = data.draw(arrays(np.float64, (n, n), elements=ENTRIES))
    b = data.draw(arrays(np.float64, (n, m), elements=ENTRIES))
    c = data.draw(arrays(np.float64, (n, n), elements=ENTRIES))
    q = c @ c.T
    r = np.eye(m) * data.draw(st.floats(1e-3, 1e3))
    solve = linalg.solve_discrete_are if discrete else linalg.solve_continuous_are
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", LinAlgWarning)
        try:
            x = solve(a, b, q, r, balanced=balanced)
        except (ValueError, LinAlgError):
            return
    assert x.shape == (n, n)
    assert np.all(np.isfinite(x))
    np.testing.assert_array_equal(x, x.T)
    if n == 0:
        return
    res, k = (dare_parts if discrete else care_parts)(a, b, q, r, x)
    acl = a - b @ k
    ev = np.linalg.eigvals(acl)
    slack = 1e-8 * max(1.0, np.abs(acl).max())
    if discrete:
        assert np.all(np.abs(ev) < 1 + slack), ev
    else:
        assert np.all(ev.real < slack), ev
    if not caught:
        assert res < 1e-7, res


@pytest.mark.parametrize("discrete", [False, True])
def test_n300_against_scipy(rng, discrete):
    """A few hundred states (the Schur reordering runs its blocked variant)."""
    from gramian.benchmarks import riccati_problem

    a, b, q, r = riccati_problem(300, rng, discrete=discrete)
    if discrete:
        x = check_dare(a, b, q, r, tol=1e-12)
        assert rel(x, sl.solve_discrete_are(a, b, q, r)) < 1e-9
    else:
        x = check_care(a, b, q, r, tol=1e-12)
        assert rel(x, sl.solve_continuous_are(a, b, q, r)) < 1e-9


# ------------------------------------------------------------------ stabilization, warnings


def nearly_unstabilizable(seed, n, shift, b_scale, m):
    """All (or many) modes unstable, B tiny: (A, B) is barely stabilizable."""
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((n, n)) / np.sqrt(n) + shift * np.eye(n)
    b = b_scale * rng.standard_normal((n, m))
    return a, b, np.eye(n), np.eye(m)


def scipy_closed_loop_worst(a, b, q, r, discrete):
    """Worst closed-loop eigenvalue of scipy's answer (None when scipy raises)."""
    try:
        if discrete:
            x = sl.solve_discrete_are(a, b, q, r)
            k = np.linalg.solve(r + b.T @ x @ b, b.T @ x @ a)
            return np.abs(np.linalg.eigvals(a - b @ k)).max()
        x = sl.solve_continuous_are(a, b, q, r)
        return np.linalg.eigvals(a - b @ np.linalg.solve(r, b.T @ x)).real.max()
    except LinAlgError:
        return None


@pytest.mark.parametrize("discrete, case", [
    (False, (0, 50, 1.0, 1e-3, 2)),   # 50 unstable modes, ‖B‖ ~ 1e-2
    (True, (1, 50, 2.0, 1e-2, 1)),
])
def test_nearly_unstabilizable_raises_instead_of_a_non_stabilizing_x(discrete, case):
    a, b, q, r = nearly_unstabilizable(*case)
    # scipy returns a non-stabilizing X (or fails) here: the reference that the
    # problem really is at the edge; gramian must not return such an X silently.
    worst = scipy_closed_loop_worst(a, b, q, r, discrete)
    assert worst is None or worst > (1.0 if discrete else 0.0)
    solve = linalg.solve_discrete_are if discrete else linalg.solve_continuous_are
    with pytest.raises(SingularEquationError, match="stabiliz") as err:
        solve(a, b, q, r)
    assert "reachable from B" in str(err.value)  # says what to check


@pytest.mark.parametrize("case, tol, warns", [
    # ‖X‖ ≈ 5e12: rcond(U₁) 7e-14
    ((0, 50, 0.5, 1e-3, 5), 1e-11, True),
    # ‖X‖ = 5e18, rcond(U₁) = 1.6e-15: refused before the norm scaling; scipy's
    # residual is 0.89
    ((0, 50, 1.0, 1e-4, 5), 1e-6, True),
])
def test_nearly_unstabilizable_solved_with_warning(case, tol, warns):
    """Barely stabilizable (all 50 modes unstable, B tiny): a stabilizing X,
    checked with numpy's eigenvalues, positive definite, a residual no worse than
    scipy's, and a LinAlgWarning where U₁ is nearly singular."""
    a, b, q, r = nearly_unstabilizable(*case)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        x = linalg.solve_continuous_are(a, b, q, r)
    said = [str(w.message) for w in caught if issubclass(w.category, LinAlgWarning)]
    assert any("nearly singular" in m for m in said) == warns, said
    res, k = care_parts(a, b, q, r, x)
    assert np.linalg.eigvals(a - b @ k).real.max() < 0
    assert np.linalg.eigvalsh(x).min() > 0  # Q = I > 0: the stabilizing X is definite
    xs = sl.solve_continuous_are(a, b, q, r)
    assert res < tol and res <= care_parts(a, b, q, r, xs)[0]


def test_large_residual_warns():
    """Newton stalls at a relative residual of about 3e-7 (> √ε): LinAlgWarning."""
    a, b, q, r = nearly_unstabilizable(1, 40, 0.8, 4e-2, 3)
    with pytest.warns(LinAlgWarning, match="relative residual"):
        x = linalg.solve_continuous_are(a, b, q, r)
    res, k = care_parts(a, b, q, r, x)
    assert 1.5e-8 < res < 1e-2
    assert np.linalg.eigvals(a - b @ k).real.max() < 0


def test_well_conditioned_problems_are_silent(rng):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for n in (1, 5, 30):
            a, b, q, r, e, s = random_problem(rng, n, 2, with_e=True, with_s=True)
            check_care(a, b, q, r, e, s, tol=1e-9)
            check_dare(1.1 * a, b, q, r, e, s, tol=1e-9)


def test_darex3_exact_solution():
    """scipy's DAREX #3 (R = 0): the solution I is reproduced exactly (the Newton
    step from the Schur solution, which is off by a few ulps, lands on it)."""
    a = np.array([[2.0, -1.0], [1.0, 0.0]])
    b = np.array([[1.0], [0.0]])
    q = np.diag([0.0, 1.0])
    x = linalg.solve_discrete_are(a, b, q, np.zeros((1, 1)))
    np.testing.assert_array_equal(np.diag(x), [1.0, 1.0])
    assert np.abs(x - np.eye(2)).max() < 1e-16
    # scipy's test residual (tolerance 1.5e-18 there): exactly zero
    xa, xb = x @ a, x @ b
    res = a.T @ xa - x + q - a.T @ xb @ np.linalg.solve(b.T @ xb, b.T @ xa)
    np.testing.assert_array_equal(res, 0.0)


def test_badly_scaled_lqg_filter_equation_converges():
    """flexible_arm's filter Riccati equation: ‖A − BK‖ ≈ 2e20 with closed-loop
    eigenvalues of size 10; the Newton step on the balanced closed loop reaches
    roundoff (it used to stop at 8e-8)."""
    from gramian import examples

    g = examples.flexible_arm()
    a, b, q, r, s = g.A.T, g.C.T, g.B @ g.B.T, np.eye(g.p) + g.D @ g.D.T, g.B @ g.D.T
    x = linalg.solve_continuous_are(a, b, q, r, s=s)
    res, _ = care_parts(a, b, q, r, x, s=s)
    assert res < 1e-13
    assert rel(x, sl.solve_continuous_are(a, b, q, r, s=s)) < 1e-10


# ------------------------------------------------------------------ empty inputs


def test_no_inputs_is_a_lyapunov_equation(rng):
    """m = 0: the CARE is AᵀX + XA + Q = 0 and the DARE AᵀXA − X + Q = 0
    (scipy's Riccati solvers fail on m = 0; its Lyapunov solvers are the reference)."""
    n = 6
    a = rng.standard_normal((n, n)) / np.sqrt(n) - 1.5 * np.eye(n)
    q = np.eye(n)
    b, r = np.zeros((n, 0)), np.zeros((0, 0))
    x = linalg.solve_continuous_are(a, b, q, r)
    assert rel(x, sl.solve_continuous_lyapunov(a.T, -q)) < 1e-12
    ad = 0.5 * a / np.abs(np.linalg.eigvals(a)).max()
    x = linalg.solve_discrete_are(ad, b, q, r)
    assert rel(x, sl.solve_discrete_lyapunov(ad.T, q)) < 1e-12
    with pytest.raises(SingularEquationError, match="stabiliz"):
        linalg.solve_continuous_are(-a, b, q, r)
    with pytest.raises(SingularEquationError, match="stabiliz"):
        linalg.solve_discrete_are(4 * ad, b, q, r)


def test_no_states():
    for m in (0, 2):
        for solve in (linalg.solve_continuous_are, linalg.solve_discrete_are):
            x = solve(np.zeros((0, 0)), np.zeros((0, m)), np.zeros((0, 0)), np.eye(m))
            assert x.shape == (0, 0)
    with pytest.raises(ValueError, match="Matrix r is numerically singular"):
        linalg.solve_continuous_are(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((0, 0)),
                                    np.zeros((2, 2)))


# ------------------------------------------------------------------ SLICOT


@pytest.mark.slycot
@pytest.mark.parametrize("discrete", [False, True])
def test_against_slycot(rng, discrete):
    """CARE against SLICOT SB02MD (slycot), DARE against SG02AD (control.dare)."""
    slycot = pytest.importorskip("slycot")
    n, m = 20, 3
    a, b, q, r, _, _ = random_problem(rng, n, m, shift=0.0 if discrete else 0.8)
    if discrete:
        control = pytest.importorskip("control")
        a = 1.1 * a
        xs = control.dare(a, b, q, r, method="slycot")[0]
        x = check_dare(a, b, q, r)
    else:
        g = b @ np.linalg.solve(r, b.T)
        xs = slycot.sb02md(n, a.copy(), g, q.copy(), "C")[0]
        x = check_care(a, b, q, r)
    assert rel(x, xs) < 1e-9


def _stress_dare(trial):
    """Problem `trial` of the issue-9 stress run of the DARE: n = 1…6, m = 1…5,
    ‖B‖, ‖C‖ = 10^(−7…7), Q = CᵀC, R = rrᵀ + 10^k I (numpy seed 1)."""
    rng = np.random.default_rng(1)
    for _ in range(trial + 1):
        rng.integers(1, 5)
        n, m, p = int(rng.integers(1, 7)), int(rng.integers(1, 6)), int(rng.integers(1, 4))
        kb, kc = int(rng.integers(-7, 8)), int(rng.integers(-7, 8))
        a = rng.standard_normal((n, n)) * rng.choice([0.5, 1.0, 2.0])
        b = rng.standard_normal((n, m)) * 10.0**kb
        c = rng.standard_normal((p, n)) * 10.0**kc
        rr = rng.standard_normal((m, m))
        r = rr @ rr.T + np.eye(m) * 10.0 ** rng.integers(-3, 4)
    return a, b, c.T @ c, r


@pytest.mark.parametrize("trial", [86, 91])
def test_dare_cheap_control_fallbacks(trial):
    """Badly scaled gains, where the Cayley matrix of the pencil is so non-normal that
    the first Schur attempt refuses: #86 (‖B‖‖C‖ ≈ 5e12, cheap control) is solved by
    the doubling iteration (scipy's relative residual 6e-9), #91 (‖B‖ ≈ 4e-7,
    ‖X‖ ≈ 1.6e16) by the other Cayley map (scipy's: 4e-2). Checked with numpy:
    residual and closed-loop spectral radius."""
    a, b, q, r = _stress_dare(trial)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LinAlgWarning)
        x = linalg.solve_discrete_are(a, b, q, r)
    k = np.linalg.solve(r + b.T @ x @ b, b.T @ x @ a)
    res = a.T @ x @ a - x - a.T @ x @ b @ k + q
    terms = sum(np.linalg.norm(t) for t in (a.T @ x @ a, x, a.T @ x @ b @ k, q))
    assert np.linalg.norm(res) / terms < 1e-12
    assert np.abs(np.linalg.eigvals(a - b @ k)).max() < 0.9
    assert np.linalg.norm(x - x.T) <= 1e-14 * np.linalg.norm(x)


@pytest.mark.parametrize("sa, sc", [(4.5785245e98, 2.41657769e150), (1e50, 1e100), (1e-100, 1e-60)])
def test_care_without_inputs_at_extreme_scale(sa, sc):
    """B = 0: the CARE is the Lyapunov equation Aᵀ X + X A + Q = 0 (campaign 10⁴,
    issue 9): ‖Q‖ = ‖C‖² ≈ 6e300 and ‖A‖ ≈ 5e98 left the Hamiltonian of norm ‖Q‖
    unscaled (the norm scaling skipped G = 0), and its eigenvalues ±‖A‖ were refused
    as "too close to the imaginary axis". Checked against scipy's CARE and its
    Lyapunov solver, relative to ‖X‖ ≈ 6e201."""
    n = 1
    a, c = np.array([[-sa]]), np.array([[sc]])
    q = c.T @ c
    b, r = np.zeros((n, 1)), np.array([[7.02708465e99 ** 2]])
    x = linalg.solve_continuous_are(a, b, q, r)
    unit = sc * sc / sa
    lyap = sl.solve_continuous_lyapunov((a / sa).T, -(q / sc) / sc) * (sc / sa) * sc
    assert rel(x / unit, lyap / unit) < 1e-12
    assert rel(x / unit, sl.solve_continuous_are(a, b, q, r) / unit) < 1e-12
    res = (a.T @ (x / unit) + (x / unit) @ a + q / unit) / sa
    assert np.linalg.norm(res) <= 1e-13 * np.linalg.norm(x / unit)
