"""shifted_bt (paper 000: balanced truncation of H(s + a), shifted back).

Example 1 of the paper (flexible one-link arm, Table 1) against its printed
second-order model and against the analytic step response of the full model;
properties of the method on random marginally stable systems; error paths.
"""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.signal as sig

import gramian
from gramian.examples import flexible_arm

ZEROS = np.array([11.18, 60.45, 149.27, 277.58, 445.35])
POLES = np.array([15.42, 49.97, 104.25, 178.27])
#: The paper's printed reduced model (Example 1).
PAPER_NUM = np.array([1.0, 1.6013e4, -7.6801e5])
PAPER_DEN = np.array([1.0, 3.3671e-3, -3.3552e-4])
#: The shift that reproduces the printed model (the paper does not print a).
PAPER_SHIFT = 0.2
#: Step-response window. Figure 3's axes are not in the paper's text; 10 s shows
#: the rigid-body motion and many periods of the slowest flexible mode.
T_END = 10.0
ROOT = Path(__file__).resolve().parents[1]


def _n(x):
    return np.prod(x - ZEROS**2)


#: H(s) = 1 + K/s² + Σ c_i/(s² + p_i²) (H is a function of s², monic numerator).
K_RIGID = _n(0.0) / np.prod(POLES**2)
RESIDUES = np.array(
    [_n(-p**2) / (-p**2 * np.prod([q**2 - p**2 for q in POLES if q != p])) for p in POLES]
)


def _arm_modal():
    """Table 1's H(s) = 1 + K/s² + Σ c_i/(s² + p_i²) as a block-diagonal realization."""
    blocks = [np.array([[0.0, 1.0], [0.0, 0.0]])] + [np.array([[0.0, p], [-p, 0.0]]) for p in POLES]
    b = np.tile([[0.0], [1.0]], (len(POLES) + 1, 1))
    c = np.concatenate([[K_RIGID, 0.0]] + [[r / p, 0.0] for r, p in zip(RESIDUES, POLES)])[None]
    return gramian.StateSpace(sla.block_diag(*blocks), b, c, [[1.0]])


def _step_full(t):
    """Analytic step response of the Table 1 model (partial fractions)."""
    y = 1.0 + K_RIGID * t**2 / 2
    for c, p in zip(RESIDUES, POLES):
        y = y + c * (1 - np.cos(p * t)) / p**2
    return y


def _tf(s):
    num, den = sig.ss2tf(s.A, s.B, s.C, s.D)
    return num[0], den


def test_arm_model_is_table_1():
    arm = flexible_arm()
    poles = arm.poles()
    assert arm.n == 10
    np.testing.assert_allclose(np.sort(np.abs(poles.imag))[2::2], POLES, rtol=1e-10)
    assert np.sum(np.abs(poles) < 1e-6) == 2 and np.abs(poles.real).max() < 1e-9
    # Independent check of the partial fractions used as the reference.
    s = np.array([0.7j, 3.0 + 1j, 20j])
    h = 1 + K_RIGID / s**2 + sum(c / (s**2 + p**2) for c, p in zip(RESIDUES, POLES))
    np.testing.assert_allclose(arm(s)[:, 0, 0], h, rtol=1e-9)
    np.testing.assert_allclose(_arm_modal()(s)[:, 0, 0], h, rtol=1e-12)


