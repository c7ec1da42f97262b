"""What a user sees when something goes wrong: one line and an exit code, never a traceback."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from spacearm_cli.cli import app
from spacearm_cli.core.planning.registry import PLANNERS

ROOT = Path(__file__).resolve().parent.parent
CASE2 = ROOT / "scenarios" / "xie2020_case2.yaml"


def _boom(*args: object, **kwargs: object) -> None:
    raise RuntimeError("boom: an invariant broke")


@pytest.mark.parametrize(
    ("target", "argv"),
    [
        ("spacearm_cli.runner.run_plan", ["plan", str(CASE2), "--no-plots", "--out", "{out}"]),
        ("spacearm_cli.report.tables.scenario_summary", ["validate", str(CASE2)]),
        ("spacearm_cli.bench.table3", ["bench-ik", str(CASE2), "--targets", "1", "--out", "{out}"]),
    ],
)
def test_a_bug_is_one_line_naming_a_log_of_its_traceback_and_exit_3(
    target: str, argv: list[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    module, name = target.rsplit(".", 1)
    monkeypatch.setattr(__import__(module, fromlist=[name]), name, _boom)
    monkeypatch.setenv("SPACEARM_LOG_DIR", str(tmp_path))
    result = CliRunner().invoke(app, [a.replace("{out}", str(tmp_path / "out")) for a in argv])
    assert result.exit_code == 3, result.output
    lines = [line for line in result.output.splitlines() if line.strip() and "compiled kernels" not in line]
    assert len(lines) == 1 and "internal error" in lines[0] and "boom" in lines[0], result.output
    assert "Traceback" not in result.output
    logs = list(tmp_path.glob("spacearm-crash-*.log"))
    assert len(logs) == 1 and str(logs[0]) in lines[0]
    text = logs[0].read_text()
    assert "Traceback" in text and "RuntimeError: boom" in text and "command:" in text


def _bad_files(folder: Path) -> dict[str, Path]:
    """Files no scenario loader may take unbounded time or memory on, each refused in one line."""
    files = {}
    levels = ["a: &a [" + ",".join(['"lol"'] * 9) + "]"]
    for k, name in enumerate("bcdefghi"):
        prev = levels[-1].split(":")[0] if k else "a"
        levels.append(f"{name}: &{name} [" + ",".join([f"*{prev}"] * 9) + "]")
    files["alias bomb"] = folder / "bomb.yaml"
    files["alias bomb"].write_text("\n".join(levels) + "\n")  # 9^9 strings when expanded, 342 bytes
    files["deep flow"] = folder / "deep.yaml"
    files["deep flow"].write_text("a: " + "[" * 5000 + "]" * 5000 + "\n")
    files["deep block"] = folder / "deepblock.yaml"
    files["deep block"].write_text(
        "".join(" " * (2 * k) + f"k{k}:\n" for k in range(300)) + " " * 600 + "x: 1\n"
    )
    files["recursive alias"] = folder / "recursive.yaml"
    files["recursive alias"].write_text("name: x\nloop: &a [1, *a]\n")
    files["too large"] = folder / "large.yaml"
    with files["too large"].open("wb") as fh:
        fh.truncate(9 * 1024 * 1024)  # sparse: no disk used
    fifo = folder / "fifo.yaml"
    os.mkfifo(fifo)
    files["FIFO"] = fifo
    return files


EXPECTED = {
    "alias bomb": "expands to more than",
    "deep flow": "nest deeper than",
    "deep block": "nest deeper than",
    "recursive alias": "refers to a value that contains it",
    "too large": "more than the 8388608",
    "FIFO": "not a regular file",
}


@pytest.mark.parametrize("command", ["validate", "plan", "batch"])
def test_hostile_files_are_refused_at_once_in_one_line(command: str, tmp_path: Path) -> None:
    files = _bad_files(tmp_path)
    for kind, path in files.items():
        out = tmp_path / f"out-{command}-{kind.replace(' ', '-')}"
        argv = [command, str(path)] + ([] if command == "validate" else ["--out", str(out)])
        if command == "batch":
            argv += ["--workers", "1", "--seeds", "1"]
        started = time.perf_counter()
        result = CliRunner().invoke(app, argv)
        seconds = time.perf_counter() - started
        lines = [
            line for line in result.output.splitlines() if line.strip() and "compiled kernels" not in line
        ]
        assert result.exit_code == 2, (kind, result.output)
        assert "Traceback" not in result.output, (kind, result.output)
        assert any(EXPECTED[kind] in line for line in lines), (kind, result.output)
        assert seconds < 10, (kind, seconds)
        if command == "plan":
            assert not out.exists(), kind


def test_dev_zero_is_refused_without_reading(tmp_path: Path) -> None:
    if not Path("/dev/zero").exists():
        pytest.skip("no /dev/zero")
    result = CliRunner().invoke(app, ["validate", "/dev/zero"])
    assert result.exit_code == 2 and "not a regular file" in result.output


def test_a_run_that_raises_is_recorded_and_the_batch_goes_on(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """One run raises (a bug): the others still run; runs.jsonl, summary.json, junit.xml and report.html are
    all written, the run is an error record naming the log of its traceback, and the exit code is 3."""
    import json
    import xml.etree.ElementTree as ET

    from spacearm_cli import batch

    real = batch.workers.run_record

    def flaky(problem: object, options: object, seed: int) -> object:
        if seed == 2:
            raise ZeroDivisionError("a bug on seed 2")
        return real(problem, options, seed)  # type: ignore[arg-type]

    monkeypatch.setattr(batch.workers, "run_record", flaky)
    monkeypatch.setenv("SPACEARM_LOG_DIR", str(tmp_path))
    out = tmp_path / "out"
    case1 = ROOT / "scenarios" / "xie2020_case1.yaml"
    result = CliRunner().invoke(
        app, ["batch", str(case1), "--seeds", "3", "--workers", "1", "--out", str(out)]
    )
    assert result.exit_code == 3, result.output
    assert "Traceback" not in result.output
    records = [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]
    assert [r["seed"] for r in records] == [1, 2, 3]
    bad = records[1]
    assert (
        bad["status"] == "error"
        and not bad["success"]
        and "ZeroDivisionError: a bug on seed 2" in bad["error"]
    )
    assert all(r["error"] is None and r["status"] == "exact_solution" for r in (records[0], records[2]))
    log = Path(bad["error"].split("traceback in ")[1].rstrip(")"))
    assert log.is_file() and "Traceback" in log.read_text() and "seed 2" in log.read_text()
    summary = json.loads((out / "summary.json").read_text())
    scenario = summary["scenarios"][0]
    assert summary["exit_code"] == 3 and scenario["status"] == "error" and scenario["run_errors"] == 1
    assert "1 of 3 runs raised an error" in scenario["reason"]
    error = next(ET.parse(out / "junit.xml").getroot().iter("error"))
    assert error.get("type") == "RunError"
    assert "a bug on seed 2" in (out / "report.html").read_text()


@pytest.mark.parametrize(
    "name", ["../../x", "/abs/path", "[red]bad[/]", "esc\x1b[31mred", "a b", ".hidden", ""]
)
def test_a_name_that_is_not_a_plain_file_name_is_refused(name: str, tmp_path: Path) -> None:
    """A scenario's name names its output folder: a path, markup or a control character would write
    outside out/ or garble the terminal and junit.xml."""
    import json

    text = CASE2.read_text().replace("name: xie2020-case2", f"name: {json.dumps(name)}", 1)
    assert text != CASE2.read_text()
    path = tmp_path / "named.yaml"
    path.write_text(text)
    for argv in (["validate", str(path)], ["plan", str(path)]):
        result = CliRunner().invoke(app, argv)
        assert result.exit_code == 2, result.output
        assert "name:" in result.output and "Traceback" not in result.output
        assert "\x1b" not in result.output  # the name is shown as a repr: a control character escaped


def test_a_typo_in_a_top_level_key_is_named(tmp_path: Path) -> None:
    path = tmp_path / "typo.yaml"
    path.write_text(CASE2.read_text().replace("name: xie2020-case2", "nmae: xie2020-case2", 1))
    result = CliRunner().invoke(app, ["validate", str(path)])
    assert result.exit_code == 2 and "nmae: unknown field (did you mean name? allowed here:" in result.output


@pytest.mark.parametrize(
    "argv",
    [
        ["plan", "--time-limit", "0"],
        ["plan", "--time-limit", "inf"],
        ["plan", "--time-limit", "nan"],
        ["batch", str(CASE2), "--time-limit", "-1"],
        ["compare", "--tolerance", "0"],
        ["bench-ik", "--tolerance", "0"],
        ["bench-ik", "--pose", "--angular-tolerance", "0"],
    ],
)
def test_flags_take_only_what_the_file_would(argv: list[str], tmp_path: Path) -> None:
    """A time limit or tolerance the scenario file refuses (zero, negative, inf, NaN) is refused as a flag
    too, before any work."""
    result = CliRunner().invoke(app, [*argv, "--out", str(tmp_path / "o")])
    assert result.exit_code == 2, result.output
    assert "must be a positive, finite number" in result.output
    assert not (tmp_path / "o").exists()


def test_a_huge_budget_under_a_time_limit_keeps_a_bounded_resident_set(tmp_path: Path) -> None:
    """10^9 iterations towards a target the RRT cannot meet (1 nm, no goal connection), stopped by a 3 s
    time limit: the tree's rows grow with the nodes added, so the process stays far below what the
    budget would take up front (10^9 rows, about 140 GB)."""

    text = CASE2.read_text().replace("tolerance: 0.02", "tolerance: 1.0e-9", 1)
    text = text.replace("goal_bias: 0.01", "goal_bias: 0.0\n  goal_connect: false", 1)
    text = text.replace("max_iterations: 20000", "max_iterations: 1000000000", 1)
    path = tmp_path / "unreachable.yaml"
    path.write_text(text)
    script = (
        "import resource, sys\n"
        "import spacearm_cli as sa\n"
        f"run = sa.plan({str(path)!r}, time_limit=3.0)\n"
        "rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024\n"
        "print(run.status.value, run.result.iterations, round(rss))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=300, cwd=ROOT
    )
    assert done.returncode == 0, done.stderr
    status, iterations, rss_mb = done.stdout.split()
    assert status == "time_limit" and int(iterations) > 1000
    assert int(rss_mb) < 1500, f"peak resident set {rss_mb} MB"


def test_two_batches_never_share_a_folder_and_old_reports_go_first(tmp_path: Path) -> None:
    from spacearm_cli import batch

    out = tmp_path / "out"
    out.mkdir()
    for name in ("summary.json", "junit.xml", "report.html"):
        (out / name).write_text("an earlier batch's\n")
    lock = batch.claim_folder(out)  # as a running batch holds it
    try:
        assert not any((out / n).exists() for n in ("summary.json", "junit.xml", "report.html"))
        result = CliRunner().invoke(
            app, ["batch", str(CASE2), "--seeds", "1", "--workers", "1", "--out", str(out)]
        )
        assert result.exit_code == 2 and "another spacearm batch is writing into this folder" in result.output
        assert not (out / "runs.jsonl").exists()
    finally:
        lock.close()
    result = CliRunner().invoke(
        app, ["batch", str(CASE2), "--seeds", "1", "--workers", "1", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output


def test_an_unwritable_ompl_log_is_refused_before_any_run(tmp_path: Path) -> None:
    (tmp_path / "afile").write_text("x")
    out = tmp_path / "out"
    argv = ["batch", str(CASE2), "--seeds", "2", "--workers", "1", "--out", str(out)]
    result = CliRunner().invoke(app, [*argv, "--ompl-log", str(tmp_path / "afile" / "bench.log")])
    assert result.exit_code == 2 and "is a file, not a folder" in result.output
    assert not (out / "runs.jsonl").exists()


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


def _batch_with_records(out: Path, seeds: int, records: int) -> subprocess.Popen[bytes]:
    """A batch of Case 2 over `seeds` seeds on 2 workers into `out`, in its own session, once its
    runs.jsonl holds `records` records."""
    argv = [
        sys.executable,
        "-m",
        "spacearm_cli",
        "batch",
        str(CASE2),
        "--seeds",
        str(seeds),
        "--workers",
        "2",
    ]
    proc = subprocess.Popen(
        [*argv, "--out", str(out)],
        cwd=ROOT,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    runs = out / "runs.jsonl"
    deadline = time.monotonic() + 240
    while not (runs.exists() and runs.read_bytes().count(b"\n") >= records):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "no run finished in time"
        time.sleep(0.05)
    return proc


@pytest.mark.parametrize("how", ["SIGTERM", "SIGKILL"])
def test_a_killed_batch_leaves_no_process_behind(how: str, tmp_path: Path) -> None:
    """SIGTERM stops the workers and keeps the finished records (exit 143), as Ctrl-C does; after SIGKILL
    the workers die with their parent. Either way nothing of the batch's process group is left."""
    import signal

    out = tmp_path / "out"
    proc = _batch_with_records(out, 400, 2)
    runs = out / "runs.jsonl"
    proc.send_signal(getattr(signal, how))
    code = proc.wait(timeout=60)
    if how == "SIGTERM":
        assert code == 143, proc.communicate()
        assert runs.read_text().count("\n") >= 2  # the finished records are kept
    deadline = time.monotonic() + 30
    while _group_alive(proc.pid) and time.monotonic() < deadline:
        time.sleep(0.2)
    alive = _group_alive(proc.pid)
    if alive:
        os.killpg(proc.pid, signal.SIGKILL)
    assert not alive, "worker processes outlived the batch"


