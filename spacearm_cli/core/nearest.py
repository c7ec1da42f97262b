"""Exact incremental nearest-neighbour index over 3-D points (the RRT's "nearest tree node" query).

The index is an octree with bucketed leaves, stored as plain preallocated arrays in a `NearestIndex`
named tuple, so that compiled code (the RRT loop) can take it as an argument and call the kernels
without any Python object in between. The points themselves belong to the caller: an array `points`
of shape (capacity, 3) float64 [m], filled in insertion order; the index stores point indices only.

Structure:

- A cell is a leaf (``leaf_n[c] >= 0``: a singly linked list of its points, ``head[c]`` then
  ``next[p]``) or an internal cell (``leaf_n[c] == -1``) with up to 8 children ``child[c, o]``, octant
  ``o = (x >= cx) + 2 (y >= cy) + 4 (z >= cz)`` about the cell's geometric centre (-1: no child yet).
  Children are created lazily, only when a point lands in their octant, so every leaf except an empty
  root holds at least one point.
- A leaf that exceeds `leaf_size` points is split into octants, unless it is at `max_depth`; the depth
  guard bounds the tree's height whatever the points (identical points pile up in one deep leaf).
- Every cell keeps the tight bounding box of the points below it (not its geometric box). Queries
  prune with it, which is what keeps far-away queries (a sample on the other side of the workspace,
  or outside the root box) cheap on a clustered tree, and what makes the result exact for points
  outside the root box: the octant choice only decides *where* a point is filed, the bounding boxes
  always contain its true coordinates.
- The query is a depth-first branch-and-bound: children are visited nearest box first, and a cell is
  skipped when its box is no closer than the best point found so far (strict comparisons), so the
  answer is the exact minimum of the computed squared distances, the first one found on ties. The
  traversal order depends only on the sequence of inserts, so answers are deterministic.

Cell budget: internal cells exist at depths 0..max_depth-1; each one held leaf_size + 1 points when
it was split and its subtree only grows, and cells at one depth have disjoint subtrees, so there are
at most ``max_depth * (capacity // (leaf_size + 1))`` internal cells; leaves are non-empty (except an
empty root), so at most ``max(capacity, 1)`` of them. `new_index` allocates exactly that many cells,
``max_cells = max_depth * (capacity // (leaf_size + 1)) + max(capacity, 1)``, hence inserts never run
out (the kernels still check). The arrays are allocated with `np.empty` and a cell is initialised when
it is created, so memory the tree never reaches is usually not even touched; `index_clear` is O(1).

Points outside the root box are accepted and stay exact (they are filed in the boundary cell of
their octant; see above). Non-finite coordinates raise ValueError. Squared distances must not
overflow: keep coordinates below ~1e150 m.

The query uses scratch arrays inside the index: do not query one index from several threads at once.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from spacearm_cli.core.jit import njit
from spacearm_cli.core.types import FloatArray

Int32Array = NDArray[np.int32]
Int64Array = NDArray[np.int64]

# Slots of `NearestIndex.meta`.
N_POINTS = 0
N_CELLS = 1
CAPACITY = 2
MAX_CELLS = 3
LEAF_SIZE = 4
MAX_DEPTH = 5

DEFAULT_LEAF_SIZE = 16
DEFAULT_MAX_DEPTH = 20
_INT32_MAX = np.iinfo(np.int32).max


class NearestIndex(NamedTuple):
    """State of the index: plain arrays only, so it can be passed to and between compiled kernels.

    Attributes:
        meta: (6,) int64 ``[n_points, n_cells, capacity, max_cells, leaf_size, max_depth]``.
        root: (4,) float64 ``[cx, cy, cz, half_width]`` [m], the root cell (a cube).
        leaf_n: (max_cells,) int32 number of points of a leaf; -1 marks an internal cell.
        head: (max_cells,) int32 first point of a leaf's list, -1 when empty.
        child: (max_cells, 8) int32 child cell of each octant of an internal cell, -1 when absent.
        bbox: (max_cells, 6) float64 tight bounding box ``[xmin, ymin, zmin, xmax, ymax, zmax]`` [m] of
            the points under each cell.
        next: (capacity,) int32 next point in the same leaf, -1 at the end of a list.
        stack_cell: (8 * (max_depth + 1),) int32 query scratch: cells to visit.
        stack_d2: (8 * (max_depth + 1),) float64 query scratch: their squared box distances [m²].
    """

    meta: Int64Array
    root: FloatArray
    leaf_n: Int32Array
    head: Int32Array
    child: Int32Array
    bbox: FloatArray
    next: Int32Array
    stack_cell: Int32Array
    stack_d2: FloatArray


def max_cells_for(
    capacity: int, leaf_size: int = DEFAULT_LEAF_SIZE, max_depth: int = DEFAULT_MAX_DEPTH
) -> int:
    """The number of cells `new_index` allocates: an upper bound on the cells any insert sequence needs."""
    return max_depth * (capacity // (leaf_size + 1)) + max(capacity, 1)


def new_index(
    center: FloatArray,
    half_width: float,
    capacity: int,
    leaf_size: int = DEFAULT_LEAF_SIZE,
    max_depth: int = DEFAULT_MAX_DEPTH,
) -> NearestIndex:
    """An empty index for up to `capacity` points, everything preallocated.

    Args:
        center: (3,) centre of the root cube [m].
        half_width: half the root cube's side [m], > 0. Inserted points should lie inside the cube
            (e.g. a cube around the arm's base of half-width = reach); points outside stay exact but
            are filed less efficiently.
        capacity: maximum number of points (rows 0..capacity-1 of the caller's `points`).
        leaf_size: points a leaf holds before it is split (>= 1).
        max_depth: leaves at this depth are never split (>= 0; the root is depth 0). The finest cells
            have side ``2 * half_width / 2**max_depth`` (5.3 µm for the default 20 and half_width
            2.8 m); points closer than that share a leaf, however many they are.

    Returns:
        The index; its arrays take about ``88 * max_cells_for(...) + 4 * capacity`` bytes (see the
        module docstring for the cell bound).
    """
    c = np.asarray(center, dtype=np.float64).reshape(-1)
    if c.shape != (3,) or not np.all(np.isfinite(c)):
        raise ValueError(f"center must be 3 finite numbers, got {center!r}")
    if not (np.isfinite(half_width) and half_width > 0.0):
        raise ValueError(f"half_width must be finite and > 0, got {half_width!r}")
    if capacity < 0 or leaf_size < 1 or max_depth < 0:
        raise ValueError(
            f"need capacity >= 0, leaf_size >= 1, max_depth >= 0; got {capacity, leaf_size, max_depth}"
        )
    max_cells = max_cells_for(capacity, leaf_size, max_depth)
    if max_cells > _INT32_MAX or capacity > _INT32_MAX:
        raise ValueError(f"capacity {capacity} too large for int32 cell and point indices")
    stack = 8 * (max_depth + 1)
    index = NearestIndex(
        meta=np.array([0, 1, capacity, max_cells, leaf_size, max_depth], dtype=np.int64),
        root=np.array([c[0], c[1], c[2], float(half_width)]),
        leaf_n=np.empty(max_cells, dtype=np.int32),
        head=np.empty(max_cells, dtype=np.int32),
        child=np.empty((max_cells, 8), dtype=np.int32),
        bbox=np.empty((max_cells, 6)),
        next=np.empty(max(capacity, 1), dtype=np.int32),
        stack_cell=np.empty(stack, dtype=np.int32),
        stack_d2=np.empty(stack),
    )
    index_clear(index)
    return index


def grown_index(index: NearestIndex, capacity: int) -> NearestIndex:
    """`index` with room for `capacity` points (at least its current capacity): the cells and point links
    in use copied into larger arrays, so that a tree's memory grows with the nodes it holds, not with
    its iteration budget. Queries and inserts behave exactly as before."""
    meta = index.meta.copy()
    old_capacity, n_cells, leaf_size, max_depth = int(meta[2]), int(meta[1]), int(meta[4]), int(meta[5])
    capacity = max(capacity, old_capacity)
    max_cells = max_cells_for(capacity, leaf_size, max_depth)
    if max_cells > _INT32_MAX or capacity > _INT32_MAX:
        raise ValueError(f"capacity {capacity} too large for int32 cell and point indices")
    meta[2], meta[3] = capacity, max_cells

    def grown(a: np.ndarray, rows: int, used: int) -> np.ndarray:
        out = np.empty((rows, *a.shape[1:]), dtype=a.dtype)
        out[:used] = a[:used]
        return out

    n_points = int(meta[0])
    return NearestIndex(
        meta=meta,
        root=index.root.copy(),
        leaf_n=grown(index.leaf_n, max_cells, n_cells),
        head=grown(index.head, max_cells, n_cells),
        child=grown(index.child, max_cells, n_cells),
        bbox=grown(index.bbox, max_cells, n_cells),
        next=grown(index.next, max(capacity, 1), n_points),
        stack_cell=index.stack_cell.copy(),
        stack_d2=index.stack_d2.copy(),
    )


def index_nbytes(index: NearestIndex) -> int:
    """Bytes allocated by the index's arrays."""
    return int(sum(a.nbytes for a in index))


def index_used_nbytes(index: NearestIndex) -> int:
    """Bytes of the index's arrays actually in use: the cells created so far, the point links, the rest."""
    n_cells = int(index.meta[N_CELLS])
    per_cell = (
        index.leaf_n.itemsize + index.head.itemsize + 8 * index.child.itemsize + 6 * index.bbox.itemsize
    )
    fixed = index.meta.nbytes + index.root.nbytes + index.stack_cell.nbytes + index.stack_d2.nbytes
    return int(n_cells * per_cell + int(index.meta[N_POINTS]) * index.next.itemsize + fixed)


@njit(cache=True)
def _init_cell(index: NearestIndex, c: int) -> None:
    """Make cell `c` an empty leaf with an empty bounding box."""
    index.leaf_n[c] = 0
    index.head[c] = -1
    b = index.bbox
    b[c, 0] = np.inf
    b[c, 1] = np.inf
    b[c, 2] = np.inf
    b[c, 3] = -np.inf
    b[c, 4] = -np.inf
    b[c, 5] = -np.inf


@njit(cache=True)
def _new_cell(index: NearestIndex) -> int:
    """Allocate and initialise an empty leaf; returns its id."""
    meta = index.meta
    c = meta[N_CELLS]
    if c >= meta[MAX_CELLS]:  # cannot happen (see the cell budget); kept as a guard against misuse
        raise IndexError("nearest index: out of cells")
    meta[N_CELLS] = c + 1
    _init_cell(index, c)
    return c


@njit(cache=True)
def _grow_box(bbox: FloatArray, c: int, x: float, y: float, z: float) -> None:
    """Extend cell `c`'s bounding box to contain (x, y, z)."""
    if x < bbox[c, 0]:
        bbox[c, 0] = x
    if y < bbox[c, 1]:
        bbox[c, 1] = y
    if z < bbox[c, 2]:
        bbox[c, 2] = z
    if x > bbox[c, 3]:
        bbox[c, 3] = x
    if y > bbox[c, 4]:
        bbox[c, 4] = y
    if z > bbox[c, 5]:
        bbox[c, 5] = z


@njit(cache=True, inline="always")
def _point_d2(points: FloatArray, p: int, x: float, y: float, z: float) -> float:
    """Squared distance [m²] from point `p` of `points` to (x, y, z)."""
    dx = points[p, 0] - x
    dy = points[p, 1] - y
    dz = points[p, 2] - z
    return dx * dx + dy * dy + dz * dz


@njit(cache=True, inline="always")
def _gap2(lo: float, hi: float, v: float) -> float:
    """Squared distance [m²] from `v` to the interval [lo, hi] on one axis (0 inside it)."""
    below = lo - v
    above = v - hi
    if below > 0.0:
        return below * below
    if above > 0.0:
        return above * above
    return 0.0


@njit(cache=True)
def _box_d2(bbox: FloatArray, c: int, x: float, y: float, z: float) -> float:
    """Squared distance [m²] from (x, y, z) to cell `c`'s bounding box (0 inside; inf if empty).

    Never above the computed squared distance of a point in the box: rounding is monotone.
    """
    return (
        _gap2(bbox[c, 0], bbox[c, 3], x) + _gap2(bbox[c, 1], bbox[c, 4], y) + _gap2(bbox[c, 2], bbox[c, 5], z)
    )


@njit(cache=True)
def index_clear(index: NearestIndex) -> None:
    """Empty the index (O(1)); it keeps its root box, capacity and parameters, ready for a new plan."""
    index.meta[N_POINTS] = 0
    index.meta[N_CELLS] = 1
    _init_cell(index, 0)


@njit(cache=True)
def index_insert(index: NearestIndex, points: FloatArray, i: int) -> None:
    """Add point ``points[i]`` (3,) [m] to the index.

    Args:
        index: the index (modified in place).
        points: (>= capacity, 3) float64 [m], the caller's points; row i must be filled, and rows
            already inserted must not change.
        i: the point's row; points are inserted in order, i = 0, 1, 2, ... (i must equal the number
            of points inserted so far: ValueError otherwise, IndexError when the index is full).

    Raises ValueError for a non-finite point. Points outside the root box are accepted (exact, filed
    in the boundary cell of their octant). Amortised cost: O(depth) plus the occasional leaf split.
    """
    meta = index.meta
    n = meta[N_POINTS]
    if i != n:
        raise ValueError("index_insert: points must be inserted in order, i = number inserted so far")
    if n >= meta[CAPACITY]:
        raise IndexError("index_insert: the index is full (capacity reached)")
    x = points[i, 0]
    y = points[i, 1]
    z = points[i, 2]
    if not (np.isfinite(x) and np.isfinite(y) and np.isfinite(z)):
        raise ValueError("index_insert: point coordinates must be finite")
    leaf_n = index.leaf_n
    head = index.head
    child = index.child
    bbox = index.bbox
    nxt = index.next
    leaf_size = meta[LEAF_SIZE]
    max_depth = meta[MAX_DEPTH]
    cx = index.root[0]
    cy = index.root[1]
    cz = index.root[2]
    h = index.root[3]

    # Descend to the leaf of (x, y, z), growing the boxes on the way and creating a missing child.
    c = 0
    depth = 0
    while True:
        _grow_box(bbox, c, x, y, z)
        if leaf_n[c] >= 0:
            break
        h *= 0.5
        o = 0
        if x >= cx:
            o += 1
            cx += h
        else:
            cx -= h
        if y >= cy:
            o += 2
            cy += h
        else:
            cy -= h
        if z >= cz:
            o += 4
            cz += h
        else:
            cz -= h
        ch = child[c, o]
        if ch < 0:
            ch = _new_cell(index)
            child[c, o] = ch
        c = ch
        depth += 1
    nxt[i] = head[c]
    head[c] = i
    leaf_n[c] += 1
    meta[N_POINTS] = n + 1

    # Split while over-full: a split can leave all leaf_size + 1 points in one octant, then again.
    while leaf_n[c] > leaf_size and depth < max_depth:
        h2 = 0.5 * h
        for o in range(8):
            child[c, o] = -1
        p = head[c]
        leaf_n[c] = -1
        head[c] = -1
        while p >= 0:
            p_next = nxt[p]
            px = points[p, 0]
            py = points[p, 1]
            pz = points[p, 2]
            o = 0
            if px >= cx:
                o += 1
            if py >= cy:
                o += 2
            if pz >= cz:
                o += 4
            ch = child[c, o]
            if ch < 0:
                ch = _new_cell(index)
                child[c, o] = ch
            nxt[p] = head[ch]
            head[ch] = p
            leaf_n[ch] += 1
            _grow_box(bbox, ch, px, py, pz)
            p = p_next
        full = -1
        for o in range(8):
            ch = child[c, o]
            if ch >= 0 and leaf_n[ch] > leaf_size:
                full = o
        if full < 0:
            break
        c = child[c, full]
        cx += h2 if full & 1 else -h2
        cy += h2 if full & 2 else -h2
        cz += h2 if full & 4 else -h2
        h = h2
        depth += 1


@njit(cache=True)
def index_nearest(index: NearestIndex, points: FloatArray, query: FloatArray) -> tuple[int, float]:
    """The exact nearest inserted point to `query`.

    Args:
        index: the index (its query scratch arrays are overwritten; the tree is not changed).
        points: (>= capacity, 3) float64 [m], the same array the points were inserted from.
        query: (3,) float64 [m], anywhere (inside or outside the root box), finite.

    Returns:
        ``(i, d)``: the row of the nearest inserted point and its Euclidean distance [m]; on ties the
        first one the traversal meets (deterministic). ``(-1, inf)`` when the index is empty.
        Raises ValueError for a non-finite query.
    """
    qx = query[0]
    qy = query[1]
    qz = query[2]
    if not (np.isfinite(qx) and np.isfinite(qy) and np.isfinite(qz)):
        raise ValueError("index_nearest: query coordinates must be finite")
    best = -1
    best_d2 = np.inf
    if index.meta[N_POINTS] == 0:
        return best, best_d2
    leaf_n = index.leaf_n
    head = index.head
    child = index.child
    bbox = index.bbox
    nxt = index.next
    stack_cell = index.stack_cell
    stack_d2 = index.stack_d2

    stack_cell[0] = 0
    stack_d2[0] = _box_d2(bbox, 0, qx, qy, qz)
    sp = 1
    while sp > 0:
        sp -= 1
        if stack_d2[sp] >= best_d2:
            continue
        c = stack_cell[sp]
        if leaf_n[c] >= 0:
            p = head[c]
            while p >= 0:
                d2 = _point_d2(points, p, qx, qy, qz)
                if d2 < best_d2:
                    best_d2 = d2
                    best = p
                p = nxt[p]
        else:
            # Push the children that may hold a closer point, sorted so the nearest box is on top.
            base = sp
            for o in range(8):
                ch = child[c, o]
                if ch >= 0:
                    d2 = _box_d2(bbox, ch, qx, qy, qz)
                    if d2 < best_d2:
                        j = sp
                        while j > base and stack_d2[j - 1] < d2:
                            stack_d2[j] = stack_d2[j - 1]
                            stack_cell[j] = stack_cell[j - 1]
                            j -= 1
                        stack_d2[j] = d2
                        stack_cell[j] = ch
                        sp += 1
    return best, np.sqrt(best_d2)


@njit(cache=True)
def brute_force_nearest(points: FloatArray, n: int, query: FloatArray) -> tuple[int, float]:
    """Reference linear scan over ``points[:n]`` (same distance formula and tie rule: first minimum)."""
    qx = query[0]
    qy = query[1]
    qz = query[2]
    best = -1
    best_d2 = np.inf
    for p in range(n):
        d2 = _point_d2(points, p, qx, qy, qz)
        if d2 < best_d2:
            best_d2 = d2
            best = p
    return best, np.sqrt(best_d2)
