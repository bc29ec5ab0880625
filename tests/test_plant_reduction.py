"""plant_reduction (Enns, thesis Table IV.7) against the thesis' chapter V examples.

References are independent of gramian: the thesis' printed numbers, transfer
functions evaluated pointwise with numpy on dense frequency grids, scipy's
Lyapunov solver on cascades assembled with numpy, and the Parseval integral of
Table IV.7's f(U) by quadrature.
"""

import gramian
import numpy as np
import pytest
import scipy.linalg as sla
import scipy.signal as ss
from gramian import FixedPointWarning, StateSpace, plant_reduction
from gramian.examples import (
    c5a_target,
    c5a_wing,
    enns_simple,
    enns_simple_target,
    enns_third_order,
    enns_third_order_target,
)


def tf(num, den):
    return StateSpace(*ss.tf2ss(num, den))


def freq(sys, w):
    """G(jω) for each ω, evaluated with numpy (shape (len(w), p, m))."""
    a, b, c, d = sys.A, sys.B, sys.C, sys.D
    w = np.asarray(w, dtype=float)
    m = 1j * w[:, None, None] * np.eye(a.shape[0]) - a
    return c @ np.linalg.solve(m, np.broadcast_to(b, (len(w),) + b.shape)) + d


def grid_error(g, gr, target, w, side="output"):
    """Max over the grid of σ_max((G − G_r) G_r⁻¹ H_o) (or H_i G_r⁻¹ (G − G_r))."""
    gg, grr, hh = freq(g, w), freq(gr, w), freq(target, w)
    if side == "output":
        e = (gg - grr) @ np.linalg.solve(grr, hh)
    else:
        e = hh @ np.linalg.solve(grr, gg - grr)
    return np.linalg.svd(e, compute_uv=False)[:, 0].max()


def dense_grid():
    return np.concatenate([[0.0], np.logspace(-3, 3, 6000)])


# --- simple example (thesis ch. V, "Simple Low Order Examples") ---------------

SIMPLE = (enns_simple(), enns_simple_target())


def test_simple_example_matches_thesis():
    g, h = SIMPLE
    red = plant_reduction(g, h, 1)
    gr = red.sys
    pole = gr.A[0, 0]
    gain = (gr.C @ gr.B)[0, 0]
    # thesis: G_r = 1.78/(s + 1.36), converged after five iterations, E∞ = 0.024
    assert abs(gain - 1.78) < 5e-3 and abs(pole + 1.36) < 5e-3
    assert abs(red.info["E_inf"] - 0.024) < 5e-4
    assert red.info["converged"] and red.info["limit_cycle"] is None
    assert red.info["iterations"] <= 10
    grid = grid_error(g, gr, h, dense_grid())
    assert grid <= red.info["E_inf"] * (1 + 1e-8)
    assert grid >= red.info["E_inf"] * (1 - 1e-4)


def test_simple_example_is_a_fixed_point():
    """U = f(U) to tol, f built independently: numpy cascade, scipy Lyapunov."""
    g, h = SIMPLE
    tol = 1e-10
    red = plant_reduction(g, h, 1, tol=tol)
    f, gb, hb = red.info["normal_realization"]
    # output normal realization of G: F + Fᵀ + HᵀH = 0 and the same transfer function
    assert np.abs(f + f.T + hb.T @ hb).max() < 1e-12 * np.abs(f).max()
    w = np.logspace(-2, 2, 50)
    np.testing.assert_allclose(freq(StateSpace(f, gb, hb), w), freq(g, w), rtol=1e-10)
    u = red.info["U"]
    # G_r from U with numpy: leading eigenvector
    lam, v = np.linalg.eigh(u)
    w1 = v[:, -1:]
    k, a = (hb @ w1 @ w1.T @ gb)[0, 0], -(w1.T @ f @ w1)[0, 0]
    np.testing.assert_allclose(freq(red.sys, w), k / (1j * w + a)[:, None, None], rtol=1e-10)
    # W = G_r⁻¹ H = (s + a)/k · 0.5/(s + 0.5) = 0.5/k + 0.5 (a − 0.5)/k /(s + 0.5): stable
    aw, bw, cw, dw = np.array([[-0.5]]), np.array([[1.0]]), np.array([[0.5 * (a - 0.5) / k]]), \
        np.array([[0.5 / k]])
    ac = np.block([[aw, np.zeros((1, 2))], [gb @ cw, f]])
    bc = np.vstack([bw, gb @ dw])
    x = sla.solve_continuous_lyapunov(ac, -bc @ bc.T)
    f_u = x[1:, 1:]
    assert np.linalg.norm(f_u - u) <= 1e3 * tol * np.linalg.norm(u)
    np.testing.assert_allclose(red.hsv, np.sqrt(lam[::-1]), rtol=1e-8)


