"""Planner comparison: the paper's RRT vs joint-space RRT-Connect and informed RRT*, with shortcutting.

For each scenario (default: `scenarios/xie2020_case2.yaml`, options from its `planner` section via
`planner_options`) and seeds 0..N-1 (``np.random.default_rng(seed)``, the same seeds for every planner),
each planner runs through `planning.plan.plan` twice: without shortcutting (the planner's path, "before",
and its time) and with it (the shortened path, "after"). Every path, before and after shortcutting, is
re-checked by the independent verifier (`verify.verify_path`); a run counts as a success only if both
pass.

Planners:

* ``rrt``: the paper's end-effector RRT with goal connection (the product default), max 20000 iterations;
* ``rrt-connect``: joint-space RRT-Connect, step 1 rad, 4 goal configurations, max 20000 iterations;
* ``rrt-star``: joint-space informed RRT*, step 0.5 rad, warm-started from RRT-Connect's path for the
  same seed (`planning.plan`), then a fixed budget of `--star-iterations` (default 1000) iterations,
  deterministic; its time is what the two take together;
* ``rrt-star@T``: the same with a wall-clock budget T equal to the paper RRT's median planning time on
  that scenario, measured just before in the same process (not deterministic: it shows what RRT* has
  when given the time the paper's planner needs).

Lengths: joint-space, the sum of |Δq|₂ over the edges [rad] (RRT*'s cost); end-effector, the polyline
through the nodes [m]. "≤ connect" counts the seeds where a planner's path (before shortcutting) is no
longer in joint space than RRT-Connect's for the same seed; "short ≤" the same after shortcutting.
"time ms" is the median over successful runs, "all ms" over every run (a failure at the time it took).
Everything is warm (compiled / cached kernels, one throw-away plan per planner) before timing.

    python benchmarks/suite/bench_planners.py [--seeds 50] [--star-iterations 1000] [--scenarios A.yaml ...]
                                        [--json FILE]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/: benchlib
from benchlib import machine_line, write_json

from spacearm_cli.core.kinematics import joint_positions_batch
from spacearm_cli.core.planning.joint_space import ee_path_length, joint_path_length
from spacearm_cli.core.planning.options import PlannerOptions
from spacearm_cli.core.planning.plan import plan
from spacearm_cli.core.types import PlanResult, Problem
from spacearm_cli.core.verify.path import verify_path
from spacearm_cli.core.warmup import warm_up
from spacearm_cli.scenario import load_scenario, planner_options

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_SCENARIOS = [ROOT / "scenarios" / "xie2020_case2.yaml"]


def _verified(problem: Problem, Q: np.ndarray) -> bool:
    P = joint_positions_batch(problem.chain.arrays, np.ascontiguousarray(Q))
    return verify_path(problem, Q, P).passed


def run(problem: Problem, options: PlannerOptions, seed: int, label: str) -> dict[str, Any]:
    """One plan without shortcutting (the planner's path and time) and one with it (`plan` with
    ``shortcut=True``, the same seed), reduced to a record; both paths verified independently.

    For the paper's RRT and RRT-Connect the second run's planner part is the first run exactly; a
    warm-started RRT* shortens RRT-Connect's path before it starts, so its second tree differs."""
    res: PlanResult = plan(problem, dataclasses.replace(options, shortcut=False), np.random.default_rng(seed))
    rec: dict[str, Any] = {
        "planner": label,
        "seed": seed,
        "status": res.status.value,
        "iterations": res.iterations,
        "first_solution_iteration": res.first_solution_iteration,
        "warm_start_iterations": res.warm_start_iterations,
        "tree_nodes": int(res.tree_q.shape[0]),
        "planning_s": res.planning_s,
        "time_limit_fired": res.time_limit_fired,
        "success": False,
    }
    if not res.status.success:
        return rec
    Q_before = res.tree_q[res.path]
    short = plan(problem, dataclasses.replace(options, shortcut=True), np.random.default_rng(seed))
    if not short.status.success or short.shortcut is None:
        return rec  # (a time-limited run can miss where the other found a path)
    sc = short.shortcut
    Q_after = short.tree_q[short.path]
    rec.update(
        success=_verified(problem, Q_before) and _verified(problem, Q_after),
        path_nodes=len(res.path),
        path_nodes_after=sc.nodes_after,
        joint_len=joint_path_length(Q_before),
        joint_len_after=sc.joint_length_after,
        ee_len=ee_path_length(problem, Q_before),
        ee_len_after=sc.ee_length_after,
        shortcut_s=sc.shortcut_s,
        never_longer=sc.joint_length_after <= sc.joint_length_before,
    )
    return rec


