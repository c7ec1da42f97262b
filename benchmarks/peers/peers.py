"""Adapters of two peer planners to a spacearm scenario: MPlib's RRTConnect and pyroboplan's RRT-Connect.

Both peers get the same problem spacearm plans:

- the arm: the URDF that `spacearm export-urdf` writes (`report.urdf.urdf_text` / `srdf_text`), with one
  change: each continuous joint becomes a revolute joint bounded by spacearm's own sampling box for it,
  ``q_start ± π`` (`planning.joint_space.sampling_box`; one full turn, every pose). MPlib's OMPL planner
  refuses continuous joints, and pyroboplan interpolates and samples the raw configuration vector (a
  continuous joint is (cos, sin) in pinocchio), so neither can plan them as they are;
- self-collision: the link pairs the SRDF leaves enabled, which are spacearm's `Problem.link_pairs`, and the
  spacecraft's body (collision geometry of the base link) against every link not mounted on it;
- the obstacles: each spacearm shape as the peer's collision objects in the world frame (a sphere as a
  sphere, a capsule as a cylinder and two end spheres, a box as a box), fixed to the world;
- the start (the scenario's) and ONE goal configuration: spacearm's first IK goal,
  ``goal_configurations(problem, default_rng(0), count=1)[0]`` (the start-seeded FABRIK + DLS solution
  moved nearest the start, collision-free, in the sampling box, end-effector 1e-5 m from the target).

`check_frames` and `check_geometry` compare each peer's model with spacearm's (forward kinematics at random
configurations to `FK_TOL`, primitive sizes and poses, the checked pairs, and collision verdicts at random
configurations) and raise AssertionError on a difference. Fixed bases only: a free-floating base has no
peer here (its goal configuration has no fixed pose).
"""

from __future__ import annotations

import contextlib
import io
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.planning.goals import goal_configurations
from spacearm_cli.core.planning.joint_space import sampling_box
from spacearm_cli.core.types import Problem
from spacearm_cli.core.verify.geometry import frames_np, segments_np, world_clearance_np
from spacearm_cli.core.world import Shapes
from spacearm_cli.report.urdf import BASE_LINK, TIP_LINK, srdf_text, unique_names, urdf_text

FK_TOL = 1e-12  # [m] and rotation entries: peer FK against spacearm's `frames_np`
GEOMETRY_TOL = 1e-9  # [m] sizes and placements of the collision primitives
VERDICT_SAMPLES = 400  # random configurations at which the peer's collision verdict must equal spacearm's
VERDICT_BAND = 1e-6  # [m] configurations this close to contact are not compared (either answer is right)


@dataclass(frozen=True, slots=True, eq=False)
class PeerProblem:
    """One scenario as the peers get it.

    Attributes:
        problem: spacearm's problem (fixed base). q_start, q_goal: (N,) [rad]. lo, hi: (N,) [rad] the
        bounds written into the URDF (spacearm's sampling box). urdf, srdf: the files written.
        links: (N,) the URDF link names of the arm's links.
    """

    problem: Problem
    q_start: FloatArray
    q_goal: FloatArray
    lo: FloatArray
    hi: FloatArray
    urdf: Path
    srdf: Path
    links: tuple[str, ...]


@dataclass(frozen=True, slots=True, eq=False)
class PeerRun:
    """One peer plan: success, the path's configurations (K, N) [rad] (empty on failure), the planning
    wall time [s], and for MPlib its time-parameterised spline sampled every `spline_dt` (M, N) [rad] and
    the time TOPP took [s]."""

    success: bool
    status: str
    q_path: FloatArray
    planning_s: float
    spline_q: FloatArray | None = None
    topp_s: float | None = None


