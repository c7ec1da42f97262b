"""Proven bounds on how fast a free-floating spacecraft moves along a straight joint-space edge (the
planner's; the verifier derives and codes its own).

Along an edge ``q(s) = q0 + s Δq``, s in [0, 1], with zero momentum (Eq. 5-7) the base turns at ω(s) and
the system's centre of mass, fixed in Σ_I, moves in the base frame at ρ̇(s) (both per unit s). Both are
functions of q(s) alone (in base axes), and the integration evaluates them exactly at the RK4 half-nodes
(`floating.momentum`). Between two of those, bounds on the rates of change limit how far they can rise
(`edge_bounds`, `interval_speeds_into`), which bounds how fast an inertial point drifts as the base
sees it (`drift_speed`): what the planner grows the obstacles by between the RK4 nodes of an edge
(`floating.pose.obstacles_in_base_into`), what keeps the body clear of them and what bounds the attitude
between the nodes (`floating.spacecraft`). The second-order terms are multiplied by the node spacing, so
their looseness costs little: the speeds' bounds stay close to the largest speeds at the nodes.

Notation (base-frame axes, 0-based joints, d_j = |Δq_j|): joint j at o_j with axis z_j turns links j..N−1;
link k's centre of mass c_k = o_k + R_k r_k (r_k in frame k); ``L(i, j) = ℓ_i + … + ℓ_{j−1}`` the chain
length from o_i to o_j (ℓ_i = |o_{i+1} − o_i|, `ArmArrays.lengths`), ``ℓ(j, k) = L(j, k) + |r_k|``; M the
system's mass, ρ its centre of mass, y_k = c_k − ρ. Each step is a triangle inequality, a property of
inertia matrices or a derivative of a product:

1. Relative to the base, link k turns at ``ω_k = Σ_{j≤k} Δq_j z_j``, ``|ω_k| ≤ Ω_k = Σ_{j≤k} d_j``; the
   axis z_j is fixed in frame j−1, so ``|ż_j| ≤ Ω_{j−1}`` and ``|ω̇_k| ≤ W_k = Σ_{j≤k} d_j Ω_{j−1}``; o_j is
   fixed in frame j−1, ``|ȯ_j| ≤ O_j = Σ_{i<j} d_i L(i, j)``; ``ċ_k = Σ_{j≤k} Δq_j z_j × (c_k − o_j)``,
   ``|ċ_k| ≤ C_k = Σ_{j≤k} d_j ℓ(j, k)``, and ``|c̈_k| ≤ A_k = Σ_{j≤k} d_j (Ω_{j−1} ℓ(j, k) + C_k + O_j)``.
2. ρ = (m_b c_b + Σ m_k c_k) / M with c_b fixed: ``|ρ̇| ≤ V = Σ m_k C_k / M``, ``|ρ̈| ≤ Σ m_k A_k / M``.
3. Zero angular momentum about G (zero linear momentum makes it the same about every point): with
   Σ m_K y_K = 0 over the bodies (the base's ẏ_b = −ρ̇), ``I_G ω + h = 0``, ``h = Σ_k (R_k I_k R_kᵀ ω_k + m_k
   y_k × ċ_k)``, where ``I_G = I_b + Σ_k R_k I_k R_kᵀ + Σ_K m_K (|y_K|² E − y_K y_Kᵀ)`` is the system's
   inertia about G: its bodies' own inertias plus positive semi-definite terms, so ``λ_min(I_G) ≥ Λ =
   λ_min(I_b) + Σ_k λ_min(I_k)`` in every configuration. With ``|y_k| ≤ Y_k = (m_b |c_k − c_b| + Σ_i m_i
   |c_k − c_i|) / M`` (ρ is a mass-weighted mean; ``|c_k − c_i| ≤ |r_k| + |r_i| + L``, ``|c_k − c_b| ≤ |r_k| +
   L(0, k) + |o_0 − c_b|``) and Y_b likewise for the base: ``|ω| ≤ Σ_k (λ_max(I_k) Ω_k + m_k Y_k C_k) / Λ``.
4. Differentiating ``I_G ω + h = 0``: ``|ω̇| ≤ (‖İ_G‖ |ω| + |ḣ|) / Λ`` with ``‖d(R I Rᵀ)/ds‖ ≤ 2 λ_max Ω_k``,
   ``‖d(m (|y|² E − y yᵀ))/ds‖ ≤ 4 m |y| |ẏ|``, ``|ẏ_k| ≤ C_k + V``, ``|ẏ_b| ≤ V``, and ``|ḣ| ≤ Σ_k (2 λ_max
   Ω_k² + λ_max W_k + m_k ((C_k + V) C_k + Y_k A_k))``.

At the RK4 half-nodes the integration has the configuration's own |h| = |I_G ω|, λ_min(I_G) and |ρ̇|,
and the rates of change of step 4 carry them over the short way to any parameter between
(`interval_speeds_into`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.floating.mass import MassProperties
from spacearm_cli.core.jit import njit
from spacearm_cli.core.kinematics import fk_frames
from spacearm_cli.core.records import ArmArrays, BaseArrays, MotionConstants


def motion_constants(arm: ArmArrays, mass: MassProperties | None) -> MotionConstants:
    """The constants of the module docstring's bounds for `arm` and `mass` (zeros for a fixed base)."""
    ell = np.asarray(arm.lengths, dtype=np.float64)
    n = ell.shape[0]
    if mass is None:
        z = np.zeros((n, n))
        return MotionConstants(z, z.copy(), np.zeros(n), np.zeros(n), 0.0, 1.0, 1.0)
    cum = np.concatenate([[0.0], np.cumsum(ell[:-1])])  # L(0, k)
    L = np.abs(cum[None, :] - cum[:, None])  # L(i, j) = |cum_j − cum_i|
    r = np.linalg.norm(mass.link_coms, axis=1)
    m, mb = mass.link_masses, mass.base_mass
    M = mb + float(np.sum(m))
    o0_cb = float(np.linalg.norm(np.asarray(arm.trans[0]) - mass.base_com))
    pair = r[:, None] + r[None, :] + L  # bound on |c_k − c_i|, (k, i)
    np.fill_diagonal(pair, 0.0)
    to_base = r + cum + o0_cb  # bound on |c_k − c_b|
    upper = np.arange(n)[:, None] <= np.arange(n)[None, :]
    lam_links = np.linalg.eigvalsh(mass.link_inertias)  # (N, 3), ascending
    return MotionConstants(
        lever=np.ascontiguousarray(np.where(upper, L + r[None, :], 0.0)),
        chain=np.ascontiguousarray(np.triu(L, 1)),
        lam_max=np.ascontiguousarray(lam_links[:, 2]),
        y_link=np.ascontiguousarray((mb * to_base + pair @ m) / M),
        y_base=float(m @ to_base / M),
        lam=float(np.linalg.eigvalsh(mass.base_inertia)[0] + np.sum(lam_links[:, 0])),
        total_mass=M,
    )


