"""A URDF's file and its meshes: read within size limits, checked to be a tree with sane numbers before
any parsing library sees it, then parsed (yourdfpy; meshes by trimesh). Each fault is one `UrdfError`
naming the file and what is wrong (docs/urdf.md lists the rules and limits)."""

from __future__ import annotations

import io
import logging
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.world import rpy_matrix


class UrdfError(Exception):
    """A URDF or SRDF a chain cannot be read from; `field` is the scenario key it concerns."""

    def __init__(self, message: str, field: str = "urdf") -> None:
        super().__init__(message)
        self.field = field


# What a URDF, an SRDF and a mesh file may weigh [bytes]: far above any robot's (the Panda's URDF is 20 kB,
# its largest collision mesh 1.6 MB), and low enough that reading one stays well under a gigabyte.
MAX_URDF_BYTES = 16 * 1024 * 1024
MAX_MESH_BYTES = 64 * 1024 * 1024
MAX_MESH_VERTICES = 2_000_000
# The largest coordinate, length or scale a URDF may give [m, or a factor]: the scenario's own bound on
# reaches, so that no product of them overflows.
MAX_URDF_NUMBER = 1e4
# Masses [kg], inertias [kg m²], efforts and velocities: finite, and far from overflowing (a space
# station's inertia is about 1e8 kg m²).
MAX_PHYSICAL_NUMBER = 1e15


def read_bounded(path: Path, what: str, limit: int, field: str = "urdf") -> bytes:
    """The bytes of the regular file `path` (a URDF, an SRDF or a mesh: `what`) of at most `limit` bytes;
    a missing file, a FIFO, a device, a link loop or a larger file is a `UrdfError` naming it."""
    import stat

    try:
        info = path.stat()
    except FileNotFoundError:
        raise UrdfError(f"no such {what} file: {path}", field) from None
    except OSError as exc:
        raise UrdfError(f"cannot read {what} {path}: {exc.strerror or exc}", field) from None
    if not stat.S_ISREG(info.st_mode):
        kind = "a folder" if stat.S_ISDIR(info.st_mode) else "not a regular file (a FIFO, device or socket)"
        raise UrdfError(f"cannot read {what} {path}: {kind}", field)
    if info.st_size > limit:
        raise UrdfError(f"{what} {path} has {info.st_size} bytes, more than the {limit} it may have", field)
    try:
        with path.open("rb") as fh:
            raw = fh.read(limit + 1)
    except OSError as exc:
        raise UrdfError(f"cannot read {what} {path}: {exc.strerror or exc}", field) from None
    if len(raw) > limit:
        raise UrdfError(f"{what} {path} has more than the {limit} bytes it may have", field)
    return raw


def _numbers(
    element: ET.Element,
    key: str,
    count: tuple[int, ...],
    where: str,
    positive: bool = False,
    bound: float = MAX_URDF_NUMBER,
) -> None:
    """Check the attribute `key` of `element`, when present: `count` numbers (one of them), each finite
    and of magnitude at most `bound` (and > 0 with `positive`)."""
    text = element.get(key)
    if text is None:
        return
    try:
        values = [float(v) for v in text.split()]
    except ValueError:
        raise UrdfError(f"{where}: {key}={text!r} is not a list of numbers") from None
    if len(values) not in count:
        want = " or ".join(map(str, count))
        raise UrdfError(f"{where}: {key}={text!r} has {len(values)} numbers, expected {want}")
    for v in values:
        if not (np.isfinite(v) and abs(v) <= bound):
            raise UrdfError(f"{where}: {key}={text!r}: each number must be finite, at most {bound:g}")
        if positive and not v > 0:
            raise UrdfError(f"{where}: {key}={text!r}: each number must be positive")


def _link_of(joint: ET.Element, role: str) -> str:
    """The link a joint's `<parent>` or `<child>` (`role`) names ("" when it has none)."""
    element = joint.find(role)
    return "" if element is None else element.get("link", "")


