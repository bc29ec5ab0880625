"""Modal truncation against one real Schur form of A (issue 11 speed target: ≤ 1.5×).

``python benches/bench_modal.py [--n 1000] [--order 20] [--repeat 3]``

The problem: a random stable n-state system with ten real poles and lightly damped
complex pairs behind a random (non-orthogonal) similarity, 2 inputs, 2 outputs.
Times, interleaved and best of N: ``gramian.linalg.schur(A)`` (the floor every
Schur-based modal method pays), ``modal_truncation(sys, order)`` with
``select='dominance'`` (Schur form + complete block diagonalization for the
residues + reordering + split) and ``select='slowest'`` (Schur form + reordering +
split), and prints the ratios. Pin the threads (``RAYON_NUM_THREADS=2``).
"""

import argparse
import time

import numpy as np

import gramian
from gramian import linalg as gl


def problem(n: int, seed: int = 0) -> gramian.StateSpace:
    rng = np.random.default_rng(seed)
    pairs = n // 2 - 5  # ten real poles; order 20 then never splits a pair
    real = n - 2 * pairs
    j = np.zeros((n, n))
    j[np.arange(real), np.arange(real)] = -rng.uniform(0.1, 100.0, real)
    w = rng.uniform(0.5, 200.0, pairs)
    s = -0.02 * w
    for k in range(pairs):
        i = real + 2 * k
        j[i:i + 2, i:i + 2] = [[s[k], w[k]], [-w[k], s[k]]]
    v = rng.standard_normal((n, n)) / np.sqrt(n) + np.eye(n)
    a = v @ j @ np.linalg.inv(v)
    return gramian.StateSpace(a, rng.standard_normal((n, 2)), rng.standard_normal((2, n)))


def best(f, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--order", type=int, default=20)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    sys = problem(args.n)
    def fit(select):
        """`order`, or `order + 1` where `order` would split a complex pair."""
        try:
            gramian.modal_truncation(sys, args.order, select=select)
            return args.order
        except ValueError:
            return args.order + 1

    r_dom, r_slow = fit("dominance"), fit("slowest")
    sides = {
        "schur(A)": lambda: gl.schur(sys.A),
        f"dominance r={r_dom}": lambda: gramian.modal_truncation(sys, r_dom),
        f"slowest r={r_slow}": lambda: gramian.modal_truncation(sys, r_slow, select="slowest"),
    }
    t = {k: [] for k in sides}
    for _ in range(args.repeat):  # interleaved
        for k, f in sides.items():
            t[k].append(best(f, 1))
    floor = min(t["schur(A)"])
    print(f"n = {args.n}, order {args.order}, best of {args.repeat}")
    for k, v in t.items():
        print(f"  {k:18s} {min(v):8.3f} s   ratio {min(v) / floor:5.2f}")


if __name__ == "__main__":
    main()
