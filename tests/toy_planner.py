"""A toy planner declared as any planner is (its options, its `PlannerSpec` and its planning function),
to show that a planner is its own code plus one registry entry: `tests/test_toy_planner.py` registers it
and runs the command line, the schema, compare and batch on it without editing anything else.

"straight" tries the straight joint-space edge from the start to each IK solution of the target, in
turn, one try per iteration, and stops at the first that certifies free.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from spacearm_cli.core.edges import EdgeStats, counted_edge_check, new_edge_stats
from spacearm_cli.core.planning.details import PlannerDetails
from spacearm_cli.core.planning.goals import planner_goals
from spacearm_cli.core.planning.joint_space import joint_plan_result
from spacearm_cli.core.planning.options import PlannerOptions, PlannerSpec, option
from spacearm_cli.core.planning.termination import Termination
from spacearm_cli.core.planning.tree import ProgressFn
from spacearm_cli.core.schema_parts import count
from spacearm_cli.core.status import Status
from spacearm_cli.core.types import PlanResult, Problem


@dataclass(frozen=True, kw_only=True)
class StraightOptions(PlannerOptions):
    """The toy planner's own option (and those of `PlannerOptions`)."""

    planner: ClassVar[str] = "straight"

    max_iterations: int = option(16, "edges tried (each goal in turn)", ge=1)
    goal_configurations: int = option(4, "IK solutions of the target tried", gt=0, le=64)

    def settings(self, problem: Problem) -> dict[str, Any]:
        return {"goal_configurations": self.goal_configurations}


@dataclass(frozen=True, slots=True)
class StraightDetails(PlannerDetails):
    """The toy's own statistic: how many goal configurations it had to try from."""

    SCHEMA: ClassVar[dict[str, Any]] = {"straight_goals": count("goal configurations to try")}

    goals: int = 0

    def to_json(self) -> dict[str, Any]:
        return {"straight_goals": self.goals}

    @classmethod
    def summary_rows(cls, stats: dict[str, Any]) -> list[tuple[str, str]]:
        return [("straight goals", f"{stats['straight_goals']} to try")]


def plan_straight(
    problem: Problem, options: StraightOptions, rng: np.random.Generator, progress: ProgressFn | None = None
) -> PlanResult:
    """The first goal configuration whose straight edge from the start certifies free."""
    SPEC.validate(problem, options)
    run = Termination(options.max_iterations, options.time_limit, 1, progress)
    goals = planner_goals(problem, options, rng, None)
    scene = problem.scene_arrays(options.clearance_margin, options.edge_max_steps)
    at_start = problem.meets_goal(problem.q_start)
    found, iterations, collisions, edge_stats = -1, 0, 0, new_edge_stats()
    while goals.shape[0] and not at_start and found < 0 and run.next_stop(iterations) is not None:
        goal = goals[iterations % goals.shape[0]]
        iterations += 1
        if counted_edge_check(problem.chain.arrays, scene, problem.q_start, goal, edge_stats):
            found = iterations - 1
        else:
            collisions += 1
    solved = at_start or found >= 0
    nodes = [problem.q_start] + ([goals[found % goals.shape[0]]] if found >= 0 and not at_start else [])
    result = joint_plan_result(
        problem,
        algorithm=SPEC.name,
        status=Status.INVALID_GOAL if not goals.shape[0] and not at_start else run.status(solved),
        tree_q=np.ascontiguousarray(np.stack(nodes)),
        tree_parent=np.arange(len(nodes), dtype=np.int64) - 1,
        path=np.arange(len(nodes), dtype=np.int64) if solved else np.empty(0, dtype=np.int64),
        goals=goals,
        iterations=iterations,
        collisions=collisions,
        edge_check_steps=EdgeStats.of(edge_stats).steps,
        planning_s=run.elapsed(),
        first_solution_iteration=iterations if solved else None,
        time_limit_fired=run.time_limit_fired,
    )
    return dataclasses.replace(result, details=StraightDetails(int(goals.shape[0])))


SPEC = PlannerSpec(
    name="straight",
    summary="a toy: the straight joint-space edge to an IK solution of the target",
    options=StraightOptions,
    entry="toy_planner:plan_straight",
    free_floating=False,
    ompl_name="geometric_spacearm_Straight",
    settings_keys=("goal_configurations",),
    shared_keys=("goal_configurations_deg",),
    details=StraightDetails,
    compile_s=(1.0, 1.0),
)
