"""The paper's end-effector RRT (Section III.B, `kernel`): its options and its registry entry, which load
no kernels (the command line reads them for its flags and help)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from spacearm_cli.core.errors import UnsupportedProblemError
from spacearm_cli.core.planning.options import PlannerOptions, PlannerSpec, SamplingBox, option
from spacearm_cli.core.planning.rrt.details import RRTDetails

if TYPE_CHECKING:
    from spacearm_cli.core.types import Problem


@dataclass(frozen=True, kw_only=True)
class RRTOptions(PlannerOptions):
    """The paper's end-effector RRT (Section III.B): its own options (and those of `PlannerOptions`)."""

    planner: ClassVar[str] = "rrt"

    step: float = option(0.2, "RRT step u, from the nearest node towards the random point", "m", gt=0)
    goal_bias: float = option(
        0.01, "p_goal, the probability of drawing the target (0: the paper's Case 1)", ge=0, le=1
    )
    sampling: SamplingBox | None = option(
        None,
        "the box random points are drawn from; default: a cube of half-width the arm's reach around joint 1",
        "m",
    )
    ik_solver: str = option(
        "fabrik-paper",
        "IK of each new node: the paper's FABRIK operation, or an iteration of ours (fabrik, docs/ik.md: "
        "for arms with joint offsets, where the paper's stalls)",
        choices=("fabrik-paper", "fabrik"),
    )
    ik_operations: int = option(
        1,
        "FABRIK operations (or iterations) per node (the paper: 1; at most 100, as the time limit is "
        "checked between chunks of nodes)",
        ge=1,
        le=100,
    )
    goal_connect: bool = option(
        True,
        "ours: a node within connect_radius of the target also tries a "
        "converging IK solve to it (false: the paper's algorithm exactly)",
    )
    connect_radius: float | None = option(None, "goal-connection radius; default 1.5 x step", "m", gt=0)
    reaction_null_space: bool = option(
        False,
        "free-floating base: extend with steps that keep the "
        "spacecraft's attitude where they stay within the joint limits",
        floating_only=True,
    )

    @property
    def goal_connect_radius(self) -> float:
        """The goal-connection radius in use [m]: `connect_radius`, else 1.5 × `step`."""
        return 1.5 * self.step if self.connect_radius is None else float(self.connect_radius)

    def sampling_box(self, problem: Problem) -> SamplingBox:
        """The sampling box in use [m]: `sampling`, else a cube of half-width the reach around joint 1."""
        if self.sampling is not None:
            return self.sampling
        return default_sampling_box(problem)

    def check_problem(self, problem: Problem) -> None:
        if self.reaction_null_space and problem.mass is None:
            raise UnsupportedProblemError(
                self.planner,
                "the reaction null space needs a free-floating base",
                option="reaction_null_space",
            )
        if self.reaction_null_space and problem.chain.n_joints < 6:
            raise UnsupportedProblemError(
                self.planner,
                "the reaction null space needs at least 6 joints (3 for the end-effector, 3 for the "
                f"attitude), the arm has {problem.chain.n_joints}",
                option="reaction_null_space",
            )
        if problem.oriented and not self.goal_connect:
            raise UnsupportedProblemError(
                self.planner,
                "a full-pose target (goal.orientation) is reached by goal connection (a 6-D IK solve "
                "from a node near the target), so it needs goal_connect: true",
                option="goal_connect",
            )

    def title(self) -> str:
        return f"rrt, p_goal = {self.goal_bias:g}"

    def compare_label(self, base: str) -> str:
        parts = [f"p_goal={self.goal_bias:g}", *(["shortcut"] if self.shortcut else [])]
        parts += [*(["paper-exact"] if not self.goal_connect else []), *([base] if base != "fixed" else [])]
        return ", ".join([*parts, *(["RNS"] if self.reaction_null_space else [])])

    def settings(self, problem: Problem) -> dict[str, Any]:
        box = self.sampling_box(problem)
        return {
            "step": self.step,
            "goal_bias": self.goal_bias,
            "ik_solver": self.ik_solver,
            "ik_operations": self.ik_operations,
            "goal_connect": self.goal_connect,
            "connect_radius_m": self.goal_connect_radius if self.goal_connect else None,
            "sampling": {"min": list(box.min), "max": list(box.max)},
            "reaction_null_space": self.reaction_null_space,
        }


def default_sampling_box(problem: Problem) -> SamplingBox:
    """A cube of half-width equal to the arm's reach, centred on joint 1: every reachable point [m]."""
    chain = problem.chain
    base = chain.joint_positions(problem.q_start)[0]
    r = chain.reach
    lo = base - r
    hi = base + r
    return SamplingBox((float(lo[0]), float(lo[1]), float(lo[2])), (float(hi[0]), float(hi[1]), float(hi[2])))


SPEC = PlannerSpec(
    name="rrt",
    summary="the paper's RRT over end-effector positions, one FABRIK operation per node (fixed or "
    "free-floating base)",
    options=RRTOptions,
    entry="spacearm_cli.core.planning.rrt.kernel:plan_rrt",
    free_floating=True,
    ompl_name="geometric_spacearm_RRT",
    settings_keys=(
        "ik_solver",
        "ik_operations",
        "goal_connect",
        "connect_radius_m",
        "sampling",
        "reaction_null_space",
    ),
    shared_keys=("step", "goal_bias"),
    compare_axes=("reaction_null_space", "goal_connect", "goal_bias"),
    details=RRTDetails,
    compile_s=(31.0, 50.0),
    test_options={"max_iterations": 1000, "goal_bias": 0.1, "step": 0.3},
)
