"""The checks of a scenario that need more than one field, or the core model: counts, the planner's keys
and problem, joint limits, collisions at the start, the target's reach."""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.collision import configuration_contact
from spacearm_cli.core.errors import OptionError, UnsupportedProblemError
from spacearm_cli.core.planning.registry import PLANNERS, planner_spec
from spacearm_cli.core.types import Problem
from spacearm_cli.core.verify.distances import segment_box_distance_np, segment_segment_distance_np
from spacearm_cli.core.verify.geometry import IDENTITY_POSE, body_obstacle_matrix_np
from spacearm_cli.core.world import Shapes
from spacearm_cli.scenario.located import LoadedScenario, fail
from spacearm_cli.scenario.planner_block import COMMON_OPTIONS, OWN_OPTIONS, section_field
from spacearm_cli.scenario.problem import (
    file_order,
    link_index,
    planner_options,
    resolve_arm,
    start_angles,
    to_problem,
)
from spacearm_cli.scenario.schema import Arm, FreeFloatingBase
from spacearm_cli.scenario.urdf_file import UrdfError

# Every planner's own option names, and the planner sections' field names by planner.
_ALL_OWN = {name for names in OWN_OPTIONS.values() for name in names}
_SECTIONS = {section_field(name): name for name in PLANNERS}


MAX_REACH_M = 1e4  # a reach past 10 km is a unit mistake (millimetres?) or hostile, not an arm


def check_semantics(loaded: LoadedScenario) -> None:
    """Checks that need more than one field: counts, the planner's keys and problem, limits, collisions,
    reach."""
    s = loaded.scenario

    def check(ok: bool, loc: tuple[str | int, ...], message: str) -> None:
        if not ok:
            raise fail(loaded, loc, message)

    if isinstance(s.arm, Arm) and isinstance(s.arm.link_radius, list):
        n = len(s.arm.joints)
        check(
            len(s.arm.link_radius) == n,
            ("arm", "link_radius"),
            f"expected {n} radii (one per link), got {len(s.arm.link_radius)}",
        )
    try:
        arm = resolve_arm(s.arm, loaded.directory)
    except UrdfError as exc:
        raise fail(loaded, ("arm", exc.field), str(exc)) from None
    chain = arm.chain
    n = chain.n_joints
    size = max(chain.reach, float(np.max(np.abs(chain.arrays.trans))))  # no overflow in a norm
    check(
        bool(np.isfinite(size)) and size <= MAX_REACH_M,
        ("arm",),
        f"the arm's reach is {size:.4g} m, beyond the {MAX_REACH_M:g} m of any manipulator "
        "(lengths are in metres)",
    )
    if isinstance(s.base, FreeFloatingBase):
        if isinstance(s.base.links, list):
            check(
                len(s.base.links) == n,
                ("base", "links"),
                f"expected {n} link bodies (one per joint), got {len(s.base.links)}",
            )
        elif s.base.links is None:
            check(arm.urdf is not None, ("base", "links"), "missing required field")
            no_inertials = arm.urdf is not None and arm.urdf.link_masses is None
            check(
                not no_inertials,
                ("base", "links"),
                "the URDF's moving links do not all have an <inertial>: give base.links (a list, or "
                "{model: slender})",
            )

    def link_ref(ref: int | str, loc: tuple[str | int, ...]) -> int:
        k = link_index(chain, ref)
        if isinstance(ref, int):
            check(k >= 0, loc, f"no link {ref}: the arm has {n} links")
        else:
            check(k >= 0, loc, f"no link {ref!r}: the arm's links are {', '.join(chain.link_names)}")
        return k

    for k, pair in enumerate(s.arm.allowed_collisions):
        i, j = (link_ref(link, ("arm", "allowed_collisions", k, m)) for m, link in enumerate(pair))
        check(i != j, ("arm", "allowed_collisions", k), f"a link pair names link {pair[0]} twice")
    for k, link in enumerate(s.base.mounted_links):
        link_ref(link, ("base", "mounted_links", k))
    if isinstance(s.start.joints, dict):
        unknown = [name for name in s.start.joints if name not in chain.joint_names]
        missing = [name for name in chain.joint_names if name not in s.start.joints]
        check(
            not unknown and not missing,
            ("start", "joints"),
            (f"unknown joints {', '.join(unknown)}; " if unknown else "")
            + (f"missing joints {', '.join(missing)}; " if missing else "")
            + f"the arm's joints are {', '.join(chain.joint_names)}",
        )
    else:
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
    q_start = start_angles(chain, s.start.joints)
    for i, (q, (lo, hi)) in enumerate(zip(q_start, chain.limits, strict=True)):
        if not lo <= q <= hi:
            where: tuple[str | int, ...] = (
                "start",
                "joints",
                chain.joint_names[i] if isinstance(s.start.joints, dict) else i,
            )
            name = chain.joint_names[i]
            label = f"joint {i + 1}" + (f" ({name})" if name != f"joint {i + 1}" else "")
            raise fail(
                loaded,
                where,
                f"{label} starts at {np.degrees(q):g} deg, outside its limits "
                f"[{np.degrees(lo):g}, {np.degrees(hi):g}] deg",
            )
    problem = to_problem(s, arm=arm)
    try:
        options = planner_options(s)
        planner_spec(s.planner.algorithm).validate(problem, options)
    except (OptionError, UnsupportedProblemError) as exc:
        message = str(exc).removeprefix(f"{exc.planner}: {exc.option}: ")
        raise fail(loaded, ("planner", exc.option), message) from None
    contact = configuration_contact(problem, problem.q_start)
    c, link = contact.clearance, chain.link_names[contact.link] if contact.link >= 0 else ""
    if contact.what == "link":
        check(
            c > 0.0,
            ("start", "joints"),
            f"start configuration collides with itself: {link} and {contact.label} overlap by {-c:.4f} m"
            " (allow the pair in arm.allowed_collisions, or set arm.self_collision: false)",
        )
    elif contact.what == "body":
        check(
            c > 0.0,
            ("start", "joints"),
            f"start configuration touches the spacecraft's body: {link} with {contact.label}, "
            f"penetration {-c:.4f} m (a link attached to the body belongs in base.mounted_links)",
        )
    else:
        check(
            c > 0.0,
            ("start", "joints"),
            f"start configuration collides: {link} with {contact.label}, penetration {-c:.4f} m",
        )
    margin = options.clearance_margin
    check(
        c > margin,
        ("start", "joints"),
        f"start configuration is {c:.2e} m from {contact.label} ({link}), within "
        f"planner.clearance_margin = {margin:g} m, so no motion from it could be certified",
    )
    if len(problem.body) and len(problem.obstacles):
        _check_body_clear(loaded, problem, margin)
    for shapes, whose in ((problem.obstacles, ""), (problem.body, "the spacecraft's ")):
        inside = [(label, depth) for label, depth in _depths(shapes, problem.target) if depth >= 0.0]
        check(
            not inside,
            ("goal", "position"),
            f"target lies inside {whose}{inside[0][0]} ({inside[0][1]:.3f} m deep)" if inside else "",
        )
    dist = float(np.linalg.norm(problem.target - chain.joint_positions(problem.q_start)[0]))
    check(
        dist <= chain.reach,
        ("goal", "position"),
        f"target out of reach: {dist:.3f} m from joint 1, but the links add up to only {chain.reach:.3f} m",
    )


