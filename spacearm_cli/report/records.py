"""The record of one run that `compare` and `batch` report (and the OMPL logs and figures read)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True, slots=True)
class RunRecord:
    """One plan reduced to the numbers `compare` and `batch` report, in JSON's units.

    `success` is a path found *and* independently re-verified; the path figures are None without one.
    `goal_bias`, `goal_connect` and `reaction_null_space` are None for a planner without that option.
    A run that raised has status "error", `error` set and every measured field 0 or None.
    """

    algorithm: str
    shortcut: bool
    goal_bias: float | None
    goal_connect: bool | None
    base: str
    reaction_null_space: bool | None
    seed: int
    success: bool
    status: str
    iterations: int
    tree_nodes: int
    path_nodes: int | None
    planning_s: float
    ee_path_length_m: float | None
    min_clearance_m: float | None
    best_distance_m: float | None
    joint_path_length_rad: float | None
    joint_path_length_before_shortcut_rad: float | None
    ee_path_length_before_shortcut_m: float | None
    attitude_change_deg: float | None
    base_displacement_m: float | None
    error: str | None = None  # a run that raised (a bug): the exception, and the log of its traceback
    # The spacecraft's body: its least clearance to the obstacles along the verified path, a certified
    # lower bound [m] (None without a body or obstacles, or without a path); records written before it
    # had the field read as None.
    min_body_clearance_m: float | None = None
    # Seconds the process spent loading or compiling numba kernels since the previous record (the first
    # run in a process pays for them; never part of `planning_s`); None in records written before it.
    compile_s: float | None = None

    def to_json(self) -> dict[str, Any]:
        """The record as written (field names as keys, in order)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> RunRecord:
        """The record `to_json` wrote (extra keys ignored); a `KeyError` or `TypeError` when one is
        missing or of the wrong type."""
        optional = {f.name for f in dataclasses.fields(cls) if f.default is not dataclasses.MISSING}
        values: dict[str, Any] = {
            f.name: data.get(f.name) if f.name in optional else data[f.name] for f in dataclasses.fields(cls)
        }
        record = cls(**values)
        for f in dataclasses.fields(cls):
            if not _of_type(getattr(record, f.name), f.type):
                raise TypeError(f"{f.name}: {getattr(record, f.name)!r} is not {f.type}")
        return record


def _of_type(value: Any, hint: Any) -> bool:
    """Whether `value` as JSON gives it matches a field's annotation (a string: `from __future__`)."""
    options = {t.strip() for t in str(hint).split("|")}
    if value is None:
        return "None" in options
    if isinstance(value, bool):
        return "bool" in options
    if isinstance(value, int):
        return bool(options & {"int", "float"})
    if isinstance(value, float):
        return "float" in options
    return isinstance(value, str) and "str" in options
