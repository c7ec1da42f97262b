"""CCD and Jacobian-transpose IK kernels: the paper target, random reachable targets, random arms."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spacearm_cli.core.ik.ccd import _constrained_angle, ccd_solve_into
from spacearm_cli.core.ik.dls import DEFAULT_MAX_ERROR_STEP
from spacearm_cli.core.ik.jt import jt_solve_into
from spacearm_cli.core.kinematics import joint_positions
from spacearm_cli.core.records import ArmArrays
from spacearm_cli.core.types import Chain
from tests.reference import (
    BENCH_ARM,
    BENCH_LIMITS,
    PAPER_ARM,
    PAPER_DH,
    PAPER_EE,
    PAPER_Q_START,
    PAPER_TARGET,
    limited_arm,
    limited_problems,
    posed_chains,
    random_reachable_targets,
    ref_points,
)


def _ccd(
    arm: ArmArrays, q0: np.ndarray, target: np.ndarray, iters: int, tol: float
) -> tuple[np.ndarray, int, float, np.ndarray]:
    q = np.array(q0, dtype=np.float64)
    errors = np.full(max(iters, 1), np.nan)
    it, err = ccd_solve_into(arm, q, target, iters, tol, errors)
    return q, int(it), float(err), errors[:it]


def _jt(
    arm: ArmArrays, q0: np.ndarray, target: np.ndarray, iters: int, tol: float
) -> tuple[np.ndarray, int, float, np.ndarray]:
    q = np.array(q0, dtype=np.float64)
    errors = np.full(max(iters, 1), np.nan)
    it, err = jt_solve_into(arm, q, target, iters, tol, DEFAULT_MAX_ERROR_STEP, errors)
    return q, int(it), float(err), errors[:it]


SOLVERS = {"ccd": _ccd, "jt": _jt}


def _ee_error(dh: np.ndarray, ee: np.ndarray, q: np.ndarray, target: np.ndarray) -> float:
    return float(np.linalg.norm(ref_points(dh, ee, q)[-1] - target))


START_ERROR = float(np.linalg.norm(joint_positions(PAPER_ARM, PAPER_Q_START)[-1] - PAPER_TARGET))


# --- the paper target ------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["ccd", "jt"])
def test_error_drops_on_paper_target(name: str) -> None:
    q, it, err, errors = SOLVERS[name](BENCH_ARM, PAPER_Q_START, PAPER_TARGET, 5, 0.0)
    assert it == 5
    assert errors[0] < START_ERROR and err < errors[0]
    assert np.all(np.diff(errors) <= 1e-12), errors
    assert err == pytest.approx(_ee_error(PAPER_DH, PAPER_EE, q, PAPER_TARGET), abs=1e-12)


def test_ccd_reaches_paper_target() -> None:
    # Measured: 8 sweeps to 1e-4 m (7.8e-5 m), 11 to 1e-5 m, 20 to 1e-8 m.
    _, it, err, _ = _ccd(BENCH_ARM, PAPER_Q_START, PAPER_TARGET, 200, 1e-4)
    assert err <= 1e-4 and it <= 20, (it, err)
    _, it5, err5, _ = _ccd(BENCH_ARM, PAPER_Q_START, PAPER_TARGET, 200, 1e-5)
    assert err5 <= 1e-5 and it5 <= 30, (it5, err5)


def test_jt_reaches_paper_target() -> None:
    # Measured with the 0.5 m error clamp: 21 iterations to 1e-4 m, 24 to 1e-5 m.
    _, it, err, errors = _jt(BENCH_ARM, PAPER_Q_START, PAPER_TARGET, 2000, 1e-5)
    assert err <= 1e-5 and it <= 200, (it, err)
    assert np.all(np.diff(errors) < 0.0)


# --- random reachable targets of the paper arm -----------------------------------------------------


@pytest.mark.slow
def test_ccd_random_reachable_targets() -> None:
    targets = random_reachable_targets(200, seed=0)
    reached = 0
    for target in targets:
        q, _, err, errors = _ccd(BENCH_ARM, PAPER_Q_START, target, 200, 1e-4)
        reached += err <= 1e-4
        assert BENCH_LIMITS[6, 0] <= q[6] <= BENCH_LIMITS[6, 1]
        assert np.all(np.diff(errors) <= 1e-12)
    # Measured: 199/200 (99.5 %) with this seed; 99.0-100 % over seeds 0-3, 7, 42, 2020; 99.7 % over
    # 1000 targets (median 5 sweeps, p95 11). The failures are slow, not stuck (all done by 460 sweeps).
    assert reached >= 198, f"{reached}/200 within 200 sweeps"


@pytest.mark.slow
def test_jt_random_reachable_targets() -> None:
    targets = random_reachable_targets(50, seed=1)
    start = joint_positions(PAPER_ARM, PAPER_Q_START)[-1]
    reached = 0
    for target in targets:
        _, _, err, errors = _jt(BENCH_ARM, PAPER_Q_START, target, 200, 1e-3)
        assert err < float(np.linalg.norm(start - target))
        assert np.all(np.diff(errors) < 0.0)  # backtracking: every accepted step lowers the error
        reached += err <= 1e-3
    # Measured: 46/50 (92 %) within 200 iterations with this seed, 88-100 % over seeds 0-3, 7, 42, 2020;
    # with 2000 iterations 100 %.
    assert reached >= 40, f"{reached}/50 within 200 iterations"


# --- random arms with random limits ----------------------------------------------------------------


@pytest.mark.parametrize("name", ["ccd", "jt"])
@settings(max_examples=150, deadline=None)
@given(problem=limited_problems())
def test_random_arms_limits_finite_and_error_is_fk(name: str, problem: tuple[Chain, np.ndarray, ...]) -> None:
    chain, q0, lo, hi, target = problem
    dh, ee = chain.dh, chain.ee
    start_err = _ee_error(dh, ee, q0, target)
    arm = limited_arm(dh, ee, lo, hi)
    q, it, err, errors = SOLVERS[name](arm, q0, target, 30, 1e-6)
    assert np.all(np.isfinite(q)) and np.isfinite(err) and np.all(np.isfinite(errors))
    assert np.all(q >= lo) and np.all(q <= hi)
    assert err == pytest.approx(_ee_error(dh, ee, q, target), abs=1e-12)
    if it > 0:
        assert errors[-1] == err
    # Neither solver lets the error grow (CCD: each one-joint turn is optimal; JT: backtracking).
    assert err <= start_err + 1e-12
    assert np.all(np.diff(np.r_[start_err, errors]) <= 1e-12)


@pytest.mark.parametrize("name", ["ccd", "jt"])
@settings(max_examples=100, deadline=None)
@given(posed=posed_chains())
def test_target_at_end_effector_needs_no_iteration(name: str, posed: tuple[Chain, np.ndarray]) -> None:
    chain, q0 = posed
    target = joint_positions(chain.arrays, q0)[-1].copy()
    for tol in (0.0, 1e-9):
        q, it, err, _ = SOLVERS[name](chain.arrays, q0, target, 10, tol)
        assert it == 0 and err == 0.0
        np.testing.assert_array_equal(q, q0)


# --- details ---------------------------------------------------------------------------------------


def test_constrained_angle_wraps_round_a_limit() -> None:
    # Joint limited to [-pi, pi] at 3.0 rad asked to turn +0.5 rad: going to -pi + 0.358 is the same
    # physical angle, so it turns the other way round instead of sticking at pi.
    assert _constrained_angle(3.0, 0.5, -np.pi, np.pi) == pytest.approx(3.5 - 2 * np.pi)
    assert _constrained_angle(0.2, 0.5, -1.0, 0.4) == 0.4  # plain clamp
    assert _constrained_angle(0.2, 0.5, -np.inf, np.inf) == 0.7


@settings(max_examples=300, deadline=None)
@given(
    st.floats(-np.pi, np.pi), st.floats(-np.pi, np.pi), st.floats(1e-6, 2 * np.pi), st.floats(1e-6, 2 * np.pi)
)
def test_constrained_angle_never_worse_than_staying(
    q: float, delta: float, below: float, above: float
) -> None:
    lo, hi = q - below, q + above
    best = _constrained_angle(q, delta, lo, hi)
    assert lo <= best <= hi
    # One-joint error is -cos(theta - q - delta); staying put scores cos(delta).
    assert np.cos(best - q - delta) >= np.cos(delta) - 1e-12


def test_degenerate_chain_stays_put() -> None:
    # Every origin at the base and the end-effector on the first axis: nothing can move it.
    dh = np.zeros((3, 4))
    ee = np.array([0.0, 0.0, 0.2, 0.0])
    q0 = np.array([0.3, -0.2, 0.1])
    target = np.array([1.0, 2.0, 3.0])
    lo, hi = np.full(3, -1.0), np.full(3, 1.0)
    arm = limited_arm(dh, ee, lo, hi)
    q, it, err, _ = _ccd(arm, q0, target, 5, 1e-6)
    np.testing.assert_array_equal(q, q0)
    assert it == 5 and err == pytest.approx(_ee_error(dh, ee, q0, target), abs=1e-12)
    q, it, err, _ = _jt(arm, q0, target, 5, 1e-6)
    np.testing.assert_array_equal(q, q0)
    assert it == 0  # J^T e = 0: stationary, stops at once
    assert err == pytest.approx(_ee_error(dh, ee, q0, target), abs=1e-12)


def test_jt_stops_early_at_a_stationary_point() -> None:
    # A target out of reach: JT converges to the closest approach, where no step lowers the error, and
    # stops there. Measured: 216 iterations, 3.02635 m, the same closest approach CCD settles on.
    target = np.array([5.0, 0.0, 0.0])
    q, it, err, errors = _jt(BENCH_ARM, PAPER_Q_START, target, 100000, 1e-6)
    assert it < 2000
    assert np.all(np.diff(errors) < 0.0)
    assert err == pytest.approx(_ee_error(PAPER_DH, PAPER_EE, q, target), abs=1e-12)
    _, _, err_ccd, _ = _ccd(BENCH_ARM, PAPER_Q_START, target, 1000, 1e-6)
    assert err == pytest.approx(err_ccd, abs=1e-6)
