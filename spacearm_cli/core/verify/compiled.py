"""The verifier's certificates compiled (numba, its own kernels): the twins of `geometry`'s numpy
references, what `verify_path` runs (`COMPILED`).

Each kernel repeats the steps of its reference in the same arithmetic: forward kinematics and capsule
axes in the order of sums of `frames_np` and `segments_of_frames_np`, the distances of `distances`, the
speed bounds summed joint by joint, and `certify_columns_np`'s rounds of bisection (which intervals are
halved, what is settled, when the budget stops it). So a fixed-base certificate gives the same verdict
and bounds to the last bit, where numpy's cos and sin are the C library's that numba calls (a test
checks which). A free-floating base solves Eq. 7 by an elimination of its own, not LAPACK's, and sums
the RK4 stages without forming the step matrices: the same to rounding (~1e-16 relative). A whole path's
edges are certified in one call. Kernels are ``njit(cache=True)``: compiled, or loaded from numba's
cache, on first use (`core.warmup` does it), never at import; numba's cache does not see edits to
`distances`, whose kernels these inline (delete ``core/verify/__pycache__`` after one).
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.floating.mass import MassProperties
from spacearm_cli.core.jit import njit
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.verify import geometry
from spacearm_cli.core.verify.distances import (
    _CORNERS_TUPLE,
    _EDGES_TUPLE,
    SKIP_MARGIN,
    _point_segment,
    _segment_box,
    _segment_segment,
)
from spacearm_cli.core.verify.geometry import (
    BOUND_GAP,
    EDGE_GRID,
    Evaluations,
    FloatingEdges,
    link_speed_constants_np,
    speed_constants_np,
)

# The kernels' arguments, grouped as `_arrays` and `_mass` build them from a `Problem`:
# the arm: (frame origins, capsule links, capsule segments, capsule radii);
_Arm = tuple[FloatArray, NDArray[np.int64], FloatArray, FloatArray]
# the world: (obstacle spheres, capsules, boxes, body spheres, capsules, boxes, capsules checked against
# the body, checked capsule pairs, the attitude limit [rad] (inf: none));
_World = tuple[
    FloatArray,
    FloatArray,
    FloatArray,
    FloatArray,
    FloatArray,
    FloatArray,
    NDArray[np.bool_],
    NDArray[np.int64],
    float,
]
# the chain's speed constants (`geometry.link_speed_constants_np`);
_Consts = tuple[FloatArray, FloatArray, FloatArray]
# a mass model (`_mass`), and the base along a free-floating edge: its RK4 nodes' quaternions, positions and
# twists (`_no_grid`: a fixed base's placeholder).
_Mass = tuple[FloatArray, FloatArray, FloatArray, float, FloatArray, FloatArray]
_Grid = tuple[FloatArray, FloatArray, FloatArray]


@njit(cache=True)
def _fk(origins: FloatArray, c: FloatArray, s: FloatArray, F: FloatArray) -> None:
    """`frames_np` of one configuration (its cosines c and sines s (N,)) into F (N+1, 3, 4): rows 0-2."""
    n = origins.shape[0] - 1
    for a in range(3):
        for b in range(4):
            F[0, a, b] = origins[0, a, b]
    for i in range(n + 1):
        if i:
            for a in range(3):
                r0, r1, r2, p = F[i - 1, a, 0], F[i - 1, a, 1], F[i - 1, a, 2], F[i - 1, a, 3]
                for b in range(3):
                    F[i, a, b] = r0 * origins[i, 0, b] + r1 * origins[i, 1, b] + r2 * origins[i, 2, b]
                F[i, a, 3] = r0 * origins[i, 0, 3] + r1 * origins[i, 1, 3] + r2 * origins[i, 2, 3] + p
        if i < n:
            ci, si = c[i], s[i]
            for a in range(3):
                t0, t1 = F[i, a, 0], F[i, a, 1]
                F[i, a, 0] = t0 * ci + t1 * si
                F[i, a, 1] = t1 * ci - t0 * si


@njit(cache=True)
def _axes(F: FloatArray, links: NDArray[np.int64], segs: FloatArray, S: FloatArray) -> None:
    """`segments_of_frames_np` of one configuration: capsule axes S (C, 2, 3) from frames F (N+1, 3, 4)."""
    for c in range(links.shape[0]):
        f = F[links[c]]
        for e in range(2):
            x0, x1, x2 = segs[c, e, 0], segs[c, e, 1], segs[c, e, 2]
            for a in range(3):
                S[c, e, a] = f[a, 0] * x0 + f[a, 1] * x1 + f[a, 2] * x2 + f[a, 3]


@njit(cache=True)
def _shapes_clearance(
    a: FloatArray,
    b: FloatArray,
    r: float,
    spheres: FloatArray,
    capsules: FloatArray,
    boxes: FloatArray,
    v: float = np.inf,
) -> float:
    """`geometry._shapes_clearance_np` of one segment a-b (3,) of radius r: its least clearance [m], or `v`
    if less.

    The boxes, whose distance costs most, are taken nearest first by a lower bound (the distance to the
    sphere around each: every point of a box is within its half-diagonal of its centre), and skipped
    where that bound is `distances.SKIP_MARGIN` above the least found: far more than the rounding of
    either, so a skipped box's clearance is above the least, which is the same to the last bit."""
    for m in range(spheres.shape[0]):
        sp = spheres[m]
        d = _point_segment(sp[0], sp[1], sp[2], a[0], a[1], a[2], b[0], b[1], b[2]) - r - sp[3]
        v = min(v, d)
    for m in range(capsules.shape[0]):
        cp = capsules[m]
        d = (
            _segment_segment(a[0], a[1], a[2], b[0], b[1], b[2], cp[0], cp[1], cp[2], cp[3], cp[4], cp[5])
            - r
            - cp[6]
        )
        v = min(v, d)
    count = boxes.shape[0]
    if count == 0:
        return v
    lower = np.empty(count)
    first = 0
    for m in range(count):
        bx = boxes[m]
        half = np.sqrt(bx[12] * bx[12] + bx[13] * bx[13] + bx[14] * bx[14])
        centre = _point_segment(bx[0], bx[1], bx[2], a[0], a[1], a[2], b[0], b[1], b[2])
        lower[m] = centre - half - r - bx[15]
        if lower[m] < lower[first]:
            first = m
    for t in range(count):
        m = first if t == 0 else (t - 1 if t <= first else t)  # the nearest first, then the others
        if lower[m] - SKIP_MARGIN >= v:
            continue
        v = min(v, _segment_box(a, b, boxes[m]) - r - boxes[m, 15])
    return v


