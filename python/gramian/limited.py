"""Frequency- and time-limited balanced truncation (Gawronski–Juang).

Reached through :func:`gramian.balanced_truncation` with ``frequency_band=`` or
``time_interval=``; the Gramians, the matrix functions (Schur–Parlett logarithm,
Padé exponential on the real Schur form) and the balancing are computed in the
Rust core (``mor/limited.rs``, ``linalg/matfun.rs``).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from . import _core
from ._validation import nonnegative_interval
from .exceptions import UnstableSystemError
from .systems import StateSpace

#: Frequency-grid points of ``info['band_error']`` (plus the in-band imaginary
#: parts of the reduced poles, where the error peaks of lightly damped models sit).
BAND_GRID = 400

#: Time-grid points of ``info['interval_error']``.
INTERVAL_GRID = 400


def limited_bt(s: StateSpace, work: StateSpace, order, tol, method: str, frequency_band,
               time_interval, scaling, unscaled, condition, make_reduction):
    """The body of ``balanced_truncation(..., frequency_band= | time_interval=)``.

    `work` is the (equilibrated) system the kernels see, `scaling` its diagonal
    scaling; `unscaled`, `condition` and `make_reduction` are the callers'
    helpers (so that the projection conventions stay those of plain BT).
    """
    if frequency_band is not None and time_interval is not None:
        raise ValueError("give frequency_band or time_interval, not both")
    if tol is not None:
        raise ValueError(
            "tol is not available with frequency_band / time_interval (the limited Gramians "
            "give no error bound); pass order"
        )
    if order is None:
        raise ValueError("pass order (the number of states to keep)")
    if s.dt is not None:
        raise ValueError(
            "frequency_band / time_interval are implemented for continuous-time systems only "
            "(the discrete-time limited Gramians are not)"
        )
    kind, (lo, hi) = (("frequency", nonnegative_interval(frequency_band, "frequency_band"))
                      if frequency_band is not None
                      else ("time", nonnegative_interval(time_interval, "time_interval")))
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)):
        raise ValueError(f"order must be an integer, got {order!r}")
    if not 0 <= order <= s.n:
        raise ValueError(f"order must be between 0 and n = {s.n}, got {order}")
    info: dict[str, Any] = {"limited_gramians": kind}
    t0 = time.perf_counter()
    try:
        bal, (neg_c, neg_o) = _core.limited_balancer(work.A, work.B, work.C, work.D, kind, lo, hi)
    except UnstableSystemError as exc:
        raise UnstableSystemError(
            f"balanced_truncation with {kind}-limited Gramians needs an asymptotically stable "
            f"system: {exc}. For unstable or marginally stable systems use unstable_bt (keeps "
            "the unstable part), shifted_bt (frequency shift) or lqg_bt (LQG balancing)."
        ) from None
    info["time_gramians"] = time.perf_counter() - t0
    values = np.asarray(bal.hsv())
    info["minimal_order"] = nmin = bal.minimal_order()
    info["negative_part"] = {
        "controllability": {"ratio": neg_c[0], "dropped": neg_c[1]},
        "observability": {"ratio": neg_o[0], "dropped": neg_o[1]},
    }
    if order > nmin:
        raise ValueError(
            f"order {order} exceeds the numerical rank {nmin} of the {kind}-limited Gramians' "
            "product (the remaining limited singular values are numerically zero)"
        )
    t1 = time.perf_counter()
    parts = bal.truncate(int(order), method)
    info["time_projection"] = time.perf_counter() - t1
    t, ti = unscaled(parts[4], parts[5], scaling)
    if t is not None:
        info["cond_T"] = condition(t)
    red = StateSpace(parts[0], parts[1], parts[2], parts[3])
    info["equilibrated"] = scaling is not None
    info["stable"] = red.is_stable()
    t2 = time.perf_counter()
    if kind == "frequency":
        info["band_error"], info["band_grid"] = band_error(s, red, lo, hi)
    else:
        info["interval_error"], info["interval_grid"] = interval_error(s, red, lo, hi)
    info["time_error"] = time.perf_counter() - t2
    name = f"balanced_truncation/{method}/{kind}-limited"
    return make_reduction(red, int(order), name, values, t, ti, info)


def _sigma_max(g: np.ndarray) -> np.ndarray:
    """Largest singular value of each ``p × m`` slice of ``g`` (k, p, m)."""
    if g.shape[1] == 1 or g.shape[2] == 1:
        return np.sqrt(np.sum(np.abs(g) ** 2, axis=(1, 2)))
    return np.linalg.svd(g, compute_uv=False)[:, 0]


def band_error(full: StateSpace, red: StateSpace, lo: float, hi: float) -> tuple[float, int]:
    """``max σ_max(G(iω) − G_r(iω))`` over a grid of the band ``[lo, hi]``.

    The grid: :data:`BAND_GRID` points, half linearly and half logarithmically
    spaced over ``[lo, hi']`` (``hi' = hi``, or ``10 ‖A‖₁`` beyond which
    ``G − G_r → D − D_r = 0`` for an infinite band), plus the imaginary parts
    of the reduced poles that lie in the band. Returns the maximum and the
    number of points.
    """
    top = hi if math.isfinite(hi) else 10.0 * max(1.0, float(np.linalg.norm(full.A, 1)))
    lin = np.linspace(lo, top, BAND_GRID // 2)
    log = np.geomspace(max(lo, top * 1e-6), top, BAND_GRID - BAND_GRID // 2)
    extra = np.abs(red.poles().imag) if red.n else np.zeros(0)
    w = np.unique(np.concatenate([lin, log, extra[(extra >= lo) & (extra <= top)]]))
    err = _sigma_max(full.freqresp(w) - red.freqresp(w))
    return float(np.max(err)), int(w.size)


def interval_error(full: StateSpace, red: StateSpace, lo: float, hi: float) -> tuple[float, int]:
    """``max σ_max(C e^{At} B − C_r e^{A_r t} B_r)`` (the impulse-response error,
    the feedthrough terms being equal) over :data:`INTERVAL_GRID` equally spaced
    times in ``[lo, hi']``; ``hi' = hi``, or for an infinite interval the time
    ``lo + 30 / |Re λ|_min`` by which the slowest pole has decayed by ``e⁻³⁰``.
    The responses are propagated by ``e^{A h}`` (scipy ``expm``) from the start
    ``e^{A lo} B``. Returns the maximum and the number of points.
    """
    from scipy.linalg import expm

    if math.isfinite(hi):
        top = hi
    else:
        slow = float(np.min(-full.poles().real)) if full.n else 1.0
        top = lo + 30.0 / max(slow, 1e-300)
    times = np.linspace(lo, top, INTERVAL_GRID)
    h = times[1] - times[0]

    def responses(sys: StateSpace) -> np.ndarray:
        if sys.n == 0:
            return np.zeros((times.size, sys.p, sys.m))
        x = expm(sys.A * lo) @ sys.B
        step = expm(sys.A * h)
        out = np.empty((times.size, sys.p, sys.m))
        for k in range(times.size):
            out[k] = sys.C @ x
            x = step @ x
        return out

    err = _sigma_max(responses(full) - responses(red))
    return float(np.max(err)), int(times.size)
