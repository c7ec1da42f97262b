"""Planner options and planner declarations: what every planner takes, and how each declares its own.

Each planner declares, in a module that loads no kernels (its package's `options`), an options
class (a frozen dataclass deriving from `PlannerOptions`, with its own defaults) and a `PlannerSpec`
(its name, options class, where its entry function is, whether it handles a free-floating base, its OMPL
name); `registry` lists the specs. An option's documentation, unit and
bounds live in its field's metadata (`option`), so that the scenario schema, the command line and the
documentation all read them from here, and the options check themselves on construction.
"""

from __future__ import annotations

import dataclasses
import importlib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from numbers import Integral, Real
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple

from spacearm_cli.core.errors import OptionError, UnsupportedProblemError
from spacearm_cli.core.planning.details import PlannerDetails

if TYPE_CHECKING:
    import numpy as np

    from spacearm_cli.core.planning.tree import ProgressFn
    from spacearm_cli.core.types import PlanResult, Problem


def option(
    default: Any,
    doc: str,
    unit: str = "",
    *,
    gt: float | None = None,
    ge: float | None = None,
    le: float | None = None,
    choices: tuple[str, ...] = (),
    in_file: bool = True,
    floating_only: bool = False,
) -> Any:
    """A dataclass field for an option: its default, a one-line description, its unit ("m", "rad", "s",
    "" for none) and bounds (``gt``: > bound, ``ge``: >=, ``le``: <=; ``choices`` for a string); ``in_file``
    False for options of the Python API only; ``floating_only`` for an option that means something on a
    free-floating base only (its default on a fixed one: what `compare` runs there)."""
    meta = {"doc": doc, "unit": unit, "gt": gt, "ge": ge, "le": le, "choices": choices, "in_file": in_file}
    meta["floating_only"] = floating_only
    return field(default=default, metadata=meta)


class SamplingBox(NamedTuple):
    """An axis-aligned box [m] in the inertial frame: its `min` and `max` corners (3 each)."""

    min: tuple[float, float, float]
    max: tuple[float, float, float]


def _check_value(planner: str, name: str, value: Any, meta: dict[str, Any]) -> None:
    """Raise `OptionError` when `value` is outside the bounds in `meta` (None is "not set")."""
    if value is None or isinstance(value, SamplingBox):
        return
    if meta["choices"]:
        if value not in meta["choices"]:
            raise OptionError(planner, name, f"must be one of {', '.join(meta['choices'])}, got {value!r}")
        return
    if isinstance(value, bool):
        return
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        raise OptionError(planner, name, f"must be a finite number, got {value!r}")
    for key, ok, text in (
        ("gt", lambda b: value > b, "greater than"),
        ("ge", lambda b: value >= b, "at least"),
        ("le", lambda b: value <= b, "at most"),
    ):
        bound = meta[key]
        if bound is not None and not ok(bound):
            raise OptionError(planner, name, f"must be {text} {bound:g}, got {value!r}")


# The wall-clock limit of a run when neither the file nor the command line gives one [s]: far above what
# the default iteration budget takes on the shipped scenarios, so that it only ends a runaway run.
DEFAULT_TIME_LIMIT_S = 60.0


