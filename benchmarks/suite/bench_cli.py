"""The command line's start-up: wall time of a warm `spacearm plan ... --no-plots`, and where it goes.

Three measurements, each in fresh processes started with `subprocess`, on the warm numba cache (one
throw-away run first; the command and its stages interleaved, so that a burst of load hits both alike):

- the command: `spacearm plan scenarios/xie2020_case2.yaml --no-plots --out <tmp>`, timed from outside,
  median of `--runs` runs (wall and CPU time of the child);
- its stages: the same command (`cli.main`) in a process whose functions are wrapped to note when each
  stage begins: Python's start-up, importing the CLI (numba's own import apart), the command's own
  imports, loading the scenario, loading the kernels (`warm_up_kernels`), planning, the verification,
  timing the trajectory (with its checks), building path.json, writing the outputs, the exit; numba's
  loads of cached kernels and the garbage collector's time are counted in the stage they happen in
  (medians over `--runs` processes);
- the imports: `python -X importtime -c "import spacearm_cli.cli"`, the self time of each module summed
  by package (median over `--runs` processes), and which heavy packages the CLI and the command import.

Python started with PYTHONDONTWRITEBYTECODE and no bytecode cache compiles every module of the package
from source at each start; the output says so (`--bytecode` gives the processes a bytecode cache in a
temporary folder, as an installed package has).

    python benchmarks/suite/bench_cli.py [--runs 15] [--bytecode] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/: benchlib
from benchlib import machine_line, write_json

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "xie2020_case2.yaml"
TARGET_S = 1.0
# Packages a --no-plots plan of a polyline scenario needs none of (scipy: numba itself imports
# scipy.linalg for its BLAS; other parts of scipy are toppra's splines').
HEAVY = ("toppra", "plotly", "matplotlib", "imageio", "dask", "distributed", "yourdfpy", "trimesh")
# -X importtime's modules, summed by these groups (the first prefix that matches).
GROUPS = (
    ("numba, llvmlite", ("numba", "llvmlite")),
    ("scipy", ("scipy",)),
    ("numpy", ("numpy",)),
    ("pydantic", ("pydantic", "pydantic_core", "annotated_types", "typing_inspection")),
    ("typer, click, rich", ("typer", "click", "rich", "shellingham", "pygments", "markdown_it")),
    ("yaml", ("yaml", "_yaml")),
    ("spacearm_cli.core.verify", ("spacearm_cli.core.verify",)),
    ("spacearm_cli.core (other)", ("spacearm_cli.core",)),
    ("spacearm_cli.scenario", ("spacearm_cli.scenario",)),
    ("spacearm_cli.report", ("spacearm_cli.report",)),
    ("spacearm_cli (other)", ("spacearm_cli",)),
)

# The stages of one plan: the command itself (`cli.main`) in a process of its own, the functions it calls
# wrapped to note the time each stage begins; numba's loads of cached kernels and the garbage collector's
# time are counted in the stage they happen in. Writes a JSON document to argv[2]; the parent process
# adds the start-up (spawn to the first line) and the exit (the last line to the end of the process).
STAGES = r"""
import time

start = time.time()
import gc, importlib.abc, importlib.machinery, json, sys  # noqa: E401, E402
from pathlib import Path  # noqa: E402

scenario, report, out, heavy_names = sys.argv[1], Path(sys.argv[2]), sys.argv[3], sys.argv[4].split(",")
times, loads, collecting, now, stage = {}, {}, {}, [time.perf_counter()], ["python start-up"]


def begin(name):
    t = time.perf_counter()
    times[stage[0]] = times.get(stage[0], 0.0) + t - now[0]
    now[0], stage[0] = t, name


def _collection(phase, info, started=[0.0]):
    if phase == "start":
        started[0] = time.perf_counter()
    else:
        collecting[stage[0]] = collecting.get(stage[0], 0.0) + time.perf_counter() - started[0]


gc.callbacks.append(_collection)


class _Imported(importlib.abc.MetaPathFinder):  # runs then(module) once the module `name` has run

    def __init__(self, name, then):
        self.name, self.then = name, then

    def find_spec(self, name, path, target=None):
        if name != self.name:
            return None
        sys.meta_path.remove(self)
        spec = importlib.machinery.PathFinder.find_spec(name, path)
        execute = spec.loader.exec_module

        def exec_module(module):
            execute(module)
            self.then(module)

        spec.loader.exec_module = exec_module
        return spec


class _NumbaTimer(importlib.abc.MetaPathFinder):  # numba's own import, inside the CLI's, as a stage

    def find_spec(self, name, path, target=None):
        if name != "numba":
            return None
        sys.meta_path.remove(self)
        spec = importlib.machinery.PathFinder.find_spec(name, path)
        execute = spec.loader.exec_module

        def exec_module(module):
            previous = stage[0]
            begin("import numba")
            try:
                execute(module)
            finally:
                begin(previous)

        spec.loader.exec_module = exec_module
        return spec


