"""Drop-in replacements for scipy.linalg's Schur and matrix-equation routines.

Same names, signatures, equation conventions and return shapes as scipy.linalg;
the work is done by gramian's Rust core (Bartels–Stewart on real Schur forms,
Hammarling for Cholesky factors), with the GIL released.

Conventions (as in scipy):

- ``solve_sylvester(a, b, q)``: ``A X + X B = Q``
- ``solve_continuous_lyapunov(a, q)``: ``A X + X Aᴴ = Q``
- ``solve_discrete_lyapunov(a, q)``: ``A X Aᴴ − X + Q = 0``
- ``schur(a)``: ``A = Z T Zᴴ``
- ``lyapunov_factor(a, b)``: ``X = L Lᵀ`` with ``A X + X Aᵀ + B Bᵀ = 0``
  (no scipy twin; note the sign of the right-hand side)
- ``solve_continuous_are(a, b, q, r, e, s)``:
  ``Aᴴ X E + Eᴴ X A − (Eᴴ X B + S) R⁻¹ (Bᴴ X E + Sᴴ) + Q = 0``
- ``solve_discrete_are(a, b, q, r, e, s)``:
  ``Aᴴ X A − Eᴴ X E − (Aᴴ X B + S)(R + Bᴴ X B)⁻¹(Bᴴ X A + Sᴴ) + Q = 0``
"""

from __future__ import annotations

import warnings

import numpy as np

from . import _core
from ._backend import scipy_backend
from ._validation import as_matrix, cast_all, common_dtype, require_square
from .exceptions import LinAlgError, LinAlgWarning

__all__ = [
    "schur",
    "ordschur",
    "solve_sylvester",
    "solve_continuous_lyapunov",
    "solve_lyapunov",
    "solve_discrete_lyapunov",
    "lyapunov_factor",
    "solve_continuous_are",
    "solve_discrete_are",
    "scipy_backend",
]

#: Below this relative separation (smallest |λᵢ + μⱼ| or |λᵢ μⱼ − 1| over the
#: scale of the problem) a solution is reported as ill-conditioned.
_ILL_CONDITIONED = 1e-12


def _warn_if_ill_conditioned(rcond: float, what: str) -> None:
    if rcond < _ILL_CONDITIONED:
        warnings.warn(
            f"{what} is ill-conditioned (relative eigenvalue separation {rcond:.2e}); "
            "the result may be inaccurate",
            LinAlgWarning,
            stacklevel=3,
        )


def _is_complex(*arrays: np.ndarray) -> bool:
    return common_dtype(*arrays) == np.complex128


# --------------------------------------------------------------------------- Schur


_SORTS = {
    "lhp": lambda z: z.real < 0.0,
    "rhp": lambda z: z.real >= 0.0,
    "iuc": lambda z: abs(z) <= 1.0,
    "ouc": lambda z: abs(z) > 1.0,
}


def _selector(sort, real_output: bool):
    """Return f(eigenvalue: complex) -> bool for a scipy-style `sort` argument."""
    if callable(sort):
        if real_output:  # scipy passes (re, im) for a real Schur form
            return lambda z: bool(sort(z.real, z.imag))
        return lambda z: bool(sort(z))
    if isinstance(sort, str) and sort in _SORTS:
        rule = _SORTS[sort]
        return lambda z: bool(rule(z))
    raise ValueError(
        "'sort' parameter must either be 'None', or a callable, or one of "
        "('lhp','rhp','iuc','ouc')"
    )


def _diagonal_eigenvalues(t: np.ndarray) -> np.ndarray:
    """Eigenvalues of a (quasi-)triangular Schur factor, in diagonal order."""
    if np.iscomplexobj(t):
        return np.diag(t).copy()
    return _core.schur_eigenvalues(np.ascontiguousarray(t, dtype=float))


