"""A box: the row ``[c (3), R (9, row-major), h (3), r]`` (16) [m], the points within r of the solid box
centred at c with half edge lengths h and axes the columns of R (R maps box coordinates into the frame of
c). A plain box has r = 0; a free-floating base grows r to cover an obstacle's drift along an edge. Its
corners and what the layers above the kernels draw of it; its exact distances to a segment (a link's
axis) and to another box are compiled in `box_distance` (apart, so that reading a scene's kinds loads no
compiler)."""

from __future__ import annotations

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.shapes.kind import ShapeKind, UrdfPrimitive

COLUMNS = 16

# The 12 triangles of a box over `box_corners`' numbering (bit k of a corner index: its sign on axis k).
TRIANGLES = np.array(
    [
        [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3], [0, 4, 5], [0, 5, 1],
        [2, 3, 7], [2, 7, 6], [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5],
    ],
    dtype=np.int64,
)  # fmt: skip


def box_corners(row: FloatArray) -> FloatArray:
    """The 8 corners (8, 3) [m] of a box row (16,); bit k of the corner's index is its sign on axis k."""
    R = row[3:12].reshape(3, 3)
    signs = np.array([[1.0 if (c >> k) & 1 else -1.0 for k in range(3)] for c in range(8)])
    return row[:3] + (signs * row[12:15]) @ R.T


def _urdf(row: FloatArray) -> list[UrdfPrimitive]:
    """The box as one URDF box of its full edge lengths."""
    return [
        UrdfPrimitive("", "box", tuple(float(v) for v in 2.0 * row[12:15]), row[3:12].reshape(3, 3), row[:3])
    ]


KIND = ShapeKind(
    name="box",
    plural="boxes",
    columns=COLUMNS,
    mesh=lambda row: (box_corners(row), TRIANGLES),
    extent=box_corners,
    label_at=lambda row: np.array([row[0], row[1], box_corners(row)[:, 2].max() + 0.05]),
    urdf=_urdf,
)
