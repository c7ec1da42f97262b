"""Scenario files: Pydantic models of the YAML format (SPEC §2) and their conversion to core types.

Lengths are metres and angles degrees in the file; `to_problem` converts to radians, the only unit
inside the code. Every problem with a file is raised as one `ScenarioError` naming the file, the
field and, where the parser knows it, the YAML line.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal, get_args

import numpy as np
import yaml
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError, model_validator

from spacearm_cli.core.collision import configuration_clearance
from spacearm_cli.core.floating.mass import MassProperties, slender_link_mass_properties
from spacearm_cli.core.planning.rrt import default_sampling_box
from spacearm_cli.core.types import Chain, Problem, RRTOptions
from spacearm_cli.errors import ScenarioError

SCHEMA_VERSION = 1

# Strict numbers: a quoted "0.2" or a boolean is a wrong type, not a number; NaN and inf are refused.
Num = Annotated[float, Field(strict=True, allow_inf_nan=False)]
Positive = Annotated[float, Field(strict=True, allow_inf_nan=False, gt=0)]
Vec3 = Annotated[list[Num], Field(min_length=3, max_length=3)]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class JointRow(_Model):
    """One modified-DH row: a_{i-1} [m], alpha_{i-1} [deg], d_i [m], constant theta offset [deg]."""

    a: Num = Field(description="link length a_{i-1} [m]")
    alpha: Num = Field(description="link twist alpha_{i-1} [deg]")
    d: Num = Field(description="link offset d_i [m]")
    theta: Num = Field(0.0, description="constant offset added to the joint variable [deg]")
    limits: Annotated[list[Num], Field(min_length=2, max_length=2)] | None = Field(
        None, description="[min, max] of the joint variable [deg]; absent = unlimited"
    )

    @model_validator(mode="after")
    def _ordered_limits(self) -> JointRow:
        if self.limits is not None and not self.limits[0] < self.limits[1]:
            raise ValueError(f"limits must be [min, max] with min < max, got {self.limits}")
        return self


class EndEffectorRow(_Model):
    """The fixed end-effector row (last row of Table 1)."""

    a: Num = 0.0
    alpha: Num = 0.0
    d: Num = 0.0
    theta: Num = 0.0


class Arm(_Model):
    """The manipulator: DH rows, the fixed end-effector row and the capsule radius of each link."""

    joints: list[JointRow] = Field(min_length=1, description="one modified-DH row per revolute joint")
    end_effector: EndEffectorRow = Field(default_factory=EndEffectorRow)
    link_radius: Positive | list[Positive] = Field(
        0.01, description="capsule radius r_Li [m]: one number for every link, or one per link"
    )


class Start(_Model):
    joints: list[Num] = Field(description="start joint variables [deg], one per joint")


class Goal(_Model):
    position: Vec3 = Field(description="end-effector target p_Ed in the inertial frame [m]")
    tolerance: Positive = Field(0.02, description="the paper's Step 7 'error' [m]")


class Obstacle(_Model):
    center: Vec3 = Field(description="sphere centre p_oj [m]")
    radius: Positive = Field(description="sphere radius r_oj [m]")


class SamplingBounds(_Model):
    """Axis-aligned box the RRT draws random points from [m]."""

    min: Vec3
    max: Vec3

    @model_validator(mode="after")
    def _ordered(self) -> SamplingBounds:
        if not all(lo < hi for lo, hi in zip(self.min, self.max, strict=True)):
            raise ValueError(
                f"sampling bounds need min < max on every axis, got min={self.min} max={self.max}"
            )
        return self


class Planner(_Model):
    """Planner settings; the defaults are the paper's where it gives them."""

    algorithm: Literal["rrt", "rrt-connect", "rrt-star"] = Field(
        "rrt",
        description="rrt: the paper's end-effector RRT; rrt-connect: joint-space RRT-Connect; rrt-star: "
        "joint-space informed RRT* (cost: joint-space length). The joint-space planners need a fixed base",
    )
    step: Positive = Field(0.2, description="RRT step u [m]")
    goal_bias: Annotated[float, Field(strict=True, ge=0.0, le=1.0, allow_inf_nan=False)] = Field(
        0.01, description="p_goal, probability of drawing the target (0 = paper Case 1)"
    )
    max_iterations: Annotated[int, Field(strict=True, gt=0)] = Field(
        20000,
        description="iteration budget; rrt and rrt-connect stop at their first path, rrt-star (anytime) "
        "runs the whole budget, which defaults to 1000 for it",
    )
    time_limit: Positive | None = Field(None, description="wall-clock limit [s]; none by default")
    seed: Annotated[int, Field(strict=True, ge=0)] = 0
    sampling: SamplingBounds | None = Field(
        None, description="sampling box [m]; default: a cube of half-width reach around joint 1"
    )
    ik_solver: Literal["fabrik-paper"] = "fabrik-paper"
    ik_operations: Annotated[int, Field(strict=True, gt=0)] = Field(
        1, description="FABRIK operations per node"
    )
    clearance_margin: Annotated[float, Field(strict=True, gt=0.0, allow_inf_nan=False)] = Field(
        1e-4, description="an edge whose clearance falls to this [m] or below is rejected"
    )
    goal_connect: Annotated[bool, Field(strict=True)] = Field(
        True,
        description="ours: a new node within connect_radius of the target also tries a converging IK solve "
        "to the target itself (false = the paper's algorithm exactly)",
    )
    connect_radius: Positive | None = Field(
        None,
        description="goal-connection radius [m]; default: 1.5 x step (measured: 200/200 on both paper cases)",
    )
    joint_step: Positive | None = Field(
        None, description="rrt-connect / rrt-star: extension step, |Δq|_2 [rad]; default 1.0 / 0.5"
    )
    goal_configurations: Annotated[int, Field(strict=True, gt=0, le=64)] = Field(
        4, description="rrt-connect / rrt-star: distinct IK solutions of the target used as joint-space goals"
    )
    shortcut: Annotated[bool, Field(strict=True)] = Field(
        False, description="shorten the found path (random shortcuts, then a final pass; fixed base)"
    )
    shortcut_rounds: Annotated[int, Field(strict=True, ge=0)] = Field(
        200, description="random shortcut tries"
    )
    warm_start: Annotated[bool, Field(strict=True)] = Field(
        True,
        description="rrt-star: start from RRT-Connect's path for the same seed (informed from the first "
        "iteration; never longer than RRT-Connect's)",
    )
    reaction_null_space: Annotated[bool, Field(strict=True)] = Field(
        False,
        description="free-floating base only: extend with steps that keep the spacecraft's attitude "
        "(reaction null space) where they stay within the joint limits",
    )