# --- third-order example -------------------------------------------------------

THIRD = (enns_third_order(), enns_third_order_target())


def test_third_order_example_order_2():
    g, h = THIRD
    red = plant_reduction(g, h, 2)
    assert red.info["converged"]
    # thesis: E∞ = 0.0085, poles of s² + 1.34 s + 1.07, zero at −1.14. Its printed
    # gain 0.822 is inconsistent with E∞ = 0.0085: G(0) = 1.6/1.5 = 1.067 and
    # G_r(0) = 0.822·1.14/1.07 = 0.876 give (G(0) − G_r(0)) G_r(0)⁻¹ H(0) = 0.22,
    # so E∞ ≥ 0.22; the gain consistent with the printed E∞ and poles is ≈ 1.01.
    assert abs(red.info["E_inf"] - 0.0085) < 2e-4
    den = np.real(np.poly(red.sys.poles()))
    np.testing.assert_allclose(den, [1, 1.34, 1.07], atol=6e-3)
    num, _ = ss.ss2tf(red.sys.A, red.sys.B, red.sys.C, red.sys.D)
    num = np.trim_zeros(num[0], "f")
    assert abs(num[1] / num[0] - 1.14) < 5e-3
    assert abs(num[0] - 0.822) > 0.1
    grid = grid_error(g, red.sys, h, dense_grid())
    assert red.info["E_inf"] * (1 - 1e-4) <= grid <= red.info["E_inf"] * (1 + 1e-8)


def test_third_order_example_order_1():
    g, h = THIRD
    red = plant_reduction(g, h, 1)
    assert red.info["converged"]
    # thesis: G_1 = 1.16/(s + 0.819), E∞ = 0.249
    assert abs(red.sys.A[0, 0] + 0.819) < 1e-3
    assert abs((red.sys.C @ red.sys.B)[0, 0] - 1.16) < 5e-3
    assert abs(red.info["E_inf"] - 0.25) < 2e-3
    grid = grid_error(g, red.sys, h, dense_grid())
    assert red.info["E_inf"] * (1 - 1e-4) <= grid <= red.info["E_inf"] * (1 + 1e-8)


# --- C5A wing (Tables V.10–V.13) ----------------------------------------------

# Table V.11 (gramian.examples.c5a_wing): as printed H[0, 1] = -2.971e-01 has lost
# its sign (see test below); c5a() is the corrected realization.
C5A_F = c5a_wing().A
C5A_H_PRINTED = c5a_wing(as_printed=True).C
C5A_H = c5a_wing().C
C5A_G = c5a_wing().B
c5a = c5a_wing


def pairs(z):
    """(ω, ζ) of the complex poles/zeros with positive imaginary part, by ω."""
    z = z[z.imag > 1e-9]
    out = sorted((abs(x), -x.real / abs(x)) for x in z)
    return np.array(out)


def transmission_zeros(a, b, c):
    n, m = b.shape
    p = c.shape[0]
    pencil = np.block([[a, b], [c, np.zeros((p, m))]])
    e = np.zeros_like(pencil)
    e[:n, :n] = np.eye(n)
    z = sla.eigvals(pencil, e)
    return z[np.isfinite(z) & (np.abs(z) < 1e6)]


