"""Jacobian damped least squares (Buss & Kim 2005) for the end-effector position, as a kernel.

Each iteration: ``Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e`` with ``e = target − p_E`` [m], the error clamped to at
most `max_error_step` metres (Buss & Kim's target clamping, which keeps the linearisation valid far
from the target), then ``q ← clamp(q + Δq, lo, hi)`` (joint limits, Eq. 17).

Damping: λ is in metres (J is m/rad, so λ² adds to J Jᵀ [m²]). Buss & Kim tune λ to the arm's scale;
for arms of a few metres, λ = 0.05 m keeps steps bounded near singularities (a singular direction
moves at most |e| / (2 λ) rad per iteration) while converging quadratically-like away from them.
Measured on the paper arm (1000 random reachable targets, tolerance 1e-4 m): λ in 0.02-0.1 m and a
clamp of 0.3-1 m all reach 100 %; λ = 0.05 m with a 0.5 m clamp takes 7 iterations on the paper
target (to 1e-5 m) and a median of 7 (p95 11) on the random targets; a 0.1 m clamp needs about 20.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import distance3, position_jacobian_into
from spacearm_cli.core.records import ArmArrays

DEFAULT_DAMPING = 0.05  # λ [m]
DEFAULT_MAX_ERROR_STEP = 0.5  # [m]


@njit(cache=True)
def _solve_sym3(A: FloatArray, b: FloatArray, x: FloatArray) -> None:
    """x = A⁻¹ b for a symmetric positive-definite 3x3 A (adjugate formula; A is damped, so det > 0)."""
    c00 = A[1, 1] * A[2, 2] - A[1, 2] * A[2, 1]
    c01 = A[1, 2] * A[2, 0] - A[1, 0] * A[2, 2]
    c02 = A[1, 0] * A[2, 1] - A[1, 1] * A[2, 0]
    c11 = A[0, 0] * A[2, 2] - A[0, 2] * A[2, 0]
    c12 = A[0, 1] * A[2, 0] - A[0, 0] * A[2, 1]
    c22 = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
    det = A[0, 0] * c00 + A[0, 1] * c01 + A[0, 2] * c02
    x[0] = (c00 * b[0] + c01 * b[1] + c02 * b[2]) / det
    x[1] = (c01 * b[0] + c11 * b[1] + c12 * b[2]) / det
    x[2] = (c02 * b[0] + c12 * b[1] + c22 * b[2]) / det


@njit(cache=True, inline="always")
def _damped_gram(J: FloatArray, n: int, lam2: float, A: FloatArray) -> None:
    """``A <- J Jᵀ + λ² I`` (3 x 3) for the position Jacobian `J` (3, N) of `n` joints (the constant
    bounds let the compiler unroll it: a loop to ``A.shape[0]``, shared with the 6-row pose solve, made the
    position DLS ~10 % slower)."""
    for r in range(3):
        for c in range(3):
            acc = 0.0
            for k in range(n):
                acc += J[r, k] * J[c, k]
            A[r, c] = acc + (lam2 if r == c else 0.0)


@njit(cache=True)
def jacobian_scratch(n: int) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Scratch of a Jacobian method on N joints: axes (N, 3), positions (N+1, 3), J (3, N), J Jᵀ (3, 3)."""
    return np.empty((n, 3)), np.empty((n + 1, 3)), np.empty((3, n)), np.empty((3, 3))


