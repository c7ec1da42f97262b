"""What the commands print: `validate` over several files (each bad one an error line, exit 2 if any),
and tables that wrap on a narrow terminal instead of cutting their cells."""

from __future__ import annotations

from pathlib import Path

from typer.testing import CliRunner

from spacearm_cli.cli import app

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
    args = ["compare", str(SCENARIOS / "xie2020_case2.yaml"), "--seeds", "2", "--out", str(tmp_path)]
    result = CliRunner().invoke(app, args, env={"COLUMNS": "80"})
    assert result.exit_code == 0, result.output
    assert "…" not in result.stdout
    assert "p_goal=" in result.stdout and max(len(line) for line in result.stdout.splitlines()) <= 80
