"""`spacearm batch`: the shipped suite passes, missed expectations fail, bad files are reported while the rest
run, records do not depend on the worker count or the executor, Ctrl-C keeps finished records, and the
JUnit report and OMPL benchmark logs follow their formats."""

from __future__ import annotations

import json
import math
import re
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pytest
from typer.testing import CliRunner

from spacearm_cli import batch as engine
from spacearm_cli.batch.ompl_log import OMPL_STATUS, RUN_PROPERTIES, ompl_log_paths
from spacearm_cli.cli import app
from spacearm_cli.core.kinematics import joint_positions, joint_positions_batch
from spacearm_cli.core.planning.registry import planner_spec
from spacearm_cli.runner import solve
from spacearm_cli.scenario import Expect, load_scenario, planner_options

# One pytest-xdist worker runs the whole file (`make test` uses --dist loadgroup), so that the shipped
# suite's batch, a module fixture, runs once rather than once per worker.
pytestmark = pytest.mark.xdist_group("batch")

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"
CASE1 = SCENARIOS / "xie2020_case1.yaml"
CASE2 = SCENARIOS / "xie2020_case2.yaml"
runner = CliRunner()


def _records(path: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in path.read_text().splitlines()]


# ---------------------------------------------------------------------------------------------
# The shipped suite, as `make batch` runs it (20 seeds), once for the tests that read its outputs; the
# report tests also read a two-seed batch of the paper's cases, so that the fast subset checks them too.


class BatchRun(NamedTuple):
    """A finished `spacearm batch` run: its CliRunner result, output folder, seeds per scenario and one
    (scenario name, seed) whose record the tests re-plan."""

    result: Any
    out: Path
    seeds: int
    probe: tuple[str, int]


def _run_batch(out: Path, seeds: int, workers: int, *paths: Path) -> Any:
    args = [*map(str, paths), "--seeds", str(seeds), "--workers", str(workers), "--out", str(out)]
    return runner.invoke(
        app, ["batch", *args, "--junit", str(out / "junit.xml"), "--ompl-log", str(out / "ompl.log")]
    )


@pytest.fixture(scope="module")
def suite(tmp_path_factory: pytest.TempPathFactory) -> BatchRun:
    out = tmp_path_factory.mktemp("suite")
    return BatchRun(_run_batch(out, 20, 2, SCENARIOS), out, 20, ("cluttered", 7))


@pytest.fixture(scope="module")
def paper_batch(tmp_path_factory: pytest.TempPathFactory) -> BatchRun:
    out = tmp_path_factory.mktemp("paper")
    return BatchRun(_run_batch(out, 2, 1, CASE1, CASE2), out, 2, ("xie2020-case2", 2))


@pytest.fixture(params=["paper_batch", pytest.param("suite", marks=pytest.mark.slow)])
def batch_run(request: pytest.FixtureRequest) -> BatchRun:
    """Each report test on the paper's two cases, and (slow) on the shipped suite."""
    return request.getfixturevalue(request.param)


@pytest.mark.slow
def test_the_shipped_suite_meets_its_expectations(suite: BatchRun) -> None:
    result, out = suite.result, suite.out
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    statuses = {s["name"]: s["status"] for s in summary["scenarios"]}
    assert set(statuses.values()) == {"passed"}, statuses
    for name in (
        "cluttered",
        "narrow-passage",
        "behind-obstacle",
        "ten-joint",
        "xie2020-case1",
        "xie2020-free-floating",
    ):
        assert name in statuses
    for s in summary["scenarios"]:
        assert s["expectations"], f"{s['name']} ships no expect: block"
    records = _records(out / "runs.jsonl")
    assert len(records) == 20 * len(summary["scenarios"])
    # Sorted by scenario (batch order), then seed; seeds are planner.seed + k.
    order = {s["file"]: i for i, s in enumerate(summary["scenarios"])}
    assert records == sorted(records, key=lambda r: (order[r["file"]], r["seed"]))
    assert [r["seed"] for r in records if r["scenario"] == "xie2020-case2"] == list(range(1, 21))
    assert "narrow-passage" in result.stdout
    floating = [r for r in records if r["scenario"] == "xie2020-free-floating"]
    assert all(
        r["base"] == "free-floating" and r["attitude_change_deg"] > 0 for r in floating if r["success"]
    )


