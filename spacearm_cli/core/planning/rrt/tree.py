"""The end-effector tree of the paper's RRT: its record, its counters and adding a node (compiled)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.edges import new_edge_stats
from spacearm_cli.core.floating.pose import IDENTITY_POSE
from spacearm_cli.core.jit import njit
from spacearm_cli.core.nearest import NearestIndex, grown_index, index_insert, new_index

# counters[] slots shared between the compiled loop and Python.
N_NODES = 0  # nodes in the tree
ITERATIONS = 1  # iterations run
GOAL_NODE = 2  # the node within tolerance of the target, -1 until there is one
BEST_NODE = 3  # the node nearest the target
REJ_COLLISION = 4  # extensions rejected: the edge is not certified free
REJ_LIMITS = 5  # ... the new configuration leaves the joint limits (Eq. 17)
REJ_STALL = 6  # ... the end-effector did not move
CONNECTS = 7  # goal connections tried
RNS_FALLBACK = 8  # reaction-null-space steps that fell back to the plain step
REJ_ATTITUDE = 9  # extensions rejected: the base would turn beyond its attitude limit
N_COUNTERS = 10
REJECTION_NAMES = {
    REJ_COLLISION: "collision",
    REJ_LIMITS: "joint_limits",
    REJ_STALL: "no_progress",
    REJ_ATTITUDE: "attitude_limit",
}


class RRTTree(NamedTuple):
    """The tree and its state, in preallocated rows (capacity K).

    Attributes:
        ee: (K, 3) end-effector of each node in Σ_I [m] (node 0: the start).
        q: (K, N) configuration of each node [rad].
        base: (K, 7) base pose of each node ``[w, x, y, z, r_x, r_y, r_z]`` (`floating.pose`).
        parent: (K,) parent node, -1 for the root.
        octree: the nearest-node index over ``ee`` (`nearest`).
        counters: (N_COUNTERS,) int64, the slots above.
        edge_stats: what the certified edge checks counted (`edges.EdgeStats`).
        best: (1,) the smallest node-to-target distance so far [m].
    """

    ee: FloatArray
    q: FloatArray
    base: FloatArray
    parent: np.ndarray
    octree: NearestIndex
    counters: np.ndarray
    edge_stats: np.ndarray
    best: FloatArray


def new_tree(
    capacity: int, q_start: FloatArray, ee_start: FloatArray, root: FloatArray, half_width: float
) -> RRTTree:
    """An RRT tree of `capacity` rows holding the start (configuration q_start (N,) [rad], end-effector
    ee_start (3,) [m]) at the identity base pose, its index a cube of `half_width` [m] around `root`."""
    n = q_start.shape[0]
    tree = RRTTree(
        ee=np.zeros((capacity, 3)),
        q=np.zeros((capacity, n)),
        base=np.tile(IDENTITY_POSE, (capacity, 1)),
        parent=np.full(capacity, -1, dtype=np.int64),
        octree=new_index(root, half_width, capacity),
        counters=np.zeros(N_COUNTERS, dtype=np.int64),
        edge_stats=new_edge_stats(),
        best=np.zeros(1),
    )
    tree.ee[0] = ee_start
    tree.q[0] = q_start
    index_insert(tree.octree, tree.ee, 0)
    tree.counters[N_NODES] = 1
    tree.counters[GOAL_NODE] = -1
    return tree


def grown_tree(tree: RRTTree, capacity: int) -> RRTTree:
    """`tree` with room for `capacity` nodes: its rows and index copied into larger arrays (the
    counters, edge statistics and best distance are the same arrays, so the planner's views of them stay
    valid)."""
    k = int(tree.counters[N_NODES])
    old = tree.ee.shape[0]
    if capacity <= old:
        return tree

    def grown(a: np.ndarray, fill: object) -> np.ndarray:
        out = np.full((capacity, *a.shape[1:]), fill, dtype=a.dtype)
        out[:k] = a[:k]
        return out

    base = np.tile(IDENTITY_POSE, (capacity, 1))
    base[:k] = tree.base[:k]
    return RRTTree(
        ee=grown(tree.ee, 0.0),
        q=grown(tree.q, 0.0),
        base=base,
        parent=grown(tree.parent, -1),
        octree=grown_index(tree.octree, capacity),
        counters=tree.counters,
        edge_stats=tree.edge_stats,
        best=tree.best,
    )


@njit(cache=True)
def add_node(tree: RRTTree, p: FloatArray, q: FloatArray, pose: FloatArray, parent: int) -> int:
    """Append a node (end-effector `p` (3,) [m] in Σ_I, configuration `q` (N,) [rad], base pose (7,));
    returns its index."""
    counters = tree.counters
    i = counters[N_NODES]
    tree.ee[i, :] = p
    tree.q[i, :] = q
    tree.base[i, :] = pose
    tree.parent[i] = parent
    index_insert(tree.octree, tree.ee, i)
    counters[N_NODES] = i + 1
    return i
