"""The discrete Riccati equation's QZ route on the extended pencil (riccati/extended.rs).

The Cayley route of ``solve_discrete_are`` refused large-gain equations that scipy
solves and was up to 50× less accurate than scipy on ill-conditioned ones; the QZ
route on the extended (2n+m)-pencil (Van Dooren 1981, SB02OD, scipy) takes over there.
References, all independent of our code: closed-form scalar and diagonal solutions,
scipy.linalg.solve_discrete_are, and a Newton (Hewer) refinement in extended
precision (numpy longdouble, a Kronecker-form Stein solve by Gaussian elimination)
started from scipy's solution.
"""

import warnings

import numpy as np
import pytest
import scipy.linalg as sl

import gramian
from gramian import linalg
from gramian.exceptions import LinAlgWarning

from strategies import build_case
from test_campaign import build_are

LD = np.longdouble


def _solve_ld(m, rhs):
    """Gaussian elimination with partial pivoting in longdouble (small dense systems)."""
    m = np.array(m, dtype=LD)
    rhs = np.array(rhs, dtype=LD).reshape(m.shape[0], -1)
    n = m.shape[0]
    aug = np.concatenate([m, rhs], axis=1)
    for k in range(n):
        p = k + int(np.argmax(np.abs(aug[k:, k])))
        aug[[k, p]] = aug[[p, k]]
        aug[k + 1:] -= np.outer(aug[k + 1:, k] / aug[k, k], aug[k])
    x = np.zeros((n, aug.shape[1] - n), dtype=LD)
    for k in range(n - 1, -1, -1):
        x[k] = (aug[k, n:] - aug[k, k + 1:n] @ x[k + 1:]) / aug[k, k]
    return x


def _refined_ld(a, b, q, r, x0, steps=3):
    """Hewer's Newton iteration for AᵀXA − X − AᵀXB (R + BᵀXB)⁻¹ BᵀXA + Q = 0 in
    longdouble, from `x0`: the residual in Joseph's form and the correction from the
    Stein equation Akᵀ Δ Ak − Δ + F = 0 in Kronecker form."""
    a, b, q, r, x = (np.array(v, dtype=LD) for v in (a, b, q, r, x0))
    n = a.shape[0]
    for _ in range(steps):
        k = _solve_ld(r + b.T @ x @ b, b.T @ x @ a)
        ak = a - b @ k
        f = ak.T @ x @ ak - x + q + k.T @ r @ k
        f = (f + f.T) / 2
        kron = np.kron(ak.T, ak.T) - np.eye(n * n, dtype=LD)
        delta = _solve_ld(kron, -f.reshape(-1)).reshape(n, n)
        x = x + (delta + delta.T) / 2
    return x


def _rel(x, ref):
    return float(np.linalg.norm(np.asarray(x, dtype=float) - np.asarray(ref, dtype=float))
                 / np.linalg.norm(np.asarray(ref, dtype=float)))


def _dare_residual(a, b, q, r, x, e=None, s=None):
    n, m = b.shape
    e = np.eye(n) if e is None else e
    s = np.zeros((n, m)) if s is None else s
    k = np.linalg.solve(r + b.T @ x @ b, b.T @ x @ a + s.T)
    res = a.T @ x @ a - e.T @ x @ e - (a.T @ x @ b + s) @ k + q
    scl = (np.linalg.norm(a) ** 2 + np.linalg.norm(e) ** 2) * np.linalg.norm(x) \
        + np.linalg.norm(a.T @ x @ b + s) * np.linalg.norm(k) + np.linalg.norm(q)
    radius = np.abs(sl.eigvals(a - b @ k, e)).max()
    return np.linalg.norm(res) / scl, radius


def _lqg_equations(sys):
    """The LQG control and filter DAREs of `sys` without cross terms (as gramian.lqg)."""
    a, b, c, d = sys.A, sys.B, sys.C, sys.D
    r_in, r_out = np.eye(b.shape[1]) + d.T @ d, np.eye(c.shape[0]) + d @ d.T

    def gram(rr, mm):
        w = sl.solve_triangular(np.linalg.cholesky(rr), mm, lower=True)
        return w.T @ w

    control = (a - b @ np.linalg.solve(r_in, d.T @ c), b, gram(r_out, c), r_in)
    filt = (a.T - c.T @ np.linalg.solve(r_out, d @ b.T), c.T, gram(r_in, b.T), r_out)
    return control, filt


