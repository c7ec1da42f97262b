"""The collision model (Eq. 8-12 of the paper, extended) at one configuration, as compiled kernels.

Link i is a capsule: a segment fixed in its frame (for a DH arm, from joint i to joint i+1, the last
link ending at the end-effector; `records.ArmArrays.segments`) swept by a sphere of radius r_Li. It is
checked against every obstacle (spheres, capsules and boxes, `core.shapes`), against the spacecraft's
body unless the link is mounted on it, and against every non-adjacent link (`world.self_pairs`). A
clearance is the distance between the two cores minus both radii; Eq. 12 calls a clearance ``<= 0`` a
collision. For a sphere, Eq. 10 is the distance to the infinite line and Eq. 11 the distance to the
nearer end point; the clamped projection below gives exactly the segment distance they describe between
them. The certified check of a continuous motion between two configurations is `core.edges`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.broad_phase import tree_nearest_into
from spacearm_cli.core.jit import njit
from spacearm_cli.core.records import ArmArrays, SceneArrays
from spacearm_cli.core.shapes.box_distance import segment_box_distance
from spacearm_cli.core.shapes.segments import (
    point_segment_distance,
    segment_segment_distance,
    segments_distance,
)
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.world import Shapes


@njit(cache=True, inline="always")
def nearest_sphere_into(
    radii: FloatArray,
    segments: FloatArray,
    spheres: FloatArray,
    out: FloatArray,
    nearest: np.ndarray,
    first: int,
) -> None:
    """Lower out[i] to link i's clearance to each sphere (Eq. 10-12) where less, and set nearest[i]."""
    for i in range(radii.shape[0]):
        best = out[i]
        arg = nearest[i]
        for j in range(spheres.shape[0]):
            d = (
                point_segment_distance(spheres[j, :3], segments[i, 0], segments[i, 1])
                - radii[i]
                - spheres[j, 3]
            )
            if d < best:
                best = d
                arg = first + j
        out[i] = best
        nearest[i] = arg


@njit(cache=True)
def _nearest_capsule_into(
    radii: FloatArray,
    segments: FloatArray,
    capsules: FloatArray,
    out: FloatArray,
    nearest: np.ndarray,
    first: int,
) -> None:
    """As `nearest_sphere_into`, for capsules."""
    for i in range(radii.shape[0]):
        for j in range(capsules.shape[0]):
            row = capsules[j]
            d = (
                segment_segment_distance(segments[i, 0], segments[i, 1], row[:3], row[3:6])
                - radii[i]
                - row[6]
            )
            if d < out[i]:
                out[i] = d
                nearest[i] = first + j


@njit(cache=True)
def _nearest_box_into(
    radii: FloatArray,
    segments: FloatArray,
    boxes: FloatArray,
    out: FloatArray,
    nearest: np.ndarray,
    first: int,
) -> None:
    """As `nearest_sphere_into`, for boxes."""
    for i in range(radii.shape[0]):
        for j in range(boxes.shape[0]):
            d = segment_box_distance(segments[i, 0], segments[i, 1], boxes, j) - radii[i] - boxes[j, 15]
            if d < out[i]:
                out[i] = d
                nearest[i] = first + j


@njit(cache=True)
def _nearest_body_into(
    arm: ArmArrays, scene: SceneArrays, segments: FloatArray, out: FloatArray, nearest: np.ndarray
) -> None:
    """Lower each capsule's clearance by the body's shapes, for those of `scene.body_capsules` only."""
    radii = arm.radii
    body = scene.body
    o = scene.obstacles
    first = o.spheres.shape[0] + o.capsules.shape[0] + o.boxes.shape[0]
    c = np.full(radii.shape[0], np.inf)
    arg = np.full(radii.shape[0], -1, dtype=np.int64)
    nearest_sphere_into(radii, segments, body.spheres, c, arg, first)
    first += body.spheres.shape[0]
    _nearest_capsule_into(radii, segments, body.capsules, c, arg, first)
    first += body.capsules.shape[0]
    _nearest_box_into(radii, segments, body.boxes, c, arg, first)
    for i in range(radii.shape[0]):
        if scene.body_capsules[i] and c[i] < out[i]:
            out[i] = c[i]
            nearest[i] = arg[i]


