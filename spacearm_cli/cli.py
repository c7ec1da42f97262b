"""The `spacearm` command line: load a scenario, build the problem, solve, render. Thin by design."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape

from spacearm_cli import __version__
from spacearm_cli.core.types import ALGORITHMS, Problem, RRTOptions
from spacearm_cli.errors import ScenarioError, SpacearmError

app = typer.Typer(
    name="spacearm",
    help=(
        "Plan collision-free motions for a multi-joint manipulator on a spacecraft (RRT + FABRIK, "
        "Xie et al. 2020) and benchmark inverse-kinematics solvers.\n\n"
        "Scenario files are YAML: lengths in metres, angles in degrees. Bad input exits with code 2."
    ),
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_show_locals=False,
)

ScenarioArg = Annotated[
    Path,
    typer.Argument(
        help="Scenario YAML file.", exists=True, dir_okay=False, readable=True, show_default=False
    ),
]


@contextmanager
def _user_errors() -> Iterator[None]:
    """Turn a `SpacearmError` into one line on stderr and exit code 2 (no traceback)."""
    from spacearm_cli.report import err_console

    try:
        yield
    except SpacearmError as exc:
        err_console.print(f"[bold red]error:[/] {exc}", highlight=False, soft_wrap=True)
        raise typer.Exit(2) from None


def _warm_up(*parts: str) -> None:
    """Load (or, on the first run, compile) the numba kernels of `parts` (default: all; see
    `core.warmup`), with a status line while it happens."""
    from spacearm_cli.core.warmup import PARTS, warm_up
    from spacearm_cli.report import err_console

    with err_console.status("compiling kernels (first run only, cached afterwards)…"):
        seconds = warm_up(parts or PARTS)
    if seconds > 1.0:
        err_console.print(f"compiled kernels in {seconds:.1f} s (cached for later runs)")


def _version(value: bool) -> None:
    if value:
        typer.echo(f"spacearm {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Print the version and exit.")
    ] = False,
) -> None:
    """spacearm: RRT + FABRIK motion planning for a space manipulator."""


@app.command()
def validate(scenario: ScenarioArg) -> None:
    """Check a scenario file and print a summary: arm, reach, obstacles, start clearance, target."""
    from spacearm_cli.report import console, scenario_summary
    from spacearm_cli.scenario import load_scenario

    with _user_errors():
        _warm_up("rrt")
        loaded = load_scenario(scenario)
        console.print(scenario_summary(loaded))


@app.command()
def show(
    scenario: ScenarioArg,
    out: Annotated[Path, typer.Option("--out", "-o", help="PNG file to write.", dir_okay=False)] = Path(
        "out/scene.png"
    ),
) -> None:
    """Draw the arm at its start configuration, the obstacles and the target (3-D, equal scales)."""
    from spacearm_cli.plotting import show_scene
    from spacearm_cli.report import console
    from spacearm_cli.scenario import load_scenario

    with _user_errors():
        _warm_up("rrt")
        problem = load_scenario(scenario).to_problem()
        show_scene(problem, out)
    console.print(f"wrote {out}")


OptionalScenarioArg = Annotated[
    Path | None,
    typer.Argument(
        help="Scenario YAML file [default: the paper's Case 2, shipped with spacearm].",
        exists=True,
        dir_okay=False,
        readable=True,
        show_default=False,
    ),
]


@app.command()
def plan(
    scenario: OptionalScenarioArg = None,
    out: Annotated[
        Path | None,
        typer.Option("--out", "-o", help="Output folder [default: out/<scenario name>].", file_okay=False),
    ] = None,
    seed: Annotated[
        int | None, typer.Option(help="Random seed [default: planner.seed of the scenario].", min=0)
    ] = None,
    goal_bias: Annotated[
        float | None,
        typer.Option(help="p_goal in [0, 1], overriding the scenario (0 = paper Case 1).", min=0, max=1),
    ] = None,
    time_limit: Annotated[
        float | None, typer.Option(help="Wall-clock limit [s] (the output says when it fired).", min=0)
    ] = None,
    max_iterations: Annotated[
        int | None, typer.Option(help="Iteration budget, overriding the scenario.", min=1)
    ] = None,
    goal_connect: Annotated[
        bool | None,
        typer.Option(
            "--goal-connect/--no-goal-connect",
            help="Try a converging IK solve to the target from nodes within connect_radius (ours); "
            "--no-goal-connect runs the paper's algorithm exactly [default: the scenario's, true].",
            show_default=False,
        ),
    ] = None,
    reaction_null_space: Annotated[
        bool | None,
        typer.Option(
            "--reaction-null-space/--no-reaction-null-space",
            help="Free-floating base: extend with steps that keep the spacecraft's attitude "
            "[default: the scenario's planner.reaction_null_space].",
            show_default=False,
        ),
    ] = None,
    algorithm: Annotated[
        str | None,
        typer.Option(
            help="Planner: rrt (the paper's), rrt-connect or rrt-star (joint space, fixed base) "
            "[default: the scenario's planner.algorithm].",
            show_default=False,
        ),
    ] = None,
    shortcut: Annotated[
        bool | None,
        typer.Option(
            "--shortcut/--no-shortcut",
            help="Shorten the found path (every new edge certified; fixed base) [default: the scenario's].",
            show_default=False,
        ),
    ] = None,
    trajectory: Annotated[
        str | None,
        typer.Option(
            help="Time parameterisation: polyline (time-optimal along the certified path, at rest at "
            "each node), spline (TOPP-RA along a certified spline), none [default: the scenario's "
            "trajectory.mode, polyline].",
            show_default=False,
        ),
    ] = None,
    no_plots: Annotated[bool, typer.Option("--no-plots", help="Write path.json only.")] = False,
) -> None:
    """Plan with the paper's RRT + FABRIK; write path.json, trajectory.csv and Figures 9-12 (exit 1 if no
    path is found).

    With a free-floating base the spacecraft moves with the arm (zero momentum): every node stores the
    base pose, collisions are checked with the arm placed by it, and base_motion.png shows it.
    """
    from spacearm_cli.report import console
    from spacearm_cli.scenario import load_scenario, packaged_scenario, rrt_options

    if trajectory is not None:
        _choices(trajectory, "--trajectory", ("polyline", "spline", "none"))
    if algorithm is not None:
        _choices(algorithm, "--algorithm", ALGORITHMS)
    with _user_errors():
        loaded = load_scenario(scenario if scenario is not None else packaged_scenario())
        problem = loaded.to_problem()
        s = loaded.scenario
        if reaction_null_space:
            _check_rns(loaded.path, problem)
        options = rrt_options(
            s,
            problem,
            goal_bias=goal_bias,
            time_limit=time_limit,
            max_iterations=max_iterations,
            goal_connect=goal_connect,
            reaction_null_space=reaction_null_space,
            algorithm=algorithm,
            shortcut=shortcut,
        )
        _check_base(loaded.path, problem, options)
        seed = s.planner.seed if seed is None else seed
        out_dir = out if out is not None else Path("out") / s.name
        _warm_up(*_parts_for(problem, [options]))
        from spacearm_cli.runner import run_plan

        ok = run_plan(
            loaded,
            problem,
            options,
            seed,
            out_dir,
            plots=not no_plots,
            console=console,
            trajectory_mode=trajectory,
        )
    raise typer.Exit(0 if ok else 1)


def _floats(text: str, name: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise typer.BadParameter(f"expected comma-separated numbers, got {text!r}", param_hint=name) from None
    if not values or any(not 0.0 <= v <= 1.0 for v in values):
        raise typer.BadParameter(f"every value must lie in [0, 1], got {text!r}", param_hint=name)
    return values


def _parts_for(problem: Problem, options: list[RRTOptions]) -> list[str]:
    """The kernels (`core.warmup` parts) plans of `problem` with these options use."""
    parts = ["rrt"]
    if problem.mass is not None:
        parts.append("floating")
    if any(o.algorithm != "rrt" or o.shortcut for o in options):
        parts.append("joint")
    return parts


def _check_rns(path: Path, problem: Problem) -> None:
    """The reaction null space needs a free-floating base and at least 6 joints (one line, exit 2)."""
    if problem.mass is None:
        raise ScenarioError(path, "--reaction-null-space needs base: type: free_floating")
    if problem.chain.n_joints < 6:
        raise ScenarioError(
            path,
            f"the reaction null space needs at least 6 joints (3 for the end-effector, "
            f"3 for the attitude), the arm has {problem.chain.n_joints}",
        )


def _check_base(path: Path, problem: Problem, options: RRTOptions) -> None:
    """Joint-space planners and shortcutting need a fixed base: one clear line (exit 2) otherwise."""
    if problem.mass is None:
        return
    if options.algorithm != "rrt":
        raise ScenarioError(
            path,
            f"{options.algorithm} plans in joint space with a fixed base; a "
            "free-floating base needs rrt (use --bases fixed to compare)",
        )
    if options.shortcut:
        raise ScenarioError(
            path, "shortcutting needs a fixed base (a changed path moves the spacecraft differently)"
        )


def _choices(text: str | None, name: str, allowed: tuple[str, ...]) -> list[str]:
    """A comma-separated option's values, each one of `allowed` (empty when the option is not given)."""
    if text is None:
        return []
    values = [v.strip() for v in text.split(",") if v.strip()]
    bad = [v for v in values if v not in allowed]
    if bad or not values:
        raise typer.BadParameter(f"expected values from {', '.join(allowed)}, got {text!r}", param_hint=name)
    return list(dict.fromkeys(values))


