"""One planning run as the command line does it: plan, re-verify, time the path, build path.json.

`run_plan` computes everything of a run (no I/O) and returns a `Plan`; `write_plan` writes its files. The
command line, the Python API (`spacearm_cli.plan`) and `compare`/`batch` (through `run_record`) all go
through here, so that a seed gives the same results wherever it runs.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from spacearm_cli.core.compile_clock import take_kernel_seconds
from spacearm_cli.core.errors import InvalidInputError, UnknownNameError
from spacearm_cli.core.floating.pose import attitude_change
from spacearm_cli.core.planning.options import PlannerOptions
from spacearm_cli.core.planning.plan import plan
from spacearm_cli.core.planning.registry import spec_of
from spacearm_cli.core.planning.tree import ProgressFn
from spacearm_cli.core.trajectory import Trajectory, trajectory
from spacearm_cli.core.types import FoundPath, PlanResult, Problem, Status
from spacearm_cli.core.verify import Verification, check_trajectory_np, verify_path
from spacearm_cli.report.documents import finite_or_none, path_document
from spacearm_cli.report.records import RunRecord
from spacearm_cli.scenario import LoadedScenario

TRAJECTORY_MODES = ("polyline", "spline", "none")


@dataclass(frozen=True, slots=True, eq=False)
class Plan:
    """Everything one planning run produced.

    Attributes:
        loaded: the scenario; problem: its core problem; options: the planner's options; seed: the seed.
        result: what the planner returned (status, tree, statistics).
        path: the path read out of the tree, with its positions and lengths (empty without a path).
        verification: the independent checks of the path (None when no path was found).
        trajectory: the timed trajectory (None without a path, or with mode "none").
        document: the path.json document.
    """

    loaded: LoadedScenario
    problem: Problem
    options: PlannerOptions
    seed: int
    result: PlanResult
    path: FoundPath
    verification: Verification | None
    trajectory: Trajectory | None
    document: dict[str, Any]

    @property
    def status(self) -> Status:
        """How the planner's run ended."""
        return self.result.status

    @property
    def success(self) -> bool:
        """A path was found, it passed the independent verification, and its trajectory its checks."""
        timed = self.document.get("trajectory")
        return bool(self.document["success"]) and (timed is None or bool(timed["checks"]["passed"]))

    @property
    def label(self) -> str:
        """The scenario and the planner's parameters, for figure titles."""
        return f"{self.loaded.scenario.name} ({self.options.title()})"


def solve(
    problem: Problem, options: PlannerOptions, seed: int, progress: ProgressFn | None = None
) -> PlanResult:
    """Run the planner of `options` with a generator seeded by `seed` (see `core.planning.plan`)."""
    return plan(problem, options, np.random.default_rng(seed), progress)


def verify(problem: Problem, result: PlanResult, path: FoundPath) -> Verification | None:
    """Independent re-verification of a found path (None when no path was found)."""
    if not result.status.success:
        return None
    poses = path.base if problem.mass is not None else None
    return verify_path(problem, path.q, path.points, poses, problem.rk4_steps)


