"""Property: every path any planner returns keeps clear of the obstacles, the body and itself all along.

Random arms (3-7 revolute joints, random DH rows, link radii and joint limits) among random spheres,
boxes and capsules, sometimes beside a spacecraft body and sometimes on a free-floating base, are
planned by every planner, with and without shortcutting. Each returned path is judged three ways: by
the independent verifier (`verify_path`: its verdict and its certified lower bound on the clearance), by
dense sampling with this file's own forward kinematics and distances (read from the scenario dict, not
from the core's arrays), and by coal on a subsample. Planning twice with one seed gives the same path.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass
from typing import Any

import coal
import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, note, settings
from hypothesis import seed as fixed_seed
from hypothesis import strategies as st

import spacearm_cli as sa
from spacearm_cli.core.floating.base_motion import integrate_edge
from spacearm_cli.core.planning.plan import plan as core_plan
from spacearm_cli.core.planning.registry import DEFAULT_PLANNER
from spacearm_cli.core.types import PlanResult, Problem, Status
from spacearm_cli.core.verify import bisection as verify_bisection
from spacearm_cli.core.verify import path as verify_path_module
from spacearm_cli.core.verify import verify_path
from spacearm_cli.core.verify.geometry import (
    certify_edge_parts_np,
    certify_floating_edge_np,
    clearance_parts_np,
)
from spacearm_cli.scenario import planner_options

FloatArray = np.ndarray

SAMPLES = 200  # dense configurations per edge (intervals; SAMPLES + 1 configurations with both ends)
COAL_STRIDE = 50  # coal re-measures every COAL_STRIDE-th dense configuration and each edge's closest one
GOLDEN_STEPS = 40  # golden-section steps per segment-box distance: t to 0.618^40 ~ 4e-9 of the segment
FREE = 0.01  # [m] the start and the goal configuration keep this clear of every shape and of themselves


# ---------------------------------------------------------------------------------------------------
# This file's own model of a scenario dict: forward kinematics and shapes, in SI units and radians.


def _rot_x(angle: float) -> FloatArray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0, 0.0], [0.0, c, -s, 0.0], [0.0, s, c, 0.0], [0.0, 0.0, 0.0, 1.0]])


def _trans(x: float, y: float, z: float) -> FloatArray:
    T = np.eye(4)
    T[:3, 3] = x, y, z
    return T


def _rot_z_batch(theta: FloatArray) -> FloatArray:
    c, s = np.cos(theta), np.sin(theta)
    T = np.zeros((theta.shape[0], 4, 4))
    T[:, 0, 0], T[:, 0, 1], T[:, 1, 0], T[:, 1, 1] = c, -s, s, c
    T[:, 2, 2] = T[:, 3, 3] = 1.0
    return T


def _rpy(rpy_deg: list[float]) -> FloatArray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), the scenario format's convention, from elementary rotations."""
    roll, pitch, yaw = np.radians(rpy_deg)
    rx = np.array([[1, 0, 0], [0, math.cos(roll), -math.sin(roll)], [0, math.sin(roll), math.cos(roll)]])
    ry = np.array([[math.cos(pitch), 0, math.sin(pitch)], [0, 1, 0], [-math.sin(pitch), 0, math.cos(pitch)]])
    rz = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
    return rz @ ry @ rx


@dataclass(frozen=True)
class Arm:
    """An arm of a scenario dict: its DH rows in radians, end-effector row, link radii, checked pairs."""

    rows: list[tuple[float, float, float, float]]  # (a, alpha, d, theta offset) per joint
    ee: tuple[float, float, float, float]
    radii: FloatArray
    pairs: list[
        tuple[int, int]
    ]  # link pairs (0-based) checked against each other (no link here has length 0)
    mounted: tuple[int, ...]  # links (0-based) never checked against the body

    @classmethod
    def of(cls, data: dict[str, Any]) -> Arm:
        arm = data["arm"]
        rows = [
            (j["a"], math.radians(j["alpha"]), j["d"], math.radians(j.get("theta", 0.0)))
            for j in arm["joints"]
        ]
        e = arm["end_effector"]
        ee = (e["a"], math.radians(e["alpha"]), e["d"], math.radians(e.get("theta", 0.0)))
        n = len(rows)
        r = arm["link_radius"]
        radii = np.asarray(r if isinstance(r, list) else [r] * n, dtype=np.float64)
        allowed = {tuple(sorted((i - 1, j - 1))) for i, j in arm.get("allowed_collisions", [])}
        pairs = [(i, j) for i in range(n) for j in range(i + 2, n) if (i, j) not in allowed]
        if not arm.get("self_collision", True):
            pairs = []
        mounted = tuple(k - 1 for k in data.get("base", {}).get("mounted_links", [1]))
        return cls(rows, ee, radii, pairs, mounted)

    @property
    def n(self) -> int:
        return len(self.rows)

    def points(self, Q: FloatArray) -> FloatArray:
        """Joint origins 1..N and the end-effector (K, N+1, 3) [m] of K configurations (K, N) [rad]:
        each modified-DH row is Rx(alpha) Tx(a) Rz(theta + q) Tz(d)."""
        Q = np.atleast_2d(Q)
        T = np.tile(np.eye(4), (Q.shape[0], 1, 1))
        out = []
        for i, (a, alpha, d, theta) in enumerate([*self.rows, self.ee]):
            q = Q[:, i] if i < self.n else np.zeros(Q.shape[0])
            T = T @ (_rot_x(alpha) @ _trans(a, 0.0, 0.0)) @ _rot_z_batch(theta + q) @ _trans(0.0, 0.0, d)
            out.append(T[:, :3, 3])
        return np.stack(out, axis=1)


