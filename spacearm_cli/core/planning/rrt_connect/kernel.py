"""Joint-space RRT-Connect (Kuffner & LaValle 2000): two trees, extend one, greedily connect the other.

Trees: the start tree is rooted at the start configuration; the goal tree at every goal configuration
(`planning.goals`: distinct collision-free IK solutions of the target, so the goal tree is a forest).
Each iteration:

1. draw q_rand uniform in the sampling box (`joint_space.sampling_box`: the joint limits, or
   ``q_start ± π`` for an unlimited joint);
2. EXTEND tree A towards q_rand: nearest node q_near (L2), ``q_new = q_near + min(1, ε/|d|) d`` with
   ``d = q_rand − q_near`` and ε = `RRTConnectOptions.joint_step` [rad] (an L2 step, 1 rad by default); add
   q_new if the straight edge q_near → q_new is certified free (`edges.edge_free`, margin and step
   budget of the planner's options; an undecided edge counts as colliding);
3. if it was added, CONNECT tree B to q_new: repeated EXTENDs of B towards q_new until one lands on it
   exactly (the trees meet: a path) or an edge fails (trapped);
4. swap A and B.

The box is convex and inside the limits, so every node and every straight edge keeps the limits. The
path runs from the start up the start tree to the meeting configuration and down the goal tree to a
goal configuration, whose end-effector is within the goals' IK aim (1e-5 m) of the target.

The loop runs compiled, in chunks of `CHUNK` iterations between which the caller's progress callback
runs and the wall-clock limit is checked (`termination.Termination`; chunking does not change the
result). The tree arrays grow between chunks: a chunk stops before an iteration that could overflow
them (one extension plus a connection of at most ``ceil(diag / ε) + 1`` steps, diag the box's
diagonal), never writing past them.
"""

from __future__ import annotations

import dataclasses
import math
from functools import partial
from typing import NamedTuple

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.compile_clock import planning_clock
from spacearm_cli.core.edges import EdgeStats, edge_free, new_edge_stats
from spacearm_cli.core.floating.pose import IDENTITY_POSE, placed_joint_positions
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import joint_positions_batch
from spacearm_cli.core.planning.floating_edges import floating_work
from spacearm_cli.core.planning.goals import planner_goals
from spacearm_cli.core.planning.joint_space import joint_plan_result, nearest_q, sampling_box, steer_into
from spacearm_cli.core.planning.rrt_connect import floating
from spacearm_cli.core.planning.rrt_connect.floating import (
    FloatingConnect,
    FloatingTree,
    floating_connect_chunk,
)
from spacearm_cli.core.planning.rrt_connect.options import SPEC, RRTConnectOptions
from spacearm_cli.core.planning.termination import Termination
from spacearm_cli.core.planning.tree import JointTree, ProgressFn, chain_to_root, doubled_rows, least_distance
from spacearm_cli.core.records import ArmArrays, SceneArrays
from spacearm_cli.core.types import PlanResult, Problem, Status

# counters[] slots shared between the compiled loop and Python.
(N_START, N_GOAL, ITERATIONS, REJ_COLLISION, CONN_START, CONN_GOAL, SWAP, FULL) = range(8)
N_COUNTERS = 8
CHUNK = 256
MIN_CAPACITY = 1024  # initial rows of each tree's arrays (they double as needed)
# EXTEND outcomes.
_TRAPPED, _ADVANCED, _REACHED = 0, 1, 2


class ConnectParams(NamedTuple):
    """RRT-Connect's settings in its compiled loop: the step ε [rad] (L2), the sampling box (N,) [rad]
    and the most EXTENDs one CONNECT makes."""

    step: float
    box_lo: FloatArray
    box_hi: FloatArray
    max_connect: int


