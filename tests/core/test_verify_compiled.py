"""The verifier's compiled certificates (`core.verify.compiled`) against their numpy references, on random
arms, worlds and edges: the fixed base bit for bit, the free-floating base (whose compiled Eq. 7 uses an
elimination of its own, not LAPACK's) to 1e-12, and the same verdicts."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from numba import njit

from spacearm_cli.core.floating.mass import MassProperties
from spacearm_cli.core.types import Problem
from spacearm_cli.core.verify import compiled as C
from spacearm_cli.core.verify import geometry as G
from spacearm_cli.core.verify.momentum import integrate_edge_np
from spacearm_cli.core.verify.path import verify_path
from spacearm_cli.core.world import Shapes, box_row
from tests.core.test_floating_base import mass_properties
from tests.reference import chains, configurations

finite = {"allow_nan": False, "allow_infinity": False}
FLOATING_TOL = 1e-12  # [m], rad: the compiled free-floating base rounds differently, no more


@njit(cache=True)
def _cos_sin(x: np.ndarray) -> np.ndarray:
    out = np.empty((2, x.shape[0]))
    for i in range(x.shape[0]):
        out[0, i], out[1, i] = np.cos(x[i]), np.sin(x[i])
    return out


def _same_libm() -> bool:
    """Whether numpy's cos and sin are the C library's that numba calls (so the FK is bit-equal): not on
    builds whose float64 cos and sin are vectorised approximations of their own."""
    x = np.random.default_rng(0).uniform(-20.0, 20.0, 100_000)
    out = _cos_sin(x)
    return bool(np.array_equal(out[0], np.cos(x)) and np.array_equal(out[1], np.sin(x)))


SAME_LIBM = _same_libm()


def assert_equal(compiled: np.ndarray, reference: np.ndarray) -> None:
    """Bit for bit where numpy's cos and sin are the C library's; else to 1e-12 m (stated)."""
    if SAME_LIBM:
        np.testing.assert_array_equal(compiled, reference)
    else:
        np.testing.assert_allclose(compiled, reference, rtol=0.0, atol=1e-12)


@st.composite
def worlds(draw: st.DrawFn, n: int) -> tuple[Shapes, Shapes]:
    """Obstacles (spheres, capsules and turned boxes, each kind possibly absent) and a body (a box, and
    possibly a sphere, a capsule and a turned box more)."""
    box = st.floats(-1.5, 1.5, **finite)
    spheres = draw(
        hnp.arrays(np.float64, (draw(st.integers(0, 4)), 4), elements=st.floats(0.01, 1.0, **finite))
    )
    spheres[:, :3] = spheres[:, :3] * 3.0 - 1.5
    capsules = draw(hnp.arrays(np.float64, (draw(st.integers(0, 3)), 7), elements=box))
    capsules[:, 6] = np.abs(capsules[:, 6]) * 0.05 + 0.01
    rows = [
        box_row(
            draw(hnp.arrays(np.float64, 3, elements=box)),
            draw(hnp.arrays(np.float64, 3, elements=st.floats(0.05, 0.8, **finite))),
            draw(hnp.arrays(np.float64, 3, elements=st.floats(-3.0, 3.0, **finite))),
        )
        for _ in range(draw(st.integers(0, 3)))
    ]
    boxes = np.array(rows).reshape(-1, 16)
    body_boxes = [box_row([0.0, 0.0, -0.3], [0.4, 0.4, 0.4])]
    body_spheres, body_capsules = np.empty((0, 4)), np.empty((0, 7))
    if draw(st.booleans()):
        body_spheres = np.array([[0.5, 0.0, -0.4, 0.15]])
        body_capsules = np.array([[-0.6, 0.2, -0.2, -0.6, 0.2, 0.6, 0.05]])
        body_boxes.append(box_row([0.3, 0.6, -0.2], [0.8, 0.05, 0.3], [0.3, 0.0, 0.2]))
    body = Shapes(spheres=body_spheres, capsules=body_capsules, boxes=np.array(body_boxes))
    return Shapes(spheres=spheres, capsules=capsules, boxes=boxes), body


@st.composite
def scenes(draw: st.DrawFn, floating: bool = False) -> tuple[Problem, np.ndarray, np.ndarray]:
    """A random arm (2 to 7 joints) in a random world, with a body, and an edge of it (up to 0.8 rad)."""
    chain = draw(chains(2, 7))
    n = chain.n_joints
    obstacles, body = draw(worlds(n))
    q0 = draw(configurations(n))
    q1 = q0 + draw(hnp.arrays(np.float64, n, elements=st.floats(-0.8, 0.8, **finite)))
    mass: MassProperties | None = draw(mass_properties(n)) if floating else None
    limit = draw(st.sampled_from([None, 0.05, 1.0])) if floating else None
    problem = Problem(
        chain, q0, np.zeros(3), 0.01, obstacles, "random", mass, body=body, max_attitude_change=limit
    )
    return problem, q0, q1


@settings(max_examples=60, deadline=None)
@given(scenes(), hnp.arrays(np.float64, 17, elements=st.floats(0.0, 1.0, **finite)))
def test_fixed_base_evaluations_equal_the_numpy_reference(
    scene: tuple[Problem, np.ndarray, np.ndarray], s: np.ndarray
) -> None:
    """FK, capsule axes and every clearance column (links to the world, pairs) at random parameters."""
    problem, q0, q1 = scene
    assert_equal(C.edge_clearances(problem, q0, q1, s), G.edge_clearances_np(problem, q0, q1, s))
    assert_equal(C.edge_pair_clearances(problem, q0, q1, s), G.edge_pair_clearances_np(problem, q0, q1, s))


@settings(max_examples=60, deadline=None)
@given(scenes())
def test_fixed_base_certificates_equal_the_numpy_reference(
    scene: tuple[Problem, np.ndarray, np.ndarray],
) -> None:
    """The whole bisection, not tightened and tightened, and the pairs' certificate: same verdict, same
    bounds, same closest pair."""
    problem, q0, q1 = scene
    for gap in (np.inf, np.array([G.BOUND_GAP, np.inf]), G.BOUND_GAP):
        free, bounds = C.certify_edge_parts(problem, q0, q1, gap)
        free_np, bounds_np = G.certify_edge_parts_np(problem, q0, q1, gap)
        assert free == free_np
        assert_equal(bounds, bounds_np)
    if problem.pairs.shape[0]:
        got, want = C.certify_pairs(problem, q0, q1), G.certify_pairs_np(problem, q0, q1)
        assert got[0] == want[0] and got[2] == want[2]
        assert_equal(np.array(got[1]), np.array(want[1]))


@settings(max_examples=40, deadline=None)
@given(
    scenes(floating=True),
    st.sampled_from([2, 8]),
    hnp.arrays(np.float64, 9, elements=st.floats(0.0, 1.0, **finite)),
)
def test_free_floating_momentum_and_integration_equal_the_numpy_reference(
    scene: tuple[Problem, np.ndarray, np.ndarray], steps: int, s: np.ndarray
) -> None:
    """The base twist of Eq. 7 at the RK4 nodes, the integrated poses, and the clearance columns at random
    parameters with the poses integrated to them: to 1e-12."""
    problem, q0, q1 = scene
    chain, mass = problem.chain, problem.mass
    assert mass is not None
    quat0 = np.array([0.8, 0.2, -0.4, 0.4])
    quat0 /= np.linalg.norm(quat0)
    r0 = np.array([0.1, -0.2, 0.3])
    got = C.integrate_edge(chain, mass, q0, q1, quat0, r0, steps)
    want = integrate_edge_np(chain, mass, q0, q1, quat0, r0, steps, G.frames_np)
    scale = 1.0 + np.abs(want[2]).max()  # a twist per unit s, up to a few per radian of the edge
    np.testing.assert_allclose(got[2], want[2], rtol=0.0, atol=FLOATING_TOL * scale)
    np.testing.assert_allclose(got[0], want[0], rtol=0.0, atol=FLOATING_TOL * scale)
    np.testing.assert_allclose(got[1], want[1], rtol=0.0, atol=FLOATING_TOL * scale)
    columns = C.floating_columns(problem, q0, q1, *want, s)
    np.testing.assert_allclose(
        columns, G.floating_columns_np(problem, q0, q1, *want, s), rtol=0.0, atol=FLOATING_TOL * scale
    )


def _path(problem: Problem, q0: np.ndarray, q1: np.ndarray, base_steps: int) -> tuple[np.ndarray, ...]:
    """A three-node path through q0 and q1 with its stored positions (and base poses, integrated by the
    numpy reference with `base_steps` steps an edge)."""
    chain = problem.chain
    Q = np.array([problem.q_start, q1, q0])
    points = G.points_np(chain, Q)
    if problem.mass is None:
        return Q, points, None
    poses = [G.IDENTITY_POSE]
    for k in range(2):
        start = poses[-1]
        quats, pos, _ = integrate_edge_np(
            chain, problem.mass, Q[k], Q[k + 1], start[:4], start[4:], base_steps, G.frames_np
        )
        poses.append(np.concatenate([quats[-1], pos[-1]]))
    B = np.array(poses)
    return Q, G.place_np(points, B[:, :4], B[:, 4:]), B


@settings(max_examples=30, deadline=None)
@given(st.data())
def test_verify_path_gives_the_numpy_references_verdict(data: st.DataObject) -> None:
    """`verify_path` compiled and with the numpy references: the same failures, the same least clearance
    (bit for bit on a fixed base; to 1e-12 m free-floating), the same links' least clearance and pair."""
    floating = data.draw(st.booleans())
    problem, q0, q1 = data.draw(scenes(floating=floating))
    Q, points, poses = _path(problem, q0, q1, 2)
    got = verify_path(problem, Q, points, poses, 2, ev=C.COMPILED)
    want = verify_path(problem, Q, points, poses, 2, ev=G.NUMPY)
    assert got.closest_pair == want.closest_pair
    assert got.closest_body_obstacle == want.closest_body_obstacle
    if floating:
        assert [f.split(" (")[0] for f in got.failures] == [f.split(" (")[0] for f in want.failures]
        np.testing.assert_allclose(got.min_clearance, want.min_clearance, rtol=0.0, atol=FLOATING_TOL)
        np.testing.assert_allclose(got.max_attitude_change, want.max_attitude_change, rtol=0, atol=1e-12)
        if want.min_body_clearance is not None:
            np.testing.assert_allclose(got.min_body_clearance, want.min_body_clearance, rtol=0, atol=1e-12)
        if want.min_self_clearance is not None:
            np.testing.assert_allclose(got.min_self_clearance, want.min_self_clearance, rtol=0, atol=1e-12)
        return
    assert got.failures == want.failures
    assert_equal(np.array(got.min_clearance), np.array(want.min_clearance))
    assert_equal(
        np.array(got.min_self_clearance, dtype=float), np.array(want.min_self_clearance, dtype=float)
    )


def test_importing_the_verifier_compiles_nothing() -> None:
    """The kernels load on first use (`core.warmup`), not at import: a fresh interpreter that imports
    the verifier has no compiled certificate and no gufunc built."""
    code = (
        "import spacearm_cli.core.verify as v\n"
        "from spacearm_cli.core.verify import compiled, distances\n"
        "assert not compiled._fixed_edges.signatures and not compiled._floating_edges.signatures\n"
        "assert not compiled._evaluate.signatures\n"
        "assert distances._gufuncs.cache_info().currsize == 0\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
