"""Planning time of this checkout against another source tree of spacearm, measured in the same run.

Each tree runs in its own worker process (PYTHONPATH pointing at it), driven through its command line
(`plan SCENARIO --seed S --no-plots`), so the two trees may differ in their Python API. The workers
take turns, round after round, so that a burst of load on the machine falls on both; each reports the
fastest `timing.planning_s` of each seed over `--repeat` plans in a row (the least disturbed by other
load). The result: per tree, the median over seeds of each seed's median over the rounds, and the ratio
of this checkout's median to the other tree's.

    python benchmarks/ab/bench_against.py BASELINE_TREE [--scenario FILE] [--algorithm A] [--seeds N]
                                       [--rounds R] [--repeat K] [--json OUT]

BASELINE_TREE is a folder holding a `spacearm_cli` package (e.g. `git worktree add /tmp/base <commit>`).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/: benchlib
from benchlib import machine_line, run_tree_worker

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]

WORKER = r"""
import json, sys, tempfile
from pathlib import Path
from typer.testing import CliRunner
from spacearm_cli.cli import app

scenario, algorithm = sys.argv[1], sys.argv[2]
seeds, repeat = [int(s) for s in sys.argv[3].split(",")], int(sys.argv[4])
runner = CliRunner()
out = {}
with tempfile.TemporaryDirectory() as tmp:
    for seed in seeds:
        args = ["plan", scenario, "--seed", str(seed), "--no-plots", "--trajectory", "none", "--out", tmp]
        if algorithm != "scenario":
            args += ["--algorithm", algorithm]
        times = []
        for _ in range(repeat):
            result = runner.invoke(app, args)
            doc = json.loads((Path(tmp) / "path.json").read_text())
            times.append(doc["timing"]["planning_s"])
        out[seed] = {"planning_s": min(times), "status": doc["status"],
                     "iterations": doc["stats"]["iterations"], "exit": result.exit_code}
print(json.dumps(out))
"""


def run_worker(tree: Path, scenario: str, algorithm: str, seeds: list[int], repeat: int) -> dict[str, Any]:
    """One round of `seeds` plans (each `repeat` times) with the spacearm of `tree`, in a fresh process."""
    return run_tree_worker(tree, WORKER, [scenario, algorithm, ",".join(map(str, seeds)), str(repeat)])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("baseline", type=Path, help="source tree of the other spacearm")
    parser.add_argument("--scenario", default=str(ROOT / "scenarios" / "xie2020_case2.yaml"))
    parser.add_argument("--algorithm", default="scenario", help="planner, or 'scenario' for the file's")
    parser.add_argument("--seeds", type=int, default=30)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--repeat", type=int, default=3, help="plans per seed and round (fastest counts)")
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()
    args.scenario = str(Path(args.scenario).resolve())
    seeds = list(range(args.seeds))
    trees = {"baseline": args.baseline.resolve(), "this": ROOT}
    times: dict[str, dict[int, list[float]]] = {name: {s: [] for s in seeds} for name in trees}
    runs: dict[str, dict[int, Any]] = {}
    print(machine_line())
    print(f"{args.scenario}, planner {args.algorithm}, seeds 0..{args.seeds - 1}, {args.rounds} rounds")
    for r in range(args.rounds):
        order = list(trees) if r % 2 == 0 else list(trees)[::-1]
        for name in order:
            result = run_worker(trees[name], args.scenario, args.algorithm, seeds, args.repeat)
            runs[name] = result
            for s in seeds:
                times[name][s].append(result[s]["planning_s"])
        print(f"round {r + 1}/{args.rounds} done", flush=True)
    same = all(
        runs["baseline"][s]["iterations"] == runs["this"][s]["iterations"]
        and runs["baseline"][s]["status"] == runs["this"][s]["status"]
        for s in seeds
    )
    medians = {name: statistics.median(statistics.median(v) for v in times[name].values()) for name in trees}
    ratio = medians["this"] / medians["baseline"]
    for name in trees:
        print(f"{name:9s} median planning time {medians[name] * 1e3:.3f} ms  ({trees[name]})")
    print(f"ratio this / baseline: {ratio:.3f}; same statuses and iterations on every seed: {same}")
    if args.json is not None:
        args.json.write_text(
            json.dumps(
                {
                    "machine": machine_line(),
                    "scenario": args.scenario,
                    "algorithm": args.algorithm,
                    "seeds": args.seeds,
                    "rounds": args.rounds,
                    "median_planning_s": medians,
                    "ratio": ratio,
                    "same_results": same,
                },
                indent=1,
            )
            + "\n"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