@dataclass(frozen=True)
class Shape:
    """One shape of a scenario dict: a sphere (a point core), a capsule (a segment) or a box (a solid)."""

    kind: str
    radius: float  # around the core; 0 for a box
    a: FloatArray  # sphere centre, capsule end, box centre
    b: FloatArray  # capsule's other end (= a otherwise)
    R: FloatArray  # box rotation (box to frame)
    half: FloatArray  # box half sizes

    @classmethod
    def of(cls, spec: dict[str, Any]) -> Shape:
        kind = spec.get("shape", "sphere")
        eye, zero = np.eye(3), np.zeros(3)
        if kind == "sphere":
            c = np.asarray(spec["center"], dtype=np.float64)
            return cls(kind, spec["radius"], c, c, eye, zero)
        if kind == "capsule":
            a, b = np.asarray(spec["from"], dtype=np.float64), np.asarray(spec["to"], dtype=np.float64)
            return cls(kind, spec["radius"], a, b, eye, zero)
        c = np.asarray(spec["center"], dtype=np.float64)
        return cls(kind, 0.0, c, c, _rpy(spec.get("rpy", [0.0, 0.0, 0.0])), 0.5 * np.asarray(spec["size"]))

    def segment_distance(self, a: FloatArray, b: FloatArray) -> FloatArray:
        """Distance from segments a-b (..., 3) to the shape's core [m] (0 where they meet a box)."""
        if self.kind == "sphere":
            return _point_segment(self.a, a, b)
        if self.kind == "capsule":
            return _segment_segment(a, b, self.a, self.b)
        return _min_along(self._box_distance, a, b)

    def _box_distance(self, x: FloatArray) -> FloatArray:
        """Distance from points x (..., 3) to the solid box [m], 0 inside."""
        local = (x - self.a) @ self.R  # R^T (x - c), as row vectors
        return np.linalg.norm(np.maximum(np.abs(local) - self.half, 0.0), axis=-1)


def _dot(u: FloatArray, v: FloatArray) -> FloatArray:
    return np.sum(u * v, axis=-1)


