"""Self-collision, the spacecraft's body and mixed shapes: the kernels against the verifier's own code, the
certified edge check against dense sampling, and the planners' paths against the verifier."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import spacearm_cli as sa
from spacearm_cli.core import collision as C
from spacearm_cli.core.edges import EdgeStatus, check_edge
from spacearm_cli.core.errors import InvalidInputError
from spacearm_cli.core.planning.plan import plan
from spacearm_cli.core.planning.registry import PLANNERS
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.verify import verify_path
from spacearm_cli.core.verify.geometry import pair_clearances_np, points_np, segments_np, world_clearance_np
from spacearm_cli.core.world import Shapes, box_row, self_pairs
from tests.reference import PAPER_DH, PAPER_EE, chains, configurations

ROOT = Path(__file__).resolve().parents[2]


def test_pairs_leave_out_adjacent_links_links_joined_by_points_and_allowed_ones() -> None:
    lengths = np.array([0.4, 0.0, 0.3, 0.5, 0.2])
    pairs = {tuple(p) for p in self_pairs(lengths, allowed=[(3, 1)])}
    assert (0, 1) not in pairs and (2, 3) not in pairs  # adjacent
    assert (0, 2) not in pairs  # link 1 has zero length: links 0 and 2 share a point
    assert (1, 3) not in pairs  # allowed
    assert pairs == {(0, 3), (0, 4), (1, 4), (2, 4)}
    assert self_pairs(lengths, enabled=False).shape == (0, 2)


@st.composite
def scenes(draw: st.DrawFn) -> tuple[Chain, Shapes, Shapes]:
    """A random arm with random link radii, and random mixed obstacles and body shapes near it."""
    chain = draw(chains(min_joints=3, max_joints=7))
    n = chain.n_joints
    radii = np.array(draw(st.lists(st.floats(0.005, 0.06), min_size=n, max_size=n)))
    chain = Chain.from_dh(chain.dh, chain.ee, radii, chain.limits)
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))

    def shapes(k: int) -> Shapes:
        spheres = np.column_stack([rng.uniform(-1, 1, (k, 3)), rng.uniform(0.02, 0.2, k)])
        a = rng.uniform(-1, 1, (k, 3))
        capsules = np.column_stack([a, a + rng.normal(scale=0.3, size=(k, 3)), rng.uniform(0.02, 0.1, k)])
        boxes = np.array(
            [
                box_row(rng.uniform(-1, 1, 3), rng.uniform(0.05, 0.5, 3), rng.uniform(-3, 3, 3))
                for _ in range(k)
            ]
        )
        return Shapes(spheres, capsules, boxes.reshape(-1, 16))

    return chain, shapes(draw(st.integers(0, 3))), shapes(draw(st.integers(0, 2)))


def _problem(chain: Chain, obstacles: Shapes, body: Shapes) -> Problem:
    n = chain.n_joints
    return Problem(chain, np.zeros(n), np.zeros(3), 0.0, obstacles, body=body, mounted_links=(0,))


@settings(max_examples=150, deadline=None)
@given(scenes(), st.data())
def test_the_kernels_clearance_is_the_verifiers(
    scene: tuple[Chain, Shapes, Shapes], data: st.DataObject
) -> None:
    chain, obstacles, body = scene
    problem = _problem(chain, obstacles, body)
    q = data.draw(configurations(chain.n_joints))
    contact = C.configuration_contact(problem, q)
    P = segments_np(chain, q[None, :])
    expected = float(world_clearance_np(problem, P)[0])
    if np.isinf(expected):
        assert np.isinf(contact.clearance)
    else:
        assert contact.clearance == pytest.approx(expected, abs=1e-9)
    if contact.what == "link":
        pairs = [tuple(p) for p in problem.pairs]
        k = pairs.index((contact.link, contact.index))
        assert pair_clearances_np(problem, P)[0, k] == pytest.approx(contact.clearance, abs=1e-9)


@pytest.mark.parametrize("end_known", [False, True], ids=["from-start", "end-known"])
@settings(max_examples=60, deadline=None)
@given(scenes(), st.data())
def test_a_certified_edge_is_free_at_every_dense_sample(
    end_known: bool, scene: tuple[Chain, Shapes, Shapes], data: st.DataObject
) -> None:
    """Conservative advancement with the pairs' relative-motion bound never passes an edge on which 2001
    evenly spaced configurations find a link touching a shape, the body or another link, whether it
    starts from q0 alone or also knows q1's clearances (as the planners do)."""
    chain, obstacles, body = scene
    problem = _problem(chain, obstacles, body)
    n = chain.n_joints
    q0 = data.draw(configurations(n))
    q1 = q0 + np.array(data.draw(st.lists(st.floats(-1.5, 1.5), min_size=n, max_size=n)))
    status, *_ = check_edge(problem, q0, q1, margin=0.0, end_known=end_known)
    if status is EdgeStatus.FREE:
        s = np.linspace(0.0, 1.0, 2001)[:, None]
        dense = world_clearance_np(problem, segments_np(chain, q0 + s * (q1 - q0)))
        assert np.all(dense > 0.0)


