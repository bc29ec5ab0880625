"""The level-3 Gramian route of frequency_weighted_bt and compensator_reduction.

``solver='sign'`` runs one certified dual sign iteration (squared Smith in
discrete time) on the full cascade ``W_o·G·W_i``; its plant rows factor Enns'
Gramians. Checked against the Schur path (weighted Hankel singular values,
reduced transfer functions evaluated with numpy on grids), against SLICOT AB09ID
and SB16AD (``ctrlsys``; skipped without it), and for the fallback and error
reporting.
"""

import numpy as np
import pytest
import scipy.linalg as sl
from gramian import StateSpace, compensator_reduction, frequency_weighted_bt
from gramian.benchmarks import stable_matrix
from gramian.exceptions import ConvergenceError, SingularEquationError
from gramian.reduction import SIGN_MIN_ORDER


def weight(k, ins, outs, rng, discrete=False):
    """A random stable k-state weight (outs × ins) with a feedthrough."""
    a = stable_matrix(k, rng) - 0.5 * np.eye(k)
    if discrete:
        a = 0.5 * a / np.max(np.abs(np.linalg.eigvals(a)))
    return StateSpace(a, rng.standard_normal((k, ins)), rng.standard_normal((outs, k)),
                      rng.standard_normal((outs, ins)), dt=1.0 if discrete else None)


def plant(n, m, p, rng, discrete=False, radius=0.5):
    """A random stable non-normal plant (n states, p × m) with a feedthrough
    (discrete: spectral radius `radius`, so the Smith factors have low rank)."""
    a = stable_matrix(n, rng)
    if discrete:
        a = radius * a / np.max(np.abs(np.linalg.eigvals(a)))
    return StateSpace(a, rng.standard_normal((n, m)), rng.standard_normal((p, n)),
                      rng.standard_normal((p, m)), dt=1.0 if discrete else None)


def resp(sys, pts):
    """G at the complex points `pts` with numpy, shape (k, p, m)."""
    x = np.linalg.solve(pts[:, None, None] * np.eye(sys.n) - sys.A,
                        np.broadcast_to(sys.B, (len(pts),) + sys.B.shape))
    return sys.C @ x + sys.D


def grid(discrete, k=200):
    return np.exp(1j * np.linspace(0, np.pi, k)) if discrete else 1j * np.logspace(-3, 3, k)


def assert_hsv_agree(route, schur, floor):
    """Relative 1e-8 above 1e-10·σ₁ (plus 1e-15·σ₁: the rounding of either route's
    SVD is a few ε·σ₁ absolute); below, within the compression floor."""
    keep = schur > 1e-10 * schur[0]
    assert keep.sum() >= 10
    np.testing.assert_allclose(route[keep], schur[keep], rtol=1e-8, atol=1e-15 * schur[0])
    assert np.all(np.abs(route[~keep] - schur[~keep]) <= floor + 1e-12 * schur[0])


def assert_same_transfer(red1, red2, discrete, rtol=1e-7):
    pts = grid(discrete)
    r1, r2 = resp(red1, pts), resp(red2, pts)
    scale = np.linalg.norm(r2, 2, axis=(1, 2)).max()
    assert np.linalg.norm(r1 - r2, 2, axis=(1, 2)).max() <= rtol * scale


@pytest.mark.parametrize("discrete", [False, True])
@pytest.mark.parametrize("sides", ["both", "input", "output"])
def test_sign_route_agrees_with_schur(discrete, sides):
    rng = np.random.default_rng(3 + discrete)
    g = plant(200 if discrete else 140, 2, 2, rng, discrete)
    wi = weight(4, 3, 2, rng, discrete) if sides != "output" else None
    wo = weight(3, 2, 2, rng, discrete) if sides != "input" else None
    kw = dict(input_weight=wi, output_weight=wo)
    fast = frequency_weighted_bt(g, 12, solver="sign", **kw)
    slow = frequency_weighted_bt(g, 12, solver="schur", **kw)
    assert fast.info["gramian_method"] == ("smith" if discrete else "sign")
    assert fast.info["gramian_fallback"] is None
    assert slow.info["gramian_method"] == "schur"
    kind = "smith" if discrete else "sign"
    assert max(fast.info[f"{kind}_residuals"].values()) <= 1e-11
    assert_hsv_agree(fast.hsv, slow.hsv, fast.info["hsv_floor"])
    assert_same_transfer(fast.sys, slow.sys, discrete)


