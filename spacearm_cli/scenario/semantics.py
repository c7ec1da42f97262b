"""The checks of a scenario that need more than one field, or the core model: counts, the planner's keys
and problem, joint limits, collisions at the start, the target's reach."""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.collision import configuration_contact
from spacearm_cli.core.errors import OptionError, UnsupportedProblemError
from spacearm_cli.core.planning.registry import PLANNERS, planner_spec
from spacearm_cli.core.verify.distances import segment_box_distance_np, segment_segment_distance_np
from spacearm_cli.core.world import Shapes
from spacearm_cli.scenario.located import LoadedScenario, fail
from spacearm_cli.scenario.problem import planner_options, to_problem
from spacearm_cli.scenario.schema import COMMON_OPTIONS, OWN_OPTIONS, FreeFloatingBase, section_field

# Every planner's own option names, and the planner sections' field names by planner.
_ALL_OWN = {name for names in OWN_OPTIONS.values() for name in names}
_SECTIONS = {section_field(name): name for name in PLANNERS}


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
    for k, pair in enumerate(s.arm.allowed_collisions):
        for m, link in enumerate(pair):
            check(link <= n, ("arm", "allowed_collisions", k, m), f"no link {link}: the arm has {n} links")
        check(pair[0] != pair[1], ("arm", "allowed_collisions", k), f"a link pair names link {pair[0]} twice")
    for k, link in enumerate(s.base.mounted_links):
        check(link <= n, ("base", "mounted_links", k), f"no link {link}: the arm has {n} links")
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
    contact = configuration_contact(problem, problem.q_start)
    c, link = contact.clearance, contact.link + 1
    if contact.what == "link":
        check(
            c > 0.0,
            ("start", "joints"),
            f"start configuration collides with itself: link {link} and {contact.label} overlap by {-c:.4f} m"
            " (allow the pair in arm.allowed_collisions, or set arm.self_collision: false)",
        )
    elif contact.what == "body":
        check(
            c > 0.0,
            ("start", "joints"),
            f"start configuration touches the spacecraft's body: link {link} with {contact.label}, "
            f"penetration {-c:.4f} m (a link attached to the body belongs in base.mounted_links)",
        )
    else:
        check(
            c > 0.0,
            ("start", "joints"),
            f"start configuration collides: link {link} with {contact.label}, penetration {-c:.4f} m",
        )
    margin = options.clearance_margin
    check(
        c > margin,
        ("start", "joints"),
        f"start configuration is {c:.2e} m from {contact.label} (link {link}), within "
        f"planner.clearance_margin = {margin:g} m, so no motion from it could be certified",
    )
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
