"""Generated-input campaign: every public function on hostile but fair inputs.

Each call either raises a documented exception (ValueError, a numpy LinAlgError
subclass; never gramian's InternalError, never anything else) or returns a result
that passes its property check against an independent reference (numpy / scipy):
residuals relative to the problem's scale, orthogonality, stability where it is
promised, error bounds measured on a dense frequency grid, invariances. A refusal
of a solvable, well-conditioned problem is a failure too.

CI runs a small derandomized budget; ``GRAMIAN_CAMPAIGN_EXAMPLES=10000`` runs the
long campaign and prints the outcome classes (see tests/README.md). The ranges are
restricted only by the ``KNOWN_*`` constants of ``strategies.py`` (issue 9).
"""

from __future__ import annotations

import json
import os
import sys
import warnings

import numpy as np
import pytest
import scipy.linalg as sla
from hypothesis import assume, given
from hypothesis import strategies as st

import gramian
from gramian import linalg
from gramian.exceptions import LinAlgError, UnstableSystemError

from strategies import (
    EPS,
    FULL_SCALE_LIMIT,
    KNOWN_H2_SCALE_LIMIT,
    KNOWN_ARE_SCALE_LIMIT,
    KNOWN_CARE_SCALE_LIMIT,
    KNOWN_COMPLEX_SCALE_LIMIT,
    KNOWN_DARE_WIDE_B_LIMIT,
    KNOWN_HINF_MIN_IO,
    KNOWN_LQG_ILL_RTOL,
    KNOWN_SCALE_LIMIT,
    LARGE_BUDGET,
    MAX_N,
    OUTCOMES,
    axis_points,
    call,
    evaluation_noise,
    campaign_settings,
    clip_tiny,
    dress,
    dtypes_any,
    dtypes_real,
    entry_styles,
    exponents,
    grid_error,
    is_stable,
    layouts,
    orders,
    raw_matrix,
    safe_norm,
    seeds,
    sigma_max,
    spectrum_matrix,
    similarity,
    systems,
    transfer,
)

STABLE_KINDS = ["random", "defective", "nearly_defective", "repeated"]


@pytest.fixture(scope="module", autouse=True)
def outcome_report():
    """After the module: print the outcome table for a long run (and save it as JSON)."""
    yield
    if LARGE_BUDGET:
        sys.__stdout__.write("\n" + OUTCOMES.report() + "\n")
    path = os.environ.get("GRAMIAN_CAMPAIGN_REPORT")
    if path:
        data = {name: {"calls": OUTCOMES.calls[name], "classes": dict(OUTCOMES.classes[name]),
                       "slowest": OUTCOMES.slowest[name]} for name in OUTCOMES.calls}
        with open(path, "w") as f:
            json.dump(data, f, indent=1)


# ============================================================ linear algebra


@st.composite
def matrices(draw, *, square=True, allow_complex=True, max_n=MAX_N, rows=None, cols=None,
             limit=KNOWN_SCALE_LIMIT, complex_limit=KNOWN_COMPLEX_SCALE_LIMIT):
    """(argument, reference) for one matrix: size, entry style, scale, dtype, layout."""
    rng = np.random.default_rng(draw(seeds()))
    r = draw(orders(max_n)) if rows is None else rows
    c = r if square else (draw(orders(max_n)) if cols is None else cols)
    dtype = draw(dtypes_any if allow_complex else dtypes_real)
    limit = min(limit, complex_limit) if dtype == "complex" else limit
    with np.errstate(over="ignore", invalid="ignore"):  # 'wide' entries at 1e300: inf (callers assume finite)
        x = raw_matrix(rng, r, c, draw(entry_styles)) * 10.0 ** draw(exponents(limit))
        if dtype == "complex":
            x = x + 1j * raw_matrix(rng, r, c, "normal") * np.abs(x).max(initial=0.0)
        x = clip_tiny(x.real) + (1j * clip_tiny(x.imag) if np.iscomplexobj(x) else 0)
    return dress(np.asarray(x), dtype, draw(layouts))


def _complex_scale_known_issue(*values):
    """A complex equation goes through the complex Schur path: keep every matrix below
    KNOWN_COMPLEX_SCALE_LIMIT when one of them is complex (known issue, strategies.py)."""
    if any(np.iscomplexobj(v) for v in values):
        assume(all(safe_norm(v) < KNOWN_COMPLEX_SCALE_LIMIT for v in values))


def _nonfinite(draw, arg):
    """Sometimes put a NaN or ±Inf into a copy of `arg`; returns (arg, poisoned?)."""
    if arg.size == 0 or not draw(st.integers(0, 9)) == 0:
        return arg, False
    bad = np.array(arg, dtype=np.complex128 if np.iscomplexobj(arg) else np.float64)
    bad.flat[draw(st.integers(0, bad.size - 1))] = draw(st.sampled_from([np.nan, np.inf, -np.inf]))
    return bad, True


def _rel_residual_ok(residual, scale, n, factor=1e3):
    return safe_norm(residual) <= factor * max(n, 1) * EPS * scale


@campaign_settings()
@given(st.data())
def test_schur(data):
    output = data.draw(st.sampled_from(["real", "complex"]))
    # the Schur forms (real and complex) take the full range 1e±300 (issue 9)
    arg, a = data.draw(matrices(limit=FULL_SCALE_LIMIT, complex_limit=FULL_SCALE_LIMIT))
    assume(np.isfinite(a).all())  # 'wide' entries (×1e±8) at 1e300 overflow the generator
    arg, poisoned = _nonfinite(data.draw, arg)
    sort = data.draw(st.sampled_from([None, "lhp", "rhp", "iuc", "ouc"]))
    res, exc = call("linalg.schur", linalg.schur, arg, output=output, sort=sort,
                    what=f"n={a.shape[0]} {arg.dtype} output={output} sort={sort}")
    if poisoned:
        assert isinstance(exc, ValueError) and "inf" in str(exc).lower()
        return
    if exc is not None:  # a sort whose reordering fails its stability test may refuse
        assert sort is not None and isinstance(exc, LinAlgError), exc
        return
    t, z = res[0], res[1]
    n = a.shape[0]
    # the residual in units of a power of 2 near max |a| (exact), so that the
    # products neither overflow at 1e300 nor underflow at 1e-300
    unit = 2.0 ** np.floor(np.log2(np.abs(a).max())) if np.any(a) else 1.0  # floor: 2^1024 overflows
    assert np.isfinite(t).all() and np.isfinite(z).all()
    assert _rel_residual_ok(z @ (t / unit) @ z.conj().T - a / unit, safe_norm(a / unit), n)
    assert _rel_residual_ok(z.conj().T @ z - np.eye(n), 1.0, n)
    if np.iscomplexobj(t):
        assert not np.any(np.tril(t, -1))
    else:
        assert not np.any(np.tril(t, -2))
        sub = np.diag(t, -1)
        assert not np.any((sub[:-1] != 0) & (sub[1:] != 0))
    if sort is not None:
        sdim = res[2]
        assert 0 <= sdim <= n


