"""The verifier's geometry in numpy: forward kinematics (Eq. 2-3, over the general joint model of
`core.joints`), capsule distances (Eq. 10-11; compiled element by element in `distances`, the
verifier's own gufuncs) and certificates of straight joint-space edges by interval bounds and
bisection. These are the references (`NUMPY`) of the compiled certificates that `verify_path` runs
(`compiled.COMPILED`), written so that those can repeat their arithmetic (sums in index order)."""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.verify.distances import (
    _CORNERS,
    _EDGES,
    point_segment_distance,
    segment_box_distance,
    segment_segment_distance,
)
from spacearm_cli.core.verify.momentum import (
    SpeedConstants,
    base_speeds_np,
    base_twists_np,
    body_speed_bounds_np,
    capsule_speed_constants_np,
    integrate_edge_np,
    quat_matrices_np,
    rk4_step_np,
)
from spacearm_cli.core.world import Shapes


def frames_np(chain: Chain, Q: FloatArray) -> FloatArray:
    """``^0T_i`` (i = 1..N) and ``^0T_E`` for K configurations Q (K, N) [rad]: (K, N+1, 4, 4) (Eq. 3):
    ``T_i = T_{i−1} · O_i · RotZ(q_i)`` over the chain's fixed transforms O (`core.joints`).

    The products are written out, each entry's sum in the order of the matrix index (not `@`, whose BLAS
    kernels fuse and reorder), so that the compiled forward kinematics (`compiled`) repeats them to the
    last bit; the fixed transforms' bottom rows are [0, 0, 0, 1], so only the top three rows are formed."""
    Q = np.atleast_2d(np.asarray(Q, dtype=np.float64))
    k = Q.shape[0]
    origins = chain.origins
    n = origins.shape[0] - 1
    c, s = np.cos(Q), np.sin(Q)
    out = np.zeros((k, n + 1, 4, 4))
    out[:, :, 3, 3] = 1.0
    T = np.array(np.broadcast_to(origins[0, :3], (k, 3, 4)))  # (K, 3, 4): rows 0-2 of T_0 · O_0
    for i in range(n + 1):
        if i:
            Oi = origins[i]
            p = T[:, :, 3].copy()
            T = T[:, :, 0, None] * Oi[0] + T[:, :, 1, None] * Oi[1] + T[:, :, 2, None] * Oi[2]
            T[:, :, 3] += p
        if i < n:  # · RotZ(q_i): only columns 0 and 1 change
            t0, t1 = T[:, :, 0].copy(), T[:, :, 1].copy()
            T[:, :, 0] = t0 * c[:, i, None] + t1 * s[:, i, None]
            T[:, :, 1] = t1 * c[:, i, None] - t0 * s[:, i, None]
        out[:, i, :3] = T
    return out


def points_np(chain: Chain, Q: FloatArray) -> FloatArray:
    """Joint origins and end-effector for K configurations: (K, N+1, 3) [m]."""
    return frames_np(chain, Q)[:, :, :3, 3]


def segments_of_frames_np(chain: Chain, F: FloatArray) -> FloatArray:
    """Each capsule's axis (K, C, 2, 3) [m], its end points placed by its link's frame in F (K, N+1, 4, 4):
    ``R x + p``, the sum written out in index order (as `frames_np`, for the compiled twin)."""
    placed = F[:, chain.capsule_links][:, :, None]  # (K, C, 1, 4, 4): each capsule's link frame
    x = chain.segments[None, :, :, None, :]  # (1, C, 2, 1, 3)
    R = placed[..., :3, :3]
    return R[..., 0] * x[..., 0] + R[..., 1] * x[..., 1] + R[..., 2] * x[..., 2] + placed[..., :3, 3]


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


def body_extremes_np(body: Shapes) -> tuple[FloatArray, FloatArray]:
    """Each body shape's extreme points (B, 8, 3) [m], its own frame's (a sphere's centre and a capsule's
    two ends repeated to 8, a box's corners), and its radius (B,) (a box's rounding): the shape is the
    points within the radius of their convex hull."""
    out, radius = [], []
    for row in body.spheres:
        out.append(np.repeat(row[None, :3], 8, axis=0))
        radius.append(row[3])
    for row in body.capsules:
        out.append(np.repeat(row[None, :6].reshape(2, 3), 4, axis=0))
        radius.append(row[6])
    for row in body.boxes:
        out.append(box_corners_np(row))
        radius.append(row[15])
    return np.array(out, dtype=np.float64).reshape(-1, 8, 3), np.array(radius, dtype=np.float64)


