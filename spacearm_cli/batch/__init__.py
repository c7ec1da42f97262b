"""`spacearm batch`: every scenario for N seeds, on worker processes or a Dask cluster (`executors`).

A run's record depends only on the scenario file's bytes and the seed: each job carries the file's text,
the worker parses it itself and calls `runner.run_record`, so neither the worker count nor the executor
changes a record (only its timing fields). Records are written as they arrive, so an interrupted batch
keeps every finished run, and rewritten sorted by scenario then seed when the batch ends. Every planner
of the registry can run a scenario (`--algorithms`); one that cannot plan it is skipped with the reason.

The package: `jobs` (scenarios, jobs, records, `--resume`), `workers` (one run, the executors' worker
start-up, running the jobs), `verdicts` (statistics, `expect:` blocks, the exit code), `executors`, and
the batch's report formats: `junit`, `ompl_log` and `report_html`. No terminal output here: the CLI draws
progress and tables (`report.tables`).
"""

from __future__ import annotations

from spacearm_cli.batch.executors import DaskExecutor, Executor, InlineExecutor, ProcessExecutor
from spacearm_cli.batch.jobs import (
    MAX_RECORD_BYTES,
    SCENARIO_SUFFIXES,
    TIMING_FIELDS,
    BatchRecord,
    Entry,
    Job,
    Resumed,
    discover,
    jobs_of,
    prepare,
    resume,
)
from spacearm_cli.batch.verdicts import (
    ERROR,
    FAILED,
    PASSED,
    SKIPPED,
    check_expectations,
    exit_code,
    scenario_stats,
    summarise,
)
from spacearm_cli.batch.workers import (
    BATCH_FILES,
    Outcome,
    claim_folder,
    execute,
    make_executor,
    run_job,
    strip_timing,
    warm_worker,
)
from spacearm_cli.errors import BatchInputError
from spacearm_cli.report.files import check_output_path

__all__ = [
    "BATCH_FILES",
    "ERROR",
    "FAILED",
    "MAX_RECORD_BYTES",
    "PASSED",
    "SCENARIO_SUFFIXES",
    "SKIPPED",
    "TIMING_FIELDS",
    "BatchInputError",
    "BatchRecord",
    "DaskExecutor",
    "Entry",
    "Executor",
    "InlineExecutor",
    "Job",
    "Outcome",
    "ProcessExecutor",
    "Resumed",
    "check_expectations",
    "check_output_path",
    "claim_folder",
    "discover",
    "execute",
    "exit_code",
    "jobs_of",
    "make_executor",
    "prepare",
    "resume",
    "run_job",
    "scenario_stats",
    "strip_timing",
    "summarise",
    "warm_worker",
]
