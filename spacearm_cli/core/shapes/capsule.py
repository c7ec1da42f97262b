"""A capsule: the row ``[a (3), b (3), r]`` (7) [m], the points within r of the segment a-b. Its distance to
a link's axis is `segments.segment_segment_distance` minus both radii (`collision`)."""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.shapes.kind import ShapeKind, UrdfPrimitive

COLUMNS = 7


def perpendiculars(axis: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Two unit vectors completing the unit `axis` (3,) to a right-handed frame (e1, e2, axis)."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(axis, e1)


def capsule_mesh(
    a: FloatArray, b: FloatArray, r: float, around: int = 12, rings: int = 3
) -> tuple[FloatArray, np.ndarray]:
    """The surface of the capsule of axis a→b and radius r (a sphere when a = b): two hemispheres of
    `rings` latitude rings each, joined by the cylinder."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    length = float(np.linalg.norm(b - a))
    axis = (b - a) / length if length > 1e-12 else np.array([0.0, 0.0, 1.0])
    e1, e2 = perpendiculars(axis)
    lat = np.linspace(-np.pi / 2, 0.0, rings + 1)[1:]  # the bottom hemisphere's rings, equator last
    heights = np.concatenate([r * np.sin(lat), length - r * np.sin(lat[::-1])])
    radii = np.concatenate([r * np.cos(lat), r * np.cos(lat[::-1])])
    phi = np.linspace(0.0, 2 * np.pi, around, endpoint=False)
    ring = np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2  # (around, 3)
    body = a + heights[:, None, None] * axis + radii[:, None, None] * ring[None]  # (R, around, 3)
    verts = np.concatenate([[a - r * axis], body.reshape(-1, 3), [b + r * axis]])
    n_rings = heights.shape[0]
    top = 1 + n_rings * around
    tris = []
    for j in range(around):
        jn = (j + 1) % around
        tris.append((0, 1 + jn, 1 + j))
        tris.append((top, 1 + (n_rings - 1) * around + j, 1 + (n_rings - 1) * around + jn))
        for k in range(n_rings - 1):
            p, q = 1 + k * around, 1 + (k + 1) * around
            tris.append((p + j, p + jn, q + jn))
            tris.append((p + j, q + jn, q + j))
    return verts, np.array(tris, dtype=np.int64)


def capsule_urdf(a: FloatArray, b: FloatArray, r: float) -> list[UrdfPrimitive]:
    """A capsule (axis a-b, radius r [m]) as URDF primitives: a sphere at each end (one when the axis has
    no length) and a cylinder along the axis."""
    out = []
    length = float(np.linalg.norm(b - a))
    for k, end in enumerate((a, b) if length > 0.0 else (a,)):
        out.append(UrdfPrimitive(f"_end{k}", "sphere", (r,), np.eye(3), end))
    if length > 0.0:
        z = (b - a) / length
        x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
        x /= np.linalg.norm(x)
        R = np.column_stack([x, np.cross(z, x), z])
        out.append(UrdfPrimitive("_axis", "cylinder", (r, length), R, (a + b) / 2))
    return out


KIND = ShapeKind(
    name="capsule",
    plural="capsules",
    columns=COLUMNS,
    mesh=lambda row: capsule_mesh(row[:3], row[3:6], row[6], around=16, rings=4),
    extent=lambda row: np.array([row[:3] - row[6], row[:3] + row[6], row[3:6] - row[6], row[3:6] + row[6]]),
    label_at=lambda row: (row[:3] + row[3:6]) / 2 + np.array([0.0, 0.0, 1.3 * row[6]]),
    urdf=lambda row: capsule_urdf(row[:3], row[3:6], float(row[6])),
)
