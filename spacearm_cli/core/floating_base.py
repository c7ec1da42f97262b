"""Free-floating base: momentum matrices, the base's reaction to joint motion, and its integration.

The paper's Eq. 5-7 and 13-14 (Xie et al. 2020): with no external force or torque and zero initial
momentum, a motion of the arm's joints makes the spacecraft translate and turn so that the system's total
linear and angular momentum stay zero.

Frames and conventions
----------------------
- Σ_I, the inertial frame. The paper puts it at the spacecraft's centre of mass at t = 0 with the base
  frame coinciding with it (Σ_b(0) = Σ_0), i.e. identity attitude and ``r_b = 0`` when ``c_b = 0``.
- Σ_b, the base frame: the frame where the arm's DH chain starts (the DH "frame 0"). Its pose in Σ_I is
  ``(R_b, r_b)``: a point with base-frame coordinates ``x`` is at ``R_b x + r_b`` in Σ_I.
- Attitude as a unit quaternion ``(w, x, y, z)`` (scalar first, Hamilton product): ``R_b = R(quat)``
  rotates base-frame vectors into the inertial frame (``v_I = R_b v_b``); it is ``^I R_b``.
- Bodies: body 0 is the spacecraft (mass ``m_b``, centre of mass ``c_b`` in Σ_b, inertia ``I_b`` about
  its centre of mass in Σ_b axes); body k = 1..N is link k, rigidly attached to DH frame k (the link
  between joint k and joint k+1; link N ends at the end-effector), with mass ``m_k``, centre of mass
  ``r_k`` in frame k and inertia ``I_k`` about it in frame-k axes.
- Base twist ``x_dot_b = [v_b; ω_b]`` (6,): ``v_b`` the velocity of the base-frame *origin* and ``ω_b``
  the base's angular velocity, both in inertial coordinates [m/s, rad/s]. Joint rates ``q̇`` (N,) [rad/s].
- Momentum reference point: the angular momentum ``L`` in ``[P; L]`` is taken about the **base-frame
  origin** ``r_b`` (a moving point), in inertial axes. Then H_b is the spatial inertia of the system locked
  rigid at its current configuration, which is symmetric positive definite, and Eq. 7 holds as written:
  with P = 0 the angular momentum is the same about every point (``L_A = L_O − r_A × P``), so
  ``[P; L_{r_b}] = 0`` is exactly the paper's zero linear and angular momentum condition about the inertial
  origin (or about the system's centre of mass).

Derivation (Eq. 6)
------------------
With ``ρ_k = R_b c_k`` the offset (inertial axes) of body k's centre of mass from the base origin, where
``c_k = p_k + R_k r_k`` (frame k's pose ``(R_k, p_k)`` in Σ_b from forward kinematics) and ``c_0 = c_b``:
body k's centre of mass moves at ``v_k = v_b + ω_b × ρ_k + Σ_{j<=k} ẑ_j × (ρ_k − π_j) q̇_j`` and turns at
``ω_k = ω_b + Σ_{j<=k} ẑ_j q̇_j``, with ``ẑ_j = R_b z_j`` and ``π_j = R_b p_j`` joint j's axis and origin.
Summing ``P = Σ m_k v_k`` and ``L = Σ (Ĩ_k ω_k + m_k ρ_k × v_k)`` (``Ĩ_k`` body k's inertia in inertial
axes) and collecting the terms in ``[v_b; ω_b]`` and ``q̇`` gives, with ``M`` the total mass,
``ρ_G = Σ m_k ρ_k / M`` and ``S(x)`` the cross-product matrix::

    H_b = [[ M E,        −M S(ρ_G)                            ],
           [ M S(ρ_G),   Σ_k (Ĩ_k + m_k S(ρ_k)ᵀ S(ρ_k))       ]]              (6, 6)

    H_bm[:, j] = [ ẑ_j × (C_j − M_j π_j) ;  J_j ẑ_j − C_j × (ẑ_j × π_j) ]    (6,) per joint j

where ``M_j``, ``C_j = Σ_{k>=j} m_k ρ_k`` and ``J_j = Σ_{k>=j} (Ĩ_k + m_k S(ρ_k)ᵀ S(ρ_k))`` are summed over
the links outboard of joint j (links j..N, which joint j carries). The base position ``r_b`` does not enter.
Every term is ``R_b`` times its base-axes counterpart, so the matrices are computed in Σ_b axes and rotated.

Eq. 7 then gives the base twist ``x_dot_b = −H_b⁻¹ H_bm q̇``. Along a straight joint-space edge
``q(s) = q0 + s (q1 − q0)`` the base twist per unit s is a function of s alone in base axes, so the base
pose obeys ``d quat/ds = ½ quat ⊗ (0, ω_b^b(s))`` and ``d r_b/ds = R(quat) v_b^b(s)``, integrated here by
the classical fixed-step RK4 (quaternion renormalised after each step). The base placement of Eq. 13-14
(obstacles fixed in Σ_I, arm placed by the base pose) uses the integrated ``(quat, r_b)``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba import njit

from spacearm_cli.core.kinematics import (
    fk_frames,
    joint_positions_batch,
    position_jacobian,
    position_jacobian_into,
)
from spacearm_cli.core.types import FloatArray

__all__ = [
    "IDENTITY_POSE",
    "BasePose",
    "MassProperties",
    "attitude_change",
    "base_edge_into",
    "base_twist",
    "generalized_jacobian",
    "integrate_edge",
    "integrate_edge_np",
    "mass_arrays",
    "momentum_matrices",
    "obstacles_in_base_into",
    "path_base_motion",
    "place_points_into",
    "placed_joint_positions",
    "plausible_paper_mass_properties",
    "quat_multiply",
    "quat_to_matrix",
    "reaction_null_space_step_into",
    "roll_pitch_yaw",
    "slender_link_mass_properties",
    "system_com",
    "to_base_into",
]

_SYM_RTOL = 1e-9  # relative asymmetry tolerated in an inertia matrix (round-off of a user's numbers)


# --- value types ---------------------------------------------------------------------------------


def _readonly(a: object, name: str) -> FloatArray:
    try:
        arr = np.array(a, dtype=np.float64, order="C", copy=True)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: not an array of numbers ({exc})") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains non-finite values")
    return arr


def _check_inertia(inertia: FloatArray, what: str) -> FloatArray:
    """Check one (3, 3) inertia matrix is symmetric positive definite; return it exactly symmetrised."""
    scale = float(np.max(np.abs(inertia)))
    if np.max(np.abs(inertia - inertia.T)) > _SYM_RTOL * max(scale, 1e-300):
        raise ValueError(f"{what} inertia is not symmetric: {inertia.tolist()}")
    sym = 0.5 * (inertia + inertia.T)
    lam = np.linalg.eigvalsh(sym)
    if not lam[0] > 0.0:
        raise ValueError(
            f"{what} inertia is not positive definite (eigenvalues {lam.tolist()} kg m²): {inertia.tolist()}"
        )
    return sym


@dataclass(frozen=True, slots=True, eq=False)
class MassProperties:
    """Mass properties of the spacecraft (the base) and of the arm's N links, SI units.

    Attributes:
        base_mass: m_b [kg], the spacecraft's mass (without the arm).
        base_com: (3,) c_b [m], the spacecraft's centre of mass in the base frame Σ_b (the frame where
            the DH chain starts). For the paper's arm the DH base frame is at the spacecraft's centre of
            mass, so c_b = 0.
        base_inertia: (3, 3) I_b [kg m²], about the spacecraft's centre of mass, in Σ_b axes.
        link_masses: (N,) m_i [kg]; link i is rigidly attached to DH frame i (joint i to joint i+1, link N
            ends at the end-effector).
        link_coms: (N, 3) r_i [m], link i's centre of mass in frame i.
        link_inertias: (N, 3, 3) I_i [kg m²], link i's inertia about its centre of mass in frame-i axes.

    Masses must be positive and inertias symmetric positive definite (checked; messages number links
    from 1 as the paper does). The triangle inequality of principal moments is not enforced.
    """

    base_mass: float
    base_com: FloatArray
    base_inertia: FloatArray
    link_masses: FloatArray
    link_coms: FloatArray
    link_inertias: FloatArray

    def __post_init__(self) -> None:
        try:
            mb = float(self.base_mass)
        except (TypeError, ValueError):
            raise ValueError(f"base mass must be a number, got {self.base_mass!r}") from None
        if not (np.isfinite(mb) and mb > 0.0):
            raise ValueError(f"base mass must be positive and finite, got {mb} kg")
        cb = _readonly(self.base_com, "base_com")
        if cb.shape != (3,):
            raise ValueError(f"base_com: expected shape (3,), got {cb.shape}")
        Ib = _readonly(self.base_inertia, "base_inertia")
        if Ib.shape != (3, 3):
            raise ValueError(f"base_inertia: expected shape (3, 3), got {Ib.shape}")
        Ib = _check_inertia(Ib, "base")

        m = _readonly(self.link_masses, "link_masses")
        if m.ndim != 1 or m.shape[0] < 1:
            raise ValueError(f"link_masses: expected shape (N,) with N >= 1, got {m.shape}")
        n = m.shape[0]
        for i in range(n):
            if not m[i] > 0.0:
                raise ValueError(f"link {i + 1} mass must be positive, got {m[i]} kg")
        r = _readonly(self.link_coms, "link_coms")
        if r.ndim != 2 or r.shape[1] != 3:
            raise ValueError(f"link_coms: expected shape (N, 3), got {r.shape}")
        if r.shape[0] != n:
            raise ValueError(f"link_coms has {r.shape[0]} rows but link_masses has {n} links")
        inertia = _readonly(self.link_inertias, "link_inertias")
        if inertia.ndim != 3 or inertia.shape[1:] != (3, 3):
            raise ValueError(f"link_inertias: expected shape (N, 3, 3), got {inertia.shape}")
        if inertia.shape[0] != n:
            raise ValueError(f"link_inertias has {inertia.shape[0]} matrices but link_masses has {n} links")
        for i in range(n):
            inertia[i] = _check_inertia(inertia[i], f"link {i + 1}")

        for arr in (cb, Ib, m, r, inertia):
            arr.setflags(write=False)
        object.__setattr__(self, "base_mass", mb)
        object.__setattr__(self, "base_com", cb)
        object.__setattr__(self, "base_inertia", Ib)
        object.__setattr__(self, "link_masses", m)
        object.__setattr__(self, "link_coms", r)
        object.__setattr__(self, "link_inertias", inertia)

    @property
    def n_links(self) -> int:
        """Number of links N."""
        return int(self.link_masses.shape[0])

    @property
    def total_mass(self) -> float:
        """m_b + Σ m_i [kg]."""
        return float(self.base_mass + np.sum(self.link_masses))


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


# --- quaternions ---------------------------------------------------------------------------------


def quat_to_matrix(quat: FloatArray) -> FloatArray:
    """Rotation matrix (3, 3) of a quaternion ``(w, x, y, z)`` (normalised here): ``v_I = R v_b``."""
    w, x, y, z = np.asarray(quat, dtype=np.float64) / np.linalg.norm(quat)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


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


def _quat_rate(quat: FloatArray, w_body: FloatArray) -> FloatArray:
    """``d quat/dt = ½ quat ⊗ (0, ω^b)`` with ω^b the angular velocity in base-frame axes."""
    qw, qx, qy, qz = quat
    wx, wy, wz = w_body
    return 0.5 * np.array(
        [
            -qx * wx - qy * wy - qz * wz,
            qw * wx + qy * wz - qz * wy,
            qw * wy - qx * wz + qz * wx,
            qw * wz + qx * wy - qy * wx,
        ]
    )


# --- momentum (Eq. 6-7) ---------------------------------------------------------------------------


def _skew(x: FloatArray) -> FloatArray:
    return np.array([[0.0, -x[2], x[1]], [x[2], 0.0, -x[0]], [-x[1], x[0], 0.0]])


def _parallel_axis(m: FloatArray, c: FloatArray) -> FloatArray:
    """``m S(c)ᵀ S(c) = m (|c|² E − c cᵀ)`` broadcast over leading axes: (..., 3, 3)."""
    cc = np.einsum("...a,...b->...ab", c, c)
    return m[..., None, None] * (np.einsum("...a,...a->...", c, c)[..., None, None] * np.eye(3) - cc)


def _check_inputs(
    dh: FloatArray, ee: FloatArray, mass: MassProperties, q: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    dh = np.ascontiguousarray(dh, dtype=np.float64)
    ee = np.ascontiguousarray(ee, dtype=np.float64)
    q = np.ascontiguousarray(q, dtype=np.float64)
    n = dh.shape[0]
    if mass.n_links != n:
        raise ValueError(f"mass properties describe {mass.n_links} links but the chain has {n} joints")
    if q.shape != (n,):
        raise ValueError(f"q: expected shape ({n},), got {q.shape}")
    return dh, ee, q


def _momentum_base_axes(
    dh: FloatArray, ee: FloatArray, mass: MassProperties, q: FloatArray, frames: FloatArray | None = None
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """H_b (6,6), H_bm (6,N) in base-frame axes (Eq. 6, derivation in the module docstring), and p_E (3,).

    `frames` (N+1, 4, 4): FK of q if the caller has it (the verifier passes its own numpy FK).
    """
    if frames is None:
        frames = fk_frames(dh, ee, q)
    R = frames[:-1, :3, :3]  # (N, 3, 3) ^b R_k
    p = frames[:-1, :3, 3]  # (N, 3) joint k's origin in Σ_b
    z = R[:, :, 2]  # (N, 3) joint k's axis in Σ_b
    m = mass.link_masses
    c = p + np.einsum("kab,kb->ka", R, mass.link_coms)  # link centres of mass in Σ_b
    # Each link's inertia about the base origin, in base axes: R I Rᵀ + m S(c)ᵀ S(c).
    J = R @ mass.link_inertias @ np.swapaxes(R, 1, 2) + _parallel_axis(m, c)
    # Suffix sums over the links outboard of joint j (links j..N).
    Msuf = np.cumsum(m[::-1])[::-1]
    Csuf = np.cumsum((m[:, None] * c)[::-1], axis=0)[::-1]
    Jsuf = np.cumsum(J[::-1], axis=0)[::-1]

    mb = mass.base_mass
    cb = mass.base_com
    M = mb + Msuf[0]
    rho_G = (mb * cb + Csuf[0]) / M
    Hw = mass.base_inertia + mb * (np.dot(cb, cb) * np.eye(3) - np.outer(cb, cb)) + Jsuf[0]
    S = _skew(rho_G)
    H_b = np.empty((6, 6))
    H_b[:3, :3] = M * np.eye(3)
    H_b[:3, 3:] = -M * S
    H_b[3:, :3] = M * S
    H_b[3:, 3:] = Hw

    n = dh.shape[0]
    H_bm = np.empty((6, n))
    H_bm[:3] = np.cross(z, Csuf - Msuf[:, None] * p).T
    H_bm[3:] = (np.einsum("kab,kb->ka", Jsuf, z) - np.cross(Csuf, np.cross(z, p))).T
    return H_b, H_bm, frames[-1, :3, 3].copy()


def _rotate6(R_b: FloatArray, H: FloatArray) -> FloatArray:
    out = np.empty_like(H)
    out[:3] = R_b @ H[:3]
    out[3:] = R_b @ H[3:]
    return out


def momentum_matrices(
    dh: FloatArray, ee: FloatArray, mass: MassProperties, q: FloatArray, R_b: FloatArray, r_b: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Momentum matrices of Eq. 6: ``[P; L] = H_b [v_b; ω_b] + H_bm q̇``, in inertial axes.

    Args:
        dh: (N, 4) modified-DH rows; ee: (4,) end-effector row (see `kinematics`).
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
    dh, ee, q = _check_inputs(dh, ee, mass, q)
    R_b = np.asarray(R_b, dtype=np.float64)
    del r_b  # the reference point is the base origin: r_b drops out
    H_b, H_bm, _ = _momentum_base_axes(dh, ee, mass, q)
    M = H_b[0, 0]
    H_b = _rotate6(R_b, _rotate6(R_b, H_b).T).T  # blockdiag(R) H blockdiag(R)ᵀ
    H_b = 0.5 * (H_b + H_b.T)
    H_b[:3, :3] = M * np.eye(3)  # invariant under rotation: keep it exact
    return H_b, _rotate6(R_b, H_bm)


def base_twist(H_b: FloatArray, H_bm: FloatArray, qdot: FloatArray) -> FloatArray:
    """Eq. 7, zero initial momentum: ``[v_b; ω_b] = −H_b⁻¹ H_bm q̇`` (6,) [m/s, rad/s], in the axes of H."""
    return np.asarray(-np.linalg.solve(H_b, H_bm @ np.asarray(qdot, dtype=np.float64)), dtype=np.float64)


def system_com(
    dh: FloatArray, ee: FloatArray, mass: MassProperties, q: FloatArray, quat: FloatArray, r_b: FloatArray
) -> FloatArray:
    """The whole system's centre of mass (3,) [m] in Σ_I, at configuration q and base pose (quat, r_b)."""
    dh, ee, q = _check_inputs(dh, ee, mass, q)
    frames = fk_frames(dh, ee, q)
    c = frames[:-1, :3, 3] + np.einsum("kab,kb->ka", frames[:-1, :3, :3], mass.link_coms)
    rho = (mass.base_mass * mass.base_com + mass.link_masses @ c) / mass.total_mass
    return quat_to_matrix(quat) @ rho + np.asarray(r_b, dtype=np.float64)


