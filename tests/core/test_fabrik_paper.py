"""The paper's FABRIK (Section III.C, Eq. 19-30): Figure 8 numbers, non-convergence, robustness."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from spacearm_cli.core.ik.fabrik_paper import (
    fabrik_paper_operation,
    fabrik_paper_operation_into,
    fabrik_paper_solve,
    forward_stage_into,
    in_plane_signed_angle,
)
from spacearm_cli.core.kinematics import fk_frames, joint_positions
from spacearm_cli.core.records import ArmArrays
from tests.reference import DEG, PAPER_ARM, PAPER_Q_START, PAPER_TARGET, arm_of, limited_arm, limits_around

PAPER_Q0 = PAPER_Q_START

FIG8 = {
    1: np.array([-0.4227, 0.7125, 1.0273]),
    10: np.array([-0.3143, 0.3832, 0.8025]),
    100: np.array([-0.2773, 0.3069, 0.6910]),
}


def _ee(arm: ArmArrays, q: np.ndarray) -> np.ndarray:
    return joint_positions(arm, np.ascontiguousarray(q, dtype=np.float64))[-1]


def _paper_after(n_ops: int) -> tuple[np.ndarray, np.ndarray, int, float]:
    errors = np.full(n_ops, np.nan)
    q, ops, err = fabrik_paper_solve(PAPER_ARM, PAPER_Q0, PAPER_TARGET, n_ops, 0.0, errors)
    return q, errors, ops, err


def _reference_operation(arm: ArmArrays, q: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Slow oracle: the rule as stated, with the full FK recomputed after every joint (fk_frames)."""
    return _reference_operation_flagged(arm, q, target)[0]


def _reference_operation_flagged(
    arm: ArmArrays, q: np.ndarray, target: np.ndarray
) -> tuple[np.ndarray, bool]:
    """`_reference_operation`, and whether a decision was a near tie: on/off-axis within 2x of eps, or
    a turn of about ±pi."""
    n = arm.lengths.shape[0]
    lengths = arm.lengths
    p = joint_positions(arm, q)
    eps = 1e-6 * (np.linalg.norm(p[0]) + lengths.sum()) + 1e-300
    pf = np.empty_like(p)
    forward_stage_into(lengths, p, target, pf)
    q = q.astype(np.float64).copy()

    tie = False

    def perp(v: np.ndarray, z: np.ndarray) -> np.ndarray:
        nonlocal tie
        w = v - (v @ z) * z
        tie = tie or 0.5 * eps < np.linalg.norm(w) < 2.0 * eps
        return w

    for i in range(n):
        frames = fk_frames(arm, q)
        z, o, cur = frames[i, :3, 2], frames[i, :3, 3], frames[:, :3, 3]
        delta = 0.0
        for j in range(i + 1, n + 1):
            u = perp(cur[j] - o, z)
            if np.linalg.norm(u) > eps:
                v = perp(pf[j] - o, z)
                if np.linalg.norm(v) > eps:
                    delta = np.arctan2(np.cross(u, v) @ z, u @ v)
                    tie = tie or abs(abs(delta) - np.pi) < 1e-6  # +-pi: either sign is right
                break
        q[i] = min(max(q[i] + delta, arm.lo[i]), arm.hi[i])
    return q, tie


# --- the paper's arm: Figure 8 and non-convergence -------------------------------------------------


def test_start_pose_matches_paper() -> None:
    np.testing.assert_allclose(_ee(PAPER_ARM, PAPER_Q0), [-0.86, 1.81, 0.83], atol=1e-9)


def test_figure8_one_operation() -> None:
    q = fabrik_paper_operation(PAPER_ARM, PAPER_Q0, PAPER_TARGET)
    p = _ee(PAPER_ARM, q)
    # Measured: (-0.42270, 0.71251, 1.02730) m.
    assert np.max(np.abs(p - FIG8[1])) <= 1e-4, f"after 1 operation: {p}"


