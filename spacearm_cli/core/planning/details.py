"""A planner's own statistics of a run (`PlanResult.details`): the base class every planner's derives
from, in a module that loads no kernels (the registry, read for the command line's help, names them)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar


@dataclass(frozen=True, slots=True)
class PlannerDetails:
    """A planner's own statistics of a run, beyond what `PlanResult` has for every planner. A planner
    with any derives a class (in its package) and names it in its `PlannerSpec.details`; this one has
    none."""

    # path.json `stats` keys `to_json` writes, with their JSON Schemas (the path schema adds null, which
    # the other planners write).
    SCHEMA: ClassVar[dict[str, Any]] = {}

    def to_json(self) -> dict[str, Any]:
        """The statistics as path.json's `stats` writes them (the keys of `SCHEMA`)."""
        return {}

    @classmethod
    def summary_rows(cls, stats: dict[str, Any]) -> list[tuple[str, str]]:
        """Rows (label, text) for the plan's summary table, from a written `stats` block."""
        return []


NO_DETAILS = PlannerDetails()
