"""Matplotlib figures of one plan (Agg backend), and the drawing helpers every figure uses. Positions in
metres, angles in degrees on the axes. The figures of studies (compare, bench-ik) are in
`study_figures`."""

from __future__ import annotations

from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np

from spacearm_cli.core.floating.base_motion import path_base_motion
from spacearm_cli.core.floating.pose import attitude_change, roll_pitch_yaw
from spacearm_cli.core.shapes import each_shape
from spacearm_cli.core.trajectory import Trajectory
from spacearm_cli.core.types import FloatArray, FoundPath, PlanResult, Problem
from spacearm_cli.core.world import Shapes
from spacearm_cli.errors import OutputError
from spacearm_cli.report.files import replaced_atomically
from spacearm_cli.report.motion import Motion, ee_along_path, evenly_spaced, merged, place, shape_meshes

if TYPE_CHECKING:
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d.axes3d import Axes3D


def pyplot() -> ModuleType:
    """Import pyplot lazily with the non-interactive backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


IMAGE_FORMATS = ("png", "svg", "pdf")  # what a figure's file name may end in


def image_format(path: Path) -> str:
    """The image format `path`'s suffix names; an `OutputError` for another suffix."""
    fmt = path.suffix.lower().removeprefix(".")
    if fmt not in IMAGE_FORMATS:
        raise OutputError(path, f"expected a file name ending in {', '.join('.' + f for f in IMAGE_FORMATS)}")
    return fmt


def save_figure(fig: Figure, path: Path) -> None:
    """Write `fig` atomically (a temporary file in the same folder, then a rename) in the format its
    suffix names (`image_format`), and close it."""
    try:
        fmt = image_format(path)
        with replaced_atomically(path) as tmp:
            fig.savefig(tmp, format=fmt, dpi=120, bbox_inches="tight")
    finally:
        pyplot().close(fig)


def _tag(label: str) -> str:
    """ "O3" for "obstacle 3", "B1" for "body shape 1": a figure's short name of a shape."""
    return ("B" if label.startswith("body") else "O") + label.rsplit(" ", 1)[-1]


def draw_shapes(ax: Axes3D, shapes: Shapes, color: str = "tab:red", labels: bool = True) -> None:
    """Every shape as its kind's surface mesh, shaded, and named as in messages (O3: obstacle 3, B1: body
    shape 1). In a dense scene a name is left out where it would overlap one already placed."""
    places: list[FloatArray] = []  # where each shape's name goes, in `shapes.labels` order
    for kind, row, _ in each_shape(shapes):
        v, t = kind.mesh(row)
        ax.plot_trisurf(
            v[:, 0], v[:, 1], v[:, 2], triangles=t, color=color, alpha=0.35, linewidth=0, shade=True
        )
        places.append(kind.label_at(row))
    if labels:
        for k in label_spots(places, shape_extent(shapes)):
            x, y, z = places[k]
            ax.text(x, y, z, _tag(shapes.labels[k]), color=color, fontsize=8, ha="center")


def label_spots(places: list[FloatArray], extent: FloatArray, spacing: float = 0.07) -> list[int]:
    """The labels to draw, greedily in order: each at least `spacing` of the scene's size from every
    one kept before it, so that names never pile up in a dense scene."""
    if not places:
        return []
    size = float(np.max(np.ptp(extent, axis=0))) if len(extent) else 1.0
    kept: list[int] = []
    for k, p in enumerate(places):
        if all(np.linalg.norm(p - places[j]) >= spacing * size for j in kept):
            kept.append(k)
    return kept


def shape_extent(shapes: Shapes) -> FloatArray:
    """Points (K, 3) [m] whose bounding box holds every shape."""
    return np.concatenate([np.empty((0, 3)), *(kind.extent(row) for kind, row, _ in each_shape(shapes))])


def draw_arm(
    ax: Axes3D,
    points: FloatArray,
    color: Any = "tab:blue",
    alpha: float = 1.0,
    label: str | None = None,
    ee_marker: bool = True,
) -> None:
    """Links as lines, joints as filled circles, the end-effector as a red asterisk (as in Figure 7)."""
    ax.plot(points[:, 0], points[:, 1], points[:, 2], "-", color=color, lw=2, alpha=alpha, label=label)
    ax.plot(points[:-1, 0], points[:-1, 1], points[:-1, 2], "o", color=color, ms=4, alpha=alpha)
    if ee_marker:
        ax.plot([points[-1, 0]], [points[-1, 1]], [points[-1, 2]], "*", color="red", ms=9, alpha=alpha)


ARM_POSES = 12  # arm_path.png draws at most this many poses: more overplot into a blur


def pose_nodes(nodes: int, limit: int = ARM_POSES) -> np.ndarray:
    """At most `limit` node indices, evenly spread over a path of `nodes`, the first and last included."""
    return evenly_spaced(nodes, limit)


