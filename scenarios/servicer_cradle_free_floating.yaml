# A servicer spacecraft parked in free drift beside a station's berthing cradle, its berthing adapter 3 cm
# from the cradle's face; the paper's 7-joint arm reaches a grapple fixture on the cradle above the
# servicer. The servicer is free-floating (zero momentum, Eq. 5-7), so every arm motion turns and shifts
# it, and its body (base.body, in the base frame) is checked against the cradle (inertial) along every
# edge: the planner must find arm motions whose reaction does not drive the servicer into the cradle.
#
# Frames: the base frame is the DH base frame at the servicer's centre of mass, +y out of the top face
# through the arm's mast (joint 1 sits 0.1 m above the bus), +x towards the station. At the start the
# base frame is the inertial frame.
#
# The servicer (loosely a GEO life-extension vehicle such as Northrop Grumman's MEV-1, 2 330 kg at
# launch, scaled to the paper's 2.8 m arm; not an engineering model):
#   - bus: a 1.6 x 1.2 x 1.6 m box of 2 440 kg (dry structure, tanks and propellant, the adapter's mass
#     included), uniform: I = m (b^2 + c^2) / 12 = 813 / 1041 / 813 kg m^2 about x / y / z;
#   - two rigid solar wings, 2.0 x 0.9 m, 30 kg each, on the +-z faces (in the bus's mid plane y = 0,
#     0.1 m off the bus): each adds its own inertia and 30 kg x (1.9 m)^2 = 108 kg m^2 about x and y;
#   - total 2 500 kg, centre of mass at the base origin (symmetric), inertia about it
#     diag(1049.9, 1281.7, 817.4) kg m^2;
#   - a berthing adapter, 0.8 x 0.8 m and 0.2 m deep, on the +x face (its face at x = 1.0 m).
# The arm: the paper's DH rows as in xie2020_free_floating.yaml, its links slender cylinders at 20 kg/m,
# 56 kg in all (2.2 % of the servicer).
#
# The station's cradle (inertial; loosely an ISS berthing port, a Common Berthing Mechanism's face with
# its four capture latches, scaled down; the station behind it is too heavy to move): its face plate
# stands 3 cm beyond the adapter's face; four latch housings reach from it to within 5 cm of the bus's
# +x face, outside the adapter; a grapple pin sticks out of the plate 0.5 m above the bus's top face, and
# the target is 4 cm in front of it.
#
# Why the body comes close: the arm swings from its folded start (-x, +z) over the bus to the cradle (+x),
# and the servicer reacts: it turns 4-6 deg along the way, mostly about +z (3.5-5 deg at the goal, 1.5
# about x), and drifts about 1.5 cm away from the cradle. The turn about z swings the lower halves of the
# bus's +x face and of the adapter (0.4-0.6 m below the centre of mass: 3.5-5 cm for 5 deg) towards the
# cradle, faster than the drift takes them away: the body's least clearance falls from 3 cm at the start
# to a median 1.1-1.7 cm, at the adapter's face against the plate or the bus's lower edge against the
# lower latch housings. The servicer must also not turn more than 6 deg (base.max_attitude_change_deg:
# its attitude control is inhibited near the station, and the limit keeps its antennas and sensors
# pointed; without it 1 of 20 rrt-connect paths turns 6.3 deg).
#
# Measured (seeds 1-20, `spacearm plan FILE --algorithm A --seed S`, every path re-verified; planning time
# in one process on a 2-core machine at load ~1.7; body clearance: path.json stats.min_body_clearance_m):
#   rrt          20/20 (seeds 1-60: 60/60), median 3196 iterations, 0.19 s; body clearance median 16.7 mm,
#                least 11.9 mm; largest attitude change median 3.9 deg
#   rrt-connect  20/20 (60/60), median 20 iterations, 10 ms; body median 11.2 mm, least 5.0 mm; 5.2 deg
#   rrt-star     20/20 (60/60), 500 iterations, 0.58 s; body median 11.7 mm, least 5.0 mm; 5.3 deg
# The independent dense checker (tests/oracle_floating.py, samples at most 1 mm of motion apart) finds no
# contact and no turn past the limit on any of these 60 paths; its body clearances: rrt median 16.9 mm,
# least 12.0; rrt-connect 11.6, least 5.1; rrt-star 12.2, least 5.1 (path.json's certified lower bound is
# within 1 % of it on most paths, 2x below it on two).
schema_version: 1
name: servicer-cradle-free-floating
description: A free-floating 2.5 t servicer whose arm reaches a grapple fixture on a station's berthing cradle, the servicer's body 3-5 cm from the cradle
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
  position: [0.91, 1.1, 0.0] # 4 cm in front of the grapple pin (obstacle 6), inertial frame [m]
  tolerance: 0.02            # m
obstacles:                   # the cradle, inertial frame [m]
  - {shape: box, center: [1.18, 0.3, 0.0], size: [0.3, 2.6, 2.4]}      # face plate, 3 cm beyond the adapter
  - {shape: box, center: [0.94, 0.5, 0.6], size: [0.18, 0.1, 0.16]}    # latch housings: from the plate
  - {shape: box, center: [0.94, 0.5, -0.6], size: [0.18, 0.1, 0.16]}   # to 5 cm off the bus's +x face,
  - {shape: box, center: [0.94, -0.5, 0.6], size: [0.18, 0.1, 0.16]}   # outside the adapter
  - {shape: box, center: [0.94, -0.5, -0.6], size: [0.18, 0.1, 0.16]}
  - {shape: box, center: [0.99, 1.1, 0.0], size: [0.08, 0.06, 0.06]}   # grapple pin, 8 cm out of the plate
planner:
  algorithm: rrt-connect     # joint space; goes straight for the fixture where the base's reaction lets it
  max_iterations: 20000
  seed: 1
  rrt-star: {max_iterations: 500}   # half its default (about 0.6 s a plan); warm-started from rrt-connect
expect:                      # checked by `spacearm batch` for rrt-connect: measured 20/20 (seeds 1-20),
  success_rate: 0.85         # median 20 iterations (see the header)
  max_median_iterations: 200
  min_clearance: 0.0
base:
  type: free_floating
  spacecraft:                # base frame = the DH base frame, at the servicer's centre of mass
    mass: 2500.0             # kg: bus 2 440 + two wings of 30
    com: [0.0, 0.0, 0.0]     # m, in the base frame
    inertia: [[1049.9, 0, 0], [0, 1281.7, 0], [0, 0, 817.4]]   # kg m^2 about the centre of mass (header)
  links: {model: slender, linear_density: 20.0, radius: 0.05}  # kg/m, m: 56 kg (xie2020_free_floating.yaml)
  rk4_steps: 8               # RK4 steps per edge for the base pose
  max_attitude_change_deg: 6.0   # the servicer's largest allowed turn from its start attitude
  body:                      # the servicer, in the base frame [m]
    - {shape: box, center: [0, 0, 0], size: [1.6, 1.2, 1.6]}      # the bus
    - {shape: box, center: [0.9, 0, 0], size: [0.2, 0.8, 0.8]}    # the berthing adapter (+x face)
    - {shape: box, center: [0, 0, 1.9], size: [0.9, 0.04, 2.0]}   # solar wing, +z
    - {shape: box, center: [0, 0, -1.9], size: [0.9, 0.04, 2.0]}  # solar wing, -z
  mounted_links: [1]
