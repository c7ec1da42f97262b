"""Forward kinematics of a revolute chain, as compiled kernels over plain arrays.

The joint model (`core.joints`): ``T_{i-1,i} = O_i · RotZ(q_i)``, a fixed transform then a turn about
the joint frame's z axis, and the end-effector's fixed ``O_{N+1}``; a modified-DH row (Eq. 1-3) is one
such transform. Inputs: the arm record (`records.ArmArrays`: the rotations ``rot`` (N+1, 3, 3) and
translations ``trans`` (N+1, 3) [m] of the O_i) and ``q`` (N,) [rad]. Outputs are in the base frame (the
inertial frame Σ0 for a fixed base), metres.
``joint_positions`` has N + 1 rows: the origins of joints 1..N, then the end-effector, so that rows
i and i+1 are the ends of link i.
"""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.jit import njit
from spacearm_cli.core.records import ArmArrays


@njit(cache=True)
def step_joint(R: FloatArray, p: FloatArray, arm: ArmArrays, i: int, q: float) -> None:
    """In place: ``[R p] <- [R p] · O_i · RotZ(q)`` (`core.joints`), frame i−1 to frame i at angle q [rad];
    with i = N (no joint), pass q = 0 for the end-effector's fixed transform."""
    step_joint_arrays(R, p, arm.rot[i], arm.trans[i], np.cos(q), np.sin(q))


@njit(cache=True, inline="always")
def step_joint_arrays(
    R: FloatArray, p: FloatArray, rot: FloatArray, t: FloatArray, c: float, s: float
) -> None:
    """`step_joint` given the fixed transform's rotation (3, 3) and translation (3,) [m], and cos and sin
    of the angle: the inner helpers take plain arrays, since a record passed to a call that is not
    inlined is copied member by member."""
    for r in range(3):
        r0 = R[r, 0]
        r1 = R[r, 1]
        r2 = R[r, 2]
        p[r] += r0 * t[0] + r1 * t[1] + r2 * t[2]
        g0 = r0 * rot[0, 0] + r1 * rot[1, 0] + r2 * rot[2, 0]
        g1 = r0 * rot[0, 1] + r1 * rot[1, 1] + r2 * rot[2, 1]
        R[r, 2] = r0 * rot[0, 2] + r1 * rot[1, 2] + r2 * rot[2, 2]
        R[r, 0] = g0 * c + g1 * s
        R[r, 1] = g1 * c - g0 * s


@njit(cache=True, inline="always")
def sub3(a: FloatArray, b: FloatArray) -> tuple[float, float, float]:
    """The components of a − b for 3-vectors, as scalars (no array allocated in a hot loop)."""
    return a[0] - b[0], a[1] - b[1], a[2] - b[2]


