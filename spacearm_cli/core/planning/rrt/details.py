"""The paper's RRT's own statistics of a run (`PlanResult.details`), and how path.json writes them."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from spacearm_cli.core.planning.details import PlannerDetails
from spacearm_cli.core.schema_parts import count, or_null


@dataclass(frozen=True, slots=True)
class RRTDetails(PlannerDetails):
    """`reaction_null_space_fallbacks`: reaction-null-space steps (extensions and goal connections) that
    fell back to the plain step (joint limits, or a step too long to stay linear); None when the run did
    not use the reaction null space."""

    SCHEMA: ClassVar[dict[str, Any]] = {
        "reaction_null_space_fallbacks": or_null(
            count("reaction-null-space steps that fell back to the plain step; null: not used")
        )
    }

    reaction_null_space_fallbacks: int | None = None

    def to_json(self) -> dict[str, Any]:
        return {"reaction_null_space_fallbacks": self.reaction_null_space_fallbacks}
