"""Every public function of the Python API, called with arguments of the wrong type or value, raises one
of the project's typed errors (`SpacearmError`), with the message the command line would print."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import spacearm_cli as sa

ROOT = Path(__file__).resolve().parent.parent
CASE2 = ROOT / "scenarios" / "xie2020_case2.yaml"


@pytest.fixture(scope="module")
def loaded() -> sa.LoadedScenario:
    return sa.load_scenario(CASE2)


def _calls(loaded: sa.LoadedScenario) -> list[tuple[str, Callable[[], Any]]]:
    chain = loaded.to_problem().chain
    return [
        ("load_scenario(None)", lambda: sa.load_scenario(None)),  # type: ignore[arg-type]
        ("load_scenario(5)", lambda: sa.load_scenario(5)),  # type: ignore[arg-type]
        ("load_scenario(missing)", lambda: sa.load_scenario(ROOT / "no_such.yaml")),
        ("scenario_from_dict(5)", lambda: sa.scenario_from_dict(5)),  # type: ignore[arg-type]
        ("scenario_from_dict(name=None)", lambda: sa.scenario_from_dict({}, name=None)),  # type: ignore[arg-type]
        ("scenario_from_dict({})", lambda: sa.scenario_from_dict({})),
        ("plan(None)", lambda: sa.plan(None)),  # type: ignore[arg-type]
        ("plan(3.5)", lambda: sa.plan(3.5)),  # type: ignore[arg-type]
        ("plan(progress=3)", lambda: sa.plan(loaded, progress=3)),  # type: ignore[arg-type]
        ("plan(max_iterations=1.5)", lambda: sa.plan(loaded, max_iterations=1.5)),
        ("plan(max_iterations=True)", lambda: sa.plan(loaded, max_iterations=True)),
        ("plan(max_iterations=0)", lambda: sa.plan(loaded, max_iterations=0)),
        ("plan(seed='x')", lambda: sa.plan(loaded, seed="x")),  # type: ignore[arg-type]
        ("plan(algorithm=5)", lambda: sa.plan(loaded, algorithm=5)),  # type: ignore[arg-type]
        ("plan(time_limit='x')", lambda: sa.plan(loaded, time_limit="x")),
        ("plan(no_such_option=1)", lambda: sa.plan(loaded, no_such_option=1)),
        ("plan(trajectory='wobble')", lambda: sa.plan(loaded, trajectory="wobble")),
        ("solve_ik(None, ...)", lambda: sa.solve_ik(None, np.zeros(7), np.zeros(3))),  # type: ignore[arg-type]
        ("solve_ik(q0='abc')", lambda: sa.solve_ik(chain, "abc", np.zeros(3))),  # type: ignore[arg-type]
        ("solve_ik(q0 of 3)", lambda: sa.solve_ik(chain, np.zeros(3), np.zeros(3))),
        ("solve_ik(solver=5)", lambda: sa.solve_ik(chain, np.zeros(7), np.zeros(3), solver=5)),  # type: ignore[arg-type]
        ("solve_ik(max_iters=1.5)", lambda: sa.solve_ik(chain, np.zeros(7), np.zeros(3), max_iters=1.5)),  # type: ignore[arg-type]
        ("solve_ik(target=nan)", lambda: sa.solve_ik(chain, np.zeros(7), np.full(3, np.nan))),
        ("write_outputs(None, ...)", lambda: sa.write_outputs(None, "/tmp/x")),  # type: ignore[arg-type]
        ("RRTOptions(step='x')", lambda: sa.RRTOptions(step="x")),  # type: ignore[arg-type]
        ("RRTOptions(max_iterations=2.5)", lambda: sa.RRTOptions(max_iterations=2.5)),  # type: ignore[arg-type]
        ("RRTConnectOptions(joint_step=-1)", lambda: sa.RRTConnectOptions(joint_step=-1)),
        ("RRTStarOptions(goal_bias=2)", lambda: sa.RRTStarOptions(goal_bias=2)),
    ]


def test_every_public_function_refuses_wrong_arguments_with_a_typed_error(loaded: sa.LoadedScenario) -> None:
    untyped = []
    for label, call in _calls(loaded):
        try:
            call()
        except sa.SpacearmError as exc:
            assert str(exc).strip(), label
        except Exception as exc:
            untyped.append(f"{label}: {type(exc).__name__}: {exc}")
        else:
            untyped.append(f"{label}: no error")
    assert not untyped, "\n".join(untyped)


def test_numpy_integers_are_whole_numbers(loaded: sa.LoadedScenario) -> None:
    assert sa.plan(loaded, max_iterations=np.int64(300), seed=np.int64(2)).document["planner"]["seed"] == 2
