"""IK to 1e-4 m on 1000 random reachable targets: spacearm `fabrik` and `dls` against roboticstoolbox-python.

Targets are those of `spacearm bench-ik`: FK of uniform random configurations within the limits (±pi
where unlimited), `spacearm_cli.bench.random_reachable_targets` with ``np.random.default_rng(seed)``;
every solve starts from the paper's start configuration; success is |p_E − target| <= 1e-4 m,
recomputed here with spacearm's FK for every solver. Budget: 1000 iterations per solve (the CLI's
default).

spacearm is timed two ways, and both are printed:

- ``per solve, from Python``: `solve_with_code` (the entry `bench-ik` times) called once per target with
  `time.perf_counter` around it; the median over the 1000 targets (includes numba's dispatch, ~1 µs);
- ``in one compiled batch``: `solve_many` over all 1000 targets in one call; the median over repeats of
  the batch, divided by 1000 (a mean per solve inside the compiled loop, no dispatch).

Baseline (same targets, same run): roboticstoolbox-python's C++ Levenberg-Marquardt
``robot.ets().ik_LM(Tep, q0=q_start, mask=[1,1,1,0,0,0], tol=5e-9, ilimit=100, slimit=1)`` on the paper
arm built as a `DHRobot` of `RevoluteMDH` links from the scenario's DH table, the end-effector row as
the tool (its FK is asserted equal to spacearm's to 1e-9 m on random configurations first). RTB's tol
is on E = ½ eᵀ e, so 5e-9 is |e| <= 1e-4 m. `robot.ets()` is used because `robot.ik_LM` on a DHRobot
with a tool applies the tool twice. Two variants: ``joint_limits=True`` (RTB rejects a solution outside
its default ±pi limits and, with slimit=1, fails) and ``joint_limits=False`` with the answer wrapped
into (−pi, pi] afterwards (the same pose for revolute joints; joint 7's limit is a full turn), the
fairer one and the one the ratio uses. Per-solve medians from Python (RTB's Python API is how a
user calls it).

    python benchmarks/peers/bench_ik_baselines.py [--targets 1000] [--seed 0] [--json FILE]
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
from benchlib import machine_line, median_time, print_head, write_json_with_load

from spacearm_cli.bench import random_reachable_targets
from spacearm_cli.core.ik.solve import solve_many, solve_with_code, solver_code
from spacearm_cli.core.kinematics import joint_positions, joint_positions_batch
from spacearm_cli.core.types import Chain
from spacearm_cli.core.warmup import warm_up
from spacearm_cli.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "xie2020_case2.yaml"
TOL = 1e-4  # [m]
MAX_ITERS = 1000
RTB_TOL = 0.5 * TOL**2  # RTB's tol is on ½ eᵀ e
RTB_ILIMIT = 100
SOLVERS = ("fabrik", "dls")
# Targets: success rate, median per solve [µs], speed-up over RTB.
TARGET_SUCCESS = 0.995
TARGET_MEDIAN_US = 20.0
TARGET_RATIO = 4.0


def spacearm_records(chain: Chain, q0: np.ndarray, targets: np.ndarray, name: str) -> dict[str, Any]:
    """Per-solve timings from Python, the compiled batch, success recomputed with spacearm's FK."""
    arm = chain.arrays
    lo, hi = arm.lo, arm.hi
    code = solver_code(name)
    q = np.empty(chain.n_joints)
    scratch = np.empty(MAX_ITERS)
    times, Q, iters = [], np.empty((len(targets), chain.n_joints)), []
    q[:] = q0
    solve_with_code(code, arm, q, targets[0], MAX_ITERS, TOL, scratch)  # warm
    for j in range(targets.shape[0]):
        q[:] = q0
        t0 = time.perf_counter()
        it, _ = solve_with_code(code, arm, q, targets[j], MAX_ITERS, TOL, scratch)
        times.append(time.perf_counter() - t0)
        Q[j] = q
        iters.append(int(it))
    err = np.linalg.norm(joint_positions_batch(chain.arrays, Q)[:, -1] - targets, axis=1)
    within = bool(np.all((lo <= Q) & (hi >= Q)))
    q0c = np.ascontiguousarray(q0, dtype=np.float64)
    batch_s = median_time(lambda: solve_many(code, arm, q0c, targets, MAX_ITERS, TOL), 1, 7)
    _, b_errs = solve_many(code, arm, q0c, targets, MAX_ITERS, TOL)
    return {
        "solver": f"spacearm {name}",
        "success_rate": float(np.mean(err <= TOL)),
        "batch_success_rate": float(np.mean(b_errs <= TOL)),
        "median_us": 1e6 * statistics.median(times),
        "p95_us": 1e6 * float(np.percentile(times, 95)),
        "mean_us": 1e6 * statistics.fmean(times),
        "batch_mean_us": 1e6 * batch_s / len(targets),
        "median_iterations": float(np.median(iters)),
        "median_error_m": float(np.median(err)),
        "all_within_limits": within,
    }


