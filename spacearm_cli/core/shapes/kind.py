"""What every kind of shape declares for the layers above the kernels (`ShapeKind`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from spacearm_cli.core.arrays import FloatArray


class UrdfPrimitive(NamedTuple):
    """One URDF collision primitive of a shape: `geometry` "sphere" (size (r,)), "cylinder" (r, length
    along its z) or "box" (full edge lengths) [m], placed by `rotation` (3, 3) and `origin` (3,) [m] in the
    shape's frame; `suffix` follows the shape's name ("" for a shape of one primitive)."""

    suffix: str
    geometry: str
    size: tuple[float, ...]
    rotation: FloatArray
    origin: FloatArray


@dataclass(frozen=True, slots=True)
class ShapeKind:
    """A kind of shape: its name, its rows' field and width, and what the figures, the view and
    export-urdf draw of a row.

    Attributes:
        name: "sphere", as messages and default labels name it ("sphere 2").
        plural: "spheres", also its field in `world.Shapes` and `records.ShapeArrays`.
        columns: the width of a row [m] (the layout is in the kind's module).
        mesh: a row's surface as (vertices (V, 3) [m], triangles (T, 3) int64).
        extent: points (K, 3) [m] whose bounding box holds the row's shape.
        label_at: where a figure writes the shape's name (3,) [m].
        urdf: the row as URDF collision primitives.
    """

    name: str
    plural: str
    columns: int
    mesh: Callable[[FloatArray], tuple[FloatArray, np.ndarray]]
    extent: Callable[[FloatArray], FloatArray]
    label_at: Callable[[FloatArray], FloatArray]
    urdf: Callable[[FloatArray], list[UrdfPrimitive]]
