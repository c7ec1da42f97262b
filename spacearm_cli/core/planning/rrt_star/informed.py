"""Informed sampling for RRT* (Gammell et al. 2014) with several goals, as compiled kernels.

Once a path of cost c exists, only configurations that could lie on a shorter one help: those in the
sampling box with ``|q − q_start| + |q − g| < c`` for some goal g, a union of prolate hyperspheroids.
`informed_sample` draws uniformly from it by direct sampling: an ellipsoid chosen in proportion to its
volume, a uniform point in it, kept with probability 1 / the number of ellipsoids holding it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.jit import njit
from spacearm_cli.core.planning.joint_space import distance_q

_INFORMED_TRIES = 100  # rejected informed draws before falling back to the box


class StarGoals(NamedTuple):
    """The goal configurations `q` (K, N) [rad], each one's node in the tree `node` (K,) (-1: not in it),
    and their informed-sampling frames (`informed_frames`): `c_min` (K,), `centres` (K, N), `C` (K, N, N)."""

    q: FloatArray
    node: np.ndarray
    c_min: FloatArray
    centres: FloatArray
    C: FloatArray


def informed_frames(q_start: FloatArray, goals: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Per goal g: ``c_min[g] = |g − q_start|`` [rad], the centre ``(q_start + g) / 2`` (K, N) and an
    orthogonal matrix C (K, N, N) whose first column is the unit vector from q_start to g (a Householder
    reflection; its sign does not matter to a distribution symmetric about the axis)."""
    k, n = goals.shape
    c_min = np.linalg.norm(goals - q_start, axis=1)
    centres = 0.5 * (goals + q_start)
    C = np.empty((k, n, n))
    e1 = np.zeros(n)
    e1[0] = 1.0
    for g in range(k):
        a1 = (goals[g] - q_start) / c_min[g] if c_min[g] > 0 else e1
        v = e1 - a1
        vv = float(v @ v)
        C[g] = np.eye(n) if vv < 1e-24 else np.eye(n) - 2.0 * np.outer(v, v) / vv
    return c_min, np.ascontiguousarray(centres), np.ascontiguousarray(C)


@njit(cache=True)
def informed_sample(
    rng: np.random.Generator,
    q_start: FloatArray,
    star_goals: StarGoals,
    c_best: float,
    box_lo: FloatArray,
    box_hi: FloatArray,
    weights: FloatArray,
    ball: FloatArray,
    out: FloatArray,
) -> bool:
    """Draw `out` uniformly from the informed set ``{q in box: |q − q_start| + |q − g| < c_best for
    some goal g}`` (Gammell et al. 2014, with several goals: an ellipsoid chosen in proportion to its
    volume, a uniform point in it, kept with probability 1 / the number of ellipsoids holding it).
    Returns False after `_INFORMED_TRIES` rejected draws (the caller samples the box instead)."""
    goals, c_min, centres, C = star_goals.q, star_goals.c_min, star_goals.centres, star_goals.C
    n = q_start.shape[0]
    k = goals.shape[0]
    total = 0.0
    for g in range(k):
        w = 0.0
        if c_min[g] < c_best:
            r2 = 0.5 * np.sqrt(c_best * c_best - c_min[g] * c_min[g])
            w = np.exp(np.log(0.5 * c_best) + (n - 1) * np.log(max(r2, 1e-300)))
        weights[g] = w
        total += w
    if not total > 0.0:
        return False
    for _ in range(_INFORMED_TRIES):
        u = rng.random() * total
        g = 0
        while g < k - 1 and u >= weights[g]:
            u -= weights[g]
            g += 1
        # Uniform in the unit ball: a normal direction, radius u^(1/n).
        norm = 0.0
        for j in range(n):
            ball[j] = rng.standard_normal()
            norm += ball[j] * ball[j]
        rad = rng.random() ** (1.0 / n) / np.sqrt(norm)
        r1 = 0.5 * c_best
        r2 = 0.5 * np.sqrt(max(c_best * c_best - c_min[g] * c_min[g], 0.0))
        ball[0] *= rad * r1
        for j in range(1, n):
            ball[j] *= rad * r2
        inside = True
        for a in range(n):
            acc = centres[g, a]
            for b in range(n):
                acc += C[g, a, b] * ball[b]
            out[a] = acc
            if acc < box_lo[a] or acc > box_hi[a]:
                inside = False
        if not inside:
            continue
        holders = 0
        d_start = distance_q(out, q_start)
        for h in range(k):
            if d_start + distance_q(out, goals[h]) < c_best:
                holders += 1
        if holders > 0 and rng.random() * holders < 1.0:
            return True
    return False
