"""Enns' simple and third-order plant reduction examples (thesis ch. V, Table IV.7).

``python examples/plant_reduction_thesis.py [--plot FILE.png]``

- simple example: G = 2(s+2)/((s+1)(s+3)), closed loop H = 0.5/(s+0.5):
  G_r = 1.78/(s+1.36) after five iterations, E∞ = 0.024;
- third-order example: G = (s+0.8)(s+2)/((s+1.5)(s²+1.4s+1)), H = 1/(s+1):
  G_2 = 0.822(s+1.14)/(s²+1.34s+1.07), E∞ = 0.0085 after 3 iterations and
  G_1 = 1.16/(s+0.819), E∞ = 0.249 after 5. The printed gain 0.822 of G_2 is a
  misprint: with it (G(0) − G_2(0))G_2(0)⁻¹H(0) = 0.22 > E∞; the gain that fits
  the printed E∞ and poles is ≈ 1.01, which is what we find.

The thesis' iteration counts are reached at tolerances of its printed precision
(tol = 1e-6, 1e-5, 1e-5) rather than at the default 1e-8; no single tolerance
gives all of them (tests/test_plant_reduction.py says why).

E∞ = ‖(G − G_r) G_r⁻¹ H‖∞ is the error the thesis' robustness theorem bounds
(E∞ < 1: K = G_r⁻¹ H/(1 − H) stabilizes the true plant G). The plot shows
|G| and |G_r| and the error function |(G − G_r) G_r⁻¹ H|(ω) whose peak is E∞.
The C5A wing example is ``c5a_wing.py``.
"""

from __future__ import annotations

import gramian
import numpy as np
from _script import finish, parse_args, pyplot, row, section
from gramian.examples import (
    enns_simple,
    enns_simple_target,
    enns_third_order,
    enns_third_order_target,
)

# key, title, plant, target, order, thesis values
CASES = [
    ("simple", "G = 2(s+2)/((s+1)(s+3)), H = 0.5/(s+0.5), order 1",
     enns_simple, enns_simple_target, 1,
     {"iterations": 5, "tol": 1e-6, "E_inf": 0.024, "G_r": "1.78/(s + 1.36)", "gain": 1.78,
      "pole": -1.36}),
    ("third-2", "G = (s+0.8)(s+2)/((s+1.5)(s²+1.4s+1)), H = 1/(s+1), order 2",
     enns_third_order, enns_third_order_target, 2,
     {"iterations": 3, "tol": 1e-5, "E_inf": 0.0085, "G_r": "0.822(s + 1.14)/(s² + 1.34 s + 1.07)",
      "gain": "0.822 (misprint; ≈ 1.01 fits E∞)", "zero": -1.14, "den": "s² + 1.34 s + 1.07"}),
    ("third-1", "the same plant and H, order 1",
     enns_third_order, enns_third_order_target, 1,
     {"iterations": 5, "tol": 1e-5, "E_inf": 0.249, "G_r": "1.16/(s + 0.819)", "gain": 1.16,
      "pole": -0.819}),
]


def transfer_function(sys_) -> tuple[np.ndarray, np.ndarray]:
    """Numerator (leading zeros trimmed) and monic denominator of a SISO system.

    det(sI − A + BC) = det(sI − A)·(1 + C(sI − A)⁻¹B), so the numerator of
    D + C(sI − A)⁻¹B is D·det(sI − A) + det(sI − A + BC) − det(sI − A).
    """
    a, b, c, d = sys_.A, sys_.B, sys_.C, sys_.D[0, 0]
    den = np.poly(a)
    num = d * den + np.poly(a - b @ c) - den
    num = np.trim_zeros(np.where(np.abs(num) < 1e-12 * np.abs(num).max(), 0, num), "f")
    return num, den


def poly_str(c) -> str:
    """'s² + 1.339 s + 1.072' style text of a monic polynomial."""
    powers = {2: "s²", 1: "s", 0: ""}
    terms = []
    for k, x in enumerate(c):
        p = len(c) - 1 - k
        coef = "" if (abs(x - 1) < 1e-12 and p > 0) else f"{x:.4g}"
        terms.append(f"{coef} {powers.get(p, f's^{p}')}".strip())
    return " + ".join(terms).replace("+ -", "- ")


def error_curve(g, gr, h, w) -> np.ndarray:
    """|(G − G_r) G_r⁻¹ H|(jω) for SISO systems."""
    gg, grr, hh = (s.freqresp(w)[:, 0, 0] for s in (g, gr, h))
    return np.abs((gg - grr) / grr * hh)


def main(argv=None) -> int:
    """Run the three reductions, print them beside the thesis, optionally plot."""
    args = parse_args(__doc__, argv)
    results = []
    for key, title, plant, target, order, thesis in CASES:
        g, h = plant(), target()
        red = gramian.plant_reduction(g, h, order)
        info = red.info
        num, den = transfer_function(red.sys)
        section(key, title)
        row("iterations", info["iterations"], thesis["iterations"])
        loose = gramian.plant_reduction(g, h, order, tol=thesis["tol"]).info["iterations"]
        row(f"iterations at tol = {thesis['tol']:g}", loose, thesis["iterations"])
        row("converged", info["converged"], "yes")
        if len(num) == 1:
            g_r = f"{num[0]:.4g}/(s + {den[1]:.4g})"
        else:
            g_r = f"{num[0]:.4g}(s + {num[1] / num[0]:.4g})/({poly_str(den)})"
        row("G_r", g_r, thesis["G_r"])
        row("gain", num[0], thesis["gain"])
        if order == 1:
            row("pole", -den[1], thesis["pole"])
        else:
            row("zero", -num[1] / num[0], thesis["zero"])
            row("denominator", poly_str(den), thesis["den"])
        row("E_inf", info["E_inf"], thesis["E_inf"])
        row("E_inf < 1 (K_r stabilizes G)", info["E_inf"] < 1, "yes")
        results.append((key, title, g, h, red))

    if args.plot is not None:
        plt = pyplot(args.plot)
        w = np.logspace(-2, 2, 800)
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
        for key, _, g, h, red in results:
            if key != "third-1":
                name = "simple" if key == "simple" else "third order"
                ax1.loglog(w, np.abs(g.freqresp(w)[:, 0, 0]), label=f"G ({name})")
            ax1.loglog(w, np.abs(red.sys.freqresp(w)[:, 0, 0]), "--", label=f"G_r ({key})")
            ax2.loglog(w, error_curve(g, red.sys, h, w),
                       label=f"{key}: E∞ = {red.info['E_inf']:.3g}")
        ax1.set_title("plant and reduced model")
        ax1.set_ylabel("|G(jω)|")
        ax2.set_title("error |(G − G_r) G_r⁻¹ H| (its peak is E∞)")
        for ax in (ax1, ax2):
            ax.set_xlabel("ω [rad/s]")
            ax.grid(True, which="major", alpha=0.3)
            ax.legend(fontsize=8)
        fig.subplots_adjust(left=0.06, right=0.98, bottom=0.13, top=0.9, wspace=0.25)
        finish(fig, args.plot)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