def test_auto_takes_the_sign_route_for_large_cascades():
    rng = np.random.default_rng(11)
    g = plant(SIGN_MIN_ORDER, 2, 2, rng)
    wi, wo = weight(4, 2, 2, rng), weight(4, 2, 2, rng)
    auto = frequency_weighted_bt(g, 10, input_weight=wi, output_weight=wo)
    assert auto.info["gramian_method"] == "sign"
    assert auto.info["sign_iterations"] <= 16
    small = frequency_weighted_bt(plant(30, 2, 2, rng), 4, input_weight=wi, output_weight=wo)
    assert small.info["gramian_method"] == "schur" and small.info["gramian_fallback"] is None
    # A large weight makes the Schur path cheaper (0.65·310³ > 250³ + 60³).
    big = frequency_weighted_bt(g, 10, input_weight=weight(60, 2, 2, rng))
    assert big.info["gramian_method"] == "schur" and big.info["gramian_fallback"] is None
    # The modified variants stay on the Schur path whatever the size.
    enhanced = frequency_weighted_bt(g, 10, input_weight=wi, output_weight=wo,
                                     method="enhanced")
    assert enhanced.info["gramian_method"] == "schur"


def _near_axis_plant(rng, n):
    """A stable plant with a decoupled mode at −1e-7 seen by B and C."""
    a = stable_matrix(n, rng)
    a[0, :] = 0.0
    a[:, 0] = 0.0
    a[0, 0] = -1e-7
    return StateSpace(a, rng.standard_normal((n, 2)), rng.standard_normal((2, n)))


def test_fallback_is_reported_and_forced_sign_raises():
    rng = np.random.default_rng(5)
    g = _near_axis_plant(rng, SIGN_MIN_ORDER)
    wi, wo = weight(3, 2, 2, rng), weight(3, 2, 2, rng)
    kw = dict(input_weight=wi, output_weight=wo, equilibrate=False)
    auto = frequency_weighted_bt(g, 8, **kw)
    assert auto.info["gramian_method"] == "schur"
    assert "sign iteration" in auto.info["gramian_fallback"]
    schur = frequency_weighted_bt(g, 8, solver="schur", **kw)
    np.testing.assert_array_equal(auto.hsv, schur.hsv)
    # an ill-conditioned iterate (SingularEquationError) or slow convergence
    # (ConvergenceError), both numpy LinAlgError subclasses, with the reason
    with pytest.raises((SingularEquationError, ConvergenceError), match="sign iteration"):
        frequency_weighted_bt(g, 8, solver="sign", **kw)


def test_bad_solver_arguments():
    rng = np.random.default_rng(1)
    g, wi = plant(10, 1, 1, rng), weight(2, 1, 1, rng)
    with pytest.raises(ValueError, match="solver must be"):
        frequency_weighted_bt(g, 3, input_weight=wi, solver="fast")
    for method in ("enhanced", "wsl"):
        with pytest.raises(ValueError, match="Enns' Gramians only"):
            frequency_weighted_bt(g, 3, input_weight=wi, method=method, solver="sign")
        # 'auto' is fine: the Schur path.
        red = frequency_weighted_bt(g, 3, input_weight=wi, method=method, solver="auto")
        assert red.info["gramian_method"] == "schur"


def test_unstable_plant_on_the_sign_route():
    """The stable part goes through the sign route, the unstable part is kept."""
    rng = np.random.default_rng(8)
    gs = plant(120, 2, 2, rng)
    a = sl.block_diag(gs.A, np.array([[0.5, 1.0], [0.0, 2.0]]))
    g = StateSpace(a, np.vstack([gs.B, rng.standard_normal((2, 2))]),
                   np.hstack([gs.C, rng.standard_normal((2, 2))]), gs.D)
    wi, wo = weight(3, 2, 2, rng), weight(3, 2, 2, rng)
    kw = dict(input_weight=wi, output_weight=wo)
    fast = frequency_weighted_bt(g, 12, solver="sign", **kw)
    slow = frequency_weighted_bt(g, 12, solver="schur", **kw)
    assert fast.info["n_unstable"] == 2 and fast.info["gramian_method"] == "sign"
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(fast.sys.A).real)[-2:], [0.5, 2.0],
                               rtol=1e-8)
    assert_hsv_agree(fast.hsv, slow.hsv, fast.info["hsv_floor"])
    pts = 1j * np.logspace(-2, 2, 50)  # unstable: compare on the axis (no poles there)
    r1, r2 = resp(fast.sys, pts), resp(slow.sys, pts)
    assert np.abs(r1 - r2).max() <= 1e-7 * np.abs(r2).max()


# ------------------------------------------------------------------ SLICOT

