"""The arm's clearances in numpy: each capsule to the obstacles (Eq. 8-12), to the spacecraft's body (the
links not mounted on it) and between the checked capsule pairs, at given capsule axes or along a
fixed-base edge. The distances are the verifier's own gufuncs (`distances`); these are the references
of the compiled evaluations (`compiled_columns`)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.types import Problem
from spacearm_cli.core.verify.distances import (
    point_segment_distance,
    segment_box_distance,
    segment_segment_distance,
)
from spacearm_cli.core.verify.kinematics import segments_np
from spacearm_cli.core.world import Shapes


def clearance_np(S: FloatArray, radii: FloatArray, spheres: FloatArray) -> FloatArray:
    """Clearance of K configurations given their link segments S (K, N, 2, 3) to sphere obstacles (M, 4):
    (K,) [m], the paper's model alone (Eq. 8-12); +inf with no spheres."""
    if spheres.shape[0] == 0:
        return np.full(S.shape[0], np.inf)
    a = S[:, :, None, 0]
    b = S[:, :, None, 1]
    d = (
        point_segment_distance(spheres[None, None, :, :3], a, b)
        - radii[None, :, None]
        - spheres[None, None, :, 3]
    )
    return d.min(axis=(1, 2))


def _shapes_clearance_np(a: FloatArray, b: FloatArray, radii: FloatArray, shapes: Shapes) -> FloatArray:
    """Least clearance of each link segment a-b (K, N, 3) to `shapes`: (K, N) [m], +inf with none."""
    out = np.full(a.shape[:2], np.inf)
    a4, b4, r3 = a[:, :, None, :], b[:, :, None, :], radii[None, :, None]
    if shapes.spheres.shape[0]:
        sp = shapes.spheres[None, None]
        out = np.minimum(out, (point_segment_distance(sp[..., :3], a4, b4) - r3 - sp[..., 3]).min(axis=2))
    if shapes.capsules.shape[0]:
        cp = shapes.capsules[None, None]
        d = segment_segment_distance(a4, b4, cp[..., :3], cp[..., 3:6]) - r3 - cp[..., 6]
        out = np.minimum(out, d.min(axis=2))
    if shapes.boxes.shape[0]:
        bx = shapes.boxes[None, None]
        out = np.minimum(out, (segment_box_distance(a4, b4, bx) - r3 - bx[..., 15]).min(axis=2))
    return out


def world_clearance_np(problem: Problem, P_I: FloatArray, P_b: FloatArray | None = None) -> FloatArray:
    """Clearance of K configurations (K,) [m] to everything the problem knows: the obstacles (link
    segments P_I (K, N, 2, 3) in Σ_I, `segments_np`), the spacecraft's body (segments P_b in the base
    frame; P_I for a fixed base) for the links not mounted on it, and the checked link pairs."""
    return clearance_parts_np(problem, P_I, P_b)[:, 0]


def clearance_parts_np(problem: Problem, P_I: FloatArray, P_b: FloatArray | None = None) -> FloatArray:
    """(K, 2): `world_clearance_np`, and the least clearance between the checked link pairs (+inf if none)."""
    columns = clearance_columns_np(problem, P_I, P_b)
    return np.column_stack([columns.min(axis=1), columns[:, 2]])


def clearance_columns_np(problem: Problem, P_I: FloatArray, P_b: FloatArray | None = None) -> FloatArray:
    """(K, 3) [m]: the least clearance of K configurations to the obstacles (P_I), to the spacecraft's body
    (P_b, the links not mounted on it) and between the checked link pairs (P_b); +inf where none."""
    P_b = P_I if P_b is None else P_b
    radii = problem.chain.link_radii
    out = np.full((P_I.shape[0], 3), np.inf)
    out[:, 0] = _shapes_clearance_np(P_I[:, :, 0], P_I[:, :, 1], radii, problem.obstacles).min(axis=1)
    if len(problem.body):
        body = _shapes_clearance_np(P_b[:, :, 0], P_b[:, :, 1], radii, problem.body)
        body[:, _mounted(problem)] = np.inf
        out[:, 1] = body.min(axis=1)
    if problem.pairs.shape[0]:
        out[:, 2] = pair_clearances_np(problem, P_b).min(axis=1)
    return out


def _mounted(problem: Problem) -> NDArray[np.bool_]:
    """(C,) bool: the capsules of the links mounted on the spacecraft's body (never checked against it)."""
    return np.isin(problem.chain.capsule_links, list(problem.mounted_links))


def pair_clearances_np(problem: Problem, P: FloatArray) -> FloatArray:
    """Clearance (K, P) [m] of each checked capsule pair (`problem.pairs`) in K configurations, their
    capsule axes P (K, C, 2, 3)."""
    radii = problem.chain.link_radii
    i, j = problem.pairs[:, 0], problem.pairs[:, 1]
    return segment_segment_distance(P[:, i, 0], P[:, i, 1], P[:, j, 0], P[:, j, 1]) - radii[i] - radii[j]


def link_clearances_np(problem: Problem, P: FloatArray) -> FloatArray:
    """(K, C + P) [m] for K configurations of a fixed base (capsule axes P (K, C, 2, 3)): each capsule's
    least clearance to the obstacles and the body (+inf for none; the body not for the mounted links'),
    then each checked capsule pair's clearance."""
    radii = problem.chain.link_radii
    links = _shapes_clearance_np(P[:, :, 0], P[:, :, 1], radii, problem.obstacles)
    if len(problem.body):
        body = _shapes_clearance_np(P[:, :, 0], P[:, :, 1], radii, problem.body)
        body[:, _mounted(problem)] = np.inf
        links = np.minimum(links, body)
    if not problem.pairs.shape[0]:
        return links
    return np.concatenate([links, pair_clearances_np(problem, P)], axis=1)


def edge_clearances_np(problem: Problem, q0: FloatArray, q1: FloatArray, s: FloatArray) -> FloatArray:
    """`link_clearances_np` (K, C + P) [m] at parameters s (K,) of the fixed-base edge q0 -> q1."""
    return link_clearances_np(problem, segments_np(problem.chain, q0 + s[:, None] * (q1 - q0)))


def edge_pair_clearances_np(problem: Problem, q0: FloatArray, q1: FloatArray, s: FloatArray) -> FloatArray:
    """`pair_clearances_np` (K, P) [m] at parameters s (K,) of the edge q0 -> q1 (base frame)."""
    return pair_clearances_np(problem, segments_np(problem.chain, q0 + s[:, None] * (q1 - q0)))
