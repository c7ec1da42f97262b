"""Reading an arm from a URDF (and its SRDF): the chain from a base link to a tip link, its capsules and
its mass properties.

The file is read, checked and parsed by `urdf_file` (yourdfpy; meshes by trimesh). Along the chain
from `base_link` to `tip_link`, revolute and continuous joints become the chain's joints
(`core.joints`: a fixed transform, then a turn about the joint's unit axis) and fixed joints fold into
the next transform; a link attached by fixed joints moves with the joint before it. Every `<collision>`
element of a moving link becomes one of its capsules (docs/urdf.md):

- a cylinder is the capsule of its axis and radius (which contains it), a sphere a capsule of zero
  length, a `<capsule>` element itself;
- a box is its bounding capsule, along its longest side;
- a mesh is the bounding capsule of its vertices along their principal axis.

A link without collision geometry has no capsule (it is checked against nothing).

The base link's own geometry (and that of links fixed to it) becomes part of the spacecraft's body.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.joints import next_origin_segments, z_aligned
from spacearm_cli.core.types import Chain
from spacearm_cli.scenario.schema import MAX_JOINTS
from spacearm_cli.scenario.urdf_file import (
    MAX_URDF_BYTES,
    UrdfError,
    load_robot,
    mesh_vertices,
    raw_capsules,
    read_bounded,
)


@dataclass(frozen=True, slots=True, eq=False)
class UrdfArm:
    """What a URDF gives a scenario.

    Attributes:
        chain: the chain (joints z-aligned, `joints.z_aligned`), named after the URDF's joints and
            moving links, with a capsule per collision element.
        link_masses (N,) [kg], link_coms (N, 3) [m] and link_inertias (N, 3, 3) [kg m²] in the chain's
            frame i; None when some moving link has no `<inertial>`.
        base_capsules: (K, 7) the base link's collision geometry as capsules in the base frame [m].
        disabled: link pairs (0-based, i < j) the SRDF disables.
        mounted: links (0-based) to leave unchecked against the body (none: SRDF pairs with the base
            link are not used, see `_srdf_link_pairs`).
        notes: what was approximated, for `validate`.
        turns: (N, 3, 3) each joint frame's turn A_i (`joints.z_aligned`): a vector x given in the URDF's
            link frame is ``A_iᵀ x`` in the chain's frame i.
    """

    chain: Chain
    link_masses: FloatArray | None
    link_coms: FloatArray | None
    link_inertias: FloatArray | None
    base_capsules: FloatArray
    disabled: tuple[tuple[int, int], ...] = ()
    mounted: tuple[int, ...] = ()
    notes: tuple[str, ...] = field(default_factory=tuple)
    turns: FloatArray = field(default_factory=lambda: np.empty((0, 3, 3)))


# A capsule while it is being gathered: end points a, b (3,) [m] in the moving link's frame, radius [m].
_Capsule = tuple[FloatArray, FloatArray, float]


def _chain_joints(robot: Any, base_link: str, tip_link: str, path: Path) -> list[Any]:
    """The joints from `base_link` to `tip_link`, in order."""
    links = set(robot.link_map)
    for key, name in (("base_link", base_link), ("tip_link", tip_link)):
        if name not in links:
            known = ", ".join(sorted(links)[:12])
            raise UrdfError(f"{path} has no link {name!r} (its links: {known})", key)
    parent_joint = {j.child: j for j in robot.robot.joints}
    out: list[Any] = []
    link = tip_link
    while link != base_link:
        joint = parent_joint.get(link)
        if joint is None:
            raise UrdfError(f"{tip_link!r} is not below {base_link!r} in {path}", "tip_link")
        out.append(joint)
        link = joint.parent
    return out[::-1]


def _origin(x: Any) -> FloatArray:
    """A URDF origin (4, 4), the identity when absent."""
    return np.eye(4) if x is None else np.asarray(x, dtype=np.float64)


def bounding_capsule(points: FloatArray, radii: FloatArray | None = None) -> _Capsule:
    """A capsule containing the balls of `radii` [m] (0 if None) around `points` (K, 3) [m]: its axis the
    points' principal axis through their mean, its core spanning their projections, its radius their
    largest distance from the axis plus their radius."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    r = np.zeros(points.shape[0]) if radii is None else np.asarray(radii, dtype=np.float64)
    centre = points.mean(axis=0)
    if points.shape[0] > 1 and np.ptp(points, axis=0).max() > 0.0:
        axis = np.linalg.svd(points - centre, full_matrices=False)[2][0]
    else:
        axis = np.array([0.0, 0.0, 1.0])
    t = (points - centre) @ axis
    radial = np.linalg.norm(points - centre - t[:, None] * axis, axis=1) + r
    rho = float(radial.max())
    # Each centre projects inside the core, so its distance from the core is its distance from the axis,
    # and its ball lies within rho of the core.
    lo, hi = float(t.min()), float(t.max())
    return centre + lo * axis, centre + hi * axis, rho