def timed_trajectory(
    loaded: LoadedScenario, problem: Problem, options: PlannerOptions, path: FoundPath, mode: str
) -> tuple[Trajectory | None, dict[str, Any] | None]:
    """The path's time parameterisation in `mode` (polyline, spline or none) and its path.json summary,
    with the independent checks of `verify.check_trajectory_np`."""
    if mode == "none" or path.nodes == 0:
        return None, None
    settings = loaded.scenario.trajectory
    v_max, a_max = settings.limits(problem.chain.n_joints)
    Q = path.q
    used, note = mode, ""
    if mode == "spline" and problem.mass is not None:
        used = "polyline"
        note = "spline needs a fixed base (a free-floating base's motion depends on the path)"
    traj = trajectory(problem, Q, v_max, a_max, used, settings.sample_dt, options.clearance_margin)
    polyline = traj.mode == "polyline"
    limits = problem.chain.limits
    failures = check_trajectory_np(
        traj.t, traj.q, traj.qd, traj.qdd, traj.node_times, Q, v_max, a_max, polyline, limits
    )
    summary = {
        "requested_mode": mode,
        "mode": traj.mode,
        "note": note or traj.note or None,
        "duration_s": traj.duration,
        "samples": int(traj.t.shape[0]),
        "sample_dt_s": settings.sample_dt,
        "max_velocity_deg_s": np.degrees(v_max).tolist(),
        "max_acceleration_deg_s2": np.degrees(a_max).tolist(),
        "peak_velocity_ratio": float(np.max(np.abs(traj.qd) / v_max)),
        "peak_acceleration_ratio": float(np.max(np.abs(traj.qdd) / a_max)),
        "node_times_s": traj.node_times.tolist(),
        "checks": {"passed": not failures, "failures": failures},
        "file": "trajectory.csv",
    }
    return traj, summary


def run_plan(
    loaded: LoadedScenario,
    options: PlannerOptions,
    seed: int,
    trajectory_mode: str | None = None,
    progress: ProgressFn | None = None,
) -> Plan:
    """Plan `loaded` with `options` and `seed`, re-verify the path and time it (`trajectory_mode`
    overrides the scenario's trajectory.mode); nothing is written."""
    if trajectory_mode is not None and trajectory_mode not in TRAJECTORY_MODES:
        raise UnknownNameError(
            f"unknown trajectory mode {trajectory_mode!r}; choose from {', '.join(TRAJECTORY_MODES)}"
        )
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise InvalidInputError(f"the seed must be a non-negative integer, got {seed!r}")
    seed = int(seed)  # numpy's integers too, as a plain int (path.json is JSON)
    problem = loaded.to_problem()
    spec_of(options).validate(problem, options)
    result = solve(problem, options, seed, progress)
    path = result.found_path(problem)
    verification = verify(problem, result, path)
    doc = path_document(loaded, problem, options, seed, result, path, verification, take_kernel_seconds())
    traj = None
    if doc["success"]:
        mode = loaded.scenario.trajectory.mode if trajectory_mode is None else trajectory_mode
        traj, doc["trajectory"] = timed_trajectory(loaded, problem, options, path, mode)
    return Plan(loaded, problem, options, seed, result, path, verification, traj, doc)


# Every file `write_plan` may write: those of an earlier plan that this one does not write are removed.
PLAN_FILES = (
    "path.json",
    "trajectory.csv",
    "trajectory.png",
    "tree.png",
    "arm_path.png",
    "joint_angles.png",
    "joint_positions.png",
    "base_motion.png",
    "view.html",
    "motion.gif",
)


GIF_FRAMES = 40  # motion.gif: 40 frames at 10 per second, 4 s


def write_plan(run: Plan, out_dir: Path, figures: bool = True) -> list[Path]:
    """Write `out_dir/path.json`, `trajectory.csv` and (with `figures`) the figures; returns the files.
    They are written into a staging folder that then replaces the outputs of an earlier plan in one step
    (`report.files.replaced_folder`): a run killed at any moment leaves the earlier plan's complete
    files or this one's, never a mix or a partial file."""
    from spacearm_cli.report.files import replaced_folder

    with replaced_folder(out_dir, PLAN_FILES) as stage:
        names = [p.name for p in _write_plan_files(run, stage, figures)]
    return [out_dir / name for name in names]


