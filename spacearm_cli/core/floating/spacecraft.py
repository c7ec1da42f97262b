"""The spacecraft's own motion along a free-floating edge: its body against the inertial obstacles, and
its attitude against the mission's limit (compiled; `spacecraft_clear` checks both).

On a free-floating base the body (`SceneArrays.body`, fixed in the base frame) moves with the base,
while the obstacles stay in Σ_I. Seen from the base, the obstacles drift; `floating.pose` grows them by a
proven bound on that drift along the edge, so a body that clears the grown obstacles clears the real
ones along the whole continuous motion (Eq. 13-14). The arm's motion relative to the base does not move
the body, so the check is static in the base frame: every body shape against every grown obstacle, the
clearance of their cores less both radii. Where that fails, the edge is split at its RK4 nodes and each
interval's obstacles are grown by that interval's own drift (`body_clear`), which is far less on a long
edge: a body that passes a few centimetres from a station's structure is not rejected for the drift of
the whole edge.

The attitude limit (`BaseArrays.max_attitude`) bounds the rotation angle of the base from its start
attitude, the identity, anywhere along the motion (`attitude_within`).
"""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.broad_phase import refit_tree_into
from spacearm_cli.core.floating.pose import obstacles_in_base_into
from spacearm_cli.core.jit import njit
from spacearm_cli.core.records import BaseArrays, EdgeMotion, SceneArrays, ShapeArrays, SphereTree
from spacearm_cli.core.shapes.box_distance import box_box_distance, segment_box_distance
from spacearm_cli.core.shapes.segments import point_segment_distance, segment_segment_distance

_STACK = 128  # tree traversal stack (as `broad_phase`'s)
# The largest estimated integration error of an edge's end pose (quaternion components, metres) the
# planners accept (`floating.momentum`): the verifier fails a path whose poses differ from a 4x finer
# integration by more than 1e-6, errors adding up along the path (twenty such edges; most are ~1e-11). A
# long edge of a light spacecraft needs more RK4 steps than the scenario gives (base.rk4_steps).
INTEGRATION_AIM = 5e-8


@njit(cache=True, inline="always")
def _kind(shapes: ShapeArrays, k: int) -> tuple[int, int]:
    """(kind: 0 sphere, 1 capsule, 2 box; row) of shape index k (spheres, capsules, boxes in order)."""
    ns, nc = shapes.spheres.shape[0], shapes.capsules.shape[0]
    if k < ns:
        return 0, k
    if k < ns + nc:
        return 1, k - ns
    return 2, k - ns - nc


@njit(cache=True, inline="always")
def _axis(shapes: ShapeArrays, kind: int, row: int) -> tuple[FloatArray, FloatArray, float]:
    """A sphere's or capsule's core as a segment (its two ends, equal for a sphere) and its radius [m]."""
    if kind == 0:
        return shapes.spheres[row, :3], shapes.spheres[row, :3], shapes.spheres[row, 3]
    return shapes.capsules[row, :3], shapes.capsules[row, 3:6], shapes.capsules[row, 6]


@njit(cache=True)
def shape_pair_clearance(a: ShapeArrays, i: int, b: ShapeArrays, j: int) -> float:
    """Clearance [m] of shape index i of `a` and shape index j of `b`: the distance of their cores (a
    point, a segment or a solid box, `core.shapes`) less both radii; <= 0 where they touch."""
    ka, ra = _kind(a, i)
    kb, rb = _kind(b, j)
    if ka < 2 and kb < 2:
        p0, p1, r0 = _axis(a, ka, ra)
        q0, q1, r1 = _axis(b, kb, rb)
        if ka == 0 and kb == 0:
            d = point_segment_distance(p0, q0, q0)
        elif ka == 0:
            d = point_segment_distance(p0, q0, q1)
        elif kb == 0:
            d = point_segment_distance(q0, p0, p1)
        else:
            d = segment_segment_distance(p0, p1, q0, q1)
        return d - r0 - r1
    if ka < 2:
        p0, p1, r0 = _axis(a, ka, ra)
        return segment_box_distance(p0, p1, b.boxes, rb) - r0 - b.boxes[rb, 15]
    if kb < 2:
        q0, q1, r1 = _axis(b, kb, rb)
        return segment_box_distance(q0, q1, a.boxes, ra) - r1 - a.boxes[ra, 15]
    return box_box_distance(a.boxes, ra, b.boxes, rb) - a.boxes[ra, 15] - b.boxes[rb, 15]


@njit(cache=True, inline="always")
def _bounding(shapes: ShapeArrays, k: int) -> tuple[float, float, float, float]:
    """A sphere (x, y, z, r) [m] holding shape index k (as `broad_phase.shape_bounds_into` bounds it)."""
    kind, row = _kind(shapes, k)
    if kind == 0:
        s = shapes.spheres[row]
        return s[0], s[1], s[2], s[3]
    if kind == 1:
        c = shapes.capsules[row]
        half = 0.5 * np.sqrt((c[3] - c[0]) ** 2 + (c[4] - c[1]) ** 2 + (c[5] - c[2]) ** 2)
        return 0.5 * (c[0] + c[3]), 0.5 * (c[1] + c[4]), 0.5 * (c[2] + c[5]), half + c[6]
    b = shapes.boxes[row]
    return b[0], b[1], b[2], np.sqrt(b[12] ** 2 + b[13] ** 2 + b[14] ** 2) + b[15]


