"""dominant_pole_truncation: paper 003 (Schur basis with pole retention).

Errors are measured independently of gramian.hinf_norm: a dense logarithmic
frequency grid (plus the pole frequencies) refined around its peaks by golden
section in numpy, and SLICOT AB13DD through slycot where it is installed.
"""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest
import scipy.signal as ss

import gramian
from gramian.cli import main
from gramian.exceptions import SingularEquationError, UnstableSystemError

HAVE_SLYCOT = importlib.util.find_spec("slycot") is not None

# Paper 003, section 3.1: the 6th-order H∞ controller of the balancing robot.
NUM_31 = [1275, 8.695e5, 5.151e5, 1.359e8, 2.435e7, 1.091e6]
DEN_31 = [1, 715.7, 2.355e4, 2.789e5, 3.802e6, 6.519e5, 2.872e4]

# Section 3.2 (Safonov–Chiang's 8th-order SISO example). As printed, D(s) has
# roots in the right half-plane. Recovered: the kept-mode frequencies of the
# printed reduced models (Tables 5, 7: ω² ≈ 0.3227, 15.53, 262.2 from the
# denominators of orders 2, 4, 6) and the printed s⁶ coefficient 390 and
# constant 1.472e5 give the fourth mode ω² ≈ 112; the symmetric functions of the
# four ω² then give the s⁴ coefficient 3.530e4 (printed 5.53e4: a misread digit)
# and the s² coefficient 4.674e5 (printed 4.674: a lost exponent). With those two
# corrections all roots are stable, lightly damped pairs at 0.568, 3.94, 10.58 and
# 16.19 rad/s, and the printed error tables are reproduced (below).
NUM_32 = [0.1209, 0.01874, 27.07, 2.077, 1505, 6.713, 2853]
DEN_32_PRINTED = [1, 0.3542, 390, 50.7, 5.53e4, 936.7, 4.674, 786.2, 1.472e5]
DEN_32 = [1, 0.3542, 390, 50.7, 3.53e4, 936.7, 4.674e5, 786.2, 1.472e5]


def _system(num, den):
    a, b, c, d = ss.tf2ss(num, den)
    return gramian.StateSpace(a, b, c, d)


def _response(s: gramian.StateSpace, w: np.ndarray) -> np.ndarray:
    """G(jω) for each ω, shape (len(w), p, m), by dense solves in numpy."""
    out = np.empty((w.size, s.p, s.m), dtype=complex)
    eye = np.eye(s.n)
    for k, wk in enumerate(w):
        if s.n:
            out[k] = s.C @ np.linalg.solve(1j * wk * eye - s.A, s.B) + s.D
        else:
            out[k] = s.D
    return out


def _sigma(g: gramian.StateSpace, h: gramian.StateSpace, w: np.ndarray) -> np.ndarray:
    diff = _response(g, w) - _response(h, w)
    return np.linalg.norm(diff, ord=2, axis=(1, 2))


def grid_error(g: gramian.StateSpace, h: gramian.StateSpace) -> float:
    """sup_ω σ_max(G(jω) − H(jω)) on a dense grid refined around its peaks."""
    poles = np.concatenate([g.poles(), h.poles()])
    scale = np.abs(poles[np.abs(poles) > 0])
    lo = np.log10(scale.min()) - 3 if scale.size else -3
    hi = np.log10(scale.max()) + 3 if scale.size else 3
    w = np.unique(np.concatenate([[0.0], np.logspace(lo, hi, 4000), np.abs(poles.imag)]))
    v = _sigma(g, h, w)
    best = v.max()
    for k in np.argsort(v)[-8:]:
        a, b = w[max(k - 1, 0)], w[min(k + 1, w.size - 1)]
        for _ in range(60):  # golden section on [a, b]
            x1, x2 = b - 0.618 * (b - a), a + 0.618 * (b - a)
            f1, f2 = _sigma(g, h, np.array([x1, x2]))
            if f1 > f2:
                b = x2
            else:
                a = x1
            best = max(best, f1, f2)
    return float(best)


