"""FABRIK for revolute chains that converges: least-squares backward reaching plus a final approach.

One *iteration* of `fabrik_solve_into` is one operation followed by a final-approach stage:

* Forward stage, Eq. 19 unchanged (`fabrik_paper.forward_stage_into`): ``p'_E = target`` and, tip to
  root, ``p'_k`` on the line from ``p'_{k+1}`` to the current ``p_k`` at distance ``l_k``.
* Backward stage, root to tip, frames recomputed joint by joint as in the paper, but joint i turns about
  its axis z_i by the angle that best fits, in the least-squares sense in the plane of z_i, *all* the
  downstream points to their forward-stage positions: the joint origins ``p_{i+1} .. p_N`` to
  ``p'_{i+1} .. p'_N`` (weight 1 each) and the end-effector ``p_E`` to ``p'_E = target`` (weight
  `EE_WEIGHT` = 10). With a_j, b_j the in-plane components of ``p_j - p_i`` and ``p'_j - p_i``, the turn
  is ``atan2(Σ w_j (a_j × b_j) · z_i, Σ w_j a_j · b_j)`` (the closed-form rotation fit about a fixed
  axis). The paper's rule is the special case "only j = i+1" (bar its on-axis fall-back).
* Final approach: `APPROACH_SWEEPS` = 2 sweeps root to tip in which each joint turns about its own axis
  to bring the in-plane direction of ``p_E - p_i`` onto that of ``target - p_i`` (the backward stage
  aiming the end-effector instead of the next joint, i.e. a CCD sweep). Each such turn minimises
  ``|p_E - target|`` over that joint alone (clamped, it still moves towards that minimum), so the sweeps
  never increase the error.

Every turn is clamped to the joint's limits. Points within 1e-6 · S of a joint axis (S = |p_1| + the
summed link lengths) are left out of that joint's fit, as in `fabrik_paper`.

Why the paper's FABRIK stalls (measured on the paper's target from its start): after 1000 operations it
sits at a true fixed point 4.547 cm from the target (the next operation changes q by 2.5e-13 rad). There
the forward stage reproduces the current positions, ``p'_k = p_k``, for joints 2..6, so joints 1-5 see
an in-plane angle of 0 and do not move, although turning them would move p_E towards the target (the
in-plane angles from p_E to the target about z_1..z_5 are 2.0, 3.5, 0.2, 1.2 and 0.1 deg): the rule
never looks at the end-effector. The whole mismatch has been pushed to the last two links, where the
forward stage, which treats every joint as spherical, asks for a motion the revolute joints cannot make:
``p'_7 - p_7`` is 4.22 cm, all of it along z_6 (a joint cannot move its next origin along its own axis),
and ``p'_E = target`` lies in the same in-plane direction from z_7 as p_E (angle 0, 4.55 cm apart).

Why this one does not: the end-effector term gives every joint a reason to turn wherever p_E is off
the target in its plane, so the paper's stall is no fixed point (from that configuration one operation
alone takes the error from 4.55 to 2.87 cm, one iteration to 0.57 cm), while a configuration with p_E
on the target still is one (then ``p' = p`` and every term is 0). The term is what matters: the same
least-squares backward stage without it (weight 0, no final approach) stalls at 0.369 m on the paper's
target; with it (weight 10, no final approach) the operation alone reaches 1e-4 m in 23 operations.
The final approach then finishes in few iterations what the operation starts.

The design study behind `EE_WEIGHT` and `APPROACH_SWEEPS` (success rates, iterations and times of
the variants on 1000 random targets) is in docs/ik.md.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.ik.fabrik_paper import base_frame_into, forward_stage_into, turn_frame_cs
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import distance3, step_joint_arrays, sub3
from spacearm_cli.core.records import ArmArrays

# Weight of the end-effector (aimed at the target) against 1 for each joint origin in the backward stage.
EE_WEIGHT = 10.0
# Final-approach sweeps per iteration (root to tip, each joint aiming the end-effector at the target).
APPROACH_SWEEPS = 2
# As in fabrik_paper: a point whose in-plane distance from a joint axis is at most _EPS_REL · S [m]
# (S = |p_1| + the summed link lengths) lies on the axis, and its in-plane direction is rounding noise.
_EPS_REL = 1e-6


class Work(NamedTuple):
    """Scratch of one solve, allocated once: ``pts`` and ``pf`` (N+1, 3) [m] the positions and the
    forward-stage positions; the current joint frame ``R`` (3, 3), its origin ``o`` (3,) [m] and axis
    ``z`` (3,); the fit sums ``acc`` (2,)."""

    pts: FloatArray
    pf: FloatArray
    R: FloatArray
    o: FloatArray
    z: FloatArray
    acc: FloatArray


@njit(cache=True)
def new_work(arm: ArmArrays) -> Work:
    """The scratch of a solve on `arm`."""
    n = arm.lengths.shape[0]
    # One block: positions, forward-stage positions, frame rotation, origin, axis, fit sums.
    block = np.empty((2 * n + 8, 3))
    return Work(
        block[: n + 1],
        block[n + 1 : 2 * n + 2],
        block[2 * n + 2 : 2 * n + 5],
        block[2 * n + 5],
        block[2 * n + 6],
        block[2 * n + 7],
    )


@njit(cache=True)
def _positions_into(
    rot: FloatArray, trans: FloatArray, q: FloatArray, pts: FloatArray, R: FloatArray, o: FloatArray
) -> None:
    """Joint origins 1..N and the end-effector (N+1, 3) [m] into pts; R (3, 3), o (3,) scratch.

    The inner helpers take plain arrays, not the records: they run once per joint and iteration, and a
    record passed to a call that is not inlined is copied member by member.
    """
    n = q.shape[0]
    base_frame_into(R, o)
    for i in range(n):
        step_joint_arrays(R, o, rot[i], trans[i], np.cos(q[i]), np.sin(q[i]))
        pts[i, 0] = o[0]
        pts[i, 1] = o[1]
        pts[i, 2] = o[2]
    step_joint_arrays(R, o, rot[n], trans[n], 1.0, 0.0)
    pts[n, 0] = o[0]
    pts[n, 1] = o[1]
    pts[n, 2] = o[2]


@njit(cache=True)
def _joint_frame(
    rot: FloatArray, trans: FloatArray, q: FloatArray, i: int, R: FloatArray, o: FloatArray, z: FloatArray
) -> None:
    """In place: frame i-1 (R, o) -> frame i at the current q_i; z (3,) <- its axis (base frame)."""
    step_joint_arrays(R, o, rot[i], trans[i], np.cos(q[i]), np.sin(q[i]))
    z[0] = R[0, 2]
    z[1] = R[1, 2]
    z[2] = R[2, 2]


@njit(cache=True)
def _accumulate_fit(
    z: FloatArray, o: FloatArray, p: FloatArray, t: FloatArray, w: float, eps2: float, acc: FloatArray
) -> None:
    """Add the weighted in-plane cross and dot products of ``p - o`` and ``t - o`` to acc (2,).

    z (3,) is the unit joint axis through o (3,) [m]; p, t (3,) [m]. Both vectors are projected on the
    plane of z and enter with their lengths, so that ``atan2(acc[0], acc[1])`` over several pairs is the
    turn about z that minimises the weighted sum of squared distances from the turned p's to their t's.
    A pair is skipped when either projection is within sqrt(eps2) [m] of the axis (its direction would
    be rounding noise).
    """
    u0, u1, u2 = sub3(p, o)
    v0, v1, v2 = sub3(t, o)
    uz = u0 * z[0] + u1 * z[1] + u2 * z[2]
    vz = v0 * z[0] + v1 * z[1] + v2 * z[2]
    a0 = u0 - uz * z[0]
    a1 = u1 - uz * z[1]
    a2 = u2 - uz * z[2]
    b0 = v0 - vz * z[0]
    b1 = v1 - vz * z[1]
    b2 = v2 - vz * z[2]
    if a0 * a0 + a1 * a1 + a2 * a2 <= eps2 or b0 * b0 + b1 * b1 + b2 * b2 <= eps2:
        return
    acc[0] += w * ((a1 * b2 - a2 * b1) * z[0] + (a2 * b0 - a0 * b2) * z[1] + (a0 * b1 - a1 * b0) * z[2])
    acc[1] += w * (a0 * b0 + a1 * b1 + a2 * b2)


@njit(cache=True)
def _turn_joint(
    lo: FloatArray,
    hi: FloatArray,
    q: FloatArray,
    i: int,
    acc: FloatArray,
    R: FloatArray,
    o: FloatArray,
    z: FloatArray,
    pts: FloatArray,
    start: int,
) -> None:
    """Turn joint i by ``atan2(acc[0], acc[1])`` clamped to [lo_i, hi_i]; R and pts[start:] turn along.

    The rows ``pts[start:]`` (K, 3) [m] rotate about z through o (Rodrigues) and the frame R (3, 3)
    becomes ``R · RotZ(applied)``; o and z do not change.
    """
    s_acc = acc[0]
    c_acc = acc[1]
    if s_acc == 0.0 and c_acc >= 0.0:
        return  # no turn (also: nothing to fit)
    q_old = q[i]
    q_try = q_old + np.arctan2(s_acc, c_acc)
    q_new = min(max(q_try, lo[i]), hi[i])
    q[i] = q_new
    if q_new == q_try:
        # Not clamped: cos and sin of the turn straight from the fit (no trigonometry).
        r = np.sqrt(s_acc * s_acc + c_acc * c_acc)
        c = c_acc / r
        s = s_acc / r
    else:
        applied = q_new - q_old
        if applied == 0.0:
            return
        c = np.cos(applied)
        s = np.sin(applied)
    turn_frame_cs(R, pts, start, z, o, c, s)


@njit(cache=True)
def fabrik_operation_into(
    arm: ArmArrays, q: FloatArray, target: FloatArray, ee_weight: float, eps2: float, work: Work
) -> None:
    """One operation, in place on q (N,) [rad]: forward stage (Eq. 19) and least-squares backward stage.

    Backward stage, root to tip, frames recomputed joint by joint: joint i turns about z_i by the angle
    that best fits (least squares, in the plane of z_i) the downstream joint origins p_{i+1} .. p_N to
    their forward-stage positions, with weight 1 each, and the end-effector p_E to the target (its
    forward-stage position), with weight `ee_weight`.

    Args:
        eps2: [m²], see `_accumulate_fit`.
        work: scratch; ``work.pts`` (N+1, 3) [m] holds ``FK(q)`` on entry and on return the positions
            after the backward stage (FK of the new q up to rounding); ``work.pf`` then holds the
            forward-stage positions p'.
    """
    n = q.shape[0]
    rot, trans, lo, hi = arm.rot, arm.trans, arm.lo, arm.hi
    pts, pf, R, o, z, acc = work.pts, work.pf, work.R, work.o, work.z, work.acc
    forward_stage_into(arm.lengths, pts, target, pf)
    base_frame_into(R, o)
    for i in range(n):
        _joint_frame(rot, trans, q, i, R, o, z)
        acc[0] = 0.0
        acc[1] = 0.0
        for j in range(i + 1, n):
            _accumulate_fit(z, o, pts[j], pf[j], 1.0, eps2, acc)
        _accumulate_fit(z, o, pts[n], target, ee_weight, eps2, acc)
        _turn_joint(lo, hi, q, i, acc, R, o, z, pts, i + 1)


@njit(cache=True)
def approach_sweep_into(arm: ArmArrays, q: FloatArray, target: FloatArray, eps2: float, work: Work) -> None:
    """Final-approach sweep, in place on q: root to tip, joint i turns about z_i to bring the in-plane
    direction of ``p_E - p_i`` onto that of ``target - p_i``.

    ``work.pts[N]`` [m] holds the end-effector of q on entry and is turned along with each joint; no
    other row of it is read or written. eps2 and work as in `fabrik_operation_into`.
    """
    n = q.shape[0]
    rot, trans, lo, hi = arm.rot, arm.trans, arm.lo, arm.hi
    pts, R, o, z, acc = work.pts, work.R, work.o, work.z, work.acc
    base_frame_into(R, o)
    for i in range(n):
        _joint_frame(rot, trans, q, i, R, o, z)
        acc[0] = 0.0
        acc[1] = 0.0
        _accumulate_fit(z, o, pts[n], target, 1.0, eps2, acc)
        _turn_joint(lo, hi, q, i, acc, R, o, z, pts, n)


@njit(cache=True)
def fabrik_eps2(arm: ArmArrays, pts: FloatArray) -> float:
    """The squared on-axis threshold [m²] of a solve on `arm` whose positions are `pts` (`_EPS_REL`)."""
    scale = np.sqrt(pts[0, 0] ** 2 + pts[0, 1] ** 2 + pts[0, 2] ** 2) + np.sum(arm.lengths)
    return (_EPS_REL * scale) ** 2 + 1e-300


@njit(cache=True)
def fabrik_iteration_into(arm: ArmArrays, q: FloatArray, target: FloatArray, eps2: float, work: Work) -> None:
    """One iteration of `fabrik_solve_into`, in place on q: an operation and the final-approach sweeps;
    ``work.pts`` holds FK(q) on entry and the exact FK of the new q on return."""
    fabrik_operation_into(arm, q, target, EE_WEIGHT, eps2, work)
    for _ in range(APPROACH_SWEEPS):
        approach_sweep_into(arm, q, target, eps2, work)
    _positions_into(arm.rot, arm.trans, q, work.pts, work.R, work.o)


@njit(cache=True)
def fabrik_solve_tuned_into(
    arm: ArmArrays,
    q: FloatArray,
    target: FloatArray,
    max_iters: int,
    tol: float,
    errors_out: FloatArray,
    ee_weight: float,
    sweeps: int,
) -> tuple[int, float]:
    """`fabrik_solve_into` with the end-effector weight (>= 0) and the final-approach sweeps per
    iteration (>= 0) as arguments; ``(EE_WEIGHT, APPROACH_SWEEPS)`` are the shipped values."""
    n = arm.lengths.shape[0]
    work = new_work(arm)
    pts = work.pts
    _positions_into(arm.rot, arm.trans, q, pts, work.R, work.o)
    eps2 = fabrik_eps2(arm, pts)
    err = distance3(pts[n], target)
    it = 0
    while it < max_iters and err > tol:
        fabrik_operation_into(arm, q, target, ee_weight, eps2, work)
        for _ in range(sweeps):
            approach_sweep_into(arm, q, target, eps2, work)
        # Exact FK of the new angles: the next forward stage starts from it, and it is the reported error.
        _positions_into(arm.rot, arm.trans, q, pts, work.R, work.o)
        err = distance3(pts[n], target)
        errors_out[it] = err
        it += 1
    return it, err


@njit(cache=True)
def fabrik_solve_into(
    arm: ArmArrays, q: FloatArray, target: FloatArray, max_iters: int, tol: float, errors_out: FloatArray
) -> tuple[int, float]:
    """Iterate in place on `q` (N,) [rad] until ``|p_E − target| <= tol`` [m] or `max_iters` iterations.

    One iteration = one operation (`fabrik_operation_into`) + `APPROACH_SWEEPS` final-approach sweeps
    (`approach_sweep_into`). Allocates its scratch once per call, nothing per iteration.

    Args:
        arm: the arm; every turn of a joint is clamped to its limits (``±inf`` allowed), so q stays
            within them if it starts within them.
        q: (N,) start angles [rad], overwritten with the result.
        target: (3,) end-effector target [m]. max_iters: iteration budget. tol: [m].
        errors_out: (>= max_iters,) ``errors_out[k] = |FK(q)_E − target|`` [m] after iteration k + 1, for
            k < iterations used; later entries are left untouched.

    Returns:
        (iterations used, 0 if the start already meets tol; final error ``|FK(q)_E − target|`` [m]).
    """
    return fabrik_solve_tuned_into(arm, q, target, max_iters, tol, errors_out, EE_WEIGHT, APPROACH_SWEEPS)