def set_equal_axes(ax: Axes3D, points: FloatArray, pad: float = 0.1) -> None:
    """Same scale on x, y and z: a cube around `points` (K, 3) [m]."""
    lo = points.min(axis=0)
    hi = points.max(axis=0)
    centre = (lo + hi) / 2
    half = max(float(np.max(hi - lo)) / 2, 1e-3) + pad
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    from matplotlib.ticker import MaxNLocator

    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(6))  # tick labels that do not run into each other
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")


def _scene_extent(problem: Problem, points: FloatArray) -> FloatArray:
    """Points that the view must contain: the arm, the target, the base, the obstacles and the body."""
    extents = [shape_extent(problem.obstacles), shape_extent(problem.body)]
    return np.concatenate([points, problem.target[None, :], np.zeros((1, 3)), *extents])


def draw_world(ax: Axes3D, problem: Problem) -> None:
    """The obstacles (red) and the spacecraft's body at its start pose (grey)."""
    draw_shapes(ax, problem.obstacles)
    draw_shapes(ax, problem.body, color="tab:gray")


def show_scene(problem: Problem, path: Path, title: str | None = None) -> None:
    """The arm at its start configuration, the obstacles and the target, equal 3-D scales."""
    plt = pyplot()
    chain = problem.chain
    points = chain.joint_positions(problem.q_start)
    fig = plt.figure(figsize=(7, 7))
    ax = fig.add_subplot(projection="3d")
    draw_world(ax, problem)
    # The green line of Figure 7: from the spacecraft's centre of mass to joint 1.
    ax.plot([0, points[0, 0]], [0, points[0, 1]], [0, points[0, 2]], "-", color="tab:green", lw=2)
    ax.plot([0], [0], [0], "s", color="tab:green", ms=6, label="spacecraft CoM (Σ0)")
    draw_arm(ax, points, label="arm at start")
    t = problem.target
    ax.plot([t[0]], [t[1]], [t[2]], "*", color="tab:green", ms=14, label="target $p_{Ed}$")
    set_equal_axes(ax, _scene_extent(problem, points))
    ax.set_title(title or f"{problem.name}: start configuration")
    ax.legend(loc="upper left", fontsize=8)
    save_figure(fig, path)


