"""Independent re-verification of a returned path, in numpy with compiled distances of its own (numba
gufuncs in `distances`, each beside its numpy reference): no planner kernel is reused.

Forward kinematics here is the paper's Eq. 2-3 as 4x4 matrix products, the distance is Eq. 10-11 as
written, and edges are certified by a method of their own: interval bounds with a speed bound per link
and per link pair, derived here, refined by bisection (the planner's kernel advances conservatively
instead). A free-floating base is re-integrated with the verifier's own momentum model. A path that passes
has: the start configuration first, the last end-effector within tolerance, joint positions equal to FK
of the joint angles (placed by the base pose), joint angles within limits, and clearance > 0 along every
continuous edge.

Modules: `geometry` (FK, distances, edge certificates), `momentum` (the free-floating base), `path`
(`verify_path`), `trajectory` (`check_trajectory_np`).
"""

from spacearm_cli.core.verify.path import Verification, verify_path
from spacearm_cli.core.verify.trajectory import check_trajectory_np

__all__ = ["Verification", "check_trajectory_np", "verify_path"]
