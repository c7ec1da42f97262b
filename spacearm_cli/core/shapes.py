"""Exact distances from a link's axis (a segment) to the other primitives, as compiled kernels.

Shapes are rows of plain numbers [m]:

* a sphere ``[x, y, z, r]`` (4);
* a capsule ``[a (3), b (3), r]`` (7): the points within r of the segment a-b;
* a box ``[c (3), R (9, row-major), h (3), r]`` (16): the points within r of the solid box centred at c
  with half edge lengths h and axes the columns of R (R maps box coordinates into the frame of c). A
  plain box has r = 0; a free-floating base grows r to cover an obstacle's drift along an edge.

A link's clearance to a shape is the distance between their cores (segment, segment or solid box) minus
both radii; ``<= 0`` is a collision (Eq. 12 of the paper, for every shape).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from spacearm_cli.core.arrays import FloatArray

SPHERE_COLUMNS = 4
CAPSULE_COLUMNS = 7
BOX_COLUMNS = 16


@njit(cache=True, inline="always")
def _clamp01(x: float) -> float:
    return min(1.0, max(0.0, x))


@njit(cache=True)
def segment_segment_distance(p0: FloatArray, p1: FloatArray, q0: FloatArray, q1: FloatArray) -> float:
    """Distance [m] between segments p0-p1 and q0-q1 (3,) each, points allowed (see `segments_distance`)."""
    return segments_distance(
        p1[0] - p0[0],
        p1[1] - p0[1],
        p1[2] - p0[2],
        q1[0] - q0[0],
        q1[1] - q0[1],
        q1[2] - q0[2],
        p0[0] - q0[0],
        p0[1] - q0[1],
        p0[2] - q0[2],
    )


@njit(cache=True, inline="always")
def segments_distance(
    ux: float, uy: float, uz: float, vx: float, vy: float, vz: float, wx: float, wy: float, wz: float
) -> float:
    """Distance [m] between segments p0 + s u and q0 + t v (s, t in [0, 1]) with w = p0 − q0.

    The closest parameters are found by clamping: s from the two lines' normal equations, t as the best
    for that s, then s again for a clamped t (Ericson, Real-Time Collision Detection, 5.1.9).
    """
    a = ux * ux + uy * uy + uz * uz
    e = vx * vx + vy * vy + vz * vz
    f = vx * wx + vy * wy + vz * wz
    s = 0.0
    t = 0.0
    if a <= 0.0 and e <= 0.0:
        pass
    elif a <= 0.0:
        t = _clamp01(f / e)
    else:
        c = ux * wx + uy * wy + uz * wz
        if e <= 0.0:
            s = _clamp01(-c / a)
        else:
            b = ux * vx + uy * vy + uz * vz
            denom = a * e - b * b
            if denom > 0.0:
                s = _clamp01((b * f - c * e) / denom)
            t = (b * s + f) / e
            if t < 0.0:
                t = 0.0
                s = _clamp01(-c / a)
            elif t > 1.0:
                t = 1.0
                s = _clamp01((b - c) / a)
    dx = wx + s * ux - t * vx
    dy = wy + s * uy - t * vy
    dz = wz + s * uz - t * vz
    return np.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True)
def segment_box_distance(a: FloatArray, b: FloatArray, box: FloatArray) -> float:
    """Distance [m] from segment a-b (3,) to the solid box of row `box` (16,), 0 where they meet.

    In box coordinates x(t) = a' + t d, the squared distance ``Σ_k dist(x_k(t), [-h_k, h_k])²`` is convex
    and quadratic between the (at most 6) parameters where a coordinate crosses ±h_k. Each piece is
    minimised in closed form, and the least piece minimum is the distance.
    """
    la = np.empty(3)
    d = np.empty(3)
    for k in range(3):
        sa = 0.0
        sb = 0.0
        for m in range(3):
            r = box[3 + 3 * m + k]  # R[m, k]: (Rᵀ x)_k = Σ_m R[m, k] x_m
            sa += r * (a[m] - box[m])
            sb += r * (b[m] - box[m])
        la[k] = sa
        d[k] = sb - sa
    cuts = np.empty(8)
    cuts[0] = 0.0
    cuts[1] = 1.0
    n = 2
    for k in range(3):
        if d[k] != 0.0:
            for sign in (-1.0, 1.0):
                t = (sign * box[12 + k] - la[k]) / d[k]
                if 0.0 < t < 1.0:
                    cuts[n] = t
                    n += 1
    cuts[:n].sort()
    best = np.inf
    side = np.empty(3)  # on the piece, coordinate k is above (+1), below (-1) or inside (0) its slab
    for p in range(n - 1):
        t0, t1 = cuts[p], cuts[p + 1]
        mid = 0.5 * (t0 + t1)
        A = 0.0
        B = 0.0
        for k in range(3):
            x = la[k] + mid * d[k]
            h = box[12 + k]
            side[k] = 1.0 if x > h else (-1.0 if x < -h else 0.0)
            if side[k] != 0.0:
                A += d[k] * d[k]
                B += d[k] * (la[k] - side[k] * h)
        t = t0 if A <= 0.0 else min(t1, max(t0, -B / A))
        f = 0.0
        for k in range(3):  # the piece's own quadratic: an inside coordinate adds nothing on it
            if side[k] != 0.0:
                e = la[k] + t * d[k] - side[k] * box[12 + k]
                f += e * e
        if f < best:
            best = f
    return np.sqrt(best)