def bounded_urdf(text: str, lo: FloatArray, hi: FloatArray) -> str:
    """The URDF `text` with every continuous joint made revolute within [lo_i, hi_i] [rad] (the arm's
    joints in order; the other joints' limits are checked to equal lo, hi)."""
    root = ET.fromstring(text.encode())
    moving = [j for j in root.iter("joint") if j.get("type") in ("revolute", "continuous")]
    assert len(moving) == lo.shape[0], f"{len(moving)} moving joints in the URDF, {lo.shape[0]} in the chain"
    for i, joint in enumerate(moving):
        if joint.get("type") == "continuous":
            joint.set("type", "revolute")
            ET.SubElement(
                joint, "limit", effort="0", velocity="0", lower=repr(float(lo[i])), upper=repr(float(hi[i]))
            )
        else:
            limit = joint.find("limit")
            assert limit is not None
            assert float(limit.get("lower", "nan")) == lo[i] and float(limit.get("upper", "nan")) == hi[i]
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def peer_problem(problem: Problem, name: str, folder: Path) -> PeerProblem:
    """Write `problem`'s URDF (bounded, `bounded_urdf`) and SRDF into `folder` and pick the goal."""
    assert problem.mass is None, "the peers plan a fixed base only"
    lo, hi = sampling_box(problem)
    goals = goal_configurations(problem, np.random.default_rng(0), count=1)
    assert goals.shape[0] == 1, "spacearm's IK found no collision-free goal configuration"
    q_goal = goals[0].copy()
    assert np.all((lo <= q_goal) & (q_goal <= hi)) and np.all(
        (lo <= problem.q_start) & (problem.q_start <= hi)
    )
    folder.mkdir(parents=True, exist_ok=True)
    urdf, srdf = folder / f"{name}.urdf", folder / f"{name}.srdf"
    urdf.write_text(bounded_urdf(urdf_text(problem, name), lo, hi))
    srdf.write_text(srdf_text(problem, name))
    links = tuple(unique_names(problem.chain.link_names, {BASE_LINK, TIP_LINK}))
    return PeerProblem(problem, problem.q_start.copy(), q_goal, lo, hi, urdf, srdf, links)


# --- the collision primitives spacearm's geometry stands for -------------------------------------------

Primitive = tuple[str, FloatArray, FloatArray]  # kind ("sphere", "cylinder", "box"), dims, 4x4 pose


def _pose(R: FloatArray, p: FloatArray) -> FloatArray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def capsule_primitives(a: FloatArray, b: FloatArray, r: float) -> list[Primitive]:
    """A capsule (axis a-b [m], radius r [m]) as a sphere at each end and a cylinder along the axis (dims
    (r,) / (r, length); the cylinder's z axis along b - a)."""
    out: list[Primitive] = [("sphere", np.array([r]), _pose(np.eye(3), a))]
    length = float(np.linalg.norm(b - a))
    if length > 0.0:
        out.append(("sphere", np.array([r]), _pose(np.eye(3), b)))
        z = (b - a) / length
        x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
        x /= np.linalg.norm(x)
        out.append(
            ("cylinder", np.array([r, length]), _pose(np.column_stack([x, np.cross(z, x), z]), (a + b) / 2))
        )
    return out


def shape_primitives(shapes: Shapes) -> list[tuple[str, list[Primitive]]]:
    """Each shape of `shapes` (label, its primitives in the shapes' frame)."""
    labels = iter(shapes.labels)
    out: list[tuple[str, list[Primitive]]] = []
    for row in shapes.spheres:
        out.append((next(labels), [("sphere", np.array([row[3]]), _pose(np.eye(3), row[:3]))]))
    for row in shapes.capsules:
        out.append((next(labels), capsule_primitives(row[:3], row[3:6], float(row[6]))))
    for row in shapes.boxes:
        out.append((next(labels), [("box", 2.0 * row[12:15], _pose(row[3:12].reshape(3, 3), row[:3]))]))
    return out


def expected_link_primitives(pp: PeerProblem) -> dict[str, list[Primitive]]:
    """Spacearm's collision primitives per URDF link, in the link's frame: the capsules of each arm link
    and the body on the base link."""
    chain = pp.problem.chain
    out: dict[str, list[Primitive]] = {name: [] for name in pp.links}
    for c in range(chain.segments.shape[0]):
        a, b = chain.segments[c]
        out[pp.links[int(chain.capsule_links[c])]] += capsule_primitives(a, b, float(chain.link_radii[c]))
    out[BASE_LINK] = [p for _, prims in shape_primitives(pp.problem.body) for p in prims]
    return out


