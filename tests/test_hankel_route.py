"""``hankel_norm_approximation`` on the Gramian route (issue 14): ``solver=``
'auto' (certified sign function / squared Smith iteration, fallback to the
Schur path), 'schur', 'sign'.

On the sign and Smith routes the Gramian factors have rank k ≪ n, and the
all-pass construction runs on the balanced minimal realization of order ≤ k.
References: the Schur path (one real Schur form + Hammarling, an independent
algorithm), SLICOT ``AB09CD`` (ctrlsys) for the Hankel singular values and the
H∞ error, and transfer functions / H∞ errors evaluated with numpy on dense,
refined frequency grids (``conftest.dense_grid_hinf``; never our ``hinf_norm``).
"""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

import gramian
from gramian.exceptions import ConvergenceError
from gramian.systems import error_system

from conftest import dense_grid_hinf, stable_matrix
from test_sign_route import N_AUTO, hsv_gap, near_axis, sys_response
from test_smith_route import tustin, unit_circle_response


def random_system(seed, n, m, p):
    rng = np.random.default_rng(seed)
    a = stable_matrix(rng, n)
    return gramian.StateSpace(a, rng.standard_normal((n, m)), rng.standard_normal((p, n)),
                              rng.standard_normal((p, m)))


def ab09cd(sys, order):
    """SLICOT's AB09CD (ctrlsys): the reduced system and its Hankel singular values."""
    ctrlsys = pytest.importorskip("ctrlsys")
    dico = "C" if sys.dt is None else "D"
    mats = (np.array(x, dtype=float, order="F", copy=True) for x in (sys.A, sys.B, sys.C, sys.D))
    ar, br, cr, dr, nr, hsv, _, _, info = ctrlsys.ab09cd(dico, "N", "F", sys.n, sys.m, sys.p, order,
                                                         *mats, 0.0, 0.0)
    assert info == 0 and nr == order
    return gramian.StateSpace(ar[:nr, :nr], br[:nr], cr[:, :nr], dr, dt=sys.dt), np.asarray(hsv)


@pytest.mark.parametrize(("seed", "m", "p"), [(1, 2, 3), (2, 4, 4)])
def test_sign_and_schur_routes_agree(seed, m, p):
    sys = random_system(seed, N_AUTO, m, p)
    sign = gramian.hankel_norm_approximation(sys, 10, solver="sign")
    schur = gramian.hankel_norm_approximation(sys, 10, solver="schur")
    auto = gramian.hankel_norm_approximation(sys, 10)
    assert sign.info["gramian_method"] == auto.info["gramian_method"] == "sign"
    assert sign.info["gramian_fallback"] is None
    assert schur.info["gramian_method"] == "schur" and "sign_iterations" not in schur.info
    assert 1 <= sign.info["sign_iterations"] <= 16
    assert max(sign.info["sign_residuals"].values()) <= 1e-11
    # The all-pass step ran on the factors' rank, far below n.
    assert sign.info["minimal_order"] <= np.count_nonzero(sign.hsv) < N_AUTO // 2
    # Full-length values, the trailing ones exactly 0 and below the floor.
    assert sign.hsv.shape == (N_AUTO,)
    k = np.count_nonzero(sign.hsv)
    assert np.all(sign.hsv[k:] == 0) and np.all(schur.hsv[k:] <= sign.info["hsv_floor"])
    assert hsv_gap(sign.hsv, schur.hsv) <= 1e-8
    assert sign.info["compression_bound"] > 0 == schur.info["compression_bound"]
    assert sign.order == schur.order == 10
    w = np.logspace(-3, 3, 200)
    gs, gz = sys_response(sign.sys, w), sys_response(schur.sys, w)
    assert np.max(np.abs(gs - gz)) <= 1e-8 * np.max(np.abs(gz))
    assert sign.info["hankel_error"] == pytest.approx(schur.info["hankel_error"], rel=1e-8)
    # The bounds: the sign route's misses the values set to 0, its compression term covers them.
    assert schur.error_bound <= sign.error_bound * (1 + 1e-7)
    assert sign.error_bound <= schur.error_bound * (1 + 1e-7) + sign.info["compression_bound"]


@pytest.mark.parametrize("order", [0, 4, 10])
def test_error_within_the_bound_on_a_dense_grid(order):
    sys = random_system(7, N_AUTO, 3, 2)
    red = gramian.hankel_norm_approximation(sys, order, solver="sign")
    assert red.info["gramian_method"] == "sign"
    err = dense_grid_hinf(error_system(sys, red.sys))
    sigma = red.hsv[order]
    assert sigma * (1 - 1e-7) <= err <= red.error_bound
    assert err <= red.info["constructive_bound"] * (1 + 1e-8)
    assert red.info["hinf_error"] == pytest.approx(err, rel=1e-6)


