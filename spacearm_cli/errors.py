"""Errors a user can act on. The CLI prints them as one line and exits with code 2."""

from __future__ import annotations

from pathlib import Path


class SpacearmError(Exception):
    """Base class of every error the CLI reports as bad input (exit code 2)."""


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
