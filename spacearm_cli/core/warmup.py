"""Compile (or load from numba's on-disk cache) the kernels a command uses, before its first timed call."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Collection

import numpy as np

from spacearm_cli.core import collision, kinematics
from spacearm_cli.core.floating.mass import slender_link_mass_properties
from spacearm_cli.core.floating.momentum import integrate_edge
from spacearm_cli.core.floating.pose import IDENTITY_POSE, placed_joint_positions
from spacearm_cli.core.ik.solve import SOLVERS, solve_many
from spacearm_cli.core.planning.plan import plan
from spacearm_cli.core.planning.registry import PLANNERS, planner_spec
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.verify import compiled as verify_compiled
from spacearm_cli.core.verify import distances as verify_distances
from spacearm_cli.core.world import Shapes, box_row


def warm_up(planners: Collection[str] = tuple(PLANNERS), floating: bool = True, ik: bool = True) -> float:
    """Call each kernel once with the argument types real calls use; returns the seconds it took.

    Always: kinematics, collision and the base placement. Then each of `planners` (names in the
    registry) on a tiny problem, with shortcutting; with `floating` the free-floating base's integration
    and the planners that take one on a free-floating base; with `ik` the five IK solvers as `bench-ik`
    calls them. The first run on a machine compiles (seconds per kernel); later runs load numba's cache
    (tens of milliseconds per kernel), so a command warms only what it uses. Arrays of a `Chain` are
    read-only, which numba treats as a type of its own, so the warm-up goes through a `Chain` too.
    """
    specs = [planner_spec(name) for name in planners]
    t0 = time.perf_counter()
    chain = Chain.unlimited([[0.0, 0.0, 0.1, 0.0], [0.1, 0.0, 0.0, 0.0]], [0.1, 0.0, 0.0, 0.0])
    arm = chain.arrays
    q = np.zeros(2)
    obstacles = Shapes(
        spheres=np.array([[1.0, 1.0, 1.0, 0.1]]),
        capsules=np.array([[1.0, -1.0, 1.0, 1.0, -1.0, 1.5, 0.1]]),
        boxes=box_row([-1.0, 1.0, 1.0], [0.1, 0.2, 0.3])[None, :],
    )
    body = Shapes(boxes=box_row([0.0, 0.0, -0.5], [0.4, 0.4, 0.4])[None, :])
    kinematics.joint_positions(arm, q)
    kinematics.joint_positions_batch(arm, np.zeros((2, 2)))
    kinematics.fk_frames(arm, q)
    kinematics.position_jacobian(arm, q)
    placed_joint_positions(arm, np.zeros((1, 2)), IDENTITY_POSE[None, :])
    problem = Problem(chain, q, np.array([0.1, 0.1, 0.1]), 0.01, obstacles, body=body)
    collision.configuration_contact(problem, q)
    collision.check_edge(problem, q, q + 0.1)
    x = np.zeros((1, 3))  # the verifier's own compiled distances (gufuncs) and certificates
    verify_distances.point_segment_distance(x, x, x + 1.0)
    verify_distances.segment_segment_distance(x, x + 1.0, x, x - 1.0)
    verify_distances.segment_box_distance(x, x + 1.0, obstacles.boxes)
    three = Chain.unlimited(
        [[0.0, 0.0, 0.1, 0.0], [0.1, 0.0, 0.0, 0.0], [0.1, 0.0, 0.0, 0.0]], [0.1, 0.0, 0.0, 0.0]
    )
    checked = Problem(three, np.zeros(3), np.array([0.1, 0.1, 0.1]), 0.01, obstacles, body=body)  # with pairs
    path = np.array([np.zeros(3), np.full(3, 0.1)])
    verify_compiled.certify_fixed_edges(checked, path)
    verify_compiled.certify_edge_parts(checked, path[0], path[1], np.array([1e-4, np.inf]))
    verify_compiled.certify_pairs(checked, path[0], path[1])
    for spec in specs:
        plan(problem, spec.options.build({"max_iterations": 20, "shortcut": True}), np.random.default_rng(0))
    if floating:
        mass = slender_link_mass_properties(
            chain.segments, base_mass=100.0, base_com=np.zeros(3), base_inertia=np.eye(3)
        )
        integrate_edge(chain, mass, q, q + 0.1, np.array([1.0, 0.0, 0.0, 0.0]), np.zeros(3), 2)
        moving = dataclasses.replace(problem, mass=mass)
        floating_three = dataclasses.replace(
            checked,
            mass=slender_link_mass_properties(
                three.segments, base_mass=100.0, base_com=np.zeros(3), base_inertia=np.eye(3)
            ),
        )
        verify_compiled.certify_floating_edges(floating_three, path, 2, 8, np.inf)
        for spec in specs:
            if spec.free_floating:
                options = spec.options.build({"max_iterations": 20, "shortcut": True})
                plan(moving, options, np.random.default_rng(0))
    if ik:
        for code in range(len(SOLVERS)):  # every IK solver, as bench-ik calls them
            solve_many(code, arm, q, np.array([[0.1, 0.1, 0.0]]), 3, 1e-4)
    return time.perf_counter() - t0
