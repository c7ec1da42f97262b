"""Independent checks of a timed trajectory against its path, in plain numpy."""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray

SWITCHES_PER_EDGE = 3  # q̈ jumps where an edge's motion stops accelerating, starts braking, and stops
SPLINE_CHATTER = 0.1  # of the acceleration limit: what a spline's q̈ may add to one jump on a linear drift


def check_trajectory_np(
    t: FloatArray,
    q: FloatArray,
    qd: FloatArray,
    qdd: FloatArray,
    node_times: FloatArray,
    Q: FloatArray,
    v_max: FloatArray,
    a_max: FloatArray,
    polyline: bool,
    limits: FloatArray | None = None,
) -> list[str]:
    """Independent checks of a timed trajectory against its path Q (P, N) [rad]; returns the failures.

    Samples are read at ``t_k = k h`` from 0; where q̈ jumps a sample holds the value after the jump, and
    jumps fall anywhere, also inside sample intervals, so the checks assume nothing about where.

    - Grid: t_k = k h (to 1e-12 of the duration); the last sample is the first at or past the end (the
      last node time), and the samples from there on hold the last node at rest.
    - Limits: |q̇_j| <= v_j and |q̈_j| <= a_j at every sample (to 1e-9 relative); for the data of each
      interval alone, which hold for any motion within the limits: the mean velocity ``Δq/h`` and the
      mean acceleration ``Δq̇/h`` within them, and the triangle-weighted mean of q̈ over two intervals
      (the second difference of q); the joint limits (`limits` (N, 2)) at every sample.
    - Velocities against positions: for any motion with |q̈| <= a on an interval, the trapezoid rule on q̇
      misses Δq by at most ``(a² h² − Δq̇²) / (4 a)`` (bang-bang inside the interval is the worst).
    - Accelerations against velocities, interval by interval, except in as many intervals as the profile
      has switches, 3 per edge (each falls in one interval, where q̈ may do anything within the limit; a
      polyline edge accelerates, coasts and brakes to rest, and TOPP-RA's time-optimal profile switches
      between accelerating, keeping to its velocity limit and braking no more often, measured on random
      paths). `polyline`: q̈ is constant between switches, so the trapezoid rule is exact for Δq and for
      Δq̇ (to rounding). Spline: TOPP-RA's path acceleration s̈ is constant between its gridpoints, so q̈ = q' s̈
      + q'' ṡ² drifts smoothly and jumps at each gridpoint; the trapezoid rule on q̈ is exact for a
      linear drift and misses a jump J by at most ``h |J| / 2``, J being at most the change of q̈ across
      the interval plus the drift the neighbouring intervals show; 10 % of the limit covers the rest (the
      drift's curvature, a second small step).
    - The path: it starts at Q[0] at rest; node k is within reach of the samples either side of
      node_times[k] (``|Q_k − q_i − q̇_i τ| <= a τ² / 2``); with `polyline`, every sample lies on its
      straight edge (to 1e-9 rad) and the arm is at rest at every node (``|q̇_i| <= a τ``).
    """
    t, q, qd, qdd = (np.asarray(x, dtype=np.float64) for x in (t, q, qd, qdd))
    node_times, Q = np.asarray(node_times, dtype=np.float64), np.asarray(Q, dtype=np.float64)
    failures: list[str] = []
    h = np.diff(t)
    if t[0] != 0.0 or np.any(h <= 0):
        return ["sample times do not start at 0 and increase"]
    if np.any(np.diff(node_times) < 0) or node_times[0] != 0.0:
        return ["node times do not start at 0 and increase"]
    end = float(node_times[-1])
    if len(t) >= 2:
        step = t[-1] / (len(t) - 1)
        if float(np.max(np.abs(t - np.arange(len(t)) * step))) > 1e-12 * t[-1]:
            failures.append("the samples are not evenly spaced in time")
    if t[-1] < end or (len(t) >= 2 and t[-2] >= end):
        failures.append("the last sample is not the first at or past the end of the motion")
    rest = t >= end
    if (
        np.max(np.abs(q[rest] - Q[-1]), initial=0.0) > 1e-9
        or np.max(np.abs(qd[rest]), initial=0.0) > 1e-9
        or np.max(np.abs(qdd[rest]), initial=0.0) > 1e-9
    ):
        failures.append("the samples from the end of the motion on do not hold the last node at rest")
    if np.max(np.abs(q[0] - Q[0])) > 1e-9 or np.max(np.abs(qd[0])) > 1e-9:
        failures.append("the trajectory does not start at the first node at rest")
    v_ratio = float(np.max(np.abs(qd) / v_max))
    a_ratio = float(np.max(np.abs(qdd) / a_max))
    if v_ratio > 1.0 + 1e-9:
        failures.append(f"a joint velocity exceeds its limit by {100 * (v_ratio - 1):.3g} %")
    if a_ratio > 1.0 + 1e-9:
        failures.append(f"a joint acceleration exceeds its limit by {100 * (a_ratio - 1):.3g} %")
    if limits is not None and np.any((q < limits[:, 0] - 1e-9) | (q > limits[:, 1] + 1e-9)):
        failures.append("a sample leaves the joint limits")
    if len(t) >= 2:
        failures += _interval_checks(h, q, qd, qdd, v_max, a_max, polyline, len(Q) - 1)
    failures += _node_checks(t, q, qd, node_times, Q, a_max, polyline)
    return failures


