"""Peers: spacearm's RRT-Connect beside MPlib's RRTConnect and pyroboplan's RRT-Connect, every path verified.

Scenes: Case 2, cluttered, narrow passage and the spacecraft bus (fixed bases; self-collision on in every
planner: spacearm's `Problem.link_pairs`, the same pairs left enabled by the SRDF for the peers, and the
bus's body against the links not mounted on it). The peers plan the URDF `spacearm export-urdf` writes,
with the unlimited joints bounded to spacearm's sampling box ``q_start ± π`` (`peers.bounded_urdf`), and
every planner goes from the scenario's start to ONE goal configuration, spacearm's first IK goal
(`peers.peer_problem`). Before any timing, `peers.*Peer.check` asserts that each peer's FK equals
spacearm's (1e-12), its collision primitives and checked pairs are spacearm's, and its collision verdict
agrees with spacearm's clearance at 400 random configurations.

Per scene, interleaved run by run (so that a change in the machine's load touches all alike; `--blocks`
runs each planner's runs one after the other instead, for a quiet machine):

- spacearm `plan_rrt_connect` with the scenario's rrt-connect options (`planner_options`; ε = 1 rad,
  certified edges) and ``goals = [q_goal]``, seeds 0..N-1; also with its own IK goals (what `spacearm
  plan --algorithm rrt-connect` does: 4 goals drawn from the seed) for reference;
- MPlib: `Planner.planner.plan` (OMPL RRTConnect, as `Planner.plan_qpos` calls it: range 0.1 rad, path
  simplification on; and once more with simplification off), OMPL seeded by `mplib.set_global_seed(seed+1)`,
  a `--time-limit` per run; then `Planner.TOPP` of its path (the spline `plan_qpos` returns), sampled every
  0.01 s (at most 0.01 rad per joint per sample with MPlib's default 1 rad/s limits);
- pyroboplan `RRTPlanner` with ``rrt_connect=True, bidirectional_rrt=True``, extension 1 rad (spacearm's ε),
  states checked every 0.05 rad (its default), seeds 0..M-1 (`--pyroboplan-runs`), `--pyroboplan-time-limit`.

Every returned path is verified by spacearm's independent verifier (`core.verify.verify_path`: the
continuous piecewise-linear motion between waypoints, certified by interval bounds; start, goal, limits).
A rejected path's deepest penetration is measured on its edges sampled every 1e-3 rad (max |Δq_i|) with
the verifier's clearance (`world_clearance_np`). The spline is checked the same way: its samples (refined
10x) first, then, if no sample collides, `verify_path` over its chords. Times are wall-clock of the
Python call (spacearm's compiled `planning_s` is printed beside); medians and p95 over successful runs.

MPlib 0.2.1 needs numpy < 2 (its wheel crashes in `Planner()` under numpy 2) while pinocchio 4 / coal (and
so pyroboplan) need numpy >= 2: one process measures spacearm with whichever peer it can import; a peer
that cannot run is reported as skipped. Run once in each environment (see docs/performance.md):

    python benchmarks/peers/bench_peers.py [--runs 50] [--pyroboplan-runs 10] [--scenes NAME ...]
        [--peers mplib pyroboplan] [--time-limit 5] [--pyroboplan-time-limit 10] [--json FILE]
    python benchmarks/peers/bench_peers.py --scaling [--runs 10] --json FILE    # MPlib vs obstacles / joints
"""

from __future__ import annotations

import argparse
import itertools
import os
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/: benchlib
from benchlib import machine_line, write_json
from peers import MplibPeer, PeerProblem, PeerRun, PyroboplanPeer, peer_problem

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.planning.rrt_connect.kernel import RRTConnectOptions, plan_rrt_connect
from spacearm_cli.core.types import Problem
from spacearm_cli.core.verify import verify_path
from spacearm_cli.core.verify.geometry import points_np, segments_np, world_clearance_np
from spacearm_cli.core.warmup import warm_up
from spacearm_cli.core.world import Shapes
from spacearm_cli.runner import verify
from spacearm_cli.scenario import load_scenario, planner_options

ROOT = Path(__file__).resolve().parents[2]
SCENES = ("xie2020_case2", "cluttered", "narrow_passage", "spacecraft_bus")
TARGET_RATIO = 10.0  # spacearm's median >= 10x faster than MPlib's, on every scene
PENETRATION_STEP = 1e-3  # [rad] max |Δq_i| between the samples a rejected path's depth is measured at
SPLINE_DT = 0.01  # [s] MPlib TOPP sampling
SPLINE_REFINE = 10  # chords of the spline samples subdivided this many times for the sample check


