"""H2 and H∞ norms against python-control/slycot and analytic values."""

import numpy as np
import pytest

import gramian
from gramian import StateSpace, examples

from conftest import random_matrix, schur_stable_matrix, stable_matrix


def test_first_order_analytic():
    # G(s) = 2/(s + 3): ‖G‖∞ = 2/3 at ω = 0, ‖G‖₂ = 2/sqrt(6)
    g = StateSpace([[-3.0]], [[1.0]], [[2.0]])
    norm, peak = gramian.hinf_norm(g)
    assert norm == pytest.approx(2 / 3, rel=1e-10) and peak == pytest.approx(0.0, abs=1e-6)
    assert gramian.h2_norm(g) == pytest.approx(2 / np.sqrt(6), rel=1e-12)


def test_resonance_analytic():
    # G(s) = ω² / (s² + 2ζω s + ω²): peak 1/(2ζ sqrt(1 − ζ²)) at ω sqrt(1 − 2ζ²)
    w0, z = 10.0, 0.01
    g = StateSpace([[0.0, 1.0], [-w0**2, -2 * z * w0]], [[0.0], [1.0]], [[w0**2, 0.0]])
    norm, peak = gramian.hinf_norm(g)
    assert norm == pytest.approx(1 / (2 * z * np.sqrt(1 - z**2)), rel=1e-9)
    assert peak == pytest.approx(w0 * np.sqrt(1 - 2 * z**2), rel=1e-6)


@pytest.mark.parametrize("seed", range(4))
def test_hinf_against_slycot(seed):
    control = pytest.importorskip("control")
    pytest.importorskip("slycot")
    rng = np.random.default_rng(seed)
    n, m, p = 12, 2, 3
    a = stable_matrix(rng, n, margin=0.05)
    g = StateSpace(a, random_matrix(rng, n, m), random_matrix(rng, p, n), random_matrix(rng, p, m))
    ref = control.norm(g.to_control(), "inf", tol=1e-10)
    norm, peak = gramian.hinf_norm(g)
    # AB13DD at tol = 1e-10 (python-control's default, 1e-6, leaves it up to ~5e-7
    # low); ours is an attained value σ_max(G(jω_peak)).
    assert ref * (1 - 1e-9) <= norm <= ref * (1 + 1e-8)
    assert np.linalg.norm(g(1j * peak), 2) == pytest.approx(norm, rel=1e-12)
    grid = np.concatenate([np.linspace(0.99 * peak, 1.01 * peak, 2001), np.logspace(-3, 3, 2000)])
    assert max(np.linalg.norm(x, 2) for x in g.freqresp(grid)) <= norm * (1 + 1e-9)


def test_h2_against_slycot(rng):
    control = pytest.importorskip("control")
    pytest.importorskip("slycot")
    g = StateSpace(stable_matrix(rng, 20), random_matrix(rng, 20, 2), random_matrix(rng, 3, 20))
    assert gramian.h2_norm(g) == pytest.approx(control.norm(g.to_control(), 2), rel=1e-10)


def test_discrete_norms():
    control = pytest.importorskip("control")
    pytest.importorskip("slycot")
    rng = np.random.default_rng(3)
    a = random_matrix(rng, 8)
    a *= 0.9 / np.max(np.abs(np.linalg.eigvals(a)))
    g = StateSpace(a, random_matrix(rng, 8, 2), random_matrix(rng, 2, 8), random_matrix(rng, 2, 2), dt=0.5)
    ref = control.norm(g.to_control(), "inf", tol=1e-10)
    norm, peak = gramian.hinf_norm(g)
    assert norm == pytest.approx(ref, rel=1e-8)
    assert np.linalg.norm(g.freqresp([peak])[0], 2) == pytest.approx(norm, rel=1e-8)
    assert gramian.h2_norm(g) == pytest.approx(control.norm(g.to_control(), 2), rel=1e-10)


def test_unstable_and_feedthrough():
    unstable = StateSpace([[1.0]], [[1.0]], [[1.0]])
    assert gramian.hinf_norm(unstable)[0] == np.inf
    assert gramian.h2_norm(unstable) == np.inf
    assert gramian.h2_norm(StateSpace([[-1.0]], [[1.0]], [[1.0]], [[1.0]])) == np.inf
    norm, peak = gramian.hinf_norm(StateSpace([[-1.0]], [[1.0]], [[0.1]], [[2.0]]))
    assert norm == pytest.approx(2.1)  # G(0) = 2.1 > ‖D‖ = 2


