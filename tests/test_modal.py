"""Modal truncation (issue 11): kept poles, dominance ordering, split, DC matching.

References are independent of the core: numpy's ``eig`` (residues ``(C v)(w B)``
with ``W = V⁻¹``), ``numpy.linalg.solve`` for DC gains and transfer functions.
"""

import numpy as np
import pytest

import gramian
from gramian.exceptions import LinAlgWarning
from gramian.examples import flexible_structure


def _system(real, pairs, m=2, p=2, seed=0, dt=None):
    """A random system with poles `real` and `σ ± iω` for `(σ, ω)` in `pairs`."""
    rng = np.random.default_rng(seed)
    n = len(real) + 2 * len(pairs)
    j = np.zeros((n, n))
    for i, lam in enumerate(real):
        j[i, i] = lam
    for k, (s, w) in enumerate(pairs):
        i = len(real) + 2 * k
        j[i:i + 2, i:i + 2] = [[s, w], [-w, s]]
    v = rng.standard_normal((n, n))
    a = v @ j @ np.linalg.inv(v)
    return gramian.StateSpace(a, rng.standard_normal((n, m)), rng.standard_normal((p, n)),
                              rng.standard_normal((p, m)), dt=dt)


def _tf(a, b, c, d, s):
    n = a.shape[0]
    return np.array([c @ np.linalg.solve(x * np.eye(n) - a, b) + d for x in s])


def _modes(sys):
    """Poles and residues from numpy's eigendecomposition."""
    lam, v = np.linalg.eig(sys.A)
    w = np.linalg.inv(v)
    res = [np.outer(sys.C @ v[:, i], w[i] @ sys.B) for i in range(sys.n)]
    return lam, res


def _match(x, y):
    """Max distance from each of `x` to the nearest unused entry of `y` (same length)."""
    y = list(y)
    worst = 0.0
    for z in x:
        k = int(np.argmin([abs(z - u) for u in y]))
        worst = max(worst, abs(z - y.pop(k)))
    return worst


def test_slowest_keeps_exact_poles():
    sys = _system([-0.3, -2.0, -7.0, -20.0], [(-0.1, 0.5), (-0.5, 3.0), (-1.0, 12.0)])
    lam = np.linalg.eigvals(sys.A)
    for r in (1, 3, 4, 6, 7):
        red = gramian.modal_truncation(sys, r, select="slowest")
        expect = lam[np.argsort(np.abs(lam), kind="stable")][:r]
        got = np.linalg.eigvals(red.sys.A)
        assert red.order == r and got.size == r
        assert _match(got, expect) < 1e-10 * np.max(np.abs(lam))
        assert _match(red.info["kept_poles"], expect) < 1e-10 * np.max(np.abs(lam))
        # Ti A T = A_r, Ti T = I, and T spans an invariant subspace (A T = T A_r).
        a = sys.A
        scale = np.linalg.norm(a) * np.linalg.norm(red.T) * np.linalg.norm(red.Ti)
        assert np.linalg.norm(red.Ti @ a @ red.T - red.sys.A) < 1e-13 * scale
        assert np.linalg.norm(red.Ti @ red.T - np.eye(r)) < 1e-12
        assert np.linalg.norm(a @ red.T - red.T @ red.sys.A) < 1e-13 * scale
        assert np.linalg.norm(red.Ti @ a - red.sys.A @ red.Ti) < 1e-13 * scale


@pytest.mark.parametrize("order", [6, 10, 20])
def test_dominance_matches_numpy_residues_on_flexible_structure(order):
    """MATLAB-style dominant modal truncation: rank the modes by ‖R_i‖ / |Re λ_i|."""
    sys = flexible_structure(modes=40, damping=0.01, seed=3)
    lam, res = _modes(sys)
    mu = np.array([np.linalg.norm(r, 2) for r in res]) / np.abs(lam.real)
    red = gramian.modal_truncation(sys, order)
    # Measures per pole agree with numpy's.
    poles, measures = red.info["poles"], red.info["measures"]
    for z, m in zip(poles, measures):
        k = int(np.argmin(np.abs(lam - z)))
        assert abs(m - mu[k]) <= 1e-8 * mu[k]
    # The kept poles are numpy's `order` most dominant ones (pairs share a value).
    expect = lam[np.argsort(-mu, kind="stable")][:order]
    assert _match(np.linalg.eigvals(red.sys.A), expect) < 1e-10
    # The reduced transfer function is D + Σ_kept R_i / (s − λ_i).
    s = 1j * np.geomspace(0.5, 200, 300)
    kept = [k for k in range(sys.n) if np.min(np.abs(expect - lam[k])) < 1e-9]
    assert len(kept) == order
    ref = np.array([sys.D + sum(res[k] / (x - lam[k]) for k in kept) for x in s])
    got = _tf(red.sys.A, red.sys.B, red.sys.C, red.sys.D, s)
    assert np.max(np.abs(got - ref)) < 1e-9 * np.max(np.abs(ref))
    assert red.info["decoupling_cond"] < 10 and red.info["modal_coupling"] < 10
    assert red.error_bound is None and red.hsv is None