class FixedBase(_Model):
    """The paper's simplification: the spacecraft does not move."""

    type: Literal["fixed"] = "fixed"


def _symmetric_positive_definite(rows: list[list[float]]) -> list[list[float]]:
    m = np.asarray(rows, dtype=np.float64)
    if not np.allclose(m, m.T, rtol=1e-9, atol=1e-12):
        raise ValueError(f"inertia must be symmetric, got {rows}")
    if np.linalg.eigvalsh(m).min() <= 0.0:
        raise ValueError(
            f"inertia must be positive definite, got eigenvalues {np.linalg.eigvalsh(m).round(6).tolist()}"
        )
    return rows


Inertia = Annotated[
    list[Vec3], Field(min_length=3, max_length=3), AfterValidator(_symmetric_positive_definite)
]


class Body(_Model):
    """A rigid body's mass [kg], centre of mass [m] and inertia about it [kg m²], in its own frame."""

    mass: Positive
    com: Vec3 = Field(description="centre of mass [m]: spacecraft in the base frame, link i in DH frame i")
    inertia: Inertia = Field(
        description="3x3 inertia about the centre of mass [kg m²], symmetric positive definite"
    )


class SlenderLinks(_Model):
    """Every link a uniform solid cylinder along its segment (mass = density x length, CoM mid-link)."""

    model: Literal["slender"]
    linear_density: Positive = Field(20.0, description="[kg/m]")
    radius: Positive = Field(0.05, description="cylinder radius [m]")


class FreeFloatingBase(_Model):
    """Free-floating spacecraft (SPEC §5): its motion follows from zero total momentum (Eq. 5-7)."""

    type: Literal["free_floating"]
    spacecraft: Body
    links: list[Body] | SlenderLinks = Field(description="one body per link, or a slender-cylinder model")
    rk4_steps: Annotated[int, Field(strict=True, gt=0, le=1000)] = Field(
        8, description="RK4 steps integrating the base pose along each edge (error ~1e-11 at 8, paper arm)"
    )


