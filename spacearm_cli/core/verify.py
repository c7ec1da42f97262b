"""Independent re-verification of a returned path, in plain numpy (no compiled kernel is reused).

Forward kinematics here is the paper's Eq. 2-3 as 4x4 matrix products, the distance is Eq. 10-11
as written, and edges are certified by a method of its own: interval bounds with one global speed
bound for the whole arm, refined by bisection (the planner's kernel advances conservatively with one
bound per link). A path that passes has: the start
configuration first, the last end-effector within tolerance, joint positions equal to FK of the
joint angles, joint angles within limits, and clearance > 0 along every continuous edge.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from spacearm_cli.core.floating_base import integrate_edge_np
from spacearm_cli.core.types import Chain, FloatArray, Problem


def dh_transforms(a: float, alpha: float, d: float, theta: FloatArray) -> FloatArray:
    """``^{i-1}T_i`` of Eq. 2 for each angle in `theta` (K,) [rad]: (K, 4, 4)."""
    theta = np.atleast_1d(np.asarray(theta, dtype=np.float64))
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    T = np.zeros((theta.shape[0], 4, 4))
    T[:, 0, 0], T[:, 0, 1], T[:, 0, 3] = ct, -st, a
    T[:, 1, 0], T[:, 1, 1], T[:, 1, 2], T[:, 1, 3] = st * ca, ct * ca, -sa, -d * sa
    T[:, 2, 0], T[:, 2, 1], T[:, 2, 2], T[:, 2, 3] = st * sa, ct * sa, ca, d * ca
    T[:, 3, 3] = 1.0
    return T


def frames_np(dh: FloatArray, ee: FloatArray, Q: FloatArray) -> FloatArray:
    """``^0T_i`` (i = 1..N) and ``^0T_E`` for K configurations Q (K, N) [rad]: (K, N+1, 4, 4) (Eq. 3)."""
    Q = np.atleast_2d(Q)
    k = Q.shape[0]
    T = np.broadcast_to(np.eye(4), (k, 4, 4))
    out = []
    for i in range(dh.shape[0]):
        T = T @ dh_transforms(dh[i, 0], dh[i, 1], dh[i, 2], dh[i, 3] + Q[:, i])
        out.append(T)
    out.append(T @ dh_transforms(ee[0], ee[1], ee[2], np.full(k, ee[3])))
    return np.stack(out, axis=1)


def points_np(dh: FloatArray, ee: FloatArray, Q: FloatArray) -> FloatArray:
    """Joint origins and end-effector for K configurations: (K, N+1, 3) [m]."""
    return frames_np(dh, ee, Q)[:, :, :3, 3]


def segment_distance_np(c: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """Distance from points c to segments a-b, broadcast over leading axes [m] (Eq. 10 and 11)."""
    ab = b - a
    ac = c - a
    ab2 = np.sum(ab * ab, axis=-1)
    safe = np.where(ab2 > 0, ab2, 1.0)
    t = np.sum(ac * ab, axis=-1) / safe
    line = np.linalg.norm(np.cross(ac, ab), axis=-1) / np.sqrt(safe)  # Eq. 10: perpendicular foot
    ends = np.minimum(np.linalg.norm(c - a, axis=-1), np.linalg.norm(c - b, axis=-1))  # Eq. 11
    inside = (t >= 0) & (t <= 1) & (ab2 > 0)
    return np.where(inside, line, ends)


def clearance_np(P: FloatArray, radii: FloatArray, obstacles: FloatArray) -> FloatArray:
    """Clearance of K configurations given their points P (K, N+1, 3): (K,) [m]; +inf with no obstacles."""
    if obstacles.shape[0] == 0:
        return np.full(P.shape[0], np.inf)
    a = P[:, :-1, None, :]
    b = P[:, 1:, None, :]
    d = (
        segment_distance_np(obstacles[None, None, :, :3], a, b)
        - radii[None, :, None]
        - obstacles[None, None, :, 3]
    )
    return d.min(axis=(1, 2))


def _certify(
    clear: Callable[[FloatArray], FloatArray],
    speed: float,
    grid: int = 64,
    max_rounds: int = 40,
    max_evaluations: int = 100_000,
) -> tuple[bool, float]:
    """Certify clearance > 0 on s in [0, 1] for a clearance function moving at most `speed` m per unit s.

    Between two evaluated parameters s_a < s_b the clearance is at least
    ``max(c_a − B (s − s_a), c_b − B (s_b − s)) > 0`` whenever ``c_a + c_b > B (s_b − s_a)``: such an
    interval is certified. The others are halved (all at once, in batches) until each is certified, a
    clearance <= 0 is found (a collision), or `max_rounds` halvings or `max_evaluations` configurations
    did not settle it (an edge grazing an obstacle; reported as not free). Returns (free, min clearance).
    """
    s = np.linspace(0.0, 1.0, grid + 1)
    c = clear(s)
    lowest = float(c.min())
    if lowest <= 0.0:
        return False, lowest
    lo, hi, c_lo, c_hi = s[:-1], s[1:], c[:-1], c[1:]
    evaluated = s.shape[0]
    for _ in range(max_rounds):
        open_ = c_lo + c_hi <= speed * (hi - lo)
        if not open_.any():
            return True, lowest
        lo, hi, c_lo, c_hi = lo[open_], hi[open_], c_lo[open_], c_hi[open_]
        evaluated += lo.shape[0]
        if evaluated > max_evaluations:
            return False, lowest
        mid = (lo + hi) / 2
        c_mid = clear(mid)
        lowest = min(lowest, float(c_mid.min()))
        if lowest <= 0.0:
            return False, lowest
        lo, hi = np.concatenate([lo, mid]), np.concatenate([mid, hi])
        c_lo, c_hi = np.concatenate([c_lo, c_mid]), np.concatenate([c_mid, c_hi])
    return False, lowest


def _arm_length(chain: Chain, q: FloatArray) -> float:
    """The arm's total length R [m] (summed link lengths), from its joint positions at q."""
    P = points_np(chain.dh, chain.ee, q[None, :])[0]
    return float(np.sum(np.linalg.norm(np.diff(P, axis=0), axis=1)))


