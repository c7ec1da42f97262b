"""Property: on a free-floating base, no path the planners call verified collides, by an independent dense
check of the moving spacecraft (a pinocchio free-flyer integrated from zero momentum and coal distances,
at most 1 mm of motion between samples: `tests.oracle_floating`).

Random scenes: a 3-5 joint arm on a spacecraft of 100-5000 kg (a bus box, sometimes a panel), and
obstacles (spheres, boxes, capsules) put 1-50 mm from the body, from a link and from the tool at the start
or at a configuration reaching the target, where the moving base makes a miss most likely. Each scene is
planned by one of the planners, with and without shortcutting, and a small budget. Every path the
independent verifier passes is then checked densely; the runs are counted, and each block of them
reports, in the terminal summary's "tallies", how many it ran, how many were verified and how many the
dense check found colliding (none).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, note, settings
from hypothesis import strategies as st

from spacearm_cli.core.floating.mass import slender_link_mass_properties
from spacearm_cli.core.planning.plan import plan
from spacearm_cli.core.planning.registry import planner_spec
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.verify import verify_path
from spacearm_cli.core.verify.geometry import IDENTITY_POSE, body_obstacle_clearances_np, world_clearance_np
from spacearm_cli.core.world import Shapes, box_row
from tests.conftest import TALLY
from tests.oracle_floating import check_floating_path

RecordProperty = Callable[[str, object], None]

BLOCKS = 8  # parametrised blocks (so that the suite's workers share them)
PLANS_PER_BLOCK = 128  # 1024 plans in all
MARGIN = 1e-4  # [m] the planners' clearance margin
RRT = {"step": 0.15, "goal_bias": 0.2}
SHORTCUT = {"shortcut": True, "shortcut_rounds": 30}
SETTINGS = (
    ("rrt", {"max_iterations": 4000, **RRT}),
    ("rrt", {"max_iterations": 4000, **RRT, **SHORTCUT}),
    ("rrt-connect", {"max_iterations": 2000}),
    ("rrt-connect", {"max_iterations": 2000, **SHORTCUT}),
    ("rrt-star", {"max_iterations": 60, "warm_start": True}),
)
TIME_LIMIT_S = 1.0  # per plan


@dataclass
class Tally:
    """What one block ran: plans, paths found, paths verified, verified paths the dense check rejected."""

    plans: int = 0
    found: int = 0
    verified: int = 0
    colliding: int = 0


def _chain(rng: np.random.Generator) -> Chain:
    """A random 3-5 joint DH arm, links 0.15-0.45 m, joint 1 0.35 m above the base frame's origin."""
    n = int(rng.integers(3, 6))
    rows = [[0.0, 0.0, 0.35, 0.0]]
    for _ in range(n - 1):
        length = rng.uniform(0.15, 0.45)
        phi = rng.uniform(0.0, np.pi / 2)
        rows.append(
            [length * np.cos(phi), float(rng.choice([0.0, np.pi / 2, -np.pi / 2])), length * np.sin(phi), 0.0]
        )
    ee = [rng.uniform(0.1, 0.3), float(rng.choice([0.0, np.pi / 2])), 0.0, 0.0]
    radii = np.full(n, rng.uniform(0.01, 0.04))
    return Chain.from_dh(np.array(rows), np.array(ee), radii, np.tile([-np.pi, np.pi], (n, 1)))


def _shape_beside(rng: np.random.Generator, point: np.ndarray, normal: np.ndarray, gap: float) -> np.ndarray:
    """A random shape whose nearest point to `point` lies `gap` [m] from it along `normal` (a sphere,
    an axis-aligned box or a capsule across the normal), as (kind, row)."""
    kind = int(rng.integers(3))
    size = rng.uniform(0.02, 0.12)
    centre = point + normal * (gap + size)
    if kind == 0:
        return np.array([0, *centre, size])
    if kind == 1:
        return np.array([1, *box_row(centre, np.full(3, 2 * size), [0.0, 0.0, 0.0])])
    across = np.cross(normal, rng.normal(size=3))
    across = across / np.linalg.norm(across) * rng.uniform(0.02, 0.15)
    return np.array([2, *(centre - across), *(centre + across), size])


def _shapes(rows: list[np.ndarray]) -> Shapes:
    """Rows tagged by kind (0 sphere, 1 box, 2 capsule) into `Shapes`."""
    return Shapes(
        spheres=np.array([r[1:] for r in rows if r[0] == 0]).reshape(-1, 4),
        boxes=np.array([r[1:] for r in rows if r[0] == 1]).reshape(-1, 16),
        capsules=np.array([r[1:] for r in rows if r[0] == 2]).reshape(-1, 7),
    )