def base_arrays(
    mass: MassProperties | None,
    arm: ArmArrays,
    q_start: FloatArray,
    rk4_steps: int,
    max_attitude: float = np.inf,
) -> BaseArrays:
    """The base record the compiled kernels take: copies of the mass properties, the constants of the
    proven motion bounds (`floating.bounds`) and the system's centre of mass with the base at the identity
    pose at `q_start`, as every plan starts; or unit placeholders of the same types with ``floating=False``
    for a fixed base (`mass` None). `max_attitude` [rad]: the attitude limit (inf: none)."""
    n = arm.lengths.shape[0]
    bound = motion_constants(arm, mass)
    if mass is None:
        return BaseArrays(
            False,
            np.ones(n),
            np.zeros((n, 3)),
            np.tile(np.eye(3), (n, 1, 1)),
            1.0,
            np.zeros(3),
            np.eye(3),
            int(rk4_steps),
            bound,
            np.zeros(3),
            float(max_attitude),
        )
    return BaseArrays(
        True,
        np.array(mass.link_masses),
        np.array(mass.link_coms),
        np.array(mass.link_inertias),
        float(mass.base_mass),
        np.array(mass.base_com),
        np.array(mass.base_inertia),
        int(rk4_steps),
        bound,
        system_com(arm, mass, q_start),
        float(max_attitude),
    )


def system_com(arm: ArmArrays, mass: MassProperties, q: FloatArray) -> FloatArray:
    """The system's centre of mass ρ (3,) [m] in the base frame at configuration q (N,) [rad]."""
    F = fk_frames(arm, np.array(q, dtype=np.float64))[:-1]  # a writable copy: one compiled signature
    c = F[:, :3, 3] + np.einsum("kab,kb->ka", F[:, :3, :3], mass.link_coms)
    return np.asarray(
        (mass.base_mass * mass.base_com + mass.link_masses @ c) / mass.total_mass, dtype=np.float64
    )


class EdgeRates(NamedTuple):
    """Bounds along one edge, per unit s, that hold in every configuration of it (`edge_bounds`): |ω|
    [rad], |ρ̇| [m] (first order), ‖İ_G‖ [kg m²], |ḣ| [kg m² rad] and |ρ̈| [m]."""

    spin: float
    com_speed: float
    inertia_rate: float
    momentum_rate: float
    com_accel: float


