"""The verifier's geometry in numpy: forward kinematics (Eq. 2-3, over the general joint model of
`core.joints`), capsule distances (Eq. 10-11; compiled element by element in `distances`, the
verifier's own gufuncs) and certificates of straight joint-space edges by interval bounds and
bisection."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.verify.distances import (
    point_segment_distance,
    segment_box_distance,
    segment_segment_distance,
)
from spacearm_cli.core.verify.momentum import (
    base_twists_np,
    integrate_edge_np,
    point_speed_bounds_np,
    quat_matrices_np,
    rk4_step_np,
)
from spacearm_cli.core.world import Shapes


def frames_np(chain: Chain, Q: FloatArray) -> FloatArray:
    """``^0T_i`` (i = 1..N) and ``^0T_E`` for K configurations Q (K, N) [rad]: (K, N+1, 4, 4) (Eq. 3):
    ``T_i = T_{i−1} · O_i · RotZ(q_i)`` over the chain's fixed transforms O (`core.joints`)."""
    Q = np.atleast_2d(np.asarray(Q, dtype=np.float64))
    k = Q.shape[0]
    origins = chain.origins
    n = origins.shape[0] - 1
    turn = np.zeros((k, 4, 4))
    turn[:, 2, 2] = turn[:, 3, 3] = 1.0
    T = np.broadcast_to(np.eye(4), (k, 4, 4))
    out = np.empty((k, n + 1, 4, 4))
    for i in range(n + 1):
        T = T @ origins[i]
        if i < n:
            c, s = np.cos(Q[:, i]), np.sin(Q[:, i])
            turn[:, 0, 0], turn[:, 0, 1], turn[:, 1, 0], turn[:, 1, 1] = c, -s, s, c
            T = T @ turn
        out[:, i] = T
    return out


def points_np(chain: Chain, Q: FloatArray) -> FloatArray:
    """Joint origins and end-effector for K configurations: (K, N+1, 3) [m]."""
    return frames_np(chain, Q)[:, :, :3, 3]


def segments_of_frames_np(chain: Chain, F: FloatArray) -> FloatArray:
    """Each capsule's axis (K, C, 2, 3) [m], its end points placed by its link's frame in F (K, N+1, 4, 4)."""
    links = chain.capsule_links
    placed = F[:, links]  # (K, C, 4, 4): each capsule's link frame
    R, p = placed[..., :3, :3], placed[..., :3, 3]
    return np.einsum("kcab,ceb->kcea", R, chain.segments) + p[:, :, None, :]


def segments_np(chain: Chain, Q: FloatArray) -> FloatArray:
    """Each capsule's axis, its two end points, for K configurations Q (K, N): (K, C, 2, 3) [m]."""
    return segments_of_frames_np(chain, frames_np(chain, Q))


def link_reaches_np(chain: Chain) -> tuple[FloatArray, FloatArray]:
    """Constants of the chain bounding where each capsule's points are [m]: (C,) the farthest of its axis
    from its link i's joint origin o_i, and (C,) from o_{i+1} (the end-effector for link N); both hold in
    every configuration, since the axis is rigid in frame i (both are ℓ_i for a DH link)."""
    seg = chain.segments
    nxt = chain.origins[1:, :3, 3][chain.capsule_links]  # o_{i+1} in frame i, for each capsule
    near = np.linalg.norm(seg, axis=2).max(axis=1)
    far = np.linalg.norm(seg - nxt[:, None, :], axis=2).max(axis=1)
    return near, far


def clearance_np(S: FloatArray, radii: FloatArray, spheres: FloatArray) -> FloatArray:
    """Clearance of K configurations given their link segments S (K, N, 2, 3) to sphere obstacles (M, 4):
    (K,) [m], the paper's model alone (Eq. 8-12); +inf with no spheres."""
    if spheres.shape[0] == 0:
        return np.full(S.shape[0], np.inf)
    a = S[:, :, None, 0]
    b = S[:, :, None, 1]
    d = (
        point_segment_distance(spheres[None, None, :, :3], a, b)
        - radii[None, :, None]
        - spheres[None, None, :, 3]
    )
    return d.min(axis=(1, 2))


