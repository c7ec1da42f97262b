"""Scenario files (docs/scenario-format.md): the YAML format's models (`schema`), reading and validating a
file or a mapping (`loading`), a validated scenario and errors pointing into its file (`located`), the
checks across fields (`semantics`), and the core problem and planner options of a scenario (`problem`)."""

from typing import TYPE_CHECKING, Any

from spacearm_cli.scenario.loading import load_scenario, packaged_scenario, scenario_from_dict
from spacearm_cli.scenario.located import LoadedScenario
from spacearm_cli.scenario.schema import SCHEMA_VERSION, Expect, Scenario

if TYPE_CHECKING:
    from spacearm_cli.scenario.problem import planner_options, to_problem


def __getattr__(name: str) -> Any:
    """`planner_options` and `to_problem`, imported on first use: they load the kernels, which reading
    or listing scenario files does not need."""
    if name in ("planner_options", "to_problem"):
        from spacearm_cli.scenario import problem

        return getattr(problem, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "SCHEMA_VERSION",
    "Expect",
    "LoadedScenario",
    "Scenario",
    "load_scenario",
    "packaged_scenario",
    "planner_options",
    "scenario_from_dict",
    "to_problem",
]
