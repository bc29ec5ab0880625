"""Balanced truncation of Al-Baiyat's 7th-order state-affine example (paper 001, section 5).

Reduces the model ``x(k+1) = A x + u N₁ x + u² N₂ x + u B₁ + u² B₂``, ``y = C x`` to
orders 3 and 2 with :func:`gramian.state_affine_bt`, prints the generalized
singular values (next to the ones printed in the paper, which do not follow from
its printed matrices) and the unit-step responses' errors, including the
steady-state offset of the order-2 model that the paper discusses, and plots the
step responses of its Figure 1.

Run: ``python examples/state_affine.py [--plot FILE.png]`` (default: a PNG in a
temporary directory; ``--no-plot`` to skip).
"""

from __future__ import annotations

import argparse
import os
import tempfile

import numpy as np

import gramian
from gramian.examples import al_baiyat_state_affine

PRINTED_HSV = [3.6662, 0.1782, 0.0675, 0.0282, 0.0075, 0.0016, 0.0011]


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("--plot", default=os.path.join(tempfile.gettempdir(), "state_affine_step.png"),
                        metavar="FILE.png", help="where to write the step-response figure")
    parser.add_argument("--no-plot", action="store_true", help="do not draw the figure")
    parser.add_argument("--steps", type=int, default=400, help="length of the unit step (samples)")
    args = parser.parse_args(argv)

    sys = al_baiyat_state_affine()
    red3 = gramian.state_affine_bt(sys, None, None, None, order=3)
    red2 = gramian.state_affine_bt(sys, None, None, None, order=2)
    print("[hsv] generalized singular values (ours, paper)")
    for k, (ours, paper) in enumerate(zip(red3.hsv, PRINTED_HSV), 1):
        print(f"  sigma_{k}  {ours:10.4f}  {paper:10.4f}")
    print("  (the paper's printed values do not follow from its printed matrices)")
    res = red3.info["gramian_residuals"]
    its = red3.info["gramian_iterations"]
    print(f"[gramians] residuals {res['controllability']:.1e} / {res['observability']:.1e}, "
          f"iterations {its['controllability']} / {its['observability']}, "
          f"contraction factor {red3.info['spectral_radius']:.3f}")

    u = np.ones(args.steps)
    y, y3, y2 = (s.simulate(u)[:, 0] for s in (sys, red3.sys, red2.sys))
    print("[step] unit-step response")
    print(f"  steady state (last sample): full {y[-1]:.5f}, order 3 {y3[-1]:.5f}, order 2 {y2[-1]:.5f}")
    print(f"  max |y - y3| = {np.abs(y - y3).max():.2e}, max |y - y2| = {np.abs(y - y2).max():.2e}")
    print(f"  steady-state offset of order 2: {y2[-1] - y[-1]:+.5f} "
          f"({100 * (y2[-1] - y[-1]) / y[-1]:+.2f} %)")

    if not args.no_plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6, 4))
        k = np.arange(args.steps)
        ax.step(k, y, where="post", label="original (7)")
        ax.step(k, y3, where="post", linestyle="--", label="order 3")
        ax.step(k, y2, where="post", linestyle=":", label="order 2")
        ax.set_xlabel("k")
        ax.set_ylabel("y(k)")
        ax.set_title("Unit-step responses (paper 001, Figure 1)")
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot)
        plt.close(fig)
        print(f"[plot] written to {args.plot}")


if __name__ == "__main__":
    main()
