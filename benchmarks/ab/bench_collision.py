"""What self-collision, the body and the mixed shapes cost: Case 2 and the spacecraft-bus scene, measured in
one run against the code before they existed.

The baseline is the source tree of commit `BASELINE_COMMIT` (the last before self-collision, boxes,
capsules and the body), unpacked with `git archive` into a temporary folder; each tree plans in its own
worker process, the two taking turns round after round (`bench_against.py`). Measured:

1. Case 2 (`xie2020_case2.yaml`, the paper's RRT), median over `--seeds` seeds of each seed's fastest
   `planning_s` of `--repeat` plans, then the median over `--rounds` rounds: this tree with
   self-collision on (the default), this tree with it off (`arm.self_collision: false`), and the
   baseline; the target is a median <= 2.5 ms with self-collision on.
2. The spacecraft-bus scenes (fixed and free-floating base), this tree only (the baseline cannot read
   boxes or a body), planned in this process without the command's verification.

    python benchmarks/ab/bench_collision.py [--seeds 40] [--rounds 3] [--repeat 3] [--json FILE]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path
from typing import Any

import yaml
from bench_against import run_worker

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/: benchlib
from benchlib import machine_line, write_json

from spacearm_cli.core.types import Status
from spacearm_cli.runner import solve
from spacearm_cli.scenario import load_scenario, planner_options

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
BASELINE_COMMIT = "74e166a"
CASE2_TARGET_MS = 2.5


def baseline_tree(into: Path) -> Path | None:
    """The package at `BASELINE_COMMIT`, unpacked under `into` (None when git or the commit is missing)."""
    archive = into / "baseline.tar"
    try:
        subprocess.run(
            [
                "git",
                "-C",
                str(ROOT),
                "archive",
                "--format=tar",
                "-o",
                str(archive),
                BASELINE_COMMIT,
                "spacearm_cli",
            ],
            check=True,
            capture_output=True,
        )
    except (OSError, subprocess.CalledProcessError):
        return None
    with tarfile.open(archive) as tar:
        tar.extractall(into / "baseline", filter="data")
    return into / "baseline"


def without_self_collision(scenario: Path, into: Path) -> Path:
    """A copy of `scenario` with `arm.self_collision: false`."""
    doc = yaml.safe_load(scenario.read_text())
    doc["arm"]["self_collision"] = False
    out = into / f"{scenario.stem}_no_self.yaml"
    out.write_text(yaml.safe_dump(doc, sort_keys=False))
    return out


def medians(
    runs: dict[str, tuple[Path, Path]], seeds: list[int], rounds: int, repeat: int
) -> dict[str, dict[str, Any]]:
    """Per named (tree, scenario): the median over seeds of each seed's median over rounds [s], and the
    runs' statuses; the workers take turns, the order reversed every other round."""
    times: dict[str, dict[int, list[float]]] = {name: {s: [] for s in seeds} for name in runs}
    last: dict[str, dict[int, Any]] = {}
    names = list(runs)
    for r in range(rounds):
        for name in names if r % 2 == 0 else names[::-1]:
            tree, scenario = runs[name]
            last[name] = run_worker(tree, str(scenario), "scenario", seeds, repeat)
            for s in seeds:
                times[name][s].append(last[name][s]["planning_s"])
        print(f"  round {r + 1}/{rounds} done", flush=True)
    return {
        name: {
            "median_planning_ms": 1e3 * statistics.median(statistics.median(v) for v in times[name].values()),
            "success": sum(Status(last[name][s]["status"]).success for s in seeds),
            "iterations": {s: last[name][s]["iterations"] for s in seeds},
        }
        for name in runs
    }


def in_process(names: list[str], seeds: list[int], rounds: int, repeat: int) -> dict[str, dict[str, Any]]:
    """As `medians`, for this tree's planners called in this process (no verification: planning only)."""
    problems = {}
    for name in names:
        loaded = load_scenario(SCENARIOS / f"{name}.yaml")
        problems[name] = (loaded.to_problem(), planner_options(loaded.scenario))
        solve(*problems[name], 0)  # compiled for this scene's layout
    times: dict[str, dict[int, list[float]]] = {name: {s: [] for s in seeds} for name in names}
    success = {name: 0 for name in names}
    for _ in range(rounds):
        for name in names:
            for s in seeds:
                results = [solve(*problems[name], s) for _ in range(repeat)]
                times[name][s].append(min(r.planning_s for r in results))
                success[name] += results[0].status.success
    return {
        name: {
            "median_planning_ms": 1e3 * statistics.median(statistics.median(v) for v in times[name].values()),
            "success": success[name] // rounds,
        }
        for name in names
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=40)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--repeat", type=int, default=3, help="plans per seed and round (fastest counts)")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    seeds = list(range(args.seeds))
    case2 = SCENARIOS / "xie2020_case2.yaml"
    load_before = os.getloadavg()
    print("spacearm collision benchmark; " + machine_line())
    with tempfile.TemporaryDirectory() as tmp:
        base = baseline_tree(Path(tmp))
        runs = {
            "case2_self_on": (ROOT, case2),
            "case2_self_off": (ROOT, without_self_collision(case2, Path(tmp))),
        }
        if base is not None:
            runs["case2_baseline"] = (base, case2)
        else:
            print(f"  baseline {BASELINE_COMMIT} not available (no git or no such commit): no ratio")
        print(f"1. Case 2, the paper's RRT, {args.seeds} seeds, {args.rounds} rounds")
        case = medians(runs, seeds, args.rounds, args.repeat)
    print(f"2. the spacecraft-bus scenes, {args.seeds} seeds, {args.rounds} rounds, in this process")
    bus = in_process(["spacecraft_bus", "spacecraft_bus_free_floating"], seeds, args.rounds, args.repeat)
    load_after = os.getloadavg()
    print(
        f"\nload average before/after: {load_before[0]:.2f} / {load_after[0]:.2f} "
        "(2 cores; above 1, other jobs may inflate the times)"
    )
    for name, r in {**case, **bus}.items():
        print(f"{name:20s} median {r['median_planning_ms']:7.3f} ms   success {r['success']}/{args.seeds}")
    on = case["case2_self_on"]["median_planning_ms"]
    doc: dict[str, Any] = {
        "seeds": args.seeds,
        "rounds": args.rounds,
        "baseline_commit": BASELINE_COMMIT if base is not None else None,
        "runs": {**case, **bus},
        "case2_target_ms": CASE2_TARGET_MS,
        "case2_target_met": on <= CASE2_TARGET_MS,
        "loadavg": [load_before, load_after],
    }
    print(
        f"target: Case 2 median <= {CASE2_TARGET_MS} ms with self-collision on: {on:.3f} ms -> "
        f"{'met' if on <= CASE2_TARGET_MS else 'NOT met'}"
    )
    off = case["case2_self_off"]["median_planning_ms"]
    print(f"self-collision on / off, same run: {on / off:.3f}")
    if "case2_baseline" in case:
        old = case["case2_baseline"]["median_planning_ms"]
        doc["ratio_to_baseline"] = on / old
        doc["ratio_off_to_baseline"] = off / old
        print(
            f"this tree / {BASELINE_COMMIT}, same run: {on / old:.3f} (self-collision off: {off / old:.3f})"
        )
    write_json(args.json, doc)


if __name__ == "__main__":
    main()
