"""Inverse-kinematics solvers for revolute modified-DH chains, as compiled kernels over plain arrays."""
