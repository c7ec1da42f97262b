"""Nearest-neighbour index benchmark: query and insert times from 10^2 to 10^5 nodes, against brute force.

Trees are grown inside the cube of half-width 2.8 m centred at (0, 0.7, 0) (the paper arm's reach
around joint 1), two ways:

- ``walk``: clustered RRT-like growth — each node is a step of 0.2 m in a random direction from a
  random earlier node (30 % of the time the newest one, which makes filaments), 2 % of the steps are
  1e-9 m (near-duplicates, as when an extension is retried from the same node);
- ``rrt``: the RRT's own growth — the node nearest a uniform sample is extended 0.2 m towards it.

Queries are uniform in the cube (what the RRT asks: mostly far from a young, clustered tree), and
also ``near``: next to existing nodes (1 cm Gaussian noise), the deep-descent case. All timings are
medians over repeats of a compiled loop over many calls, divided by the count; the brute force is a
compiled linear scan over the same points in the same run.

    python benchmarks/suite/bench_nearest.py [--json FILE] [--seed N]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/: benchlib
from benchlib import machine_line, median_time, write_json
from numba import njit

from spacearm_cli.core.nearest import (
    NearestIndex,
    brute_force_nearest,
    index_clear,
    index_insert,
    index_nbytes,
    index_nearest,
    index_used_nbytes,
    new_index,
)

CENTER = np.array([0.0, 0.7, 0.0])
HALF = 2.8
STEP = 0.2
SIZES = (100, 1_000, 10_000, 100_000)


@njit(cache=True)
def _walk_points(parents: np.ndarray, dirs: np.ndarray, lengths: np.ndarray, lo: np.ndarray, hi: np.ndarray):  # type: ignore[no-untyped-def]
    """Clustered growth: node k = node parents[k] + lengths[k] * dirs[k], clipped into [lo, hi]."""
    n = parents.shape[0]
    p = np.empty((n, 3))
    for j in range(3):
        p[0, j] = 0.5 * (lo[j] + hi[j])
    for k in range(1, n):
        for j in range(3):
            p[k, j] = min(max(p[parents[k], j] + lengths[k] * dirs[k, j], lo[j]), hi[j])
    return p


def walk_points(n: int, rng: np.random.Generator) -> np.ndarray:
    """(n, 3) [m] clustered RRT-like tree nodes (see the module docstring)."""
    k = np.arange(n)
    parents = np.where(rng.random(n) < 0.3, k - 1, (rng.random(n) * k).astype(np.int64))
    parents[0] = 0
    dirs = rng.normal(size=(n, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    lengths = np.where(rng.random(n) < 0.02, 1e-9, STEP)
    return _walk_points(parents, dirs, lengths, CENTER - HALF, CENTER + HALF)


@njit(cache=True)
def _rrt_grow(index: NearestIndex, points: np.ndarray, samples: np.ndarray) -> None:
    """RRT growth: points[k] = nearest node to samples[k] moved STEP towards it (points[0] preset)."""
    index_clear(index)
    index_insert(index, points, 0)
    for k in range(1, points.shape[0]):
        i, d = index_nearest(index, points, samples[k])
        t = min(1.0, STEP / d) if d > 0.0 else 0.0
        for j in range(3):
            points[k, j] = points[i, j] + t * (samples[k, j] - points[i, j])
        index_insert(index, points, k)


def rrt_points(n: int, rng: np.random.Generator) -> np.ndarray:
    """(n, 3) [m] nodes of an RRT grown from the cube's centre towards uniform samples."""
    points = np.empty((n, 3))
    points[0] = CENTER
    _rrt_grow(new_index(CENTER, HALF, n), points, CENTER + rng.uniform(-HALF, HALF, size=(n, 3)))
    return points


@njit(cache=True)
def queries_loop(index: NearestIndex, points: np.ndarray, queries: np.ndarray, brute_n: int) -> int:
    """Nearest-node queries in one compiled loop: the index's, or (`brute_n` > 0) a linear scan of the
    first `brute_n` points; returns a checksum so that nothing is optimised away."""
    acc = 0
    for k in range(queries.shape[0]):
        if brute_n > 0:
            i, _ = brute_force_nearest(points, brute_n, queries[k])
        else:
            i, _ = index_nearest(index, points, queries[k])
        acc += i
    return acc


