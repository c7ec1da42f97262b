"""A validated scenario with where it came from, and errors that point into its file."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from spacearm_cli.errors import ScenarioError
from spacearm_cli.scenario.schema import Scenario

if TYPE_CHECKING:
    from spacearm_cli.core.types import Problem

Loc = tuple[str | int, ...]


@dataclass(frozen=True, slots=True)
class LoadedScenario:
    """A validated scenario, the file it came from (or a name for one built from a dict), the SHA-256 of
    that file's bytes and the YAML line of each field."""

    scenario: Scenario
    path: Path
    sha256: str
    lines: dict[Loc, int]

    @property
    def directory(self) -> Path:
        """The folder a URDF named in the scenario is read relative to (the file's)."""
        return self.path.parent

    def to_problem(self) -> Problem:
        """The core problem of the scenario (SI units, radians)."""
        from spacearm_cli.scenario.problem import to_problem  # the kernels load with the problem

        return to_problem(self.scenario, self.directory)


def dotted(loc: Loc) -> str:
    """``('arm', 'joints', 2, 'd')`` -> ``arm.joints[2].d``."""
    text = ""
    for part in loc:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text


def line_of(lines: dict[Loc, int], loc: Loc) -> int | None:
    """Line of `loc`, or of its nearest ancestor that the file has."""
    for k in range(len(loc), -1, -1):
        if loc[:k] in lines:
            return lines[loc[:k]]
    return None


def fail(loaded: LoadedScenario, loc: Loc, message: str) -> ScenarioError:
    """The `ScenarioError` of `message` at `loc` of the scenario (with its YAML line where known)."""
    return ScenarioError(loaded.path, message, dotted(loc), line_of(loaded.lines, loc))
