"""Built-in example models reproduce the data printed in the papers."""

import gramian
import numpy as np
import pytest
from gramian import examples


def test_enns_transfer_function():
    """2(s + 2)/((s + 1)(s + 3)) pointwise."""
    g = examples.enns_simple()
    for s in (0.0, 1j, 2.0 + 3j):
        assert g(s)[0, 0] == pytest.approx(2 * (s + 2) / ((s + 1) * (s + 3)))


def test_flexible_arm_matches_table_1():
    """Paper 000 Table 1 poles and zeros."""
    g = examples.flexible_arm()
    assert g.n == 10
    poles = np.sort(np.abs(g.poles().imag))
    ref = [0, 0, 15.42, 15.42, 49.97, 49.97, 104.25, 104.25, 178.27, 178.27]
    assert np.allclose(poles, ref, atol=1e-8)
    assert np.allclose(g.poles().real, 0, atol=1e-8)
    for z in (11.18, 60.45, 149.27, 277.58, 445.35):  # zeros ±z
        assert abs(g(z)[0, 0]) < 1e-9 * abs(g(1.5 * z)[0, 0])
    assert not g.is_stable()


def test_robot_controller_matches_paper_003():
    """N(s)/D(s) of paper 003 pointwise."""
    g = examples.robot_controller()
    num = [1275.0, 8.695e5, 5.151e5, 1.359e8, 2.435e7, 1.091e6]
    den = [1.0, 715.7, 2.355e4, 2.789e5, 3.802e6, 6.519e5, 2.872e4]
    for s in (0.0, 1j, 30j, 5.0 - 2j):
        assert g(s)[0, 0] == pytest.approx(np.polyval(num, s) / np.polyval(den, s), rel=1e-10)
    assert g.is_stable()


@pytest.mark.parametrize("name", examples.names())
def test_every_example_builds(name):
    """Every registered example builds, finite; HSVs of the stable ones are ≥ 0."""
    g = examples.example(name)
    assert g.n > 0 and np.isfinite(g.A).all()
    if g.is_stable():
        assert np.all(gramian.hsv(g) >= 0)


def test_unknown_example():
    """An unknown name is a ValueError."""
    with pytest.raises(ValueError, match="unknown example"):
        examples.example("nope")


def _poly_tf(s, zeros_quads, zeros_lin, poles_quads, poles_lin, gain, extra_den=1.0):
    """Π normalized factors evaluated at `s` with numpy (the thesis' printed form)."""
    val = gain / extra_den
    for w, c in zeros_quads:
        val = val * (s * s + c * w * s + w * w) / w**2
    for a in zeros_lin:
        val = val * (s + a) / a
    for w, c in poles_quads:
        val = val / ((s * s + c * w * s + w * w) / w**2)
    for a in poles_lin:
        val = val / ((s + a) / a)
    return val


def test_four_disk_matches_table_v1():
    """G(s) of Table V.1, evaluated factor by factor, and its poles and zeros."""
    g = examples.four_disk()
    ze, w1, z, w2, a, w3, b = 0.02, 0.765, 1.0, 1.41, 4.84, 1.85, 5.65
    for s in (0.3j, 1j, 2.0 + 1j, 7j):
        ref = _poly_tf(s, [(z, 2 * ze), (b, -0.8)], [a], [(w1, 2 * ze), (w2, 2 * ze), (w3, 2 * ze)],
                       [], 1.0, extra_den=4 * s * s)
        assert g(s)[0, 0] == pytest.approx(ref, rel=1e-10)
    assert g.n == 8 and not g.is_stable()
    p = g.poles()
    assert np.sum(np.abs(p) < 1e-6) == 2  # the rigid-body double pole
    np.testing.assert_allclose(np.sort(np.abs(p[np.abs(p) > 1e-6]))[::2], [w1, w2, w3], rtol=1e-8)
    for zero in np.roots([1.0, -0.8 * b, b * b]):  # the non-minimum-phase pair
        assert abs(g(zero)[0, 0]) < 1e-9


