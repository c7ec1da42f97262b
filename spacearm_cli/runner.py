"""One planning run as the CLI does it: plan, re-verify, write path.json and figures, summarise."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from spacearm_cli.core.kinematics import joint_positions_batch
from spacearm_cli.core.planning.rrt import plan_rrt
from spacearm_cli.core.types import PlanResult, Problem, RRTOptions
from spacearm_cli.core.verify import Verification, verify_path
from spacearm_cli.report import err_console, path_document, write_json_atomic
from spacearm_cli.scenario import LoadedScenario


def solve(problem: Problem, options: RRTOptions, seed: int, progress: Progress | None = None) -> PlanResult:
    """Run the RRT with a generator seeded by `seed`, updating a rich progress bar if given."""
    rng = np.random.default_rng(seed)
    if progress is None:
        return plan_rrt(problem, options, rng)
    task = progress.add_task("planning", total=options.max_iterations, nodes=1, best=float("nan"))

    def update(iterations: int, nodes: int, best: float) -> None:
        progress.update(task, completed=iterations, nodes=nodes, best=best)

    return plan_rrt(problem, options, rng, progress=update)


def verify(problem: Problem, result: PlanResult) -> Verification | None:
    """Independent re-verification of a found path (None when no path was found)."""
    if not result.status.success:
        return None
    Q = result.tree_q[result.path]
    return verify_path(problem, Q, joint_positions_batch(problem.chain.dh, problem.chain.ee, Q))


def summary_table(doc: dict[str, Any], out_dir: Path) -> Table:
    st = doc["stats"]
    table = Table(title=f"{doc['scenario']['name']} — seed {doc['planner']['seed']}", show_header=False,
                  title_justify="left")  # fmt: skip
    table.add_column(style="bold")
    table.add_column()
    verdict = "[green]path found[/]" if doc["success"] else f"[red]no path[/]: {doc['reason']}"
    table.add_row("result", verdict)
    table.add_row("iterations", f"{st['iterations']}")
    table.add_row("tree nodes", f"{st['tree_nodes']}")
    table.add_row("planning time", f"{doc['timing']['planning_s'] * 1e3:.1f} ms")
    if doc["success"]:
        table.add_row("path nodes", f"{st['path_nodes']}")
        table.add_row("end-effector path", f"{st['ee_path_length_m']:.3f} m (node to node)")
        table.add_row("joint-space path", f"{st['joint_path_length_rad']:.3f} rad")
        table.add_row("min clearance", f"{st['min_clearance_m']:.4f} m along the continuous path")
        table.add_row("final distance", f"{st['final_distance_m']:.4f} m from the target")
        table.add_row(
            "verification", f"passed, {len(doc['verification']['checks'])} independent checks (path.json)"
        )
    else:
        table.add_row("closest approach", f"{st['best_distance_m']:.4f} m")
    table.add_row("written to", str(out_dir))
    return table


def run_plan(
    loaded: LoadedScenario,
    problem: Problem,
    options: RRTOptions,
    seed: int,
    out_dir: Path,
    plots: bool,
    console: Console,
) -> bool:
    """Plan, verify, write `out_dir/path.json` (and figures); print a summary. True on success."""
    with Progress(
        TextColumn("[bold]planning"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("iterations · {task.fields[nodes]} nodes · best {task.fields[best]:.3f} m"),
        TimeElapsedColumn(),
        console=err_console,
        transient=True,
    ) as progress:
        result = solve(problem, options, seed, progress)
    verification = verify(problem, result)
    doc = path_document(loaded, problem, options, seed, result, verification)
    write_json_atomic(out_dir / "path.json", doc)
    if plots:
        from spacearm_cli.plotting import plan_figures

        plan_figures(problem, result, out_dir, f"{loaded.scenario.name} (p_goal = {options.goal_bias:g})")
    console.print(summary_table(doc, out_dir))
    return bool(doc["success"])
