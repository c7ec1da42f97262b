"""Soak test, run by hand: thousands of plans in one process, watching memory, crashes and the verifier.

Every shipped scenario (``scenarios/*.yaml``, or `--scenarios`) is paired with every planner of the
registry (`planning.registry.PLANNERS`) that can plan it (`PlannerSpec.validate`; the pairs it refuses,
joint-space planners on a free-floating base, are listed as skipped). The pairs are planned round-robin,
run k going to pair k mod P with seed ``--seed + k // P``, each through `runner.run_record` (plan, then
the independent re-verification of the path) with the scenario's options and a per-run wall-clock
limit (`--time-limit`, passed as ``planner_options(..., time_limit=...)``). The limit bounds the
planner only: re-verifying a free-floating path (re-integrating the base, certifying clearance) is
not limited and can take seconds.

Before the soak, the kernels are loaded (`warmup.warm_up`) and every pair plans `--warmup` throw-away
runs (other seeds), since numba compiles or loads a kernel on its first call with a given type; the
resident set size (RSS, current, from /proc/self/statm, after ``gc.collect()``) is then the start
figure. It is sampled again every `--every` runs and at the end; the growth is end - start in MB and
%, and the slope of a least-squares line through the samples (MB per 1000 runs) tells a steady leak
from a one-off step. The peak (``ru_maxrss``) is reported beside it.

Each run is one of:

* a success: a path found and independently verified (`RunRecord.success`);
* a verifier failure: the planner says it found a path (status ``exact_solution``) but the independent
  re-verification rejects it (``success`` false) -- must be 0; the run is re-planned once with the same
  seed to print the verifier's reasons (the same unless the time limit fired);
* an error: `run_record` raised (a bug); counted apart, with its traceback;
* otherwise no path: ``iteration_limit``, ``time_limit`` or ``invalid_goal`` (not a failure of the soak).

Per pair: runs, successes, statuses, the median planning time (`RunRecord.planning_s`) and the median
wall time of a whole run (planning and re-verification). Exit code 1 if there was a verifier failure or
an error, or the RSS grew by more than `--max-growth-mb`; 130 if interrupted (Ctrl-C; the runs done are
reported); else 0. `--max-minutes` stops the soak early after that much soak time (reported as such).

    nice -n 10 python benchmarks/reliability/soak.py [--runs 10000] [--time-limit 2] [--warmup 2]
                                         [--every 1000]
                                         [--max-growth-mb 50] [--max-minutes M] [--seed 0]
                                         [--scenarios A.yaml ...] [--json FILE]
"""

from __future__ import annotations

import argparse
import gc
import os
import platform
import resource
import statistics
import sys
import time
import traceback
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/: benchlib
from benchlib import machine_line, print_head, write_json

from spacearm_cli.core.planning.options import PlannerOptions
from spacearm_cli.core.planning.registry import PLANNERS, planner_spec
from spacearm_cli.core.types import Problem, Status
from spacearm_cli.core.warmup import warm_up
from spacearm_cli.errors import SpacearmError, UnsupportedProblemError
from spacearm_cli.report.records import RunRecord
from spacearm_cli.runner import error_record, run_record, solve, verify
from spacearm_cli.scenario import load_scenario, planner_options

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
WARMUP_SEED = 1_000_000  # warm-up runs use seeds from here, away from the soak's
PAGE_MB = os.sysconf("SC_PAGE_SIZE") / 2**20
MAX_SHOWN = 10  # verifier failures and errors printed in full


def rss_mb() -> float:
    """The current resident set size [MB] (/proc/self/statm; the peak where there is no /proc)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * PAGE_MB
    except OSError:
        return peak_rss_mb()


def peak_rss_mb() -> float:
    """The peak resident set size so far [MB] (``ru_maxrss``, KiB on Linux)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


