"""The ``spline`` timing: TOPP-RA along a certified C² cubic spline through the nodes.

A C² cubic spline through the nodes (not-a-knot ends; knots at the cumulative joint-space chord length),
timed time-optimally along it by TOPP-RA (the `toppra` package; Pham & Pham 2018), so the arm does not
stop at the nodes. (A shape-preserving PCHIP cubic, which never overshoots the joint limits, was tried:
its q'' jumps at the nodes made TOPP-RA's timings slower than the polyline's or infeasible.) The spline
leaves the certified polyline between nodes, so it is certified here on its own: split into straight
chords, each checked by the certified edge check with the margin grown by how far the spline can stray
from the chord (the chord error of a cubic piece is at most ``h² max|q''| / 8`` per joint, q'' being
linear on the piece, and a configuration that far in joint j moves a point of link i at most ``Σ_j W[i,
j] dev_j``, see `records.motion_bound_np`); its joint limits are checked at the exact extrema of each
cubic piece. If either fails, the polyline timing stands in for it, with a note saying why.

TOPP-RA enforces the limits on a grid of the path parameter; between its gridpoints the motion can exceed
them a little, so the timed result is slowed uniformly (t -> k t divides velocities by k and
accelerations by k²) by the least k that makes the limits hold at every instant (`exact_limits`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from spacearm_cli.core.edges import EdgeStatus, edge_check
from spacearm_cli.core.trajectory.exact_limits import const_accel, peak_ratios, sample_const_accel
from spacearm_cli.core.trajectory.polyline import edge_profiles, polyline_trajectory
from spacearm_cli.core.trajectory.timed import Trajectory, check_limits, sample_times
from spacearm_cli.core.types import FloatArray, Problem

SPLINE_LIMIT_FRACTION = 0.97  # of the limits TOPP-RA is asked for (see spline_trajectory)
# A spline whose timing takes longer than this many times the polyline (at rest at every node) through
# the same nodes is refused for the polyline: measured only on near-duplicate nodes, where a knot interval
# of 1e-12 makes TOPP-RA's timing stall.
SPLINE_SLOWEST = 10.0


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
    check_limits(Q, v_max, a_max)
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
    grid_times, sdd = const_accel(grid, sd)
    if not (np.all(np.isfinite(sd)) and np.all(np.diff(grid_times) > 0)):
        # ṡ = 0 at two gridpoints in a row (or no number at all): no finite time covers that interval.
        return _polyline_instead(Q, v_max, a_max, dt, "spline refused: TOPP-RA's timing stalls on the path")
    # The least uniform slow-down under which the limits hold at every instant (TOPP-RA's hold on its grid).
    v_peak, a_peak = peak_ratios(path.cspl, grid, sd, grid_times, sdd, v_max, a_max)
    k = max(1.0, v_peak, float(np.sqrt(a_peak)))
    k *= 1.0 + 1e-9 if k > 1.0 else 1.0  # so that rounding in the samples cannot cross a limit
    T = float(grid_times[-1]) * k
    polyline_s = edge_profiles(Q, v_max, a_max)[-1]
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
    qi, qdi, qddi = sample_const_accel(path, grid, sd, t[inside] / k)
    q[inside], qd[inside], qdd[inside] = qi, qdi / k, qddi / (k * k)
    return Trajectory("spline", t, q, qd, qdd, node_t[index], T)
