"""An independent dense checker ("oracle") of paths planned on a free-floating base.

It re-derives what a free-floating path does from the problem's plain arrays alone, with other
libraries and other numerics than the planner and the verifier (it imports none of their kernels:
only the value types `Problem`, `Chain`, `Shapes` and `MassProperties`, whose arrays it reads):

- the spacecraft's motion from pinocchio: a free-flyer root joint carrying the spacecraft, then the
  chain's revolute-z joints; at every configuration the base's body twist solves "centroidal momentum
  = 0" (``A_g(q) [v_b; q̇] = 0``, `pinocchio.computeCentroidalMap`), and the base pose is integrated along
  each straight joint-space edge by the fourth-order Gauss-Magnus method on SE(3) (`pinocchio.exp6`),
  not by RK4 on quaternions as the planner and the verifier do, on a grid of steps turning no joint
  more than MAX_JOINT_STEP (`edge_grid`); between its points the poses are the steps' dense output
  (`_Steps`: the twist interpolated by the cubic through its values at the step's ends and Gauss nodes,
  the Magnus terms Ω1 + Ω2 of that cubic in closed form), to the same order;
- clearances from coal (`coal.distance`) between the capsules, the spacecraft's body shapes and the
  obstacles, placed by the integrated base pose (not the stored one), at samples of the continuous
  motion at most `max_motion` [m] apart for every point of the arm and of the body.

It is a dense sampler, not a certificate: between two samples a clearance can dip below both by up to
about the motion between them. Its minima are exact (coal) over the samples, to PRUNE_TOL; cheap bounds
only decide which (sample, pair) entries coal must evaluate: between consecutive samples a clearance
changes by at most how far any point of one shape moves relative to the other, and the separation along
a fixed direction by at most how far the shape's extreme points move along it (`_Motions`), so coal's
value and normal at one sample bound the clearance at the others, and a branch and bound over runs of
samples (`_category`) calls coal only where those bounds leave the least clearance or a contact open.

Conventions (as `spacearm_cli.core.types.Chain` documents them): joint i's frame is the previous one
(the base frame for i = 0) times ``origins[i] · RotZ(q_i)``; the end-effector's is frame N times
``origins[N]``. A base pose is ``[w, x, y, z, r_x, r_y, r_z]``: the attitude quaternion (base to
inertial, scalar first) and the base origin in the inertial frame [m]; node 0 is the identity.
"""

from __future__ import annotations

import dataclasses
import heapq
import math
import time
from dataclasses import dataclass
from typing import Any

import coal
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from spacearm_cli.core.types import Problem
from spacearm_cli.core.world import Shapes

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

MAX_MOTION = 1e-3  # [m] default largest motion of any point between consecutive samples
# The integration step: no joint turns more than this [rad] between two grid points, so that the
# fourth-order Magnus steps (and their dense output) are accurate to round-off.
MAX_JOINT_STEP = 0.02
SAFETY = 1.25  # refining an interval: pieces = ceil(SAFETY * motion / max_motion)
MAX_PASSES = 8  # refinements of the samples before giving up (never reached in practice)
PRUNE_TOL = 1e-10  # [m] runs whose lower bound is within this of the least clearance found are not split
TALL_BLOCK = 4096  # rows of a block of `_tall_product` (below OpenBLAS's threading threshold)
REFINE_RUN = 16  # runs longer than this (in samples) try the directional bounds before they are split
GAUSS = (0.5 - math.sqrt(3.0) / 6.0, 0.5 + math.sqrt(3.0) / 6.0)  # Gauss-Legendre nodes on [0, 1]
MAGNUS_C = math.sqrt(3.0) / 12.0
# The dense output of a step: the twist's values at these fractions u of the step (its ends and its
# Gauss nodes) give the cubic ξ(u) = Σ_k c_k u^k, c = _FIT @ values.
DENSE_NODES = np.array([0.0, GAUSS[0], GAUSS[1], 1.0])
_FIT = np.linalg.inv(np.vander(DENSE_NODES, 4, increasing=True))
# Ω2 of the cubic: Σ_{j<k} [c_j, c_k] u^{j+k+2} (k − j) / ((j + 1)(k + 1)(j + k + 2)) (times h²/2).
_BRACKETS = [(j, k, (k - j) / ((j + 1) * (k + 1) * (j + k + 2))) for j in range(4) for k in range(j + 1, 4)]

_REQUEST = coal.DistanceRequest()
_REQUEST.gjk_tolerance = 1e-12  # GJK/EPA (boxes) to round-off; sphere and capsule pairs are closed-form
_REQUEST.epa_tolerance = 1e-12
_REQUEST.gjk_max_iterations = 1000
_REQUEST.epa_max_iterations = 1000


# --- the report -----------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Closest:
    """The least clearance of one category over all samples: its value [m] (coal's signed distance minus
    the radii, negative when penetrating; +inf when the category has no pair), the pair (indices as
    the category names them), and where: edge k (node k -> k+1) and its parameter s in [0, 1]."""

    clearance: float = math.inf
    pair: tuple[int, int] | None = None
    edge: int | None = None
    s: float | None = None


@dataclass(frozen=True, slots=True, eq=False)
class OracleReport:
    """What `check_floating_path` found along the continuous motion.

    Attributes:
        samples: configurations evaluated (all edges, nodes counted once).
        max_sample_motion: the largest motion [m] of any point of the arm or the body between consecutive
            samples (<= the `max_motion` asked for).
        base_pose_error: max of `base_quat_error` and `base_position_error`.
        base_quat_error: max over nodes of |stored − integrated| quaternion components (sign-aligned).
        base_position_error: max over nodes of |stored − integrated| base position components [m].
        node_pose_errors: (P,) each node's max(|quaternion difference|, |position difference| [m]).
        integrated_poses: (P, 7) the oracle's base pose at each node ``[w, x, y, z, r]``.
        links_obstacles: capsules vs obstacles, pair (capsule, obstacle).
        body_obstacles: body shapes vs obstacles, pair (body shape, obstacle).
        links_body: capsules of links not mounted on the body vs body shapes, pair (capsule, body shape).
        link_pairs: the problem's checked capsule pairs, pair (capsule, capsule).
        max_attitude_change_rad: the largest rotation of the base from its start attitude over the samples.
        attitude_limit_rad: the limit asked for (None: not checked).
        first_contact: the earliest (edge, s, what) where a clearance is <= 0, None if none.
        coal_calls: exact distances computed; seconds: wall-clock time of the check.
    """

    samples: int
    max_sample_motion: float
    base_pose_error: float
    base_quat_error: float
    base_position_error: float
    node_pose_errors: FloatArray
    integrated_poses: FloatArray
    links_obstacles: Closest
    body_obstacles: Closest
    links_body: Closest
    link_pairs: Closest
    max_attitude_change_rad: float
    attitude_limit_rad: float | None
    first_contact: tuple[int, float, str] | None
    coal_calls: int
    seconds: float

    @property
    def collides(self) -> bool:
        """Some clearance is <= 0 at some sample."""
        return self.first_contact is not None

    @property
    def exceeds_attitude_limit(self) -> bool:
        """The base turned further from its start attitude than `attitude_limit_rad` (False without one)."""
        return self.attitude_limit_rad is not None and self.max_attitude_change_rad > self.attitude_limit_rad

    @property
    def min_clearance(self) -> float:
        """The least clearance of all four categories [m]."""
        categories = (self.links_obstacles, self.body_obstacles, self.links_body, self.link_pairs)
        return min(category.clearance for category in categories)


