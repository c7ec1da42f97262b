"""A timed joint trajectory and its sample grid: what both timings (`polyline`, `spline`) return.

Samples are read off the timed motion in closed form at the fixed rate of the caller's dt: ``t_k = k dt``
for k = 0..K, K the least with ``K dt >= T`` (T the duration). Samples at or past T hold the end at rest;
the duration and the node times are the motion's own, not rounded to the grid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.errors import InvalidInputError

MAX_SAMPLES = 2_000_000  # rows of trajectory.csv (about 1 GB for a 7-joint arm): more is a unit mistake


@dataclass(frozen=True, slots=True, eq=False)
class Trajectory:
    """A timed joint trajectory, sampled.

    Attributes:
        mode: "polyline" (stops at every node, the certified path) or "spline" (TOPP-RA along a spline).
        t: (K+1,) sample times [s], ``k dt`` for k = 0..K (see `sample_times`): the last is at or just
            past the duration, and the samples at or past it hold the end at rest.
        q, qd, qdd: (K+1, N) joint positions [rad], velocities [rad/s] and accelerations [rad/s²]; where
            q̈ jumps (a switch of the profile), a sample holds the value that follows the switch.
        node_times: (P,) the time each path node is passed [s] (exact, not on the sample grid).
        duration: total time [s] (exact, not rounded to the sample grid).
        note: why the mode differs from the one asked for, if it does ("" otherwise).
    """

    mode: str
    t: FloatArray
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    node_times: FloatArray
    duration: float
    note: str = ""


def check_limits(Q: FloatArray, v_max: FloatArray, a_max: FloatArray) -> None:
    """Raise ValueError unless Q (P, N) has a node and the limits are N positive finite numbers."""
    if Q.ndim != 2 or Q.shape[0] < 1:  # one node: the start already met the goal, and nothing moves
        raise ValueError(f"a path needs at least 1 node, got shape {Q.shape}")
    n = Q.shape[1]
    for name, lim in (("velocity", v_max), ("acceleration", a_max)):
        if lim.shape != (n,) or not np.all(np.isfinite(lim)) or not np.all(lim > 0):
            raise ValueError(f"{name} limits must be {n} positive finite numbers, got {lim}")


def sample_times(duration: float, dt: float) -> FloatArray:
    """The sample grid ``k dt`` [s], k = 0..K, K the least with ``K dt >= duration``: a fixed rate, whose
    last sample is the end (at rest) however dt divides the duration."""
    if duration <= 0.0:
        return np.zeros(1)
    if not duration / dt <= MAX_SAMPLES:
        raise InvalidInputError(
            f"the trajectory would take {duration:.4g} s, {duration / dt:.3g} samples at "
            f"trajectory.sample_dt = {dt:g} s (at most {MAX_SAMPLES:g}): raise sample_dt or the velocity "
            "and acceleration limits"
        )
    K = max(1, int(np.ceil(duration / dt)))
    while K > 1 and (K - 1) * dt >= duration:  # the quotient rounded up past an exact multiple
        K -= 1
    while K * dt < duration:  # or down below one
        K += 1
    return np.arange(K + 1, dtype=np.float64) * dt
