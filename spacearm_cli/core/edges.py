"""The certified check of a joint-space edge, and the statistics every check counts, as compiled kernels.

An edge is the straight motion ``q(s) = q0 + s (q1 − q0)``, s in [0, 1]. `edge_check_to_known` certifies
it by conservative advancement over the clearances of `core.collision` (it can never pass an edge that
comes within the scene's margin); `edge_free` probes a few configurations first, which only ever reject.

The checks count themselves, as OMPL's MotionValidator counts the motions it checks: a planner passes an
edge-statistics array (`new_edge_stats`, slots `EDGE_CHECKS` and `EDGE_STEPS`) to the counted checks
(`edge_free`, `counted_edge_check`, `counted_edge_check_to_known`, and `count_edge` for a check built of
these parts elsewhere) and reads it back with `EdgeStats.of`; its own counters are only its tree's.
"""

from __future__ import annotations

from enum import IntEnum
from typing import NamedTuple

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.collision import (
    is_plain,
    link_clearances_into,
    nearest_sphere_into,
    pair_clearance,
    touches,
)
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import link_segments_into
from spacearm_cli.core.records import ArmArrays, SceneArrays
from spacearm_cli.core.types import Problem


class EdgeStatus(IntEnum):
    """Outcome of an edge check."""

    FREE = 0  # certified: clearance > 0 along the whole continuous motion
    COLLISION = 1  # some configuration on the edge has clearance <= margin
    UNDECIDED = 2  # the step budget ran out (treated as not free)


# An edge-statistics array's slots (int64, `new_edge_stats`).
EDGE_CHECKS = 0  # edges checked
EDGE_STEPS = 1  # configurations those checks evaluated
N_EDGE_STATS = 2


class EdgeStats(NamedTuple):
    """What the edge checks counted: `checks` edges, evaluating `steps` configurations."""

    checks: int
    steps: int

    @classmethod
    def of(cls, stats: np.ndarray) -> EdgeStats:
        """The counts of an edge-statistics array."""
        return cls(int(stats[EDGE_CHECKS]), int(stats[EDGE_STEPS]))


def new_edge_stats() -> np.ndarray:
    """An edge-statistics array with nothing counted yet."""
    return np.zeros(N_EDGE_STATS, dtype=np.int64)


@njit(cache=True, inline="always")
def count_edge(stats: np.ndarray, free: bool, steps: int) -> bool:
    """Count one edge check that evaluated `steps` configurations in `stats`; returns its verdict `free`."""
    stats[EDGE_CHECKS] += 1
    stats[EDGE_STEPS] += steps
    return free


@njit(cache=True)
def _advance(
    clearances: FloatArray, speeds: FloatArray, margin: float, min_c: float, advance: float
) -> tuple[bool, float, float]:
    """One conservative-advancement look at clearances c_k moving at most speeds B_k: (some c_k <= margin,
    the least clearance seen so far, the step ``min_k c_k / B_k`` bounded by `advance`)."""
    for k in range(clearances.shape[0]):
        c = clearances[k]
        if c < min_c:
            min_c = c
        if c <= margin:
            return True, min_c, advance
        if speeds[k] > 0.0:
            r = c / speeds[k]
            if r < advance:
                advance = r
    return False, min_c, advance


_UNKNOWN = np.empty(0)  # no clearances known (of an edge's end configuration)


@njit(cache=True)
def edge_check(
    arm: ArmArrays, scene: SceneArrays, q0: FloatArray, q1: FloatArray
) -> tuple[EdgeStatus, float, float, int]:
    """Certify the straight joint-space motion ``q(s) = q0 + s (q1 − q0)``, s in [0, 1]; see
    `edge_check_to_known`, which this is with nothing known of the end configuration."""
    return edge_check_to_known(arm, scene, q0, q1, _UNKNOWN, _UNKNOWN)