def _interval_checks(
    h: FloatArray,
    q: FloatArray,
    qd: FloatArray,
    qdd: FloatArray,
    v_max: FloatArray,
    a_max: FloatArray,
    polyline: bool,
    edges: int,
) -> list[str]:
    """The checks of `check_trajectory_np` on each sample interval (h (K,) its lengths)."""
    failures: list[str] = []
    hh = h[:, None]
    dq, dqd = np.diff(q, axis=0), np.diff(qd, axis=0)
    mean_v = dq / hh
    if float(np.max(np.abs(mean_v) / v_max)) > 1.0 + 1e-6:
        failures.append("the sampled positions move faster than the velocity limit")
    if float(np.max(np.abs(dqd) / (a_max * hh))) > 1.0 + 1e-6:
        failures.append("the sampled velocities change faster than the acceleration limit")
    if len(h) >= 2:
        mean_a = 2.0 * np.diff(mean_v, axis=0) / (h[1:] + h[:-1])[:, None]
        if float(np.max(np.abs(mean_a) / a_max)) > 1.0 + 1e-6:
            failures.append("the sampled positions accelerate beyond the acceleration limit")
    slack_q = 1e-9 * (1.0 + np.abs(q[1:]) + np.abs(q[:-1]))
    slack_qd = 1e-9 * (v_max + a_max * hh)
    q_err = np.abs(dq - 0.5 * (qd[1:] + qd[:-1]) * hh)
    qd_err = np.abs(dqd - 0.5 * (qdd[1:] + qdd[:-1]) * hh)
    # Any motion within the acceleration limit: bang-bang inside the interval misses most.
    q_far = q_err > np.maximum((a_max * hh) ** 2 - dqd**2, 0.0) / (4.0 * a_max) * (1.0 + 1e-6) + slack_q
    # Each switch of the profile spoils the one interval it falls in (a sample at it holds the value
    # after), where q̈ may do anything within the limit: at most this many intervals are exempt.
    budget = SWITCHES_PER_EDGE * edges
    if polyline:  # q̈ constant between switches: the trapezoid rule is exact for Δq and Δq̇
        q_off = np.any(q_err > slack_q, axis=1)
        qd_off = np.any(qd_err > slack_qd, axis=1)
    else:  # one jump (TOPP-RA's s̈ stepping at a gridpoint) on a linear drift, to a fraction of the limit
        change = np.abs(np.diff(qdd, axis=0))
        padded = np.vstack([np.zeros_like(change[:1]), change, np.zeros_like(change[:1])])
        drift = np.maximum(padded[:-2], padded[2:])  # the change of q̈ over the neighbouring intervals
        q_off = np.zeros(len(h), dtype=bool)
        qd_off = np.any(qd_err > hh * (0.5 * (change + drift) + SPLINE_CHATTER * a_max) + slack_qd, axis=1)
    if np.any(q_far) or int(np.sum(q_off)) > budget:
        failures.append("the velocities are not the derivative of the positions")
    if int(np.sum(qd_off)) > budget:
        failures.append("the accelerations are not the derivative of the velocities")
    return failures


def _node_checks(
    t: FloatArray,
    q: FloatArray,
    qd: FloatArray,
    node_times: FloatArray,
    Q: FloatArray,
    a_max: FloatArray,
    polyline: bool,
) -> list[str]:
    """The checks of `check_trajectory_np` on the path: each node reached at its time from the samples
    either side, and with `polyline` at rest there with every sample on its straight edge."""
    failures: list[str] = []
    i = np.clip(np.searchsorted(t, node_times, side="right") - 1, 0, len(t) - 1)
    j = np.minimum(i + 1, len(t) - 1)
    before = (node_times - t[i])[:, None]  # >= 0
    after = (t[j] - node_times)[:, None]  # >= 0, except past the last sample (caught with the grid)
    off_before = np.abs(Q - q[i] - qd[i] * before) - 0.5 * a_max * before**2 * (1.0 + 1e-6)
    off_after = np.abs(Q - q[j] + qd[j] * after) - 0.5 * a_max * after**2 * (1.0 + 1e-6)
    off = float(max(np.max(off_before), np.max(np.where(after >= 0, off_after, 0.0))))
    if off > 1e-9:
        failures.append(f"the trajectory misses a path node by {off:.3g} rad at its node time")
    if not polyline:
        return failures
    moving = np.abs(qd[i]) - a_max * before * (1.0 + 1e-6)
    moving_after = np.abs(qd[j]) - a_max * np.abs(after) * (1.0 + 1e-6)
    if float(max(np.max(moving), np.max(moving_after))) > 1e-9:
        failures.append("the polyline does not stop at a node")
    if len(Q) >= 2:
        k = np.clip(np.searchsorted(node_times, t, side="right") - 1, 0, len(Q) - 2)
        a, b = Q[k], Q[k + 1]
        ab = b - a
        ab2 = np.sum(ab * ab, axis=1)
        u = np.clip(np.sum((q - a) * ab, axis=1) / np.where(ab2 > 0, ab2, 1.0), 0.0, 1.0)
        gap = float(np.max(np.linalg.norm(q - (a + u[:, None] * ab), axis=1)))
        if gap > 1e-9:
            failures.append(f"a sample leaves the path's straight edge by {gap:.3g} rad")
    return failures