def test_a_folded_arm_is_a_self_collision_the_check_names() -> None:
    chain = Chain.unlimited(PAPER_DH, PAPER_EE, link_radius=0.05)
    problem = Problem(chain, np.zeros(7), np.zeros(3), 0.0, np.empty((0, 4)))
    q = np.radians([0, -90, 180, -90, 0, 90, 90])
    assert C.configuration_contact(problem, q).clearance > 0.0
    rng = np.random.default_rng(0)
    folded = next(
        x
        for x in rng.uniform(-np.pi, np.pi, (5000, 7))
        if (c := C.configuration_contact(problem, x)).what == "link" and c.clearance < -0.02
    )
    contact = C.configuration_contact(problem, folded)
    P = segments_np(chain, folded[None, :])
    assert float(pair_clearances_np(problem, P).min()) == pytest.approx(contact.clearance, abs=1e-12)
    status, *_ = check_edge(problem, q, folded)
    assert status is EdgeStatus.COLLISION


def test_the_cluttered_seed_5_rrt_connect_path_keeps_its_links_apart() -> None:
    """Without the self check this plan's goal configuration had links 2 and 4 overlapping by 8.5 mm."""
    result = sa.plan(
        ROOT / "scenarios" / "cluttered.yaml", seed=5, algorithm="rrt-connect", trajectory="none"
    )
    assert result.result.status.success and result.verification is not None and result.verification.passed
    assert result.verification.min_self_clearance is not None and result.verification.min_self_clearance > 0.0


@pytest.mark.parametrize("algorithm", list(PLANNERS))
def test_every_planner_keeps_clear_of_the_body(algorithm: str) -> None:
    """A box of the body across the paper arm's way: every planner's path is verified free of it."""
    loaded = sa.load_scenario(ROOT / "scenarios" / "xie2020_case2.yaml")
    base = loaded.to_problem()
    body = Shapes(boxes=box_row([-0.9, 1.2, 0.2], [0.6, 0.05, 0.6])[None, :])
    problem = Problem(base.chain, base.q_start, base.target, base.tolerance, base.obstacles, body=body)
    assert C.configuration_contact(problem, base.q_start).clearance > 0.0
    options = sa.PLANNERS[algorithm].options.build({"max_iterations": 20000})
    result = plan(problem, options, np.random.default_rng(3))
    assert result.status.success
    path = result.found_path(problem)
    verification = verify_path(problem, path.q, path.points)
    assert verification.passed, verification.failures
    assert verification.min_clearance > 0.0


def test_the_reported_least_clearance_is_below_every_dense_sample() -> None:
    """A long fast edge grazing a sphere for a long stretch (found in review): when refining the bound
    runs out of budget, the verifier keeps the coarser certified bound, never the least sample."""
    chain = Chain.unlimited([[0.0, 0.0, 0.0, 0.0], [5.0, 0.0, 0.0, 0.0]], [5.0, 0.0, 0.0, 0.0], 0.01)
    sphere = np.array([[0.02, 0.0, 1.0, 1.0 - 0.01 - 2e-4]])
    Q = np.array([[-1.2345678, 0.0], [3.7654322, 0.0]])
    target = chain.end_effector(Q[-1])
    problem = Problem(chain, Q[0], target, 0.01, sphere)
    verification = verify_path(problem, Q, points_np(chain, Q))
    assert verification.passed, verification.failures
    s = np.linspace(0.0, 1.0, 200_001)[:, None]
    dense = world_clearance_np(problem, segments_np(chain, Q[0] + s * (Q[1] - Q[0])))
    assert 0.0 < verification.min_clearance <= float(dense.min())


def test_a_problem_naming_a_link_the_arm_lacks_is_bad_input() -> None:
    chain = Chain.unlimited(PAPER_DH, PAPER_EE)
    for keys in ({"mounted_links": (7,)}, {"allowed_collisions": ((1, 9),)}, {"mounted_links": (-1,)}):
        with pytest.raises(InvalidInputError, match=r"must name links 0\.\.6"):
            Problem(chain, np.zeros(7), np.zeros(3), 0.02, np.empty((0, 4)), **keys)  # type: ignore[arg-type]
