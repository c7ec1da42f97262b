"""The command line through Typer's CliRunner: exit codes, summaries and written files."""

from __future__ import annotations

from pathlib import Path

from typer.testing import CliRunner

from spacearm_cli.cli import app

ROOT = Path(__file__).resolve().parent.parent
CASE2 = ROOT / "scenarios" / "xie2020_case2.yaml"
runner = CliRunner()


def test_help_lists_commands_and_options() -> None:
    result = runner.invoke(app, ["--help"])
    assert result.exit_code == 0
    for command in ("validate", "show"):
        assert command in result.output
    result = runner.invoke(app, ["show", "--help"])
    assert result.exit_code == 0 and "--out" in result.output


def test_version() -> None:
    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0 and result.output.startswith("spacearm ")


def test_validate_reports_start_clearance_and_target() -> None:
    result = runner.invoke(app, ["validate", str(CASE2)])
    assert result.exit_code == 0, result.output
    out = result.stdout
    assert "7 revolute" in out
    assert "2.800 m" in out  # reach
    assert "(-0.8600, 1.8100, 0.8300) m" in out  # start end-effector = p_Es
    assert "0.0204 m (link 5 – obstacle 3)" in out  # start clearance and the closest pair
    assert "0.873 m" in out  # target distance from joint 1


def test_show_writes_a_png(tmp_path: Path) -> None:
    out = tmp_path / "figs" / "scene.png"
    result = runner.invoke(app, ["show", str(CASE2), "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in out.parent.iterdir()] == ["scene.png"]  # no temporary file left behind
