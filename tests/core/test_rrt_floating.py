"""The RRT with a free-floating base: stored base poses, zero momentum along the path, the heavy-base
limit, collisions caused by the base's motion, and the reaction null space."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spacearm_cli.core.edges import EdgeStatus, check_edge
from spacearm_cli.core.floating.base_motion import integrate_edge
from spacearm_cli.core.floating.bounds import base_arrays
from spacearm_cli.core.floating.mass import MassProperties
from spacearm_cli.core.floating.momentum import base_edge_into, edge_motion
from spacearm_cli.core.floating.pose import (
    IDENTITY_POSE,
    attitude_change,
    edge_scene_of,
    place_points_into,
    placed_joint_positions,
    scene_in_base_into,
)
from spacearm_cli.core.floating.rns import reaction_null_space_step_into
from spacearm_cli.core.kinematics import joint_positions, joint_positions_batch
from spacearm_cli.core.planning.rrt.kernel import RRTOptions, plan_rrt
from spacearm_cli.core.records import BaseArrays, EdgeMotion
from spacearm_cli.core.types import Chain, Problem, Status
from spacearm_cli.core.verify.geometry import certify_floating_edge_np
from spacearm_cli.core.verify.path import verify_path
from spacearm_cli.core.world import Shapes
from tests.core.test_floating_base import check_edge_conserves_momentum, heavier, mass_properties
from tests.floating_reference import generalized_jacobian, system_com
from tests.reference import (
    PAPER_MASS,
    PAPER_Q_START,
    PAPER_TARGET,
    chains,
    configurations,
    paper_chain,
    paper_floating_problem,
    problem_of,
)


def options_for(problem: Problem, **kw) -> RRTOptions:
    """The paper's settings: u = 0.2 m, sampling in the default box, a 0.3 m goal-connection radius."""
    return RRTOptions(step=0.2, goal_bias=0.01, max_iterations=20000, connect_radius=0.3, **kw)


def path_arrays(problem: Problem, result):
    Q = result.tree_q[result.path]
    B = result.tree_base[result.path]
    return Q, B, placed_joint_positions(problem.chain.arrays, Q, B)


@pytest.mark.parametrize("rns", [False, True])
@pytest.mark.parametrize("seed", [0, *(pytest.param(s, marks=pytest.mark.slow) for s in (1, 2))])
def test_floating_path_invariants(seed: int, rns: bool) -> None:
    problem = paper_floating_problem()
    result = plan_rrt(problem, options_for(problem, reaction_null_space=rns), np.random.default_rng(seed))
    assert result.status is Status.EXACT_SOLUTION
    Q, B, P = path_arrays(problem, result)
    np.testing.assert_array_equal(B[0], IDENTITY_POSE)
    np.testing.assert_allclose(np.linalg.norm(result.tree_base[:, :4], axis=1), 1.0, atol=1e-14)
    # Every node's end-effector is FK of its configuration placed by its stored base pose (in Σ_I) ...
    P_all = placed_joint_positions(problem.chain.arrays, result.tree_q, result.tree_base)
    np.testing.assert_allclose(P_all[:, -1], result.tree_ee, atol=1e-12)
    # ... its base pose is its parent's integrated along the edge (the motion is path-dependent) ...
    for k in range(1, len(Q)):
        quats, pos = integrate_edge(
            problem.chain, problem.mass, Q[k - 1], Q[k], B[k - 1, :4], B[k - 1, 4:], 8
        )
        np.testing.assert_allclose(np.concatenate([quats[-1], pos[-1]]), B[k], atol=1e-12)
    # ... and the independent verifier (numpy FK, its own RK4, obstacles fixed in Σ_I) passes the path.
    verification = verify_path(problem, Q, P, B)
    assert verification.passed, verification.failures
    assert len(verification.checks) == 6
    assert np.linalg.norm(P[-1, -1] - PAPER_TARGET) <= 0.02
    assert attitude_change(B[-1, :4]) > 0.0  # the spacecraft did turn


