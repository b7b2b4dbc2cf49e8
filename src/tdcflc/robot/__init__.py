"""The DARWIN-OP-based 24-DOF humanoid, built in code as MJCF."""

from tdcflc.robot.joints import JOINT_NAMES, N_JOINTS, joint_index

__all__ = ["JOINT_NAMES", "N_JOINTS", "joint_index"]
