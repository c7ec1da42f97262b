"""One planning run as the CLI does it: plan, re-verify, write path.json and figures, summarise."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from spacearm_cli.core.floating.pose import attitude_change, placed_joint_positions
from spacearm_cli.core.planning.plan import plan
from spacearm_cli.core.trajectory import Trajectory, trajectory
from spacearm_cli.core.types import FloatArray, PlanResult, Problem, RRTOptions
from spacearm_cli.core.verify.path import Verification, verify_path
from spacearm_cli.core.verify.trajectory import check_trajectory_np
from spacearm_cli.report import (
    err_console,
    finite_or_none,
    path_document,
    write_json_atomic,
    write_trajectory_csv,
)
from spacearm_cli.scenario import LoadedScenario


def solve(problem: Problem, options: RRTOptions, seed: int, progress: Progress | None = None) -> PlanResult:
    """Run the RRT with a generator seeded by `seed`, updating a rich progress bar if given."""
    rng = np.random.default_rng(seed)
    if progress is None:
        return plan(problem, options, rng)
    task = progress.add_task("planning", total=options.max_iterations, nodes=1, best=float("nan"))

    def update(iterations: int, nodes: int, best: float) -> None:
        progress.update(task, completed=iterations, nodes=nodes, best=best)

    return plan(problem, options, rng, progress=update)


def path_points(problem: Problem, result: PlanResult) -> FloatArray:
    """Joint positions and end-effector of each path node in Σ_I (P, N+1, 3) [m], the base placed."""
    Q = result.tree_q[result.path]
    return placed_joint_positions(problem.chain.arrays, Q, result.tree_base[result.path])


def verify(problem: Problem, options: RRTOptions, result: PlanResult) -> Verification | None:
    """Independent re-verification of a found path (None when no path was found)."""
    if not result.status.success:
        return None
    Q = result.tree_q[result.path]
    poses = result.tree_base[result.path] if problem.mass is not None else None
    return verify_path(problem, Q, path_points(problem, result), poses, options.base_steps)


def base_motion(problem: Problem, result: PlanResult) -> tuple[float, float] | None:
    """Final base attitude change [deg] and displacement [m] along the found path (free-floating base)."""
    if problem.mass is None or not len(result.path):
        return None
    final = result.tree_base[result.path[-1]]
    return math.degrees(attitude_change(final[:4])), float(np.linalg.norm(final[4:]))


def timed_trajectory(
    loaded: LoadedScenario, problem: Problem, options: RRTOptions, result: PlanResult, mode: str
) -> tuple[Trajectory | None, dict[str, Any] | None]:
    """The found path's time parameterisation in `mode` (polyline, spline or none) and its path.json
    summary, with the independent checks of `verify.check_trajectory_np`."""
    if mode == "none" or not result.status.success:
        return None, None
    settings = loaded.scenario.trajectory
    n = problem.chain.n_joints
    v_max, a_max = settings.limits(n)
    Q = result.tree_q[result.path]
    used, note = mode, ""
    if mode == "spline" and problem.mass is not None:
        used = "polyline"
        note = "spline needs a fixed base (a free-floating base's motion depends on the path)"
    traj = trajectory(
        problem.chain, problem.obstacles, Q, v_max, a_max, used, settings.sample_dt, options.clearance_margin
    )
    failures = check_trajectory_np(
        traj.t,
        traj.q,
        traj.qd,
        traj.qdd,
        traj.node_times,
        Q,
        v_max,
        a_max,
        traj.mode == "polyline",
        problem.chain.limits,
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


def summary_table(doc: dict[str, Any], out_dir: Path) -> Table:
    st = doc["stats"]
    table = Table(
        title=f"{doc['scenario']['name']} — seed {doc['planner']['seed']}",
        show_header=False,
        title_justify="left",
    )
    table.add_column(style="bold")
    table.add_column()
    verdict = "[green]path found[/]" if doc["success"] else f"[red]no path[/]: {doc['reason']}"
    table.add_row("result", verdict)
    table.add_row(
        "planner", doc["planner"]["algorithm"] + (" + shortcutting" if doc["planner"]["shortcut"] else "")
    )
    table.add_row("iterations", f"{st['iterations']}")
    warm = st.get("warm_start")
    if warm is not None:
        length, its = warm["initial_joint_path_length_rad"], warm["rrt_connect_iterations"]
        table.add_row(
            "warm start",
            f"RRT-Connect, {its} iteration{'' if its == 1 else 's'}: "
            + ("no path (cold start)" if length is None else f"a {length:.3f} rad path"),
        )
    table.add_row("tree nodes", f"{st['tree_nodes']}")
    table.add_row("planning time", f"{doc['timing']['planning_s'] * 1e3:.1f} ms")
    if doc["success"]:
        table.add_row("path nodes", f"{st['path_nodes']}")
        table.add_row("end-effector path", f"{st['ee_path_length_m']:.3f} m (node to node)")
        table.add_row("joint-space path", f"{st['joint_path_length_rad']:.3f} rad")
        cut = st.get("shortcut")
        if cut is not None:
            table.add_row(
                "shortcutting",
                f"{cut['joint_length_before']:.3f} -> {cut['joint_length_after']:.3f} rad, "
                f"{cut['ee_length_before']:.3f} -> {cut['ee_length_after']:.3f} m, "
                f"{cut['nodes_before']} -> {cut['nodes_after']} nodes",
            )
        clearance = st["min_clearance_m"]
        table.add_row(
            "min clearance",
            "no obstacles" if clearance is None else f"{clearance:.4f} m along the continuous path",
        )
        table.add_row("final distance", f"{st['final_distance_m']:.4f} m from the target")
        base = st.get("base")
        if base is not None:
            rns = " (reaction null space)" if doc["planner"]["reaction_null_space"] else ""
            turned, moved = base["attitude_change_deg"], base["displacement_m"] * 1e3
            table.add_row("spacecraft motion", f"turned {turned:.3f}°, moved {moved:.1f} mm{rns}")
        table.add_row(
            "verification", f"passed, {len(doc['verification']['checks'])} independent checks (path.json)"
        )
        traj = doc.get("trajectory")
        if traj is not None:
            how = "at rest at every node" if traj["mode"] == "polyline" else "TOPP-RA along a spline"
            extra = f" ({traj['note']})" if traj["note"] else ""
            table.add_row("trajectory", f"{traj['duration_s']:.2f} s, {how}{extra}")
    else:
        table.add_row("closest approach", f"{st['best_distance_m']:.4f} m")
    table.add_row("written to", str(out_dir))
    return table


def run_plan(
    loaded: LoadedScenario,
    problem: Problem,
    options: RRTOptions,
    seed: int,
    out_dir: Path,
    plots: bool,
    console: Console,
    trajectory_mode: str | None = None,
) -> bool:
    """Plan, verify, time the path, write `out_dir/path.json`, `trajectory.csv` (and figures); print a
    summary. True on success. `trajectory_mode` overrides the scenario's trajectory.mode."""
    with Progress(
        TextColumn("[bold]planning"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("iterations · {task.fields[nodes]} nodes · best {task.fields[best]:.3f} m"),
        TimeElapsedColumn(),
        console=err_console,
        transient=True,
    ) as progress:
        result = solve(problem, options, seed, progress)
    verification = verify(problem, options, result)
    doc = path_document(loaded, problem, options, seed, result, verification)
    traj = None
    if doc["success"]:
        mode = loaded.scenario.trajectory.mode if trajectory_mode is None else trajectory_mode
        traj, doc["trajectory"] = timed_trajectory(loaded, problem, options, result, mode)
    write_json_atomic(out_dir / "path.json", doc)
    if traj is not None:
        write_trajectory_csv(out_dir / "trajectory.csv", traj)
    if plots:
        from spacearm_cli.plotting import plan_figures, trajectory_figure

        label = f"{loaded.scenario.name} (p_goal = {options.goal_bias:g})"
        plan_figures(problem, result, out_dir, label, options.base_steps)
        if traj is not None:
            trajectory_figure(
                traj,
                loaded.scenario.trajectory.limits(problem.chain.n_joints),
                out_dir / "trajectory.png",
                label,
            )
    console.print(summary_table(doc, out_dir))
    timed = doc.get("trajectory")
    if timed is not None and not timed["checks"]["passed"]:
        err_console.print("[bold red]trajectory checks failed:[/] " + "; ".join(timed["checks"]["failures"]))
        return False
    return bool(doc["success"])


def run_record(problem: Problem, options: RRTOptions, seed: int) -> dict[str, Any]:
    """One plan reduced to the numbers `compare` reports; success requires the independent verification."""
    result = solve(problem, options, seed)
    verification = verify(problem, options, result)
    ok = verification is not None and verification.passed
    ee_len = None
    if ok:
        P = path_points(problem, result)
        ee_len = float(np.sum(np.linalg.norm(np.diff(P[:, -1], axis=0), axis=1)))
    motion = base_motion(problem, result) if ok else None
    cut = result.shortcut
    return {
        "algorithm": options.algorithm,
        "shortcut": options.shortcut,
        "goal_bias": options.goal_bias,
        "goal_connect": options.goal_connect,
        "base": "fixed" if problem.mass is None else "free-floating",
        "reaction_null_space": options.reaction_null_space,
        "seed": seed,
        "success": ok,
        "status": result.status.value,
        "iterations": result.iterations,
        "tree_nodes": int(result.tree_ee.shape[0]),
        "path_nodes": len(result.path) if ok else None,
        "planning_s": result.planning_s,
        "ee_path_length_m": ee_len,
        "min_clearance_m": finite_or_none(verification.min_clearance)
        if ok and verification is not None
        else None,
        "best_distance_m": result.best_distance,
        "joint_path_length_rad": float(
            np.sum(np.linalg.norm(np.diff(result.tree_q[result.path], axis=0), axis=1))
        )
        if ok
        else None,
        "joint_path_length_before_shortcut_rad": cut.joint_length_before if ok and cut is not None else None,
        "ee_path_length_before_shortcut_m": cut.ee_length_before if ok and cut is not None else None,
        "attitude_change_deg": None if motion is None else motion[0],
        "base_displacement_m": None if motion is None else motion[1],
    }


def compare_runs(
    settings: list[tuple[str, Problem, RRTOptions]], seeds: list[int], progress: Progress | None = None
) -> list[dict[str, Any]]:
    """Every (label, problem, options) setting for every seed; each record carries its setting's label
    (a run with seed s is reproduced by `spacearm plan --seed s`)."""
    task = progress.add_task("comparing", total=len(settings) * len(seeds)) if progress is not None else None
    records = []
    for label, problem, options in settings:
        for seed in seeds:
            records.append({"setting": label, **run_record(problem, options, seed)})
            if progress is not None and task is not None:
                progress.advance(task)
    return records
