"""One entry point for every planner: `plan(problem, options, rng) -> PlanResult`.

``options.algorithm`` selects the planner (`ALGORITHMS`):

* ``"rrt"``: the paper's end-effector RRT (`planning.rrt`), fixed or free-floating base;
* ``"rrt-connect"``: joint-space RRT-Connect (`planning.rrt_connect`), fixed base;
* ``"rrt-star"``: joint-space informed RRT* (`planning.rrt_star`), cost = joint-space length, fixed base.

RRT* is warm-started (``options.warm_start``, the default): RRT-Connect runs first with the same
generator and options (so it finds exactly the path a plain ``"rrt-connect"`` run with that seed finds,
shortened the same way when ``options.shortcut``), and RRT* starts from that path, informed from its
first iteration (Gammell et al. 2014 take their initial solution from any planner). RRT*'s best cost
never rises, so its path is never longer than RRT-Connect's for the same seed and budget, and it is
found whenever RRT-Connect finds one. The iteration budget is RRT*'s own, and RRT-Connect gets at
least `WARM_START_ITERATIONS` (RRT*'s default budget is 1000, in which RRT-Connect missed the narrow
passage on 1 seed of 50), so a problem without a solution costs up to that many RRT-Connect iterations
first (on a trapped start, 0.4 s instead of 2 ms). The time limit covers both planners: RRT-Connect
stops at it, the shortening of its path is skipped and RRT* runs no iteration once it has passed. So
under a time limit the guarantee holds when RRT-Connect (and its shortening) finish within it, which
depends on the machine; at fixed iteration budgets it is exact (up to rounding: the lengths are sums
of the same edge lengths in another order, equal to ~1e-15 relative). Without a first path RRT* runs
cold.

With ``options.shortcut``, a found path is then shortened (`planning.shortcut`, the same generator
continuing, `options.shortcut_rounds` random shortcuts and the final pass); the shortened path is
appended to the tree as a chain from node 0 (so `path` still indexes the tree arrays and
``tree_q[path]`` is the path), and `PlanResult.shortcut` records the lengths before and after.
`planning_s` stays the planner's time; the shortcutting's is `shortcut.shortcut_s`.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from spacearm_cli.core.floating.pose import IDENTITY_POSE
from spacearm_cli.core.kinematics import joint_positions_batch
from spacearm_cli.core.planning.joint_space import joint_path_length
from spacearm_cli.core.planning.rrt import plan_rrt
from spacearm_cli.core.planning.rrt_connect import plan_rrt_connect
from spacearm_cli.core.planning.rrt_star import plan_rrt_star
from spacearm_cli.core.planning.shortcut import shortcut_path
from spacearm_cli.core.planning.tree import ProgressFn
from spacearm_cli.core.types import ALGORITHMS, PlanResult, Problem, RRTOptions, Status

WARM_START_ITERATIONS = 20_000  # RRT-Connect's least iteration budget in a warm start (the scenarios')
_PLANNERS = {"rrt": plan_rrt, "rrt-connect": plan_rrt_connect, "rrt-star": plan_rrt_star}


def plan(
    problem: Problem, options: RRTOptions, rng: np.random.Generator, progress: ProgressFn | None = None
) -> PlanResult:
    """Run `options.algorithm`, then shortcut its path if `options.shortcut` (see the module).

    Raises ValueError for an unknown algorithm (listing the valid ones), or for a joint-space planner or
    shortcutting with a free-floating base.
    """
    planner = _PLANNERS.get(options.algorithm)
    if planner is None:
        raise ValueError(
            f"unknown planner algorithm {options.algorithm!r}; choose from {', '.join(ALGORITHMS)}"
        )
    if options.shortcut and problem.mass is not None:
        raise ValueError(
            "shortcutting needs a fixed base: with a free-floating base the spacecraft's pose along a "
            "changed path changes too, so the planned base poses would no longer hold"
        )
    if options.algorithm == "rrt-star" and options.warm_start:
        result = _warm_rrt_star(problem, options, rng, progress)
    else:
        result = planner(problem, options, rng, progress)
    if result.first_solution_iteration is None and result.status.success:  # the RRT stops at its first
        result = dataclasses.replace(result, first_solution_iteration=result.iterations)
    if options.shortcut and result.status.success and len(result.path) >= 2:
        result = shortcut_result(problem, options, result, rng)
    return result


def _warm_rrt_star(
    problem: Problem, options: RRTOptions, rng: np.random.Generator, progress: ProgressFn | None
) -> PlanResult:
    """RRT-Connect's path (shortened if `options.shortcut`), then RRT* from it (see the module)."""
    started = time.perf_counter()
    budget = max(options.max_iterations, WARM_START_ITERATIONS)
    # Progress counts RRT*'s iterations (its budget); during the warm start it shows nodes and distance.
    warm_progress = None if progress is None else (lambda _it, nodes, best: progress(0, nodes, best))
    first = plan_rrt_connect(problem, dataclasses.replace(options, max_iterations=budget), rng, warm_progress)
    if first.status is Status.INVALID_GOAL or (first.status.success and len(first.path) < 2):
        # Nothing to warm-start from (no goal configurations, or the start is within the tolerance):
        # RRT* finds the same and reports it.
        goals = first.goal_configurations
        return plan_rrt_star(problem, options, rng, progress, goals=goals, started=started)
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


def shortcut_result(
    problem: Problem, options: RRTOptions, result: PlanResult, rng: np.random.Generator
) -> PlanResult:
    """`result` with its path shortened and appended to the tree as a chain from node 0 (fixed base)."""
    Q = result.tree_q[result.path]
    Q_short, stats = shortcut_path(
        problem, Q, rng, options.shortcut_rounds, options.clearance_margin, options.edge_max_steps
    )
    k = result.tree_q.shape[0]
    extra = Q_short[1:]  # Q_short[0] is the start, node 0
    m = extra.shape[0]
    parents = np.arange(k - 1, k + m - 1, dtype=np.int64)
    parents[0] = 0
    chain = problem.chain
    ee_extra = joint_positions_batch(chain.arrays, np.ascontiguousarray(extra))[:, -1]
    return dataclasses.replace(
        result,
        tree_q=np.concatenate([result.tree_q, extra]),
        tree_ee=np.concatenate([result.tree_ee, ee_extra]),
        tree_base=np.concatenate([result.tree_base, np.tile(IDENTITY_POSE, (m, 1))]),
        tree_parent=np.concatenate([result.tree_parent, parents]),
        path=np.concatenate([[0], np.arange(k, k + m)]).astype(np.int64),
        shortcut=stats,
    )
