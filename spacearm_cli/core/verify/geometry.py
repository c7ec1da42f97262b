"""The verifier's geometry in plain numpy: forward kinematics (Eq. 2-3), capsule-sphere distances
(Eq. 10-11) and certificates of straight joint-space edges by interval bounds and bisection."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.verify.momentum import integrate_edge_np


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


def certify_np(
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
    moves faster than ``B = R · |q1 − q0|_1`` metres per unit of the edge parameter s (see `certify_np`).
    """
    speed = _arm_length(chain, q0) * float(np.sum(np.abs(q1 - q0)))

    def clear(s: FloatArray) -> FloatArray:
        return clearance_np(
            points_np(chain.dh, chain.ee, q0 + s[:, None] * (q1 - q0)), chain.link_radii, obstacles
        )

    return certify_np(clear, speed)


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
    quats, pos, twist = integrate_edge_np(
        chain.dh, chain.ee, problem.mass, q0, q1, quat0, r0, steps, frames_np_single
    )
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

    free, lowest = certify_np(clear, speed)
    return free, lowest, np.concatenate([quats[-1], pos[-1]])


def frames_np_single(dh: FloatArray, ee: FloatArray, q: FloatArray) -> FloatArray:
    """`frames_np` of one configuration: (N+1, 4, 4)."""
    return frames_np(dh, ee, q[None, :])[0]