DegreesPerJoint = Annotated[float, Field(strict=True, gt=0.0, allow_inf_nan=False)]


class TrajectorySettings(_Model):
    """Time parameterisation of a found path (spacearm_cli/core/trajectory.py)."""

    mode: Literal["polyline", "spline", "none"] = Field(
        "polyline",
        description="polyline: time-optimal along the certified path, at rest at every node; spline: "
        "TOPP-RA along a certified C2 spline through the nodes (fixed base; falls back to polyline); none",
    )
    max_velocity: DegreesPerJoint | list[DegreesPerJoint] = Field(
        30.0, description="joint velocity limit [deg/s], one for all joints or one per joint"
    )
    max_acceleration: DegreesPerJoint | list[DegreesPerJoint] = Field(
        60.0, description="joint acceleration limit [deg/s^2], one for all joints or one per joint"
    )
    sample_dt: Annotated[float, Field(strict=True, gt=0.0, le=1.0, allow_inf_nan=False)] = Field(
        0.01, description="sampling interval of trajectory.csv [s]"
    )

    def limits(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """(velocity [rad/s], acceleration [rad/s²]) limits, (n,) each."""
        v = np.radians(np.broadcast_to(np.asarray(self.max_velocity, dtype=np.float64), (n,)))
        a = np.radians(np.broadcast_to(np.asarray(self.max_acceleration, dtype=np.float64), (n,)))
        return v.copy(), a.copy()


class Expect(_Model):
    """What `spacearm batch` requires of a scenario over its N seeds (SPEC §6); absent keys are not checked.

    Keep wall-clock expectations out of shipped scenarios: CI machines differ in speed.
    """

    success_rate: Annotated[float, Field(strict=True, ge=0.0, le=1.0, allow_inf_nan=False)] | None = Field(
        None, description="least fraction of runs that find a verified path, in [0, 1]"
    )
    max_median_iterations: Annotated[int, Field(strict=True, gt=0)] | None = Field(
        None, description="largest median of iterations over all runs (a failed run counts its whole budget)"
    )
    min_clearance: Annotated[float, Field(strict=True, ge=0.0, allow_inf_nan=False)] | None = Field(
        None, description="least clearance [m] along every verified path (the minimum over successful runs)"
    )
    max_median_planning_s: Positive | None = Field(
        None, description="largest median planning time [s] over all runs (machine-dependent)"
    )


class Scenario(_Model):
    """One planning problem, as written in a scenario file (SPEC §2)."""

    schema_version: Literal[1]
    name: str = Field(min_length=1)
    description: str = ""
    arm: Arm
    start: Start
    goal: Goal
    obstacles: list[Obstacle] = Field(default_factory=list)
    planner: Planner = Field(default_factory=Planner)
    base: FixedBase | FreeFloatingBase = Field(default_factory=FixedBase, discriminator="type")
    trajectory: TrajectorySettings = Field(default_factory=TrajectorySettings)
    expect: Expect | None = Field(None, description="expectations `spacearm batch` checks (SPEC §6)")


# ---------------------------------------------------------------------------------------------
# Loading, with YAML line numbers for error messages.

Loc = tuple[str | int, ...]


@dataclass(frozen=True, slots=True)
class LoadedScenario:
    """A validated scenario, the file it came from and the SHA-256 of that file's bytes."""

    scenario: Scenario
    path: Path
    sha256: str
    lines: dict[Loc, int]

    def to_problem(self) -> Problem:
        return to_problem(self.scenario)


def _line_map(node: yaml.Node, loc: Loc, out: dict[Loc, int], path: Path) -> None:
    """Record the 1-based line of every mapping value and sequence item under `node`."""
    out[loc] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        seen: set[object] = set()
        for key_node, value_node in node.value:
            key = key_node.value
            if key in seen:
                raise ScenarioError(path, "duplicate key", _dotted((*loc, key)), key_node.start_mark.line + 1)
            seen.add(key)
            _line_map(value_node, (*loc, key), out, path)
            out[(*loc, key)] = key_node.start_mark.line + 1
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _line_map(item, (*loc, i), out, path)


def _dotted(loc: Loc) -> str:
    """``('arm', 'joints', 2, 'd')`` -> ``arm.joints[2].d``."""
    text = ""
    for part in loc:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text


def _line_of(lines: dict[Loc, int], loc: Loc) -> int | None:
    """Line of `loc`, or of its nearest ancestor that the file has."""
    for k in range(len(loc), -1, -1):
        if loc[:k] in lines:
            return lines[loc[:k]]
    return None


def _submodel(annotation: Any) -> type[BaseModel] | None:
    """The model class inside an annotation such as `Model`, `Model | None` or `list[Model]`."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in get_args(annotation):
        found = _submodel(arg)
        if found is not None:
            return found
    return None


def _model_fields(loc: Loc) -> list[str]:
    """Field names allowed at `loc` (for "unknown field" messages), or [] if not a model."""
    model: type[BaseModel] | None = Scenario
    for part in loc:
        if isinstance(part, int):
            continue
        field = model.model_fields.get(part) if model is not None else None
        model = _submodel(field.annotation) if field is not None else None
    return list(model.model_fields) if model is not None else []


def _data_loc(data: Any, loc: Loc, kind: str) -> Loc:
    """The part of a Pydantic error location that names a place in the file.

    Pydantic puts union-branch tags (e.g. ``constrained-float``) into locations; they are dropped by
    following the location through the data. A missing field keeps its own name at the end.
    """
    out: list[str | int] = []
    cur = data
    for i, part in enumerate(loc):
        if (isinstance(cur, dict) and part in cur) or (
            isinstance(cur, list) and isinstance(part, int) and 0 <= part < len(cur)
        ):
            out.append(part)
            cur = cur[part]
        elif kind == "missing" and i == len(loc) - 1:
            out.append(part)
    return tuple(out)


def _describe(error: Any, loc: Loc) -> tuple[Loc, str]:
    """Turn one Pydantic error at file location `loc` into (location, a message a user can act on)."""
    kind = error["type"]
    if kind == "extra_forbidden":
        allowed = _model_fields(loc[:-1])
        hint = f" (allowed here: {', '.join(allowed)})" if allowed else ""
        return loc, f"unknown field{hint}"
    if kind == "missing":
        return loc, "missing required field"
    if kind in ("too_short", "too_long") and loc == ("arm", "joints"):
        return loc, "the arm has no joints: give at least one DH row"
    if kind == "union_tag_invalid":
        ctx = error.get("ctx", {})
        return (*loc, "type"), f"unknown type {ctx.get('tag')!r}; choose from {ctx.get('expected_tags')}"
    if kind == "value_error":
        return loc, str(error["msg"]).removeprefix("Value error, ")
    if kind == "finite_number":
        return loc, f"must be a finite number, got {error['input']!r}"
    if kind == "literal_error" and loc == ("schema_version",):
        return (
            loc,
            f"unsupported schema_version {error['input']!r}; this spacearm reads version {SCHEMA_VERSION}",
        )
    if kind in ("too_short", "too_long"):
        ctx = error.get("ctx", {})
        bound = (
            f"at least {ctx.get('min_length')}" if kind == "too_short" else f"at most {ctx.get('max_length')}"
        )
        return loc, f"expected {bound} items, got {ctx.get('actual_length')}"
    message = error["msg"]
    value = error.get("input")
    if isinstance(value, (int, float, str, bool)) or value is None:
        message = f"{message}, got {value!r}"
    return loc, message


def load_scenario(path: Path | str) -> LoadedScenario:
    """Read, parse and validate a scenario file (syntax, types, bounds and the semantic checks)."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ScenarioError(path, f"cannot read file: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8")
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except UnicodeDecodeError:
        raise ScenarioError(path, "not a text file (expected UTF-8 YAML)") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        line = mark.line + 1 if mark is not None else None
        raise ScenarioError(path, f"not valid YAML: {problem}", line=line) from None
    if not isinstance(data, dict) or node is None:
        raise ScenarioError(path, "expected a YAML mapping of scenario fields at the top level", line=1)
    lines: dict[Loc, int] = {}
    _line_map(node, (), lines, path)
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        # The most specific error: for a union (a number or a list), the branch that got deepest.
        located = [(_data_loc(data, tuple(e["loc"]), e["type"]), e) for e in exc.errors()]
        best = max(located, key=lambda pair: len(pair[0]))
        loc, message = _describe(best[1], best[0])
        raise ScenarioError(path, message, _dotted(loc), _line_of(lines, loc)) from None
    loaded = LoadedScenario(scenario, path, hashlib.sha256(raw).hexdigest(), lines)
    _check_semantics(loaded)
    return loaded


def _check_semantics(loaded: LoadedScenario) -> None:
    """Checks that need more than one field: counts, limits, collisions, reach."""
    s = loaded.scenario

    def fail(loc: Loc, message: str) -> None:
        raise ScenarioError(loaded.path, message, _dotted(loc), _line_of(loaded.lines, loc))

    n = len(s.arm.joints)
    if isinstance(s.arm.link_radius, list) and len(s.arm.link_radius) != n:
        fail(("arm", "link_radius"), f"expected {n} radii (one per link), got {len(s.arm.link_radius)}")
    if isinstance(s.base, FreeFloatingBase) and isinstance(s.base.links, list) and len(s.base.links) != n:
        fail(("base", "links"), f"expected {n} link bodies (one per joint), got {len(s.base.links)}")
    if len(s.start.joints) != n:
        fail(("start", "joints"), f"expected {n} angles (one per joint), got {len(s.start.joints)}")
    for key in ("max_velocity", "max_acceleration"):
        value = getattr(s.trajectory, key)
        if isinstance(value, list) and len(value) != n:
            fail(("trajectory", key), f"expected one limit or {n} (one per joint), got {len(value)}")
    if isinstance(s.base, FreeFloatingBase) and s.planner.algorithm != "rrt":
        fail(
            ("planner", "algorithm"),
            f"{s.planner.algorithm} plans in joint space with a fixed base; a "
            "free-floating base needs rrt (its motion depends on the path, so a goal tree's base poses "
            "are unknown)",
        )
    if isinstance(s.base, FreeFloatingBase) and s.planner.shortcut:
        fail(
            ("planner", "shortcut"),
            "shortcutting needs a fixed base (a changed path moves the spacecraft differently)",
        )
    if s.planner.reaction_null_space and not isinstance(s.base, FreeFloatingBase):
        fail(("planner", "reaction_null_space"), "the reaction null space needs base: type: free_floating")
    if s.planner.reaction_null_space and n < 6:
        fail(
            ("planner", "reaction_null_space"),
            f"the reaction null space needs at least 6 joints (3 for the end-effector, 3 for the "
            f"attitude), the arm has {n}",
        )
    for i, (row, q) in enumerate(zip(s.arm.joints, s.start.joints, strict=True)):
        if row.limits is not None and not row.limits[0] <= q <= row.limits[1]:
            fail(
                ("start", "joints", i),
                f"joint {i + 1} starts at {q:g} deg, outside its limits "
                f"[{row.limits[0]:g}, {row.limits[1]:g}] deg",
            )
    problem = to_problem(s)
    chain = problem.chain
    c, link, obstacle = configuration_clearance(chain, problem.obstacles, problem.q_start)
    if c <= 0.0:
        fail(
            ("start", "joints"),
            f"start configuration collides: link {link + 1} with obstacle {obstacle + 1}, "
            f"penetration {-c:.4f} m",
        )
    margin = s.planner.clearance_margin
    if c <= margin:
        fail(
            ("start", "joints"),
            f"start configuration is {c:.2e} m from obstacle {obstacle + 1} (link {link + 1}), within "
            f"planner.clearance_margin = {margin:g} m, so no motion from it could be certified",
        )
    for j, ob in enumerate(problem.obstacles):
        gap = float(np.linalg.norm(problem.target - ob[:3]))
        if gap <= ob[3]:
            fail(
                ("goal", "position"),
                f"target lies inside obstacle {j + 1} (centre {list(ob[:3])}, radius {ob[3]:g} m, "
                f"{gap:.3f} m from its centre)",
            )
    base = chain.joint_positions(problem.q_start)[0]
    dist = float(np.linalg.norm(problem.target - base))
    arm_reach = chain.reach
    if dist > arm_reach:
        fail(
            ("goal", "position"),
            f"target out of reach: {dist:.3f} m from joint 1, but the links add up to only {arm_reach:.3f} m",
        )


def to_problem(s: Scenario) -> Problem:
    """Core `Problem` of a validated scenario, in radians."""
    rows = s.arm.joints
    n = len(rows)
    dh = np.array([[r.a, math.radians(r.alpha), r.d, math.radians(r.theta)] for r in rows])
    e = s.arm.end_effector
    ee = np.array([e.a, math.radians(e.alpha), e.d, math.radians(e.theta)])
    radius = s.arm.link_radius
    radii = np.asarray(radius, dtype=np.float64) if isinstance(radius, list) else np.full(n, radius)
    limits = np.array([np.radians(r.limits) if r.limits is not None else [-np.inf, np.inf] for r in rows])
    obstacles = np.array([[*o.center, o.radius] for o in s.obstacles], dtype=np.float64).reshape(-1, 4)
    chain = Chain(dh, ee, radii, limits)
    return Problem(
        chain=chain,
        q_start=np.radians(np.asarray(s.start.joints, dtype=np.float64)),
        target=np.asarray(s.goal.position, dtype=np.float64),
        tolerance=s.goal.tolerance,
        obstacles=obstacles,
        name=s.name,
        mass=_mass_properties(s.base, chain) if isinstance(s.base, FreeFloatingBase) else None,
    )


def _mass_properties(base: FreeFloatingBase, chain: Chain) -> MassProperties:
    """Core `MassProperties` of a free-floating base (validated: positive masses, SPD inertias)."""
    sc = base.spacecraft
    if isinstance(base.links, SlenderLinks):
        return slender_link_mass_properties(
            chain.dh,
            chain.ee,
            base_mass=sc.mass,
            base_com=np.array(sc.com),
            base_inertia=np.array(sc.inertia),
            linear_density=base.links.linear_density,
            radius=base.links.radius,
        )
    return MassProperties(
        sc.mass,
        np.array(sc.com),
        np.array(sc.inertia),
        np.array([b.mass for b in base.links]),
        np.array([b.com for b in base.links]),
        np.array([b.inertia for b in base.links]),
    )


RRT_STAR_ITERATIONS = 1000  # RRT*'s default budget (measured: 17 ms on Case 2; no shorter path after)


def rrt_options(
    s: Scenario,
    problem: Problem,
    goal_bias: float | None = None,
    time_limit: float | None = None,
    max_iterations: int | None = None,
    goal_connect: bool | None = None,
    reaction_null_space: bool | None = None,
    algorithm: str | None = None,
    shortcut: bool | None = None,
) -> RRTOptions:
    """Planner options of a scenario, with command-line overrides where given.

    RRT* is anytime (it runs its whole budget), so unless the file sets `max_iterations` for
    `algorithm: rrt-star` it gets `RRT_STAR_ITERATIONS` instead of the first-path planners' budget.
    """
    p = s.planner
    algorithm = p.algorithm if algorithm is None else algorithm
    own_budget = p.algorithm == "rrt-star" and "max_iterations" in p.model_fields_set
    if max_iterations is None and algorithm == "rrt-star" and not own_budget:
        max_iterations = RRT_STAR_ITERATIONS
    if p.sampling is not None:
        lo, hi = tuple(p.sampling.min), tuple(p.sampling.max)
    else:
        lo, hi = default_sampling_box(problem)
    return RRTOptions(
        step=p.step,
        goal_bias=p.goal_bias if goal_bias is None else goal_bias,
        max_iterations=p.max_iterations if max_iterations is None else max_iterations,
        sampling_lo=lo,  # type: ignore[arg-type]
        sampling_hi=hi,  # type: ignore[arg-type]
        ik_operations=p.ik_operations,
        clearance_margin=p.clearance_margin,
        time_limit=p.time_limit if time_limit is None else time_limit,
        goal_connect=p.goal_connect if goal_connect is None else goal_connect,
        connect_radius=1.5 * p.step if p.connect_radius is None else p.connect_radius,
        base_steps=s.base.rk4_steps if isinstance(s.base, FreeFloatingBase) else 8,
        reaction_null_space=p.reaction_null_space if reaction_null_space is None else reaction_null_space,
        algorithm=algorithm,
        joint_step=p.joint_step,
        goal_configurations=p.goal_configurations,
        shortcut=p.shortcut if shortcut is None else shortcut,
        shortcut_rounds=p.shortcut_rounds,
        warm_start=p.warm_start,
    )


def packaged_scenario(name: str = "xie2020_case2.yaml") -> Path:
    """Path of a scenario shipped with the package (the wheel's copy, or the source tree's)."""
    shipped = resources.files("spacearm_cli") / "scenarios" / name
    if shipped.is_file():
        return Path(str(shipped))
    return Path(__file__).resolve().parent.parent / "scenarios" / name