def expected_link_pairs(pp: PeerProblem) -> set[frozenset[str]]:
    """The link pairs spacearm checks: its `link_pairs`, and the base (the body) against each link not
    mounted on it (if the body has shapes)."""
    pairs = {frozenset((pp.links[i], pp.links[j])) for i, j in pp.problem.link_pairs}
    if len(pp.problem.body):
        pairs |= {
            frozenset((BASE_LINK, pp.links[k]))
            for k in range(len(pp.links))
            if k not in pp.problem.mounted_links
        }
    return pairs


def _same(a: Primitive, b: Primitive) -> bool:
    """Two primitives are one: kind, dims, and the pose up to the shape's symmetry (a sphere's rotation,
    a cylinder's turn about its axis and its direction)."""
    if a[0] != b[0] or a[1].shape != b[1].shape or not np.allclose(a[1], b[1], atol=GEOMETRY_TOL, rtol=0):
        return False
    if not np.allclose(a[2][:3, 3], b[2][:3, 3], atol=GEOMETRY_TOL, rtol=0):
        return False
    if a[0] == "cylinder":
        return bool(abs(abs(float(a[2][:3, 2] @ b[2][:3, 2])) - 1.0) < GEOMETRY_TOL)
    if a[0] == "box":
        return bool(np.allclose(a[2][:3, :3], b[2][:3, :3], atol=GEOMETRY_TOL, rtol=0))
    return True


def assert_same_primitives(where: str, expected: list[Primitive], got: list[Primitive]) -> None:
    """Every expected primitive has exactly one equal in `got`, and nothing is left over."""
    left = list(got)
    for e in expected:
        k = next((i for i, g in enumerate(left) if _same(e, g)), None)
        assert k is not None, f"{where}: no {e[0]} {e[1]} at {e[2][:3, 3]} in the peer's model"
        left.pop(k)
    assert not left, (
        f"{where}: the peer has {len(left)} primitives more than spacearm ({[g[0] for g in left]})"
    )


def random_configurations(pp: PeerProblem, count: int, seed: int) -> FloatArray:
    """(count, N) configurations uniform in the box [lo, hi] [rad]."""
    return np.random.default_rng(seed).uniform(pp.lo, pp.hi, (count, pp.lo.shape[0]))


def spacearm_frames(pp: PeerProblem, q: FloatArray) -> list[FloatArray]:
    """T_world_link (4, 4) of each arm link, then of the tool frame, by spacearm's verifier FK."""
    F = frames_np(pp.problem.chain, q[None, :])[0]
    return [F[i] for i in range(F.shape[0])]


def assert_verdicts(pp: PeerProblem, collides: Any, peer: str, seed: int = 3) -> int:
    """The peer's collision verdict `collides(q) -> bool` equals spacearm's (clearance <= 0) at
    `VERDICT_SAMPLES` random configurations away from contact; returns how many of them collide."""
    Q = random_configurations(pp, VERDICT_SAMPLES, seed)
    clear = world_clearance_np(pp.problem, segments_np(pp.problem.chain, Q))
    hits = 0
    for q, c in zip(Q, clear, strict=True):
        if abs(c) < VERDICT_BAND:
            continue
        got = bool(collides(q))
        assert got == (c <= 0.0), (
            f"{peer}: collision verdict {got} at q = {q.tolist()}, spacearm clearance {c:.3g} m"
        )
        hits += got
    assert hits < len(Q), f"{peer}: every random configuration collides: the check proves little"
    return hits  # reported with the checks: few hits (a sparse scene) make the check weaker


# --- MPlib --------------------------------------------------------------------------------------------


def _mplib_pose(T: FloatArray) -> Any:
    from mplib import Pose

    return Pose(T)


