"""Balanced truncation and singular perturbation: papers, SLICOT, and the properties."""

import numpy as np
import pytest

import gramian
from gramian import StateSpace, examples
from gramian.exceptions import UnstableSystemError
from gramian.systems import error_system

from conftest import BENCHMARKS, assert_within_bound, random_matrix, rel, scipy_hsv_factored, stable_matrix


def random_system(rng, n=20, m=2, p=3, *, discrete=False, margin=0.1):
    if discrete:
        a = random_matrix(rng, n)
        a *= 0.95 / np.max(np.abs(np.linalg.eigvals(a)))
    else:
        a = stable_matrix(rng, n, margin=margin)
    return StateSpace(a, random_matrix(rng, n, m), random_matrix(rng, p, n), random_matrix(rng, p, m),
                      dt=1.0 if discrete else None)


def slycot_hsv(sys, dico="C"):
    slycot = pytest.importorskip("slycot")
    n, m, p = sys.n, sys.m, sys.p
    *_, hsv = slycot.ab09ad(dico, "B", "N", n, m, p, sys.A.copy(), sys.B.copy(), sys.C.copy(), nr=1, tol=0.0)
    return hsv


# ------------------------------------------------------------ Enns' example


def test_enns_simple_example():
    g = examples.enns_simple()
    assert np.allclose(gramian.hsv(g), [0.63379594, 0.03287073], rtol=0, atol=5e-9)
    red = gramian.balanced_truncation(g, 1)
    # Enns: G_r(s) = 1.8320 / (s + 1.4453)
    assert red.sys.A[0, 0] == pytest.approx(-1.4453, abs=5e-5)
    assert (red.sys.C @ red.sys.B)[0, 0] == pytest.approx(1.8320, abs=1e-4)
    sigma2 = red.hsv[1]
    assert red.error_bound == pytest.approx(2 * sigma2)
    # the error 2σ₂ is attained at DC
    assert abs(g(0.0)[0, 0] - red.sys(0.0)[0, 0]) == pytest.approx(2 * sigma2, rel=1e-10)
    err, peak = gramian.hinf_norm(error_system(g, red.sys))
    assert err == pytest.approx(2 * sigma2, rel=1e-8) and peak == pytest.approx(0.0, abs=1e-3)


# ------------------------------------------------------- random systems


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("discrete", [False, True])
def test_hsv_against_slycot(seed, discrete):
    g = random_system(np.random.default_rng(seed), 30, discrete=discrete)
    ref = slycot_hsv(g, "D" if discrete else "C")
    assert np.allclose(gramian.hsv(g), ref, rtol=1e-8, atol=1e-12 * ref[0])


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("discrete", [False, True])
@pytest.mark.parametrize("method", ["sqrt", "balfree"])
def test_error_bound_and_stability(seed, discrete, method):
    g = random_system(np.random.default_rng(seed), 25, discrete=discrete)
    for r in (1, 5, 12):
        red = gramian.balanced_truncation(g, r, method=method)
        assert red.order == red.sys.n == r
        assert red.sys.is_stable()
        assert red.sys.dt == g.dt
        # the bound against scipy's Hankel singular values, the error by the
        # refined dense grid and AB13DD
        ref = scipy_hsv_factored(g)
        assert red.error_bound == pytest.approx(2 * ref[r:].sum(), rel=1e-8)
        assert_within_bound(error_system(g, red.sys), 2 * ref[r:].sum(), rtol=1e-8)
        assert np.allclose(red.Ti @ g.A @ red.T, red.sys.A, atol=1e-10 * np.linalg.norm(g.A))
        assert np.allclose(red.Ti @ red.T, np.eye(r), atol=1e-8)


