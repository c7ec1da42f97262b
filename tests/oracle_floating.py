"""An independent dense checker ("oracle") of paths planned on a free-floating base.

It re-derives what a free-floating path does from the problem's plain arrays alone, with other
libraries and other numerics than the planner and the verifier (it imports none of their kernels:
only the value types `Problem`, `Chain`, `Shapes` and `MassProperties`, whose arrays it reads):

- the spacecraft's motion from pinocchio: a free-flyer root joint carrying the spacecraft, then the
  chain's revolute-z joints; at every configuration the base's body twist solves "centroidal momentum
  = 0" (``A_g(q) [v_b; q̇] = 0``, `pinocchio.computeCentroidalMap`), and the base pose is integrated along
  each straight joint-space edge by the fourth-order Gauss-Magnus method on SE(3) (`pinocchio.exp6`),
  not by RK4 on quaternions as the planner and the verifier do;
- clearances from coal (`coal.distance`) between the capsules, the spacecraft's body shapes and the
  obstacles, placed by the integrated base pose (not the stored one), at samples of the continuous
  motion at most `max_motion` [m] apart for every point of the arm and of the body.

It is a dense sampler, not a certificate: between two samples a clearance can dip below both by up to
about the motion between them. Its minima are exact (coal) over the samples; a cheap numpy lower bound
(ball covers, `_lower_bounds`) only decides which (sample, pair) entries coal must evaluate.

Conventions (as `spacearm_cli.core.types.Chain` documents them): joint i's frame is the previous one
(the base frame for i = 0) times ``origins[i] · RotZ(q_i)``; the end-effector's is frame N times
``origins[N]``. A base pose is ``[w, x, y, z, r_x, r_y, r_z]``: the attitude quaternion (base to
inertial, scalar first) and the base origin in the inertial frame [m]; node 0 is the identity.
"""

from __future__ import annotations

import dataclasses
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

MAX_MOTION = 1e-3  # [m] default largest motion of any point between consecutive samples
# The coarsest integration step: no joint turns more than this [rad] between two grid points, so that the
# fourth-order Magnus steps are accurate to round-off even on the coarse first pass of an edge.
MAX_JOINT_STEP = 0.02
SAFETY = 1.25  # refining an interval: pieces = ceil(SAFETY * motion / max_motion)
MAX_PASSES = 8  # refinements of an edge's samples before giving up (never reached in practice)
COVER_RADIUS = 0.01  # [m] largest ball covering a piece of a segment (lower bounds within ~1 cm)
MAX_SEGMENT_BALLS = 64  # a long segment gets at most this many balls (larger ones)
BOX_FACE_CELLS = 8  # a box face's cover: at most this many cells along each of its sides
CONTACT_SCAN = 1e-9  # [m] entries whose lower bound is at most this are checked for contact
GAUSS = (0.5 - math.sqrt(3.0) / 6.0, 0.5 + math.sqrt(3.0) / 6.0)  # Gauss-Legendre nodes on [0, 1]
MAGNUS_C = math.sqrt(3.0) / 12.0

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
    def min_links_obstacles(self) -> float:
        return self.links_obstacles.clearance

    @property
    def min_body_obstacles(self) -> float:
        return self.body_obstacles.clearance

    @property
    def body_obstacle_pair(self) -> tuple[int, int] | None:
        return self.body_obstacles.pair

    @property
    def min_links_body(self) -> float:
        return self.links_body.clearance

    @property
    def min_pairs(self) -> float:
        return self.link_pairs.clearance

    @property
    def min_clearance(self) -> float:
        """The least clearance of all four categories [m]."""
        return min(self.min_links_obstacles, self.min_body_obstacles, self.min_links_body, self.min_pairs)


# --- small SE(3) helpers (numpy, batched) ---------------------------------------------------------


def _rot_z(q: FloatArray) -> FloatArray:
    """RotZ(q) (K, 4, 4) for angles q (K,) [rad]."""
    out = np.zeros((q.shape[0], 4, 4))
    c, s = np.cos(q), np.sin(q)
    out[:, 0, 0], out[:, 0, 1], out[:, 1, 0], out[:, 1, 1] = c, -s, s, c
    out[:, 2, 2] = out[:, 3, 3] = 1.0
    return out