def _records_without_timing(path: Path) -> list[dict[str, object]]:
    import json

    from spacearm_cli.batch import TIMING_FIELDS

    rows = [json.loads(line) for line in path.read_text().splitlines()]
    return [{k: v for k, v in row.items() if k not in TIMING_FIELDS} for row in rows]


def test_a_batch_killed_with_sigkill_resumes_to_an_uninterrupted_batchs_records(tmp_path: Path) -> None:
    """SIGKILL mid-batch leaves runs.jsonl readable (at most its last line torn); `--resume` runs only
    the missing runs, and the final records equal an uninterrupted batch's, timing aside."""
    import json
    import signal

    killed, whole = tmp_path / "killed", tmp_path / "whole"
    argv = ["batch", str(CASE2), "--seeds", "60", "--out"]
    proc = _batch_with_records(killed, 60, 3)
    runs = killed / "runs.jsonl"
    proc.send_signal(signal.SIGKILL)
    assert proc.wait(timeout=60) == -signal.SIGKILL
    lines = runs.read_bytes().split(b"\n")
    lines.pop()  # b"", or the torn part of a last line cut by the kill: every complete line is a record
    finished = [json.loads(line) for line in lines]
    assert 3 <= len(finished) < 60, "the kill came after the batch had ended: give it more seeds"
    with runs.open("ab") as fh:  # as if the kill had come mid-write
        fh.write(b'{"scenario": "xie2020-case2", "file": "sce')
    result = CliRunner().invoke(app, [*argv, str(killed), "--workers", "1", "--resume"])
    assert result.exit_code == 0, result.output
    assert f"resuming: {len(finished)} of 60 runs already in runs.jsonl (dropped a torn last line)" in (
        result.output
    )
    result = CliRunner().invoke(app, [*argv, str(whole), "--workers", "1"])
    assert result.exit_code == 0, result.output
    assert _records_without_timing(runs) == _records_without_timing(whole / "runs.jsonl")


