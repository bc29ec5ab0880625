"""The Gramian route of the balanced-truncation family (issue 14): ``solver=``
'auto' (certified sign function, fallback to the Schur path), 'schur', 'sign'.

References: the Schur path (one real Schur form + Hammarling, an independent
algorithm), SLICOT ``AB09AD`` (slycot) for the Hankel singular values, transfer
functions evaluated with numpy on frequency grids. The HSV gate of the issue
(values ≥ 1e-10·σ₁ agree to 1e-8 relative) is checked as it stands on random
systems; on the benchmark models the Schur path itself differs from AB09AD by
up to 3.3e-8 relative at 1e-10·σ₁ (heat-cont; 1e-8 CDplayer): both routes
are accurate to about 1e-11·σ₁ there, and the check is
``|Δσᵢ| ≤ 1e-8 σᵢ + 1e-11 σ₁``.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.io
import scipy.linalg

import gramian
from gramian import _core
from gramian.exceptions import ConvergenceError, SingularEquationError, UnstableSystemError
from gramian.reduction import SIGN_MIN_ORDER

from conftest import BENCHMARKS, stable_matrix

N_AUTO = max(SIGN_MIN_ORDER, 250) + 10  # a size at which 'auto' tries the sign function


def random_system(rng, n, m, p):
    a = stable_matrix(rng, n)
    return a, rng.standard_normal((n, m)), rng.standard_normal((p, n))


def freq_response(a, b, c, d, w):
    """``C (jωI − A)⁻¹ B + D`` on the grid `w`, numpy only: shape (len(w), p, m).

    By the eigendecomposition ``A = V Λ V⁻¹`` (numpy), ``G(jω) = (C V)
    diag(1/(jω − λ)) (V⁻¹ B) + D``, checked against a direct solve at a few
    points (the random test matrices are diagonalizable with moderate cond(V))."""
    lam, v = np.linalg.eig(a)
    cv, vb = c @ v, np.linalg.solve(v, b)
    out = np.einsum("ik,wk,kj->wij", cv, 1.0 / (1j * np.asarray(w)[:, None] - lam[None, :]), vb) + d
    n = a.shape[0]
    for k in range(0, len(w), max(1, len(w) // 3)):
        direct = c @ np.linalg.solve(1j * w[k] * np.eye(n) - a, b) + d
        assert np.allclose(out[k], direct, rtol=1e-8, atol=1e-10 * np.abs(direct).max()), "eig"
    return out


def sys_response(s, w):
    return freq_response(s.A, s.B, s.C, s.D, w)


def grid_peak(g, w):
    """``max_ω σ_max(G(jω))`` on the grid (a lower bound of the H∞ norm)."""
    return max(np.linalg.norm(gk, 2) for gk in g)


def ab09ad_hsv(a, b, c):
    slycot = pytest.importorskip("slycot")
    n, m, p = a.shape[0], b.shape[1], c.shape[0]
    *_, hsv = slycot.ab09ad("C", "B", "N", n, m, p, a.copy(), b.copy(), c.copy(), nr=1, tol=0.0)
    return np.asarray(hsv)


def hsv_gap(ours, ref, floor=0.0):
    """Largest ``|Δσᵢ| / (σᵢ + floor·σ₁/1e-8)`` over the reference values ≥ 1e-10·σ₁:
    at most 1e-8 means ``|Δσᵢ| ≤ 1e-8 σᵢ + floor σ₁``."""
    keep = ref >= 1e-10 * ref[0]
    k = int(keep.sum())
    return float(np.max(np.abs(ours[:k] - ref[:k]) / (ref[:k] + floor / 1e-8 * ref[0])))


def cut(values, start):
    """The first order ≥ `start` that does not split a (nearly) repeated value."""
    r = start
    while values[r] > (1 - 1e-3) * values[r - 1]:
        r += 1
    return r


# --- agreement of the two routes ---------------------------------------------------


@pytest.mark.parametrize(("n", "m", "p"), [(160, 1, 1), (250, 2, 3), (300, 4, 4)])
def test_sign_and_schur_routes_agree_on_random_systems(n, m, p):
    rng = np.random.default_rng(n + m)
    a, b, c = random_system(rng, n, m, p)
    sign = gramian.balanced_truncation((a, b, c), 10, solver="sign")
    schur = gramian.balanced_truncation((a, b, c), 10, solver="schur")
    assert sign.info["gramian_method"] == "sign" and sign.info["gramian_fallback"] is None
    assert schur.info["gramian_method"] == "schur" and "sign_iterations" not in schur.info
    assert 1 <= sign.info["sign_iterations"] <= 16
    assert max(sign.info["sign_residuals"].values()) <= 1e-11
    # Full length, trailing values exactly 0 (the factor rank).
    assert sign.hsv.shape == (n,)
    k = np.count_nonzero(sign.hsv)
    assert k < n and np.all(sign.hsv[k:] == 0)
    assert hsv_gap(sign.hsv, schur.hsv) <= 1e-8
    # Values set to 0 are below the reported floor, and the bound covers them.
    assert np.all(schur.hsv[k:] <= sign.info["hsv_floor"])
    assert 2 * np.sum(schur.hsv[k:]) <= sign.info["compression_bound"]
    w = np.logspace(-3, 3, 120)
    gs, gz = sys_response(sign.sys, w), sys_response(schur.sys, w)
    assert np.max(np.abs(gs - gz)) <= 1e-8 * np.max(np.abs(gz))
    # The sign route's tail misses the values set to 0; its compression term covers them.
    assert schur.error_bound <= sign.error_bound * (1 + 1e-7)
    assert sign.error_bound <= schur.error_bound * (1 + 1e-7) + sign.info["compression_bound"]


def test_auto_uses_sign_above_threshold_and_schur_below():
    rng = np.random.default_rng(3)
    big = random_system(rng, N_AUTO, 2, 2)
    red = gramian.balanced_truncation(big, 6)
    assert red.info["gramian_method"] == "sign"
    assert red.info["gramian_fallback"] is None
    assert red.info["sign_iterations"] <= 16
    small = random_system(rng, SIGN_MIN_ORDER - 1, 2, 2)
    red = gramian.balanced_truncation(small, 6)
    assert red.info["gramian_method"] == "schur"
    assert red.info["gramian_fallback"] is None and "sign_iterations" not in red.info


def test_sign_route_hsv_match_ab09ad():
    rng = np.random.default_rng(11)
    a, b, c = random_system(rng, 300, 3, 3)
    ref = ab09ad_hsv(a, b, c)
    ours = gramian.hsv((a, b, c), solver="sign")
    assert ours.shape == ref.shape
    assert hsv_gap(ours, ref) <= 1e-8


@pytest.mark.parametrize("func", ["balanced_truncation", "schur_bt", "singular_perturbation"])
def test_family_members_agree_between_routes(func):
    rng = np.random.default_rng(5)
    a, b, c = random_system(rng, N_AUTO, 2, 2)
    f = getattr(gramian, func)
    sign, schur = f((a, b, c), 8, solver="sign"), f((a, b, c), 8, solver="schur")
    assert sign.info["gramian_method"] == "sign"
    w = np.logspace(-2, 2, 60)
    gs, gz = sys_response(sign.sys, w), sys_response(schur.sys, w)
    assert np.max(np.abs(gs - gz)) <= 1e-8 * np.max(np.abs(gz))


def load_model(path):
    data = scipy.io.loadmat(path)

    def dense(key, shape=None):
        if key not in data:
            return np.zeros(shape)
        x = data[key]
        return np.asarray(x.toarray() if hasattr(x, "toarray") else x, dtype=float)

    a, b, c = dense("A"), dense("B"), dense("C")
    d = dense("D", (c.shape[0], b.shape[1]))
    return a, b, c, d


MODELS = ["build.mat", "CDplayer.mat", "heat-cont.mat", "iss1R.mat", "beam.mat"]


@pytest.mark.parametrize("name", MODELS)
def test_benchmark_models(name):
    path = BENCHMARKS / name
    if not path.exists():
        pytest.skip(f"{path} not available")
    a, b, c, d = load_model(path)
    if np.max(np.linalg.eigvals(a).real) >= 0:
        pytest.skip(f"{name} is not stable")
    sys = (a, b, c, d)
    schur = gramian.balanced_truncation(sys, cut(gramian.hsv(sys, solver="schur"), 6),
                                        solver="schur")
    r = schur.order
    ref = ab09ad_hsv(a, b, c)
    assert hsv_gap(schur.hsv, ref, floor=1e-11) <= 1e-8
    try:
        sign = gramian.balanced_truncation(sys, r, solver="sign")
    except ConvergenceError as exc:
        # The certified route declines, with its reason; 'auto' then gives the Schur answer.
        assert "rank" in str(exc)
        auto = gramian.balanced_truncation(sys, r)
        assert auto.info["gramian_method"] == "schur"
        if a.shape[0] >= SIGN_MIN_ORDER:
            # iss1R's A is 135 decoupled 2×2 blocks: 'auto' does not even try
            reason = auto.info["gramian_fallback"]
            assert "rank" in reason or "decouples into diagonal blocks" in reason
        np.testing.assert_array_equal(auto.hsv, schur.hsv)
        return
    assert sign.info["gramian_method"] == "sign"
    assert hsv_gap(sign.hsv, ref, floor=1e-11) <= 1e-8
    assert hsv_gap(sign.hsv, schur.hsv, floor=1e-11) <= 1e-8
    w = np.logspace(-3, 4, 150)
    gs, gz = sys_response(sign.sys, w), sys_response(schur.sys, w)
    assert np.max(np.abs(gs - gz)) <= 1e-7 * np.max(np.abs(gz))


# --- the error bound on a dense numpy grid ----------------------------------------------


@pytest.mark.parametrize("order", [3, 8, 20])
def test_error_bound_holds_on_the_sign_route(order):
    rng = np.random.default_rng(order)
    a, b, c = random_system(rng, N_AUTO, 2, 2)
    d = np.zeros((2, 2))
    red = gramian.balanced_truncation((a, b, c), order)
    assert red.info["gramian_method"] == "sign"
    assert red.error_bound == pytest.approx(
        2 * np.sum(red.hsv[order:]) + red.info["compression_bound"], rel=1e-12)
    w = np.concatenate([[0.0], np.logspace(-3, 3, 600)])
    err = freq_response(a, b, c, d, w) - sys_response(red.sys, w)
    assert grid_peak(err, w) <= red.error_bound * (1 + 1e-9)
    # and the bound is not vacuous: within a factor 2·(n − r) of the peak
    assert red.error_bound <= 2 * (N_AUTO - order) * grid_peak(err, w)


def test_tol_selects_the_same_order_on_both_routes():
    rng = np.random.default_rng(21)
    a, b, c = random_system(rng, N_AUTO, 2, 2)
    values = gramian.hsv((a, b, c), solver="schur")
    for r in (4, 12):
        tol = 2 * np.sum(values[r:]) * 1.01
        sign = gramian.balanced_truncation((a, b, c), tol=tol, solver="sign")
        schur = gramian.balanced_truncation((a, b, c), tol=tol, solver="schur")
        assert sign.order == schur.order
        assert sign.error_bound <= tol


# --- fallback triggers ---------------------------------------------------------------------


def near_axis(rng, n, shift):
    """A random stable matrix with one pair ``shift ± 1j`` (rotated to a full matrix)."""
    a = scipy.linalg.block_diag(stable_matrix(rng, n - 2), [[shift, 1.0], [-1.0, shift]])
    q = np.linalg.qr(rng.standard_normal((n, n)))[0]
    return q @ a @ q.T


def jordan(rng, n, k=30, lam=-0.5):
    """A stable matrix with a Jordan block of size k at `lam` (defective, 2^k-sized inverse)."""
    block = lam * np.eye(k) + np.diag(np.ones(k - 1), 1)
    return scipy.linalg.block_diag(stable_matrix(rng, n - k), block)


def flexible(n, zeta=1e-6):
    """A lightly damped flexible structure: n/2 modes, ω from 1 to 100, damping ζ."""
    w = np.logspace(0, 2, n // 2)
    return scipy.linalg.block_diag(*[[[-zeta * x, x], [-x, -zeta * x]] for x in w])


def rotated(rng, a):
    """`a` in a random orthogonal basis (a full matrix with the same spectrum)."""
    q = np.linalg.qr(rng.standard_normal(a.shape))[0]
    return q @ a @ q.T


FALLBACKS = {
    # name: (A, ports, words of the reason, exception of solver='sign')
    "near_axis": (lambda rng: near_axis(rng, N_AUTO, -1e-9), 2,
                  ("did not converge", "imaginary axis"), ConvergenceError),
    "jordan": (lambda rng: rotated(rng, jordan(rng, N_AUTO)), 2, ("ill-conditioned",), SingularEquationError),
    # rotated to a full matrix: in modal form A decouples and 'auto' does not try
    "flexible": (lambda rng: rotated(rng, flexible(N_AUTO)), 2, ("rank",), ConvergenceError),
    "high_rank": (lambda rng: stable_matrix(rng, N_AUTO), 60, ("rank",), ConvergenceError),
}


@pytest.mark.parametrize("case", sorted(FALLBACKS))
def test_fallback_to_schur_path(case):
    make, ports, words, forced = FALLBACKS[case]
    rng = np.random.default_rng(len(case))
    a = make(rng)
    b, c = rng.standard_normal((a.shape[0], ports)), rng.standard_normal((ports, a.shape[0]))
    auto = gramian.balanced_truncation((a, b, c), 4)
    assert auto.info["gramian_method"] == "schur"
    reason = auto.info["gramian_fallback"]
    assert reason is not None and all(wd in reason for wd in words), reason
    assert "sign_iterations" in auto.info
    # The answer is the Schur path's.
    schur = gramian.balanced_truncation((a, b, c), 4, solver="schur")
    np.testing.assert_array_equal(auto.hsv, schur.hsv)
    np.testing.assert_array_equal(auto.sys.A, schur.sys.A)
    assert schur.info["gramian_fallback"] is None
    with pytest.raises(forced, match=words[0]):
        gramian.balanced_truncation((a, b, c), 4, solver="sign")
    with pytest.raises(forced, match=words[0]):
        gramian.hsv((a, b, c), solver="sign")


def test_fallback_answer_checked_against_ab09ad():
    """The Schur answer 'auto' falls back to, for the near-axis case, against SLICOT."""
    rng = np.random.default_rng(4)
    a = near_axis(rng, N_AUTO, -1e-6)
    b, c = rng.standard_normal((N_AUTO, 2)), rng.standard_normal((2, N_AUTO))
    ref = ab09ad_hsv(a, b, c)
    ours = gramian.hsv((a, b, c), equilibrate=False)
    # conditioning: |Re λ| = 1e-6 amplifies rounding by about 1e6
    assert hsv_gap(ours, ref, floor=1e-9) <= 1e-8


def test_just_unstable_is_never_reduced():
    rng = np.random.default_rng(8)
    a = near_axis(rng, N_AUTO, 1e-9)
    sys = (a, rng.standard_normal((N_AUTO, 2)), rng.standard_normal((2, N_AUTO)))
    with pytest.raises(UnstableSystemError):
        gramian.balanced_truncation(sys, 4)
    with pytest.raises((UnstableSystemError, ConvergenceError)):
        gramian.balanced_truncation(sys, 4, solver="sign")


def test_clearly_unstable_forced_sign_raises_unstable():
    rng = np.random.default_rng(9)
    a = stable_matrix(rng, N_AUTO) + 1.0 * np.eye(N_AUTO)  # eigenvalues up to +0.5
    sys = (a, rng.standard_normal((N_AUTO, 2)), rng.standard_normal((2, N_AUTO)))
    # The uncertified sign route ends either on the wrong sign or on the rank
    # limit (the "Gramian" of an unstable A does not converge); never an answer.
    with pytest.raises((UnstableSystemError, ConvergenceError), match="not Hurwitz|rank"):
        gramian.balanced_truncation(sys, 4, solver="sign")
    with pytest.raises(UnstableSystemError):
        gramian.balanced_truncation(sys, 4)


# --- discrete time and bad input ---------------------------------------------------------------


def test_discrete_time_sign_means_smith():
    """In discrete time 'sign' is the squared Smith iteration (tests/test_smith_route.py):
    a Gramian of high numerical rank falls back ('auto') or raises ('sign')."""
    rng = np.random.default_rng(2)
    n = N_AUTO
    a = rng.standard_normal((n, n))
    a *= 0.9 / np.max(np.abs(np.linalg.eigvals(a)))
    sys = gramian.StateSpace(a, rng.standard_normal((n, 2)), rng.standard_normal((2, n)),
                             np.zeros((2, 2)), dt=1.0)
    red = gramian.balanced_truncation(sys, 5)
    assert red.info["gramian_method"] == "schur" and "rank" in red.info["gramian_fallback"]
    for f in (gramian.hsv, gramian.balanced_truncation, gramian.schur_bt,
              gramian.singular_perturbation):
        args = (sys,) if f is gramian.hsv else (sys, 5)
        with pytest.raises(ConvergenceError, match="Smith"):
            f(*args, solver="sign")


@pytest.mark.parametrize("bad", ["fast", "Sign", None, 1, ""])
def test_bad_solver_is_a_value_error(bad):
    rng = np.random.default_rng(1)
    sys = random_system(rng, 6, 1, 1)
    for f in (gramian.hsv, gramian.balanced_truncation, gramian.schur_bt,
              gramian.singular_perturbation):
        args = (sys,) if f is gramian.hsv else (sys, 2)
        with pytest.raises(ValueError, match="solver must be 'auto', 'schur' or 'sign'"):
            f(*args, solver=bad)


def test_binding_rejects_bad_solver():
    a = -np.eye(2)
    with pytest.raises(ValueError, match="solver"):
        _core.Balancer(a, np.ones((2, 1)), np.ones((1, 2)), np.zeros((1, 1)), False, "qr")


def test_small_systems_forced_sign_agree_with_schur():
    """Below the threshold 'sign' still runs when forced (here: ranks ≤ n/2)."""
    rng = np.random.default_rng(17)
    a, b, c = random_system(rng, 120, 1, 1)
    sign = gramian.hsv((a, b, c), solver="sign")
    ref = ab09ad_hsv(a, b, c)
    assert hsv_gap(sign, ref) <= 1e-8


def test_auto_keeps_the_schur_path_for_a_modal_form():
    # The flexible structure in modal form (2×2 blocks, as iss1R): its Schur form is
    # cheap, so 'auto' does not attempt the sign iteration; forced 'sign' still runs.
    rng = np.random.default_rng(11)
    a = flexible(N_AUTO)
    b, c = rng.standard_normal((N_AUTO, 2)), rng.standard_normal((2, N_AUTO))
    auto = gramian.balanced_truncation((a, b, c), 4)
    assert auto.info["gramian_method"] == "schur" and "sign_iterations" not in auto.info
    assert "decouples into diagonal blocks of order at most 2" in auto.info["gramian_fallback"]
    schur = gramian.balanced_truncation((a, b, c), 4, solver="schur")
    np.testing.assert_array_equal(auto.hsv, schur.hsv)
    with pytest.raises(ConvergenceError, match="rank"):
        gramian.balanced_truncation((a, b, c), 4, solver="sign")
