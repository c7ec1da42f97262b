"""Independent re-verification of a returned path, with compiled kernels of its own (numba, in the
`compiled*` modules and `distances`, each beside its numpy reference, which tests hold equal to it): no
planner kernel is reused.

Forward kinematics here is the paper's Eq. 2-3 as 4x4 matrix products, the distance is Eq. 10-11 as
written, and edges are certified by a method of their own: interval bounds with a speed bound per link
and per link pair, derived here, refined by bisection (the planner's kernel advances conservatively
instead). A free-floating base is re-integrated with the verifier's own momentum model. A path that passes
has: the start configuration first, the last end-effector within tolerance, joint positions equal to FK
of the joint angles (placed by the base pose), joint angles within limits, and clearance > 0 along every
continuous edge.

Modules. The numpy references: `kinematics` (FK), `distances` (segment distances, with their compiled
twins), `clearances` (the arm to the obstacles, the body and itself), `body` (the body to the obstacles),
`bisection` (the certificate), `fixed_edges` and `floating_edges` (certificates of edges), `momentum`
(the free-floating base), all named again in `geometry` (with `NUMPY`). Compiled: `records` (the
kernels' typed records), `compiled_geometry`, `compiled_base`, `compiled_columns`,
`compiled_certificates` (the kernels) and `compiled` (what `verify_path` runs, `COMPILED`). Then `path`
(`verify_path`) and `trajectory` (`check_trajectory_np`). The compiled kernels load on first use
(`core.warmup`), not at import.
"""

from spacearm_cli.core.verify.path import Verification, verify_path
from spacearm_cli.core.verify.trajectory import check_trajectory_np

__all__ = ["Verification", "check_trajectory_np", "verify_path"]
