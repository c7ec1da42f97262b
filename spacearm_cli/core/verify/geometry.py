"""The verifier's numpy references in one place: forward kinematics (`kinematics`), the arm's clearances
(`clearances`), the body's (`body`), the bisection certificate (`bisection`) and the certificates of
fixed-base (`fixed_edges`) and free-floating (`floating_edges`) edges, with `NUMPY`, the set of them
`verify_path` can run instead of their compiled twins (`compiled.COMPILED`). The names here are those
modules' own, imported by the rest of the package and the tests from this one module.

The bisection's tightness `BOUND_FRACTION` is read from `bisection` at each call (patch it there)."""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.types import Problem
from spacearm_cli.core.verify.bisection import (
    BOUND_GAP,
    EDGE_GRID,
    MAX_EVALUATIONS,
    MAX_ROUNDS,
    certify_columns_np,
    certify_np,
)
from spacearm_cli.core.verify.body import (
    IDENTITY_POSE,
    body_extremes_np,
    body_obstacle_clearances_np,
    body_obstacle_matrix_np,
    box_corners_np,
    placed_body_np,
)
from spacearm_cli.core.verify.clearances import (
    clearance_columns_np,
    clearance_np,
    clearance_parts_np,
    edge_clearances_np,
    edge_pair_clearances_np,
    link_clearances_np,
    pair_clearances_np,
    world_clearance_np,
)
from spacearm_cli.core.verify.fixed_edges import (
    certify_edge_np,
    certify_edge_parts_np,
    certify_fixed_edges_np,
    certify_pairs_np,
    link_speed_bounds_np,
    link_speed_constants_np,
    pair_speed_bounds_np,
)
from spacearm_cli.core.verify.floating_edges import (
    FloatingEdges,
    certify_attitude_np,
    certify_body_np,
    certify_floating_edge_np,
    certify_floating_edges_np,
    floating_columns_np,
    floating_poses_np,
    rotation_angles_np,
    speed_constants_np,
)
from spacearm_cli.core.verify.kinematics import (
    frames_np,
    link_reaches_np,
    place_np,
    points_np,
    segments_np,
    segments_of_frames_np,
)

__all__ = [
    "BOUND_GAP",
    "EDGE_GRID",
    "IDENTITY_POSE",
    "MAX_EVALUATIONS",
    "MAX_ROUNDS",
    "NUMPY",
    "Evaluations",
    "FloatingEdges",
    "body_extremes_np",
    "body_obstacle_clearances_np",
    "body_obstacle_matrix_np",
    "box_corners_np",
    "certify_attitude_np",
    "certify_body_np",
    "certify_columns_np",
    "certify_edge_np",
    "certify_edge_parts_np",
    "certify_fixed_edges_np",
    "certify_floating_edge_np",
    "certify_floating_edges_np",
    "certify_np",
    "certify_pairs_np",
    "clearance_columns_np",
    "clearance_np",
    "clearance_parts_np",
    "edge_clearances_np",
    "edge_pair_clearances_np",
    "floating_columns_np",
    "floating_poses_np",
    "frames_np",
    "link_clearances_np",
    "link_reaches_np",
    "link_speed_bounds_np",
    "link_speed_constants_np",
    "pair_clearances_np",
    "pair_speed_bounds_np",
    "place_np",
    "placed_body_np",
    "points_np",
    "rotation_angles_np",
    "segments_np",
    "segments_of_frames_np",
    "speed_constants_np",
    "world_clearance_np",
]


class Evaluations(NamedTuple):
    """The certificates `verify_path` calls: `NUMPY` (the references here) or `compiled.COMPILED` (their
    compiled twins, what it runs)."""

    edge_parts: Callable[[Problem, FloatArray, FloatArray, float | FloatArray], tuple[bool, FloatArray]]
    pairs: Callable[[Problem, FloatArray, FloatArray], tuple[bool, float, tuple[int, int]]]
    fixed_edges: Callable[[Problem, FloatArray], tuple[NDArray[np.bool_], FloatArray]]
    floating_edges: Callable[[Problem, FloatArray, int, int, float], FloatingEdges]


NUMPY = Evaluations(
    certify_edge_parts_np, certify_pairs_np, certify_fixed_edges_np, certify_floating_edges_np
)
