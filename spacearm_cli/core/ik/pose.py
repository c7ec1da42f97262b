"""Full-pose targets: the end-effector frame's error and damped least squares on position and orientation.

A pose target is a position p_t [m] and a rotation R_t (base frame). The end-effector frame is the last
frame of the chain, ΣE (`core.joints`). Its orientation error is the rotation vector ω (base frame) with
``exp([ω]×) R_E = R_t``; its norm is the angle between the two frames, in [0, π] [rad], which is what
a pose target's angular tolerance bounds.

The 6-D damped least squares stacks the position Jacobian over the orientation one (column i: z_i, the
joint's axis), the orientation rows scaled by a length ℓ [m] so that both parts of the error share a unit:
``Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e`` with ``e = [p_t − p_E; ℓ ω]`` and ``J = [J_p; ℓ J_ω]``. As in the position
solver (`ik.dls`), the error is clamped before each step (its position part to `max_error_step` [m], its
angle to `_MAX_ANGLE_STEP` [rad]), and each step is clamped to the joint limits (Eq. 17).
"""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.ik.ccd import _constrained_angle
from spacearm_cli.core.ik.dls import DEFAULT_DAMPING, DEFAULT_MAX_ERROR_STEP
from spacearm_cli.core.ik.fabrik_paper import base_frame_into
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import step_joint_arrays
from spacearm_cli.core.records import ArmArrays

_MAX_ANGLE_STEP = 0.5  # [rad]: the largest orientation error one step asks for
CONNECT_ANGLE_AIM = 1e-5  # [rad]: what a goal connection's 6-D solve aims at (inside any tolerance)


@njit(cache=True)
def end_frame_into(arm: ArmArrays, q: FloatArray, z: FloatArray, p: FloatArray, R: FloatArray) -> None:
    """Joint axes z (N, 3), joint origins and end-effector p (N+1, 3) [m], and the end-effector
    rotation R (3, 3), all in the base frame, at q (N,) [rad]."""
    n = arm.lengths.shape[0]
    o = np.empty(3)
    base_frame_into(R, o)
    for i in range(n + 1):
        c, s = (np.cos(q[i]), np.sin(q[i])) if i < n else (1.0, 0.0)
        step_joint_arrays(R, o, arm.rot[i], arm.trans[i], c, s)
        if i < n:
            for r in range(3):
                z[i, r] = R[r, 2]
        for r in range(3):
            p[i, r] = o[r]


@njit(cache=True)
def rotation_vector(R_from: FloatArray, R_to: FloatArray, out: FloatArray) -> float:
    """The rotation vector ω (3,) into `out` with ``exp([ω]×) R_from = R_to`` (base frame), and its norm,
    the angle between the frames [rad] in [0, π]: from the quaternion of ``R_to R_fromᵀ`` (Shepperd's
    method, accurate at every angle)."""
    m = np.empty((3, 3))
    for a in range(3):
        for b in range(3):
            m[a, b] = R_to[a, 0] * R_from[b, 0] + R_to[a, 1] * R_from[b, 1] + R_to[a, 2] * R_from[b, 2]
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr >= m[0, 0] and tr >= m[1, 1] and tr >= m[2, 2]:
        w = 0.5 * np.sqrt(max(1.0 + tr, 0.0))
        x, y, zq = (m[2, 1] - m[1, 2]) / (4 * w), (m[0, 2] - m[2, 0]) / (4 * w), (m[1, 0] - m[0, 1]) / (4 * w)
    elif m[0, 0] >= m[1, 1] and m[0, 0] >= m[2, 2]:
        x = 0.5 * np.sqrt(max(1.0 + 2 * m[0, 0] - tr, 0.0))
        w, y, zq = (m[2, 1] - m[1, 2]) / (4 * x), (m[0, 1] + m[1, 0]) / (4 * x), (m[0, 2] + m[2, 0]) / (4 * x)
    elif m[1, 1] >= m[2, 2]:
        y = 0.5 * np.sqrt(max(1.0 + 2 * m[1, 1] - tr, 0.0))
        w, x, zq = (m[0, 2] - m[2, 0]) / (4 * y), (m[0, 1] + m[1, 0]) / (4 * y), (m[1, 2] + m[2, 1]) / (4 * y)
    else:
        zq = 0.5 * np.sqrt(max(1.0 + 2 * m[2, 2] - tr, 0.0))
        w, x, y = (
            (m[1, 0] - m[0, 1]) / (4 * zq),
            (m[0, 2] + m[2, 0]) / (4 * zq),
            (m[1, 2] + m[2, 1]) / (4 * zq),
        )
    if w < 0.0:  # the shorter way round
        w, x, y, zq = -w, -x, -y, -zq
    v = np.sqrt(x * x + y * y + zq * zq)
    angle = 2.0 * np.arctan2(v, w)
    k = angle / v if v > 0.0 else 2.0  # ω = angle · axis; for a tiny angle, 2 (x, y, z)
    out[0], out[1], out[2] = k * x, k * y, k * zq
    return angle


