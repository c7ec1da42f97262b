"""The verifier's geometry compiled (numba, its own kernels), one configuration at a time: forward
kinematics and capsule axes (the twins of `kinematics.frames_np` and `kinematics.segments_of_frames_np`,
sums in the same order), each capsule's clearance to a set of shapes (`clearances`), a capsule pair's
(the self-collision pairs), and each body shape's to the obstacles (`body`), with the distances of
`distances`, which these inline."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.jit import njit
from spacearm_cli.core.verify.distances import (
    _CORNERS_TUPLE,
    _EDGES_TUPLE,
    SKIP_MARGIN,
    _point_segment,
    _segment_box,
    _segment_segment,
)
from spacearm_cli.core.verify.records import ShapeRows


@njit(cache=True)
def _fk(origins: FloatArray, c: FloatArray, s: FloatArray, F: FloatArray) -> None:
    """`kinematics.frames_np` of one configuration (its cosines c and sines s (N,)) into F (N+1, 3, 4):
    rows 0-2."""
    n = origins.shape[0] - 1
    for a in range(3):
        for b in range(4):
            F[0, a, b] = origins[0, a, b]
    for i in range(n + 1):
        if i:
            for a in range(3):
                r0, r1, r2, p = F[i - 1, a, 0], F[i - 1, a, 1], F[i - 1, a, 2], F[i - 1, a, 3]
                for b in range(3):
                    F[i, a, b] = r0 * origins[i, 0, b] + r1 * origins[i, 1, b] + r2 * origins[i, 2, b]
                F[i, a, 3] = r0 * origins[i, 0, 3] + r1 * origins[i, 1, 3] + r2 * origins[i, 2, 3] + p
        if i < n:
            ci, si = c[i], s[i]
            for a in range(3):
                t0, t1 = F[i, a, 0], F[i, a, 1]
                F[i, a, 0] = t0 * ci + t1 * si
                F[i, a, 1] = t1 * ci - t0 * si


@njit(cache=True)
def _axes(F: FloatArray, links: NDArray[np.int64], segs: FloatArray, S: FloatArray) -> None:
    """`kinematics.segments_of_frames_np` of one configuration: capsule axes S (C, 2, 3) from frames F
    (N+1, 3, 4)."""
    for c in range(links.shape[0]):
        f = F[links[c]]
        for e in range(2):
            x0, x1, x2 = segs[c, e, 0], segs[c, e, 1], segs[c, e, 2]
            for a in range(3):
                S[c, e, a] = f[a, 0] * x0 + f[a, 1] * x1 + f[a, 2] * x2 + f[a, 3]


@njit(cache=True)
def _shapes_clearance(a: FloatArray, b: FloatArray, r: float, shapes: ShapeRows, v: float = np.inf) -> float:
    """`clearances._shapes_clearance_np` of one segment a-b (3,) of radius r: its least clearance to
    `shapes` [m], or `v` if less.

    The boxes, whose distance costs most, are taken nearest first by a lower bound (the distance to the
    sphere around each: every point of a box is within its half-diagonal of its centre), and skipped
    where that bound is `distances.SKIP_MARGIN` above the least found: far more than the rounding of
    either, so a skipped box's clearance is above the least, which is the same to the last bit."""
    spheres, capsules, boxes = shapes
    for m in range(spheres.shape[0]):
        sp = spheres[m]
        d = _point_segment(sp[0], sp[1], sp[2], a[0], a[1], a[2], b[0], b[1], b[2]) - r - sp[3]
        v = min(v, d)
    for m in range(capsules.shape[0]):
        cp = capsules[m]
        d = (
            _segment_segment(
                (a[0], a[1], a[2]), (b[0], b[1], b[2]), (cp[0], cp[1], cp[2]), (cp[3], cp[4], cp[5])
            )
            - r
            - cp[6]
        )
        v = min(v, d)
    count = boxes.shape[0]
    if count == 0:
        return v
    lower = np.empty(count)
    first = 0
    for m in range(count):
        bx = boxes[m]
        half = np.sqrt(bx[12] * bx[12] + bx[13] * bx[13] + bx[14] * bx[14])
        centre = _point_segment(bx[0], bx[1], bx[2], a[0], a[1], a[2], b[0], b[1], b[2])
        lower[m] = centre - half - r - bx[15]
        if lower[m] < lower[first]:
            first = m
    for t in range(count):
        m = first if t == 0 else (t - 1 if t <= first else t)  # the nearest first, then the others
        if lower[m] - SKIP_MARGIN >= v:
            continue
        v = min(v, _segment_box(a, b, boxes[m]) - r - boxes[m, 15])
    return v


