"""The verifier's certificates compiled (numba, its own kernels): the twins of `geometry`'s numpy
references, what `verify_path` runs (`COMPILED`), and the functions that call the kernels with a
problem's records (`records`).

The kernels are in `compiled_geometry` (forward kinematics and clearances at one configuration),
`compiled_base` (a free-floating base's twist and RK4), `compiled_columns` (the columns of one edge and
their speed bounds) and `compiled_certificates` (the bisection and the certificates of edges and paths).
Each repeats the steps of its reference in the same arithmetic: forward kinematics and capsule axes in
the order of sums of `kinematics.frames_np` and `kinematics.segments_of_frames_np`, the distances of
`distances`, the speed bounds summed joint by joint, and `bisection.certify_columns_np`'s rounds of
bisection (which intervals are halved, what is settled, when the budget stops it). So a fixed-base
certificate gives the same verdict and bounds to the last bit, where numpy's cos and sin are the C
library's that numba calls (a test checks which). A free-floating base solves Eq. 7 by an elimination of
its own, not LAPACK's, and sums the RK4 stages without forming the step matrices: the same to rounding
(~1e-16 relative). A whole path's edges are certified in one call. Kernels are ``njit(cache=True)``:
compiled, or loaded from numba's cache, on first use (`core.warmup` does it), never at import; numba's
cache does not see edits to the kernels a kernel calls in another module (`distances`, whose kernels
these inline, and the `compiled_*` modules each other's): after one, delete the verifier's entries in
numba's cache (``core/verify/__pycache__``, or ``verify_*`` under ``NUMBA_CACHE_DIR``).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.floating.mass import MassProperties
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.verify import bisection
from spacearm_cli.core.verify.bisection import BOUND_GAP, EDGE_GRID, MAX_EVALUATIONS, MAX_ROUNDS
from spacearm_cli.core.verify.compiled_base import _integrate_edge
from spacearm_cli.core.verify.compiled_certificates import (
    _edge_parts,
    _fixed_edges,
    _floating_edges,
    _pairs_certificate,
)
from spacearm_cli.core.verify.compiled_columns import FIXED, FLOATING, PAIRS, _evaluate
from spacearm_cli.core.verify.fixed_edges import link_speed_constants_np
from spacearm_cli.core.verify.floating_edges import FloatingEdges, speed_constants_np
from spacearm_cli.core.verify.geometry import Evaluations
from spacearm_cli.core.verify.records import (
    Model,
    Refinement,
    arm_record,
    floating_record,
    floats,
    grid_record,
    link_speeds_record,
    mass_record,
    scene_record,
)


@lru_cache(maxsize=16)
def _arrays(problem: Problem) -> Model:
    """The records of `problem` the kernels take, built once per problem (a `Problem` hashes by
    identity); the speed constants `fixed_edges.link_speed_constants_np`'s."""
    chain = problem.chain
    return Model(arm_record(chain), scene_record(problem), link_speeds_record(link_speed_constants_np(chain)))


_S0 = np.linspace(0.0, 1.0, EDGE_GRID + 1)  # the certificates' first grid (as `certify_columns_np`'s)
_S65 = np.linspace(0.0, 1.0, 65)  # where `certify_pairs_np` looks for the closest pair


def _refinement() -> Refinement:
    """The bisection's settings, `bisection.BOUND_FRACTION` read at each call (as `certify_columns_np`
    reads it)."""
    return Refinement(_S0, MAX_ROUNDS, MAX_EVALUATIONS, float(bisection.BOUND_FRACTION))


def edge_clearances(problem: Problem, q0: FloatArray, q1: FloatArray, s: FloatArray) -> FloatArray:
    """Compiled `clearances.edge_clearances_np`: (K, C + P) [m] at parameters s (K,)."""
    a = _arrays(problem)
    out = _evaluate(np.int64(FIXED), floats(s), floats(q0), floats(q1), a, None, None)
    return out[:, :-1]