# --- small SE(3) helpers (numpy, batched) ---------------------------------------------------------


def _tall_product(A: FloatArray, B: FloatArray) -> FloatArray:
    """A @ B for a tall A (M, K) and a small B (K, L), in blocks of TALL_BLOCK rows: each block is one
    BLAS product too small for OpenBLAS to spread over threads (which, on a busy machine, can be slower
    by orders of magnitude than one thread)."""
    out = np.empty((A.shape[0], B.shape[1]))
    for i in range(0, A.shape[0], TALL_BLOCK):
        np.matmul(A[i : i + TALL_BLOCK], B, out=out[i : i + TALL_BLOCK])
    return out


def chain_frames(origins: FloatArray, Q: FloatArray) -> FloatArray:
    """Joint frames 1..N and the end-effector frame (K, N+1, 4, 4) in the base frame, for K
    configurations Q (K, N) [rad] (batched matrix products; checked against pinocchio in the tests)."""
    Q = np.atleast_2d(np.asarray(Q, dtype=np.float64))
    K, n = Q.shape[0], origins.shape[0] - 1
    out = np.empty((K, n + 1, 4, 4))
    T = np.broadcast_to(np.eye(4), (K, 4, 4))
    for i in range(n + 1):
        T = _tall_product(T.reshape(4 * K, 4), origins[i]).reshape(K, 4, 4)
        if i < n:  # T RotZ(q_i): only its first two columns change
            c, s = np.cos(Q[:, i])[:, None], np.sin(Q[:, i])[:, None]
            x, y = T[:, :, 0].copy(), T[:, :, 1].copy()
            T[:, :, 0], T[:, :, 1] = c * x + s * y, c * y - s * x
        out[:, i] = T
    return out


def _rotation_onto(u: FloatArray) -> FloatArray:
    """A rotation (3, 3) whose third column is the unit vector u (3,)."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, u)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(u, x), u])


def _transform(R: FloatArray, p: FloatArray) -> FloatArray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def _pose_matrix(pose: FloatArray) -> FloatArray:
    """The 4x4 transform of a base pose (7,) ``[w, x, y, z, r]`` (pinocchio's quaternion, normalised)."""
    w, x, y, z = pose[:4]
    R = pin.Quaternion(float(w), float(x), float(y), float(z)).normalized().toRotationMatrix()
    return _transform(R, pose[4:7])


def _pose_vector(T: FloatArray) -> FloatArray:
    """The base pose (7,) ``[w, x, y, z, r]`` of a 4x4 transform (w >= 0)."""
    x, y, z, w = pin.Quaternion(T[:3, :3]).normalized().coeffs()
    quat = np.array([w, x, y, z])
    return np.concatenate([quat if w >= 0 else -quat, T[:3, 3]])


def _angle(R: FloatArray) -> FloatArray:
    """Rotation angles (...,) [rad] of rotations R (..., 3, 3) from the identity, well conditioned:
    ``‖R − E‖_F = 2√2 sin(θ/2)``."""
    gap = np.linalg.norm(R - np.eye(3), axis=(-2, -1)) / (2.0 * math.sqrt(2.0))
    return 2.0 * np.arcsin(np.minimum(1.0, gap))


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Cross products (..., 3) of vectors a, b (..., 3)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _ad(x1: FloatArray, x2: FloatArray) -> FloatArray:
    """The se(3) brackets [x1, x2] (..., 6) of twists ``[v; ω]`` (..., 6) (the matrix commutators of their
    hats): ``[ω1 × v2 − ω2 × v1; ω1 × ω2]``."""
    v1, w1, v2, w2 = x1[..., :3], x1[..., 3:], x2[..., :3], x2[..., 3:]
    return np.concatenate([_cross(w1, v2) - _cross(w2, v1), _cross(w1, w2)], axis=-1)


def _exp6(xi: FloatArray) -> FloatArray:
    """The exponentials (K, 4, 4) of twists ``[v; ω]`` (K, 6) (checked against `pinocchio.exp6` in the
    tests): ``R = E + A Ŵ + B Ŵ²``, ``p = (E + B Ŵ + C Ŵ²) v`` with ``A = sin θ / θ``, ``B = (1 − cos θ) /
    θ²``, ``C = (θ − sin θ) / θ³``, θ = |ω|, by their Taylor series below θ = 0.1 (to round-off)."""
    v, w = xi[:, :3], xi[:, 3:]
    t2 = np.einsum("ki,ki->k", w, w)
    t = np.sqrt(t2)
    big = t >= 0.1
    tb = np.where(big, t, 1.0)
    A = np.where(
        big, np.sin(tb) / tb, 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0)))
    )
    B = np.where(
        big,
        2.0 * np.sin(0.5 * tb) ** 2 / (tb * tb),
        0.5 * (1.0 - t2 / 12.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0 * (1.0 - t2 / 90.0)))),
    )
    C = np.where(
        big,
        (tb - np.sin(tb)) / (tb * tb * tb),
        (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0 * (1.0 - t2 / 110.0)))) / 6.0,
    )
    W = np.zeros((xi.shape[0], 3, 3))
    W[:, 0, 1], W[:, 0, 2], W[:, 1, 2] = -w[:, 2], w[:, 1], -w[:, 0]
    W[:, 1, 0], W[:, 2, 0], W[:, 2, 1] = w[:, 2], -w[:, 1], w[:, 0]
    W2 = W @ W
    out = np.zeros((xi.shape[0], 4, 4))
    out[:, :3, :3] = np.eye(3) + A[:, None, None] * W + B[:, None, None] * W2
    V = np.eye(3) + B[:, None, None] * W + C[:, None, None] * W2
    out[:, :3, 3] = np.einsum("kij,kj->ki", V, v)
    out[:, 3, 3] = 1.0
    return out


