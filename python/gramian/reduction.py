"""The balanced-truncation family: Hankel singular values, BT and SPA.

Every method returns a :class:`Reduction`. The Gramian factors come from
Hammarling's method on one real Schur form of ``A`` or, for continuous-time
systems of order ≥ ``SIGN_MIN_ORDER``, from the certified matrix sign function
(discrete-time systems of order ≥ ``SMITH_MIN_ORDER``: the certified squared
Smith iteration) with automatic fallback to the Schur path (``solver=``, see :func:`hsv`); the
SVD of the factor product, the projections and the reduced matrices are
computed in the Rust core.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field
from typing import Any, Callable, Optional

import numpy as np

from . import _core
from .exceptions import LinAlgWarning, UnstableSystemError
from .systems import StateSpace, as_statespace
from .systems import equilibrate as equilibrate_system

__all__ = [
    "Reduction",
    "hsv",
    "balanced_truncation",
    "schur_bt",
    "singular_perturbation",
]

#: Hankel singular values closer than this (relative) count as one repeated value.
REPEATED_RTOL = _core.repeated_rtol()

#: The smallest order for which ``solver='auto'`` tries the sign function
#: (continuous time; measured crossover with the Schur path, see the core's
#: ``mor/route.rs``).
SIGN_MIN_ORDER = _core.sign_min_order()

#: The smallest order for which ``solver='auto'`` tries the squared Smith
#: iteration (discrete time; measured crossover with the Schur path, see the
#: core's ``mor/route.rs``).
SMITH_MIN_ORDER = _core.smith_min_order()

_SOLVERS = ("auto", "schur", "sign")

_SOLVER_DOC = """solver : {'auto', 'schur', 'sign'}, keyword-only
        How the two Gramians are computed. ``'schur'``: one real Schur form of
        ``A`` and Hammarling's method (SLICOT ``AB09AD``'s path; continuous and
        discrete time). ``'sign'``: the level-3 iteration (matrix products and
        factorizations only, no Schur form), which is the dual factored matrix
        sign iteration in continuous time and the squared Smith iteration in
        discrete time (``info['gramian_method']`` is ``'sign'`` or ``'smith'``
        accordingly), accepted only when certified; otherwise an exception with
        the reason. Sign function (faster than the Schur path from n ≈ 250 on):
        every iterate well conditioned, quadratic convergence to ``−I`` within
        16 steps, factor ranks ≤ n/2, relative Lyapunov residuals ≤ 1e-11;
        otherwise :class:`~gramian.exceptions.SingularEquationError` (an
        iterate is ill conditioned: an eigenvalue near the imaginary axis, a
        large Jordan block), :class:`~gramian.exceptions.UnstableSystemError`
        (``A`` not Hurwitz) or :class:`~gramian.exceptions.ConvergenceError`
        (slow convergence, i.e. an eigenvalue within about 1e-5 relative of the
        imaginary axis; stagnation; a Gramian of high numerical rank; the
        residual). Squared Smith (``A_{k+1} = A_k²``, factors
        ``[S_k, A_k S_k]`` compressed): the powers must prove a spectral radius
        ≤ 1 − √ε, factor ranks ≤ n/4 (checked after every step, so a Gramian of
        high numerical rank is refused early), relative Stein residuals
        ≤ 1e-11; otherwise :class:`~gramian.exceptions.UnstableSystemError`
        (``A`` not Schur-stable or an eigenvalue within about √ε of the unit
        circle) or :class:`~gramian.exceptions.ConvergenceError` (rank limit,
        residual). ``'auto'`` (default): the sign function for continuous-time
        systems with ``n ≥ SIGN_MIN_ORDER``, the squared Smith iteration for
        discrete-time systems with ``n ≥ SMITH_MIN_ORDER``, falling back to the
        Schur path whenever they are not certified (``info['gramian_fallback']``
        says why), the Schur path otherwise. The sign and Smith factors have
        rank ``k < n``: the Hankel singular values beyond are reported as
        exactly ``0.0`` (each is below ``info['hsv_floor']``, about
        ``2e-6 √(nε) ‖R‖₂‖L‖₂``, the effect of the factor compression)."""


def _check_solver(solver) -> str:
    if not isinstance(solver, str) or solver not in _SOLVERS:
        raise ValueError(f"solver must be 'auto', 'schur' or 'sign', got {solver!r}")
    return solver


@dataclass
class Reduction:
    """Result of a model-reduction method.

    Attributes
    ----------
    sys : StateSpace
        The reduced system.
    order : int
        Number of states of `sys`.
    method : str
        Name of the method (with its variant, e.g. ``'balanced_truncation/sqrt'``).
    hsv : ndarray or None
        The singular values the method truncated on (full length; on the
        sign-function Gramian route the values beyond the factor rank are
        reported as exactly 0.0, each below ``info['hsv_floor']``).
    error_bound : float or None
        The a-priori bound the method guarantees on ``‖G − G_r‖∞``.
    T, Ti : ndarray or None
        Right and left projection matrices, ``sys.A == Ti @ A @ T``, where defined.
    info : dict
        Diagnostics: timings, warnings, minimal order, ...
    """

    sys: StateSpace
    order: int
    method: str
    hsv: Optional[np.ndarray] = None
    error_bound: Optional[float] = None
    T: Optional[np.ndarray] = None
    Ti: Optional[np.ndarray] = None
    info: dict = field(default_factory=dict)

    def __repr__(self) -> str:
        bound = "None" if self.error_bound is None else f"{self.error_bound:.3e}"
        return f"Reduction(method={self.method!r}, order={self.order}, error_bound={bound}, sys={self.sys!r})"


def _equilibrated(s: StateSpace, on) -> tuple[StateSpace, Optional[np.ndarray]]:
    """The system the kernels work on and its scaling (None when `on` is False)."""
    if not isinstance(on, (bool, np.bool_)):
        raise ValueError(f"equilibrate must be True or False, got {on!r}")
    if not on or s.n == 0:
        return s, None
    work, d = equilibrate_system(s, always=False)
    return (work, d) if work is not s else (s, None)


def _unscaled(t: Optional[np.ndarray], ti: Optional[np.ndarray], d: Optional[np.ndarray]):
    """Projections of the equilibrated system mapped back: ``T = D T̃``, ``Ti = T̃i D⁻¹``."""
    if d is None or t is None or ti is None:
        return t, ti
    return d[:, None] * t, ti / d[None, :]


def _diagnostics(bal, info: dict, t: Optional[np.ndarray] = None) -> None:
    """``info['gramian_residuals']`` (relative, from the factors, in the coordinates
    the Gramians were computed in; estimated from 16 random probes in O(n²), within
    a factor 0.57–1.46 of the exact value) and ``info['cond_T']`` (σ_max/σ_min of `T`)."""
    rp, rq = bal.gramian_residuals(estimate=True)
    info["gramian_residuals"] = {"controllability": rp, "observability": rq}
    if t is not None:
        info["cond_T"] = _condition(t)


def _balancing_free_conditioning(t, ti, values, r: int, info: dict) -> None:
    """``info['cond_projection'] = ‖T‖₂ ‖Ti‖₂`` of the balancing-free projection (in the
    coordinates it was computed in) and a ``LinAlgWarning`` when rounding amplified by
    it, about ``ε ‖T‖ ‖Ti‖ σ₁``, exceeds ten times the error bound: ``T`` is
    orthonormal but ``Ti = (Wᵀ T)⁻¹ Wᵀ`` grows like ``σ₁ / σ_r`` when the last kept
    value is near the rounding level (e.g. 1e8 at σ₈ ≈ 5e-11 σ₁), and the transfer
    function is then that much less accurate than the square-root method's."""
    if r == 0 or not len(values) or values[0] == 0:
        info["cond_projection"] = 1.0
        return
    cond = float(np.linalg.norm(t, 2) * np.linalg.norm(ti, 2))
    info["cond_projection"] = cond
    noise = np.finfo(float).eps * cond * float(values[0])
    bound = tail_bound(values, r)
    if noise > 10 * max(bound, len(values) * np.finfo(float).eps * float(values[0])):
        msg = (f"the balancing-free projection is ill conditioned (‖T‖‖Ti‖ = {cond:.1e}): "
               f"rounding may add about {noise:.1e} to the error, above the bound {bound:.1e}; "
               "method='sqrt' does not have this amplification")
        info.setdefault("warnings", []).append(msg)
        warnings.warn(msg, LinAlgWarning, stacklevel=4)


