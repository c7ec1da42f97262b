"""Compile (or load from numba's on-disk cache) the kernels a command uses, before its first timed call.

The kernels come in named groups (`GROUPS`), each warmed by calling its kernels once on a tiny problem
with the argument types real calls use: the first run on a machine compiles them (seconds per kernel,
minutes in all), later runs load numba's cache (milliseconds per kernel). A group compiles the callees
it needs that no earlier group compiled; groups can also be warmed in separate processes side by side
(`spacearm warm-up --jobs`: `core/jit.py` locks numba's cache saves, which are not safe for two processes
on their own). `tests/test_warmup.py` checks that after
`warm_up()` no shipped scenario's plan, with any planner, needs a signature the warm-up did not load.
"""

from __future__ import annotations

import dataclasses
import functools
import multiprocessing
import multiprocessing.process
import time
import traceback
from collections.abc import Callable, Collection
from dataclasses import dataclass
from multiprocessing.queues import Queue
from typing import Any, NamedTuple

import numpy as np

from spacearm_cli.core import collision, edges, kinematics
from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.broad_phase import MIN_OBSTACLES
from spacearm_cli.core.compile_clock import compile_seconds, warming
from spacearm_cli.core.floating.base_motion import integrate_edge
from spacearm_cli.core.floating.mass import slender_link_mass_properties
from spacearm_cli.core.floating.pose import IDENTITY_POSE, placed_joint_positions, quat_matrix_into
from spacearm_cli.core.ik.pose import rotation_vector
from spacearm_cli.core.ik.solve import SOLVERS, solve_many
from spacearm_cli.core.planning.plan import plan
from spacearm_cli.core.planning.registry import PLANNERS, planner_spec
from spacearm_cli.core.planning.shortcut import shortcut_floating_path, shortcut_path
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.verify import compiled as verify_compiled
from spacearm_cli.core.verify import distances as verify_distances
from spacearm_cli.core.world import Shapes, box_row


@dataclass(frozen=True, slots=True)
class _Fixtures:
    """The tiny problems the groups warm their kernels on (read-only arrays, as a `Chain` makes them)."""

    chain: Chain  # two joints
    problem: Problem  # one sphere, capsule and box; a body box
    crowd: Problem  # `MIN_OBSTACLES` spheres: the obstacles' sphere tree
    pose: Problem  # a full-pose target
    checked: Problem  # three joints: link pairs
    path: FloatArray  # (2, 3) a path of `checked`


@functools.cache
def _fixtures() -> _Fixtures:
    """This process's `_Fixtures`, built on first use."""
    chain = Chain.unlimited([[0.0, 0.0, 0.1, 0.0], [0.1, 0.0, 0.0, 0.0]], [0.1, 0.0, 0.0, 0.0])
    obstacles = Shapes(
        spheres=np.array([[1.0, 1.0, 1.0, 0.1]]),
        capsules=np.array([[1.0, -1.0, 1.0, 1.0, -1.0, 1.5, 0.1]]),
        boxes=box_row([-1.0, 1.0, 1.0], [0.1, 0.2, 0.3])[None, :],
    )
    body = Shapes(boxes=box_row([0.0, 0.0, -0.5], [0.4, 0.4, 0.4])[None, :])
    target = np.array([0.1, 0.1, 0.1])
    problem = Problem(chain, np.zeros(2), target, 0.01, obstacles, body=body)
    angles = np.linspace(0.0, 2.0 * np.pi, MIN_OBSTACLES, endpoint=False)
    ring = np.column_stack(
        [np.cos(angles), np.sin(angles), np.full(MIN_OBSTACLES, 1.0), np.full(MIN_OBSTACLES, 0.05)]
    )
    crowd = Problem(chain, np.zeros(2), target, 0.01, Shapes(spheres=ring), body=body)
    pose = dataclasses.replace(problem, target_rotation=np.eye(3), angular_tolerance=0.1)
    three = Chain.unlimited(
        [[0.0, 0.0, 0.1, 0.0], [0.1, 0.0, 0.0, 0.0], [0.1, 0.0, 0.0, 0.0]], [0.1, 0.0, 0.0, 0.0]
    )
    checked = Problem(three, np.zeros(3), target, 0.01, obstacles, body=body)
    return _Fixtures(chain, problem, crowd, pose, checked, np.array([np.zeros(3), np.full(3, 0.1)]))


def _floating(problem: Problem) -> Problem:
    """`problem` on a free-floating 100 kg base (slender links)."""
    mass = slender_link_mass_properties(
        problem.chain.segments, base_mass=100.0, base_com=np.zeros(3), base_inertia=np.eye(3)
    )
    return dataclasses.replace(problem, mass=mass)


