"""`spacearm warm-up`: compile every kernel the commands use into numba's on-disk cache, once, visibly."""

from __future__ import annotations

from spacearm_cli.cli.app import app, user_errors


@app.command("warm-up")
def warm_up_command() -> None:
    """Compile every numba kernel the commands use (all planners on fixed and free-floating bases, the
    verifier, the IK solvers) into numba's cache, so that no later command compiles. Minutes on a fresh
    machine, once; a second run only loads the cache. Prints a line per group."""
    from spacearm_cli.core.compile_clock import compile_seconds
    from spacearm_cli.core.warmup import GROUPS, warm_group
    from spacearm_cli.report.tables import err_console, warm_up_progress

    # One process: numba's cache is not safe for two processes compiling the same function at once (each
    # may give a different signature the same data file; docs/performance.md, "First use").
    with user_errors():
        compiled = 0.0
        with warm_up_progress(len(GROUPS)) as advance:
            for name in GROUPS:
                before = compile_seconds()
                seconds = warm_group(name)
                compiled += compile_seconds() - before
                how = "compiled" if compile_seconds() > before else "loaded from the cache"
                advance(f"{name}: {how} in {seconds:.1f} s")
        err_console.print(
            f"kernels ready: {len(GROUPS)} groups, {compiled:.0f} s compiling"
            + ("" if compiled else " (all cached)"),
            highlight=False,
        )
