"""Enns' plant order reduction for control design (thesis Tables IV.3–IV.7).

Given the plant ``G`` and the desired closed loop (``H_o = G_r K_r (I + G_r K_r)⁻¹``
for output uncertainty), find ``G_r`` of order ``r`` with a small
``E∞ = ‖(G − G_r) G_r⁻¹ H_o‖∞``: the weighting ``G_r⁻¹ H_o`` depends on the
answer, so the reduction is the fixed point ``U = f(U)`` of

1. ``U = W Λ Wᵀ``, ``W₁`` = the ``r_s`` leading eigenvectors,
   ``G_r = H W₁ (sI − W₁ᵀ F W₁)⁻¹ W₁ᵀ G + G_us`` (``{F, G, H}`` the output normal
   realization of the stable part, ``G_us`` the unstable part kept exactly);
2. ``W_i = G_r⁻¹ H_o`` (Tables IV.4/IV.5), its stable spectral factor
   ``W_i = W_i₋ 𝒜`` (Table IV.6);
3. ``f(U)`` = the controllability Gramian of ``G_s · W_i₋`` on ``G_s``'s states
   (Table III.1).

Input uncertainty is the dual (input normal realization, ``W_o = H_i G_r⁻¹``,
the observability Gramian ``Y = f(Y)``). Steps 1 and 3 are single calls into the
Rust core (``mor::plant``); step 2 uses :mod:`gramian.interconnect` and
:func:`gramian.stable_spectral_factor`.
"""

from __future__ import annotations

import numbers
import warnings

import numpy as np

from . import _core, linalg
from .interconnect import inverse, inverse_times, series, times_inverse
from .reduction import Reduction
from .spectral import stable_spectral_factor
from .systems import StateSpace, as_statespace
from .unstable import additive_decomposition
from .weighted_error import weighted_error

__all__ = ["plant_reduction", "FixedPointWarning"]

#: Periods tried by the limit-cycle detection.
MAX_PERIOD = 10


class FixedPointWarning(RuntimeWarning):
    """The fixed-point iteration neither converged nor settled into a cycle."""


def _rel(x: np.ndarray, y: np.ndarray) -> float:
    """‖x − y‖_F / max(‖x‖_F, ‖y‖_F)."""
    scale = max(np.linalg.norm(x), np.linalg.norm(y))
    return float(np.linalg.norm(x - y) / scale) if scale > 0 else 0.0


def _normal_realization(gs: StateSpace, uncertainty: str):
    """Output normal ``F + Fᵀ + HᵀH = 0`` (or input normal ``F + Fᵀ + GGᵀ = 0``), Table IV.3."""
    a, b, c = gs.A, gs.B, gs.C
    if uncertainty == "output":
        gram = linalg.solve_continuous_lyapunov(a.T, -c.T @ c)
    else:
        gram = linalg.solve_continuous_lyapunov(a, -b @ b.T)
    lam, v = np.linalg.eigh(0.5 * (gram + gram.T))
    if lam.size and lam[0] <= 1e-12 * lam[-1]:
        which = "observable" if uncertainty == "output" else "controllable"
        raise ValueError(
            f"the stable part of the plant must be minimal: it is not {which} "
            f"(Gramian eigenvalues down to {lam[0]:.2e}, largest {lam[-1]:.2e}); "
            "remove the non-minimal modes first"
        )
    power = -0.5 if uncertainty == "output" else 0.5
    t = v * lam**power
    ti = (v * lam**-power).T
    return ti @ a @ t, ti @ b, c @ t


def _equalized(sys_: StateSpace) -> StateSpace:
    """Return the same transfer function, states scaled so that ``‖B‖_F = ‖C‖_F``.

    The realizations of ``G_r⁻¹ H`` and ``H G_r⁻¹`` (Table IV.4) inherit the
    scaling of ``G_r``: the C5A wing has ``‖B‖ ~ 1e8 ‖C‖``, and for a
    non-minimum-phase ``G_r`` the reflected pole of ``H G_r⁻¹`` then appeared
    unobservable to the Riccati equation of the spectral factor (observability
    residual 1e-9), which refused it. A scalar state scaling ``x → t x`` changes
    no transfer function.
    """
    nb, nc = np.linalg.norm(sys_.B), np.linalg.norm(sys_.C)
    if sys_.n == 0 or nb == 0 or nc == 0:
        return sys_
    t = np.sqrt(nb / nc)
    return StateSpace(sys_.A, sys_.B / t, sys_.C * t, sys_.D)


