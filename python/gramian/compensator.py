"""Compensator order reduction with closed-loop weights (Enns, thesis ch. IV, Table IV.1).

For the loop ``u = −K y`` around the plant ``G`` (``p × m``, controller ``m × p``),
the reduction error ``K − K_r`` is a perturbation of the loop; by the stability
robustness theorem the loop with ``K_r`` stays stable when

* input uncertainty: ``‖(K − K_r) W‖∞ < 1``, ``W = G (I + K G)⁻¹`` as input weight;
* output uncertainty: ``‖W (K − K_r)‖∞ < 1``, the same ``W = (I + G K)⁻¹ G`` as
  output weight.

Everything here is orchestration: the weighting is
:func:`gramian.interconnect.closed_loop_weighting` (Table IV.2), the reduction
:func:`gramian.frequency_weighted_bt` (which keeps an unstable part of ``K``
exactly), the error :func:`gramian.weighted_error`; all run in the Rust core.

=========================  ==================================================
this module                counterpart
=========================  ==================================================
``compensator_reduction``  Enns Table IV.1; SLICOT SB16AD (loop ``u = +K y``)
=========================  ==================================================
"""

from __future__ import annotations

import numbers

import numpy as np

from .interconnect import closed_loop_weighting, series
from .reduction import Reduction
from .systems import StateSpace, as_statespace
from .weighted import _METHODS, _reduce
from .weighted_error import weighted_error

__all__ = ["compensator_reduction"]

_UNCERTAINTY = ("input", "output")


def _loop_poles(plant: StateSpace, controller: StateSpace) -> np.ndarray:
    """Poles of the loop ``u = −K y``: eigenvalues of the closed-loop ``A`` (Table IV.2)."""
    return closed_loop_weighting(plant, controller).poles()


def _transpose(s: StateSpace) -> StateSpace:
    return StateSpace(s.A.T, s.C.T, s.B.T, s.D.T, dt=s.dt)


def _input_error(g: StateSpace, k: StateSpace, kr: StateSpace, w: StateSpace):
    """``‖(K − K_r) W‖∞`` on a realization with the closed-loop states once.

    ``K W = K G (I + K G)⁻¹ = I − S`` with ``S = (I + K G)⁻¹``, so
    ``(K − K_r) W = I − S − K_r W``. ``W`` from :func:`closed_loop_weighting` has
    the states ``[x_G; x_K]``, and ``S`` shares its ``(A_w, B_w)``: with
    ``M = (I + D_K D_G)⁻¹``, ``u = C_s x + D_s v``, ``C_s = −M [D_K C_G, C_K]``,
    ``D_s = M``. The realization of ``series(W, K_r)`` (states ``[x_w; x_r]``) with
    output matrices ``[−C_s − D_r C_w, −C_r]``, ``I − D_s − D_r D_w`` is then
    ``(K − K_r) W`` with ``n_G + n_K + r`` states, instead of ``n_K + r + n_G + n_K``
    of the plain cascade; its L∞ norm is :func:`weighted_error` against zero.
    """
    m = g.m
    mm = np.linalg.inv(np.eye(m) + k.D @ g.D)
    c_s = -mm @ np.hstack([k.D @ g.C, k.C])
    e = series(w, kr)
    c = np.hstack([-c_s - kr.D @ w.C, -kr.C])
    d = np.eye(m) - mm - kr.D @ w.D
    err = StateSpace(e.A, e.B, c, d, dt=g.dt)
    zero = StateSpace(np.zeros((0, 0)), np.zeros((0, m)), np.zeros((m, 0)), np.zeros((m, m)),
                      dt=g.dt)
    return weighted_error(err, zero)


def _stable(poles: np.ndarray, dt) -> bool:
    if poles.size == 0:
        return True
    if dt is None:
        return bool(np.max(poles.real) < 0)
    return bool(np.max(np.abs(poles)) < 1)


