"""Time parameterisation: samples at a fixed rate ending at rest, limits at every sample (and, for the
spline, between them), the path followed, time-optimality on straight edges, and the spline's own
certification."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from spacearm_cli.core.kinematics import joint_positions
from spacearm_cli.core.trajectory import polyline_trajectory, spline_certified, trajectory
from spacearm_cli.core.types import Chain
from spacearm_cli.core.verify.trajectory import check_trajectory_np
from tests.reference import PAPER_Q_START, chains, configurations, finite, paper_chain, problem_of

DT = 0.01


def check(traj, Q, v, a) -> list[str]:
    return check_trajectory_np(
        traj.t, traj.q, traj.qd, traj.qdd, traj.node_times, Q, v, a, traj.mode == "polyline"
    )


def test_the_checks_catch_wrong_trajectories() -> None:
    """Velocities 1.5 % low, accelerations zeroed, a sample off the edge, limits: each is caught."""
    Q = np.array([[0.0, 0.0], [1.0, 0.5], [1.5, -0.5]])
    v, a = np.array([0.5, 0.5]), np.array([1.0, 1.0])
    good = polyline_trajectory(Q, v, a, DT)
    assert check(good, Q, v, a) == []
    args = (good.t, good.q, good.qd, good.qdd, good.node_times, Q, v, a, True)
    slow = check_trajectory_np(good.t, good.q, 0.985 * good.qd, *args[3:])
    assert "the velocities are not the derivative of the positions" in slow
    flat = check_trajectory_np(good.t, good.q, good.qd, 0.0 * good.qdd, *args[4:])
    assert "the accelerations are not the derivative of the velocities" in flat
    bent = good.q.copy()
    bent[len(bent) // 4, 1] += 1e-3
    assert any("straight edge" in f for f in check_trajectory_np(good.t, bent, *args[2:]))
    fast = check_trajectory_np(
        good.t * 0.5, good.q, 2 * good.qd, 4 * good.qdd, 0.5 * good.node_times, *args[5:]
    )
    assert any("velocity exceeds" in f for f in fast) and any("positions move faster" in f for f in fast)
    tight = np.array([[-0.1, 1.2], [-1.0, 1.0]])
    assert "a sample leaves the joint limits" in check_trajectory_np(*args, tight)
    late_times = good.node_times.copy()
    late_times[1] += 0.05
    late = check_trajectory_np(*args[:4], late_times, *args[5:])
    assert any("misses a path node" in f for f in late) and "the polyline does not stop at a node" in late
    uneven = good.t.copy()
    uneven[1:-1] += 1e-4 * np.sin(np.arange(1, len(uneven) - 1))
    assert "the samples are not evenly spaced in time" in check_trajectory_np(uneven, *args[1:])
    moving = good.qd.copy()
    moving[-1] = 1e-3
    assert any("at rest" in f for f in check_trajectory_np(good.t, good.q, moving, *args[3:]))
    short = check_trajectory_np(good.t[:-3], good.q[:-3], good.qd[:-3], good.qdd[:-3], *args[4:])
    assert "the last sample is not the first at or past the end of the motion" in short


def test_the_checks_catch_wrong_spline_trajectories() -> None:
    """On a spline (q̈ jumping inside sample intervals): velocities 1.5 % low, accelerations zeroed or
    without their q'' ṡ² part, a sample off the motion: each is caught."""
    chain = paper_chain()
    Q = np.tile(PAPER_Q_START, (4, 1))
    Q[:, :3] += np.array([[0, 0, 0], [0.3, 0.1, 0], [0.6, 0.3, 0.1], [0.9, 0.4, 0.3]])
    chain = Chain.from_dh(chain.dh, chain.ee, chain.link_radii, np.tile([-np.inf, np.inf], (7, 1)))
    v, a = np.full(7, 0.5), np.full(7, 1.0)
    good = trajectory(problem_of(chain, np.empty((0, 4))), Q, v, a, "spline")
    assert good.mode == "spline" and check(good, Q, v, a) == []
    rest = (good.node_times, Q, v, a, False)
    slow = check_trajectory_np(good.t, good.q, 0.985 * good.qd, good.qdd, *rest)
    assert "the velocities are not the derivative of the positions" in slow
    flat = check_trajectory_np(good.t, good.q, good.qd, 0.0 * good.qdd, *rest)
    assert "the accelerations are not the derivative of the velocities" in flat
    # q̈ = q' s̈ + q'' ṡ²: along the path's direction alone (q' s̈) it misses the turn at the corners.
    direction = good.qd / np.maximum(np.linalg.norm(good.qd, axis=1, keepdims=True), 1e-12)
    tangential = np.sum(good.qdd * direction, axis=1, keepdims=True) * direction
    assert "the accelerations are not the derivative of the velocities" in check_trajectory_np(
        good.t, good.q, good.qd, tangential, *rest
    )
    jolted = good.q.copy()
    jolted[len(jolted) // 3] += 1e-4
    assert check_trajectory_np(good.t, jolted, good.qd, good.qdd, *rest) != []


@settings(max_examples=30, deadline=None)
@given(st.data())
def test_polyline_meets_limits_and_follows_the_path(data: st.DataObject) -> None:
    n = data.draw(st.integers(1, 8))
    p = data.draw(st.integers(2, 6))
    Q = np.array([data.draw(configurations(n)) for _ in range(p)])
    if data.draw(st.booleans()):
        Q[1] = Q[0]  # a zero-length edge
    v = data.draw(hnp.arrays(np.float64, n, elements=st.floats(0.05, 5.0, **finite)))
    a = data.draw(hnp.arrays(np.float64, n, elements=st.floats(0.05, 20.0, **finite)))
    traj = polyline_trajectory(Q, v, a, DT)
    assert check(traj, Q, v, a) == []
    assert traj.node_times[0] == 0.0 and traj.node_times[-1] == pytest.approx(traj.duration)


def test_polyline_edge_time_is_the_bang_coast_bang_minimum() -> None:
    """One edge, joint 1 dominant: 2 rad at 1 rad/s and 2 rad/s² takes 2/1 + 1/2 = 2.5 s; a short one
    (0.1 rad) never reaches 1 rad/s: 2 sqrt(0.1/2) s."""
    v, a = np.array([1.0, 1.0]), np.array([2.0, 2.0])
    long = polyline_trajectory(np.array([[0.0, 0.0], [2.0, 0.5]]), v, a, DT)
    assert long.duration == pytest.approx(2.5)
    short = polyline_trajectory(np.array([[0.0, 0.0], [0.1, 0.0]]), v, a, DT)
    assert short.duration == pytest.approx(2 * np.sqrt(0.05))
    assert float(np.max(np.abs(long.qd[:, 0]))) == pytest.approx(1.0)


# Sample steps that divide none of the durations below, one that may, and coarse ones.
DTS = [0.01, 0.001, 0.0037, 0.013, 0.1, 0.37, 1.0]


def corners() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A path with gentle corners on the paper's arm (no joint limits): (chain, Q, v, a)."""
    chain = paper_chain()
    chain = Chain.from_dh(chain.dh, chain.ee, chain.link_radii, np.tile([-np.inf, np.inf], (7, 1)))
    Q = np.tile(PAPER_Q_START, (4, 1))
    Q[:, :3] += np.array([[0, 0, 0], [0.3, 0.1, 0], [0.6, 0.3, 0.1], [0.9, 0.4, 0.3]])
    return chain, Q, np.full(7, 0.5), np.full(7, 1.0)