# --- verification -------------------------------------------------------------------------------------------


def densified(Q: FloatArray, step: float) -> FloatArray:
    """The piecewise-linear path through Q (K, N) [rad] sampled with at most `step` [rad] per joint."""
    out = [Q[:1]]
    for a, b in itertools.pairwise(Q):
        m = max(1, int(np.ceil(float(np.max(np.abs(b - a))) / step)))
        s = np.arange(1, m + 1)[:, None] / m
        out.append(a + s * (b - a))
    return np.concatenate(out)


def lowest_clearance(problem: Problem, Q: FloatArray, step: float = PENETRATION_STEP) -> float:
    """Least clearance [m] to everything (obstacles, body, checked link pairs) along the piecewise-linear
    path Q, sampled every `step` [rad] (in chunks, to bound memory)."""
    D = densified(Q, step)
    low = np.inf
    for k in range(0, D.shape[0], 4096):
        low = min(low, float(world_clearance_np(problem, segments_np(problem.chain, D[k : k + 4096])).min()))
    return low


def certify_path(problem: Problem, Q: FloatArray, dense: bool = False) -> dict[str, Any]:
    """Spacearm's verifier on the piecewise-linear path Q (K, N) [rad]: passed, its first failures and, when
    rejected, the deepest penetration along the path [m] (0 when none of the samples collides). `dense`
    (a spline's samples): the samples are checked first, and `verify_path` runs only if none collides."""
    if Q.shape[0] == 0:
        return {"passed": False, "failures": ["empty path"], "penetration_m": None}
    if dense:
        low = lowest_clearance(
            problem, Q, float(np.max(np.abs(np.diff(Q, axis=0)), initial=0.0)) / SPLINE_REFINE or 1.0
        )
        if low <= 0.0:
            return {"passed": False, "failures": ["a sample collides"], "penetration_m": -low}
    v = verify_path(problem, Q, points_np(problem.chain, Q))
    rec: dict[str, Any] = {"passed": v.passed, "failures": v.failures[:3], "penetration_m": None}
    if not v.passed:
        rec["penetration_m"] = max(0.0, -lowest_clearance(problem, Q))
    else:
        rec["min_clearance_m"] = v.min_clearance
    return rec


# --- one run of each planner --------------------------------------------------------------------------------


def spacearm_once(
    problem: Problem, options: RRTConnectOptions, seed: int, goals: FloatArray | None
) -> dict[str, Any]:
    """One spacearm RRT-Connect plan (to `goals`, or its own IK goals when None), verified."""
    t0 = time.perf_counter()
    res = plan_rrt_connect(problem, options, np.random.default_rng(seed), goals=goals)
    wall = time.perf_counter() - t0
    rec: dict[str, Any] = {
        "seed": seed,
        "success": res.status.success,
        "status": res.status.value,
        "wall_s": wall,
        "planning_s": res.planning_s,
        "iterations": res.iterations,
    }
    if res.status.success:
        path = res.found_path(problem)
        v = verify(problem, res, path)
        assert v is not None
        rec.update(
            {
                "nodes": path.nodes,
                "passed": v.passed,
                "failures": v.failures[:3],
                "min_clearance_m": v.min_clearance,
            }
        )
        if not v.passed:
            rec["penetration_m"] = max(0.0, -lowest_clearance(problem, path.q))
    return rec


def peer_once(problem: Problem, run: PeerRun, seed: int) -> dict[str, Any]:
    """A peer's run as a record, its path (and spline) verified."""
    rec: dict[str, Any] = {
        "seed": seed,
        "success": run.success,
        "status": run.status,
        "wall_s": run.planning_s,
    }
    if run.success:
        rec["nodes"] = int(run.q_path.shape[0])
        rec["path"] = certify_path(problem, run.q_path)
        if run.spline_q is not None:
            rec["topp_s"] = run.topp_s
            rec["spline_samples"] = int(run.spline_q.shape[0])
            rec["spline"] = certify_path(problem, run.spline_q, dense=True)
    return rec


# --- summaries ----------------------------------------------------------------------------------------------


def _ms(values: list[float], q: float | None = None) -> float | None:
    if not values:
        return None
    return 1e3 * (statistics.median(values) if q is None else float(np.percentile(values, q)))


