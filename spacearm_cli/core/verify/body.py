"""The spacecraft's body against the obstacles, in numpy: the body's shapes placed in the inertial frame by
base poses, each shape's clearance to each obstacle (solid boxes through their edges), and the extreme
points that bound how far a shape reaches (for its speed bound)."""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.types import Problem
from spacearm_cli.core.verify.distances import (
    _CORNERS,
    _EDGES,
    point_segment_distance,
    segment_box_distance,
    segment_segment_distance,
)
from spacearm_cli.core.verify.momentum import quat_matrices_np
from spacearm_cli.core.world import Shapes

IDENTITY_POSE = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])  # Σ_b(0) = Σ_I (the paper's inertial frame)


def body_extremes_np(body: Shapes) -> tuple[FloatArray, FloatArray]:
    """Each body shape's extreme points (B, 8, 3) [m], its own frame's (a sphere's centre and a capsule's
    two ends repeated to 8, a box's corners), and its radius (B,) (a box's rounding): the shape is the
    points within the radius of their convex hull."""
    out, radius = [], []
    for row in body.spheres:
        out.append(np.repeat(row[None, :3], 8, axis=0))
        radius.append(row[3])
    for row in body.capsules:
        out.append(np.repeat(row[None, :6].reshape(2, 3), 4, axis=0))
        radius.append(row[6])
    for row in body.boxes:
        out.append(box_corners_np(row))
        radius.append(row[15])
    return np.array(out, dtype=np.float64).reshape(-1, 8, 3), np.array(radius, dtype=np.float64)


def box_corners_np(box: FloatArray) -> FloatArray:
    """The 8 corners (..., 8, 3) [m] of boxes (..., 16), in the order of `distances._CORNERS`: ``c + R (±h)``,
    the sum written out in index order."""
    local = _CORNERS * box[..., None, 12:15]  # (..., 8, 3)
    R = box[..., None, 3:12].reshape(*box.shape[:-1], 1, 3, 3)
    return (
        R[..., 0] * local[..., 0, None]
        + R[..., 1] * local[..., 1, None]
        + R[..., 2] * local[..., 2, None]
        + box[..., None, :3]
    )