def _inverse(T: FloatArray) -> FloatArray:
    """The inverses (..., 4, 4) of rigid transforms T (..., 4, 4)."""
    out = np.zeros_like(T)
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


# --- the spacecraft and arm as a pinocchio model --------------------------------------------------


class FloatingModel:
    """The spacecraft (a free-flyer root joint) and the chain's revolute-z joints as a pinocchio model,
    with the mass properties of `problem.mass` (body k = link k, rigid in joint frame k)."""

    def __init__(self, problem: Problem) -> None:
        chain, mass = problem.chain, problem.mass
        self.n = chain.n_joints
        self.origins = np.array(chain.origins, dtype=np.float64)
        self.floating = mass is not None
        model = pin.Model()
        base = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "spacecraft")
        if mass is not None:
            inertia = pin.Inertia(float(mass.base_mass), np.array(mass.base_com), np.array(mass.base_inertia))
            model.appendBodyToJoint(base, inertia, pin.SE3.Identity())
        parent = base
        for k in range(self.n):
            parent = model.addJoint(parent, pin.JointModelRZ(), pin.SE3(self.origins[k]), f"joint {k + 1}")
            if mass is not None:
                link = pin.Inertia(
                    float(mass.link_masses[k]), np.array(mass.link_coms[k]), np.array(mass.link_inertias[k])
                )
                model.appendBodyToJoint(parent, link, pin.SE3.Identity())
        self.ee_frame = model.addFrame(
            pin.Frame("end effector", parent, pin.SE3(self.origins[self.n]), pin.FrameType.OP_FRAME)
        )
        self.model = model
        self.data = model.createData()
        self._q = pin.neutral(model)  # the base at the identity: [0, 0, 0, 0, 0, 0, 1, q]

    def configuration(self, q: FloatArray, base: FloatArray | None = None) -> FloatArray:
        """pinocchio's configuration vector of joints q (N,) and a base transform (4, 4) (identity)."""
        out = self._q.copy()
        if base is not None:
            out[:7] = pin.SE3ToXYZQUAT(pin.SE3(base))
        out[7:] = q
        return out

    def frames(self, q: FloatArray) -> FloatArray:
        """Joint frames 1..N and the end-effector frame (N+1, 4, 4) in the base frame, by pinocchio."""
        self._q[7:] = q
        pin.forwardKinematics(self.model, self.data, self._q)
        pin.updateFramePlacements(self.model, self.data)
        out = np.empty((self.n + 1, 4, 4))
        for k in range(self.n):
            out[k] = self.data.oMi[k + 2].homogeneous
        out[self.n] = self.data.oMf[self.ee_frame].homogeneous
        return out

    def base_twist(self, q: FloatArray, dq: FloatArray) -> FloatArray:
        """The base's twist (6,) ``[v; ω]`` in base axes (v of the base origin) per unit of the edge
        parameter, at joints q (N,) moving at dq (N,) (`base_twists` of one configuration)."""
        return self.base_twists(np.asarray(q, dtype=np.float64)[None], dq)[0]

    def base_twists(self, Q: FloatArray, dq: FloatArray) -> FloatArray:
        """The base's twists (K, 6) ``[v; ω]`` in base axes (v of the base origin) per unit of the edge
        parameter, at joints Q (K, N) moving at dq (N,): `momentum_maps` times dq."""
        return np.asarray(self.momentum_maps(Q) @ dq, dtype=np.float64)

    def momentum_maps(self, Q: FloatArray) -> FloatArray:
        """The maps (K, 6, N) from joint rates to the base's twist ``[v; ω]`` in base axes (v of the base
        origin) at joints Q (K, N): zero centroidal momentum, ``A_b x = −A_q q̇`` with ``A_g = [A_b A_q]``
        pinocchio's centroidal map (free-flyer velocities are in the local frame, so the twist, the same
        at every base pose, is computed with the base at the identity); zero for a fixed base."""
        if not self.floating:
            return np.zeros((Q.shape[0], 6, self.n))
        A = np.empty((Q.shape[0], 6, 6 + self.n))
        for k in range(Q.shape[0]):
            self._q[7:] = Q[k]
            A[k] = pin.computeCentroidalMap(self.model, self.data, self._q)
        return np.asarray(np.linalg.solve(A[:, :, :6], -A[:, :, 6:]), dtype=np.float64)

    def integrate(self, q0: FloatArray, dq: FloatArray, T0: FloatArray, s: FloatArray) -> FloatArray:
        """Base transforms (len(s), 4, 4) along the edge q(s) = q0 + s dq at the increasing parameters s
        (s[0] the start, at transform T0): fourth-order Gauss-Magnus on SE(3) (`_magnus_chain`)."""
        if not self.floating or not np.any(dq):
            return np.broadcast_to(T0, (s.shape[0], 4, 4)).copy()
        h = np.diff(s)
        nodes = np.concatenate([s[:-1] + GAUSS[0] * h, s[:-1] + GAUSS[1] * h])
        xi = self.base_twists(q0 + nodes[:, None] * dq, dq)
        return _magnus_chain(T0, h, xi[: h.shape[0]], xi[h.shape[0] :])


def _magnus_chain(T0: FloatArray, h: FloatArray, x1: FloatArray, x2: FloatArray) -> FloatArray:
    """Transforms (len(h) + 1, 4, 4) from T0 over steps of lengths h (J,), ``T' = T ξ̂(s)``, with the twists
    x1, x2 (J, 6) at each step's two Gauss nodes: ``T_{j+1} = T_j exp(h/2 (ξ1 + ξ2) + √3/12 h² [ξ1, ξ2])``
    (fourth-order Gauss-Magnus, `pinocchio.exp6`)."""
    out = np.empty((h.shape[0] + 1, 4, 4))
    out[0] = T0
    omega = 0.5 * h[:, None] * (x1 + x2) + (MAGNUS_C * h * h)[:, None] * _ad(x1, x2)
    T = pin.SE3(T0)
    for j in range(h.shape[0]):
        T = T * pin.exp6(omega[j])
        out[j + 1] = T.homogeneous
    return out