def _point_segment(x: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """Distance from points x to segments a-b (broadcast) [m]: the clamped projection."""
    ab = b - a
    t = np.clip(_dot(x - a, ab) / np.maximum(_dot(ab, ab), 1e-300), 0.0, 1.0)
    return np.linalg.norm(x - (a + t[..., None] * ab), axis=-1)


def _segment_segment(p0: FloatArray, p1: FloatArray, q0: FloatArray, q1: FloatArray) -> FloatArray:
    """Distance between segments p0-p1 and q0-q1 (broadcast, neither of zero length) [m]: the closest
    parameter on the first clamped, the second's then clamped and the first's recomputed (Ericson,
    Real-Time Collision Detection 5.1.9), and never above an end point's distance to the other."""
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a, e, b, c, f = _dot(d1, d1), _dot(d2, d2), _dot(d1, d2), _dot(d1, r), _dot(d2, r)
    denom = a * e - b * b
    s = np.where(denom > 1e-12 * a * e, np.clip((b * f - c * e) / np.where(denom > 0, denom, 1.0), 0, 1), 0.0)
    t = (b * s + f) / e
    s = np.where(t < 0, np.clip(-c / a, 0, 1), np.where(t > 1, np.clip((b - c) / a, 0, 1), s))
    t = np.clip(t, 0, 1)
    closest = np.linalg.norm(p0 + s[..., None] * d1 - q0 - t[..., None] * d2, axis=-1)
    ends = np.minimum(
        np.minimum(_point_segment(p0, q0, q1), _point_segment(p1, q0, q1)),
        np.minimum(_point_segment(q0, p0, p1), _point_segment(q1, p0, p1)),
    )
    return np.minimum(closest, ends)


def _min_along(dist: Any, a: FloatArray, b: FloatArray) -> FloatArray:
    """min over t in [0, 1] of dist(a + t (b - a)), for dist convex along the segment (the distance to a
    convex set): golden-section search, keeping the least value evaluated (never below the true minimum
    by construction, above it by at most the segment's length times the final bracket)."""
    g = (math.sqrt(5.0) - 1.0) / 2.0
    shape = np.broadcast_shapes(a.shape, b.shape)[:-1]
    lo, hi = np.zeros(shape), np.ones(shape)

    def at(t: FloatArray) -> FloatArray:
        return dist(a + t[..., None] * (b - a))

    best = np.minimum(at(lo), at(hi))
    t1, t2 = hi - g * (hi - lo), lo + g * (hi - lo)
    f1, f2 = at(t1), at(t2)
    for _ in range(GOLDEN_STEPS):
        best = np.minimum(best, np.minimum(f1, f2))
        left = f1 < f2  # the minimum lies in [lo, t2]
        hi = np.where(left, t2, hi)
        lo = np.where(left, lo, t1)
        t1_new, t2_new = hi - g * (hi - lo), lo + g * (hi - lo)
        moved = np.where(left, t1_new, t2_new)
        f_moved = at(moved)
        f1, f2, t1, t2 = (
            np.where(left, f_moved, f2),
            np.where(left, f1, f_moved),
            np.where(left, t1_new, t2),
            np.where(left, t1, t2_new),
        )
    return np.minimum(best, np.minimum(f1, f2))


@dataclass(frozen=True)
class World:
    """A scenario dict as this file sees it: the arm, the obstacles (inertial) and the body (base frame)."""

    arm: Arm
    obstacles: list[Shape]
    body: list[Shape]

    @classmethod
    def of(cls, data: dict[str, Any]) -> World:
        base = data.get("base", {})
        return cls(
            Arm.of(data),
            [Shape.of(s) for s in data.get("obstacles", [])],
            [Shape.of(s) for s in base.get("body", [])],
        )

    def clearances(self, P_I: FloatArray, P_b: FloatArray) -> dict[str, FloatArray]:
        """Clearances [m] of K configurations, given their points in the inertial frame P_I and the base
        frame P_b (K, N+1, 3): "obstacles" (K, N, M), "body" (K, N, B) with the mounted links at +inf,
        "pairs" (K, P)."""
        radii = self.arm.radii[None, :]
        out: dict[str, FloatArray] = {}
        for name, shapes, P in (("obstacles", self.obstacles, P_I), ("body", self.body, P_b)):
            cols = [s.segment_distance(P[:, :-1], P[:, 1:]) - radii - s.radius for s in shapes]
            out[name] = np.stack(cols, axis=-1) if cols else np.full((P.shape[0], self.arm.n, 0), np.inf)
        out["body"][:, list(self.arm.mounted), :] = np.inf
        if self.arm.pairs:
            i, j = np.array(self.arm.pairs).T
            gap = _segment_segment(P_b[:, i], P_b[:, i + 1], P_b[:, j], P_b[:, j + 1])
            out["pairs"] = gap - self.arm.radii[i] - self.arm.radii[j]
        else:
            out["pairs"] = np.full((P_b.shape[0], 0), np.inf)
        return out

    def least(self, P_I: FloatArray, P_b: FloatArray) -> FloatArray:
        """The least clearance (K,) [m] to everything."""
        return _least(self.clearances(P_I, P_b))


def _least(parts: dict[str, FloatArray]) -> FloatArray:
    """The least of `World.clearances` per configuration (K,) [m]."""
    flat = [c.reshape(c.shape[0], -1) for c in parts.values()]
    return np.min(np.concatenate(flat, axis=1), axis=1, initial=np.inf)


# ---------------------------------------------------------------------------------------------------
# coal, a third opinion: the same clearances from its own capsule, sphere and box distance routines.


def _coal_transform(R: FloatArray, p: FloatArray) -> coal.Transform3s:
    return coal.Transform3s(
        np.ascontiguousarray(R, dtype=np.float64), np.ascontiguousarray(p, dtype=np.float64)
    )


def _z_to(u: FloatArray) -> FloatArray:
    """A rotation taking the z axis to the unit vector u."""
    z = np.array([0.0, 0.0, 1.0])
    v, c = np.cross(z, u), float(np.dot(z, u))
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    V = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + V + V @ V / (1.0 + c)


def _coal_segment(a: FloatArray, b: FloatArray, radius: float) -> tuple[Any, coal.Transform3s]:
    """A capsule of `radius` around the segment a-b as a coal geometry and its pose."""
    length = float(np.linalg.norm(b - a))
    return coal.Capsule(radius, length), _coal_transform(_z_to((b - a) / length), 0.5 * (a + b))


def _coal_shape(s: Shape) -> tuple[Any, coal.Transform3s]:
    if s.kind == "sphere":
        return coal.Sphere(s.radius), _coal_transform(np.eye(3), s.a)
    if s.kind == "capsule":
        return _coal_segment(s.a, s.b, s.radius)
    return coal.Box(*(2.0 * s.half)), _coal_transform(s.R, s.a)


def coal_clearances(world: World, P_I: FloatArray, P_b: FloatArray) -> dict[str, FloatArray]:
    """`World.clearances` of one configuration (points (N+1, 3)), measured by coal."""
    arm = world.arm
    request, result = coal.DistanceRequest(), coal.DistanceResult()
    request.gjk_tolerance = 1e-10  # coal's default 1e-6 stops GJK a micrometre short on capsules and boxes

    def dist(g1: Any, T1: Any, g2: Any, T2: Any) -> float:
        result.clear()
        return float(coal.distance(g1, T1, g2, T2, request, result))

    links_I = [_coal_segment(P_I[i], P_I[i + 1], arm.radii[i]) for i in range(arm.n)]
    links_b = [_coal_segment(P_b[i], P_b[i + 1], arm.radii[i]) for i in range(arm.n)]
    out: dict[str, FloatArray] = {}
    for name, shapes, links in (("obstacles", world.obstacles, links_I), ("body", world.body, links_b)):
        geoms = [_coal_shape(s) for s in shapes]
        out[name] = np.array([[dist(*link, *g) for g in geoms] for link in links]).reshape(arm.n, len(geoms))
    out["body"][list(arm.mounted), :] = np.inf
    out["pairs"] = np.array([dist(*links_b[i], *links_b[j]) for i, j in arm.pairs])
    return out


# ---------------------------------------------------------------------------------------------------
# Random scenarios, as scenario dicts (the YAML format: degrees and metres).


def _clear_of(world: World, Q: FloatArray) -> float:
    """The least clearance of configurations Q (K, N) [rad] to everything (a fixed base)."""
    P = world.arm.points(Q)
    return float(world.least(P, P).min())


def _apart(a: Shape, b: Shape) -> float:
    """Clearance [m] of two shapes (coal's distance of the rounded cores; to ~1e-5 m for two boxes)."""
    request = coal.DistanceRequest()
    return float(coal.distance(*_coal_shape(a), *_coal_shape(b), request, coal.DistanceResult()))


def _shape_near(rng: np.random.Generator, kind: str, anchor: FloatArray) -> dict[str, Any]:
    """A random shape of `kind` near the point `anchor` [m]."""
    center = anchor + rng.normal(scale=0.12, size=3)
    if kind == "sphere":
        return {"center": center.tolist(), "radius": float(rng.uniform(0.03, 0.2))}
    if kind == "capsule":
        u = rng.normal(size=3)
        half = rng.uniform(0.05, 0.4) * u / np.linalg.norm(u)
        return {
            "shape": "capsule",
            "from": (center - half).tolist(),
            "to": (center + half).tolist(),
            "radius": float(rng.uniform(0.02, 0.1)),
        }
    return {
        "shape": "box",
        "center": center.tolist(),
        "size": rng.uniform(0.04, 0.5, 3).tolist(),
        "rpy": rng.uniform(-180.0, 180.0, 3).tolist(),
    }


def _free_shape(
    rng: np.random.Generator, world: World, kind: str, Q: FloatArray, body: bool
) -> dict[str, Any] | None:
    """A shape of `kind` near the arm somewhere along the straight joint-space line through the rows of
    Q, clear of the arm by FREE at every row of Q; None after 30 tries."""
    for _ in range(30):
        t = rng.uniform(-0.2, 1.2)
        q = Q[0] + t * (Q[-1] - Q[0]) + rng.normal(scale=0.3, size=Q.shape[1])
        P = world.arm.points(q)[0]
        link = int(rng.integers(world.arm.n))
        anchor = P[link] + rng.uniform() * (P[link + 1] - P[link])
        spec = _shape_near(rng, kind, anchor)
        trial = World(world.arm, [] if body else [Shape.of(spec)], [Shape.of(spec)] if body else [])
        if _clear_of(trial, Q) >= FREE:
            return spec
    return None


@st.composite
def scenarios(draw: st.DrawFn, floating: bool = False) -> dict[str, Any]:
    """A random valid scenario dict: an arm, a collision-free start, a target that is the end-effector of
    another collision-free configuration, obstacles near the arm and maybe a spacecraft body."""
    n = draw(st.integers(3, 7))
    twist = st.one_of(st.sampled_from([0.0, 90.0, -90.0]), st.floats(-180.0, 180.0))

    def row(mast: bool) -> dict[str, Any]:
        """A DH row whose link (joint to joint) is 0.1-0.6 m long: along a, along d, or both."""
        length = draw(st.floats(0.0, 0.6) if mast else st.floats(0.1, 0.6))
        phi = draw(st.sampled_from([0.0, 90.0]) | st.floats(0.0, 90.0))
        return {
            "a": length * math.cos(math.radians(phi)),
            "alpha": draw(twist),
            "d": length * math.sin(math.radians(phi)),
            "theta": draw(st.just(0.0) | st.floats(-180.0, 180.0)),
        }

    joints = [row(mast=True)] + [row(mast=False) for _ in range(n - 1)]
    end_effector = row(mast=False)
    if draw(st.booleans()):
        link_radius: float | list[float] = draw(st.floats(0.01, 0.08))
    else:
        link_radius = draw(st.lists(st.floats(0.01, 0.08), min_size=n, max_size=n))
    limited = draw(st.lists(st.booleans(), min_size=n, max_size=n))
    kinds = draw(st.lists(st.sampled_from(["sphere", "box", "capsule"]), max_size=6))
    body_kinds = draw(st.sampled_from([[], [], ["bus"], ["bus", "box"], ["box"]]))
    allow_a_pair = n >= 4 and draw(st.booleans())
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))

    data: dict[str, Any] = {
        "schema_version": 1,
        "name": "property",
        "arm": {"joints": joints, "end_effector": end_effector, "link_radius": link_radius},
    }
    if allow_a_pair:
        i = int(rng.integers(1, n - 1))
        data["arm"]["allowed_collisions"] = [[i, int(rng.integers(i + 2, n + 1))]]
    world = World.of(data)

    def free_configuration() -> FloatArray | None:
        for _ in range(40):
            q = rng.uniform(-np.pi, np.pi, n)
            if _clear_of(world, q[None, :]) >= FREE:
                return q
        return None

    q_start, q_goal = free_configuration(), free_configuration()
    assume(q_start is not None and q_goal is not None)
    assert q_start is not None and q_goal is not None
    ee = world.arm.points(np.stack([q_start, q_goal]))[:, -1]
    assume(np.linalg.norm(ee[1] - ee[0]) > 0.1)  # a path with at least one edge
    Q = np.stack([q_start, q_goal])
    for k, row_ in enumerate(joints):
        if limited[k]:
            lo, hi = np.degrees(Q[:, k].min()), np.degrees(Q[:, k].max())
            row_["limits"] = [float(lo - rng.uniform(5.0, 90.0)), float(hi + rng.uniform(5.0, 90.0))]

    obstacles = [s for kind in kinds if (s := _free_shape(rng, world, kind, Q, body=False)) is not None]
    body: list[dict[str, Any]] = []
    for kind in body_kinds:
        if kind == "bus":  # the spacecraft's bus round the base frame's origin, shrunk until clear
            size = rng.uniform(0.2, 1.2, 3)
            for _ in range(8):
                spec = {
                    "shape": "box",
                    "center": rng.normal(scale=0.05, size=3).tolist(),
                    "size": size.tolist(),
                }
                if _clear_of(World(world.arm, [], [Shape.of(spec)]), Q) >= FREE:
                    body.append(spec)
                    break
                size = 0.7 * size
        elif (s := _free_shape(rng, world, kind, Q, body=True)) is not None:
            body.append(s)
    # An obstacle inside the body is bad input: keep those clear of it at the start.
    obstacles = [o for o in obstacles if all(_apart(Shape.of(o), Shape.of(b)) > FREE for b in body)]
    data["start"] = {"joints": np.degrees(q_start).tolist()}
    data["goal"] = {"position": ee[1].tolist(), "tolerance": 0.02}
    data["obstacles"] = obstacles
    data["base"] = {"type": "fixed", "body": body}
    if floating:
        mass = float(rng.uniform(500.0, 2000.0))
        side = float(rng.uniform(1.0, 2.0))
        inertia = mass * 2 * side**2 / 12
        data["base"] = {
            "type": "free_floating",
            "spacecraft": {
                "mass": mass,
                "com": [0.0, 0.0, 0.0],
                "inertia": [[inertia, 0.0, 0.0], [0.0, inertia, 0.0], [0.0, 0.0, inertia]],
            },
            "links": {"model": "slender", "linear_density": 20.0, "radius": 0.05},
            "body": body,
        }
    return data


