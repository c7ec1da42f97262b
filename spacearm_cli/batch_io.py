"""What `spacearm batch` writes and prints: summary.json, the JUnit XML report, OMPL benchmark logs, the
summary table and the progress bar. The engine (`batch.py`) produces plain records and summaries."""

from __future__ import annotations

import datetime as dt
import math
import os
import platform
import re
import socket
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from rich import box
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from spacearm_cli import __version__
from spacearm_cli.batch import ERROR, FAILED, PASSED, SKIPPED, Entry, record_key
from spacearm_cli.core.planning.joint_space import joint_step
from spacearm_cli.report import err_console, write_text_atomic
from spacearm_cli.scenario import rrt_options

# ---------------------------------------------------------------------------------------------
# Terminal.


def progress_bar() -> Progress:
    """Runs done / total, failed runs and the ETA, on stderr."""
    return Progress(
        TextColumn("[bold]batch"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("runs · [red]{task.fields[failed]}[/] failed · ETA"),
        TimeRemainingColumn(),
        console=err_console,
        transient=True,
    )


_VERDICT = {PASSED: "[green]pass[/]", FAILED: "[red]FAIL[/]", ERROR: "[red]error[/]", SKIPPED: "skip"}


def _pair(stat: dict[str, float] | None, scale: float, fmt: str) -> str:
    return "—" if stat is None else f"{fmt.format(stat['median'] * scale)}/{fmt.format(stat['p95'] * scale)}"


def summary_table(summaries: Sequence[dict[str, Any]], title: str) -> Table:
    """One row per scenario: verdict, successes, planning time (median/p95), median iterations, median
    end-effector path length, least clearance over the verified paths. Fits 80 columns (CI logs)."""
    table = Table(
        title=escape(title), title_justify="left", box=box.SIMPLE_HEAD, pad_edge=False, collapse_padding=True
    )
    width = max([len(s["name"]) for s in summaries] + [8])
    table.add_column("scenario", min_width=width, no_wrap=True)
    table.add_column("result", no_wrap=True)
    for name in ("solved", "time [ms]\np50/p95", "iters\np50", "EE path\np50 [m]", "clear.\nmin [mm]"):
        table.add_column(
            escape(name), justify="right", no_wrap=True, min_width=max(map(len, name.split("\n")))
        )
    for s in summaries:
        st = s["stats"]
        if st is None:
            table.add_row(escape(s["name"]), _VERDICT[s["status"]], *["—"] * 5)
            continue
        it, path, clearance = st["iterations"], st["ee_path_length_m"], st["min_clearance_m"]
        table.add_row(
            escape(s["name"]),
            _VERDICT[s["status"]],
            f"{st['successes']}/{st['runs']}",
            _pair(st["planning_s"], 1e3, "{:.1f}"),
            "—" if it is None else f"{it['median']:.0f}",
            "—" if path is None else f"{path['median']:.2f}",
            "—" if clearance is None else f"{clearance['min'] * 1e3:.2f}",
        )
    return table


# ---------------------------------------------------------------------------------------------
# JUnit XML: one test case per scenario, as CI systems display them.


def _median_p95(v: dict[str, float] | None, unit: str) -> str:
    return "—" if v is None else f"median {v['median']:.4g}{unit}, p95 {v['p95']:.4g}{unit}"


def _stats_text(s: dict[str, Any]) -> str:
    """A scenario's summary as the plain text of its test case's <system-out>."""
    lines = [f"file: {s['file']}", f"sha256: {s['sha256']}"]
    if s["seeds"]:
        lines.append(
            f"seeds: {s['seeds'][0]}..{s['seeds'][-1]} (spacearm plan FILE --seed S reproduces a run)"
        )
    st = s["stats"]
    if st is not None:
        c = st["min_clearance_m"]
        lines += [
            f"success: {st['successes']}/{st['runs']} ({st['success_rate']:.3g})",
            f"planning time: {_median_p95(st['planning_s'], ' s')}",
            f"iterations: {_median_p95(st['iterations'], '')}",
            f"end-effector path: {_median_p95(st['ee_path_length_m'], ' m')}",
            "clearance: " + ("—" if c is None else f"least {c['min']:.4g} m, median {c['median']:.4g} m"),
        ]
    lines += [("met: " if c["met"] else "MISSED: ") + c["text"] for c in s["expectations"]]
    lines.append(s["reason"])
    return "\n".join(lines) + "\n"


def junit_xml(summaries: Sequence[dict[str, Any]], wall_s: float, timestamp: dt.datetime) -> str:
    """The JUnit report: classname spacearm.batch, name = scenario, time = summed planning time [s]; a
    missed expectation is a <failure>, a bad file an <error>, a scenario that cannot run yet <skipped>."""
    counts = {k: sum(s["status"] == k for s in summaries) for k in (FAILED, ERROR, SKIPPED)}
    attrs = {
        "tests": str(len(summaries)),
        "failures": str(counts[FAILED]),
        "errors": str(counts[ERROR]),
        "skipped": str(counts[SKIPPED]),
        "time": f"{wall_s:.3f}",
    }
    root = ET.Element("testsuites", {"name": "spacearm batch", **attrs})
    suite = ET.SubElement(
        root,
        "testsuite",
        {
            "name": "spacearm.batch",
            **attrs,
            "timestamp": timestamp.isoformat(timespec="seconds"),
            "hostname": socket.gethostname(),
        },
    )
    for s in summaries:
        planning = s["stats"]["planning_s_total"] if s["stats"] else 0.0
        case = ET.SubElement(
            suite,
            "testcase",
            {"classname": "spacearm.batch", "name": s["name"], "file": s["file"], "time": f"{planning:.6f}"},
        )
        if s["status"] == FAILED:
            missed = [c["text"] for c in s["expectations"] if not c["met"]]
            failure = ET.SubElement(case, "failure", {"message": s["reason"], "type": "ExpectationMissed"})
            failure.text = "\n".join(missed) + "\n"
        elif s["status"] == ERROR:
            error = ET.SubElement(case, "error", {"message": s["reason"], "type": "ScenarioError"})
            error.text = s["reason"] + "\n"
        elif s["status"] == SKIPPED:
            ET.SubElement(case, "skipped", {"message": s["reason"]})
        ET.SubElement(case, "system-out").text = _stats_text(s)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


# ---------------------------------------------------------------------------------------------
# OMPL benchmark logs (OMPL's doc/markdown/benchmark.md, "The benchmark logfile format"), which
# ompl_benchmark_statistics.py turns into the SQLite database that Planner Arena plots.
#
# OMPL's parser reads one experiment per file, so each scenario is one experiment in a file of its own,
# with one planner, geometric_spacearm_RRT. Run properties keep OMPL's names where the meaning is the
# same; note that spacearm's tree lives in end-effector space, so `solution length` is the end-effector
# path length [m], not a joint-space length as for OMPL's joint-space planners. Limits that spacearm does
# not set (memory; wall clock unless --time-limit is given) are written `inf`, as OMPL's C++ writer would
# print an unlimited value.

PLANNER_NAMES = {
    "rrt": "geometric_spacearm_RRT",
    "rrt-connect": "geometric_spacearm_RRTConnect",
    "rrt-star": "geometric_spacearm_RRTstar",
}
# ompl::base::PlannerStatus, in OMPL's order (the enum's values are these indices).
OMPL_STATUS = (
    "Unknown status",
    "Invalid start",
    "Invalid goal",
    "Unrecognized goal type",
    "Timeout",
    "Approximate solution",
    "Exact solution",
    "Crash",
    "Abort",
    "Infeasible",
)
# Our statuses as OMPL's: a budget (iterations or wall clock) ran out without a solution = Timeout.
_STATUS = {"exact_solution": 6, "iteration_limit": 4, "time_limit": 4, "invalid_goal": 2}


def _num(x: float | int | bool | None) -> str:
    """A value as the log writes it: booleans 0/1, integers as they are, floats in shortest round-trip."""
    if x is None:
        return ""
    if isinstance(x, bool):
        return "1" if x else "0"
    if isinstance(x, int):
        return str(x)
    return "inf" if math.isinf(x) and x > 0 else ("nan" if math.isnan(x) else repr(float(x)))


# Per-run properties, sorted as OMPL sorts them; spacearm's own are `best distance` (closest node to the
# target [m]), `iterations` and `seed`.
RUN_PROPERTIES = (
    "approximate solution BOOLEAN",
    "best distance REAL",
    "correct solution BOOLEAN",
    "graph motions INTEGER",
    "graph states INTEGER",
    "iterations INTEGER",
    "seed INTEGER",
    "solution clearance REAL",
    "solution length REAL",
    "solution segments INTEGER",
    "solved BOOLEAN",
    "status ENUM",
    "time REAL",
)


def _run_values(r: dict[str, Any]) -> dict[str, str]:
    """One run's properties, named as in OMPL ("name TYPE"); solution properties only when solved."""
    solved = r["status"] == "exact_solution"
    ok = bool(r["success"])
    values: dict[str, float | int | bool | None] = {
        "approximate solution BOOLEAN": False if solved else None,
        "best distance REAL": r["best_distance_m"],
        "correct solution BOOLEAN": ok if solved else None,
        "graph motions INTEGER": r["tree_nodes"] - 1,
        "graph states INTEGER": r["tree_nodes"],
        "iterations INTEGER": r["iterations"],
        "seed INTEGER": r["seed"],
        # No obstacles: record null = infinite clearance.
        "solution clearance REAL": (math.inf if r["min_clearance_m"] is None else r["min_clearance_m"])
        if ok
        else None,
        "solution length REAL": r["ee_path_length_m"] if ok else None,
        "solution segments INTEGER": r["path_nodes"] - 1 if ok and r["path_nodes"] else None,
        "solved BOOLEAN": solved,
        "status ENUM": _STATUS[r["status"]],
        "time REAL": r["planning_s"],
    }
    return {k: _num(values[k]) for k in RUN_PROPERTIES}


def _one_line(text: str) -> str:
    return " ".join(text.split())


def _common_properties(entry: Entry, time_limit: float | None) -> dict[str, float | int | bool | str]:
    """One planner's settings, as OMPL's "common properties" of that planner."""
    assert entry.loaded is not None
    s = entry.loaded.scenario
    problem = entry.loaded.to_problem()
    o = rrt_options(s, problem, time_limit=time_limit, algorithm=entry.algorithm)
    common: dict[str, float | int | bool | str] = {
        "clearance_margin": o.clearance_margin,
        "max_iterations": o.max_iterations,
        "shortcut": o.shortcut,
    }
    if o.algorithm == "rrt":
        common.update(
            connect_radius=o.connect_radius,
            goal_bias=o.goal_bias,
            goal_connect=o.goal_connect,
            ik_operations=o.ik_operations,
            ik_solver=s.planner.ik_solver,
            range=o.step,
        )  # OMPL's RRT calls the step u its range; fmt: skip
    else:
        common.update(goal_configurations=o.goal_configurations, range=joint_step(o, o.algorithm))
        if o.algorithm == "rrt-star":  # started from RRT-Connect's path (its own step)
            common.update(warm_start=o.warm_start)
    return common


def ompl_log(
    entries: Sequence[Entry],
    runs: Sequence[Sequence[dict[str, Any]]],
    time_limit: float | None,
    started: dt.datetime,
) -> str:
    """One scenario file's runs as one OMPL benchmark experiment: one planner per entry (see the notes)."""
    entry = entries[0]
    assert entry.loaded is not None
    s = entry.loaded.scenario
    problem = entry.loaded.to_problem()
    limit = rrt_options(s, problem, time_limit=time_limit).time_limit
    setup = [
        f"spacearm batch: scenario {entry.file}, sha256 {entry.loaded.sha256}",
        f"description: {_one_line(s.description) or '-'}",
        f"{problem.chain.n_joints} revolute joints, {len(problem.obstacles)} sphere obstacles, "
        f"tolerance {problem.tolerance:g} m",
        f"seeds {entry.seeds[0]}..{entry.seeds[-1]}; a run with seed S is `spacearm plan FILE --seed S`",
    ]
    cpus = os.cpu_count() or 0
    experiment = re.sub(r"\s+", "_", s.name)  # OMPL's parser takes the line's last word
    lines = [
        f"spacearm version {__version__}",
        f"Experiment {experiment}",
        "3 experiment properties",
        f"joints INTEGER = {problem.chain.n_joints}",
        f"obstacles INTEGER = {len(problem.obstacles)}",
        f"tolerance REAL = {_num(problem.tolerance)}",
        f"Running on {socket.gethostname() or 'UNKNOWN'}",
        f"Starting at {started.strftime('%Y-%m-%d %H:%M:%S')}",
        "<<<|",
        *setup,
        "|>>>",
        "<<<|",
        f"{platform.machine() or 'unknown machine'}, {cpus} CPUs, Python {platform.python_version()}",
        "|>>>",
        f"{entry.seeds[0]} is the random seed",
        f"{_num(math.inf if limit is None else float(limit))} seconds per run",
        "inf MB per run",
        f"{len(entry.seeds)} runs per planner",
        f"{_num(float(sum(r['run_s'] for rs in runs for r in rs)))} seconds spent to collect the data",
        "1 enum type",
        "status|" + "|".join(OMPL_STATUS),
        f"{len(entries)} planners",
    ]
    for e, rs in zip(entries, runs, strict=True):
        common = _common_properties(e, time_limit)
        lines.append(PLANNER_NAMES[e.planner])
        lines.append(f"{len(common)} common properties")
        lines.extend(f"{k} = {_num(v) if not isinstance(v, str) else v}" for k, v in sorted(common.items()))
        lines.append(f"{len(RUN_PROPERTIES)} properties for each run")
        lines.extend(RUN_PROPERTIES)
        lines.append(f"{len(rs)} runs")
        for r in rs:
            lines.append("".join(f"{v}; " for v in _run_values(r).values()))
        lines.append(".")
    return "\n".join(lines) + "\n"


def ompl_log_paths(base: Path, names: Sequence[str]) -> list[Path]:
    """Where each scenario's log goes: `base` itself for one scenario, else `<stem>.<scenario><suffix>`."""
    if len(names) == 1:
        return [base]
    suffix = base.suffix or ".log"
    out: list[Path] = []
    for name in names:
        safe = re.sub(r"[^A-Za-z0-9_.-]+", "_", name)
        path = base.with_name(f"{base.stem}.{safe}{suffix}")
        k = 2
        while path in out:
            path = base.with_name(f"{base.stem}.{safe}-{k}{suffix}")
            k += 1
        out.append(path)
    return out


def write_ompl_logs(
    base: Path,
    entries: Sequence[Entry],
    records: Sequence[dict[str, Any]],
    time_limit: float | None,
    started: dt.datetime,
) -> list[Path]:
    """One OMPL log per scenario file that ran (its planners side by side); returns the files written."""
    by_file: dict[str, list[Entry]] = {}
    for e in entries:
        if e.runnable:
            by_file.setdefault(e.file, []).append(e)
    groups = list(by_file.values())
    assert all(g[0].loaded is not None for g in groups)
    paths = ompl_log_paths(base, [g[0].loaded.scenario.name for g in groups])  # type: ignore[union-attr]
    for group, path in zip(groups, paths, strict=True):
        runs = [[r for r in records if record_key(r) == e.key] for e in group]
        write_text_atomic(path, ompl_log(group, runs, time_limit, started))
    return paths
