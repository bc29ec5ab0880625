"""``balanced_truncation`` by the Gramian route (issue 14): ``solver='auto'``
(certified sign function, Schur fallback) against ``solver='schur'`` and SLICOT
``AB09AD`` (slycot).

``python benches/bench_bt_route.py [--sizes 400 800] [--order 10] [--repeat 3]``
times, interleaved and best of N, on random stable systems
(``gramian.benchmarks.stable_matrix``, 4 inputs and outputs):

* ``auto``: ``balanced_truncation(sys, r, solver='auto')``;
* ``schur``: ``balanced_truncation(sys, r, solver='schur')``;
* ``ab09ad``: ``slycot.ab09ad('C', 'B', 'N', ...)`` at the same order.

and prints the ratios, the route taken, the sign iterations and the agreement
of the Hankel singular values with AB09AD (largest relative difference over the
values ≥ 1e-10·σ₁, and the largest difference relative to σ₁).

``--discrete`` instead runs the discrete-time case: the bilinear transform
``(I + A/2)(I − A/2)⁻¹`` of the same random matrices (``benches/bench_smith.py``'s
``tustin``), ``auto`` (the certified squared Smith iteration, Schur fallback)
and ``schur`` against ``slycot.ab09ad('D', 'B', 'N', ...)``.

``--growth [--sizes 500 1000 2000 4000] [--growth-ref-max 2000]`` instead times
``balanced_truncation(sys, r, solver='auto')`` alone over the sizes (AB09AD beside
it up to ``--growth-ref-max``), prints the exponent ``k`` of the least-squares fit
``time ∝ nᵏ`` and the peak extra memory of each run (the rise of the peak resident
set size ``VmHWM`` over the resident size before the call, after resetting the
peak through ``/proc/self/clear_refs``; Linux) in multiples of ``n²`` doubles.

``--crossover [--sizes 50 100 150 200 300]`` instead times the balancing step
alone (``_core.Balancer`` with ``solver='sign'`` and ``'schur'``), the
measurement behind the core's ``SIGN_MIN_ORDER``.

Pin the threads: ``RAYON_NUM_THREADS=2 OPENBLAS_NUM_THREADS=2``.
"""

import argparse
import os
import time

import numpy as np
from gramian import StateSpace, _core, balanced_truncation
from gramian.benchmarks import stable_matrix

from bench_sign import cpu


def once(fn):
    t = time.perf_counter()
    out = fn()
    return time.perf_counter() - t, out


def problem(n, ports, discrete=False):
    rng = np.random.default_rng(n)
    a = stable_matrix(n, rng)
    if discrete:
        eye = np.eye(n)
        a = np.linalg.solve((eye - a / 2).T, (eye + a / 2).T).T
    return a, rng.standard_normal((n, ports)), rng.standard_normal((ports, n))


def crossover(args):
    print(f"{'n':>5} {'sign s':>8} {'schur s':>8} {'sign/schur':>10} {'it':>3}")
    for n in args.sizes:
        a, b, c = problem(n, args.ports)
        d = np.zeros((c.shape[0], b.shape[1]))
        t = {"sign": [], "schur": []}
        routes = {}
        try:
            for _ in range(args.repeat):
                for solver in t:
                    dt, bal = once(lambda: _core.Balancer(a, b, c, d, False, solver))
                    t[solver].append(dt)
                    routes[solver] = bal.route()
        except np.linalg.LinAlgError as exc:  # not certified (e.g. the rank limit at small n)
            print(f"{n:5d} sign not certified: {exc}")
            continue
        ts, tz = min(t["sign"]), min(t["schur"])
        print(f"{n:5d} {ts:8.4f} {tz:8.4f} {ts / tz:10.2f} {routes['sign'].get('sign_iterations', 0):3d}")


def _status_kib(key):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1])
    raise KeyError(key)