# --- integration along an edge ---------------------------------------------------------------------


def integrate_edge(
    dh: FloatArray,
    ee: FloatArray,
    mass: MassProperties,
    q0: FloatArray,
    q1: FloatArray,
    quat0: FloatArray,
    r_b0: FloatArray,
    steps: int,
) -> tuple[FloatArray, FloatArray]:
    """Base pose along the straight joint-space edge ``q(s) = q0 + s (q1 − q0)``, s in [0, 1] (Eq. 7).

    The motion is free-floating with zero momentum, so the base pose depends only on the path, not on the
    speed: s is used as time (``q̇ = q1 − q0``). Classical RK4 with `steps` equal steps on the quaternion
    (renormalised after every step) and on the position; the global error is O(steps⁻⁴).

    Args:
        dh, ee, mass: the arm and its mass properties.
        q0, q1: (N,) the edge's ends [rad].
        quat0: (4,) base attitude at s = 0, ``(w, x, y, z)``, base-to-inertial.
        r_b0: (3,) base-frame origin at s = 0 in Σ_I [m].
        steps: number of RK4 steps (>= 1).

    Returns:
        quat (steps+1, 4) unit quaternions and r_b (steps+1, 3) [m] at ``s = k / steps``, k = 0..steps.
    """
    dh, ee, q0 = _check_inputs(dh, ee, mass, q0)
    q1 = np.asarray(q1, dtype=np.float64)
    if q1.shape != q0.shape:
        raise ValueError(f"q1: expected shape {q0.shape}, got {q1.shape}")
    steps = int(steps)
    if steps < 1:
        raise ValueError(f"steps must be >= 1, got {steps}")
    quat = np.asarray(quat0, dtype=np.float64).copy()
    if quat.shape != (4,) or not np.linalg.norm(quat) > 1e-12:
        raise ValueError(f"quat0: expected a non-zero (4,) quaternion, got {quat0!r}")
    quat /= np.linalg.norm(quat)
    r = np.asarray(r_b0, dtype=np.float64).copy()
    if r.shape != (3,):
        raise ValueError(f"r_b0: expected shape (3,), got {r.shape}")

    quats = np.empty((steps + 1, 4))
    pos = np.empty((steps + 1, 3))
    _integrate_edge_nb(
        dh,
        ee,
        mass.link_masses,
        mass.link_coms,
        mass.link_inertias,
        mass.base_mass,
        mass.base_com,
        mass.base_inertia,
        q0,
        np.ascontiguousarray(q1 - q0),
        quat,
        r,
        steps,
        quats,
        pos,
    )
    return quats, pos


