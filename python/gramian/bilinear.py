"""State-affine (discrete) and bilinear (continuous) systems and their balanced truncation.

* :class:`StateAffine` — Al-Baiyat's discrete-time polynomial state-affine system
  ``x(k+1) = A x + Σᵢ uⁱ Nᵢ x + Σᵢ uⁱ Bᵢ``, ``y = C x`` with a scalar input ``u``
  (term ``i`` carries the ``i``-th power of ``u``, ``i = 1 … l``).
* :class:`BilinearSystem` — ``x' = A x + Σ_k u_k N_k x + B u``, ``y = C x``.
* :func:`state_affine_bt` / :func:`bilinear_bt` — balancing of the generalized
  Gramians (Al-Baiyat, steps i–v; Al-Baiyat–Bettayeb; Benner–Damm for the
  continuous case) and truncation (26).

Generalized Gramians (the right-hand sides follow the paper's eq. (7)/(8), derived
from the reachability matrix ``P₁ = [B₁ … B_l]``, ``P_i = [A P_{i−1}, N₁ P_{i−1}, …]``):

* state-affine:  ``A W_r Aᵀ + Σ Nᵢ W_r Nᵢᵀ − W_r + Σᵢ Bᵢ Bᵢᵀ = 0``,
  ``Aᵀ W_o A + Σ Nᵢᵀ W_o Nᵢ − W_o + Cᵀ C = 0`` — every ``Bᵢ`` enters the
  reachability Gramian with weight one, ``Q = B̂ B̂ᵀ`` with ``B̂ = [B₁ … B_l]``;
* bilinear:  ``A P + P Aᵀ + Σ N_k P N_kᵀ + B Bᵀ = 0``,
  ``Aᵀ Q + Q A + Σ N_kᵀ Q N_k + Cᵀ C = 0``.

Both are solved in the Rust core (:func:`gramian.linalg.solve_generalized_stein`,
:func:`gramian.linalg.solve_generalized_lyapunov`). With every ``N = 0`` these are
the linear Gramians and the reduction is linear square-root balanced truncation.
No a-priori error bound is proven for the nonlinear systems: ``error_bound`` is None.
"""

from __future__ import annotations

import numpy as np

from ._validation import as_matrix
from .linalg import solve_generalized_lyapunov, solve_generalized_stein
from .reduction import Reduction, select_order
from .systems import StateSpace

__all__ = ["StateAffine", "BilinearSystem", "state_affine_bt", "bilinear_bt"]


def _real(x, name):
    return np.ascontiguousarray(as_matrix(x, name, allow_complex=False))


def _as_list(x, name):
    if isinstance(x, np.ndarray):
        raise ValueError(f"{name} must be a list of arrays (one per term), got a single array: wrap it in a list")
    try:
        return list(x)
    except TypeError:
        raise ValueError(f"{name} must be a list of arrays (one per term), got {type(x).__name__}") from None


def _column(x, name, n):
    v = np.asarray(x)
    if v.ndim == 1:
        v = v.reshape(-1, 1)
    v = _real(v, name)
    if v.shape != (n, 1):
        raise ValueError(f"{name} must be a vector of length {n} (shape ({n},) or ({n}, 1)), got shape {v.shape}")
    return v


def _square_list(items, name, n):
    out = []
    for i, m in enumerate(items):
        mi = _real(m, f"{name}[{i}]")
        if mi.shape != (n, n):
            raise ValueError(f"{name}[{i}] must have the shape {(n, n)} of A, got {mi.shape}")
        out.append(mi)
    return out


def _output_matrix(c, n):
    c1 = _real(np.atleast_2d(np.asarray(c)), "C")
    if c1.shape[1] != n:
        raise ValueError(f"C must have {n} columns (the order of A), got shape {c1.shape}")
    return c1


