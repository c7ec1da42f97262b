"""The verifier's certificate of a free-floating edge: every evaluated parameter takes its base pose from
the integration (not from an interpolation between RK4 nodes), and the speed bound is a proven one."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spacearm_cli.core.floating.base_motion import integrate_edge
from spacearm_cli.core.floating.mass import MassProperties
from spacearm_cli.core.floating.pose import IDENTITY_POSE, attitude_change, placed_joint_positions
from spacearm_cli.core.planning.rrt.kernel import RRTOptions, plan_rrt
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.verify.geometry import (
    certify_columns_np,
    certify_floating_edge_np,
    clearance_parts_np,
    floating_poses_np,
    frames_np,
    link_reaches_np,
    place_np,
    points_np,
    segments_np,
    world_clearance_np,
)
from spacearm_cli.core.verify.momentum import base_twists_np, integrate_edge_np, point_speed_bounds_np
from spacearm_cli.core.verify.path import verify_path
from tests.core.test_floating_base import heavier, mass_properties
from tests.reference import (
    PAPER_MASS,
    PAPER_Q_START,
    PAPER_TARGET,
    edges,
    links_of,
    paper_chain,
    paper_floating_problem,
)


def point_velocities(chain: Chain, mass: MassProperties, q0: np.ndarray, q1: np.ndarray, s: np.ndarray):
    """Velocities per unit s of the joint origins and the end-effector at parameters s (K,): in Σ_I (up
    to the base's rotation, which keeps lengths) and relative to the base, both (K, N+1, 3), from the
    base twist of the verifier's momentum model and ``ȯ_k = Σ_{j<k} Δq_j z_j × (o_k − o_j)``."""
    dq = q1 - q0
    F = frames_np(chain, q0 + s[:, None] * dq)
    twist = base_twists_np(mass, F, dq)
    o, z = F[:, :, :3, 3], F[:, :-1, :3, 2]
    n = dq.shape[0]
    relative = np.zeros(o.shape)
    for k in range(1, n + 1):
        relative[:, k] = np.sum(dq[None, :k, None] * np.cross(z[:, :k], o[:, k : k + 1] - o[:, :k]), axis=1)
    inertial = twist[:, None, :3] + np.cross(twist[:, None, 3:], o) + relative
    return inertial, relative


def check_speed_bounds(chain: Chain, mass: MassProperties, q0: np.ndarray, q1: np.ndarray) -> float:
    """Dense-sampled speeds never exceed `point_speed_bounds_np`; returns bound / dense maximum."""
    inertial, relative = point_velocities(chain, mass, q0, q1, np.linspace(0.0, 1.0, 257))
    bound, per_link = point_speed_bounds_np(chain, link_reaches_np(chain), mass, q1 - q0)
    fastest = float(np.linalg.norm(inertial, axis=2).max())
    # Rounding only: link lengths are differences of cumulative chain lengths (~1e-16 of the arm's).
    assert fastest <= bound * (1 + 1e-9) + 1e-12
    rel = np.linalg.norm(relative, axis=2).max(axis=0)  # (N+1,) per point; link i has points i and i+1
    assert np.all(np.maximum(rel[:-1], rel[1:]) <= per_link * (1 + 1e-9) + 1e-12)
    return bound / max(fastest, 1e-300)


def test_point_velocities_are_the_derivative_of_the_planners_integration() -> None:
    """The velocities the bound is checked against, against finite differences of the positions placed by
    the planner's own (compiled) integration: a 1 kg spacecraft under the paper's 56 kg arm."""
    chain = paper_chain()
    light = heavier(PAPER_MASS, 0.001)
    q0, q1 = PAPER_Q_START, PAPER_Q_START + np.array([0.6, -0.5, 0.4, 0.7, -0.3, 0.5, 0.2])
    steps = 2048
    quats, pos = integrate_edge(chain, light, q0, q1, IDENTITY_POSE[:4], np.zeros(3), steps)
    s = np.linspace(0.0, 1.0, steps + 1)
    x = place_np(points_np(chain, q0 + s[:, None] * (q1 - q0)), quats, pos)
    fd = (x[2:] - x[:-2]) * (steps / 2.0)
    inertial, _ = point_velocities(chain, light, q0, q1, s[1:-1])
    speed = np.linalg.norm(inertial, axis=2)
    np.testing.assert_allclose(np.linalg.norm(fd, axis=2), speed, rtol=1e-5, atol=1e-9 * speed.max())


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_speed_bound_holds_on_random_edges(data: st.DataObject) -> None:
    """Random arms, spacecraft from 1 to 1000 kg beside links up to 10 kg, edges up to 1.5 rad a joint."""
    chain, q0, q1 = data.draw(edges(1, 7))
    mass = data.draw(mass_properties(chain.n_joints))
    check_speed_bounds(chain, mass, q0, q1)


@pytest.mark.parametrize("factor", [1.0, 0.06, 1e-3, 1e-5])
def test_speed_bound_holds_for_light_fast_turning_spacecraft(factor: float) -> None:
    """The paper's arm on its 1000 kg spacecraft down to a 10 g one, on edges that turn it fast."""
    chain = paper_chain()
    mass = heavier(PAPER_MASS, factor)
    rng = np.random.default_rng(7)
    ratios = []
    for _ in range(10):
        q0 = PAPER_Q_START + rng.normal(0.0, 0.7, 7)
        ratios.append(check_speed_bounds(chain, mass, q0, q0 + rng.normal(0.0, 0.8, 7)))
    if factor == 1.0:  # the paper's spacecraft: the proven bound within 10x of the dense maximum (3.6-9.3)
        assert max(ratios) < 10.0


# The reviewer's case: a 60 kg spacecraft under the paper's 56 kg arm, turning ~24° on one edge.
REVIEW_EDGE = (PAPER_Q_START, PAPER_Q_START + np.array([0.9, 0.9, 0.0, 0.0, 0.0, 0.0, 0.0]))
DEPTH = 5e-7  # [m], how far the true motion enters the obstacle


def _grazed_obstacle(steps: int) -> tuple[Problem, float, np.ndarray, np.ndarray]:
    """An obstacle that the continuous motion (a 4096-step RK4 of the planner's, independent of the
    verifier) enters by DEPTH at the end-effector, half-way between two of the verifier's `steps` nodes,
    on the side away from where linear interpolation of the base pose puts the end-effector. Returns the
    problem, the deepest parameter s*, and the dense parameters and true placed link segments."""
    chain = paper_chain()
    light = heavier(PAPER_MASS, 0.06)
    q0, q1 = REVIEW_EDGE
    quats, pos = integrate_edge(chain, light, q0, q1, IDENTITY_POSE[:4], np.zeros(3), 4096)
    assert 22.0 < np.degrees(attitude_change(quats[-1])) < 26.0
    s = np.linspace(0.0, 1.0, 4097)
    P_b = points_np(chain, q0 + s[:, None] * (q1 - q0))
    P_true = place_np(P_b, quats, pos)
    grid_q, grid_r, _ = integrate_edge_np(
        chain, light, q0, q1, IDENTITY_POSE[:4], np.zeros(3), steps, frames_np
    )
    P_lin = place_np(P_b, *_interpolated(grid_q, grid_r, s))
    # Where the true end-effector passes the interpolated one, across its path and the last link.
    x, miss = P_true[:, -1], P_true[:, -1] - P_lin[:, -1]
    tangent = np.gradient(x, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    link = P_true[:, -2] - x
    link -= np.sum(link * tangent, axis=1, keepdims=True) * tangent
    link /= np.linalg.norm(link, axis=1, keepdims=True)
    across = miss - np.sum(miss * tangent, axis=1, keepdims=True) * tangent
    across -= np.sum(across * link, axis=1, keepdims=True) * link
    k = int(np.argmax(np.linalg.norm(across, axis=1)))
    out = across[k] / np.linalg.norm(across[k])
    radius = 0.02
    centre = x[k] + out * (radius + chain.link_radii[-1] - DEPTH)
    problem = Problem(chain, q0, PAPER_TARGET, 0.02, np.array([[*centre, radius]]), "reviewer", light)
    return problem, float(s[k]), s, place_np(links_of(P_b), quats, pos)


def _interpolated(quats: np.ndarray, pos: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The old verifier's base poses at s: linear interpolation of the grid's quaternions and positions."""
    grid = np.linspace(0.0, 1.0, quats.shape[0])
    qt = np.stack([np.interp(s, grid, quats[:, a]) for a in range(4)], axis=1)
    return qt, np.stack([np.interp(s, grid, pos[:, a]) for a in range(3)], axis=1)


@pytest.mark.parametrize("steps", [32, 128])
def test_a_penetration_between_integration_nodes_is_caught(steps: int) -> None:
    problem, s_star, s, P_true = _grazed_obstacle(steps)
    chain, mass = problem.chain, problem.mass
    assert mass is not None
    q0, q1 = REVIEW_EDGE
    truth = world_clearance_np(problem, P_true, segments_np(chain, q0 + s[:, None] * (q1 - q0)))
    assert truth.min() == pytest.approx(-DEPTH, abs=1e-9)  # the continuous motion enters the obstacle
    assert 0.0 < s_star * steps % 1.0 < 1.0  # between two nodes
    quats, pos, twist = integrate_edge_np(
        chain, mass, q0, q1, IDENTITY_POSE[:4], np.zeros(3), steps, frames_np
    )

    def interpolated(x: np.ndarray) -> np.ndarray:
        P_b = segments_np(chain, q0 + x[:, None] * (q1 - q0))
        return clearance_parts_np(problem, place_np(P_b, *_interpolated(quats, pos, x)), P_b)

    # The old method: interpolated poses stay clear everywhere, and bisection certifies the edge free,
    # even with the proven speed bound.
    assert interpolated(s)[:, 0].min() > 4 * DEPTH
    speed, _ = point_speed_bounds_np(chain, link_reaches_np(chain), mass, q1 - q0)
    assert certify_columns_np(interpolated, speed)[0]
    # The poses the verifier now evaluates are the integration's (to its error), so it is not fooled.
    qt, rb, P_b = floating_poses_np(problem, q0, q1, quats, pos, twist, s)
    np.testing.assert_allclose(place_np(P_b, qt, rb), P_true, atol=DEPTH / 100)
    free, bounds, _ = certify_floating_edge_np(problem, q0, q1, IDENTITY_POSE[:4], np.zeros(3), steps)
    assert not free and bounds[0] < 0.0


def test_deciding_columns_have_their_own_speeds_and_are_tightened_together() -> None:
    """Two deciding clearances, |s − 0.3| + 0.2 moving at 1 m per unit s and 0.5 + 40 (s − 0.7)² at 40:
    certified with their own speeds, and the clearance to everything (their least, 0.2) tightened, the
    faster column only as far as that needs; with `cap`, only towards the cap."""

    def clear(s: np.ndarray) -> np.ndarray:
        return np.column_stack([np.abs(s - 0.3) + 0.2, 0.5 + 40 * (s - 0.7) ** 2])

    free, bounds = certify_columns_np(clear, np.array([1.0, 40.0]), decide=2)
    assert free and bounds.min() <= 0.2 and bounds.min() >= 0.2 * 0.99 - 1e-12
    assert bounds[1] <= 0.5
    free, capped = certify_columns_np(clear, np.array([1.0, 40.0]), decide=2, cap=0.1)
    assert free and 0.1 * 0.99 - 1e-12 <= capped.min() <= bounds.min()


def test_a_floating_paths_reported_minimum_is_a_tight_lower_bound() -> None:
    """The verifier's least clearance of a planned free-floating path (the paper's Case 2) lies within 1 %
    below the least of a dense sampling of the continuous motion (the planner's RK4, 1024 steps an edge)."""
    problem = paper_floating_problem()
    options = RRTOptions(step=0.2, goal_bias=0.01, max_iterations=20000, connect_radius=0.3)
    result = plan_rrt(problem, options, np.random.default_rng(0))
    Q, B = result.tree_q[result.path], result.tree_base[result.path]
    verification = verify_path(problem, Q, placed_joint_positions(problem.chain.arrays, Q, B), B)
    assert verification.passed, verification.failures
    chain, dense = problem.chain, np.inf
    s = np.linspace(0.0, 1.0, 1025)
    for k in range(len(Q) - 1):
        quats, pos = integrate_edge(chain, PAPER_MASS, Q[k], Q[k + 1], B[k, :4], B[k, 4:], 1024)
        P_b = segments_np(chain, Q[k] + s[:, None] * (Q[k + 1] - Q[k]))
        dense = min(dense, float(world_clearance_np(problem, place_np(P_b, quats, pos), P_b).min()))
    assert 0.99 * dense - 1e-4 <= verification.min_clearance <= dense
