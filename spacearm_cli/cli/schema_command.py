"""`spacearm schema`: the JSON Schema of the scenario file or of path.json, for editors and other tools."""

from __future__ import annotations

from typing import Annotated

import typer

from spacearm_cli.cli.app import app, user_errors

KINDS = ("scenario", "path")


@app.command()
def schema(
    kind: Annotated[
        str,
        typer.Argument(
            help="Which schema: scenario (the YAML scenario file) or path (path.json, written by plan).",
            metavar="scenario|path",
            show_default=False,
            autocompletion=lambda: list(KINDS),
        ),
    ],
) -> None:
    """Print a JSON Schema (draft 2020-12) to stdout: the scenario file's or path.json's (the same as
    docs/schemas/<kind>.schema.json)."""
    from spacearm_cli.errors import UnknownNameError
    from spacearm_cli.report.schemas import schema_text

    with user_errors():
        if kind not in KINDS:
            raise UnknownNameError(f"unknown schema {kind!r}; choose from {', '.join(KINDS)}")
        typer.echo(schema_text(kind), nl=False)
