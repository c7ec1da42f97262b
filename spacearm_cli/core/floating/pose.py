"""Base poses and the frames they relate, as compiled kernels over plain arrays.

A base pose travels as one (7,) array ``[w, x, y, z, r_x, r_y, r_z]``: the attitude quaternion (scalar
first, base-to-inertial: ``R(quat)`` rotates base-frame vectors into Σ_I) and then the base-frame origin
in Σ_I [m]. ``quat_matrix_into`` is the one quaternion-to-matrix conversion of the planner's code.
"""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.broad_phase import refit_tree_into
from spacearm_cli.core.floating.bounds import drift_speed
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import joint_positions_batch
from spacearm_cli.core.records import ArmArrays, EdgeMotion, SceneArrays, ShapeArrays, SphereTree

# [m] added to every proven drift bound (`obstacles_in_base_into`): it covers the RK4 nodes' own error
# (~1e-11 m at 8 steps on the shipped scenes; the verifier fails a path whose integration differs from
# a 4x finer one by more than 1e-6) and the rounding of the transforms.
DRIFT_FLOOR = 1e-6

IDENTITY_POSE = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
IDENTITY_POSE.setflags(write=False)


@njit(cache=True)
def quat_matrix_into(qt: FloatArray, R: FloatArray) -> None:
    """R (3, 3) = ``^I R_b`` of the quaternion ``qt[0:4]`` = (w, x, y, z), normalised here."""
    w, x, y, z = qt[0], qt[1], qt[2], qt[3]
    s = 2.0 / (w * w + x * x + y * y + z * z)
    R[0, 0] = 1 - s * (y * y + z * z)
    R[0, 1] = s * (x * y - w * z)
    R[0, 2] = s * (x * z + w * y)
    R[1, 0] = s * (x * y + w * z)
    R[1, 1] = 1 - s * (x * x + z * z)
    R[1, 2] = s * (y * z - w * x)
    R[2, 0] = s * (x * z - w * y)
    R[2, 1] = s * (y * z + w * x)
    R[2, 2] = 1 - s * (x * x + y * y)


@njit(cache=True)
def place_points_into(pose: FloatArray, x_b: FloatArray, out: FloatArray) -> None:
    """Base-frame points x_b (K, 3) [m] into Σ_I by a pose (7,): ``out = R_b x_b + r_b`` (K, 3)."""
    R = np.empty((3, 3))
    quat_matrix_into(pose, R)
    for k in range(x_b.shape[0]):
        x0, x1, x2 = x_b[k, 0], x_b[k, 1], x_b[k, 2]
        for a in range(3):
            out[k, a] = R[a, 0] * x0 + R[a, 1] * x1 + R[a, 2] * x2 + pose[4 + a]


@njit(cache=True)
def to_base_into(pose: FloatArray, x_I: FloatArray, out: FloatArray) -> None:
    """An inertial point x_I (3,) [m] in the base frame of a pose (7,): ``out = R_bᵀ (x_I − r_b)``."""
    R = np.empty((3, 3))
    quat_matrix_into(pose, R)
    d0, d1, d2 = x_I[0] - pose[4], x_I[1] - pose[5], x_I[2] - pose[6]
    for a in range(3):
        out[a] = R[0, a] * d0 + R[1, a] * d1 + R[2, a] * d2


@njit(cache=True)
def _in_base_drift(
    x: FloatArray,
    quats: FloatArray,
    pos: FloatArray,
    speeds: FloatArray,
    h: float,
    com: FloatArray,
    out: FloatArray,
) -> float:
    """Inertial point x (3,) in the base frame at the first RK4 node (into `out`), and a proven bound on
    its displacement from there over the intervals that follow [m] (see `obstacles_in_base_into`)."""
    R = np.empty((3, 3))
    worst = 0.0
    before = 0.0
    for k in range(quats.shape[0]):
        quat_matrix_into(quats[k], R)
        d0, d1, d2 = x[0] - pos[k, 0], x[1] - pos[k, 1], x[2] - pos[k, 2]
        e2 = 0.0
        for a in range(3):
            c = R[0, a] * d0 + R[1, a] * d1 + R[2, a] * d2
            if k == 0:
                out[a] = c
            e2 += (c - out[a]) ** 2
        e = np.sqrt(e2)
        if k > 0:
            speed = drift_speed(com, x, speeds[k - 1, 0], speeds[k - 1, 1])
            worst = max(worst, 0.5 * (before + e + h * speed))
        before = e
    return worst


