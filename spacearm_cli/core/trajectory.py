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

Both end at rest. TOPP-RA enforces the limits on a grid of the path parameter; between its gridpoints
the motion can exceed them a little, so the timed result is slowed uniformly (t -> k t divides
velocities by k and accelerations by k²) by the least k that makes the limits hold at every instant:
on each interval of TOPP-RA's grid q̇ and q̈ are polynomials in time, whose extrema are found exactly.

Samples are read off the timed motion in closed form at the fixed rate of the caller's dt: ``t_k = k dt``
for k = 0..K, K the least with ``K dt >= T`` (T the duration). Samples at or past T hold the end at rest;
the duration and the node times are the motion's own, not rounded to the grid.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from spacearm_cli.core.collision import EdgeStatus, edge_check
from spacearm_cli.core.errors import InvalidInputError
from spacearm_cli.core.types import FloatArray, Problem

MODES = ("spline", "polyline")
MAX_SAMPLES = 2_000_000  # rows of trajectory.csv (about 1 GB for a 7-joint arm): more is a unit mistake
SPLINE_LIMIT_FRACTION = 0.97  # of the limits TOPP-RA is asked for (see spline_trajectory)
# A spline whose timing takes longer than this many times the polyline (at rest at every node) through
# the same nodes is refused for the polyline: measured only on near-duplicate nodes, where a knot interval
# of 1e-12 makes TOPP-RA's timing stall.
SPLINE_SLOWEST = 10.0