@dataclass(slots=True)
class Pair:
    """One (scenario, planner) the soak plans, and what its runs gave."""

    scenario: str
    planner: str
    problem: Problem
    options: PlannerOptions
    runs: int = 0
    successes: int = 0
    verifier_failures: int = 0
    errors: int = 0
    statuses: Counter[str] = field(default_factory=Counter)
    planning_s: list[float] = field(default_factory=list)
    run_s: list[float] = field(default_factory=list)

    @property
    def label(self) -> str:
        return f"{self.scenario} [{self.planner}]"

    def summary(self) -> dict[str, Any]:
        return {
            "scenario": self.scenario,
            "planner": self.planner,
            "runs": self.runs,
            "successes": self.successes,
            "success_rate": self.successes / self.runs if self.runs else None,
            "verifier_failures": self.verifier_failures,
            "errors": self.errors,
            "statuses": dict(self.statuses),
            "median_planning_s": statistics.median(self.planning_s) if self.planning_s else None,
            "median_run_s": statistics.median(self.run_s) if self.run_s else None,
            "max_run_s": max(self.run_s) if self.run_s else None,
            "total_run_s": sum(self.run_s),
        }


def pairs_of(files: list[Path], time_limit: float) -> tuple[list[Pair], list[dict[str, str]]]:
    """Every (scenario, planner) that `validate` accepts, and the refused ones with the reason."""
    pairs, skipped = [], []
    for path in files:
        loaded = load_scenario(path)
        problem = loaded.to_problem()
        for name in PLANNERS:
            try:
                options = planner_options(loaded.scenario, name, time_limit=time_limit)
                planner_spec(name).validate(problem, options)
            except (UnsupportedProblemError, SpacearmError) as exc:
                skipped.append({"scenario": path.stem, "planner": name, "reason": str(exc)})
                continue
            pairs.append(Pair(path.stem, name, problem, options))
    return pairs, skipped


def one_run(pair: Pair, seed: int) -> tuple[RunRecord, float, str | None]:
    """`run_record` of `pair` with `seed`: (record, wall time of the run [s], traceback if it raised)."""
    t0 = time.perf_counter()
    try:
        record = run_record(pair.problem, pair.options, seed)
    except Exception as exc:  # a bug: counted, and the soak goes on
        tb = traceback.format_exc()
        return error_record(pair.problem, pair.options, seed, f"{type(exc).__name__}: {exc}"), 0.0, tb
    return record, time.perf_counter() - t0, None


def verifier_reasons(pair: Pair, seed: int) -> list[str]:
    """Re-plan a verifier failure with the same seed and return the verifier's reasons."""
    try:
        result = solve(pair.problem, pair.options, seed)
        verification = verify(pair.problem, result, result.found_path(pair.problem))
    except Exception as exc:  # only a diagnosis: the failure is counted either way
        return [f"re-run raised {type(exc).__name__}: {exc}"]
    if verification is None:
        return [f"re-run found no path ({result.status.value}): the time limit probably fired"]
    return list(verification.failures) or ["re-run passed the verification (time limit fired?)"]


def slope_per_1000(samples: list[dict[str, float]]) -> float | None:
    """Least-squares slope of RSS against runs over the samples [MB per 1000 runs]."""
    if len(samples) < 3:
        return None
    x = np.array([s["runs"] for s in samples], dtype=np.float64)
    y = np.array([s["rss_mb"] for s in samples], dtype=np.float64)
    if np.ptp(x) == 0:
        return None
    return float(np.polyfit(x, y, 1)[0] * 1000)


def fmt_statuses(statuses: Counter[str]) -> str:
    short = {
        Status.EXACT_SOLUTION.value: "exact",
        Status.ITERATION_LIMIT.value: "iter",
        Status.TIME_LIMIT.value: "time",
        Status.INVALID_GOAL.value: "goal",
    }
    return " ".join(f"{short.get(k, k)} {v}" for k, v in sorted(statuses.items(), key=lambda kv: -kv[1]))