@pytest.mark.parametrize("n_ops", [10, 100])
def test_figure8_ten_and_hundred_operations(n_ops: int) -> None:
    q, _, _, err = _paper_after(n_ops)
    p = _ee(PAPER_ARM, q)
    gap = float(np.linalg.norm(p - FIG8[n_ops]))
    # Measured: 10 ops (-0.31595, 0.38919, 0.80913), 9.1 mm from the paper's point, error 0.1516 m;
    # 100 ops (-0.27816, 0.30796, 0.69315), 2.5 mm from the paper's point, error 0.0428 m.
    msg = f"after {n_ops} ops: p_E={p}, paper={FIG8[n_ops]}, gap={gap:.4f} m, error={err:.4f} m"
    assert gap <= 0.015, msg


def test_paper_fabrik_does_not_converge() -> None:
    _, errors, ops, err = _paper_after(1000)
    # Measured: error 0.04547 m after 1000 operations (0.04280 m after 100; the minimum, ~0.0428 m, is
    # near operation 100 and the error then creeps up to a fixed point), p_E = (-0.2745, 0.3033, 0.6837).
    assert ops == 1000
    assert err > 0.02, f"after 1000 ops error={err}"
    assert 0.035 < err < 0.055, f"after 1000 ops error={err}, expected about 4.5 cm"
    assert errors[99] > 0.02, f"after 100 ops error={errors[99]}"
    assert np.all(np.isfinite(errors))


def test_error_drops_and_solve_reports_fk_of_its_angles() -> None:
    start_err = float(np.linalg.norm(_ee(PAPER_ARM, PAPER_Q0) - PAPER_TARGET))
    q, errors, ops, err = _paper_after(1)
    assert ops == 1
    assert errors[0] < start_err
    fk_err = float(np.linalg.norm(_ee(PAPER_ARM, q) - PAPER_TARGET))
    assert err == pytest.approx(fk_err, abs=1e-12)
    assert errors[0] == err
    q20, errors20, _, err20 = _paper_after(20)
    assert err20 == pytest.approx(float(np.linalg.norm(_ee(PAPER_ARM, q20) - PAPER_TARGET)), abs=1e-12)
    assert errors20[-1] == err20
    assert errors20[0] == errors[0]


def test_solve_stops_at_tolerance() -> None:
    errors = np.full(50, np.nan)
    _, ops, err = fabrik_paper_solve(PAPER_ARM, PAPER_Q0, PAPER_TARGET, 50, 0.2, errors)
    assert 1 <= ops < 50
    assert err <= 0.2 < errors[ops - 2]
    assert np.all(np.isnan(errors[ops:]))
    # Already within tolerance: no operation at all.
    q0, ops0, _ = fabrik_paper_solve(PAPER_ARM, PAPER_Q0, PAPER_TARGET, 50, 10.0, errors)
    assert ops0 == 0
    np.testing.assert_array_equal(q0, PAPER_Q0)


def test_into_kernel_aliasing_and_outputs() -> None:
    n = 7
    lengths = PAPER_ARM.lengths
    pts, pf, frame = np.empty((n + 1, 3)), np.empty((n + 1, 3)), np.empty((5, 3))
    q_out = np.empty(n)
    fabrik_paper_operation_into(PAPER_ARM, PAPER_Q0, PAPER_TARGET, pts, pf, frame, q_out)
    # pts holds FK(q_out) (kept by rotating the points as the joints turn: equal to rounding); pf the
    # forward stage (Eq. 19): p'_E = target, links of length l_k.
    np.testing.assert_allclose(pts, joint_positions(PAPER_ARM, q_out), rtol=0, atol=1e-14)
    np.testing.assert_array_equal(pf[-1], PAPER_TARGET)
    np.testing.assert_allclose(np.linalg.norm(np.diff(pf, axis=0), axis=1), lengths, atol=1e-12)
    q_alias = PAPER_Q0.copy()
    fabrik_paper_operation_into(PAPER_ARM, q_alias, PAPER_TARGET, pts, pf, frame, q_alias)
    np.testing.assert_array_equal(q_alias, q_out)
    np.testing.assert_allclose(q_out, _reference_operation(PAPER_ARM, PAPER_Q0, PAPER_TARGET), atol=1e-10)


def test_in_plane_signed_angle() -> None:
    z = (0.0, 0.0, 1.0)
    assert in_plane_signed_angle(*z, 1.0, 0.0, 5.0, 0.0, 2.0, -3.0) == pytest.approx(np.pi / 2)
    assert in_plane_signed_angle(*z, 0.0, 2.0, 0.0, 1.0, 0.0, 0.0) == pytest.approx(-np.pi / 2)
    assert in_plane_signed_angle(*z, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0) == 0.0