def summarise(recs: list[dict[str, Any]], key: str = "path") -> dict[str, Any]:
    """Median / p95 wall time [ms] over successful runs, success rate, rejected paths and splines with
    their deepest penetration [m]."""
    ok = [r for r in recs if r["success"]]
    out: dict[str, Any] = {
        "runs": len(recs),
        "success": len(ok),
        "success_rate": len(ok) / len(recs) if recs else None,
        "median_ms": _ms([r["wall_s"] for r in ok]),
        "p95_ms": _ms([r["wall_s"] for r in ok], 95),
    }
    if ok and "planning_s" in ok[0]:
        out["median_planning_ms"] = _ms([r["planning_s"] for r in ok])
        rejected = [r for r in ok if not r["passed"]]
        out["rejected"] = len(rejected)
        out["max_penetration_m"] = max((r.get("penetration_m") or 0.0 for r in rejected), default=None)
    elif ok:
        for part in ("path", "spline"):
            if part not in ok[0]:
                continue
            rejected = [r[part] for r in ok if not r[part]["passed"]]
            out[f"{part}_rejected"] = len(rejected)
            out[f"{part}_max_penetration_m"] = max(
                (r["penetration_m"] or 0.0 for r in rejected), default=None
            )
            out[f"{part}_failure_kinds"] = sorted(
                {f.split(" (")[0].split(":")[0] for r in rejected for f in r["failures"]}
            )
        if "topp_s" in ok[0]:
            out["median_with_topp_ms"] = _ms([r["wall_s"] + r["topp_s"] for r in ok])
    out["records"] = recs
    return out


# --- the benchmark ------------------------------------------------------------------------------------------


def available_peers(wanted: list[str]) -> dict[str, str]:
    """Each wanted peer's status: "ok", or why it is skipped in this process."""
    out: dict[str, str] = {}
    for name in wanted:
        if name == "mplib":
            if int(np.__version__.split(".")[0]) >= 2:
                out[name] = f"skipped (MPlib 0.2.1 needs numpy < 2 and crashes under numpy {np.__version__})"
                continue
            try:
                import mplib  # noqa: F401
            except ImportError as exc:
                out[name] = f"skipped (not installed: {exc})"
                continue
        elif name == "pyroboplan":
            try:
                import pinocchio  # noqa: F401
                import pyroboplan.planning.rrt  # noqa: F401
            except ImportError as exc:
                out[name] = f"skipped (not installed: {exc})"
                continue
        out[name] = "ok"
    return out


