# The spacecraft-bus scene (spacecraft_bus.yaml) on a free-floating base: the spacecraft's body moves
# with the base pose the momentum model integrates along every edge, obstacles (none here) stay in the
# inertial frame. The target lies beyond the radiator as seen from the start, so the arm reaches round
# part of its own spacecraft while the spacecraft turns under it. Mass model as in
# xie2020_free_floating.yaml.
schema_version: 1
name: spacecraft-bus-free-floating
description: The spacecraft-bus scene with a free-floating 1000 kg spacecraft, reaching round the radiator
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
  position: [0.3, 0.9, 1.2]  # beyond the radiator, seen from the start (ours)
  tolerance: 0.02            # the paper's "error" of Step 7, metres (our choice)
obstacles: []               # nothing but the spacecraft itself
planner:
  algorithm: rrt             # the paper's
  step: 0.2                  # u, metres (paper)
  goal_bias: 0.01            # p_goal; 0 is the paper's Case 1, 0.01 its Case 2
  max_iterations: 20000
  seed: 1
expect:                      # checked by `spacearm batch`: measured 20/20 (seeds 1-20), median 1364
  success_rate: 0.9          # iterations, with the base moving
  max_median_iterations: 5000
  min_clearance: 0.0
base:
  type: free_floating
  spacecraft:                # base frame = the DH base frame, at the spacecraft's centre of mass
    mass: 1000.0             # kg
    com: [0.0, 0.0, 0.0]     # m, in the base frame
    inertia: [[666.667, 0, 0], [0, 666.667, 0], [0, 0, 666.667]]   # kg m^2 about the centre of mass
  links: {model: slender, linear_density: 20.0, radius: 0.05}      # kg/m, m (as in xie2020_free_floating.yaml)
  rk4_steps: 8               # RK4 steps per edge for the base pose (error ~1e-11 on the paper arm)
  body:                      # the spacecraft, in the base frame (joint 1 sits 0.1 m above the bus's +y face)
    - {shape: box, center: [0, 0, 0], size: [1.2, 1.2, 1.2]}                       # the bus
    - {shape: box, center: [1.7, 0, 0], size: [2.2, 0.8, 0.04], rpy: [20, 0, 0]}   # a solar panel
    - {shape: box, center: [-0.35, 0.9, 1.0], size: [0.5, 0.04, 0.4], rpy: [0, 0, 30]}  # a radiator
    - {shape: capsule, from: [-0.9, 0.3, 0.6], to: [-0.9, 0.3, 1.3], radius: 0.04} # an antenna mast
  mounted_links: [1]
