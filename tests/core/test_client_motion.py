"""A tumbling client's torque-free motion against the verifier's own prediction (scipy's `solve_ivp` at
rtol 1e-12, integrating the rotation matrix), against the closed form of a symmetric body (both), its
conserved energy and angular momentum, and the bound on its points' speed."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from spacearm_cli.core.client.motion import TumblingTable, client_pose_into, speed_bound, tumbling_table
from spacearm_cli.core.verify.client import client_poses_np


def _wxyz_matrix(q: np.ndarray) -> np.ndarray:
    """The rotation matrix of a quaternion (w, x, y, z) (scipy's convention is x, y, z, w)."""
    return Rotation.from_quat([q[1], q[2], q[3], q[0]]).as_matrix()


def _random_body(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An inertia (3, 3) [kg m²] with distinct principal moments meeting the triangle inequality, turned
    arbitrarily in the body frame; a random attitude; an angular velocity of 1-20 deg/s off every axis."""
    moments = rng.uniform(200.0, 600.0, 3)
    while moments.max() >= moments.sum() - moments.max():
        moments = rng.uniform(200.0, 600.0, 3)
    A = Rotation.random(random_state=rng.integers(1 << 31)).as_matrix()
    inertia = A @ np.diag(moments) @ A.T
    q = rng.normal(size=4)
    omega = rng.normal(size=3)
    omega *= np.radians(rng.uniform(1.0, 20.0)) / np.linalg.norm(omega)
    return inertia, q / np.linalg.norm(q), omega


def _poses(table: TumblingTable, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Attitude matrices (K, 3, 3), body angular velocities (K, 3) and centres of mass (K, 3) at `times`."""
    quat, omega, p = np.empty(4), np.empty(3), np.empty(3)
    Rs, ws, ps = [], [], []
    for t in times:
        client_pose_into(table, float(t), quat, omega, p)
        Rs.append(_wxyz_matrix(quat))
        ws.append(omega.copy())
        ps.append(p.copy())
    return np.array(Rs), np.array(ws), np.array(ps)


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_the_motion_matches_solve_ivp_and_conserves_energy_and_momentum(seed: int) -> None:
    rng = np.random.default_rng(seed)
    inertia, q0, w0 = _random_body(rng)
    p0, v = rng.normal(size=3), rng.normal(0.0, 0.02, 3)
    table = tumbling_table(inertia, q0, w0, p0, v, 60.0)
    times = np.sort(np.concatenate([[0.0, 60.0], rng.uniform(0.0, 60.0, 40)]))  # between the nodes too
    R, w, p = _poses(table, times)
    R_ref, w_ref, _ = client_poses_np(inertia, _wxyz_matrix(q0), w0, p0, v, times)
    angle = np.linalg.norm(Rotation.from_matrix(np.einsum("kba,kbc->kac", R_ref, R)).as_rotvec(), axis=1)
    assert angle.max() < 1e-8  # [rad]
    assert np.abs(w - w_ref).max() < 1e-9 * np.linalg.norm(w0) + 1e-14
    np.testing.assert_allclose(p, p0 + times[:, None] * v, rtol=0, atol=1e-12)
    energy = 0.5 * np.einsum("ka,ab,kb->k", w, inertia, w)
    momentum = np.einsum("kab,bc,kc->ka", R, inertia, w)  # inertial frame
    assert np.abs(energy / energy[0] - 1.0).max() < 1e-9
    assert np.linalg.norm(momentum - momentum[0], axis=1).max() < 1e-9 * np.linalg.norm(momentum[0])
    assert not np.allclose(w, w[0], atol=1e-6 * np.linalg.norm(w0))  # it nutates: ω moves in the body


def test_a_symmetric_body_follows_its_closed_form() -> None:
    # I = diag(a, a, c): ω3 is constant, (ω1, ω2) turn at λ = (c − a) ω3 / a in the body, and the body
    # turns about the fixed momentum at |L| / a: R(t) = Rot(L̂, |L| t / a) R0 Rot(e3, −λ t).
    a, c = 400.0, 650.0
    inertia = np.diag([a, a, c])
    q0 = np.array([0.9, 0.1, -0.3, 0.2])
    q0 /= np.linalg.norm(q0)
    w0 = np.radians([2.0, -1.0, 4.0])
    table = tumbling_table(inertia, q0, w0, np.zeros(3), np.zeros(3), 90.0)
    times = np.linspace(0.0, 90.0, 31)
    R, w, _ = _poses(table, times)
    R_np, w_np, _ = client_poses_np(inertia, _wxyz_matrix(q0), w0, np.zeros(3), np.zeros(3), times)
    lam = (c - a) * w0[2] / a
    R0 = _wxyz_matrix(q0)
    L = R0 @ inertia @ w0
    for k, t in enumerate(times):
        turn = np.array([[np.cos(lam * t), -np.sin(lam * t)], [np.sin(lam * t), np.cos(lam * t)]])
        np.testing.assert_allclose(w[k, :2], turn @ w0[:2], atol=1e-12)
        assert abs(w[k, 2] - w0[2]) < 1e-14
        closed = (
            Rotation.from_rotvec(L / np.linalg.norm(L) * np.linalg.norm(L) * t / a).as_matrix()
            @ R0
            @ Rotation.from_rotvec([0.0, 0.0, -lam * t]).as_matrix()
        )
        assert np.abs(R[k] - closed).max() < 1e-9
        assert np.abs(R_np[k] - closed).max() < 1e-9 and np.abs(w_np[k] - w[k]).max() < 1e-12


def test_no_point_of_the_client_moves_faster_than_the_bound() -> None:
    rng = np.random.default_rng(8)
    for _ in range(10):
        inertia, q0, w0 = _random_body(rng)
        v = rng.normal(0.0, 0.05, 3)
        table = tumbling_table(inertia, q0, w0, np.zeros(3), v, 30.0)
        times = np.linspace(0.0, 30.0, 3001)
        R, _, p = _poses(table, times)
        body = rng.normal(size=(50, 3))
        radius = float(np.linalg.norm(body, axis=1).max())
        points = p[:, None, :] + np.einsum("kab,mb->kma", R, body)  # (K, M, 3) inertial
        speeds = np.linalg.norm(np.diff(points, axis=0), axis=2) / np.diff(times)[:, None]
        bound = speed_bound(table, radius)
        assert speeds.max() <= bound * (1.0 + 1e-6)
        assert speeds.max() > 0.3 * bound  # not a vacuous bound
