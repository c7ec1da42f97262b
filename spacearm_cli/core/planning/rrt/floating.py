"""The paper's RRT with a free-floating base: the reaction null space (compiled, used by
`kernel._rrt_chunk`); its goal connection with the base reacting is `planning.floating_goal`'s.

With a moving base the obstacles are seen from the base, whose pose along an edge comes from integrating
the zero-momentum motion (`floating.momentum.base_edge_into`); the inertial target is expressed in the
base frame of the node a step starts from (Eq. 13-14).
"""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.edges import counted_edge_check
from spacearm_cli.core.floating.momentum import base_edge_into, edge_motion
from spacearm_cli.core.floating.pose import edge_scene_of, place_points_into, scene_in_base_into, to_base_into
from spacearm_cli.core.floating.rns import reaction_null_space_step_into
from spacearm_cli.core.floating.spacecraft import spacecraft_clear
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import distance3, joint_positions_into
from spacearm_cli.core.planning.rrt.tree import N_NODES, RRTTree, add_node
from spacearm_cli.core.records import ArmArrays, BaseArrays, GoalArrays, SceneArrays

# Midpoint refinements of the reaction-null-space projection (see `floating.rns`).
RNS_ROUNDS = 3
# A reaction-null-space step moving any joint further than this [rad] falls back to FABRIK.
_RNS_MAX_JOINT_STEP = 0.5
# Reaction-null-space extension: tries, halving the step each time, before falling back to FABRIK.
RNS_TRIES = 3
# Goal connection under the reaction null space: at most this many greedy steps.
_RNS_CONNECT_STEPS = 30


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
        if not counted_edge_check(arm, grown, q0, q1, tree.edge_stats):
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
