"""Planners: the paper's end-effector RRT (rrt.py), joint-space RRT-Connect (rrt_connect.py) and informed
RRT* (rrt_star.py) with their goal configurations (goals.py), path shortcutting (shortcut.py), and the
entry point that dispatches on `RRTOptions.algorithm` (plan.py)."""
