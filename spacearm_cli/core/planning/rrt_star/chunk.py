"""RRT*'s compiled loop: one chunk of iterations over the tree (the algorithm is in `rrt_star`'s
docstring, the design in docs/planners.md), and the near-radius constant.

Nearly all of an iteration's time is certified edge checks (on the cluttered scene ~24 per iteration,
~1 in 20 of the choose-parent and rewiring ones free); the brute-force near-set scan is ~1 % (with the
radius cap of 4 η the near set holds ~97 % of the tree there). An edge that ends at a tree node uses that
node's clearances, computed once and kept in the tree, and finer probes (`edge_to_node_free`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.collision import touches
from spacearm_cli.core.edges import EDGE_STEPS, certified_after_probes, count_edge, edge_free, touches_at
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import link_segments_into
from spacearm_cli.core.planning.joint_space import distance_q, nearest_q, steer_into
from spacearm_cli.core.planning.rrt_star.informed import StarGoals, informed_sample
from spacearm_cli.core.planning.rrt_star.tree import (
    BEST_NODE,
    CLEAR_FREE,
    CLEAR_TOUCHING,
    CLEAR_UNKNOWN,
    FIRST_SOLUTION,
    ITERATIONS,
    N_NODES,
    REJ_COLLISION,
    REWIRES,
    StarTree,
    attach,
    detach,
    lower_subtree,
)
from spacearm_cli.core.records import ArmArrays, SceneArrays

_COST_EPS = 1e-12  # [rad] a rewiring must lower a cost by more than this

# Probes of an edge to a free node, in bisection order down to 1/8: `edges.edge_free` probes s = 1, 1/2,
# 1/4, 3/4, but s = 1 is the node itself, and most edges tried by choose-parent and rewiring are blocked
# (~20 of ~21 per iteration on the cluttered scene), by the finer probes in ~1 configuration instead of the
# walk's several. A probe can only reject, and only an edge the certificate would reject as well (it cannot
# certify past a configuration within the margin): the verdicts are edge_free's, in fewer configurations.
_MID_PROBES = (0.5, 0.25, 0.75, 0.125, 0.375, 0.625, 0.875)


class StarParams(NamedTuple):
    """RRT*'s settings in its compiled loop: the step η [rad], the radius constant γ and cap [rad], the
    probability of drawing a missing goal, the sampling box (N,) [rad], and informed sampling on/off."""

    step: float
    gamma: float
    radius_cap: float
    goal_bias: float
    box_lo: FloatArray
    box_hi: FloatArray
    informed: bool


def rrt_star_gamma(box_lo: FloatArray, box_hi: FloatArray) -> float:
    """Karaman & Frazzoli's radius constant ``2 (1 + 1/d)^{1/d} (μ / ζ_d)^{1/d}`` for the box [rad]."""
    d = box_lo.shape[0]
    log_mu = float(np.sum(np.log(box_hi - box_lo)))
    log_zeta = 0.5 * d * math.log(math.pi) - math.lgamma(0.5 * d + 1.0)
    return 2.0 * (1.0 + 1.0 / d) ** (1.0 / d) * math.exp((log_mu - log_zeta) / d)


@njit(cache=True)
def node_clearances_known(
    arm: ArmArrays, scene: SceneArrays, tree: StarTree, i: int, segments: FloatArray, nearest: np.ndarray
) -> bool:
    """True when node i's clearances (``tree.end_links[i]``, ``tree.end_pairs[i]`` [m]) are known and all
    above the margin; computes them first (one configuration, counted in the tree's edge statistics' steps)
    if not yet done.
    `segments` (C, 2, 3) and `nearest` (C,) int64 are scratch."""
    if tree.end_known[i] == CLEAR_UNKNOWN:
        link_segments_into(arm, tree.q[i], segments)
        touched = touches(arm, scene, segments, tree.end_links[i], nearest, tree.end_pairs[i])
        tree.end_known[i] = CLEAR_TOUCHING if touched else CLEAR_FREE
        tree.edge_stats[EDGE_STEPS] += 1
    return tree.end_known[i] == CLEAR_FREE