def schur(a, output="real", lwork=None, overwrite_a=False, sort=None, check_finite=True):
    """Schur decomposition ``A = Z T Zᴴ`` (scipy.linalg.schur compatible).

    Parameters
    ----------
    a : (N, N) array_like
        Matrix to decompose.
    output : {'real', 'complex'}, optional
        Real Schur form (quasi-triangular `T`, 2×2 blocks for complex pairs, in
        standard form) or complex Schur form (triangular `T`). Complex input always
        gives the complex form.
    lwork : int, optional
        Ignored (kept for signature compatibility with scipy).
    overwrite_a : bool, optional
        Ignored: the input is never modified.
    sort : {None, callable, 'lhp', 'rhp', 'iuc', 'ouc'}, optional
        Move the selected eigenvalues to the top-left. A callable receives the
        eigenvalue, or ``(real, imag)`` for the real Schur form of a real matrix;
        a complex pair counts as selected when either eigenvalue is.
    check_finite : bool, optional
        Reject infs and NaNs (default True).

    Returns
    -------
    T, Z : ndarray
        Schur form and unitary Schur vectors.
    sdim : int
        Only when `sort` is given: the number of selected eigenvalues (a pair
        counts 2).
    """
    del lwork, overwrite_a
    if output not in ("real", "complex", "r", "c"):
        raise ValueError("argument must be 'real', or 'complex'")
    a1 = as_matrix(a, "a", check_finite=check_finite)
    if a1.shape[0] != a1.shape[1]:
        raise ValueError("expected square matrix")
    want_complex = output in ("complex", "c") or np.iscomplexobj(a1)
    select = None if sort is None else _selector(sort, real_output=not want_complex)
    if want_complex and np.iscomplexobj(a1):
        t, z = _core.schur_complex(a1)
    elif want_complex:  # real input, complex output: via the (faster) real Schur form
        t, z = _core.schur_real_to_complex(a1)
    else:
        t, z = _core.schur_real(a1)
    if select is None:
        return t, z
    mask = [select(ev) for ev in _diagonal_eigenvalues(t)]
    if want_complex:
        t, z, _ = _core.ordschur_complex(t, z, mask)
    else:
        t, z, _ = _core.ordschur_real(t, z, mask)
    return t, z, _count_leading(t, select)


def _count_leading(t: np.ndarray, select) -> int:
    """sdim after reordering, checking that the selected eigenvalues lead."""
    chosen = [select(ev) for ev in _diagonal_eigenvalues(t)]
    if not np.iscomplexobj(t):  # a 2×2 block counts when either eigenvalue is selected
        k = 0
        while k < len(chosen):
            if k + 1 < len(chosen) and t[k + 1, k] != 0.0:
                chosen[k] = chosen[k + 1] = chosen[k] or chosen[k + 1]
                k += 2
            else:
                k += 1
    sdim = sum(chosen)
    if any(chosen[sdim:]):
        raise LinAlgError("Leading eigenvalues do not satisfy sort condition.")
    return sdim


def ordschur(t, z, select):
    """Reorder a Schur form so that the selected eigenvalues lead.

    Parameters
    ----------
    t, z : (N, N) array_like
        A Schur form ``A = Z T Zᴴ``: `T` real quasi-upper-triangular (real Schur
        form) or complex upper triangular, `Z` orthogonal / unitary.
    select : (N,) array_like of bool
        Mask over the diagonal of `T`; a 2×2 block is selected as a whole when
        either of its two entries is True.

    Returns
    -------
    T2, Z2 : ndarray
        The reordered form, ``Z2 T2 Z2ᴴ = Z T Zᴴ``, with the selected eigenvalues
        in the leading positions (in their original relative order).

    Raises
    ------
    ReorderError
        When a swap of two diagonal blocks fails the backward-stability test
        (eigenvalues too close to separate); no partial result is returned.
    """
    t1 = as_matrix(t, "t")
    z1 = as_matrix(z, "z")
    n = require_square(t1, "t")
    if z1.shape != t1.shape:
        raise ValueError(f"z must have the shape of t {t1.shape}, got {z1.shape}")
    mask = np.asarray(select)
    if mask.ndim != 1 or mask.shape[0] != n:
        raise ValueError(f"select must be a 1-D mask of length {n}, got shape {mask.shape}")
    if mask.dtype != np.bool_:
        if not np.isin(mask, (0, 1)).all():
            raise ValueError("select must be a boolean mask")
        mask = mask.astype(bool)
    if _is_complex(t1, z1):
        t1, z1 = cast_all(np.dtype(np.complex128), t1, z1)
        t2, z2, _ = _core.ordschur_complex(t1, z1, mask.tolist())
    else:
        t2, z2, _ = _core.ordschur_real(t1, z1, mask.tolist())
    return t2, z2


