"""Every command's --help shows each option's help text as written (brackets such as "[s]" and
"[default: ...]" included), so no text is lost to terminal markup."""

from __future__ import annotations

import re
from typing import Any

import pytest
import typer
from typer.testing import CliRunner

from spacearm_cli.cli import app

COMMAND = typer.main.get_command(app)
COMMANDS = getattr(COMMAND, "commands", {})


def _words(text: str) -> str:
    return "".join(text.split())  # the terminal wraps lines, also at hyphens


def test_there_are_commands() -> None:
    assert {"plan", "validate", "compare", "batch", "bench-ik"} <= set(COMMANDS)


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_help_shows_every_option_text_in_full(name: str) -> None:
    result = CliRunner().invoke(app, [name, "--help"], env={"COLUMNS": "100"})
    assert result.exit_code == 0, result.output
    shown = _words(result.output)
    command = COMMANDS[name]
    assert _words((command.help or "").split(". ")[0]) in shown
    for param in command.params:
        text = getattr(param, "help", None)
        if text:
            assert _words(text) in shown, f"{name}: {param.name}: help text not shown as written"
    assert "\\[" not in shown


@pytest.mark.parametrize("name", ["plan", "compare", "batch", "bench-ik"])
def test_help_shows_choices_not_python_types(name: str) -> None:
    """A choice option shows its choices (``rrt|rrt-connect|rrt-star``), not ``<str>``."""
    result = CliRunner().invoke(app, [name, "--help"], env={"COLUMNS": "100"})
    assert result.exit_code == 0 and "<str>" not in result.output, result.output
    if name == "plan":
        assert "rrt|rrt-connect|rrt-star" in result.output and "polyline|spline|none" in result.output


def test_every_command_takes_h_for_help_and_the_app_offers_shell_completion() -> None:
    for name in ["", *sorted(COMMANDS)]:
        result = CliRunner().invoke(app, [name, "-h"] if name else ["-h"])
        assert result.exit_code == 0 and "Usage: " in result.output, (name, result.output)
    result = CliRunner().invoke(app, ["--help"])
    assert "--install-completion" in result.output and "--show-completion" in result.output


def _commands(group: Any = COMMAND, prefix: tuple[str, ...] = ()) -> list[tuple[tuple[str, ...], Any]]:
    """Every command of the app, nested ones (`scenarios copy`) included, with the words that call it."""
    out: list[tuple[tuple[str, ...], Any]] = []
    for name, command in sorted(getattr(group, "commands", {}).items()):
        out.append(((*prefix, name), command))
        out += _commands(command, (*prefix, name))
    return out


ALL_COMMANDS = _commands()
# What Typer writes for a parameter it knows only by its Python type: never what a user should read.
PYTHON_TYPES = re.compile(r"<(bool|str|int|float|Path|list\[|tuple\[|dict\[|int range|float range)")


def test_the_walk_finds_the_nested_commands() -> None:
    assert ("scenarios", "copy") in [words for words, _ in ALL_COMMANDS]


@pytest.mark.parametrize("words", [words for words, _ in ALL_COMMANDS], ids=" ".join)
def test_help_reads_as_plain_text(words: tuple[str, ...]) -> None:
    """No Python type in a metavar, a usage line of plain argument names, and every option that takes a
    value (or is a --x/--no-x pair) says its default."""
    command = dict(ALL_COMMANDS)[words]
    result = CliRunner().invoke(app, [*words, "--help"], env={"COLUMNS": "100"})
    assert result.exit_code == 0, result.output
    assert not PYTHON_TYPES.search(result.output), result.output
    usage = result.output.splitlines()[0]
    assert usage.startswith(f"Usage: spacearm {' '.join(words)} [OPTIONS]"), usage
    assert "{" not in usage and "<" not in usage, usage
    shown = _words(result.output)
    for param in getattr(command, "params", []):
        if param.param_type_name == "argument":
            name = param.metavar or param.name.upper()
            piece = name if param.required else f"[{name}]"
            assert piece + ("..." if param.nargs != 1 else "") in usage.split(), (usage, param.name)
        elif param.name != "help" and (not param.is_flag or param.secondary_opts):
            help_text = param.get_help_record(typer.Context(command))[1]
            assert "default:" in _words(help_text), (words, param.name)
            assert all(opt in shown for opt in param.opts), (words, param.opts)


@pytest.mark.parametrize(
    ("words", "shown", "hidden"),
    [
        (["bench-ik"], ["--max-iterations K", "--tolerance METRES"], ["--max-iters", "--tol "]),
        (["compare"], ["--reaction-null-space off|on|off,on", "--algorithms", "--workers N"], ["--rns"]),
        (
            ["plan"],
            ["--algorithm rrt|rrt-connect|rrt-star", "--reaction-null-space / --no-reaction-null-space"],
            ["--algorithms"],
        ),
        (["batch"], ["--algorithms rrt,rrt-connect,rrt-star", "PATH..."], ["--algorithm "]),
        (["validate"], ["Usage: spacearm validate [OPTIONS] SCENARIO...", "SCENARIO..."], []),
        (["scenarios", "copy"], ["[OPTIONS] [NAME]... DIR", "--all", "--force"], []),
    ],
)
def test_help_shows_the_canonical_option_names(words: list[str], shown: list[str], hidden: list[str]) -> None:
    """Each option under one name (`--max-iterations`, `--tolerance`, `--reaction-null-space`, and
    `--algorithm` for one planner, `--algorithms` for several); the older spellings are accepted but
    shown nowhere."""
    result = CliRunner().invoke(app, [*words, "--help"], env={"COLUMNS": "100"})
    assert result.exit_code == 0, result.output
    for text in shown:
        assert text in result.output, (text, result.output)
    for text in hidden:
        assert text not in result.output, (text, result.output)
