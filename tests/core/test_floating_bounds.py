"""The planner's proven bounds on a free-floating base's motion (`floating.bounds`), against finite
differences of the independent (verifier's) momentum model and dense integrations; and the checks that
use them (the obstacles' drift seen from the base, the attitude between RK4 nodes). Each check is also
run on a deliberately wrong bound, which it must catch: a check that cannot fail proves nothing."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from spacearm_cli.core.floating.base_motion import integrate_edge
from spacearm_cli.core.floating.bounds import EdgeRates, base_arrays, edge_bounds, interval_speeds_into
from spacearm_cli.core.floating.mass import MassProperties
from spacearm_cli.core.floating.momentum import base_edge_into, edge_motion, integrate_edge_nb
from spacearm_cli.core.floating.pose import IDENTITY_POSE, edge_scene_of, scene_in_base_into
from spacearm_cli.core.floating.spacecraft import attitude_within
from spacearm_cli.core.records import EdgeMotion
from spacearm_cli.core.types import Chain
from spacearm_cli.core.verify.geometry import frames_np
from spacearm_cli.core.verify.momentum import base_twists_np, momentum_base_axes_np, quat_to_matrix
from tests.core.test_floating_base import heavier, mass_properties
from tests.reference import PAPER_MASS, PAPER_Q_START, chains, configurations, paper_chain, problem_of

S = np.linspace(0.0, 1.0, 801)  # dense parameters of an edge


def dense_motion(chain: Chain, mass: MassProperties, q0: np.ndarray, dq: np.ndarray, s: np.ndarray):
    """At parameters s (K,), from the verifier's momentum model (independent of the planner's): the base's
    turning rate ω (K, 3) [rad], the system's inertia about its centre of mass I_G (K, 3, 3) [kg m²], its
    angular momentum relative to the base h = −I_G ω (K, 3), and the centre of mass ρ (K, 3) [m] in the base
    frame, all per unit s, base axes."""
    F = frames_np(chain, q0 + s[:, None] * dq)
    H_b, _, _ = momentum_base_axes_np(mass, F)
    twist = base_twists_np(mass, F, dq)
    M = H_b[:, 0, 0]
    rho = np.stack([H_b[:, 5, 1], H_b[:, 3, 2], H_b[:, 4, 0]], axis=1) / M[:, None]
    parallel = np.einsum("k,kab->kab", M, np.einsum("ka,ka->k", rho, rho)[:, None, None] * np.eye(3))
    I_G = H_b[:, 3:, 3:] - parallel + M[:, None, None] * np.einsum("ka,kb->kab", rho, rho)
    omega = twist[:, 3:]
    return omega, I_G, -np.einsum("kab,kb->ka", I_G, omega), rho


def bound_ratios(chain: Chain, mass: MassProperties, q0: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """Largest dense value / its bound (`edge_bounds`) for |ω|, |ρ̇|, ‖İ_G‖, |ḣ| and |ρ̈| along the edge,
    the derivatives by central differences."""
    base = base_arrays(mass, chain.arrays, q0, 8)
    r = edge_bounds(base.bound, base.link_mass, base.base_mass, dq)
    omega, I_G, h, rho = dense_motion(chain, mass, q0, dq, S)
    step = S[1] - S[0]

    def rate(x: np.ndarray) -> np.ndarray:
        return (x[2:] - x[:-2]) / (2 * step)

    seen = np.array(
        [
            np.linalg.norm(omega, axis=1).max(),
            np.linalg.norm(rate(rho), axis=1).max(),
            np.linalg.norm(rate(I_G), ord=2, axis=(1, 2)).max(),
            np.linalg.norm(rate(h), axis=1).max(),
            np.linalg.norm((rho[2:] - 2 * rho[1:-1] + rho[:-2]) / step**2, axis=1).max(),
        ]
    )
    # The differences' rounding (~4e-16 of the values, over the step, and for the second difference, whose
    # weights 1, -2, 1 sum to 4 in magnitude against the first's 1/2 + 1/2, four times that over the step's
    # square), which an edge of nearly no motion would blow up against bounds that tend to zero with it: a
    # 1-joint arm whose link's centre of mass is 1e-9 m from its axis while the system's is 0.17 m from the
    # base's origin moves ρ by ~1e-10 m, below the rounding of ρ itself.
    ulp = 4e-16
    scale = [
        np.abs(rho).max() / step,
        np.abs(I_G).max() / step,
        np.abs(h).max() / step,
        4.0 * np.abs(rho).max() / step**2,
    ]
    seen[1:] = np.maximum(seen[1:] - ulp * np.array(scale), 0.0)
    bounds = np.array([r.spin, r.com_speed, r.inertia_rate, r.momentum_rate, r.com_accel])
    return seen / np.maximum(bounds, 1e-300)


@st.composite
def floating_edges(draw: st.DrawFn) -> tuple[Chain, MassProperties, np.ndarray, np.ndarray]:
    chain = draw(chains(1, 7))
    n = chain.n_joints
    q0 = draw(configurations(n))
    dq = (q0 + draw(configurations(n)) * draw(st.floats(0.01, 0.3))) - q0  # the step the planner sees
    return chain, draw(mass_properties(n)), q0, dq


@settings(max_examples=30, deadline=None)
@given(floating_edges())
def test_edge_bounds_hold_on_random_arms(edge) -> None:
    chain, mass, q0, dq = edge
    ratios = bound_ratios(chain, mass, q0, dq)
    assert ratios[0] <= 1.0 + 1e-9
    # differences: ~1e-5 relative for the first, ~1e-4 for ρ̈'s second (a one-link arm meets |ρ̇| and |ρ̈|)
    assert np.all(ratios[1:] <= [1.0 + 1e-4, 1.0 + 1e-4, 1.0 + 1e-4, 1.0 + 1e-3])


def test_edge_bounds_on_the_paper_arm() -> None:
    """The paper arm under a 1000 kg and a 20 kg spacecraft, random edges: every bound holds."""
    rng = np.random.default_rng(5)
    chain = paper_chain()
    for mass in (PAPER_MASS, heavier(PAPER_MASS, 0.02)):
        for _ in range(10):
            q0, dq = rng.uniform(-np.pi, np.pi, 7), rng.uniform(-0.4, 0.4, 7)
            assert np.all(bound_ratios(chain, mass, q0, dq) <= 1.0 + 1e-3)


def planned_motion(chain: Chain, mass: MassProperties, q0: np.ndarray, dq: np.ndarray) -> EdgeMotion:
    """The planner's integration of the edge q0 -> q0 + dq from the identity pose (8 RK4 steps)."""
    base = base_arrays(mass, chain.arrays, q0, 8)
    motion = edge_motion(8)
    base_edge_into(chain.arrays, base, q0, q0 + dq, IDENTITY_POSE.copy(), motion)
    return motion


