"""Balanced truncation of marginally stable systems by a frequency shift.

Yang, Xu & Chen (paper 000, §3, Theorem 2 and its algorithm): for a minimal,
marginally stable ``H(s) = C (sI − A)⁻¹ B + D`` the shifted system
``Ĥ(s) = H(s + a) = C (sI − (A − aI))⁻¹ B + D`` is asymptotically stable for
every ``a > max Re λ(A)`` and has the same controllable and observable
structure. ``Ĥ`` is balanced and truncated to ``Ĥ_r = (A_r, B_r, C_r, D)`` and
shifted back: ``H_r(s) = Ĥ_r(s − a) = (A_r + aI, B_r, C_r, D)``.
"""

from __future__ import annotations

import warnings

import numpy as np

from .exceptions import UnstableSystemError
from .reduction import Reduction, balanced_truncation
from .systems import StateSpace, as_statespace
from .unstable import DEFAULT_MARGIN, stability_scale

__all__ = ["shifted_bt", "default_shift"]

#: The default shift is this fraction of the smallest nonzero pole modulus.
SHIFT_FRACTION = 0.01
#: With the default shift, the distance a − max(0, max Re λ) is enlarged up to this
#: many times while the shifted system is judged unstable (see :func:`shifted_bt`).
SHIFT_RETRIES = 6

_DISCRETE = (
    "shifted_bt is for continuous-time systems (paper 000 covers only those); "
    "use unstable_bt in discrete time"
)


def default_shift(sys) -> float:
    """The shift ``a`` that :func:`shifted_bt` uses when ``shift=None``.

    ``a = max(0, max Re λ) + 0.01·ω₀`` where ω₀ is the smallest modulus among the
    poles that are not (numerically) zero, ``|λ| > δ·ν`` with δ = 1e-7 and ν =
    :func:`gramian.unstable.stability_scale` of A — for a flexible structure the
    slowest vibration mode. The paper only asks for some ``a = ε > 0``
    (Theorem 2) and wants the imaginary-axis poles to stay the dominant poles of
    the shifted system (Remark 3); this rule moves them into the left half plane
    with a damping ratio of at most 1 %, small against the modal spacing, while
    keeping the shifted Gramians finite. (The paper's Example 1 used a = 0.2,
    i.e. 1.3 % of its slowest mode, 15.42 rad/s; see ``tests/test_shifted.py``.)
    When every pole is zero, ``ω₀ = ν`` (or 1 for ``A = 0``).
    """
    s = as_statespace(sys)
    if s.dt is not None:
        raise ValueError(_DISCRETE)
    return _shift_from(s.poles(), stability_scale(s.A))


def _shift_from(poles: np.ndarray, scale: float) -> float:
    """:func:`default_shift` from the poles and the stability scale ν of A."""
    if poles.size == 0:
        return 0.0
    nonzero = np.abs(poles)[np.abs(poles) > DEFAULT_MARGIN * scale]
    omega0 = nonzero.min() if nonzero.size else (scale if scale > 0 else 1.0)
    return float(max(0.0, poles.real.max()) + SHIFT_FRACTION * omega0)


def _shifted_reduction(s, order, tol, equilibrate, a, retry, max_re):
    """Balanced truncation of ``H(s + a)``. With ``retry`` (the default shift), while
    the shifted system is judged unstable or its reduced model is not stable (the
    computed poles are too uncertain for ``a``), the distance ``d = a − base``,
    ``base = max(0, max Re λ)``, becomes ``max(2d, base)``: a failure means the
    poles are uncertain on the scale of ``max Re λ`` itself. Returns
    ``(reduction, a)``."""
    base = max(0.0, max_re) if np.isfinite(max_re) else 0.0
    for attempt in range(SHIFT_RETRIES + 1):
        last = not retry or attempt == SHIFT_RETRIES
        shifted = StateSpace(s.A - a * np.eye(s.n), s.B, s.C, s.D)
        try:
            red = balanced_truncation(shifted, order, tol=tol, method="sqrt", equilibrate=equilibrate)
        except UnstableSystemError:
            if last or not a > base:
                raise
        else:
            if last or red.order == 0 or red.sys.poles().real.max() < 0:
                return red, a
        a = base + max(2.0 * (a - base), base)
    raise AssertionError("unreachable: the last attempt returns or raises")  # pragma: no cover