@dataclass(frozen=True, slots=True, eq=False)
class Trajectory:
    """A timed joint trajectory, sampled.

    Attributes:
        mode: "polyline" (stops at every node, the certified path) or "spline" (TOPP-RA along a spline).
        t: (K+1,) sample times [s], ``k dt`` for k = 0..K (see `sample_times`): the last is at or just
            past the duration, and the samples at or past it hold the end at rest.
        q, qd, qdd: (K+1, N) joint positions [rad], velocities [rad/s] and accelerations [rad/s²]; where
            q̈ jumps (a switch of the profile), a sample holds the value that follows the switch.
        node_times: (P,) the time each path node is passed [s] (exact, not on the sample grid).
        duration: total time [s] (exact, not rounded to the sample grid).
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
    if Q.ndim != 2 or Q.shape[0] < 1:  # one node: the start already met the goal, and nothing moves
        raise ValueError(f"a path needs at least 1 node, got shape {Q.shape}")
    n = Q.shape[1]
    for name, lim in (("velocity", v_max), ("acceleration", a_max)):
        if lim.shape != (n,) or not np.all(np.isfinite(lim)) or not np.all(lim > 0):
            raise ValueError(f"{name} limits must be {n} positive finite numbers, got {lim}")


def sample_times(duration: float, dt: float) -> FloatArray:
    """The sample grid ``k dt`` [s], k = 0..K, K the least with ``K dt >= duration``: a fixed rate, whose
    last sample is the end (at rest) however dt divides the duration."""
    if duration <= 0.0:
        return np.zeros(1)
    if not duration / dt <= MAX_SAMPLES:
        raise InvalidInputError(
            f"the trajectory would take {duration:.4g} s, {duration / dt:.3g} samples at "
            f"trajectory.sample_dt = {dt:g} s (at most {MAX_SAMPLES:g}): raise sample_dt or the velocity "
            "and acceleration limits"
        )
    K = max(1, int(np.ceil(duration / dt)))
    while K > 1 and (K - 1) * dt >= duration:  # the quotient rounded up past an exact multiple
        K -= 1
    while K * dt < duration:  # or down below one
        K += 1
    return np.arange(K + 1, dtype=np.float64) * dt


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


def _edge_profiles(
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
    _check_limits(Q, v_max, a_max)
    edges, starts, profiles, node_times, t0 = _edge_profiles(Q, v_max, a_max)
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
    if Qd.shape[0] < 2:
        return _polyline_instead(Q, v_max, a_max, dt, "the start met the goal: no motion")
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
    # varies), so it is asked for 97 % of them, and the motion is then slowed to the full limits.
    limits = [
        constraint.JointVelocityConstraint(np.stack([-v_max, v_max], axis=1) * SPLINE_LIMIT_FRACTION),
        constraint.JointAccelerationConstraint(np.stack([-a_max, a_max], axis=1) * SPLINE_LIMIT_FRACTION),
    ]
    m = 200 + 20 * Qd.shape[0]
    uniform = np.linspace(0.0, 1.0, m + 1)
    # No gridpoint right next to a knot: on a sliver of an interval TOPP-RA's s̈ is its solver's tolerance
    # divided by the sliver's length (measured: 4e7 times the limit 1e-16 from a knot).
    clear = np.min(np.abs(uniform[:, None] - knots[None, :]), axis=1) > 0.25 / m
    gridpoints = np.union1d(knots, uniform[clear])
    timed = algorithm.TOPPRA(limits, path, gridpoints=gridpoints, parametrizer="ParametrizeConstAccel")
    if timed.compute_trajectory(0.0, 0.0) is None:
        return _polyline_instead(Q, v_max, a_max, dt, "spline refused: TOPP-RA found no feasible timing")
    grid = np.asarray(timed.problem_data.gridpoints)
    sd = np.asarray(timed.problem_data.sd_vec)
    grid_times, sdd = _const_accel(grid, sd)
    if not (np.all(np.isfinite(sd)) and np.all(np.diff(grid_times) > 0)):
        # ṡ = 0 at two gridpoints in a row (or no number at all): no finite time covers that interval.
        return _polyline_instead(Q, v_max, a_max, dt, "spline refused: TOPP-RA's timing stalls on the path")
    # The least uniform slow-down under which the limits hold at every instant (TOPP-RA's hold on its grid).
    v_peak, a_peak = _peak_ratios(path.cspl, grid, sd, grid_times, sdd, v_max, a_max)
    k = max(1.0, v_peak, float(np.sqrt(a_peak)))
    k *= 1.0 + 1e-9 if k > 1.0 else 1.0  # so that rounding in the samples cannot cross a limit
    T = float(grid_times[-1]) * k
    polyline_s = _edge_profiles(Q, v_max, a_max)[-1]
    slowest_s = SPLINE_SLOWEST * polyline_s
    if slowest_s < T:  # TOPP-RA's numerics on a sliver, not a property of the path
        return _polyline_instead(
            Q,
            v_max,
            a_max,
            dt,
            f"spline refused: TOPP-RA's timing takes {T:.3g} s, over {SPLINE_SLOWEST:g}x the "
            f"{polyline_s:.3g} s of stopping at every node",
        )
    node_t = grid_times[np.searchsorted(grid, knots)] * k  # the knots are gridpoints
    t = sample_times(T, dt)
    q = np.tile(Q[-1], (t.shape[0], 1))  # the end at rest, from the duration on
    qd = np.zeros_like(q)
    qdd = np.zeros_like(q)
    inside = t < T
    qi, qdi, qddi = _sample_const_accel(path, grid, sd, t[inside] / k)
    q[inside], qd[inside], qdd[inside] = qi, qdi / k, qddi / (k * k)
    return Trajectory("spline", t, q, qd, qdd, node_t[index], T)


def _const_accel(grid: FloatArray, sd: FloatArray) -> tuple[FloatArray, FloatArray]:
    """TOPP-RA's timing as TOPP-RA's "ConstAccel" parametrizer reads it: the path parameter s moves at
    constant acceleration between gridpoints. Returns the times of the gridpoints [s] and the path
    accelerations s̈ (one per interval)."""
    ds = np.diff(grid)
    with np.errstate(divide="ignore", invalid="ignore"):
        steps = np.where(sd[:-1] + sd[1:] > 0, 2.0 * ds / (sd[:-1] + sd[1:]), 0.0)
        sdd = np.where(ds > 0, (sd[1:] ** 2 - sd[:-1] ** 2) / (2.0 * ds), 0.0)
    return np.concatenate([[0.0], np.cumsum(steps)]), sdd


def _poly_mul(a: FloatArray, b: FloatArray) -> FloatArray:
    """The product of polynomials (coefficients on the last axis, lowest degree first), broadcast."""
    shape = np.broadcast_shapes(a.shape[:-1], b.shape[:-1])
    out = np.zeros((*shape, a.shape[-1] + b.shape[-1] - 1))
    for i in range(a.shape[-1]):
        out[..., i : i + b.shape[-1]] += a[..., i : i + 1] * b
    return out


def _poly_eval(c: FloatArray, y: FloatArray) -> FloatArray:
    """Polynomials c (..., d+1) (lowest degree first) at points y (..., m): (..., m), by Horner's rule."""
    out = np.broadcast_to(c[..., -1:], y.shape).copy()
    for i in range(c.shape[-1] - 2, -1, -1):
        out = out * y + c[..., i : i + 1]
    return out