@campaign_settings()
@given(st.data())
def test_ordschur(data):
    arg, a = data.draw(matrices(allow_complex=False, max_n=20))
    n = a.shape[0]
    mask = data.draw(st.lists(st.booleans(), min_size=n, max_size=n))
    t, z = linalg.schur(a)
    res, exc = call("linalg.ordschur", linalg.ordschur, t, z, mask, what=f"n={n}")
    if exc is not None:
        assert isinstance(exc, LinAlgError), exc  # ReorderError: close eigenvalues
        return
    t2, z2 = res
    scale = safe_norm(a)
    assert _rel_residual_ok(z2 @ t2 @ z2.T - a, scale, n)
    assert _rel_residual_ok(z2.T @ z2 - np.eye(n), 1.0, n)
    assert not np.any(np.tril(t2, -2))
    # the selected eigenvalues lead: count (2×2 blocks selected as a whole)
    sel = list(mask)
    k = 0
    while k < n:
        if k + 1 < n and t[k + 1, k] != 0:
            sel[k] = sel[k + 1] = sel[k] or sel[k + 1]
            k += 2
        else:
            k += 1
    count = sum(sel)
    lead = np.sort_complex(np.linalg.eigvals(t2[:count, :count])) if count else np.zeros(0)
    want = np.sort_complex(np.diag(t)[np.array(sel, dtype=bool)].astype(complex)) if count else np.zeros(0)
    if count:  # traces of the leading block agree (eigenvalues as a multiset)
        assert abs(lead.sum() - want.sum()) <= 1e3 * n * EPS * max(scale, 1e-300) + 1e-8 * scale


def _justified_refusal(solve_scipy, check, scale):
    """A refusal is justified when scipy cannot solve the problem accurately either."""
    try:
        x = solve_scipy()
    except Exception:
        return True
    if not np.isfinite(x).all():
        return True
    return not check(x, scale)


def _no_worse_than_scipy(residual, solve_scipy, resid, factor=10.0):
    """For ill-conditioned equations: our residual within `factor` of scipy's."""
    try:
        with np.errstate(all="ignore"):
            xs = solve_scipy()
            rs = safe_norm(resid(xs))
    except Exception:
        return True
    return not np.isfinite(rs) or safe_norm(residual) <= factor * rs


def _separation(lam, mu):
    if lam.size == 0 or mu.size == 0:
        return np.inf
    return float(np.min(np.abs(lam[:, None] + mu[None, :])))


@campaign_settings()
@given(st.data())
def test_solve_sylvester(data):
    arg_a, a = data.draw(matrices(max_n=25))
    arg_b, b = data.draw(matrices(max_n=25))
    arg_q, q = data.draw(matrices(square=False, rows=a.shape[0], cols=b.shape[0]))
    _complex_scale_known_issue(a, b, q)
    arg_a, poisoned = _nonfinite(data.draw, arg_a)
    res, exc = call("linalg.solve_sylvester", linalg.solve_sylvester, arg_a, arg_b, arg_q,
                    what=f"m={a.shape[0]} n={b.shape[0]}")
    if poisoned:
        assert isinstance(exc, ValueError)
        return
    m, n = a.shape[0], b.shape[0]
    def good(x, scale):
        with np.errstate(all="ignore"):
            return _rel_residual_ok(a @ x + x @ b - q, scale(x), max(m, n))
    def scale(x):
        return (safe_norm(a) + safe_norm(b)) * safe_norm(x) + safe_norm(q)
    if exc is not None:
        sep = _separation(np.linalg.eigvals(a), np.linalg.eigvals(b)) if m and n else np.inf
        assert sep <= 1e-6 * (safe_norm(a) + safe_norm(b)) or \
            _justified_refusal(lambda: sla.solve_sylvester(a, b, q), good, scale), exc
        return
    assert res.shape == (m, n) and np.isfinite(res).all()
    with np.errstate(all="ignore"):
        ours = a @ res + res @ b - q
    assert good(res, scale) or _no_worse_than_scipy(
        ours, lambda: sla.solve_sylvester(a, b, q), lambda x: a @ x + x @ b - q), \
        "residual above rounding level and above scipy's"


@campaign_settings()
@given(st.data(), st.booleans())
def test_lyapunov(data, discrete):
    arg_a, a = data.draw(matrices(max_n=30))
    n = a.shape[0]
    arg_q, q = data.draw(matrices(rows=n, square=False, cols=n))
    _complex_scale_known_issue(a, q)
    arg_q, poisoned = _nonfinite(data.draw, arg_q)
    if discrete:
        name, fn, ref = "linalg.solve_discrete_lyapunov", linalg.solve_discrete_lyapunov, sla.solve_discrete_lyapunov
        def resid(x):
            return a @ x @ a.conj().T - x + q
        def scale(x):
            # ‖A‖ (‖A‖ ‖X‖), not ‖A‖² ‖X‖: at ‖A‖ ≈ 1e157 the square overflows and the check
            # would pass anything; float64, not Python floats: inf, no OverflowError
            na = np.float64(safe_norm(a))
            with np.errstate(over="ignore"):
                return na * (na * safe_norm(x)) + safe_norm(x) + safe_norm(q)
    else:
        name, fn, ref = ("linalg.solve_continuous_lyapunov", linalg.solve_continuous_lyapunov,
                         sla.solve_continuous_lyapunov)
        def resid(x):
            return a @ x + x @ a.conj().T - q
        def scale(x):
            return 2 * safe_norm(a) * safe_norm(x) + safe_norm(q)
    res, exc = call(name, fn, arg_a, arg_q, what=f"n={n} {arg_a.dtype} {arg_q.dtype}")
    if poisoned:
        assert isinstance(exc, ValueError)
        return
    def good(x, _scale):
        with np.errstate(all="ignore"):
            return _rel_residual_ok(resid(x), scale(x), n)
    if exc is not None:
        lam = np.linalg.eigvals(a) if n else np.zeros(0)
        with np.errstate(over="ignore"):  # |λ| ≈ 1e200: 1 − λ μ̄ is (rightly) huge
            sep = (np.min(np.abs(1 - lam[:, None] * lam.conj()[None, :])) if discrete else
                   _separation(lam, lam.conj())) if n else np.inf
        near = sep <= 1e-6 * (1 if discrete else max(safe_norm(a), 1e-300))
        assert near or _justified_refusal(lambda: ref(a, q), good, None), (exc, sep)
        return
    assert res.shape == (n, n) and np.isfinite(res).all()
    with np.errstate(all="ignore"):
        ours = resid(res)
    assert good(res, None) or _no_worse_than_scipy(ours, lambda: ref(a, q), resid), \
        "residual above rounding level and above scipy's"


