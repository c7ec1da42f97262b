"""Writing a scenario's arm as a URDF (with yourdfpy) and an SRDF beside it.

The URDF has the base link (the spacecraft's body as its collision geometry, and its mass properties on
a free-floating base), one link per joint with its capsules as collision geometry (a cylinder along
each capsule's axis and a sphere at either end), and the end-effector link `tool0`. Every joint turns
about z of its own frame (`core.joints`), so its `<origin>` is the chain's fixed transform and its axis
``0 0 1``. The SRDF disables the link pairs spacearm never checks: adjacent and allowed pairs, and the
links mounted on the body against the base link.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from spacearm_cli.core.joints import transform
from spacearm_cli.core.shapes import UrdfPrimitive, each_shape
from spacearm_cli.core.shapes.capsule import capsule_urdf
from spacearm_cli.core.types import Problem

BASE_LINK = "base"
TIP_LINK = "tool0"


def urdf_name(text: str) -> str:
    """A link or joint name of a display name ("link 3" -> "link3")."""
    return "".join(ch if ch.isalnum() or ch in "_-" else "" for ch in text) or "unnamed"


def unique_names(names: tuple[str, ...], reserved: set[str]) -> list[str]:
    """URDF names of `names` (`urdf_name`), made distinct from each other and from `reserved` by a
    numeric suffix where two would clash."""
    taken = set(reserved)
    out = []
    for text in names:
        name = base = urdf_name(text)
        k = 2
        while name in taken:
            name = f"{base}_{k}"
            k += 1
        taken.add(name)
        out.append(name)
    return out


def _collisions(parts: list[UrdfPrimitive], name: str) -> list[object]:
    """A shape's URDF primitives as yourdfpy collisions named `name` and each primitive's suffix."""
    from yourdfpy import urdf as y

    out: list[object] = []
    for part in parts:
        if part.geometry == "sphere":
            geometry = y.Geometry(sphere=y.Sphere(part.size[0]))
        elif part.geometry == "cylinder":
            geometry = y.Geometry(cylinder=y.Cylinder(*part.size))
        else:
            geometry = y.Geometry(box=y.Box(np.array(part.size)))
        out.append(y.Collision(f"{name}{part.suffix}", transform(part.rotation, part.origin), geometry))
    return out


def _body_collisions(problem: Problem) -> list[object]:
    """The spacecraft's body shapes as collisions of the base link (base frame)."""
    return [
        c
        for kind, row, label in each_shape(problem.body)
        for c in _collisions(kind.urdf(row), urdf_name(label))
    ]


def urdf_text(problem: Problem, name: str) -> str:
    """The URDF of `problem`'s arm, body and (free-floating) mass properties, as text."""
    from yourdfpy import URDF
    from yourdfpy import urdf as y

    chain = problem.chain
    n = chain.n_joints
    mass = problem.mass
    links = unique_names(chain.link_names, {BASE_LINK, TIP_LINK})
    joints = unique_names(chain.joint_names, {f"{TIP_LINK}_joint"})
    robot_links = []
    base_inertial = None
    if mass is not None:
        base_inertial = y.Inertial(transform(np.eye(3), mass.base_com), mass.base_mass, mass.base_inertia)
    robot_links.append(y.Link(BASE_LINK, base_inertial, collisions=_body_collisions(problem)))
    for i in range(n):
        collisions: list[object] = []
        for c in np.flatnonzero(chain.capsule_links == i):
            a, b = chain.segments[c]
            parts = capsule_urdf(a, b, float(chain.link_radii[c]))
            collisions += _collisions(parts, f"{links[i]}_capsule{c + 1}")
        inertial = None
        if mass is not None:
            inertial = y.Inertial(
                transform(np.eye(3), mass.link_coms[i]), float(mass.link_masses[i]), mass.link_inertias[i]
            )
        robot_links.append(y.Link(links[i], inertial, collisions=collisions))
    robot_links.append(y.Link(TIP_LINK))
    robot_joints = []
    for i in range(n):
        lo, hi = chain.limits[i]
        bounded = bool(np.isfinite(lo) and np.isfinite(hi))
        limit = y.Limit(effort=0.0, velocity=0.0, lower=float(lo), upper=float(hi)) if bounded else None
        robot_joints.append(
            y.Joint(
                joints[i],
                "revolute" if bounded else "continuous",
                BASE_LINK if i == 0 else links[i - 1],
                links[i],
                chain.origins[i].copy(),
                np.array([0.0, 0.0, 1.0]),
                limit=limit,
            )
        )
    robot_joints.append(y.Joint(f"{TIP_LINK}_joint", "fixed", links[-1], TIP_LINK, chain.origins[n].copy()))
    robot = URDF(y.Robot(name=name, links=robot_links, joints=robot_joints), build_scene_graph=False)
    from lxml import etree

    return bytes(
        etree.tostring(robot.write_xml(), xml_declaration=True, pretty_print=True, encoding="utf-8")
    ).decode()


def srdf_text(problem: Problem, name: str) -> str:
    """The SRDF beside it: the arm group, and the link pairs spacearm never checks."""
    chain = problem.chain
    links = unique_names(chain.link_names, {BASE_LINK, TIP_LINK})
    root = ET.Element("robot", name=name)
    group = ET.SubElement(root, "group", name="arm")
    ET.SubElement(group, "chain", base_link=BASE_LINK, tip_link=TIP_LINK)
    checked = {(int(chain.capsule_links[a]), int(chain.capsule_links[b])) for a, b in problem.pairs}
    n = chain.n_joints
    allowed = set(problem.allowed_collisions)
    for i in range(n):
        for j in range(i + 1, n):
            if (i, j) in checked:
                continue
            reason = "Allowed" if (i, j) in allowed else "Adjacent" if problem.self_collision else "Never"
            ET.SubElement(root, "disable_collisions", link1=links[i], link2=links[j], reason=reason)
    for k in problem.mounted_links:
        ET.SubElement(root, "disable_collisions", link1=BASE_LINK, link2=links[k], reason="Mounted")
    ET.indent(root)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def write_urdf(problem: Problem, out: Path, name: str) -> tuple[Path, Path]:
    """Write `out` (the URDF) and the SRDF beside it (same name, `.srdf`); returns both paths."""
    from spacearm_cli.report.files import write_text_atomic

    srdf = out.with_suffix(".srdf")
    write_text_atomic(out, urdf_text(problem, name))
    write_text_atomic(srdf, srdf_text(problem, name))
    return out, srdf
