"""Time parameterisation of a planned joint path under joint velocity and acceleration limits.

A planned path is a polyline in joint space: straight edges between nodes, each certified. Two timings:

- ``polyline``: the certified path itself. A polyline has corners, and a corner can only be passed at
  rest (a finite acceleration cannot turn the velocity instantly), so the time-optimal motion along it
  stops at every node; along each edge it is the bang-coast-bang (trapezoidal) profile of the path
  parameter under ``|Δq_j| ṡ <= v_j`` and ``|Δq_j| s̈ <= a_j``, in closed form.
- ``spline``: a C² cubic spline through the nodes (not-a-knot ends; knots at the cumulative joint-space
  chord length), timed time-optimally along it by TOPP-RA (the `toppra` package; Pham &
  Pham 2018), so the arm does not stop at the nodes. (A shape-preserving PCHIP cubic, which never
  overshoots the joint limits, was tried: its q'' jumps at the nodes made TOPP-RA's timings slower than
  the polyline's or infeasible.) The spline leaves the certified polyline between nodes, so it is
  certified here on its own: split into straight chords, each checked by the certified edge check with
  the margin grown by how far the spline can stray from the chord (the chord error of a cubic piece is at most
  ``h² max|q''| / 8`` per joint, q'' being linear on the piece, and a configuration that far in joint j
  moves a point of link i at most ``Σ_j W[i, j] dev_j``, see `records.motion_bound_np`); its joint
  limits are checked at the exact extrema of each cubic piece. If either fails, the caller falls back to
  the polyline.

Both end at rest. TOPP-RA enforces the limits on a grid of the path parameter; the timed result is
then slowed uniformly (t -> k t divides velocities by k and accelerations by k²) until every limit holds
at every sample, so that the written samples meet the limits exactly.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from spacearm_cli.core.collision import EdgeStatus, edge_check
from spacearm_cli.core.types import FloatArray, Problem

MODES = ("spline", "polyline")
SPLINE_LIMIT_FRACTION = 0.97  # of the limits TOPP-RA is asked for (see spline_trajectory)


@dataclass(frozen=True, slots=True, eq=False)
class Trajectory:
    """A timed joint trajectory, sampled.

    Attributes:
        mode: "polyline" (stops at every node, the certified path) or "spline" (TOPP-RA along a spline).
        t: (K,) sample times [s], from 0 to the duration; they include every node's passing time.
        q, qd, qdd: (K, N) joint positions [rad], velocities [rad/s] and accelerations [rad/s²].
        node_times: (P,) the time each path node is passed [s].
        duration: total time [s].
        note: why the mode differs from the one asked for, if it does ("" otherwise).
    """

    mode: str
    t: FloatArray
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    node_times: FloatArray
    duration: float
    note: str = ""


def _check_limits(Q: FloatArray, v_max: FloatArray, a_max: FloatArray) -> None:
    if Q.ndim != 2 or Q.shape[0] < 2:
        raise ValueError(f"a path needs at least 2 nodes, got shape {Q.shape}")
    n = Q.shape[1]
    for name, lim in (("velocity", v_max), ("acceleration", a_max)):
        if lim.shape != (n,) or not np.all(np.isfinite(lim)) or not np.all(lim > 0):
            raise ValueError(f"{name} limits must be {n} positive finite numbers, got {lim}")


def polyline_trajectory(Q: FloatArray, v_max: FloatArray, a_max: FloatArray, dt: float) -> Trajectory:
    """Time-optimal rest-to-rest motion along each straight edge of Q (P, N) [rad], sampled every dt [s].

    Edge k with ``Δq = Q[k+1] − Q[k]`` and parameter s in [0, 1]: ``ṡ <= V = min_j v_j/|Δq_j|``, ``s̈ <=
    A = min_j a_j/|Δq_j|``; accelerate at A, coast at V, brake at A (a triangle when ``V² > A``).
    """
    Q = np.asarray(Q, dtype=np.float64)
    v_max = np.asarray(v_max, dtype=np.float64)
    a_max = np.asarray(a_max, dtype=np.float64)
    _check_limits(Q, v_max, a_max)
    ts: list[FloatArray] = []
    qs: list[FloatArray] = []
    qds: list[FloatArray] = []
    qdds: list[FloatArray] = []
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
        m = max(2, int(np.ceil(T / dt)) + 1)
        tau = np.linspace(0.0, T, m)
        s = np.where(
            tau < t_acc,
            0.5 * A * tau**2,
            np.where(
                tau <= t_acc + t_cruise,
                0.5 * A * t_acc**2 + V * (tau - t_acc),
                1.0 - 0.5 * A * (T - tau) ** 2,
            ),
        )
        sd = np.where(tau < t_acc, A * tau, np.where(tau <= t_acc + t_cruise, V, A * (T - tau)))
        sdd = np.where(tau < t_acc, A, np.where(tau <= t_acc + t_cruise, 0.0, -A))
        s[-1] = 1.0
        sd[-1] = 0.0
        first = 1 if ts else 0  # the previous edge's last sample is this edge's first
        ts.append(t0 + tau[first:])
        qs.append(Q[k] + s[first:, None] * dq)
        qds.append(sd[first:, None] * dq)
        qdds.append(sdd[first:, None] * dq)
        t0 += T
        node_times.append(t0)
    if not ts:  # every edge of zero length
        z = np.zeros((1, Q.shape[1]))
        return Trajectory("polyline", np.zeros(1), Q[:1].copy(), z, z.copy(), np.array(node_times), 0.0)
    return Trajectory(
        "polyline",
        np.concatenate(ts),
        np.concatenate(qs),
        np.concatenate(qds),
        np.concatenate(qdds),
        np.array(node_times),
        t0,
    )


def _knots(Q: FloatArray) -> FloatArray:
    """Spline knots: cumulative joint-space chord length, normalised to [0, 1]; repeated nodes merged."""
    seg = np.linalg.norm(np.diff(Q, axis=0), axis=1)
    ss = np.concatenate([[0.0], np.cumsum(seg)])
    return ss / ss[-1]


def _dedupe(Q: FloatArray) -> tuple[FloatArray, np.ndarray]:
    """Q without repeated consecutive nodes, and for each node of Q its index in the result."""
    keep = np.concatenate([[True], np.linalg.norm(np.diff(Q, axis=0), axis=1) > 1e-12])
    return Q[keep], np.cumsum(keep) - 1


def _stationary_points(a: FloatArray, b: FloatArray, c: FloatArray, h: float) -> list[FloatArray]:
    """Roots in (0, h) of a x² + b x + c, per joint (0 where none), computed stably: with the cubic's
    leading coefficient at round-off level (a parabola-like piece), the textbook formula cancels."""
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = b * b - 4 * a * c
        sq = np.sqrt(np.maximum(disc, 0.0))
        t = -0.5 * (b + np.where(b >= 0, sq, -sq))  # never the difference of close numbers
        linear = np.abs(a) * h <= 1e-12 * (np.abs(b) + np.abs(c) / max(h, 1e-300))
        r1 = np.where(linear, np.where(b != 0, -c / b, np.nan), t / a)
        r2 = np.where(linear, np.nan, np.where(t != 0, c / t, np.nan))
        real = linear | (disc >= 0)
    return [np.where(real & (r > 0) & (r < h), r, 0.0) for r in (r1, r2)]


def spline_certified(
    problem: Problem,
    coefficients: FloatArray,
    knots: FloatArray,
    margin: float,
    chord_error: float = 1e-3,
    max_steps: int = 100_000,
) -> tuple[bool, str]:
    """Certify a cubic spline path (scipy `CubicSpline.c` (4, P-1, N), knots (P,)) collision-free and within
    the joint limits; returns (ok, reason if not).

    Each piece is split into chords short enough that the spline strays from them by at most
    `chord_error` [m] at any point of the arm, and each chord is certified with the links grown by that
    (their radii, so that the obstacles, the body and the other links all keep clear; the margin is the
    edge check's).
    """
    chain = problem.chain
    W = chain.arrays.motion_bound
    lo, hi = chain.limits[:, 0], chain.limits[:, 1]
    scene = problem.scene_arrays(margin, max_steps)
    for k in range(coefficients.shape[1]):
        c0, c1, c2, c3 = coefficients[:, k, :]
        h = float(knots[k + 1] - knots[k])
        # Joint extrema on the piece: the ends and the roots of q' = 3 c0 x² + 2 c1 x + c2 in (0, h).
        xs = [np.zeros_like(c3), np.full_like(c3, h), *_stationary_points(3 * c0, 2 * c1, c2, h)]
        for x in xs:
            qx = ((c0 * x + c1) * x + c2) * x + c3
            bad = (qx < lo - 1e-12) | (qx > hi + 1e-12)
            if bad.any():
                j = int(np.argmax(bad))
                return False, f"the spline leaves joint {j + 1}'s limits between nodes {k} and {k + 1}"
        qdd_max = np.maximum(np.abs(2 * c1), np.abs(6 * c0 * h + 2 * c1))  # q'' is linear on the piece
        # With m chords of length h/m the chord error per joint is (h/m)² qdd_max / 8.
        reach = float(np.max(W @ (qdd_max * h * h / 8.0)))
        m = max(1, int(np.ceil(np.sqrt(reach / chord_error))))
        dev = qdd_max * (h / m) ** 2 / 8.0
        # A point of link i is within Σ_j W[i, j] dev_j of where the chord puts it: the links grow by the
        # largest such (the margin stays the edge check's own, enforced at the configurations it visits).
        radii = chain.arrays.radii + float(np.max(W @ dev))
        radii.setflags(write=False)  # as the arm record's other arrays: one compiled edge check
        grown = chain.arrays._replace(radii=radii)
        xs_chord = np.linspace(0.0, h, m + 1)
        q_chord = ((c0 * xs_chord[:, None] + c1) * xs_chord[:, None] + c2) * xs_chord[:, None] + c3
        q_chord = np.ascontiguousarray(q_chord)
        for i in range(m):
            status, _, _, _ = edge_check(grown, scene, q_chord[i], q_chord[i + 1])
            if status != EdgeStatus.FREE:
                return False, f"the spline between nodes {k} and {k + 1} cannot be certified collision-free"
    return True, ""


def _polyline_instead(
    Q: FloatArray, v_max: FloatArray, a_max: FloatArray, dt: float, note: str
) -> Trajectory:
    """The polyline timing of Q, with the `note` that says why it stands in for the spline."""
    return dataclasses.replace(polyline_trajectory(Q, v_max, a_max, dt), note=note)


def spline_trajectory(
    problem: Problem, Q: FloatArray, v_max: FloatArray, a_max: FloatArray, dt: float, margin: float
) -> Trajectory:
    """TOPP-RA along a cubic spline through Q, certified; the polyline timing if the spline fails."""
    Q = np.asarray(Q, dtype=np.float64)
    v_max = np.asarray(v_max, dtype=np.float64)
    a_max = np.asarray(a_max, dtype=np.float64)
    _check_limits(Q, v_max, a_max)
    Qd, index = _dedupe(Q)
    if Qd.shape[0] < 3:  # one straight edge: the spline is the edge, and TOPP-RA gives the trapezoid
        return _polyline_instead(
            Q, v_max, a_max, dt, "a straight path: the polyline timing is the time-optimal one"
        )
    import toppra
    from toppra import algorithm, constraint

    knots = _knots(Qd)
    # Not-a-knot ends (TOPP-RA starts and ends at rest anyway); clamped ends (q' = 0) make the path
    # parameter singular there and cost TOPP-RA accuracy (measured: 5 % slower on a straight line).
    path = toppra.SplineInterpolator(knots, Qd, bc_type="not-a-knot")
    ok, reason = spline_certified(problem, path.cspl.c, knots, margin)
    if not ok:
        return _polyline_instead(Q, v_max, a_max, dt, f"spline refused: {reason}")
    # TOPP-RA holds the limits at its gridpoints; between them q̈ can rise a little (the path's curvature
    # varies), so it is asked for 97 % of them, and the samples are then checked against the full limits.
    limits = [
        constraint.JointVelocityConstraint(np.stack([-v_max, v_max], axis=1) * SPLINE_LIMIT_FRACTION),
        constraint.JointAccelerationConstraint(np.stack([-a_max, a_max], axis=1) * SPLINE_LIMIT_FRACTION),
    ]
    gridpoints = np.unique(np.concatenate([knots, np.linspace(0.0, 1.0, 200 + 20 * Qd.shape[0] + 1)]))
    timed = algorithm.TOPPRA(limits, path, gridpoints=gridpoints, parametrizer="ParametrizeConstAccel")
    if timed.compute_trajectory(0.0, 0.0) is None:
        return _polyline_instead(Q, v_max, a_max, dt, "spline refused: TOPP-RA found no feasible timing")
    grid = np.asarray(timed.problem_data.gridpoints)
    sd = np.asarray(timed.problem_data.sd_vec)
    grid_times, _ = _const_accel(grid, sd)
    T = float(grid_times[-1])
    node_t = np.interp(knots, grid, grid_times)  # the knots are gridpoints
    # Sampled every dt, and at every gridpoint, where s̈ (hence q̈) may jump: no jump falls inside an interval.
    t = np.unique(np.concatenate([np.linspace(0.0, T, max(2, int(np.ceil(T / dt)) + 1)), grid_times]))
    q, qd, qdd = _sample_const_accel(path, grid, sd, t)
    # Slow down uniformly until every sample meets the limits (TOPP-RA meets them on its grid).
    k = max(1.0, float(np.max(np.abs(qd) / v_max)), float(np.sqrt(np.max(np.abs(qdd) / a_max))))
    k *= 1.0 + 1e-9 if k > 1.0 else 1.0
    return Trajectory("spline", t * k, q, qd / k, qdd / (k * k), node_t[index] * k, T * k)


def _const_accel(grid: FloatArray, sd: FloatArray) -> tuple[FloatArray, FloatArray]:
    """TOPP-RA's timing as TOPP-RA's "ConstAccel" parametrizer reads it: the path parameter s moves at
    constant acceleration between gridpoints. Returns the times of the gridpoints [s] and the path
    accelerations s̈ (one per interval)."""
    ds = np.diff(grid)
    with np.errstate(divide="ignore", invalid="ignore"):
        steps = np.where(sd[:-1] + sd[1:] > 0, 2.0 * ds / (sd[:-1] + sd[1:]), 0.0)
        sdd = np.where(ds > 0, (sd[1:] ** 2 - sd[:-1] ** 2) / (2.0 * ds), 0.0)
    return np.concatenate([[0.0], np.cumsum(steps)]), sdd


def _sample_const_accel(
    path: object, grid: FloatArray, sd: FloatArray, t: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """q, q̇, q̈ (K, N) at times t of the path timed by (grid, sd): s, ṡ, s̈ in closed form per interval,
    then ``q̇ = q'(s) ṡ`` and ``q̈ = q'(s) s̈ + q''(s) ṡ²``, so the three are exactly consistent."""
    times, sdd = _const_accel(grid, sd)
    k = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(sdd) - 1)
    tau = t - times[k]
    s_dot = sd[k] + sdd[k] * tau
    s = np.clip(grid[k] + sd[k] * tau + 0.5 * sdd[k] * tau**2, grid[0], grid[-1])
    d0, d1, d2 = path(s), path(s, 1), path(s, 2)  # type: ignore[operator]
    return d0, d1 * s_dot[:, None], d1 * sdd[k][:, None] + d2 * (s_dot**2)[:, None]


def trajectory(
    problem: Problem,
    Q: FloatArray,
    v_max: FloatArray,
    a_max: FloatArray,
    mode: str,
    dt: float = 0.01,
    margin: float = 1e-4,
) -> Trajectory:
    """Time the path Q (P, N) [rad] in `mode` ("spline" or "polyline"), sampled every `dt` [s]."""
    if mode not in MODES:
        raise ValueError(f"unknown trajectory mode {mode!r}; choose from {', '.join(MODES)}")
    if not dt > 0:
        raise ValueError(f"dt must be positive, got {dt}")
    if mode == "polyline":
        return polyline_trajectory(Q, v_max, a_max, dt)
    return spline_trajectory(problem, Q, v_max, a_max, dt, margin)
