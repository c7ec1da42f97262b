"""What spacearm prints: rich tables (validate, plan, compare, bench-ik, batch) and progress bars."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from rich import box
from rich.console import Console
from rich.markup import escape
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    ProgressColumn,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from rich.table import Table

from spacearm_cli.core.planning.registry import planner_spec
from spacearm_cli.core.shapes import KINDS, rows_of

if TYPE_CHECKING:  # the tables of plans and scenarios import the kernels when they are drawn, not here
    from spacearm_cli.core.world import Shapes
    from spacearm_cli.scenario import LoadedScenario

console = Console()
err_console = Console(stderr=True)


def printable(text: object, one_line: bool = False) -> str:
    """`text` with every control character (ESC, NUL, ...) written as its escape (\\x1b): a file name or
    message can then neither drive the terminal nor break an XML report. Newlines and tabs stay, unless
    `one_line` (a message that must stay one line, whatever file name it quotes)."""
    keep = "" if one_line else "\n\t"
    return "".join(ch if ch.isprintable() or ch in keep else repr(ch)[1:-1] for ch in str(text))


def shown(text: object, one_line: bool = False) -> str:
    """User text (a file name, a description) for rich: control characters escaped, markup not read."""
    return escape(printable(text, one_line))


def _vec(v: np.ndarray) -> str:
    return "(" + ", ".join(f"{x:.4f}" for x in v) + ") m"


def _count_shapes(shapes: Shapes) -> str:
    """ "2 spheres, 1 box": the shapes by kind."""
    counts = [(len(rows_of(shapes, kind)), kind) for kind in KINDS]
    return ", ".join(f"{k} {kind.name if k == 1 else kind.plural}" for k, kind in counts if k)


def scenario_summary(loaded: LoadedScenario) -> Table:
    """The `validate` summary: arm, obstacles, start and target, as a two-column table."""
    from spacearm_cli.core.collision import configuration_contact
    from spacearm_cli.core.verify.geometry import IDENTITY_POSE, body_obstacle_matrix_np
    from spacearm_cli.core.world import roll_pitch_yaw_of
    from spacearm_cli.scenario.problem import resolve_arm
    from spacearm_cli.scenario.schema import UrdfArm as UrdfArmSpec

    s = loaded.scenario
    problem = loaded.to_problem()
    chain = problem.chain
    points = chain.joint_positions(problem.q_start)
    contact = configuration_contact(problem, problem.q_start)
    limited = int(np.sum(np.isfinite(chain.limits).all(axis=1)))
    target_dist = float(np.linalg.norm(problem.target - points[0]))
    table = Table(title=shown(f"{s.name} — {loaded.path}"), show_header=False, title_justify="left")
    table.add_column(style="bold")
    table.add_column()
    table.add_row("description", shown(s.description) or "—")
    urdf = resolve_arm(s.arm, loaded.directory).urdf
    if urdf is not None and isinstance(s.arm, UrdfArmSpec):
        table.add_row("arm", f"URDF {s.arm.urdf}, {s.arm.base_link} -> {s.arm.tip_link}")
        for note in urdf.notes:
            table.add_row("approximated" if "capsule" in note else "note", note)
    table.add_row("joints", f"{chain.n_joints} revolute ({limited} with limits)")
    table.add_row("reach", f"{chain.reach:.3f} m (from joint 1, by the link lengths)")
    table.add_row("obstacles", _count_shapes(problem.obstacles) or "none")
    table.add_row("spacecraft body", _count_shapes(problem.body) or "none")
    pairs = problem.link_pairs.shape[0]
    table.add_row("self-collision", f"{pairs} link pairs checked" if problem.self_collision else "off")
    capsules = chain.capsule_links.shape[0]
    if capsules != chain.n_joints:
        table.add_row("link capsules", f"{capsules} on {np.unique(chain.capsule_links).shape[0]} links")
    table.add_row("start end-effector", _vec(points[-1]))
    if contact.link >= 0:
        table.add_row(
            "start clearance",
            f"{contact.clearance:.4f} m ({chain.link_names[contact.link]} – {contact.label})",
        )
    else:
        table.add_row("start clearance", "nothing to collide with")
    if len(problem.body) and len(problem.obstacles):
        gaps = body_obstacle_matrix_np(problem, IDENTITY_POSE[None, :4], IDENTITY_POSE[None, 4:])[0]
        b, o = np.unravel_index(int(np.argmin(gaps)), gaps.shape)
        table.add_row(
            "body clearance",
            f"{gaps[b, o]:.4f} m at the start ({problem.body.labels[b]} – {problem.obstacles.labels[o]})",
        )
    table.add_row("target", f"{_vec(problem.target)}, tolerance {problem.tolerance:g} m")
    if problem.target_rotation is not None:
        rpy = np.degrees(roll_pitch_yaw_of(problem.target_rotation))
        table.add_row(
            "target orientation",
            f"rpy ({rpy[0]:.2f}, {rpy[1]:.2f}, {rpy[2]:.2f}) deg, tolerance "
            f"{np.degrees(problem.angular_tolerance):g} deg",
        )
    table.add_row("target from joint 1", f"{target_dist:.3f} m")
    mass = problem.mass
    if mass is None:
        table.add_row("base", "fixed (the paper's simplification)")
    else:
        arm = float(np.sum(mass.link_masses))
        table.add_row(
            "base",
            f"free-floating: spacecraft {mass.base_mass:g} kg, arm {arm:.1f} kg "
            f"({100 * arm / mass.base_mass:.1f} % of the spacecraft)"
            + (
                ""
                if problem.max_attitude_change is None
                else f"; its attitude within {np.degrees(problem.max_attitude_change):g} deg of the start"
            ),
        )
    table.add_row("sha256", loaded.sha256[:16] + "…")
    return table


def plan_table(doc: dict[str, Any], out_dir: Path) -> Table:
    """The summary `plan` prints, from its path.json document."""
    st = doc["stats"]
    table = Table(
        title=f"{doc['scenario']['name']} — seed {doc['planner']['seed']}",
        show_header=False,
        title_justify="left",
    )
    table.add_column(style="bold")
    table.add_column()
    verdict = "[green]path found[/]" if doc["success"] else f"[red]no path[/]: {doc['reason']}"
    if doc["success"] and doc["stats"]["path_nodes"] == 1:
        verdict = "[green]the start already meets the goal[/]: the path is the start alone, no motion"
    table.add_row("result", verdict)
    table.add_row(
        "planner", doc["planner"]["algorithm"] + (" + shortcutting" if doc["planner"]["shortcut"] else "")
    )
    table.add_row("iterations", f"{st['iterations']}")
    for label, text in planner_spec(doc["planner"]["algorithm"]).details.summary_rows(st):
        table.add_row(label, text)
    table.add_row("tree nodes", f"{st['tree_nodes']}")
    table.add_row("planning time", f"{doc['timing']['planning_s'] * 1e3:.1f} ms")
    if doc["success"]:
        table.add_row("path nodes", f"{st['path_nodes']}")
        table.add_row("end-effector path", f"{st['ee_path_length_m']:.3f} m (node to node)")
        table.add_row("joint-space path", f"{st['joint_path_length_rad']:.3f} rad")
        cut = st.get("shortcut")
        if cut is not None:
            table.add_row(
                "shortcutting",
                f"{cut['joint_length_before']:.3f} -> {cut['joint_length_after']:.3f} rad, "
                f"{cut['ee_length_before']:.3f} -> {cut['ee_length_after']:.3f} m, "
                f"{cut['nodes_before']} -> {cut['nodes_after']} nodes",
            )
        clearance = st["min_clearance_m"]
        table.add_row(
            "min clearance",
            "nothing to collide with"
            if clearance is None
            else f"{clearance:.4f} m along the continuous path",
        )
        pair = st.get("closest_link_pair")
        if pair is not None:
            table.add_row(
                "self-clearance", f"{st['min_self_clearance_m']:.4f} m (links {pair[0]} and {pair[1]})"
            )
        near = st.get("closest_body_obstacle")
        if near is not None:
            table.add_row(
                "body clearance", f"{st['min_body_clearance_m']:.4f} m ({near['body']} to {near['obstacle']})"
            )
        table.add_row("final distance", f"{st['final_distance_m']:.4f} m from the target")
        if st.get("final_angle_deg") is not None:
            table.add_row("final angle", f"{st['final_angle_deg']:.4f} deg from the target orientation")
        base = st.get("base")
        if base is not None:
            rns = " (reaction null space)" if doc["planner"].get("reaction_null_space") else ""
            turned, moved = base["attitude_change_deg"], base["displacement_m"] * 1e3
            limit = doc["planner"].get("max_attitude_change_deg")
            most = f"at most {base['max_attitude_change_deg']:.3f}°" + (
                f" of {limit:g}° allowed" if limit is not None else ""
            )
            table.add_row("spacecraft motion", f"turned {turned:.3f}° ({most}), moved {moved:.1f} mm{rns}")
        table.add_row(
            "verification", f"passed, {len(doc['verification']['checks'])} independent checks (path.json)"
        )
        traj = doc.get("trajectory")
        if traj is not None:
            how = "at rest at every node" if traj["mode"] == "polyline" else "TOPP-RA along a spline"
            extra = f" ({traj['note']})" if traj["note"] else ""
            table.add_row("trajectory", f"{traj['duration_s']:.2f} s, {how}{extra}")
    else:
        table.add_row("closest approach", f"{st['best_distance_m']:.4f} m")
    table.add_row("written to", str(out_dir))
    return table


def _progress(label: str, counts: str, clock: ProgressColumn) -> Progress:
    """A transient bar on stderr: `label`, the bar, done / total, then `counts` (if any) and `clock`."""
    columns: list[ProgressColumn] = [TextColumn(f"[bold]{label}"), BarColumn(), MofNCompleteColumn()]
    if counts:
        columns.append(TextColumn(counts))
    return Progress(*columns, clock, console=err_console, transient=True)


def plan_progress() -> Progress:
    """Iterations / budget, tree nodes and the best distance to the target, on stderr, while planning."""
    return _progress(
        "planning",
        "iterations · {task.fields[nodes]} nodes · best {task.fields[best]:.3f} m",
        TimeElapsedColumn(),
    )


def count_progress(what: str) -> Progress:
    """A bar of runs done / total with the time remaining, on stderr."""
    return _progress(escape(what), "", TimeRemainingColumn())


@contextmanager
def warm_up_progress(total: int) -> Iterator[Callable[[str], None]]:
    """`advance(line)` for each of `total` kernel groups warmed: the line on stderr (piped or not), and
    in a terminal a bar of groups done with the time elapsed below the lines."""
    if not err_console.is_terminal:
        yield lambda line: err_console.print(escape(line), highlight=False, soft_wrap=True)
        return
    with _progress("compiling kernels", "groups", TimeElapsedColumn()) as progress:
        task = progress.add_task("", total=total)

        def advance(line: str) -> None:
            progress.console.print(escape(line), highlight=False, soft_wrap=True)
            progress.advance(task)

        yield advance


def compare_progress() -> Progress:
    """Runs done / total and the ETA, on stderr, while `compare` runs."""
    return _progress("comparing", "runs · ETA", TimeRemainingColumn())


# Measures of compare.json that the terminal table leaves out, to stay narrow.
_NOT_IN_TABLE = ("path_nodes",)


def _number(value: float, key: str, fmt: str) -> str:
    """`value` as `fmt` writes it; a time past 10 ms with one decimal, past 100 ms with none, so that a
    column of them stays narrow."""
    if key == "planning_s" and abs(value) >= 10:
        return f"{value:.0f}" if abs(value) >= 100 else f"{value:.1f}"
    return fmt.format(value)


def _wrapped(label: str, width: int) -> str:
    """`label` broken at spaces into lines of at most `width` characters, or its longest word's."""
    width = max(width, *(len(word) for word in label.split(" ")))
    lines: list[str] = []
    for word in label.split(" "):
        if lines and len(lines[-1]) + 1 + len(word) <= width:
            lines[-1] += " " + word
        else:
            lines.append(word)
    return "\n".join(lines)