def _write_plan_files(run: Plan, folder: Path, figures: bool) -> list[Path]:
    """Write every output of `run` into `folder` (`write_plan`)."""
    from spacearm_cli.report.files import write_json_atomic, write_trajectory_csv

    written = [folder / "path.json"]
    write_json_atomic(written[0], run.document)
    if run.trajectory is not None:
        written.append(folder / "trajectory.csv")
        write_trajectory_csv(written[-1], run.trajectory)
    if figures:
        from spacearm_cli.report.figures import motion_gif, plan_figures, trajectory_figure
        from spacearm_cli.report.files import write_text_atomic
        from spacearm_cli.report.motion import motion_of
        from spacearm_cli.report.view import view_html

        written += plan_figures(run.problem, run.result, run.path, folder, run.label)
        if run.trajectory is not None:
            limits = run.loaded.scenario.trajectory.limits(run.problem.chain.n_joints)
            written.append(folder / "trajectory.png")
            trajectory_figure(run.trajectory, limits, written[-1], run.label)
        written.append(folder / "view.html")
        write_text_atomic(
            written[-1], view_html(run.problem, run.path, run.result.tree_ee, run.trajectory, run.label)
        )
        if run.path.nodes >= 2:
            written.append(folder / "motion.gif")
            motion_gif(
                run.problem,
                motion_of(run.problem, run.path, run.trajectory, GIF_FRAMES),
                written[-1],
                run.label,
            )
    return written


def _plain(values: np.ndarray) -> bool:
    """Every value finite and within a scenario's bound on numbers (`schema.MAX_NUMBER`, metres and
    degrees): what a plan writes, and nothing whose arithmetic could overflow."""
    from spacearm_cli.scenario.schema import MAX_NUMBER

    return bool(np.isfinite(values).all()) and float(np.abs(values).max(initial=0.0)) <= MAX_NUMBER


def view_of_document(loaded: LoadedScenario, doc: dict[str, Any]) -> str:
    """view.html rebuilt from a path.json `doc` written by a plan of `loaded`: its nodes, base poses and
    tree as written, its trajectory timed again in the mode it was. A path.json of another arm, or of
    a scenario whose arm has since changed, is an `InvalidInputError`."""
    from spacearm_cli.core.floating.pose import IDENTITY_POSE, placed_joint_positions
    from spacearm_cli.report.view import view_html
    from spacearm_cli.scenario import planner_options

    problem = loaded.to_problem()
    nodes = doc.get("path") or []
    n = problem.chain.n_joints
    try:
        Q = np.radians(np.array([node["joints_deg"] for node in nodes], dtype=np.float64).reshape(-1, n))
        floating = problem.mass is not None
        B = np.array(
            [
                [*node["base"]["quat_wxyz"], *node["base"]["position_m"]] if floating else IDENTITY_POSE
                for node in nodes
            ],
            dtype=np.float64,
        ).reshape(-1, 7)
        written = np.array([node["joint_positions"] for node in nodes], dtype=np.float64).reshape(
            -1, n + 1, 3
        )
        tree = np.array(doc["tree"]["end_effector"], dtype=np.float64).reshape(-1, 3)
        planner = doc["planner"]
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidInputError(f"not a path.json of this scenario's arm ({n} joints): {exc}") from None
    for name, values in (
        ("path's joint angles", Q),
        ("path's base poses", B),
        ("path's joint positions", written),
    ):
        if not _plain(values):
            raise InvalidInputError(f"not a path.json a plan wrote: the {name} are not all finite numbers")
    if not _plain(tree):
        raise InvalidInputError(
            "not a path.json a plan wrote: the tree's end-effector positions are not all finite"
        )
    if not isinstance(planner, dict):
        raise InvalidInputError("not a path.json a plan wrote: its planner block is not a mapping")
    timed = doc.get("trajectory")
    mode = timed.get("requested_mode") if isinstance(timed, dict) else None
    if timed is not None and mode not in TRAJECTORY_MODES:
        raise InvalidInputError(
            f"not a path.json a plan wrote: trajectory.requested_mode is {mode!r}, not one of "
            f"{', '.join(TRAJECTORY_MODES)}"
        )
    P = placed_joint_positions(problem.chain.arrays, Q, B) if len(Q) else np.empty((0, n + 1, 3))
    if len(P) and float(np.max(np.abs(P - written))) > 1e-6:
        raise InvalidInputError(
            "the path's joint angles do not give its joint positions with this scenario's arm: the "
            "path.json belongs to another scenario, or the arm has changed since it was planned"
        )
    P = written  # as planned, to the last bit (the angles went through degrees and back)
    ee = float(np.sum(np.linalg.norm(np.diff(P[:, -1], axis=0), axis=1))) if len(P) else 0.0
    joints = float(np.sum(np.linalg.norm(np.diff(Q, axis=0), axis=1))) if len(Q) else 0.0
    path = FoundPath(Q, B, P, joints, ee)
    algorithm, goal_bias = planner.get("algorithm"), planner.get("goal_bias")
    if not isinstance(algorithm, str) or (goal_bias is not None and not isinstance(goal_bias, (int, float))):
        raise InvalidInputError(
            f"not a path.json a plan wrote: planner.algorithm {algorithm!r}, planner.goal_bias {goal_bias!r}"
        )
    options = planner_options(
        loaded.scenario, algorithm, **({} if goal_bias is None else {"goal_bias": goal_bias})
    )
    traj = None
    if mode is not None and path.nodes >= 2:
        traj, _ = timed_trajectory(loaded, problem, options, path, mode)
    return view_html(problem, path, tree, traj, f"{loaded.scenario.name} ({options.title()})")