def chain_frames(origins: FloatArray, Q: FloatArray) -> FloatArray:
    """Joint frames 1..N and the end-effector frame (K, N+1, 4, 4) in the base frame, for K
    configurations Q (K, N) [rad] (batched matrix products; checked against pinocchio in the tests)."""
    Q = np.atleast_2d(np.asarray(Q, dtype=np.float64))
    n = origins.shape[0] - 1
    out = np.empty((Q.shape[0], n + 1, 4, 4))
    T = np.broadcast_to(np.eye(4), (Q.shape[0], 4, 4))
    for i in range(n + 1):
        T = T @ origins[i]
        if i < n:
            T = T @ _rot_z(Q[:, i])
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


def _rotation_gap(Ra: FloatArray, Rb: FloatArray) -> FloatArray:
    """``‖R_b − R_a‖_F / √2`` (...,), which bounds how far a unit vector turns between the two rotations
    (the spectral norm of R_b − R_a is 2 sin(θ/2) <= it)."""
    return np.linalg.norm(Rb - Ra, axis=(-2, -1)) / math.sqrt(2.0)


def _angle(R: FloatArray) -> FloatArray:
    """Rotation angles (...,) [rad] of rotations R (..., 3, 3) from the identity, well conditioned:
    ``‖R − E‖_F = 2√2 sin(θ/2)``."""
    gap = np.linalg.norm(R - np.eye(3), axis=(-2, -1)) / (2.0 * math.sqrt(2.0))
    return 2.0 * np.arcsin(np.minimum(1.0, gap))


def _ad(x1: FloatArray, x2: FloatArray) -> FloatArray:
    """The se(3) brackets [x1, x2] (K, 6) of twists ``[v; ω]`` (K, 6) (the matrix commutators of their
    hats): ``[ω1 × v2 − ω2 × v1; ω1 × ω2]``."""
    v1, w1, v2, w2 = x1[:, :3], x1[:, 3:], x2[:, :3], x2[:, 3:]
    return np.concatenate([np.cross(w1, v2) - np.cross(w2, v1), np.cross(w1, w2)], axis=1)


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
        parameter, at joints Q (K, N) moving at dq (N,): zero centroidal momentum, ``A_b x = −A_q dq`` with
        ``A_g = [A_b A_q]`` pinocchio's centroidal map (free-flyer velocities are in the local frame, so the
        twist, the same at every base pose, is computed with the base at the identity)."""
        if not self.floating:
            return np.zeros((Q.shape[0], 6))
        A = np.empty((Q.shape[0], 6, 6 + self.n))
        for k in range(Q.shape[0]):
            self._q[7:] = Q[k]
            A[k] = pin.computeCentroidalMap(self.model, self.data, self._q)
        twists = np.linalg.solve(A[:, :, :6], -(A[:, :, 6:] @ dq)[..., None])[..., 0]
        return np.asarray(twists, dtype=np.float64)

    def integrate(self, q0: FloatArray, dq: FloatArray, T0: FloatArray, s: FloatArray) -> FloatArray:
        """Base transforms (len(s), 4, 4) along the edge q(s) = q0 + s dq at the increasing parameters s
        (s[0] the start, at transform T0): fourth-order Gauss-Magnus on SE(3), ``T' = T ξ̂(s)``:
        ``T_{j+1} = T_j exp(h/2 (ξ1 + ξ2) + √3/12 h² [ξ1, ξ2])`` with ξ at the two Gauss nodes of step j."""
        out = np.empty((s.shape[0], 4, 4))
        out[0] = T0
        if not self.floating or not np.any(dq):
            out[1:] = T0
            return out
        h = np.diff(s)
        nodes = np.concatenate([s[:-1] + GAUSS[0] * h, s[:-1] + GAUSS[1] * h])
        xi = self.base_twists(q0 + nodes[:, None] * dq, dq)
        x1, x2 = xi[: h.shape[0]], xi[h.shape[0] :]
        omega = 0.5 * h[:, None] * (x1 + x2) + (MAGNUS_C * h * h)[:, None] * _ad(x1, x2)
        T = pin.SE3(T0)
        for j in range(h.shape[0]):
            T = T * pin.exp6(omega[j])
            out[j + 1] = T.homogeneous
        return out


def edge_grid(dq: FloatArray) -> FloatArray:
    """The coarse grid of an edge (a start for the sampling, the grid of `integrate_path`): equal steps
    turning no joint more than MAX_JOINT_STEP, at least two."""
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
    segment a-b, a point when a == b, or a solid box), its radius (a box's rounding), its coal geometry
    placed in its frame, its cover (balls containing the core) and its extreme points (whose motion
    bounds every core point's)."""

    kind: str  # "segment" (spheres and capsules) or "box"
    frame: int
    label: str
    radius: float
    a: FloatArray
    b: FloatArray
    centre: FloatArray
    rotation: FloatArray
    half: FloatArray
    cover: FloatArray  # (K, 3) ball centres in the frame
    cover_radii: FloatArray  # (K,)
    extremes: FloatArray  # (E, 3)
    geometry: Any
    placement: FloatArray  # (4, 4) coal's shape in the frame
    rounding: float  # subtracted from coal's distance (a box's rounding; coal's spheres hold their r)


