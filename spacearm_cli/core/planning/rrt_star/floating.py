"""RRT* on a free-floating base: its tree's nodes carry their integrated base pose, and a rewiring moves
the base under the whole subtree it re-parents (compiled; `rrt_star.plan_rrt_star` runs it).

The cost is the joint-space length, as on a fixed base. It depends on the configurations alone, but the
base pose at a node depends on the path that reached it, so:

* choose-parent certifies each candidate edge with that candidate's pose, and the new node takes the pose
  its chosen parent's edge ends in;
* rewiring node x through the new node changes the base pose of x and of its whole subtree: every edge of
  the subtree is integrated again and certified with the new poses, and every goal node in it must still
  meet the goal in Σ_I (`_replay_subtree`); only then is the rewiring made (a subtree of more than
  `SUBTREE_MAX` nodes is not re-parented: a rewiring near the root would replay most of the tree);
* goal nodes are solved, not drawn: a goal seed (an IK solution with the base at its start pose, as
  RRT-Connect's) within the near radius of the new node is solved again in the base frame of the new
  node's pose (`floating_edges.floating_goal_into`), and its certified edge adds a goal node.

Rewiring only lowers costs and no goal node is ever removed or invalidated, so the best cost never
increases. Sampling draws a goal seed with probability `goal_bias`; else, once a path of cost c exists,
from the informed set of the seeds (`informed`) with c widened by twice the largest distance of a goal
node from its seed (a shorter path to a goal node lies in it then: ``|q − q_start| + |q − g| ≤ |q −
q_start| + |q − q_goal| + |q_goal − g|``; the widening is what the goal nodes showed, not a bound, so the
sampling is a heuristic, as informed sampling always is), and uniformly in the sampling box before.
Otherwise the iteration is `chunk.star_chunk`'s.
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
    floating_meets_goal,
)
from spacearm_cli.core.planning.joint_space import distance_q, nearest_q, steer_into
from spacearm_cli.core.planning.rrt_star.informed import StarGoals, informed_sample
from spacearm_cli.core.planning.rrt_star.tree import attach, detach, lower_subtree
from spacearm_cli.core.records import ArmArrays, BaseArrays, GoalArrays, SceneArrays

# counters[] slots shared between the compiled loop and Python.
(
    N_NODES,
    ITERATIONS,
    REJ_COLLISION,
    REJ_ATTITUDE,
    BEST_NODE,
    FIRST_SOLUTION,
    REWIRES,
    REPLAYED,
    UNREWIRED,
) = range(9)
N_COUNTERS = 9
SUBTREE_MAX = 64  # the largest subtree a rewiring re-parents (each of its edges is certified again)
_COST_EPS = 1e-12  # [rad] a rewiring must lower a cost by more than this


class FloatingStarTree(NamedTuple):
    """RRT*'s tree on a free-floating base, in capacity rows: configurations `q` (K, N) [rad], base poses
    `base` (K, 7), `parent`, `cost` [rad], children as linked lists (`first_child`, `next_sibling`),
    `is_goal` (K,) int8 (1: a goal node); the scratch `near_idx`, `near_sum`, `stack`, `order` and
    `replayed` (K, 7), the subtree's poses during a rewiring; `best_cost` (1,) [rad] of the cheapest goal
    node (inf: none); `slack` (1,) [rad], the largest distance of a goal node from its seed; `counters`
    (the slots above)."""

    q: FloatArray
    base: FloatArray
    parent: np.ndarray
    cost: FloatArray
    first_child: np.ndarray
    next_sibling: np.ndarray
    is_goal: np.ndarray
    near_idx: np.ndarray
    near_sum: FloatArray
    stack: np.ndarray
    order: np.ndarray
    replayed: FloatArray
    best_cost: FloatArray
    slack: FloatArray
    counters: np.ndarray


class FloatingStarParams(NamedTuple):
    """The loop's settings: the step η [rad], the radius constant γ and cap [rad], the probability of
    drawing a goal seed, the sampling box (N,) [rad] and the goal seeds with their informed-sampling
    frames (`informed.StarGoals`: `q` (K, N) [rad] the seeds)."""

    step: float
    gamma: float
    radius_cap: float
    goal_bias: float
    box_lo: FloatArray
    box_hi: FloatArray
    seeds: StarGoals


@njit(cache=True)
def _free(status: int, counters: np.ndarray) -> bool:
    """True when an edge check found the edge free; else counts its rejection (the check counted
    itself in ``work.stats``)."""
    if status == EDGE_FREE:
        return True
    counters[REJ_ATTITUDE if status == EDGE_ATTITUDE else REJ_COLLISION] += 1
    return False


@njit(cache=True)
def _replay_subtree(
    arm: ArmArrays,
    scene: SceneArrays,
    base: BaseArrays,
    goal: GoalArrays,
    tree: FloatingStarTree,
    work: FloatingWork,
    x: int,
    pose_x: FloatArray,
) -> bool:
    """Node x moved to the base pose `pose_x` (7,): integrate and certify every edge of its subtree with
    the poses that follow, and check its goal nodes still meet the goal; if all pass, store the new poses
    and return True (the tree unchanged otherwise). False too for a subtree of more than `SUBTREE_MAX`."""
    order, replayed, counters = tree.order, tree.replayed, tree.counters
    replayed[x, :] = pose_x
    order[0] = x
    count = 1
    head = 0
    while head < count:
        z = order[head]
        head += 1
        if tree.is_goal[z] and not floating_meets_goal(arm, goal, tree.q[z], replayed[z]):
            return False
        c = tree.first_child[z]
        while c >= 0:
            if count >= SUBTREE_MAX:
                counters[UNREWIRED] += 1
                return False
            status = floating_edge_free(arm, scene, base, tree.q[z], tree.q[c], replayed[z], work)
            counters[REPLAYED] += 1
            if not _free(status, counters):
                return False
            replayed[c, :] = work.motion.end
            order[count] = c
            count += 1
            c = tree.next_sibling[c]
    for i in range(count):
        tree.base[order[i], :] = replayed[order[i]]
    return True


@njit(cache=True)
def _add(
    tree: FloatingStarTree, q: FloatArray, pose: FloatArray, cost: float, parent: int, goal: np.int8
) -> int:
    """Add a node (its configuration, base pose and cost) under `parent`; returns its index."""
    j = tree.counters[N_NODES]
    tree.q[j, :] = q
    tree.base[j, :] = pose
    tree.cost[j] = cost
    tree.first_child[j] = -1
    tree.next_sibling[j] = -1
    tree.is_goal[j] = goal
    attach(tree.parent, tree.first_child, tree.next_sibling, j, parent)
    tree.counters[N_NODES] = j + 1
    return j


@njit(cache=True)
def floating_star_chunk(
    arm: ArmArrays,
    scene: SceneArrays,
    base: BaseArrays,
    goal: GoalArrays,
    params: FloatingStarParams,
    rng: np.random.Generator,
    work: FloatingWork,
    tree: FloatingStarTree,
    stop_at: int,
) -> None:
    """Run RRT* iterations on a free-floating base until `stop_at` in total (see the module docstring)."""
    seeds = params.seeds.q
    k_seeds = seeds.shape[0]
    weights, ball = np.empty(max(k_seeds, 1)), np.empty(arm.lengths.shape[0])
    q_, cost, counters = tree.q, tree.cost, tree.counters
    near_idx, near_sum = tree.near_idx, tree.near_sum
    n = arm.lengths.shape[0]
    q_rand, q_new, q_goal = np.empty(n), np.empty(n), np.empty(n)
    pose_new, pose_goal = np.empty(7), np.empty(7)
    inv_d = 1.0 / n
    while counters[ITERATIONS] < stop_at:
        if counters[N_NODES] + 1 + k_seeds > q_.shape[0]:
            return  # an iteration adds at most 1 + K nodes: the caller grows the arrays and resumes
        counters[ITERATIONS] += 1
        if k_seeds > 0 and rng.random() < params.goal_bias:
            q_rand[:] = seeds[min(int(rng.random() * k_seeds), k_seeds - 1)]
        elif not (
            tree.best_cost[0] < np.inf
            and informed_sample(
                rng, q_[0], params.seeds, tree.best_cost[0] + 2.0 * tree.slack[0], params.box_lo,
                params.box_hi, weights, ball, q_rand,
            )
        ):  # fmt: skip
            for k in range(n):
                q_rand[k] = params.box_lo[k] + rng.random() * (params.box_hi[k] - params.box_lo[k])
        m = counters[N_NODES]
        near, dist = nearest_q(q_, m, q_rand)
        if dist <= 0.0:
            continue
        steer_into(q_[near], q_rand, dist, params.step, q_new)
        status = floating_edge_free(arm, scene, base, q_[near], q_new, tree.base[near], work)
        if not _free(status, counters):
            continue
        pose_new[:] = work.motion.end
        d_near = distance_q(q_[near], q_new)
        r = params.radius_cap
        if m > 1:
            r = min(r, params.gamma * (np.log(m) / m) ** inv_d)
        r = max(r, d_near)
        count = 0
        for i in range(m):
            d = distance_q(q_[i], q_new)
            if d <= r:
                near_idx[count] = i
                near_sum[count] = cost[i] + d
                count += 1
        # Choose the parent: the cheapest candidate whose edge certifies from its own base pose.
        p = near
        c_best = cost[near] + d_near
        while True:
            a_min, s_min = -1, c_best
            for a in range(count):
                if near_sum[a] < s_min and near_idx[a] != near:
                    a_min, s_min = a, near_sum[a]
            if a_min < 0:
                break
            x = near_idx[a_min]
            status = floating_edge_free(arm, scene, base, q_[x], q_new, tree.base[x], work)
            if _free(status, counters):
                p, c_best = x, s_min
                pose_new[:] = work.motion.end
                break
            near_sum[a_min] = np.inf  # tried
        new = _add(tree, q_new, pose_new, c_best, p, np.int8(0))
        # Rewire the near set through the new node, replaying each re-parented subtree.
        for a in range(count):
            x = near_idx[a]
            if x == p or x == 0:
                continue
            c_via = c_best + distance_q(q_new, q_[x])
            if not c_via < cost[x] - _COST_EPS:
                continue
            status = floating_edge_free(arm, scene, base, q_new, q_[x], pose_new, work)
            if not _free(status, counters):
                continue
            if not _replay_subtree(arm, scene, base, goal, tree, work, x, work.motion.end.copy()):
                continue
            delta = cost[x] - c_via
            detach(tree.parent, tree.first_child, tree.next_sibling, x)
            attach(tree.parent, tree.first_child, tree.next_sibling, x, new)
            cost[x] = c_via
            lower_subtree(cost, tree.first_child, tree.next_sibling, x, delta, tree.stack)
            counters[REWIRES] += 1
        # Goals: the seeds near the new node, solved again on its base pose.
        for g in range(k_seeds):
            dg = distance_q(q_new, seeds[g])
            if dg > r or not c_best + dg < tree.best_cost[0]:
                continue
            status = floating_goal_into(
                arm, scene, base, goal, q_new, pose_new, seeds[g], work, q_goal, pose_goal
            )
            if _free(status, counters):
                c_goal = c_best + distance_q(q_new, q_goal)
                if c_goal < tree.best_cost[0]:
                    _add(tree, q_goal, pose_goal, c_goal, new, np.int8(1))
                    tree.slack[0] = max(tree.slack[0], distance_q(q_goal, seeds[g]))
        for j in range(counters[N_NODES]):
            if tree.is_goal[j] and cost[j] < tree.best_cost[0]:
                tree.best_cost[0] = cost[j]
                counters[BEST_NODE] = j
                if counters[FIRST_SOLUTION] < 0:
                    counters[FIRST_SOLUTION] = counters[ITERATIONS]