class _Problem:
    """The data of Table IV.7 and one evaluation of f."""

    def __init__(self, plant: StateSpace, target: StateSpace, uncertainty: str, order: int):
        self.plant, self.target, self.uncertainty = plant, target, uncertainty
        dec = additive_decomposition(plant)
        self.unstable = dec.unstable
        self.stable_order = order - dec.unstable.n
        self.f, self.g, self.h = _normal_realization(dec.stable, uncertainty)
        self.d = plant.D

    def weighting(self, gr: StateSpace) -> StateSpace:
        """Stable spectral factor of ``G_r⁻¹ H_o`` (``H_i G_r⁻¹`` for input uncertainty)."""
        gr = _equalized(gr)
        if not np.any(gr.D):
            if self.uncertainty == "output":
                w = inverse_times(gr, self.target)
            else:
                w = times_inverse(self.target, gr)
        elif self.uncertainty == "output":
            w = series(self.target, inverse(gr))
        else:
            w = series(inverse(gr), self.target)
        side = "input" if self.uncertainty == "output" else "output"
        w_minus, _ = stable_spectral_factor(w, side=side)
        return w_minus

    def gramian(self, w_minus: StateSpace) -> np.ndarray:
        """F evaluated on a weighting: the weighted Gramian (one core call)."""
        w = (w_minus.A, w_minus.B, w_minus.C, w_minus.D)
        return _core.plant_weighted_gramian(self.f, self.g, self.h, w, self.uncertainty)

    def reduced(self, u: np.ndarray) -> tuple[StateSpace, np.ndarray]:
        """``G_r`` from ``U`` (one core call) and the eigenvalues of ``U``, descending."""
        a1, b1, c1, lam = _core.plant_project(self.f, self.g, self.h, u, self.stable_order)
        gu = self.unstable
        r1, k = a1.shape[0], gu.n
        a = np.zeros((r1 + k, r1 + k))
        a[:r1, :r1] = a1
        a[r1:, r1:] = gu.A
        return StateSpace(a, np.vstack([b1, gu.B]), np.hstack([c1, gu.C]), self.d), lam

    def e_inf(self, gr: StateSpace, w_minus: StateSpace) -> float:
        """``‖(G − G_r) W_i₋‖∞`` (output) or ``‖W_o₋ (G − G_r)‖∞`` (input)."""
        if self.uncertainty == "output":
            return weighted_error(self.plant, gr, input_weight=w_minus)[0]
        return weighted_error(self.plant, gr, output_weight=w_minus)[0]


def _cycle(history: list, tol: float) -> int | None:
    """Period p ≥ 2 of a limit cycle at the end of `history`, or None.

    The last p iterates each match the one p steps back within ``√tol``
    (relative Frobenius distance) while consecutive members stay apart by more
    than ``min(100 √tol, 1/2)``. The cap matters for loose ``tol`` (above
    2.5e-5): the relative distance never exceeds 2, so an uncapped ``100 √tol``
    would make cycles undetectable for ``tol ≥ 4e-4``.

    The period reported is the smallest divisor ``d`` of ``p`` with which the
    members already repeat within ``10 √tol``: an iteration that approaches a
    2-cycle slowly, its error alternating in sign (a multiplier near −1), matches
    with period 4 before it matches with period 2 (C5A, order 2, H_o = I/(s+1)).
    """
    ctol = np.sqrt(tol)
    spread = min(100 * ctol, 0.5)
    for p in range(2, MAX_PERIOD + 1):
        if len(history) < 2 * p:
            break
        last = history[-2 * p :]
        match = max(_rel(last[p + j], last[j]) for j in range(p))
        members = last[p:]
        apart = min(_rel(members[j], members[(j + 1) % p]) for j in range(p))
        if match <= ctol and apart > spread:
            for d in range(2, p):
                if p % d == 0 and max(_rel(members[j], members[(j + d) % p])
                                      for j in range(p)) <= 10 * ctol:
                    return d
            return p
    return None


