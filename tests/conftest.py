"""Shared helpers for the test suite: random problems and residuals."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

#: Benchmark models live beside the project, never inside it.
BENCHMARKS = Path(__file__).resolve().parents[1].parent / "shared" / "benchmarks"


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def random_matrix(rng, n, m=None, *, complex_=False):
    m = n if m is None else m
    a = rng.standard_normal((n, m))
    if complex_:
        a = a + 1j * rng.standard_normal((n, m))
    return a


def stable_matrix(rng, n, *, complex_=False, margin=0.5):
    """Random non-normal Hurwitz matrix (max real part of eigenvalues = −margin)."""
    a = random_matrix(rng, n, complex_=complex_) / np.sqrt(max(n, 1))
    if n:
        a = a - (np.max(np.linalg.eigvals(a).real) + margin) * np.eye(n)
    return a


def schur_stable_matrix(rng, n, *, complex_=False, radius=0.9):
    """Random matrix with spectral radius `radius`."""
    a = random_matrix(rng, n, complex_=complex_)
    if n:
        a = a * (radius / np.max(np.abs(np.linalg.eigvals(a))))
    return a


def rel(x, y):
    """Relative distance ‖x − y‖ / max(‖y‖, tiny)."""
    return np.linalg.norm(x - y) / max(np.linalg.norm(y), 1e-300)


def continuous_residual(a, x, q):
    """‖A X + X Aᴴ − Q‖ / (2‖A‖‖X‖ + ‖Q‖)."""
    r = a @ x + x @ a.conj().T - q
    return np.linalg.norm(r) / max(2 * np.linalg.norm(a) * np.linalg.norm(x) + np.linalg.norm(q), 1e-300)


def discrete_residual(a, x, q):
    """‖A X Aᴴ − X + Q‖ / ((‖A‖² + 1)‖X‖ + ‖Q‖)."""
    r = a @ x @ a.conj().T - x + q
    scale = (np.linalg.norm(a) ** 2 + 1) * np.linalg.norm(x) + np.linalg.norm(q)
    return np.linalg.norm(r) / max(scale, 1e-300)


def sylvester_residual(a, b, x, q):
    """‖A X + X B − Q‖ / ((‖A‖ + ‖B‖)‖X‖ + ‖Q‖)."""
    r = a @ x + x @ b - q
    scale = (np.linalg.norm(a) + np.linalg.norm(b)) * np.linalg.norm(x) + np.linalg.norm(q)
    return np.linalg.norm(r) / max(scale, 1e-300)


def is_quasi_triangular(t):
    n = t.shape[0]
    if np.any(np.tril(t, -2)):
        return False
    sub = np.diag(t, -1)
    return not np.any((sub[:-1] != 0) & (sub[1:] != 0))


def layouts(a):
    """The same matrix in C order, Fortran order, and as a strided view."""
    big = np.zeros((2 * a.shape[0], 2 * a.shape[1]), dtype=a.dtype)
    big[::2, ::2] = a
    return {"C": np.ascontiguousarray(a), "F": np.asfortranarray(a), "strided": big[::2, ::2]}


def scipy_gramians(sys):
    """Controllability and observability Gramians from scipy's Lyapunov/Stein solvers."""
    import scipy.linalg as sla

    if sys.dt is None:
        p = sla.solve_continuous_lyapunov(sys.A, -sys.B @ sys.B.T)
        q = sla.solve_continuous_lyapunov(sys.A.T, -sys.C.T @ sys.C)
    else:
        p = sla.solve_discrete_lyapunov(sys.A, sys.B @ sys.B.T)
        q = sla.solve_discrete_lyapunov(sys.A.T, sys.C.T @ sys.C)
    return p, q


def scipy_hsv(sys):
    """Hankel singular values (descending) from scipy's Lyapunov/Stein solvers."""
    p, q = scipy_gramians(sys)
    return np.sort(np.sqrt(np.abs(np.linalg.eigvals(p @ q))))[::-1]
