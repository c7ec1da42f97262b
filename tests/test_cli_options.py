"""One name per option across the commands: `--max-iterations`, `--tolerance`, `--reaction-null-space`,
and `--algorithm` (one planner) / `--algorithms` (several). The older spellings still work, and every
error message names the canonical flag."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from spacearm_cli.cli import app

ROOT = Path(__file__).resolve().parent.parent
CASE1 = ROOT / "scenarios" / "xie2020_case1.yaml"
CASE2 = ROOT / "scenarios" / "xie2020_case2.yaml"
runner = CliRunner()


@pytest.mark.parametrize(
    ("args", "canonical", "old"),
    [
        (["bench-ik", "--max-iters", "0"], "'--max-iterations'", "--max-iters"),
        (["bench-ik", "--max-iters=0"], "'--max-iterations'", "--max-iters"),
        (["bench-ik", "--tol", "-1"], "'--tolerance'", "--tol'"),
        (["compare", "--rns", "maybe"], "--reaction-null-space", "--rns"),
        (["compare", "--algorithm", "prm"], "--algorithms", "--algorithm:"),
        (["batch", str(CASE1), "--algorithm", "prm"], "--algorithms", "--algorithm:"),
        (["plan", "--algorithms", "prm"], "--algorithm", "--algorithms"),
        (["plan", "--algorithm", "rrt,rrt-star"], "--algorithm: plan runs one planner", "--algorithms:"),
    ],
)
def test_an_error_names_the_canonical_flag_whichever_spelling_was_used(
    tmp_path: Path, args: list[str], canonical: str, old: str
) -> None:
    result = runner.invoke(app, [*args, "--out", str(tmp_path / "x")])
    assert result.exit_code == 2, result.output
    assert canonical in result.stderr and old not in result.stderr, result.stderr
    assert not (tmp_path / "x").exists()


def test_compare_names_the_reaction_null_space_flag_a_setting_cannot_take(tmp_path: Path) -> None:
    result = runner.invoke(app, ["compare", str(CASE2), "--rns", "on", "--out", str(tmp_path / "x")])
    assert result.exit_code == 2
    assert "--reaction-null-space on: needs a free-floating setting" in result.stderr, result.stderr


def test_bench_ik_takes_both_spellings_of_its_tolerance_and_budget(tmp_path: Path) -> None:
    for name, args in (
        ("old", ["--tol", "0.001", "--max-iters", "50"]),
        ("new", ["--tolerance", "0.001", "--max-iterations", "50"]),
    ):
        out = tmp_path / name
        result = runner.invoke(app, ["bench-ik", str(CASE2), "--targets", "3", *args, "--out", str(out)])
        assert result.exit_code == 0, result.output
        settings = json.loads((out / "bench_ik.json").read_text())["settings"]
        assert settings["tolerance_m"] == 0.001 and settings["max_iterations"] == 50, settings


def test_plan_compare_and_batch_take_either_spelling_of_the_planner_option(tmp_path: Path) -> None:
    result = runner.invoke(
        app, ["plan", str(CASE2), "--algorithms", "rrt-connect", "--no-plots", "--out", str(tmp_path / "p")]
    )
    assert result.exit_code == 0, result.output
    assert json.loads((tmp_path / "p" / "path.json").read_text())["planner"]["algorithm"] == "rrt-connect"
    args = ["--seeds", "1", "--workers", "1", "--algorithm", "rrt-connect", "--rns", "off"]
    result = runner.invoke(app, ["compare", str(CASE2), *args, "--out", str(tmp_path / "c")])
    assert result.exit_code == 0, result.output
    records = json.loads((tmp_path / "c" / "compare.json").read_text())["records"]
    assert [r["algorithm"] for r in records] == ["rrt-connect"]
    args = ["--seeds", "1", "--workers", "1", "--algorithm", "rrt-connect"]
    result = runner.invoke(app, ["batch", str(CASE1), *args, "--out", str(tmp_path / "b")])
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert [s["name"] for s in summary["scenarios"]] == ["xie2020-case1 [rrt-connect]"]


def test_an_old_spelling_after_double_dash_is_an_argument_not_an_option(tmp_path: Path) -> None:
    result = runner.invoke(app, ["validate", "--", "--rns"])
    assert result.exit_code == 2 and "--rns: no such file" in result.stderr, result.output
