"""Time parameterisation of a planned joint path under joint velocity and acceleration limits.

A planned path is a polyline in joint space: straight edges between nodes, each certified. Two timings,
one module each:

- ``polyline`` (`polyline`): the certified path itself, at rest at every node (a corner can only be
  passed at rest), the bang-coast-bang profile along each edge in closed form;
- ``spline`` (`spline`): TOPP-RA along a C² cubic spline through the nodes, certified on its own
  (collisions and joint limits between nodes), slowed to hold the limits at every instant
  (`exact_limits`); the polyline timing stands in when it fails.

Both end at rest and are sampled at the caller's fixed rate (`timed`).
"""

from __future__ import annotations

from spacearm_cli.core.trajectory.polyline import polyline_trajectory
from spacearm_cli.core.trajectory.spline import spline_certified, spline_trajectory
from spacearm_cli.core.trajectory.timed import MAX_SAMPLES, Trajectory, sample_times
from spacearm_cli.core.types import FloatArray, Problem

MODES = ("spline", "polyline")

__all__ = [
    "MAX_SAMPLES",
    "MODES",
    "Trajectory",
    "polyline_trajectory",
    "sample_times",
    "spline_certified",
    "spline_trajectory",
    "trajectory",
]


def trajectory(
    problem: Problem,
    Q: FloatArray,
    v_max: FloatArray,
    a_max: FloatArray,
    mode: str,
    dt: float = 0.01,
    margin: float = 1e-4,
) -> Trajectory:
    """Time the path Q (P, N) [rad] in `mode` ("spline" or "polyline"), sampled every `dt` [s]."""
    if mode not in MODES:
        raise ValueError(f"unknown trajectory mode {mode!r}; choose from {', '.join(MODES)}")
    if not dt > 0:
        raise ValueError(f"dt must be positive, got {dt}")
    if mode == "polyline":
        return polyline_trajectory(Q, v_max, a_max, dt)
    return spline_trajectory(problem, Q, v_max, a_max, dt, margin)
