"""frequency_weighted_bt: SLICOT AB09ID parity, properties, WSL bound, bad input.

References are independent of gramian's own kernels: SLICOT AB09ID (through
the ``ctrlsys`` package), dense cascade Gramians from scipy.linalg, and
frequency responses evaluated with numpy on dense grids.
"""

import gramian
import numpy as np
import pytest
import scipy.linalg as sl
from gramian import StateSpace, balanced_truncation, frequency_weighted_bt


def rstable(n, m, p, rng, discrete=False):
    """Return a random stable (A, B, C, D)."""
    a = rng.standard_normal((n, n))
    if discrete:
        a *= 0.9 / max(abs(np.linalg.eigvals(a)))
    else:
        a -= (max(np.linalg.eigvals(a).real) + 0.5 + rng.random()) * np.eye(n)
    return a, rng.standard_normal((n, m)), rng.standard_normal((p, n)), rng.standard_normal((p, m))


def resp(sys, points):
    """G(s) at the given complex points with numpy, shape (k, p, m)."""
    a, b, c, d = sys.A, sys.B, sys.C, sys.D
    n = a.shape[0]
    pts = np.asarray(points, dtype=complex)
    rhs = np.broadcast_to(b, (len(pts),) + b.shape)
    x = np.linalg.solve(pts[:, None, None] * np.eye(n) - a, rhs)
    return c @ x + d


def points(discrete, k=400):
    w = np.logspace(-3, 3, k)
    return np.exp(1j * np.linspace(0, np.pi, k)) if discrete else 1j * w


def weighted_err(g, gr, wi, wo, discrete, k=4000):
    """max_ω σ_max(W_o (G − G_r) W_i) on a dense grid (numpy only)."""
    pts = points(discrete, k)
    e = resp(g, pts) - resp(gr, pts)
    if wi is not None:
        e = e @ resp(wi, pts)
    if wo is not None:
        e = resp(wo, pts) @ e
    return np.linalg.norm(e, 2, axis=(1, 2)).max()


def problem(seed, discrete, n=8, m=2, p=3, nv=3, pv=2, nw=2, mw=3):
    rng = np.random.default_rng(seed)
    dt = 1.0 if discrete else None
    g = StateSpace(*rstable(n, m, p, rng, discrete), dt=dt)
    wo = StateSpace(*rstable(nv, p, pv, rng, discrete), dt=dt)
    wi = StateSpace(*rstable(nw, mw, m, rng, discrete), dt=dt)
    return g, wi, wo


# ---------------------------------------------------------------- SLICOT AB09ID

def ab09id(g, wi, wo, nr, job):
    ctrlsys = pytest.importorskip("ctrlsys")
    f = np.asfortranarray
    sides = (wi is not None, wo is not None)
    weight = {(True, True): "B", (True, False): "R", (False, True): "L"}[sides]
    disc = g.dt is not None
    z = StateSpace(np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)))
    v = wo if wo is not None else z
    w = wi if wi is not None else z
    out = ctrlsys.ab09id(
        "D" if disc else "C", job, job, "B", weight, "N", "F",
        g.n, g.m, g.p, v.n if wo is not None else 0, v.p if wo is not None else 0,
        w.n if wi is not None else 0, w.m if wi is not None else 0, nr,
        1.0 if disc else 0.0, 0.0, 0.0,
        f(g.A), f(g.B), f(g.C), f(g.D), f(v.A), f(v.B), f(v.C), f(v.D),
        f(w.A), f(w.B), f(w.C), f(w.D), 0.0, 0.0,
    )
    ar, br, cr, dr = out[:4]
    hsv, nro, info = out[11], out[12], out[14]
    assert info == 0
    r = int(nro)
    return StateSpace(ar[:r, :r], br[:r], cr[:, :r], dr, dt=g.dt), np.asarray(hsv[: g.n])


