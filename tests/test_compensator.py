"""compensator_reduction (Enns Table IV.1) against SLICOT SB16AD, numpy and scipy.

Loops are built from random plants and LQG controllers designed with scipy's
Riccati solvers, so the loop with the full controller is stable by construction.

Mapping to SB16AD: SLICOT closes the loop with positive feedback ``u = +K_s y``
and weights with ``V = (I − G K_s)⁻¹ G``. Our loop is ``u = −K y``, so
``K_s = −K`` (we pass ``(A_c, −B_c, C_c, −D_c)`` and negate the result's ``B``, ``D``);
then ``V = (I + G K)⁻¹ G = W``. SB16AD's ``WEIGHT='I'`` (right weight, error
``‖(K_s − K_sr) V‖``) is our ``uncertainty='input'``; ``WEIGHT='O'`` (left weight,
``‖V (K_s − K_sr)‖``) is our ``uncertainty='output'``. ``JOBC = JOBO = 'S'`` are
Enns' Gramians (our ``method='enns'``), ``'E'`` the enhanced ones (``'enhanced'``).
"""

import gramian
import numpy as np
import pytest
import scipy.linalg as sl
from gramian.examples import four_disk, four_disk_compensator

ctrlsys = pytest.importorskip("ctrlsys")


def lqg_loop(n, m, p, seed, *, unstable_plant=False, dt=None):
    """Random plant ``(A, B, C, 0)`` and its LQG controller ``K`` for ``u = −K y``."""
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((n, n))
    shift = np.max(np.linalg.eigvals(a).real) + (-0.3 if unstable_plant else 0.5)
    a -= shift * np.eye(n)
    b = rng.standard_normal((n, m))
    c = rng.standard_normal((p, n))
    if dt is not None:  # a discrete plant of the same kind: exact zero-order hold
        a = sl.expm(a * dt)
        b = rng.standard_normal((n, m))
        x = sl.solve_discrete_are(a, b, np.eye(n), np.eye(m))
        f = np.linalg.solve(np.eye(m) + b.T @ x @ b, b.T @ x @ a)
        y = sl.solve_discrete_are(a.T, c.T, np.eye(n), np.eye(p))
        lg = a @ y @ c.T @ np.linalg.inv(np.eye(p) + c @ y @ c.T)  # predictor gain
    else:
        x = sl.solve_continuous_are(a, b, np.eye(n), np.eye(m))
        f = b.T @ x
        y = sl.solve_continuous_are(a.T, c.T, np.eye(n), np.eye(p))
        lg = y @ c.T
    plant = gramian.StateSpace(a, b, c, np.zeros((p, m)), dt=dt)
    ctrl = gramian.StateSpace(a - b @ f - lg @ c, lg, f, np.zeros((m, p)), dt=dt)
    return plant, ctrl


def loop_a(g, k):
    """Closed-loop A of ``x' = A x + B u``, ``y = C x`` (D_G = 0), ``u = −K y``, assembled here."""
    assert np.allclose(g.D, 0)
    return np.block([
        [g.A - g.B @ k.D @ g.C, -g.B @ k.C],
        [k.B @ g.C, k.A],
    ])


def stable(eigs, dt):
    """Return whether all `eigs` are in the stability region of the time domain `dt`."""
    return bool(np.max(eigs.real) < 0) if dt is None else bool(np.max(np.abs(eigs)) < 1)


def sb16ad(g, k, order, weight, job="S"):
    """SB16AD reduction of our K (u = −K y), mapped back to our sign convention."""
    f = np.asfortranarray
    out = ctrlsys.sb16ad(
        "C" if g.dt is None else "D", job, job, "B", weight, "N", "F",
        g.n, g.m, g.p, k.n, order, 0.0 if g.dt is None else 1.0,
        f(g.A), f(g.B), f(g.C), f(g.D), f(k.A), f(-k.B), f(k.C), f(-k.D), 0.0, 0.0,
    )
    acr, bcr, ccr, dcr, ncr, ncs, hsvc, iwarn, info = out
    assert info == 0
    kr = gramian.StateSpace(acr[:ncr, :ncr], -bcr[:ncr], ccr[:, :ncr], -dcr, dt=g.dt)
    return kr, np.asarray(hsvc)[:ncs]


