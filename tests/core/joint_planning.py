"""Shared helpers of the joint-space planner tests: the paper problem, options, random scenes, checks."""

from __future__ import annotations

import dataclasses

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from spacearm_cli.core.floating.mass import plausible_paper_mass_properties
from spacearm_cli.core.floating.pose import IDENTITY_POSE
from spacearm_cli.core.kinematics import joint_positions_batch
from spacearm_cli.core.planning.options import PlannerOptions
from spacearm_cli.core.planning.registry import planner_spec
from spacearm_cli.core.types import PlanResult, Problem, Status
from spacearm_cli.core.verify.path import verify_path
from tests.reference import (
    PAPER_DH,
    PAPER_EE,
    chains,
    configurations,
    finite,
    paper_problem,
    ref_clearance,
    ref_points,
)


def floating_paper_problem() -> Problem:
    mass = plausible_paper_mass_properties(PAPER_DH, PAPER_EE)
    return dataclasses.replace(paper_problem(), mass=mass)


def options_for(
    problem: Problem, algorithm: str, max_iterations: int = 20000, **kw: object
) -> PlannerOptions:
    """`algorithm`'s options with `max_iterations` and `kw` (the paper's u = 0.2 m, p_goal = 0.01 and a
    0.3 m connection radius for rrt); a setting the planner does not take is left out."""
    spec = planner_spec(algorithm)
    values: dict[str, object] = {"max_iterations": max_iterations, **kw}
    if algorithm == "rrt":
        values = {"step": 0.2, "goal_bias": 0.01, "connect_radius": 0.3, **values}
    return spec.options.build({k: v for k, v in values.items() if k in spec.options.names()})


def path_q(result: PlanResult) -> np.ndarray:
    return result.tree_q[result.path]


def assert_valid_path(problem: Problem, result: PlanResult) -> np.ndarray:
    """The invariants every found path meets; returns the path Q."""
    assert result.status is Status.EXACT_SOLUTION
    chain = problem.chain
    Q = path_q(result)
    np.testing.assert_array_equal(Q[0], problem.q_start)
    P = joint_positions_batch(chain.arrays, np.ascontiguousarray(Q))
    assert np.linalg.norm(P[-1, -1] - problem.target) <= problem.tolerance
    # Tree bookkeeping: the stored end-effectors are FK of the configurations; bases are the identity.
    np.testing.assert_allclose(
        joint_positions_batch(chain.arrays, result.tree_q)[:, -1], result.tree_ee, atol=1e-12
    )
    np.testing.assert_array_equal(result.tree_base, np.tile(IDENTITY_POSE, (result.tree_q.shape[0], 1)))
    # Consecutive path nodes are joined by a tree edge (either direction), or, where RRT-Connect's trees
    # meet, by the goal-tree edge of the meeting node's twin (the same configuration).
    parent = result.tree_parent
    for a, b in zip(result.path[:-1], result.path[1:], strict=True):
        twins = np.flatnonzero(np.all(result.tree_q == result.tree_q[a], axis=1))
        assert parent[b] == a or parent[a] == b or np.any(parent[twins] == b), (a, b)
    v = verify_path(problem, Q, P)
    assert v.passed, v.failures
    return Q


@st.composite
def random_scenes(draw: st.DrawFn, max_joints: int = 7) -> Problem:
    """A random arm, start, reachable target (FK of another configuration) and up to 5 obstacles that
    keep 1 cm from the start arm and do not hold the target (as in test_rrt)."""
    chain = draw(chains(min_joints=2, max_joints=max_joints))
    q0 = draw(configurations(chain.n_joints))
    pts0 = ref_points(chain.dh, chain.ee, q0)
    target = ref_points(chain.dh, chain.ee, draw(configurations(chain.n_joints)))[-1]
    m = draw(st.integers(0, 5))
    centres = draw(hnp.arrays(np.float64, (m, 3), elements=st.floats(-1.5, 1.5, **finite)))
    radii = draw(hnp.arrays(np.float64, m, elements=st.floats(0.02, 0.3, **finite)))
    obstacles = np.column_stack([centres, radii]).reshape(-1, 4)
    keep = [
        j
        for j in range(m)
        if ref_clearance(pts0, chain.link_radii, obstacles[j : j + 1]) > 0.01
        and np.linalg.norm(target - obstacles[j, :3]) > obstacles[j, 3]
    ]
    return Problem(chain, q0, target, 0.05, obstacles[keep])