def compare_table(summary: list[dict[str, Any]], title: str) -> Table:
    """One row per setting: the setting in full, successes, then per measure the median over successful
    runs with the interquartile range (q25–q75) below it (the lengths before shortcutting: the median
    only). Headers are broken at spaces to their column's width, so on a narrow terminal the setting
    column wraps (at spaces) before any number would: the usual settings fit 80 columns, shortcut
    lengths 100, and no cell is ever cut."""
    from spacearm_cli.report.documents import COMPARED

    table = Table(
        title=escape(f"{title}\nmedian over successful runs, the interquartile range q25–q75 below it"),
        title_justify="left",
        box=box.SIMPLE_HEAD,
        pad_edge=False,
        collapse_padding=True,
        leading=1,
    )
    shown = [
        c for c in COMPARED if c[0] not in _NOT_IN_TABLE and any(row[c[0]] is not None for row in summary)
    ]
    rows = [[row["setting"], f"{row['successes']}/{row['runs']}"] for row in summary]
    for key, _, scale, fmt in shown:
        for row, cells in zip(summary, rows, strict=True):
            st = row[key]
            if st is None:
                cells.append("—")
                continue
            lo, mid, hi = (_number(st[q] * scale, key, fmt) for q in ("q25", "median", "q75"))
            cells.append(mid if "before_shortcut" in key else f"{mid}\n{lo}–{hi}")
    table.add_column("setting", overflow="fold")
    table.add_column("solved", justify="right", overflow="fold")
    for i, (_, label, _, _) in enumerate(shown, start=2):
        width = max(len(line) for cells in rows for line in cells[i].split("\n"))
        table.add_column(escape(_wrapped(label, width)), justify="right", overflow="fold")
    for cells in rows:
        table.add_row(*(escape(c) for c in cells))
    return table


