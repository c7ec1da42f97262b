"""`spacearm compare` on worker processes: the same records, in the same order, as in this process (the
timing fields aside), and `--workers 1` runs in this process without taking Ctrl-C away from it."""

from __future__ import annotations

import json
import signal
from pathlib import Path

from rich.progress import TextColumn, TimeRemainingColumn
from typer.testing import CliRunner

from spacearm_cli import batch
from spacearm_cli.cli import app
from spacearm_cli.report.tables import compare_progress

CASE2 = Path(__file__).resolve().parent.parent / "scenarios" / "xie2020_case2.yaml"


def _compare_json(out: Path, *args: str) -> dict:
    result = CliRunner().invoke(app, ["compare", str(CASE2), *args, "--out", str(out)])
    assert result.exit_code == 0, result.output
    return json.loads((out / "compare.json").read_text())


def test_two_workers_give_the_records_of_one_in_the_same_order(tmp_path: Path) -> None:
    args = ["--seeds", "3", "--goal-bias", "0,0.05", "--algorithms", "rrt,rrt-connect", "--shortcut"]
    inline = _compare_json(tmp_path / "one", *args, "--workers", "1")
    pooled = _compare_json(tmp_path / "two", *args, "--workers", "2")
    for doc in (inline, pooled):
        for item in doc["records"] + doc["summary"]:
            assert item.pop("planning_s") is not None or item.get("successes") == 0
            item.pop("compile_s", None)  # the kernels' load time: the first record of each process
    assert [(r["setting"], r["seed"]) for r in inline["records"]] == [
        (setting, seed)
        for setting in ("p_goal=0, shortcut", "p_goal=0.05, shortcut", "rrt-connect, shortcut")
        for seed in (0, 1, 2)
    ]
    assert inline == pooled


def test_one_worker_runs_here_and_leaves_ctrl_c_alone() -> None:
    before = signal.getsignal(signal.SIGINT)
    with batch.make_executor("process", 1) as executor:
        assert executor.description == "1 worker (this process)"
        assert signal.getsignal(signal.SIGINT) is before


def test_the_progress_bar_shows_the_runs_and_the_time_remaining() -> None:
    columns = compare_progress().columns
    assert any(isinstance(c, TimeRemainingColumn) for c in columns)
    assert any(isinstance(c, TextColumn) and "ETA" in c.text_format for c in columns)
