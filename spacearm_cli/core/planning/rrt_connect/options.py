"""Joint-space RRT-Connect (`kernel`): its options and its registry entry, which load no kernels."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from spacearm_cli.core.planning.options import PlannerOptions, PlannerSpec, option

if TYPE_CHECKING:
    from spacearm_cli.core.types import Problem


@dataclass(frozen=True, kw_only=True)
class RRTConnectOptions(PlannerOptions):
    """Joint-space RRT-Connect: its own options (and those of `PlannerOptions`)."""

    planner: ClassVar[str] = "rrt-connect"

    joint_step: float = option(
        1.0, "extension step, |Δq|₂ (a CONNECT's steps are held in memory)", "rad", ge=1e-3
    )
    goal_configurations: int = option(
        4, "distinct IK solutions of the target used as joint-space goals", gt=0, le=64
    )

    def title(self) -> str:
        return f"rrt-connect, η = {self.joint_step:g} rad"

    def settings(self, problem: Problem) -> dict[str, Any]:
        return {"joint_step_rad": self.joint_step, "goal_configurations": self.goal_configurations}


SPEC = PlannerSpec(
    name="rrt-connect",
    summary="joint-space RRT-Connect to IK solutions of the target (a free-floating base: one tree, "
    "greedy connection to the goal re-solved on each node's base pose)",
    options=RRTConnectOptions,
    entry="spacearm_cli.core.planning.rrt_connect.kernel:plan_rrt_connect",
    free_floating=True,
    ompl_name="geometric_spacearm_RRTConnect",
    settings_keys=("goal_configurations",),
    shared_keys=("joint_step_rad", "goal_configurations_deg"),
    compile_s=(24.0, 28.0),
    test_options={"max_iterations": 400},
)
