"""Frequency-weighted balanced truncation vs SLICOT AB09ID (ctrlsys), interleaved.

``python benches/bench_weighted.py [--n 400] [--repeat 5]``

Problem: a random stable plant (``stable_matrix`` of the harness: non-normal,
eigenvalues with real part ≤ −0.5) with n states, 3 inputs and 3 outputs, and
random stable 4th-order weights on both sides (3×3 transfer matrices), reduced to
order 20 by the square-root method (AB09ID ``JOB = 'B'``, no equilibration) with
Enns' Gramians (``JOBC = JOBO = 'S'``) by the default route (``solver='auto'``:
the certified sign iteration on the 408-state cascade ``W_o·G·W_i``) and by the
Schur path (``solver='schur'``), and with the enhanced ones (``'E'``, always the
Schur path); the ``route`` column is ``info['gramian_method']``.
Timings are best-of-N wall times, gramian and AB09ID timed interleaved (one run
of each per round, so that a change of machine load affects both); ratio =
AB09ID time / gramian time (> 1: gramian is faster). Accuracy: the largest
relative difference of the weighted Hankel singular values above 1e-10·σ₁ to
AB09ID's. ``×Schur``: our time over that of the real Schur form of the plant's ``A``
(the yardstick; the call computes it once). Pin the threads for comparable figures:
``RAYON_NUM_THREADS=2 OPENBLAS_NUM_THREADS=2``.
"""

import argparse
import time

import numpy as np
from gramian import StateSpace, frequency_weighted_bt
from gramian.benchmarks import stable_matrix
from gramian.linalg import schur


def weight(k, ports, rng):
    """Return a random stable k-state weight with `ports` inputs and outputs."""
    a = stable_matrix(k, rng) - 0.5 * np.eye(k)
    return StateSpace(a, rng.standard_normal((k, ports)), rng.standard_normal((ports, k)),
                      rng.standard_normal((ports, ports)))


def problem(n):
    """The plant (n states, 3 × 3) and the 4th-order output and input weights."""
    rng = np.random.default_rng(0)
    g = StateSpace(stable_matrix(n, rng), rng.standard_normal((n, 3)), rng.standard_normal((3, n)))
    return g, weight(4, 3, rng), weight(4, 3, rng)


def ab09id(g, wo, wi, nr, job):
    """AB09ID's weighted Hankel singular values (square-root BT, no scaling, JOBC = JOBO = job)."""
    import ctrlsys

    f = np.asfortranarray
    out = ctrlsys.ab09id("C", job, job, "B", "B", "N", "F", g.n, g.m, g.p, wo.n, wo.p, wi.n, wi.m,
                         nr, 0.0, 0.0, 0.0, f(g.A), f(g.B), f(g.C), f(g.D), f(wo.A), f(wo.B),
                         f(wo.C), f(wo.D), f(wi.A), f(wi.B), f(wi.C), f(wi.D), 0.0, 0.0)
    assert out[14] == 0, out[14]
    return np.asarray(out[11][:g.n])


def main(argv=None):
    """Time both sides interleaved and print one line per method."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=400)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    n, nr = args.n, 20
    g, wo, wi = problem(n)

    print(f"{'method':<10}{'route':>7}{'n':>6}  {'gramian s':>10}{'AB09ID s':>10}{'ratio':>8}"
          f"{'hsv rel diff':>14}{'×Schur':>8}")
    for method, job, solver in (("enns", "S", "auto"), ("enns", "S", "schur"),
                                ("enhanced", "E", "auto")):
        ours = lambda: frequency_weighted_bt(g, nr, input_weight=wi, output_weight=wo,  # noqa: E731
                                             method=method, equilibrate=False, solver=solver)
        best = {"ours": np.inf, "ref": np.inf, "schur": np.inf}
        outs = {}
        for _ in range(args.repeat):
            for name, fn in (("ours", ours), ("ref", lambda: ab09id(g, wo, wi, nr, job)),
                             ("schur", lambda: schur(g.A))):
                t0 = time.perf_counter()
                outs[name] = fn()
                best[name] = min(best[name], time.perf_counter() - t0)
        ref = outs["ref"]
        keep = ref > 1e-10 * ref[0]
        diff = float(np.max(np.abs(outs["ours"].hsv[keep] - ref[keep]) / ref[keep]))
        route = outs["ours"].info["gramian_method"]
        print(f"{method:<10}{route:>7}{n:>6}  {best['ours']:>10.3f}{best['ref']:>10.3f}"
              f"{best['ref'] / best['ours']:>8.2f}{diff:>14.1e}"
              f"{best['ours'] / best['schur']:>8.2f}", flush=True)


if __name__ == "__main__":
    main()
