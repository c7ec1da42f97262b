"""The warm-up: its groups, and that it loads every kernel signature a shipped scenario's plan uses.

A plan that needs a signature the warm-up did not load compiles it inside the plan (seconds, minutes on
a fresh machine). That is checked in a fresh interpreter, which warms up, records every spacearm
kernel's loaded signatures, then plans every shipped scenario with every planner (as `plan` does: the
path verified and timed) and lists the signatures that appeared. The cache being warm or cold does not
change the list: it compares signatures, not compile events.
"""

from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from rich.console import Console

from spacearm_cli.core import warmup
from spacearm_cli.core.planning.registry import PLANNERS

ROOT = Path(__file__).resolve().parent.parent

PROBE = """
import importlib, json, pkgutil, sys
from pathlib import Path
from numba.core.registry import CPUDispatcher
import spacearm_cli
from spacearm_cli.core.warmup import warm_up

warm_up(ik=False)
kernels = {}
for info in pkgutil.walk_packages(spacearm_cli.__path__, "spacearm_cli."):
    if info.name.endswith("__main__"):
        continue
    for name, value in vars(importlib.import_module(info.name)).items():
        if isinstance(value, CPUDispatcher):
            kernels[value.py_func.__module__ + "." + value.py_func.__qualname__] = value
loaded = {name: set(map(str, k.signatures)) for name, k in kernels.items()}

from spacearm_cli.core.planning.registry import PLANNERS
from spacearm_cli.runner import run_plan
from spacearm_cli.scenario import load_scenario
from spacearm_cli.scenario.problem import planner_options

gaps = {}
for path in sorted(Path(sys.argv[1]).glob("*.yaml")):
    scenario = load_scenario(path)
    for planner in PLANNERS:
        run_plan(scenario, planner_options(scenario.scenario, planner, time_limit=2.0), 1)
        for name, k in kernels.items():
            new = set(map(str, k.signatures)) - loaded[name]
            if new:
                gaps.setdefault(f"{path.name} {planner}", {})[name] = sorted(new)
                loaded[name] |= new
print(json.dumps(gaps))
"""


def test_every_group_has_its_expected_compile_time() -> None:
    assert set(warmup.COLD_COMPILE_S) == set(warmup.GROUPS)
    assert all(seconds > 0 for seconds in warmup.COLD_COMPILE_S.values())


def test_groups_for_a_command() -> None:
    assert warmup.groups_for(["rrt"], floating=False, ik=False, shortcut=False) == [
        "kinematics and collision",
        "verifier",
        "rrt",
    ]
    assert "shortcut" in warmup.groups_for(["rrt"], floating=False, ik=False, shortcut=True)
    assert warmup.groups_for() == list(warmup.GROUPS)
    floating = warmup.groups_for(["rrt-star"], floating=True, ik=False, shortcut=False)
    assert floating == [  # RRT*'s warm start shortens its first path: shortcutting always
        "kinematics and collision",
        "verifier",
        "rrt-star",
        "shortcut",
        "free-floating base",
        "rrt-star, free-floating",
        "shortcut, free-floating",
    ]
    assert warmup.expected_compile_s(["rrt"], False, False, False) < warmup.expected_compile_s()
    assert set(PLANNERS) <= set(warmup.GROUPS)


def test_no_shipped_scenario_plans_with_a_signature_the_warm_up_did_not_load() -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = subprocess.run(
        [sys.executable, "-c", PROBE, str(ROOT / "scenarios")],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        timeout=900,
        check=True,
    )
    gaps = json.loads(out.stdout.strip().splitlines()[-1])
    assert gaps == {}, json.dumps(gaps, indent=1)


def test_a_command_that_compiles_says_so_first_and_one_that_loads_says_nothing(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from numba import njit

    cli_app = importlib.import_module(
        "spacearm_cli.cli.app"
    )  # the module (the package's `app` is the Typer app)
    from spacearm_cli.report import tables

    monkeypatch.setattr(tables, "err_console", Console(file=sys.stderr, force_terminal=False, width=200))

    def compiling_warm_up(*args: object, **kwargs: object) -> float:
        @njit(cache=False)
        def fresh(x: float) -> float:
            return x + 1.0

        fresh(1.0)
        return 0.5

    monkeypatch.setattr(warmup, "warm_up", compiling_warm_up)
    cli_app.warm_up_kernels(["rrt"])
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("compiling kernels for first use: about ")  # before the compile ended
    assert "spacearm warm-up" in err[0]
    assert err[-1] == "compiled kernels in 0.5 s (cached for later runs)"
    monkeypatch.setattr(warmup, "warm_up", lambda *args, **kwargs: 0.01)  # a load: no compile
    cli_app.warm_up_kernels(["rrt"])
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("jobs", [1, 2, 3, 4, 12])
def test_chains_deal_every_group_once_in_its_order(jobs: int) -> None:
    dealt = warmup.chains(jobs)
    assert 1 <= len(dealt) <= jobs
    assert sorted(name for chain in dealt for name in chain) == sorted(warmup.GROUPS)
    order = list(warmup.GROUPS)
    # a family's groups stay in `GROUPS`'s order: each loads what the ones before it compiled
    for chain in dealt:
        for family in warmup.families():
            inside = [name for name in chain if name in family]
            assert inside == [name for name in order if name in inside]
    assert [chain[0] for chain in warmup.chains(2)].count("kinematics and collision") == 1


def test_warm_up_in_two_processes_reports_every_group(tmp_path: Path) -> None:
    """On the suite's warm cache: two spawned processes, a line per group, nothing compiled."""
    out = subprocess.run(
        [sys.executable, "-m", "spacearm_cli", "warm-up", "--jobs", "2"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=600,
        check=True,
    )
    lines = out.stderr.strip().splitlines()
    assert sorted(line.split(":")[0] for line in lines[:-1]) == sorted(warmup.GROUPS)
    assert lines[-1].startswith("kernels ready in ") and "in 2 processes" in lines[-1]
