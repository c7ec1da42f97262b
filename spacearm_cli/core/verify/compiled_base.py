"""A free-floating base compiled (numba, the verifier's own kernels): the base twist of Eq. 6-7 in base
axes at one configuration (the twin of `momentum.base_twists_np`, solved by an elimination of its own,
not LAPACK's), the attitude's rotation matrix, one RK4 step of the base pose (`momentum.rk4_step_np`)
and the integration along a straight joint-space edge (`momentum.integrate_edge_np`), with the verifier's
own forward kinematics."""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.jit import njit
from spacearm_cli.core.verify.compiled_geometry import _fk
from spacearm_cli.core.verify.records import BaseGrid, MassModel


@njit(cache=True)
def _twist(F: FloatArray, mass: MassModel, dq: FloatArray, out: FloatArray) -> None:
    """`momentum.base_twists_np` of one configuration (frames F (N+1, 3, 4)): the base twist per unit s
    (6,) ``[v; ω]`` in base axes, zero momentum, into out."""
    masses, coms, inertias = mass.link_masses, mass.link_coms, mass.link_inertias
    base_mass, base_com, base_inertia = mass.base_mass, mass.base_com, mass.base_inertia
    n = F.shape[0] - 1
    Msuf = 0.0
    Csuf = np.zeros(3)
    Jsuf = np.zeros((3, 3))
    H = np.zeros((6, 7))  # [H_b | H_bm Δq]
    c = np.empty(3)
    RI = np.empty((3, 3))
    for j in range(n - 1, -1, -1):  # links N..1: the suffix sums over the links outboard of joint j
        R, p, m = F[j, :, :3], F[j, :, 3], masses[j]
        for a in range(3):
            c[a] = p[a] + (R[a, 0] * coms[j, 0] + R[a, 1] * coms[j, 1] + R[a, 2] * coms[j, 2])
        cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
        for a in range(3):
            for e in range(3):
                RI[a, e] = (
                    R[a, 0] * inertias[j, 0, e] + R[a, 1] * inertias[j, 1, e] + R[a, 2] * inertias[j, 2, e]
                )
        for a in range(3):  # J = R I Rᵀ + m (|c|² E − c cᵀ)
            for b in range(3):
                Jab = RI[a, 0] * R[b, 0] + RI[a, 1] * R[b, 1] + RI[a, 2] * R[b, 2]
                Jsuf[a, b] += Jab + m * ((cc if a == b else 0.0) - c[a] * c[b])
        Msuf += m
        for a in range(3):
            Csuf[a] += m * c[a]
        z0, z1, z2 = R[0, 2], R[1, 2], R[2, 2]
        # linear: z × (Csuf − Msuf p); angular: Jsuf z − Csuf × (z × p)
        w0, w1, w2 = Csuf[0] - Msuf * p[0], Csuf[1] - Msuf * p[1], Csuf[2] - Msuf * p[2]
        x0, x1, x2 = z1 * p[2] - z2 * p[1], z2 * p[0] - z0 * p[2], z0 * p[1] - z1 * p[0]
        lin = (z1 * w2 - z2 * w1, z2 * w0 - z0 * w2, z0 * w1 - z1 * w0)
        cross = (Csuf[1] * x2 - Csuf[2] * x1, Csuf[2] * x0 - Csuf[0] * x2, Csuf[0] * x1 - Csuf[1] * x0)
        for a in range(3):
            ang = Jsuf[a, 0] * z0 + Jsuf[a, 1] * z1 + Jsuf[a, 2] * z2 - cross[a]
            H[a, 6] += lin[a] * dq[j]
            H[3 + a, 6] += ang * dq[j]
    M = base_mass + Msuf
    rho = np.empty(3)
    for a in range(3):
        rho[a] = (base_mass * base_com[a] + Csuf[a]) / M
    S = np.array([[0.0, -rho[2], rho[1]], [rho[2], 0.0, -rho[0]], [-rho[1], rho[0], 0.0]])
    for a in range(3):
        H[a, a] = M
        for b in range(3):
            H[a, 3 + b] = -M * S[a, b]
            H[3 + a, b] = M * S[a, b]
            H[3 + a, 3 + b] = base_inertia[a, b] + Jsuf[a, b]
    for col in range(6):  # Gaussian elimination with partial pivoting (as LAPACK's dgesv)
        piv = col
        for r in range(col + 1, 6):
            if abs(H[r, col]) > abs(H[piv, col]):
                piv = r
        if piv != col:
            for e in range(7):
                H[col, e], H[piv, e] = H[piv, e], H[col, e]
        for r in range(col + 1, 6):
            f = H[r, col] / H[col, col]
            for e in range(col, 7):
                H[r, e] -= f * H[col, e]
    for r in range(5, -1, -1):
        x = H[r, 6]
        for e in range(r + 1, 6):
            x -= H[r, e] * out[e]
        out[r] = x / H[r, r]
    for r in range(6):
        out[r] = -out[r]


