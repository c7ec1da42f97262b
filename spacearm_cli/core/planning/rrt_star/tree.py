"""RRT*'s tree: its record and counters, children as linked lists for the cost propagation, and
seeding it with a path (compiled where it runs per iteration)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.jit import njit
from spacearm_cli.core.planning.joint_space import distance_q
from spacearm_cli.core.planning.rrt_star.informed import StarGoals

# counters[] slots shared between the compiled loop and Python.
(N_NODES, ITERATIONS, REJ_COLLISION, BEST_NODE, FIRST_SOLUTION, REWIRES) = range(6)
N_COUNTERS = 6

# end_known[] values: a node's clearances not computed yet, computed (all > the margin), or computed and
# within the margin (cannot happen for a certified node; such a node's edges are checked in full).
CLEAR_UNKNOWN, CLEAR_FREE, CLEAR_TOUCHING = 0, 1, 2


class StarTree(NamedTuple):
    """RRT*'s tree in capacity rows: `q` (K, N) [rad], `parent`, `cost` [rad] (joint-space length from the
    start), children as linked lists (`first_child`, `next_sibling`); the scratch `near_idx`, `near_sum`
    and `stack`; `best_cost` (1,) [rad] of the best goal node (inf: none); `counters` (the slots above);
    `edge_stats`, what its edge checks counted (`edges.EdgeStats`); each node's clearances [m], filled by
    the compiled loop so that an edge ending at a node need not evaluate it again: `end_links` (K, C) of
    each capsule to the shapes, `end_pairs` (K, P) of the scene's self pairs, `end_known` (K,) int8
    (`CLEAR_UNKNOWN`, `CLEAR_FREE`, `CLEAR_TOUCHING`)."""

    q: FloatArray
    parent: np.ndarray
    cost: FloatArray
    first_child: np.ndarray
    next_sibling: np.ndarray
    near_idx: np.ndarray
    near_sum: FloatArray
    stack: np.ndarray
    best_cost: FloatArray
    counters: np.ndarray
    edge_stats: np.ndarray
    end_links: FloatArray
    end_pairs: FloatArray
    end_known: np.ndarray


@njit(cache=True)
def attach(parent: np.ndarray, first_child: np.ndarray, next_sibling: np.ndarray, x: int, p: int) -> None:
    """Make `p` the parent of `x` (x must not be in any child list)."""
    parent[x] = p
    next_sibling[x] = first_child[p]
    first_child[p] = x


@njit(cache=True)
def detach(parent: np.ndarray, first_child: np.ndarray, next_sibling: np.ndarray, x: int) -> None:
    """Remove `x` from its parent's child list."""
    p = parent[x]
    c = first_child[p]
    if c == x:
        first_child[p] = next_sibling[x]
    else:
        while next_sibling[c] != x:
            c = next_sibling[c]
        next_sibling[c] = next_sibling[x]
    next_sibling[x] = -1
    parent[x] = -1


@njit(cache=True)
def lower_subtree(
    cost: FloatArray,
    first_child: np.ndarray,
    next_sibling: np.ndarray,
    x: int,
    delta: float,
    stack: np.ndarray,
) -> None:
    """Subtract `delta` from the cost of every node below `x` (x itself excluded); `stack` (capacity,)."""
    top = 0
    c = first_child[x]
    while c >= 0:
        stack[top] = c
        top += 1
        c = next_sibling[c]
    while top > 0:
        top -= 1
        y = stack[top]
        cost[y] -= delta
        c = first_child[y]
        while c >= 0:
            stack[top] = c
            top += 1
            c = next_sibling[c]


def seed_tree(q_start: FloatArray, star_goals: StarGoals, path: FloatArray, tree: StarTree) -> None:
    """Put `path` (P, N), start to a goal row, in the empty tree as a chain; it becomes the best path."""
    goals, goal_node = star_goals.q, star_goals.node
    tree_q, parent, cost = tree.q, tree.parent, tree.cost
    first_child, counters = tree.first_child, tree.counters
    if not np.array_equal(path[0], q_start):
        raise ValueError("the initial path must start at the start configuration")
    hits = np.flatnonzero(np.all(goals == path[-1], axis=1))
    if hits.size == 0:
        raise ValueError("the initial path must end at one of the goal configurations")
    p = path.shape[0]
    tree_q[:p] = path
    parent[1:p] = np.arange(p - 1)
    first_child[: p - 1] = np.arange(1, p)
    cost[0] = 0.0
    for i in range(1, p):  # the compiled loop's own distance, summed in path order
        cost[i] = cost[i - 1] + distance_q(path[i - 1], path[i])
    goal_node[hits[0]] = p - 1
    tree.best_cost[0] = cost[p - 1]
    counters[N_NODES] = p
    counters[BEST_NODE] = p - 1
    counters[FIRST_SOLUTION] = 0
