"""`spacearm compare` and `bench-ik`: settings over many seeds, and the IK solvers."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from spacearm_cli.cli.app import (
    PLANNER_LIST,
    PLANNERS,
    app,
    choices,
    floats,
    user_errors,
    warm_up_kernels,
    worker_count,
)
from spacearm_cli.cli.options import (
    GoalConnectOption,
    MaxIterationsOption,
    OptionalScenarioArg,
    WorkersOption,
    output_option,
    planners_option,
    positive_finite,
    scenario_file,
    seeds_option,
    shortcut_option,
)


@app.command()
def compare(
    scenario: OptionalScenarioArg = None,
    seeds: Annotated[int, seeds_option("Runs per setting, with seeds first-seed .. first-seed+N-1")] = 50,
    first_seed: Annotated[int, typer.Option(help="First seed.", min=0, metavar="N")] = 0,
    goal_bias: Annotated[
        str,
        typer.Option(
            help="Comma-separated p_goal values to compare (paper: 0 = Case 1, 0.01 = Case 2).",
            metavar="P,P,...",
        ),
    ] = "0,0.01",
    goal_connect: GoalConnectOption = None,
    both: Annotated[
        bool, typer.Option("--both", help="Run every setting with and without goal connection.")
    ] = False,
    tolerance: Annotated[
        float | None,
        typer.Option(
            help="Override goal.tolerance [m] (e.g. 0.1 for the paper-exact RRT) [default: the "
            "scenario's goal.tolerance].",
            callback=positive_finite,
            metavar="METRES",
            show_default=False,
        ),
    ] = None,
    max_iterations: MaxIterationsOption = None,
    bases: Annotated[
        str | None,
        typer.Option(
            help="Comma-separated bases to compare: fixed, free-floating (a free-floating scenario can run "
            "both; its mass properties are then ignored for 'fixed') [default: the scenario's].",
            show_default=False,
            metavar="fixed,free-floating",
        ),
    ] = None,
    reaction_null_space: Annotated[
        str | None,
        typer.Option(
            "--reaction-null-space",
            "--rns",
            help="Reaction null space for free-floating settings: off, on, or off,on for both "
            "[default: the scenario's].",
            show_default=False,
            metavar="off|on|off,on",
        ),
    ] = None,
    algorithms: Annotated[
        str | None,
        planners_option(
            f"Comma-separated planners: {PLANNER_LIST} (p_goal, goal connection and reaction null space "
            "settings apply to rrt) [default: the scenario's]."
        ),
    ] = None,
    shortcut: Annotated[
        bool | None,
        shortcut_option(
            "Shorten every found path, reporting lengths before and after [default: the scenario's]."
        ),
    ] = None,
    workers: WorkersOption = None,
    out: Annotated[
        Path | None, output_option("Output folder [default: out/<scenario name>-compare].", folder=True)
    ] = None,
) -> None:
    """Run settings over many seeds: success rate, iterations, tree size, path, time (median [IQR]), and
    the spacecraft's attitude change for a free-floating base.

    The runs go to worker processes (--workers); the records do not depend on how many: the same seed
    gives the same numbers, timing aside, as `spacearm plan --seed`.
    """
    import functools

    from spacearm_cli.batch.executors import make_executor
    from spacearm_cli.compare import compare_runs, compare_settings, start_compare_worker
    from spacearm_cli.report.documents import compare_document, compare_summary
    from spacearm_cli.report.files import check_output_path, write_json_atomic
    from spacearm_cli.report.study_figures import compare_figure
    from spacearm_cli.report.tables import compare_progress, compare_table, console, err_console
    from spacearm_cli.scenario import load_scenario

    biases = floats(goal_bias, "--goal-bias")
    base_names = choices(bases, "--bases", ("fixed", "free-floating"))
    algorithm_names = choices(algorithms, "--algorithms", tuple(PLANNERS))
    rns_values = (
        [v == "on" for v in choices(reaction_null_space, "--reaction-null-space", ("off", "on"))]
        if reaction_null_space is not None
        else None
    )
    with user_errors():
        loaded = load_scenario(scenario_file(scenario))
        settings, problem = compare_settings(
            loaded,
            algorithm_names,
            base_names,
            {
                "goal_bias": biases,
                "goal_connect": [True, False] if both else [goal_connect],
                "reaction_null_space": rns_values,
            },
            tolerance=tolerance,
            max_iterations=max_iterations,
            shortcut=shortcut,
        )
        s = loaded.scenario
        out_dir = out if out is not None else Path("out") / f"{s.name}-compare"
        check_output_path(out_dir, folder=True)  # now, not after the runs
        planners = tuple(dict.fromkeys(o.planner for _, _, o in settings))
        floating = any(p.mass is not None for _, p, _ in settings)
        warm_up_kernels(list(planners), floating=floating)
    seed_list = list(range(first_seed, first_seed + seeds))
    total = len(settings) * len(seed_list)
    n_workers = min(worker_count(workers), total)
    start = None if n_workers == 1 else functools.partial(start_compare_worker, planners, floating)
    try:
        with user_errors(), compare_progress() as progress:
            task = progress.add_task("comparing", total=total)
            advance = functools.partial(progress.advance, task)
            with make_executor("process", n_workers, initializer=start) as executor:
                records = compare_runs(loaded, settings, seed_list, advance, executor.results)
    except KeyboardInterrupt:
        err_console.print("interrupted: nothing written", highlight=False)
        raise typer.Exit(130) from None
    title = f"{s.name}: {seeds} seeds per setting, tolerance {problem.tolerance:g} m"
    with user_errors():
        write_json_atomic(
            out_dir / "compare.json", compare_document(loaded, problem.tolerance, seed_list, records)
        )
        compare_figure(records, out_dir / "compare.png", title)
    console.print(compare_table(compare_summary(records), title))
    console.print(f"wrote {out_dir / 'compare.json'} and {out_dir / 'compare.png'}")


@app.command("bench-ik")
def bench_ik(
    scenario: OptionalScenarioArg = None,
    solvers: Annotated[
        str,
        typer.Option(
            help="Comma-separated solvers: fabrik-paper, fabrik, dls, ccd, jt.", metavar="SOLVER,..."
        ),
    ] = "fabrik-paper,fabrik,dls,ccd,jt",
    targets: Annotated[
        int,
        typer.Option(
            help="Random reachable targets for the statistics (M), at most 1000000.",
            min=1,
            max=1_000_000,
            metavar="M",
        ),
    ] = 1000,
    tolerance: Annotated[
        float,
        typer.Option(
            "--tolerance",
            "--tol",
            help="Tolerance on |p_E - target| [m].",
            callback=positive_finite,
            metavar="METRES",
        ),
    ] = 1e-4,
    max_iterations: Annotated[
        int,
        typer.Option(
            "--max-iterations",
            "--max-iters",
            help="Iteration budget per solve (K, at most a million: the solvers converge in tens).",
            min=1,
            max=1_000_000,
            metavar="K",
        ),
    ] = 1000,
    seed: Annotated[int, typer.Option(help="Seed of the random targets.", min=0, metavar="N")] = 0,
    pose: Annotated[
        bool,
        typer.Option(
            "--pose",
            help="Random full-pose targets (position and orientation): dls, ccd and jt solve them; "
            "fabrik and fabrik-paper are position-only and are left out.",
        ),
    ] = False,
    angular_tolerance: Annotated[
        float,
        typer.Option(
            help="With --pose: tolerance on the end-effector frame's angle [deg], in (0, 180].",
            callback=positive_finite,
            max=180,
            metavar="DEGREES",
        ),
    ] = 0.1,
    out: Annotated[
        Path | None, output_option("Output folder [default: out/<scenario name>-bench-ik].", folder=True)
    ] = None,
) -> None:
    """Benchmark IK solvers: the paper's Table 3 and Table 4, then M random reachable targets (positions,
    or with --pose full poses)."""
    import numpy as np

    from spacearm_cli import bench
    from spacearm_cli.core.ik.solve import POSE_SOLVERS, SOLVERS
    from spacearm_cli.report.files import check_output_path, write_json_atomic
    from spacearm_cli.report.study_figures import bench_figures
    from spacearm_cli.report.tables import bench_tables, console, count_progress, err_console
    from spacearm_cli.scenario import load_scenario

    names = [s.strip() for s in solvers.split(",") if s.strip()]
    unknown = [s for s in names if s not in SOLVERS]
    if unknown or not names:
        raise typer.BadParameter(
            f"unknown solver(s) {unknown}; choose from {', '.join(SOLVERS)}", param_hint="--solvers"
        )
    random_solvers = names
    if pose:
        random_solvers = [s for s in names if s in POSE_SOLVERS]
        skipped = [s for s in names if s not in POSE_SOLVERS]
        if skipped:
            err_console.print(f"--pose: {', '.join(skipped)} position-only, left out of the random poses")
        if not random_solvers:
            raise typer.BadParameter(f"--pose needs one of {', '.join(POSE_SOLVERS)}", param_hint="--solvers")
    with user_errors():
        loaded = load_scenario(scenario_file(scenario))
        problem = loaded.to_problem()
        out_dir = out if out is not None else Path("out") / f"{loaded.scenario.name}-bench-ik"
        check_output_path(out_dir, folder=True)  # now, not after the benchmark
        warm_up_kernels([], ik=True)
    with err_console.status("Tables 3 and 4…"):
        t3 = bench.table3(problem)
        t4 = bench.table4(problem, names, max_iterations, tolerance)
    with count_progress("random targets") as progress:
        task = progress.add_task("solves", total=len(random_solvers) * targets)
        doc = bench.bench_document(
            loaded,
            problem,
            random_solvers,
            targets,
            tolerance,
            max_iterations,
            seed,
            t3,
            t4,
            lambda: progress.advance(task),
            np.radians(angular_tolerance) if pose else None,
        )
    with user_errors():
        write_json_atomic(out_dir / "bench_ik.json", doc)
        figures = bench_figures(doc, out_dir)
    for table in bench_tables(doc):
        console.print(table)
    console.print(f"wrote {out_dir / 'bench_ik.json'}, " + ", ".join(str(f) for f in figures))
