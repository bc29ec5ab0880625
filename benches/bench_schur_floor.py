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
from gramian import compensator_reduction, frequency_weighted_bt
from gramian import linalg as gl
from gramian.interconnect import closed_loop_weighting

import bench_compensator  # the problems and reference calls (benches/ is on sys.path)
import bench_weighted


def fwbt_problem():
    """bench_weighted.py's problem and its AB09ID call (Enns)."""
    g, wo, wi = bench_weighted.problem(400)

    def ours():
        frequency_weighted_bt(g, 20, input_weight=wi, output_weight=wo, method="enns",
                              equilibrate=False)

    return ("frequency_weighted_bt Enns, n = 400", lambda: bench_weighted.ab09id(g, wo, wi, 20, "S"),
            ours, [g.A])


def compensator_problem():
    """bench_compensator.py's problem and its SB16AD call."""
    g, k = bench_compensator.problem(200)

    def ours():
        compensator_reduction(g, k, 20, uncertainty="input")

    return ("compensator_reduction, n = 200 + 200", lambda: bench_compensator.sb16ad(g, k, 20),
            ours, [k.A, closed_loop_weighting(g, k).A])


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
