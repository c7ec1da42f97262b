"""The JSON Schemas of docs/schemas: the shipped files are what the code produces and what `spacearm schema`
prints; the scenario schema agrees with the loader on types and shapes (and what only the loader catches is
listed); plans of every kind validate against the path schema, and corrupted documents do not."""

from __future__ import annotations

import copy
import dataclasses
import functools
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from jsonschema import Draft202012Validator, ValidationError
from typer.testing import CliRunner

import spacearm_cli as sa
from spacearm_cli.cli import app
from spacearm_cli.core.planning.registry import PLANNERS
from spacearm_cli.core.types import Status
from spacearm_cli.errors import ScenarioError
from spacearm_cli.report.documents import path_document
from spacearm_cli.report.schemas import SCHEMAS, schema_text
from spacearm_cli.scenario import scenario_from_dict
from tests.conftest import check_path_documents, written_roots

ROOT = Path(__file__).resolve().parent.parent
SCHEMA_DIR = ROOT / "docs" / "schemas"
SCENARIOS = ROOT / "scenarios"
CASE2 = SCENARIOS / "xie2020_case2.yaml"
FREE_FLOATING = SCENARIOS / "xie2020_free_floating.yaml"

Doc = dict[str, Any]
Edit = Callable[[Doc], None]


def _validator(kind: str) -> Draft202012Validator:
    return Draft202012Validator(json.loads((SCHEMA_DIR / f"{kind}.schema.json").read_text()))


# ---------------------------------------------------------------------------------------------
# The shipped files and the command.


@pytest.mark.parametrize("kind", sorted(SCHEMAS))
def test_the_shipped_schema_is_what_the_code_produces(kind: str) -> None:
    shipped = SCHEMA_DIR / f"{kind}.schema.json"
    assert shipped.is_file() and shipped.read_text() == schema_text(kind), (
        f"{shipped.relative_to(ROOT)} is out of date; regenerate it: "
        f"spacearm schema {kind} > docs/schemas/{kind}.schema.json"
    )
    schema = json.loads(shipped.read_text())
    Draft202012Validator.check_schema(schema)
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert schema["$id"] and schema["title"]


@pytest.mark.parametrize("kind", sorted(SCHEMAS))
def test_the_command_prints_the_schema(kind: str) -> None:
    result = CliRunner().invoke(app, ["schema", kind])
    assert result.exit_code == 0, result.output
    assert result.stdout == schema_text(kind)


def test_an_unknown_schema_is_one_line_exit_2() -> None:
    result = CliRunner().invoke(app, ["schema", "junit"])
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert result.exit_code == 2 and len(lines) == 1, result.output
    assert "unknown schema 'junit'" in lines[0] and "scenario, path" in lines[0]
    assert result.stdout == ""
    shown = CliRunner().invoke(app, ["schema", "--help"], env={"COLUMNS": "100"})
    assert shown.exit_code == 0 and "scenario|path" in shown.output


# ---------------------------------------------------------------------------------------------
# The scenario schema against the loader.


@pytest.mark.parametrize("path", sorted(SCENARIOS.glob("*.yaml")), ids=lambda p: p.name)
def test_every_shipped_scenario_validates(path: Path) -> None:
    errors = [f"{e.json_path}: {e.message}" for e in _validator("scenario").iter_errors(_yaml(path))]
    assert not errors, errors


@functools.cache
def _cached_yaml(path: Path) -> Doc:
    data = yaml.safe_load(path.read_text())
    assert isinstance(data, dict)
    return data


def _yaml(path: Path) -> Doc:
    return copy.deepcopy(_cached_yaml(path))


def _set(keys: tuple[str | int, ...], value: Any) -> Edit:
    """An edit setting the value at `keys` (the last key is created if missing)."""

    def edit(doc: Doc) -> None:
        node: Any = doc
        for key in keys[:-1]:
            node = node[key]
        node[keys[-1]] = value

    return edit


def _delete(keys: tuple[str | int, ...]) -> Edit:
    def edit(doc: Doc) -> None:
        node: Any = doc
        for key in keys[:-1]:
            node = node[key]
        del node[keys[-1]]

    return edit


