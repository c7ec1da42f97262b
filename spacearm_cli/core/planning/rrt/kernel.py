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
several centimetres from a target (8-20 cm for the tree's nodes on the paper scenario; docs/paper.md), so
nodes pile up there and a tolerance of 2 cm is met only by chance (2 of 50 seeds for Case 2). With
goal connection, every new node within `connect_radius` of the target also tries a converging solve
to the target itself (damped least squares from the node's configuration) and, if that solve meets
the tolerance within the limits and its straight joint-space edge is certified free, adds it as the
goal node. With it off, the loop is the paper's algorithm exactly.

With a free-floating base (a `BaseArrays`; None for a fixed one) every edge integrates the base pose and
the checks see the obstacles from the moving base; the helpers for that and for the reaction null space
are in `floating`. The loop runs compiled, in chunks of iterations so that the caller can report
progress and enforce a wall-clock limit between chunks (`termination.Termination`); chunking does not
change the result. The random
numbers come from the caller's `numpy.random.Generator`, used inside the compiled loop (numba shares its
state).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.collision import touches
from spacearm_cli.core.edges import EdgeStats, counted_edge_check, counted_edge_check_to_known
from spacearm_cli.core.floating.momentum import base_edge_into, edge_motion
from spacearm_cli.core.floating.pose import (
    edge_scene_of,
    place_points_into,
    scene_at_pose_into,
    scene_in_base_into,
    to_base_into,
)
from spacearm_cli.core.floating.rns import reaction_null_space_step_into
from spacearm_cli.core.floating.spacecraft import (
    attitude_within,
    body_clear,
    integrated_closely,
    spacecraft_clear,
)
from spacearm_cli.core.ik.dls import DEFAULT_DAMPING, DEFAULT_MAX_ERROR_STEP, dls_solve_into
from spacearm_cli.core.ik.fabrik import fabrik_eps2, fabrik_iteration_into, new_work
from spacearm_cli.core.ik.fabrik_paper import fabrik_paper_operation_into
from spacearm_cli.core.ik.pose import CONNECT_ANGLE_AIM, dls_pose_solve_into
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import distance3, joint_positions_into, link_segments_into
from spacearm_cli.core.nearest import index_nearest
from spacearm_cli.core.planning.floating_goal import (
    CONNECT_AIM,
    CONNECT_ITERS,
    goal_edge_floating,
    goal_pose_edge_floating,
)
from spacearm_cli.core.planning.rrt.details import RRTDetails
from spacearm_cli.core.planning.rrt.floating import RNS_ROUNDS, RNS_TRIES, rns_connect, rns_step_fits
from spacearm_cli.core.planning.rrt.options import SPEC, RRTOptions
from spacearm_cli.core.planning.rrt.tree import (
    BEST_NODE,
    CONNECTS,
    GOAL_NODE,
    ITERATIONS,
    N_NODES,
    REJ_ATTITUDE,
    REJ_COLLISION,
    REJ_LIMITS,
    REJ_STALL,
    REJECTION_NAMES,
    RNS_FALLBACK,
    RRTTree,
    add_node,
    grown_tree,
    new_tree,
)
from spacearm_cli.core.planning.termination import Termination
from spacearm_cli.core.planning.tree import ProgressFn, chain_to_root
from spacearm_cli.core.records import ArmArrays, BaseArrays, GoalArrays, SceneArrays
from spacearm_cli.core.types import PlanResult, Problem

# A new node closer than this to its parent [m] is a stalled IK step, not an extension.
_MIN_PROGRESS = 1e-9
# Iterations per compiled chunk between progress reports / time-limit checks.
CHUNK = 2048
INITIAL_ROWS = 4 * CHUNK + 2  # tree rows allocated up front; the tree doubles from there as it grows


class RRTParams(NamedTuple):
    """The RRT's settings as its compiled loop takes them (see `RRTOptions`).

    Attributes:
        step: u [m]; goal_bias: p_goal; box_lo, box_hi: (3,) the sampling box [m];
        ik_operations: FABRIK operations per node; ours_fabrik: iterations of our FABRIK instead of the
        paper's operations (`ik.fabrik`); goal_connect: try goal connections from nodes within
        connect_radius [m] of the target; reaction_null_space: extend by reaction-null-space steps.
    """

    step: float
    goal_bias: float
    box_lo: FloatArray
    box_hi: FloatArray
    ik_operations: int
    ours_fabrik: bool
    goal_connect: bool
    connect_radius: float
    reaction_null_space: bool


@njit(cache=True)
def _rrt_chunk(
    arm: ArmArrays,
    scene: SceneArrays,
    goal: GoalArrays,
    base: BaseArrays | None,
    params: RRTParams,
    rng: np.random.Generator,
    tree: RRTTree,
    stop_at: int,
) -> bool:
    """Run RRT iterations until `stop_at` iterations in total or the target is reached (returns True).

    State lives in the caller's `tree` (nodes, the nearest-node index, the counters and the best
    distance). With a `base` (None: fixed) the base moves with the arm, integrated along every edge; with
    `params.reaction_null_space` each step first tries to keep the base's attitude.
    """
    lo, hi = arm.lo, arm.hi
    target, tol = goal.target, goal.tolerance
    tree_ee, tree_q, tree_base, counters, best = tree.ee, tree.q, tree.base, tree.counters, tree.best
    # `base` is None for a fixed base: numba then compiles this kernel without its free-floating
    # branches (each `if base is not None` is decided at compile time), so a fixed-base plan does not
    # wait for them.
    n = lo.shape[0]
    p_rand = np.empty(3)
    p_req = np.empty(3)
    p_aim = np.empty(3)
    p_rns = np.empty(3)
    q_new = np.empty(n)
    pts = np.empty((n + 1, 3))
    segments = np.empty((arm.radii.shape[0], 2, 3))
    pf = np.empty((n + 1, 3))
    frame = np.empty((5, 3))
    q_goal = np.empty(n)
    dls_errors = np.empty(CONNECT_ITERS)
    p_new = np.empty((1, 3))
    pose_new = np.empty(7)
    pose_goal = np.empty(7)
    if base is not None:
        motion = edge_motion(base.rk4_steps)  # the base along the edge being checked
    edge_scene = edge_scene_of(scene)
    near_scene = edge_scene_of(scene)  # floating: the obstacles as the nearest node's base sees them
    body_scene = edge_scene_of(scene)  # floating: the body's check between RK4 nodes (scratch)
    work = new_work(arm)  # our FABRIK's scratch (params.ours_fabrik)
    joint_positions_into(arm, tree_q[0], work.pts)
    eps2 = fabrik_eps2(arm, work.pts)
    end_clearance = np.full(arm.radii.shape[0], np.inf)
    end_nearest = np.empty(arm.radii.shape[0], dtype=np.int64)
    end_pairs = np.empty(scene.self_pairs.shape[0])
    while counters[ITERATIONS] < stop_at:
        if counters[N_NODES] + 2 > tree_ee.shape[0]:
            return False  # full (possible only with reaction-null-space connections); plan_rrt stops
        counters[ITERATIONS] += 1
        # Improved Step 2: artificial guidance with probability p_goal.
        if rng.random() < params.goal_bias:
            p_rand[:] = target
        else:
            for k in range(3):
                p_rand[k] = params.box_lo[k] + rng.random() * (params.box_hi[k] - params.box_lo[k])
        near, dist = index_nearest(tree.octree, tree_ee, p_rand)
        if dist <= 0.0:
            counters[REJ_STALL] += 1
            continue
        frac = min(1.0, params.step / dist)
        for k in range(3):
            p_req[k] = tree_ee[near, k] + frac * (p_rand[k] - tree_ee[near, k])
        # Improved Step 3: FABRIK from the nearest node's configuration (Eq. 19-30), towards p_req
        # expressed in the base frame of the nearest node's base pose.
        q_near = tree_q[near]
        pose_near = tree_base[near]
        if base is not None:
            to_base_into(pose_near, p_req, p_aim)
        else:
            p_aim[:] = p_req
        use_fabrik = True
        if base is not None and params.reaction_null_space:
            # Reaction null space (ours): a generalized-Jacobian step towards p_req that keeps the
            # spacecraft's attitude; FABRIK (which knows nothing of the base) when that step would
            # leave the joint limits or is too long to stay linear, even halved.
            joint_positions_into(arm, q_near, pts)
            for k in range(3):
                p_rns[k] = p_aim[k] - pts[n, k]
            for _ in range(RNS_TRIES):  # a shorter step where a long one leaves the limits
                reaction_null_space_step_into(arm, base, q_near, p_rns, RNS_ROUNDS, q_new)
                use_fabrik = not rns_step_fits(q_near, q_new, lo, hi)
                if not use_fabrik:
                    break
                for k in range(3):
                    p_rns[k] *= 0.5
            if use_fabrik:
                counters[RNS_FALLBACK] += 1
            else:
                joint_positions_into(arm, q_new, pts)
        if use_fabrik:
            for k in range(n):
                q_new[k] = q_near[k]
            if params.ours_fabrik:
                joint_positions_into(arm, q_new, work.pts)
                for _ in range(params.ik_operations):
                    fabrik_iteration_into(arm, q_new, p_aim, eps2, work)
                pts[:, :] = work.pts
            else:
                for _ in range(params.ik_operations):
                    fabrik_paper_operation_into(arm, q_new, p_aim, pts, pf, frame, q_new)
        # pts now holds FK(q_new) in the base frame: pts[n] placed by the base pose is p_new (Eq. 30).
        within = True
        for k in range(n):
            if q_new[k] < lo[k] or q_new[k] > hi[k]:
                within = False
        if not within:  # Eq. 17
            counters[REJ_LIMITS] += 1
            continue
        if base is not None:
            # The end configuration against the obstacles as the nearest node's base sees them, before
            # the base is integrated (most of a floating iteration's time): the edge's own check below
            # places them the same way and only grows them, so an end that touches here is rejected
            # there too, and the tree is the same without the integration.
            scene_at_pose_into(scene, pose_near, near_scene)
            link_segments_into(arm, q_new, segments)
            if touches(arm, near_scene, segments, end_clearance, end_nearest, end_pairs):
                counters[REJ_COLLISION] += 1
                continue
            # Eq. 13-14: the base pose along the edge, and the obstacles as the base sees them; the
            # spacecraft's own motion (its attitude, its body against the obstacles) must be allowed.
            base_edge_into(arm, base, q_near, q_new, pose_near, motion)
            if not integrated_closely(motion):
                counters[REJ_COLLISION] += 1
                continue
            if not attitude_within(base, motion):
                counters[REJ_ATTITUDE] += 1
                continue
            scene_in_base_into(scene, motion, base.com, edge_scene)
            if not body_clear(scene, edge_scene, base, motion, body_scene):
                counters[REJ_COLLISION] += 1
                continue
            pose_new[:] = motion.end
            place_points_into(pose_new, pts[n : n + 1], p_new)
        else:
            pose_new[:] = pose_near
            p_new[0, :] = pts[n]
        if distance3(p_new[0], tree_ee[near]) < _MIN_PROGRESS:
            counters[REJ_STALL] += 1
            continue
        # Steps 4-5: the continuous motion from q_near to q_new must be collision-free (Eq. 16). Most
        # rejected extensions end in collision, and the certified check would creep up to the contact
        # in ~20 steps: the end configuration (in the frame of edge_scene) is tested first.
        if base is None:  # (a floating iteration has them from its pre-check)
            link_segments_into(arm, q_new, segments)
        if touches(arm, edge_scene, segments, end_clearance, end_nearest, end_pairs):
            counters[REJ_COLLISION] += 1
            continue
        if not counted_edge_check_to_known(
            arm, edge_scene, q_near, q_new, end_clearance, end_pairs, tree.edge_stats
        ):
            counters[REJ_COLLISION] += 1
            continue
        # Step 6: add the node.
        i = add_node(tree, p_new[0], q_new, pose_new, near)
        # Step 7: stopping criterion.
        d_goal = distance3(p_new[0], target)
        if d_goal < best[0]:
            best[0] = d_goal
            counters[BEST_NODE] = i
        if d_goal <= tol and not goal.oriented:
            counters[GOAL_NODE] = i
            return True
        if params.goal_connect and d_goal <= params.connect_radius:
            # Goal connection: a converging solve from the new node to the target itself.
            counters[CONNECTS] += 1
            if base is not None and params.reaction_null_space and not goal.oriented:  # (position only)
                g, err = rns_connect(arm, scene, goal, base, 0.5 * params.step, tree, i)
                if err < best[0]:
                    best[0] = err
                    counters[BEST_NODE] = counters[N_NODES] - 1
                if g >= 0:
                    counters[GOAL_NODE] = g
                    return True
                counters[RNS_FALLBACK] += 1  # then the plain connection below, the base free to turn
            if base is not None and goal.oriented:
                err, angle = goal_pose_edge_floating(
                    arm, base, q_new, pose_new, q_new, goal, q_goal, pose_goal, motion, dls_errors
                )
                if angle > goal.angular_tolerance:
                    err = np.inf
            elif base is not None:
                err = goal_edge_floating(
                    arm, base, q_new, pose_new, q_new, target, q_goal, pose_goal, pts, motion, dls_errors
                )
            elif goal.oriented:  # a full pose: the 6-D solve, both tolerances
                for k in range(n):
                    q_goal[k] = q_new[k]
                _, err, angle = dls_pose_solve_into(
                    arm,
                    q_goal,
                    target,
                    goal.rotation,
                    CONNECT_ITERS,
                    CONNECT_AIM,
                    CONNECT_ANGLE_AIM,
                    goal.length,
                    dls_errors,
                )
                if angle > goal.angular_tolerance:
                    err = np.inf
                pose_goal[:] = pose_new
            else:
                for k in range(n):
                    q_goal[k] = q_new[k]
                _, err = dls_solve_into(
                    arm,
                    q_goal,
                    target,
                    CONNECT_ITERS,
                    CONNECT_AIM,
                    DEFAULT_DAMPING,
                    DEFAULT_MAX_ERROR_STEP,
                    dls_errors,
                )
                pose_goal[:] = pose_new
            # The obstacles along the connecting edge, and the spacecraft's motion.
            if base is not None and err <= tol:
                scene_in_base_into(scene, motion, base.com, edge_scene)
                if not spacecraft_clear(scene, edge_scene, base, motion, body_scene):
                    err = np.inf
            if err <= tol and counted_edge_check(arm, edge_scene, q_new, q_goal, tree.edge_stats):
                joint_positions_into(arm, q_goal, pts)
                place_points_into(pose_goal, pts[n : n + 1], p_new)
                g = add_node(tree, p_new[0], q_goal, pose_goal, i)
                best[0] = err
                counters[BEST_NODE] = g
                counters[GOAL_NODE] = g
                return True
    return False


def plan_rrt(
    problem: Problem, options: RRTOptions, rng: np.random.Generator, progress: ProgressFn | None = None
) -> PlanResult:
    """Grow the paper's RRT until a node is within tolerance of the target or a budget runs out.

    `progress(iterations, tree_nodes, best_distance_m)` is called between compiled chunks. Raises
    `UnsupportedProblemError` for options the problem does not allow (`PlannerSpec.validate`).
    """
    SPEC.validate(problem, options)
    chain = problem.chain
    arm = chain.arrays
    # One node per iteration plus a connected goal node; reaction-null-space connections add chains of
    # nodes, so they get room for more (and the loop stops if the tree fills up).
    # The rows are allocated as the tree grows (doubling between chunks), so that memory follows the
    # nodes actually added, not the budget: 10^9 iterations under a time limit cost nothing up front.
    per_iteration = 4 if options.reaction_null_space else 1
    capacity = options.max_iterations * per_iteration + 2
    start_points = chain.joint_positions(problem.q_start)
    # A drifting base can carry the end-effector slightly beyond the reach sphere: points outside the
    # root cube stay exact (see nearest.py), so the cube is only a hint.
    tree = new_tree(
        min(capacity, INITIAL_ROWS),
        problem.q_start,
        start_points[-1],
        start_points[0],
        chain.reach * (1.0 + 1e-9) + 1e-9,
    )
    tree.best[0] = float(np.linalg.norm(start_points[-1] - problem.target))
    box = options.sampling_box(problem)
    params = RRTParams(
        step=float(options.step),
        goal_bias=float(options.goal_bias),
        box_lo=np.array(box.min, dtype=np.float64),
        box_hi=np.array(box.max, dtype=np.float64),
        ik_operations=int(options.ik_operations),
        ours_fabrik=options.ik_solver == "fabrik",
        goal_connect=bool(options.goal_connect),
        connect_radius=options.goal_connect_radius,
        reaction_null_space=bool(options.reaction_null_space),
    )
    scene = problem.scene_arrays(options.clearance_margin, options.edge_max_steps)
    goal = problem.goal_arrays()
    base = problem.base_arrays() if problem.mass is not None else None
    counters = tree.counters
    run = Termination(options.max_iterations, options.time_limit, CHUNK, progress)
    reached = problem.meets_goal(problem.q_start)  # the base starts at the identity pose
    if reached:
        counters[GOAL_NODE] = 0
    while not reached and (stop_at := run.next_stop(int(counters[ITERATIONS]))) is not None:
        need = int(counters[N_NODES]) + (stop_at - int(counters[ITERATIONS])) * per_iteration + 2
        if need > tree.ee.shape[0] and tree.ee.shape[0] < capacity:
            tree = grown_tree(tree, min(capacity, max(2 * tree.ee.shape[0], need)))
        reached = _rrt_chunk(arm, scene, goal, base, params, rng, tree, stop_at)
        run.report(int(counters[ITERATIONS]), int(counters[N_NODES]), tree.best.item)
        # The tree is full: reported as the iteration limit.
        run.tree_full = not reached and counters[N_NODES] + 2 > capacity
    planning_s = run.elapsed()
    k = int(counters[N_NODES])
    path = np.empty(0, dtype=np.int64)
    if reached:
        path = np.array(chain_to_root(tree.parent, int(counters[GOAL_NODE]))[::-1], dtype=np.int64)
    rejected = {name: int(counters[slot]) for slot, name in REJECTION_NAMES.items()}
    return PlanResult(
        status=run.status(reached),
        iterations=int(counters[ITERATIONS]),
        tree_ee=tree.ee[:k].copy(),
        tree_q=tree.q[:k].copy(),
        tree_base=tree.base[:k].copy(),
        tree_parent=tree.parent[:k].copy(),
        path=path,
        best_distance=float(tree.best[0]),
        rejected=rejected,
        edge_check_steps=EdgeStats.of(tree.edge_stats).steps,
        goal_connection_attempts=int(counters[CONNECTS]),
        planning_s=planning_s,
        algorithm=SPEC.name,
        time_limit_fired=run.time_limit_fired,
        details=RRTDetails(int(counters[RNS_FALLBACK]) if options.reaction_null_space else None),
    )
