"""RRT* at a fixed iteration budget: this tree's code against a baseline checkout, same seeds, same load.

For each scenario (default: cluttered and narrow_passage) and seeds 0..N-1, `planning.plan.plan` runs
``rrt-star`` with its default options and `--iterations` iterations (warm-started from RRT-Connect, so
`planning_s` is the two together, as `bench_planners.py` reports it), no shortcutting. Each record: seed,
status, `planning_s`, the path's joint-space length [rad], the edge-check configurations and a SHA-256 of
the tree and path bytes (`tree_q`, `tree_parent`, `path`), so that equal outputs show as equal digests.

With ``--baseline DIR`` (a checkout of the code before a change, e.g. ``git worktree add /tmp/rrtstar-base
HEAD``) the same script runs there in a subprocess (``PYTHONPATH=DIR``, the same interpreter), scenario by
scenario, alternating with this tree's run in this process, so both see the same machine load. It prints
medians and p95 of `planning_s`, the ratio of the medians (baseline / this tree), the seeds whose digests
differ and the worst length ratio. Everything is warm (one throw-away plan per scenario) before timing;
`machine_line` gives the load.

    python benchmarks/suite/bench_rrt_star.py [--seeds 30] [--iterations 1000] [--baseline DIR]
                                        [--scenarios A.yaml ...] [--json FILE]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_SCENARIOS = [ROOT / "scenarios" / "cluttered.yaml", ROOT / "scenarios" / "narrow_passage.yaml"]


def records(scenario: Path, seeds: int, iterations: int) -> list[dict[str, Any]]:
    """One record per seed for `scenario` with whatever `spacearm_cli` is on the path."""
    from spacearm_cli.core.planning.joint_space import joint_path_length
    from spacearm_cli.core.planning.plan import plan
    from spacearm_cli.core.planning.registry import planner_spec
    from spacearm_cli.scenario import load_scenario

    problem = load_scenario(scenario).to_problem()
    options = planner_spec("rrt-star").options.build({"max_iterations": iterations})
    plan(problem, options, np.random.default_rng(0))  # warm: compiled kernels loaded
    out = []
    for seed in range(seeds):
        res = plan(problem, options, np.random.default_rng(seed))
        digest = hashlib.sha256()
        for a in (res.tree_q, res.tree_parent, res.path):
            digest.update(np.ascontiguousarray(a).tobytes())
        ok = res.status.success and len(res.path) > 0
        out.append(
            {
                "seed": seed,
                "status": res.status.value,
                "planning_s": res.planning_s,
                "joint_len": joint_path_length(res.tree_q[res.path]) if ok else None,
                "edge_check_steps": res.edge_check_steps,
                "digest": digest.hexdigest(),
            }
        )
    return out


def _baseline(directory: Path, scenario: Path, seeds: int, iterations: int) -> list[dict[str, Any]]:
    """`records` run by the checkout in `directory` (a subprocess of this interpreter)."""
    env = {**os.environ, "PYTHONPATH": str(directory)}
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", str(scenario)]
    cmd += ["--seeds", str(seeds), "--iterations", str(iterations)]
    done = subprocess.run(cmd, env=env, cwd=directory, capture_output=True, text=True, check=True)
    reply = json.loads(done.stdout)
    if not str(reply["package"]).startswith(str(directory)):
        raise RuntimeError(f"the baseline imported {reply['package']}, not the checkout in {directory}")
    return list(reply["records"])


def _summary(recs: list[dict[str, Any]]) -> dict[str, float]:
    t = np.array([r["planning_s"] for r in recs]) * 1e3
    steps = np.array([r["edge_check_steps"] for r in recs], dtype=float)
    return {
        "median_ms": float(np.median(t)),
        "p95_ms": float(np.percentile(t, 95)),
        "steps": float(np.median(steps)),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=30)
    parser.add_argument("--iterations", type=int, default=1000)
    parser.add_argument("--baseline", type=Path, default=None)
    parser.add_argument("--scenarios", type=Path, nargs="+", default=DEFAULT_SCENARIOS)
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--worker", type=Path, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker is not None:  # the baseline's side: records as JSON on stdout
        import spacearm_cli

        recs = records(args.worker, args.seeds, args.iterations)
        print(json.dumps({"package": spacearm_cli.__file__, "records": recs}))
        return

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/: benchlib
    from benchlib import machine_line, write_json

    print(machine_line())
    print(f"load before: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}")
    result: dict[str, Any] = {"seeds": args.seeds, "iterations": args.iterations, "scenarios": {}}
    for scenario in args.scenarios:
        base = (
            None if args.baseline is None else _baseline(args.baseline, scenario, args.seeds, args.iterations)
        )
        new = records(scenario, args.seeds, args.iterations)
        s_new = _summary(new)
        line = f"{scenario.stem:16s} median {s_new['median_ms']:7.1f} ms  p95 {s_new['p95_ms']:7.1f} ms"
        line += f"  edge steps {s_new['steps']:8.0f}"
        entry: dict[str, Any] = {"records": new, "summary": s_new}
        if base is not None:
            s_base = _summary(base)
            differ = [b["seed"] for b, r in zip(base, new, strict=True) if b["digest"] != r["digest"]]
            ratios = [
                r["joint_len"] / b["joint_len"]
                for b, r in zip(base, new, strict=True)
                if r["joint_len"] is not None and b["joint_len"]
            ]
            line += (
                f" | baseline {s_base['median_ms']:7.1f} ms (p95 {s_base['p95_ms']:7.1f}, steps"
                f" {s_base['steps']:8.0f}) | speed-up {s_base['median_ms'] / s_new['median_ms']:.2f}x"
                f" | outputs differ on {len(differ)}/{len(new)} seeds"
                f" | worst length ratio {max(ratios, default=float('nan')):.6f}"
            )
            entry.update(baseline=base, baseline_summary=s_base, differing_seeds=differ)
        print(line, flush=True)
        result["scenarios"][scenario.stem] = entry
    print(f"load after: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}")
    if args.json is not None:
        write_json(args.json, result)


if __name__ == "__main__":
    main()
