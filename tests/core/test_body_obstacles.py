"""Shape-against-shape clearances (the spacecraft's body against the obstacles) against coal, and the
planner's body check through the obstacles' tree against the brute-force minimum.

Every pair of kinds (sphere, capsule, box on each side) is drawn at random; half of the separated pairs
are slid along coal's separating direction to a distance between 1e-8 m and 1e-3 m (near contact).
coal's GJK is off by up to ~1e-5 m between two boxes near contact, so box pairs are also held to the
distance by their features (corners against solids, edges against edges) to 1e-9 m.
"""

from __future__ import annotations

import coal
import numpy as np
import pytest

from spacearm_cli.core.broad_phase import sphere_tree
from spacearm_cli.core.floating.spacecraft import body_touches, shape_pair_clearance
from spacearm_cli.core.shapes.box_distance import box_box_distance
from spacearm_cli.core.verify.distances import (
    _CORNERS,
    _EDGES,
    point_box_distance_np,
    segment_segment_distance_np,
)
from spacearm_cli.core.world import Shapes
from tests.core.test_shapes import Coal, capsule_pose, random_rotation

KINDS = ("sphere", "capsule", "box")
PAIRS = 1500  # per pair of kinds
AGREE_M = 1e-9


def random_shape(kind: str, rng: np.random.Generator) -> np.ndarray:
    """One row of `kind` (`core.shapes` layouts) near the origin; boxes rounded half of the time."""
    if kind == "sphere":
        return np.array([*rng.uniform(-0.5, 0.5, 3), rng.uniform(0.01, 0.3)])
    if kind == "capsule":
        a = rng.uniform(-0.5, 0.5, 3)
        return np.array([*a, *(a + rng.normal(scale=0.4, size=3)), rng.uniform(0.01, 0.2)])
    row = np.zeros(16)
    row[:3] = rng.uniform(-0.5, 0.5, 3)
    row[3:12] = random_rotation(rng).ravel()
    row[12:15] = rng.uniform(0.01, 0.5, 3)
    row[15] = rng.uniform(0.0, 0.05) if rng.random() < 0.5 else 0.0
    return row


def coal_shape(row: np.ndarray) -> tuple[object, object, float]:
    """coal's geometry and pose of a row, and the rounding left to subtract (a box's)."""
    if row.shape[0] == 4:
        return coal.Sphere(row[3]), coal.Transform3s(np.eye(3), row[:3]), 0.0
    if row.shape[0] == 7:
        pose, length = capsule_pose(row[:3], row[3:6])
        return coal.Capsule(row[6], length), pose, 0.0
    return coal.Box(*(2 * row[12:15])), coal.Transform3s(row[3:12].reshape(3, 3), row[:3]), float(row[15])


def shapes_of(rows: list[np.ndarray]) -> Shapes:
    """A `Shapes` of rows of any kinds (in the order spheres, capsules, boxes of `Shapes`)."""
    return Shapes(
        spheres=np.array([r for r in rows if r.shape[0] == 4]).reshape(-1, 4),
        capsules=np.array([r for r in rows if r.shape[0] == 7]).reshape(-1, 7),
        boxes=np.array([r for r in rows if r.shape[0] == 16]).reshape(-1, 16),
    )


def box_box_reference(a: np.ndarray, b: np.ndarray) -> float:
    """Distance between two disjoint solid boxes [m] by their features: a closest pair is a corner of one
    against the other solid, or an edge of one against an edge of the other (the verifier's numpy
    point-box and segment-segment distances)."""
    corners = [box_corners(x) for x in (a, b)]
    best = min(
        float(point_box_distance_np(corners[0], np.broadcast_to(b, (8, 16))).min()),
        float(point_box_distance_np(corners[1], np.broadcast_to(a, (8, 16))).min()),
    )
    ea = corners[0][_EDGES]  # (12, 2, 3)
    eb = corners[1][_EDGES]
    d = segment_segment_distance_np(ea[:, None, 0], ea[:, None, 1], eb[None, :, 0], eb[None, :, 1])
    return min(best, float(d.min()))