def placed_body_np(
    body: Shapes, quats: FloatArray, r_b: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The body's shapes (base frame) placed in Σ_I by K base poses: spheres (K, S, 4), capsules (K, C, 7),
    boxes (K, B, 16) [m] (a box's axes turned by the attitude: ``R_b R_box``)."""
    R = quat_matrices_np(quats)  # (K, 3, 3)
    k = quats.shape[0]

    def place(x: FloatArray) -> FloatArray:  # (M, 3) points -> (K, M, 3), summed in index order
        return (
            R[:, None, :, 0] * x[None, :, 0, None]
            + R[:, None, :, 1] * x[None, :, 1, None]
            + R[:, None, :, 2] * x[None, :, 2, None]
            + r_b[:, None, :]
        )

    spheres = np.empty((k, body.spheres.shape[0], 4))
    spheres[..., :3] = place(body.spheres[:, :3])
    spheres[..., 3] = body.spheres[:, 3]
    capsules = np.empty((k, body.capsules.shape[0], 7))
    capsules[..., :3] = place(body.capsules[:, :3])
    capsules[..., 3:6] = place(body.capsules[:, 3:6])
    capsules[..., 6] = body.capsules[:, 6]
    boxes = np.empty((k, body.boxes.shape[0], 16))
    boxes[..., :3] = place(body.boxes[:, :3])
    axes = body.boxes[:, 3:12].reshape(-1, 3, 3)  # (B, 3, 3)
    turned = (
        R[:, None, :, 0, None] * axes[None, :, None, 0]
        + R[:, None, :, 1, None] * axes[None, :, None, 1]
        + R[:, None, :, 2, None] * axes[None, :, None, 2]
    )
    boxes[..., 3:12] = turned.reshape(k, -1, 9)
    boxes[..., 12:] = body.boxes[:, 12:]
    return spheres, capsules, boxes


def _segments_to_shapes_np(a: FloatArray, b: FloatArray, r: FloatArray, shapes: Shapes) -> FloatArray:
    """Clearance (..., O) [m] of segments a-b (..., 3) of radii r (...) to each of `shapes` (O, in
    shape-index order), cores' distance less both radii."""
    a5, b5, r4 = a[..., None, :], b[..., None, :], r[..., None]
    parts = []
    if shapes.spheres.shape[0]:
        sp = shapes.spheres
        parts.append(point_segment_distance(sp[:, :3], a5, b5) - r4 - sp[:, 3])
    if shapes.capsules.shape[0]:
        cp = shapes.capsules
        parts.append(segment_segment_distance(a5, b5, cp[:, :3], cp[:, 3:6]) - r4 - cp[:, 6])
    if shapes.boxes.shape[0]:
        bx = shapes.boxes
        parts.append(segment_box_distance(a5, b5, bx) - r4 - bx[:, 15])
    if not parts:
        return np.empty((*a.shape[:-1], 0))
    return np.concatenate(parts, axis=-1)


def _boxes_to_shapes_np(boxes: FloatArray, shapes: Shapes) -> FloatArray:
    """Clearance (..., O) [m] of solid boxes (..., 16) (rounded by their radius) to each of `shapes`: a
    sphere's centre or a capsule's axis to the box; another box through the 12 edges of each against the
    other (a closest pair of two convex polyhedra has a point on an edge of one of them, and solids that
    meet have an edge of one meeting the other)."""
    lead = boxes.shape[:-1]
    bx = boxes[..., None, :]
    rb = boxes[..., 15, None]
    parts = []
    if shapes.spheres.shape[0]:
        sp = shapes.spheres
        parts.append(segment_box_distance(sp[:, :3], sp[:, :3], bx) - rb - sp[:, 3])
    if shapes.capsules.shape[0]:
        cp = shapes.capsules
        parts.append(segment_box_distance(cp[:, :3], cp[:, 3:6], bx) - rb - cp[:, 6])
    if shapes.boxes.shape[0]:
        other = shapes.boxes
        mine = box_corners_np(boxes)[..., _EDGES, :]  # (..., 12, 2, 3)
        theirs = box_corners_np(other)[:, _EDGES, :]  # (O, 12, 2, 3)
        d_mine = segment_box_distance(mine[..., None, :, 0, :], mine[..., None, :, 1, :], other[:, None, :])
        d_theirs = segment_box_distance(theirs[..., 0, :], theirs[..., 1, :], bx[..., None, :])
        d = np.minimum(d_mine.min(axis=-1), d_theirs.min(axis=-1))
        parts.append(d - rb - other[:, 15])
    if not parts:
        return np.empty((*lead, 0))
    return np.concatenate(parts, axis=-1)


def body_obstacle_matrix_np(problem: Problem, quats: FloatArray, r_b: FloatArray) -> FloatArray:
    """Clearance (K, B, O) [m] of each body shape, placed by K base poses, to each obstacle (Σ_I)."""
    spheres, capsules, boxes = placed_body_np(problem.body, quats, r_b)
    o = problem.obstacles
    parts = [
        _segments_to_shapes_np(spheres[..., :3], spheres[..., :3], spheres[..., 3], o),
        _segments_to_shapes_np(capsules[..., :3], capsules[..., 3:6], capsules[..., 6], o),
        _boxes_to_shapes_np(boxes, o),
    ]
    return np.concatenate(parts, axis=1)


def body_obstacle_clearances_np(problem: Problem, quats: FloatArray, r_b: FloatArray) -> FloatArray:
    """(K, B) [m]: each body shape's least clearance to the obstacles at K base poses (+inf with none)."""
    matrix = body_obstacle_matrix_np(problem, quats, r_b)
    return matrix.min(axis=2, initial=np.inf)
