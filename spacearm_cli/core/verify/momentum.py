"""The verifier's own momentum model and base integration, in plain numpy (Eq. 6-7; no kernel reused).

The same equations as the planner's compiled `floating.momentum` (derivation there), written again
with numpy so that a free-floating path is re-integrated independently: H_b and H_bm in base axes from
forward kinematics the caller passes (the verifier's own), the base twist of Eq. 7, RK4 along a
straight joint-space edge, batched over configurations, and a proven bound on how fast the arm can move
along an edge (`point_speed_bounds_np`), which the certificate of a free-floating edge needs.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.floating.mass import MassProperties
from spacearm_cli.core.types import Chain


def quat_to_matrix(quat: FloatArray) -> FloatArray:
    """Rotation matrix (3, 3) of a quaternion ``(w, x, y, z)`` (normalised here): ``v_I = R v_b``."""
    return quat_matrices_np(np.asarray(quat, dtype=np.float64)[None, :])[0]


def quat_matrices_np(quats: FloatArray) -> FloatArray:
    """Rotation matrices (K, 3, 3) of quaternions (K, 4) ``(w, x, y, z)``, normalised here."""
    w, x, y, z = (quats / np.linalg.norm(quats, axis=1, keepdims=True)).T
    R = np.empty((quats.shape[0], 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)
    R[:, 1, 0], R[:, 1, 1], R[:, 1, 2] = 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)
    R[:, 2, 0], R[:, 2, 1], R[:, 2, 2] = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)
    return R


def _quat_rate(quat: FloatArray, w_body: FloatArray) -> FloatArray:
    """``d quat/dt = ½ quat ⊗ (0, ω^b)`` with ω^b the angular velocity in base-frame axes, for (K, 4)
    quaternions and (K, 3) rates."""
    qw, qx, qy, qz = quat.T
    wx, wy, wz = w_body.T
    rate = np.empty(quat.shape)
    rate[:, 0] = -qx * wx - qy * wy - qz * wz
    rate[:, 1] = qw * wx + qy * wz - qz * wy
    rate[:, 2] = qw * wy - qx * wz + qz * wx
    rate[:, 3] = qw * wz + qx * wy - qy * wx
    return 0.5 * rate


def _rate_matrices(w_body: FloatArray) -> FloatArray:
    """A(ω^b) (K, 4, 4) with ``½ quat ⊗ (0, ω^b) = A quat``, for (K, 3) rates: `_quat_rate` as a matrix."""
    wx, wy, wz = w_body.T
    A = np.zeros((w_body.shape[0], 4, 4))
    A[:, 0, 1], A[:, 0, 2], A[:, 0, 3] = -wx, -wy, -wz
    A[:, 1, 0], A[:, 1, 2], A[:, 1, 3] = wx, wz, -wy
    A[:, 2, 0], A[:, 2, 1], A[:, 2, 3] = wy, -wz, wx
    A[:, 3, 0], A[:, 3, 1], A[:, 3, 2] = wz, wy, -wx
    return 0.5 * A


def _skew(x: FloatArray) -> FloatArray:
    """``S(x)`` with ``S(x) y = x × y``, broadcast over leading axes: (..., 3, 3)."""
    x = np.asarray(x, dtype=np.float64)
    S = np.zeros((*x.shape[:-1], 3, 3))
    S[..., 0, 1], S[..., 0, 2], S[..., 1, 2] = -x[..., 2], x[..., 1], -x[..., 0]
    S[..., 1, 0], S[..., 2, 0], S[..., 2, 1] = x[..., 2], -x[..., 1], x[..., 0]
    return S


def _parallel_axis(m: FloatArray, c: FloatArray) -> FloatArray:
    """``m S(c)ᵀ S(c) = m (|c|² E − c cᵀ)`` broadcast over leading axes: (..., 3, 3)."""
    cc = np.einsum("...a,...b->...ab", c, c)
    return m[..., None, None] * (np.einsum("...a,...a->...", c, c)[..., None, None] * np.eye(3) - cc)


def momentum_base_axes_np(
    mass: MassProperties, frames: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """H_b (..., 6, 6), H_bm (..., 6, N) in base-frame axes (Eq. 6, derivation in the module docstring),
    and p_E (..., 3).

    `frames` (..., N+1, 4, 4): forward kinematics of one or several configurations, ``T_base_1 ..
    T_base_N, T_base_E``; leading axes are kept.
    """
    R = frames[..., :-1, :3, :3]  # (..., N, 3, 3) ^b R_k
    p = frames[..., :-1, :3, 3]  # (..., N, 3) joint k's origin in Σ_b
    z = R[..., :, 2]  # (..., N, 3) joint k's axis in Σ_b
    m = mass.link_masses
    c = p + np.einsum("...kab,kb->...ka", R, mass.link_coms)  # link centres of mass in Σ_b
    # Each link's inertia about the base origin, in base axes: R I Rᵀ + m S(c)ᵀ S(c).
    J = R @ mass.link_inertias @ np.swapaxes(R, -1, -2) + _parallel_axis(np.broadcast_to(m, c.shape[:-1]), c)
    # Suffix sums over the links outboard of joint j (links j..N).
    Msuf = np.cumsum(m[::-1])[::-1]
    Csuf = np.flip(np.cumsum(np.flip(m[:, None] * c, axis=-2), axis=-2), axis=-2)
    Jsuf = np.flip(np.cumsum(np.flip(J, axis=-3), axis=-3), axis=-3)

    mb = mass.base_mass
    cb = mass.base_com
    M = mb + Msuf[0]
    rho_G = (mb * cb + Csuf[..., 0, :]) / M
    Hw = mass.base_inertia + mb * (np.dot(cb, cb) * np.eye(3) - np.outer(cb, cb)) + Jsuf[..., 0, :, :]
    S = _skew(rho_G)
    lead = frames.shape[:-3]
    H_b = np.empty((*lead, 6, 6))
    H_b[..., :3, :3] = M * np.eye(3)
    H_b[..., :3, 3:] = -M * S
    H_b[..., 3:, :3] = M * S
    H_b[..., 3:, 3:] = Hw

    n = frames.shape[-3] - 1
    H_bm = np.empty((*lead, 6, n))
    H_bm[..., :3, :] = np.swapaxes(np.cross(z, Csuf - Msuf[:, None] * p), -1, -2)
    H_bm[..., 3:, :] = np.swapaxes(
        np.einsum("...kab,...kb->...ka", Jsuf, z) - np.cross(Csuf, np.cross(z, p)), -1, -2
    )
    return H_b, H_bm, frames[..., -1, :3, 3].copy()


def base_twist_np(H_b: FloatArray, H_bm: FloatArray, qdot: FloatArray) -> FloatArray:
    """Eq. 7, zero initial momentum: ``[v_b; ω_b] = −H_b⁻¹ H_bm q̇`` (..., 6) [m/s, rad/s], in the axes of
    H, for one H or a stack of them."""
    rhs = H_bm @ np.asarray(qdot, dtype=np.float64)
    return np.asarray(-np.linalg.solve(H_b, rhs[..., None])[..., 0], dtype=np.float64)


def base_twists_np(mass: MassProperties, frames: FloatArray, dq: FloatArray) -> FloatArray:
    """The base twist per unit s (K, 6) [m, rad] in base axes of K configurations (their frames (K, N+1,
    4, 4)) moving along dq: Eq. 7 (it depends on q(s) only, not on the base pose)."""
    H_b, H_bm, _ = momentum_base_axes_np(mass, frames)
    return base_twist_np(H_b, H_bm, dq)


def rk4_step_np(
    quat: FloatArray, r: FloatArray, t0: FloatArray, tm: FloatArray, t1: FloatArray, h: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """One RK4 step of length h (K,) of K base poses (quat (K, 4), r_b (K, 3)) with the base twists (K, 6)
    per unit s at the step's start, middle and end: ``d quat/ds = ½ quat ⊗ (0, ω^b)``, ``d r_b/ds =
    R(quat) v^b``. Returns the poses (quaternions normalised) after the step."""
    h = np.asarray(h, dtype=np.float64)[:, None]

    def rate(qt: FloatArray, tw: FloatArray) -> tuple[FloatArray, FloatArray]:
        return _quat_rate(qt, tw[:, 3:]), (quat_matrices_np(qt) @ tw[:, :3, None])[:, :, 0]

    k1q, k1r = rate(quat, t0)
    k2q, k2r = rate(quat + 0.5 * h * k1q, tm)
    k3q, k3r = rate(quat + 0.5 * h * k2q, tm)
    k4q, k4r = rate(quat + h * k3q, t1)
    quat = quat + (h / 6.0) * (k1q + 2 * k2q + 2 * k3q + k4q)
    quat = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    return quat, r + (h / 6.0) * (k1r + 2 * k2r + 2 * k3r + k4r)


def integrate_edge_np(
    chain: Chain,
    mass: MassProperties,
    q0: FloatArray,
    q1: FloatArray,
    quat: FloatArray,
    r: FloatArray,
    steps: int,
    frames_fn: Callable[[Chain, FloatArray], FloatArray],
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The base pose along the edge q0 -> q1 from (quat, r): the same RK4 as the planner's compiled
    `floating.base_motion.integrate_edge`, in numpy, with the forward kinematics `frames_fn(chain, Q)` ->
    (K, N+1, 4, 4) of the caller (the verifier's own) for K configurations Q (K, N).
    Returns quats (steps+1, 4), r_b (steps+1, 3) at s = k/steps, and the base twist per unit s in base
    axes at those parameters, (steps+1, 6) [m, rad].
    """
    dq = q1 - q0
    # Base twist per unit s in base axes at the RK4 nodes s = k h / 2 (it depends on q(s) only).
    nodes = 2 * steps + 1
    Q = q0 + (np.arange(nodes) / (nodes - 1))[:, None] * dq
    twist = base_twists_np(mass, frames_fn(chain, Q), dq)

    # The quaternion's equation is linear (d quat/ds = A(ω) quat), so each RK4 step is a 4x4 matrix,
    # built for all steps at once; normalising commutes with it. Only the product runs step by step, and
    # the position's stage rates (R(stage quaternion) v) are then summed for all steps at once.
    h = 1.0 / steps
    E = np.eye(4)
    A0, Am, A1 = (_rate_matrices(twist[i : i + 2 * steps - 1 : 2, 3:]) for i in (0, 1, 2))
    S2 = E + (0.5 * h) * A0
    S3 = E + (0.5 * h) * Am @ S2
    S4 = E + h * Am @ S3
    M = E + (h / 6.0) * (A0 + 2.0 * Am @ S2 + 2.0 * Am @ S3 + A1 @ S4)
    quats = np.empty((steps + 1, 4))
    quats[0] = quat
    qt = quats[0]
    for k in range(steps):
        qt = M[k] @ qt
        qt = qt / np.linalg.norm(qt)
        quats[k + 1] = qt
    start = quats[:-1, :, None]
    v0, vm, v1 = (twist[i : i + 2 * steps - 1 : 2, :3, None] for i in (0, 1, 2))
    rates = (
        quat_matrices_np(quats[:-1]) @ v0
        + 2.0 * quat_matrices_np((S2 @ start)[:, :, 0]) @ vm
        + 2.0 * quat_matrices_np((S3 @ start)[:, :, 0]) @ vm
        + quat_matrices_np((S4 @ start)[:, :, 0]) @ v1
    )[:, :, 0]
    pos = np.empty((steps + 1, 3))
    pos[0] = r
    pos[1:] = np.asarray(r, dtype=np.float64) + np.cumsum((h / 6.0) * rates, axis=0)
    return quats, pos, twist[::2].copy()