# ---------------------------------------------------------------------------------------------------
# Planning, and the three judgements of a path.


def _quat_matrices(quats: FloatArray) -> FloatArray:
    """Rotation matrices (K, 3, 3) of unit quaternions (K, 4) ``(w, x, y, z)``."""
    q = quats / np.linalg.norm(quats, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack(
        [
            [1 - 2 * (y**2 + z**2), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x**2 + z**2), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x**2 + y**2)],
        ]
    ).transpose(2, 0, 1)


def _links(P: FloatArray) -> FloatArray:
    """The verifier's link segments (K, N, 2, 3) of this file's DH arm's joint positions P (K, N+1, 3)."""
    return np.stack([P[:, :-1], P[:, 1:]], axis=2)


def _placed(P_b: FloatArray, poses: FloatArray) -> FloatArray:
    """Base-frame points (K, M, 3) in the inertial frame by base poses (K, 7) ``[w, x, y, z, r]``."""
    return np.einsum("kab,kmb->kma", _quat_matrices(poses[:, :4]), P_b) + poses[:, None, 4:]


IDENTITY_POSE = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])


@dataclass(frozen=True)
class Edge:
    """One edge sampled densely: the parameters s, its configurations' points in both frames, the
    clearances of `World.clearances` and their least per configuration."""

    s: FloatArray
    P_I: FloatArray
    P_b: FloatArray
    parts: dict[str, FloatArray]
    least: FloatArray

    @property
    def worst(self) -> int:
        return int(np.argmin(self.least))

    def describe(self, k: int) -> str:
        """What comes closest in configuration k, for messages."""
        name = min(self.parts, key=lambda n: float(np.min(self.parts[n][k], initial=np.inf)))
        c = self.parts[name][k]
        where = np.unravel_index(int(np.argmin(c)), c.shape)
        return f"s = {self.s[k]:.3f}: {name} {tuple(int(w) for w in where)} at {float(c.min()):.6g} m"


