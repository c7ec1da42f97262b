"""`spacearm scenarios`: the scenarios shipped with spacearm, listed, and copied out to be edited.

Every command that takes a scenario file also takes a shipped scenario's name (`scenario.loading.
find_scenario`); `scenarios copy` writes them, with the URDF and SRDF files they refer to, into a folder.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape

from spacearm_cli.cli.app import APP_SETTINGS, App, app, user_errors
from spacearm_cli.errors import OutputError, ScenarioError

scenarios_app = App(
    name="scenarios",
    invoke_without_command=True,
    no_args_is_help=False,
    subcommand_metavar="[COMMAND [ARGS]...]",
    **APP_SETTINGS,
)
app.add_typer(scenarios_app)


@scenarios_app.callback()
def scenarios(ctx: typer.Context) -> None:
    """List the scenarios shipped with spacearm: file, name, base, arm, planner and description.

    Every command takes one by name where it takes a scenario file (`spacearm plan ssrms_berthing`, with
    or without .yaml; a file of that name here wins), and `spacearm batch scenarios` runs them all when
    there is no scenarios folder here. `spacearm scenarios copy` copies them to edit.
    """
    if ctx.invoked_subcommand is not None:
        return
    from spacearm_cli.report.tables import console, scenarios_table
    from spacearm_cli.scenario.loading import scenario_outline, shipped_folder, shipped_scenarios

    files = shipped_scenarios()
    console.print(scenarios_table(files, [scenario_outline(f) for f in files], shipped_folder()))


def copies(names: list[str], everything: bool, directory: Path) -> list[tuple[Path, Path]]:
    """(source, relative target) of every file that copying `names` (or, with `everything`, every
    shipped scenario) into `directory` writes: each scenario and the files it refers to, once each. An
    unknown name is a one-line `ScenarioError` naming the closest shipped ones."""
    from spacearm_cli.scenario.loading import (
        close_shipped_names,
        referenced_files,
        shipped_folder,
        shipped_scenario,
        shipped_scenarios,
    )

    if everything == bool(names):
        message = (
            "give scenario names or --all, not both"
            if everything
            else "name the scenarios to copy (spacearm scenarios copy NAME... DIR), or give --all"
        )
        raise typer.BadParameter(message, param_hint="NAME")
    selected = []
    for name in [] if everything else names:
        found = shipped_scenario(name)
        if found is None:
            close = close_shipped_names(name)
            hint = f"did you mean {', '.join(close)}?" if close else "`spacearm scenarios` lists them"
            raise ScenarioError(name, f"not a shipped scenario ({hint})")
        selected.append(found)
    folder = shipped_folder()
    files: dict[Path, Path] = {}
    for scenario in shipped_scenarios() if everything else selected:
        for relative in [Path(scenario.name), *referenced_files(scenario)]:
            source = (scenario.parent / relative).resolve()
            if not source.is_relative_to(folder.resolve()):
                raise ScenarioError(scenario, f"refers to {relative}, outside the shipped folder")
            files.setdefault(source, source.relative_to(folder.resolve()))
    return list(files.items())


@scenarios_app.command()
def copy(
    names: Annotated[
        list[str] | None,
        typer.Argument(
            help="Shipped scenarios to copy (file names, .yaml optional).", metavar="NAME", show_default=False
        ),
    ] = None,
    *,
    directory: Annotated[
        Path,
        typer.Argument(help="Folder to copy into; created if missing.", metavar="DIR", show_default=False),
    ],
    everything: Annotated[bool, typer.Option("--all", help="Copy every shipped scenario.")] = False,
    force: Annotated[
        bool, typer.Option("--force", help="Overwrite files in DIR that differ from the shipped ones.")
    ] = False,
) -> None:
    """Copy shipped scenarios into a folder to edit them, with the URDF and SRDF files of their arms
    (under arms/), so the copies plan as they are.

    A file already in DIR is never overwritten without --force (one with the same contents is left as it
    is); if one would be, nothing is copied.
    """
    from spacearm_cli.report.tables import console

    with user_errors():
        planned = copies(list(names or []), everything, directory)
        if directory.exists() and not directory.is_dir():
            raise OutputError(directory, "not a folder")
        targets = [(source, directory / relative) for source, relative in planned]
        unchanged = [t for s, t in targets if t.is_file() and t.read_bytes() == s.read_bytes()]
        in_the_way = [t for _, t in targets if t.is_dir()]
        if in_the_way:
            raise OutputError(", ".join(map(str, in_the_way)), "a folder is in the way")
        existing = [t for _, t in targets if t.exists() and t not in unchanged]
        if existing and not force:
            they = "it exists" if len(existing) == 1 else "they exist"
            raise OutputError(", ".join(map(str, existing)), f"{they} (--force overwrites)")
        written = []
        for source, target in targets:
            if target in unchanged:
                continue
            try:
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_bytes(source.read_bytes())
            except OSError as exc:
                raise OutputError(target, exc.strerror or str(exc)) from None
            written.append(target)
    kept = f"{len(unchanged)} already there, unchanged" if unchanged else ""
    files = ", ".join(escape(str(t.relative_to(directory))) for t in written)
    plural = "" if len(written) == 1 else "s"
    console.print(
        f"copied {len(written)} file{plural} into {escape(str(directory))}: {files}"
        + (f" ({kept})" if kept else "")
        if written
        else f"nothing to copy: {kept} in {escape(str(directory))}",
        highlight=False,
        soft_wrap=True,
    )
    first = next((t for t in [*written, *(t for _, t in targets)] if t.suffix in (".yaml", ".yml")), None)
    if first is not None:
        console.print(f"plan a copy: spacearm plan {escape(str(first))}", highlight=False, soft_wrap=True)