def test_c5a_table_v11_sign_of_h12():
    """Table V.11 prints H[0, 1] = −2.971e−01; the sign must be +.

    With the printed H the output-normal identity F + Fᵀ + HᵀH = 0 fails only
    in row/column 2 (residuals 0.28 … 1.8, exactly 2·0.2971·H[0, j]), i.e. the
    entry H[0, 1] multiplying column 2: flipping it leaves only print rounding
    (≤ 3e-3). The transmission zeros confirm it: with the flipped entry they are
    Table V.10's pairs ω = 8.1, ζ = 0.69 and ω = 11.3, ζ = 0.44; with the
    printed one they are not (a right half plane zero appears).
    """
    r_printed = C5A_F + C5A_F.T + C5A_H_PRINTED.T @ C5A_H_PRINTED
    bad = np.abs(r_printed) > 0.1
    assert bad[1].sum() >= 4 and bad[:, 1].sum() >= 4 and bad.sum() == bad[1].sum() * 2 - bad[1, 1]
    expected = 2 * C5A_H_PRINTED[0, 1] * C5A_H_PRINTED[0]
    np.testing.assert_allclose(r_printed[1, [0, 2, 3, 4, 5]], expected[[0, 2, 3, 4, 5]], atol=3e-3)
    assert np.abs(C5A_F + C5A_F.T + C5A_H.T @ C5A_H).max() < 3e-3
    z = transmission_zeros(C5A_F, C5A_G, C5A_H)
    np.testing.assert_allclose(pairs(z), [[8.1, 0.69], [11.3, 0.44]], atol=0.02)
    z_printed = transmission_zeros(C5A_F, C5A_G, C5A_H_PRINTED)
    assert np.any(z_printed.real > 0)
    # Table V.10 poles
    np.testing.assert_allclose(pairs(np.linalg.eigvals(C5A_F)), [[1.4, 0.6], [5.5, 0.09]],
                               atol=0.03)


ho = c5a_target


def test_c5a_order_4():
    calls = []
    red = plant_reduction(c5a(), ho(1.0), 4, callback=lambda k, info: calls.append(k))
    assert red.info["converged"] and red.info["limit_cycle"] is None
    assert red.info["iterations"] <= 20
    assert calls == list(range(1, red.info["iterations"] + 1))
    # Table V.12: ω = 1.25, ζ = 0.511 and ω = 5.30, ζ = 0.0925
    got = pairs(red.sys.poles())
    assert np.all(np.abs(got - [[1.25, 0.511], [5.30, 0.0925]]) <= [[0.005, 0.002], [0.01, 0.001]])
    # Table V.12 transmission zero pair ω = 10.5, ζ = 0.395
    z = transmission_zeros(red.sys.A, red.sys.B, red.sys.C)
    assert np.all(np.abs(pairs(z) - [[10.5, 0.395]]) <= [[0.1, 0.01]])
    assert red.info["E_inf"] < 1
    grid = grid_error(c5a(), red.sys, ho(1.0), dense_grid())
    assert red.info["E_inf"] * (1 - 1e-3) <= grid <= red.info["E_inf"] * (1 + 1e-8)


def test_c5a_order_4_fixed_point_by_quadrature():
    """U = f(U) with f the Parseval integral of Table IV.7, W = G_r⁻¹H_o pointwise."""
    red = plant_reduction(c5a(), ho(1.0), 4, tol=1e-10)
    f, g, _ = red.info["normal_realization"]
    u = red.info["U"]
    n = f.shape[0]
    # ω = tan θ; composite Gauss–Legendre in θ on (−π/2, π/2), 200 panels × 20 nodes
    x, wq = np.polynomial.legendre.leggauss(20)
    edges = np.linspace(-0.5 * np.pi, 0.5 * np.pi, 201)
    half = 0.5 * np.diff(edges)
    theta = ((edges[:-1] + half)[:, None] + half[:, None] * x).ravel()
    wts = (half[:, None] * wq).ravel() / (0.5 * np.pi)
    omega = np.tan(theta)
    jac = 0.5 * np.pi / np.cos(theta) ** 2
    grs, hs = freq(red.sys, omega), freq(ho(1.0), omega)
    v = np.linalg.solve(1j * omega[:, None, None] * np.eye(n) - f, g @ np.linalg.solve(grs, hs))
    total = np.einsum("k,kij,klj->il", wts * jac, v, v.conj())
    f_u = (total / (2 * np.pi)).real
    assert np.linalg.norm(f_u - u) <= 1e-6 * np.linalg.norm(u)


def test_c5a_order_2_limit_cycle():
    red = plant_reduction(c5a(), ho(0.1), 2)
    # thesis: a limit cycle of three points, the best of which has E∞ > 1
    assert red.info["limit_cycle"] == 3
    assert red.info["E_inf"] > 1
    assert red.info["E_inf"] == min(red.info["cycle_E_inf"])
    assert len(red.info["cycle_E_inf"]) == 3
    grid = grid_error(c5a(), red.sys, ho(0.1), dense_grid())
    assert red.info["E_inf"] * (1 - 1e-3) <= grid <= red.info["E_inf"] * (1 + 1e-8)