def plan_figures(
    problem: Problem, result: PlanResult, path: FoundPath, out_dir: Path, label: str
) -> list[Path]:
    """Figures 9-12 (13-16) of the paper for one plan; returns the files written.

    tree.png: tree nodes and the end-effector path among the obstacles (Figure 9/13);
    arm_path.png: the arm at each path node (Figure 10/14); joint_angles.png: joint angles along the
    path (Figure 11/15); joint_positions.png: x, y, z of every joint along the path (Figure 12/16).
    """
    plt = pyplot()
    chain = problem.chain
    Q, B, P = path.q, path.base, path.points
    written: list[Path] = []
    start = result.tree_ee[0]
    t = problem.target
    extent = _scene_extent(problem, np.concatenate([result.tree_ee, P.reshape(-1, 3)]))

    # Figure 9 / 13: all tree nodes and the planned end-effector path.
    fig = plt.figure(figsize=(7.5, 7))
    ax = fig.add_subplot(projection="3d")
    draw_world(ax, problem)
    tree = result.tree_ee
    ax.scatter(
        tree[1:, 0],
        tree[1:, 1],
        tree[1:, 2],
        marker="*",
        s=6,
        color="tab:gray",
        alpha=0.5,
        label=f"tree nodes ({len(tree)})",
    )
    curve = ee_along_path(problem, Q, B) if len(P) else np.empty((0, 3))
    if len(P):
        ax.plot(
            curve[:, 0],
            curve[:, 1],
            curve[:, 2],
            "-",
            color="tab:blue",
            lw=2.5,
            label=f"end-effector path ({len(P)} nodes)",
        )
    ax.plot(*[[v] for v in start], "o", color="tab:orange", ms=8, label="start $p_{Es}$")
    ax.plot(*[[v] for v in t], "*", color="tab:green", ms=15, label="target $p_{Ed}$")
    set_equal_axes(ax, extent)
    ax.set_title(f"{label}: random tree and end-effector path")
    ax.legend(loc="upper left", fontsize=8)
    written.append(out_dir / "tree.png")
    save_figure(fig, written[-1])

    if not len(P):
        return written

    # Figure 10 / 14: the arm along the path, at most ARM_POSES evenly spaced nodes.
    fig = plt.figure(figsize=(8.2, 7))
    ax = fig.add_subplot(projection="3d")
    draw_world(ax, problem)
    shown = pose_nodes(len(P))
    cmap = plt.get_cmap("viridis")
    progress = shown / max(len(P) - 1, 1)
    for k, c in zip(shown, progress, strict=True):
        draw_arm(ax, P[k], color=cmap(c), alpha=0.85, ee_marker=False)
    ax.scatter(
        P[shown, -1, 0],
        P[shown, -1, 1],
        P[shown, -1, 2],
        c=progress,
        cmap=cmap,
        vmin=0.0,
        vmax=1.0,
        marker="o",
        s=28,
        edgecolors="black",
        linewidths=0.6,
        depthshade=False,
        label=f"end-effector at the {len(shown)} poses drawn",
    )
    ax.plot(curve[:, 0], curve[:, 1], curve[:, 2], "-", color="red", lw=1, label="end-effector path")
    ax.plot(*[[v] for v in t], "*", color="tab:green", ms=15, label="target $p_{Ed}$")
    set_equal_axes(ax, _scene_extent(problem, P.reshape(-1, 3)))
    mappable = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0.0, 1.0))
    bar = fig.colorbar(mappable, ax=ax, shrink=0.6, pad=0.1)
    bar.set_label(f"path progress (node / {len(P) - 1}: start 0, end 1)")
    subset = "every path node" if len(shown) == len(P) else f"{len(shown)} of the {len(P)} path nodes"
    ax.set_title(f"{label}: the arm at {subset}")
    ax.legend(loc="upper left", fontsize=8)
    written.append(out_dir / "arm_path.png")
    save_figure(fig, written[-1])

    # Figure 11 / 15: joint angles along the path.
    fig, ax2 = plt.subplots(figsize=(8, 4.5))
    nodes = np.arange(len(Q))
    for i in range(chain.n_joints):
        ax2.plot(nodes, np.degrees(Q[:, i]), marker=".", ms=3, label=f"joint {i + 1}")
    ax2.set_xlabel("path node")
    ax2.set_ylabel("joint angle [deg]")
    ax2.set_title(f"{label}: joint angles along the path")
    ax2.grid(alpha=0.3)
    ax2.legend(ncol=4, fontsize=8)
    written.append(out_dir / "joint_angles.png")
    save_figure(fig, written[-1])

    # Figure 12 / 16: joint positions along the path, one panel per axis.
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    names = [f"joint {i + 1}" for i in range(chain.n_joints)] + ["end-effector"]
    for a, axis_name in enumerate("xyz"):
        for i in range(chain.n_joints + 1):
            axes[a].plot(
                nodes,
                P[:, i, a],
                marker=".",
                ms=3,
                label=names[i],
                color="black" if i == chain.n_joints else None,  # the joints take the colour cycle
            )
        axes[a].set_ylabel(f"{axis_name} [m]")
        axes[a].grid(alpha=0.3)
    axes[-1].set_xlabel("path node")
    axes[0].legend(ncol=4, fontsize=8)
    axes[0].set_title(f"{label}: joint positions along the path")
    written.append(out_dir / "joint_positions.png")
    save_figure(fig, written[-1])

    if problem.mass is not None:
        written.append(out_dir / "base_motion.png")
        base_motion_figure(problem, Q, B, written[-1], label)
    return written


def base_motion_figure(problem: Problem, Q: FloatArray, B: FloatArray, path: Path, label: str) -> None:
    """The spacecraft's attitude (Z-Y-X angles) and position along the path, integrated between nodes
    with the planner's RK4 steps."""
    plt = pyplot()
    assert problem.mass is not None
    t, quats, pos = path_base_motion(problem.chain, problem.mass, Q, B, problem.rk4_steps)
    rpy = np.degrees(roll_pitch_yaw(quats))
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    for a, name in enumerate(("roll (x)", "pitch (y)", "yaw (z)")):
        ax1.plot(t, rpy[:, a], label=name)
    ax1.plot(t, np.degrees([attitude_change(qt) for qt in quats]), "k--", lw=1, label="rotation angle")
    ax1.set_ylabel("attitude [deg]")
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=8, ncol=4)
    for a, name in enumerate("xyz"):
        ax2.plot(t, pos[:, a] * 1e3, label=f"{name}")
    ax2.set_ylabel("base-frame origin [mm]")
    ax2.set_xlabel("path node (between nodes: the base integrated along the edge)")
    from matplotlib.ticker import MaxNLocator

    ax2.xaxis.set_major_locator(MaxNLocator(integer=True))  # the nodes, not fractions of edges
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=8, ncol=3)
    ax1.set_title(f"{label}: spacecraft attitude and position (zero momentum, Eq. 7)")
    fig.tight_layout()
    save_figure(fig, path)


GIF_FPS = 10  # motion.gif's frame rate


