"""From a validated scenario to the core's problem and planner options.

`to_problem` converts degrees to radians (the only unit inside the code); `planner_options` builds the
options a plan runs with from the `planner:` block: the common keys, the file's own planner's keys or
another planner's section, and overrides from the command line.
"""

from __future__ import annotations

import functools
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.errors import InvalidInputError
from spacearm_cli.core.floating.mass import MassProperties, slender_link_mass_properties
from spacearm_cli.core.joints import next_origin_segments
from spacearm_cli.core.planning.options import PlannerOptions, SamplingBox
from spacearm_cli.core.planning.registry import planner_spec
from spacearm_cli.core.shapes import KINDS
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.world import Shapes, rpy_matrix
from spacearm_cli.scenario.fields import SamplingBounds
from spacearm_cli.scenario.planner_block import COMMON_OPTIONS, OWN_OPTIONS, section_field
from spacearm_cli.scenario.schema import (
    Arm,
    Box,
    Capsule,
    FixedBase,
    FreeFloatingBase,
    Orientation,
    Scenario,
    SlenderLinks,
    Sphere,
)
from spacearm_cli.scenario.schema import UrdfArm as UrdfArmSpec
from spacearm_cli.scenario.urdf import UrdfArm, load_urdf_arm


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


@dataclass(frozen=True, slots=True, eq=False)
class ResolvedArm:
    """The arm of a scenario as the core models it: its chain and, for a URDF, what else the file gave
    (`urdf.UrdfArm`: mass properties, the base link's geometry, SRDF pairs, notes)."""

    chain: Chain
    urdf: UrdfArm | None = None


def dh_chain(arm: Arm) -> Chain:
    """The chain of a DH arm block, in radians."""
    rows = arm.joints
    n = len(rows)
    dh = np.array([[r.a, math.radians(r.alpha), r.d, math.radians(r.theta)] for r in rows])
    e = arm.end_effector
    ee = np.array([e.a, math.radians(e.alpha), e.d, math.radians(e.theta)])
    radius = arm.link_radius
    radii = np.asarray(radius, dtype=np.float64) if isinstance(radius, list) else np.full(n, radius)
    limits = np.array([np.radians(r.limits) if r.limits is not None else [-np.inf, np.inf] for r in rows])
    return Chain.from_dh(dh, ee, radii, limits)


@functools.lru_cache(maxsize=16)
def _urdf_arm(
    path: Path, stamp: float, base: str, tip: str, radius: float | tuple[float, ...] | None, srdf: Path | None
) -> UrdfArm:
    """`urdf.load_urdf_arm`, read once per file version (`stamp`: its modification time)."""
    return load_urdf_arm(path, base, tip, list(radius) if isinstance(radius, tuple) else radius, srdf)


def resolve_arm(arm: Arm | UrdfArmSpec, directory: Path) -> ResolvedArm:
    """The core model of an arm block; a URDF (and SRDF) is read relative to `directory`. Raises
    `urdf.UrdfError` on a bad URDF."""
    if isinstance(arm, Arm):
        return ResolvedArm(dh_chain(arm))
    # realpath, not Path.resolve: a symlink loop is then the reader's one-line error, not a RuntimeError
    path = Path(os.path.realpath(directory / arm.urdf))
    srdf = Path(os.path.realpath(directory / arm.srdf)) if arm.srdf is not None else None
    stamp = path.stat().st_mtime if path.is_file() else 0.0
    radius = tuple(arm.link_radius) if isinstance(arm.link_radius, list) else arm.link_radius
    loaded = _urdf_arm(path, stamp, arm.base_link, arm.tip_link, radius, srdf)
    return ResolvedArm(loaded.chain, loaded)


def link_index(chain: Chain, ref: int | str) -> int:
    """The 0-based index of a link given by its 1-based number or its name; -1 if there is none."""
    if isinstance(ref, int):
        return ref - 1 if 1 <= ref <= chain.n_joints else -1
    return chain.link_names.index(ref) if ref in chain.link_names else -1


def start_angles(chain: Chain, joints: list[float] | dict[str, float]) -> FloatArray:
    """The start configuration [rad] of `start.joints` [deg]: a list in joint order, or a mapping by
    joint name (checked complete by `semantics`)."""
    if isinstance(joints, dict):
        return np.radians(np.array([joints[name] for name in chain.joint_names], dtype=np.float64))
    return np.radians(np.asarray(joints, dtype=np.float64))


