"""Frequency-weighted balanced truncation (Enns, thesis ch. III, Table III.1).

The weighted Gramians are computed in the Rust core (``mor/weighted.rs``): ``P``
is the leading block of the controllability Gramian of the cascade ``G·W_i``,
``Q`` that of the observability Gramian of ``W_o·G``, found block by block in the
Schur basis of ``A`` (the weight's own small Lyapunov equation, a Sylvester
equation for the coupling block, the plant block's Lyapunov equation with the
coupling term on its right-hand side). The square-root projection is the one of
:func:`balanced_truncation`.
"""

from __future__ import annotations

import time
from typing import Any, Optional

import numpy as np

from . import _core
from .exceptions import UnstableSystemError
from .norms import hinf_norm
from .reduction import (
    Reduction,
    _check_solver,
    _condition,
    _equilibrated,
    _route_info,
    _unscaled,
    check_order_or_tol,
    select_order,
    tail_bound,
)
from .systems import StateSpace, as_statespace
from .unstable import additive_decomposition

__all__ = ["frequency_weighted_bt"]

_METHODS = ("enns", "enhanced", "wsl")


def _weight(w, name: str, s: StateSpace, channels: int, side: str) -> Optional[StateSpace]:
    """Validate a weight and broadcast a SISO one over `channels` (``w(s)·I``).

    The weight must be stable, proper, in the time domain of `s` and of
    compatible dimensions.
    """
    if w is None:
        return None
    try:
        ws = as_statespace(w)
    except Exception as exc:  # python-control / scipy raise various types for improper TFs
        raise ValueError(
            f"{name} must be a proper system (a state-space realization): {exc}"
        ) from None
    if (ws.dt is None) != (s.dt is None) or (ws.dt is not None and not np.isclose(ws.dt, s.dt)):
        raise ValueError(
            f"{name} must have the same time domain as the system (dt={s.dt!r}), got dt={ws.dt!r}"
        )
    for mat, what in ((ws.A, "A"), (ws.B, "B"), (ws.C, "C"), (ws.D, "D")):
        if not np.all(np.isfinite(mat)):
            raise ValueError(f"{name}.{what} must not contain NaN or Inf")
    if ws.n and not ws.is_stable():
        raise ValueError(f"{name} must be stable (its poles: {np.round(ws.poles(), 6)})")
    touching = ws.p if side == "input" else ws.m
    if touching != channels:
        if ws.m == 1 and ws.p == 1:
            k = channels
            ws = StateSpace(np.kron(np.eye(k), ws.A), np.kron(np.eye(k), ws.B),
                            np.kron(np.eye(k), ws.C), np.kron(np.eye(k), ws.D), dt=ws.dt)
        else:
            if side == "input":
                raise ValueError(
                    f"input_weight has {touching} outputs but the system has {channels} inputs "
                    f"(input_weight must be {channels}×k, or SISO)"
                )
            raise ValueError(
                f"output_weight has {touching} inputs but the system has {channels} outputs "
                f"(output_weight must be k×{channels}, or SISO)"
            )
    return ws


def _parts(w: Optional[StateSpace]):
    return None if w is None else (w.A, w.B, w.C, w.D)


def _check_method(method) -> None:
    """``ValueError`` unless `method` names one of the weighted Gramians."""
    if method not in _METHODS:
        raise ValueError(f"method must be 'enns', 'enhanced' or 'wsl', got {method!r}")


