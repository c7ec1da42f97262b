"""Free-floating planning per planner, this checkout against a tree from before the body check, in one run.

For each free-floating scene and each planner, plans seeds 0..N-1 with both trees, in worker processes
that take turns round after round (`bench_against`'s scheme: a burst of load falls on both), each seed's
fastest `timing.planning_s` of the round counting. The baseline tree's planner grows obstacles by the old
empirical allowance and does not check the spacecraft's body against the obstacles; it refuses the
joint-space planners on a free-floating base. Every verified path of either tree is then checked by the
independent dense oracle (`tests/oracle_floating.py`: a pinocchio free-flyer and coal, at most 1 mm of
motion between samples): the table gives, per tree, the success rate, the median planning time (and the
ratio of this checkout's to the baseline's), how many of its verified paths the oracle finds colliding,
and this checkout's median least body clearance. Separately, in this process, what the body check costs
per edge on the scenes with a body near the structure: `floating.spacecraft.body_clear` against the edge's
integration (`base_edge_into`), on the edges of this checkout's paths.

    python benchmarks/ab/bench_free_floating.py BASELINE_TREE [--seeds 20] [--rounds 3] [--json OUT]

BASELINE_TREE: a folder holding a `spacearm_cli` package (e.g. `git worktree add /tmp/base 0fad659`).
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/: benchlib
from benchlib import machine_line, median_time, run_tree_worker, write_json

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT))

SCENES = (
    "xie2020_free_floating.yaml",
    "spacecraft_bus_free_floating.yaml",
    "servicer_cradle_free_floating.yaml",
    "panel_truss_free_floating.yaml",
)
PLANNERS = ("rrt", "rrt-connect", "rrt-star")

WORKER = r"""
import json, sys, tempfile
from pathlib import Path
from typer.testing import CliRunner
from spacearm_cli.cli import app

scenario, algorithm, seeds = sys.argv[1], sys.argv[2], [int(s) for s in sys.argv[3].split(",")]
runner = CliRunner()
out = {}
with tempfile.TemporaryDirectory() as tmp:
    for seed in seeds:
        args = ["plan", scenario, "--seed", str(seed), "--no-plots", "--trajectory", "none", "--out", tmp,
                "--algorithm", algorithm]
        result = runner.invoke(app, args)
        doc_path = Path(tmp) / "path.json"
        if not doc_path.exists():
            last = result.output.strip().splitlines()[-1] if result.output.strip() else ""
            out[seed] = {"refused": last, "doc": None}
            continue
        out[seed] = {"refused": None, "doc": json.loads(doc_path.read_text())}
        doc_path.unlink()
