# A 10-joint arm: a redundant modular manipulator, the paper's 0.7 m mast to joint 1, then nine 0.28 m modules
# whose joint axes alternate by +-90 deg of twist (pitch, yaw, pitch, ...), and a 0.25 m end-effector: reach
# 2.77 m, like the paper's 2.8 m. Every joint is limited to [-170, 170] deg, as a modular joint's cable
# wrap would allow; the links are 0.03 m capsules. The start is a staircase (every other joint at 30 deg);
# the target lies across four spheres.
# Planner: the paper's RRT with p_goal 0.05 (0.01 gave 58/60 over seeds 1-60, some needing 20000 iterations).
# Measured (spacearm batch, seeds 1-20): 20/20, median 5113 iterations; seeds 1-60: 60/60, median 4981.
schema_version: 1
name: ten-joint
description: A redundant 10-joint arm (alternating +-90 deg twists, 0.28 m modules) reaching across four obstacles
arm:
  joints:                    # modified DH rows: a_{i-1} [m], alpha_{i-1} [deg], d_i [m]
    - {a: 0.0, alpha: -90, d: 0.70, limits: [-170, 170]}   # mast from the spacecraft's centre of mass
    - {a: 0.0, alpha: 90,  d: 0.28, limits: [-170, 170]}
    - {a: 0.0, alpha: -90, d: 0.28, limits: [-170, 170]}
    - {a: 0.0, alpha: 90,  d: 0.28, limits: [-170, 170]}
    - {a: 0.0, alpha: -90, d: 0.28, limits: [-170, 170]}
    - {a: 0.0, alpha: 90,  d: 0.28, limits: [-170, 170]}
    - {a: 0.0, alpha: -90, d: 0.28, limits: [-170, 170]}
    - {a: 0.0, alpha: 90,  d: 0.28, limits: [-170, 170]}
    - {a: 0.0, alpha: -90, d: 0.28, limits: [-170, 170]}
    - {a: 0.0, alpha: 90,  d: 0.28, limits: [-170, 170]}
  end_effector: {a: 0.0, alpha: 90, d: 0.25, theta: 0}
  link_radius: 0.03
start:
  joints: [0, 30, 0, 30, 0, 30, 0, 30, 0, 30]
goal:
  position: [0.6, 1.6, 0.3]
  tolerance: 0.02
obstacles:
  - {center: [-0.3, 1.4, 0.6], radius: 0.12}
  - {center: [0.2, 1.3, 0.9], radius: 0.15}
  - {center: [0.3, 1.0, 0.4], radius: 0.12}
  - {center: [0.5, 1.8, 0.8], radius: 0.12}
planner:
  algorithm: rrt
  step: 0.2
  goal_bias: 0.05
  max_iterations: 20000
  seed: 1
expect:                      # checked by `spacearm batch` over its seeds
  success_rate: 0.9
  max_median_iterations: 10000
  min_clearance: 0.0
base:
  type: fixed