def dense_speeds(chain: Chain, mass: MassProperties, q0: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """|ω| and |ρ̇| (K, 2) per unit s at the dense parameters `S` (the verifier's model, differences)."""
    omega, _, _, _ = dense_motion(chain, mass, q0, dq, S)
    eps = 1e-5
    _, _, _, ahead = dense_motion(chain, mass, q0, dq, S + eps)
    _, _, _, behind = dense_motion(chain, mass, q0, dq, S - eps)
    return np.column_stack(
        [np.linalg.norm(omega, axis=1), np.linalg.norm(ahead - behind, axis=1) / (2 * eps)]
    )


def interval_excess(
    chain: Chain, mass: MassProperties, q0: np.ndarray, dq: np.ndarray, rates: bool
) -> np.ndarray:
    """The largest dense |ω| and |ρ̇| over each RK4 interval relative to the planner's bound for it (2,);
    with `rates` false the bounds are taken from the half-nodes alone (their rates of change zeroed: a
    deliberately wrong bound)."""
    base = base_arrays(mass, chain.arrays, q0, 8)
    motion = planned_motion(chain, mass, q0, dq)
    if not rates:
        nodes = np.empty((17, 3))
        integrate_edge_nb(
            chain.arrays, base, q0, dq, IDENTITY_POSE[:4], np.zeros(3), 8, motion.quats, motion.pos, nodes
        )
        r = edge_bounds(base.bound, base.link_mass, base.base_mass, dq)
        interval_speeds_into(nodes, EdgeRates(r.spin, r.com_speed, 0.0, 0.0, 0.0), motion.speeds)
    speeds = dense_speeds(chain, mass, q0, dq)
    interval = np.minimum((S * 8).astype(int), 7)
    # (|ρ̇| by differences: ~1e-12 m of noise, which an edge of nearly no motion would blow up)
    return ((speeds - [0.0, 1e-9]) / np.maximum(motion.speeds[interval], 1e-300)).max(axis=0)


@settings(max_examples=25, deadline=None)
@given(floating_edges())
def test_interval_speeds_hold_between_the_nodes(edge) -> None:
    chain, mass, q0, dq = edge
    assert np.all(interval_excess(chain, mass, q0, dq, rates=True) <= [1.0 + 1e-9, 1.0 + 1e-4])


def test_interval_speeds_from_the_nodes_alone_are_caught() -> None:
    """The speeds at the half-nodes do not bound those between them: without the rates of change the
    bound is exceeded on some random edges of the paper arm; with them it holds on all, and it stays
    within a small factor of the real largest speeds (printed)."""
    rng = np.random.default_rng(7)
    chain = paper_chain()
    right, wrong = [], []
    for _ in range(12):
        q0, dq = rng.uniform(-np.pi, np.pi, 7), rng.uniform(-0.5, 0.5, 7)
        right.append(interval_excess(chain, PAPER_MASS, q0, dq, rates=True))
        wrong.append(interval_excess(chain, PAPER_MASS, q0, dq, rates=False))
    assert np.max(right, axis=0)[0] <= 1.0 + 1e-9 and np.max(right, axis=0)[1] <= 1.0 + 1e-4
    assert np.max(wrong) > 1.0
    print(f"real / bounded largest |ω| and |ρ̇| per interval, median: {np.median(right, axis=0).round(3)}")


def drift(
    chain: Chain, mass: MassProperties, q0: np.ndarray, dq: np.ndarray, points: np.ndarray, speeds: bool
):
    """Points (M, 3) in Σ_I as the planner places and grows them along the edge (its speed bounds zeroed
    when `speeds` is false: the drift at the RK4 nodes alone, a wrong bound), and their largest real
    displacement from there in the base frame (a 512-step integration): (growth, displacement) (M,) [m]."""
    motion = planned_motion(chain, mass, q0, dq)
    if not speeds:
        motion.speeds[:] = 0.0
    scene = problem_of(chain, np.column_stack([points, np.zeros(points.shape[0])])).scene_arrays(1e-4, 1)
    grown = edge_scene_of(scene)
    com = base_arrays(mass, chain.arrays, q0, 8).com
    scene_in_base_into(scene, motion, com, grown)
    fine_q, fine_r = integrate_edge(chain, mass, q0, q0 + dq, IDENTITY_POSE[:4], np.zeros(3), 512)
    R = np.array([quat_to_matrix(q) for q in fine_q])
    seen = np.einsum("kba,kmb->kma", R, points[None] - fine_r[:, None])
    moved = np.linalg.norm(seen - grown.obstacles.spheres[None, :, :3], axis=2).max(axis=0)
    return grown.obstacles.spheres[:, 3], moved


@settings(max_examples=25, deadline=None)
@given(floating_edges(), st.integers(0, 2**31))
def test_grown_obstacles_hold_the_real_ones_between_the_nodes(edge, seed: int) -> None:
    chain, mass, q0, dq = edge
    points = np.random.default_rng(seed).uniform(-3.0, 3.0, (4, 3))
    growth, moved = drift(chain, mass, q0, dq, points, speeds=True)
    assert np.all(moved <= growth + 1e-12)


def test_a_drift_bound_without_the_interval_term_is_caught() -> None:
    """Growing by the drift at the RK4 nodes alone (the floor included) misses the drift between them on
    long edges; the proven bound holds there, and stays close to the real drift for the paper's 1000 kg
    spacecraft (printed; looser for a light one, whose speed bounds fall back to first order)."""
    rng = np.random.default_rng(2)
    chain = paper_chain()
    for mass in (PAPER_MASS, heavier(PAPER_MASS, 0.02)):
        missed, slack = 0, []
        for _ in range(10):
            q0, dq = rng.uniform(-np.pi, np.pi, 7), rng.uniform(-0.5, 0.5, 7)
            points = rng.uniform(-3.0, 3.0, (6, 3))
            growth, moved = drift(chain, mass, q0, dq, points, speeds=True)
            assert np.all(moved <= growth + 1e-12)
            slack.extend(growth / moved)
            growth, moved = drift(chain, mass, q0, dq, points, speeds=False)
            missed += int(np.sum(moved > growth))
        assert missed > 0
        print(
            f"{mass.base_mass:g} kg: proven growth / real drift, median {np.median(slack):.3f}, "
            f"largest {np.max(slack):.3f}"
        )


def test_attitude_between_nodes() -> None:
    """`attitude_within` rejects an edge whose densely integrated attitude goes beyond the limit, and
    accepts it under a limit above its largest angle by the bound's slack (1.12x here)."""
    chain = paper_chain()
    q0 = np.array(PAPER_Q_START)
    dq = np.array([0.6, -0.3, 0.4, 0.2, -0.5, 0.3, 0.2])
    fine_q, _ = integrate_edge(chain, PAPER_MASS, q0, q0 + dq, IDENTITY_POSE[:4], np.zeros(3), 512)
    top = float(np.max(2 * np.arctan2(np.linalg.norm(fine_q[:, 1:], axis=1), np.abs(fine_q[:, 0]))))
    assert top > np.radians(1.5)
    motion = planned_motion(chain, PAPER_MASS, q0, dq)
    for limit, expected in ((0.999 * top, False), (1.2 * top, True)):
        base = base_arrays(PAPER_MASS, chain.arrays, q0, 8, limit)
        assert attitude_within(base, motion) is expected