def certify_edge_np(
    chain: Chain, obstacles: FloatArray, q0: FloatArray, q1: FloatArray
) -> tuple[bool, float]:
    """Certify the straight joint-space edge q0 -> q1 (fixed base); returns (free, min clearance [m]).

    Every point of the arm is within the arm's total length R of any joint upstream of it, so no point
    moves faster than ``B = R · |q1 − q0|_1`` metres per unit of the edge parameter s (see `_certify`).
    """
    speed = _arm_length(chain, q0) * float(np.sum(np.abs(q1 - q0)))

    def clear(s: FloatArray) -> FloatArray:
        return clearance_np(
            points_np(chain.dh, chain.ee, q0 + s[:, None] * (q1 - q0)), chain.link_radii, obstacles
        )

    return _certify(clear, speed)


def quat_matrices_np(quats: FloatArray) -> FloatArray:
    """Rotation matrices (K, 3, 3) of quaternions (K, 4) ``(w, x, y, z)``, normalised here."""
    w, x, y, z = (quats / np.linalg.norm(quats, axis=1, keepdims=True)).T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=-1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=-1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1),
        ],
        axis=1,
    )


def place_np(P_b: FloatArray, quats: FloatArray, r_b: FloatArray) -> FloatArray:
    """Base-frame points P_b (K, M, 3) into Σ_I by K base poses: ``R_b x + r_b`` (K, M, 3) [m]."""
    return np.einsum("kab,kmb->kma", quat_matrices_np(quats), P_b) + r_b[:, None, :]


