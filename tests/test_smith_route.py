"""The discrete-time Gramian route of the balanced-truncation family (issue 14):
``solver='auto'`` tries the certified squared Smith iteration for n ≥
``SMITH_MIN_ORDER`` and falls back to the Schur path; ``solver='sign'`` forces
it (the level-3 iteration: sign function in continuous time, Smith in discrete
time).

References: the Schur path (one real Schur form + Hammarling's Stein solver, an
independent algorithm), SLICOT ``AB09AD`` with ``DICO = 'D'`` (slycot) for the
Hankel singular values, and transfer functions evaluated with numpy on dense
grids of the unit circle.
"""

from __future__ import annotations

import numpy as np
import pytest

import gramian
from gramian.exceptions import ConvergenceError, UnstableSystemError
from gramian.reduction import SMITH_MIN_ORDER

from conftest import stable_matrix

N = max(SMITH_MIN_ORDER, 260) + 20  # a size at which 'auto' tries the Smith iteration


def tustin(rng, n, ports):
    """Bilinear transform ``(I + A/2)(I − A/2)⁻¹`` of a random stable continuous
    ``A`` (spectral radius < 1, Gramians of low numerical rank) with `ports`
    random inputs and outputs, as ``benches/bench_smith.py``."""
    ac = stable_matrix(rng, n)
    eye = np.eye(n)
    a = np.linalg.solve((eye - ac / 2).T, (eye + ac / 2).T).T
    return (gramian.StateSpace(a, rng.standard_normal((n, ports)), rng.standard_normal((ports, n)),
                               np.zeros((ports, ports)), dt=1.0))


