"""Scenario files (docs/scenario-format.md): the YAML format's models (`schema`), reading and validating a
file or a mapping (`loading`), a validated scenario and errors pointing into its file (`located`), the
checks across fields (`semantics`), and the core problem and planner options of a scenario (`problem`)."""

from spacearm_cli.scenario.loading import load_scenario, packaged_scenario, scenario_from_dict
from spacearm_cli.scenario.located import LoadedScenario
from spacearm_cli.scenario.problem import planner_options, to_problem
from spacearm_cli.scenario.schema import SCHEMA_VERSION, Expect, Scenario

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