# The attributes each element may have in the common JUnit schema (Jenkins' junit-10.xsd, which CI
# report viewers follow): the report must use no others.
JUNIT_10_ATTRIBUTES = {
    "testsuites": {"name", "time", "tests", "failures", "disabled", "errors"},
    "testsuite": {
        "name",
        "tests",
        "failures",
        "errors",
        "time",
        "disabled",
        "skipped",
        "timestamp",
        "hostname",
        "id",
        "package",
        "file",
        "log",
        "url",
        "version",
    },
    "testcase": {"name", "assertions", "time", "classname", "status"},
    "failure": {"message", "type"},
    "error": {"message", "type"},
    "skipped": {"message"},
    "system-out": set(),
    "system-err": set(),
    "properties": set(),
    "property": {"name", "value"},
}


def _check_junit_10_attributes(root: ET.Element) -> None:
    for node in root.iter():
        assert node.tag in JUNIT_10_ATTRIBUTES, node.tag
        extra = set(node.attrib) - JUNIT_10_ATTRIBUTES[node.tag]
        assert not extra, f"<{node.tag}> has attributes junit-10.xsd does not allow: {sorted(extra)}"


def test_junit_report_is_well_formed_and_counts_add_up(batch_run: BatchRun) -> None:
    assert batch_run.result.exit_code == 0, batch_run.result.output
    out = batch_run.out
    root = ET.parse(out / "junit.xml").getroot()
    assert root.tag == "testsuites"
    (testsuite,) = root.findall("testsuite")
    cases = testsuite.findall("testcase")
    summary = json.loads((out / "summary.json").read_text())
    assert [c.get("name") for c in cases] == [s["name"] for s in summary["scenarios"]]
    for node in (root, testsuite):
        assert int(node.get("tests", -1)) == len(cases)
        assert int(node.get("failures", -1)) == sum(c.find("failure") is not None for c in cases) == 0
        assert int(node.get("errors", -1)) == 0
    assert int(testsuite.get("skipped", -1)) == 0
    _check_junit_10_attributes(root)
    for case in cases:
        assert case.get("classname") == "spacearm.batch"
        assert float(case.get("time", "x")) >= 0.0
        assert "success" in (case.findtext("system-out") or "")


def test_records_match_plan_for_the_same_seed(batch_run: BatchRun) -> None:
    """A batch record is the run `spacearm plan FILE --seed S` makes (same iterations, same path)."""
    name, seed = batch_run.probe
    records = _records(batch_run.out / "runs.jsonl")
    record = next(r for r in records if r["scenario"] == name and r["seed"] == seed)
    loaded = load_scenario(Path(record["file"]))
    problem = loaded.to_problem()
    result = solve(problem, planner_options(loaded.scenario), seed)
    assert result.iterations == record["iterations"]
    assert len(result.path) == record["path_nodes"]


# ---------------------------------------------------------------------------------------------
# The OMPL benchmark log: a checker of the grammar in OMPL's doc/markdown/benchmark.md ("The benchmark
# logfile format"), written from that grammar, plus what ompl_benchmark_statistics.py relies on (one
# experiment per file; the experiment name is the line's last word; run lines end with "; ").

NUM = r"[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?"
INT = r"[-+]?\d+"
FLOAT_OR_INF = rf"({NUM}|inf)"  # C++ streams print an unlimited float as inf


class LogLines:
    def __init__(self, text: str) -> None:
        assert text.endswith("\n"), "every line ends with EOL"
        self.lines = text[:-1].split("\n")
        self.i = 0

    def peek(self) -> str:
        return self.lines[self.i]

    def take(self, pattern: str) -> re.Match[str]:
        assert self.i < len(self.lines), f"expected {pattern!r} after the last line"
        line = self.lines[self.i]
        m = re.fullmatch(pattern, line)
        assert m, f"line {self.i + 1}: {line!r} does not match {pattern!r}"
        self.i += 1
        return m

    def multi_line(self) -> list[str]:
        self.take(r"<<<\|")
        out = []
        while self.peek() != "|>>>":
            out.append(self.take(r".*").group(0))
        self.take(r"\|>>>")
        assert out, "a multi_line_string holds at least one string"
        return out


