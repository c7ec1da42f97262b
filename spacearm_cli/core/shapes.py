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

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.jit import njit

SPHERE_COLUMNS = 4
CAPSULE_COLUMNS = 7
BOX_COLUMNS = 16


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


@njit(cache=True)
def _slab_excess(x: float, h: float) -> float:
    """How far x lies outside [-h, h] (signed: + above, - below; 0 inside)."""
    if x > h:
        return x - h
    if x < -h:
        return x + h
    return 0.0


@njit(cache=True, inline="always")
def _slope(
    t: float,
    l0: float,
    l1: float,
    l2: float,
    d0: float,
    d1: float,
    d2: float,
    h0: float,
    h1: float,
    h2: float,
) -> float:
    """Half the derivative in t of the squared distance of x(t) = l + t d to the box of half sizes h:
    Σ_k e_k(t) d_k."""
    return (
        _slab_excess(l0 + t * d0, h0) * d0
        + _slab_excess(l1 + t * d1, h1) * d1
        + _slab_excess(l2 + t * d2, h2) * d2
    )


@njit(cache=True)
def _piece_value(t: float, mid: float, lk: float, dk: float, h: float) -> float:
    """Coordinate k's term of the squared distance at t, on the piece around `mid` (where it is above,
    below or inside its slab): that piece's own quadratic, exact at the piece's ends too."""
    x = lk + mid * dk
    if x > h:
        e = lk + t * dk - h
    elif x < -h:
        e = lk + t * dk + h
    else:
        return 0.0
    return e * e


@njit(cache=True, inline="always")
def segment_box_distance(a: FloatArray, b: FloatArray, boxes: FloatArray, j: int) -> float:
    """Distance [m] from segment a-b (3,) to the solid box of row j of `boxes` (B, 16), 0 where they meet
    (read by index, not as a row view: a view made in a branch of a hot loop costs more than this).

    In box coordinates x(t) = l + t d, the squared distance ``f(t) = Σ_k dist(x_k(t), [-h_k, h_k])²`` is
    convex, and quadratic between the (at most 6) parameters where a coordinate crosses ±h_k. Its
    derivative is non-decreasing and linear between them, so the minimiser lies between the last of
    those parameters where it is <= 0 and the first where it is > 0 (no sorting), where it is that
    piece's root; the distance is f there, by that piece's own quadratic.
    """
    l0 = l1 = l2 = 0.0
    e0 = e1 = e2 = 0.0
    for m in range(3):  # (Rᵀ x)_k = Σ_m R[m, k] x_m
        pa = a[m] - boxes[j, m]
        pb = b[m] - boxes[j, m]
        l0 += boxes[j, 3 + 3 * m] * pa
        l1 += boxes[j, 4 + 3 * m] * pa
        l2 += boxes[j, 5 + 3 * m] * pa
        e0 += boxes[j, 3 + 3 * m] * pb
        e1 += boxes[j, 4 + 3 * m] * pb
        e2 += boxes[j, 5 + 3 * m] * pb
    d0, d1, d2 = e0 - l0, e1 - l1, e2 - l2
    h0, h1, h2 = boxes[j, 12], boxes[j, 13], boxes[j, 14]
    lo, g_lo = 0.0, _slope(0.0, l0, l1, l2, d0, d1, d2, h0, h1, h2)
    hi, g_hi = 1.0, _slope(1.0, l0, l1, l2, d0, d1, d2, h0, h1, h2)
    if g_lo >= 0.0:
        t = 0.0
        mid = 0.0
    elif g_hi <= 0.0:
        t = 1.0
        mid = 1.0
    else:
        for k in range(3):
            lk = l0 if k == 0 else (l1 if k == 1 else l2)
            dk = d0 if k == 0 else (d1 if k == 1 else d2)
            hk = h0 if k == 0 else (h1 if k == 1 else h2)
            if dk != 0.0:
                for sign in (-1.0, 1.0):
                    c = (sign * hk - lk) / dk
                    if lo < c < hi:
                        g = _slope(c, l0, l1, l2, d0, d1, d2, h0, h1, h2)
                        if g <= 0.0:
                            lo, g_lo = c, g
                        else:
                            hi, g_hi = c, g
        t = min(hi, max(lo, lo - g_lo * (hi - lo) / (g_hi - g_lo)))
        mid = 0.5 * (lo + hi)
    f = _piece_value(t, mid, l0, d0, h0) + _piece_value(t, mid, l1, d1, h1) + _piece_value(t, mid, l2, d2, h2)
    return np.sqrt(f)


@njit(cache=True, inline="always")
def box_corner_into(boxes: FloatArray, j: int, corner: int, out: FloatArray) -> None:
    """Corner `corner` (0-7; bit m: the sign along box axis m) of the box in row j of `boxes`, into out."""
    for a in range(3):
        v = boxes[j, a]
        for m in range(3):
            sign = 1.0 if (corner >> m) & 1 else -1.0
            v += boxes[j, 3 + 3 * a + m] * sign * boxes[j, 12 + m]
        out[a] = v


@njit(cache=True)
def _edges_to_box(edges: FloatArray, i: int, boxes: FloatArray, j: int, best: float) -> float:
    """The least of `best` and the distances [m] from the 12 edges of box i of `edges` to box j of
    `boxes`."""
    p = np.empty(3)
    q = np.empty(3)
    for m in range(3):
        for corner in range(8):
            if (corner >> m) & 1:
                continue
            box_corner_into(edges, i, corner, p)
            box_corner_into(edges, i, corner | (1 << m), q)
            best = min(best, segment_box_distance(p, q, boxes, j))
            if best <= 0.0:
                return 0.0
    return best


@njit(cache=True)
def box_box_distance(a: FloatArray, i: int, b: FloatArray, j: int) -> float:
    """Distance [m] between the solid boxes in row i of `a` and row j of `b` (B, 16) each, 0 where they
    meet: the least distance from an edge of either box to the other box.

    Two disjoint convex polyhedra have a closest pair with a point on an edge of one of them (if both
    points lie inside faces, the faces are parallel and the pair slides to a face's boundary). Where the
    solids meet, an edge of one meets the other or one holds the other (a face crossing the other's
    interior without either's edges would cut it in a polygon whose corners lie on the other's edges and
    inside the face), and either way some edge is at distance 0."""
    return _edges_to_box(b, j, a, i, _edges_to_box(a, i, b, j, np.inf))