def test_example_1_reproduces_the_printed_model():
    arm = flexible_arm()
    red = gramian.shifted_bt(arm, 2, shift=PAPER_SHIFT)
    assert red.order == 2 and red.method == "shifted_bt"
    assert red.error_bound is None
    assert red.info["shift"] == PAPER_SHIFT
    # The reference runs on a modal realization built from the partial fractions
    # (same transfer function, checked in test_arm_model_is_table_1): scipy's
    # Lyapunov solver cannot handle the companion form's scaling.
    ref = reference_shifted_bt(_arm_modal(), 2, PAPER_SHIFT)
    np.testing.assert_allclose(red.hsv, ref["hsv"], rtol=1e-7, atol=1e-12 * ref["hsv"][0])
    assert red.info["shifted_error_bound"] == pytest.approx(ref["bound"], rel=1e-7)
    num, den = _tf(red.sys)
    # Printed with 5 significant digits: agreement to half a unit in the last one.
    np.testing.assert_allclose(num, PAPER_NUM, rtol=3e-5)
    np.testing.assert_allclose(den, PAPER_DEN, rtol=3e-5)
    np.testing.assert_allclose(np.sort(red.sys.poles().real), np.sort(np.roots(PAPER_DEN).real), rtol=1e-4)
    # Theorem 2's hypotheses hold for the arm: poles on the axis (numpy's eig), minimal.
    max_re = np.linalg.eigvals(arm.A).real.max()
    assert abs(max_re) < 1e-9
    th = red.info["theorem2"]
    assert th["marginally_stable"] is True and th["minimal"] is True and th["shifted_stable"] is True
    assert th["max_real_pole"] == pytest.approx(max_re, abs=1e-9)
    np.testing.assert_allclose(red.Ti @ arm.A @ red.T, red.sys.A, rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize("shift", [PAPER_SHIFT, None])
def test_example_1_step_response_and_rigid_body(shift):
    red = gramian.shifted_bt(flexible_arm(), 2, shift=shift)
    t = np.linspace(0.0, T_END, 2001)
    _, y = sig.step(red.sys.to_scipy(), T=t)
    y_full = _step_full(t)
    # "nearly identical" (Fig. 3): 0.1 % of the response's range over the window.
    assert np.abs(y - y_full).max() <= 1e-3 * np.abs(y_full).max()
    _, y_paper = sig.step(sig.lti(PAPER_NUM, PAPER_DEN), T=t)
    assert np.abs(y - y_paper).max() <= 2e-3 * np.abs(y_full).max()
    # Rigid-body behaviour kept: both poles near the double pole at 0, far below
    # the slowest flexible mode, and the double-integrator gain K of H ≈ K/s².
    assert np.abs(red.sys.poles()).max() < 2e-3 * POLES[0]
    num, den = _tf(red.sys)
    assert num[-1] == pytest.approx(K_RIGID, rel=0.02)  # H_r(s) ≈ num(0)/s² for 0.02 ≪ |s| ≪ 15
    assert y[-1] == pytest.approx(K_RIGID * T_END**2 / 2, rel=0.01)


def test_default_shift_rule():
    arm = flexible_arm()
    a = gramian.shifted.default_shift(arm)
    assert a == pytest.approx(0.01 * POLES[0], rel=1e-9)
    assert gramian.shifted_bt(arm, 2).info["shift"] == a
    # Unstable pole at 0.5: a = 0.5 + 1 % of the smallest pole modulus.
    sys_ = gramian.StateSpace(np.diag([0.5, -2.0, -4.0]), np.ones((3, 1)), np.ones((1, 3)))
    assert gramian.shifted.default_shift(sys_) == pytest.approx(0.5 + 0.005)
    # Only poles at 0 (a triple integrator): a = 1 % of the balanced norm.
    chain = gramian.StateSpace(np.diag([1.0, 1.0], 1), [[0.0], [0.0], [1.0]], [[1.0, 0.0, 0.0]])
    assert gramian.shifted.default_shift(chain) == pytest.approx(0.01 * np.sqrt(2))


def _marginal_system(rng, n_osc=3, n_stable=4, m=2, p=2):
    """Random system with a double integrator, undamped modes and stable poles."""
    blocks = [np.array([[0.0, 1.0], [0.0, 0.0]])]
    for w in rng.uniform(1.0, 10.0, n_osc):
        blocks.append(np.array([[0.0, w], [-w, 0.0]]))
    blocks += [np.array([[x]]) for x in -rng.uniform(0.5, 5.0, n_stable)]
    d = sla.block_diag(*blocks)
    n = d.shape[0]
    v = rng.standard_normal((n, n)) + 3 * np.eye(n)
    return gramian.StateSpace(v @ d @ np.linalg.inv(v), rng.standard_normal((n, m)),
                              rng.standard_normal((p, n)), rng.standard_normal((p, m)))


def _psd_factor(x):
    """L with X = L Lᵀ for a symmetric positive semidefinite X (eigh, not Cholesky)."""
    w, v = np.linalg.eigh((x + x.T) / 2)
    return v * np.sqrt(np.clip(w, 0.0, None))


def reference_shifted_bt(g, r, a):
    """Paper 000 written out with numpy/scipy only: shift A by −aI, scipy Gramians,
    square-root balanced truncation by an SVD of Loᵀ Lc, shift back by +aI.

    The states are first rescaled by scipy's ``matrix_balance`` (a diagonal
    similarity: same transfer function and Hankel singular values), without which
    scipy's Lyapunov solver loses every digit on the arm's companion form.
    """
    _, (scale, _) = sla.matrix_balance(g.A, permute=False, separate=True)
    a_b = g.A / scale[:, None] * scale[None, :]
    b_b, c_b = g.B / scale[:, None], g.C * scale[None, :]
    a_s = a_b - a * np.eye(g.n)
    p = sla.solve_continuous_lyapunov(a_s, -b_b @ b_b.T)
    q = sla.solve_continuous_lyapunov(a_s.T, -c_b.T @ c_b)
    lc, lo = _psd_factor(p), _psd_factor(q)
    u, hsv, vt = np.linalg.svd(lo.T @ lc)
    s_half = 1.0 / np.sqrt(hsv[:r])
    t = lc @ vt[:r].T * s_half
    ti = (u[:, :r] * s_half).T @ lo.T
    a_r = ti @ a_s @ t + a * np.eye(r)
    return {"A": a_r, "B": ti @ b_b, "C": c_b @ t, "D": g.D, "hsv": hsv, "bound": 2 * hsv[r:].sum()}


def _transfer(a, b, c, d, s):
    """C (sI − A)⁻¹ B + D at each point of s, with numpy.linalg.solve."""
    eye = np.eye(a.shape[0])
    return np.array([c @ np.linalg.solve(z * eye - a, b) + d for z in s])


@pytest.mark.parametrize("seed", range(3))
def test_against_an_independent_shifted_bt(seed):
    rng = np.random.default_rng(seed)
    sys_ = _marginal_system(rng)
    a, r = 0.3, 6
    red = gramian.shifted_bt(sys_, r, shift=a)
    ref = reference_shifted_bt(sys_, r, a)
    np.testing.assert_allclose(red.hsv, ref["hsv"], rtol=1e-6, atol=1e-10 * ref["hsv"][0])
    assert red.info["shifted_error_bound"] == pytest.approx(ref["bound"], rel=1e-6)
    # The same reduced transfer function: on the imaginary axis, away from the
    # axis poles (which the reduced model does not have), and on the shifted line.
    s = np.concatenate([1j * np.logspace(-1, 2, 60), a + 1j * np.linspace(-30, 30, 61)])
    h_red = _transfer(red.sys.A, red.sys.B, red.sys.C, red.sys.D, s)
    h_ref = _transfer(ref["A"], ref["B"], ref["C"], ref["D"], s)
    assert np.abs(h_red - h_ref).max() <= 1e-7 * np.abs(h_ref).max()
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(red.sys.A)),
                               np.sort_complex(np.linalg.eigvals(ref["A"])), rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize("seed", range(3))
