"""The verifier's own momentum model and base integration, in plain numpy (Eq. 6-7; no kernel reused).

The same equations as the planner's compiled `floating.momentum` (derivation there), written again
with numpy so that a free-floating path is re-integrated independently: H_b and H_bm in base axes from
forward kinematics the caller passes (the verifier's own), the base twist of Eq. 7, and RK4 along a
straight joint-space edge.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.floating.mass import MassProperties


def quat_to_matrix(quat: FloatArray) -> FloatArray:
    """Rotation matrix (3, 3) of a quaternion ``(w, x, y, z)`` (normalised here): ``v_I = R v_b``."""
    w, x, y, z = np.asarray(quat, dtype=np.float64) / np.linalg.norm(quat)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _quat_rate(quat: FloatArray, w_body: FloatArray) -> FloatArray:
    """``d quat/dt = ½ quat ⊗ (0, ω^b)`` with ω^b the angular velocity in base-frame axes."""
    qw, qx, qy, qz = quat
    wx, wy, wz = w_body
    return 0.5 * np.array(
        [
            -qx * wx - qy * wy - qz * wz,
            qw * wx + qy * wz - qz * wy,
            qw * wy - qx * wz + qz * wx,
            qw * wz + qx * wy - qy * wx,
        ]
    )


def _skew(x: FloatArray) -> FloatArray:
    return np.array([[0.0, -x[2], x[1]], [x[2], 0.0, -x[0]], [-x[1], x[0], 0.0]])


def _parallel_axis(m: FloatArray, c: FloatArray) -> FloatArray:
    """``m S(c)ᵀ S(c) = m (|c|² E − c cᵀ)`` broadcast over leading axes: (..., 3, 3)."""
    cc = np.einsum("...a,...b->...ab", c, c)
    return m[..., None, None] * (np.einsum("...a,...a->...", c, c)[..., None, None] * np.eye(3) - cc)


def momentum_base_axes_np(
    dh: FloatArray, mass: MassProperties, frames: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """H_b (6,6), H_bm (6,N) in base-frame axes (Eq. 6, derivation in the module docstring), and p_E (3,).

    `frames` (N+1, 4, 4): forward kinematics of the configuration, ``T_base_1 .. T_base_N, T_base_E``.
    """
    R = frames[:-1, :3, :3]  # (N, 3, 3) ^b R_k
    p = frames[:-1, :3, 3]  # (N, 3) joint k's origin in Σ_b
    z = R[:, :, 2]  # (N, 3) joint k's axis in Σ_b
    m = mass.link_masses
    c = p + np.einsum("kab,kb->ka", R, mass.link_coms)  # link centres of mass in Σ_b
    # Each link's inertia about the base origin, in base axes: R I Rᵀ + m S(c)ᵀ S(c).
    J = R @ mass.link_inertias @ np.swapaxes(R, 1, 2) + _parallel_axis(m, c)
    # Suffix sums over the links outboard of joint j (links j..N).
    Msuf = np.cumsum(m[::-1])[::-1]
    Csuf = np.cumsum((m[:, None] * c)[::-1], axis=0)[::-1]
    Jsuf = np.cumsum(J[::-1], axis=0)[::-1]

    mb = mass.base_mass
    cb = mass.base_com
    M = mb + Msuf[0]
    rho_G = (mb * cb + Csuf[0]) / M
    Hw = mass.base_inertia + mb * (np.dot(cb, cb) * np.eye(3) - np.outer(cb, cb)) + Jsuf[0]
    S = _skew(rho_G)
    H_b = np.empty((6, 6))
    H_b[:3, :3] = M * np.eye(3)
    H_b[:3, 3:] = -M * S
    H_b[3:, :3] = M * S
    H_b[3:, 3:] = Hw

    n = dh.shape[0]
    H_bm = np.empty((6, n))
    H_bm[:3] = np.cross(z, Csuf - Msuf[:, None] * p).T
    H_bm[3:] = (np.einsum("kab,kb->ka", Jsuf, z) - np.cross(Csuf, np.cross(z, p))).T
    return H_b, H_bm, frames[-1, :3, 3].copy()


def base_twist_np(H_b: FloatArray, H_bm: FloatArray, qdot: FloatArray) -> FloatArray:
    """Eq. 7, zero initial momentum: ``[v_b; ω_b] = −H_b⁻¹ H_bm q̇`` (6,) [m/s, rad/s], in the axes of H."""
    return np.asarray(-np.linalg.solve(H_b, H_bm @ np.asarray(qdot, dtype=np.float64)), dtype=np.float64)


def integrate_edge_np(
    dh: FloatArray,
    ee: FloatArray,
    mass: MassProperties,
    q0: FloatArray,
    q1: FloatArray,
    quat: FloatArray,
    r: FloatArray,
    steps: int,
    frames_fn: Callable[[FloatArray, FloatArray, FloatArray], FloatArray],
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The base pose along the edge q0 -> q1 from (quat, r): the same RK4 as the planner's compiled
    `floating.momentum.integrate_edge`, in numpy, with the forward kinematics `frames_fn(dh, ee, q)` ->
    (N+1, 4, 4) of the caller (the verifier's own).
    Returns quats (steps+1, 4), r_b (steps+1, 3) at s = k/steps, and the base twist per unit s in base
    axes at those parameters, (steps+1, 6) [m, rad].
    """
    dq = q1 - q0
    # Base twist per unit s in base axes at the RK4 nodes s = k h / 2 (it depends on q(s) only).
    nodes = 2 * steps + 1
    twist = np.empty((nodes, 6))
    for k in range(nodes):
        qk = q0 + (k / (nodes - 1)) * dq
        H_b, H_bm, _ = momentum_base_axes_np(dh, mass, frames_fn(dh, ee, qk))
        twist[k] = base_twist_np(H_b, H_bm, dq)

    quats = np.empty((steps + 1, 4))
    pos = np.empty((steps + 1, 3))
    quats[0] = quat
    pos[0] = r
    h = 1.0 / steps

    def rate(qt: FloatArray, tw: FloatArray) -> tuple[FloatArray, FloatArray]:
        return _quat_rate(qt, tw[3:]), quat_to_matrix(qt) @ tw[:3]

    for k in range(steps):
        t0, tm, t1 = twist[2 * k], twist[2 * k + 1], twist[2 * k + 2]
        k1q, k1r = rate(quat, t0)
        k2q, k2r = rate(quat + 0.5 * h * k1q, tm)
        k3q, k3r = rate(quat + 0.5 * h * k2q, tm)
        k4q, k4r = rate(quat + h * k3q, t1)
        quat = quat + (h / 6.0) * (k1q + 2 * k2q + 2 * k3q + k4q)
        quat /= np.linalg.norm(quat)
        r = r + (h / 6.0) * (k1r + 2 * k2r + 2 * k3r + k4r)
        quats[k + 1] = quat
        pos[k + 1] = r
    return quats, pos, twist[::2].copy()