def grid(dt):
    """Return a dense frequency grid for the time domain `dt`."""
    return np.logspace(-3, 3, 400) if dt is None else np.linspace(0, np.pi / dt, 400)


def freq_close(k1, k2, dt, rtol=1e-6):
    """Assert equal frequency responses of two controllers, to `rtol` of the peak."""
    w = grid(dt)
    f1, f2 = k1.freqresp(w), k2.freqresp(w)
    scale = np.max(np.abs(f2))
    assert np.max(np.abs(f1 - f2)) <= rtol * scale


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("uncertainty,weight", [("input", "I"), ("output", "O")])
@pytest.mark.parametrize("method,job", [("enns", "S"), ("enhanced", "E")])
def test_matches_sb16ad_continuous(seed, uncertainty, weight, method, job):
    """Enns and enhanced Gramians: weighted HSVs and K_r agree with SB16AD (continuous)."""
    g, k = lqg_loop(8, 2, 3, seed)
    red = gramian.compensator_reduction(g, k, 4, uncertainty=uncertainty, method=method)
    kr, hsvc = sb16ad(g, k, 4, weight, job)
    big = hsvc > 1e-8 * hsvc[0]
    np.testing.assert_allclose(red.hsv[big], hsvc[big], rtol=1e-6)
    freq_close(red.sys, kr, None)
    assert red.order == 4 and red.sys.m == 3 and red.sys.p == 2


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("uncertainty,weight", [("input", "I"), ("output", "O")])
def test_matches_sb16ad_discrete(seed, uncertainty, weight):
    """Discrete-time loops: weighted HSVs and K_r agree with SB16AD."""
    g, k = lqg_loop(7, 2, 2, 100 + seed, dt=0.1)
    red = gramian.compensator_reduction(g, k, 3, uncertainty=uncertainty)
    kr, hsvc = sb16ad(g, k, 3, weight)
    big = hsvc > 1e-8 * hsvc[0]
    np.testing.assert_allclose(red.hsv[big], hsvc[big], rtol=1e-6)
    freq_close(red.sys, kr, 0.1)


def unstable_controller_loop():
    """First seed whose LQG controller (for an unstable plant) is itself unstable."""
    for seed in range(200):
        g, k = lqg_loop(8, 2, 2, 500 + seed, unstable_plant=True)
        if np.max(k.poles().real) > 1e-3 and np.min(np.abs(k.poles().real)) > 1e-3:
            return g, k
    pytest.skip("no unstable LQG controller among the generated loops")


@pytest.mark.parametrize("uncertainty,weight", [("input", "I"), ("output", "O")])
def test_unstable_controller_keeps_unstable_part_and_matches_sb16ad(uncertainty, weight):
    """An unstable LQG controller: unstable poles kept exactly, stable part as SB16AD."""
    g, k = unstable_controller_loop()
    n_u = int(np.sum(k.poles().real > 0))
    order = n_u + 3
    red = gramian.compensator_reduction(g, k, order, uncertainty=uncertainty)
    assert red.order == order and red.info["n_unstable"] == n_u
    # the unstable poles are kept exactly
    up = np.sort_complex(k.poles()[k.poles().real > 0])
    rp = red.sys.poles()
    np.testing.assert_allclose(np.sort_complex(rp[rp.real > 0]), up, rtol=1e-8)
    kr, hsvc = sb16ad(g, k, order, weight)
    big = hsvc > 1e-8 * hsvc[0]
    np.testing.assert_allclose(red.hsv[big], hsvc[big], rtol=1e-6)
    freq_close(red.sys, kr, None)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("uncertainty", ["input", "output"])
def test_closed_loop_stable_and_e_inf_on_grid(seed, uncertainty):
    """closed_loop_stable against numpy eigenvalues, E_inf against a dense grid."""
    g, k = lqg_loop(10, 2, 2, 20 + seed)
    for order in (1, 2, 4, 6):
        red = gramian.compensator_reduction(g, k, order, uncertainty=uncertainty)
        eigs = np.linalg.eigvals(loop_a(g, red.sys))
        assert red.info["closed_loop_stable"] == stable(eigs, None)
        # E_inf on a dense grid: W = (I + G K)^-1 G, error (K − K_r) W or W (K − K_r)
        w = np.concatenate([np.logspace(-3, 3, 3000), [red.info["E_inf_frequency"]]])
        w = w[np.isfinite(w)]
        s = 1j * w
        gg, kk, kr = g(s), k(s), red.sys(s)
        ww = np.linalg.solve(np.eye(2)[None] + gg @ kk, gg)
        e = (kk - kr) @ ww if uncertainty == "input" else ww @ (kk - kr)
        peak = np.max(np.linalg.norm(e, 2, axis=(1, 2)))
        assert peak <= red.info["E_inf"] * (1 + 1e-8)
        assert peak >= red.info["E_inf"] * (1 - 1e-6)
        if red.info["E_inf"] < 1:  # the robustness theorem of Table IV.1
            assert red.info["closed_loop_stable"]