def integrate_edge_np(
    dh: FloatArray,
    ee: FloatArray,
    mass: MassProperties,
    q0: FloatArray,
    q1: FloatArray,
    quat: FloatArray,
    r: FloatArray,
    steps: int,
    frames_fn: Callable[[FloatArray, FloatArray, FloatArray], FloatArray] | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Plain-numpy `integrate_edge` (same RK4): the compiled kernel's reference and the verifier's.

    `frames_fn(dh, ee, q)` -> (N+1, 4, 4) replaces the compiled FK (the verifier passes its own).
    Returns quats (steps+1, 4), r_b (steps+1, 3) at s = k/steps, and the base twist per unit s in base
    axes at those parameters, (steps+1, 6) [m, rad].
    """
    dq = q1 - q0
    # Base twist per unit s in base axes at the RK4 nodes s = k h / 2 (it depends on q(s) only).
    nodes = 2 * steps + 1
    twist = np.empty((nodes, 6))
    for k in range(nodes):
        qk = q0 + (k / (nodes - 1)) * dq
        frames = None if frames_fn is None else frames_fn(dh, ee, qk)
        H_b, H_bm, _ = _momentum_base_axes(dh, ee, mass, qk, frames)
        twist[k] = base_twist(H_b, H_bm, dq)

    quats = np.empty((steps + 1, 4))
    pos = np.empty((steps + 1, 3))
    quats[0] = quat
    pos[0] = r
    h = 1.0 / steps

    def rate(qt: FloatArray, tw: FloatArray) -> tuple[FloatArray, FloatArray]:
        return _quat_rate(qt, tw[3:]), quat_to_matrix(qt) @ tw[:3]

    for k in range(steps):
        t0, tm, t1 = twist[2 * k], twist[2 * k + 1], twist[2 * k + 2]
        k1q, k1r = rate(quat, t0)
        k2q, k2r = rate(quat + 0.5 * h * k1q, tm)
        k3q, k3r = rate(quat + 0.5 * h * k2q, tm)
        k4q, k4r = rate(quat + h * k3q, t1)
        quat = quat + (h / 6.0) * (k1q + 2 * k2q + 2 * k3q + k4q)
        quat /= np.linalg.norm(quat)
        r = r + (h / 6.0) * (k1r + 2 * k2r + 2 * k3r + k4r)
        quats[k + 1] = quat
        pos[k + 1] = r
    return quats, pos, twist[::2].copy()


def generalized_jacobian(
    dh: FloatArray, ee: FloatArray, mass: MassProperties, q: FloatArray, quat: FloatArray, r_b: FloatArray
) -> FloatArray:
    """The generalized Jacobian (3, N) [m/rad]: end-effector inertial velocity per joint rate, base reacting.

    ``J_g = J_m − J_b H_b⁻¹ H_bm`` with ``J_m = R_b J(q)`` the fixed-base position Jacobian in inertial axes
    and ``J_b = [E, −S(R_b p_E)]`` (3, 6) the end-effector velocity per base twist ``[v_b; ω_b]``. `r_b`
    does not change the result (velocities are taken relative to the base origin).
    """
    dh, ee, q = _check_inputs(dh, ee, mass, q)
    del r_b
    H_b, H_bm, p_E = _momentum_base_axes(dh, ee, mass, q)
    J_m = position_jacobian(dh, ee, q)
    J_b = np.hstack([np.eye(3), -_skew(p_E)])
    return quat_to_matrix(quat) @ (J_m - J_b @ np.linalg.solve(H_b, H_bm))


# --- reading base poses -------------------------------------------------------------------------------


def placed_joint_positions(dh: FloatArray, ee: FloatArray, Q: FloatArray, poses: FloatArray) -> FloatArray:
    """Joint positions and end-effector of K configurations Q (K, N) [rad] in Σ_I, each placed by its
    base pose (K, 7): (K, N+1, 3) [m]."""
    P = joint_positions_batch(dh, ee, np.ascontiguousarray(Q, dtype=np.float64))
    out = np.empty_like(P)
    for k in range(P.shape[0]):
        place_points_into(np.ascontiguousarray(poses[k], dtype=np.float64), P[k], out[k])
    return out


def attitude_change(quat: FloatArray) -> float:
    """Rotation angle [rad] of an attitude quaternion (w, x, y, z) from the identity, in [0, π]."""
    q = np.asarray(quat, dtype=np.float64)
    return float(2.0 * np.arctan2(np.linalg.norm(q[1:4]), abs(q[0])))


def roll_pitch_yaw(quats: FloatArray) -> FloatArray:
    """Z-Y-X (yaw, pitch, roll) Euler angles of attitude quaternions (K, 4): (K, 3) ``[roll, pitch, yaw]``
    [rad], ``R = R_z(yaw) R_y(pitch) R_x(roll)`` (for plots and files; the code keeps quaternions)."""
    w, x, y, z = (np.atleast_2d(quats) / np.linalg.norm(np.atleast_2d(quats), axis=1, keepdims=True)).T
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=1)


def path_base_motion(
    dh: FloatArray, ee: FloatArray, mass: MassProperties, Q: FloatArray, poses: FloatArray, steps: int = 16
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The base pose along a path, integrated edge by edge from each node's stored pose (for figures).

    Returns the path parameter (E·steps + 1,) (edge k spans [k, k+1]), quaternions (…, 4) and base
    positions (…, 3) [m].
    """
    t = [np.zeros(1)]
    quats = [poses[:1, :4]]
    pos = [poses[:1, 4:]]
    for k in range(Q.shape[0] - 1):
        qk, pk = integrate_edge(dh, ee, mass, Q[k], Q[k + 1], poses[k, :4], poses[k, 4:], steps)
        t.append(k + np.arange(1, steps + 1) / steps)
        quats.append(qk[1:])
        pos.append(pk[1:])
    return np.concatenate(t), np.concatenate(quats), np.concatenate(pos)


# --- mass properties for the paper's arm --------------------------------------------------------------


def slender_link_mass_properties(
    dh: FloatArray,
    ee: FloatArray,
    *,
    base_mass: float,
    base_com: FloatArray,
    base_inertia: FloatArray,
    linear_density: float = 20.0,
    radius: float = 0.05,
) -> MassProperties:
    """Links modelled as uniform solid cylinders along their segments (joint i to joint i+1).

    Link i's segment in frame i is the offset to frame i+1's origin, ``(a_i, −d_{i+1} sin α_i,
    d_{i+1} cos α_i)`` from DH row i+1 (the end-effector row for link N); it does not depend on q. Mass
    ``linear_density · L`` [kg/m · m] with L the segment length, floored at ``linear_density · 2 radius``
    so that a zero-length link (a joint housing) still has mass; centre of mass at mid-segment; inertia of
    a solid cylinder of that radius: ``m ρ²/2`` about its axis, ``m (3 ρ² + L²)/12`` across it.
    """
    dh = np.asarray(dh, dtype=np.float64)
    ee = np.asarray(ee, dtype=np.float64)
    rows = np.vstack([dh[1:], ee[None, :]])
    seg = np.stack([rows[:, 0], -rows[:, 2] * np.sin(rows[:, 1]), rows[:, 2] * np.cos(rows[:, 1])], axis=1)
    length = np.linalg.norm(seg, axis=1)
    m = linear_density * np.maximum(length, 2.0 * radius)
    coms = 0.5 * seg
    inertias = np.empty((dh.shape[0], 3, 3))
    for i in range(dh.shape[0]):
        i_axial = 0.5 * m[i] * radius**2
        i_trans = m[i] * (3.0 * radius**2 + length[i] ** 2) / 12.0
        u = seg[i] / length[i] if length[i] > 0 else np.array([0.0, 0.0, 1.0])
        inertias[i] = i_trans * (np.eye(3) - np.outer(u, u)) + i_axial * np.outer(u, u)
    return MassProperties(base_mass, base_com, base_inertia, m, coms, inertias)


def plausible_paper_mass_properties(dh: FloatArray, ee: FloatArray) -> MassProperties:
    """Documented, plausible mass properties for the paper's 7-link arm (its Table 2 is missing).

    - Spacecraft: 1000 kg (a small servicing spacecraft), modelled as a uniform 2 m cube, so
      ``I = m (2² + 2²)/12 = 666.7 kg m²`` about each axis; its centre of mass at the DH base frame's origin
      (c_b = 0), because the paper's inertial frame is at the spacecraft's centre of mass and the first DH
      row's d = 0.70 m is the offset from it to joint 1 (that mast is counted as part of the spacecraft).
    - Links: uniform solid cylinders of radius 0.05 m along each link's segment at 20 kg/m (a light
      aluminium/CFRP boom with actuators, ~11 kg per metre of tube plus the joints), giving link lengths
      0.43, 0.43, 0.38, 0.43, 0.43, 0.40, 0.30 m and masses 8.6, 8.6, 7.6, 8.6, 8.6, 8.0, 6.0 kg (56 kg in
      all, 5.6 % of the spacecraft: a typical small-servicer ratio); centre of mass at mid-link; inertia
      ``m ρ²/2`` axial and ``m (3ρ² + L²)/12`` transverse (see `slender_link_mass_properties`).

    `dh`, `ee`: the paper's Table 1 (modified-DH rows and the end-effector row, radians).
    """
    side = 2.0  # [m], the cube's edge
    base_mass = 1000.0  # [kg]
    base_inertia = base_mass * (side**2 + side**2) / 12.0 * np.eye(3)
    return slender_link_mass_properties(
        dh, ee, base_mass=base_mass, base_com=np.zeros(3), base_inertia=base_inertia
    )


# --- compiled kernels (same equations as `_momentum_base_axes` / `integrate_edge`, plain arrays) ---------
# numba's `@` and np.linalg need scipy's BLAS, which is not a dependency: small products are written out.


@njit(cache=True)
def _momentum_base_axes_nb(
    dh: FloatArray,
    ee: FloatArray,
    link_m: FloatArray,
    link_r: FloatArray,
    link_I: FloatArray,
    mb: float,
    cb: FloatArray,
    Ib: FloatArray,
    q: FloatArray,
    H_b: FloatArray,
    H_bm: FloatArray,
) -> None:
    """Write H_b (6, 6) and H_bm (6, N) in base axes (Eq. 6); loops over links from the tip inwards."""
    n = dh.shape[0]
    frames = fk_frames(dh, ee, q)
    Msuf = 0.0
    Csuf = np.zeros(3)
    Jsuf = np.zeros((3, 3))
    c = np.empty(3)
    RI = np.empty((3, 3))
    for j in range(n - 1, -1, -1):
        m = link_m[j]
        for a in range(3):
            c[a] = frames[j, a, 3]
            for b in range(3):
                c[a] += frames[j, a, b] * link_r[j, b]
        for a in range(3):  # R I
            for b in range(3):
                acc = 0.0
                for e in range(3):
                    acc += frames[j, a, e] * link_I[j, e, b]
                RI[a, b] = acc
        cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
        for a in range(3):  # J_suf += R I Rᵀ + m (|c|² E − c cᵀ)
            for b in range(3):
                acc = 0.0
                for e in range(3):
                    acc += RI[a, e] * frames[j, b, e]
                Jsuf[a, b] += acc - m * c[a] * c[b]
            Jsuf[a, a] += m * cc
        Msuf += m
        for a in range(3):
            Csuf[a] += m * c[a]
        zx, zy, zz = frames[j, 0, 2], frames[j, 1, 2], frames[j, 2, 2]
        px, py, pz = frames[j, 0, 3], frames[j, 1, 3], frames[j, 2, 3]
        ux, uy, uz = Csuf[0] - Msuf * px, Csuf[1] - Msuf * py, Csuf[2] - Msuf * pz
        H_bm[0, j] = zy * uz - zz * uy
        H_bm[1, j] = zz * ux - zx * uz
        H_bm[2, j] = zx * uy - zy * ux
        wx, wy, wz = zy * pz - zz * py, zz * px - zx * pz, zx * py - zy * px  # z × p
        H_bm[3, j] = Jsuf[0, 0] * zx + Jsuf[0, 1] * zy + Jsuf[0, 2] * zz - (Csuf[1] * wz - Csuf[2] * wy)
        H_bm[4, j] = Jsuf[1, 0] * zx + Jsuf[1, 1] * zy + Jsuf[1, 2] * zz - (Csuf[2] * wx - Csuf[0] * wz)
        H_bm[5, j] = Jsuf[2, 0] * zx + Jsuf[2, 1] * zy + Jsuf[2, 2] * zz - (Csuf[0] * wy - Csuf[1] * wx)
    M = mb + Msuf
    rho = (mb * cb + Csuf) / M
    bb = cb[0] * cb[0] + cb[1] * cb[1] + cb[2] * cb[2]
    H_b[:, :] = 0.0
    for a in range(3):
        H_b[a, a] = M
        for b in range(3):
            H_b[3 + a, 3 + b] = Ib[a, b] + Jsuf[a, b] - mb * cb[a] * cb[b]
        H_b[3 + a, 3 + a] += mb * bb
    # M S(rho) below-left, −M S(rho) above-right.
    H_b[4, 0] = M * rho[2]
    H_b[5, 0] = -M * rho[1]
    H_b[3, 1] = -M * rho[2]
    H_b[5, 1] = M * rho[0]
    H_b[3, 2] = M * rho[1]
    H_b[4, 2] = -M * rho[0]
    for a in range(6):
        for b in range(a + 1, 6):
            if a < 3 and b < 3:
                continue
            H_b[a, b] = H_b[b, a]


@njit(cache=True)
def spd_solve_nb(A: FloatArray, b: FloatArray, out: FloatArray) -> None:
    """out = A⁻¹ b for a symmetric positive-definite (n, n) A, by Cholesky (A is left unchanged)."""
    n = A.shape[0]
    L = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1):
            acc = A[i, j]
            for k in range(j):
                acc -= L[i, k] * L[j, k]
            if i == j:
                L[i, i] = np.sqrt(acc)
            else:
                L[i, j] = acc / L[j, j]
    y = np.empty(n)
    for i in range(n):
        acc = b[i]
        for k in range(i):
            acc -= L[i, k] * y[k]
        y[i] = acc / L[i, i]
    for i in range(n - 1, -1, -1):
        acc = y[i]
        for k in range(i + 1, n):
            acc -= L[k, i] * out[k]
        out[i] = acc / L[i, i]


