"""The planners' one termination driver: budget, time limit and a full tree, and status agreeing with it."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
import pytest

from spacearm_cli.core.compile_clock import planning_clock
from spacearm_cli.core.planning.registry import PLANNERS
from spacearm_cli.core.planning.rrt import kernel as rrt
from spacearm_cli.core.planning.rrt import tree as rrt_tree
from spacearm_cli.core.planning.rrt_connect import floating as rrt_connect_floating
from spacearm_cli.core.planning.rrt_connect import kernel as rrt_connect
from spacearm_cli.core.planning.rrt_star import floating as rrt_star_floating
from spacearm_cli.core.planning.rrt_star import kernel as rrt_star
from spacearm_cli.core.planning.rrt_star import tree as star_tree
from spacearm_cli.core.planning.termination import Termination
from spacearm_cli.core.types import Problem, Status
from tests.core.joint_planning import floating_paper_problem, options_for
from tests.reference import paper_problem


def test_budget_and_chunks() -> None:
    run = Termination(1000, None, 256)
    stops = []
    while (stop := run.next_stop(stops[-1] if stops else 0)) is not None:
        stops.append(stop)
    assert stops == [256, 512, 768, 1000]
    assert run.status(False) is Status.ITERATION_LIMIT and not run.time_limit_fired
    assert run.status(True) is Status.EXACT_SOLUTION


def test_the_first_chunk_runs_unless_the_run_continues_earlier_work() -> None:
    fresh = Termination(10**6, 0.0, 32)
    assert fresh.next_stop(0) == 32  # a limit of 0 s still grows one chunk
    assert fresh.next_stop(32) is None and fresh.time_limit_fired
    assert fresh.status(False) is Status.TIME_LIMIT
    assert fresh.status(True) is Status.EXACT_SOLUTION  # an anytime planner's path, the limit recorded
    late = Termination(10**6, 1e-3, 32, t0=planning_clock() - 1.0, continues=True)
    assert late.next_stop(0) is None and late.time_limit_fired


def test_a_full_tree_ends_the_run_as_the_iteration_limit() -> None:
    run = Termination(10**6, None, 32)
    assert run.next_stop(0) == 32
    run.tree_full = True
    assert run.next_stop(32) is None and run.status(False) is Status.ITERATION_LIMIT


def test_progress_is_computed_only_when_asked_for() -> None:
    calls: list[tuple[int, int, float]] = []

    def best() -> float:
        calls.append((-1, -1, -1.0))
        return 0.5

    Termination(10, None, 1).report(3, 4, best)
    assert calls == []
    Termination(10, None, 1, progress=lambda i, n, d: calls.append((i, n, d))).report(3, 4, best)
    assert calls == [(-1, -1, -1.0), (3, 4, 0.5)]


def _advance(counters_of: Callable[[tuple[object, ...]], np.ndarray], slot: int) -> Callable[..., bool]:
    """A chunk that only advances the iteration counter to its stop and spends 2 ms: it never solves."""

    def chunk(*args: object) -> bool:
        counters_of(args)[slot] = args[-1]
        time.sleep(0.002)
        return False

    return chunk


# Each planner loop's compiled chunk, replaced by `_advance` (where its counters are, and their slot).
CHUNKS = {
    (rrt, "_rrt_chunk"): _advance(lambda a: a[6].counters, rrt_tree.ITERATIONS),
    (rrt_connect, "_connect_chunk"): _advance(lambda a: a[6], rrt_connect.ITERATIONS),
    (rrt_connect, "floating_connect_chunk"): _advance(lambda a: a[8], rrt_connect_floating.ITERATIONS),
    (rrt_star, "star_chunk"): _advance(lambda a: a[5].counters, star_tree.ITERATIONS),
    (rrt_star, "floating_star_chunk"): _advance(lambda a: a[7].counters, rrt_star_floating.ITERATIONS),
}


def _problems() -> list[tuple[str, str, Callable[[], Problem]]]:
    cases: list[tuple[str, str, Callable[[], Problem]]] = []
    for name, spec in PLANNERS.items():
        cases.append((name, "fixed", paper_problem))
        if spec.free_floating:
            cases.append((name, "free-floating", floating_paper_problem))
    return cases


@pytest.mark.parametrize(("planner", "base", "problem_of"), _problems())
def test_every_planner_reports_its_time_limit(
    planner: str, base: str, problem_of: Callable[[], Problem], monkeypatch: pytest.MonkeyPatch
) -> None:
    """A run the time limit stops says so twice: `status` time_limit and `time_limit_fired` true."""
    for (module, name), fake in CHUNKS.items():
        monkeypatch.setattr(module, name, fake)
    problem = problem_of()
    spec = PLANNERS[planner]
    options = options_for(problem, planner, max_iterations=10**9, time_limit=0.02)
    result = spec.run(problem, options, np.random.default_rng(0), None)
    assert result.status is Status.TIME_LIMIT and result.time_limit_fired is True, (planner, base)
    assert type(result.details) is spec.details, (planner, base)  # its own statistics, as declared
    # A chunk ran before the limit was checked (RRT*'s in its warm start, which spent the time).
    warm_start = getattr(result.details, "warm_start_iterations", None) or 0
    assert result.iterations + warm_start > 0 and result.iterations < 10**9
    untimed = spec.run(
        problem, options_for(problem, planner, max_iterations=3000), np.random.default_rng(0), None
    )
    assert untimed.status is Status.ITERATION_LIMIT and untimed.time_limit_fired is False
    assert untimed.iterations == 3000
