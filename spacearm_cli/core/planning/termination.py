"""When a planner's chunk loop stops: one driver for every planner (OMPL's PlannerTerminationCondition).

Each planner grows its tree in compiled chunks of iterations (a size of its own: small enough for a
responsive progress line and time limit, large enough that returning to Python costs nothing
measurable) and returns to Python between them, where progress is reported and the wall-clock limit
is enforced. The limit is checked before every chunk but a run's first, which always runs (a limit of
0 s still grows one chunk); a run that continues earlier work (RRT* after its warm start) is checked
before its first chunk too, since that work may have spent the time. Chunking does not change the
result. A run's outcome is read from here once, so its `status` and its `time_limit_fired` cannot
disagree.
"""

from __future__ import annotations

from collections.abc import Callable

from spacearm_cli.core.compile_clock import planning_clock
from spacearm_cli.core.planning.tree import ProgressFn
from spacearm_cli.core.status import Status


class Termination:
    """The iteration budget, the time limit [s] and a full tree of one planner run, with its progress."""

    __slots__ = (
        "checked",
        "chunk",
        "max_iterations",
        "progress",
        "t0",
        "time_limit",
        "time_limit_fired",
        "tree_full",
    )

    def __init__(
        self,
        max_iterations: int,
        time_limit: float | None,
        chunk: int,
        progress: ProgressFn | None = None,
        t0: float | None = None,
        continues: bool = False,
    ) -> None:
        """Start the run's clock now, or at `t0` (a `planning_clock()` reading) when work came before.

        `continues`: the run carries on earlier work, so even its first chunk waits for the time limit.
        """
        self.max_iterations = int(max_iterations)
        self.time_limit = time_limit
        self.chunk = int(chunk)
        self.progress = progress
        self.t0 = planning_clock() if t0 is None else t0
        self.time_limit_fired = False
        self.tree_full = False
        self.checked = continues

    def next_stop(self, iterations: int) -> int | None:
        """The iteration count the next chunk runs to, or None when the run stops here."""
        if iterations >= self.max_iterations or self.tree_full:
            return None
        if self.checked and self.time_limit is not None and self.elapsed() > self.time_limit:
            self.time_limit_fired = True
            return None
        self.checked = True
        return min(self.max_iterations, iterations + self.chunk)

    def report(self, iterations: int, nodes: int, best: Callable[[], float]) -> None:
        """Pass a chunk's progress on; `best` (the least goal distance [m]) is computed only if asked for."""
        if self.progress is not None:
            self.progress(iterations, nodes, float(best()))

    def elapsed(self) -> float:
        """Planning time so far [s], compile time excluded."""
        return planning_clock() - self.t0

    def status(self, solved: bool) -> Status:
        """How the run ended: solved, else the time limit if it fired, else the iteration budget."""
        if solved:
            return Status.EXACT_SOLUTION
        return Status.TIME_LIMIT if self.time_limit_fired else Status.ITERATION_LIMIT