def test_flexible_structure_norm_against_slycot():
    control = pytest.importorskip("control")
    pytest.importorskip("slycot")
    g = examples.flexible_structure(modes=30)
    norm, _ = gramian.hinf_norm(g)
    assert norm == pytest.approx(control.norm(g.to_control(), "inf", tol=1e-10), rel=1e-8)


def _modal_system(rng, freqs, zetas, m, p):
    """Block-diagonal sum of lightly damped second-order modes, random gains (MIMO)."""
    n = 2 * len(freqs)
    a = np.zeros((n, n))
    for k, (w, z) in enumerate(zip(freqs, zetas)):
        a[2 * k:2 * k + 2, 2 * k:2 * k + 2] = [[0.0, 1.0], [-w**2, -2 * z * w]]
    q = np.linalg.qr(random_matrix(rng, n))[0]  # hide the modal structure
    return StateSpace(q @ a @ q.T, q @ random_matrix(rng, n, m), random_matrix(rng, p, n) @ q.T)


def _grid_max(g, centres, width):
    """max σ_max(G(jω)) on fine grids around each centre (relative half-width)."""
    grid = np.concatenate([np.linspace(w * (1 - width), w * (1 + width), 401) for w in centres])
    return float(np.max(np.linalg.svd(np.asarray(g.freqresp(grid)), compute_uv=False)))


def _check_attained_and_maximal(g, centres, width):
    norm, peak = gramian.hinf_norm(g)
    assert np.linalg.norm(g(1j * peak), 2) == pytest.approx(norm, rel=1e-12)
    assert _grid_max(g, centres, width) <= norm * (1 + 1e-9)
    return norm, peak


@pytest.mark.parametrize("modes", [25, 90])
def test_many_lightly_damped_peaks(modes):
    # Modes with damping 1e-4 .. 1e-3: the largest of many sharp resonances (with 90
    # modes it is not at one of the least damped poles).
    rng = np.random.default_rng(7)
    freqs = np.sort(rng.uniform(0.5, 50.0, modes))
    zetas = 10 ** rng.uniform(-4, -3, modes)
    g = _modal_system(rng, freqs, zetas, 2, 3)
    norm, peak = _check_attained_and_maximal(g, freqs, 5e-3)
    assert np.min(np.abs(freqs - peak) / freqs) < 2e-3  # at one of the resonances
    control = pytest.importorskip("control")
    pytest.importorskip("slycot")
    ref = control.norm(g.to_control(), "inf", tol=1e-10)
    # σ_max evaluated on the Schur basis has a relative error of about ε‖A‖/(distance
    # to the nearest pole): 2e-9 at the slowest mode here (‖A‖ ≈ 300, distance 7e-5),
    # where a modal-form solve is exact; so 1e-8 (the accuracy target) here.
    assert ref * (1 - 1e-8) <= norm <= ref * (1 + 1e-8)


def test_peaks_close_together():
    # Two resonances 0.1 % apart, damping 1e-4: their peaks are resolved separately.
    rng = np.random.default_rng(8)
    freqs, zetas = np.array([1.0, 1.001, 3.0]), np.array([1e-4, 1e-4, 1e-2])
    g = _modal_system(rng, freqs, zetas, 1, 2)
    _check_attained_and_maximal(g, freqs, 2e-3)


def test_peak_at_dc_and_at_infinity():
    rng = np.random.default_rng(9)
    a = stable_matrix(rng, 30)
    b, c = random_matrix(rng, 30, 2), random_matrix(rng, 2, 30)
    # A well-damped system: σ_max peaks at DC (σ_max is even in ω).
    norm, peak = gramian.hinf_norm(StateSpace(a, b, c))
    g0 = np.linalg.norm(c @ np.linalg.solve(-a, b), 2)
    assert norm >= g0 * (1 - 1e-15)
    if peak == 0.0:
        assert norm == pytest.approx(g0, rel=1e-14)
    # A feedthrough larger than the dynamics: the norm is ‖D‖, attained at infinity.
    d = 1e3 * np.linalg.norm(c @ np.linalg.solve(-a, b), 2) * np.eye(2)
    norm, peak = gramian.hinf_norm(StateSpace(a, b, c, d))
    assert np.isinf(peak) or norm > 1e3 * g0
    grid = np.logspace(-3, 4, 500)
    assert max(np.linalg.norm(x, 2) for x in StateSpace(a, b, c, d).freqresp(grid)) <= norm * (1 + 1e-12)