def _add_obstacle(shape: Doc) -> Edit:
    return lambda doc: doc["obstacles"].append(shape)


def _both(first: Edit, second: Edit) -> Edit:
    """The two edits, in order."""

    def edit(doc: Doc) -> None:
        first(doc)
        second(doc)

    return edit


# Files the loader refuses for the type or the shape of a value: the schema refuses them too.
TYPE_AND_SHAPE_ERRORS: dict[str, Edit] = {
    "a string for a number": _set(("planner", "step"), "fast"),
    "a boolean for a number": _set(("goal", "tolerance"), True),
    "a boolean for an integer": _set(("planner", "seed"), True),
    "a null for a string": _set(("description",), None),
    "an unknown key": _set(("arm", "joints", 0, "b"), 1.0),
    "an unknown top-level key": _set(("planners",), {}),
    "a missing required key": _delete(("goal",)),
    "a missing position": _delete(("goal", "position")),
    "an unknown shape": _set(("obstacles", 0, "shape"), "cone"),
    "an rpy of two angles": _add_obstacle(
        {"shape": "box", "center": [2, 2, 2], "size": [1, 1, 1], "rpy": [0, 30]}
    ),
    "a target of four numbers": _set(("goal", "position"), [0.1, 0.2, 0.3, 0.4]),
    "a negative radius": _add_obstacle({"center": [2, 2, 2], "radius": -0.1}),
    "an unsupported schema_version": _set(("schema_version",), 2),
    "a tolerance out of its bounds": _set(("goal", "tolerance"), -0.02),
    "an infinite tolerance (past the bound on numbers)": _set(("goal", "tolerance"), float("inf")),
    "a length past a million metres": _set(("obstacles", 0, "center"), [1e300, 0.0, 0.0]),
    "a goal bias above 1": _set(("planner", "goal_bias"), 1.5),
    "an unknown planner": _set(("planner", "algorithm"), "prm"),
    "an unknown base type": _set(("base",), {"type": "wobbly"}),
    "an arm without joints": _set(("arm", "joints"), []),
    "a key another planner does not take, in its section": _set(("planner", "rrt-connect"), {"step": 0.2}),
    "an expectation out of its bounds": _set(("expect", "success_rate"), 2.0),
    "start angles as a string": _set(("start", "joints"), "0, -90, 180"),
    "a free-floating base without its spacecraft": _set(("base",), {"type": "free_floating"}),
    "an orientation with an unknown key": _set(("goal", "orientation"), {"rpy": [0, 0, 0], "yaw": 1}),
    "an unknown trajectory mode": _set(("trajectory",), {"mode": "bezier"}),
}


@pytest.mark.parametrize("edit", TYPE_AND_SHAPE_ERRORS.values(), ids=TYPE_AND_SHAPE_ERRORS.keys())
def test_type_and_shape_errors_are_refused_by_both(edit: Edit) -> None:
    data = _case2(edit)()
    with pytest.raises(ScenarioError):
        scenario_from_dict(data)
    assert not _validator("scenario").is_valid(data)


def _edited(path: Path, edit: Edit) -> Callable[[], Doc]:
    """A builder of a fresh copy of the scenario at `path` changed by `edit` (built when the case runs)."""

    def build() -> Doc:
        data = _yaml(path)
        edit(data)
        return data

    return build


def _floating(edit: Edit) -> Callable[[], Doc]:
    return _edited(FREE_FLOATING, edit)


def _case2(edit: Edit) -> Callable[[], Doc]:
    return _edited(CASE2, edit)