def scene(seed: int) -> Problem | None:
    """The random scene of `seed` (None when its draw has no valid start)."""
    rng = np.random.default_rng(seed)
    chain = _chain(rng)
    n = chain.n_joints
    mass = float(10 ** rng.uniform(np.log10(100.0), np.log10(5000.0)))
    side = rng.uniform(0.3, 0.6)
    body_rows = [box_row([0.0, 0.0, 0.0], [side, side, 0.5], [0.0, 0.0, 0.0])]
    if rng.random() < 0.5:
        body_rows.append(box_row([side / 2 + 0.5, 0.0, 0.0], [1.0, 0.6, 0.03], [rng.uniform(-30, 30), 0, 0]))
    body = Shapes(boxes=np.array(body_rows))
    mass_model = slender_link_mass_properties(
        np.array(chain.segments),
        base_mass=mass,
        base_com=np.zeros(3),
        base_inertia=mass * side**2 / 6 * np.eye(3),
    )
    q_start = rng.uniform(-np.pi, np.pi, n)
    q_goal = rng.uniform(-np.pi, np.pi, n)
    target = chain.joint_positions(q_goal)[-1]
    bare = Problem(chain, q_start, target, 0.02, Shapes(), mass=mass_model, body=body)
    for q in (q_start, q_goal):
        if world_clearance_np(bare, chain.link_segments(q)[None])[0] <= 0.02:
            return None
    # Obstacles beside the body (its side faces, where the arm does not stand), a link and the tool; each
    # kept only if the start and the goal configuration stay clear of it (by 5 mm).
    rows = []
    for _ in range(2):
        axis = int(rng.integers(2))
        sign = float(rng.choice([-1.0, 1.0]))
        point = np.array(
            [rng.uniform(-side / 2, side / 2), rng.uniform(-side / 2, side / 2), rng.uniform(-0.25, 0.2)]
        )
        point[axis] = sign * side / 2
        rows.append(_shape_beside(rng, point, sign * np.eye(3)[axis], rng.uniform(0.001, 0.05)))
    for q in (q_start, q_goal):
        P = chain.joint_positions(q)
        k = int(rng.integers(1, n))
        point = P[k] + rng.uniform() * (P[k + 1] - P[k])
        away = np.cross(P[k + 1] - P[k], rng.normal(size=3))
        away /= np.linalg.norm(away)
        rows.append(_shape_beside(rng, point + away * chain.link_radii[k], away, rng.uniform(0.001, 0.05)))
    tip = chain.joint_positions(q_goal)[-1]
    towards = rng.normal(size=3)
    rows.append(_shape_beside(rng, tip, towards / np.linalg.norm(towards), rng.uniform(0.001, 0.05) + 0.03))
    kept = []
    for row in rows:
        trial = Problem(chain, q_start, target, 0.02, _shapes([row]), mass=mass_model, body=body)
        gaps = [world_clearance_np(trial, chain.link_segments(q)[None])[0] for q in (q_start, q_goal)]
        body_gap = body_obstacle_clearances_np(trial, IDENTITY_POSE[None, :4], IDENTITY_POSE[None, 4:])
        if min(gaps) > 0.005 and body_gap.min() > 10 * MARGIN:
            kept.append(row)
    if not kept:
        return None
    return Problem(chain, q_start, target, 0.02, _shapes(kept), mass=mass_model, body=body)


def run_block(block: int, seeds: st.SearchStrategy[int]) -> Tally:
    """Plan `PLANS_PER_BLOCK` random scenes of the block, check every verified path densely."""
    tally = Tally()

    @settings(
        max_examples=PLANS_PER_BLOCK,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
    )
    @given(seeds, st.integers(0, len(SETTINGS) - 1))
    def check(seed: int, which: int) -> None:
        problem = scene(seed)
        assume(problem is not None)
        assert problem is not None
        algorithm, values = SETTINGS[which]
        options = planner_spec(algorithm).options.build(
            {**values, "time_limit": TIME_LIMIT_S, "clearance_margin": MARGIN}
        )
        note(f"seed {seed}, {algorithm} {values}")
        result = plan(problem, options, np.random.default_rng(seed))
        tally.plans += 1
        if not result.status.success or len(result.path) < 2:
            return
        tally.found += 1
        path = result.found_path(problem)
        verification = verify_path(problem, path.q, path.points, path.base, problem.rk4_steps)
        if not verification.passed:
            return
        tally.verified += 1
        report = check_floating_path(problem, path.q, path.base, max_motion=1e-3)
        if report.collides:
            tally.colliding += 1
        assert not report.collides, report.first_contact
        assert report.base_pose_error < 1e-7
        assert verification.min_clearance <= report.min_clearance + 1e-9  # a lower bound

    check()
    return tally


@pytest.mark.parametrize("block", range(BLOCKS))
def test_no_verified_free_floating_path_collides(block: int, record_property: RecordProperty) -> None:
    tally = run_block(block, st.integers(block * 10**6, (block + 1) * 10**6 - 1))
    record_property(
        TALLY,
        f"free-floating property block {block}: {tally.plans} plans, {tally.found} paths found, "
        f"{tally.verified} verified, {tally.colliding} colliding by the dense check",
    )
    assert tally.plans == PLANS_PER_BLOCK
    assert tally.verified >= tally.plans // 4  # the draw makes plannable scenes