@njit(cache=True, inline="always")
def _apart(x: tuple[float, float, float, float], y: tuple[float, float, float, float]) -> float:
    """A lower bound [m] on the clearance of anything in sphere x to anything in sphere y."""
    return np.sqrt((x[0] - y[0]) ** 2 + (x[1] - y[1]) ** 2 + (x[2] - y[2]) ** 2) - x[3] - y[3]


@njit(cache=True)
def body_touches(body: ShapeArrays, obstacles: ShapeArrays, tree: SphereTree, margin: float) -> bool:
    """True when some body shape comes within `margin` [m] of some obstacle (both in one frame). Pairs
    whose bounding spheres are farther apart than the margin are skipped, through the obstacles'
    `tree` when it has nodes (they bound the shapes, so a skipped pair cannot touch)."""
    count = obstacles.spheres.shape[0] + obstacles.capsules.shape[0] + obstacles.boxes.shape[0]
    n_body = body.spheres.shape[0] + body.capsules.shape[0] + body.boxes.shape[0]
    stack = np.empty(_STACK, dtype=np.int64)
    nodes = tree.nodes
    for i in range(n_body):
        around = _bounding(body, i)
        if nodes.shape[0] == 0:
            for j in range(count):
                if _apart(around, _bounding(obstacles, j)) > margin:
                    continue
                if shape_pair_clearance(body, i, obstacles, j) <= margin:
                    return True
            continue
        stack[0] = 0
        top = 1
        while top > 0:
            top -= 1
            k = stack[top]
            node = (nodes[k, 0], nodes[k, 1], nodes[k, 2], nodes[k, 3])
            if _apart(around, node) > margin:
                continue
            if tree.children[k, 0] >= 0:
                stack[top] = tree.children[k, 0]
                stack[top + 1] = tree.children[k, 1]
                top += 2
                continue
            for m in range(tree.span[k, 0], tree.span[k, 3]):
                j = tree.items[m]
                if _apart(around, _bounding(obstacles, j)) > margin:
                    continue
                if shape_pair_clearance(body, i, obstacles, j) <= margin:
                    return True
    return False


@njit(cache=True)
def body_clear(
    scene: SceneArrays, grown: SceneArrays, base: BaseArrays, motion: EdgeMotion, work: SceneArrays
) -> bool:
    """True when the body keeps more than `scene.margin` [m] from every obstacle along an edge whose base
    motion is `motion`: against `grown` (the obstacles as `pose.scene_in_base_into` grew them for the
    whole edge), else interval by interval between the RK4 nodes, each with the obstacles placed at the
    interval's first node and grown by its own drift (written into `work`'s, from `pose.edge_scene_of`).
    Always True without a body."""
    if not scene.has_body:
        return True
    if not body_touches(scene.body, grown.obstacles, grown.tree, scene.margin):
        return True
    intervals = motion.speeds.shape[0]
    h = 1.0 / intervals
    for k in range(intervals):
        obstacles_in_base_into(
            scene.obstacles,
            motion.quats[k : k + 2],
            motion.pos[k : k + 2],
            motion.speeds[k : k + 1],
            h,
            base.com,
            work.obstacles,
        )
        refit_tree_into(work.tree, work.obstacles)
        if body_touches(scene.body, work.obstacles, work.tree, scene.margin):
            return False
    return True


@njit(cache=True, inline="always")
def rotation_angle(quat: FloatArray) -> float:
    """The rotation angle [rad] of the attitude quaternion (w, x, y, z) from the identity, in [0, π]."""
    v = np.sqrt(quat[1] * quat[1] + quat[2] * quat[2] + quat[3] * quat[3])
    return 2.0 * np.arctan2(v, abs(quat[0]))


@njit(cache=True)
def attitude_within(base: BaseArrays, motion: EdgeMotion) -> bool:
    """True when the base's rotation angle from its start attitude stays within `base.max_attitude` along
    an edge whose base motion is `motion`. The angle to a fixed attitude is a distance on the rotations,
    so it changes no faster than the base turns, at most ω_k per unit s on interval k (`motion.speeds`);
    between nodes s_k and s_k + h it is at most ``(θ_k + θ_{k+1} + h ω_k) / 2``."""
    limit = base.max_attitude
    if not np.isfinite(limit):
        return True
    intervals = motion.speeds.shape[0]
    h = 1.0 / intervals
    before = rotation_angle(motion.quats[0])
    for k in range(intervals):
        after = rotation_angle(motion.quats[k + 1])
        if 0.5 * (before + after + h * motion.speeds[k, 0]) > limit:
            return False
        before = after
    return True


@njit(cache=True, inline="always")
def integrated_closely(motion: EdgeMotion) -> bool:
    """The edge's base motion was integrated to within `INTEGRATION_AIM` (its RK4 error estimate)."""
    return motion.error[0] <= INTEGRATION_AIM


@njit(cache=True)
def spacecraft_clear(
    scene: SceneArrays, grown: SceneArrays, base: BaseArrays, motion: EdgeMotion, work: SceneArrays
) -> bool:
    """The spacecraft's motion along an edge (`motion`) is allowed: integrated closely enough, its
    attitude within the limit (`attitude_within`) and its body clear of the obstacles (`body_clear`,
    `grown` and `work` as there)."""
    return (
        integrated_closely(motion)
        and attitude_within(base, motion)
        and body_clear(scene, grown, base, motion, work)
    )
