"""The command line through Typer's CliRunner: exit codes, summaries and written files."""

from __future__ import annotations

import hashlib
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import spacearm_cli as sa
from spacearm_cli.cli import app
from tests.reference import PAPER_DH, PAPER_EE, ref_points

ROOT = Path(__file__).resolve().parent.parent
CASE2 = ROOT / "scenarios" / "xie2020_case2.yaml"
runner = CliRunner()


def test_help_lists_commands_and_options() -> None:
    result = runner.invoke(app, ["--help"])
    assert result.exit_code == 0
    for command in ("validate", "show"):
        assert command in result.output
    result = runner.invoke(app, ["show", "--help"])
    assert result.exit_code == 0 and "--out" in result.output


def test_version() -> None:
    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0 and result.output.startswith("spacearm ")


def test_python_dash_m_runs_the_command_line() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "spacearm_cli", "--version"], cwd=ROOT, capture_output=True, text=True
    )
    assert result.returncode == 0 and result.stdout.startswith("spacearm "), result.stderr


def test_validate_reports_start_clearance_and_target() -> None:
    result = runner.invoke(app, ["validate", str(CASE2)])
    assert result.exit_code == 0, result.output
    out = result.stdout
    assert "7 revolute" in out
    assert "2.800 m" in out  # reach
    assert "(-0.8600, 1.8100, 0.8300) m" in out  # start end-effector = p_Es
    assert "0.0204 m (link 5 – obstacle 3)" in out  # start clearance and the closest pair
    assert "0.873 m" in out  # target distance from joint 1


