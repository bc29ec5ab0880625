"""Modal truncation: keep chosen poles of ``A`` exactly (Rust core, ``mor/modal.rs``).

The real Schur form of (the diagonally equilibrated) ``A`` is reordered so that the
kept poles lead, ``T = [T11 T12; 0 T22]``, and the split is block-diagonalized with
``W = [I Y; 0 I]``, ``T11 Y − Y T22 = −T12`` (Bavely–Stewart). The reduced system
is ``(T11, (S⁻¹B)₁, (CS)₁, D)`` with ``S = D Z W``. Counterparts: MATLAB
``modalsep`` / ``balred`` (modal), MORLAB ``ml_ct_mt``, Varga's modal reduction.
"""

from __future__ import annotations

import warnings

import numpy as np

from . import _core
from ._validation import nonnegative_interval
from .exceptions import LinAlgWarning
from .reduction import Reduction
from .systems import StateSpace, as_statespace

__all__ = ["modal_truncation"]

#: Above this bound on cond₂(W) of the kept/discarded decoupling about
#: ``log10(cond)`` digits of the reduced B, C are lost: a ``LinAlgWarning``.
COND_WARN = 1e8
#: Above this ``modal_coupling`` (the largest ‖Y‖_F of the complete block
#: diagonalization, or eigenvector condition of a 2×2 block) the residues of
#: nearly coinciding poles are that many times larger than their sum (a nearly
#: defective A, e.g. a Jordan block split by rounding into λ ± 1e-7): their
#: dominance measures say nothing about their joint contribution, a ``LinAlgWarning``.
MODAL_WARN = 1e6


def _selection(select, n: int, dt):
    """``(kind, band, mask)`` for the core from the user's `select`."""
    if isinstance(select, str):
        if select not in ("dominance", "slowest"):
            raise ValueError(
                f"select must be 'dominance', 'slowest', a frequency interval (w_lo, w_hi) "
                f"or a boolean mask over sys.poles(), got {select!r}")
        return select, None, None
    arr = np.asarray(select)
    if arr.dtype == bool:
        if arr.ndim != 1 or arr.shape[0] != n:
            raise ValueError(
                f"a boolean mask for select must have one entry per pole (n = {n}, in the "
                f"order of sys.poles()), got shape {arr.shape}")
        return "mask", None, [bool(v) for v in arr]
    if arr.shape == (2,) and arr.dtype.kind in "iuf":
        lo, hi = nonnegative_interval(select, "the frequency interval (w_lo, w_hi)")
        scale = 1.0 if dt is None else float(dt)  # discrete: rad/s → rad/sample
        return "band", (lo * scale, hi * scale), None
    raise ValueError(
        f"select must be 'dominance', 'slowest', a frequency interval (w_lo, w_hi) or a "
        f"boolean mask over sys.poles(), got {select!r}")