def _segment_solid(a: FloatArray, b: FloatArray, r: float, frame: int, label: str) -> _Solid:
    """A sphere (a == b) or a capsule of radius r about the segment a-b."""
    a, b = np.array(a, dtype=np.float64), np.array(b, dtype=np.float64)
    length = float(np.linalg.norm(b - a))
    k = min(MAX_SEGMENT_BALLS, max(1, math.ceil(length / (2.0 * COVER_RADIUS)))) if length > 0 else 1
    t = (np.arange(k) + 0.5) / k
    cover = a + t[:, None] * (b - a)
    if length > 0.0:
        geometry: Any = coal.Capsule(float(r), length)
        placement = _transform(_rotation_onto((b - a) / length), 0.5 * (a + b))
    else:
        geometry = coal.Sphere(float(r))
        placement = _transform(np.eye(3), a)
    empty = np.zeros(3)
    return _Solid(
        "segment",
        frame,
        label,
        float(r),
        a,
        b,
        empty,
        np.eye(3),
        empty,
        cover,
        np.full(k, 0.5 * length / k),
        np.stack([a, b]),
        geometry,
        placement,
        0.0,
    )


def _box_solid(row: FloatArray, frame: int, label: str) -> _Solid:
    """A box row ``[c (3), R (9, row-major, box to frame), h (3), r]``; its cover is of its surface
    (`_direction` handles the other shape lying inside it)."""
    c, R, h, r = row[:3].copy(), row[3:12].reshape(3, 3).copy(), row[12:15].copy(), float(row[15])
    centres, radii = [], []
    for axis in range(3):
        u, v = [i for i in range(3) if i != axis]
        nu = min(BOX_FACE_CELLS, max(1, math.ceil(h[u] / COVER_RADIUS)))
        nv = min(BOX_FACE_CELLS, max(1, math.ceil(h[v] / COVER_RADIUS)))
        gu = (2.0 * (np.arange(nu) + 0.5) / nu - 1.0) * h[u]
        gv = (2.0 * (np.arange(nv) + 0.5) / nv - 1.0) * h[v]
        for sign in (-1.0, 1.0):
            pts = np.zeros((nu * nv, 3))
            pts[:, axis] = sign * h[axis]
            pts[:, u] = np.repeat(gu, nv)
            pts[:, v] = np.tile(gv, nu)
            centres.append(pts)
            radii.append(np.full(nu * nv, math.hypot(h[u] / nu, h[v] / nv)))
    local = np.concatenate(centres)
    corners = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], dtype=np.float64) * h
    return _Solid(
        "box",
        frame,
        label,
        r,
        c,
        c,
        c,
        R,
        h,
        c + local @ R.T,
        np.concatenate(radii),
        c + corners @ R.T,
        coal.Box(*(2.0 * h)),
        _transform(R, c),
        r,
    )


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


# --- the cheap lower bound ------------------------------------------------------------------------


def _to_frame(T: FloatArray, X: FloatArray) -> FloatArray:
    """Points X (S|1, K, 3) in Σ_I into the frames T (S|1, 4, 4): ``Rᵀ (x − p)``."""
    return (X - T[:, None, :3, 3]) @ T[:, :3, :3]


def _from_frame(T: FloatArray, X: FloatArray) -> FloatArray:
    """Points X (K, 3) of the frames T (S|1, 4, 4) into Σ_I: (S|1, K, 3)."""
    return X @ np.swapaxes(T[:, :3, :3], -1, -2) + T[:, None, :3, 3]


