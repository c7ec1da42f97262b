"""Independent re-verification of a returned path, with compiled kernels of its own (numba, in `compiled`
and `distances`, each beside its numpy reference in `geometry`, `momentum` and `distances`, which tests
hold equal to it): no planner kernel is reused.

Forward kinematics here is the paper's Eq. 2-3 as 4x4 matrix products, the distance is Eq. 10-11 as
written, and edges are certified by a method of their own: interval bounds with a speed bound per link
and per link pair, derived here, refined by bisection (the planner's kernel advances conservatively
instead). A free-floating base is re-integrated with the verifier's own momentum model. A path that passes
has: the start configuration first, the last end-effector within tolerance, joint positions equal to FK
of the joint angles (placed by the base pose), joint angles within limits, and clearance > 0 along every
continuous edge.

Modules: `geometry` (FK, distances, edge certificates, in numpy: the reference), `momentum` (the
free-floating base, numpy), `compiled` (the certificates compiled, what `verify_path` runs), `path`
(`verify_path`), `trajectory` (`check_trajectory_np`). The compiled kernels load on first use
(`core.warmup`), not at import.
"""

from spacearm_cli.core.verify.path import Verification, verify_path
from spacearm_cli.core.verify.trajectory import check_trajectory_np

__all__ = ["Verification", "check_trajectory_np", "verify_path"]
