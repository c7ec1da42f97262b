"""Joint-space informed RRT*: path invariants, determinism, anytime monotonicity, and vs RRT-Connect."""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

from spacearm_cli.core.kinematics import joint_positions
from spacearm_cli.core.planning.joint_space import joint_path_length
from spacearm_cli.core.planning.plan import plan
from spacearm_cli.core.planning.rrt_star import kernel as rrt_star
from spacearm_cli.core.planning.rrt_star.kernel import WARM_START_ITERATIONS, rrt_star_gamma
from spacearm_cli.core.types import Problem, Status
from spacearm_cli.core.verify.path import verify_path
from spacearm_cli.scenario import load_scenario
from tests.core.joint_planning import (
    assert_valid_path,
    floating_paper_problem,
    options_for,
    path_q,
    random_scenes,
)
from tests.reference import paper_problem

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("seed", range(3))
def test_paper_path_invariants(seed: int) -> None:
    problem = paper_problem()
    result = plan(problem, options_for(problem, "rrt-star", max_iterations=600), np.random.default_rng(seed))
    Q = assert_valid_path(problem, result)
    assert result.algorithm == "rrt-star" and result.iterations == 600
    assert result.first_solution_iteration is not None and result.first_solution_iteration <= 600
    assert result.goal_configurations is not None
    assert any(np.array_equal(Q[-1], g) for g in result.goal_configurations)
    _assert_tree(result.tree_parent)


