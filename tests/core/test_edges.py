"""The edge checks count themselves: the counted checks give the uncounted ones' verdicts and add exactly
the configurations those evaluate, one check per call, on a fixed and on a free-floating base."""

from __future__ import annotations

import numpy as np

from spacearm_cli.core import edges as E
from spacearm_cli.core.collision import touches
from spacearm_cli.core.planning.floating_edges import EDGE_FREE, floating_edge_free, floating_work
from tests.reference import PAPER_OBSTACLES, PAPER_Q_START, paper_chain, paper_floating_problem, problem_of


def _edges(count: int, spread: float, seed: int) -> np.ndarray:
    """`count` end configurations around the paper's start [rad], some free and some blocked."""
    return PAPER_Q_START + np.random.default_rng(seed).normal(0.0, spread, (count, 7))


def test_counted_checks_add_what_the_checks_evaluate() -> None:
    problem = problem_of(paper_chain(), PAPER_OBSTACLES)
    arm, scene = problem.chain.arrays, problem.scene_arrays(1e-4, 100_000)
    stats, stats_known, want_steps, want_known, known_calls, verdicts = (
        E.new_edge_stats(), E.new_edge_stats(), 0, 0, 0, set()
    )  # fmt: skip
    nc, npairs = arm.radii.shape[0], scene.self_pairs.shape[0]
    for q1 in _edges(60, 0.15, 3):
        status, _, _, steps = E.edge_check(arm, scene, PAPER_Q_START, q1)
        assert E.counted_edge_check(arm, scene, PAPER_Q_START, q1, stats) == (status == E.EdgeStatus.FREE)
        want_steps += steps
        verdicts.add(status)
        links, pairs = np.empty(nc), np.empty(npairs)
        if touches(arm, scene, problem.chain.link_segments(q1), links, np.empty(nc, np.int64), pairs):
            continue
        status, _, _, steps = E.edge_check_to_known(arm, scene, PAPER_Q_START, q1, links, pairs)
        free = E.counted_edge_check_to_known(arm, scene, PAPER_Q_START, q1, links, pairs, stats_known)
        assert free == (status == E.EdgeStatus.FREE)
        want_known, known_calls = want_known + steps, known_calls + 1
    assert {E.EdgeStatus.FREE, E.EdgeStatus.COLLISION} <= verdicts  # both kinds were exercised
    assert E.EdgeStats.of(stats) == E.EdgeStats(60, want_steps)
    assert E.EdgeStats.of(stats_known) == E.EdgeStats(known_calls, want_known)


def test_edge_free_counts_its_probes_and_accepts_only_what_the_certificate_does() -> None:
    problem = problem_of(paper_chain(), PAPER_OBSTACLES)
    arm, scene = problem.chain.arrays, problem.scene_arrays(1e-4, 100_000)
    stats = E.new_edge_stats()
    before = 0
    for q1 in _edges(60, 0.3, 5):
        free = E.edge_free(arm, scene, PAPER_Q_START, q1, stats)
        counted = E.EdgeStats.of(stats).steps - before
        before += counted
        status = E.edge_check(arm, scene, PAPER_Q_START, q1)[0]
        assert counted >= 1  # at least the probe at the end configuration
        if free:  # acceptance is the certificate's, after probes that found nothing
            assert status == E.EdgeStatus.FREE
            assert counted >= 4 + 1  # all four probes, then at least one certified configuration
        elif status == E.EdgeStatus.FREE:  # only a probe within the margin may reject a free edge
            assert counted <= 4
    assert E.EdgeStats.of(stats).checks == 60


def test_a_floating_edge_is_one_check_also_when_the_base_rejects_it() -> None:
    problem = paper_floating_problem()
    arm, scene, base = problem.chain.arrays, problem.scene_arrays(1e-4, 100_000), problem.base_arrays()
    stats = E.new_edge_stats()
    work = floating_work(scene, base, 7, stats)
    pose0 = np.array([1.0, 0, 0, 0, 0, 0, 0])
    outcomes = []
    # Long edges turn the base too far between RK4 nodes: rejected before the arm's check runs.
    for q1 in np.vstack([_edges(20, 0.1, 7), _edges(20, 3.0, 9)]):
        checked = E.EdgeStats.of(stats)
        outcomes.append(floating_edge_free(arm, scene, base, PAPER_Q_START, q1, pose0, work))
        assert E.EdgeStats.of(stats).checks == checked.checks + 1
        if outcomes[-1] == EDGE_FREE:
            assert E.EdgeStats.of(stats).steps > checked.steps
    assert EDGE_FREE in outcomes and any(o != EDGE_FREE for o in outcomes)
    assert work.stats is stats
