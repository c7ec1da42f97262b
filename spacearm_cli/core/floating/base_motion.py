"""The free-floating base's motion along joint-space paths, from Python: the inputs checked, an edge's
base poses integrated (RK4, zero momentum) and a whole path's, for the reports and the checks. The
compiled integration itself is `momentum`'s (its frames and conventions are documented there)."""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.errors import InvalidInputError
from spacearm_cli.core.floating.bounds import base_arrays
from spacearm_cli.core.floating.mass import MassProperties

# The compiled kernels write the small matrix products out: no BLAS call per 3x3 or 6x6 product, and
# one fixed order of floating-point operations. An edge's integration evaluates the momentum matrices
# 2·steps + 1 times, so their scratch is allocated once per edge (`MomentumWork`), not per evaluation.
from spacearm_cli.core.floating.momentum import integrate_edge_nb
from spacearm_cli.core.types import Chain


def check_mass_inputs(chain: Chain, mass: MassProperties, q: FloatArray) -> FloatArray:
    """`q` as a contiguous (N,) array, after checking that `mass` describes the chain's N links."""
    q = np.ascontiguousarray(q, dtype=np.float64)
    n = chain.n_joints
    if mass.n_links != n:
        raise InvalidInputError(f"mass properties describe {mass.n_links} links but the chain has {n} joints")
    if q.shape != (n,):
        raise InvalidInputError(f"q: expected shape ({n},), got {q.shape}")
    return q


def integrate_edge(
    chain: Chain,
    mass: MassProperties,
    q0: FloatArray,
    q1: FloatArray,
    quat0: FloatArray,
    r_b0: FloatArray,
    steps: int,
) -> tuple[FloatArray, FloatArray]:
    """Base pose along the straight joint-space edge ``q(s) = q0 + s (q1 − q0)``, s in [0, 1] (Eq. 7).

    The motion is free-floating with zero momentum, so the base pose depends only on the path, not on the
    speed: s is used as time (``q̇ = q1 − q0``). Classical RK4 with `steps` equal steps on the quaternion
    (renormalised after every step) and on the position; the global error is O(steps⁻⁴).

    Args:
        chain, mass: the arm and its mass properties.
        q0, q1: (N,) the edge's ends [rad].
        quat0: (4,) base attitude at s = 0, ``(w, x, y, z)``, base-to-inertial.
        r_b0: (3,) base-frame origin at s = 0 in Σ_I [m].
        steps: number of RK4 steps (>= 1).

    Returns:
        quat (steps+1, 4) unit quaternions and r_b (steps+1, 3) [m] at ``s = k / steps``, k = 0..steps.
    """
    q0 = check_mass_inputs(chain, mass, q0)
    q1 = np.asarray(q1, dtype=np.float64)
    if q1.shape != q0.shape:
        raise InvalidInputError(f"q1: expected shape {q0.shape}, got {q1.shape}")
    steps = int(steps)
    if steps < 1:
        raise InvalidInputError(f"steps must be >= 1, got {steps}")
    quat = np.asarray(quat0, dtype=np.float64).copy()
    if quat.shape != (4,) or not np.linalg.norm(quat) > 1e-12:
        raise InvalidInputError(f"quat0: expected a non-zero (4,) quaternion, got {quat0!r}")
    quat /= np.linalg.norm(quat)
    r = np.asarray(r_b0, dtype=np.float64).copy()
    if r.shape != (3,):
        raise InvalidInputError(f"r_b0: expected shape (3,), got {r.shape}")

    quats = np.empty((steps + 1, 4))
    pos = np.empty((steps + 1, 3))
    base = base_arrays(mass, chain.arrays, q0, steps)
    node_motion = np.empty((2 * steps + 1, 3))
    dq = np.ascontiguousarray(q1 - q0)
    integrate_edge_nb(chain.arrays, base, q0, dq, quat, r, steps, quats, pos, node_motion)
    return quats, pos


def path_base_motion(
    chain: Chain, mass: MassProperties, Q: FloatArray, poses: FloatArray, steps: int = 16
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The base pose along a path, integrated edge by edge from each node's stored pose (for figures).

    Returns the path parameter (E·steps + 1,) (edge k spans [k, k+1]), quaternions (…, 4) and base
    positions (…, 3) [m].
    """
    t = [np.zeros(1)]
    quats = [poses[:1, :4]]
    pos = [poses[:1, 4:]]
    for k in range(Q.shape[0] - 1):
        qk, pk = integrate_edge(chain, mass, Q[k], Q[k + 1], poses[k, :4], poses[k, 4:], steps)
        t.append(k + np.arange(1, steps + 1) / steps)
        quats.append(qk[1:])
        pos.append(pk[1:])
    return np.concatenate(t), np.concatenate(quats), np.concatenate(pos)
