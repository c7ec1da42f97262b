"""Batch throughput: plans per second of `spacearm batch` against workers, on local processes and on Dask.

A fixed batch (the six fixed-base shipped scenarios of the planners' comparison, `SCENES`, × `--seeds`
seeds each, every scenario with its own planner and options) runs through `spacearm_cli.batch` as the
CLI runs it (`prepare`, `jobs_of`, `make_executor`, `execute`), on:

- ``process`` with 1 worker: every run in this process, one after the other (the CLI's `--workers 1`);
- ``process`` with 2 workers: a pool of 2 spawned processes, each loading the compiled kernels first;
- ``dask`` with 1 and 2 workers: a `LocalCluster` on loopback (one thread per worker process), as
  `spacearm batch --executor dask` starts one without `--address`.

Each configuration runs `--rounds` times, round-robin (so that load from other jobs spreads over all of
them); the figures are medians over the rounds. Per run of a batch:

- plans/s with start-up = runs / the batch's wall time, which includes starting the pool or cluster and
  the workers' kernel loading (this process's kernels are loaded once, before any timing: the in-process
  configuration has no start-up cost);
- steady plans/s = (runs - w) / (arrival of the last record - arrival of the w-th), w the worker count:
  the rate once every worker has delivered its first run;
- the share of a run spent in planning (the rest is the path's re-verification, the record and, on a pool,
  the transport): sum of `planning_s` over sum of `run_s` (both from the records, in the worker).

Every configuration's records must equal the first's apart from their timing fields (`strip_timing`):
neither the executor nor the worker count changes a run. `--cli` also times the `spacearm batch`
command as a subprocess (interpreter start and imports included) for each configuration.

Writes `scaling_batch.png` (a bar chart) into out/bench/, or into benchmarks/ (the committed copy) with
`--update`, or into `--png-dir`.

    python benchmarks/suite/bench_batch.py [--quick] [--seeds 20] [--rounds 3] [--cli] [--json FILE]
        [--png-dir DIR | --update] [--replot FILE]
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

from spacearm_cli.batch import (
    BatchRecord,
    execute,
    jobs_of,
    make_executor,
    prepare,
    strip_timing,
    warm_worker,
)

ROOT = Path(__file__).resolve().parents[2]
SCENES = ("xie2020_case1", "xie2020_case2", "cluttered", "narrow_passage", "behind_obstacle", "ten_joint")
# (executor, workers), in the order of the chart.
CONFIGS = (("process", 1), ("process", 2), ("dask", 1), ("dask", 2))


def label(kind: str, workers: int) -> str:
    """A configuration's name on the chart."""
    if kind == "process" and workers == 1:
        return "process, 1 worker\n(in this process)"
    return f"{kind}, {workers} workers" if workers > 1 else f"{kind}, 1 worker"


def run_batch(paths: list[Path], seeds: int, kind: str, workers: int) -> dict[str, Any]:
    """One batch on one configuration: its timings and its records (without their timing fields)."""
    entries = prepare(paths, seeds)
    jobs = jobs_of(entries)
    arrivals: list[float] = []
    with tempfile.TemporaryDirectory(prefix="bench_batch_") as tmp:
        t0 = time.perf_counter()
        outcome = execute(
            entries,
            jobs,
            make_executor(kind, workers),
            Path(tmp),
            on_record=lambda _: arrivals.append(time.perf_counter()),
        )
        wall = time.perf_counter() - t0
    records: list[BatchRecord] = outcome.records
    n = len(records)
    assert n == len(jobs) and not outcome.interrupted, f"{n} of {len(jobs)} runs came back"
    w = min(workers, n - 1)
    steady = (n - w) / (arrivals[-1] - arrivals[w - 1]) if w >= 1 else n / (arrivals[-1] - t0)
    planning = sum(r.run.planning_s for r in records)
    run = sum(r.run_s for r in records)
    return {
        "runs": n,
        "failed": outcome.failed,
        "wall_s": wall,
        "plans_per_s": n / wall,
        "steady_plans_per_s": steady,
        "first_record_s": arrivals[0] - t0,
        "planning_s_sum": planning,
        "run_s_sum": run,
        "planning_share": planning / run,
        "load": os.getloadavg()[0],
        "records": [strip_timing(r) for r in records],
    }