def box_corners_np(box: FloatArray) -> FloatArray:
    """The 8 corners (..., 8, 3) [m] of boxes (..., 16), in the order of `distances._CORNERS`: ``c + R (±h)``,
    the sum written out in index order."""
    local = _CORNERS * box[..., None, 12:15]  # (..., 8, 3)
    R = box[..., None, 3:12].reshape(*box.shape[:-1], 1, 3, 3)
    return (
        R[..., 0] * local[..., 0, None]
        + R[..., 1] * local[..., 1, None]
        + R[..., 2] * local[..., 2, None]
        + box[..., None, :3]
    )


def placed_body_np(
    body: Shapes, quats: FloatArray, r_b: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The body's shapes (base frame) placed in Σ_I by K base poses: spheres (K, S, 4), capsules (K, C, 7),
    boxes (K, B, 16) [m] (a box's axes turned by the attitude: ``R_b R_box``)."""
    R = quat_matrices_np(quats)  # (K, 3, 3)
    k = quats.shape[0]

    def place(x: FloatArray) -> FloatArray:  # (M, 3) points -> (K, M, 3), summed in index order
        return (
            R[:, None, :, 0] * x[None, :, 0, None]
            + R[:, None, :, 1] * x[None, :, 1, None]
            + R[:, None, :, 2] * x[None, :, 2, None]
            + r_b[:, None, :]
        )

    spheres = np.empty((k, body.spheres.shape[0], 4))
    spheres[..., :3] = place(body.spheres[:, :3])
    spheres[..., 3] = body.spheres[:, 3]
    capsules = np.empty((k, body.capsules.shape[0], 7))
    capsules[..., :3] = place(body.capsules[:, :3])
    capsules[..., 3:6] = place(body.capsules[:, 3:6])
    capsules[..., 6] = body.capsules[:, 6]
    boxes = np.empty((k, body.boxes.shape[0], 16))
    boxes[..., :3] = place(body.boxes[:, :3])
    axes = body.boxes[:, 3:12].reshape(-1, 3, 3)  # (B, 3, 3)
    turned = (
        R[:, None, :, 0, None] * axes[None, :, None, 0]
        + R[:, None, :, 1, None] * axes[None, :, None, 1]
        + R[:, None, :, 2, None] * axes[None, :, None, 2]
    )
    boxes[..., 3:12] = turned.reshape(k, -1, 9)
    boxes[..., 12:] = body.boxes[:, 12:]
    return spheres, capsules, boxes


def _segments_to_shapes_np(a: FloatArray, b: FloatArray, r: FloatArray, shapes: Shapes) -> FloatArray:
    """Clearance (..., O) [m] of segments a-b (..., 3) of radii r (...) to each of `shapes` (O, in
    shape-index order), cores' distance less both radii."""
    a5, b5, r4 = a[..., None, :], b[..., None, :], r[..., None]
    parts = []
    if shapes.spheres.shape[0]:
        sp = shapes.spheres
        parts.append(point_segment_distance(sp[:, :3], a5, b5) - r4 - sp[:, 3])
    if shapes.capsules.shape[0]:
        cp = shapes.capsules
        parts.append(segment_segment_distance(a5, b5, cp[:, :3], cp[:, 3:6]) - r4 - cp[:, 6])
    if shapes.boxes.shape[0]:
        bx = shapes.boxes
        parts.append(segment_box_distance(a5, b5, bx) - r4 - bx[:, 15])
    if not parts:
        return np.empty((*a.shape[:-1], 0))
    return np.concatenate(parts, axis=-1)


def _boxes_to_shapes_np(boxes: FloatArray, shapes: Shapes) -> FloatArray:
    """Clearance (..., O) [m] of solid boxes (..., 16) (rounded by their radius) to each of `shapes`: a
    sphere's centre or a capsule's axis to the box; another box through the 12 edges of each against the
    other (a closest pair of two convex polyhedra has a point on an edge of one of them, and solids that
    meet have an edge of one meeting the other)."""
    lead = boxes.shape[:-1]
    bx = boxes[..., None, :]
    rb = boxes[..., 15, None]
    parts = []
    if shapes.spheres.shape[0]:
        sp = shapes.spheres
        parts.append(segment_box_distance(sp[:, :3], sp[:, :3], bx) - rb - sp[:, 3])
    if shapes.capsules.shape[0]:
        cp = shapes.capsules
        parts.append(segment_box_distance(cp[:, :3], cp[:, 3:6], bx) - rb - cp[:, 6])
    if shapes.boxes.shape[0]:
        other = shapes.boxes
        mine = box_corners_np(boxes)[..., _EDGES, :]  # (..., 12, 2, 3)
        theirs = box_corners_np(other)[:, _EDGES, :]  # (O, 12, 2, 3)
        d_mine = segment_box_distance(mine[..., None, :, 0, :], mine[..., None, :, 1, :], other[:, None, :])
        d_theirs = segment_box_distance(theirs[..., 0, :], theirs[..., 1, :], bx[..., None, :])
        d = np.minimum(d_mine.min(axis=-1), d_theirs.min(axis=-1))
        parts.append(d - rb - other[:, 15])
    if not parts:
        return np.empty((*lead, 0))
    return np.concatenate(parts, axis=-1)


def body_obstacle_matrix_np(problem: Problem, quats: FloatArray, r_b: FloatArray) -> FloatArray:
    """Clearance (K, B, O) [m] of each body shape, placed by K base poses, to each obstacle (Σ_I)."""
    spheres, capsules, boxes = placed_body_np(problem.body, quats, r_b)
    o = problem.obstacles
    parts = [
        _segments_to_shapes_np(spheres[..., :3], spheres[..., :3], spheres[..., 3], o),
        _segments_to_shapes_np(capsules[..., :3], capsules[..., 3:6], capsules[..., 6], o),
        _boxes_to_shapes_np(boxes, o),
    ]
    return np.concatenate(parts, axis=1)


def body_obstacle_clearances_np(problem: Problem, quats: FloatArray, r_b: FloatArray) -> FloatArray:
    """(K, B) [m]: each body shape's least clearance to the obstacles at K base poses (+inf with none)."""
    matrix = body_obstacle_matrix_np(problem, quats, r_b)
    return matrix.min(axis=2, initial=np.inf)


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
# The certificates of edges start from this many equal intervals, then halve only those not settled (most
# edges settle on the first grid, so a finer one would only evaluate more configurations; the bounds'
# soundness does not depend on it).
EDGE_GRID = 16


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
    pair (c, d) of `pairs` (P, 2), on links i < j: the largest rate of change of their distance (P,) [m],
    the lesser of `pair_speed_bounds_np`'s two).

    Only constants of the chain are used: the distances ℓ_k = |o_{k+1} − o_k| of consecutive joint
    origins, and how far each capsule's axis reaches from its link's joint origin o_i (`link_reaches_np`,
    e_c); a capsule is rigid in its link's frame i, which joint i turns about its axis through o_i.

    - A point x of capsule c on link i moves at ``ẋ = Σ_{k≤i} Δq_k z_k × (x − o_k)``, and ``|x − o_k| ≤
      ℓ_k + … + ℓ_{i−1} + e_c``, so ``|ẋ| ≤ u_c = Σ_{k≤i} |Δq_k| (ℓ_k + … + ℓ_{i−1} + e_c)``. A distance
      from the capsule to a fixed shape is 1-Lipschitz in the motion of its points, so it changes at most
      u_c.
    - The pairs: see `pair_speed_bounds_np`.

    Each step is a triangle inequality, so the bounds hold in every configuration along the edge.
    """
    cum, far, _ = link_speed_constants_np(chain)
    links = chain.capsule_links
    adq = np.abs(np.asarray(dq, dtype=np.float64))
    u = np.zeros(links.shape[0])
    for k in range(cum.shape[0]):  # summed joint by joint, in joint order (as the compiled twin)
        u = u + np.where(k <= links, adq[k] * (far - cum[k]), 0.0)  # joint k's share of each capsule's
    return u, np.minimum(*pair_speed_bounds_np(chain, dq, pairs))


def pair_speed_bounds_np(
    chain: Chain, dq: FloatArray, pairs: NDArray[np.int64]
) -> tuple[FloatArray, FloatArray]:
    """Two proven bounds on how fast the distance of each capsule pair (c, d) of `pairs` (P, 2), on links
    i < j, changes along the edge q0 -> q0 + dq, per unit s [m]: (the largest speed of a point of d as
    link i sees it, the largest speed of a point of c as link j sees it) (P,) each.

    The distance of two segments does not change under a rigid motion of both, so it equals their
    distance in frame i, where c stands still, and in frame j, where d does; in either it changes at most
    as fast as the other capsule's points move there (the distance is 1-Lipschitz in them). Only joints
    i < k ≤ j move the two relative to each other, each about its axis through o_k:

    - in frame i, x on d moves at ``Σ_{i<k≤j} Δq_k z_k × (x − o_k)``, and ``|x − o_k| ≤ ℓ_k + … + ℓ_{j−1}
      + e_d``: at most ``w_cd = Σ_{i<k≤j} |Δq_k| (ℓ_k + … + ℓ_{j−1} + e_d)``;
    - in frame j, x on c moves at minus that field, and ``|x − o_k| ≤ f_c + ℓ_{i+1} + … + ℓ_{k−1}``, f_c
      the farthest of c's axis from o_{i+1} (`link_reaches_np`): at most ``Σ_{i<k≤j} |Δq_k| (f_c +
      ℓ_{i+1} + … + ℓ_{k−1})``, the lesser where c is short and d long (a boom beside a short base link).
    """
    cum, far, start = link_speed_constants_np(chain)
    links = chain.capsule_links
    adq = np.abs(np.asarray(dq, dtype=np.float64))
    c, d = pairs[:, 0], pairs[:, 1]
    i, j = links[c], links[d]
    seen_by_i, seen_by_j = np.zeros(pairs.shape[0]), np.zeros(pairs.shape[0])
    for k in range(cum.shape[0]):  # summed joint by joint, in joint order (as the compiled twin)
        moving = (k > i) & (k <= j)  # joint k moves the two relative to each other
        seen_by_i = seen_by_i + np.where(moving, adq[k] * (far[d] - cum[k]), 0.0)
        seen_by_j = seen_by_j + np.where(moving, adq[k] * (cum[k] - start[c]), 0.0)
    return seen_by_i, seen_by_j


def link_speed_constants_np(chain: Chain) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The chain's constants in `link_speed_bounds_np` [m]: (N,) the chain length ℓ_1 + … + ℓ_{k−1} from
    o_1 to o_k; (C,) to the far end of each capsule's axis (o_i's plus e_c); (C,) o_{i+1}'s less f_c
    (`pair_speed_bounds_np`; o_i's for the last link, which no pair's frame-j bound uses)."""
    ell = np.linalg.norm(chain.origins[1:-1, :3, 3], axis=1)  # ℓ_k, k = 1..N−1
    e, f = link_reaches_np(chain)
    cum = np.concatenate([[0.0], np.cumsum(ell)])
    links = chain.capsule_links
    return cum, cum[links] + e, cum[np.minimum(links + 1, cum.shape[0] - 1)] - f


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


def edge_clearances_np(problem: Problem, q0: FloatArray, q1: FloatArray, s: FloatArray) -> FloatArray:
    """`link_clearances_np` (K, C + P) [m] at parameters s (K,) of the fixed-base edge q0 -> q1."""
    return link_clearances_np(problem, segments_np(problem.chain, q0 + s[:, None] * (q1 - q0)))


def edge_pair_clearances_np(problem: Problem, q0: FloatArray, q1: FloatArray, s: FloatArray) -> FloatArray:
    """`pair_clearances_np` (K, P) [m] at parameters s (K,) of the edge q0 -> q1 (base frame)."""
    return pair_clearances_np(problem, segments_np(problem.chain, q0 + s[:, None] * (q1 - q0)))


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
        c = edge_clearances_np(problem, q0, q1, s)
        return np.column_stack([c, c[:, n:].min(axis=1, initial=np.inf)])

    free, bounds = certify_columns_np(clear, speeds, EDGE_GRID, gap=gaps, decide=n + m)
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
        return edge_pair_clearances_np(problem, q0, q1, s)

    free, bounds = certify_columns_np(per_pair, w, EDGE_GRID, decide=m)
    c, d = problem.pairs[int(np.argmin(per_pair(np.linspace(0.0, 1.0, 65)).min(axis=0)))]
    return free, float(bounds.min()), (int(chain.capsule_links[c]), int(chain.capsule_links[d]))


def place_np(P_b: FloatArray, quats: FloatArray, r_b: FloatArray) -> FloatArray:
    """Base-frame points P_b (K, ..., 3) into Σ_I by K base poses: ``R_b x + r_b`` (K, ..., 3) [m], the sum
    written out in index order (as `frames_np`)."""
    flat = P_b.reshape(P_b.shape[0], -1, 1, 3)
    R = quat_matrices_np(quats)[:, None]  # (K, 1, 3, 3)
    placed = R[..., 0] * flat[..., 0] + R[..., 1] * flat[..., 1] + R[..., 2] * flat[..., 2] + r_b[:, None, :]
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
) -> tuple[bool, FloatArray, tuple[FloatArray, FloatArray, FloatArray]]:
    """Certify an edge of a free-floating arm: obstacles fixed in Σ_I, the body and the links in the base
    frame; the base re-integrated here ([Free-floating base](docs/free-floating.md#verification)).

    The base pose is integrated with RK4 (`steps` steps, the verifier's FK and momentum, Eq. 6-7), and
    every parameter s the bisection evaluates gets its pose from that integration too: one RK4 step of the
    exact length from the grid node below s, with the base twist evaluated at s and half-way (not an
    interpolation between nodes, whose error of order h² times the pose's second derivative exceeds the
    clearance margin when the base turns fast). Each capsule's clearance to the obstacles, each capsule's
    to the body, each checked pair's and each body shape's to the obstacles are columns of their own
    (`floating_columns_np`), with proven speeds: in Σ_I, against the obstacles, a point of capsule c moves
    at most ``|ω| D_c + Σ m_k C_k / M + u_c`` per unit s (`momentum.capsule_speed_bounds_np`); relative to
    the body at most u_c; a pair's distance, the same in the base frame as in link i's, changes as a
    fixed-base arm's does, at most w_cd (`link_speed_bounds_np`); a body shape, fixed in the base frame,
    moves in Σ_I at most ``|ω| D_b + Σ m_k C_k / M`` (`momentum.body_speed_bounds_np`). So a capsule far
    from everything, or a pair that barely moves, is settled at once (one speed for all, the fastest's,
    refined every column as if it were the fastest). What is certified is the motion as integrated; the
    exact motion differs from it by the integration's error, which `verify_path` measures against the
    planner's coarser one. Returns (free, lower bounds [m] of the clearance to everything, within `gap` of
    the least evaluated or of `cap` (`certify_columns_np`), of the links' to each other and of the body's
    to the obstacles, all deciding; the base's integration (quats (steps+1, 4), r_b (steps+1, 3), node
    twists (steps+1, 6)), its end pose the last node's).
    """
    chain = problem.chain
    assert problem.mass is not None
    mass = problem.mass
    dq = q1 - q0
    quats, pos, twist = integrate_edge_np(chain, mass, q0, q1, quat0, r0, steps, frames_np)
    k = speed_constants_np(problem)
    omega, drift, relative = base_speeds_np(k, dq)
    inertial = omega * k.D + drift + relative
    _, w = link_speed_bounds_np(chain, dq, problem.pairs)
    speeds = np.concatenate([inertial, relative, w, body_speed_bounds_np(k, dq)])

    def clear(s: FloatArray) -> FloatArray:
        return floating_columns_np(problem, q0, q1, quats, pos, twist, s)

    free, bounds = certify_columns_np(clear, speeds, EDGE_GRID, gap=gap, decide=speeds.shape[0], cap=cap)
    c2, m = 2 * inertial.shape[0], problem.pairs.shape[0]
    parts = np.array(
        [bounds.min(), bounds[c2 : c2 + m].min(initial=np.inf), bounds[c2 + m :].min(initial=np.inf)]
    )
    return free, parts, (quats, pos, twist)


