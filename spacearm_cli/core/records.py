"""The typed records the compiled kernels take: the arm, the scene, the free-floating base, the goal.

A kernel's inputs are grouped into a few named tuples of plain arrays and numbers (numba compiles them
as structs), built once per problem by the functions below, so that a new piece of the world model is a
new field, not a new parameter threaded through every call. Each planner adds its own tree record and
parameter record (`planning.rrt`, `planning.rrt_connect`, `planning.rrt_star`).

Units: metres and radians; positions in the base frame of the arm (the inertial frame for a fixed
base) unless a field says otherwise.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from spacearm_cli.core.arrays import FloatArray


class ArmArrays(NamedTuple):
    """A serial chain of N revolute joints (`core.joints`: fixed transforms, then a turn about z), with
    its collision model: C capsules, each fixed in the frame of the link it belongs to.

    Attributes:
        rot: (N+1, 3, 3) the rotation of each fixed transform O_i, then of the end-effector's O_{N+1}.
        trans: (N+1, 3) their translations [m]: frame i's origin in frame i−1 (the end-effector's in N).
        segments: (C, 2, 3) each capsule's axis, its two end points in its link's frame [m].
        radii: (C,) each capsule's radius [m] (r_Li of Eq. 8-12 for a DH arm, one capsule per link).
        capsule_link: (C,) int64 the link (0-based) of each capsule, non-decreasing.
        link_span: (N+1,) int64 link i's capsules are ``link_span[i]:link_span[i+1]``.
        lengths: (N,) the distance of joint i's origin from joint i+1's (the end-effector's for i = N) [m].
        lo, hi: (N,) joint limits [rad], ``±inf`` where unlimited (Eq. 17).
        motion_bound: (C, N) W [m/rad]: no point of capsule c moves faster than ``Σ_j W[c, j] |q̇_j|``
            (see `motion_bound_np`).
    """

    rot: FloatArray
    trans: FloatArray
    segments: FloatArray
    radii: FloatArray
    capsule_link: np.ndarray
    link_span: np.ndarray
    lengths: FloatArray
    lo: FloatArray
    hi: FloatArray
    motion_bound: FloatArray


class ShapeArrays(NamedTuple):
    """A set of primitives as rows of plain numbers [m] (the row layouts are in `core.shapes`).

    Attributes:
        spheres: (M, 4) ``[x, y, z, r]``.
        capsules: (K, 7) ``[a (3), b (3), r]``.
        boxes: (B, 16) ``[c (3), R (9, row-major), half sizes (3), r]``.
    """

    spheres: FloatArray
    capsules: FloatArray
    boxes: FloatArray


class SphereTree(NamedTuple):
    """A bounding-sphere hierarchy over a scene's obstacles (`core.broad_phase`; no nodes: too few).

    Attributes:
        nodes: (K, 4) each node's bounding sphere ``[x, y, z, r]`` [m]; node 0 is the root, and every
            child comes after its parent.
        children: (K, 2) int64 the two children of an inner node, ``-1`` at a leaf.
        span: (K, 4) int64 a leaf's spheres are ``items[span[k, 0]:span[k, 1]]``, its capsules
            ``items[span[k, 1]:span[k, 2]]`` and its boxes ``items[span[k, 2]:span[k, 3]]``.
        items: (M,) int64 shape indices (`records.SceneArrays`), grouped by leaf.
    """

    nodes: FloatArray
    children: np.ndarray
    span: np.ndarray
    items: np.ndarray


class SceneArrays(NamedTuple):
    """Everything a link is checked against, and how close counts as touching.

    Attributes:
        obstacles: the obstacles, in the frame the arm's points are computed in.
        body: the spacecraft's own shapes, in the base frame (the arm's frame: they never move relative
            to joint 1, even on a free-floating base).
        body_capsules: (C,) bool: capsule c is checked against the body (the mounted links' are not).
        self_pairs: (P, 2) int64 capsule pairs (c < d, on links i < j) checked against each other.
        margin: an edge whose clearance falls to this [m] or below is rejected.
        max_steps: conservative-advancement steps per edge before it counts as undecided (not free).
        has_body: the body has shapes (derived; saves the kernels a look at its arrays).
        tree: the obstacles' bounding-sphere hierarchy (`core.broad_phase`), empty for a few obstacles.

    A "shape index" (the nearest thing to a link) counts the obstacles' spheres, capsules and boxes in
    that order, then the body's in the same order.
    """

    obstacles: ShapeArrays
    body: ShapeArrays
    body_capsules: np.ndarray
    self_pairs: np.ndarray
    margin: float
    max_steps: int
    has_body: bool
    tree: SphereTree


class MotionConstants(NamedTuple):
    """The constants of an arm and its masses in the proven bounds on a free-floating base's motion
    (`floating.bounds`, which builds them: `motion_constants`).

    Attributes:
        lever: (N, N) ``ℓ(j, k) = L(j, k) + |r_k|`` for j ≤ k (0 below the diagonal) [m].
        chain: (N, N) ``L(i, j)`` for i < j (0 elsewhere) [m].
        lam_max: (N,) λ_max(I_k) [kg m²].
        y_link: (N,) Y_k [m]; y_base: Y_b [m].
        lam: Λ [kg m²]; total_mass: M [kg].
    """

    lever: FloatArray
    chain: FloatArray
    lam_max: FloatArray
    y_link: FloatArray
    y_base: float
    lam: float
    total_mass: float


class BaseArrays(NamedTuple):
    """The spacecraft's mass model, for a free-floating base (Eq. 5-7); unit placeholders when fixed.

    Attributes:
        floating: True when the base moves with the arm (the other fields are then the real model).
        link_mass: (N,) [kg]; link_com: (N, 3) [m] in frame i; link_inertia: (N, 3, 3) [kg m²] about the
            link's centre of mass, frame-i axes.
        base_mass [kg], base_com (3,) [m] and base_inertia (3, 3) [kg m²], in the base frame.
        rk4_steps: RK4 steps integrating the base pose along an edge.
        bound: the constants of the proven bounds on the base's motion (`floating.bounds`).
        com: (3,) the system's centre of mass in Σ_I [m], fixed by zero linear momentum.
        max_attitude: the largest rotation angle [rad] of the base from its start attitude allowed
            anywhere along a motion (inf: no limit).
    """

    floating: bool
    link_mass: FloatArray
    link_com: FloatArray
    link_inertia: FloatArray
    base_mass: float
    base_com: FloatArray
    base_inertia: FloatArray
    rk4_steps: int
    bound: MotionConstants
    com: FloatArray
    max_attitude: float


class EdgeMotion(NamedTuple):
    """A free-floating base along one edge, as the integration writes it (`floating.momentum`).

    Attributes:
        quats: (S+1, 4) the attitude at the RK4 nodes s = k/S ``(w, x, y, z)``.
        pos: (S+1, 3) the base origin there, in Σ_I [m].
        speeds: (S, 2) proven bounds over each interval between nodes on the base's turning rate [rad]
            and on its centre of mass's speed in the base frame [m], per unit s (`floating.bounds`).
        end: (7,) the pose at s = 1 (`floating.pose`'s layout).
        error: (1,) an estimate of the end pose's integration error (`floating.momentum`).
    """

    quats: FloatArray
    pos: FloatArray
    speeds: FloatArray
    end: FloatArray
    error: FloatArray


class GoalArrays(NamedTuple):
    """The end-effector target p_Ed (3,) [m] in the inertial frame and the tolerance [m] (Step 7); for a
    full-pose target (`oriented`) also the end-effector frame's target rotation (3, 3), the angular
    tolerance [rad], and the length ℓ [m] that scales the orientation rows of the 6-D IK (`ik.pose`)."""

    target: FloatArray
    tolerance: float
    oriented: bool
    rotation: FloatArray
    angular_tolerance: float
    length: float


def motion_bound_np(origins: FloatArray, segments: FloatArray, capsule_links: np.ndarray) -> FloatArray:
    """(C, N) matrix W [m/rad]: no point of capsule c moves faster than ``Σ_j W[c, j] · |q̇_j|``.

    A point x of capsule c, on link i, is carried by joints 1..i; joint j turns it about an axis through
    p_j (frame j's origin), so its speed from joint j is ``|u_j × (x − p_j)| · |q̇_j| <= |x − p_j| ·
    |q̇_j|``. Along the chain ``|x − p_j| <= |p_{j+1} − p_j| + … + |p_i − p_{i−1}| + |x − p_i|``, where
    each step is the norm of a fixed translation and ``|x − p_i|`` is at most the farther end of the
    capsule's segment (the segment is convex): a bound that holds in every configuration. Joint j > i
    does not move link i, so ``W[c, j] = 0`` there. For a DH arm this is ``W[i, j] = L_j + … + L_i`` in
    link lengths.
    """
    origins = np.asarray(origins, dtype=np.float64)
    segments = np.asarray(segments, dtype=np.float64).reshape(-1, 2, 3)
    n = origins.shape[0] - 1
    steps = np.linalg.norm(origins[1:n, :3, 3], axis=1)  # |p_{k+1} − p_k|, k = 1..N−1
    ends = np.max(np.linalg.norm(segments, axis=2), axis=1) if segments.shape[0] else np.zeros(0)
    W = np.zeros((segments.shape[0], n))
    for c in range(segments.shape[0]):
        acc = float(ends[c])
        for j in range(int(capsule_links[c]), -1, -1):
            W[c, j] = acc
            if j > 0:
                acc += float(steps[j - 1])
    return W


def _read_only(a: np.ndarray, dtype: type = np.float64) -> np.ndarray:
    out: np.ndarray = np.array(a, dtype=dtype, order="C", copy=True)
    out.setflags(write=False)
    return out


def arm_arrays(
    origins: FloatArray,
    segments: FloatArray,
    capsule_links: np.ndarray,
    radii: FloatArray,
    limits: FloatArray,
) -> ArmArrays:
    """The arm record of a chain of z-axis joints (`joints.z_aligned`): read-only copies, with its link
    lengths and motion bounds. `origins` (N+1, 4, 4), capsules `segments` (C, 2, 3) [m] on links
    `capsule_links` (C,) (non-decreasing), `radii` (C,) [m], `limits` (N, 2) [rad]."""
    origins = np.asarray(origins, dtype=np.float64)
    links = np.asarray(capsule_links, dtype=np.int64)
    n = origins.shape[0] - 1
    span = np.searchsorted(links, np.arange(n + 1), side="left")
    return ArmArrays(
        rot=_read_only(origins[:, :3, :3]),
        trans=_read_only(origins[:, :3, 3]),
        segments=_read_only(np.reshape(segments, (-1, 2, 3))),
        radii=_read_only(radii),
        capsule_link=_read_only(links, np.int64),
        link_span=_read_only(span, np.int64),
        lengths=_read_only(np.linalg.norm(origins[1:, :3, 3], axis=1)),
        lo=_read_only(limits[:, 0]),
        hi=_read_only(limits[:, 1]),
        motion_bound=_read_only(motion_bound_np(origins, segments, links)),
    )


def _rows(a: FloatArray, columns: int) -> FloatArray:
    return np.array(np.reshape(a, (-1, columns)), dtype=np.float64, order="C", copy=True)


def shape_arrays(spheres: FloatArray, capsules: FloatArray, boxes: FloatArray) -> ShapeArrays:
    """A shape record with its own (writable) copies of the rows [m]."""
    return ShapeArrays(_rows(spheres, 4), _rows(capsules, 7), _rows(boxes, 16))


def scene_arrays(
    obstacles: ShapeArrays,
    body: ShapeArrays,
    body_capsules: np.ndarray,
    self_pairs: np.ndarray,
    margin: float,
    max_steps: int,
    tree: SphereTree,
) -> SceneArrays:
    """A scene record with its own copies of every array (the planners write grown obstacles into theirs);
    `tree` is the obstacles' hierarchy (`broad_phase.sphere_tree`)."""
    return SceneArrays(
        shape_arrays(*obstacles),
        shape_arrays(*body),
        np.array(body_capsules, dtype=np.bool_, copy=True),
        np.array(np.reshape(self_pairs, (-1, 2)), dtype=np.int64, order="C", copy=True),
        float(margin),
        int(max_steps),
        bool(len(body.spheres) + len(body.capsules) + len(body.boxes)),
        SphereTree(*(np.array(a, copy=True) for a in tree)),
    )


def goal_arrays(
    target: FloatArray,
    tolerance: float,
    rotation: FloatArray | None = None,
    angular_tolerance: float = np.pi,
    length: float = 1.0,
) -> GoalArrays:
    """A goal record: a copy of the target (3,) [m], the tolerance [m] and, for a full-pose target, the
    rotation (3, 3), the angular tolerance [rad] and the orientation rows' length ℓ [m]."""
    oriented = rotation is not None
    R = np.array(np.eye(3) if rotation is None else rotation, dtype=np.float64, copy=True)
    return GoalArrays(
        np.array(target, dtype=np.float64, copy=True),
        float(tolerance),
        oriented,
        R,
        float(angular_tolerance),
        float(length),
    )