# ------------------------------------------------------------------ equations


def solve_sylvester(a, b, q):
    """Solve the Sylvester equation ``A X + X B = Q`` (scipy.linalg compatible).

    Parameters
    ----------
    a : (M, M) array_like
    b : (N, N) array_like
    q : (M, N) array_like

    Returns
    -------
    x : (M, N) ndarray

    Raises
    ------
    SingularEquationError
        When ``A`` and ``−B`` have a common eigenvalue (numerically).
    """
    a1, b1, q1 = as_matrix(a, "a"), as_matrix(b, "b"), as_matrix(q, "q")
    m = require_square(a1, "a")
    n = require_square(b1, "b")
    if q1.shape != (m, n):
        raise ValueError(f"q must have shape {(m, n)} to match a and b, got {q1.shape}")
    if _is_complex(a1, b1, q1):
        x, rcond = _core.solve_sylvester_complex(*cast_all(np.dtype(np.complex128), a1, b1, q1))
    else:
        x, rcond = _core.solve_sylvester_real(a1, b1, q1)
    _warn_if_ill_conditioned(rcond, "the Sylvester equation")
    return x


def _square_pair(a, q):
    a1, q1 = as_matrix(a, "a"), as_matrix(q, "q")
    if a1.shape[0] != a1.shape[1]:
        raise ValueError("Matrix a should be square.")
    if a1.shape != q1.shape:
        raise ValueError(f"Matrix a and q should have the same shape, got {a1.shape} and {q1.shape}.")
    return a1, q1


def solve_continuous_lyapunov(a, q):
    """Solve the continuous Lyapunov equation ``A X + X Aᴴ = Q``.

    scipy.linalg compatible; Bartels–Stewart on one real (or complex) Schur form
    of `A` with a recursive blocked triangular solver.

    Raises
    ------
    SingularEquationError
        When `A` has eigenvalues with λᵢ + λ̄ⱼ ≈ 0 (the equation is singular).
    """
    a1, q1 = _square_pair(a, q)
    if _is_complex(a1, q1):
        x, rcond = _core.solve_continuous_lyapunov_complex(*cast_all(np.dtype(np.complex128), a1, q1))
    else:
        x, rcond = _core.solve_continuous_lyapunov_real(a1, q1)
    _warn_if_ill_conditioned(rcond, "the Lyapunov equation")
    return x


solve_lyapunov = solve_continuous_lyapunov


def solve_discrete_lyapunov(a, q, method=None):
    """Solve the discrete Lyapunov (Stein) equation ``A X Aᴴ − X + Q = 0``.

    Parameters
    ----------
    a, q : (M, M) array_like
    method : {None, 'schur', 'direct', 'bilinear'}, optional
        None or 'schur' (default): gramian's Schur-based Bartels–Stewart solver at
        every size, accurate also when eigenvalues approach the unit circle.
        'direct' and 'bilinear' are scipy's methods (Kronecker-product solve, and
        the bilinear transform to a continuous equation).

    Raises
    ------
    SingularEquationError
        When `A` has eigenvalues with λᵢ λ̄ⱼ ≈ 1.
    """
    a1, q1 = _square_pair(a, q)
    cplx = _is_complex(a1, q1)
    if cplx:
        a1, q1 = cast_all(np.dtype(np.complex128), a1, q1)
    if method in (None, "schur"):
        kernel = _core.solve_discrete_lyapunov_complex if cplx else _core.solve_discrete_lyapunov_real
        x, rcond = kernel(a1, q1)
        _warn_if_ill_conditioned(rcond, "the discrete Lyapunov equation")
        return x
    if method == "direct":
        return _discrete_lyapunov_direct(a1, q1)
    if method == "bilinear":
        return _discrete_lyapunov_bilinear(a1, q1)
    raise ValueError(f"Unknown solver {method!r}: use None, 'schur', 'direct' or 'bilinear'")