def _shapes_clearance_np(a: FloatArray, b: FloatArray, radii: FloatArray, shapes: Shapes) -> FloatArray:
    """Least clearance of each link segment a-b (K, N, 3) to `shapes`: (K, N) [m], +inf with none."""
    out = np.full(a.shape[:2], np.inf)
    a4, b4, r3 = a[:, :, None, :], b[:, :, None, :], radii[None, :, None]
    if shapes.spheres.shape[0]:
        sp = shapes.spheres[None, None]
        out = np.minimum(out, (point_segment_distance(sp[..., :3], a4, b4) - r3 - sp[..., 3]).min(axis=2))
    if shapes.capsules.shape[0]:
        cp = shapes.capsules[None, None]
        d = segment_segment_distance(a4, b4, cp[..., :3], cp[..., 3:6]) - r3 - cp[..., 6]
        out = np.minimum(out, d.min(axis=2))
    if shapes.boxes.shape[0]:
        bx = shapes.boxes[None, None]
        out = np.minimum(out, (segment_box_distance(a4, b4, bx) - r3 - bx[..., 15]).min(axis=2))
    return out


def world_clearance_np(problem: Problem, P_I: FloatArray, P_b: FloatArray | None = None) -> FloatArray:
    """Clearance of K configurations (K,) [m] to everything the problem knows: the obstacles (link
    segments P_I (K, N, 2, 3) in Σ_I, `segments_np`), the spacecraft's body (segments P_b in the base
    frame; P_I for a fixed base) for the links not mounted on it, and the checked link pairs."""
    return clearance_parts_np(problem, P_I, P_b)[:, 0]


def clearance_parts_np(problem: Problem, P_I: FloatArray, P_b: FloatArray | None = None) -> FloatArray:
    """(K, 2): `world_clearance_np`, and the least clearance between the checked link pairs (+inf if none)."""
    columns = clearance_columns_np(problem, P_I, P_b)
    return np.column_stack([columns.min(axis=1), columns[:, 2]])


def clearance_columns_np(problem: Problem, P_I: FloatArray, P_b: FloatArray | None = None) -> FloatArray:
    """(K, 3) [m]: the least clearance of K configurations to the obstacles (P_I), to the spacecraft's body
    (P_b, the links not mounted on it) and between the checked link pairs (P_b); +inf where none."""
    P_b = P_I if P_b is None else P_b
    radii = problem.chain.link_radii
    out = np.full((P_I.shape[0], 3), np.inf)
    out[:, 0] = _shapes_clearance_np(P_I[:, :, 0], P_I[:, :, 1], radii, problem.obstacles).min(axis=1)
    if len(problem.body):
        body = _shapes_clearance_np(P_b[:, :, 0], P_b[:, :, 1], radii, problem.body)
        body[:, _mounted(problem)] = np.inf
        out[:, 1] = body.min(axis=1)
    if problem.pairs.shape[0]:
        out[:, 2] = pair_clearances_np(problem, P_b).min(axis=1)
    return out


def _mounted(problem: Problem) -> NDArray[np.bool_]:
    """(C,) bool: the capsules of the links mounted on the spacecraft's body (never checked against it)."""
    return np.isin(problem.chain.capsule_links, list(problem.mounted_links))


def pair_clearances_np(problem: Problem, P: FloatArray) -> FloatArray:
    """Clearance (K, P) [m] of each checked capsule pair (`problem.pairs`) in K configurations, their
    capsule axes P (K, C, 2, 3)."""
    radii = problem.chain.link_radii
    i, j = problem.pairs[:, 0], problem.pairs[:, 1]
    return segment_segment_distance(P[:, i, 0], P[:, i, 1], P[:, j, 0], P[:, j, 1]) - radii[i] - radii[j]


# `certify_np` refines an edge until its certified lower bound on the clearance is within BOUND_GAP [m]
# or BOUND_FRACTION of the least clearance it evaluated (the larger), so that a path's reported minimum
# is a near-tight lower bound. A first-order bound converges slowly (the intervals it must split near a
# minimum grow as the inverse square root of the gap), so tighter costs seconds per path.
BOUND_GAP = 1e-4
BOUND_FRACTION = 0.01


