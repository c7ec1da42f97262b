"""The obstacles' bounding-sphere tree: its query is the brute-force minimum, its spheres bound what they
hold after a refit, and a planner plans the same path with it as without it."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spacearm_cli.core import collision as C
from spacearm_cli.core import types as T
from spacearm_cli.core.broad_phase import refit_tree_into, shape_bounds_into, sphere_tree, tree_nearest_into
from spacearm_cli.core.planning.rrt.kernel import RRTOptions, plan_rrt
from spacearm_cli.core.planning.rrt_connect.kernel import RRTConnectOptions, plan_rrt_connect
from spacearm_cli.core.records import ShapeArrays, SphereTree
from spacearm_cli.core.types import Problem
from spacearm_cli.core.verify.distances import (
    point_segment_distance_np,
    segment_box_distance_np,
    segment_segment_distance_np,
)
from spacearm_cli.core.verify.geometry import world_clearance_np
from spacearm_cli.core.world import Shapes, box_row
from tests.reference import PAPER_Q_START, paper_chain


def mixed_shapes(rng: np.random.Generator, k: int, spread: float = 1.5) -> Shapes:
    """k random spheres, capsules and boxes (about a third each) within `spread` [m] of the origin."""
    ns, nc = k // 3, k // 3
    nb = k - ns - nc
    spheres = np.column_stack([rng.uniform(-spread, spread, (ns, 3)), rng.uniform(0.01, 0.15, ns)])
    a = rng.uniform(-spread, spread, (nc, 3))
    capsules = np.column_stack([a, a + rng.normal(scale=0.2, size=(nc, 3)), rng.uniform(0.01, 0.08, nc)])
    boxes = [
        box_row(rng.uniform(-spread, spread, 3), rng.uniform(0.02, 0.4, 3), rng.uniform(-3, 3, 3))
        for _ in range(nb)
    ]
    return Shapes(spheres, capsules, np.array(boxes).reshape(-1, 16))


def _seeded_tree(k: int, seed: int) -> tuple[np.random.Generator, ShapeArrays, SphereTree]:
    """The generator seeded `seed`, k mixed shapes drawn from it and their tree down to one-shape leaves:
    what the tree's property tests start from (the generator goes on to draw the rest of the case)."""
    rng = np.random.default_rng(seed)
    shapes = mixed_shapes(rng, k).arrays
    return rng, shapes, sphere_tree(shapes, min_shapes=1)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 300), st.integers(0, 2**32 - 1))
def test_the_tree_finds_the_brute_force_nearest_shape(k: int, seed: int) -> None:
    rng, shapes, tree = _seeded_tree(k, seed)
    n = 7
    points = rng.normal(scale=0.6, size=(n, 2, 3))  # link segments, not joined end to end
    radii = rng.uniform(0.0, 0.05, n)
    got, got_arg = np.full(n, np.inf), np.full(n, -1, dtype=np.int64)
    tree_nearest_into(radii, points, shapes, tree, got, got_arg)
    want, want_arg = np.full(n, np.inf), np.full(n, -1, dtype=np.int64)
    empty = sphere_tree(shapes, min_shapes=10**9)
    assert empty.nodes.shape[0] == 0
    C.nearest_sphere_into(radii, points, shapes.spheres, want, want_arg, 0)
    C._nearest_capsule_into(radii, points, shapes.capsules, want, want_arg, shapes.spheres.shape[0])
    first = shapes.spheres.shape[0] + shapes.capsules.shape[0]
    C._nearest_box_into(radii, points, shapes.boxes, want, want_arg, first)
    np.testing.assert_allclose(got, want, rtol=0.0, atol=1e-12)
    # The shape it names is at that clearance, by the verifier's own distances.
    each = _each_clearance(shapes, points, radii)
    np.testing.assert_allclose(each[np.arange(n), got_arg], want, rtol=0.0, atol=1e-9)


