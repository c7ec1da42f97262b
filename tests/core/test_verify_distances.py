"""The verifier's compiled distances (numba gufuncs) against its numpy reference, element for element."""

from __future__ import annotations

import numpy as np
import pytest

from spacearm_cli.core.verify import distances as D
from spacearm_cli.core.world import box_row


def _cases(rng: np.random.Generator, k: int) -> np.ndarray:
    """(4, k, 3) end points: random, with degenerate (point) segments, parallel and collinear pairs."""
    P = rng.normal(size=(4, k, 3))
    P[1, : k // 8] = P[0, : k // 8]  # a point segment
    P[3, k // 8 : k // 4] = P[2, k // 8 : k // 4]
    shift = rng.normal(size=(k // 4, 3))
    P[2, k // 4 : k // 2] = P[0, k // 4 : k // 2] + shift  # parallel: q = p + shift, same direction
    P[3, k // 4 : k // 2] = P[1, k // 4 : k // 2] + shift
    P[2, k // 2 : 5 * k // 8] = (
        P[0, k // 2 : 5 * k // 8] + 0.5 * (P[1] - P[0])[k // 2 : 5 * k // 8]
    )  # collinear
    return P


def test_point_and_segment_distances_equal_the_numpy_reference() -> None:
    P = _cases(np.random.default_rng(1), 4000)
    np.testing.assert_array_equal(
        D.point_segment_distance(P[2], P[0], P[1]), D.point_segment_distance_np(P[2], P[0], P[1])
    )
    np.testing.assert_array_equal(D.segment_segment_distance(*P), D.segment_segment_distance_np(*P))


@pytest.mark.parametrize("scale", [0.05, 1.0, 3.0])
def test_segment_box_distances_equal_the_numpy_reference(scale: float) -> None:
    """Boxes of random orientation and size, segments that miss, touch, cross or lie inside them."""
    rng = np.random.default_rng(2)
    k = 3000
    P = _cases(rng, k)
    boxes = np.stack(
        [
            box_row(
                rng.normal(size=3), rng.uniform(0.01, 1.0, size=3) * scale, rng.uniform(-np.pi, np.pi, size=3)
            )
            for _ in range(k)
        ]
    )
    np.testing.assert_array_equal(
        D.segment_box_distance(P[0], P[1], boxes), D.segment_box_distance_np(P[0], P[1], boxes)
    )


def test_the_compiled_distances_broadcast_as_numpy_does() -> None:
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(5, 7, 1, 3)), rng.normal(size=(5, 7, 1, 3))
    centres = rng.normal(size=(1, 1, 4, 3))
    boxes = np.stack([box_row(rng.normal(size=3), [0.2, 0.3, 0.4]) for _ in range(4)])[None, None]
    for compiled, reference, args in (
        (D.point_segment_distance, D.point_segment_distance_np, (centres, a, b)),
        (D.segment_segment_distance, D.segment_segment_distance_np, (a, b, centres, centres + 0.5)),
        (D.segment_box_distance, D.segment_box_distance_np, (a, b, boxes)),
    ):
        out = compiled(*args)
        assert out.shape == (5, 7, 4)
        np.testing.assert_array_equal(out, reference(*args))
