"""First use: the kernels' cold compile per group, its peak memory, and the warm start-up, this checkout
against another tree of spacearm in the same run.

Every measurement runs in a fresh process with the tree first on the path. With an empty numba cache
(`NUMBA_CACHE_DIR`, a new folder per measurement):

- the whole warm-up in one process (`core.warmup.warm_up()`): wall time, peak resident memory, and per
  kernel group where the tree has groups (this checkout's `warm_up(on_group=...)`);
- `spacearm warm-up` as the command runs it (its groups in parallel processes, one per CPU up to 4),
  where the tree has that (`core/jit.py`'s cache lock): wall time and the largest process's peak;
- `spacearm plan xie2020_case2 --no-plots` without a warm-up: wall time, peak memory, and the plan's
  `timing.planning_s` and (where the tree reports it) `timing.compile_s`.

Then, with the cache warm: `spacearm plan xie2020_case2 --no-plots` and `spacearm --help`, `--runs`
processes each (medians). The two trees take turns at every step, so a burst of load falls on both.

    python benchmarks/ab/bench_compile.py [--baseline TREE | --baseline-commit REV] [--runs 5] [--json OUT]

TREE: a folder holding a `spacearm_cli` package (e.g. `git worktree add /tmp/base <commit>`); REV: a
commit of this repository, checked out for the run in a temporary worktree (`run_all.py` passes the
commit before the compile-time work, 408c9ae); with neither, only this checkout is measured.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/: benchlib
from benchlib import machine_line, write_json

ROOT = Path(__file__).resolve().parents[2]

# Prints one JSON line: the warm-up's seconds, and per group where the tree has groups.
WARM_UP = r"""
import json, time
from spacearm_cli.core import warmup
groups = {}
t0 = time.perf_counter()
if hasattr(warmup, "GROUPS"):
    warmup.warm_up(on_group=lambda name, s: groups.__setitem__(name, s))
else:
    warmup.warm_up()