def unit_circle_response(s, theta):
    """``C (zI − A)⁻¹ B + D`` at ``z = e^{jθ}``, numpy only (eigendecomposition,
    checked against a direct solve at a few points): shape (len(θ), p, m)."""
    z = np.exp(1j * np.asarray(theta))
    lam, v = np.linalg.eig(s.A)
    cv, vb = s.C @ v, np.linalg.solve(v, s.B)
    out = np.einsum("ik,wk,kj->wij", cv, 1.0 / (z[:, None] - lam[None, :]), vb) + s.D
    n = s.A.shape[0]
    for k in range(0, len(z), max(1, len(z) // 3)):
        direct = s.C @ np.linalg.solve(z[k] * np.eye(n) - s.A, s.B) + s.D
        assert np.allclose(out[k], direct, rtol=1e-8, atol=1e-10 * np.abs(direct).max())
    return out


def ab09ad_hsv_d(s):
    slycot = pytest.importorskip("slycot")
    n, m, p = s.A.shape[0], s.B.shape[1], s.C.shape[0]
    *_, hsv = slycot.ab09ad("D", "B", "N", n, m, p, s.A.copy(), s.B.copy(), s.C.copy(),
                            nr=1, tol=0.0)
    return np.asarray(hsv)


def gap(ours, ref):
    """Largest relative difference over the reference values ≥ 1e-10·σ₁."""
    keep = ref >= 1e-10 * ref[0]
    k = int(keep.sum())
    return float(np.max(np.abs(ours[:k] - ref[:k]) / ref[:k]))


def test_auto_takes_the_smith_route_and_agrees_with_schur_and_ab09ad():
    rng = np.random.default_rng(1)
    sys = tustin(rng, N, 1)
    smith = gramian.balanced_truncation(sys, 10)
    schur = gramian.balanced_truncation(sys, 10, solver="schur")
    info = smith.info
    assert info["gramian_method"] == "smith" and info["gramian_fallback"] is None
    assert 1 <= info["smith_iterations"] <= 40
    assert max(info["smith_residuals"].values()) <= 1e-11
    assert "sign_iterations" not in info and info["hsv_floor"] > 0
    assert schur.info["gramian_method"] == "schur" and "smith_iterations" not in schur.info
    ref = ab09ad_hsv_d(sys)
    assert gap(smith.hsv, schur.hsv) <= 1e-8
    assert gap(smith.hsv, ref) <= 1e-8 and gap(schur.hsv, ref) <= 1e-8
    # Values the compression dropped are reported as 0 and lie below hsv_floor.
    zero = smith.hsv == 0
    assert zero.any() and np.all(schur.hsv[zero] <= info["hsv_floor"] + 1e-12 * ref[0])
    assert smith.hsv.size == N
    # Reduced models agree on the unit circle, and the error bound holds on a dense grid.
    theta = np.linspace(0, np.pi, 4001)
    g = unit_circle_response(sys, theta)
    gs, gz = unit_circle_response(smith.sys, theta), unit_circle_response(schur.sys, theta)
    scale = np.abs(g).max()
    assert np.abs(gs - gz).max() <= 1e-7 * scale
    err = np.abs(g - gs)[:, 0, 0].max()
    assert err <= smith.error_bound * (1 + 1e-6)
    assert err >= 0.2 * smith.hsv[10]  # the bound is not vacuous: the error is ≥ σ_{r+1}


def test_rank_above_n_over_4_is_accepted_below_the_floor():
    # Four ports at n = 400: factor ranks ≈ 105, above n/4 = 100 (refused before,
    # after the work was done) and below the floor min(n/3, 128) = 128.
    rng = np.random.default_rng(4)
    n = 400
    sys = tustin(rng, n, 4)
    red = gramian.balanced_truncation(sys, 10)
    assert red.info["gramian_method"] == "smith", red.info["gramian_fallback"]
    _, _, info = gramian._core.gramian_factors_smith(sys.A, sys.B, sys.C, compression=1e-6,
                                                     max_rank_ratio=1.0)
    assert n / 4 < max(info["max_rank_c"], info["max_rank_o"]) <= 128
    ref = ab09ad_hsv_d(sys)
    assert gap(red.hsv, ref) <= 1e-8


@pytest.mark.parametrize("f", [gramian.schur_bt, gramian.singular_perturbation, gramian.hsv])
def test_other_methods_take_the_smith_route(f):
    rng = np.random.default_rng(2)
    sys = tustin(rng, N, 1)
    if f is gramian.hsv:
        ours, ref = f(sys), f(sys, solver="schur")
        assert gap(ours, ref) <= 1e-8
        return
    red, ref = f(sys, 8), f(sys, 8, solver="schur")
    assert red.info["gramian_method"] == "smith" and ref.info["gramian_method"] == "schur"
    theta = np.linspace(0, np.pi, 2001)
    g = unit_circle_response(sys, theta)
    gr, gz = unit_circle_response(red.sys, theta), unit_circle_response(ref.sys, theta)
    assert np.abs(gr - gz).max() <= 1e-7 * np.abs(g).max()
    assert np.abs(g - gr).max() <= red.error_bound * (1 + 1e-6)


def disk(rng, n, ports, radius):
    a = rng.standard_normal((n, n))
    a *= radius / np.max(np.abs(np.linalg.eigvals(a)))
    return gramian.StateSpace(a, rng.standard_normal((n, ports)), rng.standard_normal((ports, n)),
                              np.zeros((ports, ports)), dt=1.0)


@pytest.mark.parametrize("radius", [0.9, 0.9999])
def test_high_rank_gramians_fall_back_at_the_rank_limit(radius):
    rng = np.random.default_rng(3)
    sys = disk(rng, N, 4, radius)
    red = gramian.balanced_truncation(sys, 5)
    assert red.info["gramian_method"] == "schur"
    assert "rank" in red.info["gramian_fallback"]
    assert "smith_iterations" in red.info  # it ran, and was refused
    assert gap(red.hsv, ab09ad_hsv_d(sys)) <= 1e-8
    with pytest.raises(ConvergenceError, match="rank"):
        gramian.balanced_truncation(sys, 5, solver="sign")


def with_mode(base, radius):
    """`base` with its first state replaced by a decoupled mode at `radius`
    (seen by B and C)."""
    a = base.A.copy()
    a[0, :] = 0.0
    a[:, 0] = 0.0
    a[0, 0] = radius
    return gramian.StateSpace(a, base.B, base.C, base.D, dt=1.0)


def test_nearly_unstable_mode_is_refused():
    """A decoupled mode at ρ = 1 − 1e-12: the powers of A never prove the margin;
    forced 'sign' raises, 'auto' reports the reason and uses the Schur path (or
    the Schur path raises its own error on this ill-conditioned equation)."""
    rng = np.random.default_rng(4)
    sys = with_mode(tustin(rng, N, 1), 1 - 1e-12)
    with pytest.raises(UnstableSystemError, match="unit circle"):
        gramian.hsv(sys, solver="sign")
    try:
        red = gramian.balanced_truncation(sys, 5)
    except np.linalg.LinAlgError as exc:  # the Schur path refusing it is also acceptable
        assert "Smith" not in str(exc)
        return
    assert red.info["gramian_method"] == "schur"
    assert "unit circle" in red.info["gramian_fallback"]


def test_unstable_system_is_reported():
    rng = np.random.default_rng(5)
    sys = with_mode(tustin(rng, N, 1), 1.05)
    with pytest.raises(UnstableSystemError):
        gramian.balanced_truncation(sys, 5, solver="sign")
    with pytest.raises(UnstableSystemError):
        gramian.balanced_truncation(sys, 5)


def test_auto_below_the_threshold_stays_schur():
    rng = np.random.default_rng(6)
    sys = tustin(rng, SMITH_MIN_ORDER - 20, 1)
    red = gramian.balanced_truncation(sys, 5)
    assert red.info["gramian_method"] == "schur" and red.info["gramian_fallback"] is None
    assert "smith_iterations" not in red.info
    forced = gramian.balanced_truncation(sys, 5, solver="sign")
    assert forced.info["gramian_method"] == "smith"
    assert gap(forced.hsv, ab09ad_hsv_d(sys)) <= 1e-8