def _us(seconds: float) -> str:
    return f"{seconds * 1e6:.1f} µs" if seconds < 1e-3 else f"{seconds * 1e3:.2f} ms"


def bench_tables(doc: dict[str, Any]) -> list[Table]:
    """Table 3, Table 4 and the random-target statistics of `bench-ik`, as rich tables."""
    t3 = Table(
        title="Table 3 — paper FABRIK, k operations from the start towards the paper target",
        title_justify="left",
    )
    for col in ("operations", "time", "per operation", "paper (MATLAB, i7-4510U)", "ratio", "error after k"):
        t3.add_column(col, justify="right")
    for r in doc["table3"]:
        t3.add_row(
            str(r["operations"]),
            _us(r["time_s"]),
            _us(r["time_per_operation_s"]),
            _us(r["paper_time_s"]) if r["paper_time_s"] else "—",
            f"{r['paper_time_s'] / r['time_s']:.0f}× faster" if r["paper_time_s"] else "—",
            f"{r['final_error_m']:.4f} m",
        )
    tol = doc["settings"]["tolerance_m"]
    budget = doc["settings"]["max_iterations"]
    t4_title = f"Table 4 — paper start -> paper target, tolerance {tol:g} m, at most {budget} iterations"
    t4 = Table(title=escape(t4_title), title_justify="left")
    for col in ("solver", "reached", "iterations", "time", "final error"):
        t4.add_column(col, justify="right")
    for r in doc["table4"]:
        t4.add_row(
            r["solver"],
            "yes" if r["converged"] else "[red]never[/]",
            str(r["iterations"]),
            _us(r["time_s"]),
            f"{r['final_error_m']:.2e} m",
        )
    m = doc["settings"]["targets"]
    pose = bool(doc["settings"].get("pose"))
    kind = "poses" if pose else "targets"
    angular = f" and {doc['settings']['angular_tolerance_deg']:g} deg" if pose else ""
    ts_title = (
        f"{m} random reachable {kind} (seed {doc['settings']['seed']}), tolerance {tol:g} m{angular}, "
        "same start"
    )
    ts = Table(title=escape(ts_title), title_justify="left")
    columns = ["solver", "success", "median time", "p95 time", "median iters", "p95 iters", "median error"]
    for col in columns + (["median angle"] if pose else []):
        ts.add_column(col, justify="right")
    for r in doc["summary"]:
        cells = [
            r["solver"],
            f"{100 * r['success_rate']:.1f} %",
            _us(r["median_time_s"]),
            _us(r["p95_time_s"]),
            f"{r['median_iterations']:.0f}",
            f"{r['p95_iterations']:.0f}",
            f"{r['median_final_error_m']:.1e} m",
        ]
        if pose:
            cells.append(f"{r['median_final_angle_deg']:.1e} deg")
        ts.add_row(*cells)
    return [t3, t4, ts]


