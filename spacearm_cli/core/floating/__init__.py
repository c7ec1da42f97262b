"""Free-floating base (the paper's Eq. 5-7 and 13-14): the spacecraft moves as the arm moves.

One concept per module:

- `mass`: the mass properties of the spacecraft and the links (`MassProperties`), and the documented
  plausible values for the paper's arm;
- `pose`: base poses ``[w, x, y, z, r_x, r_y, r_z]`` and the frames they relate (placing base-frame
  points in the inertial frame, and back; the obstacles as the moving base sees them);
- `momentum`: the momentum matrices H_b and H_bm (Eq. 6), the base twist (Eq. 7) and its RK4
  integration along a straight joint-space edge, as compiled kernels;
- `rns`: the reaction null space step, which moves the end-effector without turning the base.

The frames, conventions and the derivation are in `momentum`'s docstring and in docs/free-floating.md.
"""