@njit(cache=True)
def edge_to_node_free(
    arm: ArmArrays,
    scene: SceneArrays,
    q0: FloatArray,
    tree: StarTree,
    j: int,
    q: FloatArray,
    segments: FloatArray,
    per_link: FloatArray,
    nearest: np.ndarray,
    per_pair: FloatArray,
) -> bool:
    """`edges.edge_free` for the edge q0 -> node j (N,) [rad], counted in the tree's edge statistics,
    using node j's known clearances (`node_clearances_known`) for the end: the probes `_MID_PROBES`, then
    `edges.edge_check_to_known`. The same verdict as `edge_free`'s, whose probe at s = 1 only repeats
    what the node's clearances say (free: the tree's nodes are certified), in fewer configurations.
    `q` (N,), `segments` (C, 2, 3), `per_link` (C,), `nearest` (C,) int64, `per_pair` (P,): scratch.
    """
    stats = tree.edge_stats
    q1 = tree.q[j]
    if not node_clearances_known(arm, scene, tree, j, segments, nearest):
        return edge_free(arm, scene, q0, q1, stats)
    probes = 0
    for s in _MID_PROBES:
        probes += 1
        if touches_at(arm, scene, q0, q1, s, q, segments, per_link, nearest, per_pair):
            return count_edge(stats, False, probes)
    return certified_after_probes(arm, scene, q0, q1, tree.end_links[j], tree.end_pairs[j], probes, stats)