@pytest.mark.parametrize("a, b, q, r", [
    (2.0, 1e5, 1e10, 1.0),      # ‖B‖‖Q‖^½ = 1e10: the Cayley matrix has norm ≈ 1e20
    (1.5, 3e3, 1e7, 1e-2),
    (-3.0, 1e6, 1e12, 1.0),
    (0.5, 1e-4, 1e8, 1e4),
])
def test_scalar_large_gain_closed_form(a, b, q, r):
    # n = m = 1: g x² − (a² − 1 + q g) x − q = 0 with g = b²/r, the positive root.
    g = b * b / r
    c = a * a - 1.0 + q * g
    exact = (c + np.sqrt(c * c + 4.0 * g * q)) / (2.0 * g)
    x = linalg.solve_discrete_are(np.array([[a]]), np.array([[b]]), np.array([[q]]),
                                  np.array([[r]]))
    assert abs(x[0, 0] - exact) <= 1e-12 * exact


def test_diagonal_large_gain_closed_form():
    # Decoupled: each diagonal entry is a scalar DARE, gains 1e2 … 1e12.
    av = np.array([1.8, -0.4, 3.0, 0.95])
    bv = np.array([1e1, 1e3, 1e5, 1e6])
    qv = np.array([1e2, 1e6, 1e10, 1e12])
    rv = np.array([1.0, 0.5, 2.0, 1.0])
    g = bv**2 / rv
    c = av**2 - 1.0 + qv * g
    exact = (c + np.sqrt(c * c + 4.0 * g * qv)) / (2.0 * g)
    x = linalg.solve_discrete_are(np.diag(av), np.diag(bv), np.diag(qv), np.diag(rv))
    assert np.allclose(np.diag(x), exact, rtol=1e-12, atol=0)
    assert np.abs(x - np.diag(np.diag(x))).max() <= 1e-12 * exact.max()


def test_formerly_refused_filter_dare():
    # The filter DARE of lqg_bt's equilibrated system (‖B‖ ≈ ‖C‖ ≈ 3e3, Q = BBᵀ) that
    # the Cayley route refused ("not stabilizing", modulus 1.33) and scipy solves.
    case = build_case(seed=277, n=8, m=2, p=1, kind='unstable', discrete=True,
                      structure='unobservable', exp_b=3, exp_c=3, time_exp=3, spread=3.02)
    work, _ = gramian.systems.equilibrate(case.system(), always=False)
    _, (a, b, q, r) = _lqg_equations(work)
    assert np.linalg.norm(b) > 3e3 and np.linalg.norm(q) > 7e6
    xs = sl.solve_discrete_are(a, b, q, r)
    ref = _refined_ld(a, b, q, r, xs)
    x = linalg.solve_discrete_are(a, b, q, r)
    res, radius = _dare_residual(a, b, q, r, x)
    assert res <= 1e-13 and radius < 1.0
    # scipy: 3.1e-7 off the reference; ours 1.2e-13 (QZ, then Newton)
    assert _rel(x, ref) <= max(1e-10, 0.1 * _rel(xs, ref)), (_rel(x, ref), _rel(xs, ref))
    # and the reduction built on it (was SingularEquationError); its control DARE has
    # cond X = 9e16, so only the leading characteristic value is determined
    red = gramian.lqg_bt(case.given, 3)
    mu_ref = np.sort(np.sqrt(np.abs(np.linalg.eigvals(
        sl.solve_discrete_are(*_lqg_equations(work)[0]) @ xs))))[::-1]
    assert abs(red.hsv[0] - mu_ref[0]) <= 1e-5 * mu_ref[0]