def bench_scene(scene: str, args: argparse.Namespace, peers: dict[str, str], folder: Path) -> dict[str, Any]:
    """One scene: the checks, then the interleaved runs, summarised."""
    loaded = load_scenario(ROOT / "scenarios" / f"{scene}.yaml")
    problem = loaded.to_problem()
    assert problem.self_collision and problem.link_pairs.shape[0] > 0, f"{scene}: self-collision is off"
    assert problem.mass is None, f"{scene}: a free-floating base (the peers plan fixed bases only)"
    options = planner_options(loaded.scenario, "rrt-connect")
    assert isinstance(options, RRTConnectOptions)
    pp: PeerProblem = peer_problem(problem, scene, folder)
    goals = pp.q_goal[None, :]
    plan_rrt_connect(problem, options, np.random.default_rng(12345), goals=goals)  # warm
    doc: dict[str, Any] = {
        "scenario": f"scenarios/{scene}.yaml",
        "q_start_rad": pp.q_start.tolist(),
        "q_goal_rad": pp.q_goal.tolist(),
        "box_rad": [pp.lo.tolist(), pp.hi.tolist()],
        "link_pairs": problem.link_pairs.tolist(),
        "body_shapes": len(problem.body),
        "obstacles": len(problem.obstacles),
        "options": {
            "spacearm": {"joint_step_rad": options.joint_step, "max_iterations": options.max_iterations}
        },
        "checks": {},
    }
    runners: dict[str, tuple[int, Callable[[int], PeerRun]]] = {}
    if peers.get("mplib") == "ok":
        mp = MplibPeer(pp, time_limit=args.time_limit, spline_dt=SPLINE_DT)
        doc["checks"]["mplib"] = mp.check()
        runners["mplib"] = (args.runs, lambda s: mp.plan(s + 1))

        def no_simplify(s: int) -> PeerRun:
            return mp.plan(s + 1, simplify=False)

        runners["mplib_no_simplify"] = (args.runs, no_simplify)
        doc["options"]["mplib"] = {
            "rrt_range_rad": mp.rrt_range,
            "simplify": True,
            "time_limit_s": args.time_limit,
            "spline_dt_s": SPLINE_DT,
        }
    if peers.get("pyroboplan") == "ok":
        pr = PyroboplanPeer(pp, time_limit=args.pyroboplan_time_limit)
        doc["checks"]["pyroboplan"] = pr.check()
        runners["pyroboplan"] = (args.pyroboplan_runs, pr.plan)
        doc["options"]["pyroboplan"] = {k: v for k, v in pr.options.items()}
    recs: dict[str, list[dict[str, Any]]] = {"spacearm": [], "spacearm_own_goals": []} | {
        k: [] for k in runners
    }
    load_before = os.getloadavg()
    if args.blocks:  # each planner's runs one after the other: every planner runs with warm caches
        recs["spacearm"] = [spacearm_once(problem, options, k, goals) for k in range(args.runs)]
        recs["spacearm_own_goals"] = [spacearm_once(problem, options, k, None) for k in range(args.runs)]
        for name, (n, fn) in runners.items():
            recs[name] = [peer_once(problem, fn(k), k) for k in range(n)]
    for k in range(0 if args.blocks else max([args.runs, *(n for n, _ in runners.values())])):
        if k < args.runs:
            recs["spacearm"].append(spacearm_once(problem, options, k, goals))
            recs["spacearm_own_goals"].append(spacearm_once(problem, options, k, None))
        for name, (n, fn) in runners.items():
            if k < n:
                recs[name].append(peer_once(problem, fn(k), k))
    doc["loadavg"] = [load_before, os.getloadavg()]
    doc["order"] = "blocks" if args.blocks else "interleaved"
    doc["results"] = {name: summarise(r) for name, r in recs.items()}
    base = doc["results"]["spacearm"]["median_ms"]
    doc["ratios_over_spacearm"] = {
        name: (s["median_ms"] / base if s["median_ms"] is not None and base else None)
        for name, s in doc["results"].items()
        if name != "spacearm"
    }
    return doc


def print_scene(doc: dict[str, Any]) -> None:
    """The scene's table: median, p95, success, rejected (path / spline, deepest penetration), ratio."""
    la = doc["loadavg"]
    print(
        f"\n{doc['scenario']}: {doc['obstacles']} obstacles, {doc['body_shapes']} body shapes, "
        f"{len(doc['link_pairs'])} self-collision link pairs; load average {la[0][0]:.2f} -> {la[1][0]:.2f}"
    )
    print(
        f"  {'planner':<22}{'median ms':>11}{'p95 ms':>10}{'success':>10}{'rejected path':>22}"
        f"{'rejected spline':>24}{'x spacearm':>12}"
    )
    for name, s in doc["results"].items():
        med = "—" if s["median_ms"] is None else f"{s['median_ms']:.2f}"
        p95 = "—" if s["p95_ms"] is None else f"{s['p95_ms']:.2f}"
        if "rejected" in s:
            path = f"{s['rejected']}/{s['success']}"
            if s["rejected"]:
                path += f" ({1e3 * (s['max_penetration_m'] or 0.0):.2f} mm)"
            spline = ""
        else:
            path = spline = ""
            if "path_rejected" in s:
                path = f"{s['path_rejected']}/{s['success']}"
                if s["path_rejected"]:
                    path += f" ({1e3 * (s['path_max_penetration_m'] or 0.0):.2f} mm)"
            if "spline_rejected" in s:
                spline = f"{s['spline_rejected']}/{s['success']}"
                if s["spline_rejected"]:
                    spline += f" ({1e3 * (s['spline_max_penetration_m'] or 0.0):.2f} mm)"
        r = doc["ratios_over_spacearm"].get(name)
        ratio = "1" if name == "spacearm" else ("—" if r is None else f"{r:.1f}")
        print(
            f"  {name:<22}{med:>11}{p95:>10}{s['success']:>5}/{s['runs']:<4}{path:>22}{spline:>24}{ratio:>12}"
        )
    s = doc["results"]["spacearm"]
    if s.get("median_planning_ms") is not None:
        print(f"  spacearm compiled planning_s median {s['median_planning_ms']:.3f} ms")
    for name, s in doc["results"].items():
        if s.get("median_with_topp_ms") is not None:
            print(
                f"  {name} with TOPP: median {s['median_with_topp_ms']:.2f} ms; "
                f"spline rejections: {s.get('spline_failure_kinds')}"
            )


