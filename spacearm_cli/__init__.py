"""spacearm: collision-free motion planning for a multi-joint manipulator on a spacecraft.

Implements Xie et al., "Obstacle Avoidance and Path Planning for Multi-Joint Manipulator in a Space
Robot" (IEEE Access 2020): an RRT over end-effector positions with FABRIK inverse kinematics, a
capsule-sphere collision model and a free-floating base, plus an IK solver benchmark.
"""

__version__ = "0.1.0"
