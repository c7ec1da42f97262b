# A narrow passage: the paper's arm and start; a wall of 24 spheres (radius 0.15 m) on a 5 x 5 grid at 0.26 m
# spacing with its centre sphere left out, the window. The wall's plane is perpendicular to the line from
# joint 1 (0, 0.7, 0) m to the target, which lies 0.15 m behind the window's centre (0, 2.061, 0.544) m, so
# the end-effector and its last link must pass through the window: 0.22 m wide between the surfaces of the
# spheres beside it (0.44 m across its diagonals), under a tenth of the arm's 2.8 m reach, while the
# straight line from the start end-effector to the target runs into the wall.
# Differences from the paper's Case 2, to meet that with a modest budget: p_goal 0.05, and a sampling box
# around start, wall and target (the default box is a cube of half-width 2.8 m).
# Measured (spacearm batch, seeds 1-20): 19/20, median 408 iterations; seeds 1-60: 54/60. The end-effector
# path crosses the wall's plane within a few cm of the window's centre (tests/test_batch.py checks it).
schema_version: 1
name: narrow-passage
description: The paper's arm reaching through a 0.22 m window in a wall of 24 spheres to a target just behind it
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
  position: [0.0, 2.2, 0.6]  # 0.15 m behind the window
  tolerance: 0.02            # the paper's "error" of Step 7, metres (our choice)
obstacles:                   # the wall: a 5 x 5 grid at 0.26 m without its centre sphere
  - {center: [-0.520, 1.868, 1.027], radius: 0.15}
  - {center: [-0.520, 1.964, 0.786], radius: 0.15}
  - {center: [-0.520, 2.061, 0.544], radius: 0.15}
  - {center: [-0.520, 2.157, 0.303], radius: 0.15}
  - {center: [-0.520, 2.254, 0.061], radius: 0.15}
  - {center: [-0.260, 1.868, 1.027], radius: 0.15}
  - {center: [-0.260, 1.964, 0.786], radius: 0.15}
  - {center: [-0.260, 2.061, 0.544], radius: 0.15}
  - {center: [-0.260, 2.157, 0.303], radius: 0.15}
  - {center: [-0.260, 2.254, 0.061], radius: 0.15}
  - {center: [0.000, 1.868, 1.027], radius: 0.15}
  - {center: [0.000, 1.964, 0.786], radius: 0.15}
  - {center: [0.000, 2.157, 0.303], radius: 0.15}
  - {center: [0.000, 2.254, 0.061], radius: 0.15}
  - {center: [0.260, 1.868, 1.027], radius: 0.15}
  - {center: [0.260, 1.964, 0.786], radius: 0.15}
  - {center: [0.260, 2.061, 0.544], radius: 0.15}
  - {center: [0.260, 2.157, 0.303], radius: 0.15}
  - {center: [0.260, 2.254, 0.061], radius: 0.15}
  - {center: [0.520, 1.868, 1.027], radius: 0.15}
  - {center: [0.520, 1.964, 0.786], radius: 0.15}
  - {center: [0.520, 2.061, 0.544], radius: 0.15}
  - {center: [0.520, 2.157, 0.303], radius: 0.15}
  - {center: [0.520, 2.254, 0.061], radius: 0.15}
planner:
  algorithm: rrt             # the paper's
  step: 0.2                  # u, metres (paper)
  goal_bias: 0.05            # p_goal (the paper's Case 2 has 0.01)
  max_iterations: 20000
  seed: 1
  sampling: {min: [-1.4, 0.9, -0.4], max: [0.9, 2.7, 1.6]}   # [m] around start, wall and target
expect:                      # checked by `spacearm batch` over its seeds
  success_rate: 0.75
  max_median_iterations: 2500
  min_clearance: 0.0
base:
  type: fixed                # or free_floating, with mass properties
