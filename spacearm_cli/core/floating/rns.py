"""The reaction null space step: move the end-effector without turning the spacecraft (compiled).

The paper's P = E − H_bm⁺ H_bm, restricted to the base's attitude so that a 7-joint arm keeps the
end-effector free; see `reaction_null_space_step_into`.
"""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.floating.momentum import _momentum_base_axes_nb, base_twist_into, spd_solve_nb
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import position_jacobian_into
from spacearm_cli.core.records import ArmArrays, BaseArrays

# Damping λ [m] of the reaction-null-space step's end-effector rows (as in damped least squares).
RNS_DAMPING = 0.05


@njit(cache=True)
def _rns_step(arm: ArmArrays, base: BaseArrays, q_lin: FloatArray, dp: FloatArray, out: FloatArray) -> None:
    """out (N,) = the least-norm joint step moving the end-effector by dp (3,) [m] at zero base attitude
    rate, linearised at q_lin (see `reaction_null_space_step_into`)."""
    n = arm.lengths.shape[0]
    H_b = np.empty((6, 6))
    H_bm = np.empty((6, n))
    _momentum_base_axes_nb(arm, base, q_lin, H_b, H_bm)
    T = np.empty((6, n))
    col = np.empty(6)
    unit = np.zeros(n)
    for j in range(n):
        unit[j] = 1.0
        base_twist_into(H_b, H_bm, unit, col)  # = −T[:, j]
        unit[j] = 0.0
        for a in range(6):
            T[a, j] = -col[a]
    J = np.empty((3, n))
    z = np.empty((n, 3))
    p = np.empty((n + 1, 3))
    position_jacobian_into(arm, q_lin, z, p, J)
    pe = p[n]
    A = np.empty((6, n))
    for j in range(n):
        # J_g = J − J_b T with J_b = [E, −S(p_E)]: J_b [v; ω] = v − p_E × ω = v + ω × p_E.
        v0, v1, v2 = T[0, j], T[1, j], T[2, j]
        w0, w1, w2 = T[3, j], T[4, j], T[5, j]
        A[0, j] = J[0, j] - (v0 + w1 * pe[2] - w2 * pe[1])
        A[1, j] = J[1, j] - (v1 + w2 * pe[0] - w0 * pe[2])
        A[2, j] = J[2, j] - (v2 + w0 * pe[1] - w1 * pe[0])
        A[3, j] = w0
        A[4, j] = w1
        A[5, j] = w2
    AAt = np.empty((6, 6))
    for a in range(6):
        for c in range(6):
            acc = 0.0
            for j in range(n):
                acc += A[a, j] * A[c, j]
            AAt[a, c] = acc
    for a in range(3):
        AAt[a, a] += RNS_DAMPING * RNS_DAMPING
        AAt[3 + a, 3 + a] += 1e-12 * (AAt[3, 3] + AAt[4, 4] + AAt[5, 5]) + 1e-300
    b = np.zeros(6)
    for a in range(3):
        b[a] = dp[a]
    y = np.empty(6)
    spd_solve_nb(AAt, b, y)
    for j in range(n):
        acc = 0.0
        for a in range(6):
            acc += A[a, j] * y[a]
        out[j] = acc


@njit(cache=True)
def reaction_null_space_step_into(
    arm: ArmArrays, base: BaseArrays, q0: FloatArray, dp: FloatArray, rounds: int, q1: FloatArray
) -> None:
    """q1 = q0 + the joint step that moves the end-effector by dp (3,) [m, base axes] without turning the
    base.

    The reaction null space (the paper's P = E − H_bm⁺ H_bm, restricted to the attitude so that a 7-joint
    arm keeps the end-effector free): with ``T = H_b⁻¹ H_bm`` (6, N) (base twist = −T q̇, Eq. 7),
    ``T_ω = T[3:]`` the attitude rate per joint rate and ``J_g = J − [E, −S(p_E)] T`` the generalized
    Jacobian (end-effector velocity with the base reacting), both in base axes, the step is the damped
    least-norm solution of ``J_g Δq = dp``, ``T_ω Δq = 0``: ``Δq = Aᵀ (A Aᵀ + D)⁻¹ [dp; 0]``, ``A = [J_g;
    T_ω]`` (6, N), D damping the end-effector rows by `RNS_DAMPING`² (near singularities) and the
    attitude rows only by round-off. A and T are taken at the step's midpoint, refined `rounds` times.
    (Feeding back the attitude already accumulated was tried and dropped: turning the base back by even
    0.002 rad needs joint steps of radians, beyond the linearisation, and made the plans worse.)
    """
    n = arm.lengths.shape[0]
    step = np.zeros(n)
    q_mid = np.empty(n)
    for _ in range(rounds):
        for j in range(n):
            q_mid[j] = q0[j] + 0.5 * step[j]
        _rns_step(arm, base, q_mid, dp, step)
    for j in range(n):
        q1[j] = q0[j] + step[j]
