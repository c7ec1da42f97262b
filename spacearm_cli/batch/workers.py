"""The work of one run in whichever process runs it, the executors' worker start-up, and running a
batch's jobs with its records written to disk as they arrive."""

from __future__ import annotations

import functools
import json
import signal
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from spacearm_cli.batch.executors import Executor
from spacearm_cli.batch.executors import make_executor as _make_executor
from spacearm_cli.batch.jobs import TIMING_FIELDS, BatchRecord, Entry, Job
from spacearm_cli.core.planning.options import PlannerOptions
from spacearm_cli.core.types import Problem
from spacearm_cli.errors import OutputError
from spacearm_cli.report.files import write_crash_log, write_jsonl_atomic
from spacearm_cli.runner import error_record, run_record
from spacearm_cli.scenario import Scenario, planner_options, to_problem

# ---------------------------------------------------------------------------------------------
# The work of one run, in whichever process runs it.

_warm = False


def warm_worker() -> None:
    """Load the compiled kernels once per process, so that no run's planning time includes it."""
    global _warm
    if not _warm:
        from spacearm_cli.core.warmup import warm_up

        warm_up(ik=False)
        _warm = True


@functools.lru_cache(maxsize=64)
def _setup(
    text: str, directory: str, time_limit: float | None, algorithm: str | None
) -> tuple[Problem, PlannerOptions]:
    """Problem and options of a scenario's text (validated by the parent; parsed once per process)."""
    scenario = Scenario.model_validate(yaml.safe_load(text))
    return to_problem(scenario, Path(directory)), planner_options(scenario, algorithm, time_limit=time_limit)


def run_job(job: Job) -> BatchRecord:
    """One run reduced to its record: which scenario and seed, then `runner.run_record`'s record."""
    warm_worker()
    problem, options = _setup(job.text, job.directory, job.time_limit, job.algorithm)
    t0 = time.perf_counter()
    try:
        record = run_record(problem, options, job.seed)
    except Exception as exc:  # a bug: recorded, and the other runs go on
        log = write_crash_log(exc, f"batch run: {job.file}, seed {job.seed}")
        message = f"{type(exc).__name__}: {exc} (traceback in {log})"
        record = error_record(problem, options, job.seed, message)
    return BatchRecord(job.name, job.file, job.sha256, record, options.time_limit, time.perf_counter() - t0)


def _die_with_parent() -> None:
    """Linux: ask the kernel to kill this worker when its parent dies, so that a batch killed with
    SIGKILL leaves no workers behind (elsewhere a no-op)."""
    import ctypes
    import sys

    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _init_process_worker() -> None:
    """A pool worker leaves Ctrl-C to the parent (which stops it), dies with the parent, and loads the
    kernels."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent()
    warm_worker()


# The files a batch writes into its folder besides runs.jsonl: an earlier batch's are removed at the
# start, so that an interrupted re-run never leaves them beside the new records.
BATCH_FILES = ("summary.json", "junit.xml", "report.html")
LOCK_NAME = ".spacearm-batch.lock"


def claim_folder(out_dir: Path) -> Any:
    """Lock `out_dir` for this batch (an `OutputError` when another batch holds it) and remove an earlier
    batch's summary, JUnit report and report.html; returns the open lock file, held until it is closed."""
    import fcntl

    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        lock = (out_dir / LOCK_NAME).open("a+")
    except OSError as exc:
        raise OutputError(out_dir, exc.strerror or str(exc)) from None
    try:
        fcntl.flock(lock.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        lock.close()
        raise OutputError(
            out_dir, "another spacearm batch is writing into this folder; give another --out"
        ) from None
    for name in BATCH_FILES:
        try:
            (out_dir / name).unlink(missing_ok=True)
        except OSError as exc:
            lock.close()
            raise OutputError(
                out_dir / name, f"cannot remove an earlier batch's file: {exc.strerror or exc}"
            ) from None
    return lock


def make_executor(kind: str, workers: int, address: str | None = None) -> Executor:
    """`executors.make_executor` with the batch's worker start-up: a pool's workers leave Ctrl-C to the
    parent and load the kernels; one worker, this process, only loads them (Ctrl-C still stops it)."""
    start = None if kind != "process" else warm_worker if workers == 1 else _init_process_worker
    return _make_executor(kind, workers, address, start)


# ---------------------------------------------------------------------------------------------
# Running: records to disk as they arrive, sorted at the end.


@dataclass(slots=True)
class Outcome:
    """What a batch ran: its records (sorted by scenario, then seed), how many jobs, whether interrupted."""

    records: list[BatchRecord]
    total: int
    interrupted: bool
    wall_s: float
    runs_path: Path
    failed: int = field(default=0)


def record_order(entries: Sequence[Entry]) -> Callable[[BatchRecord], tuple[int, int]]:
    """Sort key of records: the scenario's place in the batch, then the seed."""
    index = {e.key: e.index for e in entries}
    return lambda r: (index[r.key], r.run.seed)


def execute(
    entries: Sequence[Entry],
    jobs: Sequence[Job],
    executor: Executor,
    out_dir: Path,
    on_record: Callable[[BatchRecord], None] | None = None,
    done: Sequence[BatchRecord] = (),
) -> Outcome:
    """Run `jobs` on `executor`, appending each record to `out_dir/runs.jsonl` as it arrives, after the
    records `done` (an earlier batch's, kept by `resume`).

    Ctrl-C (a KeyboardInterrupt, wherever it is raised, `on_record` included) stops the executor's
    workers; the records that had arrived stay on disk. Whatever happens the file is rewritten at the end,
    atomically, sorted by scenario and seed, so it does not depend on which worker finished first.
    """
    runs_path = out_dir / "runs.jsonl"
    write_jsonl_atomic(runs_path, [r.to_json() for r in done])
    try:
        partial = runs_path.open("a", encoding="utf-8")
    except OSError as exc:
        raise OutputError(runs_path, exc.strerror or str(exc)) from None
    records: list[BatchRecord] = list(done)
    interrupted = False
    t0 = time.perf_counter()
    try:
        with partial, executor:
            for record in executor.results(run_job, jobs):
                partial.write(json.dumps(record.to_json(), allow_nan=False) + "\n")
                partial.flush()
                records.append(record)
                if on_record is not None:
                    on_record(record)
    except KeyboardInterrupt:
        interrupted = True
    finally:  # also when the executor fails (a lost Dask cluster): the records that arrived, sorted
        records.sort(key=record_order(entries))
        write_jsonl_atomic(runs_path, [r.to_json() for r in records])
    wall_s = time.perf_counter() - t0
    failed = sum(not r.run.success for r in records)
    return Outcome(records, len(jobs) + len(done), interrupted, wall_s, runs_path, failed)


def strip_timing(record: BatchRecord) -> dict[str, Any]:
    """A record without its timing fields: what must be equal between executors and worker counts."""
    return {k: v for k, v in record.to_json().items() if k not in TIMING_FIELDS}
