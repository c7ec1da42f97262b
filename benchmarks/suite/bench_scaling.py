"""Scaling: time per RRT iteration against obstacles, joints and tree size; nearest query against tree size.

1. Obstacles: the paper arm from the paper's start, M = 1 .. 1000 random mixed shapes, a third each of
   spheres (radius 0.05 m), capsules (0.15 m long, radius 0.03 m) and boxes (edges 0.05-0.15 m, any
   orientation), uniform in the reach sphere around joint 1 but none within 0.05 m of the start
   configuration's capsules (so the start is free). spacearm has no cylinder primitive: capsules stand in
   for cylinders (a URDF cylinder is read as the capsule that contains it). The target is put 10 m away
   (unreachable) so that every run spends its whole fixed budget of 2000 iterations (p_goal 0.01, step
   0.2 m, goal connection off, the default sampling box): time per iteration = `planning_s` / 2000,
   median over 9 seeds run round-robin over the points (so that load from other jobs spreads over all
   of them). Each scene runs twice in the same process: with the obstacles' bounding-sphere tree
   (`core.broad_phase`, used from 24 obstacles on) and with every obstacle checked one by one (the
   baseline); the target is a time per iteration at 1000 obstacles within 5x that at 30, with the tree.
   The fraction of iterations rejected by a collision and the certified edge check's steps per
   iteration are printed too: with many obstacles most extensions collide, and a colliding edge check
   stops early.
2. Joints: generated arms of N = 3 .. 30 revolute joints with the paper arm's total reach (2.8 m):
   modified-DH rows ``a = 0, alpha = +90/-90 deg alternating, d = 2.8/N`` (joint 1 at the base, the
   end-effector row ``d = 2.8/N``), link radius 0.01 m, start q = 0.3 rad on every joint, 3 random
   spheres of radius 0.1 m clear of the start; same fixed budget and unreachable target as above. Each
   arm runs twice: with self-collision checks (the default; its non-adjacent link pairs grow as N^2) and
   without them.
3. Tree size: the paper scene (its 3 obstacles) with the unreachable target, one run per budget
   B = 1000, 2000, 4000 .. 128 000 iterations and seed (same options as above). A run's first B
   iterations do not depend on its budget (the same seed grows the same tree), so the time per
   iteration between budgets B and 2B is ``(planning_s(2B) - planning_s(B)) / B`` at the tree size
   reached by then; median over the seeds (round-robin). The chunk's collision rejections and edge-check
   steps per iteration come from the same differences.
4. Nearest node: the octree index of `core.nearest` on RRT-grown trees of 10^2 .. 10^5 nodes
   (`bench_nearest.rrt_points`, the RRT's own growth), uniform queries in the root cube; median over
   repeats of a compiled loop of 20 000 queries, divided by the count; brute force in the same run;
   memory = the index's allocated and used bytes (the tree's own (K, 3) array not included).

Writes `scaling_obstacles.png`, `scaling_joints.png`, `scaling_tree.png` and `scaling_nearest.png` (log
axes) into out/bench/, or into benchmarks/ (the committed copies) with `--update`, or into `--png-dir`.
Other tools' curves (a `peers` series, say) go on the obstacle, joint and tree figures from
`--extra-series FILE`, a JSON object ``{"obstacles" | "joints" | "tree": {name: [{x_key: x,
"us_per_iteration": t}, ...]}}`` with x_key "obstacles", "joints" or "tree_nodes"; they are kept in
the `--json` document under "extra_series". `--replot FILE` redraws the figures from such a document
without measuring anything.

    python benchmarks/suite/bench_scaling.py [--quick] [--seeds 9] [--json FILE] [--png-dir DIR | --update]
        [--extra-series FILE] [--replot FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
from pathlib import Path
from typing import Any

import numpy as np
from bench_nearest import measure, rrt_points

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/: benchlib
from benchlib import load_line, machine_line, write_json

from spacearm_cli.core.broad_phase import sphere_tree
from spacearm_cli.core.planning.rrt.kernel import RRTOptions, plan_rrt
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.verify.distances import point_segment_distance_np as segment_distance_np
from spacearm_cli.core.verify.geometry import points_np, segments_np, world_clearance_np
from spacearm_cli.core.warmup import warm_up
from spacearm_cli.core.world import Shapes, box_row
from spacearm_cli.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "xie2020_case2.yaml"
BUDGET = 2000
OBSTACLE_COUNTS = (1, 3, 10, 30, 100, 300, 1000)
JOINT_COUNTS = (3, 5, 7, 10, 15, 20, 30)
TREE_SIZES = (100, 1_000, 10_000, 100_000)
TREE_BUDGETS = (1000, 2000, 4000, 8000, 16_000, 32_000, 64_000, 128_000)
QUICK_TREE_BUDGETS = TREE_BUDGETS[:5]
# The figures' x keys (the extra series' records give x under the same key).
X_KEYS = {"obstacles": "obstacles", "joints": "joints", "tree": "tree_nodes"}
REACH = 2.8  # [m], the paper arm's summed link lengths
NEAREST_TARGET_US = 2.0
OBSTACLE_RATIO_TARGET = 5.0  # time per iteration at 1000 obstacles over that at 30, with the tree
# The sweeps timed against a baseline: key -> (x values, printed width, baseline's key, its printed label).
PAIRED_SWEEPS = {
    "obstacles": (OBSTACLE_COUNTS, 5, "one_by_one", "one by one"),
    "joints": (JOINT_COUNTS, 3, "self_collision_off", "self-collision off"),
}


def random_free_spheres(
    chain: Chain, q: np.ndarray, m: int, radius: float, gap: float, rng: np.random.Generator
) -> np.ndarray:
    """m spheres (m, 4) of `radius`, uniform in the reach ball around joint 1, each at least `gap` [m]
    from the arm's capsules at configuration q (rejection sampling)."""
    P = points_np(chain, q[None, :])[0]
    reach = float(np.sum(np.linalg.norm(np.diff(P, axis=0), axis=1)))
    out: list[np.ndarray] = []
    while len(out) < m:
        c = rng.uniform(-1, 1, size=(4 * m + 16, 3)) * reach
        c = c[np.linalg.norm(c, axis=1) <= reach] + P[0]
        d = segment_distance_np(c[:, None, :], P[None, :-1], P[None, 1:]) - chain.link_radii[None, :]
        out.extend(c[d.min(axis=1) > radius + gap])
    centers = np.array(out[:m])
    return np.hstack([centers, np.full((m, 1), radius)])


