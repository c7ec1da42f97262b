"""The converging FABRIK-family solver: paper target, random reachable targets, limits, fixed points."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from spacearm_cli.core.ik.fabrik import (
    EE_WEIGHT,
    approach_sweep_into,
    fabrik_solve_into,
    fabrik_solve_tuned_into,
    new_work,
)
from spacearm_cli.core.ik.fabrik_paper import fabrik_paper_solve
from spacearm_cli.core.kinematics import joint_positions
from spacearm_cli.core.records import ArmArrays
from spacearm_cli.core.types import Chain
from tests.reference import (
    BENCH_ARM,
    PAPER_DH,
    PAPER_EE,
    PAPER_Q_START,
    PAPER_TARGET,
    arm_of,
    limited_arm,
    limited_problems,
    posed_chains,
    random_reachable_targets,
)

TOL = 1e-4
BUDGET = 200


def _ee(arm: ArmArrays, q: np.ndarray) -> np.ndarray:
    return joint_positions(arm, np.ascontiguousarray(q, dtype=np.float64))[-1]


def _solve(
    arm: ArmArrays, q0: np.ndarray, target: np.ndarray, max_iters: int = BUDGET, tol: float = TOL
) -> tuple[np.ndarray, np.ndarray, int, float]:
    q = np.array(q0, dtype=np.float64)
    errors = np.full(max(max_iters, 1), np.nan)
    it, err = fabrik_solve_into(arm, q, np.asarray(target, dtype=np.float64), max_iters, tol, errors)
    return q, errors, it, err


# --- the paper's target ---------------------------------------------------------------------------


def test_paper_target_from_paper_start_converges() -> None:
    q, errors, it, err = _solve(BENCH_ARM, PAPER_Q_START, PAPER_TARGET)
    # Measured: 3 iterations, 1.6e-5 m (the paper's FABRIK stalls 4.5 cm away).
    assert err <= TOL, f"error {err} after {it} iterations"
    assert 1 <= it <= 10
    assert errors[it - 1] == err <= TOL
    assert np.all(errors[: it - 1] > TOL)
    assert np.all(np.isnan(errors[it:]))
    assert float(np.linalg.norm(_ee(BENCH_ARM, q) - PAPER_TARGET)) == pytest.approx(err, abs=1e-15)


def test_end_effector_term_is_what_converges() -> None:
    """The docstring's claim: the least-squares operation alone (no final approach) converges on the paper
    target with the end-effector term, and stalls without it, like the paper's."""
    results = {}
    for weight in (0.0, EE_WEIGHT):
        q = PAPER_Q_START.copy()
        errors = np.empty(1000)
        results[weight] = fabrik_solve_tuned_into(BENCH_ARM, q, PAPER_TARGET, 1000, TOL, errors, weight, 0)
    # Measured: weight 10 reaches 1e-4 m in 23 operations; weight 0 stalls at 0.369 m.
    it, err = results[EE_WEIGHT]
    assert err <= TOL and it <= 50, results
    assert results[0.0][1] > 0.1, results
    _, ops, paper_err = fabrik_paper_solve(BENCH_ARM, PAPER_Q_START, PAPER_TARGET, 1000, TOL, np.empty(1000))
    assert ops == 1000 and paper_err > 0.02


# --- random reachable targets of the paper arm -------------------------------------------------------


@pytest.mark.slow
def test_random_reachable_targets_converge() -> None:
    targets = random_reachable_targets(200, seed=2020)
    iterations = np.empty(200, dtype=np.int64)
    errors = np.empty(200)
    for k, target in enumerate(targets):
        _, _, iterations[k], errors[k] = _solve(BENCH_ARM, PAPER_Q_START, target)
    ok = errors <= TOL
    # Measured on these 200: all converge, median 2 iterations (99.8 % of 1000 targets with seed 0).
    assert ok.mean() >= 0.99, f"{ok.sum()}/200 converged; misses at {np.flatnonzero(~ok)}"
    assert np.median(iterations) <= 5