def _condition(t: np.ndarray) -> float:
    """``σ_max / σ_min`` of an n × r matrix (1 when empty, ∞ when rank deficient)."""
    sv = np.linalg.svd(t, compute_uv=False) if t.size else np.zeros(0)
    if not sv.size:
        return 1.0
    return float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf")


def _balancer(sys: StateSpace, method_name: str, solver: str = "schur"):
    try:
        return _core.Balancer(sys.A, sys.B, sys.C, sys.D, sys.dt is not None, _check_solver(solver))
    except UnstableSystemError as exc:
        raise UnstableSystemError(
            f"{method_name} needs an asymptotically stable system: {exc}. For unstable or "
            "marginally stable systems use unstable_bt (keeps the unstable part), shifted_bt "
            "(frequency shift) or lqg_bt (LQG balancing)."
        ) from None


def hsv(sys, *, equilibrate=True, solver="auto") -> np.ndarray:
    """Hankel singular values of a stable system, descending.

    Continuous or discrete time; computed from factors of the two Gramians and
    the SVD of their product.

    Parameters
    ----------
    sys : system
        Asymptotically stable, continuous or discrete time.
    equilibrate : bool, keyword-only
        Equilibrate the state first (:func:`equilibrate`, default True): the
        values do not depend on the state coordinates, their accuracy does.
    {solver}

    Returns
    -------
    ndarray
        All n values (values below the compression level of the sign and Smith
        routes are reported as 0.0).
    """
    _check_solver(solver)
    s, _ = _equilibrated(as_statespace(sys), equilibrate)
    return np.asarray(_balancer(s, "hsv", solver).hsv())


