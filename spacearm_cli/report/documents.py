"""The JSON documents spacearm writes (path.json, compare.json), built from results as plain dicts."""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Any

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.floating.pose import DRIFT_FLOOR, attitude_change, roll_pitch_yaw
from spacearm_cli.core.planning.options import PlannerOptions
from spacearm_cli.core.planning.registry import PLANNERS
from spacearm_cli.core.types import FoundPath, PlanResult, Problem, Status

if TYPE_CHECKING:  # types only: the verifier and the scenario's models load with the commands using them
    from spacearm_cli.core.verify import Verification
    from spacearm_cli.report.records import RunRecord
    from spacearm_cli.scenario import LoadedScenario


def finite_or_none(x: float | None) -> float | None:
    """JSON has no infinity: a clearance of +inf (no obstacles) is written as null."""
    return None if x is None or not np.isfinite(x) else float(x)


def _round(a: np.ndarray, decimals: int) -> list[Any]:
    return np.round(a, decimals).tolist()


def _reason(problem: Problem, result: PlanResult, verification: Verification | None) -> str | None:
    """Why a plan has no verified path (None when it has one)."""
    if result.status is Status.INVALID_GOAL:
        return (
            f"no collision-free IK solution of the target was found for {result.algorithm} to plan to "
            "(joint-space goal configurations)"
        )
    if not result.status.success:
        budget = "the time limit" if result.status is Status.TIME_LIMIT else "the iteration budget"
        return (
            f"{budget} ran out after {result.iterations} iterations with no node within "
            f"{problem.tolerance:g} m of the target (closest {result.best_distance:.4f} m)"
        )
    if verification is not None and not verification.passed:
        return "independent verification failed: " + "; ".join(verification.failures)
    return None


def planner_block(problem: Problem, options: PlannerOptions, seed: int, result: PlanResult) -> dict[str, Any]:
    """path.json's `planner`: the planner, its seed, the options every planner takes, its own settings
    (`PlannerOptions.settings`), its goal configurations, the edge check and the base. `step` and
    `goal_bias` are null for a planner without them."""
    floating = problem.mass is not None
    drift = (
        "; obstacles seen from the base at the edge start, grown by a proven bound on their drift along "
        f"the edge (+ {DRIFT_FLOOR:g} m); the spacecraft's body checked against them"
    )
    goals = result.goal_configurations
    return {
        "algorithm": result.algorithm,
        "step": None,
        "goal_bias": None,
        "seed": seed,
        "max_iterations": options.max_iterations,
        "time_limit_s": options.time_limit,
        "joint_step_rad": None,
        "shortcut": options.shortcut,
        **options.settings(problem),
        "goal_configurations_deg": None if goals is None else np.degrees(goals).tolist(),
        "edge_check": {
            "method": "certified: conservative advancement on exact capsule-sphere distances"
            + (drift if floating else ""),
            "clearance_margin_m": options.clearance_margin,
        },
        "base": "free-floating" if floating else "fixed",
        "base_rk4_steps_per_edge": problem.rk4_steps if floating else None,
        "max_attitude_change_deg": None
        if problem.max_attitude_change is None
        else float(np.degrees(problem.max_attitude_change)),
    }


def planner_stats(result: PlanResult) -> dict[str, Any]:
    """path.json's `stats` keys the planners own (`PlannerSpec.details`): those of the planner that ran as
    its `details` gives them, the other planners' null."""
    keys = {key: None for spec in PLANNERS.values() for key in spec.details.SCHEMA}
    return keys | result.details.to_json()


