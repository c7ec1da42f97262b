"""Full-pose targets: the orientation error against scipy, the 6-D solvers on random reachable poses
(checked by the verifier's own numpy FK), every planner ending within both tolerances by the verifier,
the verifier rejecting a wrong orientation, bench-ik --pose, and the bad input of `goal.orientation`."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from typer.testing import CliRunner

import spacearm_cli as sa
from spacearm_cli.cli import app
from spacearm_cli.core.errors import InvalidInputError
from spacearm_cli.core.ik.pose import rotation_vector
from spacearm_cli.core.ik.solve import POSE_SOLVERS, solve_ik
from spacearm_cli.core.planning.registry import PLANNERS
from spacearm_cli.core.verify import verify_path
from spacearm_cli.core.verify.geometry import frames_np
from spacearm_cli.core.verify.path import frame_angle_np

ROOT = Path(__file__).resolve().parent.parent
CASE2 = ROOT / "scenarios" / "xie2020_case2.yaml"
BERTHING = ROOT / "scenarios" / "ssrms_berthing.yaml"
runner = CliRunner()


def _pose_case2(tmp_path: Path, goal: str) -> Path:
    """Case 2 with `goal` (a YAML mapping's lines) in place of its goal block."""
    text = CASE2.read_text()
    start = text.index("goal:")
    end = text.index("obstacles:")
    path = tmp_path / "pose.yaml"
    path.write_text(text[:start] + goal + text[end:])
    return path


# An orientation the paper arm reaches at the paper's target: that of a DLS solution from the start.
CASE2_POSE = (
    "goal:\n  position: [-0.26, 0.28, 0.72]\n  tolerance: 0.02\n"
    "  orientation: {rpy: [-15, -66, -93]}\n  angular_tolerance: 1.0\n"
)


def test_the_rotation_vector_is_scipys() -> None:
    """ω with exp([ω]×) R_from = R_to, for random rotations and for angles within 1e-9 of 0 and of π."""
    rng = np.random.default_rng(0)
    cases = [Rotation.random(random_state=k).as_matrix() for k in range(200)]
    axes = rng.normal(size=(40, 3))
    for angle in (1e-9, 1e-4, np.pi - 1e-9, np.pi - 1e-4, np.pi):
        cases += [Rotation.from_rotvec(angle * a / np.linalg.norm(a)).as_matrix() for a in axes]
    out = np.empty(3)
    for k, turn in enumerate(cases):
        R_from = Rotation.random(random_state=1000 + k).as_matrix()
        angle = rotation_vector(R_from, turn @ R_from, out)
        expected = Rotation.from_matrix(turn).as_rotvec()
        assert angle == pytest.approx(np.linalg.norm(expected), abs=1e-9)
        if np.linalg.norm(expected) < np.pi - 1e-6:  # at π, ω and −ω are the same turn
            np.testing.assert_allclose(out, expected, atol=1e-9)
        else:
            np.testing.assert_allclose(Rotation.from_rotvec(out).as_matrix(), turn, atol=1e-8)
        assert frame_angle_np(R_from, turn @ R_from) == pytest.approx(angle, abs=1e-7)


@pytest.mark.parametrize("solver", POSE_SOLVERS)
def test_pose_solvers_reach_random_reachable_poses(solver: str) -> None:
    """On the paper arm, every converged 6-D solve is within both tolerances by the verifier's own FK,
    and most of 60 random reachable poses converge from the paper's start."""
    problem = sa.load_scenario(CASE2).to_problem()
    chain = problem.chain
    rng = np.random.default_rng(1)
    converged = 0
    for _ in range(60):
        q = rng.uniform(-np.pi, np.pi, chain.n_joints)
        F = frames_np(chain, q[None])[0, -1]
        result = solve_ik(chain, problem.q_start, F[:3, 3], solver, 3000, 1e-4, F[:3, :3], np.radians(0.1))
        G = frames_np(chain, result.q[None])[0, -1]
        error, angle = np.linalg.norm(G[:3, 3] - F[:3, 3]), frame_angle_np(G[:3, :3], F[:3, :3])
        assert error == pytest.approx(result.error, abs=1e-9)
        assert angle == pytest.approx(result.angle_error, abs=1e-7)
        if result.converged:
            converged += 1
            assert error <= 1e-4 and angle <= np.radians(0.1)
    assert converged >= {"dls": 48, "ccd": 36, "jt": 24}[solver]


def test_fabrik_is_position_only() -> None:
    problem = sa.load_scenario(CASE2).to_problem()
    for solver in ("fabrik", "fabrik-paper"):
        with pytest.raises(InvalidInputError, match="position-only"):
            solve_ik(problem.chain, problem.q_start, problem.target, solver, rotation=np.eye(3))


@pytest.mark.parametrize("algorithm", list(PLANNERS))
@pytest.mark.parametrize("scenario", ["case2", "berthing"])
def test_every_planner_ends_within_both_tolerances(tmp_path: Path, algorithm: str, scenario: str) -> None:
    path = _pose_case2(tmp_path, CASE2_POSE) if scenario == "case2" else BERTHING
    loaded = sa.load_scenario(path)
    problem = loaded.to_problem()
    assert problem.oriented
    plan = sa.plan(loaded, algorithm=algorithm, seed=3)
    assert plan.document["success"], plan.result.status
    found = plan.path
    verification = verify_path(problem, found.q, found.points)
    assert verification.passed, verification.failures
    assert any("angular tolerance" in check for check in verification.checks)
    end = frames_np(problem.chain, found.q[-1:])[0, -1]
    assert np.linalg.norm(end[:3, 3] - problem.target) <= problem.tolerance
    assert frame_angle_np(end[:3, :3], problem.target_rotation) <= problem.angular_tolerance
    doc = plan.document
    assert doc["stats"]["final_angle_deg"] <= 1.0


def test_the_verifier_rejects_a_wrong_orientation(tmp_path: Path) -> None:
    """A path that reaches the position with the end-effector frame turned 5 degrees off fails."""
    loaded = sa.load_scenario(_pose_case2(tmp_path, CASE2_POSE))
    problem = loaded.to_problem()
    plan = sa.plan(loaded, algorithm="rrt-connect", seed=1)
    assert plan.document["success"]
    import dataclasses

    turned = Rotation.from_rotvec([0.0, 0.0, np.radians(5.0)]).as_matrix() @ problem.target_rotation
    wrong = dataclasses.replace(problem, target_rotation=turned)
    verification = verify_path(wrong, plan.path.q, plan.path.points)
    assert not verification.passed
    assert any("from the target orientation" in f for f in verification.failures)


def test_bench_ik_pose_reports_both_errors(tmp_path: Path) -> None:
    import json

    result = runner.invoke(
        app, ["bench-ik", "--pose", "--targets", "20", "--max-iters", "300", "--out", str(tmp_path)]
    )
    assert result.exit_code == 0, result.output
    assert "position-only" in result.stderr
    doc = json.loads((tmp_path / "bench_ik.json").read_text())
    assert doc["settings"]["pose"] and doc["settings"]["solvers"] == ["dls", "ccd", "jt"]
    for record in doc["records"]:
        assert record["converged"] == (record["final_error_m"] <= 1e-4 and record["final_angle_deg"] <= 0.1)


@pytest.mark.parametrize(
    ("goal", "field", "fragment"),
    [
        ("  orientation: {quaternion: [1, 0, 0, 0.1]}\n", "goal.orientation", "quaternion must have norm 1"),
        ("  orientation: {rpy: [0, 0, 0], quaternion: [1, 0, 0, 0]}\n", "goal.orientation", "exactly one"),
        ("  orientation: {}\n", "goal.orientation", "exactly one"),
        ("  orientation: {rpy: [0, 0, 0]}\n  angular_tolerance: 0\n", "goal.angular_tolerance", ""),
        ("  orientation: {rpy: [0, 0, 0]}\n  angular_tolerance: -1\n", "goal.angular_tolerance", ""),
        ("  orientation: {rpy: [0, 0, 0]}\n  angular_tolerance: 180\n", "goal.angular_tolerance", ""),
    ],
)
def test_bad_orientation_input_is_one_line_exit_2(
    tmp_path: Path, goal: str, field: str, fragment: str
) -> None:
    path = _pose_case2(tmp_path, "goal:\n  position: [-0.26, 0.28, 0.72]\n  tolerance: 0.02\n" + goal)
    result = runner.invoke(app, ["validate", str(path)])
    lines = [ln for ln in result.stderr.splitlines() if ln.strip() and not ln.startswith("compiled kernels")]
    assert result.exit_code == 2 and len(lines) == 1, result.output
    assert f"{field}: " in lines[0] and fragment in lines[0], lines[0]


def test_a_nearly_unit_quaternion_is_normalised(tmp_path: Path) -> None:
    q = Rotation.from_euler("xyz", [-15, -66, -93], degrees=True).as_quat()  # x, y, z, w
    w, x, y, z = q[3] * 1.0005, q[0] * 1.0005, q[1] * 1.0005, q[2] * 1.0005
    goal = f"goal:\n  position: [-0.26, 0.28, 0.72]\n  orientation: {{quaternion: [{w}, {x}, {y}, {z}]}}\n"
    problem = sa.load_scenario(_pose_case2(tmp_path, goal)).to_problem()
    expected = Rotation.from_euler("xyz", [-15, -66, -93], degrees=True).as_matrix()
    np.testing.assert_allclose(problem.target_rotation, expected, atol=1e-12)


def test_a_pose_on_a_free_floating_base_is_reached_in_the_inertial_frame(tmp_path: Path) -> None:
    """The paper's free-floating case with Case 2's pose: the last end-effector frame, placed by the
    integrated base pose, is within both tolerances (the verifier re-integrates the base itself)."""
    text = (ROOT / "scenarios" / "xie2020_free_floating.yaml").read_text()
    pose = "  orientation: {rpy: [-15, -66, -93]}\n  angular_tolerance: 1.0\n  tolerance: 0.02 "
    path = tmp_path / "ff.yaml"
    path.write_text(text.replace("  tolerance: 0.02 ", pose, 1))
    plan = sa.plan(path, seed=1)
    assert plan.document["success"] and plan.verification is not None and plan.verification.passed
    problem = plan.problem
    Q, B = plan.path.q, plan.path.base
    end = frames_np(problem.chain, Q[-1:])[0, -1]
    w, x, y, z = B[-1, :4]
    R_b = Rotation.from_quat([x, y, z, w]).as_matrix()
    assert np.linalg.norm(R_b @ end[:3, 3] + B[-1, 4:] - problem.target) <= problem.tolerance
    assert frame_angle_np(R_b @ end[:3, :3], problem.target_rotation) <= problem.angular_tolerance
    assert plan.document["stats"]["final_angle_deg"] <= 1.0
