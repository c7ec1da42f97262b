"""Path shortcutting: random shortcuts, then a greedy pass that drops nodes; every new edge certified.

Length is the joint-space length, the sum of |Δq|₂ over the edges [rad] (`joint_space`); endpoints are
fixed. Fixed base only (a free-floating base's poses along a changed path would change too).

1. Random shortcuts, `rounds` times: draw two path parameters t1 < t2 uniformly along the path's
   length; if they fall on different edges i < j, take the configurations a, b there, and replace the
   stretch ``Q[i] -> a -> ... -> b -> Q[j+1]`` by the straight edges ``Q[i] -> a -> b -> Q[j+1]``,
   when all three are certified free (`edges.edge_free`: `edges.edge_check_to_known` after rejecting
   probes) and |b − a| is shorter than the stretch of path between them (by the triangle inequality it
   is never longer; the test only discards rounding-level gains). Q[i] -> a and b -> Q[j+1] are parts
   of edges already certified; they are certified again anyway, so that every edge of the result has
   its own certificate. A round with t1, t2 on one edge changes nothing (that edge is straight).
2. Final pass, deterministic: for each intermediate node in order, drop it when the edge from the node
   before it (as kept) to the node after it certifies and is no longer than the two edges it replaces.

Every accepted change shortens the path or leaves it as long, so the result is never longer; the
length is also measured before and after, and if rounding made the result longer, by however little,
the original path is returned. Compiled: one kernel runs both stages on a buffer of P + rounds rows
(an accepted shortcut removes j − i >= 1 nodes and inserts 2, so a path grows by at most one node per
round).
"""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.compile_clock import planning_clock
from spacearm_cli.core.edges import EdgeStats, edge_free, new_edge_stats
from spacearm_cli.core.errors import UnsupportedProblemError
from spacearm_cli.core.jit import njit
from spacearm_cli.core.planning.floating_edges import (
    EDGE_FREE,
    FloatingWork,
    floating_edge_free,
    floating_goal_into,
    floating_meets_goal,
    floating_work,
)
from spacearm_cli.core.planning.joint_space import distance_q, ee_path_length, joint_path_length
from spacearm_cli.core.records import ArmArrays, BaseArrays, GoalArrays, SceneArrays
from spacearm_cli.core.types import Problem, ShortcutStats

_GAIN = 1e-12  # [rad] a random shortcut must shorten the path by more than this

# counts[] slots of the kernels (the edge checks count themselves: `edges.EdgeStats`).
SHORTCUTS, REMOVED = range(2)


@njit(cache=True)
def _draw(Q: FloatArray, m: int, seg: FloatArray, rng: np.random.Generator) -> tuple[int, int, float, float]:
    """A random shortcut of the path ``Q[:m]``: two parameters drawn uniformly along its length, on edges
    i < j at s1, s2 in (0, 1) along them; i = -1 when they fall on one edge or an end (`seg` (>= m,) is
    scratch: the edges' lengths)."""
    total = 0.0
    for k in range(m - 1):
        seg[k] = distance_q(Q[k], Q[k + 1])
        total += seg[k]
    t1 = rng.random() * total
    t2 = rng.random() * total
    if t1 > t2:
        t1, t2 = t2, t1
    i = 0
    acc_i = 0.0
    while i < m - 2 and acc_i + seg[i] <= t1:
        acc_i += seg[i]
        i += 1
    j = i
    acc_j = acc_i
    while j < m - 2 and acc_j + seg[j] <= t2:
        acc_j += seg[j]
        j += 1
    if j == i or seg[i] <= 0.0 or seg[j] <= 0.0:
        return -1, -1, 0.0, 0.0
    s1 = (t1 - acc_i) / seg[i]
    s2 = (t2 - acc_j) / seg[j]
    if not (0.0 < s1 < 1.0 and 0.0 < s2 < 1.0):
        return -1, -1, 0.0, 0.0
    return i, j, s1, s2


