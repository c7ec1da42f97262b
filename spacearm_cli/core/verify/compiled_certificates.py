"""The verifier's certificates compiled (numba, its own kernels): `bisection.certify_columns_np`'s rounds
in the same arithmetic (`_certify`: which intervals are halved, what is settled, when the budget stops
it), and the certificates built on it: a fixed-base edge against everything and its pairs'
(`fixed_edges.certify_edge_parts_np`, `fixed_edges.certify_pairs_np`), a fixed-base path's edges
(`fixed_edges.certify_fixed_edges_np`) and a free-floating path's, its base integrated twice
(`floating_edges.certify_floating_edges_np`)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.jit import njit
from spacearm_cli.core.verify.compiled_base import _integrate_edge
from spacearm_cli.core.verify.compiled_columns import (
    ATTITUDE,
    FIXED,
    FLOATING,
    PAIRS,
    _capsule_speeds,
    _evaluate,
    _link_speeds,
)
from spacearm_cli.core.verify.records import Columns, EdgeColumns, FloatingBase, Model, Refinement


@njit(cache=True)
def _certify(edge: EdgeColumns, columns: Columns, refinement: Refinement) -> tuple[bool, FloatArray]:
    """`bisection.certify_columns_np` of `columns`, the columns `_evaluate` gives with the fields of
    `edge`, from the grid `refinement.s0`: (free, bounds)."""
    kind, q0, q1, model, mass, grid = edge
    speeds, gaps, decide, cap = columns
    s0, max_rounds, max_evaluations, fraction = refinement
    c = _evaluate(kind, s0, q0, q1, model, mass, grid)
    cols = c.shape[1]
    lowest = np.full(cols, np.inf)
    for k in range(c.shape[0]):
        for j in range(cols):
            lowest[j] = min(lowest[j], c[k, j])
    if lowest[:decide].min() <= 0.0:
        return False, lowest
    lo, hi = s0[:-1].copy(), s0[1:].copy()
    c_lo, c_hi = c[:-1].copy(), c[1:].copy()
    settled = np.full(cols, np.inf)
    evaluated = s0.shape[0]
    floor = np.empty(cols)
    for _ in range(max_rounds):
        least = min(lowest[:decide].min(), cap)
        for j in range(cols):
            lj = least if j < decide else lowest[j]
            floor[j] = lj - max(gaps[j], fraction * lj) if np.isfinite(lj) else -np.inf
        keep = np.zeros(lo.shape[0], dtype=np.bool_)
        for i in range(lo.shape[0]):
            width = hi[i] - lo[i]
            for j in range(cols):
                b = (c_lo[i, j] + c_hi[i, j] - speeds[j] * width) / 2
                if (j < decide and b <= 0.0) or b < floor[j]:
                    keep[i] = True
                    break
            if not keep[i]:
                for j in range(cols):
                    settled[j] = min(settled[j], (c_lo[i, j] + c_hi[i, j] - speeds[j] * width) / 2)
        if not keep.any():
            return True, settled
        lo, hi, c_lo, c_hi = lo[keep], hi[keep], c_lo[keep], c_hi[keep]
        evaluated += lo.shape[0]
        if evaluated > max_evaluations:
            break
        mid = (lo + hi) / 2
        c_mid = _evaluate(kind, mid, q0, q1, model, mass, grid)
        for k in range(c_mid.shape[0]):
            for j in range(cols):
                lowest[j] = min(lowest[j], c_mid[k, j])
        if lowest[:decide].min() <= 0.0:
            return False, lowest
        lo, hi = np.concatenate((lo, mid)), np.concatenate((mid, hi))
        c_lo, c_hi = np.concatenate((c_lo, c_mid)), np.concatenate((c_mid, c_hi))
    for i in range(lo.shape[0]):  # out of rounds or evaluations: certified, only not as tight as asked?
        for j in range(decide):
            if not (c_lo[i, j] + c_hi[i, j] - speeds[j] * (hi[i] - lo[i])) / 2 > 0.0:
                return False, lowest
    for i in range(lo.shape[0]):
        for j in range(cols):
            settled[j] = min(settled[j], (c_lo[i, j] + c_hi[i, j] - speeds[j] * (hi[i] - lo[i])) / 2)
    return True, settled


@njit(cache=True)
def _edge_parts(
    q0: FloatArray, q1: FloatArray, model: Model, gap0: float, gap1: float, refinement: Refinement
) -> tuple[bool, FloatArray]:
    """`fixed_edges.certify_edge_parts_np`: (free, [bound to everything, the pairs' bound])."""
    links, pairs = model.arm.links, model.scene.pairs
    n, m = links.shape[0], pairs.shape[0]
    u, w = _link_speeds(q1 - q0, model.consts, links, pairs)
    speeds = np.empty(n + m + 1)
    speeds[:n], speeds[n : n + m] = u, w
    speeds[n + m] = w.max() if m else 0.0
    gaps = np.full(n + m + 1, gap0)
    gaps[n + m] = gap1
    columns = Columns(speeds, gaps, n + m, np.inf)
    free, bounds = _certify(EdgeColumns(np.int64(FIXED), q0, q1, model, None, None), columns, refinement)
    pairs_bound = max(bounds[n : n + m].min() if m else np.inf, bounds[n + m])
    out = np.empty(2)
    out[0], out[1] = bounds[: n + m].min(), pairs_bound
    return free, out


@njit(cache=True)
def _fixed_edges(Q: FloatArray, model: Model, refinement: Refinement) -> tuple[NDArray[np.bool_], FloatArray]:
    """`fixed_edges.certify_fixed_edges_np`: each edge of Q certified with bounds not tightened."""
    edges = Q.shape[0] - 1
    free, parts = np.zeros(max(edges, 0), dtype=np.bool_), np.empty((max(edges, 0), 2))
    for k in range(edges):
        free[k], parts[k] = _edge_parts(Q[k], Q[k + 1], model, np.inf, np.inf, refinement)
    return free, parts


@njit(cache=True)
def _floating_edges(
    Q: FloatArray, model: Model, base: FloatingBase, gap: float, cap: float, refinement: Refinement
) -> tuple[NDArray[np.bool_], FloatArray, FloatArray, FloatArray, FloatArray, NDArray[np.bool_]]:
    """`floating_edges.certify_floating_edges_np`: (free (E,), bounds (E, 3), coarse and fine end poses
    (E, 7), the largest rotation angle at the fine nodes (E,), the attitude certified (E,))."""
    arm, scene = model.arm, model.scene
    origins, links, pairs = arm.origins, arm.links, scene.pairs
    mass, k_speeds = base.mass, base.speeds
    n, C, m = origins.shape[0] - 1, links.shape[0], pairs.shape[0]
    edges = max(Q.shape[0] - 1, 0)
    free, parts = np.zeros(edges, dtype=np.bool_), np.empty((edges, 3))
    angles, attitude_ok = np.empty(edges), np.ones(edges, dtype=np.bool_)
    coarse, fine = np.zeros((edges + 1, 7)), np.zeros((edges + 1, 7))
    coarse[0, 0] = fine[0, 0] = 1.0  # Σ_b(0) = Σ_I
    B = k_speeds.D_body.shape[0]
    gaps = np.full(2 * C + m + B, gap)
    for k in range(edges):
        q0, q1 = Q[k], Q[k + 1]
        dq = q1 - q0
        planned = _integrate_edge(origins, n, mass, q0, dq, coarse[k, :4], coarse[k, 4:], base.steps)
        coarse[k + 1, :4], coarse[k + 1, 4:] = planned.quats[-1], planned.pos[-1]
        grid = _integrate_edge(origins, n, mass, q0, dq, fine[k, :4], fine[k, 4:], base.refined)
        inertial, relative, omega, drift = _capsule_speeds(dq, k_speeds)
        _, w = _link_speeds(dq, model.consts, links, pairs)
        speeds = np.concatenate((inertial, relative, w, omega * k_speeds.D_body + drift))
        columns = Columns(speeds, gaps, speeds.shape[0], cap)
        clearances = EdgeColumns(np.int64(FLOATING), q0, q1, model, mass, grid)
        free[k], bounds = _certify(clearances, columns, refinement)
        parts[k, 0] = bounds.min()
        parts[k, 1] = bounds[2 * C : 2 * C + m].min() if m else np.inf
        parts[k, 2] = bounds[2 * C + m :].min() if B else np.inf
        fine[k + 1, :4], fine[k + 1, 4:] = grid.quats[-1], grid.pos[-1]
        top = 0.0
        for e in range(grid.quats.shape[0]):
            qe = grid.quats[e]
            top = max(
                top, 2.0 * np.arctan2(np.sqrt(qe[1] * qe[1] + qe[2] * qe[2] + qe[3] * qe[3]), abs(qe[0]))
            )
        angles[k] = top
        if np.isfinite(scene.max_attitude):
            one = np.full(1, omega)
            spin = Columns(one, np.full(1, np.inf), one.shape[0], np.inf)
            attitude = EdgeColumns(np.int64(ATTITUDE), q0, q1, model, mass, grid)
            attitude_ok[k], _ = _certify(attitude, spin, refinement)
    return free, parts, coarse[1:], fine[1:], angles, attitude_ok


@njit(cache=True)
def _pairs_certificate(
    q0: FloatArray, q1: FloatArray, model: Model, s_closest: FloatArray, gap: float, refinement: Refinement
) -> tuple[bool, float, int]:
    """`fixed_edges.certify_pairs_np`: (certified, bound, the closest pair's index in `pairs`)."""
    links, pairs = model.arm.links, model.scene.pairs
    m = pairs.shape[0]
    _, w = _link_speeds(q1 - q0, model.consts, links, pairs)
    columns = Columns(w, np.full(m, gap), m, np.inf)
    free, bounds = _certify(EdgeColumns(np.int64(PAIRS), q0, q1, model, None, None), columns, refinement)
    c = _evaluate(np.int64(PAIRS), s_closest, q0, q1, model, None, None)
    least = np.full(m, np.inf)
    for k in range(c.shape[0]):
        for p in range(m):
            least[p] = min(least[p], c[k, p])
    return free, bounds.min(), int(np.argmin(least))
