"""Planner options in scenario files, on the command line and in the API: a planner takes only its own keys
(flat for the file's `planner.algorithm`, a section named after it otherwise), `--algorithm` picks that
section, RRT*'s goal bias is used, figure titles name the planner and only its own parameters, and the
generated `planner:` schema and the CLI agree with the planner registry."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path
from typing import Any

import matplotlib.axes
import pytest
import typer
import yaml
from typer.testing import CliRunner

from spacearm_cli import api
from spacearm_cli.cli import app
from spacearm_cli.core.errors import OptionError
from spacearm_cli.core.planning.options import PlannerOptions
from spacearm_cli.core.planning.registry import PLANNERS
from spacearm_cli.core.planning.rrt.kernel import RRTOptions
from spacearm_cli.core.planning.rrt_connect.kernel import RRTConnectOptions
from spacearm_cli.scenario.planner_block import Planner, section_field
from spacearm_cli.scenario.schema import Scenario

ROOT = Path(__file__).resolve().parent.parent
CASE2 = ROOT / "scenarios" / "xie2020_case2.yaml"
runner = CliRunner()

# Case 2's own planner block: the paper's RRT settings.
CASE2_PLANNER = {"algorithm": "rrt", "step": 0.2, "goal_bias": 0.01, "max_iterations": 20000, "seed": 1}


def _scenario(tmp_path: Path, planner: dict[str, Any]) -> Path:
    """Case 2 with `planner` as its whole `planner:` block."""
    data = yaml.safe_load(CASE2.read_text())
    data["planner"] = planner
    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _error_line(result: Any) -> str:
    """The one line a user error prints (exit code 2, no traceback)."""
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    (line,) = [ln for ln in result.stderr.splitlines() if ln.strip()]
    return line


def _invoke(command: str, scenario: Path, out: Path, *args: str) -> Any:
    """`spacearm validate FILE` or `spacearm plan FILE --out OUT --no-plots --trajectory none ARGS`."""
    if command == "validate":
        return runner.invoke(app, ["validate", str(scenario), *args])
    return runner.invoke(
        app, ["plan", str(scenario), "--out", str(out), "--no-plots", "--trajectory", "none", *args]
    )


def _planned(scenario: Path, out: Path, *args: str) -> dict[str, Any]:
    """path.json of a successful `spacearm plan` of `scenario` with `args`."""
    result = _invoke("plan", scenario, out, *args)
    assert result.exit_code == 0, result.output
    return json.loads((out / "path.json").read_text())


def _has(block: dict[str, Any], **expected: Any) -> None:
    """Assert that path.json's `block` holds `expected` (keys as in path.json)."""
    assert {key: block[key] for key in expected} == expected


# ---------------------------------------------------------------------------------------------
# A key of another planner, a bad section, a flag the planner does not take: one line, exit 2.

FOREIGN_KEYS = [
    ("rrt", "joint_step", 0.3, "rrt-connect"),
    ("rrt-star", "step", 0.3, "rrt"),
    ("rrt-connect", "goal_bias", 0.1, "rrt"),
    ("rrt-connect", "warm_start", False, "rrt-star"),
]


@pytest.mark.parametrize("command", ["validate", "plan"])
@pytest.mark.parametrize(("algorithm", "key", "value", "owner"), FOREIGN_KEYS)
def test_a_flat_key_of_another_planner_is_bad_input(
    tmp_path: Path, command: str, algorithm: str, key: str, value: Any, owner: str
) -> None:
    path = _scenario(tmp_path, {"algorithm": algorithm, "seed": 1, key: value})
    out = tmp_path / "out"
    message = _error_line(_invoke(command, path, out))
    assert message.startswith(f"error: {path}:")
    assert f": planner.{key}: {algorithm} does not use {key} (its own options: " in message
    assert f"planner: {{{owner}: {{{key}: ...}}}}" in message  # where it belongs
    assert not out.exists()


SECTION_ERRORS = [
    ({"rrt-star": {"goal_bias": 2}}, "planner.rrt-star.goal_bias", "less than or equal to 1"),
    ({"rrt-connect": {"joint_step": 0}}, "planner.rrt-connect.joint_step", "greater than or equal to 0.001"),
    ({"rrt-connect": {"goal_configurations": 65}}, "planner.rrt-connect.goal_configurations", "64"),
    ({"rrt-star": {"step": 0.3}}, "planner.rrt-star.step", "unknown field (allowed here: max_iterations"),
    ({"rrt-star": {"shortcut": True}}, "planner.rrt-star.shortcut", "unknown field"),  # common keys: flat
    ({"rrt": {"step": 0.3}}, "planner.rrt", "rrt is the file's planner.algorithm"),
]


