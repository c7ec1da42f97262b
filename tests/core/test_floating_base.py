"""Free-floating base (Eq. 5-7): momentum matrices and the integrated base motion, checked against momentum
computed independently from finite differences of every body's pose (numpy FK from tests.reference, its
own quaternion formula and log map), against the centre of mass staying put, the fixed-base limit and the
generalized Jacobian by finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from spacearm_cli.core.floating.base_motion import integrate_edge
from spacearm_cli.core.floating.bounds import base_arrays
from spacearm_cli.core.floating.mass import MassProperties, plausible_paper_mass_properties
from spacearm_cli.core.floating.momentum import _momentum_base_axes_nb
from spacearm_cli.core.kinematics import position_jacobian
from spacearm_cli.core.types import Chain
from spacearm_cli.core.verify.geometry import frames_np
from spacearm_cli.core.verify.momentum import integrate_edge_np, quat_to_matrix
from tests.floating_reference import (
    BasePose,
    base_twist,
    generalized_jacobian,
    momentum_base_axes,
    momentum_matrices,
    quat_multiply,
    system_com,
)
from tests.reference import PAPER_DH, PAPER_EE, PAPER_Q_START, chains, configurations, ref_frames

SETTINGS = settings(max_examples=25, deadline=None)
IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])
STENCIL = np.array([1.0, -8.0, 0.0, 8.0, -1.0]) / 12.0  # 5-point first derivative, O(h^4)

finite = {"allow_nan": False, "allow_infinity": False}


# --- independent reference ------------------------------------------------------------------------


def ref_rotation(quat: np.ndarray) -> np.ndarray:
    """``(w² − v·v) E + 2 v vᵀ + 2 w S(v)``: a different formula from the module's."""
    quat = quat / np.linalg.norm(quat)
    w, v = quat[0], quat[1:]
    S = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return (w * w - v @ v) * np.eye(3) + 2 * np.outer(v, v) + 2 * w * S


def log_so3(R: np.ndarray) -> np.ndarray:
    """Rotation vector φ with exp(S(φ)) = R, for rotations well below π."""
    cos = np.clip((np.trace(R) - 1) / 2, -1.0, 1.0)
    theta = np.arccos(cos)
    vee = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / 2
    return vee if theta < 1e-8 else vee * theta / np.sin(theta)


def exp_so3(phi: np.ndarray) -> np.ndarray:
    theta = np.linalg.norm(phi)
    S = np.array([[0, -phi[2], phi[1]], [phi[2], 0, -phi[0]], [-phi[1], phi[0], 0]])
    if theta < 1e-12:
        return np.eye(3) + S
    return np.eye(3) + np.sin(theta) / theta * S + (1 - np.cos(theta)) / theta**2 * S @ S


def bodies(chain: Chain, mass: MassProperties, q: np.ndarray, R_b: np.ndarray, r_b: np.ndarray):
    """Centres of mass (N+1, 3), orientations (N+1, 3, 3), masses (N+1,), body-axes inertias (N+1, 3, 3);
    body 0 is the spacecraft. All in the inertial frame."""
    T = ref_frames(chain.dh, chain.ee, q)[:-1]
    coms = [r_b + R_b @ mass.base_com]
    rots = [R_b]
    for k in range(chain.n_joints):
        coms.append(r_b + R_b @ (T[k, :3, 3] + T[k, :3, :3] @ mass.link_coms[k]))
        rots.append(R_b @ T[k, :3, :3])
    m = np.concatenate([[mass.base_mass], mass.link_masses])
    inertia = np.concatenate([mass.base_inertia[None], mass.link_inertias])
    return np.array(coms), np.array(rots), m, inertia