@pytest.mark.parametrize("uncertainty", ["input", "output"])
def test_weighted_beats_unweighted_bt(uncertainty):
    """The closed-loop weighted E_inf is below that of plain BT in most cases."""
    wins = total = 0
    for seed in range(10):
        g, k = lqg_loop(10, 2, 2, 40 + seed)
        wt = gramian.interconnect.closed_loop_weighting(g, k)
        side = {"input_weight": wt} if uncertainty == "input" else {"output_weight": wt}
        for order in (2, 4):
            red = gramian.compensator_reduction(g, k, order, uncertainty=uncertainty)
            bt = gramian.balanced_truncation(k, order)
            e_bt = gramian.weighted_error(k, bt.sys, **side)[0]
            total += 1
            wins += red.info["E_inf"] < e_bt
    assert wins >= 0.7 * total


def test_info_and_fields():
    """Reduction fields, info from frequency_weighted_bt, closed-loop poles against numpy."""
    g, k = lqg_loop(6, 1, 1, 3)
    red = gramian.compensator_reduction(g, k, 3)
    assert red.method == "compensator_reduction/enns"
    assert red.info["uncertainty"] == "input"
    assert "stable" in red.info and "time_gramians" in red.info  # from frequency_weighted_bt
    np.testing.assert_allclose(red.Ti @ k.A @ red.T, red.sys.A, atol=1e-8 * np.abs(k.A).max())
    eigs = np.linalg.eigvals(loop_a(g, red.sys))
    np.testing.assert_allclose(np.sort_complex(red.info["closed_loop_poles"]),
                               np.sort_complex(eigs), rtol=1e-8, atol=1e-10)


def test_bad_input():
    """Each kind of bad input raises a ValueError saying which."""
    g, k = lqg_loop(5, 2, 3, 7)
    with pytest.raises(ValueError, match="controller must be 2×3"):
        gramian.compensator_reduction(g, (k.A, k.B[:, :2], k.C, k.D[:, :2]), 2)
    with pytest.raises(ValueError, match="order must be an integer in \\[0, 5\\]"):
        gramian.compensator_reduction(g, k, 6)
    with pytest.raises(ValueError, match="order"):
        gramian.compensator_reduction(g, k, -1)
    with pytest.raises(ValueError, match="same time domain"):
        kd = gramian.StateSpace(k.A * 0.01, k.B, k.C, k.D, dt=0.1)
        gramian.compensator_reduction(g, kd, 2)
    with pytest.raises(ValueError, match="uncertainty"):
        gramian.compensator_reduction(g, k, 2, uncertainty="both")
    with pytest.raises(ValueError, match="method"):
        gramian.compensator_reduction(g, k, 2, method="foo")
    # the positive-feedback controller (u = +K y convention by mistake): loop unstable
    bad = gramian.StateSpace(k.A, -k.B, k.C, k.D)
    if not stable(np.linalg.eigvals(loop_a(g, bad)), None):
        with pytest.raises(ValueError, match="full controller .* unstable"):
            gramian.compensator_reduction(g, bad, 2)
    # a destabilising static controller
    gs = gramian.StateSpace([[1.0]], [[1.0]], [[1.0]], [[0.0]])
    with pytest.raises(ValueError, match="unstable"):
        gramian.compensator_reduction(gs, ([[-1.0]], [[1.0]], [[0.1]], [[0.0]]), 0)
    # ill-posed loop: D_G D_K = -1
    g1 = gramian.StateSpace([[-1.0]], [[1.0]], [[1.0]], [[1.0]])
    k1 = gramian.StateSpace([[-2.0]], [[1.0]], [[1.0]], [[-1.0]])
    with pytest.raises(ValueError, match="ill posed"):
        gramian.compensator_reduction(g1, k1, 0)


