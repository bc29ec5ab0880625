"""``scipy_backend()``: route scipy.linalg's matrix-equation functions to gramian."""

from __future__ import annotations

import contextlib
import importlib

#: scipy.linalg names replaced inside the context, and the gramian function for each.
_REPLACED = {
    "schur": "schur",
    "solve_sylvester": "solve_sylvester",
    "solve_continuous_lyapunov": "solve_continuous_lyapunov",
    "solve_lyapunov": "solve_continuous_lyapunov",
    "solve_discrete_lyapunov": "solve_discrete_lyapunov",
    "solve_continuous_are": "solve_continuous_are",
    "solve_discrete_are": "solve_discrete_are",
}


@contextlib.contextmanager
def scipy_backend():
    """Make ``scipy.linalg.<name>`` resolve to gramian's kernels inside the block.

    Affects code that looks the functions up as ``scipy.linalg.name`` at call
    time (python-control, most libraries); names imported earlier with
    ``from scipy.linalg import name`` keep pointing at scipy. The originals are
    restored on exit, also when the block raises. Contexts may be nested.

    Examples
    --------
    >>> import scipy.linalg, gramian
    >>> with gramian.scipy_backend():
    ...     x = scipy.linalg.solve_continuous_lyapunov([[-1.0]], [[-2.0]])
    >>> float(x[0, 0])
    1.0
    """
    import scipy.linalg as sl

    ours = importlib.import_module("gramian.linalg")
    saved = {name: getattr(sl, name) for name in _REPLACED if hasattr(sl, name)}
    try:
        for name in saved:
            setattr(sl, name, getattr(ours, _REPLACED[name]))
        yield
    finally:
        for name, original in saved.items():
            setattr(sl, name, original)
