"""The verifier's distances between a link's axis and every shape, broadcast over any leading axes.

The algorithms differ on purpose from the planners' kernels (`core.shapes`): a segment pair is solved on
the infinite lines and falls back to the four end-point distances, and a segment is measured to a box
through the box's 12 edges and the segment's two end points (see `segment_box_distance_np`). All
distances are between the bare geometric sets (axes, box solids) [m]; a shape's and a link's radii are
subtracted by the caller.

Each is written twice, in plain numpy (``*_np``: the reference, read as the algorithm) and compiled, the
verifier's own: the same steps per element (`_point_segment`, `_segment_segment`, `_segment_box`, which
the compiled clearances of `compiled_geometry` call), and as numba gufuncs broadcast like the numpy forms
(`point_segment_distance`, `segment_segment_distance`, `segment_box_distance`, built on first use; the
numpy references in `clearances` and `body` call them). Tests hold compiled and numpy equal on random
input. No planner kernel is called by either.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

import numpy as np
from numba import float64

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.jit import guvectorize, njit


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


# ---------------------------------------------------------------------------------------------
# The same algorithms, element by element, compiled (numba gufuncs broadcast like the numpy forms).


@njit(cache=True, inline="always")
def _point_segment(
    cx: float, cy: float, cz: float, ax: float, ay: float, az: float, bx: float, by: float, bz: float
) -> float:
    """`point_segment_distance_np` for one point and one segment."""
    ux, uy, uz = bx - ax, by - ay, bz - az
    uu = ux * ux + uy * uy + uz * uz
    t = ((cx - ax) * ux + (cy - ay) * uy + (cz - az) * uz) / (uu if uu > 0.0 else 1.0)
    t = min(max(t, 0.0), 1.0)
    dx, dy, dz = cx - (ax + t * ux), cy - (ay + t * uy), cz - (az + t * uz)
    return np.sqrt(dx * dx + dy * dy + dz * dz)


# A point's three coordinates [m], as the compiled segment distance takes its end points.
Point = tuple[float, float, float]


@njit(cache=True, inline="always")
def _segment_segment(p0: Point, p1: Point, q0: Point, q1: Point) -> float:
    """`segment_segment_distance_np` for one pair of segments p0-p1, q0-q1 (their end points' coordinates)."""
    p0x, p0y, p0z = p0
    p1x, p1y, p1z = p1
    q0x, q0y, q0z = q0
    q1x, q1y, q1z = q1
    ux, uy, uz = p1x - p0x, p1y - p0y, p1z - p0z
    vx, vy, vz = q1x - q0x, q1y - q0y, q1z - q0z
    wx, wy, wz = p0x - q0x, p0y - q0y, p0z - q0z
    a = ux * ux + uy * uy + uz * uz
    b = ux * vx + uy * vy + uz * vz
    c = vx * vx + vy * vy + vz * vz
    d = ux * wx + uy * wy + uz * wz
    e = vx * wx + vy * wy + vz * wz
    ends = min(
        min(
            _point_segment(p0x, p0y, p0z, q0x, q0y, q0z, q1x, q1y, q1z),
            _point_segment(p1x, p1y, p1z, q0x, q0y, q0z, q1x, q1y, q1z),
        ),
        min(
            _point_segment(q0x, q0y, q0z, p0x, p0y, p0z, p1x, p1y, p1z),
            _point_segment(q1x, q1y, q1z, p0x, p0y, p0z, p1x, p1y, p1z),
        ),
    )
    det = a * c - b * b
    if det > 0.0:
        s = (b * e - c * d) / det
        t = (a * e - b * d) / det
        if 0.0 < s < 1.0 and 0.0 < t < 1.0:
            dx, dy, dz = wx + s * ux - t * vx, wy + s * uy - t * vy, wz + s * uz - t * vz
            return min(np.sqrt(dx * dx + dy * dy + dz * dz), ends)
    return ends


@njit(cache=True, inline="always")
def _to_box(box: FloatArray, x: FloatArray) -> tuple[float, float, float]:
    """Rᵀ (x − c) for a box (16,) ``[c, R row-major, ...]``: the point in the box's frame."""
    dx, dy, dz = x[0] - box[0], x[1] - box[1], x[2] - box[2]
    return (
        box[3] * dx + box[6] * dy + box[9] * dz,
        box[4] * dx + box[7] * dy + box[10] * dz,
        box[5] * dx + box[8] * dy + box[11] * dz,
    )


@njit(cache=True)
def _segment_box(a: FloatArray, b: FloatArray, box: FloatArray) -> float:
    """`segment_box_distance_np` for one segment a-b and one box (16,)."""
    ax, ay, az = _to_box(box, a)
    bx, by, bz = _to_box(box, b)
    hx, hy, hz = box[12], box[13], box[14]
    lo, hi = 0.0, 1.0  # slab clipping: does the segment meet the box?
    for ak, bk, hk in ((ax, bx, hx), (ay, by, hy), (az, bz, hz)):
        dk = bk - ak
        if abs(dk) < 1e-300:
            if abs(ak) > hk:
                lo = np.inf
        else:
            t0, t1 = (-hk - ak) / dk, (hk - ak) / dk
            lo, hi = max(lo, min(t0, t1)), min(hi, max(t0, t1))
    if lo <= hi:
        return 0.0
    out_a = max(abs(ax) - hx, 0.0) ** 2 + max(abs(ay) - hy, 0.0) ** 2 + max(abs(az) - hz, 0.0) ** 2
    out_b = max(abs(bx) - hx, 0.0) ** 2 + max(abs(by) - hy, 0.0) ** 2 + max(abs(bz) - hz, 0.0) ** 2
    best = min(np.sqrt(out_a), np.sqrt(out_b))
    A, B, H = (ax, ay, az), (bx, by, bz), (hx, hy, hz)
    for e in range(12):
        i, j = _EDGES_TUPLE[e]
        ci, cj = _CORNERS_TUPLE[i], _CORNERS_TUPLE[j]
        # The edge runs along axis k; seen along k it is a point, and the segment a 2-D segment, whose
        # distance to it is a lower bound (a projection shortens every distance). Where that bound exceeds
        # the least distance so far by far more than rounding, the edge cannot lower it: skipped, the
        # result the same to the last bit.
        _, u, v = _EDGE_AXES[e]
        pu, pv = ci[u] * H[u], ci[v] * H[v]
        du, dv = B[u] - A[u], B[v] - A[v]
        dd = du * du + dv * dv
        t = min(max(((pu - A[u]) * du + (pv - A[v]) * dv) / (dd if dd > 0.0 else 1.0), 0.0), 1.0)
        gu, gv = A[u] + t * du - pu, A[v] + t * dv - pv
        if np.sqrt(gu * gu + gv * gv) - SKIP_MARGIN >= best:
            continue
        d = _segment_segment(
            (ax, ay, az),
            (bx, by, bz),
            (ci[0] * hx, ci[1] * hy, ci[2] * hz),
            (cj[0] * hx, cj[1] * hy, cj[2] * hz),
        )
        best = min(best, d)
    return best


# [m] far more than the rounding of distances of points within 1e5 m (~1e-11): a lower bound this much
# above the least distance found means the exact distance is above it too (`_segment_box`).
SKIP_MARGIN = 1e-9


_CORNERS_TUPLE = tuple(tuple(float(x) for x in row) for row in _CORNERS)
_EDGES_TUPLE = tuple((int(i), int(j)) for i, j in _EDGES)
# Each edge's axis k (where its corners differ) and the other two axes u < v.
_EDGE_AXES = tuple(
    (k, *(a for a in range(3) if a != k))
    for k in (int(np.flatnonzero(_CORNERS[i] != _CORNERS[j])[0]) for i, j in _EDGES)
)


def _point_segment_gu(c: FloatArray, a: FloatArray, b: FloatArray, out: FloatArray) -> None:
    out[0] = _point_segment(c[0], c[1], c[2], a[0], a[1], a[2], b[0], b[1], b[2])


def _segment_segment_gu(
    p0: FloatArray, p1: FloatArray, q0: FloatArray, q1: FloatArray, out: FloatArray
) -> None:
    out[0] = _segment_segment(
        (p0[0], p0[1], p0[2]), (p1[0], p1[1], p1[2]), (q0[0], q0[1], q0[2]), (q1[0], q1[1], q1[2])
    )


def _segment_box_gu(a: FloatArray, b: FloatArray, boxes: FloatArray, out: FloatArray) -> None:
    out[0] = _segment_box(a, b, boxes)


@cache
def _gufuncs() -> tuple[Callable[..., FloatArray], Callable[..., FloatArray], Callable[..., FloatArray]]:
    """The three gufuncs, built on first use: `guvectorize` with explicit signatures compiles (or loads
    its cache) when applied, so at import it would cost ~150 ms that most imports never use."""
    v3 = (float64[:], float64[:], float64[:], float64[:])
    return (
        guvectorize([v3], "(k),(k),(k)->()", cache=True)(_point_segment_gu),
        guvectorize([(*v3, float64[:])], "(k),(k),(k),(k)->()", cache=True)(_segment_segment_gu),
        guvectorize([v3], "(k),(k),(m)->()", cache=True)(_segment_box_gu),
    )


def point_segment_distance(c: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """Compiled `point_segment_distance_np`: points c to segments a-b (..., 3) [m]."""
    return _gufuncs()[0](c, a, b)


def segment_segment_distance(p0: FloatArray, p1: FloatArray, q0: FloatArray, q1: FloatArray) -> FloatArray:
    """Compiled `segment_segment_distance_np`: segments p0-p1 to q0-q1 (..., 3) [m]."""
    return _gufuncs()[1](p0, p1, q0, q1)


def segment_box_distance(a: FloatArray, b: FloatArray, boxes: FloatArray) -> FloatArray:
    """Compiled `segment_box_distance_np`: segments a-b (..., 3) to solid boxes (..., 16) [m]."""
    return _gufuncs()[2](a, b, boxes)
