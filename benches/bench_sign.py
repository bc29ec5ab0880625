"""The sign-function Gramian factors (issue 14) against the Schur paths.

``python benches/bench_sign.py [--sizes 400 800] [--repeat 3]``

For random stable systems (``gramian.benchmarks.stable_matrix``, 4 inputs and
outputs) this times, interleaved and best of N:

* ``sign``: ``_core.gramian_factors_sign`` (both factors, certified);
* ``hammarling``: ``gramian.linalg.lyapunov_factor`` twice (two Schur forms);
* ``ab09ad``: SLICOT's Hankel singular values (slycot ``ab09ad``, one Schur form,
  ``SB03OU`` twice, the SVD), the reference of the issue's targets;
* ``schur``: one ``gramian.linalg.schur`` of the same ``A`` (the floor of every
  Schur-based route; on a shared machine the ratios to it are steadier than the
  absolute times).

It prints the iterations, factor ranks, residuals and the HSV agreement with
AB09AD (values ≥ 1e-10·σ₁, relative), and the CPU model and its vector
extensions. Pin the threads: ``RAYON_NUM_THREADS=2 OPENBLAS_NUM_THREADS=2``.
"""

import argparse
import os
import subprocess
import time

import numpy as np
from gramian import _core
from gramian import linalg as gl
from gramian.benchmarks import stable_matrix


def cpu():
    """The CPU model name and whether it has AVX2 / AVX-512 (from lscpu)."""
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return "unknown CPU"
    model = next((ln.split(":", 1)[1].strip() for ln in out.splitlines() if ln.startswith("Model name")), "?")
    flags = next((ln.split(":", 1)[1].split() for ln in out.splitlines() if ln.startswith("Flags")), [])
    return f"{model}; avx2: {'avx2' in flags}; avx512f: {'avx512f' in flags}"


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[400, 800])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--ports", type=int, default=4)
    args = ap.parse_args()
    import slycot

    print(cpu())
    print(f"RAYON_NUM_THREADS={os.environ.get('RAYON_NUM_THREADS')} "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")
    hdr = (f"{'n':>5} {'sign s':>8} {'hamm s':>8} {'ab09ad s':>9} {'schur s':>8} "
           f"{'ab09ad/sign':>11} {'hamm/sign':>9} {'sign/schur':>10} {'it':>3} {'ranks':>9} "
           f"{'resid':>8} {'hsv err':>8}")
    print(hdr)
    for n in args.sizes:
        rng = np.random.default_rng(n)
        k = args.ports
        a = stable_matrix(n, rng)
        b = rng.standard_normal((n, k))
        c = rng.standard_normal((k, n))
        out = {}

        def sign():
            out["sign"] = _core.gramian_factors_sign(a, b, c)

        def hamm():
            gl.lyapunov_factor(a, b)
            gl.lyapunov_factor(a.T, c.T)

        def ab09ad():
            *_, hsv = slycot.ab09ad("C", "B", "N", n, k, k, a.copy(), b.copy(), c.copy(), nr=1, tol=0.0)
            out["ref"] = np.asarray(hsv)

        def schur():
            gl.schur(a)

        t = {name: [] for name in ("sign", "hamm", "ab09ad", "schur")}
        for _ in range(args.repeat):  # interleaved
            for name, fn in (("sign", sign), ("hamm", hamm), ("ab09ad", ab09ad), ("schur", schur)):
                t[name].append(best(fn, 1))
        ts, th, ta, tz = (min(t[x]) for x in ("sign", "hamm", "ab09ad", "schur"))
        r, l, info = out["sign"]
        ref = out["ref"]
        ours = np.linalg.svd(l.T @ r, compute_uv=False)
        keep = ref >= 1e-10 * ref[0]
        m = min(keep.sum(), ours.size)
        err = np.max(np.abs(ours[:m] - ref[:m]) / ref[:m]) if info["certified"] else float("nan")
        status = "" if info["certified"] else f"  NOT CERTIFIED: {info['reason']}"
        print(f"{n:5d} {ts:8.3f} {th:8.3f} {ta:9.3f} {tz:8.3f} {ta / ts:11.2f} {th / ts:9.2f} "
              f"{ts / tz:10.2f} {info['iterations']:3d} {info['rank_c']:4d}/{info['rank_o']:<4d} "
              f"{max(info['residual_c'], info['residual_o']):8.1e} {err:8.1e}{status}")


if __name__ == "__main__":
    main()
