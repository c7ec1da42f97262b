"""Forward kinematics of a modified-DH revolute chain, as compiled kernels over plain arrays.

Conventions (Eq. 1-3 of the paper, Craig's modified DH):
``T_{i-1,i} = RotX(alpha_{i-1}) · TransX(a_{i-1}) · RotZ(theta_i) · TransZ(d_i)`` with
``theta_i = dh[i, 3] + q[i]``; the fixed end-effector row ``ee`` is one more such transform.

Inputs: the arm record (`records.ArmArrays`: ``dh`` (N, 4) rows ``[a [m], alpha [rad], d [m],
theta_offset [rad]]`` and ``ee`` (4,)) and ``q`` (N,) [rad]. Outputs are in the base frame (the inertial
frame Σ0 for a fixed base), metres.
``joint_positions`` has N + 1 rows: the origins of joints 1..N, then the end-effector, so that rows
i and i+1 are the ends of link i.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.records import ArmArrays


@njit(cache=True)
def step_frame_cs(
    R: FloatArray, p: FloatArray, a: float, ca: float, sa: float, d: float, theta: float
) -> None:
    """In place: ``[R p] <- [R p] · RotX(alpha) TransX(a) RotZ(theta) TransZ(d)``, given cos/sin(alpha)."""
    ct = np.cos(theta)
    st = np.sin(theta)
    # Translation of the step, in the parent frame: (a, -d sin(alpha), d cos(alpha)).
    tx = a
    ty = -d * sa
    tz = d * ca
    for r in range(3):
        r0 = R[r, 0]
        r1 = R[r, 1]
        r2 = R[r, 2]
        p[r] += r0 * tx + r1 * ty + r2 * tz
        # Rotation of the step: RotX(alpha) · RotZ(theta).
        R[r, 0] = r0 * ct + r1 * st * ca + r2 * st * sa
        R[r, 1] = -r0 * st + r1 * ct * ca + r2 * ct * sa
        R[r, 2] = -r1 * sa + r2 * ca


@njit(cache=True)
def _step_frame(R: FloatArray, p: FloatArray, a: float, alpha: float, d: float, theta: float) -> None:
    """In place: ``[R p] <- [R p] · RotX(alpha) TransX(a) RotZ(theta) TransZ(d)``."""
    step_frame_cs(R, p, a, np.cos(alpha), np.sin(alpha), d, theta)


@njit(cache=True, inline="always")
def sub3(a: FloatArray, b: FloatArray) -> tuple[float, float, float]:
    """The components of a − b for 3-vectors, as scalars (no array allocated in a hot loop)."""
    return a[0] - b[0], a[1] - b[1], a[2] - b[2]


@njit(cache=True)
def distance3(a: FloatArray, b: FloatArray) -> float:
    """Euclidean distance [m] between 3-vectors `a` and `b` (e.g. an end-effector and its target)."""
    return np.sqrt((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 + (a[2] - b[2]) ** 2)


@njit(cache=True, inline="always")
def joint_positions_into(arm: ArmArrays, q: FloatArray, out: FloatArray) -> None:
    """Write joint origins 1..N and the end-effector, (N+1, 3) [m], into `out`.

    The hottest kernel (every edge-check step, every FABRIK operation), so the frame lives in scalars
    (no allocation); each step is `step_frame_cs` written out, with the same floating-point operations.
    """
    dh, ee = arm.dh, arm.ee
    n = dh.shape[0]
    r00, r01, r02 = 1.0, 0.0, 0.0
    r10, r11, r12 = 0.0, 1.0, 0.0
    r20, r21, r22 = 0.0, 0.0, 1.0
    px, py, pz = 0.0, 0.0, 0.0
    for i in range(n + 1):
        if i < n:
            a, alpha, d, theta = dh[i, 0], dh[i, 1], dh[i, 2], dh[i, 3] + q[i]
        else:
            a, alpha, d, theta = ee[0], ee[1], ee[2], ee[3]
        ca = np.cos(alpha)
        sa = np.sin(alpha)
        ct = np.cos(theta)
        st = np.sin(theta)
        ty = -d * sa
        tz = d * ca
        px += r00 * a + r01 * ty + r02 * tz
        py += r10 * a + r11 * ty + r12 * tz
        pz += r20 * a + r21 * ty + r22 * tz
        r00, r01, r02 = (
            r00 * ct + r01 * st * ca + r02 * st * sa,
            -r00 * st + r01 * ct * ca + r02 * ct * sa,
            -r01 * sa + r02 * ca,
        )
        r10, r11, r12 = (
            r10 * ct + r11 * st * ca + r12 * st * sa,
            -r10 * st + r11 * ct * ca + r12 * ct * sa,
            -r11 * sa + r12 * ca,
        )
        r20, r21, r22 = (
            r20 * ct + r21 * st * ca + r22 * st * sa,
            -r20 * st + r21 * ct * ca + r22 * ct * sa,
            -r21 * sa + r22 * ca,
        )
        out[i, 0] = px
        out[i, 1] = py
        out[i, 2] = pz


@njit(cache=True)
def joint_positions(arm: ArmArrays, q: FloatArray) -> FloatArray:
    """Joint origins 1..N and the end-effector position, (N+1, 3) [m], in the base frame."""
    out = np.empty((arm.dh.shape[0] + 1, 3))
    joint_positions_into(arm, q, out)
    return out


@njit(cache=True)
def joint_positions_batch(arm: ArmArrays, Q: FloatArray) -> FloatArray:
    """Batched `joint_positions`: Q (K, N) [rad] -> (K, N+1, 3) [m], one compiled loop over K."""
    k = Q.shape[0]
    out = np.empty((k, arm.dh.shape[0] + 1, 3))
    for j in range(k):
        joint_positions_into(arm, Q[j], out[j])
    return out


@njit(cache=True, inline="always")
def axes_and_positions_into(arm: ArmArrays, q: FloatArray, z_out: FloatArray, p_out: FloatArray) -> None:
    """Write joint axes z_i (N, 3) (unit, base frame) and positions (N+1, 3) [m].

    Joint i turns about the z axis of its own frame Σi, through its origin p_i (modified DH).
    """
    dh, ee = arm.dh, arm.ee
    n = dh.shape[0]
    R = np.eye(3)
    p = np.zeros(3)
    for i in range(n):
        _step_frame(R, p, dh[i, 0], dh[i, 1], dh[i, 2], dh[i, 3] + q[i])
        for r in range(3):
            z_out[i, r] = R[r, 2]
            p_out[i, r] = p[r]
    _step_frame(R, p, ee[0], ee[1], ee[2], ee[3])
    for r in range(3):
        p_out[n, r] = p[r]


@njit(cache=True)
def fk_frames(arm: ArmArrays, q: FloatArray) -> FloatArray:
    """Homogeneous transforms ``T_base_i`` of frames 1..N and ``T_base_E``, (N+1, 4, 4) (Eq. 3)."""
    dh, ee = arm.dh, arm.ee
    n = dh.shape[0]
    out = np.zeros((n + 1, 4, 4))
    R = np.eye(3)
    p = np.zeros(3)
    for i in range(n + 1):
        if i < n:
            _step_frame(R, p, dh[i, 0], dh[i, 1], dh[i, 2], dh[i, 3] + q[i])
        else:
            _step_frame(R, p, ee[0], ee[1], ee[2], ee[3])
        out[i, :3, :3] = R
        out[i, :3, 3] = p
        out[i, 3, 3] = 1.0
    return out


@njit(cache=True, inline="always")
def position_jacobian_into(
    arm: ArmArrays, q: FloatArray, z: FloatArray, p: FloatArray, J_out: FloatArray
) -> None:
    """Write the end-effector position Jacobian (3, N) [m/rad]; `z`, `p` are scratch (N,3), (N+1,3).

    Column i is ``z_i × (p_E − p_i)``: the velocity of the end-effector per unit rate of joint i.
    """
    n = arm.dh.shape[0]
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
    n = arm.dh.shape[0]
    J = np.empty((3, n))
    position_jacobian_into(arm, q, np.empty((n, 3)), np.empty((n + 1, 3)), J)
    return J