def test_resume_keeps_only_the_records_this_batch_would_write(tmp_path: Path) -> None:
    """A record of another file's bytes, seed or time limit, a duplicate and a line that is not a record
    are dropped and their runs run again."""
    import dataclasses
    import json

    from spacearm_cli import batch

    entries = batch.prepare([CASE2], 3)
    jobs = batch.jobs_of(entries)
    records = [batch.run_job(job) for job in jobs]
    lines = [json.dumps(r.to_json()) for r in records]
    other_limit = dataclasses.replace(records[1], time_limit_s=5.0)
    other_file = dataclasses.replace(records[2], sha256="0" * 64)
    runs = tmp_path / "runs.jsonl"
    runs.write_text(
        "\n".join([lines[0], lines[0], json.dumps(other_limit.to_json()), json.dumps(other_file.to_json())])
        + '\n[1, 2]\n{"scenario": 3}\nnot json\n'
    )
    resumed = batch.resume(jobs, runs)
    assert [r.run_key for r in resumed.done] == [jobs[0].key]
    assert resumed.done[0].to_json() == records[0].to_json()
    assert [j.seed for j in resumed.pending] == [jobs[1].seed, jobs[2].seed]
    assert (resumed.torn, resumed.dropped) == (False, 6)
    assert batch.resume(jobs, tmp_path / "missing.jsonl").pending == jobs


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        ("- {a: 0.0,  alpha: -90, d: 0.70}", "- {a: 0.0,  alpha: -90, d: 9.0e+5}", "the arm's reach is"),
        (
            "- {a: 0.0,  alpha: -90, d: 0.70}",
            "- {a: 0.0,  alpha: -90, d: 1.0e+300}",
            "less than or equal to 1000000",
        ),
        ("seed: 1", "seed: 1\ntrajectory: {max_velocity: 1.0e-9}", "the trajectory would take"),
        ("seed: 1", "seed: 1\ntrajectory: {sample_dt: 1.0e-7}", "samples at trajectory.sample_dt"),
    ],
)
def test_absurd_sizes_are_one_line_not_a_crash_or_a_memory_error(
    old: str, new: str, expected: str, tmp_path: Path
) -> None:
    text = CASE2.read_text()
    assert old in text
    path = tmp_path / "absurd.yaml"
    path.write_text(text.replace(old, new, 1))
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["plan", str(path), "--out", str(out)])
    assert result.exit_code == 2, result.output
    assert expected in result.output and "Traceback" not in result.output
    assert not out.exists()