@campaign_settings()
@given(systems(kinds=STABLE_KINDS + ["near_axis"], min_io=0, state_scaling=False))
def test_lyapunov_factor(case):
    a, b = case.A, case.B
    discrete = case.dt is not None
    res, exc = call("linalg.lyapunov_factor", linalg.lyapunov_factor, case.args[0], case.args[1],
                    discrete=discrete, what=case.recipe)
    if exc is not None:
        # refusals only for the (numerically) marginal spectra
        assert case.kind == "near_axis" or not is_stable(a, case.dt, 1e-6), (exc, case.recipe)
        return
    n = a.shape[0]
    el = res
    assert el.shape == (n, n) and not np.any(np.triu(el, 1)) and np.all(np.diag(el) >= 0)
    # residual of A X + X Aᵀ + B Bᵀ with X = L Lᵀ, scaled to avoid overflow
    sb = safe_norm(b) or 1.0
    lh, bh = el / sb, b / sb
    x = lh @ lh.T
    if discrete:
        r = a @ x @ a.T - x + bh @ bh.T
        scl = (safe_norm(a) ** 2 + 1) * safe_norm(x) + safe_norm(bh) ** 2
    else:
        r = a @ x + x @ a.T + bh @ bh.T
        scl = 2 * safe_norm(a) * safe_norm(x) + safe_norm(bh) ** 2
    assert _rel_residual_ok(r, scl, n, factor=1e4), case.recipe


def _are_case(draw, discrete):
    """(args, values) of a Riccati equation from a generated system: Q = CᵀC, R SPD, E, S."""
    case = draw(systems(kinds=["random", "unstable", "defective", "on_axis", "near_axis"], discrete=discrete, min_io=1, max_io=4, max_n=25, state_scaling=False,
                        scale_limit=KNOWN_ARE_SCALE_LIMIT if discrete else KNOWN_CARE_SCALE_LIMIT))
    extra = dict(seed=draw(seeds()), r_exp=draw(st.integers(-3, 3)), use_e=draw(st.booleans()),
                 use_s=draw(st.booleans()), discrete=discrete)
    return (case, *build_are(case, **extra), f"build_are({case.recipe}, **{extra})")


def build_are(case, *, seed, r_exp, use_e, use_s, discrete):
    """(A, B, Q, R, E, S) of a campaign Riccati example: Q = CᵀC, R SPD, optional E, S."""
    rng = np.random.default_rng(seed)
    a, b, c = case.A, case.B, case.C
    n, m = case.n, case.m
    rr = rng.standard_normal((m, m))
    r = rr @ rr.T + np.eye(m) * 10.0**r_exp
    if discrete and m > n:
        b = b / max(1.0, safe_norm(b) / KNOWN_DARE_WIDE_B_LIMIT)  # known issue
    q = c.T @ c
    e = s = None
    if n and use_e:
        e = np.eye(n) + 0.1 * rng.standard_normal((n, n))
    if n and use_s:
        s = 0.1 * rng.standard_normal((n, m)) * np.sqrt(safe_norm(q) * safe_norm(r)) / max(n, 1)
    return a, b, q, r, e, s


def _care_check(a, b, q, r, e, s, x, discrete, margin=0.0):
    """(relative residual ok, stabilizing with the relative `margin`) for a Riccati solution X."""
    if not np.isfinite(x).all():
        return False, False
    with np.errstate(all="ignore"):
        return _care_check_inner(a, b, q, r, e, s, x, discrete, margin)


#: A refusal is justified when scipy's closed loop is within this (relative) distance
#: of the stability boundary: "eigenvalues on, or too close to, the axis / circle".
BOUNDARY_MARGIN = 1e-6


def _care_check_inner(a, b, q, r, e, s, x, discrete, margin):
    n = a.shape[0]
    e_ = np.eye(n) if e is None else e
    s_ = np.zeros(b.shape) if s is None else s
    if discrete:
        g = r + b.T @ x @ b
        k = np.linalg.solve(g, b.T @ x @ a + s_.T)
        res = a.T @ x @ a - e_.T @ x @ e_ - (a.T @ x @ b + s_) @ k + q
        scl = (safe_norm(a) ** 2 + safe_norm(e_) ** 2) * safe_norm(x) + \
            safe_norm(a.T @ x @ b + s_) * safe_norm(k) + safe_norm(q)
        lam = sla.eigvals(a - b @ k, e_) if n else np.zeros(0)
        stab = bool(np.all(np.abs(lam) < 1 - margin))
    else:
        k = np.linalg.solve(r, b.T @ x @ e_ + s_.T)
        res = a.T @ x @ e_ + e_.T @ x @ a - (e_.T @ x @ b + s_) @ k + q
        scl = 2 * safe_norm(a) * safe_norm(x) * safe_norm(e_) + \
            safe_norm(e_.T @ x @ b + s_) * safe_norm(k) + safe_norm(q)
        lam = sla.eigvals(a - b @ k, e_) if n else np.zeros(0)
        size = max(float(np.abs(lam).max(initial=0.0)), 1e-300)
        stab = bool(np.all(lam.real < -margin * size))
    ok = safe_norm(res) <= 1e-8 * max(scl, 1e-300) and safe_norm(x - x.T) <= 1e-8 * max(safe_norm(x), 1e-300)
    return ok, stab


@campaign_settings()
@given(st.data(), st.booleans())
def test_riccati(data, discrete):
    case, a, b, q, r, e, s, recipe = _are_case(data.draw, discrete)
    name = "linalg.solve_discrete_are" if discrete else "linalg.solve_continuous_are"
    fn = linalg.solve_discrete_are if discrete else linalg.solve_continuous_are
    ref = sla.solve_discrete_are if discrete else sla.solve_continuous_are
    res, exc = call(name, fn, a, b, q, r, e=e, s=s, what=recipe)
    if exc is not None:
        # justified when scipy cannot produce an accurate stabilizing solution either
        try:
            xs = ref(a, b, q, r, e=e, s=s)
            ok, stab = _care_check(a, b, q, r, e, s, xs, discrete, BOUNDARY_MARGIN)
        except Exception:
            ok, stab = False, False
        assert not (ok and stab), f"{name} refused ({exc}) a problem scipy solves: {recipe}"
        return
    ok, stab = _care_check(a, b, q, r, e, s, res, discrete)
    if not ok:  # above 1e-8 relative: allowed only where scipy does no better
        try:
            with np.errstate(all="ignore"):
                xs = ref(a, b, q, r, e=e, s=s)
            ok = not _care_check(a, b, q, r, e, s, xs, discrete)[0]
        except Exception:
            ok = True
    assert ok, f"residual: {recipe}"
    assert stab, f"not stabilizing and no SingularEquationError: {recipe}"


