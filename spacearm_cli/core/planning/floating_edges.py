"""Certified edges and goal connections of the joint-space planners on a free-floating base (compiled).

On a free-floating base the spacecraft's pose at a configuration depends on the path that reached it, so
these planners grow one tree forward from the start, each node carrying the base pose integrated along
the edges above it (docs/free-floating.md). An edge from a node is certified with that node's pose: the
base integrated along it (`floating.momentum.base_edge_into`), its attitude within the limit and its body
clear of the obstacles (`floating.spacecraft`), the obstacles seen from the moving base and grown by their
proven drift (`floating.pose`), and the arm's certified edge check in the base frame
(`edges.edge_free`). A goal is reached by solving the target in the base frame of a node's pose,
with the aim corrected for the base's reaction along the connecting edge (`planning.rrt_floating`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.edges import count_edge, edge_free
from spacearm_cli.core.floating.momentum import base_edge_into, edge_motion
from spacearm_cli.core.floating.pose import edge_scene_of, quat_matrix_into, scene_in_base_into
from spacearm_cli.core.floating.spacecraft import attitude_within, body_clear, integrated_closely
from spacearm_cli.core.ik.pose import end_frame_into, rotation_vector
from spacearm_cli.core.jit import njit
from spacearm_cli.core.planning.floating_goal import (
    CONNECT_ITERS,
    goal_edge_floating,
    goal_pose_edge_floating,
)
from spacearm_cli.core.records import ArmArrays, BaseArrays, EdgeMotion, GoalArrays, SceneArrays

# What `floating_edge_free` found.
EDGE_FREE, EDGE_BLOCKED, EDGE_ATTITUDE = 0, 1, 2


class FloatingWork(NamedTuple):
    """Scratch of the floating edge checks (`floating_work`): the base along the edge being checked, the
    obstacles as it sees them and the body's finer check's, the goal solves' own, and the statistics of
    the checks made with it (`edges.EdgeStats`)."""

    motion: EdgeMotion
    grown: SceneArrays
    body: SceneArrays
    pts: FloatArray
    dls_errors: FloatArray
    stats: np.ndarray


@njit(cache=True)
def floating_work(scene: SceneArrays, base: BaseArrays, n: int, stats: np.ndarray) -> FloatingWork:
    """Scratch for the floating edge checks of an N-joint arm in `scene`, counting them in the
    edge-statistics array `stats` (`edges.new_edge_stats`)."""
    return FloatingWork(
        edge_motion(base.rk4_steps),
        edge_scene_of(scene),
        edge_scene_of(scene),
        np.empty((n + 1, 3)),
        np.empty(CONNECT_ITERS),
        stats,
    )


@njit(cache=True, inline="always")
def _blocked(work: FloatingWork, status: int) -> int:
    """Count a check that failed before the arm's own check (no configuration evaluated); returns `status`."""
    count_edge(work.stats, False, 0)
    return status


@njit(cache=True)
def certify_motion(
    arm: ArmArrays, scene: SceneArrays, base: BaseArrays, q0: FloatArray, q1: FloatArray, work: FloatingWork
) -> int:
    """The edge q0 -> q1 whose base motion `work.motion` holds already: EDGE_FREE, EDGE_BLOCKED or
    EDGE_ATTITUDE, counted in ``work.stats`` (one check; the configurations the arm's check evaluated)."""
    if not integrated_closely(work.motion):
        return _blocked(work, EDGE_BLOCKED)
    if not attitude_within(base, work.motion):
        return _blocked(work, EDGE_ATTITUDE)
    scene_in_base_into(scene, work.motion, base.com, work.grown)
    if not body_clear(scene, work.grown, base, work.motion, work.body):
        return _blocked(work, EDGE_BLOCKED)
    return EDGE_FREE if edge_free(arm, work.grown, q0, q1, work.stats) else EDGE_BLOCKED


@njit(cache=True)
def floating_edge_free(
    arm: ArmArrays,
    scene: SceneArrays,
    base: BaseArrays,
    q0: FloatArray,
    q1: FloatArray,
    pose0: FloatArray,
    work: FloatingWork,
) -> int:
    """Certify the straight edge q0 -> q1 from the base pose pose0 (7,): `certify_motion` after integrating
    the base along it (its end pose then in ``work.motion.end``)."""
    base_edge_into(arm, base, q0, q1, pose0, work.motion)
    return certify_motion(arm, scene, base, q0, q1, work)


@njit(cache=True)
def floating_goal_into(
    arm: ArmArrays,
    scene: SceneArrays,
    base: BaseArrays,
    goal: GoalArrays,
    q_from: FloatArray,
    pose_from: FloatArray,
    q_seed: FloatArray,
    work: FloatingWork,
    q_goal: FloatArray,
    pose_goal: FloatArray,
) -> int:
    """Solve the target from the node (q_from, pose_from), seeded at `q_seed`, into q_goal (N,) and its
    base pose pose_goal (7,), and certify the edge to it: EDGE_FREE when the goal configuration meets the
    tolerances in Σ_I, keeps the joint limits and its edge is certified; else EDGE_BLOCKED or
    EDGE_ATTITUDE. One check in ``work.stats``, also when no goal configuration was found."""
    if goal.oriented:
        err, angle = goal_pose_edge_floating(
            arm, base, q_from, pose_from, q_seed, goal, q_goal, pose_goal, work.motion, work.dls_errors
        )
        if angle > goal.angular_tolerance:
            return _blocked(work, EDGE_BLOCKED)
    else:
        err = goal_edge_floating(
            arm, base, q_from, pose_from, q_seed, goal.target, q_goal, pose_goal, work.pts, work.motion,
            work.dls_errors,
        )  # fmt: skip
    if not err <= goal.tolerance:
        return _blocked(work, EDGE_BLOCKED)
    for k in range(q_goal.shape[0]):
        if q_goal[k] < arm.lo[k] or q_goal[k] > arm.hi[k]:
            return _blocked(work, EDGE_BLOCKED)
    return certify_motion(arm, scene, base, q_from, q_goal, work)


@njit(cache=True)
def floating_meets_goal(arm: ArmArrays, goal: GoalArrays, q: FloatArray, pose: FloatArray) -> bool:
    """The end-effector of configuration q, placed by the base pose (7,), is within the goal's tolerance
    of the target in Σ_I (and, for a full pose, within its angular tolerance of the target rotation)."""
    n = arm.lengths.shape[0]
    z, p, R_e = np.empty((n, 3)), np.empty((n + 1, 3)), np.empty((3, 3))
    end_frame_into(arm, q, z, p, R_e)
    R_b = np.empty((3, 3))
    quat_matrix_into(pose, R_b)
    miss = 0.0
    for a in range(3):
        placed = pose[4 + a] + R_b[a, 0] * p[n, 0] + R_b[a, 1] * p[n, 1] + R_b[a, 2] * p[n, 2]
        miss += (placed - goal.target[a]) ** 2
    if not np.sqrt(miss) <= goal.tolerance:
        return False
    if goal.oriented:
        return rotation_vector(R_b @ R_e, goal.rotation, np.empty(3)) <= goal.angular_tolerance
    return True