def tail_bound(values: np.ndarray, r: int) -> float:
    """``2 Σ_{k>r} σ_k``: the H∞ error bound of balanced truncation / SPA at order r
    (``inf`` when it exceeds the largest float, as for Hankel values near 1e308)."""
    with np.errstate(over="ignore"):
        return float(2.0 * np.sum(values[r:]))


def check_order_or_tol(order, tol, n: int) -> Optional[int]:
    """Validate the ``order=`` / ``tol=`` pair of a reduction of an n-state system.

    Exactly one must be given; returns `order` as an int in ``0..n`` (or None).
    """
    if (order is None) == (tol is None):
        raise ValueError("give exactly one of order= (number of states) or tol= (error bound)")
    if order is None:
        return None
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)):
        raise ValueError(f"order must be an integer, got {order!r}")
    order = int(order)
    if not 0 <= order <= n:
        raise ValueError(f"order must be between 0 and {n} (the number of states), got {order}")
    return order


def select_order(
    values: np.ndarray,
    order: Optional[int],
    tol: Optional[float],
    bound: Callable[[np.ndarray, int], float],
    *,
    max_order: Optional[int] = None,
    info: Optional[dict] = None,
) -> int:
    """Resolve ``order=`` / ``tol=`` into an order, never splitting a repeated value.

    `max_order` caps the order at the minimal-realization order (a warning goes
    into ``info['warnings']``).
    """
    n = len(values)
    max_order = n if max_order is None else max_order
    warnings_ = info.setdefault("warnings", []) if info is not None else []
    order = check_order_or_tol(order, tol, n)
    if order is not None:
        if order > max_order:
            warnings_.append(
                f"order {order} reduced to {max_order}, the order of a minimal realization "
                "(the other Hankel singular values are numerically zero)"
            )
            return max_order
        if 0 < order < n and _repeated(values, order):
            raise ValueError(
                f"order {order} splits the repeated Hankel singular value {values[order - 1]:.6g}; "
                f"use order {_previous_cut(values, order)} or {_next_cut(values, order)}"
            )
        return order
    if not np.isfinite(tol) or tol < 0:
        raise ValueError(f"tol must be a nonnegative number, got {tol!r}")
    for r in range(0, max_order + 1):
        if (r == 0 or r == n or not _repeated(values, r)) and bound(values, r) <= tol:
            return r
    return max_order


