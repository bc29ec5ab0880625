"""Compensator order reduction with closed-loop weights (Enns, thesis ch. IV, Table IV.1).

For the loop ``u = −K y`` around the plant ``G`` (``p × m``, controller ``m × p``),
the reduction error ``K − K_r`` is a perturbation of the loop; by the stability
robustness theorem the loop with ``K_r`` stays stable when

* input uncertainty: ``‖(K − K_r) W‖∞ < 1``, ``W = G (I + K G)⁻¹`` as input weight;
* output uncertainty: ``‖W (K − K_r)‖∞ < 1``, the same ``W = (I + G K)⁻¹ G`` as
  output weight.

Everything here is orchestration; the numerics run in the Rust core
(``mor/compensator.rs``), on ONE real Schur form of the closed-loop matrix
``A_w``: the loop ``W`` of :func:`gramian.interconnect.closed_loop_weighting`
(Table IV.2) with that form and the loop's poles, the reduction of
:func:`gramian.frequency_weighted_bt` (which keeps an unstable part of ``K``
exactly) with the weight's Gramian on the same form, and ``E∞`` (the L∞ norm of
:func:`gramian.weighted_error`) on the error system's block triangular form
built from it.

Loop identity (Enns' Gramians, ``method='enns'``, as SLICOT SB16AD): driven at
the plant input from rest, the loop's controller state is the state of ``K``
in the cascade ``K·W``, so Enns' ``P`` is the controller block of the loop's
controllability Gramian, ``A_w P_w + P_w A_wᵀ + B_w B_wᵀ = 0`` (discrete:
``P_w = A_w P_w A_wᵀ + B_w B_wᵀ``), ``P = [P_w]_KK``; with output uncertainty
``Q = [Q_w]_KK``, ``A_wᵀ Q_w + Q_w A_w + C_wᵀ C_w = 0``. One Lyapunov factor on
the loop's Schur form replaces the ``K.n + G.n + K.n``-state cascade.

=========================  ==================================================
this module                counterpart
=========================  ==================================================
``compensator_reduction``  Enns Table IV.1; SLICOT SB16AD (loop ``u = +K y``)
=========================  ==================================================
"""

from __future__ import annotations

import numbers
import time

import numpy as np

from . import _core
from .reduction import Reduction
from .systems import StateSpace, as_statespace
from .weighted import _check_method, _check_route, _reduce

__all__ = ["compensator_reduction"]

_UNCERTAINTY = ("input", "output")


def _tuple(s: StateSpace):
    return (s.A, s.B, s.C, s.D)


def _closed_loop(plant: StateSpace, controller: StateSpace):
    """Return ``(W, (T, Z), poles, stable)`` of the loop ``u = −K y`` (Table IV.2).

    The weighting, the real Schur form of its ``A`` (the closed-loop matrix), its
    eigenvalues and their stability, from one Schur form in the core.
    """
    w, t, z, poles, stable = _core.closed_loop(_tuple(plant), _tuple(controller),
                                              plant.dt is not None)
    return StateSpace(*w, dt=plant.dt), (t, z), poles, stable


def compensator_reduction(plant, controller, order, *, uncertainty="input",
                          method="enns", solver="auto") -> Reduction:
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
    solver : {'auto', 'schur', 'sign'}, keyword-only
        The closed loop's real Schur form is computed anyway (for the loop
        check and ``E_inf``). ``'auto'`` and ``'schur'``: with
        ``method='enns'`` the weighted side's Gramian is the loop identity's
        (the controller block of the loop's Gramian, a Hammarling factor on
        that form; the module documentation) and the controller's own Gramian
        takes the route of :func:`balanced_truncation` (``'auto'``) or the
        Schur path; with the other methods the Schur path of
        :func:`frequency_weighted_bt` on the given form. ``'sign'``
        (``method='enns'`` only) runs the certified sign (discrete: squared
        Smith) iteration on the cascade ``K·W`` (or ``W·K``) of
        ``K.n + G.n + K.n`` states instead. ``info['gramian_method']`` says
        which ran (for the controller's own Gramian under the loop identity).

    Returns
    -------
    Reduction
        The :func:`frequency_weighted_bt` result for ``K`` (``sys`` = ``K_r``,
        ``hsv`` = weighted singular values, ``method`` =
        ``'compensator_reduction/<method>'``), with in ``info`` additionally
        ``E_inf`` (the L∞ norm, as :func:`weighted_error` computes it, to
        1e-10 relative), ``E_inf_frequency``, ``closed_loop_stable``,
        ``closed_loop_poles`` (of ``G`` with ``K_r``), ``uncertainty``,
        ``loop_identity`` (whether Enns' weighted Gramian came from the loop
        identity) and the wall times ``time_loop`` (weighting, Schur form,
        poles), ``time_reduction`` (weighted Gramians and truncation),
        ``time_E_inf`` and ``time_closed_loop_poles`` (the loop with ``K_r``).

    Raises
    ------
    ValueError
        Incompatible plant and controller dimensions, different time domains,
        a loop with the full controller that is ill posed or unstable, `order`
        out of range, unknown `uncertainty`, `method` or `solver` (or
        ``solver='sign'`` with a method other than ``'enns'``).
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
    _check_method(method)
    _check_route(method, solver)
    t0 = time.perf_counter()
    try:
        w, schur, poles, stable = _closed_loop(g, k)
    except ValueError as exc:
        raise ValueError(
            f"the loop of the plant with the full controller is ill posed: {exc}"
        ) from None
    if not stable:
        worst = poles[np.argmax(poles.real if g.dt is None else np.abs(poles))]
        raise ValueError(
            "the loop of the plant with the full controller (u = −K y) is unstable "
            f"(closed-loop pole {np.round(worst, 6)}); compensator reduction needs a "
            "stabilizing controller"
        )
    t1 = time.perf_counter()
    # W is validated above (dimensions from the loop, stability = the loop's).
    inputs = uncertainty == "input"
    wi, wo = (w, None) if inputs else (None, w)
    schurs = (schur, None) if inputs else (None, schur)
    given = None
    if method == "enns" and solver != "sign":  # the loop identity: Enns' P (Q) from the loop's Gramian
        factor = _core.loop_gramian_factor(_tuple(g), _tuple(k), schur, uncertainty,
                                           g.dt is not None)
        given = (uncertainty, factor)
    red = _reduce(k, int(order), None, wi, wo, method, equilibrate=True, schurs=schurs,
                  solver=solver, given=given)
    t2 = time.perf_counter()
    e_inf, peak = _core.compensator_error(_tuple(g), _tuple(k), _tuple(red.sys), schur,
                                          uncertainty, g.dt is not None, 1e-10)
    if g.dt is not None:
        peak = peak / g.dt
    t3 = time.perf_counter()
    info = dict(red.info)
    try:
        _, _, loop, stable = _closed_loop(g, red.sys)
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
        loop_identity=given is not None,
        time_loop=t1 - t0,
        time_reduction=t2 - t1,
        time_E_inf=t3 - t2,
        time_closed_loop_poles=time.perf_counter() - t3,
    )
    return Reduction(sys=red.sys, order=red.order, method=f"compensator_reduction/{method}",
                     hsv=red.hsv, error_bound=red.error_bound, T=red.T, Ti=red.Ti, info=info)
