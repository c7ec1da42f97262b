"""`spacearm view`: rebuild a plan's interactive 3-D view (view.html) from its path.json."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape

from spacearm_cli.cli.app import app, user_errors, warm_up_kernels
from spacearm_cli.cli.options import output_option, scenario_file
from spacearm_cli.errors import ScenarioError

# A path.json larger than this is not one spacearm wrote (a 100 000-node tree is about 10 MB).
MAX_PATH_JSON_BYTES = 96 * 1024 * 1024  # about 1.4 million tree nodes; view peaks near 1 GB there


def _shipped_with_hash(sha256: str) -> Path | None:
    """The shipped scenario whose file has this SHA-256, if one has."""
    import hashlib

    from spacearm_cli.scenario import packaged_scenario

    folder = packaged_scenario().parent
    for file in sorted(folder.glob("*.yaml")):
        if hashlib.sha256(file.read_bytes()).hexdigest() == sha256:
            return file
    return None


@app.command()
def view(
    path_json: Annotated[
        Path,
        typer.Argument(
            help="A path.json written by `spacearm plan`.",
            exists=True,
            dir_okay=False,
            readable=True,
            show_default=False,
            metavar="PATH_JSON",
        ),
    ],
    scenario: Annotated[
        Path | None,
        typer.Option(
            "--scenario",
            "-s",
            help="The scenario it was planned from, a file or a shipped one's name [default: the shipped "
            "scenario of the same contents, when there is one].",
            metavar="SCENARIO",
            show_default=False,
        ),
    ] = None,
    out: Annotated[
        Path | None,
        output_option("HTML file to write [default: view.html beside path.json].", show_default=False),
    ] = None,
) -> None:
    """Write view.html: the scene, the tree and the path in 3-D, the arm animated along the timed
    trajectory (play, pause, a time slider). One file; it works offline."""
    from spacearm_cli.report.files import check_output_path, write_text_atomic
    from spacearm_cli.report.tables import console, err_console
    from spacearm_cli.runner import view_of_document
    from spacearm_cli.scenario import load_scenario
    from spacearm_cli.scenario.loading import read_text_file

    with user_errors():
        target = out if out is not None else path_json.parent / "view.html"
        check_output_path(target)  # before any work
        raw = read_text_file(path_json, "file", MAX_PATH_JSON_BYTES, "a path.json")
        try:
            doc = json.loads(raw.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ScenarioError(path_json, f"not a JSON file: {exc}") from None
        except RecursionError:
            raise ScenarioError(path_json, "not a path.json: its lists nest too deep") from None
        if not isinstance(doc, dict) or not isinstance(doc.get("scenario"), dict):
            raise ScenarioError(path_json, "not a path.json (no scenario block)")
        sha = doc["scenario"].get("sha256")
        if scenario is None:
            scenario = _shipped_with_hash(str(sha)) if sha else None
            if scenario is None:
                raise ScenarioError(
                    path_json,
                    f"planned from scenario {doc['scenario'].get('name')!r}, which is not a shipped one: "
                    "give its file",
                    "--scenario",
                )
        loaded = load_scenario(scenario_file(scenario))
        name = doc["scenario"].get("name")
        if name != loaded.scenario.name:
            raise ScenarioError(
                path_json, f"planned from scenario {name!r}, not {loaded.scenario.name!r}", "--scenario"
            )
        if sha and loaded.sha256 != sha:
            err_console.print(
                f"note: {escape(str(scenario))} is not byte for byte the file this path was planned from "
                "(it has been edited since); the view draws the file as it is now"
            )
        warm_up_kernels([], floating=loaded.scenario.base.type == "free_floating")
        write_text_atomic(target, view_of_document(loaded, doc))
    console.print(f"wrote {escape(str(target))}")
