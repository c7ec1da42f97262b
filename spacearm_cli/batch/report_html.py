"""report.html of `spacearm batch`: the per-scenario table, success rates, planning-time and path-length
distributions, and every failed run with the command that reproduces it. One offline file (plotly.js
bundled once)."""

from __future__ import annotations

import html
import re
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from spacearm_cli.batch.jobs import BatchRecord, Entry

STATUS_COLOURS = {"passed": "#1a7f37", "failed": "#cf222e", "error": "#9a6700", "skipped": "#6e7781"}

STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5em 2em; color: #1f2328; }
h1 { font-size: 1.4em; } h2 { font-size: 1.15em; margin-top: 1.6em; }
table { border-collapse: collapse; font-size: 0.9em; }
th, td { border-bottom: 1px solid #d0d7de; padding: 0.3em 0.7em; text-align: right; vertical-align: top; }
th { background: #f6f8fa; } td.text, th.text { text-align: left; }
code { background: #f6f8fa; padding: 0.1em 0.3em; border-radius: 3px; font-size: 0.85em; }
.status { font-weight: 600; } .note { color: #57606a; font-size: 0.9em; }
"""


def _e(x: object) -> str:
    return html.escape(str(x), quote=True)


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "scenario"


def _ms(stat: dict[str, float] | None) -> str:
    return "–" if stat is None else f"{1e3 * stat['median']:.2f} / {1e3 * stat['p95']:.2f}"


def _num(stat: dict[str, float] | None, fmt: str = "{:.0f}") -> str:
    return "–" if stat is None else f"{fmt.format(stat['median'])} / {fmt.format(stat['p95'])}"


def _table(entries: Sequence[Entry], summaries: Sequence[dict[str, Any]], failed: dict[int, list]) -> str:
    rows = []
    for e, s in zip(entries, summaries, strict=True):
        st = s["stats"]
        colour = STATUS_COLOURS.get(s["status"], "#1f2328")
        runs = "–" if st is None else f"{st['successes']}/{st['runs']}"
        clearance = "–"
        if st is not None and st["min_clearance_m"] is not None:
            clearance = f"{1e3 * st['min_clearance_m']['min']:.1f}"
        failures = failed.get(e.index, [])
        link = f' · <a href="#{_slug(s["name"])}">{len(failures)} failed runs</a>' if failures else ""
        rows.append(
            "<tr>"
            f'<td class="text">{_e(s["name"])}<br><span class="note">{_e(s["file"])}</span></td>'
            f'<td class="text">{_e(e.planner)}</td>'
            f'<td class="text status" style="color:{colour}">{_e(s["status"])}</td>'
            f"<td>{runs}{link}</td>"
            f"<td>{_ms(None if st is None else st['planning_s'])}</td>"
            f"<td>{_num(None if st is None else st['iterations'])}</td>"
            f"<td>{_num(None if st is None else st['ee_path_length_m'], '{:.2f}')}</td>"
            f"<td>{clearance}</td>"
            f'<td class="text note">{_e(s["reason"])}</td>'
            "</tr>"
        )
    head = (
        '<tr><th class="text">scenario</th><th class="text">planner</th><th class="text">status</th>'
        "<th>verified paths</th><th>planning [ms]<br>median / p95</th><th>iterations<br>median / p95</th>"
        "<th>end-effector path [m]<br>median / p95</th><th>least clearance [mm]</th>"
        '<th class="text">expectations</th></tr>'
    )
    return f"<table>{head}{''.join(rows)}</table>"


def _figures(
    entries: Sequence[Entry], summaries: Sequence[dict[str, Any]], records: Sequence[BatchRecord]
) -> str:
    """Success rates, then planning-time and path-length boxes per scenario (plotly, bundled once)."""
    import plotly.io as pio

    names = [s["name"] for s in summaries if s["stats"] is not None]
    keyed = [e for e, s in zip(entries, summaries, strict=True) if s["stats"] is not None]
    if not names:
        return '<p class="note">No scenario ran.</p>'
    rates = [100.0 * s["stats"]["success_rate"] for s in summaries if s["stats"] is not None]
    by_key: dict[tuple[str, str], list] = {}
    for r in records:
        by_key.setdefault(r.key, []).append(r.run)
    points = "all" if len(records) <= 50 * len(names) else "outliers"  # every run while they are few
    common = {"margin": {"l": 60, "r": 20, "t": 40, "b": 90}, "height": 400, "showlegend": False}
    success = {
        "data": [{"type": "bar", "x": names, "y": rates, "marker": {"color": "#2da44e"}}],
        "layout": {**common, "title": {"text": "verified paths [% of runs]"}, "yaxis": {"range": [0, 100]}},
    }
    times = {
        "data": [
            {
                "type": "box",
                "name": n,
                "y": [1e3 * r.planning_s for r in by_key.get(e.key, [])],
                "boxpoints": points,
            }
            for n, e in zip(names, keyed, strict=True)
        ],
        "layout": {**common, "title": {"text": "planning time [ms], every run"}, "yaxis": {"type": "log"}},
    }
    lengths = {
        "data": [
            {
                "type": "box",
                "name": n,
                "y": [r.ee_path_length_m for r in by_key.get(e.key, []) if r.success],
                "boxpoints": points,
            }
            for n, e in zip(names, keyed, strict=True)
        ],
        "layout": {**common, "title": {"text": "end-effector path length [m], verified paths"}},
    }
    parts = []
    for k, fig in enumerate((success, times, lengths)):
        parts.append(
            pio.to_html(
                fig,
                full_html=False,
                include_plotlyjs=k == 0,
                validate=False,
                div_id=f"batch-figure-{k}",
                config={"displaylogo": False},
            )
        )
    return "\n".join(parts)


def _failures(entries: Sequence[Entry], summaries: Sequence[dict[str, Any]], failed: dict[int, list]) -> str:
    out = []
    for e, s in zip(entries, summaries, strict=True):
        runs = failed.get(e.index, [])
        if not runs:
            continue
        algorithm = f" --algorithm {e.planner}" if e.algorithm is not None else ""
        items = "".join(
            f"<li>seed {r.seed}: {_e(r.error or r.status)}"
            + ("" if r.best_distance_m is None else f", closest {r.best_distance_m:.4f} m")
            + f", {r.iterations} iterations"
            f" — <code>spacearm plan {_e(e.file)} --seed {r.seed}{_e(algorithm)}</code></li>"
            for r in runs
        )
        out.append(f'<h3 id="{_slug(s["name"])}">{_e(s["name"])}</h3><ul>{items}</ul>')
    if not out:
        return '<p class="note">Every run found a verified path.</p>'
    return "".join(out)


def batch_report_html(
    entries: Sequence[Entry], summaries: Sequence[dict[str, Any]], records: Sequence[BatchRecord], title: str
) -> str:
    """The whole report.html page."""
    index = {e.key: e.index for e in entries}
    failed: dict[int, list] = {}
    for r in records:
        if not r.run.success and r.key in index:
            failed.setdefault(index[r.key], []).append(r.run)
    for runs in failed.values():
        runs.sort(key=lambda run: run.seed)
    counts: dict[str, int] = {}
    for s in summaries:
        counts[s["status"]] = counts.get(s["status"], 0) + 1
    tally = ", ".join(
        f'<span class="status" style="color:{STATUS_COLOURS[k]}">{n} {k}</span>' for k, n in counts.items()
    )
    return (
        "<!DOCTYPE html>\n<html><head><meta charset='utf-8'>"
        f"<title>{_e(title)} · spacearm batch</title><style>{STYLE}</style></head><body>"
        f"<h1>spacearm batch</h1><p>{_e(title)}</p><p>Scenarios: {tally}.</p>"
        "<h2>Scenarios</h2>"
        f"{_table(entries, summaries, failed)}"
        '<p class="note">A verified path is a path found and passed by the independent verifier. '
        "Planning time and iterations are over every run; path length over the verified ones.</p>"
        f"<h2>Distributions</h2>{_figures(entries, summaries, records)}"
        f"<h2>Failed runs</h2>{_failures(entries, summaries, failed)}"
        "</body></html>\n"
    )