def final_angle_deg(problem: Problem, Q: FloatArray, B: FloatArray) -> float:
    """The angle [deg] between the last node's end-effector frame, placed by its base pose, and the
    target frame of a full-pose target."""
    from spacearm_cli.core.floating.pose import quat_matrix_into
    from spacearm_cli.core.ik.pose import rotation_vector
    from spacearm_cli.core.kinematics import fk_frames

    assert problem.target_rotation is not None
    R_b = np.empty((3, 3))
    quat_matrix_into(np.ascontiguousarray(B[-1]), R_b)
    R = R_b @ fk_frames(problem.chain.arrays, np.ascontiguousarray(Q[-1]))[-1, :3, :3]
    return float(np.degrees(rotation_vector(np.ascontiguousarray(R), problem.target_rotation, np.empty(3))))


def path_document(
    loaded: LoadedScenario,
    problem: Problem,
    options: PlannerOptions,
    seed: int,
    result: PlanResult,
    path: FoundPath,
    verification: Verification | None,
    compile_s: float,
) -> dict[str, Any]:
    """The `path.json` document (its keys in docs/planners.md). Deterministic for a scenario and seed
    except `timing`; `compile_s` is the kernels' load and compile time the plan waited for [s].

    Path nodes keep full float precision (FK of `joints_deg` reproduces `joint_positions`); the tree
    is rounded to 1 µm, being there for plotting.
    """
    floating = problem.mass is not None
    Q, B, P = path.q, path.base, path.points
    success = result.status.success and verification is not None and verification.passed
    return {
        "schema_version": 1,
        "scenario": {"name": loaded.scenario.name, "sha256": loaded.sha256},
        "planner": planner_block(problem, options, seed, result),
        "success": success,
        "status": result.status.value,
        "reason": _reason(problem, result, verification),
        "stats": {
            "iterations": result.iterations,
            "tree_nodes": int(result.tree_ee.shape[0]),
            "path_nodes": path.nodes,
            "ee_path_length_m": path.ee_length_m,
            "joint_path_length_rad": path.joint_length_rad,
            "min_clearance_m": finite_or_none(verification.min_clearance)
            if verification is not None
            else None,
            "min_self_clearance_m": None if verification is None else verification.min_self_clearance,
            "closest_link_pair": None
            if verification is None or verification.closest_pair is None
            else [k + 1 for k in verification.closest_pair],
            "min_body_clearance_m": None if verification is None else verification.min_body_clearance,
            "closest_body_obstacle": _body_obstacle(problem, verification),
            "final_distance_m": float(np.linalg.norm(P[-1, -1] - problem.target)) if len(P) else None,
            "final_angle_deg": final_angle_deg(problem, Q, B) if len(P) and problem.oriented else None,
            "best_distance_m": result.best_distance,
            "rejected": result.rejected,
            "edge_check_steps": result.edge_check_steps,
            "goal_connection_attempts": result.goal_connection_attempts,
            "first_solution_iteration": result.first_solution_iteration,
            "time_limit_fired": result.time_limit_fired,
            **planner_stats(result),
            "shortcut": None
            if result.shortcut is None
            else {k: v for k, v in dataclasses.asdict(result.shortcut).items() if k != "shortcut_s"},
            "base": _base_stats(B, verification) if floating and len(B) else None,
        },
        "verification": None
        if verification is None
        else {
            "passed": verification.passed,
            "checks": list(verification.checks),
            "failures": verification.failures,
            "base_integration_error": verification.base_integration_error,
        },
        "timing": {
            "planning_s": result.planning_s,
            "compile_s": compile_s,
            **({} if result.shortcut is None else {"shortcut_s": result.shortcut.shortcut_s}),
        },
        "path": [
            {
                "joints_deg": np.degrees(Q[k]).tolist(),
                "joint_positions": P[k].tolist(),
                "end_effector": P[k, -1].tolist(),
                **({"base": _base_entry(B[k])} if floating else {}),
            }
            for k in range(len(Q))
        ],
        "tree": {"end_effector": _round(result.tree_ee, 6), "parent": result.tree_parent.tolist()},
    }