def dense_reference_hsv(g, wi, wo, method):
    """Weighted HSVs from the dense cascade Gramians (scipy), modified as documented."""
    disc = g.dt is not None
    a, b, c, n = g.A, g.B, g.C, g.n

    def gram(aa, bb):  # aa X aa' - X + bb bb' = 0  or  aa X + X aa' + bb bb' = 0
        q = bb @ bb.T
        return sl.solve_discrete_lyapunov(aa, q) if disc else sl.solve_continuous_lyapunov(aa, -q)

    def leading(aa, bb, w, ctr):
        if w is None:
            return gram(aa, bb), None
        if ctr:
            abar = np.block([[aa, bb @ w.C], [np.zeros((w.n, n)), w.A]])
            bbar = np.vstack([bb @ w.D, w.B])
        else:  # observability of W_o G, as the controllability of the transposed cascade
            abar = np.block([[aa, bb @ w.B.T], [np.zeros((w.n, n)), w.A.T]])
            bbar = np.vstack([bb @ w.D.T, w.C.T])
        p11 = gram(abar, bbar)[:n, :n]
        x = p11 - aa @ p11 @ aa.T if disc else -(aa @ p11 + p11 @ aa.T)
        return p11, x

    def modified(aa, bb, w, ctr):
        p11, x = leading(aa, bb, w, ctr)
        if method == "enns" or x is None:
            return p11
        lam, u = np.linalg.eigh((x + x.T) / 2)
        tol = np.finfo(float).eps * max(abs(lam))
        if method == "enhanced":
            lam = np.where(lam > tol, lam, 0.0)
        else:
            lam = np.where(abs(lam) > tol, abs(lam), 0.0)
        xm = (u * lam) @ u.T
        return sl.solve_discrete_lyapunov(aa, xm) if disc else sl.solve_continuous_lyapunov(aa, -xm)

    p = modified(a, b, wi, True)
    q = modified(a.T, c.T, wo, False)
    return np.sort(np.sqrt(abs(np.linalg.eigvals(p @ q))))[::-1]


CASES = [(disc, side, meth, seed)
         for disc in (False, True)
         for side in ("input", "output", "both")
         for meth in ("enns", "enhanced")
         for seed in (0, 1)]


def _weights(wi, wo, side):
    return (wi if side in ("input", "both") else None, wo if side in ("output", "both") else None)


@pytest.mark.parametrize("discrete,side,method,seed", CASES)
def test_against_ab09id(discrete, side, method, seed):
    g, wi, wo = problem(seed, discrete)
    wi, wo = _weights(wi, wo, side)
    nr = 4
    red = frequency_weighted_bt(g, nr, input_weight=wi, output_weight=wo, method=method)
    ref_sys, ref_hsv = ab09id(g, wi, wo, nr, "S" if method == "enns" else "E")
    if discrete and method == "enhanced" and wo is not None:
        # ctrlsys' AB09ID departs here (discrete time, JOBO = 'E'): its weighted
        # HSVs differ by ~1e-2 from the documented construction (Y = Q11 − Aᵀ Q11 A,
        # its PSD part, then Aᵀ Q A − Q + Y₊ = 0), which the dense scipy reference
        # below reproduces to roundoff, as AB09ID itself does in continuous time
        # and for JOBC = 'E' in discrete time. Compare with that reference instead.
        # Not a different formula: SLICOT's Fortran AB09IY forms exactly this Y
        # (MB01WD, DICO = 'D', TRANS = 'N', alpha = −1) and Q (SB03OU). The fault is
        # in ctrlsys' C translation of that branch: ctrlsys.ab09iy's Q is off by 5e-2
        # there (Q − AᵀQA has rank 4, Y₊ rank 3), while its mb01wd and sb03ou give
        # the documented values to 1e-15, as ab09iy does in its 7 other cases.
        ref_hsv = dense_reference_hsv(g, wi, wo, method)
        keep = ref_hsv > 1e-8 * ref_hsv[0]
        np.testing.assert_allclose(red.hsv[keep], ref_hsv[keep], rtol=1e-6)
        return
    keep = ref_hsv > 1e-8 * ref_hsv[0]
    np.testing.assert_allclose(red.hsv[keep], ref_hsv[keep], rtol=1e-6)
    assert ref_sys.n == red.order == nr
    pts = points(discrete)
    ours, theirs = resp(red.sys, pts), resp(ref_sys, pts)
    scale = max(np.linalg.norm(x, 2) for x in theirs)
    assert max(np.linalg.norm(x, 2) for x in ours - theirs) <= 1e-6 * scale