@njit(cache=True)
def _pair_clearance(S: FloatArray, radii: FloatArray, i: int, j: int) -> float:
    """`geometry.pair_clearances_np` of capsules i and j of one configuration's axes S (C, 2, 3)."""
    d = _segment_segment(
        S[i, 0, 0], S[i, 0, 1], S[i, 0, 2], S[i, 1, 0], S[i, 1, 1], S[i, 1, 2],
        S[j, 0, 0], S[j, 0, 1], S[j, 0, 2], S[j, 1, 0], S[j, 1, 1], S[j, 1, 2],
    )  # fmt: skip
    return d - radii[i] - radii[j]


@njit(cache=True)
def _box_corners(box: FloatArray, out: FloatArray) -> None:
    """`geometry.box_corners_np` of one box (16,) into out (8, 3)."""
    for e in range(8):
        l0 = _CORNERS_TUPLE[e][0] * box[12]
        l1 = _CORNERS_TUPLE[e][1] * box[13]
        l2 = _CORNERS_TUPLE[e][2] * box[14]
        for a in range(3):
            out[e, a] = box[3 + 3 * a] * l0 + box[4 + 3 * a] * l1 + box[5 + 3 * a] * l2 + box[a]


@njit(cache=True)
def _box_shapes_clearance(
    box: FloatArray, spheres: FloatArray, capsules: FloatArray, boxes: FloatArray, v: float = np.inf
) -> float:
    """`geometry._boxes_to_shapes_np` of one (rounded) box (16,): its least clearance to the shapes [m],
    or `v` if less."""
    r = box[15]
    a, b = np.empty(3), np.empty(3)  # (contiguous: a slice would compile `_segment_box` a second time)
    for m in range(spheres.shape[0]):
        a[:] = spheres[m, :3]
        v = min(v, _segment_box(a, a, box) - r - spheres[m, 3])
    for m in range(capsules.shape[0]):
        a[:] = capsules[m, :3]
        b[:] = capsules[m, 3:6]
        v = min(v, _segment_box(a, b, box) - r - capsules[m, 6])
    if boxes.shape[0] == 0:
        return v
    mine = np.empty((8, 3))
    theirs = np.empty((8, 3))
    _box_corners(box, mine)
    for m in range(boxes.shape[0]):
        other = boxes[m]
        _box_corners(other, theirs)
        d = np.inf
        for e in range(12):
            i, j = _EDGES_TUPLE[e]
            d = min(d, _segment_box(mine[i], mine[j], other))
        for e in range(12):
            i, j = _EDGES_TUPLE[e]
            d = min(d, _segment_box(theirs[i], theirs[j], box))
        v = min(v, d - r - other[15])
    return v


