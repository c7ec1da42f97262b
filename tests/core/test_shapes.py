"""Segment-capsule and segment-box distances, the kernels' and the verifier's, against coal.

coal (the collision library behind pinocchio) measures capsule-capsule and capsule-box pairs on its own.
Pairs are drawn at random, then half of the separated ones are moved along coal's separating direction to
a chosen distance between 1e-8 m and 1e-3 m (near contact); the penetrating ones are checked for the
collision verdict only, since a penetration depth is not what either side computes.
"""

from __future__ import annotations

import dataclasses

import coal
import numpy as np
import pytest

from spacearm_cli.core.shapes.box_distance import segment_box_distance
from spacearm_cli.core.shapes.segments import segment_segment_distance
from spacearm_cli.core.verify.distances import segment_box_distance_np, segment_segment_distance_np

PAIRS = 50_000  # per kind: 10⁵ in all
AGREE_M = 1e-9


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    w, x, y, z = (q := rng.normal(size=4)) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def capsule_pose(a: np.ndarray, b: np.ndarray) -> tuple[coal.Transform3s, float]:
    """coal's capsule lies along its frame's z, centred: the frame and the length of segment a-b."""
    z = (b - a) / np.linalg.norm(b - a)
    x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    return coal.Transform3s(np.column_stack([x, np.cross(z, x), z]), (a + b) / 2), float(
        np.linalg.norm(b - a)
    )


class Coal:
    """coal's signed distance and collision verdict between a link capsule and another shape."""

    def __init__(self) -> None:
        self.request = coal.DistanceRequest()
        self.request.gjk_tolerance = 1e-13
        self.collision = coal.CollisionRequest()

    def distance(self, g1: object, t1: object, g2: object, t2: object) -> tuple[float, np.ndarray]:
        result = coal.DistanceResult()
        d = coal.distance(g1, t1, g2, t2, self.request, result)
        return d, result.getNearestPoint2() - result.getNearestPoint1()

    def collides(self, g1: object, t1: object, g2: object, t2: object) -> bool:
        return bool(coal.collide(g1, t1, g2, t2, self.collision, coal.CollisionResult()))