@njit(cache=True, inline="always")
def link_clearances_into(
    arm: ArmArrays, scene: SceneArrays, segments: FloatArray, out: FloatArray, nearest: np.ndarray
) -> None:
    """Per-link clearance [m] to the nearest obstacle or body shape, and that shape's index (-1 if none).

    Args:
        arm: the arm (its link radii).
        scene: the obstacles, in the frame of `segments`, and the body (`scene.body_capsules` only).
        segments: (N, 2, 3) each link's capsule axis, its end points [m] (`kinematics.link_segments_into`).
        out: (N,) written with the least ``dist(shape, link_i) − r_Li − r_shape`` (+inf when none).
        nearest: (N,) int64, written with the argmin's shape index (see `SceneArrays`).

    The spheres' loop is inlined; capsules, boxes and the body are separate compiled calls, made only when
    the scene has them (kept out of line, they leave the paper's sphere loop as fast as before). Many
    obstacles are searched through their tree instead (`broad_phase`: the same minimum).
    """
    radii = arm.radii
    out[:] = np.inf
    nearest[:] = -1
    o = scene.obstacles
    if scene.tree.nodes.shape[0] > 0:
        tree_nearest_into(radii, segments, o, scene.tree, out, nearest)
    else:
        nearest_sphere_into(radii, segments, o.spheres, out, nearest, 0)
        if o.capsules.shape[0] > 0:
            _nearest_capsule_into(radii, segments, o.capsules, out, nearest, o.spheres.shape[0])
        if o.boxes.shape[0] > 0:
            first = o.spheres.shape[0] + o.capsules.shape[0]
            _nearest_box_into(radii, segments, o.boxes, out, nearest, first)
    if scene.has_body:
        _nearest_body_into(arm, scene, segments, out, nearest)


@njit(cache=True, inline="always")
def pair_clearance(radii: FloatArray, S: FloatArray, i: int, j: int) -> float:
    """Clearance [m] of links i and j: their axes' distance minus both radii (`S`: the link segments)."""
    d = segments_distance(
        S[i, 1, 0] - S[i, 0, 0],
        S[i, 1, 1] - S[i, 0, 1],
        S[i, 1, 2] - S[i, 0, 2],
        S[j, 1, 0] - S[j, 0, 0],
        S[j, 1, 1] - S[j, 0, 1],
        S[j, 1, 2] - S[j, 0, 2],
        S[i, 0, 0] - S[j, 0, 0],
        S[i, 0, 1] - S[j, 0, 1],
        S[i, 0, 2] - S[j, 0, 2],
    )
    return d - radii[i] - radii[j]


@njit(cache=True, inline="always")
def pair_clearances_into(arm: ArmArrays, scene: SceneArrays, segments: FloatArray, out: FloatArray) -> None:
    """Clearance [m] of each link pair of `scene.self_pairs` (P,): their axes' distance minus both radii."""
    pairs = scene.self_pairs
    for p in range(pairs.shape[0]):
        out[p] = pair_clearance(arm.radii, segments, pairs[p, 0], pairs[p, 1])


@njit(cache=True)
def is_plain(scene: SceneArrays) -> bool:
    """The scene is the paper's: a few spheres, no capsule, box or body (the fast path of the loops)."""
    o = scene.obstacles
    return (
        o.capsules.shape[0] == 0
        and o.boxes.shape[0] == 0
        and not scene.has_body
        and scene.tree.nodes.shape[0] == 0
    )


@njit(cache=True)
def touches(
    arm: ArmArrays,
    scene: SceneArrays,
    segments: FloatArray,
    per_link: FloatArray,
    nearest: np.ndarray,
    per_pair: FloatArray,
) -> bool:
    """True when some link comes within `scene.margin` [m] of a shape, the body or another link, at the
    configuration whose link segments are `segments` (N, 2, 3) [m]; the other arguments are scratch
    buffers (N,), (N,) int64 and (P,) that it fills with the clearances."""
    if is_plain(scene):
        per_link[:] = np.inf
        nearest[:] = -1
        nearest_sphere_into(arm.radii, segments, scene.obstacles.spheres, per_link, nearest, 0)
    else:
        link_clearances_into(arm, scene, segments, per_link, nearest)
    least = np.inf
    for i in range(per_link.shape[0]):
        least = min(least, per_link[i])
    if least > scene.margin:  # the pairs only when the shapes leave room (most rejections are by them)
        pair_clearances_into(arm, scene, segments, per_pair)
        for p in range(per_pair.shape[0]):
            least = min(least, per_pair[p])
    return least <= scene.margin