def rrt_options(budget: int) -> RRTOptions:
    """The fixed-budget options of every scaling run (goal connection off, the target never reached)."""
    return RRTOptions(step=0.2, goal_bias=0.01, max_iterations=budget, goal_connect=False)


def per_iteration(problems: list[Problem], seeds: int) -> list[dict[str, float]]:
    """Per problem: median time per iteration over `seeds` runs of exactly BUDGET iterations, and counts
    per iteration. The runs go round-robin (seed 0 of every problem, then seed 1, ...) so that a burst of
    load from other jobs on the machine spreads over all the points instead of inflating one."""
    options = []
    for problem in problems:
        options.append(rrt_options(BUDGET))
        plan_rrt(problem, options[-1], np.random.default_rng(999))  # warm (compiled for this array layout)
    runs: list[list[Any]] = [[] for _ in problems]
    for seed in range(seeds):
        for k, problem in enumerate(problems):
            res = plan_rrt(problem, options[k], np.random.default_rng(seed))
            assert res.iterations == BUDGET, "the run stopped before its budget"
            runs[k].append(res)
    out = []
    for rs in runs:
        us = [1e6 * r.planning_s / r.iterations for r in rs]
        out.append(
            {
                "us_per_iteration": statistics.median(us),
                "us_per_iteration_min": min(us),
                "us_per_iteration_max": max(us),
                "collision_rejected_fraction": statistics.median(
                    r.rejected["collision"] / BUDGET for r in rs
                ),
                "edge_steps_per_iteration": statistics.median(r.edge_check_steps / BUDGET for r in rs),
                "tree_nodes": statistics.median(r.tree_ee.shape[0] for r in rs),
            }
        )
    return out


