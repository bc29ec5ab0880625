"""The ``gramian`` command: ``gramian demo``, ``gramian reduce`` and ``gramian bench``."""

from __future__ import annotations

import argparse
import sys


def _demo(args: argparse.Namespace) -> int:
    from .demo import run

    return run(out_dir=args.out)


#: ``--method`` choices of ``gramian reduce``: name → (function, keyword arguments).
_METHODS = {
    "bt": ("balanced_truncation", {"method": "sqrt"}),
    "balfree": ("balanced_truncation", {"method": "balfree"}),
    "spa": ("singular_perturbation", {}),
    "schur": ("schur_bt", {}),
    "hna": ("hankel_norm_approximation", {}),
    "unstable": ("unstable_bt", {}),
    "shifted": ("shifted_bt", {}),
    "lqg": ("lqg_bt", {}),
}


def _load(model: str):
    from . import examples
    from .io import load_model

    if model.startswith("example:"):
        return examples.example(model.split(":", 1)[1])
    return load_model(model)


def _reduce(args: argparse.Namespace) -> int:
    import time

    import numpy as np

    import gramian
    from .systems import error_system
    from .norms import hinf_norm

    try:
        sys_full = _load(args.model)
    except (OSError, ValueError) as exc:
        print(f"gramian reduce: {exc}", file=sys.stderr)
        return 2
    name, kwargs = _METHODS[args.method]
    t0 = time.perf_counter()
    try:
        red = getattr(gramian, name)(sys_full, args.order, tol=args.tol, **kwargs)
    except (ValueError, np.linalg.LinAlgError) as exc:
        print(f"gramian reduce: {exc}", file=sys.stderr)
        return 2
    elapsed = time.perf_counter() - t0
    print(f"{args.model}: n = {sys_full.n}, {sys_full.m} inputs, {sys_full.p} outputs")
    print(f"method {red.method}: order {red.order} in {elapsed:.3f} s")
    if red.hsv is not None:
        print("singular values truncated on (Reduction.hsv): " + "  ".join(f"{v:.4g}" for v in red.hsv[:10])
              + (" ..." if len(red.hsv) > 10 else ""))
    if red.error_bound is not None:
        print(f"a-priori error bound: {red.error_bound:.4e}")
    for warning in red.info.get("warnings", []):
        print(f"warning: {warning}")
    if not args.no_error:
        err_sys = error_system(sys_full, red.sys)
        err, peak = hinf_norm(err_sys)
        if np.isfinite(err):
            print(f"‖G − G_r‖∞ = {err:.4e} (at ω = {peak:.4g} rad/s)")
        else:
            w = _frequency_grid(sys_full)
            sigma = np.linalg.norm(err_sys.freqresp(w), ord=2, axis=(1, 2))
            k = int(np.argmax(sigma))
            print(f"max σ(G − G_r) over {len(w)} frequencies = {sigma[k]:.4e} (at ω = {w[k]:.4g} "
                  "rad/s; the error realization is unstable, so no H∞ norm)")
    if args.out:
        from .io import save_model

        save_model(args.out, red.sys)
        print(f"wrote {args.out}")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        w = _frequency_grid(sys_full)
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.loglog(w, np.abs(sys_full.freqresp(w)[:, 0, 0]), label=f"full (n = {sys_full.n})")
        ax.loglog(w, np.abs(red.sys.freqresp(w)[:, 0, 0]), "--", label=f"{red.method} (r = {red.order})")
        ax.set_xlabel("ω [rad/s]")
        ax.set_ylabel("|G₁₁|")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        plt.close(fig)
        print(f"wrote {args.plot}")
    return 0


def _frequency_grid(sys_full, points: int = 1000):
    """Frequencies spanning the pole magnitudes (continuous) or up to Nyquist (discrete)."""
    import numpy as np

    if sys_full.dt is not None:
        return np.linspace(0, np.pi / sys_full.dt, points)
    poles = np.abs(sys_full.poles())
    poles = poles[poles > 0]
    if poles.size == 0:
        return np.logspace(-3, 3, points)
    lo, hi = np.log10(max(poles.min(), 1e-6)) - 1, np.log10(max(poles.max(), 1e-5)) + 1
    return np.logspace(lo, hi, points)


def _bench(args: argparse.Namespace) -> int:
    from .benchmarks import run

    return run(sizes=args.sizes, repeat=args.repeat, only=args.only)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script."""
    parser = argparse.ArgumentParser(prog="gramian", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help="run the built-in demonstration")
    demo.add_argument("--out", default="gramian-demo", help="folder for the plots (default: %(default)s)")
    demo.set_defaults(func=_demo)

    reduce = sub.add_parser("reduce", help="reduce a model from a .mat/.npz file or example:NAME")
    reduce.add_argument("model", help="a .mat or .npz file holding A, B, C[, D], or example:NAME")
    group = reduce.add_mutually_exclusive_group(required=True)
    group.add_argument("--order", type=int, help="number of states to keep")
    group.add_argument("--tol", type=float, help="keep the fewest states whose error bound is <= TOL")
    reduce.add_argument("--method", choices=sorted(_METHODS), default="bt")
    reduce.add_argument("--out", help="write the reduced model (.npz or .mat)")
    reduce.add_argument("--plot", help="write a Bode magnitude overlay (PNG)")
    reduce.add_argument("--no-error", action="store_true", help="skip computing the true H∞ error")
    reduce.set_defaults(func=_reduce)

    bench = sub.add_parser("bench", help="time gramian against scipy (and slycot where installed)")
    bench.add_argument("--sizes", type=int, nargs="+", default=[200, 500, 1000])
    bench.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    bench.add_argument("--only", nargs="+", default=None, help="kernels to time (default: all)")
    bench.set_defaults(func=_bench)

    args = parser.parse_args(argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
