"""Where the time goes in `plan_rrt` on the paper's Case 2: a cost model from counts and kernel timings.

The planner's loop is one compiled function, so a sampling profiler (py-spy) sees only the Python
frame that calls `_rrt_chunk`; and the loop cannot be timed with a part removed without editing the
core. Instead this script:

1. plans Case 2 (`planner_options` defaults) for seeds 0..N-1 and records, per run, the counters of its
   `PlanResult`: iterations, nodes added, rejections (collision, joint limits, no progress), certified
   edge-check steps (configurations evaluated) and goal-connection attempts, beside `planning_s`;
2. times each kernel of one iteration separately, in compiled loops, on inputs taken from those runs:
   nearest-node query (octree of the run's final tree, queries drawn as the RRT draws them: the target
   with p_goal, else uniform in the sampling box), one paper-FABRIK operation from the nearest node's
   configuration towards the requested point, the joint-limit test, one edge-check step (FK + clearance
   of 7 capsules against 3 spheres; per step = the loop over the tree's accepted edges divided by their
   steps), one index insert, one goal-connection DLS solve (100 iterations max, aim 1e-5 m, from nodes
   within the connect radius), and the fixed cost of one call of the compiled loop (`plan_rrt` with a
   budget of one iteration: dispatch of ~30 arguments, scratch allocation, one iteration);
3. multiplies calls x cost per component and prints the modelled breakdown per run (median counts)
   against the measured median `planning_s` (the remainder is what the model misses: branch and loop
   overhead, cache misses, the goal connection's extra edge checks are in the edge-step count already).

    python benchmarks/suite/profile_rrt.py [--seeds 100] [--json FILE]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path

import numpy as np
from bench_nearest import queries_loop

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/: benchlib
from benchlib import load_line, machine_line, median_time, warm_scenario, write_json_with_load
from numba import njit

from spacearm_cli.core.collision import link_clearances_into
from spacearm_cli.core.edges import EdgeStatus, edge_check
from spacearm_cli.core.ik.dls import DEFAULT_DAMPING, DEFAULT_MAX_ERROR_STEP, dls_solve_into
from spacearm_cli.core.ik.fabrik_paper import fabrik_paper_operation_into
from spacearm_cli.core.kinematics import joint_positions, link_segments_into
from spacearm_cli.core.nearest import index_clear, index_insert, index_nearest, new_index
from spacearm_cli.core.planning.rrt.kernel import plan_rrt
from spacearm_cli.scenario import planner_options

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "xie2020_case2.yaml"


@njit(cache=True)
def _requests(index, tree_ee, samples, step, near_out, req_out):  # type: ignore[no-untyped-def]
    """The RRT's Improved Step 2 for each sample: nearest node and the requested point u towards it."""
    for k in range(samples.shape[0]):
        i, d = index_nearest(index, tree_ee, samples[k])
        near_out[k] = i
        f = min(1.0, step / d) if d > 0.0 else 0.0
        for a in range(3):
            req_out[k, a] = tree_ee[i, a] + f * (samples[k, a] - tree_ee[i, a])


@njit(cache=True)
def _fabrik_loop(arm, tree_q, near, req):  # type: ignore[no-untyped-def]
    n = arm.lengths.shape[0]
    lo, hi = arm.lo, arm.hi
    q = np.empty(n)
    pts, pf, frame = np.empty((n + 1, 3)), np.empty((n + 1, 3)), np.empty((5, 3))
    acc = 0.0
    for k in range(near.shape[0]):
        q[:] = tree_q[near[k]]
        fabrik_paper_operation_into(arm, q, req[k], pts, pf, frame, q)
        within = True
        for j in range(n):
            if q[j] < lo[j] or q[j] > hi[j]:
                within = False
        acc += pts[n, 0] if within else 0.0
    return acc


@njit(cache=True)
def _edge_loop(arm, scene, tree_q, parent):  # type: ignore[no-untyped-def]
    steps = 0
    for k in range(1, tree_q.shape[0]):
        _, _, _, s = edge_check(arm, scene, tree_q[parent[k]], tree_q[k])
        steps += s
    return steps


@njit(cache=True)
def _extensions(arm, scene, tree_q, near, req, out):  # type: ignore[no-untyped-def]
    """RRT extensions from the tree's nodes: per request, (edge status, steps, end configuration collides)."""
    n = arm.lengths.shape[0]
    q = np.empty(n)
    pts, pf, frame = np.empty((n + 1, 3)), np.empty((n + 1, 3)), np.empty((5, 3))
    segments = np.empty((arm.radii.shape[0], 2, 3))
    per_link = np.empty(arm.radii.shape[0])
    nearest = np.empty(arm.radii.shape[0], dtype=np.int64)
    for k in range(near.shape[0]):
        q[:] = tree_q[near[k]]
        fabrik_paper_operation_into(arm, q, req[k], pts, pf, frame, q)
        status, _, _, steps = edge_check(arm, scene, tree_q[near[k]], q)
        link_segments_into(arm, q, segments)
        link_clearances_into(arm, scene, segments, per_link, nearest)
        out[k, 0] = status
        out[k, 1] = steps
        out[k, 2] = 1 if per_link.min() <= scene.margin else 0