def check_structure(root: ET.Element, path: Path) -> None:
    """The URDF rules yourdfpy does not enforce, each a one-line `UrdfError`: unique link and joint names,
    joints between existing links, links forming a tree (no link with two parents, none its own parent,
    no cycle), and every number of an origin, an axis, a shape or a limit well formed and finite."""
    links = [link.get("name", "") for link in root.iter("link")]
    joints = root.findall("joint")
    for kind, names in (("link", links), ("joint", [j.get("name", "") for j in joints])):
        seen: set[str] = set()
        for name in names:
            if name in seen:
                raise UrdfError(f"{path}: two {kind}s are named {name!r} ({kind} names must be unique)")
            seen.add(name)
    known = set(links)
    parent_of: dict[str, str] = {}
    for j in joints:
        name = j.get("name", "")
        parent = j.find("parent").get("link", "") if j.find("parent") is not None else ""  # type: ignore[union-attr]
        child = j.find("child").get("link", "") if j.find("child") is not None else ""  # type: ignore[union-attr]
        for role, link in (("parent", parent), ("child", child)):
            if link not in known:
                raise UrdfError(f"{path}: joint {name!r} names {role} link {link!r}, which is not a link")
        if parent == child:
            raise UrdfError(f"{path}: joint {name!r} makes link {child!r} its own parent")
        if child in parent_of:
            two = f"{parent_of[child]!r} and {parent!r}"
            raise UrdfError(f"{path}: link {child!r} has two parents, {two} (a URDF is a tree)")
        parent_of[child] = parent
    for start in parent_of:  # follow each link up to its root: a repeat is a cycle
        seen = {start}
        link = start
        while link in parent_of:
            link = parent_of[link]
            if link in seen:
                raise UrdfError(f"{path}: the links {sorted(seen)} form a cycle (a URDF is a tree)")
            seen.add(link)
    for element in root.iter():
        where = f"{path}: <{element.tag}>" + (f" of {element.get('name')!r}" if element.get("name") else "")
        if element.tag == "origin":
            _numbers(element, "xyz", (3,), where)
            _numbers(element, "rpy", (3,), where)
        elif element.tag == "axis":
            _numbers(element, "xyz", (3,), where)
        elif element.tag == "box":
            _numbers(element, "size", (3,), where, positive=True)
        elif element.tag in ("cylinder", "sphere", "capsule"):
            _numbers(element, "radius", (1,), where, positive=True)
            _numbers(element, "length", (1,), where, positive=True)
        elif element.tag == "mesh":
            _numbers(element, "scale", (1, 3), where, positive=True)
        elif element.tag == "limit":
            for key in ("lower", "upper", "effort", "velocity"):
                _numbers(element, key, (1,), where, bound=MAX_PHYSICAL_NUMBER)
        elif element.tag == "mass":
            _numbers(element, "value", (1,), where, bound=MAX_PHYSICAL_NUMBER)
        elif element.tag == "inertia":
            for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                _numbers(element, key, (1,), where, bound=MAX_PHYSICAL_NUMBER)


def load_robot(path: Path) -> Any:
    """The parsed URDF (yourdfpy), without meshes (they are read here when needed), after the checks of
    `check_structure`."""
    import yourdfpy

    source: Any = str(path)
    text = read_bounded(path, "URDF", MAX_URDF_BYTES)
    try:
        root = ET.fromstring(text)  # strict: yourdfpy would recover from broken XML
    except (ET.ParseError, LookupError, ValueError) as exc:  # LookupError: an unknown encoding=
        raise UrdfError(f"{path} does not parse as URDF: {exc}") from None
    check_structure(root, path)
    quiet = logging.getLogger("yourdfpy")
    level = quiet.level
    quiet.setLevel(logging.CRITICAL)  # its log lines would break the one-line error of bad input
    try:
        if b"<capsule" in text:  # not in the URDF standard: read by `_raw_capsules`, hidden from yourdfpy
            for link in root.iter("link"):
                for col in list(link.findall("collision")):
                    if col.find("geometry/capsule") is not None:
                        link.remove(col)
            source = io.BytesIO(ET.tostring(root))
        return yourdfpy.URDF.load(
            source,
            build_scene_graph=False,
            load_meshes=False,
            build_collision_scene_graph=False,
            load_collision_meshes=False,
        )
    except Exception as exc:  # yourdfpy and lxml raise many kinds; any of them means bad input
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise UrdfError(f"{path} does not parse as URDF: {first}") from None
    finally:
        quiet.setLevel(level)


