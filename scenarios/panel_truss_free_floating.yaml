# A small satellite with one long solar wing, in free drift under a truss segment: the wing's face is 3 cm
# below the truss's lower longerons, and the paper's 7-joint arm (a light version of it) reaches a grapple
# point on the truss's upper longeron. The satellite is free-floating (zero momentum, Eq. 5-7): every arm
# motion turns it, the wing (a body shape, in the base frame) swings and tilts with it, and the body is
# checked against the truss (inertial) along every edge.
#
# Frames: the base frame is the DH base frame, its origin at the bus's centre (+y out of the top face
# through the arm's mast, joint 1 0.1 m above the bus; the wing along -x). At the start the base frame is
# the inertial frame.
#
# The satellite (an ESPA-Grande-class small satellite, whose launch ports are rated for about 320 kg;
# not an engineering model):
#   - bus: a 1.0 x 1.2 x 1.0 m box of 285 kg (the wing's yoke and drive included), uniform;
#   - one rigid three-panel solar wing, 3.0 x 0.8 m and 3 cm thick, 15 kg (5 kg/m^2 with hinges and
#     harness), on a 0.2 m yoke from the -x face: the wing runs from x = -0.7 to its tip at x = -3.7 m;
#   - total 300 kg, its centre of mass 0.11 m towards the wing, inertia about it
#     diag(58.75, 128.52, 138.17) kg m^2 (each box's m (b^2 + c^2) / 12 plus m d^2 to the centre of mass):
#     the wing makes the satellite stiff in pitch and yaw and leaves it soft in roll about the wing's axis.
# The arm: the paper's DH rows with light links, slender cylinders at 5 kg/m (radius 0.04 m): 2.15, 2.15,
# 1.9, 2.15, 2.15, 2.0, 1.5 kg, 14 kg in all (4.7 % of the satellite, about the paper's spacecraft's 5.6 %).
#
# The truss (inertial, a segment of an assembled lattice truss, loosely like those of the in-space assembly
# demonstrations): a 0.5 m wide, 1.18 m deep bay lattice along -x from x = -0.85 to -4.2 m. Its two lower
# longerons (capsules of radius 2.5 cm at z = +-0.25 m) run along the wing, 3 cm above its face; its lower
# cross members (radius 1.5 cm) cross the wing 4 cm above it, the last 0.1 m from the tip; battens,
# diagonals and the upper longerons (y = 1.25 m) close the bay. The target is 8 cm below the +z upper
# longeron, near the truss's open end above the satellite.
#
# Why the body comes close: the wing's tip is 3.6 m from the centre of mass, so each 0.1 deg of pitch or
# yaw moves it 6 mm, and a roll about the wing's axis (the softest, 59 kg m^2) tilts the wing's edges up
# under the lower longerons. The paper's RRT moves the arm in short end-effector steps and turns the
# satellite by a median 0.8 deg (at most 4.4 deg), which still takes the wing from 3 cm to a median 1.1 cm
# below a lower longeron (1.1 mm at the closest, over seeds 1-20). The joint-space planners' sweeps turn it
# 6-7 deg (median; up to 11.5), mostly in roll, and the yaw they add lowers the tip: the wing's least
# clearance is a median of about 2 cm for them.
#
# rk4_steps is 32, not the default 8: this satellite turns fast under the RRT's goal connections (long
# edges), and with 8 steps per edge 7 of seeds 1-60 stalled 0.12 m from the target (with a fixed base:
# 60/60); with 32, 2 of 60 (0 of seeds 1-20). The planners' edge checks and the verifier integrate and
# bound the base's motion on those steps, so a plan costs a little more.
#
# Measured (seeds 1-20, `spacearm plan FILE --algorithm A --seed S`, every path re-verified; planning time
# in one process on a 2-core machine at load ~1.7; body clearance: path.json stats.min_body_clearance_m):
#   rrt          20/20 (seeds 1-60: 58/60), median 76 iterations, 8.7 ms; body clearance median 11.1 mm,
#                least 1.1 mm; attitude change median 0.8 deg
#   rrt-connect  20/20 (60/60), median 85 iterations, 56 ms; body median 18.1 mm, least 2.4 mm; 7.4 deg
#   rrt-star     20/20 (60/60), 500 iterations, 0.42 s; body median 17.6 mm, least 4.5 mm; 6.3 deg
# The independent dense checker (tests/oracle_floating.py, samples at most 1 mm of motion apart) finds no
# contact on any of these 60 paths; its body clearances: rrt median 11.2 mm, least 1.2; rrt-connect 20.8,
# least 8.3; rrt-star 18.8, least 4.6 (path.json's certified lower bound is within 1 % of it on most
# paths, but 2.4 mm against 23.4 on rrt-connect's seed 11, where the arm's clearance is lower still).
schema_version: 1
name: panel-truss-free-floating
description: A free-floating 300 kg small satellite whose long solar wing passes 3 cm under a truss while its arm reaches a grapple point on the truss
arm:
  joints:                    # modified DH rows: a_{i-1} [m], alpha_{i-1} [deg], d_i [m] (the paper's)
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
  joints: [0, -90, 180, -90, 0, 90, 90]                    # degrees (Table 1, theta column): folded
