"""How a planner run ended: a module of its own, so that the path.json schema reads it without the
kernels."""

from __future__ import annotations

from enum import Enum


class Status(Enum):
    """How a planner run ended (the values are written to path.json)."""

    EXACT_SOLUTION = "exact_solution"  # a node within goal tolerance of the target
    ITERATION_LIMIT = "iteration_limit"  # max_iterations ran out first
    TIME_LIMIT = "time_limit"  # the wall-clock limit fired first
    INVALID_GOAL = "invalid_goal"  # joint-space planners: no collision-free IK solution of the target found

    @property
    def success(self) -> bool:
        return self is Status.EXACT_SOLUTION