def certify_np(
    clear: Callable[[FloatArray], FloatArray],
    speed: float,
    grid: int = 64,
    max_rounds: int = 60,
    max_evaluations: int = 100_000,
    gap: float = BOUND_GAP,
) -> tuple[bool, float]:
    """Certify clearance > 0 on s in [0, 1] for a clearance function moving at most `speed` m per unit s;
    returns (free, lower bound [m]). `certify_columns_np` with one column: see there."""
    free, bounds = certify_columns_np(
        lambda s: clear(s)[:, None], speed, grid, max_rounds, max_evaluations, gap
    )
    return free, float(bounds[0])


def certify_columns_np(
    clear: Callable[[FloatArray], FloatArray],
    speed: float | FloatArray,
    grid: int = 64,
    max_rounds: int = 60,
    max_evaluations: int = 100_000,
    gap: float | FloatArray = BOUND_GAP,
    decide: int = 1,
    cap: float = np.inf,
) -> tuple[bool, FloatArray]:
    """Certify clearance > 0 on s in [0, 1], and bound each of several clearances along the way.

    `clear(s)` gives (K, C) clearances, column j moving at most `speed` (one for all, or (C,)) m per unit
    s; the first `decide` columns decide (all must stay positive), the others, such as the links'
    clearance to each other, are only bounded. Between two evaluated parameters s_a < s_b a clearance is
    at least ``max(c_a − B (s − s_a), c_b − B (s_b − s))``, whose least value is ``(c_a + c_b − B (s_b −
    s_a)) / 2``: the interval is certified when that is positive for every deciding column. Intervals are
    halved (all at once, in batches) until each is certified with bounds within `gap` [m] (or
    `BOUND_FRACTION`, the larger) of each column's least evaluated clearance, a deciding clearance <= 0
    is found (a collision), or `max_rounds` halvings or `max_evaluations` configurations did not settle
    it (an edge grazing an obstacle; not free unless every interval is certified). The deciding columns
    are tightened together, towards their least (the clearance to everything), or only towards `cap` if
    that is lower (a clearance known elsewhere on the path: the path's least bound cannot exceed it, so
    bounds above it need no tightening). `gap` may be one per column (``inf``: that column only bounded,
    not tightened). Returns (free, the certified lower bound of each column along the edge [m]; when not
    free, the least clearances found).
    """
    s = np.linspace(0.0, 1.0, grid + 1)
    c = clear(s)
    speeds = np.broadcast_to(np.asarray(speed, dtype=np.float64), (c.shape[1],))
    lowest = c.min(axis=0)
    if lowest[:decide].min() <= 0.0:
        return False, lowest
    lo, hi, c_lo, c_hi = s[:-1], s[1:], c[:-1], c[1:]
    settled = np.full(c.shape[1], np.inf)  # the least bounds of the intervals already settled
    evaluated = s.shape[0]
    for _ in range(max_rounds):
        bound = (c_lo + c_hi - speeds * (hi - lo)[:, None]) / 2
        least = lowest.copy()
        least[:decide] = min(float(lowest[:decide].min()), cap)
        with np.errstate(invalid="ignore"):  # inf - inf where a column has nothing to clear
            floor = np.where(np.isfinite(least), least - np.maximum(gap, BOUND_FRACTION * least), -np.inf)
        open_ = (bound[:, :decide] <= 0.0).any(axis=1) | (bound < floor).any(axis=1)
        if (~open_).any():
            settled = np.minimum(settled, bound[~open_].min(axis=0))
        if not open_.any():
            return True, settled
        lo, hi, c_lo, c_hi = lo[open_], hi[open_], c_lo[open_], c_hi[open_]
        evaluated += lo.shape[0]
        if evaluated > max_evaluations:
            break
        mid = (lo + hi) / 2
        c_mid = clear(mid)
        lowest = np.minimum(lowest, c_mid.min(axis=0))
        if lowest[:decide].min() <= 0.0:
            return False, lowest
        lo, hi = np.concatenate([lo, mid]), np.concatenate([mid, hi])
        c_lo, c_hi = np.concatenate([c_lo, c_mid]), np.concatenate([c_mid, c_hi])
    bound = (c_lo + c_hi - speeds * (hi - lo)[:, None]) / 2
    if (bound[:, :decide] > 0.0).all():  # certified, only not as tight as asked
        return True, np.minimum(settled, bound.min(axis=0))
    return False, lowest


