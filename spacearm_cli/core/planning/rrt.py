"""The paper's RRT over end-effector positions with goal bias and one FABRIK operation per node.

Section III.B, with Improved Step 2 (artificial guidance) and Improved Step 3 (FABRIK):

1. the root is the start configuration's end-effector p_Es;
2. draw p_rand: the target with probability p_goal, else uniform in the sampling box; find the nearest
   node p_near; request ``p_req = p_near + u · (p_rand − p_near)/|p_rand − p_near|`` (p_rand itself if
   it is nearer than u);
3. run `ik_operations` paper-FABRIK operations from the nearest node's configuration towards p_req;
   the end-effector this yields, not p_req, is the new node (Eq. 30);
4-5. reject it if it violates the joint limits (Eq. 17), makes no progress, or if the straight
   joint-space motion from the nearest configuration collides (certified edge check, Eq. 16);
6. add it with p_near as its parent;
7. stop when it lies within the tolerance of the target.

Goal connection (ours, optional, `RRTOptions.goal_connect`): the paper's FABRIK has fixed points
several centimetres from a target (SPEC §1; 8-20 cm for the tree's nodes on the paper scenario), so
nodes pile up there and a tolerance of 2 cm is met only by chance (2 of 50 seeds for Case 2). With
goal connection, every new node within `connect_radius` of the target also tries a converging solve
to the target itself (damped least squares from the node's configuration) and, if that solve meets
the tolerance within the limits and its straight joint-space edge is certified free, adds it as the
goal node. With it off, the loop is the paper's algorithm exactly.

The loop runs compiled, in chunks of iterations so that the caller can report progress and enforce a
wall-clock limit between chunks; chunking does not change the result. The random numbers come from
the caller's `numpy.random.Generator`, used inside the compiled loop (numba shares its state).
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from numba import njit

from spacearm_cli.core.collision import edge_check, motion_bound_matrix
from spacearm_cli.core.ik.dls import DEFAULT_DAMPING, DEFAULT_MAX_ERROR_STEP, dls_solve_into
from spacearm_cli.core.ik.fabrik_paper import fabrik_paper_operation_into
from spacearm_cli.core.kinematics import distance3, joint_positions, joint_positions_into, link_lengths
from spacearm_cli.core.nearest import NearestIndex, index_insert, index_nearest, new_index
from spacearm_cli.core.types import FloatArray, PlanResult, Problem, RRTOptions, Status

# counters[] slots shared between the compiled loop and Python.
N_NODES, ITERATIONS, GOAL_NODE, BEST_NODE, REJ_COLLISION, REJ_LIMITS, REJ_STALL, EDGE_STEPS, CONNECTS = range(
    9
)
_REJECTION_NAMES = {REJ_COLLISION: "collision", REJ_LIMITS: "joint_limits", REJ_STALL: "no_progress"}
# A new node closer than this to its parent [m] is a stalled IK step, not an extension.
_MIN_PROGRESS = 1e-9
# Iterations per compiled chunk between progress reports / time-limit checks.
CHUNK = 2048
# Goal connection: DLS iterations per attempt, and the accuracy it aims at (well inside any tolerance).
_CONNECT_ITERS = 100
_CONNECT_AIM = 1e-5


@njit(cache=True)
def _add_node(
    tree_ee: FloatArray,
    tree_q: FloatArray,
    tree_parent: np.ndarray,
    index: NearestIndex,
    counters: np.ndarray,
    p: FloatArray,
    q: FloatArray,
    parent: int,
) -> int:
    """Append a node (end-effector `p` (3,) [m], configuration `q` (N,) [rad]); returns its index."""
    i = counters[N_NODES]
    tree_ee[i, :] = p
    tree_q[i, :] = q
    tree_parent[i] = parent
    index_insert(index, tree_ee, i)
    counters[N_NODES] = i + 1
    return i


@njit(cache=True)
def _rrt_chunk(
    dh: FloatArray,
    ee: FloatArray,
    lengths: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    radii: FloatArray,
    obstacles: FloatArray,
    W: FloatArray,
    target: FloatArray,
    tol: float,
    step: float,
    goal_bias: float,
    box_lo: FloatArray,
    box_hi: FloatArray,
    ik_operations: int,
    margin: float,
    edge_max_steps: int,
    connect_radius: float,
    rng: np.random.Generator,
    tree_ee: FloatArray,
    tree_q: FloatArray,
    tree_parent: np.ndarray,
    index: NearestIndex,
    counters: np.ndarray,
    best: FloatArray,
    stop_at: int,
) -> bool:
    """Run RRT iterations until `stop_at` iterations in total or the target is reached (returns True).

    State lives in the caller's arrays: the tree (`tree_ee` (K, 3) [m], `tree_q` (K, N) [rad],
    `tree_parent` (K,)), the nearest-node `index`, `counters` (see the slot names) and `best[0]`, the
    smallest node-to-target distance so far [m]. `connect_radius` <= 0 turns goal connection off.
    """
    n = dh.shape[0]
    p_rand = np.empty(3)
    p_req = np.empty(3)
    q_new = np.empty(n)
    pts = np.empty((n + 1, 3))
    pf = np.empty((n + 1, 3))
    frame = np.empty((5, 3))
    q_goal = np.empty(n)
    dls_errors = np.empty(_CONNECT_ITERS)
    while counters[ITERATIONS] < stop_at:
        counters[ITERATIONS] += 1
        # Improved Step 2: artificial guidance with probability p_goal.
        if rng.random() < goal_bias:
            p_rand[:] = target
        else:
            for k in range(3):
                p_rand[k] = box_lo[k] + rng.random() * (box_hi[k] - box_lo[k])
        near, dist = index_nearest(index, tree_ee, p_rand)
        if dist <= 0.0:
            counters[REJ_STALL] += 1
            continue
        frac = min(1.0, step / dist)
        for k in range(3):
            p_req[k] = tree_ee[near, k] + frac * (p_rand[k] - tree_ee[near, k])
        # Improved Step 3: FABRIK from the nearest node's configuration (Eq. 19-30).
        q_near = tree_q[near]
        for k in range(n):
            q_new[k] = q_near[k]
        for _ in range(ik_operations):
            fabrik_paper_operation_into(dh, ee, lengths, lo, hi, q_new, p_req, pts, pf, frame, q_new)
        # pts now holds FK(q_new): pts[n] is the new node p_new (Eq. 30).
        within = True
        for k in range(n):
            if q_new[k] < lo[k] or q_new[k] > hi[k]:
                within = False
        if not within:  # Eq. 17
            counters[REJ_LIMITS] += 1
            continue
        if distance3(pts[n], tree_ee[near]) < _MIN_PROGRESS:
            counters[REJ_STALL] += 1
            continue
        # Steps 4-5: the continuous motion from q_near to q_new must be collision-free (Eq. 16).
        status, _, _, steps = edge_check(dh, ee, radii, obstacles, W, q_near, q_new, margin, edge_max_steps)
        counters[EDGE_STEPS] += steps
        if status != 0:
            counters[REJ_COLLISION] += 1
            continue
        # Step 6: add the node.
        i = _add_node(tree_ee, tree_q, tree_parent, index, counters, pts[n], q_new, near)
        # Step 7: stopping criterion.
        d_goal = distance3(pts[n], target)
        if d_goal < best[0]:
            best[0] = d_goal
            counters[BEST_NODE] = i
        if d_goal <= tol:
            counters[GOAL_NODE] = i
            return True
        if d_goal <= connect_radius:
            # Goal connection: a converging solve from the new node to the target itself.
            counters[CONNECTS] += 1
            for k in range(n):
                q_goal[k] = q_new[k]
            _, err = dls_solve_into(
                dh, ee, lo, hi, q_goal, target, _CONNECT_ITERS, _CONNECT_AIM, DEFAULT_DAMPING,
                DEFAULT_MAX_ERROR_STEP, dls_errors,
            )  # fmt: skip
            if err <= tol:
                status, _, _, steps = edge_check(
                    dh, ee, radii, obstacles, W, q_new, q_goal, margin, edge_max_steps
                )
                counters[EDGE_STEPS] += steps
                if status == 0:
                    joint_positions_into(dh, ee, q_goal, pts)
                    g = _add_node(tree_ee, tree_q, tree_parent, index, counters, pts[n], q_goal, i)
                    best[0] = err
                    counters[BEST_NODE] = g
                    counters[GOAL_NODE] = g
                    return True
    return False


def default_sampling_box(problem: Problem) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """A cube of half-width equal to the arm's reach, centred on joint 1: every reachable point [m]."""
    chain = problem.chain
    base = joint_positions(chain.dh, chain.ee, problem.q_start)[0]
    r = float(np.sum(link_lengths(chain.dh, chain.ee)))
    lo = base - r
    hi = base + r
    return (float(lo[0]), float(lo[1]), float(lo[2])), (float(hi[0]), float(hi[1]), float(hi[2]))


