"""Planning on the paper's Case 2: spacearm's RRT against OMPL's RRTConnect through its Python bindings.

spacearm: `plan_rrt` on `scenarios/xie2020_case2.yaml` with the scenario's options (`planner_options`
defaults: certified edges, goal connection), seeds 0..N-1 (``np.random.default_rng(seed)``); success
rate and median planning time (`PlanResult.planning_s`, the compiled loop; the wall time of the Python
call is printed beside it). Every returned path is re-verified by `core.verify.verify_path` (numpy).

OMPL (the baseline, same problem, same run): RRTConnect in joint space, a `RealVectorStateSpace(7)`
bounded by the joint limits (±pi for the unlimited joints: one full turn, every pose), a
StateValidityChecker in numpy (FK by 4x4 products and capsule-sphere clearance > 0, `core.verify`'s
`segments_np` / `clearance_np`), start = the paper's start, goal = ONE collision-free IK solution for the
target (spacearm's `dls` from the start, to 1e-5 m, wrapped into (-pi, pi]; the same goal state for every
run; it is 1e-5 m from the target, inside the 2 cm tolerance spacearm plans to). Motion validation at
resolution 0.01 (OMPL's default) and 0.001 of the space's extent (`si.setStateValidityCheckingResolution`),
a 5 s time limit per run, no path simplification (spacearm does none either). OMPL's RNG is seeded once
(`ompl.util.RNG.setSeed(seed)`) before anything is allocated: OMPL cannot be re-seeded per run, so the
runs are a deterministic sequence, not per-seed pairs. Each OMPL path is then certified edge by edge
by spacearm's verifier (`core.verify.certify_edge_np`): an edge OMPL accepted that the verifier finds
colliding is tunnelling.

    python benchmarks/peers/bench_ompl.py [--seeds 100] [--ompl-runs 100] [--json FILE]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/: benchlib
from benchlib import load_line, machine_line, warm_scenario, write_json_with_load

from spacearm_cli.core.ik.solve import solve_ik
from spacearm_cli.core.kinematics import joint_positions_batch
from spacearm_cli.core.planning.rrt.kernel import plan_rrt
from spacearm_cli.core.types import Problem
from spacearm_cli.core.verify.geometry import certify_edge_np, clearance_np, segments_np
from spacearm_cli.core.verify.path import verify_path

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "xie2020_case2.yaml"
RESOLUTIONS = (0.01, 0.001)
TIME_LIMIT_S = 5.0
TARGET_MEDIAN_MS = 2.0
TARGET_RATIO_FINE = 10.0  # vs OMPL at resolution 0.001
TARGET_RATIO_COARSE = 1.0  # faster than OMPL at 0.01


def spacearm_once(problem: Problem, options: Any, seed: int) -> dict[str, Any]:
    """One spacearm plan, its times and whether its path re-verifies in numpy."""
    ch = problem.chain
    t0 = time.perf_counter()
    res = plan_rrt(problem, options, np.random.default_rng(seed))
    wall = time.perf_counter() - t0
    ok = res.status.success
    verified = None
    if ok:
        Q = res.tree_q[res.path]
        P = joint_positions_batch(ch.arrays, Q)  # compiled FK; verify_path redoes it in numpy
        verified = verify_path(problem, Q, P).passed
    return {
        "seed": seed,
        "success": ok,
        "planning_s": res.planning_s,
        "wall_s": wall,
        "iterations": res.iterations,
        "verified": verified,
    }


def summarise_spacearm(recs: list[dict[str, Any]]) -> dict[str, Any]:
    ok = [r for r in recs if r["success"]]
    return {
        "runs": len(recs),
        "success_rate": len(ok) / len(recs),
        "median_ms": 1e3 * statistics.median(r["planning_s"] for r in ok) if ok else None,
        "p95_ms": 1e3 * float(np.percentile([r["planning_s"] for r in ok], 95)) if ok else None,
        "median_wall_ms": 1e3 * statistics.median(r["wall_s"] for r in ok) if ok else None,
        "median_iterations": statistics.median(r["iterations"] for r in ok) if ok else None,
        "paths_verified": sum(bool(r["verified"]) for r in ok),
        "records": recs,
    }


def goal_configuration(problem: Problem) -> np.ndarray:
    """A collision-free IK solution for the target from the start (spacearm's dls), wrapped to (-pi, pi]."""
    ch = problem.chain
    res = solve_ik(ch, problem.q_start, problem.target, "dls", 200, 1e-5)
    q = np.mod(res.q + np.pi, 2 * np.pi) - np.pi
    assert res.converged, "dls did not reach the target"
    c = clearance_np(segments_np(ch, q[None, :]), ch.link_radii, problem.obstacles.spheres)[0]
    assert c > 0, f"the IK goal collides (clearance {c:.3g} m)"
    return q


class OmplProblem:
    """The Case-2 problem as an OMPL SimpleSetup with RRTConnect at one motion-check resolution."""

    def __init__(self, problem: Problem, q_goal: np.ndarray, resolution: float) -> None:
        from ompl import base as ob
        from ompl import geometric as og

        self.problem = problem
        ch = problem.chain
        n = self.n = ch.n_joints
        radii, obstacles = ch.link_radii, problem.obstacles.spheres
        lo = np.where(np.isfinite(ch.limits[:, 0]), ch.limits[:, 0], -np.pi)
        hi = np.where(np.isfinite(ch.limits[:, 1]), ch.limits[:, 1], np.pi)
        self.space = ob.RealVectorStateSpace(n)
        bounds = ob.RealVectorBounds(n)
        for i in range(n):
            bounds.setLow(i, float(lo[i]))
            bounds.setHigh(i, float(hi[i]))
        self.space.setBounds(bounds)
        self.calls = 0

        def is_valid(state: Any) -> bool:
            self.calls += 1
            q = np.array([state[i] for i in range(n)])
            return bool(clearance_np(segments_np(ch, q[None, :]), radii, obstacles)[0] > 0.0)

        self.is_valid = is_valid
        self.ss = og.SimpleSetup(self.space)
        self.ss.setStateValidityChecker(is_valid)
        self.start, goal = self.space.allocState(), self.space.allocState()
        for i in range(n):
            self.start[i] = float(problem.q_start[i])
            goal[i] = float(q_goal[i])
        self.ss.setStartAndGoalStates(self.start, goal)
        self.si = self.ss.getSpaceInformation()
        self.si.setStateValidityCheckingResolution(resolution)
        self.ss.setPlanner(og.RRTConnect(self.si))
        self.ss.setup()
        self.resolution = resolution

    def check_us(self) -> float:
        """Cost of one numpy validity check [µs] (median of 5 x 100)."""
        ts = []
        for _ in range(5):
            t0 = time.perf_counter()
            for _ in range(100):
                self.is_valid(self.start)
            ts.append((time.perf_counter() - t0) / 100 * 1e6)
        return statistics.median(ts)

    def once(self) -> dict[str, Any]:
        """One RRTConnect run (time limit TIME_LIMIT_S), its path certified edge by edge."""
        self.ss.clear()
        self.calls = 0
        t0 = time.perf_counter()
        status = self.ss.solve(TIME_LIMIT_S)
        wall = time.perf_counter() - t0
        exact = bool(self.ss.haveExactSolutionPath())
        rec: dict[str, Any] = {"success": exact, "status": str(status), "wall_s": wall, "checks": self.calls}
        if exact:
            path = self.ss.getSolutionPath()
            n = self.n
            Q = np.array([[path.getState(k)[i] for i in range(n)] for k in range(path.getStateCount())])
            bad = [not certify_edge_np(self.problem, Q[k], Q[k + 1])[0] for k in range(len(Q) - 1)]
            rec.update({"path_states": len(Q), "colliding_edges": int(sum(bad))})
        return rec

    def summarise(self, recs: list[dict[str, Any]]) -> dict[str, Any]:
        ok = [r for r in recs if r["success"]]
        return {
            "resolution": self.resolution,
            "step_rad": self.resolution * self.si.getMaximumExtent(),
            "runs": len(recs),
            "success_rate": len(ok) / len(recs),
            "median_ms": 1e3 * statistics.median(r["wall_s"] for r in ok) if ok else None,
            "p95_ms": 1e3 * float(np.percentile([r["wall_s"] for r in ok], 95)) if ok else None,
            "median_validity_checks": statistics.median(r["checks"] for r in ok) if ok else None,
            "paths_tunnelling": sum(r["colliding_edges"] > 0 for r in ok),
            "colliding_edges": sum(r["colliding_edges"] for r in ok),
            "records": recs,
        }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=100, help="spacearm seeds 0..N-1")
    parser.add_argument("--ompl-runs", type=int, default=100, help="OMPL runs per resolution")
    parser.add_argument("--ompl-seed", type=int, default=1)
    parser.add_argument("--json", type=Path, help="also write the records here")
    args = parser.parse_args()

    _, problem, options = warm_scenario(SCENARIO)
    plan_rrt(problem, options, np.random.default_rng(12345))  # throw-away, warm
    q_goal = goal_configuration(problem)
    ompls: list[OmplProblem] = []
    om: dict[str, Any] = {"status": "skipped (not installed)"}
    try:
        from ompl import util as ou
    except ImportError:
        pass
    else:
        ou.setLogLevel(ou.LOG_ERROR)
        ou.RNG.setSeed(args.ompl_seed)  # once, before any sampler exists (OMPL refuses later re-seeding)
        ompls = [OmplProblem(problem, q_goal, res) for res in RESOLUTIONS]
        om = {"status": "measured", "validity_check_us": ompls[0].check_us(), "seed": args.ompl_seed}
    # Interleaved (one spacearm seed, then one run of each OMPL set-up, ...) so that a change in the
    # machine's load touches all of them alike.
    load_before = os.getloadavg()
    sa_recs: list[dict[str, Any]] = []
    om_recs: list[list[dict[str, Any]]] = [[] for _ in ompls]
    for k in range(max(args.seeds, args.ompl_runs if ompls else 0)):
        if k < args.seeds:
            sa_recs.append(spacearm_once(problem, options, k))
        if k < args.ompl_runs:
            for o, recs in zip(ompls, om_recs, strict=True):
                recs.append(o.once())
    sa = summarise_spacearm(sa_recs)
    for o, recs in zip(ompls, om_recs, strict=True):
        om[str(o.resolution)] = o.summarise(recs)
    load_after = os.getloadavg()

    ratios: dict[str, float | None] = {}
    if om["status"] == "measured" and sa["median_ms"]:
        for res in RESOLUTIONS:
            m = om[str(res)]["median_ms"]
            ratios[str(res)] = None if m is None else m / sa["median_ms"]
    met = {
        "success_100": sa["success_rate"] == 1.0,
        "median_le_2ms": sa["median_ms"] is not None and sa["median_ms"] <= TARGET_MEDIAN_MS,
        "ratio_fine_ge_10": None if ratios.get("0.001") is None else ratios["0.001"] >= TARGET_RATIO_FINE,
        "faster_than_coarse": None if ratios.get("0.01") is None else ratios["0.01"] > TARGET_RATIO_COARSE,
    }

    print("Planning, the paper's Case 2 (xie2020_case2.yaml); " + machine_line())
    print(load_line(load_before, load_after))
    print(
        f"spacearm plan_rrt (certified edges, goal connection), seeds 0..{args.seeds - 1}: success "
        f"{sa['success_rate']:.0%}, median {sa['median_ms']:.2f} ms (p95 {sa['p95_ms']:.2f}; wall of the "
        f"Python call {sa['median_wall_ms']:.2f} ms), median {sa['median_iterations']:.0f} iterations, "
        f"{sa['paths_verified']}/{int(sa['success_rate'] * sa['runs'])} paths re-verified (numpy)"
    )
    if om["status"] != "measured":
        print(f"OMPL baseline: {om['status']}")
    else:
        print(
            f"OMPL RRTConnect, numpy validity checker ({om['validity_check_us']:.0f} µs per state), "
            f"goal = one dls IK solution, {args.ompl_runs} runs per resolution, "
            f"time limit {TIME_LIMIT_S:g} s:"
        )
        for res in RESOLUTIONS:
            o = om[str(res)]
            med = "—" if o["median_ms"] is None else f"{o['median_ms']:.2f} ms"
            r = ratios.get(str(res))
            print(
                f"  resolution {res:g} ({o['step_rad']:.3f} rad per check): success {o['success_rate']:.0%}, "
                f"median {med} (p95 {o['p95_ms']:.1f}), {o['median_validity_checks']:.0f} state checks; "
                f"paths tunnelling through an obstacle (certify_edge_np): {o['paths_tunnelling']}"
                f"/{int(o['success_rate'] * o['runs'])}; OMPL/spacearm {'—' if r is None else f'{r:.1f}x'}"
            )
    print(
        "targets: "
        + ", ".join(f"{k} {'skipped' if v is None else ('met' if v else 'NOT met')}" for k, v in met.items())
    )
    if args.json:
        doc = {
            "scenario": str(SCENARIO.relative_to(ROOT)),
            "spacearm": sa,
            "ompl": om,
            "q_goal_rad": q_goal.tolist(),
            "ratios_ompl_over_spacearm": ratios,
            "targets_met": met,
        }
        write_json_with_load(args.json, doc, load_before, load_after)


if __name__ == "__main__":
    main()