@njit(cache=True)
def _base_twist_nb(H_b: FloatArray, H_bm: FloatArray, dq: FloatArray, out: FloatArray) -> None:
    """out = −H_b⁻¹ H_bm dq (6,) (Eq. 7); H_b is symmetric positive definite."""
    rhs = np.zeros(6)
    for i in range(6):
        for k in range(H_bm.shape[1]):
            rhs[i] -= H_bm[i, k] * dq[k]
    spd_solve_nb(H_b, rhs, out)


@njit(cache=True)
def _rate_nb(qt: FloatArray, tw: FloatArray, dq_out: FloatArray, dr_out: FloatArray) -> None:
    """Quaternion rate ½ quat ⊗ (0, ω^b) and position rate R(quat) v^b (quat assumed near unit)."""
    w, x, y, z = qt[0], qt[1], qt[2], qt[3]
    wx, wy, wz = tw[3], tw[4], tw[5]
    dq_out[0] = 0.5 * (-x * wx - y * wy - z * wz)
    dq_out[1] = 0.5 * (w * wx + y * wz - z * wy)
    dq_out[2] = 0.5 * (w * wy - x * wz + z * wx)
    dq_out[3] = 0.5 * (w * wz + x * wy - y * wx)
    s = 1.0 / (w * w + x * x + y * y + z * z)  # normalises R for the intermediate RK4 stages
    vx, vy, vz = tw[0], tw[1], tw[2]
    dr_out[0] = (
        (1 - 2 * s * (y * y + z * z)) * vx + 2 * s * (x * y - w * z) * vy + 2 * s * (x * z + w * y) * vz
    )
    dr_out[1] = (
        2 * s * (x * y + w * z) * vx + (1 - 2 * s * (x * x + z * z)) * vy + 2 * s * (y * z - w * x) * vz
    )
    dr_out[2] = (
        2 * s * (x * z - w * y) * vx + 2 * s * (y * z + w * x) * vy + (1 - 2 * s * (x * x + y * y)) * vz
    )


