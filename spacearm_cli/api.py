"""The Python API (docs/api.md): load a scenario, plan it as `spacearm plan` does, write its files, solve IK.

A plan made here is the command line's plan for the same scenario, seed and options: the same path.json
apart from its `timing` block. Everything is in SI units and radians, positions in the inertial frame.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from spacearm_cli.core.errors import InvalidInputError
from spacearm_cli.core.planning.tree import ProgressFn
from spacearm_cli.runner import Plan, run_plan, write_plan
from spacearm_cli.scenario import LoadedScenario, load_scenario, planner_options


def plan(
    scenario: LoadedScenario | str | Path,
    seed: int | None = None,
    algorithm: str | None = None,
    trajectory: str | None = None,
    progress: ProgressFn | None = None,
    **options: Any,
) -> Plan:
    """Plan `scenario` (loaded, or a file or shipped scenario's name to load) as `spacearm plan` does;
    nothing is written.

    `algorithm` names the planner (default: the file's `planner.algorithm`); `options` override the
    file's options of that planner (e.g. ``goal_bias=0.05``, ``shortcut=True``); `seed` seeds the one
    random generator (default: the file's `planner.seed`); `trajectory` is polyline, spline or none
    (default: the file's `trajectory.mode`); `progress(iterations, nodes, best)` is called as the tree
    grows. Raises `ScenarioError` for a bad file, `OptionError` for an option the planner does not take
    or a value out of range, `UnsupportedProblemError` for a problem the planner cannot plan.
    """
    if not isinstance(scenario, (LoadedScenario, str, os.PathLike)):
        raise InvalidInputError(
            f"plan takes a LoadedScenario or a scenario file's path, got {type(scenario).__name__}"
        )
    if progress is not None and not callable(progress):
        raise InvalidInputError(f"progress must be a function or None, got {type(progress).__name__}")
    loaded = scenario if isinstance(scenario, LoadedScenario) else load_scenario(scenario)
    chosen = planner_options(loaded.scenario, algorithm, **options)
    seed = loaded.scenario.planner.seed if seed is None else seed
    return run_plan(loaded, chosen, seed, trajectory, progress)


def write_outputs(run: Plan, out_dir: str | Path, figures: bool = True) -> list[Path]:
    """Write `run`'s path.json, trajectory.csv and (with `figures`) its PNGs into `out_dir`, as `spacearm
    plan --out` does; returns the files written."""
    if not isinstance(run, Plan):
        raise InvalidInputError(f"write_outputs takes what plan() returned, got {type(run).__name__}")
    if not isinstance(out_dir, (str, os.PathLike)):
        raise InvalidInputError(f"out_dir must be a folder's path, got {type(out_dir).__name__}")
    return write_plan(run, Path(out_dir), figures)
