"""Goal configurations for the joint-space planners: collision-free IK solutions of the target.

The target is an end-effector position, so a 7-joint arm reaches it in a 4-D family of configurations;
a joint-space planner needs a few of them as goals. `goal_configurations` runs the converging FABRIK
(`ik.fabrik.fabrik_solve_into`) from a sequence of seeds, the first the start configuration itself (it
tends to give the solution nearest the start, hence short paths), the others uniform in the planners'
sampling box (`joint_space.sampling_box`). FABRIK brings the end-effector within `HANDOFF` (1 cm) of the
target, and damped least squares, which converges much faster near a solution, finishes to the aim:
FABRIK's convergence is linear, and slow on some targets, so the handoff saves most of the time
there (measured in docs/performance.md). Where FABRIK does not get within the handoff
in its budget (targets at the edge of the workspace), DLS continues from where it stopped.

The start-seeded solution is then moved along the solutions of the target to one locally nearest the
start (`ik.dls.dls_nearest_into`: DLS with the pull towards the start in the null space of the
Jacobian), kept if it passes the checks below, else the plain solution is tried. A joint-space path
cannot be shorter than the distance to its goal, and IK solutions land where their seeds lead: on the
ten-joint scene the nearest goal fell from 4.66 to 1.63 rad from the start (median of 20 seeds), on
Case 2 from 2.53 to 1.90 rad, and RRT*'s paths with them (ten joints 4.91 -> 1.63 rad after
shortcutting, below the paper RRT's 3.8). The other seeds keep the goals diverse, which RRT-Connect's
goal forest needs in clutter.

A solution is kept when, after moving each joint by the multiple of 2π that brings it nearest the start
within the sampling box (the same pose; shorter joint-space paths):

* its end-effector is within ``accept`` of the target (default: the problem's tolerance; the solvers aim
  at `aim` = 1e-5 m, far inside it, and nearly always get there);
* it is within the joint limits (the solvers clamp; the 2π shift stays in the box);
* its clearance exceeds `margin` (the planners' edge-check margin, so an edge into it can certify);
* it is more than `min_separation` [rad] (L2) from every configuration kept before.

For a full-pose target (`Problem.target_rotation`), each position solution is the start of a 6-D damped
least squares solve of the pose (`ik.pose`), which also aims at `ANGLE_AIM`; a solution is kept only
within the angular tolerance too, and the start-seeded one is not moved (the null-space walk would turn
the end-effector).

The result is sorted by joint-space distance from the start (nearest first; ties keep seed order). It
depends only on the problem and the generator's state: the same seed gives the same goals, bit for bit.
Seeds are drawn for every attempt, kept or not, so the generator advances by exactly
``(attempts − 1) · N`` draws unless `count` solutions are found earlier.
"""

from __future__ import annotations

from typing import NamedTuple, Protocol

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.collision import clearance
from spacearm_cli.core.errors import UnsupportedProblemError
from spacearm_cli.core.ik.dls import (
    DEFAULT_DAMPING,
    DEFAULT_MAX_ERROR_STEP,
    NullSpaceWalk,
    dls_nearest_into,
    dls_solve_into,
)
from spacearm_cli.core.ik.fabrik import fabrik_solve_into
from spacearm_cli.core.ik.pose import dls_pose_solve_into, pose_errors
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import distance3, joint_positions_into, link_segments
from spacearm_cli.core.planning.joint_space import sampling_box
from spacearm_cli.core.records import ArmArrays, GoalArrays, SceneArrays
from spacearm_cli.core.types import Problem

AIM = 1e-5  # [m] the IK solvers' tolerance
ANGLE_AIM = 1e-5  # [rad] the 6-D solve's angular tolerance, for a full-pose target
IK_ITERATIONS = 100  # FABRIK iterations per seed (to the handoff), then at most as many DLS iterations
MIN_SEPARATION = 0.1  # [rad] L2 distance between two kept goal configurations
TWO_PI = 2.0 * np.pi
HANDOFF = 1e-2  # [m] FABRIK stops this near the target and DLS finishes (see the module docstring)
# The start-seeded goal moved to the solution locally nearest the start (`ik.dls.dls_nearest_into`).
NEAREST_ITERATIONS = 300
NEAREST_DAMPING = 1e-3  # λ [m]: small, so that the secondary task stays (nearly) in J's null space
NEAREST_GAIN = 0.3  # fraction of (q_start − q) asked for per iteration
NEAREST_MAX_STEP = 0.2  # [rad] per iteration (L2)
NEAREST_STEP_TOL = 1e-6  # [rad] converged


