"""The paper's RRT with a free-floating base: goal connection with the base reacting, and the reaction
null space (both compiled, used by `rrt._rrt_chunk`).

With a moving base the obstacles are seen from the base, whose pose along an edge comes from integrating
the zero-momentum motion (`floating.momentum.base_edge_into`); the inertial target is expressed in the
base frame of the node a step starts from (Eq. 13-14).
"""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.collision import EdgeStatus, edge_check
from spacearm_cli.core.floating.momentum import base_edge_into, edge_motion
from spacearm_cli.core.floating.pose import (
    edge_scene_of,
    place_points_into,
    quat_matrix_into,
    scene_in_base_into,
    to_base_into,
)
from spacearm_cli.core.floating.rns import reaction_null_space_step_into
from spacearm_cli.core.floating.spacecraft import spacecraft_clear
from spacearm_cli.core.ik.dls import DEFAULT_DAMPING, DEFAULT_MAX_ERROR_STEP, dls_solve_into
from spacearm_cli.core.ik.pose import CONNECT_ANGLE_AIM, dls_pose_solve_into, end_frame_into, rotation_vector
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import distance3, joint_positions_into
from spacearm_cli.core.planning.rrt.tree import EDGE_STEPS, N_NODES, RRTTree, add_node
from spacearm_cli.core.records import ArmArrays, BaseArrays, EdgeMotion, GoalArrays, SceneArrays

# Goal connection: DLS iterations per attempt, and the accuracy it aims at (well inside any tolerance).
CONNECT_ITERS = 100
CONNECT_AIM = 1e-5
# Goal connection with a moving base: rounds of (solve, integrate, correct the aim).
_CONNECT_ROUNDS = 6
# Midpoint refinements of the reaction-null-space projection (see `floating.rns`).
RNS_ROUNDS = 3
# A reaction-null-space step moving any joint further than this [rad] falls back to FABRIK.
_RNS_MAX_JOINT_STEP = 0.5
# Reaction-null-space extension: tries, halving the step each time, before falling back to FABRIK.
RNS_TRIES = 3
# Goal connection under the reaction null space: at most this many greedy steps.
_RNS_CONNECT_STEPS = 30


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


@njit(cache=True)
def rns_step_fits(q0: FloatArray, q1: FloatArray, lo: FloatArray, hi: FloatArray) -> bool:
    """A reaction-null-space step q0 -> q1 is used if it keeps the joint limits (Eq. 17) and is short
    enough (`_RNS_MAX_JOINT_STEP` per joint) for its linearisation."""
    for k in range(q0.shape[0]):
        if q1[k] < lo[k] or q1[k] > hi[k] or abs(q1[k] - q0[k]) > _RNS_MAX_JOINT_STEP:
            return False
    return True


@njit(cache=True)
def rns_connect(
    arm: ArmArrays,
    scene: SceneArrays,
    goal: GoalArrays,
    base: BaseArrays,
    step: float,
    tree: RRTTree,
    start: int,
) -> tuple[int, float]:
    """Goal connection under the reaction null space: greedy reaction-null-space steps of at most `step`
    [m] from node `start` towards the target, each certified and added as a node, until one is within
    the tolerance (returns its index) or a step fails (-1). Returns (node, its distance to the target
    [m])."""
    target, tol = goal.target, goal.tolerance
    counters = tree.counters
    n = arm.lengths.shape[0]
    node = start
    pts = np.empty((n + 1, 3))
    aim = np.empty(3)
    q1 = np.empty(n)
    pose1 = np.empty(7)
    p_I = np.empty((1, 3))
    motion = edge_motion(base.rk4_steps)
    grown = edge_scene_of(scene)
    body_work = edge_scene_of(scene)
    miss = distance3(tree.ee[node], target)
    for _ in range(_RNS_CONNECT_STEPS):
        if counters[N_NODES] + 1 >= tree.ee.shape[0]:
            return -1, miss  # the tree's arrays are full (one slot kept for the plain connection)
        q0 = tree.q[node]
        pose0 = tree.base[node]
        to_base_into(pose0, target, aim)
        joint_positions_into(arm, q0, pts)
        d = 0.0
        for a in range(3):
            aim[a] -= pts[n, a]
            d += aim[a] * aim[a]
        d = np.sqrt(d)
        if d > step:
            for a in range(3):
                aim[a] *= step / d
        for _ in range(RNS_TRIES):  # a shorter step where a long one leaves the limits
            reaction_null_space_step_into(arm, base, q0, aim, RNS_ROUNDS, q1)
            fits = rns_step_fits(q0, q1, arm.lo, arm.hi)
            if fits:
                break
            for a in range(3):
                aim[a] *= 0.5
        if not fits:
            return -1, miss
        base_edge_into(arm, base, q0, q1, pose0, motion)
        pose1[:] = motion.end
        scene_in_base_into(scene, motion, base.com, grown)
        if not spacecraft_clear(scene, grown, base, motion, body_work):
            return -1, miss
        status, _, _, steps = edge_check(arm, grown, q0, q1)
        counters[EDGE_STEPS] += steps
        if status != EdgeStatus.FREE:
            return -1, miss
        joint_positions_into(arm, q1, pts)
        place_points_into(pose1, pts[n : n + 1], p_I)
        new_miss = distance3(p_I[0], target)
        if not new_miss < miss:
            return -1, miss
        node = add_node(tree, p_I[0], q1, pose1, node)
        miss = new_miss
        if miss <= tol:
            return node, miss
    return -1, miss