# --- scaling: MPlib's time per plan against obstacles and joints --------------------------------------------


SCALING_OBSTACLES = (1, 3, 10, 30, 100, 300)
SCALING_JOINTS = (3, 5, 7, 10, 15, 20, 30)
# MPlib's simplifyMax has no time limit: at 20 joints it took 132-212 s per plan (4 runs measured), so the
# simplified setting is measured up to 15 joints only.
SCALING_SIMPLIFY_MAX_JOINTS = 15
SCALING_SIMPLIFY_NOTE = "simplified plans not measured: simplifyMax took 132-212 s per plan at 20 joints"


def scaling_problems(rng: np.random.Generator) -> list[tuple[str, int, Problem]]:
    """The scaling scenes of `bench_scaling` made plannable (a reachable target): the paper's Case 2 with M
    random mixed shapes free of its start (`random_free_shapes`, 0.05 m gap), and generated N-joint arms
    (`generated_arm`, start 0.3 rad on every joint, 3 spheres of 0.1 m) with the target at the end-effector
    of a random configuration ``q_start + U(-1, 1)`` rad."""
    from bench_scaling import generated_arm, random_free_shapes, random_free_spheres

    paper = load_scenario(ROOT / "scenarios" / "xie2020_case2.yaml").to_problem()
    out: list[tuple[str, int, Problem]] = []
    for m in SCALING_OBSTACLES:
        shapes = random_free_shapes(paper.chain, np.asarray(paper.q_start), m, 0.05, rng)
        out.append(
            ("obstacles", m, Problem(paper.chain, paper.q_start, paper.target, paper.tolerance, shapes))
        )
    for n in SCALING_JOINTS:
        chain = generated_arm(n)
        q0 = np.full(n, 0.3)
        spheres = random_free_spheres(chain, q0, 3, 0.1, 0.05, rng)
        target = points_np(chain, (q0 + rng.uniform(-1.0, 1.0, n))[None, :])[0, -1]
        out.append(("joints", n, Problem(chain, q0, target, 0.02, Shapes(spheres=spheres))))
    return out