def test_sum_of_kept_modal_terms_and_state_transformation_invariance():
    sys = _system([-1.0, -4.0, 0.5], [(-0.2, 2.0), (0.1, 5.0)], m=2, p=3, seed=4)
    lam, res = _modes(sys)
    mask = np.array([abs(z.imag) > 0 or z.real > 0 for z in sys.poles()])
    red = gramian.modal_truncation(sys, select=mask)  # unstable poles allowed
    kept = [k for k in range(sys.n) if np.min(np.abs(sys.poles()[mask] - lam[k])) < 1e-9]
    s = 1j * np.linspace(0.1, 10, 60) + 0.05
    ref = np.array([sys.D + sum(res[k] / (x - lam[k]) for k in kept) for x in s])
    got = _tf(red.sys.A, red.sys.B, red.sys.C, red.sys.D, s)
    assert np.max(np.abs(got - ref)) < 1e-10 * np.max(np.abs(ref))
    # A state transformation x = S x̃ leaves the reduced transfer function unchanged.
    rng = np.random.default_rng(9)
    tr = rng.standard_normal((sys.n, sys.n)) + 3 * np.eye(sys.n)
    tri = np.linalg.inv(tr)
    other = gramian.StateSpace(tri @ sys.A @ tr, tri @ sys.B, sys.C @ tr, sys.D)
    for select in ("dominance", "slowest"):
        r1 = gramian.modal_truncation(sys, 4, select=select)
        r2 = gramian.modal_truncation(other, 4, select=select)
        g1 = _tf(r1.sys.A, r1.sys.B, r1.sys.C, r1.sys.D, s)
        g2 = _tf(r2.sys.A, r2.sys.B, r2.sys.C, r2.sys.D, s)
        assert np.max(np.abs(g1 - g2)) < 1e-9 * np.max(np.abs(g1))


def test_match_dc_reproduces_the_dc_gain_continuous_and_discrete():
    sys = _system([-0.5, -3.0, -8.0], [(-0.4, 1.5), (-2.0, 6.0)], seed=5)
    red = gramian.modal_truncation(sys, 3, select="slowest", match_dc=True)
    n = sys.n
    g0 = sys.D - sys.C @ np.linalg.solve(sys.A, sys.B)
    r = red.sys
    gr0 = r.D - r.C @ np.linalg.solve(r.A, r.B)
    assert np.max(np.abs(gr0 - g0)) < 1e-12 * np.max(np.abs(g0))
    plain = gramian.modal_truncation(sys, 3, select="slowest")
    assert np.max(np.abs(plain.sys.D - sys.D)) == 0
    # Discrete time: G(1) = D + C (I − A)⁻¹ B.
    dsys = _system([0.9, 0.5, -0.3], [(0.6, 0.3), (0.1, 0.8)], seed=6, dt=0.1)
    red = gramian.modal_truncation(dsys, 3, select="slowest", match_dc=True)
    g1 = dsys.D + dsys.C @ np.linalg.solve(np.eye(n) - dsys.A, dsys.B)
    r = red.sys
    gr1 = r.D + r.C @ np.linalg.solve(np.eye(3) - r.A, r.B)
    assert np.max(np.abs(gr1 - g1)) < 1e-12 * np.max(np.abs(g1))
    assert red.sys.dt == 0.1
    # Discrete dominance uses the distance to the unit circle.
    lam, res = _modes(dsys)
    mu = np.array([np.linalg.norm(x, 2) for x in res]) / np.abs(1 - np.abs(lam))
    full = gramian.modal_truncation(dsys, dsys.n)
    for z, m in zip(full.info["poles"], full.info["measures"]):
        k = int(np.argmin(np.abs(lam - z)))
        assert abs(m - mu[k]) <= 1e-8 * mu[k]


def test_band_selection_uses_natural_frequency():
    sys = _system([-0.5, -30.0], [(-0.1, 2.0), (-0.3, 8.0), (-1.0, 40.0)], seed=7)
    red = gramian.modal_truncation(sys, select=(1.0, 10.0))
    lam = np.linalg.eigvals(sys.A)
    expect = lam[(np.abs(lam) >= 1.0) & (np.abs(lam) <= 10.0)]
    assert red.order == 4
    assert _match(np.linalg.eigvals(red.sys.A), expect) < 1e-10
    # Discrete time: |ln λ| / dt in rad/s.
    dt = 0.01
    dsys = gramian.StateSpace(*_cont_to_disc(sys, dt), dt=dt)
    dred = gramian.modal_truncation(dsys, select=(1.0, 10.0))
    assert dred.order == 4


def _cont_to_disc(sys, dt):
    from scipy.linalg import expm

    return expm(sys.A * dt), sys.B * dt, sys.C, sys.D


