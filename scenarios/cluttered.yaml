# A cluttered scene: the paper's Case 2 (arm, start, target, planner) with 19 more spheres, radius 0.07-0.13 m,
# drawn once (numpy seed 1) uniformly in the box x in [-1.2, 0.3], y in [0.2, 2.1], z in [-0.2, 1.4] m that holds
# the start end-effector and the target, and kept when they are >= 0.02 m apart from each other, >= 0.03 m
# from the start arm and >= 0.08 m (plus their radius) from the start end-effector and the target.
# Measured (spacearm batch, seeds 1-20): 20/20, median 776 iterations; over seeds 1-60: 60/60.
schema_version: 1
name: cluttered
description: The paper's arm, start and target among 22 spheres (its 3 and 19 more between start and target)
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
obstacles:                   # the paper's three, then 19 more
  - {center: [-0.2, 0.6, 0.0], radius: 0.1}
  - {center: [0.4, 1.0, -0.4], radius: 0.1}
  - {center: [-0.5, 1.5, 0.3], radius: 0.1}
  - {center: [-0.43, 2.01, 0.03], radius: 0.13}
  - {center: [-0.73, 1, 1.12], radius: 0.09}
  - {center: [-0.38, 0.25, 1.01], radius: 0.1}
  - {center: [-0.71, 1.7, 0.29], radius: 0.1}
  - {center: [-1, 0.97, 0.13], radius: 0.09}
  - {center: [0.24, 1.58, 0.67], radius: 0.09}
  - {center: [-0.96, 2.04, 0.63], radius: 0.08}
  - {center: [-0.26, 1.68, 0.78], radius: 0.13}
  - {center: [-1.14, 1.2, 0.53], radius: 0.07}
  - {center: [0.06, 1.17, 0.62], radius: 0.12}
  - {center: [-0.91, 1.72, 0.11], radius: 0.07}
  - {center: [0.08, 1.84, 1.2], radius: 0.1}
  - {center: [-0.79, 0.21, 0.83], radius: 0.11}
  - {center: [0.01, 2.03, 0.04], radius: 0.1}
  - {center: [0.14, 1, 0.74], radius: 0.07}
  - {center: [-0.19, 1.95, 1.12], radius: 0.12}
  - {center: [-0.21, 0.67, 1.03], radius: 0.08}
  - {center: [0.05, 0.32, 1.12], radius: 0.08}
  - {center: [-0.64, 0.8, 0.91], radius: 0.08}
planner:
  algorithm: rrt             # the paper's
  step: 0.2                  # u, metres (paper)
  goal_bias: 0.01            # p_goal; 0 is the paper's Case 1, 0.01 its Case 2
  max_iterations: 20000
  seed: 1
expect:                      # checked by `spacearm batch` over its seeds
  success_rate: 0.9
  max_median_iterations: 2500
  min_clearance: 0.0
base:
  type: fixed                # or free_floating, with mass properties
