"""Pydantic models of the scenario file (YAML): lengths in metres, angles in degrees, every key checked.

The format is documented in docs/scenario-format.md. The number types and the base model are in
`fields`; the `planner:` block, built from the planner registry, is `planner_block`'s.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

import numpy as np
from pydantic import AfterValidator, ConfigDict, Discriminator, Field, Tag, model_validator

from spacearm_cli.core.world import box_row
from spacearm_cli.scenario.fields import (
    MAX_BODY_SHAPES,
    MAX_JOINTS,
    MAX_NUMBER,
    MAX_OBSTACLES,
    MAX_PHYSICAL,
    Model,
    Num,
    Physical,
    Positive,
    Vec3,
)
from spacearm_cli.scenario.planner_block import Planner

SCHEMA_VERSION = 1


class JointRow(Model):
    """One modified-DH row: a_{i-1} [m], alpha_{i-1} [deg], d_i [m], constant theta offset [deg]."""

    a: Num = Field(description="link length a_{i-1} [m]")
    alpha: Num = Field(description="link twist alpha_{i-1} [deg]")
    d: Num = Field(description="link offset d_i [m]")
    theta: Num = Field(0.0, description="constant offset added to the joint variable [deg]")
    limits: Annotated[list[Num], Field(min_length=2, max_length=2)] | None = Field(
        None, description="[min, max] of the joint variable [deg]; absent = unlimited"
    )

    @model_validator(mode="after")
    def _ordered_limits(self) -> JointRow:
        if self.limits is not None and not self.limits[0] < self.limits[1]:
            raise ValueError(f"limits must be [min, max] with min < max, got {self.limits}")
        return self


class EndEffectorRow(Model):
    """The fixed end-effector row (last row of Table 1)."""

    a: Num = 0.0
    alpha: Num = 0.0
    d: Num = 0.0
    theta: Num = 0.0


LinkNumber = Annotated[int, Field(strict=True, ge=1)]


LinkRef = LinkNumber | Annotated[str, Field(min_length=1)]
_SELF = "check every pair of non-adjacent links against each other"
_ALLOWED = (
    "link pairs never checked against each other: 1-based numbers (link i: joint i -> joint i+1), "
    "or a URDF's link names"
)


class Arm(Model):
    """The manipulator: DH rows, the fixed end-effector row, the capsule radius of each link and which
    link pairs are checked against each other."""

    joints: list[JointRow] = Field(
        min_length=1, max_length=MAX_JOINTS, description="one modified-DH row per revolute joint"
    )
    end_effector: EndEffectorRow = Field(default_factory=EndEffectorRow)
    link_radius: Positive | list[Positive] = Field(
        0.01, description="capsule radius r_Li [m]: one number for every link, or one per link"
    )
    self_collision: Annotated[bool, Field(strict=True)] = Field(True, description=_SELF)
    allowed_collisions: list[Annotated[list[LinkRef], Field(min_length=2, max_length=2)]] = Field(
        default_factory=list, description=_ALLOWED
    )


class UrdfArm(Model):
    """A manipulator read from a URDF: the chain from `base_link` to `tip_link` (docs/urdf.md)."""

    urdf: Annotated[str, Field(min_length=1)] = Field(
        description="the URDF file, relative to the scenario file"
    )
    base_link: Annotated[str, Field(min_length=1)] = Field(
        description="the link the chain starts from (the base frame)"
    )
    tip_link: Annotated[str, Field(min_length=1)] = Field(
        description="the end-effector's link (its frame is the end-effector's)"
    )
    link_radius: Positive | list[Positive] | None = Field(
        None,
        description="capsule radius [m] between consecutive joint origins, instead of the URDF's geometry",
    )
    srdf: Annotated[str, Field(min_length=1)] | None = Field(
        None,
        description="an SRDF, relative to the scenario file: its disable_collisions join allowed_collisions",
    )
    self_collision: Annotated[bool, Field(strict=True)] = Field(True, description=_SELF)
    allowed_collisions: list[Annotated[list[LinkRef], Field(min_length=2, max_length=2)]] = Field(
        default_factory=list, description=_ALLOWED
    )


def _arm_tag(value: Any) -> str:
    """Which arm model a mapping is: "urdf" when it names a URDF file."""
    keys = value.keys() if isinstance(value, dict) else (["urdf"] if isinstance(value, UrdfArm) else [])
    return "urdf" if "urdf" in keys else "dh"


AnyArm = Annotated[Annotated[Arm, Tag("dh")] | Annotated[UrdfArm, Tag("urdf")], Discriminator(_arm_tag)]


class Start(Model):
    joints: list[Num] | dict[str, Num] = Field(
        description="start joint variables [deg]: one per joint, or a mapping from joint name to angle"
    )


class Orientation(Model):
    """A target orientation of the end-effector frame, in the inertial frame: roll-pitch-yaw or a unit
    quaternion."""

    rpy: Vec3 | None = Field(
        None,
        description="roll, pitch, yaw [deg] about the fixed x, y, z axes: R = Rz(yaw) Ry(pitch) Rx(roll)",
    )
    quaternion: Annotated[list[Num], Field(min_length=4, max_length=4)] | None = Field(
        None, description="[w, x, y, z], of norm 1 (within 1e-3, then normalised)"
    )

    @model_validator(mode="after")
    def _one_form(self) -> Orientation:
        if (self.rpy is None) == (self.quaternion is None):
            raise ValueError("give the orientation as exactly one of rpy or quaternion")
        if self.quaternion is not None:
            norm = float(np.linalg.norm(self.quaternion))
            if abs(norm - 1.0) > 1e-3:
                raise ValueError(f"quaternion must have norm 1 (within 1e-3), got norm {norm:.6g}")
        return self


class Goal(Model):
    position: Vec3 = Field(description="end-effector target p_Ed in the inertial frame [m]")
    tolerance: Positive = Field(0.02, description="the paper's Step 7 'error' [m]")
    orientation: Orientation | None = Field(
        None, description="the end-effector frame's target orientation (absent: a position target)"
    )
    angular_tolerance: Annotated[float, Field(strict=True, gt=0.0, lt=180.0, allow_inf_nan=False)] = Field(
        1.0, description="[deg]: the largest angle between the target frame and the end-effector frame"
    )


class Sphere(Model):
    """A sphere: `shape: sphere` may be left out."""

    shape: Literal["sphere"] = "sphere"
    center: Vec3 = Field(description="sphere centre [m]")
    radius: Positive = Field(description="sphere radius [m]")

    def row(self) -> list[float]:
        """The sphere's row (`core.shapes.sphere`) [m]."""
        return [*self.center, self.radius]