def same_value(a: float, b: float) -> bool:
    """Whether two Hankel singular values count as one repeated value.

    The core's definition (``hankel.rs``, ``repeated``): both positive and
    ``|a − b| ≤ REPEATED_RTOL · max(a, b)``.
    """
    return _core.repeated_hsv(float(a), float(b))


def _repeated(values: np.ndarray, r: int) -> bool:
    return same_value(values[r - 1], values[r])


def _previous_cut(values, r):
    while r > 0 and _repeated(values, r):
        r -= 1
    return r


def _next_cut(values, r):
    while r < len(values) and _repeated(values, r):
        r += 1
    return r


def _reduced_system(parts, sys: StateSpace) -> StateSpace:
    a, b, c, d = parts[:4]
    return StateSpace(a, b, c, d, dt=sys.dt)


def _route_info(bal, info: dict) -> float:
    """Record which Gramian solver ran (``gramian_method``, ``gramian_fallback``,
    ``sign_iterations`` and ``sign_residuals`` where the sign iteration ran,
    ``smith_iterations`` and ``smith_residuals`` where the squared Smith
    iteration ran, ``hsv_floor``) and return the bound on the Hankel singular values the
    compression may have set to 0 (0 on the Schur path)."""
    route = bal.route()
    info["gramian_method"] = route["method"]
    info["gramian_fallback"] = route["fallback"]
    for kind in ("sign", "smith"):
        if f"{kind}_iterations" in route:
            info[f"{kind}_iterations"] = route[f"{kind}_iterations"]
            rc, ro = route[f"{kind}_residuals"]
            info[f"{kind}_residuals"] = {"controllability": rc, "observability": ro}
    info["hsv_floor"] = route["hsv_floor"]
    return route["hsv_floor"]


def compression_bound(values: np.ndarray, floor: float) -> float:
    """``2 · (number of values reported as 0) · floor``: what the Hankel singular
    values dropped by the sign / Smith routes' factor compression (each ≤ `floor`, to
    first order) may add to ``2 Σ tail`` (0 when `floor` is 0)."""
    if floor <= 0:
        return 0.0
    return float(2.0 * floor * np.count_nonzero(values == 0))


def _balanced_setup(sys, method_name: str, order, tol, bound=None, equilibrate=True,
                    solver="schur"):
    """Balance a stable system once and resolve the order.

    `bound(values, r, minimal_order)` is the method's error bound at order r
    (default: ``2 Σ tail``, plus :func:`compression_bound` on the sign and Smith routes).
    Returns the user's system, the balancer of the (equilibrated) system, the
    values, the order, info and the scaling ``d`` (None without equilibration).
    """
    _check_solver(solver)
    s = as_statespace(sys)
    work, scaling = _equilibrated(s, equilibrate)
    info: dict[str, Any] = {}
    t0 = time.perf_counter()
    bal = _balancer(work, method_name, solver)
    values = np.asarray(bal.hsv())
    info["time_gramians"] = time.perf_counter() - t0
    extra = _route_info(bal, info)
    info["compression_bound"] = extra = compression_bound(values, extra)
    nmin = info["minimal_order"] = bal.minimal_order()
    if bound is None:
        def at_order(v, r):
            return tail_bound(v, r) + extra
    else:
        def at_order(v, r):
            return bound(v, r, nmin) + extra
    r = select_order(values, order, tol, at_order, max_order=nmin, info=info)
    info["equilibrated"] = scaling is not None
    return s, bal, values, r, info, scaling


