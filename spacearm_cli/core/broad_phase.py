"""A broad phase for scenes of many obstacles: a bounding-sphere hierarchy and a nearest-shape query on it.

Each obstacle (spheres, capsules and boxes in shape-index order) is bounded by a sphere; the tree splits
them at the median of their centres along the widest axis, down to leaves of `LEAF_SIZE`, and every
node's sphere bounds its children's. A link's clearance to the scene is then found by branch and
bound: a node is opened only while ``dist(centre, link axis) − r_node − r_link`` is below the best
clearance found so far, so the answer is the brute-force minimum (to rounding, ~1e-15 m) after a few
dozen nodes instead of every obstacle. The tree's shape is fixed when it is built; `refit_tree_into`
recomputes its spheres after the obstacles move (a free-floating base sees them move on every edge).
"""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import sub3
from spacearm_cli.core.records import ShapeArrays, SphereTree
from spacearm_cli.core.shapes.box_distance import segment_box_distance
from spacearm_cli.core.shapes.segments import point_segment_distance_xyz, segments_distance

LEAF_SIZE = 4
# Fewer obstacles than this are checked one by one (the tree's overhead outweighs what it skips).
MIN_OBSTACLES = 24
# Node spheres are grown by this [m] so that rounding never lets one exclude a shape it bounds.
ROUNDING_ALLOWANCE = 1e-9
_STACK = 128  # traversal stack: the depth of a median-split tree is log2(M / LEAF_SIZE) + 1


@njit(cache=True)
def shape_bounds_into(shapes: ShapeArrays, out: FloatArray) -> None:
    """A bounding sphere (M, 4) of each shape [m], in shape-index order: a sphere is its own, a capsule's
    is centred on its axis' middle, a box's on its centre through its corners (plus its rounding)."""
    ns, nc = shapes.spheres.shape[0], shapes.capsules.shape[0]
    for j in range(ns):
        out[j, :] = shapes.spheres[j]
    for j in range(nc):
        row = shapes.capsules[j]
        half = 0.0
        for k in range(3):
            out[ns + j, k] = 0.5 * (row[k] + row[3 + k])
            half += (row[3 + k] - row[k]) ** 2
        out[ns + j, 3] = 0.5 * np.sqrt(half) + row[6]
    for j in range(shapes.boxes.shape[0]):
        row = shapes.boxes[j]
        out[ns + nc + j, :3] = row[:3]
        out[ns + nc + j, 3] = np.sqrt(row[12] ** 2 + row[13] ** 2 + row[14] ** 2) + row[15]


@njit(cache=True)
def _merge_into(out: FloatArray, k: int, sphere: FloatArray) -> None:
    """Grow sphere out[k] to the smallest sphere holding both it and `sphere` (4,)."""
    dx, dy, dz = sub3(sphere, out[k])
    d = np.sqrt(dx * dx + dy * dy + dz * dz)
    r1, r2 = out[k, 3], sphere[3]
    if d + r2 <= r1:
        return
    if d + r1 <= r2:
        out[k, :] = sphere
        return
    r = 0.5 * (d + r1 + r2)
    f = (r - r1) / d
    out[k, 0] += f * dx
    out[k, 1] += f * dy
    out[k, 2] += f * dz
    out[k, 3] = r


@njit(cache=True)
def refit_tree_into(tree: SphereTree, shapes: ShapeArrays) -> None:
    """Recompute every node's sphere for the shapes' present places (the tree's shape stays)."""
    if tree.nodes.shape[0] == 0:
        return
    bounds = np.empty((tree.items.shape[0], 4))
    shape_bounds_into(shapes, bounds)
    nodes = tree.nodes
    for k in range(nodes.shape[0] - 1, -1, -1):  # children come after their parents
        left = tree.children[k, 0]
        if left < 0:
            first, end = tree.span[k, 0], tree.span[k, 3]
            nodes[k, :] = bounds[tree.items[first]]
            for m in range(first + 1, end):
                _merge_into(nodes, k, bounds[tree.items[m]])
        else:
            nodes[k, :] = nodes[left]
            _merge_into(nodes, k, nodes[tree.children[k, 1]])
    for k in range(nodes.shape[0]):
        nodes[k, 3] += ROUNDING_ALLOWANCE


