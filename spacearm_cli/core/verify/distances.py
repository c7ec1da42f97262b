"""The verifier's distances between a link's axis and every shape, in plain numpy, broadcast.

The algorithms differ on purpose from the compiled kernels' (`core.shapes`): a segment pair is solved on
the infinite lines and falls back to the four end-point distances, and a segment is measured to a box
through the box's 12 edges and the segment's two end points (see `segment_box_distance_np`). All
distances are between the bare geometric sets (axes, box solids) [m]; a shape's and a link's radii are
subtracted by the caller.
"""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray


def _dot(u: FloatArray, v: FloatArray) -> FloatArray:
    return np.sum(u * v, axis=-1)


def point_segment_distance_np(c: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """Distance from points c to segments a-b [m] (Eq. 10-11 of the paper: the foot of the
    perpendicular when it falls on the segment, else the nearer end point)."""
    ab = b - a
    ab2 = _dot(ab, ab)
    t = np.clip(_dot(c - a, ab) / np.where(ab2 > 0, ab2, 1.0), 0.0, 1.0)
    foot = a + t[..., None] * ab
    return np.linalg.norm(c - foot, axis=-1)


def segment_segment_distance_np(p0: FloatArray, p1: FloatArray, q0: FloatArray, q1: FloatArray) -> FloatArray:
    """Distance between segments p0-p1 and q0-q1 [m].

    The squared distance is a convex quadratic over the parameter square [0, 1]². If the minimiser of the
    two infinite lines lies inside the square it is the answer; otherwise the minimum lies on the square's
    boundary, where one parameter is 0 or 1: the distance of an end point to the other segment.
    """
    u, v, w = p1 - p0, q1 - q0, p0 - q0
    a, b, c = _dot(u, u), _dot(u, v), _dot(v, v)
    d, e = _dot(u, w), _dot(v, w)
    det = a * c - b * b
    ok = det > 0.0  # the lines are not parallel: their closest points are one candidate (a real pair
    # of points on the segments whenever inside, so never below the true distance, however ill-conditioned)
    safe = np.where(ok, det, 1.0)
    s = (b * e - c * d) / safe
    t = (a * e - b * d) / safe
    inside = ok & (s > 0) & (s < 1) & (t > 0) & (t < 1)
    interior = np.linalg.norm(w + s[..., None] * u - t[..., None] * v, axis=-1)
    ends = np.minimum(
        np.minimum(point_segment_distance_np(p0, q0, q1), point_segment_distance_np(p1, q0, q1)),
        np.minimum(point_segment_distance_np(q0, p0, p1), point_segment_distance_np(q1, p0, p1)),
    )
    return np.where(inside, np.minimum(interior, ends), ends)


# The 12 edges of the unit cube [-1, 1]³ as pairs of corner sign vectors.
_CORNERS = np.array([[x, y, z] for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)])
_EDGES = np.array(
    [(i, j) for i in range(8) for j in range(i + 1, 8) if np.sum(_CORNERS[i] != _CORNERS[j]) == 1]
)


def _to_box_frame(x: FloatArray, boxes: FloatArray) -> FloatArray:
    """Points x (..., 3) in the frame of boxes (..., 16): ``Rᵀ (x − c)``."""
    R = boxes[..., 3:12].reshape(*boxes.shape[:-1], 3, 3)
    return np.einsum("...ba,...b->...a", R, x - boxes[..., :3])


def point_box_distance_np(x: FloatArray, boxes: FloatArray) -> FloatArray:
    """Distance from points x (..., 3) to solid boxes (..., 16) [m]; 0 inside."""
    local = _to_box_frame(x, boxes)
    return np.linalg.norm(np.maximum(np.abs(local) - boxes[..., 12:15], 0.0), axis=-1)


def _segment_hits_box(a: FloatArray, b: FloatArray, half: FloatArray) -> np.ndarray:
    """Whether segments a-b, in box frames, meet the boxes [-h, h] (slab clipping)."""
    d = b - a
    lo = np.zeros(a.shape[:-1])
    hi = np.ones(a.shape[:-1])
    for k in range(3):
        dk, ak, hk = d[..., k], a[..., k], half[..., k]
        flat = np.abs(dk) < 1e-300
        inv = 1.0 / np.where(flat, 1.0, dk)
        t0, t1 = (-hk - ak) * inv, (hk - ak) * inv
        near, far = np.minimum(t0, t1), np.maximum(t0, t1)
        outside = flat & (np.abs(ak) > hk)
        lo = np.where(flat, np.where(outside, np.inf, lo), np.maximum(lo, near))
        hi = np.where(flat, hi, np.minimum(hi, far))
    return lo <= hi


def segment_box_distance_np(a: FloatArray, b: FloatArray, boxes: FloatArray) -> FloatArray:
    """Distance from segments a-b (..., 3) to solid boxes (..., 16) ``[centre (3), R (9, row-major, box
    to frame), half sizes (3), rounding radius]`` [m], the rounding left to the caller; 0 where they meet.

    When they do not meet, the closest pair has the segment's end point on one side, or the box's
    boundary on the other: a face point closest to an interior segment point with the segment parallel
    to that face, in which case an edge or an end point does as well. So the distance is the least of the
    end points' distances to the box and the segment's distances to the box's 12 edges.
    """
    la, lb = _to_box_frame(a, boxes), _to_box_frame(b, boxes)
    half = np.broadcast_to(boxes[..., 12:15], la.shape)
    hits = _segment_hits_box(la, lb, half)
    best = np.minimum(
        np.linalg.norm(np.maximum(np.abs(la) - half, 0.0), axis=-1),
        np.linalg.norm(np.maximum(np.abs(lb) - half, 0.0), axis=-1),
    )
    for i, j in _EDGES:
        e0, e1 = _CORNERS[i] * half, _CORNERS[j] * half
        best = np.minimum(best, segment_segment_distance_np(la, lb, e0, e1))
    return np.where(hits, 0.0, best)