# What only the loader catches: a schema checks each value's type, shape and bounds on its own, while
# these need several fields at once, the arm's model, geometry or the planner registry's rules (and two
# are of YAML numbers, which a JSON document cannot hold). The schema accepts each of these files.
LOADER_ONLY: dict[str, Callable[[], Doc]] = {
    # counts that depend on the arm
    "start angles, one too few": _case2(_set(("start", "joints"), [0, -90, 180, -90, 0, 90])),
    "link radii, one per link": _case2(_set(("arm", "link_radius"), [0.01, 0.01])),
    "link bodies, one per link": _floating(
        _set(
            ("base", "links"), [{"mass": 1.0, "com": [0, 0, 0], "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}]
        )
    ),
    # relations within one value
    "joint limits min < max": _case2(_set(("arm", "joints", 6, "limits"), [180, -180])),
    "sampling min < max": _case2(_set(("planner", "sampling"), {"min": [1, 1, 1], "max": [0, 2, 2]})),
    "a capsule's ends differ": _case2(
        _add_obstacle({"shape": "capsule", "from": [2, 2, 2], "to": [2, 2, 2], "radius": 0.1})
    ),
    "an orientation in exactly one form": _case2(
        _set(("goal", "orientation"), {"rpy": [0, 0, 0], "quaternion": [1, 0, 0, 0]})
    ),
    "a unit quaternion": _case2(_set(("goal", "orientation"), {"quaternion": [2, 0, 0, 0]})),
    "a symmetric positive definite inertia": _floating(
        _set(("base", "spacecraft", "inertia"), [[1, 2, 0], [0, 1, 0], [0, 0, 1]])
    ),
    # names and numbers of links
    "a link the arm has": _case2(_set(("arm", "allowed_collisions"), [[1, 99]])),
    "a link pair of two links": _case2(_set(("arm", "allowed_collisions"), [[2, 2]])),
    "a mounted link the arm has": _case2(_set(("base", "mounted_links"), [8])),
    # the planner registry's rules
    "a flat key of another planner": _case2(_set(("planner", "joint_step"), 0.5)),
    "no section for the file's own planner": _case2(_set(("planner", "rrt"), {"step": 0.1})),
    "an option of the file's planner": _floating(_set(("planner", "joint_step"), 0.5)),
    "the reaction null space on a free-floating base only": _case2(
        _set(("planner", "reaction_null_space"), True)
    ),
    # geometry of the problem
    "a start free of collisions": _case2(_add_obstacle({"center": [-0.2, 0.7, 0.43], "radius": 0.1})),
    "a body clear of the obstacles": _case2(
        _both(
            _set(("base", "body"), [{"shape": "box", "center": [0, -1, 0], "size": [0.4, 0.4, 0.4]}]),
            _add_obstacle({"center": [0.0, -1.0, 0.25], "radius": 0.1}),
        )
    ),
    "a target within reach": _case2(_set(("goal", "position"), [100.0, 0.0, 0.0])),
    # YAML numbers: an integer written with a decimal point (JSON Schema's integers include 100.0)
    "integers written as integers": _case2(_set(("planner", "max_iterations"), 100.0)),
}


@pytest.mark.parametrize("build", LOADER_ONLY.values(), ids=LOADER_ONLY.keys())
def test_what_only_the_loader_catches(build: Callable[[], Doc]) -> None:
    data = build()
    errors = [f"{e.json_path}: {e.message}" for e in _validator("scenario").iter_errors(data)]
    assert not errors, errors
    with pytest.raises(ScenarioError):
        scenario_from_dict(data)


# ---------------------------------------------------------------------------------------------
# The path schema against plans.

# An orientation the paper arm reaches at the paper's target (tests/test_pose.py).
POSE = {"rpy": [-15, -66, -93]}


@functools.cache
def _plan(kind: str) -> sa.Plan:
    """A small plan of each kind (cached for the module: planning is the slow part)."""
    if kind == "fixed":
        return sa.plan(CASE2, seed=1)
    if kind == "free-floating":
        return sa.plan(FREE_FLOATING, seed=1)
    if kind == "pose":
        data = _yaml(CASE2)
        data["goal"]["orientation"] = POSE
        return sa.plan(scenario_from_dict(data), seed=1)
    if kind == "failed":
        return sa.plan(CASE2, seed=1, max_iterations=1)
    if kind == "failed-free-floating":
        return sa.plan(FREE_FLOATING, seed=1, max_iterations=1)
    if kind == "rrt-star-spline":
        return sa.plan(CASE2, algorithm="rrt-star", seed=1, max_iterations=20, trajectory="spline")
    if kind == "rrt-star-shortcut-spline":  # a straight path after shortcutting: timed as a polyline
        return sa.plan(
            CASE2, algorithm="rrt-star", seed=1, max_iterations=20, shortcut=True, trajectory="spline"
        )
    if kind == "rrt-connect-no-trajectory":
        return sa.plan(CASE2, algorithm="rrt-connect", seed=2, trajectory="none")
    raise KeyError(kind)


PLANS = (
    "fixed",
    "free-floating",
    "pose",
    "failed",
    "failed-free-floating",
    "rrt-star-spline",
    "rrt-star-shortcut-spline",
    "rrt-connect-no-trajectory",
)


def _document(kind: str) -> Doc:
    """The plan's path.json as written (JSON, no NaN or infinity), a fresh copy."""
    doc = json.loads(json.dumps(_plan(kind).document, allow_nan=False))
    assert isinstance(doc, dict)
    return doc


@pytest.mark.parametrize("kind", PLANS)
def test_every_kind_of_plan_validates(kind: str, tmp_path: Path) -> None:
    doc = _document(kind)
    errors = [f"{e.json_path}: {e.message}" for e in _validator("path").iter_errors(doc)]
    assert not errors, errors
    sa.write_outputs(_plan(kind), tmp_path, figures=False)
    check_path_documents(tmp_path)  # the written file, as every test's are after it passes


def test_a_run_without_goal_configurations_validates() -> None:
    """status invalid_goal (a joint-space planner found no collision-free IK solution of the target), made
    from a one-iteration run: no path, no verification, an empty list of goal configurations."""
    run = _plan("rrt-connect-no-trajectory")
    result = dataclasses.replace(
        run.result,
        status=Status.INVALID_GOAL,
        goal_configurations=np.empty((0, run.problem.chain.n_joints)),
        path=np.empty(0, dtype=np.int64),
        first_solution_iteration=None,
    )
    found = result.found_path(run.problem)
    doc = path_document(run.loaded, run.problem, run.options, run.seed, result, found, None, 0.0)
    doc = json.loads(json.dumps(doc, allow_nan=False))
    assert doc["status"] == "invalid_goal" and doc["planner"]["goal_configurations_deg"] == []
    errors = [f"{e.json_path}: {e.message}" for e in _validator("path").iter_errors(doc)]
    assert not errors, errors


def test_the_plans_cover_what_they_are_for() -> None:
    fixed, floating, pose, failed = (_document(k) for k in ("fixed", "free-floating", "pose", "failed"))
    assert fixed["success"] and fixed["planner"]["base"] == "fixed" and "base" not in fixed["path"][0]
    assert floating["success"] and floating["planner"]["base"] == "free-floating"
    assert floating["stats"]["base"] is not None and "base" in floating["path"][0]
    assert pose["stats"]["final_angle_deg"] is not None and fixed["stats"]["final_angle_deg"] is None
    assert not failed["success"] and failed["path"] == [] and "trajectory" not in failed
    star = _document("rrt-star-shortcut-spline")
    assert star["stats"]["warm_start"] is not None and star["stats"]["shortcut"] is not None
    assert "shortcut_s" in star["timing"] and star["trajectory"]["requested_mode"] == "spline"
    assert star["trajectory"]["note"] and _document("rrt-star-spline")["trajectory"]["mode"] == "spline"
    assert _document("rrt-connect-no-trajectory")["trajectory"] is None


def test_each_planners_declared_path_json_keys_are_those_it_writes() -> None:
    from spacearm_cli.core.planning.options import SHARED_SETTINGS_KEYS
    from tests.reference import paper_problem

    shared = set(SHARED_SETTINGS_KEYS)
    for name, spec in PLANNERS.items():
        written = set(spec.options().settings(paper_problem()))
        assert written - shared == set(spec.settings_keys), name
        assert written & shared <= set(spec.shared_keys), name


# (the plan, the edit, where in the document the schema must object)
CORRUPTIONS: dict[str, tuple[str, Edit, tuple[str | int, ...]]] = {
    "a string for an integer": ("fixed", _set(("stats", "iterations"), "12"), ("stats", "iterations")),
    "a string for a boolean": ("fixed", _set(("success",), "true"), ("success",)),
    "null for a number": ("fixed", _set(("stats", "best_distance_m"), None), ("stats", "best_distance_m")),
    "a missing key": ("fixed", _delete(("stats", "tree_nodes")), ("stats",)),
    "a missing block": ("fixed", _delete(("timing",)), ()),
    "an extra key in the planner block": ("fixed", _set(("planner", "prm_radius"), 1.0), ("planner",)),
    "an extra key in a node": ("fixed", _set(("path", 0, "velocity"), [0.0]), ("path", 0)),
    "an extra top-level key": ("fixed", _set(("comment",), "hand-edited"), ()),
    "an end-effector of two numbers": ("fixed", _set(("path", 0, "end_effector"), [0.0, 1.0]), ("path", 0)),
    "a quaternion of three numbers": (
        "free-floating",
        _set(("path", 1, "base", "quat_wxyz"), [1.0, 0.0, 0.0]),
        ("path", 1, "base", "quat_wxyz"),
    ),
    "an unknown status": ("fixed", _set(("status",), "solved"), ("status",)),
    "an unknown algorithm": ("fixed", _set(("planner", "algorithm"), "prm"), ("planner", "algorithm")),
    "an unknown base": ("fixed", _set(("planner", "base"), "floating"), ("planner", "base")),
    "a reason beside a verified path": ("fixed", _set(("reason",), "none"), ("reason",)),
    "another planner's setting": ("fixed", _set(("planner", "goal_configurations"), 4), ("planner",)),
    "a joint step for the rrt": ("fixed", _set(("planner", "joint_step_rad"), 1.0), ("planner",)),
    "a base pose on a fixed base": (
        "fixed",
        _set(
            ("path", 0, "base"),
            {"quat_wxyz": [1, 0, 0, 0], "position_m": [0, 0, 0], "roll_pitch_yaw_deg": [0, 0, 0]},
        ),
        ("path", 0),
    ),
    "a node without its base pose": ("free-floating", _delete(("path", 0, "base")), ("path", 0)),
    "a trajectory without a path": ("failed", _set(("trajectory",), None), ()),
    "a path without a verification": ("fixed", _set(("verification",), None), ("verification",)),
    "a wrong trajectory file": ("fixed", _set(("trajectory", "file"), "t.csv"), ("trajectory", "file")),
    "a sha256 that is not one": ("fixed", _set(("scenario", "sha256"), "abc"), ("scenario", "sha256")),
}


@pytest.mark.parametrize(("kind", "edit", "where"), CORRUPTIONS.values(), ids=CORRUPTIONS.keys())
def test_corrupted_documents_do_not_validate(kind: str, edit: Edit, where: tuple[str | int, ...]) -> None:
    doc = _document(kind)
    edit(doc)
    errors = list(_validator("path").iter_errors(doc))
    assert errors, "the corrupted document validates"
    paths = [tuple(e.absolute_path) for e in _with_context(errors)]
    assert any(p[: len(where)] == where for p in paths), paths


def _with_context(errors: list[ValidationError]) -> list[ValidationError]:
    """The errors and, recursively, those of the alternatives of an anyOf they hold."""
    return [e for error in errors for e in (error, *_with_context(list(error.context or [])))]


def test_the_test_suites_check_fails_a_bad_path_json(tmp_path: Path, request: pytest.FixtureRequest) -> None:
    """The conftest check that runs after every test: it looks into the test's folder, and fails with the
    file, the place and the validator's message."""
    assert written_roots(request.node) == [tmp_path]  # not the whole session's folders
    bad = _document("failed")
    del bad["stats"]["iterations"]
    target = tmp_path / "run" / "path.json"
    target.parent.mkdir()
    target.write_text(json.dumps(bad))
    try:
        with pytest.raises(pytest.fail.Exception, match=r"path\.json does not match .*iterations"):
            check_path_documents(tmp_path)
    finally:
        target.unlink()


def test_a_module_fixtures_folders_are_checked_too(
    tmp_path_factory: pytest.TempPathFactory, request: pytest.FixtureRequest
) -> None:
    assert tmp_path_factory.getbasetemp() in written_roots(request.node)