def assert_fixed_rate(traj, Q: np.ndarray, dt: float) -> None:
    """t_k = k dt from 0; the first row is the start at rest, the last the last node at rest, and it is
    the first sample at or past the duration."""
    assert traj.t[0] == 0.0
    np.testing.assert_array_equal(traj.t, np.arange(len(traj.t)) * dt)
    if len(traj.t) < 4500:  # beyond, the spacing of doubles near t[-1] is itself 1e-12 dt
        np.testing.assert_allclose(np.diff(traj.t), dt, rtol=1e-12, atol=0.0)
    assert traj.t[-1] >= traj.duration > traj.t[-2]
    np.testing.assert_array_equal(traj.q[0], Q[0])
    np.testing.assert_array_equal(traj.qd[0], 0.0)
    np.testing.assert_array_equal(traj.q[-1], Q[-1])
    np.testing.assert_array_equal(traj.qd[-1], 0.0)
    np.testing.assert_array_equal(traj.qdd[-1], 0.0)
    assert traj.node_times[-1] == traj.duration


def on_segments(q: np.ndarray, Q: np.ndarray) -> float:
    """The largest distance [rad] of a configuration of q (K, N) from the polyline Q (P, N)."""
    a, b = Q[:-1], Q[1:]
    ab = b - a
    u = np.einsum("kpn,pn->kp", q[:, None, :] - a, ab) / np.maximum(np.sum(ab * ab, axis=1), 1e-300)
    nearest = a + np.clip(u, 0.0, 1.0)[..., None] * ab
    return float(np.max(np.min(np.linalg.norm(q[:, None, :] - nearest, axis=2), axis=1)))


