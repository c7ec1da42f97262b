"""Free-floating base: momentum matrices, the base's reaction to joint motion, and its integration.

The paper's Eq. 5-7 and 13-14 (Xie et al. 2020): with no external force or torque and zero initial
momentum, a motion of the arm's joints makes the spacecraft translate and turn so that the system's total
linear and angular momentum stay zero.

Frames and conventions
----------------------
- Σ_I, the inertial frame. The paper puts it at the spacecraft's centre of mass at t = 0 with the base
  frame coinciding with it (Σ_b(0) = Σ_0), i.e. identity attitude and ``r_b = 0`` when ``c_b = 0``.
- Σ_b, the base frame: the frame where the arm's DH chain starts (the DH "frame 0"). Its pose in Σ_I is
  ``(R_b, r_b)``: a point with base-frame coordinates ``x`` is at ``R_b x + r_b`` in Σ_I.
- Attitude as a unit quaternion ``(w, x, y, z)`` (scalar first, Hamilton product): ``R_b = R(quat)``
  rotates base-frame vectors into the inertial frame (``v_I = R_b v_b``); it is ``^I R_b``.
- Bodies: body 0 is the spacecraft (mass ``m_b``, centre of mass ``c_b`` in Σ_b, inertia ``I_b`` about
  its centre of mass in Σ_b axes); body k = 1..N is link k, rigidly attached to DH frame k (the link
  between joint k and joint k+1; link N ends at the end-effector), with mass ``m_k``, centre of mass
  ``r_k`` in frame k and inertia ``I_k`` about it in frame-k axes.
- Base twist ``x_dot_b = [v_b; ω_b]`` (6,): ``v_b`` the velocity of the base-frame *origin* and ``ω_b``
  the base's angular velocity, both in inertial coordinates [m/s, rad/s]. Joint rates ``q̇`` (N,) [rad/s].
- Momentum reference point: the angular momentum ``L`` in ``[P; L]`` is taken about the **base-frame
  origin** ``r_b`` (a moving point), in inertial axes. Then H_b is the spatial inertia of the system locked
  rigid at its current configuration, which is symmetric positive definite, and Eq. 7 holds as written:
  with P = 0 the angular momentum is the same about every point (``L_A = L_O − r_A × P``), so
  ``[P; L_{r_b}] = 0`` is exactly the paper's zero linear and angular momentum condition about the inertial
  origin (or about the system's centre of mass).

Derivation (Eq. 6)
------------------
With ``ρ_k = R_b c_k`` the offset (inertial axes) of body k's centre of mass from the base origin, where
``c_k = p_k + R_k r_k`` (frame k's pose ``(R_k, p_k)`` in Σ_b from forward kinematics) and ``c_0 = c_b``:
body k's centre of mass moves at ``v_k = v_b + ω_b × ρ_k + Σ_{j<=k} ẑ_j × (ρ_k − π_j) q̇_j`` and turns at
``ω_k = ω_b + Σ_{j<=k} ẑ_j q̇_j``, with ``ẑ_j = R_b z_j`` and ``π_j = R_b p_j`` joint j's axis and origin.
Summing ``P = Σ m_k v_k`` and ``L = Σ (Ĩ_k ω_k + m_k ρ_k × v_k)`` (``Ĩ_k`` body k's inertia in inertial
axes) and collecting the terms in ``[v_b; ω_b]`` and ``q̇`` gives, with ``M`` the total mass,
``ρ_G = Σ m_k ρ_k / M`` and ``S(x)`` the cross-product matrix::

    H_b = [[ M E,        −M S(ρ_G)                            ],
           [ M S(ρ_G),   Σ_k (Ĩ_k + m_k S(ρ_k)ᵀ S(ρ_k))       ]]              (6, 6)

    H_bm[:, j] = [ ẑ_j × (C_j − M_j π_j) ;  J_j ẑ_j − C_j × (ẑ_j × π_j) ]    (6,) per joint j

where ``M_j``, ``C_j = Σ_{k>=j} m_k ρ_k`` and ``J_j = Σ_{k>=j} (Ĩ_k + m_k S(ρ_k)ᵀ S(ρ_k))`` are summed over
the links outboard of joint j (links j..N, which joint j carries). The base position ``r_b`` does not enter.
Every term is ``R_b`` times its base-axes counterpart, so the matrices are computed in Σ_b axes and rotated.

Eq. 7 then gives the base twist ``x_dot_b = −H_b⁻¹ H_bm q̇``. Along a straight joint-space edge
``q(s) = q0 + s (q1 − q0)`` the base twist per unit s is a function of s alone in base axes, so the base
pose obeys ``d quat/ds = ½ quat ⊗ (0, ω_b^b(s))`` and ``d r_b/ds = R(quat) v_b^b(s)``, integrated here by
the classical fixed-step RK4 (quaternion renormalised after each step). The base placement of Eq. 13-14
(obstacles fixed in Σ_I, arm placed by the base pose) uses the integrated ``(quat, r_b)``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.floating.bounds import edge_bounds, interval_speeds_into
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import IDENTITY_FRAME, frame_step
from spacearm_cli.core.records import ArmArrays, BaseArrays, EdgeMotion

# The compiled kernels write the small matrix products out: no BLAS call per 3x3 or 6x6 product, and
# one fixed order of floating-point operations. An edge's integration evaluates the momentum matrices
# 2·steps + 1 times, so their scratch is allocated once per edge (`MomentumWork`), not per evaluation.


class MomentumWork(NamedTuple):
    """Scratch of the momentum kernels for an N-joint arm (`momentum_work`): the link frames (N, 12) as
    rows of (R row-major, p), the joint configuration of an edge node (N,), and the Cholesky factor
    (6, 6) and vector (6,) of the general solve."""

    frames: FloatArray
    q: FloatArray
    L: FloatArray
    y: FloatArray


@njit(cache=True)
def momentum_work(n: int) -> MomentumWork:
    """Scratch for the momentum kernels of an N-joint arm."""
    return MomentumWork(np.empty((n, 12)), np.empty(n), np.empty((6, 6)), np.empty(6))


# A 3 x 3 matrix held in scalars, row-major (no allocation in the hottest loop).
Mat3 = tuple[float, float, float, float, float, float, float, float, float]


@njit(cache=True, inline="always")
def _mat_mul3(a: Mat3, b: Mat3) -> Mat3:
    """A B of two 3 x 3 matrices held as row-major 9-tuples, each entry summed as ``0 + Σ_e`` in e order
    (the operations of a loop accumulating from zero)."""
    return (
        0.0 + a[0] * b[0] + a[1] * b[3] + a[2] * b[6],
        0.0 + a[0] * b[1] + a[1] * b[4] + a[2] * b[7],
        0.0 + a[0] * b[2] + a[1] * b[5] + a[2] * b[8],
        0.0 + a[3] * b[0] + a[4] * b[3] + a[5] * b[6],
        0.0 + a[3] * b[1] + a[4] * b[4] + a[5] * b[7],
        0.0 + a[3] * b[2] + a[4] * b[5] + a[5] * b[8],
        0.0 + a[6] * b[0] + a[7] * b[3] + a[8] * b[6],
        0.0 + a[6] * b[1] + a[7] * b[4] + a[8] * b[7],
        0.0 + a[6] * b[2] + a[7] * b[5] + a[8] * b[8],
    )


@njit(cache=True, inline="always")
def _mat_mul3_bt(a: Mat3, b: Mat3) -> Mat3:
    """A Bᵀ of two row-major 9-tuples, summed as `_mat_mul3` does."""
    return _mat_mul3(a, (b[0], b[3], b[6], b[1], b[4], b[7], b[2], b[5], b[8]))


@njit(cache=True)
def momentum_base_axes_into(
    arm: ArmArrays, base: BaseArrays, q: FloatArray, H_b: FloatArray, H_bm: FloatArray, work: MomentumWork
) -> None:
    """Write H_b (6, 6) and H_bm (6, N) in base axes (Eq. 6); loops over links from the tip inwards.

    The hottest kernel of a free-floating plan (2·steps + 1 evaluations per edge): it allocates nothing
    (`work`, from `momentum_work`, holds the frames) and keeps the outboard sums in scalars."""
    link_m, link_r, link_I = base.link_mass, base.link_com, base.link_inertia
    mb, cb, Ib = base.base_mass, base.base_com, base.base_inertia
    n = arm.lengths.shape[0]
    frames = work.frames
    F = IDENTITY_FRAME
    for i in range(n):  # frames 1..N (Eq. 3), as `fk_frames` gives them
        F = frame_step(F, arm.rot[i], arm.trans[i], np.cos(q[i]), np.sin(q[i]))
        for e in range(12):
            frames[i, e] = F[e]
    Msuf = 0.0
    C0 = C1 = C2 = 0.0  # Σ m_k c_k over the outboard links
    J = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # Σ (R I Rᵀ + m (|c|² E − c cᵀ)), row-major
    for j in range(n - 1, -1, -1):
        m = link_m[j]
        fr = frames[j]
        R = (fr[0], fr[1], fr[2], fr[3], fr[4], fr[5], fr[6], fr[7], fr[8])
        px, py, pz = fr[9], fr[10], fr[11]
        r0, r1, r2 = link_r[j, 0], link_r[j, 1], link_r[j, 2]
        c0 = px + R[0] * r0 + R[1] * r1 + R[2] * r2
        c1 = py + R[3] * r0 + R[4] * r1 + R[5] * r2
        c2 = pz + R[6] * r0 + R[7] * r1 + R[8] * r2
        Ij = link_I[j]
        I_j = (Ij[0, 0], Ij[0, 1], Ij[0, 2], Ij[1, 0], Ij[1, 1], Ij[1, 2], Ij[2, 0], Ij[2, 1], Ij[2, 2])
        RIRt = _mat_mul3_bt(_mat_mul3(R, I_j), R)
        cc = c0 * c0 + c1 * c1 + c2 * c2
        mc0, mc1, mc2 = m * c0, m * c1, m * c2
        J = (
            J[0] + (RIRt[0] - mc0 * c0) + m * cc,
            J[1] + (RIRt[1] - mc0 * c1),
            J[2] + (RIRt[2] - mc0 * c2),
            J[3] + (RIRt[3] - mc1 * c0),
            J[4] + (RIRt[4] - mc1 * c1) + m * cc,
            J[5] + (RIRt[5] - mc1 * c2),
            J[6] + (RIRt[6] - mc2 * c0),
            J[7] + (RIRt[7] - mc2 * c1),
            J[8] + (RIRt[8] - mc2 * c2) + m * cc,
        )
        Msuf += m
        C0 += mc0
        C1 += mc1
        C2 += mc2
        zx, zy, zz = R[2], R[5], R[8]
        ux, uy, uz = C0 - Msuf * px, C1 - Msuf * py, C2 - Msuf * pz
        H_bm[0, j] = zy * uz - zz * uy
        H_bm[1, j] = zz * ux - zx * uz
        H_bm[2, j] = zx * uy - zy * ux
        wx, wy, wz = zy * pz - zz * py, zz * px - zx * pz, zx * py - zy * px  # z × p
        H_bm[3, j] = J[0] * zx + J[1] * zy + J[2] * zz - (C1 * wz - C2 * wy)
        H_bm[4, j] = J[3] * zx + J[4] * zy + J[5] * zz - (C2 * wx - C0 * wz)
        H_bm[5, j] = J[6] * zx + J[7] * zy + J[8] * zz - (C0 * wy - C1 * wx)
    M = mb + Msuf
    rho0 = (mb * cb[0] + C0) / M
    rho1 = (mb * cb[1] + C1) / M
    rho2 = (mb * cb[2] + C2) / M
    bb = cb[0] * cb[0] + cb[1] * cb[1] + cb[2] * cb[2]
    H_b[:, :] = 0.0
    for a in range(3):
        H_b[a, a] = M
        for b in range(3):
            H_b[3 + a, 3 + b] = Ib[a, b] + J[3 * a + b] - mb * cb[a] * cb[b]
        H_b[3 + a, 3 + a] += mb * bb
    # M S(rho) below-left, −M S(rho) above-right.
    H_b[4, 0] = M * rho2
    H_b[5, 0] = -M * rho1
    H_b[3, 1] = -M * rho2
    H_b[5, 1] = M * rho0
    H_b[3, 2] = M * rho1
    H_b[4, 2] = -M * rho0
    for a in range(6):
        for b in range(a + 1, 6):
            if a < 3 and b < 3:
                continue
            H_b[a, b] = H_b[b, a]


@njit(cache=True)
def _momentum_base_axes_nb(
    arm: ArmArrays, base: BaseArrays, q: FloatArray, H_b: FloatArray, H_bm: FloatArray
) -> None:
    """`momentum_base_axes_into` with its own scratch (for one-off evaluations)."""
    momentum_base_axes_into(arm, base, q, H_b, H_bm, momentum_work(arm.lengths.shape[0]))


@njit(cache=True)
def spd_solve_into(A: FloatArray, b: FloatArray, out: FloatArray, L: FloatArray, y: FloatArray) -> None:
    """out = A⁻¹ b for a symmetric positive-definite (n, n) A, by Cholesky (A is left unchanged); L (n, n)
    and y (n,) are scratch (only L's lower triangle is written and read)."""
    n = A.shape[0]
    for i in range(n):
        for j in range(i + 1):
            acc = A[i, j]
            for k in range(j):
                acc -= L[i, k] * L[j, k]
            if i == j:
                L[i, i] = np.sqrt(acc)
            else:
                L[i, j] = acc / L[j, j]
    for i in range(n):
        acc = b[i]
        for k in range(i):
            acc -= L[i, k] * y[k]
        y[i] = acc / L[i, i]
    for i in range(n - 1, -1, -1):
        acc = y[i]
        for k in range(i + 1, n):
            acc -= L[k, i] * out[k]
        out[i] = acc / L[i, i]


@njit(cache=True)
def spd_solve_nb(A: FloatArray, b: FloatArray, out: FloatArray) -> None:
    """out = A⁻¹ b for a symmetric positive-definite (n, n) A, by Cholesky (A is left unchanged)."""
    n = A.shape[0]
    spd_solve_into(A, b, out, np.empty((n, n)), np.empty(n))


@njit(cache=True)
def base_twist_into(H_b: FloatArray, H_bm: FloatArray, dq: FloatArray, out: FloatArray) -> None:
    """out = −H_b⁻¹ H_bm dq (6,) (Eq. 7), H_b from `momentum_base_axes_into`.

    `spd_solve_into`'s Cholesky, written out for H_b's structure (upper-left block M E, so the factor's
    upper-left block is √M E): the terms it skips are exact zeros, so the result is the general solve's
    to the last bit, without its loops and scratch."""
    nq = H_bm.shape[1]
    b0 = b1 = b2 = b3 = b4 = b5 = 0.0
    for k in range(nq):
        d = dq[k]
        b0 -= H_bm[0, k] * d
        b1 -= H_bm[1, k] * d
        b2 -= H_bm[2, k] * d
        b3 -= H_bm[3, k] * d
        b4 -= H_bm[4, k] * d
        b5 -= H_bm[5, k] * d
    sm = np.sqrt(H_b[0, 0])  # L[a, a], a < 3
    l30, l31, l32 = H_b[3, 0] / sm, H_b[3, 1] / sm, H_b[3, 2] / sm
    l33 = np.sqrt(H_b[3, 3] - l30 * l30 - l31 * l31 - l32 * l32)
    l40, l41, l42 = H_b[4, 0] / sm, H_b[4, 1] / sm, H_b[4, 2] / sm
    l43 = (H_b[4, 3] - l40 * l30 - l41 * l31 - l42 * l32) / l33
    l44 = np.sqrt(H_b[4, 4] - l40 * l40 - l41 * l41 - l42 * l42 - l43 * l43)
    l50, l51, l52 = H_b[5, 0] / sm, H_b[5, 1] / sm, H_b[5, 2] / sm
    l53 = (H_b[5, 3] - l50 * l30 - l51 * l31 - l52 * l32) / l33
    l54 = (H_b[5, 4] - l50 * l40 - l51 * l41 - l52 * l42 - l53 * l43) / l44
    l55 = np.sqrt(H_b[5, 5] - l50 * l50 - l51 * l51 - l52 * l52 - l53 * l53 - l54 * l54)
    y0, y1, y2 = b0 / sm, b1 / sm, b2 / sm
    y3 = (b3 - l30 * y0 - l31 * y1 - l32 * y2) / l33
    y4 = (b4 - l40 * y0 - l41 * y1 - l42 * y2 - l43 * y3) / l44
    y5 = (b5 - l50 * y0 - l51 * y1 - l52 * y2 - l53 * y3 - l54 * y4) / l55
    x5 = y5 / l55
    x4 = (y4 - l54 * x5) / l44
    x3 = (y3 - l43 * x4 - l53 * x5) / l33
    out[0] = (y0 - l30 * x3 - l40 * x4 - l50 * x5) / sm
    out[1] = (y1 - l31 * x3 - l41 * x4 - l51 * x5) / sm
    out[2] = (y2 - l32 * x3 - l42 * x4 - l52 * x5) / sm
    out[3] = x3
    out[4] = x4
    out[5] = x5


@njit(cache=True)
def _base_twist_nb(H_b: FloatArray, H_bm: FloatArray, dq: FloatArray, out: FloatArray) -> None:
    """out = −H_b⁻¹ H_bm dq (6,) (Eq. 7) by the general solve (`spd_solve_nb`): the reference of
    `base_twist_into`."""
    rhs = np.zeros(6)
    for i in range(6):
        for k in range(H_bm.shape[1]):
            rhs[i] -= H_bm[i, k] * dq[k]
    spd_solve_nb(H_b, rhs, out)


@njit(cache=True, inline="always")
def _rate_nb(
    qt: FloatArray, h: float, kq: FloatArray, tw: FloatArray, dq_out: FloatArray, dr_out: FloatArray
) -> None:
    """Quaternion rate ½ quat ⊗ (0, ω^b) and position rate R(quat) v^b at the RK4 stage quat = qt + h kq
    (the quaternion is near unit; h = 0 for the first stage)."""
    if h == 0.0:
        w, x, y, z = qt[0], qt[1], qt[2], qt[3]
    else:
        w, x, y, z = qt[0] + h * kq[0], qt[1] + h * kq[1], qt[2] + h * kq[2], qt[3] + h * kq[3]
    wx, wy, wz = tw[3], tw[4], tw[5]
    dq_out[0] = 0.5 * (-x * wx - y * wy - z * wz)
    dq_out[1] = 0.5 * (w * wx + y * wz - z * wy)
    dq_out[2] = 0.5 * (w * wy - x * wz + z * wx)
    dq_out[3] = 0.5 * (w * wz + x * wy - y * wx)
    s = 1.0 / (w * w + x * x + y * y + z * z)  # normalises R for the intermediate RK4 stages
    vx, vy, vz = tw[0], tw[1], tw[2]
    dr_out[0] = (
        (1 - 2 * s * (y * y + z * z)) * vx + 2 * s * (x * y - w * z) * vy + 2 * s * (x * z + w * y) * vz
    )
    dr_out[1] = (
        2 * s * (x * y + w * z) * vx + (1 - 2 * s * (x * x + z * z)) * vy + 2 * s * (y * z - w * x) * vz
    )
    dr_out[2] = (
        2 * s * (x * z - w * y) * vx + 2 * s * (y * z + w * x) * vy + (1 - 2 * s * (x * x + y * y)) * vz
    )


@njit(cache=True, inline="always")
def _node_motion_into(H_b: FloatArray, tw: FloatArray, out: FloatArray) -> None:
    """At one configuration, from H_b (6, 6) and the base twist tw (6,) per unit s (base axes): out (3,) =
    (|h| = |I_G ω| [kg m² rad], λ_min(I_G) [kg m²], |ρ̇| [m]) with I_G the system's inertia about its
    centre of mass ρ (H_b's angular block less M S(ρ)ᵀ S(ρ), ρ read off its M S(ρ) block) and ρ̇ = −v −
    ω × ρ the centre of mass's velocity in the base frame (zero linear momentum). The smallest eigenvalue
    by the trigonometric closed form of a symmetric 3 x 3 matrix, lowered by 1e-12 of the trace to stay
    below it after rounding."""
    M = H_b[0, 0]
    g0, g1, g2 = H_b[5, 1] / M, H_b[3, 2] / M, H_b[4, 0] / M
    gg = g0 * g0 + g1 * g1 + g2 * g2
    a00 = H_b[3, 3] - M * (gg - g0 * g0)
    a11 = H_b[4, 4] - M * (gg - g1 * g1)
    a22 = H_b[5, 5] - M * (gg - g2 * g2)
    a01 = H_b[3, 4] + M * g0 * g1
    a02 = H_b[3, 5] + M * g0 * g2
    a12 = H_b[4, 5] + M * g1 * g2
    w0, w1, w2 = tw[3], tw[4], tw[5]
    h0 = a00 * w0 + a01 * w1 + a02 * w2
    h1 = a01 * w0 + a11 * w1 + a12 * w2
    h2 = a02 * w0 + a12 * w1 + a22 * w2
    out[0] = np.sqrt(h0 * h0 + h1 * h1 + h2 * h2)
    trace = a00 + a11 + a22
    third = trace / 3.0
    off = a01 * a01 + a02 * a02 + a12 * a12
    p = np.sqrt(((a00 - third) ** 2 + (a11 - third) ** 2 + (a22 - third) ** 2 + 2.0 * off) / 6.0)
    if p > 0.0:
        b00, b11, b22 = (a00 - third) / p, (a11 - third) / p, (a22 - third) / p
        b01, b02, b12 = a01 / p, a02 / p, a12 / p
        det = b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02) + b02 * (b01 * b12 - b11 * b02)
        phi = np.arccos(min(1.0, max(-1.0, 0.5 * det))) / 3.0
        lowest = third + 2.0 * p * np.cos(phi + 2.0 * np.pi / 3.0)
    else:
        lowest = third
    out[1] = lowest - 1e-12 * abs(trace)
    v0 = tw[0] + w1 * g2 - w2 * g1
    v1 = tw[1] + w2 * g0 - w0 * g2
    v2 = tw[2] + w0 * g1 - w1 * g0
    out[2] = np.sqrt(v0 * v0 + v1 * v1 + v2 * v2)