@njit(cache=True)
def edge_check_to_known(
    arm: ArmArrays,
    scene: SceneArrays,
    q0: FloatArray,
    q1: FloatArray,
    end_links: FloatArray,
    end_pairs: FloatArray,
) -> tuple[EdgeStatus, float, float, int]:
    """Certify the straight joint-space motion ``q(s) = q0 + s (q1 − q0)``, s in [0, 1], given the end
    configuration's clearances when the caller has them (`touches` at q1 filled them), else empty arrays.

    Conservative advancement: at s, capsule c has clearance c_c to the shapes and moves at most
    ``B_c = Σ_j W[c, j] |q1_j − q0_j|`` metres per unit of s (W = `arm.motion_bound`), so its clearance
    stays positive for every s' < s + c_c / B_c. A pair of capsules c, d on links i < j has clearance
    c_cd, and seen from link i only joints i+1..j move link j, so their distance changes at most ``B_cd =
    Σ_{k=i+1..j} W[d, k] |Δq_k|`` per unit s. The next s is the smallest such bound. The check stops with
    COLLISION as soon as a visited configuration has a clearance <= `scene.margin` [m], so it can never
    pass a colliding edge; it may reject an edge that comes within the margin. After `scene.max_steps`
    configurations it stops UNDECIDED.

    Known end clearances (`end_links` (C,) of each capsule to the shapes, `end_pairs` (P,) of
    `scene.self_pairs`, all > margin) certify the end by the same bound, ``(1 − min_k c_k(1) / B_k, 1]``;
    the advancement from s = 0 then stops when it reaches that interval, and never evaluates q1 again
    (most free edges need one configuration instead of two).

    Returns:
        (status, s, min_clearance, steps): the `EdgeStatus`, the parameter where it stopped, the
        smallest clearance seen at the visited configurations [m], and the configurations evaluated.
    """
    W = arm.motion_bound
    margin = scene.margin
    pairs = scene.self_pairs
    links = arm.capsule_link
    n = arm.lengths.shape[0]
    nc = arm.radii.shape[0]
    m = pairs.shape[0]
    segments = np.empty((nc, 2, 3))
    per_link = np.empty(nc)
    nearest = np.empty(nc, dtype=np.int64)
    per_pair = np.full(m, -np.inf)  # each pair's clearance when last evaluated (at pair_s; none yet)
    pair_s = np.zeros(m)
    q = np.empty(n)
    B = np.zeros(nc)
    for c in range(nc):
        for j in range(links[c] + 1):
            B[c] += W[c, j] * abs(q1[j] - q0[j])
    BP = np.zeros(m)
    for p in range(m):
        d = pairs[p, 1]
        for k in range(links[pairs[p, 0]] + 1, links[d] + 1):
            BP[p] += W[d, k] * abs(q1[k] - q0[k])
    s = 0.0
    min_c = np.inf
    steps = 0
    known = end_links.shape[0] > 0
    spheres = scene.obstacles.spheres
    plain = is_plain(scene)
    end_reach = 1.0  # the motion is certified on (end_reach, 1]; with nothing known, only after s = 1
    if known:
        touched, min_c, end_advance = _advance(end_links, B, margin, min_c, np.inf)
        if not touched:
            touched, min_c, end_advance = _advance(end_pairs, BP, margin, min_c, end_advance)
        if touched:
            return EdgeStatus.COLLISION, 1.0, min_c, steps
        end_reach = 1.0 - end_advance
        per_pair[:] = end_pairs  # known at s = 1: a pair far apart there need not be evaluated at all
        pair_s[:] = 1.0
    while steps < scene.max_steps:
        for k in range(n):
            q[k] = q0[k] + s * (q1[k] - q0[k])
        link_segments_into(arm, q, segments)
        if plain:  # the paper's scenes: the sphere loop alone (the general call costs ~0.2 µs more)
            per_link[:] = np.inf
            nearest[:] = -1
            nearest_sphere_into(arm.radii, segments, spheres, per_link, nearest, 0)
        else:
            link_clearances_into(arm, scene, segments, per_link, nearest)
        steps += 1
        touched, min_c, advance = _advance(per_link, B, margin, min_c, np.inf)
        if touched:
            return EdgeStatus.COLLISION, s, min_c, steps
        # A pair evaluated at s_p had clearance c_p, so it has at least c_p − B_p |s − s_p| now: it is
        # evaluated again only when that bound could reject the edge or shorten the step below the
        # links' (the same steps and verdicts as evaluating every pair every time).
        pair_advance = advance
        for p in range(m):
            bound = per_pair[p] - BP[p] * abs(s - pair_s[p])
            if bound <= margin or bound < advance * BP[p]:
                per_pair[p] = pair_clearance(arm.radii, segments, pairs[p, 0], pairs[p, 1])
                pair_s[p] = s
                bound = per_pair[p]
                if bound < min_c:
                    min_c = bound
                if bound <= margin:
                    return EdgeStatus.COLLISION, s, min_c, steps
            if BP[p] > 0.0 and bound < pair_advance * BP[p]:
                pair_advance = bound / BP[p]
        advance = pair_advance
        if s >= 1.0 or (known and s + advance > end_reach):
            return EdgeStatus.FREE, 1.0, min_c, steps
        s = min(1.0, s + advance)
    return EdgeStatus.UNDECIDED, s, min_c, steps


@njit(cache=True)
def counted_edge_check(
    arm: ArmArrays, scene: SceneArrays, q0: FloatArray, q1: FloatArray, stats: np.ndarray
) -> bool:
    """`edge_check`'s verdict (True: certified free), counted in `stats`."""
    status, _, _, steps = edge_check(arm, scene, q0, q1)
    return count_edge(stats, status == EdgeStatus.FREE, steps)