def _check_body_clear(loaded: LoadedScenario, problem: Problem, margin: float) -> None:
    """The spacecraft's body, at its start pose, clears every obstacle by more than the margin (else no
    motion could be certified: the body moves with a free-floating base, and stays put on a fixed one)."""
    matrix = body_obstacle_matrix_np(problem, IDENTITY_POSE[None, :4], IDENTITY_POSE[None, 4:])[0]
    b, o = np.unravel_index(int(np.argmin(matrix)), matrix.shape)
    c = float(matrix[b, o])
    body, obstacle = problem.body.labels[b], problem.obstacles.labels[o]
    where = ("obstacles", file_order(loaded.scenario.obstacles)[int(o)])
    if c <= 0.0:
        depth = f"overlaps the spacecraft's {body} at the start by {-c:.4f} m" if c < 0.0 else "touches"
        raise fail(
            loaded,
            where,
            f"{obstacle} {depth}" + ("" if c < 0.0 else f" the spacecraft's {body} at the start"),
        )
    if c <= margin:
        raise fail(
            loaded,
            where,
            f"{obstacle} is {c:.2e} m from the spacecraft's {body} at the start, within "
            f"planner.clearance_margin = {margin:g} m, so no motion of the base could be certified",
        )


def _depths(shapes: Shapes, x: np.ndarray) -> list[tuple[str, float]]:
    """Each shape's label and how deep the point x (3,) [m] lies inside it (negative: outside) [m]."""
    core = np.concatenate(
        [
            np.linalg.norm(shapes.spheres[:, :3] - x, axis=1),
            segment_segment_distance_np(x, x, shapes.capsules[:, :3], shapes.capsules[:, 3:6]),
            segment_box_distance_np(x, x, shapes.boxes),
        ]
    )
    radii = np.concatenate([shapes.spheres[:, 3], shapes.capsules[:, 6], shapes.boxes[:, 15]])
    return [(label, float(r - d)) for label, d, r in zip(shapes.labels, core, radii, strict=True)]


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
