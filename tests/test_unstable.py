"""unstable_bt and the stable/antistable decomposition (Enns, thesis ch. III).

References: an independent decomposition with scipy (ordered Schur form +
solve_sylvester), scipy Lyapunov Gramians for the Hankel singular values, the
H∞ norm of the stable error, and the exact identity G − G_r = G_s − G_sr.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

import gramian
from gramian.exceptions import LinAlgError, LinAlgWarning

from conftest import assert_within_bound, hinf_references, scipy_hsv, scipy_hsv_factored


def _system(rng, stable, unstable, *, m=2, p=2, discrete=False):
    """A random system with prescribed poles, hidden by a random similarity.

    `stable` / `unstable` are lists of poles; a complex entry adds its conjugate.
    """
    blocks = []
    for lam in list(stable) + list(unstable):
        lam = complex(lam)
        if lam.imag == 0:
            blocks.append(np.array([[lam.real]]))
        else:
            blocks.append(np.array([[lam.real, lam.imag], [-lam.imag, lam.real]]))
    d = sla.block_diag(*blocks)
    n = d.shape[0]
    v = rng.standard_normal((n, n)) + 3.0 * np.eye(n)
    a = v @ d @ np.linalg.inv(v)
    b = rng.standard_normal((n, m))
    c = rng.standard_normal((p, n))
    dd = rng.standard_normal((p, m))
    return gramian.StateSpace(a, b, c, dd, dt=1.0 if discrete else None)


def _random_poles(rng, k_real, k_pairs, *, discrete, stable):
    """Random poles clearly inside (stable) or outside the stability region."""
    if discrete:
        r = rng.uniform(0.1, 0.85, k_real + k_pairs) if stable else rng.uniform(1.1, 2.0, k_real + k_pairs)
        sign = rng.choice([-1.0, 1.0], k_real)
        theta = rng.uniform(0.2, 2.9, k_pairs)
        return list(sign * r[:k_real]) + list(r[k_real:] * np.exp(1j * theta))
    re = -rng.uniform(0.2, 3.0, k_real + k_pairs) if stable else rng.uniform(0.1, 2.0, k_real + k_pairs)
    im = rng.uniform(0.5, 5.0, k_pairs)
    return list(re[:k_real]) + list(re[k_real:] + 1j * im)


def _points(sys, w):
    """Evaluation points on the stability boundary (jω or e^{jω dt})."""
    return 1j * w if sys.dt is None else np.exp(1j * w * sys.dt)


def _scipy_split(sys):
    """Independent decomposition: ordered real Schur form + scipy.solve_sylvester."""
    sort = "iuc" if sys.dt is not None else "lhp"
    t, z, k = sla.schur(sys.A, output="real", sort=sort)
    t11, t12, t22 = t[:k, :k], t[:k, k:], t[k:, k:]
    y = sla.solve_sylvester(t11, -t22, -t12)  # T11 Y − Y T22 = −T12
    n = sys.n
    w = np.eye(n)
    w[:k, k:] = y
    s = z @ w
    si = np.linalg.inv(s)
    b, c = si @ sys.B, sys.C @ s
    gs = gramian.StateSpace(t11, b[:k], c[:, :k], sys.D, dt=sys.dt)
    gu = gramian.StateSpace(t22, b[k:], c[:, k:], np.zeros_like(sys.D), dt=sys.dt)
    return gs, gu


def _match(found, want):
    """Largest relative distance from each wanted pole to the nearest found one."""
    return max(np.min(np.abs(found - w)) / max(abs(w), 1.0) for w in want) if len(want) else 0.0


CASES = [(seed, discrete) for seed in range(4) for discrete in (False, True)]


@pytest.mark.parametrize("seed,discrete", CASES)
def test_random_unstable_system(seed, discrete):
    rng = np.random.default_rng(100 + seed)
    stable = _random_poles(rng, 4, 3, discrete=discrete, stable=True)
    unstable = _random_poles(rng, 1 + seed % 2, 1, discrete=discrete, stable=False)
    sys = _system(rng, stable, unstable, m=2, p=3, discrete=discrete)
    n_u = sum(1 if complex(x).imag == 0 else 2 for x in unstable)
    n_s = sys.n - n_u
    order = n_u + 4
    red = gramian.unstable_bt(sys, order)
    assert red.order == order == red.sys.n
    assert red.info["n_unstable"] == n_u
    assert red.sys.dt == sys.dt

    # The unstable poles are kept (relative 1e-8).
    want = np.linalg.eigvals(sys.A)
    want = want[np.abs(want) >= 1] if discrete else want[want.real >= 0]
    assert len(want) == n_u
    assert _match(red.sys.poles(), want) < 1e-8
    assert _match(red.info["unstable_poles"], want) < 1e-8

    # Independent stable part: same HSVs (scipy Gramians), same transfer function.
    gs, gu = _scipy_split(sys)
    assert gs.n == n_s
    np.testing.assert_allclose(red.hsv, scipy_hsv(gs), rtol=1e-7, atol=1e-10 * red.hsv[0])
    dec = gramian.additive_decomposition(sys)
    w = np.linspace(0.01, 3.0, 37)
    pts = _points(sys, w)
    np.testing.assert_allclose(dec.stable(pts), gs(pts), rtol=1e-9, atol=1e-10)
    np.testing.assert_allclose(dec.unstable(pts), gu(pts), rtol=1e-9, atol=1e-10)

    # G − G_r equals G_s − G_sr at every frequency; the stable-part bound holds.
    rs = order - n_u
    a, b, c = red.sys.A, red.sys.B, red.sys.C
    gsr = gramian.StateSpace(a[:rs, :rs], b[:rs], c[:, :rs], red.sys.D, dt=sys.dt)
    np.testing.assert_allclose(sys(pts) - red.sys(pts), gs(pts) - gsr(pts), atol=1e-9 * np.abs(sys(pts)).max())
    err = gramian.StateSpace(
        sla.block_diag(gs.A, gsr.A), np.vstack([gs.B, gsr.B]), np.hstack([gs.C, -gsr.C]),
        gs.D - gsr.D, dt=sys.dt,
    )
    # The bound from scipy's Hankel singular values of the stable part; the error
    # by the refined dense grid and AB13DD (not our hinf_norm).
    ref = scipy_hsv_factored(gs)
    bound = 2 * ref[rs:].sum()
    assert red.error_bound == pytest.approx(bound, rel=1e-8)
    assert_within_bound(err, bound, rtol=1e-8)
    assert min(hinf_references(err)) >= ref[rs] * (1 - 1e-8)  # σ_{r+1} ≤ ‖G_s − G_sr‖∞
    # The reduced stable part is stable.
    ps = gsr.poles()
    assert np.all(np.abs(ps) < 1) if discrete else np.all(ps.real < 0)

    # Overall projections.
    np.testing.assert_allclose(red.Ti @ sys.A @ red.T, red.sys.A, atol=1e-10 * np.abs(sys.A).max())
    np.testing.assert_allclose(red.Ti @ sys.B, red.sys.B, atol=1e-10 * np.abs(red.sys.B).max())
    np.testing.assert_allclose(sys.C @ red.T, red.sys.C, atol=1e-10 * np.abs(red.sys.C).max())


def test_decomposition_matches_scipy_and_is_exact():
    rng = np.random.default_rng(7)
    sys = _system(rng, [-1.0, -2.5, -0.3 + 2j], [0.5, 1.0 + 1j], m=1, p=2)
    dec = gramian.additive_decomposition(sys)
    gs, gu = _scipy_split(sys)
    n, k = sys.n, dec.stable.n
    assert (k, dec.unstable.n, dec.info["n_unstable"]) == (4, 3, 3)
    np.testing.assert_allclose(dec.Ti @ dec.T, np.eye(n), atol=1e-12)
    blk = sla.block_diag(dec.stable.A, dec.unstable.A)
    np.testing.assert_allclose(dec.Ti @ sys.A @ dec.T, blk, atol=1e-12 * np.abs(sys.A).max())
    # Spectra of the parts, against scipy's ordered Schur form.
    np.testing.assert_allclose(np.sort_complex(dec.stable.poles()), np.sort_complex(gs.poles()), rtol=1e-10)
    np.testing.assert_allclose(np.sort_complex(dec.unstable.poles()), np.sort_complex(gu.poles()), rtol=1e-10)
    s_pts = np.array([0.3j, 2j, 1.3 + 0.7j, 7.0])
    np.testing.assert_allclose(dec.stable(s_pts) + dec.unstable(s_pts), sys(s_pts), rtol=1e-10)
    np.testing.assert_allclose(dec.stable(s_pts), gs(s_pts), rtol=1e-9)
    np.testing.assert_allclose(dec.unstable.D, 0.0)
    np.testing.assert_allclose(dec.stable.D, sys.D)
    assert dec.info["decoupling_cond"] >= 1 and dec.info["norm_y"] > 0 and 0 < dec.info["sylvester_rcond"] <= 1
    assert dec.info["warnings"] == []


@pytest.mark.parametrize("discrete", [False, True])
def test_poles_on_the_boundary_count_as_unstable(discrete):
    rng = np.random.default_rng(3)
    if discrete:
        boundary = [1.0, -1.0, np.exp(0.7j)]
        stable = [0.5, -0.3, 0.6 * np.exp(1.2j), 0.2, 0.4 * np.exp(2.2j)]
    else:
        boundary = [0.0, 2j, 5j]
        stable = [-1.0, -0.5 + 3j, -2.0, -0.2 + 1j, -4.0]
    sys = _system(rng, stable, boundary, m=1, p=1, discrete=discrete)
    n_b = 5 if not discrete else 4
    red = gramian.unstable_bt(sys, n_b + 2)
    assert red.info["n_unstable"] == n_b
    want = np.array([x for z in boundary for x in ([z] if complex(z).imag == 0 else [z, np.conj(z)])])
    assert _match(red.sys.poles(), want) < 1e-8
    # The error is bounded on the boundary away from the poles and obeys the bound.
    w = np.linspace(0.05, 3.0, 400) if discrete else np.linspace(0.05, 8.0, 800)
    pts = _points(sys, w)
    err = np.abs(sys(pts) - red.sys(pts))[:, 0, 0]
    assert np.all(np.isfinite(err))
    assert err.max() <= red.error_bound * (1 + 1e-6)


def test_fully_stable_system_is_plain_balanced_truncation():
    rng = np.random.default_rng(11)
    sys = _system(rng, [-1.0, -2.0, -0.5 + 1j, -3 + 2j, -0.1], [], m=2, p=2)
    red = gramian.unstable_bt(sys, 3)
    ref = gramian.balanced_truncation(sys, 3)
    assert red.info["n_unstable"] == 0
    np.testing.assert_allclose(red.hsv, ref.hsv, rtol=1e-9)
    assert red.error_bound == pytest.approx(ref.error_bound, rel=1e-9)
    pts = 1j * np.logspace(-2, 2, 30)
    np.testing.assert_allclose(red.sys(pts), ref.sys(pts), rtol=1e-8, atol=1e-12)


def test_fully_unstable_system_is_returned_unchanged():
    rng = np.random.default_rng(12)
    sys = _system(rng, [], [1.0, 0.5 + 1j, 0.0], m=1, p=1)
    red = gramian.unstable_bt(sys, 4)
    assert red.order == 4 and red.error_bound == 0.0 and red.hsv.size == 0
    np.testing.assert_array_equal(red.sys.A, sys.A)
    np.testing.assert_array_equal(red.Ti @ sys.A @ red.T, red.sys.A)
    assert gramian.unstable_bt(sys, tol=1e-3).order == 4
    with pytest.raises(ValueError, match="unstable poles"):
        gramian.unstable_bt(sys, 3)


@pytest.mark.parametrize("method", ["balfree", "spa", "hna"])
def test_methods_for_the_stable_part(method):
    rng = np.random.default_rng(21)
    sys = _system(rng, [-1.0, -2.0, -0.5 + 1j, -3.0, -0.7 + 2j], [0.5 + 1j], m=1, p=2)
    bt = gramian.unstable_bt(sys, 5)
    red = gramian.unstable_bt(sys, 5, method=method)
    assert red.method == f"unstable_bt/{method}"
    np.testing.assert_allclose(red.hsv, bt.hsv, rtol=1e-10)
    w = np.linspace(0.0, 10.0, 300)
    err = np.abs(sys.freqresp(w) - red.sys.freqresp(w)).max()
    assert err <= red.error_bound * (1 + 1e-6)
    if method == "balfree":  # same transfer function as the square-root method
        np.testing.assert_allclose(red.sys.freqresp(w), bt.sys.freqresp(w), rtol=1e-7, atol=1e-10)
        np.testing.assert_allclose(red.Ti @ sys.A @ red.T, red.sys.A, atol=1e-9)
    elif method == "spa":  # SPA matches the stable part's DC gain, hence G(0) (no pole at 0)
        np.testing.assert_allclose(red.sys(0.0), sys(0.0), rtol=1e-9)
        assert red.T is None and red.Ti is None
    else:  # Glover: bound = distinct tail sum of the stable part, error at least σ_{r+1}
        rs = red.order - 2
        assert red.error_bound == pytest.approx(red.hsv[rs:].sum())
        assert err >= red.hsv[rs] * (1 - 1e-6)
        np.testing.assert_allclose(red.info["unstable_poles"], bt.info["unstable_poles"])
        assert red.T is None and red.Ti is None


def test_tol_selects_on_the_stable_part():
    rng = np.random.default_rng(5)
    sys = _system(rng, _random_poles(rng, 5, 3, discrete=False, stable=True), [1.0, 0.2 + 3j], m=2, p=2)
    full = gramian.unstable_bt(sys, sys.n)
    hsv = full.hsv
    tol = 2 * hsv[4:].sum() * 1.01
    red = gramian.unstable_bt(sys, tol=tol)
    assert red.error_bound <= tol
    rs = red.order - 3
    assert rs <= 4 and 2 * hsv[rs - 1 :].sum() > tol  # the smallest such order
    assert red.info["stable_order"] == rs


def test_bad_arguments():
    rng = np.random.default_rng(1)
    sys = _system(rng, [-1.0, -2.0, -3.0], [1.0, 2.0], m=1, p=1)
    with pytest.raises(ValueError, match="below the number of unstable poles"):
        gramian.unstable_bt(sys, 1)
    with pytest.raises(ValueError, match="between 0 and 5"):
        gramian.unstable_bt(sys, 6)
    with pytest.raises(ValueError, match="between 0 and 5"):
        gramian.unstable_bt(sys, -1)
    with pytest.raises(ValueError, match="integer"):
        gramian.unstable_bt(sys, 2.5)
    with pytest.raises(ValueError, match="exactly one"):
        gramian.unstable_bt(sys)
    with pytest.raises(ValueError, match="exactly one"):
        gramian.unstable_bt(sys, 3, tol=0.1)
    with pytest.raises(ValueError, match="method"):
        gramian.unstable_bt(sys, 3, method="sqrt")
    with pytest.raises(ValueError, match="margin"):
        gramian.unstable_bt(sys, 3, margin=-1.0)
    with pytest.raises(ValueError, match="tol"):
        gramian.unstable_bt(sys, tol=-1.0)
    with pytest.raises(ValueError, match="NaN"):
        gramian.unstable_bt((np.array([[np.nan]]), [[1.0]], [[1.0]]), 1)
    # Exactly the number of unstable poles is fine: the stable part vanishes.
    red = gramian.unstable_bt(sys, 2)
    assert red.order == 2
    np.testing.assert_allclose(np.sort(red.sys.poles().real), [1.0, 2.0], rtol=1e-10)


def test_margin_moves_slow_stable_poles_to_the_kept_part():
    rng = np.random.default_rng(8)
    sys = _system(rng, [-1e-3, -1.0, -2.0, -3.0], [1.0], m=1, p=1)
    assert gramian.unstable_bt(sys, 2).info["n_unstable"] == 1
    norm_a = gramian.unstable.stability_scale(sys.A)
    red = gramian.unstable_bt(sys, 2, margin=2e-3 / norm_a)
    assert red.info["n_unstable"] == 2
    assert _match(red.sys.poles(), np.array([-1e-3, 1.0])) < 1e-8


def test_ill_conditioned_decoupling_is_reported():
    # Stable pole −η and unstable pole +η coupled by 1: ‖Y‖ ≈ 1/(2η).
    def jordan_like(eta):
        return gramian.StateSpace([[-eta, 1.0, 0.0], [0.0, eta, 0.0], [0.0, 0.0, -1.0]],
                                  [[1.0], [1.0], [1.0]], [[1.0, 1.0, 1.0]])

    with pytest.warns(LinAlgWarning, match="ill-conditioned"):
        dec = gramian.additive_decomposition(jordan_like(1e-6))
    assert dec.info["decoupling_cond"] > 1e8 and dec.info["warnings"]
    assert dec.info["norm_y"] == pytest.approx(1 / 2e-6, rel=1e-6)
    # Hopeless: raised.
    with pytest.raises(LinAlgError, match="ill-conditioned|numerically equal"):
        gramian.additive_decomposition(jordan_like(1e-9), margin=0.0)
    # The default margin counts −1e-9 as unstable: both kept, nothing to decouple.
    red = gramian.unstable_bt(jordan_like(1e-9), 2)
    assert red.info["n_unstable"] == 2 and red.info["decoupling_cond"] < 10


def test_accepts_other_system_types():
    control = pytest.importorskip("control")
    rng = np.random.default_rng(2)
    sys = _system(rng, [-1.0, -2.0, -3.0], [1.0], m=1, p=1)
    red = gramian.unstable_bt(sys.to_control(), 2)
    red2 = gramian.unstable_bt((sys.A, sys.B, sys.C, sys.D), 2)
    assert isinstance(red.sys, gramian.StateSpace)
    assert isinstance(control.ss(red.sys.A, red.sys.B, red.sys.C, red.sys.D), control.StateSpace)
    np.testing.assert_allclose(red.sys(0.5j), red2.sys(0.5j), rtol=1e-12)


@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e4])
def test_double_integrator_behind_a_bad_state_scaling(scale):
    # A double pole at 0 (split by rounding), an undamped pair and stable poles,
    # hidden by an orthogonal transformation and a state scaling over 1e±4:
    # the boundary poles stay together in the kept part, the decoupling is benign.
    rng = np.random.default_rng(6)
    d = sla.block_diag([[0.0, 1.0], [0.0, 0.0]], [[0.0, 3.0], [-3.0, 0.0]], np.diag(-rng.uniform(0.5, 3, 6))) * scale
    n = d.shape[0]
    q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    m = q @ np.diag(10.0 ** rng.uniform(-4, 4, n))
    a = np.linalg.solve(m, d @ m)
    b, c = rng.standard_normal((n, 1)), rng.standard_normal((1, n))
    sys = gramian.StateSpace(a, b, c)
    well_scaled = gramian.StateSpace(d, m @ b, c @ np.linalg.inv(m))  # same G, evaluated accurately
    red = gramian.unstable_bt(sys, 6)
    assert red.info["n_unstable"] == 4
    assert red.info["decoupling_cond"] < 1e3
    up = red.info["unstable_poles"] / scale
    assert np.sort(np.abs(up.imag)) == pytest.approx([0, 0, 3, 3], abs=1e-6)
    assert np.abs(up.real).max() < 1e-6
    np.testing.assert_allclose(red.Ti @ a @ red.T, red.sys.A, atol=1e-10 * np.abs(red.sys.A).max())
    w = np.linspace(0.1, 10, 200) * scale
    w = w[np.abs(w - 3 * scale) > 0.05 * scale]
    err = np.abs(well_scaled.freqresp(w) - red.sys.freqresp(w)).max()
    assert err <= red.error_bound * (1 + 1e-6)
    # Same reduction as from the well-scaled realization.
    assert red.hsv == pytest.approx(gramian.unstable_bt(well_scaled, 6).hsv, rel=1e-6)


@pytest.mark.slycot
@pytest.mark.parametrize("discrete", [False, True])
def test_against_slycot_ab09md(discrete):
    """SLICOT AB09MD: square-root BT of the α-stable part, unstable part kept."""
    slycot = pytest.importorskip("slycot")
    rng = np.random.default_rng(31)
    stable = _random_poles(rng, 4, 3, discrete=discrete, stable=True)
    unstable = _random_poles(rng, 1, 1, discrete=discrete, stable=False)
    sys = _system(rng, stable, unstable, m=2, p=2, discrete=discrete)
    order = 3 + 4
    nr, ar, br, cr, ns, hsv = slycot.ab09md(
        "D" if discrete else "C", "B", "N", sys.n, sys.m, sys.p, sys.A, sys.B, sys.C,
        alpha=1.0 if discrete else 0.0, nr=order, tol=0.0,
    )
    red = gramian.unstable_bt(sys, order)
    assert (nr, ns) == (order, sys.n - 3)
    np.testing.assert_allclose(red.hsv, hsv[:ns], rtol=1e-9)
    ref = gramian.StateSpace(ar[:nr, :nr], br[:nr], cr[:, :nr], sys.D, dt=sys.dt)
    pts = _points(sys, np.linspace(0.0, 3.0, 41))
    np.testing.assert_allclose(red.sys(pts), ref(pts), rtol=1e-8, atol=1e-10 * np.abs(ref(pts)).max())


def test_unknown_method_names_the_available_ones():
    g = gramian.StateSpace(np.diag([1.0, -1.0, -2.0]), np.ones((3, 1)), np.ones((1, 3)))
    with pytest.raises(ValueError, match="'bt', 'balfree', 'spa' or 'hna', got 'optimal'"):
        gramian.unstable_bt(g, 2, method="optimal")


def test_stable_part_equilibrated_in_schur_coordinates():
    """Campaign case (10⁴ run): a defective discrete system, B ~ 1e32, C ~ 1e-75.
    The first equilibration balances B against C; equilibrating the stable part again,
    in its triangular Schur coordinates, with the diagonal excluded from the norms
    spread the states over 1e28 and pushed the coupling entries below the rounding
    of the diagonal: order 2 came back with a grid error of 0.14 σ₁ against a bound
    of 1.4e-16 σ₁. With the diagonal counted (JLL) the spread is 2^4."""
    from strategies import build_case, grid_error

    c = build_case(seed=3, n=3, m=4, p=2, kind="defective", discrete=True,
                   structure="unobservable", with_d=True, spread=1.191, exp_b=32, exp_c=-75,
                   time_exp=32)
    g = (c.A, c.B, c.C, c.D)
    for method in ("bt", "balfree", "spa", "hna"):
        red = gramian.unstable_bt(c.given, 2, method=method)
        r = red.sys
        err = grid_error(g, (r.A, r.B, r.C, r.D), c.dt)
        assert err <= red.error_bound + 1e-12 * red.hsv[0], (method, err / red.hsv[0])
