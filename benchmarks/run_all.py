"""Run every benchmark script, collect their JSON into `benchmarks/results.json`, judge the targets.

Each script runs in its own process (`python benchmarks/<script>.py --json <tmp>/<name>.json`, its
output passed through), one after the other. `results.json` holds the machine line, the time stamp, the
load average before and after, each script's exit code, wall time and JSON (lists of more than 30
per-run records left out, to keep the file readable; each script's own `--json` keeps them), and the
targets: name, target, measured, baseline and ratio where there is one, met (true / false, or
"skipped" when the baseline's package is not installed). A target that is missed is reported, not
an error; the exit code is 1 only if a script failed.

    python benchmarks/run_all.py [--quick] [--only NAME ...] [--update] [--out FILE]

`--only` re-runs some scripts and keeps the other scripts' results already in the output file (each
script's entry records its own load average in its JSON).
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from benchlib import machine_line

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
# The planners' comparison runs on the paper's scenarios and the shipped suite (fixed base: the joint-space
# planners' domain); `--quick` keeps bench_planners' default, Case 2.
PLANNER_SCENES = [
    str(ROOT / "scenarios" / f"{name}.yaml")
    for name in (
        "xie2020_case1",
        "xie2020_case2",
        "cluttered",
        "narrow_passage",
        "behind_obstacle",
        "ten_joint",
    )
]
# name -> (full-run arguments, --quick arguments)
SCRIPTS: dict[str, tuple[list[str], list[str]]] = {
    "bench_kernels": ([], []),
    "bench_nearest": ([], ["--repeat", "2"]),
    "bench_plan": ([], ["--seeds", "5"]),
    "bench_floating": ([], ["--seeds", "5"]),
    "bench_planners": (["--scenarios", *PLANNER_SCENES], ["--seeds", "5"]),
    "bench_ik_baselines": ([], ["--targets", "200"]),
    "bench_ompl": ([], ["--seeds", "20", "--ompl-runs", "10"]),
    "bench_scaling": ([], ["--quick"]),
    "bench_collision": ([], ["--seeds", "10", "--rounds", "1"]),
    "bench_e2e": ([], ["--runs", "3"]),
    "bench_cli": ([], ["--runs", "3"]),
    "bench_compile": (["--baseline-commit", "408c9ae"], ["--runs", "2"]),
    "bench_verify": ([], ["--seeds", "2"]),
    "bench_rrt_star": ([], ["--seeds", "5"]),
    "bench_batch": ([], ["--quick"]),
    "bench_peers": (
        ["--peers", "pyroboplan"],
        ["--peers", "pyroboplan", "--runs", "5", "--pyroboplan-runs", "2"],
    ),
    "bench_peers_mplib": (["--peers", "mplib"], ["--peers", "mplib", "--runs", "5"]),
    "profile_rrt": ([], ["--seeds", "20"]),
}
# Scripts run by another interpreter, named by an environment variable (skipped when it is not set), with
# a numba cache of their own: MPlib needs numpy < 2 and so a venv of its own (`make bench` builds it).
INTERPRETERS = {"bench_peers_mplib": ("SPACEARM_MPLIB_PYTHON", "bench_peers")}
# Scripts that draw figures: they get `--png-dir` (out/bench/, or benchmarks/ with --update).
PLOTTING = ("bench_scaling", "bench_batch")


def _slim(x: Any) -> Any:
    """`x` with lists of more than 30 dicts dropped (per-run records), recursively."""
    if isinstance(x, dict):
        out = {}
        for k, v in x.items():
            if isinstance(v, list) and len(v) > 30 and all(isinstance(e, dict) for e in v):
                out[k] = f"<{len(v)} records left out; run the script with --json for them>"
            else:
                out[k] = _slim(v)
        return out
    if isinstance(x, list):
        return [_slim(v) for v in x]
    return x


def _get(doc: dict[str, Any], *path: Any) -> Any:
    for p in path:
        if doc is None:
            return None
        try:
            doc = doc[p]
        except (KeyError, IndexError, TypeError):
            return None
    return doc


def target(name: str, goal: str, measured: Any, unit: str, met: bool | None, **extra: Any) -> dict[str, Any]:
    """One target row; `met` None means not measurable here (missing script output or baseline)."""
    if measured is None:
        met_value: bool | str = "skipped"
    elif met is None:
        met_value = "skipped"
    else:
        met_value = bool(met)
    return {"name": name, "target": goal, "measured": measured, "unit": unit, "met": met_value, **extra}


def judge(res: dict[str, Any]) -> list[dict[str, Any]]:
    """The performance targets, from the scripts' JSON."""
    rows = []
    fab = _get(res, "bench_plan", "fabrik_operation")
    us = _get(fab, "compiled_loop_us")
    rows.append(
        target(
            "FABRIK operation (paper arm, compiled loop)",
            "<= 1 µs",
            us,
            "µs",
            None if us is None else us <= 1.0,
            baseline=_get(fab, "numpy_us"),
            baseline_name="plain-numpy port, same run",
            ratio=None if us is None or _get(fab, "numpy_us") is None else _get(fab, "numpy_us") / us,
        )
    )
    ik = _get(res, "bench_ik_baselines")
    rtb_rows = _get(ik, "rtb", "status") == "measured"
    for r in _get(ik, "rows") or []:
        if not r["solver"].startswith("spacearm"):
            continue
        solver = r["solver"].split()[1]
        rows.append(
            target(
                f"IK {solver}: success on 1000 random targets (1e-4 m)",
                ">= 99.5 %",
                r["success_rate"],
                "fraction",
                r["success_rate"] >= 0.995,
            )
        )
        rows.append(
            target(
                f"IK {solver}: median per solve (from Python)",
                "<= 20 µs",
                r["median_us"],
                "µs",
                r["median_us"] <= 20.0,
                batch_mean_us=r["batch_mean_us"],
            )
        )
        ratio = r.get("ratio_rtb_over_spacearm")
        rtb = [b for b in _get(ik, "rows") if b["solver"].endswith("joint_limits=False")]
        rtb_med = rtb[0]["median_us"] if rtb_rows and rtb else None
        rows.append(
            target(
                f"IK {solver}: speed-up over RTB ets().ik_LM",
                ">= 4x",
                ratio,
                "x",
                None if ratio is None else ratio >= 4.0,
                baseline=rtb_med,
                baseline_name="RTB ik_LM median µs, same targets, same run"
                if rtb_rows
                else "skipped (not installed)",
            )
        )
    om = _get(res, "bench_ompl")
    sa = _get(om, "spacearm")
    if sa is not None:
        rows.append(
            target(
                "plan Case 2 (100 seeds): success",
                "100 %",
                sa["success_rate"],
                "fraction",
                sa["success_rate"] == 1.0,
            )
        )
        rows.append(
            target(
                "plan Case 2 (100 seeds): median planning time",
                "<= 2 ms",
                sa["median_ms"],
                "ms",
                sa["median_ms"] is not None and sa["median_ms"] <= 2.0,
                median_wall_ms=sa["median_wall_ms"],
            )
        )
        for res_key, goal, need in (("0.001", ">= 10x", 10.0), ("0.01", "> 1x", 1.0)):
            o = _get(om, "ompl", res_key)
            ratio = _get(om, "ratios_ompl_over_spacearm", res_key)
            met = None if ratio is None else (ratio >= need if need > 1 else ratio > need)
            rows.append(
                target(
                    f"plan Case 2: speed-up over OMPL RRTConnect at resolution {res_key}",
                    goal,
                    ratio,
                    "x",
                    met,
                    baseline=_get(o, "median_ms"),
                    baseline_name="OMPL median ms, same run" if o else _get(om, "ompl", "status"),
                    ompl_paths_tunnelling=_get(o, "paths_tunnelling"),
                )
            )
    for scene, doc in (_get(res, "bench_planners", "scenarios") or {}).items():
        rows.extend(_planner_targets(scene, doc["summaries"]))
    near = _get(res, "bench_scaling", "nearest")
    if near:
        big = near[-1]
        rows.append(
            target(
                f"nearest-node query at {big['n']} nodes",
                "<= 2 µs",
                big["query_uniform_us"],
                "µs",
                big["query_uniform_us"] <= 2.0,
                baseline=big["brute_force_us"],
                baseline_name="brute force, same run",
                ratio=big["brute_force_us"] / big["query_uniform_us"],
                allocated_mb=big["allocated_bytes"] / 1e6,
                used_mb=big["used_bytes"] / 1e6,
            )
        )
    scaling = _get(res, "bench_scaling")
    if _get(scaling, "obstacles_ratio_1000_to_30") is not None:
        ratio = scaling["obstacles_ratio_1000_to_30"]
        rows.append(
            target(
                "RRT iteration at 1000 mixed obstacles over 30, with the broad phase",
                "<= 5x",
                ratio,
                "x",
                ratio <= 5.0,
                baseline=scaling["obstacles_ratio_1000_to_30_one_by_one"],
                baseline_name="the same ratio, every obstacle checked one by one, same run",
            )
        )
    col = _get(res, "bench_collision")
    if col is not None:
        runs = col["runs"]
        on = runs["case2_self_on"]["median_planning_ms"]
        rows.append(
            target(
                "plan Case 2 (paper RRT), self-collision on: median planning time",
                f"<= {col['case2_target_ms']} ms",
                on,
                "ms",
                col["case2_target_met"],
                baseline=_get(runs, "case2_baseline", "median_planning_ms"),
                baseline_name=f"commit {col['baseline_commit']} (before self-collision), same run",
                ratio=col.get("ratio_to_baseline"),
                self_collision_off_ms=runs["case2_self_off"]["median_planning_ms"],
            )
        )
        for scene in ("spacecraft_bus", "spacecraft_bus_free_floating"):
            rows.append(
                target(
                    f"plan {scene}.yaml: median planning time",
                    "reported",
                    runs[scene]["median_planning_ms"],
                    "ms",
                    True,
                    success=runs[scene]["success"],
                )
            )
    rows.extend(_round_two_targets(res))
    e2e = _get(res, "bench_e2e")
    if e2e is not None:
        rows.append(
            target(
                "spacearm plan xie2020_case2.yaml --no-plots, warm wall",
                "<= 1 s",
                e2e["warm_median_s"],
                "s",
                e2e["warm_median_s"] <= 1.0,
            )
        )
        rows.append(
            target(
                "first-run compile (empty numba cache), reported",
                "reported",
                e2e["cold_first_run_s"],
                "s",
                True,
            )
        )
        rows.append(
            target(
                "cached compiles survive between runs",
                "second run loads the cache",
                e2e["second_run_same_cache_s"],
                "s",
                e2e["cache_survives"],
            )
        )
    return rows


