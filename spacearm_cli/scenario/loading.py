"""Reading a scenario file: YAML with line numbers, Pydantic validation, one `ScenarioError` per problem.

Every problem with a file is raised as one `ScenarioError` naming the file, the field and, where the
parser knows it, the YAML line; the checks that need several fields, or the core model, are in
`scenario.problem`.
"""

from __future__ import annotations

import difflib
import hashlib
import os
from importlib import resources
from pathlib import Path
from typing import Any, get_args

import yaml
from pydantic import BaseModel, ValidationError

from spacearm_cli.core.planning.registry import DEFAULT_PLANNER
from spacearm_cli.errors import ScenarioError
from spacearm_cli.scenario.located import LoadedScenario, Loc, dotted, line_of
from spacearm_cli.scenario.schema import SCHEMA_VERSION, Scenario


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
        close = difflib.get_close_matches(str(loc[-1]), allowed, n=1, cutoff=0.6) if allowed else []
        guess = f"did you mean {close[0]}? " if close else ""
        hint = f" ({guess}allowed here: {', '.join(allowed)})" if allowed else ""
        return loc, f"unknown field{hint}"
    if kind == "string_pattern_mismatch" and loc == ("name",):
        return loc, (
            "a scenario name is letters, digits, '-', '_' and '.', starting with a letter or digit (it "
            f"names the output folder), got {error['input']!r}"
        )
    if kind == "missing":
        return loc, "missing required field"
    if kind == "too_short" and loc == ("arm", "joints"):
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


# Limits no scenario a person writes comes near (docs/scenario-format.md, "Limits"): past them a file is
# bad input, refused before it can take unbounded time or memory.
MAX_FILE_BYTES = 8 * 1024 * 1024
MAX_YAML_VALUES = 500_000  # values (mappings, lists, scalars), aliases counted as often as they are used
MAX_NESTING = 64  # mappings and lists within each other

# libyaml's parser where PyYAML was built with it (10-20x faster), else PyYAML's own.
_Loader: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def read_text_file(
    path: Path, what: str = "file", limit: int = MAX_FILE_BYTES, kind: str = "a scenario"
) -> bytes:
    """The bytes of a regular file of at most `limit` bytes (`kind`, e.g. a scenario, may have no more);
    a FIFO, a device, a folder or a larger file is a `ScenarioError` at once (nothing is read from it)."""
    import stat

    try:
        info = path.stat()
    except OSError as exc:
        raise ScenarioError(path, f"cannot read {what}: {exc.strerror or exc}") from None
    if not stat.S_ISREG(info.st_mode):
        kind = "a folder" if stat.S_ISDIR(info.st_mode) else "not a regular file (a FIFO, device or socket)"
        raise ScenarioError(path, f"cannot read {what}: {kind}")
    too_big = f"more than the {limit} bytes {kind} may have"
    if info.st_size > limit:
        raise ScenarioError(path, f"{what} of {info.st_size} bytes, {too_big}")
    try:
        with path.open("rb") as fh:
            raw = fh.read(limit + 1)
    except OSError as exc:
        raise ScenarioError(path, f"cannot read {what}: {exc.strerror or exc}") from None
    if len(raw) > limit:
        raise ScenarioError(path, f"{what} of {too_big}")
    return raw


def _check_size(node: yaml.Node, path: Path) -> None:
    """Refuse a document that expands (through aliases: "billion laughs") to more than `MAX_YAML_VALUES`
    values or nests deeper than `MAX_NESTING`; counted over the node graph, each node once."""
    sizes: dict[int, int] = {}
    depths: dict[int, int] = {}
    visiting: set[int] = set()  # entered, not yet done
    stack: list[tuple[yaml.Node, bool]] = [(node, False)]
    while stack:  # iterative post-order: no recursion, whatever the depth
        current, done = stack.pop()
        key = id(current)
        if key in sizes:
            continue
        children = []
        if isinstance(current, yaml.MappingNode):
            children = [n for pair in current.value for n in pair]
        elif isinstance(current, yaml.SequenceNode):
            children = list(current.value)
        if not done:
            if key in visiting:  # an alias of one of its own ancestors
                raise ScenarioError(
                    path,
                    "a YAML alias refers to a value that contains it: not a scenario",
                    line=current.start_mark.line + 1,
                )
            visiting.add(key)
            stack.append((current, True))
            stack.extend((child, False) for child in children if id(child) not in sizes)
            continue
        visiting.discard(key)
        sizes[key] = 1 + sum(sizes.get(id(c), 0) for c in children)
        depths[key] = (1 + max((depths.get(id(c), 0) for c in children), default=0)) if children else 0
        if sizes[key] > MAX_YAML_VALUES:
            raise ScenarioError(
                path,
                f"the YAML expands to more than {MAX_YAML_VALUES} values (through aliases?): not a scenario",
                line=current.start_mark.line + 1,
            )
        if depths[key] > MAX_NESTING:
            raise ScenarioError(
                path,
                f"mappings and lists nest deeper than {MAX_NESTING} levels: not a scenario",
                line=current.start_mark.line + 1,
            )


