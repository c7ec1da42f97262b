"""view.html, motion.gif and their frames (`report.motion`), without a browser (tests/test_view_browser.py
loads the page in one)."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from spacearm_cli.cli import app
from spacearm_cli.core.shapes.capsule import capsule_mesh
from spacearm_cli.report.figures import label_spots, pose_nodes
from spacearm_cli.report.motion import MAX_FRAMES, motion_of
from spacearm_cli.report.view import DATA_ID, view_figure
from spacearm_cli.runner import Plan, run_plan, write_plan
from spacearm_cli.scenario import load_scenario, planner_options

ROOT = Path(__file__).resolve().parent.parent


def _plan(name: str, **overrides: Any) -> Plan:
    loaded = load_scenario(ROOT / "scenarios" / f"{name}.yaml")
    return run_plan(loaded, planner_options(loaded.scenario, **overrides), loaded.scenario.planner.seed)


@pytest.fixture(scope="module")
def case2() -> Plan:
    run = _plan("xie2020_case2")
    assert run.success
    return run


@pytest.fixture(scope="module")
def floating() -> Plan:
    run = _plan("xie2020_free_floating")
    assert run.success
    return run


def _data(html: str) -> dict[str, Any]:
    match = re.search(rf'<script type="application/json" id="{DATA_ID}">(.*?)</script>', html, re.S)
    assert match, "no data block"
    return json.loads(match.group(1))


def test_frames_follow_the_timed_trajectory(case2: Plan) -> None:
    m = motion_of(case2.problem, case2.path, case2.trajectory)
    assert m.timed and 2 <= m.t.shape[0] <= MAX_FRAMES
    duration, dt = case2.trajectory.duration, case2.loaded.scenario.trajectory.sample_dt
    assert m.t[0] == 0.0 and duration <= m.t[-1] + 1e-9 < duration + dt
    assert np.all(np.diff(m.t) > 0)
    np.testing.assert_allclose(m.points[0], case2.path.points[0], atol=1e-12)
    np.testing.assert_allclose(m.points[-1], case2.path.points[-1], atol=1e-9)
    assert m.where(0) == f"node 1 of {case2.path.nodes}"
    assert m.where(m.t.shape[0] - 1) == f"node {case2.path.nodes} of {case2.path.nodes}"
    # Each frame's joints lie on its edge's segment of the path.
    Q = case2.path.q
    for f in range(m.t.shape[0]):
        a, b = Q[m.edge[f]], Q[m.edge[f] + 1]
        s = np.dot(m.q[f] - a, b - a) / np.dot(b - a, b - a)
        np.testing.assert_allclose(m.q[f], a + s * (b - a), atol=1e-9)


def test_free_floating_frames_carry_the_integrated_base(floating: Plan) -> None:
    m = motion_of(floating.problem, floating.path, None)
    assert not m.timed
    nodes = np.flatnonzero(m.at_node >= 0)
    assert len(nodes) == floating.path.nodes
    for f in nodes:
        k = m.at_node[f]
        np.testing.assert_allclose(m.base[f], floating.path.base[k], atol=1e-9)
        np.testing.assert_allclose(m.points[f], floating.path.points[k], atol=1e-9)
    assert np.ptp(m.base[:, 4:], axis=0).max() > 1e-4  # the spacecraft moves


@given(
    a=st.lists(st.floats(-2, 2), min_size=3, max_size=3),
    d=st.lists(st.floats(-1, 1), min_size=3, max_size=3),
    r=st.floats(0.001, 0.5),
)
@settings(max_examples=60, deadline=None)
def test_capsule_mesh_lies_on_the_capsule(a: list[float], d: list[float], r: float) -> None:
    a_, b_ = np.array(a), np.array(a) + np.array(d)
    verts, tris = capsule_mesh(a_, b_, r)
    u = b_ - a_
    s = (
        np.clip(((verts - a_) @ u) / max(float(u @ u), 1e-300), 0.0, 1.0)
        if u @ u > 0
        else np.zeros(len(verts))
    )
    distance = np.linalg.norm(verts - (a_ + s[:, None] * u), axis=1)
    np.testing.assert_allclose(distance, r, rtol=1e-9, atol=1e-12)
    assert tris.min() == 0 and tris.max() == len(verts) - 1
    # A closed surface: every edge is shared by exactly two triangles.
    edges = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 2)


def test_view_figure_has_equal_fixed_axes_and_one_frame_per_sample(case2: Plan) -> None:
    figure, data = view_figure(case2.problem, case2.path, case2.result.tree_ee, case2.trajectory, case2.label)
    scene = figure["layout"]["scene"]
    spans = [np.ptp(scene[k]["range"]) for k in ("xaxis", "yaxis", "zaxis")]
    assert scene["aspectmode"] == "cube" and np.ptp(spans) < 1e-12
    frames = figure["frames"]
    assert len(frames) == len(data["frame_times"]) == len(figure["layout"]["sliders"][0]["steps"])
    arm = data["arm_trace"]
    n_vertices = len(figure["data"][arm]["x"])
    for frame in frames:
        assert frame["traces"] == data["moving_traces"]
        assert len(frame["data"][0]["x"]) == n_vertices  # the arm mesh keeps its triangles
        # Every point of every frame inside the fixed axis ranges (nothing leaves the view).
        for trace in frame["data"]:
            for k, axis in zip("xyz", ("xaxis", "yaxis", "zaxis"), strict=True):
                values = [v for v in trace[k] if v is not None]
                lo, hi = scene[axis]["range"]
                assert lo <= min(values) and max(values) <= hi
    assert "node 46 of 46" in frames[-1]["layout"]["title"]["text"]
    np.testing.assert_allclose(data["node_end_effector_m"], case2.path.points[:, -1], atol=0)


def test_pose_target_view_draws_the_target_frame() -> None:
    run = _plan("ssrms_berthing")
    figure, _ = view_figure(run.problem, run.path, run.result.tree_ee, run.trajectory, run.label)
    names = [t.get("name", "") for t in figure["data"]]
    assert any(n.startswith("target frame") for n in names)
    assert "end-effector frame" in names


def test_plan_writes_view_and_gif_and_view_rebuilds_it(case2: Plan, tmp_path: Path) -> None:
    import imageio.v3 as iio

    out = tmp_path / "plan"
    written = write_plan(case2, out)
    assert out / "view.html" in written and out / "motion.gif" in written
    html = (out / "view.html").read_text()
    # plotly.js is inside the page (it works offline): no script or style sheet is fetched.
    assert not re.search(r"<script[^>]*\ssrc=", html) and not re.search(r"<link[^>]*\shref=", html)
    assert len(html) > 3_000_000  # plotly.min.js itself
    planned = _data(html)

    gif = iio.imread(out / "motion.gif", index=None)
    meta = iio.immeta(out / "motion.gif", index=None)
    assert 20 <= gif.shape[0] <= 60 and max(gif.shape[1:3]) <= 500
    durations = [iio.immeta(out / "motion.gif", index=k)["duration"] for k in range(gif.shape[0])]
    assert 2000 <= sum(durations) <= 6000, durations  # 2-5 s of motion, a second held at the end
    assert meta.get("loop", 0) == 0
    assert (out / "motion.gif").stat().st_size < 1_500_000
    assert np.abs(gif[0].astype(int) - gif[-1].astype(int)).max() > 0  # it moves

    rebuilt = tmp_path / "rebuilt.html"
    result = CliRunner().invoke(app, ["view", str(out / "path.json"), "--out", str(rebuilt)])
    assert result.exit_code == 0, result.output
    again = _data(rebuilt.read_text())
    np.testing.assert_allclose(again["frame_times"], planned["frame_times"], atol=1e-9)
    np.testing.assert_allclose(again["frame_end_effector_m"], planned["frame_end_effector_m"], atol=1e-9)
    assert again["node_end_effector_m"] == planned["node_end_effector_m"]


def test_view_refuses_another_scenarios_path_and_bad_files(case2: Plan, tmp_path: Path) -> None:
    write_plan(case2, tmp_path, figures=False)
    runner = CliRunner()
    other = runner.invoke(
        app, ["view", str(tmp_path / "path.json"), "--scenario", str(ROOT / "scenarios" / "cluttered.yaml")]
    )
    assert other.exit_code == 2 and "planned from scenario 'xie2020-case2'" in other.output
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    result = runner.invoke(app, ["view", str(bad)])
    assert result.exit_code == 2 and "not a JSON file" in result.output
    assert "Traceback" not in result.output
    # A path.json of another arm (its joint positions do not follow from its angles) is refused.
    doc = json.loads((tmp_path / "path.json").read_text())
    doc["path"][-1]["joint_positions"][-1][0] += 0.01
    edited = tmp_path / "edited.json"
    edited.write_text(json.dumps(doc))
    result = runner.invoke(app, ["view", str(edited)])
    assert result.exit_code == 2 and "do not give its joint positions" in result.output


def test_failed_plan_view_shows_the_tree_and_leaves_no_gif(tmp_path: Path) -> None:
    success = _plan("xie2020_case2")
    write_plan(success, tmp_path)
    failed = _plan("xie2020_case2", max_iterations=3, goal_bias=0.0)
    assert not failed.success
    written = write_plan(failed, tmp_path)
    assert tmp_path / "view.html" in written
    assert not (tmp_path / "motion.gif").exists()  # the earlier success's animation is gone
    data = _data((tmp_path / "view.html").read_text())
    assert data["nodes"] == 0 and len(data["frame_times"]) == 1


def test_arm_path_draws_at_most_twelve_evenly_spaced_poses() -> None:
    for n in (1, 2, 5, 12, 13, 46, 86, 1000):
        k = pose_nodes(n)
        assert len(k) == min(n, 12) and k[0] == 0 and k[-1] == n - 1
        if len(k) > 2:
            gaps = np.diff(k)
            assert gaps.max() - gaps.min() <= 1


@given(st.lists(st.tuples(st.floats(0, 1), st.floats(0, 1), st.floats(0, 1)), min_size=1, max_size=40))
@settings(max_examples=60, deadline=None)
def test_labels_never_pile_up(points: list[tuple[float, float, float]]) -> None:
    places = [np.array(p) for p in points]
    extent = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    kept = label_spots(places, extent)
    assert kept[0] == 0
    for i in kept:
        for j in kept:
            if i != j:
                assert np.linalg.norm(places[i] - places[j]) >= 0.07 - 1e-12
    for k in set(range(len(places))) - set(kept):  # each one left out would overlap one kept
        assert min(np.linalg.norm(places[k] - places[j]) for j in kept) < 0.07


def _kept_figures(monkeypatch: pytest.MonkeyPatch) -> dict[str, Any]:
    """Figures the plotting functions would save, by file name, drawn but not written."""
    from spacearm_cli.report import figures

    kept: dict[str, Any] = {}

    def keep(fig: Any, path: Path) -> None:
        fig.canvas.draw()
        kept[path.name] = fig

    monkeypatch.setattr(figures, "save_figure", keep)
    return kept


def test_arm_path_has_a_colour_bar_and_the_end_effectors_in_its_legend(
    case2: Plan, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from spacearm_cli.report import figures

    kept = _kept_figures(monkeypatch)
    figures.plan_figures(case2.problem, case2.result, case2.path, tmp_path, case2.label)
    fig = kept["arm_path.png"]
    main, bar = fig.axes
    assert "path progress" in bar.get_ylabel()
    legend = [t.get_text() for t in main.get_legend().get_texts()]
    assert "end-effector at the 12 poses drawn" in legend and "target $p_{Ed}$" in legend
    assert "12 of the 46 path nodes" in main.get_title()
    arms = [line for line in main.get_lines() if line.get_linestyle() == "-" and len(line.get_xdata()) == 8]
    assert len(arms) == 12  # one 7-link polyline (8 points) per drawn pose


def test_compare_png_has_no_offset_axes(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """Settings whose path lengths differ by micrometres: the ticks read 1.647…, not 1e-5 + 1.6471."""
    import dataclasses

    from spacearm_cli.report.records import RunRecord
    from spacearm_cli.report.study_figures import compare_figure

    kept = _kept_figures(monkeypatch)
    base = RunRecord(
        algorithm="rrt", shortcut=False, goal_bias=0.01, goal_connect=True, base="fixed",
        reaction_null_space=None, seed=0, success=True, status="exact_solution", iterations=300,
        tree_nodes=200, path_nodes=40, planning_s=0.002, ee_path_length_m=1.6471, min_clearance_m=0.01,
        best_distance_m=0.0, joint_path_length_rad=3.0, joint_path_length_before_shortcut_rad=None,
        ee_path_length_before_shortcut_m=None, attitude_change_deg=None, base_displacement_m=None,
    )  # fmt: skip
    records = [
        (label, dataclasses.replace(base, seed=k, ee_path_length_m=1.6471 + 1e-6 * k + d))
        for label, d in (("a", 0.0), ("b", 3e-6))
        for k in range(5)
    ]
    compare_figure(records, tmp_path / "compare.png", "offsets")
    fig = kept["compare.png"]
    panels = [ax for ax in fig.axes if ax.get_visible()]
    assert any(ax.get_title() == "end-effector path [m]" for ax in panels)
    for ax in panels:
        assert ax.yaxis.get_offset_text().get_text() == "", ax.get_title()