def test_zero_momentum_and_fixed_com_along_a_planned_path() -> None:
    """Momentum from finite differences of every body's motion, edge by edge from the stored poses."""
    problem = paper_floating_problem()
    result = plan_rrt(problem, options_for(problem), np.random.default_rng(0))
    Q, B, _ = path_arrays(problem, result)
    c0 = system_com(problem.chain, PAPER_MASS, Q[0], B[0, :4], B[0, 4:])
    for k in range(0, len(Q) - 1, 4):
        check_edge_conserves_momentum(paper_chain(), PAPER_MASS, Q[k], Q[k + 1], B[k, :4], B[k, 4:], 64, 1e-8)
    for k in range(len(Q)):  # the system's centre of mass never moves (to the 8-step RK4's ~1e-11 per edge)
        c = system_com(problem.chain, PAPER_MASS, Q[k], B[k, :4], B[k, 4:])
        assert np.linalg.norm(c - c0) < 1e-10


def test_same_seed_same_tree() -> None:
    problem = paper_floating_problem()
    a = plan_rrt(problem, options_for(problem), np.random.default_rng(4))
    b = plan_rrt(problem, options_for(problem), np.random.default_rng(4))
    assert a.tree_base.tobytes() == b.tree_base.tobytes() and a.tree_q.tobytes() == b.tree_q.tobytes()


def test_heavy_spacecraft_plans_like_a_fixed_base() -> None:
    fixed = dataclasses.replace(paper_floating_problem(), mass=None)
    heavy = paper_floating_problem(heavier(PAPER_MASS, 1e9))
    for seed in range(3):
        a = plan_rrt(fixed, options_for(fixed), np.random.default_rng(seed))
        b = plan_rrt(heavy, options_for(heavy), np.random.default_rng(seed))
        assert a.tree_ee.shape == b.tree_ee.shape
        np.testing.assert_allclose(b.tree_ee, a.tree_ee, atol=1e-6)
        np.testing.assert_array_equal(b.tree_parent, a.tree_parent)
        assert np.abs(b.tree_base - IDENTITY_POSE).max() < 1e-6


def _base_pushed_collision():
    """A light spacecraft and an obstacle where the moving base carries the end-effector at mid-edge."""
    chain = paper_chain()
    light = heavier(PAPER_MASS, 0.02)  # a 20 kg spacecraft: the base moves a lot
    q0 = PAPER_Q_START
    q1 = q0 + 0.3
    quats, pos = integrate_edge(chain, light, q0, q1, IDENTITY_POSE[:4], np.zeros(3), 32)
    mid = q0 + 0.5 * (q1 - q0)
    p_b = joint_positions(chain.arrays, mid)[-1:]
    p_I = np.empty((1, 3))
    place_points_into(np.concatenate([quats[16], pos[16]]), p_b, p_I)
    gap = float(np.linalg.norm(p_I[0] - p_b[0]))
    obstacle = np.array([[*p_I[0], 0.25 * gap]])
    return chain, light, q0, q1, obstacle, gap


def grown_spheres(base: BaseArrays, motion: EdgeMotion, spheres: np.ndarray) -> np.ndarray:
    """Sphere obstacles (M, 4) as the planner sees them from the base along an edge (`motion`): placed
    and grown by the proven drift bound."""
    scene = problem_of(paper_chain(), spheres).scene_arrays(1e-4, 1)
    grown = edge_scene_of(scene)
    scene_in_base_into(scene, motion, base.com, grown)
    return grown.obstacles.spheres


def test_base_motion_causes_a_collision_that_both_checks_catch() -> None:
    chain, light, q0, q1, obstacle, gap = _base_pushed_collision()
    assert gap > 0.05  # the base carries the end-effector by more than 5 cm ...
    status, *_ = check_edge(problem_of(chain, obstacle), q0, q1)
    assert status is EdgeStatus.FREE  # ... so with a fixed base the edge misses the obstacle
    problem = Problem(chain, q0, PAPER_TARGET, 0.02, obstacle, "pushed", light)
    free, bounds, _ = certify_floating_edge_np(problem, q0, q1, IDENTITY_POSE[:4], np.zeros(3))
    lowest = bounds[0]
    assert not free and lowest <= 0.0  # the verifier sees the collision
    # The planner's check: obstacles seen from the base, grown by their drift along the edge.
    base = base_arrays(light, chain.arrays, q0, 8)
    motion = edge_motion(8)
    base_edge_into(chain.arrays, base, q0, q1, IDENTITY_POSE.copy(), motion)
    grown = grown_spheres(base, motion, obstacle)
    assert grown[0, 3] > obstacle[0, 3]
    status, *_ = check_edge(problem_of(chain, grown), q0, q1)
    assert status is not EdgeStatus.FREE


