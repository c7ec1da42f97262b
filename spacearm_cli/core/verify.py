"""Independent re-verification of a returned path, in plain numpy (no compiled kernel is reused).

Forward kinematics here is the paper's Eq. 2-3 as 4x4 matrix products, the distance is Eq. 10-11
as written, and edges are certified by a method of its own: interval bounds with one global speed
bound for the whole arm, refined by bisection (the planner's kernel advances conservatively with one
bound per link). A path that passes has: the start
configuration first, the last end-effector within tolerance, joint positions equal to FK of the
joint angles, joint angles within limits, and clearance > 0 along every continuous edge.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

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


def certify_edge_np(
    chain: Chain,
    obstacles: FloatArray,
    q0: FloatArray,
    q1: FloatArray,
    grid: int = 64,
    max_rounds: int = 40,
    max_evaluations: int = 100_000,
) -> tuple[bool, float]:
    """Certify the straight joint-space edge q0 -> q1; returns (free, min clearance seen [m]).

    Every point of the arm is within the arm's total length R of any joint upstream of it, so no point
    moves faster than ``B = R · |q1 − q0|_1`` metres per unit of the edge parameter s. Between two
    evaluated parameters s_a < s_b the clearance is then at least
    ``max(c_a − B (s − s_a), c_b − B (s_b − s)) > 0`` whenever ``c_a + c_b > B (s_b − s_a)``: such an
    interval is certified. The others are halved (all at once, in batches) until each is certified, a
    clearance <= 0 is found (a collision), or `max_rounds` halvings or `max_evaluations` configurations
    did not settle it (an edge grazing an obstacle; reported as not free).
    """
    lengths = np.linalg.norm(np.diff(points_np(chain.dh, chain.ee, q0[None, :])[0], axis=0), axis=1)
    speed = float(np.sum(lengths) * np.sum(np.abs(q1 - q0)))

    def clear(s: FloatArray) -> FloatArray:
        return clearance_np(
            points_np(chain.dh, chain.ee, q0 + s[:, None] * (q1 - q0)), chain.link_radii, obstacles
        )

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


@dataclass(frozen=True, slots=True)
class Verification:
    """Outcome of `verify_path`: which checks failed (empty = passed) and the path's minimum clearance."""

    failures: list[str] = field(default_factory=list)
    min_clearance: float = np.inf
    checks: tuple[str, ...] = ()

    @property
    def passed(self) -> bool:
        return not self.failures


def verify_path(problem: Problem, Q: FloatArray, positions: FloatArray, fk_tol: float = 1e-9) -> Verification:
    """Re-check a path: Q (P, N) [rad] and its stored joint positions (P, N+1, 3) [m]."""
    chain = problem.chain
    failures: list[str] = []
    checks = (
        "starts at the start configuration",
        "ends within goal tolerance",
        f"stored joint positions equal FK of the joint angles (to {fk_tol:g} m)",
        "joint angles within limits at every node (hence along every linear edge)",
        "clearance > 0 along every continuous edge (certified by interval bounds, numpy)",
    )
    if Q.shape[0] == 0:
        return Verification(["empty path"], np.inf, checks)
    if not np.array_equal(Q[0], problem.q_start):
        failures.append("first node is not the start configuration")
    P = points_np(chain.dh, chain.ee, Q)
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
    for k in range(Q.shape[0] - 1):
        free, c = certify_edge_np(chain, problem.obstacles, Q[k], Q[k + 1])
        lowest = min(lowest, c)
        if not free:
            failures.append(f"edge {k} -> {k + 1} collides (clearance {c:.4g} m)")
    return Verification(failures, lowest, checks)
