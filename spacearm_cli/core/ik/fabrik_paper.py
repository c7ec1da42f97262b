"""The paper's FABRIK for revolute joints (Section III.C, Eq. 19-30), the reproducible baseline.

One *operation* is one forward stage plus one backward stage:

* Forward stage (Eq. 19): ``p'_E = target``; for k = N .. 1,
  ``p'_k = p'_{k+1} + (p_k - p'_{k+1}) / |p_k - p'_{k+1}| · l_k``, where ``p_k`` are the joint
  positions of the configuration the operation starts from and ``l_k`` the (constant) link lengths.
* Backward stage (Eq. 20-28): from the root outwards, joint i turns about its own axis z_i (through
  p_i) by the signed angle between the components, in the plane perpendicular to z_i (the projection
  ``A`` of Eq. 22-23 / 29), of ``(p_{i+1} - p_i)`` and ``(p'_{i+1} - p_i)``; the angle is clamped to the
  joint limits and the downstream chain is moved with it before joint i+1 is handled ("frames
  recomputed joint by joint"), so ``p_{i+1}`` is its position *after* joints 1..i have been updated in
  this stage. That detail, and taking the signed in-plane angle (not Eq. 26's ``arctan(x / y)`` read
  literally), is what reproduces Figure 8's one-operation point (-0.4227, 0.7125, 1.0273) m; measuring
  against the start configuration's p_{i+1} instead gives (-1.013, 0.691, 0.601) m.
* Where ``p_{i+1}``'s in-plane component is ~0 (the next origin coincides with p_i or lies on z_i, as in
  a spherical wrist), joint i aims the first downstream point ``p_{i+2} .. p_E`` whose in-plane
  component is not ~0 at its forward-stage counterpart; if that point's forward-stage in-plane
  component is ~0 as well (or no downstream point is off the axis), joint i is left as it is.
* The result is the joint angles; joint positions are FK of those angles (Eq. 30: the new node is the
  end-effector of that FK).

The paper's FABRIK does not converge on the paper's own target (it stalls about 4.5 cm away), which is
why it is kept only as the baseline. All kernels are numba ``nopython``; inputs: the arm record
(`records.ArmArrays`: the joints' fixed transforms, link lengths, joint limits), ``q`` (N,) [rad],
positions (N+1, 3) [m] (joint origins 1..N, then the end-effector), all in the base frame.
"""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import distance3, joint_positions_into, step_joint_arrays
from spacearm_cli.core.records import ArmArrays

# A point whose in-plane distance from a joint axis is at most _EPS_REL · S [m], with S = |p_1| + the sum
# of the link lengths (the size of the coordinates, hence of their rounding), is treated as lying on the
# axis: its direction would be rounding noise (~1e-16 S), amplified by the lever arm of the points
# downstream. This keeps a target equal to the current end-effector a fixed point to ~1e-9 m on chains
# without sub-millimetre links (measured <= 5e-11 m; <= 4e-9 m with 1e-5 m offsets beside 0.5 m links).
_EPS_REL = 1e-6
# Below this distance [m] the forward stage's line direction (Eq. 19) is taken as undefined. It only
# guards against 0/0 and squares underflowing: a short but real distance still defines a direction, and
# treating it as undefined would move p'_k by a whole (short) link.
_EPS_DIR = 1e-150


@njit(cache=True)
def in_plane_signed_angle(
    z0: float, z1: float, z2: float, u0: float, u1: float, u2: float, v0: float, v1: float, v2: float
) -> float:
    """Signed angle [rad] in (-pi, pi] turning u onto v about the unit axis z, both projected on z's plane.

    The projection is the ``A`` of Eq. 22-23 applied in the joint frame, written in the base frame:
    ``u_perp = u - (u · z) z``. The sign follows the right-hand rule about z. Zero vectors give 0.
    """
    uz = u0 * z0 + u1 * z1 + u2 * z2
    vz = v0 * z0 + v1 * z1 + v2 * z2
    a0 = u0 - uz * z0
    a1 = u1 - uz * z1
    a2 = u2 - uz * z2
    b0 = v0 - vz * z0
    b1 = v1 - vz * z1
    b2 = v2 - vz * z2
    # sin ∝ (u_perp × v_perp) · z, cos ∝ u_perp · v_perp.
    s = (a1 * b2 - a2 * b1) * z0 + (a2 * b0 - a0 * b2) * z1 + (a0 * b1 - a1 * b0) * z2
    c = a0 * b0 + a1 * b1 + a2 * b2
    return np.arctan2(s, c)


@njit(cache=True)
def _in_plane_norm(z: FloatArray, v0: float, v1: float, v2: float) -> float:
    """Length [m] of the component of v perpendicular to the unit axis z (3,)."""
    vz = v0 * z[0] + v1 * z[1] + v2 * z[2]
    a0 = v0 - vz * z[0]
    a1 = v1 - vz * z[1]
    a2 = v2 - vz * z[2]
    return np.sqrt(a0 * a0 + a1 * a1 + a2 * a2)