def fd_momentum(
    samples: list, h: float, point: np.ndarray
) -> tuple[np.ndarray, np.ndarray, float, float, float, float]:
    """P and L about `point` from 5 equally spaced `bodies` samples (the middle one is the instant), with
    the honest scales Σ m|v| and Σ (|I ω| + m |c − point| |v|) of the sums that should cancel, and the
    round-off floors of the finite differences (~ 1e-14 of a position or rotation entry, divided by h)."""
    coms = np.array([s[0] for s in samples])  # (5, B, 3)
    rots = np.array([s[1] for s in samples])  # (5, B, 3, 3)
    m, inertia = samples[2][2], samples[2][3]
    v = np.einsum("t,tba->ba", STENCIL, coms) / h
    P = np.zeros(3)
    L = np.zeros(3)
    p_scale = l_scale = p_floor = l_floor = 0.0
    for b in range(len(m)):
        R0 = rots[2, b]
        phi = np.array([log_so3(rots[t, b] @ R0.T) for t in range(5)])
        w = STENCIL @ phi / h  # inertial angular velocity
        Iw = R0 @ inertia[b] @ R0.T @ w
        arm = coms[2, b] - point
        P += m[b] * v[b]
        L += Iw + m[b] * np.cross(arm, v[b])
        p_scale += m[b] * np.linalg.norm(v[b])
        l_scale += np.linalg.norm(Iw) + m[b] * np.linalg.norm(arm) * np.linalg.norm(v[b])
        noise = 1e-14 / h  # [m/s] or [rad/s]
        size = 1.0 + np.linalg.norm(coms[2, b])
        p_floor += m[b] * noise * size
        l_floor += np.linalg.norm(inertia[b]) * noise + m[b] * np.linalg.norm(arm) * noise * size
    return P, L, p_scale, l_scale, p_floor, l_floor


def edge_samples(chain, mass, q0, q1, quats, rbs):
    s = np.linspace(0.0, 1.0, len(quats))
    return [
        bodies(chain, mass, q0 + si * (q1 - q0), ref_rotation(qt), rb)
        for si, qt, rb in zip(s, quats, rbs, strict=True)
    ]


def com(sample) -> np.ndarray:
    return sample[2] @ sample[0] / np.sum(sample[2])


# --- strategies -----------------------------------------------------------------------------------


def spd(draw: st.DrawFn, scale: float) -> np.ndarray:
    A = draw(hnp.arrays(np.float64, (3, 3), elements=st.floats(-1.0, 1.0, **finite)))
    return scale * (A @ A.T + 0.05 * np.eye(3))


@st.composite
def mass_properties(draw: st.DrawFn, n: int) -> MassProperties:
    base_mass = draw(st.floats(1.0, 1000.0, **finite))
    link_masses = draw(hnp.arrays(np.float64, n, elements=st.floats(0.1, 10.0, **finite)))
    return MassProperties(
        base_mass,
        draw(hnp.arrays(np.float64, 3, elements=st.floats(-0.5, 0.5, **finite))),
        spd(draw, base_mass * 0.2),
        link_masses,
        draw(hnp.arrays(np.float64, (n, 3), elements=st.floats(-0.3, 0.3, **finite))),
        np.array([spd(draw, link_masses[i] * 0.02) for i in range(n)]),
    )


@st.composite
def floating_edges(draw: st.DrawFn, max_joints: int = 7):
    chain = draw(chains(1, max_joints))
    n = chain.n_joints
    mass = draw(mass_properties(n))
    q0 = draw(configurations(n))
    dq = draw(hnp.arrays(np.float64, n, elements=st.floats(-0.5, 0.5, **finite)))
    axis = draw(hnp.arrays(np.float64, 3, elements=st.floats(-1.0, 1.0, **finite)))
    quat0 = np.concatenate([[1.0], axis])
    quat0 /= np.linalg.norm(quat0)
    r_b0 = draw(hnp.arrays(np.float64, 3, elements=st.floats(-2.0, 2.0, **finite)))
    return chain, mass, q0, q0 + dq, quat0, r_b0


def paper_chain() -> Chain:
    return Chain.unlimited(PAPER_DH, PAPER_EE)


# --- zero momentum and a fixed centre of mass along integrated edges ---------------------------------