def check_ompl_log(text: str) -> dict[str, Any]:
    """Parse `text` against the log-file grammar; return what it holds. Fails on any deviation."""
    log = LogLines(text)
    if re.fullmatch(r"\S+ version \S+", log.peek()):
        log.take(r"\S+ version \S+")
    name = log.take(r"Experiment (\S+)").group(1)
    if re.fullmatch(rf"{INT} experiment properties", log.peek()):
        for _ in range(int(log.take(rf"({INT}) experiment properties").group(1))):
            log.take(rf"\S+ (BOOLEAN|INTEGER|REAL) = {NUM}")
    log.take(r"Running on \S+")
    log.take(r"Starting at .+")
    log.multi_line()  # setup
    if log.peek() == "<<<|":
        log.multi_line()  # cpuinfo
    seed = int(log.take(rf"({INT}) is the random seed").group(1))
    log.take(rf"{FLOAT_OR_INF} seconds per run")
    log.take(rf"{FLOAT_OR_INF} MB per run")
    runs_per_planner = None
    if re.fullmatch(rf"{INT} runs per planner", log.peek()):
        runs_per_planner = int(log.take(rf"({INT}) runs per planner").group(1))
    log.take(rf"{NUM} seconds spent to collect the data")
    enums: dict[str, list[str]] = {}
    if re.fullmatch(rf"{NUM} enum types?", log.peek()):
        for _ in range(int(log.take(rf"({INT}) enum types?").group(1))):
            enum_name, *values = log.take(r"[^|\s]+(\|[^|]+)+").group(0).split("|")
            enums[enum_name] = values
    n_planners = int(log.take(rf"({INT}) planners").group(1))
    planners = []
    for _ in range(n_planners):
        planner = log.take(r"\S+").group(0)
        common = {}
        for _ in range(int(log.take(rf"({INT}) common properties").group(1))):
            key, value = log.take(r"(.+?) = (.*)").groups()
            common[key] = value
        props = []
        for _ in range(int(log.take(rf"({INT}) properties for each run").group(1))):
            prop_name, prop_type = log.take(r"(.+) (BOOLEAN|INTEGER|REAL|ENUM)").groups()
            assert prop_type != "ENUM" or prop_name in enums, f"ENUM {prop_name!r} without its enum type"
            props.append((prop_name, prop_type))
        runs = []
        for _ in range(int(log.take(rf"({INT}) runs").group(1))):
            line = log.take(r"(([^;]*); )*").group(0)
            values = line.split("; ")[:-1]
            assert len(values) == len(props), f"{len(values)} values for {len(props)} properties"
            run = {}
            for (prop_name, prop_type), v in zip(props, values, strict=True):
                if v in ("", "nan", "inf"):
                    run[prop_name] = None if v == "" else float(v)
                    continue
                assert re.fullmatch(NUM, v), f"{prop_name}: {v!r} is not a number"
                if prop_type == "BOOLEAN":
                    assert v in ("0", "1"), f"{prop_name}: {v!r} is not a boolean"
                elif prop_type in ("INTEGER", "ENUM"):
                    assert re.fullmatch(INT, v), f"{prop_name}: {v!r} is not an integer"
                    assert prop_type != "ENUM" or 0 <= int(v) < len(enums[prop_name])
                run[prop_name] = float(v)
            runs.append(run)
        log.take(r"\.")
        planners.append({"name": planner, "common": common, "properties": props, "runs": runs})
    assert log.i == len(log.lines), "one experiment per file, nothing after it"
    return {
        "experiment": name,
        "seed": seed,
        "runs_per_planner": runs_per_planner,
        "enums": enums,
        "planners": planners,
    }


