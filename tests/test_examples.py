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


def _loop_poles(g, k):
    """Closed-loop poles of u = −K y around G, from the loop's A assembled with numpy."""
    a = np.block([[g.A - g.B @ k.D @ g.C, -g.B @ k.C], [k.B @ g.C, k.A]])
    return np.linalg.eigvals(a)


# Table E.4: closed-loop poles of G with the thesis' weighted K_6 (upper half plane)
TABLE_E4 = np.array([-7.3074e-02 + 6.4415e-02j, -4.0331e-01 + 1.8681e-01j,
                     -1.4689e-02 + 7.6457e-01j, -2.0000e-02 + 9.9980e-01j,
                     -2.9580e-02 + 1.4082e+00j, -4.2471e-02 + 1.8470e+00j,
                     -6.5126e-02 + 3.2895e+00j])


def test_four_disk_k6_against_table_e4():
    """Our weighted K_6 against the thesis': the same compensator to a few per cent.

    The thesis prints K_6(0) = 0.0232 (the gain of its factored K_6 after Table V.2)
    and the closed-loop poles with K_6 (Table E.4).
    Agrees: the loop poles at the plant modes ω₁, ω₂, ω₃ within 0.3 %, all 14 within
    0.033 (absolute); the structure of Table V.3 (zero α_r ≈ α, the ω₁ zero pair with
    damping 1.5ζ, a pole pair |s| ≈ β₄ with ζ ≈ 0.85, a light pair near 3.3).
    Differs: K_6(0)/K_9(0) is 1.0106 here, 0.0232/0.0216 = 1.074 in the thesis; and the
    thesis' K_6 keeps K_9's pole at the plant zero z exactly (Table E.4: −0.02 ± 0.9998j
    to five digits), ours moves it to −0.0186 ± 0.9983j. Not explained by the weighting
    (input and output uncertainty give the same K_6 for this SISO loop; the other
    closed-loop maps S, T as weights match Table E.4 worse or destabilize), nor by the
    rounding of Table V.2 (each printed parameter moved by half a unit of its last
    digit: K_6(0)/K_9(0) stays within 1.0104 … 1.0110). The thesis' K_9 is the
    unprinted exact LQG design; its K_6 cannot be recomputed from the printed data.
    """
    g, k = examples.four_disk(), examples.four_disk_compensator()
    red = gramian.compensator_reduction(g, k, 6)
    assert red.info["closed_loop_stable"]
    k6 = red.sys
    ratio = k6(0.0)[0, 0].real / k(0.0)[0, 0].real
    assert k(0.0)[0, 0].real == pytest.approx(0.0216, rel=1e-12)
    assert ratio == pytest.approx(1.0106, abs=5e-4)
    assert abs(0.0232 / 0.0216 - ratio) > 0.05  # the unexplained 6 %
    poles = _loop_poles(g, k6)
    upper = np.sort_complex(poles[poles.imag > 1e-9])
    upper = upper[np.argsort(np.abs(upper))]
    assert len(upper) == 7 and np.all(poles.real < 0)
    assert np.abs(upper - TABLE_E4).max() < 0.035
    for j in (2, 4, 5):  # the plant modes ω₁, ω₂, ω₃
        assert abs(abs(upper[j]) / abs(TABLE_E4[j]) - 1) < 3e-3
    # the thesis keeps the pole at the plant zero exactly, ours does not
    assert abs(TABLE_E4[3] - complex(-0.02, np.sqrt(1 - 0.02**2))) < 1e-4
    assert abs(upper[3] - (-0.0186 + 0.9983j)) < 5e-4
    # rounding of Table V.2: each parameter moved by half a unit of its last printed digit
    params = {"gain": 0.0216, "alpha": 0.0503, "b1": 2.74, "b2": 2.87, "b3": 2.99,
              "b4": 0.521, "c1": 1.9, "c2": 1.2, "c3": 0.4}
    half = {"gain": 5e-5, "alpha": 5e-5, "b1": 5e-3, "b2": 5e-3, "b3": 5e-3, "b4": 5e-4,
            "c1": 0.05, "c2": 0.05, "c3": 0.05}

    def quad(w, c):
        return np.array([1.0, c * w, w * w]) / w**2

    def k9(p):
        ze = 0.02
        num = p["gain"] * np.polymul(np.polymul(np.polymul(
            [1 / p["alpha"], 1.0], quad(0.765, 2 * ze)), quad(1.41, 2 * ze)), quad(1.85, 2 * ze))
        den = np.polymul(np.polymul(np.polymul(np.polymul(
            quad(1.0, 2 * ze), quad(p["b1"], p["c1"])), quad(p["b2"], p["c2"])),
            quad(p["b3"], p["c3"])), [1 / p["b4"], 1.0])
        return examples.from_transfer_function(num, den)

    w = np.array([0.0, 0.3, 1.2, 2.5])
    np.testing.assert_allclose(k9(params)(1j * w), k(1j * w), rtol=1e-10)
    for key in params:
        for sign in (-1, 1):
            kk = k9({**params, key: params[key] + sign * half[key]})
            r = gramian.compensator_reduction(g, kk, 6)
            assert r.sys(0.0)[0, 0].real / kk(0.0)[0, 0].real == pytest.approx(ratio, abs=6e-4)