@pytest.mark.parametrize("dt", DTS)
def test_polyline_samples_at_a_fixed_rate(dt: float) -> None:
    Q = np.array([[0.0, 0.0], [1.0, 0.5], [1.0, 0.5], [1.5, -0.5], [1.52, -0.49]])  # a repeated node
    v, a = np.array([0.5, 0.7]), np.array([1.0, 3.0])
    traj = polyline_trajectory(Q, v, a, dt)
    assert_fixed_rate(traj, Q, dt)
    assert on_segments(traj.q, Q) <= 1e-12
    assert check(traj, Q, v, a) == []
    # One motion, read off at the samples: a quarter of dt (k dt = 4k dt/4 exactly) gives the same rows.
    fine = polyline_trajectory(Q, v, a, dt / 4)
    assert fine.duration == traj.duration
    np.testing.assert_array_equal(fine.node_times, traj.node_times)
    rows = min(len(traj.t), len(fine.t[::4]))
    for coarse, dense in ((traj.q, fine.q), (traj.qd, fine.qd), (traj.qdd, fine.qdd)):
        np.testing.assert_array_equal(dense[::4][:rows], coarse[:rows])


@pytest.mark.parametrize("dt", [0.01, 0.0037, 0.3])
def test_polyline_samples_are_the_closed_form(dt: float) -> None:
    """One edge, 2 rad at 1 rad/s and 2 rad/s²: q = t² until 0.5 s, then 0.25 + (t − 0.5), then braking
    to 2 rad at 2.5 s: the samples are that profile at k dt, not an interpolation."""
    Q = np.array([[0.0, 0.0], [2.0, 0.5]])
    traj = polyline_trajectory(Q, np.array([1.0, 1.0]), np.array([2.0, 2.0]), dt)
    t = traj.t
    q1 = np.where(t < 0.5, t**2, np.where(t < 2.0, 0.25 + (t - 0.5), 2.0 - (np.minimum(t, 2.5) - 2.5) ** 2))
    qd1 = np.where(t < 0.5, 2 * t, np.where(t < 2.0, 1.0, 2.0 * np.maximum(2.5 - t, 0.0)))
    qdd1 = np.where(t < 0.5, 2.0, np.where(t < 2.0, 0.0, np.where(t < 2.5, -2.0, 0.0)))
    np.testing.assert_allclose(traj.q[:, 0], q1, atol=1e-12)
    np.testing.assert_allclose(traj.q[:, 1], q1 / 4, atol=1e-12)
    np.testing.assert_allclose(traj.qd[:, 0], qd1, atol=1e-12)
    np.testing.assert_array_equal(traj.qdd[:, 0], qdd1)
    assert traj.duration == pytest.approx(2.5, abs=1e-12)


