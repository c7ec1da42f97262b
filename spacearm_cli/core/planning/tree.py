"""Helpers every planner's tree uses: reading a path back through parents, growing arrays, progress."""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from spacearm_cli.core.arrays import FloatArray

# progress(iterations, tree nodes, best end-effector distance to the target [m]), between compiled chunks.
ProgressFn = Callable[[int, int, float], None]


def least_distance(target: FloatArray, positions: Callable[..., FloatArray], *arrays: object) -> float:
    """The least end-effector distance [m] to `target` over a batch of configurations, for progress.

    `positions(*arrays)` gives each configuration's joint positions, the end effector last.
    """
    tips = positions(*arrays)[:, -1]
    return float(np.min(np.linalg.norm(tips - target, axis=1)))


def chain_to_root(parent: np.ndarray, node: int) -> list[int]:
    """Node indices from `node` up its tree to the root (parent -1), `node` first."""
    out = []
    while node >= 0:
        out.append(node)
        node = int(parent[node])
    return out


def doubled_rows(a: np.ndarray, fill: float) -> np.ndarray:
    """`a` with twice the rows, the new ones set to `fill` (tree arrays growing between chunks)."""
    out = np.full((2 * a.shape[0], *a.shape[1:]), fill, dtype=a.dtype)
    out[: a.shape[0]] = a
    return out


class JointTree(NamedTuple):
    """A joint-space tree in preallocated rows: configurations `q` (K, N) [rad] and `parent` (K,) int64
    (-1 for a root); how many rows are used is kept by the planner."""

    q: FloatArray
    parent: np.ndarray