def test_bound_holds_on_the_shifted_line(seed):
    """Paper 000: ‖Ĥ − Ĥ_r‖∞ ≤ 2 Σ tail, i.e. |H − H_r| ≤ bound on Re s = a (dense grid)."""
    rng = np.random.default_rng(seed)
    sys_ = _marginal_system(rng)
    a = 0.3
    red = gramian.shifted_bt(sys_, 6, shift=a)
    bound = reference_shifted_bt(sys_, 6, a)["bound"]
    w = np.concatenate([np.linspace(-60.0, 60.0, 4001), np.logspace(-3, 3, 400)])
    s = a + 1j * w
    full = _transfer(sys_.A, sys_.B, sys_.C, sys_.D, s)
    reduced = _transfer(red.sys.A, red.sys.B, red.sys.C, red.sys.D, s)
    err = np.linalg.norm(full - reduced, ord=2, axis=(1, 2))
    assert err.max() <= bound * (1 + 1e-8)
    assert err.max() >= 0.1 * 2 * red.hsv[6]  # and is not trivially small (≥ σ_{r+1}/5)
    # Theorem 2: the shifted reduced model is asymptotically stable, Re λ(H_r) < a.
    assert np.linalg.eigvals(red.sys.A).real.max() < a
    np.testing.assert_allclose(red.Ti @ red.T, np.eye(6), atol=1e-9)
    np.testing.assert_allclose(red.Ti @ sys_.A @ red.T, red.sys.A, atol=1e-9 * np.abs(sys_.A).max())
    assert red.info["theorem2"]["marginally_stable"] and red.info["theorem2"]["minimal"]