@pytest.mark.parametrize("command", ["validate", "plan"])
@pytest.mark.parametrize(("section", "field", "fragment"), SECTION_ERRORS)
def test_an_error_in_a_planner_section_is_bad_input(
    tmp_path: Path, command: str, section: dict[str, Any], field: str, fragment: str
) -> None:
    path = _scenario(tmp_path, {**CASE2_PLANNER, **section})
    out = tmp_path / "out"
    message = _error_line(_invoke(command, path, out))
    assert f": {field}: " in message and fragment in message
    assert not out.exists()


@pytest.mark.parametrize(
    ("algorithm", "flags", "flag"),
    [
        ("rrt-connect", ["--goal-bias", "0.1"], "--goal-bias"),
        ("rrt-star", ["--no-goal-connect"], "--goal-connect"),
        ("rrt-connect", ["--reaction-null-space"], "--reaction-null-space"),
    ],
)
def test_a_flag_the_chosen_planner_does_not_take_is_bad_input(
    tmp_path: Path, algorithm: str, flags: list[str], flag: str
) -> None:
    out = tmp_path / "out"
    message = _error_line(_invoke("plan", CASE2, out, "--algorithm", algorithm, *flags))
    assert f": {flag}: not an option of {algorithm} (its own options: " in message
    assert not out.exists()


def test_the_api_refuses_an_option_the_planner_does_not_take() -> None:
    with pytest.raises(OptionError, match="not an option of rrt-connect") as info:
        api.plan(CASE2, algorithm="rrt-connect", goal_bias=0.1)
    assert (info.value.planner, info.value.option) == ("rrt-connect", "goal_bias")


# ---------------------------------------------------------------------------------------------
# Which options a plan runs with: flat keys for the file's planner, sections for the others.


def test_algorithm_takes_its_section_and_not_the_files_planner_keys(tmp_path: Path) -> None:
    section = {"goal_bias": 0.3, "joint_step": 0.4, "max_iterations": 150}
    path = _scenario(tmp_path, {**CASE2_PLANNER, "shortcut": True, "rrt-star": section})
    star = _planned(path, tmp_path / "star", "--algorithm", "rrt-star")["planner"]
    # rrt's step stays rrt's; shortcut is common to every planner.
    _has(star, algorithm="rrt-star", goal_bias=0.3, joint_step_rad=0.4, max_iterations=150)
    _has(star, step=None, shortcut=True)
    # A flag overrides the section.
    capped = _planned(path, tmp_path / "capped", "--algorithm", "rrt-star", "--max-iterations", "120")
    _has(capped["planner"], max_iterations=120, goal_bias=0.3)
    assert capped["stats"]["iterations"] == 120
    # A planner without a section runs with its own defaults, not the file's rrt values.
    connect = _planned(path, tmp_path / "connect", "--algorithm", "rrt-connect")["planner"]
    defaults = RRTConnectOptions()
    assert defaults.joint_step == 1.0  # not rrt-star's section value
    _has(connect, joint_step_rad=defaults.joint_step, max_iterations=defaults.max_iterations)
    _has(connect, goal_bias=None, step=None, shortcut=True)
    # Without --algorithm the file's own planner takes its flat keys, and no section.
    rrt = _planned(path, tmp_path / "rrt")["planner"]
    _has(rrt, algorithm="rrt", step=0.2, goal_bias=0.01, max_iterations=20000, joint_step_rad=None)


def test_flat_keys_belong_to_the_files_planner_only(tmp_path: Path) -> None:
    flat = {"goal_bias": 0.3, "joint_step": 0.4, "max_iterations": 100}
    path = _scenario(tmp_path, {"algorithm": "rrt-star", "seed": 1, **flat})
    star = _planned(path, tmp_path / "star")["planner"]
    _has(star, algorithm="rrt-star", goal_bias=0.3, joint_step_rad=0.4, max_iterations=100)
    rrt = _planned(path, tmp_path / "rrt", "--algorithm", "rrt")["planner"]
    defaults = RRTOptions()
    _has(rrt, goal_bias=defaults.goal_bias, max_iterations=defaults.max_iterations, joint_step_rad=None)