def _count_loads(caching):  # numba's loads of cached kernels, by stage
    load = caching.Cache.load_overload

    def timed_load(self, sig, target_context):
        t = time.perf_counter()
        try:
            return load(self, sig, target_context)
        finally:
            loads[stage[0]] = loads.get(stage[0], 0.0) + time.perf_counter() - t

    caching.Cache.load_overload = timed_load


def timed(owner, attr, name, after):
    fn = getattr(owner, attr)

    def wrapper(*args, **kwargs):
        begin(name)
        try:
            return fn(*args, **kwargs)
        finally:
            if after:
                begin(after)

    setattr(owner, attr, wrapper)


def _runner_timed(runner):  # before the command takes its functions
    timed(runner, "run_plan", "planning (other)", "writing the outputs")
    timed(runner, "solve", "planning", "planning (other)")
    timed(runner, "verify", "verification", "planning (other)")
    timed(runner, "path_document", "building path.json", "planning (other)")
    timed(runner, "timed_trajectory", "timing the trajectory", "planning (other)")


sys.meta_path[:0] = [
    _NumbaTimer(),
    _Imported("numba.core.caching", _count_loads),
    _Imported("spacearm_cli.runner", _runner_timed),
]
begin("import the CLI")
import spacearm_cli.cli  # noqa: E402

plan_commands = sys.modules["spacearm_cli.cli.plan_commands"]


timed(plan_commands, "scenario_file", "loading the scenario", None)
timed(plan_commands, "warm_up_kernels", "loading the kernels", "planning (other)")
sys.argv = ["spacearm", "plan", scenario, "--no-plots", "--out", out]
begin("the command's imports")
try:
    spacearm_cli.cli.main()
finally:
    begin("")
    heavy = sorted({m.split(".")[0] for m in sys.modules} & set(heavy_names))
    doc = {"times": times, "loads": loads, "gc": collecting, "heavy": heavy, "start": start}
    report.write_text(json.dumps({**doc, "end": time.time()}))
"""

IMPORTED = "import json, sys; import spacearm_cli.cli; print(json.dumps(sorted(sys.modules)))"


def environment(bytecode: Path | None) -> dict[str, str]:
    """The child processes' environment: this one's, the package of this checkout first on the path;
    with `bytecode`, a bytecode cache in that folder."""
    env = dict(os.environ)
    env.pop("NUMBA_CACHE_DIR", None)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [env.get("PYTHONPATH")])])
    if bytecode is not None:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = str(bytecode)
    return env


def spacearm_command() -> list[str]:
    """The installed `spacearm` script of this interpreter's environment, else `python -m spacearm_cli`."""
    exe = Path(sys.executable).with_name("spacearm")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "spacearm_cli"]


