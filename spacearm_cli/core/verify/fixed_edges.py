"""Certificates of a fixed-base arm's straight joint-space edges, in numpy: proven bounds on how fast each
capsule and each capsule pair moves, and the edge certified against everything, against itself (the
checked pairs) and for a whole path. The references of `compiled.certify_edge_parts`,
`compiled.certify_pairs` and `compiled.certify_fixed_edges`."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.verify.bisection import BOUND_GAP, EDGE_GRID, certify_columns_np
from spacearm_cli.core.verify.clearances import edge_clearances_np, edge_pair_clearances_np
from spacearm_cli.core.verify.kinematics import link_reaches_np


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
    for each) of the least evaluated (`bisection.certify_columns_np`).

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


def certify_fixed_edges_np(problem: Problem, Q: FloatArray) -> tuple[NDArray[np.bool_], FloatArray]:
    """Each edge of a fixed-base path Q (P, N) certified, its bounds not tightened (`certify_edge_parts_np`
    with gap ``inf``): (free (P−1,), bounds (P−1, 2) [m])."""
    edges = max(Q.shape[0] - 1, 0)
    free, parts = np.zeros(edges, dtype=np.bool_), np.empty((edges, 2))
    for k in range(edges):
        free[k], parts[k] = certify_edge_parts_np(problem, Q[k], Q[k + 1], gap=np.inf)
    return free, parts