def test_non_convergence_warns():
    with pytest.warns(FixedPointWarning, match="neither converged"):
        red = plant_reduction(c5a(), ho(1.0), 4, max_iter=2)
    assert red.info["converged"] is False and red.info["iterations"] == 2
    assert red.info["limit_cycle"] is None and np.isfinite(red.info["E_inf"])
    assert red.info["warnings"]


# --- properties ----------------------------------------------------------------

def test_state_transformation_invariance():
    rng = np.random.default_rng(3)
    t = rng.standard_normal((6, 6)) + 3 * np.eye(6)
    ti = np.linalg.inv(t)
    g = c5a()
    g2 = StateSpace(ti @ g.A @ t, ti @ g.B, g.C @ t)
    r1 = plant_reduction(g, ho(1.0), 4, tol=1e-11)
    r2 = plant_reduction(g2, ho(1.0), 4, tol=1e-11)
    w = np.logspace(-2, 2, 80)
    f1, f2 = freq(r1.sys, w), freq(r2.sys, w)
    assert np.abs(f1 - f2).max() <= 1e-6 * np.abs(f1).max()
    assert abs(r1.info["E_inf"] - r2.info["E_inf"]) <= 1e-6 * r1.info["E_inf"]
    np.testing.assert_allclose(r1.hsv, r2.hsv, rtol=1e-6)


def test_input_uncertainty_is_the_transpose_dual():
    """Input uncertainty on (Gᵀ, H_oᵀ) gives G_rᵀ of output uncertainty on (G, H_o)."""
    g = c5a()
    h = StateSpace(np.diag([-1.0, -2.0]), np.array([[1.0, 0.5], [0.0, 2.0]]), np.eye(2))
    out = plant_reduction(g, h, 4)
    gt = StateSpace(g.A.T, g.C.T, g.B.T)
    ht = StateSpace(h.A.T, h.C.T, h.B.T)
    inp = plant_reduction(gt, ht, 4, uncertainty="input")
    assert inp.info["converged"] and inp.method == "plant_reduction/input"
    w = np.logspace(-2, 2, 60)
    fo = freq(out.sys, w)
    fi = np.transpose(freq(inp.sys, w), (0, 2, 1))
    assert np.abs(fo - fi).max() <= 1e-6 * np.abs(fo).max()
    assert abs(out.info["E_inf"] - inp.info["E_inf"]) <= 1e-6 * out.info["E_inf"]
    grid = grid_error(gt, inp.sys, ht, dense_grid(), side="input")
    assert inp.info["E_inf"] * (1 - 1e-3) <= grid <= inp.info["E_inf"] * (1 + 1e-8)


def test_unstable_part_kept_exactly():
    # G = 2(s+2)/((s+1)(s+3)) + 1/(s − 0.5): reduce 3 → 2, the pole at 0.5 stays
    g = tf(np.polyadd(np.polymul([2, 4], [1, -0.5]), [1, 4, 3]),
           np.polymul([1, 4, 3], [1, -0.5]))
    h = tf([2.0], [1, 2.0])
    red = plant_reduction(g, h, 2)
    assert red.info["n_unstable"] == 1 and red.order == 2
    poles = red.sys.poles()
    assert np.min(np.abs(poles - 0.5)) < 1e-10
    assert red.info["E_inf"] < 1
    grid = grid_error(g, red.sys, h, dense_grid())
    assert red.info["E_inf"] * (1 - 1e-3) <= grid <= red.info["E_inf"] * (1 + 1e-8)
    with pytest.raises(ValueError, match="below the number of unstable poles"):
        plant_reduction(tf([1.0, 1.0], np.polymul([1, -1.0], [1, -2.0])), h, 1)


def test_full_order_is_a_fixed_point_at_once():
    g, h = THIRD
    red = plant_reduction(g, h, 3)
    assert red.info["converged"] and red.info["iterations"] == 1
    assert red.info["E_inf"] < 1e-8


# --- bad input -----------------------------------------------------------------