def scaling(args: argparse.Namespace, folder: Path, save: Callable[[dict[str, Any]], None]) -> dict[str, Any]:
    """MPlib's time per plan [ms] (RRTConnect with simplification, as in the scenes; median over `args.runs`
    seeds, successful runs) against obstacle count and joint count, with spacearm's RRT-Connect to the same
    goal configuration in the same process, run by run. `save(partial)` is called after every point (a
    long run keeps what it measured); one progress line per point."""
    out: dict[str, Any] = {"obstacles": [], "joints": []}
    for kind, x, problem in scaling_problems(np.random.default_rng(2026)):
        try:
            pp = peer_problem(problem, f"{kind}{x}", folder)
        except AssertionError as exc:  # no collision-free IK goal: the point is left out, and said so
            out[kind].append({kind: x, "skipped": str(exc)})
            continue
        mp = MplibPeer(pp, time_limit=args.time_limit)
        checks = mp.check()
        options = RRTConnectOptions()
        goals = pp.q_goal[None, :]
        plan_rrt_connect(problem, options, np.random.default_rng(12345), goals=goals)  # warm
        t_mp: list[float] = []
        t_raw: list[float] = []
        t_sa: list[float] = []
        ok_mp = ok_raw = ok_sa = 0
        simplify = problem.chain.n_joints <= SCALING_SIMPLIFY_MAX_JOINTS
        for s in range(args.runs):
            if simplify:
                r = mp.plan(s + 1)
                ok_mp += r.success
                if r.success:
                    t_mp.append(r.planning_s)
            r = mp.plan(s + 1, simplify=False)
            ok_raw += r.success
            if r.success:
                t_raw.append(r.planning_s)
            t0 = time.perf_counter()
            res = plan_rrt_connect(problem, options, np.random.default_rng(s), goals=goals)
            if res.status.success:
                ok_sa += 1
                t_sa.append(time.perf_counter() - t0)
        mp_ms, raw_ms, sa_ms = _ms(t_mp), _ms(t_raw), _ms(t_sa)
        out[kind].append(
            {
                kind: x,
                "mplib_ms_per_plan": mp_ms,
                "mplib_p95_ms": _ms(t_mp, 95),
                "mplib_success_rate": ok_mp / args.runs if simplify else None,
                "mplib_note": None if simplify else SCALING_SIMPLIFY_NOTE,
                "mplib_no_simplify_ms_per_plan": raw_ms,
                "mplib_no_simplify_p95_ms": _ms(t_raw, 95),
                "mplib_no_simplify_success_rate": ok_raw / args.runs,
                "ratio_mplib_no_simplify_over_spacearm": None
                if raw_ms is None or not sa_ms
                else raw_ms / sa_ms,
                "spacearm_ms_per_plan": sa_ms,
                "spacearm_success_rate": ok_sa / args.runs,
                "ratio_mplib_over_spacearm": None if mp_ms is None or not sa_ms else mp_ms / sa_ms,
                "fk_max_error": checks["fk_max_error"],
                "loadavg_1min": os.getloadavg()[0],
            }
        )
        print(
            f"  {kind} {x}: MPlib {mp_ms} / {raw_ms} (no simplify) ms, spacearm {sa_ms} ms per plan",
            flush=True,
        )
        save(out)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--runs", type=int, default=50, help="spacearm and MPlib runs per scene (seeds 0..N-1)"
    )
    parser.add_argument("--pyroboplan-runs", type=int, default=10, help="pyroboplan runs per scene")
    parser.add_argument("--scenes", nargs="+", default=list(SCENES), choices=SCENES)
    parser.add_argument(
        "--peers", nargs="+", default=["mplib", "pyroboplan"], choices=["mplib", "pyroboplan"]
    )
    parser.add_argument("--time-limit", type=float, default=5.0, help="MPlib's limit per run [s]")
    parser.add_argument(
        "--pyroboplan-time-limit", type=float, default=10.0, help="pyroboplan's limit per run [s]"
    )
    parser.add_argument(
        "--urdf-dir", type=Path, help="where the peers' URDF/SRDF go (default: a temporary folder)"
    )
    parser.add_argument(
        "--scaling", action="store_true", help="MPlib's time per plan against obstacles and joints (JSON)"
    )
    parser.add_argument(
        "--blocks",
        action="store_true",
        help="run each planner's runs one after the other instead of interleaved (on a quiet machine: a "
        "sub-millisecond plan run between a peer's plans finds the CPU's caches cold)",
    )
    parser.add_argument("--json", type=Path, help="also write the records here")
    args = parser.parse_args()

    warm_up(["rrt-connect"], floating=False, ik=False)
    peers = available_peers(args.peers)
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.urdf_dir or Path(tmp)
        if args.scaling:
            assert peers.get("mplib") == "ok", peers.get("mplib")
            head = {"machine": machine_line(), "runs": args.runs, "time_limit_s": args.time_limit}

            def save(partial: dict[str, Any]) -> None:
                write_json(args.json, {**head, "scaling": partial, "loadavg": os.getloadavg()})

            save(scaling(args, folder, save))
            return
        print("Peers: spacearm rrt-connect, MPlib RRTConnect, pyroboplan RRT-Connect; " + machine_line())
        for name, status in peers.items():
            print(f"  {name}: {status}")
        scenes = [bench_scene(scene, args, peers, folder) for scene in args.scenes]
    for doc in scenes:
        print_scene(doc)
    met: dict[str, Any] = {}
    for doc in scenes:
        sa = doc["results"]["spacearm"]
        own = doc["results"]["spacearm_own_goals"]
        met[doc["scenario"]] = {
            "spacearm_all_certified": sa["rejected"] == 0 and own["rejected"] == 0 and sa["success"] > 0
        }
        for name in ("mplib", "mplib_no_simplify"):
            r = doc["ratios_over_spacearm"].get(name)
            met[doc["scenario"]][f"ratio_{name}_ge_10"] = None if r is None else r >= TARGET_RATIO
    print("\ntargets (spacearm >= 10x MPlib's median, every spacearm path certified):")
    for scene, m in met.items():
        words = []
        for name in ("mplib", "mplib_no_simplify"):
            v = m[f"ratio_{name}_ge_10"]
            words.append(f"vs {name} " + ("skipped" if v is None else ("met" if v else "NOT met")))
        certified = "all certified" if m["spacearm_all_certified"] else "NOT all certified"
        print(f"  {scene}: {', '.join(words)}; spacearm paths {certified}")
    write_json(args.json, {"machine": machine_line(), "peers": peers, "scenes": scenes, "targets_met": met})


if __name__ == "__main__":
    main()
