"""The Python API names scenarios as the command line does: `load_scenario` and `plan` take a shipped
scenario's name (a file that exists wins), and `scenario_from_dict`'s `name` labels the mapping without
renaming the scenario, as no command-line option renames one."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import click
import pytest
import typer
import yaml

import spacearm_cli as sa
from spacearm_cli.cli import app
from spacearm_cli.cli.options import scenario_file
from spacearm_cli.scenario.loading import packaged_scenario

ROOT = Path(__file__).resolve().parent.parent
CASE2 = ROOT / "scenarios" / "xie2020_case2.yaml"


@pytest.fixture
def elsewhere(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A working folder without a scenarios/ folder or any scenario file."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize("name", ["xie2020_case2", "xie2020-case2", "xie2020_case2.yaml"])
def test_a_shipped_scenarios_name_loads_the_file_the_command_line_takes(elsewhere: Path, name: str) -> None:
    loaded = sa.load_scenario(name)
    assert loaded.path == scenario_file(Path(name)) == packaged_scenario("xie2020_case2.yaml")
    assert loaded.scenario.name == "xie2020-case2"
    assert loaded.sha256 == sa.load_scenario(CASE2).sha256


def test_a_file_that_exists_wins_over_a_shipped_name(elsewhere: Path) -> None:
    data = yaml.safe_load(CASE2.read_text(encoding="utf-8"))
    data["name"] = "local-case2"
    (elsewhere / "xie2020_case2.yaml").write_text(yaml.safe_dump(data), encoding="utf-8")
    for name in ("xie2020_case2", "xie2020_case2.yaml", Path("xie2020_case2.yaml")):
        loaded = sa.load_scenario(name)
        assert loaded.scenario.name == "local-case2", name
        assert loaded.path == scenario_file(Path(name)), name


@pytest.mark.parametrize("name", ["xie2020_cse2", "nope.yaml", "other/xie2020_case2"])
def test_anything_else_is_the_error_it_always_was(elsewhere: Path, name: str) -> None:
    with pytest.raises(sa.ScenarioError, match=f"^{name}: cannot read file: No such file"):
        sa.load_scenario(name)


def test_plan_takes_a_shipped_scenarios_name(elsewhere: Path) -> None:
    run = sa.plan("xie2020_case2", seed=1)
    assert run.loaded.path == packaged_scenario("xie2020_case2.yaml")
    assert run.success and run.document["scenario"]["name"] == "xie2020-case2"


def _options(command: click.Command) -> Iterator[str]:
    """Every option string of `command` and of the commands under it."""
    for param in command.params:
        yield from param.opts
    for sub in getattr(command, "commands", {}).values():
        yield from _options(sub)


def test_no_command_renames_a_scenario_and_neither_does_name() -> None:
    assert not [o for o in _options(typer.main.get_command(app)) if o.startswith("--") and "name" in o]
    data = yaml.safe_load(CASE2.read_text(encoding="utf-8"))
    loaded = sa.scenario_from_dict(data, name="moved goal")
    assert loaded.scenario.name == data["name"] and loaded.path == Path("moved goal")
    data["goal"]["position"] = [0.0, 0.0]
    with pytest.raises(sa.ScenarioError, match=r"^moved goal: goal\.position"):
        sa.scenario_from_dict(data, name="moved goal")