def test_same_seed_same_bytes() -> None:
    problem = paper_problem()
    options = options_for(problem, "rrt-star", max_iterations=400)
    a, b = (plan(problem, options, np.random.default_rng(9)) for _ in range(2))
    for name in ("tree_q", "tree_ee", "tree_parent", "path"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name


def test_growing_the_arrays_does_not_change_the_result(monkeypatch: pytest.MonkeyPatch) -> None:
    problem = paper_problem()
    options = options_for(problem, "rrt-star", max_iterations=300)
    ref = plan(problem, options, np.random.default_rng(2))
    monkeypatch.setattr(rrt_star, "MIN_CAPACITY", 2)
    small = plan(problem, options, np.random.default_rng(2))
    for name in ("tree_q", "tree_parent", "path"):
        assert getattr(ref, name).tobytes() == getattr(small, name).tobytes(), name


def test_more_iterations_never_lengthen_the_path() -> None:
    # Same seed: a longer run is the shorter run continued, and the best cost never increases.
    problem = paper_problem()
    for seed in range(3):
        lengths = []
        for iterations in (150, 300, 600, 1200):
            result = plan(
                problem,
                options_for(problem, "rrt-star", max_iterations=iterations),
                np.random.default_rng(seed),
            )
            if result.status.success:
                lengths.append(joint_path_length(path_q(result)))
            else:
                assert not lengths  # once found, a path is kept
        assert lengths and all(b <= a + 1e-9 for a, b in itertools.pairwise(lengths))


@pytest.mark.slow
def test_cold_start_is_shorter_than_rrt_connect_on_the_paper_scenario() -> None:
    # Without the warm start RRT* finds its own first path; after 500 iterations (~10 ms here) it is
    # still shorter than RRT-Connect's for the same seed (the optimisation itself, not the construction).
    problem = paper_problem()
    star, connect = [], []
    for seed in range(10):
        rng = np.random.default_rng
        cold = options_for(problem, "rrt-star", max_iterations=500, warm_start=False)
        s = plan(problem, cold, rng(seed))
        c = plan(problem, options_for(problem, "rrt-connect"), rng(seed))
        assert s.status.success and c.status.success
        assert s.details.warm_start_iterations is None and s.first_solution_iteration > 0
        star.append(joint_path_length(path_q(s)))
        connect.append(joint_path_length(path_q(c)))
    assert sum(a <= b + 1e-9 for a, b in zip(star, connect, strict=True)) >= 9
    assert np.median(star) < np.median(connect)


def _warm_vs_connect(problem: Problem, seed: int, shortcut: bool, iterations: int) -> tuple[float, float]:
    """(RRT*'s length, RRT-Connect's) for one seed and the same options; checks the warm start's records
    and the seeded tree."""
    options = options_for(problem, "rrt-star", max_iterations=iterations, shortcut=shortcut)
    star = plan(problem, options, np.random.default_rng(seed))
    plain = options_for(problem, "rrt-connect", max_iterations=WARM_START_ITERATIONS, shortcut=shortcut)
    connect = plan(problem, plain, np.random.default_rng(seed))
    assert star.status.success == connect.status.success
    if not connect.status.success:
        return np.inf, np.inf
    c_len = joint_path_length(path_q(connect))
    if len(connect.path) < 2:  # the start is within the tolerance: nothing to warm-start from
        assert star.details.warm_start_iterations is None and len(star.path) == 1
        return 0.0, 0.0
    assert star.details.warm_start_iterations == connect.iterations and star.first_solution_iteration == 0
    # RRT* started from exactly the path (shortened the same way) a plain RRT-Connect run returns: its
    # first rows, which rewiring re-parents but never moves.
    assert star.details.warm_start_length == pytest.approx(c_len, rel=1e-12)
    seeded = path_q(connect)  # with shortcut=True, the plain run's shortened path
    np.testing.assert_array_equal(star.tree_q[: len(seeded)], seeded)
    # The seeded goal is registered as such: no goal configuration is added to the tree a second time
    # (with shortcutting, the shortened path appended to the tree as a chain is left out).
    assert star.goal_configurations is not None
    own = star.tree_q[: len(star.tree_q) - (len(star.path) - 1 if shortcut else 0)]
    for g in star.goal_configurations:
        assert np.sum(np.all(own == g, axis=1)) <= 1
    _assert_tree(star.tree_parent)
    assert_valid_path(problem, star)  # the independent verifier, on the continuous motion
    return joint_path_length(path_q(star)), c_len


def _assert_tree(parent: np.ndarray) -> None:
    """One root (node 0), and following parents from any node ends there (no cycle after rewiring)."""
    assert np.sum(parent < 0) == 1 and parent[0] == -1
    for node in range(len(parent)):
        x, hops = node, 0
        while x > 0:
            x = int(parent[x])
            hops += 1
            assert hops <= len(parent)


@pytest.mark.slow
@pytest.mark.parametrize("shortcut", [False, True])
def test_warm_start_is_never_longer_than_rrt_connect(shortcut: bool) -> None:
    problem = paper_problem()
    pairs = [_warm_vs_connect(problem, seed, shortcut, 300) for seed in range(6)]
    assert all(s <= c * (1 + 1e-12) for s, c in pairs)
    # And it improves on the raw path; shortened, RRT-Connect's Case 2 path is the straight edge to the
    # goal nearest the start already, which nothing shortens.
    if not shortcut:
        assert sum(s < c - 1e-6 for s, c in pairs) >= 5


@pytest.mark.slow
@pytest.mark.parametrize("shortcut", [False, True])
def test_warm_start_in_the_narrow_passage(shortcut: bool) -> None:
    # A scene where RRT-Connect's first path is long (median ~10 rad) and the straight start-goal edge
    # collides: a seeding that mis-costed, mis-registered or skipped the certified path would show here.
    loaded = load_scenario(ROOT / "scenarios" / "narrow_passage.yaml")
    problem = loaded.to_problem()
    pairs = [_warm_vs_connect(problem, seed, shortcut, 200) for seed in range(3)]
    assert all(s <= c * (1 + 1e-12) for s, c in pairs)
    if not shortcut:
        assert all(s < c - 1e-3 for s, c in pairs)  # measured: 14.2 -> 11.0, 7.0 -> 5.1, 7.9 -> 6.6 rad


def test_warm_start_within_a_spent_time_limit_runs_no_rrt_star_iteration() -> None:
    problem = paper_problem()
    options = options_for(problem, "rrt-star", max_iterations=1000, time_limit=1e-9, shortcut=True)
    star = plan(problem, options, np.random.default_rng(0))
    connect = plan(problem, options_for(problem, "rrt-connect"), np.random.default_rng(0))
    # RRT-Connect's first chunk finds Case 2's path; then the budget is gone: no shortening of it, and
    # RRT* returns it as it is (plan's own final shortcut still runs on the result).
    assert star.status is Status.EXACT_SOLUTION and star.time_limit_fired and star.iterations == 0
    assert star.details.warm_start_length == joint_path_length(path_q(connect))
    assert_valid_path(problem, star)


def test_no_warm_start_to_report_when_the_start_is_at_the_target() -> None:
    base = paper_problem()
    chain = base.chain
    at_start = dataclasses.replace(base, target=joint_positions(chain.arrays, base.q_start)[-1])
    result = plan(at_start, options_for(at_start, "rrt-star", max_iterations=50), np.random.default_rng(0))
    assert result.status is Status.EXACT_SOLUTION and len(result.path) == 1
    assert result.details.warm_start_iterations is None and result.details.warm_start_length is None


@settings(max_examples=15, deadline=None)
@given(random_scenes(), st.integers(0, 9), st.booleans())
def test_random_scenes_warm_start_never_longer(problem: Problem, seed: int, shortcut: bool) -> None:
    s, c = _warm_vs_connect(problem, seed, shortcut, 150)
    event("solved" if np.isfinite(c) else "unsolved")
    assert s <= c * (1 + 1e-12)


def test_initial_path_must_run_from_start_to_a_goal() -> None:
    problem = paper_problem()
    options = options_for(problem, "rrt-star", max_iterations=10)
    goals = np.array([problem.q_start + 0.3])
    for initial_path, message in (
        (np.stack([problem.q_start, problem.q_start + 0.1]), "goal configurations"),  # ends off the goals
        (goals[:1], "P >= 2"),  # a single configuration
        (np.stack([problem.q_start + 0.1, goals[0]]), "start configuration"),  # starts off the start
    ):
        with pytest.raises(ValueError, match=message):
            rrt_star.plan_rrt_star(
                problem, options, np.random.default_rng(0), goals=goals, initial_path=initial_path
            )


def test_gamma_is_karaman_frazzolis_bound() -> None:
    # d = 2, box [0, 2]^2: mu = 4, zeta_2 = pi -> gamma = 2 (3/2)^(1/2) (4/pi)^(1/2).
    g = rrt_star_gamma(np.zeros(2), np.full(2, 2.0))
    assert g == pytest.approx(2 * np.sqrt(1.5) * np.sqrt(4 / np.pi), rel=1e-12)


def test_time_limit_keeps_the_best_path_and_says_so() -> None:
    problem = paper_problem()
    options = options_for(problem, "rrt-star", max_iterations=10**6, time_limit=0.0)
    result = plan(problem, options, np.random.default_rng(0))
    assert result.time_limit_fired is True and result.iterations < 10**6  # a bool (for path.json)
    assert result.status in (Status.TIME_LIMIT, Status.EXACT_SOLUTION)
    long = plan(problem, dataclasses.replace(options, time_limit=0.05), np.random.default_rng(0))
    assert long.status is Status.EXACT_SOLUTION and long.time_limit_fired
    assert_valid_path(problem, long)


def test_free_floating_base_plans_verified_paths_never_longer_than_its_warm_start() -> None:
    """On a free-floating base RRT*'s tree carries base poses and its rewirings replay the subtrees they
    move: the path verifies, ends within the tolerance in Σ_I, and is never longer than RRT-Connect's it
    started from (the best cost never rises); more iterations never give a longer path."""
    problem = floating_paper_problem()
    lengths = []
    for iterations in (100, 400):
        result = plan(
            problem, options_for(problem, "rrt-star", max_iterations=iterations), np.random.default_rng(1)
        )
        assert result.status is Status.EXACT_SOLUTION
        path = result.found_path(problem)
        verification = verify_path(problem, path.q, path.points, path.base, problem.rk4_steps)
        assert verification.passed, verification.failures
        assert np.linalg.norm(path.points[-1, -1] - problem.target) <= problem.tolerance
        assert result.details.warm_start_length is not None
        assert path.joint_length_rad <= result.details.warm_start_length + 1e-12
        lengths.append(path.joint_length_rad)
    assert lengths[1] <= lengths[0] + 1e-12


@settings(max_examples=25, deadline=None)
@given(random_scenes(), st.integers(0, 9))
def test_random_arms_and_scenes_every_returned_path_verifies(problem: Problem, seed: int) -> None:
    result = plan(problem, options_for(problem, "rrt-star", max_iterations=300), np.random.default_rng(seed))
    event(result.status.name)
    if result.status is Status.EXACT_SOLUTION:
        assert_valid_path(problem, result)
    else:
        assert len(result.path) == 0