@pytest.mark.parametrize("dt", DTS)
def test_spline_samples_at_a_fixed_rate(dt: float) -> None:
    chain, Q, v, a = corners()
    traj = trajectory(problem_of(chain, np.empty((0, 4))), Q, v, a, "spline", dt)
    assert traj.mode == "spline"
    assert_fixed_rate(traj, Q, dt)
    assert check(traj, Q, v, a) == []
    # One motion, read off at the samples: a quarter of dt (k dt = 4k dt/4 exactly) gives the same rows.
    fine = trajectory(problem_of(chain, np.empty((0, 4))), Q, v, a, "spline", dt / 4)
    assert fine.duration == traj.duration
    np.testing.assert_array_equal(fine.node_times, traj.node_times)
    rows = min(len(traj.t), len(fine.t[::4]))
    np.testing.assert_array_equal(fine.t[::4][:rows], traj.t[:rows])
    for coarse, dense in ((traj.q, fine.q), (traj.qd, fine.qd), (traj.qdd, fine.qdd)):
        np.testing.assert_allclose(dense[::4][:rows], coarse[:rows], rtol=0, atol=1e-12)


def test_spline_slowed_down_meets_the_limits_between_samples(monkeypatch: pytest.MonkeyPatch) -> None:
    """Asked of TOPP-RA beyond the limits, the spline is slowed by the least factor that holds them at
    every instant: read at 0.1 ms, no sample exceeds a limit, and one comes within 0.1 % of one."""
    import spacearm_cli.core.trajectory.spline as module

    chain, Q, v, a = corners()
    monkeypatch.setattr(module, "SPLINE_LIMIT_FRACTION", 1.2)
    traj = trajectory(problem_of(chain, np.empty((0, 4))), Q, v, a, "spline", 1e-4)
    assert traj.mode == "spline"
    peak = max(float(np.max(np.abs(traj.qd) / v)), float(np.max(np.abs(traj.qdd) / a)))
    assert 0.999 < peak <= 1.0 + 1e-9
    coarse = trajectory(problem_of(chain, np.empty((0, 4))), Q, v, a, "spline", 0.01)
    assert coarse.duration == traj.duration
    assert check(coarse, Q, v, a) == []


def test_toppra_on_a_straight_edge_matches_the_closed_form() -> None:
    """TOPP-RA along a two-node path (a straight line) finds the same optimum as the trapezoid."""
    from spacearm_cli.core.trajectory.spline import SPLINE_LIMIT_FRACTION, _knots, spline_trajectory

    Q = np.array([[0.0, 0.0, 0.0], [0.6, -0.3, 0.2], [1.2, -0.6, 0.4]])  # three collinear nodes
    v, a = np.array([0.5, 0.5, 0.5]), np.array([1.0, 1.0, 1.0])
    chain = Chain.unlimited(
        [[0.0, 0.0, 0.1, 0.0], [0.3, 0.0, 0.0, 0.0], [0.3, 0.0, 0.0, 0.0]], [0.2, 0.0, 0.0, 0.0]
    )
    spline = spline_trajectory(problem_of(chain, np.empty((0, 4))), Q, v, a, DT, 1e-4)
    assert spline.mode == "spline" and _knots(Q)[1] == pytest.approx(0.5)
    straight = polyline_trajectory(Q[[0, 2]], v, a, DT)
    # TOPP-RA is asked for 97 % of the limits (see spline_trajectory): the optimum, slowed by that much.
    assert straight.duration <= spline.duration <= 1.01 * straight.duration / SPLINE_LIMIT_FRACTION
    assert check(spline, Q, v, a) == []