def edge_grid(dq: FloatArray) -> FloatArray:
    """The integration grid of an edge (the oracle's steps, the first samples, the grid of
    `integrate_path`): equal steps turning no joint more than MAX_JOINT_STEP, at least two."""
    n = max(2, math.ceil(float(np.max(np.abs(dq), initial=0.0)) / MAX_JOINT_STEP))
    return np.linspace(0.0, 1.0, n + 1)


def integrate_path(problem: Problem, Q: FloatArray, refine: int = 1) -> FloatArray:
    """The oracle's base poses (P, 7) ``[w, x, y, z, r]`` at the nodes of path Q (P, N) [rad], from the
    identity, on `edge_grid` refined `refine` times (for poses to store in a hand-made path)."""
    model = FloatingModel(problem)
    Q = np.asarray(Q, dtype=np.float64)
    out = np.empty((Q.shape[0], 7))
    T = np.eye(4)
    out[0] = _pose_vector(T)
    for k in range(Q.shape[0] - 1):
        dq = Q[k + 1] - Q[k]
        grid = edge_grid(dq)
        s = np.linspace(0.0, 1.0, (grid.shape[0] - 1) * refine + 1)
        T = model.integrate(Q[k], dq, T, s)[-1]
        out[k + 1] = _pose_vector(T)
    return out


# --- the shapes -----------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class _Solid:
    """One convex shape rigid in a frame (0 the inertial frame, 1 the base, 2 + k link k): its core (a
    segment, a point, or a solid box) grown by its radius (a box's rounding), its coal geometry placed in
    its frame, and its core's extreme points (the segment's ends, the box's corners: a rigid motion moves
    no core point further than the farthest moved of them)."""

    kind: str  # "segment" (spheres and capsules) or "box"
    frame: int
    label: str
    radius: float
    extremes: FloatArray  # (E, 3)
    geometry: Any
    placement: FloatArray  # (4, 4) coal's shape in the frame
    rounding: float  # subtracted from coal's distance (a box's rounding; coal's spheres hold their r)


def _segment_solid(a: FloatArray, b: FloatArray, r: float, frame: int, label: str) -> _Solid:
    """A sphere (a == b) or a capsule of radius r about the segment a-b."""
    a, b = np.array(a, dtype=np.float64), np.array(b, dtype=np.float64)
    length = float(np.linalg.norm(b - a))
    if length > 0.0:
        geometry: Any = coal.Capsule(float(r), length)
        placement = _transform(_rotation_onto((b - a) / length), 0.5 * (a + b))
        extremes = np.stack([a, b])
    else:
        geometry = coal.Sphere(float(r))
        placement = _transform(np.eye(3), a)
        extremes = a[None]
    return _Solid("segment", frame, label, float(r), extremes, geometry, placement, 0.0)


def _box_solid(row: FloatArray, frame: int, label: str) -> _Solid:
    """A box row ``[c (3), R (9, row-major, box to frame), h (3), r]``."""
    c, R, h, r = row[:3].copy(), row[3:12].reshape(3, 3).copy(), row[12:15].copy(), float(row[15])
    corners = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], dtype=np.float64) * h
    return _Solid("box", frame, label, r, c + corners @ R.T, coal.Box(*(2.0 * h)), _transform(R, c), r)


def _shape_solids(shapes: Shapes, frame: int, prefix: str) -> list[_Solid]:
    """The solids of a `Shapes` (spheres, capsules, boxes: its index order), in `frame`."""
    out = [
        _segment_solid(row[:3], row[:3], row[3], frame, label)
        for row, label in zip(shapes.spheres, shapes.labels, strict=False)
    ]
    labels = shapes.labels[len(out) :]
    out += [
        _segment_solid(row[:3], row[3:6], row[6], frame, label)
        for row, label in zip(shapes.capsules, labels, strict=False)
    ]
    labels = shapes.labels[len(out) :]
    out += [_box_solid(row, frame, label) for row, label in zip(shapes.boxes, labels, strict=False)]
    return [
        s if s.label.startswith(prefix) else dataclasses.replace(s, label=f"{prefix} {s.label}") for s in out
    ]


def _capsule_solids(problem: Problem) -> list[_Solid]:
    chain = problem.chain
    return [
        _segment_solid(
            chain.segments[c, 0],
            chain.segments[c, 1],
            float(chain.link_radii[c]),
            2 + int(chain.capsule_links[c]),
            f"capsule {c} (link {int(chain.capsule_links[c]) + 1})",
        )
        for c in range(chain.capsule_links.shape[0])
    ]


# --- the base's motion along the path, densely ----------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class _Steps:
    """The integration steps of a whole path (`edge_grid` of every edge, in order), then an empty one at
    its end node: each step's edge, start (edge parameter s0) and length h in s, its start's base
    transform (Gauss-Magnus, `_magnus_chain`) and its dense output.

    Dense output: within a step the twist (per unit of the fraction u = (s − s0) / h of the step) is
    interpolated by the cubic ξ(u) = Σ_k c_k u^k through its values at `DENSE_NODES` (the step's ends and
    the Gauss nodes its Magnus step uses), and the base at u is ``T(u) = T_start exp(Ω(u))`` with the
    first two Magnus terms of that cubic in closed form, ``Ω1 = h Σ_k c_k u^(k+1) / (k + 1)`` and
    ``Ω2 = h²/2 Σ_{j<k} [c_j, c_k] u^(j+k+2) (k − j) / ((j + 1)(k + 1)(j + k + 2))`` (``T' = T ξ̂``: the
    sign of Ω2 is that of right multiplication): the cubic is off the twist by O(h⁴), and the omitted
    terms are O(h⁵), so each sample is as accurate as a fourth-order step to it."""

    edge: IntArray  # (G+1,)
    s0: FloatArray  # (G+1,)
    h: FloatArray  # (G+1,) (1 for the last, empty step)
    starts: FloatArray  # (G+1, 4, 4)
    omega: FloatArray  # (G+1, 7, 6): Ω(u) = Σ_m u^(m+1) omega[:, m]
    first: IntArray  # (P,) the step starting at each node (G for the end node)
    dq: FloatArray  # (max(P−1, 1), N) each edge's joint change

    def at(self, step: IntArray, u: FloatArray) -> FloatArray:
        """Base transforms (S, 4, 4) at fractions u (S,) of steps `step` (S,)."""
        W = self.omega[step]
        acc = W[:, -1]
        for m in range(W.shape[1] - 2, -1, -1):
            acc = acc * u[:, None] + W[:, m]
        return np.asarray(self.starts[step] @ _exp6(acc * u[:, None]), dtype=np.float64)


