"""Run every benchmark script, collect their JSON into `benchmarks/results.json`, judge the targets (the
table `benchmarks/targets.toml`, read by `benchmarks/targets.py`).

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
from targets import judge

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


def _script(name: str) -> Path:
    """The script called `name`, in the folder it belongs to (suite/, ab/ or peers/)."""
    (path,) = HERE.glob(f"*/{name}.py")
    return path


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
            cmd = [python, str(_script(script)), "--json", str(out), *extra]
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