@njit(cache=True)
def _rotate_points_about_axis(
    pts: FloatArray, start: int, z: FloatArray, o: FloatArray, angle: float
) -> None:
    """In place: rotate rows ``pts[start:]`` (K, 3) [m] by `angle` [rad] about unit axis z through o.

    Rodrigues' formula; equivalent to recomputing the downstream FK after joint i turned by `angle`.
    """
    _rotate_points_cs(pts, start, z, o, np.cos(angle), np.sin(angle))


@njit(cache=True, inline="always")
def base_frame_into(R: FloatArray, o: FloatArray) -> None:
    """In place: the base frame, R (3, 3) = I and origin o (3,) = 0 [m], where a root-to-tip FK starts."""
    R[:, :] = 0.0
    R[0, 0] = 1.0
    R[1, 1] = 1.0
    R[2, 2] = 1.0
    o[:] = 0.0


@njit(cache=True, inline="always")
def turn_frame_cs(
    R: FloatArray, pts: FloatArray, start: int, z: FloatArray, o: FloatArray, c: float, s: float
) -> None:
    """In place: joint frame (R (3, 3), origin o (3,) [m], axis z (3,)) turned about z by the angle of
    cosine `c` and sine `s`: ``R <- R · RotZ``, and the downstream rows ``pts[start:]`` (K, 3) [m] turned
    along (Rodrigues); o and z do not change."""
    _rotate_points_cs(pts, start, z, o, c, s)
    for r in range(3):
        r0 = R[r, 0]
        r1 = R[r, 1]
        R[r, 0] = r0 * c + r1 * s
        R[r, 1] = -r0 * s + r1 * c


@njit(cache=True, inline="always")
def _rotate_points_cs(pts: FloatArray, start: int, z: FloatArray, o: FloatArray, c: float, s: float) -> None:
    """`_rotate_points_about_axis` given the angle's cosine `c` and sine `s`."""
    for j in range(start, pts.shape[0]):
        v0 = pts[j, 0] - o[0]
        v1 = pts[j, 1] - o[1]
        v2 = pts[j, 2] - o[2]
        kv = z[0] * v0 + z[1] * v1 + z[2] * v2
        w0 = z[1] * v2 - z[2] * v1
        w1 = z[2] * v0 - z[0] * v2
        w2 = z[0] * v1 - z[1] * v0
        k1 = kv * (1.0 - c)
        pts[j, 0] = o[0] + v0 * c + w0 * s + z[0] * k1
        pts[j, 1] = o[1] + v1 * c + w1 * s + z[1] * k1
        pts[j, 2] = o[2] + v2 * c + w2 * s + z[2] * k1


@njit(cache=True)
def forward_stage_into(lengths: FloatArray, pts: FloatArray, target: FloatArray, pf_out: FloatArray) -> None:
    """Eq. 19: forward-stage positions ``p'`` (N+1, 3) [m] from current positions `pts` (N+1, 3).

    ``p'_E = target``; ``p'_k`` lies on the line from ``p'_{k+1}`` to the current ``p_k`` at distance
    ``l_k``. If ``p_k`` coincides with ``p'_{k+1}`` the current link direction ``p_k - p_{k+1}`` is used,
    and if that is undefined too (a zero-length link) ``p'_k = p'_{k+1}``.
    """
    n = lengths.shape[0]
    for r in range(3):
        pf_out[n, r] = target[r]
    for k in range(n - 1, -1, -1):
        d0 = pts[k, 0] - pf_out[k + 1, 0]
        d1 = pts[k, 1] - pf_out[k + 1, 1]
        d2 = pts[k, 2] - pf_out[k + 1, 2]
        dn = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if dn <= _EPS_DIR:
            d0 = pts[k, 0] - pts[k + 1, 0]
            d1 = pts[k, 1] - pts[k + 1, 1]
            d2 = pts[k, 2] - pts[k + 1, 2]
            dn = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if dn > _EPS_DIR:
            # Unit vector first, then the length: finite even for tiny dn.
            pf_out[k, 0] = pf_out[k + 1, 0] + (d0 / dn) * lengths[k]
            pf_out[k, 1] = pf_out[k + 1, 1] + (d1 / dn) * lengths[k]
            pf_out[k, 2] = pf_out[k + 1, 2] + (d2 / dn) * lengths[k]
        else:
            pf_out[k, 0] = pf_out[k + 1, 0]
            pf_out[k, 1] = pf_out[k + 1, 1]
            pf_out[k, 2] = pf_out[k + 1, 2]