@njit(cache=True)
def counted_edge_check_to_known(
    arm: ArmArrays,
    scene: SceneArrays,
    q0: FloatArray,
    q1: FloatArray,
    end_links: FloatArray,
    end_pairs: FloatArray,
    stats: np.ndarray,
) -> bool:
    """`edge_check_to_known`'s verdict (True: certified free), counted in `stats`."""
    status, _, _, steps = edge_check_to_known(arm, scene, q0, q1, end_links, end_pairs)
    return count_edge(stats, status == EdgeStatus.FREE, steps)


# Edge parameters probed before the certified check, in this order: the end configuration first (most
# rejected extensions end in collision), then bisection order.
_PROBES = (1.0, 0.5, 0.25, 0.75)


@njit(cache=True)
def edge_free(arm: ArmArrays, scene: SceneArrays, q0: FloatArray, q1: FloatArray, stats: np.ndarray) -> bool:
    """True when the straight edge q0 -> q1 is certified free by `edge_check_to_known`; counted in `stats`
    (one check, the probes' configurations and the certificate's).

    First the configurations at s = 1, 1/2, 1/4, 3/4 are probed: one with clearance <= `scene.margin` [m]
    rejects the edge at once (the margin's meaning: such an edge is never accepted), which saves the
    conservative advancement its slow walk up to an obstacle in the middle of a long edge. A probe can
    only reject; acceptance is always `edge_check`'s certificate.
    """
    q = np.empty(arm.lengths.shape[0])
    nc = arm.radii.shape[0]
    segments = np.empty((nc, 2, 3))
    per_link = np.empty(nc)
    nearest = np.empty(nc, dtype=np.int64)
    per_pair = np.empty(scene.self_pairs.shape[0])
    end_links = np.empty(nc)
    end_pairs = np.empty(scene.self_pairs.shape[0])
    probes = 0
    for s in _PROBES:
        probes += 1
        if touches_at(arm, scene, q0, q1, s, q, segments, per_link, nearest, per_pair):
            return count_edge(stats, False, probes)
        if s == 1.0:  # the end's clearances spare the certificate its last configuration
            end_links[:] = per_link
            end_pairs[:] = per_pair
    return certified_after_probes(arm, scene, q0, q1, end_links, end_pairs, probes, stats)


@njit(cache=True, inline="always")
def touches_at(
    arm: ArmArrays,
    scene: SceneArrays,
    q0: FloatArray,
    q1: FloatArray,
    s: float,
    q: FloatArray,
    segments: FloatArray,
    per_link: FloatArray,
    nearest: np.ndarray,
    per_pair: FloatArray,
) -> bool:
    """Whether the configuration at parameter s of the edge q0 -> q1 (into `q` (N,)) comes within the
    margin: `collision.touches` there, its clearances into the scratch `per_link`, `nearest`, `per_pair`."""
    for k in range(q.shape[0]):
        q[k] = q0[k] + s * (q1[k] - q0[k])
    link_segments_into(arm, q, segments)
    return touches(arm, scene, segments, per_link, nearest, per_pair)


@njit(cache=True, inline="always")
def certified_after_probes(
    arm: ArmArrays,
    scene: SceneArrays,
    q0: FloatArray,
    q1: FloatArray,
    end_links: FloatArray,
    end_pairs: FloatArray,
    probes: int,
    stats: np.ndarray,
) -> bool:
    """`edge_check_to_known`'s verdict on an edge whose `probes` configurations found nothing, counted in
    `stats` as one check of the probes' and the certificate's configurations."""
    status, _, _, steps = edge_check_to_known(arm, scene, q0, q1, end_links, end_pairs)
    return count_edge(stats, status == EdgeStatus.FREE, probes + steps)


# Python-level convenience over a `Problem` (not for hot loops).


def check_edge(
    problem: Problem,
    q0: FloatArray,
    q1: FloatArray,
    margin: float = 1e-4,
    max_steps: int = 100_000,
    end_known: bool = False,
) -> tuple[EdgeStatus, float, float, int]:
    """`edge_check` of `problem`'s arm and scene; see there. Returns (status, s, min_clearance [m], steps).

    With `end_known`, q1's clearances are computed first, as the planners do, and the edge is certified
    by `edge_check_to_known` (a COLLISION at s = 1 when q1 itself comes within the margin).
    """
    arm = problem.chain.arrays
    scene = problem.scene_arrays(margin, max_steps)
    q0 = np.ascontiguousarray(q0, dtype=np.float64)
    q1 = np.ascontiguousarray(q1, dtype=np.float64)
    if end_known:
        n = arm.radii.shape[0]
        links, pairs = np.empty(n), np.empty(problem.pairs.shape[0])
        if touches(arm, scene, problem.chain.link_segments(q1), links, np.empty(n, np.int64), pairs):
            return EdgeStatus.COLLISION, 1.0, float(min(links.min(), pairs.min(initial=np.inf))), 0
        status, s, min_c, steps = edge_check_to_known(arm, scene, q0, q1, links, pairs)
    else:
        status, s, min_c, steps = edge_check(arm, scene, q0, q1)
    return EdgeStatus(status), float(s), float(min_c), int(steps)
