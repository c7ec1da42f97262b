"""spacearm: collision-free motion planning for a multi-joint manipulator on a spacecraft.

Implements Xie et al., "Obstacle Avoidance and Path Planning for Multi-Joint Manipulator in a Space
Robot" (IEEE Access 2020): an RRT over end-effector positions with FABRIK inverse kinematics, a
capsule-sphere collision model and a free-floating base, plus joint-space planners and an IK benchmark.

The names below are the Python API (docs/api.md)::

    import spacearm_cli as sa

    run = sa.plan("scenarios/xie2020_case2.yaml", seed=1)
    run.status, run.path.q, run.result.iterations, run.verification
    sa.write_outputs(run, "out/case2")
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from spacearm_cli.version import __version__

if TYPE_CHECKING:
    from spacearm_cli.api import plan, write_outputs
    from spacearm_cli.core.ik.solve import SOLVERS, IKResult, solve_ik
    from spacearm_cli.core.planning.details import PlannerDetails
    from spacearm_cli.core.planning.options import PlannerOptions, SamplingBox
    from spacearm_cli.core.planning.registry import PLANNERS
    from spacearm_cli.core.planning.rrt.options import RRTOptions
    from spacearm_cli.core.planning.rrt_connect.options import RRTConnectOptions
    from spacearm_cli.core.planning.rrt_star.options import RRTStarOptions
    from spacearm_cli.core.types import Chain, FoundPath, PlanResult, Problem, Status
    from spacearm_cli.core.verify import Verification
    from spacearm_cli.errors import (
        InvalidInputError,
        OptionError,
        OutputError,
        ScenarioError,
        SpacearmError,
        UnknownNameError,
        UnsupportedProblemError,
    )
    from spacearm_cli.runner import Plan
    from spacearm_cli.scenario import LoadedScenario, Scenario, load_scenario, scenario_from_dict

# Where each name of the API lives. A name is imported at its first use (`__getattr__`), not with the
# package: every `spacearm` command starts by importing `spacearm_cli`, and most need neither the
# planners, numba, pydantic nor the verifier.
_HOMES = {
    "spacearm_cli.api": ("plan", "write_outputs"),
    "spacearm_cli.core.ik.solve": ("SOLVERS", "IKResult", "solve_ik"),
    "spacearm_cli.core.planning.details": ("PlannerDetails",),
    "spacearm_cli.core.planning.options": ("PlannerOptions", "SamplingBox"),
    "spacearm_cli.core.planning.registry": ("PLANNERS",),
    "spacearm_cli.core.planning.rrt.options": ("RRTOptions",),
    "spacearm_cli.core.planning.rrt_connect.options": ("RRTConnectOptions",),
    "spacearm_cli.core.planning.rrt_star.options": ("RRTStarOptions",),
    "spacearm_cli.core.types": ("Chain", "FoundPath", "PlanResult", "Problem", "Status"),
    "spacearm_cli.core.verify": ("Verification",),
    "spacearm_cli.errors": (
        "InvalidInputError",
        "OptionError",
        "OutputError",
        "ScenarioError",
        "SpacearmError",
        "UnknownNameError",
        "UnsupportedProblemError",
    ),
    "spacearm_cli.runner": ("Plan",),
    "spacearm_cli.scenario": ("LoadedScenario", "Scenario", "load_scenario", "scenario_from_dict"),
}
_HOME = {name: module for module, names in _HOMES.items() for name in names}


def __getattr__(name: str) -> Any:
    """An API name, imported from its module at first use (and kept here for the next)."""
    module = _HOME.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})


# A literal list, for linters and type checkers; `tests/test_api_exports.py` checks that it, `_HOMES` and
# the imports above name the same API.
__all__ = [
    "PLANNERS",
    "SOLVERS",
    "Chain",
    "FoundPath",
    "IKResult",
    "InvalidInputError",
    "LoadedScenario",
    "OptionError",
    "OutputError",
    "Plan",
    "PlanResult",
    "PlannerDetails",
    "PlannerOptions",
    "Problem",
    "RRTConnectOptions",
    "RRTOptions",
    "RRTStarOptions",
    "SamplingBox",
    "Scenario",
    "ScenarioError",
    "SpacearmError",
    "Status",
    "UnknownNameError",
    "UnsupportedProblemError",
    "Verification",
    "__version__",
    "load_scenario",
    "plan",
    "scenario_from_dict",
    "solve_ik",
    "write_outputs",
]