@pytest.mark.parametrize(
    "argv",
    [
        ["batch", str(CASE2), "--seeds", "100000000"],
        ["compare", "--seeds", "100000000"],
        ["bench-ik", "--targets", "1000000000"],
    ],
)
def test_counts_no_one_asks_for_by_mistake_are_refused_at_once(argv: list[str], tmp_path: Path) -> None:
    started = time.perf_counter()
    result = CliRunner().invoke(app, [*argv, "--out", str(tmp_path / "o")])
    assert result.exit_code == 2 and "less than or equal to" in result.output, result.output
    assert time.perf_counter() - started < 5 and not (tmp_path / "o").exists()


def test_markup_and_control_characters_in_file_names_are_shown_as_written(tmp_path: Path) -> None:
    """A file named [bold]bad.yaml is reported under that name (not styled as bad.yaml), an ESC in a file
    name is written \\x1b on the terminal, and junit.xml stays well-formed XML."""
    import shutil
    import xml.etree.ElementTree as ET

    markup = tmp_path / "[bold]bad.yaml"
    shutil.copy(CASE2, markup)
    result = CliRunner().invoke(app, ["validate", str(markup)], env={"COLUMNS": "400"})  # the title whole
    assert result.exit_code == 0 and "[bold]bad.yaml" in result.output
    escaped = tmp_path / "esc\x1b[31m.yaml"
    escaped.write_text(CASE2.read_text().replace("max_iterations: 20000", "max_iteration: 20000", 1))
    result = CliRunner().invoke(app, ["validate", str(escaped)])
    assert result.exit_code == 2 and "\x1b" not in result.output and "esc\\x1b[31m.yaml" in result.output
    folder = tmp_path / "suite"
    folder.mkdir()
    shutil.copy(escaped, folder / escaped.name)
    out = tmp_path / "out"
    result = CliRunner().invoke(
        app, ["batch", str(folder), "--seeds", "1", "--workers", "1", "--out", str(out)]
    )
    assert result.exit_code == 2 and "\x1b" not in result.output
    root = ET.parse(out / "junit.xml").getroot()  # well-formed
    assert "esc\\x1b[31m.yaml" in next(root.iter("system-out")).text


