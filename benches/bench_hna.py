"""``hankel_norm_approximation`` on the Gramian route (issue 14) against SLICOT
``AB09CD`` (the ``ctrlsys`` package).

``python benches/bench_hna.py [--sizes 400 800 1600] [--order 10] [--repeat 3] [--schur]``
times, interleaved and best of N, on the random stable systems of
``benches/bench_bt_route.py`` (``gramian.benchmarks.stable_matrix``, 4 inputs
and outputs, the same seeds):

* ``ours``: ``hankel_norm_approximation(sys, r)`` (``solver='auto'``: the
  certified sign function from n = ``SIGN_MIN_ORDER`` on, Schur fallback; the
  all-pass construction runs on the balanced minimal realization, of order at
  most the factors' rank);
* ``ab09cd``: ``ctrlsys.ab09cd('C', 'N', 'F', ...)`` at the same order
  (``tol1 = tol2 = 0``: SLICOT's default minimal-order tolerance);
* with ``--schur`` also ``solver='schur'`` (the Schur path, AB09CD's algorithm).

It prints the CPU model and its AVX2 / AVX-512F flags, the times and the ratio
``ab09cd / ours``, the route, sign iterations and minimal order, the agreement
of the Hankel singular values with AB09CD's (largest relative difference over
the values ≥ 1e-10·σ₁), and the quality of both reduced models:
``‖G − G_r‖∞`` measured with numpy on a dense frequency grid refined around
its peaks (independent of ``gramian.hinf_norm``), next to σ_{r+1} (the lower
bound of every order-r approximation) and the bounds: ours (``error_bound``,
Glover's distinct tail sum plus the compression term) and AB09CD's documented
``2 Σ_{i>r} σᵢ``.

Both wall-clock and process CPU times are reported (best of N each). Pin the
threads (``RAYON_NUM_THREADS``, ``OPENBLAS_NUM_THREADS``): on a loaded machine
OpenBLAS with more threads than free cores spins and AB09CD slows down by a
factor 10; at one thread each (``RAYON_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1``)
the CPU-time ratio is the ratio of work, nearly independent of the load.
"""

import argparse
import os
import time

import numpy as np
from gramian import StateSpace, hankel_norm_approximation

from bench_bt_route import problem
from bench_sign import cpu


def once(fn):
    """Wall-clock and process CPU time of one call, and its result."""
    t, c = time.perf_counter(), time.process_time()
    out = fn()
    return (time.perf_counter() - t, time.process_time() - c), out


def ab09cd(a, b, c, d, order):
    import ctrlsys

    n, m, p = a.shape[0], b.shape[1], c.shape[0]
    f = [np.array(x, dtype=float, order="F", copy=True) for x in (a, b, c, d)]
    ar, br, cr, dr, nr, hsv, nmin, _, info = ctrlsys.ab09cd("C", "N", "F", n, m, p, order, *f,
                                                            0.0, 0.0)
    if info != 0:
        raise RuntimeError(f"AB09CD info = {info}")
    return StateSpace(ar[:nr, :nr], br[:nr], cr[:, :nr], dr), np.asarray(hsv), nmin


class Response:
    """``G(jω) = C (jωI − A)⁻¹ B + D`` by the eigendecomposition of ``A`` (numpy),
    checked against direct solves at a few frequencies."""

    def __init__(self, s):
        lam, v = np.linalg.eig(s.A)
        self.lam, self.cv, self.vb, self.d = lam, s.C @ v, np.linalg.solve(v, s.B), s.D
        w = np.array([1e-2, 1.0, 1e2])
        direct = np.stack([s.C @ np.linalg.solve(1j * x * np.eye(s.n) - s.A, s.B) + s.D for x in w])
        self.check = float(np.max(np.abs(self(w) - direct)) / np.max(np.abs(direct)))

    def __call__(self, w):
        w = np.asarray(w, dtype=float)
        resolvent = 1.0 / (1j * w[:, None] - self.lam[None, :])
        return np.einsum("ik,wk,kj->wij", self.cv, resolvent, self.vb) + self.d