def test_tol_and_stable_systems():
    rng = np.random.default_rng(4)
    sys_ = _marginal_system(rng)
    red = gramian.shifted_bt(sys_, tol=1e-2, shift=0.5)
    ref_hsv = reference_shifted_bt(sys_, 0, 0.5)["hsv"]
    # the smallest order whose (independently computed) shifted bound is ≤ tol
    tails = [2 * ref_hsv[r:].sum() for r in range(sys_.n + 1)]
    assert red.order == next(r for r, b in enumerate(tails) if b <= 1e-2)
    assert red.info["shifted_error_bound"] <= 1e-2
    # A stable system with shift 0 is plain balanced truncation (written out above).
    stable = gramian.StateSpace(np.diag([-1.0, -2.0, -3.0, -5.0]), np.ones((4, 1)), np.arange(1.0, 5.0)[None])
    red = gramian.shifted_bt(stable, 2, shift=0.0)
    ref = reference_shifted_bt(stable, 2, 0.0)
    pts = 1j * np.logspace(-2, 2, 20)
    np.testing.assert_allclose(red.sys(pts), _transfer(ref["A"], ref["B"], ref["C"], ref["D"], pts), rtol=1e-9)
    assert red.info["theorem2"]["marginally_stable"] is False


def test_non_minimal_realization_is_reported():
    # An unobservable undamped mode: Theorem 2 assumes a minimal realization.
    a = sla.block_diag([[0.0, 2.0], [-2.0, 0.0]], [[0.0, 5.0], [-5.0, 0.0]])
    sys_ = gramian.StateSpace(a, np.ones((4, 1)), [[1.0, 0.0, 0.0, 0.0]])
    red = gramian.shifted_bt(sys_, 2, shift=0.1)
    assert red.info["theorem2"]["minimal"] is False
    assert any("not minimal" in w for w in red.info["warnings"])
    s = 0.1 + 1j * np.linspace(0, 10, 50)
    np.testing.assert_allclose(red.sys(s), sys_(s), rtol=1e-8)


def test_errors_and_warnings():
    arm = flexible_arm()
    with pytest.raises(ValueError, match="continuous-time"):
        gramian.shifted_bt(gramian.StateSpace([[1.0]], [[1.0]], [[1.0]], dt=0.1), 1)
    with pytest.raises(ValueError, match="must exceed max Re"):
        gramian.shifted_bt(arm, 2, shift=0.0)
    with pytest.raises(ValueError, match="must exceed max Re"):
        gramian.shifted_bt(arm, 2, shift=-1.0)
    with pytest.raises(ValueError, match="shift"):
        gramian.shifted_bt(arm, 2, shift=np.nan)
    with pytest.raises(ValueError, match="exactly one"):
        gramian.shifted_bt(arm)
    with pytest.raises(ValueError, match="between 0 and 10"):
        gramian.shifted_bt(arm, 11)
    unstable = gramian.StateSpace(np.diag([1.0, -1.0, -2.0]), np.ones((3, 1)), np.ones((1, 3)))
    with pytest.warns(RuntimeWarning, match="open right half plane"):
        red = gramian.shifted_bt(unstable, 2)
    assert red.info["theorem2"]["marginally_stable"] is False
    assert red.info["shift"] > 1.0 and red.info["warnings"]


