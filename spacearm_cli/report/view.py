"""view.html: one plan in interactive 3-D, a single offline file (plotly.js is bundled into it).

The page shows the obstacles, the spacecraft's body, start, target (and its frame for a full-pose
target), the tree's end-effector nodes and the end-effector path, and animates the arm's capsules
along the timed trajectory (`report.motion`): play/pause, a time slider, the time and the node in the
title. With a free-floating base the body and the arm's base move as the momentum model integrates
them. The axes have equal scales and fixed ranges, so nothing rescales while it plays.

The figure is built as a plain plotly dict (no per-trace validation: quick) and the page also carries
a JSON block, ``<script id="spacearm-data">``, with what it shows (node end-effectors, frame times):
tests and scripts read that rather than plotly's internals.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.trajectory import Trajectory
from spacearm_cli.core.types import FoundPath, Problem
from spacearm_cli.report.motion import (
    Motion,
    arm_mesh,
    ee_along_path,
    merged,
    motion_of,
    place,
    quat_matrix,
    shape_meshes,
)

DIV_ID = "spacearm-view"
DATA_ID = "spacearm-data"
COLOURS = {
    "arm": "#253494",
    "obstacle": "#d62728",
    "body": "#7f7f7f",
    "tree": "#9a9a9a",
    "path": "#1fa9d6",
    "start": "#ff7f0e",
    "target": "#2ca02c",
    "ee": "#d62728",
}
AXIS_COLOURS = ("#e41a1c", "#4daf4a", "#377eb8")  # x, y, z of a drawn frame


def _r(a: FloatArray, decimals: int = 5) -> list[Any]:
    """Coordinates rounded to 10 µm (a display needs no more, and the page stays small); NaN, which
    breaks a line, becomes null."""
    rounded = np.round(np.asarray(a, dtype=np.float64), decimals)
    if np.isnan(rounded).any():
        return [None if v != v else v for v in rounded.tolist()]
    return rounded.tolist()


def _mesh(
    name: str, verts: FloatArray, tris: np.ndarray, colour: str, opacity: float, hover: str = "", **extra: Any
) -> dict[str, Any]:
    """A Mesh3d trace; `hover` names it under the pointer (default: its legend name)."""
    return {
        "type": "mesh3d",
        "name": name,
        "x": _r(verts[:, 0]),
        "y": _r(verts[:, 1]),
        "z": _r(verts[:, 2]),
        "i": tris[:, 0].tolist(),
        "j": tris[:, 1].tolist(),
        "k": tris[:, 2].tolist(),
        "color": colour,
        "opacity": opacity,
        "flatshading": False,
        "hovertemplate": (hover or name) + "<extra></extra>",
        **extra,
    }


def _points(name: str, xyz: FloatArray, mode: str, **style: Any) -> dict:
    xyz = np.asarray(xyz, dtype=np.float64).reshape(-1, 3)
    return {
        "type": "scatter3d",
        "name": name,
        "mode": mode,
        **dict(zip("xyz", _r(xyz.T), strict=True)),
        **style,
    }


def _axes_segments(origin: FloatArray, R: FloatArray, length: float) -> tuple[FloatArray, list[str]]:
    """Three axis lines of a frame as one polyline broken by NaNs, with a colour per vertex."""
    pts, colours = [], []
    for a in range(3):
        pts += [origin, origin + length * R[:, a], np.full(3, np.nan)]
        colours += [AXIS_COLOURS[a]] * 3
    return np.array(pts), colours


def _frame_traces(
    problem: Problem, motion: Motion, f: int, body: list, radii: FloatArray, axis_len: float
) -> list[dict]:
    """The moving traces at frame f: the arm's capsules, its joint axis line, the end-effector (and its
    frame for a pose target), and for a free-floating base the body and the base frame."""
    verts, _ = arm_mesh(motion.segments[f], radii)
    traces = [
        {"x": _r(verts[:, 0]), "y": _r(verts[:, 1]), "z": _r(verts[:, 2])},
        dict(zip("xyz", _r(motion.points[f].T), strict=True)),
        dict(zip("xyz", _r(motion.points[f, -1:].T), strict=True)),
    ]
    if problem.oriented:
        segs, _ = _axes_segments(motion.points[f, -1], motion.ee_rotation[f], axis_len)
        traces.append(dict(zip("xyz", _r(segs.T), strict=True)))
    if problem.mass is not None:
        pose = motion.base[f]
        if body:
            v = place(pose, body[0])
            traces.append({"x": _r(v[:, 0]), "y": _r(v[:, 1]), "z": _r(v[:, 2])})
        segs, _ = _axes_segments(pose[4:], quat_matrix(pose[:4]), axis_len)
        traces.append(dict(zip("xyz", _r(segs.T), strict=True)))
    return traces


def _extent(
    problem: Problem, motion: Motion, tree: FloatArray, statics: list[FloatArray]
) -> tuple[FloatArray, float]:
    """The cube [m] every frame fits in: its centre and half-width."""
    parts = [motion.segments.reshape(-1, 3), tree.reshape(-1, 3), problem.target[None], *statics]
    pts = np.concatenate([p for p in parts if p.size])
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = float(np.max(problem.chain.arrays.radii, initial=0.0)) + 0.05 * float(np.max(hi - lo))
    return (lo + hi) / 2, max(float(np.max(hi - lo)) / 2 + pad, 1e-3)


def _title(label: str, motion: Motion, f: int) -> str:
    if motion.timed:
        when = f"t = {motion.t[f]:.2f} s of {motion.t[-1]:.2f} s"
    else:
        when = f"path parameter {motion.t[f]:.2f} of {motion.t[-1]:.0f} (no timed trajectory)"
    return f"{label}<br><sub>{when} · {motion.where(f)}</sub>"


def view_figure(
    problem: Problem, path: FoundPath, tree_ee: FloatArray, traj: Trajectory | None, label: str
) -> tuple[dict[str, Any], dict[str, Any]]:
    """The plotly figure (a dict) of one plan, and the data block the page carries."""
    motion = motion_of(problem, path, traj)
    radii = problem.chain.arrays.radii
    axis_len = 0.08 * problem.chain.reach
    traces: list[dict] = []
    statics = []
    obstacles = shape_meshes(problem.obstacles)
    for k, (name, v, t) in enumerate(obstacles):
        statics.append(v)
        legend = f"obstacles ({len(obstacles)}; hover to name one)"
        traces.append(
            _mesh(legend, v, t, COLOURS["obstacle"], 0.35, name, legendgroup="obstacles", showlegend=k == 0)
        )
    body_parts = shape_meshes(problem.body)
    body = list(merged([(v, t) for _, v, t in body_parts])) if body_parts else []
    floating = problem.mass is not None
    if body and not floating:
        statics.append(body[0])
        traces.append(_mesh("spacecraft body", body[0], body[1], COLOURS["body"], 0.5, showlegend=True))
    if len(tree_ee) > 1:
        traces.append(
            _points(
                f"tree nodes ({len(tree_ee)})",
                tree_ee[1:],
                "markers",
                marker={"size": 1.5, "color": COLOURS["tree"]},
            )
        )
    if path.nodes:
        curve = ee_along_path(problem, path.q, path.base)
        traces.append(
            _points(
                f"end-effector path ({path.nodes} nodes)",
                curve,
                "lines",
                line={"width": 5, "color": COLOURS["path"]},
            )
        )
        traces.append(
            _points(
                "path nodes",
                path.points[:, -1],
                "markers",
                marker={"size": 3, "color": COLOURS["path"]},
                showlegend=False,
            )
        )
    start = motion.points[0, -1]
    traces.append(_points("start", start, "markers", marker={"size": 6, "color": COLOURS["start"]}))
    traces.append(
        _points(
            "target",
            problem.target,
            "markers",
            marker={"size": 7, "color": COLOURS["target"], "symbol": "diamond"},
        )
    )
    if problem.oriented and problem.target_rotation is not None:
        segs, colours = _axes_segments(problem.target, problem.target_rotation, 1.5 * axis_len)
        traces.append(
            _points(
                "target frame (x red, y green, z blue)", segs, "lines", line={"width": 6, "color": colours}
            )
        )

    # The moving traces, drawn at frame 0 and updated by the animation frames.
    first = len(traces)
    arm_v, arm_t = arm_mesh(motion.segments[0], radii)
    traces.append(_mesh("arm (link capsules)", arm_v, arm_t, COLOURS["arm"], 1.0, showlegend=True))
    traces.append(
        _points(
            "joint axes line",
            motion.points[0],
            "lines+markers",
            line={"width": 3, "color": "#222"},
            marker={"size": 2.5, "color": "#222"},
            showlegend=False,
        )
    )
    traces.append(
        _points(
            "end-effector",
            motion.points[0, -1],
            "markers",
            marker={"size": 5, "color": COLOURS["ee"], "symbol": "x"},
        )
    )
    if problem.oriented:
        segs, colours = _axes_segments(motion.points[0, -1], motion.ee_rotation[0], axis_len)
        traces.append(
            _points(
                "end-effector frame", segs, "lines", line={"width": 5, "color": colours}, showlegend=False
            )
        )
    body_trace = None
    if floating:
        if body:
            body_trace = len(traces)
            v = place(motion.base[0], body[0])
            traces.append(
                _mesh(
                    "spacecraft body (moves with the base)", v, body[1], COLOURS["body"], 0.5, showlegend=True
                )
            )
        segs, colours = _axes_segments(motion.base[0, 4:], quat_matrix(motion.base[0, :4]), axis_len)
        traces.append(_points("base frame", segs, "lines", line={"width": 5, "color": colours}))
    moving = list(range(first, len(traces)))

    frames = [
        {
            "name": str(f),
            "data": _frame_traces(problem, motion, f, body, radii, axis_len),
            "traces": moving,
            "layout": {"title": {"text": _title(label, motion, f)}},
        }
        for f in range(motion.t.shape[0])
    ]
    if floating and body:  # the body where it starts and where it ends
        statics += [place(motion.base[0], body[0]), place(motion.base[-1], body[0])]
    centre, half = _extent(problem, motion, tree_ee, statics)
    axis = {
        k: {"range": [centre[a] - half, centre[a] + half], "title": {"text": f"{k} [m]"}}
        for a, k in enumerate("xyz")
    }
    unit = "s" if motion.timed else ""
    frame_ms = 1000.0 * (motion.t[-1] - motion.t[0]) / max(len(frames) - 1, 1) if motion.timed else 80.0
    frame_ms = float(np.clip(frame_ms, 30.0, 500.0))
    play = [
        None,
        {"frame": {"duration": frame_ms, "redraw": True}, "fromcurrent": True, "transition": {"duration": 0}},
    ]
    pause = [
        [None],
        {"frame": {"duration": 0, "redraw": False}, "mode": "immediate", "transition": {"duration": 0}},
    ]
    layout = {
        "title": {"text": _title(label, motion, 0), "x": 0.02, "font": {"size": 15}},
        "scene": {
            "aspectmode": "cube",  # with equal ranges on x, y and z: equal scales
            "xaxis": axis["x"],
            "yaxis": axis["y"],
            "zaxis": axis["z"],
            "camera": {"eye": {"x": 1.5, "y": -1.5, "z": 1.0}},
        },
        "legend": {"x": 0.0, "y": 0.92, "bgcolor": "rgba(255,255,255,0.7)"},
        "margin": {"l": 0, "r": 0, "t": 60, "b": 0},
        "height": 760,
        "uirevision": "keep",  # the camera stays where the user put it while the animation plays
        "updatemenus": [
            {
                "type": "buttons",
                "direction": "left",
                "x": 0.02,
                "y": 0.02,
                "xanchor": "left",
                "yanchor": "bottom",
                "pad": {"r": 10, "t": 10},
                "buttons": [
                    {"label": "▶ play", "method": "animate", "args": play},
                    {"label": "❚❚ pause", "method": "animate", "args": pause},
                ],
            }
        ],
        "sliders": [
            {
                "active": 0,
                "x": 0.2,
                "len": 0.78,
                "y": 0.02,
                "yanchor": "bottom",
                "pad": {"t": 10},
                "font": {"color": "rgba(0,0,0,0)"},  # one label per step would pile up; the title tells
                "ticklen": 2,
                "currentvalue": {
                    "prefix": "t = " if motion.timed else "path parameter ",
                    "suffix": f" {unit}",
                    "font": {"color": "#222", "size": 13},
                },
                "steps": [
                    {
                        "label": f"{motion.t[f]:.2f}",
                        "method": "animate",
                        "args": [
                            [str(f)],
                            {
                                "mode": "immediate",
                                "frame": {"duration": 0, "redraw": True},
                                "transition": {"duration": 0},
                            },
                        ],
                    }
                    for f in range(len(frames))
                ],
            }
        ],
    }
    data = {
        "scenario": problem.name,
        "nodes": path.nodes,
        "node_end_effector_m": path.points[:, -1].tolist(),
        "node_joints_deg": np.degrees(path.q).tolist(),
        "frame_times": motion.t.tolist(),
        "frame_timed": motion.timed,
        "frame_end_effector_m": motion.points[:, -1].tolist(),
        "frame_base_pose": motion.base.tolist(),
        "free_floating": floating,
        "moving_traces": moving,
        "arm_trace": first,
        "end_effector_trace": first + 2,
        "body_trace": body_trace,  # the moving body's mesh (free-floating base with a body), else null
    }
    return {"data": traces, "layout": layout, "frames": frames}, data


def view_html(
    problem: Problem, path: FoundPath, tree_ee: FloatArray, traj: Trajectory | None, label: str
) -> str:
    """The whole view.html page: plotly.js bundled (it works offline) and the data block."""
    import plotly.io as pio

    figure, data = view_figure(problem, path, tree_ee, traj, label)
    html = pio.to_html(
        figure,
        include_plotlyjs=True,
        full_html=True,
        auto_play=False,
        div_id=DIV_ID,
        validate=False,
        config={"displaylogo": False, "responsive": True, "scrollZoom": True},
    )
    block = f'<script type="application/json" id="{DATA_ID}">{json.dumps(data, allow_nan=False)}</script>\n'
    head = f"<title>{_escape(label)} · spacearm view</title>\n"
    return html.replace("<head>", "<head>\n" + head, 1).replace("</body>", block + "</body>", 1)


def _escape(text: str) -> str:
    import html

    return html.escape(text)
