"""Free-floating base: what the spacecraft's motion costs the planner and what it changes in the plans.

Plans `scenarios/xie2020_free_floating.yaml` (the paper's Case 2 with documented mass properties) for
seeds 0..N-1 with a fixed base (the same problem, mass ignored: the baseline, run in this process),
a free-floating base, and a free-floating base with the reaction null space. Prints per setting the
success rate, median planning time and its ratio to the fixed base, the spacecraft's final attitude
change and displacement, and, for the same seed, how far the free-floating end-effector path lies from
the fixed-base one (symmetric Hausdorff distance between the two node-to-node polylines' nodes).
Also times one base integration along an edge (8 RK4 steps) and one reaction-null-space step.

    python benchmarks/suite/bench_floating.py [--seeds 50] [--json FILE]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import statistics
import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/: benchlib
from benchlib import machine_line, median_time

from spacearm_cli.core.floating.bounds import base_arrays
from spacearm_cli.core.floating.momentum import base_edge_into, edge_motion
from spacearm_cli.core.floating.pose import IDENTITY_POSE, attitude_change
from spacearm_cli.core.floating.rns import reaction_null_space_step_into
from spacearm_cli.core.planning.rrt.kernel import plan_rrt
from spacearm_cli.core.warmup import warm_up
from spacearm_cli.scenario import load_scenario, planner_options

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "xie2020_free_floating.yaml"


def hausdorff(a: np.ndarray, b: np.ndarray) -> float:
    """Symmetric Hausdorff distance between two point sets (K, 3), (M, 3) [m]."""
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--seeds", type=int, default=50)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()

    warm_up()
    loaded = load_scenario(SCENARIO)
    floating = loaded.to_problem()
    fixed = dataclasses.replace(floating, mass=None)
    options = planner_options(loaded.scenario)
    settings = {
        "fixed": (fixed, options),
        "free-floating": (floating, options),
        "free-floating + RNS": (floating, dataclasses.replace(options, reaction_null_space=True)),
    }
    print(f"# {machine_line()}")
    print(
        f"# {SCENARIO.name}, seeds 0..{args.seeds - 1}, goal_bias {options.goal_bias}, tolerance "
        f"{floating.tolerance} m, {floating.rk4_steps} RK4 steps per edge"
    )

    runs: dict[str, list[Any]] = {}
    for name, (problem, opts) in settings.items():
        plan_rrt(problem, opts, np.random.default_rng(10_000))  # warm
        runs[name] = [plan_rrt(problem, opts, np.random.default_rng(s)) for s in range(args.seeds)]

    summary = {}
    base_ms = statistics.median(r.planning_s for r in runs["fixed"] if r.status.success) * 1e3
    header = (
        "setting",
        "success",
        "time [ms]",
        "vs fixed",
        "attitude [deg] med (p25-p75)",
        "moved [mm]",
        "EE path vs fixed [m]",
    )
    print(" | ".join(header))
    for name, results in runs.items():
        ok = [r for r in results if r.status.success]
        ms = statistics.median(r.planning_s for r in ok) * 1e3
        att = [math.degrees(attitude_change(r.tree_base[r.path[-1], :4])) for r in ok]
        moved = [1e3 * float(np.linalg.norm(r.tree_base[r.path[-1], 4:])) for r in ok]
        gaps = [
            hausdorff(r.tree_ee[r.path], f.tree_ee[f.path])
            for r, f in zip(results, runs["fixed"], strict=True)
            if r.status.success and f.status.success
        ]
        p25, p50, p75 = np.percentile(att, [25, 50, 75])
        row = {
            "successes": len(ok),
            "runs": len(results),
            "median_planning_ms": ms,
            "ratio_to_fixed": ms / base_ms,
            "attitude_change_deg": {
                "median": float(p50),
                "p25": float(p25),
                "p75": float(p75),
                "max": float(max(att)),
            },
            "displacement_mm_median": float(np.median(moved)),
            "ee_path_hausdorff_to_fixed_m_median": float(np.median(gaps)),
            "median_path_nodes": float(np.median([len(r.path) for r in ok])),
            "rns_fallbacks_median": float(np.median([r.rns_fallbacks for r in results])),
        }
        summary[name] = row
        spread = f"{p50:.3f} ({p25:.3f}-{p75:.3f})"
        cells = (
            name,
            f"{len(ok)}/{len(results)}",
            f"{ms:.2f}",
            f"{ms / base_ms:.2f}x",
            spread,
            f"{np.median(moved):.1f}",
            f"{np.median(gaps):.3f}",
        )
        print(" | ".join(cells))

    chain = floating.chain
    assert floating.mass is not None
    base = base_arrays(floating.mass, chain.arrays, floating.q_start, 8)
    q0 = np.array(floating.q_start)
    q1 = q0 + 0.1
    pose0 = IDENTITY_POSE.copy()
    arm = chain.arrays
    motion = edge_motion(base.rk4_steps)
    t_edge = median_time(lambda: base_edge_into(arm, base, q0, q1, pose0, motion), number=200)
    dp = np.array([0.05, 0.0, 0.0])
    q_out = np.empty(chain.n_joints)
    t_rns = median_time(lambda: reaction_null_space_step_into(arm, base, q0, dp, 3, q_out), number=200)
    print(f"one base integration along an edge (8 RK4 steps, 17 momentum evaluations): {t_edge * 1e6:.1f} µs")
    print(f"one reaction-null-space step (3 midpoint rounds): {t_rns * 1e6:.1f} µs")
    if args.json is not None:
        doc = {"summary": summary, "edge_integration_s": t_edge, "rns_step_s": t_rns}
        args.json.write_text(json.dumps(doc, indent=1))


if __name__ == "__main__":
    main()
