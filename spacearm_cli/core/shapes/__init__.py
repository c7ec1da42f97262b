"""The primitive shapes of a scene, one module per kind: `sphere`, `capsule`, `box` (`KINDS`, in the
order a scene's shapes are indexed), the segment distances they share (`segments`) and the box's own
(`box_distance`); reading the kinds loads no compiled code.

Shapes are rows of plain numbers [m], one array per kind (`world.Shapes`, `records.ShapeArrays`); each
kind's module gives its row's layout (its distances are compiled in `segments` and `box_distance`) and
what the layers above the kernels read through its `ShapeKind`: its surface mesh (view.html and the
figures), its extent and label place (the figures), and its URDF primitives (export-urdf). A link's
clearance to a shape is the distance between their cores (segment, segment or solid box) minus both
radii; ``<= 0`` is a collision (Eq. 12 of the paper, for every shape).

The compiled kernels take one typed array per kind, so a new kind also adds its field to `world.Shapes`
(named by its plural, of its width) and `records.ShapeArrays`, its file model to the scenario schema's
union, and its loop where kernels run over every kind: `collision` (a link's nearest shape),
`broad_phase` (bounding spheres), `floating.pose` (shapes as a moving base sees them, grown by their
drift) and `floating.spacecraft` (the body's pairs); the independent verifier has its own twin of each
(`verify.clearances`, `verify.body`).
"""

from __future__ import annotations

from collections.abc import Iterator

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.shapes import box, capsule, sphere
from spacearm_cli.core.shapes.kind import ShapeKind, UrdfPrimitive
from spacearm_cli.core.world import Shapes

KINDS: tuple[ShapeKind, ...] = (sphere.KIND, capsule.KIND, box.KIND)


def rows_of(shapes: Shapes, kind: ShapeKind) -> FloatArray:
    """The rows (M, kind.columns) [m] of one kind of `shapes`."""
    return getattr(shapes, kind.plural)


def each_shape(shapes: Shapes) -> Iterator[tuple[ShapeKind, FloatArray, str]]:
    """Every shape of `shapes` as (its kind, its row, its label), in index order."""
    labels = iter(shapes.labels)
    for kind in KINDS:
        for row in rows_of(shapes, kind):
            yield kind, row, next(labels)


__all__ = ["KINDS", "ShapeKind", "UrdfPrimitive", "each_shape", "rows_of"]