def test_a_dask_address_that_is_not_one_is_one_line(tmp_path: Path) -> None:
    argv = ["batch", str(CASE2), "--seeds", "1", "--executor", "dask", "--out", str(tmp_path / "o")]
    for address in ("not a url", "localhost:8786x", "tcp://host"):
        result = CliRunner().invoke(app, [*argv, "--address", address])
        assert result.exit_code == 2 and "is not a Dask scheduler address" in result.output, result.output
        assert "Traceback" not in result.output


def test_more_workers_than_cpus_start_as_many_as_there_are_cpus(tmp_path: Path) -> None:
    from spacearm_cli.batch.executors import default_workers

    argv = ["batch", str(CASE2), "--seeds", "2", "--workers", "64", "--out", str(tmp_path / "o")]
    result = CliRunner().invoke(app, argv)
    assert result.exit_code == 0, result.output
    cpus = default_workers()
    assert f"--workers 64 on {cpus} CPUs: starting {cpus} worker processes" in result.output


@pytest.mark.parametrize(
    "argv",
    [
        ["plan", "--bogus"],
        ["plan", "--out", ""],
        ["batch", str(CASE2), "--out="],
        ["batch"],
        ["nosuch"],
        ["scenarios", "copy"],
        ["compare", str(CASE2), "--algorithms", "foo"],
        ["plan", str(CASE2), "--time-limit", "0"],
        ["bench-ik", str(CASE2), "--targets", "x"],
    ],
)
def test_a_usage_error_is_one_line_naming_the_help(argv: list[str]) -> None:
    result = CliRunner().invoke(app, argv)
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert result.exit_code == 2 and len(lines) == 1, result.output
    assert lines[0].startswith("error: ") and lines[0].endswith("-h for help)"), lines


def test_no_arguments_still_prints_the_help() -> None:
    result = CliRunner().invoke(app, [])
    assert result.output.startswith("Usage: spacearm [OPTIONS] COMMAND [ARGS]...")