@njit(cache=True)
def _body_clearances(
    body: tuple[FloatArray, FloatArray, FloatArray],
    obstacles: tuple[FloatArray, FloatArray, FloatArray],
    R: FloatArray,
    rb: FloatArray,
    out: FloatArray,
) -> None:
    """`geometry.body_obstacle_clearances_np` at one base pose (R (3, 3), r_b (3,)): each body shape's
    least clearance to the obstacles into out (B,), the body placed as `geometry.placed_body_np` does."""
    a, b = np.empty(3), np.empty(3)
    box = np.empty(16)
    spheres, capsules, boxes = body
    k = 0
    for m in range(spheres.shape[0]):
        for e in range(3):
            a[e] = R[e, 0] * spheres[m, 0] + R[e, 1] * spheres[m, 1] + R[e, 2] * spheres[m, 2] + rb[e]
        out[k] = _shapes_clearance(a, a, spheres[m, 3], obstacles[0], obstacles[1], obstacles[2])
        k += 1
    for m in range(capsules.shape[0]):
        c = capsules[m]
        for e in range(3):
            a[e] = R[e, 0] * c[0] + R[e, 1] * c[1] + R[e, 2] * c[2] + rb[e]
            b[e] = R[e, 0] * c[3] + R[e, 1] * c[4] + R[e, 2] * c[5] + rb[e]
        out[k] = _shapes_clearance(a, b, c[6], obstacles[0], obstacles[1], obstacles[2])
        k += 1
    for m in range(boxes.shape[0]):
        row = boxes[m]
        for e in range(3):
            box[e] = R[e, 0] * row[0] + R[e, 1] * row[1] + R[e, 2] * row[2] + rb[e]
            for f in range(3):
                box[3 + 3 * e + f] = R[e, 0] * row[3 + f] + R[e, 1] * row[6 + f] + R[e, 2] * row[9 + f]
        for e in range(12, 16):
            box[e] = row[e]
        out[k] = _box_shapes_clearance(box, obstacles[0], obstacles[1], obstacles[2])
        k += 1


# ---------------------------------------------------------------------------------------------
# The free-floating base: Eq. 6-7 in base axes (`momentum.momentum_base_axes_np`) and RK4.


@njit(cache=True)
def _twist(
    F: FloatArray,
    masses: FloatArray,
    coms: FloatArray,
    inertias: FloatArray,
    base_mass: float,
    base_com: FloatArray,
    base_inertia: FloatArray,
    dq: FloatArray,
    out: FloatArray,
) -> None:
    """`momentum.base_twists_np` of one configuration (frames F (N+1, 3, 4)): the base twist per unit s
    (6,) ``[v; ω]`` in base axes, zero momentum; `base_inertia` is I_b + m_b S(c_b)ᵀ S(c_b) (3, 3)."""
    n = F.shape[0] - 1
    Msuf = 0.0
    Csuf = np.zeros(3)
    Jsuf = np.zeros((3, 3))
    H = np.zeros((6, 7))  # [H_b | H_bm Δq]
    c = np.empty(3)
    RI = np.empty((3, 3))
    for j in range(n - 1, -1, -1):  # links N..1: the suffix sums over the links outboard of joint j
        R, p, m = F[j, :, :3], F[j, :, 3], masses[j]
        for a in range(3):
            c[a] = p[a] + (R[a, 0] * coms[j, 0] + R[a, 1] * coms[j, 1] + R[a, 2] * coms[j, 2])
        cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
        for a in range(3):
            for e in range(3):
                RI[a, e] = (
                    R[a, 0] * inertias[j, 0, e] + R[a, 1] * inertias[j, 1, e] + R[a, 2] * inertias[j, 2, e]
                )
        for a in range(3):  # J = R I Rᵀ + m (|c|² E − c cᵀ)
            for b in range(3):
                Jab = RI[a, 0] * R[b, 0] + RI[a, 1] * R[b, 1] + RI[a, 2] * R[b, 2]
                Jsuf[a, b] += Jab + m * ((cc if a == b else 0.0) - c[a] * c[b])
        Msuf += m
        for a in range(3):
            Csuf[a] += m * c[a]
        z0, z1, z2 = R[0, 2], R[1, 2], R[2, 2]
        # linear: z × (Csuf − Msuf p); angular: Jsuf z − Csuf × (z × p)
        w0, w1, w2 = Csuf[0] - Msuf * p[0], Csuf[1] - Msuf * p[1], Csuf[2] - Msuf * p[2]
        x0, x1, x2 = z1 * p[2] - z2 * p[1], z2 * p[0] - z0 * p[2], z0 * p[1] - z1 * p[0]
        lin = (z1 * w2 - z2 * w1, z2 * w0 - z0 * w2, z0 * w1 - z1 * w0)
        cross = (Csuf[1] * x2 - Csuf[2] * x1, Csuf[2] * x0 - Csuf[0] * x2, Csuf[0] * x1 - Csuf[1] * x0)
        for a in range(3):
            ang = Jsuf[a, 0] * z0 + Jsuf[a, 1] * z1 + Jsuf[a, 2] * z2 - cross[a]
            H[a, 6] += lin[a] * dq[j]
            H[3 + a, 6] += ang * dq[j]
    M = base_mass + Msuf
    rho = np.empty(3)
    for a in range(3):
        rho[a] = (base_mass * base_com[a] + Csuf[a]) / M
    S = np.array([[0.0, -rho[2], rho[1]], [rho[2], 0.0, -rho[0]], [-rho[1], rho[0], 0.0]])
    for a in range(3):
        H[a, a] = M
        for b in range(3):
            H[a, 3 + b] = -M * S[a, b]
            H[3 + a, b] = M * S[a, b]
            H[3 + a, 3 + b] = base_inertia[a, b] + Jsuf[a, b]
    for col in range(6):  # Gaussian elimination with partial pivoting (as LAPACK's dgesv)
        piv = col
        for r in range(col + 1, 6):
            if abs(H[r, col]) > abs(H[piv, col]):
                piv = r
        if piv != col:
            for e in range(7):
                H[col, e], H[piv, e] = H[piv, e], H[col, e]
        for r in range(col + 1, 6):
            f = H[r, col] / H[col, col]
            for e in range(col, 7):
                H[r, e] -= f * H[col, e]
    for r in range(5, -1, -1):
        x = H[r, 6]
        for e in range(r + 1, 6):
            x -= H[r, e] * out[e]
        out[r] = x / H[r, r]
    for r in range(6):
        out[r] = -out[r]


