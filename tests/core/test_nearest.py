"""The incremental nearest-neighbour index against a numpy brute force: uniform, clustered (RRT-like)
and near-identical points, queries inside and far outside the root box, interleaved insert/query
sequences, clear-and-reuse, capacity, the cell budget and the tree's invariants."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from spacearm_cli.core import nearest as NN
from spacearm_cli.core.nearest import NearestIndex, index_clear, index_insert, index_nearest, new_index

CENTER = np.array([0.0, 0.7, 0.0])
HALF = 2.8
SETTINGS = settings(max_examples=200, deadline=None)


def ref_nearest(points: np.ndarray, n: int, q: np.ndarray) -> tuple[np.ndarray, float]:
    """All distances from `q` to ``points[:n]``, and their minimum."""
    d = np.sqrt(((points[:n] - q) ** 2).sum(axis=1))
    return d, float(d.min())


def assert_exact(index: NearestIndex, points: np.ndarray, n: int, q: np.ndarray) -> int:
    i, d = index_nearest(index, points, q)
    dist, best = ref_nearest(points, n, q)
    assert 0 <= i < n
    assert abs(d - best) <= 1e-12 * max(1.0, best)
    assert abs(dist[i] - best) <= 1e-12 * max(1.0, best)
    return int(i)


def random_walk(n: int, rng: np.random.Generator, step: float = 0.2) -> np.ndarray:
    """RRT-like growth: each point is a random earlier one (or the last) plus a step of `step` m."""
    p = np.empty((n, 3))
    p[0] = CENTER
    for k in range(1, n):
        parent = k - 1 if rng.random() < 0.3 else rng.integers(k)
        u = rng.normal(size=3)
        p[k] = np.clip(p[parent] + step * u / np.linalg.norm(u), CENTER - HALF, CENTER + HALF)
    return p


def queries(rng: np.random.Generator, n: int) -> np.ndarray:
    """Inside the box, just outside it and far away (up to 1e6 m)."""
    inside = CENTER + rng.uniform(-HALF, HALF, size=(n, 3))
    outside = CENTER + rng.uniform(-3 * HALF, 3 * HALF, size=(n, 3))
    far = rng.normal(size=(n, 3)) * 10.0 ** rng.uniform(1, 6, size=(n, 1))
    return np.concatenate([inside, outside, far])


def build(points: np.ndarray, n: int | None = None, **kw: int) -> NearestIndex:
    n = len(points) if n is None else n
    index = new_index(CENTER, HALF, len(points), **kw)
    for i in range(n):
        index_insert(index, points, i)
    return index


def check_invariants(index: NearestIndex, points: np.ndarray) -> None:
    """Each inserted point in exactly one leaf list; counts match; boxes contain their points; budget."""
    meta = index.meta
    n, n_cells = int(meta[NN.N_POINTS]), int(meta[NN.N_CELLS])
    assert n_cells <= meta[NN.MAX_CELLS]
    seen = np.zeros(n, dtype=int)

    def walk(c: int, depth: int) -> np.ndarray:
        assert depth <= meta[NN.MAX_DEPTH]
        if index.leaf_n[c] >= 0:
            members = []
            p = index.head[c]
            while p >= 0:
                members.append(p)
                p = index.next[p]
            assert len(members) == index.leaf_n[c]
            assert len(members) <= meta[NN.LEAF_SIZE] or depth == meta[NN.MAX_DEPTH]
            seen[members] += 1
            ids = np.array(members, dtype=int)
        else:
            kids = [int(k) for k in index.child[c] if k >= 0]
            assert kids and all(0 < k < n_cells for k in kids)
            ids = np.concatenate([walk(k, depth + 1) for k in kids])
        if len(ids):
            assert np.all(index.bbox[c, :3] <= points[ids].min(axis=0))
            assert np.all(index.bbox[c, 3:] >= points[ids].max(axis=0))
            assert c == 0 or len(ids) > 0
        return ids

    walk(0, 0)
    assert np.all(seen == 1)


def test_empty_index_returns_minus_one() -> None:
    index = new_index(CENTER, HALF, 10)
    i, d = index_nearest(index, np.zeros((10, 3)), np.array([1.0, 2.0, 3.0]))
    assert i == -1 and d == np.inf


def test_uniform_points_match_brute_force() -> None:
    rng = np.random.default_rng(1)
    points = CENTER + rng.uniform(-HALF, HALF, size=(3000, 3))
    index = build(points, leaf_size=8)
    check_invariants(index, points)
    for q in queries(rng, 150):
        assert_exact(index, points, len(points), q)
    for k in rng.integers(len(points), size=50):  # a query at a node finds it at distance 0
        i, d = index_nearest(index, points, points[k])
        assert d == 0.0 and np.all(points[i] == points[k])


def test_clustered_points_match_brute_force() -> None:
    rng = np.random.default_rng(2)
    points = random_walk(4000, rng)
    index = build(points)
    check_invariants(index, points)
    near = points[rng.integers(len(points), size=200)] + rng.normal(scale=0.01, size=(200, 3))
    for q in np.concatenate([queries(rng, 150), near]):
        assert_exact(index, points, len(points), q)


@pytest.mark.parametrize("jitter", [0.0, 1e-12, 1e-9])
def test_many_near_identical_points(jitter: float) -> None:
    # 500 copies of one point (plus jitter) among a few ordinary ones: the depth guard keeps them in one
    # deep leaf instead of splitting forever, and the cell budget holds.
    rng = np.random.default_rng(3)
    ordinary = CENTER + rng.uniform(-HALF, HALF, size=(50, 3))
    copies = np.array([0.3, 1.1, -0.2]) + jitter * rng.normal(size=(500, 3))
    points = np.concatenate([ordinary[:25], copies, ordinary[25:]])
    index = build(points, leaf_size=4)
    check_invariants(index, points)
    assert index.meta[NN.N_CELLS] <= index.meta[NN.MAX_CELLS]
    qs = np.concatenate([queries(rng, 50), copies[:20], copies[:20] + 1e-13, [[0.3, 1.1, -0.2]]])
    for q in qs:
        assert_exact(index, points, len(points), q)


def test_chains_of_identical_groups_stay_within_the_cell_budget() -> None:
    # Worst case for the budget: groups of leaf_size + 1 identical points each force a chain of splits
    # down to max_depth.
    leaf_size, max_depth, groups = 2, 12, 40
    rng = np.random.default_rng(4)
    sites = CENTER + rng.uniform(-HALF, HALF, size=(groups, 3))
    points = np.repeat(sites, leaf_size + 1, axis=0)
    index = build(points, leaf_size=leaf_size, max_depth=max_depth)
    check_invariants(index, points)
    assert index.meta[NN.MAX_CELLS] == NN.max_cells_for(len(points), leaf_size, max_depth)
    assert index.meta[NN.N_CELLS] > groups * (max_depth - 4)  # the chains are really there
    for q in queries(rng, 30):
        assert_exact(index, points, len(points), q)


def test_points_outside_the_root_box_stay_exact() -> None:
    rng = np.random.default_rng(5)
    points = np.concatenate(
        [CENTER + rng.uniform(-HALF, HALF, size=(300, 3)), CENTER + rng.uniform(-50, 50, size=(300, 3))]
    )
    rng.shuffle(points)
    index = build(points, leaf_size=4)
    check_invariants(index, points)
    for q in queries(rng, 100):
        assert_exact(index, points, len(points), q)


def test_interleaved_inserts_and_queries() -> None:
    rng = np.random.default_rng(6)
    points = random_walk(1500, rng, step=0.05)
    qs = queries(rng, 500)
    index = new_index(CENTER, HALF, len(points), leaf_size=4)
    for k in range(len(points)):
        index_insert(index, points, k)
        assert_exact(index, points, k + 1, qs[k % len(qs)])
    check_invariants(index, points)


def test_a_grown_index_is_the_index_built_at_full_size() -> None:
    """Growing between inserts (as the RRT's tree does) gives the cells, links and answers of an index
    allocated for every point up front."""
    rng = np.random.default_rng(11)
    points = random_walk(1200, rng, step=0.05)
    qs = queries(rng, 100)
    grown = new_index(CENTER, HALF, 50, leaf_size=4)
    for k in range(len(points)):
        if k == int(grown.meta[2]):
            grown = NN.grown_index(grown, 2 * k)
        index_insert(grown, points, k)
    full = build(points, leaf_size=4)
    check_invariants(grown, points)
    for q in qs:
        assert index_nearest(grown, points, q) == index_nearest(full, points, q)
    m, n = int(full.meta[NN.N_CELLS]), len(points)
    assert int(grown.meta[NN.N_CELLS]) == m
    internal = full.leaf_n[:m] < 0
    np.testing.assert_array_equal(grown.leaf_n[:m], full.leaf_n[:m])
    np.testing.assert_array_equal(grown.child[:m][internal], full.child[:m][internal])
    np.testing.assert_array_equal(grown.next[:n], full.next[:n])


def test_clear_then_reuse_gives_the_answers_of_a_fresh_index() -> None:
    rng = np.random.default_rng(7)
    first = CENTER + rng.uniform(-HALF, HALF, size=(800, 3))
    second = random_walk(800, rng)
    qs = queries(rng, 100)
    reused = build(first, leaf_size=4)
    index_clear(reused)
    assert reused.meta[NN.N_POINTS] == 0 and index_nearest(reused, second, qs[0])[0] == -1
    for i in range(len(second)):
        index_insert(reused, second, i)
    fresh = build(second, leaf_size=4)
    for q in qs:
        assert index_nearest(reused, second, q) == index_nearest(fresh, second, q)
    # The very same tree, cell for cell.
    np.testing.assert_array_equal(reused.meta, fresh.meta)
    m, n = int(fresh.meta[NN.N_CELLS]), len(second)
    internal = fresh.leaf_n[:m] < 0
    np.testing.assert_array_equal(reused.leaf_n[:m], fresh.leaf_n[:m])
    np.testing.assert_array_equal(reused.head[:m], fresh.head[:m])
    np.testing.assert_array_equal(reused.child[:m][internal], fresh.child[:m][internal])
    np.testing.assert_array_equal(reused.bbox[:m], fresh.bbox[:m])
    np.testing.assert_array_equal(reused.next[:n], fresh.next[:n])


def test_capacity_is_exact_and_misuse_raises() -> None:
    rng = np.random.default_rng(8)
    points = CENTER + rng.uniform(-HALF, HALF, size=(37, 3))
    index = build(points, leaf_size=3)
    assert index.meta[NN.N_POINTS] == 37
    for q in queries(rng, 20):
        assert_exact(index, points, 37, q)
    with pytest.raises(IndexError):
        index_insert(index, np.concatenate([points, points]), 37)
    other = new_index(CENTER, HALF, 10)
    with pytest.raises(ValueError, match="in order"):
        index_insert(other, points, 1)
    bad = points.copy()
    bad[0, 1] = np.nan
    with pytest.raises(ValueError, match="finite"):
        index_insert(other, bad, 0)
    index_insert(other, points, 0)
    with pytest.raises(ValueError, match="finite"):
        index_nearest(other, points, np.array([np.inf, 0.0, 0.0]))
    with pytest.raises(ValueError):
        new_index(CENTER, 0.0, 10)
    one = build(points[:1])  # capacity 1
    assert index_nearest(one, points, points[5]) == (0, float(np.linalg.norm(points[0] - points[5])))


def test_ties_are_deterministic() -> None:
    # Points on a lattice and queries equidistant from several of them: repeated runs agree.
    g = np.arange(-2, 3) * 0.5
    points = np.array([[x, y + 0.7, z] for x in g for y in g for z in g])
    qs = np.array([[0.25, 0.95, 0.25], [0.0, 0.7, 0.25], [10.0, 0.7, 0.0], [0.25, 0.7, 0.0]])
    answers = [[index_nearest(build(points, leaf_size=2), points, q) for q in qs] for _ in range(3)]
    assert answers[0] == answers[1] == answers[2]
    for q in qs:
        assert_exact(build(points, leaf_size=2), points, len(points), q)


@njit(cache=True)
def _compiled_rrt_like_loop(index: NearestIndex, points: np.ndarray, samples: np.ndarray) -> np.ndarray:
    """A compiled caller: query the nearest node, then insert a node 0.1 m from it towards the sample."""
    index_clear(index)
    index_insert(index, points, 0)
    parents = np.full(samples.shape[0], -1)
    for k in range(samples.shape[0] - 1):
        i, d = index_nearest(index, points, samples[k])
        parents[k] = i
        t = min(1.0, 0.1 / d) if d > 0 else 0.0
        for j in range(3):
            points[k + 1, j] = points[i, j] + t * (samples[k, j] - points[i, j])
        index_insert(index, points, k + 1)
    return parents


def test_usable_from_compiled_code() -> None:
    rng = np.random.default_rng(9)
    samples = CENTER + rng.uniform(-HALF, HALF, size=(1000, 3))
    points = np.zeros((1000, 3))
    points[0] = CENTER
    index = new_index(CENTER, HALF, 1000, leaf_size=4)
    parents = _compiled_rrt_like_loop(index, points, samples)
    for k in range(0, 999, 7):
        _, best = ref_nearest(points, k + 1, samples[k])
        assert abs(np.linalg.norm(points[parents[k]] - samples[k]) - best) <= 1e-12
    check_invariants(index, points)


coord = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)


@st.composite
def sequences(draw: st.DrawFn) -> tuple[np.ndarray, list[tuple[int, np.ndarray]], int, int]:
    """Points (uniform, clustered, duplicated, some outside the box) and queries interleaved after inserts."""
    n = draw(st.integers(1, 120))
    kind = draw(st.sampled_from(["uniform", "walk", "duplicates", "grid"]))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    if kind == "uniform":
        points = CENTER + rng.uniform(-1.2 * HALF, 1.2 * HALF, size=(n, 3))
    elif kind == "walk":
        points = random_walk(n, rng, step=draw(st.sampled_from([0.2, 1e-3, 1e-9])))
    elif kind == "duplicates":
        sites = CENTER + rng.uniform(-HALF, HALF, size=(draw(st.integers(1, 4)), 3))
        points = sites[rng.integers(len(sites), size=n)] + draw(st.sampled_from([0.0, 1e-12])) * rng.normal(
            size=(n, 3)
        )
    else:
        points = CENTER + 0.25 * rng.integers(-4, 5, size=(n, 3))
    ops = []
    for k in range(n):
        if draw(st.booleans()):
            q = draw(st.one_of(st.tuples(coord, coord, coord), st.just((0.0, 0.0, 0.0))))
            scale = draw(st.sampled_from([0.1, 1.0, HALF, 10.0, 1e4]))
            ops.append((k, CENTER + scale * np.array(q)))
        elif draw(st.booleans()):
            ops.append((k, points[draw(st.integers(0, k))].copy()))
    leaf_size = draw(st.integers(1, 6))
    max_depth = draw(st.integers(0, 25))
    return points, ops, leaf_size, max_depth


@SETTINGS
@given(sequences())
def test_random_sequences_match_brute_force(
    seq: tuple[np.ndarray, list[tuple[int, np.ndarray]], int, int],
) -> None:
    points, ops, leaf_size, max_depth = seq
    index = new_index(CENTER, HALF, len(points), leaf_size=leaf_size, max_depth=max_depth)
    inserted = 0
    for k, q in ops:
        while inserted <= k:
            index_insert(index, points, inserted)
            inserted += 1
        assert_exact(index, points, inserted, q)
    while inserted < len(points):
        index_insert(index, points, inserted)
        inserted += 1
    check_invariants(index, points)