def _plan_outputs(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def _is_complete_set(outputs: dict[str, bytes], sets: dict[int, dict[str, bytes]]) -> bool:
    """Whether `outputs` are one plan's complete files: the names and the bytes of the reference plan of
    its seed, path.json's timing aside."""
    import json

    doc = json.loads(outputs["path.json"])
    reference = sets[doc["planner"]["seed"]]
    if outputs.keys() != reference.keys():
        return False
    expected = json.loads(reference["path.json"])
    doc["timing"] = expected["timing"] = None
    rest = [
        n for n in outputs if n not in ("path.json", "view.html", "motion.gif") and not n.endswith(".png")
    ]
    return doc == expected and all(outputs[n] == reference[n] for n in rest)


def test_a_plan_killed_at_any_moment_leaves_one_complete_set_of_outputs(tmp_path: Path) -> None:
    """SIGKILL at random moments of a plan over an earlier plan's folder: afterwards the folder holds
    either the earlier plan's complete outputs or the new plan's, never a mix, a partial or a temporary
    file; figures must decode. The next plan removes the staging folder a kill left."""
    import random
    import signal

    import matplotlib.image

    def plan(seed: int, out: Path, *extra: str) -> subprocess.Popen[bytes]:
        argv = [sys.executable, "-m", "spacearm_cli", "plan", str(CASE2), "--seed", str(seed), "--out"]
        return subprocess.Popen([*argv, str(out), *extra], cwd=ROOT, stdout=subprocess.DEVNULL)

    # Seed 1 with figures, seed 2 without: two sets of different files and bytes.
    sets = {}
    for seed, extra in ((1, ()), (2, ("--no-plots",))):
        assert plan(seed, tmp_path / f"ref{seed}", *extra).wait(timeout=300) in (0, 1)
        sets[seed] = _plan_outputs(tmp_path / f"ref{seed}")
    out = tmp_path / "out"
    assert plan(1, out).wait(timeout=300) in (0, 1)
    rng = random.Random(20261223)
    killed = 0
    for k in range(6):
        seed, extra, longest = (2, ("--no-plots",), 3.0) if k % 2 == 0 else (1, (), 7.0)
        proc = plan(seed, out, *extra)
        time.sleep(rng.uniform(0.3, longest))
        proc.send_signal(signal.SIGKILL)
        killed += proc.wait(timeout=60) == -signal.SIGKILL
        outputs = _plan_outputs(out)
        assert _is_complete_set(outputs, sets), sorted(outputs)
        for name in outputs:
            if name.endswith(".png"):
                matplotlib.image.imread(out / name)  # a truncated PNG does not decode
        assert (
            outputs["view.html" if "view.html" in outputs else "path.json"]
            .rstrip()
            .endswith(b"</html>" if "view.html" in outputs else b"}")
        )
    assert plan(2, out, "--no-plots").wait(timeout=300) in (0, 1)
    assert _is_complete_set(_plan_outputs(out), sets)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "ref1", "ref2"], "a staging folder is left"
    assert killed >= 3, f"only {killed} of 6 kills came before the plan ended"


def test_a_folder_with_other_files_keeps_them_and_gets_a_consistent_path_json(tmp_path: Path) -> None:
    """Where the output folder holds a user's files too, they stay; the earlier plan's figures go."""
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("mine\n")
    (out / "tree.png").write_text("an earlier plan's\n")
    (out / ".path.json.abc.tmp").write_text("a killed write's\n")
    result = CliRunner().invoke(app, ["plan", str(CASE2), "--no-plots", "--out", str(out)])
    assert result.exit_code == 0, result.output
    names = sorted(p.name for p in out.iterdir())
    assert names == [".path.json.abc.tmp", "notes.txt", "path.json", "trajectory.csv"]
    assert (out / "notes.txt").read_text() == "mine\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]


def test_an_output_folder_that_is_a_symlink_stays_one(tmp_path: Path) -> None:
    real = tmp_path / "real"
    real.mkdir()
    (tmp_path / "link").symlink_to(real)
    result = CliRunner().invoke(app, ["plan", str(CASE2), "--no-plots", "--out", str(tmp_path / "link")])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "link").is_symlink() and (real / "path.json").is_file()


