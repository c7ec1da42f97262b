"""The shipped scenarios: `spacearm scenarios` lists them, `scenarios copy` copies them (with the arm files
they refer to, never overwriting a file without --force), and every command takes one by name when no
file of that name exists (a local file wins; an unknown name is one line naming the close ones)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from spacearm_cli.cli import app
from spacearm_cli.errors import ScenarioError
from spacearm_cli.scenario import loading
from spacearm_cli.scenario.loading import find_scenario, shipped_folder, shipped_scenarios

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"
runner = CliRunner()


@pytest.fixture
def elsewhere(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A working folder without a scenarios/ folder or any scenario file."""
    folder = tmp_path / "work"
    folder.mkdir()
    monkeypatch.chdir(folder)
    return folder


def _errors(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if line.strip()]


def test_the_listing_shows_every_shipped_scenario(elsewhere: Path) -> None:
    result = runner.invoke(app, ["scenarios"], env={"COLUMNS": "100"})
    assert result.exit_code == 0, result.output
    text = " ".join(result.stdout.split())
    assert f"{len(list(SCENARIOS.glob('*.yaml')))} shipped scenarios" in text
    for path in sorted(SCENARIOS.glob("*.yaml")):
        data = yaml.safe_load(path.read_text())
        assert path.name in result.stdout and data["name"] in result.stdout, path.name
        assert " ".join(data["description"].split()[:4]) in text, path.name
    assert "free-floating" in result.stdout and "URDF arms/ssrms.urdf" in result.stdout
    assert max(len(line) for line in result.stdout.splitlines()) <= 100