@njit(cache=True)
def integrate_edge_nb(
    arm: ArmArrays,
    base: BaseArrays,
    q0: FloatArray,
    dq: FloatArray,
    quat0: FloatArray,
    r0: FloatArray,
    steps: int,
    quats: FloatArray,
    pos: FloatArray,
    node_motion: FloatArray,
) -> float:
    """RK4 of `integrate_edge` into quats (steps+1, 4) and pos (steps+1, 3): the base twist at the
    2·steps + 1 half-step nodes of the edge, then the classical RK4 stages. `node_motion` (2·steps + 1, 3)
    receives what the speed bounds need at those nodes (`_node_motion_into`). Returns an estimate of the
    end pose's integration error (largest component; Richardson's, from the same RK4 at half the steps,
    ``|pose_S − pose_{S/2}| / 15``; 0 for an odd number of steps)."""
    n = arm.lengths.shape[0]
    nodes = 2 * steps + 1
    twist = np.empty((nodes, 6))
    H_b = np.empty((6, 6))
    H_bm = np.empty((6, n))
    work = momentum_work(n)
    q = work.q
    for k in range(nodes):
        s = k / (nodes - 1)
        for j in range(n):
            q[j] = q0[j] + s * dq[j]
        momentum_base_axes_into(arm, base, q, H_b, H_bm, work)
        tw = twist[k]
        base_twist_into(H_b, H_bm, dq, tw)
        _node_motion_into(H_b, tw, node_motion[k])
    qt = np.empty(4)
    r = np.empty(3)
    for a in range(4):
        qt[a] = quat0[a]
        quats[0, a] = qt[a]
    for a in range(3):
        r[a] = r0[a]
        pos[0, a] = r[a]
    stages = np.empty((8, 4))  # the four stages' quaternion and position rates
    for i in range(steps):
        _rk4_step(qt, r, twist, 2 * i, 1.0 / steps, stages)
        for a in range(4):
            quats[i + 1, a] = qt[a]
        for a in range(3):
            pos[i + 1, a] = r[a]
    if steps % 2:
        return 0.0
    # Richardson: the same RK4 at half the steps (its stages on the nodes already evaluated).
    for a in range(4):
        qt[a] = quat0[a]
    for a in range(3):
        r[a] = r0[a]
    for i in range(steps // 2):
        _rk4_step(qt, r, twist, 4 * i, 2.0 / steps, stages)
    error = 0.0
    for a in range(4):
        error = max(error, abs(qt[a] - quats[steps, a]))
    for a in range(3):
        error = max(error, abs(r[a] - pos[steps, a]))
    return error / 15.0


@njit(cache=True)
def _rk4_step(qt: FloatArray, r: FloatArray, twist: FloatArray, first: int, h: float, k: FloatArray) -> None:
    """One classical RK4 step of length h, in place on the quaternion qt (4,) (renormalised) and the
    position r (3,), with the twists at ``twist[first]`` (start), ``twist[first + stride]`` (middle) and
    ``twist[first + 2 stride]`` (end), stride = h / (twist spacing) / 2; `k` (8, 4) is scratch."""
    stride = int(h * (twist.shape[0] - 1) / 2 + 0.5)
    t0, tm, t1 = twist[first], twist[first + stride], twist[first + 2 * stride]
    _rate_nb(qt, 0.0, k[0], t0, k[0], k[4, :3])
    _rate_nb(qt, 0.5 * h, k[0], tm, k[1], k[5, :3])
    _rate_nb(qt, 0.5 * h, k[1], tm, k[2], k[6, :3])
    _rate_nb(qt, h, k[2], t1, k[3], k[7, :3])
    norm2 = 0.0
    for a in range(4):
        qt[a] = qt[a] + (h / 6.0) * (k[0, a] + 2 * k[1, a] + 2 * k[2, a] + k[3, a])
        norm2 += qt[a] * qt[a]
    norm = np.sqrt(norm2)
    for a in range(4):
        qt[a] /= norm
    for a in range(3):
        r[a] = r[a] + (h / 6.0) * (k[4, a] + 2 * k[5, a] + 2 * k[6, a] + k[7, a])


@njit(cache=True)
def edge_motion(steps: int) -> EdgeMotion:
    """Room for a base's motion along one edge of `steps` RK4 steps (`base_edge_into`)."""
    return EdgeMotion(
        np.empty((steps + 1, 4)), np.empty((steps + 1, 3)), np.empty((steps, 2)), np.empty(7), np.zeros(1)
    )


@njit(cache=True)
def base_edge_into(
    arm: ArmArrays, base: BaseArrays, q0: FloatArray, q1: FloatArray, pose0: FloatArray, motion: EdgeMotion
) -> None:
    """Integrate the base along the edge q0 -> q1 from pose0 (7,) with `base.rk4_steps` RK4 steps into
    `motion` (from `edge_motion`): its poses at s = k/steps, the end pose, and proven bounds on its
    speeds over each interval between them (`floating.bounds`)."""
    steps = base.rk4_steps
    n = q0.shape[0]
    dq = np.empty(n)
    for k in range(n):
        dq[k] = q1[k] - q0[k]
    node_motion = np.empty((2 * steps + 1, 3))
    quats, pos = motion.quats, motion.pos
    motion.error[0] = integrate_edge_nb(
        arm, base, q0, dq, pose0[:4], pose0[4:], steps, quats, pos, node_motion
    )
    rates = edge_bounds(base.bound, base.link_mass, base.base_mass, dq)
    interval_speeds_into(node_motion, rates, motion.speeds)
    for a in range(4):
        motion.end[a] = quats[steps, a]
    for a in range(3):
        motion.end[4 + a] = pos[steps, a]
