"""Planner benchmark on the paper's scenario: Case 1 vs Case 2 over many seeds, and one FABRIK operation.

Part 1 plans `scenarios/xie2020_case2.yaml` for seeds 0..N-1 (``np.random.default_rng(seed)``; the
same seeds for both cases, so the comparison is paired) with Case 1 (goal_bias 0) and Case 2
(goal_bias 0.01), each in two modes: ``goal_connect=True`` (the product default) and
``goal_connect=False`` (the paper's algorithm exactly, which mostly runs out of its 20000 iterations at
the 2 cm tolerance because the paper's FABRIK stalls centimetres from the target). Statistics of time,
iterations, tree and path nodes are over the successful runs only; failed runs report the closest
node-to-target distance they reached.

Part 2 times one paper-FABRIK operation (Eq. 19-30) on the paper arm from the paper's start towards
the paper's target: in a compiled loop, called from Python, and as a plain-numpy port written here
(checked against the kernel), beside the paper's quoted 0.47 ms (MATLAB, i7-4510U; not measured).

Everything is warm: kernels are compiled/loaded and one throw-away plan runs before any timing.

    python benchmarks/suite/bench_plan.py [--seeds 50] [--paper-seeds N] [--json FILE]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/: benchlib
from benchlib import machine_line, median_time, numpy_frames, write_json
from numba import njit

from spacearm_cli.core.ik.fabrik_paper import fabrik_paper_operation_into
from spacearm_cli.core.planning.rrt.kernel import plan_rrt
from spacearm_cli.core.warmup import warm_up
from spacearm_cli.scenario import load_scenario, planner_options

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "xie2020_case2.yaml"
CASES = {"case1": 0.0, "case2": 0.01}  # goal_bias (the paper's p_goal)
MODES = {"goal_connect": True, "paper_exact": False}
PAPER_FABRIK_MS = 0.47  # the paper's figure for one FABRIK operation (MATLAB, i7-4510U), quoted
LOOP_K = 10_000  # operations per compiled-loop call
# Same thresholds as fabrik_paper.py (on-axis test relative to the arm's size; undefined direction).
EPS_REL = 1e-6
EPS_DIR = 1e-150


def run_plans(loaded: Any, problem: Any, mode: str, case: str, seeds: int) -> list[dict[str, Any]]:
    """One record per seed for (mode, case)."""
    options = planner_options(
        loaded.scenario, goal_bias=CASES[case], goal_connect=MODES[mode], max_iterations=20000
    )
    records = []
    for seed in range(seeds):
        res = plan_rrt(problem, options, np.random.default_rng(seed))
        records.append(
            {
                "seed": seed,
                "case": case,
                "mode": mode,
                "goal_bias": CASES[case],
                "goal_connect": MODES[mode],
                "success": res.status.success,
                "status": res.status.value,
                "iterations": res.iterations,
                "tree_nodes": int(res.tree_ee.shape[0]),
                "path_nodes": int(res.path.shape[0]),
                "planning_s": res.planning_s,
                "best_distance": res.best_distance,
            }
        )
    return records


def quartiles(values: list[float]) -> dict[str, float] | None:
    """Median and 25/75 % percentiles (linear interpolation), or None for no values."""
    if not values:
        return None
    p25, p50, p75 = np.percentile(np.asarray(values, dtype=float), [25, 50, 75])
    return {"median": float(p50), "p25": float(p25), "p75": float(p75)}


def summarize(records: list[dict[str, Any]]) -> dict[str, Any]:
    ok = [r for r in records if r["success"]]
    failed = [r for r in records if not r["success"]]
    total_s = sum(r["planning_s"] for r in records)
    total_it = sum(r["iterations"] for r in records)
    return {
        "mode": records[0]["mode"],
        "case": records[0]["case"],
        "runs": len(records),
        "successes": len(ok),
        "success_rate": len(ok) / len(records),
        "time_ms": quartiles([1e3 * r["planning_s"] for r in ok]),
        "iterations": quartiles([r["iterations"] for r in ok]),
        "tree_nodes": quartiles([r["tree_nodes"] for r in ok]),
        "path_nodes": quartiles([r["path_nodes"] for r in ok]),
        "failed_best_distance_median_m": statistics.median(r["best_distance"] for r in failed)
        if failed
        else None,
        "total_planning_s": total_s,
        "total_iterations": total_it,
        "us_per_iteration": 1e6 * total_s / total_it,
    }


def ratio(s1: dict[str, Any], s2: dict[str, Any], key: str) -> float | None:
    """Case 1 median / Case 2 median of `key` (successful runs), None if either has none."""
    if s1[key] is None or s2[key] is None:
        return None
    return s1[key]["median"] / s2[key]["median"]


# ---------------------------------------------------------------------------------------------
# Part 2: one paper-FABRIK operation.


def numpy_fabrik_operation(
    dh: np.ndarray, ee: np.ndarray, lengths: np.ndarray, lo: np.ndarray, hi: np.ndarray, q: np.ndarray, target
) -> tuple[np.ndarray, np.ndarray]:
    """Baseline: the paper's operation as a direct numpy port. Returns (q_new (N,), p_E (3,)).

    Forward stage Eq. 19 with 3-vector numpy ops; backward stage: for each joint i, FK of the current
    angles by 4x4 products, the signed angle about z_i (through p_i) between the in-plane components of
    (p_j - p_i) and (p'_j - p_i), j = i+1 normally (the first downstream point off the axis otherwise,
    as in the kernel), clamped to the limits.
    """
    n = dh.shape[0]
    pts = np.array([T[:3, 3] for T in numpy_frames(dh, ee, q)])
    pf = np.empty_like(pts)
    pf[n] = target
    for k in range(n - 1, -1, -1):
        d = pts[k] - pf[k + 1]
        dn = np.linalg.norm(d)
        if dn <= EPS_DIR:
            d = pts[k] - pts[k + 1]
            dn = np.linalg.norm(d)
        pf[k] = pf[k + 1] + d / dn * lengths[k] if dn > EPS_DIR else pf[k + 1]
    eps = EPS_REL * (np.linalg.norm(pts[0]) + lengths.sum()) + 1e-300
    q_new = np.array(q, dtype=float)
    for i in range(n):
        frames = numpy_frames(dh, ee, q_new)
        z, o = frames[i][:3, 2], frames[i][:3, 3]
        cur = np.array([T[:3, 3] for T in frames])

        def perp(v: np.ndarray, z: np.ndarray = z) -> np.ndarray:
            return v - np.dot(v, z) * z

        j = i + 1
        while j <= n and np.linalg.norm(perp(cur[j] - o)) <= eps:
            j += 1
        delta = 0.0
        if j <= n and np.linalg.norm(perp(pf[j] - o)) > eps:
            u, v = perp(cur[j] - o), perp(pf[j] - o)
            delta = np.arctan2(np.dot(np.cross(u, v), z), np.dot(u, v))
        q_new[i] = np.clip(q_new[i] + delta, lo[i], hi[i])
    return q_new, numpy_frames(dh, ee, q_new)[-1][:3, 3]


@njit(cache=False)
def _loop_fabrik(arm, q0, target, q, pts, pf, frame, k):  # type: ignore[no-untyped-def]
    """K operations, each from the start configuration: q <- q0 (7 copies), then one operation."""
    acc = 0.0
    for _ in range(k):
        q[:] = q0
        fabrik_paper_operation_into(arm, q, target, pts, pf, frame, q)
        acc += pts[-1, 0]
    return acc


def bench_fabrik(problem: Any) -> dict[str, Any]:
    ch = problem.chain
    n = ch.n_joints
    dh, ee, arm = ch.dh, ch.ee, ch.arrays
    lengths, lo, hi = arm.lengths, arm.lo, arm.hi
    q0 = np.array(problem.q_start)
    target = np.array(problem.target)
    q_out = np.empty(n)
    pts, pf, frame = np.empty((n + 1, 3)), np.empty((n + 1, 3)), np.empty((5, 3))

    fabrik_paper_operation_into(arm, q0, target, pts, pf, frame, q_out)
    p_kernel = pts[n].copy()
    q_np, p_np = numpy_fabrik_operation(dh, ee, lengths, lo, hi, q0, target)
    rec: dict[str, Any] = {
        "target_m": target.tolist(),
        "ee_after_one_op_kernel_m": p_kernel.tolist(),
        "ee_after_one_op_numpy_m": p_np.tolist(),
        "check_ee_diff_m": float(np.linalg.norm(p_np - p_kernel)),
        "check_q_diff_rad": float(np.max(np.abs(q_np - q_out))),
    }
    rec["check_ok"] = rec["check_ee_diff_m"] <= 1e-9

    scratch = (np.empty(n), np.empty((n + 1, 3)), np.empty((n + 1, 3)), np.empty((5, 3)))
    _loop_fabrik(arm, q0, target, *scratch, 2)  # compile
    rec["loop_k"] = LOOP_K
    rec["compiled_loop_us"] = (
        median_time(lambda: _loop_fabrik(arm, q0, target, *scratch, LOOP_K), 1) / LOOP_K
    ) * 1e6
    rec["python_call_us"] = (
        median_time(lambda: fabrik_paper_operation_into(arm, q0, target, pts, pf, frame, q_out), 20000) * 1e6
    )
    rec["numpy_us"] = (
        median_time(lambda: numpy_fabrik_operation(dh, ee, lengths, lo, hi, q0, target), 200) * 1e6
    )
    rec["paper_quoted_us"] = PAPER_FABRIK_MS * 1e3
    return rec


# ---------------------------------------------------------------------------------------------
# Output.


def _q(s: dict[str, float] | None, fmt: str) -> str:
    if s is None:
        return "—"
    return f"{s['median']:{fmt}} [{s['p25']:{fmt}}–{s['p75']:{fmt}}]"


def _x(r: float | None) -> str:
    return "—" if r is None else f"{r:.2f}x"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50, help="seeds 0..N-1 per case (default 50)")
    parser.add_argument(
        "--paper-seeds", type=int, default=None, help="seeds for the paper-exact mode (default: --seeds)"
    )
    parser.add_argument("--json", type=Path, help="also write every record and the summaries here")
    args = parser.parse_args()
    paper_seeds = args.seeds if args.paper_seeds is None else args.paper_seeds

    t_start = time.perf_counter()
    warm_up()
    loaded = load_scenario(SCENARIO)
    problem = loaded.to_problem()
    plan_rrt(problem, planner_options(loaded.scenario), np.random.default_rng(12345))  # throw-away

    records: list[dict[str, Any]] = []
    summaries: dict[str, dict[str, Any]] = {}
    for mode in MODES:
        for case in CASES:
            recs = run_plans(
                loaded, problem, mode, case, args.seeds if mode == "goal_connect" else paper_seeds
            )
            records += recs
            summaries[f"{mode}/{case}"] = summarize(recs)
    ratios = {}
    per_mode = {}
    for mode in MODES:
        s1, s2 = summaries[f"{mode}/case1"], summaries[f"{mode}/case2"]
        ratios[mode] = {k: ratio(s1, s2, k) for k in ("tree_nodes", "iterations", "time_ms")}
        tot_s = s1["total_planning_s"] + s2["total_planning_s"]
        tot_it = s1["total_iterations"] + s2["total_iterations"]
        per_mode[mode] = {
            "total_planning_s": tot_s,
            "total_iterations": tot_it,
            "us_per_iteration": 1e6 * tot_s / tot_it,
        }
    fab = bench_fabrik(problem)
    wall = time.perf_counter() - t_start

    print("spacearm planner benchmark — paper arm (7 joints), xie2020_case2.yaml; " + machine_line())
    print(
        f"\n1. Planning: Case 1 (p_goal 0) vs Case 2 (p_goal 0.01), "
        f"tolerance {problem.tolerance * 100:g} cm, max 20000 iterations, step 0.2 m;"
    )
    print(
        f"   seeds 0..{args.seeds - 1} (goal_connect), 0..{paper_seeds - 1} (paper_exact), "
        "same seeds for both cases; medians [25–75 %] over successful runs"
    )
    head = (
        f"{'mode':<13}{'case':<7}{'success':>13}  {'time [ms]':<21}{'iterations':<22}{'tree nodes':<22}"
        f"{'path nodes':<14}{'fail: best d [m]':>16}{'µs/iter':>9}"
    )
    print(head)
    print("-" * len(head))
    for s in summaries.values():
        fb = s["failed_best_distance_median_m"]
        print(
            f"{s['mode']:<13}{s['case']:<7}{s['successes']:>4}/{s['runs']:<3}{s['success_rate']:>5.0%}  "
            f"{_q(s['time_ms'], '.2f'):<21}{_q(s['iterations'], '.0f'):<22}{_q(s['tree_nodes'], '.0f'):<22}"
            f"{_q(s['path_nodes'], '.0f'):<14}{'—' if fb is None else f'{fb:.4f}':>16}"
            f"{s['us_per_iteration']:>9.2f}"
        )
    for mode in MODES:
        r = ratios[mode]
        print(
            f"   {mode}: Case 1 / Case 2 medians — tree nodes {_x(r['tree_nodes'])}, "
            f"iterations {_x(r['iterations'])}, time {_x(r['time_ms'])}; "
            f"time per RRT iteration {per_mode[mode]['us_per_iteration']:.2f} µs "
            f"({per_mode[mode]['total_planning_s']:.2f} s / {per_mode[mode]['total_iterations']} iterations)"
        )

    pe, tgt = fab["ee_after_one_op_kernel_m"], fab["target_m"]
    print(
        f"\n2. One paper-FABRIK operation, start -> ({tgt[0]:g}, {tgt[1]:g}, {tgt[2]:g}) m; "
        f"p_E after one operation ({pe[0]:.4f}, {pe[1]:.4f}, {pe[2]:.4f}) m"
    )
    print(
        f"   check numpy port vs kernel: |Δp_E| = {fab['check_ee_diff_m']:.1e} m, "
        f"max |Δq| = {fab['check_q_diff_rad']:.1e} rad -> "
        f"{'OK' if fab['check_ok'] else 'MISMATCH'} (<= 1e-9 m)"
    )
    print(f"{'what':<70} {'median':>10}   {'vs numpy':>9}")
    nu = fab["numpy_us"]
    rows = [
        (f"numba, compiled loop of {LOOP_K} ops (q <- q_start copy, then one op)", fab["compiled_loop_us"]),
        ("numba, fabrik_paper_operation_into called from Python, preallocated", fab["python_call_us"]),
        ("plain numpy port (4x4 FK per joint), same process (baseline)", nu),
    ]
    for name, us in rows:
        print(f"{name:<70} {us:>8.2f} µs {nu / us:>8.0f}x")
    print(f"{'paper: MATLAB, i7-4510U (quoted, not measured here)':<70} {fab['paper_quoted_us']:>8.2f} µs")
    print(f"\ntotal wall time {wall:.1f} s")

    if args.json:
        out = {
            "scenario": str(SCENARIO.relative_to(ROOT)),
            "seeds": args.seeds,
            "paper_seeds": paper_seeds,
            "machine": {
                "processor": platform.processor() or platform.machine(),
                "cpu_count": os.cpu_count(),
                "python": platform.python_version(),
                "numpy": np.__version__,
            },
            "runs": records,
            "summaries": summaries,
            "case1_over_case2_median_ratios": ratios,
            "per_mode": per_mode,
            "fabrik_operation": fab,
            "wall_s": wall,
        }
        write_json(args.json, out)


if __name__ == "__main__":
    main()
