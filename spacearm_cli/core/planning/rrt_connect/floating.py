"""RRT-Connect on a free-floating base: a forward tree whose nodes carry their integrated base pose, and
greedy connection towards the goal (compiled; `rrt_connect.plan_rrt_connect` runs it).

A goal tree cannot be grown: the base pose at a goal configuration depends on the path that reaches it.
So the start tree alone grows, and RRT-Connect's CONNECT aims at the goal instead of at another tree:

1. draw q_rand uniform in the sampling box; EXTEND the tree towards it by at most ε (`joint_step`) from
   the nearest node, the edge certified with that node's base pose (`floating_edges.floating_edge_free`);
2. from the new node, CONNECT: repeated EXTENDs towards the goal seed nearest it (an IK solution of the
   target with the base at its start pose, `planning.goals`), until the seed is within ε; there, solve the
   target again in the base frame of the last node's pose, seeded at the seed and corrected for the base's
   reaction along the connecting edge (`floating_edges.floating_goal_into`); a certified edge to that
   solution ends the search.

Step 2 also runs once from the start. Every node keeps the joint limits (the sampling box is inside them,
and goal solutions are checked), and every edge is certified with the moving base, its body and its
attitude limit. The loop runs in chunks of `rrt_connect.CHUNK` iterations, as the fixed-base planner's.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.jit import njit
from spacearm_cli.core.planning.floating_edges import (
    EDGE_ATTITUDE,
    EDGE_FREE,
    FloatingWork,
    floating_edge_free,
    floating_goal_into,
)
from spacearm_cli.core.planning.joint_space import distance_q, nearest_q, steer_into
from spacearm_cli.core.records import ArmArrays, BaseArrays, GoalArrays, SceneArrays

# counters[] slots shared between the compiled loop and Python.
(N_NODES, ITERATIONS, REJ_COLLISION, REJ_ATTITUDE, GOAL_NODE, CONNECTS, FULL) = range(7)
N_COUNTERS = 7
_TRAPPED, _ADVANCED, _REACHED = 0, 1, 2


class FloatingTree(NamedTuple):
    """A joint-space tree on a free-floating base, in preallocated rows: configurations `q` (K, N) [rad],
    base poses `base` (K, 7) (`floating.pose`'s layout) and `parent` (K,) int64 (-1 for the root)."""

    q: FloatArray
    base: FloatArray
    parent: np.ndarray


class FloatingConnect(NamedTuple):
    """The loop's settings and goal: the step ε [rad] (L2), the sampling box (N,) [rad], the most EXTENDs
    one CONNECT makes, and the goal seeds (K, N) [rad]."""

    step: float
    box_lo: FloatArray
    box_hi: FloatArray
    max_connect: int
    seeds: FloatArray


@njit(cache=True)
def _extend(
    arm: ArmArrays,
    scene: SceneArrays,
    base: BaseArrays,
    work: FloatingWork,
    tree: FloatingTree,
    counters: np.ndarray,
    near: int,
    q_to: FloatArray,
    step: float,
    q_new: FloatArray,
) -> tuple[int, int]:
    """EXTEND node `near` towards `q_to` by at most `step`: (outcome, the node added or -1)."""
    m = counters[N_NODES]
    if m >= tree.q.shape[0]:
        counters[FULL] = 1  # (the chunk's guard keeps room; never write past the arrays)
        return _TRAPPED, -1
    reached = steer_into(tree.q[near], q_to, distance_q(tree.q[near], q_to), step, q_new)
    status = floating_edge_free(arm, scene, base, tree.q[near], q_new, tree.base[near], work)
    if status != EDGE_FREE:
        counters[REJ_ATTITUDE if status == EDGE_ATTITUDE else REJ_COLLISION] += 1
        return _TRAPPED, -1
    tree.q[m, :] = q_new
    tree.base[m, :] = work.motion.end
    tree.parent[m] = near
    counters[N_NODES] = m + 1
    return (_REACHED if reached else _ADVANCED), m


@njit(cache=True)
def connect_goal(
    arm: ArmArrays,
    scene: SceneArrays,
    base: BaseArrays,
    goal: GoalArrays,
    params: FloatingConnect,
    work: FloatingWork,
    tree: FloatingTree,
    counters: np.ndarray,
    node: int,
) -> bool:
    """CONNECT from `node` towards the goal (step 2 of the module docstring); True when a goal node was
    added (its index in ``counters[GOAL_NODE]``)."""
    n = arm.lengths.shape[0]
    seeds = params.seeds
    g, best = 0, np.inf
    for k in range(seeds.shape[0]):
        d = distance_q(tree.q[node], seeds[k])
        if d < best:
            g, best = k, d
    q_new = np.empty(n)
    pose_goal = np.empty(7)
    x = node
    for _ in range(params.max_connect + 1):
        if distance_q(tree.q[x], seeds[g]) <= params.step:
            m = counters[N_NODES]
            if m >= tree.q.shape[0]:
                counters[FULL] = 1
                return False
            counters[CONNECTS] += 1
            status = floating_goal_into(
                arm, scene, base, goal, tree.q[x], tree.base[x], seeds[g], work, q_new, pose_goal
            )
            if status != EDGE_FREE:
                counters[REJ_ATTITUDE if status == EDGE_ATTITUDE else REJ_COLLISION] += 1
                return False
            tree.q[m, :] = q_new
            tree.base[m, :] = pose_goal
            tree.parent[m] = x
            counters[N_NODES] = m + 1
            counters[GOAL_NODE] = m
            return True
        outcome, x = _extend(arm, scene, base, work, tree, counters, x, seeds[g], params.step, q_new)
        if outcome == _TRAPPED:
            return False
    return False


@njit(cache=True)
def floating_connect_chunk(
    arm: ArmArrays,
    scene: SceneArrays,
    base: BaseArrays,
    goal: GoalArrays,
    params: FloatingConnect,
    rng: np.random.Generator,
    work: FloatingWork,
    tree: FloatingTree,
    counters: np.ndarray,
    stop_at: int,
) -> bool:
    """Run iterations until `stop_at` in total, a goal node is added (True), or an iteration might not
    fit in the arrays (False, FULL set). The first chunk first connects from the start."""
    n = arm.lengths.shape[0]
    q_rand = np.empty(n)
    q_new = np.empty(n)
    worst = params.max_connect + 3  # one EXTEND and a whole CONNECT with its goal node
    root = counters[N_NODES] - 1  # (an int64, as every node index here: a literal 0 would compile twice)
    if (
        counters[ITERATIONS] == 0
        and root == 0
        and connect_goal(arm, scene, base, goal, params, work, tree, counters, root)
    ):
        return True
    while counters[ITERATIONS] < stop_at:
        if counters[N_NODES] + worst > tree.q.shape[0]:
            counters[FULL] = 1
            return False
        counters[ITERATIONS] += 1
        for k in range(n):
            q_rand[k] = params.box_lo[k] + rng.random() * (params.box_hi[k] - params.box_lo[k])
        near, dist = nearest_q(tree.q, counters[N_NODES], q_rand)
        if dist <= 0.0:
            continue
        outcome, a = _extend(arm, scene, base, work, tree, counters, near, q_rand, params.step, q_new)
        if outcome == _TRAPPED:
            continue
        if connect_goal(arm, scene, base, goal, params, work, tree, counters, a):
            return True
    return False