@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"target": StateSpace([[-1.0]], [[1.0]], [[1.0]], [[0.5]])}, "strictly proper"),
        ({"target": tf([1.0], [1, -1.0])}, "stable"),
        ({"target": ho(1.0)}, "outputs as the plant"),
        ({"order": 0}, "between 1 and"),
        ({"order": 4}, "between 1 and"),
        ({"order": 1.5}, "integer"),
        ({"uncertainty": "both"}, "uncertainty"),
        ({"tol": 0.0}, "tol"),
        ({"max_iter": 0}, "max_iter"),
        ({"callback": 3}, "callable"),
        ({"plant": tf([1.0], [1, 3, 3, 1])}, "rolloff|CB"),
        ({"plant": StateSpace(-np.eye(2), np.ones((2, 1)), np.eye(2))}, "square"),
        ({"plant": StateSpace([[-1.0]], [[1.0]], [[1.0]], dt=0.1)}, "continuous"),
    ],
)
def test_bad_input(kwargs, match):
    args = {"plant": THIRD[0], "target": THIRD[1], "order": 2}
    args.update(kwargs)
    plant, target, order = args.pop("plant"), args.pop("target"), args.pop("order")
    with pytest.raises(ValueError, match=match):
        plant_reduction(plant, target, order, **args)


def test_exported():
    assert "plant_reduction" in gramian.__all__ and gramian.plant_reduction is plant_reduction


def test_c5a_order_4_fixed_point_by_scipy():
    """U = f(U) with f from numpy/scipy only.

    Table IV.4 realization of G_r⁻¹H_o assembled with numpy,
    scipy's CARE for the spectral factor of Table IV.6, scipy's Lyapunov solve of
    the cascade G_s·W_i₋ assembled with numpy).
    """
    tol = 1e-10
    red = plant_reduction(c5a(), ho(1.0), 4, tol=tol)
    f, g, h = red.info["normal_realization"]
    u = red.info["U"]
    target = ho(1.0)
    lam, v = np.linalg.eigh(u)
    w1 = v[:, ::-1][:, :4]
    a, b, c = w1.T @ f @ w1, w1.T @ g, h @ w1
    w = np.logspace(-2, 2, 40)
    np.testing.assert_allclose(freq(StateSpace(a, b, c), w), freq(red.sys, w), rtol=1e-8)
    alpha = -3.0
    k = np.linalg.inv(c @ b)
    x = -k @ c @ (alpha * np.eye(4) - a)
    y = -k @ target.C @ (alpha * np.eye(2) - target.A)
    aw = np.block([[a - b @ x, b @ y], [np.zeros((2, 4)), target.A]])
    dw = k @ target.C @ target.B
    bw = np.vstack([b @ dw, target.B])
    cw = np.hstack([-x, y])
    # the realization is G_r⁻¹ H_o
    lhs = freq(StateSpace(aw, bw, cw, dw), w)
    rhs = np.linalg.solve(freq(red.sys, w), freq(target, w))
    np.testing.assert_allclose(lhs, rhs, rtol=1e-8, atol=1e-12 * np.abs(rhs).max())
    p = sla.solve_continuous_are(aw, bw, np.zeros_like(aw), np.eye(2))
    awm, cwm = aw - bw @ bw.T @ p, cw - dw @ bw.T @ p
    ac = np.block([[awm, np.zeros((6, 6))], [g @ cwm, f]])
    bc = np.vstack([bw, g @ dw])
    f_u = sla.solve_continuous_lyapunov(ac, -bc @ bc.T)[6:, 6:]
    assert np.linalg.norm(f_u - u) <= 1e3 * tol * np.linalg.norm(u)


# --- the thesis' iteration counts (issue 10) ----------------------------------

def _changes(g, h, r):
    """Relative changes ‖U_{k+1} − U_k‖_F/‖U_{k+1}‖_F of a run to 1e-13 (converging examples)."""
    changes = []
    plant_reduction(g, h, r, tol=1e-13, max_iter=60,
                    callback=lambda k, info: changes.append(info["change"]))
    return np.array(changes)


# (plant, target, order, the thesis' count, a tolerance that reproduces it)
THESIS_COUNTS = {
    "simple, order 1": (SIMPLE[0], SIMPLE[1], 1, 5, 1e-6),
    "third order, order 2": (THIRD[0], THIRD[1], 2, 3, 1e-5),
    "third order, order 1": (THIRD[0], THIRD[1], 1, 5, 1e-5),
    "C5A, order 4": (c5a_wing(), c5a_target(1.0), 4, 5, 1e-4),
}