# ================================================================== systems


def _normalized_copy(case):
    """`(A₁, B₁, C₁, ‖B‖, ‖C‖, ν)`: the system with A/ν (ν = ‖A‖ in continuous time, 1 in
    discrete time), B/‖B‖, C/‖C‖, then balanced by a diagonal similarity (gebal, no
    permutation): the well-scaled equivalent that scipy's and SLICOT's solvers, which do
    not scale, need as references for invariant quantities."""
    a, b, c = case.A, case.B, case.C
    nb, nc = safe_norm(b), safe_norm(c)
    nu = 1.0 if case.dt is not None else safe_norm(a)
    if nb == 0 or nc == 0 or nu == 0 or case.n == 0:
        return a, b, c, nb, nc, nu
    a1, b1, c1 = a / nu, b / nb, c / nc
    _, (sc, _) = sla.matrix_balance(a1, permute=False, separate=True)
    return a1 / sc[:, None] * sc[None, :], b1 / sc[:, None], c1 * sc[None, :], nb, nc, nu


def _reference_hsv(case):
    """Hankel singular values with scipy on a normalized, balanced copy of the system
    (None when scipy warns that it perturbed the equation to solve it)."""
    a1, b1, c1, nb, nc, nu = _normalized_copy(case)
    if nb == 0 or nc == 0:
        return np.zeros(case.n)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        try:
            if case.dt is None:
                p = sla.solve_continuous_lyapunov(a1, -b1 @ b1.T)
                qq = sla.solve_continuous_lyapunov(a1.T, -c1.T @ c1)
            else:
                p = sla.solve_discrete_lyapunov(a1, b1 @ b1.T)
                qq = sla.solve_discrete_lyapunov(a1.T, c1.T @ c1)
        except RuntimeWarning:  # scipy perturbed the equation: not a reference
            return None
    hs = np.sort(np.sqrt(np.abs(np.linalg.eigvals(p @ qq))))[::-1]
    return hs * nb * nc / nu


def _slycot_hsv(case):
    """Hankel singular values from SLICOT AB09AD (slycot; square-root method on the
    Cholesky factors, EQUIL='S'), on the same normalized copy, or None when slycot is
    absent or refuses. Where the Gramians are very ill conditioned the eigenvalues of
    P Q lose digits that the factor-based AB09AD keeps (e.g. a nilpotent 35-state
    discrete system, campaign recipe seed=15175: 1.2e-5 relative at the top value)."""
    try:
        import slycot
    except ImportError:
        return None
    a, b, c = case.A, case.B, case.C
    nb, nc = safe_norm(b), safe_norm(c)
    nu = 1.0 if case.dt is not None else safe_norm(a)
    if nb == 0 or nc == 0 or nu == 0 or case.n == 0:
        return None
    f = lambda x: np.asfortranarray(x, dtype=float)
    try:
        with warnings.catch_warnings():
            # "nr was set to the minimal order": the values are still all returned
            warnings.simplefilter("ignore", slycot.exceptions.SlycotResultWarning)
            out = slycot.ab09ad("D" if case.dt is not None else "C", "B", "S", case.n, case.m,
                                case.p, f(a / nu), f(b / nb), f(c / nc), nr=case.n)
    except Exception:
        return None
    hs = np.zeros(case.n)
    hs[:len(out[-1])] = np.sort(np.abs(out[-1]))[::-1]
    return hs * nb * nc / nu


def _stable_case_refusal_ok(case, exc):
    """Documented refusals of a reduction of a stable system."""
    if isinstance(exc, ValueError) and "repeated" in str(exc):
        return True  # an order splitting a repeated Hankel singular value
    if isinstance(exc, UnstableSystemError):
        return not is_stable(case.A, case.dt, 1e-7)
    return False


@campaign_settings()
@given(systems(kinds=STABLE_KINDS))
def test_hsv(case):
    res, exc = call("hsv", gramian.hsv, case.given, what=case.recipe)
    if exc is not None:
        assert _stable_case_refusal_ok(case, exc), (exc, case.recipe)
        return
    values = np.asarray(res)
    assert values.shape == (case.n,) and np.all(values >= 0) and np.all(np.diff(values) <= 0)
    if case.kind == "random" and case.n:
        ref = _reference_hsv(case)
        close = ref is not None and np.allclose(values, ref, rtol=1e-5,
                                                atol=1e-6 * max(ref[0], 1e-300))
        if not close:
            alt = _slycot_hsv(case)
            close = alt is not None and np.allclose(values, alt, rtol=1e-5,
                                                    atol=1e-6 * max(alt[0], 1e-300))
        assert close, case.recipe


def _reduction_case(draw, kinds=STABLE_KINDS):
    case = draw(systems(kinds=kinds, max_n=25))
    use_tol = draw(st.booleans())
    return case, use_tol, draw(st.integers(0, case.n)), 10.0 ** draw(st.integers(-8, 1))


def _balanced(a, b, c, d):
    """The same transfer function in coordinates balanced by scipy's ``matrix_balance``
    (LAPACK gebal without permutation, a diagonal of powers of 2: exact), where numpy
    can evaluate it and estimate its evaluation noise; a random rotation of a badly
    state-scaled realization (1e±6) is no rounding-level perturbation."""
    if a.shape[0] == 0:
        return a, b, c, d
    _, (sc, _) = sla.matrix_balance(a, permute=False, separate=True)
    return a * sc[None, :] / sc[:, None], b / sc[:, None], c * sc[None, :], d


def _gain_units(case):
    """Powers of 2 near ‖B‖ and ‖C‖: G and G_r are compared in these units (exact),
    since with gains near 1e±300 and a state scaling the products C (zI − A)⁻¹ B of
    the numpy reference over- or underflow (its SVD then fails to converge)."""
    return tuple(2.0 ** np.round(np.log2(safe_norm(x))) if safe_norm(x) > 0 else 1.0
                 for x in (case.B, case.C))


