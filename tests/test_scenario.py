"""Scenario files: the shipped ones load and reproduce the paper's numbers; every bad-input case of
the scenario format (docs/scenario-format.md) gives one line naming the file, the field and its line,
exit code 2, and writes nothing."""

from __future__ import annotations

import functools
import re
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from spacearm_cli.cli import app
from spacearm_cli.errors import ScenarioError
from spacearm_cli.scenario import load_scenario, packaged_scenario
from tests.reference import PAPER_DH, PAPER_EE, PAPER_OBSTACLES, PAPER_Q_START

ROOT = Path(__file__).resolve().parent.parent
CASE2 = ROOT / "scenarios" / "xie2020_case2.yaml"
runner = CliRunner()


@pytest.mark.parametrize("name", ["xie2020_case1.yaml", "xie2020_case2.yaml"])
def test_paper_scenarios_hold_table_1(name: str) -> None:
    loaded = load_scenario(ROOT / "scenarios" / name)
    problem = loaded.to_problem()
    np.testing.assert_allclose(problem.chain.dh, PAPER_DH, atol=1e-15)
    np.testing.assert_allclose(problem.chain.ee, PAPER_EE, atol=1e-15)
    np.testing.assert_allclose(problem.q_start, PAPER_Q_START, atol=1e-15)
    np.testing.assert_allclose(problem.obstacles.spheres, PAPER_OBSTACLES)
    np.testing.assert_allclose(problem.chain.end_effector(problem.q_start), [-0.86, 1.81, 0.83], atol=1e-9)
    assert loaded.scenario.planner.goal_bias == (0.0 if "case1" in name else 0.01)
    np.testing.assert_allclose(problem.chain.limits[6], np.radians([-180, 180]))
    assert np.all(np.isinf(problem.chain.limits[:6]))


def test_packaged_default_scenario_is_case2() -> None:
    assert load_scenario(packaged_scenario()).scenario.name == "xie2020-case2"


