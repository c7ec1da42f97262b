# The paper's Case 2 with a free-floating spacecraft (Eq. 5-7 and 13-14; docs/free-floating.md). The
# paper's Table 2 (dynamics parameters) is missing from its text; these are documented, plausible values,
# the same as spacearm_cli.core.floating.mass.plausible_paper_mass_properties():
#   - spacecraft: 1000 kg (a small servicing spacecraft) modelled as a uniform 2 m cube, so
#     I = m (2^2 + 2^2) / 12 = 666.7 kg m^2 about each axis; its centre of mass at the DH base frame's
#     origin, because the paper's inertial frame is at the spacecraft's centre of mass (the first row's
#     d = 0.70 m is the mast from it to joint 1, counted as part of the spacecraft);
#   - links: uniform solid cylinders of radius 0.05 m at 20 kg/m along each link (a light boom with its
#     actuators): 8.6, 8.6, 7.6, 8.6, 8.6, 8.0, 6.0 kg, 56 kg in all (5.6 % of the spacecraft), centre of
#     mass mid-link.
# `spacearm plan` moves the spacecraft with the arm: over a Case 2 path it turns ~2.8 deg
# (docs/free-floating.md).
schema_version: 1
name: xie2020-free-floating
description: Xie et al. 2020 Case 2 with a free-floating spacecraft (plausible mass properties)
arm:
  joints:                    # modified DH rows: a_{i-1} [m], alpha_{i-1} [deg], d_i [m]
    - {a: 0.0,  alpha: -90, d: 0.70}
    - {a: 0.0,  alpha: 90,  d: 0.43}
    - {a: 0.0,  alpha: 90,  d: 0.43}
    - {a: 0.38, alpha: 0,   d: 0.0}
    - {a: 0.0,  alpha: -90, d: 0.43}
    - {a: 0.0,  alpha: 90,  d: 0.43}
    - {a: 0.0,  alpha: 90,  d: 0.40, limits: [-180, 180]}   # optional per joint, degrees
  end_effector: {a: 0.0, alpha: 90, d: 0.30, theta: 0}     # fixed last row
  link_radius: 0.01          # r_Li = 0.01 m for every link (paper)
start:
  joints: [0, -90, 180, -90, 0, 90, 90]                    # degrees (Table 1, theta column)
goal:
  position: [-0.26, 0.28, 0.72]                            # p_Ed (paper)
  tolerance: 0.02            # the paper's "error" of Step 7, metres (our choice)
obstacles:                   # paper: r_oj = 0.1 m
  - {center: [-0.2, 0.6, 0.0], radius: 0.1}
  - {center: [0.4, 1.0, -0.4], radius: 0.1}
  - {center: [-0.5, 1.5, 0.3], radius: 0.1}
planner:
  algorithm: rrt             # the paper's
  step: 0.2                  # u, metres (paper)
  goal_bias: 0.01            # p_goal; 0 is the paper's Case 1, 0.01 its Case 2
  max_iterations: 20000
  seed: 1
  reaction_null_space: false # true: extend with steps that keep the spacecraft's attitude (ours)
expect:                      # checked by `spacearm batch`: measured 50/50 (seeds 0-49), median 458
  success_rate: 0.9          # iterations (IQR 378-530), with the base moving
  max_median_iterations: 1500
  min_clearance: 0.0
base:
  type: free_floating
  spacecraft:                # base frame = the DH base frame, at the spacecraft's centre of mass
    mass: 1000.0             # kg
    com: [0.0, 0.0, 0.0]     # m, in the base frame
    inertia: [[666.667, 0, 0], [0, 666.667, 0], [0, 0, 666.667]]   # kg m^2 about the centre of mass
  links: {model: slender, linear_density: 20.0, radius: 0.05}      # kg/m, m (see the header)
  rk4_steps: 8               # RK4 steps per edge for the base pose (error ~1e-11 on the paper arm)