@pytest.mark.parametrize("discrete", [False, True])
@pytest.mark.parametrize("method", ["enns", "enhanced", "wsl"])
def test_against_dense_cascade(discrete, method):
    g, wi, wo = problem(7, discrete)
    red = frequency_weighted_bt(g, 3, input_weight=wi, output_weight=wo, method=method)
    ref = dense_reference_hsv(g, wi, wo, method)
    np.testing.assert_allclose(red.hsv, ref, rtol=1e-8, atol=1e-10 * ref[0])


# ---------------------------------------------------------------- properties

def test_unweighted_equals_balanced_truncation():
    for discrete in (False, True):
        g, _, _ = problem(3, discrete)
        for method in ("enns", "enhanced", "wsl"):
            red = frequency_weighted_bt(g, 4, method=method)
            bt = balanced_truncation(g, 4)
            np.testing.assert_allclose(red.hsv, bt.hsv, rtol=1e-9, atol=1e-12 * bt.hsv[0])
            pts = points(discrete)
            np.testing.assert_allclose(resp(red.sys, pts), resp(bt.sys, pts), rtol=1e-8, atol=1e-10)
        assert frequency_weighted_bt(g, 4, method="wsl").error_bound == pytest.approx(
            bt.error_bound, rel=1e-9)


def test_weighted_error_below_plain_bt():
    """W = s/(s+2)² on both sides: FW-BT beats BT on the weighted error (dense grid)."""
    w = StateSpace(np.array([[-2.0, 1.0], [0.0, -2.0]]), np.array([[0.0], [1.0]]),
                   np.array([[1.0, 0.0]]), np.zeros((1, 1)))
    w = StateSpace(w.A, w.B, np.array([[-2.0, 1.0]]), np.zeros((1, 1)))  # s/(s+2)²
    s0 = 0.7j
    np.testing.assert_allclose(resp(w, [s0])[0, 0, 0], s0 / (s0 + 2) ** 2)
    better = 0
    for seed in range(5):
        rng = np.random.default_rng(100 + seed)
        g = StateSpace(*rstable(12, 1, 1, rng))
        for r in (3, 5):
            fw = frequency_weighted_bt(g, r, input_weight=w, output_weight=w)
            bt = balanced_truncation(g, r)
            e_fw = weighted_err(g, fw.sys, w, w, False)
            e_bt = weighted_err(g, bt.sys, w, w, False)
            better += e_fw < e_bt
    assert better >= 9  # all but at most one of the ten cases


