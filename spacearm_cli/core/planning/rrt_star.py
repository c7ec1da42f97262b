"""Joint-space informed RRT* (Karaman & Frazzoli 2011; Gammell et al. 2014): anytime, asymptotically
optimal.

Cost: the joint-space path length, the sum over edges of |Δq|₂ [rad] (`joint_space`); the
end-effector path length is reported beside it but not optimised.

Each iteration:

1. draw q_rand: with probability `goal_bias` a goal configuration not yet in the tree (uniformly among
   them); otherwise, before a path exists, uniform in the sampling box (`joint_space.sampling_box`), and
   once one of cost c exists, uniform in the informed set — the configurations in the box that could
   lie on a shorter path, ``|q − q_start| + |q − g| < c`` for some goal g, a union of prolate
   hyperspheroids (Gammell et al.'s direct sampling: an ellipsoid chosen in proportion to its volume,
   a uniform point in it, kept with probability 1 / the number of ellipsoids holding it);
2. steer from the nearest node by at most η = `joint_space.joint_step` [rad] (L2, 0.5 rad by default)
   to q_new; keep it only if that edge is certified free (`collision.edge_check`, the margin and budget
   of the options);
3. near set: the nodes within ``r_n = min(γ (log n / n)^{1/d}, RADIUS_CAP · η)`` of q_new (n nodes,
   d joints), with ``γ = 2 (1 + 1/d)^{1/d} (μ / ζ_d)^{1/d}`` — Karaman & Frazzoli's bound for RRT*'s
   radius, μ the box's volume (an upper bound of the free space's), ζ_d the unit d-ball's volume. On
   the paper arm γ ≈ 10 rad, so the cap (4 η = 2 rad by default) rules for any practical tree size;
   measured on the paper scenario (20 seeds, 2000 iterations), a 1 rad cap, below the start-goal
   distance, leaves the median path 36 % longer, and a 5 rad cap takes 1.7x the time of 2 rad for
   the same length;
4. choose the parent: the near node minimising cost + |q − q_new| whose edge certifies (candidates in
   increasing order of that sum, checked until one passes; the nearest node's edge is already known
   free, so only cheaper candidates are checked);
5. rewire: every near node x with cost(q_new) + |q_new − x| < cost(x) whose edge certifies gets q_new
   as its parent, and its subtree's costs fall by the difference;
6. goals: a goal configuration not yet in the tree, within r_n of q_new and cheaper through q_new than
   the best path so far, is added as q_new's child if that edge certifies (a goal drawn in step 1 and
   reached by the steer is the new node itself). Goal nodes are ordinary nodes afterwards, so later
   rewiring shortens the paths to them. (Within r_n rather than η: on the paper scenario the first path
   comes after a median 16 iterations instead of about 140.)

The best path is the cheapest goal node's; rewiring only lowers costs and goal nodes are never removed,
so the best cost never increases from one iteration to the next: for one seed (and the same initial
path, if any), a run with more iterations returns a path no longer than a run with fewer. The run is
anytime: it goes on until `max_iterations` (deterministic) or the wall-clock limit (checked before each
compiled chunk of `CHUNK` iterations) and returns the best path then. Status: EXACT_SOLUTION when it
has a path (the result records whether the time limit stopped it), else ITERATION_LIMIT / TIME_LIMIT;
INVALID_GOAL without goal configurations.

Edges are checked by `joint_space.edge_free`: probes at s = 1/2, 1/4, 3/4 may reject an edge at
once, acceptance is `collision.edge_check`'s certificate (3-9x fewer configurations evaluated, 500-2000
iterations, on a cluttered variant of the paper scene, where informed samples crowd the obstacles).

Storage: arrays that double between chunks as the tree grows (a chunk stops before an iteration that
might not fit: one node per iteration and each goal once): configurations, parent, cost, and children
as linked lists (first child, next sibling) for the cost propagation. Nearest and near queries are
brute force (`joint_space`).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple

import numpy as np
from numba import njit

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.floating.pose import IDENTITY_POSE
from spacearm_cli.core.kinematics import joint_positions_batch
from spacearm_cli.core.planning.goals import planner_goals
from spacearm_cli.core.planning.joint_space import (
    distance_q,
    edge_free,
    joint_path_length,
    nearest_q,
    sampling_box,
    steer_into,
)
from spacearm_cli.core.planning.options import PlannerOptions, PlannerSpec, option
from spacearm_cli.core.planning.rrt_connect import RRTConnectOptions, plan_rrt_connect
from spacearm_cli.core.planning.shortcut import shortcut_path
from spacearm_cli.core.planning.tree import ProgressFn, chain_to_root, doubled_rows
from spacearm_cli.core.records import ArmArrays, SceneArrays, scene_arrays
from spacearm_cli.core.types import PlanResult, Problem, Status

(N_NODES, ITERATIONS, REJ_COLLISION, EDGE_STEPS, BEST_NODE, FIRST_SOLUTION, REWIRES, EDGE_CHECKS) = range(8)
CHUNK = 32  # iterations per compiled chunk: a time limit of a few ms still stops within ~2 ms
MIN_CAPACITY = 4096  # initial tree rows (they double as needed)
_INFORMED_TRIES = 100  # rejected informed draws before falling back to the box
RADIUS_CAP = 4.0  # the near radius never exceeds this many steps η
INFORMED = True  # informed sampling once a path exists (Gammell et al. 2014)
_COST_EPS = 1e-12  # [rad] a rewiring must lower a cost by more than this


@dataclass(frozen=True, kw_only=True)
class RRTStarOptions(PlannerOptions):
    """Joint-space informed RRT*: its own options (and those of `PlannerOptions`)."""

    planner: ClassVar[str] = "rrt-star"

    max_iterations: int = option(1000, "iteration budget: RRT* is anytime and runs all of it", gt=0)
    joint_step: float = option(0.5, "extension step η, |Δq|₂", "rad", gt=0)
    goal_configurations: int = option(
        4, "distinct IK solutions of the target used as joint-space goals", gt=0, le=64
    )
    goal_bias: float = option(
        0.05, "probability of drawing a goal configuration not yet in the tree", ge=0, le=1
    )
    warm_start: bool = option(
        True,
        "start from RRT-Connect's path for the same seed (informed from the "
        "first iteration; never longer than RRT-Connect's)",
    )

    def title(self) -> str:
        return f"rrt-star, p_goal = {self.goal_bias:g}, η = {self.joint_step:g} rad"

    def settings(self, problem: Problem) -> dict[str, Any]:
        return {
            "joint_step_rad": self.joint_step,
            "goal_configurations": self.goal_configurations,
            "goal_bias": self.goal_bias,
            "warm_start": self.warm_start,
        }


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


class StarGoals(NamedTuple):
    """The goal configurations `q` (K, N) [rad], each one's node in the tree `node` (K,) (-1: not in it),
    and their informed-sampling frames (`informed_frames`): `c_min` (K,), `centres` (K, N), `C` (K, N, N)."""

    q: FloatArray
    node: np.ndarray
    c_min: FloatArray
    centres: FloatArray
    C: FloatArray


class StarTree(NamedTuple):
    """RRT*'s tree in capacity rows: `q` (K, N) [rad], `parent`, `cost` [rad] (joint-space length from the
    start), children as linked lists (`first_child`, `next_sibling`); the scratch `near_idx`, `near_sum`
    and `stack`; `best_cost` (1,) [rad] of the best goal node (inf: none); `counters` (the slots above)."""

    q: FloatArray
    parent: np.ndarray
    cost: FloatArray
    first_child: np.ndarray
    next_sibling: np.ndarray
    near_idx: np.ndarray
    near_sum: FloatArray
    stack: np.ndarray
    best_cost: FloatArray
    counters: np.ndarray


def rrt_star_gamma(box_lo: FloatArray, box_hi: FloatArray) -> float:
    """Karaman & Frazzoli's radius constant ``2 (1 + 1/d)^{1/d} (μ / ζ_d)^{1/d}`` for the box [rad]."""
    d = box_lo.shape[0]
    log_mu = float(np.sum(np.log(box_hi - box_lo)))
    log_zeta = 0.5 * d * math.log(math.pi) - math.lgamma(0.5 * d + 1.0)
    return 2.0 * (1.0 + 1.0 / d) ** (1.0 / d) * math.exp((log_mu - log_zeta) / d)