def dense_edge(world: World, q0: FloatArray, q1: FloatArray, poses: FloatArray) -> Edge:
    """The edge q0 -> q1 at SAMPLES + 1 evenly spaced configurations, the base at `poses` (SAMPLES + 1, 7)
    along it."""
    s = np.linspace(0.0, 1.0, SAMPLES + 1)
    P_b = world.arm.points(q0 + s[:, None] * (q1 - q0))
    P_I = _placed(P_b, poses)
    parts = world.clearances(P_I, P_b)
    return Edge(s, P_I, P_b, parts, _least(parts))


def base_along(problem: Problem, q0: FloatArray, q1: FloatArray, pose0: FloatArray) -> FloatArray:
    """The base pose (SAMPLES + 1, 7) at the dense configurations of an edge from `pose0`: integrated
    SAMPLES RK4 steps (far finer than planned) for a free-floating base, the identity for a fixed one."""
    if problem.mass is None:
        return np.tile(IDENTITY_POSE, (SAMPLES + 1, 1))
    quats, pos = integrate_edge(problem.chain, problem.mass, q0, q1, pose0[:4], pose0[4:], SAMPLES)
    return np.concatenate([quats, pos], axis=1)


def coal_agrees(world: World, problem: Problem, edge: Edge, which: list[int]) -> None:
    """At configurations `which` of `edge`, coal's clearances and the verifier's own distances agree with
    this file's, and coal finds nothing touching."""
    theirs = clearance_parts_np(problem, _links(edge.P_I[which]), _links(edge.P_b[which]))[:, 0]
    np.testing.assert_allclose(theirs, edge.least[which], rtol=0, atol=1e-8)
    for i in which:
        for name, coal_c in coal_clearances(world, edge.P_I[i], edge.P_b[i]).items():
            mine = edge.parts[name][i]
            finite = np.isfinite(mine)
            assert np.all(coal_c[finite] > 0.0), f"coal finds {name} touching at s = {edge.s[i]:.3f}"
            np.testing.assert_allclose(coal_c[finite], mine[finite], rtol=0, atol=1e-6)