def _check_inputs(plant, target, order, uncertainty, max_iter, tol, callback):
    if uncertainty not in ("output", "input"):
        raise ValueError(f"uncertainty must be 'output' or 'input', got {uncertainty!r}")
    g = as_statespace(plant)
    h = as_statespace(target)
    if g.dt is not None or h.dt is not None:
        raise ValueError("plant_reduction is for continuous-time plant and target (dt=None)")
    if g.m != g.p:
        raise ValueError(
            f"the plant must be square (G_r⁻¹ is needed), got {g.p} outputs and {g.m} inputs"
        )
    if np.any(h.D):
        raise ValueError("target must be strictly proper (its D must be zero)")
    if uncertainty == "output" and h.p != g.p:
        raise ValueError(
            f"target H_o must have as many outputs as the plant ({g.p}), got a {h.p}×{h.m} target"
        )
    if uncertainty == "input" and h.m != g.m:
        raise ValueError(
            f"target H_i must have as many inputs as the plant ({g.m}), got a {h.p}×{h.m} target"
        )
    if h.n and not h.is_stable():
        raise ValueError(
            f"target must be stable (a closed loop), its poles: {np.round(h.poles(), 6).tolist()}"
        )
    if isinstance(order, bool) or not isinstance(order, numbers.Integral):
        raise ValueError(f"order must be an integer, got {order!r}")
    if not 1 <= order <= g.n:
        raise ValueError(f"order must be between 1 and the plant's {g.n} states, got {order}")
    if isinstance(max_iter, bool) or not isinstance(max_iter, numbers.Integral) or max_iter < 1:
        raise ValueError(f"max_iter must be a positive integer, got {max_iter!r}")
    if not isinstance(tol, numbers.Real) or not 0 < tol < 1:
        raise ValueError(f"tol must be in (0, 1), got {tol!r}")
    if callback is not None and not callable(callback):
        raise ValueError(f"callback must be callable or None, got {callback!r}")
    return g, h