def link_speed_bounds_np(
    chain: Chain, dq: FloatArray, pairs: NDArray[np.int64]
) -> tuple[FloatArray, FloatArray]:
    """Proven bounds on how fast a fixed-base arm's capsules move along any straight edge q0 -> q0 + dq,
    per unit of the edge parameter s: (each capsule axis's largest point speed (C,) [m], each capsule
    pair (c, d) of `pairs` (P, 2), on links i < j: the largest speed of a point of d as link i sees it
    (P,) [m]).

    Only constants of the chain are used: the distances ℓ_k = |o_{k+1} − o_k| of consecutive joint
    origins, and how far each capsule's axis reaches from its link's joint origin o_i (`link_reaches_np`,
    e_c); a capsule is rigid in its link's frame i, which joint i turns about its axis through o_i.

    - A point x of capsule c on link i moves at ``ẋ = Σ_{k≤i} Δq_k z_k × (x − o_k)``, and ``|x − o_k| ≤
      ℓ_k + … + ℓ_{i−1} + e_c``, so ``|ẋ| ≤ u_c = Σ_{k≤i} |Δq_k| (ℓ_k + … + ℓ_{i−1} + e_c)``. A distance
      from the capsule to a fixed shape is 1-Lipschitz in the motion of its points, so it changes at most
      u_c.
    - In frame i (rigidly attached to link i, turned by joints 1..i), joints 1..i move nothing of link
      j > i, so x on capsule d of link j moves there at ``Σ_{i<k≤j} Δq_k z_k × (x − o_k)``, at most
      ``w_cd = Σ_{i<k≤j} |Δq_k| (ℓ_k + … + ℓ_{j−1} + e_d)``. The distance of two segments does not change
      under a rigid motion of both, so it equals their distance in frame i, where link i stands still:
      it changes at most w_cd.

    Each step is a triangle inequality, so the bounds hold in every configuration along the edge.
    """
    ell = np.linalg.norm(chain.origins[1:-1, :3, 3], axis=1)  # ℓ_k, k = 1..N−1
    e, _ = link_reaches_np(chain)
    links = chain.capsule_links
    cum = np.concatenate([[0.0], np.cumsum(ell)])  # chain length from o_1 to o_1..o_N
    adq = np.abs(np.asarray(dq, dtype=np.float64))
    k = np.arange(cum.shape[0])
    # [c, k]: joint k's share of capsule c's speed, |Δq_k| × the chain length from o_k to its far end.
    far = cum[links] + e
    share = np.where(k[None, :] <= links[:, None], adq[None, :] * (far[:, None] - cum[None, :]), 0.0)
    u = share.sum(axis=1)
    i, j = links[pairs[:, 0]], links[pairs[:, 1]]
    moving = (k[None, :] > i[:, None]) & (k[None, :] <= j[:, None])  # [pair, k]: joint k moves d in frame i
    w = np.where(moving, share[pairs[:, 1]], 0.0).sum(axis=1)
    return u, w


def link_clearances_np(problem: Problem, P: FloatArray) -> FloatArray:
    """(K, C + P) [m] for K configurations of a fixed base (capsule axes P (K, C, 2, 3)): each capsule's
    least clearance to the obstacles and the body (+inf for none; the body not for the mounted links'),
    then each checked capsule pair's clearance."""
    radii = problem.chain.link_radii
    links = _shapes_clearance_np(P[:, :, 0], P[:, :, 1], radii, problem.obstacles)
    if len(problem.body):
        body = _shapes_clearance_np(P[:, :, 0], P[:, :, 1], radii, problem.body)
        body[:, _mounted(problem)] = np.inf
        links = np.minimum(links, body)
    if not problem.pairs.shape[0]:
        return links
    return np.concatenate([links, pair_clearances_np(problem, P)], axis=1)


