"""Core value types: the arm, the obstacles and the planning problem, as read-only arrays.

Everything here is in SI units and radians, expressed in the base frame of the arm, which for a
fixed base is the inertial frame at the spacecraft's centre of mass (the paper's Σ0).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from spacearm_cli.core.arrays import FloatArray, frozen
from spacearm_cli.core.broad_phase import sphere_tree
from spacearm_cli.core.errors import InvalidInputError
from spacearm_cli.core.floating.bounds import base_arrays
from spacearm_cli.core.floating.mass import MassProperties
from spacearm_cli.core.floating.pose import placed_joint_positions
from spacearm_cli.core.joints import dh_origins, next_origin_segments
from spacearm_cli.core.kinematics import joint_positions, link_segments
from spacearm_cli.core.planning.details import NO_DETAILS, PlannerDetails
from spacearm_cli.core.records import (
    ArmArrays,
    BaseArrays,
    GoalArrays,
    SceneArrays,
    SphereTree,
    arm_arrays,
    goal_arrays,
    scene_arrays,
)
from spacearm_cli.core.status import Status
from spacearm_cli.core.world import Shapes, capsule_pairs, self_pairs


def _writable(q: FloatArray) -> FloatArray:
    """`q` as the kernels' one configuration type: a writable C-contiguous float64 copy (a read-only
    array, such as a problem's start, is another type to numba and would compile the kernel again)."""
    return np.array(q, dtype=np.float64, order="C")