def _pairs(kind: str, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Random link segments a-b with radii, and `kind` shapes, some moved to near contact by coal."""
    rng = np.random.default_rng(seed)
    checker = Coal()
    a = rng.uniform(-0.5, 0.5, (PAIRS, 3))
    b = a + rng.normal(scale=0.5, size=(PAIRS, 3))
    r = rng.uniform(0.005, 0.1, PAIRS)
    if kind == "capsule":
        shapes = np.empty((PAIRS, 7))
        shapes[:, :3] = rng.uniform(-0.5, 0.5, (PAIRS, 3))
        shapes[:, 3:6] = shapes[:, :3] + rng.normal(scale=0.5, size=(PAIRS, 3))
        shapes[:, 6] = rng.uniform(0.005, 0.1, PAIRS)
    else:
        shapes = np.zeros((PAIRS, 16))
        shapes[:, :3] = rng.uniform(-0.5, 0.5, (PAIRS, 3))
        shapes[:, 3:12] = [random_rotation(rng).ravel() for _ in range(PAIRS)]
        shapes[:, 12:15] = rng.uniform(0.01, 0.5, (PAIRS, 3))
    expected = np.empty(PAIRS)
    collides = np.empty(PAIRS, dtype=bool)
    for i in range(PAIRS):
        t1, length = capsule_pose(a[i], b[i])
        g1 = coal.Capsule(r[i], length)
        g2, t2 = _coal_shape(shapes[i])
        d, direction = checker.distance(g1, t1, g2, t2)
        if d > 0 and i % 2:  # to near contact: slide the shape back along the separating direction
            shift = -(d - 10 ** rng.uniform(-8, -3)) * direction / np.linalg.norm(direction)
            _translate(shapes[i], shift)
            g2, t2 = _coal_shape(shapes[i])
            d, _ = checker.distance(g1, t1, g2, t2)
        expected[i] = d
        collides[i] = checker.collides(g1, t1, g2, t2)
    return a, b, r, shapes, np.column_stack([expected, collides])


def _coal_shape(row: np.ndarray) -> tuple[object, object]:
    if row.shape[0] == 7:
        pose, length = capsule_pose(row[:3], row[3:6])
        return coal.Capsule(row[6], length), pose
    return coal.Box(*(2 * row[12:15])), coal.Transform3s(row[3:12].reshape(3, 3), row[:3])


def _translate(row: np.ndarray, shift: np.ndarray) -> None:
    row[:3] += shift
    if row.shape[0] == 7:
        row[3:6] += shift


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["capsule", "box"])
def test_distances_agree_with_coal(kind: str) -> None:
    a, b, r, shapes, coal_result = _pairs(kind, seed=7 if kind == "capsule" else 8)
    expected, collides = coal_result[:, 0], coal_result[:, 1].astype(bool)
    if kind == "capsule":
        kernel = np.array([segment_segment_distance(a[i], b[i], s[:3], s[3:6]) for i, s in enumerate(shapes)])
        verifier = segment_segment_distance_np(a, b, shapes[:, :3], shapes[:, 3:6])
        other_radius = shapes[:, 6]
    else:
        kernel = np.array([segment_box_distance(a[i], b[i], shapes, i) for i in range(shapes.shape[0])])
        verifier = segment_box_distance_np(a, b, shapes)
        other_radius = shapes[:, 15]
    near = (expected > 0) & (expected < 1e-3)
    assert near.sum() > PAIRS // 4 and collides.sum() > PAIRS // 20  # the draw covers both regimes
    for name, ours in (("kernel", kernel), ("verifier", verifier)):
        clearance = ours - r - other_radius
        separated = ~collides
        worst = float(np.max(np.abs(clearance[separated] - expected[separated])))
        assert worst <= AGREE_M, f"{name}: {worst:.3g} m from coal"
        assert np.array_equal(clearance <= 0, collides), f"{name}: collision verdicts differ from coal"


def test_degenerate_segments_are_points() -> None:
    """A zero-length link is a sphere: its distances are those of its point, on both sides."""
    p = np.array([0.3, -0.2, 0.5])
    q0, q1 = np.array([1.0, 0.0, 0.0]), np.array([1.0, 2.0, 0.0])
    expected = float(np.linalg.norm(p - [1.0, 0.0, 0.0]))
    assert segment_segment_distance(p, p, q0, q1) == pytest.approx(expected, abs=1e-15)
    assert float(segment_segment_distance_np(p, p, q0, q1)) == pytest.approx(expected, abs=1e-15)
    box = np.zeros(16)
    box[3:12] = np.eye(3).ravel()
    box[12:15] = [0.1, 0.1, 0.1]
    corner = float(np.linalg.norm(p - [0.1, -0.1, 0.1]))
    assert segment_box_distance(p, p, box[None], 0) == pytest.approx(corner, abs=1e-15)
    assert float(segment_box_distance_np(p, p, box)) == pytest.approx(corner, abs=1e-15)


def test_a_segment_through_a_box_is_at_distance_zero() -> None:
    box = np.zeros(16)
    box[3:12] = random_rotation(np.random.default_rng(3)).ravel()
    box[12:15] = [0.2, 0.05, 0.3]
    a, b = np.array([-1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
    assert segment_box_distance(a, b, box[None], 0) == 0.0
    assert float(segment_box_distance_np(a, b, box)) == 0.0


def test_every_kind_is_a_field_of_the_world_and_of_the_kernels_records() -> None:
    from spacearm_cli.core.records import ShapeArrays
    from spacearm_cli.core.shapes import KINDS
    from spacearm_cli.core.world import Shapes

    assert [f.name for f in dataclasses.fields(Shapes) if f.name != "labels"] == [k.plural for k in KINDS]
    assert list(ShapeArrays._fields) == [k.plural for k in KINDS]
    for kind in KINDS:
        assert getattr(Shapes(), kind.plural).shape == (0, kind.columns)


def test_each_kinds_mesh_lies_on_its_shape_within_its_extent() -> None:
    # The view and the figures draw a shape from its kind's mesh: every vertex on the surface (the
    # distance to the core equals the radius, or for a box lies on a face), the extent around them all.
    from spacearm_cli.core.shapes import each_shape
    from spacearm_cli.core.world import Shapes, box_row

    rng = np.random.default_rng(4)
    shapes = Shapes(
        spheres=np.array([[0.1, -0.2, 0.3, 0.25]]),
        capsules=np.array([[0.0, 0.0, 0.0, 0.4, 0.1, -0.2, 0.05]]),
        boxes=np.array([box_row([0.2, 0.1, 0.0], [0.3, 0.2, 0.1], rng.uniform(-np.pi, np.pi, 3))]),
    )
    for kind, row, _ in each_shape(shapes):
        v, t = kind.mesh(row)
        assert t.min() >= 0 and t.max() < len(v) and len(t) >= 12
        if kind.name == "box":
            local = (v - row[:3]) @ row[3:12].reshape(3, 3)  # box coordinates
            assert np.allclose(np.abs(local), row[12:15], atol=1e-12)
        else:
            a, b, r = (row[:3], row[:3], row[3]) if kind.name == "sphere" else (row[:3], row[3:6], row[6])
            d = [segment_segment_distance_np(x, x, a[None], b[None])[0] for x in v]
            assert np.allclose(d, r, atol=1e-9)
        lo, hi = kind.extent(row).min(axis=0), kind.extent(row).max(axis=0)
        assert np.all(v >= lo - 1e-12) and np.all(v <= hi + 1e-12)
