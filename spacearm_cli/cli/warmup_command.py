"""`spacearm warm-up`: compile every kernel the commands use into numba's on-disk cache, once, visibly."""

from __future__ import annotations

from typing import Annotated

import typer

from spacearm_cli.cli.app import app, user_errors


@app.command("warm-up")
def warm_up_command(
    jobs: Annotated[
        int,
        typer.Option(
            "--jobs",
            "-j",
            min=1,
            metavar="N",
            help="Processes compiling groups of kernels side by side (each group in one process).",
        ),
    ] = 1,
) -> None:
    """Compile every numba kernel the commands use (all planners on fixed and free-floating bases, the
    verifier, the IK solvers) into numba's cache, so that no later command compiles. Minutes on a fresh
    machine, once; a second run only loads the cache. Prints a line per group."""
    from spacearm_cli.core.warmup import COLD_COMPILE_S, GROUPS, Warmed, warm_group_job
    from spacearm_cli.executors import InlineExecutor, ProcessExecutor
    from spacearm_cli.report.tables import err_console, warm_up_progress

    with user_errors():
        # In processes, the longest groups first: the last to finish decides the wall time.
        names = list(GROUPS) if jobs == 1 else sorted(GROUPS, key=lambda name: -COLD_COMPILE_S[name])
        executor = InlineExecutor() if jobs == 1 else ProcessExecutor(min(jobs, len(names)))
        compiled = 0.0
        with warm_up_progress(len(names)) as advance, executor:
            for warmed in executor.results(warm_group_job, names):
                assert isinstance(warmed, Warmed)
                compiled += warmed.compiled_s
                how = "compiled" if warmed.compiled_s > 0.0 else "loaded from the cache"
                advance(f"{warmed.group}: {how} in {warmed.seconds:.1f} s")
        err_console.print(
            f"kernels ready: {len(names)} groups, {compiled:.0f} s compiling"
            + ("" if compiled else " (all cached)"),
            highlight=False,
        )