def run_cli(paths: list[Path], seeds: int, kind: str, workers: int) -> float:
    """Wall time [s] of `spacearm batch` as a subprocess on the same batch (exit code checked)."""
    with tempfile.TemporaryDirectory(prefix="bench_batch_cli_") as tmp:
        cmd = [
            sys.executable,
            "-m",
            "spacearm_cli",
            "batch",
            *map(str, paths),
            "--seeds",
            str(seeds),
            "--workers",
            str(workers),
            "--executor",
            kind,
            "--out",
            tmp,
        ]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(
            f"{' '.join(cmd)}: exit {proc.returncode}\n{proc.stdout[-2000:]}{proc.stderr[-2000:]}"
        )
    return wall


def summarise(rounds: list[dict[str, Any]], cli: list[float]) -> dict[str, Any]:
    """Medians (and min, max) over a configuration's rounds."""
    out: dict[str, Any] = {"runs": rounds[0]["runs"], "failed": rounds[0]["failed"]}
    for key in ("plans_per_s", "steady_plans_per_s", "wall_s", "first_record_s", "planning_share"):
        values = [r[key] for r in rounds]
        out[key] = statistics.median(values)
        out[f"{key}_min"], out[f"{key}_max"] = min(values), max(values)
    out["load_per_round"] = [r["load"] for r in rounds]
    if cli:
        out["cli_wall_s"] = statistics.median(cli)
        out["cli_plans_per_s"] = rounds[0]["runs"] / out["cli_wall_s"]
        out["cli_plans_per_s_min"] = rounds[0]["runs"] / max(cli)
        out["cli_plans_per_s_max"] = rounds[0]["runs"] / min(cli)
        out["cli_wall_s_all"] = cli
    return out