def slycot_error(g: gramian.StateSpace, h: gramian.StateSpace) -> float:
    import slycot

    a = np.block([[g.A, np.zeros((g.n, h.n))], [np.zeros((h.n, g.n)), h.A]])
    b = np.vstack([g.B, h.B])
    c = np.hstack([g.C, -h.C])
    d = g.D - h.D
    n = a.shape[0]
    gpeak, _ = slycot.ab13dd("C", "I", "S", "D", n, g.m, g.p, a, np.eye(n), b, c, d)
    return float(gpeak)


def error(g, h) -> float:
    """The grid value, cross-checked with AB13DD when slycot is there."""
    e = grid_error(g, h)
    if HAVE_SLYCOT:
        # AB13DD on the error system (near pole–zero cancellations, poles from
        # 1e-2 to 7e2) agrees to about 1e-3; the grid value is an attained one.
        assert slycot_error(g, h) == pytest.approx(e, rel=2e-3, abs=1e-9)
    return e


@pytest.fixture(scope="module")
def controller():
    return _system(NUM_31, DEN_31)


def _match_poles(kept: np.ndarray, original: np.ndarray, rtol: float) -> None:
    """Every kept pole is an original pole to `rtol` (relative)."""
    for p in kept:
        dist = np.min(np.abs(original - p))
        assert dist <= rtol * abs(p), (p, dist)


# --- paper 003, section 3.1 -------------------------------------------------------


def test_order3_keeps_the_dominant_poles_exactly(controller):
    red = gramian.dominant_pole_truncation(controller, 3)
    original = np.roots(DEN_31)
    kept = red.sys.poles()
    _match_poles(kept, original, 1e-10)
    # the paper's printed poles (4 digits): −26.71, −3.5353 ± 13.9156i
    for p in (-26.71, -3.5353 + 13.9156j, -3.5353 - 13.9156j):
        assert np.min(np.abs(kept - p)) < 1e-3 * abs(p) + 2e-3
    # Safonov–Chiang moves them (Table 3: −26.6843, −3.5396 ± 13.912i)
    sc = gramian.schur_bt(controller, 3).sys.poles()
    for p in (-26.6843, -3.5396 + 13.912j, -3.5396 - 13.912j):
        assert np.min(np.abs(sc - p)) < 2e-3 * abs(p)
    for p in sc:
        assert np.min(np.abs(original - p)) > 1e-3
    # Table 1's order-3 model: (1275s² + 234.8s + 1.993e5)/(s³ + 33.78s² + 395s + 5506)
    num, den = ss.ss2tf(red.sys.A, red.sys.B, red.sys.C, red.sys.D)
    np.testing.assert_allclose(den, [1, 33.78, 395, 5506], rtol=2e-3)
    np.testing.assert_allclose(num[0][1:], [1275, 234.8, 1.993e5], rtol=2e-3)


@pytest.mark.parametrize(
    "order, ours, safonov_chiang",
    [(3, 1.7910, 1.7678), (1, 38.1419, 38.8756)],
)
def test_hinf_errors_against_tables_2_and_4(controller, order, ours, safonov_chiang):
    # The printed coefficients have four digits, so the errors agree to ~1e-3
    # (ours: 1.7923 and 38.1417); Safonov–Chiang's order-3 error reacts more to
    # that rounding (1.7582 against the printed 1.7678): 1 %.
    red = gramian.dominant_pole_truncation(controller, order)
    sc = gramian.schur_bt(controller, order)
    assert error(controller, red.sys) == pytest.approx(ours, rel=2e-3)
    assert error(controller, sc.sys) == pytest.approx(safonov_chiang, rel=1e-2)


def test_order1_is_the_printed_model(controller):
    red = gramian.dominant_pole_truncation(controller, 1)  # Table 1: 1006/(s + 26.71)
    assert red.sys.A[0, 0] == pytest.approx(-26.71, rel=1e-3)
    assert (red.sys.C @ red.sys.B)[0, 0] == pytest.approx(1006, rel=1e-3)


