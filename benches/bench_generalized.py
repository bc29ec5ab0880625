"""Generalized Stein solver (issue 12) against scipy baselines.

``python benches/bench_generalized.py [--n 500] [--n-baseline 300] [--n-kron 60] [--repeat 1]``

Random ``A`` (Gaussian, spectral radius 0.5) and two ``Nᵢ`` of moderate norm
(``‖Nᵢ‖₂ ≈ 0.3``), ``Q = B Bᵀ`` with 2 columns. Times, best of ``--repeat``:

* ``ours``: :func:`gramian.linalg.solve_generalized_stein` (one Schur form, fixed
  point on the triangular Stein kernel, power-iteration existence check, the
  final residual check), at the default tolerance 1e-13;
* ``dlyap``: one ordinary ``scipy.linalg.solve_discrete_lyapunov`` of the same A
  (issue target: ours ≤ 5× this at n = 500);
* ``fixed point``: ``X_{k+1} = dlyap(A, Q + Σ Nᵢ X_k Nᵢᵀ)`` with scipy at every step,
  same stopping rule (relative residual ≤ 1e-13) at ``--n-baseline`` (target ≥ 10×);
* ``kron``: the dense n²×n² solve at ``--n-kron`` (target ≥ 50×).

Also the peak extra resident memory of our solve in multiples of n² doubles
(Linux ``/proc/self/clear_refs``). Pin threads for comparable numbers:
``RAYON_NUM_THREADS=2 OPENBLAS_NUM_THREADS=2``.
"""

import argparse
import time

import numpy as np
import scipy.linalg as sla

from gramian.linalg import solve_generalized_stein


def problem(n, rng):
    a = rng.standard_normal((n, n))
    a *= 0.5 / np.max(np.abs(np.linalg.eigvals(a)))
    ns = [rng.standard_normal((n, n)) * (0.3 / (2 * np.sqrt(n))) for _ in range(2)]
    b = rng.standard_normal((n, 2))
    return a, ns, b @ b.T


def residual(a, ns, q, x):
    r = a @ x @ a.T + sum(m @ x @ m.T for m in ns) - x + q
    return np.linalg.norm(r) / (np.linalg.norm(q) + np.linalg.norm(x))


def scipy_fixed_point(a, ns, q, tol=1e-13, max_iter=1000):
    x = np.zeros_like(q)
    for k in range(1, max_iter + 1):
        x = sla.solve_discrete_lyapunov(a, q + sum(m @ x @ m.T for m in ns))
        x = (x + x.T) / 2
        if residual(a, ns, q, x) <= tol:
            return x, k
    raise RuntimeError("scipy fixed point did not converge")


def kron_solve(a, ns, q):
    n = a.shape[0]
    g = np.kron(a, a) + sum(np.kron(m, m) for m in ns) - np.eye(n * n)
    return np.linalg.solve(g, -q.reshape(-1)).reshape(n, n)


def best(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def peak_extra_bytes(fn):
    def kib(key):
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith(key + ":"):
                    return int(line.split()[1])
        raise KeyError(key)

    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        base = kib("VmRSS")
    except OSError:
        return fn(), None
    out = fn()
    return out, 1024 * (kib("VmHWM") - base)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument("--n-baseline", type=int, default=300)
    ap.add_argument("--n-kron", type=int, default=60)
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    rng = np.random.default_rng(12)

    a, ns, q = problem(args.n, rng)
    t_ours, (x, info) = best(lambda: solve_generalized_stein(a, ns, q, return_info=True), args.repeat)
    t_dlyap, _ = best(lambda: sla.solve_discrete_lyapunov(a, q), args.repeat)
    print(f"n = {args.n}: ours {t_ours:.3f} s ({info['iterations']} steps, residual {info['residual']:.1e}, "
          f"our check {residual(a, ns, q, x):.1e}, rho(L^-1 Pi) ≈ {info['spectral_radius']:.3f}); "
          f"one scipy dlyap {t_dlyap:.3f} s; ratio ours/dlyap = {t_ours / t_dlyap:.2f} (target ≤ 5)")
    _, grown = peak_extra_bytes(lambda: solve_generalized_stein(a, ns, q))
    if grown is not None:
        print(f"  peak extra memory: {grown / (8 * args.n ** 2):.1f} n² doubles")

    a, ns, q = problem(args.n_baseline, rng)
    t_ours, x = best(lambda: solve_generalized_stein(a, ns, q), args.repeat)
    t_fp, (xf, k) = best(lambda: scipy_fixed_point(a, ns, q), args.repeat)
    print(f"n = {args.n_baseline}: ours {t_ours:.3f} s, scipy fixed point {t_fp:.3f} s ({k} steps); "
          f"speed-up {t_fp / t_ours:.1f}x (target ≥ 10); agreement {np.linalg.norm(x - xf) / np.linalg.norm(xf):.1e}")

    a, ns, q = problem(args.n_kron, rng)
    t_ours, x = best(lambda: solve_generalized_stein(a, ns, q), max(args.repeat, 3))
    t_kr, xk = best(lambda: kron_solve(a, ns, q), 1)
    print(f"n = {args.n_kron}: ours {t_ours:.4f} s, Kronecker solve {t_kr:.3f} s; "
          f"speed-up {t_kr / t_ours:.0f}x (target ≥ 50); agreement {np.linalg.norm(x - xk) / np.linalg.norm(xk):.1e}")


if __name__ == "__main__":
    main()