def _edit(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


BASE = CASE2.read_text()


def _obstacle(text: str, shape: str) -> str:
    """`text` with one more obstacle, `shape` (a YAML flow mapping), after the paper's three."""
    return _edit(
        text,
        "  - {center: [-0.5, 1.5, 0.3], radius: 0.1}\n",
        f"  - {{center: [-0.5, 1.5, 0.3], radius: 0.1}}\n  - {shape}\n",
    )


# (id, edit of the Case 2 text, expected field in the message, fragment of the message, line or None)
BAD: list[tuple[str, Callable[[str], str], str, str, int | None]] = [
    ("not-yaml", lambda t: t + "\narm: [unclosed\n", "", "not valid YAML", None),
    ("not-a-mapping", lambda t: "- 1\n- 2\n", "", "mapping", 1),
    ("binary", lambda t: "\udcff", "", "not a text file", None),
    (
        "unknown-top",
        lambda t: t + "colour: red\n",
        "colour",
        "unknown field (allowed here: schema_version",
        None,
    ),
    (
        "unknown-nested",
        lambda t: _edit(t, "{a: 0.38, alpha: 0,", "{a: 0.38, b: 1, alpha: 0,"),
        "arm.joints[3].b",
        "allowed here: a, alpha, d, theta, limits",
        None,
    ),
    (
        "missing",
        lambda t: re.sub(r"goal:\n  position: .*\n  tolerance: .*\n", "", t),
        "goal",
        "missing",
        None,
    ),
    (
        "missing-nested",
        lambda t: _edit(t, "{center: [0.4, 1.0, -0.4], radius: 0.1}", "{center: [0.4, 1.0, -0.4]}"),
        "obstacles[1].radius",
        "missing",
        None,
    ),
    ("wrong-type", lambda t: _edit(t, "step: 0.2", "step: fast"), "planner.step", "valid number", None),
    ("quoted-number", lambda t: _edit(t, "step: 0.2", 'step: "0.2"'), "planner.step", "valid number", None),
    (
        "wrong-type-list",
        lambda t: _edit(t, "position: [-0.26, 0.28, 0.72]", "position: here"),
        "goal.position",
        "valid list",
        None,
    ),
    (
        "vector-length",
        lambda t: _edit(t, "position: [-0.26, 0.28, 0.72]", "position: [-0.26, 0.28]"),
        "goal.position",
        "at least 3",
        None,
    ),
    ("nan", lambda t: _edit(t, "step: 0.2", "step: .nan"), "planner.step", "finite", None),
    (
        "inf",
        lambda t: _edit(t, "[0.4, 1.0, -0.4]", "[0.4, .inf, -0.4]"),
        "obstacles[1].center[1]",
        "finite",
        None,
    ),
    (
        "zero-radius",
        lambda t: _edit(t, "[0.4, 1.0, -0.4], radius: 0.1", "[0.4, 1.0, -0.4], radius: 0"),
        "obstacles[1].radius",
        "greater than 0",
        None,
    ),
    (
        "negative-link-radius",
        lambda t: _edit(t, "link_radius: 0.01", "link_radius: -0.01"),
        "arm.link_radius",
        "greater than 0",
        None,
    ),
    (
        "radii-count",
        lambda t: _edit(t, "link_radius: 0.01", "link_radius: [0.01, 0.01]"),
        "arm.link_radius",
        "expected 7 radii",
        None,
    ),
    ("zero-step", lambda t: _edit(t, "step: 0.2", "step: 0"), "planner.step", "greater than 0", None),
    (
        "p-goal-high",
        lambda t: _edit(t, "goal_bias: 0.01", "goal_bias: 1.5"),
        "planner.goal_bias",
        "less than or equal to 1",
        None,
    ),
    (
        "p-goal-low",
        lambda t: _edit(t, "goal_bias: 0.01", "goal_bias: -0.1"),
        "planner.goal_bias",
        "greater than or equal to 0",
        None,
    ),
    (
        "start-count",
        lambda t: _edit(t, "[0, -90, 180, -90, 0, 90, 90]", "[0, -90, 180, -90, 0, 90]"),
        "start.joints",
        "expected 7 angles (one per joint), got 6",
        None,
    ),
    (
        "start-outside-limits",
        lambda t: _edit(t, "[0, -90, 180, -90, 0, 90, 90]", "[0, -90, 180, -90, 0, 90, 190]"),
        "start.joints[6]",
        "joint 7 starts at 190 deg, outside its limits [-180, 180] deg",
        None,
    ),
    (
        "limits-order",
        lambda t: _edit(t, "limits: [-180, 180]", "limits: [180, -180]"),
        "arm.joints[6]",
        "min < max",
        None,
    ),
    (
        "start-collides",
        lambda t: _edit(
            t, "{center: [-0.5, 1.5, 0.3], radius: 0.1}", "{center: [-0.6, 1.51, 0.43], radius: 0.1}"
        ),
        "start.joints",
        "start configuration collides: link 5 with obstacle 3, penetration 0.1100 m",
        None,
    ),
    (
        "start-within-margin",
        lambda t: _edit(
            t, "{center: [-0.5, 1.5, 0.3], radius: 0.1}", "{center: [-0.5, 1.5, 0.3204], radius: 0.1}"
        ),
        "start.joints",
        "within planner.clearance_margin",
        None,
    ),
    (
        "margin-zero",
        lambda t: _edit(t, "max_iterations: 20000", "max_iterations: 20000\n  clearance_margin: 0"),
        "planner.clearance_margin",
        "greater than 0",
        None,
    ),
    (
        "target-in-obstacle",
        lambda t: _edit(
            t, "{center: [-0.2, 0.6, 0.0], radius: 0.1}", "{center: [-0.25, 0.3, 0.7], radius: 0.1}"
        ),
        "goal.position",
        "target lies inside obstacle 1",
        None,
    ),
    (
        "target-out-of-reach",
        lambda t: _edit(t, "position: [-0.26, 0.28, 0.72]", "position: [3.0, 0.7, 0.0]"),
        "goal.position",
        "target out of reach: 3.000 m from joint 1, but the links add up to only 2.800 m",
        None,
    ),
    (
        "empty-arm",
        lambda t: re.sub(r"  joints:  .*?\n  end_effector", "  joints: []\n  end_effector", t, flags=re.S),
        "arm.joints",
        "the arm has no joints",
        None,
    ),
    ("duplicate-key", lambda t: t + "name: again\n", "name", "duplicate key", None),
    (
        "schema-version",
        lambda t: _edit(t, "schema_version: 1", "schema_version: 2"),
        "schema_version",
        "unsupported schema_version 2",
        13,
    ),
    (
        "bool-as-number",
        lambda t: _edit(t, "tolerance: 0.02", "tolerance: true"),
        "goal.tolerance",
        "valid number",
        None,
    ),
    *[
        (f"shape-{case}", functools.partial(_obstacle, shape=shape), field, fragment, None)
        for case, shape, field, fragment in [
            ("unknown", "{shape: cone, center: [2, 2, 2], radius: 0.1}", "obstacles[3]", "unknown shape"),
            (
                "zero-size",
                "{shape: box, center: [2, 2, 2], size: [0.1, 0, 0.1]}",
                "obstacles[3].size[1]",
                "greater than 0",
            ),
            (
                "negative-size",
                "{shape: box, center: [2, 2, 2], size: [-1, 1, 1]}",
                "obstacles[3].size[0]",
                "greater than 0",
            ),
            (
                "size-length",
                "{shape: box, center: [2, 2, 2], size: [1, 1]}",
                "obstacles[3].size",
                "at least 3",
            ),
            (
                "rpy-length",
                "{shape: box, center: [2, 2, 2], size: [1, 1, 1], rpy: [0, 0]}",
                "obstacles[3].rpy",
                "at least 3",
            ),
            (
                "inf-size",
                "{shape: box, center: [2, 2, 2], size: [1, .inf, 1]}",
                "obstacles[3].size[1]",
                "finite",
            ),
            (
                "capsule-point",
                "{shape: capsule, from: [2, 2, 2], to: [2, 2, 2], radius: 0.1}",
                "obstacles[3]",
                "from and to must differ",
            ),
            (
                "capsule-radius",
                "{shape: capsule, from: [2, 2, 2], to: [3, 2, 2], radius: -1}",
                "obstacles[3].radius",
                "greater than 0",
            ),
            (
                "target-in-box",
                "{shape: box, center: [-0.26, 0.28, 0.72], size: [0.1, 0.1, 0.1]}",
                "goal.position",
                "target lies inside obstacle 4",
            ),
            (
                "target-in-capsule",
                "{shape: capsule, from: [-0.3, 0.28, 0.72], to: [-0.2, 0.28, 0.72], radius: 0.05}",
                "goal.position",
                "target lies inside obstacle 4",
            ),
            (
                "start-touches-box",
                "{shape: box, center: [-0.43, 1.3, 0.43], size: [0.1, 0.1, 0.1]}",
                "start.joints",
                "link 4 with obstacle 4",
            ),
        ]
    ],
    (
        "allowed-link-range",
        lambda t: _edit(t, "  link_radius: 0.01", "  allowed_collisions: [[2, 9]]\n  link_radius: 0.01"),
        "arm.allowed_collisions[0][1]",
        "no link 9: the arm has 7 links",
        None,
    ),
    (
        "mounted-link-range",
        lambda t: _edit(t, "  type: fixed ", "  mounted_links: [8]\n  type: fixed "),
        "base.mounted_links[0]",
        "no link 8",
        None,
    ),
    (
        "start-touches-body",
        lambda t: _edit(
            t,
            "  type: fixed ",
            "  body: [{shape: box, center: [-0.2, 0.7, 0.43], size: [0.1, 0.1, 0.1]}]\n  type: fixed ",
        ),
        "start.joints",
        "start configuration touches the spacecraft's body: link 2 with body shape 1",
        None,
    ),
    (
        "target-in-body",
        lambda t: _edit(
            t,
            "  type: fixed ",
            "  body: [{shape: sphere, center: [-0.26, 0.28, 0.72], radius: 0.05}]\n  type: fixed ",
        ),
        "goal.position",
        "target lies inside the spacecraft's body shape 1",
        None,
    ),
    (
        "start-self-collision",
        lambda t: re.sub(
            r"obstacles: .*?\nplanner:",
            "obstacles: []\nplanner:",
            _edit(t, "link_radius: 0.01 ", "link_radius: [0.01, 0.2, 0.01, 0.2, 0.01, 0.01, 0.01] "),
            flags=re.S,
        ),
        "start.joints",
        "start configuration collides with itself: link 2 and link 4 overlap by 0.0200 m",
        None,
    ),
]


def line_of(text: str, needle: str) -> int:
    for i, line in enumerate(text.splitlines(), start=1):
        if needle in line:
            return i
    raise AssertionError(needle)


@pytest.mark.parametrize("command", ["validate", "show", "plan"])
@pytest.mark.parametrize(("case", "edit", "field", "fragment", "line"), BAD, ids=[b[0] for b in BAD])
def test_bad_input_one_line_exit_2_nothing_written(
    tmp_path: Path,
    command: str,
    case: str,
    edit: Callable[[str], str],
    field: str,
    fragment: str,
    line: int | None,
) -> None:
    path = tmp_path / "bad.yaml"
    text = edit(BASE)
    if case == "binary":
        path.write_bytes(b"\xff\xfe\x00garbage")
    else:
        path.write_text(text)
    out_dir = tmp_path / "out"
    outputs = {"validate": [], "show": ["--out", str(out_dir / "scene.png")], "plan": ["--out", str(out_dir)]}
    args = [command, str(path), *outputs[command]]
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, lines
    message = lines[0]
    assert "Traceback" not in result.output
    assert message.startswith(f"error: {path}")
    assert fragment in message
    if field:
        assert f": {field}: " in message
    if line is not None:
        assert message.startswith(f"error: {path}:{line}: ")
    assert not out_dir.exists()


def test_error_names_the_yaml_line_of_the_field(tmp_path: Path) -> None:
    text = _edit(BASE, "step: 0.2", "step: -1")
    path = tmp_path / "s.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.line == line_of(text, "step: -1")
    assert info.value.field == "planner.step"
    # A joint-row error points at that row's line.
    text = _edit(BASE, "limits: [-180, 180]", "limits: [180, -180]")
    path.write_text(text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.line == line_of(text, "limits: [180, -180]")


def test_missing_file_exits_2(tmp_path: Path) -> None:
    result = runner.invoke(app, ["validate", str(tmp_path / "nope.yaml")])
    assert result.exit_code == 2


FREE_FLOATING = ROOT / "scenarios" / "xie2020_free_floating.yaml"


def test_free_floating_scenario_holds_the_documented_mass_properties() -> None:
    from spacearm_cli.core.floating.mass import plausible_paper_mass_properties

    mass = load_scenario(FREE_FLOATING).to_problem().mass
    expected = plausible_paper_mass_properties(PAPER_DH, PAPER_EE)
    assert mass is not None and mass.base_mass == expected.base_mass
    np.testing.assert_allclose(mass.base_inertia, expected.base_inertia, rtol=1e-6)
    np.testing.assert_allclose(mass.link_masses, [8.6, 8.6, 7.6, 8.6, 8.6, 8.0, 6.0], atol=1e-12)
    np.testing.assert_allclose(mass.link_coms, expected.link_coms, atol=1e-15)
    np.testing.assert_allclose(mass.link_inertias, expected.link_inertias, atol=1e-15)
    assert load_scenario(CASE2).to_problem().mass is None


FF_BASE = FREE_FLOATING.read_text()
FF_BAD: list[tuple[str, str, str, str, str]] = [
    ("negative-mass", "    mass: 1000.0 ", "    mass: -5 ", "base.spacecraft.mass", "greater than 0"),
    (
        "asymmetric",
        "[[666.667, 0, 0], [0, 666.667, 0]",
        "[[666.667, 1, 0], [0, 666.667, 0]",
        "base.spacecraft.inertia",
        "must be symmetric",
    ),
    (
        "not-pd",
        "[[666.667, 0, 0], [0, 666.667, 0], [0, 0, 666.667]]",
        "[[1, 0, 0], [0, 1, 0], [0, 0, -1]]",
        "base.spacecraft.inertia",
        "positive definite",
    ),
    ("unknown-type", "  type: free_floating", "  type: wobbly", "base.type", "unknown type 'wobbly'"),
    (
        "link-count",
        "  links: {model: slender, linear_density: 20.0, radius: 0.05}",
        "  links: [{mass: 1, com: [0, 0, 0], inertia: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}]",
        "base.links",
        "expected 7 link bodies (one per joint), got 1",
    ),
    (
        "unknown-link-field",
        "linear_density: 20.0, radius",
        "density: 3, radius",
        "base.links.density",
        "unknown field",
    ),
    ("rk4-steps", "  rk4_steps: 8", "  rk4_steps: 0", "base.rk4_steps", "greater than 0"),
    (
        "rns-not-bool",
        "  reaction_null_space: false",
        "  reaction_null_space: 1",
        "planner.reaction_null_space",
        "boolean",
    ),
]


@pytest.mark.parametrize(("case", "old", "new", "field", "fragment"), FF_BAD, ids=[b[0] for b in FF_BAD])
def test_free_floating_bad_input(
    tmp_path: Path, case: str, old: str, new: str, field: str, fragment: str
) -> None:
    path = tmp_path / "ff.yaml"
    path.write_text(_edit(FF_BASE, old, new))
    result = runner.invoke(app, ["validate", str(path)])
    assert result.exit_code == 2
    (message,) = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert f": {field}: " in message and fragment in message


def test_reaction_null_space_needs_a_free_floating_base(tmp_path: Path) -> None:
    fixed = tmp_path / "fixed.yaml"
    fixed.write_text(
        _edit(CASE2.read_text(), "  goal_bias: 0.01", "  goal_bias: 0.01\n  reaction_null_space: true")
    )
    result = runner.invoke(app, ["validate", str(fixed)])
    assert result.exit_code == 2
    (message,) = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert ": planner.reaction_null_space: the reaction null space needs a free-floating base" in message
    result = runner.invoke(app, ["plan", str(CASE2), "--reaction-null-space", "--out", str(tmp_path / "o")])
    assert result.exit_code == 2 and not (tmp_path / "o").exists()
    assert "--reaction-null-space: the reaction null space needs a free-floating base" in result.stderr
