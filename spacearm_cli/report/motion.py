"""The arm's motion along a plan, sampled for display: what `view.html` and `motion.gif` draw.

A `Motion` holds, per displayed frame, the time, where along the path it is (between which nodes),
the arm's capsule axes and joint positions in the inertial frame Σ_I, and the base pose (the identity
for a fixed base; integrated along the edge with the momentum model for a free-floating one). The
shapes' and the arm's meshes are gathered here from each kind's own (`core.shapes`), in plain numpy, so
that the HTML and the GIF draw the same geometry, and the end-effector's curve along a path, which the
figures draw too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.floating.base_motion import path_base_motion
from spacearm_cli.core.floating.pose import IDENTITY_POSE, placed_joint_positions, quat_matrix_into
from spacearm_cli.core.kinematics import fk_frames, joint_positions_batch
from spacearm_cli.core.shapes import each_shape
from spacearm_cli.core.shapes.capsule import capsule_mesh
from spacearm_cli.core.trajectory import Trajectory
from spacearm_cli.core.types import FoundPath, Problem
from spacearm_cli.core.world import Shapes

MAX_FRAMES = 120  # frames of an animation: smooth enough, and view.html stays small
FRAMES_PER_EDGE = 12  # without a timed trajectory, frames per path edge (before the MAX_FRAMES cap)
BASE_STEPS = 32  # RK4 steps per edge for a free-floating base's pose between nodes


@dataclass(frozen=True, slots=True, eq=False)
class Motion:
    """The sampled motion of one plan.

    Attributes:
        t: (F,) frame times [s] along the timed trajectory, or the path parameter (node k at k) when
            `timed` is false.
        timed: whether `t` is time [s] (a trajectory) or the path parameter.
        edge: (F,) the path edge each frame lies on (edge k joins nodes k and k+1, 0-based).
        at_node: (F,) the node (0-based) a frame sits at, or -1 between nodes.
        q: (F, N) joint angles [rad].
        base: (F, 7) base poses ``[w, x, y, z, r_x, r_y, r_z]`` in Σ_I (the identity for a fixed base).
        segments: (F, C, 2, 3) each capsule's axis in Σ_I [m].
        points: (F, N+1, 3) joint positions and the end-effector in Σ_I [m].
        ee_rotation: (F, 3, 3) the end-effector frame's orientation in Σ_I.
        nodes: P, the path's node count.
    """

    t: FloatArray
    timed: bool
    edge: np.ndarray
    at_node: np.ndarray
    q: FloatArray
    base: FloatArray
    segments: FloatArray
    points: FloatArray
    ee_rotation: FloatArray
    nodes: int

    def where(self, f: int) -> str:
        """Frame `f`'s place on the path, 1-based as reports count nodes: "node 3 of 7" or "between
        nodes 3 and 4 of 7"."""
        if self.at_node[f] >= 0:
            return f"node {self.at_node[f] + 1} of {self.nodes}"
        k = int(self.edge[f])
        return f"between nodes {k + 1} and {k + 2} of {self.nodes}"


def quat_matrix(quat: FloatArray) -> FloatArray:
    """^I R_b (3, 3) of a (w, x, y, z) quaternion."""
    R = np.empty((3, 3))
    quat_matrix_into(np.ascontiguousarray(quat, dtype=np.float64), R)
    return R


def place(pose: FloatArray, x_b: FloatArray) -> FloatArray:
    """Base-frame points (..., 3) [m] in Σ_I: R_b x + r_b."""
    return np.asarray(x_b) @ quat_matrix(pose[:4]).T + pose[4:]


def evenly_spaced(n: int, limit: int) -> np.ndarray:
    """At most `limit` of the indices 0..n-1, evenly spread, the first and the last included (animation
    frames among trajectory samples; the poses arm_path.png draws among path nodes)."""
    return np.unique(np.round(np.linspace(0, n - 1, min(n, limit))).astype(np.int64))


def _path_parameter(Q: FloatArray, q: FloatArray, edge: np.ndarray) -> FloatArray:
    """The fraction s in [0, 1] along each frame's straight edge: q = Q_k + s (Q_k+1 − Q_k)."""
    d = Q[edge + 1] - Q[edge]
    dd = np.einsum("ij,ij->i", d, d)
    s = np.einsum("ij,ij->i", q - Q[edge], d) / np.where(dd > 0, dd, 1.0)
    return np.clip(s, 0.0, 1.0)


def _base_poses(problem: Problem, path: FoundPath, edge: np.ndarray, s: FloatArray) -> FloatArray:
    """Base poses (F, 7) at fraction s along edge k: the momentum model integrated from node k's pose
    (`path_base_motion`), interpolated between its fine steps."""
    F = edge.shape[0]
    if problem.mass is None or path.nodes < 2:
        return np.tile(path.base[0] if path.nodes else IDENTITY_POSE, (F, 1))
    _, quats, pos = path_base_motion(problem.chain, problem.mass, path.q, path.base, BASE_STEPS)
    x = (edge + s) * BASE_STEPS
    i = np.minimum(np.floor(x).astype(np.int64), quats.shape[0] - 2)
    w = (x - i)[:, None]
    qa, qb = quats[i], quats[i + 1]
    qb = np.where(np.sum(qa * qb, axis=1, keepdims=True) < 0, -qb, qb)  # the same hemisphere
    quat = (1 - w) * qa + w * qb
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    return np.concatenate([quat, (1 - w) * pos[i] + w * pos[i + 1]], axis=1)


