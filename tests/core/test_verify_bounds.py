"""The verifier's speed bounds for a fixed base (`link_speed_bounds_np`, `pair_speed_bounds_np`): per link
and per link pair (in either link's frame), each a bound on finite differences of dense-sampled points and
distances, and the certified clearance of an edge never above a dense sample of it."""

from __future__ import annotations

from itertools import combinations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.verify.distances import segment_segment_distance_np
from spacearm_cli.core.verify.geometry import (
    certify_edge_parts_np,
    certify_pairs_np,
    clearance_parts_np,
    frames_np,
    link_speed_bounds_np,
    pair_speed_bounds_np,
    segments_np,
)
from spacearm_cli.core.world import Shapes
from tests.reference import edges

finite = {"allow_nan": False, "allow_infinity": False}
SAMPLES = 512
# Rounding only: finite differences over 1/SAMPLES of positions rounded to ~1e-16 m of a few metres.
REL, ABS = 1e-9, 1e-10


def dense_edge(chain: Chain, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
    """Frames (SAMPLES+1, N+1, 4, 4) at evenly spaced parameters of the edge q0 -> q1."""
    s = np.linspace(0.0, 1.0, SAMPLES + 1)
    return frames_np(chain, q0 + s[:, None] * (q1 - q0))


def fd_speed(x: np.ndarray) -> np.ndarray:
    """The largest finite-difference speed per unit s of points x (K, ..., 3): (...,)."""
    return (np.linalg.norm(np.diff(x, axis=0), axis=-1) * SAMPLES).max(axis=0)


def check_link_bounds(chain: Chain, q0: np.ndarray, q1: np.ndarray) -> None:
    """Every link's points, every link's points as every upstream and every downstream link sees them,
    and every pair's distance change no faster than the bounds."""
    n = chain.n_joints
    pairs = np.array(list(combinations(range(n), 2)), dtype=np.int64).reshape(-1, 2)
    F = dense_edge(chain, q0, q1)
    P = F[:, :, :3, 3]
    u, w = link_speed_bounds_np(chain, q1 - q0, pairs)
    by_i, by_j = pair_speed_bounds_np(chain, q1 - q0, pairs)
    np.testing.assert_array_equal(w, np.minimum(by_i, by_j))
    # Link k is the segment P[k]-P[k+1], rigid in DH frame k+1 (F[:, k]).
    segment = np.stack([P[:, :-1], (P[:, :-1] + P[:, 1:]) / 2, P[:, 1:]], axis=2)  # (K, N, 3, 3)
    assert np.all(fd_speed(segment).max(axis=1) <= u * (1 + REL) + ABS)
    for p, (i, j) in enumerate(pairs):
        R, o = F[:, i, :3, :3], F[:, i, :3, 3]
        seen = np.einsum("kba,kmb->kma", R, segment[:, j] - o[:, None, :])  # link j in link i's frame
        assert fd_speed(seen).max() <= by_i[p] * (1 + REL) + ABS, (i, j)
        R, o = F[:, j, :3, :3], F[:, j, :3, 3]
        seen = np.einsum("kba,kmb->kma", R, segment[:, i] - o[:, None, :])  # link i in link j's frame
        assert fd_speed(seen).max() <= by_j[p] * (1 + REL) + ABS, (i, j)
        d = segment_segment_distance_np(P[:, i], P[:, i + 1], P[:, j], P[:, j + 1])
        assert np.abs(np.diff(d)).max() * SAMPLES <= w[p] * (1 + REL) + ABS, (i, j)
    assert np.all(w <= u[pairs[:, 1]] * (1 + REL))  # never looser than link j's own speed


@settings(max_examples=80, deadline=None)
@given(edges(1, 8))
def test_link_speed_bounds_hold_on_random_edges(edge: tuple[Chain, np.ndarray, np.ndarray]) -> None:
    """Random arms (zero-length rows and on-axis offsets included), edges up to 1.5 rad a joint."""
    check_link_bounds(*edge)


def test_link_speed_bound_is_attained_by_a_straight_arm() -> None:
    """A straight planar arm (all z axes parallel) turning one joint: the far end of every link downstream
    of it moves at exactly the bound, so the bound cannot be lowered; a pair's bound is the lesser lever
    arm from the turning joint, to the far end of the downstream link or back to the near end of the
    upstream one (0.3 m a link)."""
    n = 5
    dh = np.array([[0.0 if k == 0 else 0.3, 0.0, 0.0, 0.0] for k in range(n)])
    unlimited = np.tile([-np.inf, np.inf], (n, 1))
    chain = Chain.from_dh(dh, np.array([0.3, 0.0, 0.0, 0.0]), np.full(n, 0.01), unlimited)
    pairs = np.array([[0, 3], [1, 4]], dtype=np.int64)
    for joint in range(n):
        dq = np.zeros(n)
        dq[joint] = 1e-3  # short enough that the far end's speed barely changes along the edge
        F = dense_edge(chain, np.zeros(n), dq)
        u, w = link_speed_bounds_np(chain, dq, pairs)
        speed = fd_speed(F[:, 1:, :3, 3])  # link k's far end
        np.testing.assert_allclose(speed, u, rtol=1e-6, atol=1e-15)
        i, j = pairs[:, 0], pairs[:, 1]
        lever = 0.3 * np.minimum(j + 1 - joint, joint - i)
        np.testing.assert_allclose(w, np.where((i < joint) & (joint <= j), 1e-3 * lever, 0.0), rtol=1e-12)


@st.composite
def scenes(draw: st.DrawFn) -> tuple[Problem, np.ndarray, np.ndarray]:
    """A random arm (3 to 7 joints) among random spheres and a body box, and an edge of it."""
    chain, q0, q1 = draw(edges(3, 7, step=0.8))
    m = draw(st.integers(1, 6))
    centres = draw(hnp.arrays(np.float64, (m, 3), elements=st.floats(-1.5, 1.5, **finite)))
    radii = draw(hnp.arrays(np.float64, (m, 1), elements=st.floats(0.01, 0.1, **finite)))
    box = np.zeros((1, 16))
    box[0, :3] = draw(hnp.arrays(np.float64, 3, elements=st.floats(-1.0, 1.0, **finite)))
    box[0, 3:12] = np.eye(3).ravel()
    box[0, 12:15] = draw(hnp.arrays(np.float64, 3, elements=st.floats(0.02, 0.2, **finite)))
    problem = Problem(
        chain, q0, np.zeros(3), 0.01, np.hstack([centres, radii]), body=Shapes(boxes=box, labels=("box",))
    )
    return problem, q0, q1


@settings(max_examples=60, deadline=None)
@given(scenes(), st.sampled_from([1e-4, np.inf]))
def test_certified_edge_bounds_are_below_every_dense_sample(
    scene: tuple[Problem, np.ndarray, np.ndarray], gap: float
) -> None:
    """Where an edge is certified free, its bounds (to everything, and between the links) never exceed
    the clearances at 2049 evenly spaced configurations of it."""
    problem, q0, q1 = scene
    chain = problem.chain
    free, bounds = certify_edge_parts_np(problem, q0, q1, gap=gap)
    s = np.linspace(0.0, 1.0, 2049)
    dense = clearance_parts_np(problem, segments_np(chain, q0 + s[:, None] * (q1 - q0)))
    if free:
        assert bounds[0] > 0.0
        assert bounds[0] <= dense[:, 0].min() + 1e-12
        assert bounds[1] <= dense[:, 1].min() + 1e-12
    if problem.pairs.shape[0]:
        certified, bound, _ = certify_pairs_np(problem, q0, q1)
        if certified:
            assert bound <= dense[:, 1].min() + 1e-12