def _ab09id(g, wo, wi, nr):
    ctrlsys = pytest.importorskip("ctrlsys")
    f = np.asfortranarray
    disc = g.dt is not None
    out = ctrlsys.ab09id("D" if disc else "C", "S", "S", "B", "B", "N", "F", g.n, g.m, g.p,
                         wo.n, wo.p, wi.n, wi.m, nr, 1.0 if disc else 0.0, 0.0, 0.0,
                         f(g.A), f(g.B), f(g.C), f(g.D), f(wo.A), f(wo.B), f(wo.C), f(wo.D),
                         f(wi.A), f(wi.B), f(wi.C), f(wi.D), 0.0, 0.0)
    assert out[14] == 0, out[14]
    r = int(out[12])
    red = StateSpace(out[0][:r, :r], out[1][:r], out[2][:, :r], out[3], dt=g.dt)
    return red, np.asarray(out[11][: g.n])


@pytest.mark.parametrize("discrete", [False, True])
def test_sign_route_against_ab09id(discrete):
    rng = np.random.default_rng(21 + discrete)
    ports = 2 if discrete else 3  # Smith's rank limit n/4
    g = plant(200, ports, ports, rng, discrete)
    wo, wi = weight(4, ports, ports, rng, discrete), weight(4, ports, ports, rng, discrete)
    red = frequency_weighted_bt(g, 10, input_weight=wi, output_weight=wo, solver="sign",
                                equilibrate=False)
    ref_sys, ref = _ab09id(g, wo, wi, 10)
    keep = ref > 1e-8 * ref[0]
    assert keep.sum() >= 12
    np.testing.assert_allclose(red.hsv[keep], ref[keep], rtol=1e-6)
    assert_same_transfer(red.sys, ref_sys, discrete, rtol=1e-6)


def _lqg_loop(n, seed):
    """A stable n-state plant (3 × 3) and its n-state LQG controller (u = −K y)."""
    rng = np.random.default_rng(seed)
    a = stable_matrix(n, rng)
    b, c = rng.standard_normal((n, 3)), rng.standard_normal((3, n))
    f = b.T @ sl.solve_continuous_are(a, b, np.eye(n), np.eye(3))
    h = sl.solve_continuous_are(a.T, c.T, np.eye(n), np.eye(3)) @ c.T
    return StateSpace(a, b, c), StateSpace(a - b @ f - h @ c, h, f, np.zeros((3, 3)))


@pytest.mark.parametrize("uncertainty", ["input", "output"])
def test_compensator_sign_route(uncertainty):
    """Sign vs Schur route, and SB16AD's weighted singular values and K_r."""
    ctrlsys = pytest.importorskip("ctrlsys")
    g, k = _lqg_loop(80, 4)
    fast = compensator_reduction(g, k, 12, uncertainty=uncertainty, solver="sign")
    slow = compensator_reduction(g, k, 12, uncertainty=uncertainty, solver="schur")
    auto = compensator_reduction(g, k, 12, uncertainty=uncertainty)
    assert fast.info["gramian_method"] == "sign"
    assert slow.info["gramian_method"] == auto.info["gramian_method"] == "schur"
    assert_hsv_agree(fast.hsv, slow.hsv, fast.info["hsv_floor"])
    assert_same_transfer(fast.sys, slow.sys, False)
    assert fast.info["closed_loop_stable"]
    np.testing.assert_allclose(fast.info["E_inf"], slow.info["E_inf"], rtol=1e-6)
    f = np.asfortranarray
    out = ctrlsys.sb16ad("C", "S", "S", "B", "I" if uncertainty == "input" else "O", "N", "F",
                         g.n, g.m, g.p, k.n, 12, 0.0, f(g.A), f(g.B), f(g.C), f(g.D),
                         f(k.A), f(-k.B), f(k.C), f(-k.D), 0.0, 0.0)
    assert out[8] == 0
    ref = np.asarray(out[6])[: out[5]]
    keep = ref > 1e-8 * ref[0]
    np.testing.assert_allclose(fast.hsv[keep], ref[keep], rtol=1e-6)
    ncr = int(out[4])
    kr = StateSpace(out[0][:ncr, :ncr], -out[1][:ncr], out[2][:, :ncr], -out[3])
    assert_same_transfer(fast.sys, kr, False, rtol=1e-6)


def test_compensator_bad_solver():
    g, k = _lqg_loop(10, 2)
    with pytest.raises(ValueError, match="solver must be"):
        compensator_reduction(g, k, 3, solver="lu")
    with pytest.raises(ValueError, match="Enns' Gramians only"):
        compensator_reduction(g, k, 3, method="enhanced", solver="sign")