def test_iterations_are_resumable_and_limits_hold_on_every_iteration() -> None:
    """One call of k iterations = k calls of one iteration (the state is q), and every iterate of a
    tightly limited paper arm stays within its limits."""
    lo = PAPER_Q_START - np.array([0.3, 0.5, 0.2, 1.0, 0.4, 0.6, 0.1])
    hi = PAPER_Q_START + np.array([0.4, 0.2, 0.6, 0.3, 0.5, 0.1, 0.7])
    arm = limited_arm(PAPER_DH, PAPER_EE, lo, hi)
    target = random_reachable_targets(1, seed=7)[0]
    q_step = PAPER_Q_START.copy()
    errors_step = []
    for _ in range(30):
        one = np.empty(1)
        it, err = fabrik_solve_into(arm, q_step, target, 1, 0.0, one)
        assert it == 1
        assert np.all(q_step >= lo) and np.all(q_step <= hi)
        errors_step.append(err)
    q_all, errors_all, it_all, _ = _solve(arm, PAPER_Q_START, target, 30, 0.0)
    assert it_all == 30
    np.testing.assert_array_equal(q_all, q_step)
    np.testing.assert_array_equal(errors_all, errors_step)


def test_approach_sweep_never_increases_the_error() -> None:
    n = 7
    rng = np.random.default_rng(3)
    for target, q in zip(
        random_reachable_targets(50, seed=5), rng.uniform(-np.pi, np.pi, (50, n)), strict=True
    ):
        lo, hi = q - rng.uniform(0.0, 1.0, n), q + rng.uniform(0.0, 1.0, n)
        arm = limited_arm(PAPER_DH, PAPER_EE, lo, hi)
        work = new_work(arm)
        pts = work.pts
        pts[:] = joint_positions(arm, q)
        before = float(np.linalg.norm(pts[-1] - target))
        approach_sweep_into(arm, q, target, 1e-24, work)
        after = float(np.linalg.norm(_ee(arm, q) - target))
        assert after <= before + 1e-12
        assert np.all(q >= lo) and np.all(q <= hi)
        np.testing.assert_allclose(pts[-1], _ee(arm, q), atol=1e-12)


# --- random arms ----------------------------------------------------------------------------------


VANISHING_LINK = "a joint's fit of a link shorter than ~1e-150 m underflows to 0 and is divided by"


@settings(max_examples=300, deadline=None)
@given(limited_problems(), st.integers(0, 40))
def test_random_arms_limits_finite_and_reported_error(
    problem: tuple[Chain, np.ndarray, np.ndarray, np.ndarray, np.ndarray], max_iters: int
) -> None:
    chain, q0, lo, hi, target = problem
    lengths = chain.link_lengths
    assume(np.all((lengths == 0.0) | (lengths > 1e-100)))  # VANISHING_LINK: its own (xfail) test below
    arm = limited_arm(chain.dh, chain.ee, lo, hi)
    q, errors, it, err = _solve(arm, q0, target, max_iters, 1e-6)
    assert 0 <= it <= max_iters
    assert np.all(np.isfinite(q)) and np.isfinite(err)
    assert np.all(q >= lo) and np.all(q <= hi)
    assert np.all(np.isfinite(errors[:it]))
    assert err == pytest.approx(float(np.linalg.norm(_ee(arm, q) - target)), abs=1e-12)
    if it > 0:
        assert errors[it - 1] == err
    assert it == max_iters or err <= 1e-6


@pytest.mark.xfail(strict=True, raises=ZeroDivisionError, reason=VANISHING_LINK)
def test_a_vanishing_link_is_not_a_division_by_zero() -> None:
    """One joint whose only link is 1.4e-150 m long (found by hypothesis): the error stays ~1 m."""
    arm = arm_of(np.zeros((1, 4)), np.array([0.0, np.pi / 2, 1.42e-150, 0.0]))
    q, _, it, err = _solve(arm, np.zeros(1), np.array([0.0, 4.1e-23, 1.0]), 1, 1e-6)
    assert np.all(np.isfinite(q)) and it == 1 and err == pytest.approx(1.0)


@settings(max_examples=200, deadline=None)
@given(posed_chains(min_joints=1, max_joints=8))
def test_target_at_end_effector_takes_no_iteration(posed: tuple[Chain, np.ndarray]) -> None:
    chain, q0 = posed
    q, errors, it, err = _solve(chain.arrays, q0, _ee(chain.arrays, q0), 50, 0.0)
    assert it == 0
    assert err == 0.0
    np.testing.assert_array_equal(q, q0)
    assert np.all(np.isnan(errors))