def _critical_points(c: FloatArray) -> FloatArray:
    """Points of [0, 1] (..., d) that include every real root in [0, 1] of the polynomials c (..., d+1)
    (lowest degree first): the real parts of all roots, clipped, as eigenvalues of companion matrices.
    The extra points are harmless (the caller takes a maximum over points of the interval)."""
    flat = c.reshape(-1, c.shape[-1])
    d = flat.shape[1] - 1
    out = np.zeros((flat.shape[0], d))
    scale = np.max(np.abs(flat), axis=1, keepdims=True)
    # The degree: the last coefficient that matters on [0, 1] (a smaller one moves no root into [0, 1]).
    significant = np.abs(flat) > 1e-13 * scale
    degree = np.where(significant.any(axis=1), d - np.argmax(significant[:, ::-1], axis=1), 0)
    for n in range(1, d + 1):
        rows = np.flatnonzero(degree == n)
        if rows.size == 0:
            continue
        companion = np.zeros((rows.size, n, n))
        companion[:, 1:, :-1] = np.eye(n - 1)
        companion[:, :, -1] = -flat[rows, :n] / flat[rows, n : n + 1]
        out[rows, :n] = np.clip(np.linalg.eigvals(companion).real, 0.0, 1.0)
    return out.reshape(*c.shape[:-1], d)


def _peak_ratios(
    spline: object,
    grid: FloatArray,
    sd: FloatArray,
    times: FloatArray,
    sdd: FloatArray,
    v_max: FloatArray,
    a_max: FloatArray,
) -> tuple[float, float]:
    """The largest |q̇_j|/v_j and |q̈_j|/a_j over the whole motion (every instant, not samples) of the path
    `spline` (scipy's `CubicSpline`) timed by (grid, sd) at constant s̈ between gridpoints.

    On the interval from gridpoint i, with y = τ/h in [0, 1]: ``δs = ṡ_i h y + s̈ h² y²/2`` and ``ṡ =
    ṡ_i + s̈ h y``; the cubic about s_i gives ``q'(s) = q'_i + q''_i δs + q'''_i δs²/2`` and ``q''(s) =
    q''_i + q'''_i δs`` (the knots are gridpoints: one piece per interval). So ``q̇ = q' ṡ`` (degree 5
    in y) and ``q̈ = q' s̈ + q'' ṡ²`` (degree 4) are polynomials, whose extrema lie at the ends of the
    interval or at the roots of their derivatives (q̇'s is h q̈).
    """
    h = np.diff(times)
    s0, sd0 = grid[:-1], sd[:-1]
    g1, g2, g3 = (spline(s0, nu) for nu in (1, 2, 3))  # type: ignore[operator]
    ds = np.stack([np.zeros_like(h), sd0 * h, 0.5 * sdd * h * h], axis=-1)[:, None, :]  # (M, 1, 3)
    s_dot = np.stack([sd0, sdd * h], axis=-1)[:, None, :]  # (M, 1, 2)
    dq = _poly_mul(0.5 * g3[..., None], _poly_mul(ds, ds))  # q'(s): (M, N, 5)
    dq[..., :3] += g2[..., None] * ds
    dq[..., 0] += g1
    ddq = g3[..., None] * ds  # q''(s): (M, N, 3)
    ddq[..., 0] += g2
    vel = _poly_mul(dq, s_dot)
    acc = _poly_mul(ddq, _poly_mul(s_dot, s_dot))  # degree 4, as dq
    acc += dq * sdd[:, None, None]
    d_acc = acc[..., 1:] * np.arange(1, acc.shape[-1])
    ends = np.broadcast_to(np.array([0.0, 1.0]), (*acc.shape[:-1], 2))
    y_v = np.concatenate([ends, _critical_points(acc)], axis=-1)
    y_a = np.concatenate([ends, _critical_points(d_acc)], axis=-1)
    v_peak = np.max(np.abs(_poly_eval(vel, y_v)), axis=(0, 2)) / v_max
    a_peak = np.max(np.abs(_poly_eval(acc, y_a)), axis=(0, 2)) / a_max
    return float(np.max(v_peak)), float(np.max(a_peak))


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