def test_ompl_logs_follow_the_benchmark_log_grammar(batch_run: BatchRun) -> None:
    out = batch_run.out
    summary = json.loads((out / "summary.json").read_text())
    ran = [s for s in summary["scenarios"] if s["status"] != "skipped"]
    logs = sorted(out.glob("ompl.*.log"))
    assert len(logs) == len(ran)
    records = _records(out / "runs.jsonl")
    for s in ran:
        parsed = check_ompl_log((out / f"ompl.{s['name']}.log").read_text())
        assert parsed["experiment"] == s["name"] and parsed["seed"] == s["seeds"][0]
        assert parsed["runs_per_planner"] == batch_run.seeds
        assert parsed["enums"]["status"] == list(OMPL_STATUS)
        (planner,) = parsed["planners"]
        mine = [r for r in records if r["file"] == s["file"]]
        assert planner["name"] == planner_spec(mine[0]["algorithm"]).ompl_name
        assert [f"{n} {t}" for n, t in planner["properties"]] == list(RUN_PROPERTIES)
        assert [run["seed"] for run in planner["runs"]] == [r["seed"] for r in mine]
        for run, r in zip(planner["runs"], mine, strict=True):
            assert run["solved"] == (r["status"] == "exact_solution")
            ompl = {"exact_solution": "Exact solution", "invalid_goal": "Invalid goal"}.get(
                r["status"], "Timeout"
            )
            assert run["status"] == OMPL_STATUS.index(ompl)
            assert run["iterations"] == r["iterations"] and run["graph states"] == r["tree_nodes"]
            if r["success"]:
                assert math.isclose(run["solution length"], r["ee_path_length_m"])
                assert run["solution clearance"] == pytest.approx(r["min_clearance_m"])
                assert run["solution segments"] == r["path_nodes"] - 1
            else:
                assert run["solution length"] is None


def test_ompl_log_checker_rejects_broken_logs(paper_batch: BatchRun) -> None:
    good = (paper_batch.out / "ompl.xie2020-case2.log").read_text()
    broken = [
        good.replace("Experiment xie2020-case2", "Experiment xie 2020"),  # a name with a space
        good.replace(" is the random seed", " random seed"),
        good.replace("; \n", "\n", 1),  # a run line without its last "; "
        good.replace("status ENUM", "status STRING"),
        good + "Experiment another\n",
    ]
    for text in broken:
        with pytest.raises(AssertionError):
            check_ompl_log(text)


def test_ompl_log_names_one_file_or_one_per_scenario(tmp_path: Path) -> None:
    assert ompl_log_paths(tmp_path / "b.log", ["x"]) == [tmp_path / "b.log"]
    assert ompl_log_paths(tmp_path / "b.log", ["a b", "c"]) == [tmp_path / "b.a_b.log", tmp_path / "b.c.log"]


# ---------------------------------------------------------------------------------------------
# Expectations, bad input, exit codes.


def _scenario(tmp_path: Path, name: str, base: Path, *edits: tuple[str, str]) -> Path:
    text = base.read_text()
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new, 1)
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    return path


def test_an_unreachable_expectation_exits_1_and_the_junit_report_names_it(tmp_path: Path) -> None:
    folder = tmp_path / "scenarios"
    folder.mkdir()
    shutil.copy(CASE2, folder / "a_case2.yaml")
    _scenario(
        folder,
        "b_unreachable",
        CASE2,
        ("name: xie2020-case2", "name: unreachable"),
        ("max_iterations: 20000", "max_iterations: 1"),
    )
    out = tmp_path / "out"
    result = runner.invoke(app, ["batch", str(folder), "--seeds", "3", "--workers", "1", "--out", str(out)])
    assert result.exit_code == 1, result.output
    assert "unreachable" in result.stdout and "success rate 0/3 = 0, required >= 0.9" in result.stdout
    cases = {c.get("name"): c for c in ET.parse(out / "junit.xml").getroot().iter("testcase")}
    assert cases["xie2020-case2"].find("failure") is None
    failure = cases["unreachable"].find("failure")
    assert failure is not None
    assert "success rate 0/3 = 0, required >= 0.9" in failure.get("message", "")
    assert "median iterations 1, required <= 1500" not in failure.get("message", "")  # that one is met
    assert "least clearance: no verified path" in failure.get("message", "")
    assert json.loads((out / "summary.json").read_text())["exit_code"] == 1
    # report.html: both scenarios in the table, the failed one linked to its failed runs, each with the
    # command that reproduces it; plotly.js in the page once, three figures drawn with it.
    report = (out / "report.html").read_text()
    assert "xie2020-case2" in report and ">failed<" in report and ">passed<" in report
    assert '<a href="#unreachable">3 failed runs</a>' in report and '<h3 id="unreachable">' in report
    for seed in (1, 2, 3):
        assert f"spacearm plan {(folder / 'b_unreachable.yaml').as_posix()} --seed {seed}</code>" in report
    assert report.count("Plotly.newPlot(") == 3 and report.count("plotly.js v") <= 2
    assert "<script src=" not in report


