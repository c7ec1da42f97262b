"""Figures of studies (Agg backend): compare's distributions over seeds, bench-ik's IK comparison. They
save through `figures.save_figure`, so that a figure is written as every other one is."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from spacearm_cli.report import figures

if TYPE_CHECKING:
    from spacearm_cli.report.records import RunRecord


def compare_figure(records: list[tuple[str, RunRecord]], path: Path, title: str) -> None:
    """Distributions over seeds (successful runs) of tree size, iterations, time and path length (the
    joint-space length too when planners are compared, and the spacecraft's attitude change when a
    setting has a free-floating base), one box per setting."""
    plt = figures.pyplot()
    panels = [
        ("tree_nodes", "tree nodes", 1.0),
        ("iterations", "iterations", 1.0),
        ("planning_s", "planning time [ms]", 1e3),
        ("ee_path_length_m", "end-effector path [m]", 1.0),
    ]
    if len({r.algorithm for _, r in records}) > 1:  # RRT*'s cost, where the planners differ
        panels.append(("joint_path_length_rad", "joint-space path [rad]", 1.0))
    if any(r.attitude_change_deg is not None for _, r in records):
        panels.append(("attitude_change_deg", "spacecraft attitude change [deg]", 1.0))
    keys = list(dict.fromkeys(label for label, _ in records))
    width = max(4.0, 1.1 * len(keys))  # per panel, so that the setting labels do not overlap
    cols = min(len(panels), 3 if len(keys) > 3 or len(panels) > 4 else len(panels))
    rows = -(-len(panels) // cols)
    fig, grid = plt.subplots(rows, cols, figsize=(width * cols, 4.8 * rows), squeeze=False)
    for ax in grid.flat[len(panels) :]:
        ax.set_visible(False)
    for ax, (key, name, scale) in zip(grid.flat, panels, strict=False):
        values = [(label, getattr(r, key)) for label, r in records if r.success]
        data = [[float(v) * scale for label, v in values if label == k and v is not None] for k in keys]
        ax.boxplot([d if d else [np.nan] for d in data], showfliers=True)
        ax.set_xticks(range(1, len(keys) + 1), [k.replace(", ", "\n") for k in keys], fontsize=7)
        ax.set_title(name)
        ax.grid(alpha=0.3, axis="y")
        if not any(data):
            ax.text(0.5, 0.5, "no successful run", transform=ax.transAxes, ha="center", color="gray")
        elif key in ("tree_nodes", "iterations", "planning_s"):
            ax.set_yscale("log")
        else:  # plain tick values: no "1e-5 + 1.6471" offset when the settings barely differ
            ax.ticklabel_format(axis="y", style="plain", useOffset=False)
    fig.suptitle(title)
    fig.tight_layout()
    figures.save_figure(fig, path)


def bench_figures(doc: dict[str, Any], out_dir: Path) -> list[Path]:
    """Error vs iteration on the paper target (log scale); time and iteration distributions."""
    plt = figures.pyplot()
    written = []
    tol = doc["settings"]["tolerance_m"]
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for r in doc["table4"]:
        errors = [doc["table4_start_error_m"], *r["errors_m"]]
        ax.semilogy(range(len(errors)), errors, label=r["solver"])
    ax.axhline(tol, color="gray", ls="--", lw=1, label=f"tolerance {tol:g} m")
    ax.set_xscale("symlog", linthresh=10)
    ax.set_xlim(left=0)
    ax.set_xlabel("iteration (FABRIK operation, CCD sweep or Jacobian update)")
    ax.set_ylabel("|p_E − p_Ed| [m]")
    ax.set_title("Paper start → paper target: error per iteration")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    written.append(out_dir / "ik_error_curves.png")
    figures.save_figure(fig, written[-1])

    solvers = [r["solver"] for r in doc["summary"]]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, key, scale, label in (
        (axes[0], "time_s", 1e6, "time per solve [µs]"),
        (axes[1], "iterations", 1.0, "iterations"),
    ):
        data = [[r[key] * scale for r in doc["records"] if r["solver"] == s] for s in solvers]
        ax.boxplot(data, showfliers=True)
        ax.set_xticks(range(1, len(solvers) + 1), solvers)
        ax.set_yscale("log")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3, axis="y", which="both")
    fig.suptitle(f"{doc['settings']['targets']} random reachable targets, tolerance {tol:g} m")
    fig.tight_layout()
    written.append(out_dir / "ik_distributions.png")
    figures.save_figure(fig, written[-1])
    return written
