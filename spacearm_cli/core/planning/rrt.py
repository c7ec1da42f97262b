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

from spacearm_cli.core.collision import edge_check, link_clearances_into, motion_bound_matrix
from spacearm_cli.core.floating.momentum import MassArrays, base_edge_into, mass_arrays
from spacearm_cli.core.floating.pose import (
    IDENTITY_POSE,
    obstacles_in_base_into,
    place_points_into,
    quat_matrix_into,
    to_base_into,
)
from spacearm_cli.core.floating.rns import reaction_null_space_step_into
from spacearm_cli.core.ik.dls import DEFAULT_DAMPING, DEFAULT_MAX_ERROR_STEP, dls_solve_into
from spacearm_cli.core.ik.fabrik_paper import fabrik_paper_operation_into
from spacearm_cli.core.kinematics import distance3, joint_positions, joint_positions_into, link_lengths
from spacearm_cli.core.nearest import NearestIndex, index_insert, index_nearest, new_index
from spacearm_cli.core.types import FloatArray, PlanResult, Problem, RRTOptions, Status

# counters[] slots shared between the compiled loop and Python.
(N_NODES, ITERATIONS, GOAL_NODE, BEST_NODE, REJ_COLLISION, REJ_LIMITS, REJ_STALL, EDGE_STEPS, CONNECTS,
 RNS_FALLBACK) = range(10)  # fmt: skip
_REJECTION_NAMES = {REJ_COLLISION: "collision", REJ_LIMITS: "joint_limits", REJ_STALL: "no_progress"}
# A new node closer than this to its parent [m] is a stalled IK step, not an extension.
_MIN_PROGRESS = 1e-9
# Iterations per compiled chunk between progress reports / time-limit checks.
CHUNK = 2048
# Goal connection: DLS iterations per attempt, and the accuracy it aims at (well inside any tolerance).
_CONNECT_ITERS = 100
_CONNECT_AIM = 1e-5
# Goal connection with a moving base: rounds of (solve, integrate, correct the aim).
_CONNECT_ROUNDS = 6
# Midpoint refinements of the reaction-null-space projection (see `floating.rns`).
RNS_ROUNDS = 3
# A reaction-null-space step moving any joint further than this [rad] falls back to FABRIK.
_RNS_MAX_JOINT_STEP = 0.5
# Reaction-null-space extension: tries, halving the step each time, before falling back to FABRIK.
_RNS_TRIES = 3
# Goal connection under the reaction null space: at most this many greedy steps.
_RNS_CONNECT_STEPS = 30


@njit(cache=True)
def _add_node(
    tree_ee: FloatArray,
    tree_q: FloatArray,
    tree_base: FloatArray,
    tree_parent: np.ndarray,
    index: NearestIndex,
    counters: np.ndarray,
    p: FloatArray,
    q: FloatArray,
    pose: FloatArray,
    parent: int,
) -> int:
    """Append a node (end-effector `p` (3,) [m] in Σ_I, configuration `q` (N,) [rad], base pose (7,));
    returns its index."""
    i = counters[N_NODES]
    tree_ee[i, :] = p
    tree_q[i, :] = q
    tree_base[i, :] = pose
    tree_parent[i] = parent
    index_insert(index, tree_ee, i)
    counters[N_NODES] = i + 1
    return i