def test_order2_as_far_as_the_paper_allows(controller):
    # The paper's order-2 model (1130s + 247.6)/(s² + 30.25s + 94.43) has the poles
    # −26.71 and −3.535, the real part of the complex pair: it cut through a 2×2
    # Schur block. Pairs stay whole here, so order 2 keeps the most dominant block
    # (the pair, as at order 3) and its error can only be compared roughly with
    # Table 2's 37.24: both are of the size of the order-1 error, far above order 3's.
    np.testing.assert_allclose(np.sort(np.roots([1, 30.25, 94.43])), [-26.71, -3.535], rtol=2e-3)
    red = gramian.dominant_pole_truncation(controller, 2)
    assert red.info["block_sizes"] == [2]
    _match_poles(red.sys.poles(), np.roots(DEN_31), 1e-10)
    e2 = error(controller, red.sys)
    assert 0.9 * 37.2364 < e2 < 1.1 * 37.2364
    assert e2 > 10 * 1.7910


def test_orders_5_and_4_small(controller):
    # Tables 2/4 give 5.2e-5 and 4.4e-4 at orders 5 and 4. Those digits are not
    # reproducible from the printed data: the coefficients are rounded to four
    # digits and the controller has a near pole–zero cancellation at −0.08/−0.09,
    # so the slow modes' residues are at the rounding level of the data. Worse, in
    # the printed D(s) the two slow poles come out as the complex pair
    # −0.0865 ± 0.0127i, not real: order 4 then cannot keep one of them (pairs stay
    # whole) and keeps −681.74 instead, with an error of order 3's size.
    slow = np.roots(DEN_31)[np.abs(np.roots(DEN_31)) < 1]
    assert np.all(np.abs(slow.imag) > 1e-3)
    r5 = gramian.dominant_pole_truncation(controller, 5)
    assert error(controller, r5.sys) < 1e-3
    assert r5.error_bound < 1e-3
    r4 = gramian.dominant_pole_truncation(controller, 4)
    assert np.min(np.abs(r4.sys.poles() + 681.744)) < 1e-2
    r3 = gramian.dominant_pole_truncation(controller, 3)
    assert error(controller, r4.sys) == pytest.approx(error(controller, r3.sys), rel=5e-3)


def test_dominance_info_and_bound(controller):
    full = gramian.dominant_pole_truncation(controller, 6)
    dom = full.info["dominance"]
    assert full.info["block_sizes"] == [2, 1, 2, 1]
    assert np.all(np.diff(dom) < 0)  # chosen in decreasing dominance
    for r in (5, 3, 1):
        red = gramian.dominant_pole_truncation(controller, r)
        e = error(controller, red.sys)
        assert e <= red.error_bound * (1 + 1e-8)
        assert red.info["exact_bound"] >= e * (1 - 1e-8)


# --- paper 003, section 3.2 -------------------------------------------------------


def test_section_32_printed_data_are_unstable_and_the_recovery_is_stable():
    assert np.any(np.roots(DEN_32_PRINTED).real > 0)
    roots = np.roots(DEN_32)
    assert np.all(roots.real < 0)
    np.testing.assert_allclose(np.sort(np.abs(roots))[::2], [0.568, 3.941, 10.584, 16.19], rtol=1e-3)


@pytest.mark.parametrize("order, table6, table8", [(4, 0.0140, 0.0140), (2, 1.2822, 1.2822)])
def test_section_32_tables_6_and_8(order, table6, table8):
    # The odd orders of Tables 5–8 cut through 2×2 blocks (every pole is complex),
    # which this method refuses (see test_odd_order_of_an_all_complex_system).
    g = _system(NUM_32, DEN_32)
    red = gramian.dominant_pole_truncation(g, order)
    _match_poles(red.sys.poles(), np.roots(DEN_32), 1e-8)
    # the tables print 3–5 digits: half a unit of the last one
    tol = 0.5 * 10.0 ** (np.floor(np.log10(table6)) - 2) * 1.2
    assert error(g, red.sys) == pytest.approx(table6, abs=tol)
    assert error(g, gramian.schur_bt(g, order).sys) == pytest.approx(table8, abs=tol)


