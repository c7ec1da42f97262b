"""`spacearm batch`: every scenario for N seeds, on worker processes or a Dask cluster (`executors`).

A run's record depends only on the scenario file's bytes and the seed: each job carries the file's text,
the worker parses it itself and calls `runner.run_record`, so neither the worker count nor the executor
changes a record (only its timing fields). Records are written as they arrive, so an interrupted batch
keeps every finished run, and rewritten sorted by scenario then seed when the batch ends. Every planner
of the registry can run a scenario (`--algorithms`); one that cannot plan it is skipped with the reason.

No terminal output here: the CLI draws progress and tables (`report.tables`), this module runs and
judges; `report.junit` and `report.ompl_log` write the reports.
"""

from __future__ import annotations

import functools
import hashlib
import json
import signal
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np
import yaml

from spacearm_cli.core.errors import UnsupportedProblemError
from spacearm_cli.core.planning.options import PlannerOptions
from spacearm_cli.core.planning.registry import planner_spec
from spacearm_cli.core.types import Problem
from spacearm_cli.errors import BatchInputError, OutputError, ScenarioError, SpacearmError
from spacearm_cli.executors import DaskExecutor, Executor, InlineExecutor, ProcessExecutor
from spacearm_cli.executors import make_executor as _make_executor
from spacearm_cli.report.files import check_output_path, write_crash_log, write_jsonl_atomic
from spacearm_cli.report.records import RunRecord
from spacearm_cli.runner import error_record, run_record
from spacearm_cli.scenario import Expect, LoadedScenario, Scenario, load_scenario, planner_options, to_problem

__all__ = [
    "BatchInputError",
    "DaskExecutor",
    "Executor",
    "InlineExecutor",
    "ProcessExecutor",
    "check_output_path",
]

SCENARIO_SUFFIXES = (".yaml", ".yml")
# Fields of a record that measure time; every other field is a function of (file bytes, seed).
TIMING_FIELDS = ("planning_s", "compile_s", "run_s")


# ---------------------------------------------------------------------------------------------
# Scenarios and jobs.


@dataclass(frozen=True, slots=True)
class Entry:
    """One scenario file of a batch: loaded and run, or the one-line reason it is not run.

    Attributes:
        index: position in the batch; records sort by it, then by seed.
        path: the file, as found.
        name: the scenario's name, or the file's stem when the file is bad.
        loaded: the validated scenario (None when the file is bad).
        text: the file's text, sent to the workers (None when the file is bad).
        error: the file's `ScenarioError` message (bad input), else None.
        skipped: why a valid scenario is not run, else None.
        seeds: the seeds it runs, planner.seed + k for k = 0..N-1.
        algorithm: the planner it runs (`--algorithms`), or None for the scenario's planner.algorithm.
    """

    index: int
    path: Path
    name: str
    loaded: LoadedScenario | None = None
    text: str | None = None
    error: str | None = None
    skipped: str | None = None
    seeds: tuple[int, ...] = ()
    algorithm: str | None = None

    @property
    def file(self) -> str:
        """The file as records and reports name it (POSIX separators)."""
        return self.path.as_posix()

    @property
    def planner(self) -> str:
        """The planner this entry runs."""
        if self.algorithm is not None:
            return self.algorithm
        return self.loaded.scenario.planner.algorithm if self.loaded is not None else "rrt"

    def options(self, time_limit: float | None = None) -> PlannerOptions:
        """The options this entry's runs take (`time_limit` [s] from the command line, if given)."""
        assert self.loaded is not None, "a bad file has no options"
        return planner_options(self.loaded.scenario, self.planner, time_limit=time_limit)

    @property
    def key(self) -> tuple[str, str]:
        """(file, planner): what its records carry, so one file can run with several planners."""
        return self.file, self.planner

    @property
    def runnable(self) -> bool:
        return self.loaded is not None and self.error is None and self.skipped is None


@dataclass(frozen=True, slots=True)
class Job:
    """One run: a scenario's text and one seed. Plain data, so that pickling it to a worker is trivial."""

    name: str
    file: str
    sha256: str
    text: str
    seed: int
    time_limit: float | None
    algorithm: str | None = None
    directory: str = "."  # the scenario file's folder: a URDF it names is read relative to it
    planner: str = "rrt"  # the planner it runs (`algorithm`, or the file's planner.algorithm)
    limit_s: float | None = None  # the run's wall-clock limit [s] (`time_limit`, or the file's)

    @property
    def key(self) -> RunKey:
        """What identifies the run's record: file, file hash, planner, seed and time limit."""
        return self.file, self.sha256, self.planner, self.seed, self.limit_s


# (file, sha256, planner, seed, time limit [s]): a run whose record is a function of these alone.
RunKey = tuple[str, str, str, int, float | None]


