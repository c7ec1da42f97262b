"""One entry point for every planner: `plan(problem, options, rng) -> PlanResult`.

The options' class selects the planner (`registry.PLANNERS`):

* `rrt.RRTOptions`: the paper's end-effector RRT (`planning.rrt`), fixed or free-floating base;
* `rrt_connect.RRTConnectOptions`: joint-space RRT-Connect (`planning.rrt_connect`), fixed or
  free-floating base;
* `rrt_star.RRTStarOptions`: joint-space informed RRT* (`planning.rrt_star`), cost = joint-space length,
  fixed base, warm-started from RRT-Connect's path (`rrt_star.run_rrt_star`).

Each planner validates the problem and its options first (`PlannerSpec.validate`). With
``options.shortcut``, a found path is then shortened (`planning.shortcut`, the same generator
continuing, `options.shortcut_rounds` random shortcuts and the final pass); the shortened path is
appended to the tree as a chain from node 0 (so `path` still indexes the tree arrays and
``tree_q[path]`` is the path), and `PlanResult.shortcut` records the lengths before and after.
`planning_s` stays the planner's time; the shortcutting's is `shortcut.shortcut_s`.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from spacearm_cli.core.floating.pose import IDENTITY_POSE, placed_joint_positions
from spacearm_cli.core.planning.options import PlannerOptions
from spacearm_cli.core.planning.registry import spec_of
from spacearm_cli.core.planning.shortcut import shortcut_floating_path, shortcut_path
from spacearm_cli.core.planning.tree import ProgressFn
from spacearm_cli.core.types import PlanResult, Problem


def plan(
    problem: Problem, options: PlannerOptions, rng: np.random.Generator, progress: ProgressFn | None = None
) -> PlanResult:
    """Run the planner of `options` (its class), then shortcut its path if `options.shortcut`.

    Raises `UnsupportedProblemError` for a problem the planner or the options cannot handle (RRT* with a
    free-floating base, say), TypeError for options of no registered planner.
    """
    spec = spec_of(options)
    result = spec.run(problem, options, rng, progress)
    if result.first_solution_iteration is None and result.status.success:  # the RRT stops at its first
        result = dataclasses.replace(result, first_solution_iteration=result.iterations)
    if options.shortcut and result.status.success and len(result.path) >= 2:
        result = shortcut_result(problem, options, result, rng)
    return result


def shortcut_result(
    problem: Problem, options: PlannerOptions, result: PlanResult, rng: np.random.Generator
) -> PlanResult:
    """`result` with its path shortened and appended to the tree as a chain from node 0 (with the base
    poses the shortened path gives on a free-floating base)."""
    Q = result.tree_q[result.path]
    settings = (options.shortcut_rounds, options.clearance_margin, options.edge_max_steps)
    if problem.mass is None:
        Q_short, stats = shortcut_path(problem, Q, rng, *settings)
        B_short = np.tile(IDENTITY_POSE, (Q_short.shape[0], 1))
    else:
        Q_short, B_short, stats = shortcut_floating_path(
            problem, Q, result.tree_base[result.path], rng, *settings
        )
    k = result.tree_q.shape[0]
    extra, extra_base = Q_short[1:], B_short[1:]  # Q_short[0] is the start, node 0
    m = extra.shape[0]
    parents = np.arange(k - 1, k + m - 1, dtype=np.int64)
    parents[0] = 0
    ee_extra = placed_joint_positions(problem.chain.arrays, extra, extra_base)[:, -1]
    return dataclasses.replace(
        result,
        tree_q=np.concatenate([result.tree_q, extra]),
        tree_ee=np.concatenate([result.tree_ee, ee_extra]),
        tree_base=np.concatenate([result.tree_base, extra_base]),
        tree_parent=np.concatenate([result.tree_parent, parents]),
        path=np.concatenate([[0], np.arange(k, k + m)]).astype(np.int64),
        shortcut=stats,
    )
