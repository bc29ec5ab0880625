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
    "fw": ("frequency_weighted_bt", {}),
    "modal": ("modal_truncation", {}),
    "dominant": ("dominant_pole_truncation", {}),
}

#: Methods without an a-priori error bound: ``--order`` only, no ``--tol``.
_ORDER_ONLY = ("modal", "dominant")


def _load(model: str):
    """The system in `model` (a file or ``example:NAME``); ValueError for any user error."""
    from . import examples
    from .io import load_model

    if model.startswith("example:"):
        return examples.example(model.split(":", 1)[1])
    _check_readable(model)
    try:
        return load_model(model)
    except Exception as exc:  # noqa: BLE001 - any reader failure is a bad file, said in one line
        text = str(exc) or type(exc).__name__
        raise ValueError(text if text.startswith(model) else f"{model}: cannot read a model from it ({text})") from None


def _check_readable(path: str) -> None:
    """A model file must exist, be a readable, nonempty regular file named .mat or .npz."""
    import os
    from pathlib import Path

    p = Path(path)
    if not p.exists():
        raise ValueError(f"{path}: no such file")
    if not p.is_file():
        raise ValueError(f"{path}: not a regular file")
    if p.suffix not in _MODEL_SUFFIXES:
        raise ValueError(f"{path}: unknown model format {p.suffix!r} (use .mat or .npz)")
    if not os.access(p, os.R_OK):
        raise ValueError(f"{path}: permission denied (the file is not readable)")
    if p.stat().st_size == 0:
        raise ValueError(f"{path}: the file is empty (needs A, B, C and optionally D)")


#: File formats of ``gramian reduce`` models and of ``--out``.
_MODEL_SUFFIXES = (".mat", ".npz")


def _check_writable(path: str, option: str, suffixes) -> None:
    """`path` can be written: a known extension, an existing writable folder, not a folder."""
    import os
    from pathlib import Path

    p = Path(path)
    if p.suffix.lower() not in suffixes:
        raise ValueError(
            f"{option} {path}: unknown file extension {p.suffix!r} (use one of {', '.join(suffixes)})"
        )
    if p.is_dir():
        raise ValueError(f"{option} {path}: is a folder, give a file name")
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise ValueError(f"{option} {path}: the folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK):
        raise ValueError(f"{option} {path}: the folder {str(folder)!r} is not writable")


def _plot_suffixes() -> tuple[str, ...]:
    """File extensions matplotlib can write."""
    from matplotlib.backend_bases import FigureCanvasBase

    return tuple(f".{ext}" for ext in sorted(FigureCanvasBase.get_supported_filetypes()))


def _check_request(args: argparse.Namespace, n: int) -> None:
    """Every user error of ``gramian reduce`` that can be seen before reducing."""
    if args.method in _ORDER_ONLY and (args.tol is not None or args.order is None):
        raise ValueError(f"--method {args.method} takes --order only (it has no a-priori error "
                         "bound for --tol)")
    if args.order is not None and args.order > n:
        raise ValueError(f"--order {args.order}: the model has only {n} states (use 0 … {n})")
    if args.out:
        _check_writable(args.out, "--out", _MODEL_SUFFIXES)
    if args.plot:
        _check_writable(args.plot, "--plot", _plot_suffixes())


def _load_weights(args: argparse.Namespace) -> dict:
    """``--input-weight`` / ``--output-weight`` models (only with ``--method fw``)."""
    given = {key: path for key, path in (("input_weight", args.input_weight),
                                         ("output_weight", args.output_weight)) if path}
    if given and args.method != "fw":
        option = "--" + next(iter(given)).replace("_", "-")
        raise ValueError(f"{option} needs --method fw (frequency-weighted balanced truncation)")
    return {key: _load(path) for key, path in given.items()}


def _fail(message) -> int:
    """Report a user error on one line of stderr; the exit code 2."""
    text = " ".join(str(message).split())
    print(f"gramian reduce: {text}", file=sys.stderr)
    return 2


def _reduce(args: argparse.Namespace) -> int:
    import time

    import numpy as np

    import gramian
    from .systems import error_system
    from .norms import hinf_norm

    try:
        sys_full = _load(args.model)
        _check_request(args, sys_full.n)
        weights = _load_weights(args)
    except (OSError, ValueError) as exc:
        return _fail(exc)
    name, kwargs = _METHODS[args.method]
    kwargs = {**kwargs, **weights}
    t0 = time.perf_counter()
    try:
        if args.tol is not None:  # the _ORDER_ONLY methods take no tol= (rejected above)
            kwargs["tol"] = args.tol
        red = getattr(gramian, name)(sys_full, args.order, **kwargs)
    except (ValueError, np.linalg.LinAlgError) as exc:
        return _fail(exc)
    elapsed = time.perf_counter() - t0
    print(f"{args.model}: n = {sys_full.n}, {sys_full.m} inputs, {sys_full.p} outputs")
    print(f"method {red.method}: order {red.order} in {elapsed:.3f} s")
    if red.hsv is not None:
        print("singular values truncated on (Reduction.hsv): " + "  ".join(f"{v:.4g}" for v in red.hsv[:10])
              + (" ..." if len(red.hsv) > 10 else ""))
    if red.error_bound is not None:
        print(f"a-priori error bound: {red.error_bound:.4e}")
    if weights:
        werr, wpeak = gramian.weighted_error(sys_full, red, **weights)
        print(f"‖W_o (G − G_r) W_i‖∞ = {werr:.4e} (at ω = {wpeak:.4g} rad/s)")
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

        try:
            save_model(args.out, red.sys)
        except (OSError, ValueError) as exc:
            return _fail(f"--out {args.out}: {exc}")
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
        try:
            fig.savefig(args.plot, dpi=120)
        except (OSError, ValueError) as exc:
            return _fail(f"--plot {args.plot}: {exc}")
        finally:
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


class _Parser(argparse.ArgumentParser):
    """argparse with one-line error messages (``prog: error: … (see prog --help)``)."""

    def error(self, message):  # noqa: D102 - argparse's hook
        text = " ".join(message.split())
        self.exit(2, f"{self.prog}: error: {text} (see {self.prog} --help)\n")


def _nonnegative_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid integer {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a nonnegative number of states, got {value}")
    return value


def _nonnegative_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid number {text!r}") from None
    if not value >= 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite nonnegative error bound, got {text}")
    return value


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script."""
    parser = _Parser(prog="gramian", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help="run the built-in demonstration")
    demo.add_argument("--out", default="gramian-demo", help="folder for the plots (default: %(default)s)")
    demo.set_defaults(func=_demo)

    reduce = sub.add_parser("reduce", help="reduce a model from a .mat/.npz file or example:NAME")
    reduce.add_argument("model", help="a .mat or .npz file holding A, B, C[, D], or example:NAME")
    group = reduce.add_mutually_exclusive_group(required=True)
    group.add_argument("--order", type=_nonnegative_int, help="number of states to keep")
    group.add_argument("--tol", type=_nonnegative_float, help="keep the fewest states whose error bound is <= TOL")
    reduce.add_argument("--method", choices=sorted(_METHODS), default="bt")
    reduce.add_argument("--input-weight", metavar="FILE",
                        help="--method fw: input weight W_i (a model file or example:NAME)")
    reduce.add_argument("--output-weight", metavar="FILE",
                        help="--method fw: output weight W_o (a model file or example:NAME)")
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
