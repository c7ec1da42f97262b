"""JSON Schemas (draft 2020-12) of the scenario file and of path.json, shipped in docs/schemas/.

The scenario's comes from its Pydantic models (`scenario.schema.Scenario`), so it follows the loader; it
checks types and shapes, while the checks across fields stay the loader's (`scenario.semantics`).
path.json's is written out here as data, key by key, after `documents.path_document` and
`runner.timed_trajectory`: the tests validate every path.json they write against it.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Callable

from spacearm_cli.core.planning.options import SHARED_SETTINGS_KEYS
from spacearm_cli.core.planning.registry import PLANNERS
from spacearm_cli.core.schema_parts import JSON, NULL, NUMBER, STRING, array, closed, count, num, or_null, ref
from spacearm_cli.core.status import Status
from spacearm_cli.scenario.schema import Scenario

DRAFT = "https://json-schema.org/draft/2020-12/schema"
SCENARIO_ID = "urn:spacearm:schema:scenario:1"
PATH_ID = "urn:spacearm:schema:path:1"


def scenario_schema() -> JSON:
    """The scenario file's schema: the Pydantic models' validation schema (aliases as written in the
    file), with its draft, identifier and title."""
    body = Scenario.model_json_schema(by_alias=True, mode="validation")
    body.pop("title", None)
    body["description"] = (
        f"{body.get('description', '')} Types, shapes and bounds; the checks across fields (counts, link "
        "names, ordered limits, collisions at the start, the target's reach, whether a flat planner key is "
        "the file's planner's) are the loader's (`spacearm validate`)."
    ).strip()
    return {"$schema": DRAFT, "$id": SCENARIO_ID, "title": "spacearm scenario file", **body}


# ---------------------------------------------------------------------------------------------
# path.json: small building blocks, then the blocks of the document.


def _defs() -> dict[str, JSON]:
    """The shared parts of the path schema."""
    return {
        "vec3": array(NUMBER, "x, y, z", size=3),
        "planner": _planner(),
        "stats": _stats(),
        "verification": closed(
            {
                "passed": {"type": "boolean", "description": "every check held"},
                "checks": array(STRING, "the checks made, one sentence each", min_items=1),
                "failures": array(STRING, "the checks that failed (empty: passed)"),
                "base_integration_error": or_null(
                    num(
                        "free-floating base: the planner's RK4 against a finer integration, largest "
                        "difference at a node (quaternion components / m); null for a fixed base",
                        minimum=0,
                    )
                ),
            },
            "the independent re-verification of the path",
        ),
        "node": closed(
            {
                "joints_deg": array(NUMBER, "joint angles [deg], joints 1..N", min_items=1),
                "joint_positions": array(
                    ref("vec3"),
                    "joints 1..N, then the end-effector, inertial frame [m] (full precision)",
                    min_items=2,
                ),
                "end_effector": {**ref("vec3"), "description": "the end-effector [m]"},
                "base": ref("base_pose"),
            },
            "one path node",
            optional=("base",),
        ),
        "base_pose": closed(
            {
                "quat_wxyz": array(NUMBER, "attitude quaternion [w, x, y, z], base to inertial", size=4),
                "position_m": {**ref("vec3"), "description": "the base origin, inertial frame [m]"},
                "roll_pitch_yaw_deg": {**ref("vec3"), "description": "the attitude as Z-Y-X angles [deg]"},
            },
            "a free-floating base's pose at a node",
        ),
        "trajectory": _trajectory(),
    }


def _written(schema: JSON) -> JSON:
    """A nullable key's type where a planner writes it: `schema`'s (an `_or_null`) without null."""
    (kind,) = [k for k in schema["type"] if k != "null"]
    return {"type": kind}


def _planner() -> JSON:
    """path.json's `planner` block: every key of every planner, then per algorithm which it writes."""
    properties: dict[str, JSON] = {
        "algorithm": {"enum": list(PLANNERS), "description": "the planner that ran"},
        "step": or_null(num("rrt: the step u [m]; null for a joint-space planner", exclusive=0)),
        "goal_bias": or_null(
            {**num("rrt: p_goal; rrt-star: its goal bias; null for rrt-connect", minimum=0), "maximum": 1}
        ),
        "seed": count("the random seed"),
        "max_iterations": count("the iteration budget", minimum=1),
        "time_limit_s": or_null(num("the wall-clock limit [s]; null: none", minimum=0)),
        "joint_step_rad": or_null(
            num("joint-space planners: the extension step [rad]; null for rrt", exclusive=0)
        ),
        "shortcut": {"type": "boolean", "description": "the found path was to be shortened"},
        "ik_solver": {"enum": ["fabrik-paper", "fabrik"], "description": "rrt: the IK of each new node"},
        "ik_operations": count("rrt: FABRIK operations (or iterations) per node", minimum=1),
        "goal_connect": {"type": "boolean", "description": "rrt: goal connection (ours) on"},
        "connect_radius_m": or_null(
            num("rrt: the goal-connection radius in use [m]; null without goal connection", exclusive=0)
        ),
        "sampling": closed(
            {"min": ref("vec3"), "max": ref("vec3")}, "rrt: the box random points are drawn from [m]"
        ),
        "reaction_null_space": {"type": "boolean", "description": "rrt: reaction-null-space steps"},
        "goal_configurations": {
            **count("joint-space planners: IK solutions of the target asked for", minimum=1),
            "maximum": 64,
        },
        "warm_start": {"type": "boolean", "description": "rrt-star: started from RRT-Connect's path"},
        "goal_configurations_deg": or_null(
            array(
                array(NUMBER, min_items=1),
                "joint-space planners: the goal configurations planned to [deg]; null for rrt",
            )
        ),
        "edge_check": closed(
            {
                "method": STRING,
                "clearance_margin_m": num(
                    "an edge whose clearance falls to this or below is rejected [m]", exclusive=0
                ),
            },
            "how edges are certified",
        ),
        "base": {"enum": ["fixed", "free-floating"], "description": "the spacecraft's base"},
        "base_rk4_steps_per_edge": or_null(
            {**count("free-floating: RK4 steps per edge; null for a fixed base", minimum=1), "maximum": 1000}
        ),
        "max_attitude_change_deg": or_null(
            {
                **num(
                    "free-floating: the limit on the spacecraft's rotation from its start attitude [deg]; "
                    "null: none",
                    exclusive=0,
                ),
                "exclusiveMaximum": 180,
            }
        ),
    }
    own = {name: spec.settings_keys for name, spec in PLANNERS.items()}
    common = [k for k in properties if not any(k in keys for keys in own.values())]
    cases: list[JSON] = []
    for name, spec in PLANNERS.items():
        others = {k for other in own.values() for k in other} - set(spec.settings_keys)
        shared = {k: _written(properties[k]) if k in spec.shared_keys else NULL for k in SHARED_SETTINGS_KEYS}
        then: JSON = {
            "required": list(spec.settings_keys),
            "properties": {k: False for k in sorted(others)} | shared,
        }
        cases.append({"if": {"properties": {"algorithm": {"const": name}}}, "then": then})
    cases.append(
        {
            "if": {"properties": {"base": {"const": "fixed"}}},
            "then": {"properties": {"base_rk4_steps_per_edge": {"type": "null"}}},
            "else": {"properties": {"base_rk4_steps_per_edge": {"type": "integer"}}},
        }
    )
    return {
        "type": "object",
        "description": "the planner, its seed and options: those every planner takes, and the chosen "
        "planner's own settings only",
        "properties": properties,
        "required": common,
        "additionalProperties": False,
        "allOf": cases,
    }