def _check_reduction(name, case, red, bound, *, stable=True):
    """Properties of a reduced model: order, stability, projection, the bound on a grid."""
    g = (case.A, case.B, case.C, case.D)
    rs = red.sys
    assert rs.n == red.order and rs.m == case.m and rs.p == case.p and rs.dt == case.dt
    for x in (rs.A, rs.B, rs.C, rs.D):
        assert np.isfinite(x).all(), case.recipe
    if stable and rs.n:
        lam = np.linalg.eigvals(rs.A)
        if case.dt is None:
            assert lam.real.max() < 1e-9 * safe_norm(rs.A), f"{name}: unstable reduced model: {case.recipe}"
        else:
            assert np.abs(lam).max() < 1 + 1e-9, f"{name}: unstable reduced model: {case.recipe}"
    if red.T is not None and rs.n:
        t, ti = red.T, red.Ti
        scl = safe_norm(ti) * safe_norm(case.A) * safe_norm(t)
        assert safe_norm(ti @ case.A @ t - rs.A) <= 1e-8 * max(scl, 1e-300), case.recipe
    if bound is not None:
        ub, uc = _gain_units(case)
        g = _balanced(case.A, case.B / ub, case.C / uc, case.D / ub / uc)
        r = _balanced(rs.A, rs.B / ub, rs.C / uc, rs.D / ub / uc)
        bound = bound / ub / uc
        err = grid_error(g, r, case.dt)
        few = axis_points(case.A, case.dt, 50)
        size = float(sigma_max(transfer(*g, few)).max(initial=0.0))
        noise = 10 * (evaluation_noise(g, few) + evaluation_noise(r, few))
        # the balancing-free projection reports its conditioning (and warns when the
        # rounding it amplifies exceeds the bound): allow that amplified rounding
        amplified = 100 * np.finfo(float).eps * red.info.get("cond_projection", 0.0) * \
            (float(red.hsv[0]) if len(red.hsv) else 0.0)
        assert err <= bound * (1 + 1e-6) + 1e-8 * size + noise + amplified, \
            f"{name}: grid error {err:.3e} above the bound {bound:.3e}: {case.recipe}"


_BT = {
    "balanced_truncation/sqrt": lambda s, o, t: gramian.balanced_truncation(s, o, tol=t, method="sqrt"),
    "balanced_truncation/balfree": lambda s, o, t: gramian.balanced_truncation(s, o, tol=t, method="balfree"),
    "schur_bt": lambda s, o, t: gramian.schur_bt(s, o, tol=t),
    "singular_perturbation": lambda s, o, t: gramian.singular_perturbation(s, o, tol=t),
    "hankel_norm_approximation": lambda s, o, t: gramian.hankel_norm_approximation(s, o, tol=t),
}


@pytest.mark.parametrize("name", sorted(_BT))
@campaign_settings()
@given(data=st.data())
def test_stable_reductions(name, data):
    case, use_tol, order, tol = _reduction_case(data.draw)
    args = (None, tol) if use_tol else (order, None)
    res, exc = call(name, _BT[name], case.given, *args, what=case.recipe + f" order/tol={args}")
    if exc is not None:
        assert _stable_case_refusal_ok(case, exc) or isinstance(exc, LinAlgError) and \
            name == "hankel_norm_approximation" and "close" in str(exc), (exc, case.recipe)
        return
    if use_tol:
        assert res.error_bound <= tol * (1 + 1e-12) or res.order == res.info["minimal_order"]
    else:
        assert res.order <= order
    _check_reduction(name, case, res, res.error_bound)


@campaign_settings()
@given(st.data())
def test_unstable_bt(data):
    case = data.draw(systems(kinds=["random", "unstable", "defective", "on_axis", "integrator"], max_n=25))
    method = data.draw(st.sampled_from(["bt", "balfree", "spa", "hna"]))
    order = data.draw(st.integers(0, case.n))
    res, exc = call("unstable_bt", gramian.unstable_bt, case.given, order, method=method,
                    what=case.recipe + f" method={method} order={order}")
    if exc is not None:
        assert isinstance(exc, (ValueError, LinAlgError)), exc
        if isinstance(exc, ValueError):
            assert any(w in str(exc) for w in ("unstable poles", "repeated", "order")), exc
        return
    red = res
    n_u = red.info["n_unstable"]
    assert red.order >= n_u
    lam = np.linalg.eigvals(case.A) if case.n else np.zeros(0)
    clearly_unstable = lam.real > 1e-6 * max(safe_norm(case.A), 1e-300) if case.dt is None else \
        np.abs(lam) > 1 + 1e-6
    assert n_u >= int(np.sum(clearly_unstable)), case.recipe
    # the unstable poles are kept exactly: each clearly unstable pole is a reduced pole
    if red.order:
        kept = np.linalg.eigvals(red.sys.A)
        for z in lam[clearly_unstable]:
            assert np.min(np.abs(kept - z)) <= 1e-6 * max(abs(z), safe_norm(case.A)), case.recipe
    # G − G_r on the boundary, away from boundary poles
    if red.error_bound is not None and case.kind in ("random", "unstable", "defective"):
        _check_reduction("unstable_bt", case, red, red.error_bound, stable=False)


@campaign_settings()
@given(st.data())
def test_shifted_bt(data):
    case = data.draw(systems(kinds=["random", "on_axis", "integrator", "near_axis", "unstable"],
                             discrete=False, max_n=25))
    order = data.draw(st.integers(0, case.n))
    res, exc = call("shifted_bt", gramian.shifted_bt, case.given, order, what=case.recipe + f" order={order}")
    if exc is not None:
        assert isinstance(exc, (ValueError, LinAlgError)), exc
        return
    red = res
    a = red.info["shift"]
    lam = np.linalg.eigvals(case.A) if case.n else np.zeros(0)
    # a exceeds max Re λ (numpy's eigenvalues, accurate to about 1e-3‖A‖ for the
    # defective and integrator spectra generated here)
    assert case.n == 0 or a > lam.real.max() - 1e-3 * safe_norm(case.A)
    if red.order:
        assert np.linalg.eigvals(red.sys.A).real.max() < a, case.recipe
    ub, uc = _gain_units(case)
    bound = red.info["shifted_error_bound"] / ub / uc
    pts = a + axis_points(case.A - a * np.eye(case.n), None, 300)
    g = _balanced(case.A, case.B / ub, case.C / uc, case.D / ub / uc)
    r = _balanced(red.sys.A, red.sys.B / ub, red.sys.C / uc, red.sys.D / ub / uc)
    err = float(sigma_max(transfer(*g, pts) - transfer(*r, pts)).max())
    size = float(sigma_max(transfer(*g, pts)).max())
    noise = 10 * (evaluation_noise(g, pts) + evaluation_noise(r, pts))
    assert err <= bound * (1 + 1e-6) + 1e-8 * size + noise, (err, bound, case.recipe)


