"""Independent checks of a timed trajectory against its path, in plain numpy."""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray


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

    - Limits: |q̇_j| <= v_j and |q̈_j| <= a_j at every sample (to 1e-9 relative), and also for the divided
      differences of the sampled q alone (an interval's mean velocity, and a triangle-weighted mean of
      the acceleration over two intervals, cannot exceed the limits if the motion keeps them); the joint
      limits (`limits` (N, 2)) at every sample.
    - Consistency, interval by interval: the trapezoid rule on q̇ reproduces Δq, and on q̈ reproduces Δq̇,
      to within what a jump of q̈ inside the interval allows (dt²|Δq̈|/8 and dt|Δq̈|/2) plus 0.1 % (polyline)
      or 10 % (spline: q̈ varies between samples) of the acceleration limit.
    - The path: it starts at Q[0] and ends at Q[-1] at rest, passes node k at node_times[k] (to 1e-6
      rad), times increase; with `polyline`, every sample lies on its straight edge (to 1e-9 rad).
    """
    failures: list[str] = []
    dt = np.diff(t)
    if np.any(dt <= 0):
        return ["sample times do not increase"]
    v_ratio = float(np.max(np.abs(qd) / v_max))
    a_ratio = float(np.max(np.abs(qdd) / a_max))
    if v_ratio > 1.0 + 1e-9:
        failures.append(f"a joint velocity exceeds its limit by {100 * (v_ratio - 1):.3g} %")
    if a_ratio > 1.0 + 1e-9:
        failures.append(f"a joint acceleration exceeds its limit by {100 * (a_ratio - 1):.3g} %")
    if len(t) >= 2:
        mean_v = np.diff(q, axis=0) / dt[:, None]
        if float(np.max(np.abs(mean_v) / v_max)) > 1.0 + 1e-6:
            failures.append("the sampled positions move faster than the velocity limit")
        if len(t) >= 3:
            mean_a = 2.0 * np.diff(mean_v, axis=0) / (dt[1:] + dt[:-1])[:, None]
            if float(np.max(np.abs(mean_a) / a_max)) > 1.0 + 1e-6:
                failures.append("the sampled positions accelerate beyond the acceleration limit")
        jump = np.abs(np.diff(qdd, axis=0))
        # The polyline's q̈ is piecewise constant; along a spline q̈ also varies smoothly between samples
        # (q' s̈ + q'' ṡ², with the path's curvature changing), by up to ~5 % of the limit (measured).
        rel = 1e-3 if polyline else 0.1
        slack = 1e-9 * (1.0 + np.abs(q[1:]) + np.abs(q[:-1]))
        # At a node the motion may switch from one edge's braking to the next one's speeding up: a sample
        # there holds one side only, so the intervals next to node times are left out of these two checks.
        at_node = np.isin(t, node_times)
        inner = ~(at_node[1:] | at_node[:-1])
        q_err = np.abs(np.diff(q, axis=0) - 0.5 * (qd[1:] + qd[:-1]) * dt[:, None])
        if np.any((q_err > dt[:, None] ** 2 * (jump / 8.0 + rel * a_max) + slack)[inner]):
            failures.append("the velocities are not the derivative of the positions")
        qd_err = np.abs(np.diff(qd, axis=0) - 0.5 * (qdd[1:] + qdd[:-1]) * dt[:, None])
        if np.any((qd_err > dt[:, None] * (jump / 2.0 + rel * a_max) + 1e-9 * v_max)[inner]):
            failures.append("the accelerations are not the derivative of the velocities")
    if limits is not None and np.any((q < limits[:, 0] - 1e-9) | (q > limits[:, 1] + 1e-9)):
        failures.append("a sample leaves the joint limits")
    if np.max(np.abs(q[0] - Q[0])) > 1e-9 or np.max(np.abs(q[-1] - Q[-1])) > 1e-6:
        failures.append("the trajectory does not start at the first node and end at the last")
    if np.max(np.abs(qd[0])) > 1e-9 or np.max(np.abs(qd[-1])) > 1e-6:
        failures.append("the trajectory does not start and end at rest")
    at_nodes = np.stack([np.interp(node_times, t, q[:, j]) for j in range(q.shape[1])], axis=1)
    off = float(np.max(np.abs(at_nodes - Q)))
    if off > 1e-6:
        failures.append(f"the trajectory misses a path node by {off:.3g} rad at its node time")
    if polyline and len(Q) >= 2:
        k = np.clip(np.searchsorted(node_times, t, side="right") - 1, 0, len(Q) - 2)
        a, b = Q[k], Q[k + 1]
        ab = b - a
        ab2 = np.sum(ab * ab, axis=1)
        u = np.clip(np.sum((q - a) * ab, axis=1) / np.where(ab2 > 0, ab2, 1.0), 0.0, 1.0)
        gap = float(np.max(np.linalg.norm(q - (a + u[:, None] * ab), axis=1)))
        if gap > 1e-9:
            failures.append(f"a sample leaves the path's straight edge by {gap:.3g} rad")
    return failures