@njit(cache=True)
def _shortcut_kernel(
    arm: ArmArrays,
    scene: SceneArrays,
    Q: FloatArray,
    rounds: int,
    rng: np.random.Generator,
    buf: FloatArray,
    counts: np.ndarray,
    edge_stats: np.ndarray,
) -> int:
    """Shortcut Q (P, N) into ``buf[:m]`` (buf has >= P + rounds rows); returns m (see the module)."""
    p_in = Q.shape[0]
    n = Q.shape[1]
    for r in range(p_in):
        buf[r, :] = Q[r]
    m = p_in
    seg = np.empty(buf.shape[0])
    a = np.empty(n)
    b = np.empty(n)
    for _ in range(rounds):
        if m < 3:
            break
        i, j, s1, s2 = _draw(buf, m, seg, rng)
        if i < 0:
            continue
        for k in range(n):
            a[k] = buf[i, k] + s1 * (buf[i + 1, k] - buf[i, k])
            b[k] = buf[j, k] + s2 * (buf[j + 1, k] - buf[j, k])
        old = (1.0 - s1) * seg[i] + s2 * seg[j]
        for k in range(i + 1, j):
            old += seg[k]
        if not distance_q(a, b) < old - _GAIN:
            continue
        if not (
            edge_free(arm, scene, a, b, edge_stats)
            and edge_free(arm, scene, buf[i], a, edge_stats)
            and edge_free(arm, scene, b, buf[j + 1], edge_stats)
        ):
            continue
        # Splice: rows 0..i, a, b, rows j+1..m-1.
        tail = m - (j + 1)
        shift = (i + 3) - (j + 1)  # new position of row j+1 minus the old one
        if shift > 0:
            for k in range(tail - 1, -1, -1):
                buf[j + 1 + shift + k, :] = buf[j + 1 + k]
        elif shift < 0:
            for k in range(tail):
                buf[j + 1 + shift + k, :] = buf[j + 1 + k]
        buf[i + 1, :] = a
        buf[i + 2, :] = b
        m = i + 3 + tail
        counts[SHORTCUTS] += 1
    # Final pass: drop node k when prev -> next certifies and is no longer.
    k = 1
    while k < m - 1:
        direct = distance_q(buf[k - 1], buf[k + 1])
        via = distance_q(buf[k - 1], buf[k]) + distance_q(buf[k], buf[k + 1])
        if direct <= via and edge_free(arm, scene, buf[k - 1], buf[k + 1], edge_stats):
            for r in range(k, m - 1):
                buf[r, :] = buf[r + 1]
            m -= 1
            counts[REMOVED] += 1
        else:
            k += 1
    return m


@njit(cache=True)
def _replay(
    arm: ArmArrays,
    scene: SceneArrays,
    base: BaseArrays,
    goal: GoalArrays,
    Q: FloatArray,
    B: FloatArray,
    first: int,
    m: int,
    work: FloatingWork,
) -> bool:
    """A changed free-floating path ``Q[:m]`` from node `first` on (its poses B up to `first` known):
    integrate and certify every edge after it with the base poses it now gives (into B), and re-aim the
    last node at the goal if the new poses carry its end-effector out of the tolerance. False when an
    edge fails or the goal cannot be re-aimed."""
    for e in range(first, m - 1):
        if floating_edge_free(arm, scene, base, Q[e], Q[e + 1], B[e], work) != EDGE_FREE:
            return False
        B[e + 1, :] = work.motion.end
    if floating_meets_goal(arm, goal, Q[m - 1], B[m - 1]):
        return True
    q_goal = np.empty(Q.shape[1])
    pose_goal = np.empty(7)
    status = floating_goal_into(arm, scene, base, goal, Q[m - 2], B[m - 2], Q[m - 1], work, q_goal, pose_goal)
    if status != EDGE_FREE:
        return False
    Q[m - 1, :] = q_goal
    B[m - 1, :] = pose_goal
    return True