def test_sqrt_gives_a_balanced_model(rng):
    g = random_system(rng, 20)
    red = gramian.balanced_truncation(g, 6)
    # the reduced model's Gramians are both diag(σ₁..σ₆)
    assert np.allclose(gramian.hsv(red.sys), red.hsv[:6], rtol=1e-8)
    from gramian import linalg

    lc = linalg.lyapunov_factor(red.sys.A, red.sys.B)
    assert np.allclose(lc @ lc.T, np.diag(red.hsv[:6]), atol=1e-8 * red.hsv[0])


def test_sqrt_and_balfree_give_the_same_transfer_function(rng):
    g = random_system(rng, 30)
    a = gramian.balanced_truncation(g, 8, method="sqrt").sys
    b = gramian.balanced_truncation(g, 8, method="balfree").sys
    w = np.logspace(-2, 2, 50)
    assert rel(a.freqresp(w), b.freqresp(w)) < 1e-8


def test_invariance_under_state_transformation(rng):
    g = random_system(rng, 18)
    t = random_matrix(rng, 18) + 5 * np.eye(18)
    ti = np.linalg.inv(t)
    h = StateSpace(ti @ g.A @ t, ti @ g.B, g.C @ t, g.D)
    assert np.allclose(gramian.hsv(h), gramian.hsv(g), rtol=1e-8)
    w = np.logspace(-2, 2, 30)
    for method in (gramian.balanced_truncation, gramian.singular_perturbation):
        a, b = method(g, 7).sys, method(h, 7).sys
        assert rel(a.freqresp(w), b.freqresp(w)) < 1e-7


@pytest.mark.parametrize("discrete", [False, True])
def test_singular_perturbation(discrete):
    g = random_system(np.random.default_rng(7), 25, discrete=discrete)
    point = 1.0 if discrete else 0.0
    for r in (2, 9):
        red = gramian.singular_perturbation(g, r)
        assert red.sys.n == r and red.sys.is_stable()
        assert np.allclose(red.sys(point), g(point), rtol=1e-9, atol=1e-9)  # steady-state gain kept
        assert_within_bound(error_system(g, red.sys), 2 * scipy_hsv_factored(g)[r:].sum(), rtol=1e-8)


def test_singular_perturbation_against_scipy_reference(rng):
    # Independent reference: Gramians from scipy, Cholesky, SVD, balanced
    # realization and the singular-perturbation formulas, all in numpy.
    # (slycot's AB09BD wrapper corrupts memory on this machine, so it is not used.)
    import scipy.linalg as sl

    g = random_system(rng, 20)
    lc = np.linalg.cholesky(sl.solve_continuous_lyapunov(g.A, -g.B @ g.B.T))
    lo = np.linalg.cholesky(sl.solve_continuous_lyapunov(g.A.T, -g.C.T @ g.C))
    u, s, vt = np.linalg.svd(lo.T @ lc)
    t = lc @ vt.T / np.sqrt(s)
    ti = (u / np.sqrt(s)).T @ lo.T
    a, b, c = ti @ g.A @ t, ti @ g.B, g.C @ t
    r = 6
    a22inv = np.linalg.inv(a[r:, r:])
    ref = StateSpace(a[:r, :r] - a[:r, r:] @ a22inv @ a[r:, :r], b[:r] - a[:r, r:] @ a22inv @ b[r:],
                     c[:, :r] - c[:, r:] @ a22inv @ a[r:, :r], g.D - c[:, r:] @ a22inv @ b[r:])
    red = gramian.singular_perturbation(g, r)
    w = np.logspace(-2, 2, 40)
    assert rel(red.sys.freqresp(w), ref.freqresp(w)) < 1e-8


# ----------------------------------------------------------- order selection


def test_tol_selects_the_smallest_order(rng):
    g = random_system(rng, 20)
    s = gramian.hsv(g)
    tol = 2 * s[6:].sum() * 1.0001
    red = gramian.balanced_truncation(g, tol=tol)
    assert red.order == 6 and red.error_bound <= tol
    assert gramian.balanced_truncation(g, tol=0.0).order == 20
    assert gramian.balanced_truncation(g, tol=1e9).order == 0


