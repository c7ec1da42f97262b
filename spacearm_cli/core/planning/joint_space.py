"""Shared pieces of the joint-space planners: sampling box, metric, nearest node, path lengths.

Metric: the Euclidean (L2) norm of Δq [rad] over all joints. A planner's step, RRT*'s cost and the
path lengths reported are all in this metric.

Sampling box (`sampling_box`): a joint with limits is sampled within them; an unlimited joint within
``[q_start_i − π, q_start_i + π]``, which holds every angle of that joint once (the arm's pose repeats
every 2π). The box is convex and inside the limits, so a straight edge between two nodes in it keeps
the limits all along (Eq. 17). Goal configurations are moved by multiples of 2π into it
(`planning.goals`).

Nearest node: brute force over the tree in one compiled loop, with a partial-distance cut-off (fast
enough for the trees these planners grow: docs/performance.md).
"""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.floating.pose import IDENTITY_POSE, placed_joint_positions
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import joint_positions_batch
from spacearm_cli.core.types import PlanResult, Problem, Status


def sampling_box(problem: Problem) -> tuple[FloatArray, FloatArray]:
    """(lo, hi) (N,) [rad]: a joint's limits where both are finite; ``q_start ± π`` where neither is; a
    2π-wide window from the finite limit towards the start where only one is (widened to reach
    ``q_start ± π`` if the start lies farther out)."""
    lim = problem.chain.limits
    q0 = problem.q_start
    lo = np.array(lim[:, 0], dtype=np.float64)
    hi = np.array(lim[:, 1], dtype=np.float64)
    for j in range(lo.shape[0]):
        lo_ok, hi_ok = bool(np.isfinite(lo[j])), bool(np.isfinite(hi[j]))
        if not lo_ok and not hi_ok:
            lo[j], hi[j] = q0[j] - np.pi, q0[j] + np.pi
        elif not hi_ok:
            hi[j] = max(lo[j] + 2 * np.pi, q0[j] + np.pi)
        elif not lo_ok:
            lo[j] = min(hi[j] - 2 * np.pi, q0[j] - np.pi)
    return lo, hi


@njit(cache=True)
def distance_q(a: FloatArray, b: FloatArray) -> float:
    """|a − b|₂ [rad] of two configurations (N,)."""
    acc = 0.0
    for k in range(a.shape[0]):
        d = a[k] - b[k]
        acc += d * d
    return np.sqrt(acc)


@njit(cache=True)
def nearest_q(tree_q: FloatArray, n_nodes: int, q: FloatArray) -> tuple[int, float]:
    """Index of the node among ``tree_q[:n_nodes]`` nearest to `q` (L2; the first one on ties) and its
    distance [rad]. Brute force; the partial sum stops a node as soon as it exceeds the best."""
    best = np.inf
    arg = -1
    n = q.shape[0]
    for i in range(n_nodes):
        acc = 0.0
        for k in range(n):
            d = tree_q[i, k] - q[k]
            acc += d * d
            if acc >= best:
                break
        if acc < best:
            best = acc
            arg = i
    return arg, np.sqrt(best)


@njit(cache=True)
def steer_into(q_near: FloatArray, q_to: FloatArray, dist: float, step: float, out: FloatArray) -> bool:
    """``out = q_near + min(1, step / dist) (q_to − q_near)``; exactly `q_to` (and True) when
    ``dist <= step``, so that a connection lands on the node it aims at, bit for bit."""
    if dist <= step:
        for k in range(out.shape[0]):
            out[k] = q_to[k]
        return True
    f = step / dist
    for k in range(out.shape[0]):
        out[k] = q_near[k] + f * (q_to[k] - q_near[k])
    return False


def joint_path_length(Q: FloatArray) -> float:
    """Joint-space length of a path Q (P, N): the sum of |Δq|₂ over its edges [rad]."""
    if Q.shape[0] < 2:
        return 0.0
    return float(np.sum(np.linalg.norm(np.diff(Q, axis=0), axis=1)))


def ee_path_length(problem: Problem, Q: FloatArray, B: FloatArray | None = None) -> float:
    """End-effector polyline length through the nodes of Q (P, N) [m], placed by their base poses B (P, 7)
    on a free-floating base (a fixed base without)."""
    if Q.shape[0] < 2:
        return 0.0
    Q = np.ascontiguousarray(Q)
    if B is None:
        P = joint_positions_batch(problem.chain.arrays, Q)[:, -1]
    else:
        P = placed_joint_positions(problem.chain.arrays, Q, np.ascontiguousarray(B))[:, -1]
    return float(np.sum(np.linalg.norm(np.diff(P, axis=0), axis=1)))


def joint_plan_result(
    problem: Problem,
    *,
    algorithm: str,
    status: Status,
    tree_q: FloatArray,
    tree_parent: np.ndarray,
    path: np.ndarray,
    goals: FloatArray,
    iterations: int,
    collisions: int,
    edge_check_steps: int,
    planning_s: float,
    first_solution_iteration: int | None,
    time_limit_fired: bool,
    nearest_among: int | None = None,
    tree_base: FloatArray | None = None,
    rejected_attitude: int = 0,
) -> PlanResult:
    """A joint-space planner's result: the tree's end-effectors by FK, placed by the nodes' base poses
    `tree_base` (K, 7) on a free-floating base (identity poses by default, a fixed base), and the best
    distance to the target, that of the path's last node, else the least over the first `nearest_among`
    nodes (all by default)."""
    if tree_base is None:
        tree_base = np.tile(IDENTITY_POSE, (tree_q.shape[0], 1))
        tree_ee = joint_positions_batch(problem.chain.arrays, tree_q)[:, -1].copy()
    else:
        tree_ee = placed_joint_positions(problem.chain.arrays, tree_q, tree_base)[:, -1].copy()
    d_ee = np.linalg.norm(tree_ee - problem.target, axis=1)
    best = float(d_ee[path[-1]]) if len(path) else float(np.min(d_ee[:nearest_among]))
    return PlanResult(
        status=status,
        iterations=iterations,
        tree_ee=tree_ee,
        tree_q=tree_q,
        tree_base=tree_base,
        tree_parent=tree_parent.astype(np.int64),
        path=path,
        best_distance=best,
        rejected={
            "collision": collisions,
            "joint_limits": 0,
            "no_progress": 0,
            "attitude_limit": rejected_attitude,
        },
        edge_check_steps=edge_check_steps,
        goal_connection_attempts=0,
        planning_s=planning_s,
        algorithm=algorithm,
        goal_configurations=goals.copy(),
        first_solution_iteration=first_solution_iteration,
        time_limit_fired=time_limit_fired,
    )