class StateAffine:
    """Discrete-time polynomial state-affine system (Al-Baiyat, eq. (1)).

    ``x(k+1) = A x(k) + Σᵢ u(k)ⁱ Nᵢ x(k) + Σᵢ u(k)ⁱ Bᵢ``, ``y(k) = C x(k)``,
    ``i = 1 … l``, with a scalar input ``u``.

    Parameters
    ----------
    A : (n, n) array_like
    N : list of l (n, n) array_like
        ``N[i-1]`` multiplies ``uⁱ x``.
    B : list of l vectors of length n
        ``B[i-1]`` multiplies ``uⁱ``; same length as `N` (pad with zeros).
    C : (p, n) array_like

    Attributes
    ----------
    A, N, B, C
        Validated float64 arrays (``B[i]`` of shape (n, 1)).
    n, m, p : int
        States, inputs (always 1, the scalar input), outputs.
    """

    def __init__(self, A, N, B, C):
        a = _real(A, "A")
        if a.shape[0] != a.shape[1]:
            raise ValueError(f"A must be square, got shape {a.shape}")
        n = a.shape[0]
        ns, bs = _as_list(N, "N"), _as_list(B, "B")
        if len(ns) != len(bs):
            raise ValueError(
                f"N and B must have one entry per power of the input each, got len(N) = {len(ns)} "
                f"and len(B) = {len(bs)} (pad the shorter list with zeros)"
            )
        if not ns:
            raise ValueError("N and B must have at least one term (the power u¹)")
        self.A = a
        self.N = _square_list(ns, "N", n)
        self.B = [_column(b, f"B[{i}]", n) for i, b in enumerate(bs)]
        self.C = _output_matrix(C, n)

    @property
    def n(self) -> int:
        return self.A.shape[0]

    @property
    def m(self) -> int:
        return 1

    @property
    def p(self) -> int:
        return self.C.shape[0]

    @property
    def terms(self) -> int:
        """Number of powers of the input ``l``."""
        return len(self.N)

    def __repr__(self) -> str:
        return f"StateAffine(n={self.n}, terms={self.terms}, p={self.p}, discrete)"

    def linear_part(self) -> StateSpace:
        """The linear system ``x+ = A x + B₁ u``, ``y = C x`` (``dt = 1``)."""
        return StateSpace(self.A, self.B[0], self.C, np.zeros((self.p, 1)), dt=1.0)

    def simulate(self, u, x0=None, *, return_x=False):
        """Output sequence for the input sequence `u`.

        Parameters
        ----------
        u : (K,) array_like
            Scalar inputs ``u(0) … u(K−1)``.
        x0 : (n,) array_like, optional
            Initial state (default zero).
        return_x : bool, optional
            Also return the states.

        Returns
        -------
        y : (K, p) ndarray
            ``y(k) = C x(k)``, ``k = 0 … K−1``.
        x : (K + 1, n) ndarray
            Only with ``return_x=True``: ``x(0) … x(K)``.
        """
        u1 = np.asarray(u, dtype=float).reshape(-1)
        if not np.isfinite(u1).all():
            raise ValueError("u must not contain infs or NaNs")
        x = np.zeros(self.n) if x0 is None else np.asarray(x0, dtype=float).reshape(-1)
        if x.shape != (self.n,):
            raise ValueError(f"x0 must have length {self.n}, got shape {x.shape}")
        xs = np.empty((len(u1) + 1, self.n))
        xs[0] = x
        bs = [b[:, 0] for b in self.B]
        for k, uk in enumerate(u1):
            nxt = self.A @ x
            power = 1.0
            for ni, bi in zip(self.N, bs):
                power *= uk
                nxt += power * (ni @ x + bi)
            x = nxt
            xs[k + 1] = x
        y = xs[:-1] @ self.C.T
        return (y, xs) if return_x else y