def test_example_script_runs(tmp_path):
    out = tmp_path / "arm.png"
    env = dict(os.environ, MPLBACKEND="Agg")
    res = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "one_link_arm.py"), str(out)],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300,
    )
    assert res.returncode == 0, res.stderr
    assert out.exists() and out.stat().st_size > 10_000
    assert "1.60130e+04" in res.stdout and "3.36711e-03" in res.stdout
    assert "wrote" in res.stdout
    # Default output file in the working directory.
    res = subprocess.run([sys.executable, str(ROOT / "examples" / "one_link_arm.py")],
                         cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "one_link_arm.png").exists()


@pytest.mark.parametrize("order", [2, 5, 10])
def test_default_shift_on_21_state_chain_meets_its_bound(order):
    """21-state integrator chain, H(s) = 1/s²¹ (analytic): on the line Re s = a of the
    default shift, |H − H_r| stays below the shifted bound 2 Σ tail (dense grid,
    H exact, H_r by numpy)."""
    n = 21
    chain = gramian.StateSpace(np.diag(np.ones(n - 1), 1), np.eye(n)[:, [-1]], np.eye(n)[[0], :])
    red = gramian.shifted_bt(chain, order)
    a, bound = red.info["shift"], red.info["shifted_error_bound"]
    assert a == gramian.shifted.default_shift(chain) == pytest.approx(0.01 * np.sqrt(n - 1))
    assert np.linalg.eigvals(red.sys.A).real.max() < a  # Theorem 2: stable after the shift
    om = np.concatenate([-np.logspace(-4, 3, 3000)[::-1], [0.0], np.logspace(-4, 3, 3000)])
    s = a + 1j * om
    ar, br, cr = red.sys.A, red.sys.B, red.sys.C
    hr = np.array([(cr @ np.linalg.solve(x * np.eye(order) - ar, br))[0, 0] for x in s])
    err = np.abs(1.0 / s**n - hr)
    assert err.max() <= bound * (1 + 1e-9)
    assert err.max() >= 0.2 * bound  # and the bound is not vacuous


def test_default_shift_grows_when_the_shifted_poles_cross_the_axis():
    """Issue 9 campaign case: a 21-state integrator chain in random coordinates. Its
    poles (all 0) are computed on a circle of radius ≈ 0.18 = (ε ν)^(1/21); the
    default shift (max Re λ + 1 % of the pole modulus) exceeded every computed pole of
    A, but the balancing computed a pole of A − aI at +0.011 (UnstableSystemError).
    The distance of the shift is now doubled until the shifted system is stable."""
    from strategies import build_case

    c = build_case(seed=592, n=21, m=4, p=3, kind="integrator", discrete=False, spread=0.542,
                   order="strided")
    sys_ = gramian.StateSpace(c.A, c.B, c.C, c.D)
    with warnings.catch_warnings():
        # the computed poles have Re λ up to 0.19 > the margin: warned as unstable
        warnings.simplefilter("ignore", RuntimeWarning)
        red = gramian.shifted_bt(sys_, 5)
    a = red.info["shift"]
    assert a >= gramian.shifted.default_shift(sys_)
    assert a > np.linalg.eigvals(c.A).real.max()
    assert np.linalg.eigvals(red.sys.A).real.max() < a  # Theorem 2
    assert red.order == 5 and np.isfinite(red.info["shifted_error_bound"])