def test_section_32_order_6():
    # Table 8 (Safonov–Chiang) 0.0109 is reproduced. Table 6 (0.0109) is not: the
    # paper's order-6 model (denominator s⁶ + 0.3333s⁵ + 278s⁴ …, Σω² = 278) kept
    # the 16.19 rad/s mode; here its measure R_i (1.6e-4) is below the 10.58 rad/s
    # mode's (9.7e-4), so that one is kept and the error is 0.01395. The exact cost
    # of dropping the 16.19 rad/s pair (info['discarded_exact']) is 0.01395, which
    # R_i underestimates: its 2×2 block is far from normal in the transformed basis.
    g = _system(NUM_32, DEN_32)
    assert error(g, gramian.schur_bt(g, 6).sys) == pytest.approx(0.0109, rel=2e-2)
    red = gramian.dominant_pole_truncation(g, 6)
    e = error(g, red.sys)
    assert e == pytest.approx(0.01395, rel=2e-3)
    assert red.info["exact_bound"] == pytest.approx(e, rel=1e-3)
    assert not red.info["bound_applies"]
    assert red.info["paper_bound"] < e


# --- properties -------------------------------------------------------------------


def _random_stable(rng, n, m, p):
    a = rng.standard_normal((n, n))
    a -= (np.max(np.linalg.eigvals(a).real) + rng.uniform(0.1, 1.0)) * np.eye(n)
    return gramian.StateSpace(a, rng.standard_normal((n, m)), rng.standard_normal((p, n)),
                              rng.standard_normal((p, m)))


@pytest.mark.parametrize("seed", range(4))
def test_random_systems(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 14))
    g = _random_stable(rng, n, int(rng.integers(1, 3)), int(rng.integers(1, 3)))
    original = g.poles()
    for r in range(n + 1):
        try:
            red = gramian.dominant_pole_truncation(g, r)
        except ValueError as exc:  # only the pair rule may refuse an order
            assert "split a complex pole pair" in str(exc)
            continue
        assert red.order == r and red.sys.n == r
        if r == 0:
            continue
        _match_poles(red.sys.poles(), original, 1e-8)
        assert np.all(red.sys.poles().real < 0)
        tol = 1e-9 + 1e-13 * red.info["cond_factor"] ** 2
        np.testing.assert_allclose(red.Ti @ g.A @ red.T, red.sys.A, atol=tol * np.abs(g.A).max())
        np.testing.assert_allclose(red.Ti @ red.T, np.eye(r), atol=tol)
        np.testing.assert_allclose(red.Ti @ g.B, red.sys.B, atol=tol * np.abs(g.B).max() * n)
        np.testing.assert_allclose(g.C @ red.T, red.sys.C, atol=tol * np.abs(g.C).max() * n)
        # the reduced model's observability Gramian is I (Ãᵀ + Ã + C̃ᵀC̃ = 0)
        resid = red.sys.A.T + red.sys.A + red.sys.C.T @ red.sys.C
        assert np.abs(resid).max() <= tol * max(1.0, np.abs(red.sys.A).max())
        if r == n // 2:
            assert grid_error(g, red.sys) <= red.info["exact_bound"] * (1 + 1e-6)


def test_invariance_under_a_state_transformation():
    # Well separated dominance, so the choice cannot depend on the Schur ordering.
    rng = np.random.default_rng(7)
    poles = [-0.5, -1.0, -3.0, -8.0, -20.0]
    a0 = np.diag(poles)
    a0[2:4, 2:4] = [[-3.0, 6.0], [-6.0, -3.0]]
    b = np.array([[5.0], [0.01], [2.0], [1.5], [0.001]])
    c = np.array([[3.0, 0.02, 1.0, 1.0, 0.01]])
    g = gramian.StateSpace(a0, b, c)
    s = rng.standard_normal((5, 5)) + 5 * np.eye(5)
    si = np.linalg.inv(s)
    h = gramian.StateSpace(si @ a0 @ s, si @ b, c @ s)
    w = np.logspace(-2, 2, 50)
    for r in (1, 3):
        rg = gramian.dominant_pole_truncation(g, r)
        rh = gramian.dominant_pole_truncation(h, r)
        np.testing.assert_allclose(np.sort_complex(rg.sys.poles()), np.sort_complex(rh.sys.poles()), rtol=1e-9)
        np.testing.assert_allclose(_response(rg.sys, w), _response(rh.sys, w), rtol=1e-8, atol=1e-10)
        # the measures themselves depend on where the Schur form lists the poles
        # not yet chosen (as in the paper), the chosen blocks do not here
        assert rg.info["block_sizes"] == rh.info["block_sizes"]


