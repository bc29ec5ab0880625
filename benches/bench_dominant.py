"""dominant_pole_truncation against one real Schur form of A (issue 11's target: ≤ 1.5×).

n = 1000, order 20, a random stable system with 2 inputs and 2 outputs; both
timings in the same run (best of `--repeat`). Usage: python benches/bench_dominant.py
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import gramian


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--n", type=int, default=1000)
    parser.add_argument("--order", type=int, default=20)
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args()
    rng = np.random.default_rng(1)
    n = args.n
    a = rng.standard_normal((n, n)) / np.sqrt(n) - 1.5 * np.eye(n)
    b, c = rng.standard_normal((n, 2)), rng.standard_normal((2, n))

    def best(f) -> float:
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            f()
            times.append(time.perf_counter() - t0)
        return min(times)

    t_schur = best(lambda: gramian.linalg.schur(a))
    t_dom = best(lambda: gramian.dominant_pole_truncation((a, b, c), args.order))
    print(f"n = {n}, order {args.order}: schur {t_schur:.3f} s, dominant_pole_truncation "
          f"{t_dom:.3f} s, ratio {t_dom / t_schur:.2f} (target <= 1.5)")


if __name__ == "__main__":
    main()