def unreachable(problem: Problem, obstacles: np.ndarray | Shapes, self_collision: bool = True) -> Problem:
    """The same arm and start with `obstacles`, the target 10 m from joint 1 (never reached)."""
    base = points_np(problem.chain, np.asarray(problem.q_start)[None, :])[0, 0]
    target = base + np.array([10.0, 0.0, 0.0])
    return Problem(problem.chain, problem.q_start, target, 0.02, obstacles, self_collision=self_collision)


def generated_arm(n: int) -> Chain:
    """N revolute joints, alternating twist +-90 deg, every link 2.8/N m long (modified DH)."""
    d = REACH / n
    rows = [[0.0, 0.0, 0.0, 0.0]] + [[0.0, np.pi / 2 * (1 if i % 2 else -1), d, 0.0] for i in range(1, n)]
    ee = [0.0, np.pi / 2 * (1 if n % 2 else -1), d, 0.0]
    return Chain.unlimited(rows, ee, 0.01)


def random_free_shapes(chain: Chain, q: np.ndarray, m: int, gap: float, rng: np.random.Generator) -> Shapes:
    """m mixed shapes (a third each of spheres, capsules and boxes; see the module docstring) uniform in the
    reach ball around joint 1, each at least `gap` [m] from the arm's capsules at configuration q."""
    P = points_np(chain, q[None, :])
    S = segments_np(chain, q[None, :])
    reach = float(np.sum(np.linalg.norm(np.diff(P[0], axis=0), axis=1)))
    counts = [m // 3, m // 3, m - 2 * (m // 3)]
    kept: list[list[np.ndarray]] = [[], [], []]
    while any(len(kept[k]) < counts[k] for k in range(3)):
        c = rng.uniform(-1, 1, size=(64, 3)) * reach
        c = c[np.linalg.norm(c, axis=1) <= reach] + P[0, 0]
        u = rng.normal(size=(c.shape[0], 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        rows = [
            np.column_stack([c, np.full(c.shape[0], 0.05)]),
            np.column_stack([c - 0.075 * u, c + 0.075 * u, np.full(c.shape[0], 0.03)]),
            np.array([box_row(x, rng.uniform(0.05, 0.15, 3), rng.uniform(-np.pi, np.pi, 3)) for x in c]),
        ]
        for k, kind in enumerate(("spheres", "capsules", "boxes")):
            for row in rows[k]:
                one = Shapes(**{kind: row[None, :]})
                probe = Problem(chain, q, np.zeros(3), 0.0, one, self_collision=False)
                if len(kept[k]) < counts[k] and world_clearance_np(probe, S)[0] > gap:
                    kept[k].append(row)
    spheres, capsules, boxes = (
        np.array(rows).reshape(-1, w) for rows, w in zip(kept, (4, 7, 16), strict=True)
    )
    return Shapes(spheres, capsules, boxes)


def one_by_one(problem: Problem) -> Problem:
    """`problem` with its obstacles' tree left out, so every obstacle is checked one by one (the baseline)."""
    object.__setattr__(problem, "tree", sphere_tree(problem.obstacles.arrays, min_shapes=10**9))
    return problem


def timed_pairs(
    problems: list[Problem], baselines: list[Problem], seeds: int, key: str
) -> list[dict[str, Any]]:
    """Per x of sweep `key` (PAIRED_SWEEPS): the time per iteration of its problem and of its baseline,
    all timed in one round-robin, each row printed (the obstacle and joint sweeps' common tail)."""
    xs, width, base_key, base_label = PAIRED_SWEEPS[key]
    timed = per_iteration(problems + baselines, seeds)
    k = len(xs)
    out = [{key: x, **r, base_key: base} for x, r, base in zip(xs, timed[:k], timed[k:], strict=True)]
    for r in out:
        print(
            f"  {key} {r[key]:>{width}}: {r['us_per_iteration']:8.2f} µs/iteration "
            f"({base_label} {r[base_key]['us_per_iteration']:8.2f})",
            flush=True,
        )
    return out


def scale_obstacles(paper: Problem, seeds: int, rng: np.random.Generator) -> list[dict[str, Any]]:
    q0 = np.asarray(paper.q_start)
    scenes = [random_free_shapes(paper.chain, q0, m, 0.05, rng) for m in OBSTACLE_COUNTS]
    problems = [unreachable(paper, s) for s in scenes]
    base = [one_by_one(unreachable(paper, s)) for s in scenes]
    return timed_pairs(problems, base, seeds, "obstacles")


def scale_joints(seeds: int, rng: np.random.Generator) -> list[dict[str, Any]]:
    """Per arm: the time per iteration with self-collision checks (the default) and without them (the
    non-adjacent link pairs grow as N^2, the rest of an iteration more slowly)."""
    problems, off = [], []
    for n in JOINT_COUNTS:
        chain = generated_arm(n)
        q0 = np.full(n, 0.3)
        obstacles = random_free_spheres(chain, q0, 3, 0.1, 0.05, rng)
        arm = Problem(chain, q0, np.zeros(3), 0.02, obstacles)
        problems.append(unreachable(arm, obstacles))
        off.append(unreachable(arm, obstacles, self_collision=False))
    return timed_pairs(problems, off, seeds, "joints")


def scale_tree(paper: Problem, seeds: int, budgets: tuple[int, ...]) -> list[dict[str, Any]]:
    """Per budget chunk (B_prev, B]: median time per iteration over the seeds, from the differences of
    runs of budgets B_prev and B with the same seed (see the module docstring), at the tree size reached
    by iteration B; plus the chunk's collision rejections and edge-check steps per iteration."""
    problem = unreachable(paper, paper.obstacles)
    plan_rrt(problem, rrt_options(budgets[0]), np.random.default_rng(999))  # warm
    runs: list[list[Any]] = [[] for _ in budgets]
    for seed in range(seeds):
        grown = np.empty((0, 3))
        for k, budget in enumerate(budgets):
            res = plan_rrt(problem, rrt_options(budget), np.random.default_rng(seed))
            assert res.iterations == budget, "the run stopped before its budget"
            # The differences below need the shorter run to be the start of the longer one.
            assert np.array_equal(res.tree_ee[: grown.shape[0]], grown), "the tree depends on the budget"
            grown = res.tree_ee
            runs[k].append(
                (res.planning_s, res.tree_ee.shape[0], res.rejected["collision"], res.edge_check_steps)
            )
    out = []
    for k, budget in enumerate(budgets):
        prev = runs[k - 1] if k else [(0.0, 1, 0, 0)] * seeds
        width = budget - (budgets[k - 1] if k else 0)
        chunk = [
            [(b - a) / width for a, b in zip(r0, r1, strict=True)]
            for r0, r1 in zip(prev, runs[k], strict=True)
        ]
        us = [1e6 * c[0] for c in chunk]
        out.append(
            {
                "iterations": budget,
                "chunk_iterations": width,
                "tree_nodes": statistics.median(r[1] for r in runs[k]),
                "tree_nodes_chunk_start": statistics.median(r[1] for r in prev),
                "us_per_iteration": statistics.median(us),
                "us_per_iteration_min": min(us),
                "us_per_iteration_max": max(us),
                "us_per_iteration_cumulative": statistics.median(1e6 * r[0] / budget for r in runs[k]),
                "collision_rejected_fraction": statistics.median(c[2] for c in chunk),
                "edge_steps_per_iteration": statistics.median(c[3] for c in chunk),
                "nodes_per_iteration": statistics.median(c[1] for c in chunk),
            }
        )
        print(
            f"  iterations {budget:>7} (tree {out[-1]['tree_nodes']:>7.0f} nodes): "
            f"{out[-1]['us_per_iteration']:8.2f} µs/iteration in the last {width}",
            flush=True,
        )
    return out


def scale_nearest(rng: np.random.Generator, repeat: int) -> list[dict[str, Any]]:
    measure(rrt_points(50, rng), rng, 1)  # compile / load
    out = []
    for n in TREE_SIZES:
        out.append(measure(rrt_points(n, rng), rng, repeat))
        print(f"  nodes {n:>7}: {out[-1]['query_uniform_us']:6.3f} µs/query", flush=True)
    return out


def plot(doc: dict[str, Any], d: Path) -> list[Path]:
    """The four figures of a `--json` document (`doc`) into folder `d`, with its "extra_series" drawn on
    the obstacle, joint and tree figures' time panels."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    l0, l1 = doc["loadavg"][0][0], doc["loadavg"][1][0]
    note = f"median of {doc['seeds']} seed(s), warm; {doc['machine']}; load average {l0:.2f} → {l1:.2f}"
    extra: dict[str, dict[str, list[dict[str, Any]]]] = doc.get("extra_series") or {}
    files = []
    plain = FuncFormatter(lambda v, _: f"{v:g}")

    def log_axes(ax: Any, xticks: list[float] | None = None, logy: bool = True) -> None:
        ax.set_xscale("log")
        if logy:
            ax.set_yscale("log")
            ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
            ax.yaxis.set_major_formatter(plain)
            ax.yaxis.set_minor_formatter(NullFormatter())
        if xticks is not None:
            ax.set_xticks(xticks)
        ax.xaxis.set_major_formatter(plain)
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.grid(True, which="both", alpha=0.3)

    def save(fig: Any, title: str, detail: str, name: str, how: str | None = None) -> None:
        where = note if how is None else f"{how}; " + note.split("; ", 1)[1]
        fig.suptitle(f"{title}\n{detail}\n{where}", fontsize=9)
        fig.tight_layout()
        f = d / name
        fig.savefig(f, dpi=110)
        plt.close(fig)
        files.append(f)

    def extra_series(ax: Any, figure: str) -> list[float]:
        """Draw the extra series of `figure` on `ax`; their times [µs] (for the axis limits)."""
        key, ys = X_KEYS[figure], []
        for k, (name, rows) in enumerate((extra.get(figure) or {}).items()):
            xs, y = [r[key] for r in rows], [r["us_per_iteration"] for r in rows]
            ax.plot(xs, y, marker="DPv<>"[k % 5], ls="--", color=f"C{k + 4}", label=name)
            ys += y
        return ys

    def two_panels(
        rows: list[dict[str, Any]], figure: str, xlabel: str, title: str, detail: str, name: str
    ) -> None:
        key = X_KEYS[figure]
        x = [r[key] for r in rows]
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.8))
        y = [r["us_per_iteration"] for r in rows]
        err = [
            [r["us_per_iteration"] - r["us_per_iteration_min"] for r in rows],
            [r["us_per_iteration_max"] - r["us_per_iteration"] for r in rows],
        ]
        what = {
            "obstacles": "with the broad phase",
            "joints": "self-collision checks on (the default)",
            "tree": "per iteration, in the chunk ending there",
        }[figure]
        a1.errorbar(x, y, yerr=err, marker="o", capsize=3, label=f"{what} (min-max bars)")
        if "one_by_one" in rows[0]:
            base = [r["one_by_one"]["us_per_iteration"] for r in rows]
            a1.plot(x, base, marker="s", color="0.4", label="every obstacle checked one by one")
            y = y + base
        if "self_collision_off" in rows[0]:
            base = [r["self_collision_off"]["us_per_iteration"] for r in rows]
            a1.plot(x, base, marker="s", color="0.4", label="self-collision checks off")
            y = y + base
        if figure == "tree":
            cum = [r["us_per_iteration_cumulative"] for r in rows]
            a1.plot(x, cum, marker="s", color="0.4", label="mean over the whole run so far")
            near = doc.get("nearest") or []
            if near:
                nx, ny = [r["n"] for r in near], [r["query_uniform_us"] for r in near]
                a1.plot(
                    nx,
                    ny,
                    marker="^",
                    color="C2",
                    label="one nearest-node query alone (octree, RRT-grown tree)",
                )
                y = y + cum + ny
        else:
            a1.plot(
                x, [y[-1] * v / x[-1] for v in x], color="0.5", ls=":", label=f"proportional to the {key}"
            )
        if figure == "joints":
            top = rows[-1]["us_per_iteration"]
            a1.plot(
                x,
                [top * (v / x[-1]) ** 2 for v in x],
                color="0.5",
                ls="--",
                lw=1,
                label="proportional to joints²",
            )
        y = y + extra_series(a1, figure) + [r[f"us_per_iteration_{m}"] for r in rows for m in ("min", "max")]
        log_axes(a1, None if figure == "tree" else x)
        a1.set_ylim(min(y) / 1.5, max(y) * 1.8)
        a1.set_xlabel(xlabel)
        a1.set_ylabel("time per RRT iteration [µs]")
        a1.legend(fontsize=7.5)
        a2.plot(
            x, [r["edge_steps_per_iteration"] for r in rows], marker="s", label="edge-check steps / iteration"
        )
        log_axes(a2, None if figure == "tree" else x, logy=False)
        a2.set_ylim(0, 1.2 * max(r["edge_steps_per_iteration"] for r in rows))
        a2.set_xlabel(xlabel)
        a2.set_ylabel("edge-check steps per iteration")
        a3 = a2.twinx()
        a3.plot(
            x,
            [100 * r["collision_rejected_fraction"] for r in rows],
            color="C3",
            marker="^",
            label="rejected: collision [%]",
        )
        a3.set_ylabel("iterations rejected by a collision [%]", color="C3")
        a3.set_ylim(0, 100)
        h1, l1 = a2.get_legend_handles_labels()
        h2, l2 = a3.get_legend_handles_labels()
        a2.legend(h1 + h2, l1 + l2, fontsize=8, loc="upper left")
        save(fig, title, detail, name)

    budget = doc["budget_iterations"]
    two_panels(
        doc["obstacles"],
        "obstacles",
        "number of obstacles (mixed shapes, ~0.1 m)",
        "Paper arm (7 joints): time per RRT iteration vs obstacles, broad phase (sphere tree) from 24",
        f"a third each spheres, capsules, boxes; {budget} iterations per run, unreachable target",
        "scaling_obstacles.png",
    )
    two_panels(
        doc["joints"],
        "joints",
        "number of joints",
        "Generated arms (3 to 30 revolute joints): time per RRT iteration vs joints",
        f"total reach 2.8 m, 3 spheres; {budget} iterations per run, unreachable target",
        "scaling_joints.png",
    )
    if doc.get("tree"):
        two_panels(
            doc["tree"],
            "tree",
            "tree nodes (at the end of each chunk of iterations)",
            "Paper arm (Case 2 scene): time per RRT iteration vs tree size",
            f"chunks between budgets 1000, 2000, 4000 .. {doc['tree'][-1]['iterations']} iterations, "
            "unreachable target",
            "scaling_tree.png",
        )

    near = doc["nearest"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.8))
    x = [r["n"] for r in near]
    a1.plot(x, [r["query_uniform_us"] for r in near], marker="o", label="octree index, uniform queries")
    a1.plot(x, [r["query_near_us"] for r in near], marker="o", label="octree index, queries near nodes")
    a1.plot(
        x, [r["brute_force_us"] for r in near], marker="s", color="0.5", label="brute force (compiled scan)"
    )
    a1.axhline(NEAREST_TARGET_US, color="C3", ls="--", lw=1, label=f"target {NEAREST_TARGET_US:g} µs at 10^5")
    log_axes(a1, x)
    a1.set_xlabel("tree nodes (RRT-grown, paper workspace)")
    a1.set_ylabel("nearest-node query [µs]")
    a1.legend(fontsize=8)
    a2.plot(x, [r["allocated_bytes"] / 1e6 for r in near], marker="o", label="index, allocated")
    a2.plot(x, [r["used_bytes"] / 1e6 for r in near], marker="o", label="index, in use")
    a2.plot(x, [24 * n / 1e6 for n in x], color="0.5", ls=":", label="the nodes themselves (24 B each)")
    log_axes(a2, x)
    a2.set_xlabel("tree nodes")
    a2.set_ylabel("memory [MB]")
    a2.legend(fontsize=8)
    save(
        fig,
        "Nearest-node index (octree) vs tree size",
        "RRT-grown trees, 20 000 queries per timing",
        "scaling_nearest.png",
        f"median of {doc.get('repeat', '?')} repeats",
    )
    return files


def read_extra_series(path: Path) -> dict[str, dict[str, list[dict[str, Any]]]]:
    """The `--extra-series` file, checked: figure -> series name -> records with the figure's x key and
    "us_per_iteration"."""
    doc = json.loads(path.read_text())
    for figure, series in doc.items():
        if figure not in X_KEYS:
            raise SystemExit(f"{path}: unknown figure {figure!r}; one of {', '.join(X_KEYS)}")
        for name, rows in series.items():
            for r in rows:
                if X_KEYS[figure] not in r or "us_per_iteration" not in r:
                    raise SystemExit(
                        f"{path}: {figure}/{name}: every record needs "
                        f"{X_KEYS[figure]!r} and 'us_per_iteration'"
                    )
    return doc


def print_table(rows: list[dict[str, Any]], key: str, baseline: str | None = None) -> None:
    """One section's records as a table (with a `baseline` key: that variant's time and the ratio too)."""
    print(f"{key:>10} {'µs/iter':>9} {'min-max':>15} {'rej. coll.':>10} {'steps/iter':>10} {'nodes':>7}")
    for r in rows:
        line = (
            f"{r[key]:>10.0f} {r['us_per_iteration']:>9.2f} {r['us_per_iteration_min']:>7.2f}-"
            f"{r['us_per_iteration_max']:<7.2f} {r['collision_rejected_fraction']:>10.0%} "
            f"{r['edge_steps_per_iteration']:>10.2f} {r['tree_nodes']:>7.0f}"
        )
        if baseline is not None:
            base = r[baseline]["us_per_iteration"]
            line += f"   {baseline} {base:>8.2f} µs/iter ({base / r['us_per_iteration']:.2f}x)"
        print(line)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=None, help="runs per point (median) [9; --quick: 1]")
    parser.add_argument(
        "--repeat", type=int, default=None, help="repeats of each nearest-node timing [7; --quick: 2]"
    )
    parser.add_argument(
        "--quick", action="store_true", help="a smoke run: 1 seed, 2 repeats, tree budgets up to 16 000"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the obstacles and trees")
    parser.add_argument("--json", type=Path, help="also write the records here")
    parser.add_argument(
        "--png-dir", type=Path, default=None, help="folder of the PNGs [out/bench; --update: benchmarks]"
    )
    parser.add_argument(
        "--update", action="store_true", help="write the committed PNGs in benchmarks/ (unless --png-dir)"
    )
    parser.add_argument(
        "--extra-series", type=Path, help="JSON of other tools' curves to draw too (see the docstring)"
    )
    parser.add_argument(
        "--replot", type=Path, help="redraw the figures from this --json document; measure nothing"
    )
    args = parser.parse_args()
    png_dir = args.png_dir or (ROOT / "benchmarks" if args.update else ROOT / "out" / "bench")
    png_dir.mkdir(parents=True, exist_ok=True)
    extra = read_extra_series(args.extra_series) if args.extra_series else None
    if args.replot:
        doc = json.loads(args.replot.read_text())
        if extra:
            doc["extra_series"] = {**doc.get("extra_series", {}), **extra}
        files = plot(doc, png_dir)
        print("wrote " + ", ".join(str(f) for f in files))
        if args.json:
            write_json(args.json, doc)
        return
    seeds = args.seeds or (1 if args.quick else 9)
    repeat = args.repeat or (2 if args.quick else 7)
    budgets = QUICK_TREE_BUDGETS if args.quick else TREE_BUDGETS

    warm_up()
    rng = np.random.default_rng(args.seed)
    paper = load_scenario(SCENARIO).to_problem()
    load_before = os.getloadavg()
    print("spacearm scaling benchmark; " + machine_line() + f"; load average {load_before[0]:.2f}")
    print(f"1. time per RRT iteration vs obstacles (paper arm, {BUDGET} iterations, unreachable target)")
    obst = scale_obstacles(paper, seeds, rng)
    print(f"2. time per RRT iteration vs joints (generated arms, {BUDGET} iterations, unreachable target)")
    joints = scale_joints(seeds, rng)
    print(f"3. time per RRT iteration vs tree size (paper scene, up to {budgets[-1]} iterations)")
    tree = scale_tree(paper, seeds, budgets)
    print("4. nearest-node query vs tree size (RRT-grown trees, uniform queries)")
    near = scale_nearest(rng, repeat)
    load_after = os.getloadavg()

    print("\n" + load_line(load_before, load_after))
    print_table(obst, "obstacles", baseline="one_by_one")
    at = {r["obstacles"]: r for r in obst}
    ratio = at[1000]["us_per_iteration"] / at[30]["us_per_iteration"]
    base_ratio = at[1000]["one_by_one"]["us_per_iteration"] / at[30]["one_by_one"]["us_per_iteration"]
    print(
        f"target: time per iteration at 1000 obstacles <= {OBSTACLE_RATIO_TARGET:g}x that at 30: "
        f"{ratio:.2f}x "
        f"-> {'met' if ratio <= OBSTACLE_RATIO_TARGET else 'NOT met'} (one by one: {base_ratio:.1f}x)"
    )
    print_table(joints, "joints", baseline="self_collision_off")
    print_table(tree, "iterations")
    tree_ratio = tree[-1]["us_per_iteration"] / tree[0]["us_per_iteration"]
    print(
        f"tree: {tree_ratio:.2f}x the time per iteration at {tree[-1]['tree_nodes']:.0f} nodes "
        f"as in the first {tree[0]['iterations']} iterations"
    )
    print(f"{'nodes':>9} {'query µs':>9} {'near µs':>8} {'brute µs':>9} {'alloc MB':>9} {'used MB':>8}")
    for r in near:
        print(
            f"{r['n']:>9} {r['query_uniform_us']:>9.3f} {r['query_near_us']:>8.3f} "
            f"{r['brute_force_us']:>9.2f} "
            f"{r['allocated_bytes'] / 1e6:>9.3f} {r['used_bytes'] / 1e6:>8.3f}"
        )
    big = near[-1]
    met = big["query_uniform_us"] <= NEAREST_TARGET_US
    print(
        f"target: nearest query <= {NEAREST_TARGET_US:g} µs at {big['n']} nodes: "
        f"{big['query_uniform_us']:.3f} µs -> {'met' if met else 'NOT met'}"
    )
    doc = {
        "machine": machine_line(),
        "seed": args.seed,
        "seeds": seeds,
        "repeat": repeat,
        "quick": args.quick,
        "budget_iterations": BUDGET,
        "obstacles": obst,
        "joints": joints,
        "tree": tree,
        "tree_ratio_last_to_first_chunk": tree_ratio,
        "nearest": near,
        "nearest_target_met": met,
        "obstacles_ratio_1000_to_30": ratio,
        "obstacles_ratio_1000_to_30_one_by_one": base_ratio,
        "obstacles_ratio_target_met": ratio <= OBSTACLE_RATIO_TARGET,
        "loadavg": [load_before, load_after],
        "extra_series": extra or {},
    }
    files = plot(doc, png_dir)
    print("wrote " + ", ".join(str(f) for f in files))
    doc["pngs"] = [str(f.relative_to(ROOT)) if f.is_relative_to(ROOT) else str(f) for f in files]
    write_json(args.json, doc)


if __name__ == "__main__":
    main()