def edge_pair_clearances(problem: Problem, q0: FloatArray, q1: FloatArray, s: FloatArray) -> FloatArray:
    """Compiled `clearances.edge_pair_clearances_np`: (K, P) [m] at parameters s (K,)."""
    a = _arrays(problem)
    return _evaluate(np.int64(PAIRS), floats(s), floats(q0), floats(q1), a, None, None)


def floating_columns(
    problem: Problem,
    q0: FloatArray,
    q1: FloatArray,
    quats: FloatArray,
    pos: FloatArray,
    twist: FloatArray,
    s: FloatArray,
) -> FloatArray:
    """Compiled `floating_edges.floating_columns_np`: (K, 2C + P + B) [m] at parameters s (K,)."""
    assert problem.mass is not None, "a free-floating problem"
    a = _arrays(problem)
    mass, grid = mass_record(problem.mass), grid_record(quats, pos, twist)
    return _evaluate(np.int64(FLOATING), floats(s), floats(q0), floats(q1), a, mass, grid)


def integrate_edge(
    chain: Chain,
    mass: MassProperties,
    q0: FloatArray,
    q1: FloatArray,
    quat: FloatArray,
    r: FloatArray,
    steps: int,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Compiled `momentum.integrate_edge_np` (the verifier's FK): quats (steps+1, 4), r_b (steps+1, 3),
    node twists (steps+1, 6)."""
    dq = floats(q1) - floats(q0)
    origins = floats(chain.origins)
    return _integrate_edge(
        origins, chain.n_joints, mass_record(mass), floats(q0), dq, floats(quat), floats(r), steps
    )


def certify_edge_parts(
    problem: Problem, q0: FloatArray, q1: FloatArray, gap: float | FloatArray = BOUND_GAP
) -> tuple[bool, FloatArray]:
    """Compiled `fixed_edges.certify_edge_parts_np` (bit-equal)."""
    a = _arrays(problem)
    g = np.broadcast_to(np.asarray(gap, dtype=np.float64), (2,))
    free, bounds = _edge_parts(floats(q0), floats(q1), a, float(g[0]), float(g[1]), _refinement())
    return bool(free), bounds


def certify_pairs(problem: Problem, q0: FloatArray, q1: FloatArray) -> tuple[bool, float, tuple[int, int]]:
    """Compiled `fixed_edges.certify_pairs_np` (bit-equal)."""
    a = _arrays(problem)
    free, bound, p = _pairs_certificate(floats(q0), floats(q1), a, _S65, BOUND_GAP, _refinement())
    c, d = problem.pairs[p]
    links = problem.chain.capsule_links
    return bool(free), float(bound), (int(links[c]), int(links[d]))


def certify_fixed_edges(problem: Problem, Q: FloatArray) -> tuple[NDArray[np.bool_], FloatArray]:
    """Compiled `fixed_edges.certify_fixed_edges_np` (bit-equal)."""
    a = _arrays(problem)
    Q = floats(Q).reshape(-1, problem.chain.n_joints)
    return _fixed_edges(Q, a, _refinement())


def certify_floating_edges(
    problem: Problem, Q: FloatArray, base_steps: int, refined: int, cap: float
) -> FloatingEdges:
    """Compiled `floating_edges.certify_floating_edges_np` (to rounding: its own elimination for Eq. 7)."""
    a, chain = _arrays(problem), problem.chain
    assert problem.mass is not None
    base = floating_record(problem.mass, speed_constants_np(problem), base_steps, refined)
    Q = floats(Q).reshape(-1, chain.n_joints)
    # BOUND_GAP as imported; BOUND_FRACTION read at each call (`_refinement`), as `certify_columns_np` does
    edges = _floating_edges(Q, a, base, BOUND_GAP, float(cap), _refinement())
    return FloatingEdges(*edges)


COMPILED = Evaluations(certify_edge_parts, certify_pairs, certify_fixed_edges, certify_floating_edges)
