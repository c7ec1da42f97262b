"""The performance targets are a table (benchmarks/targets.toml): judged from the committed
benchmarks/results.json, it gives the rows stored there; with no script's output every target is skipped,
and a malformed output skips, never raises."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parent.parent


def _targets() -> ModuleType:
    spec = importlib.util.spec_from_file_location("targets", ROOT / "benchmarks" / "targets.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_table_judges_the_committed_results_as_stored() -> None:
    doc = json.loads((ROOT / "benchmarks" / "results.json").read_text())
    rows = _targets().judge(doc["results"])
    assert rows == doc["targets"] and len(rows) > 50


def test_missing_or_malformed_outputs_are_skipped() -> None:
    judge = _targets().judge
    assert all(row["met"] == "skipped" for row in judge({}))
    doc = json.loads((ROOT / "benchmarks" / "results.json").read_text())
    broken = {name: {"unexpected": [1, 2]} for name in doc["results"]}
    rows = judge(broken)
    assert rows and all(row["met"] == "skipped" for row in rows)
