"""Kernel micro-benchmarks on the paper arm: FK, batched FK, clearance, certified edge check, compile.

Prints medians (warm, after compilation) and the ratio to a plain-numpy FK baseline run in the same
process. Two timings per kernel: called from Python (includes numba's dispatch, ~0.1-0.3 µs) and
inside a compiled loop (what the planner's inner loop pays).

    python benchmarks/suite/bench_kernels.py [--json FILE]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/: benchlib
from benchlib import machine_line, median_time, numpy_frames, write_json
from numba import njit

from spacearm_cli.core.collision import clearance
from spacearm_cli.core.edges import edge_check
from spacearm_cli.core.kinematics import (
    joint_positions,
    joint_positions_batch,
    joint_positions_into,
    link_segments_batch,
    link_segments_into,
)
from spacearm_cli.core.warmup import warm_up
from spacearm_cli.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]


def numpy_fk(dh: np.ndarray, ee: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Baseline: joint positions from the plain-numpy 4x4 products of Eq. 2-3."""
    return np.array([T[:3, 3] for T in numpy_frames(dh, ee, q)])


@njit(cache=True)
def _loop_fk(arm, Q, out):  # type: ignore[no-untyped-def]
    acc = 0.0
    for k in range(Q.shape[0]):
        joint_positions_into(arm, Q[k], out)
        acc += out[-1, 0]
    return acc


@njit(cache=True)
def _loop_fk_clearance(arm, scene, Q, segments):  # type: ignore[no-untyped-def]
    acc = 0.0
    for k in range(Q.shape[0]):
        link_segments_into(arm, Q[k], segments)
        c, _, _, _ = clearance(arm, scene, segments)
        acc += c
    return acc


@njit(cache=True)
def _loop_edges(arm, scene, Q0, Q1):  # type: ignore[no-untyped-def]
    steps = 0
    for k in range(Q0.shape[0]):
        _, _, _, n = edge_check(arm, scene, Q0[k], Q1[k])
        steps += n
    return steps


WARM_UP_SNIPPET = (
    "import time; t = time.perf_counter(); from spacearm_cli.core.warmup import warm_up; warm_up(); "
    "print(time.perf_counter() - t)"
)


def compile_times() -> dict[str, float]:
    """Cold compile (empty numba cache) and cached load, each in a fresh interpreter [s]."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}

        def run() -> float:
            cmd = [sys.executable, "-c", WARM_UP_SNIPPET]
            return float(subprocess.run(cmd, env=env, check=True, capture_output=True, text=True).stdout)

        return {"cold_compile_s": run(), "cached_load_s": run()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=Path, help="also write the records here")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    warm_up()
    problem = load_scenario(ROOT / "scenarios" / "xie2020_case2.yaml").to_problem()
    ch = problem.chain
    dh, ee, arm = ch.dh, ch.ee, ch.arrays
    scene = problem.scene_arrays(1e-4, 100000)
    rng = np.random.default_rng(args.seed)
    Q = rng.uniform(-np.pi, np.pi, size=(1000, ch.n_joints))
    q = Q[0].copy()
    out = np.empty((ch.n_joints + 1, 3))
    segments = np.empty((arm.radii.shape[0], 2, 3))
    # RRT-like edges: from random collision-free configurations, joint steps of about 0.1 rad each.
    pts = link_segments_batch(arm, Q)
    free = np.array([clearance(arm, scene, p)[0] > 0 for p in pts])
    Q0 = Q[free][:200]
    Q1 = Q0 + rng.normal(0, 0.1, size=Q0.shape)
    for _ in range(3):  # compile the loops
        _loop_fk(arm, Q[:2], out), _loop_fk_clearance(arm, scene, Q[:2], segments)
        _loop_edges(arm, scene, Q0[:2], Q1[:2])

    rec: dict[str, float] = {}
    rec["numpy_fk_us"] = median_time(lambda: numpy_fk(dh, ee, q), 300) * 1e6
    rec["fk_python_call_us"] = median_time(lambda: joint_positions(arm, q), 20000) * 1e6
    rec["fk_in_loop_us"] = median_time(lambda: _loop_fk(arm, Q, out), 20) / len(Q) * 1e6
    rec["fk_batch_1000_us"] = median_time(lambda: joint_positions_batch(arm, Q), 50) * 1e6
    p0 = link_segments_batch(arm, q[None, :])[0]
    rec["clearance_python_call_us"] = median_time(lambda: clearance(arm, scene, p0), 20000) * 1e6
    rec["fk_plus_clearance_in_loop_us"] = (
        median_time(lambda: _loop_fk_clearance(arm, scene, Q, segments), 20) / len(Q) * 1e6
    )
    rec["edge_check_in_loop_us"] = median_time(lambda: _loop_edges(arm, scene, Q0, Q1), 5) / len(Q0) * 1e6
    rec["edge_check_mean_steps"] = _loop_edges(arm, scene, Q0, Q1) / len(Q0)
    rec.update(compile_times())

    rows = [
        ("FK, plain numpy (baseline)", rec["numpy_fk_us"], "µs", 1.0),
        (
            "FK, numba, called from Python",
            rec["fk_python_call_us"],
            "µs",
            rec["numpy_fk_us"] / rec["fk_python_call_us"],
        ),
        (
            "FK, numba, in a compiled loop",
            rec["fk_in_loop_us"],
            "µs",
            rec["numpy_fk_us"] / rec["fk_in_loop_us"],
        ),
        (
            "batched FK, 1000 configurations",
            rec["fk_batch_1000_us"],
            "µs",
            1000 * rec["numpy_fk_us"] / rec["fk_batch_1000_us"],
        ),
        ("clearance of one configuration (7 links x 3 spheres)", rec["clearance_python_call_us"], "µs", None),
        ("FK + clearance, in a compiled loop", rec["fk_plus_clearance_in_loop_us"], "µs", None),
        (
            f"certified edge check, dq ~ N(0, 0.1 rad), {rec['edge_check_mean_steps']:.1f} steps avg",
            rec["edge_check_in_loop_us"],
            "µs",
            None,
        ),
        ("one-time compile of all kernels (empty cache)", rec["cold_compile_s"], "s", None),
        ("loading the cached kernels", rec["cached_load_s"], "s", None),
    ]
    print("spacearm kernel benchmark — paper arm (7 joints, 3 spheres); " + machine_line())
    print(f"{'what':<62} {'median':>10}   {'vs numpy FK':>11}")
    for name, value, unit, ratio in rows:
        r = f"{ratio:>10.0f}x" if ratio else ""
        print(f"{name:<62} {value:>8.3f} {unit:<2} {r:>11}")
    if args.json:
        write_json(args.json, {"seed": args.seed, **rec})


if __name__ == "__main__":
    main()
