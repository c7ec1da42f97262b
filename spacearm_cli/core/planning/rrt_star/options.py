"""Joint-space informed RRT* (`kernel`): its options and its registry entry, which load no kernels."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from spacearm_cli.core.planning.options import PlannerOptions, PlannerSpec, option
from spacearm_cli.core.planning.rrt_star.details import RRTStarDetails

if TYPE_CHECKING:
    from spacearm_cli.core.types import Problem


@dataclass(frozen=True, kw_only=True)
class RRTStarOptions(PlannerOptions):
    """Joint-space informed RRT*: its own options (and those of `PlannerOptions`)."""

    planner: ClassVar[str] = "rrt-star"

    max_iterations: int = option(1000, "iteration budget: RRT* is anytime and runs all of it", gt=0)
    joint_step: float = option(0.5, "extension step η, |Δq|₂", "rad", ge=1e-3)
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


SPEC = PlannerSpec(
    name="rrt-star",
    summary="joint-space informed RRT*, anytime, cost the joint-space path length (a free-floating base: "
    "the tree carries its base poses, and a rewiring replays the subtree it moves)",
    options=RRTStarOptions,
    entry="spacearm_cli.core.planning.rrt_star.kernel:run_rrt_star",
    free_floating=True,
    ompl_name="geometric_spacearm_RRTstar",
    settings_keys=("goal_configurations", "warm_start"),
    shared_keys=("goal_bias", "joint_step_rad", "goal_configurations_deg"),
    needs_shortcut=True,
    details=RRTStarDetails,
    compile_s=(11.0, 14.0),
    test_options={"max_iterations": 60},
)