def certify_floating_edge_np(
    problem: Problem, q0: FloatArray, q1: FloatArray, quat0: FloatArray, r0: FloatArray, steps: int = 32
) -> tuple[bool, float, FloatArray]:
    """Certify an edge of a free-floating arm against obstacles fixed in Σ_I, re-integrating the base.

    The base pose is integrated here (numpy RK4 with numpy FK, `steps` steps) and taken
    between the grid's parameters by linear interpolation (normalised for the quaternion; its error is
    of order h² times the pose's second derivative, ~1e-12 m on the paper arm). A point of the arm moves
    at most ``|ẋ_b| + |ω_b| |x_b| + |v_b|`` per unit s, bounded by ``R |Δq|_1 + 1.25 · max_k (|ω_k| ρ +
    |v_k|)`` with ρ the largest distance of an arm point from the base origin and (v_k, ω_k) the base
    twist at the grid's parameters. The 25 % for the twist's variation between grid parameters is an
    empirical allowance, not a proven bound (the largest ratio of dense to grid maxima measured on
    extreme random edges was 0.81). Returns (free, min clearance
    [m], end pose (7,)).
    """
    chain = problem.chain
    assert problem.mass is not None
    quats, pos, twist = integrate_edge_np(chain.dh, chain.ee, problem.mass, q0, q1, quat0, r0,
                                          steps, frames_np_single)  # fmt: skip
    arm = _arm_length(chain, q0)
    rho = float(np.linalg.norm(points_np(chain.dh, chain.ee, q0[None, :])[0, 0])) + arm
    v, w = np.linalg.norm(twist[:, :3], axis=1), np.linalg.norm(twist[:, 3:], axis=1)
    base_speed = float(np.max(w * rho + v))
    speed = arm * float(np.sum(np.abs(q1 - q0))) + 1.25 * base_speed
    grid_s = np.linspace(0.0, 1.0, steps + 1)

    def clear(s: FloatArray) -> FloatArray:
        qt = np.stack([np.interp(s, grid_s, quats[:, a]) for a in range(4)], axis=1)
        rb = np.stack([np.interp(s, grid_s, pos[:, a]) for a in range(3)], axis=1)
        P = place_np(points_np(chain.dh, chain.ee, q0 + s[:, None] * (q1 - q0)), qt, rb)
        return clearance_np(P, chain.link_radii, problem.obstacles)

    free, lowest = _certify(clear, speed)
    return free, lowest, np.concatenate([quats[-1], pos[-1]])


def frames_np_single(dh: FloatArray, ee: FloatArray, q: FloatArray) -> FloatArray:
    """`frames_np` of one configuration: (N+1, 4, 4)."""
    return frames_np(dh, ee, q[None, :])[0]


@dataclass(frozen=True, slots=True)
class Verification:
    """Outcome of `verify_path`: which checks failed (empty = passed) and the path's minimum clearance."""

    failures: list[str] = field(default_factory=list)
    min_clearance: float = np.inf
    checks: tuple[str, ...] = ()
    base_integration_error: float | None = None  # free-floating: planner's RK4 vs 4x finer, largest node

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