# --- random chains ---------------------------------------------------------------------------------

_length = st.one_of(st.just(0.0), st.floats(0.0, 0.5))
_alpha = st.one_of(st.sampled_from([-np.pi, -np.pi / 2, 0.0, np.pi / 2, np.pi]), st.floats(-np.pi, np.pi))
_angle = st.floats(-np.pi, np.pi)
_row = st.tuples(_length, _alpha, _length, _angle)
# No link shorter than 1 mm unless exactly 0 (sub-millimetre offsets next to 0.5 m links are badly
# conditioned: rounding in the aim of a joint is amplified by lever ratios of up to ~1e6, twice over).
_physical_length = st.one_of(st.just(0.0), st.floats(1e-3, 0.5))
_physical_row = st.tuples(_physical_length, _alpha, _physical_length, _angle)


@st.composite
def _chains(
    draw: st.DrawFn, min_n: int = 2, max_n: int = 9, row: st.SearchStrategy = _row
) -> tuple[np.ndarray, np.ndarray]:
    n = draw(st.integers(min_n, max_n))
    dh = np.array([draw(row) for _ in range(n)], dtype=np.float64)
    ee = np.array(draw(row), dtype=np.float64)
    return dh, ee


@st.composite
def _problems(draw: st.DrawFn, row: st.SearchStrategy = _row) -> tuple[np.ndarray, ...]:
    dh, ee = draw(_chains(row=row))
    n = dh.shape[0]
    q = np.array([draw(_angle) for _ in range(n)])
    lo, hi = draw(limits_around(q))
    target = np.array([draw(st.floats(-3.0, 3.0)) for _ in range(3)])
    return dh, ee, q, lo, hi, target


@settings(max_examples=200, deadline=None)
@given(_problems())
def test_random_chains_limits_finite_and_rigid(problem: tuple[np.ndarray, ...]) -> None:
    dh, ee, q, lo, hi, target = problem
    arm = limited_arm(dh, ee, lo, hi)
    q1 = fabrik_paper_operation(arm, q, target)
    assert np.all(np.isfinite(q1))
    assert np.all(q1 >= lo) and np.all(q1 <= hi)
    p = joint_positions(arm, q1)
    assert np.all(np.isfinite(p))
    np.testing.assert_allclose(np.linalg.norm(np.diff(p, axis=0), axis=1), arm.lengths, atol=1e-9)
    errors = np.empty(5)
    q5, ops, err = fabrik_paper_solve(arm, q, target, 5, 0.0, errors)
    assert np.all(np.isfinite(q5)) and np.isfinite(err) and np.all(np.isfinite(errors[:ops]))
    assert np.all(q5 >= lo) and np.all(q5 <= hi)


# Found by hypothesis: a 1e-12 m link once made the forward stage collapse it (p'_k = p'_{k+1}), which
# a 6e-5 m lever upstream amplified to 3e-9 m at the end-effector (now ~1e-13 m).
_TINY_LINK_CHAIN = (
    np.array(
        [
            [0.0, -np.pi, 0.0, 0.0],
            [0.0, -np.pi / 2, 0.25, 1.0],
            [0.0, 1.0, 6.103515625e-05, 0.0],
            [0.0, 0.0, 1e-12, 0.0],
        ]
    ),
    np.array([0.0, -np.pi, 0.5, 0.0]),
)


def _fixed_point_drift(chain: tuple[np.ndarray, np.ndarray], qs: list[float]) -> float:
    """|p_E after one unlimited operation aimed at the current p_E - p_E| [m]."""
    dh, ee = chain
    n = dh.shape[0]
    arm = arm_of(dh, ee)
    q = np.array(qs[:n])
    p_e = _ee(arm, q)
    q1 = fabrik_paper_operation(arm, q, p_e)
    return float(np.linalg.norm(_ee(arm, q1) - p_e))


@settings(max_examples=200, deadline=None)
@given(_chains(row=_physical_row), st.lists(_angle, min_size=9, max_size=9))
@example(_TINY_LINK_CHAIN, [0.0] * 9)
def test_target_at_end_effector_is_a_fixed_point(
    chain: tuple[np.ndarray, np.ndarray], qs: list[float]
) -> None:
    # Measured worst over 2e4 hypothesis-targeted examples: 4.8e-11 m.
    assert _fixed_point_drift(chain, qs) <= 1e-9