@njit(cache=True)
def _cholesky_solve(A: FloatArray, b: FloatArray, x: FloatArray) -> None:
    """x = A⁻¹ b for a symmetric positive-definite A (m, m) (damped, so the factor exists); A is
    overwritten by its Cholesky factor."""
    m = A.shape[0]
    for j in range(m):
        d = A[j, j]
        for k in range(j):
            d -= A[j, k] * A[j, k]
        d = np.sqrt(d)
        A[j, j] = d
        for i in range(j + 1, m):
            s = A[i, j]
            for k in range(j):
                s -= A[i, k] * A[j, k]
            A[i, j] = s / d
    for i in range(m):  # L y = b
        s = b[i]
        for k in range(i):
            s -= A[i, k] * x[k]
        x[i] = s / A[i, i]
    for i in range(m - 1, -1, -1):  # Lᵀ x = y
        s = x[i]
        for k in range(i + 1, m):
            s -= A[k, i] * x[k]
        x[i] = s / A[i, i]


@njit(cache=True)
def pose_errors(
    arm: ArmArrays, q: FloatArray, target: FloatArray, rotation: FloatArray
) -> tuple[float, float]:
    """(position error [m], angle error [rad]) of configuration q against the pose (target, rotation)."""
    n = arm.lengths.shape[0]
    z, p, R, e = _pose_scratch(n)
    end_frame_into(arm, q, z, p, R)
    return _pose_error_into(p, R, n, target, rotation, 1.0, e)


@njit(cache=True)
def _pose_error_into(
    p: FloatArray,
    R: FloatArray,
    n: int,
    target: FloatArray,
    rotation: FloatArray,
    length: float,
    e: FloatArray,
) -> tuple[float, float]:
    """e (6,) <- ``[p_t − p_E; ℓ ω]`` (`p` the positions, p[n] the end-effector's, `R` its rotation);
    returns (position error [m], angle [rad])."""
    w = np.empty(3)
    angle = rotation_vector(R, rotation, w)
    for r in range(3):
        e[r] = target[r] - p[n, r]
        e[3 + r] = length * w[r]
    return np.sqrt(e[0] ** 2 + e[1] ** 2 + e[2] ** 2), angle


