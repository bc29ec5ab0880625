"""Command line, table printing and plotting shared by the thesis example scripts.

Not an example itself: ``four_disk.py``, ``c5a_wing.py``, ``plant_reduction_thesis.py``
and ``weighted_error.py`` import it (they run as ``python examples/NAME.py``, so
this folder is on ``sys.path``).

Every script prints sections headed ``[key] description`` and rows
``label   ours   thesis value`` (columns separated by at least two spaces),
which ``tests/test_example_scripts.py`` parses. ``--plot FILE.png`` writes the
figure with the Agg backend, ``--plot`` alone shows it; without matplotlib the
printing still works and ``--plot`` is a one-line error.
"""

from __future__ import annotations

import argparse

import numpy as np

LABEL_WIDTH = 34
VALUE_WIDTH = 26


def parse_args(doc: str, argv=None) -> argparse.Namespace:
    """Parse ``[--plot [FILE]]``; exit with a one-line error if --plot lacks matplotlib."""
    parser = argparse.ArgumentParser(description=doc.strip().splitlines()[0])
    parser.add_argument("--plot", nargs="?", const="", default=None, metavar="FILE.png",
                        help="draw the figure: write it to FILE.png, or show it if no FILE")
    args = parser.parse_args(argv)
    if args.plot is not None:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            parser.exit(2, f"{parser.prog}: error: --plot needs matplotlib "
                           "(pip install matplotlib)\n")
    return args


def section(key: str, title: str) -> None:
    """Print a section header ``[key] title``."""
    print(f"\n[{key}] {title}")


def row(label: str, ours, thesis="") -> None:
    """Print one quantity: our value and, beside it, the thesis' value."""
    ours = fmt(ours)
    line = f"  {label:<{LABEL_WIDTH}}  {ours:<{VALUE_WIDTH}}"
    if thesis != "":
        line += f"  thesis {fmt(thesis)}"
    print(line.rstrip())


def fmt(x) -> str:
    """Format a number with 4 significant digits (strings and bools pass through)."""
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if isinstance(x, (float, np.floating)):
        return f"{float(x):.4g}"
    return str(x)


def pairs(z) -> list[tuple[float, float]]:
    """(ω, ζ) of the complex roots with positive imaginary part, sorted by ω."""
    z = np.asarray(z)
    z = z[z.imag > 1e-9]
    return sorted((float(abs(x)), float(-x.real / abs(x))) for x in z)


def sigma_max(frf: np.ndarray) -> np.ndarray:
    """Largest singular value of each (p, m) slice of a frequency response."""
    return np.linalg.svd(frf, compute_uv=False)[:, 0]


def pyplot(target: str):
    """Return matplotlib.pyplot, with the Agg backend when writing a file."""
    import matplotlib

    if target:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def finish(fig, target: str) -> None:
    """Write `fig` to `target`, or show it when `target` is empty."""
    if target:
        fig.savefig(target, dpi=100)
        print(f"\nwrote {target}")
    else:
        import matplotlib.pyplot as plt

        plt.show()