@njit(cache=True)
def fabrik_paper_operation_into(
    arm: ArmArrays,
    q: FloatArray,
    target: FloatArray,
    pts: FloatArray,
    pf: FloatArray,
    frame: FloatArray,
    q_out: FloatArray,
) -> None:
    """One paper-FABRIK operation (Eq. 19-30) from `q` towards `target`; the new angles go to `q_out`.

    Args:
        arm: the arm; every q_out[i] is clamped to its joint limits [lo_i, hi_i] (``±inf`` allowed).
        q: (N,) start configuration [rad]. target: (3,) end-effector target p_new [m].
        pts: (N+1, 3) scratch; on return it holds ``FK(q_out)`` (joint origins 1..N, end-effector), so
            ``pts[N]`` is the new node p''_E of Eq. 30.
        pf: (N+1, 3) scratch; on return it holds the forward-stage positions p' of Eq. 19.
        frame: (5, 3) scratch (rows 0-2: rotation of the current joint frame, row 3: its origin, row 4:
            its z axis).
        q_out: (N,) output angles [rad]. It may alias `q` (q is read in full before q_out is written).
    """
    rot, trans, lengths, lo, hi = arm.rot, arm.trans, arm.lengths, arm.lo, arm.hi
    n = q.shape[0]
    joint_positions_into(arm, q, pts)
    # Forward stage, Eq. 19, on the joint positions of the start configuration.
    forward_stage_into(lengths, pts, target, pf)
    for i in range(n):
        q_out[i] = q[i]
    scale = np.sqrt(pts[0, 0] ** 2 + pts[0, 1] ** 2 + pts[0, 2] ** 2) + np.sum(lengths)
    eps = _EPS_REL * scale + 1e-300
    # Backward stage, Eq. 20-28. frame holds the frame of joint i-1 with its final angle (the base frame
    # for i = 0); pts[i+1:] always holds the downstream points with joints 1..i-1 already updated.
    R = frame[:3]
    o = frame[3]
    base_frame_into(R, o)
    z = frame[4]
    for i in range(n):
        # Frame i with the current angle: its z axis and origin do not depend on q_i (Eq. 1-3).
        step_joint_arrays(R, o, rot[i], trans[i], np.cos(q_out[i]), np.sin(q_out[i]))
        z[0] = R[0, 2]
        z[1] = R[1, 2]
        z[2] = R[2, 2]
        # Eq. 21-24 / 29: first downstream point off the axis z_i (normally p_{i+1}).
        j = i + 1
        while j <= n and _in_plane_norm(z, pts[j, 0] - o[0], pts[j, 1] - o[1], pts[j, 2] - o[2]) <= eps:
            j += 1
        delta = 0.0
        if j <= n and _in_plane_norm(z, pf[j, 0] - o[0], pf[j, 1] - o[1], pf[j, 2] - o[2]) > eps:
            delta = in_plane_signed_angle(
                z[0],
                z[1],
                z[2],
                pts[j, 0] - o[0],
                pts[j, 1] - o[1],
                pts[j, 2] - o[2],
                pf[j, 0] - o[0],
                pf[j, 1] - o[1],
                pf[j, 2] - o[2],
            )
        # Eq. 26 / 28 with the joint limits (Eq. 17).
        q_new = min(max(q_out[i] + delta, lo[i]), hi[i])
        applied = q_new - q_out[i]
        q_out[i] = q_new
        if applied != 0.0:
            # Frame i takes its final angle, R_i <- R_i · RotZ(applied), and the points downstream turn.
            turn_frame_cs(R, pts, i + 1, z, o, np.cos(applied), np.sin(applied))
    # Eq. 30: the joint positions are FK of the backward stage's angles, which pts already holds: each
    # turn rotated the points downstream of its joint by the angle applied (no second FK: a quarter of
    # the operation's time; the positions agree with FK(q_out) to about 1e-15 m).


@njit(cache=True)
def fabrik_paper_operation(arm: ArmArrays, q: FloatArray, target: FloatArray) -> FloatArray:
    """Allocating convenience form of `fabrik_paper_operation_into`: returns the new angles (N,) [rad]."""
    n = arm.lengths.shape[0]
    q_out = np.empty(n)
    pts = np.empty((n + 1, 3))
    fabrik_paper_operation_into(arm, q, target, pts, np.empty((n + 1, 3)), np.empty((5, 3)), q_out)
    return q_out


@njit(cache=True)
def fabrik_paper_solve(
    arm: ArmArrays, q0: FloatArray, target: FloatArray, max_ops: int, tol: float, errors_out: FloatArray
) -> tuple[FloatArray, int, float]:
    """Repeat paper-FABRIK operations from `q0` until ``|p_E - target| <= tol`` [m] or `max_ops` ran.

    Args:
        q0: (N,) start angles [rad]; target: (3,) [m]; tol [m].
        errors_out: (>= max_ops,) on return ``errors_out[k]`` is ``|p_E - target|`` [m] after operation
            k + 1, for k < ops_used; later entries are left untouched.

    Returns:
        (q, ops_used, final_error): the final angles (N,) [rad], the number of operations performed (0 if
        q0 already meets tol), and ``|FK(q)_E - target|`` [m].
    """
    n = arm.lengths.shape[0]
    pts = np.empty((n + 1, 3))
    pf = np.empty((n + 1, 3))
    frame = np.empty((5, 3))
    q = q0.copy()
    joint_positions_into(arm, q, pts)
    err = distance3(pts[n], target)
    ops = 0
    while ops < max_ops and err > tol:
        fabrik_paper_operation_into(arm, q, target, pts, pf, frame, q)
        err = distance3(pts[n], target)
        errors_out[ops] = err
        ops += 1
    return q, ops, err