def _planner_stats() -> JSON:
    """The `stats` keys the planners own (`PlannerSpec.details`), each null allowed: the other planners
    write it null."""
    out: JSON = {}
    for spec in PLANNERS.values():
        for key, schema in spec.details.SCHEMA.items():
            kinds = schema.get("type", [])
            out[key] = schema if "null" in kinds else or_null(schema)
    return out


def _stats() -> JSON:
    """path.json's `stats` block."""
    return closed(
        {
            "iterations": count("iterations performed"),
            "tree_nodes": count("nodes in the tree (both trees for rrt-connect)", minimum=1),
            "path_nodes": count("nodes on the path (0: no path)"),
            "ee_path_length_m": num("end-effector polyline length through the nodes [m]", minimum=0),
            "joint_path_length_rad": num("joint-space length, the sum of |Δq|₂ over the edges", minimum=0),
            "min_clearance_m": or_null(
                num(
                    "certified lower bound of the clearance along the continuous path [m]; null without "
                    "a verification or with nothing to collide with"
                )
            ),
            "min_self_clearance_m": or_null(
                num("the least clearance between the checked link pairs [m]; null: none checked")
            ),
            "closest_link_pair": or_null(
                array({"type": "integer", "minimum": 1}, "the links (1-based) that come closest", size=2)
            ),
            "min_body_clearance_m": or_null(
                num(
                    "certified lower bound of the spacecraft's body's clearance to the obstacles along the "
                    "continuous path [m]; null without a verification, a body or obstacles"
                )
            ),
            "closest_body_obstacle": or_null(
                closed(
                    {"body": STRING, "obstacle": STRING},
                    "the body shape and the obstacle (their labels) that come closest; null as above",
                )
            ),
            "final_distance_m": or_null(
                num("the last node's end-effector from the target [m]; null without a path", minimum=0)
            ),
            "final_angle_deg": or_null(
                {
                    **num(
                        "full-pose target: the last node's end-effector frame from the target frame [deg]; "
                        "null for a position target or without a path",
                        minimum=0,
                    ),
                    "maximum": 180,
                }
            ),
            "best_distance_m": num("the least distance of a node to the target [m]", minimum=0),
            "rejected": closed(
                {
                    k: count(f"extensions rejected: {k}")
                    for k in ("collision", "joint_limits", "no_progress", "attitude_limit")
                },
                "rejected extensions by reason",
            ),
            "edge_check_steps": count("configurations the certified edge checks evaluated"),
            "goal_connection_attempts": count("converging solves tried towards the target"),
            "first_solution_iteration": or_null(count("the iteration of the first path; null: none")),
            "time_limit_fired": {"type": "boolean", "description": "the wall-clock limit stopped the run"},
            **_planner_stats(),
            "shortcut": or_null(
                closed(
                    {
                        "joint_length_before": num("joint-space length before [rad]", minimum=0),
                        "joint_length_after": num("joint-space length after [rad]", minimum=0),
                        "ee_length_before": num("end-effector length before [m]", minimum=0),
                        "ee_length_after": num("end-effector length after [m]", minimum=0),
                        "nodes_before": count("path nodes before", minimum=1),
                        "nodes_after": count("path nodes after", minimum=1),
                        "shortcuts": count("random shortcuts accepted"),
                        "removed": count("nodes the final pass removed"),
                        "edge_checks": count("certified edge checks run"),
                        "edge_check_steps": count("configurations they evaluated"),
                    },
                    "what shortcutting did; null when it did not run",
                )
            ),
            "base": or_null(
                closed(
                    {
                        "attitude_change_deg": num("the spacecraft's turn, start to end [deg]", minimum=0),
                        "displacement_m": num("its displacement, start to end [m]", minimum=0),
                        "max_attitude_change_deg": num(
                            "its largest turn from the start attitude along the motion [deg], at the "
                            "verifier's integration nodes (at the path's nodes without a verification)",
                            minimum=0,
                        ),
                        "max_displacement_m": num("its largest displacement at a node [m]", minimum=0),
                    },
                    "free-floating base: the spacecraft's motion along the path; null for a fixed base or "
                    "without a path",
                )
            ),
        },
        "the run's statistics",
    )