def _element_capsule(col: Any, urdf: Path, link: str, notes: list[str]) -> _Capsule | None:
    """One `<collision>` element as a capsule in its link's frame, or None if it has no geometry."""
    T = _origin(col.origin)
    g = col.geometry
    R, p = T[:3, :3], T[:3, 3]
    z = R[:, 2]
    if g.cylinder is not None:
        h = 0.5 * float(g.cylinder.length)
        return p - h * z, p + h * z, float(g.cylinder.radius)
    if g.sphere is not None:
        return p.copy(), p.copy(), float(g.sphere.radius)
    if g.box is not None:
        size = np.asarray(g.box.size, dtype=np.float64)
        k = int(np.argmax(size))
        others = [i for i in range(3) if i != k]
        h = 0.5 * size[k]
        rho = float(0.5 * np.hypot(size[others[0]], size[others[1]]))
        notes.append(
            f"{link}: box {size[0]:g} x {size[1]:g} x {size[2]:g} m as its bounding capsule "
            f"(radius {rho:.3f} m)"
        )
        return p - h * R[:, k], p + h * R[:, k], rho
    if g.mesh is not None:
        vertices = mesh_vertices(g.mesh, urdf) @ R.T + p
        a, b, rho = bounding_capsule(vertices)
        notes.append(
            f"{link}: mesh {Path(str(g.mesh.filename)).name} as the bounding capsule of its "
            f"{vertices.shape[0]} vertices along their principal axis (radius {rho:.3f} m, "
            f"length {np.linalg.norm(b - a):.3f} m)"
        )
        return a, b, rho
    return None


def _cluster(robot: Any, root: str, stop: set[str]) -> list[tuple[str, FloatArray]]:
    """Links rigidly attached to `root` (through fixed joints, not past `stop` joints) with their
    transforms into root's frame (4, 4), root first."""
    children: dict[str, list[Any]] = {}
    for j in robot.robot.joints:
        children.setdefault(j.parent, []).append(j)
    out = [(root, np.eye(4))]
    k = 0
    while k < len(out):
        name, T = out[k]
        for j in children.get(name, []):
            if j.type == "fixed" and j.name not in stop:
                out.append((j.child, T @ _origin(j.origin)))
        k += 1
    return out


