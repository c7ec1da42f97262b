"""The paper's RRT over end-effector positions (Xie et al. 2020, Section III.B): `options` (its options
and registry entry; no kernels), `kernel` (the compiled loop and `plan_rrt`), `floating` (the
free-floating base's edges and the reaction null space), `tree` (its tree's record and counters).

Importing the package loads no kernels: the registry reads `options`.
"""
