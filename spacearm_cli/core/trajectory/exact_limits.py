"""The exact peaks of a TOPP-RA timing: TOPP-RA's "ConstAccel" reading of its grid (s̈ constant between
gridpoints), the largest joint speed and acceleration over every instant (polynomials in time on each
interval, maximised at their exact critical points), and samples of the timed motion in closed form."""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray


def const_accel(grid: FloatArray, sd: FloatArray) -> tuple[FloatArray, FloatArray]:
    """TOPP-RA's timing as TOPP-RA's "ConstAccel" parametrizer reads it: the path parameter s moves at
    constant acceleration between gridpoints. Returns the times of the gridpoints [s] and the path
    accelerations s̈ (one per interval)."""
    ds = np.diff(grid)
    with np.errstate(divide="ignore", invalid="ignore"):
        steps = np.where(sd[:-1] + sd[1:] > 0, 2.0 * ds / (sd[:-1] + sd[1:]), 0.0)
        sdd = np.where(ds > 0, (sd[1:] ** 2 - sd[:-1] ** 2) / (2.0 * ds), 0.0)
    return np.concatenate([[0.0], np.cumsum(steps)]), sdd


def _poly_mul(a: FloatArray, b: FloatArray) -> FloatArray:
    """The product of polynomials (coefficients on the last axis, lowest degree first), broadcast."""
    shape = np.broadcast_shapes(a.shape[:-1], b.shape[:-1])
    out = np.zeros((*shape, a.shape[-1] + b.shape[-1] - 1))
    for i in range(a.shape[-1]):
        out[..., i : i + b.shape[-1]] += a[..., i : i + 1] * b
    return out


def _poly_eval(c: FloatArray, y: FloatArray) -> FloatArray:
    """Polynomials c (..., d+1) (lowest degree first) at points y (..., m): (..., m), by Horner's rule."""
    out = np.broadcast_to(c[..., -1:], y.shape).copy()
    for i in range(c.shape[-1] - 2, -1, -1):
        out = out * y + c[..., i : i + 1]
    return out


def _critical_points(c: FloatArray) -> FloatArray:
    """Points of [0, 1] (..., d) that include every real root in [0, 1] of the polynomials c (..., d+1)
    (lowest degree first): the real parts of all roots, clipped, as eigenvalues of companion matrices.
    The extra points are harmless (the caller takes a maximum over points of the interval)."""
    flat = c.reshape(-1, c.shape[-1])
    d = flat.shape[1] - 1
    out = np.zeros((flat.shape[0], d))
    scale = np.max(np.abs(flat), axis=1, keepdims=True)
    # The degree: the last coefficient that matters on [0, 1] (a smaller one moves no root into [0, 1]).
    significant = np.abs(flat) > 1e-13 * scale
    degree = np.where(significant.any(axis=1), d - np.argmax(significant[:, ::-1], axis=1), 0)
    for n in range(1, d + 1):
        rows = np.flatnonzero(degree == n)
        if rows.size == 0:
            continue
        companion = np.zeros((rows.size, n, n))
        companion[:, 1:, :-1] = np.eye(n - 1)
        companion[:, :, -1] = -flat[rows, :n] / flat[rows, n : n + 1]
        out[rows, :n] = np.clip(np.linalg.eigvals(companion).real, 0.0, 1.0)
    return out.reshape(*c.shape[:-1], d)


def peak_ratios(
    spline: object,
    grid: FloatArray,
    sd: FloatArray,
    times: FloatArray,
    sdd: FloatArray,
    v_max: FloatArray,
    a_max: FloatArray,
) -> tuple[float, float]:
    """The largest |q̇_j|/v_j and |q̈_j|/a_j over the whole motion (every instant, not samples) of the path
    `spline` (scipy's `CubicSpline`) timed by (grid, sd) at constant s̈ between gridpoints.

    On the interval from gridpoint i, with y = τ/h in [0, 1]: ``δs = ṡ_i h y + s̈ h² y²/2`` and ``ṡ =
    ṡ_i + s̈ h y``; the cubic about s_i gives ``q'(s) = q'_i + q''_i δs + q'''_i δs²/2`` and ``q''(s) =
    q''_i + q'''_i δs`` (the knots are gridpoints: one piece per interval). So ``q̇ = q' ṡ`` (degree 5
    in y) and ``q̈ = q' s̈ + q'' ṡ²`` (degree 4) are polynomials, whose extrema lie at the ends of the
    interval or at the roots of their derivatives (q̇'s is h q̈).
    """
    h = np.diff(times)
    s0, sd0 = grid[:-1], sd[:-1]
    g1, g2, g3 = (spline(s0, nu) for nu in (1, 2, 3))  # type: ignore[operator]
    ds = np.stack([np.zeros_like(h), sd0 * h, 0.5 * sdd * h * h], axis=-1)[:, None, :]  # (M, 1, 3)
    s_dot = np.stack([sd0, sdd * h], axis=-1)[:, None, :]  # (M, 1, 2)
    dq = _poly_mul(0.5 * g3[..., None], _poly_mul(ds, ds))  # q'(s): (M, N, 5)
    dq[..., :3] += g2[..., None] * ds
    dq[..., 0] += g1
    ddq = g3[..., None] * ds  # q''(s): (M, N, 3)
    ddq[..., 0] += g2
    vel = _poly_mul(dq, s_dot)
    acc = _poly_mul(ddq, _poly_mul(s_dot, s_dot))  # degree 4, as dq
    acc += dq * sdd[:, None, None]
    d_acc = acc[..., 1:] * np.arange(1, acc.shape[-1])
    ends = np.broadcast_to(np.array([0.0, 1.0]), (*acc.shape[:-1], 2))
    y_v = np.concatenate([ends, _critical_points(acc)], axis=-1)
    y_a = np.concatenate([ends, _critical_points(d_acc)], axis=-1)
    v_peak = np.max(np.abs(_poly_eval(vel, y_v)), axis=(0, 2)) / v_max
    a_peak = np.max(np.abs(_poly_eval(acc, y_a)), axis=(0, 2)) / a_max
    return float(np.max(v_peak)), float(np.max(a_peak))


def sample_const_accel(
    path: object, grid: FloatArray, sd: FloatArray, t: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """q, q̇, q̈ (K, N) at times t of the path timed by (grid, sd): s, ṡ, s̈ in closed form per interval,
    then ``q̇ = q'(s) ṡ`` and ``q̈ = q'(s) s̈ + q''(s) ṡ²``, so the three are exactly consistent."""
    times, sdd = const_accel(grid, sd)
    k = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(sdd) - 1)
    tau = t - times[k]
    s_dot = sd[k] + sdd[k] * tau
    s = np.clip(grid[k] + sd[k] * tau + 0.5 * sdd[k] * tau**2, grid[0], grid[-1])
    d0, d1, d2 = path(s), path(s, 1), path(s, 2)  # type: ignore[operator]
    return d0, d1 * s_dot[:, None], d1 * sdd[k][:, None] + d2 * (s_dot**2)[:, None]