@njit(cache=True)
def clearance(arm: ArmArrays, scene: SceneArrays, segments: FloatArray) -> tuple[float, int, int, int]:
    """Clearance of a configuration [m] and where it is least: (clearance, link, shape, other link).

    `segments` (C, 2, 3) [m] are the configuration's capsule axes; a clearance ``<= 0`` is a collision
    (Eq. 12). The least clearance is (a capsule of) link `link`'s, 0-based, to shape index `shape`
    (`SceneArrays`), or to link `other link` (the other one is -1; all three are -1 with nothing to
    check).
    """
    n = arm.radii.shape[0]
    per_link = np.empty(n)
    nearest = np.empty(n, dtype=np.int64)
    link_clearances_into(arm, scene, segments, per_link, nearest)
    best = np.inf
    link = -1
    shape = -1
    other = -1
    for i in range(n):
        if per_link[i] < best:
            best = per_link[i]
            link = arm.capsule_link[i]
            shape = nearest[i]
    per_pair = np.empty(scene.self_pairs.shape[0])
    pair_clearances_into(arm, scene, segments, per_pair)
    for p in range(per_pair.shape[0]):
        if per_pair[p] < best:
            best = per_pair[p]
            link = arm.capsule_link[scene.self_pairs[p, 0]]
            shape = -1
            other = arm.capsule_link[scene.self_pairs[p, 1]]
    return best, link, shape, other


# ---------------------------------------------------------------------------------------------
# Python-level conveniences over a `Problem` (not for hot loops).


@dataclass(frozen=True, slots=True)
class Contact:
    """Where a configuration's clearance is least: link `link` (0-based) to a shape or another link.

    Attributes:
        clearance: the clearance [m]; ``<= 0`` is a collision (its negation the penetration of two
            capsules, or of the link's radius into a shape when the axis itself enters it).
        link: the link, 0-based (-1 when there is nothing to check).
        what: "obstacle", "body" or "link" ("" when there is nothing to check).
        index: the obstacle's or body shape's index (spheres, capsules, boxes in order), or the other link.
        label: the shape's label (`world.Shapes.labels`), or the other link's name (`Chain.link_names`:
            "link 4", 1-based, for a DH arm).
    """

    clearance: float
    link: int
    what: str
    index: int
    label: str


def configuration_contact(problem: Problem, q: FloatArray, margin: float = 0.0) -> Contact:
    """The least clearance of configuration `q` [rad] of `problem`'s arm, and what it is to."""
    scene = problem.scene_arrays(margin, 1)
    c, link, shape, other = clearance(problem.chain.arrays, scene, problem.chain.link_segments(q))
    n_obstacles = len(problem.obstacles)
    if other >= 0:
        return Contact(float(c), int(link), "link", int(other), problem.chain.link_names[other])
    if shape < 0:
        return Contact(float(c), int(link), "", -1, "")
    if shape < n_obstacles:
        return Contact(float(c), int(link), "obstacle", int(shape), problem.obstacles.labels[shape])
    k = int(shape) - n_obstacles
    return Contact(float(c), int(link), "body", k, problem.body.labels[k])


def configuration_clearance(chain: Chain, obstacles: FloatArray, q: FloatArray) -> tuple[float, int, int]:
    """Clearance [m] of configuration `q` [rad] to sphere obstacles (M, 4) and the closest (link,
    obstacle), 0-based: the paper's model alone (Eq. 8-12), no self-collision."""
    spheres = Shapes(spheres=obstacles)
    problem = Problem(chain, np.zeros(chain.n_joints), np.zeros(3), 0.0, spheres, self_collision=False)
    contact = configuration_contact(problem, q)
    return contact.clearance, contact.link, contact.index
