"""RRT*'s own statistics of a run (`PlanResult.details`): its warm start, and how path.json writes it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from spacearm_cli.core.planning.details import PlannerDetails
from spacearm_cli.core.schema_parts import closed, count, num, or_null


@dataclass(frozen=True, slots=True)
class RRTStarDetails(PlannerDetails):
    """A warm-started RRT*'s RRT-Connect iterations (`warm_start_iterations`) and the joint-space length
    [rad] of the path it started from (`warm_start_length`). Both None without a warm start (cold, at the
    goal already, or without goal configurations); the length None when RRT-Connect found no path and
    RRT* ran cold."""

    SCHEMA: ClassVar[dict[str, Any]] = {
        "warm_start": or_null(
            closed(
                {
                    "rrt_connect_iterations": count("RRT-Connect's iterations"),
                    "initial_joint_path_length_rad": or_null(
                        num("the length of the path RRT* started from; null: none found", minimum=0)
                    ),
                },
                "rrt-star's warm start; null without one",
            )
        )
    }

    warm_start_iterations: int | None = None
    warm_start_length: float | None = None

    def to_json(self) -> dict[str, Any]:
        if self.warm_start_iterations is None:
            return {"warm_start": None}
        return {
            "warm_start": {
                "rrt_connect_iterations": self.warm_start_iterations,
                "initial_joint_path_length_rad": self.warm_start_length,
            }
        }

    @classmethod
    def summary_rows(cls, stats: dict[str, Any]) -> list[tuple[str, str]]:
        warm = stats.get("warm_start")
        if warm is None:
            return []
        length, its = warm["initial_joint_path_length_rad"], warm["rrt_connect_iterations"]
        return [
            (
                "warm start",
                f"RRT-Connect, {its} iteration{'' if its == 1 else 's'}: "
                + ("no path (cold start)" if length is None else f"a {length:.3f} rad path"),
            )
        ]