@njit(cache=True)
def _length(Q: FloatArray, m: int) -> float:
    """Joint-space length [rad] of ``Q[:m]``."""
    total = 0.0
    for k in range(m - 1):
        total += distance_q(Q[k], Q[k + 1])
    return total


@njit(cache=True)
def _floating_shortcut_kernel(
    arm: ArmArrays,
    scene: SceneArrays,
    base: BaseArrays,
    goal: GoalArrays,
    path: tuple[FloatArray, FloatArray],
    rounds: int,
    rng: np.random.Generator,
    rows: tuple[tuple[FloatArray, FloatArray], tuple[FloatArray, FloatArray]],
    counts: np.ndarray,
    edge_stats: np.ndarray,
) -> int:
    """`_shortcut_kernel` on a free-floating base: each candidate is the path (Q (P, N), its base poses B
    (P, 7)) with the stretch replaced (or the node dropped), replayed from the change on (`_replay`), and
    taken when it certifies and is shorter (the final pass: no longer). `rows` = (buf, trial), each
    (configurations, base poses): writes ``buf[:m]``; returns m."""
    Q, B = path
    (buf_q, buf_b), (try_q, try_b) = rows
    p_in, n = Q.shape[0], Q.shape[1]
    work = floating_work(scene, base, n, edge_stats)
    buf_q[:p_in] = Q
    buf_b[:p_in] = B
    m = p_in
    seg = np.empty(buf_q.shape[0])
    for _ in range(rounds):
        if m < 3:
            break
        i, j, s1, s2 = _draw(buf_q, m, seg, rng)
        if i < 0:
            continue
        # The trial path: rows 0..i, a, b, rows j+1..m-1, replayed from row i.
        try_q[: i + 1] = buf_q[: i + 1]
        try_b[: i + 1] = buf_b[: i + 1]
        for k in range(n):
            try_q[i + 1, k] = buf_q[i, k] + s1 * (buf_q[i + 1, k] - buf_q[i, k])
            try_q[i + 2, k] = buf_q[j, k] + s2 * (buf_q[j + 1, k] - buf_q[j, k])
        tail = m - (j + 1)
        try_q[i + 3 : i + 3 + tail] = buf_q[j + 1 : m]
        c = i + 3 + tail
        if not _length(try_q, c) < _length(buf_q, m) - _GAIN:
            continue
        if not _replay(arm, scene, base, goal, try_q, try_b, i, c, work):
            continue
        if not _length(try_q, c) < _length(buf_q, m) - _GAIN:  # (a re-aimed goal moved the end)
            continue
        buf_q[:c] = try_q[:c]
        buf_b[:c] = try_b[:c]
        m = c
        counts[SHORTCUTS] += 1
    k = 1
    while k < m - 1:
        try_q[:k] = buf_q[:k]
        try_b[:k] = buf_b[:k]
        try_q[k : m - 1] = buf_q[k + 1 : m]
        before = _length(buf_q, m)
        if (
            _length(try_q, m - 1) <= before
            and _replay(arm, scene, base, goal, try_q, try_b, k - 1, m - 1, work)
            and _length(try_q, m - 1) <= before  # (a re-aimed goal moved the end)
        ):
            buf_q[: m - 1] = try_q[: m - 1]
            buf_b[: m - 1] = try_b[: m - 1]
            m -= 1
            counts[REMOVED] += 1
            continue
        k += 1
    return m