@dataclass(frozen=True, slots=True, eq=False)
class Chain:
    """A serial chain of N revolute joints (`core.joints`): fixed transforms, each followed by a turn
    about the joint frame's z axis, with a capsule per link.

    Attributes:
        origins: (N+1, 4, 4) the fixed transform O_i of each joint from the previous joint's frame (the
            base frame for joint 1), then the end-effector's from frame N. A joint about another axis is
            stored with its frame turned so that the axis is z (`joints.z_aligned`).
        link_radii: (C,) each capsule's radius [m] (r_Li of Eq. 8-12: one capsule per link by default).
        limits: (N, 2) ``[min, max]`` of each joint variable q_i [rad]; ``±inf`` where unlimited.
        segments: (C, 2, 3) each capsule's axis, its two end points in its link's frame [m]; by default
            (empty) the DH model's, one per link from frame i's origin to frame i+1's
            (`joints.next_origin_segments`).
        capsule_links: (C,) the link (0-based) each capsule belongs to, non-decreasing; by default
            (empty) one capsule per link. A link may have several capsules, or none.
        joint_names, link_names: (N,) names for reports ("joint 1", "link 1", … by default).
        dh, ee: the modified-DH rows (N, 4) and end-effector row (4,) the chain was built from
            (`from_dh`), else None.
        arrays: the chain as the compiled kernels take it (`records.ArmArrays`), built once.
    """

    origins: FloatArray
    link_radii: FloatArray
    limits: FloatArray
    segments: FloatArray = field(default_factory=lambda: np.empty((0, 2, 3)))
    capsule_links: NDArray[np.int64] = field(default_factory=lambda: np.empty(0, dtype=np.int64))
    joint_names: tuple[str, ...] = ()
    link_names: tuple[str, ...] = ()
    dh: FloatArray | None = None
    ee: FloatArray | None = None
    arrays: ArmArrays = field(init=False, repr=False)

    def __post_init__(self) -> None:
        origins = frozen(self.origins, (None, 4, 4), "origins")
        n = origins.shape[0] - 1
        if n < 1:
            raise InvalidInputError("a chain needs at least one joint")
        object.__setattr__(self, "origins", origins)
        if np.size(self.segments) == 0 and np.size(self.capsule_links) == 0:
            segments: object = next_origin_segments(origins)
            links: np.ndarray = np.arange(n, dtype=np.int64)
        else:
            segments = self.segments
            links = np.array(self.capsule_links, dtype=np.int64).reshape(-1)
        segments = frozen(segments, (links.shape[0], 2, 3), "segments")
        if links.size and (np.any(np.diff(links) < 0) or links[0] < 0 or links[-1] >= n):
            raise InvalidInputError(f"capsule_links must be non-decreasing links 0..{n - 1}, got {links}")
        links.setflags(write=False)
        object.__setattr__(self, "segments", segments)
        object.__setattr__(self, "capsule_links", links)
        object.__setattr__(self, "link_radii", frozen(self.link_radii, (links.shape[0],), "link_radii"))
        object.__setattr__(self, "limits", frozen(self.limits, (n, 2), "limits"))
        for name, names, default in (
            ("joint_names", self.joint_names, "joint"),
            ("link_names", self.link_names, "link"),
        ):
            if not names:
                object.__setattr__(self, name, tuple(f"{default} {i + 1}" for i in range(n)))
            elif len(names) != n:
                raise InvalidInputError(f"{name}: expected {n} names, got {len(names)}")
        if self.dh is not None:
            object.__setattr__(self, "dh", frozen(self.dh, (n, 4), "dh"))
            object.__setattr__(self, "ee", frozen(self.ee, (4,), "ee"))
        object.__setattr__(
            self,
            "arrays",
            arm_arrays(self.origins, self.segments, self.capsule_links, self.link_radii, self.limits),
        )

    @classmethod
    def from_dh(cls, dh: object, ee: object, link_radii: object, limits: object) -> Chain:
        """The chain of modified-DH rows `dh` (N, 4) ``[a_{i-1} [m], alpha_{i-1} [rad], d_i [m],
        theta_offset_i [rad]]`` and the end-effector row `ee` (4,) (Eq. 1-3), link i the capsule from
        joint i to joint i+1 (the end-effector for link N)."""
        dh_arr = frozen(dh, (None, 4), "dh")
        ee_arr = frozen(ee, (4,), "ee")
        return cls(dh_origins(dh_arr, ee_arr), link_radii, limits, dh=dh_arr, ee=ee_arr)  # type: ignore[arg-type]

    @property
    def n_joints(self) -> int:
        """Number of revolute joints N."""
        return int(self.origins.shape[0] - 1)

    @property
    def joint_to_joint(self) -> bool:
        """The capsules are the DH model's: one per link, from its joint's origin to the next one's."""
        n = self.n_joints
        return bool(
            np.array_equal(self.capsule_links, np.arange(n))
            and np.array_equal(self.segments, next_origin_segments(self.origins))
        )

    @property
    def link_lengths(self) -> FloatArray:
        """(N,) the distances [m] joint i -> joint i+1, and joint N -> the end-effector."""
        return self.arrays.lengths

    @property
    def reach(self) -> float:
        """Upper bound on the distance [m] from joint 1 of any link point (W's first column) and of the
        end-effector (the summed link lengths)."""
        chain_length = float(np.sum(self.arrays.lengths))
        links = float(np.max(self.arrays.motion_bound[:, 0], initial=0.0))
        # For a DH arm the two are equal up to rounding: the plain sum, then, as reports print it.
        return chain_length if links <= chain_length * (1.0 + 1e-12) else links

    def joint_positions(self, q: FloatArray) -> FloatArray:
        """Joint origins 1..N and the end-effector (N+1, 3) [m] of configuration `q` (N,) [rad]."""
        return joint_positions(self.arrays, _writable(q))

    def link_segments(self, q: FloatArray) -> FloatArray:
        """Each capsule's axis, its two end points (C, 2, 3) [m], at configuration `q` (N,) [rad]."""
        return link_segments(self.arrays, _writable(q))

    def end_effector(self, q: FloatArray) -> FloatArray:
        """End-effector position (3,) [m] of configuration `q` (N,) [rad]."""
        return self.joint_positions(q)[-1]

    @classmethod
    def unlimited(cls, dh: object, ee: object, link_radius: float = 0.01) -> Chain:
        """A DH chain with the same radius on every link and no joint limits (convenient in tests)."""
        n = np.asarray(dh, dtype=np.float64).shape[0]
        limits = np.tile([-np.inf, np.inf], (n, 1))
        return cls.from_dh(dh, ee, np.full(n, link_radius), limits)


