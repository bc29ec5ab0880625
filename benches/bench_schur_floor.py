"""The Schur-form floor of the issue-10 speed targets, against AB09ID and SB16AD.

``python benches/bench_schur_floor.py [--repeat 5]``

Every Schur-based route to the weighted Gramians (ours, SLICOT's) computes the real
Schur form of the plant's ``A`` (``frequency_weighted_bt``), or of the controller's
``A_K`` and the closed loop's ``A_w`` (``compensator_reduction``: the weight
``W = G (I + K G)⁻¹`` has the closed-loop poles). Those factorizations alone bound
the ratio a Schur-based implementation can reach:

    ratio ≤ t(reference) / t(our Schur forms of the same matrices).

This script times, on the problems of ``bench_weighted.py`` (n = 400, 4th-order
weights) and ``bench_compensator.py`` (n = 200 plant, n = 200 LQG controller),
interleaved and best of N: the reference call, our Schur forms
(``gramian.linalg.schur``), LAPACK's (``scipy.linalg.schur``, ``dgees``), our full
call, and prints that bound next to the ratio reached. Pin the threads:
``RAYON_NUM_THREADS=2 OPENBLAS_NUM_THREADS=2``; run on an idle machine (OpenBLAS
slows down far more than the Rust kernels when the cores are shared).
"""

import argparse
import os
import time

import numpy as np
import scipy.linalg as sl
from gramian import StateSpace, compensator_reduction, frequency_weighted_bt
from gramian import linalg as gl
from gramian.benchmarks import stable_matrix
from gramian.interconnect import closed_loop_weighting


def weight(k, ports, rng):
    """A random stable k-state weight with `ports` inputs and outputs (as bench_weighted)."""
    a = stable_matrix(k, rng) - 0.5 * np.eye(k)
    return StateSpace(a, rng.standard_normal((k, ports)), rng.standard_normal((ports, k)),
                      rng.standard_normal((ports, ports)))


def fwbt_problem():
    """bench_weighted.py's problem and its AB09ID call (Enns, square-root, no scaling)."""
    import ctrlsys

    rng = np.random.default_rng(0)
    n, m, p, nr = 400, 3, 3, 20
    g = StateSpace(stable_matrix(n, rng), rng.standard_normal((n, m)), rng.standard_normal((p, n)))
    wo, wi = weight(4, p, rng), weight(4, m, rng)
    f = np.asfortranarray

    def ref():
        out = ctrlsys.ab09id("C", "S", "S", "B", "B", "N", "F", n, m, p, wo.n, wo.p, wi.n, wi.m,
                             nr, 0.0, 0.0, 0.0, f(g.A), f(g.B), f(g.C), f(g.D), f(wo.A), f(wo.B),
                             f(wo.C), f(wo.D), f(wi.A), f(wi.B), f(wi.C), f(wi.D), 0.0, 0.0)
        assert out[14] == 0, out[14]

    def ours():
        frequency_weighted_bt(g, nr, input_weight=wi, output_weight=wo, method="enns",
                              equilibrate=False)

    return "frequency_weighted_bt Enns, n = 400", ref, ours, [g.A]


def compensator_problem():
    """bench_compensator.py's problem and its SB16AD call."""
    import ctrlsys

    rng = np.random.default_rng(0)
    n, m, p, nr = 200, 3, 3, 20
    a = stable_matrix(n, rng)
    b, c = rng.standard_normal((n, m)), rng.standard_normal((p, n))
    f_gain = b.T @ sl.solve_continuous_are(a, b, np.eye(n), np.eye(m))
    l_gain = sl.solve_continuous_are(a.T, c.T, np.eye(n), np.eye(p)) @ c.T
    g = StateSpace(a, b, c)
    k = StateSpace(a - b @ f_gain - l_gain @ c, l_gain, f_gain, np.zeros((m, p)))
    f = np.asfortranarray

    def ref():
        out = ctrlsys.sb16ad("C", "S", "S", "B", "I", "N", "F", n, m, p, n, nr, 0.0,
                             f(g.A), f(g.B), f(g.C), f(g.D), f(k.A), f(-k.B), f(k.C), f(-k.D),
                             0.0, 0.0)
        assert out[8] == 0, out[8]

    def ours():
        compensator_reduction(g, k, nr, uncertainty="input")

    return ("compensator_reduction, n = 200 + 200", ref, ours,
            [k.A, closed_loop_weighting(g, k).A])


def main(argv=None):
    """Time every side interleaved and print one line per target."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    print(f"load average {os.getloadavg()[0]:.2f}")
    print(f"{'target':<38}{'ref s':>8}{'our Schur s':>13}{'LAPACK Schur s':>16}"
          f"{'bound':>8}{'ours s':>9}{'ratio':>8}")
    for name, ref, ours, matrices in (fwbt_problem(), compensator_problem()):
        sides = {
            "ref": ref,
            "schur": lambda: [gl.schur(x) for x in matrices],
            "lapack": lambda: [sl.schur(x) for x in matrices],
            "ours": ours,
        }
        best = dict.fromkeys(sides, np.inf)
        for _ in range(args.repeat):
            for key, fn in sides.items():
                t0 = time.perf_counter()
                fn()
                best[key] = min(best[key], time.perf_counter() - t0)
        print(f"{name:<38}{best['ref']:>8.3f}{best['schur']:>13.3f}{best['lapack']:>16.3f}"
              f"{best['ref'] / best['schur']:>8.2f}{best['ours']:>9.3f}"
              f"{best['ref'] / best['ours']:>8.2f}", flush=True)
    print(f"load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