def shortcut_path(
    problem: Problem,
    Q: FloatArray,
    rng: np.random.Generator,
    rounds: int = 200,
    margin: float = 1e-4,
    max_steps: int = 100_000,
) -> tuple[FloatArray, ShortcutStats]:
    """Shorten the path Q (P, N) [rad] (its edges certified free, fixed base); returns (Q', stats) with
    Q'[0] = Q[0], Q'[-1] = Q[-1] and joint-space length(Q') <= length(Q).

    `margin` [m] and `max_steps` are the edge check's (pass the options' `clearance_margin` and
    `edge_max_steps`); `rng` draws the random shortcuts.
    """
    if problem.mass is not None:
        raise UnsupportedProblemError(
            "shortcut",
            "shortcut_path takes a fixed base: a free-floating path's base poses change with it, so "
            "shorten it with shortcut_floating_path",
            option="shortcut",
        )
    t0 = planning_clock()
    chain = problem.chain
    Q = np.ascontiguousarray(Q, dtype=np.float64)
    buf = np.empty((Q.shape[0] + max(rounds, 0) + 1, Q.shape[1]))
    counts, edge_stats = np.zeros(2, dtype=np.int64), new_edge_stats()
    scene = problem.scene_arrays(margin, max_steps)
    m = _shortcut_kernel(chain.arrays, scene, Q, max(rounds, 0), rng, buf, counts, edge_stats)
    out = buf[:m].copy()
    before, after = joint_path_length(Q), joint_path_length(out)
    if after > before:  # rounding only (see the module docstring): keep the original
        out, after = Q.copy(), before
    return out, _stats(problem, Q, out, None, None, counts, edge_stats, planning_clock() - t0)


def shortcut_floating_path(
    problem: Problem,
    Q: FloatArray,
    B: FloatArray,
    rng: np.random.Generator,
    rounds: int = 200,
    margin: float = 1e-4,
    max_steps: int = 100_000,
) -> tuple[FloatArray, FloatArray, ShortcutStats]:
    """`shortcut_path` on a free-floating base: Q (P, N) [rad] with its base poses B (P, 7); returns (Q',
    B', stats). A change moves the base differently from there on, so the rest of the path is integrated
    again and every edge after the change certified with the poses it now gives; where the new poses
    carry the last end-effector out of the tolerance, the last node is solved again from the one before
    (docs/free-floating.md). Q'[0] = Q[0]; Q'[-1] meets the goal; the joint-space length never grows."""
    t0 = planning_clock()
    Q = np.ascontiguousarray(Q, dtype=np.float64)
    B = np.ascontiguousarray(B, dtype=np.float64)
    rows = Q.shape[0] + max(rounds, 0) + 3
    buf = (np.empty((rows, Q.shape[1])), np.empty((rows, 7)))
    trial = (np.empty((rows, Q.shape[1])), np.empty((rows, 7)))
    counts, edge_stats = np.zeros(2, dtype=np.int64), new_edge_stats()
    scene = problem.scene_arrays(margin, max_steps)
    arm, base, goal = problem.chain.arrays, problem.base_arrays(), problem.goal_arrays()
    m = _floating_shortcut_kernel(
        arm, scene, base, goal, (Q, B), max(rounds, 0), rng, (buf, trial), counts, edge_stats
    )
    out_q, out_b = buf[0][:m].copy(), buf[1][:m].copy()
    if joint_path_length(out_q) > joint_path_length(Q):  # rounding only: keep the original
        out_q, out_b = Q.copy(), B.copy()
    return out_q, out_b, _stats(problem, Q, out_q, B, out_b, counts, edge_stats, planning_clock() - t0)


def _stats(
    problem: Problem,
    Q: FloatArray,
    out: FloatArray,
    B: FloatArray | None,
    out_b: FloatArray | None,
    counts: np.ndarray,
    edge_stats: np.ndarray,
    seconds: float,
) -> ShortcutStats:
    """What shortcutting did, the end-effector lengths placed by the base poses B, out_b where given."""
    return ShortcutStats(
        joint_length_before=joint_path_length(Q),
        joint_length_after=joint_path_length(out),
        ee_length_before=ee_path_length(problem, Q, B),
        ee_length_after=ee_path_length(problem, out, out_b),
        nodes_before=int(Q.shape[0]),
        nodes_after=int(out.shape[0]),
        shortcuts=int(counts[SHORTCUTS]),
        removed=int(counts[REMOVED]),
        edge_checks=EdgeStats.of(edge_stats).checks,
        edge_check_steps=EdgeStats.of(edge_stats).steps,
        shortcut_s=seconds,
    )