@st.composite
def floating_arms(draw: st.DrawFn, min_joints: int) -> tuple[Chain, MassProperties, np.ndarray, np.ndarray]:
    """A random arm of `min_joints` to 7 joints, random mass properties and two random configurations."""
    chain = draw(chains(min_joints, 7))
    n = chain.n_joints
    return chain, draw(mass_properties(n)), draw(configurations(n)), draw(configurations(n))


@pytest.mark.slow
def test_reaction_null_space_step_keeps_the_attitude_and_moves_the_end_effector() -> None:
    chain = paper_chain()
    base = base_arrays(PAPER_MASS, chain.arrays, PAPER_Q_START, 16)
    rng = np.random.default_rng(3)
    ratios = []
    misses = []
    for _ in range(40):
        q0 = PAPER_Q_START + rng.normal(0.0, 0.4, 7)
        dp = rng.normal(0.0, 1.0, 3)
        dp *= 0.05 / np.linalg.norm(dp)  # a 5 cm end-effector step
        q1 = np.empty(7)
        reaction_null_space_step_into(chain.arrays, base, q0, dp, 3, q1)
        quats, pos = integrate_edge(chain, PAPER_MASS, q0, q1, IDENTITY_POSE[:4], np.zeros(3), 16)
        p_I = placed_joint_positions(chain.arrays, q1[None], np.concatenate([quats[-1], pos[-1]])[None])
        moved = p_I[0, -1] - joint_positions(chain.arrays, q0)[-1]
        misses.append(np.linalg.norm(moved - dp) / np.linalg.norm(dp))
        # Compare with the least-norm step of the generalized Jacobian alone (the base free to turn).
        J_g = generalized_jacobian(chain, PAPER_MASS, q0, IDENTITY_POSE[:4], np.zeros(3))
        q_free = q0 + np.linalg.lstsq(J_g, dp, rcond=None)[0]
        free_q, _ = integrate_edge(chain, PAPER_MASS, q0, q_free, IDENTITY_POSE[:4], np.zeros(3), 16)
        ratios.append(attitude_change(quats[-1]) / attitude_change(free_q[-1]))
    assert np.median(ratios) < 0.01 and max(ratios) < 0.1
    # The end-effector goes where it was asked, up to the damping and the linearisation.
    assert np.median(misses) < 0.15 and np.percentile(misses, 90) < 0.5  # measured: median 10 %, max 71 %


@pytest.mark.slow
def test_reaction_null_space_lowers_the_planned_attitude_change() -> None:
    problem = paper_floating_problem()
    change = {}
    for rns in (False, True):
        finals = []
        for seed in range(10):
            result = plan_rrt(
                problem, options_for(problem, reaction_null_space=rns), np.random.default_rng(seed)
            )
            assert result.status is Status.EXACT_SOLUTION
            finals.append(attitude_change(result.tree_base[result.path[-1], :4]))
        change[rns] = float(np.median(finals))
    assert change[True] < 0.7 * change[False]


def test_reaction_null_space_needs_a_floating_base() -> None:
    fixed = dataclasses.replace(paper_floating_problem(), mass=None)
    with pytest.raises(ValueError, match="free-floating"):
        plan_rrt(fixed, options_for(fixed, reaction_null_space=True), np.random.default_rng(0))