@njit(cache=True)
def dls_solve_into(
    arm: ArmArrays,
    q: FloatArray,
    target: FloatArray,
    max_iters: int,
    tol: float,
    damping: float,
    max_error_step: float,
    errors_out: FloatArray,
) -> tuple[int, float]:
    """Iterate DLS in place on `q` (N,) [rad] until ``|p_E − target| <= tol`` [m] or `max_iters`.

    `errors_out` (>= max_iters,) receives the error after each iteration. Returns (iterations used,
    final error [m]).
    """
    lo, hi = arm.lo, arm.hi
    n = arm.lengths.shape[0]
    z, p, J, A = jacobian_scratch(n)
    e = np.empty(3)
    y = np.empty(3)
    position_jacobian_into(arm, q, z, p, J)
    err = distance3(target, p[n])
    it = 0
    lam2 = damping * damping
    while it < max_iters and err > tol:
        scale = 1.0 if err <= max_error_step else max_error_step / err
        for r in range(3):
            e[r] = (target[r] - p[n, r]) * scale
        _damped_gram(J, n, lam2, A)
        _solve_sym3(A, e, y)
        for k in range(n):
            dq = J[0, k] * y[0] + J[1, k] * y[1] + J[2, k] * y[2]
            q[k] = min(max(q[k] + dq, lo[k]), hi[k])
        position_jacobian_into(arm, q, z, p, J)
        err = distance3(target, p[n])
        errors_out[it] = err
        it += 1
    return it, err


class NullSpaceWalk(NamedTuple):
    """Settings of `dls_nearest_into`: DLS damping λ [m], the fraction `gain` of (q_ref − q) asked for per
    iteration, the largest step `max_step` [rad] (L2) and the step `step_tol` [rad] that counts as
    converged."""

    damping: float
    gain: float
    max_step: float
    step_tol: float


@njit(cache=True)
def dls_nearest_into(
    arm: ArmArrays,
    q: FloatArray,
    q_ref: FloatArray,
    target: FloatArray,
    max_iters: int,
    aim: float,
    walk: NullSpaceWalk,
) -> tuple[int, float]:
    """Move `q` (N,) [rad], in place, along the IK solutions of `target` towards `q_ref`: DLS with a
    secondary task (Nakamura's redundancy resolution), ``Δq = Jᵀ y + v`` with ``v = gain (q_ref − q)``
    and ``y = (J Jᵀ + λ² I)⁻¹ (e − J v)``, so the end-effector follows the error e [m] while the rest of
    v acts in the null space of J; each step scaled to at most `max_step` [rad] (L2), then clamped to
    the limits. Stops after `max_iters`, or when the step is below `step_tol` [rad] with the error within
    `aim` [m]. It converges to a configuration locally nearest `q_ref` among those reaching the target.
    If the error is then above `aim` (the walk passed near a singularity, where the small damping lets
    the secondary task pull the end-effector off), plain `dls_solve_into` restores it, up to
    `max_iters` more iterations. Returns (iterations used in all, final error [m]). The settings λ
    (damping [m]), gain, max_step and step_tol come in `walk`."""
    lo, hi = arm.lo, arm.hi
    damping, gain, max_step, step_tol = walk.damping, walk.gain, walk.max_step, walk.step_tol
    n = arm.lengths.shape[0]
    z, p, J, A = jacobian_scratch(n)
    r = np.empty(3)
    y = np.empty(3)
    v = np.empty(n)
    dq = np.empty(n)
    lam2 = damping * damping
    position_jacobian_into(arm, q, z, p, J)
    err = distance3(target, p[n])
    it = 0
    while it < max_iters:
        for k in range(n):
            v[k] = gain * (q_ref[k] - q[k])
        for row in range(3):
            acc = target[row] - p[n, row]
            for k in range(n):
                acc -= J[row, k] * v[k]
            r[row] = acc
        _damped_gram(J, n, lam2, A)
        _solve_sym3(A, r, y)
        norm = 0.0
        for k in range(n):
            dq[k] = J[0, k] * y[0] + J[1, k] * y[1] + J[2, k] * y[2] + v[k]
            norm += dq[k] * dq[k]
        norm = np.sqrt(norm)
        scale = 1.0 if norm <= max_step else max_step / norm
        for k in range(n):
            q[k] = min(max(q[k] + scale * dq[k], lo[k]), hi[k])
        position_jacobian_into(arm, q, z, p, J)
        err = distance3(target, p[n])
        it += 1
        if norm < step_tol and err <= aim:
            break
    if err > aim:  # near a singularity the walk can lose the target: plain DLS brings it back
        errors = np.empty(max(max_iters, 1))
        used, err = dls_solve_into(
            arm, q, target, max_iters, aim, DEFAULT_DAMPING, DEFAULT_MAX_ERROR_STEP, errors
        )
        it += used
    return it, err