print(json.dumps(out))
"""


def run_worker(tree: Path, scenario: Path, algorithm: str, seeds: list[int]) -> dict[int, Any]:
    """One round: `seeds` plans of `scenario` with `algorithm`, by the spacearm of `tree` in a fresh
    process; per seed, its path.json document (or why it refused)."""
    return run_tree_worker(tree, WORKER, [str(scenario), algorithm, ",".join(map(str, seeds))])


def oracle_collides(problem: Any, doc: dict[str, Any]) -> bool:
    """The dense oracle's verdict on a plan's path."""
    from tests.oracle_floating import check_plan_document

    return bool(check_plan_document(doc, problem).collides)


def body_check_cost(scenario: Path, docs: list[dict[str, Any]]) -> dict[str, float] | None:
    """Median time [µs] of the body check and of the base's integration per edge, on the edges of the
    verified paths `docs` of `scenario` (this checkout's kernels, in this process)."""
    from spacearm_cli.core.floating.momentum import base_edge_into, edge_motion
    from spacearm_cli.core.floating.pose import edge_scene_of, scene_in_base_into
    from spacearm_cli.core.floating.spacecraft import body_clear
    from spacearm_cli.scenario import load_scenario

    problem = load_scenario(scenario).to_problem()
    if not len(problem.body) or not len(problem.obstacles):
        return None
    base, scene = problem.base_arrays(), problem.scene_arrays(1e-4, 100_000)
    grown, work, motion = edge_scene_of(scene), edge_scene_of(scene), edge_motion(base.rk4_steps)
    arm = problem.chain.arrays
    check, integrate = [], []
    for doc in docs[:5]:
        Q = np.radians([node["joints_deg"] for node in doc["path"]])
        B = np.array([[*node["base"]["quat_wxyz"], *node["base"]["position_m"]] for node in doc["path"]])
        for k in range(Q.shape[0] - 1):
            q0, q1, pose0 = Q[k], Q[k + 1], B[k]
            integrate.append(
                median_time(lambda q0=q0, q1=q1, p=pose0: base_edge_into(arm, base, q0, q1, p, motion), 20, 5)
            )
            scene_in_base_into(scene, motion, base.com, grown)
            check.append(median_time(lambda: body_clear(scene, grown, base, motion, work), 20, 5))
    if not check:
        return None
    return {
        "body_check_us": 1e6 * statistics.median(check),
        "integration_us": 1e6 * statistics.median(integrate),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("baseline", type=Path, help="source tree of the spacearm from before the body check")
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()
    from spacearm_cli.core.warmup import warm_up
    from spacearm_cli.scenario import load_scenario

    warm_up()
    trees = {"before": args.baseline.resolve(), "after": ROOT}
    seeds = list(range(args.seeds))
    print(machine_line())
    print(f"seeds 0..{args.seeds - 1}, {args.rounds} rounds; before: {trees['before']}")
    header = (
        "scene",
        "planner",
        "before: ok / ms / oracle-colliding",
        "after: ok / ms / ratio / colliding",
        "body [mm]",
    )
    print(" | ".join(header))
    rows = []
    for name in SCENES:
        scenario = ROOT / "scenarios" / name
        problem = load_scenario(scenario).to_problem()
        for planner in PLANNERS:
            best: dict[str, dict[int, float]] = {t: {s: np.inf for s in seeds} for t in trees}
            docs: dict[str, dict[int, Any]] = {}
            for r in range(args.rounds):
                for tree in list(trees) if r % 2 == 0 else list(trees)[::-1]:
                    docs[tree] = run_worker(trees[tree], scenario, planner, seeds)
                    for s, run in docs[tree].items():
                        if run["doc"] is not None:
                            best[tree][s] = min(best[tree][s], run["doc"]["timing"]["planning_s"])
            row: dict[str, Any] = {"scene": name, "planner": planner}
            for tree in trees:
                runs = [docs[tree][s] for s in seeds]
                verified = [run["doc"] for run in runs if run["doc"] is not None and run["doc"]["success"]]
                refused = all(run["doc"] is None for run in runs)
                times = [best[tree][s] for s in seeds if np.isfinite(best[tree][s])]
                row[tree] = {
                    "refused": refused,
                    "verified": len(verified),
                    "runs": len(runs),
                    "median_planning_ms": 1e3 * statistics.median(times) if times else None,
                    "oracle_colliding": sum(oracle_collides(problem, doc) for doc in verified),
                    "median_least_body_clearance_mm": (
                        1e3 * statistics.median(d["stats"]["min_body_clearance_m"] for d in verified)
                        if verified
                        and tree == "after"
                        and verified[0]["stats"].get("min_body_clearance_m") is not None
                        else None
                    ),
                }
            b, a = row["before"], row["after"]
            if b["median_planning_ms"] and a["median_planning_ms"]:
                row["ratio_after_to_before"] = a["median_planning_ms"] / b["median_planning_ms"]
            if planner == "rrt-connect":
                verified_after = [
                    docs["after"][s]["doc"]
                    for s in seeds
                    if docs["after"][s]["doc"] and docs["after"][s]["doc"]["success"]
                ]
                row["body_check_cost"] = body_check_cost(scenario, verified_after)
            rows.append(row)
            before = (
                "refused"
                if b["refused"]
                else f"{b['verified']}/{b['runs']} {b['median_planning_ms']:.2f} ms {b['oracle_colliding']}"
            )
            ratio = row.get("ratio_after_to_before")
            after = (
                f"{a['verified']}/{a['runs']} {a['median_planning_ms'] or float('nan'):.2f} ms"
                + (f" {ratio:.2f}x" if ratio else "")
                + f" {a['oracle_colliding']}"
            )
            body = a["median_least_body_clearance_mm"]
            print(
                f"{name} | {planner} | {before} | {after} | {'-' if body is None else f'{body:.1f}'}",
                flush=True,
            )
            if row.get("body_check_cost"):
                cost = row["body_check_cost"]
                check, integration = cost["body_check_us"], cost["integration_us"]
                print(f"    body check {check:.2f} µs per edge, integration {integration:.2f} µs")
    write_json(
        args.json, {"machine": machine_line(), "seeds": args.seeds, "rounds": args.rounds, "rows": rows}
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