def frequency_weighted_bt(sys, order=None, *, input_weight=None, output_weight=None,
                          method="enns", tol=None, equilibrate=True, solver="auto") -> Reduction:
    """Frequency-weighted balanced truncation (Enns) and its stable variants.

    Reduces ``G`` so that ``‖W_o (G − G_r) W_i‖∞`` is small. The weighted
    Gramians come from the cascade realizations of Enns' Table III.1: ``P`` is the
    leading n×n block of the controllability Gramian of ``G·W_i``, ``Q`` that of
    the observability Gramian of ``W_o·G`` (with no weight on a side, the plain
    Gramian of that side). They satisfy ``A P + P Aᵀ + X = 0`` and
    ``Aᵀ Q + Q A + Y = 0`` (Stein equations in discrete time) with right-hand
    sides ``X``, ``Y`` built from the weights, which may be indefinite. The
    states are then truncated by the square-root method of
    :func:`balanced_truncation` on ``(P, Q)``.

    Parameters
    ----------
    sys : system
        Continuous or discrete time. If it is unstable, the stable part of its
        additive decomposition (:func:`additive_decomposition`) is reduced with
        the weights and the unstable part is kept exactly.
    order : int, optional
        Number of states of the returned system, the kept unstable states
        included (as in :func:`unstable_bt`).
    input_weight, output_weight : system, optional, keyword-only
        Stable, proper weights in the same time domain as `sys`. `input_weight`
        feeds the system's m inputs (m×k transfer matrix), `output_weight` is
        fed by its p outputs (k×p). A SISO weight is broadcast over all channels
        (it stands for ``w(s)·I``). None means the identity.
    method : {'enns', 'enhanced', 'wsl'}, keyword-only
        * ``'enns'`` — Enns' Gramians (SLICOT AB09ID with ``JOBC = JOBO = 'S'``,
          ``ALPHAC = ALPHAO = 0``). With one weight the reduced model is stable;
          with both it may be unstable (see ``info['stable']``). No error bound.
        * ``'enhanced'`` — the stability-enhanced Gramians of Varga and Anderson,
          SLICOT AB09ID with ``JOBC = JOBO = 'E'``: ``X``, ``Y`` are replaced by
          their positive semidefinite parts (negative eigenvalues dropped), so
          ``P``, ``Q`` are Gramians of a realization of ``A`` and the reduced
          model is guaranteed stable. No error bound.
        * ``'wsl'`` — Wang, Sreeram and Liu (1999): ``X``, ``Y`` are replaced by
          their absolute values ``|X| = B̃ B̃ᵀ``, ``|Y| = C̃ᵀ C̃``; stable reduced
          model and the a-priori bound ``‖W_o (G − G_r) W_i‖∞ ≤ 2 ‖W_o L‖∞
          ‖K W_i‖∞ Σ_{j>r} σ_j`` with ``B = B̃ K``, ``C = L C̃`` (None when
          ``B`` is not in the range of ``B̃`` or ``C`` not in that of ``C̃ᵀ``).

        Enns' Gramians (hence ``hsv`` and the reduced transfer function) do not
        depend on the state coordinates of `sys` or of the weights. The modified
        variants act on the eigenvalues of ``X``, ``Y``, so their result depends on
        the coordinates of `sys` (it is invariant under orthogonal changes only;
        note the default equilibration), not on those of the weights.
    tol : float, optional, keyword-only
        Instead of `order`: the fewest states with ``2 Σ_{j>r} σ_j`` ≤ `tol`
        (times ``‖W_o L‖∞ ‖K W_i‖∞`` for ``'wsl'``: its error bound), σ the
        weighted singular values of the stable part.
    equilibrate : bool, keyword-only
        Equilibrate the state of `sys` first (default True), as in
        :func:`balanced_truncation`.
    solver : {'auto', 'schur', 'sign'}, keyword-only
        How the weighted Gramians are computed. ``'schur'``: block by block in
        one real Schur form of ``A`` (Sylvester equations for the coupling
        blocks, Hammarling factors; SLICOT AB09ID's path). ``'sign'``: the
        level-3 route of :func:`balanced_truncation` on the full cascade
        ``W_o·G·W_i`` (its realization is block triangular, so the rows of the
        plant's states of its Gramian factors factor Enns' ``P`` and ``Q``
        exactly): one certified dual matrix sign iteration in continuous time,
        the squared Smith iteration in discrete time, with the certification of
        :func:`balanced_truncation` (an exception with the reason when it
        fails). Only for ``method='enns'``: the enhanced and WSL variants modify
        the right-hand sides ``X``, ``Y`` built from the coupling blocks before
        a second Lyapunov solve, so they always take the Schur path
        (``'sign'`` with them is a ``ValueError``). ``'auto'`` (default): the
        level-3 route for ``method='enns'`` when the cascade has at least
        ``SIGN_MIN_ORDER`` (discrete: ``SMITH_MIN_ORDER``) states and its cost
        estimate ``0.65·N³`` (``N`` the cascade order) stays below the Schur
        path's ``n³ + n_w³ + n_v³`` (large weights make the Schur path cheaper),
        falling back
        to the Schur path whenever it is not certified; the Schur path
        otherwise. ``info['gramian_method']`` (``'sign'``, ``'smith'`` or
        ``'schur'``) and ``info['gramian_fallback']`` (None or why the level-3
        route was not used) report it; on the level-3 route the weighted
        singular values beyond the factor rank are exactly ``0.0`` (each below
        ``info['hsv_floor']``).

    Returns
    -------
    Reduction
        ``hsv``: the weighted Hankel singular values ``√λ(P Q)`` of the stable
        part (descending); ``error_bound``: the WSL bound for ``'wsl'``, None for
        ``'enns'`` and ``'enhanced'`` (no a-priori bound holds); ``method``:
        ``'frequency_weighted_bt/<method>'``; ``T``, ``Ti`` with
        ``sys.A == Ti @ A @ T``; ``info`` holds ``stable`` (checked on the
        eigenvalues of the reduced ``A``), ``n_unstable``, ``minimal_order``,
        ``rhs_min_eig`` (smallest eigenvalue of ``X`` and ``Y`` relative to their
        largest magnitude, for the modified variants; negative means the
        right-hand side was indefinite and modified), ``wsl_factors``
        (``‖W_o L‖∞``, ``‖K W_i‖∞``), ``gramian_method``, ``gramian_fallback``,
        ``hsv_floor`` (and ``sign_iterations``, ``sign_residuals`` or the
        ``smith_`` ones on the level-3 route; residuals of the cascade's
        Gramians) and timings.

    Raises
    ------
    ValueError
        Bad `order`/`tol`/`method`/`solver` (``'sign'`` needs ``method='enns'``); a weight that is unstable, improper, in the
        other time domain or of incompatible dimensions (the message says which).
    """
    s = as_statespace(sys)
    _check_method(method)
    _check_route(method, solver)
    wi = _weight(input_weight, "input_weight", s, s.m, "input")
    wo = _weight(output_weight, "output_weight", s, s.p, "output")
    order = check_order_or_tol(order, tol, s.n)
    if tol is not None and (not np.isfinite(tol) or tol < 0):
        raise ValueError(f"tol must be a nonnegative number, got {tol!r}")
    return _reduce(s, order, tol, wi, wo, method, equilibrate, solver=solver)