def peak_extra_bytes(fn):
    """Run `fn` once; return (its result, the rise of the peak RSS in bytes) or
    (result, None) where the peak cannot be reset."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")  # reset VmHWM to the current RSS
        base = _status_kib("VmRSS")
    except OSError:
        return fn(), None
    out = fn()
    return out, 1024 * (_status_kib("VmHWM") - base)


def growth(args):
    import slycot

    print(f"{'n':>5} {'auto s':>8} {'ab09ad s':>9} {'ab09ad/auto':>11} {'route':>6} {'it':>3} "
          f"{'peak extra / n² doubles':>24}")
    sizes, times = [], []
    for n in args.sizes:
        a, b, c = problem(n, args.ports)
        m, p = b.shape[1], c.shape[0]
        sys = StateSpace(a, b, c, np.zeros((p, m)))
        t, tr, extra = [], [], []
        for _ in range(args.repeat):  # interleaved
            t0 = time.perf_counter()
            red, grown = peak_extra_bytes(lambda: balanced_truncation(sys, args.order, solver="auto"))
            t.append(time.perf_counter() - t0)
            extra.append(grown)
            if n <= args.growth_ref_max:
                dt, _ = once(lambda: slycot.ab09ad("C", "B", "N", n, m, p, a.copy(), b.copy(), c.copy(),
                                                   nr=args.order, tol=0.0))
                tr.append(dt)
        ta = min(t)
        sizes.append(n)
        times.append(ta)
        mem = "n/a" if None in extra else f"{max(extra) / (8.0 * n * n):.1f}"
        ref = f"{min(tr):9.3f} {min(tr) / ta:11.2f}" if tr else f"{'-':>9} {'-':>11}"
        print(f"{n:5d} {ta:8.3f} {ref} {red.info['gramian_method']:>6} "
              f"{red.info.get('sign_iterations', 0):3d} {mem:>24}", flush=True)
    if len(sizes) >= 2:
        k = np.polyfit(np.log(sizes), np.log(times), 1)[0]
        print(f"fitted exponent: time ∝ n^{k:.2f} over n = {sizes[0]}..{sizes[-1]}")


def bt(args):
    import slycot

    hdr = (f"{'n':>5} {'auto s':>8} {'schur s':>8} {'ab09ad s':>9} {'ab09ad/auto':>11} "
           f"{'ab09ad/schur':>12} {'route':>6} {'it':>3} {'hsv rel':>8} {'hsv /σ1':>8}")
    print(hdr)
    for n in args.sizes:
        a, b, c = problem(n, args.ports, args.discrete)
        m, p = b.shape[1], c.shape[0]
        dico = "D" if args.discrete else "C"
        sys = StateSpace(a, b, c, np.zeros((p, m)), dt=1.0 if args.discrete else None)
        t = {"auto": [], "schur": [], "ab09ad": []}
        out = {}
        for _ in range(args.repeat):  # interleaved
            for solver in ("auto", "schur"):
                dt, out[solver] = once(lambda: balanced_truncation(sys, args.order, solver=solver))
                t[solver].append(dt)
            dt, res = once(lambda: slycot.ab09ad(dico, "B", "N", n, m, p, a.copy(), b.copy(), c.copy(),
                                                 nr=args.order, tol=0.0))
            t["ab09ad"].append(dt)
            out["ab09ad"] = np.asarray(res[-1])
        ta, tz, tr = (min(t[x]) for x in ("auto", "schur", "ab09ad"))
        red, ref = out["auto"], out["ab09ad"]
        keep = ref >= 1e-10 * ref[0]
        diff = np.abs(red.hsv[: keep.sum()] - ref[keep])
        rel, abs1 = np.max(diff / ref[keep]), np.max(diff) / ref[0]
        print(f"{n:5d} {ta:8.3f} {tz:8.3f} {tr:9.3f} {tr / ta:11.2f} {tr / tz:12.2f} "
              f"{red.info['gramian_method']:>6} {red.info.get('sign_iterations', red.info.get('smith_iterations', 0)):3d} "
              f"{rel:8.1e} {abs1:8.1e}")
        if red.info["gramian_fallback"]:
            print(f"      fallback: {red.info['gramian_fallback']}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=None)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--ports", type=int, default=4)
    ap.add_argument("--order", type=int, default=10)
    ap.add_argument("--crossover", action="store_true")
    ap.add_argument("--discrete", action="store_true")
    ap.add_argument("--growth", action="store_true")
    ap.add_argument("--growth-ref-max", type=int, default=2000)
    args = ap.parse_args()
    print(cpu())
    print(f"RAYON_NUM_THREADS={os.environ.get('RAYON_NUM_THREADS')} "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")
    if args.growth:
        args.sizes = args.sizes or [500, 1000, 2000, 4000]
        growth(args)
    elif args.crossover:
        args.sizes = args.sizes or [50, 100, 150, 200, 300]
        crossover(args)
    else:
        args.sizes = args.sizes or [400, 800]
        bt(args)


if __name__ == "__main__":
    main()
