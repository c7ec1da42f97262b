"""Re-verification against planning, per shipped scenario: what the independent verifier costs.

For each shipped scenario (its own planner), plans seeds 0..N-1 and re-verifies each found path twice in
this process: with the verifier's compiled certificates (`core.verify.compiled.COMPILED`, what `spacearm`
runs) and, as the baseline, with their numpy references (`core.verify.geometry.NUMPY`: numpy FK, momentum
and bisection, the compiled distance gufuncs; what it ran before). Prints the median planning time, the
two median verification times, their ratio, and verification over planning. Both verifications must
agree on the verdict and the least clearances: to the last bit on a fixed base, to 1e-12 m free-floating
(the compiled Eq. 7 is an elimination of its own, not LAPACK's).

    python benchmarks/suite/bench_verify.py [--seeds 5] [--json FILE]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/: benchlib
from benchlib import machine_line, write_json

from spacearm_cli.core.verify import verify_path
from spacearm_cli.core.verify.geometry import NUMPY
from spacearm_cli.core.warmup import warm_up
from spacearm_cli.runner import solve, verify
from spacearm_cli.scenario import load_scenario, planner_options

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def measure(path: Path, seeds: int) -> dict[str, Any]:
    """Median planning and verification times [s] of `path`'s scenario over `seeds` seeds."""
    loaded = load_scenario(path)
    problem, options = loaded.to_problem(), planner_options(loaded.scenario, None)
    plan_s, fast_s, slow_s = [], [], []
    for seed in range(seeds):
        result = solve(problem, options, seed)
        if not result.status.success:
            continue
        found = result.found_path(problem)
        t0 = time.perf_counter()
        fast = verify(problem, result, found)
        t1 = time.perf_counter()
        poses = found.base if problem.mass is not None else None
        slow = verify_path(problem, found.q, found.points, poses, problem.rk4_steps, ev=NUMPY)
        t2 = time.perf_counter()
        assert fast is not None
        tol = 0.0 if problem.mass is None else 1e-12
        assert fast.passed == slow.passed, path.name
        assert abs(fast.min_clearance - slow.min_clearance) <= tol, path.name
        assert abs((fast.min_self_clearance or 0.0) - (slow.min_self_clearance or 0.0)) <= tol, path.name
        plan_s.append(result.planning_s)
        fast_s.append(t1 - t0)
        slow_s.append(t2 - t1)
    if not plan_s:
        return {"scenario": path.stem, "paths": 0}
    p, f, s = (statistics.median(v) for v in (plan_s, fast_s, slow_s))
    return {
        "scenario": path.stem,
        "paths": len(plan_s),
        "planning_s": p,
        "verify_s": f,
        "verify_numpy_s": s,
        "speedup": s / f,
        "verify_over_planning": f / p,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    warm_up()
    print(machine_line())
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())} (before)")
    rows = [measure(path, args.seeds) for path in sorted(SCENARIOS.glob("*.yaml"))]
    print(
        f"{'scenario':<30}{'paths':>6}{'plan ms':>9}{'verify ms':>11}{'numpy ms':>10}{'speed-up':>9}"
        f"{'verify/plan':>12}"
    )
    for r in rows:
        if not r["paths"]:
            print(f"{r['scenario']:<30}{0:>6}")
            continue
        print(
            f"{r['scenario']:<30}{r['paths']:>6}{1e3 * r['planning_s']:>9.1f}{1e3 * r['verify_s']:>11.1f}"
            f"{1e3 * r['verify_numpy_s']:>10.1f}{r['speedup']:>8.1f}x{r['verify_over_planning']:>11.1f}x"
        )
    load = os.getloadavg()
    print(f"load average {' '.join(f'{x:.2f}' for x in load)} (after)")
    write_json(args.json, {"machine": machine_line(), "load": load, "seeds": args.seeds, "scenarios": rows})


if __name__ == "__main__":
    main()
