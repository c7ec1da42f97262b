"""`spacearm compare`: settings of one scenario (planners, goal biases, bases) run over the same seeds.

Each run is `runner.run_record` of one setting and seed, so that a compare's records equal what
`spacearm plan --seed` and `batch` give for the same problem, timing aside.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from spacearm_cli.core.planning.options import PlannerOptions
from spacearm_cli.core.types import Problem
from spacearm_cli.report.records import RunRecord
from spacearm_cli.runner import run_record
from spacearm_cli.scenario import LoadedScenario, Scenario, to_problem

Setting = tuple[str, Problem, PlannerOptions]


@dataclass(frozen=True, slots=True)
class CompareJob:
    """One run of `compare_runs`, as plain data: the process that runs it rebuilds the setting's problem
    from the scenario (as `batch` does), so that its arrays are the read-only ones the kernels were
    compiled for, and the record does not depend on where it ran."""

    index: int
    scenario: dict[str, Any]  # the scenario as JSON data: its pydantic model does not pickle
    sha256: str
    directory: str
    tolerance: float
    fixed: bool
    options: PlannerOptions
    seed: int


_compare_problems: dict[tuple[str, str, float, bool], Problem] = {}


def compare_job(job: CompareJob) -> tuple[int, RunRecord]:
    """Run one `CompareJob`: (its index, its record). Module-level, so that worker processes can take it."""
    key = (job.sha256, job.directory, job.tolerance, job.fixed)
    problem = _compare_problems.get(key)
    if problem is None:
        scenario = Scenario.model_validate(job.scenario)
        problem = dataclasses.replace(to_problem(scenario, Path(job.directory)), tolerance=job.tolerance)
        problem = dataclasses.replace(problem, mass=None) if job.fixed else problem
        if len(_compare_problems) >= 16:
            _compare_problems.clear()
        _compare_problems[key] = problem
    return job.index, run_record(problem, job.options, job.seed)


def start_compare_worker(planners: tuple[str, ...], floating: bool) -> None:
    """Start-up of a `compare` worker process: leave Ctrl-C to the parent (which stops the workers) and
    load the kernels of `planners` (with `floating`, the free-floating base's), and no others."""
    import signal

    from spacearm_cli.core.warmup import warm_up

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    warm_up(planners, floating=floating, ik=False)


# Where `compare_runs` sends its jobs: an executor's `results` (`batch.executors`), which calls the job
# function on every job and yields the results in any order.
RunJobs = Callable[[Callable[[Any], Any], Sequence[Any]], Iterable[Any]]


def compare_runs(
    loaded: LoadedScenario,
    settings: list[Setting],
    seeds: list[int],
    advance: Callable[[], None] | None = None,
    run_jobs: RunJobs | None = None,
) -> list[tuple[str, RunRecord]]:
    """Every (label, problem, options) setting of `loaded` (`compare_settings`) for every seed, as
    (label, record), setting by setting and seed by seed; a run with seed s is reproduced by `spacearm
    plan --seed s`. The runs go to `run_jobs` (an entered executor's `results`; default: one after the
    other in this process) and may finish in any order: a record depends only on its setting and seed,
    so the list is the same wherever they ran but for the timing fields. `advance()` is called after
    each run."""
    runs = [(label, problem, options, seed) for label, problem, options in settings for seed in seeds]
    data = loaded.scenario.model_dump(mode="json", by_alias=True, exclude_unset=True)
    where = (data, loaded.sha256, str(loaded.directory))
    jobs = [
        CompareJob(i, *where, problem.tolerance, problem.mass is None, options, seed)
        for i, (_, problem, options, seed) in enumerate(runs)
    ]
    found: dict[int, RunRecord] = {}
    for index, record in (run_jobs or _one_by_one)(compare_job, jobs):
        found[index] = record
        if advance is not None:
            advance()
    return [(run[0], found[i]) for i, run in enumerate(runs)]


def _one_by_one(fn: Callable[[Any], Any], jobs: Sequence[Any]) -> Iterator[Any]:
    """`fn` of every job, in this process and in order."""
    for job in jobs:
        yield fn(job)


def compare_settings(
    loaded: LoadedScenario,
    algorithms: list[str],
    bases: list[str],
    axes: Mapping[str, Sequence[Any] | None],
    tolerance: float | None = None,
    max_iterations: int | None = None,
    shortcut: bool | None = None,
) -> tuple[list[Setting], Problem]:
    """The settings `compare` runs, and the problem (with `tolerance` [m] if given): every planner of
    `algorithms` (default: the file's) on every base of `bases` ("fixed", "free-floating"; default: the
    file's), with every combination of the values `axes` gives for the planner's `compare_axes` (option
    name -> values; None or absent: the file's), its first axis outermost. An option meaningful on a
    free-floating base only (`option(floating_only=True)`) takes its default on the fixed base. A setting
    that cannot be planned is a `ScenarioError` naming the flag."""
    from spacearm_cli.core.planning.registry import planner_spec
    from spacearm_cli.errors import OptionError, ScenarioError, UnsupportedProblemError
    from spacearm_cli.scenario import planner_options

    problem = loaded.to_problem()
    if tolerance is not None:
        problem = dataclasses.replace(problem, tolerance=tolerance)
    bases = bases or ["fixed" if problem.mass is None else "free-floating"]
    if "free-floating" in bases and problem.mass is None:
        raise ScenarioError(loaded.path, "needs base: type: free_floating", "--bases free-floating")
    for axis, values in axes.items():
        if any(values or ()) and "free-floating" not in bases and _floating_only(axis):
            raise ScenarioError(
                loaded.path, "needs a free-floating setting (--bases free-floating)", f"{_flag(axis)} on"
            )
    problems = {"fixed": dataclasses.replace(problem, mass=None), "free-floating": problem}
    settings: list[Setting] = []
    for name in algorithms or [loaded.scenario.planner.algorithm]:
        spec = planner_spec(name)
        defaults = {f.name: f.default for f in dataclasses.fields(spec.options)}
        for base in bases:
            grid = [
                [defaults[axis]]
                if base == "fixed" and _floating_only(axis)
                else list(axes.get(axis) or [None])
                for axis in spec.compare_axes
            ]
            for values in itertools.product(*grid):
                try:
                    options = planner_options(
                        loaded.scenario,
                        name,
                        max_iterations=max_iterations,
                        shortcut=shortcut,
                        **dict(zip(spec.compare_axes, values, strict=True)),
                    )
                    spec.validate(problems[base], options)
                except (OptionError, UnsupportedProblemError) as exc:
                    flag = (
                        _flag(exc.option)
                        if exc.option in (*spec.compare_axes, "shortcut")
                        else "--algorithms"
                    )
                    raise ScenarioError(loaded.path, str(exc), flag) from None
                settings.append((options.compare_label(base), problems[base], options))
    return settings, problem


def _floating_only(option: str) -> bool:
    """Whether a planner's option `option` means something on a free-floating base only."""
    from spacearm_cli.core.planning.registry import PLANNERS

    return any(
        f.name == option and f.metadata["floating_only"]
        for spec in PLANNERS.values()
        for f in dataclasses.fields(spec.options)
    )


def _flag(option: str) -> str:
    """The command-line flag of option `option` (goal_bias: --goal-bias)."""
    return "--" + option.replace("_", "-")