def test_lightly_damped_mimo_against_slycot():
    control = pytest.importorskip("control")
    pytest.importorskip("slycot")
    g = examples.flexible_structure(modes=60)
    norm, peak = gramian.hinf_norm(g)
    assert np.linalg.norm(g(1j * peak), 2) == pytest.approx(norm, rel=1e-12)
    assert norm == pytest.approx(control.norm(g.to_control(), "inf", tol=1e-10), rel=1e-8)


@pytest.mark.parametrize("fast", [30.0, 1e3])
def test_low_frequency_peak_against_slycot(fast):
    # A sharp slow resonance (ω = 0.01, damping 1e-2) under fast well-damped modes, in
    # a hidden real modal form [[−σ, ω], [−ω, −σ]]: crossings 3e3 and 1e5 times below
    # ‖A‖, where the squared Hamiltonian eigenvalues λ² lose accuracy (still resolved
    # here; the Rust tests cover the band and the 2n × 2n fallback).
    control = pytest.importorskip("control")
    pytest.importorskip("slycot")
    rng = np.random.default_rng(11)
    freqs, zetas = np.array([1e-2, 0.5 * fast, fast]), np.array([1e-2, 0.2, 0.3])
    a = np.zeros((6, 6))
    for k, (w, z) in enumerate(zip(freqs, zetas)):
        a[2 * k:2 * k + 2, 2 * k:2 * k + 2] = [[-z * w, w], [-w, -z * w]]
    q = np.linalg.qr(random_matrix(rng, 6))[0]
    g = StateSpace(q @ a @ q.T, q @ random_matrix(rng, 6, 2), random_matrix(rng, 2, 6) @ q.T)
    norm, peak = _check_attained_and_maximal(g, freqs, 5e-2)
    assert peak == pytest.approx(freqs[0], rel=2e-2)
    ref = control.norm(g.to_control(), "inf", tol=1e-10)
    assert ref * (1 - 1e-8) <= norm <= ref * (1 + 1e-8)


def test_random_well_damped_against_slycot():
    # The benchmark's kind of system (random, well damped), smaller.
    control = pytest.importorskip("control")
    pytest.importorskip("slycot")
    rng = np.random.default_rng(12)
    n = 120
    a = stable_matrix(rng, n)
    g = StateSpace(a, random_matrix(rng, n, 2), random_matrix(rng, 2, n))
    norm, peak = gramian.hinf_norm(g)
    assert np.linalg.norm(g(1j * peak), 2) == pytest.approx(norm, rel=1e-12)
    assert norm == pytest.approx(control.norm(g.to_control(), "inf", tol=1e-10), rel=1e-8)


@pytest.mark.parametrize("seed", range(24))
def test_mixed_random_systems_against_slycot(seed):
    # Random dense and hidden-modal systems with frequencies over 1e-3 .. 1e2, damping
    # 1e-3 .. 0.5 and some with D ≠ 0: the square-reduced eigenvalues, their
    # low-frequency band and the 2n × 2n fallback all occur among these seeds.
    control = pytest.importorskip("control")
    pytest.importorskip("slycot")
    rng = np.random.default_rng(seed)
    n, m, p = int(rng.integers(2, 40)), int(rng.integers(1, 4)), int(rng.integers(1, 4))
    kind = seed % 4
    if kind == 0:
        a = random_matrix(rng, n)
        a -= (np.max(np.linalg.eigvals(a).real) + 10 ** rng.uniform(-3, 0)) * np.eye(n)
    else:
        k = n // 2
        w, z = 10 ** rng.uniform(-3 if kind == 1 else -1, 2, k), 10 ** rng.uniform(-3, -0.3, k)
        a = np.zeros((n, n))
        for i in range(k):
            a[2 * i:2 * i + 2, 2 * i:2 * i + 2] = [[-z[i] * w[i], w[i]], [-w[i], -z[i] * w[i]]]
        if n % 2:
            a[-1, -1] = -10 ** rng.uniform(-2, 2)
        q = np.linalg.qr(random_matrix(rng, n))[0]
        a = q @ a @ q.T
    d = random_matrix(rng, p, m) if kind == 3 else np.zeros((p, m))
    g = StateSpace(a, random_matrix(rng, n, m), random_matrix(rng, p, n), d)
    norm, peak = gramian.hinf_norm(g)
    ref = control.norm(g.to_control(), "inf", tol=1e-10)
    assert ref * (1 - 1e-8) <= norm <= ref * (1 + 1e-8)
    attained = np.linalg.norm(d, 2) if np.isinf(peak) else np.linalg.norm(g(1j * peak), 2)
    assert attained == pytest.approx(norm, rel=1e-9)


