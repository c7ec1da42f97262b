"""A free-tumbling rigid client: its torque-free motion, tabulated once and read at any time (compiled).

The client's centre of mass moves in a straight line at constant velocity, ``p(t) = p0 + v t`` [m]
(inertial frame), and its attitude obeys Euler's equations without torque, in the client's (body) frame:

    I ω̇ = −ω × (I ω),        q̇ = ½ q ⊗ (0, ω),

with I (3, 3) its inertia about the centre of mass [kg m²], ω its angular velocity [rad/s] in the body
frame and q (w, x, y, z) the body-to-inertial rotation. A body spinning about a non-principal axis also
nutates: ω moves in the body. Kinetic energy ``T = ½ ωᵀ I ω`` and the inertial angular momentum ``L = R(q)
I ω`` are conserved; the integration (classical RK4 on (q, ω), q renormalised after each step, at most
`STEP_ANGLE` of rotation per step) keeps both to 1e-9 relative over minutes of tumbling, which the tests
check against scipy's `solve_ivp` at rtol 1e-12 and against the closed form of a symmetric body.

`tumbling_table` integrates the motion once over [0, duration] at nodes ``k dt``; `client_pose_into`
reads the pose at any time t from the node before it by one RK4 step of the remaining time. Every point
of the client at distance r [m] from its centre of mass moves at most ``|v| + ω_max r`` (`speed_bound`),
``ω_max = min(sqrt(2 T / λ_min), |L| / λ_min)`` with λ_min the least principal moment: the bound an edge's
certificate grows the client's shapes by over the edge's time interval.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.jit import njit

# The most the client turns in one integration step [rad]: RK4's local error grows as its fifth power.
STEP_ANGLE = 1e-3
MAX_STEP_S = 0.05  # [s] the longest step, for a client that barely turns


class TumblingTable(NamedTuple):
    """A client's motion at the nodes ``k dt``, k = 0..K-1 (`tumbling_table`).

    Attributes:
        dt: the node spacing [s].
        quats: (K, 4) the body-to-inertial rotation (w, x, y, z) at each node.
        omegas: (K, 3) the angular velocity in the body frame [rad/s] at each node.
        inertia: (3, 3) the inertia about the centre of mass, body frame [kg m²].
        inv_inertia: (3, 3) its inverse.
        p0: (3,) the centre of mass at t = 0 [m], inertial frame.
        v: (3,) its velocity [m/s].
    """

    dt: float
    quats: FloatArray
    omegas: FloatArray
    inertia: FloatArray
    inv_inertia: FloatArray
    p0: FloatArray
    v: FloatArray


@njit(cache=True, inline="always")
def _derivative_into(
    q: FloatArray, w: FloatArray, J: FloatArray, inv: FloatArray, dq: FloatArray, dw: FloatArray
) -> None:
    """q̇ = ½ q ⊗ (0, ω) and ω̇ = I⁻¹ (−ω × I ω) at (q (4,), ω (3,)), into dq (4,), dw (3,)."""
    h0 = J[0, 0] * w[0] + J[0, 1] * w[1] + J[0, 2] * w[2]
    h1 = J[1, 0] * w[0] + J[1, 1] * w[1] + J[1, 2] * w[2]
    h2 = J[2, 0] * w[0] + J[2, 1] * w[1] + J[2, 2] * w[2]
    t0 = -(w[1] * h2 - w[2] * h1)
    t1 = -(w[2] * h0 - w[0] * h2)
    t2 = -(w[0] * h1 - w[1] * h0)
    for a in range(3):
        dw[a] = inv[a, 0] * t0 + inv[a, 1] * t1 + inv[a, 2] * t2
    dq[0] = 0.5 * (-q[1] * w[0] - q[2] * w[1] - q[3] * w[2])
    dq[1] = 0.5 * (q[0] * w[0] + q[2] * w[2] - q[3] * w[1])
    dq[2] = 0.5 * (q[0] * w[1] + q[3] * w[0] - q[1] * w[2])
    dq[3] = 0.5 * (q[0] * w[2] + q[1] * w[1] - q[2] * w[0])


@njit(cache=True)
def rk4_step_into(q: FloatArray, w: FloatArray, J: FloatArray, inv: FloatArray, h: float) -> None:
    """Advance (q (4,), ω (3,)) in place by one classical RK4 step of h [s]; q renormalised."""
    kq = np.empty((4, 4))
    kw = np.empty((4, 3))
    qs = np.empty(4)
    ws = np.empty(3)
    for stage in range(4):
        c = 0.0 if stage == 0 else (0.5 * h if stage < 3 else h)
        for a in range(4):
            qs[a] = q[a] + (c * kq[stage - 1, a] if stage > 0 else 0.0)
        for a in range(3):
            ws[a] = w[a] + (c * kw[stage - 1, a] if stage > 0 else 0.0)
        _derivative_into(qs, ws, J, inv, kq[stage], kw[stage])
    for a in range(4):
        q[a] += h / 6.0 * (kq[0, a] + 2.0 * kq[1, a] + 2.0 * kq[2, a] + kq[3, a])
    for a in range(3):
        w[a] += h / 6.0 * (kw[0, a] + 2.0 * kw[1, a] + 2.0 * kw[2, a] + kw[3, a])
    norm = np.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    for a in range(4):
        q[a] /= norm


@njit(cache=True)
def _integrate_into(quats: FloatArray, omegas: FloatArray, J: FloatArray, inv: FloatArray, dt: float) -> None:
    """Fill rows 1.. of quats (K, 4) and omegas (K, 3) from row 0, one RK4 step of dt [s] per row."""
    q = quats[0].copy()
    w = omegas[0].copy()
    for k in range(1, quats.shape[0]):
        rk4_step_into(q, w, J, inv, dt)
        quats[k, :] = q
        omegas[k, :] = w


def omega_bound(inertia: FloatArray, omega: FloatArray) -> float:
    """The largest |ω| [rad/s] the torque-free client can reach from body angular velocity `omega`: the
    lesser of sqrt(2 T / λ_min) and |L| / λ_min (T and |L| conserved, λ_min the least principal moment)."""
    lam_min = float(np.linalg.eigvalsh(inertia)[0])
    h = inertia @ omega
    energy_bound = np.sqrt(float(omega @ h) / lam_min)
    return float(min(energy_bound, np.linalg.norm(h) / lam_min))


def tumbling_table(
    inertia: FloatArray, q0: FloatArray, omega0: FloatArray, p0: FloatArray, v: FloatArray, duration: float
) -> TumblingTable:
    """The client's motion over [0, duration] [s] from attitude q0 (w, x, y, z), body angular velocity
    omega0 [rad/s], centre of mass p0 [m] moving at v [m/s]; `inertia` (3, 3) [kg m²] about the centre of
    mass in the body frame, symmetric positive definite. Nodes every dt <= `MAX_STEP_S`, at most
    `STEP_ANGLE` of rotation apart."""
    inertia = np.ascontiguousarray(inertia, dtype=np.float64)
    q = np.asarray(q0, dtype=np.float64)
    w_max = omega_bound(inertia, np.asarray(omega0, dtype=np.float64))
    dt = MAX_STEP_S if w_max * MAX_STEP_S <= STEP_ANGLE else STEP_ANGLE / w_max
    count = int(np.ceil(max(duration, 0.0) / dt)) + 2
    quats = np.empty((count, 4))
    omegas = np.empty((count, 3))
    quats[0] = q / np.linalg.norm(q)
    omegas[0] = omega0
    inv: FloatArray = np.linalg.inv(inertia).astype(np.float64)
    _integrate_into(quats, omegas, inertia, inv, dt)
    return TumblingTable(
        float(dt), quats, omegas, inertia, inv, np.array(p0, dtype=np.float64), np.array(v, dtype=np.float64)
    )


@njit(cache=True)
def client_pose_into(
    table: TumblingTable, t: float, quat: FloatArray, omega: FloatArray, p: FloatArray
) -> None:
    """The client at time t [s] (0 <= t <= the table's span): its attitude quat (4,) (w, x, y, z), body
    angular velocity omega (3,) [rad/s] and centre of mass p (3,) [m], by one RK4 step from the node
    before t."""
    k = min(int(t / table.dt), table.quats.shape[0] - 2)
    quat[:] = table.quats[k]
    omega[:] = table.omegas[k]
    h = t - k * table.dt
    if h > 0.0:
        rk4_step_into(quat, omega, table.inertia, table.inv_inertia, h)
    for a in range(3):
        p[a] = table.p0[a] + t * table.v[a]


def speed_bound(table: TumblingTable, radius: float) -> float:
    """The most a point of the client at most `radius` [m] from its centre of mass moves per second [m/s]:
    ``|v| + ω_max radius`` (`omega_bound`)."""
    return float(np.linalg.norm(table.v) + omega_bound(table.inertia, table.omegas[0]) * radius)
