"""Capsule-sphere distances against Eq. 10-11 and dense sampling, and the certified edge check
against dense sampling of the continuous motion."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, event, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from spacearm_cli.core import collision as C
from spacearm_cli.core import edges as E
from spacearm_cli.core.edges import EdgeStatus
from spacearm_cli.core.types import Chain
from spacearm_cli.core.verify.distances import point_segment_distance_np as segment_distance_np
from spacearm_cli.core.verify.geometry import certify_edge_np
from tests.reference import (
    PAPER_OBSTACLES,
    PAPER_Q_START,
    chains,
    configurations,
    finite,
    paper_chain,
    problem_of,
    ref_clearance,
    ref_dense_edge_clearance,
    ref_points,
    ref_segment_distance,
)

SETTINGS = settings(max_examples=200, deadline=None)
points3 = hnp.arrays(np.float64, 3, elements=st.floats(-2, 2, **finite))


@SETTINGS
@given(points3, points3, points3)
def test_segment_distance_matches_eq10_eq11_and_sampling(c: np.ndarray, a: np.ndarray, b: np.ndarray) -> None:
    d = C.point_segment_distance(c, a, b)
    assert np.isclose(d, ref_segment_distance(c, a, b), atol=1e-9)
    t = np.linspace(0, 1, 4001)[:, None]
    sampled = np.linalg.norm(a + t * (b - a) - c, axis=1).min()
    # The exact distance is never above any sampled point's, and within the sampling step of the best one.
    assert d <= sampled + 1e-12
    assert d >= sampled - np.linalg.norm(b - a) / 4000 - 1e-12


@SETTINGS
@given(points3, points3, points3, hnp.arrays(np.float64, 3, elements=st.floats(-3, 3, **finite)), st.data())
def test_segment_distance_symmetric_and_rigid_invariant(c, a, b, shift, data) -> None:
    d = C.point_segment_distance(c, a, b)
    assert np.isclose(d, C.point_segment_distance(c, b, a), atol=1e-12)
    axis = data.draw(hnp.arrays(np.float64, 3, elements=st.floats(-1, 1, **finite)))
    assume(np.linalg.norm(axis) > 1e-3)
    angle = data.draw(st.floats(-np.pi, np.pi, **finite))
    k = axis / np.linalg.norm(axis)
    Kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    R = np.eye(3) + np.sin(angle) * Kx + (1 - np.cos(angle)) * Kx @ Kx
    moved = [R @ v + shift for v in (c, a, b)]
    assert np.isclose(C.point_segment_distance(*moved), d, atol=1e-9)


def test_paper_start_clearance_by_hand() -> None:
    # Link 5 runs from (-0.43, 1.51, 0.43) to (-0.86, 1.51, 0.43); obstacle 3 is at (-0.5, 1.5, 0.3),
    # so the foot of the perpendicular is inside the link at distance sqrt(0.01^2 + 0.13^2).
    c, link, obstacle = C.configuration_clearance(paper_chain(), PAPER_OBSTACLES, PAPER_Q_START)
    assert (link, obstacle) == (4, 2)
    assert np.isclose(c, np.hypot(0.01, 0.13) - 0.01 - 0.1, atol=1e-12)


def test_no_obstacles_means_infinite_clearance() -> None:
    c, link, obstacle = C.configuration_clearance(paper_chain(), np.empty((0, 4)), PAPER_Q_START)
    assert c == np.inf and link == -1 and obstacle == -1
    status, *_ = E.check_edge(problem_of(paper_chain(), np.empty((0, 4))), PAPER_Q_START, PAPER_Q_START + 1.0)
    assert status is EdgeStatus.FREE


def test_the_verifiers_distance_to_a_vanishing_segment_is_exact() -> None:
    """A 3.6e-160 m segment 0.375 m from a point (found by hypothesis, when the verifier divided by the
    square root of a subnormal |ab|²): the distance is 0.375 m."""
    a = np.array([0.0, 0.0, 0.375])
    b = np.array([0.0, -3.566e-160, 0.375])
    assert float(segment_distance_np(np.zeros(3), a, b)) == pytest.approx(0.375, rel=1e-12)


@SETTINGS
@given(st.data())
def test_clearance_matches_reference(data: st.DataObject) -> None:
    chain = data.draw(chains())
    q = data.draw(configurations(chain.n_joints))
    m = data.draw(st.integers(1, 6))
    obstacles = np.column_stack(
        [
            data.draw(hnp.arrays(np.float64, (m, 3), elements=st.floats(-2, 2, **finite))),
            data.draw(hnp.arrays(np.float64, m, elements=st.floats(0.01, 0.5, **finite))),
        ]
    )
    c, link, obstacle = C.configuration_clearance(chain, obstacles, q)
    pts = ref_points(chain.dh, chain.ee, q)
    assert np.isclose(c, ref_clearance(pts, chain.link_radii, obstacles), atol=1e-9)
    pair = ref_segment_distance(obstacles[obstacle, :3], pts[link], pts[link + 1])
    assert np.isclose(c, pair - chain.link_radii[link] - obstacles[obstacle, 3], atol=1e-9)


@SETTINGS
@given(st.data())
def test_motion_bound_holds(data: st.DataObject) -> None:
    """No sampled point of link i moves farther than h · sum_j W[i, j] |dq_j| for a joint step h·dq."""
    chain = data.draw(chains())
    n = chain.n_joints
    q = data.draw(configurations(n))
    dq = data.draw(configurations(n))
    W = chain.arrays.motion_bound
    t = np.linspace(0, 1, 11)[:, None]
    for h in (1e-3, 0.1, 1.0):
        p0 = ref_points(chain.dh, chain.ee, q)
        p1 = ref_points(chain.dh, chain.ee, q + h * dq)
        for i in range(n):
            moved = np.linalg.norm(
                (p1[i] + t * (p1[i + 1] - p1[i])) - (p0[i] + t * (p0[i + 1] - p0[i])), axis=1
            )
            assert moved.max() <= h * W[i] @ np.abs(dq) + 1e-12


@st.composite
def near_miss_edges(draw: st.DrawFn) -> tuple[Chain, np.ndarray, np.ndarray, np.ndarray]:
    """A random arm, edge and obstacles placed close to the swept links, so that edges collide or
    barely miss in about equal measure."""
    chain = draw(chains(min_joints=1, max_joints=7))
    n = chain.n_joints
    q0 = draw(configurations(n))
    q1 = q0 + draw(hnp.arrays(np.float64, n, elements=st.floats(-1.5, 1.5, **finite)))
    m = draw(st.integers(1, 4))
    obstacles = []
    for _ in range(m):
        s = draw(st.floats(0, 1, **finite))
        link = draw(st.integers(0, n - 1))
        t = draw(st.floats(0, 1, **finite))
        pts = ref_points(chain.dh, chain.ee, q0 + s * (q1 - q0))
        on_link = pts[link] + t * (pts[link + 1] - pts[link])
        direction = draw(hnp.arrays(np.float64, 3, elements=st.floats(-1, 1, **finite)))
        offset = draw(st.floats(0.0, 0.3, **finite))
        r = draw(st.floats(0.02, 0.2, **finite))
        norm = np.linalg.norm(direction)
        centre = on_link + (direction / norm * (r + chain.link_radii[link] + offset) if norm > 1e-6 else 0.0)
        obstacles.append([*centre, r])
    return chain, np.array(obstacles), q0, q1


@pytest.mark.slow
@settings(max_examples=300, deadline=None)
@given(near_miss_edges())
def test_edge_check_never_passes_an_edge_that_dense_sampling_finds_colliding(case) -> None:
    chain, obstacles, q0, q1 = case
    status, s, min_c, steps = E.check_edge(problem_of(chain, obstacles), q0, q1, margin=1e-4)
    dense = ref_dense_edge_clearance(chain, obstacles, q0, q1)
    event(f"{status.name}, sampled {'collision' if dense.min() <= 0 else 'free'}")
    if status is EdgeStatus.FREE:
        assert dense.min() > 0.0, f"certified free but sampled clearance {dense.min():.3g} m"
        # Both end configurations are among the visited ones, and every visited clearance was positive.
        assert s == 1.0 and 0.0 < min_c <= min(dense[0], dense[-1]) + 1e-12
    elif status is EdgeStatus.COLLISION:
        # The witness is real: the configuration where it stopped is within the margin.
        witness = ref_clearance(
            ref_points(chain.dh, chain.ee, q0 + s * (q1 - q0)), chain.link_radii, obstacles
        )
        assert witness <= 1e-4 + 1e-9
    else:
        raise AssertionError(f"undecided after {steps} steps")
    # Not uselessly conservative: an edge with a comfortable sampled clearance is certified.
    if dense.min() > 0.01:
        assert status is EdgeStatus.FREE
    # The verifier's independent numpy certification obeys the same two rules.
    free_np, lowest_np = certify_edge_np(problem_of(chain, obstacles), q0, q1)
    if free_np:
        assert dense.min() > 0.0
    if dense.min() > 0.01:
        assert free_np
    assert lowest_np <= min(dense[0], dense[-1]) + 1e-12


def test_edge_check_catches_tunnelling_between_free_end_points() -> None:
    # A 1-link arm of length 1 along x swinging half a turn about z: both end configurations are far
    # from the obstacle at (0, 1, 0), the middle of the motion goes right through it.
    chain = Chain.unlimited([[0.0, 0.0, 0.0, 0.0]], [1.0, 0.0, 0.0, 0.0], link_radius=0.01)
    obstacles = np.array([[0.0, 0.8, 0.0, 0.05]])
    q0, q1 = np.array([0.0]), np.array([np.pi])
    for q in (q0, q1):
        assert C.configuration_clearance(chain, obstacles, q)[0] > 0.5
    status, s, _, _ = E.check_edge(problem_of(chain, obstacles), q0, q1)
    assert status is EdgeStatus.COLLISION
    assert 0.3 < s < 0.5  # stops on the way in, before the middle of the motion
    # Knowing the (free) end configuration's clearance certifies only the motion near it.
    status, s, _, _ = E.check_edge(problem_of(chain, obstacles), q0, q1, end_known=True)
    assert status is EdgeStatus.COLLISION and 0.3 < s < 0.5
    # A coarse resolution check would have missed it: 0.3 rad per sample sweeps 0.24 m at 0.8 m.
    coarse = ref_dense_edge_clearance(chain, obstacles, q0, q1, samples=12)
    assert coarse.min() > 0


def test_paper_arm_edges_agree_with_dense_sampling_in_few_steps() -> None:
    # Small joint steps from the paper's start (2 cm from obstacle 3): the verdict matches dense sampling
    # wherever sampling is clear-cut, and the advancement needs few configurations.
    chain = paper_chain()
    rng = np.random.default_rng(11)
    verdicts = []
    for _ in range(40):
        q1 = PAPER_Q_START + rng.normal(0.0, 0.1, 7)
        status, _, _, steps = E.check_edge(problem_of(chain, PAPER_OBSTACLES), PAPER_Q_START, q1)
        known, _, _, known_steps = E.check_edge(
            problem_of(chain, PAPER_OBSTACLES), PAPER_Q_START, q1, end_known=True
        )
        dense = ref_dense_edge_clearance(chain, PAPER_OBSTACLES, PAPER_Q_START, q1).min()
        if dense <= 0.0:
            assert status is EdgeStatus.COLLISION and known is EdgeStatus.COLLISION
        elif dense > 1e-3:
            assert status is EdgeStatus.FREE and steps < 1000
            assert known is EdgeStatus.FREE and known_steps < steps  # the end is not evaluated again
        verdicts.append(status)
    assert EdgeStatus.FREE in verdicts and EdgeStatus.COLLISION in verdicts  # both kinds were exercised
