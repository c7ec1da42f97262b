"""A sphere: the row ``[x, y, z, r]`` (4) [m]. Its distance to a link's axis is
`segments.point_segment_distance` of its centre minus both radii (Eq. 10-12 of the paper, `collision`)."""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.shapes.capsule import capsule_mesh
from spacearm_cli.core.shapes.kind import ShapeKind, UrdfPrimitive

COLUMNS = 4

KIND = ShapeKind(
    name="sphere",
    plural="spheres",
    columns=COLUMNS,
    mesh=lambda row: capsule_mesh(row[:3], row[:3], row[3], around=16, rings=6),
    extent=lambda row: np.array([row[:3] - row[3], row[:3] + row[3]]),
    label_at=lambda row: np.array([row[0], row[1], row[2] + 1.15 * row[3]]),
    urdf=lambda row: [UrdfPrimitive("", "sphere", (float(row[3]),), np.eye(3), row[:3])],
)
