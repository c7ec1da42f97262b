"""The Python API's names are declared three ways in `spacearm_cli/__init__.py` (the type checkers'
imports, the lazy-import table `_HOMES` and `__all__`): they must name the same things, each from the
module it is imported from."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import spacearm_cli

INIT = Path(spacearm_cli.__file__)


def _type_checking_imports() -> dict[str, str]:
    """name -> module, of the imports under `if TYPE_CHECKING:`."""
    tree = ast.parse(INIT.read_text())
    block = next(
        n
        for n in tree.body
        if isinstance(n, ast.If) and isinstance(n.test, ast.Name) and n.test.id == "TYPE_CHECKING"
    )
    return {
        alias.asname or alias.name: node.module or ""
        for node in block.body
        if isinstance(node, ast.ImportFrom)
        for alias in node.names
    }


def test_all_homes_and_type_checking_imports_agree() -> None:
    imported = _type_checking_imports()
    homes = spacearm_cli._HOME
    assert homes == imported
    assert sorted(spacearm_cli.__all__) == sorted([*homes, "__version__"])
    assert len(set(spacearm_cli.__all__)) == len(spacearm_cli.__all__)


def test_every_name_resolves_to_its_module() -> None:
    for name, module in spacearm_cli._HOME.items():
        assert getattr(spacearm_cli, name) is getattr(importlib.import_module(module), name), name
