"""Record or check spacearm's outputs, to prove that a refactoring changes no result.

Runs the CLI (in this process, through typer's test runner) over every shipped scenario for seeds 0-4:
every fixed-base scenario with each planner, with and without shortcutting; the free-floating scenario
with the paper's RRT, with and without the reaction null space; a spline trajectory; and one `compare`,
`batch` and `bench-ik` run. Each output file is reduced to its deterministic part (the timing fields are
dropped, see `TIMING_KEYS`) and hashed.

    python benchmarks/reliability/behaviour_outputs.py record [--manifest FILE] [--keep DIR]
    python benchmarks/reliability/behaviour_outputs.py check  [--manifest FILE] [--keep DIR]

`record` writes the manifest (default `benchmarks/reliability/behaviour_outputs.json`): per run, the
command, the SHA-256 of each reduced output, of each of its parts (`fingerprint`: every top-level key of
a JSON document, every key of its `planner` block, every column of a list of records) and a few fields to read
a difference by. `check` re-runs every command and lists each output whose hash differs, with the parts
that differ; it exits 1 if any does. `--allow PART` (repeatable, e.g. `planner.step`) accepts
differences in those parts only, and says how many files they touched. `--keep DIR` keeps the reduced
outputs, so that two runs can be compared with `diff -r`.

The manifest of another source tree is recorded by running this script with `PYTHONPATH` pointing at
it (the script drives the command line, which every version has).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from typer.testing import CliRunner

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SCENARIOS = ROOT / "scenarios"
DEFAULT_MANIFEST = HERE / "behaviour_outputs.json"
SEEDS = range(5)
# Keys whose values are wall-clock measurements (or machine facts): dropped before hashing.
TIMING_KEYS = {
    "timing",
    "planning_s",
    "planning_s_total",
    "run_s",
    "shortcut_s",
    "compile_s",
    "wall_s",
    "time_s",
    "median_time_s",
    "p95_time_s",
    "time_per_operation_s",
    "machine",
}


def commands() -> list[tuple[str, list[str]]]:
    """(run name, CLI arguments without --out) for every recorded run."""
    runs: list[tuple[str, list[str]]] = []

    def plan(name: str, path: Path, seed: int, *flags: str) -> None:
        runs.append(
            (
                f"plan/{path.stem}/{name}/seed{seed}",
                ["plan", str(path), *flags, "--seed", str(seed), "--no-plots"],
            )
        )

    fixed = sorted(p for p in SCENARIOS.glob("*.yaml") if "free_floating" not in p.name)
    for path in fixed:
        for algorithm in ("rrt", "rrt-connect", "rrt-star"):
            for seed in SEEDS:
                plan(algorithm, path, seed, "--algorithm", algorithm, "--no-shortcut")
                plan(f"{algorithm}+shortcut", path, seed, "--algorithm", algorithm, "--shortcut")
    floating = SCENARIOS / "xie2020_free_floating.yaml"
    case2 = SCENARIOS / "xie2020_case2.yaml"
    for seed in SEEDS:
        plan("rrt", floating, seed, "--no-reaction-null-space")
        plan("rrt+rns", floating, seed, "--reaction-null-space")
        plan(
            "rrt-connect+shortcut+spline",
            case2,
            seed,
            "--algorithm",
            "rrt-connect",
            "--shortcut",
            "--trajectory",
            "spline",
        )
        plan("rrt+paper-exact", case2, seed, "--no-goal-connect")
    algorithms = "rrt,rrt-connect,rrt-star"
    runs.append(
        (
            "compare/xie2020_case2",
            ["compare", str(case2), "--seeds", "3", "--algorithms", algorithms, "--shortcut"],
        )
    )
    runs.append(
        (
            "compare/xie2020_free_floating",
            ["compare", str(floating), "--seeds", "2", "--bases", "fixed,free-floating", "--rns", "off,on"],
        )
    )
    runs.append(
        (
            "batch/scenarios",
            ["batch", str(SCENARIOS), "--seeds", "2", "--workers", "1", "--algorithms", algorithms],
        )
    )
    runs.append(("bench-ik", ["bench-ik", "--targets", "40"]))
    return runs


def reduced(value: Any) -> Any:
    """`value` without the timing keys, recursively."""
    if isinstance(value, dict):
        return {k: reduced(v) for k, v in value.items() if k not in TIMING_KEYS}
    if isinstance(value, list):
        return [reduced(v) for v in value]
    return value


def reduce_file(path: Path) -> bytes | None:
    """The deterministic bytes of one output file (None for files that are not compared)."""
    if path.suffix == ".json":
        return (json.dumps(reduced(json.loads(path.read_text())), indent=1, sort_keys=True) + "\n").encode()
    if path.suffix == ".jsonl":
        rows = [reduced(json.loads(line)) for line in path.read_text().splitlines() if line.strip()]
        return "".join(json.dumps(r, sort_keys=True) + "\n" for r in rows).encode()
    if path.suffix == ".csv":
        return path.read_bytes()
    return None  # PNGs, JUnit (timestamps, host name)


def _sha(value: Any) -> str:
    return hashlib.sha256(json.dumps(value, sort_keys=True).encode()).hexdigest()[:16]


def fingerprint(path: Path) -> dict[str, str]:
    """Hashes of the parts of a reduced output: each top-level key of a JSON document (each key of its
    `planner` block, each column of a list of records), each column of a JSON-lines file."""
    if path.suffix == ".jsonl":
        rows = [reduced(json.loads(line)) for line in path.read_text().splitlines() if line.strip()]
        return {f"[].{k}": _sha([r.get(k) for r in rows]) for k in sorted({k for r in rows for k in r})}
    if path.suffix != ".json":
        return {}
    doc = reduced(json.loads(path.read_text()))
    parts: dict[str, str] = {}
    for key, value in doc.items():
        if key == "planner" and isinstance(value, dict):
            parts.update({f"planner.{k}": _sha(v) for k, v in value.items()})
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for field in sorted({k for v in value for k in v}):
                parts[f"{key}[].{field}"] = _sha([v.get(field) for v in value])
        else:
            parts[key] = _sha(value)
    return parts


def summary_fields(doc: dict[str, Any]) -> dict[str, Any]:
    """A few fields of a path.json that say what a run did, for reading a difference."""
    stats = doc.get("stats", {})
    return {
        "status": doc.get("status"),
        "iterations": stats.get("iterations"),
        "tree_nodes": stats.get("tree_nodes"),
        "path_nodes": stats.get("path_nodes"),
        "joint_path_length_rad": stats.get("joint_path_length_rad"),
    }


def run_all(keep: Path | None) -> dict[str, Any]:
    """Run every command; returns {run name: {command, exit_code, files: {name: sha256}, summary}}."""
    from spacearm_cli.cli import app

    runner = CliRunner()
    out: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for k, (name, args) in enumerate(commands()):
            folder = Path(tmp) / f"run{k}"
            t0 = time.perf_counter()
            result = runner.invoke(app, [*args, "--out", str(folder)])
            files: dict[str, str] = {}
            parts: dict[str, dict[str, str]] = {}
            summary: dict[str, Any] = {}
            for path in sorted(folder.rglob("*")) if folder.exists() else []:
                data = reduce_file(path)
                if data is None:
                    continue
                rel = path.relative_to(folder).as_posix()
                files[rel] = hashlib.sha256(data).hexdigest()
                parts[rel] = fingerprint(path)
                if keep is not None:
                    target = keep / name / rel
                    target.parent.mkdir(parents=True, exist_ok=True)
                    target.write_bytes(data)
                if rel == "path.json":
                    summary = summary_fields(json.loads(path.read_text()))
            out[name] = {
                "command": args,
                "exit_code": result.exit_code,
                "files": files,
                "parts": parts,
                "summary": summary,
            }
            print(
                f"{k + 1:4d} {name}: exit {result.exit_code}, {len(files)} files, "
                f"{time.perf_counter() - t0:.1f} s",
                flush=True,
            )
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mode", choices=("record", "check"))
    parser.add_argument("--manifest", type=Path, default=DEFAULT_MANIFEST)
    parser.add_argument("--keep", type=Path, default=None, help="keep the reduced outputs in this folder")
    parser.add_argument("--allow", action="append", default=[], help="a part allowed to differ (repeatable)")
    args = parser.parse_args()
    if args.keep is not None and args.keep.exists():
        shutil.rmtree(args.keep)
    runs = run_all(args.keep)
    if args.mode == "record":
        args.manifest.write_text(json.dumps({"schema_version": 1, "runs": runs}, indent=1) + "\n")
        files = sum(len(r["files"]) for r in runs.values())
        print(f"recorded {len(runs)} runs, {files} files in {args.manifest}")
        return 0
    expected = json.loads(args.manifest.read_text())["runs"]
    differ, allowed = [], {}
    for name in sorted(set(expected) | set(runs)):
        old, new = expected.get(name), runs.get(name)
        if old is None or new is None:
            differ.append(f"{name}: {'new run' if old is None else 'run missing'}")
            continue
        if old["exit_code"] != new["exit_code"]:
            differ.append(f"{name}: exit code {old['exit_code']} -> {new['exit_code']}")
        for file in sorted(set(old["files"]) | set(new["files"])):
            if old["files"].get(file) == new["files"].get(file):
                continue
            a, b = old.get("parts", {}).get(file, {}), new["parts"].get(file, {})
            changed = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
            if changed and all(k in args.allow for k in changed):
                for k in changed:
                    allowed[k] = allowed.get(k, 0) + 1
                continue
            differ.append(
                f"{name}/{file} differs in {', '.join(changed) or 'its bytes'} "
                f"(was {old['summary']}, now {new['summary']})"
            )
    total = sum(len(r["files"]) for r in expected.values())
    for part, count in sorted(allowed.items()):
        print(f"allowed: {part} differs in {count} files")
    if differ:
        print(f"{len(differ)} differences in {len(expected)} runs ({total} files):")
        print("\n".join(differ))
        return 1
    print(f"identical: {len(runs)} runs, {total} files (timing fields excluded, allowed parts aside)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
