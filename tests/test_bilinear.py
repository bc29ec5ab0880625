"""Generalized Gramians and balanced truncation of state-affine / bilinear systems
(issue 12, paper 001: Al-Baiyat, "Model reduction scheme of state-affine systems").

References are independent: dense Kronecker-product solves written here in numpy,
scipy's Lyapunov solvers and :func:`gramian.balanced_truncation` for N = 0, and
direct simulation of the recursions.
"""

import numpy as np
import pytest
import scipy.linalg as sla

import gramian
from gramian.examples import al_baiyat_state_affine
from gramian.linalg import solve_generalized_lyapunov, solve_generalized_stein

# ---------------------------------------------------------------- paper 001, section 5
# The paper's data: gramian.examples.al_baiyat_state_affine (transcribed from the
# printed matrices, checked twice).
_PAPER = al_baiyat_state_affine()
PAPER_A, PAPER_C = _PAPER.A, _PAPER.C
PAPER_N1, PAPER_N2 = _PAPER.N
PAPER_B1, PAPER_B2 = (b.ravel() for b in _PAPER.B)
PAPER_HSV_PRINTED = [3.6662, 0.1782, 0.0675, 0.0282, 0.0075, 0.0016, 0.0011]


def kron_stein(a, ns, q):
    """Dense solve of A X Aᵀ + Σ N X Nᵀ − X + Q = 0 (row-major vec: vec(M X Mᵀ) = (M ⊗ M) vec X)."""
    n = a.shape[0]
    g = np.kron(a, a) + sum((np.kron(m, m) for m in ns), np.zeros((n * n, n * n))) - np.eye(n * n)
    x = np.linalg.solve(g, -q.reshape(-1)).reshape(n, n)
    return (x + x.T) / 2


def kron_lyap(a, ns, q):
    """Dense solve of A X + X Aᵀ + Σ N X Nᵀ + Q = 0."""
    n = a.shape[0]
    eye = np.eye(n)
    g = np.kron(a, eye) + np.kron(eye, a) + sum((np.kron(m, m) for m in ns), np.zeros((n * n, n * n)))
    x = np.linalg.solve(g, -q.reshape(-1)).reshape(n, n)
    return (x + x.T) / 2


def stein_residual(a, ns, q, x):
    r = a @ x @ a.T + sum(m @ x @ m.T for m in ns) - x + q
    return np.linalg.norm(r) / np.linalg.norm(q)


def rel(x, y):
    return np.linalg.norm(x - y) / np.linalg.norm(y)


def reference_hsv(wr, wo):
    """σᵢ = λᵢ(W_r W_o)^{1/2} (paper eq. (16)), by scipy's symmetric-definite eigensolver."""
    lam = sla.eigh(wo, np.linalg.inv(wr), eigvals_only=True)  # eig(W_r W_o)
    return np.sqrt(np.sort(np.abs(lam))[::-1])


def paper_system():
    return gramian.StateAffine(PAPER_A, [PAPER_N1, PAPER_N2], [PAPER_B1, PAPER_B2], PAPER_C)


def test_paper_gramians_satisfy_7_and_8_and_match_kronecker():
    ns = [PAPER_N1, PAPER_N2]
    q = np.outer(PAPER_B1, PAPER_B1) + np.outer(PAPER_B2, PAPER_B2)
    wr, info = solve_generalized_stein(PAPER_A, ns, q, return_info=True)
    wo = solve_generalized_stein(PAPER_A, ns, PAPER_C.T @ PAPER_C, trans=True)
    # (7) and (8), residuals computed here
    assert stein_residual(PAPER_A, ns, q, wr) < 1e-12
    assert stein_residual(PAPER_A.T, [m.T for m in ns], PAPER_C.T @ PAPER_C, wo) < 1e-12
    assert rel(wr, kron_stein(PAPER_A, ns, q)) < 1e-10
    assert rel(wo, kron_stein(PAPER_A.T, [m.T for m in ns], PAPER_C.T @ PAPER_C)) < 1e-10
    assert info["residual"] <= 1e-13 and info["iterations"] > 1
    assert 0 < info["spectral_radius"] < 1


