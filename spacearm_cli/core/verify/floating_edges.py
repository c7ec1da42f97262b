"""Certificates of a free-floating arm's edges, in numpy: the base re-integrated with the verifier's own
momentum model (`momentum`), the arm and the body placed by it at every evaluated parameter, and every
clearance, the attitude limit and the body's clearance certified with proven speed bounds that include
the base's motion. The reference of `compiled.certify_floating_edges`."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.types import Problem
from spacearm_cli.core.verify.bisection import BOUND_GAP, EDGE_GRID, certify_columns_np
from spacearm_cli.core.verify.body import IDENTITY_POSE, body_extremes_np, body_obstacle_clearances_np
from spacearm_cli.core.verify.clearances import _mounted, _shapes_clearance_np, pair_clearances_np
from spacearm_cli.core.verify.fixed_edges import link_speed_bounds_np
from spacearm_cli.core.verify.kinematics import frames_np, link_reaches_np, place_np, segments_of_frames_np
from spacearm_cli.core.verify.momentum import (
    SpeedConstants,
    base_speeds_np,
    base_twists_np,
    body_speed_bounds_np,
    capsule_speed_constants_np,
    integrate_edge_np,
    rk4_step_np,
)


def certify_floating_edge_np(
    problem: Problem,
    q0: FloatArray,
    q1: FloatArray,
    quat0: FloatArray,
    r0: FloatArray,
    steps: int = 32,
    gap: float = BOUND_GAP,
    cap: float = np.inf,
) -> tuple[bool, FloatArray, tuple[FloatArray, FloatArray, FloatArray]]:
    """Certify an edge of a free-floating arm: obstacles fixed in Σ_I, the body and the links in the base
    frame; the base re-integrated here ([Free-floating base](docs/free-floating.md#verification)).

    The base pose is integrated with RK4 (`steps` steps, the verifier's FK and momentum, Eq. 6-7), and
    every parameter s the bisection evaluates gets its pose from that integration too: one RK4 step of the
    exact length from the grid node below s, with the base twist evaluated at s and half-way (not an
    interpolation between nodes, whose error of order h² times the pose's second derivative exceeds the
    clearance margin when the base turns fast). Each capsule's clearance to the obstacles, each capsule's
    to the body, each checked pair's and each body shape's to the obstacles are columns of their own
    (`floating_columns_np`), with proven speeds: in Σ_I, against the obstacles, a point of capsule c moves
    at most ``|ω| D_c + Σ m_k C_k / M + u_c`` per unit s (`momentum.capsule_speed_bounds_np`); relative to
    the body at most u_c; a pair's distance, the same in the base frame as in link i's, changes as a
    fixed-base arm's does, at most w_cd (`fixed_edges.link_speed_bounds_np`); a body shape, fixed in the
    base frame, moves in Σ_I at most ``|ω| D_b + Σ m_k C_k / M`` (`momentum.body_speed_bounds_np`). So a
    capsule far from everything, or a pair that barely moves, is settled at once (one speed for all, the
    fastest's, refined every column as if it were the fastest). What is certified is the motion as
    integrated; the exact motion differs from it by the integration's error, which `verify_path` measures
    against the planner's coarser one. Returns (free, lower bounds [m] of the clearance to everything,
    within `gap` of the least evaluated or of `cap` (`bisection.certify_columns_np`), of the links' to each
    other and of the body's to the obstacles, all deciding; the base's integration (quats (steps+1, 4),
    r_b (steps+1, 3), node twists (steps+1, 6)), its end pose the last node's).
    """
    chain = problem.chain
    assert problem.mass is not None
    mass = problem.mass
    dq = q1 - q0
    quats, pos, twist = integrate_edge_np(chain, mass, q0, q1, quat0, r0, steps, frames_np)
    k = speed_constants_np(problem)
    omega, drift, relative = base_speeds_np(k, dq)
    inertial = omega * k.D + drift + relative
    _, w = link_speed_bounds_np(chain, dq, problem.pairs)
    speeds = np.concatenate([inertial, relative, w, body_speed_bounds_np(k, dq)])

    def clear(s: FloatArray) -> FloatArray:
        return floating_columns_np(problem, q0, q1, quats, pos, twist, s)

    free, bounds = certify_columns_np(clear, speeds, EDGE_GRID, gap=gap, decide=speeds.shape[0], cap=cap)
    c2, m = 2 * inertial.shape[0], problem.pairs.shape[0]
    parts = np.array(
        [bounds.min(), bounds[c2 : c2 + m].min(initial=np.inf), bounds[c2 + m :].min(initial=np.inf)]
    )
    return free, parts, (quats, pos, twist)


def rotation_angles_np(quats: FloatArray) -> FloatArray:
    """The rotation angle [rad] of attitude quaternions (K, 4) from the identity, in [0, π]."""
    return np.asarray(2.0 * np.arctan2(np.linalg.norm(quats[:, 1:], axis=1), np.abs(quats[:, 0])))


def certify_attitude_np(
    problem: Problem,
    q0: FloatArray,
    q1: FloatArray,
    grid: tuple[FloatArray, FloatArray, FloatArray],
    limit: float,
) -> bool:
    """The base's rotation angle from its start attitude stays below `limit` [rad] along the edge q0 -> q1,
    its base integrated on `grid` (`certify_floating_edge_np`'s): the column ``limit − θ(s)``, θ evaluated
    at every parameter as the clearances are (`floating_poses_np`), certified with the proven spin bound
    (the angle to a fixed attitude changes no faster than the base turns: `momentum.base_speeds_np`)."""
    omega, _, _ = base_speeds_np(speed_constants_np(problem), q1 - q0)

    def margin(s: FloatArray) -> FloatArray:
        qt, _, _ = floating_poses_np(problem, q0, q1, *grid, s)
        return (limit - rotation_angles_np(qt))[:, None]

    free, _ = certify_columns_np(margin, omega, EDGE_GRID, gap=np.inf)
    return free


def certify_body_np(
    problem: Problem, q0: FloatArray, q1: FloatArray, start: FloatArray, steps: int
) -> tuple[bool, float]:
    """The body's least clearance to the obstacles along the free-floating edge q0 -> q1 from the base
    pose `start` (7,), tightened on its own (`certify_floating_edge_np` tightens every column towards the
    least of all, so a body farther off than the arm keeps a loose bound there): the base integrated with
    `steps` RK4 steps, each body shape a column with its proven speed (`momentum.body_speed_bounds_np`),
    certified to within `BOUND_GAP` (or `BOUND_FRACTION`) of the least evaluated. Returns (certified, the
    lower bound [m])."""
    assert problem.mass is not None
    quats, pos, twist = integrate_edge_np(
        problem.chain, problem.mass, q0, q1, start[:4], start[4:], steps, frames_np
    )
    speeds = body_speed_bounds_np(speed_constants_np(problem), q1 - q0)

    def clear(s: FloatArray) -> FloatArray:
        qt, rb, _ = floating_poses_np(problem, q0, q1, quats, pos, twist, s)
        return body_obstacle_clearances_np(problem, qt, rb)

    free, bounds = certify_columns_np(clear, speeds, EDGE_GRID, decide=speeds.shape[0])
    return free, float(bounds.min())


def speed_constants_np(problem: Problem) -> SpeedConstants:
    """The speed bounds' constants of a free-floating problem (`momentum.capsule_speed_constants_np`),
    with its body's."""
    assert problem.mass is not None
    chain = problem.chain
    return capsule_speed_constants_np(
        chain, link_reaches_np(chain), problem.mass, body_extremes_np(problem.body)
    )


def floating_columns_np(
    problem: Problem,
    q0: FloatArray,
    q1: FloatArray,
    quats: FloatArray,
    pos: FloatArray,
    twist: FloatArray,
    s: FloatArray,
) -> FloatArray:
    """(K, 2C + P + B) [m] at parameters s (K,) of a free-floating edge (`floating_poses_np`): each
    capsule's least clearance to the obstacles (placed in Σ_I), each capsule's to the body (+inf for none
    and for the mounted links'), each checked pair's (base frame), each body shape's to the obstacles
    (the body placed in Σ_I)."""
    qt, rb, P_b = floating_poses_np(problem, q0, q1, quats, pos, twist, s)
    P_I = place_np(P_b, qt, rb)
    radii = problem.chain.link_radii
    obstacles = _shapes_clearance_np(P_I[:, :, 0], P_I[:, :, 1], radii, problem.obstacles)
    body = np.full(obstacles.shape, np.inf)
    if len(problem.body):
        body = _shapes_clearance_np(P_b[:, :, 0], P_b[:, :, 1], radii, problem.body)
        body[:, _mounted(problem)] = np.inf
    spacecraft = body_obstacle_clearances_np(problem, qt, rb)
    return np.concatenate([obstacles, body, pair_clearances_np(problem, P_b), spacecraft], axis=1)


def floating_poses_np(
    problem: Problem,
    q0: FloatArray,
    q1: FloatArray,
    quats: FloatArray,
    pos: FloatArray,
    twist: FloatArray,
    s: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Base poses and base-frame link segments at parameters s (K,) of the edge q0 -> q1, from its RK4
    grid (`integrate_edge_np`'s quats, r_b and node twists at s = k/steps): one RK4 step from the node
    below each s, of the remaining length. Returns quats (K, 4), r_b (K, 3), segments (K, N, 2, 3) [m]."""
    chain, mass = problem.chain, problem.mass
    assert mass is not None
    steps = quats.shape[0] - 1
    s = np.asarray(s, dtype=np.float64)
    k = np.clip(np.floor(s * steps).astype(np.int64), 0, steps - 1)
    h = s - k / steps
    dq = q1 - q0
    F_s = frames_np(chain, q0 + s[:, None] * dq)
    F_m = frames_np(chain, q0 + (k / steps + h / 2)[:, None] * dq)
    t_m = base_twists_np(mass, F_m, dq)
    t_s = base_twists_np(mass, F_s, dq)
    qt, rb = rk4_step_np(quats[k], pos[k], twist[k], t_m, t_s, h)
    return qt, rb, segments_of_frames_np(chain, F_s)


class FloatingEdges(NamedTuple):
    """`certify_floating_edges_np`'s result, per edge of a path (E edges).

    Attributes:
        free: (E,) bool, every clearance certified positive.
        parts: (E, 3) certified lower bounds [m] of the clearance to everything, of the links' to each
            other and of the body's to the obstacles (+inf where there is nothing).
        coarse, fine: (E, 7) the end poses of the planner's integration and of the finer one.
        angles: (E,) the base's largest rotation angle from its start attitude at the finer integration's
            nodes [rad].
        attitude_ok: (E,) bool, the rotation angle certified below the problem's limit (True without one).
    """

    free: NDArray[np.bool_]
    parts: FloatArray
    coarse: FloatArray
    fine: FloatArray
    angles: FloatArray
    attitude_ok: NDArray[np.bool_]


def certify_floating_edges_np(
    problem: Problem, Q: FloatArray, base_steps: int, refined: int, cap: float
) -> FloatingEdges:
    """Each edge of a free-floating path Q (P, N) from the identity pose: the base integrated with
    `base_steps` RK4 steps an edge (the planner's; `integrate_edge_np`) and, on its own, with `refined`
    steps, which `certify_floating_edge_np` certifies (towards `cap`) and `certify_attitude_np` holds to
    the problem's attitude limit."""
    assert problem.mass is not None
    edges = max(Q.shape[0] - 1, 0)
    free, parts = np.zeros(edges, dtype=np.bool_), np.empty((edges, 3))
    coarse, fine = np.empty((edges, 7)), np.empty((edges, 7))
    angles, attitude_ok = np.empty(edges), np.ones(edges, dtype=np.bool_)
    limit = problem.max_attitude_change
    c = f = IDENTITY_POSE
    for k in range(edges):
        quats, pos, _ = integrate_edge_np(
            problem.chain, problem.mass, Q[k], Q[k + 1], c[:4], c[4:], base_steps, frames_np
        )
        c = coarse[k] = np.concatenate([quats[-1], pos[-1]])
        free[k], parts[k], grid = certify_floating_edge_np(
            problem, Q[k], Q[k + 1], f[:4], f[4:], refined, cap=cap
        )
        f = fine[k] = np.concatenate([grid[0][-1], grid[1][-1]])
        angles[k] = rotation_angles_np(grid[0]).max()
        if limit is not None:
            attitude_ok[k] = certify_attitude_np(problem, Q[k], Q[k + 1], grid, limit)
    return FloatingEdges(free, parts, coarse, fine, angles, attitude_ok)