@njit(cache=True)
def _integrate_edge_nb(
    dh: FloatArray,
    ee: FloatArray,
    link_m: FloatArray,
    link_r: FloatArray,
    link_I: FloatArray,
    mb: float,
    cb: FloatArray,
    Ib: FloatArray,
    q0: FloatArray,
    dq: FloatArray,
    quat0: FloatArray,
    r0: FloatArray,
    steps: int,
    quats: FloatArray,
    pos: FloatArray,
) -> None:
    """RK4 of `integrate_edge` into quats (steps+1, 4) and pos (steps+1, 3)."""
    n = dh.shape[0]
    nodes = 2 * steps + 1
    twist = np.empty((nodes, 6))
    H_b = np.empty((6, 6))
    H_bm = np.empty((6, n))
    for k in range(nodes):
        _momentum_base_axes_nb(
            dh, ee, link_m, link_r, link_I, mb, cb, Ib, q0 + (k / (nodes - 1)) * dq, H_b, H_bm
        )
        _base_twist_nb(H_b, H_bm, dq, twist[k])
    qt = quat0.copy()
    r = r0.copy()
    quats[0] = qt
    pos[0] = r
    h = 1.0 / steps
    k1q = np.empty(4)
    k2q = np.empty(4)
    k3q = np.empty(4)
    k4q = np.empty(4)
    k1r = np.empty(3)
    k2r = np.empty(3)
    k3r = np.empty(3)
    k4r = np.empty(3)
    for k in range(steps):
        _rate_nb(qt, twist[2 * k], k1q, k1r)
        _rate_nb(qt + 0.5 * h * k1q, twist[2 * k + 1], k2q, k2r)
        _rate_nb(qt + 0.5 * h * k2q, twist[2 * k + 1], k3q, k3r)
        _rate_nb(qt + h * k3q, twist[2 * k + 2], k4q, k4r)
        qt = qt + (h / 6.0) * (k1q + 2 * k2q + 2 * k3q + k4q)
        qt /= np.sqrt(np.sum(qt * qt))
        r = r + (h / 6.0) * (k1r + 2 * k2r + 2 * k3r + k4r)
        quats[k + 1] = qt
        pos[k + 1] = r


