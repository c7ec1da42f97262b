"""The verifier's forward kinematics in numpy (Eq. 2-3, over the general joint model of `core.joints`):
joint frames, capsule axes, the constants bounding where each capsule reaches, and base-frame points
placed in the inertial frame by base poses. Sums are written out in index order, so that the compiled
twins (`compiled_geometry`) repeat them to the last bit."""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.types import Chain
from spacearm_cli.core.verify.momentum import quat_matrices_np


def frames_np(chain: Chain, Q: FloatArray) -> FloatArray:
    """``^0T_i`` (i = 1..N) and ``^0T_E`` for K configurations Q (K, N) [rad]: (K, N+1, 4, 4) (Eq. 3):
    ``T_i = T_{i−1} · O_i · RotZ(q_i)`` over the chain's fixed transforms O (`core.joints`).

    The products are written out, each entry's sum in the order of the matrix index (not `@`, whose BLAS
    kernels fuse and reorder), so that the compiled forward kinematics (`compiled_geometry._fk`) repeats
    them to the last bit; the fixed transforms' bottom rows are [0, 0, 0, 1], so only the top three rows
    are formed."""
    Q = np.atleast_2d(np.asarray(Q, dtype=np.float64))
    k = Q.shape[0]
    origins = chain.origins
    n = origins.shape[0] - 1
    c, s = np.cos(Q), np.sin(Q)
    out = np.zeros((k, n + 1, 4, 4))
    out[:, :, 3, 3] = 1.0
    T = np.array(np.broadcast_to(origins[0, :3], (k, 3, 4)))  # (K, 3, 4): rows 0-2 of T_0 · O_0
    for i in range(n + 1):
        if i:
            Oi = origins[i]
            p = T[:, :, 3].copy()
            T = T[:, :, 0, None] * Oi[0] + T[:, :, 1, None] * Oi[1] + T[:, :, 2, None] * Oi[2]
            T[:, :, 3] += p
        if i < n:  # · RotZ(q_i): only columns 0 and 1 change
            t0, t1 = T[:, :, 0].copy(), T[:, :, 1].copy()
            T[:, :, 0] = t0 * c[:, i, None] + t1 * s[:, i, None]
            T[:, :, 1] = t1 * c[:, i, None] - t0 * s[:, i, None]
        out[:, i, :3] = T
    return out


def points_np(chain: Chain, Q: FloatArray) -> FloatArray:
    """Joint origins and end-effector for K configurations: (K, N+1, 3) [m]."""
    return frames_np(chain, Q)[:, :, :3, 3]


def segments_of_frames_np(chain: Chain, F: FloatArray) -> FloatArray:
    """Each capsule's axis (K, C, 2, 3) [m], its end points placed by its link's frame in F (K, N+1, 4, 4):
    ``R x + p``, the sum written out in index order (as `frames_np`, for the compiled twin)."""
    placed = F[:, chain.capsule_links][:, :, None]  # (K, C, 1, 4, 4): each capsule's link frame
    x = chain.segments[None, :, :, None, :]  # (1, C, 2, 1, 3)
    R = placed[..., :3, :3]
    return R[..., 0] * x[..., 0] + R[..., 1] * x[..., 1] + R[..., 2] * x[..., 2] + placed[..., :3, 3]


def segments_np(chain: Chain, Q: FloatArray) -> FloatArray:
    """Each capsule's axis, its two end points, for K configurations Q (K, N): (K, C, 2, 3) [m]."""
    return segments_of_frames_np(chain, frames_np(chain, Q))


def link_reaches_np(chain: Chain) -> tuple[FloatArray, FloatArray]:
    """Constants of the chain bounding where each capsule's points are [m]: (C,) the farthest of its axis
    from its link i's joint origin o_i, and (C,) from o_{i+1} (the end-effector for link N); both hold in
    every configuration, since the axis is rigid in frame i (both are ℓ_i for a DH link)."""
    seg = chain.segments
    nxt = chain.origins[1:, :3, 3][chain.capsule_links]  # o_{i+1} in frame i, for each capsule
    near = np.linalg.norm(seg, axis=2).max(axis=1)
    far = np.linalg.norm(seg - nxt[:, None, :], axis=2).max(axis=1)
    return near, far


def place_np(P_b: FloatArray, quats: FloatArray, r_b: FloatArray) -> FloatArray:
    """Base-frame points P_b (K, ..., 3) into Σ_I by K base poses: ``R_b x + r_b`` (K, ..., 3) [m], the sum
    written out in index order (as `frames_np`)."""
    flat = P_b.reshape(P_b.shape[0], -1, 1, 3)
    R = quat_matrices_np(quats)[:, None]  # (K, 1, 3, 3)
    placed = R[..., 0] * flat[..., 0] + R[..., 1] * flat[..., 1] + R[..., 2] * flat[..., 2] + r_b[:, None, :]
    return placed.reshape(P_b.shape)