class Box(Model):
    """A solid box: centre, full edge lengths and orientation."""

    shape: Literal["box"]
    center: Vec3 = Field(description="box centre [m]")
    size: Annotated[list[Positive], Field(min_length=3, max_length=3)] = Field(
        description="full edge lengths along the box's x, y, z [m]"
    )
    rpy: Vec3 = Field(
        default_factory=lambda: [0.0, 0.0, 0.0],
        description="roll, pitch, yaw [deg] about the fixed x, y, z axes: R = Rz(yaw) Ry(pitch) Rx(roll)",
    )

    def row(self) -> list[float]:
        """The box's row (`core.shapes.box`) [m]."""
        return list(box_row(self.center, self.size, np.radians(self.rpy)))


class Capsule(Model):
    """The points within `radius` of the segment `from`-`to`."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    shape: Literal["capsule"]
    start: Vec3 = Field(alias="from", description="one end of the capsule's axis [m]")
    end: Vec3 = Field(alias="to", description="the other end of the axis [m]")
    radius: Positive = Field(description="capsule radius [m]")

    def row(self) -> list[float]:
        """The capsule's row (`core.shapes.capsule`) [m]."""
        return [*self.start, *self.end, self.radius]

    @model_validator(mode="after")
    def _distinct_ends(self) -> Capsule:
        if self.start == self.end:
            raise ValueError(
                f"from and to must differ (a capsule with one point is a sphere), got {self.start}"
            )
        return self