def test_four_disk_compensator_matches_table_v2():
    """K_9(s) of Table V.2 (denominator factor read as (s² + 2ζzs + z²)/z²)."""
    k = examples.four_disk_compensator()
    ze, w1, z, w2, w3 = 0.02, 0.765, 1.0, 1.41, 1.85
    al, b1, b2, b3, b4 = 0.0503, 2.74, 2.87, 2.99, 0.521
    for s in (0.0, 0.3j, 1j, 2.0 + 1j):
        ref = _poly_tf(s, [(w1, 2 * ze), (w2, 2 * ze), (w3, 2 * ze)], [al],
                       [(z, 2 * ze), (b1, 1.9), (b2, 1.2), (b3, 0.4)], [b4], 0.0216)
        assert k(s)[0, 0] == pytest.approx(ref, rel=1e-10)
    assert k.n == 9 and k.is_stable()


def test_enns_third_order_and_targets():
    """Third-order plant and the closed loops H of the thesis' plant examples, pointwise."""
    g = examples.enns_third_order()
    for s in (0.0, 1j, 2.0 - 1j):
        ref = (s + 0.8) * (s + 2) / ((s + 1.5) * (s * s + 1.4 * s + 1))
        assert g(s)[0, 0] == pytest.approx(ref)
        assert examples.enns_third_order_target()(s)[0, 0] == pytest.approx(1 / (s + 1))
        assert examples.enns_simple_target()(s)[0, 0] == pytest.approx(0.5 / (s + 0.5))
        np.testing.assert_allclose(examples.c5a_target(0.1)(s), 0.1 / (s + 0.1) * np.eye(2))


def test_c5a_wing_table_v11():
    """The printed and corrected H differ only in the sign of H[0, 1]; Table V.10 poles."""
    g, printed = examples.c5a_wing(), examples.c5a_wing(as_printed=True)
    diff = g.C - printed.C
    assert diff[0, 1] == pytest.approx(2 * 0.2971) and np.count_nonzero(diff) == 1
    assert np.array_equal(g.A, printed.A) and np.array_equal(g.B, printed.B)
    assert g.A[0, 0] == -1.192e-01 and g.B[5, 1] == -2.683e06 and g.C[1, 5] == 2.642
    poles = np.sort_complex(np.linalg.eigvals(g.A))
    real = np.sort(poles[np.abs(poles.imag) < 1e-9].real)
    np.testing.assert_allclose(real, [-7.5, -6.0], atol=0.05)  # actuators
    examples.c5a_wing().C[0, 1] = 0.0  # a fresh copy each call
    assert examples.c5a_wing().C[0, 1] == 0.2971


@pytest.mark.parametrize("num, den", [
    ([2, 4], [1, 4, 3]),
    ([0.5], [1, 0.5]),
    ([1, 0], [1, 4, 4]),
    ([1, 2, 3], [2, 1, 1]),
    ([1275.0, 8.695e5, 5.151e5, 1.359e8, 2.435e7, 1.091e6],
     [1.0, 715.7, 2.355e4, 2.789e5, 3.802e6, 6.519e5, 2.872e4]),
])
def test_from_transfer_function_is_tf2ss(num, den):
    """The numpy canonical form has exactly scipy.signal.tf2ss's matrices."""
    import scipy.signal as ss

    g = examples.from_transfer_function(num, den)
    for ours, ref in zip((g.A, g.B, g.C, g.D), ss.tf2ss(num, den)):
        assert ours.shape == ref.shape and np.array_equal(ours, ref)


def test_from_transfer_function_rejects_improper():
    """An improper transfer function and a zero denominator are ValueErrors."""
    with pytest.raises(ValueError, match="improper"):
        examples.from_transfer_function([1, 0, 0], [1, 1])
    with pytest.raises(ValueError, match="den"):
        examples.from_transfer_function([1], [0, 0])