def plant_reduction(plant, target, order, *, uncertainty="output", max_iter=50, tol=1e-8,
                    callback=None) -> Reduction:
    """Plant order reduction for control design as a fixed point (Enns, Table IV.7).

    Finds a reduced plant ``G_r`` for which the frequency weighting is the one
    the reduced closed loop itself induces: with output uncertainty
    ``W_i = G_r⁻¹ H_o`` and the error ``E∞ = ‖(G − G_r) G_r⁻¹ H_o‖∞``; with
    input uncertainty ``W_o = H_i G_r⁻¹`` and ``E∞ = ‖H_i G_r⁻¹ (G − G_r)‖∞``.
    ``E∞ < 1`` guarantees that a compensator achieving ``H_o`` (``H_i``) with
    ``G_r`` also stabilizes ``G``. The stable part of the plant is reduced in its
    output (input) normal realization by successive approximation
    ``U_{k+1} = f(U_k)`` from the initial weighting ``G⁻¹ H_o`` (``H_i G⁻¹``);
    the unstable part is kept exactly.

    Parameters
    ----------
    plant : system
        Continuous-time, square ``m × m``; strictly proper with first-order
        rolloff (``CB`` invertible) or second-order rolloff (``CB = 0``, ``CAB``
        invertible; then the target needs it too), or with invertible ``D``.
        Its stable part must be minimal.
    target : system
        The desired closed loop ``H_o`` (``m × k``, ``'output'``) or ``H_i``
        (``k × m``, ``'input'``): stable and strictly proper.
    order : int
        States of the reduced plant, the kept unstable ones included.
    uncertainty : {'output', 'input'}, keyword-only
        Where the model-reduction uncertainty is represented (the two columns of
        Table IV.7).
    max_iter : int, keyword-only
        Maximum number of evaluations of ``f``.
    tol : float, keyword-only
        Converged when ``‖U_{k+1} − U_k‖_F ≤ tol ‖U_{k+1}‖_F``. A ``p``-cycle
        (``2 ≤ p ≤ 10``) is flagged when each of the last ``p`` iterates agrees
        with the one ``p`` steps earlier within ``√tol`` (relative) while
        consecutive members stay more than ``min(100 √tol, 1/2)`` apart (the
        smallest such period is reported); then the member with the smallest
        ``E∞`` is returned, as the thesis does.
        The thesis prints 3–4 digits: ``tol=1e-4`` reproduces its iteration
        count for the C5A wing (5), the default costs a few more iterations.
    callback : callable, optional, keyword-only
        ``callback(iteration, info)`` after each evaluation of ``f``; ``info``
        has ``'U'`` (the new iterate), ``'change'`` (its relative change),
        ``'reduced'`` (the ``G_r`` the step used) and ``'eigenvalues'`` (of the
        iterate the step started from, descending).

    Returns
    -------
    Reduction
        ``sys`` = ``G_r`` (stable part first, then the unstable part);
        ``hsv`` = ``√λ(U)``, the weighted Hankel singular values of the stable
        part at the returned iterate; ``error_bound``, ``T``, ``Ti`` are None.
        ``info``: ``'iterations'`` (evaluations of ``f``), ``'converged'`` (True
        when a fixed point was reached, or a limit cycle detected),
        ``'limit_cycle'`` (None or the period ``p``), ``'E_inf'``, ``'change'``
        (last relative change), ``'n_unstable'``, ``'cycle_E_inf'`` (the ``E∞``
        of each cycle member), ``'U'`` (the iterate ``G_r`` was built from),
        ``'normal_realization'`` (``(F, G, H)`` of the stable part, output or
        input normal) and ``'warnings'``.

    Raises
    ------
    ValueError
        Bad arguments, saying which: a non-square or discrete-time plant, a
        target that is not strictly proper or stable or has the wrong
        dimensions, an order outside ``[max(1, n_unstable), n]``, a plant
        without first- or second-order rolloff (``G⁻¹H`` has no realization),
        a non-minimal stable part.
    numpy.linalg.LinAlgError
        A numerical breakdown (e.g. a weighting with poles on the axis).

    Warns
    -----
    FixedPointWarning
        When the iteration neither converges nor cycles within `max_iter`
        (``info['converged']`` False; the last iterate is returned).

    Notes
    -----
    Existence and uniqueness of the fixed point are open (Enns); the thesis
    examples converge or reach a limit cycle. One iteration costs two Lyapunov
    solves of the cascade size and one Riccati solve (the spectral factor).

    References
    ----------
    D. F. Enns, "Model reduction for control system design", PhD thesis,
    Stanford University, 1984, ch. IV (Tables IV.3–IV.7) and ch. V.
    """
    g, h = _check_inputs(plant, target, order, uncertainty, max_iter, tol, callback)
    problem = _Problem(g, h, uncertainty, int(order))
    n_u = problem.unstable.n
    if problem.stable_order < 0:
        raise ValueError(
            f"order {order} is below the number of unstable poles ({n_u}), which are kept "
            f"exactly: use order >= {n_u}"
        )
    try:
        w0 = problem.weighting(g)
    except ValueError as exc:
        raise ValueError(f"the initial weighting of the plant: {exc}") from None
    u = problem.gramian(w0)
    history = [u]
    converged, period, change = False, None, np.inf
    iterations = 0
    for iterations in range(1, max_iter + 1):
        gr, lam = problem.reduced(u)
        u_next = problem.gramian(problem.weighting(gr))
        scale = np.linalg.norm(u_next)
        change = float(np.linalg.norm(u_next - u) / scale) if scale > 0 else 0.0
        history.append(u_next)
        if callback is not None:
            callback(iterations, {"U": u_next, "change": change, "reduced": gr,
                                  "eigenvalues": lam})
        u = u_next
        if change <= tol:
            converged = True
            break
        period = _cycle(history, tol)
        if period is not None:
            converged = True
            break
    info = {"iterations": iterations, "converged": converged, "limit_cycle": period,
            "change": change, "n_unstable": n_u, "warnings": [], "cycle_E_inf": None}
    candidates = history[-period:] if period else [u]
    results = []
    for cand in candidates:
        gr, lam = problem.reduced(cand)
        results.append((problem.e_inf(gr, problem.weighting(gr)), gr, lam, cand))
    if period:
        info["cycle_E_inf"] = [r[0] for r in results]
    e_inf, gr, lam, u_final = min(results, key=lambda r: r[0])
    info["E_inf"] = e_inf
    info["U"] = u_final
    info["normal_realization"] = (problem.f, problem.g, problem.h)
    if not converged:
        msg = (f"plant_reduction: the fixed-point iteration neither converged nor reached a "
               f"limit cycle in {max_iter} iterations (last relative change {change:.2e}, "
               f"tol {tol:g}); the last iterate is returned")
        info["warnings"].append(msg)
        warnings.warn(msg, FixedPointWarning, stacklevel=2)
    return Reduction(
        sys=gr, order=gr.n, method=f"plant_reduction/{uncertainty}",
        hsv=np.sqrt(np.maximum(lam, 0.0)), error_bound=None, T=None, Ti=None, info=info,
    )
