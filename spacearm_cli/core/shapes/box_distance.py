"""Exact distances from a segment (a link's axis) to a box and between two boxes [m], as compiled kernels
(the box's row layout is in `box`)."""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.jit import njit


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