def _check_route(method, solver) -> None:
    """``ValueError`` unless `solver` is a solver name usable with `method`."""
    _check_solver(solver)
    if solver == "sign" and method != "enns":
        raise ValueError(
            f"solver='sign' computes Enns' Gramians only; method={method!r} modifies the "
            "Lyapunov right-hand sides and needs the Schur path (use solver='schur' or 'auto')"
        )


def _reduce(s, order, tol, wi, wo, method, equilibrate, schurs=(None, None),
            solver="auto", given=None) -> Reduction:
    """Run :func:`frequency_weighted_bt` on validated arguments.

    `wi`, `wo` are stable weights of matching dimensions or None: the stable path,
    or the split one when the plant is unstable. `schurs` holds, for `wi` and
    `wo`, a real Schur form ``(T, Z)`` of the weight's ``A`` that the caller has
    already (or None): the core checks and reuses it instead of computing it again
    (and ``solver='auto'`` then takes the Schur path). `solver` as in
    :func:`frequency_weighted_bt`. `given` = ``(side, F)`` (``'input'`` or
    ``'output'``, ``method='enns'``): Enns' Gramian of that side is ``F Fᵀ`` in
    the coordinates of `s` (the compensator's loop identity), mapped along with
    the equilibration and the stable part; the other side by `solver`.
    """
    _check_method(method)
    _check_route(method, solver)
    name = f"frequency_weighted_bt/{method}"
    try:
        return _stable(s, order, tol, wi, wo, method, name, equilibrate, schurs, solver, given)
    except UnstableSystemError as exc:
        if "plant" not in str(exc):
            raise
    return _unstable(s, order, tol, wi, wo, method, name, equilibrate, schurs, solver, given)


def _mapped(given, t, ti):
    """`given` = ``(side, F)`` in the coordinates ``x = T x̃``: ``F ↦ Ti F``
    (controllability) or ``Tᵀ F`` (observability)."""
    if given is None:
        return None
    side, f = given
    return side, (ti @ f if side == "input" else t.T @ f)