@njit(cache=True)
def _rotation(q: FloatArray, R: FloatArray) -> None:
    """`momentum.quat_matrices_np` of one quaternion (4,) into R (3, 3)."""
    nrm = np.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    w, x, y, z = q[0] / nrm, q[1] / nrm, q[2] / nrm, q[3] / nrm
    R[0, 0], R[0, 1], R[0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)
    R[1, 0], R[1, 1], R[1, 2] = 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)
    R[2, 0], R[2, 1], R[2, 2] = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)


@njit(cache=True)
def _rate(q: FloatArray, tw: FloatArray, R: FloatArray, dq_out: FloatArray, dr_out: FloatArray) -> None:
    """`momentum.rk4_step_np`'s stage rate: ``½ q ⊗ (0, ω^b)`` (4,) and ``R(q) v^b`` (3,)."""
    wx, wy, wz = tw[3], tw[4], tw[5]
    dq_out[0] = 0.5 * (-q[1] * wx - q[2] * wy - q[3] * wz)
    dq_out[1] = 0.5 * (q[0] * wx + q[2] * wz - q[3] * wy)
    dq_out[2] = 0.5 * (q[0] * wy - q[1] * wz + q[3] * wx)
    dq_out[3] = 0.5 * (q[0] * wz + q[1] * wy - q[2] * wx)
    _rotation(q, R)
    for a in range(3):
        dr_out[a] = R[a, 0] * tw[0] + R[a, 1] * tw[1] + R[a, 2] * tw[2]


@njit(cache=True)
def _rk4(
    quat: FloatArray,
    r: FloatArray,
    t0: FloatArray,
    tm: FloatArray,
    t1: FloatArray,
    h: float,
    quat_out: FloatArray,
    r_out: FloatArray,
) -> None:
    """`momentum.rk4_step_np` of one pose: one RK4 step of length h (quaternion normalised)."""
    R = np.empty((3, 3))
    kq = np.empty((4, 4))
    kr = np.empty((4, 3))
    stage = np.empty(4)
    _rate(quat, t0, R, kq[0], kr[0])
    for i, (tw, f) in enumerate(((tm, 0.5), (tm, 0.5), (t1, 1.0))):
        for a in range(4):
            stage[a] = quat[a] + f * h * kq[i, a]
        _rate(stage, tw, R, kq[i + 1], kr[i + 1])
    for a in range(4):
        quat_out[a] = quat[a] + (h / 6.0) * (kq[0, a] + 2 * kq[1, a] + 2 * kq[2, a] + kq[3, a])
    o = quat_out
    nrm = np.sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2] + o[3] * o[3])
    for a in range(4):
        quat_out[a] /= nrm
    for a in range(3):
        r_out[a] = r[a] + (h / 6.0) * (kr[0, a] + 2 * kr[1, a] + 2 * kr[2, a] + kr[3, a])


# ---------------------------------------------------------------------------------------------
# One batch of configurations of an edge: the columns a certificate bisects.

FIXED, PAIRS, FLOATING, ATTITUDE = 0, 1, 2, 3  # what `_evaluate` computes (`geometry.edge_clearances_np`
# and its pairs' least, `geometry.edge_pair_clearances_np`, `geometry.floating_columns_np`, the column of
# `geometry.certify_attitude_np`). The kernels pass them as `np.int64(...)`: a module constant is a
# literal to numba, which would compile `_certify` and `_evaluate` once for each of them.


