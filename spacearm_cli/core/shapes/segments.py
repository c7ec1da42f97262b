"""Distances between points and segments [m], as compiled kernels: a link's axis is a segment, and so is a
capsule's (Eq. 10-11 of the paper: the distance to the segment, not to its line)."""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.jit import njit


@njit(cache=True, inline="always")
def _clamp01(x: float) -> float:
    return min(1.0, max(0.0, x))


@njit(cache=True, inline="always")
def point_segment_distance(c: FloatArray, a: FloatArray, b: FloatArray) -> float:
    """Euclidean distance [m] from point `c` (3,) to the segment `a`-`b` (3,) (Eq. 10-11 of the paper)."""
    return point_segment_distance_xyz(c[0], c[1], c[2], a, b)


@njit(cache=True, inline="always")
def point_segment_distance_xyz(cx: float, cy: float, cz: float, a: FloatArray, b: FloatArray) -> float:
    """`point_segment_distance` of the point (cx, cy, cz) [m]."""
    abx, aby, abz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    acx, acy, acz = cx - a[0], cy - a[1], cz - a[2]
    ab2 = abx * abx + aby * aby + abz * abz
    t = 0.0
    if ab2 > 0.0:
        t = _clamp01((acx * abx + acy * aby + acz * abz) / ab2)
    dx = acx - t * abx
    dy = acy - t * aby
    dz = acz - t * abz
    return np.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True, inline="always")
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