print(json.dumps({"seconds": time.perf_counter() - t0, "groups": groups}))
"""

CLI = [sys.executable, "-m", "spacearm_cli"]


def _run(tree: Path, argv: list[str], cache: Path) -> tuple[float, subprocess.CompletedProcess[str]]:
    """Run `argv` with `tree`'s spacearm and numba cache `cache`: (wall [s], the process)."""
    env = {**os.environ, "PYTHONPATH": str(tree), "NUMBA_CACHE_DIR": str(cache)}
    t0 = time.perf_counter()
    done = subprocess.run(argv, env=env, cwd=tree, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    if done.returncode not in (0, 1):
        raise RuntimeError(f"{argv} in {tree} exited {done.returncode}: {done.stderr[-2000:]}")
    return wall, done


def _peak_of(
    argv: list[str], tree: Path, cache: Path
) -> tuple[float, float, subprocess.CompletedProcess[str]]:
    """`_run` with the peak resident memory [MB] of `argv`'s process: a wrapper process runs it and
    reports its children's peak (`ru_maxrss`), which is that one process's."""
    wrapper = (
        "import resource, subprocess, sys, json; "
        "p = subprocess.run(sys.argv[1:], capture_output=True, text=True); "
        "sys.stdout.write(p.stdout); sys.stderr.write(p.stderr); "
        "print(json.dumps({'peak_mb': resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024, "
        "'code': p.returncode}))"
    )
    wall, done = _run(tree, [sys.executable, "-c", wrapper, *argv], cache)
    info = json.loads(done.stdout.strip().splitlines()[-1])
    if info["code"] not in (0, 1):
        raise RuntimeError(f"{argv} in {tree} exited {info['code']}: {done.stderr[-2000:]}")
    return wall, float(info["peak_mb"]), done


def cold_warm_up(tree: Path) -> dict[str, Any]:
    """The whole warm-up from an empty cache."""
    with tempfile.TemporaryDirectory() as cache:
        wall, peak, done = _peak_of([sys.executable, "-c", WARM_UP], tree, Path(cache))
    doc = json.loads(done.stdout.strip().splitlines()[-2])
    return {"wall_s": wall, "peak_rss_mb": peak, "warm_up_s": doc["seconds"], "groups_s": doc["groups"]}


def cold_warm_up_command(tree: Path) -> dict[str, Any] | None:
    """`spacearm warm-up` from an empty cache (None for a tree without its parallel processes)."""
    if not (tree / "spacearm_cli" / "core" / "jit.py").exists():
        return None
    with tempfile.TemporaryDirectory() as cache:
        wall, peak, done = _peak_of([*CLI, "warm-up"], tree, Path(cache))
    return {"wall_s": wall, "peak_rss_mb": peak, "summary": done.stderr.strip().splitlines()[-1]}


def cold_plan(tree: Path) -> dict[str, Any]:
    """`plan xie2020_case2 --no-plots` from an empty cache, no warm-up first."""
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as out:
        argv = [*CLI, "plan", "xie2020_case2", "--no-plots", "--seed", "1", "--out", out]
        wall, peak, _ = _peak_of(argv, tree, Path(cache))
        timing = json.loads((Path(out) / "path.json").read_text())["timing"]
    return {
        "wall_s": wall,
        "peak_rss_mb": peak,
        "planning_s": timing["planning_s"],
        "compile_s": timing.get("compile_s"),
    }


def warm_runs(tree: Path, runs: int) -> dict[str, Any]:
    """Medians over `runs` processes of a warm plan and of `--help` (a cache filled first)."""
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as out:
        plan = [*CLI, "plan", "xie2020_case2", "--no-plots", "--seed", "1", "--out", out]
        _run(tree, plan, Path(cache))  # fills the cache
        plans = [_run(tree, plan, Path(cache))[0] for _ in range(runs)]
        helps = [_run(tree, [*CLI, "--help"], Path(cache))[0] for _ in range(runs)]
        timing = json.loads((Path(out) / "path.json").read_text())["timing"]
    return {
        "plan_s": statistics.median(plans),
        "help_s": statistics.median(helps),
        "planning_s": timing["planning_s"],
        "compile_s": timing.get("compile_s"),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", type=Path, default=None, help="another source tree of spacearm")
    parser.add_argument("--baseline-commit", default=None, help="a commit to check out as the baseline tree")
    parser.add_argument("--runs", type=int, default=5, help="processes per warm measurement")
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()
    if args.baseline_commit is None:
        return measure(args.baseline.resolve() if args.baseline else None, args.runs, args.json)
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "baseline"
        subprocess.run(
            ["git", "worktree", "add", "--detach", str(tree), args.baseline_commit], cwd=ROOT, check=True
        )
        try:
            return measure(tree, args.runs, args.json)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT, check=False)


def measure(baseline: Path | None, runs: int, json_out: Path | None) -> int:
    """Every measurement, for this checkout and `baseline` in turns; the document to `json_out`."""
    trees = {"this": ROOT, **({"baseline": baseline} if baseline else {})}
    print(machine_line())
    results: dict[str, dict[str, Any]] = {name: {} for name in trees}
    steps = (
        ("cold_warm_up", cold_warm_up),
        ("cold_warm_up_command", cold_warm_up_command),
        ("cold_plan", cold_plan),
    )
    for step, fn in steps:
        for name, tree in trees.items():
            results[name][step] = fn(tree)
            r = results[name][step]
            if r is None:
                continue
            print(f"{step} {name}: {r['wall_s']:.1f} s wall, peak {r['peak_rss_mb']:.0f} MB", flush=True)
            for group, seconds in r.get("groups_s", {}).items():
                print(f"    {group}: {seconds:.1f} s")
            if step == "cold_plan":
                print(f"    planning_s {r['planning_s'] * 1e3:.1f} ms, compile_s {r['compile_s']}")
    for name, tree in trees.items():
        results[name]["warm"] = r = warm_runs(tree, runs)
        print(f"warm {name}: plan {r['plan_s']:.2f} s, --help {r['help_s']:.2f} s (medians of {runs})")
    if "baseline" in results:
        for step in ("cold_warm_up", "cold_plan"):
            ratio = results["this"][step]["wall_s"] / results["baseline"][step]["wall_s"]
            print(f"{step}: this / baseline {ratio:.2f}")
    write_json(json_out, {"machine": machine_line(), "runs": runs, "results": results})
    return 0


if __name__ == "__main__":
    sys.exit(main())