def grid_hinf(g, gr, *, points=4000, peaks=6):
    """``max_ω σ_max(G(jω) − G_r(jω))`` on a log grid two decades beyond the pole
    magnitudes (plus ω = 0), its `peaks` largest local maxima refined by nested
    local grids to relative width 1e-10 (a lower bound of the H∞ norm, accurate at
    smooth peaks)."""
    mags = np.abs(np.concatenate([g.lam, gr.lam]))
    mags = mags[mags > 0]
    x = np.linspace(np.log(mags.min() / 100), np.log(mags.max() * 100), points)

    def sigma(xs):
        w = np.exp(xs)
        return np.linalg.svd(g(w) - gr(w), compute_uv=False)[:, 0]

    vals = sigma(x)
    best = max(float(vals.max()), float(np.linalg.norm(g([0.0])[0] - gr([0.0])[0], 2)))
    inner = np.flatnonzero((vals[1:-1] >= vals[:-2]) & (vals[1:-1] >= vals[2:])) + 1
    for i in inner[np.argsort(vals[inner])[::-1][:peaks]]:
        lo, hi = x[i - 1], x[i + 1]
        while hi - lo > 1e-10 * max(1.0, abs(lo)):
            xs = np.linspace(lo, hi, 9)
            vs = sigma(xs)
            k = int(np.argmax(vs))
            best = max(best, float(vs[k]))
            lo, hi = xs[max(k - 1, 0)], xs[min(k + 1, 8)]
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[400, 800])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--ports", type=int, default=4)
    ap.add_argument("--order", type=int, default=10)
    ap.add_argument("--schur", action="store_true", help="also time solver='schur'")
    args = ap.parse_args()
    print(cpu())
    print(f"RAYON_NUM_THREADS={os.environ.get('RAYON_NUM_THREADS')} "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")
    r = args.order
    print(f"{'n':>5} {'ours s':>7} {'ab09cd s':>8} {'ratio':>6} "
          f"{'ours cpu':>8} {'ab cpu':>7} {'cpu ratio':>9}"
          + (f" {'schur s':>7} {'ab09cd/schur':>12}" if args.schur else "")
          + f" {'route':>6} {'it':>3} {'nmin':>5} {'hsv rel':>8}")
    quality = []
    for n in args.sizes:
        a, b, c = problem(n, args.ports)
        d = np.zeros((c.shape[0], b.shape[1]))
        sys = StateSpace(a, b, c, d)
        solvers = ("auto", "schur") if args.schur else ("auto",)
        t = {k: [] for k in solvers + ("ab09cd",)}
        out = {}
        for _ in range(args.repeat):  # interleaved
            for solver in solvers:
                dt, out[solver] = once(lambda: hankel_norm_approximation(sys, r, solver=solver))
                t[solver].append(dt)
            dt, out["ab09cd"] = once(lambda: ab09cd(a, b, c, d, r))
            t["ab09cd"].append(dt)
        ours, (ref, ref_hsv, ref_nmin) = out["auto"], out["ab09cd"]
        ta, tr = (min(x[0] for x in t[k]) for k in ("auto", "ab09cd"))
        ca, cr = (min(x[1] for x in t[k]) for k in ("auto", "ab09cd"))
        keep = ref_hsv >= 1e-10 * ref_hsv[0]
        rel = float(np.max(np.abs(ours.hsv[: keep.sum()] - ref_hsv[keep]) / ref_hsv[keep]))
        info = ours.info
        line = f"{n:5d} {ta:7.3f} {tr:8.3f} {tr / ta:6.2f} {ca:8.3f} {cr:7.3f} {cr / ca:9.2f}"
        if args.schur:
            tz = min(x[0] for x in t["schur"])
            line += f" {tz:7.3f} {tr / tz:12.2f}"
        print(line + f" {info['gramian_method']:>6} {info.get('sign_iterations', 0):3d} "
              f"{info['minimal_order']:5d} {rel:8.1e}", flush=True)
        if info["gramian_fallback"]:
            print(f"      fallback: {info['gramian_fallback']}")
        g = Response(sys)
        e_ours = grid_hinf(g, Response(ours.sys))
        e_ref = grid_hinf(g, Response(ref))
        quality.append((n, ours.hsv[r], e_ours, e_ref, ours.error_bound, 2 * np.sum(ref_hsv[r:]),
                        info["compression_bound"], ref_nmin, g.check))
    print("\nH∞ error ‖G − G_r‖∞ on a dense grid (numpy, refined around the peaks)")
    print(f"{'n':>5} {'σ_r+1':>10} {'ours':>10} {'ab09cd':>10} {'ours/ab09cd':>11} "
          f"{'our bound':>10} {'2Σtail':>10} {'compr.':>8} {'ab nmin':>7} {'eig chk':>8}")
    for n, s, eo, er, bo, br, cb, nm, chk in quality:
        print(f"{n:5d} {s:10.4e} {eo:10.4e} {er:10.4e} {eo / er:11.6f} {bo:10.4e} {br:10.4e} "
              f"{cb:8.1e} {nm:7d} {chk:8.1e}")


if __name__ == "__main__":
    main()
