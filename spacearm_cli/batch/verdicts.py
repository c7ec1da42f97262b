"""Judging a batch: per-scenario statistics, the scenario's `expect:` block, and the exit code."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from spacearm_cli.batch.jobs import BatchRecord, Entry
from spacearm_cli.report.records import RunRecord
from spacearm_cli.scenario import Expect

# ---------------------------------------------------------------------------------------------
# Judging: per-scenario statistics and the scenario's expectations.


def _stat(values: Sequence[float]) -> dict[str, float] | None:
    if not values:
        return None
    median, p95 = np.percentile(np.asarray(values, dtype=np.float64), [50, 95])
    return {"median": float(median), "p95": float(p95)}


def scenario_stats(runs: Sequence[RunRecord]) -> dict[str, Any]:
    """Success rate; median and p95 of planning time and iterations over all runs, and of path length
    over the successful ones; the least and the median clearance of the verified paths (None = no
    obstacles)."""
    ok = [r for r in runs if r.success]
    clearances = [r.min_clearance_m for r in ok if r.min_clearance_m is not None]
    return {
        "runs": len(runs),
        "successes": len(ok),
        "success_rate": len(ok) / len(runs) if runs else 0.0,
        "planning_s": _stat([r.planning_s for r in runs]),
        "planning_s_total": float(sum(r.planning_s for r in runs)),
        "iterations": _stat([r.iterations for r in runs]),
        "ee_path_length_m": _stat([r.ee_path_length_m for r in ok if r.ee_path_length_m is not None]),
        "min_clearance_m": (
            {"min": float(min(clearances)), "median": float(np.median(clearances))} if clearances else None
        ),
    }


def _g(x: float | None) -> str:
    return "(no runs)" if x is None else f"{x:.4g}"


def check_expectations(expect: Expect | None, stats: dict[str, Any]) -> list[dict[str, Any]]:
    """Each declared expectation with its required and measured value, whether it holds, and one line."""
    if expect is None:
        return []
    checks = []

    def check(key: str, required: float, measured: float | None, met: bool, text: str) -> None:
        checks.append(
            {"expectation": key, "required": required, "measured": measured, "met": met, "text": text}
        )

    n, k = stats["runs"], stats["successes"]
    if expect.success_rate is not None:
        rate = stats["success_rate"]
        text = f"success rate {k}/{n} = {rate:.3g}, required >= {expect.success_rate:g}"
        check("success_rate", expect.success_rate, rate, rate >= expect.success_rate, text)
    if expect.max_median_iterations is not None:
        it = stats["iterations"]["median"] if stats["iterations"] else None
        text = f"median iterations {_g(it)}, required <= {expect.max_median_iterations}"
        met = it is not None and it <= expect.max_median_iterations
        check("max_median_iterations", expect.max_median_iterations, it, met, text)
    if expect.min_clearance is not None:
        c = stats["min_clearance_m"]
        if k == 0:
            text = f"least clearance: no verified path to measure, required >= {expect.min_clearance:g} m"
            check("min_clearance", expect.min_clearance, None, False, text)
        elif c is None:  # no obstacles: the clearance is infinite
            check("min_clearance", expect.min_clearance, None, True, "least clearance: no obstacles")
        else:
            text = f"least clearance {c['min']:.4g} m, required >= {expect.min_clearance:g} m"
            check("min_clearance", expect.min_clearance, c["min"], c["min"] >= expect.min_clearance, text)
    if expect.max_median_planning_s is not None:
        t = stats["planning_s"]["median"] if stats["planning_s"] else None
        text = f"median planning time {_g(t)} s, required <= {expect.max_median_planning_s:g} s"
        met = t is not None and t <= expect.max_median_planning_s
        check("max_median_planning_s", expect.max_median_planning_s, t, met, text)
    return checks


PASSED, FAILED, ERROR, SKIPPED = "passed", "failed", "error", "skipped"


def summarise(entries: Sequence[Entry], records: Sequence[BatchRecord]) -> list[dict[str, Any]]:
    """One summary per scenario: status (passed / failed / error / skipped), reason, stats, checks."""
    by_key: dict[tuple[str, str], list[RunRecord]] = {}
    for r in records:
        by_key.setdefault(r.key, []).append(r.run)
    out = []
    for e in entries:
        row: dict[str, Any] = {
            "name": e.name,
            "file": e.file,
            "sha256": e.loaded.sha256 if e.loaded is not None else None,
            "seeds": list(e.seeds),
        }
        if e.error is not None:
            row.update(status=ERROR, reason=e.error, stats=None, expectations=[])
        elif e.skipped is not None:
            row.update(status=SKIPPED, reason=e.skipped, stats=None, expectations=[])
        else:
            assert e.loaded is not None
            stats = scenario_stats(by_key.get(e.key, []))
            checks = check_expectations(e.loaded.scenario.expect, stats)
            missed = [c["text"] for c in checks if not c["met"]]
            if missed:
                status, reason = FAILED, "missed: " + "; ".join(missed)
            elif checks:
                status, reason = PASSED, "met: " + "; ".join(c["text"] for c in checks)
            else:
                status, reason = PASSED, f"no expectations declared; {stats['runs']} runs completed"
            errors = [r for r in by_key.get(e.key, []) if r.error is not None]
            if errors:  # runs that raised: a bug, reported before any expectation
                status = ERROR
                reason = (
                    f"{len(errors)} of {stats['runs']} runs raised an error (a bug in spacearm; seed "
                    f"{errors[0].seed}: {errors[0].error})"
                )
            row.update(status=status, reason=reason, stats=stats, expectations=checks, run_errors=len(errors))
        out.append(row)
    return out


def exit_code(summaries: Sequence[dict[str, Any]], interrupted: bool) -> int:
    """130 interrupted, 3 a run raised (a bug), 2 a bad scenario file, 1 a missed expectation, else 0."""
    if interrupted:
        return 130
    if any(s.get("run_errors") for s in summaries):
        return 3
    statuses = {s["status"] for s in summaries}
    if ERROR in statuses:
        return 2
    return 1 if FAILED in statuses else 0