@njit(cache=True)
def _goal_edge_floating(
    dh: FloatArray,
    ee: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    mass: MassArrays,
    base_steps: int,
    q_from: FloatArray,
    pose_from: FloatArray,
    target: FloatArray,
    q_goal: FloatArray,
    pose_goal: FloatArray,
    pts: FloatArray,
    quats: FloatArray,
    pos: FloatArray,
    dls_errors: FloatArray,
) -> float:
    """Goal connection with a moving base: solve for the target in the base frame, integrate the edge,
    and correct the base-frame aim by the miss in Σ_I until it converges (the base's reaction to the
    connecting motion is a few millimetres, so a handful of rounds suffice). Returns the miss [m]."""
    n = dh.shape[0]
    aim = np.empty(3)
    to_base_into(pose_from, target, aim)
    for k in range(n):
        q_goal[k] = q_from[k]
    p_I = np.empty((1, 3))
    miss = np.inf
    for _ in range(_CONNECT_ROUNDS):
        dls_solve_into(dh, ee, lo, hi, q_goal, aim, _CONNECT_ITERS, _CONNECT_AIM, DEFAULT_DAMPING,
                       DEFAULT_MAX_ERROR_STEP, dls_errors)  # fmt: skip
        base_edge_into(dh, ee, mass, q_from, q_goal, pose_from, base_steps, quats, pos, pose_goal)
        joint_positions_into(dh, ee, q_goal, pts)
        place_points_into(pose_goal, pts[n : n + 1], p_I)
        miss = distance3(p_I[0], target)
        if miss <= _CONNECT_AIM:
            break
        # Aim where the end-effector must be, in the goal pose's base frame, to land on the target.
        for a in range(3):
            p_I[0, a] = target[a] - p_I[0, a]
        R = np.empty((3, 3))
        quat_matrix_into(pose_goal, R)
        for a in range(3):
            aim[a] += R[0, a] * p_I[0, 0] + R[1, a] * p_I[0, 1] + R[2, a] * p_I[0, 2]
    return miss


@njit(cache=True)
def _rns_step_fits(q0: FloatArray, q1: FloatArray, lo: FloatArray, hi: FloatArray) -> bool:
    """A reaction-null-space step q0 -> q1 is used if it keeps the joint limits (Eq. 17) and is short
    enough (`_RNS_MAX_JOINT_STEP` per joint) for its linearisation."""
    for k in range(q0.shape[0]):
        if q1[k] < lo[k] or q1[k] > hi[k] or abs(q1[k] - q0[k]) > _RNS_MAX_JOINT_STEP:
            return False
    return True