def _core_distance(solid: _Solid, Y: FloatArray) -> FloatArray:
    """Distance (...) from points Y (..., 3), in the solid's frame, to its core (0 inside a box)."""
    if solid.kind == "box":
        local = (Y - solid.centre) @ solid.rotation  # Rᵀ (y − c), row-wise
        return np.linalg.norm(np.maximum(np.abs(local) - solid.half, 0.0), axis=-1)
    ab = solid.b - solid.a
    w = Y - solid.a
    L2 = float(ab @ ab)
    if L2 == 0.0:
        return np.linalg.norm(w, axis=-1)
    t = np.clip((w @ ab) / L2, 0.0, 1.0)
    return np.linalg.norm(w - t[..., None] * ab, axis=-1)


def _direction(src: _Solid, tgt: _Solid, frames: FloatArray) -> FloatArray:
    """A lower bound (S,) on the distance of src's and tgt's cores minus both radii (their clearance when
    the cores are apart) from src's cover: for every ball (centre c, radius ρ) of it,
    ``d(c, core_tgt) − ρ``, least over the balls, minus both radii.

    Sound because src's core lies in the union of its balls: any core point x of src is within ρ of
    some centre c, so ``|x − y| >= |c − y| − ρ >= d(c, core_tgt) − ρ`` for every y of tgt's core, and the
    clearance is the distance of the cores minus both radii. A box's cover is of its surface only: if
    the cores are apart, their distance is attained on src's surface; if tgt's core meets src's surface,
    some ball holds a point of it and the bound is <= 0; the one case left, tgt's core inside the box,
    is caught by its anchor point being in the box (then -inf)."""
    Fs = frames[:, src.frame] if src.frame else frames[:1, 0]
    Ft = frames[:, tgt.frame] if tgt.frame else frames[:1, 0]
    X = _to_frame(Ft, _from_frame(Fs, src.cover))
    lb = (_core_distance(tgt, X) - src.cover_radii).min(axis=-1) - src.radius - tgt.radius
    if src.kind == "box":
        anchor = _to_frame(Fs, _from_frame(Ft, tgt.a[None]))
        lb = np.where(_core_distance(src, anchor)[..., 0] <= 0.0, -np.inf, lb)
    return np.broadcast_to(lb, (frames.shape[0],))


def _lower_bound(A: _Solid, B: _Solid, frames: FloatArray) -> FloatArray:
    """A lower bound (S,) on the clearance of A and B at every sample: from the cover of the side with the
    smaller balls (a sphere's is exact), both sides' (the larger bound) for two boxes.

    The clearance is the cores' signed distance minus both radii (coal's distance of the shapes grown by
    their radii is exactly that), so it is below −(r_A + r_B) only when the cores overlap, where the
    distance bounds of `_direction` say nothing about how deep: a bound <= −(r_A + r_B) becomes −inf."""
    if A.kind == "box" and B.kind == "box":
        lb = np.maximum(_direction(A, B, frames), _direction(B, A, frames))
    elif B.kind == "box" or (A.kind != "box" and A.cover_radii.max() <= B.cover_radii.max()):
        lb = _direction(A, B, frames)
    else:
        lb = _direction(B, A, frames)
    return np.where(lb > -(A.radius + B.radius), lb, -np.inf)


# --- one category of pairs ------------------------------------------------------------------------


class _Counter:
    calls = 0


def _exact(A: _Solid, B: _Solid, FA: FloatArray, FB: FloatArray, counter: _Counter | None = None) -> float:
    """coal's signed distance of A and B in their frames' transforms FA, FB (4, 4), minus the boxes'
    rounding: the clearance [m]."""
    MA, MB = FA @ A.placement, FB @ B.placement
    result = coal.DistanceResult()
    d = coal.distance(
        A.geometry,
        coal.Transform3s(MA[:3, :3], MA[:3, 3]),
        B.geometry,
        coal.Transform3s(MB[:3, :3], MB[:3, 3]),
        _REQUEST,
        result,
    )
    if counter is not None:
        counter.calls += 1
    return float(d) - A.rounding - B.rounding