def rotation_angles_np(quats: FloatArray) -> FloatArray:
    """The rotation angle [rad] of attitude quaternions (K, 4) from the identity, in [0, π]."""
    return np.asarray(2.0 * np.arctan2(np.linalg.norm(quats[:, 1:], axis=1), np.abs(quats[:, 0])))


def certify_attitude_np(
    problem: Problem,
    q0: FloatArray,
    q1: FloatArray,
    grid: tuple[FloatArray, FloatArray, FloatArray],
    limit: float,
) -> bool:
    """The base's rotation angle from its start attitude stays below `limit` [rad] along the edge q0 -> q1,
    its base integrated on `grid` (`certify_floating_edge_np`'s): the column ``limit − θ(s)``, θ evaluated
    at every parameter as the clearances are (`floating_poses_np`), certified with the proven spin bound
    (the angle to a fixed attitude changes no faster than the base turns: `momentum.base_speeds_np`)."""
    omega, _, _ = base_speeds_np(speed_constants_np(problem), q1 - q0)

    def margin(s: FloatArray) -> FloatArray:
        qt, _, _ = floating_poses_np(problem, q0, q1, *grid, s)
        return (limit - rotation_angles_np(qt))[:, None]

    free, _ = certify_columns_np(margin, omega, EDGE_GRID, gap=np.inf)
    return free


