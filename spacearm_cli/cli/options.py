"""Arguments and options several commands take, each declared once: the scenario argument (a file or a
shipped scenario's name), the iteration budget, time limit, workers, goal connection, and factories for
the outputs, seeds, planners and shortcut options whose help each command words itself."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from spacearm_cli.core.planning.options import DEFAULT_TIME_LIMIT_S
from spacearm_cli.core.planning.registry import PLANNERS

SCENARIO_HELP = "Scenario YAML file, or the name of a shipped one (`spacearm scenarios` lists them)"

ScenarioArg = Annotated[
    Path, typer.Argument(help=f"{SCENARIO_HELP}.", metavar="SCENARIO", show_default=False)
]

OptionalScenarioArg = Annotated[
    Path | None,
    typer.Argument(
        help=f"{SCENARIO_HELP} [default: xie2020_case2, the paper's Case 2].",
        metavar="SCENARIO",
        show_default=False,
    ),
]


def scenario_file(arg: Path | None) -> Path:
    """The file a scenario argument names (`scenario.loading.find_scenario`; None: the paper's Case 2);
    a name that is neither a file nor a shipped scenario is a one-line `ScenarioError`."""
    from spacearm_cli.scenario.loading import find_scenario, packaged_scenario

    return packaged_scenario() if arg is None else find_scenario(arg)


# Options several commands take, declared once. An option's further long names are older spellings
# (`Command`); its metavar says what the value is, and its help the default.
MaxIterationsOption = Annotated[
    int | None,
    typer.Option(
        "--max-iterations",
        help="Iteration budget, overriding the scenario [default: the scenario's planner.max_iterations].",
        min=1,
        metavar="N",
        show_default=False,
    ),
]


def positive_finite(value: float | None) -> float | None:
    """A float option's check, the scenario file's own: positive and finite (None: not given)."""
    import math

    if value is not None and not (math.isfinite(value) and value > 0):
        raise typer.BadParameter(f"must be a positive, finite number, got {value:g}")
    return value


TimeLimitOption = Annotated[
    float | None,
    typer.Option(
        help="Wall-clock limit per run [s] (the output says when it fired; results then depend on the "
        f"machine's speed) [default: the scenario's planner.time_limit, else {DEFAULT_TIME_LIMIT_S:g}].",
        callback=positive_finite,
        metavar="SECONDS",
        show_default=False,
    ),
]
MAX_SEEDS = 100_000  # seeds per scenario or setting: more is a typo, and the records would not fit in memory

WorkersOption = Annotated[
    int | None,
    typer.Option(
        help="Worker processes [default: the CPU count]; 1 runs in this process.",
        min=1,
        metavar="N",
        show_default=False,
    ),
]
GoalConnectOption = Annotated[
    bool | None,
    typer.Option(
        "--goal-connect/--no-goal-connect",
        help="rrt: try a converging IK solve to the target from nodes within connect_radius (ours); "
        "--no-goal-connect runs the paper's algorithm exactly [default: the scenario's, true].",
        show_default=False,
    ),
]


# Options several commands take with a help of their own: one declaration each, the help passed in.
def output_option(help: str, *names: str, folder: bool = False, show_default: bool = True) -> Any:
    """A file (or, with `folder`, a folder) the command writes: `names`, or `--out`/`-o`; FILE or DIR."""
    return typer.Option(
        *(names or ("--out", "-o")),
        help=help,
        file_okay=not folder,
        dir_okay=folder,
        metavar="DIR" if folder else "FILE",
        show_default=show_default,
    )


def seeds_option(runs: str) -> Any:
    """`--seeds`: how many runs, at most `MAX_SEEDS`; `runs` says which seeds they take."""
    return typer.Option(help=f"{runs}; at most {MAX_SEEDS}.", min=1, max=MAX_SEEDS, metavar="N")


def planners_option(help: str, several: bool = True) -> Any:
    """`--algorithms` (several planners, comma-separated) or `--algorithm` (one); either spelling works."""
    names = ("--algorithms", "--algorithm") if several else ("--algorithm", "--algorithms")
    return typer.Option(
        *names, help=help, show_default=False, metavar=("," if several else "|").join(PLANNERS)
    )


def shortcut_option(help: str) -> Any:
    """`--shortcut/--no-shortcut`: whether to shorten found paths (None: as the scenario says)."""
    return typer.Option("--shortcut/--no-shortcut", help=help, show_default=False)
