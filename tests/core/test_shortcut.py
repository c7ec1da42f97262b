"""Path shortcutting: endpoints kept, never longer, every edge certified, deterministic; and `plan`."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

from spacearm_cli.core.kinematics import joint_positions_batch
from spacearm_cli.core.planning.joint_space import ee_path_length, joint_path_length
from spacearm_cli.core.planning.plan import plan
from spacearm_cli.core.planning.shortcut import shortcut_path
from spacearm_cli.core.types import Problem, Status
from spacearm_cli.core.verify.path import verify_path
from tests.core.joint_planning import (
    assert_valid_path,
    floating_paper_problem,
    options_for,
    path_q,
    random_scenes,
)
from tests.reference import paper_problem


def check_shortcut(problem: Problem, Q: np.ndarray, seed: int, rounds: int = 100) -> np.ndarray:
    Q_s, stats = shortcut_path(problem, Q, np.random.default_rng(seed), rounds=rounds)
    np.testing.assert_array_equal(Q_s[0], Q[0])
    np.testing.assert_array_equal(Q_s[-1], Q[-1])
    assert joint_path_length(Q_s) <= joint_path_length(Q)
    assert stats.joint_length_before == joint_path_length(Q)
    assert stats.joint_length_after == joint_path_length(Q_s)
    assert stats.ee_length_after == pytest.approx(ee_path_length(problem, Q_s))
    assert (stats.nodes_before, stats.nodes_after) == (Q.shape[0], Q_s.shape[0])
    v = verify_path(problem, Q_s, joint_positions_batch(problem.chain.arrays, Q_s))
    assert v.passed, v.failures
    return Q_s


@pytest.mark.parametrize("algorithm", ["rrt", "rrt-connect"])
def test_paper_paths_get_shorter_and_stay_valid(algorithm: str) -> None:
    problem = paper_problem()
    for seed in range(3):
        result = plan(problem, options_for(problem, algorithm), np.random.default_rng(seed))
        Q = path_q(result)
        Q_s = check_shortcut(problem, Q, seed)
        assert joint_path_length(Q_s) < joint_path_length(Q)


def test_deterministic_and_a_straight_path_is_left_alone() -> None:
    problem = paper_problem()
    Q = path_q(plan(problem, options_for(problem, "rrt"), np.random.default_rng(1)))
    a, _ = shortcut_path(problem, Q, np.random.default_rng(4))
    b, _ = shortcut_path(problem, Q, np.random.default_rng(4))
    assert a.tobytes() == b.tobytes()
    two = Q[[0, 1]]
    same, stats = shortcut_path(problem, two, np.random.default_rng(0))
    assert same.tobytes() == two.tobytes() and stats.shortcuts == stats.removed == 0


def test_plan_applies_it_and_records_lengths() -> None:
    problem = paper_problem()
    for algorithm in ("rrt", "rrt-connect", "rrt-star"):
        # RRT* cold: a warm start shortens RRT-Connect's path before RRT* runs, changing its tree.
        options = options_for(
            problem, algorithm, max_iterations=20000 if algorithm != "rrt-star" else 600, warm_start=False
        )
        plain = plan(problem, options, np.random.default_rng(2))
        short = plan(problem, dataclasses.replace(options, shortcut=True), np.random.default_rng(2))
        assert plain.shortcut is None and short.shortcut is not None
        # The planner's part is unchanged; the shortened path is a chain appended to the tree.
        k = plain.tree_q.shape[0]
        assert short.tree_q[:k].tobytes() == plain.tree_q[:k].tobytes()
        assert short.path[0] == 0 and np.all(short.path[1:] >= k)
        assert short.shortcut.joint_length_before == pytest.approx(joint_path_length(path_q(plain)), abs=0)
        assert short.shortcut.joint_length_after == joint_path_length(path_q(short))
        assert short.shortcut.joint_length_after <= short.shortcut.joint_length_before
        assert_valid_path(problem, short)


@pytest.mark.parametrize("algorithm", ["rrt", "rrt-connect"])
def test_free_floating_shortcuts_replay_the_base_and_verify(algorithm: str) -> None:
    """On a free-floating base a shortcut moves the base differently after it: the shortened path's
    poses are its own re-integration (the verifier checks them against its own), it is no longer, it
    still ends at the target in Σ_I; and `shortcut_path` (fixed base only) refuses it."""
    problem = floating_paper_problem()
    result = plan(problem, options_for(problem, algorithm, shortcut=True), np.random.default_rng(0))
    assert result.status is Status.EXACT_SOLUTION and result.shortcut is not None
    assert result.shortcut.joint_length_after <= result.shortcut.joint_length_before
    path = result.found_path(problem)
    assert np.linalg.norm(path.points[-1, -1] - problem.target) <= problem.tolerance
    verification = verify_path(problem, path.q, path.points, path.base, problem.rk4_steps)
    assert verification.passed, verification.failures
    with pytest.raises(ValueError, match="fixed base"):
        shortcut_path(problem, np.tile(problem.q_start, (3, 1)), np.random.default_rng(0))


@settings(max_examples=20, deadline=None)
@given(random_scenes(), st.sampled_from(["rrt", "rrt-connect"]), st.integers(0, 9))
def test_random_arms_and_scenes_shortcuts_verify(problem: Problem, algorithm: str, seed: int) -> None:
    result = plan(
        problem,
        options_for(problem, algorithm, goal_bias=0.05, max_iterations=1000),
        np.random.default_rng(seed),
    )
    event(f"{algorithm} {result.status.name}")
    if result.status.success:
        check_shortcut(problem, path_q(result), seed, rounds=50)