def point_speed_bounds_np(
    chain: Chain, reaches: tuple[FloatArray, FloatArray], mass: MassProperties, dq: FloatArray
) -> tuple[float, FloatArray]:
    """(The largest of `capsule_speed_bounds_np`'s speeds in Σ_I [m], each capsule's relative speed (C,))."""
    inertial, u = capsule_speed_bounds_np(chain, reaches, mass, dq)
    return float(np.max(inertial)), u


def capsule_speed_bounds_np(
    chain: Chain, reaches: tuple[FloatArray, FloatArray], mass: MassProperties, dq: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Proven bounds on how fast the arm moves along any straight edge q0 -> q0 + dq of a free-floating
    base with zero momentum, per unit of the edge parameter s: (each capsule's largest point speed in Σ_I
    (C,) [m], each capsule's largest point speed relative to the base (C,) [m]).

    Only constants of the chain are used: o_1, the distances ℓ_i = |o_{i+1} − o_i| of consecutive joint
    origins, and `reaches` = (e, f) (N,) each, how far link i's segment reaches from o_i and from o_{i+1}
    (`kinematics.link_reaches_np`; per capsule, each rigid in its link's frame). "The chain length" from
    o_j to a point x of a capsule on link i below is ℓ_j + … + ℓ_{i−1} + e (j ≤ i), or f + ℓ_{i+1} + … +
    ℓ_{j−1} (j > i); the speeds u_i and bounds D_i below are per capsule.
    Proof sketch, all vectors in base axes, ``·̇`` = d/ds relative to the base, link i rigid in frame i:

    - A point x of link i moves relative to the base at ``ẋ = Σ_{j≤i} Δq_j z_j × (x − o_j)``, and
      ``|x − o_j|`` is at most the chain length from o_j to x, so ``|ẋ| ≤ u_i = Σ_{j≤i} |Δq_j| (ℓ_j + … +
      ℓ_{i−1} + e_i)`` on the segment, ``|ċ_i| ≤ C_i = Σ_{j≤i} |Δq_j| (ℓ_j + … + ℓ_{i−1} + |r_i|)`` at its
      centre of mass c_i = o_i + R_i r_i; its angular velocity relative to the base is at most ``Ω_i =
      Σ_{j≤i} |Δq_j|``.
    - Zero linear momentum (Eq. 6-7, top rows) fixes the system's centre of mass ρ_G: the base's origin
      moves at ``v = −ω × ρ_G − ρ̇_G``, ``ρ̇_G = Σ m_i ċ_i / M``, so x moves in Σ_I at ``|ω × (x − ρ_G) −
      ρ̇_G + ẋ| ≤ |ω| D_i + Σ m_i C_i / M + u_i``, D_i bounding ``|x − ρ_G|`` on segment i.
    - Zero angular momentum, taken about G (equal to that about the base origin when the linear momentum
      is zero, and free of the translation): ``I_G(q) ω = −Σ_i (R_i I_i R_iᵀ Ω⃗_i + m_i (c_i − ρ_G) × ċ_i)``
      with I_G the whole system's inertia about G, which is the base's and the links' own inertias plus
      positive semi-definite parallel-axis terms, so ``λ_min(I_G) ≥ λ = λ_min(I_b) + Σ λ_min(I_i)`` in every
      configuration, and ``|ω| ≤ (Σ_i λ_max(I_i) Ω_i + m_i G_i C_i) / λ``, G_i bounding ``|c_i − ρ_G|``.
    - ρ_G is the mass-weighted mean of the centres of mass, so ``|y − ρ_G| ≤ Σ_k m_k |y − c_k| / M`` for any
      y, each ``|y − c_k|`` bounded by the chain lengths between them (through o_1 and |c_b − o_1| for the
      base's c_b).

    Each step is a triangle inequality, so the bound holds in every configuration (it is loose where the
    spacecraft is light: λ ignores the arm's parallel-axis terms).
    """
    k = capsule_speed_constants_np(chain, reaches, mass)
    omega, drift, u = base_speeds_np(k, dq)
    return omega * k.D + drift + u, u


def base_speeds_np(k: SpeedConstants, dq: FloatArray) -> tuple[float, float, FloatArray]:
    """The parts of `capsule_speed_bounds_np` along the edge with joint step dq: (the bound on |ω| [rad],
    on the centre of mass's speed relative to the base Σ m_i C_i / M [m], each capsule's relative speed u
    (C,) [m]), per unit s."""
    adq = np.abs(np.asarray(dq, dtype=np.float64))
    n = adq.shape[0]
    u, C = np.zeros(k.reach.shape[0]), np.zeros(n)
    for j in range(n):  # summed joint by joint, in joint order (as the compiled twin)
        u = u + np.where(j <= k.links, adq[j] * (k.reach - k.cum[j]), 0.0)
        C = C + np.where(j <= np.arange(n), adq[j] * (k.cum - k.cum[j] + k.rr), 0.0)
    Om = np.cumsum(adq)
    spin, drift = 0.0, 0.0
    for i in range(n):
        spin = spin + (k.lam_max[i] * Om[i] + k.m[i] * k.G[i] * C[i])
        drift = drift + k.m[i] * C[i]
    return spin / k.lam, drift / k.M, u


def body_speed_bounds_np(k: SpeedConstants, dq: FloatArray) -> FloatArray:
    """Proven bounds (B,) [m per unit s] on how fast each shape of the spacecraft's body moves in Σ_I along
    the edge with joint step dq: a body point x is fixed in the base frame, so it moves at ``|ω × (x −
    ρ_G) − ρ̇_G| ≤ |ω| D_b + Σ m_i C_i / M`` (`capsule_speed_bounds_np`'s proof without the relative term),
    D_b bounding ``|x − ρ_G|`` over the shape (`SpeedConstants.D_body`)."""
    omega, drift, _ = base_speeds_np(k, dq)
    return omega * k.D_body + drift


class SpeedConstants(NamedTuple):
    """The constants of a chain and its masses in `capsule_speed_bounds_np` (names as there)."""

    links: NDArray[np.int64]  # (C,) each capsule's link
    cum: FloatArray  # (N,) chain length from o_1 to o_1..o_N [m]
    reach: FloatArray  # (C,) chain length from o_1 to the far end of each capsule's axis [m]
    rr: FloatArray  # (N,) |r_i| [m]
    m: FloatArray  # (N,) link masses [kg]
    M: float  # the system's mass [kg]
    G: FloatArray  # (N,) bounds on |c_i − ρ_G| [m]
    D: FloatArray  # (C,) bounds on |x − ρ_G| over capsule c's axis [m]
    lam_max: FloatArray  # (N,) λ_max(I_i) [kg m²]
    lam: float  # λ_min(I_b) + Σ λ_min(I_i) [kg m²]
    D_body: FloatArray  # (B,) bounds on |x − ρ_G| over each shape of the spacecraft's body [m]


def capsule_speed_constants_np(
    chain: Chain,
    reaches: tuple[FloatArray, FloatArray],
    mass: MassProperties,
    body: tuple[FloatArray, FloatArray] | None = None,
) -> SpeedConstants:
    """What `capsule_speed_bounds_np` and `body_speed_bounds_np` need that does not depend on the edge
    (see there); `body` = (each body shape's extreme points (B, 8, 3) in the base frame, repeated to 8
    where fewer, and its radius (B,)) [m] (`body.body_extremes_np`), none by default."""
    steps = np.linalg.norm(chain.origins[1:, :3, 3], axis=1)  # ℓ_1..ℓ_N (ℓ_N: o_N to the end-effector)
    e, f = reaches
    n = steps.shape[0]
    cum = np.concatenate([[0.0], np.cumsum(steps[:-1])])  # chain length from o_1 to o_1..o_N
    rr = np.linalg.norm(mass.link_coms, axis=1)  # |r_i|
    links = chain.capsule_links
    mine = np.arange(n)[None, :] <= links[:, None]  # [c, j]: joint j moves capsule c
    reach = cum[links] + e  # chain length from o_1 to the far end of each capsule's axis
    m, mb = mass.link_masses, mass.base_mass
    M = mb + float(np.sum(m))
    eb = float(np.linalg.norm(mass.base_com - chain.origins[0, :3, 3]))  # |c_b − o_1|
    # |c_i − c_k| ≤ |r_i| + |r_k| + chain length between o_i and o_k (0 for i = k).
    cc = rr[:, None] + rr[None, :] + np.abs(cum[:, None] - cum[None, :])
    np.fill_diagonal(cc, 0.0)
    G = (mb * (eb + cum + rr) + cc @ m) / M
    # x on capsule c (link i) to c_k: |r_k| + the chain length from o_k to x.
    beyond = cum[None, :] - (cum + steps)[links][:, None] + f[:, None]
    xc = rr[None, :] + np.where(mine, reach[:, None] - cum[None, :], beyond)
    D = (mb * (eb + reach) + xc @ m) / M
    lam_links = np.linalg.eigvalsh(mass.link_inertias)  # (N, 3) ascending
    lam = float(np.linalg.eigvalsh(mass.base_inertia)[0] + np.sum(lam_links[:, 0]))
    # A body point x to c_k: |x − o_1| + the chain length from o_1 to o_k + |r_k|; to c_b directly. The
    # bound is convex in x, so its largest over a shape is at an extreme point, plus the radius.
    D_body = np.zeros(0)
    if body is not None and body[0].shape[0]:
        x, radius = body
        o1 = chain.origins[0, :3, 3]
        to_links = np.linalg.norm(x - o1, axis=2)[..., None] + (cum + rr)  # (B, 8, N)
        to_base = np.linalg.norm(x - mass.base_com, axis=2)  # (B, 8)
        D_body = np.max((mb * to_base + to_links @ m) / M, axis=1) + radius
    return SpeedConstants(
        links, cum, reach, rr, m, M, G, D, np.array(lam_links[:, 2], dtype=np.float64), lam, D_body
    )
