"""The columns a compiled certificate bisects (numba, the verifier's own kernels): at a batch of parameters
of one edge, each capsule's clearance to the obstacles and the body, each checked pair's, each body
shape's to the obstacles, or a free-floating base's attitude margin (`_evaluate`, the twin of
`clearances.edge_clearances_np`, `clearances.edge_pair_clearances_np`,
`floating_edges.floating_columns_np` and the column of `floating_edges.certify_attitude_np`), and the
proven bounds on how fast they change (`fixed_edges.link_speed_bounds_np`,
`momentum.capsule_speed_bounds_np`), summed joint by joint in the same order."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.jit import njit
from spacearm_cli.core.verify.compiled_base import _rk4, _rotation, _twist
from spacearm_cli.core.verify.compiled_geometry import (
    _axes,
    _body_clearances,
    _fk,
    _pair_clearance,
    _shapes_clearance,
)
from spacearm_cli.core.verify.momentum import SpeedConstants
from spacearm_cli.core.verify.records import BaseGrid, LinkSpeeds, MassModel, Model

FIXED, PAIRS, FLOATING, ATTITUDE = 0, 1, 2, 3  # what `_evaluate` computes (`clearances.edge_clearances_np`
# and its pairs' least, `clearances.edge_pair_clearances_np`, `floating_edges.floating_columns_np`, the
# column of `floating_edges.certify_attitude_np`). The kernels pass them as `np.int64(...)`: a module
# constant is a literal to numba, which would compile `_certify` and `_evaluate` once for each of them.


@njit(cache=True)
def _evaluate(
    kind: np.int64,
    s: FloatArray,
    q0: FloatArray,
    q1: FloatArray,
    model: Model,
    mass: MassModel | None,
    grid: BaseGrid | None,
) -> FloatArray:
    """The columns of `kind` at parameters s (K,) of the edge q0 -> q1 (`mass` and `grid` None for FIXED
    and PAIRS: numba then compiles the kernel without the free-floating branches): FIXED (K, C + P + 1),
    each capsule's clearance to the obstacles and the body, each pair's, their least; PAIRS (K, P);
    FLOATING (K, 2C + P + B), then each body shape's to the obstacles, with the base poses from `grid`
    (the RK4 nodes' quats, r_b, twists); ATTITUDE (K, 1), the attitude limit less the base's rotation
    angle."""
    origins, links, segs, radii = model.arm
    scene = model.scene
    obstacles, body, checked, pairs = scene.obstacles, scene.body, scene.checked, scene.pairs
    n = origins.shape[0] - 1
    C, P = links.shape[0], pairs.shape[0]
    B = body.spheres.shape[0] + body.capsules.shape[0] + body.boxes.shape[0]
    dq = q1 - q0
    if kind == FIXED:
        width = C + P + 1
    elif kind == PAIRS:
        width = P
    elif kind == FLOATING:
        width = 2 * C + P + B
    else:
        width = 1
    out = np.empty((s.shape[0], width))
    F = np.empty((n + 1, 3, 4))
    S = np.empty((C, 2, 3))
    X = np.empty((C, 2, 3))
    cs, sn = np.empty(n), np.empty(n)
    t_s, t_m = np.empty(6), np.empty(6)
    qt, rb = np.empty(4), np.empty(3)
    R = np.empty((3, 3))
    if grid is not None:
        quats, pos, twist = grid
        steps = quats.shape[0] - 1
    for k in range(s.shape[0]):
        if mass is not None and kind >= FLOATING:  # FLOATING, ATTITUDE: `floating_edges.floating_poses_np`
            node = min(max(int(np.floor(s[k] * steps)), 0), steps - 1)
            h = s[k] - node / steps
            u = node / steps + h / 2
            for j in range(n):
                cs[j], sn[j] = np.cos(q0[j] + u * dq[j]), np.sin(q0[j] + u * dq[j])
            _fk(origins, cs, sn, F)
            _twist(F, mass, dq, t_m)
        for j in range(n):
            cs[j], sn[j] = np.cos(q0[j] + s[k] * dq[j]), np.sin(q0[j] + s[k] * dq[j])
        _fk(origins, cs, sn, F)
        if mass is not None and kind == ATTITUDE:
            _twist(F, mass, dq, t_s)
            _rk4(quats[node], pos[node], twist[node], t_m, t_s, h, qt, rb)
            v = np.sqrt(qt[1] * qt[1] + qt[2] * qt[2] + qt[3] * qt[3])
            out[k, 0] = scene.max_attitude - 2.0 * np.arctan2(v, abs(qt[0]))
            continue
        _axes(F, links, segs, S)
        first = 0
        if kind == FIXED:
            for c in range(C):
                v = _shapes_clearance(S[c, 0], S[c, 1], radii[c], obstacles)
                if checked[c]:
                    v = _shapes_clearance(S[c, 0], S[c, 1], radii[c], body, v)
                out[k, c] = v
            first = C
        elif mass is not None and kind == FLOATING:
            _twist(F, mass, dq, t_s)
            _rk4(quats[node], pos[node], twist[node], t_m, t_s, h, qt, rb)
            _rotation(qt, R)
            for c in range(C):
                for e in range(2):
                    for a in range(3):
                        X[c, e, a] = (
                            R[a, 0] * S[c, e, 0] + R[a, 1] * S[c, e, 1] + R[a, 2] * S[c, e, 2] + rb[a]
                        )
                out[k, c] = _shapes_clearance(X[c, 0], X[c, 1], radii[c], obstacles)
                out[k, C + c] = np.inf
                if checked[c]:
                    out[k, C + c] = _shapes_clearance(S[c, 0], S[c, 1], radii[c], body)
            _body_clearances(body, obstacles, R, rb, out[k, 2 * C + P :])
            first = 2 * C
        least = np.inf
        for p in range(P):
            d = _pair_clearance(S, radii, pairs[p, 0], pairs[p, 1])
            out[k, first + p] = d
            least = min(least, d)
        if kind == FIXED:
            out[k, C + P] = least
    return out


# ---------------------------------------------------------------------------------------------
# Speed bounds (`fixed_edges.link_speed_bounds_np`, `momentum.capsule_speed_bounds_np`), summed in joint
# order.


@njit(cache=True)
def _link_speeds(
    dq: FloatArray, consts: LinkSpeeds, links: NDArray[np.int64], pairs: NDArray[np.int64]
) -> tuple[FloatArray, FloatArray]:
    """`fixed_edges.link_speed_bounds_np` with its constants (`fixed_edges.link_speed_constants_np`):
    (u (C,), w (P,))."""
    cum, far, start = consts
    u = np.zeros(links.shape[0])
    by_i, by_j = np.zeros(pairs.shape[0]), np.zeros(pairs.shape[0])
    for k in range(cum.shape[0]):
        a = abs(dq[k])
        for c in range(links.shape[0]):
            if k <= links[c]:
                u[c] += a * (far[c] - cum[k])
        for p in range(pairs.shape[0]):
            c, d = pairs[p, 0], pairs[p, 1]
            if links[c] < k <= links[d]:
                by_i[p] += a * (far[d] - cum[k])
                by_j[p] += a * (cum[k] - start[c])
    return u, np.minimum(by_i, by_j)


@njit(cache=True)
def _capsule_speeds(dq: FloatArray, k: SpeedConstants) -> tuple[FloatArray, FloatArray, float, float]:
    """`momentum.capsule_speed_bounds_np` with its constants `k`: (Σ_I (C,), relative (C,)), and
    `momentum.base_speeds_np`'s bounds on |ω| and on the centre of mass's speed."""
    links, cum, reach, rr, m, G, lam_max = k.links, k.cum, k.reach, k.rr, k.m, k.G, k.lam_max
    M, D, lam = k.M, k.D, k.lam
    n = dq.shape[0]
    u, Cs = np.zeros(links.shape[0]), np.zeros(n)
    for j in range(n):
        a = abs(dq[j])
        for c in range(links.shape[0]):
            if j <= links[c]:
                u[c] += a * (reach[c] - cum[j])
        for i in range(j, n):
            Cs[i] += a * (cum[i] - cum[j] + rr[i])
    spin, drift, om = 0.0, 0.0, 0.0
    for i in range(n):
        om += abs(dq[i])
        spin += lam_max[i] * om + m[i] * G[i] * Cs[i]
        drift += m[i] * Cs[i]
    omega = spin / lam
    return omega * D + drift / M + u, u, omega, drift / M
