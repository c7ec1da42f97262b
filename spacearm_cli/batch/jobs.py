"""A batch's scenarios and jobs, its records, and `--resume`'s reading of an earlier runs.jsonl."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

from spacearm_cli.core.errors import UnsupportedProblemError
from spacearm_cli.core.planning.options import PlannerOptions
from spacearm_cli.core.planning.registry import DEFAULT_PLANNER, planner_spec
from spacearm_cli.errors import BatchInputError, OutputError, ScenarioError, SpacearmError
from spacearm_cli.report.records import RunRecord
from spacearm_cli.scenario import LoadedScenario, load_scenario, planner_options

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
        return self.loaded.scenario.planner.algorithm if self.loaded is not None else DEFAULT_PLANNER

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
    planner: str = DEFAULT_PLANNER  # the planner it runs (`algorithm`, or the file's planner.algorithm)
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
