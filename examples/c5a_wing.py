"""Enns' C5A wing plant reduction (thesis ch. V, Tables V.10–V.14, Figs. V.12, V.13).

``python examples/c5a_wing.py [--plot FILE.png]``

The 6th-order 2×2 C5A wing (aileron and elevator commands to wing-root bending
and torsion moments; realization of Table V.11 with the lost sign of H[0, 1]
restored, see ``gramian.examples.c5a_wing``) is reduced by the fixed point of
Table IV.7 (``gramian.plant_reduction``, output uncertainty):

- order 4 with H_o = I/(s+1): the thesis converges after 5 iterations to the
  poles ω = 1.25, ζ = 0.511 (short period) and ω = 5.30, ζ = 0.0925 (flexible
  mode), transmission zeros ω = 10.5, ζ = 0.395 (Table V.12): the actuator
  dynamics are eliminated;
- order 2 with H_o = 0.1 I/(s+0.1): no single fixed point, a limit cycle of
  three points after the 10th iteration (Fig. V.12); the member with the
  smallest E∞ is the answer and its E∞ > 1 (Fig. V.13), so a design on it is not
  guaranteed. The thesis' member has the poles ω = 0.755, ζ = 0.728 (Table V.14);
  ours (real poles −0.405, −0.649, E∞ = 2.49 against 2.46 for Table V.14's
  model) is not it, and the map started from Table V.14 returns to our cycle
  (tests/test_plant_reduction.py::test_c5a_order_2_against_table_v14).

The default tol = 1e-8 takes 13 iterations at order 4; tol = 1e-4, the
precision of the printed tables, gives the thesis' 5.

The plot shows σ(G(jω)) and σ(G_4(jω)) (Fig. V.11), the three largest weighted
singular values √λ(U_k) along the order-2 iteration (Fig. V.12a) and the error
σ_max[(G − G_r) G_r⁻¹ H_o](ω) of the three cycle members (Fig. V.13a–c).
"""

from __future__ import annotations

import time

import gramian
import numpy as np
import scipy.linalg as sla
from _script import finish, pairs, parse_args, pyplot, row, section, sigma_max
from gramian.examples import c5a_target, c5a_wing


def transmission_zeros(sys_) -> np.ndarray:
    """Finite transmission zeros of a square (A, B, C, 0): eigenvalues of the Rosenbrock pencil."""
    n, m, p = sys_.n, sys_.m, sys_.p
    pencil = np.block([[sys_.A, sys_.B], [sys_.C, np.zeros((p, m))]])
    e = np.zeros_like(pencil)
    e[:n, :n] = np.eye(n)
    z = sla.eigvals(pencil, e)
    return z[np.isfinite(z) & (np.abs(z) < 1e6)]


def error_curve(g, gr, h, w) -> np.ndarray:
    """σ_max[(G − G_r) G_r⁻¹ H_o](jω), evaluated pointwise."""
    gg, grr, hh = g.freqresp(w), gr.freqresp(w), h.freqresp(w)
    return sigma_max((gg - grr) @ np.linalg.solve(grr, hh))


def show_pairs(label: str, roots, thesis) -> None:
    """One row per complex pair: ω and ζ beside the thesis' pair."""
    got = pairs(roots)
    for k, (wz, zz) in enumerate(got):
        ref = f"ω = {thesis[k][0]:g}, ζ = {thesis[k][1]:g}" if k < len(thesis) else "—"
        row(f"{label} {k + 1}", f"ω = {wz:.4g}, ζ = {zz:.4g}", ref)