@pytest.mark.parametrize("name", THESIS_COUNTS)
def test_thesis_iteration_counts_at_printed_precision(name):
    """Each of the thesis' counts ("converged after 5 iterations", ...) at a loose tol.

    The starting point and the update are those of Table IV.7: U₁ = the Gramian
    of G_s with the initial weighting G⁻¹H (not counted), then U_{k+1} = f(U_k),
    one count per evaluation of f (``info['iterations']``), the test of API.md.
    The thesis prints 3–4 digits, and at tol 1e-6 … 1e-4 our counts are the
    thesis' (C5A order 4: 5 at tol = 1e-4, against 13 at the default 1e-8:
    the C5A fixed point contracts slowly, ratio ≈ 0.3 per iteration, about two
    iterations per decade of tol). At the loose tol the iterate is already within
    10·tol of the fixed point, below the printed digits.
    """
    g, h, r, count, tol = THESIS_COUNTS[name]
    red = plant_reduction(g, h, r, tol=tol)
    assert red.info["converged"] and red.info["limit_cycle"] is None
    assert red.info["iterations"] == count
    fixed = plant_reduction(g, h, r, tol=1e-13, max_iter=60)
    u, u_star = red.info["U"], fixed.info["U"]
    assert np.linalg.norm(u - u_star) <= 10 * tol * np.linalg.norm(u_star)
    w = np.logspace(-2, 2, 200)
    f1, f2 = freq(red.sys, w), freq(fixed.sys, w)
    assert np.abs(f1 - f2).max() <= 10 * tol * np.abs(f2).max()
    assert plant_reduction(g, h, r).info["iterations"] > count  # the default tol = 1e-8


def test_thesis_iteration_counts_need_different_tolerances():
    """No single tol reproduces all four of the thesis' counts: its stopping rule is unknown.

    The contraction ratio of the map (the asymptotic ratio of successive changes,
    a property of f at the fixed point, not of the stopping rule) is 0.047 for the
    simple example and 0.13 for the third-order one at order 1, and the simple
    example also starts closer (first change 1.6e-3 against 5.6e-2): any test on
    the change stops the simple example earlier, yet the thesis reports 5
    iterations for both. The tolerance intervals that give each count are
    simple [8.4e-8, 1.8e-6), third order 2 [1.4e-7, 1.4e-5),
    third order 1 [5.0e-6, 3.7e-5), C5A [8.1e-5, 5.1e-4): all within the
    thesis' printed precision, but disjoint (also when the initial Gramian is
    counted as an iteration, and for changes measured on √λ(U), on the subspace
    of W₁, on G_r or on E∞).
    """
    intervals = {}
    for name, (g, h, r, count, _) in THESIS_COUNTS.items():
        ch = _changes(g, h, r)
        # the count at tol T is the first k with change_k ≤ T
        lo, hi = ch[count - 1], ch[: count - 1].min() if count > 1 else np.inf
        assert lo < hi
        intervals[name] = (lo, hi)
        assert 1e-8 <= lo and hi <= 1e-3  # 3–4 digit tolerances
    s_hi, t_lo = intervals["simple, order 1"][1], intervals["third order, order 1"][0]
    assert s_hi < t_lo
    assert max(lo for lo, _ in intervals.values()) > min(hi for _, hi in intervals.values())
    rate = {name: _changes(*THESIS_COUNTS[name][:3]) for name in
            ("simple, order 1", "third order, order 1")}
    simple = rate["simple, order 1"][4:8] / rate["simple, order 1"][3:7]
    third = rate["third order, order 1"][4:8] / rate["third order, order 1"][3:7]
    assert np.all(np.abs(simple - 0.047) < 0.005) and np.all(np.abs(third - 0.134) < 0.01)


def test_limit_cycle_detected_at_loose_tol():
    """The C5A order-2 cycle is found at every tol, also loose ones.

    The relative distance is at most 2, so the spread a cycle needs between
    consecutive members is capped at 1/2 (uncapped, 100·√tol ≥ 2 for tol ≥ 4e-4).
    """
    for tol in (1e-2, 1e-3, 1e-4):
        red = plant_reduction(c5a(), ho(0.1), 2, tol=tol)
        assert red.info["limit_cycle"] == 3 and red.info["converged"]
        assert red.info["E_inf"] == pytest.approx(2.4927, rel=1e-3)


