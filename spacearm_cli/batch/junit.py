"""The JUnit XML report of `spacearm batch`: one test case per scenario, as CI systems display them."""

from __future__ import annotations

import datetime as dt
import socket
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from typing import Any

from spacearm_cli.batch.verdicts import ERROR, FAILED, SKIPPED
from spacearm_cli.report.tables import printable


def _median_p95(v: dict[str, float] | None, unit: str) -> str:
    return "—" if v is None else f"median {v['median']:.4g}{unit}, p95 {v['p95']:.4g}{unit}"


def _stats_text(s: dict[str, Any]) -> str:
    """A scenario's summary as the plain text of its test case's <system-out>."""
    lines = [f"file: {s['file']}"] + ([f"sha256: {s['sha256']}"] if s["sha256"] else [])
    if s["seeds"]:
        lines.append(
            f"seeds: {s['seeds'][0]}..{s['seeds'][-1]} (spacearm plan FILE --seed S reproduces a run)"
        )
    st = s["stats"]
    if st is not None:
        c = st["min_clearance_m"]
        lines += [
            f"success: {st['successes']}/{st['runs']} ({st['success_rate']:.3g})",
            f"planning time: {_median_p95(st['planning_s'], ' s')}",
            f"iterations: {_median_p95(st['iterations'], '')}",
            f"end-effector path: {_median_p95(st['ee_path_length_m'], ' m')}",
            "clearance: " + ("—" if c is None else f"least {c['min']:.4g} m, median {c['median']:.4g} m"),
        ]
    lines += [("met: " if c["met"] else "MISSED: ") + c["text"] for c in s["expectations"]]
    lines.append(s["reason"])
    return "\n".join(lines) + "\n"


def junit_xml(summaries: Sequence[dict[str, Any]], wall_s: float, timestamp: dt.datetime) -> str:
    """The JUnit report: classname spacearm.batch, name = scenario, time = summed planning time [s]; a
    missed expectation is a <failure>, a bad file an <error>, a scenario that cannot run yet <skipped>."""
    counts = {k: sum(s["status"] == k for s in summaries) for k in (FAILED, ERROR, SKIPPED)}
    # The attributes of the common schema (Jenkins' junit-10.xsd): <testsuites> takes no `skipped`,
    # <testcase> no `file` (the file is in its <system-out>).
    attrs = {
        "tests": str(len(summaries)),
        "failures": str(counts[FAILED]),
        "errors": str(counts[ERROR]),
        "time": f"{wall_s:.3f}",
    }
    root = ET.Element("testsuites", {"name": "spacearm batch", **attrs})
    suite = ET.SubElement(
        root,
        "testsuite",
        {
            "name": "spacearm.batch",
            **attrs,
            "skipped": str(counts[SKIPPED]),
            "timestamp": timestamp.isoformat(timespec="seconds"),
            "hostname": socket.gethostname(),
        },
    )
    for s in summaries:
        planning = s["stats"]["planning_s_total"] if s["stats"] else 0.0
        case = ET.SubElement(
            suite, "testcase", {"classname": "spacearm.batch", "name": s["name"], "time": f"{planning:.6f}"}
        )
        if s["status"] == FAILED:
            missed = [c["text"] for c in s["expectations"] if not c["met"]]
            failure = ET.SubElement(case, "failure", {"message": s["reason"], "type": "ExpectationMissed"})
            failure.text = "\n".join(missed) + "\n"
        elif s["status"] == ERROR:
            kind = "RunError" if s.get("run_errors") else "ScenarioError"  # a run raised, or a bad file
            error = ET.SubElement(case, "error", {"message": s["reason"], "type": kind})
            error.text = s["reason"] + "\n"
        elif s["status"] == SKIPPED:
            ET.SubElement(case, "skipped", {"message": s["reason"]})
        ET.SubElement(case, "system-out").text = _stats_text(s)
    for element in root.iter():  # XML 1.0 has no control characters: a file name's ESC is written \x1b
        element.text = None if element.text is None else printable(element.text)
        for key, value in element.attrib.items():
            element.attrib[key] = printable(value)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"
