"""Compensator reduction (Enns Table IV.1) vs SLICOT SB16AD (ctrlsys), interleaved.

``python benches/bench_compensator.py [--n 200] [--repeat 3]``

Problem: a random stable plant (``stable_matrix`` of the harness) with n states,
3 inputs and 3 outputs, and its n-state LQG controller (scipy's CARE, unit
weights), so the loop ``u = −K y`` is stable; the controller is reduced to order
20 with the closed-loop weighting ``W = G (I + K G)⁻¹`` on the input side
(``uncertainty='input'``, SB16AD ``WEIGHT = 'I'`` with ``K_s = −K`` because SLICOT
closes the loop as ``u = +K_s y``), Enns' Gramians (``JOBC = JOBO = 'S'``),
square-root BT, no equilibration, the default Gramian route (``solver='auto'``:
the loop identity, Enns' ``P`` as the controller block of the 400-state loop's
Gramian on the loop's Schur form, which is computed anyway;
``--solver sign`` times the sign iteration on the 600-state cascade instead). Our timing is the whole public call, which
also computes ``info['E_inf']`` (an L∞ norm SB16AD does not compute) and the
closed-loop poles of the loop with ``K_r``. The like-for-like part (what SB16AD
does: the loop, its Schur form and poles, the weighted Gramians and the
truncation) is ``info['time_loop'] + info['time_reduction']`` of the SAME
timed call (column ``red. part``, best over the repeats; the remaining columns
``E_inf s`` and ``poles s`` are the rest of the call). ``fwbt s`` times
``frequency_weighted_bt`` with the weighting as input weight (the general
cascade path, no loop identity), and the real Schur form of the 400-state
closed-loop matrix ``A_w`` is the yardstick (the call computes it once; ``×Schur`` =
our full call / that time, meaningful also on a loaded machine). Best-of-N wall
times, both sides interleaved; ratio = SB16AD time / gramian time (> 1: gramian
is faster). Accuracy: largest relative difference of the weighted Hankel singular
values above 1e-8·σ₁ (as in the issue). Pin the threads:
``RAYON_NUM_THREADS=2 OPENBLAS_NUM_THREADS=2``.
"""

import argparse
import time

import numpy as np
import scipy.linalg as sl
from gramian import StateSpace, compensator_reduction, frequency_weighted_bt
from gramian.benchmarks import stable_matrix
from gramian.interconnect import closed_loop_weighting
from gramian.linalg import schur


def problem(n):
    """The plant (n states, 3 × 3) and its n-state LQG controller (scipy's CARE)."""
    rng = np.random.default_rng(0)
    m = p = 3
    a = stable_matrix(n, rng)
    b, c = rng.standard_normal((n, m)), rng.standard_normal((p, n))
    f_gain = b.T @ sl.solve_continuous_are(a, b, np.eye(n), np.eye(m))
    l_gain = sl.solve_continuous_are(a.T, c.T, np.eye(n), np.eye(p)) @ c.T
    g = StateSpace(a, b, c)
    return g, StateSpace(a - b @ f_gain - l_gain @ c, l_gain, f_gain, np.zeros((m, p)))


def sb16ad(g, k, nr):
    """SB16AD's weighted Hankel singular values of K (input weighting, K_s = −K)."""
    import ctrlsys

    f = np.asfortranarray
    out = ctrlsys.sb16ad("C", "S", "S", "B", "I", "N", "F", g.n, g.m, g.p, k.n, nr, 0.0,
                         f(g.A), f(g.B), f(g.C), f(g.D), f(k.A), f(-k.B), f(k.C), f(-k.D),
                         0.0, 0.0)
    assert out[8] == 0, out[8]
    return np.asarray(out[6][: out[5]])


def main(argv=None):
    """Time both sides interleaved and print one line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=200)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--solver", default="auto", choices=("auto", "schur", "sign"))
    args = parser.parse_args(argv)
    n, nr = args.n, 20
    g, k = problem(n)

    def ours():
        return compensator_reduction(g, k, nr, uncertainty="input", solver=args.solver)

    def fwbt():  # the weighting and the general weighted BT (cascade), no E_inf
        return frequency_weighted_bt(k, nr, input_weight=closed_loop_weighting(g, k),
                                     solver=args.solver)

    a_w = closed_loop_weighting(g, k).A
    best = {key: np.inf for key in ("ours", "ref", "fwbt", "schur", "part", "einf", "poles")}
    outs = {}
    for _ in range(args.repeat):
        for name, fn in (("ours", ours), ("ref", lambda: sb16ad(g, k, nr)), ("fwbt", fwbt),
                         ("schur", lambda: schur(a_w))):
            t0 = time.perf_counter()
            outs[name] = fn()
            best[name] = min(best[name], time.perf_counter() - t0)
        info = outs["ours"].info
        best["part"] = min(best["part"], info["time_loop"] + info["time_reduction"])
        best["einf"] = min(best["einf"], info["time_E_inf"])
        best["poles"] = min(best["poles"], info["time_closed_loop_poles"])
    red, ref = outs["ours"], outs["ref"]
    keep = ref > 1e-8 * ref[0]
    diff = float(np.max(np.abs(red.hsv[keep] - ref[keep]) / ref[keep]))
    print(f"route: {red.info['gramian_method']}, loop identity: {red.info['loop_identity']}")
    print(f"{'n':>6}{'gramian s':>11}{'SB16AD s':>10}{'ratio':>8}{'red. part s':>13}"
          f"{'ratio':>8}{'E_inf s':>9}{'poles s':>9}{'fwbt s':>8}{'Schur s':>9}"
          f"{'hsv rel diff':>14}{'E_inf':>10}{'×Schur':>8}")
    print(f"{n:>6}{best['ours']:>11.3f}{best['ref']:>10.3f}{best['ref'] / best['ours']:>8.2f}"
          f"{best['part']:>13.3f}{best['ref'] / best['part']:>8.2f}{best['einf']:>9.3f}"
          f"{best['poles']:>9.3f}{best['fwbt']:>8.3f}{best['schur']:>9.3f}{diff:>14.1e}"
          f"{red.info['E_inf']:>10.2e}{best['ours'] / best['schur']:>8.2f}", flush=True)


if __name__ == "__main__":
    main()
