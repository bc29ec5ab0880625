"""Optimal Hankel-norm approximation (Glover 1984) with Glover's D term.

The all-pass dilation of a balanced realization, its stable part, and the
constant term that makes the H∞ bound hold are computed in the Rust core
(``hankel.rs``); this module selects the order and packages the result. The
Gramian factors come from the route of the balanced-truncation family
(``solver=``, :func:`gramian.hsv`): on the sign / Smith routes they have rank
``k ≪ n``, so the balanced minimal realization the all-pass step works on has
at most ``k`` states.
"""

from __future__ import annotations

import time

import numpy as np

from .reduction import (
    _SOLVER_DOC,
    Reduction,
    _balanced_setup,
    _diagnostics,
    _reduced_system,
    same_value,
)

__all__ = ["hankel_norm_approximation", "distinct_tail_bound"]


def distinct_tail_bound(values: np.ndarray, r: int, minimal_order: int | None = None) -> float:
    """Glover's H∞ bound at order r: ``Σ`` of the distinct ``σ_{r+1}, …``.

    Values within the repeated-value tolerance of the first of a run count once.
    Values beyond `minimal_order` (numerically zero, removed by truncating to a
    minimal realization first) enter with balanced truncation's factor 2.
    """
    nmin = len(values) if minimal_order is None else minimal_order
    total, head = 0.0, None
    for x in values[r:nmin]:
        if head is None or not same_value(head, x):
            head = x
            total += x
    return float(total + 2.0 * np.sum(values[nmin:]))


def hankel_norm_approximation(sys, order=None, *, tol=None, equilibrate=True,
                              solver="auto") -> Reduction:
    """Glover's optimal Hankel-norm approximation of a stable system.

    The stable part ``Ĝ₊`` of the all-pass dilation of the balanced realization
    has the smallest possible Hankel-norm error, ``‖G − Ĝ₊‖_H = σ_{r+1}``. Its
    constant term is Glover's: ``D − σ_{r+1} U + D₀``, where ``D₀`` comes from
    repeated zeroth-order steps on the antistable part, so that
    ``‖G − G_r‖∞ ≤ Σ`` of the distinct values ``σ_{r+1}, σ_{r+2}, …`` (each repeated
    value counted once). Continuous and discrete time (discrete systems go
    through the bilinear map ``z = (1 + s)/(1 − s)``, which keeps the Hankel
    singular values and the ∞-norm).

    Parameters
    ----------
    sys : system
        Asymptotically stable, continuous or discrete time.
    order : int, optional
        Number of states to keep (must not split a repeated Hankel singular value).
    tol : float, optional, keyword-only
        Keep the fewest states whose bound (distinct tail sum, plus
        ``info['compression_bound']`` on the sign and Smith routes) is ≤ `tol`.
    equilibrate : bool, keyword-only
        Equilibrate the state first (default True): a diagonal power-of-2
        similarity (:func:`gramian.systems.equilibrate`), which changes neither
        the Hankel singular values nor the result's transfer function but keeps
        badly scaled coordinates from spoiling the Gramians. False works on the
        coordinates as given.
    {solver}
        The all-pass construction runs on the balanced realization of the
        numerically minimal part, whose order on the sign and Smith routes is
        at most the factors' rank (typically ``≪ n``).

    Returns
    -------
    Reduction
        ``hsv`` the Hankel singular values (full length; on the sign and Smith
        routes the values beyond the factor rank are reported as 0.0, each
        below ``info['hsv_floor']``), ``error_bound`` the distinct tail sum plus
        ``info['compression_bound']`` (``2 · (number of values reported as 0) ·
        info['hsv_floor']``, 0 on the Schur path: what the values the factor
        compression removed may add, as in :func:`gramian.balanced_truncation`);
        no projection (``T``, ``Ti`` are None). ``info`` holds
        ``hankel_error`` (σ_{r+1}, the Hankel norm of ``G − G_r``),
        ``multiplicity`` (of σ_{r+1}), ``d_term`` (Glover's D₀),
        ``antistable_hsv`` (Hankel singular values of the discarded antistable
        part F(−s), each at most the matching σ_{r+m+i}), ``constructive_bound``
        (``σ_{r+1} + Σ`` distinct ``antistable_hsv`` ``+ info['compression_bound']``:
        the bound the construction itself proves, usually sharper than
        `error_bound`), ``decoupling_cond``, ``hinf_error`` (``‖G_min − G_r‖∞``
        of the balanced minimal realization ``G_min`` the construction starts
        from, by the core's Hamiltonian H∞ norm), ``gramian_residuals``,
        ``gramian_method``, ``gramian_fallback``, ``hsv_floor``,
        ``compression_bound`` (and ``sign_iterations`` / ``sign_residuals`` or
        ``smith_iterations`` / ``smith_residuals`` where that iteration ran), as
        in :func:`gramian.balanced_truncation`, and timings.

    Raises
    ------
    UnstableSystemError
        The system is not asymptotically stable (use ``unstable_bt(...,
        method='hna')`` to keep the unstable part).
    ValueError
        Bad `order`/`tol`/`solver`, or an order that splits a repeated value.
    numpy.linalg.LinAlgError
        A numerical breakdown of the all-pass step (Hankel singular values next
        to the cut too close to be separated), or ``solver='sign'`` and the
        level-3 iteration is not certified
        (:class:`~gramian.exceptions.ConvergenceError`,
        :class:`~gramian.exceptions.SingularEquationError`; see `solver`).
    """
    s, bal, values, r, info, _ = _balanced_setup(
        sys, "hankel_norm_approximation", order, tol, bound=distinct_tail_bound,
        equilibrate=equilibrate, solver=solver,
    )
    t0 = time.perf_counter()
    parts, sigma, mult, d0, anti_hsv, cond, hinf_error = bal.hankel_norm(r)
    info["time_approximation"] = time.perf_counter() - t0
    _diagnostics(bal, info)
    info.update(
        hankel_error=sigma,
        multiplicity=mult,
        d_term=d0,
        antistable_hsv=np.asarray(anti_hsv),
        constructive_bound=sigma + distinct_tail_bound(np.asarray(anti_hsv), 0)
        + info["compression_bound"],
        decoupling_cond=cond,
        hinf_error=hinf_error,
    )
    return Reduction(
        sys=_reduced_system(parts, s),
        order=parts[0].shape[0],
        method="hankel_norm_approximation",
        hsv=values,
        error_bound=distinct_tail_bound(values, r, info["minimal_order"])
        + info["compression_bound"],
        info=info,
    )


hankel_norm_approximation.__doc__ = hankel_norm_approximation.__doc__.replace(
    "{solver}", _SOLVER_DOC
)