@njit(cache=True)
def _evaluate(
    kind: np.int64,
    s: FloatArray,
    q0: FloatArray,
    q1: FloatArray,
    arm: _Arm,
    world: _World,
    mass: _Mass | None,
    grid: _Grid | None,
) -> FloatArray:
    """The columns of `kind` at parameters s (K,) of the edge q0 -> q1 (`mass` and `grid` None for FIXED
    and PAIRS: numba then compiles the kernel without the free-floating branches): FIXED (K, C + P + 1),
    each capsule's clearance to the obstacles and the body, each pair's, their least; PAIRS (K, P);
    FLOATING (K, 2C + P + B), then each body shape's to the obstacles, with the base poses from `grid`
    (the RK4 nodes' quats, r_b, twists); ATTITUDE (K, 1), the attitude limit less the base's rotation
    angle."""
    origins, links, segs, radii = arm
    obstacles = (world[0], world[1], world[2])
    body = (world[3], world[4], world[5])
    checked, pairs = world[6], world[7]
    n = origins.shape[0] - 1
    C, P = links.shape[0], pairs.shape[0]
    B = body[0].shape[0] + body[1].shape[0] + body[2].shape[0]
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
        if mass is not None and kind >= FLOATING:  # FLOATING, ATTITUDE: `geometry.floating_poses_np`
            node = min(max(int(np.floor(s[k] * steps)), 0), steps - 1)
            h = s[k] - node / steps
            u = node / steps + h / 2
            for j in range(n):
                cs[j], sn[j] = np.cos(q0[j] + u * dq[j]), np.sin(q0[j] + u * dq[j])
            _fk(origins, cs, sn, F)
            _twist(F, mass[0], mass[1], mass[2], mass[3], mass[4], mass[5], dq, t_m)
        for j in range(n):
            cs[j], sn[j] = np.cos(q0[j] + s[k] * dq[j]), np.sin(q0[j] + s[k] * dq[j])
        _fk(origins, cs, sn, F)
        if mass is not None and kind == ATTITUDE:
            _twist(F, mass[0], mass[1], mass[2], mass[3], mass[4], mass[5], dq, t_s)
            _rk4(quats[node], pos[node], twist[node], t_m, t_s, h, qt, rb)
            v = np.sqrt(qt[1] * qt[1] + qt[2] * qt[2] + qt[3] * qt[3])
            out[k, 0] = world[8] - 2.0 * np.arctan2(v, abs(qt[0]))
            continue
        _axes(F, links, segs, S)
        first = 0
        if kind == FIXED:
            for c in range(C):
                v = _shapes_clearance(S[c, 0], S[c, 1], radii[c], obstacles[0], obstacles[1], obstacles[2])
                if checked[c]:
                    v = _shapes_clearance(S[c, 0], S[c, 1], radii[c], body[0], body[1], body[2], v)
                out[k, c] = v
            first = C
        elif mass is not None and kind == FLOATING:
            _twist(F, mass[0], mass[1], mass[2], mass[3], mass[4], mass[5], dq, t_s)
            _rk4(quats[node], pos[node], twist[node], t_m, t_s, h, qt, rb)
            _rotation(qt, R)
            for c in range(C):
                for e in range(2):
                    for a in range(3):
                        X[c, e, a] = (
                            R[a, 0] * S[c, e, 0] + R[a, 1] * S[c, e, 1] + R[a, 2] * S[c, e, 2] + rb[a]
                        )
                out[k, c] = _shapes_clearance(
                    X[c, 0], X[c, 1], radii[c], obstacles[0], obstacles[1], obstacles[2]
                )
                out[k, C + c] = np.inf
                if checked[c]:
                    out[k, C + c] = _shapes_clearance(S[c, 0], S[c, 1], radii[c], body[0], body[1], body[2])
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
# Speed bounds (`geometry.link_speed_bounds_np`, `momentum.capsule_speed_bounds_np`), summed in joint order.


@njit(cache=True)
def _link_speeds(
    dq: FloatArray, consts: _Consts, links: NDArray[np.int64], pairs: NDArray[np.int64]
) -> tuple[FloatArray, FloatArray]:
    """`geometry.link_speed_bounds_np` with its constants (`link_speed_constants_np`): (u (C,), w (P,))."""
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
def _capsule_speeds(
    dq: FloatArray,
    links: NDArray[np.int64],
    cum: FloatArray,
    reach: FloatArray,
    rr: FloatArray,
    m: FloatArray,
    M: float,
    G: FloatArray,
    D: FloatArray,
    lam_max: FloatArray,
    lam: float,
) -> tuple[FloatArray, FloatArray, float, float]:
    """`momentum.capsule_speed_bounds_np` with its constants (`SpeedConstants`): (Σ_I (C,), relative (C,)),
    and `momentum.base_speeds_np`'s bounds on |ω| and on the centre of mass's speed."""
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


# ---------------------------------------------------------------------------------------------
# `geometry.certify_columns_np`, the same rounds in the same arithmetic.