def certify_body_np(
    problem: Problem, q0: FloatArray, q1: FloatArray, start: FloatArray, steps: int
) -> tuple[bool, float]:
    """The body's least clearance to the obstacles along the free-floating edge q0 -> q1 from the base
    pose `start` (7,), tightened on its own (`certify_floating_edge_np` tightens every column towards the
    least of all, so a body farther off than the arm keeps a loose bound there): the base integrated with
    `steps` RK4 steps, each body shape a column with its proven speed (`momentum.body_speed_bounds_np`),
    certified to within `BOUND_GAP` (or `BOUND_FRACTION`) of the least evaluated. Returns (certified, the
    lower bound [m])."""
    assert problem.mass is not None
    quats, pos, twist = integrate_edge_np(
        problem.chain, problem.mass, q0, q1, start[:4], start[4:], steps, frames_np
    )
    speeds = body_speed_bounds_np(speed_constants_np(problem), q1 - q0)

    def clear(s: FloatArray) -> FloatArray:
        qt, rb, _ = floating_poses_np(problem, q0, q1, quats, pos, twist, s)
        return body_obstacle_clearances_np(problem, qt, rb)

    free, bounds = certify_columns_np(clear, speeds, EDGE_GRID, decide=speeds.shape[0])
    return free, float(bounds.min())


