"""Planners: the paper's end-effector RRT (rrt.py)."""