def check_edge_conserves_momentum(chain, mass, q0, q1, quat0, r_b0, steps: int, rtol: float) -> dict:
    quats, rbs = integrate_edge(chain, mass, q0, q1, quat0, r_b0, steps)
    np.testing.assert_allclose(np.linalg.norm(quats, axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose(quats[0], quat0, atol=1e-15)
    np.testing.assert_allclose(rbs[0], r_b0, atol=0)
    samples = edge_samples(chain, mass, q0, q1, quats, rbs)
    h = 1.0 / steps
    worst = {"P": 0.0, "L": 0.0, "com": 0.0}
    for i in range(2, steps - 1, max(1, steps // 16)):
        win = samples[i - 2 : i + 3]
        # L about the inertial origin (the conserved quantity), not about the base.
        P, L, p_scale, l_scale, p_floor, l_floor = fd_momentum(win, h, np.zeros(3))
        assert np.linalg.norm(P) <= rtol * p_scale + p_floor, (i, P, p_scale)
        assert np.linalg.norm(L) <= rtol * l_scale + l_floor, (i, L, l_scale)
        worst["P"] = max(worst["P"], np.linalg.norm(P) / max(p_scale, 1e-300))
        worst["L"] = max(worst["L"], np.linalg.norm(L) / max(l_scale, 1e-300))
    c0 = com(samples[0])
    drift = max(np.linalg.norm(com(s) - c0) for s in samples)
    # The CoM would move by the arm's mass fraction times the EE travel with a fixed base: compare to it.
    arm_travel = max(np.linalg.norm(s[0][1:] - samples[0][0][1:], axis=1).max() for s in samples)
    assert drift <= rtol * arm_travel + 1e-14 * (1.0 + np.linalg.norm(c0)), (drift, arm_travel)
    worst["com"] = drift
    np.testing.assert_allclose(system_com(chain, mass, q1, quats[-1], rbs[-1]), com(samples[-1]), atol=1e-12)
    return worst


def test_paper_edge_conserves_momentum_and_com() -> None:
    mass = plausible_paper_mass_properties(PAPER_DH, PAPER_EE)
    q0 = PAPER_Q_START
    worst = check_edge_conserves_momentum(paper_chain(), mass, q0, q0 + 0.3, IDENTITY, np.zeros(3), 400, 1e-9)
    assert worst["com"] < 1e-12


@SETTINGS
@given(floating_edges())
def test_random_edges_conserve_momentum_and_com(edge) -> None:
    check_edge_conserves_momentum(*edge, steps=200, rtol=1e-6)


# --- the matrices themselves, with non-zero momentum ------------------------------------------------


@SETTINGS
@given(floating_edges(), st.data())
def test_momentum_matrices_match_finite_differences(edge, data: st.DataObject) -> None:
    chain, mass, q0, _, quat0, r_b0 = edge
    n = chain.n_joints
    vec = hnp.arrays(np.float64, 3, elements=st.floats(-1.0, 1.0, **finite))
    v, w = data.draw(vec), data.draw(vec)
    qdot = data.draw(hnp.arrays(np.float64, n, elements=st.floats(-1.0, 1.0, **finite)))
    R0 = ref_rotation(quat0)
    h = 1e-3
    samples = [
        bodies(chain, mass, q0 + t * qdot, exp_so3(w * t) @ R0, r_b0 + v * t) for t in h * np.arange(-2, 3)
    ]
    P, L, p_scale, l_scale, p_floor, l_floor = fd_momentum(samples, h, r_b0)  # L about the base origin
    H_b, H_bm = momentum_matrices(chain, mass, q0, R0, r_b0)
    x = np.concatenate([v, w])
    got = H_b @ x + H_bm @ qdot
    np.testing.assert_allclose(got[:3], P, atol=1e-8 * p_scale + p_floor)
    np.testing.assert_allclose(got[3:], L, atol=1e-8 * l_scale + l_floor)
    # Eq. 7 cancels the momentum exactly.
    np.testing.assert_allclose(
        H_b @ base_twist(H_b, H_bm, qdot) + H_bm @ qdot, 0.0, atol=1e-9 * np.abs(got).max() + 1e-12
    )


@SETTINGS
@given(floating_edges())
def test_H_b_is_symmetric_positive_definite(edge) -> None:
    chain, mass, q0, _, quat0, r_b0 = edge
    R0 = ref_rotation(quat0)
    H_b, H_bm = momentum_matrices(chain, mass, q0, R0, r_b0)
    assert H_b.shape == (6, 6) and H_bm.shape == (6, chain.n_joints)
    np.testing.assert_array_equal(H_b, H_b.T)
    assert np.linalg.eigvalsh(H_b)[0] > 0.0
    np.testing.assert_allclose(H_b[:3, :3], mass.total_mass * np.eye(3), rtol=1e-12)
    # Frame covariance: rotating the base rotates the matrices block by block.
    H_b1, H_bm1 = momentum_matrices(chain, mass, q0, np.eye(3), np.zeros(3))
    B = np.kron(np.eye(2), R0)
    np.testing.assert_allclose(H_b, B @ H_b1 @ B.T, atol=1e-10 * np.abs(H_b).max())
    np.testing.assert_allclose(H_bm, B @ H_bm1, atol=1e-10 * np.abs(H_b).max())


# --- the fixed-base limit ----------------------------------------------------------------------------


def heavier(mass: MassProperties, factor: float) -> MassProperties:
    return MassProperties(
        mass.base_mass * factor,
        mass.base_com,
        mass.base_inertia * factor,
        mass.link_masses,
        mass.link_coms,
        mass.link_inertias,
    )


def pose_change(chain, mass, q0, q1, quat0, r_b0) -> tuple[float, float]:
    quats, rbs = integrate_edge(chain, mass, q0, q1, quat0, r_b0, 50)
    dR = ref_rotation(quats[-1]) @ ref_rotation(quat0).T
    return float(np.linalg.norm(log_so3(dR))), float(np.linalg.norm(rbs[-1] - r_b0))


@SETTINGS
@given(floating_edges())
def test_heavy_base_tends_to_the_fixed_base(edge) -> None:
    chain, mass, q0, q1, quat0, r_b0 = edge
    a6, d6 = pose_change(chain, heavier(mass, 1e6), q0, q1, quat0, r_b0)
    a7, d7 = pose_change(chain, heavier(mass, 1e7), q0, q1, quat0, r_b0)
    # Bounds from the arm's momentum over the edge (≤ Σ (|I_k| + m_k R²) Σ|Δq| with R the farthest any
    # link CoM can be from the base origin) against the heavy base's inertia; and 1/factor shrinking.
    R = (
        np.abs(chain.dh[:, [0, 2]]).sum()
        + np.abs(chain.ee[[0, 2]]).sum()
        + np.abs(mass.link_coms).sum(1).max()
    )
    R += np.linalg.norm(mass.base_com)
    arm_l = np.linalg.norm(mass.link_inertias, axis=(1, 2)).sum() + mass.link_masses.sum() * R**2
    w_per_rate = 10 * arm_l / (1e6 * np.linalg.eigvalsh(mass.base_inertia)[0])  # [rad per rad]
    v_per_rate = 10 * mass.link_masses.sum() * 2 * R / (1e6 * mass.base_mass) + 2 * w_per_rate * R  # [m/rad]
    dq = np.abs(q1 - q0).sum()
    assert a6 <= w_per_rate * dq + 1e-14, (a6, w_per_rate * dq)
    assert d6 <= v_per_rate * dq + 1e-14 * (1 + np.linalg.norm(r_b0)), (d6, v_per_rate * dq)
    # (the displacement's rounding grows with the base's distance from the origin, as in d6's bound)
    assert a7 <= 0.11 * a6 + 1e-15 and d7 <= 0.11 * d6 + 1e-14 * (1 + np.linalg.norm(r_b0))
    J_fixed = ref_rotation(quat0) @ position_jacobian(chain.arrays, q0)
    dev6, dev7 = (
        np.abs(generalized_jacobian(chain, heavier(mass, f), q0, quat0, r_b0) - J_fixed).max()
        for f in (1e6, 1e7)
    )
    assert dev6 <= v_per_rate + w_per_rate * R and dev7 <= 0.11 * dev6 + 1e-15


def test_paper_heavy_base_limit() -> None:
    mass = plausible_paper_mass_properties(PAPER_DH, PAPER_EE)
    q0 = PAPER_Q_START
    a, d = pose_change(paper_chain(), mass, q0, q0 + 0.3, IDENTITY, np.zeros(3))
    a6, d6 = pose_change(paper_chain(), heavier(mass, 1e6), q0, q0 + 0.3, IDENTITY, np.zeros(3))
    assert a > 1e-3 and d > 1e-3  # the plausible 1000 kg base does react visibly
    assert a6 < 2e-6 * a and d6 < 2e-6 * d


# --- the generalized Jacobian ------------------------------------------------------------------------


@SETTINGS
@given(floating_edges())
def test_generalized_jacobian_matches_short_integrated_edges(edge) -> None:
    chain, mass, q0, q1, quat0, r_b0 = edge
    dq = q1 - q0
    eps = 1e-4

    def ee_after(sign: float) -> np.ndarray:
        qe = q0 + sign * eps * dq
        quats, rbs = integrate_edge(chain, mass, q0, qe, quat0, r_b0, 4)
        return rbs[-1] + ref_rotation(quats[-1]) @ ref_frames(chain.dh, chain.ee, qe)[-1, :3, 3]

    plus = ee_after(1.0)
    fd = (plus - ee_after(-1.0)) / (2 * eps)
    floor = 1e-14 * (1.0 + np.linalg.norm(plus)) / eps  # round-off of the difference [m per unit s]
    J = generalized_jacobian(chain, mass, q0, quat0, r_b0)
    assert J.shape == (3, chain.n_joints)
    # The size of the answer: the fixed arm's and the differenced one's (an arm of zero-length links moves
    # its end-effector only through the base, which the fixed-base Jacobian does not see).
    scale = np.abs(position_jacobian(chain.arrays, q0)).max() * np.abs(dq).sum() + np.abs(fd).max()
    np.testing.assert_allclose(J @ dq, fd, atol=1e-6 * scale + floor)


# --- integrator behaviour ----------------------------------------------------------------------------


def test_rk4_converges_at_fourth_order() -> None:
    mass = plausible_paper_mass_properties(PAPER_DH, PAPER_EE)
    q0 = PAPER_Q_START
    q1 = q0 + 1.0  # a long edge, so that the error is well above round-off

    def end(steps: int) -> np.ndarray:
        quats, rbs = integrate_edge(paper_chain(), mass, q0, q1, IDENTITY, np.zeros(3), steps)
        return np.concatenate([quats[-1], rbs[-1]])

    ref = end(256)
    e1 = np.linalg.norm(end(4) - ref)
    e2 = np.linalg.norm(end(8) - ref)
    assert 10.0 < e1 / e2 < 24.0, (e1, e2)


def test_zero_edge_keeps_the_pose() -> None:
    mass = plausible_paper_mass_properties(PAPER_DH, PAPER_EE)
    quat0 = np.array([0.5, 0.5, -0.5, 0.5])
    quats, rbs = integrate_edge(paper_chain(), mass, PAPER_Q_START, PAPER_Q_START, quat0, [1, 2, 3], 3)
    np.testing.assert_allclose(quats, np.tile(quat0, (4, 1)), atol=1e-15)
    np.testing.assert_allclose(rbs, np.tile([1.0, 2.0, 3.0], (4, 1)), atol=1e-15)


def test_edge_is_reversible() -> None:
    # The base motion depends on the path only: going back along the same edge undoes it.
    mass = plausible_paper_mass_properties(PAPER_DH, PAPER_EE)
    q0, q1 = PAPER_Q_START, PAPER_Q_START + 0.3
    quats, rbs = integrate_edge(paper_chain(), mass, q0, q1, IDENTITY, np.zeros(3), 100)
    back_q, back_r = integrate_edge(paper_chain(), mass, q1, q0, quats[-1], rbs[-1], 100)
    np.testing.assert_allclose(back_q[-1], IDENTITY, atol=1e-11)
    np.testing.assert_allclose(back_r[-1], 0.0, atol=1e-11)


def test_quaternion_helpers() -> None:
    rng = np.random.default_rng(0)
    for _ in range(20):
        a, b = rng.normal(size=4), rng.normal(size=4)
        a /= np.linalg.norm(a)
        b /= np.linalg.norm(b)
        np.testing.assert_allclose(quat_to_matrix(a), ref_rotation(a), atol=1e-14)
        np.testing.assert_allclose(
            quat_to_matrix(quat_multiply(a, b)), quat_to_matrix(a) @ quat_to_matrix(b), atol=1e-14
        )
    pose = BasePose([2.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    np.testing.assert_array_equal(pose.quat, IDENTITY)
    np.testing.assert_array_equal(pose.rotation, np.eye(3))
    assert not pose.quat.flags.writeable


# --- the plausible paper values and validation --------------------------------------------------------


def test_plausible_paper_mass_properties() -> None:
    mass = plausible_paper_mass_properties(PAPER_DH, PAPER_EE)
    assert mass.n_links == 7
    np.testing.assert_allclose(mass.link_masses, [8.6, 8.6, 7.6, 8.6, 8.6, 8.0, 6.0], rtol=1e-12)
    assert mass.total_mass == pytest.approx(1056.0)
    np.testing.assert_allclose(np.diag(mass.base_inertia), 2000.0 / 3.0)
    np.testing.assert_array_equal(mass.base_com, 0.0)
    # Centres of mass at mid-link: frame k's CoM is half way to joint k+1 (or the end-effector).
    T = ref_frames(PAPER_DH, PAPER_EE, PAPER_Q_START)
    mid = 0.5 * (T[:-1, :3, 3] + T[1:, :3, 3])
    coms = T[:-1, :3, 3] + np.einsum("kab,kb->ka", T[:-1, :3, :3], mass.link_coms)
    np.testing.assert_allclose(coms, mid, atol=1e-12)
    for arr in (mass.base_com, mass.base_inertia, mass.link_masses, mass.link_coms, mass.link_inertias):
        assert not arr.flags.writeable


def _valid(**over):
    n = 3
    kw = {
        "base_mass": 100.0,
        "base_com": np.zeros(3),
        "base_inertia": np.eye(3) * 10,
        "link_masses": np.ones(n),
        "link_coms": np.zeros((n, 3)),
        "link_inertias": np.tile(np.eye(3) * 0.1, (n, 1, 1)),
    }
    kw.update(over)
    return MassProperties(**kw)


def test_validation_errors_name_the_offender() -> None:
    _valid()
    with pytest.raises(ValueError, match="base mass"):
        _valid(base_mass=-1.0)
    with pytest.raises(ValueError, match="link 2 mass"):
        _valid(link_masses=np.array([1.0, -1.0, 1.0]))
    with pytest.raises(ValueError, match="link 3 mass"):
        _valid(link_masses=np.array([1.0, 1.0, 0.0]))
    asym = np.tile(np.eye(3) * 0.1, (3, 1, 1))
    asym[1, 0, 1] = 0.05
    with pytest.raises(ValueError, match="link 2 inertia is not symmetric"):
        _valid(link_inertias=asym)
    not_pd = np.tile(np.eye(3) * 0.1, (3, 1, 1))
    not_pd[2] = np.diag([0.1, 0.1, -0.1])
    with pytest.raises(ValueError, match="link 3 inertia is not positive definite"):
        _valid(link_inertias=not_pd)
    with pytest.raises(ValueError, match="base inertia is not positive definite"):
        _valid(base_inertia=np.diag([1.0, 1.0, 0.0]))
    with pytest.raises(ValueError, match="link_coms has 2 rows but link_masses has 3 links"):
        _valid(link_coms=np.zeros((2, 3)))
    with pytest.raises(ValueError, match="link_inertias has 4 matrices"):
        _valid(link_inertias=np.tile(np.eye(3), (4, 1, 1)))
    with pytest.raises(ValueError, match="base_com"):
        _valid(base_com=np.zeros(2))
    with pytest.raises(ValueError, match="non-finite"):
        _valid(link_coms=np.full((3, 3), np.nan))
    with pytest.raises(ValueError, match="3 links but the chain has 7 joints"):
        momentum_matrices(paper_chain(), _valid(), PAPER_Q_START, np.eye(3), np.zeros(3))
    with pytest.raises(ValueError, match="steps"):
        integrate_edge(
            paper_chain(),
            plausible_paper_mass_properties(PAPER_DH, PAPER_EE),
            PAPER_Q_START,
            PAPER_Q_START,
            IDENTITY,
            np.zeros(3),
            0,
        )


@SETTINGS
@given(floating_edges())
def test_compiled_kernels_match_the_numpy_path(edge) -> None:
    chain, mass, q0, q1, quat0, r_b0 = edge
    n = chain.n_joints
    H_b, H_bm = np.empty((6, 6)), np.empty((6, n))
    _momentum_base_axes_nb(chain.arrays, base_arrays(mass, chain.arrays, q0, 7), q0, H_b, H_bm)
    H_b_np, H_bm_np, _ = momentum_base_axes(chain, mass, q0)
    np.testing.assert_allclose(H_b, H_b_np, atol=1e-12 * np.abs(H_b_np).max())
    np.testing.assert_allclose(H_bm, H_bm_np, atol=1e-12 * np.abs(H_b_np).max())
    quats, rbs = integrate_edge(chain, mass, q0, q1, quat0, r_b0, 7)
    fk = frames_np
    quats_np, rbs_np, _ = integrate_edge_np(chain, mass, q0, q1, quat0, r_b0, 7, fk)
    np.testing.assert_allclose(quats, quats_np, atol=1e-12)
    np.testing.assert_allclose(rbs, rbs_np, atol=1e-12 * (1 + np.abs(r_b0).max()))