ProgressFn = Callable[[int, int, float], None]


def plan_rrt(
    problem: Problem,
    options: RRTOptions,
    rng: np.random.Generator,
    progress: ProgressFn | None = None,
) -> PlanResult:
    """Grow the paper's RRT until a node is within tolerance of the target or a budget runs out.

    `progress(iterations, tree_nodes, best_distance_m)` is called between compiled chunks.
    """
    chain = problem.chain
    n = chain.n_joints
    dh, ee = chain.dh, chain.ee
    lengths = link_lengths(dh, ee)
    lo = np.ascontiguousarray(chain.limits[:, 0])
    hi = np.ascontiguousarray(chain.limits[:, 1])
    W = motion_bound_matrix(dh, ee)
    capacity = options.max_iterations + 2  # one node per iteration, plus a connected goal node
    tree_ee = np.zeros((capacity, 3))
    tree_q = np.zeros((capacity, n))
    tree_parent = np.full(capacity, -1, dtype=np.int64)
    start_points = joint_positions(dh, ee, problem.q_start)
    reach = float(np.sum(lengths))
    index = new_index(start_points[0], reach * (1.0 + 1e-9) + 1e-9, capacity)
    tree_ee[0] = start_points[-1]
    tree_q[0] = problem.q_start
    index_insert(index, tree_ee, 0)
    counters = np.zeros(9, dtype=np.int64)
    counters[N_NODES] = 1
    counters[GOAL_NODE] = -1
    best = np.array([float(np.linalg.norm(start_points[-1] - problem.target))])
    box_lo = np.array(options.sampling_lo, dtype=np.float64)
    box_hi = np.array(options.sampling_hi, dtype=np.float64)

    connect_radius = options.connect_radius if options.goal_connect else -1.0
    t0 = time.perf_counter()
    status = Status.ITERATION_LIMIT
    reached = best[0] <= problem.tolerance
    if reached:
        counters[GOAL_NODE] = 0
    while not reached and counters[ITERATIONS] < options.max_iterations:
        stop_at = min(options.max_iterations, int(counters[ITERATIONS]) + CHUNK)
        reached = _rrt_chunk(
            dh, ee, lengths, lo, hi, chain.link_radii, problem.obstacles, W, problem.target,
            problem.tolerance, options.step, options.goal_bias, box_lo, box_hi, options.ik_operations,
            options.clearance_margin, options.edge_max_steps, connect_radius, rng, tree_ee, tree_q,
            tree_parent, index, counters, best, stop_at,
        )  # fmt: skip
        if progress is not None:
            progress(int(counters[ITERATIONS]), int(counters[N_NODES]), float(best[0]))
        if options.time_limit is not None and time.perf_counter() - t0 > options.time_limit and not reached:
            status = Status.TIME_LIMIT
            break
    planning_s = time.perf_counter() - t0
    k = int(counters[N_NODES])
    path = np.empty(0, dtype=np.int64)
    if reached:
        status = Status.EXACT_SOLUTION
        node = int(counters[GOAL_NODE])
        chain_back = []
        while node >= 0:
            chain_back.append(node)
            node = int(tree_parent[node])
        path = np.array(chain_back[::-1], dtype=np.int64)
    rejected = {name: int(counters[slot]) for slot, name in _REJECTION_NAMES.items()}
    return PlanResult(
        status=status,
        iterations=int(counters[ITERATIONS]),
        tree_ee=tree_ee[:k].copy(),
        tree_q=tree_q[:k].copy(),
        tree_parent=tree_parent[:k].copy(),
        path=path,
        best_distance=float(best[0]),
        rejected=rejected,
        edge_check_steps=int(counters[EDGE_STEPS]),
        goal_connection_attempts=int(counters[CONNECTS]),
        planning_s=planning_s,
    )
