"""Errors a user can act on. The CLI prints them as one line and exits with code 2.

The root, `SpacearmError`, and the errors of the numerics (bad values, unknown names, planner options,
problems a planner cannot plan) live in `core.errors`; the ones of files and batches are here.
"""

from __future__ import annotations

from pathlib import Path

# Re-exported (`X as X`), so that every error a user can act on is importable from here.
from spacearm_cli.core.errors import InvalidInputError as InvalidInputError
from spacearm_cli.core.errors import OptionError as OptionError
from spacearm_cli.core.errors import SpacearmError as SpacearmError
from spacearm_cli.core.errors import UnknownNameError as UnknownNameError
from spacearm_cli.core.errors import UnsupportedProblemError as UnsupportedProblemError


class ScenarioError(SpacearmError):
    """A scenario file that cannot be used: names the file, the field, its YAML line and the problem."""

    def __init__(self, path: Path | str, message: str, field: str = "", line: int | None = None) -> None:
        self.path = str(path)
        self.field = field
        self.line = line
        self.message = message
        super().__init__(str(self))

    def __str__(self) -> str:
        where = self.path if self.line is None else f"{self.path}:{self.line}"
        what = f"{self.field}: " if self.field else ""
        return f"{where}: {what}{self.message}"


class OutputError(SpacearmError):
    """An output file or folder that cannot be written (exit code 2, like bad input)."""

    def __init__(self, path: Path | str, reason: str) -> None:
        super().__init__(f"cannot write {path}: {reason}")


class BatchInputError(SpacearmError):
    """A batch that cannot start: a path that does not exist, a folder without scenarios, no executor."""
