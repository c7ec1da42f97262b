"""The errors core raises for input a user can act on; the CLI prints each as one line, exit code 2.

Every class here is also a `ValueError`, so code that catches `ValueError` keeps working. A failure that
is a bug (a kernel misused by the code itself) stays a plain `ValueError` or `IndexError`.
"""

from __future__ import annotations


class SpacearmError(Exception):
    """Base class of every error a user can act on (bad input, an impossible request, an unwritable file)."""


class InvalidInputError(SpacearmError, ValueError):
    """An array, model or value that cannot be used: wrong shape, not finite, out of its range."""


class UnknownNameError(InvalidInputError):
    """A name (planner, IK solver, trajectory mode) that is not one of the valid ones, which it lists."""


class OptionError(InvalidInputError):
    """A planner option out of its range, or one the chosen planner does not take.

    Attributes:
        planner: the planner's name (`planning.registry`).
        option: the option's name, as in the scenario file's `planner:` block.
    """

    def __init__(self, planner: str, option: str, message: str) -> None:
        self.planner = planner
        self.option = option
        super().__init__(f"{planner}: {option}: {message}")


class UnsupportedProblemError(InvalidInputError):
    """A problem the chosen planner or its options cannot plan for, such as the reaction null space on a
    fixed base.

    Attributes:
        planner: the planner's name.
        option: the option that asks for what cannot be done (`algorithm` when it is the planner itself).
    """

    def __init__(self, planner: str, message: str, option: str = "algorithm") -> None:
        self.planner = planner
        self.option = option
        super().__init__(message)