def _trajectory() -> JSON:
    """path.json's `trajectory` block (`runner.timed_trajectory`)."""
    modes = {"enum": ["polyline", "spline"]}
    per_joint = {"type": "number", "exclusiveMinimum": 0}
    return closed(
        {
            "requested_mode": {**modes, "description": "the mode asked for"},
            "mode": {**modes, "description": "the mode used"},
            "note": or_null({"type": "string", "description": "why the mode differs; null: it does not"}),
            "duration_s": num("the trajectory's duration [s]", minimum=0),
            "samples": count("rows of trajectory.csv", minimum=1),
            "sample_dt_s": {**num("the sampling interval [s]", exclusive=0), "maximum": 1},
            "max_velocity_deg_s": array(per_joint, "joint velocity limits [deg/s]", min_items=1),
            "max_acceleration_deg_s2": array(per_joint, "joint acceleration limits [deg/s²]", min_items=1),
            "peak_velocity_ratio": num("the largest |velocity| / limit over the samples", minimum=0),
            "peak_acceleration_ratio": num("the largest |acceleration| / limit", minimum=0),
            "node_times_s": array(num("", minimum=0), "when each path node is passed [s]", min_items=1),
            "checks": closed(
                {"passed": {"type": "boolean"}, "failures": array(STRING)},
                "the trajectory's independent checks",
            ),
            "file": {"const": "trajectory.csv"},
        },
        "the timed trajectory of a verified path",
    )