# --- kernels of the free-floating planner (plain arrays) ------------------------------------------------
# A base pose travels as one (7,) array ``[w, x, y, z, r_x, r_y, r_z]``: the attitude quaternion
# (base-to-inertial) then the base-frame origin in Σ_I [m]. Mass properties travel as the tuple of
# `mass_arrays`.

# An edge's obstacle drift (obstacles seen from the moving base) is measured at the RK4 nodes and
# inflated by this factor plus `DRIFT_FLOOR` [m] to cover the drift between nodes (it is smooth in s).
DRIFT_SAFETY = 1.25
DRIFT_FLOOR = 1e-6
# Damping λ [m] of the reaction-null-space step's end-effector rows (as in damped least squares).
RNS_DAMPING = 0.05

MassArrays = tuple[FloatArray, FloatArray, FloatArray, float, FloatArray, FloatArray]


def mass_arrays(mass: MassProperties | None, n: int) -> MassArrays:
    """The tuple the compiled planner takes: (link masses, link CoMs, link inertias, base mass, base CoM,
    base inertia); placeholders of the right types for a fixed base (None)."""
    if mass is None:
        return (np.ones(n), np.zeros((n, 3)), np.tile(np.eye(3), (n, 1, 1)), 1.0, np.zeros(3), np.eye(3))
    return (
        np.array(mass.link_masses),
        np.array(mass.link_coms),
        np.array(mass.link_inertias),
        float(mass.base_mass),
        np.array(mass.base_com),
        np.array(mass.base_inertia),
    )