def speed_constants_np(problem: Problem) -> SpeedConstants:
    """The speed bounds' constants of a free-floating problem (`momentum.capsule_speed_constants_np`),
    with its body's."""
    assert problem.mass is not None
    chain = problem.chain
    return capsule_speed_constants_np(
        chain, link_reaches_np(chain), problem.mass, body_extremes_np(problem.body)
    )


def floating_columns_np(
    problem: Problem,
    q0: FloatArray,
    q1: FloatArray,
    quats: FloatArray,
    pos: FloatArray,
    twist: FloatArray,
    s: FloatArray,
) -> FloatArray:
    """(K, 2C + P + B) [m] at parameters s (K,) of a free-floating edge (`floating_poses_np`): each
    capsule's least clearance to the obstacles (placed in Σ_I), each capsule's to the body (+inf for none
    and for the mounted links'), each checked pair's (base frame), each body shape's to the obstacles
    (the body placed in Σ_I)."""
    qt, rb, P_b = floating_poses_np(problem, q0, q1, quats, pos, twist, s)
    P_I = place_np(P_b, qt, rb)
    radii = problem.chain.link_radii
    obstacles = _shapes_clearance_np(P_I[:, :, 0], P_I[:, :, 1], radii, problem.obstacles)
    body = np.full(obstacles.shape, np.inf)
    if len(problem.body):
        body = _shapes_clearance_np(P_b[:, :, 0], P_b[:, :, 1], radii, problem.body)
        body[:, _mounted(problem)] = np.inf
    spacecraft = body_obstacle_clearances_np(problem, qt, rb)
    return np.concatenate([obstacles, body, pair_clearances_np(problem, P_b), spacecraft], axis=1)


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


