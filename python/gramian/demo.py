"""``gramian demo``: balanced truncation of a lightly damped flexible structure.

Reduces the built-in flexible-structure model (100 modes, n = 200) to the smallest
order whose a-priori H∞ error bound is below 1 % of the model's H∞ norm, prints the
Hankel singular values, the chosen order, the true H∞ error against the bound and
the timings, and writes a Bode overlay and a Hankel-singular-value plot.
"""

from __future__ import annotations

import os
import time

import numpy as np

from . import examples
from .norms import hinf_norm
from .hankel import hankel_norm_approximation
from .reduction import balanced_truncation
from .systems import error_system


def run(out_dir: str = "gramian-demo") -> int:
    """Run the demonstration; returns the process exit code."""
    g = examples.flexible_structure()
    print(f"gramian demo: flexible structure, n = {g.n} states, {g.m} inputs, {g.p} outputs")
    t0 = time.perf_counter()
    norm, peak = hinf_norm(g)
    t_norm = time.perf_counter() - t0
    print(f"‖G‖∞ = {norm:.6g} at ω = {peak:.4g} rad/s  ({t_norm:.2f} s)")

    tol = 0.01 * norm
    t0 = time.perf_counter()
    red = balanced_truncation(g, tol=tol)
    t_red = time.perf_counter() - t0
    print(f"balanced truncation (square root) with tol = 1% of ‖G‖∞ = {tol:.4g}: order {red.order}  ({t_red:.3f} s)")
    print("Hankel singular values (largest 12):")
    print("  " + "  ".join(f"{s:.4g}" for s in red.hsv[:12]))
    print(f"  σ at the cut: σ_{red.order} = {red.hsv[red.order - 1]:.4g}, σ_{red.order + 1} = {red.hsv[red.order]:.4g}")

    t0 = time.perf_counter()
    err, err_peak = hinf_norm(error_system(g, red.sys))
    t_err = time.perf_counter() - t0
    print(f"‖G − G_r‖∞ = {err:.4g} at ω = {err_peak:.4g} rad/s  ≤  bound 2·Σ tail = {red.error_bound:.4g}"
          f"  ({'holds' if err <= red.error_bound * (1 + 1e-8) else 'VIOLATED'}; {t_err:.2f} s)")
    print(f"reduced model stable: {red.sys.is_stable()}")

    t0 = time.perf_counter()
    hna = hankel_norm_approximation(g, red.order)
    t_hna = time.perf_counter() - t0
    err_hna, _ = hinf_norm(error_system(g, hna.sys))
    hna_holds = err_hna <= hna.error_bound * (1 + 1e-8)
    print(f"Hankel-norm approximation (Glover) of the same order ({t_hna:.3f} s): ‖G − G_r‖∞ = "
          f"{err_hna:.4g}  ≤  bound Σ distinct tail = {hna.error_bound:.4g}  "
          f"({'holds' if hna_holds else 'VIOLATED'}; Hankel-norm error σ_{red.order + 1} = "
          f"{hna.info['hankel_error']:.4g})")

    os.makedirs(out_dir, exist_ok=True)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    w = np.logspace(-0.5, 2.5, 2000)
    full = np.abs(g.freqresp(w)[:, 0, 0])
    reduced = np.abs(red.sys.freqresp(w)[:, 0, 0])
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.loglog(w, full, label=f"full model (n = {g.n})")
    ax.loglog(w, reduced, "--", label=f"balanced truncation (r = {red.order})")
    ax.loglog(w, np.abs(full - reduced), ":", label="|error|")
    ax.axhline(red.error_bound, color="gray", lw=0.8, label="error bound 2·Σ tail")
    ax.set_xlabel("ω [rad/s]")
    ax.set_ylabel("|G₁₁(jω)|")
    ax.set_title("Bode magnitude, input 1 → output 1")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    bode = os.path.join(out_dir, "bode.png")
    fig.savefig(bode, dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4))
    idx = np.arange(1, g.n + 1)
    ax.semilogy(idx, red.hsv, "o", ms=3, label="Hankel singular values")
    ax.axvline(red.order + 0.5, color="red", lw=0.8, label=f"cut at r = {red.order}")
    ax.set_xlabel("index")
    ax.set_ylabel("σ")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    hsv_path = os.path.join(out_dir, "hsv.png")
    fig.savefig(hsv_path, dpi=120)
    plt.close(fig)
    print(f"wrote {bode} and {hsv_path}")
    return 0 if err <= red.error_bound * (1 + 1e-8) and hna_holds else 1