@app.command()
def compare(
    scenario: OptionalScenarioArg = None,
    seeds: Annotated[
        int, typer.Option(help="Runs per setting, with seeds first-seed .. first-seed+N-1.", min=1)
    ] = 50,
    first_seed: Annotated[int, typer.Option(help="First seed.", min=0)] = 0,
    goal_bias: Annotated[
        str, typer.Option(help="Comma-separated p_goal values to compare (paper: 0 = Case 1, 0.01 = Case 2).")
    ] = "0,0.01",
    goal_connect: Annotated[
        bool | None,
        typer.Option(
            "--goal-connect/--no-goal-connect",
            help="With or without goal connection (--no-goal-connect: the paper's algorithm exactly) "
            "[default: the scenario's].",
            show_default=False,
        ),
    ] = None,
    both: Annotated[
        bool, typer.Option("--both", help="Run every setting with and without goal connection.")
    ] = False,
    tolerance: Annotated[
        float | None,
        typer.Option(help="Override goal.tolerance [m] (e.g. 0.1 for the paper-exact RRT).", min=0),
    ] = None,
    max_iterations: Annotated[
        int | None, typer.Option(help="Iteration budget, overriding the scenario.", min=1)
    ] = None,
    bases: Annotated[
        str | None,
        typer.Option(
            help="Comma-separated bases to compare: fixed, free-floating (a free-floating scenario can run "
            "both; its mass properties are then ignored for 'fixed') [default: the scenario's].",
            show_default=False,
        ),
    ] = None,
    rns: Annotated[
        str | None,
        typer.Option(
            help="Reaction null space for free-floating settings: off, on, or off,on for both "
            "[default: the scenario's].",
            show_default=False,
        ),
    ] = None,
    algorithms: Annotated[
        str | None,
        typer.Option(
            help="Comma-separated planners: rrt, rrt-connect, rrt-star (the joint-space ones with a fixed "
            "base only; p_goal settings apply to rrt) [default: the scenario's].",
            show_default=False,
        ),
    ] = None,
    shortcut: Annotated[
        bool | None,
        typer.Option(
            "--shortcut/--no-shortcut",
            help="Shorten every found path, reporting lengths before and after [default: the scenario's].",
            show_default=False,
        ),
    ] = None,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Output folder [default: out/<scenario name>-compare].")
    ] = None,
) -> None:
    """Run settings over many seeds: success rate, iterations, tree size, path, time (median [IQR]), and
    the spacecraft's attitude change for a free-floating base."""
    import dataclasses

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from spacearm_cli.report import (
        compare_summary,
        compare_table,
        console,
        err_console,
        setting_label,
        write_json_atomic,
    )
    from spacearm_cli.runner import compare_runs
    from spacearm_cli.scenario import load_scenario, packaged_scenario, rrt_options

    biases = _floats(goal_bias, "--goal-bias")
    base_names = _choices(bases, "--bases", ("fixed", "free-floating"))
    algorithm_names = _choices(algorithms, "--algorithms", ALGORITHMS)
    rns_values = [v == "on" for v in _choices(rns, "--rns", ("off", "on"))] if rns is not None else None
    with _user_errors():
        loaded = load_scenario(scenario if scenario is not None else packaged_scenario())
        problem = loaded.to_problem()
        if tolerance is not None:
            problem = dataclasses.replace(problem, tolerance=tolerance)
        s = loaded.scenario
        own_base = "fixed" if problem.mass is None else "free-floating"
        base_names = base_names or [own_base]
        if "free-floating" in base_names and problem.mass is None:
            raise ScenarioError(loaded.path, "--bases free-floating needs base: type: free_floating")
        problems = {"fixed": dataclasses.replace(problem, mass=None), "free-floating": problem}
        if rns_values and any(rns_values):
            if "free-floating" not in base_names:
                raise ScenarioError(
                    loaded.path, "--rns on needs a free-floating setting (--bases free-floating)"
                )
            _check_rns(loaded.path, problem)
        connects = (
            [True, False] if both else [s.planner.goal_connect if goal_connect is None else goal_connect]
        )
        settings = []
        for name in algorithm_names or [s.planner.algorithm]:
            for base_name in base_names:
                rns_list = (
                    (rns_values or [s.planner.reaction_null_space]) if base_name != "fixed" else [False]
                )
                for use_rns in rns_list if name == "rrt" else [False]:
                    for gc in connects if name == "rrt" else connects[:1]:
                        for b in biases if name == "rrt" else biases[:1]:
                            options = rrt_options(
                                s,
                                problem,
                                goal_bias=b,
                                max_iterations=max_iterations,
                                goal_connect=gc,
                                reaction_null_space=use_rns,
                                algorithm=name,
                                shortcut=shortcut,
                            )
                            _check_base(loaded.path, problems[base_name], options)
                            label = setting_label(options, base_name)
                            settings.append((label, problems[base_name], options))
        out_dir = out if out is not None else Path("out") / f"{s.name}-compare"
        _warm_up(*_parts_for(problem, [o for _, _, o in settings]))
    seed_list = list(range(first_seed, first_seed + seeds))
    columns = (TextColumn("[bold]comparing"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
    with Progress(*columns, console=err_console, transient=True) as progress:
        records = compare_runs(settings, seed_list, progress)
    summary = compare_summary(records)
    title = f"{s.name}: {seeds} seeds per setting, tolerance {problem.tolerance:g} m"
    with _user_errors():
        write_json_atomic(
            out_dir / "compare.json",
            {
                "schema_version": 1,
                "scenario": {"name": s.name, "sha256": loaded.sha256},
                "tolerance_m": problem.tolerance,
                "seeds": seed_list,
                "summary": summary,
                "records": records,
            },
        )
        from spacearm_cli.plotting import compare_figure

        compare_figure(records, out_dir / "compare.png", title)
    console.print(compare_table(summary, title))
    console.print(f"wrote {out_dir / 'compare.json'} and {out_dir / 'compare.png'}")


@app.command("bench-ik")
def bench_ik(
    scenario: OptionalScenarioArg = None,
    solvers: Annotated[
        str, typer.Option(help="Comma-separated solvers: fabrik-paper, fabrik, dls, ccd, jt.")
    ] = "fabrik-paper,fabrik,dls,ccd,jt",
    targets: Annotated[
        int, typer.Option(help="Random reachable targets for the statistics (M).", min=1)
    ] = 1000,
    tol: Annotated[float, typer.Option(help="Tolerance on |p_E - target| [m].", min=0)] = 1e-4,
    max_iters: Annotated[int, typer.Option(help="Iteration budget per solve (K).", min=1)] = 1000,
    seed: Annotated[int, typer.Option(help="Seed of the random targets.", min=0)] = 0,
    out: Annotated[
        Path | None,
        typer.Option("--out", "-o", help="Output folder [default: out/<scenario name>-bench-ik]."),
    ] = None,
) -> None:
    """Benchmark IK solvers: the paper's Table 3 and Table 4, then M random reachable targets."""
    import numpy as np
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from spacearm_cli import bench
    from spacearm_cli.core.ik.solve import SOLVERS
    from spacearm_cli.report import bench_tables, console, err_console, write_json_atomic
    from spacearm_cli.scenario import load_scenario, packaged_scenario

    names = [s.strip() for s in solvers.split(",") if s.strip()]
    unknown = [s for s in names if s not in SOLVERS]
    if unknown or not names:
        raise typer.BadParameter(
            f"unknown solver(s) {unknown}; choose from {', '.join(SOLVERS)}", param_hint="--solvers"
        )
    with _user_errors():
        loaded = load_scenario(scenario if scenario is not None else packaged_scenario())
        problem = loaded.to_problem()
        out_dir = out if out is not None else Path("out") / f"{loaded.scenario.name}-bench-ik"
        _warm_up("rrt", "ik")
    with err_console.status("Tables 3 and 4…"):
        t3 = bench.table3(problem)
        t4 = bench.table4(problem, names, max_iters, tol)
    _, goals = bench.random_reachable_targets(problem.chain, targets, np.random.default_rng(seed))
    columns = (TextColumn("[bold]random targets"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
    with Progress(*columns, console=err_console, transient=True) as progress:
        task = progress.add_task("solves", total=len(names) * targets)
        records = bench.random_targets_stats(
            problem, names, goals, max_iters, tol, lambda: progress.advance(task)
        )
    start_error = float(np.linalg.norm(problem.chain.end_effector(problem.q_start) - problem.target))
    doc = {
        "schema_version": 1,
        "scenario": {"name": loaded.scenario.name, "sha256": loaded.sha256},
        "settings": {
            "solvers": names,
            "targets": targets,
            "tolerance_m": tol,
            "max_iterations": max_iters,
            "seed": seed,
        },
        "table3": t3,
        "table4_start_error_m": start_error,
        "table4": t4,
        "summary": bench.summarise(records, names),
        "records": records,
    }
    with _user_errors():
        write_json_atomic(out_dir / "bench_ik.json", doc)
        from spacearm_cli.plotting import bench_figures

        figures = bench_figures(doc, out_dir)
    for table in bench_tables(doc):
        console.print(table)
    console.print(f"wrote {out_dir / 'bench_ik.json'}, " + ", ".join(str(f) for f in figures))


class ExecutorName(StrEnum):
    """Where `batch` runs: worker processes here, or a Dask distributed cluster."""

    process = "process"
    dask = "dask"


@app.command()
def batch(
    paths: Annotated[
        list[Path],
        typer.Argument(
            help="Scenario files, or folders of them (each folder's *.yaml, *.yml).", show_default=False
        ),
    ],
    seeds: Annotated[
        int,
        typer.Option(
            help="Runs per scenario, with seeds planner.seed .. planner.seed+N-1 "
            "(`spacearm plan FILE --seed S` reproduces any run).",
            min=1,
        ),
    ] = 20,
    workers: Annotated[
        int | None,
        typer.Option(help=r"Worker processes \[default: the CPU count]; 1 runs in this process.", min=1),
    ] = None,
    out: Annotated[
        Path, typer.Option("--out", "-o", help="Folder for runs.jsonl and summary.json.", file_okay=False)
    ] = Path("out/batch"),
    junit: Annotated[
        Path | None, typer.Option(help=r"JUnit XML report \[default: OUT/junit.xml].", dir_okay=False)
    ] = None,
    ompl_log: Annotated[
        Path | None,
        typer.Option(
            help="Also write OMPL benchmark logs (for ompl_benchmark_statistics.py and Planner Arena): "
            "FILE for one scenario, FILE's stem + .<scenario> for several (one experiment per file).",
            dir_okay=False,
        ),
    ] = None,
    time_limit: Annotated[
        float | None,
        typer.Option(help=r"Wall-clock limit per run \[s] (records then depend on machine speed).", min=0),
    ] = None,
    algorithms: Annotated[
        str | None,
        typer.Option(
            help="Comma-separated planners to run every scenario with (rrt, rrt-connect, rrt-star; one "
            "entry each, 'name \\[planner]'; the OMPL log puts them side by side) "
            "\\[default: each scenario's planner.algorithm].",
            show_default=False,
        ),
    ] = None,
    executor: Annotated[
        ExecutorName, typer.Option(help="Where runs go: local worker processes, or a Dask cluster.")
    ] = ExecutorName.process,
    address: Annotated[
        str | None,
        typer.Option(
            help=r"Dask scheduler, e.g. tcp://HOST:8786 \[default: start a local cluster on loopback]."
        ),
    ] = None,
) -> None:
    """Run every scenario for N seeds in parallel; check each scenario's `expect:` block; write records,
    a summary and a JUnit report (exit 0 all expectations hold, 1 one is missed, 2 bad input, 130 Ctrl-C)."""
    import datetime as dt

    from spacearm_cli import batch as engine
    from spacearm_cli import batch_io
    from spacearm_cli.report import console, err_console, write_json_atomic, write_text_atomic

    planners = _choices(algorithms, "--algorithms", ALGORITHMS)
    started = dt.datetime.now().astimezone()
    with _user_errors():
        entries = engine.prepare(paths, seeds, planners)
        for e in entries:
            if e.error is not None:
                err_console.print(f"[bold red]error:[/] {escape(e.error)}", highlight=False, soft_wrap=True)
            elif e.skipped is not None:
                err_console.print(f"{escape(e.file)}: {escape(e.skipped)}", highlight=False, soft_wrap=True)
        jobs = engine.jobs_of(entries, time_limit)
        n_workers = workers if workers is not None else engine.default_workers()
        runner = engine.make_executor(executor.value, n_workers, address)
        _warm_up()
        with batch_io.progress_bar() as progress:
            task = progress.add_task("runs", total=len(jobs), failed=0)

            def advance(record: dict[str, object]) -> None:
                progress.update(
                    task, advance=1, failed=progress.tasks[task].fields["failed"] + (not record["success"])
                )

            outcome = engine.execute(entries, jobs, runner, out, advance)
    if outcome.interrupted:
        err_console.print(
            f"interrupted: {len(outcome.records)} of {outcome.total} runs finished, "
            f"records in {outcome.runs_path}",
            highlight=False,
            soft_wrap=True,
        )
        raise typer.Exit(130)
    summaries = engine.summarise(entries, outcome.records)
    code = engine.exit_code(summaries, outcome.interrupted)
    junit_path = junit if junit is not None else out / "junit.xml"
    written = [outcome.runs_path, out / "summary.json", junit_path]
    with _user_errors():
        write_json_atomic(
            out / "summary.json",
            {
                "schema_version": 1,
                "seeds_per_scenario": seeds,
                "time_limit_s": time_limit,
                "exit_code": code,
                "scenarios": summaries,
                "timing": {"wall_s": outcome.wall_s, "executor": runner.description},
            },
        )
        write_text_atomic(junit_path, batch_io.junit_xml(summaries, outcome.wall_s, started))
        if ompl_log is not None:
            written += batch_io.write_ompl_logs(ompl_log, entries, outcome.records, time_limit, started)
    title = (
        f"{len(outcome.records)} runs ({seeds} seeds per scenario) in {outcome.wall_s:.1f} s on "
        f"{runner.description}"
    )
    console.print(batch_io.summary_table(summaries, title))
    for s in summaries:
        if s["status"] in (engine.FAILED, engine.ERROR):
            console.print(
                f"[red]{escape(s['name'])}[/]: {escape(s['reason'])}", highlight=False, soft_wrap=True
            )
    console.print("wrote " + ", ".join(str(p) for p in written), highlight=False, soft_wrap=True)
    raise typer.Exit(code)


def main() -> None:
    """Console-script entry point."""
    app()
