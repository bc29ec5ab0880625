"""Issue 9: the decoupling warning of additive_decomposition measures how much the
block-diagonalizing transformation amplifies the rounding errors of the parts
(through B and C), not cond(W) alone.

G = C (sI − A)⁻¹ B is evaluated in the given (well-conditioned, triangular)
coordinates with numpy; G_s + G_u of the decomposition is compared with it on a
frequency grid."""

import warnings

import numpy as np
import pytest

import gramian
from gramian.exceptions import LinAlgWarning


def _transfer(a, b, c, s):
    n = a.shape[0]
    return np.array([c @ np.linalg.solve(x * np.eye(n) - a, b) for x in s])


def _coupled(eta, b, c):
    """Stable pole −η and unstable +η coupled by 1 (‖Y‖ = 1/(2η)), plus −1."""
    a = np.array([[-eta, 1.0, 0.0], [0.0, eta, 0.0], [0.0, 0.0, -1.0]])
    return gramian.StateSpace(a, np.reshape(b, (3, 1)), np.reshape(c, (1, 3)))


def _error(sys, dec):
    s = 1j * np.logspace(-3, 3, 61)
    g = _transfer(sys.A, sys.B, sys.C, s)
    parts = _transfer(dec.stable.A, dec.stable.B, dec.stable.C, s) + \
        _transfer(dec.unstable.A, dec.unstable.B, dec.unstable.C, s)
    return np.abs(parts - g).max() / np.abs(g).max()


@pytest.mark.parametrize("b, c", [
    ([1.0, 0.0, 1.0], [1.0, 1.0, 1.0]),   # unstable mode unreachable: B₂ = 0
    ([1.0, 1.0, 1.0], [0.0, 1.0, 0.0]),   # stable modes unobservable: C₁ = 0
    ([1.0, 1e-12, 1.0], [1.0, 1.0, 1.0]),  # unstable mode barely reachable
])
def test_huge_coupling_that_b_and_c_do_not_see_is_silent_and_accurate(b, c):
    """cond(W) ≈ 2.5e11 (the old rule warned above 1e8), but the coupling block Y
    never meets B₂ and C₁ together: the parts are exact to rounding, and no
    warning."""
    sys = _coupled(1e-6, b, c)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dec = gramian.additive_decomposition(sys, margin=0.0)
    assert dec.info["decoupling_cond"] > 1e11
    assert dec.info["decoupling_amplification"] < 10
    assert not dec.info["warnings"]
    assert _error(sys, dec) < 1e-13


def test_coupling_that_reaches_b_and_c_warns_and_is_inaccurate():
    """η = 1e-6, B and C generic: G_s and G_u are each ≈ 5e5 times G and cancel;
    the parts lose about 5 digits. The warning fires, and the error measured
    independently confirms it."""
    sys = _coupled(1e-6, [1.0, 1.0, 1.0], [1.0, 1.0, 1.0])
    with pytest.warns(LinAlgWarning, match="amplifies the rounding errors"):
        dec = gramian.additive_decomposition(sys, margin=0.0)
    amp = dec.info["decoupling_amplification"]
    assert 1e5 < amp < 1e6
    err = _error(sys, dec)
    # the loss is real (far above a well-conditioned split's 1e-16) and within
    # the amplified rounding level the warning announces
    assert 10 * np.finfo(float).eps < err < 1e3 * np.finfo(float).eps * amp, err


def test_moderate_coupling_is_silent():
    """η = 1e-2: amplification ≈ 25; silent, 13 digits."""
    sys = _coupled(1e-2, [1.0, 1.0, 1.0], [1.0, 1.0, 1.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dec = gramian.additive_decomposition(sys, margin=0.0)
    assert 10 < dec.info["decoupling_amplification"] < 100
    assert _error(sys, dec) < 1e-13


def test_hopeless_coupling_raises():
    """η = 1e-15: cond(W) ≈ 2.5e29, the poles numerically equal: LinAlgError."""
    with pytest.raises(np.linalg.LinAlgError, match="ill-conditioned|numerically equal"):
        gramian.additive_decomposition(_coupled(1e-15, [1.0, 1.0, 1.0], [1.0, 1.0, 1.0]),
                                       margin=0.0)
