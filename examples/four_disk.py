"""Enns' four-disk compensator reduction (thesis ch. V, Tables V.1–V.4, App. E).

``python examples/four_disk.py [--plot FILE.png]``

The 9th-order LQG compensator K_9 of the non-minimum-phase four-disk system
(8th order, a rigid-body double pole; ``gramian.examples.four_disk`` and
``four_disk_compensator``) is reduced with the closed-loop weighting of
Table IV.1 (``gramian.compensator_reduction``, W = G(I + KG)⁻¹) and with plain
(unweighted, "internally balanced") balanced truncation, at every order 1 … 8,
and each K_r is closed around the full plant (u = −K_r y). The thesis:

- the weighted K_6 keeps the loop stable with E∞ ≤ 0.2 < 1 (App. E, Table E.4:
  least damped closed-loop pair −0.0147 ± 0.765j);
- balanced truncation destabilizes the loop at every order (the K_8 loop has
  the unstable pair 0.0140 ± 0.168j, Table E.5);
- the integral-squared impulse-response error E_2 = ‖K_9 − K_6‖₂/‖K_9‖₂ is
  eight times smaller for the unstable BT K_6 (0.119) than for the weighted
  one (0.956), so E_2 is the wrong criterion (Table V.4).

The plot shows |K_9|, the weighted K_6 and BT's K_8 (Fig. E.2) and the largest
real part of the closed-loop poles per order for both methods.
"""

from __future__ import annotations

import gramian
import numpy as np
from _script import finish, fmt, parse_args, pyplot, row, section
from gramian.examples import four_disk, four_disk_compensator
from gramian.interconnect import feedback
from gramian.systems import error_system


def loop_poles(g, k) -> np.ndarray:
    """Closed-loop poles of the plant `g` with u = −K y."""
    return feedback(g, k).poles()


def least_damped(poles) -> complex:
    """Return the closed-loop pole with the largest real part (upper half plane)."""
    p = poles[np.argmax(poles.real + 1e-12 * poles.imag)]
    return complex(p.real, abs(p.imag))


def main(argv=None) -> int:
    """Reduce K_9 at every order both ways, print beside the thesis, optionally plot."""
    args = parse_args(__doc__, argv)
    g, k = four_disk(), four_disk_compensator()
    full = loop_poles(g, k)
    section("full", f"plant n = {g.n}, compensator K_9 n = {k.n}")
    row("loop with K_9 stable", bool(full.real.max() < 0), "yes")
    row("max Re of its poles", full.real.max())

    section("orders", "K_r closed around the full plant, r = 1 … 8")
    print(f"  {'r':>2}  {'E_inf (weighted)':>16}  {'weighted loop':>13}  {'max Re λ':>10}"
          f"  {'BT loop':>9}  {'max Re λ':>10}")
    fw, bt = {}, {}
    for r in range(1, k.n):
        fw[r] = gramian.compensator_reduction(g, k, r, uncertainty="input")
        bt[r] = gramian.balanced_truncation(k, r)
        p_fw = fw[r].info["closed_loop_poles"]
        p_bt = loop_poles(g, bt[r].sys)
        s_fw = "stable" if fw[r].info["closed_loop_stable"] else "unstable"
        s_bt = "stable" if p_bt.real.max() < 0 else "unstable"
        print(f"  {r:>2}  {fmt(fw[r].info['E_inf']):>16}  {s_fw:>13}  {p_fw.real.max():>+10.4g}"
              f"  {s_bt:>9}  {p_bt.real.max():>+10.4g}")
    never = all(loop_poles(g, bt[r].sys).real.max() >= 0 for r in bt)
    row("BT destabilizes at every order", never, "yes")

    section("k6", "weighted K_6 (Table IV.1, W = G(I + KG)⁻¹)")
    k6 = fw[6]
    row("E_inf", k6.info["E_inf"], "≤ 0.2")
    row("closed loop stable", k6.info["closed_loop_stable"], "yes")
    p = least_damped(k6.info["closed_loop_poles"])
    row("least damped loop pole", f"{p.real:.4g} ± {p.imag:.4g}j", "-0.01469 ± 0.7646j")
    row("DC gain K_6(0)", k6.sys(0.0)[0, 0].real, 0.0232)
    h2_k9 = gramian.h2_norm(k)
    row("E_2 = ‖K_9 − K_6‖₂/‖K_9‖₂", gramian.h2_norm(error_system(k, k6.sys)) / h2_k9, 0.956)

    section("bt", "balanced truncation (unweighted)")
    p = least_damped(loop_poles(g, bt[8].sys))
    row("K_8 loop: unstable pole", f"{p.real:.4g} ± {p.imag:.4g}j", "0.01404 ± 0.1679j")
    row("K_6: E_2", gramian.h2_norm(error_system(k, bt[6].sys)) / h2_k9, 0.119)
    row("K_6: closed loop stable", bool(loop_poles(g, bt[6].sys).real.max() < 0), "no")

    if args.plot is not None:
        plt = pyplot(args.plot)
        w = np.logspace(-2, 1.5, 1500)
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
        for sys_, style, label in ((k, "k-", "K_9 (full)"), (k6.sys, "b--", "K_6 weighted"),
                                   (bt[8].sys, "r:", "K_8 balanced truncation")):
            ax1.loglog(w, np.abs(sys_.freqresp(w)[:, 0, 0]), style, label=label)
        ax1.set_title("compensator gain (thesis Fig. E.2)")
        ax1.set_xlabel("ω [rad/s]")
        ax1.set_ylabel("|K(jω)|")
        ax1.legend(fontsize=8)
        orders = sorted(fw)
        ax2.plot(orders, [fw[r].info["closed_loop_poles"].real.max() for r in orders], "bo-",
                 label="closed-loop weighted (Table IV.1)")
        ax2.plot(orders, [loop_poles(g, bt[r].sys).real.max() for r in orders], "rs-",
                 label="balanced truncation")
        ax2.axhline(0.0, color="k", lw=0.8)
        ax2.set_yscale("symlog", linthresh=1e-2)
        ax2.set_title("max Re of the closed-loop poles (> 0: unstable)")
        ax2.set_xlabel("compensator order r")
        ax2.legend(fontsize=8)
        for ax in (ax1, ax2):
            ax.grid(True, which="major", alpha=0.3)
        fig.subplots_adjust(left=0.06, right=0.98, bottom=0.13, top=0.9, wspace=0.25)
        finish(fig, args.plot)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