def _stable(s, order, tol, wi, wo, method, name, equilibrate, schurs, solver,
            given=None) -> Reduction:
    work, scaling = _equilibrated(s, equilibrate)
    if scaling is not None:
        given = _mapped(given, np.diag(scaling), np.diag(1.0 / scaling))
    info: dict[str, Any] = {"n_unstable": 0}
    t0 = time.perf_counter()
    if given is not None:
        bal = _core.given_factor_balancer(work.A, work.B, work.C, work.D, work.dt is not None,
                                          given[0], np.ascontiguousarray(given[1]), solver)
        k = lo = None
        ratios = (0.0, 0.0)
    else:
        bal, k, lo, ratios = _core.weighted_balancer(
            work.A, work.B, work.C, work.D, work.dt is not None, _parts(wi), _parts(wo),
            method, input_schur=schurs[0], output_schur=schurs[1], solver=solver,
        )
    info["time_gramians"] = time.perf_counter() - t0
    _route_info(bal, info)
    values = np.asarray(bal.hsv())
    nmin = info["minimal_order"] = bal.minimal_order()
    if method != "enns":
        info["rhs_min_eig"] = {"controllability": ratios[0], "observability": ratios[1]}
    factor = 1.0
    if method == "wsl":
        factor = _wsl_factor(wi, wo, k, lo, info)
    r = select_order(
        values, order, tol,
        lambda v, r: (factor if factor is not None else 1.0) * tail_bound(v, r),
        max_order=nmin, info=info,
    )
    t0 = time.perf_counter()
    parts = bal.truncate(r, "sqrt")
    info["time_projection"] = time.perf_counter() - t0
    t, ti = _unscaled(parts[4], parts[5], scaling)
    info["cond_T"] = _condition(t)
    info["equilibrated"] = scaling is not None
    red = StateSpace(parts[0], parts[1], parts[2], parts[3], dt=s.dt)
    info["stable"] = bool(red.n == 0 or red.is_stable())
    bound = None
    if method == "wsl" and factor is not None:
        bound = factor * tail_bound(values, r)
    return Reduction(sys=red, order=r, method=name, hsv=values, error_bound=bound,
                     T=t, Ti=ti, info=info)


def _wsl_factor(wi, wo, k, lo_mat, info) -> Optional[float]:
    """``‖W_o L‖∞ ‖K W_i‖∞`` of the WSL bound (None when K or L does not exist)."""
    if k is None or lo_mat is None:
        info.setdefault("warnings", []).append(
            "wsl: B is not in the range of B̃ (or C not in that of C̃ᵀ); no error bound"
        )
        return None
    if wi is None:
        ki = float(np.linalg.norm(k, 2)) if k.size else 0.0
    else:
        ki = hinf_norm(StateSpace(wi.A, wi.B, k @ wi.C, k @ wi.D, dt=wi.dt))[0]
    if wo is None:
        lo = float(np.linalg.norm(lo_mat, 2)) if lo_mat.size else 0.0
    else:
        lo = hinf_norm(StateSpace(wo.A, wo.B @ lo_mat, wo.C, wo.D @ lo_mat, dt=wo.dt))[0]
    info["wsl_factors"] = {"output": lo, "input": ki}
    return lo * ki


def _unstable(s, order, tol, wi, wo, method, name, equilibrate, schurs, solver,
              given=None) -> Reduction:
    work, scaling = _equilibrated(s, equilibrate)
    if scaling is not None:
        given = _mapped(given, np.diag(scaling), np.diag(1.0 / scaling))
    dec = additive_decomposition(work)
    gs, gu = dec.stable, dec.unstable
    n_u, k = gu.n, gs.n
    if order is not None and order < n_u:
        raise ValueError(
            f"order {order} is below the number of unstable poles ({n_u}), which are kept "
            f"exactly: use order >= {n_u}"
        )
    info = dict(dec.info)
    info["unstable_poles"] = gu.poles()
    if k == 0:
        return Reduction(sys=s, order=s.n, method=name, hsv=np.zeros(0),
                         error_bound=0.0 if method == "wsl" else None,
                         T=np.eye(s.n), Ti=np.eye(s.n), info={**info, "stable": False})
    if given is not None:  # the stable part's states are the leading rows of Ti x̃
        given = _mapped(given, dec.T[:, :k], dec.Ti[:k])
    red = _stable(gs, None if order is None else order - n_u, tol, wi, wo, method, name, False,
                  schurs, solver, given)
    for key, value in red.info.items():
        info[key] = info.get("warnings", []) + list(value) if key == "warnings" else value
    info["n_unstable"] = n_u
    info["stable_order"] = red.order
    r = red.order + n_u
    a = np.zeros((r, r))
    a[: red.order, : red.order] = red.sys.A
    a[red.order:, red.order:] = gu.A
    b = np.vstack([red.sys.B, gu.B])
    c = np.hstack([red.sys.C, gu.C])
    t = np.hstack([dec.T[:, :k] @ red.T, dec.T[:, k:]])
    ti = np.vstack([red.Ti @ dec.Ti[:k], dec.Ti[k:]])
    t, ti = _unscaled(t, ti, scaling)
    info["cond_T"] = _condition(t)
    info["stable"] = False
    return Reduction(sys=StateSpace(a, b, c, red.sys.D, dt=s.dt), order=r, method=name,
                     hsv=red.hsv, error_bound=red.error_bound, T=t, Ti=ti, info=info)