@njit(cache=True)
def _shift_into_box(
    q: FloatArray, q_start: FloatArray, lo: FloatArray, hi: FloatArray, box_lo: FloatArray, box_hi: FloatArray
) -> bool:
    """The same pose: each joint of `q` shifted, in place, by the multiple of 2π that brings it nearest
    the start inside the box and the limits; False if some joint has no such angle."""
    for j in range(q.shape[0]):
        m0 = np.floor((q[j] - q_start[j]) / TWO_PI + 0.5)
        best = np.inf
        pick = np.nan
        for m in (m0 - 1.0, m0, m0 + 1.0):
            c = q[j] - TWO_PI * m
            if box_lo[j] <= c <= box_hi[j] and lo[j] <= c <= hi[j] and abs(c - q_start[j]) < best:
                best = abs(c - q_start[j])
                pick = c
        if np.isnan(pick):
            return False
        q[j] = pick
    return True


class GoalSearch(NamedTuple):
    """How `goal_configurations` searches (see its arguments): `wanted` goals from at most `attempts`
    seeds, IK to `aim` [m] with `iterations` per solver and the FABRIK-to-DLS `handoff` [m], goals kept
    within `accept` [m] of the target and `min_separation` [rad] apart, the first moved to the solution
    nearest the start when `nearest`."""

    wanted: int
    attempts: int
    aim: float
    accept: float
    min_separation: float
    iterations: int
    handoff: float
    nearest: bool


@njit(cache=True)
def _keeps(
    arm: ArmArrays,
    scene: SceneArrays,
    goal: GoalArrays,
    accept: float,
    min_separation: float,
    q: FloatArray,
    kept: FloatArray,
    k: int,
    pts: FloatArray,
) -> bool:
    """`q` reaches the target within `accept` (and a full pose's orientation within its angular
    tolerance), clears the obstacles by more than the scene's margin and is more than `min_separation`
    [rad] from each of ``kept[:k]``."""
    n = arm.lengths.shape[0]
    if goal.oriented:
        p_err, angle = pose_errors(arm, q, goal.target, goal.rotation)
        if p_err > accept or angle > goal.angular_tolerance:
            return False
    else:
        joint_positions_into(arm, q, pts)
        if distance3(pts[n], goal.target) > accept:
            return False
    c, _, _, _ = clearance(arm, scene, link_segments(arm, q))
    if not c > scene.margin:
        return False
    for i in range(k):
        acc = 0.0
        for j in range(n):
            acc += (kept[i, j] - q[j]) ** 2
        if not np.sqrt(acc) > min_separation:
            return False
    return True


@njit(cache=True)
def _goals_kernel(
    arm: ArmArrays,
    scene: SceneArrays,
    box_lo: FloatArray,
    box_hi: FloatArray,
    q_start: FloatArray,
    goal: GoalArrays,
    search: GoalSearch,
    rng: np.random.Generator,
    out: FloatArray,
) -> int:
    """Fill ``out[:k]`` (count, N) with goal configurations (see the module docstring); returns k."""
    target = goal.target
    lo, hi = arm.lo, arm.hi
    aim, accept, min_separation = search.aim, search.accept, search.min_separation
    iterations = search.iterations
    walk = NullSpaceWalk(NEAREST_DAMPING, NEAREST_GAIN, NEAREST_MAX_STEP, NEAREST_STEP_TOL)
    n = arm.lengths.shape[0]
    q = np.empty(n)
    q_plain = np.empty(n)
    errors = np.empty(max(iterations, 1))
    pts = np.empty((n + 1, 3))
    k = 0
    for attempt in range(search.attempts):
        if k >= search.wanted:
            break
        if attempt == 0:
            for j in range(n):
                q[j] = q_start[j]
        else:
            for j in range(n):
                q[j] = box_lo[j] + rng.random() * (box_hi[j] - box_lo[j])
        _, err = fabrik_solve_into(arm, q, target, iterations, max(aim, search.handoff), errors)
        if err > aim:
            _, err = dls_solve_into(
                arm, q, target, iterations, aim, DEFAULT_DAMPING, DEFAULT_MAX_ERROR_STEP, errors
            )
        if goal.oriented:  # a full pose: the position solution is the 6-D solve's start
            dls_pose_solve_into(
                arm, q, target, goal.rotation, iterations, aim, ANGLE_AIM, goal.length, errors
            )
        if not _shift_into_box(q, q_start, lo, hi, box_lo, box_hi):
            continue
        if attempt == 0 and search.nearest and not goal.oriented:
            # The start-seeded solution, moved along the solutions to the one locally nearest the start;
            # kept if it passes, else the plain solution is tried.
            q_plain[:] = q
            dls_nearest_into(arm, q, q_start, target, NEAREST_ITERATIONS, aim, walk)
            inside = True
            for j in range(n):
                inside = inside and box_lo[j] <= q[j] <= box_hi[j]
            if inside and _keeps(arm, scene, goal, accept, min_separation, q, out, k, pts):
                out[k, :] = q
                k += 1
                continue
            q[:] = q_plain
        if _keeps(arm, scene, goal, accept, min_separation, q, out, k, pts):
            out[k, :] = q
            k += 1
    return k