class BilinearSystem:
    """Continuous-time bilinear system ``x' = A x + Σ_k u_k N_k x + B u``, ``y = C x``.

    Parameters
    ----------
    A : (n, n) array_like
    N : list of m (n, n) array_like
        One per input (``N[k]`` multiplies ``u_k x``).
    B : (n, m) array_like
    C : (p, n) array_like

    Attributes
    ----------
    A, N, B, C
        Validated float64 arrays.
    n, m, p : int
    """

    def __init__(self, A, N, B, C):
        a = _real(A, "A")
        if a.shape[0] != a.shape[1]:
            raise ValueError(f"A must be square, got shape {a.shape}")
        n = a.shape[0]
        b = np.asarray(B)
        if b.ndim == 1:
            b = b.reshape(-1, 1)
        b = _real(b, "B")
        if b.shape[0] != n:
            raise ValueError(f"B must have {n} rows (the order of A), got shape {b.shape}")
        ns = _as_list(N, "N")
        if len(ns) != b.shape[1]:
            raise ValueError(
                f"N must have one matrix per input: B has {b.shape[1]} column(s), len(N) = {len(ns)}"
            )
        self.A, self.B = a, b
        self.N = _square_list(ns, "N", n)
        self.C = _output_matrix(C, n)

    @property
    def n(self) -> int:
        return self.A.shape[0]

    @property
    def m(self) -> int:
        return self.B.shape[1]

    @property
    def p(self) -> int:
        return self.C.shape[0]

    def __repr__(self) -> str:
        return f"BilinearSystem(n={self.n}, m={self.m}, p={self.p}, continuous)"

    def linear_part(self) -> StateSpace:
        """The linear system ``x' = A x + B u``, ``y = C x``."""
        return StateSpace(self.A, self.B, self.C, np.zeros((self.p, self.m)))

    def simulate(self, u, t, x0=None, *, rtol=1e-8, atol=1e-10, return_x=False):
        """Output at the times `t` for the input samples `u` (linearly interpolated).

        Integrated by :func:`scipy.integrate.solve_ivp` with the stiff BDF method
        and the exact Jacobian ``A + Σ u_k N_k``.

        Parameters
        ----------
        u : (len(t), m) or (len(t),) array_like
            Input values at the times `t` (callable ``u(t) -> (m,)`` also accepted).
        t : (K,) array_like
            Increasing times; the state at ``t[0]`` is `x0`.
        x0 : (n,) array_like, optional
            Default zero.
        rtol, atol : float, optional
            Integrator tolerances.
        return_x : bool, optional

        Returns
        -------
        y : (K, p) ndarray
        x : (K, n) ndarray
            Only with ``return_x=True``.
        """
        from scipy.integrate import solve_ivp

        t1 = np.asarray(t, dtype=float).reshape(-1)
        if t1.size < 1 or not np.isfinite(t1).all() or np.any(np.diff(t1) <= 0):
            raise ValueError("t must be a nonempty, finite, strictly increasing sequence")
        if callable(u):
            uf = lambda s: np.asarray(u(s), dtype=float).reshape(self.m)  # noqa: E731
        else:
            uu = np.asarray(u, dtype=float)
            if uu.ndim == 1:
                uu = uu.reshape(-1, 1)
            if uu.shape != (t1.size, self.m):
                raise ValueError(f"u must have shape ({t1.size}, {self.m}) (one row per time), got {uu.shape}")
            if not np.isfinite(uu).all():
                raise ValueError("u must not contain infs or NaNs")
            uf = lambda s: np.array([np.interp(s, t1, uu[:, k]) for k in range(self.m)])  # noqa: E731
        x = np.zeros(self.n) if x0 is None else np.asarray(x0, dtype=float).reshape(-1)
        if x.shape != (self.n,):
            raise ValueError(f"x0 must have length {self.n}, got shape {x.shape}")

        def jac(s, _x):
            us = uf(s)
            out = self.A.copy()
            for k, nk in enumerate(self.N):
                out += us[k] * nk
            return out

        def rhs(s, xs):
            return jac(s, xs) @ xs + self.B @ uf(s)

        if t1.size == 1:
            xs = x.reshape(1, -1)
        else:
            sol = solve_ivp(rhs, (t1[0], t1[-1]), x, method="BDF", t_eval=t1, jac=jac, rtol=rtol, atol=atol)
            if not sol.success:
                raise RuntimeError(f"integration failed: {sol.message}")
            xs = sol.y.T
        y = xs @ self.C.T
        return (y, xs) if return_x else y


def _factor(w: np.ndarray) -> np.ndarray:
    """A factor ``L`` with ``W = L Lᵀ``: the Cholesky factor (paper's step ii), or for a
    numerically semidefinite ``W`` the symmetric square root with the negative
    rounding-level eigenvalues set to zero."""
    try:
        return np.linalg.cholesky(w)
    except np.linalg.LinAlgError:
        lam, v = np.linalg.eigh(w)
        return v * np.sqrt(np.clip(lam, 0.0, None))


def _balance(wr, wo, order, tol, info):
    """Steps ii–iv: factors, SVD of ``L_oᵀ L_r``, the (square-root) projections."""
    lr, lo = _factor(wr), _factor(wo)
    u, s, vt = np.linalg.svd(lo.T @ lr)
    info.setdefault("warnings", [])
    # values at rounding level of σ₁ carry no information: cap the order there
    floor = s[0] * 1e3 * np.finfo(float).eps * len(s) if s.size else 0.0
    max_order = int(np.count_nonzero(s > floor))
    r = select_order(s, order, tol, lambda v, k: 2.0 * float(np.sum(v[k:])), max_order=max_order, info=info)
    if r == 0:
        return s, np.zeros((len(s), 0)), np.zeros((0, len(s)))
    isq = 1.0 / np.sqrt(s[:r])
    t = (lr @ vt[:r].T) * isq
    ti = (u[:, :r].T @ lo.T) * isq[:, None]
    return s, t, ti


def _gramian_info(info, it_r, it_o):
    info["gramian_residuals"] = {"controllability": it_r["residual"], "observability": it_o["residual"]}
    info["gramian_iterations"] = {"controllability": it_r["iterations"], "observability": it_o["iterations"]}
    info["spectral_radius"] = it_r["spectral_radius"]