def _discrete_lyapunov_direct(a: np.ndarray, q: np.ndarray) -> np.ndarray:
    """vec(X) = (I − A ⊗ Ā)⁻¹ vec(Q), row-major vec: O(n⁶), small n only."""
    n = a.shape[0]
    lhs = np.eye(n * n, dtype=a.dtype) - np.kron(a, a.conj())
    try:
        x = np.linalg.solve(lhs, q.reshape(-1))
    except np.linalg.LinAlgError:
        raise LinAlgError("the discrete Lyapunov equation is singular (λᵢ λ̄ⱼ = 1)") from None
    return np.ascontiguousarray(x.reshape(n, n))


def _discrete_lyapunov_bilinear(a: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Map to Bᴴ X + X B = −C with B = (Aᴴ − I)(Aᴴ + I)⁻¹, C = 2 (A + I)⁻¹ Q (Aᴴ + I)⁻¹."""
    n = a.shape[0]
    eye = np.eye(n)
    ah = a.conj().T
    try:
        ahi_inv = np.linalg.inv(ah + eye)
        b = (ah - eye) @ ahi_inv
        c = 2.0 * np.linalg.solve(a + eye, q) @ ahi_inv
    except np.linalg.LinAlgError:
        raise LinAlgError("bilinear transform impossible: A has the eigenvalue −1") from None
    return solve_continuous_lyapunov(b.conj().T, -c)


def lyapunov_factor(a, b, *, discrete=False):
    """Cholesky factor of a Lyapunov solution, computed directly (Hammarling).

    Returns the lower-triangular ``L`` with ``X = L Lᵀ`` where ``X`` solves

    - ``A X + X Aᵀ + B Bᵀ = 0`` (``discrete=False``; `A` must be Hurwitz), or
    - ``A X Aᵀ − X + B Bᵀ = 0`` (``discrete=True``; spectral radius of `A` < 1).

    ``X`` is never formed: the factor comes from Hammarling's method on the real
    Schur form of `A`, so it stays accurate when ``X`` is nearly singular (the
    usual case for Gramians).

    Parameters
    ----------
    a : (N, N) array_like, real
    b : (N, M) array_like, real (any M ≥ 0)
    discrete : bool, keyword-only

    Returns
    -------
    L : (N, N) ndarray, lower triangular with nonnegative diagonal

    Raises
    ------
    ValueError
        When `A` is not stable (the message names an offending eigenvalue).

    Warns
    -----
    LinAlgWarning
        When the equation is ill-conditioned: the smallest ``|λᵢ + λⱼ|`` (resp.
        ``|1 − λᵢ λ̄ⱼ|``) over the eigenvalues of `A`, relative to ``‖A‖_F``
        (resp. ``max(1, ‖A‖_F²)``), is below 1e-12 (`A` is nearly unstable), so
        ``X`` may be inaccurate.
    """
    a1 = as_matrix(a, "a", allow_complex=False)
    n = require_square(a1, "a")
    b1 = as_matrix(b, "b", allow_complex=False)
    if b1.shape[0] != n:
        raise ValueError(f"b must have {n} rows to match a, got shape {b1.shape}")
    factor, rcond = _core.lyapunov_factor(a1, b1, bool(discrete))
    what = "the discrete Lyapunov equation" if discrete else "the Lyapunov equation"
    _warn_if_ill_conditioned(rcond, what)
    return factor


# ------------------------------------------------------------------ Riccati


def _are_validate(a, b, q, r, e, s, continuous: bool):
    """scipy's ``_are_validate_args``: same checks, same messages."""
    a1, b1, q1, r1 = (as_matrix(x, name) for x, name in ((a, "a"), (b, "b"), (q, "q"), (r, "r")))
    for name, mat in (("a", a1), ("q", q1), ("r", r1)):
        if mat.shape[0] != mat.shape[1]:
            raise ValueError(f"Matrix {name} should be square.")
    m, n = b1.shape
    if m != a1.shape[0]:
        raise ValueError("Matrix a and b should have the same number of rows.")
    if m != q1.shape[0]:
        raise ValueError("Matrix a and q should have the same shape.")
    if n != r1.shape[0]:
        raise ValueError("Matrix b and r should have the same number of cols.")
    for name, mat in (("q", q1), ("r", r1)):
        asym = np.linalg.norm(mat - mat.conj().T, 1)
        if mat.size and asym > np.spacing(np.linalg.norm(mat, 1)) * 100:
            raise ValueError(f"Matrix {name} should be symmetric/hermitian.")
    e1 = s1 = None
    if e is not None:
        e1 = as_matrix(e, "e")
        if e1.shape[0] != e1.shape[1]:
            raise ValueError("Matrix e should be square.")
        if m != e1.shape[0]:
            raise ValueError("Matrix a and e should have the same shape.")
    if s is not None:
        s1 = as_matrix(s, "s")
        if s1.shape != b1.shape:
            raise ValueError("Matrix b and s should have the same shape.")
    return a1, b1, q1, r1, e1, s1


#: A Riccati solution is reported unreliable (LinAlgWarning) when the
#: reciprocal condition of the subspace basis U₁ (X = U₂ U₁⁻¹) is below
#: _ARE_RCOND_WARN or the relative residual of the returned X (‖F(X)‖_F over
#: the sum of the norms of the equation's terms) is above _ARE_RESIDUAL_WARN.
#:
#: - rcond(U₁) < 1e-12 (the threshold of the Lyapunov family's separation test
#:   above): solving with U₁ may lose 12 of the 16 digits, and U₁ that close to
#:   singular means the stable subspace is nearly not a graph, i.e. the equation
#:   is close to one without a stabilizing solution (unstable modes barely
#:   reachable from B, huge ‖X‖): X is then highly sensitive to the data, even
#:   when the Newton steps bring its residual down. scipy raises below ε
#:   (so does gramian); between ε and 1e-12 it is silent.
#: - residual > √ε ≈ 1.5e-8: the relative residual is the backward error of X;
#:   the Schur method with Newton refinement reaches O(nε) (1e-16…1e-13 on
#:   scipy's CAREX/DAREX cases and the test problems), so a residual above √ε
#:   means the refinement failed and half the digits of X may be wrong.
_ARE_RCOND_WARN = 1e-12
_ARE_RESIDUAL_WARN = float(np.sqrt(np.finfo(float).eps))
#: - two routes disagree (the DARE's suspect Cayley solution and its QZ second
#:   opinion) by more than 1e-5 relative: one of them is that far off, and the
#:   residual cannot tell which (issue 9, cond X = 7e11: the kept one 1.2e-4 off at
#:   residual 7e-11). Below, the discarded route is usually the inaccurate one (a
#:   random n = 30 DARE of the test suite: 4.2e-6 apart, the kept one within 1e-9
#:   of scipy), so the threshold is not √ε.
_ARE_ROUTES_WARN = 1e-5


def _warn_if_are_unreliable(rcond: float, residual: float, what: str,
                            disagreement: float = 0.0) -> None:
    reasons = []
    if disagreement > _ARE_ROUTES_WARN:
        reasons.append(
            f"two solution methods (Cayley-transformed Schur, QZ on the extended pencil) "
            f"give solutions {disagreement:.1e} apart (relative): the equation is ill conditioned"
        )
    if rcond < _ARE_RCOND_WARN:
        reasons.append(
            f"the stable subspace basis U₁ is nearly singular (reciprocal condition {rcond:.1e}): "
            "the equation is close to one without a stabilizing solution"
        )
    if residual > _ARE_RESIDUAL_WARN:
        reasons.append(f"the relative residual of the solution is {residual:.1e}")
    if reasons:
        warnings.warn(
            f"{what}: the solution may be inaccurate: " + "; ".join(reasons),
            LinAlgWarning,
            stacklevel=4,
        )


def _solve_are(kernels, a, b, q, r, e, s, balanced, continuous):
    arrays = _are_validate(a, b, q, r, e, s, continuous)
    present = [x for x in arrays if x is not None]
    if _is_complex(*present):
        kernel = kernels[1]
        arrays = tuple(None if x is None else x.astype(np.complex128, copy=False) for x in arrays)
    else:
        kernel = kernels[0]
    x, rcond, _res_schur, residual, _refined, disagreement = kernel(*arrays, bool(balanced))
    what = "continuous" if continuous else "discrete"
    _warn_if_are_unreliable(rcond, residual, f"solve_{what}_are", disagreement)
    return x


def solve_continuous_are(a, b, q, r, e=None, s=None, balanced=True, method="auto"):
    """Solve the continuous-time algebraic Riccati equation (scipy.linalg compatible).

    ``Aᴴ X E + Eᴴ X A − (Eᴴ X B + S) R⁻¹ (Bᴴ X E + Sᴴ) + Q = 0`` for the
    stabilizing solution (``E = I`` and ``S = 0`` when omitted).

    The equation is reduced to ``E = I``, ``S = 0`` (explicit,
    condition-checked ``E⁻¹`` and ``R⁻¹``) and solved on its Hamiltonian matrix
    ``H`` by Laub's Schur method or by the matrix sign function of ``H``
    (iterated on the symmetric ``J H`` with a Bunch–Kaufman inverse), followed by
    Newton–Kleinman steps on the original equation (at least one, each kept
    only when it lowers the residual). Complex equations are solved through
    their real embedding, with ``method='auto'``.

    Parameters
    ----------
    a : (M, M) array_like
    b : (M, N) array_like
    q : (M, M) array_like, symmetric / Hermitian
    r : (N, N) array_like, symmetric / Hermitian, nonsingular
    e : (M, M) array_like, optional
        Nonsingular.
    s : (M, N) array_like, optional
    balanced : bool, optional
        Scale the Hamiltonian by ``diag(D, D⁻¹)`` (powers of two, structure
        preserving) before the eigenvalue computation (default True).
    method : {'auto', 'schur', 'sign'}, optional
        ``'schur'``: the Schur method. ``'sign'``: the sign function, no
        fallback (its failures raise). ``'auto'`` (default): the sign function
        from order 200 on, where it is faster,
        and the Schur method below; the sign result is accepted only when its
        iteration converged with well-conditioned iterates and the refined
        relative residual is at most 1e-13 (the Schur path's level on the test
        suites) and the closed loop is stable, else the Schur method is run, so
        ``'auto'`` is never less accurate than ``'schur'``. Only real equations
        take ``'schur'`` and ``'sign'``.

    Returns
    -------
    x : (M, M) ndarray
        The stabilizing solution (symmetric / Hermitian).

    Raises
    ------
    ValueError
        For inputs that scipy rejects (shapes, non-symmetric `q` or `r`, singular
        `r` or `e`, infs or NaNs). The singularity of `r` and `e` is judged by
        the core's LU-based condition estimate (reciprocal condition below
        1e-14), not by an SVD.
    SingularEquationError
        A :class:`numpy.linalg.LinAlgError`: when no stabilizing solution exists
        (Hamiltonian eigenvalues on or too close to the imaginary axis, for
        example an uncontrollable unstable mode) or it cannot be computed
        accurately, and when the computed X is not stabilizing: the eigenvalues
        of the closed loop ``E⁻¹(A − B K)``, ``K = R⁻¹(Bᴴ X E + Sᴴ)``, are
        checked (real parts below ``−10 n ε ‖A − B K‖``, balanced), not assumed.
        With ``method='sign'`` also when a sign iterate is ill-conditioned
        (Hamiltonian eigenvalues close to the imaginary axis relative to ‖H‖).
    ConvergenceError
        With ``method='sign'``: the sign iteration stagnated or took more than
        its step limit, or its refined residual is above 1e-13.

    Warns
    -----
    LinAlgWarning
        When the solution may be inaccurate: the stable subspace basis ``U₁``
        (``X = U₂ U₁⁻¹``) has a reciprocal condition below 1e-12 (the equation
        is close to one without a stabilizing solution) or the relative residual
        of X is above √ε (see ``_ARE_RCOND_WARN`` in the source).
    """
    if method not in ("auto", "schur", "sign"):
        raise ValueError(f"method must be 'auto', 'schur' or 'sign', not {method!r}")
    arrays = _are_validate(a, b, q, r, e, s, True)
    if _is_complex(*[x for x in arrays if x is not None]):
        if method != "auto":
            raise ValueError(f"method={method!r} applies to real equations only; use 'auto'")
        kernels = (_core.solve_continuous_are_real, _core.solve_continuous_are_complex)
        return _solve_are(kernels, a, b, q, r, e, s, balanced, continuous=True)
    x, rcond, _res_schur, residual, *_path = _core.solve_continuous_are_method(
        *arrays, bool(balanced), method)
    _warn_if_are_unreliable(rcond, residual, "solve_continuous_are")
    return x


def solve_discrete_are(a, b, q, r, e=None, s=None, balanced=True):
    """Solve the discrete-time algebraic Riccati equation (scipy.linalg compatible).

    ``Aᴴ X A − Eᴴ X E − (Aᴴ X B + S)(R + Bᴴ X B)⁻¹(Bᴴ X A + Sᴴ) + Q = 0`` for
    the stabilizing solution (``E = I`` and ``S = 0`` when omitted).

    Schur method on a Cayley transform of the symplectic pencil (no QZ and no
    inverse of `A`: singular `A` is fine), followed by Newton (Hewer) steps on
    the original equation (at least one, each kept only when it lowers the
    residual).

    Parameters
    ----------
    a : (M, M) array_like
    b : (M, N) array_like
    q : (M, M) array_like, symmetric / Hermitian
    r : (N, N) array_like, symmetric / Hermitian
        May be singular (then the equation is solved for ``X − ρ I`` with a
        nonsingular ``R + ρ BᴴB`` and the shifted data).
    e : (M, M) array_like, optional
        Nonsingular.
    s : (M, N) array_like, optional
    balanced : bool, optional
        Structure-preserving diagonal scaling of the pencil (default True).

    Returns
    -------
    x : (M, M) ndarray
        The stabilizing solution (symmetric / Hermitian).

    Raises
    ------
    ValueError
        For inputs that scipy rejects.
    SingularEquationError
        A :class:`numpy.linalg.LinAlgError`: when no stabilizing solution exists
        (pencil eigenvalues on or too close to the unit circle), when
        ``R + Bᴴ X B`` is singular, and when the computed X is not stabilizing:
        the eigenvalues of the closed loop ``E⁻¹(A − B K)``,
        ``K = (R + Bᴴ X B)⁻¹(Bᴴ X A + Sᴴ)``, are checked (moduli below
        ``1 − 10 n ε ‖A − B K‖``, balanced), not assumed.

    Warns
    -----
    LinAlgWarning
        As `solve_continuous_are`.
    """
    kernels = (_core.solve_discrete_are_real, _core.solve_discrete_are_complex)
    return _solve_are(kernels, a, b, q, r, e, s, balanced, continuous=False)


# --- generalized (bilinear / state-affine) Gramian equations (issue 12) -----------------


def _generalized_inputs(a, n_list, q):
    """Validated float64 ``(A, [Nᵢ], Q)`` of a generalized Gramian equation."""
    a1 = as_matrix(a, "a", allow_complex=False)
    n = require_square(a1, "a")
    if isinstance(n_list, np.ndarray) and n_list.ndim == 2:
        raise ValueError("n_list must be a list of (M, M) arrays, got one 2-D array: wrap it in a list")
    try:
        items = list(n_list)
    except TypeError:
        raise ValueError(f"n_list must be a list of (M, M) arrays, got {type(n_list).__name__}") from None
    ns = []
    for i, m in enumerate(items):
        mi = as_matrix(m, f"n_list[{i}]", allow_complex=False)
        if mi.shape != (n, n):
            raise ValueError(f"n_list[{i}] must have the shape {(n, n)} of a, got {mi.shape}")
        ns.append(mi)
    q1 = as_matrix(q, "q", allow_complex=False)
    if q1.shape != (n, n):
        raise ValueError(f"q must have the shape {(n, n)} of a, got {q1.shape}")
    if not np.allclose(q1, q1.T, rtol=0.0, atol=1e-12 * max(np.abs(q1).max(initial=0.0), 1e-300)):
        raise ValueError("q must be symmetric (the generalized Gramian equations are solved for symmetric Q)")
    return a1, ns, q1


def solve_generalized_stein(a, n_list, q, *, trans=False, tol=None, max_iter=None, return_info=False):
    """Solve the generalized Stein equation ``A X Aᵀ + Σᵢ Nᵢ X Nᵢᵀ − X + Q = 0``.

    The Gramian equation of discrete-time bilinear and state-affine systems
    (Al-Baiyat's eqs. (7) and (8)). Solved in Rust by a fixed-point iteration
    ``X_{k+1} = L⁻¹(Q + Σ Nᵢ X_k Nᵢᵀ)`` with the ordinary Stein operator
    ``L(X) = X − A X Aᵀ`` on one real Schur form of `A`; no n²×n² matrix is formed.

    Parameters
    ----------
    a : (M, M) array_like
        Real; its spectral radius must be < 1.
    n_list : list of (M, M) array_like
        The bilinear terms ``Nᵢ`` (may be empty: the ordinary Stein equation).
    q : (M, M) array_like
        Real symmetric right-hand side.
    trans : bool, optional
        Solve ``Aᵀ X A + Σᵢ Nᵢᵀ X Nᵢ − X + Q = 0`` instead (observability form).
    tol : float, optional
        Relative residual ``‖R‖_F / (‖Q‖_F + ‖X‖_F)`` of the full equation at
        which the iteration stops (default 1e-13).
    max_iter : int, optional
        Most fixed-point steps (default 20000).
    return_info : bool, optional
        Also return a dict with ``iterations``, ``residual`` (the relative residual
        reached), ``spectral_radius`` (estimate of ρ(L⁻¹Π), the contraction factor)
        and ``power_steps``.

    Returns
    -------
    x : (M, M) ndarray
        The symmetric solution.
    info : dict
        Only with ``return_info=True``.

    Raises
    ------
    ValueError
        For wrong shapes, list entries or NaN/Inf, a non-symmetric `q`, and
        (:class:`~gramian.exceptions.UnstableSystemError`) when no solution exists:
        ``ρ(A) ≥ 1`` or the operator ``W ↦ A W Aᵀ + Σ Nᵢ W Nᵢᵀ`` has spectral radius
        ≥ 1 (the message quotes the estimate of ρ(L⁻¹Π), which is < 1 exactly when
        that operator's spectral radius is, for stable A).
    ConvergenceError
        A :class:`numpy.linalg.LinAlgError`: the residual stalls above `tol`.
    """
    a1, ns, q1 = _generalized_inputs(a, n_list, q)
    x, info = _core.solve_generalized_stein_real(a1, ns, q1, bool(trans), tol, max_iter)
    return (x, info) if return_info else x


def solve_generalized_lyapunov(a, n_list, q, *, trans=False, tol=None, max_iter=None, return_info=False):
    """Solve the generalized Lyapunov equation ``A X + X Aᵀ + Σᵢ Nᵢ X Nᵢᵀ + Q = 0``.

    The Gramian equation of continuous-time bilinear systems
    ``x' = A x + Σ u_k N_k x + B u`` (``Q = B Bᵀ``). Note the sign convention
    ``+ Q = 0`` (Gramian form), unlike :func:`solve_continuous_lyapunov`.
    Solved by the fixed-point iteration ``X_{k+1} = L⁻¹(Q + Σ Nᵢ X_k Nᵢᵀ)``,
    ``L(X) = −(A X + X Aᵀ)``, on one real Schur form of `A`.

    Parameters
    ----------
    a : (M, M) array_like
        Real, stable (eigenvalues in the open left half-plane).
    n_list : list of (M, M) array_like
    q : (M, M) array_like
        Real symmetric.
    trans : bool, optional
        Solve ``Aᵀ X + X A + Σᵢ Nᵢᵀ X Nᵢ + Q = 0`` instead (observability form).
    tol : float, optional
        Relative residual ``‖R‖_F / (‖Q‖_F + 2‖A‖_F ‖X‖_F)`` at which the
        iteration stops (default 1e-13).
    max_iter : int, optional
    return_info : bool, optional
        As in :func:`solve_generalized_stein`.

    Returns
    -------
    x : (M, M) ndarray
    info : dict
        Only with ``return_info=True``.

    Raises
    ------
    ValueError
        As :func:`solve_generalized_stein`; no solution exists when the operator
        ``X ↦ A X + X Aᵀ + Σ Nᵢ X Nᵢᵀ`` is not stable (equivalently, for stable A,
        ρ(L⁻¹Π) ≥ 1, whose estimate the message quotes).
    ConvergenceError
        The residual stalls above `tol`.
    """
    a1, ns, q1 = _generalized_inputs(a, n_list, q)
    x, info = _core.solve_generalized_lyapunov_real(a1, ns, q1, bool(trans), tol, max_iter)
    return (x, info) if return_info else x


__all__ += ["solve_generalized_stein", "solve_generalized_lyapunov"]
