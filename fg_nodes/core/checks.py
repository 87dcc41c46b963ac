"""Input checks shared by the numerics: finite vectors and matrices of a given shape and sign.

Each raises the caller's error type (``error``), naming the quantity, so a bad gain or a
bad measurement is reported in the words of the law that refuses it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

__all__ = ["as_matrix", "as_vector", "read_only"]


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
    if not np.isfinite(arr).all():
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
    if not np.isfinite(arr).all():
        raise error(f"{name} must be finite")
    return arr


def read_only(arr: FloatArray) -> FloatArray:
    """``arr`` marked read-only, so that a frozen parameter set stays immutable."""
    arr.setflags(write=False)
    return arr
