"""Joint-space informed RRT*, warm-started from RRT-Connect: `options` (its options and registry entry;
no kernels), `kernel` (`run_rrt_star`: the warm start, the chunk loop, shortcutting), `chunk` (the
compiled iteration, fixed base), `floating` (the free-floating base's), `tree` (the tree's record and
counters), `informed` (the informed sampling's frames).

Importing the package loads no kernels: the registry reads `options`.
"""
