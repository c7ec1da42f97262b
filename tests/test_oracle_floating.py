"""The independent free-floating oracle (`tests.oracle_floating`): its pinocchio model against the
verifier's numpy kinematics and momentum, its integration (and its dense output) against the verifier's
RK4 and finer steps, coal against closed forms, its clearance bounds' soundness, its branch and bound
against evaluating every sample, and its verdicts on planned and hand-made paths."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import pytest

from spacearm_cli.core.floating.mass import MassProperties, slender_link_mass_properties
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.verify.geometry import frames_np
from spacearm_cli.core.verify.momentum import base_twists_np, integrate_edge_np, quat_to_matrix
from spacearm_cli.core.world import Shapes, box_row, rpy_matrix
from spacearm_cli.runner import Plan, run_plan
from spacearm_cli.scenario import load_scenario, planner_options
from tests.oracle_floating import (
    _REQUEST,
    MAX_MOTION,
    PRUNE_TOL,
    FloatingModel,
    _box_solid,
    _category,
    _Counter,
    _exact,
    _exp6,
    _inverse,
    _Motions,
    _path_steps,
    _pose_vector,
    _segment_solid,
    _Solid,
    chain_frames,
    check_floating_path,
    check_plan_document,
    edge_grid,
    integrate_path,
)

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml"))
FLOATING = ["xie2020_free_floating", "spacecraft_bus_free_floating", "ssrms_capture_free_floating"]
IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


def _problem(name: str) -> Problem:
    return load_scenario(ROOT / "scenarios" / f"{name}.yaml").to_problem()


def _random_mass(rng: np.random.Generator, n: int) -> MassProperties:
    """Random mass properties: a light to heavy spacecraft off its base origin, links off their axes."""

    def inertia(scale: float) -> np.ndarray:
        A = rng.normal(size=(3, 3))
        return scale * (A @ A.T + 0.5 * np.eye(3))

    return MassProperties(
        float(rng.uniform(5.0, 500.0)),
        rng.normal(scale=0.2, size=3),
        inertia(1.0),
        rng.uniform(0.5, 10.0, n),
        rng.normal(scale=0.2, size=(n, 3)),
        np.stack([inertia(0.05) for _ in range(n)]),
    )


# --- the model ------------------------------------------------------------------------------------


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_pinocchio_kinematics_equal_the_verifiers(path: Path) -> None:
    """The pinocchio chain (and the oracle's batched numpy FK) give `frames_np`'s joint and end-effector
    frames in the base frame on random configurations of every shipped arm."""
    problem = load_scenario(path).to_problem()
    model = FloatingModel(problem)
    Q = np.random.default_rng(7).uniform(-np.pi, np.pi, (40, problem.chain.n_joints))
    reference = frames_np(problem.chain, Q)
    ours = np.stack([model.frames(q) for q in Q])
    np.testing.assert_allclose(ours, reference, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(chain_frames(model.origins, Q), reference, rtol=0.0, atol=1e-12)


@pytest.mark.parametrize("name", [*FLOATING, "random"])
def test_zero_momentum_base_twist_equals_the_verifiers(name: str) -> None:
    """pinocchio's zero-centroidal-momentum twist equals the verifier's Eq. 7 (`base_twists_np`, base axes,
    v of the base origin), and the whole system then has zero momentum at any base pose."""
    rng = np.random.default_rng(3)
    problem = _problem("xie2020_free_floating" if name == "random" else name)
    if name == "random":
        chain = problem.chain
        problem = Problem(chain, problem.q_start, problem.target, 0.01, Shapes(), mass=_random_mass(rng, 7))
    assert problem.mass is not None
    model = FloatingModel(problem)
    n = problem.chain.n_joints
    for _ in range(5):
        Q = rng.uniform(-np.pi, np.pi, (20, n))
        dq = rng.normal(size=n)
        reference = base_twists_np(problem.mass, frames_np(problem.chain, Q), dq)
        ours = model.base_twists(Q, dq)
        scale = 1.0 + float(np.max(np.abs(reference)))
        np.testing.assert_allclose(ours, reference, rtol=0.0, atol=1e-12 * scale)
        pose = np.concatenate([rng.normal(size=3), rng.normal(size=4)])
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = quat_to_matrix(pose[3:]), pose[:3]
        h = pin.computeCentroidalMomentum(
            model.model, model.data, model.configuration(Q[0], T), np.concatenate([ours[0], dq])
        )
        momentum_scale = problem.mass.total_mass * (1.0 + np.linalg.norm(ours[0]) + np.linalg.norm(dq))
        assert np.linalg.norm(h.vector) < 1e-12 * momentum_scale


def test_magnus_integration_is_fourth_order_and_matches_the_verifiers_rk4() -> None:
    """An edge of a light spacecraft (it turns ~35 deg): the Gauss-Magnus poses on the coarse grid equal
    a 4096-step RK4 of the verifier's to 1e-10 (1e-13 on a 4x finer one), and halving the steps cuts the
    error ~16-fold (fourth order)."""
    chain = _problem("xie2020_free_floating").chain
    mass = _random_mass(np.random.default_rng(5), 7)
    model = FloatingModel(Problem(chain, np.zeros(7), np.zeros(3), 0.01, Shapes(), mass=mass))
    rng = np.random.default_rng(11)
    q0 = rng.uniform(-np.pi, np.pi, 7)
    dq = rng.uniform(-1.0, 1.0, 7)
    quats, pos, _ = integrate_edge_np(chain, mass, q0, q0 + dq, IDENTITY, np.zeros(3), 4096, frames_np)
    reference = np.concatenate([quats[-1] * np.sign(quats[-1][0]), pos[-1]])
    assert np.degrees(2.0 * np.arccos(min(1.0, abs(reference[0])))) > 20.0  # the base did turn
    grid = edge_grid(dq)

    def end(refine: int) -> np.ndarray:
        s = np.linspace(0.0, 1.0, (grid.shape[0] - 1) * refine + 1)
        return _pose_vector(model.integrate(q0, dq, np.eye(4), s)[-1])

    assert np.max(np.abs(end(1) - reference)) < 1e-10
    assert np.max(np.abs(end(4) - reference)) < 1e-13
    finest = end(16)
    coarse, finer = np.max(np.abs(end(1) - finest)), np.max(np.abs(end(2) - finest))
    assert 10.0 < coarse / finer < 25.0


def test_exp6_equals_pinocchios() -> None:
    """The batched SE(3) exponential of the dense output equals `pinocchio.exp6`, across its Taylor
    series' switch (θ = 0.1) and for large turns."""
    rng = np.random.default_rng(8)
    for scale in (1e-9, 1e-4, 0.03, 0.0999, 0.1001, 0.5, 3.0):
        xi = rng.normal(size=(40, 6)) * scale
        ours = _exp6(xi)
        np.testing.assert_allclose(
            ours, np.stack([pin.exp6(x).homogeneous for x in xi]), rtol=0.0, atol=1e-14
        )


def test_dense_output_equals_fine_magnus_steps() -> None:
    """Light spacecraft turning up to ~80 deg on an edge: the steps' start poses are `integrate_path`'s,
    and the dense output inside every step equals 64 Gauss-Magnus steps from the step's start as closely
    as the step's own (fourth-order) end pose does, to 1e-9."""
    chain = _problem("xie2020_free_floating").chain
    rng = np.random.default_rng(12)
    dense = step = turned = 0.0
    for _ in range(3):
        mass = _random_mass(rng, 7)
        problem = Problem(chain, np.zeros(7), np.zeros(3), 0.01, Shapes(), mass=mass)
        model = FloatingModel(problem)
        Q = rng.uniform(-2.0, 2.0, (3, 7))
        steps = _path_steps(model, Q)
        nodes = np.array([_pose_vector(T) for T in steps.starts[steps.first]])
        np.testing.assert_allclose(nodes, integrate_path(problem, Q), rtol=0.0, atol=1e-14)
        u = np.linspace(0.0, 1.0, 65)
        for g in range(steps.h.shape[0] - 1):
            e = int(steps.edge[g])
            fine = model.integrate(Q[e], Q[e + 1] - Q[e], steps.starts[g], steps.s0[g] + u * steps.h[g])
            dense = max(dense, float(np.abs(steps.at(np.full(u.shape[0], g), u) - fine).max()))
            step = max(step, float(np.abs(steps.starts[g + 1] - fine[-1]).max()))
        turned = max(turned, float(np.degrees(2.0 * np.arccos(min(1.0, abs(nodes[-1, 0]))))))
    assert turned > 40.0
    assert dense < 3.0 * step + 1e-14 and dense < 1e-9


# --- coal and the clearance bounds ------------------------------------------------------------------


def _frames(*transforms: np.ndarray) -> np.ndarray:
    """A one-sample frames array (1, F, 4, 4): the inertial frame, then `transforms`."""
    return np.stack([np.eye(4), *transforms])[None]


def _random_transform(rng: np.random.Generator, spread: float = 0.3) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = rpy_matrix(rng.uniform(-np.pi, np.pi, 3))
    T[:3, 3] = rng.uniform(-spread, spread, 3)
    return T


def test_coal_clearances_equal_closed_forms() -> None:
    """Sphere-sphere (apart and overlapping) and capsule-box (closest at a capsule's end, or along its
    side over a face) clearances of the oracle's coal solids, in moved frames, to 1e-9."""
    rng = np.random.default_rng(2)
    for _ in range(200):
        a, b = rng.uniform(-0.5, 0.5, (2, 3))
        ra, rb = rng.uniform(0.01, 0.3, 2)
        Ta, Tb = _random_transform(rng), _random_transform(rng)
        A, B = _segment_solid(a, a, ra, 1, "a"), _segment_solid(b, b, rb, 2, "b")
        pa, pb = Ta[:3, :3] @ a + Ta[:3, 3], Tb[:3, :3] @ b + Tb[:3, 3]
        expected = np.linalg.norm(pa - pb) - ra - rb
        assert _exact(A, B, Ta, Tb) == pytest.approx(expected, abs=1e-9)
    for k in range(200):
        half = rng.uniform(0.05, 0.5, 3)
        rounding = 0.02 * (k % 2)
        row = box_row(rng.uniform(-0.3, 0.3, 3), 2.0 * half, rng.uniform(-np.pi, np.pi, 3))
        row[15] = rounding
        box = _box_solid(row, 1, "box")
        c, R = row[:3], row[3:12].reshape(3, 3)
        if k < 100:  # from a point outside the box, straight away from its nearest box point
            local = rng.uniform(-1.5, 1.5, 3) * half + rng.choice([-1.0, 1.0], 3) * 0.05
            nearest = np.clip(local, -half, half)
            if np.all(local == nearest):
                continue
            gap = float(np.linalg.norm(local - nearest))
            away = (local - nearest) / gap
            ends = np.stack([local, local + rng.uniform(0.0, 0.5) * away])
        else:  # along a face, within it, at height gap
            axis = int(rng.integers(3))
            u = [i for i in range(3) if i != axis]
            gap = float(rng.uniform(0.01, 0.3))
            ends = np.zeros((2, 3))
            ends[:, axis] = half[axis] + gap
            ends[:, u] = rng.uniform(-1.0, 1.0, (2, 2)) * half[u]
        r = float(rng.uniform(0.0, 0.9 * min(gap, 0.05)))  # apart: the closed form is the distance
        capsule = _segment_solid(c + ends[0] @ R.T, c + ends[1] @ R.T, r, 2, "capsule")
        T = _random_transform(rng)  # both in one moved frame
        assert _exact(box, capsule, T, T) == pytest.approx(gap - r - rounding, abs=1e-9)


def _random_solid(rng: np.random.Generator, frame: int) -> _Solid:
    kind = int(rng.integers(3))
    if kind == 0:
        c = rng.uniform(-0.3, 0.3, 3)
        return _segment_solid(c, c, float(rng.uniform(0.0, 0.2)), frame, "sphere")
    if kind == 1:
        a, b = rng.uniform(-0.5, 0.5, (2, 3))
        return _segment_solid(a, b, float(rng.uniform(0.0, 0.1)), frame, "capsule")
    row = box_row(rng.uniform(-0.3, 0.3, 3), rng.uniform(0.02, 0.9, 3), rng.uniform(-np.pi, np.pi, 3))
    row[15] = rng.choice([0.0, 0.03])
    return _box_solid(row, frame, "box")


def _moving_frames(
    rng: np.random.Generator, S: int, frames: int, spread: float = 0.3, speed: float = 0.3
) -> np.ndarray:
    """Frames (S, frames, 4, 4) of S samples: the inertial frame, then frames moving along random smooth
    motions ``T0 exp(t ξ + t² η)``, t in [0, 1], ξ and η of about `speed`."""
    out = np.empty((S, frames, 4, 4))
    out[:, 0] = np.eye(4)
    t = np.linspace(0.0, 1.0, S)
    for f in range(1, frames):
        T0 = _random_transform(rng, spread)
        xi, eta = rng.normal(scale=speed, size=(2, 6))
        out[:, f] = T0 @ _exp6(t[:, None] * xi + (t * t)[:, None] * eta)
    return out


def _motions(frames: np.ndarray) -> _Motions:
    """`_Motions` of frames (S, F, 4, 4) (frame 1 the base: the others' in it are its chain)."""
    return _Motions(frames, _inverse(frames[:, 1])[:, None] @ frames[:, 2:], {})


def test_the_clearance_bounds_are_sound_and_tight() -> None:
    """Random pairs of spheres, capsules and boxes (often overlapping, one inside another) in moving frames
    (or one in the inertial frame): the clearance changes between any two samples by at most the cones'
    spread, the separation along any unit vector bounds it below at every sample between two others, and
    along coal's normal at a sample it is the clearance there."""
    rng = np.random.default_rng(4)
    inside = 0
    for _ in range(150):
        S = 40
        frames = _moving_frames(rng, S, 3)
        fa, fb = (int(f) for f in rng.choice(3, 2, replace=False))
        A, B = _random_solid(rng, fa), _random_solid(rng, fb)
        d = np.array([_exact(A, B, frames[k, fa], frames[k, fb]) for k in range(S)])
        inside += int(np.sum(d < 0.0))
        cone = _motions(frames).cone(A, B)
        assert np.all(d[None, :] >= d[:, None] - np.abs(cone.C[None, :] - cone.C[:, None]) - 1e-9)
        for _ in range(4):
            i, k = sorted(int(x) for x in rng.choice(S, 2, replace=False))
            n = rng.normal(size=3)
            n /= np.linalg.norm(n)
            lb = cone.directional(n, cone.reach(n), i, k)
            assert np.all(d[i + 1 : k] >= lb - 1e-9)
        # Coal's normal at a sample, in the fixed solid's frame: the separation along it is the clearance.
        for k in range(0, S, 13):
            MA, MB = frames[k, fa] @ A.placement, frames[k, fb] @ B.placement
            result = coal.DistanceResult()
            coal.distance(
                A.geometry,
                coal.Transform3s(MA[:3, :3], MA[:3, 3]),
                B.geometry,
                coal.Transform3s(MB[:3, :3], MB[:3, 3]),
                _REQUEST,
                result,
            )
            n = result.normal @ frames[k, cone.fixed.frame, :3, :3]
            n *= 1.0 if cone.fixed_first else -1.0
            if d[k] > 1e-6:  # apart: the normal is the nearest points' direction
                assert cone.directional(n, cone.reach(n), k, k) == pytest.approx(d[k], abs=1e-9)
    assert inside > 300


def _brute_force(
    first: list[_Solid], second: list[_Solid], pairs: list[tuple[int, int]], frames: np.ndarray
) -> tuple[np.ndarray, tuple[int, str] | None]:
    """Every (sample, pair) clearance (S, P) and the first contact in sample order (sample, what)."""
    d = np.array(
        [
            [
                _exact(first[i], second[j], frames[k, first[i].frame], frames[k, second[j].frame])
                for i, j in pairs
            ]
            for k in range(frames.shape[0])
        ]
    )
    hits = np.argwhere(d <= 0.0)
    if hits.shape[0] == 0:
        return d, None
    k, p = (int(x) for x in hits[0])  # row-major: the first sample, then the first pair
    return d, (k, f"{first[pairs[p][0]].label} vs {second[pairs[p][1]].label}")


def test_the_branch_and_bound_equals_evaluating_every_sample() -> None:
    """Random scenes of moving and fixed spheres, capsules and boxes: `_category`'s least clearance is the
    least over all (sample, pair) entries (to PRUNE_TOL), at an entry that has it, and its first contact
    is the first in sample order, with coal evaluating a fraction of the entries."""
    rng = np.random.default_rng(6)
    calls = entries = contacts = later = 0
    for _ in range(40):
        S = 300
        frames = _moving_frames(rng, S, 4, spread=1.2, speed=1.5)
        first = [dataclasses.replace(_random_solid(rng, f), label=f"a{k}") for k, f in enumerate((2, 3, 3))]
        second = [dataclasses.replace(_random_solid(rng, f), label=f"b{k}") for k, f in enumerate((0, 1, 0))]
        pairs = [(i, j) for i in range(3) for j in range(3)]
        counter = _Counter()
        least, contact = _category(first, second, pairs, _motions(frames), counter)
        d, expected = _brute_force(first, second, pairs, frames)
        assert least is not None
        value, k, p = least
        assert value <= d.min() + PRUNE_TOL
        assert value == pytest.approx(d[k, p], abs=1e-12)
        assert contact == expected
        contacts += contact is not None
        later += contact is not None and contact[0] > 0
        calls += counter.calls
        entries += d.size
    assert 5 < contacts < 35 and later > 3
    assert calls < 0.2 * entries


# --- planned paths --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def floating_plans() -> list[Plan]:
    loaded = load_scenario(ROOT / "scenarios" / "xie2020_free_floating.yaml")
    return [run_plan(loaded, planner_options(loaded.scenario), seed) for seed in (1, 2, 3)]


def test_planned_free_floating_paths_pass_the_oracle(floating_plans: list[Plan]) -> None:
    """The paper's Case 2 on a free-floating base, seeds 1-3: no contact along the densely sampled motion,
    the stored base poses equal the oracle's integration, and the path.json's certified lower bound on the
    clearance lies below the oracle's least (by no more than its 1 % slack, 1e-4 m and the sampling)."""
    for run in floating_plans:
        assert run.success
        doc = json.loads(json.dumps(run.document))  # as written
        report = check_plan_document(doc, run.problem)
        assert not report.collides and report.first_contact is None
        assert report.base_pose_error < 1e-7
        assert report.max_sample_motion <= MAX_MOTION
        stats = doc["stats"]
        reported = stats["min_clearance_m"]
        assert report.links_obstacles.clearance >= reported - 1e-6
        assert report.min_clearance >= reported - 1e-6
        assert report.min_clearance <= reported + 0.011 * reported + 1e-4 + MAX_MOTION
        assert report.link_pairs.clearance >= stats["min_self_clearance_m"] - 1e-6
        assert np.degrees(report.max_attitude_change_rad) >= stats["base"]["attitude_change_deg"] - 1e-6
        direct = check_floating_path(run.problem, run.path.q, run.path.base)
        assert direct.min_clearance == pytest.approx(report.min_clearance, abs=1e-9)


def test_a_fixed_base_plan_passes_the_oracle() -> None:
    """The paper's Case 2 on a fixed base (no mass, no poses): no contact, and the reported certified lower
    bound below the oracle's least clearance, close to it."""
    loaded = load_scenario(ROOT / "scenarios" / "xie2020_case2.yaml")
    run = run_plan(loaded, planner_options(loaded.scenario), 1)
    assert run.success and run.problem.mass is None
    report = check_plan_document(run.document, run.problem)
    reported = run.document["stats"]["min_clearance_m"]
    assert not report.collides and report.max_attitude_change_rad == 0.0
    assert reported - 1e-6 <= report.min_clearance <= reported + 0.011 * reported + 1e-4 + MAX_MOTION


# --- a hand-made collision --------------------------------------------------------------------------

SPHERE = np.array([[0.28, 0.0, 0.0, 0.05]])  # 3 cm off the body box's +x face at the start
BODY_BOX = box_row([0.0, 0.0, 0.0], [0.4, 0.4, 0.4])
SWING = np.array([[0.0, 0.0, 0.0], [0.8, -1.0, 1.2], [1.6, -1.6, 2.0]])  # [rad]


def _swinging_arm(base_mass: float) -> Problem:
    """A planar 3-joint arm (0.5 m links, 10 kg each) on a 0.4 m cube spacecraft of `base_mass` [kg] with
    a sphere 3 cm from the cube."""
    dh = np.array([[0.0, 0.0, 0.3, 0.0], [0.5, 0.0, 0.0, 0.0], [0.5, 0.0, 0.0, 0.0]])
    chain = Chain.from_dh(
        dh, np.array([0.5, 0.0, 0.0, 0.0]), np.full(3, 0.02), np.tile([-np.pi, np.pi], (3, 1))
    )
    mass = slender_link_mass_properties(
        np.array(chain.segments),
        base_mass=base_mass,
        base_com=np.zeros(3),
        base_inertia=base_mass * 2.0 * 0.4**2 / 12.0 * np.eye(3),
    )
    body = Shapes(boxes=BODY_BOX[None])
    return Problem(chain, SWING[0], np.zeros(3), 0.01, Shapes(spheres=SPHERE), mass=mass, body=body)


def test_a_light_spacecraft_sweeps_its_body_into_an_obstacle() -> None:
    """The arm's swing turns a 5 kg spacecraft by ~56 deg, so its box sweeps through the sphere (nothing
    else comes near it); on a 10⁶ kg spacecraft the same path keeps the 3 cm. The least clearance found
    equals the sphere-box distance at that sample with the base from the verifier's RK4."""
    light = _swinging_arm(5.0)
    report = check_floating_path(light, SWING, integrate_path(light, SWING))
    assert report.base_pose_error < 1e-10
    assert report.collides and report.first_contact is not None
    edge, s_first, what = report.first_contact
    assert what == "body box 1 vs obstacle sphere 1"
    assert report.body_obstacles.pair == (0, 0) and report.body_obstacles.clearance < -0.03
    assert min(c.clearance for c in (report.links_obstacles, report.links_body, report.link_pairs)) > 0.1
    assert np.degrees(report.max_attitude_change_rad) > 45.0
    closest = report.body_obstacles
    assert closest.edge is not None and closest.s is not None
    assert (closest.edge, closest.s) > (edge, s_first)
    # The base at the deepest sample, by the verifier's integrator, and the closed-form clearance there.
    assert light.mass is not None
    quat, r = IDENTITY, np.zeros(3)
    for k in range(closest.edge + 1):
        q0, q1 = (
            SWING[k],
            SWING[k + 1] if k < closest.edge else SWING[k] + closest.s * (SWING[k + 1] - SWING[k]),
        )
        quats, pos, _ = integrate_edge_np(light.chain, light.mass, q0, q1, quat, r, 2048, frames_np)
        quat, r = quats[-1], pos[-1]
    centre = quat_to_matrix(quat).T @ (SPHERE[0, :3] - r)  # in the base frame, where the box is axis-aligned
    outside = np.linalg.norm(np.maximum(np.abs(centre) - 0.2, 0.0))
    depth = float(np.min(0.2 - np.abs(centre)))  # > 0: the centre is inside, as deep as this
    expected = (outside if depth <= 0.0 else -depth) - SPHERE[0, 3]  # the signed distance, minus r
    assert closest.clearance == pytest.approx(expected, abs=1e-9)

    heavy = _swinging_arm(1e6)
    report = check_floating_path(heavy, SWING, integrate_path(heavy, SWING))
    assert not report.collides
    assert report.body_obstacles.clearance == pytest.approx(0.03, abs=1e-4)