def _path_steps(model: FloatingModel, Q: FloatArray) -> _Steps:
    """The steps of path Q (P, N), from the identity (see `_Steps`): pinocchio's momentum map at 3 points
    of each step (its start, shared with the previous step's end, and its two Gauss nodes)."""
    P, n = Q.shape
    dQ = np.diff(Q, axis=0) if P > 1 else np.zeros((1, n))
    grids = [edge_grid(dQ[k]) for k in range(P - 1)]
    counts = np.array([g.shape[0] - 1 for g in grids], dtype=np.int64)
    G = int(counts.sum())
    edge = np.concatenate([np.repeat(np.arange(P - 1), counts), [max(P - 2, 0)]]).astype(np.int64)
    s0 = np.concatenate([*(g[:-1] for g in grids), [1.0 if P > 1 else 0.0]])
    h = np.concatenate([*(np.diff(g) for g in grids), [1.0]])
    first = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    omega = np.zeros((G + 1, 7, 6))
    if not model.floating or G == 0:
        starts = np.broadcast_to(np.eye(4), (G + 1, 4, 4)).copy()
        return _Steps(edge, s0, h, starts, omega, first, dQ)
    dq = dQ[edge[:G]]
    q_start = Q[edge] + s0[:, None] * dQ[edge]  # the steps' starts and the end node
    inner = (s0[:G, None] + DENSE_NODES[None, 1:3] * h[:G, None])[..., None] * dq[:, None]  # (G, 2, N)
    maps = model.momentum_maps(np.concatenate([q_start, (Q[edge[:G], None] + inner).reshape(-1, n)]))
    values = np.empty((G, 4, 6))  # the twists at the step's DENSE_NODES
    values[:, 0] = np.einsum("gij,gj->gi", maps[:G], dq)
    values[:, 1:3] = np.einsum("gkij,gj->gki", maps[G + 1 :].reshape(G, 2, 6, n), dq)
    values[:, 3] = np.einsum("gij,gj->gi", maps[1 : G + 1], dq)
    c = np.einsum("ij,gjd->gid", _FIT, values)
    hh = h[:G, None]
    for k in range(4):
        omega[:G, k] += hh * c[:, k] / (k + 1)
    for j, k, w in _BRACKETS:
        omega[:G, j + k + 1] += 0.5 * w * hh * hh * _ad(c[:, j], c[:, k])
    starts = _magnus_chain(np.eye(4), h[:G], values[:, 1], values[:, 2])
    return _Steps(edge, s0, h, starts, omega, first, dQ)