def test_paper_hsv_against_independent_computation():
    red = gramian.state_affine_bt(PAPER_A, [PAPER_N1, PAPER_N2], [PAPER_B1, PAPER_B2], PAPER_C, order=3)
    ns = [PAPER_N1, PAPER_N2]
    q = np.outer(PAPER_B1, PAPER_B1) + np.outer(PAPER_B2, PAPER_B2)
    wr = kron_stein(PAPER_A, ns, q)
    wo = kron_stein(PAPER_A.T, [m.T for m in ns], PAPER_C.T @ PAPER_C)
    ref = reference_hsv(wr, wo)
    np.testing.assert_allclose(red.hsv, ref, rtol=1e-9)
    # The Hankel singular values printed in the paper (3.6662, 0.1782, 0.0675, ...)
    # do NOT follow from its printed matrices: the independent Kronecker computation
    # above gives other values (the transcription was checked). We test against the
    # independent computation and only record here that the printed ones differ.
    assert not np.allclose(ref, PAPER_HSV_PRINTED, rtol=1e-2)
    assert red.error_bound is None and red.order == 3
    assert isinstance(red.sys, gramian.StateAffine)
    assert set(red.info["gramian_residuals"]) == {"controllability", "observability"}
    assert max(red.info["gramian_residuals"].values()) <= 1e-13


def test_paper_reduced_models_balanced_and_responses():
    sys = paper_system()
    red3 = gramian.state_affine_bt(sys, None, None, None, order=3)
    red2 = gramian.state_affine_bt(sys, None, None, None, order=2)
    # the truncated model is the leading block of the balanced realization:
    # its own Gramians (Kronecker solve here) are diag(σ₁..σ_r) up to the coupling
    # terms neglected by truncation; the full balanced Gramians are exactly diag(σ)
    full = gramian.state_affine_bt(sys, None, None, None, order=7)
    b = full.sys
    bh = np.hstack(b.B)
    wrb = kron_stein(b.A, b.N, bh @ bh.T)
    wob = kron_stein(b.A.T, [m.T for m in b.N], b.C.T @ b.C)
    np.testing.assert_allclose(wrb, np.diag(full.hsv), atol=1e-9 * full.hsv[0])
    np.testing.assert_allclose(wob, np.diag(full.hsv), atol=1e-9 * full.hsv[0])
    # Step responses (paper, Figure 1). With the printed matrices (whose HSVs
    # differ from the printed ones, see above) the unit step is NOT reproduced as
    # described: order 2 has the steady-state offset the paper discusses (≈ 1.7 %),
    # but order 3 is no closer (≈ 6.9 % offset). A unit step makes u = u², the
    # regime farthest from the small-signal energies the Gramians measure. For
    # small random inputs the errors fall with the order as the paper describes.
    u = np.ones(400)
    y, y3, y2 = sys.simulate(u), red3.sys.simulate(u), red2.sys.simulate(u)
    scale = np.abs(y).max()
    assert np.abs(y - y3).max() < 0.08 * scale and np.abs(y - y2).max() < 0.03 * scale
    assert 1e-3 < abs(y2[-1, 0] - y[-1, 0]) / abs(y[-1, 0]) < 0.03
    rng = np.random.default_rng(0)
    u = rng.uniform(-1, 1, 200)
    y = sys.simulate(u)
    errs = [np.abs(y - gramian.state_affine_bt(sys, None, None, None, order=r).sys.simulate(u)).max()
            for r in (1, 2, 3, 7)]
    assert errs[2] < errs[1] < errs[0] < 0.05 * np.abs(y).max()
    assert errs[2] < 0.01 * np.abs(y).max() and errs[3] < 1e-12 * np.abs(y).max()


def test_paper_a_scaled_by_5_is_refused_with_the_estimate():
    with pytest.raises(ValueError, match=r"spectral radius"):
        gramian.state_affine_bt(5 * PAPER_A, [PAPER_N1, PAPER_N2], [PAPER_B1, PAPER_B2], PAPER_C, order=2)
    # A stable but the N terms too large: the estimate is quoted
    with pytest.raises(ValueError, match=r"estimated at \d+\.\d+"):
        solve_generalized_stein(PAPER_A, [5 * PAPER_N1, 5 * PAPER_N2], np.eye(7))


# ---------------------------------------------------------------- N = 0: linear BT


