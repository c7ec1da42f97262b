"""Planners: the paper's end-effector RRT (rrt.py), joint-space RRT-Connect (rrt_connect.py) and informed
RRT* (rrt_star.py) with their goal configurations (goals.py) and path shortcutting (shortcut.py); each
planner's options and declaration (options.py), the list of planners (registry.py) and the entry point
`plan.plan` that runs the planner of an options object."""