def test_shipped_scenarios_come_from_the_package_when_installed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A wheel ships them in spacearm_cli/scenarios (pyproject's force-include): found through
    importlib.resources before the source tree's folder."""
    package = tmp_path / "site-packages" / "spacearm_cli"
    shutil.copytree(SCENARIOS, package / "scenarios")
    monkeypatch.setattr(loading.resources, "files", lambda name: package)
    assert shipped_folder() == package / "scenarios"
    assert shipped_scenarios()[0].parent == package / "scenarios"
    assert find_scenario("truss") == package / "scenarios" / "truss.yaml"


def test_a_name_finds_the_shipped_file_with_or_without_yaml(elsewhere: Path) -> None:
    for name in ("ssrms_berthing", "ssrms_berthing.yaml", "ssrms-berthing", "scenarios/ssrms_berthing.yaml"):
        assert find_scenario(name) == SCENARIOS / "ssrms_berthing.yaml", name
    assert find_scenario("scenarios", folders=True) == SCENARIOS  # `batch scenarios`: the shipped suite
    with pytest.raises(ScenarioError, match="is a folder"):
        find_scenario(elsewhere)


def test_a_local_file_of_that_name_wins(elsewhere: Path) -> None:
    text = (SCENARIOS / "xie2020_case2.yaml").read_text().replace("name: xie2020-case2", "name: my-case")
    (elsewhere / "xie2020_case2.yaml").write_text(text)
    for name in ("xie2020_case2", "xie2020_case2.yaml"):
        result = runner.invoke(app, ["validate", name])
        assert result.exit_code == 0, result.output
        assert "my-case" in result.stdout and "xie2020-case2 " not in result.stdout
    (elsewhere / "scenarios").mkdir()
    assert find_scenario("scenarios", folders=True) == Path("scenarios")


def test_an_unknown_name_is_one_line_naming_the_close_ones(elsewhere: Path) -> None:
    for args in (["plan", "ssrms_berth"], ["validate", "ssrms_berth"], ["batch", "ssrms_berth"]):
        result = runner.invoke(app, [*args, "--out", "o"] if args[0] != "validate" else args)
        assert result.exit_code == 2, result.output
        (line,) = _errors(result.stderr)
        assert line.startswith("error: ssrms_berth: no such file"), line
        assert "did you mean ssrms_berthing" in line, line
    result = runner.invoke(app, ["show", "zzzzzz"])
    (line,) = _errors(result.stderr)
    assert result.exit_code == 2 and "`spacearm scenarios` lists them" in line, line
    result = runner.invoke(app, ["plan", "some/where/ssrms_berthing.yaml"])
    (line,) = _errors(result.stderr)
    assert result.exit_code == 2 and line == "error: some/where/ssrms_berthing.yaml: no such file", line
    assert not (elsewhere / "o").exists()


def test_plan_and_batch_run_a_shipped_scenario_by_name(elsewhere: Path) -> None:
    result = runner.invoke(app, ["plan", "xie2020_case2", "--no-plots", "--out", "p"])
    assert result.exit_code == 0, result.output
    assert json.loads((elsewhere / "p" / "path.json").read_text())["scenario"]["name"] == "xie2020-case2"
    result = runner.invoke(app, ["batch", "xie2020_case1", "--seeds", "1", "--workers", "1", "--out", "b"])
    assert result.exit_code == 0, result.output
    summary = json.loads((elsewhere / "b" / "summary.json").read_text())
    assert [s["name"] for s in summary["scenarios"]] == ["xie2020-case1"]


def test_copy_brings_the_arm_files_along_and_the_copy_validates(elsewhere: Path) -> None:
    result = runner.invoke(app, ["scenarios", "copy", "ssrms_berthing", "mine"])
    assert result.exit_code == 0, result.output
    for name in ("ssrms_berthing.yaml", "arms/ssrms.urdf", "arms/ssrms.srdf"):
        assert (elsewhere / "mine" / name).read_bytes() == (SCENARIOS / name).read_bytes(), name
    assert sorted(p.name for p in (elsewhere / "mine").rglob("*") if p.is_file()) == [
        "ssrms.srdf",
        "ssrms.urdf",
        "ssrms_berthing.yaml",
    ]
    result = runner.invoke(app, ["validate", "mine/ssrms_berthing.yaml"])
    assert result.exit_code == 0, result.output
    assert "mine/ssrms_berthing.yaml" in result.stdout


def test_copy_never_overwrites_a_file_without_force(elsewhere: Path) -> None:
    mine = elsewhere / "mine"
    assert runner.invoke(app, ["scenarios", "copy", "truss", "mine"]).exit_code == 0
    again = runner.invoke(app, ["scenarios", "copy", "truss.yaml", "mine"])  # the same file: left alone
    assert again.exit_code == 0 and "already there" in again.stdout, again.output
    (mine / "truss.yaml").write_text("edited\n")
    result = runner.invoke(app, ["scenarios", "copy", "truss", "xie2020_case1", "mine"])
    assert result.exit_code == 2
    (line,) = _errors(result.stderr)
    assert "truss.yaml" in line and "--force" in line, line
    assert (mine / "truss.yaml").read_text() == "edited\n" and not (mine / "xie2020_case1.yaml").exists()
    result = runner.invoke(app, ["scenarios", "copy", "truss", "xie2020_case1", "mine", "--force"])
    assert result.exit_code == 0, result.output
    assert (mine / "truss.yaml").read_bytes() == (SCENARIOS / "truss.yaml").read_bytes()
    assert (mine / "xie2020_case1.yaml").is_file()


def test_copy_all_and_the_bad_requests(elsewhere: Path) -> None:
    result = runner.invoke(app, ["scenarios", "copy", "--all", "suite"])
    assert result.exit_code == 0, result.output
    copied = sorted(p.relative_to(elsewhere / "suite").as_posix() for p in (elsewhere / "suite").rglob("*.*"))
    assert copied == sorted(
        [p.name for p in SCENARIOS.glob("*.yaml")] + ["arms/ssrms.srdf", "arms/ssrms.urdf"]
    )
    for args, text in (
        (["ssrms_berth", "x"], "ssrms_berth: not a shipped scenario (did you mean ssrms_berthing?)"),
        (["x"], "name the scenarios to copy"),
        (["--all", "truss", "x"], "names or --all, not both"),
    ):
        result = runner.invoke(app, ["scenarios", "copy", *args])
        assert result.exit_code == 2 and text in result.stderr, result.output
    (elsewhere / "file").write_text("")
    result = runner.invoke(app, ["scenarios", "copy", "truss", "file"])
    assert result.exit_code == 2 and _errors(result.stderr) == ["error: cannot write file: not a folder"]
    assert not (elsewhere / "x").exists()