def test_spline_is_faster_than_stopping_at_gentle_corners() -> None:
    chain = paper_chain()
    steps = [[0, 0, 0], [0.3, 0.1, 0], [0.6, 0.3, 0.1], [0.9, 0.4, 0.3]]  # joints 1-3 [rad]
    Q = np.tile(PAPER_Q_START, (4, 1))
    Q[:, :3] += np.array(steps)
    chain = Chain.from_dh(chain.dh, chain.ee, chain.link_radii, np.tile([-np.inf, np.inf], (7, 1)))
    v, a = np.full(7, 0.5), np.full(7, 1.0)
    spline = trajectory(problem_of(chain, np.empty((0, 4))), Q, v, a, "spline")
    polyline = trajectory(problem_of(chain, np.empty((0, 4))), Q, v, a, "polyline")
    assert spline.mode == "spline" and spline.note == ""
    assert spline.duration < 0.8 * polyline.duration
    assert check(spline, Q, v, a) == []


def test_spline_refused_where_it_leaves_the_joint_limits() -> None:
    chain = paper_chain()
    limits = np.tile([-np.pi, np.pi], (7, 1))
    chain = Chain.from_dh(chain.dh, chain.ee, chain.link_radii, limits)
    q_limit = limits[6, 1]  # joint 7 at its upper limit at the middle node: the spline overshoots
    Q = np.tile(PAPER_Q_START, (3, 1))
    Q = np.tile(PAPER_Q_START, (4, 1))
    Q[:, 6] = [q_limit - 1.0, q_limit - 0.3, q_limit, q_limit - 0.8]
    Q[:, 0] = [0.0, 0.2, 0.4, 0.6]
    v, a = np.full(7, 0.5), np.full(7, 1.0)
    traj = trajectory(problem_of(chain, np.empty((0, 4))), Q, v, a, "spline")
    assert traj.mode == "polyline" and "leaves joint 7's limits" in traj.note
    assert check(traj, Q, v, a) == []


def test_spline_refused_where_it_meets_an_obstacle() -> None:
    """An obstacle on the spline between two nodes (but off the polyline) is found by the certification."""
    import toppra

    from spacearm_cli.core.trajectory.spline import _knots

    chain = Chain.unlimited(
        [[0.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]], [1.0, 0.0, 0.0, 0.0], link_radius=0.01
    )
    Q = np.array([[0.0, 0.0], [0.8, 0.0], [0.8, 0.8]])
    knots = _knots(Q)
    path = toppra.SplineInterpolator(knots, Q, bc_type="not-a-knot")
    q_mid = path(0.5 * (knots[1] + knots[2]))
    tip = joint_positions(chain.arrays, np.ascontiguousarray(q_mid))[-1]
    obstacle = np.array([[*tip, 0.02]])
    ok, reason = spline_certified(problem_of(chain, obstacle), path.cspl.c, knots, 1e-4)
    assert not ok and "cannot be certified" in reason
    ok, _ = spline_certified(problem_of(chain, np.array([[5.0, 5.0, 5.0, 0.1]])), path.cspl.c, knots, 1e-4)
    assert ok


# Paths hypothesis found whose spline q̈ drifts by a fifth of the limit across one TOPP-RA gridpoint
# interval and steps back at the next (a node close to its neighbour: a short, sharply curved piece).
SAWTOOTH_PATHS = [
    [
        [7.080789610397638e-34, 0.2362032118516707, 0.2764690544821029],
        [0.21584870494882014, 0.24078440336565193, -0.12353094551789712],
        [0.01852678086028861, 0.27833640649004626, -0.01220026144260522],
        [0.038526780860288615, 0.27833640649004626, -0.012200261442604221],
    ],
    [
        [-0.053958351224262124, -0.12817678869473265],
        [-0.30361088316877116, -0.1469412116192214],
        [-0.30361076395948156, -0.14961787317834413],
        [-0.29091274994002836, -0.14961787317834413],
    ],
    [
        [-0.29848250626587236, -0.29848250626587236],
        [-0.29848238705658275, -0.2984824998963363],
        [-0.5969648933224552, -0.29848255950098107],
        [-0.8954473995883275, 0.02928131387696581],
    ],
    [
        [0.38540292016728195, -1.2181390522488394e-294],
        [0.3654214488280153, 0.0758601057861189],
        [0.3654214488280153, -0.11669564770735183],
        [0.3654214488280153, -0.11668564770735183],
    ],
]


