"""Reference implementations (plain numpy) and hypothesis strategies for random arms and scenes."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from spacearm_cli.core.floating.mass import MassProperties, plausible_paper_mass_properties
from spacearm_cli.core.kinematics import joint_positions_batch
from spacearm_cli.core.records import ArmArrays
from spacearm_cli.core.types import Chain, Problem
from spacearm_cli.core.verify.distances import point_segment_distance_np as segment_distance_np
from spacearm_cli.core.verify.geometry import clearance_np, segments_np

DEG = np.pi / 180

PAPER_DH = np.array(
    [
        [0.0, -90 * DEG, 0.70, 0.0],
        [0.0, 90 * DEG, 0.43, 0.0],
        [0.0, 90 * DEG, 0.43, 0.0],
        [0.38, 0.0, 0.0, 0.0],
        [0.0, -90 * DEG, 0.43, 0.0],
        [0.0, 90 * DEG, 0.43, 0.0],
        [0.0, 90 * DEG, 0.40, 0.0],
    ]
)
PAPER_EE = np.array([0.0, 90 * DEG, 0.30, 0.0])
PAPER_Q_START = np.array([0, -90, 180, -90, 0, 90, 90]) * DEG
PAPER_TARGET = np.array([-0.26, 0.28, 0.72])
PAPER_OBSTACLES = np.array([[-0.2, 0.6, 0.0, 0.1], [0.4, 1.0, -0.4, 0.1], [-0.5, 1.5, 0.3, 0.1]])


def paper_chain() -> Chain:
    return Chain.unlimited(PAPER_DH, PAPER_EE, link_radius=0.01)


def arm_of(
    dh: np.ndarray, ee: np.ndarray, radius: float = 0.01, limits: np.ndarray | None = None
) -> ArmArrays:
    """The kernels' arm record of a chain with the same link radius [m] on every link, and joint limits
    (N, 2) [rad] (None: unlimited)."""
    n = np.asarray(dh).shape[0]
    if limits is None:
        limits = np.tile([-np.inf, np.inf], (n, 1))
    return Chain.from_dh(dh, ee, np.full(n, radius), limits).arrays


def limited_arm(dh: np.ndarray, ee: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> ArmArrays:
    """`arm_of` with joint limits given as lower and upper bounds (N,) [rad], as the IK tests draw them."""
    return arm_of(dh, ee, limits=np.column_stack([lo, hi]))


PAPER_ARM = arm_of(PAPER_DH, PAPER_EE)
# The IK benchmark's paper arm: joint 7 within [-pi, pi], the others free (as in the scenario files).
BENCH_LIMITS = np.array([[-np.inf, np.inf]] * 6 + [[-np.pi, np.pi]])
BENCH_ARM = arm_of(PAPER_DH, PAPER_EE, limits=BENCH_LIMITS)


def random_reachable_targets(m: int, seed: int) -> np.ndarray:
    """(m, 3) end-effectors of seeded uniform random configurations in [-pi, pi]^7 of the paper arm,
    so every one is reachable."""
    qs = np.random.default_rng(seed).uniform(-np.pi, np.pi, (m, 7))
    return np.ascontiguousarray(joint_positions_batch(PAPER_ARM, qs)[:, -1])


def paper_problem(tolerance: float = 0.02) -> Problem:
    """The paper's Section IV.A problem with a fixed base (tolerance [m] ours)."""
    return Problem(paper_chain(), PAPER_Q_START, PAPER_TARGET, tolerance, PAPER_OBSTACLES, "paper")


# The paper's arm with plausible link masses on a 1000 kg spacecraft (the free-floating tests' default).
PAPER_MASS = plausible_paper_mass_properties(PAPER_DH, PAPER_EE)


def paper_floating_problem(mass: MassProperties = PAPER_MASS, chain: Chain | None = None) -> Problem:
    """The paper's problem (0.02 m tolerance) with a free-floating base of `mass`, for `chain` (default
    the paper's): what the free-floating planner and verifier tests plan and check."""
    return Problem(chain or paper_chain(), PAPER_Q_START, PAPER_TARGET, 0.02, PAPER_OBSTACLES, "ff", mass)


# The product's own numpy implementation (spacearm_cli.core.verify: Eq. 2-3 as matrix products, Eq. 10-11
# as written) shares no code with the compiled kernels, so the kernels are tested against it; it is
# itself pinned by the paper's fixed points (p_Es, link lengths, the hand-computed start clearance).


def problem_of(chain: Chain, obstacles: np.ndarray) -> Problem:
    """The paper's model of `chain` among sphere obstacles (M, 4) alone: no self-collision, no body (for
    the checks that compare with the sphere references here)."""
    n = chain.n_joints
    return Problem(chain, np.zeros(n), np.zeros(3), 0.0, obstacles, self_collision=False)


def dh_transforms(a: float, alpha: float, d: float, theta: np.ndarray) -> np.ndarray:
    """``^{i-1}T_i`` of Eq. 2 as the paper writes it, for each angle in `theta` (K,) [rad]: (K, 4, 4)."""
    theta = np.atleast_1d(np.asarray(theta, dtype=np.float64))
    ct, st_ = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    T = np.zeros((theta.shape[0], 4, 4))
    T[:, 0, 0], T[:, 0, 1], T[:, 0, 3] = ct, -st_, a
    T[:, 1, 0], T[:, 1, 1], T[:, 1, 2], T[:, 1, 3] = st_ * ca, ct * ca, -sa, -d * sa
    T[:, 2, 0], T[:, 2, 1], T[:, 2, 2], T[:, 2, 3] = st_ * sa, ct * sa, ca, d * ca
    T[:, 3, 3] = 1.0
    return T


