# The paper's arm on its own spacecraft: a 1.2 m bus with a solar panel, a radiator and an antenna mast,
# all in the base frame (base.body). Joint 1 sits 0.1 m above the bus's +y face; link 1 is mounted on
# it (base.mounted_links), every other link is checked against every body shape and against the other
# links. The paper's target is 0.12 m above the bus's top: the arm must fold over the bus's edge and
# past the radiator to reach it. The paper's end-effector RRT grows its tree at the arm's full reach
# and does not find that folded configuration within 20000 iterations; RRT-Connect, which solves IK for
# a collision-free goal configuration first, does.
schema_version: 1
name: spacecraft-bus
description: The paper's arm on its spacecraft's bus, reaching past a radiator and an antenna mast to the paper's target above the bus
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
obstacles: []               # nothing but the spacecraft itself
planner:
  algorithm: rrt-connect     # the paper's rrt misses the folded goal configuration (see above)
  max_iterations: 20000
  seed: 1
expect:                      # checked by `spacearm batch`: measured 20/20 (seeds 1-20), median 4 iterations
  success_rate: 0.9
  max_median_iterations: 50
  min_clearance: 0.0
base:
  type: fixed
  body:                      # the spacecraft, in the base frame (joint 1 sits 0.1 m above the bus's +y face)
    - {shape: box, center: [0, 0, 0], size: [1.2, 1.2, 1.2]}                       # the bus
    - {shape: box, center: [1.7, 0, 0], size: [2.2, 0.8, 0.04], rpy: [20, 0, 0]}   # a solar panel
    - {shape: box, center: [-0.35, 0.9, 1.0], size: [0.5, 0.04, 0.4], rpy: [0, 0, 30]}  # a radiator
    - {shape: capsule, from: [-0.9, 0.3, 0.6], to: [-0.9, 0.3, 1.3], radius: 0.04} # an antenna mast
  mounted_links: [1]