def motion_of(
    problem: Problem, path: FoundPath, traj: Trajectory | None, max_frames: int = MAX_FRAMES
) -> Motion:
    """The frames to draw of `path`: along the timed trajectory `traj` when there is one (its samples,
    thinned to `max_frames`), else along the path parameter; a path of one node (or none: the start)
    is one frame."""
    chain = problem.chain
    Q = path.q if path.nodes else problem.q_start[None, :]
    P = Q.shape[0]
    if traj is not None and P >= 2:
        picks = evenly_spaced(traj.t.shape[0], max_frames)
        t = traj.t[picks]
        q = traj.q[picks]
        edge = np.clip(np.searchsorted(traj.node_times, t, side="right") - 1, 0, P - 2)
        timed = True
    else:
        steps = max(1, min(FRAMES_PER_EDGE, (max_frames - 1) // max(P - 1, 1)))
        t = np.arange((P - 1) * steps + 1) / steps
        edge = np.minimum(np.floor(t).astype(np.int64), max(P - 2, 0))
        frac = (t - edge)[:, None]
        q = Q[edge] + frac * (Q[np.minimum(edge + 1, P - 1)] - Q[edge]) if P >= 2 else Q.copy()
        timed = False
    q = np.ascontiguousarray(q, dtype=np.float64)
    at_node = np.full(t.shape[0], -1, dtype=np.int64)
    if P >= 2:  # a frame is at a node when the arm is there (to 1e-9 rad): the samples fall on a grid
        for end in (0, 1):
            there = np.max(np.abs(q - Q[edge + end]), axis=1) <= 1e-9
            at_node[there] = edge[there] + end
    else:
        at_node[:] = 0
    s = _path_parameter(Q, q, edge) if P >= 2 else np.zeros(t.shape[0])
    base = _base_poses(problem, path, edge, s)
    F = t.shape[0]
    segments = np.empty((F, chain.arrays.radii.shape[0], 2, 3))
    points = np.empty((F, chain.n_joints + 1, 3))
    rotation = np.empty((F, 3, 3))
    for f in range(F):
        R_b = quat_matrix(base[f, :4])
        segments[f] = chain.link_segments(q[f]) @ R_b.T + base[f, 4:]
        points[f] = chain.joint_positions(q[f]) @ R_b.T + base[f, 4:]
        rotation[f] = R_b @ fk_frames(chain.arrays, q[f])[-1, :3, :3]
    return Motion(t, timed, edge, at_node, q, base, segments, points, rotation, max(path.nodes, 1))


# --- meshes: vertices (V, 3) [m] and triangles (T, 3) of the shapes, for Mesh3d and plot_trisurf ---


def shape_meshes(shapes: Shapes) -> list[tuple[str, FloatArray, np.ndarray]]:
    """Every shape as (label, vertices, triangles), in `Shapes`' order (each kind's `ShapeKind.mesh`)."""
    return [(label, *kind.mesh(row)) for kind, row, label in each_shape(shapes)]


def merged(meshes: list[tuple[FloatArray, np.ndarray]]) -> tuple[FloatArray, np.ndarray]:
    """Several meshes as one: vertices stacked, triangle indices offset."""
    if not meshes:
        return np.empty((0, 3)), np.empty((0, 3), dtype=np.int64)
    offsets = np.cumsum([0] + [v.shape[0] for v, _ in meshes[:-1]])
    return (
        np.concatenate([v for v, _ in meshes]),
        np.concatenate([t + o for (_, t), o in zip(meshes, offsets, strict=True)]),
    )


def arm_mesh(segments: FloatArray, radii: FloatArray) -> tuple[FloatArray, np.ndarray]:
    """The arm's capsules (C, 2, 3) of radii (C,) as one mesh; its triangles are the same for every
    frame, so an animation updates the vertices only."""
    return merged(
        [capsule_mesh(s[0], s[1], float(r), around=10, rings=2) for s, r in zip(segments, radii, strict=True)]
    )


def ee_along_path(problem: Problem, Q: FloatArray, B: FloatArray, per_edge: int = 16) -> FloatArray:
    """The end-effector's curve (M, 3) [m] in Σ_I along the path's straight joint-space edges, `per_edge`
    samples each, the base placed by its pose integrated along the edge when free-floating. Drawn
    instead of the chords between nodes, which a path with few, long edges (the joint-space planners')
    would show cutting through obstacles the motion goes round."""
    chain = problem.chain
    if len(Q) < 2:
        return placed_joint_positions(chain.arrays, Q, B)[:, -1]
    s = np.arange(per_edge) / per_edge
    Qs = np.concatenate([Q[k] + s[:, None] * (Q[k + 1] - Q[k]) for k in range(len(Q) - 1)] + [Q[-1:]])
    if problem.mass is None:
        return joint_positions_batch(chain.arrays, np.ascontiguousarray(Qs))[:, -1]
    _, quats, pos = path_base_motion(chain, problem.mass, Q, B, per_edge)
    return placed_joint_positions(chain.arrays, Qs, np.concatenate([quats, pos], axis=1))[:, -1]