def balanced_truncation(sys, order=None, *, tol=None, method="sqrt", equilibrate=True,
                        solver="auto", frequency_band=None, time_interval=None) -> Reduction:
    """Balanced truncation (Moore) of a stable system.

    Parameters
    ----------
    sys : system
        gramian / python-control / scipy.signal system or (A, B, C[, D]) tuple;
        continuous or discrete time; must be asymptotically stable.
    order : int, optional
        Number of states to keep.
    tol : float, optional, keyword-only
        Keep the fewest states whose error bound ``2 Σ tail`` is ≤ `tol`.
    method : {'sqrt', 'balfree'}, keyword-only
        Square-root method (the reduced model is balanced) or the balancing-free
        square-root method of Varga (same transfer function, well-conditioned
        projection).
    equilibrate : bool, keyword-only
        Equilibrate the state first (default True): a diagonal power-of-2
        similarity ``x = D x̃`` (:func:`equilibrate`) so that badly scaled state
        coordinates do not spoil the Schur form and the Gramians; ``D`` is
        folded into ``T``/``Ti`` (``T = D T̃``, ``Ti = T̃i D⁻¹``), so
        ``sys.A == Ti @ A @ T`` holds for the given coordinates. False works on
        the coordinates as given.
    {solver}
    frequency_band : (w1, w2), optional, keyword-only
        Frequency-limited balanced truncation (Gawronski–Juang; MATLAB ``balred``
        ``FreqIntervals``, MORLAB ``ml_ct_flbt``): the Gramians restricted to
        ``w1 ≤ |ω| ≤ w2`` (rad per time unit, ``0 ≤ w1 < w2 ≤ inf``),
        ``P_Ω = S_Ω P + P S_Ωᵀ`` with ``S_Ω = S(w2) − S(w1)``,
        ``S(ω) = (i/2π) log((A + iωI)(A − iωI)⁻¹)`` (Schur–Parlett in the core),
        and dually ``Q_Ω``. They may be indefinite: they are factored by a
        symmetric eigendecomposition with the negative eigenvalues dropped (the
        unmodified Gramians, MORLAB's default), so the reduced model is not
        guaranteed stable (``info['stable']`` says) and there is no error bound.
        Continuous time only (discrete time: ``ValueError``); needs ``order``
        (``tol`` is refused); ``method`` 'sqrt' or 'balfree'; ``solver`` is not
        used (one real Schur form). ``(0, inf)`` gives plain balanced truncation.
    time_interval : (t0, t1), optional, keyword-only
        Time-limited balanced truncation (Gawronski–Juang; ``balred``
        ``TimeIntervals``, MORLAB ``ml_ct_tlbt``): ``P_T = e^{At0} P e^{Aᵀt0} −
        e^{At1} P e^{Aᵀt1}`` (``0 ≤ t0 < t1 ≤ inf``, Padé exponential of the Schur
        factor in the core), dually ``Q_T``; otherwise as `frequency_band`.
        Not together with `frequency_band`.

    Returns
    -------
    Reduction
        With `frequency_band` / `time_interval`: ``error_bound`` None, ``hsv``
        the limited singular values ``√eig(P₊ Q₊)`` of the factored limited
        Gramians, ``info['limited_gramians']`` ``'frequency'`` or ``'time'``,
        ``info['band_error']`` = max over a grid of the band of
        ``σ_max(G(iω) − G_r(iω))`` (``info['band_grid']`` points, see
        :func:`gramian.limited.band_error`) or ``info['interval_error']`` =
        max over a time grid of the interval of ``σ_max`` of the impulse-response
        error (``info['interval_grid']`` points, :func:`gramian.limited.interval_error`),
        ``info['negative_part']`` (per Gramian the most negative eigenvalue over
        the largest and the number dropped), ``info['stable']``, ``cond_T``,
        ``minimal_order`` and timings. Otherwise:
        With ``error_bound = 2 Σ_{k>r} σ_k`` (``‖G − G_r‖∞`` never exceeds it);
        on the sign and Smith routes plus ``info['compression_bound'] = 2 · (number of
        values reported as 0) · info['hsv_floor']``, the most the values the
        compression set to 0 can add (to first order in it), so that the bound
        (and the order chosen by `tol`) stays a bound. ``info`` also holds
        ``gramian_method`` (``'sign'``, ``'smith'`` or ``'schur'``),
        ``gramian_fallback`` (None, or why the sign / Smith iteration was not
        used), ``sign_iterations`` and ``sign_residuals`` (the sign iteration's
        certified relative Lyapunov residuals) where it ran, and likewise
        ``smith_iterations`` and ``smith_residuals`` (relative Stein residuals)
        where the squared Smith iteration ran.
        ``info`` holds ``gramian_residuals`` (relative residuals of the two
        Lyapunov/Stein equations, e.g. ``‖A P + P Aᵀ + B Bᵀ‖_F / (2‖A‖_F‖P‖_F +
        ‖B‖_F²)``, estimated from the Gramian factors in the equilibrated
        coordinates with 16 random probes: O(n²) work, within a factor
        0.57–1.46 of the exact value), ``cond_T`` (σ_max/σ_min of ``T``), ``minimal_order``,
        ``equilibrated`` and timings. For ``'balfree'`` also ``cond_projection`` =
        ``‖T‖₂ ‖Ti‖₂`` (computed coordinates): ``T`` is orthonormal, but ``Ti`` grows like
        ``σ₁ / σ_r`` and rounding of about ``ε · cond_projection · σ₁`` can add to the
        error; a ``LinAlgWarning`` says so when that exceeds ten times the bound.
    """
    if method not in ("sqrt", "balfree"):
        raise ValueError(f"method must be 'sqrt' or 'balfree', got {method!r}")
    if frequency_band is not None or time_interval is not None:
        from .limited import limited_bt

        s = as_statespace(sys)
        work, scaling = _equilibrated(s, equilibrate)
        return limited_bt(s, work, order, tol, method, frequency_band, time_interval, scaling,
                          _unscaled, _condition,
                          lambda red, r, name, values, t, ti, info: Reduction(
                              sys=red, order=r, method=name, hsv=values, error_bound=None,
                              T=t, Ti=ti, info=info))
    return _projected(sys, order, tol, method, f"balanced_truncation/{method}", equilibrate,
                      solver)


