"""`spacearm validate`, `show` and `plan`: one scenario, one plan."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape

from spacearm_cli.cli.app import (
    PLANNER_LIST,
    PLANNERS,
    app,
    choices,
    planner_options_of,
    print_error,
    user_errors,
    warm_up_kernels,
)
from spacearm_cli.cli.options import (
    SCENARIO_HELP,
    GoalConnectOption,
    MaxIterationsOption,
    OptionalScenarioArg,
    ScenarioArg,
    TimeLimitOption,
    output_option,
    planners_option,
    scenario_file,
    shortcut_option,
)
from spacearm_cli.errors import OutputError, SpacearmError


@app.command()
def validate(
    scenarios: Annotated[
        list[Path], typer.Argument(help=f"{SCENARIO_HELP}; several are checked in turn.", metavar="SCENARIO")
    ],
) -> None:
    """Check scenario files and print a summary of each: arm, reach, obstacles, start clearance, target
    (exit 2 if any is bad; the others are still checked)."""
    from spacearm_cli.report.tables import console, scenario_summary
    from spacearm_cli.scenario import load_scenario

    bad = 0
    files = []
    for path in scenarios:  # names that are no file are reported before the kernels load
        try:
            files.append(scenario_file(path))
        except SpacearmError as exc:
            print_error(str(exc))
            bad += 1
    if files:
        with user_errors():
            warm_up_kernels([])
    for file in files:
        try:
            console.print(scenario_summary(load_scenario(file)))
        except SpacearmError as exc:
            print_error(str(exc))
            bad += 1
    if bad:
        raise typer.Exit(2)


@app.command()
def show(
    scenario: ScenarioArg,
    out: Annotated[Path, output_option("Image file to write: .png, .svg or .pdf.")] = Path("out/scene.png"),
) -> None:
    """Draw the arm at its start configuration, the obstacles and the target (3-D, equal scales)."""
    from spacearm_cli.report.figures import image_format, show_scene
    from spacearm_cli.report.files import check_output_path
    from spacearm_cli.report.tables import console
    from spacearm_cli.scenario import load_scenario

    with user_errors():
        image_format(out)  # a suffix it cannot write is bad input, before any work
        check_output_path(out)
        path = scenario_file(scenario)
        warm_up_kernels([])
        show_scene(load_scenario(path).to_problem(), out)
    console.print(f"wrote {out}")


@app.command("export-urdf")
def export_urdf(
    scenario: ScenarioArg,
    out: Annotated[Path, output_option("URDF file to write; the SRDF is written beside it (.srdf).")] = Path(
        "out/arm.urdf"
    ),
) -> None:
    """Write the scenario's arm as a URDF and an SRDF (docs/urdf.md).

    The URDF has the arm's capsules as collision geometry (a cylinder and two end spheres each), the
    spacecraft's body on the base link, and the mass properties of a free-floating base; every joint
    turns about z of its frame. The SRDF disables the link pairs spacearm never checks.
    """
    from spacearm_cli.report.files import check_output_path
    from spacearm_cli.report.tables import console
    from spacearm_cli.report.urdf import write_urdf
    from spacearm_cli.scenario import load_scenario

    with user_errors():
        if out.suffix.lower() != ".urdf":
            raise OutputError(out, "expected a file name ending in .urdf (the SRDF gets .srdf beside it)")
        check_output_path(out)
        check_output_path(out.with_suffix(".srdf"))
        loaded = load_scenario(scenario_file(scenario))
        urdf, srdf = write_urdf(loaded.to_problem(), out, loaded.scenario.name)
    console.print(f"wrote {escape(str(urdf))} and {escape(str(srdf))}")


@app.command()
def plan(
    scenario: OptionalScenarioArg = None,
    out: Annotated[
        Path | None, output_option("Output folder [default: out/<scenario name>].", folder=True)
    ] = None,
    seed: Annotated[
        int | None,
        typer.Option(help="Random seed [default: the scenario's planner.seed].", min=0, metavar="N"),
    ] = None,
    goal_bias: Annotated[
        float | None,
        typer.Option(
            help="p_goal in [0, 1] of rrt and rrt-star, overriding the scenario (0 = the paper's Case 1) "
            "[default: the scenario's planner.goal_bias].",
            min=0,
            max=1,
            metavar="P",
        ),
    ] = None,
    time_limit: TimeLimitOption = None,
    max_iterations: MaxIterationsOption = None,
    goal_connect: GoalConnectOption = None,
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
        planners_option(
            f"Planner: {PLANNER_LIST} [default: the scenario's planner.algorithm].", several=False
        ),
    ] = None,
    shortcut: Annotated[
        bool | None,
        shortcut_option(
            "Shorten the found path (every new edge certified; fixed base) [default: the scenario's]."
        ),
    ] = None,
    trajectory: Annotated[
        str | None,
        typer.Option(
            metavar="polyline|spline|none",
            help="Time parameterisation: polyline (time-optimal along the certified path, at rest at "
            "each node), spline (TOPP-RA along a certified spline), none [default: the scenario's "
            "trajectory.mode, polyline].",
            show_default=False,
        ),
    ] = None,
    no_plots: Annotated[
        bool, typer.Option("--no-plots", help="Write no figures: path.json and trajectory.csv only.")
    ] = False,
) -> None:
    """Plan with the paper's RRT + FABRIK (or another planner); write path.json, trajectory.csv and Figures
    9-12 (exit 1 if no path is found).

    With a free-floating base the spacecraft moves with the arm (zero momentum): every node stores the
    base pose, collisions are checked with the arm placed by it, and base_motion.png shows it.
    """
    from spacearm_cli.report.files import check_output_path
    from spacearm_cli.report.tables import console, err_console, plan_progress, plan_table
    from spacearm_cli.runner import TRAJECTORY_MODES, run_plan, write_plan
    from spacearm_cli.scenario import load_scenario

    if trajectory is not None:
        choices(trajectory, "--trajectory", TRAJECTORY_MODES)
    if algorithm is not None and len(choices(algorithm, "--algorithm", tuple(PLANNERS))) > 1:
        raise typer.BadParameter(
            f"plan runs one planner, got {algorithm!r} (compare --algorithms runs several)",
            param_hint="--algorithm",
        )
    with user_errors():
        loaded = load_scenario(scenario_file(scenario))
        options = planner_options_of(
            loaded,
            algorithm,
            goal_bias=goal_bias,
            time_limit=time_limit,
            max_iterations=max_iterations,
            goal_connect=goal_connect,
            reaction_null_space=reaction_null_space,
            shortcut=shortcut,
        )
        s = loaded.scenario
        seed = s.planner.seed if seed is None else seed
        out_dir = out if out is not None else Path("out") / s.name
        check_output_path(out_dir, folder=True)  # now, not after planning
        floating = s.base.type == "free_floating"
        warm_up_kernels([options.planner], floating=floating, shortcut=options.shortcut)
        with plan_progress() as progress:
            task = progress.add_task("planning", total=options.max_iterations, nodes=1, best=float("nan"))

            def update(iterations: int, nodes: int, best: float) -> None:
                progress.update(task, completed=iterations, nodes=nodes, best=best)

            run = run_plan(loaded, options, seed, trajectory, update)
        write_plan(run, out_dir, figures=not no_plots)
    console.print(plan_table(run.document, out_dir))
    timed = run.document.get("trajectory")
    if timed is not None and not timed["checks"]["passed"]:
        err_console.print(
            "[bold red]trajectory checks failed:[/] " + escape("; ".join(timed["checks"]["failures"]))
        )
    raise typer.Exit(0 if run.success else 1)
