"""The paper's RRT: path invariants, determinism, budgets, and the independent verifier."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from spacearm_cli.core.kinematics import joint_positions_batch
from spacearm_cli.core.planning.rrt.kernel import CHUNK, RRTOptions, plan_rrt
from spacearm_cli.core.types import Problem, Status
from spacearm_cli.core.verify.path import verify_path
from tests.reference import (
    PAPER_Q_START,
    PAPER_TARGET,
    chains,
    configurations,
    finite,
    paper_chain,
    paper_problem,
    ref_clearance,
    ref_points,
)


def options_for(problem: Problem, goal_bias: float = 0.01, max_iterations: int = 20000, **kw) -> RRTOptions:
    """The paper's settings: u = 0.2 m, sampling in the default box, a 0.3 m goal-connection radius."""
    return RRTOptions(step=0.2, goal_bias=goal_bias, max_iterations=max_iterations, connect_radius=0.3, **kw)


def path_of(result):  # (Q, positions)
    Q = result.tree_q[result.path]
    return Q, joint_positions_batch(paper_chain().arrays, Q)


@pytest.mark.parametrize("seed", range(5))
def test_case2_path_invariants(seed: int) -> None:
    problem = paper_problem()
    result = plan_rrt(problem, options_for(problem), np.random.default_rng(seed))
    assert result.status is Status.EXACT_SOLUTION
    Q, P = path_of(result)
    np.testing.assert_array_equal(Q[0], PAPER_Q_START)  # starts at the start
    assert np.linalg.norm(P[-1, -1] - PAPER_TARGET) <= 0.02  # ends within tolerance
    # Tree bookkeeping: parents precede children, each node's stored EE is FK of its configuration.
    assert result.tree_parent[0] == -1 and np.all(
        result.tree_parent[1:] < np.arange(1, len(result.tree_parent))
    )
    np.testing.assert_allclose(
        joint_positions_batch(paper_chain().arrays, result.tree_q)[:, -1], result.tree_ee, atol=1e-12
    )
    for q, p in zip(Q, P, strict=True):  # FK (independent numpy) reproduces the stored positions
        np.testing.assert_allclose(ref_points(paper_chain().dh, paper_chain().ee, q), p, atol=1e-12)
    v = verify_path(problem, Q, P)
    assert v.passed, v.failures
    assert 0 < v.min_clearance < 1.0


def test_same_seed_same_tree_other_seed_other_tree() -> None:
    problem = paper_problem()
    a = plan_rrt(problem, options_for(problem), np.random.default_rng(7))
    b = plan_rrt(problem, options_for(problem), np.random.default_rng(7))
    c = plan_rrt(problem, options_for(problem), np.random.default_rng(8))
    np.testing.assert_array_equal(a.tree_q, b.tree_q)
    np.testing.assert_array_equal(a.path, b.path)
    assert a.tree_q.shape != c.tree_q.shape or not np.array_equal(a.tree_q, c.tree_q)


def test_iteration_budget_is_exact_and_reported() -> None:
    problem = paper_problem(tolerance=1e-6)
    paper_exact = options_for(problem, max_iterations=3000, goal_connect=False)
    result = plan_rrt(problem, paper_exact, np.random.default_rng(0))
    assert result.status is Status.ITERATION_LIMIT
    assert result.iterations == 3000
    assert len(result.path) == 0
    assert result.tree_ee.shape[0] == 1 + 3000 - sum(result.rejected.values())


def test_time_limit_fires_and_says_so() -> None:
    problem = paper_problem(tolerance=1e-6)
    options = options_for(problem, max_iterations=10**6, time_limit=0.0, goal_connect=False)
    result = plan_rrt(problem, options, np.random.default_rng(0))
    assert result.status is Status.TIME_LIMIT and result.time_limit_fired is True
    assert result.iterations == CHUNK  # the first chunk runs, then the limit stops the run


def test_paper_exact_algorithm_reaches_a_loose_tolerance() -> None:
    # Without goal connection the loop is the paper's; its FABRIK stalls some centimetres from this target
    # (docs/paper.md): so a 2 cm tolerance is met only by chance, a 10 cm one in most runs (15 of 20).
    problem = paper_problem(tolerance=0.1)
    options = options_for(problem, goal_connect=False)
    results = [plan_rrt(problem, options, np.random.default_rng(s)) for s in range(10)]
    assert sum(r.status is Status.EXACT_SOLUTION for r in results) >= 4
    for r in results:
        assert r.goal_connection_attempts == 0


def test_goal_connection_ends_at_the_target() -> None:
    problem = paper_problem()
    result = plan_rrt(problem, options_for(problem), np.random.default_rng(3))
    _, P = path_of(result)
    assert np.linalg.norm(P[-1, -1] - PAPER_TARGET) <= 1e-5  # the DLS aim, well inside the tolerance
    assert np.linalg.norm(P[-2, -1] - PAPER_TARGET) <= 0.3  # the node it connected from was within the radius


def test_verifier_catches_corrupted_paths() -> None:
    problem = paper_problem()
    result = plan_rrt(problem, options_for(problem), np.random.default_rng(1))
    Q, P = path_of(result)
    assert verify_path(problem, Q, P).passed
    moved = P.copy()
    moved[3, 2] += 1e-6
    assert any("differ from FK" in f for f in verify_path(problem, Q, moved).failures)
    assert any("not the start" in f for f in verify_path(problem, Q[1:], P[1:]).failures)
    assert any("from the target" in f for f in verify_path(problem, Q[:-1], P[:-1]).failures)
    # Teleport through an obstacle: replace the path by start -> a configuration whose motion sweeps link 5
    # through obstacle 3 (it is 2 cm away at the start).
    q_bad = Q[0].copy()
    q_bad[3] += 1.0
    Qb = np.array([Q[0], q_bad])
    Pb = joint_positions_batch(paper_chain().arrays, Qb)
    assert any("collides" in f for f in verify_path(problem, Qb, Pb).failures)


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_random_arms_and_scenes_every_returned_path_verifies(data: st.DataObject) -> None:
    chain = data.draw(chains(min_joints=2, max_joints=7))
    q0 = data.draw(configurations(chain.n_joints))
    pts0 = ref_points(chain.dh, chain.ee, q0)
    # Target: FK of another random configuration (reachable); obstacles random, away from the start.
    target = ref_points(chain.dh, chain.ee, data.draw(configurations(chain.n_joints)))[-1]
    m = data.draw(st.integers(0, 5))
    centres = data.draw(hnp.arrays(np.float64, (m, 3), elements=st.floats(-1.5, 1.5, **finite)))
    radii = data.draw(hnp.arrays(np.float64, m, elements=st.floats(0.02, 0.3, **finite)))
    obstacles = np.column_stack([centres, radii]).reshape(-1, 4)
    keep = [
        j
        for j in range(m)
        if ref_clearance(pts0, chain.link_radii, obstacles[j : j + 1]) > 0.01
        and np.linalg.norm(target - obstacles[j, :3]) > obstacles[j, 3]
    ]
    obstacles = obstacles[keep]
    problem = Problem(chain, q0, target, 0.05, obstacles)
    result = plan_rrt(
        problem,
        options_for(problem, goal_bias=0.05, max_iterations=3000),
        np.random.default_rng(data.draw(st.integers(0, 9))),
    )
    event(result.status.name)
    if result.status is Status.EXACT_SOLUTION:
        Q = result.tree_q[result.path]
        v = verify_path(problem, Q, joint_positions_batch(chain.arrays, Q))
        assert v.passed, v.failures
    else:
        assert len(result.path) == 0 and result.best_distance > 0.05
