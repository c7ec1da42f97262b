"""Errors a user can act on. The CLI prints them as one line and exits with code 2.

The root, `SpacearmError`, and the errors of the numerics (bad values, unknown names, planner options,
problems a planner cannot plan) live in `core.errors`; the ones of files and batches are here.
"""

from __future__ import annotations

from pathlib import Path

from spacearm_cli.core.errors import (
    InvalidInputError,
    OptionError,
    SpacearmError,
    UnknownNameError,
    UnsupportedProblemError,
)

__all__ = [
    "BatchInputError",
    "InvalidInputError",
    "OptionError",
    "OutputError",
    "ScenarioError",
    "SpacearmError",
    "UnknownNameError",
    "UnsupportedProblemError",
]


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
