"""Frequency- and time-limited balanced truncation (issue 11).

References are independent of the core: the limited Gramians are checked
against scipy's ``logm`` / ``expm`` formulas and ``solve_continuous_lyapunov``
(and a quadrature of the defining integral), the in-band errors on a dense numpy
frequency grid, the (0, ∞) limits against plain balanced truncation.
"""

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg as sla

import gramian
from gramian import _core
from gramian.exceptions import UnstableSystemError


def _rotated(a, b, c, seed):
    """The same system in a random orthogonal basis (dense A)."""
    q, _ = np.linalg.qr(np.random.default_rng(seed).standard_normal((a.shape[0],) * 2))
    return q.T @ a @ q, q.T @ b, c @ q


def _modes(specs, seed=0):
    """Block-diagonal sum of second-order modes k ω² / (s² + 2ζω s + ω²), rotated."""
    blocks, bs, cs = [], [], []
    for k, w, z in specs:
        blocks.append(np.array([[0.0, 1.0], [-w * w, -2 * z * w]]))
        bs.append(np.array([[0.0], [1.0]]))
        cs.append(np.array([[k * w * w, 0.0]]))
    a = sla.block_diag(*blocks)
    return _rotated(a, np.vstack(bs), np.hstack(cs), seed)


def _random_stable(n, m, p, seed):
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((n, n))
    a -= (np.max(np.linalg.eigvals(a).real) + 0.5) * np.eye(n)
    return a, rng.standard_normal((n, m)), rng.standard_normal((p, n))


def _s_ref(a, w):
    """S(ω) = (i/2π) logm((A + iωI)(A − iωI)⁻¹) by scipy (0 for ω = 0, I/2 for ∞)."""
    n = a.shape[0]
    if w == 0:
        return np.zeros((n, n))
    if np.isinf(w):
        return 0.5 * np.eye(n)
    cay = (a + 1j * w * np.eye(n)) @ np.linalg.inv(a - 1j * w * np.eye(n))
    return (1j / (2 * np.pi) * sla.logm(cay)).real


def _rel_residual(a, x, rhs):
    """‖A X + X Aᵀ + RHS‖_F / (2‖A‖_F‖X‖_F + ‖RHS‖_F)."""
    r = a @ x + x @ a.T + rhs
    return np.linalg.norm(r) / (2 * np.linalg.norm(a) * np.linalg.norm(x) + np.linalg.norm(rhs))


SYSTEMS = {
    "random": _random_stable(12, 2, 3, 1),
    "modes": _modes([(1.0, 1.0, 0.02), (0.3, 7.0, 0.05), (0.1, 40.0, 0.01)], seed=3),
    # Two identical subsystems: every eigenvalue is double (the clustered path).
    "repeated": _rotated(*(lambda a, b, c: (sla.block_diag(a, a), np.vstack([b, 0.5 * b]),
                                            np.hstack([c, c])))(*_random_stable(4, 1, 1, 5)),
                         seed=9),
}


@pytest.mark.parametrize("name", sorted(SYSTEMS))
@pytest.mark.parametrize("band", [(0.0, 2.0), (0.5, 9.0), (3.0, np.inf)])
def test_frequency_gramians_solve_their_lyapunov_equations(name, band):
    a, b, c = SYSTEMS[name]
    p, q = _core.limited_gramians(a, b, c, "frequency", *band)
    s = _s_ref(a, band[1]) - _s_ref(a, band[0])
    bb, cc = b @ b.T, c.T @ c
    assert _rel_residual(a, p, s @ bb + bb @ s.T) < 1e-12
    assert _rel_residual(a.T, q, s.T @ cc + cc @ s) < 1e-12
    # And the Gramians themselves against scipy's S P + P Sᵀ.
    p0 = sla.solve_continuous_lyapunov(a, -bb)
    q0 = sla.solve_continuous_lyapunov(a.T, -cc)
    np.testing.assert_allclose(p, s @ p0 + p0 @ s.T, atol=1e-10 * np.linalg.norm(p0))
    np.testing.assert_allclose(q, s.T @ q0 + q0 @ s, atol=1e-10 * np.linalg.norm(q0))


def test_frequency_gramian_equals_the_defining_integral():
    # P_Ω = (1/π) ∫_{w1}^{w2} Re[(iν − A)⁻¹ B Bᵀ (iν − A)⁻ᴴ] dν, by adaptive quadrature.
    a, b, c = SYSTEMS["random"]
    n = a.shape[0]
    w1, w2 = 0.5, 4.0

    def integrand(v):
        h = np.linalg.solve(1j * v * np.eye(n) - a, b)
        return (h @ h.conj().T).real / np.pi

    ref, _ = scipy.integrate.quad_vec(integrand, w1, w2, epsabs=1e-13, epsrel=1e-12)
    p, _ = _core.limited_gramians(a, b, c, "frequency", w1, w2)
    np.testing.assert_allclose(p, ref, atol=1e-9 * np.linalg.norm(ref))


@pytest.mark.parametrize("name", sorted(SYSTEMS))
@pytest.mark.parametrize("interval", [(0.0, 0.7), (0.3, 2.0), (1.0, np.inf)])
def test_time_gramians_solve_their_lyapunov_equations(name, interval):
    a, b, c = SYSTEMS[name]
    t0, t1 = interval
    p, q = _core.limited_gramians(a, b, c, "time", t0, t1)
    e0 = sla.expm(a * t0)
    e1 = np.zeros_like(a) if np.isinf(t1) else sla.expm(a * t1)
    bb, cc = b @ b.T, c.T @ c
    assert _rel_residual(a, p, e0 @ bb @ e0.T - e1 @ bb @ e1.T) < 1e-12
    assert _rel_residual(a.T, q, e0.T @ cc @ e0 - e1.T @ cc @ e1) < 1e-12
    p0 = sla.solve_continuous_lyapunov(a, -bb)
    np.testing.assert_allclose(p, e0 @ p0 @ e0.T - e1 @ p0 @ e1.T,
                               atol=1e-10 * np.linalg.norm(p0))


