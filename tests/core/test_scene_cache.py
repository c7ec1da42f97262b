"""A problem's scene arrays are built once and shared by every plan of it (`Problem.scene_arrays`), so no
kernel may write into them: after full runs of every planner (shortcut, goal configurations and the
trajectory's checks included), each scene a run used still equals a fresh build of it."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from spacearm_cli.core import types
from spacearm_cli.core.errors import UnsupportedProblemError
from spacearm_cli.core.planning.registry import PLANNERS
from spacearm_cli.core.records import SceneArrays
from spacearm_cli.runner import solve, timed_trajectory, verify
from spacearm_cli.scenario import load_scenario, planner_options

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def _leaves(x: Any) -> list[Any]:
    """The arrays and scalars of a (nested) record, in order."""
    if isinstance(x, tuple):
        return [leaf for item in x for leaf in _leaves(item)]
    return [x]


@pytest.mark.parametrize("name", ["cluttered", "spacecraft_bus", "xie2020_free_floating"])
def test_the_shared_scene_arrays_are_only_read(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    loaded = load_scenario(SCENARIOS / f"{name}.yaml")
    problem = loaded.to_problem()
    used: list[tuple[float, int, SceneArrays]] = []
    build = types._scene_arrays

    def spy(p: types.Problem, margin: float, max_steps: int) -> SceneArrays:
        scene = build(p, margin, max_steps)
        used.append((margin, max_steps, scene))
        return scene

    monkeypatch.setattr(types, "_scene_arrays", spy)
    ran = 0
    for planner in PLANNERS:
        shortcut = problem.mass is None  # (shortcutting is for a fixed base)
        options = planner_options(loaded.scenario, planner, max_iterations=3000, shortcut=shortcut)
        for seed in range(2):
            try:
                result = solve(problem, options, seed)
            except UnsupportedProblemError:
                break
            ran += 1
            if result.status.success:
                path = result.found_path(problem)
                verify(problem, result, path)
                timed_trajectory(loaded, problem, options, path, "polyline")
    assert ran >= 2 and used
    assert problem.scene_arrays(*used[0][:2]) is used[0][2]  # the cache: the same record again
    for margin, max_steps, scene in used:
        fresh = build.__wrapped__(problem, margin, max_steps)
        for got, want in zip(_leaves(scene), _leaves(fresh), strict=True):
            np.testing.assert_array_equal(got, want)
