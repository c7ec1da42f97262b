"""`spacearm batch`: a suite of scenarios over many seeds, with a JUnit report and OMPL logs."""

from __future__ import annotations

import signal
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from spacearm_cli.cli.app import (
    PLANNER_LIST,
    PLANNERS,
    app,
    choices,
    print_error,
    user_errors,
    warm_up_kernels,
    worker_count,
)
from spacearm_cli.cli.options import (
    TimeLimitOption,
    WorkersOption,
    output_option,
    planners_option,
    seeds_option,
)

if TYPE_CHECKING:
    from spacearm_cli.batch import Resumed


class ExecutorName(StrEnum):
    """Where `batch` runs: worker processes here, or a Dask distributed cluster."""

    process = "process"
    dask = "dask"


@app.command()
def batch(
    paths: Annotated[
        list[Path],
        typer.Argument(
            help="Scenario files, or folders of them (each folder's *.yaml, *.yml), or names of shipped "
            "scenarios; `scenarios`, when there is no such folder here, is the shipped suite.",
            metavar="PATH",
            show_default=False,
        ),
    ],
    seeds: Annotated[
        int,
        seeds_option(
            "Runs per scenario, with seeds planner.seed .. planner.seed+N-1 "
            "(`spacearm plan FILE --seed S` reproduces any run)"
        ),
    ] = 20,
    workers: WorkersOption = None,
    out: Annotated[Path, output_option("Folder for runs.jsonl and summary.json.", folder=True)] = Path(
        "out/batch"
    ),
    junit: Annotated[
        Path | None, output_option("JUnit XML report [default: OUT/junit.xml].", "--junit")
    ] = None,
    ompl_log: Annotated[
        Path | None,
        output_option(
            "Also write OMPL benchmark logs (for ompl_benchmark_statistics.py and Planner Arena): "
            "FILE for one scenario, FILE's stem + .<scenario> for several (one experiment per file) "
            "[default: none].",
            "--ompl-log",
            show_default=False,
        ),
    ] = None,
    time_limit: TimeLimitOption = None,
    algorithms: Annotated[
        str | None,
        planners_option(
            f"Comma-separated planners to run every scenario with ({PLANNER_LIST}; one entry each, "
            "'name [planner]'; the OMPL log puts them side by side) [default: each scenario's "
            "planner.algorithm]."
        ),
    ] = None,
    executor: Annotated[
        ExecutorName,
        typer.Option(
            help="Where runs go: local worker processes, or a Dask cluster.", metavar="process|dask"
        ),
    ] = ExecutorName.process,
    address: Annotated[
        str | None,
        typer.Option(
            help="Dask scheduler, e.g. tcp://HOST:8786 [default: start a local cluster on loopback].",
            metavar="tcp://HOST:PORT",
        ),
    ] = None,
    resume: Annotated[
        bool,
        typer.Option(
            "--resume",
            help="Keep the records in OUT/runs.jsonl that this batch would write (same file bytes, "
            "planner, seed and time limit) and run only the missing runs: after an interrupted or killed "
            "batch, the final records are an uninterrupted batch's, timing aside.",
        ),
    ] = False,
) -> None:
    """Run every scenario for N seeds in parallel; check each scenario's `expect:` block; write records,
    a summary and a JUnit report (exit 0 all expectations hold, 1 one is missed, 2 bad input, 130 Ctrl-C)."""
    import datetime as dt

    from spacearm_cli import batch as engine
    from spacearm_cli.batch.junit import junit_xml
    from spacearm_cli.batch.ompl_log import write_ompl_logs
    from spacearm_cli.batch.report_html import batch_report_html
    from spacearm_cli.report.files import write_json_atomic, write_text_atomic
    from spacearm_cli.report.tables import batch_progress, batch_table, console, err_console, shown
    from spacearm_cli.scenario.loading import find_scenario

    planners = choices(algorithms, "--algorithms", tuple(PLANNERS))
    started = dt.datetime.now().astimezone()
    with user_errors():
        junit_path = junit if junit is not None else out / "junit.xml"
        for path in [junit_path, out / "summary.json"] + ([ompl_log] if ompl_log is not None else []):
            engine.check_output_path(path)  # every output checked before any run
        entries = engine.prepare([find_scenario(p, folders=True) for p in paths], seeds, planners)
        for e in entries:
            if e.error is not None:
                print_error(e.error)
            elif e.skipped is not None:
                err_console.print(f"{shown(e.file)}: {shown(e.skipped)}", highlight=False, soft_wrap=True)
        jobs = engine.jobs_of(entries, time_limit)
        n_workers = worker_count(workers, local=executor.value == "process" or address is None)
        runner = engine.make_executor(executor.value, n_workers, address)
        warm_up_kernels(list(PLANNERS), floating=True)
        lock = engine.claim_folder(out)
        resumed = engine.resume(jobs, out / "runs.jsonl")
        if resume:
            if resumed.done or resumed.torn or resumed.dropped:
                err_console.print(_resume_note(resumed, len(jobs)), highlight=False, soft_wrap=True)
            done, jobs = resumed.done, resumed.pending
        else:
            done = []
            if resumed.done:
                err_console.print(
                    f"replacing {len(resumed.done)} records of an earlier batch in "
                    f"{shown(str(out / 'runs.jsonl'))} (--resume keeps them)",
                    highlight=False,
                    soft_wrap=True,
                )
        terminated = []

        def on_sigterm(signum: int, frame: object) -> None:  # as Ctrl-C: stop the workers, keep records
            terminated.append(signum)
            raise KeyboardInterrupt

        previous = signal.signal(signal.SIGTERM, on_sigterm)
        try:
            with batch_progress() as progress:
                failed = sum(not r.run.success for r in done)
                task = progress.add_task("runs", total=len(jobs) + len(done), failed=failed)
                progress.update(task, advance=len(done))

                def advance(record: engine.BatchRecord) -> None:
                    failed = progress.tasks[task].fields["failed"] + (not record.run.success)
                    progress.update(task, advance=1, failed=failed)

                outcome = engine.execute(entries, jobs, runner, out, advance, done)
        finally:
            signal.signal(signal.SIGTERM, previous)
    if outcome.interrupted:
        lock.close()
        how = "terminated (SIGTERM)" if terminated else "interrupted"
        err_console.print(
            f"{how}: {len(outcome.records)} of {outcome.total} runs finished, records in "
            f"{shown(str(outcome.runs_path))}",
            highlight=False,
            soft_wrap=True,
        )
        raise typer.Exit(143 if terminated else 130)
    summaries = engine.summarise(entries, outcome.records)
    code = engine.exit_code(summaries, outcome.interrupted)
    written = [outcome.runs_path, out / "summary.json", junit_path, out / "report.html"]
    title = (
        f"{len(outcome.records)} runs ({seeds} seeds per scenario) in {outcome.wall_s:.1f} s on "
        f"{runner.description}"
    )
    with user_errors():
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
        write_text_atomic(junit_path, junit_xml(summaries, outcome.wall_s, started))
        write_text_atomic(out / "report.html", batch_report_html(entries, summaries, outcome.records, title))
        if ompl_log is not None:
            written += write_ompl_logs(ompl_log, entries, outcome.records, time_limit, started)
    console.print(batch_table(summaries, title))
    for s in summaries:
        if s["status"] in (engine.FAILED, engine.ERROR):
            console.print(
                f"[red]{shown(s['name'])}[/]: {shown(s['reason'])}", highlight=False, soft_wrap=True
            )
    lock.close()
    console.print("wrote " + ", ".join(str(p) for p in written), highlight=False, soft_wrap=True)
    raise typer.Exit(code)


def _resume_note(resumed: Resumed, total: int) -> str:
    """One line: how many runs `--resume` keeps, and what it dropped."""
    dropped = []
    if resumed.torn:
        dropped.append("a torn last line")
    if resumed.dropped:
        dropped.append(f"{resumed.dropped} records of other runs or unreadable")
    note = f"resuming: {len(resumed.done)} of {total} runs already in runs.jsonl"
    return note + (f" (dropped {', '.join(dropped)})" if dropped else "")