def test_show_writes_a_png(tmp_path: Path) -> None:
    out = tmp_path / "figs" / "scene.png"
    result = runner.invoke(app, ["show", str(CASE2), "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in out.parent.iterdir()] == ["scene.png"]  # no temporary file left behind


@pytest.mark.parametrize(("suffix", "magic"), [(".svg", b"<?xml"), (".pdf", b"%PDF")])
def test_show_writes_the_format_its_suffix_names(tmp_path: Path, suffix: str, magic: bytes) -> None:
    out = tmp_path / f"scene{suffix}"
    result = runner.invoke(app, ["show", str(CASE2), "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[: len(magic)] == magic


def test_show_refuses_a_format_it_cannot_write(tmp_path: Path) -> None:
    out = tmp_path / "scene.bmp"
    result = runner.invoke(app, ["show", str(CASE2), "--out", str(out)])
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert result.exit_code == 2 and len(lines) == 1 and ".png, .svg, .pdf" in lines[0], result.output
    assert not out.exists()


def test_joint_positions_draws_the_end_effector_in_a_colour_no_joint_has(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """joint_positions.png: the end-effector's line is black, and no two of its lines share a colour
    (joint 4 and the end-effector were both red)."""
    import matplotlib.colors as mcolors

    from spacearm_cli.report import figures

    kept: dict[str, object] = {}
    monkeypatch.setattr(figures, "save_figure", lambda fig, path: kept.__setitem__(path.name, fig))
    run = sa.plan(CASE2, seed=1)
    figures.plan_figures(run.problem, run.result, run.path, tmp_path, "case2")
    fig = kept["joint_positions.png"]
    colours = [mcolors.to_hex(line.get_color()) for line in fig.axes[0].get_lines()]  # type: ignore[attr-defined]
    assert colours[-1] == "#000000" and len(set(colours)) == len(colours)


def test_a_plan_leaves_no_file_of_an_earlier_plan_in_its_folder(tmp_path: Path) -> None:
    """A success, then a failure (one iteration) into the same folder: the success's trajectory.csv and
    figures are gone, and the folder holds what the failed plan wrote; --no-plots leaves no figures."""
    out = tmp_path / "run"
    first = runner.invoke(app, ["plan", str(CASE2), "--out", str(out)])
    assert first.exit_code == 0 and (out / "trajectory.csv").is_file() and (out / "arm_path.png").is_file()
    failed = runner.invoke(app, ["plan", str(CASE2), "--out", str(out), "--max-iterations", "1"])
    assert failed.exit_code == 1, failed.output
    names = sorted(p.name for p in out.iterdir())
    assert "trajectory.csv" not in names and "arm_path.png" not in names and "path.json" in names
    again = runner.invoke(app, ["plan", str(CASE2), "--out", str(out), "--no-plots"])
    assert again.exit_code == 0
    assert sorted(p.name for p in out.iterdir()) == ["path.json", "trajectory.csv"]


def _plan(tmp_path: Path, name: str, *args: str):
    out = tmp_path / name
    return runner.invoke(app, ["plan", str(CASE2), "--out", str(out), *args]), out


def test_plan_writes_path_json_and_the_four_figures(tmp_path: Path) -> None:
    result, out = _plan(tmp_path, "a", "--seed", "3")
    assert result.exit_code == 0, result.output
    doc = json.loads((out / "path.json").read_text())
    for key in ("schema_version", "scenario", "planner", "success", "stats", "timing", "path", "tree"):
        assert key in doc
    assert doc["success"] is True and doc["planner"]["seed"] == 3
    assert doc["scenario"]["sha256"] == hashlib.sha256(CASE2.read_bytes()).hexdigest()
    for key in (
        "iterations",
        "tree_nodes",
        "path_nodes",
        "ee_path_length_m",
        "joint_path_length_rad",
        "min_clearance_m",
    ):
        assert key in doc["stats"]
    first, last = doc["path"][0], doc["path"][-1]
    assert first["joints_deg"] == [0, -90, 180, -90, 0, 90, 90]
    assert len(first["joint_positions"]) == 8 and first["joint_positions"][-1] == first["end_effector"]
    assert np.allclose(first["end_effector"], [-0.86, 1.81, 0.83], atol=1e-9)
    assert np.linalg.norm(np.array(last["end_effector"]) - [-0.26, 0.28, 0.72]) <= 0.02
    # FK of every stored configuration reproduces its stored joint positions.
    for node in doc["path"]:
        q = np.radians(node["joints_deg"])
        np.testing.assert_allclose(ref_points(PAPER_DH, PAPER_EE, q), node["joint_positions"], atol=1e-12)
    assert len(doc["tree"]["end_effector"]) == len(doc["tree"]["parent"]) == doc["stats"]["tree_nodes"]
    assert sorted(p.name for p in out.iterdir()) == [
        "arm_path.png",
        "joint_angles.png",
        "joint_positions.png",
        "motion.gif",
        "path.json",
        "trajectory.csv",
        "trajectory.png",
        "tree.png",
        "view.html",
    ]


def test_plan_same_seed_same_bytes_except_timing(tmp_path: Path) -> None:
    docs = []
    for name in ("a", "b"):
        result, out = _plan(tmp_path, name, "--seed", "5", "--no-plots")
        assert result.exit_code == 0
        doc = json.loads((out / "path.json").read_text())
        doc.pop("timing")
        docs.append(json.dumps(doc))
    assert docs[0] == docs[1]
    raw_a = (tmp_path / "a" / "path.json").read_text()
    raw_b = (tmp_path / "b" / "path.json").read_text()
    strip = lambda s: re.sub(r'"(planning|compile)_s": [0-9.e-]+', "", s)  # noqa: E731
    assert strip(raw_a) == strip(raw_b)


def test_plan_failure_writes_reason_and_exits_1(tmp_path: Path) -> None:
    result, out = _plan(tmp_path, "f", "--max-iterations", "3", "--no-goal-connect", "--no-plots")
    assert result.exit_code == 1
    doc = json.loads((out / "path.json").read_text())
    assert doc["success"] is False and doc["path"] == []
    assert "iteration budget ran out after 3 iterations" in doc["reason"]


def test_plan_time_limit_is_stated(tmp_path: Path) -> None:
    result, out = _plan(
        tmp_path, "t", "--time-limit", "1e-9", "--no-goal-connect", "--goal-bias", "0", "--no-plots"
    )  # (0 is refused, as in the file: the limit is positive)
    doc = json.loads((out / "path.json").read_text())
    fired = doc["stats"]["time_limit_fired"]
    if doc["success"]:  # it may finish inside the first compiled chunk
        assert result.exit_code == 0 and fired is False
    else:
        assert result.exit_code == 1 and doc["status"] == "time_limit" and "time limit" in doc["reason"]
        assert fired is True


def test_plan_default_scenario_is_the_packaged_case2(tmp_path: Path) -> None:
    out = tmp_path / "d"
    result = runner.invoke(app, ["plan", "--out", str(out), "--no-plots"])
    assert result.exit_code == 0, result.output
    assert json.loads((out / "path.json").read_text())["scenario"]["name"] == "xie2020-case2"


def test_plan_bad_input_writes_nothing(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(CASE2.read_text().replace("step: 0.2", "step: -0.2"))
    out = tmp_path / "o"
    result = runner.invoke(app, ["plan", str(bad), "--out", str(out)])
    assert result.exit_code == 2 and not out.exists()
    assert "planner.step" in result.stderr


def test_compare_reports_each_setting_and_writes_json_and_png(tmp_path: Path) -> None:
    out = tmp_path / "cmp"
    result = runner.invoke(
        app,
        ["compare", str(CASE2), "--seeds", "3", "--workers", "1", "--goal-bias", "0,0.01", "--out", str(out)],
    )
    assert result.exit_code == 0, result.output
    doc = json.loads((out / "compare.json").read_text())
    assert doc["seeds"] == [0, 1, 2]
    assert [(row["goal_bias"], row["runs"]) for row in doc["summary"]] == [(0.0, 3), (0.01, 3)]
    assert len(doc["records"]) == 6
    for row in doc["summary"]:
        assert row["success_rate"] == row["successes"] / 3
        if row["successes"]:
            stats = row["tree_nodes"]
            assert stats["q25"] <= stats["median"] <= stats["q75"]
    # A compare run with seed s is the same run as `plan --seed s`.
    r0 = next(r for r in doc["records"] if r["goal_bias"] == 0.01 and r["seed"] == 2)
    _, plan_out = _plan(tmp_path, "p", "--seed", "2", "--no-plots")
    plan_doc = json.loads((plan_out / "path.json").read_text())
    assert (
        plan_doc["stats"]["tree_nodes"] == r0["tree_nodes"]
        and plan_doc["stats"]["iterations"] == r0["iterations"]
    )
    assert (out / "compare.png").read_bytes()[:4] == b"\x89PNG"


def test_compare_rejects_a_bad_goal_bias_list(tmp_path: Path) -> None:
    result = runner.invoke(app, ["compare", str(CASE2), "--goal-bias", "0,1.5", "--out", str(tmp_path / "x")])
    assert result.exit_code == 2
    assert not (tmp_path / "x").exists()


def test_bench_ik_tables_json_and_figures(tmp_path: Path) -> None:
    out = tmp_path / "bik"
    result = runner.invoke(
        app, ["bench-ik", str(CASE2), "--targets", "20", "--max-iterations", "200", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    for title in ("Table 3", "Table 4", "20 random reachable targets"):
        assert title in result.stdout
    doc = json.loads((out / "bench_ik.json").read_text())
    assert [r["operations"] for r in doc["table3"]] == [1, 10, 100]
    assert [r["paper_time_s"] for r in doc["table3"]] == [0.00047, 0.0045, 0.048]
    table4 = {r["solver"]: r for r in doc["table4"]}
    assert not table4["fabrik-paper"]["converged"] and table4["dls"]["converged"]
    assert len(doc["records"]) == 5 * 20
    assert all(r["within_limits"] for r in doc["records"])
    assert {r["solver"] for r in doc["summary"]} == {"fabrik-paper", "fabrik", "dls", "ccd", "jt"}
    for name in ("ik_error_curves.png", "ik_distributions.png"):
        assert (out / name).read_bytes()[:4] == b"\x89PNG"


def test_bench_ik_rejects_an_unknown_solver(tmp_path: Path) -> None:
    result = runner.invoke(app, ["bench-ik", "--solvers", "dls,newton", "--out", str(tmp_path / "x")])
    assert result.exit_code == 2 and not (tmp_path / "x").exists()


def _without_obstacles(tmp_path: Path) -> Path:
    text = CASE2.read_text()
    start = text.index("obstacles:")
    end = text.index("planner:")
    path = tmp_path / "free.yaml"
    path.write_text(text[:start] + "obstacles: []\n" + text[end:])
    return path


def test_plan_and_compare_without_obstacles(tmp_path: Path) -> None:
    scenario = _without_obstacles(tmp_path)
    out = tmp_path / "p"
    result = runner.invoke(app, ["plan", str(scenario), "--out", str(out)])
    assert result.exit_code == 0, result.output
    doc = json.loads((out / "path.json").read_text())
    stats = doc["stats"]  # with no obstacles, the least clearance is the links' to each other
    assert doc["success"] and stats["min_clearance_m"] == pytest.approx(stats["min_self_clearance_m"])
    assert "self-clearance" in result.stdout and "(links " in result.stdout
    args = ["--seeds", "2", "--workers", "1", "--out", str(tmp_path / "c")]
    result = runner.invoke(app, ["compare", str(scenario), *args])
    assert result.exit_code == 0, result.output


def test_compare_when_every_run_fails(tmp_path: Path) -> None:
    out = tmp_path / "c"
    args = [
        "--seeds",
        "2",
        "--workers",
        "1",
        "--max-iterations",
        "20",
        "--no-goal-connect",
        "--out",
        str(out),
    ]
    result = runner.invoke(app, ["compare", str(CASE2), *args])
    assert result.exit_code == 0, result.output
    doc = json.loads((out / "compare.json").read_text())
    assert all(row["successes"] == 0 and row["tree_nodes"] is None for row in doc["summary"])
    assert (out / "compare.png").exists()


def test_unwritable_output_is_one_line_exit_2(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    result = runner.invoke(app, ["plan", str(CASE2), "--out", str(blocker / "sub"), "--no-plots"])
    assert result.exit_code == 2
    assert "cannot write" in result.stderr and "Traceback" not in result.output


FREE_FLOATING = ROOT / "scenarios" / "xie2020_free_floating.yaml"


def test_plan_free_floating_writes_base_poses_and_the_base_figure(tmp_path: Path) -> None:
    from spacearm_cli.core.verify.geometry import place_np

    out = tmp_path / "ff"
    result = runner.invoke(app, ["plan", str(FREE_FLOATING), "--seed", "2", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "spacecraft motion" in result.stdout and "turned" in result.stdout
    doc = json.loads((out / "path.json").read_text())
    assert doc["success"] and doc["planner"]["base"] == "free-floating"
    base = doc["stats"]["base"]
    assert 0.0 < base["attitude_change_deg"] <= base["max_attitude_change_deg"]
    assert 0.0 < base["displacement_m"] <= base["max_displacement_m"]
    assert doc["path"][0]["base"]["quat_wxyz"] == [1.0, 0.0, 0.0, 0.0]
    for node in doc["path"]:  # FK placed by the stored base pose reproduces the stored positions (Σ_I)
        quat, r_b = np.array(node["base"]["quat_wxyz"]), np.array(node["base"]["position_m"])
        assert abs(np.linalg.norm(quat) - 1.0) < 1e-14
        P_b = ref_points(PAPER_DH, PAPER_EE, np.radians(node["joints_deg"]))
        np.testing.assert_allclose(
            place_np(P_b[None], quat[None], r_b[None])[0], node["joint_positions"], atol=1e-12
        )
    final = np.array(doc["path"][-1]["base"]["quat_wxyz"])
    angle = np.degrees(2 * np.arctan2(np.linalg.norm(final[1:]), final[0]))
    assert abs(angle - base["attitude_change_deg"]) < 1e-9
    assert (out / "base_motion.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.slow
def test_compare_fixed_and_free_floating_with_and_without_rns(tmp_path: Path) -> None:
    out = tmp_path / "cmp"
    settings = ["--goal-bias", "0.01", "--bases", "fixed,free-floating", "--reaction-null-space", "off,on"]
    settings += ["--workers", "1"]
    result = runner.invoke(app, ["compare", str(FREE_FLOATING), "--seeds", "2", *settings, "--out", str(out)])
    assert result.exit_code == 0, result.output
    doc = json.loads((out / "compare.json").read_text())
    settings = [row["setting"] for row in doc["summary"]]
    assert settings == ["p_goal=0.01", "p_goal=0.01, free-floating", "p_goal=0.01, free-floating, RNS"]
    fixed, free, rns = doc["summary"]
    assert fixed["attitude_change_deg"] is None and fixed["base"] == "fixed"
    assert free["attitude_change_deg"]["median"] > 0 and rns["reaction_null_space"] is True
    bad = runner.invoke(app, ["compare", str(CASE2), "--bases", "free-floating", "--out", str(out)])
    assert bad.exit_code == 2 and "--bases free-floating: needs base: type: free_floating" in bad.stderr
    bad = runner.invoke(app, ["compare", str(CASE2), "--bases", "wobbly", "--out", str(out)])
    assert bad.exit_code == 2


def test_plan_writes_a_timed_trajectory_within_the_limits(tmp_path: Path) -> None:
    result, out = _plan(tmp_path, "t", "--seed", "2", "--no-plots")
    assert result.exit_code == 0, result.output
    doc = json.loads((out / "path.json").read_text())
    traj = doc["trajectory"]
    assert traj["mode"] == "polyline" and traj["checks"]["passed"] and traj["file"] == "trajectory.csv"
    assert len(traj["node_times_s"]) == doc["stats"]["path_nodes"]
    rows = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    text = (out / "trajectory.csv").read_text()
    header = text.splitlines()[0].split(",")
    assert not re.search(r"(^|,)-0(,|$)", text, re.M)  # a zero is written 0, never -0
    assert (
        header[:2] == ["t_s", "q1_deg"]
        and header[-1] == "qdd7_deg_s2"
        and rows.shape == (traj["samples"], 22)
    )
    assert np.max(np.abs(rows[:, 8:15])) <= 30.0 * (1 + 1e-6)  # deg/s, the scenario's default limit
    assert np.max(np.abs(rows[:, 15:22])) <= 60.0 * (1 + 1e-6)
    np.testing.assert_allclose(rows[0, 1:8], doc["path"][0]["joints_deg"], atol=1e-6)
    np.testing.assert_allclose(rows[-1, 1:8], doc["path"][-1]["joints_deg"], atol=1e-6)
    dt = traj["sample_dt_s"]
    assert traj["duration_s"] <= rows[-1, 0] + 1e-9 < traj["duration_s"] + dt  # the first sample at or past T
    np.testing.assert_allclose(np.diff(rows[:, 0]), dt, rtol=1e-9)  # a fixed sample rate
    none = runner.invoke(
        app, ["plan", str(CASE2), "--trajectory", "none", "--no-plots", "--out", str(tmp_path / "n")]
    )
    assert none.exit_code == 0 and not (tmp_path / "n" / "trajectory.csv").exists()
    bad = runner.invoke(app, ["plan", str(CASE2), "--trajectory", "wobbly", "--out", str(tmp_path / "b")])
    assert bad.exit_code == 2 and not (tmp_path / "b").exists()


def test_trajectory_limits_are_validated(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(CASE2.read_text() + "trajectory:\n  max_velocity: [10, 20]\n")
    result = runner.invoke(app, ["validate", str(path)])
    assert result.exit_code == 2
    assert "trajectory.max_velocity: expected one limit or 7 (one per joint), got 2" in result.stderr
    path.write_text(CASE2.read_text() + "trajectory:\n  max_acceleration: -1\n")
    result = runner.invoke(app, ["validate", str(path)])
    assert result.exit_code == 2 and "trajectory.max_acceleration" in result.stderr


def test_plan_rrt_star_reports_its_warm_start(tmp_path: Path) -> None:
    result, out = _plan(tmp_path, "star", "--algorithm", "rrt-star", "--no-plots")
    assert result.exit_code == 0, result.output
    assert "warm start" in result.output and "RRT-Connect" in result.output
    doc = json.loads((out / "path.json").read_text())
    warm = doc["stats"]["warm_start"]
    assert doc["planner"]["algorithm"] == "rrt-star" and doc["planner"]["joint_step_rad"] == 0.5
    assert warm["rrt_connect_iterations"] >= 1 and doc["stats"]["first_solution_iteration"] == 0
    # RRT* started from RRT-Connect's path and never lengthens it.
    assert doc["stats"]["joint_path_length_rad"] <= warm["initial_joint_path_length_rad"] * (1 + 1e-12)


def test_figures_draw_the_end_effector_along_the_edges_not_the_chords() -> None:
    from spacearm_cli.core.floating.pose import IDENTITY_POSE, placed_joint_positions
    from spacearm_cli.core.planning.plan import plan
    from spacearm_cli.report.motion import ee_along_path
    from tests.core.joint_planning import floating_paper_problem, options_for, paper_problem

    for problem in (paper_problem(), floating_paper_problem()):
        result = plan(problem, options_for(problem, "rrt"), np.random.default_rng(0))
        Q, B = result.tree_q[result.path], result.tree_base[result.path]
        curve = ee_along_path(problem, Q, B, per_edge=8)
        nodes = placed_joint_positions(problem.chain.arrays, Q, B)[:, -1]
        assert curve.shape == (8 * (len(Q) - 1) + 1, 3)
        # Every 8th sample is a node (the base integrated along the edge lands on the stored pose).
        np.testing.assert_allclose(curve[::8], nodes, atol=1e-8)
    # Fixed base: the samples are FK of the straight joint-space edge's configurations.
    problem = paper_problem()
    Q = np.stack([problem.q_start, problem.q_start + 1.0])
    mid = ee_along_path(problem, Q, np.tile(IDENTITY_POSE, (2, 1)), per_edge=2)[1]
    np.testing.assert_allclose(mid, ref_points(PAPER_DH, PAPER_EE, problem.q_start + 0.5)[-1], atol=1e-12)
