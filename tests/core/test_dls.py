"""Damped least squares: the paper's claim on the paper target, random targets, limits."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from spacearm_cli.core.ik.dls import (
    DEFAULT_DAMPING,
    DEFAULT_MAX_ERROR_STEP,
    NullSpaceWalk,
    dls_nearest_into,
    dls_solve_into,
)
from spacearm_cli.core.kinematics import joint_positions, joint_positions_batch, position_jacobian_into
from spacearm_cli.core.records import ArmArrays
from tests.reference import PAPER_ARM, PAPER_Q_START, PAPER_TARGET, configurations, limited_arm, paper_chain


def _solve(q0, target, arm=PAPER_ARM, iters=200, tol=1e-4):
    q = np.array(q0, dtype=np.float64)
    errors = np.empty(iters)
    it, err = dls_solve_into(arm, q, target, iters, tol, DEFAULT_DAMPING, DEFAULT_MAX_ERROR_STEP, errors)
    return q, it, err, errors[:it]


def test_paper_target_to_1e5_quickly() -> None:
    # docs/paper.md: damped least squares reaches 1e-5 m on the paper target in under 10 iterations (7 here),
    # and its tail is quadratic-like: the last error is far below the one two iterations before.
    q, it, err, errors = _solve(PAPER_Q_START, PAPER_TARGET, tol=1e-5)
    assert err <= 1e-5 and it < 10
    assert np.isclose(np.linalg.norm(joint_positions(PAPER_ARM, q)[-1] - PAPER_TARGET), err, atol=1e-15)
    assert errors[-1] < 0.1 * errors[-3]


def test_random_reachable_targets_reach_1e4() -> None:
    rng = np.random.default_rng(0)
    Q = rng.uniform(-np.pi, np.pi, size=(200, 7))
    targets = joint_positions_batch(PAPER_ARM, Q)[:, -1]
    ok = sum(_solve(PAPER_Q_START, t)[2] <= 1e-4 for t in targets)
    assert ok >= 198


@settings(max_examples=100, deadline=None)
@given(st.data())
def test_limits_hold_and_error_is_fk_consistent(data: st.DataObject) -> None:
    chain = paper_chain()
    q0 = data.draw(configurations(7))
    width = data.draw(st.floats(0.05, 2.0))
    lo, hi = q0 - width, q0 + width
    target = joint_positions(PAPER_ARM, data.draw(configurations(7)))[-1]
    arm = limited_arm(chain.dh, chain.ee, lo, hi)
    q, _, err, _ = _solve(q0, target, arm, iters=50)
    assert np.all(q >= lo) and np.all(q <= hi) and np.all(np.isfinite(q))
    assert np.isclose(np.linalg.norm(joint_positions(PAPER_ARM, q)[-1] - target), err, atol=1e-12)


def test_target_at_the_end_effector_needs_no_iteration() -> None:
    target = joint_positions(PAPER_ARM, PAPER_Q_START)[-1]
    q, it, err, _ = _solve(PAPER_Q_START, target)
    assert it == 0 and err == 0.0 and np.array_equal(q, PAPER_Q_START)


def _nearest(q0: np.ndarray, q_ref: np.ndarray, target: np.ndarray, arm=PAPER_ARM, iters=300):
    q = np.array(q0, dtype=np.float64)
    it, err = dls_nearest_into(arm, q, q_ref, target, iters, 1e-5, NullSpaceWalk(1e-3, 0.3, 0.2, 1e-6))
    return q, it, err


def _null_space_gradient(arm: ArmArrays, q: np.ndarray, q_ref: np.ndarray) -> float:
    """|(I − J⁺J)(q − q_ref)|: zero at a configuration locally nearest q_ref on the solution manifold."""
    z, p, J = np.empty((len(q), 3)), np.empty((len(q) + 1, 3)), np.empty((3, len(q)))
    position_jacobian_into(arm, q, z, p, J)
    g = q - q_ref
    return float(np.linalg.norm(g - np.linalg.pinv(J) @ (J @ g)))


def test_nearest_solution_on_the_paper_target() -> None:
    # From the plain DLS solution, the secondary task walks along the solutions towards the start: it
    # still reaches the target, ends closer to the start, and there the start's pull lies in J's row
    # space (nothing left to gain along the manifold).
    plain, _, _, _ = _solve(PAPER_Q_START, PAPER_TARGET, tol=1e-5)
    q, it, err = _nearest(plain, PAPER_Q_START, PAPER_TARGET)
    assert err <= 1e-5 and it < 300
    assert np.linalg.norm(q - PAPER_Q_START) < np.linalg.norm(plain - PAPER_Q_START) - 0.1
    assert _null_space_gradient(PAPER_ARM, q, PAPER_Q_START) < 1e-4


@settings(max_examples=40, deadline=None)
@given(configurations(7), configurations(7))
def test_nearest_solution_never_moves_away(q_goal: np.ndarray, q_ref: np.ndarray) -> None:
    # A configuration reaching its own FK target, pulled towards a random q_ref: it keeps the target
    # (within 1e-4 m) and never ends farther from q_ref than it started.
    target = joint_positions(PAPER_ARM, q_goal)[-1]
    q, _, err = _nearest(q_goal, q_ref, target)
    assert err <= 1e-4
    assert np.linalg.norm(q - q_ref) <= np.linalg.norm(q_goal - q_ref) + 1e-9