def verify_path(
    problem: Problem,
    Q: FloatArray,
    positions: FloatArray,
    base_poses: FloatArray | None = None,
    base_steps: int = 8,
    fk_tol: float = 1e-9,
) -> Verification:
    """Re-check a path: Q (P, N) [rad], its stored joint positions (P, N+1, 3) [m] in Σ_I and, for a
    free-floating base (`problem.mass`), its stored base poses (P, 7) ``[w, x, y, z, r_b]``, integrated
    by the planner with `base_steps` RK4 steps per edge."""
    chain = problem.chain
    floating = problem.mass is not None
    failures: list[str] = []
    checks: tuple[str, ...] = (
        "starts at the start configuration",
        "ends within goal tolerance",
        f"stored joint positions equal FK of the joint angles (to {fk_tol:g} m)",
        "joint angles within limits at every node (hence along every linear edge)",
        "clearance > 0 along every continuous edge (certified by interval bounds, numpy)",
    )
    if floating:
        checks = (
            *checks[:2],
            f"stored joint positions equal FK placed by the stored base pose (to {fk_tol:g} m)",
            f"stored base poses equal an independent re-integration of the zero-momentum motion "
            f"(numpy FK and momentum, {base_steps} RK4 steps per edge as planned; to {BASE_POSE_TOL:g}), "
            f"within {BASE_INTEGRATION_TOL:g} of a {VERIFY_REFINE}x finer integration",
            checks[3],
            "clearance > 0 along every continuous edge, obstacles fixed in the inertial frame and the arm "
            f"placed by the base integrated {VERIFY_REFINE}x finer (interval bounds including the base's "
            "motion, numpy)",
        )
    if Q.shape[0] == 0:
        return Verification(["empty path"], np.inf, checks)
    if not np.array_equal(Q[0], problem.q_start):
        failures.append("first node is not the start configuration")
    P = points_np(chain.dh, chain.ee, Q)
    if floating:
        if base_poses is None or base_poses.shape != (Q.shape[0], 7):
            return Verification(["a free-floating path needs a base pose (7,) per node"], np.inf, checks)
        P = place_np(P, base_poses[:, :4], base_poses[:, 4:])
    goal_error = float(np.linalg.norm(P[-1, -1] - problem.target))
    if goal_error > problem.tolerance:
        failures.append(
            f"last end-effector is {goal_error:.4f} m from the target (tolerance {problem.tolerance} m)"
        )
    fk_error = float(np.max(np.abs(P - positions)))
    if fk_error > fk_tol:
        failures.append(f"stored joint positions differ from FK by {fk_error:.3g} m")
    lo, hi = chain.limits[:, 0], chain.limits[:, 1]
    bad = np.argwhere((lo > Q) | (hi < Q))
    if bad.size:
        node, joint = bad[0]
        failures.append(f"node {node}: joint {joint + 1} outside its limits")
    lowest = float(clearance_np(P, chain.link_radii, problem.obstacles).min())
    identity = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])  # Σ_b(0) = Σ_I (the paper's inertial frame)
    fine = coarse = identity
    if floating and base_poses is not None and not np.allclose(base_poses[0], identity, rtol=0.0,
                                                                 atol=BASE_POSE_TOL):  # fmt: skip
        failures.append("node 0: the base does not start at the identity pose")
    pose_failed = False
    integration_error = 0.0
    for k in range(Q.shape[0] - 1):
        if floating:
            assert base_poses is not None and problem.mass is not None
            quats, pos, _ = integrate_edge_np(chain.dh, chain.ee, problem.mass, Q[k], Q[k + 1], coarse[:4],
                                              coarse[4:], base_steps, frames_np_single)  # fmt: skip
            coarse = np.concatenate([quats[-1], pos[-1]])
            free, c, fine = certify_floating_edge_np(
                problem, Q[k], Q[k + 1], fine[:4], fine[4:], VERIFY_REFINE * base_steps
            )
            integration_error = max(integration_error, float(np.max(np.abs(fine - coarse))))
            off = np.abs(coarse - base_poses[k + 1])
            off[4:] /= 1.0 + np.linalg.norm(coarse[4:])
            if float(off.max()) > BASE_POSE_TOL and not pose_failed:
                pose_failed = True  # later nodes inherit the difference: report the first only
                failures.append(f"node {k + 1}: stored base pose is {off.max():.3g} off the re-integration")
        else:
            free, c = certify_edge_np(chain, problem.obstacles, Q[k], Q[k + 1])
        lowest = min(lowest, c)
        if not free:
            failures.append(f"edge {k} -> {k + 1} collides (clearance {c:.4g} m)")
    if floating and integration_error > BASE_INTEGRATION_TOL:
        failures.append(
            f"the planner's {base_steps}-step RK4 differs from a {VERIFY_REFINE}x finer integration by "
            f"{integration_error:.3g} (> {BASE_INTEGRATION_TOL:g}): raise base.rk4_steps"
        )
    return Verification(failures, lowest, checks, integration_error if floating else None)