def test_ill_conditioned_dare_closer_to_the_truth():
    # cond X = 5e11, in the unscaled coordinates of the build: the Cayley route's
    # (refined) solution was 2.6e-4 off the extended-precision reference, scipy's is
    # 6e-7 off; the QZ route (kept: its residual passes the rule of prefer_qz) 7e-7.
    case = build_case(seed=15474040, n=9, m=1, p=4, kind='unstable', discrete=True,
                      with_d=True, spread=3.721, exp_b=1, exp_c=-1, time_exp=-1, order='F')
    ua, ub, uc, ud = case.unscaled()
    (a, b, q, r), _ = _lqg_equations(gramian.StateSpace(ua, ub, uc, ud, dt=case.dt))
    xs = sl.solve_discrete_are(a, b, q, r)
    ref = _refined_ld(a, b, q, r, xs)
    assert np.linalg.cond(np.asarray(ref, dtype=float)) > 1e11
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LinAlgWarning)
        x = linalg.solve_discrete_are(a, b, q, r)
    err, err_scipy = _rel(x, ref), _rel(xs, ref)
    assert err <= 1e-5 and err <= 30 * err_scipy, (err, err_scipy)
    assert _dare_residual(a, b, q, r, x)[1] < 1.0
    # The same equation on the equilibrated system (cond X = 7e11) is NOT improved:
    # the QZ solution (about 1e-6 off) has residual 5e-8 > √ε, so prefer_qz keeps the
    # Cayley one (1.2e-4 off, residual 7e-11; scipy 3e-7). The residuals cannot rank
    # the two, but their distance shows the answer is uncertain: a LinAlgWarning
    # says so (issue 9: no silently wrong answer), and the distance it reports
    # bounds the true error of the returned X from above here.
    work, _ = gramian.systems.equilibrate(case.system(), always=False)
    (a, b, q, r), _ = _lqg_equations(work)
    with pytest.warns(LinAlgWarning, match="two solution methods") as caught:
        x = linalg.solve_discrete_are(a, b, q, r)
    assert _dare_residual(a, b, q, r, x)[1] < 1.0
    said = next(str(w.message) for w in caught if "two solution methods" in str(w.message))
    apart = float(said.split("give solutions ")[1].split(" apart")[0])
    ref = _refined_ld(a, b, q, r, sl.solve_discrete_are(a, b, q, r))
    err = _rel(x, ref)
    assert err > 1e-6 and err <= 3 * apart, (err, apart)


#: Campaign-style DAREs (build_are with seed=345, r_exp=1) at ‖B‖, ‖C‖ = 1e3 … 1e6 that
#: scipy solves (residual ≤ 1e-8, closed loop within 1 − 1e-6, R + BᵀXB with
#: condition below 1e12): the first 12 of a scan of random recipes at those scales
#: (exp_b, exp_c drawn from 3…6), without and with E, S.
GAIN_CASES = [
    dict(seed=s, n=n, m=m, p=p, kind=kind, exp_b=eb, exp_c=ec, use_e=ue)
    for s, n, m, p, kind, eb, ec, ue in [
        (670790, 10, 1, 3, 'unstable', 4, 5, False), (571184, 6, 1, 1, 'defective', 3, 3, False),
        (148814, 12, 1, 2, 'unstable', 6, 3, False), (282237, 6, 1, 3, 'random', 3, 6, False),
        (903511, 4, 2, 3, 'random', 3, 3, False), (903511, 4, 2, 3, 'random', 3, 3, True),
        (373906, 9, 1, 3, 'defective', 4, 3, False), (281013, 9, 2, 2, 'random', 3, 6, False),
        (799786, 4, 1, 1, 'defective', 3, 6, False), (768065, 2, 1, 3, 'random', 6, 3, False),
        (677219, 6, 1, 3, 'unstable', 4, 5, False), (674645, 4, 1, 3, 'random', 3, 5, False),
    ]
]


@pytest.mark.parametrize("spec", GAIN_CASES)
def test_large_gain_dares_as_scipy(spec):
    # Campaign-style DAREs at ‖B‖, ‖C‖ = 1e2 … 1e6 (gains ‖B‖‖C‖ up to 1e12): wherever
    # scipy's solution passes the residual and closed-loop checks, ours must too.
    spec = dict(spec)
    use_e = spec.pop("use_e")
    case = build_case(discrete=True, **spec)
    a, b, q, r, e, s = build_are(case, seed=345, r_exp=1, use_e=use_e, use_s=use_e,
                                 discrete=True)
    try:
        xs = sl.solve_discrete_are(a, b, q, r, e=e, s=s)
        res_s, rad_s = _dare_residual(a, b, q, r, xs, e, s)
        scipy_ok = res_s <= 1e-8 and rad_s < 1 - 1e-6
    except (np.linalg.LinAlgError, ValueError):
        scipy_ok = False
    if not scipy_ok:
        pytest.skip("scipy finds no accurate stabilizing solution")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LinAlgWarning)
        x = linalg.solve_discrete_are(a, b, q, r, e=e, s=s)
    res, radius = _dare_residual(a, b, q, r, x, e, s)
    assert res <= max(1e-8, 10 * res_s) and radius < 1.0, (res, res_s, radius)
    if e is None:
        # against the extended-precision Newton refinement of scipy's solution: ours
        # is the closer one (e.g. 4.5e-15 against scipy's 4.4e-8 at cond X = 760)
        ref = _refined_ld(a, b, q, r, xs)
        assert _rel(x, ref) <= max(1e-10, _rel(xs, ref)), (_rel(x, ref), _rel(xs, ref))
    else:
        assert _rel(x, xs) <= 1e-6, _rel(x, xs)
