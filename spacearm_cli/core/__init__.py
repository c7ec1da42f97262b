"""Numerics only: kinematics, collision, IK and planning kernels (no CLI, file or plotting imports)."""
