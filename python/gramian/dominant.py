"""Dominant-pole truncation in the Schur basis with pole retention (paper 003).

Vũ Ngọc Kiên, after Minh & Takaba (2011), Algorithms 2.3.1–2.3.2: the real
Schur form ``A = U Δ Uᵀ``, the observability Gramian in that basis
(``Δᵀ Q + Q Δ + (CU)ᵀ(CU) = 0``), its Cholesky factor ``Q = Rᵀ R`` and the
transformation ``T = U R⁻¹``; in the new coordinates the observability Gramian
is ``I``. The most dominant pole or 2×2 block is then moved to the top by Schur
reordering, the rest is re-evaluated, and so on; the reduced model is the
leading block. All of it runs in the Rust core (``mor/dominant.rs``).
"""

from __future__ import annotations

import time

import numpy as np

from . import _core
from .reduction import Reduction, check_order_or_tol
from .systems import StateSpace, as_statespace

__all__ = ["dominant_pole_truncation"]


def dominant_pole_truncation(sys, order) -> Reduction:
    """Reduce a stable system keeping its most dominant poles exactly (paper 003).

    Algorithm 2.3.1 of the paper brings ``(A, B, C)`` to
    ``(Ã, B̃, C̃) = (T⁻¹AT, T⁻¹B, CT)`` with ``T = U R⁻¹`` (``U`` the real Schur
    vectors of ``A``, ``Rᵀ R`` the observability Gramian in the Schur basis):
    ``Ã`` is quasi-upper-triangular and ``Ãᵀ + Ã + C̃ᵀC̃ = 0``. Algorithm 2.3.2
    then repeats: for every diagonal block ``i`` (a real pole or a complex
    pair) of the part not yet chosen, the dominance measure

    ``R_i = ‖C̃_i B̃_i‖₂ / |Re λ_i|``

    (``C̃_i`` the block's p×1 or p×2 columns of ``C̃``, ``B̃_i`` its 1×m or 2×m
    rows of ``B̃``, in the current coordinates); the block with the largest
    ``R_i`` is moved to the top of that part by orthogonal Bai–Demmel swaps
    (which keep the observability Gramian ``I``), and the measures of the rest
    are evaluated again in the swapped coordinates (the paper's steps 5–6).
    Complex pairs stay whole: when one state is left and the most dominant block
    is a pair, the most dominant real pole is taken instead. The reduced model
    is the leading ``order × order`` part, so its poles are poles of ``sys``
    (moved only by orthogonal swaps: equal to rounding). Because the measures
    are taken at the blocks' current positions, as in the paper, the choice
    among nearly equally dominant poles can depend on the order in which the
    Schur form lists the poles not yet chosen.

    Error bound (the paper's eq. (6), whose sum runs over the *discarded*
    poles): removing the trailing block ``i`` of the final coordinates changes
    the transfer function by exactly ``‖C̃_i (sI − M_i)⁻¹ B̃_i‖∞`` (``M_i`` the
    block), which for a real pole is ``R_i``; summing over the discarded blocks
    bounds ``‖G − G_r‖∞``. For a discarded complex pair ``R_i`` equals that term
    only when ``M_i`` is normal and can be several times smaller otherwise, so
    the bound (6) applies when every discarded pole is real; then
    ``error_bound`` is ``Σ R_i``, otherwise the sum of the exact terms.

    Parameters
    ----------
    sys : system
        Asymptotically stable, continuous time (anything :func:`as_statespace`
        accepts), observable (the transformation needs ``R⁻¹``).
    order : int
        Number of states to keep, ``0 ≤ order ≤ n``.

    Returns
    -------
    Reduction
        ``method='dominant_pole_truncation'``, ``T``/``Ti`` the projections
        (``sys.A == Ti @ A @ T``), ``error_bound`` as above. ``info``:
        ``dominance`` (the measures ``R_i`` of the chosen blocks when chosen, in
        the order chosen), ``block_sizes`` (1 or 2 for each of them),
        ``discarded_dominance`` (the ``R_i`` of the discarded blocks in the final
        coordinates), ``paper_bound`` (their sum, eq. (6)),
        ``discarded_exact`` and ``exact_bound`` (the exact removal terms and
        their sum), ``bound_applies`` (True when every discarded pole is real),
        ``kept_poles``, ``cond_factor`` (``max|R_ii| / min|R_ii|``, a lower
        bound on the condition of ``T``) and ``time``.

    Raises
    ------
    UnstableSystemError
        If ``A`` has an eigenvalue with ``Re λ ≥ 0`` (use
        :func:`~gramian.unstable_bt` or :func:`~gramian.shifted_bt`).
    ValueError
        For a discrete-time system; an invalid `order`; an order that would
        split a complex pair when no real pole is left to fill the last state
        (then ``order − 1`` or ``order + 1`` works).
    SingularEquationError
        If the observability Gramian is singular to working precision
        (unobservable modes): reduce to a minimal realization first.

    Notes
    -----
    Discrete time is refused: the argument behind the measure uses
    ``Ãᵀ + Ã = −C̃ᵀC̃``, which makes ``‖C̃_i‖² = 2|Re λ_i|`` and the measure the
    exact cost of removing the pole. In the discrete analogue
    ``ÃᵀÃ − I = −C̃ᵀC̃`` the column norms ``‖C̃_i‖`` also depend on the entries
    above the diagonal, and ``|Re λ|`` would have to become ``1 − |λ|``; the
    paper does not treat it. Use :func:`~gramian.balanced_truncation`, or map
    the system to continuous time by a bilinear transformation first.

    Examples
    --------
    >>> import numpy as np, gramian
    >>> sys = gramian.StateSpace(np.diag([-1.0, -2.0, -50.0]), np.ones((3, 1)),
    ...                          np.array([[1.0, 1.0, 1.0]]))
    >>> red = gramian.dominant_pole_truncation(sys, 2)
    >>> np.sort(red.sys.poles().real)
    array([-2., -1.])
    """
    s = as_statespace(sys)
    if s.dt is not None:
        raise ValueError(
            "dominant_pole_truncation is for continuous-time systems (paper 003's "
            "measure ‖C_i B_i‖/|Re λ_i| has no discrete counterpart there); use "
            "balanced_truncation or a bilinear transformation to continuous time"
        )
    r = check_order_or_tol(order, None, s.n)
    t0 = time.perf_counter()
    (a, b, c), (v, w), dom, sizes, disc, exact, cond = _core.dominant_pole_truncation(
        s.A, s.B, s.C, r
    )
    elapsed = time.perf_counter() - t0
    disc = np.asarray(disc, dtype=float)
    exact = np.asarray(exact, dtype=float)
    applies = bool(np.array_equal(disc, exact))
    paper_bound = float(disc.sum())
    exact_bound = float(exact.sum())
    reduced = StateSpace(a, b, c, s.D.copy())
    info = {
        "dominance": np.asarray(dom, dtype=float),
        "block_sizes": list(sizes),
        "discarded_dominance": disc,
        "paper_bound": paper_bound,
        "discarded_exact": exact,
        "exact_bound": exact_bound,
        "bound_applies": applies,
        "kept_poles": reduced.poles(),
        "cond_factor": float(cond),
        "time": elapsed,
    }
    return Reduction(
        sys=reduced,
        order=r,
        method="dominant_pole_truncation",
        error_bound=paper_bound if applies else exact_bound,
        T=v,
        Ti=w,
        info=info,
    )
