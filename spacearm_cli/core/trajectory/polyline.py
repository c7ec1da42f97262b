"""The ``polyline`` timing: the certified path itself, stopping at every node.

A polyline has corners, and a corner can only be passed at rest (a finite acceleration cannot turn the
velocity instantly), so the time-optimal motion along it stops at every node; along each edge it is the
bang-coast-bang (trapezoidal) profile of the path parameter under ``|Δq_j| ṡ <= v_j`` and ``|Δq_j| s̈ <=
a_j``, in closed form.
"""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.trajectory.timed import Trajectory, check_limits, sample_times


def _bang_coast_bang(
    tau: FloatArray, t_acc: FloatArray, t_cruise: FloatArray, A: FloatArray, V: FloatArray, T: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """s, ṡ, s̈ at times tau in [0, T] of the profile that accelerates at A for t_acc, coasts at V for
    t_cruise and brakes at A to s = 1 at T; at a switch, s̈ is the value that follows it."""
    accel = tau < t_acc
    coast = ~accel & (tau < t_acc + t_cruise)
    brake = ~accel & ~coast
    s = np.where(accel, 0.5 * A * tau**2, np.where(coast, 0.5 * A * t_acc**2 + V * (tau - t_acc), 0.0))
    s = np.where(brake, 1.0 - 0.5 * A * (T - tau) ** 2, s)
    sd = np.where(accel, A * tau, np.where(coast, V, A * (T - tau)))
    sdd = np.where(accel, A, np.where(coast, 0.0, -A))
    return np.clip(s, 0.0, 1.0), sd, sdd


def edge_profiles(
    Q: FloatArray, v_max: FloatArray, a_max: FloatArray
) -> tuple[list[int], list[float], list[tuple[float, float, float, float, float]], list[float], float]:
    """The polyline's moving edges, their start times [s] and bang-coast-bang profiles (t_acc, t_cruise,
    A, V, T), every node's time [s] and the duration [s] (see `polyline_trajectory`)."""
    edges: list[int] = []  # the edges that move, with their profiles
    starts: list[float] = []
    profiles: list[tuple[float, float, float, float, float]] = []  # t_acc, t_cruise, A, V, T
    node_times = [0.0]
    t0 = 0.0
    for k in range(Q.shape[0] - 1):
        dq = Q[k + 1] - Q[k]
        moving = np.abs(dq) > 1e-12  # [rad]; a shorter move is taken as none (its time would underflow)
        if not moving.any():
            node_times.append(t0)
            continue
        V = float(np.min(v_max[moving] / np.abs(dq[moving])))
        A = float(np.min(a_max[moving] / np.abs(dq[moving])))
        if V * V >= A:  # triangle: never reaches V
            t_acc = float(np.sqrt(1.0 / A))
            V = A * t_acc
            t_cruise = 0.0
        else:
            t_acc = V / A
            t_cruise = 1.0 / V - V / A
        T = 2.0 * t_acc + t_cruise
        edges.append(k)
        starts.append(t0)
        profiles.append((t_acc, t_cruise, A, V, T))
        t0 += T
        node_times.append(t0)
    return edges, starts, profiles, node_times, t0


def polyline_trajectory(Q: FloatArray, v_max: FloatArray, a_max: FloatArray, dt: float) -> Trajectory:
    """Time-optimal rest-to-rest motion along each straight edge of Q (P, N) [rad], sampled every dt [s].

    Edge k with ``Δq = Q[k+1] − Q[k]`` and parameter s in [0, 1]: ``ṡ <= V = min_j v_j/|Δq_j|``, ``s̈ <=
    A = min_j a_j/|Δq_j|``; accelerate at A, coast at V, brake at A (a triangle when ``V² > A``). The
    samples (see `sample_times`) are evaluated in closed form on the edge each falls on.
    """
    Q = np.asarray(Q, dtype=np.float64)
    v_max = np.asarray(v_max, dtype=np.float64)
    a_max = np.asarray(a_max, dtype=np.float64)
    check_limits(Q, v_max, a_max)
    edges, starts, profiles, node_times, t0 = edge_profiles(Q, v_max, a_max)
    t = sample_times(t0, dt)
    q = np.tile(Q[-1], (t.shape[0], 1))  # the end at rest, from the duration on
    qd = np.zeros_like(q)
    qdd = np.zeros_like(q)
    inside = t < t0
    if edges and inside.any():
        ti = t[inside]
        e = np.searchsorted(np.array(starts), ti, side="right") - 1  # the moving edge each sample is on
        per_sample = np.array(profiles)[e]  # (M, 5): t_acc, t_cruise, A, V, T
        tau = np.clip(ti - np.array(starts)[e], 0.0, per_sample[:, 4])
        s, sd, sdd = _bang_coast_bang(tau, *per_sample.T)
        edge = np.array(edges)[e]
        step = Q[edge + 1] - Q[edge]
        q[inside] = Q[edge] + s[:, None] * step
        qd[inside] = sd[:, None] * step
        qdd[inside] = sdd[:, None] * step
    if not edges:  # every edge of zero length: the start, at rest
        q[:] = Q[0]
    return Trajectory("polyline", t, q, qd, qdd, np.array(node_times), t0)