@njit(cache=True)
def _extend(
    arm: ArmArrays,
    scene: SceneArrays,
    step: float,
    tree: JointTree,
    counters: np.ndarray,
    slot: int,
    q_to: FloatArray,
    q_new: FloatArray,
    edge_stats: np.ndarray,
) -> tuple[int, int]:
    """EXTEND the tree ``tree.q[:counters[slot]]`` towards `q_to`: returns (outcome, node), the node
    added (or, for REACHED with nothing to add, the existing node equal to `q_to`; -1 when TRAPPED); its
    edge check counted in `edge_stats`."""
    tree_q = tree.q
    n_nodes = counters[slot]
    near, dist = nearest_q(tree_q, n_nodes, q_to)
    if dist <= 0.0:
        return _REACHED, near
    if n_nodes >= tree_q.shape[0]:
        counters[FULL] = 1  # cannot happen (see CHUNK's guard); never write past the arrays
        return _TRAPPED, -1
    reached = steer_into(tree_q[near], q_to, dist, step, q_new)
    if not edge_free(arm, scene, tree_q[near], q_new, edge_stats):
        counters[REJ_COLLISION] += 1
        return _TRAPPED, -1
    tree_q[n_nodes, :] = q_new
    tree.parent[n_nodes] = near
    counters[slot] = n_nodes + 1
    return (_REACHED if reached else _ADVANCED), n_nodes


@njit(cache=True)
def _connect_chunk(
    arm: ArmArrays,
    scene: SceneArrays,
    params: ConnectParams,
    rng: np.random.Generator,
    start: JointTree,
    goal: JointTree,
    counters: np.ndarray,
    edge_stats: np.ndarray,
    stop_at: int,
) -> bool:
    """Run RRT-Connect iterations until `stop_at` iterations in total, the trees meet (returns True;
    counters[CONN_START] and counters[CONN_GOAL] hold the start-tree node and the goal-tree node with
    the same configuration), or an iteration might not fit in the arrays (returns False, FULL set)."""
    n = arm.lengths.shape[0]
    box_lo, box_hi = params.box_lo, params.box_hi
    q_rand = np.empty(n)
    q_new = np.empty(n)
    q_target = np.empty(n)
    worst = params.max_connect + 1
    while counters[ITERATIONS] < stop_at:
        if counters[N_START] + worst > start.q.shape[0] or counters[N_GOAL] + worst > goal.q.shape[0]:
            counters[FULL] = 1
            return False
        counters[ITERATIONS] += 1
        for k in range(n):
            q_rand[k] = box_lo[k] + rng.random() * (box_hi[k] - box_lo[k])
        from_start = counters[SWAP] == 0
        counters[SWAP] = 1 - counters[SWAP]
        # Tree A is the start tree when from_start, else the goal tree; B is the other one.
        tree_a, slot_a = (start, N_START) if from_start else (goal, N_GOAL)
        tree_b, slot_b = (goal, N_GOAL) if from_start else (start, N_START)
        outcome, a = _extend(arm, scene, params.step, tree_a, counters, slot_a, q_rand, q_new, edge_stats)
        if outcome == _TRAPPED:
            continue
        q_target[:] = tree_a.q[a]
        # CONNECT tree B to q_target.
        for _ in range(params.max_connect):
            outcome, b = _extend(
                arm, scene, params.step, tree_b, counters, slot_b, q_target, q_new, edge_stats
            )
            if outcome == _REACHED:
                counters[CONN_START] = a if from_start else b
                counters[CONN_GOAL] = b if from_start else a
                return True
            if outcome == _TRAPPED:
                break
    return False