# ------------------------------------------------ extreme scales and empty systems
SCALES = [1e-200, 1e-160, 1e160, 1e200]


@pytest.mark.parametrize("scale", SCALES)
def test_hinf_analytic_resonance_at_extreme_scales(scale):
    # G(s) = c ω / ((s + cσ)² + (cω)²) = G₀(s/c), A and B of order c = scale: the
    # peak is 1/(2σ) at c·√(ω² − σ²) (modal form, exact).
    sigma, omega = 0.01, 3.0
    a = scale * np.array([[-sigma, omega], [-omega, -sigma]])
    g = StateSpace(a, [[0.0], [scale]], [[1.0, 0.0]])
    norm, peak = gramian.hinf_norm(g)
    assert norm == pytest.approx(1 / (2 * sigma), rel=1e-10)
    assert peak == pytest.approx(scale * np.sqrt(omega**2 - sigma**2), rel=1e-6)
    # Magnitude alone: ‖αG‖ = α‖G‖ (α = scale, entries of B only).
    g2 = StateSpace(a / scale, [[0.0], [scale]], [[1.0, 0.0]])
    norm2, peak2 = gramian.hinf_norm(g2)
    assert norm2 == pytest.approx(scale / (2 * sigma), rel=1e-10)
    assert peak2 == pytest.approx(np.sqrt(omega**2 - sigma**2), rel=1e-6)


@pytest.mark.parametrize("scale", SCALES)
@pytest.mark.parametrize("discrete", [False, True])
def test_hinf_extreme_scales_against_ab13dd(scale, discrete, rng):
    control = pytest.importorskip("control")
    pytest.importorskip("slycot")
    n = 8
    a = schur_stable_matrix(rng, n) if discrete else stable_matrix(rng, n)
    g = StateSpace(a, random_matrix(rng, n, 2), random_matrix(rng, 3, n), random_matrix(rng, 3, 2),
                   dt=0.5 if discrete else None)
    ref = control.norm(g.to_control(), "inf", tol=1e-10)
    ref_peak = gramian.hinf_norm(g)[1]
    # Magnitude: B and D times `scale` → the norm times `scale`, same peak.
    big = StateSpace(g.A, g.B * scale, g.C, g.D * scale, dt=g.dt)
    norm, peak = gramian.hinf_norm(big)
    assert norm == pytest.approx(ref * scale, rel=1e-8)
    assert peak == pytest.approx(ref_peak, rel=1e-6)
    if not discrete:
        # Every entry times `scale`: scale·G(s/scale), the peak frequency times `scale`.
        every = StateSpace(g.A * scale, g.B * scale, g.C * scale, g.D * scale)
        norm, peak = gramian.hinf_norm(every)
        assert norm == pytest.approx(ref * scale, rel=1e-8)
        assert peak == pytest.approx(ref_peak * scale, rel=1e-6)


def test_hinf_badly_scaled_state_against_ab13dd(rng):
    control = pytest.importorskip("control")
    pytest.importorskip("slycot")
    n = 12
    g = StateSpace(stable_matrix(rng, n), random_matrix(rng, n, 2), random_matrix(rng, 2, n))
    s = 10.0 ** np.linspace(-6, 6, n)
    bad = StateSpace(g.A * s[None, :] / s[:, None], g.B / s[:, None], g.C * s[None, :])
    ref = control.norm(g.to_control(), "inf", tol=1e-10)
    assert gramian.hinf_norm(bad)[0] == pytest.approx(ref, rel=1e-8)
    assert gramian.h2_norm(bad) == pytest.approx(control.norm(g.to_control(), 2), rel=1e-10)


