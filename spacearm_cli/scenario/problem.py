"""From a validated scenario to the core's problem and planner options.

`to_problem` converts degrees to radians (the only unit inside the code); `planner_options` builds the
options a plan runs with from the `planner:` block: the common keys, the file's own planner's keys or
another planner's section, and overrides from the command line.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from spacearm_cli.core.floating.mass import MassProperties, slender_link_mass_properties
from spacearm_cli.core.planning.options import PlannerOptions, SamplingBox
from spacearm_cli.core.planning.registry import planner_spec
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.world import Shapes, box_row
from spacearm_cli.scenario.schema import (
    COMMON_OPTIONS,
    OWN_OPTIONS,
    Box,
    Capsule,
    FreeFloatingBase,
    SamplingBounds,
    Scenario,
    SlenderLinks,
    Sphere,
    section_field,
)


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
    chain = Chain(dh, ee, radii, limits)
    return Problem(
        chain=chain,
        q_start=np.radians(np.asarray(s.start.joints, dtype=np.float64)),
        target=np.asarray(s.goal.position, dtype=np.float64),
        tolerance=s.goal.tolerance,
        obstacles=shapes_of(s.obstacles, "obstacle"),
        name=s.name,
        mass=_mass_properties(s.base, chain) if isinstance(s.base, FreeFloatingBase) else None,
        rk4_steps=s.base.rk4_steps if isinstance(s.base, FreeFloatingBase) else 8,
        body=shapes_of(s.base.body, "body shape"),
        self_collision=s.arm.self_collision,
        allowed_collisions=tuple((i - 1, j - 1) for i, j in s.arm.allowed_collisions),
        mounted_links=tuple(k - 1 for k in s.base.mounted_links),
    )


def shapes_of(shapes: Sequence[Sphere | Box | Capsule], label: str) -> Shapes:
    """Core `Shapes` of a list of scenario shapes, each labelled "`label` N" by its place in the file."""
    kinds: dict[type, list[tuple[int, list[float]]]] = {Sphere: [], Capsule: [], Box: []}
    for k, shape in enumerate(shapes):
        if isinstance(shape, Sphere):
            row = [*shape.center, shape.radius]
        elif isinstance(shape, Capsule):
            row = [*shape.start, *shape.end, shape.radius]
        else:
            row = list(box_row(shape.center, shape.size, np.radians(shape.rpy)))
        kinds[type(shape)].append((k, row))
    spheres, capsules, boxes = ([row for _, row in kinds[kind]] for kind in (Sphere, Capsule, Box))
    labels = tuple(f"{label} {k + 1}" for kind in (Sphere, Capsule, Box) for k, _ in kinds[kind])
    return Shapes(
        np.array(spheres, dtype=np.float64).reshape(-1, 4),
        np.array(capsules, dtype=np.float64).reshape(-1, 7),
        np.array(boxes, dtype=np.float64).reshape(-1, 16),
        labels,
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