# ---------------------------------------------------------------------------------------------
# scenarios


def scenarios_table(files: Sequence[Path], outlines: Sequence[dict[str, str]], folder: Path) -> Table:
    """`spacearm scenarios`: one row per shipped scenario, its file (what to type, `.yaml` optional) and
    name above its base, arm and planner, then its description (`scenario.loading.scenario_outline`)."""
    table = Table(
        title=escape(
            f"{len(files)} shipped scenarios ({folder}): `spacearm plan NAME` plans one, "
            "`spacearm scenarios copy NAME DIR` copies it to edit"
        ),
        title_justify="left",
        box=box.SIMPLE_HEAD,
        pad_edge=False,
        leading=1,
    )
    table.add_column("file / name", no_wrap=True)
    table.add_column("base / arm / planner", no_wrap=True)
    table.add_column("description", ratio=1, min_width=20)
    for file, o in zip(files, outlines, strict=True):
        table.add_row(
            escape(f"{file.name}\n{o['name']}"),
            escape(f"{o['base']}\n{o['arm']}\n{o['planner']}"),
            escape(o["description"]),
        )
    return table


# ---------------------------------------------------------------------------------------------
# batch


def batch_progress() -> Progress:
    """Runs done / total, failed runs and the ETA, on stderr."""
    return _progress("batch", "runs · [red]{task.fields[failed]}[/] failed · ETA", TimeRemainingColumn())