@pytest.mark.parametrize(
    "kwargs, match",
    [({}, "exactly one"), ({"order": 2, "tol": 0.1}, "exactly one"), ({"order": -1}, "between 0 and"),
     ({"order": 99}, "between 0 and"), ({"order": 2.5}, "integer"), ({"tol": -1.0}, "nonnegative")],
)
def test_order_errors(rng, kwargs, match):
    with pytest.raises(ValueError, match=match):
        gramian.balanced_truncation(random_system(rng, 6), **kwargs)


def test_repeated_singular_value_is_not_split(rng):
    # G = diag(G1, G1): every Hankel singular value of G1 appears twice.
    one = random_system(rng, 4, 1, 1)
    z = np.zeros((4, 4))
    zb = np.zeros((4, 1))
    two = StateSpace(np.block([[one.A, z], [z, one.A]]), np.block([[one.B, zb], [zb, one.B]]),
                     np.block([[one.C, zb.T], [zb.T, one.C]]))
    s = gramian.hsv(two)
    assert np.allclose(s[0::2], s[1::2], rtol=1e-10)
    with pytest.raises(ValueError, match="splits the repeated.*use order 0 or 2"):
        gramian.balanced_truncation(two, 1)
    red = gramian.balanced_truncation(two, tol=2 * s[3:].sum() * 1.0001)  # order 3 would suffice
    assert red.order == 4


def test_non_minimal_system_is_truncated_safely(rng):
    g = random_system(rng, 6, 1, 1)
    # add 4 uncontrollable, unobservable states
    a = np.block([[g.A, np.zeros((6, 4))], [np.zeros((4, 6)), -np.diag([1.0, 2.0, 3.0, 4.0])]])
    big = StateSpace(a, np.vstack([g.B, np.zeros((4, 1))]), np.hstack([g.C, np.zeros((1, 4))]), g.D)
    red = gramian.balanced_truncation(big, 9)
    assert red.order == 6 and red.info["minimal_order"] == 6
    assert any("minimal" in w for w in red.info["warnings"])
    w = np.logspace(-2, 2, 20)
    assert rel(red.sys.freqresp(w), g.freqresp(w)) < 1e-8
    assert gramian.balanced_truncation(big, 9, method="balfree").order == 6


def test_unstable_system_names_the_alternatives():
    g = StateSpace(np.diag([-1.0, 0.5]), np.ones((2, 1)), np.ones((1, 2)))
    with pytest.raises(UnstableSystemError, match="unstable_bt.*shifted_bt.*lqg_bt"):
        gramian.balanced_truncation(g, 1)
    with pytest.raises(ValueError, match="stable"):
        gramian.hsv(g)


def test_accepts_other_libraries_systems(rng):
    control = pytest.importorskip("control")
    g = random_system(rng, 10)
    red = gramian.balanced_truncation(g.to_control(), 4)
    assert isinstance(red.sys, StateSpace)
    assert np.allclose(gramian.hsv((g.A, g.B, g.C)), gramian.hsv(g.to_scipy()))


# ----------------------------------------------------------- benchmark models


def benchmark(name):
    path = BENCHMARKS / f"{name}.mat"
    if not path.exists():
        pytest.skip(f"benchmark model {name}.mat not available")
    from gramian.io import load_model

    return load_model(path)


@pytest.mark.parametrize("name", ["build", "CDplayer", "heat-cont", "iss1R", "beam"])
def test_benchmark_hsv_against_slycot(name):
    g = benchmark(name)
    ref = slycot_hsv(g)
    ours = gramian.hsv(g)
    k = ref > 1e-10 * ref[0]  # the meaningful part
    assert np.allclose(ours[k], ref[k], rtol=1e-6)


def test_heat_cont_published_hsv():
    import scipy.io

    g = benchmark("heat-cont")
    published = scipy.io.loadmat(BENCHMARKS / "heat-cont.mat")["hsv"].ravel()
    ours = gramian.hsv(g)
    k = published > 1e-10 * published[0]
    assert np.allclose(ours[k], published[k], rtol=1e-6)