def print_table(pairs: list[Pair]) -> None:
    head = (
        f"{'scenario':<30}{'planner':<13}{'runs':>6}{'ok':>6}{'ok %':>7}{'vfail':>6}{'err':>5}"
        f"{'plan ms':>9}{'run s':>8}{'max s':>8}{'total s':>9}  statuses"
    )
    print_head(head)
    for p in pairs:
        s = p.summary()
        rate = f"{100 * s['success_rate']:.1f}" if s["success_rate"] is not None else "—"
        plan = f"{1e3 * s['median_planning_s']:.1f}" if s["median_planning_s"] is not None else "—"
        run = f"{s['median_run_s']:.3f}" if s["median_run_s"] is not None else "—"
        mx = f"{s['max_run_s']:.2f}" if s["max_run_s"] is not None else "—"
        print(
            f"{p.scenario:<30}{p.planner:<13}{p.runs:>6}{p.successes:>6}{rate:>7}{p.verifier_failures:>6}"
            f"{p.errors:>5}{plan:>9}{run:>8}{mx:>8}{s['total_run_s']:>9.1f}  {fmt_statuses(p.statuses)}"
        )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=10_000, help="runs in all (default 10000)")
    parser.add_argument("--time-limit", type=float, default=2.0, help="per-run planning limit [s] (2)")
    parser.add_argument("--warmup", type=int, default=2, help="throw-away runs per pair first (2)")
    parser.add_argument("--every", type=int, default=1000, help="progress line and RSS sample (1000)")
    parser.add_argument("--max-growth-mb", type=float, default=50.0, help="RSS growth that fails (50)")
    parser.add_argument("--max-minutes", type=float, default=None, help="stop the soak after this long")
    parser.add_argument("--seed", type=int, default=0, help="first seed of every pair (0)")
    parser.add_argument("--scenarios", type=Path, nargs="+", help="scenario files (default: scenarios/)")
    parser.add_argument("--json", type=Path, help="also write the figures here")
    args = parser.parse_args()

    t_start = time.perf_counter()
    files = sorted(args.scenarios or SCENARIOS.glob("*.yaml"))
    pairs, skipped = pairs_of(files, args.time_limit)
    if not pairs:
        parser.error("no (scenario, planner) pair to plan")
    print("spacearm soak test — " + machine_line())
    print(
        f"{len(files)} scenarios, {len(pairs)} (scenario, planner) pairs ({len(skipped)} refused by "
        f"validate), {args.runs} runs round-robin, time limit {args.time_limit:g} s per run, "
        f"pid {os.getpid()}"
    )
    for s in skipped:
        print(f"   skipped {s['scenario']} [{s['planner']}]: {s['reason'][:90]}")

    rss_import = rss_mb()
    warm_s = warm_up()
    t0 = time.perf_counter()
    for pair in pairs:
        for k in range(args.warmup):
            one_run(pair, WARMUP_SEED + k)
    warm_runs_s = time.perf_counter() - t0
    gc.collect()
    rss_start = rss_mb()
    print(
        f"RSS after import {rss_import:.1f} MB; warm-up: kernels {warm_s:.1f} s, {args.warmup} runs per "
        f"pair {warm_runs_s:.1f} s; RSS at start {rss_start:.1f} MB (peak {peak_rss_mb():.1f} MB)"
    )

    samples = [{"runs": 0, "rss_mb": rss_start, "elapsed_s": 0.0}]
    shown_failures: list[dict[str, Any]] = []
    shown_errors: list[dict[str, Any]] = []
    done, interrupted, stopped_early = 0, False, False
    soak_t0 = time.perf_counter()
    try:
        for k in range(args.runs):
            if args.max_minutes is not None and time.perf_counter() - soak_t0 > 60 * args.max_minutes:
                stopped_early = True
                break
            pair = pairs[k % len(pairs)]
            seed = args.seed + k // len(pairs)
            record, run_s, tb = one_run(pair, seed)
            pair.runs += 1
            pair.statuses[record.status] += 1
            if tb is not None:
                pair.errors += 1
                if len(shown_errors) < MAX_SHOWN:
                    shown_errors.append({"pair": pair.label, "seed": seed, "traceback": tb})
                print(f"!! ERROR {pair.label} seed {seed}: {record.error}", flush=True)
            else:
                pair.planning_s.append(record.planning_s)
                pair.run_s.append(run_s)
                if record.success:
                    pair.successes += 1
                elif record.status == Status.EXACT_SOLUTION.value:
                    pair.verifier_failures += 1
                    reasons = verifier_reasons(pair, seed)
                    if len(shown_failures) < MAX_SHOWN:
                        shown_failures.append({"pair": pair.label, "seed": seed, "reasons": reasons})
                    print(f"!! VERIFIER FAILURE {pair.label} seed {seed}: {reasons}", flush=True)
            done = k + 1
            if done % args.every == 0 and done < args.runs:
                gc.collect()
                elapsed = time.perf_counter() - soak_t0
                now = rss_mb()
                samples.append({"runs": done, "rss_mb": now, "elapsed_s": elapsed})
                vf = sum(p.verifier_failures for p in pairs)
                err = sum(p.errors for p in pairs)
                ok = sum(p.successes for p in pairs)
                eta = elapsed / done * (args.runs - done)
                print(
                    f"[{done:>6}/{args.runs}] {elapsed:7.0f} s ({1e3 * elapsed / done:.0f} ms/run, "
                    f"ETA {eta / 60:.0f} min)  RSS {now:.1f} MB ({now - rss_start:+.1f})  "
                    f"ok {ok}  verifier failures {vf}  errors {err}",
                    flush=True,
                )
    except KeyboardInterrupt:
        interrupted = True
    soak_s = time.perf_counter() - soak_t0
    gc.collect()
    rss_end = rss_mb()
    samples.append({"runs": done, "rss_mb": rss_end, "elapsed_s": soak_s})
    growth = rss_end - rss_start
    slope = slope_per_1000(samples)
    wall = time.perf_counter() - t_start

    verifier_failures = sum(p.verifier_failures for p in pairs)
    errors = sum(p.errors for p in pairs)
    successes = sum(p.successes for p in pairs)
    statuses: Counter[str] = Counter()
    for p in pairs:
        statuses.update(p.statuses)

    print()
    print_table(pairs)
    print()
    if interrupted or stopped_early:
        why = "interrupted" if interrupted else f"stopped after --max-minutes {args.max_minutes:g}"
        print(f"!! {why}: {done} of {args.runs} runs done")
    print(f"runs {done}, successes {successes}, statuses: {fmt_statuses(statuses)}")
    print(f"verifier failures {verifier_failures}, errors {errors}")
    for f in shown_failures:
        print(f"   verifier failure {f['pair']} seed {f['seed']}: {'; '.join(f['reasons'])}")
    for e in shown_errors:
        print(f"   error {e['pair']} seed {e['seed']}:\n{e['traceback']}")
    print(
        f"RSS start {rss_start:.1f} MB, end {rss_end:.1f} MB, growth {growth:+.1f} MB "
        f"({100 * growth / rss_start:+.1f} %), slope "
        f"{'—' if slope is None else f'{slope:+.2f} MB / 1000 runs'}, peak {peak_rss_mb():.1f} MB "
        f"(limit +{args.max_growth_mb:g} MB)"
    )
    print(
        f"soak {soak_s:.1f} s ({1e3 * soak_s / max(done, 1):.0f} ms/run), total wall time {wall:.1f} s "
        f"(warm-up {warm_s + warm_runs_s:.1f} s)"
    )
    failed = verifier_failures > 0 or errors > 0 or growth > args.max_growth_mb
    code = 130 if interrupted else 1 if failed else 0
    print("FAIL" if failed else "PASS", f"(exit code {code})")

    write_json(
        args.json,
        {
            "machine": {
                "processor": platform.processor() or platform.machine(),
                "cpu_count": os.cpu_count(),
                "python": platform.python_version(),
                "numpy": np.__version__,
                "line": machine_line(),
            },
            "settings": {
                "runs_requested": args.runs,
                "time_limit_s": args.time_limit,
                "warmup_runs_per_pair": args.warmup,
                "every": args.every,
                "max_growth_mb": args.max_growth_mb,
                "max_minutes": args.max_minutes,
                "first_seed": args.seed,
                "scenarios": [str(f) for f in files],
            },
            "runs": done,
            "interrupted": interrupted,
            "stopped_early": stopped_early,
            "successes": successes,
            "statuses": dict(statuses),
            "verifier_failures": verifier_failures,
            "errors": errors,
            "verifier_failure_examples": shown_failures,
            "error_examples": shown_errors,
            "rss": {
                "after_import_mb": rss_import,
                "start_mb": rss_start,
                "end_mb": rss_end,
                "growth_mb": growth,
                "growth_pct": 100 * growth / rss_start,
                "slope_mb_per_1000_runs": slope,
                "peak_mb": peak_rss_mb(),
                "samples": samples,
            },
            "pairs": [p.summary() for p in pairs],
            "skipped": skipped,
            "warmup_s": warm_s + warm_runs_s,
            "soak_s": soak_s,
            "wall_s": wall,
            "exit_code": code,
        },
    )
    return code


if __name__ == "__main__":
    raise SystemExit(main())