def summarize(records: list[dict[str, Any]], connect: dict[int, tuple[float, float]]) -> dict[str, Any]:
    """Medians over the successful runs (time also over all runs), and the seeds whose path is no longer
    than RRT-Connect's (`connect`: seed -> its lengths before and after shortcutting)."""
    ok = [r for r in records if r["success"]]

    def med(key: str) -> float | None:
        vals = [r[key] for r in ok if r.get(key) is not None]
        return float(np.median(vals)) if vals else None

    times = [r["planning_s"] for r in ok]
    return {
        "planner": records[0]["planner"],
        "runs": len(records),
        "successes": len(ok),
        "time_ms": float(np.median(times)) * 1e3 if times else None,
        "time_p95_ms": float(np.percentile(times, 95)) * 1e3 if times else None,
        "time_all_ms": float(np.median([r["planning_s"] for r in records])) * 1e3,
        "iterations": med("iterations"),
        "first_solution_iteration": med("first_solution_iteration"),
        "tree_nodes": med("tree_nodes"),
        "path_nodes": med("path_nodes"),
        "path_nodes_after": med("path_nodes_after"),
        "joint_len": med("joint_len"),
        "joint_len_after": med("joint_len_after"),
        "ee_len": med("ee_len"),
        "ee_len_after": med("ee_len_after"),
        "shortcut_ms": (med("shortcut_s") or 0.0) * 1e3 if ok else None,
        "never_longer": all(r["never_longer"] for r in ok),
        "no_longer_than_connect": sum(
            1 for r in ok if r["seed"] in connect and r["joint_len"] <= connect[r["seed"]][0] * (1 + 1e-12)
        ),
        "no_longer_than_connect_after": sum(
            1
            for r in ok
            if r["seed"] in connect and r["joint_len_after"] <= connect[r["seed"]][1] * (1 + 1e-12)
        ),
        "compared_with_connect": sum(1 for r in ok if r["seed"] in connect),
    }


def _f(v: float | None, fmt: str) -> str:
    return "—" if v is None else f"{v:{fmt}}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50)
    parser.add_argument("--star-iterations", type=int, default=1000)
    parser.add_argument("--scenarios", type=Path, nargs="*", default=DEFAULT_SCENARIOS)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    t_start = time.perf_counter()
    warm_up()
    print("spacearm planner comparison — " + machine_line())
    out: dict[str, Any] = {"seeds": args.seeds, "star_iterations": args.star_iterations, "scenarios": {}}
    for path in args.scenarios:
        loaded = load_scenario(path)
        problem = loaded.to_problem()
        if problem.mass is not None:
            print(
                f"\n{path.name}: free-floating base — joint-space planners do not apply (rrt only); skipped"
            )
            continue
        budgets = {"rrt": 20000, "rrt-connect": 20000, "rrt-star": args.star_iterations}
        settings = {
            name: dataclasses.replace(
                planner_options(loaded.scenario, name, shortcut=True), max_iterations=budget, time_limit=None
            )
            for name, budget in budgets.items()
        }
        for opts in settings.values():  # throw-away runs
            plan(problem, opts, np.random.default_rng(10**6))
        records: dict[str, list[dict[str, Any]]] = {}
        for label, opts in settings.items():
            records[label] = [run(problem, opts, s, label) for s in range(args.seeds)]
        paper_median = float(np.median([r["planning_s"] for r in records["rrt"] if r["success"]]))
        label_t = f"rrt-star@{paper_median * 1e3:.1f}ms"
        timed = dataclasses.replace(settings["rrt-star"], max_iterations=10**6, time_limit=paper_median)
        records[label_t] = [run(problem, timed, s, label_t) for s in range(args.seeds)]
        connect = {
            r["seed"]: (r["joint_len"], r["joint_len_after"]) for r in records["rrt-connect"] if r["success"]
        }
        summaries = {k: summarize(v, connect) for k, v in records.items()}
        paper = summaries["rrt"]
        print(
            f"\n{loaded.scenario.name} ({path.name}): seeds 0..{args.seeds - 1}, tolerance "
            f"{problem.tolerance:g} m; medians over successful runs (verified before and after shortcutting);"
            " 'all ms': the median over every run, a failure at the time it took"
        )
        head = (
            f"{'planner':<19}{'success':>8}{'time ms':>9}{'all ms':>8}{'p95 ms':>8}{'vs rrt':>8}{'iters':>7}"
            f"{'first':>7}{'nodes':>7}{'path':>6}{'q len rad':>11}{'→ short':>9}{'EE len m':>10}"
            f"{'→ short':>9}{'sc ms':>7}{'≤ connect':>11}{'short ≤':>9}"
        )
        print(head)
        print("-" * len(head))
        for s in summaries.values():
            ratio = None
            if s["time_ms"] is not None and paper["time_ms"]:
                ratio = s["time_ms"] / paper["time_ms"]
            print(
                f"{s['planner']:<19}{s['successes']:>4}/{s['runs']:<3}{_f(s['time_ms'], '.2f'):>9}"
                f"{_f(s['time_all_ms'], '.2f'):>8}{_f(s['time_p95_ms'], '.2f'):>8}{_f(ratio, '.3f'):>8}"
                f"{_f(s['iterations'], '.0f'):>7}"
                f"{_f(s['first_solution_iteration'], '.0f'):>7}{_f(s['tree_nodes'], '.0f'):>7}"
                f"{_f(s['path_nodes'], '.0f'):>6}{_f(s['joint_len'], '.3f'):>11}"
                f"{_f(s['joint_len_after'], '.3f'):>9}{_f(s['ee_len'], '.3f'):>10}"
                f"{_f(s['ee_len_after'], '.3f'):>9}{_f(s['shortcut_ms'], '.2f'):>7}"
                f"{s['no_longer_than_connect']:>6}/{s['compared_with_connect']:<4}"
                f"{s['no_longer_than_connect_after']:>5}/{s['compared_with_connect']:<3}"
            )
        never = all(s["never_longer"] for s in summaries.values())
        print(f"   shortcutting never lengthened a path: {never}")
        out["scenarios"][path.name] = {"summaries": summaries, "runs": records}
    print(f"\ntotal wall time {time.perf_counter() - t_start:.1f} s")
    if args.json:
        write_json(args.json, out)


if __name__ == "__main__":
    main()