def _category(
    first: list[_Solid],
    second: list[_Solid],
    pairs: list[tuple[int, int]],
    frames: FloatArray,
    counter: _Counter,
) -> tuple[tuple[float, int, int] | None, tuple[int, str] | None]:
    """The least clearance over the samples and pairs (value, sample, pair index) and the first sample
    with a contact (sample, what), each None when there is none.

    The prefilter (instead of a fixed "call coal below 5 cm" threshold, which would leave the least
    clearance of a path that stays farther unknown): a (sample, pair) entry is evaluated by coal only when
    its lower bound (`_lower_bound`: sound, and −inf wherever the cores may overlap, so that every
    possible penetration is evaluated) could matter. For contacts, every entry with a bound <=
    CONTACT_SCAN, in sample order until the first contact: an entry with a larger bound has a positive
    clearance. For the least
    clearance, branch and bound: entries in increasing order of their bound, stopping at the first whose
    bound is >= the least clearance found so far (every entry left has a clearance >= its bound >= that
    least); the least is then exact over all entries, though coal sees only those within the bound's
    slack (about COVER_RADIUS) of it.
    """
    if not pairs:
        return None, None
    S = frames.shape[0]
    lbs = np.empty((S, len(pairs)))
    for p, (i, j) in enumerate(pairs):
        lbs[:, p] = _lower_bound(first[i], second[j], frames)
    cache: dict[int, float] = {}

    def exact(flat: int) -> float:
        if flat not in cache:
            smp, p = divmod(flat, len(pairs))
            A, B = first[pairs[p][0]], second[pairs[p][1]]
            cache[flat] = _exact(A, B, frames[smp, A.frame], frames[smp, B.frame], counter)
        return cache[flat]

    flat_lb = lbs.ravel()
    contact: tuple[int, str] | None = None
    for f in np.flatnonzero(flat_lb <= CONTACT_SCAN):  # row-major: in sample order
        if exact(int(f)) <= 0.0:
            smp, p = divmod(int(f), len(pairs))
            contact = (smp, f"{first[pairs[p][0]].label} vs {second[pairs[p][1]].label}")
            break
    start = int(np.argmin(flat_lb))
    best_f, best = start, exact(start)
    if cache:
        f_min = min(cache, key=cache.__getitem__)
        if cache[f_min] < best:
            best_f, best = f_min, cache[f_min]
    todo = np.flatnonzero(flat_lb < best)
    for f in todo[np.argsort(flat_lb[todo], kind="stable")]:
        if flat_lb[f] >= best:
            break
        d = exact(int(f))
        if d < best:
            best_f, best = int(f), d
    smp, p = divmod(best_f, len(pairs))
    return (best, smp, p), contact


# --- sampling -------------------------------------------------------------------------------------


class _Tracker:
    """The points whose motion bounds every point's: the capsules' axis ends (rigid in their links'
    frames) and the body shapes' extreme points (in the base frame), with the radii that turn with them.

    A rigid motion moves the point x by ``(R' − R) x + (p' − p)``, convex in x, so over a segment or a
    box the largest move is at an end or a corner; a point within r of the core moves at most r ‖R' − R‖₂
    (<= r `_rotation_gap`) more."""

    def __init__(self, problem: Problem, body: list[_Solid]) -> None:
        chain = problem.chain
        self.links = np.array(chain.capsule_links, dtype=np.int64)
        self.ends = np.array(chain.segments, dtype=np.float64)  # (C, 2, 3)
        self.radii = np.array(chain.link_radii, dtype=np.float64)
        self.body_points = np.concatenate([s.extremes for s in body]) if body else np.empty((0, 3))
        self.body_radius = max((s.radius for s in body), default=0.0)

    def motion(self, poses: FloatArray, F_b: FloatArray) -> FloatArray:
        """The largest motion [m] of any point between consecutive samples (S−1,), given the base
        transforms (S, 4, 4) and the chain's frames in the base frame (S, N+1, 4, 4)."""
        out = np.zeros(poses.shape[0] - 1)
        if self.links.size:
            F = poses[:, None] @ F_b[:, self.links]  # (S, C, 4, 4) each capsule's link in Σ_I
            X = np.einsum("scij,cej->scei", F[..., :3, :3], self.ends) + F[:, :, None, :3, 3]
            move = np.linalg.norm(np.diff(X, axis=0), axis=-1).max(axis=-1)  # (S−1, C)
            turn = _rotation_gap(F[:-1, :, :3, :3], F[1:, :, :3, :3])
            out = np.maximum(out, (move + self.radii * turn).max(axis=-1))
        if self.body_points.shape[0]:
            X = np.einsum("sij,ej->sei", poses[:, :3, :3], self.body_points) + poses[:, None, :3, 3]
            move = np.linalg.norm(np.diff(X, axis=0), axis=-1).max(axis=-1)
            turn = _rotation_gap(poses[:-1, :3, :3], poses[1:, :3, :3])
            out = np.maximum(out, move + self.body_radius * turn)
        return out