def certify_edge_np(
    problem: Problem, q0: FloatArray, q1: FloatArray, gap: float = BOUND_GAP
) -> tuple[bool, float]:
    """Certify the straight joint-space edge q0 -> q1 (fixed base) against everything `world_clearance_np`
    checks; returns (free, lower bound on the clearance along it [m]; see `certify_edge_parts_np`)."""
    free, bounds = certify_edge_parts_np(problem, q0, q1, gap)
    return free, float(bounds[0])


def certify_edge_parts_np(
    problem: Problem, q0: FloatArray, q1: FloatArray, gap: float | FloatArray = BOUND_GAP
) -> tuple[bool, FloatArray]:
    """Certify the edge q0 -> q1 (fixed base); returns (free, lower bounds [m] along it of the clearance to
    everything and of the links' clearance to each other, +inf without pairs), within `gap` (one, or one
    for each) of the least evaluated (`certify_columns_np`).

    Each link's clearance to the obstacles and the body, and each pair's clearance, is a column of its own
    with its own proven speed (`link_speed_bounds_np`): the clearance to everything is their least, and
    a least of lower bounds is a lower bound. So a link far from everything, or barely moving, is settled
    at once, and only the columns near the least clearance are refined (one speed for the whole arm held
    every column to the fastest link's). One more column, the pairs' least at the largest pair speed and
    not deciding, tightens the pairs' bound by its own `gap`.
    """
    chain = problem.chain
    n, m = chain.link_radii.shape[0], problem.pairs.shape[0]
    u, w = link_speed_bounds_np(chain, q1 - q0, problem.pairs)
    speeds = np.concatenate([u, w, [float(w.max()) if m else 0.0]])
    g = np.broadcast_to(np.asarray(gap, dtype=np.float64), (2,))
    gaps = np.concatenate([np.full(n + m, g[0]), [g[1]]])

    def clear(s: FloatArray) -> FloatArray:
        c = link_clearances_np(problem, segments_np(chain, q0 + s[:, None] * (q1 - q0)))
        return np.column_stack([c, c[:, n:].min(axis=1, initial=np.inf)])

    free, bounds = certify_columns_np(clear, speeds, gap=gaps, decide=n + m)
    pairs = max(float(bounds[n : n + m].min(initial=np.inf)), float(bounds[-1]))
    return free, np.array([float(bounds[: n + m].min()), pairs])


def certify_pairs_np(problem: Problem, q0: FloatArray, q1: FloatArray) -> tuple[bool, float, tuple[int, int]]:
    """The links' least clearance to each other along q0 -> q1: (certified, a lower bound within
    `BOUND_GAP` (or `BOUND_FRACTION`) of the least evaluated when certified, the pair (0-based) closest at
    65 evenly spaced configurations, as links). Each capsule pair is a column with its own speed
    (`link_speed_bounds_np`)."""
    chain = problem.chain
    m = problem.pairs.shape[0]
    _, w = link_speed_bounds_np(chain, q1 - q0, problem.pairs)

    def per_pair(s: FloatArray) -> FloatArray:
        return pair_clearances_np(problem, segments_np(chain, q0 + s[:, None] * (q1 - q0)))

    free, bounds = certify_columns_np(per_pair, w, decide=m)
    c, d = problem.pairs[int(np.argmin(per_pair(np.linspace(0.0, 1.0, 65)).min(axis=0)))]
    return free, float(bounds.min()), (int(chain.capsule_links[c]), int(chain.capsule_links[d]))


def place_np(P_b: FloatArray, quats: FloatArray, r_b: FloatArray) -> FloatArray:
    """Base-frame points P_b (K, ..., 3) into Σ_I by K base poses: ``R_b x + r_b`` (K, ..., 3) [m]."""
    flat = P_b.reshape(P_b.shape[0], -1, 3)
    placed = np.einsum("kab,kmb->kma", quat_matrices_np(quats), flat) + r_b[:, None, :]
    return placed.reshape(P_b.shape)