IDENTITY_POSE = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])  # Σ_b(0) = Σ_I (the paper's inertial frame)


def certify_fixed_edges_np(problem: Problem, Q: FloatArray) -> tuple[NDArray[np.bool_], FloatArray]:
    """Each edge of a fixed-base path Q (P, N) certified, its bounds not tightened (`certify_edge_parts_np`
    with gap ``inf``): (free (P−1,), bounds (P−1, 2) [m])."""
    edges = max(Q.shape[0] - 1, 0)
    free, parts = np.zeros(edges, dtype=np.bool_), np.empty((edges, 2))
    for k in range(edges):
        free[k], parts[k] = certify_edge_parts_np(problem, Q[k], Q[k + 1], gap=np.inf)
    return free, parts


class FloatingEdges(NamedTuple):
    """`certify_floating_edges_np`'s result, per edge of a path (E edges).

    Attributes:
        free: (E,) bool, every clearance certified positive.
        parts: (E, 3) certified lower bounds [m] of the clearance to everything, of the links' to each
            other and of the body's to the obstacles (+inf where there is nothing).
        coarse, fine: (E, 7) the end poses of the planner's integration and of the finer one.
        angles: (E,) the base's largest rotation angle from its start attitude at the finer integration's
            nodes [rad].
        attitude_ok: (E,) bool, the rotation angle certified below the problem's limit (True without one).
    """

    free: NDArray[np.bool_]
    parts: FloatArray
    coarse: FloatArray
    fine: FloatArray
    angles: FloatArray
    attitude_ok: NDArray[np.bool_]