def path_schema() -> JSON:
    """path.json's schema (`report.documents.path_document`, and the `trajectory` block of
    `runner.run_plan`): every key, its type and nullability, and how the blocks depend on each other."""
    properties: dict[str, JSON] = {
        "schema_version": {"const": 1},
        "scenario": closed(
            {
                "name": {"type": "string", "minLength": 1},
                "sha256": {"type": "string", "pattern": "^[0-9a-f]{64}$", "description": "of the file"},
            },
            "the scenario planned",
        ),
        "planner": ref("planner"),
        "success": {"type": "boolean", "description": "a path was found and passed the verification"},
        "status": {"enum": [s.value for s in Status], "description": "how the planner's run ended"},
        "reason": or_null({"type": "string", "description": "why there is no verified path; null: there is"}),
        "stats": ref("stats"),
        "verification": {
            "anyOf": [ref("verification"), {"type": "null"}],
            "description": "null when the planner found no path",
        },
        "timing": closed(
            {
                "planning_s": num("the planner's wall-clock time, compiling kernels left out [s]", minimum=0),
                "compile_s": num(
                    "the numba kernels' loading and compiling this plan waited for, before or during it [s]",
                    minimum=0,
                ),
                "shortcut_s": num("the shortcutting's [s], when it ran", minimum=0),
            },
            "wall-clock times, the only part that differs between runs of one seed",
            optional=("shortcut_s",),
        ),
        "path": array(ref("node"), "the path's nodes from the start; empty without a path"),
        "tree": closed(
            {
                "end_effector": array(ref("vec3"), "each node's end-effector [m], to 1 µm", min_items=1),
                "parent": array({"type": "integer", "minimum": -1}, "each node's parent, -1 for a root"),
            },
            "the planner's tree",
        ),
        "trajectory": {
            "anyOf": [ref("trajectory"), {"type": "null"}],
            "description": "present when the path was verified; null with trajectory mode none",
        },
    }
    rules: list[JSON] = [
        {  # a verified path: no reason, a passed verification, nodes
            "if": {"properties": {"success": {"const": True}}},
            "then": {
                "properties": {
                    "status": {"const": Status.EXACT_SOLUTION.value},
                    "reason": {"type": "null"},
                    "verification": {"properties": {"passed": {"const": True}}},
                    "path": {"minItems": 1},
                }
            },
            "else": {"properties": {"reason": {"type": "string"}, "trajectory": False}},
        },
        {  # the planner found a path exactly when its status says so; then it was verified
            "if": {"properties": {"status": {"const": Status.EXACT_SOLUTION.value}}},
            "then": {"properties": {"verification": {"type": "object"}, "path": {"minItems": 1}}},
            "else": {
                "properties": {
                    "verification": {"type": "null"},
                    "path": {"maxItems": 0},
                    "stats": {
                        "properties": {"path_nodes": {"const": 0}, "final_distance_m": {"type": "null"}}
                    },
                }
            },
        },
        {  # a free-floating base's pose at every node; none for a fixed base
            "if": {"properties": {"planner": {"properties": {"base": {"const": "free-floating"}}}}},
            "then": {"properties": {"path": {"items": {"required": ["base"]}}}},
            "else": {
                "properties": {
                    "path": {"items": {"properties": {"base": False}}},
                    "stats": {"properties": {"base": {"type": "null"}}},
                }
            },
        },
    ]
    schema = {
        "$schema": DRAFT,
        "$id": PATH_ID,
        "title": "spacearm path.json",
        "description": "What `spacearm plan` writes for one run (docs/planners.md): the scenario, the "
        "planner and its settings, the outcome, statistics, verification, timing, the path, the tree and "
        "the timed trajectory.",
        "type": "object",
        "properties": properties,
        "required": [k for k in properties if k != "trajectory"],
        "additionalProperties": False,
        "allOf": rules,
        "$defs": _defs(),
    }
    return copy.deepcopy(schema)  # no part shared with another call (or with the constants here)


SCHEMAS: dict[str, Callable[[], JSON]] = {"scenario": scenario_schema, "path": path_schema}


def schema_text(kind: str) -> str:
    """The schema `kind` ("scenario" or "path") as written to docs/schemas/<kind>.schema.json."""
    return json.dumps(SCHEMAS[kind](), indent=2) + "\n"