IDENTITY_POSE = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
IDENTITY_POSE.setflags(write=False)


@njit(cache=True)
def quat_matrix_into(qt: FloatArray, R: FloatArray) -> None:
    """R (3, 3) = ``^I R_b`` of the quaternion ``qt[0:4]`` = (w, x, y, z), normalised here."""
    w, x, y, z = qt[0], qt[1], qt[2], qt[3]
    s = 2.0 / (w * w + x * x + y * y + z * z)
    R[0, 0] = 1 - s * (y * y + z * z)
    R[0, 1] = s * (x * y - w * z)
    R[0, 2] = s * (x * z + w * y)
    R[1, 0] = s * (x * y + w * z)
    R[1, 1] = 1 - s * (x * x + z * z)
    R[1, 2] = s * (y * z - w * x)
    R[2, 0] = s * (x * z - w * y)
    R[2, 1] = s * (y * z + w * x)
    R[2, 2] = 1 - s * (x * x + y * y)


@njit(cache=True)
def place_points_into(pose: FloatArray, x_b: FloatArray, out: FloatArray) -> None:
    """Base-frame points x_b (K, 3) [m] into Σ_I by a pose (7,): ``out = R_b x_b + r_b`` (K, 3)."""
    R = np.empty((3, 3))
    quat_matrix_into(pose, R)
    for k in range(x_b.shape[0]):
        x0, x1, x2 = x_b[k, 0], x_b[k, 1], x_b[k, 2]
        for a in range(3):
            out[k, a] = R[a, 0] * x0 + R[a, 1] * x1 + R[a, 2] * x2 + pose[4 + a]


@njit(cache=True)
def to_base_into(pose: FloatArray, x_I: FloatArray, out: FloatArray) -> None:
    """An inertial point x_I (3,) [m] in the base frame of a pose (7,): ``out = R_bᵀ (x_I − r_b)``."""
    R = np.empty((3, 3))
    quat_matrix_into(pose, R)
    d0, d1, d2 = x_I[0] - pose[4], x_I[1] - pose[5], x_I[2] - pose[6]
    for a in range(3):
        out[a] = R[0, a] * d0 + R[1, a] * d1 + R[2, a] * d2


@njit(cache=True)
def base_edge_into(
    dh: FloatArray,
    ee: FloatArray,
    mass: MassArrays,
    q0: FloatArray,
    q1: FloatArray,
    pose0: FloatArray,
    steps: int,
    quats: FloatArray,
    pos: FloatArray,
    pose1: FloatArray,
) -> None:
    """Integrate the base along the edge q0 -> q1 from pose0 (7,): quats (steps+1, 4), pos (steps+1, 3)
    at s = k/steps, and the end pose into pose1 (7,) (`integrate_edge` on plain arrays)."""
    link_m, link_r, link_I, mb, cb, Ib = mass
    dq = np.empty(q0.shape[0])
    for k in range(q0.shape[0]):
        dq[k] = q1[k] - q0[k]
    _integrate_edge_nb(dh, ee, link_m, link_r, link_I, mb, cb, Ib, q0, dq, pose0[:4].copy(), pose0[4:].copy(),
                       steps, quats, pos)  # fmt: skip
    for a in range(4):
        pose1[a] = quats[steps, a]
    for a in range(3):
        pose1[4 + a] = pos[steps, a]


