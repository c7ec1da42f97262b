"""Capsule-sphere collision model (Eq. 8-12) and a certified edge check, as compiled kernels.

Link i is a capsule: the segment from joint i to joint i+1 (the last link ends at the end-effector)
swept by a sphere of radius r_Li. Obstacle j is a sphere (centre p_oj, radius r_oj), an (M, 4) row
``[x, y, z, r]`` [m]. Their clearance is ``dist(p_oj, segment_i) − r_Li − r_oj``; Eq. 12 calls a
clearance ``<= 0`` a collision. Eq. 10 is the distance to the infinite line and Eq. 11 the distance
to the nearer end point; the clamped projection below gives exactly the segment distance they
describe between them.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np
from numba import njit

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.kinematics import joint_positions_into, sub3
from spacearm_cli.core.records import ArmArrays, SceneArrays, scene_arrays
from spacearm_cli.core.types import Chain


class EdgeStatus(IntEnum):
    """Outcome of an edge check."""

    FREE = 0  # certified: clearance > 0 along the whole continuous motion
    COLLISION = 1  # some configuration on the edge has clearance <= margin
    UNDECIDED = 2  # the step budget ran out (treated as not free)


@njit(cache=True)
def point_segment_distance(c: FloatArray, a: FloatArray, b: FloatArray) -> float:
    """Euclidean distance [m] from point `c` (3,) to the segment `a`-`b` (3,) (Eq. 10-11)."""
    abx, aby, abz = sub3(b, a)
    acx, acy, acz = sub3(c, a)
    ab2 = abx * abx + aby * aby + abz * abz
    t = 0.0
    if ab2 > 0.0:
        t = (acx * abx + acy * aby + acz * abz) / ab2
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
    dx = acx - t * abx
    dy = acy - t * aby
    dz = acz - t * abz
    return np.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True, inline="always")
def link_clearances_into(
    arm: ArmArrays, scene: SceneArrays, points: FloatArray, out: FloatArray, nearest: np.ndarray
) -> None:
    """Per-link clearance [m] to the nearest obstacle, and that obstacle's index (-1 if none).

    Args:
        arm: the arm (its link radii).
        scene: the obstacles, in the frame of `points`.
        points: (N+1, 3) joint positions and end-effector [m].
        out: (N,) written with ``min_j dist(p_oj, link_i) − r_Li − r_oj`` (+inf when M = 0).
        nearest: (N,) int64, written with the argmin j.
    """
    radii = arm.radii
    obstacles = scene.spheres
    n = radii.shape[0]
    for i in range(n):
        best = np.inf
        arg = -1
        for j in range(obstacles.shape[0]):
            d = (
                point_segment_distance(obstacles[j, :3], points[i], points[i + 1])
                - radii[i]
                - obstacles[j, 3]
            )
            if d < best:
                best = d
                arg = j
        out[i] = best
        nearest[i] = arg


@njit(cache=True)
def clearance(arm: ArmArrays, scene: SceneArrays, points: FloatArray) -> tuple[float, int, int]:
    """Clearance of a configuration [m] and the closest (link, obstacle) pair, 0-based (-1 if none).

    `points` (N+1, 3) [m] are the configuration's joint positions; a clearance ``<= 0`` is a collision
    (Eq. 12).
    """
    n = arm.radii.shape[0]
    per_link = np.empty(n)
    nearest = np.empty(n, dtype=np.int64)
    link_clearances_into(arm, scene, points, per_link, nearest)
    best = np.inf
    link = -1
    obstacle = -1
    for i in range(n):
        if per_link[i] < best:
            best = per_link[i]
            link = i
            obstacle = nearest[i]
    return best, link, obstacle


@njit(cache=True)
def edge_check(
    arm: ArmArrays, scene: SceneArrays, q0: FloatArray, q1: FloatArray
) -> tuple[EdgeStatus, float, float, int]:
    """Certify the straight joint-space motion ``q(s) = q0 + s (q1 − q0)``, s in [0, 1].

    Conservative advancement: at s, link i has clearance c_i and moves at most
    ``B_i = sum_j W[i, j] |q1_j − q0_j|`` metres per unit of s (W = `arm.motion_bound`), so its
    clearance stays positive for every s' < s + c_i / B_i; the next s is the smallest such bound over
    links. The check stops with COLLISION as soon as a visited configuration has clearance <=
    `scene.margin` [m], so it can never pass a colliding edge; it may reject an edge that comes within
    the margin of an obstacle. After `scene.max_steps` configurations it stops UNDECIDED.

    Returns:
        (status, s, min_clearance, steps): the `EdgeStatus`, the parameter where it stopped, the
        smallest clearance seen at the visited configurations [m], and the configurations evaluated.
    """
    W = arm.motion_bound
    margin = scene.margin
    n = arm.dh.shape[0]
    points = np.empty((n + 1, 3))
    per_link = np.empty(n)
    nearest = np.empty(n, dtype=np.int64)
    q = np.empty(n)
    B = np.zeros(n)
    for i in range(n):
        for j in range(i + 1):
            B[i] += W[i, j] * abs(q1[j] - q0[j])
    s = 0.0
    min_c = np.inf
    steps = 0
    while steps < scene.max_steps:
        for k in range(n):
            q[k] = q0[k] + s * (q1[k] - q0[k])
        joint_positions_into(arm, q, points)
        link_clearances_into(arm, scene, points, per_link, nearest)
        steps += 1
        advance = np.inf
        for i in range(n):
            c = per_link[i]
            if c < min_c:
                min_c = c
            if c <= margin:
                return EdgeStatus.COLLISION, s, min_c, steps
            if B[i] > 0.0:
                r = c / B[i]
                if r < advance:
                    advance = r
        if s >= 1.0:
            return EdgeStatus.FREE, 1.0, min_c, steps
        s = min(1.0, s + advance)
    return EdgeStatus.UNDECIDED, s, min_c, steps


# ---------------------------------------------------------------------------------------------
# Python-level conveniences over `Chain` (not for hot loops).


def configuration_clearance(chain: Chain, obstacles: FloatArray, q: FloatArray) -> tuple[float, int, int]:
    """Clearance [m] of configuration `q` [rad] and the closest (link, obstacle), 0-based."""
    scene = scene_arrays(obstacles, 0.0, 1)
    c, link, obstacle = clearance(chain.arrays, scene, chain.joint_positions(q))
    return float(c), int(link), int(obstacle)


def check_edge(
    chain: Chain,
    obstacles: FloatArray,
    q0: FloatArray,
    q1: FloatArray,
    margin: float = 1e-4,
    max_steps: int = 100_000,
) -> tuple[EdgeStatus, float, float, int]:
    """`edge_check` on a `Chain`; see there. Returns (status, s, min_clearance [m], steps)."""
    status, s, min_c, steps = edge_check(
        chain.arrays,
        scene_arrays(obstacles, margin, max_steps),
        np.ascontiguousarray(q0, dtype=np.float64),
        np.ascontiguousarray(q1, dtype=np.float64),
    )
    return EdgeStatus(status), float(s), float(min_c), int(steps)
