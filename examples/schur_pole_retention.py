"""Paper 003, section 3.1: reducing the balancing robot's 6th-order H∞ controller.

Orders 5 … 1 by dominant-pole truncation in the Schur basis (the paper's method,
:func:`gramian.dominant_pole_truncation`) and by Safonov–Chiang's Schur balanced
truncation (:func:`gramian.schur_bt`): the reduced transfer functions, the H∞
errors side by side with the paper's Tables 2 and 4, the kept poles, and the step
responses of Figure 1 as a plot.

Run ``python examples/schur_pole_retention.py [--plot FILE.png]``; the figure is
written with matplotlib's Agg backend to FILE.png (default: a file in a new
temporary directory, whose path is printed).

The printed data are rounded to four digits, so the slow poles −0.08/−0.09 come
out as the pair −0.0865 ± 0.0127i: order 4 then keeps −681.74 (pairs stay whole),
and order 2 keeps the complex pair, where the paper cut through its 2×2 block.
"""

from __future__ import annotations

import argparse
import os
import tempfile

import numpy as np
import scipy.signal as ss

import gramian

NUM = [1275, 8.695e5, 5.151e5, 1.359e8, 2.435e7, 1.091e6]
DEN = [1, 715.7, 2.355e4, 2.789e5, 3.802e6, 6.519e5, 2.872e4]
#: Tables 2 (the paper's method) and 4 (Safonov–Chiang): ‖W_c − W_cr‖∞.
PAPER = {5: (5.1995e-5, 1.5977e-6), 4: (4.3560e-4, 3.4723e-4), 3: (1.7910, 1.7678),
         2: (37.2364, 37.3971), 1: (38.1419, 38.8756)}


def _tf(s: gramian.StateSpace) -> str:
    num, den = ss.ss2tf(s.A, s.B, s.C, s.D)
    poly = lambda c: " ".join(f"{x:+.4g}" for x in c)  # noqa: E731
    return f"({poly(np.trim_zeros(num[0], 'f'))}) / ({poly(den)})"


def _poles(s: gramian.StateSpace) -> str:
    p = sorted(s.poles(), key=lambda z: (z.real, z.imag))
    return ", ".join(f"{z.real:.4f}" + (f"{z.imag:+.4f}i" if z.imag else "") for z in p)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("--plot", default=None, metavar="FILE.png",
                        help="where to write the step responses (default: a temp dir)")
    args = parser.parse_args(argv)
    a, b, c, d = ss.tf2ss(NUM, DEN)
    wc = gramian.StateSpace(a, b, c, d)
    print("poles of W_c:", _poles(wc))
    print(f"{'order':>5}  {'dominant':>11} {'Table 2':>11}  {'schur_bt':>11} {'Table 4':>11}")
    reduced = {}
    for r in range(5, 0, -1):
        dom = gramian.dominant_pole_truncation(wc, r)
        sc = gramian.schur_bt(wc, r)
        reduced[r] = dom.sys
        e_dom = gramian.hinf_norm(gramian.systems.error_system(wc, dom.sys))[0]
        e_sc = gramian.hinf_norm(gramian.systems.error_system(wc, sc.sys))[0]
        print(f"{r:>5}  {e_dom:11.4e} {PAPER[r][0]:11.4e}  {e_sc:11.4e} {PAPER[r][1]:11.4e}")
    for r in range(5, 0, -1):
        sc = gramian.schur_bt(wc, r)
        print(f"\norder {r}")
        print("  dominant  W_cr(s) =", _tf(reduced[r]))
        print("            poles:", _poles(reduced[r]))
        print("  schur_bt  W_cr(s) =", _tf(sc.sys))
        print("            poles:", _poles(sc.sys))
    path = args.plot or os.path.join(tempfile.mkdtemp(prefix="gramian_"), "schur_pole_retention.png")
    try:
        import matplotlib
    except ImportError:
        print("\nmatplotlib is not installed: no plot")
        return 0
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.linspace(0, 3, 1500)
    fig, ax = plt.subplots(figsize=(7, 4))
    for label, s in [("order 6 (W_c)", wc)] + [(f"order {r}", reduced[r]) for r in range(5, 0, -1)]:
        _, y = ss.step((s.A, s.B, s.C, s.D), T=t)
        ax.plot(t, y, label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("h(t)")
    ax.set_title("Step responses, dominant-pole truncation (paper 003, Fig. 1)")
    ax.legend()
    fig.savefig(path, dpi=100)
    print(f"\nstep responses written to {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
