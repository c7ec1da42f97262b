"""RRT*'s edge checks to tree nodes (known end clearances): the same verdicts as the plain edge check, and
a tree whose costs stay consistent."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from spacearm_cli.core.collision import touches
from spacearm_cli.core.edges import EdgeStats, edge_free, new_edge_stats
from spacearm_cli.core.kinematics import link_segments_into
from spacearm_cli.core.planning.joint_space import distance_q, sampling_box
from spacearm_cli.core.planning.plan import plan
from spacearm_cli.core.planning.rrt_star import kernel as rrt_star
from spacearm_cli.core.planning.rrt_star.chunk import edge_to_node_free
from spacearm_cli.core.planning.rrt_star.tree import CLEAR_FREE, CLEAR_UNKNOWN, N_NODES, StarTree
from spacearm_cli.core.types import Problem
from spacearm_cli.scenario import load_scenario
from tests.core.joint_planning import options_for
from tests.reference import paper_problem

ROOT = Path(__file__).resolve().parents[2]


def _cluttered() -> Problem:
    return load_scenario(ROOT / "scenarios" / "cluttered.yaml").to_problem()


def _final_tree(
    problem: Problem, seed: int, iterations: int, monkeypatch: pytest.MonkeyPatch
) -> tuple[StarTree, Any]:
    """The tree record after an RRT* run (the compiled chunks' last argument), and the run's options."""
    seen: list[StarTree] = []
    chunk = rrt_star.star_chunk

    def spy(*args: Any) -> None:
        chunk(*args)
        seen.append(args[5])

    monkeypatch.setattr(rrt_star, "star_chunk", spy)
    options = options_for(problem, "rrt-star", max_iterations=iterations)
    plan(problem, options, np.random.default_rng(seed))
    monkeypatch.undo()
    return seen[-1], options


@pytest.mark.parametrize("make", [paper_problem, _cluttered])
def test_edges_to_nodes_get_edge_frees_verdict(make: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    # Random edges into the nodes of a grown tree, from other nodes and from uniform samples: with the
    # node's kept clearances, the same verdict as `edge_free` (which evaluates the end again).
    problem = make()
    tree, options = _final_tree(problem, 0, 200, monkeypatch)
    scene = problem.scene_arrays(options.clearance_margin, options.edge_max_steps)
    arm = problem.chain.arrays
    m = int(tree.counters[N_NODES])
    lo, hi = sampling_box(problem)
    rng = np.random.default_rng(1)
    n, nc = problem.chain.n_joints, arm.radii.shape[0]
    scratch = (np.empty(n), np.empty((nc, 2, 3)), np.empty(nc), np.empty(nc, dtype=np.int64))
    per_pair = np.empty(scene.self_pairs.shape[0])
    verdicts = []
    for _ in range(300):
        j = int(rng.integers(m))
        q0 = tree.q[int(rng.integers(m))].copy() if rng.random() < 0.5 else rng.uniform(lo, hi)
        checks = EdgeStats.of(tree.edge_stats).checks
        got = edge_to_node_free(arm, scene, q0, tree, j, *scratch, per_pair)
        assert EdgeStats.of(tree.edge_stats).checks == checks + 1
        want = edge_free(arm, scene, q0, tree.q[j], new_edge_stats())
        assert got == want
        verdicts.append(got)
    assert 0 < sum(verdicts) < len(verdicts)  # both verdicts exercised


@pytest.mark.parametrize(("make", "seed"), [(paper_problem, 0), (paper_problem, 3), (_cluttered, 1)])
def test_tree_costs_and_kept_clearances_are_consistent(
    make: Any, seed: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    # After rewiring: every node's cost is its parent's plus the edge length (the cost of the path from
    # the start), and every kept clearance is what a fresh evaluation of the node gives.
    problem = make()
    tree, options = _final_tree(problem, seed, 400, monkeypatch)
    scene = problem.scene_arrays(options.clearance_margin, options.edge_max_steps)
    arm = problem.chain.arrays
    m = int(tree.counters[N_NODES])
    assert tree.cost[0] == 0.0 and tree.parent[0] == -1
    for i in range(1, m):
        p = int(tree.parent[i])
        assert 0 <= p < m
        assert tree.cost[i] == pytest.approx(tree.cost[p] + distance_q(tree.q[p], tree.q[i]), abs=1e-9)
    nc = arm.radii.shape[0]
    segments, per_link = np.empty((nc, 2, 3)), np.empty(nc)
    nearest, per_pair = np.empty(nc, dtype=np.int64), np.empty(scene.self_pairs.shape[0])
    known = 0
    for i in range(m):
        assert tree.end_known[i] in (CLEAR_UNKNOWN, CLEAR_FREE)  # certified nodes are never touching
        if tree.end_known[i] == CLEAR_FREE:
            known += 1
            link_segments_into(arm, tree.q[i], segments)
            assert not touches(arm, scene, segments, per_link, nearest, per_pair)
            np.testing.assert_array_equal(tree.end_links[i], per_link)
            np.testing.assert_array_equal(tree.end_pairs[i], per_pair)
    assert known > 0
