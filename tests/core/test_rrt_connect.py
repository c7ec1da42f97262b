"""Joint-space RRT-Connect: path invariants, determinism, budgets, goals, and the independent verifier."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

from spacearm_cli.core.collision import configuration_clearance
from spacearm_cli.core.floating.pose import IDENTITY_POSE
from spacearm_cli.core.planning.plan import plan
from spacearm_cli.core.planning.rrt.kernel import plan_rrt
from spacearm_cli.core.planning.rrt_connect import kernel as rrt_connect
from spacearm_cli.core.planning.rrt_connect.kernel import RRTConnectOptions
from spacearm_cli.core.types import Problem, Status
from spacearm_cli.core.verify.path import verify_path
from tests.core.joint_planning import (
    assert_valid_path,
    floating_paper_problem,
    options_for,
    paper_problem,
    random_scenes,
)


@pytest.mark.parametrize("seed", range(5))
def test_paper_path_invariants(seed: int) -> None:
    problem = paper_problem()
    result = plan(problem, options_for(problem, "rrt-connect"), np.random.default_rng(seed))
    Q = assert_valid_path(problem, result)
    assert result.algorithm == "rrt-connect"
    assert result.goal_configurations is not None
    # The path ends exactly on one of the goal configurations (the goal tree's roots).
    assert any(np.array_equal(Q[-1], g) for g in result.goal_configurations)
    assert result.first_solution_iteration == result.iterations
    # Steps are at most the step (L2, RRT-Connect's default 1 rad); the joining edge too.
    assert np.all(np.linalg.norm(np.diff(Q, axis=0), axis=1) <= RRTConnectOptions().joint_step + 1e-12)


def test_same_seed_same_bytes_other_seed_other_tree() -> None:
    problem = paper_problem()
    options = options_for(problem, "rrt-connect")
    a, b, c = (plan(problem, options, np.random.default_rng(s)) for s in (3, 3, 4))
    for name in ("tree_q", "tree_ee", "tree_parent", "path", "goal_configurations"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name
    assert a.tree_q.shape != c.tree_q.shape or not np.array_equal(a.tree_q, c.tree_q)


def colliding_configuration(problem: Problem) -> np.ndarray:
    """A configuration whose arm touches an obstacle (the first of a seeded random draw)."""
    rng = np.random.default_rng(0)
    chain = problem.chain
    while True:
        q = problem.q_start + rng.uniform(-np.pi, np.pi, chain.n_joints)
        if configuration_clearance(chain, problem.obstacles.spheres, q)[0] < 0:
            return q


def test_iteration_budget_is_exact_and_time_limit_fires() -> None:
    # A goal tree rooted in a colliding configuration can never grow, so the trees never meet.
    problem = paper_problem()
    goals = colliding_configuration(problem)[None, :]
    options = options_for(problem, "rrt-connect", max_iterations=700)
    result = rrt_connect.plan_rrt_connect(problem, options, np.random.default_rng(0), goals=goals)
    assert result.status is Status.ITERATION_LIMIT and result.iterations == 700 and len(result.path) == 0
    assert result.tree_q.shape[0] > 1 and not result.time_limit_fired
    timed = rrt_connect.plan_rrt_connect(
        problem,
        dataclasses.replace(options, max_iterations=10**6, time_limit=0.0),
        np.random.default_rng(0),
        goals=goals,
    )
    assert timed.status is Status.TIME_LIMIT and timed.time_limit_fired
    assert timed.iterations == rrt_connect.CHUNK


def test_growing_the_arrays_does_not_change_the_result(monkeypatch: pytest.MonkeyPatch) -> None:
    # Trees that never meet grow for the whole budget; forcing tiny arrays (many doublings between
    # chunks) must give the same bytes.
    problem = paper_problem()
    goals = colliding_configuration(problem)[None, :]
    options = options_for(problem, "rrt-connect", max_iterations=600)
    ref = rrt_connect.plan_rrt_connect(problem, options, np.random.default_rng(0), goals=goals)
    monkeypatch.setattr(rrt_connect, "MIN_CAPACITY", 2)
    small = rrt_connect.plan_rrt_connect(problem, options, np.random.default_rng(0), goals=goals)
    assert ref.tree_q.shape[0] > 100
    assert ref.tree_q.tobytes() == small.tree_q.tobytes()
    assert ref.tree_parent.tobytes() == small.tree_parent.tobytes()


def test_no_goal_configuration_is_reported() -> None:
    problem = dataclasses.replace(paper_problem(), target=np.array([5.0, 0.0, 0.0]))
    result = plan(problem, options_for(problem, "rrt-connect"), np.random.default_rng(0))
    assert result.status is Status.INVALID_GOAL and not result.status.success
    assert len(result.path) == 0 and result.iterations == 0


def test_free_floating_base_plans_a_verified_path_and_an_unknown_planner_is_refused() -> None:
    """On a free-floating base RRT-Connect grows one tree whose nodes carry their base poses: the path
    starts at the identity pose, ends within the tolerance in Σ_I, and passes the verifier."""
    problem = floating_paper_problem()
    result = plan(problem, options_for(problem, "rrt-connect"), np.random.default_rng(0))
    assert result.status is Status.EXACT_SOLUTION
    path = result.found_path(problem)
    assert np.array_equal(path.base[0], IDENTITY_POSE) and not np.allclose(path.base[-1], IDENTITY_POSE)
    assert np.linalg.norm(path.points[-1, -1] - problem.target) <= problem.tolerance
    verification = verify_path(problem, path.q, path.points, path.base, problem.rk4_steps)
    assert verification.passed, verification.failures
    with pytest.raises(ValueError, match="choose from rrt, rrt-connect, rrt-star"):
        plan(problem, options_for(problem, "prm"), np.random.default_rng(0))


@pytest.mark.slow
def test_succeeds_at_least_as_often_as_the_paper_rrt() -> None:
    problem = paper_problem()
    seeds = range(20)
    connect = [plan(problem, options_for(problem, "rrt-connect"), np.random.default_rng(s)) for s in seeds]
    paper = [plan_rrt(problem, options_for(problem, "rrt"), np.random.default_rng(s)) for s in seeds]
    assert sum(r.status.success for r in connect) >= sum(r.status.success for r in paper)


@settings(max_examples=30, deadline=None)
@given(random_scenes(), st.integers(0, 9))
def test_random_arms_and_scenes_every_returned_path_verifies(problem: Problem, seed: int) -> None:
    result = plan(
        problem, options_for(problem, "rrt-connect", max_iterations=300), np.random.default_rng(seed)
    )
    event(result.status.name)
    if result.status is Status.EXACT_SOLUTION:
        assert_valid_path(problem, result)
    else:
        assert len(result.path) == 0