def test_a_bad_file_is_reported_the_others_run_and_the_exit_code_is_2(tmp_path: Path) -> None:
    shutil.copy(CASE1, tmp_path / "good.yaml")
    _scenario(tmp_path, "bad", CASE2, ("step: 0.2 ", 'step: "fast" '))
    out = tmp_path / "out"
    result = runner.invoke(app, ["batch", str(tmp_path), "--seeds", "2", "--workers", "1", "--out", str(out)])
    assert result.exit_code == 2, result.output
    assert re.search(r"error: \S*bad\.yaml:\d+: planner\.step: Input should be a valid number", result.stderr)
    assert {r["scenario"] for r in _records(out / "runs.jsonl")} == {"xie2020-case1"}
    cases = {c.get("name"): c for c in ET.parse(out / "junit.xml").getroot().iter("testcase")}
    error = cases["bad"].find("error")
    assert error is not None and "planner.step" in error.get("message", "")
    assert "sha256: None" not in (cases["bad"].findtext("system-out") or "")
    _check_junit_10_attributes(ET.parse(out / "junit.xml").getroot())
    assert cases["xie2020-case1"].find("failure") is None and cases["xie2020-case1"].find("error") is None


def test_without_workers_the_default_pool_runs_every_job(tmp_path: Path) -> None:
    out = tmp_path / "out"
    result = runner.invoke(app, ["batch", str(CASE1), "--seeds", "2", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert len(_records(out / "runs.jsonl")) == 2


def test_missing_paths_and_empty_folders_are_bad_input(tmp_path: Path) -> None:
    result = runner.invoke(app, ["batch", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "o")])
    assert result.exit_code == 2 and "nope.yaml: no such file or folder" in result.stderr
    result = runner.invoke(app, ["batch", str(tmp_path), "--out", str(tmp_path / "o")])
    assert result.exit_code == 2 and "no scenario files (*.yaml, *.yml) in this folder" in result.stderr
    assert not (tmp_path / "o").exists()


def test_an_unknown_expectation_key_is_bad_input(tmp_path: Path) -> None:
    path = _scenario(tmp_path, "s", CASE2, ("  success_rate: 0.9", "  success_ratio: 0.9"))
    result = runner.invoke(app, ["validate", str(path)])
    assert result.exit_code == 2
    assert re.search(
        r"s\.yaml:\d+: expect\.success_ratio: unknown field \(did you mean success_rate\? allowed here: "
        r"success_rate",
        result.stderr,
    )
    path = _scenario(tmp_path, "t", CASE2, ("  success_rate: 0.9", "  success_rate: 1.5"))
    assert runner.invoke(app, ["validate", str(path)]).exit_code == 2


def test_expectations_measured_against_required() -> None:
    stats = {
        "runs": 4,
        "successes": 3,
        "success_rate": 0.75,
        "iterations": {"median": 900.0, "p95": 1.0},
        "planning_s": {"median": 0.5, "p95": 1.0},
        "min_clearance_m": {"min": 0.004, "median": 0.01},
    }
    checks = engine.check_expectations(
        Expect(success_rate=0.8, max_median_iterations=1000, min_clearance=0.005, max_median_planning_s=1.0),
        stats,
    )
    assert [(c["expectation"], c["met"]) for c in checks] == [
        ("success_rate", False),
        ("max_median_iterations", True),
        ("min_clearance", False),
        ("max_median_planning_s", True),
    ]
    no_obstacles = engine.check_expectations(Expect(min_clearance=1.0), {**stats, "min_clearance_m": None})
    assert no_obstacles[0]["met"] and "no obstacles" in no_obstacles[0]["text"]
    assert engine.check_expectations(None, stats) == []


def test_exit_codes() -> None:
    def rows(*statuses: str) -> list[dict[str, str]]:
        return [{"status": s} for s in statuses]

    assert engine.exit_code(rows("passed", "skipped"), interrupted=False) == 0
    assert engine.exit_code(rows("passed", "failed"), interrupted=False) == 1
    assert engine.exit_code(rows("failed", "error"), interrupted=False) == 2
    assert engine.exit_code(rows("failed", "error"), interrupted=True) == 130


def test_discovery_sorts_folders_and_keeps_each_file_once(tmp_path: Path) -> None:
    for name in ("b.yaml", "a.yml", "notes.txt"):
        (tmp_path / name).write_text("x")
    assert engine.discover([tmp_path, tmp_path / "b.yaml"]) == [tmp_path / "a.yml", tmp_path / "b.yaml"]


# ---------------------------------------------------------------------------------------------
# Determinism across executors, and Ctrl-C.


@pytest.mark.slow
def test_records_are_equal_for_one_worker_two_workers_and_dask(tmp_path: Path) -> None:
    entries = engine.prepare([CASE1, CASE2], 4)
    jobs = engine.jobs_of(entries)
    runs = {}
    for label, executor in (
        ("inline", engine.make_executor("process", 1)),
        ("pool", engine.make_executor("process", 2)),
        ("dask", engine.make_executor("dask", 2)),  # a LocalCluster of 2 processes on 127.0.0.1
    ):
        outcome = engine.execute(entries, jobs, executor, tmp_path / label)
        assert not outcome.interrupted and len(outcome.records) == 8
        assert _records(tmp_path / label / "runs.jsonl") == [r.to_json() for r in outcome.records]
        runs[label] = [engine.strip_timing(r) for r in outcome.records]
    assert isinstance(engine.make_executor("process", 2), engine.ProcessExecutor)
    assert runs["inline"] == runs["pool"] == runs["dask"]
    assert all("planning_s" not in r and "run_s" not in r for r in runs["inline"])


def test_an_interrupt_keeps_the_finished_records_on_disk(tmp_path: Path) -> None:
    entries = engine.prepare([CASE2], 6)
    seen: list[int] = []

    def interrupt_after_three(record: engine.BatchRecord) -> None:
        seen.append(record.run.seed)
        if len(seen) == 3:
            raise KeyboardInterrupt

    outcome = engine.execute(
        entries, engine.jobs_of(entries), engine.InlineExecutor(), tmp_path, interrupt_after_three
    )
    assert outcome.interrupted and outcome.total == 6
    assert [r["seed"] for r in _records(tmp_path / "runs.jsonl")] == [1, 2, 3]


def test_ctrl_c_says_how_many_ran_and_exits_130(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    calls = []
    run_job = engine.run_job

    def run_then_interrupt(job: engine.Job) -> engine.BatchRecord:
        calls.append(job.seed)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return run_job(job)

    monkeypatch.setattr(engine.workers, "run_job", run_then_interrupt)
    out = tmp_path / "out"
    result = runner.invoke(app, ["batch", str(CASE2), "--seeds", "5", "--workers", "1", "--out", str(out)])
    assert result.exit_code == 130, result.output
    assert f"interrupted: 2 of 5 runs finished, records in {out / 'runs.jsonl'}" in result.stderr
    assert len(_records(out / "runs.jsonl")) == 2
    assert not (out / "junit.xml").exists()


def test_the_dask_executor_without_dask_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    import builtins

    real_import = builtins.__import__

    def no_distributed(name: str, *args: Any, **kwargs: Any) -> Any:
        if name == "distributed":
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_distributed)
    with (
        pytest.raises(engine.BatchInputError, match=r"pip install 'spacearm\[dask\]'"),
        engine.DaskExecutor(1),
    ):
        pass


# ---------------------------------------------------------------------------------------------
# The shipped scenes are what their names say.


def test_the_cluttered_scene_and_the_ten_joint_arm() -> None:
    assert len(load_scenario(SCENARIOS / "cluttered.yaml").to_problem().obstacles) >= 15
    assert load_scenario(SCENARIOS / "ten_joint.yaml").to_problem().chain.n_joints == 10


def _segment_sphere_distance(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    t = np.clip(np.dot(c - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    return float(np.linalg.norm(a + t * (b - a) - c))


def test_the_target_is_behind_an_obstacle_as_seen_from_the_start() -> None:
    problem = load_scenario(SCENARIOS / "behind_obstacle.yaml").to_problem()
    start = joint_positions(problem.chain.arrays, problem.q_start)[-1]
    hidden = [
        _segment_sphere_distance(start, problem.target, o[:3]) < o[3] for o in problem.obstacles.spheres
    ]
    assert any(hidden)


def test_the_narrow_passage_is_a_window_the_path_goes_through() -> None:
    loaded = load_scenario(SCENARIOS / "narrow_passage.yaml")
    problem = loaded.to_problem()
    centres, r = problem.obstacles.spheres[:, :3], float(problem.obstacles.spheres[0, 3])
    # The wall: every sphere in one plane; the window is the grid cell without a sphere.
    normal = np.linalg.svd(centres - centres.mean(axis=0))[2][-1]
    assert np.allclose((centres - centres.mean(axis=0)) @ normal, 0.0, atol=1e-3)
    window = centres.mean(axis=0)
    gaps = np.linalg.norm(centres - window, axis=1) - r
    assert 0.1 < 2 * gaps.min() < 0.1 * problem.chain.reach  # 0.22 m wide, the arm reaches 2.8 m
    start = joint_positions(problem.chain.arrays, problem.q_start)[-1]
    assert min(_segment_sphere_distance(start, problem.target, c) for c in centres) < r  # no straight way
    options = planner_options(loaded.scenario)
    for seed in (1, 2, 3):
        result = solve(problem, options, seed)
        assert result.status.success
        ee = joint_positions_batch(problem.chain.arrays, result.tree_q[result.path])[:, -1]
        side = (ee - window) @ normal
        k = int(np.flatnonzero(np.diff(np.sign(side)))[-1])  # the last crossing of the wall's plane
        crossing = ee[k] + side[k] / (side[k] - side[k + 1]) * (ee[k + 1] - ee[k])
        nearest = np.linalg.norm(centres - crossing, axis=1).min()
        assert np.linalg.norm(crossing - window) < nearest, "went round the wall, not through the window"


@pytest.mark.slow
def test_batch_runs_every_planner_and_puts_them_side_by_side_in_the_ompl_log(tmp_path: Path) -> None:
    out = tmp_path / "alg"
    floating = SCENARIOS / "xie2020_free_floating.yaml"
    runs = ["--seeds", "3", "--workers", "1", "--algorithms", "rrt,rrt-connect,rrt-star"]
    outputs = ["--out", str(out), "--ompl-log", str(out / "ompl.log")]
    result = runner.invoke(app, ["batch", str(CASE2), str(floating), *runs, *outputs])
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    statuses = {s["name"]: s["status"] for s in summary["scenarios"]}
    assert statuses == {
        "xie2020-case2 [rrt]": "passed",
        "xie2020-case2 [rrt-connect]": "passed",
        "xie2020-case2 [rrt-star]": "passed",
        "xie2020-free-floating [rrt]": "passed",
        "xie2020-free-floating [rrt-connect]": "passed",
        "xie2020-free-floating [rrt-star]": "passed",
    }
    records = _records(out / "runs.jsonl")
    assert sorted({r["algorithm"] for r in records if r["file"] == CASE2.as_posix()}) == [
        "rrt",
        "rrt-connect",
        "rrt-star",
    ]
    parsed = check_ompl_log((out / "ompl.xie2020-case2.log").read_text())
    names = [p["name"] for p in parsed["planners"]]
    assert names == ["geometric_spacearm_RRT", "geometric_spacearm_RRTConnect", "geometric_spacearm_RRTstar"]
    assert all(len(p["runs"]) == 3 for p in parsed["planners"])
    floating_log = check_ompl_log((out / "ompl.xie2020-free-floating.log").read_text())["planners"]
    assert [p["name"] for p in floating_log] == names


def test_a_file_name_with_line_breaks_cannot_forge_ompl_log_lines(tmp_path: Path) -> None:
    """A scenario file named with "\\n|>>>\\n" (and its description) stays on one line of the log: the
    setup block ends where OMPL's parser expects, and the seed it reads is the batch's."""
    folder = tmp_path / "suite"
    folder.mkdir()
    text = (ROOT / "scenarios" / "xie2020_case2.yaml").read_text()
    (folder / "a\n|>>>\n7 is the random seed\n.yaml").write_text(text)
    out = tmp_path / "out"
    result = CliRunner().invoke(
        app,
        [
            "batch",
            str(folder),
            "--seeds",
            "1",
            "--workers",
            "1",
            "--out",
            str(out),
            "--ompl-log",
            str(out / "o.log"),
        ],
    )
    assert result.exit_code == 0, result.output
    log = (out / "o.log").read_text()
    assert "\n|>>>\n7 is the random seed" not in log
    parsed = check_ompl_log(log)
    assert parsed["seed"] == 1 and parsed["runs_per_planner"] == 1
