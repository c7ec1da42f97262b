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

    compiled: list[str] = []

    def compiling_warm_group(name: str) -> float:
        if not compiled:

            @njit(cache=False)
            def fresh(x: float) -> float:
                return x + 1.0

            fresh(1.0)
        compiled.append(name)
        return 0.5

    class Process:
        def is_alive(self) -> bool:
            return False

    class Helper:
        process = Process()

        def join(self) -> None:
            compiled.append("helper joined")

    started: list[list[str]] = []
    monkeypatch.setattr(warmup, "warm_group", compiling_warm_group)
    monkeypatch.setattr(warmup, "start_aside", lambda names: started.append(names) or Helper())
    cli_app.warm_up_kernels(["rrt"])
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("compiling kernels for first use: about ")  # before the compile ended
    assert "spacearm warm-up" in err[0]
    assert err[-1].startswith("compiled kernels in ") and err[-1].endswith(" s (cached for later runs)")
    # the verifier, which shares nothing with the planners, compiled in a helper meanwhile, then loaded
    assert started == [["verifier"]]
    assert compiled == ["kinematics and collision", "rrt", "shortcut", "helper joined", "verifier"]
    compiled[:] = ["no compile"]
    started.clear()
    monkeypatch.setattr(warmup, "warm_group", lambda name: 0.01)  # loads: no compile, no helper
    cli_app.warm_up_kernels(["rrt"])
    assert capsys.readouterr().err == ""
    assert started == []


def test_a_helper_outlives_nothing_it_needs() -> None:
    """The helper's queue lives as long as the helper: freed in the parent before the spawned child had
    unpickled it, its semaphore was gone and the child died with a traceback on the user's stderr."""
    import gc

    for _ in range(3):
        helper = warmup.start_aside([])  # no groups: the child only unpickles its arguments and ends
        gc.collect()
        helper.join()
        assert helper.process.exitcode == 0


def test_a_failed_warm_up_process_is_a_bug_with_its_traceback_logged() -> None:
    """A warm-up child that raised is a bug (the command line's exit 3: one line naming the crash log,
    which holds the child's traceback as a note), not an input error with the traceback's newlines
    escaped into one line."""
    from spacearm_cli.cli import warmup_command

    with pytest.raises(RuntimeError, match="a warm-up process failed: KeyError") as failed:
        list(warmup_command._in_processes([["no-such-group"]]))
    assert "no-such-group" in "".join(failed.value.__notes__)
