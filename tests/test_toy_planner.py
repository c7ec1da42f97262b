"""Adding a planner is its code plus one registry entry: a toy planner (`tests/toy_planner.py`), put in
`PLANNERS` before the rest of spacearm is imported, is planned, validated, described by the path.json
schema, compared and batched by the command line as it is, with no other edit."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
CASE2 = ROOT / "scenarios" / "xie2020_case2.yaml"

# Runs in a fresh process: the toy is registered first, as a line in registry.py would.
SCRIPT = r"""
import json, sys
from spacearm_cli.core.planning import registry
import toy_planner
registry.PLANNERS[toy_planner.SPEC.name] = toy_planner.SPEC
from typer.testing import CliRunner
from spacearm_cli.cli import app
runner = CliRunner()
results = {}
for key, argv in json.loads(sys.argv[1]).items():
    result = runner.invoke(app, argv)
    results[key] = [result.exit_code, result.output]
print(json.dumps(results))
"""


@pytest.mark.path_json_unchecked  # the toy is not in the shipped schema: checked against its own below
def test_a_registered_toy_planner_runs_through_every_command(tmp_path: Path) -> None:
    scenario = yaml.safe_load(CASE2.read_text())
    scenario.update(name="toy", obstacles=[], planner={"algorithm": "straight", "seed": 1})
    scenario.pop("expect", None)
    toy = tmp_path / "toy.yaml"
    toy.write_text(yaml.safe_dump(scenario))
    out = tmp_path / "out"
    commands = {
        "validate": ["validate", str(toy)],
        "plan": ["plan", str(toy), "--no-plots", "--out", str(out / "plan")],
        "schema": ["schema", "path"],
        "rrt": ["plan", str(toy), "--algorithm", "rrt", "--no-plots", "--out", str(out / "rrt")],
        "case2": ["plan", str(CASE2), "--algorithm", "straight", "--no-plots", "--out", str(out / "case2")],
        "compare": [
            "compare", str(toy), "--algorithms", "straight,rrt", "--seeds", "2", "--workers", "1",
            "--out", str(out / "compare"),
        ],
        "batch": [
            "batch", str(toy), "--algorithms", "straight,rrt", "--seeds", "2", "--workers", "1",
            "--out", str(out / "batch"),
        ],
    }  # fmt: skip
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT / "tests"), os.environ.get("PYTHONPATH", "")]),
    }
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT, json.dumps(commands)],
        capture_output=True,
        text=True,
        env=env,
        timeout=900,
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    results = {
        key: (code, output) for key, (code, output) in json.loads(done.stdout.splitlines()[-1]).items()
    }
    for key in ("validate", "plan", "schema", "rrt", "compare", "batch"):
        assert results[key][0] == 0, (key, results[key][1])
    assert results["case2"][0] in (0, 1), results["case2"][1]  # the straight edge may meet an obstacle
    assert "toy" in results["validate"][1]

    schema = json.loads(results["schema"][1])
    doc = json.loads((out / "plan" / "path.json").read_text())
    jsonschema.validate(doc, schema)
    assert doc["success"] and doc["planner"]["algorithm"] == "straight"
    assert len(doc["planner"]["goal_configurations_deg"]) >= 1 and doc["planner"]["step"] is None
    assert doc["stats"]["path_nodes"] == 2  # the start and one goal configuration
    # Its own statistic: in its document, described by the schema, shown in the summary; null in others'.
    assert doc["stats"]["straight_goals"] == len(doc["planner"]["goal_configurations_deg"])
    assert "straight_goals" in schema["$defs"]["stats"]["properties"]
    assert "straight goals" in results["plan"][1]
    other = json.loads((out / "rrt" / "path.json").read_text())
    jsonschema.validate(other, schema)
    assert other["stats"]["straight_goals"] is None
    jsonschema.validate(json.loads((out / "case2" / "path.json").read_text()), schema)

    runs = [json.loads(line) for line in (out / "batch" / "runs.jsonl").read_text().splitlines()]
    assert sorted({r["algorithm"] for r in runs}) == ["rrt", "straight"] and all(r["success"] for r in runs)
    compared = json.loads((out / "compare" / "compare.json").read_text())
    assert "straight" in json.dumps(compared)