goal:
  position: [-0.95, 1.145, 0.25]   # 8 cm below the +z upper longeron (obstacle 3), inertial frame [m]
  tolerance: 0.02            # m
obstacles:                   # the truss, inertial frame [m]
  - {shape: capsule, from: [-0.85, 0.07, 0.25], to: [-4.2, 0.07, 0.25], radius: 0.025}    # lower longerons,
  - {shape: capsule, from: [-0.85, 0.07, -0.25], to: [-4.2, 0.07, -0.25], radius: 0.025}  # 3 cm above the wing
  - {shape: capsule, from: [-0.85, 1.25, 0.25], to: [-4.2, 1.25, 0.25], radius: 0.025}    # upper longerons
  - {shape: capsule, from: [-0.85, 1.25, -0.25], to: [-4.2, 1.25, -0.25], radius: 0.025}
  - {shape: capsule, from: [-1.6, 0.07, 0.25], to: [-1.6, 1.25, 0.25], radius: 0.015}     # battens
  - {shape: capsule, from: [-1.6, 0.07, -0.25], to: [-1.6, 1.25, -0.25], radius: 0.015}
  - {shape: capsule, from: [-2.6, 0.07, 0.25], to: [-2.6, 1.25, 0.25], radius: 0.015}
  - {shape: capsule, from: [-2.6, 0.07, -0.25], to: [-2.6, 1.25, -0.25], radius: 0.015}
  - {shape: capsule, from: [-3.6, 0.07, 0.25], to: [-3.6, 1.25, 0.25], radius: 0.015}
  - {shape: capsule, from: [-3.6, 0.07, -0.25], to: [-3.6, 1.25, -0.25], radius: 0.015}
  - {shape: capsule, from: [-1.6, 0.07, 0.25], to: [-1.6, 0.07, -0.25], radius: 0.015}    # lower cross members,
  - {shape: capsule, from: [-2.6, 0.07, 0.25], to: [-2.6, 0.07, -0.25], radius: 0.015}    # 4 cm above the wing
  - {shape: capsule, from: [-3.6, 0.07, 0.25], to: [-3.6, 0.07, -0.25], radius: 0.015}
  - {shape: capsule, from: [-1.6, 1.25, 0.25], to: [-1.6, 1.25, -0.25], radius: 0.015}    # upper cross members
  - {shape: capsule, from: [-2.6, 1.25, 0.25], to: [-2.6, 1.25, -0.25], radius: 0.015}
  - {shape: capsule, from: [-3.6, 1.25, 0.25], to: [-3.6, 1.25, -0.25], radius: 0.015}
  - {shape: capsule, from: [-1.6, 0.07, 0.25], to: [-2.6, 1.25, 0.25], radius: 0.015}     # diagonals
  - {shape: capsule, from: [-1.6, 0.07, -0.25], to: [-2.6, 1.25, -0.25], radius: 0.015}
  - {shape: capsule, from: [-2.6, 0.07, 0.25], to: [-3.6, 1.25, 0.25], radius: 0.015}
  - {shape: capsule, from: [-2.6, 0.07, -0.25], to: [-3.6, 1.25, -0.25], radius: 0.015}
planner:
  algorithm: rrt             # the paper's
  step: 0.15                 # u [m]: with 0.2 (the paper's) 2 of seeds 1-20 stall near the target
  goal_bias: 0.01            # p_goal (the paper's Case 2)
  max_iterations: 20000
  seed: 1
  rrt-connect: {goal_configurations: 32}   # more IK goals: with 4, 19/20, median 0.16 s, one plan 14 s
  rrt-star: {goal_configurations: 32, max_iterations: 500}   # warm-started from rrt-connect's path
expect:                      # checked by `spacearm batch` for rrt: measured 20/20 (seeds 1-20), median
  success_rate: 0.85         # 76 iterations (see the header)
  max_median_iterations: 500
  min_clearance: 0.0
base:
  type: free_floating
  spacecraft:                # base frame = the DH base frame, at the bus's centre
    mass: 300.0              # kg: bus 285 + wing 15
    com: [-0.11, 0.0, 0.0]   # m, in the base frame: 15 kg x (-2.2 m) / 300 kg
    inertia: [[58.75, 0, 0], [0, 128.52, 0], [0, 0, 138.17]]   # kg m^2 about the centre of mass (header)
  links: {model: slender, linear_density: 5.0, radius: 0.04}   # kg/m, m: 14 kg (header)
  rk4_steps: 32              # RK4 steps per edge for the base pose (see the header)
  body:                      # the satellite, in the base frame [m]
    - {shape: box, center: [0, 0, 0], size: [1.0, 1.2, 1.0]}                 # the bus
    - {shape: capsule, from: [-0.5, 0, 0], to: [-0.7, 0, 0], radius: 0.02}   # the wing's yoke
    - {shape: box, center: [-2.2, 0, 0], size: [3.0, 0.03, 0.8]}             # the solar wing
  mounted_links: [1]
