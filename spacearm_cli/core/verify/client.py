"""The verifier's own prediction of a tumbling client (numpy and scipy; none of the planners' code).

The client's attitude is integrated as a rotation matrix, not a quaternion, by scipy's 8th-order
Dormand-Prince method (`solve_ivp`, DOP853) at rtol 1e-12 from Euler's equations without torque (body
frame, ``I ω̇ = −ω × I ω``) and ``Ṙ = R [ω]×``; its centre of mass moves in a straight line. The planners'
compiled prediction is `core.client.motion`; the two are compared in the tests, and a capture is
certified against this one.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from spacearm_cli.core.arrays import FloatArray

RTOL = 1e-12
ATOL = 1e-14


def client_poses_np(
    inertia: FloatArray, R0: FloatArray, omega0: FloatArray, p0: FloatArray, v: FloatArray, times: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The client at `times` (K,) [s], ascending from 0: attitude matrices (K, 3, 3) body-to-inertial,
    body angular velocities (K, 3) [rad/s] and centres of mass (K, 3) [m], from the attitude R0 (3, 3),
    body angular velocity omega0 [rad/s], centre of mass p0 [m] and its velocity v [m/s]; `inertia` (3,
    3) [kg m²] about the centre of mass in the body frame."""
    inertia = np.asarray(inertia, dtype=np.float64)
    inv = np.linalg.inv(inertia)
    times = np.asarray(times, dtype=np.float64)

    def rates(_t: float, y: FloatArray) -> FloatArray:
        R, w = y[:9].reshape(3, 3), y[9:]
        W = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
        return np.concatenate([(R @ W).ravel(), inv @ -np.cross(w, inertia @ w)])

    y0 = np.concatenate([np.asarray(R0, dtype=np.float64).ravel(), np.asarray(omega0, dtype=np.float64)])
    end = float(times[-1]) if times.size else 0.0
    if end <= 0.0:
        K = times.shape[0]
        return np.tile(y0[:9].reshape(3, 3), (K, 1, 1)), np.tile(y0[9:], (K, 1)), np.tile(p0, (K, 1))
    sol = solve_ivp(rates, (0.0, end), y0, method="DOP853", rtol=RTOL, atol=ATOL, t_eval=times)
    R = sol.y[:9].T.reshape(-1, 3, 3)
    p = np.asarray(p0, dtype=np.float64) + times[:, None] * np.asarray(v, dtype=np.float64)
    return R, sol.y[9:].T, p