def _projected(sys, order, tol, projection: str, name: str, equilibrate, solver) -> Reduction:
    """Truncation by one of the core's projections ('sqrt', 'balfree', 'schur')."""
    s, bal, values, r, info, scaling = _balanced_setup(
        sys, name.split("/")[0], order, tol, equilibrate=equilibrate, solver=solver
    )
    t0 = time.perf_counter()
    parts = bal.truncate(r, projection)
    info["time_projection"] = time.perf_counter() - t0
    if projection == "balfree":
        _balancing_free_conditioning(parts[4], parts[5], values, r, info)
    t, ti = _unscaled(parts[4], parts[5], scaling)
    _diagnostics(bal, info, t)
    return Reduction(
        sys=_reduced_system(parts, s),
        order=r,
        method=name,
        hsv=values,
        error_bound=tail_bound(values, r) + info["compression_bound"],
        T=t,
        Ti=ti,
        info=info,
    )


def schur_bt(sys, order=None, *, tol=None, equilibrate=True, solver="auto") -> Reduction:
    """Schur balanced truncation (Safonov–Chiang) of a stable system.

    No balancing transformation: orthonormal bases ``V_R`` and ``V_L`` of the
    right and left invariant subspaces of ``P Q`` for its ``order`` largest
    eigenvalues ``σᵢ²``, then ``E = V_Lᵀ V_R = U_E Σ_E V_Eᵀ``,
    ``T = V_R V_E Σ_E^{-1/2}`` and ``Ti = Σ_E^{-1/2} U_Eᵀ V_Lᵀ``. The subspaces
    are taken from the Gramian factors (``P Q Lc V₁ = Lc V₁ Σ₁²``, so
    ``V_R = orth(Lc V₁)``, ``V_L = orth(Lo U₁)``) instead of Schur forms of the
    product ``P Q``, which would square the spread of the values. Same transfer
    function and bound (``2 Σ tail``) as :func:`balanced_truncation`; the
    reduced model is not balanced, and ``T`` stays well conditioned when the
    kept Hankel singular values span many orders of magnitude.

    Parameters
    ----------
    sys : system
        Asymptotically stable, continuous or discrete time.
    order : int, optional
        Number of states to keep.
    tol : float, optional, keyword-only
        Keep the fewest states whose bound ``2 Σ tail`` is ≤ `tol`.
    equilibrate : bool, keyword-only
        Equilibrate the state first (default True): a diagonal power-of-2
        similarity ``x = D x̃`` (:func:`equilibrate`) so that badly scaled state
        coordinates do not spoil the Schur form and the Gramians; ``D`` is
        folded into ``T``/``Ti`` (``T = D T̃``, ``Ti = T̃i D⁻¹``), so
        ``sys.A == Ti @ A @ T`` holds for the given coordinates. False works on
        the coordinates as given.
    {solver}

    Returns
    -------
    Reduction
        As :func:`balanced_truncation` (``info``: ``gramian_residuals``, ``cond_T``,
        ``gramian_method``, ``gramian_fallback``; the bound includes
        ``info['compression_bound']`` on the sign and Smith routes; also
        ``sign_iterations`` / ``sign_residuals`` or ``smith_iterations`` /
        ``smith_residuals`` where that iteration ran).

    Raises
    ------
    numpy.linalg.LinAlgError
        When ``E`` is numerically singular.
    """
    return _projected(sys, order, tol, "schur", "schur_bt", equilibrate, solver)