# --- Tables V.13 and V.14 ----------------------------------------------------

# Table V.13, the thesis' 4th-order C5A model
T13 = StateSpace(
    [[-1.003e-03, 1.140e+00, 2.218e-01, 1.170e-01],
     [-3.387e+00, -8.392e-03, -1.280e+00, -3.100e-01],
     [-5.146e+00, 9.648e+00, -1.320e-01, -5.580e-01],
     [-2.574e+01, 2.352e+01, 5.203e+00, -2.114e+00]],
    [[2.759e+05, -7.092e+07], [-8.895e+07, 4.467e+07], [1.195e+08, 3.905e+07],
     [3.512e+08, 7.355e+06]],
    [[-4.413e-02, 3.680e-02, 1.251e-01, 6.998e-01],
     [-2.261e-01, -3.854e-01, -5.397e-01, 9.998e-02]])

# Table V.14, the thesis' 2nd-order C5A model (the chosen limit-cycle member)
T14 = StateSpace(
    [[-5.554e-01, 1.142e-01], [-2.344e+00, -5.438e-01]],
    [[-1.186e+07, 1.026e+07], [5.073e+07, 1.700e+08]],
    [[3.498e+00, 1.851e+00], [-8.419e-01, 2.896e-01]])


def test_c5a_order_4_matches_table_v13():
    """Our 4th-order model is Table V.13's transfer function to its printed digits.

    Max relative difference of the frequency responses 1.1e-3 (4 printed digits
    of Table V.11 and V.13), reached from the 2nd iterate on: what the thesis
    printed cannot tell its 5th iterate from the fixed point.
    """
    red = plant_reduction(c5a(), ho(1.0), 4)
    w = np.logspace(-2, 2, 400)
    ours, thesis = freq(red.sys, w), freq(T13, w)
    assert np.abs(ours - thesis).max() <= 2e-3 * np.abs(thesis).max()
    e13 = grid_error(c5a(), T13, ho(1.0), dense_grid())
    assert e13 == pytest.approx(red.info["E_inf"], rel=0.01)


def test_c5a_order_2_against_table_v14():
    """Table V.14 is not a member of our 3-cycle; what agrees and what does not.

    Agrees: a 3-cycle, settled after about 10 iterations; E∞ > 1 for every
    member; the best member's E∞ = 2.493 against 2.463 for Table V.14's model
    (both evaluated here on a dense grid, both peaking at the flexible mode,
    ω ≈ 5.4 rad/s); no transmission zeros. Differs: Table V.14 has the complex
    pair ω = 0.755, ζ = 0.728, our best member the real poles −0.405, −0.649
    (the others: ω = 5.30, ζ = 0.071, E∞ ≈ 1.9e5, and ω = 1.32, ζ = 0.625,
    E∞ ≈ 21.9). Not ours as far as can be checked: (i) the initial point — the
    map started from Table V.14's own model returns to the same cycle, so it is
    neither a fixed point nor a cycle member of f for the Table V.11 data;
    (ii) the rounding of Table V.11 — perturbing each entry by up to 5e-4
    relative leaves the best member with real poles near −0.40, −0.65;
    (iii) the choice of the member (smallest E∞, all three listed); (iv) f
    itself reproduces Table V.13 to its printed digits at order 4. Neither is
    it another bandwidth of H_o (0.05 … 2 tried), nor the printed sign of H[0, 1].
    """
    from gramian.plant import _Problem

    a14 = T14.A
    w14 = np.sqrt(np.linalg.det(a14))
    assert w14 == pytest.approx(0.755, abs=1e-3)
    assert -np.trace(a14) / (2 * w14) == pytest.approx(0.728, abs=1e-3)
    grid = dense_grid()
    e14 = grid_error(c5a(), T14, ho(0.1), grid)
    red = plant_reduction(c5a(), ho(0.1), 2)
    assert red.info["limit_cycle"] == 3
    assert e14 > 1 and e14 == pytest.approx(2.463, rel=2e-3)
    assert red.info["E_inf"] == pytest.approx(2.4927, rel=1e-3)
    assert abs(red.info["E_inf"] - e14) < 0.015 * e14
    for sys_ in (T14, red.sys):
        gg, grr, hh = freq(c5a(), grid), freq(sys_, grid), freq(ho(0.1), grid)
        e = np.linalg.svd((gg - grr) @ np.linalg.solve(grr, hh), compute_uv=False)[:, 0]
        assert 5.2 < grid[np.argmax(e)] < 5.7
    # our best member: real poles, not Table V.14's pair
    np.testing.assert_allclose(np.sort(red.sys.poles().real), [-0.6493, -0.405], atol=2e-3)
    assert np.abs(red.sys.poles().imag).max() < 1e-9
    # the other two members are not Table V.14's pair either
    assert sorted(red.info["cycle_E_inf"])[1] == pytest.approx(21.886, rel=1e-3)
    assert max(red.info["cycle_E_inf"]) > 1e5
    # (i) from Table V.14's model, the map falls into the same cycle
    problem = _Problem(c5a(), ho(0.1), "output", 2)
    gr = T14
    for _ in range(30):
        gr, _ = problem.reduced(problem.gramian(problem.weighting(gr)))
    members = []
    for _ in range(3):
        gr, _ = problem.reduced(problem.gramian(problem.weighting(gr)))
        members.append(np.sort_complex(gr.poles()))
    real = [p for p in members if np.abs(p.imag).max() < 1e-9]
    assert len(real) == 1
    np.testing.assert_allclose(np.sort(real[0].real), [-0.6493, -0.405], atol=2e-3)
    # (ii) the rounding of Table V.11
    rng = np.random.default_rng(1)
    g0 = c5a()
    for _ in range(2):
        pert = [x * (1 + 5e-4 * rng.uniform(-1, 1, x.shape)) for x in (g0.A, g0.B, g0.C)]
        r2 = plant_reduction(StateSpace(*pert), ho(0.1), 2)
        assert r2.info["limit_cycle"] == 3
        assert np.abs(r2.sys.poles().imag).max() < 1e-9
        np.testing.assert_allclose(np.sort(r2.sys.poles().real), [-0.65, -0.405], atol=0.02)