def _base_entry(pose: np.ndarray) -> dict[str, Any]:
    """A path node's base pose as written: the quaternion, the position, and Z-Y-X angles in degrees."""
    return {
        "quat_wxyz": pose[:4].tolist(),
        "position_m": pose[4:].tolist(),
        "roll_pitch_yaw_deg": np.degrees(roll_pitch_yaw(pose[:4])[0]).tolist(),
    }


def _base_stats(B: np.ndarray, verification: Verification | None) -> dict[str, Any]:
    """The spacecraft's motion from the start to the path's end, its largest turn along the motion (the
    verifier's, at its integration nodes; else at the path's nodes) and its largest displacement at a
    node."""
    angles = [attitude_change(b[:4]) for b in B]
    largest = max(angles)
    if verification is not None and verification.max_attitude_change is not None:
        largest = max(largest, verification.max_attitude_change)
    return {
        "attitude_change_deg": float(np.degrees(angles[-1])),
        "displacement_m": float(np.linalg.norm(B[-1, 4:])),
        "max_attitude_change_deg": float(np.degrees(largest)),
        "max_displacement_m": float(np.max(np.linalg.norm(B[:, 4:], axis=1))),
    }


def _body_obstacle(problem: Problem, verification: Verification | None) -> dict[str, str] | None:
    """The labels of the body shape and the obstacle that come closest (None without them)."""
    if verification is None or verification.closest_body_obstacle is None:
        return None
    b, o = verification.closest_body_obstacle
    return {"body": problem.body.labels[b], "obstacle": problem.obstacles.labels[o]}


COMPARED = (
    ("iterations", "iterations", 1.0, "{:.0f}"),
    ("tree_nodes", "tree nodes", 1.0, "{:.0f}"),
    ("path_nodes", "path nodes", 1.0, "{:.0f}"),
    ("planning_s", "time [ms]", 1e3, "{:.2f}"),
    ("ee_path_length_m", "EE path [m]", 1.0, "{:.2f}"),
    ("ee_path_length_before_shortcut_m", "EE path before shortcut [m]", 1.0, "{:.2f}"),
    ("joint_path_length_rad", "joint path [rad]", 1.0, "{:.2f}"),
    ("joint_path_length_before_shortcut_rad", "joint path before shortcut [rad]", 1.0, "{:.2f}"),
    ("attitude_change_deg", "attitude [deg]", 1.0, "{:.3f}"),
)


def compare_summary(records: list[tuple[str, RunRecord]]) -> list[dict[str, Any]]:
    """Per setting (in the order run): success rate and, over successful runs, median and quartiles."""
    out = []
    for setting in dict.fromkeys(label for label, _ in records):
        runs = [r for label, r in records if label == setting]
        ok = [r for r in runs if r.success]
        row: dict[str, Any] = {
            "setting": setting,
            "algorithm": runs[0].algorithm,
            "shortcut": runs[0].shortcut,
            "goal_bias": runs[0].goal_bias,
            "goal_connect": runs[0].goal_connect,
            "base": runs[0].base,
            "reaction_null_space": runs[0].reaction_null_space,
            "runs": len(runs),
            "successes": len(ok),
            "success_rate": len(ok) / len(runs),
        }
        for key, *_ in COMPARED:
            values = np.array([getattr(r, key) for r in ok if getattr(r, key) is not None], dtype=np.float64)
            row[key] = None
            if len(values):
                q25, median, q75 = np.percentile(values, [25, 50, 75])
                row[key] = {"median": float(median), "q25": float(q25), "q75": float(q75)}
        out.append(row)
    return out


def compare_document(
    loaded: LoadedScenario, tolerance: float, seeds: list[int], records: list[tuple[str, RunRecord]]
) -> dict[str, Any]:
    """compare.json: the scenario, the seeds, the summary per setting and every run's record."""
    return {
        "schema_version": 1,
        "scenario": {"name": loaded.scenario.name, "sha256": loaded.sha256},
        "tolerance_m": tolerance,
        "seeds": seeds,
        "summary": compare_summary(records),
        "records": [{"setting": label, **r.to_json()} for label, r in records],
    }