def test_rrt_star_uses_its_goal_bias(tmp_path: Path) -> None:
    """p = 0 never draws a goal configuration, p = 1 draws one whenever some goal is not in the tree: the
    same seed grows another tree. A section and the flag give the same run."""
    cold = {"max_iterations": 300, "warm_start": False}
    path = _scenario(tmp_path, {**CASE2_PLANNER, "rrt-star": {**cold, "goal_bias": 1.0}})
    runs = {
        bias: _planned(path, tmp_path / f"p{bias}", "--algorithm", "rrt-star", "--goal-bias", bias)
        for bias in ("0", "1")
    }
    section = _planned(path, tmp_path / "section", "--algorithm", "rrt-star")

    def tree(doc: dict[str, Any]) -> tuple[Any, ...]:
        s = doc["stats"]
        return s["tree_nodes"], s["edge_check_steps"], s["rejected"], doc["tree"]["end_effector"]

    assert [runs[b]["planner"]["goal_bias"] for b in ("0", "1")] == [0.0, 1.0]
    assert section["planner"]["goal_bias"] == 1.0
    assert tree(runs["0"]) != tree(runs["1"])
    assert tree(section) == tree(runs["1"])


# ---------------------------------------------------------------------------------------------
# Figure titles: the planner and its own parameters.

# The symbols titles use, and the options they show.
TITLE_SYMBOLS = {"p_goal": "goal_bias", "η": "joint_step", "u": "step"}


@pytest.mark.parametrize("name", list(PLANNERS))
def test_title_names_the_planner_and_only_its_own_parameters(name: str) -> None:
    options = PLANNERS[name].options()
    planner, *parameters = options.title().split(", ")
    assert planner == name
    for parameter in parameters:
        m = re.fullmatch(r"(\S+) = (\S+)( rad| m)?", parameter)
        assert m, parameter
        option = TITLE_SYMBOLS[m.group(1)]
        assert option in options.own_names(), f"{name}'s title shows {option}, not an option of {name}"
        assert m.group(2) == f"{getattr(options, option):g}"
        changed = dataclasses.replace(options, **{option: 0.37})  # type: ignore[arg-type]
        assert f"{m.group(1)} = 0.37" in changed.title()


def test_titles_differ_between_planners() -> None:
    titles = [spec.options().title() for spec in PLANNERS.values()]
    assert len(set(titles)) == len(titles)


