"""Cyclic coordinate descent (CCD) for the end-effector position of a revolute chain, as a kernel.

CCD (Wang & Chen 1991, "A combined optimization method for solving the inverse kinematics problem of
mechanical manipulators", IEEE Trans. Robotics and Automation 7(4); surveyed in Buss 2004/2009,
"Introduction to Inverse Kinematics with Jacobian Transpose, Pseudoinverse and Damped Least Squares
methods") solves the N-joint problem as a sequence of one-joint problems, each solved exactly: joint i
turns about its own axis z_i (through p_i) by the signed angle, in the plane perpendicular to z_i,
between ``u = p_E − p_i`` and ``v = target − p_i``. That angle minimises ``|p_E − target|`` over the
rotations of joint i alone (the distance² is ``const − 2 |u⊥| |v⊥| cos(θ − δ)``), so no joint turn ever
increases the error, and clamping to the joint limits keeps that property (see `_constrained_angle`).

One iteration is one sweep over all joints, from the first joint (at the base) to the last. Wang & Chen
sweep the other way (distal first); on the paper's arm base-first is far more robust (measured in
docs/ik.md): the proximal joints, with the long lever arms, take the gross motion first.

A base-first sweep is still O(N): the frame of joint i is carried outwards from the already final frame
of joint i−1 (one `kinematics.step_joint`; the origin and axis z_i of frame i do not depend on q_i), and
after a turn only p_E is rotated (Rodrigues) about z_i — the joints between i and the end-effector are not
needed until the sweep reaches them, by which time their frames are rebuilt from the final upstream ones.
After the last joint, one more step with the end-effector's fixed transform gives p_E exactly as
`joint_positions` computes it (the same operations on the same angles), which is the reported error and
the next sweep's p_E.

Inputs: the arm record (`records.ArmArrays`), ``q`` (N,) [rad], positions (N+1, 3) [m] (joint origins
1..N, then the end-effector), base frame.
"""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.ik.fabrik_paper import (
    _in_plane_norm,
    _rotate_points_about_axis,
    base_frame_into,
    in_plane_signed_angle,
)
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import distance3, step_joint_arrays, sub3
from spacearm_cli.core.records import ArmArrays

# A joint is skipped in a sweep when the in-plane (perpendicular to z_i) component of p_E − p_i or of
# target − p_i is at most _EPS_REL · S [m], with S = |p_1| + the summed link lengths (the size of the
# coordinates, hence of their rounding, ~1e-16 S): p_E or the target then lies on the joint's axis, the
# joint cannot move p_E towards the target, and the direction of that component is rounding noise. The
# same threshold as the paper's FABRIK (`fabrik_paper._EPS_REL`): the aim of a skipped-but-not-degenerate
# joint is lost only when p_E is within 1e-6 S of its axis, where the best possible gain is below that.
_EPS_REL = 1e-6
_TWO_PI = 2.0 * np.pi


@njit(cache=True)
def _constrained_angle(q_i: float, delta: float, lo: float, hi: float) -> float:
    """The joint value in [lo, hi] [rad] that best realises a turn `delta` [rad] from `q_i` [rad].

    Without limits in the way that is ``q_i + delta``. Otherwise the one-joint error ``−cos(θ − q_i −
    delta)`` is minimised over [lo, hi]: the candidates are ``q_i + delta + 2πk`` (k = −1, 0, 1) clamped
    to the limits, and the best wins (so a joint limited to [−π, π] near +π may turn the other way round
    instead of sticking at π). Since ``q_i`` itself is feasible and ``|delta| <= π``, the plain clamp is
    never worse than not moving, and neither is the winner.
    """
    want = q_i + delta
    best = min(max(want, lo), hi)
    if best == want:
        return best
    best_c = np.cos(best - want)
    for k in (-1.0, 1.0):
        cand = min(max(want + k * _TWO_PI, lo), hi)
        c = np.cos(cand - want)
        if c > best_c:
            best = cand
            best_c = c
    return best