def rtb_robot(chain: Chain) -> Any:
    """The paper arm as an RTB DHRobot of RevoluteMDH links, the end-effector row as the tool."""
    import roboticstoolbox as rtb
    from spatialmath import SE3

    links = []
    for i, (a, alpha, d, theta) in enumerate(chain.dh):
        lo, hi = chain.limits[i]
        qlim = [lo, hi] if np.isfinite(lo) and np.isfinite(hi) else None
        links.append(rtb.RevoluteMDH(a=a, alpha=alpha, d=d, offset=theta, qlim=qlim))
    a, alpha, d, theta = chain.ee
    tool = SE3.Rx(alpha) * SE3.Tx(a) * SE3.Rz(theta) * SE3.Tz(d)  # modified DH, Eq. 2
    return rtb.DHRobot(links, tool=tool, name="xie2020")


def check_rtb_fk(ets: Any, chain: Chain, rng: np.random.Generator) -> float:
    """Largest |FK_rtb − FK_spacearm| of the end-effector over 200 random configurations [m]."""
    worst = 0.0
    for q in rng.uniform(-np.pi, np.pi, size=(200, chain.n_joints)):
        p_rtb = np.asarray(ets.fkine(q))[:3, 3]
        worst = max(worst, float(np.max(np.abs(p_rtb - joint_positions(chain.arrays, q)[-1]))))
    return worst