@settings(max_examples=200, deadline=None)
@given(_chains(), st.lists(_angle, min_size=9, max_size=9))
def test_target_at_end_effector_barely_moves_any_chain(
    chain: tuple[np.ndarray, np.ndarray], qs: list[float]
) -> None:
    # Chains with links down to 1e-300 m: measured worst over ~5e4 examples 4.0e-9 m (1e-5 m offsets
    # beside 0.5 m links); the bound leaves a wide margin for such ill-conditioned chains.
    assert _fixed_point_drift(chain, qs) <= 1e-7


@settings(max_examples=60, deadline=None)
@given(_problems(row=_physical_row))
def test_matches_slow_reference(problem: tuple[np.ndarray, ...]) -> None:
    # Physical chains only: two correct implementations part ways on links of 1e-38 m (CI found one),
    # where every direction is rounding noise; the other properties above still cover such chains.
    dh, ee, q, lo, hi, target = problem
    arm = limited_arm(dh, ee, lo, hi)
    expected, tie = _reference_operation_flagged(arm, q, target)
    assume(not tie)  # on/off-axis decisions at the threshold may go either way under rounding
    np.testing.assert_allclose(fabrik_paper_operation(arm, q, target), expected, atol=1e-8)


# --- on-axis / spherical-wrist geometry ------------------------------------------------------------

# PUMA-like: p_2 = p_1 (a = d = 0), a spherical wrist p_4 = p_5 = p_6, a row with a = 0, alpha = 0
# (p_4 -> p_5 of the extra joint along z), and the end-effector on joint 7's axis (ee = TransZ only).
WRIST_DH = np.array(
    [
        [0.0, 0.0, 0.3, 0.0],
        [0.0, -90 * DEG, 0.0, 0.0],  # p_2 = p_1
        [0.4, 0.0, 0.0, 0.0],
        [0.05, -90 * DEG, 0.4, 0.0],
        [0.0, 0.0, 0.15, 0.0],  # p_5 lies on z_4
        [0.0, 90 * DEG, 0.0, 0.0],  # p_6 = p_5
        [0.0, -90 * DEG, 0.0, 0.0],  # p_7 = p_6
    ]
)
WRIST_EE = np.array([0.0, 0.0, 0.1, 0.0])  # p_E on z_7: joint 7 cannot move it and is left alone


def test_on_axis_chain_is_finite_and_improves() -> None:
    n = WRIST_DH.shape[0]
    lo, hi = np.full(n, -np.inf), np.full(n, np.inf)
    arm = limited_arm(WRIST_DH, WRIST_EE, lo, hi)
    q0 = np.array([0.1, -0.4, 0.6, 0.2, -0.3, 0.5, 0.7])
    target = _ee(arm, np.array([0.9, -1.0, 1.2, -0.5, 0.6, -0.4, -0.2]))  # reachable
    start_err = float(np.linalg.norm(_ee(arm, q0) - target))
    q1 = fabrik_paper_operation(arm, q0, target)
    assert np.all(np.isfinite(q1))
    err1 = float(np.linalg.norm(_ee(arm, q1) - target))
    assert err1 < start_err, f"start {start_err}, after 1 op {err1}"
    assert q1[6] == q0[6]  # nothing downstream of joint 7 is off its axis
    errors = np.empty(50)
    q50, _, err50 = fabrik_paper_solve(arm, q0, target, 50, 0.0, errors)
    assert np.all(np.isfinite(q50)) and np.all(np.isfinite(errors))
    assert err50 < start_err
    np.testing.assert_allclose(q1, _reference_operation(arm, q0, target), atol=1e-10)


def test_fully_degenerate_chain_stays_finite() -> None:
    # Every origin at the base and the end-effector on the first axis: nothing can be aimed.
    dh = np.zeros((3, 4))
    ee = np.array([0.0, 0.0, 0.2, 0.0])
    q0 = np.array([0.3, -0.2, 0.1])
    arm = limited_arm(dh, ee, np.full(3, -1.0), np.full(3, 1.0))
    q1 = fabrik_paper_operation(arm, q0, np.array([1.0, 2.0, 3.0]))
    np.testing.assert_array_equal(q1, q0)
