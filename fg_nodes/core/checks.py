"""Input checks shared by the numerics: finite vectors and matrices of a given shape and sign.

Each raises the caller's error type (``error``), naming the quantity, so a bad gain or a
bad measurement is reported in the words of the law that refuses it.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

__all__ = ["all_finite", "as_matrix", "as_vector", "cross3", "read_only"]

_SMALL = 32
"""Arrays up to this size are checked element by element in Python: on a handful of
values that is several times faster than a numpy reduction, with the same answer."""


def as_vector(
    value: ArrayLike,
    n: int | None,
    name: str,
    error: type[Exception] = ValueError,
    *,
    broadcast: bool = True,
    flatten: bool = False,
    nonneg: bool = False,
    positive: bool = False,
) -> FloatArray:
    """``value`` as a new finite float vector of length ``n`` (None: any length).

    A scalar is given to every entry when ``broadcast`` (a one-entry vector when ``n`` is
    None); ``flatten`` accepts any array shape with ``n`` entries; ``nonneg`` / ``positive``
    ask for entries ≥ 0 / > 0.
    """
    try:
        arr = np.array(value, dtype=np.float64)  # a copy: the caller may keep it
    except (TypeError, ValueError) as exc:
        raise error(f"{name} must be numeric, got {value!r}") from exc
    if flatten and arr.ndim != 1:
        arr = arr.reshape(-1)
    if arr.ndim == 0 and broadcast:
        arr = arr.reshape(1) if n is None else np.full(n, float(arr))
    if arr.ndim != 1 or (n is not None and arr.shape[0] != n):
        want = f"({n},)" if n is not None else "a vector"
        alt = " or be a scalar" if broadcast else ""
        raise error(f"{name} must have shape {want}{alt}, got {arr.shape}")
    if not all_finite(arr):
        raise error(f"{name} must be finite, got {arr}")
    if positive and (arr <= 0.0).any():
        raise error(f"{name} must be > 0, got {arr}")
    if nonneg and (arr < 0.0).any():
        raise error(f"{name} must be >= 0, got {arr}")
    return arr


def as_matrix(
    value: ArrayLike, rows: int, cols: int, name: str, error: type[Exception] = ValueError
) -> FloatArray:
    """``value`` as a new finite (rows, cols) float matrix; a flat row-major list is accepted."""
    try:
        arr = np.array(value, dtype=np.float64)  # a copy: the caller may keep it
    except (TypeError, ValueError) as exc:
        raise error(f"{name} must be numeric, got {value!r}") from exc
    if arr.ndim == 1 and arr.size == rows * cols:
        arr = arr.reshape(rows, cols)
    if arr.shape != (rows, cols):
        raise error(f"{name} must have shape ({rows}, {cols}), got {arr.shape}")
    if not all_finite(arr):
        raise error(f"{name} must be finite")
    return arr


def all_finite(value: ArrayLike) -> bool:
    """True when every entry of ``value`` (a number or an array of numbers) is finite."""
    arr = value if isinstance(value, np.ndarray) else np.asarray(value, dtype=np.float64)
    if arr.size <= _SMALL:
        return all(map(math.isfinite, arr.ravel().tolist()))
    return bool(np.isfinite(arr).all())


def cross3(a: FloatArray, b: FloatArray) -> FloatArray:
    """The cross product of two 3-vectors: the products and differences ``np.cross`` forms,
    in the same order (so the same bits), without its axis handling."""
    a0, a1, a2 = a.tolist()
    b0, b1, b2 = b.tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def read_only(arr: FloatArray) -> FloatArray:
    """``arr`` marked read-only, so that a frozen parameter set stays immutable."""
    arr.setflags(write=False)
    return arr