def test_tol_selects_an_order_whose_bound_holds():
    sys = random_system(3, N_AUTO, 2, 2)
    values = gramian.hsv(sys, solver="schur")
    for tol in (1e-2 * values[0], 1e-6 * values[0]):
        red = gramian.hankel_norm_approximation(sys, tol=tol, solver="sign")
        ref = gramian.hankel_norm_approximation(sys, tol=tol, solver="schur")
        assert red.error_bound <= tol and red.order == ref.order
        assert dense_grid_hinf(error_system(sys, red.sys)) <= red.error_bound


def test_no_worse_than_ab09cd_on_the_sign_route():
    """MIMO (4 × 4, issue 9's requirement): the same Hankel singular values as
    AB09CD (≥ 1e-10·σ₁), and an H∞ error (refined dense grid) no larger than
    AB09CD's, both within Glover's bound."""
    sys = random_system(5, N_AUTO, 4, 4)
    r = 10
    ref, ref_hsv = ab09cd(sys, r)
    red = gramian.hankel_norm_approximation(sys, r)
    assert red.info["gramian_method"] == "sign"
    assert hsv_gap(red.hsv, ref_hsv) <= 1e-8
    ours = dense_grid_hinf(error_system(sys, red.sys))
    theirs = dense_grid_hinf(error_system(sys, ref))
    assert ours <= theirs * (1 + 1e-6)
    assert red.hsv[r] * (1 - 1e-7) <= ours <= red.error_bound


def test_fallback_near_the_axis():
    """A pair at −1e-9 ± 1j: 'auto' falls back to the Schur path (and says why),
    'sign' raises as balanced truncation does."""
    rng = np.random.default_rng(len("near_axis"))
    a = near_axis(rng, N_AUTO, -1e-9)
    sys = (a, rng.standard_normal((N_AUTO, 2)), rng.standard_normal((2, N_AUTO)))
    auto = gramian.hankel_norm_approximation(sys, 4)
    assert auto.info["gramian_method"] == "schur"
    reason = auto.info["gramian_fallback"]
    assert reason is not None and "imaginary axis" in reason, reason
    assert "sign_iterations" in auto.info and auto.info["compression_bound"] == 0
    schur = gramian.hankel_norm_approximation(sys, 4, solver="schur")
    np.testing.assert_array_equal(auto.hsv, schur.hsv)
    np.testing.assert_array_equal(auto.sys.A, schur.sys.A)
    with pytest.raises(ConvergenceError, match="did not converge"):
        gramian.hankel_norm_approximation(sys, 4, solver="sign")


def test_discrete_time_takes_the_smith_route():
    rng = np.random.default_rng(2)
    sys = tustin(rng, N_AUTO + 20, 1)
    smith = gramian.hankel_norm_approximation(sys, 6)
    schur = gramian.hankel_norm_approximation(sys, 6, solver="schur")
    assert smith.info["gramian_method"] == "smith" and smith.info["gramian_fallback"] is None
    assert "smith_iterations" in smith.info and smith.sys.dt == sys.dt
    assert hsv_gap(smith.hsv, schur.hsv) <= 1e-8
    theta = np.linspace(0, np.pi, 400)
    gs, gz = unit_circle_response(smith.sys, theta), unit_circle_response(schur.sys, theta)
    assert np.max(np.abs(gs - gz)) <= 1e-8 * np.max(np.abs(gz))
    ours = dense_grid_hinf(error_system(sys, smith.sys))
    assert smith.hsv[6] * (1 - 1e-7) <= ours <= smith.error_bound
    # No worse than AB09CD (DICO = 'D') on the unit circle (where ctrlsys is installed).
    if importlib.util.find_spec("ctrlsys") is not None:
        ref, ref_hsv = ab09cd(sys, 6)
        assert hsv_gap(smith.hsv, ref_hsv) <= 1e-8
        assert ours <= dense_grid_hinf(error_system(sys, ref)) * (1 + 1e-6)


@pytest.mark.parametrize("bad", ["fast", None, 1])
def test_bad_solver_is_a_value_error(bad):
    with pytest.raises(ValueError, match="solver must be 'auto', 'schur' or 'sign'"):
        gramian.hankel_norm_approximation(([[-1.0]], [[1.0]], [[1.0]]), 0, solver=bad)