@njit(cache=True)
def star_chunk(
    arm: ArmArrays,
    scene: SceneArrays,
    params: StarParams,
    star_goals: StarGoals,
    rng: np.random.Generator,
    tree: StarTree,
    stop_at: int,
) -> None:
    """Run RRT* iterations until `stop_at` iterations in total (see the module docstring).

    Tree state in `tree` (capacity rows); `star_goals.node[g]` is goal g's node (-1: not in the tree);
    `tree.best_cost[0]` is the best goal node's cost (inf: none), its node in counters[BEST_NODE].
    """
    step, gamma, radius_cap, goal_bias = params.step, params.gamma, params.radius_cap, params.goal_bias
    box_lo, box_hi, informed = params.box_lo, params.box_hi, params.informed
    goals, goal_node = star_goals.q, star_goals.node
    tree_q, parent, cost = tree.q, tree.parent, tree.cost
    first_child, next_sibling = tree.first_child, tree.next_sibling
    near_idx, near_sum, stack = tree.near_idx, tree.near_sum, tree.stack
    best_cost, counters = tree.best_cost, tree.counters
    n = arm.lengths.shape[0]
    k_goals = goals.shape[0]
    q_rand = np.empty(n)
    q_new = np.empty(n)
    weights = np.empty(k_goals)
    ball = np.empty(n)
    inv_d = 1.0 / n
    end_known = tree.end_known
    nc = arm.radii.shape[0]
    q_probe = np.empty(n)
    segments = np.empty((nc, 2, 3))
    per_link = np.empty(nc)
    nearest = np.empty(nc, dtype=np.int64)
    per_pair = np.empty(scene.self_pairs.shape[0])
    while counters[ITERATIONS] < stop_at:
        if counters[N_NODES] + 1 + k_goals > tree_q.shape[0]:
            return  # an iteration adds at most 1 + K nodes: the caller grows the arrays and resumes
        counters[ITERATIONS] += 1
        # 1. sample: a missing goal with probability goal_bias, else uniform in the box.
        sampled_goal = -1
        missing = 0
        for g in range(k_goals):
            if goal_node[g] < 0:
                missing += 1
        u = rng.random()
        if missing > 0 and u < goal_bias:
            pick = min(int(rng.random() * missing), missing - 1)
            for g in range(k_goals):
                if goal_node[g] < 0:
                    if pick == 0:
                        sampled_goal = g
                        break
                    pick -= 1
            q_rand[:] = goals[sampled_goal]
        elif not (
            informed
            and best_cost[0] < np.inf
            and informed_sample(
                rng, tree_q[0], star_goals, best_cost[0], box_lo, box_hi, weights, ball, q_rand
            )
        ):
            for k in range(n):
                q_rand[k] = box_lo[k] + rng.random() * (box_hi[k] - box_lo[k])
        # 2. steer from the nearest node and certify.
        m = counters[N_NODES]
        near, dist = nearest_q(tree_q, m, q_rand)
        if dist <= 0.0:
            continue
        landed = steer_into(tree_q[near], q_rand, dist, step, q_new)
        if not edge_free(arm, scene, tree_q[near], q_new, tree.edge_stats):
            counters[REJ_COLLISION] += 1
            continue
        d_near = distance_q(tree_q[near], q_new)
        # q_new's row (the new node's): its clearances are computed when an edge to it is first checked.
        tree_q[m, :] = q_new
        end_known[m] = CLEAR_UNKNOWN
        # 3. near set within the shrinking radius.
        r = radius_cap
        if m > 1:
            r = min(r, gamma * (np.log(m) / m) ** inv_d)
        r = max(r, d_near)  # the nearest node always belongs to it
        count = 0
        for i in range(m):
            acc = 0.0
            for k in range(n):
                dk = tree_q[i, k] - q_new[k]
                acc += dk * dk
            if acc <= r * r:
                near_idx[count] = i
                near_sum[count] = cost[i] + np.sqrt(acc)
                count += 1
        # 4. choose the parent: cheapest certified candidate; the nearest one's edge is known free.
        p = near
        c_best = cost[near] + d_near
        # Candidates in increasing cost + distance, found one at a time, stopping at the first certified
        # one (no later one is cheaper); on the cluttered scene ~19 of the ~20 tried are blocked.
        while True:
            a_min = -1
            s_min = c_best
            for a in range(count):
                if near_sum[a] < s_min and near_idx[a] != near:
                    s_min = near_sum[a]
                    a_min = a
            if a_min < 0:
                break
            x = near_idx[a_min]
            if edge_to_node_free(
                arm, scene, tree_q[x], tree, m, q_probe, segments, per_link, nearest, per_pair
            ):
                p = x
                c_best = s_min
                break
            near_sum[a_min] = np.inf  # tried
        new = m
        cost[new] = c_best
        first_child[new] = -1
        next_sibling[new] = -1
        attach(parent, first_child, next_sibling, new, p)
        counters[N_NODES] = m + 1
        # 5. rewire the near set through the new node.
        for a in range(count):
            x = near_idx[a]
            if x == p:
                continue
            c_via = c_best + distance_q(q_new, tree_q[x])  # cost[x] may have fallen in this loop
            if c_via < cost[x] - _COST_EPS and edge_to_node_free(
                arm, scene, q_new, tree, x, q_probe, segments, per_link, nearest, per_pair
            ):
                delta = cost[x] - c_via
                detach(parent, first_child, next_sibling, x)
                attach(parent, first_child, next_sibling, x, new)
                cost[x] = c_via
                lower_subtree(cost, first_child, next_sibling, x, delta, stack)
                counters[REWIRES] += 1
        # 6. goals.
        if landed and sampled_goal >= 0:
            goal_node[sampled_goal] = new
        for g in range(k_goals):
            if goal_node[g] >= 0 or counters[N_NODES] >= tree_q.shape[0]:
                continue
            dg = distance_q(q_new, goals[g])
            # Only a goal within the near radius, and only if it would beat the best path so far.
            if dg > r or not c_best + dg < best_cost[0]:
                continue
            if edge_free(arm, scene, q_new, goals[g], tree.edge_stats):
                j = counters[N_NODES]
                tree_q[j, :] = goals[g]
                end_known[j] = CLEAR_UNKNOWN
                cost[j] = c_best + dg
                first_child[j] = -1
                next_sibling[j] = -1
                attach(parent, first_child, next_sibling, j, new)
                counters[N_NODES] = j + 1
                goal_node[g] = j
        for g in range(k_goals):
            j = goal_node[g]
            if j >= 0 and cost[j] < best_cost[0]:
                best_cost[0] = cost[j]
                counters[BEST_NODE] = j
                if counters[FIRST_SOLUTION] < 0:
                    counters[FIRST_SOLUTION] = counters[ITERATIONS]