def _kinematics_and_collision() -> None:
    """Forward kinematics, the base placement, the collision model and the certified edge check."""
    f = _fixtures()
    arm, q = f.chain.arrays, np.zeros(2)
    kinematics.joint_positions(arm, q)
    kinematics.fk_frames(arm, q)
    kinematics.position_jacobian(arm, q)
    f.chain.link_segments(q)
    for problem in (f.problem, f.crowd):
        collision.configuration_contact(problem, q)
        edges.check_edge(problem, q, q + 0.1)
    kinematics.joint_positions_batch(arm, np.zeros((2, 2)))
    placed_joint_positions(arm, np.zeros((1, 2)), IDENTITY_POSE[None, :])
    rotation = np.empty((3, 3))  # a full-pose target's final angle, as the path.json report takes it
    quat_matrix_into(IDENTITY_POSE[:4].copy(), rotation)
    assert f.pose.target_rotation is not None
    rotation_vector(rotation, f.pose.target_rotation, np.empty(3))


def _verifier() -> None:
    """The independent verifier's own distances (gufuncs) and certificates, fixed base."""
    f = _fixtures()
    x = np.zeros((1, 3))
    verify_distances.point_segment_distance(x, x, x + 1.0)
    verify_distances.segment_segment_distance(x, x + 1.0, x, x - 1.0)
    verify_distances.segment_box_distance(x, x + 1.0, f.problem.obstacles.boxes)
    verify_compiled.certify_fixed_edges(f.checked, f.path)
    verify_compiled.certify_edge_parts(f.checked, f.path[0], f.path[1], np.array([1e-4, np.inf]))
    verify_compiled.certify_pairs(f.checked, f.path[0], f.path[1])


def _floating_base() -> None:
    """The free-floating base's integration and the verifier's free-floating certificates."""
    f = _fixtures()
    moving = _floating(f.problem)
    assert moving.mass is not None
    q = moving.q_start
    integrate_edge(moving.chain, moving.mass, q, q + 0.1, np.array([1.0, 0.0, 0.0, 0.0]), np.zeros(3), 2)
    verify_compiled.certify_floating_edges(_floating(f.checked), f.path, 2, 8, np.inf)


def _planner(name: str, floating: bool) -> Callable[[], None]:
    """Warm planner `name` on a fixed or a free-floating base (shortcutting is a group of its own)."""

    def warm() -> None:
        f = _fixtures()
        options = planner_spec(name).options.build({"max_iterations": 20, "shortcut": False})
        problems = (f.problem, f.crowd, f.pose)
        for problem in tuple(_floating(p) for p in problems) if floating else problems:
            plan(problem, options, np.random.default_rng(0))

    return warm


def _shortcut() -> None:
    """Shortcutting a fixed-base path."""
    f = _fixtures()
    shortcut_path(f.checked, f.path, np.random.default_rng(0), rounds=2)


def _floating_shortcut() -> None:
    """Shortcutting a free-floating path (its base poses integrated again)."""
    f = _fixtures()
    moving = _floating(f.checked)
    assert moving.mass is not None
    quats, positions = integrate_edge(
        moving.chain, moving.mass, f.path[0], f.path[1], IDENTITY_POSE[:4].copy(), np.zeros(3), 2
    )
    poses = np.array([IDENTITY_POSE, np.concatenate([quats[-1], positions[-1]])])
    shortcut_floating_path(moving, f.path, poses, np.random.default_rng(0), rounds=2)


def _ik_solvers() -> None:
    """The five IK solvers, as `bench-ik` calls them."""
    f = _fixtures()
    for code in range(len(SOLVERS)):
        solve_many(code, f.chain.arrays, np.zeros(2), np.array([[0.1, 0.1, 0.0]]), 3, 1e-4)


def _floating_name(name: str) -> str:
    """A planner's free-floating group."""
    return f"{name}, free-floating"


# Every group, by the name progress lines show, in the order `warm_up` warms them.
GROUPS: dict[str, Callable[[], None]] = {
    "kinematics and collision": _kinematics_and_collision,
    "verifier": _verifier,
    **{name: _planner(name, False) for name in PLANNERS},
    "shortcut": _shortcut,
    "free-floating base": _floating_base,
    **{_floating_name(name): _planner(name, True) for name, spec in PLANNERS.items() if spec.free_floating},
    "shortcut, free-floating": _floating_shortcut,
    "ik solvers": _ik_solvers,
}


# Each group's cold compile on this project's 2-core machine [s] (`spacearm warm-up`, an empty cache, one
# process), for the notice a command prints before it compiles (`expected_compile_s`); the planners'
# from their registry entries (`PlannerSpec.compile_s`).
COLD_COMPILE_S: dict[str, float] = {
    "kinematics and collision": 23.0,
    "verifier": 19.0,
    **{name: spec.compile_s[0] for name, spec in PLANNERS.items()},
    "shortcut": 5.0,
    "free-floating base": 25.0,
    **{_floating_name(name): spec.compile_s[1] for name, spec in PLANNERS.items() if spec.free_floating},
    "shortcut, free-floating": 12.0,
    "ik solvers": 11.0,
}