@njit(cache=True)
def _certify(
    arm: ArmArrays, scene: SceneArrays, q0: FloatArray, q1: FloatArray, counters: np.ndarray
) -> bool:
    """`joint_space.edge_free`, counting the check and the configurations it evaluated."""
    free, steps = edge_free(arm, scene, q0, q1)
    counters[EDGE_STEPS] += steps
    counters[EDGE_CHECKS] += 1
    return free


@njit(cache=True)
def _attach(parent: np.ndarray, first_child: np.ndarray, next_sibling: np.ndarray, x: int, p: int) -> None:
    """Make `p` the parent of `x` (x must not be in any child list)."""
    parent[x] = p
    next_sibling[x] = first_child[p]
    first_child[p] = x


@njit(cache=True)
def _detach(parent: np.ndarray, first_child: np.ndarray, next_sibling: np.ndarray, x: int) -> None:
    """Remove `x` from its parent's child list."""
    p = parent[x]
    c = first_child[p]
    if c == x:
        first_child[p] = next_sibling[x]
    else:
        while next_sibling[c] != x:
            c = next_sibling[c]
        next_sibling[c] = next_sibling[x]
    next_sibling[x] = -1
    parent[x] = -1


@njit(cache=True)
def _lower_subtree(
    cost: FloatArray,
    first_child: np.ndarray,
    next_sibling: np.ndarray,
    x: int,
    delta: float,
    stack: np.ndarray,
) -> None:
    """Subtract `delta` from the cost of every node below `x` (x itself excluded); `stack` (capacity,)."""
    top = 0
    c = first_child[x]
    while c >= 0:
        stack[top] = c
        top += 1
        c = next_sibling[c]
    while top > 0:
        top -= 1
        y = stack[top]
        cost[y] -= delta
        c = first_child[y]
        while c >= 0:
            stack[top] = c
            top += 1
            c = next_sibling[c]


