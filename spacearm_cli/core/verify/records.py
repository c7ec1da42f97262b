"""The typed records the verifier's compiled kernels take, and their builders: the verifier's own (the
planners' `core.records` is not shared).

A kernel's inputs are grouped into a few named tuples of plain arrays and numbers, which numba compiles
as structs. One type per use: every builder copies its arrays into new writable C-contiguous float64
(or int64, bool) ones, whatever flags the caller's have, so that a record compiled once (by the warm-up)
serves every problem. Kernels build `Columns` and `BaseGrid` records themselves too, from new arrays of
their own (the same types), and `EdgeColumns` from the records they are passed.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.floating.mass import MassProperties
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.verify.momentum import SpeedConstants
from spacearm_cli.core.world import Shapes


class CapsuleArm(NamedTuple):
    """The arm's collision model as forward kinematics places it.

    Attributes:
        origins: (N+1, 4, 4) the chain's fixed transforms (`core.joints`), the end-effector's last.
        links: (C,) int64 the link (0-based) of each capsule.
        segments: (C, 2, 3) each capsule's axis, its two end points in its link's frame [m].
        radii: (C,) each capsule's radius [m].
    """

    origins: FloatArray
    links: NDArray[np.int64]
    segments: FloatArray
    radii: FloatArray


class ShapeRows(NamedTuple):
    """A set of primitives as rows of plain numbers [m] (the row layouts of `core.world.Shapes`).

    Attributes:
        spheres: (M, 4) ``[x, y, z, r]``.
        capsules: (K, 7) ``[a (3), b (3), r]``.
        boxes: (B, 16) ``[c (3), R (9, row-major), half sizes (3), r]``.
    """

    spheres: FloatArray
    capsules: FloatArray
    boxes: FloatArray


class Scene(NamedTuple):
    """Everything the arm is checked against.

    Attributes:
        obstacles: the obstacles, in the inertial frame Σ_I.
        body: the spacecraft's own shapes, in the base frame.
        checked: (C,) bool, capsule c is checked against the body (the mounted links' are not).
        pairs: (P, 2) int64 the checked capsule pairs.
        max_attitude: the largest rotation [rad] of a free-floating base from its start attitude (inf: none).
    """

    obstacles: ShapeRows
    body: ShapeRows
    checked: NDArray[np.bool_]
    pairs: NDArray[np.int64]
    max_attitude: float


class LinkSpeeds(NamedTuple):
    """The chain's constants in the fixed-base speed bounds (`fixed_edges.link_speed_constants_np`) [m].

    Attributes:
        cum: (N,) the chain length from o_1 to each joint origin o_k.
        far: (C,) to the far end of each capsule's axis.
        start: (C,) to o_{i+1} less how far the capsule reaches from it.
    """

    cum: FloatArray
    far: FloatArray
    start: FloatArray


class MassModel(NamedTuple):
    """A free-floating spacecraft's mass model as the compiled Eq. 7 takes it.

    Attributes:
        link_masses: (N,) [kg]; link_coms: (N, 3) [m] in frame i; link_inertias: (N, 3, 3) [kg m²] about
            each link's centre of mass, frame-i axes.
        base_mass: [kg]; base_com: (3,) [m] in the base frame.
        base_inertia: (3, 3) ``I_b + m_b S(c_b)ᵀ S(c_b)`` [kg m²], the base's inertia about its origin.
    """

    link_masses: FloatArray
    link_coms: FloatArray
    link_inertias: FloatArray
    base_mass: float
    base_com: FloatArray
    base_inertia: FloatArray


class FloatingBase(NamedTuple):
    """A free-floating base as the path's certificate takes it.

    Attributes:
        mass: its mass model.
        speeds: the constants of the proven speed bounds (`floating_edges.speed_constants_np`).
        steps: RK4 steps an edge of the planner's integration (the stored poses').
        refined: RK4 steps an edge of the verifier's finer integration, the one certified.
    """

    mass: MassModel
    speeds: SpeedConstants
    steps: int
    refined: int


class BaseGrid(NamedTuple):
    """A free-floating base integrated along one edge, at its RK4 nodes s = k/S.

    Attributes:
        quats: (S+1, 4) the attitude ``(w, x, y, z)``.
        pos: (S+1, 3) the base origin r_b in Σ_I [m].
        twist: (S+1, 6) the base twist per unit s ``[v; ω]`` in base axes.
    """

    quats: FloatArray
    pos: FloatArray
    twist: FloatArray


class Model(NamedTuple):
    """A problem's records as every certificate kernel takes them, passed as one (built once per problem).

    Attributes:
        arm: the arm's collision model.
        scene: everything the arm is checked against.
        consts: the chain's constants in the fixed-base speed bounds.
    """

    arm: CapsuleArm
    scene: Scene
    consts: LinkSpeeds


class EdgeColumns(NamedTuple):
    """The arguments of `compiled_columns._evaluate` but the parameters, one record for the bisection.

    Attributes:
        kind: what is evaluated (`compiled_columns.FIXED`, `PAIRS`, `FLOATING` or `ATTITUDE`), as int64.
        q0, q1: (N,) the edge's end configurations [rad].
        model: the problem's records.
        mass, grid: a free-floating base's mass model and RK4 nodes (None for FIXED and PAIRS).
    """

    kind: np.int64
    q0: FloatArray
    q1: FloatArray
    model: Model
    mass: MassModel | None
    grid: BaseGrid | None


class Refinement(NamedTuple):
    """How a certificate refines (`bisection.certify_columns_np`'s settings).

    Attributes:
        s0: (G+1,) the first grid of edge parameters.
        max_rounds: halvings before it stops.
        max_evaluations: evaluated configurations before it stops.
        fraction: a bound counts as tight within this fraction of the least clearance (or its gap).
    """

    s0: FloatArray
    max_rounds: int
    max_evaluations: int
    fraction: float


class Columns(NamedTuple):
    """The clearance columns one certificate bounds.

    Attributes:
        speeds: (J,) each column's proven speed per unit s [m].
        gaps: (J,) how tight each column's bound must be [m] (inf: only bounded).
        decide: the first `decide` columns must stay positive; the others are only bounded.
        cap: the deciding columns need no bound tighter than this [m] (inf: none).
    """

    speeds: FloatArray
    gaps: FloatArray
    decide: int
    cap: float


def floats(x: FloatArray) -> FloatArray:
    """A writable C-contiguous float64 copy: one array type for the kernels, whatever the caller's is."""
    return np.array(x, dtype=np.float64, order="C")


def ints(x: NDArray[np.int64]) -> NDArray[np.int64]:
    """A writable C-contiguous int64 copy (as `floats`)."""
    return np.array(x, dtype=np.int64, order="C")


def shape_record(shapes: Shapes) -> ShapeRows:
    """The rows of `shapes` [m], copied."""
    return ShapeRows(floats(shapes.spheres), floats(shapes.capsules), floats(shapes.boxes))


def arm_record(chain: Chain) -> CapsuleArm:
    """The collision model of `chain`, copied."""
    return CapsuleArm(
        floats(chain.origins), ints(chain.capsule_links), floats(chain.segments), floats(chain.link_radii)
    )


def scene_record(problem: Problem) -> Scene:
    """The obstacles, the body, the capsules checked against it, the checked pairs and the attitude limit
    of `problem`."""
    chain, body = problem.chain, problem.body
    checked = np.zeros(chain.capsule_links.shape[0], dtype=np.bool_)
    if len(body):
        checked = ~np.isin(chain.capsule_links, list(problem.mounted_links))
    limit = np.inf if problem.max_attitude_change is None else float(problem.max_attitude_change)
    return Scene(shape_record(problem.obstacles), shape_record(body), checked, ints(problem.pairs), limit)


def link_speeds_record(constants: tuple[FloatArray, FloatArray, FloatArray]) -> LinkSpeeds:
    """`fixed_edges.link_speed_constants_np`'s (cum, far, start), copied."""
    cum, far, start = constants
    return LinkSpeeds(floats(cum), floats(far), floats(start))


def mass_record(mass: MassProperties) -> MassModel:
    """A mass model as `compiled_base._twist` takes it: the base's inertia moved to its origin."""
    cb = mass.base_com
    base = mass.base_inertia + mass.base_mass * (np.dot(cb, cb) * np.eye(3) - np.outer(cb, cb))
    return MassModel(
        floats(mass.link_masses),
        floats(mass.link_coms),
        floats(mass.link_inertias),
        float(mass.base_mass),
        floats(cb),
        floats(base),
    )


def floating_record(mass: MassProperties, k: SpeedConstants, steps: int, refined: int) -> FloatingBase:
    """A free-floating base: its mass model, its speed constants `k` copied, and the RK4 steps an edge."""
    speeds = SpeedConstants(
        ints(k.links),
        floats(k.cum),
        floats(k.reach),
        floats(k.rr),
        floats(k.m),
        float(k.M),
        floats(k.G),
        floats(k.D),
        floats(k.lam_max),
        float(k.lam),
        floats(k.D_body),
    )
    return FloatingBase(mass_record(mass), speeds, int(steps), int(refined))


def grid_record(quats: FloatArray, pos: FloatArray, twist: FloatArray) -> BaseGrid:
    """An edge's RK4 nodes (quats, r_b, twists), copied."""
    return BaseGrid(floats(quats), floats(pos), floats(twist))