def _count_values(text: str, path: Path) -> None:
    """Refuse a document of more than `MAX_YAML_VALUES` values as written, from libyaml's event stream,
    stopping at the limit: about a second for any file, where composing millions of nodes first would
    take a minute (aliases are counted once here; `_check_size` counts their expansion)."""
    counted = 0
    for event in yaml.parse(text, Loader=_Loader):
        if isinstance(event, (yaml.ScalarEvent, yaml.CollectionStartEvent, yaml.AliasEvent)):
            counted += 1
            if counted > MAX_YAML_VALUES:
                raise ScenarioError(
                    path,
                    f"the YAML has more than {MAX_YAML_VALUES} values: not a scenario",
                    line=event.start_mark.line + 1 if event.start_mark is not None else None,
                )


def _bracket_depth(text: str) -> int:
    """The deepest nesting of flow brackets ([ and {), quotes and comments ignored roughly: a cheap
    guard run before the parser, whose composer recurses once per level."""
    depth = deepest = 0
    quote = ""
    for ch in text:
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif ch in "]}":
            depth = max(depth - 1, 0)
        elif ch == "\n":
            quote = ""
    return deepest


def load_scenario(path: Path | str) -> LoadedScenario:
    """Read, parse and validate a scenario file, or the shipped scenario a name stands for as on the
    command line (`named_scenario`). The file is parsed once, with libyaml where available, and refused
    past the limits above."""
    if not isinstance(path, (str, os.PathLike)):
        raise ScenarioError(
            "<argument>",
            f"load_scenario takes a file path or a shipped scenario's name (str or Path), got "
            f"{type(path).__name__}",
        )
    path = named_scenario(Path(path))
    raw = read_text_file(path)
    try:
        text = raw.decode("utf-8")
        if _bracket_depth(text) > MAX_NESTING:
            raise ScenarioError(
                path, f"mappings and lists nest deeper than {MAX_NESTING} levels: not a scenario"
            )
        _count_values(text, path)
        loader = _Loader(text)
        try:
            node = loader.get_single_node()
            if node is not None:
                _check_size(node, path)
            data = loader.construct_document(node) if node is not None else None
        finally:
            loader.dispose()
    except UnicodeDecodeError:
        raise ScenarioError(path, "not a text file (expected UTF-8 YAML)") from None
    except RecursionError:
        raise ScenarioError(path, "mappings and lists nest too deep: not a scenario") from None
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
    `load_scenario` validates a file; `name` stands for the file in messages and as its path (a URDF is
    read from its folder). The scenario's own name is the mapping's `name` key, as a file's is (the
    command line renames no scenario). Its `sha256` is that of the mapping written as YAML, keys sorted."""
    if not isinstance(name, str):
        raise ScenarioError(
            "<argument>", f"scenario_from_dict's name must be a str, got {type(name).__name__}"
        )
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
        # An unknown key beats a missing one at the same depth: "nmae:" is a typo of name, which is
        # then missing.
        best = max(located, key=lambda pair: (len(pair[0]), pair[1]["type"] == "extra_forbidden"))
        loc, message = _describe(best[1], best[0])
        raise ScenarioError(path, message, dotted(loc), line_of(lines, loc)) from None
    loaded = LoadedScenario(scenario, path, sha256, lines)
    from spacearm_cli.scenario.semantics import check_semantics  # loads the kernels: not for a listing

    check_semantics(loaded)
    return loaded


def packaged_scenario(name: str = "xie2020_case2.yaml") -> Path:
    """Path of a scenario shipped with the package (the wheel's copy, or the source tree's)."""
    shipped = resources.files("spacearm_cli") / "scenarios" / name
    if shipped.is_file():
        return Path(str(shipped))
    return Path(__file__).resolve().parent.parent.parent / "scenarios" / name


# ---------------------------------------------------------------------------------------------
# Shipped scenarios: found by name when no file of that name exists.

SCENARIO_SUFFIXES = (".yaml", ".yml")


def shipped_folder() -> Path:
    """The folder of the scenarios shipped with spacearm (a wheel's spacearm_cli/scenarios, or the source
    tree's scenarios/)."""
    return packaged_scenario().parent


def shipped_scenarios() -> list[Path]:
    """Every shipped scenario file, sorted by name."""
    return sorted(p for p in shipped_folder().iterdir() if p.suffix in SCENARIO_SUFFIXES and p.is_file())


def _key(name: str) -> str:
    """A name as looked up: without .yaml / .yml and with `-` read as `_`, so that a shipped scenario's
    `name:` (ssrms-berthing) finds its file (ssrms_berthing.yaml) too."""
    stem = name[: -len(Path(name).suffix)] if Path(name).suffix in SCENARIO_SUFFIXES else name
    return stem.replace("-", "_")


def shipped_scenario(name: str) -> Path | None:
    """The shipped scenario called `name` (its file's stem, with or without .yaml; `-` and `_` alike), or
    None."""
    key = _key(name)
    return next((p for p in shipped_scenarios() if _key(p.name) == key), None)


def close_shipped_names(name: str) -> list[str]:
    """The shipped scenarios' names (file stems) closest to `name`, best first (at most three)."""
    import difflib

    stems = {_key(p.name): p.stem for p in shipped_scenarios()}
    return [stems[k] for k in difflib.get_close_matches(_key(name), list(stems), n=3, cutoff=0.5)]


def find_scenario(arg: Path | str, folders: bool = False) -> Path:
    """The scenario file (or, with `folders`, folder) that a command-line argument names.

    A file or folder that exists is taken as given, and so is a local NAME.yaml for a NAME without a
    suffix: a local file always wins. Otherwise a bare name (`ssrms_berthing`, with or without .yaml) is a
    shipped scenario, and a path under `scenarios/` one of the shipped folder (`scenarios` itself, with
    `folders`: the shipped suite). Anything else is a one-line `ScenarioError` naming the closest shipped
    scenarios.
    """
    path = Path(arg)
    if path.is_file() or (folders and path.is_dir()):
        return path
    if path.is_dir():
        raise ScenarioError(path, "is a folder, not a scenario file")
    if path.exists():  # a FIFO, a device or a socket: refused at once, never read
        read_text_file(path, "scenario")
    what = "no such file or folder" if folders else "no such file"
    parts = path.parts
    if path.is_absolute() or not parts or ".." in parts or (len(parts) > 1 and parts[0] != "scenarios"):
        raise ScenarioError(path, what)
    if not path.suffix:
        local = next((Path(f"{path}{s}") for s in SCENARIO_SUFFIXES if Path(f"{path}{s}").is_file()), None)
        if local is not None:
            return local
    if parts[0] == "scenarios":
        shipped = shipped_folder().joinpath(*parts[1:])
        if shipped.is_file() or (folders and shipped.is_dir()):
            return shipped
    found = shipped_scenario(parts[-1]) if len(parts) <= 2 else None
    if found is not None:
        return found
    close = close_shipped_names(parts[-1])
    hint = f"did you mean {', '.join(close)}?" if close else "`spacearm scenarios` lists them"
    raise ScenarioError(path, f"{what}, nor a shipped scenario of that name ({hint})")


def named_scenario(path: Path) -> Path:
    """`path` where something is there, else the file the command line takes it for (`find_scenario`: a
    local NAME.yaml, or a shipped scenario); `path` itself when neither, so that reading it raises the
    error it always has."""
    if path.exists():
        return path
    try:
        return find_scenario(path)
    except ScenarioError:
        return path


def referenced_files(scenario: Path) -> list[Path]:
    """The files a scenario file needs beside it, relative to its folder: a URDF arm's URDF and SRDF, and
    the URDF's mesh files given by relative paths (read from the YAML and the URDF; nothing is validated,
    and files that do not exist are left out). `scenarios copy` copies them with the scenario."""
    import xml.etree.ElementTree as ET

    try:
        data = yaml.safe_load(scenario.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return []
    arm = data.get("arm") if isinstance(data, dict) else None
    if not isinstance(arm, dict):
        return []
    found = [Path(arm[key]) for key in ("urdf", "srdf") if isinstance(arm.get(key), str)]
    if isinstance(arm.get("urdf"), str) and (scenario.parent / arm["urdf"]).is_file():
        urdf = Path(arm["urdf"])
        try:
            meshes = [m.get("filename", "") for m in ET.parse(scenario.parent / urdf).iter("mesh")]
        except (OSError, ET.ParseError):
            meshes = []
        for name in (m.removeprefix("file://") for m in meshes):
            if name and "://" not in name and not Path(name).is_absolute():
                found.append(urdf.parent / name)
    return [f for f in dict.fromkeys(found) if (scenario.parent / f).is_file()]


def scenario_outline(path: Path) -> dict[str, str]:
    """What `spacearm scenarios` shows of a scenario file, read from its YAML without validating it: the
    name (its file's stem when it has none), the description's first line, the base type ("fixed",
    "free-floating"), the arm ("7 DH joints", "URDF arms/x.urdf") and the planner."""
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        data = None
    data = data if isinstance(data, dict) else {}

    def block(key: str) -> dict[str, Any]:
        value = data.get(key)
        return value if isinstance(value, dict) else {}

    arm = block("arm")
    joints = arm.get("joints")
    described = (
        f"URDF {arm['urdf']}"
        if isinstance(arm.get("urdf"), str)
        else f"{len(joints)} DH joints"
        if isinstance(joints, list)
        else "?"
    )
    lines = str(data.get("description") or "").strip().splitlines()
    return {
        "name": str(data.get("name") or path.stem),
        "description": lines[0] if lines else "",
        "base": str(block("base").get("type", "fixed")).replace("_", "-"),
        "arm": described,
        "planner": str(block("planner").get("algorithm", DEFAULT_PLANNER)),
    }