_VERDICT = {"passed": "[green]pass[/]", "failed": "[red]FAIL[/]", "error": "[red]error[/]", "skipped": "skip"}


def _pair(stat: dict[str, float] | None, scale: float, fmt: str) -> str:
    return "—" if stat is None else f"{fmt.format(stat['median'] * scale)}/{fmt.format(stat['p95'] * scale)}"


def batch_table(summaries: Sequence[dict[str, Any]], title: str) -> Table:
    """One row per scenario: verdict, successes, planning time (median/p95), median iterations, median
    end-effector path length, least clearance over the verified paths. Fits 80 columns (CI logs)."""
    table = Table(
        title=escape(title), title_justify="left", box=box.SIMPLE_HEAD, pad_edge=False, collapse_padding=True
    )
    width = max([len(s["name"]) for s in summaries] + [8])
    table.add_column("scenario", min_width=width, no_wrap=True)
    table.add_column("result", no_wrap=True)
    for name in ("solved", "time [ms]\np50/p95", "iters\np50", "EE path\np50 [m]", "clear.\nmin [mm]"):
        table.add_column(
            escape(name), justify="right", no_wrap=True, min_width=max(map(len, name.split("\n")))
        )
    for s in summaries:
        st = s["stats"]
        if st is None:
            table.add_row(shown(s["name"]), _VERDICT[s["status"]], *["—"] * 5)
            continue
        it, path, clearance = st["iterations"], st["ee_path_length_m"], st["min_clearance_m"]
        table.add_row(
            shown(s["name"]),
            _VERDICT[s["status"]],
            f"{st['successes']}/{st['runs']}",
            _pair(st["planning_s"], 1e3, "{:.1f}"),
            "—" if it is None else f"{it['median']:.0f}",
            "—" if path is None else f"{path['median']:.2f}",
            "—" if clearance is None else f"{clearance['min'] * 1e3:.2f}",
        )
    return table


# ---------------------------------------------------------------------------------------------
# JUnit XML: one test case per scenario, as CI systems display them.