@pytest.mark.parametrize(
    ("section", "count", "row", "expected"),
    [
        (
            "obstacles",
            10_001,
            "  - {center: [5, 5, 5], radius: 0.001}",
            "obstacles: expected at most 10000 items",
        ),
        ("joints", 201, "    - {a: 0.01, alpha: 0, d: 0}", "arm.joints: expected at most 200 items"),
    ],
)
def test_more_joints_or_obstacles_than_any_arm_or_scene_has_are_refused(
    section: str, count: int, row: str, expected: str, tmp_path: Path
) -> None:
    lines = CASE2.read_text().splitlines()
    at = next(k for k, line in enumerate(lines) if line.strip().startswith(f"{section}:"))
    end = next(k for k in range(at + 1, len(lines)) if not lines[k].startswith(row[: row.index("-") + 1]))
    lines[at + 1 : end] = [row] * count
    if section == "joints":  # the start configuration, one angle per joint
        lines = [
            f"  joints: [{', '.join(['0'] * count)}]" if line.startswith("  joints: [") else line
            for line in lines
        ]
    bad = tmp_path / "big.yaml"
    bad.write_text("\n".join(lines) + "\n")
    result = CliRunner().invoke(app, ["validate", str(bad)])
    assert result.exit_code == 2 and expected in result.output, result.output


