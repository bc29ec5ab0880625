"""Frequency-limited balanced truncation vs plain balanced truncation, interleaved.

``python benches/bench_limited.py [--n 500] [--repeat 3] [--order 20]``

Problem: a random stable system (``stable_matrix`` of the harness: non-normal,
eigenvalues with real part ≤ −0.5) with n states, 3 inputs and 3 outputs,
reduced to `order` states by the square-root method (no equilibration):
``balanced_truncation(sys, r, frequency_band=(1, 10))`` (one real Schur form,
two Schur–Parlett evaluations of ``S(ω)``, the Gramians, their eigenvalue
factorizations; the in-band error diagnostic ``info['band_error']`` on its
grid is included, and also reported on its own) against plain
``balanced_truncation(sys, r)`` with the default Gramian route
(``solver='auto'``, the sign iteration at this size) and with the Schur path
(``solver='schur'``). Best-of-N wall times, the three calls interleaved per
round so that load changes affect all; ratio = limited / plain (the issue's
target: within 3× of plain BT). Pin threads for comparable figures:
``RAYON_NUM_THREADS=2 OPENBLAS_NUM_THREADS=2``.
"""

import argparse
import time

import numpy as np
from gramian import StateSpace, balanced_truncation
from gramian.benchmarks import stable_matrix


def main(argv=None):
    """Time the three calls interleaved and print the ratios."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=500)
    parser.add_argument("--order", type=int, default=20)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)
    n = args.n
    sys = StateSpace(stable_matrix(n, rng), rng.standard_normal((n, 3)),
                     rng.standard_normal((3, n)))
    calls = {
        "limited": lambda: balanced_truncation(sys, args.order, frequency_band=(1.0, 10.0),
                                               equilibrate=False),
        "plain auto": lambda: balanced_truncation(sys, args.order, equilibrate=False),
        "plain schur": lambda: balanced_truncation(sys, args.order, equilibrate=False,
                                                   solver="schur"),
    }
    best = {k: np.inf for k in calls}
    last = {}
    for _ in range(args.repeat):
        for k, f in calls.items():
            t0 = time.perf_counter()
            last[k] = f()
            best[k] = min(best[k], time.perf_counter() - t0)
    info = last["limited"].info
    print(f"n = {n}, order {args.order}, best of {args.repeat}")
    for k in calls:
        print(f"  {k:12s} {best[k]:8.3f} s")
    print(f"  limited: gramians {info['time_gramians']:.3f} s, band-error diagnostic "
          f"{info['time_error']:.3f} s, band_error {info['band_error']:.3e}")
    print(f"  ratio limited / plain auto  = {best['limited'] / best['plain auto']:.2f}")
    print(f"  ratio limited / plain schur = {best['limited'] / best['plain schur']:.2f}")


if __name__ == "__main__":
    main()