def ref_frames_many(dh: np.ndarray, ee: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """``^0T_i`` (i = 1..N) and ``^0T_E`` of K configurations Q (K, N) straight from the DH rows (Eq. 2-3,
    not the general joint model): (K, N+1, 4, 4)."""
    Q = np.atleast_2d(Q)
    k = Q.shape[0]
    T = np.broadcast_to(np.eye(4), (k, 4, 4))
    out = []
    for i in range(dh.shape[0]):
        T = T @ dh_transforms(dh[i, 0], dh[i, 1], dh[i, 2], dh[i, 3] + Q[:, i])
        out.append(T)
    out.append(T @ dh_transforms(ee[0], ee[1], ee[2], np.full(k, ee[3])))
    return np.stack(out, axis=1)


def ref_frames(dh: np.ndarray, ee: np.ndarray, q: np.ndarray) -> np.ndarray:
    """``^0T_i`` for i = 1..N and ``^0T_E`` of one configuration (Eq. 3): (N+1, 4, 4)."""
    return ref_frames_many(dh, ee, q[None, :])[0]


def ref_points(dh: np.ndarray, ee: np.ndarray, q: np.ndarray) -> np.ndarray:
    return ref_frames(dh, ee, q)[:, :3, 3]


def ref_points_many(dh: np.ndarray, ee: np.ndarray, Q: np.ndarray) -> np.ndarray:
    return ref_frames_many(dh, ee, Q)[:, :, :3, 3]


ref_segment_distance = segment_distance_np


def links_of(points: np.ndarray) -> np.ndarray:
    """A DH arm's link segments (..., N, 2, 3) from its joint positions (..., N+1, 3)."""
    return np.stack([points[..., :-1, :], points[..., 1:, :]], axis=-2)


def ref_clearance(points: np.ndarray, radii: np.ndarray, obstacles: np.ndarray) -> float:
    """Minimum over links (a DH arm's, between its joint positions) and obstacles of distance − r_L − r_o."""
    return float(clearance_np(links_of(points)[None], radii, obstacles)[0])


def ref_dense_edge_clearance(chain: Chain, obstacles: np.ndarray, q0, q1, samples: int = 2001) -> np.ndarray:
    """Clearance at `samples` evenly spaced configurations of the straight joint-space edge."""
    s = np.linspace(0.0, 1.0, samples)[:, None]
    return clearance_np(segments_np(chain, q0 + s * (q1 - q0)), chain.link_radii, obstacles)


# --- hypothesis strategies ----------------------------------------------------------------------

finite = {"allow_nan": False, "allow_infinity": False}
angles = st.floats(-np.pi, np.pi, **finite)
alphas = st.one_of(st.sampled_from([0.0, np.pi / 2, -np.pi / 2, np.pi]), angles)


@st.composite
def chains(draw: st.DrawFn, min_joints: int = 1, max_joints: int = 8) -> Chain:
    """Random modified-DH revolute chains, including zero-length rows and on-axis offsets."""
    n = draw(st.integers(min_joints, max_joints))
    rows = []
    for _ in range(n + 1):
        a = draw(st.one_of(st.just(0.0), st.floats(0.0, 0.5, **finite)))
        d = draw(st.one_of(st.just(0.0), st.floats(0.0, 0.5, **finite)))
        rows.append([a, draw(alphas), d, draw(angles)])
    radii = draw(hnp.arrays(np.float64, n, elements=st.floats(0.005, 0.05, **finite)))
    return Chain.from_dh(np.array(rows[:n]), np.array(rows[n]), radii, np.tile([-np.inf, np.inf], (n, 1)))


def configurations(n: int) -> st.SearchStrategy[np.ndarray]:
    return hnp.arrays(np.float64, n, elements=angles)


# How far a random joint limit lies from a configuration, each way: none (unlimited), or 1 mrad to pi.
limit_widths = st.one_of(st.just(np.inf), st.floats(1e-3, np.pi))


@st.composite
def limits_around(draw: st.DrawFn, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Random joint limits (lo, hi) [rad] that hold the configuration `q`."""
    n = q.shape[0]
    lo = q - np.array([draw(limit_widths) for _ in range(n)])
    hi = q + np.array([draw(limit_widths) for _ in range(n)])
    return lo, hi


@st.composite
def limited_problems(draw: st.DrawFn) -> tuple[Chain, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """IK problems (chain, q0, lo, hi, target): a random chain, a start q0 within random limits [lo, hi],
    and a target that is FK of another configuration (maybe outside the limits) or any point in
    [-3, 3]^3 [m]."""
    chain = draw(chains())
    n = chain.n_joints
    q0 = draw(configurations(n))
    lo, hi = draw(limits_around(q0))
    if draw(st.booleans()):
        target = ref_points(chain.dh, chain.ee, draw(configurations(n)))[-1]
    else:
        target = np.array([draw(st.floats(-3.0, 3.0)) for _ in range(3)])
    return chain, q0, lo, hi, target


@st.composite
def posed_chains(draw: st.DrawFn, min_joints: int = 1, max_joints: int = 8) -> tuple[Chain, np.ndarray]:
    """A random chain (`chains`) and a configuration of it."""
    chain = draw(chains(min_joints, max_joints))
    return chain, draw(configurations(chain.n_joints))


@st.composite
def edges(
    draw: st.DrawFn, min_joints: int = 1, max_joints: int = 8, step: float = 1.5
) -> tuple[Chain, np.ndarray, np.ndarray]:
    """A random chain (`chains`) and an edge (q0, q1) of it, each joint turning by up to `step` [rad]:
    the random edges the verifier's bound tests check."""
    chain = draw(chains(min_joints, max_joints))
    n = chain.n_joints
    q0 = draw(configurations(n))
    return chain, q0, q0 + draw(hnp.arrays(np.float64, n, elements=st.floats(-step, step, **finite)))