@njit(cache=True)
def _rns_connect(
    dh: FloatArray,
    ee: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    radii: FloatArray,
    obstacles: FloatArray,
    W: FloatArray,
    target: FloatArray,
    tol: float,
    step: float,
    margin: float,
    edge_max_steps: int,
    mass: MassArrays,
    base_steps: int,
    rns_rounds: int,
    tree_ee: FloatArray,
    tree_q: FloatArray,
    tree_base: FloatArray,
    tree_parent: np.ndarray,
    index: NearestIndex,
    counters: np.ndarray,
    start: int,
) -> tuple[int, float]:
    """Goal connection under the reaction null space: greedy reaction-null-space steps of at most `step`
    [m] from node `start` towards the target, each certified and added as a node, until one is within
    `tol` (returns its index) or a step fails (-1). Returns (node, its distance to the target [m])."""
    n = dh.shape[0]
    node = start
    pts = np.empty((n + 1, 3))
    aim = np.empty(3)
    q1 = np.empty(n)
    pose1 = np.empty(7)
    p_I = np.empty((1, 3))
    quats = np.empty((base_steps + 1, 4))
    pos = np.empty((base_steps + 1, 3))
    grown = obstacles.copy()
    miss = distance3(tree_ee[node], target)
    for _ in range(_RNS_CONNECT_STEPS):
        if counters[N_NODES] + 1 >= tree_ee.shape[0]:
            return -1, miss  # the tree's arrays are full (one slot kept for the plain connection)
        q0 = tree_q[node]
        pose0 = tree_base[node]
        to_base_into(pose0, target, aim)
        joint_positions_into(dh, ee, q0, pts)
        d = 0.0
        for a in range(3):
            aim[a] -= pts[n, a]
            d += aim[a] * aim[a]
        d = np.sqrt(d)
        if d > step:
            for a in range(3):
                aim[a] *= step / d
        for _ in range(_RNS_TRIES):  # a shorter step where a long one leaves the limits
            reaction_null_space_step_into(dh, ee, mass, q0, aim, rns_rounds, q1)
            fits = _rns_step_fits(q0, q1, lo, hi)
            if fits:
                break
            for a in range(3):
                aim[a] *= 0.5
        if not fits:
            return -1, miss
        base_edge_into(dh, ee, mass, q0, q1, pose0, base_steps, quats, pos, pose1)
        obstacles_in_base_into(obstacles, quats, pos, grown)
        status, _, _, steps = edge_check(dh, ee, radii, grown, W, q0, q1, margin, edge_max_steps)
        counters[EDGE_STEPS] += steps
        if status != 0:
            return -1, miss
        joint_positions_into(dh, ee, q1, pts)
        place_points_into(pose1, pts[n : n + 1], p_I)
        new_miss = distance3(p_I[0], target)
        if not new_miss < miss:
            return -1, miss
        node = _add_node(tree_ee, tree_q, tree_base, tree_parent, index, counters, p_I[0], q1, pose1, node)
        miss = new_miss
        if miss <= tol:
            return node, miss
    return -1, miss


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
    floating: bool,
    mass: MassArrays,
    base_steps: int,
    rns_rounds: int,
    rng: np.random.Generator,
    tree_ee: FloatArray,
    tree_q: FloatArray,
    tree_base: FloatArray,
    tree_parent: np.ndarray,
    index: NearestIndex,
    counters: np.ndarray,
    best: FloatArray,
    stop_at: int,
) -> bool:
    """Run RRT iterations until `stop_at` iterations in total or the target is reached (returns True).

    State lives in the caller's arrays: the tree (`tree_ee` (K, 3) [m] in Σ_I, `tree_q` (K, N) [rad],
    `tree_base` (K, 7) base poses, `tree_parent` (K,)), the nearest-node `index`, `counters` (see the slot
    names) and `best[0]`, the smallest node-to-target distance so far [m]. `connect_radius` <= 0 turns
    goal connection off. With `floating`, the base moves with the arm (`mass`, integrated with
    `base_steps` RK4 steps per edge) and `rns_rounds` > 0 applies the reaction null space to each step.
    """
    n = dh.shape[0]
    p_rand = np.empty(3)
    p_req = np.empty(3)
    p_aim = np.empty(3)
    p_rns = np.empty(3)
    q_new = np.empty(n)
    pts = np.empty((n + 1, 3))
    pf = np.empty((n + 1, 3))
    frame = np.empty((5, 3))
    q_goal = np.empty(n)
    dls_errors = np.empty(_CONNECT_ITERS)
    p_new = np.empty((1, 3))
    pose_new = np.empty(7)
    pose_goal = np.empty(7)
    quats = np.empty((base_steps + 1, 4))
    pos = np.empty((base_steps + 1, 3))
    edge_obstacles = obstacles.copy()
    end_clearance = np.full(n, np.inf)
    end_nearest = np.empty(n, dtype=np.int64)
    while counters[ITERATIONS] < stop_at:
        if counters[N_NODES] + 2 > tree_ee.shape[0]:
            return False  # full (possible only with reaction-null-space connections); plan_rrt stops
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
        # Improved Step 3: FABRIK from the nearest node's configuration (Eq. 19-30), towards p_req
        # expressed in the base frame of the nearest node's base pose.
        q_near = tree_q[near]
        pose_near = tree_base[near]
        if floating:
            to_base_into(pose_near, p_req, p_aim)
        else:
            p_aim[:] = p_req
        use_fabrik = True
        if rns_rounds > 0:
            # Reaction null space (ours): a generalized-Jacobian step towards p_req that keeps the
            # spacecraft's attitude; FABRIK (which knows nothing of the base) when that step would
            # leave the joint limits or is too long to stay linear, even halved.
            joint_positions_into(dh, ee, q_near, pts)
            for k in range(3):
                p_rns[k] = p_aim[k] - pts[n, k]
            for _ in range(_RNS_TRIES):  # a shorter step where a long one leaves the limits
                reaction_null_space_step_into(dh, ee, mass, q_near, p_rns, rns_rounds, q_new)
                use_fabrik = not _rns_step_fits(q_near, q_new, lo, hi)
                if not use_fabrik:
                    break
                for k in range(3):
                    p_rns[k] *= 0.5
            if use_fabrik:
                counters[RNS_FALLBACK] += 1
            else:
                joint_positions_into(dh, ee, q_new, pts)
        if use_fabrik:
            for k in range(n):
                q_new[k] = q_near[k]
            for _ in range(ik_operations):
                fabrik_paper_operation_into(dh, ee, lengths, lo, hi, q_new, p_aim, pts, pf, frame, q_new)
        # pts now holds FK(q_new) in the base frame: pts[n] placed by the base pose is p_new (Eq. 30).
        within = True
        for k in range(n):
            if q_new[k] < lo[k] or q_new[k] > hi[k]:
                within = False
        if not within:  # Eq. 17
            counters[REJ_LIMITS] += 1
            continue
        if floating:  # Eq. 13-14: the base pose along the edge, and the obstacles as the base sees them
            base_edge_into(dh, ee, mass, q_near, q_new, pose_near, base_steps, quats, pos, pose_new)
            obstacles_in_base_into(obstacles, quats, pos, edge_obstacles)
            place_points_into(pose_new, pts[n : n + 1], p_new)
        else:
            pose_new[:] = pose_near
            p_new[0, :] = pts[n]
        if distance3(p_new[0], tree_ee[near]) < _MIN_PROGRESS:
            counters[REJ_STALL] += 1
            continue
        # Steps 4-5: the continuous motion from q_near to q_new must be collision-free (Eq. 16). Most
        # rejected extensions end in collision, and the certified check would creep up to the contact
        # in ~20 steps: the end configuration (pts, in the frame of edge_obstacles) is tested first.
        link_clearances_into(pts, radii, edge_obstacles, end_clearance, end_nearest)
        if np.min(end_clearance) <= margin:
            counters[REJ_COLLISION] += 1
            continue
        status, _, _, steps = edge_check(
            dh, ee, radii, edge_obstacles, W, q_near, q_new, margin, edge_max_steps
        )
        counters[EDGE_STEPS] += steps
        if status != 0:
            counters[REJ_COLLISION] += 1
            continue
        # Step 6: add the node.
        i = _add_node(tree_ee, tree_q, tree_base, tree_parent, index, counters, p_new[0], q_new, pose_new,
                      near)  # fmt: skip
        # Step 7: stopping criterion.
        d_goal = distance3(p_new[0], target)
        if d_goal < best[0]:
            best[0] = d_goal
            counters[BEST_NODE] = i
        if d_goal <= tol:
            counters[GOAL_NODE] = i
            return True
        if d_goal <= connect_radius:
            # Goal connection: a converging solve from the new node to the target itself.
            counters[CONNECTS] += 1
            if rns_rounds > 0:
                g, err = _rns_connect(dh, ee, lo, hi, radii, obstacles, W, target, tol, 0.5 * step, margin,
                                      edge_max_steps, mass, base_steps, rns_rounds, tree_ee, tree_q,
                                      tree_base, tree_parent, index, counters, i)  # fmt: skip
                if err < best[0]:
                    best[0] = err
                    counters[BEST_NODE] = counters[N_NODES] - 1
                if g >= 0:
                    counters[GOAL_NODE] = g
                    return True
                counters[RNS_FALLBACK] += 1  # then the plain connection below, the base free to turn
            if floating:
                err = _goal_edge_floating(dh, ee, lo, hi, mass, base_steps, q_new, pose_new, target, q_goal,
                                          pose_goal, pts, quats, pos, dls_errors)  # fmt: skip
                if err <= tol:
                    obstacles_in_base_into(obstacles, quats, pos, edge_obstacles)
            else:
                for k in range(n):
                    q_goal[k] = q_new[k]
                _, err = dls_solve_into(
                    dh, ee, lo, hi, q_goal, target, _CONNECT_ITERS, _CONNECT_AIM, DEFAULT_DAMPING,
                    DEFAULT_MAX_ERROR_STEP, dls_errors,
                )  # fmt: skip
                pose_goal[:] = pose_new
            if err <= tol:
                status, _, _, steps = edge_check(
                    dh, ee, radii, edge_obstacles, W, q_new, q_goal, margin, edge_max_steps
                )
                counters[EDGE_STEPS] += steps
                if status == 0:
                    joint_positions_into(dh, ee, q_goal, pts)
                    place_points_into(pose_goal, pts[n : n + 1], p_new)
                    g = _add_node(tree_ee, tree_q, tree_base, tree_parent, index, counters, p_new[0], q_goal,
                                  pose_goal, i)  # fmt: skip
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