@njit(cache=True)
def obstacles_in_base_into(
    obstacles: FloatArray, quats: FloatArray, pos: FloatArray, out: FloatArray
) -> None:
    """Obstacles (M, 4) seen from the base at the edge start, grown to cover their drift along the edge.

    Obstacle j's centre in the base frame at s_k is ``c_jk = R_kᵀ (o_j − r_k)``. `out[j]` is ``[c_j0,
    r_j + δ_j]`` with ``δ_j = DRIFT_SAFETY · max_k |c_jk − c_j0| + DRIFT_FLOOR``: an arm that keeps
    clear of the grown sphere, moving as in a fixed base frame, keeps clear of the real one (Eq. 13-14)
    as long as the drift between the RK4 nodes stays within the 25 % allowance. That allowance is
    empirical, not a proven bound: on extreme random edges the dense maximum reached 0.86 of the grown
    value, and a hypothesis test checks random arms against 256-step integrations.
    """
    R = np.empty((3, 3))
    c0 = np.empty(3)
    for j in range(obstacles.shape[0]):
        drift = 0.0
        for k in range(quats.shape[0]):
            quat_matrix_into(quats[k], R)
            d0 = obstacles[j, 0] - pos[k, 0]
            d1 = obstacles[j, 1] - pos[k, 1]
            d2 = obstacles[j, 2] - pos[k, 2]
            e2 = 0.0
            for a in range(3):
                c = R[0, a] * d0 + R[1, a] * d1 + R[2, a] * d2
                if k == 0:
                    c0[a] = c
                e2 += (c - c0[a]) ** 2
            drift = max(drift, np.sqrt(e2))
        for a in range(3):
            out[j, a] = c0[a]
        out[j, 3] = obstacles[j, 3] + DRIFT_SAFETY * drift + DRIFT_FLOOR


@njit(cache=True)
def _rns_step(dh: FloatArray, ee: FloatArray, mass: MassArrays, q_lin: FloatArray, dp: FloatArray,
              out: FloatArray) -> None:  # fmt: skip
    """out (N,) = the least-norm joint step moving the end-effector by dp (3,) [m] at zero base attitude
    rate, linearised at q_lin (see `reaction_null_space_step_into`)."""
    link_m, link_r, link_I, mb, cb, Ib = mass
    n = dh.shape[0]
    H_b = np.empty((6, 6))
    H_bm = np.empty((6, n))
    _momentum_base_axes_nb(dh, ee, link_m, link_r, link_I, mb, cb, Ib, q_lin, H_b, H_bm)
    T = np.empty((6, n))
    col = np.empty(6)
    unit = np.zeros(n)
    for j in range(n):
        unit[j] = 1.0
        _base_twist_nb(H_b, H_bm, unit, col)  # = −T[:, j]
        unit[j] = 0.0
        for a in range(6):
            T[a, j] = -col[a]
    J = np.empty((3, n))
    z = np.empty((n, 3))
    p = np.empty((n + 1, 3))
    position_jacobian_into(dh, ee, q_lin, z, p, J)
    pe = p[n]
    A = np.empty((6, n))
    for j in range(n):
        # J_g = J − J_b T with J_b = [E, −S(p_E)]: J_b [v; ω] = v − p_E × ω = v + ω × p_E.
        v0, v1, v2 = T[0, j], T[1, j], T[2, j]
        w0, w1, w2 = T[3, j], T[4, j], T[5, j]
        A[0, j] = J[0, j] - (v0 + w1 * pe[2] - w2 * pe[1])
        A[1, j] = J[1, j] - (v1 + w2 * pe[0] - w0 * pe[2])
        A[2, j] = J[2, j] - (v2 + w0 * pe[1] - w1 * pe[0])
        A[3, j] = w0
        A[4, j] = w1
        A[5, j] = w2
    AAt = np.empty((6, 6))
    for a in range(6):
        for c in range(6):
            acc = 0.0
            for j in range(n):
                acc += A[a, j] * A[c, j]
            AAt[a, c] = acc
    for a in range(3):
        AAt[a, a] += RNS_DAMPING * RNS_DAMPING
        AAt[3 + a, 3 + a] += 1e-12 * (AAt[3, 3] + AAt[4, 4] + AAt[5, 5]) + 1e-300
    b = np.zeros(6)
    for a in range(3):
        b[a] = dp[a]
    y = np.empty(6)
    spd_solve_nb(AAt, b, y)
    for j in range(n):
        acc = 0.0
        for a in range(6):
            acc += A[a, j] * y[a]
        out[j] = acc


@njit(cache=True)
def reaction_null_space_step_into(
    dh: FloatArray, ee: FloatArray, mass: MassArrays, q0: FloatArray, dp: FloatArray, rounds: int,
    q1: FloatArray,
) -> None:  # fmt: skip
    """q1 = q0 + the joint step that moves the end-effector by dp (3,) [m, base axes] without turning the
    base.

    The reaction null space (the paper's P = E − H_bm⁺ H_bm, restricted to the attitude so that a 7-joint
    arm keeps the end-effector free): with ``T = H_b⁻¹ H_bm`` (6, N) (base twist = −T q̇, Eq. 7),
    ``T_ω = T[3:]`` the attitude rate per joint rate and ``J_g = J − [E, −S(p_E)] T`` the generalized
    Jacobian (end-effector velocity with the base reacting), both in base axes, the step is the damped
    least-norm solution of ``J_g Δq = dp``, ``T_ω Δq = 0``: ``Δq = Aᵀ (A Aᵀ + D)⁻¹ [dp; 0]``, ``A = [J_g;
    T_ω]`` (6, N), D damping the end-effector rows by `RNS_DAMPING`² (near singularities) and the
    attitude rows only by round-off. A and T are taken at the step's midpoint, refined `rounds` times.
    (Feeding back the attitude already accumulated was tried and dropped: turning the base back by even
    0.002 rad needs joint steps of radians, beyond the linearisation, and made the plans worse.)
    """
    n = dh.shape[0]
    step = np.zeros(n)
    q_mid = np.empty(n)
    for _ in range(rounds):
        for j in range(n):
            q_mid[j] = q0[j] + 0.5 * step[j]
        _rns_step(dh, ee, mass, q_mid, dp, step)
    for j in range(n):
        q1[j] = q0[j] + step[j]