@pytest.mark.parametrize("keyword", ["frequency_band", "time_interval"])
@pytest.mark.parametrize("name", ["random", "modes"])
def test_the_full_range_is_plain_balanced_truncation(keyword, name):
    a, b, c = SYSTEMS[name]
    sys = gramian.StateSpace(a, b, c)
    plain = gramian.balanced_truncation(sys, 4)
    lim = gramian.balanced_truncation(sys, 4, **{keyword: (0, np.inf)})
    np.testing.assert_allclose(lim.hsv, plain.hsv, rtol=0, atol=1e-11 * plain.hsv[0])
    w = np.geomspace(1e-2, 1e3, 300)
    g1, g2 = plain.sys.freqresp(w), lim.sys.freqresp(w)
    assert np.max(np.abs(g1 - g2)) <= 1e-9 * np.max(np.abs(g1))
    assert lim.error_bound is None
    assert lim.info["limited_gramians"] == keyword.split("_")[0]


def _band_error_numpy(sys, red, w):
    """max_ω σ_max(G − G_r) on the grid w, by numpy only."""
    def resp(s):
        n = s.A.shape[0]
        return np.array([s.C @ np.linalg.solve(1j * x * np.eye(n) - s.A, s.B) + s.D for x in w])
    diff = resp(sys) - resp(red)
    return float(np.max(np.linalg.svd(diff, compute_uv=False)[:, 0]))


def test_two_band_system_in_band_error_beats_plain_bt():
    # A strong resonance at 1 rad/s and a weak one at 100 rad/s (and a middle one);
    # the band (50, 200) holds only the weak one.
    a, b, c = _modes([(1.0, 1.0, 0.01), (0.2, 10.0, 0.02), (0.05, 100.0, 0.01)], seed=4)
    sys = gramian.StateSpace(a, b, c)
    band = (50.0, 200.0)
    w = np.unique(np.concatenate([np.linspace(*band, 4000), [99.99, 100.0]]))
    plain = gramian.balanced_truncation(sys, 2)
    lim = gramian.balanced_truncation(sys, 2, frequency_band=band)
    e_plain = _band_error_numpy(sys, plain.sys, w)
    e_lim = _band_error_numpy(sys, lim.sys, w)
    assert e_lim < 1e-2 * e_plain, (e_lim, e_plain)
    # The reported in-band error is the grid maximum of the same quantity.
    assert abs(lim.info["band_error"] - e_lim) <= 0.05 * e_lim + 1e-12
    # The kept poles are the in-band resonance.
    assert np.allclose(np.sort(np.abs(np.linalg.eigvals(lim.sys.A))), [100.0, 100.0], rtol=1e-2)


def test_time_limited_reduction_reports_the_interval_error():
    a, b, c = SYSTEMS["modes"]
    sys = gramian.StateSpace(a, b, c)
    red = gramian.balanced_truncation(sys, 4, time_interval=(0.0, 3.0))
    assert red.info["limited_gramians"] == "time"
    # Independent check of the reported impulse-response error at a few times.
    for t in (0.0, 1.3, 3.0):
        h = c @ sla.expm(a * t) @ b
        hr = red.sys.C @ sla.expm(red.sys.A * t) @ red.sys.B
        assert np.linalg.norm(h - hr, 2) <= red.info["interval_error"] * (1 + 1e-6) + 1e-12
    np.testing.assert_allclose(red.Ti @ a @ red.T, red.sys.A, atol=1e-10 * np.linalg.norm(a))


@pytest.mark.parametrize("kwargs", [
    {"frequency_band": (2.0, 1.0)},
    {"frequency_band": (1.0, 1.0)},
    {"frequency_band": (-1.0, 1.0)},
    {"frequency_band": (0.0, np.nan)},
    {"frequency_band": (1.0,)},
    {"time_interval": (3.0, 1.0)},
    {"time_interval": (np.inf, np.inf)},
    {"frequency_band": (0, 1), "time_interval": (0, 1)},
])
def test_bad_ranges_are_value_errors(kwargs):
    a, b, c = SYSTEMS["random"]
    with pytest.raises(ValueError):
        gramian.balanced_truncation((a, b, c), 3, **kwargs)


def test_other_bad_inputs():
    a, b, c = SYSTEMS["random"]
    with pytest.raises(ValueError, match="tol"):
        gramian.balanced_truncation((a, b, c), tol=1e-3, frequency_band=(0, 1))
    with pytest.raises(ValueError, match="continuous-time"):
        gramian.balanced_truncation(gramian.StateSpace(0.5 * np.eye(2), np.ones((2, 1)),
                                                       np.ones((1, 2)), dt=1.0),
                                    1, frequency_band=(0, 1))
    unstable = a + (1.0 - np.max(np.linalg.eigvals(a).real)) * np.eye(a.shape[0])
    with pytest.raises(UnstableSystemError, match="unstable_bt"):
        gramian.balanced_truncation((unstable, b, c), 3, time_interval=(0, 1))
    with pytest.raises(ValueError, match="order"):
        gramian.balanced_truncation((a, b, c), 99, frequency_band=(0, 1))
