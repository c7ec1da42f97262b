"""One interface for every IK solver: chain, start, target, budget, tolerance -> `IKResult`.

Solvers: ``fabrik-paper`` (the paper's operation, the reproducible baseline), ``fabrik``
(a FABRIK-family solver that converges), ``dls`` (damped least squares), ``ccd`` (cyclic coordinate
descent) and ``jt`` (Jacobian transpose). One iteration is one FABRIK operation, one CCD sweep or one
Jacobian update. Every solver clamps each joint to its limits whenever it moves it.

``dls``, ``ccd`` and ``jt`` also solve full-pose targets (a position and a rotation: `ik.pose`); the
FABRIK solvers move points, so they are position-only (`POSE_SOLVERS`).
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

from spacearm_cli.core.arrays import FloatArray
from spacearm_cli.core.errors import InvalidInputError, UnknownNameError
from spacearm_cli.core.ik.ccd import ccd_solve_into
from spacearm_cli.core.ik.dls import DEFAULT_DAMPING, DEFAULT_MAX_ERROR_STEP, dls_solve_into
from spacearm_cli.core.ik.fabrik import fabrik_solve_into
from spacearm_cli.core.ik.fabrik_paper import fabrik_paper_solve
from spacearm_cli.core.ik.jt import jt_solve_into
from spacearm_cli.core.ik.pose import ccd_pose_solve_into, dls_pose_solve_into, jt_pose_solve_into
from spacearm_cli.core.jit import njit
from spacearm_cli.core.records import ArmArrays
from spacearm_cli.core.types import Chain

SOLVERS = ("fabrik-paper", "fabrik", "dls", "ccd", "jt")
POSE_SOLVERS = ("dls", "ccd", "jt")  # the solvers of full-pose targets
_CODES = {name: i for i, name in enumerate(SOLVERS)}


@dataclass(frozen=True, slots=True, eq=False)
class IKResult:
    """Outcome of one solve.

    Attributes:
        q: (N,) final joint angles [rad], within the limits.
        iterations: iterations used (0 if the start already met the tolerance).
        error: final |p_E − target| [m].
        converged: error <= tolerance (and, for a full pose, angle_error <= the angular tolerance).
        errors: (iterations,) position error after each iteration [m].
        angle_error: the final angle between the end-effector frame and a full pose's target frame
            [rad]; 0 for a position target.
    """

    q: FloatArray
    iterations: int
    error: float
    converged: bool
    errors: FloatArray
    angle_error: float = 0.0


@njit(cache=True)
def solve_with_code(
    code: int,
    arm: ArmArrays,
    q: FloatArray,
    target: FloatArray,
    max_iters: int,
    tol: float,
    errors_out: FloatArray,
) -> tuple[int, float]:
    """Run solver `code` (index into SOLVERS) in place on `q`; returns (iterations, final error [m])."""
    if code == 0:
        q_new, it, err = fabrik_paper_solve(arm, q, target, max_iters, tol, errors_out)
        q[:] = q_new
        return it, err
    if code == 1:
        return fabrik_solve_into(arm, q, target, max_iters, tol, errors_out)
    if code == 2:
        return dls_solve_into(
            arm, q, target, max_iters, tol, DEFAULT_DAMPING, DEFAULT_MAX_ERROR_STEP, errors_out
        )
    if code == 3:
        return ccd_solve_into(arm, q, target, max_iters, tol, errors_out)
    return jt_solve_into(arm, q, target, max_iters, tol, DEFAULT_MAX_ERROR_STEP, errors_out)


@njit(cache=True)
def pose_solve_with_code(
    code: int,
    arm: ArmArrays,
    q: FloatArray,
    target: FloatArray,
    rotation: FloatArray,
    max_iters: int,
    tol: float,
    angular_tol: float,
    length: float,
    errors_out: FloatArray,
) -> tuple[int, float, float]:
    """Run full-pose solver `code` (2 dls, 3 ccd, 4 jt) in place on `q`; returns (iterations, position
    error [m], angle [rad])."""
    if code == 2:
        return dls_pose_solve_into(arm, q, target, rotation, max_iters, tol, angular_tol, length, errors_out)
    if code == 3:
        return ccd_pose_solve_into(arm, q, target, rotation, max_iters, tol, angular_tol, length, errors_out)
    return jt_pose_solve_into(arm, q, target, rotation, max_iters, tol, angular_tol, length, errors_out)


@njit(cache=True)
def pose_solve_many(
    code: int,
    arm: ArmArrays,
    q0: FloatArray,
    targets: FloatArray,
    rotations: FloatArray,
    max_iters: int,
    tol: float,
    angular_tol: float,
    length: float,
) -> tuple[np.ndarray, FloatArray, FloatArray]:
    """`solve_many` for full poses: (M, 3) targets and (M, 3, 3) rotations. Returns (iterations (M,),
    position errors (M,) [m], angles (M,) [rad])."""
    m = targets.shape[0]
    iters = np.empty(m, dtype=np.int64)
    errs = np.empty(m)
    angles = np.empty(m)
    q = np.empty(q0.shape[0])
    scratch = np.empty(max(max_iters, 1))
    for j in range(m):
        q[:] = q0
        iters[j], errs[j], angles[j] = pose_solve_with_code(
            code, arm, q, targets[j], rotations[j], max_iters, tol, angular_tol, length, scratch
        )
    return iters, errs, angles


@njit(cache=True)
def solve_many(
    code: int, arm: ArmArrays, q0: FloatArray, targets: FloatArray, max_iters: int, tol: float
) -> tuple[np.ndarray, FloatArray]:
    """Solve towards each of `targets` (M, 3) from the same start `q0`, in one compiled loop.

    Returns (iterations (M,), final errors (M,) [m]).
    """
    m = targets.shape[0]
    iters = np.empty(m, dtype=np.int64)
    errs = np.empty(m)
    q = np.empty(q0.shape[0])
    scratch = np.empty(max(max_iters, 1))
    for j in range(m):
        q[:] = q0
        iters[j], errs[j] = solve_with_code(code, arm, q, targets[j], max_iters, tol, scratch)
    return iters, errs


def solver_code(name: str) -> int:
    """Index of a solver name; raises UnknownNameError listing the valid names."""
    try:
        return _CODES[name]
    except KeyError:
        raise UnknownNameError(f"unknown IK solver {name!r}; choose from {', '.join(SOLVERS)}") from None


def solve_ik(
    chain: Chain,
    q0: FloatArray,
    target: FloatArray,
    solver: str = "dls",
    max_iters: int = 100,
    tol: float = 1e-5,
    rotation: FloatArray | None = None,
    angular_tol: float = 1e-5,
) -> IKResult:
    """Run `solver` (one of `SOLVERS`, docs/ik.md) from `q0` (N,) [rad] towards the end-effector position
    `target` (3,) [m] in the chain's base frame: at most `max_iters` iterations, success within `tol` [m].

    With `rotation` (3, 3) the target is a full pose, which `POSE_SOLVERS` solve: success needs the
    end-effector frame within `angular_tol` [rad] of it too (the orientation rows scaled by half the
    arm's reach, `ik.pose`).
    """
    if not isinstance(chain, Chain):
        raise InvalidInputError(f"solve_ik takes a Chain (a problem's `.chain`), got {type(chain).__name__}")
    code = solver_code(solver)
    if rotation is not None and solver not in POSE_SOLVERS:
        raise InvalidInputError(
            f"{solver} is position-only: a full-pose target needs one of {', '.join(POSE_SOLVERS)}"
        )
    try:
        q = np.array(q0, dtype=np.float64)
        target = np.array(target, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"q0 and target must be arrays of numbers: {exc}") from None
    if q.shape != (chain.n_joints,) or target.shape != (3,):
        raise InvalidInputError(
            f"q0 must have shape ({chain.n_joints},) and target (3,); got {q.shape}, {target.shape}"
        )
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(target))):
        raise InvalidInputError("q0 and target must be finite")
    if (
        isinstance(max_iters, bool)
        or not isinstance(max_iters, numbers.Integral)
        or max_iters < 1
        or not tol >= 0
    ):
        raise InvalidInputError(f"max_iters must be an integer >= 1 and tol >= 0; got {max_iters!r}, {tol!r}")
    errors = np.empty(int(max_iters))
    if rotation is not None:
        R = np.ascontiguousarray(rotation, dtype=np.float64)
        if R.shape != (3, 3) or not np.allclose(R @ R.T, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0:
            raise InvalidInputError(f"rotation must be a (3, 3) rotation matrix, got {R.tolist()}")
        if not angular_tol >= 0:
            raise InvalidInputError(f"angular_tol must be >= 0, got {angular_tol!r}")
        iterations, error, angle = pose_solve_with_code(
            code,
            chain.arrays,
            q,
            target,
            R,
            int(max_iters),
            float(tol),
            float(angular_tol),
            0.5 * chain.reach,
            errors,
        )
        met = bool(error <= tol and angle <= angular_tol)
        return IKResult(q, int(iterations), float(error), met, errors[:iterations].copy(), float(angle))
    iterations, error = solve_with_code(code, chain.arrays, q, target, int(max_iters), float(tol), errors)
    return IKResult(q, int(iterations), float(error), bool(error <= tol), errors[:iterations].copy())