@pytest.mark.parametrize("dt", [None, 0.25])
def test_norms_of_empty_systems(dt, rng):
    a = stable_matrix(rng, 4) if dt is None else schur_stable_matrix(rng, 4)
    d = random_matrix(rng, 3, 2)
    cases = [
        (StateSpace(a, np.zeros((4, 0)), random_matrix(rng, 3, 4), dt=dt), 0.0),  # m = 0
        (StateSpace(a, random_matrix(rng, 4, 2), np.zeros((0, 4)), dt=dt), 0.0),  # p = 0
        (StateSpace(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((3, 0)), d, dt=dt),
         np.linalg.norm(d, 2)),  # n = 0: the static gain
        (StateSpace(np.zeros((0, 0)), np.zeros((0, 0)), np.zeros((0, 0)), dt=dt), 0.0),
    ]
    for sys, expect in cases:
        norm, peak = gramian.hinf_norm(sys)
        assert norm == pytest.approx(expect, rel=1e-14) and peak == 0.0
    assert gramian.h2_norm(cases[0][0]) == 0.0 and gramian.h2_norm(cases[1][0]) == 0.0
    # Unstable: inf and a NaN frequency, in continuous and discrete time alike.
    unstable = StateSpace([[1.5]], [[1.0]], [[1.0]], dt=dt)
    norm, peak = gramian.hinf_norm(unstable)
    assert norm == np.inf and np.isnan(peak)


def test_h2_norm_static_discrete_gain_near_overflow():
    """n = 0, discrete: ‖G‖₂ = ‖D‖_F, computed without squaring 1e154 entries (np.linalg.norm
    overflows there); the reference is math.hypot, exact to rounding."""
    import math

    d = np.array([[1.2573e154], [-1.321e154]])
    g = gramian.StateSpace(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((2, 0)), d, dt=1.0)
    assert gramian.h2_norm(g) == pytest.approx(math.hypot(1.2573e154, 1.321e154), rel=1e-15)


@pytest.mark.parametrize("discrete", [False, True])
@pytest.mark.parametrize("level", [1e-3, 1e-5])
def test_error_system_norm_against_ab13dd_and_grid(discrete, level, rng):
    """‖G − G_r‖∞ of a balanced truncation: a realization whose states cancel.

    Its norm (≈ 2σ_{r+1}) is far below ‖B‖‖C‖, the case the core computes on a
    balanced minimal realization (`mor/minimal.rs`); the value must still be an
    attained one, agree with AB13DD on the plain realization, and bound a dense
    grid refined around the peak. (Deeper truncations, 1e-8·σ₁, leave values of
    this realization only accurate to about 1e-7, numpy's evaluation 1e-5 in
    discrete time; checked in extended precision.)
    """
    control = pytest.importorskip("control")
    pytest.importorskip("slycot")
    n, dt = 40, (0.1 if discrete else None)
    a = schur_stable_matrix(rng, n, radius=0.95) if discrete else stable_matrix(rng, n, margin=0.05)
    g = StateSpace(a, random_matrix(rng, n, 2), random_matrix(rng, 3, n), dt=dt)
    order = int(np.sum(gramian.hsv(g) > level * gramian.hsv(g)[0]))
    red = gramian.balanced_truncation(g, order)
    err = gramian.interconnect.difference(g, red.sys)
    norm, peak = gramian.hinf_norm(err)
    ref = control.norm(err.to_control(), "inf", tol=1e-10)
    assert norm == pytest.approx(ref, rel=1e-6)
    z = np.exp(1j * peak * dt) if discrete else 1j * peak
    assert np.linalg.norm(err(z), 2) == pytest.approx(norm, rel=1e-9)
    top = np.pi / dt if discrete else 1e4
    grid = np.concatenate([np.linspace(0.98 * peak, 1.02 * peak, 2001),
                           np.logspace(-4, np.log10(top), 3000)])
    grid = grid[grid <= top]
    pts = np.exp(1j * grid * dt) if discrete else 1j * grid
    # numpy, batched: G(s) = C (sI − A)⁻¹ B + D at every point
    resolvent = pts[:, None, None] * np.eye(err.n) - err.A
    values = np.linalg.svd(err.C @ np.linalg.solve(resolvent, err.B) + err.D, compute_uv=False)
    assert values.max() <= norm * (1 + 1e-7)
    assert red.error_bound >= norm * (1 - 1e-9)
    # L∞ (the weighted-error path) gives the same on a stable system.
    assert gramian.weighted_error(g, red)[0] == pytest.approx(norm, rel=1e-9)
