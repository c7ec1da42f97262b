"""OMPL benchmark logs of a batch (OMPL's doc/markdown/benchmark.md, "The benchmark logfile format"),
which ompl_benchmark_statistics.py turns into the SQLite database that Planner Arena plots.

OMPL's parser reads one experiment per file, so each scenario file is one experiment in a file of its
own, with one planner per entry of the batch (OMPL's name of each planner is in the registry). Run
properties keep OMPL's names where the meaning is the same; note that the paper's RRT lives in
end-effector space, so `solution length` is the end-effector path length [m], not a joint-space length
as for OMPL's joint-space planners. Limits that spacearm does not set (memory; wall clock unless
--time-limit is given) are written `inf`, as OMPL's C++ writer would print an unlimited value.
"""

from __future__ import annotations

import datetime as dt
import math
import os
import platform
import re
import socket
from collections.abc import Sequence
from pathlib import Path

from spacearm_cli.batch.jobs import BatchRecord, Entry
from spacearm_cli.core.planning.registry import planner_spec
from spacearm_cli.report.files import write_text_atomic
from spacearm_cli.report.records import RunRecord
from spacearm_cli.version import __version__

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
_STATUS = {"exact_solution": 6, "iteration_limit": 4, "time_limit": 4, "invalid_goal": 2, "error": 7}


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


def _run_values(r: RunRecord) -> dict[str, str]:
    """One run's properties, named as in OMPL ("name TYPE"); solution properties only when solved."""
    solved = r.status == "exact_solution"
    ok = r.success
    values: dict[str, float | int | bool | None] = {
        "approximate solution BOOLEAN": False if solved else None,
        "best distance REAL": r.best_distance_m,
        "correct solution BOOLEAN": ok if solved else None,
        "graph motions INTEGER": max(r.tree_nodes - 1, 0),
        "graph states INTEGER": r.tree_nodes,
        "iterations INTEGER": r.iterations,
        "seed INTEGER": r.seed,
        # No obstacles: record null = infinite clearance.
        "solution clearance REAL": (math.inf if r.min_clearance_m is None else r.min_clearance_m)
        if ok
        else None,
        "solution length REAL": r.ee_path_length_m if ok else None,
        "solution segments INTEGER": r.path_nodes - 1 if ok and r.path_nodes else None,
        "solved BOOLEAN": solved,
        "status ENUM": _STATUS[r.status],
        "time REAL": r.planning_s,
    }
    return {k: _num(values[k]) for k in RUN_PROPERTIES}


def _one_line(text: str) -> str:
    """`text` with every run of whitespace (newlines included) one space: a log line stays one line, so
    no file name or description can end OMPL's setup block early or forge a line."""
    return " ".join(text.split())


# Our settings' keys as OMPL names them: OMPL's RRT calls the step u its range (for the joint-space
# planners, the joint step).
_OMPL_KEYS = {"step": "range", "joint_step_rad": "range", "connect_radius_m": "connect_radius"}


def _common_properties(entry: Entry, time_limit: float | None) -> dict[str, float | int | bool | str]:
    """One planner's settings, as OMPL's "common properties" of that planner: the budget, the margin,
    shortcutting and the planner's own scalar settings (`PlannerOptions.settings`)."""
    assert entry.loaded is not None
    o = entry.options(time_limit)
    common: dict[str, float | int | bool | str] = {
        "clearance_margin": o.clearance_margin,
        "max_iterations": o.max_iterations,
        "shortcut": o.shortcut,
    }
    for key, value in o.settings(entry.loaded.to_problem()).items():
        if isinstance(value, (bool, int, float, str)):
            common[_OMPL_KEYS.get(key, key)] = value
    return common


def ompl_log(
    entries: Sequence[Entry],
    runs: Sequence[Sequence[RunRecord]],
    time_limit: float | None,
    started: dt.datetime,
    run_s: float,
) -> str:
    """One scenario file's runs as one OMPL benchmark experiment: one planner per entry (see the notes);
    `run_s` is the wall time its runs took [s]."""
    entry = entries[0]
    assert entry.loaded is not None
    s = entry.loaded.scenario
    problem = entry.loaded.to_problem()
    limit = entry.options(time_limit).time_limit
    setup = [
        f"spacearm batch: scenario {_one_line(entry.file)}, sha256 {entry.loaded.sha256}",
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
        f"Running on {_one_line(socket.gethostname()) or 'UNKNOWN'}",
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
        f"{_num(float(run_s))} seconds spent to collect the data",
        "1 enum type",
        "status|" + "|".join(OMPL_STATUS),
        f"{len(entries)} planners",
    ]
    for e, rs in zip(entries, runs, strict=True):
        common = _common_properties(e, time_limit)
        lines.append(planner_spec(e.planner).ompl_name)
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
    records: Sequence[BatchRecord],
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
        runs = [[r.run for r in records if r.key == e.key] for e in group]
        run_s = sum(r.run_s for r in records if r.file == group[0].file)
        write_text_atomic(path, ompl_log(group, runs, time_limit, started, run_s))
    return paths
