"""`core/` is numerics only: it must not import the CLI, terminal, file-format or plotting libraries."""

from __future__ import annotations

import ast
from pathlib import Path

CORE = Path(__file__).resolve().parent.parent / "spacearm_cli" / "core"
FORBIDDEN = {"typer", "rich", "pydantic", "yaml", "matplotlib", "json", "logging.handlers"}


def test_core_imports_no_io_libraries() -> None:
    offenders = []
    for path in sorted(CORE.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            for name in names:
                if name.split(".")[0] in FORBIDDEN or (
                    name.startswith("spacearm_cli.") and ".core" not in name
                ):
                    offenders.append(f"{path.name}: {name}")
    assert not offenders, offenders


def test_core_has_no_print() -> None:
    for path in sorted(CORE.rglob("*.py")):
        calls = [
            n
            for n in ast.walk(ast.parse(path.read_text()))
            if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id == "print"
        ]
        assert not calls, path