class MplibPeer:
    """MPlib 0.2's `Planner` on the bounded URDF and SRDF, the obstacles as world `FCLObject`s; plans with
    its OMPL RRTConnect (`Planner.planner.plan`, as `plan_qpos` calls it: range `rrt_range`, path
    simplification on), then `Planner.TOPP` (what `plan_qpos` returns) at `spline_dt`."""

    name = "mplib"

    def __init__(
        self, pp: PeerProblem, rrt_range: float = 0.1, time_limit: float = 5.0, spline_dt: float = 0.01
    ):
        import mplib
        from mplib.collision_detection import fcl

        self.pp, self.rrt_range, self.time_limit, self.spline_dt = pp, rrt_range, time_limit, spline_dt
        objects = []
        for k, (label, prims) in enumerate(shape_primitives(pp.problem.obstacles)):
            shapes, poses = [], []
            for kind, dims, T in prims:
                geometry = {
                    "sphere": lambda d: fcl.Sphere(float(d[0])),
                    "cylinder": lambda d: fcl.Cylinder(float(d[0]), float(d[1])),
                    "box": lambda d: fcl.Box(*(float(v) for v in d)),
                }[kind](dims)
                shapes.append(fcl.CollisionObject(geometry))
                poses.append(_mplib_pose(T))
            objects.append(
                fcl.FCLObject(f"obstacle{k}_{label.replace(' ', '_')}", _mplib_pose(np.eye(4)), shapes, poses)
            )
        with contextlib.redirect_stdout(io.StringIO()):
            self.planner = mplib.Planner(str(pp.urdf), TIP_LINK, srdf=str(pp.srdf), objects=objects)
        self.objects = objects

    def check(self) -> dict[str, Any]:
        """Asserts: joint order and bounds, FK at random configurations, every primitive, the checked pairs
        and the collision verdicts (see the module)."""
        pp, pl = self.pp, self.planner
        pm = pl.pinocchio_model
        n = pp.lo.shape[0]
        assert list(pl.move_group_joint_indices) == list(range(n)), pl.move_group_joint_indices
        assert np.allclose(pl.joint_limits, np.column_stack([pp.lo, pp.hi]), atol=1e-15, rtol=0), (
            pl.joint_limits
        )
        names = pm.get_link_names()
        index = {name: names.index(name) for name in (*pp.links, TIP_LINK)}
        fk_err = 0.0
        for q in random_configurations(pp, 50, 1):
            pm.compute_forward_kinematics(q)
            for name, T in zip((*pp.links, TIP_LINK), spacearm_frames(pp, q), strict=True):
                fk_err = max(
                    fk_err,
                    float(np.max(np.abs(pm.get_link_pose(index[name]).to_transformation_matrix() - T))),
                )
        assert fk_err <= FK_TOL, f"mplib: FK differs from spacearm's by {fk_err:.3g}"
        # Collision geometry per link, in the link's frame (FCLObject.shape_poses are link-relative).
        fm = pl.robot.get_fcl_model()
        got: dict[str, list[Primitive]] = {}
        for link, obj in zip(fm.get_collision_link_names(), fm.get_collision_objects(), strict=True):
            got[link] = [
                self._primitive(s.get_collision_geometry(), p)
                for s, p in zip(obj.shapes, obj.shape_poses, strict=True)
            ]
        for link, prims in expected_link_primitives(pp).items():
            assert_same_primitives(f"mplib link {link}", prims, got.get(link, []))
        link_names = fm.get_collision_link_names()
        pairs = {frozenset((link_names[i], link_names[j])) for i, j in fm.get_collision_pairs()}
        assert pairs == expected_link_pairs(pp), f"mplib checks the link pairs {sorted(map(sorted, pairs))}"
        world = [
            self._primitive(s.get_collision_geometry(), p)
            for o in self.objects
            for s, p in zip(o.shapes, o.shape_poses, strict=True)
        ]
        assert_same_primitives(
            "mplib obstacles", [p for _, ps in shape_primitives(pp.problem.obstacles) for p in ps], world
        )

        def collides(q: FloatArray) -> bool:
            return bool(pl.check_for_self_collision(q) or pl.check_for_env_collision(q))

        hits = assert_verdicts(pp, collides, "mplib")
        return {"fk_max_error": fk_err, "verdict_samples": VERDICT_SAMPLES, "verdict_colliding": hits}

    @staticmethod
    def _primitive(g: Any, pose: Any) -> Primitive:
        from mplib.collision_detection import fcl

        T = pose.to_transformation_matrix()
        if isinstance(g, fcl.Sphere):
            return ("sphere", np.array([g.radius]), T)
        if isinstance(g, fcl.Cylinder):
            return ("cylinder", np.array([g.radius, g.lz]), T)
        if isinstance(g, fcl.Box):
            return ("box", np.asarray(g.side, dtype=np.float64).ravel(), T)
        return (type(g).__name__, np.zeros(0), T)

    def plan(self, seed: int, simplify: bool = True) -> PeerRun:
        """One RRTConnect plan (OMPL seeded by `mplib.set_global_seed(seed)`, seed >= 1), then TOPP of its
        path; `simplify` is OMPL's path simplification (`plan_qpos`'s default: on)."""
        import mplib

        mplib.set_global_seed(seed)
        pl, pp = self.planner, self.pp
        with contextlib.redirect_stdout(io.StringIO()):
            t0 = time.perf_counter()
            result: tuple[str, Any] = pl.planner.plan(
                pp.q_start.copy(),
                [pp.q_goal.copy()],
                time=self.time_limit,
                range=self.rrt_range,
                simplify=simplify,
            )
            planning_s = time.perf_counter() - t0
        status, path = result
        if status != "Exact solution":
            return PeerRun(False, str(status), np.empty((0, pp.lo.shape[0])), planning_s)
        Q = np.asarray(path, dtype=np.float64)
        t0 = time.perf_counter()
        _, spline_q, _, _, _ = pl.TOPP(Q, self.spline_dt)
        topp_s = time.perf_counter() - t0
        return PeerRun(True, str(status), Q, planning_s, np.asarray(spline_q, dtype=np.float64), topp_s)