def _round_two_targets(res: dict[str, Any]) -> list[dict[str, Any]]:
    """Free-floating planning, re-verification, RRT* at 1000 iterations, batch throughput and the
    command line's start-up, each against its baseline in the same run."""
    rows = []
    ff = _get(res, "bench_floating", "summary")
    if ff is not None:
        ms = ff["free-floating"]["median_planning_ms"]
        rows.append(
            target(
                "plan xie2020_free_floating.yaml (paper RRT): median planning time",
                "<= 4 ms",
                ms,
                "ms",
                ms <= 4.0,
                baseline=ms / ff["free-floating"]["ratio_to_fixed"],
                baseline_name="the same problem on a fixed base, same run",
                ratio=ff["free-floating"]["ratio_to_fixed"],
            )
        )
    for r in _get(res, "bench_verify", "scenarios") or []:
        if not r.get("paths"):
            continue
        rows.append(
            target(
                f"{r['scenario']}: re-verification over planning (medians)",
                "<= 1x",
                r["verify_over_planning"],
                "x",
                r["verify_over_planning"] <= 1.0,
                baseline=r["verify_numpy_s"],
                baseline_name="the verifier's numpy references, same paths, same run [s]",
                ratio=r["speedup"],
            )
        )
    star = _get(res, "bench_rrt_star", "scenarios", "cluttered", "summary")
    if star is not None:
        rows.append(
            target(
                "RRT* at 1000 iterations on cluttered: median",
                "<= 20 ms",
                star["median_ms"],
                "ms",
                star["median_ms"] <= 20.0,
                p95_ms=star["p95_ms"],
            )
        )
    batch = _get(res, "bench_batch")
    if batch is not None:
        rows.append(
            target(
                "batch throughput: 2 worker processes over 1 (steady plans/s)",
                "reported",
                batch["steady_speedup_process_2_over_1"],
                "x",
                batch["records_equal"],
            )
        )
    for key, peer in (("bench_peers_mplib", "mplib_no_simplify"), ("bench_peers", "pyroboplan")):
        for scene in _get(res, key, "scenes") or []:
            name = Path(scene["scenario"]).stem
            mine, theirs = scene["results"]["spacearm"], scene["results"].get(peer)
            ratio = _get(scene, "ratios_over_spacearm", peer)
            if theirs is None:
                continue
            rows.append(
                target(
                    f"{name}: spacearm RRT-Connect over {peer} (median wall), every spacearm path certified",
                    ">= 10x" if peer.startswith("mplib") else "reported",
                    ratio,
                    "x",
                    None
                    if ratio is None
                    else (ratio >= 10.0 or not peer.startswith("mplib")) and mine["rejected"] == 0,
                    baseline=theirs["median_ms"],
                    baseline_name=f"{peer} median ms, same process, interleaved",
                    peer_paths_rejected=theirs["path_rejected"],
                    peer_splines_rejected=theirs.get("spline_rejected"),
                    spacearm_paths_rejected=mine["rejected"],
                    ratio_with_simplification=_get(scene, "ratios_over_spacearm", "mplib"),
                )
            )
    cli = _get(res, "bench_cli")
    if cli is not None:
        rows.append(
            target(
                "spacearm plan xie2020_case2.yaml --no-plots, warm wall (bench_cli)",
                "<= 1 s",
                cli["wall_median_s"],
                "s",
                cli["met"],
                cpu_median_s=cli["cpu_median_s"],
                stages_median_s=cli["stages_median_s"],
            )
        )
    return rows