@njit(cache=True)
def _certify(
    kind: np.int64,
    q0: FloatArray,
    q1: FloatArray,
    arm: _Arm,
    world: _World,
    mass: _Mass | None,
    grid: _Grid | None,
    speeds: FloatArray,
    gaps: FloatArray,
    decide: int,
    cap: float,
    s0: FloatArray,
    max_rounds: int,
    max_evaluations: int,
    fraction: float,
) -> tuple[bool, FloatArray]:
    """`geometry.certify_columns_np` of the columns `_evaluate(kind, ...)` on the grid s0: (free, bounds)."""
    c = _evaluate(kind, s0, q0, q1, arm, world, mass, grid)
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
        c_mid = _evaluate(kind, mid, q0, q1, arm, world, mass, grid)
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
    q0: FloatArray,
    q1: FloatArray,
    arm: _Arm,
    world: _World,
    consts: _Consts,
    gap0: float,
    gap1: float,
    s0: FloatArray,
    fraction: float,
) -> tuple[bool, FloatArray]:
    """`geometry.certify_edge_parts_np`: (free, [bound to everything, the pairs' bound])."""
    links, pairs = arm[1], world[7]
    n, m = links.shape[0], pairs.shape[0]
    u, w = _link_speeds(q1 - q0, consts, links, pairs)
    speeds = np.empty(n + m + 1)
    speeds[:n], speeds[n : n + m] = u, w
    speeds[n + m] = w.max() if m else 0.0
    gaps = np.full(n + m + 1, gap0)
    gaps[n + m] = gap1
    free, bounds = _certify(
        np.int64(FIXED),
        q0,
        q1,
        arm,
        world,
        None,
        None,
        speeds,
        gaps,
        n + m,
        np.inf,
        s0,
        60,
        100_000,
        fraction,
    )
    pairs_bound = max(bounds[n : n + m].min() if m else np.inf, bounds[n + m])
    out = np.empty(2)
    out[0], out[1] = bounds[: n + m].min(), pairs_bound
    return free, out


@njit(cache=True)
def _fixed_edges(
    Q: FloatArray, arm: _Arm, world: _World, consts: _Consts, s0: FloatArray, fraction: float
) -> tuple[NDArray[np.bool_], FloatArray]:
    """`geometry.certify_fixed_edges_np`: each edge of Q certified with bounds not tightened."""
    edges = Q.shape[0] - 1
    free, parts = np.zeros(max(edges, 0), dtype=np.bool_), np.empty((max(edges, 0), 2))
    for k in range(edges):
        free[k], parts[k] = _edge_parts(Q[k], Q[k + 1], arm, world, consts, np.inf, np.inf, s0, fraction)
    return free, parts


# The speed constants of a free-floating problem as `_floating_edges` takes them (`SpeedConstants`'s fields).
_SpeedConsts = tuple[
    NDArray[np.int64],
    FloatArray,
    FloatArray,
    FloatArray,
    FloatArray,
    float,
    FloatArray,
    FloatArray,
    FloatArray,
    float,
    FloatArray,
]


@njit(cache=True)
def _floating_edges(
    Q: FloatArray,
    arm: _Arm,
    world: _World,
    mass: _Mass,
    lconsts: _Consts,
    sc: _SpeedConsts,
    base_steps: int,
    refined: int,
    gap: float,
    cap: float,
    s0: FloatArray,
    fraction: float,
) -> tuple[NDArray[np.bool_], FloatArray, FloatArray, FloatArray, FloatArray, NDArray[np.bool_]]:
    """`geometry.certify_floating_edges_np`: (free (E,), bounds (E, 3), coarse and fine end poses (E, 7),
    the largest rotation angle at the fine nodes (E,), the attitude certified (E,))."""
    origins, links, pairs = arm[0], arm[1], world[7]
    n, C, m = origins.shape[0] - 1, links.shape[0], pairs.shape[0]
    edges = max(Q.shape[0] - 1, 0)
    free, parts = np.zeros(edges, dtype=np.bool_), np.empty((edges, 3))
    angles, attitude_ok = np.empty(edges), np.ones(edges, dtype=np.bool_)
    coarse, fine = np.zeros((edges + 1, 7)), np.zeros((edges + 1, 7))
    coarse[0, 0] = fine[0, 0] = 1.0  # Σ_b(0) = Σ_I
    B = sc[10].shape[0]
    gaps = np.full(2 * C + m + B, gap)
    for k in range(edges):
        q0, q1 = Q[k], Q[k + 1]
        dq = q1 - q0
        quats, pos, _ = _integrate_edge(origins, n, mass, q0, dq, coarse[k, :4], coarse[k, 4:], base_steps)
        coarse[k + 1, :4], coarse[k + 1, 4:] = quats[-1], pos[-1]
        grid = _integrate_edge(origins, n, mass, q0, dq, fine[k, :4], fine[k, 4:], refined)
        inertial, relative, omega, drift = _capsule_speeds(
            dq, sc[0], sc[1], sc[2], sc[3], sc[4], sc[5], sc[6], sc[7], sc[8], sc[9]
        )
        _, w = _link_speeds(dq, lconsts, links, pairs)
        speeds = np.concatenate((inertial, relative, w, omega * sc[10] + drift))
        free[k], bounds = _certify(
            np.int64(FLOATING),
            q0,
            q1,
            arm,
            world,
            mass,
            grid,
            speeds,
            gaps,
            speeds.shape[0],
            cap,
            s0,
            60,
            100_000,
            fraction,
        )
        parts[k, 0] = bounds.min()
        parts[k, 1] = bounds[2 * C : 2 * C + m].min() if m else np.inf
        parts[k, 2] = bounds[2 * C + m :].min() if B else np.inf
        fine[k + 1, :4], fine[k + 1, 4:] = grid[0][-1], grid[1][-1]
        top = 0.0
        for e in range(grid[0].shape[0]):
            qe = grid[0][e]
            top = max(
                top, 2.0 * np.arctan2(np.sqrt(qe[1] * qe[1] + qe[2] * qe[2] + qe[3] * qe[3]), abs(qe[0]))
            )
        angles[k] = top
        if np.isfinite(world[8]):
            one = np.full(1, omega)
            attitude_ok[k], _ = _certify(
                np.int64(ATTITUDE), q0, q1, arm, world, mass, grid, one, np.full(1, np.inf), one.shape[0],
                np.inf, s0, 60, 100_000, fraction,
            )  # fmt: skip
    return free, parts, coarse[1:], fine[1:], angles, attitude_ok