@dataclass(frozen=True, slots=True)
class BatchRecord:
    """One run of a batch: which scenario file and seed (`run.seed`), the run's `RunRecord`, its
    wall-clock limit [s] (None: none) and the wall time of the whole run [s] (planning and
    re-verification)."""

    scenario: str
    file: str
    sha256: str
    run: RunRecord
    time_limit_s: float | None
    run_s: float

    @property
    def key(self) -> tuple[str, str]:
        """The (file, planner) entry the record belongs to."""
        return self.file, self.run.algorithm

    @property
    def run_key(self) -> RunKey:
        """The key of the job that made it (`Job.key`)."""
        return self.file, self.sha256, self.run.algorithm, self.run.seed, self.time_limit_s

    def to_json(self) -> dict[str, Any]:
        """The record as runs.jsonl holds it: scenario, file, sha256, the run's fields, time_limit_s,
        then run_s."""
        return {
            "scenario": self.scenario,
            "file": self.file,
            "sha256": self.sha256,
            **self.run.to_json(),
            "time_limit_s": self.time_limit_s,
            "run_s": self.run_s,
        }

    @classmethod
    def from_json(cls, data: Any) -> BatchRecord:
        """The record `to_json` wrote; a `ValueError` when `data` is not one."""
        try:
            limit = data["time_limit_s"]
            if not (limit is None or isinstance(limit, (int, float))) or isinstance(limit, bool):
                raise TypeError(f"time_limit_s: {limit!r}")
            fields = (data["scenario"], data["file"], data["sha256"], data["run_s"])
            if not all(isinstance(v, str) for v in fields[:3]) or not isinstance(fields[3], (int, float)):
                raise TypeError("scenario, file, sha256 or run_s")
            return cls(*fields[:3], RunRecord.from_json(data), limit, fields[3])
        except (KeyError, TypeError) as exc:
            raise ValueError(f"not a batch record ({type(exc).__name__}: {exc})") from None


def discover(paths: Sequence[Path]) -> list[Path]:
    """The scenario files named by `paths`: files as given, and each folder's *.yaml / *.yml (sorted, not
    recursive). A path that does not exist, or a folder without scenario files, is bad input."""
    found: list[Path] = []
    for path in paths:
        if path.is_dir():
            files = sorted(p for p in path.iterdir() if p.suffix in SCENARIO_SUFFIXES and p.is_file())
            if not files:
                raise BatchInputError(f"{path}: no scenario files (*.yaml, *.yml) in this folder")
            found.extend(files)
        elif path.is_file():
            found.append(path)
        else:
            raise BatchInputError(f"{path}: no such file or folder")
    unique: dict[Path, Path] = {}
    for path in found:
        unique.setdefault(path.resolve(), path)
    return list(unique.values())


def _skip_reason(loaded: LoadedScenario, algorithm: str) -> str | None:
    """Why `algorithm` cannot plan the scenario (`PlannerSpec.validate`), or None."""
    try:
        options = planner_options(loaded.scenario, algorithm)
        planner_spec(algorithm).validate(loaded.to_problem(), options)
    except (UnsupportedProblemError, SpacearmError) as exc:
        return f"skipped: {exc}"
    return None


def prepare(paths: Sequence[Path], n_seeds: int, algorithms: Sequence[str] = ()) -> list[Entry]:
    """Find and validate every scenario; a bad file becomes an `Entry` with its error (the rest still run).

    With `algorithms`, every valid scenario becomes one entry per planner, named ``name [planner]``; a
    planner that cannot plan the scenario (options the problem refuses, say) is skipped
    with the reason.
    """
    entries: list[Entry] = []
    for path in discover(paths):
        index = len(entries)
        try:
            loaded = load_scenario(path)
            raw = path.read_bytes()
            if hashlib.sha256(raw).hexdigest() != loaded.sha256:
                raise ScenarioError(path, "the file changed while it was being read")
            text = raw.decode("utf-8")
        except ScenarioError as exc:
            entries.append(Entry(index, path, path.stem, error=str(exc)))
            continue
        except (OSError, UnicodeDecodeError) as exc:
            entries.append(Entry(index, path, path.stem, error=f"{path}: cannot read file: {exc}"))
            continue
        s = loaded.scenario
        seeds = tuple(s.planner.seed + k for k in range(n_seeds))
        if not algorithms:
            entries.append(Entry(index, path, s.name, loaded, text, seeds=seeds))
            continue
        for k, algorithm in enumerate(algorithms):
            skipped = _skip_reason(loaded, algorithm)
            entries.append(
                Entry(
                    index + k,
                    path,
                    f"{s.name} [{algorithm}]",
                    loaded,
                    text,
                    skipped=skipped,
                    seeds=seeds,
                    algorithm=algorithm,
                )
            )
    return entries