def _gather(
    robot: Any, cluster: list[tuple[str, FloatArray]], urdf: Path, raw: dict[str, Any], notes: list[str]
) -> list[_Capsule]:
    """Every collision element of the cluster's links, as capsules in the cluster root's frame."""
    out: list[_Capsule] = []
    for name, T in cluster:
        link = robot.link_map[name]
        items = [_element_capsule(c, urdf, name, notes) for c in link.collisions]
        for Tc, radius, length in raw.get(name, []):
            h = 0.5 * length
            items.append((Tc[:3, 3] - h * Tc[:3, 2], Tc[:3, 3] + h * Tc[:3, 2], radius))
        for item in items:
            if item is not None:
                a, b, r = item
                if not (r >= 0.0 and np.isfinite(r) and np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
                    raise UrdfError(
                        f"link {name!r} has collision geometry of radius {r:g} or non-finite size"
                    )
                out.append((T[:3, :3] @ a + T[:3, 3], T[:3, :3] @ b + T[:3, 3], r))
    return out


def _without_contained(capsules: list[_Capsule]) -> list[_Capsule]:
    """The capsules less each sphere (a capsule of no length) that lies inside another one of them: a
    capsule written as a cylinder and its two end spheres (`spacearm export-urdf`) reads back as one."""
    out: list[_Capsule] = []
    for k, (a, b, r) in enumerate(capsules):
        inside = False
        if np.array_equal(a, b):
            for m, (c, d, rho) in enumerate(capsules):
                if m == k or (np.array_equal(c, d) and m > k):
                    continue
                t = float(np.clip(np.dot(a - c, d - c) / max(float(np.dot(d - c, d - c)), 1e-300), 0.0, 1.0))
                if float(np.linalg.norm(a - (c + t * (d - c)))) + r <= rho * (1.0 + 1e-12) + 1e-15:
                    inside = True
                    break
        if not inside:
            out.append((a, b, r))
    return out


def _inertial(
    robot: Any, cluster: list[tuple[str, FloatArray]]
) -> tuple[float, FloatArray, FloatArray] | None:
    """Mass [kg], centre of mass (3,) [m] and inertia about it (3, 3) [kg m²] of the cluster, in its
    root's frame; None when none of its links has an `<inertial>`."""
    parts = []
    for name, T in cluster:
        inertial = robot.link_map[name].inertial
        if inertial is None or inertial.mass is None or float(inertial.mass) <= 0.0:
            continue
        F = T @ _origin(inertial.origin)
        inertia = np.zeros((3, 3)) if inertial.inertia is None else np.asarray(inertial.inertia, dtype=float)
        parts.append((float(inertial.mass), F[:3, 3], F[:3, :3] @ inertia @ F[:3, :3].T))
    if not parts:
        return None
    m = float(sum(p[0] for p in parts))
    c = np.sum([p[0] * p[1] for p in parts], axis=0) / m
    inertia = np.zeros((3, 3))
    for mk, ck, Ik in parts:
        d = ck - c
        inertia += Ik + mk * (float(d @ d) * np.eye(3) - np.outer(d, d))
    return m, c, inertia


def _srdf_pairs(path: Path) -> list[tuple[str, str]]:
    """The `<disable_collisions link1= link2=>` pairs of an SRDF."""
    try:
        root = ET.fromstring(read_bounded(path, "SRDF", MAX_URDF_BYTES, "srdf"))
    except (ET.ParseError, LookupError, ValueError) as exc:
        raise UrdfError(f"{path} does not parse as SRDF: {exc}", "srdf") from None
    return [(e.get("link1", ""), e.get("link2", "")) for e in root.iter("disable_collisions")]


def _srdf_link_pairs(
    robot: Any,
    srdf: Path,
    clusters: list[list[tuple[str, FloatArray]]],
    members: dict[str, int],
    geometric: set[str],
    notes: list[str],
) -> set[tuple[int, int]]:
    """The chain's link pairs (i < j) the SRDF disables. A chain link is a URDF link with those fixed to
    it, so a pair is disabled only when the SRDF disables every pair of their URDF links that have
    geometry. Pairs with the base link are not used: the body is the scenario's as well as the base
    link's, and a link attached to it belongs in `base.mounted_links`."""
    pairs = {frozenset(p) for p in _srdf_pairs(srdf)}
    shaped = [[name for name, _ in cl if name in geometric] for cl in clusters]
    named = {name for p in pairs for name in p}
    off_chain = sorted(name for name in named if name not in members)
    if off_chain:
        notes.append(f"{srdf.name}: pairs with links off the chain are ignored ({', '.join(off_chain[:5])})")
    if any(members.get(name) == -1 for name in named):
        notes.append(
            f"{srdf.name}: pairs with the base link are not used (list links attached to the body in "
            "base.mounted_links)"
        )
    out: set[tuple[int, int]] = set()
    for i in range(len(clusters)):
        for j in range(i + 1, len(clusters)):
            cross = [frozenset((a, b)) for a in shaped[i] for b in shaped[j]]
            if cross and all(p in pairs for p in cross):
                out.add((i, j))
    return out


def load_urdf_arm(
    path: Path,
    base_link: str,
    tip_link: str,
    link_radius: float | list[float] | None = None,
    srdf: Path | None = None,
) -> UrdfArm:
    """The arm of the URDF at `path` from `base_link` to `tip_link` (see the module docstring); with
    `link_radius` [m] the links are capsules of that radius between consecutive joint origins instead
    of the URDF's geometry. Raises `UrdfError` on bad input."""
    robot = load_robot(path)
    joints = _chain_joints(robot, base_link, tip_link, path)
    origins: list[FloatArray] = []
    axes: list[FloatArray] = []
    limits: list[tuple[float, float]] = []
    joint_names: list[str] = []
    moving: list[str] = []  # the child link of each revolute joint
    T = np.eye(4)
    for j in joints:
        T = T @ _origin(j.origin)
        if j.type == "fixed":
            continue
        if j.type not in ("revolute", "continuous"):
            raise UrdfError(
                f"joint {j.name!r} on the chain {base_link} -> {tip_link} is {j.type}: only revolute, "
                "continuous and fixed joints are supported"
            )
        axis = np.array([1.0, 0.0, 0.0]) if j.axis is None else np.asarray(j.axis, dtype=np.float64)
        norm = float(np.linalg.norm(axis))
        if not norm > 0.0:
            raise UrdfError(f"joint {j.name!r} has a zero axis")
        if j.mimic is not None:
            raise UrdfError(f"joint {j.name!r} mimics {j.mimic.joint!r}: mimic joints are not supported")
        if j.type == "continuous":
            limits.append((-np.inf, np.inf))
        elif j.limit is None:
            raise UrdfError(
                f"revolute joint {j.name!r} has no <limit lower upper> (a continuous one needs none)"
            )
        else:  # the URDF's defaults: a missing bound is 0
            lo = 0.0 if j.limit.lower is None else float(j.limit.lower)
            hi = 0.0 if j.limit.upper is None else float(j.limit.upper)
            if not lo < hi:
                raise UrdfError(f"joint {j.name!r} has limits lower {lo:g} >= upper {hi:g} rad")
            limits.append((lo, hi))
        origins.append(T)
        axes.append(axis / norm)
        joint_names.append(j.name)
        moving.append(j.child)
        T = np.eye(4)
    if not origins:
        raise UrdfError(f"the chain {base_link} -> {tip_link} has no revolute or continuous joint")
    if len(origins) > MAX_JOINTS:
        raise UrdfError(
            f"the chain {base_link} -> {tip_link} has {len(origins)} joints, more than {MAX_JOINTS}"
        )
    origins.append(T)
    aligned, turns = z_aligned(np.array(origins), np.array(axes))
    n = len(moving)
    chain_joints = {j.name for j in joints if j.type != "fixed"}
    notes: list[str] = []
    raw = raw_capsules(path)
    segments: list[FloatArray] = []
    radii: list[float] = []
    capsule_links: list[int] = []
    masses, coms, inertias = np.zeros(n), np.zeros((n, 3)), np.zeros((n, 3, 3))
    has_mass = True
    clusters = [_cluster(robot, name, chain_joints) for name in moving]
    members = {name: k for k, cl in enumerate(clusters) for name, _ in cl}
    for k, (name, cl) in enumerate(zip(moving, clusters, strict=True)):
        A = turns[k]
        if link_radius is None:
            caps = _without_contained(_gather(robot, cl, path, raw, notes))
            if not caps:
                notes.append(f"{name}: no collision geometry, so it is checked against nothing")
            for a, b, r in caps:
                segments.append(np.array([A.T @ a, A.T @ b]))
                radii.append(r)
                capsule_links.append(k)
        inertial = _inertial(robot, cl)
        if inertial is None:
            has_mass = False
        else:
            masses[k], coms[k], inertias[k] = inertial[0], A.T @ inertial[1], A.T @ inertial[2] @ A
    if link_radius is not None:
        if isinstance(link_radius, list) and len(link_radius) != n:
            raise UrdfError(f"expected {n} radii (one per link), got {len(link_radius)}", "link_radius")
        segments = list(next_origin_segments(aligned))
        radii = list(np.broadcast_to(np.asarray(link_radius, dtype=np.float64), (n,)))
        capsule_links = list(range(n))
        notes.append(
            "the URDF's collision geometry is replaced by arm.link_radius capsules between joint origins"
        )
    if not capsule_links:
        raise UrdfError(
            f"no link from {base_link} to {tip_link} has collision geometry: give arm.link_radius for "
            "capsules between the joint origins",
            "link_radius",
        )
    base_cluster = _cluster(robot, base_link, chain_joints)
    members.update({name: -1 for name, _ in base_cluster})
    base_caps = (
        _without_contained(_gather(robot, base_cluster, path, raw, notes)) if link_radius is None else []
    )
    base_capsules = np.array([[*a, *b, r] for a, b, r in base_caps]).reshape(-1, 7)
    if base_caps:
        notes.append(f"{base_link}: {len(base_caps)} collision element(s) join the spacecraft's body")
    disabled: set[tuple[int, int]] = set()
    if srdf is not None:
        geometric = {name for name, link in robot.link_map.items() if link.collisions} | set(raw)
        disabled = _srdf_link_pairs(robot, srdf, clusters, members, geometric, notes)
    chain = Chain(
        aligned,
        np.array(radii, dtype=np.float64),
        np.array(limits),
        np.array(segments, dtype=np.float64).reshape(-1, 2, 3),
        np.array(capsule_links, dtype=np.int64),
        joint_names=tuple(joint_names),
        link_names=tuple(moving),
    )
    return UrdfArm(
        chain,
        masses if has_mass else None,
        coms if has_mass else None,
        inertias if has_mass else None,
        base_capsules,
        tuple(sorted(disabled)),
        (),
        tuple(notes),
        turns,
    )