def _each_clearance(shapes: ShapeArrays, points: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """(N, M) clearance of each link to each shape [m], in shape-index order (the verifier's numpy)."""
    a, b, r = points[:, None, 0], points[:, None, 1], radii[:, None]
    parts = []
    if shapes.spheres.shape[0]:
        s = shapes.spheres[None]
        parts.append(point_segment_distance_np(s[..., :3], a, b) - r - s[..., 3])
    if shapes.capsules.shape[0]:
        c = shapes.capsules[None]
        parts.append(segment_segment_distance_np(a, b, c[..., :3], c[..., 3:6]) - r - c[..., 6])
    if shapes.boxes.shape[0]:
        x = shapes.boxes[None]
        parts.append(segment_box_distance_np(a, b, x) - r - x[..., 15])
    return np.concatenate(parts, axis=1)


@settings(max_examples=40, deadline=None)
@given(st.integers(2, 200), st.integers(0, 2**32 - 1))
def test_every_node_bounds_its_shapes_after_the_shapes_move(k: int, seed: int) -> None:
    rng, _, tree = _seeded_tree(k, seed)
    moved = mixed_shapes(rng, k).arrays  # new places and sizes, the same count of each kind
    refit_tree_into(tree, moved)
    bounds = np.empty((k, 4))
    shape_bounds_into(moved, bounds)

    def held(node: int) -> list[int]:
        left, right = tree.children[node]
        if left < 0:
            first, end = tree.span[node, 0], tree.span[node, 3]
            return list(tree.items[first:end])
        return held(left) + held(right)

    for node in range(tree.nodes.shape[0]):
        c, r = tree.nodes[node, :3], tree.nodes[node, 3]
        for item in held(node):
            assert np.linalg.norm(bounds[item, :3] - c) + bounds[item, 3] <= r + 1e-12
    assert sorted(held(0)) == list(range(k))


def _scene(seed: int, k: int) -> Problem:
    """The paper's arm and start among k mixed shapes, none of them touching it at the start."""
    chain = paper_chain()
    rng = np.random.default_rng(seed)
    shapes = mixed_shapes(rng, 3 * k, spread=2.0)
    keep = []
    P = chain.link_segments(PAPER_Q_START)[None]
    for kind, rows in (("spheres", shapes.spheres), ("capsules", shapes.capsules), ("boxes", shapes.boxes)):
        for row in rows:
            one = Shapes(**{kind: row[None]})
            probe = Problem(chain, PAPER_Q_START, np.zeros(3), 0.0, one, self_collision=False)
            if world_clearance_np(probe, P)[0] > 0.05:
                keep.append((kind, row))
    parts = {kind: np.array([r for kd, r in keep if kd == kind]) for kind in ("spheres", "capsules", "boxes")}
    obstacles = Shapes(
        parts["spheres"].reshape(-1, 4)[: k // 3],
        parts["capsules"].reshape(-1, 7)[: k // 3],
        parts["boxes"].reshape(-1, 16)[: k - 2 * (k // 3)],
    )
    target = chain.end_effector(PAPER_Q_START + 0.6)
    return Problem(chain, PAPER_Q_START, target, 0.05, obstacles)


@pytest.mark.parametrize("algorithm", ["rrt", "rrt-connect"])
def test_a_planner_plans_the_same_path_with_the_tree_as_without(
    algorithm: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    def run() -> tuple[np.ndarray, int]:
        problem = _scene(3, 60)
        assert problem.tree.nodes.shape[0] > 0 or T.sphere_tree is not sphere_tree
        if algorithm == "rrt":
            result = plan_rrt(problem, RRTOptions(max_iterations=3000), np.random.default_rng(0))
        else:
            result = plan_rrt_connect(problem, RRTConnectOptions(), np.random.default_rng(0))
        assert result.status.success and result.rejected["collision"] > 0  # the obstacles are in the way
        return result.tree_q[result.path], result.iterations

    with_tree = run()
    monkeypatch.setattr(T, "sphere_tree", lambda shapes: sphere_tree(shapes, min_shapes=10**9))
    without = run()
    assert with_tree[1] == without[1]
    np.testing.assert_array_equal(with_tree[0], without[0])