def test_verifier_rejects_tampered_base_poses() -> None:
    problem = paper_floating_problem()
    result = plan_rrt(problem, options_for(problem), np.random.default_rng(0))
    Q, B, _ = path_arrays(problem, result)
    B2 = B.copy()
    B2[3:, 4] += 1e-4  # the base 0.1 mm off from node 3 on
    P2 = placed_joint_positions(problem.chain.arrays, Q, B2)
    failures = verify_path(problem, Q, P2, B2).failures
    (message,) = failures  # reported once, at the first node that is off
    assert message.startswith("node 3: stored base pose is 9.9") and message.endswith(
        "e-05 off the re-integration"
    )
    # A fixed-base reading of a free-floating path (identity poses) is caught too.
    ident = np.tile(IDENTITY_POSE, (len(Q), 1))
    P3 = joint_positions_batch(problem.chain.arrays, Q)
    assert not verify_path(problem, Q, P3, ident).passed
    assert verify_path(problem, Q, P3, None).failures == [
        "a free-floating path needs a base pose (7,) per node"
    ]


@pytest.mark.slow
@settings(max_examples=10, deadline=None)
@given(st.data())
def test_random_floating_arms_plan_verified_paths(data: st.DataObject) -> None:
    """Random arms and mass properties, a reachable target and a free scene: every found path verifies."""
    chain, mass, q_start, q_goal = data.draw(floating_arms(3))
    n = chain.n_joints
    target = joint_positions(chain.arrays, q_goal)[-1]
    rns = data.draw(st.booleans()) and n >= 6
    # Random spacecraft go down to 1 kg beside 10 kg links: 32 RK4 steps per edge nearly always keep the
    # integration within the verifier's tolerance (8, the scenario default for the paper's 1000 kg, do
    # not). Where they do not, the verifier must say so, and only that; 4x the steps then nearly always
    # verify (not always: on a nearly singular arm an edge can turn the joints far), 16x must.
    for steps in (32, 128, 512):
        problem = Problem(chain, q_start, target, 0.02, np.empty((0, 4)), "random", mass, rk4_steps=steps)
        options = RRTOptions(
            step=0.1, goal_bias=0.05, max_iterations=3000, connect_radius=0.3, reaction_null_space=rns
        )
        result = plan_rrt(problem, options, np.random.default_rng(0))
        if result.status is not Status.EXACT_SOLUTION:
            return
        Q, B, P = path_arrays(problem, result)
        verification = verify_path(problem, Q, P, B, base_steps=steps)
        if verification.passed:
            return
        assert steps < 512, verification.failures
        assert all("raise base.rk4_steps" in f for f in verification.failures), verification.failures


def test_reaction_null_space_connections_cannot_overfill_the_tree() -> None:
    """Connections add chains of nodes; with an unreachable tolerance they fill the arrays, and stop."""
    problem = dataclasses.replace(paper_floating_problem(), tolerance=1e-12)
    options = dataclasses.replace(
        options_for(problem, reaction_null_space=True), max_iterations=5, goal_bias=0.0, connect_radius=10.0
    )
    result = plan_rrt(problem, options, np.random.default_rng(0))
    assert result.status is Status.ITERATION_LIMIT
    capacity = 4 * options.max_iterations + 2
    assert capacity - 2 <= result.tree_ee.shape[0] <= capacity  # it filled up, and no further
    assert np.all(result.tree_parent[1:] < np.arange(1, result.tree_ee.shape[0]))


def test_verifier_asks_for_more_rk4_steps_when_the_base_is_too_light_for_them() -> None:
    """A long edge under a 50 kg spacecraft integrated in one RK4 step (as the planner would store it
    with rk4_steps 1): the verifier's 4x finer integration differs by more than its tolerance."""
    light = heavier(PAPER_MASS, 0.05)
    problem = dataclasses.replace(paper_floating_problem(light), rk4_steps=1, obstacles=Shapes())
    q0 = np.array(PAPER_Q_START)
    q1 = q0 + np.array([0.9, -0.6, 0.7, 0.4, -0.8, 0.5, 0.3])
    quats, pos = integrate_edge(problem.chain, light, q0, q1, IDENTITY_POSE[:4], np.zeros(3), 1)
    Q = np.array([q0, q1])
    B = np.column_stack([quats, pos])
    failures = verify_path(
        problem, Q, placed_joint_positions(problem.chain.arrays, Q, B), B, base_steps=1
    ).failures
    assert any("raise base.rk4_steps" in f for f in failures), failures
