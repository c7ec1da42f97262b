"""The package's layering, read from the source with `ast`: every import counts, at module level, inside
functions (lazy) and under ``if TYPE_CHECKING:``.

Layers, lowest first; a module imports only from its own layer or lower ones:

0. the errors and arrays everything shares: `spacearm_cli.version`, `spacearm_cli.errors`,
   `core.arrays`, `core.errors`;
1. `core.*`, the numerics, which import only `core` (and no CLI, terminal, file-format or plotting
   library);
2. `scenario.*`: the file format, and the core problem and options it describes;
3. the outputs of one plan, `report.*` (documents, records, tables, figures, the motion and its
   view), and the IK benchmark `bench`;
4. `runner`: plan, verify, time and write one scenario; `compare`: settings of one scenario over seeds;
5. many runs, `batch.*`: its jobs, workers and executors, and its own report formats (JUnit, OMPL
   logs, report.html), which read batch records;
6. `api`, the Python API;
7. `cli.*` and `__main__`;
8. the package itself (`spacearm_cli/__init__.py`), which may re-export from anything.

The independent verifier, `core/verify/`, shares no code with the planners: it imports only
`core.arrays`, `core.errors`, `core.types`, `core.floating.mass` and itself. And no two modules import
each other, directly or through others. Above layer 0 a layer is whole folders (or top-level
modules), never a module picked out of a folder, so the folders are the layers. A module listed here
that does not exist (yet) is not an error; a module that no layer names is.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "spacearm_cli"
CORE = PACKAGE / "core"
FORBIDDEN = {"typer", "rich", "pydantic", "yaml", "matplotlib", "json", "logging.handlers"}

ROOT = "spacearm_cli"
LAYERS: list[tuple[str, ...]] = [
    ("spacearm_cli.version", "spacearm_cli.errors", "spacearm_cli.core.arrays", "spacearm_cli.core.errors"),
    ("spacearm_cli.core",),
    ("spacearm_cli.scenario",),
    ("spacearm_cli.report", "spacearm_cli.bench"),
    ("spacearm_cli.runner", "spacearm_cli.compare"),
    ("spacearm_cli.batch",),
    ("spacearm_cli.api",),
    ("spacearm_cli.cli", "spacearm_cli.__main__"),
]
VERIFIER = "spacearm_cli.core.verify"
VERIFIER_MAY_IMPORT = (
    "spacearm_cli.core.arrays",
    "spacearm_cli.core.errors",
    "spacearm_cli.core.types",
    "spacearm_cli.core.world",  # the world model's values (shapes, checked link pairs): data, not kernels
    "spacearm_cli.core.floating.mass",
    "spacearm_cli.core.jit",  # numba's decorators and its cache's lock: no kernel code
    VERIFIER,
)


def _module_name(path: Path) -> str:
    """The dotted name of the module in `path` (a package's `__init__.py` is the package)."""
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _in(module: str, prefix: str) -> bool:
    """Whether `module` is `prefix` or inside it."""
    return module == prefix or module.startswith(prefix + ".")


def _resolve(name: str) -> str | None:
    """The package module `name` is, or is in (`pkg.mod.attr` -> `pkg.mod`); None outside the package."""
    while name:
        if name in MODULES:
            return name
        name = name.rpartition(".")[0]
    return None


def _imported_names(module: str) -> Iterator[str]:
    """Every name `module` imports, anywhere in its source (relative imports made absolute). For ``from m
    import a``: ``m.a`` when that is a package module, else ``m`` (outside the package both, so that
    ``from logging import handlers`` is ``logging.handlers``)."""
    path = MODULES[module]
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([base] if base else [])])
            for alias in node.names:
                full = f"{base}.{alias.name}"
                if full in MODULES:
                    yield full
                else:
                    yield base
                    if not _in(base, ROOT):
                        yield full


def _imports(module: str) -> set[str]:
    """The package modules `module` imports (itself excluded)."""
    targets = {_resolve(name) for name in _imported_names(module) if _in(name, ROOT)}
    return {t for t in targets if t is not None and t != module}


GRAPH = {module: _imports(module) for module in MODULES}


def _layer(module: str) -> int | None:
    """The layer of `module`: that of the longest prefix naming it (the root package: above all)."""
    if module == ROOT:
        return len(LAYERS)
    best: tuple[int, int] | None = None
    for layer, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if _in(module, prefix) and (best is None or len(prefix) > best[0]):
                best = (len(prefix), layer)
    return None if best is None else best[1]


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(found)


# ---------------------------------------------------------------------------------------------


def test_the_import_reader_sees_lazy_and_type_checking_imports() -> None:
    assert "spacearm_cli.report.figures" in GRAPH["spacearm_cli.runner"]  # inside write_plan
    assert "spacearm_cli.report.records" in GRAPH["spacearm_cli.report.documents"]  # under TYPE_CHECKING
    assert (
        "spacearm_cli.core.planning.rrt_star.options" in GRAPH["spacearm_cli.core.planning.registry"]
    )  # from-import
    assert {"spacearm_cli.scenario.loading", "spacearm_cli.scenario.problem"} <= GRAPH[
        "spacearm_cli.scenario"
    ]