def _planner_targets(scene: str, summaries: dict[str, Any]) -> list[dict[str, Any]]:
    """The planners' targets on one scene: RRT-Connect vs the paper's RRT, RRT* vs RRT-Connect (at the
    iteration budget and at the paper RRT's median time), shortcutting never longer."""
    rrt, connect = summaries["rrt"], summaries["rrt-connect"]
    rows = [
        target(
            f"{scene}: RRT-Connect succeeds at least as often as the paper's RRT",
            f">= {rrt['successes']}/{rrt['runs']}",
            connect["successes"],
            "runs",
            connect["successes"] >= rrt["successes"],
        ),
        target(
            f"{scene}: RRT-Connect's median planning time below the paper RRT's (successful runs)",
            "< paper RRT's",
            connect["time_ms"],
            "ms",
            None
            if connect["time_ms"] is None or rrt["time_ms"] is None
            else connect["time_ms"] < rrt["time_ms"],
            baseline=rrt["time_ms"],
            baseline_name="paper RRT median ms, same seeds, same run",
            ratio=None
            if not connect["time_ms"] or rrt["time_ms"] is None
            else rrt["time_ms"] / connect["time_ms"],
        ),
    ]
    for label, star in summaries.items():
        if not label.startswith("rrt-star"):
            continue
        # Over the seeds both solved; at the iteration budget RRT* must also solve all RRT-Connect's (at a
        # time budget RRT-Connect's own first path may not fit, the RRT* row then has fewer successes).
        compared = star["compared_with_connect"]
        met = star["no_longer_than_connect"] == star["no_longer_than_connect_after"] == compared
        if label == "rrt-star":
            met = met and star["successes"] >= connect["successes"]
        rows.append(
            target(
                f"{scene}: {label} path no longer than RRT-Connect's, same seeds (before/after shortcut)",
                f"{compared}/{compared} seeds both",
                [star["no_longer_than_connect"], star["no_longer_than_connect_after"]],
                "seeds",
                met,
                successes=star["successes"],
            )
        )
    rows.append(
        target(
            f"{scene}: shortcutting never lengthened a path",
            "every run",
            all(s["never_longer"] for s in summaries.values()),
            "",
            all(s["never_longer"] for s in summaries.values()),
        )
    )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--quick", action="store_true", help="fewer seeds/runs (a smoke run, not the figures)"
    )
    parser.add_argument("--only", nargs="*", choices=list(SCRIPTS), help="run only these scripts")
    parser.add_argument(
        "--update",
        action="store_true",
        help="write the committed copies (benchmarks/results.json and the scaling PNGs beside it); "
        "by default everything goes to out/bench/, leaving the tracked files alone",
    )
    parser.add_argument("--out", type=Path, default=None, help="results.json [default: see --update]")
    args = parser.parse_args()
    where = HERE if args.update else ROOT / "out" / "bench"
    args.out = args.out if args.out is not None else where / "results.json"

    names = args.only or list(SCRIPTS)
    started = dt.datetime.now(dt.UTC).isoformat(timespec="seconds")
    load_before = os.getloadavg()
    scripts: dict[str, Any] = {}
    results: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            out = Path(tmp) / f"{name}.json"
            extra = SCRIPTS[name][1] if args.quick else SCRIPTS[name][0]
            python, script, env = sys.executable, name, None
            if name in INTERPRETERS:
                variable, script = INTERPRETERS[name]
                python = os.environ.get(variable, "")
                if not python:
                    print(f"\n=== {name}: skipped ({variable} is not set; `make bench` sets it)", flush=True)
                    scripts[name] = {"returncode": None, "skipped": f"{variable} not set", "args": extra}
                    continue
                venv = Path(python).absolute().parent.parent  # (not resolved: bin/python is a symlink)
                env = {**os.environ, "NUMBA_CACHE_DIR": str(venv / "numba-cache")}
            cmd = [python, str(HERE / f"{script}.py"), "--json", str(out), *extra]
            if name in PLOTTING:
                cmd += ["--png-dir", str(where)]
            print(
                f"\n=== {name} ({' '.join(extra) or 'defaults'}); load average {os.getloadavg()[0]:.2f}",
                flush=True,
            )
            t0 = time.perf_counter()
            rc = subprocess.run(cmd, cwd=ROOT, env=env).returncode
            wall = time.perf_counter() - t0
            doc = json.loads(out.read_text()) if rc == 0 and out.exists() else None
            scripts[name] = {"returncode": rc, "wall_s": wall, "args": extra}
            if doc is not None:
                results[name] = doc
    load_after = os.getloadavg()
    if args.only and args.out.exists():  # a partial run updates the scripts it ran, keeps the others
        previous = json.loads(args.out.read_text())
        scripts = {**previous.get("scripts", {}), **scripts}
        results = {**previous.get("results", {}), **results}
    rows = judge(results)
    report = {
        "machine": machine_line(),
        "timestamp_utc": started,
        "loadavg_before": load_before,
        "loadavg_after": load_after,
        "quick": args.quick,
        "targets": rows,
        "scripts": scripts,
        "results": _slim(results),
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=1) + "\n")

    print(f"\n=== targets ({machine_line()}; load average {load_before[0]:.2f} -> {load_after[0]:.2f})")
    for r in rows:
        m = r["measured"]
        shown = "—" if m is None else (f"{m:.4g}" if isinstance(m, float) else str(m))
        met = r["met"] if isinstance(r["met"], str) else ("met" if r["met"] else "NOT met")
        print(f"  {r['name']:<62} {r['target']:>24}  measured {shown:>9} {r['unit']:<8} {met}")
    failed = [n for n, s in scripts.items() if s["returncode"] not in (0, None)]
    print(f"wrote {args.out}" + (f"; FAILED scripts: {', '.join(failed)}" if failed else ""))
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