def _lqg_equations(case, rotate=False):
    """The two LQG Riccati equations (A, B, Q, R) of `case` without cross terms, for scipy.

    Built on the well-scaled coordinates of the build (:meth:`Case.unscaled`: the values
    μ = √λ(XY) are invariant under a state transformation) and with the cross term
    eliminated exactly rather than by the cancelling ``Q − S R⁻¹ Sᵀ``:
    ``I − D (I + DᵀD)⁻¹ Dᵀ = (I + DDᵀ)⁻¹``, so the control equation is the one of
    ``(A − B (I + DᵀD)⁻¹ DᵀC, B, Cᵀ (I + DDᵀ)⁻¹ C, I + DᵀD)`` and the filter equation
    its dual (the same identity for the discrete equation, whose cross term is removed
    by the same substitution). ``Q − S R⁻¹ Sᵀ`` loses about ε‖D‖² relative, 1e-6 at
    ‖D‖ ≈ 1e5 (e.g. campaign recipe seed=51317090, D = 83890: scipy's μ₂ with the cross
    term is 1.4e-5 off a 60-digit mpmath reference, ours 4e-7).
    """
    a, b, c, d = case.unscaled()
    if rotate:  # the same system in a random orthogonal basis (see _lqg_reference)
        q, _ = np.linalg.qr(np.random.default_rng(0).standard_normal((case.n, case.n)))
        a, b, c = q.T @ a @ q, q.T @ b, c @ q
    r_in = np.eye(case.m) + d.T @ d
    r_out = np.eye(case.p) + d @ d.T

    def whitened(r, x):  # r^{-1/2}-weighted Gram xᵀ r⁻¹ x, symmetric PSD by construction
        w = sla.solve_triangular(np.linalg.cholesky(r), x, lower=True)
        return w.T @ w

    control = (a - b @ np.linalg.solve(r_in, d.T @ c), b, whitened(r_out, c), r_in)
    filt = (a.T - c.T @ np.linalg.solve(r_out, d @ b.T), c.T, whitened(r_in, b.T), r_out)
    return control, filt


def _scipy_lqg(case, rotate=False, with_cond=False):
    solve = sla.solve_discrete_are if case.dt is not None else sla.solve_continuous_are
    (x, y) = (solve(*eq) for eq in _lqg_equations(case, rotate))
    mu = np.sort(np.sqrt(np.abs(np.linalg.eigvals(x @ y))))[::-1]
    return (mu, max(np.linalg.cond(x), np.linalg.cond(y))) if with_cond else mu


def _lqg_reference(case):
    """(μ², its uncertainty, the larger condition number of scipy's X and Y):
    scipy's squared characteristic values on the well-scaled
    system, and how far they move when scipy solves the same equations in a random
    orthogonal basis (a normwise perturbation of the data at rounding level, the
    backward error of any stable method; cf. :func:`evaluation_noise`).

    μ² are the eigenvalues of the symmetric ``Lᵀ Y L`` (``X = L Lᵀ``), so a perturbation
    of X and Y moves all of them by at most the same absolute amount (Weyl): the
    uncertainty is the largest observed shift, for every index (a single sample can be
    small at one index by chance). Where μ is that ill conditioned no solver can be held
    closer: e.g. recipe seed=13725140 (n=8, float32, cond X = 5e12) — scipy's and our X
    and Y agree with 60-digit mpmath solutions to 1e-11, yet μ₃² from them is 6e-4 off
    (scipy) / 5e-4 (ours) relative, at an absolute 1e-7 level the rotation reproduces."""
    mu2, cond = _scipy_lqg(case, with_cond=True)
    mu2 = mu2**2
    shift = np.abs(_scipy_lqg(case, rotate=True) ** 2 - mu2)
    return mu2, np.full(mu2.shape, shift.max(initial=0.0)), cond


def _scipy_lqg_ok(case):
    """Whether scipy finds accurate stabilizing solutions of both LQG Riccati equations."""
    discrete = case.dt is not None
    solve = sla.solve_discrete_are if discrete else sla.solve_continuous_are
    for aa, bb, qq, rr in _lqg_equations(case):
        try:
            x = solve(aa, bb, qq, rr)
        except Exception:
            return False
        ok, stab = _care_check(aa, bb, qq, rr, None, None, x, discrete, BOUNDARY_MARGIN)
        if not (ok and stab):
            return False
    return True


@campaign_settings()
@given(st.data())
def test_lqg_bt(data):
    # The DARE's scale limit (KNOWN_ARE_SCALE_LIMIT) applies to the discrete LQG
    # equations, whose Q = BBᵀ / CᵀC square the gains: discrete draws keep the scales
    # within its square root. Recipe build_case(seed=277, n=8, m=2, p=1,
    # kind='unstable', discrete=True, structure='unobservable', exp_b=3, exp_c=3,
    # time_exp=3, spread=3.02): the filter DARE of the equilibrated system (‖B‖ ≈ ‖C‖ ≈
    # 3e3) was refused by the Cayley route; the QZ route on the extended pencil solves
    # it (test_riccati_qz.py). Passes at 2000 examples with the limit 3e3.
    discrete = data.draw(st.booleans())
    case = data.draw(systems(kinds=["random", "unstable", "defective"], min_io=1, max_n=20,
                             discrete=discrete,
                             scale_limit=np.sqrt(KNOWN_ARE_SCALE_LIMIT) if discrete else 1e3))
    order = data.draw(st.integers(0, case.n))
    res, exc = call("lqg_bt", gramian.lqg_bt, case.given, order, what=case.recipe + f" order={order}")
    if exc is not None:
        assert isinstance(exc, (ValueError, LinAlgError)), exc
        if isinstance(exc, LinAlgError):
            assert not _scipy_lqg_ok(case), (exc, case.recipe)  # scipy cannot solve it either
        return
    red = res
    if case.n and _scipy_lqg_ok(case):
        ref, noise, cond = _lqg_reference(case)
        err = np.abs(red.hsv**2 - ref)
        rtol = min(max(1e-5, 10 * EPS * cond), KNOWN_LQG_ILL_RTOL)
        # Where 10 ε cond ≥ 1 the data determine no digit of X or Y, and scipy's
        # solution is no reference: recipe build_case(seed=2502353, n=19, m=1, p=4,
        # kind='unstable', discrete=True, spread=1.1, exp_b=1, order='strided'), cond X
        # = 5e15, cond Y = 8e16: scipy's X is 105 % off a Newton-refined 45-digit
        # solution, ours as far; μ² from both differ by 5 %. Only the properties below.
        if 10 * EPS * cond < 1:
            assert np.all(err <= rtol * ref + 1e-8 * ref[0] + 10 * noise), (err, noise, cond, case.recipe)
    _check_reduction("lqg_bt", case, red, None, stable=False)
    mu = red.hsv
    assert np.all(np.diff(mu) <= 0) and np.all(mu >= 0)