def test_plan_figures_are_titled_with_the_planner_and_its_parameters(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    titles: list[str] = []
    set_title = matplotlib.axes.Axes.set_title

    def recording(self: matplotlib.axes.Axes, label: str, *args: Any, **kwargs: Any) -> Any:
        titles.append(label)
        return set_title(self, label, *args, **kwargs)

    monkeypatch.setattr(matplotlib.axes.Axes, "set_title", recording)
    run = api.plan(CASE2, algorithm="rrt-star", max_iterations=100, goal_bias=0.2)
    assert run.options.title() == "rrt-star, p_goal = 0.2, η = 0.5 rad"
    written = api.write_outputs(run, tmp_path)
    assert {p.name for p in written} >= {"tree.png", "arm_path.png", "joint_angles.png", "trajectory.png"}
    label = "xie2020-case2 (rrt-star, p_goal = 0.2, η = 0.5 rad): "
    assert len(titles) >= 5 and all(t.startswith(label) for t in titles), titles


# ---------------------------------------------------------------------------------------------
# The registry, the generated `planner:` schema and the command line agree.

SCHEMA = Scenario.model_json_schema()
PLANNER_SCHEMA = SCHEMA["$defs"]["Planner"]["properties"]


def _section_schema(name: str) -> dict[str, Any]:
    """The JSON schema properties of planner `name`'s section."""
    (ref,) = [t["$ref"] for t in PLANNER_SCHEMA[name]["anyOf"] if "$ref" in t]
    return SCHEMA["$defs"][ref.rsplit("/", 1)[1]]["properties"]


def _fields(options: type[PlannerOptions]) -> list[dataclasses.Field[Any]]:
    """The option fields of an options class, in declaration order."""
    return list(dataclasses.fields(options))


def _states_default(description: str, f: dataclasses.Field[Any]) -> bool:
    """Whether a schema description is option `f`'s documentation ending in "; default X" with its
    dataclass default X (an option without a default, None, is described by its documentation alone)."""
    unit = f" [{f.metadata['unit']}]" if f.metadata["unit"] else ""
    stated = "" if f.default is None else f"; default {f.default!r}"
    return description == f"{f.metadata['doc']}{unit}{stated}"


def _json_bounds(prop: dict[str, Any]) -> dict[str, Any]:
    """The bounds of an optional number in the JSON schema, named as `option` names them (gt, ge, le)."""
    (typed,) = [t for t in prop["anyOf"] if t.get("type") != "null"]
    names = {"exclusiveMinimum": "gt", "minimum": "ge", "maximum": "le"}
    return {names[k]: v for k, v in typed.items() if k in names}


@pytest.mark.parametrize("name", list(PLANNERS))
def test_every_file_option_is_in_the_planner_schema_and_its_section(name: str) -> None:
    options = PLANNERS[name].options
    section = _section_schema(name)
    assert Planner.model_fields[section_field(name)].alias == name
    for f in _fields(options):
        in_file = f.metadata["in_file"]
        assert (f.name in PLANNER_SCHEMA) == in_file, f.name
        own = f.name not in PlannerOptions.COMMON
        assert (f.name in section) == (in_file and own), f.name  # a common key is written flat only
    in_file = {f.name for f in _fields(options) if f.metadata["in_file"]}
    assert list(section) == [n for n in options.own_names() if n in in_file]  # in declaration order


@pytest.mark.parametrize("name", list(PLANNERS))
def test_section_descriptions_state_the_planners_defaults_and_bounds(name: str) -> None:
    section = _section_schema(name)
    for f in _fields(PLANNERS[name].options):
        if f.name not in section:
            continue
        assert _states_default(section[f.name]["description"], f), (f.name, section[f.name]["description"])
        if f.metadata["choices"] or isinstance(f.default, bool) or f.name == "sampling":
            continue
        bounds = {k: f.metadata[k] for k in ("gt", "ge", "le") if f.metadata[k] is not None}
        assert _json_bounds(section[f.name]) == bounds, f.name


def test_common_keys_have_one_default_for_every_planner() -> None:
    """A common key is written once, flat: its documented default must be every planner's."""
    base = {f.name: f for f in _fields(PlannerOptions)}
    for name, spec in PLANNERS.items():
        for f in _fields(spec.options):
            if f.name in PlannerOptions.COMMON and f.metadata["in_file"]:
                assert f.default == base[f.name].default, (name, f.name)
                assert _states_default(PLANNER_SCHEMA[f.name]["description"], f), (name, f.name)


@pytest.mark.parametrize("name", list(PLANNERS))
def test_flat_key_descriptions_state_the_planners_defaults(name: str) -> None:
    """With `planner.algorithm: NAME`, the flat keys are NAME's options: their description states its
    default (each planner's, for a key several planners take)."""
    for f in _fields(PLANNERS[name].options):
        if f.name in PLANNER_SCHEMA and f.name not in PlannerOptions.COMMON:
            description = PLANNER_SCHEMA[f.name]["description"]
            owners = [n for n, spec in PLANNERS.items() if f.name in spec.options.own_names()]
            if len(owners) == 1:
                assert _states_default(description, f), (f.name, description)
            else:  # one documentation, then every owner's default
                assert f"{name} {f.default!r}" in description.split("; default: ")[1].split(", "), description


def test_the_schema_and_the_command_line_offer_the_registered_planners(tmp_path: Path) -> None:
    assert PLANNER_SCHEMA["algorithm"]["enum"] == list(PLANNERS)
    for args in (
        ["plan", str(CASE2), "--algorithm", "prm"],
        ["compare", str(CASE2), "--algorithms", "rrt,prm"],
        ["batch", str(CASE2), "--algorithms", "prm"],
    ):
        result = runner.invoke(app, [*args, "--out", str(tmp_path / "x")])
        assert result.exit_code == 2
        text = " ".join(re.sub(r"[│╭╮╰╯─]", " ", result.stderr).split())
        m = re.search(r"expected values from (.+?), got", text)
        assert m and m.group(1).split(", ") == list(PLANNERS), text
    for name in PLANNERS:  # and each is accepted: the plan runs (found or not), it is not bad input
        result = _invoke("plan", CASE2, tmp_path / name, "--algorithm", name, "--max-iterations", "5")
        assert result.exit_code in (0, 1), result.output
        assert json.loads((tmp_path / name / "path.json").read_text())["planner"]["algorithm"] == name
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("name", list(PLANNERS))
def test_every_compare_axis_is_an_option_a_flag_and_a_record_column(name: str) -> None:
    # compare varies an axis through the flag of its name and reports it in a RunRecord column, so a
    # planner declaring an axis that is none of these fails here, not in a user's compare run.
    from spacearm_cli.report.records import RunRecord

    spec = PLANNERS[name]
    flags = {o for p in typer.main.get_command(app).commands["compare"].params for o in p.opts}
    columns = {f.name for f in dataclasses.fields(RunRecord)}
    for axis in spec.compare_axes:
        assert axis in {f.name for f in dataclasses.fields(spec.options)}
        assert "--" + axis.replace("_", "-") in flags, axis
        assert axis in columns, axis