def singular_perturbation(sys, order=None, *, tol=None, equilibrate=True,
                          solver="auto") -> Reduction:
    """Balanced singular perturbation approximation (Liu–Anderson).

    Truncates the balanced realization by setting the derivatives (continuous)
    or increments (discrete) of the discarded states to zero, so the reduced
    model matches the steady-state gain ``G(0)`` (``G(1)`` in discrete time).
    Same error bound as balanced truncation, ``2 Σ tail``.

    Parameters
    ----------
    sys : system
        Asymptotically stable, continuous or discrete time.
    order : int, optional
        Number of states to keep.
    tol : float, optional, keyword-only
        Keep the fewest states whose bound ``2 Σ tail`` is ≤ `tol`.
    equilibrate : bool, keyword-only
        Equilibrate the state first (default True, see
        :func:`balanced_truncation`; no projection is returned here).
    {solver}

    Returns
    -------
    Reduction
        No ``T``/``Ti``; ``info`` holds ``gramian_residuals``, ``gramian_method``,
        ``gramian_fallback`` (and ``sign_iterations``, ``sign_residuals`` where
        the sign iteration ran, ``smith_iterations``, ``smith_residuals`` where
        the squared Smith iteration ran); the bound includes
        ``info['compression_bound']`` on the sign and Smith routes. The minimal
        realization the perturbation starts from has the order of the
        numerically nonzero values (at most the factors' rank on those routes).
    """
    s, bal, values, r, info, _ = _balanced_setup(
        sys, "singular_perturbation", order, tol, equilibrate=equilibrate, solver=solver
    )
    parts = bal.singular_perturbation(r)
    _diagnostics(bal, info)
    return Reduction(
        sys=_reduced_system(parts, s),
        order=r,
        method="singular_perturbation",
        hsv=values,
        error_bound=tail_bound(values, r) + info["compression_bound"],
        info=info,
    )


for _f in (hsv, balanced_truncation, schur_bt, singular_perturbation):
    _f.__doc__ = _f.__doc__.replace("{solver}", _SOLVER_DOC)
del _f