# --- pyroboplan ---------------------------------------------------------------------------------------


class PyroboplanPeer:
    """pyroboplan 1.3's `RRTPlanner` (pinocchio model and collision model of the bounded URDF, pairs
    from the SRDF, the obstacles as `GeometryObject`s on the universe joint) with RRT-Connect options:
    ``rrt_connect=True, bidirectional_rrt=True``, extension step `max_connection_dist` [rad] (spacearm's
    ε), states checked every `max_step_size` [rad] along an edge (pyroboplan's default 0.05)."""

    name = "pyroboplan"

    def __init__(
        self, pp: PeerProblem, step: float = 1.0, check_step: float = 0.05, time_limit: float = 10.0
    ):
        import coal
        import pinocchio as pin

        self.pp = pp
        self.model = pin.buildModelFromUrdf(str(pp.urdf))
        self.cmodel = pin.buildGeomFromUrdf(self.model, str(pp.urdf), pin.COLLISION)
        self._obstacle_ids: list[int] = []
        for k, (label, prims) in enumerate(shape_primitives(pp.problem.obstacles)):
            for m, (kind, dims, T) in enumerate(prims):
                geometry = {
                    "sphere": lambda d: coal.Sphere(float(d[0])),
                    "cylinder": lambda d: coal.Cylinder(float(d[0]), float(d[1])),
                    "box": lambda d: coal.Box(*(float(v) for v in d)),
                }[kind](dims)
                obj = pin.GeometryObject(
                    f"obstacle{k}_{m}_{label.replace(' ', '_')}", 0, 0, pin.SE3(T[:3, :3], T[:3, 3]), geometry
                )
                self._obstacle_ids.append(self.cmodel.addGeometryObject(obj))
        self.cmodel.addAllCollisionPairs()
        pin.removeCollisionPairs(self.model, self.cmodel, str(pp.srdf))
        from pyroboplan.planning.rrt import RRTPlannerOptions

        self.options = dict(
            max_step_size=check_step,
            max_connection_dist=step,
            rrt_connect=True,
            bidirectional_rrt=True,
            max_planning_time=time_limit,
            goal_biasing_probability=0.0,
            fast_return=True,
        )
        self._Options = RRTPlannerOptions

    def check(self) -> dict[str, Any]:
        """Asserts as `MplibPeer.check`, on pinocchio's model and geometry model."""
        import pinocchio as pin
        from pyroboplan.core.utils import check_collisions_at_state

        pp, model = self.pp, self.model
        n = pp.lo.shape[0]
        assert model.nq == n and model.nv == n, (model.nq, model.nv)
        assert np.allclose(model.lowerPositionLimit, pp.lo, atol=1e-15, rtol=0) and np.allclose(
            model.upperPositionLimit, pp.hi, atol=1e-15, rtol=0
        )
        data = model.createData()
        ids = [model.getFrameId(name) for name in (*pp.links, TIP_LINK)]
        fk_err = 0.0
        for q in random_configurations(pp, 50, 1):
            pin.framesForwardKinematics(model, data, q)
            for fid, T in zip(ids, spacearm_frames(pp, q), strict=True):
                fk_err = max(fk_err, float(np.max(np.abs(data.oMf[fid].homogeneous - T))))
        assert fk_err <= FK_TOL, f"pyroboplan: FK differs from spacearm's by {fk_err:.3g}"
        got: dict[str, list[Primitive]] = {}
        obstacles: list[Primitive] = []
        for gid, g in enumerate(self.cmodel.geometryObjects):
            T_joint_geom = g.placement.homogeneous
            if gid in self._obstacle_ids:
                obstacles.append(self._primitive(g.geometry, T_joint_geom))
                continue
            frame = model.frames[g.parentFrame]
            T_link_geom = np.linalg.inv(frame.placement.homogeneous) @ T_joint_geom
            got.setdefault(frame.name, []).append(self._primitive(g.geometry, T_link_geom))
        for link, prims in expected_link_primitives(pp).items():
            assert_same_primitives(f"pyroboplan link {link}", prims, got.get(link, []))
        assert_same_primitives(
            "pyroboplan obstacles",
            [p for _, ps in shape_primitives(pp.problem.obstacles) for p in ps],
            obstacles,
        )
        link_pairs: set[frozenset[str]] = set()
        obstacle_links: dict[int, set[str]] = {}
        for cp in self.cmodel.collisionPairs:
            a, b = cp.first, cp.second
            if a in self._obstacle_ids or b in self._obstacle_ids:
                o, other = (a, b) if a in self._obstacle_ids else (b, a)
                assert other not in self._obstacle_ids
                obstacle_links.setdefault(o, set()).add(
                    model.frames[self.cmodel.geometryObjects[other].parentFrame].name
                )
                continue
            fa = model.frames[self.cmodel.geometryObjects[a].parentFrame].name
            fb = model.frames[self.cmodel.geometryObjects[b].parentFrame].name
            assert fa != fb
            link_pairs.add(frozenset((fa, fb)))
        assert link_pairs == expected_link_pairs(pp), (
            f"pyroboplan checks the link pairs {sorted(map(sorted, link_pairs))}"
        )
        for o in self._obstacle_ids:
            assert obstacle_links.get(o) == set(pp.links), (
                f"pyroboplan: obstacle geometry {o} against {obstacle_links.get(o)}"
            )

        def collides(q: FloatArray) -> bool:
            return bool(check_collisions_at_state(self.model, self.cmodel, q))

        hits = assert_verdicts(pp, collides, "pyroboplan")
        return {"fk_max_error": fk_err, "verdict_samples": VERDICT_SAMPLES, "verdict_colliding": hits}

    @staticmethod
    def _primitive(g: Any, T: FloatArray) -> Primitive:
        import coal

        if isinstance(g, coal.Sphere):
            return ("sphere", np.array([g.radius]), T)
        if isinstance(g, coal.Cylinder):
            return ("cylinder", np.array([g.radius, 2.0 * g.halfLength]), T)
        if isinstance(g, coal.Box):
            return ("box", 2.0 * np.asarray(g.halfSide, dtype=np.float64), T)
        return (type(g).__name__, np.zeros(0), T)

    def plan(self, seed: int) -> PeerRun:
        """One RRT-Connect plan (pyroboplan seeds numpy's global generator with `seed`)."""
        from pyroboplan.planning.rrt import RRTPlanner

        options = self._Options(rng_seed=seed, **self.options)
        planner = RRTPlanner(self.model, self.cmodel, options)
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            t0 = time.perf_counter()
            path = planner.plan(self.pp.q_start.copy(), self.pp.q_goal.copy())
            planning_s = time.perf_counter() - t0
        n = self.pp.lo.shape[0]
        if not path:
            message = out.getvalue().strip().splitlines()
            return PeerRun(False, message[-1] if message else "no path", np.empty((0, n)), planning_s)
        return PeerRun(True, "path", np.array(path, dtype=np.float64).reshape(-1, n), planning_s)