@njit(cache=True)
def _copy_frame(R_src: FloatArray, o_src: FloatArray, R_dst: FloatArray, o_dst: FloatArray) -> None:
    """In place: ``R_dst, o_dst <- R_src, o_src`` (3, 3) and (3,)."""
    for r in range(3):
        o_dst[r] = o_src[r]
        for c in range(3):
            R_dst[r, c] = R_src[r, c]


@njit(cache=True)
def _end_effector_into(arm: ArmArrays, q: FloatArray, R: FloatArray, o: FloatArray, p_e: FloatArray) -> None:
    """FK of the end-effector, (3,) [m] into `p_e`, in the same operations as `joint_positions_into`.

    `R` (3, 3) and `o` (3,) are scratch.
    """
    rot, trans = arm.rot, arm.trans
    n = q.shape[0]
    base_frame_into(R, o)
    for i in range(n):
        step_joint_arrays(R, o, rot[i], trans[i], np.cos(q[i]), np.sin(q[i]))
    step_joint_arrays(R, o, rot[n], trans[n], 1.0, 0.0)
    for r in range(3):
        p_e[r] = o[r]


@njit(cache=True)
def ccd_solve_into(
    arm: ArmArrays, q: FloatArray, target: FloatArray, max_iters: int, tol: float, errors_out: FloatArray
) -> tuple[int, float]:
    """Iterate CCD sweeps in place on `q` (N,) [rad] until ``|p_E − target| <= tol`` [m] or `max_iters`.

    Args:
        arm: the arm; every joint is clamped to its limits [rad] (``±inf`` allowed) whenever it turns.
        q: (N,) start angles [rad], overwritten; target: (3,) [m]; tol [m].
        errors_out: (>= max_iters,) receives ``|p_E − target|`` [m] after each sweep; later entries are
            left untouched.

    Returns:
        (sweeps used (0 if the start already meets tol), final error ``|FK(q)_E − target|`` [m]).
    """
    rot, trans, lo, hi = arm.rot, arm.trans, arm.lo, arm.hi
    n = q.shape[0]
    R = np.empty((3, 3))  # frame of the current joint: rotation,
    o = np.empty(3)  # origin p_i [m]
    R_prev = np.empty((3, 3))  # frame of the previous joint, final for this sweep
    o_prev = np.empty(3)
    z = np.empty(3)
    pe_rows = np.empty((1, 3))  # p_E [m], as one row for `_rotate_points_about_axis`
    p_e = pe_rows[0]
    _end_effector_into(arm, q, R, o, p_e)
    origin_norm = np.sqrt(trans[0, 0] ** 2 + trans[0, 1] ** 2 + trans[0, 2] ** 2)  # |p_1|
    eps = _EPS_REL * (origin_norm + np.sum(arm.lengths)) + 1e-300
    err = distance3(target, p_e)
    it = 0
    while it < max_iters and err > tol:
        base_frame_into(R, o)
        for i in range(n):
            _copy_frame(R, o, R_prev, o_prev)
            step_joint_arrays(R, o, rot[i], trans[i], np.cos(q[i]), np.sin(q[i]))
            z[0] = R[0, 2]
            z[1] = R[1, 2]
            z[2] = R[2, 2]
            u0, u1, u2 = sub3(p_e, o)
            v0, v1, v2 = sub3(target, o)
            if _in_plane_norm(z, u0, u1, u2) <= eps or _in_plane_norm(z, v0, v1, v2) <= eps:
                continue
            delta = in_plane_signed_angle(z[0], z[1], z[2], u0, u1, u2, v0, v1, v2)
            q_new = _constrained_angle(q[i], delta, lo[i], hi[i])
            applied = q_new - q[i]
            if applied != 0.0:
                q[i] = q_new
                _rotate_points_about_axis(pe_rows, 0, z, o, applied)
                # Rebuild frame i with its new angle, exactly as forward kinematics would.
                _copy_frame(R_prev, o_prev, R, o)
                step_joint_arrays(R, o, rot[i], trans[i], np.cos(q[i]), np.sin(q[i]))
        step_joint_arrays(R, o, rot[n], trans[n], 1.0, 0.0)
        for r in range(3):
            p_e[r] = o[r]
        err = distance3(target, p_e)
        errors_out[it] = err
        it += 1
    return it, err