def shifted_bt(sys, order=None, *, shift=None, tol=None, equilibrate=True) -> Reduction:
    """Balanced truncation of ``H(s + a)``, mapped back to ``H_r(s − a)`` (paper 000).

    Parameters
    ----------
    sys : system
        Continuous-time system, typically marginally stable (poles on the
        imaginary axis, e.g. rigid-body and undamped flexible modes).
    order : int, optional
        Number of states to keep.
    shift : float, optional, keyword-only
        The shift ``a``; must satisfy ``a > max Re λ(A)`` (so that ``A − aI`` is
        stable). Default :func:`default_shift`, enlarged when the computed poles are
        too uncertain for it: the poles of a defective A (an integrator chain, a
        Jordan block) are computed only to about ``(ε ν)^(1/k)`` for a k-fold
        eigenvalue (0.18 for a 21-state chain), so the shifted system's computed
        poles can cross the axis although ``a`` exceeds every computed pole of A.
        Then (and when the reduced shifted model has a pole with Re ≥ 0) the
        distance ``d = a − max(0, max Re λ)`` becomes ``max(2d, max(0, max Re λ))``,
        up to ``SHIFT_RETRIES`` times; ``info['shift']`` is the shift used.
    tol : float, optional, keyword-only
        Keep the fewest states whose bound ``2 Σ tail`` of the *shifted* pair is
        ≤ `tol`.
    equilibrate : bool, keyword-only
        Equilibrate the state of the shifted system first (default True; see
        :func:`gramian.balanced_truncation`, ``D`` is folded into ``T``/``Ti``).

    Returns
    -------
    Reduction
        ``sys = (A_r + aI, B_r, C_r, D)``; ``hsv`` are the Hankel singular values
        of the shifted system; ``error_bound`` is None (no bound holds on the
        imaginary axis); ``T``/``Ti`` as in balanced truncation
        (``sys.A == Ti @ A @ T`` since ``Ti @ T = I``). ``info``: ``shift``,
        ``shifted_error_bound`` (``2 Σ tail``, a bound of ``|H − H_r|`` on the line
        ``Re s = a``), ``theorem2`` (its hypotheses: ``marginally_stable``,
        ``minimal``, ``shifted_stable``) and ``warnings``.

    Raises
    ------
    ValueError
        Discrete-time input (the paper covers continuous time only), a shift
        with ``a ≤ max Re λ(A)``, bad order/tol.

    Warns
    -----
    RuntimeWarning
        For a system with poles in the open right half plane: Theorem 2 covers
        marginally stable systems only, and the reduced model's unstable poles
        are approximations (:func:`gramian.unstable_bt` keeps them exactly).
    """
    s = as_statespace(sys)
    if s.dt is not None:
        raise ValueError(_DISCRETE)
    poles = s.poles()
    scale = stability_scale(s.A)
    boundary = DEFAULT_MARGIN * scale  # |Re λ| below this: on the axis
    max_re = float(poles.real.max()) if poles.size else -np.inf
    if shift is None:
        a = _shift_from(poles, scale)
    else:
        if isinstance(shift, bool) or not isinstance(shift, (int, float, np.integer, np.floating)) \
                or not np.isfinite(shift):
            raise ValueError(f"shift must be a finite real number, got {shift!r}")
        a = float(shift)
        if poles.size and a <= max_re:
            raise ValueError(
                f"shift a = {a:g} must exceed max Re λ(A) = {max_re:g} so that H(s + a) is stable "
                "(Theorem 2 of the paper); use shift=None for the default"
            )
    info_warnings: list[str] = []
    unstable = poles.size > 0 and max_re > boundary
    marginal = poles.size > 0 and not unstable and max_re >= -boundary
    if unstable:
        msg = (
            f"the system has poles in the open right half plane (max Re λ = {max_re:g}); "
            "Theorem 2 of the shifted-BT paper covers marginally stable systems and the "
            "reduced model's unstable poles are only approximations; unstable_bt keeps "
            "them exactly"
        )
        info_warnings.append(msg)
        warnings.warn(msg, RuntimeWarning, stacklevel=2)
    red, a = _shifted_reduction(s, order, tol, equilibrate, a, shift is None, max_re)
    minimal = red.info["minimal_order"] == s.n
    if not minimal:
        info_warnings.append(
            f"the realization is not minimal (shifted Hankel singular values give order "
            f"{red.info['minimal_order']} < {s.n}); Theorem 2 assumes a minimal realization, "
            "the reduction works on its minimal part"
        )
    info = dict(red.info)
    info["warnings"] = list(red.info.get("warnings", [])) + info_warnings
    info["shift"] = a
    info["shifted_error_bound"] = red.error_bound
    info["theorem2"] = {
        "marginally_stable": bool(marginal),
        "minimal": bool(minimal),
        "shifted_stable": True,
        "max_real_pole": max_re,
    }
    r = red.order
    return Reduction(
        sys=StateSpace(red.sys.A + a * np.eye(r), red.sys.B, red.sys.C, red.sys.D),
        order=r,
        method="shifted_bt",
        hsv=red.hsv,
        error_bound=None,
        T=red.T,
        Ti=red.Ti,
        info=info,
    )