def box_corners(row: np.ndarray) -> np.ndarray:
    """The 8 corners (8, 3) of a box row, in the order of the verifier's `_CORNERS`."""
    return row[:3] + (_CORNERS * row[12:15]) @ row[3:12].reshape(3, 3).T


def slide(row: np.ndarray, shift: np.ndarray) -> np.ndarray:
    out = row.copy()
    out[:3] += shift
    if row.shape[0] == 7:
        out[3:6] += shift
    return out


@pytest.mark.parametrize("first", KINDS)
@pytest.mark.parametrize("second", KINDS)
def test_pair_clearances_agree_with_coal(first: str, second: str) -> None:
    rng = np.random.default_rng(KINDS.index(first) * 3 + KINDS.index(second))
    checker = Coal()
    near = hits = 0
    for i in range(PAIRS):
        a, b = random_shape(first, rng), random_shape(second, rng)
        ga, ta, ra = coal_shape(a)
        gb, tb, rb = coal_shape(b)
        d, direction = checker.distance(ga, ta, gb, tb)
        if d > 0 and i % 2:
            b = slide(b, -(d - 10 ** rng.uniform(-8, -3)) * direction / np.linalg.norm(direction))
            gb, tb, rb = coal_shape(b)
            d, _ = checker.distance(ga, ta, gb, tb)
        ours = shape_pair_clearance(shapes_of([a]).arrays, 0, shapes_of([b]).arrays, 0)
        if first == second == "box":
            # coal's GJK errs by up to ~1e-5 m here (0 for boxes 1.2e-5 m apart, on this draw): held to it
            # within that, and to the exact distance by features wherever ours says the cores are apart
            core = box_box_distance(a[None], 0, b[None], 0)  # meeting solids: 0, to rounding (~1e-17)
            assert core > 1e-12 or d <= 2e-5
            if core > 1e-12:
                assert abs(core - d) <= 2e-5, (core, d)
                assert abs(core - box_box_reference(a, b)) <= AGREE_M
                assert ours == core - ra - rb
                near += int(d < 1e-3)
            else:
                hits += 1
                assert ours <= 1e-12
            continue
        if d <= 0.0:  # coal's distance is signed
            hits += 1
            assert ours <= 0.0
        else:
            near += int(d < 1e-3)
            expected = d - ra - rb
            assert abs(ours - expected) <= AGREE_M, (first, second, ours, expected)
            assert (ours <= 0.0) == (expected <= 0.0)
    assert near > PAIRS // 5 and hits > PAIRS // 50  # both regimes covered


def test_box_in_box_and_crossing_boxes_touch() -> None:
    """Solids that meet without a corner inside the other (a cross of two slabs), or one inside the
    other, are at distance 0."""
    slab = np.zeros(16)
    slab[3:12] = np.eye(3).ravel()
    slab[12:15] = [1.0, 0.05, 0.05]
    cross = slab.copy()
    cross[12:15] = [0.05, 1.0, 0.05]
    inner = slab.copy()
    inner[12:15] = [0.01, 0.01, 0.01]
    for other in (cross, inner):
        assert shape_pair_clearance(shapes_of([slab]).arrays, 0, shapes_of([other]).arrays, 0) <= 0.0


@pytest.mark.parametrize("count", [5, 60])
def test_body_check_is_the_brute_force_minimum(count: int) -> None:
    """`body_touches` says a body touches at a margin exactly when the least pair clearance is within it,
    with the obstacles' tree (60 obstacles) and without (5)."""
    rng = np.random.default_rng(count)
    for _ in range(40):
        body = shapes_of([random_shape(k, rng) for k in rng.choice(KINDS, 3)]).arrays
        rows = [slide(random_shape(k, rng), rng.uniform(-2, 2, 3)) for k in rng.choice(KINDS, count)]
        obstacles = shapes_of(rows).arrays
        tree = sphere_tree(obstacles)
        assert (tree.nodes.shape[0] > 0) == (count >= 24)
        least = min(
            shape_pair_clearance(body, i, obstacles, j)
            for i in range(len(body.spheres) + len(body.capsules) + len(body.boxes))
            for j in range(count)
        )
        for margin in (least - 1e-9, least + 1e-9, 1e-4):
            assert body_touches(body, obstacles, tree, margin) == (least <= margin)
