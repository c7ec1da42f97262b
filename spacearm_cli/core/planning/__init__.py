"""Planners, one package each: the paper's end-effector RRT (`rrt/`), joint-space RRT-Connect
(`rrt_connect/`) and informed RRT* (`rrt_star/`), each with its options and registry entry, kernels and
tree; what they share: goal configurations (goals.py), path shortcutting (shortcut.py), the chunk loop's
termination (termination.py), joint-space helpers (joint_space.py, floating_edges.py, tree.py), the
options' base and `PlannerSpec` (options.py), the list of planners (registry.py) and the entry point
`plan.plan` that runs the planner of an options object."""