def _refined(s: FloatArray, pieces: NDArray[np.int64]) -> FloatArray:
    """The grid s with interval j cut into pieces[j] equal ones."""
    parts = [np.linspace(s[j], s[j + 1], m + 1)[:-1] for j, m in enumerate(pieces)]
    return np.concatenate([*parts, s[-1:]])


def _sample_edge(
    model: FloatingModel, tracker: _Tracker, q0: FloatArray, q1: FloatArray, T0: FloatArray, max_motion: float
) -> tuple[FloatArray, FloatArray, FloatArray, float]:
    """The samples of edge q0 -> q1 from base transform T0: (s (S,), base transforms (S, 4, 4), chain
    frames in the base frame (S, N+1, 4, 4), the largest motion between consecutive samples [m]).

    From `edge_grid`, each interval whose measured motion exceeds max_motion is cut into
    ceil(SAFETY · motion / max_motion) pieces, the edge re-integrated on the new grid and measured again,
    until every interval moves every point at most max_motion."""
    dq = q1 - q0
    s = edge_grid(dq)
    for _ in range(MAX_PASSES):
        poses = model.integrate(q0, dq, T0, s)
        F_b = chain_frames(model.origins, q0 + s[:, None] * dq)
        motion = tracker.motion(poses, F_b)
        over = motion > max_motion
        if not np.any(over):
            return s, poses, F_b, float(motion.max(initial=0.0))
        pieces = np.where(over, np.ceil(SAFETY * motion / max_motion), 1).astype(np.int64)
        s = _refined(s, pieces)
    raise RuntimeError(f"edge sampling did not converge to {max_motion} m in {MAX_PASSES} passes")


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
    by the oracle from the identity (`FloatingModel.integrate`), samples at most `max_motion` [m] apart
    for every point of the arm and the body, clearances by coal (see the module docstring)."""
    t0 = time.perf_counter()
    Q = np.atleast_2d(np.asarray(Q, dtype=np.float64))
    model = FloatingModel(problem)
    body = _shape_solids(problem.body, 1, "body")
    obstacles = _shape_solids(problem.obstacles, 0, "obstacle")
    capsules = _capsule_solids(problem)
    tracker = _Tracker(problem, body)

    T = np.eye(4)
    nodes = [T]
    where_edge, where_s, base_T, chain_F = [], [], [], []
    largest = 0.0
    for k in range(Q.shape[0] - 1):
        s, edge_poses, F_b, motion = _sample_edge(model, tracker, Q[k], Q[k + 1], T, max_motion)
        keep = slice(0, None) if k == 0 else slice(1, None)
        where_edge.append(np.full(s[keep].shape[0], k))
        where_s.append(s[keep])
        base_T.append(edge_poses[keep])
        chain_F.append(F_b[keep])
        largest = max(largest, motion)
        T = edge_poses[-1]
        nodes.append(T)
    if Q.shape[0] == 1 or not base_T:
        where_edge, where_s = [np.zeros(1, dtype=np.int64)], [np.zeros(1)]
        base_T, chain_F = [T[None]], [chain_frames(model.origins, Q[:1])]
    edge_of, s_of = np.concatenate(where_edge), np.concatenate(where_s)
    B = np.concatenate(base_T)
    F_b = np.concatenate(chain_F)
    S = B.shape[0]
    frames = np.empty((S, 2 + model.n, 4, 4))
    frames[:, 0] = np.eye(4)
    frames[:, 1] = B
    frames[:, 2:] = B[:, None] @ F_b[:, : model.n]

    integrated = np.array([_pose_vector(Tn) for Tn in nodes])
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
        least, contact = _category(first, second, pairs, frames, counter)
        if least is None:
            closest[name] = Closest()
        else:
            value, smp, p = least
            closest[name] = Closest(value, pairs[p], int(edge_of[smp]), float(s_of[smp]))
        if contact is not None:
            contacts.append(contact)
    first_contact = None
    if contacts:
        smp, what = min(contacts, key=lambda c: c[0])
        first_contact = (int(edge_of[smp]), float(s_of[smp]), what)
    return OracleReport(
        samples=S,
        max_sample_motion=largest,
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