def _moves(T: FloatArray, points: FloatArray, radius: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    """How far the points (E, 3) and their surroundings move between consecutive transforms T (S, 4, 4):
    the largest move (S−1,) of any point within `radius` of their convex hull, the changes |Δ| of the
    points' coordinates (S−1, 3, E), and the moved points (S, 3, E).

    A rigid motion moves the point x by ``(R' − R) x + (p' − p)``, convex in x, so over the hull the
    largest move is at one of the points; a point within r of the hull moves at most r ‖R' − R‖₂
    (= ‖R' − R‖_F / √2 r) more."""
    S = T.shape[0]
    hom = np.vstack([points.T, np.ones((1, points.shape[0]))])
    X = _tall_product(T[:, :3, :].reshape(3 * S, 4), hom).reshape(S, 3, -1)
    if S < 2:
        return np.zeros(0), np.zeros((0, 3, X.shape[2])), X
    d = np.diff(X, axis=0)
    move = np.sqrt(np.einsum("sie,sie->se", d, d).max(axis=-1))
    if radius > 0.0:
        dR = np.diff(T[:, :3, :3], axis=0).reshape(S - 1, 9)
        move += radius * np.sqrt(np.einsum("si,si->s", dR, dR) / 2.0)
    return np.asarray(move, dtype=np.float64), np.abs(d), X


class _Tracker:
    """The solids whose motion bounds every point's: the capsules (rigid in their links' frames) and the
    body shapes (in the base frame); `_moves` of each."""

    def __init__(self, capsules: list[_Solid], body: list[_Solid]) -> None:
        self.solids = [*capsules, *body]

    def motion(self, frames: FloatArray) -> tuple[FloatArray, dict[int, Any]]:
        """The largest motion [m] of any point between consecutive samples (S−1,), given the frames of
        the samples (S, F, 4, 4) (`_world_frames`); and each solid's `_moves` (by id) in the inertial
        frame."""
        each = {
            id(solid): _moves(frames[:, solid.frame], solid.extremes, solid.radius) for solid in self.solids
        }
        out = np.zeros(max(frames.shape[0] - 1, 0))
        for move, _, _ in each.values():
            out = np.maximum(out, move)
        return out, each


def _world_frames(base: FloatArray, chain: FloatArray) -> FloatArray:
    """The frames (S, 2 + N, 4, 4) in Σ_I of samples with base transforms (S, 4, 4) and chain frames in the
    base frame (S, N+1, 4, 4): 0 the inertial frame, 1 the base, 2 + k link k."""
    S, n = base.shape[0], chain.shape[1] - 1
    out = np.empty((S, 2 + n, 4, 4))
    out[:, 0] = np.eye(4)
    out[:, 1] = base
    np.matmul(base[:, None], chain[:, :n], out=out[:, 2:])
    return out


@dataclass(frozen=True, slots=True, eq=False)
class _Samples:
    """The samples of a path: each one's step and fraction u of it, edge and edge parameter s (a node
    between edges k and k+1 counted as edge k's s = 1), frames in Σ_I (S, 2 + N, 4, 4, `_world_frames`),
    chain frames in the base frame (S, N+1, 4, 4), and the largest motion of any point between
    consecutive samples [m] (`_Tracker`)."""

    step: IntArray
    u: FloatArray
    edge: IntArray
    s: FloatArray
    frames: FloatArray
    chain: FloatArray
    largest: float
    moves: dict[int, Any]  # each capsule's and body shape's `_moves` in the inertial frame (by id)


def _sample_path(
    steps: _Steps, model: FloatingModel, tracker: _Tracker, Q: FloatArray, max_motion: float
) -> _Samples:
    """Samples of the whole path at most max_motion apart: from the steps' starts, each interval whose
    measured motion exceeds max_motion cut into ceil(SAFETY · motion / max_motion) equal pieces (of the
    step's fraction u; the poses from the dense output, `_Steps.at`) and measured again, until every
    interval moves every point at most max_motion."""
    step = np.arange(steps.h.shape[0], dtype=np.int64)
    u = np.zeros(step.shape[0])
    for _ in range(MAX_PASSES):
        edge = steps.edge[step]
        s = steps.s0[step] + u * steps.h[step]
        F_b = chain_frames(model.origins, Q[edge] + s[:, None] * steps.dq[edge])
        frames = _world_frames(steps.at(step, u), F_b)
        motion, each = tracker.motion(frames)
        over = motion > max_motion
        if not np.any(over):
            at_node = (u == 0.0) & (s == 0.0) & (edge > 0)
            edge, s = np.where(at_node, edge - 1, edge), np.where(at_node, 1.0, s)
            return _Samples(step, u, edge, s, frames, F_b, float(motion.max(initial=0.0)), each)
        pieces = np.where(over, np.ceil(SAFETY * motion / max_motion), 1).astype(np.int64)
        u_end = np.where(step[1:] == step[:-1], u[1:], 1.0)
        width = np.repeat((u_end - u[:-1]) / pieces, pieces)
        k = np.arange(width.shape[0]) - np.repeat(np.cumsum(pieces) - pieces, pieces)
        u = np.concatenate([np.repeat(u[:-1], pieces) + k * width, u[-1:]])
        step = np.concatenate([np.repeat(step[:-1], pieces), step[-1:]])
    raise RuntimeError(f"path sampling did not converge to {max_motion} m in {MAX_PASSES} passes")


# --- the cheap bound: how far one shape moves relative to the other -------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class _Cone:
    """How fast the clearance of a pair can change along the samples (see `_Motions`): the pair's solid
    in the higher frame (`moving`) seen from the other's (`fixed`, the pair's first when `fixed_first`):
    the cumulative sums (S,) of its largest moves and (S, 3, E) of the changes |Δ| of its extreme points'
    coordinates, and those points (S, 3, E), all in the fixed solid's frame."""

    moving: _Solid
    fixed: _Solid
    fixed_first: bool
    C: FloatArray
    axes: FloatArray
    points: FloatArray
    fixed_support: FloatArray  # (3, E') the fixed solid's extreme points, as columns

    def reach(self, n: FloatArray) -> float:
        """``max_fixed n·x`` plus both radii, for the unit vector n (3,) of the fixed frame (pointing from
        the fixed solid to the moving one): the separation along n is ``min_moving n·y`` minus it."""
        return float((n @ self.fixed_support).max()) + self.moving.radius + self.fixed.radius

    def directional(self, n: FloatArray, reach: float, i: int, k: int) -> float:
        """A lower bound of the separation along n (3,) (with its `reach`), so of the clearance, at every
        sample strictly between i and k: each extreme point's ``n·y`` at least the crossing of its two
        directional cones, ``(n·y_i + n·y_k − Σ_a |n_a| (A_k,a − A_i,a)) / 2``."""
        ends = n @ (self.points[i] + self.points[k])
        slack = np.abs(n) @ (self.axes[k] - self.axes[i])
        return 0.5 * float((ends - slack).min()) - reach


class _Motions:
    """The frames (S, F, 4, 4) of the samples (0 the inertial frame, 1 the base, 2 + k link k, in Σ_I),
    with how fast the clearances of pairs of solids can change (`cone`) and the solids' coal transforms
    at the samples.

    The clearance of A and B (their cores' signed distance minus both radii) is a function of one's pose
    in the other's frame alone. For convex shapes it is ``max over unit n of (min_B n·y − max_A n·x)``
    (support values, with the radii; apart or penetrating), so for every n the separation along n bounds
    it below, and moving every point at most m changes each support value at most m. Hence, with the
    solid in the higher frame (a link's over the body's over the inertial frame's) moving in the other's:

    - cone: between consecutive samples the clearance changes by at most `_moves`' largest move, so at
      sample j it is at least ``d_i − |C_j − C_i|`` (C the cumulative sum of those moves, d_i coal's
      value at sample i);
    - direction: the separation along a unit n fixed in the fixed solid's frame is ``min_e n·y_e`` over
      the moving solid's extreme points y_e (whose hull with the radius is the solid) less a constant,
      and n·y_e changes between consecutive samples by at most ``Σ_a |n_a| |Δy_e,a|``, so at sample j
      it is at least ``n·y_e,i − Σ_a |n_a| |A_e,j,a − A_e,i,a|`` (A_e the cumulative sums of |Δy_e|):
      with coal's normal n_i at sample i, a bound that stays tight where the solid moves much but not
      towards the other (a link turning about the normal, or its end near the other at rest);
      see `_Cone.directional`."""

    def __init__(self, frames: FloatArray, chain: FloatArray, inertial: dict[int, Any]) -> None:
        self.frames = frames
        self.chain = chain  # (S, N+1, 4, 4): frame 2 + k in the base frame is chain[:, k]
        self._moves = {(key, 0): moved for key, moved in inertial.items()}
        self._cones: dict[tuple[int, int], tuple[FloatArray, FloatArray, FloatArray]] = {}
        self._placed: dict[int, _Placed] = {}

    def relative(self, frame: int, seen_from: int) -> FloatArray:
        """Frame `frame` in frame `seen_from` at every sample (S, 4, 4)."""
        if seen_from == 0:
            return np.asarray(self.frames[:, frame])
        if seen_from == 1 and frame >= 2:
            return np.asarray(self.chain[:, frame - 2])
        if frame == seen_from:
            return np.broadcast_to(np.eye(4), (self.frames.shape[0], 4, 4))
        return np.asarray(_inverse(self.frames[:, seen_from]) @ self.frames[:, frame])

    def cone(self, A: _Solid, B: _Solid) -> _Cone:
        """How fast the clearance of A and B can change along the samples."""
        moving, fixed = (B, A) if B.frame >= A.frame else (A, B)
        key = (id(moving), fixed.frame)
        if key not in self._cones:
            moved = self._moves.get(key)
            if moved is None:
                moved = _moves(self.relative(moving.frame, fixed.frame), moving.extremes, moving.radius)
            move, axes, points = moved
            C = np.concatenate([[0.0], np.cumsum(move)])
            sums = np.concatenate([np.zeros((1, *axes.shape[1:])), np.cumsum(axes, axis=0)])
            self._cones[key] = (C, sums, points)
        C, axes, points = self._cones[key]
        return _Cone(moving, fixed, fixed is A, C, axes, points, np.ascontiguousarray(fixed.extremes.T))

    def placed(self, solid: _Solid) -> _Placed:
        """coal's transforms of `solid` at the samples."""
        got = self._placed.get(id(solid))
        if got is None:
            S = self.frames.shape[0]
            if solid.frame == 0:
                M = solid.placement[None]
            else:
                M = _tall_product(self.frames[:, solid.frame].reshape(4 * S, 4), solid.placement).reshape(
                    S, 4, 4
                )
            got = self._placed[id(solid)] = _Placed(M, S)
        return got


class _Placed:
    """coal's transforms of a solid at the samples, made when first asked for (one for the inertial
    frame's solids, the same at every sample)."""

    __slots__ = ("R", "made", "t")

    def __init__(self, M: FloatArray, S: int) -> None:
        self.R, self.t = np.ascontiguousarray(M[:, :3, :3]), np.ascontiguousarray(M[:, :3, 3])
        self.made: list[Any] = [None] * S if M.shape[0] > 1 else [coal.Transform3s(self.R[0], self.t[0])] * S

    def at(self, sample: int) -> Any:
        made = self.made[sample]
        if made is None:
            made = self.made[sample] = coal.Transform3s(self.R[sample], self.t[sample])
        return made


# --- one category of pairs ------------------------------------------------------------------------


class _Counter:
    calls = 0


def _distance(A: _Solid, B: _Solid, TA: Any, TB: Any, counter: _Counter | None = None) -> float:
    """coal's signed distance of A and B at coal transforms TA, TB of their shapes, minus the boxes'
    rounding: the clearance [m]."""
    d = coal.distance(A.geometry, TA, B.geometry, TB, _REQUEST, coal.DistanceResult())
    if counter is not None:
        counter.calls += 1
    return float(d) - A.rounding - B.rounding


def _exact(A: _Solid, B: _Solid, FA: FloatArray, FB: FloatArray, counter: _Counter | None = None) -> float:
    """The clearance [m] of A and B in their frames' transforms FA, FB (4, 4) (`_distance`)."""
    MA, MB = FA @ A.placement, FB @ B.placement
    TA, TB = coal.Transform3s(MA[:3, :3], MA[:3, 3]), coal.Transform3s(MB[:3, :3], MB[:3, 3])
    return _distance(A, B, TA, TB, counter)


def _category(
    first: list[_Solid],
    second: list[_Solid],
    pairs: list[tuple[int, int]],
    motions: _Motions,
    counter: _Counter,
) -> tuple[tuple[float, int, int] | None, tuple[int, str] | None]:
    """The least clearance over the samples and pairs (value, sample, pair index) and the first sample
    with a contact (sample, what), each None when there is none.

    Branch and bound on runs of samples: coal's values d_i, d_k at a run's ends bound every clearance
    strictly inside it below by ``(d_i + d_k − (C_k − C_i)) / 2`` (the lower of the two cones of
    `_Motions`, at their crossing), and where that is not enough on a run of more than REFINE_RUN
    samples, also by the separations along coal's normals at both ends (`_Cone.directional`). Runs of
    all pairs are taken in increasing order of their bound, each cut at the sample nearest the cones'
    crossing (coal evaluates it), until the lowest bound left is >= the least clearance found less
    PRUNE_TOL: every sample not evaluated then has a clearance >= that, so the least is exact over all
    (sample, pair) entries (to PRUNE_TOL). If it is <= PRUNE_TOL, each pair's first contact is searched in
    sample order (runs halved, skipped where their bound is > 0), before the earliest found so far."""
    if not pairs:
        return None, None
    S = motions.frames.shape[0]
    last = S - 1
    solids = [(first[i], second[j]) for i, j in pairs]
    cones = [motions.cone(A, B) for A, B in solids]
    placed = [(motions.placed(A), motions.placed(B)) for A, B in solids]
    values: list[dict[int, float]] = [{} for _ in pairs]
    normals: list[dict[int, Any]] = [{} for _ in pairs]  # coal's (o1 -> o2, in Σ_I), then in the fixed frame

    def exact(p: int, smp: int) -> float:
        """coal's clearance of pair p at sample smp (kept, with coal's normal)."""
        got = values[p].get(smp)
        if got is None:
            A, B = solids[p]
            PA, PB = placed[p]
            result = coal.DistanceResult()
            d = coal.distance(A.geometry, PA.at(smp), B.geometry, PB.at(smp), _REQUEST, result)
            counter.calls += 1
            got = values[p][smp] = float(d) - A.rounding - B.rounding
            normals[p][smp] = result
        return got

    def normal(p: int, smp: int) -> tuple[FloatArray, float] | None:
        """The unit normal (3,) at sample smp in the fixed frame (from the fixed solid to the moving one),
        with its `_Cone.reach`; None if coal gave none."""
        got = normals[p][smp]
        if isinstance(got, coal.DistanceResult):
            cone = cones[p]
            n = got.normal @ motions.frames[smp, cone.fixed.frame, :3, :3]
            size = math.sqrt(float(n @ n))
            got = None
            if size > 0.5:
                n = n / (size if cone.fixed_first else -size)
                got = (n, cone.reach(n))
            normals[p][smp] = got
        return got

    def bound(p: int, i: int, k: int) -> float:
        """The cones' lower bound of the clearances of pair p strictly between samples i and k."""
        C = cones[p].C
        return 0.5 * (values[p][i] + values[p][k] - (C[k] - C[i]))

    def refined(p: int, i: int, k: int, lb: float) -> float:
        """`bound`'s lb, raised by the directional bounds along the normals at i and k."""
        for smp in (i, k):
            got = normal(p, smp)
            if got is not None:
                lb = max(lb, cones[p].directional(got[0], got[1], i, k))
        return lb

    best, best_at = math.inf, (0, 0)
    heap: list[tuple[float, int, int, int]] = []
    for p in range(len(pairs)):
        for smp in (0, last):
            if exact(p, smp) < best:
                best, best_at = values[p][smp], (smp, p)
        if last > 1:
            heap.append((bound(p, 0, last), p, 0, last))
    heapq.heapify(heap)
    while heap and heap[0][0] < best - PRUNE_TOL:
        lb, p, i, k = heapq.heappop(heap)
        if k - i > REFINE_RUN and refined(p, i, k, lb) >= best - PRUNE_TOL:
            continue
        C = cones[p].C
        crossing = 0.5 * (values[p][i] - values[p][k] + C[i] + C[k])
        m = min(k - 1, i + 1 + int(C[i + 1 : k].searchsorted(crossing)))
        if exact(p, m) < best:
            best, best_at = values[p][m], (m, p)
        for a, b in ((i, m), (m, k)):
            if b - a > 1:
                lb = bound(p, a, b)
                if lb < best - PRUNE_TOL:
                    heapq.heappush(heap, (lb, p, a, b))

    contact: tuple[int, str] | None = None
    if best <= PRUNE_TOL:  # else every entry left has a clearance >= best − PRUNE_TOL > 0

        def search(p: int, a: int, b: int) -> int | None:
            """The first sample in (a, b] of pair p with a contact (d_a > 0 known), or None."""
            exact(p, b)
            if b - a > 1 and refined(p, a, b, bound(p, a, b)) <= 0.0:
                m = (a + b) // 2
                exact(p, m)
                found = search(p, a, m)
                if found is not None or values[p][m] <= 0.0:
                    return found
                return search(p, m, b)
            return b if values[p][b] <= 0.0 else None

        limit = S  # a later pair's contact must come before the earliest so far
        for p in range(len(pairs)):
            if limit == 0:
                break
            found = 0 if exact(p, 0) <= 0.0 else (search(p, 0, limit - 1) if limit > 1 else None)
            if found is not None and found < limit:
                limit = found
                A, B = solids[p]
                contact = (found, f"{A.label} vs {B.label}")
    smp, p = best_at
    return (best, smp, p), contact


# --- the check ------------------------------------------------------------------------------------


def check_floating_path(
    problem: Problem,
    Q: FloatArray,
    poses: FloatArray | None,
    max_motion: float = MAX_MOTION,
    attitude_limit_rad: float | None = None,
) -> OracleReport:
    """Check path Q (P, N) [rad] of `problem` with its stored base poses (P, 7) ``[w, x, y, z, r]``
    (None for a fixed base, or to skip the comparison) along the continuous motion: the base integrated
    by the oracle from the identity (`_path_steps`), samples at most `max_motion` [m] apart for every
    point of the arm and the body (`_sample_path`), clearances by coal (see the module docstring)."""
    t0 = time.perf_counter()
    Q = np.atleast_2d(np.asarray(Q, dtype=np.float64))
    model = FloatingModel(problem)
    body = _shape_solids(problem.body, 1, "body")
    obstacles = _shape_solids(problem.obstacles, 0, "obstacle")
    capsules = _capsule_solids(problem)
    tracker = _Tracker(capsules, body)

    steps = _path_steps(model, Q)
    samples = _sample_path(steps, model, tracker, Q, max_motion)
    frames = samples.frames
    B = frames[:, 1]
    S = B.shape[0]

    integrated = np.array([_pose_vector(Tn) for Tn in steps.starts[steps.first]])
    node_errors = np.zeros(Q.shape[0])
    quat_err = pos_err = 0.0
    if poses is not None:
        stored = np.asarray(poses, dtype=np.float64)
        if stored.shape != (Q.shape[0], 7):
            raise ValueError(f"expected ({Q.shape[0]}, 7) base poses, got {stored.shape}")
        sign = np.where(np.sum(stored[:, :4] * integrated[:, :4], axis=1) < 0.0, -1.0, 1.0)
        quat_off = np.abs(sign[:, None] * stored[:, :4] - integrated[:, :4]).max(axis=1)
        pos_off = np.abs(stored[:, 4:] - integrated[:, 4:]).max(axis=1)
        node_errors = np.maximum(quat_off, pos_off)
        quat_err, pos_err = float(quat_off.max()), float(pos_off.max())

    counter = _Counter()
    motions = _Motions(frames, samples.chain, samples.moves)
    n_obs, n_body, n_caps = len(obstacles), len(body), len(capsules)
    off_body = [c for c in range(n_caps) if int(problem.chain.capsule_links[c]) not in problem.mounted_links]
    categories = {
        "links_obstacles": (capsules, obstacles, [(c, o) for c in range(n_caps) for o in range(n_obs)]),
        "body_obstacles": (body, obstacles, [(b, o) for b in range(n_body) for o in range(n_obs)]),
        "links_body": (capsules, body, [(c, b) for c in off_body for b in range(n_body)]),
        "link_pairs": (capsules, capsules, [(int(i), int(j)) for i, j in problem.pairs]),
    }
    closest: dict[str, Closest] = {}
    contacts: list[tuple[int, str]] = []
    for name, (first, second, pairs) in categories.items():
        least, contact = _category(first, second, pairs, motions, counter)
        if least is None:
            closest[name] = Closest()
        else:
            value, smp, p = least
            closest[name] = Closest(value, pairs[p], int(samples.edge[smp]), float(samples.s[smp]))
        if contact is not None:
            contacts.append(contact)
    first_contact = None
    if contacts:
        smp, what = min(contacts, key=lambda c: c[0])
        first_contact = (int(samples.edge[smp]), float(samples.s[smp]), what)
    return OracleReport(
        samples=S,
        max_sample_motion=samples.largest,
        base_pose_error=max(quat_err, pos_err),
        base_quat_error=quat_err,
        base_position_error=pos_err,
        node_pose_errors=node_errors,
        integrated_poses=integrated,
        links_obstacles=closest["links_obstacles"],
        body_obstacles=closest["body_obstacles"],
        links_body=closest["links_body"],
        link_pairs=closest["link_pairs"],
        max_attitude_change_rad=float(_angle(B[:, :3, :3]).max()),
        attitude_limit_rad=attitude_limit_rad,
        first_contact=first_contact,
        coal_calls=counter.calls,
        seconds=time.perf_counter() - t0,
    )


def check_plan_document(
    path_json: dict[str, Any],
    problem: Problem,
    max_motion: float = MAX_MOTION,
    attitude_limit_rad: float | None = None,
) -> OracleReport:
    """`check_floating_path` of a path.json document's path nodes (``joints_deg``, and for a free-floating
    base ``base.quat_wxyz`` and ``base.position_m``) planned for `problem`."""
    nodes = path_json["path"]
    Q = np.radians(np.array([node["joints_deg"] for node in nodes], dtype=np.float64))
    poses = None
    if problem.mass is not None:
        poses = np.array(
            [[*node["base"]["quat_wxyz"], *node["base"]["position_m"]] for node in nodes], dtype=np.float64
        )
    return check_floating_path(problem, Q, poses, max_motion, attitude_limit_rad)