def check_trajectory_np(
    t: FloatArray, q: FloatArray, qd: FloatArray, qdd: FloatArray, node_times: FloatArray, Q: FloatArray,
    v_max: FloatArray, a_max: FloatArray, polyline: bool, limits: FloatArray | None = None,
) -> list[str]:  # fmt: skip
    """Independent checks of a timed trajectory against its path Q (P, N) [rad]; returns the failures.

    - Limits: |q̇_j| <= v_j and |q̈_j| <= a_j at every sample (to 1e-9 relative), and also for the divided
      differences of the sampled q alone (an interval's mean velocity, and a triangle-weighted mean of
      the acceleration over two intervals, cannot exceed the limits if the motion keeps them); the joint
      limits (`limits` (N, 2)) at every sample.
    - Consistency, interval by interval: the trapezoid rule on q̇ reproduces Δq, and on q̈ reproduces Δq̇,
      to within what a jump of q̈ inside the interval allows (dt²|Δq̈|/8 and dt|Δq̈|/2) plus 0.1 % (polyline)
      or 10 % (spline: q̈ varies between samples) of the acceleration limit.
    - The path: it starts at Q[0] and ends at Q[-1] at rest, passes node k at node_times[k] (to 1e-6
      rad), times increase; with `polyline`, every sample lies on its straight edge (to 1e-9 rad).
    """
    failures: list[str] = []
    dt = np.diff(t)
    if np.any(dt <= 0):
        return ["sample times do not increase"]
    v_ratio = float(np.max(np.abs(qd) / v_max))
    a_ratio = float(np.max(np.abs(qdd) / a_max))
    if v_ratio > 1.0 + 1e-9:
        failures.append(f"a joint velocity exceeds its limit by {100 * (v_ratio - 1):.3g} %")
    if a_ratio > 1.0 + 1e-9:
        failures.append(f"a joint acceleration exceeds its limit by {100 * (a_ratio - 1):.3g} %")
    if len(t) >= 2:
        mean_v = np.diff(q, axis=0) / dt[:, None]
        if float(np.max(np.abs(mean_v) / v_max)) > 1.0 + 1e-6:
            failures.append("the sampled positions move faster than the velocity limit")
        if len(t) >= 3:
            mean_a = 2.0 * np.diff(mean_v, axis=0) / (dt[1:] + dt[:-1])[:, None]
            if float(np.max(np.abs(mean_a) / a_max)) > 1.0 + 1e-6:
                failures.append("the sampled positions accelerate beyond the acceleration limit")
        jump = np.abs(np.diff(qdd, axis=0))
        # The polyline's q̈ is piecewise constant; along a spline q̈ also varies smoothly between samples
        # (q' s̈ + q'' ṡ², with the path's curvature changing), by up to ~5 % of the limit (measured).
        rel = 1e-3 if polyline else 0.1
        slack = 1e-9 * (1.0 + np.abs(q[1:]) + np.abs(q[:-1]))
        # At a node the motion may switch from one edge's braking to the next one's speeding up: a sample
        # there holds one side only, so the intervals next to node times are left out of these two checks.
        at_node = np.isin(t, node_times)
        inner = ~(at_node[1:] | at_node[:-1])
        q_err = np.abs(np.diff(q, axis=0) - 0.5 * (qd[1:] + qd[:-1]) * dt[:, None])
        if np.any((q_err > dt[:, None] ** 2 * (jump / 8.0 + rel * a_max) + slack)[inner]):
            failures.append("the velocities are not the derivative of the positions")
        qd_err = np.abs(np.diff(qd, axis=0) - 0.5 * (qdd[1:] + qdd[:-1]) * dt[:, None])
        if np.any((qd_err > dt[:, None] * (jump / 2.0 + rel * a_max) + 1e-9 * v_max)[inner]):
            failures.append("the accelerations are not the derivative of the velocities")
    if limits is not None and np.any((q < limits[:, 0] - 1e-9) | (q > limits[:, 1] + 1e-9)):
        failures.append("a sample leaves the joint limits")
    if np.max(np.abs(q[0] - Q[0])) > 1e-9 or np.max(np.abs(q[-1] - Q[-1])) > 1e-6:
        failures.append("the trajectory does not start at the first node and end at the last")
    if np.max(np.abs(qd[0])) > 1e-9 or np.max(np.abs(qd[-1])) > 1e-6:
        failures.append("the trajectory does not start and end at rest")
    at_nodes = np.stack([np.interp(node_times, t, q[:, j]) for j in range(q.shape[1])], axis=1)
    off = float(np.max(np.abs(at_nodes - Q)))
    if off > 1e-6:
        failures.append(f"the trajectory misses a path node by {off:.3g} rad at its node time")
    if polyline and len(Q) >= 2:
        k = np.clip(np.searchsorted(node_times, t, side="right") - 1, 0, len(Q) - 2)
        a, b = Q[k], Q[k + 1]
        ab = b - a
        ab2 = np.sum(ab * ab, axis=1)
        u = np.clip(np.sum((q - a) * ab, axis=1) / np.where(ab2 > 0, ab2, 1.0), 0.0, 1.0)
        gap = float(np.max(np.linalg.norm(q - (a + u[:, None] * ab), axis=1)))
        if gap > 1e-9:
            failures.append(f"a sample leaves the path's straight edge by {gap:.3g} rad")
    return failures