def state_affine_bt(A, N, B, C, order=None, *, tol=None) -> Reduction:
    """Balanced truncation of a discrete-time state-affine system (Al-Baiyat).

    Steps i–v of the paper: the generalized Gramians of eqs. (7)/(8)
    (``Q = Σᵢ Bᵢ Bᵢᵀ`` resp. ``Cᵀ C``), their Cholesky factors ``W_r = L_r L_rᵀ``,
    ``W_o = L_o L_oᵀ``, the SVD ``L_oᵀ L_r = U Σ Vᵀ``, the balancing transformation
    ``T = L_r V Σ^{-1/2}`` (``T⁻¹ = Σ^{-1/2} Uᵀ L_oᵀ``), and truncation (26) to the
    leading `order` states (computed as the square-root projections ``T_r``, ``T_r⁻``).

    Parameters
    ----------
    A, N, B, C
        As :class:`StateAffine` (or pass a :class:`StateAffine` as `A` and None for
        the others).
    order : int, optional
        States to keep.
    tol : float, optional, keyword-only
        Fewest states with ``2 Σ_{k>r} σ_k ≤ tol`` (a heuristic criterion borrowed
        from the linear case; no bound is proven here).

    Returns
    -------
    Reduction
        ``sys`` a :class:`StateAffine`, ``hsv`` the generalized singular values
        ``σᵢ = λᵢ(W_r W_o)^{1/2}``, ``error_bound`` None, ``T``/``Ti`` with
        ``sys.A == Ti @ A @ T``, ``info['gramians']`` = ``(W_r, W_o)``,
        ``info['gramian_residuals']``, ``info['gramian_iterations']``,
        ``info['spectral_radius']``.

    Raises
    ------
    ValueError
        Invalid input, or no Gramians exist (the spectral radius of
        ``W ↦ A W Aᵀ + Σ Nᵢ W Nᵢᵀ`` is ≥ 1).
    """
    sys = A if isinstance(A, StateAffine) and N is None and B is None and C is None else StateAffine(A, N, B, C)
    bhat = np.hstack(sys.B)
    wr, it_r = solve_generalized_stein(sys.A, sys.N, bhat @ bhat.T, return_info=True)
    wo, it_o = solve_generalized_stein(sys.A, sys.N, sys.C.T @ sys.C, trans=True, return_info=True)
    info: dict = {"gramians": (wr, wo)}
    _gramian_info(info, it_r, it_o)
    s, t, ti = _balance(wr, wo, order, tol, info)
    red = StateAffine(ti @ sys.A @ t, [ti @ m @ t for m in sys.N], [ti @ b for b in sys.B], sys.C @ t)
    return Reduction(sys=red, order=t.shape[1], method="state_affine_bt", hsv=s, error_bound=None,
                     T=t, Ti=ti, info=info)


def bilinear_bt(A, N, B, C, order=None, *, tol=None) -> Reduction:
    """Balanced truncation of a continuous-time bilinear system.

    The Gramians solve ``A P + P Aᵀ + Σ N_k P N_kᵀ + B Bᵀ = 0`` and
    ``Aᵀ Q + Q A + Σ N_kᵀ Q N_k + Cᵀ C = 0``; the balancing and truncation are
    those of :func:`state_affine_bt`.

    Parameters
    ----------
    A, N, B, C
        As :class:`BilinearSystem` (or a :class:`BilinearSystem` as `A`, None for
        the others).
    order : int, optional
    tol : float, optional, keyword-only
        As in :func:`state_affine_bt` (heuristic).

    Returns
    -------
    Reduction
        ``sys`` a :class:`BilinearSystem`; otherwise as :func:`state_affine_bt`.

    Raises
    ------
    ValueError
        Invalid input, or the generalized Lyapunov operator
        ``X ↦ A X + X Aᵀ + Σ N_k X N_kᵀ`` is not stable (no Gramians).
    """
    sys = (A if isinstance(A, BilinearSystem) and N is None and B is None and C is None
           else BilinearSystem(A, N, B, C))
    wr, it_r = solve_generalized_lyapunov(sys.A, sys.N, sys.B @ sys.B.T, return_info=True)
    wo, it_o = solve_generalized_lyapunov(sys.A, sys.N, sys.C.T @ sys.C, trans=True, return_info=True)
    info: dict = {"gramians": (wr, wo)}
    _gramian_info(info, it_r, it_o)
    s, t, ti = _balance(wr, wo, order, tol, info)
    red = BilinearSystem(ti @ sys.A @ t, [ti @ m @ t for m in sys.N], ti @ sys.B, sys.C @ t)
    return Reduction(sys=red, order=t.shape[1], method="bilinear_bt", hsv=s, error_bound=None,
                     T=t, Ti=ti, info=info)