def goal_configurations(
    problem: Problem,
    rng: np.random.Generator,
    count: int = 4,
    attempts: int | None = None,
    margin: float = 1e-4,
    aim: float = AIM,
    accept: float | None = None,
    min_separation: float = MIN_SEPARATION,
    iterations: int = IK_ITERATIONS,
    nearest: bool = True,
) -> FloatArray:
    """Up to `count` distinct collision-free joint-space goals (K, N) [rad], K <= count, nearest the
    start first; K = 0 when none of `attempts` seeds (default ``16 · count``) gave one.

    Args:
        problem: fixed base (a free-floating base raises `UnsupportedProblemError`: the base pose at a
            goal configuration depends on the path that reaches it).
        rng: draws the random seeds.
        margin: a goal's clearance must exceed this [m] (the planners pass their `clearance_margin`).
        aim: IK tolerance [m]; accept: largest end-effector error kept [m] (default: the tolerance).
        min_separation: [rad] L2 distance between kept goals; iterations: IK budget per solver and seed.
        nearest: move the start-seeded solution to the one locally nearest the start (see the module).
    """
    if problem.mass is not None:
        raise UnsupportedProblemError(
            "goal_configurations",
            "goal configurations need a fixed base: with a free-floating base the "
            "spacecraft's pose at a configuration depends on the path that reaches it",
        )
    chain = problem.chain
    n = chain.n_joints
    if count <= 0:
        return np.empty((0, n))
    attempts = 16 * count if attempts is None else attempts
    box_lo, box_hi = sampling_box(problem)
    out = np.empty((count, n))
    search = GoalSearch(
        wanted=int(count),
        attempts=int(attempts),
        aim=float(aim),
        accept=float(problem.tolerance if accept is None else accept),
        min_separation=float(min_separation),
        iterations=int(iterations),
        handoff=float(HANDOFF),
        nearest=bool(nearest),
    )
    scene = problem.scene_arrays(margin, 1)
    goal = problem.goal_arrays()
    k = _goals_kernel(chain.arrays, scene, box_lo, box_hi, problem.q_start, goal, search, rng, out)
    goals = out[:k]
    order = np.argsort(np.linalg.norm(goals - problem.q_start, axis=1), kind="stable")
    return np.ascontiguousarray(goals[order])


class JointSpaceOptions(Protocol):
    """What `planner_goals` reads of a joint-space planner's options."""

    @property
    def goal_configurations(self) -> int: ...

    @property
    def clearance_margin(self) -> float: ...


def planner_goals(
    problem: Problem, options: JointSpaceOptions, rng: np.random.Generator, goals: FloatArray | None
) -> FloatArray:
    """A joint-space planner's goals (K, N) [rad]: `goals` if given, else `goal_configurations` with
    `options.goal_configurations` solutions and the planner's clearance margin, drawn from `rng`."""
    if goals is None:
        margin = options.clearance_margin
        goals = goal_configurations(problem, rng, options.goal_configurations, margin=margin)
    return np.ascontiguousarray(goals, dtype=np.float64).reshape(-1, problem.chain.n_joints)