@njit(cache=True)
def _build(index: NearestIndex, points: np.ndarray, n: int) -> None:
    index_clear(index)
    for i in range(n):
        index_insert(index, points, i)


@njit(cache=True)
def _interleaved(index: NearestIndex, points: np.ndarray, n: int, queries: np.ndarray) -> int:
    """The RRT's pattern: one query, then one insert, as the tree grows from 1 to n nodes."""
    index_clear(index)
    index_insert(index, points, 0)
    acc = 0
    for k in range(1, n):
        i, _ = index_nearest(index, points, queries[k % queries.shape[0]])
        acc += i
        index_insert(index, points, k)
    return acc


def measure(points: np.ndarray, rng: np.random.Generator, repeat: int) -> dict[str, float]:
    n = len(points)
    uniform = CENTER + rng.uniform(-HALF, HALF, size=(20_000, 3))
    near = points[rng.integers(n, size=20_000)] + rng.normal(scale=0.01, size=(20_000, 3))
    index = new_index(CENTER, HALF, n)
    _build(index, points, n)
    # Check exactness on a few queries while we are here.
    for q in uniform[:20]:
        assert index_nearest(index, points, q) == brute_force_nearest(points, n, q)
    rec: dict[str, float] = {"n": n}
    rec["query_uniform_us"] = (
        median_time(lambda: queries_loop(index, points, uniform, 0), 1, repeat) / len(uniform) * 1e6
    )
    rec["query_near_us"] = (
        median_time(lambda: queries_loop(index, points, near, 0), 1, repeat) / len(near) * 1e6
    )
    n_bf = int(min(len(uniform), max(200, 2e7 // n)))
    rec["brute_force_us"] = (
        median_time(lambda: queries_loop(index, points, uniform[:n_bf], n), 1, repeat) / n_bf * 1e6
    )
    rec["ratio"] = rec["brute_force_us"] / rec["query_uniform_us"]
    rec["insert_us"] = median_time(lambda: _build(index, points, n), 1, repeat) / n * 1e6
    rec["step_us"] = median_time(lambda: _interleaved(index, points, n, uniform), 1, repeat) / n * 1e6
    rec["cells"] = int(index.meta[1])
    rec["max_cells"] = int(index.meta[3])
    rec["used_bytes"] = index_used_nbytes(index)
    rec["allocated_bytes"] = index_nbytes(index)
    return rec


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=Path, help="also write the records here")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)

    # Compile (or load) every kernel on a small problem first.
    small = walk_points(50, rng)
    measure(small, rng, 1)
    rrt_points(50, rng)

    records = []
    for dist, make in (("walk", walk_points), ("rrt", rrt_points)):
        for n in SIZES:
            records.append({"points": dist, **measure(make(n, rng), rng, args.repeat)})

    print("spacearm nearest-neighbour index benchmark (octree, leaf 16, depth 20); " + machine_line())
    header = (
        f"{'points':<6} {'nodes':>7} {'query µs':>9} {'near µs':>8} {'brute µs':>9} {'speed-up':>9} "
        f"{'insert µs':>10} {'q+ins µs':>9} {'cells':>7} {'used MB':>8} {'alloc MB':>9}"
    )
    print(header)
    for r in records:
        print(
            f"{r['points']:<6} {r['n']:>7} {r['query_uniform_us']:>9.3f} {r['query_near_us']:>8.3f} "
            f"{r['brute_force_us']:>9.2f} {r['ratio']:>8.1f}x {r['insert_us']:>10.3f} {r['step_us']:>9.3f} "
            f"{r['cells']:>7} {r['used_bytes'] / 1e6:>8.3f} {r['allocated_bytes'] / 1e6:>9.3f}"
        )
    if args.json:
        write_json(args.json, {"seed": args.seed, "records": records})


if __name__ == "__main__":
    main()