def test_invariance_under_state_transformations():
    """Enns: invariant under any state transformation of G and of the weights.

    'enhanced'/'wsl' modify X by its eigendecomposition, which commutes with
    orthogonal transformations only: invariant under orthogonal ones of G and any
    of the weights (whose coordinates X does not depend on).
    """
    for discrete in (False, True):
        g, wi, wo = problem(11, discrete)
        rng = np.random.default_rng(5)

        def transformed(s, orthogonal=False):
            t = rng.standard_normal((s.n, s.n)) + 3 * np.eye(s.n)
            if orthogonal:
                t = np.linalg.qr(t)[0]
            ti = np.linalg.inv(t)
            return StateSpace(ti @ s.A @ t, ti @ s.B, s.C @ t, s.D, dt=s.dt)

        for method in ("enns", "enhanced", "wsl"):
            ref = frequency_weighted_bt(g, 3, input_weight=wi, output_weight=wo, method=method)
            other = frequency_weighted_bt(transformed(g, method != "enns"), 3,
                                          input_weight=transformed(wi),
                                          output_weight=transformed(wo), method=method)
            np.testing.assert_allclose(other.hsv, ref.hsv, rtol=1e-7, atol=1e-10 * ref.hsv[0])
            pts = points(discrete)
            np.testing.assert_allclose(resp(other.sys, pts), resp(ref.sys, pts), rtol=1e-6,
                                       atol=1e-8 * np.abs(resp(ref.sys, pts)).max())
            if method == "wsl":
                assert other.error_bound == pytest.approx(ref.error_bound, rel=1e-7)


# Found by a seed search over rstable(6, 1, 1) plants with rstable(2, 1, 1) weights
# on both sides (seed → order at which Enns' model is unstable).
UNSTABLE_ENNS = [(False, 2, 2), (False, 72, 1), (True, 34, 1), (True, 64, 2)]


@pytest.mark.parametrize("discrete,seed,r", UNSTABLE_ENNS)
def test_stable_variants_where_enns_is_unstable(discrete, seed, r):
    rng = np.random.default_rng(seed)
    dt = 1.0 if discrete else None
    g = StateSpace(*rstable(6, 1, 1, rng, discrete), dt=dt)
    wi = StateSpace(*rstable(2, 1, 1, rng, discrete), dt=dt)
    wo = StateSpace(*rstable(2, 1, 1, rng, discrete), dt=dt)

    def stable(red):  # numpy eigenvalues, not the function's own flag
        ev = np.linalg.eigvals(red.sys.A)
        return bool(np.all(abs(ev) < 1) if discrete else np.all(ev.real < 0))

    enns = frequency_weighted_bt(g, r, input_weight=wi, output_weight=wo)
    assert not stable(enns) and enns.info["stable"] is False
    for method in ("enhanced", "wsl"):
        red = frequency_weighted_bt(g, r, input_weight=wi, output_weight=wo, method=method)
        assert stable(red) and red.info["stable"] is True


@pytest.mark.parametrize("discrete", [False, True])
@pytest.mark.parametrize("side", ["input", "output", "both"])
def test_wsl_bound_holds(discrete, side):
    for seed in range(3):
        g, wi, wo = problem(20 + seed, discrete)
        wi, wo = _weights(wi, wo, side)
        for r in (2, 5):
            red = frequency_weighted_bt(g, r, input_weight=wi, output_weight=wo, method="wsl")
            assert red.error_bound is not None
            err = weighted_err(g, red.sys, wi, wo, discrete)
            assert err <= red.error_bound * (1 + 1e-8)
            assert red.info["stable"]


def test_enns_and_enhanced_have_no_bound():
    g, wi, wo = problem(1, False)
    for method in ("enns", "enhanced"):
        assert frequency_weighted_bt(g, 3, input_weight=wi, method=method).error_bound is None


def test_tol_selects_order():
    g, wi, wo = problem(2, False)
    full = frequency_weighted_bt(g, 8, input_weight=wi, output_weight=wo, method="wsl")
    r = 3
    factors = full.info["wsl_factors"]
    tol = 2 * full.hsv[r:].sum() * factors["input"] * factors["output"]
    red = frequency_weighted_bt(g, input_weight=wi, output_weight=wo, method="wsl",
                                tol=tol * 1.0001)
    assert red.order <= r and red.error_bound <= tol * 1.0001
    red = frequency_weighted_bt(g, input_weight=wi, tol=2 * full.hsv.sum())
    assert red.order == 0


