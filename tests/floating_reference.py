"""Reference versions of the free-floating model that only the tests use, in plain numpy.

Inertial-axes momentum matrices, the system's centre of mass, the generalized Jacobian and base poses
as a value type: what the compiled kernels (`spacearm_cli.core.floating`) and the verifier's own model
(`spacearm_cli.core.verify.momentum`) are checked against.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.floating.base_motion import check_mass_inputs
from spacearm_cli.core.floating.mass import MassProperties, _readonly
from spacearm_cli.core.kinematics import fk_frames, position_jacobian
from spacearm_cli.core.types import Chain
from spacearm_cli.core.verify.momentum import _skew, base_twist_np, momentum_base_axes_np, quat_to_matrix


def momentum_base_axes(
    chain: Chain, mass: MassProperties, q: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The verifier's H_b (6, 6), H_bm (6, N) in base axes and p_E (3,), with the compiled FK of q."""
    return momentum_base_axes_np(mass, fk_frames(chain.arrays, q))


base_twist = base_twist_np


@dataclass(frozen=True, slots=True, eq=False)
class BasePose:
    """Pose of the base frame Σ_b in the inertial frame Σ_I.

    Attributes:
        quat: (4,) unit quaternion ``(w, x, y, z)``; ``R(quat)`` rotates base-frame vectors into Σ_I.
            Normalised on construction.
        position: (3,) r_b [m], the base-frame origin in Σ_I.
    """

    quat: FloatArray
    position: FloatArray

    def __post_init__(self) -> None:
        qt = _readonly(self.quat, "quat")
        if qt.shape != (4,):
            raise ValueError(f"quat: expected shape (4,), got {qt.shape}")
        norm = float(np.linalg.norm(qt))
        if not norm > 1e-12:
            raise ValueError("quat: zero quaternion")
        qt /= norm
        rb = _readonly(self.position, "position")
        if rb.shape != (3,):
            raise ValueError(f"position: expected shape (3,), got {rb.shape}")
        qt.setflags(write=False)
        rb.setflags(write=False)
        object.__setattr__(self, "quat", qt)
        object.__setattr__(self, "position", rb)

    @classmethod
    def identity(cls) -> BasePose:
        """The paper's Σ_b(0) = Σ_0: identity attitude at the inertial origin."""
        return cls(np.array([1.0, 0.0, 0.0, 0.0]), np.zeros(3))

    @property
    def rotation(self) -> FloatArray:
        """(3, 3) ``^I R_b``."""
        return quat_to_matrix(self.quat)


def quat_multiply(a: FloatArray, b: FloatArray) -> FloatArray:
    """Hamilton product ``a ⊗ b`` of quaternions ``(w, x, y, z)``: R(a ⊗ b) = R(a) R(b)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


def _rotate6(R_b: FloatArray, H: FloatArray) -> FloatArray:
    out = np.empty_like(H)
    out[:3] = R_b @ H[:3]
    out[3:] = R_b @ H[3:]
    return out


def momentum_matrices(
    chain: Chain, mass: MassProperties, q: FloatArray, R_b: FloatArray, r_b: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Momentum matrices of Eq. 6: ``[P; L] = H_b [v_b; ω_b] + H_bm q̇``, in inertial axes.

    Args:
        chain: the arm (N revolute joints, see `kinematics`).
        mass: mass properties of the base and the N links.
        q: (N,) joint angles [rad].
        R_b: (3, 3) base attitude ``^I R_b`` (base-frame vectors into Σ_I).
        r_b: (3,) base-frame origin in Σ_I [m]. It does not change the result (L is taken about the base
            origin, see the module docstring); it is accepted so that call sites pass the full pose.

    Returns:
        H_b (6, 6) [kg, kg m, kg m²], symmetric positive definite: the locked system's spatial inertia
        about the base origin; H_bm (6, N) [kg m, kg m²]: momentum per joint rate. P [kg m/s] is the total
        linear momentum, L [kg m²/s] the total angular momentum about the base-frame origin.
    """
    q = check_mass_inputs(chain, mass, q)
    R_b = np.asarray(R_b, dtype=np.float64)
    del r_b  # the reference point is the base origin: r_b drops out
    H_b, H_bm, _ = momentum_base_axes(chain, mass, q)
    M = H_b[0, 0]
    H_b = _rotate6(R_b, _rotate6(R_b, H_b).T).T  # blockdiag(R) H blockdiag(R)ᵀ
    H_b = 0.5 * (H_b + H_b.T)
    H_b[:3, :3] = M * np.eye(3)  # invariant under rotation: keep it exact
    return H_b, _rotate6(R_b, H_bm)


def system_com(
    chain: Chain, mass: MassProperties, q: FloatArray, quat: FloatArray, r_b: FloatArray
) -> FloatArray:
    """The whole system's centre of mass (3,) [m] in Σ_I, at configuration q and base pose (quat, r_b)."""
    q = check_mass_inputs(chain, mass, q)
    frames = fk_frames(chain.arrays, q)
    c = frames[:-1, :3, 3] + np.einsum("kab,kb->ka", frames[:-1, :3, :3], mass.link_coms)
    rho = (mass.base_mass * mass.base_com + mass.link_masses @ c) / mass.total_mass
    return quat_to_matrix(quat) @ rho + np.asarray(r_b, dtype=np.float64)


def generalized_jacobian(
    chain: Chain, mass: MassProperties, q: FloatArray, quat: FloatArray, r_b: FloatArray
) -> FloatArray:
    """The generalized Jacobian (3, N) [m/rad]: end-effector inertial velocity per joint rate, base reacting.

    ``J_g = J_m − J_b H_b⁻¹ H_bm`` with ``J_m = R_b J(q)`` the fixed-base position Jacobian in inertial axes
    and ``J_b = [E, −S(R_b p_E)]`` (3, 6) the end-effector velocity per base twist ``[v_b; ω_b]``. `r_b`
    does not change the result (velocities are taken relative to the base origin).
    """
    q = check_mass_inputs(chain, mass, q)
    del r_b
    H_b, H_bm, p_E = momentum_base_axes(chain, mass, q)
    J_m = position_jacobian(chain.arrays, q)
    J_b = np.hstack([np.eye(3), -_skew(p_E)])
    return quat_to_matrix(quat) @ (J_m - J_b @ np.linalg.solve(H_b, H_bm))
