"""What the commands print: `validate` over several files (each bad one an error line, exit 2 if any),
and tables that wrap on a narrow terminal instead of cutting their cells."""

from __future__ import annotations

import io
import json
from pathlib import Path

from rich.console import Console
from typer.testing import CliRunner

from spacearm_cli.cli import app
from spacearm_cli.report.tables import compare_table

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


def test_every_shipped_scenario_validates_in_one_call() -> None:
    files = sorted(SCENARIOS.glob("*.yaml"))
    result = CliRunner().invoke(app, ["validate", *map(str, files)])
    assert result.exit_code == 0, result.output
    for path in files:
        assert path.name in result.stdout


def test_a_bad_file_among_good_ones_is_one_line_and_exit_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text((SCENARIOS / "xie2020_case2.yaml").read_text().replace("step: 0.2 ", 'step: "x" '))
    good = SCENARIOS / "xie2020_case1.yaml"
    result = CliRunner().invoke(app, ["validate", str(bad), str(good)])
    assert result.exit_code == 2
    errors = [line for line in result.stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and "bad.yaml:" in errors[0] and "planner.step" in errors[0]
    assert "xie2020_case1.yaml" in result.stdout


def test_the_compare_table_is_whole_on_an_80_column_terminal(tmp_path: Path) -> None:
    args = [
        "compare",
        str(SCENARIOS / "xie2020_case2.yaml"),
        "--seeds",
        "2",
        "--workers",
        "1",
        "--out",
        str(tmp_path),
    ]
    result = CliRunner().invoke(app, args, env={"COLUMNS": "80"})
    assert result.exit_code == 0, result.output
    assert "…" not in result.stdout
    assert "p_goal=" in result.stdout and max(len(line) for line in result.stdout.splitlines()) <= 80


def _compare(tmp_path: Path, name: str, *args: str, columns: int = 100) -> tuple[str, dict]:
    out = tmp_path / name
    scenario = str(SCENARIOS / "xie2020_case2.yaml")
    result = CliRunner().invoke(
        app, ["compare", scenario, *args, "--out", str(out)], env={"COLUMNS": str(columns)}
    )
    assert result.exit_code == 0, result.output
    return result.stdout, json.loads((out / "compare.json").read_text())


def _rendered(summary: list[dict], width: int) -> str:
    console = Console(width=width, record=True, file=io.StringIO())
    console.print(compare_table(summary, "title"))
    return console.export_text()


def test_the_compare_table_names_every_setting_in_full_at_100_columns(tmp_path: Path) -> None:
    """Three planners with shortcutting (nine measures): every setting's words and every median whole
    at 100 and 120 columns, nothing cut (no "…", no line too long) at 80."""
    args = ["--seeds", "2", "--workers", "1", "--algorithms", "rrt,rrt-connect,rrt-star", "--shortcut"]
    stdout, doc = _compare(tmp_path, "c", *args)
    settings = [row["setting"] for row in doc["summary"]]
    assert settings == [
        "p_goal=0, shortcut",
        "p_goal=0.01, shortcut",
        "rrt-connect, shortcut",
        "rrt-star, shortcut",
    ]
    for width, text in (
        (100, stdout),
        (100, _rendered(doc["summary"], 100)),
        (120, _rendered(doc["summary"], 120)),
    ):
        lines = text.splitlines()
        assert "…" not in text and max(map(len, lines)) <= width, text
        starts = [line.split("  ")[0].strip() for line in lines]
        for setting in settings:  # the first column holds the setting, at most broken at its spaces
            i = next(i for i, start in enumerate(starts) if start and setting.startswith(start))
            joined = starts[i]
            while joined != setting and starts[i + 1]:
                i += 1
                joined += " " + starts[i]
            assert joined == setting, text
        tokens = text.split()
        for row in doc["summary"]:
            assert f"{row['iterations']['median']:.0f}" in tokens and f"{row['successes']}/2" in tokens, text
            assert f"{row['joint_path_length_rad']['median']:.2f}" in tokens, text
    narrow = _rendered(doc["summary"], 80)
    assert "…" not in narrow and max(map(len, narrow.splitlines())) <= 80