def test_four_disk_thesis_chapter_v():
    """Thesis ch. V: order 6 weighted keeps the four-disk loop stable, BT never does."""
    g, k = four_disk(), four_disk_compensator()
    assert (g.n, k.n) == (8, 9)
    assert stable(np.linalg.eigvals(loop_a(g, k)), None)
    for uncertainty in ("input", "output"):
        red = gramian.compensator_reduction(g, k, 6, uncertainty=uncertainty)
        assert red.order == 6 and red.info["closed_loop_stable"]
        assert stable(np.linalg.eigvals(loop_a(g, red.sys)), None)
        assert red.info["E_inf"] < 1  # Table IV.1's sufficient condition holds
    # unweighted (internally balanced) truncation destabilises the loop at every order
    for order in range(1, 9):
        bt = gramian.balanced_truncation(k, order)
        assert not stable(np.linalg.eigvals(loop_a(g, bt.sys)), None), order


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("uncertainty", ["input", "output"])
@pytest.mark.parametrize("dt", [None, 0.2])
def test_e_inf_with_feedthrough_on_grid(seed, uncertainty, dt):
    """Proper plant and controller (D_G, D_K ≠ 0): E_inf against a dense numpy grid."""
    g, k = lqg_loop(6, 2, 3, 60 + seed, dt=dt)
    rng = np.random.default_rng(seed)
    g = gramian.StateSpace(g.A, g.B, g.C, 0.05 * rng.standard_normal((3, 2)), dt=dt)
    k = gramian.StateSpace(k.A, k.B, k.C, 0.05 * rng.standard_normal((2, 3)), dt=dt)
    red = gramian.compensator_reduction(g, k, 3, uncertainty=uncertainty)
    w = np.concatenate([grid(dt) if dt is None else np.linspace(0, np.pi / dt, 4000),
                        np.logspace(-3, 3, 3000) if dt is None else [],
                        [min(red.info["E_inf_frequency"], 1e6)]])
    s = 1j * w if dt is None else np.exp(1j * w * dt)
    gg, kk, kr = g(s), k(s), red.sys(s)
    ww = np.linalg.solve(np.eye(3)[None] + gg @ kk, gg)
    e = (kk - kr) @ ww if uncertainty == "input" else ww @ (kk - kr)
    peak = np.max(np.linalg.norm(e, 2, axis=(1, 2)))
    assert red.info["E_inf"] * (1 - 1e-6) <= peak <= red.info["E_inf"] * (1 + 1e-8)


@pytest.mark.parametrize("uncertainty", ["input", "output"])
def test_e_inf_against_the_plain_cascade_norm(uncertainty):
    """E_inf on the loop's Schur form against the plain cascade on a dense grid.

    The plain cascade ``(K − K_r) W`` / ``W (K − K_r)`` evaluated by numpy
    solves on a dense grid refined at the peak.
    """
    g, k = lqg_loop(12, 2, 2, 11)
    red = gramian.compensator_reduction(g, k, 5, uncertainty=uncertainty)
    w = gramian.interconnect.closed_loop_weighting(g, k)
    e = gramian.interconnect.difference(k, red.sys)
    err = (gramian.interconnect.series(w, e) if uncertainty == "input"
           else gramian.interconnect.series(e, w))
    peak = red.info["E_inf_frequency"]
    freqs = np.concatenate([np.logspace(-3, 3, 2000), peak * (1 + np.linspace(-1e-3, 1e-3, 41))])
    sv = [np.linalg.norm(err.C @ np.linalg.solve(1j * f * np.eye(err.n) - err.A, err.B)
                         + err.D, 2) for f in freqs]
    assert max(sv) <= red.info["E_inf"] * (1 + 1e-8)
    assert max(sv) >= red.info["E_inf"] * (1 - 1e-6)


