"""Independent reference implementations (plain numpy, written from the paper's equations) and
hypothesis strategies for random arms and scenes. Tests compare the compiled kernels against these."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from spacearm_cli.core.types import Chain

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


def ref_transform(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """``^{i-1}T_i`` of the paper's Eq. 2, entry by entry."""
    ct, st_, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st_, 0, a],
            [st_ * ca, ct * ca, -sa, -d * sa],
            [st_ * sa, ct * sa, ca, d * ca],
            [0, 0, 0, 1],
        ]
    )


def ref_frames(dh: np.ndarray, ee: np.ndarray, q: np.ndarray) -> np.ndarray:
    """``^0T_i`` for i = 1..N and ``^0T_E`` by chained matrix products (Eq. 3)."""
    T = np.eye(4)
    out = []
    for i in range(dh.shape[0]):
        T = T @ ref_transform(dh[i, 0], dh[i, 1], dh[i, 2], dh[i, 3] + q[i])
        out.append(T)
    out.append(T @ ref_transform(*ee))
    return np.array(out)


def ref_points(dh: np.ndarray, ee: np.ndarray, q: np.ndarray) -> np.ndarray:
    return ref_frames(dh, ee, q)[:, :3, 3]


def ref_segment_distance(c: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from points c (..., 3) to segments a-b (..., 3), vectorised, via Eq. 10 and Eq. 11."""
    ab = b - a
    ac = c - a
    ab2 = np.sum(ab * ab, axis=-1)
    t = np.where(ab2 > 0, np.sum(ac * ab, axis=-1) / np.where(ab2 > 0, ab2, 1.0), 0.0)
    line = np.linalg.norm(np.cross(ac, ab), axis=-1) / np.sqrt(np.where(ab2 > 0, ab2, 1.0))  # Eq. 10
    ends = np.minimum(np.linalg.norm(c - a, axis=-1), np.linalg.norm(c - b, axis=-1))  # Eq. 11
    inside = (t >= 0) & (t <= 1) & (ab2 > 0)
    return np.where(inside, line, ends)


def ref_clearance(points: np.ndarray, radii: np.ndarray, obstacles: np.ndarray) -> float:
    """Minimum over links and obstacles of distance − r_L − r_o."""
    a = points[:-1, None, :]
    b = points[1:, None, :]
    c = obstacles[None, :, :3]
    d = ref_segment_distance(c, a, b) - radii[:, None] - obstacles[None, :, 3]
    return float(d.min())


def ref_points_many(dh: np.ndarray, ee: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """`ref_points` for K configurations at once, (K, N+1, 3), by batched Eq. 2 matrix products."""
    k = Q.shape[0]

    def transforms(a, alpha, d, theta):  # (K,) -> (K, 4, 4), Eq. 2 entry by entry
        theta = np.broadcast_to(theta, (k,))
        ct, st_, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
        T = np.zeros((k, 4, 4))
        T[:, 0, 0], T[:, 0, 1], T[:, 0, 3] = ct, -st_, a
        T[:, 1, 0], T[:, 1, 1], T[:, 1, 2], T[:, 1, 3] = st_ * ca, ct * ca, -sa, -d * sa
        T[:, 2, 0], T[:, 2, 1], T[:, 2, 2], T[:, 2, 3] = st_ * sa, ct * sa, ca, d * ca
        T[:, 3, 3] = 1.0
        return T

    T = np.broadcast_to(np.eye(4), (k, 4, 4))
    out = []
    for i in range(dh.shape[0]):
        T = T @ transforms(dh[i, 0], dh[i, 1], dh[i, 2], dh[i, 3] + Q[:, i])
        out.append(T[:, :3, 3])
    out.append((T @ transforms(*ee))[:, :3, 3])
    return np.stack(out, axis=1)


def ref_dense_edge_clearance(chain: Chain, obstacles: np.ndarray, q0, q1, samples: int = 2001) -> np.ndarray:
    """Clearance at `samples` evenly spaced configurations of the straight joint-space edge."""
    s = np.linspace(0.0, 1.0, samples)[:, None]
    P = ref_points_many(chain.dh, chain.ee, q0 + s * (q1 - q0))  # (K, N+1, 3)
    a = P[:, :-1, None, :]
    b = P[:, 1:, None, :]
    c = obstacles[None, None, :, :3]
    d = ref_segment_distance(c, a, b) - chain.link_radii[None, :, None] - obstacles[None, None, :, 3]
    return d.min(axis=(1, 2))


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
    return Chain(np.array(rows[:n]), np.array(rows[n]), radii, np.tile([-np.inf, np.inf], (n, 1)))


def configurations(n: int) -> st.SearchStrategy[np.ndarray]:
    return hnp.arrays(np.float64, n, elements=angles)