def rtb_records(
    ets: Any, chain: Chain, q0: np.ndarray, targets: np.ndarray, joint_limits: bool
) -> dict[str, Any]:
    lo, hi = chain.limits[:, 0], chain.limits[:, 1]
    Tep = np.eye(4)
    times, Q, iters = [], np.empty((len(targets), chain.n_joints)), []
    for j in range(-1, targets.shape[0]):  # j = -1: one untimed warm call
        Tep[:3, 3] = targets[max(j, 0)]
        t0 = time.perf_counter()
        sol = ets.ik_LM(
            Tep,
            q0=q0,
            mask=[1, 1, 1, 0, 0, 0],
            tol=RTB_TOL,
            ilimit=RTB_ILIMIT,
            slimit=1,
            joint_limits=joint_limits,
        )
        seconds = time.perf_counter() - t0
        if j >= 0:
            times.append(seconds)
            Q[j] = sol.q
            iters.append(int(sol.iterations))
    if not joint_limits:
        Q = np.mod(Q + np.pi, 2 * np.pi) - np.pi  # the same pose; within joint 7's [-pi, pi]
    err = np.linalg.norm(joint_positions_batch(chain.arrays, Q)[:, -1] - targets, axis=1)
    return {
        "solver": f"RTB ets().ik_LM, joint_limits={joint_limits}",
        "success_rate": float(np.mean(err <= TOL)),
        "median_us": 1e6 * statistics.median(times),
        "p95_us": 1e6 * float(np.percentile(times, 95)),
        "mean_us": 1e6 * statistics.fmean(times),
        "median_iterations": float(np.median(iters)),
        "median_error_m": float(np.median(err)),
        "all_within_limits": bool(np.all((lo <= Q) & (hi >= Q))),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", type=Path, help="also write the records here")
    args = parser.parse_args()

    warm_up()
    problem = load_scenario(SCENARIO).to_problem()
    chain = problem.chain
    q0 = np.array(problem.q_start)
    _, targets = random_reachable_targets(chain, args.targets, np.random.default_rng(args.seed))
    load_before = os.getloadavg()
    rows = [spacearm_records(chain, q0, targets, name) for name in SOLVERS]

    rtb: dict[str, Any] = {"status": "skipped (not installed)"}
    try:
        import roboticstoolbox

        rtb["version"] = roboticstoolbox.__version__
    except ImportError:
        pass
    else:
        ets = rtb_robot(chain).ets()
        fk_err = check_rtb_fk(ets, chain, np.random.default_rng(args.seed + 1))
        assert fk_err <= 1e-9, f"the RTB model's FK differs from spacearm's by {fk_err:.3g} m"
        rtb.update({"status": "measured", "fk_check_max_error_m": fk_err})
        rtb["rows"] = [rtb_records(ets, chain, q0, targets, jl) for jl in (True, False)]
        rows += rtb["rows"]
    load_after = os.getloadavg()

    baseline = rtb["rows"][1]["median_us"] if rtb["status"] == "measured" else None
    targets_met = {}
    for r in rows[: len(SOLVERS)]:
        r["ratio_rtb_over_spacearm"] = baseline / r["median_us"] if baseline else None
        r["ratio_rtb_over_spacearm_batch"] = baseline / r["batch_mean_us"] if baseline else None
        name = r["solver"].split()[1]
        targets_met[name] = {
            "success": r["success_rate"] >= TARGET_SUCCESS,
            "median": r["median_us"] <= TARGET_MEDIAN_US,
            "ratio": None if baseline is None else r["ratio_rtb_over_spacearm"] >= TARGET_RATIO,
        }

    print(
        f"IK to {TOL:g} m, {args.targets} random reachable targets (seed {args.seed}), paper start; "
        + machine_line()
    )
    print(
        f"load average before/after: {load_before[0]:.2f} / {load_after[0]:.2f} "
        "(2 cores; above 1 other jobs may inflate the times)"
    )
    if rtb["status"] == "measured":
        print(
            f"roboticstoolbox-python {rtb['version']}: FK check vs spacearm "
            f"{rtb['fk_check_max_error_m']:.1e} m (<= 1e-9)"
        )
    else:
        print(f"roboticstoolbox-python baseline: {rtb['status']}")
    head = (
        f"{'solver':<40}{'success':>9}{'median µs':>11}{'p95 µs':>9}{'mean µs':>9}{'batch µs':>10}"
        f"{'iters':>7}{'RTB/this':>10}"
    )
    print_head(head)
    for r in rows:
        ratio = r.get("ratio_rtb_over_spacearm")
        batch = r.get("batch_mean_us")
        print(
            f"{r['solver']:<40}{r['success_rate']:>8.1%} {r['median_us']:>10.2f}{r['p95_us']:>9.1f}"
            f"{r['mean_us']:>9.2f}{'' if batch is None else f'{batch:.2f}':>10}{r['median_iterations']:>7.0f}"
            f"{'' if ratio is None else f'{ratio:.1f}x':>10}"
        )
    print(
        f"targets: success >= {TARGET_SUCCESS:.1%}, median <= {TARGET_MEDIAN_US:g} µs, "
        f">= {TARGET_RATIO:g}x RTB (ratio of medians, RTB with joint_limits=False);\n"
        "'batch' = mean per solve inside one solve_many call (no dispatch), 'mean' the same from Python"
    )
    for name, met in targets_met.items():
        print(
            f"  {name}: "
            + ", ".join(
                f"{k} {'met' if v else ('skipped' if v is None else 'NOT met')}" for k, v in met.items()
            )
        )
    if args.json:
        doc = {
            "seed": args.seed,
            "targets": args.targets,
            "tolerance_m": TOL,
            "max_iterations": MAX_ITERS,
            "rtb": {k: v for k, v in rtb.items() if k != "rows"},
            "rows": rows,
            "targets_met": targets_met,
        }
        write_json_with_load(args.json, doc, load_before, load_after)


if __name__ == "__main__":
    main()