def chain_to_root(parent: np.ndarray, node: int) -> list[int]:
    """Node indices from `node` up its tree to the root (parent -1), `node` first."""
    out = []
    while node >= 0:
        out.append(node)
        node = int(parent[node])
    return out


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
    # One node per iteration plus a connected goal node; reaction-null-space connections add chains of
    # nodes, so they get room for more (and the loop stops if the tree fills up).
    capacity = options.max_iterations * (4 if options.reaction_null_space else 1) + 2
    tree_ee = np.zeros((capacity, 3))
    tree_q = np.zeros((capacity, n))
    tree_base = np.tile(IDENTITY_POSE, (capacity, 1))
    tree_parent = np.full(capacity, -1, dtype=np.int64)
    start_points = joint_positions(dh, ee, problem.q_start)
    reach = float(np.sum(lengths))
    floating = problem.mass is not None
    if options.reaction_null_space and not floating:
        raise ValueError("the reaction null space needs a free-floating base (Problem.mass)")
    mass = mass_arrays(problem.mass, n)
    # A drifting base can carry the end-effector slightly beyond the reach sphere: points outside the
    # root cube stay exact (see nearest.py), so the cube is only a hint.
    index = new_index(start_points[0], reach * (1.0 + 1e-9) + 1e-9, capacity)
    tree_ee[0] = start_points[-1]
    tree_q[0] = problem.q_start
    index_insert(index, tree_ee, 0)
    counters = np.zeros(10, dtype=np.int64)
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
            options.clearance_margin, options.edge_max_steps, connect_radius, floating, mass,
            options.base_steps, RNS_ROUNDS if options.reaction_null_space else 0, rng, tree_ee, tree_q,
            tree_base, tree_parent, index, counters, best, stop_at,
        )  # fmt: skip
        if progress is not None:
            progress(int(counters[ITERATIONS]), int(counters[N_NODES]), float(best[0]))
        if not reached and counters[N_NODES] + 2 > capacity:
            break  # the tree is full: reported as the iteration limit
        if options.time_limit is not None and time.perf_counter() - t0 > options.time_limit and not reached:
            status = Status.TIME_LIMIT
            break
    planning_s = time.perf_counter() - t0
    k = int(counters[N_NODES])
    path = np.empty(0, dtype=np.int64)
    if reached:
        status = Status.EXACT_SOLUTION
        path = np.array(chain_to_root(tree_parent, int(counters[GOAL_NODE]))[::-1], dtype=np.int64)
    rejected = {name: int(counters[slot]) for slot, name in _REJECTION_NAMES.items()}
    return PlanResult(
        status=status,
        iterations=int(counters[ITERATIONS]),
        tree_ee=tree_ee[:k].copy(),
        tree_q=tree_q[:k].copy(),
        tree_base=tree_base[:k].copy(),
        tree_parent=tree_parent[:k].copy(),
        path=path,
        best_distance=float(best[0]),
        rejected=rejected,
        edge_check_steps=int(counters[EDGE_STEPS]),
        goal_connection_attempts=int(counters[CONNECTS]),
        planning_s=planning_s,
        rns_fallbacks=int(counters[RNS_FALLBACK]),
    )