@njit(cache=True)
def _insert_loop(index, tree_ee):  # type: ignore[no-untyped-def]
    index_clear(index)
    for i in range(tree_ee.shape[0]):
        index_insert(index, tree_ee, i)


@njit(cache=True)
def _connect_loop(arm, tree_q, nodes, target):  # type: ignore[no-untyped-def]
    n = arm.lengths.shape[0]
    q = np.empty(n)
    errs = np.empty(100)
    acc = 0.0
    for k in range(nodes.shape[0]):
        q[:] = tree_q[nodes[k]]
        _, e = dls_solve_into(arm, q, target, 100, 1e-5, DEFAULT_DAMPING, DEFAULT_MAX_ERROR_STEP, errs)
        acc += e
    return acc


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=100)
    parser.add_argument("--json", type=Path, help="also write the breakdown here")
    args = parser.parse_args()

    loaded, problem, options = warm_scenario(SCENARIO)
    ch = problem.chain
    arm = ch.arrays
    scene = problem.scene_arrays(options.clearance_margin, 100000)
    target = np.array(problem.target)
    box = options.sampling_box(problem)
    box_lo, box_hi = np.array(box.min), np.array(box.max)
    load_before = os.getloadavg()

    plan_rrt(problem, options, np.random.default_rng(12345))  # warm
    runs = []
    for seed in range(args.seeds):
        res = plan_rrt(problem, options, np.random.default_rng(seed))
        runs.append(res)
    counts = {
        "iterations": statistics.median(r.iterations for r in runs),
        "nodes": statistics.median(r.tree_ee.shape[0] for r in runs),
        "rejected_collision": statistics.median(r.rejected["collision"] for r in runs),
        "rejected_joint_limits": statistics.median(r.rejected["joint_limits"] for r in runs),
        "rejected_no_progress": statistics.median(r.rejected["no_progress"] for r in runs),
        "edge_check_steps": statistics.median(r.edge_check_steps for r in runs),
        "goal_connection_attempts": statistics.median(r.goal_connection_attempts for r in runs),
    }
    counts["edge_checks"] = (
        counts["iterations"] - counts["rejected_joint_limits"] - counts["rejected_no_progress"]
    )
    measured_us = 1e6 * statistics.median(r.planning_s for r in runs)
    success = sum(r.status.success for r in runs) / len(runs)

    # Kernel costs on the inputs of the median-sized run's tree.
    mid = sorted(runs, key=lambda r: r.tree_ee.shape[0])[len(runs) // 2]
    tree_ee = np.ascontiguousarray(mid.tree_ee)
    tree_q = np.ascontiguousarray(mid.tree_q)
    parent = np.ascontiguousarray(mid.tree_parent)
    root = joint_positions(arm, problem.q_start)[0]
    reach = ch.reach
    index = new_index(root, reach * (1.0 + 1e-9) + 1e-9, tree_ee.shape[0])
    _insert_loop(index, tree_ee)
    rng = np.random.default_rng(0)
    m = 20_000
    samples = box_lo + rng.random((m, 3)) * (box_hi - box_lo)
    samples[rng.random(m) < options.goal_bias] = target
    near = np.empty(m, dtype=np.int64)
    req = np.empty((m, 3))
    _requests(index, tree_ee, samples, options.step, near, req)
    d_goal = np.linalg.norm(tree_ee - target, axis=1)
    connect_nodes = np.flatnonzero(d_goal <= options.goal_connect_radius)
    if connect_nodes.size == 0:
        connect_nodes = np.array([int(np.argmin(d_goal))])
    for f in (  # compile / load
        lambda: queries_loop(index, tree_ee, samples[:2], 0),
        lambda: _fabrik_loop(arm, tree_q, near[:2], req[:2]),
        lambda: _edge_loop(arm, scene, tree_q[:3], parent[:3]),
        lambda: _connect_loop(arm, tree_q, connect_nodes[:1], target),
    ):
        f()
    k_nodes = tree_ee.shape[0]
    edge_steps = _edge_loop(arm, scene, tree_q, parent)
    cost = {
        "nearest_query": median_time(lambda: queries_loop(index, tree_ee, samples, 0), 1, 7) / m,
        "fabrik_operation_and_limits": median_time(lambda: _fabrik_loop(arm, tree_q, near, req), 1, 7) / m,
        "edge_check_step": median_time(lambda: _edge_loop(arm, scene, tree_q, parent), 5, 7) / edge_steps,
        "index_insert": median_time(lambda: _insert_loop(index, tree_ee), 20, 7) / k_nodes,
        "goal_connection_dls": median_time(lambda: _connect_loop(arm, tree_q, connect_nodes, target), 5, 7)
        / connect_nodes.size,
    }
    one = planner_options(loaded.scenario, max_iterations=1)
    cost["compiled_loop_call"] = statistics.median(
        plan_rrt(problem, one, np.random.default_rng(s)).planning_s for s in range(200)
    )
    ext = np.zeros((m, 3), dtype=np.int64)
    _extensions(arm, scene, tree_q, near, req, ext)
    hit = ext[:, 0] == EdgeStatus.COLLISION
    free = ext[:, 0] == EdgeStatus.FREE
    extensions = {
        "requests": m,
        "colliding_fraction": float(hit.mean()),
        "steps_free_edge_median": float(np.median(ext[free, 1])) if free.any() else None,
        "steps_free_edge_mean": float(np.mean(ext[free, 1])) if free.any() else None,
        "steps_colliding_edge_median": float(np.median(ext[hit, 1])) if hit.any() else None,
        "steps_colliding_edge_mean": float(np.mean(ext[hit, 1])) if hit.any() else None,
        "colliding_with_end_in_collision": float(ext[hit, 2].mean()) if hit.any() else None,
        "share_of_steps_in_colliding_edges": float(ext[hit, 1].sum() / ext[:, 1].sum()),
        "in_run_steps_per_rejected_edge": (mid.edge_check_steps - edge_steps)
        / max(mid.rejected["collision"], 1),
        "in_run_share_rejected": (mid.edge_check_steps - edge_steps) / mid.edge_check_steps,
    }
    load_after = os.getloadavg()

    calls = {
        "nearest_query": counts["iterations"],
        "fabrik_operation_and_limits": counts["iterations"],
        "edge_check_step": counts["edge_check_steps"],
        "index_insert": counts["nodes"],
        "goal_connection_dls": counts["goal_connection_attempts"],
        "compiled_loop_call": np.ceil(counts["iterations"] / 2048),
    }
    rows = []
    for k, c in cost.items():
        n_calls = float(calls[k])
        rows.append(
            {
                "component": k,
                "calls_per_run": n_calls,
                "us_per_call": 1e6 * c,
                "us_per_run": 1e6 * c * n_calls,
            }
        )
    modelled = sum(r["us_per_run"] for r in rows)
    for r in rows:
        r["share_of_measured"] = r["us_per_run"] / measured_us

    print("Where plan_rrt's time goes, the paper's Case 2 (xie2020_case2.yaml); " + machine_line())
    print(load_line(load_before, load_after))
    print(
        f"{args.seeds} seeds, success {success:.0%}; median counts per run: "
        + ", ".join(f"{k} {v:g}" for k, v in counts.items())
    )
    print(
        f"kernel costs measured on the median run's tree ({k_nodes} nodes, {edge_steps} steps over its "
        "accepted edges)"
    )
    print(f"{'component':<30}{'calls/run':>10}{'µs/call':>10}{'µs/run':>10}{'of measured':>12}")
    for r in sorted(rows, key=lambda r: -r["us_per_run"]):
        print(
            f"{r['component']:<30}{r['calls_per_run']:>10.0f}{r['us_per_call']:>10.3f}"
            f"{r['us_per_run']:>10.0f}{r['share_of_measured']:>12.0%}"
        )
    print(
        f"{'modelled total':<30}{'':>10}{'':>10}{modelled:>10.0f}{modelled / measured_us:>12.0%}\n"
        f"{'measured median planning_s':<30}{'':>10}{'':>10}{measured_us:>10.0f}{1:>12.0%}"
    )
    e = extensions
    print(
        f"in that run: {mid.edge_check_steps} edge-check steps, {edge_steps} of them on its "
        f"{k_nodes - 1} accepted edges, so ~{e['in_run_steps_per_rejected_edge']:.1f} per edge rejected "
        f"for a collision ({mid.rejected['collision']} of them: "
        f"{e['in_run_share_rejected']:.0%} of the steps)"
    )
    print(
        f"edge checks of {m} RRT extensions from that tree: {e['colliding_fraction']:.0%} collide; steps per "
        f"free edge median {e['steps_free_edge_median']:.0f} (mean {e['steps_free_edge_mean']:.1f}), "
        f"per colliding edge median {e['steps_colliding_edge_median']:.0f} "
        f"(mean {e['steps_colliding_edge_mean']:.1f}); "
        f"{e['share_of_steps_in_colliding_edges']:.0%} of all steps are spent on colliding edges, and "
        f"{e['colliding_with_end_in_collision']:.0%} of those have their end configuration in collision"
    )
    if args.json:
        doc = {
            "extensions": extensions,
            "seeds": args.seeds,
            "success_rate": success,
            "median_counts": counts,
            "rows": rows,
            "modelled_us": modelled,
            "measured_median_us": measured_us,
        }
        write_json_with_load(args.json, doc, load_before, load_after)


if __name__ == "__main__":
    main()