def plan_rrt_connect(
    problem: Problem,
    options: RRTConnectOptions,
    rng: np.random.Generator,
    progress: ProgressFn | None = None,
    goals: FloatArray | None = None,
) -> PlanResult:
    """Grow RRT-Connect until the trees meet or `options.max_iterations` / `options.time_limit` run out.

    `goals` (K, N) [rad] overrides the goal configurations (default: `goal_configurations` with
    `options.goal_configurations` solutions, drawn from `rng` first). `progress(iterations, nodes of both
    trees, best distance [m])` is called between compiled chunks; the distance is that of the nearest
    start-tree end-effector to the target. A free-floating base runs `plan_floating`.
    """
    SPEC.validate(problem, options)
    if problem.mass is not None:
        return plan_floating(problem, options, rng, progress, goals)
    chain = problem.chain
    arm = chain.arrays
    n = chain.n_joints
    t0 = planning_clock()
    goals = planner_goals(problem, options, rng, goals)
    box_lo, box_hi = sampling_box(problem)
    step = float(options.joint_step)
    max_connect = math.ceil(float(np.linalg.norm(box_hi - box_lo)) / step) + 1
    capacity = max(MIN_CAPACITY, max_connect + 2)  # an iteration adds at most max_connect + 1 per tree
    start_q = np.zeros((capacity, n))
    start_parent = np.full(capacity, -1, dtype=np.int64)
    goal_q = np.zeros((max(capacity, goals.shape[0] + max_connect + 2), n))
    goal_parent = np.full(goal_q.shape[0], -1, dtype=np.int64)
    start_q[0] = problem.q_start
    goal_q[: goals.shape[0]] = goals
    counters, edge_stats = np.zeros(N_COUNTERS, dtype=np.int64), new_edge_stats()
    counters[N_START] = 1
    counters[N_GOAL] = goals.shape[0]
    counters[CONN_START] = counters[CONN_GOAL] = -1

    at_start = problem.meets_goal(problem.q_start)
    reached = at_start
    run = Termination(options.max_iterations, options.time_limit, CHUNK, progress, t0)
    invalid = goals.shape[0] == 0 and not reached
    scene = problem.scene_arrays(options.clearance_margin, options.edge_max_steps)
    params = ConnectParams(float(step), box_lo, box_hi, int(max_connect))
    while not (invalid or reached) and (stop_at := run.next_stop(int(counters[ITERATIONS]))) is not None:
        start, goal = JointTree(start_q, start_parent), JointTree(goal_q, goal_parent)
        reached = _connect_chunk(arm, scene, params, rng, start, goal, counters, edge_stats, stop_at)
        if counters[FULL]:  # grow the arrays (doubling) and carry on where the chunk stopped
            counters[FULL] = 0
            start_q, goal_q = doubled_rows(start_q, 0.0), doubled_rows(goal_q, 0.0)
            start_parent, goal_parent = doubled_rows(start_parent, -1), doubled_rows(goal_parent, -1)
        ns = int(counters[N_START])
        run.report(
            int(counters[ITERATIONS]),
            ns + int(counters[N_GOAL]),
            partial(least_distance, problem.target, joint_positions_batch, arm, start_q[:ns]),
        )
    planning_s = run.elapsed()
    status = Status.INVALID_GOAL if invalid else run.status(reached)

    ns, ng = int(counters[N_START]), int(counters[N_GOAL])
    tree_q = np.ascontiguousarray(np.concatenate([start_q[:ns], goal_q[:ng]]))
    tree_parent = np.concatenate(
        [start_parent[:ns], np.where(goal_parent[:ng] >= 0, goal_parent[:ng] + ns, -1)]
    )
    path = np.empty(0, dtype=np.int64)
    if reached:
        if at_start:
            path = np.zeros(1, dtype=np.int64)
        else:
            up = chain_to_root(start_parent, int(counters[CONN_START]))[::-1]
            # The goal-tree meeting node repeats the start-tree one: continue from its parent.
            down = chain_to_root(goal_parent, int(counters[CONN_GOAL]))[1:]
            path = np.array(up + [ns + g for g in down], dtype=np.int64)
    return joint_plan_result(
        problem,
        algorithm="rrt-connect",
        status=status,
        tree_q=tree_q,
        tree_parent=tree_parent,
        path=path,
        goals=goals,
        iterations=int(counters[ITERATIONS]),
        collisions=int(counters[REJ_COLLISION]),
        edge_check_steps=EdgeStats.of(edge_stats).steps,
        planning_s=planning_s,
        first_solution_iteration=int(counters[ITERATIONS]) if reached else None,
        time_limit_fired=run.time_limit_fired,
        nearest_among=ns,
    )


