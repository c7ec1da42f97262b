"""The spacecraft's own motion on a free-floating base, in the planner's edge check and in the verifier:
its body against the inertial obstacles and its attitude limit, on the oracle's hand-made case (a 3-joint
arm whose swing turns a light spacecraft so that its body box sweeps through a sphere 3 cm away; on a
heavy spacecraft the same path keeps the 3 cm; `tests.test_oracle_floating`)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from spacearm_cli.core.floating.base_motion import integrate_edge
from spacearm_cli.core.floating.momentum import base_edge_into, edge_motion
from spacearm_cli.core.floating.pose import (
    IDENTITY_POSE,
    edge_scene_of,
    placed_joint_positions,
    scene_in_base_into,
)
from spacearm_cli.core.floating.spacecraft import attitude_within, body_clear
from spacearm_cli.core.types import Problem
from spacearm_cli.core.verify.path import Verification, verify_path
from tests.oracle_floating import check_floating_path, integrate_path
from tests.test_oracle_floating import SWING, _swinging_arm


def planned_poses(problem: Problem, Q: np.ndarray) -> np.ndarray:
    """The base poses (P, 7) at the nodes of Q as the planner integrates them (`problem.rk4_steps`)."""
    assert problem.mass is not None
    poses = [IDENTITY_POSE]
    for k in range(Q.shape[0] - 1):
        start = poses[-1]
        quats, pos = integrate_edge(
            problem.chain, problem.mass, Q[k], Q[k + 1], start[:4], start[4:], problem.rk4_steps
        )
        poses.append(np.concatenate([quats[-1], pos[-1]]))
    return np.array(poses)


def planner_accepts(problem: Problem, Q: np.ndarray) -> list[tuple[bool, bool]]:
    """Per edge of Q: (the planner's body check passes, its attitude check passes)."""
    base = problem.base_arrays()
    scene = problem.scene_arrays(1e-4, 1000)
    grown, work = edge_scene_of(scene), edge_scene_of(scene)
    motion = edge_motion(base.rk4_steps)
    poses = planned_poses(problem, Q)
    out = []
    for k in range(Q.shape[0] - 1):
        base_edge_into(problem.chain.arrays, base, Q[k], Q[k + 1], poses[k], motion)
        scene_in_base_into(scene, motion, base.com, grown)
        out.append((bool(body_clear(scene, grown, base, motion, work)), bool(attitude_within(base, motion))))
    return out


def verified(problem: Problem, Q: np.ndarray) -> Verification:
    """`verify_path` of Q with the planner's poses, the target put where the path ends."""
    poses = planned_poses(problem, Q)
    points = placed_joint_positions(problem.chain.arrays, Q, poses)
    problem = dataclasses.replace(problem, target=points[-1, -1])
    return verify_path(problem, Q, points, poses, problem.rk4_steps)


def test_the_body_sweeping_into_an_obstacle_is_caught_by_both() -> None:
    light = _swinging_arm(5.0)
    assert check_floating_path(light, SWING, integrate_path(light, SWING)).collides  # the oracle's verdict
    assert not all(body for body, _ in planner_accepts(light, SWING))
    verification = verified(light, SWING)
    assert not verification.passed
    assert any("collides" in f for f in verification.failures), verification.failures
    assert verification.closest_body_obstacle == (0, 0)
    assert verification.min_body_clearance is not None and verification.min_body_clearance < 0.0


def test_a_heavy_spacecraft_keeps_its_body_clear() -> None:
    """Both accept; the verifier's least body clearance is a lower bound of the oracle's dense one, and
    within 1 % of it."""
    heavy = _swinging_arm(1e6)
    assert all(body for body, _ in planner_accepts(heavy, SWING))
    verification = verified(heavy, SWING)
    assert verification.passed, verification.failures
    dense = check_floating_path(heavy, SWING, integrate_path(heavy, SWING)).body_obstacles.clearance
    assert verification.min_body_clearance is not None
    assert dense * 0.99 - 1e-4 <= verification.min_body_clearance <= dense + 1e-9
    assert verification.closest_body_obstacle == (0, 0)


@pytest.mark.parametrize("mass", [200.0, 1000.0])
def test_the_attitude_limit_in_the_planner_and_the_verifier(mass: float) -> None:
    """Below the path's largest rotation (the oracle's, densely sampled) both refuse it; with room above
    it (the bounds' slack) both accept it; the verifier reports the largest rotation at its nodes."""
    problem = _swinging_arm(mass)
    moved = [SWING[0], SWING[0] + 0.25 * (SWING[1] - SWING[0])]  # one short edge: a rotation of a few deg
    Q = np.array(moved)
    top = check_floating_path(problem, Q, integrate_path(problem, Q)).max_attitude_change_rad
    assert top > np.radians(0.5)
    for limit, expected in ((0.98 * top, False), (min(3.0, 1.5 * top), True)):
        limited = dataclasses.replace(
            problem, obstacles=problem.obstacles.__class__(), max_attitude_change=limit
        )
        assert planner_accepts(limited, Q)[0][1] is expected
        verification = verified(limited, Q)
        assert verification.passed is expected, verification.failures
        assert verification.max_attitude_change == pytest.approx(top, rel=1e-3)
