"""Array aliases, and the read-only copies that core value types hold (a leaf module: numpy only)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from spacearm_cli.core.errors import InvalidInputError

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def frozen(a: object, shape: tuple[int | None, ...], name: str) -> FloatArray:
    """A C-contiguous float64 copy of `a`, checked against `shape` (None = any size), made read-only."""
    try:
        arr = np.array(a, dtype=np.float64, order="C", copy=True)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name}: not an array of numbers ({exc})") from None
    if arr.ndim != len(shape) or any(s is not None and s != n for s, n in zip(shape, arr.shape, strict=True)):
        raise InvalidInputError(f"{name}: expected shape {shape}, got {arr.shape}")
    arr.setflags(write=False)
    return arr