@pytest.mark.parametrize("discrete", [True, False])
def test_zero_n_is_linear_balanced_truncation(discrete):
    rng = np.random.default_rng(1)
    n = 9
    a = rng.standard_normal((n, n))
    if discrete:
        a *= 0.8 / np.max(np.abs(np.linalg.eigvals(a)))
    else:
        a -= (np.max(np.linalg.eigvals(a).real) + 0.5) * np.eye(n)
    b = rng.standard_normal((n, 1))
    c = rng.standard_normal((1, n))
    z = np.zeros((n, n))
    lin = gramian.StateSpace(a, b, c, np.zeros((1, 1)), dt=1.0 if discrete else None)
    ref = gramian.balanced_truncation(lin, order=4)
    if discrete:
        red = gramian.state_affine_bt(a, [z], [b], c, order=4)
        lin_red = red.sys.linear_part()
    else:
        red = gramian.bilinear_bt(a, [z], b, c, order=4)
        lin_red = red.sys.linear_part()
        assert red.sys.linear_part().dt is None
    np.testing.assert_allclose(red.hsv, ref.hsv, rtol=1e-10, atol=1e-12 * ref.hsv[0])
    w = np.logspace(-2, np.log10(np.pi) if discrete else 2, 40)
    np.testing.assert_allclose(lin_red.freqresp(w), ref.sys.freqresp(w), rtol=1e-8, atol=1e-12)
    # and the Gramians are scipy's
    wr, wo = red.info["gramians"]
    if discrete:
        np.testing.assert_allclose(wr, sla.solve_discrete_lyapunov(a, b @ b.T), rtol=1e-10, atol=1e-13)
    else:
        np.testing.assert_allclose(wo, sla.solve_continuous_lyapunov(a.T, -c.T @ c), rtol=1e-10, atol=1e-13)


# ---------------------------------------------------------------- invariance, random cases


def test_generalized_singular_values_invariant_under_state_transformation():
    sys = paper_system()
    rng = np.random.default_rng(2)
    t = rng.standard_normal((7, 7)) + 3 * np.eye(7)
    ti = np.linalg.inv(t)
    moved = gramian.StateAffine(ti @ sys.A @ t, [ti @ m @ t for m in sys.N], [ti @ b for b in sys.B], sys.C @ t)
    h0 = gramian.state_affine_bt(sys, None, None, None, order=3).hsv
    h1 = gramian.state_affine_bt(moved, None, None, None, order=3).hsv
    np.testing.assert_allclose(h1, h0, rtol=1e-9)


@pytest.mark.parametrize("n,l", [(5, 1), (12, 2), (25, 3), (40, 2)])
def test_random_contractive_stein_against_kronecker(n, l):
    rng = np.random.default_rng(n)
    a = rng.standard_normal((n, n)) * 0.6 / np.sqrt(n)
    ns = [rng.standard_normal((n, n)) * 0.3 / np.sqrt(n) for _ in range(l)]
    b = rng.standard_normal((n, 2))
    q = b @ b.T
    x, info = solve_generalized_stein(a, ns, q, return_info=True)
    assert rel(x, kron_stein(a, ns, q)) < 1e-10
    xt = solve_generalized_stein(a, ns, q, trans=True)
    assert rel(xt, kron_stein(a.T, [m.T for m in ns], q)) < 1e-10
    assert info["residual"] <= 1e-13


@pytest.mark.parametrize("n,l", [(6, 1), (15, 2), (30, 1)])
def test_random_stable_generalized_lyapunov_against_kronecker(n, l):
    rng = np.random.default_rng(100 + n)
    a = rng.standard_normal((n, n)) / np.sqrt(n) - 2.0 * np.eye(n)
    ns = [rng.standard_normal((n, n)) * 0.5 / np.sqrt(n) for _ in range(l)]
    c = rng.standard_normal((1, n))
    q = c.T @ c
    x = solve_generalized_lyapunov(a, ns, q)
    assert rel(x, kron_lyap(a, ns, q)) < 1e-10
    xt = solve_generalized_lyapunov(a, ns, q, trans=True)
    assert rel(xt, kron_lyap(a.T, [m.T for m in ns], q)) < 1e-10


# ---------------------------------------------------------------- bilinear system