def compensator_reduction(plant, controller, order, *, uncertainty="input",
                          method="enns") -> Reduction:
    """Reduce a compensator with Enns' closed-loop weighting (Table IV.1).

    The loop is ``u = −K y`` around the plant ``G``. With the closed-loop
    weighting ``W = G (I + K G)⁻¹ = (I + G K)⁻¹ G`` (stable, its poles are the
    closed-loop poles), ``K`` is reduced by :func:`frequency_weighted_bt` with

    * ``uncertainty='input'``: ``input_weight=W``, so that
      ``E_inf = ‖(K − K_r) W‖∞``;
    * ``uncertainty='output'``: ``output_weight=W``, ``E_inf = ‖W (K − K_r)‖∞``.

    ``E_inf < 1`` guarantees that the loop of the full plant with ``K_r`` is
    stable; ``info['closed_loop_stable']`` reports whether it is, computed from the
    eigenvalues of that loop's ``A`` matrix (never assumed from ``E_inf``).

    Parameters
    ----------
    plant : system
        ``G``, ``p × m``, continuous or discrete time.
    controller : system
        ``K``, ``m × p``, in the time domain of `plant`; may be unstable (its
        unstable part is kept exactly, as in :func:`unstable_bt`). The loop with
        the full `K` must be well posed and stable.
    order : int
        Number of states of ``K_r`` (kept unstable states included),
        ``0 ≤ order ≤ K.n``.
    uncertainty : {'input', 'output'}, keyword-only
        Side on which the reduction error is represented (Table IV.1).
    method : {'enns', 'enhanced', 'wsl'}, keyword-only
        Weighted Gramians of :func:`frequency_weighted_bt`. With one weight,
        Enns' method already gives a stable ``K_r`` part for a stable ``K``.

    Returns
    -------
    Reduction
        The :func:`frequency_weighted_bt` result for ``K`` (``sys`` = ``K_r``,
        ``hsv`` = weighted singular values, ``method`` =
        ``'compensator_reduction/<method>'``), with in ``info`` additionally
        ``E_inf`` (the L∞ norm, by :func:`weighted_error`), ``E_inf_frequency``,
        ``closed_loop_stable``, ``closed_loop_poles`` (of ``G`` with ``K_r``) and
        ``uncertainty``.

    Raises
    ------
    ValueError
        Incompatible plant and controller dimensions, different time domains,
        a loop with the full controller that is ill posed or unstable, `order`
        out of range, unknown `uncertainty` or `method`.
    """
    if uncertainty not in _UNCERTAINTY:
        raise ValueError(f"uncertainty must be 'input' or 'output', got {uncertainty!r}")
    g = as_statespace(plant)
    k = as_statespace(controller)
    if (g.dt is None) != (k.dt is None) or (g.dt is not None and not np.isclose(g.dt, k.dt)):
        raise ValueError(
            "plant and controller must be in the same time domain (both continuous or both "
            f"discrete with the same dt), got plant dt={g.dt!r}, controller dt={k.dt!r}"
        )
    if (k.p, k.m) != (g.m, g.p):
        raise ValueError(
            f"the controller must be {g.m}×{g.p} (outputs × inputs) for a {g.p}×{g.m} plant "
            f"in the loop u = −K y, got a {k.p}×{k.m} controller"
        )
    if (not isinstance(order, numbers.Integral) or isinstance(order, bool)
            or not 0 <= order <= k.n):
        raise ValueError(
            f"order must be an integer in [0, {k.n}] (the controller has {k.n} states), "
            f"got {order!r}"
        )
    try:
        w = closed_loop_weighting(g, k)
    except ValueError as exc:
        raise ValueError(
            f"the loop of the plant with the full controller is ill posed: {exc}"
        ) from None
    poles = w.poles()
    if not _stable(poles, g.dt):
        worst = poles[np.argmax(poles.real if g.dt is None else np.abs(poles))]
        raise ValueError(
            "the loop of the plant with the full controller (u = −K y) is unstable "
            f"(closed-loop pole {np.round(worst, 6)}); compensator reduction needs a "
            "stabilizing controller"
        )
    if method not in _METHODS:
        raise ValueError(f"method must be 'enns', 'enhanced' or 'wsl', got {method!r}")
    # W is validated above (dimensions from the loop, stability = the loop's).
    wi, wo = (w, None) if uncertainty == "input" else (None, w)
    red = _reduce(k, int(order), None, wi, wo, method, equilibrate=True)
    if uncertainty == "input":
        e_inf, peak = _input_error(g, k, red.sys, w)
    else:  # ‖W (K − K_r)‖ = ‖(Kᵀ − K_rᵀ) Wᵀ‖, Wᵀ the weighting of the transposed loop
        gt, kt = _transpose(g), _transpose(k)
        e_inf, peak = _input_error(gt, kt, _transpose(red.sys), closed_loop_weighting(gt, kt))
    info = dict(red.info)
    try:
        loop = _loop_poles(g, red.sys)
        stable = _stable(loop, g.dt)
    except ValueError as exc:  # D of K_r makes the loop ill posed: not stable
        loop, stable = np.zeros(0, dtype=complex), False
        info["warnings"] = list(info.get("warnings", [])) + [
            f"the loop with the reduced controller is ill posed: {exc}"
        ]
    info.update(
        E_inf=float(e_inf),
        E_inf_frequency=float(peak),
        closed_loop_stable=stable,
        closed_loop_poles=loop,
        uncertainty=uncertainty,
    )
    return Reduction(sys=red.sys, order=red.order, method=f"compensator_reduction/{method}",
                     hsv=red.hsv, error_bound=red.error_bound, T=red.T, Ti=red.Ti, info=info)
