"""What every model of the scenario file is built from: the strict number types with their bounds, the
sizes past which a file is refused, and the base model (unknown keys refused, values frozen)."""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, model_validator

# Sizes no scenario a person writes comes near (the shipped ones: 7 joints, 48 obstacles): past them a
# file is refused rather than planned for minutes in gigabytes.
MAX_JOINTS = 200
MAX_OBSTACLES = 10_000
MAX_BODY_SHAPES = 1_000

# Strict numbers: a quoted "0.2" or a boolean is a wrong type, not a number; NaN and inf are refused,
# and so is a length [m] or an angle [deg] past a million, far beyond any arm's (the reach check stops at
# 10 km), so that no product of them overflows before a check can say what is wrong.
MAX_NUMBER = 1e6
# Masses [kg] and inertias [kg m²]: finite and well inside float range (a space station's inertia is
# about 1e8 kg m²).
MAX_PHYSICAL = 1e15
Num = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-MAX_NUMBER, le=MAX_NUMBER)]
Positive = Annotated[float, Field(strict=True, allow_inf_nan=False, gt=0, le=MAX_NUMBER)]
Vec3 = Annotated[list[Num], Field(min_length=3, max_length=3)]
Physical = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-MAX_PHYSICAL, le=MAX_PHYSICAL)]


class Model(BaseModel):
    """A scenario model: unknown keys are errors, values are frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class SamplingBounds(Model):
    """Axis-aligned box the RRT draws random points from [m]."""

    min: Vec3
    max: Vec3

    @model_validator(mode="after")
    def _ordered(self) -> SamplingBounds:
        if not all(lo < hi for lo, hi in zip(self.min, self.max, strict=True)):
            raise ValueError(
                f"sampling bounds need min < max on every axis, got min={self.min} max={self.max}"
            )
        return self