def to_problem(s: Scenario, directory: Path | None = None, arm: ResolvedArm | None = None) -> Problem:
    """Core `Problem` of a validated scenario, in radians; a URDF arm is read relative to `directory`
    (the scenario file's folder; default the working directory) unless `arm` is given."""
    resolved = resolve_arm(s.arm, Path(".") if directory is None else directory) if arm is None else arm
    chain = resolved.chain
    extra = resolved.urdf
    allowed = [(link_index(chain, a), link_index(chain, b)) for a, b in s.arm.allowed_collisions]
    mounted = {link_index(chain, k) for k in s.base.mounted_links}
    body = shapes_of(s.base.body, "body shape")
    if extra is not None:
        allowed += list(extra.disabled)
        mounted |= set(extra.mounted)
        if extra.base_capsules.shape[0]:
            body = _with_base_link(body, extra.base_capsules, s.arm)
    return Problem(
        chain=chain,
        q_start=start_angles(chain, s.start.joints),
        target=np.asarray(s.goal.position, dtype=np.float64),
        tolerance=s.goal.tolerance,
        target_rotation=target_rotation(s.goal.orientation),
        angular_tolerance=math.radians(s.goal.angular_tolerance),
        obstacles=shapes_of(s.obstacles, "obstacle"),
        name=s.name,
        mass=_mass_properties(s.base, resolved) if isinstance(s.base, FreeFloatingBase) else None,
        rk4_steps=s.base.rk4_steps if isinstance(s.base, FreeFloatingBase) else 8,
        body=body,
        self_collision=s.arm.self_collision,
        allowed_collisions=tuple(sorted({(min(a, b), max(a, b)) for a, b in allowed})),
        mounted_links=tuple(sorted(mounted)),
        max_attitude_change=_attitude_limit(s.base),
    )


def _attitude_limit(base: FixedBase | FreeFloatingBase) -> float | None:
    """A free-floating base's attitude limit [rad], None without one."""
    if isinstance(base, FreeFloatingBase) and base.max_attitude_change_deg is not None:
        return math.radians(base.max_attitude_change_deg)
    return None


def target_rotation(orientation: Orientation | None) -> FloatArray | None:
    """The rotation (3, 3) of a goal's orientation: R = Rz(yaw)·Ry(pitch)·Rx(roll) of `rpy` [deg], or the
    matrix of the (normalised) quaternion [w, x, y, z]; None without one."""
    if orientation is None:
        return None
    if orientation.rpy is not None:
        return rpy_matrix(np.radians(orientation.rpy))
    quaternion = np.asarray(orientation.quaternion, dtype=np.float64)
    w, x, y, z = quaternion / np.linalg.norm(quaternion)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _with_base_link(body: Shapes, capsules: FloatArray, arm: Arm | UrdfArmSpec) -> Shapes:
    """The body with the URDF base link's capsules (base frame) after its own capsules, labelled
    "<base link> collision k"."""
    ns, nc = body.spheres.shape[0], body.capsules.shape[0]
    base = arm.base_link if isinstance(arm, UrdfArmSpec) else "base"
    labels = (
        *body.labels[: ns + nc],
        *(f"{base} collision {k + 1}" for k in range(capsules.shape[0])),
        *body.labels[ns + nc :],
    )
    return Shapes(body.spheres, np.vstack([body.capsules, capsules]), body.boxes, labels)


def file_order(shapes: Sequence[Sphere | Box | Capsule]) -> list[int]:
    """Each core shape index's place in the file's list (`shapes_of` groups the shapes by kind, in the
    order of `core.shapes.KINDS`)."""
    return [k for kind in KINDS for k, shape in enumerate(shapes) if shape.shape == kind.name]


def shapes_of(shapes: Sequence[Sphere | Box | Capsule], label: str) -> Shapes:
    """Core `Shapes` of a list of scenario shapes, each labelled "`label` N" by its place in the file."""
    order = file_order(shapes)
    rows = {kind.name: [shapes[k].row() for k in order if shapes[k].shape == kind.name] for kind in KINDS}
    arrays = {
        kind.plural: np.array(rows[kind.name], dtype=np.float64).reshape(-1, kind.columns) for kind in KINDS
    }
    return Shapes(**arrays, labels=tuple(f"{label} {k + 1}" for k in order))


def _mass_properties(base: FreeFloatingBase, arm: ResolvedArm) -> MassProperties:
    """Core `MassProperties` of a free-floating base (validated: positive masses, SPD inertias; a URDF's
    inertials when `base.links` is absent)."""
    sc = base.spacecraft
    chain = arm.chain
    if base.links is None:
        u = arm.urdf
        if u is None or u.link_masses is None or u.link_coms is None or u.link_inertias is None:
            raise InvalidInputError("base.links: missing required field (the arm has no URDF inertials)")
        return MassProperties(
            sc.mass, np.array(sc.com), np.array(sc.inertia), u.link_masses, u.link_coms, u.link_inertias
        )
    if isinstance(base.links, SlenderLinks):
        return slender_link_mass_properties(
            next_origin_segments(chain.origins),
            base_mass=sc.mass,
            base_com=np.array(sc.com),
            base_inertia=np.array(sc.inertia),
            linear_density=base.links.linear_density,
            radius=base.links.radius,
        )
    coms = np.array([b.com for b in base.links], dtype=np.float64)
    inertias = np.array([b.inertia for b in base.links], dtype=np.float64)
    if arm.urdf is not None:  # given in the URDF's link frames: into the chain's turned frames
        A = arm.urdf.turns
        coms = np.einsum("kba,kb->ka", A, coms)
        inertias = np.einsum("kba,kbc,kcd->kad", A, inertias, A)
    return MassProperties(
        sc.mass,
        np.array(sc.com),
        np.array(sc.inertia),
        np.array([b.mass for b in base.links]),
        coms,
        inertias,
    )
