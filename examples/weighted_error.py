"""Where frequency-weighted BT puts its error (the effect of Enns' Figs. V.3, V.4).

``python examples/weighted_error.py [--plot FILE.png]``

The thesis reduces a 46th-order, 3×3 model of a large space structure (23 modes,
six with ζ = 0.7, the others ζ = 0.005) to order 28 by balanced truncation and
by frequency-weighted balanced truncation with W_i = W_o = W = s/(s + 2)² I₃
(Fig. V.2), and plots the singular values of the error G − G_r (Figs. V.3 and
V.4): "relatively flat for the unweighted reduced order model", "smaller near
the peak of the weighting" (ω = 2) for the weighted one, "at the expense of
larger error at higher frequencies where there is less weighting". The thesis
does not print its model or any error value, so this script builds a structure
of the same kind (``gramian.examples.flexible_structure``: 23 modes log-spaced
in [1, 100] rad/s, the same damping pattern, unit-variance random modal gains)
and prints the quantities behind those statements:

- ‖G − G_r‖∞ and ‖W (G − G_r) W‖∞ (``gramian.weighted_error``, Hamiltonian
  level sets, not a grid) for both methods;
- the largest unweighted error near the weight's peak (1 … 4 rad/s) and above
  30 rad/s, and the flatness max/median of σ_max(G − G_r) over 0.1 … 300 rad/s.

The plot shows σ_i(G − G_r) for BT (Fig. V.3) and FW-BT (Fig. V.4) with |W|
(scaled), and σ_max of the weighted error for both.
"""

from __future__ import annotations

import gramian
import numpy as np
from _script import finish, parse_args, pyplot, row, section, sigma_max
from gramian import StateSpace
from gramian.examples import flexible_structure, from_transfer_function

MODES, CHANNELS, ORDER = 23, 3, 28
PEAK_BAND, HIGH = (1.0, 4.0), 30.0


def structure() -> StateSpace:
    """23 modes in [1, 100] rad/s, every 4th of the first 24 with ζ = 0.7, the rest 0.005."""
    zeta = np.full(MODES, 0.005)
    zeta[::4] = 0.7  # six well damped modes, as in the thesis' model
    return flexible_structure(MODES, zeta, CHANNELS, CHANNELS, seed=0, gain_rolloff=0.0)


def weight() -> StateSpace:
    """W(s) = s/(s + 2)² (SISO; peak |W(2j)| = 1/4)."""
    return from_transfer_function([1.0, 0.0], [1.0, 4.0, 4.0])


def diagonal(w: StateSpace, k: int) -> StateSpace:
    """W(s)·I_k as one state-space system."""
    eye = np.eye(k)
    return StateSpace(np.kron(eye, w.A), np.kron(eye, w.B), np.kron(eye, w.C), np.kron(eye, w.D))


def main(argv=None) -> int:
    """Reduce with and without the weight, print where the error sits, optionally plot."""
    args = parse_args(__doc__, argv)
    g, w1 = structure(), weight()
    w_diag = diagonal(w1, CHANNELS)
    reds = {
        "FW-BT": gramian.frequency_weighted_bt(g, ORDER, input_weight=w1, output_weight=w1),
        "BT": gramian.balanced_truncation(g, ORDER),
    }
    section("setup", f"n = {g.n}, {g.p}×{g.m}, order {ORDER}, W = s/(s + 2)² I₃ on both sides")
    row("FW-BT reduced model stable", reds["FW-BT"].info["stable"])

    grid = np.logspace(-1, np.log10(300.0), 3000)
    err = {}
    for name, red in reds.items():
        section(name, "Enns frequency-weighted BT" if name == "FW-BT" else "balanced truncation")
        linf, w_linf = gramian.weighted_error(g, red.sys)
        wtd, w_wtd = gramian.weighted_error(g, red.sys, input_weight=w_diag, output_weight=w_diag)
        s = sigma_max(g.freqresp(grid) - red.sys.freqresp(grid))
        peak = s[(grid >= PEAK_BAND[0]) & (grid <= PEAK_BAND[1])].max()
        high = s[grid >= HIGH].max()
        err[name] = {"linf": linf, "weighted": wtd, "peak": peak, "high": high,
                     "flat": s.max() / np.median(s)}
        row("‖G − G_r‖∞", linf)
        row("‖G − G_r‖∞ at ω (rad/s)", w_linf)
        row("‖W (G − G_r) W‖∞", wtd)
        row("‖W (G − G_r) W‖∞ at ω (rad/s)", w_wtd)
        row("max σ(G − G_r), 1 … 4 rad/s", peak)
        row("max σ(G − G_r), ω ≥ 30 rad/s", high)
        row("flatness max/median of σ_max", err[name]["flat"])

    fw, bt = err["FW-BT"], err["BT"]
    section("compare", "FW-BT against BT (ratios FW-BT / BT)")
    row("weighted error", fw["weighted"] / bt["weighted"], "< 1")
    row("error near the weight's peak", fw["peak"] / bt["peak"], "< 1 (smaller near the peak)")
    row("error above 30 rad/s", fw["high"] / bt["high"], "> 1 (larger where W is small)")
    row("flatness", fw["flat"] / bt["flat"], "> 1 (BT error relatively flat)")

    if args.plot is not None:
        plt = pyplot(args.plot)
        w = np.logspace(-1, np.log10(300.0), 2500)
        gw = g.freqresp(w)
        wmag = np.abs(w1.freqresp(w)[:, 0, 0])
        fig, axes = plt.subplots(1, 3, figsize=(15, 4), sharex=True)
        sv = {name: np.linalg.svd(gw - red.sys.freqresp(w), compute_uv=False)
              for name, red in reds.items()}
        top = max(x.max() for x in sv.values())
        for ax, name, fig_no in ((axes[0], "BT", "V.3"), (axes[1], "FW-BT", "V.4")):
            ax.loglog(w, sv[name], lw=0.9)
            ax.loglog(w, wmag / wmag.max() * top, "k:", label="|W| (scaled)")
            ax.set_title(f"σ_i(G − G_r), {name} (cf. thesis Fig. {fig_no})")
            ax.legend(fontsize=8)
        for name, style in (("BT", "r-"), ("FW-BT", "b-")):
            e = gw - reds[name].sys.freqresp(w)
            wd = w_diag.freqresp(w)
            axes[2].loglog(w, sigma_max(wd @ e @ wd), style, lw=0.9,
                           label=f"{name}: {err[name]['weighted']:.3g}")
        axes[2].set_title("σ_max[W (G − G_r) W]")
        axes[2].legend(fontsize=8)
        lo = min(ax.get_ylim()[0] for ax in axes[:2])
        for ax in axes[:2]:
            ax.set_ylim(lo, 2 * top)
        for ax in axes:
            ax.set_xlabel("ω [rad/s]")
            ax.grid(True, which="major", alpha=0.3)
        fig.subplots_adjust(left=0.06, right=0.98, bottom=0.13, top=0.9, wspace=0.25)
        finish(fig, args.plot)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