@pytest.mark.parametrize("planner", list(PLANNERS))
def test_a_goal_the_start_already_meets_is_a_trivial_path(planner: str, tmp_path: Path) -> None:
    """The target at the start's end-effector: a success whose path is the start alone, verified, timed
    as no motion, and said so in the summary."""
    import json

    import spacearm_cli as sa

    problem = sa.load_scenario(CASE2).to_problem()
    at_start = ", ".join(f"{x:.12g}" for x in problem.chain.end_effector(problem.q_start))
    text = CASE2.read_text()
    scenario = tmp_path / "met.yaml"
    scenario.write_text(text.replace("position: [-0.26, 0.28, 0.72]", f"position: [{at_start}]"))
    assert scenario.read_text() != text
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["plan", str(scenario), "--algorithm", planner, "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "the start already meets the goal" in result.stdout
    doc = json.loads((out / "path.json").read_text())
    assert doc["success"] and doc["verification"]["passed"] and doc["stats"]["path_nodes"] == 1
    assert doc["trajectory"]["duration_s"] == 0.0 and doc["trajectory"]["samples"] == 1
    assert (out / "view.html").exists() and (out / "trajectory.png").exists()
    viewed = CliRunner().invoke(app, ["view", str(out / "path.json"), "--scenario", str(scenario)])
    assert viewed.exit_code == 0, viewed.output


def _path_json(tmp_path: Path) -> Path:
    out = tmp_path / "plan"
    made = CliRunner().invoke(app, ["plan", str(CASE2), "--no-plots", "--out", str(out)])
    assert made.exit_code == 0, made.output
    return out / "path.json"


@pytest.mark.parametrize(
    ("edit", "says"),
    [
        (lambda d: d["trajectory"].pop("requested_mode"), "trajectory.requested_mode is None"),
        (lambda d: d["trajectory"].__setitem__("requested_mode", None), "trajectory.requested_mode is None"),
        (lambda d: d["trajectory"].__setitem__("requested_mode", 3), "trajectory.requested_mode is 3"),
        (lambda d: d["trajectory"].__setitem__("requested_mode", "wobble"), "is 'wobble', not one of"),
        (lambda d: d["trajectory"].__setitem__("requested_mode", {}), "is {}, not one of"),
        (lambda d: d.__setitem__("trajectory", 2.5), "trajectory.requested_mode is None"),
        (
            lambda d: d["path"][1]["joints_deg"].__setitem__(0, float("nan")),
            "joint angles are not all finite",
        ),
        (lambda d: d["path"][0]["joint_positions"][1].__setitem__(0, float("inf")), "joint positions"),
        (lambda d: d["tree"]["end_effector"][1].__setitem__(2, float("-inf")), "tree's end-effector"),
        (lambda d: d.__setitem__("planner", "rrt"), "planner block is not a mapping"),
        (lambda d: d["planner"].pop("algorithm"), "planner.algorithm None"),
        (lambda d: d["planner"].__setitem__("goal_bias", "x"), "planner.goal_bias 'x'"),
    ],
)
def test_view_of_a_damaged_path_json_is_one_line_and_exit_2(edit, says: str, tmp_path: Path) -> None:
    import json

    source = _path_json(tmp_path)
    doc = json.loads(source.read_text())
    edit(doc)
    damaged = tmp_path / "damaged.json"
    damaged.write_text(json.dumps(doc, allow_nan=True))
    result = CliRunner().invoke(app, ["view", str(damaged), "--scenario", str(CASE2)])
    assert result.exit_code == 2, result.output
    errors = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(errors) == 1 and says in errors[0], result.stderr


def test_resume_reads_in_bounded_memory_and_refuses_what_is_not_a_file(tmp_path: Path) -> None:
    """A line far longer than a record (a gigabyte of zeros, never held whole), one nested past JSON's
    parser and a torn overlong tail are unreadable records; a FIFO or a device is refused unread."""
    import json
    import resource

    from spacearm_cli import batch
    from spacearm_cli.errors import OutputError

    entries = batch.prepare([CASE2], 2)
    jobs = batch.jobs_of(entries)
    good = json.dumps(batch.run_job(jobs[0]).to_json())
    runs = tmp_path / "runs.jsonl"
    with open(runs, "wb") as fh:
        fh.write(good.encode() + b"\n" + b"[" * 200_000 + b"\n")
        fh.seek(1024**3, 1)  # a gigabyte of zeros without a newline (sparse: no block on disk)
        fh.write(b"\n" + good.encode() + b"\n" + b"x" * (3 * batch.MAX_RECORD_BYTES))
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    resumed = batch.resume(jobs, runs)
    grown_mb = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    assert [r.run_key for r in resumed.done] == [jobs[0].key]
    assert (resumed.torn, resumed.dropped, len(resumed.pending)) == (True, 3, 1)
    assert grown_mb < 100, grown_mb
    fifo = tmp_path / "fifo.jsonl"
    os.mkfifo(fifo)
    for path in (fifo, Path("/dev/zero")):
        with pytest.raises(OutputError, match="not a regular file"):
            batch.resume(jobs, path)


@pytest.mark.parametrize(
    ("planner", "field", "value", "says"),
    [
        ({"algorithm": "rrt-connect"}, "joint_step", 1e-300, "greater than or equal to 0.001"),
        ({"algorithm": "rrt-star"}, "joint_step", 1e-300, "greater than or equal to 0.001"),
        ({}, "shortcut_rounds", 1_000_000_000, "less than or equal to 100000"),
        ({}, "ik_operations", 1_000_000_000, "less than or equal to 100"),
    ],
)
def test_budgets_that_would_exhaust_memory_or_time_are_refused(
    planner: dict[str, str], field: str, value: float, says: str, tmp_path: Path
) -> None:
    import yaml

    doc = yaml.safe_load(CASE2.read_text())
    doc["planner"] = {"seed": 1, **planner, field: value}
    scenario = tmp_path / "s.yaml"
    scenario.write_text(yaml.safe_dump(doc))
    result = CliRunner().invoke(app, ["validate", str(scenario)])
    assert result.exit_code == 2, result.output
    assert f"planner.{field}: " in result.stderr and says in result.stderr, result.stderr


def test_bench_ik_refuses_a_budget_it_cannot_allocate(tmp_path: Path) -> None:
    result = CliRunner().invoke(
        app, ["bench-ik", "--max-iterations", "1000000000000", "--out", str(tmp_path)]
    )
    assert result.exit_code == 2 and "less than or equal to 1000000" in result.stderr, result.output


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda d: d["arm"]["joints"][3].__setitem__("a", 1e300), "arm.joints[3].a"),
        (lambda d: d["obstacles"][0].__setitem__("center", [1e300, 0.0, 0.0]), "obstacles[0].center[0]"),
        (lambda d: d["goal"].__setitem__("position", [1e300, 0.0, 0.0]), "goal.position[0]"),
        (lambda d: d["goal"].__setitem__("tolerance", 1e300), "goal.tolerance"),
        (
            lambda d: d.setdefault("trajectory", {}).__setitem__("max_velocity", 1e300),
            "trajectory.max_velocity",
        ),
    ],
)
def test_huge_numbers_are_one_line_naming_the_field_and_no_warning(edit, field: str, tmp_path: Path) -> None:
    import yaml

    doc = yaml.safe_load(CASE2.read_text())
    edit(doc)
    scenario = tmp_path / "s.yaml"
    scenario.write_text(yaml.safe_dump(doc))
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "spacearm_cli",
            "plan",
            str(scenario),
            "--no-plots",
            "--out",
            str(tmp_path / "o"),
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    lines = [line for line in out.stderr.splitlines() if line.strip()]
    assert out.returncode == 2, out.stderr
    assert len(lines) == 1 and f"{field}: " in lines[0], lines  # no RuntimeWarning beside it
