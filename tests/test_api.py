"""The public Python API: the names `spacearm_cli` exports, docs/api.md's example, and that a plan made
from Python is the command line's plan (the same path.json apart from timing, the same trajectory.csv)."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import spacearm_cli as sa
from spacearm_cli.cli import app

ROOT = Path(__file__).resolve().parent.parent
CASE2 = ROOT / "scenarios" / "xie2020_case2.yaml"


def test_every_exported_name_resolves_and_is_documented() -> None:
    doc = (ROOT / "docs" / "api.md").read_text()
    for name in sa.__all__:
        assert getattr(sa, name) is not None
        if not name.startswith("__"):
            assert name in doc, f"{name} is exported but docs/api.md does not mention it"
    assert set(sa.PLANNERS) == {"rrt", "rrt-connect", "rrt-star"}


def test_the_docs_example_runs_as_written(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "docs" / "api.md").read_text(), re.S)
    assert len(blocks) == 1
    shutil.copytree(ROOT / "scenarios", tmp_path / "scenarios")
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, object] = {}
    exec(compile(blocks[0], "docs/api.md", "exec"), namespace)
    assert (tmp_path / "out" / "api-case2" / "path.json").is_file()
    assert (tmp_path / "out" / "api-case2" / "tree.png").is_file()
    star = namespace["star"]
    assert isinstance(star, sa.Plan) and star.options.goal_bias == 0.1 and star.options.max_iterations == 300


def _without_timing(doc: dict[str, object]) -> dict[str, object]:
    return {k: v for k, v in doc.items() if k != "timing"}


@pytest.mark.parametrize(
    ("flags", "options"),
    [
        (["--seed", "3"], {"seed": 3}),
        (
            ["--seed", "2", "--algorithm", "rrt-connect", "--shortcut", "--trajectory", "spline"],
            {"seed": 2, "algorithm": "rrt-connect", "shortcut": True, "trajectory": "spline"},
        ),
        (["--goal-bias", "0.05", "--max-iterations", "3000"], {"goal_bias": 0.05, "max_iterations": 3000}),
    ],
)
def test_a_plan_from_python_is_the_command_lines(
    tmp_path: Path, flags: list[str], options: dict[str, object]
) -> None:
    cli_out, api_out = tmp_path / "cli", tmp_path / "api"
    result = CliRunner().invoke(app, ["plan", str(CASE2), "--out", str(cli_out), "--no-plots", *flags])
    assert result.exit_code == 0, result.output
    run = sa.plan(str(CASE2), **options)  # type: ignore[arg-type]
    assert sa.write_outputs(run, api_out, figures=False) == [
        api_out / "path.json",
        api_out / "trajectory.csv",
    ]
    cli_doc = json.loads((cli_out / "path.json").read_text())
    api_doc = json.loads((api_out / "path.json").read_text())
    assert _without_timing(cli_doc) == _without_timing(api_doc)
    assert (cli_out / "trajectory.csv").read_bytes() == (api_out / "trajectory.csv").read_bytes()
    assert run.success and run.verification is not None and run.verification.passed
    np.testing.assert_allclose(
        np.degrees(run.path.q), [n["joints_deg"] for n in api_doc["path"]], rtol=0, atol=1e-12
    )


def test_bad_requests_are_errors_a_user_can_act_on() -> None:
    loaded = sa.load_scenario(CASE2)
    with pytest.raises(sa.OptionError, match="rrt-connect: goal_bias: not an option of rrt-connect"):
        sa.plan(loaded, algorithm="rrt-connect", goal_bias=0.1)
    with pytest.raises(sa.OptionError, match="step"):
        sa.plan(loaded, step=-1.0)
    with pytest.raises(sa.UnknownNameError, match="unknown planner 'prm'"):
        sa.plan(loaded, algorithm="prm")
    with pytest.raises(sa.UnknownNameError, match="trajectory mode"):
        sa.plan(loaded, trajectory="cubic")
    with pytest.raises(sa.InvalidInputError, match="seed"):
        sa.plan(loaded, seed=-1)
    with pytest.raises(sa.ScenarioError, match="cannot read file"):
        sa.load_scenario("nope.yaml")
    chain, q0, target = loaded.to_problem().chain, np.zeros(7), np.array([0.5, 0.5, 0.5])
    with pytest.raises(sa.UnknownNameError, match="unknown IK solver 'newton'"):
        sa.solve_ik(chain, q0, target, solver="newton")
    with pytest.raises(sa.InvalidInputError, match="shape"):
        sa.solve_ik(chain, np.zeros(6), target)
    with pytest.raises(sa.InvalidInputError, match="max_iters"):
        sa.solve_ik(chain, q0, target, max_iters=0)


@pytest.mark.parametrize("solver", sa.SOLVERS)
def test_solve_ik_reaches_the_papers_target_with_every_solver(solver: str) -> None:
    problem = sa.load_scenario(CASE2).to_problem()
    result = sa.solve_ik(
        problem.chain, problem.q_start, problem.target, solver=solver, max_iters=1000, tol=1e-3
    )
    reached = problem.chain.end_effector(result.q)
    assert result.error == pytest.approx(float(np.linalg.norm(reached - problem.target)), abs=1e-12)
    if solver != "fabrik-paper":  # the paper's operation stalls short of the target (docs/ik.md)
        assert result.converged and result.error <= 1e-3
