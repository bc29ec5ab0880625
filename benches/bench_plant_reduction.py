"""plant_reduction on the C5A wing (Enns thesis Table V.11): time per iteration.

``python benches/bench_plant_reduction.py [--repeat 5]``

Order 4 with ``H_o = I/(s+1)`` (converges) and order 2 with ``H_o = 0.1 I/(s+0.1)``
(a 3-cycle). Reported: the whole call divided by ``info['iterations']`` (setup,
the final E∞ and the cycle members' E∞ included), and one evaluation of ``f``
alone (projection, ``G_r⁻¹H_o``, spectral factor, weighted Gramian). The
reference is the same evaluation of ``f`` written with numpy/scipy (eigh,
Table IV.4 assembled with numpy, ``scipy.linalg.solve_continuous_are`` and
``solve_continuous_lyapunov``), timed interleaved; ratio = reference / gramian.
Nothing is asserted here (tests/test_plant_reduction.py checks the numbers).
Pin the threads: ``RAYON_NUM_THREADS=2 OPENBLAS_NUM_THREADS=2``.
"""

from __future__ import annotations

import argparse
import time

import gramian
import numpy as np
import scipy.linalg as sla
from gramian import examples
from gramian.plant import _Problem

def f_reference(f, g, h, u, r, ho, alpha=-1.0):
    """One evaluation of f with numpy/scipy only (Table IV.7, first-order rolloff)."""
    lam, v = np.linalg.eigh(u)
    w1 = v[:, ::-1][:, :r]
    a, b, c = w1.T @ f @ w1, w1.T @ g, h @ w1
    k = np.linalg.inv(c @ b)  # Table IV.4
    x = -k @ c @ (alpha * np.eye(r) - a)
    y = -k @ ho.C @ (alpha * np.eye(ho.n) - ho.A)
    aw = np.block([[a - b @ x, b @ y], [np.zeros((ho.n, r)), ho.A]])
    dw = k @ ho.C @ ho.B
    bw = np.vstack([b @ dw, ho.B])
    p = sla.solve_continuous_are(aw, bw, np.zeros_like(aw), np.eye(bw.shape[1]))
    bwm, cwm = bw, np.hstack([-x, y]) - dw @ bw.T @ p  # W₋ = (A − BK, B, C − DK, D)
    awm = aw - bw @ bw.T @ p
    nw, n = awm.shape[0], f.shape[0]
    ac = np.block([[awm, np.zeros((nw, n))], [g @ cwm, f]])
    bc = np.vstack([bwm, g @ dw])
    return sla.solve_continuous_lyapunov(ac, -bc @ bc.T)[nw:, nw:]


def main() -> None:
    """Time both C5A cases and print one line each."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    plant = examples.c5a_wing()
    for order, a in ((4, 1.0), (2, 0.1)):
        ho = examples.c5a_target(a)
        red = gramian.plant_reduction(plant, ho, order)
        problem = _Problem(plant, ho, "output", order)
        u = red.info["U"]
        f, g, h = problem.f, problem.g, problem.h
        best = {"call": np.inf, "f": np.inf, "ref": np.inf}
        for _ in range(args.repeat):
            t = time.perf_counter()
            r = gramian.plant_reduction(plant, ho, order)
            best["call"] = min(best["call"], (time.perf_counter() - t) / r.info["iterations"])
            t = time.perf_counter()
            for _ in range(20):
                gr, _lam = problem.reduced(u)
                u1 = problem.gramian(problem.weighting(gr))
            best["f"] = min(best["f"], (time.perf_counter() - t) / 20)
            t = time.perf_counter()
            for _ in range(20):
                u2 = f_reference(f, g, h, u, order, ho)
            best["ref"] = min(best["ref"], (time.perf_counter() - t) / 20)
        diff = np.linalg.norm(u1 - u2) / np.linalg.norm(u2)
        print(f"C5A order {order}: {r.info['iterations']} iterations, limit_cycle="
              f"{r.info['limit_cycle']}, E_inf={r.info['E_inf']:.4g}; per iteration "
              f"{1e3 * best['call']:.2f} ms (whole call), f alone {1e3 * best['f']:.2f} ms, "
              f"numpy/scipy f {1e3 * best['ref']:.2f} ms (ratio {best['ref'] / best['f']:.2f}), "
              f"|f - f_ref|/|f_ref| = {diff:.1e}")


if __name__ == "__main__":
    main()