def test_input_uncertainty_non_minimum_phase_high_gain():
    """Input uncertainty with a zero in the right half plane and a gain of 1e8.

    Table V.11 with its misprinted H[0, 1] has the zero s = 16.34: H_i G_r⁻¹ has
    a pole there that the spectral factor reflects. Its Table IV.4 realization
    inherits ‖B‖ ~ 1e8 ‖C‖ from G_r and was refused as unobservable; with the
    states of G_r equalized it is the transpose dual of output uncertainty.
    """
    g = c5a_wing(as_printed=True)
    z = transmission_zeros(g.A, g.B, g.C)
    assert np.any(np.abs(z - 16.34) < 0.01)
    h = ho(0.1)
    inp = plant_reduction(g, h, 2, uncertainty="input")
    gt = StateSpace(g.A.T, g.C.T, g.B.T)
    out = plant_reduction(gt, StateSpace(h.A.T, h.C.T, h.B.T), 2)
    assert inp.info["converged"] and out.info["converged"]
    w = np.logspace(-2, 2, 60)
    fi, fo = freq(inp.sys, w), np.transpose(freq(out.sys, w), (0, 2, 1))
    assert np.abs(fi - fo).max() <= 1e-6 * np.abs(fo).max()
    grid = grid_error(g, inp.sys, h, dense_grid(), side="input")
    assert inp.info["E_inf"] * (1 - 1e-3) <= grid <= inp.info["E_inf"] * (1 + 1e-8)


def test_slowly_approached_two_cycle_has_period_two():
    """C5A, order 2, H_o = I/(s+1): a 2-cycle approached with alternating error.

    The iterates match with period 4 (d₄ ≈ d₂/2 … d₂/5) before they match with
    period 2, so without reducing to the smallest period the cycle was reported
    as a 4-cycle whose members repeat pairwise (E∞ 5962.15, 21.358, 5962.02, 21.358).
    """
    red = plant_reduction(c5a(), ho(1.0), 2, max_iter=200)
    assert red.info["converged"] and red.info["limit_cycle"] == 2
    e = sorted(red.info["cycle_E_inf"])
    assert e[0] == pytest.approx(21.358, rel=1e-3) and e[1] == pytest.approx(5962, rel=1e-3)
    grid = grid_error(c5a(), red.sys, ho(1.0), dense_grid())
    assert red.info["E_inf"] * (1 - 1e-3) <= grid <= red.info["E_inf"] * (1 + 1e-8)
