"""Joint-space informed RRT* (Karaman & Frazzoli 2011; Gammell et al. 2014): anytime, asymptotically
optimal; the design and the measurements behind its constants are in docs/planners.md.

Cost: the joint-space path length, the sum over edges of |Δq|₂ [rad] (`joint_space`); the end-effector
path length is reported beside it but not optimised. Each iteration:

1. draw q_rand: with probability `goal_bias` a goal configuration not yet in the tree; otherwise uniform
   in the sampling box (`joint_space.sampling_box`) before a path exists, and in the informed set once
   one exists (`informed`);
2. steer from the nearest node by at most η = `RRTStarOptions.joint_step` [rad] to q_new, kept only if
   that edge is certified free (`edges.edge_free`);
3. near set: the nodes within ``r_n = min(γ (log n / n)^{1/d}, RADIUS_CAP · η)`` of q_new (n nodes, d
   joints), ``γ = 2 (1 + 1/d)^{1/d} (μ / ζ_d)^{1/d}`` Karaman & Frazzoli's constant (μ the box's volume,
   ζ_d the unit d-ball's);
4. parent: the near node minimising cost + |q − q_new| whose edge certifies (candidates in increasing
   order of that sum; the nearest node's edge is already known free);
5. rewire: every near node x with cost(q_new) + |q_new − x| < cost(x) whose edge certifies gets q_new
   as its parent, and its subtree's costs fall by the difference;
6. goals: a goal configuration not yet in the tree, within r_n of q_new and cheaper through q_new than
   the best path so far, is added as q_new's child if that edge certifies.

The best path is the cheapest goal node's; rewiring only lowers costs and goal nodes are never removed,
so the best cost never increases: for one seed (and the same initial path), more iterations never give
a longer path. The run goes on until `max_iterations` (deterministic) or the wall-clock limit (checked
before each compiled chunk of `CHUNK` iterations, by `termination.Termination`). Status:
EXACT_SOLUTION when it has a path (the result records whether the time limit stopped it), else
ITERATION_LIMIT / TIME_LIMIT; INVALID_GOAL without goal configurations. The tree (`tree`) grows by
doubling its arrays between chunks; nearest and near queries are brute force (`joint_space`).
`run_rrt_star` warm-starts it from RRT-Connect's path.
"""

from __future__ import annotations

import dataclasses
from functools import partial

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.compile_clock import planning_clock
from spacearm_cli.core.edges import EdgeStats, new_edge_stats
from spacearm_cli.core.floating.pose import IDENTITY_POSE, placed_joint_positions
from spacearm_cli.core.kinematics import joint_positions_batch
from spacearm_cli.core.planning.floating_edges import floating_work
from spacearm_cli.core.planning.goals import planner_goals
from spacearm_cli.core.planning.joint_space import (
    distance_q,
    joint_path_length,
    joint_plan_result,
    sampling_box,
)
from spacearm_cli.core.planning.rrt_connect.kernel import RRTConnectOptions, plan_rrt_connect
from spacearm_cli.core.planning.rrt_star import floating as fs
from spacearm_cli.core.planning.rrt_star.chunk import StarParams, rrt_star_gamma, star_chunk
from spacearm_cli.core.planning.rrt_star.details import RRTStarDetails
from spacearm_cli.core.planning.rrt_star.floating import (
    FloatingStarParams,
    FloatingStarTree,
    floating_star_chunk,
)
from spacearm_cli.core.planning.rrt_star.informed import StarGoals, informed_frames
from spacearm_cli.core.planning.rrt_star.options import SPEC, RRTStarOptions
from spacearm_cli.core.planning.rrt_star.tree import (
    BEST_NODE,
    CLEAR_UNKNOWN,
    FIRST_SOLUTION,
    ITERATIONS,
    N_COUNTERS,
    N_NODES,
    REJ_COLLISION,
    StarTree,
    seed_tree,
)
from spacearm_cli.core.planning.shortcut import shortcut_floating_path, shortcut_path
from spacearm_cli.core.planning.termination import Termination
from spacearm_cli.core.planning.tree import ProgressFn, chain_to_root, doubled_rows, least_distance
from spacearm_cli.core.types import PlanResult, Problem, Status