def _record_head(problem: Problem, options: PlannerOptions, seed: int) -> dict[str, Any]:
    """A record's setting: the planner, its options that records show, the base and the seed."""
    return {
        "algorithm": options.planner,
        "shortcut": options.shortcut,
        "goal_bias": getattr(options, "goal_bias", None),
        "goal_connect": getattr(options, "goal_connect", None),
        "base": "fixed" if problem.mass is None else "free-floating",
        "reaction_null_space": getattr(options, "reaction_null_space", None),
        "seed": seed,
    }


def error_record(problem: Problem, options: PlannerOptions, seed: int, error: str) -> RunRecord:
    """The record of a run that raised (a bug): status "error", nothing measured, `error` the message."""
    return RunRecord(
        **_record_head(problem, options, seed),
        success=False,
        status="error",
        iterations=0,
        tree_nodes=0,
        path_nodes=None,
        planning_s=0.0,
        ee_path_length_m=None,
        min_clearance_m=None,
        best_distance_m=None,
        joint_path_length_rad=None,
        joint_path_length_before_shortcut_rad=None,
        ee_path_length_before_shortcut_m=None,
        attitude_change_deg=None,
        base_displacement_m=None,
        error=error,
    )


def run_record(problem: Problem, options: PlannerOptions, seed: int) -> RunRecord:
    """One plan reduced to a `RunRecord` (no trajectory; the verification decides success)."""
    result = solve(problem, options, seed)
    path = result.found_path(problem)
    verification = verify(problem, result, path)
    ok = verification is not None and verification.passed
    clearance = finite_or_none(verification.min_clearance) if verification is not None and ok else None
    motion = None
    if ok and problem.mass is not None:
        final = path.base[-1]
        motion = math.degrees(attitude_change(final[:4])), float(np.linalg.norm(final[4:]))
    cut = result.shortcut if ok else None
    return RunRecord(
        **_record_head(problem, options, seed),
        success=ok,
        status=result.status.value,
        iterations=result.iterations,
        tree_nodes=int(result.tree_ee.shape[0]),
        path_nodes=path.nodes if ok else None,
        planning_s=result.planning_s,
        ee_path_length_m=path.ee_length_m if ok else None,
        min_clearance_m=clearance,
        best_distance_m=result.best_distance,
        joint_path_length_rad=path.joint_length_rad if ok else None,
        joint_path_length_before_shortcut_rad=None if cut is None else cut.joint_length_before,
        ee_path_length_before_shortcut_m=None if cut is None else cut.ee_length_before,
        attitude_change_deg=None if motion is None else motion[0],
        base_displacement_m=None if motion is None else motion[1],
        min_body_clearance_m=verification.min_body_clearance if verification is not None and ok else None,
        compile_s=take_kernel_seconds(),
    )