def certify_floating_edges_np(
    problem: Problem, Q: FloatArray, base_steps: int, refined: int, cap: float
) -> FloatingEdges:
    """Each edge of a free-floating path Q (P, N) from the identity pose: the base integrated with
    `base_steps` RK4 steps an edge (the planner's; `integrate_edge_np`) and, on its own, with `refined`
    steps, which `certify_floating_edge_np` certifies (towards `cap`) and `certify_attitude_np` holds to
    the problem's attitude limit."""
    assert problem.mass is not None
    edges = max(Q.shape[0] - 1, 0)
    free, parts = np.zeros(edges, dtype=np.bool_), np.empty((edges, 3))
    coarse, fine = np.empty((edges, 7)), np.empty((edges, 7))
    angles, attitude_ok = np.empty(edges), np.ones(edges, dtype=np.bool_)
    limit = problem.max_attitude_change
    c = f = IDENTITY_POSE
    for k in range(edges):
        quats, pos, _ = integrate_edge_np(
            problem.chain, problem.mass, Q[k], Q[k + 1], c[:4], c[4:], base_steps, frames_np
        )
        c = coarse[k] = np.concatenate([quats[-1], pos[-1]])
        free[k], parts[k], grid = certify_floating_edge_np(
            problem, Q[k], Q[k + 1], f[:4], f[4:], refined, cap=cap
        )
        f = fine[k] = np.concatenate([grid[0][-1], grid[1][-1]])
        angles[k] = rotation_angles_np(grid[0]).max()
        if limit is not None:
            attitude_ok[k] = certify_attitude_np(problem, Q[k], Q[k + 1], grid, limit)
    return FloatingEdges(free, parts, coarse, fine, angles, attitude_ok)


class Evaluations(NamedTuple):
    """The certificates `verify_path` calls: `NUMPY` (the references here) or `compiled.COMPILED` (their
    compiled twins, what it runs)."""

    edge_parts: Callable[[Problem, FloatArray, FloatArray, float | FloatArray], tuple[bool, FloatArray]]
    pairs: Callable[[Problem, FloatArray, FloatArray], tuple[bool, float, tuple[int, int]]]
    fixed_edges: Callable[[Problem, FloatArray], tuple[NDArray[np.bool_], FloatArray]]
    floating_edges: Callable[[Problem, FloatArray, int, int, float], FloatingEdges]


NUMPY = Evaluations(
    certify_edge_parts_np, certify_pairs_np, certify_fixed_edges_np, certify_floating_edges_np
)