def test_siso_weight_broadcasts_over_channels():
    g, _, _ = problem(4, False)  # 2 inputs, 3 outputs
    w = StateSpace([[-1.0]], [[1.0]], [[2.0]], [[0.5]])
    red = frequency_weighted_bt(g, 4, input_weight=w, output_weight=w)
    wi = StateSpace(np.kron(np.eye(2), w.A), np.kron(np.eye(2), w.B), np.kron(np.eye(2), w.C),
                    np.kron(np.eye(2), w.D))
    wo = StateSpace(np.kron(np.eye(3), w.A), np.kron(np.eye(3), w.B), np.kron(np.eye(3), w.C),
                    np.kron(np.eye(3), w.D))
    ref = frequency_weighted_bt(g, 4, input_weight=wi, output_weight=wo)
    np.testing.assert_allclose(red.hsv, ref.hsv, rtol=1e-10)


def test_unstable_plant_keeps_unstable_part():
    rng = np.random.default_rng(8)
    a, b, c, d = rstable(8, 1, 1, rng)
    a = sl.block_diag(a, np.array([[0.5, 1.0], [0.0, 2.0]]))
    b = np.vstack([b, [[1.0], [1.0]]])
    c = np.hstack([c, [[1.0, -1.0]]])
    g = StateSpace(a, b, c, d)
    w = StateSpace([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    red = frequency_weighted_bt(g, 5, input_weight=w, method="wsl")
    assert red.order == 5 and red.sys.n == 5 and red.info["n_unstable"] == 2
    ev = np.linalg.eigvals(red.sys.A)
    np.testing.assert_allclose(np.sort(ev[ev.real > 0].real), [0.5, 2.0], rtol=1e-10)
    # The error is the stable part's: the WSL bound holds on a grid.
    assert weighted_err(g, red.sys, w, None, False) <= red.error_bound * (1 + 1e-8)
    assert red.info["stable"] is False
    with pytest.raises(ValueError, match="unstable poles"):
        frequency_weighted_bt(g, 1, input_weight=w)


# ---------------------------------------------------------------- bad input

def test_bad_weights():
    g, wi, wo = problem(0, False)
    unstable = StateSpace([[1.0]], [[1.0]], [[1.0]], [[0.0]])
    with pytest.raises(ValueError, match="input_weight must be stable"):
        frequency_weighted_bt(g, 3, input_weight=unstable)
    with pytest.raises(ValueError, match="output_weight must be stable"):
        frequency_weighted_bt(g, 3, output_weight=unstable)
    w3 = StateSpace([[-1.0]], [[1.0]], np.ones((3, 1)), np.zeros((3, 1)))  # 1 input, 3 outputs
    with pytest.raises(ValueError, match="input_weight has 3 outputs but the system has 2 inputs"):
        frequency_weighted_bt(g, 3, input_weight=w3)
    with pytest.raises(ValueError, match="output_weight has 1 inputs but the system has 3 outputs"):
        frequency_weighted_bt(g, 3, output_weight=w3)
    with pytest.raises(ValueError, match="time domain"):
        frequency_weighted_bt(g, 3, input_weight=StateSpace(wi.A * 0.1, wi.B, wi.C, wi.D, dt=1.0))
    with pytest.raises(ValueError, match="method"):
        frequency_weighted_bt(g, 3, input_weight=wi, method="lin-chiu")
    with pytest.raises(ValueError, match="exactly one"):
        frequency_weighted_bt(g, input_weight=wi)
    with pytest.raises(ValueError, match="NaN"):
        frequency_weighted_bt(g, 3, input_weight=StateSpace(wi.A, wi.B, wi.C, wi.D * np.nan))


def test_improper_weight():
    control = pytest.importorskip("control")
    g, _, _ = problem(0, False, m=1, p=1)
    with pytest.raises(ValueError, match="input_weight must be a proper system"):
        frequency_weighted_bt(g, 3, input_weight=control.tf([1.0, 1.0], [1.0]))


def test_accepts_other_system_types():
    control = pytest.importorskip("control")
    g, wi, wo = problem(0, False, m=1, p=1, mw=1, pv=1)
    w = control.tf([1.0], [1.0, 2.0])
    red = frequency_weighted_bt(g.to_control(), 3, input_weight=w,
                                output_weight=(wo.A, wo.B, wo.C, wo.D))
    assert isinstance(red.sys, gramian.StateSpace) and red.order == 3


@pytest.mark.parametrize("method", ["enns", "enhanced"])
def test_against_ab09id_larger(method):
    """Compare with AB09ID at n = 60 with 4th-order weights.

    The small weighted HSVs (down to 1e-8·σ₁) agree too, since the Gramians enter
    the SVD as factors.
    """
    rng = np.random.default_rng(42)
    a = rng.standard_normal((60, 60)) / np.sqrt(60)
    a -= (max(np.linalg.eigvals(a).real) + 0.5) * np.eye(60)
    g = StateSpace(a, rng.standard_normal((60, 2)), rng.standard_normal((2, 60)))
    wi = StateSpace(*rstable(4, 2, 2, rng))
    wo = StateSpace(*rstable(4, 2, 2, rng))
    red = frequency_weighted_bt(g, 10, input_weight=wi, output_weight=wo, method=method)
    ref_sys, ref_hsv = ab09id(g, wi, wo, 10, "S" if method == "enns" else "E")
    keep = ref_hsv > 1e-8 * ref_hsv[0]
    assert keep.sum() >= 15
    np.testing.assert_allclose(red.hsv[keep], ref_hsv[keep], rtol=1e-6)
    pts = points(False)
    ours, theirs = resp(red.sys, pts), resp(ref_sys, pts)
    scale = np.linalg.norm(theirs, 2, axis=(1, 2)).max()
    assert np.linalg.norm(ours - theirs, 2, axis=(1, 2)).max() <= 1e-6 * scale


@pytest.mark.parametrize("discrete", [False, True])
@pytest.mark.parametrize("method", ["enns", "enhanced"])
def test_given_weight_schur_forms_give_the_same_result(discrete, method):
    """A given Schur form of each weight gives the same result as none.

    The core reuses it (the output one flipped for the dual): the same Hankel
    values and reduced model as when it computes the form itself, and AB09ID's.
    """
    from gramian import _core, linalg

    g, wi, wo = problem(5, discrete)
    parts = lambda s: (s.A, s.B, s.C, s.D)  # noqa: E731
    plain = _core.weighted_balancer(*parts(g), discrete, parts(wi), parts(wo), method)[0]
    forms = (linalg.schur(wi.A), linalg.schur(wo.A))
    given = _core.weighted_balancer(*parts(g), discrete, parts(wi), parts(wo), method,
                                    input_schur=forms[0], output_schur=forms[1])[0]
    np.testing.assert_allclose(given.hsv(), plain.hsv(), rtol=1e-10, atol=1e-14 * plain.hsv()[0])
    if discrete and method == "enhanced":  # ctrlsys' AB09ID departs (test_against_ab09id)
        ref = dense_reference_hsv(g, wi, wo, method)
    else:
        _, ref = ab09id(g, wi, wo, 3, "S" if method == "enns" else "E")
    keep = ref > 1e-8 * ref[0]
    np.testing.assert_allclose(np.asarray(given.hsv())[: len(ref)][keep], ref[keep], rtol=1e-6)
    ra, rb = plain.truncate(3, "sqrt"), given.truncate(3, "sqrt")
    z = np.exp(1j * np.linspace(0.1, 3, 7)) if discrete else 1j * np.logspace(-1, 1, 7)
    for s in z:
        h = [r[2] @ np.linalg.solve(s * np.eye(3) - r[0], r[1]) + r[3] for r in (ra, rb)]
        np.testing.assert_allclose(h[1], h[0], rtol=1e-8, atol=1e-10)