def modal_truncation(sys, order=None, *, select="dominance", match_dc=False) -> Reduction:
    """Modal truncation: keep the selected poles of ``A`` exactly.

    Parameters
    ----------
    sys : system
        Continuous or discrete time; stability is not required.
    order : int or None
        Number of kept states. Required for ``'dominance'`` and ``'slowest'``; for an
        interval or a mask it may be None (keep what is selected) or must equal the
        number of selected states. A complex-conjugate pair is kept or discarded as a
        whole: an order that would split one is a ``ValueError``.
    select : {'dominance', 'slowest'}, (w_lo, w_hi) or array of bool, keyword-only
        ``'dominance'`` (default): the modes of largest ``‖R_i‖₂ / |Re λ_i|``, ``R_i``
        the residue of ``G`` at ``λ_i`` (``‖C v_i‖ ‖w_iᵀ B‖`` for the right/left
        eigenvectors, ``w_iᵀ v_i = 1``; a complex pair is one mode with the value of
        either member); in discrete time ``|Re λ|`` is replaced by the distance to the
        unit circle ``|1 − |λ||``. A mode on the boundary (``Re λ = 0``, ``|λ| = 1``)
        has an infinite measure and is kept first, unless its residue is zero
        (measure 0). The residues come from a complete block diagonalization of the
        Schur form; two numerically equal poles (a Jordan block) cannot be separated
        and raise ``SingularEquationError`` — use ``'slowest'`` or a mask then.
        ``'slowest'``: smallest natural frequency ``|λ|`` first (discrete time:
        ``|ln λ|/dt``, the natural frequency of ``z = e^{s·dt}``).
        ``(w_lo, w_hi)``: the modes whose natural frequency (the same quantity, rad/s)
        lies in the closed interval; ``0 <= w_lo < w_hi``, ``w_hi`` may be ``inf``.
        A boolean array of length n over the poles in the order of ``sys.poles()``
        (the core's real Schur order, a complex pair with the positive imaginary part
        first); it must select both members of a pair or neither.
    match_dc : bool, keyword-only
        Replace the discarded part ``G₂ = (A₂, B₂, C₂)`` by its steady-state value (the
        singular-perturbation residual): ``D_r = D − C₂ A₂⁻¹ B₂`` (continuous) or
        ``D − C₂ (A₂ − I)⁻¹ B₂`` (discrete), so that ``G_r(0) = G(0)`` (``G_r(1) = G(1)``).
        ``ValueError`` when a discarded pole is at 0 (at 1).

    Returns
    -------
    Reduction
        ``sys.A`` is the kept block of the reordered real Schur form (its eigenvalues
        are the kept poles), ``T``/``Ti`` with ``sys.A = Ti @ A @ T``, ``Ti @ T = I``.
        ``hsv`` and ``error_bound`` are None. ``info``: ``poles`` (all poles, order of
        ``sys.poles()``), ``kept`` (boolean mask over them), ``kept_poles``,
        ``measures`` (per pole: the dominance measure, or the natural frequency for the
        other selections), ``measure`` (its name), ``norm_y`` (‖Y‖_F of the split),
        ``decoupling_cond`` (bound on cond₂(W)), ``sylvester_rcond`` (the separation
        estimate of the split), ``modal_coupling`` (largest ‖Y‖_F of the complete block
        diagonalization; dominance only), ``warnings``.

    Warns
    -----
    LinAlgWarning
        When ``decoupling_cond`` exceeds 1e8 (kept and discarded poles close together,
        a nearly defective ``A`` split): about ``log10`` of it digits of the reduced
        ``B``, ``C`` are lost; or when ``modal_coupling`` exceeds 1e6 (``'dominance'``
        on a nearly defective ``A``: the residues of nearly coinciding poles are huge
        and nearly cancel, so their measures are not meaningful one by one).

    Raises
    ------
    ValueError
        Bad shapes, NaN/Inf, an order out of range or not matching the selection, a
        split complex pair, a bad mask, an empty or reversed interval or one with no
        pole in it, ``match_dc`` with a discarded pole at 0 (1).
    numpy.linalg.LinAlgError
        A kept and a discarded pole numerically equal (the split does not exist), or
        two equal poles for ``'dominance'``.
    """
    s = as_statespace(sys)
    n = s.n
    if order is not None:
        if isinstance(order, bool) or not isinstance(order, (int, np.integer)):
            raise ValueError(f"order must be an integer or None, got {order!r}")
        order = int(order)
        if not 0 <= order <= n:
            raise ValueError(f"order must be between 0 and {n} (the number of states), got {order}")
    if not isinstance(match_dc, (bool, np.bool_)):
        raise ValueError(f"match_dc must be True or False, got {match_dc!r}")
    kind, band, mask = _selection(select, n, s.dt)
    for name, m in (("A", s.A), ("B", s.B), ("C", s.C), ("D", s.D)):
        if not np.all(np.isfinite(m)):
            raise ValueError(f"{name} has non-finite entries (NaN or Inf)")
    (a, b, c, d), (t, ti), poles, kept, measures, (norm_y, cond, rcond, coupling) = \
        _core.modal_truncation(s.A, s.B, s.C, s.D, order, kind, band, mask, bool(match_dc),
                               s.dt is not None)
    kept = np.asarray(kept, dtype=bool)
    info = {
        "poles": poles,
        "kept": kept,
        "kept_poles": poles[kept],
        "measures": measures,
        "measure": "dominance" if kind == "dominance" else "natural_frequency",
        "select": kind,
        "match_dc": bool(match_dc),
        "norm_y": norm_y,
        "decoupling_cond": cond,
        "sylvester_rcond": rcond,
        "modal_coupling": coupling if kind == "dominance" else None,
        "warnings": [],
    }
    if cond > COND_WARN:
        info["warnings"].append(
            f"ill-conditioned modal split (cond(W) ≈ {cond:.1e}, ‖Y‖_F = {norm_y:.1e}): kept and "
            f"discarded poles are close or A is nearly defective; about {np.log10(cond):.0f} "
            "digits of the reduced B, C are lost")
    if kind == "dominance" and coupling > MODAL_WARN:
        info["warnings"].append(
            f"ill-conditioned modal decomposition (largest coupling ‖Y‖_F ≈ {coupling:.1e}): A is "
            "nearly defective, its residues are large and nearly cancel, so the dominance "
            "measures are unreliable; consider select='slowest' or a mask")
    for msg in info["warnings"]:
        warnings.warn(msg, LinAlgWarning, stacklevel=2)
    red = StateSpace(a, b, c, d, dt=s.dt)
    return Reduction(sys=red, order=a.shape[0], method=f"modal_truncation/{kind}", hsv=None,
                     error_bound=None, T=t, Ti=ti, info=info)