def jobs_of(entries: Sequence[Entry], time_limit: float | None = None) -> list[Job]:
    """Every (scenario, seed) of the runnable entries, in batch order."""
    return [
        Job(
            e.name,
            e.file,
            e.loaded.sha256,
            e.text,
            seed,
            time_limit,
            e.algorithm,
            str(e.loaded.directory),
            e.planner,
            e.options(time_limit).time_limit,
        )
        for e in entries
        if e.runnable and e.loaded is not None and e.text is not None
        for seed in e.seeds
    ]


@dataclass(frozen=True, slots=True)
class Resumed:
    """What `--resume` found in an earlier runs.jsonl: the records this batch keeps, the jobs still to
    run, a torn last line (a batch killed mid-write), and the records dropped as not this batch's runs
    (another file's bytes, seed, planner or time limit) or unreadable."""

    done: list[BatchRecord]
    pending: list[Job]
    torn: bool
    dropped: int


# The longest runs.jsonl line `--resume` reads [bytes]: a record is about 1.5 kB; a longer line is not
# one of this batch's (it is dropped, read past in chunks, never held whole).
MAX_RECORD_BYTES = 64 * 1024


def _lines(fh: BinaryIO) -> Iterator[bytes | None]:
    """The lines of `fh` without their newline, each at most `MAX_RECORD_BYTES` (None for a longer one);
    the last item is the part after the final newline (b"" when the file ends with one)."""
    while True:
        line = fh.readline(MAX_RECORD_BYTES + 1)
        if not line.endswith(b"\n") and len(line) <= MAX_RECORD_BYTES:
            yield line  # the end of the file: b"" or a torn last line
            return
        if line.endswith(b"\n"):
            yield line[:-1]
            continue
        while line and not line.endswith(b"\n"):  # an overlong line: skipped to its end
            line = fh.readline(MAX_RECORD_BYTES)
        yield None
        if not line:  # the file ended inside it: that was a torn last line
            return


def resume(jobs: Sequence[Job], runs_path: Path) -> Resumed:
    """Keep each record of `runs_path` that one of `jobs` would write (the first, if twice), and leave
    the other jobs to run; a missing file keeps nothing. A line without its newline is a torn write. The
    file must be a regular file (a FIFO or a device is refused, not read); a line longer than a record
    can be, or nested deeper than JSON's parser goes, counts as unreadable."""
    import stat

    try:
        if not stat.S_ISREG(runs_path.stat().st_mode):
            raise OutputError(
                runs_path, "cannot resume from it: not a regular file (a FIFO, device or folder)"
            )
        fh = runs_path.open("rb")
    except FileNotFoundError:
        return Resumed([], list(jobs), False, 0)
    except OSError as exc:
        raise OutputError(runs_path, f"cannot read it to resume: {exc.strerror or exc}") from None
    wanted = {job.key: job for job in jobs}
    found: dict[RunKey, BatchRecord] = {}
    dropped = 0
    with fh:
        items = _lines(fh)
        line = next(items)
        for following in items:  # each line but the last item, which is the part after the last newline
            if line is None:
                dropped += 1
            elif line.strip():
                try:
                    record = BatchRecord.from_json(json.loads(line))
                except (ValueError, RecursionError):  # JSONDecodeError, UnicodeDecodeError: ValueErrors
                    dropped += 1
                else:
                    if record.run_key in wanted and record.run_key not in found:
                        found[record.run_key] = record
                    else:
                        dropped += 1
            line = following
    torn = line is None or bool(line.strip())
    pending = [job for job in jobs if job.key not in found]
    return Resumed(list(found.values()), pending, torn, dropped)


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


# ---------------------------------------------------------------------------------------------
# Judging: per-scenario statistics and the scenario's expectations.


def _stat(values: Sequence[float]) -> dict[str, float] | None:
    if not values:
        return None
    median, p95 = np.percentile(np.asarray(values, dtype=np.float64), [50, 95])
    return {"median": float(median), "p95": float(p95)}


def scenario_stats(runs: Sequence[RunRecord]) -> dict[str, Any]:
    """Success rate; median and p95 of planning time and iterations over all runs, and of path length
    over the successful ones; the least and the median clearance of the verified paths (None = no
    obstacles)."""
    ok = [r for r in runs if r.success]
    clearances = [r.min_clearance_m for r in ok if r.min_clearance_m is not None]
    return {
        "runs": len(runs),
        "successes": len(ok),
        "success_rate": len(ok) / len(runs) if runs else 0.0,
        "planning_s": _stat([r.planning_s for r in runs]),
        "planning_s_total": float(sum(r.planning_s for r in runs)),
        "iterations": _stat([r.iterations for r in runs]),
        "ee_path_length_m": _stat([r.ee_path_length_m for r in ok if r.ee_path_length_m is not None]),
        "min_clearance_m": (
            {"min": float(min(clearances)), "median": float(np.median(clearances))} if clearances else None
        ),
    }