def test_bilinear_bt_output_error_against_simulation():
    # a heat-transfer-type bilinear model (Benner–Damm style): 1-D diffusion on a
    # grid of k points with a Robin-type control acting bilinearly at the boundary
    k = 20
    h = 1.0 / (k + 1)
    a = (np.diag(-2 * np.ones(k)) + np.diag(np.ones(k - 1), 1) + np.diag(np.ones(k - 1), -1)) / h**2
    n1 = np.zeros((k, k))
    n1[0, 0] = 1.0 / h
    b = np.zeros((k, 1))
    b[0, 0] = 1.0 / h
    c = np.full((1, k), 1.0 / k)
    sys = gramian.BilinearSystem(a, [n1], b, c)
    red = gramian.bilinear_bt(sys, None, None, None, order=6)
    assert isinstance(red.sys, gramian.BilinearSystem) and red.sys.n == 6
    assert np.all(np.diff(red.hsv) <= 1e-14 * red.hsv[0])
    t = np.linspace(0, 1.0, 101)
    u = np.cos(np.pi * t) + 0.5
    y = sys.simulate(u, t)
    yr = red.sys.simulate(u, t)
    assert np.abs(y - yr).max() < 1e-3 * np.abs(y).max()
    # the linear part alone is a worse model of the bilinear output
    ylin = gramian.BilinearSystem(a, [np.zeros((k, k))], b, c).simulate(u, t)
    assert np.abs(y - ylin).max() > 10 * np.abs(y - yr).max()


def test_simulate_state_affine_against_explicit_recursion():
    sys = paper_system()
    rng = np.random.default_rng(3)
    u = rng.uniform(-1, 1, 15)
    y = sys.simulate(u)
    x = np.zeros(7)
    for k in range(15):
        assert np.isclose(y[k, 0], PAPER_C[0] @ x, rtol=1e-13, atol=1e-15)
        x = PAPER_A @ x + u[k] * (PAPER_N1 @ x + PAPER_B1) + u[k] ** 2 * (PAPER_N2 @ x + PAPER_B2)
    assert (sys.n, sys.m, sys.p) == (7, 1, 1)
    assert "StateAffine(n=7" in repr(sys)
    lin = sys.linear_part()
    assert lin.dt == 1.0 and np.allclose(lin.B[:, 0], PAPER_B1)


# ---------------------------------------------------------------- bad input


def test_bad_input():
    z = np.zeros((7, 7))
    with pytest.raises(ValueError, match="len"):
        gramian.StateAffine(PAPER_A, [PAPER_N1, PAPER_N2], [PAPER_B1], PAPER_C)
    with pytest.raises(ValueError, match=r"N\[1\]"):
        gramian.StateAffine(PAPER_A, [PAPER_N1, z[:3]], [PAPER_B1, PAPER_B2], PAPER_C)
    with pytest.raises(ValueError, match="NaN"):
        gramian.StateAffine(PAPER_A, [PAPER_N1 * np.nan], [PAPER_B1], PAPER_C)
    with pytest.raises(ValueError, match="one matrix per input"):
        gramian.BilinearSystem(-np.eye(3), [], np.ones((3, 1)), np.ones((1, 3)))
    with pytest.raises(ValueError, match=r"n_list\[0\]"):
        solve_generalized_stein(PAPER_A, [np.eye(3)], np.eye(7))
    with pytest.raises(ValueError, match="NaN"):
        solve_generalized_stein(PAPER_A, [PAPER_N1], np.full((7, 7), np.inf))
    with pytest.raises(ValueError, match="list"):
        solve_generalized_stein(PAPER_A, PAPER_N1, np.eye(7))
    with pytest.raises(ValueError, match="symmetric"):
        solve_generalized_lyapunov(-np.eye(7), [], np.triu(np.ones((7, 7))))
    with pytest.raises(ValueError, match="real part"):
        solve_generalized_lyapunov(np.eye(7), [PAPER_N1], np.eye(7))
    # continuous: A stable, N large → generalized Lyapunov operator not stable
    with pytest.raises(ValueError, match="estimated at"):
        solve_generalized_lyapunov(-np.eye(3), [2 * np.eye(3)], np.eye(3))


def test_stall_is_a_linalg_error_naming_the_residual():
    with pytest.raises(np.linalg.LinAlgError, match="relative residual"):
        solve_generalized_stein(PAPER_A, [PAPER_N1, PAPER_N2], np.eye(7), tol=1e-30)


def test_example_script_prints_the_order_2_offset(tmp_path):
    """examples/state_affine.py runs; order 2 has the steady-state offset the paper discusses."""
    import re
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "examples" / "state_affine.py"
    out = subprocess.run([sys.executable, str(script), "--plot", str(tmp_path / "step.png")],
                         capture_output=True, text=True, timeout=300, check=True).stdout
    offset = re.search(r"steady-state offset of order 2: (\S+) \((\S+) %\)", out)
    assert offset is not None, out
    assert -5.0 < float(offset.group(2)) < -0.5  # a visible offset, as in the paper's Figure 1
    assert (tmp_path / "step.png").stat().st_size > 0
