"""End to end: wall time of `spacearm plan scenarios/xie2020_case2.yaml --no-plots` as a fresh process.

Each run is a new interpreter started with `subprocess` (import, scenario loading, loading the
compiled kernels from numba's cache, planning, verification, writing path.json), timed from outside.

- cold: `NUMBA_CACHE_DIR` points at an empty temporary folder, so the first run compiles every kernel
  (what a user's very first run pays); a second run with the same folder must load the cache (its time
  drops: that is the check that cached compiles survive between processes);
- warm: the ordinary cache (the one `make test` / earlier runs filled), median of `--runs` runs after
  one throw-away run.

    python benchmarks/suite/bench_e2e.py [--runs 7] [--json FILE]
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/: benchlib
from benchlib import machine_line, write_json

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "xie2020_case2.yaml"
TARGET_S = 1.0


def spacearm_command() -> list[str]:
    """The installed `spacearm` script of this interpreter's environment, else `python -m spacearm_cli`."""
    exe = Path(sys.executable).with_name("spacearm")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "spacearm_cli"]


def run_plan(out: Path, env: dict[str, str]) -> float:
    """Wall time of one `spacearm plan ... --no-plots --out out` [s]; fails loudly if the command does."""
    cmd = [*spacearm_command(), "plan", str(SCENARIO), "--no-plots", "--out", str(out)]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} exited {proc.returncode}:\n{proc.stdout}\n{proc.stderr}")
    if not (out / "path.json").exists():
        raise SystemExit(f"{' '.join(cmd)} wrote no path.json")
    return wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7, help="warm runs (median)")
    parser.add_argument("--json", type=Path, help="also write the records here")
    args = parser.parse_args()

    tmp = Path(tempfile.mkdtemp(prefix="spacearm-e2e-"))
    try:
        load_before = os.getloadavg()
        env = dict(os.environ)
        env.pop("NUMBA_CACHE_DIR", None)
        run_plan(tmp / "throwaway", env)  # fills / loads the ordinary cache
        warm = [run_plan(tmp / f"warm{k}", env) for k in range(args.runs)]
        cache = tmp / "numba-cache"
        cache.mkdir()
        cold_env = {**env, "NUMBA_CACHE_DIR": str(cache)}
        cold = run_plan(tmp / "cold", cold_env)
        cache_files = sum(1 for _ in cache.rglob("*.nbi"))
        second = run_plan(tmp / "second", cold_env)
        load_after = os.getloadavg()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    median = statistics.median(warm)
    rec = {
        "command": "spacearm plan scenarios/xie2020_case2.yaml --no-plots --out <tmp>",
        "warm_runs_s": warm,
        "warm_median_s": median,
        "warm_min_s": min(warm),
        "cold_first_run_s": cold,
        "cold_cache_index_files": cache_files,
        "second_run_same_cache_s": second,
        "cache_survives": second < 0.5 * cold,
        "target_s": TARGET_S,
        "met": median <= TARGET_S,
        "loadavg": [load_before, load_after],
    }
    print(
        "End to end, `spacearm plan scenarios/xie2020_case2.yaml --no-plots` in a fresh process; "
        + machine_line()
    )
    print(
        f"load average before/after: {load_before[0]:.2f} / {load_after[0]:.2f} "
        "(2 cores; above 1, other jobs may inflate the times)"
    )
    print(f"warm (cached kernels): median {median:.3f} s over {args.runs} runs (min {min(warm):.3f} s)")
    print(f"cold (empty NUMBA_CACHE_DIR): first run {cold:.2f} s, compiling {cache_files} cache entries")
    print(
        f"second run on that cache: {second:.3f} s -> cached compiles "
        f"{'survive' if rec['cache_survives'] else 'DO NOT survive'} between processes"
    )
    print(f"target: warm <= {TARGET_S:g} s wall -> {'met' if rec['met'] else 'NOT met'}")
    if args.json:
        write_json(args.json, rec)


if __name__ == "__main__":
    main()