def main(argv=None) -> int:
    """Run both reductions, print them beside the thesis, optionally plot."""
    args = parse_args(__doc__, argv)
    g = c5a_wing()

    section("table-v11", "Table V.11 realization: output-normal identity F + Fᵀ + HᵀH = 0")
    for label, sys_ in (("as printed", c5a_wing(as_printed=True)), ("H[0, 1] = +0.2971", g)):
        resid = np.abs(sys_.A + sys_.A.T + sys_.C.T @ sys_.C).max()
        row(f"max residual, {label}", resid)
    show_pairs("plant pole pair", g.poles(), [(1.4, 0.6), (5.5, 0.09)])
    real = np.sort(g.poles()[np.abs(g.poles().imag) < 1e-9].real)
    row("actuator poles", ", ".join(f"{x:.3g}" for x in real), "-7.5, -6.0")
    show_pairs("plant zero pair", transmission_zeros(g), [(8.1, 0.69), (11.3, 0.44)])

    section("order-4", "order 4, H_o = I/(s + 1)")
    h4 = c5a_target(1.0)
    t0 = time.perf_counter()
    red4 = gramian.plant_reduction(g, h4, 4)
    elapsed = time.perf_counter() - t0
    row("iterations", red4.info["iterations"], 5)
    loose = gramian.plant_reduction(g, h4, 4, tol=1e-4).info["iterations"]
    row("iterations at tol = 1e-4", loose, 5)
    row("converged", red4.info["converged"], "yes")
    show_pairs("pole pair", red4.sys.poles(), [(1.25, 0.511), (5.30, 0.0925)])
    show_pairs("zero pair", transmission_zeros(red4.sys), [(10.5, 0.395)])
    row("E_inf", red4.info["E_inf"], "not printed")
    row("time per iteration (ms)", 1e3 * elapsed / red4.info["iterations"])

    section("order-2", "order 2, H_o = 0.1 I/(s + 0.1)")
    h2 = c5a_target(0.1)
    trace = []  # (iteration, weighted singular values, reduced model)
    red2 = gramian.plant_reduction(
        g, h2, 2,
        callback=lambda k, info: trace.append(
            (k, np.sqrt(np.maximum(np.sort(info["eigenvalues"])[::-1], 0.0)), info["reduced"])))
    period = red2.info["limit_cycle"]
    row("iterations", red2.info["iterations"], "cycling after the 10th")
    row("limit cycle period", period if period else "none", 3)
    if period:
        row("E_inf of the cycle members", ", ".join(f"{e:.4g}" for e in red2.info["cycle_E_inf"]))
    row("E_inf (smallest member)", red2.info["E_inf"], "> 1")
    row("E_inf > 1 (no guarantee)", red2.info["E_inf"] > 1, "yes")
    poles = red2.sys.poles()
    if np.all(np.abs(poles.imag) < 1e-9):
        row("poles", ", ".join(f"{x.real:.4g}" for x in np.sort(poles.real)),
            "ω = 0.755, ζ = 0.728")
    else:
        show_pairs("pole pair", poles, [(0.755, 0.728)])
    row("transmission zeros", len(transmission_zeros(red2.sys)), 0)

    if args.plot is not None:
        plt = pyplot(args.plot)
        w = np.logspace(-2, 2, 600)
        fig, axes = plt.subplots(1, 3, figsize=(15, 4))
        ax = axes[0]
        ax.loglog(w, np.linalg.svd(g.freqresp(w), compute_uv=False), "k-")
        ax.loglog(w, np.linalg.svd(red4.sys.freqresp(w), compute_uv=False), "r--")
        ax.set_title("σ(G) (black, n = 6) and σ(G_4) (red, dashed)")
        ax.set_ylabel("in-lb / rad")
        ax = axes[1]
        its = np.array([k for k, _, _ in trace])
        svals = np.array([s[:3] for _, s, _ in trace])
        ax.semilogy(its, svals, ".-")
        ax.set_title("order 2: 3 largest weighted singular values")
        ax.set_xlabel("iteration")
        ax = axes[2]
        members = trace[-period:] if period else trace[-1:]
        for k, _, gr in members:
            ax.loglog(w, error_curve(g, gr, h2, w), label=f"iteration {k}")
        ax.axhline(1.0, color="k", lw=0.8)
        ax.set_title("order 2: σ_max[(G − G_r) G_r⁻¹ H_o]")
        ax.legend(fontsize=8)
        for ax in (axes[0], axes[2]):
            ax.set_xlabel("ω [rad/s]")
        for ax in axes:
            ax.grid(True, which="major", alpha=0.3)
        fig.subplots_adjust(left=0.06, right=0.98, bottom=0.13, top=0.9, wspace=0.25)
        finish(fig, args.plot)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
