"""What the command line imports, in fresh processes: a command loads the packages it uses and no others,
so that its start-up time cannot grow back unnoticed (benchmarks/suite/bench_cli.py measures it).

Heavy packages belong to one feature each: toppra (and scipy's splines) to trajectory.mode: spline, plotly
to view.html, matplotlib to the figures, imageio to motion.gif, dask to the dask executor, yourdfpy and
trimesh to URDF arms. scipy itself cannot be kept out: numba imports scipy.linalg for its BLAS check when
it loads its first kernel, so only scipy's other subpackages are checked.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
CASE2 = ROOT / "scenarios" / "xie2020_case2.yaml"  # trajectory.mode polyline (the default)
HEAVY = ("toppra", "plotly", "matplotlib", "imageio", "dask", "distributed", "yourdfpy", "trimesh")
# scipy's public subpackages that numba imports itself (its BLAS check); its private ones (`scipy._lib`,
# `scipy.__config__`, ...) come with any.
SCIPY_FOR_NUMBA = ("linalg", "version")

# Runs in a fresh interpreter: optionally `spacearm <argv>` through the console script's entry point,
# then prints the imported modules and whether the garbage collector is on.
PROBE = """
import gc, json, sys
argv = json.loads(sys.argv[1])
import spacearm_cli.cli
collecting_after_import = gc.isenabled()
if argv:
    sys.argv = ["spacearm", *argv]
    try:
        spacearm_cli.cli.main()
    except SystemExit as exc:
        code = exc.code
print(json.dumps({"modules": sorted(sys.modules), "gc_after_import": collecting_after_import,
                  "gc_at_end": gc.isenabled(), "code": code if argv else None}))
"""


def probe(*argv: str, code: str = PROBE) -> dict[str, Any]:
    """The result of `PROBE` (or `code`) run with `argv` in a fresh interpreter, from the repository."""
    env = {k: v for k, v in os.environ.items() if k not in ("COLUMNS", "LINES")}
    proc = subprocess.run(
        [sys.executable, "-c", code, json.dumps(list(argv))],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    result: dict[str, Any] = json.loads(proc.stdout.strip().splitlines()[-1])
    return result


def heavy(modules: list[str]) -> list[str]:
    """The modules of `modules` that belong to a heavy package, or to scipy beyond what numba needs."""
    return [
        m
        for m in modules
        if m.split(".")[0] in HEAVY
        or (
            m.startswith("scipy.")
            and not m.split(".")[1].startswith("_")
            and m.split(".")[1] not in SCIPY_FOR_NUMBA
        )
    ]


def test_the_heavy_modules_list_is_not_vacuous() -> None:
    assert heavy(["scipy.interpolate", "toppra.algorithm", "plotly", "numpy"]) == [
        "scipy.interpolate",
        "toppra.algorithm",
        "plotly",
    ]
    assert heavy(["scipy", "scipy.linalg.cython_blas", "scipy._lib._util", "scipy.__config__", "numba"]) == []


def test_importing_the_package_loads_neither_numba_nor_pydantic() -> None:
    code = "import json, sys; import spacearm_cli; print(json.dumps({'modules': sorted(sys.modules)}))"
    modules = probe(code=code)["modules"]
    assert not [m for m in modules if m.split(".")[0] in ("numba", "pydantic", "scipy", "yaml", *HEAVY)]
    assert "spacearm_cli.runner" not in modules and "spacearm_cli.core.verify" not in modules


def test_importing_the_command_line_loads_no_heavy_package() -> None:
    result = probe()
    assert heavy(result["modules"]) == []
    assert "pydantic" not in result["modules"] and "spacearm_cli.core.verify" not in result["modules"]
    assert result["gc_after_import"]  # the import's pause of the garbage collector is over


def test_a_polyline_plan_without_plots_loads_no_heavy_package(tmp_path: Path) -> None:
    result = probe("plan", str(CASE2), "--no-plots", "--out", str(tmp_path / "out"))
    assert result["code"] == 0
    assert (tmp_path / "out" / "path.json").is_file() and (tmp_path / "out" / "trajectory.csv").is_file()
    assert heavy(result["modules"]) == []
    assert result["gc_at_end"]  # collecting again once the kernels were loaded


def test_the_start_up_pause_of_the_garbage_collector_ends() -> None:
    code = """
import gc, json
from spacearm_cli.cli import app as _  # noqa: F401
import sys
app = sys.modules["spacearm_cli.cli.app"]
app.end_start_up()
untouched = gc.isenabled()
app.begin_start_up()
paused = not gc.isenabled()
app.end_start_up()
print(json.dumps({"untouched": untouched, "paused": paused, "resumed": gc.isenabled()}))
"""
    assert probe(code=code) == {"untouched": True, "paused": True, "resumed": True}
