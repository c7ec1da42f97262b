"""Terminal output (rich) and file writing; the only module besides plotting that does I/O."""

from __future__ import annotations

import dataclasses
import json
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from spacearm_cli.core.collision import configuration_clearance
from spacearm_cli.core.floating.pose import (
    DRIFT_FLOOR,
    DRIFT_SAFETY,
    attitude_change,
    placed_joint_positions,
    roll_pitch_yaw,
)
from spacearm_cli.core.planning.joint_space import joint_step
from spacearm_cli.core.trajectory import Trajectory
from spacearm_cli.core.types import PlanResult, Problem, RRTOptions, Status
from spacearm_cli.core.verify.path import Verification
from spacearm_cli.errors import OutputError
from spacearm_cli.scenario import LoadedScenario

console = Console()
err_console = Console(stderr=True)


def finite_or_none(x: float | None) -> float | None:
    """JSON has no infinity: a clearance of +inf (no obstacles) is written as null."""
    return None if x is None or not np.isfinite(x) else float(x)


@contextmanager
def replaced_atomically(path: Path) -> Iterator[str]:
    """Yield a temporary file's name in `path`'s folder; on success it is renamed onto `path`, so no half
    file is ever left. It gets the permissions a plain open() would (mkstemp's are 0600). Errors of the
    file system become `OutputError` (exit code 2)."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.close(fd)
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)
    except OSError as exc:
        raise OutputError(path, exc.strerror or str(exc)) from None
    try:
        yield tmp
        os.replace(tmp, path)
    except OSError as exc:
        raise OutputError(path, exc.strerror or str(exc)) from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def write_text_atomic(path: Path, text: str) -> None:
    """Write `text` to `path` atomically (see `replaced_atomically`)."""
    with replaced_atomically(path) as tmp, open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)


def write_json_atomic(path: Path, data: Any) -> None:
    """Write `data` as JSON atomically (see `replaced_atomically`)."""
    write_text_atomic(path, json.dumps(data, indent=1, allow_nan=False) + "\n")


def write_trajectory_csv(path: Path, traj: Trajectory) -> None:
    """trajectory.csv: time [s], then per joint position [deg], velocity [deg/s], acceleration [deg/s²]."""
    n = traj.q.shape[1]
    header = ["t_s"]
    header += [f"q{j + 1}_deg" for j in range(n)]
    header += [f"qd{j + 1}_deg_s" for j in range(n)]
    header += [f"qdd{j + 1}_deg_s2" for j in range(n)]
    data = np.column_stack([traj.t, np.degrees(traj.q), np.degrees(traj.qd), np.degrees(traj.qdd)])
    with replaced_atomically(path) as tmp, open(tmp, "w", encoding="utf-8") as fh:
        np.savetxt(fh, data, delimiter=",", header=",".join(header), comments="", fmt="%.10g")


def _vec(v: np.ndarray) -> str:
    return "(" + ", ".join(f"{x:.4f}" for x in v) + ") m"


def scenario_summary(loaded: LoadedScenario) -> Table:
    """The `validate` summary: arm, obstacles, start and target, as a two-column table."""
    s = loaded.scenario
    problem = loaded.to_problem()
    chain = problem.chain
    points = chain.joint_positions(problem.q_start)
    c, link, obstacle = configuration_clearance(chain, problem.obstacles, problem.q_start)
    limited = int(np.sum(np.isfinite(chain.limits).all(axis=1)))
    target_dist = float(np.linalg.norm(problem.target - points[0]))
    table = Table(title=f"{s.name} — {loaded.path}", show_header=False, title_justify="left")
    table.add_column(style="bold")
    table.add_column()
    table.add_row("description", s.description or "—")
    table.add_row("joints", f"{chain.n_joints} revolute ({limited} with limits)")
    table.add_row("reach", f"{chain.reach:.3f} m (summed link lengths from joint 1)")
    table.add_row("obstacles", f"{len(problem.obstacles)} spheres")
    table.add_row("start end-effector", _vec(points[-1]))
    if link >= 0 and obstacle >= 0:
        table.add_row("start clearance", f"{c:.4f} m (link {link + 1} – obstacle {obstacle + 1})")
    else:
        table.add_row("start clearance", "no obstacles")
    table.add_row("target", f"{_vec(problem.target)}, tolerance {problem.tolerance:g} m")
    table.add_row("target from joint 1", f"{target_dist:.3f} m")
    mass = problem.mass
    if mass is None:
        table.add_row("base", "fixed (the paper's simplification)")
    else:
        arm = float(np.sum(mass.link_masses))
        table.add_row(
            "base",
            f"free-floating: spacecraft {mass.base_mass:g} kg, arm {arm:.1f} kg "
            f"({100 * arm / mass.base_mass:.1f} % of the spacecraft)",
        )
    table.add_row("sha256", loaded.sha256[:16] + "…")
    return table


def _round(a: np.ndarray, decimals: int) -> list[Any]:
    return np.round(a, decimals).tolist()


def path_document(
    loaded: LoadedScenario,
    problem: Problem,
    options: RRTOptions,
    seed: int,
    result: PlanResult,
    verification: Verification | None,
) -> dict[str, Any]:
    """The `path.json` document (SPEC §4). Deterministic for a scenario and seed except `timing`.

    Path nodes keep full float precision (FK of `joints_deg` reproduces `joint_positions`); the tree
    is rounded to 1 µm, being there for plotting.
    """
    chain = problem.chain
    floating = problem.mass is not None
    Q = result.tree_q[result.path]
    B = result.tree_base[result.path]
    P = placed_joint_positions(chain.arrays, Q, B) if len(Q) else np.empty((0, chain.n_joints + 1, 3))
    success = result.status.success and verification is not None and verification.passed
    if result.status is Status.INVALID_GOAL:
        reason = (
            f"no collision-free IK solution of the target was found for {result.algorithm} to plan to "
            "(joint-space goal configurations)"
        )
    elif not result.status.success:
        budget = "the time limit" if result.status is Status.TIME_LIMIT else "the iteration budget"
        reason = (
            f"{budget} ran out after {result.iterations} iterations with no node within "
            f"{problem.tolerance:g} m of the target (closest {result.best_distance:.4f} m)"
        )
    elif verification is not None and not verification.passed:
        reason = "independent verification failed: " + "; ".join(verification.failures)
    else:
        reason = None
    ee_len = float(np.sum(np.linalg.norm(np.diff(P[:, -1], axis=0), axis=1))) if len(P) else 0.0
    q_len = float(np.sum(np.linalg.norm(np.diff(Q, axis=0), axis=1))) if len(Q) else 0.0
    return {
        "schema_version": 1,
        "scenario": {"name": loaded.scenario.name, "sha256": loaded.sha256},
        "planner": {
            "algorithm": result.algorithm,
            "step": options.step,
            "goal_bias": options.goal_bias,
            "seed": seed,
            "max_iterations": options.max_iterations,
            "time_limit_s": options.time_limit,
            "ik_solver": "fabrik-paper" if result.algorithm == "rrt" else None,
            "joint_step_rad": joint_step(options, result.algorithm) if result.algorithm != "rrt" else None,
            "goal_configurations_deg": None
            if result.goal_configurations is None
            else np.degrees(result.goal_configurations).tolist(),
            "shortcut": options.shortcut,
            "ik_operations": options.ik_operations,
            "goal_connect": options.goal_connect,
            "connect_radius_m": options.connect_radius if options.goal_connect else None,
            "sampling": {"min": list(options.sampling_lo), "max": list(options.sampling_hi)},
            "edge_check": {
                "method": "certified: conservative advancement on exact capsule-sphere distances"
                + (
                    "; obstacles seen from the base at the edge start, grown by their drift along the "
                    f"edge (x{DRIFT_SAFETY:g} + {DRIFT_FLOOR:g} m)"
                    if floating
                    else ""
                ),
                "clearance_margin_m": options.clearance_margin,
            },
            "base": "free-floating" if floating else "fixed",
            "base_rk4_steps_per_edge": options.base_steps if floating else None,
            "reaction_null_space": options.reaction_null_space,
        },
        "success": success,
        "status": result.status.value,
        "reason": reason,
        "stats": {
            "iterations": result.iterations,
            "tree_nodes": int(result.tree_ee.shape[0]),
            "path_nodes": len(result.path),
            "ee_path_length_m": ee_len,
            "joint_path_length_rad": q_len,
            "min_clearance_m": finite_or_none(verification.min_clearance)
            if verification is not None
            else None,
            "final_distance_m": float(np.linalg.norm(P[-1, -1] - problem.target)) if len(P) else None,
            "best_distance_m": result.best_distance,
            "rejected": result.rejected,
            "edge_check_steps": result.edge_check_steps,
            "goal_connection_attempts": result.goal_connection_attempts,
            "first_solution_iteration": result.first_solution_iteration,
            "time_limit_fired": result.time_limit_fired,
            "warm_start": None
            if result.warm_start_iterations is None
            else {
                "rrt_connect_iterations": result.warm_start_iterations,
                "initial_joint_path_length_rad": result.warm_start_length,
            },
            "shortcut": None
            if result.shortcut is None
            else {k: v for k, v in dataclasses.asdict(result.shortcut).items() if k != "shortcut_s"},
            "reaction_null_space_fallbacks": result.rns_fallbacks if options.reaction_null_space else None,
            "base": _base_stats(B) if floating and len(B) else None,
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


def _base_stats(B: np.ndarray) -> dict[str, Any]:
    """The spacecraft's motion from the start to the path's end (and its largest along the path nodes)."""
    angles = [attitude_change(b[:4]) for b in B]
    return {
        "attitude_change_deg": float(np.degrees(angles[-1])),
        "displacement_m": float(np.linalg.norm(B[-1, 4:])),
        "max_attitude_change_deg": float(np.degrees(max(angles))),
        "max_displacement_m": float(np.max(np.linalg.norm(B[:, 4:], axis=1))),
    }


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


def setting_label(options: RRTOptions, base: str) -> str:
    """How `compare` names a setting: p_goal, then what differs from the defaults."""
    parts = [f"p_goal={options.goal_bias:g}"] if options.algorithm == "rrt" else [options.algorithm]
    if options.shortcut:
        parts.append("shortcut")
    if options.algorithm == "rrt" and not options.goal_connect:
        parts.append("paper-exact")
    if base != "fixed":
        parts.append(base)
    if options.reaction_null_space:
        parts.append("RNS")
    return ", ".join(parts)


def compare_summary(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per setting (in the order run): success rate and, over successful runs, median and quartiles."""
    out = []
    for setting in dict.fromkeys(r["setting"] for r in records):
        runs = [r for r in records if r["setting"] == setting]
        ok = [r for r in runs if r["success"]]
        row: dict[str, Any] = {
            "setting": setting,
            "algorithm": runs[0]["algorithm"],
            "shortcut": runs[0]["shortcut"],
            "goal_bias": runs[0]["goal_bias"],
            "goal_connect": runs[0]["goal_connect"],
            "base": runs[0]["base"],
            "reaction_null_space": runs[0]["reaction_null_space"],
            "runs": len(runs),
            "successes": len(ok),
            "success_rate": len(ok) / len(runs),
        }
        for key, *_ in COMPARED:
            values = np.array([r[key] for r in ok if r[key] is not None], dtype=np.float64)
            row[key] = None
            if len(values):
                q25, median, q75 = np.percentile(values, [25, 50, 75])
                row[key] = {"median": float(median), "q25": float(q25), "q75": float(q75)}
        out.append(row)
    return out