def check_path(data: dict[str, Any], problem: Problem, result: PlanResult, margin: float = 0.0) -> float:
    """Assert that the path of `result` keeps positive clearance along every edge, judged by the verifier
    (its verdict and its certified bound), by this file's dense sampling (more than `margin` [m], the
    clearance a planner keeps) and by coal; returns the least dense clearance [m]."""
    world = World.of(data)
    Q, B = result.tree_q[result.path], result.tree_base[result.path]
    floating = problem.mass is not None
    path = result.found_path(problem)
    assert np.array_equal(Q[0], problem.q_start)
    P_nodes = _placed(world.arm.points(Q), B)
    np.testing.assert_allclose(P_nodes, path.points, rtol=0, atol=1e-9)  # this file's FK is the planner's
    certified, certified_pairs = np.inf, np.inf
    if result.status.success:
        goal = data["goal"]
        assert np.linalg.norm(P_nodes[-1, -1] - np.asarray(goal["position"])) <= goal["tolerance"]
        verification = verify_path(problem, Q, path.points, B if floating else None, problem.rk4_steps)
        assert verification.passed, verification.failures
        assert verification.min_clearance > 0.0
        certified = verification.min_clearance
        if verification.min_self_clearance is not None:
            certified_pairs = verification.min_self_clearance
    dense, dense_pairs = np.inf, np.inf
    for k in range(Q.shape[0] - 1):
        q0, q1 = Q[k], Q[k + 1]
        if not result.status.success:  # a path without the verifier's verdict: certify its edges here
            if floating:
                free, bounds, _ = certify_floating_edge_np(
                    problem, q0, q1, B[k, :4], B[k, 4:], 4 * problem.rk4_steps, gap=np.inf
                )
            else:
                free, bounds = certify_edge_parts_np(problem, q0, q1, gap=np.inf)
            assert free and bounds[0] > 0.0, f"edge {k}: no certified clearance ({bounds[0]:.4g} m)"
            certified = min(certified, float(bounds[0]))
        poses = base_along(problem, q0, q1, B[k])
        assert np.max(np.abs(poses[-1] - B[k + 1])) < 1e-5, f"edge {k}: the planned base pose is off"
        edge = dense_edge(world, q0, q1, poses)
        assert edge.least[edge.worst] > 0.0, f"edge {k} collides at {edge.describe(edge.worst)}"
        # The planner rejects an edge whose clearance falls to its margin (up to its own model of a
        # free-floating base's motion, which differs from the dense one by the RK4 error).
        kept = margin - (1e-6 if floating else 1e-9)
        assert edge.least[edge.worst] > kept, f"edge {k} within the margin at {edge.describe(edge.worst)}"
        coal_agrees(world, problem, edge, sorted({*range(0, SAMPLES + 1, COAL_STRIDE), edge.worst}))
        dense = min(dense, float(edge.least[edge.worst]))
        dense_pairs = min(dense_pairs, float(np.min(edge.parts["pairs"], initial=np.inf)))
    # A certified bound is a lower bound of the clearance along the motion, so never above a dense sample
    # (a free-floating base allowing for the verifier's interpolated base against the dense RK4 one).
    slack = 1e-6 if floating else 1e-9
    assert certified <= dense + slack, f"certified {certified} m, above a dense sample's {dense} m"
    assert certified_pairs <= dense_pairs + slack, f"certified {certified_pairs} m, above {dense_pairs} m"
    return dense


@dataclass(frozen=True)
class Setting:
    """A planner with its options (small budgets keep the file quick), on a fixed or free-floating base."""

    algorithm: str
    options: dict[str, Any]
    floating: bool = False


SHORTCUT = {"shortcut": True, "shortcut_rounds": 40}
RRT = {"max_iterations": 1000, "goal_bias": 0.1, "step": 0.3}
CONNECT = {"max_iterations": 400}
# RRT* runs warm-started from RRT-Connect's path (its default, with its test options), or cold with a
# budget of its own.
STAR_COLD = {"max_iterations": 300, "goal_bias": 0.2, "warm_start": False}
# Every registered planner with its test options, and with shortcutting; the paper's on a free-floating base.
SETTINGS = {
    **{name: Setting(name, dict(spec.test_options)) for name, spec in sa.PLANNERS.items()},
    **{
        f"{name}+shortcut": Setting(name, {**spec.test_options, **SHORTCUT})
        for name, spec in sa.PLANNERS.items()
    },
    f"{DEFAULT_PLANNER} free-floating": Setting(DEFAULT_PLANNER, dict(RRT), floating=True),
}