@njit(cache=True)
def _pair_clearance(S: FloatArray, radii: FloatArray, i: int, j: int) -> float:
    """`clearances.pair_clearances_np` of capsules i and j of one configuration's axes S (C, 2, 3)."""
    d = _segment_segment(
        (S[i, 0, 0], S[i, 0, 1], S[i, 0, 2]), (S[i, 1, 0], S[i, 1, 1], S[i, 1, 2]),
        (S[j, 0, 0], S[j, 0, 1], S[j, 0, 2]), (S[j, 1, 0], S[j, 1, 1], S[j, 1, 2]),
    )  # fmt: skip
    return d - radii[i] - radii[j]


@njit(cache=True)
def _box_corners(box: FloatArray, out: FloatArray) -> None:
    """`body.box_corners_np` of one box (16,) into out (8, 3)."""
    for e in range(8):
        l0 = _CORNERS_TUPLE[e][0] * box[12]
        l1 = _CORNERS_TUPLE[e][1] * box[13]
        l2 = _CORNERS_TUPLE[e][2] * box[14]
        for a in range(3):
            out[e, a] = box[3 + 3 * a] * l0 + box[4 + 3 * a] * l1 + box[5 + 3 * a] * l2 + box[a]


@njit(cache=True)
def _box_shapes_clearance(box: FloatArray, shapes: ShapeRows, v: float = np.inf) -> float:
    """`body._boxes_to_shapes_np` of one (rounded) box (16,): its least clearance to `shapes` [m], or `v`
    if less."""
    spheres, capsules, boxes = shapes
    r = box[15]
    a, b = np.empty(3), np.empty(3)  # (contiguous: a slice would compile `_segment_box` a second time)
    for m in range(spheres.shape[0]):
        a[:] = spheres[m, :3]
        v = min(v, _segment_box(a, a, box) - r - spheres[m, 3])
    for m in range(capsules.shape[0]):
        a[:] = capsules[m, :3]
        b[:] = capsules[m, 3:6]
        v = min(v, _segment_box(a, b, box) - r - capsules[m, 6])
    if boxes.shape[0] == 0:
        return v
    mine = np.empty((8, 3))
    theirs = np.empty((8, 3))
    _box_corners(box, mine)
    for m in range(boxes.shape[0]):
        other = boxes[m]
        _box_corners(other, theirs)
        d = np.inf
        for e in range(12):
            i, j = _EDGES_TUPLE[e]
            d = min(d, _segment_box(mine[i], mine[j], other))
        for e in range(12):
            i, j = _EDGES_TUPLE[e]
            d = min(d, _segment_box(theirs[i], theirs[j], box))
        v = min(v, d - r - other[15])
    return v


@njit(cache=True)
def _body_clearances(
    body: ShapeRows, obstacles: ShapeRows, R: FloatArray, rb: FloatArray, out: FloatArray
) -> None:
    """`body.body_obstacle_clearances_np` at one base pose (R (3, 3), r_b (3,)): each body shape's least
    clearance to the obstacles into out (B,), the body placed as `body.placed_body_np` does."""
    a, b = np.empty(3), np.empty(3)
    box = np.empty(16)
    spheres, capsules, boxes = body
    k = 0
    for m in range(spheres.shape[0]):
        for e in range(3):
            a[e] = R[e, 0] * spheres[m, 0] + R[e, 1] * spheres[m, 1] + R[e, 2] * spheres[m, 2] + rb[e]
        out[k] = _shapes_clearance(a, a, spheres[m, 3], obstacles)
        k += 1
    for m in range(capsules.shape[0]):
        c = capsules[m]
        for e in range(3):
            a[e] = R[e, 0] * c[0] + R[e, 1] * c[1] + R[e, 2] * c[2] + rb[e]
            b[e] = R[e, 0] * c[3] + R[e, 1] * c[4] + R[e, 2] * c[5] + rb[e]
        out[k] = _shapes_clearance(a, b, c[6], obstacles)
        k += 1
    for m in range(boxes.shape[0]):
        row = boxes[m]
        for e in range(3):
            box[e] = R[e, 0] * row[0] + R[e, 1] * row[1] + R[e, 2] * row[2] + rb[e]
            for f in range(3):
                box[3 + 3 * e + f] = R[e, 0] * row[3 + f] + R[e, 1] * row[6 + f] + R[e, 2] * row[9 + f]
        for e in range(12, 16):
            box[e] = row[e]
        out[k] = _box_shapes_clearance(box, obstacles)
        k += 1