def test_diagonal_system_is_modal_truncation():
    # For a diagonal A with distinct real poles the kept part is exactly the
    # partial-fraction sum of the kept poles (the Q-orthogonal complement makes
    # the discarded states drop out): the error is the sum of discarded residues.
    a = np.diag([-1.0, -2.0, -50.0])
    g = gramian.StateSpace(a, np.ones((3, 1)), np.ones((1, 3)))
    red = gramian.dominant_pole_truncation(g, 2)
    np.testing.assert_allclose(np.sort(red.sys.poles().real), [-2.0, -1.0], rtol=1e-12)
    assert red.error_bound >= grid_error(g, red.sys) * (1 - 1e-9)


# --- bad input --------------------------------------------------------------------


def test_unstable_system_names_the_alternatives():
    g = gramian.StateSpace(np.diag([-1.0, 0.5]), np.ones((2, 1)), np.ones((1, 2)))
    with pytest.raises(UnstableSystemError, match="unstable_bt.*shifted_bt"):
        gramian.dominant_pole_truncation(g, 1)


def test_odd_order_of_an_all_complex_system():
    g = _system(NUM_32, DEN_32)
    with pytest.raises(ValueError, match="split a complex pole pair.*order 2 or 4"):
        gramian.dominant_pole_truncation(g, 3)


@pytest.mark.parametrize("order", [-1, 7, 1.5, True, None])
def test_bad_order(controller, order):
    with pytest.raises(ValueError, match="order"):
        gramian.dominant_pole_truncation(controller, order)


def test_discrete_time_is_refused():
    g = gramian.StateSpace(np.diag([0.5, 0.2]), np.ones((2, 1)), np.ones((1, 2)), dt=1.0)
    with pytest.raises(ValueError, match="continuous-time"):
        gramian.dominant_pole_truncation(g, 1)


def test_unobservable_kept_mode():
    g = gramian.StateSpace(np.diag([-1.0, -2.0]), np.ones((2, 1)), np.array([[1.0, 0.0]]))
    red = gramian.dominant_pole_truncation(g, 1)  # the unobservable −2 has measure 0
    assert red.sys.poles()[0] == pytest.approx(-1.0)
    with pytest.raises(SingularEquationError, match="unobservable"):
        gramian.dominant_pole_truncation(g, 2)


def test_non_finite_input():
    g = (np.array([[np.nan]]), np.ones((1, 1)), np.ones((1, 1)))
    with pytest.raises(ValueError):
        gramian.dominant_pole_truncation(g, 1)


def test_cli(capsys):
    assert main(["reduce", "example:enns", "--order", "1", "--method", "dominant"]) == 0
    assert "dominant_pole_truncation" in capsys.readouterr().out
    assert main(["reduce", "example:enns", "--tol", "1e-2", "--method", "dominant"]) == 2
    assert "--order only" in capsys.readouterr().err


def test_example_script_prints_the_paper_models(tmp_path):
    """examples/schur_pole_retention.py runs and prints the order-1 model of section 3.1."""
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "examples" / "schur_pole_retention.py"
    out = subprocess.run([sys.executable, str(script), "--plot", str(tmp_path / "steps.png")],
                         capture_output=True, text=True, timeout=300, check=True).stdout
    assert "(+1006) / (+1 +26.71)" in out  # paper 003, Table 1, order 1
    assert "-26.7106" in out and (tmp_path / "steps.png").stat().st_size > 0
