"""Shared helpers of the benchmark scripts: timing, the plain-numpy baseline, the machine line."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from spacearm_cli import bench
from spacearm_cli.core.planning.options import PlannerOptions
from spacearm_cli.core.types import Problem
from spacearm_cli.core.warmup import warm_up
from spacearm_cli.scenario import LoadedScenario, load_scenario, planner_options


def median_time(fn: Callable[[], object], number: int = 1, repeat: int = 15) -> float:
    """Median over `repeat` runs of the mean time of `number` calls of `fn` [s], after one warm call."""
    return bench.median_time(fn, number, repeat)


def dh_matrix(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """Modified-DH step RotX(alpha) TransX(a) RotZ(theta) TransZ(d) as a 4x4 matrix (Eq. 2)."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [[ct, -st, 0, a], [st * ca, ct * ca, -sa, -d * sa], [st * sa, ct * sa, ca, d * ca], [0, 0, 0, 1]]
    )


def numpy_frames(dh: np.ndarray, ee: np.ndarray, q: np.ndarray) -> list[np.ndarray]:
    """Baseline FK, as a direct numpy port would write it: T_base_1 .. T_base_N, T_base_E (Eq. 3)."""
    M = np.eye(4)
    out = []
    for i in range(dh.shape[0]):
        M = M @ dh_matrix(dh[i, 0], dh[i, 1], dh[i, 2], dh[i, 3] + q[i])
        out.append(M)
    out.append(M @ dh_matrix(*ee))
    return out


def warm_scenario(path: Path) -> tuple[LoadedScenario, Problem, PlannerOptions]:
    """Compile/load the kernels, then read scenario `path`: it, its problem, its default planner options."""
    warm_up()
    loaded = load_scenario(path)
    return loaded, loaded.to_problem(), planner_options(loaded.scenario)


def machine_line() -> str:
    """Processor, cores and library versions, printed at the top of every benchmark."""
    return (
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}, numpy {np.__version__}"
    )


def write_json(path: Path | None, doc: dict[str, Any]) -> None:
    """Write a script's `--json` document (nothing when no path was given), its folder created."""
    if path is None:
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=1) + "\n")


def write_json_with_load(
    path: Path | None, doc: dict[str, Any], load_before: tuple[float, ...], load_after: tuple[float, ...]
) -> None:
    """`write_json` of `doc` with the load averages around the measurements as its last key, "loadavg"."""
    write_json(path, {**doc, "loadavg": [load_before, load_after]})


def load_line(load_before: tuple[float, ...], load_after: tuple[float, ...]) -> str:
    """The printed 1-minute load averages before/after the measurements (others' jobs skew the times)."""
    return (
        f"load average before/after: {load_before[0]:.2f} / {load_after[0]:.2f} "
        "(2 cores; above 1, other jobs may inflate the times)"
    )


def print_head(head: str) -> None:
    """Print a table's header line and a rule of dashes as long, the tables' common top."""
    print(head)
    print("-" * len(head))


def run_tree_worker(tree: Path, script_text: str, args: list[str]) -> dict[int, Any]:
    """Run the worker script `script_text` with `args` by the spacearm of source tree `tree`, in a fresh
    process (the tree first on the path, run from inside it); its last stdout line, a JSON object keyed
    by seed."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    with tempfile.NamedTemporaryFile("w", suffix=".py", delete=False) as fh:
        fh.write(script_text)
        script = fh.name
    try:
        done = subprocess.run(
            [sys.executable, script, *args], env=env, capture_output=True, text=True, check=True, cwd=tree
        )
    finally:
        os.unlink(script)
    return {int(k): v for k, v in json.loads(done.stdout.strip().splitlines()[-1]).items()}
