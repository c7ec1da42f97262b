# The paper's simulation (Xie et al., IEEE Access 2020, Section IV.A) with Table 1 reconstructed as in
# docs/paper.md: every empty cell of the paper's Table 1 (each missing a, and theta_1) is 0; forward
# kinematics of the start angles then gives the paper's start point p_Es = (-0.86, 1.81, 0.83) m exactly.
#
# Choices for what the paper leaves out (documented defaults, not the paper's numbers):
#   - goal.tolerance 0.02 m: the paper's Step 7 "error" is not given.
#   - joint limits: the paper gives none; only joint 7 carries [-180, 180] deg (an example of the
#     optional per-joint limits), the others are unlimited.
#   - sampling region: the paper draws from "the whole space"; planner.sampling is left out, so the
#     default applies: a cube of half-width equal to the arm's reach (2.80 m) centred on joint 1.
#   - the base is fixed: the paper folds the spacecraft's motion into the obstacles (Eq. 13-14) and
#     treats it as minor; a free-floating base is a separate scenario.
schema_version: 1
name: xie2020-case1
description: Xie et al. 2020, Section IV.A, Case 1 (plain RRT, p_goal = 0)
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
  goal_bias: 0.0            # p_goal; 0 is the paper's Case 1, 0.01 its Case 2
  max_iterations: 20000
  seed: 1
expect:                      # checked by `spacearm batch` (measured 50/50, median ~480 iterations)
  success_rate: 0.9
  max_median_iterations: 1500
  min_clearance: 0.0
base:
  type: fixed                # or free_floating, with mass properties