@njit(cache=True)
def distance3(a: FloatArray, b: FloatArray) -> float:
    """Euclidean distance [m] between 3-vectors `a` and `b` (e.g. an end-effector and its target)."""
    return np.sqrt((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 + (a[2] - b[2]) ** 2)


@njit(cache=True, inline="always")
def frame_step(
    F: tuple[float, float, float, float, float, float, float, float, float, float, float, float],
    rot: FloatArray,
    t: FloatArray,
    c: float,
    s: float,
) -> tuple[float, float, float, float, float, float, float, float, float, float, float, float]:
    """A frame held in 12 scalars ``(R row-major, p)``, times ``O · RotZ`` (rotation `rot`, translation
    `t` [m], cos `c` and sin `s` of the angle): the same floating-point operations as `step_joint_arrays`,
    without an array in the hottest loops."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22, px, py, pz = F
    px += r00 * t[0] + r01 * t[1] + r02 * t[2]
    py += r10 * t[0] + r11 * t[1] + r12 * t[2]
    pz += r20 * t[0] + r21 * t[1] + r22 * t[2]
    a0 = r00 * rot[0, 0] + r01 * rot[1, 0] + r02 * rot[2, 0]
    a1 = r00 * rot[0, 1] + r01 * rot[1, 1] + r02 * rot[2, 1]
    a2 = r00 * rot[0, 2] + r01 * rot[1, 2] + r02 * rot[2, 2]
    b0 = r10 * rot[0, 0] + r11 * rot[1, 0] + r12 * rot[2, 0]
    b1 = r10 * rot[0, 1] + r11 * rot[1, 1] + r12 * rot[2, 1]
    b2 = r10 * rot[0, 2] + r11 * rot[1, 2] + r12 * rot[2, 2]
    e0 = r20 * rot[0, 0] + r21 * rot[1, 0] + r22 * rot[2, 0]
    e1 = r20 * rot[0, 1] + r21 * rot[1, 1] + r22 * rot[2, 1]
    e2 = r20 * rot[0, 2] + r21 * rot[1, 2] + r22 * rot[2, 2]
    return (
        a0 * c + a1 * s,
        a1 * c - a0 * s,
        a2,
        b0 * c + b1 * s,
        b1 * c - b0 * s,
        b2,
        e0 * c + e1 * s,
        e1 * c - e0 * s,
        e2,
        px,
        py,
        pz,
    )


IDENTITY_FRAME = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)


@njit(cache=True, inline="always")
def joint_positions_into(arm: ArmArrays, q: FloatArray, out: FloatArray) -> None:
    """Write joint origins 1..N and the end-effector, (N+1, 3) [m], into `out`.

    A hot kernel (every FABRIK operation), so the frame lives in scalars (no allocation).
    """
    n = arm.lengths.shape[0]
    F = IDENTITY_FRAME
    for i in range(n + 1):
        qi = q[i] if i < n else 0.0
        F = frame_step(F, arm.rot[i], arm.trans[i], np.cos(qi), np.sin(qi))
        out[i, 0] = F[9]
        out[i, 1] = F[10]
        out[i, 2] = F[11]


@njit(cache=True, inline="always")
def link_segments_into(arm: ArmArrays, q: FloatArray, segments: FloatArray) -> None:
    """Write each capsule's axis, its two end points (C, 2, 3) [m], into `segments` (base frame).

    The hottest kernel (every edge-check step): the frame lives in scalars (no allocation).
    """
    n = arm.lengths.shape[0]
    seg, span = arm.segments, arm.link_span
    F = IDENTITY_FRAME
    for i in range(n):
        F = frame_step(F, arm.rot[i], arm.trans[i], np.cos(q[i]), np.sin(q[i]))
        r00, r01, r02, r10, r11, r12, r20, r21, r22, px, py, pz = F
        for c in range(span[i], span[i + 1]):
            for e in range(2):
                x, y, z = seg[c, e, 0], seg[c, e, 1], seg[c, e, 2]
                segments[c, e, 0] = px + r00 * x + r01 * y + r02 * z
                segments[c, e, 1] = py + r10 * x + r11 * y + r12 * z
                segments[c, e, 2] = pz + r20 * x + r21 * y + r22 * z


@njit(cache=True)
def joint_positions(arm: ArmArrays, q: FloatArray) -> FloatArray:
    """Joint origins 1..N and the end-effector position, (N+1, 3) [m], in the base frame."""
    out = np.empty((arm.lengths.shape[0] + 1, 3))
    joint_positions_into(arm, q, out)
    return out


@njit(cache=True)
def link_segments(arm: ArmArrays, q: FloatArray) -> FloatArray:
    """Each capsule's axis, its two end points (C, 2, 3) [m], in the base frame."""
    segments = np.empty((arm.radii.shape[0], 2, 3))
    link_segments_into(arm, q, segments)
    return segments


@njit(cache=True)
def joint_positions_batch(arm: ArmArrays, Q: FloatArray) -> FloatArray:
    """Batched `joint_positions`: Q (K, N) [rad] -> (K, N+1, 3) [m], one compiled loop over K."""
    k = Q.shape[0]
    out = np.empty((k, arm.lengths.shape[0] + 1, 3))
    for j in range(k):
        joint_positions_into(arm, Q[j], out[j])
    return out


@njit(cache=True)
def link_segments_batch(arm: ArmArrays, Q: FloatArray) -> FloatArray:
    """Batched `link_segments`: Q (K, N) [rad] -> (K, C, 2, 3) [m]."""
    k = Q.shape[0]
    out = np.empty((k, arm.radii.shape[0], 2, 3))
    for j in range(k):
        link_segments_into(arm, Q[j], out[j])
    return out


@njit(cache=True, inline="always")
def axes_and_positions_into(arm: ArmArrays, q: FloatArray, z_out: FloatArray, p_out: FloatArray) -> None:
    """Write joint axes z_i (N, 3) (unit, base frame) and positions (N+1, 3) [m].

    Joint i turns about the z axis of its own frame Σi, through its origin p_i (`core.joints`).
    """
    n = arm.lengths.shape[0]
    F = IDENTITY_FRAME
    for i in range(n + 1):
        qi = q[i] if i < n else 0.0
        F = frame_step(F, arm.rot[i], arm.trans[i], np.cos(qi), np.sin(qi))
        if i < n:
            z_out[i, 0] = F[2]
            z_out[i, 1] = F[5]
            z_out[i, 2] = F[8]
        p_out[i, 0] = F[9]
        p_out[i, 1] = F[10]
        p_out[i, 2] = F[11]


@njit(cache=True)
def fk_frames(arm: ArmArrays, q: FloatArray) -> FloatArray:
    """Homogeneous transforms ``T_base_i`` of frames 1..N and ``T_base_E``, (N+1, 4, 4) (Eq. 3)."""
    n = arm.lengths.shape[0]
    out = np.zeros((n + 1, 4, 4))
    F = IDENTITY_FRAME
    for i in range(n + 1):
        qi = q[i] if i < n else 0.0
        F = frame_step(F, arm.rot[i], arm.trans[i], np.cos(qi), np.sin(qi))
        for r in range(3):
            for c in range(3):
                out[i, r, c] = F[3 * r + c]
            out[i, r, 3] = F[9 + r]
        out[i, 3, 3] = 1.0
    return out


@njit(cache=True, inline="always")
def position_jacobian_into(
    arm: ArmArrays, q: FloatArray, z: FloatArray, p: FloatArray, J_out: FloatArray
) -> None:
    """Write the end-effector position Jacobian (3, N) [m/rad]; `z`, `p` are scratch (N,3), (N+1,3).

    Column i is ``z_i × (p_E − p_i)``: the velocity of the end-effector per unit rate of joint i.
    """
    n = arm.lengths.shape[0]
    axes_and_positions_into(arm, q, z, p)
    for i in range(n):
        rx = p[n, 0] - p[i, 0]
        ry = p[n, 1] - p[i, 1]
        rz = p[n, 2] - p[i, 2]
        J_out[0, i] = z[i, 1] * rz - z[i, 2] * ry
        J_out[1, i] = z[i, 2] * rx - z[i, 0] * rz
        J_out[2, i] = z[i, 0] * ry - z[i, 1] * rx


@njit(cache=True)
def position_jacobian(arm: ArmArrays, q: FloatArray) -> FloatArray:
    """End-effector position Jacobian d p_E / d q, (3, N) [m/rad], in the base frame."""
    n = arm.lengths.shape[0]
    J = np.empty((3, n))
    position_jacobian_into(arm, q, np.empty((n, 3)), np.empty((n + 1, 3)), J)
    return J
