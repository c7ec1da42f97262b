"""Every planner, declared once: the scenario schema, the command line, warm-up, reports, compare, batch
and the OMPL logs read this registry, and no module outside core/planning names a planner (a test checks
it). Adding a planner is a package of two or three modules (its options class and `PlannerSpec` in one
that loads no kernels, with the path.json keys it writes, its compare axes and compile time; its planning
function, its loop driven by `termination.Termination`; its own statistics, a `PlannerDetails`, if any)
and one entry here."""

from __future__ import annotations

from spacearm_cli.core.errors import UnknownNameError
from spacearm_cli.core.planning.options import PlannerOptions, PlannerSpec
from spacearm_cli.core.planning.rrt import options as rrt_options
from spacearm_cli.core.planning.rrt_connect import options as rrt_connect_options
from spacearm_cli.core.planning.rrt_star import options as rrt_star_options

# A scenario's planner when its file names none: the paper's.
DEFAULT_PLANNER = rrt_options.SPEC.name

PLANNERS: dict[str, PlannerSpec] = {
    spec.name: spec for spec in (rrt_options.SPEC, rrt_connect_options.SPEC, rrt_star_options.SPEC)
}


def planner_spec(name: str) -> PlannerSpec:
    """The planner called `name`; an unknown name is an `UnknownNameError` listing the planners."""
    try:
        return PLANNERS[name]
    except KeyError:
        raise UnknownNameError(f"unknown planner {name!r}; choose from {', '.join(PLANNERS)}") from None


def spec_of(options: PlannerOptions) -> PlannerSpec:
    """The planner whose options class `options` is an instance of."""
    for spec in PLANNERS.values():
        if type(options) is spec.options:
            return spec
    raise TypeError(f"{type(options).__name__} is not the options class of a registered planner")
