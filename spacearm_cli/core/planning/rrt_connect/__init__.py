"""Joint-space RRT-Connect to IK solutions of the target: `options` (its options and registry entry; no
kernels), `kernel` (the compiled loop, fixed base, and `plan_rrt_connect`), `floating` (the one-tree
loop on a free-floating base).

Importing the package loads no kernels: the registry reads `options`.
"""