def certify_floating_edge_np(
    problem: Problem,
    q0: FloatArray,
    q1: FloatArray,
    quat0: FloatArray,
    r0: FloatArray,
    steps: int = 32,
    gap: float = BOUND_GAP,
    cap: float = np.inf,
) -> tuple[bool, FloatArray, FloatArray]:
    """Certify an edge of a free-floating arm: obstacles fixed in Σ_I, the body and the links in the base
    frame; the base re-integrated here ([Free-floating base](docs/free-floating.md#verification)).

    The base pose is integrated with numpy RK4 (`steps` steps, numpy FK and momentum, Eq. 6-7), and every
    parameter s the bisection evaluates gets its pose from that integration too: one RK4 step of the
    exact length from the grid node below s, with the base twist evaluated at s and half-way (not an
    interpolation between nodes, whose error of order h² times the pose's second derivative exceeds the
    clearance margin when the base turns fast). The speed bounds are proven
    (`momentum.point_speed_bounds_np`) and one per clearance: in Σ_I, against the obstacles, a point of
    link i moves at most ``|ω| D_i + Σ m_k C_k / M + u_i`` per unit s; relative to the body at most u_i;
    links i and j relative to each other at most u_i + u_j. What is certified is the motion as
    integrated; the exact motion differs from it by the integration's error, which `verify_path` measures
    against the planner's coarser one. Returns (free, lower bounds [m] of the clearance to everything,
    within `gap` of the least evaluated or of `cap` (`certify_columns_np`), and of the links' to each
    other, only bounded, as
    `certify_edge_parts_np`'s; end pose (7,)).
    """
    chain = problem.chain
    assert problem.mass is not None
    mass = problem.mass
    quats, pos, twist = integrate_edge_np(chain, mass, q0, q1, quat0, r0, steps, frames_np)
    inertial, relative = point_speed_bounds_np(chain, link_reaches_np(chain), mass, q1 - q0)
    unmounted = relative[~_mounted(problem)]
    pairs = problem.pairs
    speeds = np.array(
        [
            inertial,
            float(unmounted.max()) if unmounted.size else 0.0,
            float(np.max(relative[pairs[:, 0]] + relative[pairs[:, 1]])) if pairs.shape[0] else 0.0,
        ]
    )

    def clear(s: FloatArray) -> FloatArray:
        qt, rb, P_b = floating_poses_np(problem, q0, q1, quats, pos, twist, s)
        return clearance_columns_np(problem, place_np(P_b, qt, rb), P_b)

    free, bounds = certify_columns_np(clear, speeds, gap=gap, decide=3, cap=cap)
    return free, np.array([bounds.min(), bounds[2]]), np.concatenate([quats[-1], pos[-1]])


def floating_poses_np(
    problem: Problem,
    q0: FloatArray,
    q1: FloatArray,
    quats: FloatArray,
    pos: FloatArray,
    twist: FloatArray,
    s: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Base poses and base-frame link segments at parameters s (K,) of the edge q0 -> q1, from its RK4
    grid (`integrate_edge_np`'s quats, r_b and node twists at s = k/steps): one RK4 step from the node
    below each s, of the remaining length. Returns quats (K, 4), r_b (K, 3), segments (K, N, 2, 3) [m]."""
    chain, mass = problem.chain, problem.mass
    assert mass is not None
    steps = quats.shape[0] - 1
    s = np.asarray(s, dtype=np.float64)
    k = np.clip(np.floor(s * steps).astype(np.int64), 0, steps - 1)
    h = s - k / steps
    dq = q1 - q0
    F_s = frames_np(chain, q0 + s[:, None] * dq)
    F_m = frames_np(chain, q0 + (k / steps + h / 2)[:, None] * dq)
    t_m = base_twists_np(mass, F_m, dq)
    t_s = base_twists_np(mass, F_s, dq)
    qt, rb = rk4_step_np(quats[k], pos[k], twist[k], t_m, t_s, h)
    return qt, rb, segments_of_frames_np(chain, F_s)