def run(cmd: list[str], env: dict[str, str]) -> tuple[float, float, str, str]:
    """(wall [s], CPU time of the child [s], stdout, stderr) of `cmd`; fails loudly if it fails."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} exited {proc.returncode}:\n{proc.stdout}\n{proc.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, proc.stdout, proc.stderr


def import_groups(stderr: str) -> dict[str, float]:
    """Self time [s] of the modules in a `-X importtime` report, summed by `GROUPS` (else "other")."""
    sums: dict[str, float] = defaultdict(float)
    for line in stderr.splitlines():
        found = re.match(r"import time:\s+(\d+) \|\s+\d+ \| +(\S+)", line)
        if not found:
            continue
        name = found[2]
        group = next(
            (g for g, prefixes in GROUPS if any(name == p or name.startswith(p + ".") for p in prefixes)),
            "other (stdlib, ...)",
        )
        sums[group] += int(found[1]) * 1e-6
    return sums


def medians(samples: list[dict[str, float]]) -> dict[str, float]:
    """The median of each key over `samples` (a key missing from a sample counts as 0)."""
    keys = list(dict.fromkeys(k for s in samples for k in s))
    return {k: statistics.median(s.get(k, 0.0) for s in samples) for k in keys}


def stage_run(env: dict[str, str], folder: Path) -> dict[str, Any]:
    """One `STAGES` process: its stages [s] with the start-up and the exit measured from here, numba's
    kernel loads and the garbage collector's time by stage [s], the heavy packages it had imported."""
    report = folder / "stages.json"
    spawned = time.time()
    run([sys.executable, "-c", STAGES, str(SCENARIO), str(report), str(folder / "out"), ",".join(HEAVY)], env)
    ended = time.time()
    doc: dict[str, Any] = json.loads(report.read_text())
    times = doc["times"]
    times["python start-up"] = times.get("python start-up", 0.0) + doc["start"] - spawned
    times["exit"] = ended - doc["end"]
    return doc


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=15, help="processes per measurement (median)")
    parser.add_argument("--bytecode", action="store_true", help="give the processes a bytecode cache")
    parser.add_argument("--json", type=Path, help="also write the records here")
    args = parser.parse_args()

    tmp = Path(tempfile.mkdtemp(prefix="spacearm-cli-"))
    try:
        env = environment(tmp / "pycache" if args.bytecode else None)
        cmd = [*spacearm_command(), "plan", str(SCENARIO), "--no-plots", "--out"]
        load_before = os.getloadavg()
        run([*cmd, str(tmp / "throwaway")], env)  # the cache, and the bytecode with --bytecode
        walls, cpus, startup, docs = [], [], [], []
        for k in range(args.runs):  # interleaved, so that a burst of load hits every measurement alike
            wall, cpu, _, _ = run([*cmd, str(tmp / f"run{k}")], env)
            walls.append(wall)
            cpus.append(cpu)
            startup.append(run([sys.executable, "-c", "pass"], env)[0])
            (tmp / f"stages{k}").mkdir()
            docs.append(stage_run(env, tmp / f"stages{k}"))
        groups = [
            import_groups(run([sys.executable, "-X", "importtime", "-c", "import spacearm_cli.cli"], env)[3])
            for _ in range(args.runs)
        ]
        modules = json.loads(run([sys.executable, "-c", IMPORTED], env)[2])
        load_after = os.getloadavg()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    stage_s = medians([d["times"] for d in docs])
    load_s = medians([d["loads"] for d in docs])
    gc_s = medians([d["gc"] for d in docs])
    group_s = medians(groups)
    heavy_at_import = sorted({m.split(".")[0] for m in modules} & set(HEAVY))
    scipy_parts = sorted({".".join(m.split(".")[:2]) for m in modules if m.startswith("scipy.")})
    median = statistics.median(walls)
    no_bytecode = not args.bytecode and bool(os.environ.get("PYTHONDONTWRITEBYTECODE"))
    rec: dict[str, Any] = {
        "command": "spacearm plan scenarios/xie2020_case2.yaml --no-plots --out <tmp>",
        "runs": args.runs,
        "bytecode_cache": not no_bytecode,
        "wall_runs_s": walls,
        "wall_median_s": median,
        "wall_min_s": min(walls),
        "cpu_median_s": statistics.median(cpus),
        "python_startup_median_s": statistics.median(startup),
        "stages_median_s": stage_s,
        "kernel_loads_median_s": load_s,
        "gc_median_s": gc_s,
        "import_self_time_median_s": group_s,
        "heavy_after_import": heavy_at_import,
        "heavy_after_plan": docs[-1]["heavy"],
        "scipy_modules_after_import": scipy_parts,
        "target_s": TARGET_S,
        "met": median <= TARGET_S,
        "loadavg": [load_before, load_after],
    }

    print("`spacearm plan scenarios/xie2020_case2.yaml --no-plots`, warm, fresh processes; " + machine_line())
    print(
        f"load average before/after: {load_before[0]:.2f} / {load_after[0]:.2f} "
        f"({os.cpu_count()} cores; above 1, other jobs may inflate the times)"
    )
    if no_bytecode:
        print(
            "PYTHONDONTWRITEBYTECODE is set: the package's modules are compiled at every start (--bytecode)"
        )
    print(
        f"\nthe command, {args.runs} runs: median {median:.3f} s wall (min {min(walls):.3f} s), "
        f"{statistics.median(cpus):.3f} s CPU; `python -c pass`: {statistics.median(startup):.3f} s"
    )
    print(f"target: median <= {TARGET_S:g} s wall -> {'met' if rec['met'] else 'NOT met'}")
    rows = [(name, seconds, load_s.get(name, 0.0), gc_s.get(name, 0.0)) for name, seconds in stage_s.items()]
    rows.append(("total (medians added)", *(sum(r[i] for r in rows) for i in (1, 2, 3))))
    print(f"\n{f'stage, median of {args.runs} processes [ms]':44s} {'time':>7s} {'kernels':>8s} {'gc':>6s}")
    for name, seconds, kernels, collecting in rows:
        print(f"  {name:42s} {1000 * seconds:7.1f} {1000 * kernels:8.1f} {1000 * collecting:6.1f}")
    print(f"\n{'import spacearm_cli.cli, self time by package [ms]':44s} {'time':>7s}")
    for name, seconds in sorted(group_s.items(), key=lambda kv: -kv[1]):
        print(f"  {name:42s} {1000 * seconds:7.1f}")
    print(f"  {'total (-X importtime adds its own overhead)':42s} {1000 * sum(group_s.values()):7.1f}")
    print(f"\nheavy packages after importing the CLI: {', '.join(heavy_at_import) or 'none'}")
    print(f"heavy packages after the plan: {', '.join(rec['heavy_after_plan']) or 'none'}")
    print(f"scipy after importing the CLI (numba's BLAS check): {', '.join(scipy_parts) or 'none'}")
    write_json(args.json, rec)


if __name__ == "__main__":
    main()