def test_repeated_value_definition_at_the_boundary():
    """One definition (the core's): both positive, relative difference ≤ REPEATED_RTOL;
    Python's order checks follow it exactly at the boundary."""
    from gramian import _core
    from gramian.reduction import REPEATED_RTOL, same_value, select_order

    inside, outside = 1.0 - 0.99 * REPEATED_RTOL, 1.0 - 1.01 * REPEATED_RTOL
    assert same_value(1.0, inside) and same_value(inside, 1.0)
    assert not same_value(1.0, outside)
    assert not same_value(0.0, 0.0) and not same_value(1e-20, 0.0) and not same_value(0.0, 1e-20)
    for a, b in [(1.0, inside), (1.0, outside), (0.0, 0.0), (2.0, 0.0), (1e-300, 1e-300)]:
        assert same_value(a, b) == _core.repeated_hsv(a, b)
    bound = lambda v, r: 2 * v[r:].sum()  # noqa: E731
    with pytest.raises(ValueError, match="splits the repeated"):
        select_order(np.array([2.0, 1.0, inside, 0.5]), 2, None, bound)
    assert select_order(np.array([2.0, 1.0, outside, 0.5]), 2, None, bound) == 2
    # Trailing zeros are not a repeated value: cutting between them is allowed.
    assert select_order(np.array([2.0, 1.0, 0.0, 0.0]), 3, None, bound) == 3


def test_balancing_free_reports_its_conditioning():
    """Campaign case (10⁴ run): a defective 14-state system at its minimal order, the
    last kept value σ₈ ≈ 5e-11 σ₁. Varga's Ti = (WᵀT)⁻¹Wᵀ has norm ≈ 1e8 there, so the
    balancing-free model is ~1e-9 σ₁ off on a dense grid while the bound is 8e-15 σ₁
    (the square-root method: 2e-14 σ₁). That is reported (cond_projection and a
    LinAlgWarning) and the grid error stays within the reported amplified rounding;
    at order 5 (σ₅ ≈ 6e-5 σ₁) there is no warning and the bound holds as is."""
    from strategies import build_case, grid_error

    c = build_case(seed=58081215, n=14, m=2, p=1, kind="defective", discrete=False,
                   structure="uncontrollable")
    g = (c.A, c.B, c.C, c.D)
    with pytest.warns(gramian.exceptions.LinAlgWarning, match="balancing-free projection"):
        red = gramian.balanced_truncation(c.given, 8, method="balfree")
    cond = red.info["cond_projection"]
    assert cond > 1e7 and any("balancing-free" in w for w in red.info["warnings"])
    r = red.sys
    err = grid_error(g, (r.A, r.B, r.C, r.D), None)
    sqrt = gramian.balanced_truncation(c.given, 8, method="sqrt").sys
    err_sqrt = grid_error(g, (sqrt.A, sqrt.B, sqrt.C, sqrt.D), None)
    assert err_sqrt <= red.error_bound + 1e-12 * red.hsv[0] < err
    assert err <= red.error_bound + 100 * np.finfo(float).eps * cond * red.hsv[0]
    quiet = gramian.balanced_truncation(c.given, 5, method="balfree")  # no warning (filter: error)
    r = quiet.sys
    assert grid_error(g, (r.A, r.B, r.C, r.D), None) <= quiet.error_bound * (1 + 1e-6)
    assert quiet.info["cond_projection"] < 1e6


def test_tail_bound_beyond_the_largest_float_is_inf():
    """Campaign case (10⁴ run, shifted_bt): Hankel values near 1e308 made ``2 Σ tail``
    overflow with a numpy RuntimeWarning; the bound is then ∞, without a warning."""
    from gramian.reduction import tail_bound

    big = np.array([1.5e308, 1e308, 1.0])
    assert tail_bound(big, 0) == np.inf and tail_bound(big, 2) == 2.0