@njit(cache=True)
def edge_bounds(k: MotionConstants, link_mass: FloatArray, base_mass: float, dq: FloatArray) -> EdgeRates:
    """The bounds of steps 1-4 of the module docstring along every edge with joint step dq (N,) [rad],
    from the arm's constants `k` and masses."""
    n = dq.shape[0]
    Om, C, Oj, W, A = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    acc = 0.0
    for j in range(n):
        acc += abs(dq[j])
        Om[j] = acc
    for j in range(n):
        o = 0.0
        for i in range(j):
            o += abs(dq[i]) * k.chain[i, j]
        Oj[j] = o
    for kk in range(n):
        c = 0.0
        w = 0.0
        for j in range(kk + 1):
            d = abs(dq[j])
            c += d * k.lever[j, kk]
            w += d * (Om[j - 1] if j > 0 else 0.0)
        C[kk] = c
        W[kk] = w
    for kk in range(n):
        a = 0.0
        for j in range(kk + 1):
            before = Om[j - 1] if j > 0 else 0.0
            a += abs(dq[j]) * (before * k.lever[j, kk] + C[kk] + Oj[j])
        A[kk] = a
    M = k.total_mass
    spin_num = 0.0
    v = 0.0
    accel = 0.0
    for kk in range(n):
        spin_num += k.lam_max[kk] * Om[kk] + link_mass[kk] * k.y_link[kk] * C[kk]
        v += link_mass[kk] * C[kk]
        accel += link_mass[kk] * A[kk]
    v /= M
    d_inertia = 4.0 * base_mass * k.y_base * v
    d_h = 0.0
    for kk in range(n):
        lm, mk = k.lam_max[kk], link_mass[kk]
        d_inertia += 2.0 * lm * Om[kk] + 4.0 * mk * k.y_link[kk] * (C[kk] + v)
        d_h += 2.0 * lm * Om[kk] * Om[kk] + lm * W[kk] + mk * ((C[kk] + v) * C[kk] + k.y_link[kk] * A[kk])
    return EdgeRates(spin_num / k.lam, v, d_inertia, d_h, accel / M)


@njit(cache=True)
def interval_speeds_into(node_motion: FloatArray, rates: EdgeRates, out: FloatArray) -> None:
    """Bounds on |ω| and |ρ̇| over each RK4 interval, out (S, 2), from their values at the 2S + 1
    half-nodes, ``node_motion`` (2S + 1, 3) = (|h|, λ_min(I_G), |ρ̇|) there (`momentum._node_motion_into`),
    and the edge's `rates`.

    Every s lies within δ = 1 / 4S of a half-node e, where ``|h(s)| ≤ |h_e| + δ |ḣ|`` and ``λ_min(I_G(s)) ≥
    λ_e − δ ‖İ_G‖`` (Weyl: an eigenvalue moves no more than the matrix), so ``|ω(s)| = |I_G⁻¹ h| ≤ (|h_e| + δ
    |ḣ|) / (λ_e − δ ‖İ_G‖)``, and ``|ρ̇(s)| ≤ |ρ̇_e| + δ |ρ̈|``; interval k takes the largest over its three
    half-nodes, never above the first-order bounds (which also stand in where λ_e − δ ‖İ_G‖ <= 0). At the
    nodes the values are the configuration's own, so the bounds stay within the second-order terms of
    the true speeds (unlike the first-order ones, whose Λ ignores the arm's parallel-axis inertia)."""
    delta = 0.25 / out.shape[0]
    for k in range(out.shape[0]):
        w = 0.0
        v = 0.0
        for e in range(2 * k, 2 * k + 3):
            inertia = node_motion[e, 1] - delta * rates.inertia_rate
            w_e = (node_motion[e, 0] + delta * rates.momentum_rate) / inertia if inertia > 0.0 else np.inf
            w = max(w, w_e)
            v = max(v, node_motion[e, 2] + delta * rates.com_accel)
        out[k, 0] = min(w, rates.spin)
        out[k, 1] = min(v, rates.com_speed)


@njit(cache=True, inline="always")
def drift_speed(com: FloatArray, x: FloatArray, spin: float, com_speed: float) -> float:
    """How fast [m per unit s] the inertial point x (3,) can move as the base sees it where the base turns
    at most at `spin` and the centre of mass G = `com` (Σ_I) moves in the base frame at most at
    `com_speed`: ``c(s) = R(s)ᵀ (x − G) + ρ(s)`` with G fixed, so ``|ċ| ≤ |ω| |x − G| + |ρ̇|``."""
    dx, dy, dz = x[0] - com[0], x[1] - com[1], x[2] - com[2]
    return spin * np.sqrt(dx * dx + dy * dy + dz * dz) + com_speed
