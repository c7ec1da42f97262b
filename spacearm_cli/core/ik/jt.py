"""Jacobian transpose (Buss 2004/2009) for the end-effector position, as a kernel.

Buss, "Introduction to Inverse Kinematics with Jacobian Transpose, Pseudoinverse and Damped Least
Squares methods" (2004, rev. 2009), Section 4: ``Δq = α Jᵀ e`` with ``e = target − p_E`` [m] and the
step-size rule ``α = ⟨e, J Jᵀ e⟩ / ⟨J Jᵀ e, J Jᵀ e⟩`` [rad/m²] — the α that minimises the linearised
error ``|e − α J Jᵀ e|`` along the gradient direction ``Jᵀ e`` of ``½ |e|²``. As in `dls.py`, ``e`` is
clamped to at most `max_error_step` metres (Buss & Kim's target clamping); α does not depend on |e|, so
the clamp shortens the step, and the predicted end-effector move ``|α J Jᵀ e|`` is at most |e|.

Stability, beyond Buss's rule (which is exact only for the linearisation):

* The joint step is capped at `_MAX_JOINT_STEP` rad per joint (α scaled down): near a singularity with
  ``e`` mostly along a weak direction of singular value σ, Buss's α is ~1/σ² and the step ~|e|/σ rad.
* Backtracking: the step ``q ← clamp(q + α Jᵀ e, lo, hi)`` (a projected-gradient step) is accepted only
  if it strictly lowers |p_E − target|; otherwise α is halved, up to `_MAX_HALVINGS` times. So the error
  never increases, and every accepted step costs one FK + Jacobian (the one the next iteration needs).
* If no trial step lowers the error, q is a stationary point of |e|² on the box of the limits (a local
  minimum, a joint-limit corner, or a singular configuration with ``Jᵀ e = 0``): the solve stops there,
  early, with q unchanged, and reports the iterations actually taken. ``Jᵀ e = 0`` exactly (then also
  ``J Jᵀ e = 0``, the 0/0 of the rule) stops it the same way.

JT is a gradient method: linear convergence whose rate degrades with the conditioning of J Jᵀ, so it is
slow near the target — that is why it is in the benchmark. Measured on the paper arm (joint 7 in [−π, π])
with the 0.5 m clamp of `dls.DEFAULT_MAX_ERROR_STEP`: 21 iterations to 1e-4 m and 24 to 1e-5 m on the
paper target; over 1000 seeded random reachable targets 99.8 % reach 1e-4 m within 2000 iterations,
median 37, p95 333 (a 0.1 m clamp: 100 %, median 68, p95 318). The joint-step cap (0.2 rad to ∞) barely
changes those numbers; without backtracking 4 of the 1000 runs let the error rise, by up to 6.6 cm.
"""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import distance3, position_jacobian_into
from spacearm_cli.core.records import ArmArrays

_MAX_JOINT_STEP = 0.5  # [rad] per joint and iteration
_MAX_HALVINGS = 30  # α is reduced by at most 2^-30 ≈ 1e-9 before the solve is declared stationary


@njit(cache=True)
def jt_solve_into(
    arm: ArmArrays,
    q: FloatArray,
    target: FloatArray,
    max_iters: int,
    tol: float,
    max_error_step: float,
    errors_out: FloatArray,
) -> tuple[int, float]:
    """Iterate Jacobian-transpose steps in place on `q` (N,) [rad] until ``|p_E − target| <= tol`` [m].

    Stops after `max_iters` accepted steps, or earlier at a stationary point (no step lowers the error).

    Args:
        arm: the arm, with its joint limits [rad] (``±inf`` allowed); q: (N,) start angles [rad],
            overwritten; target: (3,) [m]; tol [m].
        max_error_step: the error vector is clamped to this length [m] (e.g. ``dls.DEFAULT_MAX_ERROR_STEP``).
        errors_out: (>= max_iters,) receives ``|p_E − target|`` [m] after each iteration; later entries
            are left untouched.

    Returns:
        (iterations used, final error ``|FK(q)_E − target|`` [m]).
    """
    lo, hi = arm.lo, arm.hi
    n = arm.lengths.shape[0]
    z = np.empty((n, 3))
    p = np.empty((n + 1, 3))
    J = np.empty((3, n))
    g = np.empty(n)
    qt = np.empty(n)
    e = np.empty(3)
    position_jacobian_into(arm, q, z, p, J)
    err = distance3(target, p[n])
    it = 0
    while it < max_iters and err > tol:
        scale = 1.0 if err <= max_error_step else max_error_step / err
        for r in range(3):
            e[r] = (target[r] - p[n, r]) * scale
        # g = Jᵀ e (the descent direction), w = J g = J Jᵀ e.
        num = 0.0
        g_max = 0.0
        for k in range(n):
            g[k] = J[0, k] * e[0] + J[1, k] * e[1] + J[2, k] * e[2]
            num += g[k] * g[k]
            g_max = max(g_max, abs(g[k]))
        den = 0.0
        for r in range(3):
            acc = 0.0
            for k in range(n):
                acc += J[r, k] * g[k]
            den += acc * acc
        if not (num > 0.0 and den > 0.0):
            break  # Jᵀ e = 0: stationary
        alpha = num / den  # ⟨e, J Jᵀ e⟩ = |Jᵀ e|²; may be inf if den underflows: capped below
        if alpha * g_max > _MAX_JOINT_STEP:
            alpha = _MAX_JOINT_STEP / g_max
        accepted = False
        err_t = err
        for _ in range(_MAX_HALVINGS + 1):
            for k in range(n):
                qt[k] = min(max(q[k] + alpha * g[k], lo[k]), hi[k])
            position_jacobian_into(arm, qt, z, p, J)
            err_t = distance3(target, p[n])
            if err_t < err:
                accepted = True
                break
            alpha *= 0.5
        if not accepted:
            position_jacobian_into(arm, q, z, p, J)  # restore; q is unchanged
            break
        for k in range(n):
            q[k] = qt[k]
        err = err_t
        errors_out[it] = err
        it += 1
    return it, err
