"""From a validated scenario to the core's problem and planner options, and the checks that need both.

`to_problem` converts degrees to radians (the only unit inside the code); `planner_options` builds the
options a plan runs with from the `planner:` block: the common keys, the file's own planner's keys or
another planner's section, and overrides from the command line.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from spacearm_cli.core.collision import configuration_clearance
from spacearm_cli.core.errors import OptionError, UnsupportedProblemError
from spacearm_cli.core.floating.mass import MassProperties, slender_link_mass_properties
from spacearm_cli.core.planning.options import PlannerOptions, SamplingBox
from spacearm_cli.core.planning.registry import PLANNERS, planner_spec
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.scenario.loading import LoadedScenario, fail
from spacearm_cli.scenario.schema import (
    COMMON_OPTIONS,
    OWN_OPTIONS,
    FreeFloatingBase,
    SamplingBounds,
    Scenario,
    SlenderLinks,
    section_field,
)

# Every planner's own option names, and the planner sections' field names by planner.
_ALL_OWN = {name for names in OWN_OPTIONS.values() for name in names}
_SECTIONS = {section_field(name): name for name in PLANNERS}


def planner_options(s: Scenario, algorithm: str | None = None, **overrides: Any) -> PlannerOptions:
    """The options a plan of `s` runs with, for `algorithm` (default: the file's `planner.algorithm`).

    The common keys of `planner:` apply to every planner; the file's other flat keys are its own
    planner's options; another planner takes its section (`planner: {rrt-star: {...}}`), else its own
    defaults. `overrides` (command-line values; None = not given) come last. An option the planner does
    not take, or one out of range, is an `OptionError`.
    """
    name = s.planner.algorithm if algorithm is None else algorithm
    spec = planner_spec(name)
    p = s.planner
    values: dict[str, Any] = {k: getattr(p, k) for k in COMMON_OPTIONS if getattr(p, k) is not None}
    source = p if name == p.algorithm else getattr(p, section_field(name))
    if source is not None:
        values.update({k: getattr(source, k) for k in OWN_OPTIONS[name] if getattr(source, k) is not None})
    values.update({k: v for k, v in overrides.items() if v is not None})
    if isinstance(values.get("sampling"), SamplingBounds):
        box = values["sampling"]
        values["sampling"] = SamplingBox(tuple(box.min), tuple(box.max))
    return spec.options.build(values)


def check_semantics(loaded: LoadedScenario) -> None:
    """Checks that need more than one field: counts, the planner's keys and problem, limits, collisions,
    reach."""
    s = loaded.scenario

    def check(ok: bool, loc: tuple[str | int, ...], message: str) -> None:
        if not ok:
            raise fail(loaded, loc, message)

    n = len(s.arm.joints)
    if isinstance(s.arm.link_radius, list):
        check(
            len(s.arm.link_radius) == n,
            ("arm", "link_radius"),
            f"expected {n} radii (one per link), got {len(s.arm.link_radius)}",
        )
    if isinstance(s.base, FreeFloatingBase) and isinstance(s.base.links, list):
        check(
            len(s.base.links) == n,
            ("base", "links"),
            f"expected {n} link bodies (one per joint), got {len(s.base.links)}",
        )
    check(
        len(s.start.joints) == n,
        ("start", "joints"),
        f"expected {n} angles (one per joint), got {len(s.start.joints)}",
    )
    for key in ("max_velocity", "max_acceleration"):
        value = getattr(s.trajectory, key)
        if isinstance(value, list):
            check(
                len(value) == n,
                ("trajectory", key),
                f"expected one limit or {n} (one per joint), got {len(value)}",
            )
    _check_planner_keys(loaded)
    for i, (row, q) in enumerate(zip(s.arm.joints, s.start.joints, strict=True)):
        if row.limits is not None and not row.limits[0] <= q <= row.limits[1]:
            raise fail(
                loaded,
                ("start", "joints", i),
                f"joint {i + 1} starts at {q:g} deg, outside its limits "
                f"[{row.limits[0]:g}, {row.limits[1]:g}] deg",
            )
    problem = to_problem(s)
    try:
        options = planner_options(s)
        planner_spec(s.planner.algorithm).validate(problem, options)
    except (OptionError, UnsupportedProblemError) as exc:
        message = str(exc).removeprefix(f"{exc.planner}: {exc.option}: ")
        raise fail(loaded, ("planner", exc.option), message) from None
    chain = problem.chain
    c, link, obstacle = configuration_clearance(chain, problem.obstacles, problem.q_start)
    check(
        c > 0.0,
        ("start", "joints"),
        f"start configuration collides: link {link + 1} with obstacle {obstacle + 1}, penetration {-c:.4f} m",
    )
    margin = options.clearance_margin
    check(
        c > margin,
        ("start", "joints"),
        f"start configuration is {c:.2e} m from obstacle {obstacle + 1} "
        f"(link {link + 1}), within planner.clearance_margin = {margin:g} m, so no motion from it could be "
        "certified",
    )
    for j, ob in enumerate(problem.obstacles):
        gap = float(np.linalg.norm(problem.target - ob[:3]))
        check(
            gap > ob[3],
            ("goal", "position"),
            f"target lies inside obstacle {j + 1} (centre "
            f"{list(ob[:3])}, radius {ob[3]:g} m, {gap:.3f} m from its centre)",
        )
    dist = float(np.linalg.norm(problem.target - chain.joint_positions(problem.q_start)[0]))
    check(
        dist <= chain.reach,
        ("goal", "position"),
        f"target out of reach: {dist:.3f} m from joint 1, but the links add up to only {chain.reach:.3f} m",
    )


def _check_planner_keys(loaded: LoadedScenario) -> None:
    """The `planner:` block's keys belong to its planner, its sections to other planners."""
    p = loaded.scenario.planner
    own = OWN_OPTIONS[p.algorithm]
    for key in sorted(p.model_fields_set):
        if key in _ALL_OWN and key not in own:
            others = [name for name, names in OWN_OPTIONS.items() if key in names]
            raise fail(
                loaded,
                ("planner", key),
                f"{p.algorithm} does not use {key} (its own options: {', '.join(own)}; every planner's: "
                f"{', '.join(COMMON_OPTIONS)}); for {' or '.join(others)}, write it in that planner's "
                f"section, e.g. planner: {{{others[0]}: {{{key}: ...}}}}",
            )
        if key in _SECTIONS and _SECTIONS[key] == p.algorithm:
            raise fail(
                loaded,
                ("planner", p.algorithm),
                f"{p.algorithm} is the file's planner.algorithm: write its options directly under planner",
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
        rk4_steps=s.base.rk4_steps if isinstance(s.base, FreeFloatingBase) else 8,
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