@njit(cache=True)
def _integrate_edge(
    origins: FloatArray,
    n: int,
    mass: _Mass,
    q0: FloatArray,
    dq: FloatArray,
    quat: FloatArray,
    r: FloatArray,
    steps: int,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """`momentum.integrate_edge_np` (the verifier's FK): quats (steps+1, 4), r_b (steps+1, 3), node twists
    (steps+1, 6)."""
    nodes = 2 * steps + 1
    F = np.empty((n + 1, 3, 4))
    cs, sn = np.empty(n), np.empty(n)
    twist = np.empty((nodes, 6))
    for k in range(nodes):
        u = k / (nodes - 1)
        for j in range(n):
            cs[j], sn[j] = np.cos(q0[j] + u * dq[j]), np.sin(q0[j] + u * dq[j])
        _fk(origins, cs, sn, F)
        _twist(F, mass[0], mass[1], mass[2], mass[3], mass[4], mass[5], dq, twist[k])
    quats, pos = np.empty((steps + 1, 4)), np.empty((steps + 1, 3))
    quats[0], pos[0] = quat, r
    for k in range(steps):
        _rk4(
            quats[k],
            pos[k],
            twist[2 * k],
            twist[2 * k + 1],
            twist[2 * k + 2],
            1.0 / steps,
            quats[k + 1],
            pos[k + 1],
        )
    return quats, pos, twist[::2].copy()


@njit(cache=True)
def _pairs_certificate(
    q0: FloatArray,
    q1: FloatArray,
    arm: _Arm,
    world: _World,
    consts: _Consts,
    s0: FloatArray,
    s_closest: FloatArray,
    gap: float,
    fraction: float,
) -> tuple[bool, float, int]:
    """`geometry.certify_pairs_np`: (certified, bound, the closest pair's index in `pairs`)."""
    links, pairs = arm[1], world[7]
    m = pairs.shape[0]
    _, w = _link_speeds(q1 - q0, consts, links, pairs)
    free, bounds = _certify(
        np.int64(PAIRS),
        q0,
        q1,
        arm,
        world,
        None,
        None,
        w,
        np.full(m, gap),
        m,
        np.inf,
        s0,
        60,
        100_000,
        fraction,
    )
    c = _evaluate(np.int64(PAIRS), s_closest, q0, q1, arm, world, None, None)
    least = np.full(m, np.inf)
    for k in range(c.shape[0]):
        for p in range(m):
            least[p] = min(least[p], c[k, p])
    return free, bounds.min(), int(np.argmin(least))


# ---------------------------------------------------------------------------------------------
# The wrappers: a problem's arrays as the kernels take them.


class _Arrays(NamedTuple):
    arm: _Arm
    world: _World
    consts: _Consts  # `geometry.link_speed_constants_np`


@lru_cache(maxsize=16)
def _arrays(problem: Problem) -> _Arrays:
    """The arrays of `problem` the kernels take, as writable copies (one array type for the kernels
    whatever flags the problem's have, so that the warm-up's compile serves every problem; a `Problem`
    hashes by identity)."""
    chain, o, b = problem.chain, problem.obstacles, problem.body
    checked = np.zeros(chain.capsule_links.shape[0], dtype=np.bool_)
    if len(b):
        checked = ~np.isin(chain.capsule_links, list(problem.mounted_links))
    f, i = _q, _ints
    cum, far, start = link_speed_constants_np(chain)
    return _Arrays(
        (f(chain.origins), i(chain.capsule_links), f(chain.segments), f(chain.link_radii)),
        (
            f(o.spheres),
            f(o.capsules),
            f(o.boxes),
            f(b.spheres),
            f(b.capsules),
            f(b.boxes),
            checked,
            i(problem.pairs),
            np.inf if problem.max_attitude_change is None else float(problem.max_attitude_change),
        ),
        (f(cum), f(far), f(start)),
    )


def _q(x: FloatArray) -> FloatArray:
    """A writable float64 copy: one array type for the kernels, whatever flags the caller's has."""
    return np.array(x, dtype=np.float64)


def _ints(x: NDArray[np.int64]) -> NDArray[np.int64]:
    """A writable int64 copy (as `_q`)."""
    return np.array(x, dtype=np.int64)


def _mass(mass: MassProperties) -> _Mass:
    """A mass model as `_twist` takes it."""
    cb = mass.base_com
    base = mass.base_inertia + mass.base_mass * (np.dot(cb, cb) * np.eye(3) - np.outer(cb, cb))
    return (
        _q(mass.link_masses),
        _q(mass.link_coms),
        _q(mass.link_inertias),
        float(mass.base_mass),
        _q(cb),
        base,
    )


_S0 = np.linspace(0.0, 1.0, EDGE_GRID + 1)  # the certificates' first grid (as `certify_columns_np`'s)
_S65 = np.linspace(0.0, 1.0, 65)  # where `certify_pairs_np` looks for the closest pair


def edge_clearances(problem: Problem, q0: FloatArray, q1: FloatArray, s: FloatArray) -> FloatArray:
    """Compiled `geometry.edge_clearances_np`: (K, C + P) [m] at parameters s (K,)."""
    a = _arrays(problem)
    out = _evaluate(np.int64(FIXED), _q(s), _q(q0), _q(q1), a.arm, a.world, None, None)
    return out[:, :-1]


def edge_pair_clearances(problem: Problem, q0: FloatArray, q1: FloatArray, s: FloatArray) -> FloatArray:
    """Compiled `geometry.edge_pair_clearances_np`: (K, P) [m] at parameters s (K,)."""
    a = _arrays(problem)
    return _evaluate(np.int64(PAIRS), _q(s), _q(q0), _q(q1), a.arm, a.world, None, None)


def floating_columns(
    problem: Problem,
    q0: FloatArray,
    q1: FloatArray,
    quats: FloatArray,
    pos: FloatArray,
    twist: FloatArray,
    s: FloatArray,
) -> FloatArray:
    """Compiled `geometry.floating_columns_np`: (K, 2C + P) [m] at parameters s (K,)."""
    assert problem.mass is not None, "a free-floating problem"
    a = _arrays(problem)
    grid = (np.ascontiguousarray(quats), np.ascontiguousarray(pos), np.ascontiguousarray(twist))
    return _evaluate(np.int64(FLOATING), _q(s), _q(q0), _q(q1), a.arm, a.world, _mass(problem.mass), grid)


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
    dq = _q(q1) - _q(q0)
    return _integrate_edge(_q(chain.origins), chain.n_joints, _mass(mass), _q(q0), dq, _q(quat), _q(r), steps)


def certify_edge_parts(
    problem: Problem, q0: FloatArray, q1: FloatArray, gap: float | FloatArray = BOUND_GAP
) -> tuple[bool, FloatArray]:
    """Compiled `geometry.certify_edge_parts_np` (bit-equal)."""
    a = _arrays(problem)
    g = np.broadcast_to(np.asarray(gap, dtype=np.float64), (2,))
    free, bounds = _edge_parts(
        q0, q1, a.arm, a.world, a.consts, float(g[0]), float(g[1]), _S0, geometry.BOUND_FRACTION
    )
    return bool(free), bounds


def certify_pairs(problem: Problem, q0: FloatArray, q1: FloatArray) -> tuple[bool, float, tuple[int, int]]:
    """Compiled `geometry.certify_pairs_np` (bit-equal)."""
    a = _arrays(problem)
    free, bound, p = _pairs_certificate(
        _q(q0), _q(q1), a.arm, a.world, a.consts, _S0, _S65, BOUND_GAP, geometry.BOUND_FRACTION
    )
    c, d = problem.pairs[p]
    links = problem.chain.capsule_links
    return bool(free), float(bound), (int(links[c]), int(links[d]))


def certify_fixed_edges(problem: Problem, Q: FloatArray) -> tuple[NDArray[np.bool_], FloatArray]:
    """Compiled `geometry.certify_fixed_edges_np` (bit-equal)."""
    a = _arrays(problem)
    return _fixed_edges(
        _q(Q).reshape(-1, problem.chain.n_joints), a.arm, a.world, a.consts, _S0, geometry.BOUND_FRACTION
    )


def certify_floating_edges(
    problem: Problem, Q: FloatArray, base_steps: int, refined: int, cap: float
) -> FloatingEdges:
    """Compiled `geometry.certify_floating_edges_np` (to rounding: its own elimination for Eq. 7)."""
    a, chain = _arrays(problem), problem.chain
    assert problem.mass is not None
    k = speed_constants_np(problem)
    sc = (
        _ints(k.links),
        _q(k.cum),
        _q(k.reach),
        _q(k.rr),
        _q(k.m),
        float(k.M),
        _q(k.G),
        _q(k.D),
        _q(k.lam_max),
        float(k.lam),
        _q(k.D_body),
    )
    Q = _q(Q).reshape(-1, chain.n_joints)
    mass = _mass(problem.mass)
    gap, fraction = BOUND_GAP, geometry.BOUND_FRACTION  # read at each call, as `certify_columns_np` does
    return FloatingEdges(
        *_floating_edges(
            Q, a.arm, a.world, mass, a.consts, sc, base_steps, refined, gap, float(cap), _S0, fraction
        )
    )


COMPILED = Evaluations(certify_edge_parts, certify_pairs, certify_fixed_edges, certify_floating_edges)