@njit(cache=True)
def _rotation(q: FloatArray, R: FloatArray) -> None:
    """`momentum.quat_matrices_np` of one quaternion (4,) into R (3, 3)."""
    nrm = np.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    w, x, y, z = q[0] / nrm, q[1] / nrm, q[2] / nrm, q[3] / nrm
    R[0, 0], R[0, 1], R[0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)
    R[1, 0], R[1, 1], R[1, 2] = 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)
    R[2, 0], R[2, 1], R[2, 2] = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)


@njit(cache=True)
def _rate(q: FloatArray, tw: FloatArray, R: FloatArray, dq_out: FloatArray, dr_out: FloatArray) -> None:
    """`momentum.rk4_step_np`'s stage rate: ``½ q ⊗ (0, ω^b)`` (4,) and ``R(q) v^b`` (3,)."""
    wx, wy, wz = tw[3], tw[4], tw[5]
    dq_out[0] = 0.5 * (-q[1] * wx - q[2] * wy - q[3] * wz)
    dq_out[1] = 0.5 * (q[0] * wx + q[2] * wz - q[3] * wy)
    dq_out[2] = 0.5 * (q[0] * wy - q[1] * wz + q[3] * wx)
    dq_out[3] = 0.5 * (q[0] * wz + q[1] * wy - q[2] * wx)
    _rotation(q, R)
    for a in range(3):
        dr_out[a] = R[a, 0] * tw[0] + R[a, 1] * tw[1] + R[a, 2] * tw[2]


@njit(cache=True)
def _rk4(
    quat: FloatArray,
    r: FloatArray,
    t0: FloatArray,
    tm: FloatArray,
    t1: FloatArray,
    h: float,
    quat_out: FloatArray,
    r_out: FloatArray,
) -> None:
    """`momentum.rk4_step_np` of one pose: one RK4 step of length h (quaternion normalised)."""
    R = np.empty((3, 3))
    kq = np.empty((4, 4))
    kr = np.empty((4, 3))
    stage = np.empty(4)
    _rate(quat, t0, R, kq[0], kr[0])
    for i, (tw, f) in enumerate(((tm, 0.5), (tm, 0.5), (t1, 1.0))):
        for a in range(4):
            stage[a] = quat[a] + f * h * kq[i, a]
        _rate(stage, tw, R, kq[i + 1], kr[i + 1])
    for a in range(4):
        quat_out[a] = quat[a] + (h / 6.0) * (kq[0, a] + 2 * kq[1, a] + 2 * kq[2, a] + kq[3, a])
    o = quat_out
    nrm = np.sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2] + o[3] * o[3])
    for a in range(4):
        quat_out[a] /= nrm
    for a in range(3):
        r_out[a] = r[a] + (h / 6.0) * (kr[0, a] + 2 * kr[1, a] + 2 * kr[2, a] + kr[3, a])


@njit(cache=True)
def _integrate_edge(
    origins: FloatArray,
    n: int,
    mass: MassModel,
    q0: FloatArray,
    dq: FloatArray,
    quat: FloatArray,
    r: FloatArray,
    steps: int,
) -> BaseGrid:
    """`momentum.integrate_edge_np` (the verifier's FK) from the pose (quat, r) over `steps` RK4 steps:
    quats (steps+1, 4), r_b (steps+1, 3), node twists (steps+1, 6)."""
    nodes = 2 * steps + 1
    F = np.empty((n + 1, 3, 4))
    cs, sn = np.empty(n), np.empty(n)
    twist = np.empty((nodes, 6))
    for k in range(nodes):
        u = k / (nodes - 1)
        for j in range(n):
            cs[j], sn[j] = np.cos(q0[j] + u * dq[j]), np.sin(q0[j] + u * dq[j])
        _fk(origins, cs, sn, F)
        _twist(F, mass, dq, twist[k])
    quats, pos = np.empty((steps + 1, 4)), np.empty((steps + 1, 3))
    quats[0], pos[0] = quat, r
    for k in range(steps):
        _rk4(
            quats[k],
            pos[k],
            twist[2 * k],
            twist[2 * k + 1],
            twist[2 * k + 2],
            1.0 / steps,
            quats[k + 1],
            pos[k + 1],
        )
    return BaseGrid(quats, pos, twist[::2].copy())