CHUNK = 32  # iterations per compiled chunk: a time limit of a few ms still stops within ~2 ms
MIN_CAPACITY = 4096  # initial tree rows (they double as needed)
RADIUS_CAP = 4.0  # the near radius never exceeds this many steps η
INFORMED = True  # informed sampling once a path exists (Gammell et al. 2014)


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
    (a `planning_clock()` reading) is when the time budget began, if before this call: `planning_s`
    and the time limit count from it. `progress(iterations, tree nodes, best distance [m])` is called
    between chunks; the distance is the nearest end-effector's to the target. A free-floating base runs
    `plan_floating_star` (ValueError with an `initial_path`: a floating one needs its base poses too; and
    for an initial path that does not run from the start to a goal).
    """
    SPEC.validate(problem, options)
    if problem.mass is not None:
        if initial_path is not None:
            raise ValueError("a free-floating initial path needs its base poses: use plan_floating_star")
        return plan_floating_star(problem, options, rng, progress, seeds=goals, started=started)
    chain = problem.chain
    arm = chain.arrays
    n = chain.n_joints
    t0 = planning_clock() if started is None else started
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
    counters = np.zeros(N_COUNTERS, dtype=np.int64)
    edge_stats = new_edge_stats()
    scene = problem.scene_arrays(options.clearance_margin, options.edge_max_steps)
    # Each node's clearances [m] to the shapes (per capsule) and of the self pairs, filled when needed.
    end_links = np.zeros((capacity, arm.radii.shape[0]))
    end_pairs = np.zeros((capacity, scene.self_pairs.shape[0]))
    end_known = np.full(capacity, CLEAR_UNKNOWN, dtype=np.int8)
    tree_q[0] = problem.q_start
    counters[N_NODES] = 1
    counters[BEST_NODE] = counters[FIRST_SOLUTION] = -1

    def tree() -> StarTree:
        return StarTree(
            tree_q,
            parent,
            cost,
            first_child,
            next_sibling,
            near_idx,
            near_sum,
            stack,
            best_cost,
            counters,
            edge_stats,
            end_links,
            end_pairs,
            end_known,
        )

    at_start = problem.meets_goal(problem.q_start)
    if seed.shape[0] and not at_start:  # (a start within the tolerance is the path: the seed is not used)
        seed_tree(problem.q_start, star_goals, seed, tree())
    params = StarParams(
        float(step),
        float(gamma),
        float(RADIUS_CAP * step),
        float(options.goal_bias),
        box_lo,
        box_hi,
        bool(INFORMED),
    )
    run = Termination(
        options.max_iterations, options.time_limit, CHUNK, progress, t0, continues=started is not None
    )
    invalid = goals.shape[0] == 0 and not at_start
    while not (invalid or at_start) and (stop_at := run.next_stop(int(counters[ITERATIONS]))) is not None:
        if counters[N_NODES] + 1 + goals.shape[0] > tree_q.shape[0]:
            tree_q = doubled_rows(tree_q, 0.0)
            parent, first_child, next_sibling = (
                doubled_rows(a, -1) for a in (parent, first_child, next_sibling)
            )
            cost, near_sum = doubled_rows(cost, 0.0), doubled_rows(near_sum, 0.0)
            near_idx, stack = doubled_rows(near_idx, 0), doubled_rows(stack, 0)
            end_links, end_pairs = doubled_rows(end_links, 0.0), doubled_rows(end_pairs, 0.0)
            end_known = doubled_rows(end_known, CLEAR_UNKNOWN)
        star_chunk(arm, scene, params, star_goals, rng, tree(), stop_at)
        m = int(counters[N_NODES])
        run.report(
            int(counters[ITERATIONS]),
            m,
            partial(least_distance, problem.target, joint_positions_batch, arm, tree_q[:m]),
        )
    planning_s = run.elapsed()

    m = int(counters[N_NODES])
    path = np.empty(0, dtype=np.int64)
    best_node = int(counters[BEST_NODE])
    if at_start:
        path = np.zeros(1, dtype=np.int64)
    elif best_node >= 0:
        path = np.array(chain_to_root(parent, best_node)[::-1], dtype=np.int64)
    status = Status.INVALID_GOAL if invalid else run.status(at_start or best_node >= 0)
    first = int(counters[FIRST_SOLUTION])
    return joint_plan_result(
        problem,
        algorithm="rrt-star",
        status=status,
        tree_q=tree_q[:m].copy(),
        tree_parent=parent[:m],
        path=path,
        goals=goals,
        iterations=int(counters[ITERATIONS]),
        collisions=int(counters[REJ_COLLISION]),
        edge_check_steps=EdgeStats.of(edge_stats).steps,
        planning_s=planning_s,
        first_solution_iteration=(0 if at_start else first) if (at_start or first >= 0) else None,
        time_limit_fired=run.time_limit_fired,
    )


# RRT-Connect's least iteration budget in a warm start (the shipped scenarios' budget): RRT*'s own default
# of 1000 iterations left RRT-Connect without a path in the narrow passage on 1 seed of 50.
WARM_START_ITERATIONS = 20_000


def run_rrt_star(
    problem: Problem, options: RRTStarOptions, rng: np.random.Generator, progress: ProgressFn | None = None
) -> PlanResult:
    """RRT* as the registry runs it: warm-started from RRT-Connect's path when `options.warm_start`.

    The warm start runs RRT-Connect first, with its own default step, RRT*'s common options and goal count,
    at least `WARM_START_ITERATIONS` iterations and the same generator, so it finds exactly the path a plain
    ``rrt-connect`` run with that seed finds (shortened the same way when `options.shortcut`); RRT* starts
    from that path, informed from its first iteration (Gammell et al. 2014 take their initial solution from
    any planner). RRT*'s best cost never rises, so its path is never longer than RRT-Connect's for the same
    seed and budget, and it is found whenever RRT-Connect finds one. A problem without a solution costs up
    to that many RRT-Connect iterations first. The time limit covers both planners: RRT-Connect stops at it,
    the shortening of its path is skipped and RRT* runs no iteration once it has passed; so under a time
    limit the guarantee holds when RRT-Connect (and its shortening) finish within it. At fixed iteration
    budgets it is exact (up to rounding: the lengths are sums of the same edge lengths in another order,
    equal to ~1e-15 relative). Without a first path RRT* runs cold. Its `details` are `RRTStarDetails`.
    """
    result = _run(problem, options, rng, progress)
    return (
        result
        if isinstance(result.details, RRTStarDetails)
        else dataclasses.replace(result, details=RRTStarDetails())
    )


def _run(
    problem: Problem, options: RRTStarOptions, rng: np.random.Generator, progress: ProgressFn | None
) -> PlanResult:
    """`run_rrt_star` but for its `details` (set only when the warm start ran)."""
    SPEC.validate(problem, options)
    if problem.mass is not None:
        return _run_floating(problem, options, rng, progress)
    if not options.warm_start:
        return plan_rrt_star(problem, options, rng, progress)
    started = planning_clock()
    connect = _warm_start_options(options)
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
        in_time = options.time_limit is None or planning_clock() - started <= options.time_limit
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
    length = None if initial is None else joint_path_length(initial)
    return dataclasses.replace(result, details=RRTStarDetails(first.iterations, length))


def _warm_start_options(options: RRTStarOptions) -> RRTConnectOptions:
    """The warm start's RRT-Connect options: its own step, RRT*'s common options and goal count, at least
    `WARM_START_ITERATIONS` iterations."""
    return RRTConnectOptions(
        max_iterations=max(options.max_iterations, WARM_START_ITERATIONS),
        time_limit=options.time_limit,
        clearance_margin=options.clearance_margin,
        edge_max_steps=options.edge_max_steps,
        goal_configurations=options.goal_configurations,
    )


def _run_floating(
    problem: Problem, options: RRTStarOptions, rng: np.random.Generator, progress: ProgressFn | None
) -> PlanResult:
    """`run_rrt_star` on a free-floating base: warm-started, when `options.warm_start`, from the path of
    RRT-Connect on the free-floating base (shortened when `options.shortcut`), as on a fixed base."""
    started = planning_clock()
    if not options.warm_start:
        return plan_floating_star(problem, options, rng, progress, started=started)
    connect = _warm_start_options(options)
    warm_progress = None if progress is None else (lambda _it, nodes, best: progress(0, nodes, best))
    first = plan_rrt_connect(problem, connect, rng, warm_progress)
    seeds = first.goal_configurations
    if first.status is Status.INVALID_GOAL or (first.status.success and len(first.path) < 2):
        return plan_floating_star(problem, options, rng, progress, seeds=seeds, started=started)
    initial = None
    if first.status.success:
        initial = (first.tree_q[first.path], first.tree_base[first.path])
        in_time = options.time_limit is None or planning_clock() - started <= options.time_limit
        if options.shortcut and in_time:
            q, b, _ = shortcut_floating_path(
                problem,
                *initial,
                rng,
                options.shortcut_rounds,
                options.clearance_margin,
                options.edge_max_steps,
            )
            initial = (q, b)
    result = plan_floating_star(
        problem, options, rng, progress, seeds=seeds, initial_path=initial, started=started
    )
    length = None if initial is None else joint_path_length(initial[0])
    return dataclasses.replace(result, details=RRTStarDetails(first.iterations, length))


def plan_floating_star(
    problem: Problem,
    options: RRTStarOptions,
    rng: np.random.Generator,
    progress: ProgressFn | None = None,
    seeds: FloatArray | None = None,
    initial_path: tuple[FloatArray, FloatArray] | None = None,
    started: float | None = None,
) -> PlanResult:
    """RRT* on a free-floating base (`floating`) for `options.max_iterations` (or until
    `options.time_limit`): the cheapest path to a goal node. `seeds` (K, N) [rad] are the goal seeds
    (default: `goal_configurations` with the base at its start pose); `initial_path` = (Q (P, N), its base
    poses (P, 7)), a path certified from the start to the goal, seeds the tree as a chain ending in a goal
    node; `started` as in `plan_rrt_star`."""
    chain = problem.chain
    arm = chain.arrays
    n = chain.n_joints
    t0 = planning_clock() if started is None else started
    seeds = planner_goals(dataclasses.replace(problem, mass=None), options, rng, seeds)
    step = float(options.joint_step)
    box_lo, box_hi = sampling_box(problem)
    path_rows = 0 if initial_path is None else initial_path[0].shape[0]
    capacity = min(options.max_iterations, MIN_CAPACITY) + seeds.shape[0] + 2 + path_rows
    tree = _floating_tree(capacity, n)
    tree.q[0] = problem.q_start
    tree.counters[fs.N_NODES] = 1
    tree.counters[fs.BEST_NODE] = tree.counters[fs.FIRST_SOLUTION] = -1
    at_start = problem.meets_goal(problem.q_start)  # the base starts at the identity pose
    if initial_path is not None and not at_start:
        _seed_floating(tree, *initial_path, seeds)
    frames = StarGoals(
        seeds, np.full(seeds.shape[0], -1, dtype=np.int64), *informed_frames(problem.q_start, seeds)
    )
    params = FloatingStarParams(
        step, float(rrt_star_gamma(box_lo, box_hi)), float(RADIUS_CAP * step), float(options.goal_bias),
        box_lo, box_hi, frames,
    )  # fmt: skip
    scene = problem.scene_arrays(options.clearance_margin, options.edge_max_steps)
    base, goal = problem.base_arrays(), problem.goal_arrays()
    work = floating_work(scene, base, n, new_edge_stats())
    run = Termination(
        options.max_iterations, options.time_limit, CHUNK, progress, t0, continues=started is not None
    )
    invalid = seeds.shape[0] == 0 and not at_start
    counters = tree.counters
    while not (invalid or at_start) and (stop_at := run.next_stop(int(counters[fs.ITERATIONS]))) is not None:
        if counters[fs.N_NODES] + 1 + seeds.shape[0] > tree.q.shape[0]:
            tree = _grown(tree)
            counters = tree.counters
        floating_star_chunk(arm, scene, base, goal, params, rng, work, tree, stop_at)
        m = int(counters[fs.N_NODES])
        run.report(
            int(counters[fs.ITERATIONS]),
            m,
            partial(least_distance, problem.target, placed_joint_positions, arm, tree.q[:m], tree.base[:m]),
        )
    planning_s = run.elapsed()
    m = int(counters[fs.N_NODES])
    path = np.empty(0, dtype=np.int64)
    best_node = int(counters[fs.BEST_NODE])
    if at_start:
        path = np.zeros(1, dtype=np.int64)
    elif best_node >= 0:
        path = np.array(chain_to_root(tree.parent, best_node)[::-1], dtype=np.int64)
    status = Status.INVALID_GOAL if invalid else run.status(at_start or best_node >= 0)
    first = int(counters[fs.FIRST_SOLUTION])
    return joint_plan_result(
        problem,
        algorithm="rrt-star",
        status=status,
        tree_q=tree.q[:m].copy(),
        tree_parent=tree.parent[:m].copy(),
        path=path,
        goals=seeds,
        iterations=int(counters[fs.ITERATIONS]),
        collisions=int(counters[fs.REJ_COLLISION]),
        edge_check_steps=EdgeStats.of(work.stats).steps,
        planning_s=planning_s,
        first_solution_iteration=(0 if at_start else first) if (at_start or first >= 0) else None,
        time_limit_fired=run.time_limit_fired,
        tree_base=tree.base[:m].copy(),
        rejected_attitude=int(counters[fs.REJ_ATTITUDE]),
    )


def _floating_tree(capacity: int, n: int) -> FloatingStarTree:
    """An empty floating RRT* tree of `capacity` rows for an N-joint arm."""
    return FloatingStarTree(
        q=np.zeros((capacity, n)),
        base=np.tile(IDENTITY_POSE, (capacity, 1)),
        parent=np.full(capacity, -1, dtype=np.int64),
        cost=np.zeros(capacity),
        first_child=np.full(capacity, -1, dtype=np.int64),
        next_sibling=np.full(capacity, -1, dtype=np.int64),
        is_goal=np.zeros(capacity, dtype=np.int8),
        near_idx=np.empty(capacity, dtype=np.int64),
        near_sum=np.empty(capacity),
        stack=np.empty(capacity, dtype=np.int64),
        order=np.empty(capacity, dtype=np.int64),
        replayed=np.empty((capacity, 7)),
        best_cost=np.array([np.inf]),
        slack=np.zeros(1),
        counters=np.zeros(fs.N_COUNTERS, dtype=np.int64),
    )


def _grown(tree: FloatingStarTree) -> FloatingStarTree:
    """`tree` with twice the rows (the counters and the best cost carried over)."""
    fill = {"parent": -1, "first_child": -1, "next_sibling": -1, "base": 0.0}
    return FloatingStarTree(
        **{
            name: value
            if name in ("best_cost", "slack", "counters")
            else doubled_rows(value, fill.get(name, 0))
            for name, value in tree._asdict().items()
        }
    )


def _seed_floating(tree: FloatingStarTree, Q: FloatArray, B: FloatArray, seeds: FloatArray) -> None:
    """Put the path Q (P, N) with its base poses B (P, 7), from the start to a goal, in the tree as a
    chain ending in a goal node, its best path (its distance from the nearest of `seeds` the slack)."""
    p = Q.shape[0]
    tree.q[:p], tree.base[:p] = Q, B
    tree.parent[1:p] = np.arange(p - 1)
    tree.first_child[: p - 1] = np.arange(1, p)
    tree.cost[0] = 0.0
    for i in range(1, p):  # the compiled loop's own distance, summed in path order
        tree.cost[i] = tree.cost[i - 1] + distance_q(Q[i - 1], Q[i])
    tree.is_goal[p - 1] = 1
    tree.best_cost[0] = tree.cost[p - 1]
    if seeds.shape[0]:
        tree.slack[0] = float(np.min(np.linalg.norm(seeds - Q[-1], axis=1)))
    tree.counters[fs.N_NODES] = p
    tree.counters[fs.BEST_NODE] = p - 1
    tree.counters[fs.FIRST_SOLUTION] = 0