def plan_twice(
    data: dict[str, Any], algorithm: str, options: dict[str, Any], seed: int
) -> tuple[Problem, PlanResult]:
    """Plan the scenario dict with `algorithm`, `options` and `seed`, twice, asserting that both runs give
    the same path."""
    loaded = sa.scenario_from_dict(data, name="property")
    problem = loaded.to_problem()
    chosen = planner_options(loaded.scenario, algorithm, **options)
    sa.PLANNERS[algorithm].validate(problem, chosen)
    first = core_plan(problem, chosen, np.random.default_rng(seed))
    again = core_plan(problem, chosen, np.random.default_rng(seed))
    assert first.status == again.status and first.iterations == again.iterations
    assert np.array_equal(first.tree_q[first.path], again.tree_q[again.path])
    assert np.array_equal(first.tree_base[first.path], again.tree_base[again.path])
    return problem, first


def connects(data: dict[str, Any], seed: int) -> bool:
    """Whether RRT-Connect finds a path within its budget here: a warm-started RRT* finds the same one
    first, and without one it would spend 20 000 RRT-Connect iterations before running cold."""
    loaded = sa.scenario_from_dict(data, name="property")
    options = planner_options(loaded.scenario, "rrt-connect", **CONNECT)
    return len(core_plan(loaded.to_problem(), options, np.random.default_rng(seed)).path) > 0


MARGIN = sa.PlannerOptions().clearance_margin  # [m] no setting here changes it

# Paths checked per setting: each run plans until it has this many (a plan without a path is no example).
PATHS = {"rrt": 5, "rrt-star": 5, "rrt-star+shortcut": 5, "rrt free-floating": 5}
PATHS_PER_SETTING = 6


@pytest.fixture
def loose_verifier_bound(monkeypatch: pytest.MonkeyPatch) -> None:
    """Let `verify_path` refine its least clearance bound only to within 1 mm or 25 % (not 0.1 mm or 1 %).

    Its verdict does not depend on these (every edge is certified with an unlimited gap first), only how
    tight the reported lower bound is; at 0.1 mm a long edge near a box took it 10-25 s to refine.
    """
    monkeypatch.setattr(verify_path_module, "BOUND_GAP", 1e-3)
    monkeypatch.setattr(verify_bisection, "BOUND_FRACTION", 0.25)


@pytest.mark.usefixtures("loose_verifier_bound")
@pytest.mark.parametrize("name", list(SETTINGS))
def test_every_returned_path_keeps_clear_along_its_motion(name: str) -> None:
    """Each planner's path, on random arms among random shapes, passes the verifier, is clear at every
    dense sample and clear to coal; the same seed plans the same path (`warm`: RRT*'s warm start)."""
    setting = SETTINGS[name]

    @settings(
        max_examples=PATHS.get(name, PATHS_PER_SETTING),
        deadline=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
    )
    @given(scenarios(floating=setting.floating), st.integers(0, 2**16), st.booleans())
    def check(data: dict[str, Any], seed: int, warm: bool) -> None:
        options = setting.options
        if setting.algorithm == "rrt-star":
            if warm:
                assume(connects(data, seed))
            else:
                options = options | STAR_COLD
        note(f"{setting.algorithm} with {options}, seed {seed}, scenario {data!r}")
        problem, result = plan_twice(data, setting.algorithm, options, seed)
        assume(len(result.path) > 0)
        check_path(data, problem, result, MARGIN)

    if settings().derandomize:  # a fixed draw of each setting's own, not one shared by all
        check = fixed_seed(zlib.crc32(name.encode()))(check)
    check()


# ---------------------------------------------------------------------------------------------------
# The checks can fail: a path whose one edge sweeps through a shape, the body or the arm itself, though
# both of its ends are clear, is caught by each of them; the same edge with the link mounted passes.


@dataclass(frozen=True)
class BadEdge:
    """A planar arm turning about z from `q_start` to `q_end` [deg] through something in `extra`'s scene,
    with the least clearance [m] along the edge (None: the free-floating base shifts it)."""

    lengths: tuple[float, ...]
    radius: float
    q_start: tuple[float, ...]
    q_end: tuple[float, ...]
    extra: dict[str, Any]
    least: float | None

    def scenario(self) -> dict[str, Any]:
        joints = [{"a": a, "alpha": 0.0, "d": 0.0} for a in (0.0, *self.lengths[:-1])]
        data: dict[str, Any] = {
            "schema_version": 1,
            "name": "bad-edge",
            "arm": {
                "joints": joints,
                "end_effector": {"a": self.lengths[-1], "alpha": 0.0, "d": 0.0},
                "link_radius": self.radius,
            },
            "start": {"joints": list(self.q_start)},
            "obstacles": [],
            "base": {"type": "fixed", "body": []},
            **self.extra,
        }
        end = Arm.of(data).points(np.radians(self.q_end)[None, :])[0, -1]
        data["goal"] = {"position": end.tolist(), "tolerance": 0.02}
        return data


MID = [0.7 * math.cos(math.pi / 4), 0.7 * math.sin(math.pi / 4), 0.0]  # the swing's link 2 passes here
BOX = {"shape": "box", "center": MID, "size": [0.1, 0.1, 0.1], "rpy": [30.0, 40.0, 50.0]}
FREE_FLOATING = {
    "type": "free_floating",
    "spacecraft": {"mass": 1000.0, "com": [0.0, 0.0, 0.0], "inertia": np.diag([666.7] * 3).tolist()},
    "links": {"model": "slender", "linear_density": 20.0, "radius": 0.05},
    "body": [],
}