def sphere_tree(shapes: ShapeArrays, min_shapes: int = MIN_OBSTACLES) -> SphereTree:
    """The hierarchy of `shapes` (an empty one when they are fewer than `min_shapes`)."""
    m = shapes.spheres.shape[0] + shapes.capsules.shape[0] + shapes.boxes.shape[0]
    if m < max(min_shapes, 1):
        empty = np.empty((0, 2), dtype=np.int64)
        return SphereTree(
            np.empty((0, 4)), empty, np.empty((0, 4), dtype=np.int64), np.empty(0, dtype=np.int64)
        )
    bounds = np.empty((m, 4))
    shape_bounds_into(shapes, bounds)
    ns, nc = shapes.spheres.shape[0], shapes.capsules.shape[0]
    children: list[list[int]] = []
    span: list[list[int]] = []
    items: list[int] = []

    def build(members: np.ndarray) -> int:
        k = len(children)
        children.append([-1, -1])
        span.append([0, 0, 0, 0])
        if members.shape[0] <= LEAF_SIZE:
            first = len(items)
            members = np.sort(members)  # by kind: spheres, capsules, boxes
            n_spheres = int(np.sum(members < ns))
            n_capsules = int(np.sum(members < ns + nc)) - n_spheres
            span[k] = [first, first + n_spheres, first + n_spheres + n_capsules, first + members.shape[0]]
            items.extend(int(i) for i in members)
            return k
        centres = bounds[members, :3]
        axis = int(np.argmax(centres.max(axis=0) - centres.min(axis=0)))
        ordered = members[np.argsort(centres[:, axis], kind="stable")]
        half = ordered.shape[0] // 2
        left = build(ordered[:half])
        children[k] = [left, build(ordered[half:])]
        return k

    build(np.arange(m))
    tree = SphereTree(
        np.empty((len(children), 4)),
        np.array(children, dtype=np.int64),
        np.array(span, dtype=np.int64),
        np.array(items, dtype=np.int64),
    )
    refit_tree_into(tree, shapes)
    return tree


@njit(cache=True, inline="always")
def _bound(
    nodes: FloatArray, k: int, a: FloatArray, u: tuple[float, float, float, float], radius: float
) -> float:
    """Lower bound [m] on the clearance of the capsule from `a` along u = (b − a, |b − a|²) of `radius` to
    anything inside node k's sphere (scalar reads: an array view made in a hot loop's branch is slow)."""
    ux, uy, uz, uu = u
    cx, cy, cz = nodes[k, 0] - a[0], nodes[k, 1] - a[1], nodes[k, 2] - a[2]
    t = 0.0
    if uu > 0.0:
        t = min(1.0, max(0.0, (cx * ux + cy * uy + cz * uz) / uu))
    dx, dy, dz = cx - t * ux, cy - t * uy, cz - t * uz
    return np.sqrt(dx * dx + dy * dy + dz * dz) - nodes[k, 3] - radius


@njit(cache=True)
def tree_nearest_into(
    radii: FloatArray,
    segments: FloatArray,
    shapes: ShapeArrays,
    tree: SphereTree,
    out: FloatArray,
    nearest: np.ndarray,
) -> None:
    """Lower out[i] to link i's clearance [m] to the nearest of `shapes` where less, and set nearest[i]
    to that shape's index: `collision.link_clearances_into`'s obstacle loop, by branch and bound."""
    stack = np.empty(_STACK, dtype=np.int64)
    below = np.empty(_STACK)  # each stacked node's lower bound when it was pushed
    nodes, children, span, items = tree.nodes, tree.children, tree.span, tree.items
    spheres, capsules, boxes = shapes.spheres, shapes.capsules, shapes.boxes
    ns, nc = spheres.shape[0], capsules.shape[0]
    for i in range(radii.shape[0]):
        a, b, r = segments[i, 0], segments[i, 1], radii[i]
        ux, uy, uz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
        u = (ux, uy, uz, ux * ux + uy * uy + uz * uz)
        best = out[i]
        arg = nearest[i]
        stack[0] = 0
        below[0] = _bound(nodes, 0, a, u, r)
        top = 1
        while top > 0:
            top -= 1
            k = stack[top]
            if below[top] >= best:
                continue
            left = children[k, 0]
            if left < 0:  # a leaf's spheres, capsules and boxes, each kind by its own loop
                for m in range(span[k, 0], span[k, 1]):
                    j = items[m]
                    c = point_segment_distance_xyz(spheres[j, 0], spheres[j, 1], spheres[j, 2], a, b)
                    c -= r + spheres[j, 3]
                    if c < best:
                        best = c
                        arg = j
                for m in range(span[k, 1], span[k, 2]):
                    j = items[m] - ns
                    c = segments_distance(
                        u[0],
                        u[1],
                        u[2],
                        capsules[j, 3] - capsules[j, 0],
                        capsules[j, 4] - capsules[j, 1],
                        capsules[j, 5] - capsules[j, 2],
                        a[0] - capsules[j, 0],
                        a[1] - capsules[j, 1],
                        a[2] - capsules[j, 2],
                    )
                    c -= r + capsules[j, 6]
                    if c < best:
                        best = c
                        arg = items[m]
                for m in range(span[k, 2], span[k, 3]):
                    j = items[m] - ns - nc
                    c = segment_box_distance(a, b, boxes, j) - r - boxes[j, 15]
                    if c < best:
                        best = c
                        arg = items[m]
                continue
            right = children[k, 1]
            bl = _bound(nodes, left, a, u, r)
            br = _bound(nodes, right, a, u, r)
            if bl > br:  # the nearer child is popped first
                left, right, bl, br = right, left, br, bl
            if br < best:
                stack[top] = right
                below[top] = br
                top += 1
            if bl < best:
                stack[top] = left
                below[top] = bl
                top += 1
        out[i] = best
        nearest[i] = arg