@njit(cache=True)
def obstacles_in_base_into(
    obstacles: ShapeArrays,
    quats: FloatArray,
    pos: FloatArray,
    speeds: FloatArray,
    h: float,
    com: FloatArray,
    out: ShapeArrays,
) -> None:
    """Obstacles seen from the base at the first RK4 node, grown by a proven bound on their drift over the
    intervals that follow.

    A point x fixed in Σ_I is at ``c(s) = R(s)ᵀ (x − r_b(s))`` in the base frame. At the nodes s_k
    (`quats`, `pos`, h apart in s; `speeds` (S, 2) the bounds on the base's turning rate and its centre of
    mass's speed over each interval between them, per unit s) it is displaced by d_k = |c(s_k) − c(s_0)|,
    and on interval k it moves at most ``S_k = ω_k |x − G| + v_k`` per unit s (`bounds.drift_speed`, G =
    `com` the system's fixed centre of mass), so there
    ``|c(s) − c(s_0)| ≤ min(d_k + (s − s_k) S_k, d_{k+1} + (s_{k+1} − s) S_k) ≤ (d_k + d_{k+1} + h S_k) / 2``.
    Each shape is placed as at the first node and its radius grows by the largest of that over the
    intervals and the shape's extreme points (a sphere's centre, a capsule's two ends, a box's eight
    corners: a rigid motion moves each point of their convex hull by a convex combination of their
    displacements), plus `DRIFT_FLOOR`. An arm that keeps clear of the grown shapes, moving as in a fixed
    base frame, keeps clear of the real ones (Eq. 13-14) along the whole continuous motion; so does the
    spacecraft's body (`floating.spacecraft`). With one node (no interval: the obstacles as a node's base
    sees them) the growth is the floor alone.
    """
    c = np.empty(3)
    x = np.empty(3)
    R0 = np.empty((3, 3))
    quat_matrix_into(quats[0], R0)
    for j in range(obstacles.spheres.shape[0]):
        row = obstacles.spheres[j]
        drift = _in_base_drift(row[:3], quats, pos, speeds, h, com, c)
        out.spheres[j, :3] = c
        out.spheres[j, 3] = row[3] + drift + DRIFT_FLOOR
    for j in range(obstacles.capsules.shape[0]):
        row = obstacles.capsules[j]
        drift = _in_base_drift(row[:3], quats, pos, speeds, h, com, c)
        out.capsules[j, :3] = c
        drift = max(drift, _in_base_drift(row[3:6], quats, pos, speeds, h, com, c))
        out.capsules[j, 3:6] = c
        out.capsules[j, 6] = row[6] + drift + DRIFT_FLOOR
    for j in range(obstacles.boxes.shape[0]):
        row = obstacles.boxes[j]
        drift = 0.0
        for corner in range(8):  # c + Σ_m ±h_m R[:, m], the signs from the corner's bits
            for a in range(3):
                x[a] = row[a]
                for m in range(3):
                    sign = 1.0 if (corner >> m) & 1 else -1.0
                    x[a] += row[3 + 3 * a + m] * sign * row[12 + m]
            drift = max(drift, _in_base_drift(x, quats, pos, speeds, h, com, c))
        _in_base_drift(row[:3], quats, pos, speeds, h, com, c)
        out.boxes[j, :3] = c
        for a in range(3):  # axes in the base frame: R0ᵀ R_box
            for b in range(3):
                v = 0.0
                for m in range(3):
                    v += R0[m, a] * row[3 + 3 * m + b]
                out.boxes[j, 3 + 3 * a + b] = v
        out.boxes[j, 12:15] = row[12:15]
        out.boxes[j, 15] = row[15] + drift + DRIFT_FLOOR


@njit(cache=True)
def edge_scene_of(scene: SceneArrays) -> SceneArrays:
    """A copy of `scene` whose obstacles (and their tree's spheres) a free-floating planner overwrites for
    each edge (`scene_in_base_into`)."""
    o = scene.obstacles
    t = scene.tree
    return SceneArrays(
        ShapeArrays(o.spheres.copy(), o.capsules.copy(), o.boxes.copy()),
        scene.body,
        scene.body_capsules,
        scene.self_pairs,
        scene.margin,
        scene.max_steps,
        scene.has_body,
        SphereTree(t.nodes.copy(), t.children, t.span, t.items),
    )


@njit(cache=True)
def scene_in_base_into(scene: SceneArrays, motion: EdgeMotion, com: FloatArray, out: SceneArrays) -> None:
    """`scene`'s obstacles as the base frame sees them along an edge whose base motion is `motion`
    (`obstacles_in_base_into` over the whole edge; G = `com`), written into `out`'s (from
    `edge_scene_of`), with their tree refitted around them."""
    h = 1.0 / motion.speeds.shape[0]
    obstacles_in_base_into(scene.obstacles, motion.quats, motion.pos, motion.speeds, h, com, out.obstacles)
    refit_tree_into(out.tree, out.obstacles)


@njit(cache=True)
def scene_at_pose_into(scene: SceneArrays, pose: FloatArray, out: SceneArrays) -> None:
    """`scene`'s obstacles as a base at `pose` (7,) sees them (grown by `DRIFT_FLOOR` only), into `out`'s."""
    quats = np.empty((1, 4))
    pos = np.empty((1, 3))
    quats[0, :] = pose[:4]
    pos[0, :] = pose[4:]
    none = np.empty((0, 2))  # no interval (a global array would be a read-only type: a second compile)
    obstacles_in_base_into(scene.obstacles, quats, pos, none, 0.0, pose[4:], out.obstacles)
    refit_tree_into(out.tree, out.obstacles)


def placed_joint_positions(arm: ArmArrays, Q: FloatArray, poses: FloatArray) -> FloatArray:
    """Joint positions and end-effector of K configurations Q (K, N) [rad] in Σ_I, each placed by its
    base pose (K, 7): (K, N+1, 3) [m]."""
    P = joint_positions_batch(arm, np.ascontiguousarray(Q, dtype=np.float64))
    out = np.empty_like(P)
    for k in range(P.shape[0]):
        place_points_into(np.ascontiguousarray(poses[k], dtype=np.float64), P[k], out[k])
    return out


def attitude_change(quat: FloatArray) -> float:
    """Rotation angle [rad] of an attitude quaternion (w, x, y, z) from the identity, in [0, π]."""
    q = np.asarray(quat, dtype=np.float64)
    return float(2.0 * np.arctan2(np.linalg.norm(q[1:4]), abs(q[0])))


def roll_pitch_yaw(quats: FloatArray) -> FloatArray:
    """Z-Y-X (yaw, pitch, roll) Euler angles of attitude quaternions (K, 4): (K, 3) ``[roll, pitch, yaw]``
    [rad], ``R = R_z(yaw) R_y(pitch) R_x(roll)`` (for plots and files; the code keeps quaternions)."""
    w, x, y, z = (np.atleast_2d(quats) / np.linalg.norm(np.atleast_2d(quats), axis=1, keepdims=True)).T
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=1)