@dataclass(frozen=True, kw_only=True)
class PlannerOptions:
    """Options every planner takes; each planner's class adds its own (and may change a default).

    The names in `COMMON` apply whichever planner runs; the others are the planner's own.
    """

    planner: ClassVar[str] = ""
    COMMON: ClassVar[tuple[str, ...]] = (
        "time_limit",
        "clearance_margin",
        "edge_max_steps",
        "shortcut",
        "shortcut_rounds",
    )

    max_iterations: int = option(20_000, "iteration budget (the deterministic limit)", ge=1)
    time_limit: float | None = option(
        DEFAULT_TIME_LIMIT_S,
        "wall-clock limit (0: stop after the first chunk), so that a target out of reach ends; None: none",
        "s",
        ge=0,
    )
    clearance_margin: float = option(
        1e-4, "an edge whose clearance falls to this or below is rejected", "m", gt=0
    )
    edge_max_steps: int = option(
        100_000,
        "conservative-advancement steps per edge before it counts as undecided (not free)",
        ge=1,
        in_file=False,
    )
    shortcut: bool = option(False, "shorten the found path (random shortcuts, then a final pass)")
    shortcut_rounds: int = option(200, "random shortcut tries", ge=0, le=100_000)

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            kind = str(f.type).split("|")[0].strip()
            if kind == "int" and value is not None:
                if isinstance(value, bool) or not isinstance(value, Integral):
                    raise OptionError(self.planner, f.name, f"must be a whole number, got {value!r}")
                value = int(value)  # numpy's integers too, as plain ints (path.json is JSON)
            elif kind == "float" and isinstance(value, Real) and not isinstance(value, (int, float)):
                value = float(value)  # numpy's floats as plain floats; a plain int stays as written
            object.__setattr__(self, f.name, value)
            _check_value(self.planner, f.name, value, dict(f.metadata))

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """Every option's name, in declaration order."""
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def own_names(cls) -> tuple[str, ...]:
        """The names of this planner's own options (`max_iterations` and those of its class)."""
        return tuple(n for n in cls.names() if n not in PlannerOptions.COMMON)

    @classmethod
    def build(cls, values: dict[str, Any]) -> PlannerOptions:
        """The options from a mapping of names to values; a name the planner does not take is an
        `OptionError` listing the ones it does."""
        known = set(cls.names())
        for name in values:
            if name not in known:
                own = ", ".join(cls.own_names())
                raise OptionError(
                    cls.planner,
                    name,
                    f"not an option of {cls.planner} (its own options: {own}; "
                    f"and every planner's: {', '.join(PlannerOptions.COMMON)})",
                )
        return cls(**values)

    def check_problem(self, problem: Problem) -> None:
        """Raise `UnsupportedProblemError` if these options cannot be used on `problem` (none here)."""

    def title(self) -> str:
        """The planner and its own parameters, for figure titles (e.g. "rrt, p_goal = 0.01")."""
        return self.planner

    def compare_label(self, base: str) -> str:
        """How `compare` names this setting on `base` ("fixed" or "free-floating"): the planner, then
        what differs from the defaults."""
        return ", ".join(
            [self.planner, *(["shortcut"] if self.shortcut else []), *([base] if base != "fixed" else [])]
        )

    def settings(self, problem: Problem) -> dict[str, Any]:
        """This planner's own settings as written in path.json's planner block (units in the keys)."""
        return {}


# Keys of path.json's planner block that every planner writes, null where it has no such setting.
SHARED_SETTINGS_KEYS = ("step", "goal_bias", "joint_step_rad", "goal_configurations_deg")

PlanFn = Callable[["Problem", Any, "np.random.Generator", "ProgressFn | None"], "PlanResult"]


@dataclass(frozen=True)
class PlannerSpec:
    """One planner, declared once.

    Attributes:
        name: as in the scenario file and on the command line.
        summary: one line for help texts.
        options: its options class; its default `max_iterations` is the planner's default budget.
        entry: where the planner itself is, "module:function"; `run` imports it on first use, so that
            reading the registry (the command line's flags and help) loads no kernels.
        free_floating: whether it plans with a free-floating base.
        ompl_name: its name in OMPL benchmark logs.
        settings_keys: the keys of path.json's planner block only this planner writes (its `settings`),
            each required in its block and refused in the others'.
        shared_keys: those of `SHARED_SETTINGS_KEYS` it writes with a value (the others it writes null).
        compare_axes: the options `spacearm compare` varies for it, each through the flag of its name
            (--goal-bias for goal_bias), the first outermost in compare's grid; the others' settings are
            the file's.
        needs_shortcut: it shortens paths whatever its options (RRT*'s warm start), so its warm-up
            includes shortcutting.
        details: the class of its own statistics of a run (`PlanResult.details`), which declares the
            path.json `stats` keys it writes (written null by the other planners).
        test_options: small budgets (and any settings they need) under which the property tests run it
            on random arms and scenes, quickly.
        compile_s: its kernels' cold compile on this project's 2-core machine [s], fixed base and
            free-floating (`spacearm warm-up`, an empty cache, one process), for the notice a command
            prints before compiling.
    """

    name: str
    summary: str
    options: type[PlannerOptions]
    entry: str
    free_floating: bool
    ompl_name: str
    settings_keys: tuple[str, ...] = ()
    shared_keys: tuple[str, ...] = ()
    compare_axes: tuple[str, ...] = ()
    needs_shortcut: bool = False
    details: type[PlannerDetails] = PlannerDetails
    test_options: Mapping[str, Any] = field(default_factory=dict)
    compile_s: tuple[float, float] = (20.0, 30.0)

    @property
    def run(self) -> PlanFn:
        """``run(problem, options, rng, progress) -> PlanResult``: the planner (`entry`), imported."""
        module, _, name = self.entry.partition(":")
        run: PlanFn = getattr(importlib.import_module(module), name)
        return run

    @property
    def default_max_iterations(self) -> int:
        """The planner's default iteration budget."""
        return int(self.options().max_iterations)

    def validate(self, problem: Problem, options: PlannerOptions) -> None:
        """Raise `UnsupportedProblemError` when this planner, or these options, cannot plan `problem`."""
        if not isinstance(options, self.options):
            raise TypeError(f"{self.name} takes {self.options.__name__}, got {type(options).__name__}")
        if problem.mass is not None and not self.free_floating:
            raise UnsupportedProblemError(
                self.name, f"{self.name} plans with a fixed base only, not a free-floating one"
            )
        options.check_problem(problem)
