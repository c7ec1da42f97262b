"""`spacearm warm-up`: compile every kernel the commands use into numba's on-disk cache, once, visibly."""

from __future__ import annotations

import multiprocessing
import os
import queue
import time
from collections.abc import Callable, Iterator
from typing import Annotated

import typer

from spacearm_cli.cli.app import app, user_errors
from spacearm_cli.errors import SpacearmError

# Side by side, each process can take about 1.3 GB while it compiles (docs/performance.md, "First use").
MAX_DEFAULT_JOBS = 4


def default_jobs() -> int:
    """The CPUs this process may use, at most `MAX_DEFAULT_JOBS`."""
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    return max(1, min(cpus, MAX_DEFAULT_JOBS))


def _in_processes(chains: list[list[str]]) -> Iterator[tuple[str, float, float]]:
    """Warm each chain of groups in a spawned process of its own (numba and fork do not mix well);
    yields each group's (name, seconds, seconds compiling) as it finishes. A failed child is an error
    carrying its traceback; leaving early (Ctrl-C) stops the children."""
    from spacearm_cli.core.warmup import warm_chain

    context = multiprocessing.get_context("spawn")
    results = context.Queue()
    children = [context.Process(target=warm_chain, args=(chain, results), daemon=True) for chain in chains]
    try:
        for child in children:
            child.start()
        for _ in range(sum(map(len, chains))):
            while True:
                try:
                    answer = results.get(timeout=1.0)
                    break
                except queue.Empty:
                    if any(child.exitcode not in (None, 0) for child in children):
                        raise SpacearmError("a warm-up process died without a word") from None
            if isinstance(answer, str):  # a child's traceback: a bug, logged whole as the command's
                failure = RuntimeError(f"a warm-up process failed: {answer.strip().splitlines()[-1]}")
                failure.add_note(f"the warm-up process's traceback:\n{answer}")
                raise failure
            yield answer
        for child in children:
            child.join()
    finally:
        for child in children:
            if child.is_alive():
                child.terminate()


def _in_this_process(names: list[str]) -> Iterator[tuple[str, float, float]]:
    from spacearm_cli.core.warmup import warm_group_job

    for name in names:
        yield warm_group_job(name)


@app.command("warm-up")
def warm_up_command(
    jobs: Annotated[
        int,
        typer.Option(
            "--jobs",
            "-j",
            min=0,
            metavar="N",
            show_default="0: the CPUs, at most 4",
            help="Processes compiling groups of kernels side by side (each about 1.3 GB while compiling).",
        ),
    ] = 0,
) -> None:
    """Compile every numba kernel the commands use (all planners on fixed and free-floating bases, the
    verifier, the IK solvers) into numba's cache, so that no later command compiles. Minutes on a fresh
    machine, once; a second run only loads the cache. Prints a line per group."""
    from spacearm_cli.core.warmup import GROUPS, chains
    from spacearm_cli.report.tables import err_console, warm_up_progress

    with user_errors():
        t0 = time.perf_counter()
        dealt = chains(jobs or default_jobs())
        warmed: Callable[[], Iterator[tuple[str, float, float]]] = (
            (lambda: _in_processes(dealt)) if len(dealt) > 1 else (lambda: _in_this_process(list(GROUPS)))
        )
        compiled = 0.0
        with warm_up_progress(len(GROUPS)) as advance:
            for name, seconds, compiled_s in warmed():
                compiled += compiled_s
                how = "compiled" if compiled_s > 0.0 else "loaded from the cache"
                advance(f"{name}: {how} in {seconds:.1f} s")
        processes = f" in {len(dealt)} processes" if len(dealt) > 1 else ""
        err_console.print(
            f"kernels ready in {time.perf_counter() - t0:.0f} s: {len(GROUPS)} groups, "
            f"{compiled:.0f} s compiling{processes}" + ("" if compiled else " (all cached)"),
            highlight=False,
        )
