"""The scenario's `planner:` block, built from the planner registry (`core.planning.registry`): the keys
every planner takes, the options of each planner (which apply to the file's own `planner.algorithm`),
and one optional section per planner, named after it, with its options for when another planner is
chosen (`--algorithm`, `compare`, `batch --algorithms`)."""

from __future__ import annotations

import dataclasses
import typing
from typing import TYPE_CHECKING, Annotated, Any, Literal

from pydantic import BaseModel, Field, create_model

from spacearm_cli.core.planning.options import PlannerOptions, SamplingBox
from spacearm_cli.core.planning.registry import DEFAULT_PLANNER, PLANNERS
from spacearm_cli.scenario.fields import Model, SamplingBounds

# Keys of `planner:` that are not options: which planner, and its seed.
PLANNER_KEYS = ("algorithm", "seed")


def _file_annotation(hint: Any, meta: dict[str, Any]) -> Any:
    """The file's type of an option declared with type `hint` and the bounds in `meta` (its metadata)."""
    args = [a for a in typing.get_args(hint) if a is not type(None)] if typing.get_origin(hint) else [hint]
    base = args[0] if len(args) == 1 else hint
    bounds = {k: meta[k] for k in ("gt", "ge", "le") if meta[k] is not None}
    if base is bool:
        return Annotated[bool, Field(strict=True)]
    if base is int:
        return Annotated[int, Field(strict=True, **bounds)]
    if base is float:
        return Annotated[float, Field(strict=True, allow_inf_nan=False, **bounds)]
    if base is str and meta["choices"]:
        return Literal[meta["choices"]]
    if base is SamplingBox:
        return SamplingBounds
    raise TypeError(f"no file type for option type {hint!r}")


def option_fields(options: type[PlannerOptions], names: tuple[str, ...]) -> dict[str, Any]:
    """Pydantic field definitions of the options `names` of `options`: each optional (None: not set,
    the planner's own default applies), typed and bounded as the options declare."""
    hints = typing.get_type_hints(options)
    fields = {f.name: f for f in dataclasses.fields(options)}
    out: dict[str, Any] = {}
    for name in names:
        meta = dict(fields[name].metadata)
        unit = f" [{meta['unit']}]" if meta["unit"] else ""
        default = fields[name].default
        described = f"{meta['doc']}{unit}; default {default!r}" if default is not None else meta["doc"] + unit
        out[name] = (_file_annotation(hints[name], meta) | None, Field(None, description=described))
    return out


def _default(options: type[PlannerOptions], name: str) -> Any:
    """The default of option `name` of `options`."""
    return next(f.default for f in dataclasses.fields(options) if f.name == name)


def _file_options(options: type[PlannerOptions], names: tuple[str, ...]) -> tuple[str, ...]:
    """Those of `names` that scenario files may set (the rest belong to the Python API)."""
    fields = {f.name: f for f in dataclasses.fields(options)}
    return tuple(n for n in names if fields[n].metadata["in_file"])


COMMON_OPTIONS = _file_options(PlannerOptions, PlannerOptions.COMMON)
# Every planner's own options (`max_iterations` and those of its class) that files may set.
OWN_OPTIONS = {name: _file_options(spec.options, spec.options.own_names()) for name, spec in PLANNERS.items()}


def _section_model(name: str) -> type[BaseModel]:
    """The model of the section holding planner `name`'s own options."""
    spec = PLANNERS[name]
    title = "".join(part.capitalize() for part in name.replace("-", "_").split("_"))
    return create_model(f"{title}Section", __base__=Model, **option_fields(spec.options, OWN_OPTIONS[name]))


class PlannerBlock(Model):
    """What every `planner:` block has; the model built from the registry adds the options and sections."""

    algorithm: str = DEFAULT_PLANNER
    seed: int = 0


def _planner_model() -> type[PlannerBlock]:
    """The `planner:` block's model: algorithm, seed, the common options, every planner's own options (for
    the file's algorithm) and a section per planner."""
    fields: dict[str, Any] = {
        "algorithm": (
            Literal[tuple(PLANNERS)],
            Field(DEFAULT_PLANNER, description="; ".join(f"{n}: {s.summary}" for n, s in PLANNERS.items())),
        ),
        "seed": (Annotated[int, Field(strict=True, ge=0)], Field(0, description="random seed")),
    }
    fields.update(option_fields(PlannerOptions, COMMON_OPTIONS))
    for name, spec in PLANNERS.items():
        fields.update(
            {k: v for k, v in option_fields(spec.options, OWN_OPTIONS[name]).items() if k not in fields}
        )
    for key in {k for names in OWN_OPTIONS.values() for k in names}:
        owners = [n for n in PLANNERS if key in OWN_OPTIONS[n]]
        if len(owners) > 1:  # one flat key, several planners: each planner's default
            annotation, info = fields[key]
            defaults = ", ".join(f"{n} {_default(PLANNERS[n].options, key)!r}" for n in owners)
            doc = (info.description or "").split("; default ")[0]
            fields[key] = (annotation, Field(None, description=f"{doc}; default: {defaults}"))
    for name in PLANNERS:
        fields[section_field(name)] = (
            _section_model(name) | None,
            Field(None, alias=name, description=f"{name}'s options when another planner is chosen"),
        )
    return create_model("Planner", __base__=PlannerBlock, **fields)


def section_field(planner: str) -> str:
    """The attribute holding planner `planner`'s section (its name in the file has hyphens)."""
    return planner.replace("-", "_") + "_section"


if TYPE_CHECKING:  # the checker sees the static part; the options are read by name (`getattr`)
    Planner = PlannerBlock
else:
    Planner = _planner_model()