def expected_compile_s(
    planners: Collection[str] = tuple(PLANNERS), floating: bool = True, ik: bool = True, shortcut: bool = True
) -> float:
    """Roughly how long compiling `groups_for(planners, floating, ik, shortcut)` takes from an empty
    cache [s]."""
    return sum(COLD_COMPILE_S[name] for name in groups_for(planners, floating, ik, shortcut))


def groups_for(
    planners: Collection[str] = tuple(PLANNERS), floating: bool = True, ik: bool = True, shortcut: bool = True
) -> list[str]:
    """The groups a command with `planners` (names in the registry) needs, in `GROUPS`'s order: always
    kinematics, collision and the verifier; with `shortcut` shortcutting (also for a planner that
    `needs_shortcut`, RRT*: its warm start shortens its first path); with `floating` the free-floating
    base's, and each planner's free-floating group (and shortcutting's); with `ik` the IK solvers."""
    names = [planner_spec(p).name for p in planners]
    shortcut = shortcut or any(planner_spec(p).needs_shortcut for p in planners)
    wanted = {"kinematics and collision", "verifier", *names, *(["shortcut"] if shortcut else [])}
    if floating:
        wanted |= {
            "free-floating base",
            *(_floating_name(p) for p in planners if planner_spec(p).free_floating),
            *(["shortcut, free-floating"] if shortcut else []),
        }
    if ik:
        wanted.add("ik solvers")
    return [name for name in GROUPS if name in wanted]


def warm_group(name: str) -> float:
    """Warm the group `name` in this process; returns the seconds it took (counted as kernel time)."""
    t0 = time.perf_counter()
    with warming():
        GROUPS[name]()
    return time.perf_counter() - t0


def warm_group_job(name: str) -> tuple[str, float, float]:
    """Warm the group `name`: (name, seconds it took, seconds of it compiling)."""
    before = compile_seconds()
    seconds = warm_group(name)
    return name, seconds, compile_seconds() - before


def families() -> list[list[str]]:
    """`GROUPS` as chains that share few callees, each in `GROUPS`'s order: the fixed base's (kinematics,
    collision, the verifier, the planners, shortcutting), the free-floating base's, and the IK solvers'.
    Within a chain a group loads what the groups before it compiled; two chains side by side compile
    only the kinematics twice."""
    floating = [name for name in GROUPS if name == "free-floating base" or name.endswith(", free-floating")]
    ik = ["ik solvers"]
    fixed = [name for name in GROUPS if name not in floating and name not in ik]
    return [fixed, floating, ik]


def chains(jobs: int) -> list[list[str]]:
    """`families()` dealt to at most `jobs` processes, the longest first to the least loaded (by
    `COLD_COMPILE_S`); empty chains are left out."""
    loads: list[tuple[float, int, list[str]]] = [(0.0, index, []) for index in range(max(1, jobs))]
    ordered = sorted(families(), key=lambda chain: -sum(COLD_COMPILE_S[n] for n in chain))
    for family in ordered:
        load, index, names = min(loads)
        loads[index] = (load + sum(COLD_COMPILE_S[n] for n in family), index, names + family)
    return [names for _, _, names in loads if names]


# Groups that share no callee with the others (the verifier shares no code with the planners): a command
# that has to compile warms them in a second process meanwhile (`start_aside`).
INDEPENDENT = ("verifier",)


class Aside(NamedTuple):
    """A helper process warming groups, with the queue it reports on: the queue must live as long as the
    process (a spawned child unpickles it after it starts; freed in the parent, its semaphore is gone)."""

    process: multiprocessing.process.BaseProcess
    results: Queue[Any]

    def join(self) -> None:
        """Wait until the helper has ended (whether it compiled its groups or died)."""
        self.process.join()


def start_aside(names: list[str]) -> Aside:
    """Start warming the groups `names` in a spawned process of their own (numba and fork do not mix
    well), which ends when they are in numba's cache; the caller joins it, then loads them."""
    context = multiprocessing.get_context("spawn")
    results: Queue[Any] = context.Queue()
    child = context.Process(target=warm_chain, args=(names, results), daemon=True)
    child.start()
    return Aside(child, results)


def warm_chain(names: list[str], results: Queue[Any]) -> None:
    """Warm the groups `names` in order, putting `warm_group_job`'s answer for each on `results` (the
    child of `spacearm warm-up --jobs`); an exception is put there as its traceback's text."""
    try:
        for name in names:
            results.put(warm_group_job(name))
    except BaseException:
        results.put(traceback.format_exc())
        raise


def warm_up(
    planners: Collection[str] = tuple(PLANNERS),
    floating: bool = True,
    ik: bool = True,
    shortcut: bool = True,
    on_group: Callable[[str, float], None] | None = None,
) -> float:
    """Warm the groups `groups_for(planners, floating, ik, shortcut)` names, one after the other;
    returns the seconds it took. `on_group(name, seconds)` is called after each."""
    t0 = time.perf_counter()
    for name in groups_for(planners, floating, ik, shortcut):
        seconds = warm_group(name)
        if on_group is not None:
            on_group(name, seconds)
    return time.perf_counter() - t0