@campaign_settings()
@given(systems(kinds=["random", "unstable", "defective", "repeated", "on_axis"]))
def test_additive_decomposition(case):
    res, exc = call("additive_decomposition", gramian.additive_decomposition, case.given, what=case.recipe)
    if exc is not None:
        assert isinstance(exc, (ValueError, LinAlgError)), exc
        return
    dec = res
    n_s, n_u = dec.stable.n, dec.unstable.n
    assert n_s + n_u == case.n
    if case.n:
        assert safe_norm(dec.Ti @ dec.T - np.eye(case.n)) <= 1e-6 * max(1.0, safe_norm(dec.T) * safe_norm(dec.Ti))
    if n_s:
        assert is_stable(dec.stable.A, case.dt), case.recipe
    # G = G_s + G_u at points off the boundary
    # The reference G is evaluated in the well-scaled coordinates of the build:
    # numpy's evaluation of the badly scaled given realization is itself off (recipe
    # seed=217904, spread 4.6: 3.8e-8 relative, ours 3e-15 off the well-scaled value).
    a0, b0, c0, d0 = case.unscaled()
    rng = np.random.default_rng(0)
    nu = safe_norm(a0) or 1.0
    pts = (nu * (0.5 + rng.random(8)) * np.exp(1j * rng.uniform(0, 2 * np.pi, 8))) if case.dt is None \
        else 1.7 * np.exp(1j * rng.uniform(0, 2 * np.pi, 8))
    g = transfer(a0, b0, c0, d0, pts)
    gs = transfer(dec.stable.A, dec.stable.B, dec.stable.C, dec.stable.D, pts)
    gu = transfer(dec.unstable.A, dec.unstable.B, dec.unstable.C, dec.unstable.D, pts)
    # numpy's evaluation overflows (1/s · B ≈ 1e400 times C = 0) at some extreme scales:
    # compare where all three values are finite
    finite = np.isfinite(g).all(axis=(1, 2)) & np.isfinite(gs).all(axis=(1, 2)) & \
        np.isfinite(gu).all(axis=(1, 2))
    g, gs, gu = g[finite], gs[finite], gu[finite]
    cond = max(dec.info["decoupling_cond"], 1.0)
    assert safe_norm(gs + gu - g) <= 1e-8 * cond * max(safe_norm(g), safe_norm(gs), safe_norm(gu), 1e-300), \
        case.recipe


@campaign_settings()
@given(st.data())
def test_stable_spectral_factor(data):
    case = data.draw(systems(kinds=["random", "unstable"], discrete=False, min_io=1, max_n=20,
                             scale_limit=1e6))
    side = data.draw(st.sampled_from(["input", "output"]))
    warned = []
    res, exc = call("stable_spectral_factor", gramian.stable_spectral_factor, case.given, side=side,
                    what=case.recipe + f" side={side}", warned=warned)
    if exc is not None:
        assert isinstance(exc, (ValueError, LinAlgError)), exc
        return
    wm, ap = res
    assert is_stable(wm.A, None), case.recipe
    pts = axis_points(case.A, None, 60)
    w = transfer(case.A, case.B, case.C, case.D, pts)
    v = transfer(wm.A, wm.B, wm.C, wm.D, pts)
    if side == "input":
        lhs, rhs = v @ np.conj(np.swapaxes(v, 1, 2)), w @ np.conj(np.swapaxes(w, 1, 2))
    else:
        lhs, rhs = np.conj(np.swapaxes(v, 1, 2)) @ v, np.conj(np.swapaxes(w, 1, 2)) @ w
    # A LinAlgWarning says the factor's Riccati solution is ill conditioned (a barely
    # reachable unstable pole, e.g. recipe seed=176830, n=20): the identity then holds only
    # approximately (1 % there, the Riccati residual 6e-5); W₋ must still be stable
    # and the identity must hold to the first digits.
    rtol = 5e-2 if "LinAlgWarning" in warned else 1e-6
    # plus what numpy's evaluation of the two realizations can resolve (recipe seed=17,
    # n=17, exp_b=6, exp_c=-4, time_exp=-3: W₋ = (A − BK, …) evaluates only to 6e-6
    # relative; its identity error is 2.4e-6, that of a factor from scipy's CARE 2.5e-5)
    noise = evaluation_noise((case.A, case.B, case.C, case.D), pts) + \
        evaluation_noise((wm.A, wm.B, wm.C, wm.D), pts)
    scale = float(np.max(sigma_max(w), initial=0.0)) + float(np.max(sigma_max(v), initial=0.0))
    slack = 2 * np.sqrt(len(pts)) * noise * (scale + noise)
    assert safe_norm(lhs - rhs) <= rtol * max(safe_norm(rhs), 1e-300) + slack, case.recipe


@campaign_settings()
@given(systems(kinds=STABLE_KINDS + ["unstable", "on_axis"], min_io=KNOWN_HINF_MIN_IO))
def test_hinf_norm(case):
    res, exc = call("hinf_norm", gramian.hinf_norm, case.given, what=case.recipe)
    if exc is not None:
        assert isinstance(exc, (ValueError, LinAlgError)), exc
        return
    norm, peak = res
    g = (case.A, case.B, case.C, case.D)
    if case.m == 0 or case.p == 0:  # the empty transfer matrix, whatever A is (documented)
        assert (norm, peak) == (0.0, 0.0), case.recipe
        return
    lam = np.linalg.eigvals(case.A) if case.n else np.zeros(0)
    clearly_unstable = (lam.real.max(initial=-np.inf) > 1e-6 * safe_norm(case.A)) if case.dt is None \
        else (np.abs(lam).max(initial=0.0) > 1 + 1e-6)
    if clearly_unstable:
        assert norm == np.inf, case.recipe
        return
    if not is_stable(case.A, case.dt, 1e-6) and case.kind in ("unstable",) and norm == np.inf:
        return  # within 1e-6 of the boundary (float32 rounding of an unstable case): either
    if not np.isfinite(norm):
        assert not is_stable(case.A, case.dt, 1e-9), f"hinf_norm {norm} of a stable system: {case.recipe}"
        return
    pts = axis_points(case.A, case.dt, 400)
    values = sigma_max(transfer(*g, pts))
    keep = np.isfinite(values)  # numpy cannot evaluate G at a (cancelling) pole on the grid
    pts, values = pts[keep], values[keep]
    grid = float(values.max(initial=0.0))
    # numpy's own error at the grid's peak (poles within rounding of the axis, e.g. an
    # on_axis case scaled to 1e66, make G there mostly rounding noise)
    top = int(np.argmax(values)) if values.size else 0
    grid_noise = 10 * evaluation_noise(g, pts[top:top + 1]) if values.size else 0.0
    assert grid - grid_noise <= norm * (1 + 2e-10) * (1 + 1e-8) + 1e-300, (grid, norm, case.recipe)
    # attained at the returned frequency
    if np.isinf(peak):
        at = float(np.linalg.norm(case.D, 2)) if case.D.size else 0.0
    else:
        z = 1j * peak if case.dt is None else np.exp(1j * peak * case.dt)
        at = float(sigma_max(transfer(*g, [z]))[0])
        # next to a pole within rounding of the axis numpy cannot evaluate G reliably
        at += 10 * evaluation_noise(g, np.array([z]))
        gap = (np.abs(lam.real) if case.dt is None else np.abs(np.abs(lam) - 1)).min(initial=np.inf)
        if gap <= 1e-8 * (safe_norm(case.A) if case.dt is None else 1.0):
            # a peak narrower than 1e-8·‖A‖ (float32 on_axis case: 4.8e15 at ω = 1.0755,
            # numpy at that double frequency 1.1e15): its height is not reproducible at
            # a rounded frequency; the grid check above still bounds the norm from below
            return
    assert at >= norm * (1 - 1e-6), (at, norm, peak, case.recipe)


