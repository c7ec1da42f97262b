"""Terminal output (rich) and file writing; the only module besides plotting that does I/O."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.table import Table

from spacearm_cli.core.collision import configuration_clearance
from spacearm_cli.core.kinematics import joint_positions, reach
from spacearm_cli.scenario import LoadedScenario

console = Console()
err_console = Console(stderr=True)


def write_json_atomic(path: Path, data: Any) -> None:
    """Write `data` as JSON: a temporary file in the same folder, then a rename, so no half file is left."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(data, fh, indent=1, allow_nan=False)
            fh.write("\n")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _vec(v: np.ndarray) -> str:
    return "(" + ", ".join(f"{x:.4f}" for x in v) + ") m"


def scenario_summary(loaded: LoadedScenario) -> Table:
    """The `validate` summary: arm, obstacles, start and target, as a two-column table."""
    s = loaded.scenario
    problem = loaded.to_problem()
    chain = problem.chain
    points = joint_positions(chain.dh, chain.ee, problem.q_start)
    c, link, obstacle = configuration_clearance(chain, problem.obstacles, problem.q_start)
    limited = int(np.sum(np.isfinite(chain.limits).all(axis=1)))
    target_dist = float(np.linalg.norm(problem.target - points[0]))
    table = Table(title=f"{s.name} — {loaded.path}", show_header=False, title_justify="left")
    table.add_column(style="bold")
    table.add_column()
    table.add_row("description", s.description or "—")
    table.add_row("joints", f"{chain.n_joints} revolute ({limited} with limits)")
    table.add_row("reach", f"{reach(chain):.3f} m (summed link lengths from joint 1)")
    table.add_row("obstacles", f"{len(problem.obstacles)} spheres")
    table.add_row("start end-effector", _vec(points[-1]))
    if link >= 0 and obstacle >= 0:
        table.add_row("start clearance", f"{c:.4f} m (link {link + 1} – obstacle {obstacle + 1})")
    else:
        table.add_row("start clearance", "no obstacles")
    table.add_row("target", f"{_vec(problem.target)}, tolerance {problem.tolerance:g} m")
    table.add_row("target from joint 1", f"{target_dist:.3f} m")
    table.add_row("sha256", loaded.sha256[:16] + "…")
    return table