@pytest.mark.parametrize("dt", [0.01, 0.0037, 0.1])
@pytest.mark.parametrize("path", range(len(SAWTOOTH_PATHS)))
def test_spline_checks_hold_where_toppra_steps_the_acceleration(path: int, dt: float) -> None:
    Q = np.array(SAWTOOTH_PATHS[path])
    n = Q.shape[1]
    chain = Chain.unlimited([[0.0, 0.0, 0.0, 0.0]] * n, [0.1, 0.0, 0.0, 0.0])
    v, a = np.full(n, 0.7), np.full(n, 1.5)
    traj = trajectory(problem_of(chain, np.empty((0, 4))), Q, v, a, "spline", dt)
    assert traj.mode == "spline"
    assert_fixed_rate(traj, Q, dt)
    assert check(traj, Q, v, a) == []


def test_spline_gridpoint_next_to_a_knot_does_not_wreck_the_timing() -> None:
    """A knot 6e-17 from one of TOPP-RA's uniform gridpoints made a sliver interval whose s̈ was solver
    noise over its length, and the motion 7000 times slower; moving the node 1 µm away did not."""
    from spacearm_cli.core.trajectory.spline import _knots

    chain = Chain.unlimited([[0.0, 0.0, 0.0, 0.0]] * 2, [0.1, 0.0, 0.0, 0.0])
    v, a = np.full(2, 0.7), np.full(2, 1.5)
    Q = np.array([[0.0, 0.0], [10 / 9, 0.0], [10 / 9, 1.0], [10 / 9 + 1.0, 1.0]]) * 0.3
    assert abs(_knots(Q)[1] - 100 / 280) < 1e-15  # gridpoint 100 of 280
    moved = Q.copy()
    moved[1:3, 0] += 1e-6
    near = trajectory(problem_of(chain, np.empty((0, 4))), Q, v, a, "spline")
    away = trajectory(problem_of(chain, np.empty((0, 4))), moved, v, a, "spline")
    assert near.mode == away.mode == "spline"
    assert near.duration == pytest.approx(away.duration, rel=1e-3)


@settings(max_examples=10, deadline=None)
@given(chains(2, 6), st.data())
def test_spline_on_random_arms_meets_limits_or_falls_back(chain: Chain, data: st.DataObject) -> None:
    n = chain.n_joints
    Q = np.cumsum(data.draw(hnp.arrays(np.float64, (4, n), elements=st.floats(-0.4, 0.4, **finite))), axis=0)
    v, a = np.full(n, 0.7), np.full(n, 1.5)
    traj = trajectory(problem_of(chain, np.array([[0.3, 0.3, 0.3, 0.05]])), Q, v, a, "spline")
    assert check(traj, Q, v, a) == []


def test_a_spline_through_near_duplicate_nodes_falls_back_to_the_polyline() -> None:
    """Nodes 1e-12 rad apart (hypothesis found them) made TOPP-RA's timing 7e6 s, past the sample limit;
    such a spline is refused for the polyline, which takes them as one node."""
    chain = Chain.unlimited([[0.0, 0.0, 0.0, 0.0]] * 5, [0.1, 0.0, 0.0, 0.0])
    steps = np.full((4, 5), 1e-12)
    steps[0, 0], steps[1, 0], steps[3, 0], steps[3, 2] = -0.398, -0.278, 0.358, 0.197
    Q = np.cumsum(steps, axis=0)
    v, a = np.full(5, 0.7), np.full(5, 1.5)
    traj = trajectory(problem_of(chain, np.empty((0, 4))), Q, v, a, "spline")
    assert traj.mode == "polyline" and "spline refused: TOPP-RA's timing takes" in traj.note
    assert traj.duration == pytest.approx(polyline_trajectory(Q, v, a, 0.01).duration)
    assert check(traj, Q, v, a) == []
