"""Compile (or load from numba's on-disk cache) every kernel before the first timed call."""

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
from spacearm_cli.core.planning.rrt import plan_rrt
from spacearm_cli.core.types import Chain, Problem, RRTOptions

PARTS = ("rrt", "ik", "floating", "joint")


def warm_up(parts: Collection[str] = PARTS) -> float:
    """Call each kernel of `parts` once with the argument types real calls use; returns the seconds.

    The first run on a machine compiles (seconds); later runs load numba's cache (tens of milliseconds
    per kernel, so a command warms only what it uses). Parts: "rrt" (kinematics, collision, the paper's
    planner), "ik" (the five IK solvers of bench-ik), "floating" (the base's integration),
    "joint" (goal configurations, RRT-Connect, RRT*, shortcutting). Arrays of a `Chain` are read-only,
    which numba treats as a type of its own, so the warm-up goes through a `Chain` too.
    """
    unknown = set(parts) - set(PARTS)
    if unknown:
        raise ValueError(f"unknown warm-up parts {sorted(unknown)}; choose from {PARTS}")
    t0 = time.perf_counter()
    chain = Chain.unlimited([[0.0, 0.0, 0.1, 0.0], [0.1, 0.0, 0.0, 0.0]], [0.1, 0.0, 0.0, 0.0])
    q = np.zeros(2)
    obstacles = np.array([[1.0, 1.0, 1.0, 0.1]])
    arm = chain.arrays
    kinematics.joint_positions(arm, q)
    kinematics.joint_positions_batch(arm, np.zeros((2, 2)))
    kinematics.fk_frames(arm, q)
    kinematics.position_jacobian(arm, q)
    collision.configuration_clearance(chain, obstacles, q)
    collision.check_edge(chain, obstacles, q, q + 0.1)
    problem = Problem(chain, q, np.array([0.1, 0.1, 0.1]), 0.01, obstacles)
    options = RRTOptions(0.05, 0.5, 20, (-0.3, -0.3, -0.3), (0.3, 0.3, 0.3))
    plan_rrt(problem, options, np.random.default_rng(0))
    placed_joint_positions(arm, np.zeros((1, 2)), IDENTITY_POSE[None, :])
    if "ik" in parts:
        for code in range(len(SOLVERS)):  # every IK solver, as bench-ik calls them
            solve_many(code, arm, q, np.array([[0.1, 0.1, 0.0]]), 3, 1e-4)
    if "floating" in parts:
        mass = slender_link_mass_properties(
            chain.dh, chain.ee, base_mass=100.0, base_com=np.zeros(3), base_inertia=np.eye(3)
        )
        integrate_edge(chain, mass, q, q + 0.1, np.array([1.0, 0.0, 0.0, 0.0]), np.zeros(3), 2)
        # The planner with a free-floating base, with and without the reaction null space.
        floating = dataclasses.replace(problem, mass=mass)
        plan_rrt(floating, options, np.random.default_rng(0))
        plan_rrt(floating, dataclasses.replace(options, reaction_null_space=True), np.random.default_rng(0))
    if "joint" in parts:  # the joint-space planners (goal configurations included) and shortcutting
        for algorithm in ("rrt", "rrt-connect", "rrt-star"):
            plan(
                problem,
                dataclasses.replace(options, algorithm=algorithm, shortcut=True),
                np.random.default_rng(0),
            )
    return time.perf_counter() - t0