@dataclass(frozen=True, slots=True, eq=False)
class Problem:
    """One planning problem: arm, start, target, obstacles (inertial frame) and the spacecraft's body.

    Attributes:
        chain: the arm.
        q_start: (N,) start joint variables [rad].
        target: (3,) end-effector target p_Ed [m].
        tolerance: the paper's Step 7 "error" [m]: success when |p_E - p_Ed| <= tolerance.
        target_rotation: (3, 3) the end-effector frame's target orientation in the inertial frame, for a
            full-pose target (success also needs the angle between the frames <= `angular_tolerance`
            [rad]); None for a position target.
        obstacles: the obstacles in the inertial frame; an (M, 4) array ``[x, y, z, r]`` [m] is taken as
            that many spheres.
        name: the scenario's name, for reports.
        mass: mass properties of a free-floating base (spacecraft and links); None for a fixed base.
        rk4_steps: RK4 steps per edge integrating a free-floating base's pose (unused for a fixed base).
        body: the spacecraft's own shapes, in the base frame.
        self_collision: whether non-adjacent links are checked against each other.
        allowed_collisions: further link pairs (0-based) never checked against each other.
        mounted_links: links (0-based) attached to the body, never checked against it.
        max_attitude_change: a free-floating base's largest rotation angle [rad] from its start attitude
            allowed anywhere along a motion, in (0, π); None: no limit.
        link_pairs: (L, 2) the link pairs checked against each other (`world.self_pairs`), derived.
        pairs: (P, 2) the capsule pairs of those links (`world.capsule_pairs`), derived.
        tree: the obstacles' bounding-sphere hierarchy (`broad_phase.sphere_tree`), derived.
    """

    chain: Chain
    q_start: FloatArray
    target: FloatArray
    tolerance: float
    obstacles: Shapes
    name: str = field(default="")
    mass: MassProperties | None = None
    rk4_steps: int = 8
    body: Shapes = field(default_factory=Shapes)
    self_collision: bool = True
    allowed_collisions: tuple[tuple[int, int], ...] = ()
    mounted_links: tuple[int, ...] = (0,)
    target_rotation: FloatArray | None = None
    angular_tolerance: float = float(np.radians(1.0))
    max_attitude_change: float | None = None
    link_pairs: np.ndarray = field(init=False, repr=False)
    pairs: np.ndarray = field(init=False, repr=False)
    tree: SphereTree = field(init=False, repr=False)

    def __post_init__(self) -> None:
        n = self.chain.n_joints
        object.__setattr__(self, "q_start", frozen(self.q_start, (n,), "q_start"))
        object.__setattr__(self, "target", frozen(self.target, (3,), "target"))
        if self.target_rotation is not None:
            R = frozen(self.target_rotation, (3, 3), "target_rotation")
            if not np.allclose(R @ R.T, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0.0:
                raise InvalidInputError("target_rotation must be a rotation matrix")
            object.__setattr__(self, "target_rotation", R)
        if not 0.0 < self.angular_tolerance < np.pi:
            raise InvalidInputError(f"angular_tolerance must be in (0, pi) rad, got {self.angular_tolerance}")
        limit = self.max_attitude_change
        if limit is not None and not 0.0 < limit < np.pi:
            raise InvalidInputError(f"max_attitude_change must be in (0, pi) rad, got {limit}")
        if not isinstance(self.obstacles, Shapes):
            spheres = np.asarray(self.obstacles, dtype=np.float64).reshape(-1, 4)
            labels = tuple(f"obstacle {j + 1}" for j in range(spheres.shape[0]))
            object.__setattr__(self, "obstacles", Shapes(spheres=spheres, labels=labels))
        named = [k for pair in self.allowed_collisions for k in pair] + list(self.mounted_links)
        if any(not 0 <= k < n for k in named):
            raise InvalidInputError(
                f"allowed_collisions and mounted_links must name links 0..{n - 1}, got {named}"
            )
        # Links joined through zero-length links share a point only when capsules run joint to joint.
        lengths = self.chain.link_lengths if self.chain.joint_to_joint else np.ones(n)
        links = self_pairs(lengths, self.allowed_collisions, self.self_collision)
        pairs = capsule_pairs(links, self.chain.capsule_links)
        links.setflags(write=False)
        pairs.setflags(write=False)
        object.__setattr__(self, "link_pairs", links)
        object.__setattr__(self, "pairs", pairs)
        object.__setattr__(self, "tree", sphere_tree(self.obstacles.arrays))

    @property
    def oriented(self) -> bool:
        """The target is a full pose (position and orientation)."""
        return self.target_rotation is not None

    def goal_errors(self, q: FloatArray) -> tuple[float, float]:
        """(position error [m], angle between the end-effector frame and the target frame [rad]; 0 for a
        position target) of configuration `q` (N,) [rad] on a fixed base."""
        from spacearm_cli.core.ik.pose import pose_errors

        q = np.ascontiguousarray(q, dtype=np.float64)
        if self.target_rotation is None:
            return float(np.linalg.norm(self.chain.end_effector(q) - self.target)), 0.0
        p_err, angle = pose_errors(self.chain.arrays, q, self.target, self.target_rotation)
        return float(p_err), float(angle)

    def meets_goal(self, q: FloatArray) -> bool:
        """Configuration `q` [rad] (fixed base) is within the tolerance, and the angular one for a pose."""
        p_err, angle = self.goal_errors(q)
        return p_err <= self.tolerance and angle <= self.angular_tolerance

    def goal_arrays(self) -> GoalArrays:
        """The goal as the kernels take it (`records.GoalArrays`); ℓ is half the arm's reach."""
        return goal_arrays(
            self.target, self.tolerance, self.target_rotation, self.angular_tolerance, 0.5 * self.chain.reach
        )

    @property
    def body_capsules(self) -> np.ndarray:
        """(C,) bool: the capsules checked against the body (all but the mounted links')."""
        return ~np.isin(self.chain.capsule_links, list(self.mounted_links))

    def base_arrays(self) -> BaseArrays:
        """The base as the kernels take it (`floating.momentum.base_arrays`: the mass model, its motion
        bounds and the attitude limit; placeholders for a fixed base), made once per problem."""
        return _base_arrays(self)

    def scene_arrays(self, margin: float, max_steps: int) -> SceneArrays:
        """The scene as the edge checks take it (their own writable copies, which the kernels only read):
        rejected at `margin` [m], undecided after `max_steps` steps. Made once per problem, margin and
        step limit (`_scene_arrays`): a sub-millisecond plan spent a tenth of its time building them."""
        return _scene_arrays(self, float(margin), int(max_steps))


@lru_cache(maxsize=32)
def _base_arrays(problem: Problem) -> BaseArrays:
    """`Problem.base_arrays`, cached (a `Problem` is immutable and hashes by identity)."""
    limit = np.inf if problem.max_attitude_change is None else float(problem.max_attitude_change)
    arm = problem.chain.arrays
    return base_arrays(problem.mass, arm, problem.q_start, problem.rk4_steps, limit)


@lru_cache(maxsize=32)
def _scene_arrays(problem: Problem, margin: float, max_steps: int) -> SceneArrays:
    """`Problem.scene_arrays`, cached: a `Problem` is immutable (its arrays are read-only) and hashes by
    identity."""
    return scene_arrays(
        problem.obstacles.arrays,
        problem.body.arrays,
        problem.body_capsules,
        problem.pairs,
        margin,
        max_steps,
        problem.tree,
    )


@dataclass(frozen=True, slots=True, eq=False)
class PlanResult:
    """A planner run: its status, the tree it grew and the path read back through parents.

    Attributes:
        status: how the run ended.
        iterations: iterations performed.
        tree_ee: (K, 3) end-effector position of each tree node in Σ_I [m] (node 0 is the start).
        tree_q: (K, N) configuration of each node [rad].
        tree_base: (K, 7) base pose of each node, ``[w, x, y, z, r_x, r_y, r_z]`` (attitude quaternion,
            base-to-inertial, then the base origin in Σ_I [m]); the identity for a fixed base.
        tree_parent: (K,) parent index, -1 for the root.
        path: (P,) node indices from the start to the node that met the tolerance; empty on failure.
        best_distance: smallest distance from a node to the target [m].
        rejected: counts of rejected extensions by reason (collision, joint_limits, no_progress).
        edge_check_steps: configurations the certified edge checks evaluated, in all.
        goal_connection_attempts: converging solves tried towards the target.
        planning_s: wall-clock planning time [s] (the only non-deterministic field).
        algorithm: the planner that ran (its name in `planning.registry`).
        goal_configurations: (K, N) joint-space goals [rad] a joint-space planner used; None for "rrt".
        first_solution_iteration: iteration at which a first path was found (None if none); an anytime
            planner (RRT*) keeps improving it afterwards.
        time_limit_fired: the wall-clock limit stopped the run (also when an anytime planner had a path).
        shortcut: lengths before and after shortcutting, when it ran (see `planning.shortcut`).
        details: the planner's own statistics (its `PlannerDetails` class, in its package; path.json's
            `stats` holds what their `to_json` gives).

    Bidirectional planners (RRT-Connect) return both trees in one set of arrays: the start tree's nodes
    first (root 0), then the goal tree's, whose roots (parent -1) are the goal configurations. Their path
    runs up the start tree to the node where the trees met, then down the goal tree to a root, from the
    parent of that node's twin in the goal tree (the same configuration, left out of the path); every
    path edge is a certified tree edge. After shortcutting, the shortened path is appended to the
    tree as a chain from node 0, and `path` indexes that chain.
    """

    status: Status
    iterations: int
    tree_ee: FloatArray
    tree_q: FloatArray
    tree_base: FloatArray
    tree_parent: NDArray[np.int64]
    path: NDArray[np.int64]
    best_distance: float
    rejected: dict[str, int]
    edge_check_steps: int
    goal_connection_attempts: int
    planning_s: float
    algorithm: str
    goal_configurations: FloatArray | None = None
    first_solution_iteration: int | None = None
    time_limit_fired: bool = False
    shortcut: ShortcutStats | None = None
    details: PlannerDetails = NO_DETAILS

    def found_path(self, problem: Problem) -> FoundPath:
        """The path read out of the tree, with its positions and lengths (empty when there is none)."""
        return FoundPath.of(problem, self)


@dataclass(frozen=True, slots=True, eq=False)
class FoundPath:
    """A planner's path with what every report and check needs, computed once per plan.

    Attributes:
        q: (P, N) configurations [rad], from the start; P = 0 when no path was found.
        base: (P, 7) base poses ``[w, x, y, z, r_x, r_y, r_z]`` (the identity for a fixed base).
        points: (P, N+1, 3) joint positions and end-effector in Σ_I [m], placed by the base pose.
        joint_length_rad: joint-space length, the sum over edges of |Δq|₂ [rad].
        ee_length_m: end-effector polyline length through the nodes [m].
    """

    q: FloatArray
    base: FloatArray
    points: FloatArray
    joint_length_rad: float
    ee_length_m: float

    @classmethod
    def of(cls, problem: Problem, result: PlanResult) -> FoundPath:
        """The path of `result` (a plan of `problem`)."""
        Q = result.tree_q[result.path]
        B = result.tree_base[result.path]
        n = problem.chain.n_joints
        P = placed_joint_positions(problem.chain.arrays, Q, B) if len(Q) else np.empty((0, n + 1, 3))
        ee = float(np.sum(np.linalg.norm(np.diff(P[:, -1], axis=0), axis=1))) if len(P) else 0.0
        joints = float(np.sum(np.linalg.norm(np.diff(Q, axis=0), axis=1))) if len(Q) else 0.0
        return cls(Q, B, P, joints, ee)

    @property
    def nodes(self) -> int:
        """Path nodes P."""
        return int(self.q.shape[0])


@dataclass(frozen=True, slots=True)
class ShortcutStats:
    """What shortcutting did to a path (`planning.shortcut.shortcut_path`).

    Attributes:
        joint_length_before, joint_length_after: joint-space length, the sum over edges of |Δq|₂ [rad].
        ee_length_before, ee_length_after: end-effector polyline length through the nodes [m].
        nodes_before, nodes_after: path nodes.
        shortcuts: random shortcuts accepted (of `rounds` tried).
        removed: nodes the final pass removed.
        edge_checks: certified edge checks run; edge_check_steps: configurations they evaluated.
        shortcut_s: wall-clock time of the shortcutting [s].
    """

    joint_length_before: float
    joint_length_after: float
    ee_length_before: float
    ee_length_after: float
    nodes_before: int
    nodes_after: int
    shortcuts: int
    removed: int
    edge_checks: int
    edge_check_steps: int
    shortcut_s: float