def motion_gif(problem: Problem, motion: Motion, path: Path, label: str, fps: int = GIF_FPS) -> None:
    """motion.gif: the arm moving along the path (`report.motion` frames), the spacecraft's body moving
    with a free-floating base; small enough for a README (about 400 px square)."""
    import imageio.v3 as iio
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    plt = pyplot()
    fig = plt.figure(figsize=(4.4, 4.4), dpi=100)
    ax = fig.add_subplot(projection="3d")
    # Each shape as one coarse mesh collection: every frame redraws them, so fewer facets is faster.
    obstacles = shape_meshes(problem.obstacles)
    if obstacles:
        v, tris = merged([(v, t) for _, v, t in obstacles])
        ax.add_collection3d(Poly3DCollection(v[tris], facecolor="tab:red", edgecolor="none", alpha=0.35))
    floating = problem.mass is not None
    parts = shape_meshes(problem.body)
    body_v, body_t = merged([(v, t) for _, v, t in parts])
    body = Poly3DCollection(
        body_v[body_t] if len(parts) else [], facecolor="tab:gray", edgecolor="dimgray", alpha=0.3, lw=0.3
    )
    ax.add_collection3d(body)
    curve = motion.points[:, -1]
    ax.plot(curve[:, 0], curve[:, 1], curve[:, 2], "-", color="red", lw=0.8, alpha=0.6)
    t = problem.target
    ax.plot([t[0]], [t[1]], [t[2]], "*", color="tab:green", ms=12)
    p0 = motion.points[0]
    (links,) = ax.plot(p0[:, 0], p0[:, 1], p0[:, 2], "-", color="tab:blue", lw=2.5)
    (joints,) = ax.plot(p0[:-1, 0], p0[:-1, 1], p0[:-1, 2], "o", color="tab:blue", ms=3)
    (ee,) = ax.plot(p0[-1:, 0], p0[-1:, 1], p0[-1:, 2], "*", color="red", ms=8)
    extent = [motion.points.reshape(-1, 3), problem.target[None], shape_extent(problem.obstacles)]
    if len(parts):
        extent += [place(motion.base[0], body_v), place(motion.base[-1], body_v)]
    cube = np.concatenate(extent)
    set_equal_axes(ax, cube)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):  # the grid for depth; no tick text, which is slow to draw
        axis.set_ticklabels([])
        axis.label.set_visible(False)
    size = float(np.max(np.ptp(cube, axis=0)))
    fig.text(0.02, 0.02, f"scene {size:.2f} m across; target ★ green, path red", fontsize=7, color="0.3")
    title = ax.set_title(f"{label}: the arm along the path", fontsize=8)
    frames = []
    for f in range(motion.t.shape[0]):
        p = motion.points[f]
        links.set_data_3d(p[:, 0], p[:, 1], p[:, 2])
        joints.set_data_3d(p[:-1, 0], p[:-1, 1], p[:-1, 2])
        ee.set_data_3d(p[-1:, 0], p[-1:, 1], p[-1:, 2])
        if floating and len(parts):
            body.set_verts(place(motion.base[f], body_v)[body_t])
        when = f"t = {motion.t[f]:.1f} s" if motion.timed else f"node {motion.t[f] + 1:.1f}"
        title.set_text(f"{label}:\n{when} · {motion.where(f)}")
        fig.canvas.draw()
        frames.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
    plt.close(fig)
    frames += [frames[-1]] * fps  # a second at the end before it loops
    with replaced_atomically(path) as tmp:
        iio.imwrite(tmp, np.stack(frames), extension=".gif", duration=1000 // fps, loop=0)


def trajectory_figure(
    traj: Trajectory, limits: tuple[FloatArray, FloatArray], path: Path, label: str
) -> None:
    """Joint positions, velocities and accelerations over time, the limits dashed, node times faint."""
    plt = pyplot()
    v_max, a_max = (np.degrees(x) for x in limits)
    fig, axes = plt.subplots(3, 1, figsize=(8, 8.5), sharex=True)
    series = (
        (traj.q, "position [deg]", None),
        (traj.qd, "velocity [deg/s]", v_max),
        (traj.qdd, "acceleration [deg/s²]", a_max),
    )
    for ax, (values, name, limit) in zip(axes, series, strict=True):
        for j in range(values.shape[1]):
            ax.plot(traj.t, np.degrees(values[:, j]), lw=1, label=f"joint {j + 1}")
        if limit is not None:
            for sign in (-1, 1):
                ax.axhline(sign * float(np.max(limit)), color="k", ls="--", lw=0.8)
        for tn in traj.node_times:
            ax.axvline(tn, color="gray", lw=0.3, alpha=0.4)
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=4, fontsize=8)
    axes[-1].set_xlabel("time [s] (grey lines: path nodes)")
    how = "at rest at every node" if traj.mode == "polyline" else "TOPP-RA along a spline"
    axes[0].set_title(f"{label}: timed trajectory, {traj.duration:.2f} s ({how}); limits dashed")
    fig.tight_layout()
    save_figure(fig, path)