def test_nearly_defective_warns_and_stays_finite():
    # A Jordan block at −1 behind a random similarity: rounding splits it by ~1e-7,
    # its two modes have huge residues of opposite sign.
    rng = np.random.default_rng(11)
    j = np.diag([-1.0, -1.0, -5.0, -10.0, -20.0])
    j[0, 1] = 1.0
    v = rng.standard_normal((5, 5))
    a = v @ j @ np.linalg.inv(v)
    b, c = rng.standard_normal((5, 1)), rng.standard_normal((1, 5))
    sys = gramian.StateSpace(a, b, c)
    with pytest.warns(LinAlgWarning, match="ill-conditioned modal decomposition"):
        red = gramian.modal_truncation(sys, 2)
    assert red.info["modal_coupling"] > 1e6 and red.info["warnings"]
    # The Jordan pair (infinite-looking dominance) is kept whole: the reduced model is
    # exactly the Jordan part, so G − G_r is the sum of the three discarded modes.
    assert np.all(np.isfinite(red.sys.A)) and np.all(np.isfinite(red.sys.B))
    assert np.max(np.abs(np.linalg.eigvals(red.sys.A) + 1)) < 1e-6
    lam, res = _modes(sys)
    far = [k for k in range(5) if abs(lam[k] + 1) > 0.5]
    s = 1j * np.geomspace(0.01, 100, 50)
    diff = _tf(a, b, c, sys.D, s) - _tf(red.sys.A, red.sys.B, red.sys.C, red.sys.D, s)
    ref = np.array([sum(res[k] / (x - lam[k]) for k in far) for x in s])
    assert np.max(np.abs(diff - ref)) < 1e-6 * np.max(np.abs(ref))
    # Splitting the pair is ill-conditioned too: warned, not silent.
    mask = np.zeros(5, dtype=bool)
    mask[np.argmin(np.abs(sys.poles() + 1))] = True
    mask[np.abs(sys.poles() + 5) < 1e-6] = True
    if np.all(np.abs(sys.poles().imag) == 0):
        with pytest.warns(LinAlgWarning, match="ill-conditioned modal split"):
            gramian.modal_truncation(sys, select=mask)


def test_exactly_repeated_pole_dominance_is_an_error():
    a = np.array([[-1.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -3.0]])
    sys = gramian.StateSpace(a, np.ones((3, 1)), np.ones((1, 3)))
    with pytest.raises(np.linalg.LinAlgError, match="numerically equal poles"):
        gramian.modal_truncation(sys, 2)
    # 'slowest' keeps the Jordan block whole and works.
    red = gramian.modal_truncation(sys, 2, select="slowest")
    assert np.allclose(np.linalg.eigvals(red.sys.A), [-1, -1])


def test_boundary_modes_have_infinite_dominance():
    rng = np.random.default_rng(12)
    sys = gramian.StateSpace(np.diag([0.0, -2.0, -5.0]), rng.standard_normal((3, 1)),
                             rng.standard_normal((1, 3)))
    red = gramian.modal_truncation(sys, 1)
    assert np.isinf(np.max(red.info["measures"]))
    assert red.sys.A[0, 0] == 0.0
    # Discarding the integrator with match_dc: its DC gain is infinite.
    with pytest.raises(ValueError, match="match_dc"):
        gramian.modal_truncation(sys, select=sys.poles() != 0, match_dc=True)


def test_bad_input():
    sys = _system([-1.0], [(-0.1, 2.0)], m=1, p=1, seed=13)
    # The lightly damped pair dominates: order 1 would split it.
    with pytest.raises(ValueError, match="split the complex pair"):
        gramian.modal_truncation(sys, 1)
    poles = sys.poles()
    half = np.abs(poles.imag) > 0
    half[np.argmax(poles.imag < 0)] = False
    with pytest.raises(ValueError, match="both members"):
        gramian.modal_truncation(sys, select=half)
    with pytest.raises(ValueError, match="one entry per pole"):
        gramian.modal_truncation(sys, select=np.array([True, False]))
    for band in [(3.0, 1.0), (2.0, 2.0), (-1.0, 3.0), (np.nan, 3.0)]:
        with pytest.raises(ValueError):
            gramian.modal_truncation(sys, select=band)
    with pytest.raises(ValueError, match="no pole"):
        gramian.modal_truncation(sys, select=(10.0, 20.0))
    with pytest.raises(ValueError, match="order"):
        gramian.modal_truncation(sys, select="slowest")
    with pytest.raises(ValueError, match="keeps 2 states"):
        gramian.modal_truncation(sys, 1, select=(1.5, 3.0))
    for order in (-1, 4, 1.5, True):
        with pytest.raises(ValueError):
            gramian.modal_truncation(sys, order)
    with pytest.raises(ValueError, match="select"):
        gramian.modal_truncation(sys, 1, select="fastest")
    with pytest.raises(ValueError):
        gramian.modal_truncation((np.array([[np.nan]]), np.ones((1, 1)), np.ones((1, 1))), 1)


def test_cli_modal(tmp_path, capsys):
    from gramian.cli import main

    assert main(["reduce", "example:flexible", "--method", "modal", "--order", "4"]) == 0
    assert "modal_truncation/dominance: order 4" in capsys.readouterr().out
    assert main(["reduce", "example:flexible", "--method", "modal", "--tol", "0.1"]) == 2