def _shape_tag(value: Any) -> str:
    """The `shape` of a shape mapping, "sphere" when left out."""
    shape = value.get("shape", "sphere") if isinstance(value, dict) else getattr(value, "shape", "sphere")
    return shape if isinstance(shape, str) else "?"


Shape = Annotated[
    Annotated[Sphere, Tag("sphere")] | Annotated[Box, Tag("box")] | Annotated[Capsule, Tag("capsule")],
    Discriminator(
        _shape_tag,
        custom_error_type="unknown_shape",
        custom_error_message="unknown shape: choose sphere, box or capsule",
    ),
]
Obstacle = Shape  # obstacles are shapes in the inertial frame


_BODY = "the spacecraft's own shapes, in the base frame (they move with it)"
_MOUNTED = "links attached to the body, never checked against it (1-based, or a URDF's link names)"


def _first_link() -> list[int | str]:
    """The default `mounted_links`: link 1, the one on the body."""
    return [1]


class FixedBase(Model):
    """The paper's simplification: the spacecraft does not move."""

    type: Literal["fixed"] = "fixed"
    body: list[Shape] = Field(default_factory=list, max_length=MAX_BODY_SHAPES, description=_BODY)
    mounted_links: list[LinkRef] = Field(default_factory=_first_link, description=_MOUNTED)


def _symmetric_positive_definite(rows: list[list[float]]) -> list[list[float]]:
    m = np.asarray(rows, dtype=np.float64)
    if not np.allclose(m, m.T, rtol=1e-9, atol=1e-12):
        raise ValueError(f"inertia must be symmetric, got {rows}")
    if np.linalg.eigvalsh(m).min() <= 0.0:
        raise ValueError(
            f"inertia must be positive definite, got eigenvalues {np.linalg.eigvalsh(m).round(6).tolist()}"
        )
    return rows


Inertia = Annotated[
    list[Annotated[list[Physical], Field(min_length=3, max_length=3)]],
    Field(min_length=3, max_length=3),
    AfterValidator(_symmetric_positive_definite),
]


class MassBody(Model):
    """A rigid body's mass [kg], centre of mass [m] and inertia about it [kg m²], in its own frame."""

    mass: Annotated[float, Field(strict=True, allow_inf_nan=False, gt=0, le=MAX_PHYSICAL)]
    com: Vec3 = Field(
        description="centre of mass [m]: spacecraft in the base frame, link i in DH frame i (a URDF arm: "
        "its link's frame)"
    )
    inertia: Inertia = Field(
        description="3x3 inertia about the centre of mass [kg m²], symmetric positive definite"
    )


class SlenderLinks(Model):
    """Every link a uniform solid cylinder along its segment (mass = density x length, CoM mid-link)."""

    model: Literal["slender"]
    linear_density: Positive = Field(20.0, description="[kg/m]")
    radius: Positive = Field(0.05, description="cylinder radius [m]")


class FreeFloatingBase(Model):
    """Free-floating spacecraft: its motion follows from zero momentum (Eq. 5-7; docs/free-floating.md)."""

    type: Literal["free_floating"]
    spacecraft: MassBody
    links: list[MassBody] | SlenderLinks | None = Field(
        None, description="one body per link, or a slender-cylinder model; absent: the URDF's inertials"
    )
    rk4_steps: Annotated[int, Field(strict=True, gt=0, le=1000)] = Field(
        8, description="RK4 steps integrating the base pose along each edge (error ~1e-11 at 8, paper arm)"
    )
    body: list[Shape] = Field(default_factory=list, max_length=MAX_BODY_SHAPES, description=_BODY)
    mounted_links: list[LinkRef] = Field(default_factory=_first_link, description=_MOUNTED)
    max_attitude_change_deg: (
        Annotated[float, Field(strict=True, gt=0.0, lt=180.0, allow_inf_nan=False)] | None
    ) = Field(
        None,
        description="the largest rotation angle [deg] of the spacecraft from its start attitude allowed "
        "anywhere along the motion, in (0, 180); absent: no limit (docs/free-floating.md)",
    )


