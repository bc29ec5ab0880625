"""Paper 000, Example 1: the flexible one-link arm, 10th → 2nd order by shifted BT.

The arm (Table 1: a double pole at 0, poles ±j15.42, ±j49.97, ±j104.25,
±j178.27; zeros ±11.18, ±60.45, ±149.27, ±277.58, ±445.35) is marginally stable,
so plain balanced truncation does not apply. ``gramian.shifted_bt`` balances
H(s + a), truncates and shifts back. With a = 0.2 (the shift that reproduces the
paper's printed model) the result is the paper's

    H_r(s) = (s² + 1.6013e4 s − 7.6801e5) / (s² + 3.3671e-3 s − 3.3552e-4).

Usage: python examples/one_link_arm.py [PLOT_FILE]   (default: one_link_arm.png)
"""

from __future__ import annotations

import sys

import gramian
import numpy as np
import scipy.signal as sig
from gramian.examples import flexible_arm

PAPER_NUM = [1.0, 1.6013e4, -7.6801e5]
PAPER_DEN = [1.0, 3.3671e-3, -3.3552e-4]
PAPER_SHIFT = 0.2
T_END = 10.0  # s; the window of the step-response comparison


def transfer_function(sys_):
    """Numerator and denominator of a SISO system."""
    num, den = sig.ss2tf(sys_.A, sys_.B, sys_.C, sys_.D)
    return num[0], den


def main(argv: list[str]) -> int:
    """Reduce the arm, print the paper's model beside ours, write the step plot."""
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("plot_file", nargs="?", default="one_link_arm.png",
                        help="where to write the step-response plot (default: %(default)s)")
    plot_file = parser.parse_args(argv[1:]).plot_file
    arm = flexible_arm()
    poles = np.array2string(np.sort_complex(arm.poles()), precision=2)
    print(f"full model: order {arm.n}, poles {poles}")

    paper = gramian.shifted_bt(arm, 2, shift=PAPER_SHIFT)
    default = gramian.shifted_bt(arm, 2)
    hsv = np.array2string(paper.hsv, precision=4)
    print(f"Hankel singular values of H(s + {PAPER_SHIFT}): {hsv}")
    print(f"Theorem 2 conditions: {paper.info['theorem2']}")
    num, den = transfer_function(paper.sys)
    print(f"reduced model, a = {PAPER_SHIFT}:")
    print(f"  numerator   {np.array2string(num, precision=5)}   paper {PAPER_NUM}")
    print(f"  denominator {np.array2string(den, precision=5)}   paper {PAPER_DEN}")
    print(f"  poles {np.array2string(np.sort(np.roots(den).real), precision=5)}")
    dnum, dden = transfer_function(default.sys)
    print(f"reduced model, default shift a = {default.info['shift']:.4f}:")
    print(f"  numerator   {np.array2string(dnum, precision=5)}")
    print(f"  denominator {np.array2string(dden, precision=5)}")

    t = np.linspace(0.0, T_END, 2001)
    _, y_full = sig.step(arm.to_scipy(), T=t)
    _, y_paper_shift = sig.step(paper.sys.to_scipy(), T=t)
    _, y_default = sig.step(default.sys.to_scipy(), T=t)
    _, y_printed = sig.step(sig.lti(PAPER_NUM, PAPER_DEN), T=t)
    scale = np.abs(y_full).max()
    for label, y in [(f"a = {PAPER_SHIFT}", y_paper_shift),
                     (f"a = {default.info['shift']:.4f}", y_default),
                     ("paper's printed model", y_printed)]:
        print(f"step response over [0, {T_END:g}] s, {label}: max |y − y_full| / max |y_full| = "
              f"{np.abs(y - y_full).max() / scale:.2e}")

    import matplotlib

    matplotlib.use("Agg")  # only writes a file
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    for ax, window in [(ax1, T_END), (ax2, 1.0)]:
        mask = t <= window
        ax.plot(t[mask], y_full[mask], "-", label="original model (order 10)")
        ax.plot(t[mask], y_paper_shift[mask], "--",
                label=f"shifted BT, order 2 (a = {PAPER_SHIFT})")
        ax.plot(t[mask], y_default[mask], ":",
                label=f"shifted BT, order 2 (a = {default.info['shift']:.3f})")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("step response")
        ax.grid(True)
    ax1.set_title("Flexible one-link arm (paper 000, Fig. 3)")
    ax2.set_title("first second")
    ax1.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(plot_file, dpi=100)
    print(f"wrote {plot_file}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv))
