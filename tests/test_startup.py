"""Commands that do not plan start without numba: `--help`, `scenarios`, `schema` and a bad scenario name
print what they print without importing it (numba alone takes 0.2 s to import, its kernels more)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

PROBE = """
import runpy, sys
sys.argv = ["spacearm", *sys.argv[1:]]
try:
    runpy.run_module("spacearm_cli", run_name="__main__")
except SystemExit:
    pass
print("numba imported" if "numba" in sys.modules else "numba not imported", file=sys.stderr)
"""


@pytest.mark.parametrize(
    "args",
    [
        ["--help"],
        ["plan", "--help"],
        ["batch", "--help"],
        ["scenarios"],
        ["schema", "scenario"],
        ["validate", "no_such_scenario.yaml"],
    ],
)
def test_commands_that_do_not_plan_do_not_import_numba(args: list[str], tmp_path: Path) -> None:
    out = subprocess.run(
        [sys.executable, "-c", PROBE, *args], capture_output=True, text=True, cwd=tmp_path, timeout=120
    )
    assert out.stderr.strip().splitlines()[-1] == "numba not imported", out.stderr


def test_the_planner_registry_loads_no_kernels() -> None:
    code = (
        "import sys; from spacearm_cli.core.planning.registry import PLANNERS; "
        "from spacearm_cli import RRTOptions; print(sorted(PLANNERS), 'numba' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.strip() == "['rrt', 'rrt-connect', 'rrt-star'] False"