def _swing(extra: dict[str, Any], least: float | None) -> BadEdge:
    """Two links (0.5 m, 0.4 m, radius 0.02 m) turning by 90 deg about joint 1, link 2 through MID."""
    return BadEdge((0.5, 0.4), 0.02, (0.0, 0.0), (90.0, 0.0), extra, least)


BAD_EDGES = {
    "sphere": _swing({"obstacles": [{"center": MID, "radius": 0.05}]}, -0.07),
    "box": _swing({"obstacles": [BOX]}, -0.02),
    "capsule": _swing(
        {
            "obstacles": [
                {"shape": "capsule", "from": [*MID[:2], -0.2], "to": [*MID[:2], 0.2], "radius": 0.03}
            ]
        },
        -0.05,
    ),
    "body": _swing({"base": {"type": "fixed", "body": [BOX]}}, -0.02),
    "itself": BadEdge((0.5, 0.3, 0.5), 0.03, (0.0, 150.0, 30.0), (0.0, 150.0, 210.0), {}, -0.06),
    "sphere, free-floating base": _swing(
        {"obstacles": [{"center": MID, "radius": 0.05}], "base": FREE_FLOATING}, None
    ),
}


def one_edge_result(problem: Problem, q_end: FloatArray) -> PlanResult:
    """A planner's result whose path is the one edge from the start to `q_end` [rad]."""
    chain = problem.chain
    Q = np.stack([problem.q_start, q_end])
    B = np.tile(IDENTITY_POSE, (2, 1))
    if problem.mass is not None:
        quats, pos = integrate_edge(chain, problem.mass, Q[0], Q[1], B[0, :4], B[0, 4:], problem.rk4_steps)
        B[1] = np.concatenate([quats[-1], pos[-1]])
    return PlanResult(
        status=Status.EXACT_SOLUTION,
        iterations=1,
        tree_ee=np.stack([chain.end_effector(q) for q in Q]),
        tree_q=Q,
        tree_base=B,
        tree_parent=np.array([-1, 0]),
        path=np.array([0, 1]),
        best_distance=0.0,
        rejected={},
        edge_check_steps=0,
        goal_connection_attempts=0,
        planning_s=0.0,
        algorithm="rrt",
    )


@pytest.mark.parametrize("name", list(BAD_EDGES))
def test_an_edge_through_something_fails_every_check(name: str) -> None:
    """Dense sampling finds the penetration (as deep as the geometry says), coal finds it, the verifier
    fails the path and `check_path` raises."""
    bad = BAD_EDGES[name]
    data = bad.scenario()
    problem = sa.scenario_from_dict(data, name=name).to_problem()  # valid input: the start is clear
    result = one_edge_result(problem, np.radians(bad.q_end))
    world = World.of(data)
    Q, B = result.tree_q, result.tree_base
    edge = dense_edge(world, Q[0], Q[1], base_along(problem, Q[0], Q[1], B[0]))
    assert edge.least[0] > 0.0 and edge.least[-1] > 0.0  # both ends are clear
    if bad.least is None:
        assert edge.least.min() < -0.05
    else:
        assert edge.least.min() == pytest.approx(bad.least, abs=1e-6)
    worst = coal_clearances(world, edge.P_I[edge.worst], edge.P_b[edge.worst])
    assert min(float(np.min(c, initial=np.inf)) for c in worst.values()) < 0.0
    floating = problem.mass is not None
    verification = verify_path(problem, Q, result.found_path(problem).points, B if floating else None)
    assert any("collides" in f for f in verification.failures)
    with pytest.raises(AssertionError, match="collides"):
        check_path(data, problem, result)


def test_the_same_edge_passes_with_the_link_mounted_on_the_body() -> None:
    """The control: the body's box in the way of a link mounted on it is no collision, to every check."""
    bad = BAD_EDGES["body"]
    data = bad.scenario()
    data["base"]["mounted_links"] = [1, 2]
    problem = sa.scenario_from_dict(data).to_problem()
    assert check_path(data, problem, one_edge_result(problem, np.radians(bad.q_end))) > 0.0


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenarios(), st.integers(0, 2**32 - 1))
def test_the_dense_checks_distances_are_coals_and_the_verifiers(data: dict[str, Any], seed: int) -> None:
    """At random configurations, colliding ones among them, this file's clearances equal the verifier's
    and coal's (a box's penetration depth aside: this file's distance to a solid box stops at 0), and
    coal finds every penetration this file does."""
    world = World.of(data)
    problem = sa.scenario_from_dict(data).to_problem()
    Q = np.random.default_rng(seed).uniform(-np.pi, np.pi, (4, world.arm.n))
    P = world.arm.points(Q)
    parts = world.clearances(P, P)
    np.testing.assert_allclose(clearance_parts_np(problem, _links(P))[:, 0], _least(parts), rtol=0, atol=1e-8)
    boxes = {
        name: np.array([s.kind == "box" for s in shapes], dtype=bool)
        for name, shapes in (("obstacles", world.obstacles), ("body", world.body))
    }
    boxes["pairs"] = np.zeros(len(world.arm.pairs), dtype=bool)
    for k in range(Q.shape[0]):
        for name, theirs in coal_clearances(world, P[k], P[k]).items():
            mine = parts[name][k]
            exact = np.isfinite(mine) & ((mine > 1e-6) | ~boxes[name])
            np.testing.assert_allclose(theirs[exact], mine[exact], rtol=0, atol=1e-6)
            assert np.all(theirs[mine < -1e-6] < 0.0), (name, theirs, mine)