def raw_capsules(path: Path) -> dict[str, list[tuple[FloatArray, float, float]]]:
    """`<capsule radius length>` collision elements (not in the URDF standard, so not parsed by
    yourdfpy) by link: (origin (4, 4), radius [m], length [m]) each."""
    out: dict[str, list[tuple[FloatArray, float, float]]] = {}
    try:
        root = ET.fromstring(read_bounded(path, "URDF", MAX_URDF_BYTES))
    except (ET.ParseError, LookupError, ValueError):
        return out
    for link in root.iter("link"):
        for col in link.iter("collision"):
            cap = col.find("geometry/capsule")
            if cap is None:
                continue
            T = np.eye(4)
            o = col.find("origin")
            try:
                if o is not None:
                    T[:3, :3] = rpy_matrix([float(v) for v in o.get("rpy", "0 0 0").split()])
                    T[:3, 3] = [float(v) for v in o.get("xyz", "0 0 0").split()]
                radius, length = float(cap.get("radius", "")), float(cap.get("length", ""))
            except ValueError as exc:  # also a wrong count of numbers
                raise UrdfError(f"{path}: a <capsule> of link {link.get('name')!r}: {exc}") from None
            out.setdefault(link.get("name", ""), []).append((T, radius, length))
    return out


def mesh_vertices(mesh: Any, urdf: Path) -> FloatArray:
    """The vertices (K, 3) [m] of a `<mesh>` in its collision frame (scale applied)."""
    import trimesh

    name = str(mesh.filename).removeprefix("file://")
    candidates = [Path(name)] if Path(name).is_absolute() else [urdf.parent / name]
    if name.startswith("package://"):
        rest = Path(name.removeprefix("package://"))
        candidates = [urdf.parent / Path(*rest.parts[1:]), urdf.parent.parent / rest, urdf.parent / rest]
    found = next((c for c in candidates if c.exists()), None)
    if found is None:
        raise UrdfError(f"mesh file {mesh.filename!r} not found (looked at {candidates[0]})")
    raw = read_bounded(found, "mesh", MAX_MESH_BYTES)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # numpy's overflow and invalid-value warnings: checked below
            loaded = trimesh.load(
                io.BytesIO(raw),
                file_type=found.suffix.lstrip(".").lower(),
                force="mesh",
                resolver=trimesh.resolvers.FilePathResolver(str(found)),
                process=False,  # its processing drops non-finite vertices: they are refused below instead
            )
    except Exception as exc:  # trimesh raises many kinds on unreadable files
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise UrdfError(f"cannot read mesh {found}: {reason}") from None
    vertices = np.asarray(getattr(loaded, "vertices", np.empty((0, 3))), dtype=np.float64)
    if vertices.size == 0:
        raise UrdfError(f"mesh {found} has no vertices")
    if vertices.shape[0] > MAX_MESH_VERTICES:
        raise UrdfError(f"mesh {found} has {vertices.shape[0]} vertices, more than {MAX_MESH_VERTICES}")
    if not (np.isfinite(vertices).all() and np.abs(vertices).max() <= MAX_URDF_NUMBER):
        raise UrdfError(f"mesh {found} has vertices that are not finite or beyond {MAX_URDF_NUMBER:g} m")
    if hasattr(loaded, "process"):
        loaded.process()  # what trimesh.load does by default: merged duplicate vertices
        vertices = np.asarray(getattr(loaded, "vertices", vertices), dtype=np.float64)
    scale = (
        np.ones(3) if mesh.scale is None else np.broadcast_to(np.asarray(mesh.scale, dtype=np.float64), (3,))
    )
    return vertices * scale
