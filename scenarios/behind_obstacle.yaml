# A target behind an obstacle: the paper's arm, start, obstacles and planner; the target moves to (0.3, 2.2, 0.4) m
# and a sphere of radius 0.22 m sits on the straight line from the start end-effector (-0.86, 1.81, 0.83) m to
# it, its centre 0.37 m before the target, so the target is 0.15 m behind the sphere's surface as seen from the
# start and the end-effector has to go around.
# Measured (spacearm batch, seeds 1-20): 20/20, median 3212 iterations (p95 11437); seeds 1-60: 60/60,
# median 5152.
schema_version: 1
name: behind-obstacle
description: The paper's arm; the target hides 0.15 m behind a 0.22 m sphere as seen from the start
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
  position: [0.3, 2.2, 0.4]
  tolerance: 0.02            # the paper's "error" of Step 7, metres (our choice)
obstacles:                   # the paper's three, then the one in the way
  - {center: [-0.2, 0.6, 0.0], radius: 0.1}
  - {center: [0.4, 1.0, -0.4], radius: 0.1}
  - {center: [-0.5, 1.5, 0.3], radius: 0.1}
  - {center: [-0.031, 2.089, 0.523], radius: 0.22}
planner:
  algorithm: rrt             # the paper's
  step: 0.2                  # u, metres (paper)
  goal_bias: 0.01            # p_goal; 0 is the paper's Case 1, 0.01 its Case 2
  max_iterations: 20000
  seed: 1
expect:                      # checked by `spacearm batch` over its seeds
  success_rate: 0.9
  max_median_iterations: 10000
  min_clearance: 0.0
base:
  type: fixed                # or free_floating, with mass properties