def plot(doc: dict[str, Any], d: Path) -> Path:
    """The bar chart of a `--json` document: plans/s per configuration, steady and with start-up (and the
    CLI's, when measured), min-max bars over the rounds."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = doc["configs"]
    names = [label(r["executor"], r["workers"]) for r in rows]
    series = [
        ("steady_plans_per_s", "steady (after every worker's first run)", "C0"),
        ("plans_per_s", "with start-up (pool / cluster start, kernel loading)", "C1"),
    ]
    if all("cli_plans_per_s" in r for r in rows):
        series.append(("cli_plans_per_s", "`spacearm batch` subprocess (interpreter start, imports)", "C2"))
    fig, ax = plt.subplots(figsize=(9, 5))
    width = 0.8 / len(series)
    for k, (key, text, color) in enumerate(series):
        x = [i + (k - (len(series) - 1) / 2) * width for i in range(len(rows))]
        y = [r[key] for r in rows]
        if f"{key}_min" in rows[0] and doc["rounds"] > 1:
            err = [[r[key] - r[f"{key}_min"] for r in rows], [r[f"{key}_max"] - r[key] for r in rows]]
        else:
            err = None
        ax.bar(x, y, width, yerr=err, capsize=3, color=color, label=text)
        for xi, yi in zip(x, y, strict=True):  # at the foot of the bar, clear of the error bar
            ax.text(
                xi, 0.02 * yi, f"{yi:.1f}", ha="center", va="bottom", fontsize=8, color="white", weight="bold"
            )
    ax.set_xticks(range(len(rows)), names, fontsize=9)
    ax.set_ylabel("throughput [plans/s]")
    top = max(r.get(f"{key}_max", r[key]) for r in rows for key, _, _ in series)
    ax.set_ylim(0, 1.4 * top)
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    share = rows[0]["planning_share"]  # in this process: no worker's kernel loading inside a run
    l0, l1 = doc["loadavg"][0][0], doc["loadavg"][1][0]
    fig.suptitle(
        f"spacearm batch: throughput vs workers and executor ({rows[0]['runs']} plans: "
        f"{len(doc['scenarios'])} shipped scenarios × {doc['seeds']} seeds)\n"
        f"a run = plan + re-verification (planning {share:.0%} of a run's time); "
        f"median of {doc['rounds']} round(s){', min-max bars' if doc['rounds'] > 1 else ''}\n"
        f"{doc['machine']}; load average {l0:.2f} → {l1:.2f}",
        fontsize=9,
    )
    fig.tight_layout()
    f = d / "scaling_batch.png"
    fig.savefig(f, dpi=110)
    plt.close(fig)
    return f


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=None, help="seeds per scenario [20; --quick: 3]")
    parser.add_argument("--rounds", type=int, default=None, help="runs of each configuration [3; --quick: 1]")
    parser.add_argument("--quick", action="store_true", help="a smoke run: 3 seeds, 1 round")
    parser.add_argument("--cli", action="store_true", help="also time `spacearm batch` as a subprocess")
    parser.add_argument("--json", type=Path, help="also write the figures here")
    parser.add_argument(
        "--png-dir", type=Path, default=None, help="folder of the PNG [out/bench; --update: benchmarks]"
    )
    parser.add_argument(
        "--update", action="store_true", help="write the committed PNG in benchmarks/ (unless --png-dir)"
    )
    parser.add_argument("--replot", type=Path, help="redraw the chart from this --json document")
    args = parser.parse_args()
    png_dir = args.png_dir or (ROOT / "benchmarks" if args.update else ROOT / "out" / "bench")
    png_dir.mkdir(parents=True, exist_ok=True)
    if args.replot:
        print(f"wrote {plot(json.loads(args.replot.read_text()), png_dir)}")
        return
    seeds = args.seeds or (3 if args.quick else 20)
    rounds = args.rounds or (1 if args.quick else 3)
    paths = [ROOT / "scenarios" / f"{name}.yaml" for name in SCENES]

    warm_worker()  # this process's kernels, once: the in-process configuration then starts warm
    load_before = os.getloadavg()
    print(
        f"spacearm batch throughput; {machine_line()}; {len(SCENES)} scenarios × {seeds} seeds, "
        f"{rounds} round(s); load average {load_before[0]:.2f}",
        flush=True,
    )
    runs: dict[tuple[str, int], list[dict[str, Any]]] = {c: [] for c in CONFIGS}
    cli: dict[tuple[str, int], list[float]] = {c: [] for c in CONFIGS}
    reference: list[dict[str, Any]] | None = None
    for k in range(rounds):
        for kind, workers in CONFIGS:
            r = run_batch(paths, seeds, kind, workers)
            records = r.pop("records")
            if reference is None:
                reference = records
            assert records == reference, f"{kind} x{workers}: records differ from the first configuration's"
            runs[kind, workers].append(r)
            line = (
                f"  round {k + 1}: {kind:>7} x{workers}: {r['plans_per_s']:6.2f} plans/s with start-up, "
                f"{r['steady_plans_per_s']:6.2f} steady, first record after {r['first_record_s']:.2f} s"
            )
            if args.cli:
                cli[kind, workers].append(run_cli(paths, seeds, kind, workers))
                line += f"; CLI {cli[kind, workers][-1]:.2f} s"
            print(line + f" (load {os.getloadavg()[0]:.2f})", flush=True)
    load_after = os.getloadavg()
    configs = [
        {"executor": kind, "workers": w, **summarise(runs[kind, w], cli[kind, w])} for kind, w in CONFIGS
    ]
    base = configs[0]["steady_plans_per_s"]
    print(f"\nload average before/after: {load_before[0]:.2f} / {load_after[0]:.2f} (2 cores shared)")
    print(
        f"{'configuration':<16} {'plans/s':>8} {'steady':>8} {'x 1 proc':>9} {'wall s':>7} {'plan share':>10}"
    )
    for c in configs:
        print(
            f"{c['executor'] + ' x' + str(c['workers']):<16} {c['plans_per_s']:>8.2f} "
            f"{c['steady_plans_per_s']:>8.2f} {c['steady_plans_per_s'] / base:>9.2f} {c['wall_s']:>7.2f} "
            f"{c['planning_share']:>10.0%}" + (f"  CLI {c['cli_wall_s']:.2f} s" if "cli_wall_s" in c else "")
        )
    print(f"records equal across all configurations (timing aside): {reference is not None}")
    doc = {
        "machine": machine_line(),
        "scenarios": list(SCENES),
        "seeds": seeds,
        "rounds": rounds,
        "quick": args.quick,
        "configs": configs,
        "records_equal": True,
        "steady_speedup_process_2_over_1": configs[1]["steady_plans_per_s"] / base,
        "loadavg": [load_before, load_after],
    }
    f = plot(doc, png_dir)
    print(f"wrote {f}")
    doc["png"] = str(f.relative_to(ROOT)) if f.is_relative_to(ROOT) else str(f)
    write_json(args.json, doc)


if __name__ == "__main__":
    main()