def informed_frames(q_start: FloatArray, goals: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Per goal g: ``c_min[g] = |g − q_start|`` [rad], the centre ``(q_start + g) / 2`` (K, N) and an
    orthogonal matrix C (K, N, N) whose first column is the unit vector from q_start to g (a Householder
    reflection; its sign does not matter to a distribution symmetric about the axis)."""
    k, n = goals.shape
    c_min = np.linalg.norm(goals - q_start, axis=1)
    centres = 0.5 * (goals + q_start)
    C = np.empty((k, n, n))
    e1 = np.zeros(n)
    e1[0] = 1.0
    for g in range(k):
        a1 = (goals[g] - q_start) / c_min[g] if c_min[g] > 0 else e1
        v = e1 - a1
        vv = float(v @ v)
        C[g] = np.eye(n) if vv < 1e-24 else np.eye(n) - 2.0 * np.outer(v, v) / vv
    return c_min, np.ascontiguousarray(centres), np.ascontiguousarray(C)


@njit(cache=True)
def _informed_sample(
    rng: np.random.Generator,
    q_start: FloatArray,
    star_goals: StarGoals,
    c_best: float,
    box_lo: FloatArray,
    box_hi: FloatArray,
    weights: FloatArray,
    ball: FloatArray,
    out: FloatArray,
) -> bool:
    """Draw `out` uniformly from the informed set ``{q in box: |q − q_start| + |q − g| < c_best for
    some goal g}`` (Gammell et al. 2014, with several goals: an ellipsoid chosen in proportion to its
    volume, a uniform point in it, kept with probability 1 / the number of ellipsoids holding it).
    Returns False after `_INFORMED_TRIES` rejected draws (the caller samples the box instead)."""
    goals, c_min, centres, C = star_goals.q, star_goals.c_min, star_goals.centres, star_goals.C
    n = q_start.shape[0]
    k = goals.shape[0]
    total = 0.0
    for g in range(k):
        w = 0.0
        if c_min[g] < c_best:
            r2 = 0.5 * np.sqrt(c_best * c_best - c_min[g] * c_min[g])
            w = np.exp(np.log(0.5 * c_best) + (n - 1) * np.log(max(r2, 1e-300)))
        weights[g] = w
        total += w
    if not total > 0.0:
        return False
    for _ in range(_INFORMED_TRIES):
        u = rng.random() * total
        g = 0
        while g < k - 1 and u >= weights[g]:
            u -= weights[g]
            g += 1
        # Uniform in the unit ball: a normal direction, radius u^(1/n).
        norm = 0.0
        for j in range(n):
            ball[j] = rng.standard_normal()
            norm += ball[j] * ball[j]
        rad = rng.random() ** (1.0 / n) / np.sqrt(norm)
        r1 = 0.5 * c_best
        r2 = 0.5 * np.sqrt(max(c_best * c_best - c_min[g] * c_min[g], 0.0))
        ball[0] *= rad * r1
        for j in range(1, n):
            ball[j] *= rad * r2
        inside = True
        for a in range(n):
            acc = centres[g, a]
            for b in range(n):
                acc += C[g, a, b] * ball[b]
            out[a] = acc
            if acc < box_lo[a] or acc > box_hi[a]:
                inside = False
        if not inside:
            continue
        holders = 0
        d_start = distance_q(out, q_start)
        for h in range(k):
            if d_start + distance_q(out, goals[h]) < c_best:
                holders += 1
        if holders > 0 and rng.random() * holders < 1.0:
            return True
    return False


@njit(cache=True)
def _star_chunk(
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
    tree_q, parent, cost, first_child, next_sibling = (
        tree.q,
        tree.parent,
        tree.cost,
        tree.first_child,
        tree.next_sibling,
    )
    near_idx, near_sum, stack, best_cost, counters = (
        tree.near_idx,
        tree.near_sum,
        tree.stack,
        tree.best_cost,
        tree.counters,
    )
    n = arm.dh.shape[0]
    k_goals = goals.shape[0]
    q_rand = np.empty(n)
    q_new = np.empty(n)
    weights = np.empty(k_goals)
    ball = np.empty(n)
    inv_d = 1.0 / n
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
            and _informed_sample(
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
        if not _certify(arm, scene, tree_q[near], q_new, counters):
            counters[REJ_COLLISION] += 1
            continue
        d_near = distance_q(tree_q[near], q_new)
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
        # Candidates in increasing cost + distance, found one at a time (the first usually certifies).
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
            if _certify(arm, scene, tree_q[x], q_new, counters):
                p = x
                c_best = s_min
                break
            near_sum[a_min] = np.inf  # tried
        new = m
        tree_q[new, :] = q_new
        cost[new] = c_best
        first_child[new] = -1
        next_sibling[new] = -1
        _attach(parent, first_child, next_sibling, new, p)
        counters[N_NODES] = m + 1
        # 5. rewire the near set through the new node.
        for a in range(count):
            x = near_idx[a]
            if x == p:
                continue
            c_via = c_best + distance_q(q_new, tree_q[x])  # cost[x] may have fallen in this loop
            if c_via < cost[x] - _COST_EPS and _certify(arm, scene, q_new, tree_q[x], counters):
                delta = cost[x] - c_via
                _detach(parent, first_child, next_sibling, x)
                _attach(parent, first_child, next_sibling, x, new)
                cost[x] = c_via
                _lower_subtree(cost, first_child, next_sibling, x, delta, stack)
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
            if _certify(arm, scene, q_new, goals[g], counters):
                j = counters[N_NODES]
                tree_q[j, :] = goals[g]
                cost[j] = c_best + dg
                first_child[j] = -1
                next_sibling[j] = -1
                _attach(parent, first_child, next_sibling, j, new)
                counters[N_NODES] = j + 1
                goal_node[g] = j
        for g in range(k_goals):
            j = goal_node[g]
            if j >= 0 and cost[j] < best_cost[0]:
                best_cost[0] = cost[j]
                counters[BEST_NODE] = j
                if counters[FIRST_SOLUTION] < 0:
                    counters[FIRST_SOLUTION] = counters[ITERATIONS]


def _seed_tree(q_start: FloatArray, star_goals: StarGoals, path: FloatArray, tree: StarTree) -> None:
    """Put `path` (P, N), start to a goal row, in the empty tree as a chain; it becomes the best path."""
    goals, goal_node = star_goals.q, star_goals.node
    tree_q, parent, cost, first_child, counters = (
        tree.q,
        tree.parent,
        tree.cost,
        tree.first_child,
        tree.counters,
    )
    if not np.array_equal(path[0], q_start):
        raise ValueError("the initial path must start at the start configuration")
    hits = np.flatnonzero(np.all(goals == path[-1], axis=1))
    if hits.size == 0:
        raise ValueError("the initial path must end at one of the goal configurations")
    p = path.shape[0]
    tree_q[:p] = path
    parent[1:p] = np.arange(p - 1)
    first_child[: p - 1] = np.arange(1, p)
    cost[0] = 0.0
    for i in range(1, p):  # the compiled loop's own distance, summed in path order
        cost[i] = cost[i - 1] + distance_q(path[i - 1], path[i])
    goal_node[hits[0]] = p - 1
    tree.best_cost[0] = cost[p - 1]
    counters[N_NODES] = p
    counters[BEST_NODE] = p - 1
    counters[FIRST_SOLUTION] = 0


def plan_rrt_star(
    problem: Problem,
    options: RRTStarOptions,
    rng: np.random.Generator,
    progress: ProgressFn | None = None,
    goals: FloatArray | None = None,
    initial_path: FloatArray | None = None,
    started: float | None = None,
) -> PlanResult:
    """Run joint-space RRT* for `options.max_iterations` (or until `options.time_limit`), return the
    cheapest path found.

    `goals` (K, N) [rad] overrides the goal configurations (default: `goal_configurations`, drawn from
    `rng` first). `initial_path` (P, N) [rad], a path already certified with the same margin from the
    start to one of the goal rows (exactly), seeds the tree as a chain, so that the search is informed
    from its first iteration and its result is never longer (the warm start of `run_rrt_star`). `started`
    (a `time.perf_counter()` reading) is when the time budget began, if before this call: `planning_s`
    and the time limit count from it. `progress(iterations, tree nodes, best distance [m])` is called
    between chunks; the distance is the nearest end-effector's to the target. Fixed base only
    (`UnsupportedProblemError` otherwise; ValueError for an initial path that does not run from the start
    to a goal).
    """
    SPEC.validate(problem, options)
    chain = problem.chain
    arm = chain.arrays
    n = chain.n_joints
    t0 = time.perf_counter() if started is None else started
    goals = planner_goals(problem, options, rng, goals)
    step = float(options.joint_step)
    box_lo, box_hi = sampling_box(problem)
    gamma = rrt_star_gamma(box_lo, box_hi)
    c_min, centres, C = informed_frames(problem.q_start, goals)
    # Rows for max_iterations + K + 1 nodes at most, allocated as needed (doubling between chunks), so
    # that a large budget under a time limit costs nothing up front.
    seed = np.empty((0, n)) if initial_path is None else np.ascontiguousarray(initial_path, dtype=np.float64)
    if initial_path is not None and (seed.ndim != 2 or seed.shape[0] < 2 or seed.shape[1] != n):
        raise ValueError(f"the initial path must be (P >= 2, {n}) configurations, got shape {seed.shape}")
    capacity = min(options.max_iterations, MIN_CAPACITY) + goals.shape[0] + 2 + seed.shape[0]
    tree_q = np.zeros((capacity, n))
    parent = np.full(capacity, -1, dtype=np.int64)
    cost = np.zeros(capacity)
    first_child = np.full(capacity, -1, dtype=np.int64)
    next_sibling = np.full(capacity, -1, dtype=np.int64)
    near_idx = np.empty(capacity, dtype=np.int64)
    near_sum = np.empty(capacity)
    stack = np.empty(capacity, dtype=np.int64)
    star_goals = StarGoals(goals, np.full(goals.shape[0], -1, dtype=np.int64), c_min, centres, C)
    best_cost = np.array([np.inf])
    counters = np.zeros(8, dtype=np.int64)
    tree_q[0] = problem.q_start
    counters[N_NODES] = 1
    counters[BEST_NODE] = counters[FIRST_SOLUTION] = -1

    def tree() -> StarTree:
        return StarTree(
            tree_q, parent, cost, first_child, next_sibling, near_idx, near_sum, stack, best_cost, counters
        )

    start_error = float(np.linalg.norm(chain.end_effector(problem.q_start) - problem.target))
    at_start = start_error <= problem.tolerance
    if seed.shape[0] and not at_start:  # (a start within the tolerance is the path: the seed is not used)
        _seed_tree(problem.q_start, star_goals, seed, tree())
    scene = scene_arrays(problem.obstacles, options.clearance_margin, options.edge_max_steps)
    params = StarParams(
        float(step),
        float(gamma),
        float(RADIUS_CAP * step),
        float(options.goal_bias),
        box_lo,
        box_hi,
        bool(INFORMED),
    )
    status = Status.ITERATION_LIMIT
    time_fired = False
    if goals.shape[0] == 0 and not at_start:
        status = Status.INVALID_GOAL
    while (
        status is not Status.INVALID_GOAL and not at_start and counters[ITERATIONS] < options.max_iterations
    ):
        # Checked before each chunk: a warm start (`started`) may have spent the budget already.
        if options.time_limit is not None and time.perf_counter() - t0 > options.time_limit:
            time_fired = True
            break
        stop_at = min(options.max_iterations, int(counters[ITERATIONS]) + CHUNK)
        if counters[N_NODES] + 1 + goals.shape[0] > tree_q.shape[0]:
            tree_q = doubled_rows(tree_q, 0.0)
            parent, first_child, next_sibling = (
                doubled_rows(a, -1) for a in (parent, first_child, next_sibling)
            )
            cost, near_sum = doubled_rows(cost, 0.0), doubled_rows(near_sum, 0.0)
            near_idx, stack = doubled_rows(near_idx, 0), doubled_rows(stack, 0)
        _star_chunk(arm, scene, params, star_goals, rng, tree(), stop_at)
        if progress is not None:
            m = int(counters[N_NODES])
            d = joint_positions_batch(arm, tree_q[:m])[:, -1] - problem.target
            progress(int(counters[ITERATIONS]), m, float(np.min(np.linalg.norm(d, axis=1))))
    planning_s = time.perf_counter() - t0

    m = int(counters[N_NODES])
    tree_q_out = tree_q[:m].copy()
    tree_ee = joint_positions_batch(arm, tree_q_out)[:, -1].copy()
    path = np.empty(0, dtype=np.int64)
    best_node = int(counters[BEST_NODE])
    if at_start:
        status, path = Status.EXACT_SOLUTION, np.zeros(1, dtype=np.int64)
    elif best_node >= 0:
        status = Status.EXACT_SOLUTION
        path = np.array(chain_to_root(parent, best_node)[::-1], dtype=np.int64)
    elif time_fired:
        status = Status.TIME_LIMIT
    d_ee = np.linalg.norm(tree_ee - problem.target, axis=1)
    best = float(d_ee[path[-1]]) if len(path) else float(np.min(d_ee))
    first = int(counters[FIRST_SOLUTION])
    return PlanResult(
        status=status,
        iterations=int(counters[ITERATIONS]),
        tree_ee=tree_ee,
        tree_q=tree_q_out,
        tree_base=np.tile(IDENTITY_POSE, (m, 1)),
        tree_parent=parent[:m].copy(),
        path=path,
        best_distance=best,
        rejected={"collision": int(counters[REJ_COLLISION]), "joint_limits": 0, "no_progress": 0},
        edge_check_steps=int(counters[EDGE_STEPS]),
        goal_connection_attempts=0,
        planning_s=planning_s,
        algorithm="rrt-star",
        goal_configurations=goals.copy(),
        first_solution_iteration=(0 if at_start else first) if (at_start or first >= 0) else None,
        time_limit_fired=time_fired,
    )


# RRT-Connect's least iteration budget in a warm start (the shipped scenarios' budget): RRT*'s own default
# of 1000 iterations left RRT-Connect without a path in the narrow passage on 1 seed of 50.
WARM_START_ITERATIONS = 20_000


def run_rrt_star(
    problem: Problem, options: RRTStarOptions, rng: np.random.Generator, progress: ProgressFn | None = None
) -> PlanResult:
    """RRT* as the registry runs it: warm-started from RRT-Connect's path when `options.warm_start`.

    The warm start runs RRT-Connect first, with its own default step, RRT*'s common options and goal
    count, at least `WARM_START_ITERATIONS` iterations and the same generator, so it finds exactly the
    path a plain ``rrt-connect`` run with that seed finds (shortened the same way when
    `options.shortcut`); RRT* starts from that path, informed from its first iteration (Gammell et al.
    2014 take their initial solution from any planner). RRT*'s best cost never rises, so its path is
    never longer than RRT-Connect's for the same seed and budget, and it is found whenever RRT-Connect
    finds one. A problem without a solution costs up to that many RRT-Connect iterations first (on a
    trapped start, 0.4 s instead of 2 ms). The time limit covers both planners: RRT-Connect stops at
    it, the shortening of its path is skipped and RRT* runs no iteration once it has passed; so under a
    time limit the guarantee holds when RRT-Connect (and its shortening) finish within it. At fixed
    iteration budgets it is exact (up to rounding: the lengths are sums of the same edge lengths in
    another order, equal to ~1e-15 relative). Without a first path RRT* runs cold.
    """
    SPEC.validate(problem, options)
    if not options.warm_start:
        return plan_rrt_star(problem, options, rng, progress)
    started = time.perf_counter()
    connect = RRTConnectOptions(
        max_iterations=max(options.max_iterations, WARM_START_ITERATIONS),
        time_limit=options.time_limit,
        clearance_margin=options.clearance_margin,
        edge_max_steps=options.edge_max_steps,
        goal_configurations=options.goal_configurations,
    )
    # Progress counts RRT*'s iterations (its budget); during the warm start it shows nodes and distance.
    warm_progress = None if progress is None else (lambda _it, nodes, best: progress(0, nodes, best))
    first = plan_rrt_connect(problem, connect, rng, warm_progress)
    if first.status is Status.INVALID_GOAL or (first.status.success and len(first.path) < 2):
        # Nothing to warm-start from (no goal configurations, or the start is within the tolerance):
        # RRT* finds the same and reports it.
        return plan_rrt_star(
            problem, options, rng, progress, goals=first.goal_configurations, started=started
        )
    initial = None
    if first.status.success:
        initial = first.tree_q[first.path]
        in_time = options.time_limit is None or time.perf_counter() - started <= options.time_limit
        if options.shortcut and in_time:
            initial, _ = shortcut_path(
                problem,
                initial,
                rng,
                options.shortcut_rounds,
                options.clearance_margin,
                options.edge_max_steps,
            )
    result = plan_rrt_star(
        problem,
        options,
        rng,
        progress,
        goals=first.goal_configurations,
        initial_path=initial,
        started=started,
    )
    return dataclasses.replace(
        result,
        warm_start_iterations=first.iterations,
        warm_start_length=None if initial is None else joint_path_length(initial),
    )


SPEC = PlannerSpec(
    name="rrt-star",
    summary="joint-space informed RRT*, anytime, cost the joint-space path length (fixed base)",
    options=RRTStarOptions,
    run=run_rrt_star,
    free_floating=False,
    ompl_name="geometric_spacearm_RRTstar",
)
