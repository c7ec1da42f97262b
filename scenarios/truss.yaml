# The paper's arm, start and target among a truss and a berthing port: four struts (capsules) of a
# truss bay between the start and the target, and a port of five plates (boxes) around the target,
# open at the top, so that the end-effector must come down into it through a 0.40 m square opening.
schema_version: 1
name: truss
description: The paper's arm reaching past a truss of capsules into a berthing port (a box cavity open at the top) around the paper's target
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
obstacles:                   # inertial frame: a truss of struts (capsules) and a port of plates (boxes)
  - {shape: capsule, from: [-0.65, 1.2, -0.3], to: [-0.65, 1.2, 1.3], radius: 0.03}    # vertical strut
  - {shape: capsule, from: [-1.3, 1.2, 1.3], to: [0.5, 1.2, 1.3], radius: 0.03}        # top chord
  - {shape: capsule, from: [-1.3, 1.2, -0.3], to: [0.5, 1.2, -0.3], radius: 0.03}      # bottom chord
  - {shape: capsule, from: [-0.65, 1.2, -0.3], to: [0.5, 1.2, 1.3], radius: 0.02}      # diagonal
  - {shape: box, center: [-0.26, 0.28, 0.57], size: [0.44, 0.44, 0.02]}                 # the port's floor
  - {shape: box, center: [-0.47, 0.28, 0.74], size: [0.02, 0.44, 0.32]}                 # its four walls
  - {shape: box, center: [-0.05, 0.28, 0.74], size: [0.02, 0.44, 0.32]}
  - {shape: box, center: [-0.26, 0.07, 0.74], size: [0.44, 0.02, 0.32]}
  - {shape: box, center: [-0.26, 0.49, 0.74], size: [0.44, 0.02, 0.32]}
planner:
  algorithm: rrt-connect     # the paper's rrt solves 3 of 20 seeds here (see expect)
  max_iterations: 20000
  seed: 1
expect:                      # checked by `spacearm batch`: rrt-connect measured 19/20 (seeds 1-20), median
  success_rate: 0.8          # 202 iterations; the paper's rrt solved 3/20 in 20000 iterations
  max_median_iterations: 2000
  min_clearance: 0.0
base:
  type: fixed                # or free_floating, with mass properties
