"""Input validation shared by the public functions: dtype, shape, finiteness."""

from __future__ import annotations

import numpy as np

_FLOAT = np.dtype(np.float64)
_COMPLEX = np.dtype(np.complex128)


def as_matrix(x, name: str, *, check_finite: bool = True, allow_complex: bool = True) -> np.ndarray:
    """Return `x` as a 2-D float64 or complex128 array, or raise ValueError.

    Integer and boolean inputs are cast to float64, lower-precision floats and
    complex numbers are promoted. Scalars and 1-D inputs become 2-D as with
    ``numpy.atleast_2d`` (what scipy's solvers do); more than 2 dimensions is an error.
    """
    try:
        arr = np.asarray(x)
    except Exception as exc:  # ragged lists and the like
        raise ValueError(f"{name} could not be converted to an array: {exc}") from None
    kind = arr.dtype.kind
    if kind in "biuf":
        arr = arr.astype(_FLOAT, copy=False)
    elif kind == "c":
        if not allow_complex:
            raise ValueError(f"{name} must be real, got a complex array")
        arr = arr.astype(_COMPLEX, copy=False)
    else:
        raise ValueError(f"{name} must be a numeric array, got dtype {arr.dtype}")
    if arr.ndim < 2:
        arr = np.atleast_2d(arr)
    if arr.ndim != 2:
        raise ValueError(f"{name} must be a 2-D array, got {arr.ndim} dimension(s) (shape {arr.shape})")
    if not arr.flags.aligned:
        arr = arr.copy()
    if check_finite and not np.isfinite(arr).all():
        raise ValueError(f"{name} must not contain infs or NaNs")
    return arr


def require_square(arr: np.ndarray, name: str) -> int:
    """Return the size of the square `arr`, or raise ValueError."""
    if arr.shape[0] != arr.shape[1]:
        raise ValueError(f"{name} must be square, got shape {arr.shape}")
    return arr.shape[0]


def common_dtype(*arrays: np.ndarray) -> np.dtype:
    """complex128 if any array is complex, else float64."""
    return _COMPLEX if any(a.dtype == _COMPLEX for a in arrays) else _FLOAT


def cast_all(dtype: np.dtype, *arrays: np.ndarray) -> tuple[np.ndarray, ...]:
    """Cast every array to `dtype` (no copy where already of that dtype)."""
    return tuple(a.astype(dtype, copy=False) for a in arrays)


def nonnegative_interval(value, what: str) -> tuple[float, float]:
    """``(lo, hi)`` as floats, checked: ``0 ≤ lo < hi ≤ inf``."""
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a pair (lower, upper) of numbers, got {value!r}") from None
    if np.isnan(lo) or np.isnan(hi) or lo < 0 or np.isinf(lo) or not lo < hi:
        raise ValueError(
            f"{what} must satisfy 0 <= lower < upper (upper may be inf), got ({lo}, {hi}); "
            "the range is empty or reversed"
        )
    return lo, hi