def test_every_module_has_a_layer() -> None:
    assert not [m for m in MODULES if _layer(m) is None]


def test_the_layers_are_folders() -> None:
    def whole(prefix: str) -> bool:
        root, _, name = prefix.partition(".")
        top = PACKAGE / name
        return root == ROOT and "." not in name and (top.is_dir() or top.with_suffix(".py").exists())

    assert not [prefix for prefixes in LAYERS[1:] for prefix in prefixes if not whole(prefix)]
    top_level = sorted(p.stem for p in PACKAGE.glob("*.py") if p.name != "__init__.py")
    assert top_level == ["__main__", "api", "bench", "compare", "errors", "runner", "version"]


def test_imports_go_down_the_layers() -> None:
    upward = [
        f"{a} (layer {_layer(a)}) imports {b} (layer {_layer(b)})"
        for a, bs in sorted(GRAPH.items())
        for b in sorted(bs)
        if a != ROOT and (_layer(b) or 0) > (_layer(a) or 0)
    ]
    assert not upward, upward


def test_core_imports_only_core() -> None:
    outside = [
        f"{a} imports {b}"
        for a, bs in sorted(GRAPH.items())
        if _in(a, "spacearm_cli.core")
        for b in sorted(bs)
        if not _in(b, "spacearm_cli.core")
    ]
    assert not outside, outside


def test_the_verifier_shares_no_code_with_the_planners() -> None:
    modules = [m for m in GRAPH if _in(m, VERIFIER)]
    assert len(modules) >= 4  # the package, geometry, momentum, path, trajectory
    shared = [
        f"{a} imports {b}"
        for a in modules
        for b in sorted(GRAPH[a])
        if not any(
            _in(b, allowed) if allowed == VERIFIER else b == allowed for allowed in VERIFIER_MAY_IMPORT
        )
    ]
    assert not shared, shared


def test_no_import_cycles() -> None:
    assert _cycles(GRAPH) == []


def test_the_cycle_finder_finds_cycles() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert _cycles(graph) == [["a", "b", "c"]]


# ---------------------------------------------------------------------------------------------
# `core/` is numerics only.


def test_core_imports_no_io_libraries() -> None:
    offenders = [
        f"{module}: {name}"
        for module in MODULES
        if _in(module, "spacearm_cli.core")
        for name in _imported_names(module)
        if name.split(".")[0] in FORBIDDEN or name in FORBIDDEN
    ]
    assert not offenders, offenders


def test_core_has_no_print() -> None:
    for path in sorted(CORE.rglob("*.py")):
        calls = [
            n
            for n in ast.walk(ast.parse(path.read_text()))
            if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id == "print"
        ]
        assert not calls, path


# ---------------------------------------------------------------------------------------------
# The planners are known through the registry alone.

PLANNING = "spacearm_cli.core.planning"


def test_no_module_outside_the_planners_names_one() -> None:
    """A planner's name is written only in core/planning (its modules and the registry): everything
    else reads `PLANNERS` and each planner's `PlannerSpec`, so a new planner needs no edit elsewhere."""
    from spacearm_cli.core.planning.registry import PLANNERS

    named = [
        f"{module}:{node.lineno}: {node.value!r}"
        for module, path in MODULES.items()
        if not _in(module, PLANNING)
        for node in ast.walk(ast.parse(path.read_text(), str(path)))
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value in PLANNERS
    ]
    assert not named, named


def test_what_the_planners_share_imports_no_planner() -> None:
    """core/planning's shared modules (goals, shortcutting, termination, ...) import no planner's package:
    a planner can be removed or added without touching them. Only the registry lists the packages."""
    packages = {
        m for m, p in MODULES.items() if _in(m, PLANNING) and m != PLANNING and p.name == "__init__.py"
    }
    shared = [m for m in MODULES if m.rpartition(".")[0] == PLANNING and m not in packages]
    assert len(packages) >= 3 and f"{PLANNING}.registry" in shared
    reaching = [
        f"{m} imports {b}"
        for m in shared
        if m != f"{PLANNING}.registry"
        for b in sorted(GRAPH[m])
        if any(_in(b, p) for p in packages)
    ]
    assert not reaching, reaching


def test_layers_above_core_read_shapes_by_their_kind() -> None:
    """Above core, a shape is read through its kind (`core.shapes.KINDS`: its mesh, extent, label place,
    URDF primitives): the figures, the view, the tables and export-urdf never take one kind's rows by
    name, so a new kind draws, exports and counts with no edit there."""
    named = [
        f"{module}:{node.lineno}: .{node.attr}"
        for module, path in MODULES.items()
        if _in(module, f"{ROOT}.report")
        for node in ast.walk(ast.parse(path.read_text(), str(path)))
        if isinstance(node, ast.Attribute) and node.attr in {"spheres", "capsules", "boxes"}
    ]
    assert not named, named