DegreesPerJoint = Annotated[float, Field(strict=True, gt=0.0, le=MAX_NUMBER, allow_inf_nan=False)]


class TrajectorySettings(Model):
    """Time parameterisation of a found path (spacearm_cli/core/trajectory/)."""

    mode: Literal["polyline", "spline", "none"] = Field(
        "polyline",
        description="polyline: time-optimal along the certified path, at rest at every node; spline: "
        "TOPP-RA along a certified C2 spline through the nodes (fixed base; falls back to polyline); none",
    )
    max_velocity: DegreesPerJoint | list[DegreesPerJoint] = Field(
        30.0, description="joint velocity limit [deg/s], one for all joints or one per joint"
    )
    max_acceleration: DegreesPerJoint | list[DegreesPerJoint] = Field(
        60.0, description="joint acceleration limit [deg/s^2], one for all joints or one per joint"
    )
    sample_dt: Annotated[float, Field(strict=True, gt=0.0, le=1.0, allow_inf_nan=False)] = Field(
        0.01, description="sampling interval of trajectory.csv [s]"
    )

    def limits(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """(velocity [rad/s], acceleration [rad/s²]) limits, (n,) each."""
        v = np.radians(np.broadcast_to(np.asarray(self.max_velocity, dtype=np.float64), (n,)))
        a = np.radians(np.broadcast_to(np.asarray(self.max_acceleration, dtype=np.float64), (n,)))
        return v.copy(), a.copy()


class Expect(Model):
    """What `spacearm batch` requires of a scenario over its N seeds; absent keys are not checked
    (docs/batch-and-ci.md).

    Keep wall-clock expectations out of shipped scenarios: CI machines differ in speed.
    """

    success_rate: Annotated[float, Field(strict=True, ge=0.0, le=1.0, allow_inf_nan=False)] | None = Field(
        None, description="least fraction of runs that find a verified path, in [0, 1]"
    )
    max_median_iterations: Annotated[int, Field(strict=True, gt=0)] | None = Field(
        None, description="largest median of iterations over all runs (a failed run counts its whole budget)"
    )
    min_clearance: Annotated[float, Field(strict=True, ge=0.0, allow_inf_nan=False)] | None = Field(
        None, description="least clearance [m] along every verified path (the minimum over successful runs)"
    )
    max_median_planning_s: Positive | None = Field(
        None, description="largest median planning time [s] over all runs (machine-dependent)"
    )


NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9._-]*$"  # a file name anywhere: no separators, markup or controls


class Scenario(Model):
    """One planning problem, as written in a scenario file (docs/scenario-format.md)."""

    schema_version: Literal[1]
    name: str = Field(
        pattern=NAME_PATTERN,
        max_length=100,
        description="letters, digits, '-', '_' and '.', starting with a letter or digit: it names output "
        "folders (out/<name>) and appears in reports",
    )
    description: str = ""
    arm: AnyArm
    start: Start
    goal: Goal
    obstacles: list[Obstacle] = Field(default_factory=list, max_length=MAX_OBSTACLES)
    planner: Planner = Field(default_factory=Planner)
    base: FixedBase | FreeFloatingBase = Field(default_factory=FixedBase, discriminator="type")
    trajectory: TrajectorySettings = Field(default_factory=TrajectorySettings)
    expect: Expect | None = Field(None, description="what `spacearm batch` checks (docs/batch-and-ci.md)")


# ---------------------------------------------------------------------------------------------
