"""The sign-function CARE (issue 14) against the Schur path and SLICOT SB02MD.

``python benches/bench_care_sign.py [--sizes 300 800] [--repeat 3]``

For the random CAREs of ``gramian.benchmarks.riccati_problem`` (3 inputs, a few
unstable modes, Q = CᵀC + I/100) this times, interleaved and best of N:

* ``sign``: ``solve_continuous_are(method='sign')`` (sign iteration, least
  squares, Newton step, the residual and closed-loop checks);
* ``schur``: ``solve_continuous_are(method='schur')`` (the path of today);
* ``sb02md``: SLICOT SB02MD through ``control.care(method='slycot')``.

It prints the sign iterations, the relative residuals of the three solutions
(numpy, the same formula for all), the ratios, and the CPU model and its vector
extensions. Pin the threads: ``RAYON_NUM_THREADS=2 OPENBLAS_NUM_THREADS=2``. On
a shared machine add ``--cpu`` for process CPU time (with one thread each) as
well as wall time.
"""

import argparse
import os
import time

import numpy as np
from bench_sign import cpu

from gramian import _core
from gramian.benchmarks import _care_residual, riccati_problem


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[300, 800])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--cpu", action="store_true", help="also report process CPU time")
    args = ap.parse_args()
    import control

    print(cpu())
    print(f"RAYON_NUM_THREADS={os.environ.get('RAYON_NUM_THREADS')} "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}; "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    clock = time.process_time if args.cpu else time.perf_counter
    print(f"{'n':>5} {'sign s':>8} {'schur s':>8} {'sb02md s':>9} {'sb02md/sign':>11} "
          f"{'sb02md/schur':>12} {'it':>3} {'res sign':>9} {'res schur':>9} {'res sb02md':>10}")
    for n in args.sizes:
        a, b, q, r = riccati_problem(n, np.random.default_rng(n))
        out = {}

        def ours(method):
            def run():
                out[method] = _core.solve_continuous_are_method(a, b, q, r, None, None, True, method)
            return run

        def sb02md():
            out["sb02md"] = control.care(a, b, q, r, method="slycot")[0]

        t = {name: [] for name in ("sign", "schur", "sb02md")}
        for _ in range(args.repeat):  # interleaved
            for name, fn in (("sign", ours("sign")), ("schur", ours("schur")), ("sb02md", sb02md)):
                t0 = clock()
                fn()
                t[name].append(clock() - t0)
        ts, tz, tm = (min(t[x]) for x in ("sign", "schur", "sb02md"))
        its = out["sign"][7]
        res = [_care_residual(a, b, q, r, x) for x in (out["sign"][0], out["schur"][0], out["sb02md"])]
        print(f"{n:5d} {ts:8.2f} {tz:8.2f} {tm:9.2f} {tm / ts:11.2f} {tm / tz:12.2f} {its:3d} "
              f"{res[0]:9.1e} {res[1]:9.1e} {res[2]:10.1e}")


if __name__ == "__main__":
    main()