def plan_floating(
    problem: Problem,
    options: RRTConnectOptions,
    rng: np.random.Generator,
    progress: ProgressFn | None = None,
    goals: FloatArray | None = None,
) -> PlanResult:
    """RRT-Connect on a free-floating base (`floating`): one tree from the start, its nodes
    carrying their base poses, CONNECT aiming at goal seeds re-solved on each node's pose. The seeds are
    `goals` if given, else `goal_configurations` with the base at its start pose (`planner_goals` on the
    problem as if fixed)."""
    chain = problem.chain
    arm = chain.arrays
    n = chain.n_joints
    t0 = planning_clock()
    seeds = planner_goals(dataclasses.replace(problem, mass=None), options, rng, goals)
    box_lo, box_hi = sampling_box(problem)
    step = float(options.joint_step)
    max_connect = math.ceil(float(np.linalg.norm(box_hi - box_lo)) / step) + 1
    capacity = max(MIN_CAPACITY, 2 * max_connect + 8)
    tree = FloatingTree(np.zeros((capacity, n)), np.tile(IDENTITY_POSE, (capacity, 1)), np.full(capacity, -1))
    tree.q[0] = problem.q_start
    counters = np.zeros(floating.N_COUNTERS, dtype=np.int64)
    counters[floating.N_NODES] = 1
    counters[floating.GOAL_NODE] = -1
    at_start = problem.meets_goal(problem.q_start)  # the base starts at the identity pose
    invalid = seeds.shape[0] == 0 and not at_start
    reached = at_start
    run = Termination(options.max_iterations, options.time_limit, CHUNK, progress, t0)
    scene = problem.scene_arrays(options.clearance_margin, options.edge_max_steps)
    base = problem.base_arrays()
    goal = problem.goal_arrays()
    params = FloatingConnect(step, box_lo, box_hi, int(max_connect), seeds)
    work = floating_work(scene, base, n, new_edge_stats())
    while (
        not (invalid or reached)
        and (stop_at := run.next_stop(int(counters[floating.ITERATIONS]))) is not None
    ):
        reached = floating_connect_chunk(arm, scene, base, goal, params, rng, work, tree, counters, stop_at)
        if counters[floating.FULL]:
            counters[floating.FULL] = 0
            tree = FloatingTree(
                doubled_rows(tree.q, 0.0), doubled_rows(tree.base, 0.0), doubled_rows(tree.parent, -1)
            )
        m = int(counters[floating.N_NODES])
        run.report(
            int(counters[floating.ITERATIONS]),
            m,
            partial(least_distance, problem.target, placed_joint_positions, arm, tree.q[:m], tree.base[:m]),
        )
    planning_s = run.elapsed()
    status = Status.INVALID_GOAL if invalid else run.status(reached)
    m = int(counters[floating.N_NODES])
    path = np.empty(0, dtype=np.int64)
    if reached:
        end = 0 if at_start else int(counters[floating.GOAL_NODE])
        path = np.array(chain_to_root(tree.parent, end)[::-1], dtype=np.int64)
    return joint_plan_result(
        problem,
        algorithm="rrt-connect",
        status=status,
        tree_q=tree.q[:m].copy(),
        tree_parent=tree.parent[:m].copy(),
        path=path,
        goals=seeds,
        iterations=int(counters[floating.ITERATIONS]),
        collisions=int(counters[floating.REJ_COLLISION]),
        edge_check_steps=EdgeStats.of(work.stats).steps,
        planning_s=planning_s,
        first_solution_iteration=int(counters[floating.ITERATIONS]) if reached else None,
        time_limit_fired=run.time_limit_fired,
        tree_base=tree.base[:m].copy(),
        rejected_attitude=int(counters[floating.REJ_ATTITUDE]),
    )