@njit(cache=True, inline="always")
def _pose_scratch(n: int) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Scratch of a full-pose solve on N joints: z (N, 3), p (N+1, 3) [m], R (3, 3), e (6,); inlined
    (called, it made the 6-D JT 30 % slower)."""
    return np.empty((n, 3)), np.empty((n + 1, 3)), np.empty((3, 3)), np.empty(6)


@njit(cache=True)
def _clamp_scale(err: float, angle: float) -> float:
    """The factor that clamps an error to `DEFAULT_MAX_ERROR_STEP` [m] and `_MAX_ANGLE_STEP` [rad]."""
    scale = 1.0
    if err > DEFAULT_MAX_ERROR_STEP:
        scale = DEFAULT_MAX_ERROR_STEP / err
    if angle > _MAX_ANGLE_STEP:
        scale = min(scale, _MAX_ANGLE_STEP / angle)
    return scale


@njit(cache=True)
def _pose_jacobian_into(z: FloatArray, p: FloatArray, n: int, length: float, J: FloatArray) -> None:
    """J (6, N) <- the position Jacobian (column i: ``z_i × (p_E − p_i)``) over ℓ times the orientation
    one (column i: z_i), from the axes z (N, 3) and positions p (N+1, 3) [m]."""
    for i in range(n):
        rx, ry, rz = p[n, 0] - p[i, 0], p[n, 1] - p[i, 1], p[n, 2] - p[i, 2]
        J[0, i] = z[i, 1] * rz - z[i, 2] * ry
        J[1, i] = z[i, 2] * rx - z[i, 0] * rz
        J[2, i] = z[i, 0] * ry - z[i, 1] * rx
        J[3, i] = length * z[i, 0]
        J[4, i] = length * z[i, 1]
        J[5, i] = length * z[i, 2]


@njit(cache=True)
def dls_pose_solve_into(
    arm: ArmArrays,
    q: FloatArray,
    target: FloatArray,
    rotation: FloatArray,
    max_iters: int,
    tol: float,
    angular_tol: float,
    length: float,
    errors_out: FloatArray,
) -> tuple[int, float, float]:
    """Iterate 6-D DLS in place on q (N,) [rad] until the end-effector is within `tol` [m] of `target`
    (3,) and within `angular_tol` [rad] of `rotation` (3, 3), or `max_iters` iterations.

    `length` is ℓ [m], the scale of the orientation rows (see the module docstring). `errors_out` (>=
    max_iters,) receives each iteration's position error [m]. Returns (iterations used, final position
    error [m], final angle error [rad]).
    """
    lo, hi = arm.lo, arm.hi
    n = arm.lengths.shape[0]
    z, p, R, e = _pose_scratch(n)
    J = np.empty((6, n))
    A = np.empty((6, 6))
    y = np.empty(6)
    lam2 = DEFAULT_DAMPING * DEFAULT_DAMPING
    end_frame_into(arm, q, z, p, R)
    err, angle = _pose_error_into(p, R, n, target, rotation, length, e)
    it = 0
    while it < max_iters and (err > tol or angle > angular_tol):
        scale = _clamp_scale(err, angle)
        for a in range(6):
            e[a] *= scale
        _pose_jacobian_into(z, p, n, length, J)
        for a in range(6):
            for b in range(6):
                acc = 0.0
                for k in range(n):
                    acc += J[a, k] * J[b, k]
                A[a, b] = acc + (lam2 if a == b else 0.0)
        _cholesky_solve(A, e, y)
        for k in range(n):
            dq = 0.0
            for a in range(6):
                dq += J[a, k] * y[a]
            q[k] = min(max(q[k] + dq, lo[k]), hi[k])
        end_frame_into(arm, q, z, p, R)
        err, angle = _pose_error_into(p, R, n, target, rotation, length, e)
        errors_out[it] = err
        it += 1
    return it, err, angle


@njit(cache=True)
def jt_pose_solve_into(
    arm: ArmArrays,
    q: FloatArray,
    target: FloatArray,
    rotation: FloatArray,
    max_iters: int,
    tol: float,
    angular_tol: float,
    length: float,
    errors_out: FloatArray,
) -> tuple[int, float, float]:
    """The Jacobian transpose (`ik.jt`) on the pose: ``Δq = α Jᵀ e`` with the 6-D error and Jacobian of
    the module docstring, Buss's ``α = |Jᵀ e|² / |J Jᵀ e|²``, the same error clamps as the 6-D DLS, each
    joint's step capped at 0.5 rad, and a step kept only if it lowers ``|e|`` (else α is halved, up to 30
    times; a stationary point ends the solve). Arguments and returns as `dls_pose_solve_into`."""
    lo, hi = arm.lo, arm.hi
    n = arm.lengths.shape[0]
    z, p, R, e = _pose_scratch(n)
    J = np.empty((6, n))
    g = np.empty(n)
    qt = np.empty(n)
    end_frame_into(arm, q, z, p, R)
    err, angle = _pose_error_into(p, R, n, target, rotation, length, e)
    size = np.sqrt(err * err + (length * angle) ** 2)
    it = 0
    while it < max_iters and (err > tol or angle > angular_tol):
        scale = _clamp_scale(err, angle)
        _pose_jacobian_into(z, p, n, length, J)
        num = 0.0
        g_max = 0.0
        for k in range(n):  # g = Jᵀ e, the descent direction
            acc = 0.0
            for a in range(6):
                acc += J[a, k] * e[a] * scale
            g[k] = acc
            num += acc * acc
            g_max = max(g_max, abs(acc))
        den = 0.0
        for a in range(6):  # |J g|² = |J Jᵀ e|²
            acc = 0.0
            for k in range(n):
                acc += J[a, k] * g[k]
            den += acc * acc
        if not (num > 0.0 and den > 0.0):
            break
        alpha = min(num / den, 0.5 / g_max)
        accepted = False
        for _ in range(31):
            for k in range(n):
                qt[k] = min(max(q[k] + alpha * g[k], lo[k]), hi[k])
            end_frame_into(arm, qt, z, p, R)
            err_t, angle_t = _pose_error_into(p, R, n, target, rotation, length, e)
            size_t = np.sqrt(err_t * err_t + (length * angle_t) ** 2)
            if size_t < size:
                accepted = True
                break
            alpha *= 0.5
        if not accepted:
            end_frame_into(arm, q, z, p, R)
            err, angle = _pose_error_into(p, R, n, target, rotation, length, e)
            break
        for k in range(n):
            q[k] = qt[k]
        err, angle, size = err_t, angle_t, size_t
        errors_out[it] = err
        it += 1
    return it, err, angle


@njit(cache=True)
def ccd_pose_solve_into(
    arm: ArmArrays,
    q: FloatArray,
    target: FloatArray,
    rotation: FloatArray,
    max_iters: int,
    tol: float,
    angular_tol: float,
    length: float,
    errors_out: FloatArray,
) -> tuple[int, float, float]:
    """Cyclic coordinate descent (`ik.ccd`) on the pose, one sweep base to tip per iteration: joint i
    turns by the angle that minimises ``|p_E − p_t|² + ℓ² Σ_k |R_E e_k − R_t e_k|²`` over its own angle
    (Wang & Chen's weighted position and orientation objective). Both terms are ``C + A cos θ + B sin θ``
    in the turn θ about z_i, so the best turn is ``atan2(B, A)``, clamped to the limits as in `ik.ccd`;
    no turn raises the objective. Arguments and returns as `dls_pose_solve_into`."""
    lo, hi = arm.lo, arm.hi
    n = arm.lengths.shape[0]
    z, p, R, e = _pose_scratch(n)
    w2 = length * length
    end_frame_into(arm, q, z, p, R)
    err, angle = _pose_error_into(p, R, n, target, rotation, length, e)
    it = 0
    while it < max_iters and (err > tol or angle > angular_tol):
        for i in range(n):
            if i > 0:
                end_frame_into(arm, q, z, p, R)
            zx, zy, zz = z[i, 0], z[i, 1], z[i, 2]
            A = 0.0
            B = 0.0
            # Position: maximise u(θ)·v, u = p_E − p_i, v = p_t − p_i.
            x = (p[n, 0] - p[i, 0], p[n, 1] - p[i, 1], p[n, 2] - p[i, 2])
            y = (target[0] - p[i, 0], target[1] - p[i, 1], target[2] - p[i, 2])
            along = x[0] * zx + x[1] * zy + x[2] * zz
            A += (x[0] - along * zx) * y[0] + (x[1] - along * zy) * y[1] + (x[2] - along * zz) * y[2]
            cx, cy, cz = zy * x[2] - zz * x[1], zz * x[0] - zx * x[2], zx * x[1] - zy * x[0]
            B += cx * y[0] + cy * y[1] + cz * y[2]
            # Orientation: maximise Σ_k (R_E e_k)(θ) · (R_t e_k).
            for k in range(3):
                x = (R[0, k], R[1, k], R[2, k])
                y = (rotation[0, k], rotation[1, k], rotation[2, k])
                along = x[0] * zx + x[1] * zy + x[2] * zz
                A += w2 * (
                    (x[0] - along * zx) * y[0] + (x[1] - along * zy) * y[1] + (x[2] - along * zz) * y[2]
                )
                cx, cy, cz = zy * x[2] - zz * x[1], zz * x[0] - zx * x[2], zx * x[1] - zy * x[0]
                B += w2 * (cx * y[0] + cy * y[1] + cz * y[2])
            if A * A + B * B == 0.0:
                continue
            q[i] = _constrained_angle(q[i], np.arctan2(B, A), lo[i], hi[i])
        end_frame_into(arm, q, z, p, R)
        err, angle = _pose_error_into(p, R, n, target, rotation, length, e)
        errors_out[it] = err
        it += 1
    return it, err, angle