def test_core_rejects_a_schur_form_of_another_matrix():
    """The core entries check a given Schur form (cheaply) and the uncertainty name."""
    from gramian import _core
    from gramian.compensator import _closed_loop, _tuple

    g, k = lqg_loop(6, 1, 1, 4)
    w, (t, z), poles, stable_loop = _closed_loop(g, k)
    assert stable_loop
    np.testing.assert_allclose(np.sort_complex(poles),
                               np.sort_complex(np.linalg.eigvals(loop_a(g, k))), rtol=1e-8)
    red = gramian.compensator_reduction(g, k, 3)
    args = (_tuple(g), _tuple(k), _tuple(red.sys))
    e, _ = _core.compensator_error(*args, (t, z), "input", False, 1e-10)
    assert e == pytest.approx(red.info["E_inf"], rel=1e-12)
    with pytest.raises(ValueError, match="not one: A Z"):
        _core.compensator_error(*args, (t + np.triu(np.ones_like(t)), z), "input", False, 1e-10)
    with pytest.raises(ValueError, match="quasi-upper-triangular"):
        _core.compensator_error(*args, (t + np.tril(np.ones_like(t), -2), z), "input", False,
                                1e-10)
    with pytest.raises(ValueError, match="Schur form T"):
        _core.compensator_error(*args, (t[:-1, :-1], z), "input", False, 1e-10)
    with pytest.raises(ValueError, match="uncertainty"):
        _core.compensator_error(*args, (t, z), "both", False, 1e-10)
    with pytest.raises(ValueError, match="input_weight.A"):
        _core.weighted_balancer(k.A, k.B, k.C, k.D, False, _tuple(w), None, "enns",
                                input_schur=(t, 2 * z))


@pytest.mark.parametrize("dt", [None, 0.1])
@pytest.mark.parametrize("uncertainty", ["input", "output"])
def test_loop_identity_gramian_against_scipy_cascade(uncertainty, dt):
    """Enns' P (Q) of the loop identity = the K block of scipy's dense cascade Gramian."""
    from gramian import _core
    from gramian.interconnect import closed_loop_weighting
    from gramian.linalg import schur

    g, k = lqg_loop(7, 2, 3, 42, dt=dt) if dt else lqg_loop(7, 2, 3, 42)
    w = closed_loop_weighting(g, k)
    t, z = schur(w.A)
    f = _core.loop_gramian_factor((g.A, g.B, g.C, g.D), (k.A, k.B, k.C, k.D), (t, z),
                                  uncertainty, dt is not None)
    # The cascade K·W (input) or W·K (output), assembled here with numpy.
    if uncertainty == "input":  # u -> W -> y -> K; states [x_K; x_W]
        a = np.block([[k.A, k.B @ w.C], [np.zeros((w.n, k.n)), w.A]])
        bc = np.vstack([k.B @ w.D, w.B])
        rhs = bc @ bc.T
    else:  # K -> W; states [x_K; x_W]
        a = np.block([[k.A, np.zeros((k.n, w.n))], [w.B @ k.C, w.A]])
        bc = np.hstack([w.D @ k.C, w.C])
        a, rhs = a.T, bc.T @ bc
    full = (sl.solve_continuous_lyapunov(a, -rhs) if dt is None
            else sl.solve_discrete_lyapunov(a, rhs))
    ref = full[: k.n, : k.n]
    np.testing.assert_allclose(f @ f.T, ref, rtol=0, atol=1e-10 * np.abs(ref).max())


@pytest.mark.parametrize("unstable_k", [False, True])
@pytest.mark.parametrize("uncertainty", ["input", "output"])
def test_loop_identity_matches_the_cascade_path(uncertainty, unstable_k):
    """The loop identity (default) against frequency_weighted_bt on the cascade."""
    from gramian.interconnect import closed_loop_weighting

    g, k = unstable_controller_loop() if unstable_k else lqg_loop(9, 2, 3, 7)
    k = gramian.StateSpace(k.A, 1e3 * k.B, 1e-3 * k.C, k.D)  # badly scaled: equilibrated
    order = 5
    red = gramian.compensator_reduction(g, k, order, uncertainty=uncertainty)
    assert red.info["loop_identity"]
    w = closed_loop_weighting(g, k)
    side = {"input_weight": w} if uncertainty == "input" else {"output_weight": w}
    ref = gramian.frequency_weighted_bt(k, order, solver="schur", **side)
    big = ref.hsv > 1e-8 * ref.hsv[0]
    np.testing.assert_allclose(red.hsv[big], ref.hsv[big], rtol=1e-8)
    freq_close(red.sys, ref.sys, None, rtol=1e-8)
    assert red.info["n_unstable"] == ref.info["n_unstable"]
    for key in ("time_loop", "time_reduction", "time_E_inf", "time_closed_loop_poles"):
        assert red.info[key] >= 0.0
