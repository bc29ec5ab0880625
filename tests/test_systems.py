"""gramian.StateSpace and conversions from python-control / scipy.signal / tuples."""

import numpy as np
import pytest
import scipy.signal as sig

import gramian
from gramian import StateSpace, as_statespace

from conftest import random_matrix, stable_matrix


def test_shapes_and_defaults():
    s = StateSpace(-np.eye(3), np.ones((3, 2)), np.ones((4, 3)))
    assert (s.n, s.m, s.p) == (3, 2, 4)
    assert s.D.shape == (4, 2) and not s.D.any()
    assert s.dt is None and s.is_stable()


@pytest.mark.parametrize(
    "args, kwargs, match",
    [
        ((np.ones((2, 3)), np.ones((2, 1)), np.ones((1, 2))), {}, "A must be square"),
        ((-np.eye(2), np.ones((3, 1)), np.ones((1, 2))), {}, "B must have 2 rows"),
        ((-np.eye(2), np.ones((2, 1)), np.ones((1, 3))), {}, "C must have 2 columns"),
        ((-np.eye(2), np.ones((2, 1)), np.ones((1, 2)), np.ones((2, 2))), {}, "D must have shape"),
        ((-np.eye(2), np.ones((2, 1)), np.ones((1, 2))), {"dt": -1.0}, "dt must be"),
        ((-np.eye(2), np.ones((2, 1)), np.ones((1, 2))), {"dt": True}, "dt must be"),
        ((np.full((2, 2), np.nan), np.ones((2, 1)), np.ones((1, 2))), {}, "infs or NaNs"),
        ((-np.eye(2) * 1j, np.ones((2, 1)), np.ones((1, 2))), {}, "real"),
    ],
)
def test_bad_systems(args, kwargs, match):
    with pytest.raises(ValueError, match=match):
        StateSpace(*args, **kwargs)


def test_transfer_function_values(rng):
    a = stable_matrix(rng, 12)
    b, c, d = random_matrix(rng, 12, 2), random_matrix(rng, 3, 12), random_matrix(rng, 3, 2)
    s = StateSpace(a, b, c, d)
    for point in (0.3 + 2j, -0.1 + 0j, 5j):
        ref = c @ np.linalg.solve(point * np.eye(12) - a, b) + d
        assert np.allclose(s(point), ref, rtol=1e-12, atol=1e-12)
    w = np.array([0.0, 0.5, 10.0])
    resp = s.freqresp(w)
    assert resp.shape == (3, 3, 2)
    assert np.allclose(resp[1], s(0.5j))


def test_discrete_freqresp(rng):
    a = random_matrix(rng, 5) * 0.2
    s = StateSpace(a, np.ones((5, 1)), np.ones((1, 5)), dt=0.1)
    w = np.array([1.0, 7.0])
    z = np.exp(1j * w * 0.1)
    assert np.allclose(s.freqresp(w)[:, 0, 0], [s(zz)[0, 0] for zz in z])


def test_against_python_control(rng):
    control = pytest.importorskip("control")
    sys = control.rss(9, 2, 3, strictly_proper=False)
    ours = as_statespace(sys)
    w = np.logspace(-1, 1, 7)
    ref = np.moveaxis(sys.frequency_response(w).complex, -1, 0)
    assert np.allclose(ours.freqresp(w), ref, rtol=1e-10, atol=1e-12)
    back = ours.to_control()
    assert np.allclose(back.A, sys.A) and back.dt == 0
    tf = control.tf([1.0, 2.0], [1.0, 3.0, 2.0])
    assert np.allclose(as_statespace(tf)(1j), tf(1j))


def test_scipy_signal_interop():
    lti = sig.lti([1.0], [1.0, 2.0])  # 1 / (s + 2)
    s = as_statespace(lti)
    assert np.allclose(s(0.0), 0.5)
    ss = s.to_scipy()
    assert isinstance(ss, sig.StateSpace)
    d = sig.StateSpace(np.array([[0.5]]), np.array([[1.0]]), np.array([[1.0]]), np.array([[0.0]]), dt=0.1)
    sd = as_statespace(d)
    assert sd.dt == 0.1 and sd.is_stable()


def test_tuples_and_bad_objects():
    s = as_statespace(([[-1.0]], [[1.0]], [[2.0]]))
    assert np.allclose(s(0), 2.0)
    with pytest.raises(ValueError, match="tuple"):
        as_statespace(([[-1.0]], [[1.0]]))
    with pytest.raises(ValueError, match="cannot use"):
        as_statespace("not a system")


def test_poles_and_stability():
    s = StateSpace(np.diag([-1.0, 0.5]), np.ones((2, 1)), np.ones((1, 2)))
    assert not s.is_stable()
    assert np.allclose(np.sort(s.poles().real), [-1.0, 0.5])
    assert StateSpace(np.diag([0.5, -0.9]), np.ones((2, 1)), np.ones((1, 2)), dt=1.0).is_stable()
    assert gramian.StateSpace is StateSpace


def test_poles_of_a_badly_scaled_matrix_are_those_of_the_well_scaled_one():
    # Campaign recipe seed=21765885: a stable discrete system in coordinates scaled by
    # 10^±5.4; the Schur form of the given A is backward stable but its eigenvalues
    # were 15× off (spectral radius 13.9 instead of 0.905) before the balancing.
    rng = np.random.default_rng(21765885)
    a0 = rng.standard_normal((25, 25))
    a0 *= 0.9 / np.max(np.abs(np.linalg.eigvals(a0)))
    d = 10.0 ** rng.uniform(-5.4, 5.4, 25)
    a = a0 * d[None, :] / d[:, None]  # D⁻¹ A₀ D
    s = StateSpace(a, np.ones((25, 1)), np.ones((1, 25)), dt=1.0)
    ref = np.linalg.eigvals(a0)
    poles = s.poles()
    assert max(np.min(np.abs(poles - z)) for z in ref) <= 1e-12
    assert s.is_stable()
