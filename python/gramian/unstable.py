"""Reduction of unstable systems by the stable/antistable decomposition (Enns).

``G = G_s + G_u``: the stable part ``G_s`` is reduced by balanced truncation
(or singular perturbation, or Hankel-norm approximation), the unstable part
``G_u`` is kept exactly, so ``G − G_r = G_s − G_sr`` and the bound of the
stable part's reduction holds for the whole error (Enns, thesis ch. III, last section).

The decomposition (Rust core, ``decompose.rs``): real Schur form of ``A`` ordered
stable-first, ``T = [T11 T12; 0 T22]``, then the block diagonalization with
``W = [I Y; 0 I]``, ``T11 Y − Y T22 = −T12`` (Bavely–Stewart).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from . import _core
from .exceptions import LinAlgError, LinAlgWarning
from .hankel import hankel_norm_approximation
from .reduction import Reduction, balanced_truncation, check_order_or_tol, singular_perturbation
from .reduction import _condition, _equilibrated, _unscaled
from .systems import StateSpace, as_statespace

__all__ = ["Decomposition", "additive_decomposition", "stability_scale", "unstable_bt"]

#: Default relative stability margin δ (1e-7 ≈ 7√ε): continuous time
#: ``Re λ < −δ·ν`` is stable, discrete time ``|λ| < 1 − δ·max(1, ν)``, with ν the
#: Frobenius norm of A after diagonal balancing (:func:`stability_scale`);
#: everything else (poles on or within rounding distance of the boundary, e.g. a
#: double integrator split by rounding) is unstable.
DEFAULT_MARGIN = _core.default_stability_margin()

#: Above this error amplification of the decoupling (``info['decoupling_amplification']``,
#: 1 + ‖Y‖‖C₁‖‖B₂‖/(‖B‖‖C‖): the ill-conditioning of W as far as it reaches B and C)
#: the parts are large and nearly cancel (about ``log10`` of it digits are lost): a
#: warning. With B and C reaching both parts it is about ‖Y‖ ≈ √cond(W), so this is
#: the former cond(W) > 1e8 rule; a coupling that B or C does not see is silent.
COND_WARN = 1e4
#: Above this condition number of W (x = T x̃ with cond(T) ≥ …) T and Ti are
#: meaningless (fewer than ~2 significant digits): LinAlgError.
COND_FAIL = 1e14


def stability_scale(a) -> float:
    """ν = ‖D⁻¹ A D‖_F for the diagonal D of Parlett–Reinsch balancing.

    The scale of the rounding errors in A's computed eigenvalues; the stability
    margin of :func:`additive_decomposition` is relative to it. Unlike ‖A‖_F it
    does not change when the states are rescaled (a companion form of the
    flexible arm has ‖A‖_F ≈ 2e14 but ν of the order of its largest pole).
    """
    return float(_core.balanced_norm(np.asarray(a, dtype=float)))


@dataclass
class Decomposition:
    """``G = G_s + G_u`` with ``Ti @ A @ T = diag(stable.A, unstable.A)``.

    Attributes
    ----------
    stable, unstable : StateSpace
        The parts; `stable` carries the feedthrough ``D``, `unstable` has ``D = 0``.
        Their ``A`` matrices are in real Schur form.
    T, Ti : ndarray
        The transformation ``x = T x̃`` and its inverse (stable states first).
    info : dict
        ``n_unstable``, ``margin`` (the relative δ), ``absolute_margin`` (δ·ν,
        or δ·max(1, ν) in discrete time), ``norm_y`` (‖Y‖_F),
        ``sylvester_rcond`` (separation of the two spectra relative to their
        scale), ``decoupling_cond`` (bound on cond₂(W)),
        ``decoupling_amplification`` (``1 + ‖Y‖_F ‖C₁‖_F ‖B₂‖_F / (‖B‖_F ‖C‖_F)`` in
        the balanced Schur basis, ``[B₁; B₂]`` and ``[C₁ C₂]`` split stable/unstable:
        how much W amplifies the rounding errors of the parts, at most about
        √cond), ``warnings``.
    """

    stable: StateSpace
    unstable: StateSpace
    T: np.ndarray
    Ti: np.ndarray
    info: dict = field(default_factory=dict)


def additive_decomposition(sys, *, margin: Optional[float] = None) -> Decomposition:
    """Stable/antistable additive decomposition ``G(s) = G_s(s) + G_u(s)``.

    Parameters
    ----------
    sys : system
        Continuous or discrete time.
    margin : float, optional, keyword-only
        Relative stability margin δ ≥ 0 (default :data:`DEFAULT_MARGIN` = 1e-7):
        a pole counts as stable when ``Re λ < −δ·ν`` (continuous) or
        ``|λ| < 1 − δ·max(1, ν)`` (discrete), ν = :func:`stability_scale` of A
        (the Frobenius norm after diagonal balancing, so a scaling of the states
        does not change the split). Poles on the imaginary axis (unit circle)
        are always unstable.

    Returns
    -------
    Decomposition

    Raises
    ------
    numpy.linalg.LinAlgError
        When a stable and an unstable pole coincide to working accuracy, or the
        decoupling is so ill-conditioned (cond(W) > 1e14) that T would be
        meaningless.

    Warns
    -----
    LinAlgWarning
        When ``decoupling_amplification`` > 1e4: about ``log10`` of it digits
        of the parts are lost to cancellation (also recorded in ``info['warnings']``).
        A large cond(W) alone does not warn: when the unstable part is barely
        reachable from B (or the stable part barely observable from C) the parts
        are accurate however large W's coupling block is.
    """
    s = as_statespace(sys)
    delta = DEFAULT_MARGIN if margin is None else margin
    if isinstance(delta, bool) or not isinstance(delta, (int, float, np.floating, np.integer)) \
            or not np.isfinite(delta) or delta < 0:
        raise ValueError(f"margin must be a finite nonnegative number, got {margin!r}")
    parts = _core.stable_antistable(s.A, s.B, s.C, s.dt is not None, float(delta))
    (a_s, b_s, c_s), (a_u, b_u, c_u), t, ti, norm_y, rcond, cond, absolute, amp = parts
    info = {
        "n_unstable": a_u.shape[0],
        "margin": float(delta),
        "absolute_margin": absolute,
        "norm_y": norm_y,
        "sylvester_rcond": rcond,
        "decoupling_cond": cond,
        "decoupling_amplification": amp,
        "warnings": [],
    }
    if cond > COND_FAIL:
        raise LinAlgError(
            f"the stable/unstable decoupling is too ill-conditioned (it amplifies the rounding "
            f"errors of the parts by {amp:.1e}; cond(W) ≈ {cond:.1e}, ‖Y‖_F = {norm_y:.1e}): "
            "stable and unstable poles are too close. Increase "
            "margin= so that the nearby stable poles count as unstable (they are then kept exactly)"
        )
    if amp > COND_WARN:
        msg = (
            f"ill-conditioned stable/unstable decoupling (it amplifies the rounding errors of "
            f"the parts by {amp:.1e}; cond(W) ≈ {cond:.1e}): about "
            f"{np.log10(amp):.0f} digits of the parts are lost; consider a larger margin="
        )
        info["warnings"].append(msg)
        warnings.warn(msg, LinAlgWarning, stacklevel=2)
    stable = StateSpace(a_s, b_s, c_s, s.D, dt=s.dt)
    unstable = StateSpace(a_u, b_u, c_u, np.zeros_like(s.D), dt=s.dt)
    return Decomposition(stable=stable, unstable=unstable, T=t, Ti=ti, info=info)


_METHODS = {
    "bt": lambda g, order, tol, eq: balanced_truncation(g, order, tol=tol, method="sqrt",
                                                        equilibrate=eq),
    "balfree": lambda g, order, tol, eq: balanced_truncation(g, order, tol=tol, method="balfree",
                                                             equilibrate=eq),
    "spa": lambda g, order, tol, eq: singular_perturbation(g, order, tol=tol, equilibrate=eq),
    "hna": lambda g, order, tol, eq: hankel_norm_approximation(g, order, tol=tol, equilibrate=eq),
}


def unstable_bt(sys, order=None, *, tol=None, method="bt", margin=None,
                equilibrate=True) -> Reduction:
    """Balanced truncation of an unstable system: reduce the stable part, keep the rest.

    ``G = G_s + G_u`` (:func:`additive_decomposition`); ``G_s`` is reduced to
    ``G_sr`` and ``G_r = G_sr + G_u``, so the poles of ``G_u`` (every pole with
    ``Re λ ≥ −δ·ν``, in particular those on the imaginary axis, or outside
    ``|λ| < 1 − δ·max(1, ν)`` in discrete time) are kept exactly and
    ``‖G − G_r‖∞ = ‖G_s − G_sr‖∞`` is bounded by the stable-part bound of
    the chosen method (``2 Σ_{k>r_s} σ_k(G_s)``, or the distinct tail sum for 'hna').

    Parameters
    ----------
    sys : system
        Continuous or discrete time.
    order : int, optional
        Number of states of the returned system, unstable ones included; at
        least the number of unstable poles.
    tol : float, optional, keyword-only
        Keep the fewest stable states whose bound ``2 Σ tail`` of the stable
        part is ≤ `tol` (plus all unstable states).
    method : {'bt', 'balfree', 'spa', 'hna'}, keyword-only
        Reduction of the stable part: square-root balanced truncation,
        balancing-free square-root truncation, singular perturbation, or
        Glover's Hankel-norm approximation (bound: the distinct tail sum).
    margin : float, optional, keyword-only
        Relative stability margin δ of :func:`additive_decomposition`.
    equilibrate : bool, keyword-only
        Equilibrate the state first (default True): a diagonal power-of-2
        similarity ``x = D x̃`` (:func:`gramian.systems.equilibrate`) before the
        decomposition and the stable part's reduction; ``D`` is folded into
        ``T``/``Ti``. False works on the coordinates as given.

    Returns
    -------
    Reduction
        States ordered stable part first. ``hsv`` and ``error_bound`` refer to
        the stable part; ``T``/``Ti`` are the overall projections
        (``sys.A == Ti @ A @ T``; None for 'spa'); ``info`` holds
        ``n_unstable``, ``unstable_poles``, the decoupling figures of
        :class:`Decomposition` and the stable-part reduction's info
        (``gramian_residuals`` of the stable part; ``cond_T`` of the overall ``T``).

    Raises
    ------
    ValueError
        Bad `order`/`tol`/`method`, or an order below the number of unstable poles.
    numpy.linalg.LinAlgError
        The decoupling is hopelessly ill-conditioned (see :func:`additive_decomposition`).

    Warns
    -----
    LinAlgWarning
        An ill-conditioned decoupling (``info['decoupling_amplification']`` > 1e4):
        stable and unstable poles are close and the parts nearly cancel.
    """
    s = as_statespace(sys)
    if method not in _METHODS:
        raise ValueError(f"method must be 'bt', 'balfree', 'spa' or 'hna', got {method!r}")
    order = check_order_or_tol(order, tol, s.n)
    work, scaling = _equilibrated(s, equilibrate)
    dec = additive_decomposition(work, margin=margin)
    gs, gu = dec.stable, dec.unstable
    n_u, k = gu.n, gs.n
    if order is not None and order < n_u:
        raise ValueError(
            f"order {order} is below the number of unstable poles ({n_u}), which unstable_bt "
            f"keeps exactly: use order >= {n_u}"
        )
    info = dict(dec.info)
    info["unstable_poles"] = gu.poles()
    name = f"unstable_bt/{method}"
    if k == 0:  # nothing stable to reduce: the system itself
        return Reduction(
            sys=s, order=s.n, method=name, hsv=np.zeros(0), error_bound=0.0,
            T=np.eye(s.n), Ti=np.eye(s.n), info=info,
        )
    try:
        # The stable part, in its (quasi-triangular) Schur coordinates, is equilibrated
        # by the method like any input (when worthwhile; the balancing counts the
        # diagonal, so it keeps the coupling of a triangular A).
        red = _METHODS[method](gs, None if order is None else order - n_u, tol, equilibrate)
    except ValueError as exc:
        raise ValueError(
            f"reducing the stable part ({k} states; {n_u} unstable states are kept on top "
            f"of its order): {exc}"
        ) from None
    for key, value in red.info.items():
        if key == "warnings":
            info["warnings"] = info["warnings"] + list(value)
        else:
            info[key] = value
    info["stable_order"] = red.order
    r = red.order + n_u
    a = np.zeros((r, r))
    a[: red.order, : red.order] = red.sys.A
    a[red.order :, red.order :] = gu.A
    b = np.vstack([red.sys.B, gu.B])
    c = np.hstack([red.sys.C, gu.C])
    t = ti = None
    if red.T is not None:
        t = np.hstack([dec.T[:, :k] @ red.T, dec.T[:, k:]])
        ti = np.vstack([red.Ti @ dec.Ti[:k], dec.Ti[k:]])
        t, ti = _unscaled(t, ti, scaling)
        info["cond_T"] = _condition(t)
    return Reduction(
        sys=StateSpace(a, b, c, red.sys.D, dt=s.dt),
        order=r,
        method=name,
        hsv=red.hsv,
        error_bound=red.error_bound,
        T=t,
        Ti=ti,
        info=info,
    )