def compare_table(summary: list[dict[str, Any]], title: str) -> Table:
    """Medians with the interquartile range [q25–q75], over successful runs."""
    table = Table(
        title=escape(f"{title}\nmedian [interquartile range] over successful runs"), title_justify="left"
    )
    table.add_column("setting")
    table.add_column("success", justify="right")
    shown = [c for c in COMPARED if any(row[c[0]] is not None for row in summary)]  # no empty columns
    for _, label, _, _ in shown:
        table.add_column(escape(label), justify="right")
    for row in summary:
        cells = [row["setting"], f"{row['successes']}/{row['runs']}"]
        for key, _, scale, fmt in shown:
            s = row[key]
            cells.append(
                "—"
                if s is None
                else f"{fmt.format(s['median'] * scale)} [{fmt.format(s['q25'] * scale)}–"
                f"{fmt.format(s['q75'] * scale)}]"
            )
        table.add_row(*(escape(c) for c in cells))
    return table


def _us(seconds: float) -> str:
    return f"{seconds * 1e6:.1f} µs" if seconds < 1e-3 else f"{seconds * 1e3:.2f} ms"


def bench_tables(doc: dict[str, Any]) -> list[Table]:
    """Table 3, Table 4 and the random-target statistics of `bench-ik`, as rich tables."""
    t3 = Table(
        title="Table 3 — paper FABRIK, k operations from the start towards the paper target",
        title_justify="left",
    )
    for col in ("operations", "time", "per operation", "paper (MATLAB, i7-4510U)", "ratio", "error after k"):
        t3.add_column(col, justify="right")
    for r in doc["table3"]:
        t3.add_row(
            str(r["operations"]),
            _us(r["time_s"]),
            _us(r["time_per_operation_s"]),
            _us(r["paper_time_s"]) if r["paper_time_s"] else "—",
            f"{r['paper_time_s'] / r['time_s']:.0f}× faster" if r["paper_time_s"] else "—",
            f"{r['final_error_m']:.4f} m",
        )
    tol = doc["settings"]["tolerance_m"]
    budget = doc["settings"]["max_iterations"]
    t4_title = f"Table 4 — paper start -> paper target, tolerance {tol:g} m, at most {budget} iterations"
    t4 = Table(title=escape(t4_title), title_justify="left")
    for col in ("solver", "reached", "iterations", "time", "final error"):
        t4.add_column(col, justify="right")
    for r in doc["table4"]:
        t4.add_row(
            r["solver"],
            "yes" if r["converged"] else "[red]never[/]",
            str(r["iterations"]),
            _us(r["time_s"]),
            f"{r['final_error_m']:.2e} m",
        )
    m = doc["settings"]["targets"]
    ts_title = (
        f"{m} random reachable targets (seed {doc['settings']['seed']}), tolerance {tol:g} m, same start"
    )
    ts = Table(title=escape(ts_title), title_justify="left")
    for col in ("solver", "success", "median time", "p95 time", "median iters", "p95 iters", "median error"):
        ts.add_column(col, justify="right")
    for r in doc["summary"]:
        ts.add_row(
            r["solver"],
            f"{100 * r['success_rate']:.1f} %",
            _us(r["median_time_s"]),
            _us(r["p95_time_s"]),
            f"{r['median_iterations']:.0f}",
            f"{r['p95_iterations']:.0f}",
            f"{r['median_final_error_m']:.1e} m",
        )
    return [t3, t4, ts]
