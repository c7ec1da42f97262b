"""Reading a scenario file: YAML with line numbers, Pydantic validation, one `ScenarioError` per problem.

Every problem with a file is raised as one `ScenarioError` naming the file, the field and, where the
parser knows it, the YAML line; the checks that need several fields, or the core model, are in
`scenario.problem`.
"""

from __future__ import annotations

import hashlib
from importlib import resources
from pathlib import Path
from typing import Any, get_args

import yaml
from pydantic import BaseModel, ValidationError

from spacearm_cli.errors import ScenarioError
from spacearm_cli.scenario.located import LoadedScenario, Loc, dotted, line_of
from spacearm_cli.scenario.schema import SCHEMA_VERSION, Scenario
from spacearm_cli.scenario.semantics import check_semantics


def _line_map(node: yaml.Node, loc: Loc, out: dict[Loc, int], path: Path) -> None:
    """Record the 1-based line of every mapping value and sequence item under `node`."""
    out[loc] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        seen: set[object] = set()
        for key_node, value_node in node.value:
            key = key_node.value
            if key in seen:
                raise ScenarioError(path, "duplicate key", dotted((*loc, key)), key_node.start_mark.line + 1)
            seen.add(key)
            _line_map(value_node, (*loc, key), out, path)
            out[(*loc, key)] = key_node.start_mark.line + 1
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _line_map(item, (*loc, i), out, path)


def _submodel(annotation: Any) -> type[BaseModel] | None:
    """The model class inside an annotation such as `Model`, `Model | None` or `list[Model]`."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in get_args(annotation):
        found = _submodel(arg)
        if found is not None:
            return found
    return None


def _field(model: type[BaseModel], key: str) -> Any:
    """The field of `model` written `key` in the file (its alias, or its name)."""
    for name, info in model.model_fields.items():
        if (info.alias or name) == key:
            return info
    return None


def _model_fields(loc: Loc) -> list[str]:
    """Keys allowed at `loc` (for "unknown field" messages), or [] if not a model."""
    model: type[BaseModel] | None = Scenario
    for part in loc:
        if isinstance(part, int):
            continue
        info = _field(model, part) if model is not None else None
        model = _submodel(info.annotation) if info is not None else None
    return [info.alias or name for name, info in model.model_fields.items()] if model is not None else []


def _data_loc(data: Any, loc: Loc, kind: str) -> Loc:
    """The part of a Pydantic error location that names a place in the file.

    Pydantic puts union-branch tags (e.g. ``constrained-float``) into locations; they are dropped by
    following the location through the data. A missing field keeps its own name at the end.
    """
    out: list[str | int] = []
    cur = data
    for i, part in enumerate(loc):
        if (isinstance(cur, dict) and part in cur) or (
            isinstance(cur, list) and isinstance(part, int) and 0 <= part < len(cur)
        ):
            out.append(part)
            cur = cur[part]  # type: ignore[index]  # a dict key or, checked above, a list index
        elif kind == "missing" and i == len(loc) - 1:
            out.append(part)
    return tuple(out)


def _describe(error: Any, loc: Loc) -> tuple[Loc, str]:
    """Turn one Pydantic error at file location `loc` into (location, a message a user can act on)."""
    kind = error["type"]
    if kind == "extra_forbidden":
        allowed = _model_fields(loc[:-1])
        hint = f" (allowed here: {', '.join(allowed)})" if allowed else ""
        return loc, f"unknown field{hint}"
    if kind == "missing":
        return loc, "missing required field"
    if kind in ("too_short", "too_long") and loc == ("arm", "joints"):
        return loc, "the arm has no joints: give at least one DH row"
    if kind == "union_tag_invalid":
        ctx = error.get("ctx", {})
        return (*loc, "type"), f"unknown type {ctx.get('tag')!r}; choose from {ctx.get('expected_tags')}"
    if kind == "value_error":
        return loc, str(error["msg"]).removeprefix("Value error, ")
    if kind == "finite_number":
        return loc, f"must be a finite number, got {error['input']!r}"
    if kind == "literal_error" and loc == ("schema_version",):
        return (
            loc,
            f"unsupported schema_version {error['input']!r}; this spacearm reads version {SCHEMA_VERSION}",
        )
    if kind in ("too_short", "too_long"):
        ctx = error.get("ctx", {})
        bound = (
            f"at least {ctx.get('min_length')}" if kind == "too_short" else f"at most {ctx.get('max_length')}"
        )
        return loc, f"expected {bound} items, got {ctx.get('actual_length')}"
    message = error["msg"]
    value = error.get("input")
    if isinstance(value, (int, float, str, bool)) or value is None:
        message = f"{message}, got {value!r}"
    return loc, message


def load_scenario(path: Path | str) -> LoadedScenario:
    """Read, parse and validate a scenario file (syntax, types, bounds and the semantic checks)."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ScenarioError(path, f"cannot read file: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8")
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except UnicodeDecodeError:
        raise ScenarioError(path, "not a text file (expected UTF-8 YAML)") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        line = mark.line + 1 if mark is not None else None
        raise ScenarioError(path, f"not valid YAML: {problem}", line=line) from None
    if not isinstance(data, dict) or node is None:
        raise ScenarioError(path, "expected a YAML mapping of scenario fields at the top level", line=1)
    lines: dict[Loc, int] = {}
    _line_map(node, (), lines, path)
    return _validated(path, data, hashlib.sha256(raw).hexdigest(), lines)


def scenario_from_dict(data: dict[str, Any], name: str = "<dict>") -> LoadedScenario:
    """Validate a scenario given as a mapping (the YAML file's structure, degrees and metres), as
    `load_scenario` validates a file; `name` stands for the file in messages. Its `sha256` is that of the
    mapping written as YAML with sorted keys."""
    if not isinstance(data, dict):
        raise ScenarioError(name, "expected a mapping of scenario fields")
    try:
        text = yaml.safe_dump(data, sort_keys=True)
    except yaml.YAMLError as exc:
        raise ScenarioError(name, f"not a mapping of plain values: {exc}") from None
    return _validated(Path(name), data, hashlib.sha256(text.encode("utf-8")).hexdigest(), {})


def _validated(path: Path, data: dict[str, Any], sha256: str, lines: dict[Loc, int]) -> LoadedScenario:
    """The scenario of `data` (read from `path`), validated field by field and then as a whole."""
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        # The most specific error: for a union (a number or a list), the branch that got deepest.
        located = [(_data_loc(data, tuple(e["loc"]), e["type"]), e) for e in exc.errors()]
        best = max(located, key=lambda pair: len(pair[0]))
        loc, message = _describe(best[1], best[0])
        raise ScenarioError(path, message, dotted(loc), line_of(lines, loc)) from None
    loaded = LoadedScenario(scenario, path, sha256, lines)
    check_semantics(loaded)
    return loaded


def packaged_scenario(name: str = "xie2020_case2.yaml") -> Path:
    """Path of a scenario shipped with the package (the wheel's copy, or the source tree's)."""
    shipped = resources.files("spacearm_cli") / "scenarios" / name
    if shipped.is_file():
        return Path(str(shipped))
    return Path(__file__).resolve().parent.parent.parent / "scenarios" / name