def _g(x: float | None) -> str:
    return "(no runs)" if x is None else f"{x:.4g}"


def check_expectations(expect: Expect | None, stats: dict[str, Any]) -> list[dict[str, Any]]:
    """Each declared expectation with its required and measured value, whether it holds, and one line."""
    if expect is None:
        return []
    checks = []

    def check(key: str, required: float, measured: float | None, met: bool, text: str) -> None:
        checks.append(
            {"expectation": key, "required": required, "measured": measured, "met": met, "text": text}
        )

    n, k = stats["runs"], stats["successes"]
    if expect.success_rate is not None:
        rate = stats["success_rate"]
        text = f"success rate {k}/{n} = {rate:.3g}, required >= {expect.success_rate:g}"
        check("success_rate", expect.success_rate, rate, rate >= expect.success_rate, text)
    if expect.max_median_iterations is not None:
        it = stats["iterations"]["median"] if stats["iterations"] else None
        text = f"median iterations {_g(it)}, required <= {expect.max_median_iterations}"
        met = it is not None and it <= expect.max_median_iterations
        check("max_median_iterations", expect.max_median_iterations, it, met, text)
    if expect.min_clearance is not None:
        c = stats["min_clearance_m"]
        if k == 0:
            text = f"least clearance: no verified path to measure, required >= {expect.min_clearance:g} m"
            check("min_clearance", expect.min_clearance, None, False, text)
        elif c is None:  # no obstacles: the clearance is infinite
            check("min_clearance", expect.min_clearance, None, True, "least clearance: no obstacles")
        else:
            text = f"least clearance {c['min']:.4g} m, required >= {expect.min_clearance:g} m"
            check("min_clearance", expect.min_clearance, c["min"], c["min"] >= expect.min_clearance, text)
    if expect.max_median_planning_s is not None:
        t = stats["planning_s"]["median"] if stats["planning_s"] else None
        text = f"median planning time {_g(t)} s, required <= {expect.max_median_planning_s:g} s"
        met = t is not None and t <= expect.max_median_planning_s
        check("max_median_planning_s", expect.max_median_planning_s, t, met, text)
    return checks


PASSED, FAILED, ERROR, SKIPPED = "passed", "failed", "error", "skipped"


def summarise(entries: Sequence[Entry], records: Sequence[BatchRecord]) -> list[dict[str, Any]]:
    """One summary per scenario: status (passed / failed / error / skipped), reason, stats, checks."""
    by_key: dict[tuple[str, str], list[RunRecord]] = {}
    for r in records:
        by_key.setdefault(r.key, []).append(r.run)
    out = []
    for e in entries:
        row: dict[str, Any] = {
            "name": e.name,
            "file": e.file,
            "sha256": e.loaded.sha256 if e.loaded is not None else None,
            "seeds": list(e.seeds),
        }
        if e.error is not None:
            row.update(status=ERROR, reason=e.error, stats=None, expectations=[])
        elif e.skipped is not None:
            row.update(status=SKIPPED, reason=e.skipped, stats=None, expectations=[])
        else:
            assert e.loaded is not None
            stats = scenario_stats(by_key.get(e.key, []))
            checks = check_expectations(e.loaded.scenario.expect, stats)
            missed = [c["text"] for c in checks if not c["met"]]
            if missed:
                status, reason = FAILED, "missed: " + "; ".join(missed)
            elif checks:
                status, reason = PASSED, "met: " + "; ".join(c["text"] for c in checks)
            else:
                status, reason = PASSED, f"no expectations declared; {stats['runs']} runs completed"
            errors = [r for r in by_key.get(e.key, []) if r.error is not None]
            if errors:  # runs that raised: a bug, reported before any expectation
                status = ERROR
                reason = (
                    f"{len(errors)} of {stats['runs']} runs raised an error (a bug in spacearm; seed "
                    f"{errors[0].seed}: {errors[0].error})"
                )
            row.update(status=status, reason=reason, stats=stats, expectations=checks, run_errors=len(errors))
        out.append(row)
    return out


def exit_code(summaries: Sequence[dict[str, Any]], interrupted: bool) -> int:
    """130 interrupted, 3 a run raised (a bug), 2 a bad scenario file, 1 a missed expectation, else 0."""
    if interrupted:
        return 130
    if any(s.get("run_errors") for s in summaries):
        return 3
    statuses = {s["status"] for s in summaries}
    if ERROR in statuses:
        return 2
    return 1 if FAILED in statuses else 0
