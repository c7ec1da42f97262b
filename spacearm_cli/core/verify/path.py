"""`verify_path`: the independent checks of a path before it is written (see the package docstring)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.types import Problem
from spacearm_cli.core.verify.geometry import (
    BOUND_GAP,
    IDENTITY_POSE,
    Evaluations,
    body_obstacle_clearances_np,
    body_obstacle_matrix_np,
    certify_body_np,
    floating_poses_np,
    frames_np,
    place_np,
    segments_of_frames_np,
    world_clearance_np,
)
from spacearm_cli.core.verify.momentum import integrate_edge_np, quat_matrices_np


def frame_angle_np(R_a: FloatArray, R_b: FloatArray) -> float:
    """The angle [rad] between two frames' rotations (3, 3): ``‖R_a − R_b‖_F = 2√2 sin(θ/2)``, exact and
    well conditioned at every angle."""
    return float(2.0 * np.arcsin(min(1.0, np.linalg.norm(R_a - R_b) / (2.0 * np.sqrt(2.0)))))


@dataclass(frozen=True, slots=True)
class Verification:
    """Outcome of `verify_path`: which checks failed (empty = passed) and the path's minimum clearance
    (to everything, a certified lower bound along the continuous motion [m])."""

    failures: list[str] = field(default_factory=list)
    min_clearance: float = np.inf
    checks: tuple[str, ...] = ()
    base_integration_error: float | None = None  # free-floating: planner's RK4 vs 4x finer, largest node
    min_self_clearance: float | None = None  # between the checked link pairs, a certified lower bound [m]
    closest_pair: tuple[int, int] | None = None  # the link pair (0-based) that comes closest
    # The spacecraft's body against the obstacles: a certified lower bound [m] (None without a body or
    # obstacles), and the (body shape, obstacle) pair that comes closest (their shape indices).
    min_body_clearance: float | None = None
    closest_body_obstacle: tuple[int, int] | None = None
    max_attitude_change: float | None = None  # free-floating: the largest rotation angle [rad] of the
    # base from its start attitude at the verifier's integration nodes

    @property
    def passed(self) -> bool:
        return not self.failures


# Stored base poses must match the verifier's re-integration with the planner's RK4 steps to this
# (quaternion components; metres relative to 1 + |r_b|): numpy and numba round differently, no more.
BASE_POSE_TOL = 1e-9
# The verifier certifies clearance with the base integrated this many times finer than the planner,
# and fails a path whose planned poses differ from that by more than BASE_INTEGRATION_TOL (quaternion
# components / metres): then the scenario needs more base.rk4_steps.
VERIFY_REFINE = 4
BASE_INTEGRATION_TOL = 1e-6


def _tightened(bounds: list[float], tight: Callable[[int], float]) -> list[float]:
    """Per-edge lower bounds with the least one made tight: `tight(k)` re-certifies edge k to within
    `geometry.BOUND_GAP`, on the edge of the least bound until that edge is the tight one."""
    bounds = list(bounds)
    done: set[int] = set()
    while bounds:
        k = int(np.argmin(bounds))
        if k in done:
            break
        bounds[k] = tight(k)
        done.add(k)
    return bounds


def _compiled() -> Evaluations:
    """The compiled certificates, imported on first use (their module defines the kernels)."""
    from spacearm_cli.core.verify.compiled import COMPILED

    return COMPILED


def verify_path(
    problem: Problem,
    Q: FloatArray,
    positions: FloatArray,
    base_poses: FloatArray | None = None,
    base_steps: int = 8,
    fk_tol: float = 1e-9,
    ev: Evaluations | None = None,
) -> Verification:
    """Re-check a path: Q (P, N) [rad], its stored joint positions (P, N+1, 3) [m] in Σ_I and, for a
    free-floating base (`problem.mass`), its stored base poses (P, 7) ``[w, x, y, z, r_b]``, integrated
    by the planner with `base_steps` RK4 steps per edge. `ev`: the certificates, compiled
    (`compiled.COMPILED`, the default, imported on first use) or their numpy references (`geometry.NUMPY`)."""
    certs = ev if ev is not None else _compiled()
    chain = problem.chain
    floating = problem.mass is not None
    failures: list[str] = []
    against = ["the obstacles"]
    if len(problem.body):
        against.append("the spacecraft's body (links not mounted on it)")
    body_check = len(problem.body) > 0 and len(problem.obstacles) > 0
    if problem.pairs.shape[0]:
        against.append(f"each other ({problem.link_pairs.shape[0]} link pairs)")
    ends = "ends within goal tolerance" + (
        " and within the angular tolerance of the target orientation" if problem.oriented else ""
    )
    checks: tuple[str, ...] = (
        "starts at the start configuration",
        ends,
        f"stored joint positions equal FK of the joint angles (to {fk_tol:g} m)",
        "joint angles within limits at every node (hence along every linear edge)",
        f"clearance > 0 to {', '.join(against)} along every continuous edge (certified by interval bounds, "
        "the verifier's own compiled FK and distances; the minimum reported is a certified lower bound)",
    )
    if floating:
        checks = (
            *checks[:2],
            f"stored joint positions equal FK placed by the stored base pose (to {fk_tol:g} m)",
            f"stored base poses equal an independent re-integration of the zero-momentum motion "
            f"(the verifier's own FK and momentum, {base_steps} RK4 steps per edge as planned; to "
            f"{BASE_POSE_TOL:g}), "
            f"within {BASE_INTEGRATION_TOL:g} of a {VERIFY_REFINE}x finer integration",
            checks[3],
            f"clearance > 0 to {', '.join(against)} along every continuous edge, obstacles fixed in the "
            f"inertial frame and the arm placed by the base integrated {VERIFY_REFINE}x finer at every "
            "evaluated point (interval bounds with proven speed bounds including the base's motion, per "
            "link and link pair; the minimum reported is a certified lower bound)",
        )
        if body_check:
            checks = (
                *checks,
                "the spacecraft's body clear of the obstacles along every continuous edge, placed by the "
                f"base integrated {VERIFY_REFINE}x finer (interval bounds with a proven bound on the body's "
                "speed, per body shape)",
            )
        if problem.max_attitude_change is not None:
            checks = (
                *checks,
                "the base's rotation from its start attitude below "
                f"{np.degrees(problem.max_attitude_change):g} deg along every continuous edge (interval "
                "bounds with the proven bound on its turning rate)",
            )
    elif body_check:
        checks = (*checks, "the spacecraft's body clear of the obstacles (a fixed base: one pose)")
    if Q.shape[0] == 0:
        return Verification(["empty path"], np.inf, checks)
    if not np.array_equal(Q[0], problem.q_start):
        failures.append("first node is not the start configuration")
    F = frames_np(chain, Q)
    P = F[:, :, :3, 3]
    S_b = segments_of_frames_np(chain, F)
    S = S_b
    if floating:
        if base_poses is None or base_poses.shape != (Q.shape[0], 7):
            return Verification(["a free-floating path needs a base pose (7,) per node"], np.inf, checks)
        P = place_np(P, base_poses[:, :4], base_poses[:, 4:])
        S = place_np(S_b, base_poses[:, :4], base_poses[:, 4:])
    goal_error = float(np.linalg.norm(P[-1, -1] - problem.target))
    if goal_error > problem.tolerance:
        failures.append(
            f"last end-effector is {goal_error:.4f} m from the target (tolerance {problem.tolerance} m)"
        )
    if problem.target_rotation is not None:
        R_end = F[-1, -1, :3, :3]
        if floating and base_poses is not None:
            R_end = quat_matrices_np(base_poses[-1:, :4])[0] @ R_end
        angle = frame_angle_np(R_end, problem.target_rotation)
        if angle > problem.angular_tolerance:
            failures.append(
                f"last end-effector frame is {np.degrees(angle):.3f} deg from the target orientation "
                f"(tolerance {np.degrees(problem.angular_tolerance):g} deg)"
            )
    fk_error = float(np.max(np.abs(P - positions)))
    if fk_error > fk_tol:
        failures.append(f"stored joint positions differ from FK by {fk_error:.3g} m")
    lo, hi = chain.limits[:, 0], chain.limits[:, 1]
    bad = np.argwhere((lo > Q) | (hi < Q))
    if bad.size:
        node, joint = bad[0]
        failures.append(f"node {node}: joint {joint + 1} outside its limits")
    lowest = float(world_clearance_np(problem, S, S_b).min())
    body_lowest: float | None = None
    body_pair: tuple[int, int] | None = None
    if body_check:  # the body against the obstacles at the nodes (one pose on a fixed base)
        poses = base_poses if floating and base_poses is not None else IDENTITY_POSE[None, :]
        at_nodes = body_obstacle_clearances_np(problem, poses[:, :4], poses[:, 4:])
        body_lowest = float(at_nodes.min())
        lowest = min(lowest, body_lowest)
        if not floating:
            body_pair = _closest_body_obstacle(problem, IDENTITY_POSE[None, :])
            if body_lowest <= 0.0:
                failures.append(f"the spacecraft's body touches an obstacle (clearance {body_lowest:.4g} m)")
    if (
        floating
        and base_poses is not None
        and not np.allclose(base_poses[0], IDENTITY_POSE, rtol=0.0, atol=BASE_POSE_TOL)
    ):
        failures.append("node 0: the base does not start at the identity pose")
    integration_error = 0.0
    self_lowest: float | None = None
    closest: tuple[int, int] | None = None
    max_attitude: float | None = None
    if floating:
        assert base_poses is not None
        # Tight in one pass: bounds need only reach the least clearance at the nodes.
        edges = certs.floating_edges(problem, Q, base_steps, VERIFY_REFINE * base_steps, lowest)
        free, parts, coarse, fine = edges.free, edges.parts, edges.coarse, edges.fine
        if coarse.shape[0]:
            integration_error = float(np.max(np.abs(fine - coarse)))
        off = np.abs(coarse - base_poses[1:])
        off[:, 4:] /= 1.0 + np.linalg.norm(coarse[:, 4:], axis=1, keepdims=True)
        worst = off.max(axis=1, initial=0.0)
        first_off = int(np.argmax(worst > BASE_POSE_TOL)) if np.any(worst > BASE_POSE_TOL) else -1
        max_attitude = float(edges.angles.max(initial=0.0))
        if body_check and parts.shape[0]:
            starts = np.concatenate([IDENTITY_POSE[None, :], fine[:-1]])
            refined = VERIFY_REFINE * base_steps

            def tight_body(k: int) -> float:
                """Edge k's body bound tightened on its own (the first pass's where that ran out)."""
                free, bound = certify_body_np(problem, Q[k], Q[k + 1], starts[k], refined)
                return bound if free else float(parts[k, 2])

            body_bounds = _tightened([float(b) for b in parts[:, 2]], tight_body)
            k = int(np.argmin(body_bounds))
            body_lowest = min(float(body_lowest or np.inf), body_bounds[k])
            body_pair = _closest_body_obstacle(
                problem, _edge_poses(problem, Q[k], Q[k + 1], starts[k], base_steps)
            )
        for e in np.flatnonzero(~edges.attitude_ok):
            limit = np.degrees(problem.max_attitude_change or 0.0)
            failures.append(
                f"edge {e} -> {e + 1}: the base turns beyond {limit:g} deg from its start attitude"
            )
    else:
        free, parts = certs.fixed_edges(problem, Q)
        first_off = -1
    for k in range(parts.shape[0]):
        if k == first_off:  # later nodes inherit the difference: report the first only
            failures.append(f"node {k + 1}: stored base pose is {worst[k]:.3g} off the re-integration")
        if not free[k]:
            failures.append(f"edge {k} -> {k + 1} collides (clearance {parts[k, 0]:.4g} m)")
    only_first = np.array([BOUND_GAP, np.inf])  # tighten the clearance; the pairs' are tightened below

    def tight(k: int) -> float:
        """Edge k's clearance bound refined; the first pass's where the refinement ran out of budget
        (what it returns then is the least sample, not a bound)."""
        free, bounds = certs.edge_parts(problem, Q[k], Q[k + 1], only_first)
        return float(bounds[0]) if free else float(parts[k][0])

    closest_of: dict[int, tuple[int, int]] = {}

    def tight_pairs(k: int) -> float:
        free, bound, closest_of[k] = certs.pairs(problem, Q[k], Q[k + 1])
        return bound if free else float(parts[k][1])

    if parts.shape[0] and not failures and not floating:  # a free-floating path's are tight already
        lowest = min(lowest, *_tightened([float(b) for b in parts[:, 0]], tight))
    elif parts.shape[0]:
        lowest = min(lowest, float(parts[:, 0].min()))
    if problem.pairs.shape[0] and parts.shape[0]:
        pair_bounds = _tightened([float(b) for b in parts[:, 1]], tight_pairs)
        k = int(np.argmin(pair_bounds))
        self_lowest, closest = pair_bounds[k], closest_of[k]  # the least bound is a tightened one
    if floating and integration_error > BASE_INTEGRATION_TOL:
        failures.append(
            f"the planner's {base_steps}-step RK4 differs from a {VERIFY_REFINE}x finer integration by "
            f"{integration_error:.3g} (> {BASE_INTEGRATION_TOL:g}): raise base.rk4_steps"
        )
    return Verification(
        failures,
        lowest,
        checks,
        integration_error if floating else None,
        self_lowest,
        closest,
        body_lowest,
        body_pair,
        max_attitude,
    )


def _edge_poses(
    problem: Problem, q0: FloatArray, q1: FloatArray, start: FloatArray, steps: int
) -> FloatArray:
    """65 base poses (65, 7) evenly along the edge q0 -> q1 from `start`, for reports: the verifier's RK4
    with the planner's steps refined `VERIFY_REFINE` times, read at 65 evenly spaced parameters."""
    assert problem.mass is not None
    refined = VERIFY_REFINE * steps
    quats, pos, twist = integrate_edge_np(
        problem.chain, problem.mass, q0, q1, start[:4], start[4:], refined, frames_np
    )
    qt, rb, _ = floating_poses_np(problem, q0, q1, quats, pos, twist, np.linspace(0.0, 1.0, 65))
    return np.concatenate([qt, rb], axis=1)


def _closest_body_obstacle(problem: Problem, poses: FloatArray) -> tuple[int, int]:
    """The (body shape, obstacle) pair, by shape index, that comes closest at the base poses (K, 7)."""
    matrix = body_obstacle_matrix_np(problem, poses[:, :4], poses[:, 4:]).min(axis=0)
    b, o = np.unravel_index(int(np.argmin(matrix)), matrix.shape)
    return int(b), int(o)
