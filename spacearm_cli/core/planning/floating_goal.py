"""Goal connection on a free-floating base, shared by every planner: a damped-least-squares solve to
the target re-aimed as the base reacts (the target seen from the base pose the solve would end at), and
the certified edge to it. The paper's RRT tries it from nodes near the target; the joint-space planners
use it for their goal configurations on a moving base (`floating_edges`).
"""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.floating.momentum import base_edge_into
from spacearm_cli.core.floating.pose import place_points_into, quat_matrix_into, to_base_into
from spacearm_cli.core.ik.dls import DEFAULT_DAMPING, DEFAULT_MAX_ERROR_STEP, dls_solve_into
from spacearm_cli.core.ik.pose import CONNECT_ANGLE_AIM, dls_pose_solve_into, end_frame_into, rotation_vector
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import distance3, joint_positions_into
from spacearm_cli.core.records import ArmArrays, BaseArrays, EdgeMotion, GoalArrays

# Goal connection: DLS iterations per attempt, and the accuracy it aims at (well inside any tolerance).
CONNECT_ITERS = 100
CONNECT_AIM = 1e-5
# Goal connection with a moving base: rounds of (solve, integrate, correct the aim).
_CONNECT_ROUNDS = 6


@njit(cache=True)
def goal_edge_floating(
    arm: ArmArrays,
    base: BaseArrays,
    q_from: FloatArray,
    pose_from: FloatArray,
    q_seed: FloatArray,
    target: FloatArray,
    q_goal: FloatArray,
    pose_goal: FloatArray,
    pts: FloatArray,
    motion: EdgeMotion,
    dls_errors: FloatArray,
) -> float:
    """Goal connection with a moving base: solve for the target in the base frame of `pose_from`, from
    `q_seed`, integrate the edge from `q_from`, and correct the base-frame aim by the miss in Σ_I until
    it converges (the base's reaction to the connecting motion is a few millimetres, so a handful of
    rounds suffice). Returns the miss [m].

    `motion` receives the base along the last edge tried (`floating.momentum.base_edge_into`), and its
    end `pose_goal`; `pts` (N+1, 3) and `dls_errors` (CONNECT_ITERS,) are scratch."""
    n = arm.lengths.shape[0]
    aim = np.empty(3)
    to_base_into(pose_from, target, aim)
    for k in range(n):
        q_goal[k] = q_seed[k]
    p_I = np.empty((1, 3))
    miss = np.inf
    for _ in range(_CONNECT_ROUNDS):
        dls_solve_into(
            arm, q_goal, aim, CONNECT_ITERS, CONNECT_AIM, DEFAULT_DAMPING, DEFAULT_MAX_ERROR_STEP, dls_errors
        )
        base_edge_into(arm, base, q_from, q_goal, pose_from, motion)
        pose_goal[:] = motion.end
        joint_positions_into(arm, q_goal, pts)
        place_points_into(pose_goal, pts[n : n + 1], p_I)
        miss = distance3(p_I[0], target)
        if miss <= CONNECT_AIM:
            break
        # Aim where the end-effector must be, in the goal pose's base frame, to land on the target.
        for a in range(3):
            p_I[0, a] = target[a] - p_I[0, a]
        R = np.empty((3, 3))
        quat_matrix_into(pose_goal, R)
        for a in range(3):
            aim[a] += R[0, a] * p_I[0, 0] + R[1, a] * p_I[0, 1] + R[2, a] * p_I[0, 2]
    return miss


@njit(cache=True)
def goal_pose_edge_floating(
    arm: ArmArrays,
    base: BaseArrays,
    q_from: FloatArray,
    pose_from: FloatArray,
    q_seed: FloatArray,
    goal: GoalArrays,
    q_goal: FloatArray,
    pose_goal: FloatArray,
    motion: EdgeMotion,
    dls_errors: FloatArray,
) -> tuple[float, float]:
    """`goal_edge_floating` for a full pose (from `q_seed` too): the 6-D solve aims at the target position
    and rotation in the base frame of the current guess of the goal's base pose, and both aims are
    corrected by the misses in Σ_I after each integration. Returns (position miss [m], angle [rad])."""
    n = arm.lengths.shape[0]
    target, rotation = goal.target, goal.rotation
    aim = np.empty(3)
    to_base_into(pose_from, target, aim)
    R_b = np.empty((3, 3))
    quat_matrix_into(pose_from, R_b)
    aim_R = R_b.T @ rotation
    for k in range(n):
        q_goal[k] = q_seed[k]
    z, p, R_e = np.empty((n, 3)), np.empty((n + 1, 3)), np.empty((3, 3))
    w = np.empty(3)
    miss, angle = np.inf, np.inf
    for _ in range(_CONNECT_ROUNDS):
        dls_pose_solve_into(
            arm, q_goal, aim, aim_R, CONNECT_ITERS, CONNECT_AIM, CONNECT_ANGLE_AIM, goal.length, dls_errors
        )
        base_edge_into(arm, base, q_from, q_goal, pose_from, motion)
        pose_goal[:] = motion.end
        end_frame_into(arm, q_goal, z, p, R_e)
        quat_matrix_into(pose_goal, R_b)
        miss = 0.0
        for a in range(3):
            placed = pose_goal[4 + a] + R_b[a, 0] * p[n, 0] + R_b[a, 1] * p[n, 1] + R_b[a, 2] * p[n, 2]
            w[a] = target[a] - placed
            miss += w[a] * w[a]
        miss = np.sqrt(miss)
        angle = rotation_vector(R_b @ R_e, rotation, np.empty(3))
        if miss <= CONNECT_AIM and angle <= CONNECT_ANGLE_AIM:
            break
        # Aim where the end-effector must be, and how turned, in the goal pose's base frame.
        for a in range(3):
            aim[a] += R_b[0, a] * w[0] + R_b[1, a] * w[1] + R_b[2, a] * w[2]
        aim_R = R_b.T @ rotation
    return miss, angle