@campaign_settings()
@given(systems(kinds=STABLE_KINDS + ["unstable"], scale_limit=KNOWN_H2_SCALE_LIMIT))
def test_h2_norm(case):
    res, exc = call("h2_norm", gramian.h2_norm, case.given, what=case.recipe)
    if exc is not None:
        assert isinstance(exc, (ValueError, LinAlgError)), exc
        assert case.kind not in ("random",), (exc, case.recipe)
        return
    if case.dt is None and np.any(case.D):
        assert res == np.inf
        return
    if case.m == 0 or case.p == 0:  # the empty transfer matrix, whatever A is
        assert res == 0.0, case.recipe
        return
    lam = np.linalg.eigvals(case.A) if case.n else np.zeros(0)
    clearly_unstable = (lam.real.max(initial=-np.inf) > 1e-6 * safe_norm(case.A)) if case.dt is None \
        else (np.abs(lam).max(initial=0.0) > 1 + 1e-6)
    if clearly_unstable:
        assert res == np.inf, case.recipe
        return
    if case.kind == "random" and case.n and np.isfinite(res):
        a1, b1, c1, nb, nc, nu = _normalized_copy(case)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            try:
                if case.dt is None:
                    p = sla.solve_continuous_lyapunov(a1, -b1 @ b1.T)
                    h2 = np.sqrt(max(np.trace(c1 @ p @ c1.T), 0.0) / nu) * nb * nc
                else:
                    p = sla.solve_discrete_lyapunov(a1, b1 @ b1.T)
                    h2 = np.hypot(np.sqrt(max(np.trace(c1 @ p @ c1.T), 0.0)) * nb * nc,
                                  safe_norm(case.D))
            except Warning:  # scipy says its solution is unreliable: not a reference
                h2 = None
        close = h2 is not None and res == pytest.approx(h2, rel=1e-6, abs=1e-12 * (nb * nc))
        if not close:  # scipy's Lyapunov solution can be far off (e.g. a nilpotent integer A)
            alt = _slycot_h2(a1, b1, c1, case)
            if alt is not None:
                alt = alt * nb * nc / np.sqrt(nu) if case.dt is None else \
                    np.hypot(alt * nb * nc, safe_norm(case.D))
            close = alt is not None and res == pytest.approx(alt, rel=1e-6, abs=1e-12 * (nb * nc))
        assert close, case.recipe


def _slycot_h2(a1, b1, c1, case):
    """‖C₁ (sI − A₁)⁻¹ B₁‖₂ from SLICOT AB13BD (slycot), without D (None when absent or
    it refuses); the caller rescales as for scipy's value."""
    try:
        import slycot
    except ImportError:
        return None
    f = lambda x: np.asfortranarray(x, dtype=float)
    try:
        return float(slycot.ab13bd("D" if case.dt is not None else "C", "H", case.n, case.m,
                                   case.p, f(a1), f(b1), f(c1), np.zeros((case.p, case.m))))
    except Exception:
        return None


@campaign_settings()
@given(systems(kinds=None))
def test_statespace_methods(case):
    s, exc = call("StateSpace", gramian.StateSpace, *case.args, dt=case.dt, what=case.recipe)
    assert exc is None, exc
    assert (s.n, s.m, s.p) == (case.n, case.m, case.p)
    poles, exc = call("StateSpace.poles", s.poles, what=case.recipe)
    assert exc is None, exc
    lam = np.linalg.eigvals(case.A) if case.n else np.zeros(0)
    # a Jordan block of size k moves its eigenvalue by (ε‖A‖)^(1/k) under rounding
    defective = case.kind in ("defective", "nearly_defective", "integrator")
    tol = (max(1e-3, 3 * EPS ** (1 / max(case.n, 1))) if defective else 1e-7) * max(safe_norm(case.A), 1e-300)
    assert poles.shape == lam.shape
    for z in lam:
        assert np.min(np.abs(poles - z)) <= tol, case.recipe
    stable, exc = call("StateSpace.is_stable", s.is_stable, what=case.recipe)
    if is_stable(case.A, case.dt, 1e-6):
        assert stable is True
    elif case.kind == "unstable":
        assert stable is False or not np.any(lam.real > 1e-6 * safe_norm(case.A))
    pts = axis_points(case.A, case.dt, 20)
    w = np.abs(pts.imag) if case.dt is None else np.angle(pts) / case.dt
    resp, exc = call("StateSpace.freqresp", s.freqresp, w, what=case.recipe)
    assert exc is None, exc
    ref = transfer(case.A, case.B, case.C, case.D, pts)
    # away from poles on the boundary (there G is not defined)
    gap = np.min(np.abs(pts[:, None] - lam[None, :]), axis=1) if lam.size else np.full(len(pts), np.inf)
    finite = np.isfinite(ref).all(axis=(1, 2)) & (gap > 1e-3 * max(safe_norm(case.A), 1e-300))
    scale = max(safe_norm(ref[finite]), 1e-300)
    noise = 10 * evaluation_noise((case.A, case.B, case.C, case.D), pts[finite]) if finite.any() else 0.0
    if case.n and finite.any():  # and ours: the same G in a random orthogonal basis
        q, _ = np.linalg.qr(np.random.default_rng(0).standard_normal((case.n, case.n)))
        turned = gramian.StateSpace(q.T @ case.A @ q, q.T @ case.B, case.C @ q, case.D, dt=case.dt)
        with np.errstate(all="ignore"):
            noise += 10 * safe_norm(turned.freqresp(w[finite]) - resp[finite])
    assert safe_norm(resp[finite] - ref[finite]) <= 1e-6 * scale + noise, case.recipe
    val, exc = call("StateSpace.__call__", s, pts[finite], what=case.recipe)
    assert exc is None and safe_norm(val - ref[finite]) <= 1e-6 * scale + noise, case.recipe
    sc, exc = call("StateSpace.to_scipy", s.to_scipy, what=case.recipe)
    assert exc is None and np.array_equal(np.asarray(sc.A).reshape(case.A.shape), case.A)
    back, exc = call("as_statespace", gramian.as_statespace, sc, what=case.recipe)
    if exc is None:  # scipy.signal systems need at least one input and output
        assert np.array_equal(back.B, case.B) and np.array_equal(back.C, case.C)
    if case.m and case.p:
        ctl, exc = call("StateSpace.to_control", s.to_control, what=case.recipe)
        assert exc is None, exc
        back, exc = call("StateSpace.from_control", gramian.StateSpace.from_control, ctl, what=case.recipe)
        assert exc is None and np.array_equal(back.A, case.A) and back.dt == case.dt
